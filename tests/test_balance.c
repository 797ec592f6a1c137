/* Static balance (src/analysis/balance.c): the QP against a closed form, a brute-force grid and
 * its optimality conditions; the balancing u_ff of the paper's model against the
 * forward dynamics of the simulator (ABA, contact, muscle evaluation: a different code
 * path from the solver's inverse dynamics and equilibrium solves). */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "stance/analysis/balance.h"
#include "stance/control/controller.h"
#include "stance/model/limit.h"
#include "stance/sim/sim.h"

#define MODEL70 "params/model/gait2392_70"

static unsigned long rng_state = 12345;
static double rnd(void)   /* uniform [0, 1), a fixed LCG: the same cases every run */
{
    rng_state = rng_state * 6364136223846793005UL + 1442695040888963407UL;
    return (double)((rng_state >> 11) & ((1UL << 53) - 1)) / 9007199254740992.0;
}

/* solve the n x n system M x = y by Gaussian elimination with partial pivoting */
static void gauss(int n, double *M, double *y)
{
    int i, j, k;
    for (k = 0; k < n; k++) {
        int p = k;
        for (i = k + 1; i < n; i++) if (fabs(M[i * n + k]) > fabs(M[p * n + k])) p = i;
        for (j = 0; j < n; j++) { double t = M[k * n + j]; M[k * n + j] = M[p * n + j]; M[p * n + j] = t; }
        { double t = y[k]; y[k] = y[p]; y[p] = t; }
        for (i = k + 1; i < n; i++) {
            double f = M[i * n + k] / M[k * n + k];
            for (j = k; j < n; j++) M[i * n + j] -= f * M[k * n + j];
            y[i] -= f * y[k];
        }
    }
    for (k = n - 1; k >= 0; k--) {
        for (j = k + 1; j < n; j++) y[k] -= M[k * n + j] * y[j];
        y[k] /= M[k * n + k];
    }
}

/* no bound active: u = r + W^-1 A^T (A W^-1 A^T)^-1 (b - A r) */
static void test_qp_closed_form(void)
{
    enum { N = 8, MR = 3 };
    double A[MR * N], b[MR], w[N], r[N], lo[N], hi[N], u[N], M[MR * MR], y[MR];
    int i, j, k, c, it;
    for (c = 0; c < 5; c++) {
        for (i = 0; i < MR * N; i++) A[i] = 2.0 * rnd() - 1.0;
        for (i = 0; i < N; i++) {
            w[i] = 0.5 + 1.5 * rnd();
            r[i] = 0.2 + 0.6 * rnd();
            lo[i] = -100.0;
            hi[i] = 100.0;
        }
        for (j = 0; j < MR; j++) {
            b[j] = 0.0;
            for (i = 0; i < N; i++) b[j] += A[j * N + i] * rnd();
        }
        CHECK(stance_balance_qp(N, MR, A, b, w, r, lo, hi, 1e-12, u, NULL, &it) == 0);
        for (j = 0; j < MR; j++) {
            y[j] = b[j];
            for (i = 0; i < N; i++) y[j] -= A[j * N + i] * r[i];
            for (k = 0; k < MR; k++) {
                M[j * MR + k] = 0.0;
                for (i = 0; i < N; i++) M[j * MR + k] += A[j * N + i] * A[k * N + i] / w[i];
            }
        }
        gauss(MR, M, y);
        for (i = 0; i < N; i++) {
            double ui = r[i];
            for (j = 0; j < MR; j++) ui += A[j * N + i] * y[j] / w[i];
            CHECK_NEAR(u[i], ui, 1e-10);
        }
        CHECK(it <= 3);   /* a quadratic dual: one Newton step, then the check */
    }
}

/* one row, three variables in [0, 1]: against the best point of a fine grid on the
 * plane a.u = b */
