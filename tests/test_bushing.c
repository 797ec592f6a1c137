/* Bushings (src/dynamics/bushing.c, src/model/bush.c, bushings.txt in model_read.c and
 * model_write.c, src/import/osim_bushing.c, the export) and the expression evaluator
 * (src/math/expr.c), against independent computations:
 *  - expressions against their closed forms computed here (precedence, ^ to the right,
 *    unary minus under ^, functions, folding), and errors at their character;
 *  - the generalised forces (RNEA without minus with the bushings) against minus the
 *    central differences of the potential V, computed here from the body poses with a
 *    deflection of our own: 1/2 sum k q^2 (linear), the integrals of the cubic
 *    polynomials (expression);
 *  - the damping's power against -sum c qdot^2 with qdot by central differences of the
 *    deflection along the velocity; energy conserved over an RK4 run without damping;
 *  - simulate's derivative on the 70-muscle world with a bushing added against ABA on
 *    the run's own forces plus the bushing's, and the static balance's required torque
 *    less the bushing's generalised force;
 *  - bushings.txt round trip bit for bit, PATH:LINE errors; export then import bit for
 *    bit; OpenSim 3 and 4 syntax; DeMers 2017 as shipped (three bushings). */
#include "check.h"
#include "energy.h"
#include "files.h"
#include "fixture.h"
#include "world70.h"
#include "stance/analysis/balance.h"
#include "stance/dynamics/bushing.h"
#include "stance/dynamics/dynamics.h"
#include "stance/import/osim.h"
#include "stance/import/osim_export.h"
#include "stance/math/expr.h"
#include "stance/math/spatial.h"
#include "stance/model/model.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char tmpdir[64];
static const char *const XYZ[3] = { "x", "y", "z" };

/* ------------------------------------------------------------ expressions */

static double ev(const char *s, const double *x)
{
    int code[256], n, pos;
    double val[256];
    char why[200];
    if (stance_expr_compile(s, -1, XYZ, 3, code, val, 256, &n, &pos, why, sizeof why)) {
        fprintf(stderr, "'%s': character %d: %s\n", s, pos, why);
        return NAN;
    }
    return stance_expr_eval(code, val, n, x);
}

static int ninstr(const char *s)
{
    int code[256], n, pos;
    double val[256];
    char why[200];
    if (stance_expr_compile(s, -1, XYZ, 3, code, val, 256, &n, &pos, why, sizeof why)) return -1;
    return n;
}

/* compile must fail at character want_pos with a reason containing want */
static void bad_expr(const char *s, int cap, int want_pos, const char *want)
{
    int code[256], n, pos;
    double val[256];
    char why[200];
    int rc = stance_expr_compile(s, -1, XYZ, 3, code, val, cap, &n, &pos, why, sizeof why);
    CHECK_MSG(rc == -1 && pos == want_pos && strstr(why, want), "'%s': rc %d, character %d (want %d): %s", s,
              rc, pos, want_pos, why);
}

static void test_expr(void)
{
    const double x[3] = { 0.37, -1.3, 2.5 };
    const double a = x[0], b = x[1], c = x[2];
    int i;
    CHECK(ev("1+2*3", x) == 7.0);
    CHECK(ev("(1+2)*3", x) == 9.0);
    CHECK(ev("10-4-3", x) == 3.0);             /* left associative */
    CHECK(ev("64/4/2", x) == 8.0);
    CHECK(ev("2^3^2", x) == 512.0);            /* right associative */
    CHECK(ev("-2^2", x) == -4.0);              /* -(2^2) */
    CHECK(ev("(-2)^2", x) == 4.0);
    CHECK(ev("2^-1", x) == 0.5);
    CHECK(ev("2^-1*4", x) == 2.0);             /* (2^-1)*4 */
    CHECK(ev("-x^2", x) == -(a * a));
    CHECK(ev("-x*y", x) == (-a) * b);
    CHECK(ev("2*-y", x) == 2 * -b);
    CHECK(ev("--x", x) == a);
    CHECK(ev("x-y-z", x) == (a - b) - c);
    CHECK(ev("x-y*z+x/y", x) == (a - b * c) + a / b);
    CHECK(ev("y^3", x) == b * b * b);          /* integer powers by multiplication */
    CHECK(ev("y^2", x) == b * b);
    CHECK(ev("z^-2", x) == (1 / c) * (1 / c));
    CHECK(ev("z^0.5", x) == sqrt(c));
    CHECK(ev("z^1.5", x) == pow(c, 1.5));
    CHECK(ev("z^x", x) == pow(c, a));
    CHECK(ev("z^(1+1)", x) == c * c);          /* a folded constant exponent */
    CHECK(ev(" 1.5e-1 * x + .5 ", x) == 0.15 * a + 0.5);
    CHECK(ev("1E+2", x) == 100.0);
    CHECK(ev("sin(x)+cos(y)*tan(z)", x) == sin(a) + cos(b) * tan(c));
    CHECK(ev("sec(x)-csc(y)+cot(z)", x) == (1 / cos(a) - 1 / sin(b)) + 1 / tan(c));
    CHECK(ev("exp(x)*log(z)-sqrt(z)", x) == exp(a) * log(c) - sqrt(c));
    CHECK(ev("asin(x)+acos(x)+atan(y)", x) == (asin(a) + acos(a)) + atan(b));
    CHECK(ev("sinh(x)+cosh(y)+tanh(z)", x) == (sinh(a) + cosh(b)) + tanh(c));
    CHECK(ev("erf(x)+erfc(y)", x) == erf(a) + erfc(b));
    CHECK(ev("step(y)+2*step(0)+4*delta(0)+8*delta(x)", x) == 6.0);
    CHECK(ev("square(y)+cube(y)+recip(z)+abs(y)", x) == ((b * b + b * b * b) + 1 / c) + fabs(b));
    CHECK(ev("min(x,y)*max(x,z)", x) == b * c);
    CHECK(ev("min( x , 2*y+1 )", x) == 2 * b + 1);
    /* folding: constants become one instruction, x^3 one more */
    CHECK(ninstr("2*3+x") == 3);
    CHECK(ninstr("x^3") == 2);
    CHECK(ninstr("-(2^3)*sin(0)") == 1);
    CHECK(ninstr("0^x") == 1 && ev("0^x", x) == 0.0);
    /* DeMers's cubic against its closed form */
    for (i = -10; i <= 10; i++) {
        double t[3] = { 0.05 * i, 0, 0 }, th = t[0];
        double want = 9.52095038 * th - 29.57608094 * (th * th) + 169.01588105 * (th * th * th);
        CHECK_REL(ev("9.52095038*x-29.57608094*x^2+169.01588105*x^3", t), want, 1e-15);
    }
    /* errors, at the character where they are */
    bad_expr("", 256, 1, "empty expression");
    bad_expr("   ", 256, 1, "empty expression");
    bad_expr("1+", 256, 2, "unexpected end");
    bad_expr("x+theta_q", 256, 3, "unknown variable 'theta_q' (expected x, y, z)");
    bad_expr("2*(3+x", 256, 3, "unbalanced parentheses: the '(' at character 3 is not closed");
    bad_expr("x)", 256, 2, "')' without '('");
    bad_expr("sin(1,2)", 256, 1, "sin takes 1 argument, got 2");
    bad_expr("max(1)", 256, 1, "max takes 2 arguments, got 1");
    bad_expr("2*foo(x)", 256, 3, "unknown function 'foo'");
    bad_expr("1 2", 256, 3, "unexpected '2' after a complete expression");
    bad_expr("1.2.3", 256, 4, "unexpected '.'");
    bad_expr("2**3", 256, 3, "unexpected '*'");
    bad_expr("x^", 256, 2, "unexpected end");
    bad_expr("1e+", 256, 1, "malformed number '1e+'");
    bad_expr("x+y+z+x+y", 4, 4, "too long: more than 4 instructions");
    bad_expr("((((((((((((((((((((((((((((((((((x))))))))))))))))))))))))))))))))))", 256, 33, "nested more than");
}

