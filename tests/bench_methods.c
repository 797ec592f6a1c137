/* stance benchmark — the integration methods side by side, in one process, on the
 * shipped worlds: for each case a reference run (dopri5, rtol 1e-8, atol 1e-9), then
 * dopri5 at the default tolerances (the baseline of every ratio) and the other methods.
 * Per method: the wall time of an unrecorded 5 s run (median of 3), simulated seconds
 * per wall second, the ratio to dopri5, steps, evaluations, Jacobian preparations, and
 * the accuracy against the reference over the whole run, read every 10 ms: the largest
 * distance of the mass centre (mm), the largest error of any joint angle (rad) and the
 * relative error of J (Eq 9). The recorded runs take the same steps as the unrecorded
 * ones (dopri5 and ros34pw2 interpolate their rows; the fixed-step ros2 lands on them).
 *
 * The cases: the default controller (zero delay) at 270 deg on the default world (every
 * tendon compliant) and at 270 and 90 deg on the study's model (22 rigid tendons), and
 * one controller of the shipped 40 + 40 ms study (its setup.txt world); then the default
 * controller in 12 directions on the default world, with dopri5 at rtol 1e-9 beside the
 * methods as the measure of the reference's own accuracy; then 24 controllers of the
 * study (u_ff 4.97 and 6.39) the same way.
 * Run from the repository root (make bench); `bench_methods directions` runs the
 * 12-direction sweep alone, `bench_methods study` the study controllers alone. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "stance/control/controller.h"
#include "stance/dynamics/dynamics.h"
#include "stance/sim/setup.h"
#include "stance/sim/sim.h"
#include "stance/sim/stiff.h"
#include "stance/sim/world.h"

#define OUT_DT 0.01
#define MAX_ROWS 600
#define WALL_RUNS 3

typedef struct {
    int nrow, njoint;
    double com[MAX_ROWS][3];
    double q[MAX_ROWS][STANCE_MAX_COORD];
} trace;

static int record_row(void *ctx, const stance_run *r)
{
    trace *tr = ctx;
    const stance_sim *s = r->s;
    double vcom[3];
    int j;
    if (tr->nrow >= MAX_ROWS) return 0;
    stance_com(s->m, r->d, tr->com[tr->nrow], vcom);
    for (j = 0; j < s->njoint; j++) tr->q[tr->nrow][j] = r->y[s->joint_dof[j]];
    tr->njoint = s->njoint;
    tr->nrow++;
    return 0;
}

typedef struct {
    const char *name;
    int method;
    double rtol, atol, h;
} method_case;

static const method_case methods[] = {
    { "dopri5 rtol 1e-4", STANCE_INT_DOPRI5, 1e-4, 1e-5, 0.0 },
    { "ros34pw2 rtol 1e-3", STANCE_INT_ROS3, 1e-3, 1e-4, 0.0 },
    { "ros34pw2 rtol 3e-4", STANCE_INT_ROS3, 3e-4, 3e-5, 0.0 },
    { "ros34pw2 rtol 1e-4", STANCE_INT_ROS3, 1e-4, 1e-5, 0.0 },
    { "ros2 1 ms", STANCE_INT_ROS2, 1e-4, 1e-5, STANCE_ROS2_STEP },
};
#define NMETHOD (int)(sizeof methods / sizeof methods[0])

/* one run of s with method mc; rows into tr if tr; the result and the Jacobian
 * preparations */
static int run_once(stance_sim *s, const method_case *mc, trace *tr, stance_result *res,
                    long *nwprep)
{
    char err[STANCE_ERR_MAX];
    stance_run *r;
    s->method = mc->method;
    s->rtol = mc->rtol;
    s->atol = mc->atol;
    s->h = mc->h;
    s->hmax = 0.0;
    s->output_dt = tr ? OUT_DT : 0.0;
    if (stance_sim_prepare(s, err, sizeof err)) {
        fprintf(stderr, "bench_methods: %s\n", err);
        return -1;
    }
    r = stance_run_create(s);
    if (!r) return -1;
    stance_run_reset(r);
    if (tr) {
        tr->nrow = 0;
        r->record = record_row;
        r->record_ctx = tr;
    }
    stance_run_simulate(r, res);
    if (nwprep) *nwprep = r->it->nwprep;
    stance_run_free(r);
    return 0;
}

