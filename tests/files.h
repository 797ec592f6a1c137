/* stance tests — whole files, read through base/file.c's stance_file_read: a file as a
 * NUL-terminated string, whether two files hold the same bytes, a text written to a
 * file, and a text with one part or one line replaced (to write a variant of a template). */
#ifndef STANCE_TEST_FILES_H
#define STANCE_TEST_FILES_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stance/model/model.h"   /* STANCE_ERR_MAX */
#include "stance/base/file.h"

#define TF_MAX ((size_t)1 << 30)

/* the file at path as a string (free() it), or NULL if it cannot be read */
static inline char *tf_slurp(const char *path)
{
    char err[STANCE_ERR_MAX];
    unsigned char *buf;
    size_t len;
    char *s;
    if (stance_file_read(path, TF_MAX, &buf, &len, err, sizeof err)) return NULL;
    s = realloc(buf, len + 1);
    if (!s) { free(buf); return NULL; }
    s[len] = '\0';
    return s;
}

/* 1 if both files can be read and hold the same bytes */
static inline int tf_same_file(const char *a, const char *b)
{
    char err[STANCE_ERR_MAX];
    unsigned char *ba = NULL, *bb = NULL;
    size_t la = 0, lb = 0;
    int same = stance_file_read(a, TF_MAX, &ba, &la, err, sizeof err) == 0
               && stance_file_read(b, TF_MAX, &bb, &lb, err, sizeof err) == 0
               && la == lb && (la == 0 || memcmp(ba, bb, la) == 0);
    free(ba);
    free(bb);
    return same;
}

/* text written to path (0, or -1 if it cannot be written) */
static inline int tf_write(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    fputs(text, f);
    return fclose(f);
}

/* text written to the file name in folder dir (0, or -1 if it cannot be written) */
static inline int tf_write_in(const char *dir, const char *name, const char *text)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return tf_write(path, text);
}

/* a malloc'd copy of s with the first `old` replaced by `new_` (exits 2 if `old` is
 * absent: a fault of the test, not of the code under test) */
static inline char *tf_replace(const char *s, const char *old, const char *new_)
{
    const char *p = strstr(s, old);
    size_t a, b, c;
    char *r;
    if (!p) { fprintf(stderr, "test bug: '%s' not in the template\n", old); exit(2); }
    a = (size_t)(p - s);
    b = strlen(new_);
    c = strlen(p + strlen(old));
    r = malloc(a + b + c + 1);
    if (!r) exit(2);
    memcpy(r, s, a);
    memcpy(r + a, new_, b);
    memcpy(r + a + b, p + strlen(old), c + 1);
    return r;
}

/* text with line `line` (1-based) replaced by `repl`, into out (cap bytes) */
static inline void tf_replace_line(const char *text, int line, const char *repl, char *out, size_t cap)
{
    const char *s = text;
    size_t o = 0;
    int ln = 1;
    while (*s && o + 1 < cap) {
        const char *e = strchr(s, '\n');
        size_t n = e ? (size_t)(e - s) + 1 : strlen(s);
        if (ln == line) {
            o += (size_t)snprintf(out + o, cap - o, "%s\n", repl);
        } else {
            if (o + n >= cap) break;
            memcpy(out + o, s, n);
            o += n;
        }
        s += n;
        ln++;
    }
    out[o < cap ? o : cap - 1] = '\0';
}

#endif