/* ------------------------------------------------------- the fixture's bushings */

static const double POLY[3][3] = { { 9.5, -29.6, 169.0 }, { 3.6, 10.2, 64.5 }, { 6.0, 15.7, 33.7 } };
static const double TPOLY[3] = { 300.0, 200.0, 400.0 };   /* F_i = T delta_i + 1e4 delta_i^3 */

/* the fixture with three bushings: pelvis-torso and ground-femur linear (offset, rotated
 * frames, rotational and translational stiffness), tibia-foot with cubic expressions */
static stance_model *bushed_fixture(double damping)
{
    char err[STANCE_ERR_MAX];
    stance_model *m = fixture_model(err, sizeof err);
    static const double k0[6] = { 50, 40, 10, 3000, 2000, 1000 }, k1[6] = { 20, 30, 25, 500, 800, 600 };
    int k, j;
    if (!m) { fprintf(stderr, "fixture: %s\n", err); return NULL; }
    m->nbush = 3;
    for (k = 0; k < 3; k++) {
        static const char *const nm[3] = { "back", "hip_strap", "ankle" };
        static const char *const b[3][2] = { { "pelvis", "torso" }, { "ground", "femur" }, { "tibia", "foot" } };
        static const double pos[3][2][3] = { { { -0.1, 0.08, 0.01 }, { 0.02, -0.03, 0.0 } },
                                             { { 0.0, 0.9, 0.1 }, { 0.01, 0.02, 0.03 } },
                                             { { 0.01, -0.43, 0 }, { 0.05, 0.04, -0.008 } } };
        static const double ori[3][2][3] = { { { 0.1, -0.2, 0.3 }, { -0.05, 0.15, 0.02 } },
                                             { { 0.2, 0.1, -0.1 }, { 0.0, 0.3, 0.05 } },
                                             { { 0.03, 0.02, -0.04 }, { 0.1, 0, 0 } } };
        strcpy(m->bush_name[k], nm[k]);
        m->bush_type[k] = k == 2 ? STANCE_BUSH_EXPRESSION : STANCE_BUSH_LINEAR;
        for (j = 0; j < 2; j++) {
            m->bush_body[k][j] = stance_body_index(m, b[k][j]);
            memcpy(m->bush_pos[k][j], pos[k][j], sizeof pos[k][j]);
            memcpy(m->bush_ori[k][j], ori[k][j], sizeof ori[k][j]);
        }
        for (j = 0; j < 6; j++) {
            m->bush_k[k][j] = k == 0 ? k0[j] : k == 1 ? k1[j] : 0.0;
            m->bush_c[k][j] = damping * (1 + j) * (k + 1) * (j < 3 ? 1 : 20);
        }
    }
    for (j = 0; j < 3; j++) {
        snprintf(m->bush_expr[2][j], STANCE_BUSH_EXPR, "%.17g*theta_%s%+.17g*theta_%s^2%+.17g*theta_%s^3",
                 POLY[j][0], XYZ[j], POLY[j][1], XYZ[j], POLY[j][2], XYZ[j]);
        snprintf(m->bush_expr[2][3 + j], STANCE_BUSH_EXPR, "%.17g*delta_%s+1e4*delta_%s^3", TPOLY[j], XYZ[j],
                 XYZ[j]);
    }
    if (stance_model_finalize(m, err, sizeof err)) {
        fprintf(stderr, "finalize: %s\n", err);
        free(m);
        return NULL;
    }
    return m;
}

/* our own deflection of bushing k from the body poses: angles from R_FM by the closed
 * form of Rx Ry Rz, translation of M's origin in F */
static void my_deflection(const stance_model *m, const stance_data *d, int k, double q[6])
{
    double R[2][9], p[2][3], RFM[9], dp[3];
    int j, i;
    for (j = 0; j < 2; j++) {
        double Rl[9], t[3];
        int b = m->bush_body[k][j];
        stance_rot_xyz(m->bush_ori[k][j], Rl);
        stm_m3_mul(d->xmat[b], Rl, R[j]);
        stm_m3_mulv(d->xmat[b], m->bush_pos[k][j], t);
        for (i = 0; i < 3; i++) p[j][i] = d->xpos[b][i] + t[i];
    }
    stm_m3_tmul(R[0], R[1], RFM);
    q[1] = atan2(RFM[2], sqrt(RFM[0] * RFM[0] + RFM[1] * RFM[1]));
    q[0] = atan2(-RFM[5], RFM[8]);
    q[2] = atan2(-RFM[1], RFM[0]);
    for (i = 0; i < 3; i++) dp[i] = p[1][i] - p[0][i];
    stm_m3_tmulv(R[0], dp, q + 3);
}

