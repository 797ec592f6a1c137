/* Benchmark: one generation of the real optimisation problem — lambda = 18 candidates
 * sampled by CMA-ES around the gains of params/controller/zero-delay-p2d2.txt (our Eq 8
 * ratios x P = D = 2, the default start of `stance optimize`; sigma 0.005) on the model
 * they were made for (params/model/gait2392_70_rigid22, 22 rigid tendons), the u_ff
 * candidate of that controller (Eq 7: mean activations over 3-5 s of its zero-delay
 * unperturbed 5 s run, computed first; params/uff/zero.txt if that run falls),
 * tau_fb = tau_trans = 0.04 s, 5 s runs perturbed at 270 deg from
 * 0.5 s — on 1 and 2 threads (wall time, median of 5), the speed-up, the simulated
 * time per run (runs end early when the model falls), and the CMA-ES overhead per
 * generation (ask + tell at n = 22, lambda = 18, bounds at 0; median of 5 x 500
 * generations on synthetic costs). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <time.h>

#include "bench.h"
#include "stance/search/cmaes.h"
#include "stance/search/batch.h"
#include "stance/search/optimize.h"
#include "stance/search/uff_stage.h"
#include "stance/sim/world.h"

#define LAM 18
#define REPS 5

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(void)
{
    char err[STANCE_ERR_MAX];
    stance_world *w = stance_world_load("params/model/gait2392_70_rigid22", NULL, "params/contact",
                                        "params/posture/quiet_stance.txt", err, sizeof err);
    stance_controller *base = calloc(1, sizeof *base), *ctl = calloc(LAM, sizeof *ctl);
    stance_job *jobs = calloc(LAM, sizeof *jobs);
    stance_opt_config cfg;
    stance_cmaes_opts o;
    stance_cmaes *es;
    stance_sim_settings st;
    stance_sim *sim;
    double X[LAM * STANCE_OPT_DIM], F[LAM], lower[STANCE_OPT_DIM], t_gen[2][REPS], t_es[REPS];
    double cpu[2] = { 0, 0 }, wall_sum[2] = { 0, 0 };
    double simulated = 0, wall1, wall2;
    int nt, r, k, g, nstood = 0;

    if (!w || !base || !ctl || !jobs) { fprintf(stderr, "bench_search: %s\n", w ? "out of memory" : err); return 1; }
    if (stance_controller_load("params/controller/zero-delay-p2d2.txt", w->m, base, err, sizeof err)
        || stance_uff_load("params/uff/zero.txt", w->m, base->uff, err, sizeof err)) {
        fprintf(stderr, "bench_search: %s\n", err);
        return 1;
    }
    /* the u_ff candidate of the start controller (Eq 7), as uff-candidates makes it */
    {
        stance_amean *am = calloc(1, sizeof *am);
        stance_job job;
        double mean[STANCE_MAX_MTU];
        stance_sim *z;
        stance_batch *p1;
        stance_sim_settings_default(&st);
        st.perturbed = 0;
        st.output_dt = 0.005;
        z = stance_world_sim(w, base, &st, err, sizeof err);
        p1 = z ? stance_batch_create(z, 1, err, sizeof err) : NULL;
        if (!am || !p1) { fprintf(stderr, "bench_search: %s\n", err); return 1; }
        stance_amean_init(am, 3.0, 5.0);
        memset(&job, 0, sizeof job);
        job.record = stance_amean_record;
        job.record_ctx = am;
        stance_batch_run(p1, &job, 1, NULL, NULL, NULL);
        if (job.res.stood && stance_amean_result(am, w->m->nmtu, mean) == 0) {
            double n2 = stance_uff_by_type(w->m, mean, base->uff);
            printf("bench_search: u_ff of the zero-delay 5 s run: ||u_ff||^2 = %.4f (%.2f s wall)\n",
                   n2, job.res.wall_s);
        } else {
            printf("bench_search: the zero-delay run fell at %.3g s: u_ff = 0\n", job.res.t_fall);
        }
        stance_batch_free(p1);
        free(z);
        free(am);
    }
    base->tau_fb = STANCE_OPT_TAU_FB;
    base->tau_trans = STANCE_OPT_TAU_TRANS;
    stance_sim_settings_default(&st);
    st.direction_deg = 270;
    sim = stance_world_sim(w, base, &st, err, sizeof err);
    if (!sim) { fprintf(stderr, "bench_search: %s\n", err); return 1; }

    /* the candidates of a first generation, as stance_optimize samples them */
    stance_opt_config_default(&cfg);
    memcpy(cfg.x0, base->kp, sizeof base->kp);
    memcpy(cfg.x0 + STANCE_NGROUP, base->kd, sizeof base->kd);
    stance_cmaes_opts_default(&o);
    for (k = 0; k < STANCE_OPT_DIM; k++) lower[k] = 0;
    o.lambda = LAM;
    o.sigma0 = cfg.sigma0;
    o.lower = lower;
    es = stance_cmaes_create(STANCE_OPT_DIM, cfg.x0, &o, err, sizeof err);
    if (!es) { fprintf(stderr, "bench_search: %s\n", err); return 1; }
    stance_cmaes_ask(es, X);
    stance_cmaes_free(es);
    for (k = 0; k < LAM; k++) {
        stance_opt_controller(base, X + k * STANCE_OPT_DIM, &ctl[k]);
        jobs[k].ctl = &ctl[k];
    }
    for (nt = 1; nt <= 2; nt++) {
        stance_batch *p = stance_batch_create(sim, nt, err, sizeof err);
        if (!p) { fprintf(stderr, "bench_search: %s\n", err); return 1; }
        for (r = 0; r < REPS; r++) {
            double t0 = bench_now(), c0 = cpu_now();
            stance_batch_run(p, jobs, LAM, NULL, NULL, NULL);
            t_gen[nt - 1][r] = bench_now() - t0;
            cpu[nt - 1] += cpu_now() - c0;
            wall_sum[nt - 1] += t_gen[nt - 1][r];
        }
        stance_batch_free(p);
        qsort(t_gen[nt - 1], REPS, sizeof(double), bench_cmp);
    }
    for (k = 0; k < LAM; k++) {
        simulated += jobs[k].res.t_end;
        nstood += jobs[k].res.stood;
    }
    wall1 = t_gen[0][REPS / 2];
    wall2 = t_gen[1][REPS / 2];
    printf("bench_search: one generation, lambda %d, %g s runs (tau %g s, 270 deg, onset %g s), "
           "%d of %d stood, mean simulated %.3g s per run\n", LAM, st.duration,
           STANCE_OPT_TAU_FB + STANCE_OPT_TAU_TRANS, st.onset, nstood, LAM, simulated / LAM);
    printf("bench_search:   1 thread  %8.3f s per generation (%.1f simulated s per wall s)\n",
           wall1, simulated / wall1);
    printf("bench_search:   2 threads %8.3f s per generation, speed-up %.2f (CPU / wall %.2f; "
           "below 2 when other processes hold the cores)\n", wall2, wall1 / wall2,
           cpu[1] / wall_sum[1]);
    printf("bench_search:   a generation of runs that all stand 5 s: ~%.1f s on 1 thread "
           "(extrapolated at the same rate)\n", LAM * st.duration / (simulated / wall1));

    /* CMA-ES overhead: ask + tell, synthetic costs (a shifted ellipsoid) */
    for (r = 0; r < REPS; r++) {
        double t = 0;
        o.seed = (unsigned)r + 1;
        es = stance_cmaes_create(STANCE_OPT_DIM, cfg.x0, &o, err, sizeof err);
        if (!es) { fprintf(stderr, "bench_search: %s\n", err); return 1; }
        for (g = 0; g < 500; g++) {
            double t0 = bench_now();
            stance_cmaes_ask(es, X);
            t += bench_now() - t0;
            for (k = 0; k < LAM; k++) {
                int i;
                F[k] = 0;
                for (i = 0; i < STANCE_OPT_DIM; i++) {
                    double d = X[k * STANCE_OPT_DIM + i] - 0.3;
                    F[k] += pow(10.0, 3.0 * i / (STANCE_OPT_DIM - 1)) * d * d;
                }
            }
            t0 = bench_now();
            stance_cmaes_tell(es, F);
            t += bench_now() - t0;
        }
        stance_cmaes_free(es);
        t_es[r] = t / 500;
    }
    qsort(t_es, REPS, sizeof(double), bench_cmp);
    printf("bench_search:   CMA-ES ask + tell %.1f us per generation (%.2g of a 1-thread generation)\n",
           1e6 * t_es[REPS / 2], t_es[REPS / 2] / wall1);
    free(sim);
    free(jobs);
    free(ctl);
    free(base);
    stance_world_free(w);
    return 0;
}
