/* Tests of the integrators on problems with known solutions: the measured convergence
 * order of every method (error ratio when halving the step, on y' = -y, the harmonic
 * oscillator and a Kepler orbit of eccentricity 0.5) within 0.3 of its nominal order;
 * error control (the global error on the oscillator falls with the tolerance at the
 * rate the method's orders predict and stays within a small multiple of it); per-
 * component tolerance scales; rejections counted on a problem with a sudden stiff
 * phase; a NaN, a failing callback and a step-size underflow reported as statuses with
 * their time; bit-identical repeated runs and checkpoint/restore; the post-step hook
 * sees every accepted step; next_stop lands steps exactly; semi-implicit Euler keeps
 * the oscillator's energy bounded where explicit Euler does not. ROS2: order 2 with
 * the exact, half and a wrong-sign Jacobian (a W-method); its stability function in
 * closed form and L-stability; Prothero–Robinson at lambda h = 1e4 (on the solution with
 * df/dt, off by O(h) without it, unstable without J); far fewer adaptive steps than
 * DOPRI5 on a stiff problem; a failing w_prepare retried with h / 4. DOPRI5's dense
 * output: exact at the step's ends, exact for a quartic solution (a cubic Hermite
 * interpolant is not), order 4 on the oscillator (error ratio ~32 when halving h, 16
 * for a cubic interpolant), refused outside the step, for other methods and after a
 * failure. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "stance/integrate/integrator.h"

#define PI 3.14159265358979323846

/* ---- problems ---------------------------------------------------------------------- */

static int f_decay(void *ctx, double t, const double *y, double *dy)
{
    (void)ctx; (void)t;
    dy[0] = -y[0];
    return 0;
}

/* y = (x, v): x' = v, v' = -x; x = cos t, v = -sin t */
static int f_osc(void *ctx, double t, const double *y, double *dy)
{
    (void)ctx; (void)t;
    dy[0] = y[1];
    dy[1] = -y[0];
    return 0;
}

/* y = (x, y, vx, vy) around a unit gravitational parameter */
static int f_kepler(void *ctx, double t, const double *y, double *dy)
{
    double r2 = y[0] * y[0] + y[1] * y[1], r3 = r2 * sqrt(r2);
    (void)ctx; (void)t;
    dy[0] = y[2];
    dy[1] = y[3];
    dy[2] = -y[0] / r3;
    dy[3] = -y[1] / r3;
    return 0;
}

#define KEPLER_E 0.5
static void kepler_start(double y[4])
{
    /* periapsis; semi-major axis 1, so the period is 2 pi */
    y[0] = 1.0 - KEPLER_E;
    y[1] = 0.0;
    y[2] = 0.0;
    y[3] = sqrt((1.0 + KEPLER_E) / (1.0 - KEPLER_E));
}

/* half a period later: apoapsis (not a full period, where the O(h) error of
 * semi-implicit Euler, a conjugate of Stormer-Verlet, cancels) */
static void kepler_apo(double y[4])
{
    y[0] = -(1.0 + KEPLER_E);
    y[1] = 0.0;
    y[2] = 0.0;
    y[3] = -sqrt((1.0 - KEPLER_E) / (1.0 + KEPLER_E));
}

enum { P_DECAY, P_OSC, P_KEPLER };

/* error at the end of a fixed-step run with nstep steps */
static double fixed_run_error(int method, int problem, int nstep)
{
    stance_integrator *it;
    double y[4], ex[4], t = 0.0, T, e = 0.0;
    int n, i, k, rc = STANCE_INT_OK;
    switch (problem) {
    case P_DECAY: n = 1; T = 1.0; y[0] = 1.0; ex[0] = exp(-1.0); break;
    case P_OSC:   n = 2; T = 2.0; y[0] = 1.0; y[1] = 0.0; ex[0] = cos(2.0); ex[1] = -sin(2.0); break;
    default:      n = 4; T = PI; kepler_start(y); kepler_apo(ex); break;
    }
    it = stance_integrator_create(n);
    if (!it) return NAN;
    it->method = method;
    it->adaptive = 0;
    it->h = T / nstep;
    it->npos = n / 2;          /* semi-implicit Euler: positions first */
    it->f = problem == P_DECAY ? f_decay : problem == P_OSC ? f_osc : f_kepler;
    for (k = 0; k < nstep && rc == STANCE_INT_OK; k++)
        rc = stance_integrator_step(it, &t, y, T);
    if (rc != STANCE_INT_OK || t != T || it->naccept != nstep) e = NAN;
    else
        for (i = 0; i < n; i++) if (fabs(y[i] - ex[i]) > e) e = fabs(y[i] - ex[i]);
    stance_integrator_free(it);
    return e;
}

static void test_orders(void)
{
    static const struct { int method, problem, n0; double order; } c[] = {
        { STANCE_INT_EULER_SI, P_DECAY, 400, 1 },   /* npos = 0: explicit Euler */
        { STANCE_INT_EULER_SI, P_OSC, 400, 1 },
        { STANCE_INT_EULER_SI, P_KEPLER, 4000, 1 },
        { STANCE_INT_RK4, P_DECAY, 10, 4 },
        { STANCE_INT_RK4, P_OSC, 10, 4 },
        { STANCE_INT_RK4, P_KEPLER, 200, 4 },
        { STANCE_INT_MERSON, P_DECAY, 10, 4 },
        { STANCE_INT_MERSON, P_OSC, 10, 4 },
        { STANCE_INT_MERSON, P_KEPLER, 400, 4 },
        { STANCE_INT_DOPRI5, P_DECAY, 5, 5 },
        { STANCE_INT_DOPRI5, P_OSC, 5, 5 },
        { STANCE_INT_DOPRI5, P_KEPLER, 200, 5 },
        { STANCE_INT_ROS2, P_DECAY, 20, 2 },       /* no W callbacks: W = I */
        { STANCE_INT_ROS2, P_OSC, 20, 2 },
        { STANCE_INT_ROS2, P_KEPLER, 400, 2 },
        { STANCE_INT_ROS3, P_DECAY, 10, 3 },       /* no W callbacks: W = I */
        { STANCE_INT_ROS3, P_OSC, 10, 3 },
        { STANCE_INT_ROS3, P_KEPLER, 200, 3 },
    };
    static const char *pname[] = { "y'=-y", "oscillator", "kepler e=0.5" };
    size_t i;
    for (i = 0; i < sizeof c / sizeof c[0]; i++) {
        double e1 = fixed_run_error(c[i].method, c[i].problem, c[i].n0);
        double e2 = fixed_run_error(c[i].method, c[i].problem, 2 * c[i].n0);
        double e3 = fixed_run_error(c[i].method, c[i].problem, 4 * c[i].n0);
        double p1 = log2(e1 / e2), p2 = log2(e2 / e3);
        CHECK_MSG(fabs(p1 - c[i].order) <= 0.3 && fabs(p2 - c[i].order) <= 0.3,
                  "%s on %s: orders %.3f %.3f (errors %.3g %.3g %.3g)",
                  stance_integrator_method_name(c[i].method), pname[c[i].problem],
                  p1, p2, e1, e2, e3);
        printf("order %-8s %-13s N=%4d,%4d,%4d: errors %.3g %.3g %.3g -> order %.3f %.3f\n",
               stance_integrator_method_name(c[i].method), pname[c[i].problem], c[i].n0,
               2 * c[i].n0, 4 * c[i].n0, e1, e2, e3, p1, p2);
    }
}

