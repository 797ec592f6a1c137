/* Tests of one simulation of the perturbed stance, against independent computations:
 * the objective's J_pos against a trapezoidal integral of recorded joint angles, J_fail
 * against Eq 10 from the fall time, the fall criterion against the recorded mass-center
 * height; the initial state (floor carries the weight, muscles in equilibrium);
 * convergence (tightening the tolerance changes the trajectory by less than a bound);
 * determinism; that recording (DOPRI5: interpolated rows) leaves the run's bits as they
 * are unrecorded, and that its rows match a run whose steps land on them; that the
 * accepted state's kinematics and paths, reused from the last evaluation when it was at
 * that state, equal a fresh computation bit for bit (and are recomputed when it was
 * not); and that the
 * shipped zero-delay controller stands 5 s unperturbed. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "world70.h"
#include "stance/dynamics/dynamics.h"
#include "stance/muscle/path.h"
#include "stance/sim/posture.h"
#include "stance/sim/sim.h"


typedef struct {
    int n;
    double t[4096], jsum[4096], h[4096], q[4096][8];
    const stance_sim *s;
} trace;

static int record(void *ctx, const stance_run *r)
{
    trace *tr = ctx;
    int j;
    double g = 0;
    if (tr->n >= 4096) return 0;
    for (j = 0; j < r->s->njoint; j++) {
        int k = r->s->joint_dof[j];
        g += fabs(r->y[k] - r->s->q0[k]);
    }
    tr->t[tr->n] = r->t;
    tr->jsum[tr->n] = g;
    tr->h[tr->n] = stance_run_com_height(r);
    for (j = 0; j < 8 && j < r->s->m->nq; j++) tr->q[tr->n][j] = r->y[6 + j];
    tr->n++;
    return 0;
}

typedef world70 fixture;

#define MAX_NY (2 * STANCE_MAX_COORD + 2 * STANCE_MAX_MTU)   /* q, qd, activations, fibers */

static int setup(fixture *f, const char *controller, char *err)
{
    if (world70_load(f, controller, err)) return -1;
    f->s->duration = 1.0;
    f->s->method = STANCE_INT_DOPRI5;
    f->s->rtol = 1e-4;
    f->s->atol = 1e-5;
    f->s->h = 1e-4;
    f->s->hmax = 0.01;
    return 0;
}

static void teardown(fixture *f)
{
    world70_free(f);
}

/* run with a recorder every dt (none if tr is NULL); the final state into y_end
 * (ny, may be NULL); returns the result */
static stance_result run_state(stance_sim *s, double dt, trace *tr, double *y_end)
{
    char err[STANCE_ERR_MAX];
    stance_result res;
    stance_run *r;
    s->output_dt = dt;
    memset(&res, 0, sizeof res);
    if (stance_sim_prepare(s, err, sizeof err)) {
        CHECK_MSG(0, "prepare: %s", err);
        return res;
    }
    r = stance_run_create(s);
    CHECK(r != NULL);
    if (!r) return res;
    stance_run_reset(r);
    if (tr) {
        tr->n = 0;
        tr->s = s;
        r->record = record;
        r->record_ctx = tr;
    }
    CHECK(stance_run_simulate(r, &res) == 0);
    if (y_end) memcpy(y_end, r->y, (size_t)s->ny * sizeof *y_end);
    stance_run_free(r);
    return res;
}

static stance_result run_traced(stance_sim *s, double dt, trace *tr)
{
    return run_state(s, dt, tr, NULL);
}

/* the initial state: the floor carries the weight, the body is at rest */
static void test_initial_state(fixture *f)
{
    char err[STANCE_ERR_MAX];
    stance_run *r;
    double fy = 0, w = 0;
    int b, k;
    CHECK(stance_sim_prepare(f->s, err, sizeof err) == 0);
    r = stance_run_create(f->s);
    if (!r) return;
    stance_run_reset(r);
    stance_run_sync(r);
    for (k = 0; k < f->c->nmesh; k++) fy += r->wrench[k][4];
    for (b = 1; b < f->m->nbody; b++) w += f->m->body_mass[b] * 9.80665;
    CHECK_MSG(fabs(fy - w) < 1e-6 * w, "floor force at t = 0: %.6f N vs weight %.6f N", fy, w);
    for (k = 0; k < f->m->nq; k++) CHECK_NEAR(r->y[f->m->nq + k], 0.0, 0.0);
    /* elastic muscles start at static equilibrium: the fiber velocity is ~0 */
    for (k = 0; k < f->m->nmtu; k++)
        if (f->s->lmadr[k] >= 0)
            CHECK_MSG(fabs(r->mo[k].fiber_velocity) < 1e-6, "muscle %s: fiber velocity %.3g at t = 0",
                      f->m->mtu_name[k], r->mo[k].fiber_velocity);
    stance_run_free(r);
}