static void test_qp_bruteforce(void)
{
    int c;
    for (c = 0; c < 6; c++) {
        double a[3], b, w[3] = { 1, 1, 1 }, r[3], lo[3] = { 0, 0, 0 }, hi[3] = { 1, 1, 1 };
        double u[3], n1[3], n2[3], p[3], aa, best = INFINITY, ub[3] = { 0, 0, 0 }, f, lam;
        double s, t, len;
        int i, it, ok;
        for (i = 0; i < 3; i++) {
            a[i] = (2.0 * rnd() - 1.0) * 2.0;
            r[i] = c % 2 ? 0.0 : rnd();
            w[i] = 0.5 + rnd();
        }
        /* a right-hand side reachable in the box but with bounds active at the optimum */
        b = 0.0;
        for (i = 0; i < 3; i++) b += a[i] * (a[i] > 0 ? 0.9 : 0.1);
        ok = stance_balance_qp(3, 1, a, &b, w, r, lo, hi, 1e-12, u, &lam, &it);
        CHECK(ok == 0);
        CHECK_NEAR(a[0] * u[0] + a[1] * u[1] + a[2] * u[2], b, 1e-12);
        CHECK(it < 30);
        for (i = 0; i < 3; i++) CHECK(u[i] >= 0.0 && u[i] <= 1.0);
        /* null space of a: n1 = a x e, n2 = a x n1 */
        aa = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
        n1[0] = a[1]; n1[1] = -a[0]; n1[2] = 0.0;
        n2[0] = a[1] * n1[2] - a[2] * n1[1];
        n2[1] = a[2] * n1[0] - a[0] * n1[2];
        n2[2] = a[0] * n1[1] - a[1] * n1[0];
        len = sqrt(n1[0] * n1[0] + n1[1] * n1[1]);
        for (i = 0; i < 3; i++) n1[i] /= len;
        len = sqrt(n2[0] * n2[0] + n2[1] * n2[1] + n2[2] * n2[2]);
        for (i = 0; i < 3; i++) { n2[i] /= len; p[i] = a[i] * b / aa; }
        for (s = -2.0; s <= 2.0; s += 0.002)
            for (t = -2.0; t <= 2.0; t += 0.002) {
                double v[3];
                f = 0.0;
                for (i = 0; i < 3; i++) {
                    v[i] = p[i] + s * n1[i] + t * n2[i];
                    f += 0.5 * w[i] * (v[i] - r[i]) * (v[i] - r[i]);
                }
                if (v[0] < 0 || v[0] > 1 || v[1] < 0 || v[1] > 1 || v[2] < 0 || v[2] > 1) continue;
                if (f < best) { best = f; memcpy(ub, v, sizeof v); }
            }
        f = 0.0;
        for (i = 0; i < 3; i++) f += 0.5 * w[i] * (u[i] - r[i]) * (u[i] - r[i]);
        CHECK_MSG(f <= best + 1e-12, "case %d: QP %.9g above the grid's %.9g", c, f, best);
        CHECK_MSG(best - f < 0.01, "case %d: grid %.9g far above the QP %.9g", c, best, f);
        for (i = 0; i < 3; i++) CHECK_NEAR(u[i], ub[i], 0.03);
    }
}

/* Karush-Kuhn-Tucker conditions of a larger random case with many bounds active */
static void test_qp_kkt(void)
{
    enum { N = 30, MR = 6 };
    double A[MR * N], b[MR], w[N], r[N], lo[N], hi[N], u[N], lam[MR], g, u0[N];
    int i, j, it, nlo = 0, nhi = 0;
    for (i = 0; i < MR * N; i++) A[i] = 2.0 * rnd() - 1.0;
    /* references mostly outside the box [0.05, 0.6], b reachable from a point inside */
    for (i = 0; i < N; i++) {
        w[i] = 0.5 + rnd();
        r[i] = 2.0 * rnd() - 0.5;
        lo[i] = 0.05;
        hi[i] = 0.6;
        u0[i] = 0.05 + 0.55 * rnd();
    }
    for (j = 0; j < MR; j++) {
        b[j] = 0.0;
        for (i = 0; i < N; i++) b[j] += A[j * N + i] * u0[i];
    }
    CHECK(stance_balance_qp(N, MR, A, b, w, r, lo, hi, 1e-12, u, lam, &it) == 0);
    for (j = 0; j < MR; j++) {
        double s = 0.0;
        for (i = 0; i < N; i++) s += A[j * N + i] * u[i];
        CHECK_NEAR(s, b[j], 1e-11);
    }
    for (i = 0; i < N; i++) {
        g = w[i] * (u[i] - r[i]);
        for (j = 0; j < MR; j++) g -= A[j * N + i] * lam[j];
        /* stationarity: the gradient of the Lagrangian vanishes inside, points out of
         * the box at a bound */
        if (u[i] <= lo[i]) { nlo++; CHECK(g >= -1e-9); }
        else if (u[i] >= hi[i]) { nhi++; CHECK(g <= 1e-9); }
        else CHECK_NEAR(g, 0.0, 1e-9);
    }
    CHECK_MSG(nlo > 0 && nhi > 0, "bounds active: %d lower, %d upper", nlo, nhi);
}