/* adaptive run on the oscillator over [0, 20]: final error and statistics */
static double adaptive_osc(int method, double tol, long *nstep, long *nfev)
{
    stance_integrator *it = stance_integrator_create(2);
    double y[2] = { 1.0, 0.0 }, t = 0.0, e;
    int rc;
    if (!it) return NAN;
    it->method = method;
    it->rtol = it->atol = tol;
    it->f = f_osc;
    rc = stance_integrate(it, &t, y, 20.0);
    e = fabs(y[0] - cos(20.0));
    if (fabs(y[1] + sin(20.0)) > e) e = fabs(y[1] + sin(20.0));
    if (rc != STANCE_INT_OK || t != 20.0) e = NAN;
    *nstep = it->naccept;
    *nfev = it->nfev;
    stance_integrator_free(it);
    return e;
}

/* The global error scales as tol^(p/(q+1)) (p the order of the propagated solution,
 * q+1 that of the estimated local error; for this linear problem Merson's estimate is
 * of order 5): DOPRI5 tol^1, MERSON tol^0.8. The tolerance bounds the error of each
 * step: Merson's estimate is that of the solution it propagates, so its global error
 * is about (number of steps) x tol; DOPRI5 propagates the order-5 solution, whose
 * error is far below the order-4 estimate, and stays within a small multiple of tol. */
static void test_tolerance(void)
{
    static const struct { int method; double slope; } c[] = {
        { STANCE_INT_DOPRI5, 1.0 }, { STANCE_INT_MERSON, 0.8 }
    };
    size_t i;
    int k;
    for (i = 0; i < 2; i++) {
        double e[6], worst = 0.0, worst_per_step = 0.0;
        long ns[6], nf[6];
        for (k = 0; k < 6; k++) {
            double tol = pow(10.0, -4 - k);
            e[k] = adaptive_osc(c[i].method, tol, &ns[k], &nf[k]);
            if (e[k] / tol > worst) worst = e[k] / tol;
            if (e[k] / (tol * ns[k]) > worst_per_step) worst_per_step = e[k] / (tol * ns[k]);
            if (c[i].method == STANCE_INT_DOPRI5)
                CHECK_MSG(e[k] <= 20.0 * tol, "%s tol %.0e: error %.3g",
                          stance_integrator_method_name(c[i].method), tol, e[k]);
            else
                CHECK_MSG(e[k] <= 2.0 * tol * ns[k], "%s tol %.0e: error %.3g, %ld steps",
                          stance_integrator_method_name(c[i].method), tol, e[k], ns[k]);
        }
        /* slope over the decades (a fit through first and last, and each decade) */
        {
            double s = log10(e[0] / e[5]) / 5.0;
            CHECK_MSG(fabs(s - c[i].slope) <= 0.15, "%s: error ~ tol^%.3f",
                      stance_integrator_method_name(c[i].method), s);
            for (k = 0; k < 5; k++) {
                double sk = log10(e[k] / e[k + 1]);
                CHECK_MSG(sk > c[i].slope - 0.4 && sk < c[i].slope + 0.4,
                          "%s decade %d: factor %.3g", stance_integrator_method_name(c[i].method),
                          k, e[k] / e[k + 1]);
            }
            printf("tolerance %-7s tol 1e-4..1e-9: errors", stance_integrator_method_name(c[i].method));
            for (k = 0; k < 6; k++) printf(" %.2g", e[k]);
            printf(" (steps %ld..%ld): error ~ tol^%.3f, max error/tol %.2g, max error/(tol steps) %.2g\n",
                   ns[0], ns[5], s, worst, worst_per_step);
        }
    }
}

/* Merson's estimate (h/30)(2k1 - 9k3 + 8k4 - k5) is, on linear problems, the local error
 * of the order-4 result itself; DOPRI5's is of order h^5 (that of its order-4 result) */
static void test_error_estimates(void)
{
    int m;
    for (m = STANCE_INT_MERSON; m <= STANCE_INT_DOPRI5; m++) {
        double est[2], ratio;
        int k;
        for (k = 0; k < 2; k++) {
            stance_integrator *it = stance_integrator_create(1);
            double y = 1.0, t = 0.0, h = 0.2 / (1 + k);
            if (!it) return;
            it->method = m;
            it->adaptive = 0;
            it->h = h;
            it->f = f_decay;
            stance_integrator_step(it, &t, &y, 1.0);
            est[k] = it->ytmp[0];
            if (m == STANCE_INT_MERSON) {
                ratio = est[k] / (y - exp(-h));   /* the sign is immaterial to control */
                CHECK_MSG(ratio > 0.8 && ratio < 1.3, "merson estimate / true error %.3f", ratio);
            }
            stance_integrator_free(it);
        }
        ratio = log2(est[0] / est[1]);
        CHECK_MSG(fabs(ratio - 5.0) < 0.3, "%s: estimate ~ h^%.2f", stance_integrator_method_name(m), ratio);
    }
}

/* ---- per-component scales: ignoring a component, or tightening it -------------------- */

static int f_two(void *ctx, double t, const double *y, double *dy)
{
    (void)ctx; (void)y;
    dy[0] = cos(t);                 /* slow */
    dy[1] = 20.0 * cos(20.0 * t);   /* fast: sets the step unless excluded */
    return 0;
}

static long steps_with_scale(double scale1, double *err0)
{
    stance_integrator *it = stance_integrator_create(2);
    double y[2] = { 0.0, 0.0 }, t = 0.0;
    long ns;
    if (!it) return -1;
    it->f = f_two;
    it->rtol = 0.0;
    it->atol = 1e-8;
    it->atol_scale[1] = scale1;
    stance_integrate(it, &t, y, 3.0);
    *err0 = fabs(y[0] - sin(3.0));
    ns = it->naccept;
    stance_integrator_free(it);
    return ns;
}

static void test_scales(void)
{
    double e_inf, e_1, e_small;
    long n_inf = steps_with_scale(INFINITY, &e_inf), n_1 = steps_with_scale(1.0, &e_1);
    long n_small = steps_with_scale(1e-3, &e_small);
    CHECK_MSG(n_inf < n_1 && n_1 < n_small, "steps %ld %ld %ld", n_inf, n_1, n_small);
    CHECK(e_inf < 1e-7 && e_1 < 1e-7 && e_small < 1e-7);
    printf("atol_scale of the fast component INF / 1 / 1e-3: %ld / %ld / %ld steps\n",
           n_inf, n_1, n_small);
}

/* ---- a sudden stiff phase: y' = -lambda(t) (y - cos t) - sin t, y = cos t ------------- */

static int f_stiff(void *ctx, double t, const double *y, double *dy)
{
    double lambda = t < 1.0 ? 1.0 : 2000.0;
    (void)ctx;
    dy[0] = -lambda * (y[0] - cos(t)) - sin(t);
    return 0;
}

