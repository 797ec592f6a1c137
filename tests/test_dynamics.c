/* Tests of the multibody dynamics against independent computations: CRBA + Cholesky vs
 * ABA, RNEA as ABA's inverse, finite differences of positions for every velocity and of
 * velocities for every acceleration (velocity-product terms, knee splines included),
 * kinetic energy from per-body sums vs qd^T M qd, J^T f vs virtual work, energy
 * conservation in free fall, closed-form single-body cases, the pelvis singularity. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "rand.h"
#include "energy.h"
#include "fixture.h"
#include "stance/dynamics/dynamics.h"
#include "stance/math/spatial.h"

#define MODEL70 "params/model/gait2392_70"

/* a random state within the coordinates' ranges, speeds and forces */
static void random_state(const stance_model *m, stance_data *d, unsigned long long *s)
{
    int k, b, i;
    stance_data_init(m, d);
    for (k = 0; k < m->nq; k++) {
        int c = m->dof_coord[k];
        double lo = m->coord_range[c][0], hi = m->coord_range[c][1], mid = 0.5 * (lo + hi), w = hi - lo;
        if (m->coord_type[c] == STANCE_COORD_TRANSLATIONAL) {
            d->q[k] = m->coord_default[c] + tr_uniform(s, -0.1, 0.1);
            d->qd[k] = tr_uniform(s, -1, 1);
        } else {
            d->q[k] = mid + tr_uniform(s, -0.4, 0.4) * w;
            d->qd[k] = tr_uniform(s, -3, 3);
        }
        d->tau[k] = tr_uniform(s, -40, 40);
    }
    for (b = 1; b < m->nbody; b++)
        for (i = 0; i < 6; i++) d->fext[b][i] = (b % 3 == 0) ? tr_uniform(s, -20, 20) : 0.0;
}

/* solve M x = r (n x n SPD) by the test's own Cholesky */
static int cholesky_solve(int n, const double *M, const double *r, double *x)
{
    double *L = calloc((size_t)n * (size_t)n, sizeof *L);
    int i, j, k;
    if (!L) return -1;
    for (j = 0; j < n; j++) {
        double s = M[n * j + j];
        for (k = 0; k < j; k++) s -= L[n * j + k] * L[n * j + k];
        if (s <= 0) { free(L); return -1; }
        L[n * j + j] = sqrt(s);
        for (i = j + 1; i < n; i++) {
            double t = M[n * i + j];
            for (k = 0; k < j; k++) t -= L[n * i + k] * L[n * j + k];
            L[n * i + j] = t / L[n * j + j];
        }
    }
    for (i = 0; i < n; i++) {
        double t = r[i];
        for (k = 0; k < i; k++) t -= L[n * i + k] * x[k];
        x[i] = t / L[n * i + i];
    }
    for (i = n - 1; i >= 0; i--) {
        double t = x[i];
        for (k = i + 1; k < n; k++) t -= L[n * k + i] * x[k];
        x[i] = t / L[n * i + i];
    }
    free(L);
    return 0;
}

static double maxabs(int n, const double *x)
{
    double s = 0;
    int i;
    for (i = 0; i < n; i++) if (fabs(x[i]) > s) s = fabs(x[i]);
    return s;
}

