/* stance — OpenSim Storage / motion files (see include/stance/io/storage.h).
 *
 * The whole file is read into memory and split into lines in place, so lines have no
 * length limit; a '\r' before each '\n' (CRLF files) is dropped. Layout:
 *   line 1            the table's name
 *   header lines      key=value (inDegrees is used, others ignored) or free text
 *   endheader
 *   (blank lines)
 *   labels            separated by tabs if the line has a tab, else by spaces
 *   rows              numbers separated by tabs and/or spaces; blank lines skipped */
#include "stance/base/error.h"
#include "stance/io/storage.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

/* Read the whole file; returns a NUL-terminated heap buffer (length in *len) or NULL
 * with errno set. */
static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *buf = NULL, *nb;
    size_t cap = 0, n = 0, got;
    int e;
    if (!f) return NULL;
    for (;;) {
        if (cap - n < 4096 + 1) {
            size_t ncap = cap ? 2 * cap : 65536;
            if (ncap < cap) { errno = ENOMEM; goto fail; }
            nb = realloc(buf, ncap);
            if (!nb) { errno = ENOMEM; goto fail; }
            buf = nb;
            cap = ncap;
        }
        got = fread(buf + n, 1, cap - n - 1, f);
        n += got;
        if (got == 0) {
            if (ferror(f)) { if (!errno) errno = EIO; goto fail; }
            break;
        }
    }
    fclose(f);
    buf[n] = '\0';
    *len = n;
    return buf;
fail:
    e = errno;
    free(buf);
    fclose(f);
    errno = e;
    return NULL;
}

static int is_blank(int c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; }

/* trim blanks at both ends, in place */
static char *trim(char *s)
{
    char *e;
    while (is_blank((unsigned char)*s)) s++;
    e = s + strlen(s);
    while (e > s && is_blank((unsigned char)e[-1])) e--;
    *e = '\0';
    return s;
}

/* Next line of the buffer: returns its start (NUL-terminated, without "\r\n") and
 * advances *pos, or NULL at the end. A NUL byte inside a line ends the line's text. */
static char *next_line(char *buf, size_t len, size_t *pos)
{
    char *s, *nl;
    size_t l;
    if (*pos >= len) return NULL;
    s = buf + *pos;
    nl = memchr(s, '\n', len - *pos);
    if (nl) {
        *nl = '\0';
        *pos = (size_t)(nl - buf) + 1;
    } else {
        *pos = len;            /* buf[len] is already NUL */
    }
    l = strlen(s);
    if (l > 0 && s[l - 1] == '\r') s[l - 1] = '\0';
    return s;
}

static int ieq(const char *a, const char *b)
{
    for (; *a && *b; a++, b++) {
        int ca = (unsigned char)*a, cb = (unsigned char)*b;
        if (ca >= 'A' && ca <= 'Z') ca += 'a' - 'A';
        if (cb >= 'A' && cb <= 'Z') cb += 'a' - 'A';
        if (ca != cb) return 0;
    }
    return *a == *b;
}

/* A header line "key=value" (blanks allowed around '='): returns 1 and the trimmed
 * key and value (in place), 0 if the line has no '='. */
static int split_kv(char *line, char **key, char **val)
{
    char *eq = strchr(line, '=');
    if (!eq) return 0;
    *eq = '\0';
    *key = trim(line);
    *val = trim(eq + 1);
    return 1;
}

void stance_table_free(stance_table *t)
{
    int i;
    if (!t) return;
    if (t->label) {
        for (i = 0; i < t->ncol; i++) free(t->label[i]);
        free(t->label);
    }
    free(t->data);
    memset(t, 0, sizeof *t);
}

int stance_table_col(const stance_table *t, const char *label)
{
    int i;
    if (!t || !label) return -1;
    for (i = 0; i < t->ncol; i++)
        if (t->label[i] && !strcmp(t->label[i], label)) return i;
    return -1;
}

/* Split the label line into t->label / t->ncol. Returns 0, or -1 with err set
 * (allocation failure or duplicate label). */
