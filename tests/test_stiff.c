/* Tests of the stiff terms of ROS2 (src/sim/stiff.c) on the 70-muscle model standing on the
 * translating floor, against independent computations:
 *  - M against the columns of inverse dynamics (RNEA at qdd = e_j minus at qdd = 0);
 *  - D and K against central differences of the floor's generalized force Q(q, qd, t),
 *    itself computed without the Jacobians of stiff.c: the contact wrenches of
 *    stance_contact_apply put into RNEA (Q = tau(no floor) - tau(floor)). K leaves out
 *    the change of the Jacobian at a fixed wrench; the test takes that part out of the
 *    difference quotient the same way (RNEA with the wrenches frozen);
 *  - df/dt against the difference of Q in time at fixed (q, qd) while the floor
 *    accelerates;
 *  - the solve: W k = r checked as the residual of the block system, not the Schur form;
 *  - ROS2 runs: J_pos converging at order ~2 to the DOPRI5 trajectory (rtol 1e-7), joint
 *    angles within 1e-3 rad at 1 ms, stable at 2 ms steps where DOPRI5 is held near
 *    1 ms, and deterministic.
 * Prints "test_stiff: N passed, N failed". */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "world70.h"
#include "stance/contact/contact.h"
#include "stance/dynamics/dynamics.h"
#include "stance/sim/perturb.h"
#include "stance/sim/posture.h"
#include "stance/sim/sim.h"
#include "stance/sim/setup.h"
#include "stance/sim/stiff.h"
#include "stance/sim/world.h"
#include "stance/muscle/path.h"
#include "stance/math/linalg.h"

typedef world70 fixture;

static int setup(fixture *f, char *err)
{
    if (world70_load(f, "params/controller/default.txt", err)) return -1;
    stance_perturb_paper(&f->s->pert, 270.0, 0.5);
    f->s->duration = 0.6;
    f->s->method = STANCE_INT_DOPRI5;
    f->s->rtol = 1e-6;
    f->s->atol = 1e-7;
    return stance_sim_prepare(f->s, err, STANCE_ERR_MAX);
}

static void teardown(fixture *f)
{
    world70_free(f);
}

/* the floor's generalized force at (q, qd, t) by RNEA; with frozen (non-NULL) the
 * wrenches are not recomputed but taken from frozen (nbody x 6) */
static void floor_gen_force(const fixture *f, stance_data *d, const double *q,
                            const double *qd, double t, const double *frozen, double *Q)
{
    const int nq = f->m->nq;
    double zero[STANCE_MAX_COORD] = { 0 }, t0[STANCE_MAX_COORD], t1[STANCE_MAX_COORD];
    double pos[3], vel[3];
    stance_plane pl;
    int i;
    memcpy(d->q, q, (size_t)nq * sizeof *q);
    memcpy(d->qd, qd, (size_t)nq * sizeof *qd);
    memset(d->fext, 0, sizeof d->fext);
    stance_kinematics(f->m, d);
    stance_rnea(f->m, d, zero, t0);
    stance_perturb_eval(&f->s->pert, t, pos, vel, NULL);
    pl.pos[0] = pos[0];
    pl.pos[1] = f->s->floor_y;
    pl.pos[2] = pos[2];
    memcpy(pl.vel, vel, sizeof vel);
    if (frozen) memcpy(d->fext, frozen, sizeof d->fext);
    else stance_contact_apply(f->m, f->c, &pl, d, NULL);
    stance_rnea(f->m, d, zero, t1);
    for (i = 0; i < nq; i++) Q[i] = t0[i] - t1[i];
}

/* the largest |entry| of an nq x nq matrix */
static double max_abs(int n, const double *A)
{
    double mx = 0;
    int i;
    for (i = 0; i < n * n; i++) if (fabs(A[i]) > mx) mx = fabs(A[i]);
    return mx;
}

/* W k = r (W = I - g J) solved by stance_stiff_solve, checked as the residual of the
 * block system, not the Schur form: J from the blocks M, K, D, the moment arms R and the
 * muscles' partials,
 *   q:   k_q - g k_qd = r_q
 *   qd:  M (k_qd - r_qd) - g (K - R^T F_l R) k_q - g (D - R^T F_v R) k_qd
 *                        - g R^T diag(dF/dl_M) k_l = 0
 *   l_M: k_l - g (-diag(dv/dl_MT) R k_q + diag(dv/dl_M) k_l) = r_l
 *   a:   k_a = r_a */
static void solve_residuals(const stance_sim *s, stance_run *r, stance_stiff *w, double t,
                            const double *y, double g)
{
    const int nq = s->m->nq, na = s->m->nmtu, ny = s->ny;
    double *v = calloc((size_t)ny, sizeof *v), *rr = calloc((size_t)ny, sizeof *rr),
           *ft = calloc((size_t)ny, sizeof *ft), *R = calloc((size_t)na * nq, sizeof *R);
    double res_q = 0, res_v = 0, res_l = 0, res_a = 0, scale = 0, scale_l = 0, Rk[STANCE_MAX_MTU],
           Rkd[STANCE_MAX_MTU];
    const double *M, *K, *D;
    const stance_muscle_partials *mp;
    unsigned seed = 12345u;
    int i, j, nl = 0;
    if (!v || !rr || !ft || !R) { CHECK(0); goto out; }
    CHECK(stance_stiff_prepare(r, t, y, g, ft) == 0);
    M = stance_stiff_mass(w);
    K = stance_stiff_K(w);
    D = stance_stiff_D(w);
    mp = stance_stiff_partials(w);
    stance_stiff_moment_arms(w, R);
    for (i = 0; i < ny; i++) {
        seed = seed * 1103515245u + 12345u;
        rr[i] = v[i] = (double)(seed >> 8) / 16777216.0 - 0.5;
    }
    for (i = 2 * nq + na; i < ny; i++) rr[i] = v[i] *= 1e-3;      /* fiber lengths ~ mm */
    CHECK(stance_stiff_solve(r, v) == 0);
    for (i = 0; i < na; i++) {
        Rk[i] = Rkd[i] = 0.0;
        for (j = 0; j < nq; j++) {
            Rk[i] += R[(size_t)i * nq + j] * v[j];
            Rkd[i] += R[(size_t)i * nq + j] * v[nq + j];
        }
    }
    for (i = 0; i < nq; i++) {     /* k_q - g k_qd = r_q */
        double e = fabs(v[i] - g * v[nq + i] - rr[i]);
        if (e > res_q) res_q = e;
    }
    for (i = 0; i < nq; i++) {
        double sum = 0, sc = 0;
        for (j = 0; j < nq; j++) {
            double a = M[nq * i + j] * (v[nq + j] - rr[nq + j]),
                   b = g * (K[nq * i + j] * v[j] + D[nq * i + j] * v[nq + j]);
            sum += a - b;
            sc += fabs(M[nq * i + j] * rr[nq + j]) + fabs(b);
        }
        for (j = 0; j < na; j++) {
            double Rji = R[(size_t)j * nq + i], b = 0.0;
            if (Rji == 0.0) continue;
            b -= g * Rji * mp[j].dF_dlmt * Rk[j] + g * Rji * mp[j].dF_dvmt * Rkd[j];
            if (s->lmadr[j] >= 0) b += g * Rji * mp[j].dF_dlm * v[s->lmadr[j]];
            sum -= b;
            sc += fabs(b);
        }
        if (fabs(sum) > res_v) res_v = fabs(sum);
        if (sc > scale) scale = sc;
    }
    for (i = 0; i < na; i++) {
        const int l = s->lmadr[i];
        if (fabs(v[2 * nq + i] - rr[2 * nq + i]) > res_a) res_a = fabs(v[2 * nq + i] - rr[2 * nq + i]);
        if (l < 0) continue;
        nl++;
        {
            double a = v[l] - g * (-mp[i].dv_dlmt * Rk[i] + mp[i].dv_dlm * v[l]) - rr[l];
            double sc = fabs(v[l]) + g * (fabs(mp[i].dv_dlmt * Rk[i]) + fabs(mp[i].dv_dlm * v[l]));
            if (fabs(a) > res_l) res_l = fabs(a);
            if (sc > scale_l) scale_l = sc;
        }
    }
    printf("W k = r at g = %.3g, %d fibers: residuals q %.3g, qd %.3g (scale %.3g), l_M %.3g (scale %.3g), a %.3g\n",
           g, nl, res_q, res_v, scale, res_l, scale_l, res_a);
    CHECK_MSG(res_q < 1e-12 && res_v < 1e-10 * scale && res_l < 1e-12 * scale_l && res_a == 0.0,
              "W k = r residuals: q %.3g, qd %.3g (scale %.3g), l_M %.3g (scale %.3g), a %.3g", res_q,
              res_v, scale, res_l, scale_l, res_a);
out:
    free(v);
    free(rr);
    free(ft);
    free(R);
}