/* ABA against M^-1 (tau - C) from CRBA and RNEA; RNEA(ABA(tau)) = tau */
static void test_aba_crba_rnea(const stance_model *m, const char *label)
{
    stance_data *d = calloc(1, sizeof *d);
    int n = m->nq, trial, k;
    double *M = calloc((size_t)n * n, sizeof *M), C[STANCE_MAX_COORD], r[STANCE_MAX_COORD];
    double x[STANCE_MAX_COORD], zero[STANCE_MAX_COORD] = { 0 }, tau2[STANCE_MAX_COORD];
    double worst_aba = 0, worst_rnea = 0, worst_sym = 0;
    unsigned long long s = 12345;
    for (trial = 0; trial < 25; trial++) {
        double qdd[STANCE_MAX_COORD], sc;
        int i, j;
        random_state(m, d, &s);
        CHECK(stance_aba(m, d) == 0);
        memcpy(qdd, d->qdd, sizeof qdd);
        stance_crba(m, d, M);
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) {
                double e = fabs(M[n * i + j] - M[n * j + i]);
                if (e > worst_sym) worst_sym = e;
            }
        stance_rnea(m, d, zero, C);
        for (k = 0; k < n; k++) r[k] = d->tau[k] - C[k];
        CHECK(cholesky_solve(n, M, r, x) == 0);
        sc = maxabs(n, qdd) > 1 ? maxabs(n, qdd) : 1;
        for (k = 0; k < n; k++)
            if (fabs(x[k] - qdd[k]) / sc > worst_aba) worst_aba = fabs(x[k] - qdd[k]) / sc;
        stance_rnea(m, d, qdd, tau2);
        sc = maxabs(n, d->tau) > 1 ? maxabs(n, d->tau) : 1;
        for (k = 0; k < n; k++)
            if (fabs(tau2[k] - d->tau[k]) / sc > worst_rnea) worst_rnea = fabs(tau2[k] - d->tau[k]) / sc;
    }
    CHECK_MSG(worst_aba < 1e-9, "%s: ABA vs CRBA relative error %.3g", label, worst_aba);
    CHECK_MSG(worst_rnea < 1e-9, "%s: RNEA(ABA) relative error %.3g", label, worst_rnea);
    CHECK_MSG(worst_sym < 1e-12, "%s: mass matrix asymmetry %.3g", label, worst_sym);
    printf("  %s: ABA vs CRBA %.2e, RNEA(ABA) vs tau %.2e (relative)\n", label, worst_aba, worst_rnea);
    free(M);
    free(d);
}

/* set q = q0 + t qd0 + t^2/2 qdd0, qd = qd0 + t qdd0, and run the kinematics */
static void at_time(const stance_model *m, stance_data *d, const double *q0, const double *qd0,
                    const double *qdd0, double t)
{
    int k;
    for (k = 0; k < m->nq; k++) {
        d->q[k] = q0[k] + t * qd0[k] + 0.5 * t * t * qdd0[k];
        d->qd[k] = qd0[k] + t * qdd0[k];
    }
    stance_kinematics(m, d);
}

/* classical acceleration (ground coords) of body point p from the spatial acceleration
 * a (body coords) and velocity v: a_o + α × p + ω × (v_o + ω × p) */
static void point_accel(const stance_data *d, int b, const double p[3], double out[3])
{
    const double *v = d->v[b], *a = d->a[b];
    double t[3], u[3], w[3], acc[3];
    stm_v3_cross(v, p, t);                         /* ω × p            */
    u[0] = v[3] + t[0]; u[1] = v[4] + t[1]; u[2] = v[5] + t[2];
    stm_v3_cross(v, u, w);                         /* ω × (v_o + ω × p) */
    stm_v3_cross(a, p, t);                         /* α × p            */
    acc[0] = a[3] + t[0] + w[0]; acc[1] = a[4] + t[1] + w[1]; acc[2] = a[5] + t[2] + w[2];
    stm_m3_mulv(d->xmat[b], acc, out);
}

