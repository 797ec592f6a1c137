/* stance — error messages (include/stance/base/error.h). */
#include <stdarg.h>
#include <stdio.h>

#include "stance/base/error.h"

void stance_err_set(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;
    if (!err || errlen == 0) return;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

int stance_err_fail(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;
    if (!err || errlen == 0) return -1;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
    return -1;
}

void stance_err_vat(char *err, size_t errlen, const char *file, int line, const char *fmt,
                    va_list ap)
{
    int k;
    if (!err || errlen == 0) return;
    if (line > 0) k = snprintf(err, errlen, "%s:%d: ", file, line);
    else k = snprintf(err, errlen, "%s: ", file);
    if (k >= 0 && (size_t)k < errlen) vsnprintf(err + k, errlen - (size_t)k, fmt, ap);
}