/* J_pos, J_fail and the fall criterion from the recorded trace */
static void test_objective(fixture *f)
{
    static trace tr;
    stance_result res;
    double jpos = 0, tfall;
    int i, fell = 0;
    /* zero gains and no feed-forward: the model collapses */
    stance_controller c0 = f->s->ctl;
    memset(f->s->ctl.kp, 0, sizeof f->s->ctl.kp);
    memset(f->s->ctl.kd, 0, sizeof f->s->ctl.kd);
    f->s->duration = 2.0;
    stance_perturb_paper(&f->s->pert, 270.0, 0.5);
    res = run_traced(f->s, 0.001, &tr);
    CHECK(res.stood == 0);
    CHECK(res.blowup == 0);
    CHECK(res.t_fall > 0.05 && res.t_fall < 2.0);
    /* the fall is the first time h_CoM < 0.9 m; the trace's last sample is at it */
    for (i = 0; i < tr.n; i++)
        if (tr.h[i] < STANCE_FALL_HEIGHT) { fell = 1; break; }
    CHECK(fell);
    tfall = tr.t[tr.n - 1];
    CHECK_NEAR(res.t_fall, tfall, 1e-12);
    for (i = 0; i + 1 < tr.n; i++) CHECK(tr.h[i] >= STANCE_FALL_HEIGHT);
    CHECK_NEAR(res.j_fail, (2.0 - res.t_fall) / res.t_fall, 1e-12);
    /* J_pos: the trapezoidal integral over the 1 ms trace (steps land on its times) */
    for (i = 0; i + 1 < tr.n; i++) jpos += 0.5 * (tr.jsum[i] + tr.jsum[i + 1]) * (tr.t[i + 1] - tr.t[i]);
    /* the run integrates over its accepted steps, at most 1 ms apart: O(h^2) apart */
    CHECK_MSG(fabs(jpos - res.j_pos) < 1e-3 * (1 + jpos), "J_pos %.9g vs trace %.9g", res.j_pos, jpos);
    CHECK_NEAR(res.j, STANCE_W_FAIL * res.j_fail + STANCE_W_POS * res.j_pos, 1e-9 * res.j);
    f->s->ctl = c0;
    f->s->pert.enabled = 0;
}

/* tightening the tolerance 100x changes a 1 s perturbed run by less than a bound */
static void test_convergence(fixture *f)
{
    static trace a, b;
    double worst = 0, hworst = 0;
    int i, j;
    f->s->duration = 1.0;
    stance_perturb_paper(&f->s->pert, 270.0, 0.2);
    f->s->rtol = 1e-4; f->s->atol = 1e-5;
    run_traced(f->s, 0.01, &a);
    f->s->rtol = 1e-6; f->s->atol = 1e-7;
    run_traced(f->s, 0.01, &b);
    CHECK(a.n == b.n && a.n > 50);
    for (i = 0; i < a.n && i < b.n; i++) {
        for (j = 0; j < 8; j++)
            if (fabs(a.q[i][j] - b.q[i][j]) > worst) worst = fabs(a.q[i][j] - b.q[i][j]);
        if (fabs(a.h[i] - b.h[i]) > hworst) hworst = fabs(a.h[i] - b.h[i]);
    }
    /* bound: 1e-3 rad on the joint angles, 0.1 mm on the mass-center height */
    CHECK_MSG(worst < 1e-3, "rtol 1e-4 vs 1e-6: joint angles differ by %.3g rad", worst);
    CHECK_MSG(hworst < 1e-4, "rtol 1e-4 vs 1e-6: mass center height differs by %.3g m", hworst);
    printf("  convergence (1 s, 270 deg): rtol 1e-4 vs 1e-6: joints %.2e rad, CoM height %.2e m\n",
           worst, hworst);
    f->s->rtol = 1e-4; f->s->atol = 1e-5;
    f->s->pert.enabled = 0;
}

/* semi-implicit Euler with implicit contact damping: stable at steps far beyond the
 * explicit limit, and first-order convergent to the tight DOPRI5 solution */
