/* stance — the wall clock, for timings that are reported but never change a result. */
#ifndef STANCE_BASE_CLOCK_H
#define STANCE_BASE_CLOCK_H

#ifdef __cplusplus
extern "C" {
#endif

/* seconds of a monotonic clock (CLOCK_MONOTONIC) since an arbitrary origin */
double stance_clock_seconds(void);

#ifdef __cplusplus
}
#endif

#endif