static void test_rejections(void)
{
    int m;
    for (m = STANCE_INT_MERSON; m <= STANCE_INT_DOPRI5; m++) {
        stance_integrator *it = stance_integrator_create(1);
        double y = 1.0, t = 0.0;
        int rc;
        long acc1, rej1;
        if (!it) return;
        it->method = m;
        it->f = f_stiff;
        it->rtol = it->atol = 1e-6;
        rc = stance_integrate(it, &t, &y, 0.99);
        acc1 = it->naccept;
        rej1 = it->nreject;
        rc |= stance_integrate(it, &t, &y, 2.0);
        CHECK(rc == STANCE_INT_OK);
        CHECK_NEAR(y, cos(2.0), 1e-5);
        CHECK_MSG(it->nreject - rej1 > 10, "%s: %ld rejections in the stiff phase",
                  stance_integrator_method_name(m), it->nreject - rej1);
        CHECK(it->nfailed_eval == 0);
        /* evaluations add up: Merson 5 per accepted step, 4 per retry (k1 is kept);
         * DOPRI5 6 per trial (FSAL), + the first k1; both + 1 for the starting step */
        if (m == STANCE_INT_MERSON)
            CHECK(it->nfev == 5 * it->naccept + 4 * it->nreject + 1);
        else
            CHECK(it->nfev == 6 * (it->naccept + it->nreject) + 2);
        printf("stiff phase %-7s: [0,0.99] %ld steps %ld rejected; [0.99,2] %ld steps %ld rejected, "
               "%ld evaluations\n", stance_integrator_method_name(m), acc1, rej1,
               it->naccept - acc1, it->nreject - rej1, it->nfev);
        stance_integrator_free(it);
    }
}

/* ---- failures as data ---------------------------------------------------------------- */

typedef struct { double t_bad; int mode; } bad_ctx;   /* mode 0: NaN, 1: return 1, 2: return -1 */

static int f_bad(void *ctx, double t, const double *y, double *dy)
{
    bad_ctx *b = ctx;
    dy[0] = -y[0];
    if (t > b->t_bad) {
        if (b->mode == 0) dy[0] = NAN;
        else return b->mode == 1 ? 1 : -1;
    }
    return 0;
}

static void test_failures(void)
{
    static const int expect[3] = { STANCE_INT_FAIL_NAN, STANCE_INT_FAIL_F, STANCE_INT_FAIL_F };
    int mode, rc;
    for (mode = 0; mode < 3; mode++) {
        stance_integrator *it = stance_integrator_create(1);
        bad_ctx b;
        double y = 1.0, t = 0.0;
        if (!it) return;
        b.t_bad = 0.5;
        b.mode = mode;
        it->f = f_bad;
        it->ctx = &b;
        rc = stance_integrate(it, &t, &y, 1.0);
        CHECK_MSG(rc == expect[mode], "mode %d: %s", mode, stance_integrator_status_name(rc));
        CHECK(it->status == rc);
        CHECK(t <= 0.5 && y == y);          /* the last accepted state */
        CHECK_NEAR(y, exp(-t), 1e-6);
        CHECK(it->t_fail > 0.5);
        if (mode < 2) {
            /* recoverable: retried with shorter steps, down to hmin, right at 0.5 */
            CHECK_MSG(it->t_fail - 0.5 < 1e-12 && 0.5 - t < 1e-12, "t %.17g t_fail %.17g",
                      t, it->t_fail);
            CHECK(it->nfailed_eval > 0);
        } else {
            /* hard: at once */
            CHECK(it->nfailed_eval == 0);
            CHECK(it->t_fail - t <= it->h * 1.01 + 1e-300 || it->t_fail - t < 0.5);
        }
        stance_integrator_free(it);
    }
    /* fixed step: at once, at the time of the failing stage */
    {
        stance_integrator *it = stance_integrator_create(1);
        bad_ctx b = { 0.5, 0 };
        double y = 1.0, t = 0.0;
        if (!it) return;
        it->method = STANCE_INT_RK4;
        it->adaptive = 0;
        it->h = 0.125;
        it->f = f_bad;
        it->ctx = &b;
        rc = stance_integrate(it, &t, &y, 1.0);
        CHECK(rc == STANCE_INT_FAIL_NAN);
        CHECK(t == 0.5);
        CHECK(it->t_fail == 0.5625);        /* the second stage of the step from 0.5 */
        CHECK(it->naccept == 4);
        stance_integrator_free(it);
    }
}

/* y' = y^2, y(0) = 1: y = 1/(1 - t) blows up at 1; steps shrink to hmin there */
static int f_blowup(void *ctx, double t, const double *y, double *dy)
{
    (void)ctx; (void)t;
    dy[0] = y[0] * y[0];
    return 0;
}

static void test_underflow(void)
{
    stance_integrator *it = stance_integrator_create(1);
    double y = 1.0, t = 0.0;
    int rc;
    if (!it) return;
    it->f = f_blowup;
    it->hmin = 1e-7;
    rc = stance_integrate(it, &t, &y, 2.0);
    CHECK_MSG(rc == STANCE_INT_FAIL_HMIN, "%s", stance_integrator_status_name(rc));
    CHECK(it->t_fail == t);
    CHECK_MSG(t > 0.999 && t < 1.0, "stuck at %.17g", t);
    CHECK_NEAR(1.0 / y, 1.0 - t, 1e-5);   /* the blow-up time, to the tolerance */
    printf("blow-up at t = 1, hmin 1e-7: %s at t = %.9f (y = %.3g)\n",
           stance_integrator_status_name(rc), t, y);
    stance_integrator_free(it);
    /* bad arguments */
    it = stance_integrator_create(1);
    if (!it) return;
    it->f = f_decay;
    t = 1.0;
    CHECK(stance_integrate(it, &t, &y, 0.5) == STANCE_INT_FAIL_ARG);
    it->adaptive = 0;
    it->h = 0.0;
    CHECK(stance_integrate(it, &t, &y, 2.0) == STANCE_INT_FAIL_ARG);
    CHECK(t == 1.0);
    stance_integrator_free(it);
    CHECK(stance_integrator_create(0) == NULL);
}

/* ---- determinism, checkpoints --------------------------------------------------------- */

static void test_determinism(void)
{
    int m;
    for (m = STANCE_INT_EULER_SI; m <= STANCE_INT_DOPRI5; m++) {
        size_t sz = stance_integrator_size(4);
        void *mem = malloc(sz);
        stance_integrator *a = stance_integrator_create(4), *b = stance_integrator_init(mem, 4), *c;
        double ya[4], yb[4], yc[4], ta = 0.0, tb = 0.0, tc, *st, *ystate;
        size_t len = stance_integrator_state_len(4);
        if (!a || !b) return;
        st = malloc(len * sizeof *st);
        ystate = malloc(5 * sizeof *ystate);
        kepler_start(ya);
        kepler_start(yb);
        a->method = b->method = m;
        a->adaptive = b->adaptive = m >= STANCE_INT_MERSON;
        a->h = b->h = m >= STANCE_INT_MERSON ? 0.0 : 1e-3;
        a->npos = b->npos = 2;
        a->f = b->f = f_kepler;
        a->rtol = a->atol = b->rtol = b->atol = 1e-9;
        /* two identical runs a, b, each in two calls */
        stance_integrate(a, &ta, ya, 2.0);
        stance_integrate(a, &ta, ya, 4.0);
        stance_integrate(b, &tb, yb, 2.0);
        /* checkpoint b at t = 2 and restore into a fresh integrator c */
        stance_integrator_save(b, st);
        memcpy(ystate, yb, sizeof yb);
        ystate[4] = tb;
        stance_integrate(b, &tb, yb, 4.0);
        CHECK(memcmp(ya, yb, sizeof ya) == 0 && ta == tb);
        c = stance_integrator_create(4);
        if (!c) return;
        c->method = m;
        c->adaptive = m >= STANCE_INT_MERSON;
        c->h = 1e-3;
        c->npos = 2;
        c->f = f_kepler;
        c->rtol = c->atol = 1e-9;
        CHECK(stance_integrator_restore(c, st) == 0);
        memcpy(yc, ystate, sizeof yc);
        tc = ystate[4];
        stance_integrate(c, &tc, yc, 4.0);
        CHECK_MSG(memcmp(ya, yc, sizeof ya) == 0 && tc == ta, "%s: restored run differs",
                  stance_integrator_method_name(m));
        CHECK(c->naccept == a->naccept && c->nreject == a->nreject && c->nfev == a->nfev);
        CHECK(a->naccept == b->naccept && a->nfev == b->nfev);
        {
            stance_integrator *d5 = stance_integrator_create(5);
            CHECK(d5 && stance_integrator_restore(d5, st) == -1);
            stance_integrator_free(d5);
        }
        free(st);
        free(ystate);
        stance_integrator_free(a);
        free(mem);
        stance_integrator_free(c);
    }
}