/* velocities vs d/dt of positions; accelerations (hence S and cJ) vs d/dt of velocities */
static void test_finite_differences(const stance_model *m0, const char *label)
{
    stance_model *m = malloc(sizeof *m);
    stance_data *d = calloc(1, sizeof *d), *dp = calloc(1, sizeof *dp), *dm = calloc(1, sizeof *dm);
    double q0[STANCE_MAX_COORD], qd0[STANCE_MAX_COORD], qdd0[STANCE_MAX_COORD], tau[STANCE_MAX_COORD];
    double worst_v = 0, worst_w = 0, worst_a = 0, worst_j = 0;
    unsigned long long s = 777;
    int trial, b, k, i;
    memcpy(m, m0, sizeof *m);
    m->gravity[0] = m->gravity[1] = m->gravity[2] = 0.0;   /* a[] then is the true acceleration */
    for (trial = 0; trial < 10; trial++) {
        random_state(m, d, &s);
        memset(d->fext, 0, sizeof d->fext);
        memset(dp->fext, 0, sizeof dp->fext);
        memset(dm->fext, 0, sizeof dm->fext);
        memcpy(q0, d->q, sizeof q0);
        memcpy(qd0, d->qd, sizeof qd0);
        for (k = 0; k < m->nq; k++) qdd0[k] = tr_uniform(&s, -5, 5);
        stance_rnea(m, d, qdd0, tau);           /* fills d->a for these accelerations */
        for (b = 1; b < m->nbody; b++) {
            const double h1 = 1e-6, h2 = 1e-5;
            const double *p = m->body_com[b];
            double pp[3], pm[3], v[3], w[3], vp[3], vm[3], acc[3], Rd[9], W[9];
            /* point velocity */
            at_time(m, dp, q0, qd0, qdd0, h1);
            at_time(m, dm, q0, qd0, qdd0, -h1);
            stance_point_pos(m, dp, b, p, pp);
            stance_point_pos(m, dm, b, p, pm);
            stance_point_vel(m, d, b, p, v);
            for (i = 0; i < 3; i++) {
                double e = fabs((pp[i] - pm[i]) / (2 * h1) - v[i]) / (1 + fabs(v[i]));
                if (e > worst_v) worst_v = e;
            }
            /* angular velocity: skew(ω) = Ṙ R^T in ground */
            for (i = 0; i < 9; i++) Rd[i] = (dp->xmat[b][i] - dm->xmat[b][i]) / (2 * h1);
            stm_m3_mult(Rd, d->xmat[b], W);
            stm_m3_mulv(d->xmat[b], d->v[b], w);
            {
                double e = fabs(W[7] - w[0]) + fabs(W[2] - w[1]) + fabs(W[3] - w[2]);
                e /= 1 + fabs(w[0]) + fabs(w[1]) + fabs(w[2]);
                if (e > worst_w) worst_w = e;
            }
            /* point acceleration */
            at_time(m, dp, q0, qd0, qdd0, h2);
            at_time(m, dm, q0, qd0, qdd0, -h2);
            stance_point_vel(m, dp, b, p, vp);
            stance_point_vel(m, dm, b, p, vm);
            point_accel(d, b, p, acc);
            for (i = 0; i < 3; i++) {
                double e = fabs((vp[i] - vm[i]) / (2 * h2) - acc[i]) / (1 + fabs(acc[i]));
                if (e > worst_a) worst_a = e;
            }
        }
        /* J^T f of a point force equals the virtual work f . dp/dq_k */
        for (b = 1; b < m->nbody; b++) {
            double f[3] = { tr_uniform(&s, -10, 10), tr_uniform(&s, -10, 10), tr_uniform(&s, -10, 10) };
            double p[3] = { 0.05, -0.1, 0.02 }, gen[STANCE_MAX_COORD] = { 0 };
            stance_kinematics(m, d);
            stance_point_force_gen(m, d, b, p, f, gen);
            for (k = 0; k < m->nq; k++) {
                double pp[3], pm[3], h = 1e-6, vw;
                memcpy(dp->q, q0, sizeof q0);
                memcpy(dm->q, q0, sizeof q0);
                memset(dp->qd, 0, sizeof dp->qd);
                memset(dm->qd, 0, sizeof dm->qd);
                dp->q[k] += h;
                dm->q[k] -= h;
                stance_kinematics(m, dp);
                stance_kinematics(m, dm);
                stance_point_pos(m, dp, b, p, pp);
                stance_point_pos(m, dm, b, p, pm);
                vw = (f[0] * (pp[0] - pm[0]) + f[1] * (pp[1] - pm[1]) + f[2] * (pp[2] - pm[2])) / (2 * h);
                if (fabs(vw - gen[k]) / (1 + fabs(vw)) > worst_j) worst_j = fabs(vw - gen[k]) / (1 + fabs(vw));
            }
        }
    }
    CHECK_MSG(worst_v < 1e-7, "%s: point velocity vs FD %.3g", label, worst_v);
    CHECK_MSG(worst_w < 1e-7, "%s: angular velocity vs FD %.3g", label, worst_w);
    CHECK_MSG(worst_a < 1e-6, "%s: point acceleration vs FD %.3g", label, worst_a);
    CHECK_MSG(worst_j < 1e-7, "%s: J^T f vs virtual work %.3g", label, worst_j);
    printf("  %s: FD rel. errors: velocity %.1e, angular %.1e, acceleration %.1e, J^T f %.1e\n",
           label, worst_v, worst_w, worst_a, worst_j);
    free(m); free(d); free(dp); free(dm);
}

