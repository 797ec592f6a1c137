/* stance benchmark — one simulation of the perturbed stance on the shipped defaults
 * (model params/model/gait2392_70, contact params/contact, posture
 * params/posture/quiet_stance.txt, controller params/controller/default.txt if present,
 * else zero-delay-p2d2.txt; 270 deg at 0.5 s, 5 s, dopri5 rtol 1e-4 atol 1e-5, as
 * `stance simulate`), one core, no recording: wall time, time reached (the model may
 * fall early), integrator steps, derivative evaluations, simulated seconds per wall
 * second. Then the cost of one derivative evaluation stage by stage, at the initial
 * standing state (t = 0, at rest): each stage timed alone with clock_gettime over many
 * repetitions, median of 7 runs, in microseconds. Run from the repository root. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "bench.h"
#include "stance/contact/contact.h"
#include "stance/control/controller.h"
#include "stance/muscle/muscle.h"
#include "stance/muscle/path.h"
#include "stance/sim/perturb.h"
#include "stance/sim/posture.h"
#include "stance/sim/sim.h"
#include "stance/sim/stiff.h"

#define RUNS 7
#define MIN_RUN_S 0.02     /* each timed run lasts at least this long */

enum { ST_KIN, ST_PATHS, ST_CTL, ST_MUSCLES, ST_APPLY, ST_CONTACT, ST_ABA, ST_DERIV,
       ST_WPREP, ST_WREUSE, ST_WSOLVE, NST };
static const char *const stage_name[NST] = {
    "kinematics", "paths (L, dL/dt)", "controller", "muscles (+ activation)",
    "path forces", "contact", "ABA (incl. its kinematics)", "whole derivative",
    "W prepare, J afresh", "W prepare, J reused", "W solve"
};

/* one repetition of a stage at the run's current state */
static void stage(stance_run *r, int st, double *sink)
{
    const stance_sim *s = r->s;
    const stance_model *m = s->m;
    stance_data *d = r->d;
    double F[STANCE_MAX_MTU], act[STANCE_MAX_MTU];
    stance_plane pl;
    int i;
    switch (st) {
    case ST_KIN:
        stance_kinematics(m, d);
        *sink += d->xpos[1][1];
        break;
    case ST_PATHS:
        stance_paths_eval(m, d, r->geom, r->lmt, r->vmt);
        *sink += r->lmt[0];
        break;
    case ST_CTL:
        stance_controller_eval(&s->ctl, r->lmt, r->vmt, s->L0, r->u);
        *sink += r->u[0];
        break;
    case ST_MUSCLES:
        for (i = 0; i < m->nmtu; i++) {
            double a = r->y[2 * m->nq + i], lm = s->lmadr[i] >= 0 ? r->y[s->lmadr[i]] : 0.0;
            stance_muscle_curves c;
            stance_sim_curves(s, i, &c);
            stance_muscle_eval_forces(&s->mus[i], &c, r->lmt[i], r->vmt[i], a, lm, &r->mo[i]);
            act[i] = stance_activation_deriv(&s->mus[i], a, r->u[i]);
        }
        *sink += r->mo[0].tendon_force + act[0];
        break;
    case ST_APPLY:
        for (i = 0; i < m->nmtu; i++) F[i] = r->mo[i].tendon_force;
        memset(d->fext, 0, sizeof d->fext);
        memset(d->tau, 0, sizeof d->tau);
        stance_paths_apply(m, r->geom, F, d->fext, d->tau);
        *sink += d->fext[1][4];
        break;
    case ST_CONTACT:
        memset(&pl, 0, sizeof pl);
        pl.pos[1] = s->floor_y;
        stance_contact_apply(m, s->contact, &pl, d, NULL);
        *sink += d->fext[5][4];
        break;
    case ST_ABA:
        stance_aba(m, d);
        *sink += d->qdd[0];
        break;
    case ST_WPREP:
    case ST_WREUSE: {
        /* afresh: the reuse forgotten; reused: at a new t each time, so that J is
         * computed afresh once in STANCE_STIFF_REUSE prepares */
        static double dt = 0.0;
        double ft[2 * STANCE_MAX_COORD + 2 * STANCE_MAX_MTU];
        memset(ft, 0, (size_t)s->ny * sizeof *ft);
        if (st == ST_WPREP) stance_stiff_reset(r->stiff);
        dt += 1e-12;
        stance_stiff_prepare(r, r->t + dt, r->y, 1e-3, ft);
        *sink += ft[m->nq];
        break;
    }
    case ST_WSOLVE:
        memcpy(r->dydt, r->y, (size_t)s->ny * sizeof *r->dydt);
        stance_stiff_solve(r, r->dydt);
        *sink += r->dydt[m->nq];
        break;
    default:
        stance_sim_deriv(r, r->t, r->y, r->dydt);
        *sink += r->dydt[0];
        break;
    }
}

