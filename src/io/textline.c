/* stance — the tokenizing reader of the plain-text parameter files
 * (include/stance/io/textline.h). */
#include "stance/base/error.h"
#include "stance/base/file.h"
#include "stance/io/textline.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* the white space between tokens: what isspace accepts in the C locale */
static const char *const SPACE = " \t\r\n\v\f";

int stance_textline_open(stance_textline_reader *r, const char *path, int maxtok, unsigned flags,
                   char *err, size_t errlen)
{
    memset(r, 0, sizeof *r);
    r->path = path;
    r->maxtok = maxtok < 1 || maxtok > STANCE_TL_MAXTOK ? STANCE_TL_MAXTOK : maxtok;
    r->flags = flags;
    r->err = err;
    r->errlen = errlen;
    /* a folder opens for reading on POSIX systems and then reads as nothing */
    if (stance_is_dir(path)) {
        stance_err_set(err, errlen, "%s: is a folder, expected a file", path);
        return -1;
    }
    r->f = fopen(path, "r");
    if (!r->f) {
        if ((flags & STANCE_TL_OPTIONAL) && errno == ENOENT) return 1;
        if (err && errlen > 0) snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    return 0;
}

void stance_textline_close(stance_textline_reader *r)
{
    if (r->f) fclose(r->f);
    free(r->buf);
    r->f = NULL;
    r->buf = NULL;
    r->cap = 0;
}

static int vfail(stance_textline_reader *r, int line, const char *fmt, va_list ap)
{
    stance_err_vat(r->err, r->errlen, r->path, line < 1 ? 1 : line, fmt, ap);
    return -1;
}

int stance_textline_fail(stance_textline_reader *r, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vfail(r, r->line, fmt, ap);
    va_end(ap);
    return -1;
}

int stance_textline_fail_at(stance_textline_reader *r, int line, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vfail(r, line, fmt, ap);
    va_end(ap);
    return -1;
}

int stance_textline_read_line(stance_textline_reader *r)
{
    ssize_t n = getline(&r->buf, &r->cap, r->f);
    if (n < 0) return ferror(r->f) ? -1 : 0;
    r->len = (size_t)n;
    r->line++;
    return 1;
}

/* cut buf into tokens after removing its comment; the count goes on past maxtok */
static void tokenize(stance_textline_reader *r)
{
    char *s = r->buf, *hash = strchr(r->buf, '#');
    if (hash) *hash = '\0';
    r->ntok = 0;
    for (;;) {
        s += strspn(s, SPACE);
        if (*s == '\0') break;
        if (r->ntok < r->maxtok) r->tok[r->ntok] = s;
        r->ntok++;
        s += strcspn(s, SPACE);
        if (*s == '\0') break;
        *s++ = '\0';
    }
}

int stance_textline_next(stance_textline_reader *r)
{
    for (;;) {
        int k = stance_textline_read_line(r);
        if (k < 0) return stance_textline_fail(r, "read error: %s", strerror(errno));
        if (k == 0) return 0;
        /* the tokens are C strings: a NUL byte would silently cut the line */
        if (strlen(r->buf) != r->len) return stance_textline_fail(r, "line contains a NUL byte");
        tokenize(r);
        if (r->ntok > 0) return 1;
    }
}

int stance_textline_arity(stance_textline_reader *r, int n, const char *fields)
{
    if (r->ntok - 1 == n) return 0;
    return stance_textline_fail(r, "%s: expected %d field%s (%s %s), got %d", r->tok[0], n,
                          n == 1 ? "" : "s", r->tok[0], fields, r->ntok - 1);
}

/* the token spells nan or inf in one of the usual cases */
static int spells_nonfinite(const char *s)
{
    return strstr(s, "nan") || strstr(s, "NAN") || strstr(s, "NaN")
           || strstr(s, "inf") || strstr(s, "INF") || strstr(s, "Inf");
}

int stance_textline_num(stance_textline_reader *r, int i, const char *what, double *v)
{
    const char *s = r->tok[i];
    char *end;
    double x;
    /* the character test keeps strtod from taking hexadecimal, nan and inf */
    if (strspn(s, "0123456789+-.eE") != strlen(s)) {
        const char *noun = (r->flags & STANCE_TL_FINITE_WORD) ? "finite decimal" : "decimal";
        const char *note = ((r->flags & STANCE_TL_NONFINITE_NOTE) && spells_nonfinite(s))
                           ? " (not finite)" : "";
        return stance_textline_fail(r, "%s: %s: expected a %s number, got \"%s\"%s", r->tok[0], what,
                              noun, s, note);
    }
    errno = 0;
    x = strtod(s, &end);
    if (end == s || *end != '\0')
        return stance_textline_fail(r, "%s: %s: expected a number, got \"%s\"", r->tok[0], what, s);
    if (!isfinite(x))
        return stance_textline_fail(r, "%s: %s: \"%s\" is not a finite number", r->tok[0], what, s);
    *v = x;
    return 0;
}
