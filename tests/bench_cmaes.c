/* Benchmark: CMA-ES overhead per generation (ask + tell, the eigendecomposition that
 * tell refreshes every generation at this size included) at n = 22, lambda = 18, in
 * microseconds; the objective (the 1e6 ellipsoid, evaluated outside the timed calls)
 * is not counted. Also the eigendecomposition alone and a checkpoint save + restore.
 * Median of 7 runs of 1000 generations. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "stance/math/linalg.h"
#include "stance/search/cmaes.h"

#define N 22
#define LAM 18
#define RUNS 7
#define GENS 1000

int main(void)
{
    double gen_us[RUNS], eig_us[RUNS], ckp_us[RUNS], X[LAM * N], F[LAM], x0[N], sink = 0;
    double V[N * N], ev[N], work[N * N + 3 * N];
    stance_cmaes_opts o;
    char err[256];
    int r, g, k, i;
    size_t len = 0;
    unsigned char *blob = NULL;

    for (i = 0; i < N; i++) x0[i] = 0.3;
    for (r = 0; r < RUNS; r++) {
        stance_cmaes *es;
        double t, tsum = 0;
        stance_cmaes_opts_default(&o);
        o.lambda = LAM;
        o.seed = (unsigned)r + 1;
        es = stance_cmaes_create(N, x0, &o, err, sizeof err);
        if (!es) { fprintf(stderr, "%s\n", err); return 1; }
        for (g = 0; g < GENS; g++) {
            t = bench_now();
            stance_cmaes_ask(es, X);
            tsum += bench_now() - t;
            for (k = 0; k < LAM; k++) {
                double f = 0;
                for (i = 0; i < N; i++) f += pow(10.0, 6.0 * i / (N - 1)) * X[k * N + i] * X[k * N + i];
                F[k] = f;
            }
            t = bench_now();
            stance_cmaes_tell(es, F);
            tsum += bench_now() - t;
        }
        gen_us[r] = 1e6 * tsum / GENS;
        sink += stance_cmaes_best_f(es);

        /* the eigendecomposition of the adapted C alone */
        t = bench_now();
        for (g = 0; g < GENS; g++) {
            stance_eigen_sym(N, es->C, V, ev, work);
            sink += ev[0];
        }
        eig_us[r] = 1e6 * (bench_now() - t) / GENS;

        /* checkpoint round trip */
        if (!blob) {
            len = stance_cmaes_save_size(es);
            blob = malloc(len);
            if (!blob) return 1;
        }
        t = bench_now();
        for (g = 0; g < 100; g++) {
            stance_cmaes_save(es, blob, len);
            if (stance_cmaes_restore(es, blob, len, err, sizeof err) != 0) {
                fprintf(stderr, "%s\n", err);
                return 1;
            }
        }
        ckp_us[r] = 1e6 * (bench_now() - t) / 100;
        stance_cmaes_free(es);
    }
    qsort(gen_us, RUNS, sizeof gen_us[0], bench_cmp);
    qsort(eig_us, RUNS, sizeof eig_us[0], bench_cmp);
    qsort(ckp_us, RUNS, sizeof ckp_us[0], bench_cmp);
    printf("bench_cmaes: n = %d, lambda = %d, median of %d runs of %d generations\n",
           N, LAM, RUNS, GENS);
    printf("  ask + tell per generation   %8.2f us (min %.2f, max %.2f)\n", gen_us[RUNS / 2],
           gen_us[0], gen_us[RUNS - 1]);
    printf("  of which eigendecomposition %8.2f us (every generation at this size)\n",
           eig_us[RUNS / 2]);
    printf("  checkpoint save + restore   %8.2f us (%zu bytes)\n", ckp_us[RUNS / 2], len);
    free(blob);
    return sink == 12345.678 ? 2 : 0;
}