static void test_implicit_contact(fixture *f)
{
    static trace ref, a;
    double err[3], hs[3] = { 1e-3, 5e-4, 2.5e-4 };
    int k, i, j;
    f->s->duration = 0.5;
    f->s->pert.enabled = 0;
    f->s->rtol = 1e-8; f->s->atol = 1e-9;
    run_traced(f->s, 0.01, &ref);
    f->s->rtol = 1e-4; f->s->atol = 1e-5;
    for (k = 0; k < 3; k++) {
        stance_result res;
        f->s->implicit_contact = 1;
        f->s->h = hs[k];
        res = run_traced(f->s, 0.01, &a);
        CHECK(res.blowup == 0 && res.stood);
        CHECK(res.evaluations == res.steps);            /* one evaluation per step */
        err[k] = 0;
        for (i = 0; i < a.n && i < ref.n; i++)
            for (j = 0; j < 8; j++)
                if (fabs(a.q[i][j] - ref.q[i][j]) > err[k]) err[k] = fabs(a.q[i][j] - ref.q[i][j]);
    }
    f->s->implicit_contact = 0;
    f->s->h = 1e-4;
    f->s->method = STANCE_INT_DOPRI5;
    /* it converges: the error falls as h does (measured: 5.6e-2, 4.8e-2, 6.9e-3 rad;
     * not cleanly first order, since the stiff tendon states stay explicit) */
    CHECK_MSG(err[1] < err[0] && err[2] < 0.25 * err[0],
              "implicit contact errors %.3g %.3g %.3g (h = 1, 0.5, 0.25 ms)", err[0], err[1], err[2]);
    CHECK_MSG(err[2] < 1e-2, "implicit contact at h = 0.25 ms: error %.3g rad", err[2]);
    printf("  implicit contact, 0.5 s: max joint error vs DOPRI5 1e-8: %.2e, %.2e, %.2e rad at h = 1, 0.5, 0.25 ms\n",
           err[0], err[1], err[2]);
}

/* the same inputs give the same bits */
static void test_determinism(fixture *f)
{
    static trace a, b;
    stance_result ra, rb;
    f->s->duration = 0.4;
    stance_perturb_paper(&f->s->pert, 30.0, 0.1);
    ra = run_traced(f->s, 0.01, &a);
    rb = run_traced(f->s, 0.01, &b);
    CHECK(ra.j == rb.j && ra.steps == rb.steps && ra.evaluations == rb.evaluations);
    CHECK(a.n == b.n && memcmp(a.q, b.q, sizeof a.q[0] * (size_t)a.n) == 0);
    f->s->pert.enabled = 0;
}

/* DOPRI5 interpolates the recorded rows: a run recorded every 1 ms or every 7 ms has
 * the bits of the unrecorded run (the optimizer's), delay line included; its rows agree
 * with those of a run whose steps land on the output times (RK4 at 0.1 ms, 1 ms rows) */
static void test_recording_leaves_run(fixture *f)
{
    static trace a, b, c;
    static double y0[MAX_NY], y1[MAX_NY], y7[MAX_NY];
    stance_result r0, r1, r7, rl;
    const stance_controller c0 = f->s->ctl;
    double worst = 0;
    int i, j, ny;
    f->s->ctl.tau_fb = 0.02;
    f->s->ctl.tau_trans = 0.02;
    f->s->duration = 0.6;
    stance_perturb_paper(&f->s->pert, 60.0, 0.1);
    r0 = run_state(f->s, 0.0, NULL, y0);
    r1 = run_state(f->s, 0.001, &a, y1);
    r7 = run_state(f->s, 0.007, &b, y7);
    ny = f->s->ny;
    CHECK(ny <= MAX_NY);
    CHECK(r0.steps > 100 && a.n > 300 && b.n > 40);
    CHECK_MSG(r0.j == r1.j && r0.j == r7.j, "J %.17g unrecorded, %.17g (1 ms), %.17g (7 ms)",
              r0.j, r1.j, r7.j);
    CHECK(r0.steps == r1.steps && r0.steps == r7.steps);
    CHECK(r0.evaluations == r1.evaluations && r0.evaluations == r7.evaluations);
    CHECK(r0.rejected == r1.rejected && r0.muscle_faults == r1.muscle_faults);
    CHECK(r0.com_min == r1.com_min && r0.t_fall == r1.t_fall && r0.stood == r1.stood);
    CHECK(memcmp(y0, y1, (size_t)ny * sizeof *y0) == 0 && memcmp(y0, y7, (size_t)ny * sizeof *y0) == 0);
    /* the rows every 7 ms are those every 1 ms at the shared times (both from the same
     * steps); and against landed steps of another method, within the convergence bound
     * of test_convergence */
    for (i = 0; i < b.n; i++) {
        int k = (int)floor(b.t[i] / 0.001 + 0.5);
        if (k < a.n && fabs(a.t[k] - b.t[i]) < 1e-12)
            for (j = 0; j < 8; j++) CHECK_NEAR(b.q[i][j], a.q[k][j], 1e-12);
    }
    /* (the 40 ms delays make this controller fall in 0.4 s, where the two methods part:
     * the comparison is made without them, on a stance) */
    f->s->ctl = c0;
    r1 = run_traced(f->s, 0.001, &a);
    f->s->method = STANCE_INT_RK4;
    f->s->h = 1e-4;
    rl = run_traced(f->s, 0.001, &c);
    CHECK(r1.stood && rl.stood && c.n == a.n);
    for (i = 0; i < a.n && i < c.n; i++)
        for (j = 0; j < 8; j++)
            if (fabs(a.q[i][j] - c.q[i][j]) > worst) worst = fabs(a.q[i][j] - c.q[i][j]);
    CHECK_MSG(worst < 1e-3, "interpolated rows vs landed RK4 rows: %.3g rad apart", worst);
    printf("  recording: unrecorded, 1 ms and 7 ms runs identical (%ld steps, J %.6g, fall "
           "%.3f s); 1 ms rows vs RK4 landing on them: %.2e rad\n", r0.steps, r0.j,
           r0.t_fall, worst);
    f->s->method = STANCE_INT_DOPRI5;
    f->s->ctl = c0;
    f->s->pert.enabled = 0;
}