/* ---- hooks --------------------------------------------------------------------------- */

#define NSTOP 6
typedef struct {
    const double *stops;   /* NSTOP increasing times */
    int nseen;             /* hook calls */
    double tlast, hmaxseen;
    int monotone, hit[NSTOP];
    double stop_after;     /* the hook stops the run at the first step past this */
    double maxerr;         /* oscillator: |x - cos t| at the hook */
} hook_ctx;

static int hook(void *ctx, double t, const double *y)
{
    hook_ctx *h = ctx;
    int i;
    if (!(t > h->tlast)) h->monotone = 0;
    if (t - h->tlast > h->hmaxseen) h->hmaxseen = t - h->tlast;
    h->tlast = t;
    h->nseen++;
    for (i = 0; i < NSTOP; i++) if (t == h->stops[i]) h->hit[i]++;
    if (fabs(y[0] - cos(t)) > h->maxerr) h->maxerr = fabs(y[0] - cos(t));
    return t > h->stop_after;
}

static double next_stop(void *ctx, double t)
{
    hook_ctx *h = ctx;
    int i;
    for (i = 0; i < NSTOP; i++) if (h->stops[i] > t) return h->stops[i];
    return INFINITY;
}

static void test_hooks(void)
{
    static const double stops[NSTOP] = { 0.1, 0.25, 1.0 / 3.0, 0.7, 0.7 + 1e-9, 1.9 };
    int m;
    for (m = STANCE_INT_EULER_SI; m <= STANCE_INT_DOPRI5; m++) {
        stance_integrator *it = stance_integrator_create(2);
        hook_ctx h;
        double y[2] = { 1.0, 0.0 }, t = 0.0;
        int rc, i, allhit = 1;
        if (!it) return;
        memset(&h, 0, sizeof h);
        h.stops = stops;
        h.monotone = 1;
        h.stop_after = INFINITY;
        it->method = m;
        it->adaptive = m >= STANCE_INT_MERSON;
        it->h = m >= STANCE_INT_MERSON ? 0.0 : 0.01;
        it->npos = 1;
        it->hmax = 0.04;
        it->f = f_osc;
        it->post_step = hook;
        it->next_stop = next_stop;
        it->ctx = &h;
        rc = stance_integrate(it, &t, y, 2.0);
        CHECK(rc == STANCE_INT_OK && t == 2.0);
        CHECK_MSG(h.nseen == it->naccept, "%s: hook %d, accepted %ld",
                  stance_integrator_method_name(m), h.nseen, it->naccept);
        CHECK(h.monotone && h.tlast == 2.0);
        /* (t + h) - t may exceed h by rounding */
        CHECK_MSG(h.hmaxseen <= 0.04 + 8e-16, "step %.17g > hmax", h.hmaxseen);
        for (i = 0; i < NSTOP; i++) if (h.hit[i] != 1) allhit = 0;
        CHECK_MSG(allhit, "%s: a stop time was not hit exactly", stance_integrator_method_name(m));
        if (m >= STANCE_INT_RK4) CHECK_MSG(h.maxerr < 1e-5, "error %.3g", h.maxerr);
        /* continuing in a second call from where the first stopped */
        rc = stance_integrate(it, &t, y, 2.5);
        CHECK(rc == STANCE_INT_OK && t == 2.5 && h.nseen == it->naccept);
        /* the hook stops the run */
        h.stop_after = 3.0;
        rc = stance_integrate(it, &t, y, 10.0);
        CHECK(rc == STANCE_INT_STOPPED && t > 3.0 && t < 3.05 && h.tlast == t);
        stance_integrator_free(it);
    }
}

/* ---- semi-implicit Euler keeps the energy bounded --------------------------------------- */

static void test_symplectic(void)
{
    int np;
    double drift[2];
    for (np = 0; np <= 1; np++) {
        stance_integrator *it = stance_integrator_create(2);
        double y[2] = { 1.0, 0.0 }, t = 0.0, emax = 0.0;
        int k;
        if (!it) return;
        it->method = STANCE_INT_EULER_SI;
        it->h = 0.05;
        it->npos = np;
        it->f = f_osc;
        for (k = 0; k < 20000; k++) {
            double e;
            stance_integrator_step(it, &t, y, INFINITY);
            e = fabs(0.5 * (y[0] * y[0] + y[1] * y[1]) - 0.5);
            if (e > emax) emax = e;
        }
        drift[np] = emax;
        stance_integrator_free(it);
    }
    CHECK_MSG(drift[1] < 0.05 && drift[0] > 1.0, "energy error: explicit %.3g, semi-implicit %.3g",
              drift[0], drift[1]);
    printf("oscillator, h = 0.05, 1000 time units: energy error explicit Euler %.3g, "
           "semi-implicit %.3g\n", drift[0], drift[1]);
}

/* ---- ROS2 with a Jacobian -------------------------------------------------------- */

/* the W callbacks of the tests: J = jscale times the finite-difference Jacobian of f
 * (n <= 4), W = I - g J solved by Gaussian elimination with partial pivoting */
typedef struct {
    stance_ode_fn f;
    int n, nprep, fail_prep, no_ft;
    double jscale, jexact, W[16];   /* jexact != 0: the 1x1 J, exactly */
} wctx;

static int w_prepare_fd(void *ctx, double t, const double *y, double g, double *ft)
{
    wctx *c = ctx;
    double f0[4], f1[4], yp[4], dt = 1e-7 * (fabs(t) > 1.0 ? fabs(t) : 1.0);
    int i, j, n = c->n;
    c->nprep++;
    if (c->fail_prep > 0) { c->fail_prep--; return 1; }
    if (c->jexact != 0.0) {
        c->W[0] = 1.0 - g * c->jexact;
        return 0;
    }
    c->f(NULL, t, y, f0);
    if (!c->no_ft) {        /* df/dt, central difference */
        c->f(NULL, t + dt, y, f1);
        c->f(NULL, t - dt, y, yp);
        for (i = 0; i < n; i++) ft[i] = (f1[i] - yp[i]) / (2.0 * dt);
    }
    for (j = 0; j < n; j++) {
        double dh = 1e-7 * (fabs(y[j]) > 1.0 ? fabs(y[j]) : 1.0);
        memcpy(yp, y, (size_t)n * sizeof *y);
        yp[j] += dh;
        c->f(NULL, t, yp, f1);
        for (i = 0; i < n; i++)
            c->W[n * i + j] = (i == j) - g * c->jscale * (f1[i] - f0[i]) / dh;
    }
    return 0;
}