/* redundant rows, infeasible problems */
static void test_qp_degenerate(void)
{
    double A[2 * 3] = { 1, 2, 3, 1, 2, 3 }, b[2] = { 2, 2 }, w[3] = { 1, 1, 1 };
    double lo[3] = { 0, 0, 0 }, hi[3] = { 1, 1, 1 }, u[3], u1[3];
    int it;
    CHECK(stance_balance_qp(3, 2, A, b, w, NULL, lo, hi, 1e-12, u, NULL, NULL) == 0);
    CHECK(stance_balance_qp(3, 1, A, b, w, NULL, lo, hi, 1e-12, u1, NULL, NULL) == 0);
    CHECK_NEAR(u[0], u1[0], 1e-12);
    CHECK_NEAR(u[2], u1[2], 1e-12);
    CHECK_NEAR(u[0], 2.0 / 14.0, 1e-12);   /* the minimal-norm point a b / |a|^2 */
    b[1] = 2.5;                             /* the same row asking for another value */
    CHECK(stance_balance_qp(3, 2, A, b, w, NULL, lo, hi, 1e-9, u, NULL, NULL) == -1);
    b[0] = 6.5;                             /* beyond 1 + 2 + 3 with u <= 1 */
    CHECK(stance_balance_qp(3, 1, A, b, w, NULL, lo, hi, 1e-9, u, NULL, &it) == -1);
    CHECK_MSG(it < 50, "an infeasible problem took %d iterations to give up", it);
    CHECK(u[0] == 1.0 && u[1] == 1.0 && u[2] == 1.0);   /* the nearest the box gets */
    b[0] = 6.0;                             /* exactly the corner u = 1 */
    CHECK(stance_balance_qp(3, 1, A, b, w, NULL, lo, hi, 1e-9, u, NULL, NULL) == 0);
    CHECK(u[0] == 1.0 && u[1] == 1.0 && u[2] == 1.0);
}

/* max |q̈| at t = 0 of a zero-gain, zero-delay run with feed-forward u */
static double initial_accel(const stance_world *w, const double *u, double *joint_max)
{
    stance_controller c;
    stance_sim_settings st;
    stance_sim *s;
    stance_run *r;
    char err[STANCE_ERR_MAX];
    double worst = -1.0;
    int k, nq = w->m->nq;
    memset(&c, 0, sizeof c);
    if (stance_controller_load("params/controller/zero-delay-p2d2.txt", w->m, &c, err, sizeof err)) {
        CHECK_MSG(0, "%s", err);
        return -1.0;
    }
    memset(c.kp, 0, sizeof c.kp);
    memset(c.kd, 0, sizeof c.kd);
    memcpy(c.uff, u, (size_t)w->m->nmtu * sizeof *u);
    stance_sim_settings_default(&st);
    st.perturbed = 0;
    s = stance_world_sim(w, &c, &st, err, sizeof err);
    if (!s) { CHECK_MSG(0, "%s", err); return -1.0; }
    r = stance_run_create(s);
    if (!r) { free(s); CHECK(!"run"); return -1.0; }
    stance_run_reset(r);
    stance_run_sync(r);
    *joint_max = 0.0;
    for (k = 0; k < nq; k++) {
        double a = fabs(r->dydt[nq + k]);
        if (a > worst) worst = a;
    }
    for (k = 0; k < s->njoint; k++) {
        double a = fabs(r->dydt[nq + s->joint_dof[k]]);
        if (a > *joint_max) *joint_max = a;
    }
    stance_run_free(r);
    free(s);
    return worst;
}

/* the required generalized force, applied with the floor at rest, holds the skeleton
 * still: forward dynamics by ABA (not the RNEA the requirement came from) */
