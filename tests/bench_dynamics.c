/* Benchmark: ABA and RNEA evaluations per second on the 21-dof gait2392_70 model, one
 * core, median of 7 runs of about 0.3 s each. Also the kinematics alone and CRBA. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "stance/dynamics/dynamics.h"

#define MODEL70 "params/model/gait2392_70"

enum { KIN, ABA, RNEA, CRBA };

/* microseconds per call, median of 7 runs */
static double time_it(const stance_model *m, stance_data *d, int what, double *sink)
{
    double runs[7], qdd[STANCE_MAX_COORD] = { 0 }, tau[STANCE_MAX_COORD], M[STANCE_MAX_COORD * STANCE_MAX_COORD];
    int r, i, n = 20000;
    for (r = 0; r < 7; r++) {
        double t0 = bench_now();
        for (i = 0; i < n; i++) {
            d->q[i % m->nq] += 1e-9;          /* defeat caching by the compiler */
            switch (what) {
            case KIN: stance_kinematics(m, d); *sink += d->v[5][3]; break;
            case ABA: stance_aba(m, d); *sink += d->qdd[3]; break;
            case RNEA: stance_rnea(m, d, qdd, tau); *sink += tau[3]; break;
            default: stance_crba(m, d, M); *sink += M[5]; break;
            }
        }
        runs[r] = (bench_now() - t0) / n * 1e6;
    }
    qsort(runs, 7, sizeof runs[0], bench_cmp);
    return runs[3];
}

int main(void)
{
    char err[STANCE_ERR_MAX];
    stance_model *m = stance_model_load(MODEL70, err, sizeof err);
    stance_data *d = calloc(1, sizeof *d);
    double sink = 0, us[4];
    const char *names[4] = { "kinematics", "ABA", "RNEA", "CRBA" };
    int k;
    if (!m || !d) {
        fprintf(stderr, "bench_dynamics: %s\n", m ? "out of memory" : err);
        return 1;
    }
    stance_data_init(m, d);
    for (k = 0; k < m->nq; k++) { d->q[k] += 0.05 * (k % 5); d->qd[k] = 0.3 * ((k % 7) - 3); d->tau[k] = k; }
    printf("bench_dynamics: %s, %d bodies, %d dof, one core, median of 7 runs\n", MODEL70, m->nbody - 1, m->nq);
    for (k = 0; k < 4; k++) {
        us[k] = time_it(m, d, k, &sink);
        printf("  %-11s %8.3f us/call  %10.0f calls/s\n", names[k], us[k], 1e6 / us[k]);
    }
    if (sink == 12345.678) printf("%g\n", sink);
    stance_model_free(m);
    free(d);
    return 0;
}
