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
 * one controller of the shipped 40 + 40 ms study (its setup.txt world).
 * Run from the repository root (make bench). */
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

static int one_case(const char *label, const char *model, const char *setup_file,
                    const char *ctl_file, double direction)
{
    const char *limits = NULL, *contact = "params/contact";
    const char *posture = "params/posture/quiet_stance.txt";
    char err[STANCE_ERR_MAX];
    stance_setup su;
    stance_world *w = NULL;
    stance_controller *ctl = malloc(sizeof *ctl);
    stance_sim_settings st;
    stance_sim *s = NULL;
    trace *ref = malloc(sizeof *ref), *tr = malloc(sizeof *tr);
    stance_result rref, res;
    double base_wall = 0.0;
    int k, status = -1;
    if (!ctl || !ref || !tr) goto done;
    if (setup_file) {
        if (stance_setup_read(setup_file, &su, err, sizeof err) < 0) {
            fprintf(stderr, "bench_methods: %s\n", err);
            goto done;
        }
        if (su.has[STANCE_SETUP_MODEL]) model = su.path[STANCE_SETUP_MODEL];
        if (su.has[STANCE_SETUP_LIMITS]) limits = su.path[STANCE_SETUP_LIMITS];
        if (su.has[STANCE_SETUP_CONTACT]) contact = su.path[STANCE_SETUP_CONTACT];
        if (su.has[STANCE_SETUP_POSTURE]) posture = su.path[STANCE_SETUP_POSTURE];
    }
    w = stance_world_load(model, limits, contact, posture, err, sizeof err);
    if (!w || stance_controller_load(ctl_file, w->m, ctl, err, sizeof err)) {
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
        double walls[WALL_RUNS], wall, dcom = 0.0, dq = 0.0;
        long nw;
        int i, j, n;
        for (i = 0; i < WALL_RUNS; i++) {
            if (run_once(s, &methods[k], NULL, &res, &nw)) goto done;
            walls[i] = res.wall_s;
        }
        qsort(walls, WALL_RUNS, sizeof walls[0], bench_cmp);
        wall = walls[WALL_RUNS / 2];
        if (k == 0) base_wall = wall;
        if (run_once(s, &methods[k], tr, &res, NULL)) goto done;
        n = tr->nrow < ref->nrow ? tr->nrow : ref->nrow;
        for (i = 0; i < n; i++) {
            double d2 = 0.0;
            for (j = 0; j < 3; j++) d2 += (tr->com[i][j] - ref->com[i][j]) * (tr->com[i][j] - ref->com[i][j]);
            if (sqrt(d2) > dcom) dcom = sqrt(d2);
            for (j = 0; j < tr->njoint; j++)
                if (fabs(tr->q[i][j] - ref->q[i][j]) > dq) dq = fabs(tr->q[i][j] - ref->q[i][j]);
        }
        printf("  %-20s %8.3f %7.1f %6.2f %6ld %7ld %6ld %8.3f %9.2e %9.2e%s\n", methods[k].name,
               wall, res.t_end / wall, base_wall / wall, res.steps, res.evaluations, nw,
               1e3 * dcom, dq, fabs(res.j / rref.j - 1.0),
               res.stood == rref.stood && n == ref->nrow ? "" : "  (verdict differs)");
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

int main(void)
{
    const char *study = "params/study/knee_limit/paper_40";
    char setup[512], ctl[512];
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
    return 0;
}