static void test_blocks(fixture *f)
{
    const int nq = f->m->nq;
    stance_run *r = stance_run_create(f->s);
    stance_stiff *w = stance_stiff_create(f->s);
    stance_data *d = calloc(1, sizeof *d);
    stance_result res;
    double *y, *ft, t, Qp[STANCE_MAX_COORD], Qm[STANCE_MAX_COORD], qp[STANCE_MAX_COORD],
           qm[STANCE_MAX_COORD], frozen[STANCE_MAX_BODY][6], Gp[STANCE_MAX_COORD],
           Gm[STANCE_MAX_COORD], Mft[STANCE_MAX_COORD];
    double errM = 0, errD = 0, errK = 0, errT = 0, maxD, maxK, maxT = 0;
    const double *M, *K, *D;
    int i, j;
    if (!r || !w || !d) { CHECK(0); goto out; }
    r->stiff = w;
    /* a state during the translation: the floor accelerating, the body swaying */
    stance_run_reset(r);
    f->s->duration = 0.55;
    CHECK(stance_run_simulate(r, &res) == 0);
    f->s->duration = 0.6;
    t = r->t;
    y = r->y;
    CHECK_NEAR(t, 0.55, 1e-12);
    ft = calloc((size_t)f->s->ny, sizeof *ft);
    if (!ft) { CHECK(0); goto out; }
    CHECK(stance_stiff_prepare(r, t, y, 1e-3, ft) == 0);
    M = stance_stiff_mass(w);
    K = stance_stiff_K(w);
    D = stance_stiff_D(w);
    stance_data_init(f->m, d);

    /* M: inverse dynamics columns */
    for (j = 0; j < nq; j++) {
        double e[STANCE_MAX_COORD] = { 0 }, zero[STANCE_MAX_COORD] = { 0 }, a1[STANCE_MAX_COORD],
               a0[STANCE_MAX_COORD];
        memcpy(d->q, y, (size_t)nq * sizeof *y);
        memset(d->qd, 0, sizeof d->qd);
        memset(d->fext, 0, sizeof d->fext);
        stance_kinematics(f->m, d);
        e[j] = 1.0;
        stance_rnea(f->m, d, e, a1);
        stance_rnea(f->m, d, zero, a0);
        for (i = 0; i < nq; i++) {
            double dv = fabs(M[nq * i + j] - (a1[i] - a0[i]));
            if (dv > errM) errM = dv;
        }
    }
    CHECK_MSG(errM < 1e-9 * max_abs(nq, M), "M vs inverse dynamics: %.3g (max %.3g)", errM,
              max_abs(nq, M));

    /* D: d Q / d qd by central differences */
    maxD = max_abs(nq, D);
    for (j = 0; j < nq; j++) {
        const double dq = 1e-7;
        memcpy(qp, y + nq, (size_t)nq * sizeof *qp);
        memcpy(qm, y + nq, (size_t)nq * sizeof *qm);
        qp[j] += dq;
        qm[j] -= dq;
        floor_gen_force(f, d, y, qp, t, NULL, Qp);
        floor_gen_force(f, d, y, qm, t, NULL, Qm);
        for (i = 0; i < nq; i++) {
            double dv = fabs(D[nq * i + j] - (Qp[i] - Qm[i]) / (2 * dq));
            if (dv > errD) errD = dv;
        }
    }
    CHECK_MSG(maxD > 100.0 && errD < 1e-4 * maxD, "D vs differences: %.3g (max |D| %.3g)", errD, maxD);

    /* K: d Q / d q, less the Jacobian's own change at the frozen wrenches, at qd = 0
     * (K also leaves out the change of the twist J(q) qd with q, which vanishes there) */
    {
        double *y0 = calloc((size_t)f->s->ny, sizeof *y0);
        if (!y0) { CHECK(0); goto out; }
        memcpy(y0, y, (size_t)nq * sizeof *y);
        stance_stiff_reset(w);
        CHECK(stance_stiff_prepare(r, t, y0, 1e-3, ft) == 0);
        free(y0);
    }
    maxK = max_abs(nq, K);
    {
        stance_plane pl;
        double pos[3], vel[3];
        memcpy(d->q, y, (size_t)nq * sizeof *y);
        memset(d->qd, 0, sizeof d->qd);
        memset(d->fext, 0, sizeof d->fext);
        stance_kinematics(f->m, d);
        stance_perturb_eval(&f->s->pert, t, pos, vel, NULL);
        pl.pos[0] = pos[0];
        pl.pos[1] = f->s->floor_y;
        pl.pos[2] = pos[2];
        memcpy(pl.vel, vel, sizeof vel);
        stance_contact_apply(f->m, f->c, &pl, d, NULL);
        memcpy(frozen, d->fext, sizeof frozen);
    }
    for (j = 0; j < nq; j++) {
        const double dq = 1e-8, zero[STANCE_MAX_COORD] = { 0 };
        memcpy(qp, y, (size_t)nq * sizeof *qp);
        memcpy(qm, y, (size_t)nq * sizeof *qm);
        qp[j] += dq;
        qm[j] -= dq;
        floor_gen_force(f, d, qp, zero, t, NULL, Qp);
        floor_gen_force(f, d, qm, zero, t, NULL, Qm);
        floor_gen_force(f, d, qp, zero, t, &frozen[0][0], Gp);
        floor_gen_force(f, d, qm, zero, t, &frozen[0][0], Gm);
        for (i = 0; i < nq; i++) {
            double fd = (Qp[i] - Qm[i] - (Gp[i] - Gm[i])) / (2 * dq);
            double dv = fabs(K[nq * i + j] - fd);
            if (dv > errK) errK = dv;
        }
    }
    CHECK_MSG(maxK > 1e4 && errK < 1e-4 * maxK, "K vs differences: %.3g (max |K| %.3g)", errK, maxK);
    stance_stiff_reset(w);
    CHECK(stance_stiff_prepare(r, t, y, 1e-3, ft) == 0);       /* back to the moving state */

    /* df/dt: M ft = dQ/dt at fixed (q, qd) */
    {
        const double dt = 1e-6;
        floor_gen_force(f, d, y, y + nq, t + dt, NULL, Qp);
        floor_gen_force(f, d, y, y + nq, t - dt, NULL, Qm);
        for (i = 0; i < nq; i++) {
            double s = 0;
            for (j = 0; j < nq; j++) s += M[nq * i + j] * ft[nq + j];
            Mft[i] = s;
            if (fabs(s) > maxT) maxT = fabs(s);
        }
        for (i = 0; i < nq; i++) {
            double dv = fabs(Mft[i] - (Qp[i] - Qm[i]) / (2 * dt));
            if (dv > errT) errT = dv;
        }
        for (i = 0; i < nq; i++) CHECK(ft[i] == 0.0);
        for (i = 2 * nq; i < f->s->ny; i++) CHECK(ft[i] == 0.0);
    }
    CHECK_MSG(maxT > 1.0 && errT < 1e-4 * maxT, "df/dt vs differences: %.3g (max %.3g)", errT, maxT);
    printf("at t = %.2f s: max |M| %.3g, |D| %.3g, |K| %.3g, |M df/dt| %.3g; errors %.2g %.2g %.2g %.2g\n",
           t, max_abs(nq, M), maxD, maxK, maxT, errM, errD, errK, errT);

    /* the solve against the block system W k = r, W = I - g J */
    stance_stiff_reset(w);
    solve_residuals(f->s, r, w, t, y, 1.7e-3);
    free(ft);
out:
    if (r) r->stiff = NULL;
    stance_stiff_free(w);
    stance_run_free(r);
    free(d);
}

