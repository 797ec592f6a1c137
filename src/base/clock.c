/* stance — the wall clock (include/stance/base/clock.h). */
#include <time.h>

#include "stance/base/clock.h"

double stance_clock_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