static void test_required(void)
{
    char err[STANCE_ERR_MAX];
    stance_world *w = stance_world_load(MODEL70, "params/limits/demers2017.txt", "params/contact",
                                        "params/posture/knee_limit.txt", err, sizeof err);
    stance_data *d = calloc(1, sizeof *d);
    double tau[STANCE_MAX_COORD], lim[STANCE_MAX_COORD], zero[STANCE_MAX_COORD], worst = 0.0, g = 0.0;
    stance_plane pl;
    int k;
    double q[STANCE_MAX_COORD];
    if (!w || !d) { CHECK_MSG(0, "%s", err); free(d); stance_world_free(w); return; }
    /* the knees 2 degrees into the stops' transition (at the posture they touch it) */
    memcpy(q, w->q0, sizeof q);
    for (k = 0; k < w->m->nq; k++)
        if (strstr(w->m->coord_name[w->m->dof_coord[k]], "knee_angle")) q[k] += 2.0 * 3.14159265358979323846 / 180.0;
    stance_balance_required(w->m, w->contact, q, w->floor_y, d, tau);
    stance_data_init(w->m, d);
    memcpy(d->q, q, sizeof q);
    stance_kinematics(w->m, d);
    memset(d->fext, 0, sizeof d->fext);
    memset(&pl, 0, sizeof pl);
    pl.pos[1] = w->floor_y;
    CHECK(stance_contact_apply(w->m, w->contact, &pl, d, NULL) == 0);
    memset(lim, 0, sizeof lim);
    memset(zero, 0, sizeof zero);
    stance_limits_apply(w->m, q, zero, lim);
    for (k = 0; k < w->m->nq; k++) {
        d->tau[k] = tau[k] + lim[k];
        g += fabs(lim[k]);
    }
    CHECK(stance_aba(w->m, d) == 0);
    for (k = 0; k < w->m->nq; k++) if (fabs(d->qdd[k]) > worst) worst = fabs(d->qdd[k]);
    CHECK_MSG(worst < 1e-6, "max |qdd| = %g under the required force", worst);
    CHECK_MSG(g > 1.0, "the bent-back knees should load their stops (sum |tau_lim| = %g)", g);
    free(d);
    stance_world_free(w);
}