/* kinetic energy by per-body sums (m v_c^2 + ω^T Ic ω)/2 */
static double kinetic_energy(const stance_model *m, const stance_data *d)
{
    double ke = 0;
    int b;
    for (b = 1; b < m->nbody; b++) {
        const double *J = m->body_inertia[b], *w = d->v[b];
        double vc[3], Iw[3];
        stance_point_vel(m, d, b, m->body_com[b], vc);
        Iw[0] = J[0] * w[0] + J[3] * w[1] + J[4] * w[2];
        Iw[1] = J[3] * w[0] + J[1] * w[1] + J[5] * w[2];
        Iw[2] = J[4] * w[0] + J[5] * w[1] + J[2] * w[2];
        ke += 0.5 * m->body_mass[b] * stm_v3_dot(vc, vc) + 0.5 * stm_v3_dot(w, Iw);
    }
    return ke;
}

static double potential_energy(const stance_model *m, const stance_data *d)
{
    double pe = 0, p[3];
    int b;
    for (b = 1; b < m->nbody; b++) {
        stance_body_com_pos(m, d, b, p);
        pe -= m->body_mass[b] * stm_v3_dot(m->gravity, p);
    }
    return pe;
}

static void test_mass_matrix_energy(const stance_model *m, const char *label)
{
    stance_data *d = calloc(1, sizeof *d);
    int n = m->nq, trial, i, j;
    double *M = calloc((size_t)n * n, sizeof *M), worst = 0;
    unsigned long long s = 99;
    for (trial = 0; trial < 10; trial++) {
        double qMq = 0, ke;
        random_state(m, d, &s);
        stance_crba(m, d, M);
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) qMq += d->qd[i] * M[n * i + j] * d->qd[j];
        ke = kinetic_energy(m, d);
        if (fabs(0.5 * qMq - ke) / ke > worst) worst = fabs(0.5 * qMq - ke) / ke;
    }
    CHECK_MSG(worst < 1e-12, "%s: qd^T M qd / 2 vs per-body kinetic energy: %.3g", label, worst);
    free(M);
    free(d);
}

/* qdd from ABA, no forces */
static void aba_accel(const stance_model *m, stance_data *d)
{
    stance_aba(m, d);
}

/* the unactuated, undamped model tumbling under gravity conserves energy */
static void test_energy(const stance_model *m, const char *label)
{
    stance_data *d = calloc(1, sizeof *d);
    unsigned long long s = 4242;
    double e0, e1, ke0, drift = 0, h = 1e-4;
    int step, k;
    random_state(m, d, &s);
    memset(d->tau, 0, sizeof d->tau);
    memset(d->fext, 0, sizeof d->fext);
    for (k = 0; k < m->nq; k++) d->qd[k] *= 0.5;
    stance_kinematics(m, d);
    ke0 = kinetic_energy(m, d);
    e0 = ke0 + potential_energy(m, d);
    for (step = 0; step < 5000; step++) {         /* 0.5 s */
        te_rk4_step(m, d, h, aba_accel);
        stance_kinematics(m, d);
        e1 = kinetic_energy(m, d) + potential_energy(m, d);
        if (fabs(e1 - e0) > drift) drift = fabs(e1 - e0);
    }
    /* bound: 1e-8 of the initial kinetic energy over 0.5 s at h = 0.1 ms (RK4 error ~h^4) */
    CHECK_MSG(drift < 1e-8 * ke0, "%s: energy drift %.3g J of kinetic %.3g J", label, drift, ke0);
    printf("  %s: energy drift over 0.5 s (RK4, h = 0.1 ms): %.2e J of %.2f J kinetic\n", label, drift, ke0);
    free(d);
}

/* at rest with no forces the whole model falls with g: joint accelerations vanish */
static void test_free_fall(const stance_model *m, const char *label)
{
    stance_data *d = calloc(1, sizeof *d);
    int ty = stance_coord_index(m, "pelvis_ty"), k;
    double worst = 0;
    unsigned long long s = 5;
    random_state(m, d, &s);
    memset(d->qd, 0, sizeof d->qd);
    memset(d->tau, 0, sizeof d->tau);
    memset(d->fext, 0, sizeof d->fext);
    CHECK(stance_aba(m, d) == 0);
    for (k = 0; k < m->nq; k++) {
        double expect = (m->dof_coord[k] == ty) ? m->gravity[1] : 0.0;
        if (fabs(d->qdd[k] - expect) > worst) worst = fabs(d->qdd[k] - expect);
    }
    CHECK_MSG(ty >= 0 && worst < 1e-9, "%s: free fall error %.3g", label, worst);
    free(d);
}

