/* stance benchmarks — what every bench_*.c shares: the wall clock and the median of a
 * few repeated timings. A benchmark prints figures, never a verdict. */
#ifndef STANCE_BENCH_H
#define STANCE_BENCH_H

#include <stdlib.h>

#include "stance/base/clock.h"

static inline double bench_now(void)
{
    return stance_clock_seconds();
}

/* ascending order of doubles, for qsort */
static inline int bench_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* sorts v[0..n) and returns its median (the upper one for even n) */
static inline double bench_median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, bench_cmp);
    return v[n / 2];
}

#endif