static void test_model(void)
{
    char err[STANCE_ERR_MAX];
    stance_world *w = stance_world_load(MODEL70, NULL, "params/contact",
                                        "params/posture/quiet_stance.txt", err, sizeof err);
    stance_balance_spec spec;
    stance_balance_report rep, rep2;
    double u[STANCE_MAX_MTU], un[STANCE_MAX_MTU], ufix[STANCE_MAX_MTU], up[STANCE_MAX_MTU];
    double eq7[STANCE_MAX_MTU], acc, jacc, acc7, jacc7, d_min = 0, d_near = 0, s_min = 0, s_near = 0;
    int i, nm;
    if (!w) { CHECK_MSG(0, "%s", err); return; }
    nm = w->m->nmtu;
    stance_balance_spec_default(&spec);
    CHECK_MSG(stance_balance_uff(w, &spec, u, &rep, err, sizeof err) == 0, "%s", err);
    CHECK(rep.joint_residual <= 1e-6);
    CHECK_MSG(rep.muscle_base <= 1e-9, "muscles on the pelvis rows: %g", rep.muscle_base);
    CHECK_MSG(rep.base_residual <= 1e-6, "posture imbalance %g", rep.base_residual);
    CHECK(rep.rounds >= 2 && rep.rounds <= 10);
    for (i = 0; i < nm; i++) {
        int j = stance_mtu_mirror(w->m, i);
        CHECK(u[i] >= w->mus[i].a_min && u[i] <= 1.0);
        if (j >= 0) CHECK(u[i] == u[j]);
    }
    /* the simulator's forward dynamics agrees that the body starts at rest... */
    acc = initial_accel(w, u, &jacc);
    CHECK_MSG(acc >= 0 && acc < 1e-5, "max |qdd(0)| = %g with the balancing u_ff", acc);
    /* ...where the paper's Eq 7 u_ff does not (so the check above can fail) */
    CHECK(stance_uff_load("params/uff/uff_p2.70_d2.70.txt", w->m, eq7, err, sizeof err) == 0);
    acc7 = initial_accel(w, eq7, &jacc7);
    CHECK_MSG(jacc7 > 1.0 && acc7 >= jacc7, "max |qdd(0)| = %g (joints %g) with the Eq 7 u_ff", acc7, jacc7);
    /* the nearest balanced pattern to the Eq 7 candidate: nearer to it than the
     * minimal one, with a larger sum of squares (both are feasible for both problems) */
    spec.uref = eq7;
    CHECK_MSG(stance_balance_uff(w, &spec, un, &rep2, err, sizeof err) == 0, "%s", err);
    for (i = 0; i < nm; i++) {
        d_min += (u[i] - eq7[i]) * (u[i] - eq7[i]);
        d_near += (un[i] - eq7[i]) * (un[i] - eq7[i]);
        s_min += u[i] * u[i];
        s_near += un[i] * un[i];
    }
    CHECK_MSG(d_near < d_min, "distance to Eq 7: nearest %g, minimal %g", d_near, d_min);
    CHECK_MSG(s_min < s_near, "sum of squares: minimal %g, nearest %g", s_min, s_near);
    CHECK_NEAR(rep2.dist2, d_near, 1e-12);
    acc = initial_accel(w, un, &jacc);
    CHECK_MSG(acc >= 0 && acc < 1e-5, "max |qdd(0)| = %g with the nearest balancing u_ff", acc);
    /* a balanced reference is its own nearest balanced pattern */
    spec.uref = u;
    CHECK(stance_balance_uff(w, &spec, ufix, &rep2, err, sizeof err) == 0);
    for (i = 0; i < nm; i++) CHECK_NEAR(ufix[i], u[i], 1e-8);
    /* one value per muscle: a larger feasible set, no larger a minimum */
    spec.uref = NULL;
    spec.symmetric = 0;
    CHECK(stance_balance_uff(w, &spec, up, &rep2, err, sizeof err) == 0);
    CHECK(rep2.sumsq <= rep.sumsq + 1e-12);
    /* a prescribed co-contraction: ||u||^2 over the types as asked, still balanced */
    spec.symmetric = 1;
    {
        double c = 0.0;
        CHECK_MSG(stance_balance_uff_norm(w, &spec, 2.0, up, &c, &rep2, err, sizeof err) == 0,
                  "%s", err);
        CHECK_NEAR(rep2.sumsq / 2.0, 2.0, 1e-6);
        CHECK(c > 0.0 && rep2.joint_residual <= 1e-6);
        acc = initial_accel(w, up, &jacc);
        /* larger forces: the equilibrium solves (1e-10 relative) leave more */
        CHECK_MSG(acc >= 0 && acc < 1e-4, "max |qdd(0)| = %g at ||u||^2 = 2", acc);
        spec.uref = eq7;
        CHECK_MSG(stance_balance_uff_norm(w, &spec, 3.0, up, &c, &rep2, err, sizeof err) == 0,
                  "%s", err);
        CHECK_NEAR(rep2.sumsq / 2.0, 3.0, 1e-6);
        CHECK(c > 1.0);    /* the Eq 7 candidate has 1.44: scaled up */
        spec.uref = NULL;
        CHECK(stance_balance_uff_norm(w, &spec, 0.01, up, &c, &rep2, err, sizeof err) == -1);
        CHECK_MSG(strstr(err, "below the least") != NULL, "%s", err);
    }
    /* too little activation allowed: an error naming the coordinates */
    spec.symmetric = 1;
    spec.umax = 0.011;
    CHECK(stance_balance_uff(w, &spec, up, &rep2, err, sizeof err) == -1);
    CHECK_MSG(strstr(err, "fall short") && strstr(err, "ankle_angle"), "%s", err);
    spec.umax = 0.005;   /* below a_min */
    CHECK(stance_balance_uff(w, &spec, up, &rep2, err, sizeof err) == -1);
    CHECK_MSG(strstr(err, "minimum activation") != NULL, "%s", err);
    stance_world_free(w);
}

int main(void)
{
    test_qp_closed_form();
    test_qp_bruteforce();
    test_qp_kkt();
    test_qp_degenerate();
    test_required();
    test_model();
    return check_report("test_balance");
}
