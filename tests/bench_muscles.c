/* Benchmark: all 70 muscles of gait2392_70 per call, one core, median of 7 runs:
 * paths (length and speed), the Millard equilibrium (fiber velocity solve) and forces,
 * and the path forces applied to the bodies and coordinates; each stage timed alone. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "stance/muscle/muscle.h"
#include "stance/muscle/path.h"

#define MODEL70 "params/model/gait2392_70"

enum { PATHS, MUSCLES, APPLY, ALL, NSTAGE };

int main(void)
{
    char err[STANCE_ERR_MAX];
    stance_model *m = stance_model_load(MODEL70, err, sizeof err);
    stance_data *d = calloc(1, sizeof *d);
    stance_muscle_params *mp;
    stance_path_geom *g = malloc(sizeof *g);
    double lmt[STANCE_MAX_MTU], vmt[STANCE_MAX_MTU], lm[STANCE_MAX_MTU], F[STANCE_MAX_MTU];
    double sink = 0, us[NSTAGE];
    const char *names[NSTAGE] = { "paths L, dL/dt", "equilibrium + forces", "apply path forces", "all three" };
    int i, k, s;
    if (!m || !d || !g) {
        fprintf(stderr, "bench_muscles: %s\n", m ? "out of memory" : err);
        return 1;
    }
    mp = calloc((size_t)m->nmtu, sizeof *mp);
    if (!mp) return 1;
    for (i = 0; i < m->nmtu; i++)
        if (stance_muscle_params_build(m, i, &mp[i], err, sizeof err)) {
            fprintf(stderr, "bench_muscles: %s\n", err);
            return 1;
        }
    stance_data_init(m, d);
    for (k = 0; k < m->nq; k++) { d->q[k] += 0.03 * (k % 5); d->qd[k] = 0.2 * ((k % 7) - 3); }
    stance_kinematics(m, d);
    stance_paths_eval(m, d, g, lmt, vmt);
    for (i = 0; i < m->nmtu; i++) {
        lmt[i] = stance_path_length(m, d, i, &vmt[i], NULL);
        stance_muscle_equilibrium(&mp[i], lmt[i], 0.2, &lm[i], NULL);
    }
    printf("bench_muscles: %s, %d muscles, one core, median of 7 runs (kinematics excluded)\n",
           MODEL70, m->nmtu);
    for (s = 0; s < NSTAGE; s++) {
        double runs[7];
        int r, n = 5000, it;
        for (r = 0; r < 7; r++) {
            double t0 = bench_now();
            for (it = 0; it < n; it++) {
                double gen[STANCE_MAX_COORD];
                if (s == PATHS || s == ALL) stance_paths_eval(m, d, g, lmt, vmt);
                if (s == MUSCLES || s == ALL)
                    for (i = 0; i < m->nmtu; i++) {
                        stance_muscle_out o;
                        stance_muscle_eval(&mp[i], lmt[i], vmt[i], 0.2 + 1e-9 * it, lm[i], &o);
                        F[i] = o.tendon_force;
                    }
                if (s == APPLY || s == ALL) {
                    memset(d->fext, 0, sizeof d->fext);
                    memset(gen, 0, sizeof gen);
                    stance_paths_apply(m, g, F, d->fext, gen);
                    sink += gen[3] + d->fext[3][1];
                }
                sink += lmt[it % m->nmtu] + F[it % m->nmtu];
            }
            runs[r] = (bench_now() - t0) / n * 1e6;
        }
        qsort(runs, 7, sizeof runs[0], bench_cmp);
        us[s] = runs[3];
        printf("  %-22s %8.2f us per 70 muscles  %9.0f evaluations/s\n", names[s], us[s], 1e6 / us[s]);
    }
    if (sink == 1.2345) printf("%g\n", sink);
    free(mp);
    free(g);
    free(d);
    stance_model_free(m);
    return 0;
}
