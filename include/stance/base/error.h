/* stance — error messages. Every function that can fail takes (char *err, size_t
 * errlen) and, on failure, writes one line there without a trailing newline, starting
 * with what failed: "PATH:LINE: what was expected" for input files. err may be NULL
 * (the message is dropped). */
#ifndef STANCE_BASE_ERROR_H
#define STANCE_BASE_ERROR_H

#include <stdarg.h>
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__)
#define STANCE_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define STANCE_PRINTF(f, a)
#endif

/* printf into err (truncated to errlen - 1 characters); nothing if err is NULL or
 * errlen is 0 */
void stance_err_set(char *err, size_t errlen, const char *fmt, ...) STANCE_PRINTF(3, 4);

/* the same, returning -1: `return stance_err_fail(err, errlen, "...", ...);` */
int stance_err_fail(char *err, size_t errlen, const char *fmt, ...) STANCE_PRINTF(3, 4);

/* "FILE:LINE: " (line > 0) or "FILE: " (line <= 0), then the message; a prefix that
 * does not fit is the whole (truncated) message */
void stance_err_vat(char *err, size_t errlen, const char *file, int line, const char *fmt,
                    va_list ap);

#ifdef __cplusplus
}
#endif

#endif
