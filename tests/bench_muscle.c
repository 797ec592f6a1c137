/* Benchmark: microseconds per evaluation of all 70 gait2392 muscles (velocity solve of
 * the equilibrium + forces; rigid-tendon muscles by geometry) at fixed l_MT, v_MT, a,
 * l_M. Parameters from params/model/gait2392_70 if it loads, else a built-in set of
 * typical gait2392 values. Median of 9 runs. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>

#include "bench.h"
#include "stance/muscle/muscle.h"

#define MODEL70 "params/model/gait2392_70"
#define NMUS 70

int main(void)
{
    /* F0, l_opt, l_ts, alpha0 of some gait2392 muscles, used when the model is absent */
    static const double builtin[10][4] = {
        { 3549, 0.050, 0.250, 0.4363 }, { 1169, 0.114, 0.310, 0.0873 },
        { 819, 0.0535, 0.078, 0.1396 }, { 156, 0.520, 0.100, 0.0 },
        { 1113, 0.060, 0.390, 0.2967 }, { 905, 0.098, 0.223, 0.0873 },
        { 1294, 0.089, 0.126, 0.0873 }, { 2500, 0.100, 0.030, 0.0 },
        { 1330, 0.100, 0.090, 0.1222 }, { 381, 0.054, 0.024, 0.0 } };
    stance_muscle_params *p = calloc(NMUS, sizeof *p);
    double lmt[NMUS], vmt[NMUS], act[NMUS], lm[NMUS], runs[9], sink = 0;
    stance_muscle_out o;
    char err[STANCE_ERR_MAX];
    stance_model *m;
    int i, r, k, n = 0, nrigid = 0, reps = 20000;
    const char *src;

    if (!p) return 1;
    m = stance_model_load(MODEL70, err, sizeof err);
    if (m && m->nmtu >= NMUS) {
        for (i = 0; i < NMUS; i++)
            if (stance_muscle_params_build(m, i, &p[n], err, sizeof err) == 0) n++;
            else fprintf(stderr, "%s\n", err);
        src = MODEL70;
    } else {
        for (i = 0; i < NMUS; i++) {
            const double *b = builtin[i % 10];
            if (stance_muscle_params_init(&p[n], "builtin", b[0], b[1], b[2], b[3], 10, NULL,
                                          err, sizeof err) == 0) n++;
        }
        src = "built-in typical parameters";
    }
    if (m) stance_model_free(m);
    for (i = 0; i < n; i++) {
        nrigid += p[i].rigid;
        lmt[i] = p[i].lts * 1.02 + p[i].lopt * cos(p[i].alpha0);
        vmt[i] = 0.02;
        act[i] = 0.2;
        stance_muscle_equilibrium(&p[i], lmt[i], act[i], &lm[i], NULL);
    }
    for (r = 0; r < 9; r++) {
        double t0 = bench_now();
        for (k = 0; k < reps; k++)
            for (i = 0; i < n; i++) {
                stance_muscle_eval(&p[i], lmt[i], vmt[i], act[i], lm[i], &o);
                sink += o.tendon_force;
            }
        runs[r] = (bench_now() - t0) / reps * 1e6;
    }
    qsort(runs, 9, sizeof runs[0], bench_cmp);
    printf("bench_muscle: %d muscles (%d rigid-tendon) from %s\n", n, nrigid, src);
    printf("bench_muscle: %.3f us per evaluation of all %d muscles (median of 9 runs, "
           "min %.3f, max %.3f; %.1f ns per muscle)\n", runs[4], n, runs[0], runs[8],
           runs[4] * 1e3 / n);
    if (sink == 12345.678) printf("%g\n", sink);
    free(p);
    return 0;
}
