/* stance — numbers from text (command-line options, table cells). The whole string
 * must be the number: no leading or trailing characters, no empty string. */
#ifndef STANCE_BASE_PARSE_H
#define STANCE_BASE_PARSE_H

#ifdef __cplusplus
extern "C" {
#endif

/* a finite double (strtod syntax; inf, nan and out-of-range values refused);
 * 0, or -1 with *v unchanged */
int stance_parse_double(const char *s, double *v);

/* a decimal integer in [lo, hi]; 0, or -1 with *v unchanged */
int stance_parse_long(const char *s, long lo, long hi, long *v);

#ifdef __cplusplus
}
#endif

#endif