/* 1.5 s from rest at 270 deg: the final state of the given method and step */
static int final_state(fixture *f, int method, double h, double *y, stance_result *res)
{
    stance_run *r;
    int rc;
    f->s->method = method;
    f->s->h = h;
    f->s->duration = 1.5;
    r = stance_run_create(f->s);
    if (!r) return -1;
    stance_run_reset(r);
    rc = stance_run_simulate(r, res);
    memcpy(y, r->y, (size_t)f->s->ny * sizeof *y);
    stance_run_free(r);
    f->s->method = STANCE_INT_DOPRI5;
    f->s->h = 0;
    return rc;
}

/* the largest joint-angle difference (rad) of two states */
static double angle_diff(const fixture *f, const double *a, const double *b)
{
    double mx = 0;
    int j;
    for (j = 0; j < f->s->njoint; j++) {
        int k = f->s->joint_dof[j];
        if (fabs(a[k] - b[k]) > mx) mx = fabs(a[k] - b[k]);
    }
    return mx;
}

static void test_runs(fixture *f)
{
    const int ny = f->s->ny;
    double *ref = calloc((size_t)ny, sizeof *ref), *y2 = calloc((size_t)ny, sizeof *y2),
           *y1 = calloc((size_t)ny, sizeof *y1), *yh = calloc((size_t)ny, sizeof *yh),
           *again = calloc((size_t)ny, sizeof *again);
    stance_result rref, r2, r1, rh, ragain, rdp;
    double e2, e1, eh, j2, j1, jh;
    if (!ref || !y2 || !y1 || !yh || !again) { CHECK(0); goto out; }
    f->s->rtol = 1e-7;
    f->s->atol = 1e-8;
    CHECK(final_state(f, STANCE_INT_DOPRI5, 0, ref, &rref) == 0);
    f->s->rtol = 1e-4;
    f->s->atol = 1e-5;
    CHECK(final_state(f, STANCE_INT_DOPRI5, 0, yh, &rdp) == 0);
    CHECK(final_state(f, STANCE_INT_ROS2, 2e-3, y2, &r2) == 0);
    CHECK(final_state(f, STANCE_INT_ROS2, 1e-3, y1, &r1) == 0);
    CHECK(final_state(f, STANCE_INT_ROS2, 5e-4, yh, &rh) == 0);
    CHECK(final_state(f, STANCE_INT_ROS2, 1e-3, again, &ragain) == 0);
    e2 = angle_diff(f, y2, ref);
    e1 = angle_diff(f, y1, ref);
    eh = angle_diff(f, yh, ref);
    j2 = fabs(r2.j_pos - rref.j_pos);
    j1 = fabs(r1.j_pos - rref.j_pos);
    jh = fabs(rh.j_pos - rref.j_pos);
    printf("ros2 after 1.5 s at 270 deg, h = 2 / 1 / 0.5 ms: J_pos %.6f %.6f %.6f vs %.6f (error ratios "
           "%.2f, %.2f); largest joint-angle error %.3g %.3g %.3g rad; steps %ld %ld %ld vs DOPRI5 %ld "
           "(rtol 1e-4)\n", r2.j_pos, r1.j_pos, rh.j_pos, rref.j_pos, j2 / j1, j1 / jh, e2, e1, eh,
           r2.steps, r1.steps, rh.steps, rdp.steps);
    CHECK_MSG(r2.stood && r1.stood && rh.stood, "ros2 runs stand: %d %d %d", r2.stood, r1.stood, rh.stood);
    CHECK_MSG(j2 / j1 > 2.5 && j1 / jh > 2.5, "ros2 J_pos converges at order ~2: ratios %.2f %.2f",
              j2 / j1, j1 / jh);
    CHECK_MSG(e2 < 5e-3 && e1 < 1e-3 && eh < 1e-3,
              "ros2: joint angles within 5e-3 / 1e-3 / 1e-3 rad of the reference (%.3g %.3g %.3g)",
              e2, e1, eh);
    CHECK_MSG(fabs(r1.j_pos - rref.j_pos) < 0.05 * rref.j_pos, "ros2 1 ms J_pos %.6f vs %.6f",
              r1.j_pos, rref.j_pos);
    CHECK_MSG(r2.steps == 750 && r1.steps == 1500, "fixed steps: %ld %ld", r2.steps, r1.steps);
    CHECK_MSG(rdp.steps * 4 > 3 * 2 * r2.steps, "DOPRI5's mean step (%ld steps) is below 1.5 ms, "
              "not the 2 ms ROS2 takes", rdp.steps);
    CHECK_MSG(memcmp(y1, again, (size_t)ny * sizeof *y1) == 0, "ros2 runs are deterministic");
out:
    free(ref);
    free(y2);
    free(y1);
    free(yh);
    free(again);
}