static int parse_labels(stance_table *t, char *line, const char *path, long lineno,
                        char *err, size_t errlen)
{
    int use_tabs = strchr(line, '\t') != NULL;
    int cap = 0, i;
    char *p = line;
    for (;;) {
        char *start, *end, *tok, **nl;
        size_t n;
        if (use_tabs) {
            if (*p == '\0') break;
            start = p;
            end = strchr(p, '\t');
            if (!end) end = p + strlen(p);
            p = *end ? end + 1 : end;
            *end = '\0';
            start = trim(start);
            if (*start == '\0') continue;   /* empty field between tabs, trailing tab */
        } else {
            while (is_blank((unsigned char)*p)) p++;
            if (*p == '\0') break;
            start = p;
            while (*p && !is_blank((unsigned char)*p)) p++;
            if (*p) *p++ = '\0';
        }
        for (i = 0; i < t->ncol; i++)
            if (!strcmp(t->label[i], start)) {
                stance_err_set(err, errlen, "%s:%ld: duplicate column label '%s' (columns %d and %d)",
                        path, lineno, start, i + 1, t->ncol + 1);
                return -1;
            }
        if (t->ncol == cap) {
            int ncap = cap ? 2 * cap : 16;
            nl = realloc(t->label, (size_t)ncap * sizeof *nl);
            if (!nl) goto oom;
            t->label = nl;
            cap = ncap;
        }
        n = strlen(start);
        tok = malloc(n + 1);
        if (!tok) goto oom;
        memcpy(tok, start, n + 1);
        t->label[t->ncol++] = tok;
    }
    return 0;
oom:
    stance_err_set(err, errlen, "%s:%ld: out of memory", path, lineno);
    return -1;
}

/* the text of a .sto/.mot file being read, line by line */
typedef struct {
    char *buf;
    size_t len, pos;
    long lineno;
    const char *path;
} sto_reader;

static char *sto_next(sto_reader *r)
{
    char *line = next_line(r->buf, r->len, &r->pos);
    if (line) r->lineno++;
    return line;
}

/* the name line, then the header up to 'endheader' (a name line reading 'endheader'
 * ends it too); of its key=value lines only inDegrees matters: nRows and nColumns are
 * recomputed from the data */
static int read_sto_header(sto_reader *r, stance_table *t, char *err, size_t errlen)
{
    char *line = sto_next(r), *name;
    if (!line) {
        stance_err_set(err, errlen, "%s:1: empty file: expected a name line, a header ended by "
                "'endheader', column labels and rows", r->path);
        return -1;
    }
    name = trim(line);
    if (!strcmp(name, "endheader")) return 0;
    snprintf(t->name, sizeof t->name, "%s", name);
    while ((line = sto_next(r)) != NULL) {
        char *key, *val, *s = trim(line);
        if (!strcmp(s, "endheader")) return 0;
        if (split_kv(s, &key, &val) && ieq(key, "inDegrees")) {
            if (ieq(val, "yes")) t->in_degrees = 1;
            else if (ieq(val, "no")) t->in_degrees = 0;
            else {
                stance_err_set(err, errlen, "%s:%ld: inDegrees: expected yes or no, got '%s'",
                        r->path, r->lineno, val);
                return -1;
            }
        }
    }
    stance_err_set(err, errlen, "%s:%ld: expected a line 'endheader' ending the header, "
            "reached the end of the file", r->path, r->lineno);
    return -1;
}

/* the column labels: the first non-blank line after endheader */
static int read_sto_labels(sto_reader *r, stance_table *t, char *err, size_t errlen)
{
    for (;;) {
        char *line = sto_next(r);
        if (!line) {
            stance_err_set(err, errlen, "%s:%ld: expected a line of column labels after "
                    "'endheader', reached the end of the file", r->path, r->lineno);
            return -1;
        }
        if (*trim(line)) return parse_labels(t, line, r->path, r->lineno, err, errlen);
    }
}

/* the words on the line from p on, for the message of a row that is too long */
static int count_words(const char *p)
{
    int n = 0;
    for (;;) {
        while (is_blank((unsigned char)*p)) p++;
        if (*p == '\0') return n;
        while (*p && !is_blank((unsigned char)*p)) p++;
        n++;
    }
}

/* one row of numbers (p at its first non-blank character) into row t->nrow of t->data,
 * which has room for it; finite, one per label, time not decreasing */
static int parse_sto_row(const sto_reader *r, stance_table *t, char *p, long label_line,
                         char *err, size_t errlen)
{
    double *row = t->data + (size_t)t->nrow * (size_t)t->ncol;
    int k = 0;
    for (;;) {
        char *tok, *endp, save;
        double v;
        while (is_blank((unsigned char)*p)) p++;
        if (*p == '\0') break;
        if (k >= t->ncol) {
            stance_err_set(err, errlen, "%s:%ld: expected %d numbers (one per label of line "
                    "%ld), got %d", r->path, r->lineno, t->ncol, label_line, k + count_words(p));
            return -1;
        }
        tok = p;
        while (*p && !is_blank((unsigned char)*p)) p++;
        save = *p;
        *p = '\0';
        errno = 0;
        v = strtod(tok, &endp);
        if (endp == tok || *endp != '\0') {
            stance_err_set(err, errlen, "%s:%ld: column %d (%s): expected a number, got '%s'",
                    r->path, r->lineno, k + 1, t->label[k], tok);
            return -1;
        }
        if (!isfinite(v)) {
            stance_err_set(err, errlen, "%s:%ld: column %d (%s): expected a finite number, "
                    "got '%s'", r->path, r->lineno, k + 1, t->label[k], tok);
            return -1;
        }
        row[k++] = v;
        *p = save;
    }
    if (k != t->ncol) {
        stance_err_set(err, errlen, "%s:%ld: expected %d numbers (one per label of line %ld), "
                "got %d", r->path, r->lineno, t->ncol, label_line, k);
        return -1;
    }
    if (t->nrow > 0 && row[0] < row[-t->ncol]) {
        stance_err_set(err, errlen, "%s:%ld: %s: expected a value >= %.17g of the row "
                "before (time must not decrease), got %.17g",
                r->path, r->lineno, t->label[0], row[-t->ncol], row[0]);
        return -1;
    }
    return 0;
}