/* paths at the (q, qd) of y, computed afresh into l, v (nmtu) */
static void fresh_paths(const stance_model *m, const double *y, double *l, double *v)
{
    static stance_data d;
    static stance_path_geom g;
    stance_data_init(m, &d);
    memcpy(d.q, y, (size_t)m->nq * sizeof *y);
    memcpy(d.qd, y + m->nq, (size_t)m->nq * sizeof *y);
    stance_kinematics(m, &d);
    stance_paths_eval(m, &d, &g, l, v);
}

/* stance_run_accept reuses the last evaluation's kinematics and paths when that was at
 * the accepted state, and recomputes them when it was not: both give what a fresh
 * computation gives, bit for bit */
static void test_accept_paths(fixture *f)
{
    char err[STANCE_ERR_MAX];
    static double y1[MAX_NY], y2[MAX_NY], dy[MAX_NY], l[STANCE_MAX_MTU], v[STANCE_MAX_MTU];
    const stance_model *m = f->m;
    const size_t mb = (size_t)m->nmtu * sizeof *l;
    stance_run *r;
    int k;
    f->s->pert.enabled = 0;
    CHECK(stance_sim_prepare(f->s, err, sizeof err) == 0);
    CHECK(f->s->tau == 0 && f->s->ny <= MAX_NY);
    r = stance_run_create(f->s);
    if (!r) { CHECK(0); return; }
    stance_run_reset(r);
    memcpy(y1, r->y, (size_t)f->s->ny * sizeof *y1);
    for (k = 6; k < m->nq; k++) {
        y1[k] += 0.01 * (k % 3 - 1);
        y1[m->nq + k] = 0.2 * (k % 4 - 1.5);
    }
    memcpy(y2, y1, sizeof y2);
    for (k = 6; k < m->nq; k++) y2[k] -= 0.004;
    /* the last evaluation at y1, accepted at y1: reused */
    CHECK(stance_sim_deriv(r, 0.001, y1, dy) == 0);
    CHECK(stance_run_accept(r, 0.001, y1) == 0);
    fresh_paths(m, y1, l, v);
    CHECK(memcmp(r->lmt, l, mb) == 0 && memcmp(r->vmt, v, mb) == 0);
    /* the last evaluation at y1, accepted at y2: recomputed */
    CHECK(stance_sim_deriv(r, 0.002, y1, dy) == 0);
    CHECK(stance_run_accept(r, 0.002, y2) == 0);
    fresh_paths(m, y2, l, v);
    CHECK(memcmp(r->lmt, l, mb) == 0 && memcmp(r->vmt, v, mb) == 0);
    CHECK(memcmp(r->d->q, y2, (size_t)m->nq * sizeof *y2) == 0);
    stance_run_free(r);
}

/* the stages of stance_sim_deriv: after it the run and its data are at ACCELERATION; a
 * stage asked for before the one it needs is refused (nothing computed), and so is one
 * at another state than the run's; kinematics computed into the run's data by anyone
 * else (as the ROS2 mass matrix does) void the run's stage; the path evaluation refuses
 * stale kinematics */
