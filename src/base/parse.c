/* stance — numbers from text (include/stance/base/parse.h). */
#include <errno.h>
#include <math.h>
#include <stdlib.h>

#include "stance/base/parse.h"

int stance_parse_double(const char *s, double *v)
{
    char *end;
    double x;
    if (!s) return -1;
    errno = 0;
    x = strtod(s, &end);
    if (end == s || *end || errno == ERANGE || !isfinite(x)) return -1;
    *v = x;
    return 0;
}

int stance_parse_long(const char *s, long lo, long hi, long *v)
{
    char *end;
    long x;
    if (!s) return -1;
    errno = 0;
    x = strtol(s, &end, 10);
    if (end == s || *end || errno == ERANGE || x < lo || x > hi) return -1;
    *v = x;
    return 0;
}