/* V of every bushing at the kinematics of d: 1/2 k q^2, and the integrals of the
 * expression bushing's polynomials */
static double my_energy(const stance_model *m, const stance_data *d)
{
    double e = 0, q[6];
    int k, i;
    for (k = 0; k < m->nbush; k++) {
        my_deflection(m, d, k, q);
        for (i = 0; i < 3 && k == 2; i++) {
            double t = q[i], s = q[3 + i];
            e += POLY[i][0] * t * t / 2 + POLY[i][1] * t * t * t / 3 + POLY[i][2] * t * t * t * t / 4;
            e += TPOLY[i] * s * s / 2 + 1e4 * s * s * s * s / 4;
        }
        for (i = 0; i < 6 && k != 2; i++) e += 0.5 * m->bush_k[k][i] * q[i] * q[i];
    }
    return e;
}

static double energy_at(const stance_model *m, stance_data *d, const double *q)
{
    memcpy(d->q, q, sizeof d->q);
    stance_data_invalidate(d);
    stance_kinematics(m, d);
    return my_energy(m, d);
}

/* the bushings' generalised forces at (q, qd): RNEA without them minus RNEA with them */
static void gen_forces(const stance_model *m, stance_data *d, const double *q, const double *qd, double *Q)
{
    double qdd[STANCE_MAX_COORD] = { 0 }, t0[STANCE_MAX_COORD], t1[STANCE_MAX_COORD];
    int i;
    stance_data_set_state(m, d, q, qd);
    stance_kinematics(m, d);
    memset(d->fext, 0, sizeof d->fext);
    stance_rnea(m, d, qdd, t0);
    stance_kinematics(m, d);
    stance_bushings_apply(m, d);
    stance_rnea(m, d, qdd, t1);
    for (i = 0; i < m->nq; i++) Q[i] = t0[i] - t1[i];
}

/* a pose away from the defaults: every bushing deflected in all six components */
static void pose(const stance_model *m, int s, double *q)
{
    int i;
    for (i = 0; i < m->nq; i++) q[i] = 0.25 * sin(1.7 * i + 2.3 * s + 0.4);
    q[m->coord_dof[stance_coord_index(m, "pelvis_ty")]] = 0.95 + 0.02 * s;
}

static void test_conservative(void)
{
    stance_model *m = bushed_fixture(0.0);
    stance_data *d = calloc(1, sizeof *d);
    double worst = 0, biggest = 0;
    int s, i;
    if (!m || !d) { CHECK(m && d); free(m); free(d); return; }
    stance_data_init(m, d);
    for (s = 0; s < 4; s++) {
        double q[STANCE_MAX_COORD], zero[STANCE_MAX_COORD] = { 0 }, Q[STANCE_MAX_COORD], qq[STANCE_MAX_COORD];
        pose(m, s, q);
        gen_forces(m, d, q, zero, Q);
        for (i = 0; i < m->nq; i++) {
            const double h = 1e-6;
            double ep, em, dv;
            memcpy(qq, q, sizeof qq);
            qq[i] = q[i] + h;
            ep = energy_at(m, d, qq);
            qq[i] = q[i] - h;
            em = energy_at(m, d, qq);
            dv = -(ep - em) / (2 * h);
            if (fabs(Q[i] - dv) > worst) worst = fabs(Q[i] - dv);
            if (fabs(Q[i]) > biggest) biggest = fabs(Q[i]);
            CHECK_MSG(fabs(Q[i] - dv) <= 1e-6 * (1 + fabs(dv)), "pose %d dof %d: Q %.12g, -dV/dq %.12g", s, i, Q[i], dv);
        }
    }
    printf("test_bushing: generalised forces vs -dV/dq (4 poses, %d dofs): worst |diff| %.3g N(m), largest |Q| %.3g\n",
           m->nq, worst, biggest);
    free(m);
    free(d);
}

/* the expression bushing's generalised forces are minus its polynomials at our deflection */
static void test_expression_values(void)
{
    stance_model *m = bushed_fixture(0.0);
    stance_data *d = calloc(1, sizeof *d);
    int s, i;
    if (!m || !d) { CHECK(m && d); free(m); free(d); return; }
    stance_data_init(m, d);
    for (s = 0; s < 3; s++) {
        double q[STANCE_MAX_COORD], dq[6], mine[6], qd[6], f[6];
        pose(m, s, q);
        memcpy(d->q, q, sizeof d->q);
        stance_data_invalidate(d);
        stance_kinematics(m, d);
        stance_bushing_deflection(m, d, 2, dq, qd);
        my_deflection(m, d, 2, mine);
        for (i = 0; i < 6; i++) CHECK_NEAR(dq[i], mine[i], 1e-14);
        stance_bushing_gen_force(m, 2, mine, qd, f);
        for (i = 0; i < 3; i++) {
            double t = mine[i], u = mine[3 + i];
            CHECK_REL(f[i], -(POLY[i][0] * t + POLY[i][1] * (t * t) + POLY[i][2] * (t * t * t)), 1e-14);
            CHECK_REL(f[3 + i], -(TPOLY[i] * u + 1e4 * (u * u * u)), 1e-14);
        }
        CHECK(fabs(mine[0]) > 0.01 && fabs(mine[1]) > 0.01 && fabs(mine[2]) > 0.01);
    }
    free(m);
    free(d);
}