/* median over RUNS of the microseconds per repetition of stage st */
static double time_stage(stance_run *r, int st, double *sink)
{
    double t[RUNS], t0;
    long reps = 1, k;
    int run;
    /* calibrate: double the repetitions until one run lasts MIN_RUN_S */
    for (;;) {
        t0 = bench_now();
        for (k = 0; k < reps; k++) stage(r, st, sink);
        if (bench_now() - t0 >= MIN_RUN_S || reps > (1L << 26)) break;
        reps *= 2;
    }
    for (run = 0; run < RUNS; run++) {
        t0 = bench_now();
        for (k = 0; k < reps; k++) stage(r, st, sink);
        t[run] = (bench_now() - t0) / (double)reps * 1e6;
    }
    qsort(t, RUNS, sizeof t[0], bench_cmp);
    return t[RUNS / 2];
}

/* a recorder that only counts its rows */
static int count_row(void *ctx, const stance_run *r)
{
    (void)r;
    ++*(long *)ctx;
    return 0;
}

int main(void)
{
    const char *model_dir = "params/model/gait2392_70", *contact_dir = "params/contact";
    const char *posture = "params/posture/quiet_stance.txt";
    const char *ctl_file = "params/controller/default.txt";
    char err[STANCE_ERR_MAX];
    struct stat fst;
    stance_model *m;
    stance_contact *c = NULL;
    stance_muscle_params *mus = NULL;
    stance_sim *s = NULL;
    stance_run *r = NULL;
    stance_result res;
    double us[NST], sink = 0.0, sum = 0.0;
    int i, status = 1;

    if (stat(ctl_file, &fst) != 0) ctl_file = "params/controller/zero-delay-p2d2.txt";
    m = stance_model_load(model_dir, err, sizeof err);
    if (!m) { fprintf(stderr, "bench_sim: %s\n", err); return 1; }
    c = stance_contact_load(contact_dir, err, sizeof err);
    s = calloc(1, sizeof *s);
    mus = calloc((size_t)m->nmtu, sizeof *mus);
    if (!c || !s || !mus) { fprintf(stderr, "bench_sim: %s\n", c ? "out of memory" : err); goto done; }
    for (i = 0; i < m->nmtu; i++)
        if (stance_muscle_params_build(m, i, &mus[i], err, sizeof err)) {
            fprintf(stderr, "bench_sim: muscle %s: %s\n", m->mtu_name[i], err);
            goto done;
        }
    if (stance_controller_load(ctl_file, m, &s->ctl, err, sizeof err)
        || stance_posture_load(posture, m, s->q0, &s->floor_y, err, sizeof err)) {
        fprintf(stderr, "bench_sim: %s\n", err);
        goto done;
    }
    s->m = m;
    s->mus = mus;
    s->contact = c;
    stance_perturb_paper(&s->pert, 270.0, 0.5);
    s->duration = 5.0;
    s->method = STANCE_INT_DOPRI5;
    s->rtol = 1e-4;
    s->atol = 1e-5;
    s->output_dt = 0.0;
    if (stance_sim_prepare(s, err, sizeof err)) { fprintf(stderr, "bench_sim: %s\n", err); goto done; }
    r = stance_run_create(s);
    if (!r) { fprintf(stderr, "bench_sim: out of memory\n"); goto done; }

    /* the simulation */
    stance_run_reset(r);
    stance_run_simulate(r, &res);
    printf("bench_sim: %s, %d dof, %d muscles (%d elastic tendons), state %d; controller %s\n",
           m->name, m->nq, m->nmtu, s->nlm, s->ny, ctl_file);
    printf("  5 s at 270 deg, dopri5 rtol 1e-4 atol 1e-5, one core:\n");
    printf("  reached t_end %.4g s (%s%s), wall %.4g s, %.4g simulated s per wall s\n",
           res.t_end, res.stood ? "stood" : "fell", res.blowup ? ", numerical blow-up" : "",
           res.wall_s, res.wall_s > 0 ? res.t_end / res.wall_s : 0.0);
    printf("  %ld steps (%ld rejected), %ld derivative evaluations (+ kinematics and paths\n"
           "  after each accepted step, for the delay line): %.3g us of wall time per evaluation\n",
           res.steps, res.rejected, res.evaluations,
           res.evaluations ? 1e6 * res.wall_s / (double)res.evaluations : 0.0);

    /* the same run recorded every 1 ms (as stance evaluate does): DOPRI5's rows are
     * interpolated, so the steps are the unrecorded run's; the cost is one full
     * evaluation per row (stance_run_sync) */
    {
        stance_run *r1 = stance_run_create(s);
        stance_result res1;
        long rows = 0;
        if (!r1) { fprintf(stderr, "bench_sim: out of memory\n"); goto done; }
        s->output_dt = 0.001;
        stance_run_reset(r1);
        r1->record = count_row;
        r1->record_ctx = &rows;
        stance_run_simulate(r1, &res1);
        printf("  recorded every 1 ms: wall %.4g s (%.2fx unrecorded), %ld rows; %ld steps, %ld\n"
               "  evaluations (%s the unrecorded run's)\n", res1.wall_s,
               res.wall_s > 0 ? res1.wall_s / res.wall_s : 0.0, rows, res1.steps, res1.evaluations,
               res1.steps == res.steps && res1.evaluations == res.evaluations && res1.j == res.j
                   ? "as" : "NOT as");
        s->output_dt = 0.0;
        stance_run_free(r1);
    }

    /* the same run with ROS2 at its default fixed step (stiff.h) */
    {
        stance_run *r2;
        stance_result res2;
        s->method = STANCE_INT_ROS2;
        s->h = STANCE_ROS2_STEP;
        r2 = stance_run_create(s);
        if (!r2) { fprintf(stderr, "bench_sim: out of memory\n"); goto done; }
        stance_run_reset(r2);
        stance_run_simulate(r2, &res2);
        printf("  the same with ros2, fixed %g ms steps (the floor implicit): wall %.4g s, %.4g\n"
               "  simulated s per wall s (%.2fx dopri5); %ld steps, %ld evaluations, %.3g us per step;\n"
               "  J_pos %.6g vs %.6g, %s\n",
               1e3 * STANCE_ROS2_STEP, res2.wall_s, res2.wall_s > 0 ? res2.t_end / res2.wall_s : 0.0,
               res2.wall_s > 0 ? res.wall_s / res2.wall_s : 0.0, res2.steps, res2.evaluations,
               res2.steps ? 1e6 * res2.wall_s / (double)res2.steps : 0.0, res2.j_pos, res.j_pos,
               res2.stood ? "stood" : "fell");
        stance_run_free(r2);
        s->method = STANCE_INT_DOPRI5;
        s->h = 0.0;
    }

    /* the stages at the standing state; the linearly implicit methods' W with a
     * workspace of their own */
    s->method = STANCE_INT_ROS3;            /* the workspace of ros34pw2: J with the muscles */
    r->stiff = stance_stiff_create(s);
    s->method = STANCE_INT_DOPRI5;
    if (!r->stiff) { fprintf(stderr, "bench_sim: out of memory\n"); goto done; }
    stance_run_reset(r);
    stance_run_sync(r);
    for (i = 0; i < NST; i++) {
        stance_run_sync(r);            /* every stage starts from the same consistent state */
        if (i == ST_WSOLVE) stance_stiff_prepare(r, r->t, r->y, 1e-3, r->dydt);
        us[i] = time_stage(r, i, &sink);
    }
    printf("  one derivative evaluation at the initial standing state, us (median of %d):\n", RUNS);
    for (i = 0; i < NST; i++) {
        if (i == ST_WPREP) printf("  once per step of ros34pw2 (J: the floor, the muscles, M; the LU of W):\n");
        printf("    %-28s %9.2f\n", stage_name[i], us[i]);
        if (i < ST_DERIV) sum += us[i];
    }
    printf("    %-28s %9.2f   (ABA - kinematics)\n", "ABA alone", us[ST_ABA] - us[ST_KIN]);
    printf("    %-28s %9.2f   (more than the whole: the ABA stage here includes kinematics,\n"
           "    %-28s             which stance_sim_deriv computes once)\n", "sum of the stages", sum, "");
    if (sink == 12345.6789) printf("%g\n", sink);   /* keep the results alive */
    status = 0;
done:
    stance_run_free(r);
    free(s);
    free(mus);
    stance_contact_free(c);
    stance_model_free(m);
    return status;
}