/* ---- ROS34PW2, error-controlled: accuracy against a tight DOPRI5 run ------------------ */

#define TR_ROWS 200
typedef struct {
    int n;
    double com[TR_ROWS][3], q[TR_ROWS][STANCE_MAX_COORD];
} trace;

static int trace_row(void *ctx, const stance_run *r)
{
    trace *tr = ctx;
    double v[3];
    int j;
    if (tr->n >= TR_ROWS) return 1;
    stance_com(r->s->m, r->d, tr->com[tr->n], v);
    for (j = 0; j < r->s->njoint; j++) tr->q[tr->n][j] = r->y[r->s->joint_dof[j]];
    tr->n++;
    return 0;
}

/* 1.5 s at 270 deg with method, rtol (atol = rtol / 10), rows every 10 ms into tr if
 * given */
static int traced_run(fixture *f, int method, double rtol, trace *tr, stance_result *res)
{
    char err[STANCE_ERR_MAX];
    stance_run *r;
    int rc;
    f->s->method = method;
    f->s->rtol = rtol;
    f->s->atol = 0.1 * rtol;
    f->s->h = 0.0;
    f->s->duration = 1.5;
    f->s->output_dt = tr ? 0.01 : 0.0;
    if (stance_sim_prepare(f->s, err, sizeof err)) return -1;
    r = stance_run_create(f->s);
    if (!r) return -1;
    stance_run_reset(r);
    if (tr) {
        tr->n = 0;
        r->record = trace_row;
        r->record_ctx = tr;
    }
    rc = stance_run_simulate(r, res);
    stance_run_free(r);
    return rc;
}

/* the largest CoM distance (m) and joint-angle difference (rad) of two traces */
static void trace_diff(int njoint, const trace *a, const trace *b, double *dcom, double *dq)
{
    int i, j;
    *dcom = *dq = 0.0;
    for (i = 0; i < a->n && i < b->n; i++) {
        double d2 = 0.0;
        for (j = 0; j < 3; j++) d2 += (a->com[i][j] - b->com[i][j]) * (a->com[i][j] - b->com[i][j]);
        if (sqrt(d2) > *dcom) *dcom = sqrt(d2);
        for (j = 0; j < njoint; j++)
            if (fabs(a->q[i][j] - b->q[i][j]) > *dq) *dq = fabs(a->q[i][j] - b->q[i][j]);
    }
}

static void test_ros3_runs(fixture *f)
{
    trace *ref = malloc(sizeof *ref), *t4 = malloc(sizeof *t4), *t3 = malloc(sizeof *t3);
    stance_result rref, r4, r3, r4u, rdp;
    double c4, q4, c3, q3;
    if (!ref || !t4 || !t3) { CHECK(0); goto out; }
    CHECK(traced_run(f, STANCE_INT_DOPRI5, 1e-8, ref, &rref) == 0);
    CHECK(traced_run(f, STANCE_INT_DOPRI5, 1e-4, NULL, &rdp) == 0);
    CHECK(traced_run(f, STANCE_INT_ROS3, 1e-4, t4, &r4) == 0);
    CHECK(traced_run(f, STANCE_INT_ROS3, 1e-3, t3, &r3) == 0);
    CHECK(traced_run(f, STANCE_INT_ROS3, 1e-4, NULL, &r4u) == 0);
    trace_diff(f->s->njoint, t4, ref, &c4, &q4);
    trace_diff(f->s->njoint, t3, ref, &c3, &q3);
    printf("ros34pw2 over 1.5 s at 270 deg against dopri5 rtol 1e-8, rtol 1e-3 / 1e-4: CoM %.3g / %.3g mm, "
           "joint angles %.3g / %.3g rad, J %.3g / %.3g relative; %ld / %ld steps, %ld / %ld "
           "evaluations (dopri5 rtol 1e-4: %ld steps, %ld evaluations)\n",
           1e3 * c3, 1e3 * c4, q3, q4, fabs(r3.j / rref.j - 1), fabs(r4.j / rref.j - 1), r3.steps,
           r4.steps, r3.evaluations, r4.evaluations, rdp.steps, rdp.evaluations);
    CHECK(ref->n == 151 && t4->n == 151 && t3->n == 151);
    CHECK_MSG(c4 < 1e-3 && q4 < 1e-3 && fabs(r4.j / rref.j - 1) < 0.01,
              "ros34pw2 rtol 1e-4: CoM %.3g mm, joints %.3g rad, J %.3g (limits 1 mm, 1e-3, 1 %%)",
              1e3 * c4, q4, fabs(r4.j / rref.j - 1));
    CHECK_MSG(c4 < c3 && q4 < q3, "ros34pw2 errors shrink with the tolerance: CoM %.3g -> %.3g, joints %.3g -> %.3g",
              c3, c4, q3, q4);
    /* the dense rows leave the steps as they are */
    CHECK_MSG(r4u.steps == r4.steps && r4u.evaluations == r4.evaluations && r4u.j == r4.j,
              "ros34pw2: a recorded run takes the unrecorded run's steps");
    /* the floor implicit: far fewer steps than DOPRI5, whose steps stability holds short */
    CHECK_MSG(2 * r3.steps < rdp.steps, "ros34pw2 rtol 1e-3: %ld steps, dopri5 %ld", r3.steps, rdp.steps);
out:
    f->s->method = STANCE_INT_DOPRI5;
    f->s->rtol = 1e-4;
    f->s->atol = 1e-5;
    f->s->output_dt = 0.0;
    free(ref);
    free(t4);
    free(t3);
}

/* ---- the Jacobian's reuse rule starts afresh with every run ---------------------------- */

/* Two workspaces of the same sim: one fresh, one used (prepares at later times) and then
 * reset. The same sequence of prepares, at t = 0 twice (a retried first step) and then
 * at later times at states that drift, must give the same W solves bit for bit: whether
 * J is computed afresh or reused may depend on nothing from a run before. */