/* damping: its power is -sum c qdot^2, qdot by central differences along the velocity */
static void test_damping(void)
{
    stance_model *m = bushed_fixture(1.5);
    stance_data *d = calloc(1, sizeof *d);
    int s, i, k;
    if (!m || !d) { CHECK(m && d); free(m); free(d); return; }
    stance_data_init(m, d);
    for (s = 0; s < 3; s++) {
        double q[STANCE_MAX_COORD], qd[STANCE_MAX_COORD], zero[STANCE_MAX_COORD] = { 0 };
        double Qv[STANCE_MAX_COORD], Q0[STANCE_MAX_COORD], qa[STANCE_MAX_COORD], qb[STANCE_MAX_COORD];
        double power = 0, want = 0, h = 1e-6;
        pose(m, s, q);
        for (i = 0; i < m->nq; i++) qd[i] = 0.8 * cos(0.9 * i + s);
        gen_forces(m, d, q, qd, Qv);
        gen_forces(m, d, q, zero, Q0);
        for (i = 0; i < m->nq; i++) power += (Qv[i] - Q0[i]) * qd[i];
        for (i = 0; i < m->nq; i++) { qa[i] = q[i] + h * qd[i]; qb[i] = q[i] - h * qd[i]; }
        for (k = 0; k < m->nbush; k++) {
            double da[6], db[6], rate[6], mine_qd[6], dq[6];
            memcpy(d->q, qa, sizeof d->q); stance_data_invalidate(d); stance_kinematics(m, d);
            my_deflection(m, d, k, da);
            memcpy(d->q, qb, sizeof d->q); stance_data_invalidate(d); stance_kinematics(m, d);
            my_deflection(m, d, k, db);
            stance_data_set_state(m, d, q, qd);
            stance_kinematics(m, d);
            stance_bushing_deflection(m, d, k, dq, mine_qd);
            for (i = 0; i < 6; i++) {
                rate[i] = (da[i] - db[i]) / (2 * h);
                CHECK_MSG(fabs(mine_qd[i] - rate[i]) <= 1e-7 * (1 + fabs(rate[i])), "bushing %d rate %d: %.12g vs %.12g",
                          k, i, mine_qd[i], rate[i]);
                want -= m->bush_c[k][i] * rate[i] * rate[i];
            }
        }
        CHECK_MSG(fabs(power - want) <= 1e-7 * fabs(want) && want < 0, "pose %d: power %.12g, -sum c qdot^2 %.12g", s,
                  power, want);
        if (s == 0) printf("test_bushing: damping power %.10g W, -sum c qdot^2 %.10g W\n", power, want);
    }
    free(m);
    free(d);
}

/* forward dynamics with the bushings as the only force */
static void accel(const stance_model *m, stance_data *d)
{
    stance_data_invalidate(d);
    memset(d->tau, 0, sizeof d->tau);
    memset(d->fext, 0, sizeof d->fext);
    stance_kinematics(m, d);
    stance_bushings_apply(m, d);
    stance_aba(m, d);
}

/* weightless, undamped: kinetic + bushing energy is conserved over 0.3 s */
static void test_energy(void)
{
    stance_model *m = bushed_fixture(0.0);
    stance_data *d = calloc(1, sizeof *d);
    double e0, drift = 0, swing = 0, v0;
    int step, i;
    if (!m || !d) { CHECK(m && d); free(m); free(d); return; }
    m->gravity[0] = m->gravity[1] = m->gravity[2] = 0.0;
    stance_data_init(m, d);
    pose(m, 1, d->q);
    for (i = 0; i < m->nq; i++) d->qd[i] = 0.5 * cos(1.3 * i);
    stance_data_invalidate(d);
    stance_kinematics(m, d);
    v0 = my_energy(m, d);
    e0 = te_kinetic(m, d) + v0;
    for (step = 0; step < 3000; step++) {
        double e, v;
        te_rk4_step(m, d, 1e-4, accel);
        stance_data_invalidate(d);
        stance_kinematics(m, d);
        v = my_energy(m, d);
        e = te_kinetic(m, d) + v;
        if (fabs(e - e0) > drift) drift = fabs(e - e0);
        if (fabs(v - v0) > swing) swing = fabs(v - v0);
    }
    CHECK_MSG(drift <= 1e-7 * e0, "energy drift %.3g J of %.6g J", drift, e0);
    CHECK_MSG(swing > 0.1 * e0, "the potential moved only %.3g J of %.6g J", swing, e0);
    printf("test_bushing: RK4 0.3 s, h 1e-4: energy %.10g J, drift %.3g J, potential swing %.4g J\n", e0, drift, swing);
    free(m);
    free(d);
}

/* simulate's derivative (and so stability's linearisation) sees the bushings: on the
 * shipped 70-muscle world, a pelvis-torso bushing added, stance_sim_deriv's
 * accelerations are those of ABA on the run's own forces (muscles, limits, contact)
 * with the bushing's added to them */
static void test_sim_deriv(void)
{
    world70 f;
    char err[STANCE_ERR_MAX];
    static double y[2 * STANCE_MAX_COORD + 2 * STANCE_MAX_MTU], dy0[2 * STANCE_MAX_COORD + 2 * STANCE_MAX_MTU],
        dy1[2 * STANCE_MAX_COORD + 2 * STANCE_MAX_MTU];
    stance_data *d = calloc(1, sizeof *d);
    stance_run *r = NULL;
    stance_model *m;
    double worst = 0, moved = 0;
    int i, nq;
    if (!d || world70_load(&f, "params/controller/zero-delay-p2d2.txt", err)) {
        CHECK_MSG(0, "world: %s", err);
        world70_free(&f);
        free(d);
        return;
    }
    m = f.m;
    nq = m->nq;
    CHECK(stance_sim_prepare(f.s, err, sizeof err) == 0);
    r = stance_run_create(f.s);
    if (!r) { CHECK(r); world70_free(&f); free(d); return; }
    stance_run_reset(r);
    memcpy(y, r->y, (size_t)f.s->ny * sizeof *y);
    for (i = 0; i < nq; i++) y[nq + i] = 0.2 * sin(i + 1.0);   /* moving, so the damping acts */
    CHECK(stance_sim_deriv(r, 0.0, y, dy0) == 0);
    memcpy(d, r->d, sizeof *d);                                  /* its forces, without bushings */
    /* the bushing: frames offset from the lumbar joint, so it is deflected at rest */
    m->nbush = 1;
    strcpy(m->bush_name[0], "back");
    m->bush_type[0] = STANCE_BUSH_LINEAR;
    m->bush_body[0][0] = stance_body_index(m, "pelvis");
    m->bush_body[0][1] = stance_body_index(m, "torso");
    m->bush_pos[0][0][0] = -0.09; m->bush_pos[0][0][1] = 0.09;
    m->bush_ori[0][1][0] = 0.05; m->bush_ori[0][1][2] = -0.1;
    for (i = 0; i < 6; i++) { m->bush_k[0][i] = i < 3 ? 80 : 4000; m->bush_c[0][i] = i < 3 ? 3 : 50; }
    CHECK_MSG(stance_model_finalize(m, err, sizeof err) == 0, "%s", err);
    stance_run_reset(r);
    CHECK(stance_sim_deriv(r, 0.0, y, dy1) == 0);
    /* the expected: the same forces plus the bushing's, through ABA */
    stance_bushings_apply(m, d);
    CHECK(stance_aba_current(m, d) == 0);
    for (i = 0; i < nq; i++) {
        double e = fabs(dy1[nq + i] - d->qdd[i]);
        if (e > worst) worst = e;
        if (fabs(dy1[nq + i] - dy0[nq + i]) > moved) moved = fabs(dy1[nq + i] - dy0[nq + i]);
        CHECK_MSG(e <= 1e-9 * (1 + fabs(d->qdd[i])), "dof %d: deriv %.15g, ABA %.15g", i, dy1[nq + i], d->qdd[i]);
    }
    CHECK_MSG(moved > 0.1, "the bushing moved the accelerations by %.3g only", moved);
    printf("test_bushing: simulate's derivative with a back bushing: |qdd - ABA| <= %.3g, the bushing changed qdd by "
           "up to %.4g\n", worst, moved);
    /* the static balance (uff-static) takes the bushing too: the torque the muscles must
     * supply falls by the bushing's generalised force at rest */
    {
        double q[STANCE_MAX_COORD], zero[STANCE_MAX_COORD] = { 0 }, t1[STANCE_MAX_COORD], t0[STANCE_MAX_COORD];
        double Q[STANCE_MAX_COORD], big = 0;
        memcpy(q, y, (size_t)nq * sizeof *q);
        stance_balance_required(m, f.c, q, f.w->floor_y, d, t1);
        gen_forces(m, d, q, zero, Q);
        m->nbush = 0;
        stance_balance_required(m, f.c, q, f.w->floor_y, d, t0);
        for (i = 0; i < nq; i++) {
            CHECK_MSG(fabs(t1[i] - (t0[i] - Q[i])) <= 1e-9 * (1 + fabs(t0[i])), "dof %d: %.15g vs %.15g - %.15g", i,
                      t1[i], t0[i], Q[i]);
            if (fabs(Q[i]) > big) big = fabs(Q[i]);
        }
        CHECK(big > 1.0);
    }
    m->nbush = 0;
    stance_run_free(r);
    world70_free(&f);
    free(d);
}

