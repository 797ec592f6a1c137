/* stance — helpers of the u_ff stage of Kaminishi et al. (2019), Eq 7: the time mean
 * of every activation over [t1, t2] (a recorder for a run), u_ff per muscle type and
 * ||u_ff||², and the selection of candidates at equal intervals of ||u_ff||². The u_ff
 * files themselves are written by stance_uff_write (include/stance/control/controller.h). */
#ifndef STANCE_UFF_STAGE_H
#define STANCE_UFF_STAGE_H

#include "stance/sim/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* recorder state: time mean of every activation over [t1, t2] from the recorded
 * samples (exact integral of their linear interpolant, clipped to the window) */
typedef struct stance_amean {
    double t1, t2;
    int    started;                     /* a previous sample exists                    */
    double t_prev;
    double a_prev[STANCE_MAX_MTU];
    double integral[STANCE_MAX_MTU];
    double t_last;                      /* newest sample time                          */
} stance_amean;

void stance_amean_init(stance_amean *a, double t1, double t2);
/* a stance_record_fn: ctx = a stance_amean */
int stance_amean_record(void *ctx, const struct stance_run *r);
/* the means (nmtu); -1 if the samples did not reach t2 */
int stance_amean_result(const stance_amean *a, int nmtu, double *mean);

/* u_ff per muscle type: uff[i] = (v[i] + v[mirror(i)]) / 2 for muscles with a mirror,
 * v[i] otherwise (nmtu values, so both sides get the type's value). Returns
 * ||u_ff||² summed over the TYPES (each r/l pair counted once; a muscle without a
 * mirror once): 35 values for gait2392_70. */
double stance_uff_by_type(const stance_model *m, const double *v, double *uff);

/* Select count indices of v[0..n) at equal intervals: targets min + k (max - min) /
 * (count - 1), k = 0..count-1 (count 1: min); for each target the nearest unused
 * value (ties: lower index). sel[] gets the indices in target order; returns their
 * number, min(count, n). */
int stance_select_equal_intervals(const double *v, int n, int count, int *sel);

#ifdef __cplusplus
}
#endif

#endif