static void test_stiff_reset(fixture *f)
{
    char err[STANCE_ERR_MAX];
    stance_sim *s = f->s;
    stance_run *r = NULL;
    stance_stiff *wa = NULL, *wb = NULL;
    double *y = NULL, *ft = NULL, *va = NULL, *vb = NULL;
    int ny, k, i, same = 1;
    s->method = STANCE_INT_ROS3;
    s->rtol = 1e-3;
    s->atol = 1e-4;
    if (stance_sim_prepare(s, err, sizeof err)) { CHECK_MSG(0, "%s", err); goto out; }
    ny = s->ny;
    r = stance_run_create(s);
    wa = stance_stiff_create(s);
    wb = stance_stiff_create(s);
    y = calloc((size_t)ny, sizeof *y);
    ft = calloc((size_t)ny, sizeof *ft);
    va = calloc((size_t)ny, sizeof *va);
    vb = calloc((size_t)ny, sizeof *vb);
    if (!r || !wa || !wb || !y || !ft || !va || !vb) { CHECK(0); goto out; }
    stance_run_reset(r);
    /* wb used first: prepares at 0.7 s and 0.9 s */
    stance_stiff_free(r->stiff);
    r->stiff = wb;
    memcpy(y, r->y, (size_t)ny * sizeof *y);
    CHECK(stance_stiff_prepare(r, 0.7, y, 1e-3, ft) == 0);
    CHECK(stance_stiff_prepare(r, 0.9, y, 1e-3, ft) == 0);
    stance_stiff_reset(wb);
    for (k = 0; k < 20; k++) {
        const double t = k < 2 ? 0.0 : 1e-3 * (k - 1);
        for (i = 0; i < ny; i++) y[i] = r->y[i] + 1e-4 * k * (i < s->m->nq ? 1.0 : 0.0);
        for (i = 0; i < ny; i++) va[i] = vb[i] = 1.0 + 0.01 * i;
        memset(ft, 0, (size_t)ny * sizeof *ft);
        r->stiff = wa;
        CHECK(stance_stiff_prepare(r, t, y, 1e-3, ft) == 0 && stance_stiff_solve(r, va) == 0);
        memset(ft, 0, (size_t)ny * sizeof *ft);
        r->stiff = wb;
        CHECK(stance_stiff_prepare(r, t, y, 1e-3, ft) == 0 && stance_stiff_solve(r, vb) == 0);
        if (memcmp(va, vb, (size_t)ny * sizeof *va)) same = 0;
    }
    CHECK_MSG(same, "a reset workspace's W solves differ from a fresh one's");
    r->stiff = NULL;
out:
    if (r) r->stiff = NULL;
    stance_run_free(r);
    stance_stiff_free(wa);
    stance_stiff_free(wb);
    free(y);
    free(ft);
    free(va);
    free(vb);
    s->method = STANCE_INT_DOPRI5;
    s->rtol = 1e-4;
    s->atol = 1e-5;
    stance_sim_prepare(s, err, sizeof err);
}

/* ---- ros34pw2 under a delayed controller: the delay line's resolution ---------------- */

/* one run of s (method, rtol, atol = rtol / 10; hmax: 0 as prepared, else set after
 * stance_sim_prepare) for duration, rows every 10 ms into tr */
static int delayed_run(stance_sim *s, int method, double rtol, double hmax, trace *tr,
                       stance_result *res)
{
    char err[STANCE_ERR_MAX];
    stance_run *r;
    int rc;
    s->method = method;
    s->rtol = rtol;
    s->atol = 0.1 * rtol;
    s->h = 0.0;
    s->hmax = 0.0;
    s->output_dt = 0.01;
    if (stance_sim_prepare(s, err, sizeof err)) return -1;
    if (hmax > 0) s->hmax = hmax;
    r = stance_run_create(s);
    if (!r) return -1;
    stance_run_reset(r);
    tr->n = 0;
    r->record = trace_row;
    r->record_ctx = tr;
    rc = stance_run_simulate(r, res);
    stance_run_free(r);
    return rc;
}

/* A controller of the shipped 40 + 40 ms study (u_ff 4.97, 300 deg) on the study's world
 * (its setup.txt), 1.5 s: ros34pw2 rtol 1e-3 with its steps capped at tau /
 * STANCE_DELAY_STEPS (as stance_sim_prepare sets it) against dopri5 rtol 1e-8, and the
 * same run with the cap lifted to tau (the cap of every other method): the delay line
 * samples the accepted steps and reads t - tau by cubic interpolation, an error the
 * method's estimate does not see. The capped run must meet the accuracy target (1 mm,
 * 1e-3 rad, J 1 %) with room, and lifting the cap must cost accuracy. Then a run object
 * used a second time (stance_run_reset) must give the first run's bits: nothing of the
 * Jacobian's reuse rule may carry over (the optimizer reuses its runs). */
static void test_delay_resolution(void)
{
    const char *study = "params/study/knee_limit/paper_40";
    char err[STANCE_ERR_MAX], path[512];
    stance_setup su;
    stance_world *w = NULL;
    stance_controller *ctl = malloc(sizeof *ctl);
    stance_sim_settings st;
    stance_sim *s = NULL;
    stance_run *r = NULL;
    trace *ref = malloc(sizeof *ref), *tc = malloc(sizeof *tc), *tu = malloc(sizeof *tu);
    stance_result rref, rc, ru, ra, rb;
    double cc, qc, cu, qu, hcap;
    if (!ctl || !ref || !tc || !tu) { CHECK(0); goto out; }
    snprintf(path, sizeof path, "%s/setup.txt", study);
    if (stance_setup_read(path, &su, err, sizeof err) < 0) { CHECK_MSG(0, "%s", err); goto out; }
    w = stance_world_load(su.path[STANCE_SETUP_MODEL], su.path[STANCE_SETUP_LIMITS], "params/contact",
                          su.path[STANCE_SETUP_POSTURE], err, sizeof err);
    snprintf(path, sizeof path, "%s/uff_balanced_n4.97/300/best.txt", study);
    if (!w || stance_controller_load(path, w->m, ctl, err, sizeof err)) { CHECK_MSG(0, "%s", err); goto out; }
    stance_sim_settings_default(&st);
    st.direction_deg = 300.0;
    st.duration = 1.5;
    s = stance_world_sim(w, ctl, &st, err, sizeof err);
    if (!s) { CHECK_MSG(0, "%s", err); goto out; }
    CHECK(delayed_run(s, STANCE_INT_DOPRI5, 1e-8, 0.0, ref, &rref) == 0);
    CHECK_MSG(s->hmax == s->tau, "dopri5: hmax %g, the delay %g", s->hmax, s->tau);
    CHECK(delayed_run(s, STANCE_INT_ROS3, 1e-3, 0.0, tc, &rc) == 0);
    hcap = stance_sim_delay_hmax(s->tau, 1e-3);
    CHECK_MSG(s->tau > 0.05 && s->hmax == s->tau && hcap == s->tau / STANCE_DELAY_STEPS,
              "ros34pw2: hmax %g (the sim's), cap %g, tau %g", s->hmax, hcap, s->tau);
    CHECK_MSG(rc.steps >= (long)(1.5 / hcap) && rc.steps <= (long)(1.5 / hcap) + 20,
              "ros34pw2 rtol 1e-3 under the delay: %ld steps in 1.5 s, at most %g s each", rc.steps, hcap);
    CHECK_MSG(fabs(stance_sim_delay_hmax(s->tau, 1e-4) - s->tau / STANCE_DELAY_STEPS * pow(0.1, 1.0 / 3.0))
              < 1e-15, "the cap at rtol 1e-4: %.17g", stance_sim_delay_hmax(s->tau, 1e-4));
    s->delay_cap_off = 1;
    CHECK(delayed_run(s, STANCE_INT_ROS3, 1e-3, 0.0, tu, &ru) == 0);
    s->delay_cap_off = 0;
    trace_diff(s->njoint, tc, ref, &cc, &qc);
    trace_diff(s->njoint, tu, ref, &cu, &qu);
    printf("ros34pw2 rtol 1e-3 under the 40 + 40 ms study controller (4.97, 300 deg), 1.5 s, against dopri5 "
           "rtol 1e-8: steps up to tau/%d: CoM %.3g mm, joints %.3g rad, J %.3g, %ld steps; up to tau: %.3g mm, "
           "%.3g rad, J %.3g, %ld steps\n", STANCE_DELAY_STEPS, 1e3 * cc, qc, fabs(rc.j / rref.j - 1), rc.steps,
           1e3 * cu, qu, fabs(ru.j / rref.j - 1), ru.steps);
    CHECK(ref->n == 151 && tc->n == 151 && tu->n == 151);
    CHECK_MSG(rref.stood && rc.stood && cc < 0.1e-3 && qc < 1e-4 && fabs(rc.j / rref.j - 1) < 1e-3,
              "capped: CoM %.3g mm, joints %.3g rad, J %.3g (limits 0.1 mm, 1e-4 rad, 0.1 %%)", 1e3 * cc,
              qc, fabs(rc.j / rref.j - 1));
    CHECK_MSG(qu > 3.0 * qc, "lifting the cap costs accuracy: joints %.3g rad uncapped, %.3g capped", qu, qc);
    /* one run object, twice */
    s->output_dt = 0.0;
    if (stance_sim_prepare(s, err, sizeof err) || !(r = stance_run_create(s))) { CHECK(0); goto out; }
    stance_run_reset(r);
    CHECK(stance_run_simulate(r, &ra) == 0);
    stance_run_reset(r);
    CHECK(stance_run_simulate(r, &rb) == 0);
    CHECK_MSG(ra.j == rb.j && ra.steps == rb.steps && ra.evaluations == rb.evaluations
,
              "a run object's second run: J %.17g, %ld steps; its first %.17g, %ld steps",
              rb.j, rb.steps, ra.j, ra.steps);
out:
    stance_run_free(r);
    free(ref);
    free(tc);
    free(tu);
    free(s);
    stance_world_free(w);
    free(ctl);
}