/* ------------------------------------------------------------- files */

static int same_bushings(const stance_model *a, const stance_model *b)
{
    int k;
    if (a->nbush != b->nbush || a->nexop != b->nexop) return 0;
    for (k = 0; k < a->nbush; k++)
        if (strcmp(a->bush_name[k], b->bush_name[k]) || a->bush_type[k] != b->bush_type[k]
            || memcmp(a->bush_body[k], b->bush_body[k], sizeof a->bush_body[k])
            || memcmp(a->bush_pos[k], b->bush_pos[k], sizeof a->bush_pos[k])
            || memcmp(a->bush_ori[k], b->bush_ori[k], sizeof a->bush_ori[k])
            || memcmp(a->bush_rot[k], b->bush_rot[k], sizeof a->bush_rot[k])
            || memcmp(a->bush_k[k], b->bush_k[k], sizeof a->bush_k[k])
            || memcmp(a->bush_c[k], b->bush_c[k], sizeof a->bush_c[k])
            || memcmp(a->bush_expr[k], b->bush_expr[k], sizeof a->bush_expr[k])
            || memcmp(a->bush_exadr[k], b->bush_exadr[k], sizeof a->bush_exadr[k])
            || memcmp(a->bush_exlen[k], b->bush_exlen[k], sizeof a->bush_exlen[k]))
            return 0;
    return !memcmp(a->exop_code, b->exop_code, (size_t)a->nexop * sizeof a->exop_code[0])
           && !memcmp(a->exop_val, b->exop_val, (size_t)a->nexop * sizeof a->exop_val[0]);
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (!f) return;
    fputs(text, f);
    fclose(f);
}

/* bushings.txt with `text` in a copy of folder dir: the load's message must hold want */
static void bad_folder(const char *dir, const char *text, const char *want)
{
    char path[256], err[STANCE_ERR_MAX];
    stance_model *m;
    snprintf(path, sizeof path, "%s/bushings.txt", dir);
    write_text(path, text);
    m = stance_model_load(dir, err, sizeof err);
    CHECK_MSG(!m && strstr(err, want), "want '%s', got '%s'", want, m ? "(loaded)" : err);
    stance_model_free(m);
}