/* pendulum about a pin: θ'' = -m g l sin θ / (Izz + m l^2) */
static void test_pendulum(void)
{
    char err[STANCE_ERR_MAX];
    stance_model *m = calloc(1, sizeof *m);
    stance_data *d = calloc(1, sizeof *d);
    double l = 0.7, mass = 3.0, izz = 0.2, th = 0.6, qd = 1.3, expect;
    int b, c, lin, k, r;
    strcpy(m->name, "pendulum");
    strcpy(m->body_name[0], "ground");
    m->body_parent[0] = -1;
    m->nbody = 1;
    m->gravity[1] = -9.81;
    lin = fx_func(m, "", STANCE_FN_LINEAR, 1.0, 0.0);
    b = fx_body(m, "bob", 0, mass, 0, -l, 0, 0.1, 0.1, izz, 0, 0, 0);
    c = fx_coord(m, "theta", b, STANCE_COORD_ROTATIONAL, 0, -3, 3);
    fx_axis(m, b, 0, 0, 0, 1, c, lin);
    r = stance_model_finalize(m, err, sizeof err);
    CHECK_MSG(r == 0, "%s", err);
    if (r == 0) {
        stance_data_init(m, d);
        d->q[0] = th;
        d->qd[0] = qd;
        for (k = 0; k < 3; k++) stance_aba(m, d);
        expect = -mass * 9.81 * l * sin(th) / (izz + mass * l * l);
        CHECK_NEAR(d->qdd[0], expect, 1e-12);
    }
    free(m);
    free(d);
}

/* pelvis_list = ±90°: the Euler angles are singular and ABA says so */
static void test_singularity(const stance_model *m)
{
    stance_data *d = calloc(1, sizeof *d);
    int c = stance_coord_index(m, "pelvis_list");
    stance_data_init(m, d);
    d->q[m->coord_dof[c]] = 0.5 * 3.14159265358979323846;
    CHECK(stance_aba(m, d) == -1);
    CHECK(d->warning & STANCE_WARN_SINGULAR_JOINT);
    d->warning = 0;
    d->q[m->coord_dof[c]] = 0.3;
    CHECK(stance_aba(m, d) == 0);
    CHECK(d->warning == 0);
    free(d);
}

/* Euler angle extraction inverts stance_rot_xyz */
static void test_euler(void)
{
    unsigned long long s = 31;
    double worst = 0;
    int t, i;
    for (t = 0; t < 200; t++) {
        double a[3] = { tr_uniform(&s, -3, 3), tr_uniform(&s, -1.5, 1.5), tr_uniform(&s, -3, 3) }, R[9], b[3];
        stance_rot_xyz(a, R);
        stance_rot_to_xyz(R, b);
        for (i = 0; i < 3; i++) if (fabs(a[i] - b[i]) > worst) worst = fabs(a[i] - b[i]);
    }
    CHECK_MSG(worst < 1e-9, "Euler XYZ round trip %.3g", worst);
}

/* whole-body mass and mass center equal the sums over the bodies */
static void test_com(const stance_model *m, double expect_mass, const char *label)
{
    stance_data *d = calloc(1, sizeof *d);
    double com[3], vcom[3], mt, sum[3] = { 0, 0, 0 }, msum = 0, p[3];
    unsigned long long s = 8;
    int b, i;
    random_state(m, d, &s);
    stance_kinematics(m, d);
    mt = stance_com(m, d, com, vcom);
    for (b = 1; b < m->nbody; b++) {
        /* mass center in ground: R (com) + origin, computed here by hand */
        const double *R = d->xmat[b], *c = m->body_com[b];
        for (i = 0; i < 3; i++)
            p[i] = d->xpos[b][i] + R[3 * i] * c[0] + R[3 * i + 1] * c[1] + R[3 * i + 2] * c[2];
        for (i = 0; i < 3; i++) sum[i] += m->body_mass[b] * p[i];
        msum += m->body_mass[b];
    }
    CHECK_MSG(fabs(mt - expect_mass) < 1e-9, "%s: total mass %.12g, expected %.12g", label, mt, expect_mass);
    CHECK_NEAR(mt, msum, 1e-12);
    for (i = 0; i < 3; i++) CHECK_NEAR(com[i], sum[i] / msum, 1e-12);
    free(d);
}