/* ---- eigenvalues (for the fastest modes of J) --------------------------------------- */

/* the eigenvalues ev[n] of the real n x n matrix A (row-major): reduced to Hessenberg
 * form by Householder reflections, then the complex QR iteration with Wilkinson shifts
 * and deflation. Returns 0, or -1 if it did not converge in 200 n sweeps. */
static int eigenvalues(int n, const double *A, double complex *ev)
{
    double complex *H = malloc(sizeof *H * (size_t)n * (size_t)n),
                   *v = malloc(sizeof *v * (size_t)n), *cs = malloc(sizeof *cs * (size_t)n),
                   *sn = malloc(sizeof *sn * (size_t)n);
    double nrm = 0.0;
    long sweeps = 0;
    int i, j, k, hi = n - 1, rc = 0;
    if (!H || !v || !cs || !sn) { rc = -1; goto out; }
    for (i = 0; i < n * n; i++) {
        H[i] = A[i];
        nrm += A[i] * A[i];
    }
    nrm = sqrt(nrm);
    for (k = 0; k < n - 2; k++) {              /* Householder: zero column k below k+1 */
        double al = 0.0, vn = 0.0;
        for (i = k + 1; i < n; i++) al += creal(H[i * n + k] * conj(H[i * n + k]));
        if (al == 0.0) continue;
        al = sqrt(al);
        for (i = 0; i < n; i++) v[i] = i > k ? H[i * n + k] : 0.0;
        v[k + 1] += (cabs(v[k + 1]) > 0 ? v[k + 1] / cabs(v[k + 1]) : 1.0) * al;
        for (i = k + 1; i < n; i++) vn += creal(v[i] * conj(v[i]));
        for (j = 0; j < n; j++) {
            double complex t = 0.0;
            for (i = k + 1; i < n; i++) t += conj(v[i]) * H[i * n + j];
            t *= 2.0 / vn;
            for (i = k + 1; i < n; i++) H[i * n + j] -= v[i] * t;
        }
        for (i = 0; i < n; i++) {
            double complex t = 0.0;
            for (j = k + 1; j < n; j++) t += H[i * n + j] * v[j];
            t *= 2.0 / vn;
            for (j = k + 1; j < n; j++) H[i * n + j] -= t * conj(v[j]);
        }
    }
    while (hi >= 0) {
        double complex a, b, c, d, disc, l1, l2, mu;
        int lo;
        for (lo = hi; lo > 0; lo--)
            if (cabs(H[lo * n + lo - 1]) < 1e-14 * (cabs(H[lo * n + lo]) + cabs(H[(lo - 1) * n + lo - 1]))
                                           + 1e-15 * nrm)
                break;
        if (lo == hi) {
            ev[hi] = H[hi * n + hi];
            hi--;
            continue;
        }
        if (++sweeps > 200L * n) { rc = -1; goto out; }
        a = H[(hi - 1) * n + hi - 1];
        b = H[(hi - 1) * n + hi];
        c = H[hi * n + hi - 1];
        d = H[hi * n + hi];
        disc = csqrt((a - d) * (a - d) / 4.0 + b * c);
        l1 = (a + d) / 2.0 + disc;
        l2 = (a + d) / 2.0 - disc;
        mu = cabs(l1 - d) < cabs(l2 - d) ? l1 : l2;
        if (sweeps % 11 == 0) mu += cabs(H[hi * n + hi - 1]);      /* an exceptional shift */
        for (i = lo; i <= hi; i++) H[i * n + i] -= mu;
        for (k = lo; k < hi; k++) {            /* H - mu = QR by Givens rotations ... */
            double complex x = H[k * n + k], y = H[(k + 1) * n + k];
            double rr = sqrt(creal(x * conj(x)) + creal(y * conj(y)));
            cs[k] = rr > 0 ? x / rr : 1.0;
            sn[k] = rr > 0 ? y / rr : 0.0;
            for (j = k; j < n; j++) {
                double complex p = H[k * n + j], q = H[(k + 1) * n + j];
                H[k * n + j] = conj(cs[k]) * p + conj(sn[k]) * q;
                H[(k + 1) * n + j] = -sn[k] * p + cs[k] * q;
            }
        }
        for (k = lo; k < hi; k++)              /* ... then RQ + mu */
            for (i = 0; i <= (k + 2 < hi ? k + 2 : hi); i++) {
                double complex p = H[i * n + k], q = H[i * n + k + 1];
                H[i * n + k] = p * cs[k] + q * sn[k];
                H[i * n + k + 1] = -p * conj(sn[k]) + q * conj(cs[k]);
            }
        for (i = lo; i <= hi; i++) H[i * n + i] += mu;
    }
out:
    free(H);
    free(v);
    free(cs);
    free(sn);
    return rc;
}

static int by_real_part(const void *a, const void *b)
{
    double x = creal(*(const double complex *)a), y = creal(*(const double complex *)b);
    return x < y ? -1 : x > y;
}

/* ---- the muscles' terms of J, on the model with every tendon compliant ------------- */

#define NFAST 12

/* J of stiff.h as a dense ny x ny matrix from the workspace's blocks (muscles = 0: the
 * floor's terms alone) */