static void test_folder(void)
{
    stance_model *m = bushed_fixture(0.7), *r;
    char dir[128], dir2[128], err[STANCE_ERR_MAX], a[256], b[256];
    static const char *const files[] = { "model.txt", "bodies.txt", "functions.txt", "joints.txt", "bushings.txt" };
    int i;
    if (!m) { CHECK(m); return; }
    snprintf(dir, sizeof dir, "%s/f", tmpdir);
    snprintf(dir2, sizeof dir2, "%s/f2", tmpdir);
    CHECK(stance_model_write(m, dir, "test_bushing", err, sizeof err) == 0);
    r = stance_model_load(dir, err, sizeof err);
    CHECK_MSG(r != NULL, "%s", err);
    if (r) {
        CHECK(same_bushings(m, r));
        CHECK(stance_model_write(r, dir2, "test_bushing", err, sizeof err) == 0);
        for (i = 0; i < 5; i++) {
            snprintf(a, sizeof a, "%s/%s", dir, files[i]);
            snprintf(b, sizeof b, "%s/%s", dir2, files[i]);
            CHECK_MSG(tf_same_file(a, b), "%s differs", files[i]);
        }
    }
    stance_model_free(r);
    /* the bad lines, each PATH:LINE */
    bad_folder(dir, "bushing b linear\nframe1 pelvis 0 0 0 0 0 0\nframe2 torso 0 0 0 0 0 0\nstiffness 1 1 1 1 1 1\n",
               "bushings.txt:1: bushing b: no damping line");
    bad_folder(dir, "bushing b springy\n", "bushings.txt:1: bushing: TYPE must be linear or expression, got \"springy\"");
    bad_folder(dir, "frame1 pelvis 0 0 0 0 0 0\n", "bushings.txt:1: \"frame1\" before the first bushing line");
    bad_folder(dir, "bushing b linear\nframe1 pelvic 0 0 0 0 0 0\n", "bushings.txt:2: frame1: unknown body \"pelvic\"");
    bad_folder(dir, "bushing b linear\nframe1 pelvis 0 0 0 0 0\n", "bushings.txt:2: frame1: expected 7 fields");
    bad_folder(dir, "bushing b linear\nframe1 pelvis 0 0 0 0 0 0\nframe2 pelvis 0 0 0 0 0 0\n",
               "bushings.txt:3: frame2: body \"pelvis\" is frame1's too");
    bad_folder(dir, "bushing b linear\nframe1 pelvis 0 0 0 0 0 0\nframe2 torso 0 0 0 0 0 0\nstiffness 1 -1 1 1 1 1\n",
               "bushings.txt:4: stiffness: RY must be >= 0, got -1");
    bad_folder(dir, "bushing b linear\nframe1 pelvis 0 0 0 0 0 0\nframe2 torso 0 0 0 0 0 0\ndamping 1 1 1 1 1 1\n"
               "expression Mx 1\n", "bushings.txt:5: expression: bushing b is linear");
    bad_folder(dir, "bushing b expression\nframe1 pelvis 0 0 0 0 0 0\nframe2 torso 0 0 0 0 0 0\ndamping 0 0 0 0 0 0\n"
               "expression Mx 2*theta_x+\n", "bushings.txt:5: expression: Mx \"2*theta_x+\": character 10: unexpected end");
    bad_folder(dir, "bushing b expression\nframe1 pelvis 0 0 0 0 0 0\nframe2 torso 0 0 0 0 0 0\ndamping 0 0 0 0 0 0\n"
               "expression Mx theta_x\nexpression My theta_y\nexpression Mz theta_z\nexpression Fx 0\nexpression Fy 0\n",
               "bushings.txt:1: bushing b: no expression Fz line");
    bad_folder(dir, "bushing b expression\nframe1 pelvis 0 0 0 0 0 0\nframe2 torso 0 0 0 0 0 0\nexpression Mq 0\n",
               "bushings.txt:4: expression: NAME must be Mx, My, Mz, Fx, Fy or Fz, got \"Mq\"");
    bad_folder(dir, "bushing b expression\nframe1 pelvis 0 0 0 0 0 0\nframe2 torso 0 0 0 0 0 0\nstiffness 0 0 0 0 0 0\n",
               "bushings.txt:4: stiffness: bushing b is an expression bushing");
    bad_folder(dir, "bushing b linear\nbushing b linear\n", "bushings.txt:1: bushing b: no frame1 line");
    free(m);
}

/* text with the first `old` replaced by `new_` (malloc'ed), NULL if old is absent */
static char *replaced(const char *text, const char *old, const char *new_)
{
    const char *p = strstr(text, old);
    char *t;
    if (!p) return NULL;
    t = malloc(strlen(text) - strlen(old) + strlen(new_) + 1);
    if (!t) return NULL;
    memcpy(t, text, (size_t)(p - text));
    strcpy(t + (p - text), new_);
    strcat(t, p + strlen(old));
    return t;
}

/* the notes of an import, one a line */
typedef struct { int n; char text[4096]; } notes;

static void take_note(void *arg, const char *msg)
{
    notes *nt = arg;
    size_t k = strlen(nt->text);
    snprintf(nt->text + k, sizeof nt->text - k, "%s\n", msg);
    nt->n++;
}

/* import text (written to NAME.osim in tmpdir) into m: its return code, err and notes */
static int import_text(const char *text, const char *name, stance_model *m, char *err, notes *nt)
{
    char path[128];
    stance_osim_options o;
    FILE *f;
    snprintf(path, sizeof path, "%s/%s.osim", tmpdir, name);
    f = fopen(path, "w");
    if (!f) return -2;
    fputs(text, f);
    fclose(f);
    memset(&o, 0, sizeof o);
    memset(nt, 0, sizeof *nt);
    o.note = take_note;
    o.note_arg = nt;
    return stance_osim_import(path, &o, m, err, STANCE_ERR_MAX);
}

/* text with old replaced by new_ must fail to import with a message holding want, at
 * the line of `at` in the new text */
static void import_bad(const char *text, const char *old, const char *new_, const char *at, const char *want)
{
    char *t = replaced(text, old, new_), err[STANCE_ERR_MAX], loc[64];
    stance_model *m = calloc(1, sizeof *m);
    notes *nt = calloc(1, sizeof *nt);
    int line = 1;
    const char *c, *p;
    if (!t || !m || !nt) { CHECK_MSG(t && m && nt, "'%s' not in the file", old); free(t); free(m); free(nt); return; }
    p = strstr(t, at);
    for (c = t; p && c < p; c++) line += *c == '\n';
    snprintf(loc, sizeof loc, "bad.osim:%d: ", line);
    CHECK_MSG(import_text(t, "bad", m, err, nt) == -1 && p && strstr(err, loc) && strstr(err, want),
              "want '%s%s', got '%s'", loc, want, err);
    free(t);
    free(m);
    free(nt);
}

/* OpenSim 4 variants on the exported fixture: a socket straight to a body, a disabled
 * bushing, and the errors */