/* room in t->data for one more row; 0, or -1 out of memory */
static int grow_rows(stance_table *t, size_t *cap)
{
    size_t ncap;
    double *nd;
    if ((size_t)(t->nrow + 1) * (size_t)t->ncol <= *cap) return 0;
    ncap = *cap ? 2 * *cap : (size_t)t->ncol * 64;
    if (ncap > (size_t)-1 / sizeof *nd / 2) return -1;
    nd = realloc(t->data, ncap * sizeof *nd);
    if (!nd) return -1;
    t->data = nd;
    *cap = ncap;
    return 0;
}

/* the rows after the labels (blank lines skipped); at least one */
static int read_sto_rows(sto_reader *r, stance_table *t, char *err, size_t errlen)
{
    long label_line = r->lineno;
    size_t cap = 0;
    char *line;
    while ((line = sto_next(r)) != NULL) {
        char *p = line;
        while (is_blank((unsigned char)*p)) p++;
        if (*p == '\0') continue;
        if (grow_rows(t, &cap)) {
            stance_err_set(err, errlen, "%s:%ld: out of memory", r->path, r->lineno);
            return -1;
        }
        if (parse_sto_row(r, t, p, label_line, err, errlen)) return -1;
        t->nrow++;
    }
    if (t->nrow == 0) {
        stance_err_set(err, errlen, "%s:%ld: expected rows of numbers after the column labels "
                "of line %ld, found none", r->path, r->lineno, label_line);
        return -1;
    }
    return 0;
}

int stance_table_read(const char *path, stance_table *t, char *err, size_t errlen)
{
    sto_reader r;
    int rc;

    if (err && errlen) err[0] = '\0';
    memset(t, 0, sizeof *t);
    memset(&r, 0, sizeof r);
    r.path = path;
    r.buf = slurp(path, &r.len);
    if (!r.buf) {
        stance_err_set(err, errlen, "%s: cannot read: %s", path, strerror(errno));
        return -1;
    }
    rc = read_sto_header(&r, t, err, errlen) || read_sto_labels(&r, t, err, errlen)
         || read_sto_rows(&r, t, err, errlen);
    free(r.buf);
    if (rc) stance_table_free(t);
    return rc ? -1 : 0;
}

/* Shortest of %.15g, %.16g, %.17g that reads back as the same double. */
static int write_number(FILE *f, double v)
{
    char s[40];
    int prec;
    for (prec = 15; prec < 17; prec++) {
        snprintf(s, sizeof s, "%.*g", prec, v);
        if (strtod(s, NULL) == v) break;
    }
    if (prec == 17) snprintf(s, sizeof s, "%.17g", v);
    return fputs(s, f) < 0 ? -1 : 0;
}

int stance_table_write(FILE *f, const char *name, int in_degrees, int ncol,
                       const char *const *label, int nrow, const double *data)
{
    int r, c;
    size_t nlen;
    if (!name || !*name) name = "table";
    nlen = strcspn(name, "\r\n");       /* the name must stay on one line */
    if (nlen == 0) { name = "table"; nlen = 5; }
    if (fwrite(name, 1, nlen, f) != nlen) return -1;
    if (fprintf(f, "\nversion=1\nnRows=%d\nnColumns=%d\ninDegrees=%s\nendheader\n",
                nrow, ncol, in_degrees ? "yes" : "no") < 0)
        return -1;
    for (c = 0; c < ncol; c++)
        if (fputs(label[c], f) < 0 || fputc(c + 1 < ncol ? '\t' : '\n', f) == EOF) return -1;
    for (r = 0; r < nrow; r++)
        for (c = 0; c < ncol; c++)
            if (write_number(f, data[(size_t)r * (size_t)ncol + (size_t)c]) ||
                fputc(c + 1 < ncol ? '\t' : '\n', f) == EOF)
                return -1;
    if (fflush(f) == EOF || ferror(f)) return -1;
    return 0;
}