/* the largest distance of the mass centre (m) and the largest joint-angle error (rad)
 * of tr against ref over the rows both have; returns that number of rows */
static int trace_error(const trace *tr, const trace *ref, double *dcom, double *dq)
{
    int i, j, n = tr->nrow < ref->nrow ? tr->nrow : ref->nrow;
    *dcom = *dq = 0.0;
    for (i = 0; i < n; i++) {
        double d2 = 0.0;
        for (j = 0; j < 3; j++) d2 += (tr->com[i][j] - ref->com[i][j]) * (tr->com[i][j] - ref->com[i][j]);
        if (sqrt(d2) > *dcom) *dcom = sqrt(d2);
        for (j = 0; j < tr->njoint; j++)
            if (fabs(tr->q[i][j] - ref->q[i][j]) > *dq) *dq = fabs(tr->q[i][j] - ref->q[i][j]);
    }
    return n;
}

/* the world of model on the shipped contact and posture, or of a study's setup.txt where
 * it names them; NULL with a message */
static stance_world *world_load(const char *model, const char *setup_file)
{
    const char *limits = NULL, *contact = "params/contact";
    const char *posture = "params/posture/quiet_stance.txt";
    char err[STANCE_ERR_MAX];
    stance_setup su;
    stance_world *w;
    if (setup_file) {
        if (stance_setup_read(setup_file, &su, err, sizeof err) < 0) {
            fprintf(stderr, "bench_methods: %s\n", err);
            return NULL;
        }
        if (su.has[STANCE_SETUP_MODEL]) model = su.path[STANCE_SETUP_MODEL];
        if (su.has[STANCE_SETUP_LIMITS]) limits = su.path[STANCE_SETUP_LIMITS];
        if (su.has[STANCE_SETUP_CONTACT]) contact = su.path[STANCE_SETUP_CONTACT];
        if (su.has[STANCE_SETUP_POSTURE]) posture = su.path[STANCE_SETUP_POSTURE];
    }
    w = stance_world_load(model, limits, contact, posture, err, sizeof err);
    if (!w) fprintf(stderr, "bench_methods: %s\n", err);
    return w;
}

/* one recorded run of s with mc against the reference (ref, rref): the errors e = CoM
 * (mm), joint angle (rad), J (relative); 1 if its verdict is the reference's, 0 if not,
 * -1 if it could not run */
static int compare_run(stance_sim *s, const method_case *mc, const trace *ref,
                       const stance_result *rref, trace *tr, stance_result *res, double e[3])
{
    double dcom, dq;
    int n;
    if (run_once(s, mc, tr, res, NULL)) return -1;
    n = trace_error(tr, ref, &dcom, &dq);
    e[0] = 1e3 * dcom;
    e[1] = dq;
    e[2] = fabs(res->j / rref->j - 1.0);
    return res->stood == rref->stood && n == ref->nrow;
}