static int w_solve_ge(void *ctx, double *v)
{
    wctx *c = ctx;
    double A[16];
    int i, j, k, n = c->n;
    memcpy(A, c->W, sizeof A);
    for (k = 0; k < n; k++) {
        int p = k;
        for (i = k + 1; i < n; i++) if (fabs(A[n * i + k]) > fabs(A[n * p + k])) p = i;
        if (A[n * p + k] == 0.0) return 1;
        if (p != k) {
            double tmp;
            for (j = 0; j < n; j++) { tmp = A[n * k + j]; A[n * k + j] = A[n * p + j]; A[n * p + j] = tmp; }
            tmp = v[k]; v[k] = v[p]; v[p] = tmp;
        }
        for (i = k + 1; i < n; i++) {
            double l = A[n * i + k] / A[n * k + k];
            for (j = k; j < n; j++) A[n * i + j] -= l * A[n * k + j];
            v[i] -= l * v[k];
        }
    }
    for (i = n - 1; i >= 0; i--) {
        double sum = v[i];
        for (j = i + 1; j < n; j++) sum -= A[n * i + j] * v[j];
        v[i] = sum / A[n * i + i];
    }
    return 0;
}

/* the derivative callbacks ignore ctx, so the W context can ride on it */
static int f_kepler_c(void *ctx, double t, const double *y, double *dy)
{
    (void)ctx;
    return f_kepler(NULL, t, y, dy);
}

static stance_integrator *ros2_create(int n, stance_ode_fn f, wctx *c, double jscale)
{
    stance_integrator *it = stance_integrator_create(n);
    memset(c, 0, sizeof *c);
    c->f = f;
    c->n = n;
    c->jscale = jscale;
    if (!it) return NULL;
    it->method = STANCE_INT_ROS2;
    it->f = f;
    it->ctx = c;
    it->w_prepare = w_prepare_fd;
    it->w_solve = w_solve_ge;
    return it;
}

/* Kepler orbit over half a period in nstep fixed steps, J = jscale x the true one */
static double ros2_kepler_error(double jscale, int nstep)
{
    wctx c;
    stance_integrator *it = ros2_create(4, f_kepler_c, &c, jscale);
    double y[4], ex[4], t = 0.0, e = 0.0;
    int k, i, rc = STANCE_INT_OK;
    if (!it) return NAN;
    it->adaptive = 0;
    it->h = PI / nstep;
    kepler_start(y);
    kepler_apo(ex);
    for (k = 0; k < nstep && rc == STANCE_INT_OK; k++) rc = stance_integrator_step(it, &t, y, PI);
    if (rc != STANCE_INT_OK || c.nprep != nstep) e = NAN;
    else
        for (i = 0; i < 4; i++) if (fabs(y[i] - ex[i]) > e) e = fabs(y[i] - ex[i]);
    stance_integrator_free(it);
    return e;
}

/* y' = -lambda (y - cos t) - sin t, y(0) = 1: the solution is cos t for every lambda */
static double stiff_lambda;
static int f_prothero(void *ctx, double t, const double *y, double *dy)
{
    (void)ctx;
    dy[0] = -stiff_lambda * (y[0] - cos(t)) - sin(t);
    return 0;
}

/* Prothero–Robinson from y(0) = 1 to t = 2 at tolerances 1e-6 with it (freed here):
 * the status, the accepted steps and the final error */
static int prothero_adaptive(stance_integrator *it, long *nstep, double *err)
{
    double y[1] = { 1.0 }, t = 0.0;
    int rc;
    *nstep = 0;
    *err = NAN;
    if (!it) return STANCE_INT_FAIL_ARG;
    it->rtol = it->atol = 1e-6;
    rc = stance_integrate(it, &t, y, 2.0);
    *nstep = it->naccept;
    *err = fabs(y[0] - cos(2.0));
    stance_integrator_free(it);
    return rc;
}

