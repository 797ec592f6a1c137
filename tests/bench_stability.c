/* Benchmark of the growth-rate analysis (src/analysis/stability.c) against an ordinary run of the
 * same length: the knee-limit study's uniform gains (kp 3, kd 0.3) with the balanced
 * u_ff ||u_ff||^2 = 2.01, both of the study's model (22 rigid tendons), unperturbed, at
 * zero delay and at 40 + 40 ms; one core. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stance/sim/world.h"
#include "stance/analysis/stability.h"

int main(void)
{
    char err[STANCE_ERR_MAX];
    stance_world *w = stance_world_load("params/model/gait2392_70_rigid22",
                                        "params/limits/demers2017.txt", "params/contact",
                                        "params/posture/knee_limit.txt",
                                        err, sizeof err);
    stance_controller c;
    stance_sim_settings st;
    stance_growth_opts o;
    stance_stability *an = malloc(sizeof *an);
    const double delays[2] = { 0.0, 0.04 };
    int k, rc = 1;
    if (!w || !an) { fprintf(stderr, "bench_stability: %s\n", w ? "out of memory" : err); goto out; }
    if (stance_controller_load("params/study/knee_limit/template_uniform_k3.txt", w->m, &c, err,
                               sizeof err)) {
        fprintf(stderr, "bench_stability: %s\n", err);
        goto out;
    }
    stance_growth_defaults(&o);
    printf("bench_stability: growth rate over %g s (eps %g, segment %g s) against an ordinary "
           "unperturbed run of %g s, one core\n", o.duration, o.eps, o.segment, o.duration);
    for (k = 0; k < 2; k++) {
        stance_sim *s;
        stance_run *r;
        stance_result res;
        c.tau_fb = c.tau_trans = delays[k];
        stance_sim_settings_default(&st);
        st.perturbed = 0;
        st.duration = o.duration;
        s = stance_world_sim(w, &c, &st, err, sizeof err);
        r = s ? stance_run_create(s) : NULL;
        if (!r) { fprintf(stderr, "bench_stability: %s\n", s ? "out of memory" : err); free(s); goto out; }
        if (stance_stability_analyze(r, &o, 1, 1e-3, an, err, sizeof err)) {
            fprintf(stderr, "bench_stability: %s\n", err);
            stance_run_free(r);
            free(s);
            goto out;
        }
        stance_run_reset(r);
        stance_run_simulate(r, &res);
        printf("  delay %2.0f + %2.0f ms: rate %.4g 1/s; analysis %.3f s wall (%ld steps, %ld "
               "evaluations, %.3g simulated s per wall s); ordinary run %.3f s wall (%ld steps, "
               "%ld evaluations)\n", 1e3 * delays[k], 1e3 * delays[k], an->g.rate, an->wall_s,
               an->steps, an->evaluations, o.duration / an->wall_s, res.wall_s, res.steps,
               res.evaluations);
        stance_run_free(r);
        free(s);
    }
    rc = 0;
out:
    free(an);
    stance_world_free(w);
    return rc;
}