static int one_case(const char *label, const char *model, const char *setup_file,
                    const char *ctl_file, double direction)
{
    char err[STANCE_ERR_MAX];
    stance_world *w = NULL;
    stance_controller *ctl = malloc(sizeof *ctl);
    stance_sim_settings st;
    stance_sim *s = NULL;
    trace *ref = malloc(sizeof *ref), *tr = malloc(sizeof *tr);
    stance_result rref, res;
    double base_wall = 0.0;
    int k, status = -1;
    if (!ctl || !ref || !tr || !(w = world_load(model, setup_file))) goto done;
    if (stance_controller_load(ctl_file, w->m, ctl, err, sizeof err)) {
        fprintf(stderr, "bench_methods: %s\n", err);
        goto done;
    }
    stance_sim_settings_default(&st);
    st.direction_deg = direction;
    s = stance_world_sim(w, ctl, &st, err, sizeof err);
    if (!s) { fprintf(stderr, "bench_methods: %s\n", err); goto done; }
    {
        method_case refm = { "reference", STANCE_INT_DOPRI5, 1e-8, 1e-9, 0.0 };
        if (run_once(s, &refm, ref, &rref, NULL)) goto done;
    }
    printf("\n%s: %s, %g deg; reference dopri5 rtol 1e-8: %s at %.3g s, J %.9g, %ld steps\n",
           label, ctl_file, direction, rref.stood ? "stands" : "falls", rref.t_end, rref.j,
           rref.steps);
    printf("  %-20s %8s %7s %6s %6s %7s %6s %8s %9s %9s\n", "method", "wall s", "x real",
           "ratio", "steps", "evals", "W", "CoM mm", "joint rad", "J rel");
    for (k = 0; k < NMETHOD; k++) {
        double walls[WALL_RUNS], wall, e[3];
        long nw;
        int i, v;
        for (i = 0; i < WALL_RUNS; i++) {
            if (run_once(s, &methods[k], NULL, &res, &nw)) goto done;
            walls[i] = res.wall_s;
        }
        qsort(walls, WALL_RUNS, sizeof walls[0], bench_cmp);
        wall = walls[WALL_RUNS / 2];
        if (k == 0) base_wall = wall;
        if ((v = compare_run(s, &methods[k], ref, &rref, tr, &res, e)) < 0) goto done;
        printf("  %-20s %8.3f %7.1f %6.2f %6ld %7ld %6ld %8.3f %9.2e %9.2e%s\n", methods[k].name,
               wall, res.t_end / wall, base_wall / wall, res.steps, res.evaluations, nw,
               e[0], e[1], e[2], v ? "" : "  (verdict differs)");
    }
    status = 0;
done:
    free(s);
    free(ctl);
    free(ref);
    free(tr);
    stance_world_free(w);
    return status;
}

/* The default controller in 12 directions on the default world: per direction the
 * reference (dopri5 rtol 1e-8), how far dopri5 at rtol 1e-9 is from it (the reference's
 * own accuracy: below it no method can be judged), and each method's errors and wall
 * time of one run. */
static const method_case sweep_methods[] = {
    { "dopri5 rtol 1e-9", STANCE_INT_DOPRI5, 1e-9, 1e-10, 0.0 },
    { "dopri5 rtol 1e-4", STANCE_INT_DOPRI5, 1e-4, 1e-5, 0.0 },
    { "ros34pw2 rtol 1e-3", STANCE_INT_ROS3, 1e-3, 1e-4, 0.0 },
    { "ros34pw2 rtol 1e-4", STANCE_INT_ROS3, 1e-4, 1e-5, 0.0 },
};
#define NSWEEP (int)(sizeof sweep_methods / sizeof sweep_methods[0])

static int directions_sweep(const char *model, const char *ctl_file)
{
    char err[STANCE_ERR_MAX];
    stance_world *w = world_load(model, NULL);
    stance_controller *ctl = malloc(sizeof *ctl);
    trace *ref = malloc(sizeof *ref), *tr = malloc(sizeof *tr);
    double worst[NSWEEP][3], wall_sum[NSWEEP];
    int d, k, status = -1;
    memset(worst, 0, sizeof worst);
    memset(wall_sum, 0, sizeof wall_sum);
    if (!w || !ctl || !ref || !tr) goto done;
    if (stance_controller_load(ctl_file, w->m, ctl, err, sizeof err)) {
        fprintf(stderr, "bench_methods: %s\n", err);
        goto done;
    }
    printf("\n12 directions: %s on %s; errors against dopri5 rtol 1e-8 over the 5 s\n", ctl_file, model);
    printf("  %5s %-20s %8s %7s %8s %9s %9s\n", "deg", "method", "wall s", "steps", "CoM mm",
           "joint rad", "J rel");
    for (d = 0; d < 12; d++) {
        stance_sim_settings st;
        stance_sim *s;
        stance_result rref, res;
        method_case refm = { "reference", STANCE_INT_DOPRI5, 1e-8, 1e-9, 0.0 };
        stance_sim_settings_default(&st);
        st.direction_deg = 30.0 * d;
        s = stance_world_sim(w, ctl, &st, err, sizeof err);
        if (!s) { fprintf(stderr, "bench_methods: %s\n", err); goto done; }
        if (run_once(s, &refm, ref, &rref, NULL)) { free(s); goto done; }
        printf("  %5.0f %-20s %8s %7ld %8s %9s %9s  %s, J %.6g\n", st.direction_deg, "reference", "",
               rref.steps, "", "", "", rref.stood ? "stands" : "falls", rref.j);
        for (k = 0; k < NSWEEP; k++) {
            double e[3];
            int v, j;
            if ((v = compare_run(s, &sweep_methods[k], ref, &rref, tr, &res, e)) < 0) { free(s); goto done; }
            for (j = 0; j < 3; j++)
                if (e[j] > worst[k][j]) worst[k][j] = e[j];
            wall_sum[k] += res.wall_s;
            printf("  %5s %-20s %8.3f %7ld %8.3f %9.2e %9.2e%s\n", "", sweep_methods[k].name,
                   res.wall_s, res.steps, e[0], e[1], e[2], v ? "" : "  (verdict differs)");
        }
        free(s);
    }
    printf("  worst of 12 (mean wall s): ");
    for (k = 0; k < NSWEEP; k++)
        printf("%s%s CoM %.3f mm, joint %.2e rad, J %.2e (%.3f s)", k ? "; " : "",
               sweep_methods[k].name, worst[k][0], worst[k][1], worst[k][2], wall_sum[k] / 12.0);
    printf("\n");
    status = 0;
done:
    free(ctl);
    free(ref);
    free(tr);
    stance_world_free(w);
    return status;
}