static void test_ros2(void)
{
    static const double scales[] = { 1.0, 0.5, -0.3 };
    wctx c;
    stance_integrator *it;
    double y[1], t, z, R, gam = 1.0 + 1.0 / sqrt(2.0);
    size_t i;
    int k, rc;

    /* a W-method: order 2 whatever J is (exact, half of it, of the wrong sign) */
    for (i = 0; i < sizeof scales / sizeof scales[0]; i++) {
        double e1 = ros2_kepler_error(scales[i], 400), e2 = ros2_kepler_error(scales[i], 800),
               e3 = ros2_kepler_error(scales[i], 1600);
        double p1 = log2(e1 / e2), p2 = log2(e2 / e3);
        CHECK_MSG(fabs(p1 - 2.0) <= 0.3 && fabs(p2 - 2.0) <= 0.3,
                  "ros2, J x %g, kepler: orders %.3f %.3f (errors %.3g %.3g %.3g)", scales[i],
                  p1, p2, e1, e2, e3);
        printf("order ros2 J x %4.1f kepler N=400,800,1600: errors %.3g %.3g %.3g -> order %.3f %.3f\n",
               scales[i], e1, e2, e3, p1, p2);
    }

    /* one step of y' = lambda y with the exact J is the stability function
     * R(z) = (1 + (1 - 2 gamma) z) / (1 - gamma z)^2 (gamma^2 - 2 gamma + 1/2 = 0): R -> 0
     * as z -> -inf (L-stable) */
    for (z = -0.5; z >= -1e8; z *= 10.0) {
        it = ros2_create(1, f_decay, &c, 1.0);
        if (!it) { CHECK(0); return; }
        /* y' = -y with step h = -z and the exact J = -1: one step is R(z) */
        c.jexact = -1.0;
        it->adaptive = 0;
        it->h = -z;
        y[0] = 1.0;
        t = 0.0;
        rc = stance_integrator_step(it, &t, y, -z);
        R = (1.0 + (1.0 - 2.0 * gam) * z) / ((1.0 - gam * z) * (1.0 - gam * z));
        CHECK_MSG(rc == STANCE_INT_OK && fabs(y[0] - R) <= 1e-7 * (fabs(R) > 1e-6 ? fabs(R) : 1e-6),
                  "ros2 stability function at z = %g: %.17g, expected %.17g", z, y[0], R);
        if (z <= -1e6) CHECK_MSG(fabs(y[0]) < 1e-5, "ros2 not L-stable: R(%g) = %g", z, y[0]);
        stance_integrator_free(it);
    }

    /* Prothero–Robinson, lambda = 1e6, to t = 2: fixed h = 0.01 (lambda h = 1e4) stays on
     * cos t to O(h^2); without df/dt the stiff component is off by O(h); without the
     * Jacobian the same steps blow up */
    stiff_lambda = 1e6;
    for (k = 0; k < 3; k++) {
        int s;
        it = ros2_create(1, f_prothero, &c, 1.0);
        if (!it) { CHECK(0); return; }
        if (k == 1) c.no_ft = 1;
        if (k == 2) it->w_prepare = NULL;
        it->adaptive = 0;
        it->h = 0.01;
        y[0] = 1.0;
        t = 0.0;
        rc = STANCE_INT_OK;
        for (s = 0; s < 200 && rc == STANCE_INT_OK; s++) rc = stance_integrator_step(it, &t, y, 2.0);
        if (k == 0)
            CHECK_MSG(rc == STANCE_INT_OK && fabs(y[0] - cos(2.0)) < 1e-4,
                      "ros2 on Prothero-Robinson: y(2) = %.9g, expected %.9g (rc %d)", y[0], cos(2.0), rc);
        else if (k == 1)
            CHECK_MSG(rc == STANCE_INT_OK && fabs(y[0] - cos(2.0)) > 1e-3,
                      "ros2 without df/dt on Prothero-Robinson: y(2) = %.9g, expected off by O(h)", y[0]);
        else
            CHECK_MSG(rc != STANCE_INT_OK || !(fabs(y[0] - cos(2.0)) < 1.0),
                      "ros2 without J stayed on the stiff solution: y(2) = %g", y[0]);
        stance_integrator_free(it);
    }

    /* adaptive: the step follows accuracy, not stability (DOPRI5 needs ~lambda steps) */
    stiff_lambda = 1e4;
    {
        long nros, ndp;
        double eros, edp;
        it = ros2_create(1, f_prothero, &c, 1.0);
        rc = prothero_adaptive(it, &nros, &eros);
        CHECK_MSG(rc == STANCE_INT_OK && eros < 1e-4, "ros2 adaptive: error %g (rc %d)", eros, rc);
        it = stance_integrator_create(1);
        if (it) it->f = f_prothero;
        rc = prothero_adaptive(it, &ndp, &edp);
        CHECK(rc == STANCE_INT_OK);
        CHECK_MSG(nros * 5 < ndp, "ros2 %ld steps vs dopri5 %ld on a stiff problem", nros, ndp);
        printf("stiff (lambda 1e4, tol 1e-6, t 0..2): ros2 %ld steps (error %.2g), dopri5 %ld steps (error %.2g)\n",
               nros, eros, ndp, edp);
    }

    /* a failing w_prepare is a rejected step, retried with a quarter of h */
    it = ros2_create(1, f_prothero, &c, 1.0);
    if (!it) { CHECK(0); return; }
    stiff_lambda = 10.0;
    it->h = 0.1;
    it->rtol = it->atol = 1.0;     /* the error test passes: only the failures cut h */
    c.fail_prep = 2;
    y[0] = 1.0;
    t = 0.0;
    rc = stance_integrator_step(it, &t, y, 1.0);
    CHECK_MSG(rc == STANCE_INT_OK && it->nfailed_eval == 2 && fabs(t - 0.1 / 16.0) < 1e-15,
              "ros2 after 2 failed w_prepare: rc %d, failed %ld, t %g", rc, it->nfailed_eval, t);
    stance_integrator_free(it);
    CHECK(strcmp(stance_integrator_method_name(STANCE_INT_ROS2), "ros2") == 0);
}

/* ---- ROS34PW2 ------------------------------------------------------------------------ */

/* Kepler over half a period in nstep fixed steps of ROS34PW2, J = jscale x the true one */
static double ros3_kepler_error(double jscale, int nstep)
{
    wctx c;
    stance_integrator *it = ros2_create(4, f_kepler_c, &c, jscale);
    double y[4], ex[4], t = 0.0, e = 0.0;
    int k, i, rc = STANCE_INT_OK;
    if (!it) return NAN;
    it->method = STANCE_INT_ROS3;
    it->adaptive = 0;
    it->h = PI / nstep;
    kepler_start(y);
    kepler_apo(ex);
    for (k = 0; k < nstep && rc == STANCE_INT_OK; k++) rc = stance_integrator_step(it, &t, y, PI);
    /* 3 stage evaluations a step, and f at the accepted point serves the next step */
    if (rc != STANCE_INT_OK || c.nprep != nstep || it->nfev != 4L * nstep + 1) e = NAN;
    else
        for (i = 0; i < 4; i++) if (fabs(y[i] - ex[i]) > e) e = fabs(y[i] - ex[i]);
    stance_integrator_free(it);
    return e;
}

/* Prothero–Robinson (lambda = stiff_lambda) over [0, 1] in nstep fixed ROS34PW2 steps
 * with the exact J (and df/dt by differences): the error at t = 1 */
static double ros3_prothero_error(int nstep, int no_ft)
{
    wctx c;
    stance_integrator *it = ros2_create(1, f_prothero, &c, 1.0);
    double y[1] = { 1.0 }, t = 0.0;
    int k, rc = STANCE_INT_OK;
    if (!it) return NAN;
    c.no_ft = no_ft;
    it->method = STANCE_INT_ROS3;
    it->adaptive = 0;
    it->h = 1.0 / nstep;
    for (k = 0; k < nstep && rc == STANCE_INT_OK; k++) rc = stance_integrator_step(it, &t, y, 1.0);
    stance_integrator_free(it);
    return rc == STANCE_INT_OK ? fabs(y[0] - cos(1.0)) : NAN;
}

/* the stability function of a Rosenbrock method from its table, independently of the
 * integrator's transformed form: R(z) = 1 + z b^T (I - z (A + Gamma))^-1 1 */
static double ros3_R(double z)
{
    static const double g = 0.435866521508459;
    static const double A[4][4] = {
        { 0, 0, 0, 0 }, { 0.87173304301691801, 0, 0, 0 },
        { 0.84457060015369423, -0.11299064236484185, 0, 0 }, { 0, 0, 1, 0 } };
    static const double G[4][4] = {
        { 0, 0, 0, 0 }, { -0.87173304301691801, 0, 0, 0 },
        { -0.90338057013044082, 0.054180672388095326, 0, 0 },
        { 0.24212380706095346, -1.2232505839045147, 0.54526025533510214, 0 } };
    static const double b[4] = { 0.24212380706095346, -1.2232505839045147,
                                 1.5452602553351020, 0.435866521508459 };
    double x[4], R = 1.0;
    int i, j;
    /* (I - z (A + Gamma)) x = 1, lower triangular with diagonal 1 - z g */
    for (i = 0; i < 4; i++) {
        double v = 1.0;
        for (j = 0; j < i; j++) v += z * (A[i][j] + G[i][j]) * x[j];
        x[i] = v / (1.0 - z * g);
    }
    for (i = 0; i < 4; i++) R += z * b[i] * x[i];
    return R;
}

/* y' = 3 t^2: y = t^3, which an order-3 method and its cubic dense output reproduce */
static int f_cubic(void *ctx, double t, const double *y, double *dy)
{
    (void)ctx; (void)y;
    dy[0] = 3.0 * t * t;
    return 0;
}

typedef struct {
    stance_integrator *it;
    int problem;          /* 0: cubic, 1: oscillator */
    double worst;
    int refused;
} ros3_probe;