static void stiff_dense(const stance_sim *s, const stance_stiff *w, const double *R, int muscles,
                        double *J)
{
    const int nq = s->m->nq, na = s->m->nmtu, ny = s->ny;
    const double *M = stance_stiff_mass(w), *K = stance_stiff_K(w), *D = stance_stiff_D(w);
    const stance_muscle_partials *mp = stance_stiff_partials(w);
    double LU[STANCE_MAX_COORD * STANCE_MAX_COORD], Kt[STANCE_MAX_COORD * STANCE_MAX_COORD],
           Dt[STANCE_MAX_COORD * STANCE_MAX_COORD], x[STANCE_MAX_COORD];
    int piv[STANCE_MAX_COORD], i, j, k;
    memset(J, 0, (size_t)ny * ny * sizeof *J);
    memcpy(LU, M, (size_t)nq * nq * sizeof *LU);
    memcpy(Kt, K, (size_t)nq * nq * sizeof *Kt);
    memcpy(Dt, D, (size_t)nq * nq * sizeof *Dt);
    stance_lu_factor(nq, LU, piv);
    for (k = 0; muscles && k < na; k++)
        for (i = 0; i < nq; i++)
            for (j = 0; j < nq; j++) {
                Kt[i * nq + j] -= R[(size_t)k * nq + i] * mp[k].dF_dlmt * R[(size_t)k * nq + j];
                Dt[i * nq + j] -= R[(size_t)k * nq + i] * mp[k].dF_dvmt * R[(size_t)k * nq + j];
            }
    for (i = 0; i < nq; i++) J[(size_t)i * ny + nq + i] = 1.0;
    for (j = 0; j < 2 * nq; j++) {       /* M^-1 of the columns of Kt, Dt */
        for (i = 0; i < nq; i++) x[i] = j < nq ? Kt[i * nq + j] : Dt[i * nq + j - nq];
        stance_lu_solve(nq, LU, piv, x);
        for (i = 0; i < nq; i++) J[(size_t)(nq + i) * ny + j] = x[i];
    }
    for (k = 0; muscles && k < na; k++) {
        const int l = s->lmadr[k];
        if (l < 0) continue;
        for (i = 0; i < nq; i++) x[i] = R[(size_t)k * nq + i] * mp[k].dF_dlm;
        stance_lu_solve(nq, LU, piv, x);
        for (i = 0; i < nq; i++) J[(size_t)(nq + i) * ny + l] = x[i];
        for (j = 0; j < nq; j++) J[(size_t)l * ny + j] = -mp[k].dv_dlmt * R[(size_t)k * nq + j];
        J[(size_t)l * ny + l] = mp[k].dv_dlm;
    }
}

/* the columns of dy'/dy by central differences of the whole derivative at (t, y) */
static void fd_column(stance_run *r, double t, const double *y, int j, double h, double *col,
                      double *yp, double *fp, double *fm)
{
    const int ny = r->s->ny;
    int i;
    memcpy(yp, y, (size_t)ny * sizeof *yp);
    yp[j] = y[j] + h;
    stance_sim_deriv(r, t, yp, fp);
    yp[j] = y[j] - h;
    stance_sim_deriv(r, t, yp, fm);
    for (i = 0; i < ny; i++) col[i] = (fp[i] - fm[i]) / (2 * h);
}

/* J's muscle blocks against central differences of stance_sim_deriv (the whole
 * right-hand side) at a state during the translation, on params/model/gait2392_70:
 *   dl_M'/dl_M = diag(dv/dl_M) (and no fiber on another's length),
 *   dl_M'/dq = -diag(dv/dl_MT) R,  dl_M'/dqd = 0,
 *   M dqd'/dl_M = R^T diag(dF/dl_M);
 * the moment arms R against stance_path_moment_arm; the 12 fastest eigenvalues of J
 * against those of the whole Jacobian (and the floor's terms alone missing them); the
 * solve W k = r against the block system with every fiber in it. */