/* Controllers of the shipped 40 + 40 ms study (u_ff 4.97 and 6.39, 12 directions each)
 * on its world: per controller the reference (dopri5 rtol 1e-8), dopri5 at rtol 1e-9 (the
 * reference's own spread), and each method's errors, evaluations and wall time. Summary
 * per method: the verdicts it shares with the reference, and the worst errors apart for
 * the backward and sideways translations (0 and 180-330 deg) and the forward ones
 * (30-150 deg), where a small error grows the most (the study's own method, dopri5 at
 * rtol 1e-4, ends up to 58 mm from the reference there). */
static const method_case study_methods[] = {
    { "dopri5 rtol 1e-9", STANCE_INT_DOPRI5, 1e-9, 1e-10, 0.0 },
    { "dopri5 rtol 1e-4", STANCE_INT_DOPRI5, 1e-4, 1e-5, 0.0 },
    { "ros34pw2 rtol 1e-3", STANCE_INT_ROS3, 1e-3, 1e-4, 0.0 },
    { "ros34pw2 rtol 3e-4", STANCE_INT_ROS3, 3e-4, 3e-5, 0.0 },
    { "ros34pw2 rtol 1e-4", STANCE_INT_ROS3, 1e-4, 1e-5, 0.0 },
};
#define NSTUDY (int)(sizeof study_methods / sizeof study_methods[0])