static int ros3_dense_hook(void *ctx, double t, const double *y)
{
    ros3_probe *p = ctx;
    stance_integrator *it = p->it;
    double out[2], t0 = it->t_old, h = it->h_old;
    int k;
    (void)y;
    (void)t;
    for (k = 1; k <= 9; k++) {
        double tk = t0 + 0.1 * k * h, e;
        if (stance_integrator_dense(it, tk, out)) { p->refused++; continue; }
        if (p->problem == 0) e = fabs(out[0] - tk * tk * tk);
        else {
            double ex = fabs(out[0] - cos(tk)), ev = fabs(out[1] + sin(tk));
            e = ex > ev ? ex : ev;
        }
        if (e > p->worst) p->worst = e;
    }
    return 0;
}

static double ros3_dense_run(int problem, double h, ros3_probe *p)
{
    stance_integrator *it = stance_integrator_create(2);
    double y[2] = { problem == 0 ? 0.0 : 1.0, 0.0 }, t = 0.0;
    if (!it) { CHECK(0); return INFINITY; }
    memset(p, 0, sizeof *p);
    p->it = it;
    p->problem = problem;
    it->method = STANCE_INT_ROS3;
    it->adaptive = 0;
    it->h = h;
    it->f = problem == 0 ? f_cubic : f_osc;
    it->post_step = ros3_dense_hook;
    it->ctx = p;
    CHECK(stance_integrate(it, &t, y, 2.0) == STANCE_INT_OK);
    if (problem == 0) CHECK_NEAR(y[0], 8.0, 1e-12);
    stance_integrator_free(it);
    return p->worst;
}

static void test_ros3(void)
{
    static const double scales[] = { 1.0, 0.5, -0.3, 0.0 };
    wctx c;
    stance_integrator *it;
    ros3_probe pr;
    double y[1], t, z, e1, e2, e3;
    size_t i;
    int rc;

    /* a W-method: order 3 whatever J is (exact, half, the wrong sign, none) */
    for (i = 0; i < sizeof scales / sizeof scales[0]; i++) {
        double p1, p2;
        e1 = ros3_kepler_error(scales[i], 200);
        e2 = ros3_kepler_error(scales[i], 400);
        e3 = ros3_kepler_error(scales[i], 800);
        p1 = log2(e1 / e2);
        p2 = log2(e2 / e3);
        CHECK_MSG(fabs(p1 - 3.0) <= 0.3 && fabs(p2 - 3.0) <= 0.3,
                  "ros34pw2, J x %g, kepler: orders %.3f %.3f (errors %.3g %.3g %.3g)",
                  scales[i], p1, p2, e1, e2, e3);
        printf("order ros34pw2 J x %4.1f kepler N=200,400,800: errors %.3g %.3g %.3g -> order %.3f %.3f\n",
               scales[i], e1, e2, e3, p1, p2);
    }

    /* non-autonomous, with the df/dt terms: order 3 on Prothero–Robinson, lambda = 5;
     * without df/dt the order drops */
    stiff_lambda = 5.0;
    e1 = ros3_prothero_error(40, 0);
    e2 = ros3_prothero_error(80, 0);
    e3 = ros3_prothero_error(160, 0);
    CHECK_MSG(fabs(log2(e1 / e2) - 3.0) <= 0.35 && fabs(log2(e2 / e3) - 3.0) <= 0.35,
              "ros34pw2 on Prothero-Robinson: orders %.3f %.3f (errors %.3g %.3g %.3g)",
              log2(e1 / e2), log2(e2 / e3), e1, e2, e3);
    printf("order ros34pw2 Prothero-Robinson (lambda 5) N=40,80,160: errors %.3g %.3g %.3g -> order %.3f %.3f\n",
           e1, e2, e3, log2(e1 / e2), log2(e2 / e3));

    /* one step of y' = -y with the exact J and h = -z is the stability function R(z);
     * L-stable: R -> 0 as z -> -inf */
    for (z = -0.5; z >= -1e8; z *= 10.0) {
        double R = ros3_R(z);
        it = ros2_create(1, f_decay, &c, 1.0);
        if (!it) { CHECK(0); return; }
        it->method = STANCE_INT_ROS3;
        c.jexact = -1.0;
        it->adaptive = 0;
        it->h = -z;
        y[0] = 1.0;
        t = 0.0;
        rc = stance_integrator_step(it, &t, y, -z);
        CHECK_MSG(rc == STANCE_INT_OK && fabs(y[0] - R) <= 1e-9 * (fabs(R) > 1e-6 ? fabs(R) : 1e-6),
                  "ros34pw2 stability function at z = %g: %.17g, expected %.17g", z, y[0], R);
        if (z <= -1e6) CHECK_MSG(fabs(y[0]) < 1e-5, "ros34pw2 not L-stable: R(%g) = %g", z, y[0]);
        stance_integrator_free(it);
    }

    /* stiff, lambda = 1e6, fixed h = 0.01: on cos t; the same steps without J blow up */
    stiff_lambda = 1e6;
    e1 = ros3_prothero_error(100, 0);
    e2 = ros3_prothero_error(100, 1);
    CHECK_MSG(e1 < 1e-6, "ros34pw2 on stiff Prothero-Robinson: error %g", e1);
    /* stiffly accurate: on the stiff solution even without the df/dt terms */
    CHECK_MSG(e2 < 1e-6, "ros34pw2 on stiff Prothero-Robinson without df/dt: error %g", e2);
    printf("  ROS34PW2 stiff Prothero-Robinson (lambda 1e6, h 0.01): error %.2g, without df/dt %.2g\n",
           e1, e2);
    {
        long nr3, nr2, ndp;
        double er3, er2, edp;
        stiff_lambda = 1e4;
        it = ros2_create(1, f_prothero, &c, 1.0);
        if (it) it->method = STANCE_INT_ROS3;
        rc = prothero_adaptive(it, &nr3, &er3);
        CHECK_MSG(rc == STANCE_INT_OK && er3 < 1e-5, "ros34pw2 adaptive: error %g (rc %d)", er3, rc);
        it = ros2_create(1, f_prothero, &c, 1.0);
        rc = prothero_adaptive(it, &nr2, &er2);
        it = stance_integrator_create(1);
        if (it) it->f = f_prothero;
        rc = prothero_adaptive(it, &ndp, &edp);
        CHECK(rc == STANCE_INT_OK);
        CHECK_MSG(nr3 * 20 < ndp && nr3 < nr2, "ros34pw2 %ld steps, ros2 %ld, dopri5 %ld on a stiff problem",
                  nr3, nr2, ndp);
        printf("stiff (lambda 1e4, tol 1e-6, t 0..2): ros34pw2 %ld steps (error %.2g), ros2 %ld (%.2g), dopri5 %ld (%.2g)\n",
               nr3, er3, nr2, er2, ndp, edp);
    }

    /* dense output: the cubic exactly; on the oscillator its values carry the method's
     * global error, of order 3 */
    e1 = ros3_dense_run(0, 0.25, &pr);
    CHECK_MSG(e1 < 1e-12 && pr.refused == 0, "ros34pw2 dense output on y = t^3: error %.3g", e1);
    e1 = ros3_dense_run(1, 0.1, &pr);
    CHECK(pr.refused == 0);
    e2 = ros3_dense_run(1, 0.05, &pr);
    CHECK(pr.refused == 0);
    CHECK_MSG(e1 / e2 > 7.0 && e1 / e2 < 10.0,
              "ros34pw2 dense output error ratio %.3g (h 0.1: %.3g, h 0.05: %.3g), expected ~8",
              e1 / e2, e1, e2);
    printf("  ROS34PW2 dense output, oscillator: max error %.3g (h 0.1), %.3g (h 0.05), ratio %.1f\n",
           e1, e2, e1 / e2);

    /* a checkpoint mid-run resumes bit for bit */
    {
        stance_integrator *a = stance_integrator_create(4), *b = stance_integrator_create(4);
        size_t len = stance_integrator_state_len(4);
        double *st = malloc(len * sizeof *st), ya[4], yb[4], ta = 0.0, tb;
        if (!a || !b || !st) { CHECK(0); free(st); stance_integrator_free(a); stance_integrator_free(b); return; }
        a->method = b->method = STANCE_INT_ROS3;
        a->f = b->f = f_kepler;
        a->rtol = a->atol = b->rtol = b->atol = 1e-8;
        kepler_start(ya);
        CHECK(stance_integrate(a, &ta, ya, 2.0) == STANCE_INT_OK);
        stance_integrator_save(a, st);
        memcpy(yb, ya, sizeof ya);
        tb = ta;
        CHECK(stance_integrate(a, &ta, ya, 4.0) == STANCE_INT_OK);
        CHECK(stance_integrator_restore(b, st) == 0);
        CHECK(stance_integrate(b, &tb, yb, 4.0) == STANCE_INT_OK);
        CHECK_MSG(memcmp(ya, yb, sizeof ya) == 0 && ta == tb && a->nfev == b->nfev,
                  "ros34pw2: the restored run differs");
        free(st);
        stance_integrator_free(a);
        stance_integrator_free(b);
    }
    CHECK(strcmp(stance_integrator_method_name(STANCE_INT_ROS3), "ros34pw2") == 0);
}