static void test_muscle_blocks(void)
{
    const char *model = "params/model/gait2392_70";
    char err[STANCE_ERR_MAX];
    stance_world *wd = stance_world_load(model, NULL, "params/contact",
                                         "params/posture/quiet_stance.txt", err, sizeof err);
    stance_controller *ctl = malloc(sizeof *ctl);
    stance_sim_settings st;
    stance_sim *s = NULL;
    stance_run *r = NULL;
    stance_stiff *w = NULL;
    stance_result res;
    double *y = NULL, *col = NULL, *yp = NULL, *fp = NULL, *fm = NULL, *R = NULL, *ft = NULL,
           *Jfd = NULL, *Jw = NULL, e_ev = 0;
    double complex *ev_fd = NULL, *ev_j = NULL, *ev_f = NULL;
    int nfast_fd = 0, nfast_f = 0;
    double e_ll = 0, m_ll = 0, off_ll = 0, e_lq = 0, m_lq = 0, e_qdl = 0, m_qdl = 0, z_lqd = 0,
           e_R = 0, m_R = 0;
    const stance_muscle_partials *mp;
    const double *M;
    int nq, na, ny, i, j, k, nl = 0;
    if (!wd || !ctl || stance_controller_load("params/controller/default.txt", wd->m, ctl, err, sizeof err)) {
        printf("(%s not loadable, skipped: %s)\n", model, err);
        goto out;
    }
    stance_sim_settings_default(&st);
    st.direction_deg = 270.0;
    s = stance_world_sim(wd, ctl, &st, err, sizeof err);
    if (!s) { CHECK(0); goto out; }
    s->method = STANCE_INT_ROS3;         /* the workspace with the muscles' terms */
    s->rtol = 1e-4;
    s->atol = 1e-5;
    s->duration = 0.55;
    if (stance_sim_prepare(s, err, sizeof err)) { CHECK(0); goto out; }
    nq = s->m->nq;
    na = s->m->nmtu;
    ny = s->ny;
    r = stance_run_create(s);
    w = stance_stiff_create(s);
    y = calloc((size_t)ny, sizeof *y);
    col = calloc((size_t)ny, sizeof *col);
    yp = calloc((size_t)ny, sizeof *yp);
    fp = calloc((size_t)ny, sizeof *fp);
    fm = calloc((size_t)ny, sizeof *fm);
    ft = calloc((size_t)ny, sizeof *ft);
    R = calloc((size_t)na * nq, sizeof *R);
    Jfd = calloc((size_t)ny * ny, sizeof *Jfd);
    Jw = calloc((size_t)ny * ny, sizeof *Jw);
    ev_fd = calloc((size_t)ny, sizeof *ev_fd);
    ev_j = calloc((size_t)ny, sizeof *ev_j);
    ev_f = calloc((size_t)ny, sizeof *ev_f);
    if (!r || !w || !y || !col || !yp || !fp || !fm || !ft || !R || !Jfd || !Jw || !ev_fd || !ev_j
        || !ev_f) { CHECK(0); goto out; }
    stance_run_reset(r);
    CHECK(stance_run_simulate(r, &res) == 0);
    memcpy(y, r->y, (size_t)ny * sizeof *y);
    stance_stiff_free(r->stiff);         /* the run's own, replaced by the test's */
    r->stiff = w;
    CHECK(stance_stiff_prepare(r, r->t, y, 1e-3, ft) == 0);
    mp = stance_stiff_partials(w);
    M = stance_stiff_mass(w);
    stance_stiff_moment_arms(w, R);
    /* R against the paths' own moment arms (stance_sim_prepare's kinematics at y) */
    stance_data_set_state(s->m, r->d, y, y + nq);
    stance_kinematics(s->m, r->d);
    for (i = 0; i < na; i++)
        for (k = 0; k < nq; k++) {
            double ref = stance_path_moment_arm(s->m, r->d, i, s->m->dof_coord[k]);
            if (fabs(ref - R[(size_t)i * nq + k]) > e_R) e_R = fabs(ref - R[(size_t)i * nq + k]);
            if (fabs(ref) > m_R) m_R = fabs(ref);
        }
    /* the whole Jacobian by central differences, column by column */
    for (k = 0; k < ny; k++) {
        fd_column(r, r->t, y, k, 1e-8, col, yp, fp, fm);
        for (i = 0; i < ny; i++) Jfd[(size_t)i * ny + k] = col[i];
    }
    /* the fiber columns */
    for (i = 0; i < na; i++) {
        const int l = s->lmadr[i];
        if (l < 0) continue;
        nl++;
        for (j = 0; j < na; j++) {
            const int lj = s->lmadr[j];
            const double v = Jfd[(size_t)lj * ny + l];
            if (lj < 0) continue;
            if (j == i) {
                if (fabs(v - mp[i].dv_dlm) > e_ll) e_ll = fabs(v - mp[i].dv_dlm);
                if (fabs(v) > m_ll) m_ll = fabs(v);
            } else if (fabs(v) > off_ll) {
                off_ll = fabs(v);
            }
        }
        for (k = 0; k < nq; k++) {       /* M dqd'/dl_M = R^T dF/dl_M */
            double Mc = 0.0, ref = R[(size_t)i * nq + k] * mp[i].dF_dlm;
            for (j = 0; j < nq; j++) Mc += M[(size_t)k * nq + j] * Jfd[(size_t)(nq + j) * ny + l];
            if (fabs(Mc - ref) > e_qdl) e_qdl = fabs(Mc - ref);
            if (fabs(ref) > m_qdl) m_qdl = fabs(ref);
        }
    }
    /* the q and qd columns, fiber rows */
    for (k = 0; k < 2 * nq; k++)
        for (i = 0; i < na; i++) {
            const int l = s->lmadr[i];
            const double v = Jfd[(size_t)l * ny + k];
            if (l < 0) continue;
            if (k >= nq) {
                if (fabs(v) > z_lqd) z_lqd = fabs(v);
            } else {
                double ref = -mp[i].dv_dlmt * R[(size_t)i * nq + k];
                if (fabs(v - ref) > e_lq) e_lq = fabs(v - ref);
                if (fabs(ref) > m_lq) m_lq = fabs(ref);
            }
        }
    printf("muscle blocks at t = %.2f s, %d fibers (largest |entry|, error against differences of the "
           "derivative): R %.3g m, %.2g; dl_M'/dl_M %.3g /s, %.2g (other fibers %.2g); dl_M'/dq %.3g, %.2g; "
           "dl_M'/dqd 0, %.2g; M dqd'/dl_M %.3g, %.2g\n", r->t, nl, m_R, e_R, m_ll, e_ll, off_ll, m_lq,
           e_lq, z_lqd, m_qdl, e_qdl);
    CHECK(nl == 70);
    CHECK_MSG(m_R > 0.01 && e_R < 1e-12, "R vs stance_path_moment_arm: %.3g of %.3g", e_R, m_R);
    CHECK_MSG(m_ll > 100 && e_ll < 1e-4 * m_ll && off_ll == 0.0,
              "dl_M'/dl_M: %.3g of %.3g, off the diagonal %.3g", e_ll, m_ll, off_ll);
    CHECK_MSG(m_lq > 1 && e_lq < 1e-4 * m_lq, "dl_M'/dq: %.3g of %.3g", e_lq, m_lq);
    CHECK_MSG(z_lqd == 0.0, "dl_M'/dqd: %.3g", z_lqd);
    CHECK_MSG(m_qdl > 1e3 && e_qdl < 1e-4 * m_qdl, "M dqd'/dl_M: %.3g of %.3g", e_qdl, m_qdl);
    /* the fastest modes: J's eigenvalues against those of the whole Jacobian, and of
     * the floor's terms alone */
    for (k = 0; k < 2; k++) {
        stiff_dense(s, w, R, k == 0, Jw);
        if (eigenvalues(ny, Jw, k == 0 ? ev_j : ev_f)) { CHECK(0); goto out; }
    }
    if (eigenvalues(ny, Jfd, ev_fd)) { CHECK(0); goto out; }
    qsort(ev_fd, (size_t)ny, sizeof *ev_fd, by_real_part);
    qsort(ev_j, (size_t)ny, sizeof *ev_j, by_real_part);
    qsort(ev_f, (size_t)ny, sizeof *ev_f, by_real_part);
    for (k = 0; k < NFAST; k++) {
        double e = cabs(ev_j[k] - ev_fd[k]) / cabs(ev_fd[k]);
        if (e > e_ev) e_ev = e;
    }
    for (k = 0; k < ny; k++) {
        nfast_fd += creal(ev_fd[k]) < -1000.0;
        nfast_f += creal(ev_f[k]) < -1000.0;
    }
    printf("fastest eigenvalues (1/s), whole Jacobian / J / the floor's terms alone:");
    for (k = 0; k < NFAST; k += 2)
        printf(" %.0f/%.0f/%.0f", creal(ev_fd[k]), creal(ev_j[k]), creal(ev_f[k]));
    printf("; below -1000/s: %d / %d\n", nfast_fd, nfast_f);
    CHECK_MSG(e_ev < 0.01 && creal(ev_fd[0]) < -2000.0,
              "the %d fastest eigenvalues of J within %.3g of the whole Jacobian's (limit 1 %%)",
              NFAST, e_ev);
    CHECK_MSG(nfast_fd > nfast_f + 4, "the floor's terms alone miss the fiber modes: %d vs %d below -1000/s",
              nfast_fd, nfast_f);
    stance_stiff_reset(w);
    solve_residuals(s, r, w, r->t, y, 1.7e-3);
out:
    if (r && r->stiff != w) stance_stiff_free(w);
    stance_run_free(r);
    free(y);
    free(col);
    free(yp);
    free(fp);
    free(fm);
    free(ft);
    free(R);
    free(Jfd);
    free(Jw);
    free(ev_fd);
    free(ev_j);
    free(ev_f);
    free(s);
    free(ctl);
    stance_world_free(wd);
}

int main(void)
{
    char err[STANCE_ERR_MAX];
    fixture f;
    if (setup(&f, err)) {
        fprintf(stderr, "test_stiff: setup: %s\n", err);
        return 1;
    }
    test_blocks(&f);
    test_muscle_blocks();
    test_runs(&f);
    test_ros3_runs(&f);
    test_delay_resolution();
    test_stiff_reset(&f);
    teardown(&f);
    return check_report("test_stiff");
}