static void test_stages(fixture *f)
{
    char err[STANCE_ERR_MAX];
    static double y[MAX_NY], y2[MAX_NY], dy[MAX_NY], dy2[MAX_NY];
    static stance_path_geom g;
    double l[STANCE_MAX_MTU], v[STANCE_MAX_MTU];
    const stance_model *m = f->m;
    const size_t ny = (size_t)f->s->ny;
    stance_run *r;
    f->s->pert.enabled = 0;
    CHECK(stance_sim_prepare(f->s, err, sizeof err) == 0);
    CHECK(f->s->ny <= MAX_NY);
    r = stance_run_create(f->s);
    if (!r) { CHECK(0); return; }
    stance_run_reset(r);
    CHECK(stance_run_stage(r) == STANCE_STAGE_VELOCITY);
    memcpy(y, r->y, ny * sizeof *y);
    y[m->nq + 6] = 0.3;
    CHECK(stance_sim_deriv(r, 0.0, y, dy) == 0);
    CHECK(r->d->stage == STANCE_STAGE_ACCELERATION);
    CHECK(stance_run_stage(r) == STANCE_STAGE_ACCELERATION);
    /* the stages one by one give the derivative bit for bit */
    CHECK(stance_sim_velocity(r, y) == 0 && stance_run_stage(r) == STANCE_STAGE_VELOCITY);
    CHECK(stance_sim_acceleration(r, y, dy2) == STANCE_STAGE_ERR);   /* forces skipped */
    CHECK(stance_run_stage(r) == STANCE_STAGE_VELOCITY);
    CHECK(stance_sim_forces(r, 0.0, y, dy2) == 0 && stance_run_stage(r) == STANCE_STAGE_FORCE);
    CHECK(stance_sim_acceleration(r, y, dy2) == 0);
    CHECK(memcmp(dy, dy2, ny * sizeof *dy) == 0);
    /* another state than the run's: refused */
    memcpy(y2, y, sizeof y2);
    y2[7] += 0.01;
    CHECK(stance_sim_forces(r, 0.0, y2, dy2) == STANCE_STAGE_ERR);
    CHECK(stance_sim_acceleration(r, y2, dy2) == STANCE_STAGE_ERR);
    /* kinematics computed into r->d by someone else void the run's stage */
    stance_kinematics(m, r->d);
    CHECK(stance_run_stage(r) == STANCE_STAGE_NONE);
    CHECK(stance_sim_forces(r, 0.0, y, dy2) == STANCE_STAGE_ERR);
    /* the path evaluation needs current kinematics */
    stance_data_set_state(m, r->d, y2, y2 + m->nq);
    CHECK(stance_paths_eval(m, r->d, &g, l, v) == STANCE_STAGE_ERR);
    stance_kinematics(m, r->d);
    CHECK(stance_paths_eval(m, r->d, &g, l, v) == 0);
    stance_run_free(r);
}

/* the shipped zero-delay controller (P = D = 2 on our ratios) stands 5 s unperturbed */
static void test_zero_delay_stands(fixture *f)
{
    static trace tr;
    stance_result res;
    int i;
    f->s->duration = 5.0;
    f->s->pert.enabled = 0;
    res = run_traced(f->s, 0.05, &tr);
    CHECK_MSG(res.stood, "zero-delay P = D = 2: fell at %.3f s (h_CoM min %.4f m)", res.t_fall, res.com_min);
    for (i = 0; i < tr.n; i++) CHECK(tr.h[i] >= STANCE_FALL_HEIGHT);
    printf("  zero-delay p2d2, 5 s unperturbed: stood %d, J %.4g, min h_CoM %.4f m, %ld steps, "
           "%ld evaluations, %.2f s wall\n", res.stood, res.j, res.com_min, res.steps,
           res.evaluations, res.wall_s);
}

int main(void)
{
    char err[STANCE_ERR_MAX] = "";
    fixture f;
    if (setup(&f, "params/controller/zero-delay-p2d2.txt", err)) {
        CHECK_MSG(0, "setup: %s", err);
        teardown(&f);
        return check_report("test_sim");
    }
    test_initial_state(&f);
    test_objective(&f);
    test_convergence(&f);
    test_determinism(&f);
    test_implicit_contact(&f);
    test_recording_leaves_run(&f);
    test_accept_paths(&f);
    test_stages(&f);
    test_zero_delay_stands(&f);
    teardown(&f);
    return check_report("test_sim");
}