static void test_import4(const char *text)
{
    stance_model *m = calloc(1, sizeof *m);
    notes *nt = calloc(1, sizeof *nt);
    char err[STANCE_ERR_MAX], *t;
    if (!m || !nt) { CHECK(m && nt); free(m); free(nt); return; }
    t = replaced(text, "<socket_frame2>torso_offset</socket_frame2>", "<socket_frame2>/bodyset/torso</socket_frame2>");
    CHECK(t && import_text(t, "direct", m, err, nt) == 0);
    if (t && m->nbush == 3) {
        CHECK(m->bush_body[0][1] == stance_body_index(m, "torso"));
        CHECK(m->bush_pos[0][1][0] == 0 && m->bush_pos[0][1][1] == 0 && m->bush_ori[0][1][2] == 0);
        CHECK(m->bush_pos[0][0][0] == -0.1);   /* frame 1 still its offset frame */
    }
    free(t);
    t = NULL;
    {
        /* the back bushing's own appliesForce */
        const char *b = strstr(text, "<BushingForce name=\"back\">"), *a = b ? strstr(b, "<appliesForce>true") : NULL;
        if (a && (t = malloc(strlen(text) + 2)) != NULL) {
            memcpy(t, text, (size_t)(a - text));
            sprintf(t + (a - text), "<appliesForce>false%s", a + strlen("<appliesForce>true"));
        }
    }
    CHECK_MSG(t && import_text(t, "off", m, err, nt) == 0, "%s", err);
    CHECK_MSG(t && m->nbush == 2 && !strcmp(m->bush_name[0], "hip_strap") && nt->n == 1
              && strstr(nt->text, "<BushingForce name=\"back\"> skipped: the file disables it (appliesForce false)"),
              "%d bushings, notes: %s", m->nbush, nt->text);
    free(t);
    import_bad(text, "<rotational_stiffness>50 40 10</rotational_stiffness>",
               "<rotational_stiffness>50 -40 10</rotational_stiffness>", "<rotational_stiffness>50 -40",
               "<BushingForce name=\"back\">: <rotational_stiffness>: expected values >= 0, got 50 -40 10");
    import_bad(text, "<socket_frame1>pelvis_offset</socket_frame1>", "<socket_frame1>pelvic_offset</socket_frame1>",
               "<socket_frame1>pelvic", "frame 'pelvic_offset' is neither one of its <frames> nor /ground or /bodyset/NAME");
    import_bad(text, "<socket_frame2>torso_offset</socket_frame2>", "<socket_frame2>/bodyset/pelvis</socket_frame2>",
               "<BushingForce name=\"back\">", "<BushingForce name=\"back\">: both frames are on body 'pelvis'");
    import_bad(text, "<socket_frame2>torso_offset</socket_frame2>", "<socket_frame2>torso_offset</socket_frame2><stiffness>1</stiffness>",
               "<stiffness>1", "unsupported element <stiffness> in <BushingForce name=\"back\">");
    import_bad(text, "<BushingForce name=\"hip_strap\">", "<BushingForce name=\"back\">",
               "<BushingForce name=\"back\">\n\t\t\t\t\t<socket_frame1>ground", "duplicate bushing name 'back'");
    import_bad(text, "<Fx_expression>", "<Fx_expression>2*delta_w+", "<Fx_expression>2*delta_w",
               "<Fx_expression>: character 3 of '2*delta_w+");
    import_bad(text, "<socket_frame1>pelvis_offset</socket_frame1>", "", "<BushingForce name=\"back\">",
               "<BushingForce name=\"back\">: missing <socket_frame1>");
    free(m);
    free(nt);
}

/* OpenSim 3 variants on DeMers's text: white space in an expression, a disabled
 * bushing, an absent property (OpenSim's default), the errors */
static void test_import3(const char *text)
{
    stance_model *m = calloc(1, sizeof *m);
    notes *nt = calloc(1, sizeof *nt);
    char err[STANCE_ERR_MAX], *t, *t2;
    if (!m || !nt) { CHECK(m && nt); free(m); free(nt); return; }
    t = replaced(text, "<Mx_expression>9.52095038*theta_x-29.57608094*theta_x^2", "<Mx_expression> 9.52095038 * theta_x\n - 29.57608094*theta_x ^ 2");
    t2 = t ? replaced(t, "<rotational_stiffness>50 50 10</rotational_stiffness>", "") : NULL;
    CHECK(t2 && import_text(t2, "d3", m, err, nt) == 0);
    if (t2 && m->nbush == 3) {
        CHECK(!strcmp(m->bush_expr[1][0], "9.52095038*theta_x-29.57608094*theta_x^2+169.01588105*theta_x^3"));
        CHECK(m->bush_k[0][0] == 0 && m->bush_k[0][1] == 0 && m->bush_k[0][2] == 0 && m->bush_c[0][0] == 1);
    }
    free(t);
    free(t2);
    t = replaced(text, "<isDisabled>false</isDisabled>\n\t\t\t\t\t<!--One of the two bodies connected by the bushing.-->\n\t\t\t\t\t<body_1>pelvis",
                 "<isDisabled>true</isDisabled>\n\t\t\t\t\t<!--One of the two bodies connected by the bushing.-->\n\t\t\t\t\t<body_1>pelvis");
    CHECK(t && import_text(t, "d3off", m, err, nt) == 0);
    CHECK_MSG(t && m->nbush == 2 && strstr(nt->text, "<BushingForce name=\"BackBushing\"> skipped: the file disables it "
                                                     "(isDisabled true)"), "%d bushings: %s", m->nbush, nt->text);
    free(t);
    import_bad(text, "<body_2>torso</body_2>", "<body_2>torsoo</body_2>", "<body_2>torsoo",
               "<BushingForce name=\"BackBushing\">: <body_2>: no body 'torsoo' in the BodySet");
    import_bad(text, "<location_body_1>-0.1007 0.0815 0</location_body_1>", "<location_body_1>-0.1007 0.0815</location_body_1>",
               "<location_body_1>-0.1007 0.0815<", "<location_body_1>: expected 3 numbers, got 2");
    import_bad(text, "<My_expression>3.61796125*theta_y-10.1612135", "<My_expression>3.61796125*theta_y-10.1612135*thetay+",
               "<My_expression>3.61796125*theta_y-10.1612135*thetay", "character 31 of '3.61796125*theta_y-10.1612135*thetay+");
    import_bad(text, "<My_expression>3.61796125*theta_y-10.1612135", "<My_expression>3.61796125*theta_y-10.1612135*thetay+",
               "<My_expression>3.61796125*theta_y-10.1612135*thetay",
               "unknown variable 'thetay' (expected theta_x, theta_y, theta_z, delta_x, delta_y, delta_z)");
    free(m);
    free(nt);
}

/* export (OpenSim 4.0 syntax: socket_frame1/2 and the force's own frames) then import:
 * the same bushings, bit for bit; then the same file with an error in it */
