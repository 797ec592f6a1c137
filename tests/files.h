/* stance tests — whole files, read through base/file.c's stance_file_read: a file as a
 * NUL-terminated string, and whether two files hold the same bytes. */
#ifndef STANCE_TEST_FILES_H
#define STANCE_TEST_FILES_H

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

#endif