static int study_sweep(const char *study)
{
    static const char *const uffs[] = { "4.97", "6.39" };
    char err[STANCE_ERR_MAX], path[512];
    stance_world *w = NULL;
    stance_controller *ctl = malloc(sizeof *ctl);
    trace *ref = malloc(sizeof *ref), *tr = malloc(sizeof *tr);
    double worst[2][NSTUDY][3], wall_sum[NSTUDY];
    long evals[NSTUDY];
    int same[NSTUDY], u, d, k, status = -1;
    memset(worst, 0, sizeof worst);
    memset(wall_sum, 0, sizeof wall_sum);
    memset(evals, 0, sizeof evals);
    memset(same, 0, sizeof same);
    snprintf(path, sizeof path, "%s/setup.txt", study);
    if (!ctl || !ref || !tr || !(w = world_load("params/model/gait2392_70", path))) goto done;
    printf("\n24 study controllers (%s, u_ff 4.97 and 6.39, 12 directions); errors against dopri5 "
           "rtol 1e-8 over the 5 s\n", study);
    printf("  %4s %4s %-20s %8s %7s %8s %9s %9s\n", "uff", "deg", "method", "wall s", "evals",
           "CoM mm", "joint rad", "J rel");
    for (u = 0; u < 2; u++)
        for (d = 0; d < 12; d++) {
            stance_sim_settings st;
            stance_sim *s;
            stance_result rref, res;
            method_case refm = { "reference", STANCE_INT_DOPRI5, 1e-8, 1e-9, 0.0 };
            double e[NSTUDY][3];
            int v[NSTUDY], fwd = d >= 1 && d <= 5, j;
            snprintf(path, sizeof path, "%s/uff_balanced_n%s/%d/best.txt", study, uffs[u], 30 * d);
            if (stance_controller_load(path, w->m, ctl, err, sizeof err)) {
                fprintf(stderr, "bench_methods: %s\n", err);
                goto done;
            }
            stance_sim_settings_default(&st);
            st.direction_deg = 30.0 * d;
            s = stance_world_sim(w, ctl, &st, err, sizeof err);
            if (!s) { fprintf(stderr, "bench_methods: %s\n", err); goto done; }
            if (run_once(s, &refm, ref, &rref, NULL)) { free(s); goto done; }
            printf("  %4s %4d %-20s %8s %7ld %8s %9s %9s  %s, J %.6g\n", uffs[u], 30 * d, "reference",
                   "", rref.evaluations, "", "", "", rref.stood ? "stands" : "falls", rref.j);
            for (k = 0; k < NSTUDY; k++) {
                if ((v[k] = compare_run(s, &study_methods[k], ref, &rref, tr, &res, e[k])) < 0) {
                    free(s);
                    goto done;
                }
                same[k] += v[k];
                for (j = 0; j < 3; j++)
                    if (e[k][j] > worst[fwd][k][j]) worst[fwd][k][j] = e[k][j];
                evals[k] += res.evaluations;
                wall_sum[k] += res.wall_s;
                printf("  %4s %4s %-20s %8.3f %7ld %8.3f %9.2e %9.2e%s\n", "", "", study_methods[k].name,
                       res.wall_s, res.evaluations, e[k][0], e[k][1], e[k][2],
                       v[k] ? "" : "  (verdict differs)");
            }
            free(s);
        }
    for (k = 0; k < NSTUDY; k++)
        printf("  %-20s verdicts as the reference's %2d of 24; 0, 180-330 deg: CoM %.3f mm, joint %.2e rad, "
               "J %.2e; 30-150 deg: CoM %.3f mm, joint %.2e rad, J %.2e; mean %ld evaluations, %.3f s\n",
               study_methods[k].name, same[k], worst[0][k][0], worst[0][k][1], worst[0][k][2],
               worst[1][k][0], worst[1][k][1], worst[1][k][2], evals[k] / 24, wall_sum[k] / 24.0);
    status = 0;
done:
    free(ctl);
    free(ref);
    free(tr);
    stance_world_free(w);
    return status;
}

int main(int argc, char **argv)
{
    const char *study = "params/study/knee_limit/paper_40";
    char setup[512], ctl[512];
    if (argc > 1 && !strcmp(argv[1], "directions"))   /* the 12-direction sweep alone */
        return directions_sweep("params/model/gait2392_70", "params/controller/default.txt") ? 1 : 0;
    if (argc > 1 && !strcmp(argv[1], "study"))        /* the study controllers alone */
        return study_sweep(study) ? 1 : 0;
    printf("bench_methods: 5 s runs, one core; ratio = dopri5 wall / method wall (same process)\n");
    if (one_case("default world (every tendon compliant)", "params/model/gait2392_70", NULL,
                 "params/controller/default.txt", 270.0))
        return 1;
    if (one_case("22 rigid tendons (the study's model)", "params/model/gait2392_70_rigid22", NULL,
                 "params/controller/default.txt", 270.0)
        || one_case("22 rigid tendons (the study's model)", "params/model/gait2392_70_rigid22", NULL,
                    "params/controller/default.txt", 90.0))
        return 1;
    snprintf(setup, sizeof setup, "%s/setup.txt", study);
    snprintf(ctl, sizeof ctl, "%s/uff_balanced_n4.97/300/best.txt", study);
    if (one_case("study 40 + 40 ms", "params/model/gait2392_70", setup, ctl, 300.0)) return 1;
    if (study_sweep(study)) return 1;
    return directions_sweep("params/model/gait2392_70", "params/controller/default.txt") ? 1 : 0;
}