static void test_export(void)
{
    stance_model *m = bushed_fixture(0.7), *r = calloc(1, sizeof *r);
    char path[128], err[STANCE_ERR_MAX];
    char *text;
    FILE *f;
    int b;
    if (!m || !r) { CHECK(m && r); free(m); free(r); return; }
    /* the fixture's oblique ankle axis has no exact OpenSim spelling: square the foot's */
    b = stance_body_index(m, "foot");
    {
        static const double ax[3][3] = { { 0, 0, 1 }, { 1, 0, 0 }, { 0, 1, 0 } };
        memcpy(m->jnt_axis[b], ax, sizeof ax);
    }
    CHECK_MSG(stance_model_finalize(m, err, sizeof err) == 0, "%s", err);
    snprintf(path, sizeof path, "%s/b.osim", tmpdir);
    f = fopen(path, "w");
    CHECK(f != NULL);
    if (!f) { free(m); free(r); return; }
    CHECK_MSG(stance_osim_export(m, NULL, f, err, sizeof err) == 0, "%s", err);
    fclose(f);
    CHECK_MSG(stance_osim_import(path, NULL, r, err, sizeof err) == 0, "%s", err);
    CHECK(same_bushings(m, r));
    text = tf_slurp(path);
    CHECK(text && strstr(text, "<socket_frame1>pelvis_offset</socket_frame1>")
          && strstr(text, "<ExpressionBasedBushingForce name=\"ankle\">"));
    if (text) {
        /* a bad expression: FILE:LINE, the element, the character */
        char *p = strstr(text, "<Mz_expression>"), *q = p ? strstr(p, "</Mz_expression>") : NULL;
        if (p && q) {
            char *t = malloc(strlen(text) + 64);
            int line = 1;
            const char *c;
            for (c = text; c < p; c++) line += *c == '\n';
            sprintf(t, "%.*s<Mz_expression>3 * theta_z + sin(theta_x</Mz_expression>%s", (int)(p - text), text,
                    q + strlen("</Mz_expression>"));
            f = fopen(path, "w");
            if (f) { fputs(t, f); fclose(f); }
            CHECK(stance_osim_import(path, NULL, r, err, sizeof err) != 0);
            {
                char want[256];
                snprintf(want, sizeof want, "b.osim:%d: <ExpressionBasedBushingForce name=\"ankle\">: <Mz_expression>: "
                         "character 15 of '3 * theta_z + sin(theta_x': unbalanced parentheses: 'sin(' is not closed", line);
                CHECK_MSG(strstr(err, want) != NULL, "want '%s', got '%s'", want, err);
            }
            free(t);
        } else
            CHECK(p && q);
    }
    if (text) test_import4(text);
    free(text);
    free(m);
    free(r);
}

/* OpenSim 3 syntax, DeMers 2017 as shipped: three bushings, the file's numbers */
static void test_demers(void)
{
    static const char *const path = "../shared/ref/DeMers2017_optimized_level_landing_model_with_stretch_controllers.osim";
    stance_model *m;
    stance_data *d;
    char err[STANCE_ERR_MAX], *t = tf_slurp(path);
    int k, i;
    if (!t) {
        printf("test_bushing: %s absent, skipped\n", path);
        return;
    }
    test_import3(t);
    free(t);
    m = calloc(1, sizeof *m);
    d = calloc(1, sizeof *d);
    if (!m || !d) { CHECK(m && d); free(m); free(d); return; }
    CHECK_MSG(stance_osim_import(path, NULL, m, err, sizeof err) == 0, "%s", err);
    CHECK(m->nbush == 3);
    if (m->nbush == 3) {
        static const double k0[6] = { 50, 50, 10, 0, 0, 0 }, c0[6] = { 1, 1, 0, 0, 0, 0 };
        static const double loc[3][2][3] = { { { -0.1007, 0.0815, 0 }, { 0, 0, 0 } },
                                             { { 0, -0.43, 0 }, { 0.04877, 0.04195, -0.00792 } },
                                             { { 0, -0.43, 0 }, { 0.04877, 0.04195, 0.00792 } } };
        static const char *const body[3][2] = { { "pelvis", "torso" }, { "tibia_r", "calcn_r" }, { "tibia_l", "calcn_l" } };
        CHECK(!strcmp(m->bush_name[0], "BackBushing") && m->bush_type[0] == STANCE_BUSH_LINEAR);
        CHECK(!strcmp(m->bush_name[1], "cubic_ankle_bushing_r") && m->bush_type[1] == STANCE_BUSH_EXPRESSION);
        CHECK(!strcmp(m->bush_name[2], "cubic_ankle_bushing_l") && m->bush_type[2] == STANCE_BUSH_EXPRESSION);
        CHECK(!memcmp(m->bush_k[0], k0, sizeof k0) && !memcmp(m->bush_c[0], c0, sizeof c0));
        for (k = 0; k < 3; k++) {
            for (i = 0; i < 2; i++) {
                CHECK(m->bush_body[k][i] == stance_body_index(m, body[k][i]));
                CHECK(!memcmp(m->bush_pos[k][i], loc[k][i], sizeof loc[k][i]));
                CHECK(m->bush_ori[k][i][0] == 0 && m->bush_ori[k][i][1] == 0 && m->bush_ori[k][i][2] == 0);
            }
            for (i = 0; k > 0 && i < 6; i++) CHECK(m->bush_c[k][i] == 0 && m->bush_k[k][i] == 0);
        }
        CHECK(!strcmp(m->bush_expr[1][0], "9.52095038*theta_x-29.57608094*theta_x^2+169.01588105*theta_x^3"));
        CHECK(!strcmp(m->bush_expr[2][1], "3.61796125*theta_y+10.1612135*theta_y^2+64.5279144*theta_y^3"));
        CHECK(!strcmp(m->bush_expr[2][5], "0.0"));
        /* the left ankle's Mz at 0.2 rad, against the file's polynomial */
        {
            double q[6] = { 0, 0, 0.2, 0, 0, 0 }, qd[6] = { 0 }, f[6];
            stance_bushing_gen_force(m, 2, q, qd, f);
            CHECK_REL(f[2], -(5.98187224 * 0.2 + 15.74951827 * 0.04 + 33.6780792 * 0.008), 1e-15);
            CHECK(f[3] == 0 && f[4] == 0 && f[5] == 0);
        }
        /* at the default pose: forward dynamics is finite, the bushings change it */
        stance_data_init(m, d);
        stance_kinematics(m, d);
        stance_bushings_apply(m, d);
        CHECK(stance_aba(m, d) == 0);
        for (i = 0; i < m->nq; i++) CHECK(isfinite(d->qdd[i]));
    }
    free(m);
    free(d);
}

int main(void)
{
    char cmd[128];
    strcpy(tmpdir, "/tmp/stance_test_bushing_XXXXXX");
    if (!mkdtemp(tmpdir)) {
        perror("mkdtemp");
        return 2;
    }
    test_expr();
    test_conservative();
    test_expression_values();
    test_damping();
    test_energy();
    test_sim_deriv();
    test_folder();
    test_export();
    test_demers();
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
    if (system(cmd) != 0) fprintf(stderr, "test_bushing: could not remove %s\n", tmpdir);
    return check_report("test_bushing");
}