/* ---- dense output -------------------------------------------------------------------- */

/* y' = 4 t^3: y = t^4 */
static int f_quartic(void *ctx, double t, const double *y, double *dy)
{
    (void)ctx; (void)y;
    dy[0] = 4.0 * t * t * t;
    return 0;
}

typedef struct {
    stance_integrator *it;
    int problem;              /* 0: quartic, 1: oscillator */
    double worst;             /* largest error of the dense values at s = 0.1 .. 0.9 */
    int refused;              /* dense calls that returned nonzero */
    int ends_exact;           /* 1 while s = 0 and s = 1 give the step's ends exactly */
} dense_probe;

static int dense_hook(void *ctx, double t, const double *y)
{
    dense_probe *p = ctx;
    stance_integrator *it = p->it;
    double out[2], t0 = it->t_old, h = it->h_old;
    int k, i;
    if (stance_integrator_dense(it, t0, out)) p->refused++;
    for (i = 0; i < it->n; i++) if (out[i] != it->yold[i]) p->ends_exact = 0;
    if (stance_integrator_dense(it, t, out)) p->refused++;
    for (i = 0; i < it->n; i++) if (out[i] != y[i]) p->ends_exact = 0;
    for (k = 1; k <= 9; k++) {
        double tk = t0 + 0.1 * k * h, e;
        if (stance_integrator_dense(it, tk, out)) { p->refused++; continue; }
        if (p->problem == 0) {
            e = fabs(out[0] - tk * tk * tk * tk);
        } else {
            double ex = fabs(out[0] - cos(tk)), ev = fabs(out[1] + sin(tk));
            e = ex > ev ? ex : ev;
        }
        if (e > p->worst) p->worst = e;
    }
    /* outside the step, by more than the slack */
    if (stance_integrator_dense(it, t + 1e-3 * h, out) == 0) p->ends_exact = -1000;
    if (stance_integrator_dense(it, t0 - 1e-3 * h, out) == 0) p->ends_exact = -1000;
    return 0;
}

static double dense_run(int problem, double h, double t_end, dense_probe *p)
{
    stance_integrator *it = stance_integrator_create(2);
    double y[2], t = problem == 0 ? 0.3 : 0.0;
    if (!it) { CHECK(0); return INFINITY; }
    memset(p, 0, sizeof *p);
    p->it = it;
    p->problem = problem;
    p->ends_exact = 1;
    it->method = STANCE_INT_DOPRI5;
    it->adaptive = 0;
    it->h = h;
    it->f = problem == 0 ? f_quartic : f_osc;
    it->post_step = dense_hook;
    it->ctx = p;
    y[0] = problem == 0 ? t * t * t * t : 1.0;
    y[1] = 0.0;
    CHECK(stance_integrate(it, &t, y, t_end) == STANCE_INT_OK);
    stance_integrator_free(it);
    return p->worst;
}

static void test_dense_output(void)
{
    dense_probe p;
    double e1, e2, out[2], y[2] = { 1.0, 0.0 }, t = 0.0;
    bad_ctx bad = { 0.0, 2 };
    stance_integrator *it;
    /* a quartic solution is reproduced to rounding, even in steps of 0.7 */
    e1 = dense_run(0, 0.7, 2.4, &p);
    CHECK_MSG(e1 < 1e-12, "dense output on y = t^4: error %.3g", e1);
    CHECK(p.refused == 0);
    CHECK(p.ends_exact == 1);
    /* order 4 (local error h^5) on the oscillator */
    e1 = dense_run(1, 0.2, 4.0, &p);
    CHECK(p.refused == 0 && p.ends_exact == 1);
    e2 = dense_run(1, 0.1, 4.0, &p);
    CHECK(p.refused == 0 && p.ends_exact == 1);
    CHECK_MSG(e1 / e2 > 24.0 && e1 / e2 < 45.0,
              "dense output error ratio %.3g (h 0.2: %.3g, h 0.1: %.3g), expected ~32", e1 / e2, e1, e2);
    printf("  DOPRI5 dense output, oscillator: max error %.3g (h 0.2), %.3g (h 0.1), ratio %.1f\n",
           e1, e2, e1 / e2);
    /* refused: before the first step, for another method, after a failure */
    it = stance_integrator_create(2);
    if (!it) { CHECK(0); return; }
    it->f = f_osc;
    it->adaptive = 0;
    it->h = 0.1;
    CHECK(stance_integrator_dense(it, 0.0, out) == -1);
    CHECK(stance_integrator_step(it, &t, y, 1.0) == STANCE_INT_OK);
    CHECK(stance_integrator_dense(it, 0.05, out) == 0);
    it->method = STANCE_INT_RK4;
    CHECK(stance_integrator_step(it, &t, y, 1.0) == STANCE_INT_OK);
    CHECK(stance_integrator_dense(it, t - 0.05, out) == -1);
    it->method = STANCE_INT_DOPRI5;
    CHECK(stance_integrator_step(it, &t, y, 1.0) == STANCE_INT_OK);
    CHECK(stance_integrator_dense(it, t - 0.05, out) == 0);
    it->f = f_bad;
    it->ctx = &bad;
    CHECK(stance_integrator_step(it, &t, y, 1.0) != STANCE_INT_OK);
    CHECK(stance_integrator_dense(it, t - 0.05, out) == -1);
    stance_integrator_free(it);
}

int main(void)
{
    test_orders();
    test_tolerance();
    test_error_estimates();
    test_scales();
    test_rejections();
    test_failures();
    test_underflow();
    test_determinism();
    test_hooks();
    test_symplectic();
    test_ros2();
    test_ros3();
    test_dense_output();
    return check_report("test_integrator");
}