/* the stages of an evaluation: kinematics -> VELOCITY, forces marked -> FORCE, ABA ->
 * ACCELERATION; overwriting q drops the stage to NONE, and ABA without the kinematics of
 * the new q (or without forces marked) is refused, leaving qdd alone */
static void test_stages(const stance_model *m)
{
    static stance_data d;
    double q[STANCE_MAX_COORD], qd[STANCE_MAX_COORD], qdd[STANCE_MAX_COORD];
    unsigned long e;
    int k;
    stance_data_init(m, &d);
    CHECK(d.stage == STANCE_STAGE_NONE);
    CHECK(stance_aba_current(m, &d) == STANCE_STAGE_ERR);
    CHECK(stance_data_mark_forces(&d) == STANCE_STAGE_ERR && d.stage == STANCE_STAGE_NONE);
    e = d.kin_epoch;
    stance_kinematics(m, &d);
    CHECK(d.stage == STANCE_STAGE_VELOCITY && d.kin_epoch == e + 1);
    CHECK(stance_aba_current(m, &d) == STANCE_STAGE_ERR);     /* forces not marked */
    CHECK(stance_data_mark_forces(&d) == 0 && d.stage == STANCE_STAGE_FORCE);
    CHECK(stance_aba_current(m, &d) == 0 && d.stage == STANCE_STAGE_ACCELERATION);
    /* changing tau after ACCELERATION: ABA again is fine */
    d.tau[m->nq - 1] += 1.0;
    CHECK(stance_aba_current(m, &d) == 0 && d.stage == STANCE_STAGE_ACCELERATION);
    memcpy(qdd, d.qdd, sizeof qdd);
    /* a new q: refused until the kinematics are run again */
    for (k = 0; k < m->nq; k++) { q[k] = d.q[k] + 0.01; qd[k] = d.qd[k] - 0.1; }
    stance_data_set_state(m, &d, q, qd);
    CHECK(d.stage == STANCE_STAGE_NONE);
    CHECK(memcmp(d.q, q, (size_t)m->nq * sizeof *q) == 0);
    CHECK(memcmp(d.qd, qd, (size_t)m->nq * sizeof *qd) == 0);
    CHECK(stance_aba_current(m, &d) == STANCE_STAGE_ERR);
    CHECK(memcmp(d.qdd, qdd, sizeof qdd) == 0);               /* nothing computed */
    /* writing q directly, then invalidating, is refused just the same */
    stance_kinematics(m, &d);
    CHECK(stance_data_mark_forces(&d) == 0);
    d.q[0] += 0.01;
    stance_data_invalidate(&d);
    CHECK(stance_aba_current(m, &d) == STANCE_STAGE_ERR);
    /* stance_aba runs every stage itself */
    CHECK(stance_aba(m, &d) == 0 && d.stage == STANCE_STAGE_ACCELERATION);
}

int main(void)
{
    char err[STANCE_ERR_MAX];
    stance_model *fx = fixture_model(err, sizeof err), *g;
    CHECK_MSG(fx != NULL, "fixture: %s", err);
    if (fx) {
        test_aba_crba_rnea(fx, "fixture");
        test_finite_differences(fx, "fixture");
        test_mass_matrix_energy(fx, "fixture");
        test_energy(fx, "fixture");
        test_free_fall(fx, "fixture");
        test_singularity(fx);
        test_stages(fx);
        test_com(fx, 11.777 + 9.3 + 3.7 + 1.25 + 34.24, "fixture");
    }
    test_pendulum();
    test_euler();
    g = stance_model_load(MODEL70, err, sizeof err);
    CHECK_MSG(g != NULL, "%s", err);
    if (g) {
        CHECK(g->nq == 21);
        test_aba_crba_rnea(g, "gait2392_70");
        test_finite_differences(g, "gait2392_70");
        test_mass_matrix_energy(g, "gait2392_70");
        test_energy(g, "gait2392_70");
        test_free_fall(g, "gait2392_70");
        test_singularity(g);
        test_stages(g);
        /* sum of the 12 body masses of gait2392 (osim BodySet), by hand */
        test_com(g, 11.777 + 2 * (9.3014 + 3.7075 + 0.1 + 1.25 + 0.2166) + 34.2366, "gait2392_70");
        stance_model_free(g);
    }
    free(fx);
    return check_report("test_dynamics");
}
