/* Tests of the muscle-tendon unit (src/muscle/muscle.c): the isometric F = F0 case (elastic
 * and rigid), static equilibrium initialisation over a range of path lengths and
 * activations (soleus- and rect_fem-like parameters), the fiber-velocity solve against
 * the equilibrium equation recomputed from its outputs, integration of dl_M/dt with a
 * prescribed path length (residual, tendon-velocity consistency, quasi-static tracking),
 * rigid-tendon mode, clamping, bad input, activation dynamics against the closed form
 * and an independent RK4, the partial derivatives (stance_muscle_partials_eval) against
 * central differences, and building all muscles of the gait2392_70 model. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "rand.h"
#include "stance/muscle/muscle.h"

#define MODEL70 "params/model/gait2392_70"

/* static (zero-velocity) balance recomputed from the definition */
static void static_balance(const stance_muscle_params *p, double lmt, double a, double lm,
                           double *fib, double *ten)
{
    double w = sqrt(lm * lm - p->h * p->h), d;
    a = a < p->a_min ? p->a_min : (a > 1 ? 1 : a);
    *fib = p->fmax * (w / lm) * (a * stance_curve_eval(&p->fl, lm / p->lopt, &d)
                                 + stance_curve_eval(&p->fpe, lm / p->lopt, &d));
    *ten = p->fmax * stance_curve_eval(&p->ft, (lmt - w) / p->lts, &d);
}

/* the equilibrium equation recomputed from an output: F0 (a fL fV(v) + fPE + beta v)
 * cos(alpha) - F0 fT(l_T / l_ts), with l_T from the path and the fiber */
static double eq_residual(const stance_muscle_params *p, double lmt, const stance_muscle_out *o)
{
    double d, w = sqrt(o->fiber_length * o->fiber_length - p->h * p->h);
    double ln = o->fiber_length / p->lopt, v = o->norm_fiber_velocity;
    double fm = p->fmax * (o->activation * stance_curve_eval(&p->fl, ln, &d)
                           * stance_curve_eval(&p->fv, v, &d)
                           + stance_curve_eval(&p->fpe, ln, &d) + p->beta * v);
    return fm * (w / o->fiber_length) - p->fmax * stance_curve_eval(&p->ft, (lmt - w) / p->lts, &d);
}

/* --- activation: the test's own transcription of Eqs 4-5 with u' = max(u, a_min) --- */
static double act_rhs(double a, double u, double amin, double ta, double td)
{
    double ue = u < amin ? amin : (u > 1 ? 1 : u);
    double tau = ue > a ? ta * (0.5 + 1.5 * a) : td / (0.5 + 1.5 * a);
    return (ue - a) / tau;
}

/* RK4 (step dt) of the library's da/dt and, alongside, of the test's own Eq 4-5 until
 * both cross target; returns the library's crossing time (linear interpolation), the
 * own trajectory's crossing time in *t_own and the max difference of the two */
static double act_cross(const stance_muscle_params *p, double a0, double u, double target,
                        double dt, double *t_own, double *maxdiff)
{
    double a = a0, b = a0, t = 0, ta = NAN, tb = NAN;
    int n;
    *maxdiff = 0;
    for (n = 0; n < 10000000 && (isnan(ta) || isnan(tb)); n++) {
        double k1, k2, k3, k4, an, bn;
        k1 = stance_activation_deriv(p, a, u);
        k2 = stance_activation_deriv(p, a + 0.5 * dt * k1, u);
        k3 = stance_activation_deriv(p, a + 0.5 * dt * k2, u);
        k4 = stance_activation_deriv(p, a + dt * k3, u);
        an = a + dt * (k1 + 2 * k2 + 2 * k3 + k4) / 6;
        k1 = act_rhs(b, u, p->a_min, p->t_act, p->t_deact);
        k2 = act_rhs(b + 0.5 * dt * k1, u, p->a_min, p->t_act, p->t_deact);
        k3 = act_rhs(b + 0.5 * dt * k2, u, p->a_min, p->t_act, p->t_deact);
        k4 = act_rhs(b + dt * k3, u, p->a_min, p->t_act, p->t_deact);
        bn = b + dt * (k1 + 2 * k2 + 2 * k3 + k4) / 6;
        if (fabs(an - bn) > *maxdiff) *maxdiff = fabs(an - bn);
        if (isnan(ta) && (an - target) * (a - target) <= 0 && an != a)
            ta = t + dt * (target - a) / (an - a);
        if (isnan(tb) && (bn - target) * (b - target) <= 0 && bn != b)
            tb = t + dt * (target - b) / (bn - b);
        a = an;
        b = bn;
        t += dt;
    }
    *t_own = tb;
    return ta;
}

static void test_activation(stance_muscle_params *p)
{
    const double e1 = 1.0 - exp(-1.0), dt = 1e-6;
    double diff, t63, town, cf, a0, u, a1, ue, a, t;
    int n, ok;

    printf("activation dynamics\n");
    CHECK_NEAR(p->t_act, 0.010, 0);
    CHECK_NEAR(p->t_deact, 0.040, 0);
    CHECK_NEAR(p->a_min, 0.01, 0);
    /* Eq 5 literally */
    CHECK_REL(stance_activation_deriv(p, 0.2, 0.7), 0.5 / (0.010 * (0.5 + 0.3)), 1e-15);
    CHECK_REL(stance_activation_deriv(p, 0.7, 0.2), -0.5 / (0.040 / (0.5 + 1.05)), 1e-15);
    CHECK_REL(stance_activation_deriv(p, 0.5, 0.5), 0.0, 0);

    /* rises from a0 to u: closed form t = t_act [(0.5 + 1.5u) ln((u-a0)/(u-a1)) - 1.5(a1-a0)] */
    {
        const double rise[3][2] = { { 0.01, 1.0 }, { 0.1, 0.5 }, { 0.3, 0.35 } };
        for (n = 0; n < 3; n++) {
            a0 = rise[n][0];
            u = rise[n][1];
            a1 = a0 + e1 * (u - a0);
            cf = p->t_act * ((0.5 + 1.5 * u) * 1.0 - 1.5 * (a1 - a0));
            t63 = act_cross(p, a0, u, a1, dt, &town, &diff);
            printf("  rise %.2f -> %.2f: 63%% at %.6f s (closed form %.6f)\n", a0, u, t63, cf);
            CHECK_NEAR(t63, cf, 2 * dt);
            CHECK(t63 >= 0.5 * p->t_act && t63 <= 2.0 * p->t_act);
            CHECK_NEAR(diff, 0.0, 1e-12);                  /* independent RK4 agrees */
            CHECK_NEAR(town, cf, 2 * dt);
        }
    }
    /* falls: t = t_deact/(0.5+1.5u') [ln((a0-u')/(a1-u')) + ln((0.5+1.5a1)/(0.5+1.5a0))] */
    {
        const double fall[3][2] = { { 1.0, 0.0 }, { 0.6, 0.2 }, { 0.3, 0.01 } };
        for (n = 0; n < 3; n++) {
            a0 = fall[n][0];
            u = fall[n][1];
            ue = u < p->a_min ? p->a_min : u;
            a1 = a0 + e1 * (ue - a0);
            cf = p->t_deact / (0.5 + 1.5 * ue) * (1.0 + log((0.5 + 1.5 * a1) / (0.5 + 1.5 * a0)));
            t63 = act_cross(p, a0, u, a1, dt, &town, &diff);
            printf("  fall %.2f -> %.2f: 63%% at %.6f s (closed form %.6f)\n", a0, u, t63, cf);
            CHECK_NEAR(t63, cf, 2 * dt);
            CHECK(t63 >= 0.5 * p->t_deact && t63 <= 2.0 * p->t_deact);
            CHECK_NEAR(diff, 0.0, 1e-12);
            CHECK_NEAR(town, cf, 2 * dt);
        }
    }
    /* clamp */
    CHECK(stance_activation_deriv(p, p->a_min, 0.0) == 0.0);
    CHECK(stance_activation_deriv(p, p->a_min, -3.0) == 0.0);
    CHECK(stance_activation_deriv(p, 1.0, 1.0) == 0.0);
    CHECK(stance_activation_deriv(p, 1.0, 7.0) == 0.0);
    CHECK(stance_activation_deriv(p, 0.5 * p->a_min, 0.0) > 0.0);   /* pushed back up */
    CHECK(stance_activation_deriv(p, 1.02, 1.0) < 0.0);              /* pushed back down */
    CHECK(stance_activation_deriv(p, 0.5, NAN) < 0.0);               /* NaN u -> 0 */
    for (ok = 1, a = 0.5, t = 0; t < 1.0; t += 1e-4) {               /* u = 0 for 1 s */
        double k1 = stance_activation_deriv(p, a, 0.0), k2, k3, k4;
        k2 = stance_activation_deriv(p, a + 0.5e-4 * k1, 0.0);
        k3 = stance_activation_deriv(p, a + 0.5e-4 * k2, 0.0);
        k4 = stance_activation_deriv(p, a + 1e-4 * k3, 0.0);
        a += 1e-4 * (k1 + 2 * k2 + 2 * k3 + k4) / 6;
        if (a < p->a_min - 1e-12) ok = 0;
    }
    CHECK(ok);
    CHECK_NEAR(a, p->a_min, 2e-6);             /* 13 time constants */
    for (ok = 1, a = 0.5, t = 0; t < 0.5; t += 1e-4) {                /* u = 5 -> 1 */
        double k1 = stance_activation_deriv(p, a, 5.0), k2, k3, k4;
        k2 = stance_activation_deriv(p, a + 0.5e-4 * k1, 5.0);
        k3 = stance_activation_deriv(p, a + 0.5e-4 * k2, 5.0);
        k4 = stance_activation_deriv(p, a + 1e-4 * k3, 5.0);
        a += 1e-4 * (k1 + 2 * k2 + 2 * k3 + k4) / 6;
        if (a > 1.0 + 1e-12) ok = 0;
    }
    CHECK(ok);
    CHECK_NEAR(a, 1.0, 1e-9);
}

/* equilibrium over a grid of path lengths and activations */
static void test_equilibrium(const stance_muscle_params *p, const char *name)
{
    const double acts[6] = { 0.0, 0.01, 0.05, 0.2, 0.6, 1.0 };
    int i, j, nbad = 0, nclamp = 0, nslack = 0, nsolved = 0;
    double worst = 0, wmin = sqrt(p->lmin * p->lmin - p->h * p->h);
    stance_muscle_out o;
    for (j = 0; j < 6; j++) {
        for (i = 0; i <= 60; i++) {
            /* from shorter than the minimum fiber + slack tendon to long */
            double lmt = p->lts + wmin * 0.8 + (p->lopt * 1.9 + 0.06 * p->lts - wmin * 0.8) * i / 60.0;
            double lm, fib, ten, rel;
            int f = stance_muscle_equilibrium(p, lmt, acts[j], &lm, &o);
            if (f & STANCE_MUSCLE_NOCONV) nbad++;
            if (f & STANCE_MUSCLE_CLAMPED) {
                nclamp++;
                if (!(lm == p->lmin)) nbad++;
                static_balance(p, lmt, acts[j], lm, &fib, &ten);
                if (!(fib >= ten - 1e-9 * p->fmax)) nbad++;   /* fiber outpulls */
                continue;
            }
            if (f & STANCE_MUSCLE_SLACK) nslack++;
            nsolved++;
            static_balance(p, lmt, acts[j], lm, &fib, &ten);
            /* 1e-8 relative; below 1e-5 F0 an absolute floor of 1e-13 F0 (the residual's
             * own rounding is ~1e-15 F0) */
            rel = fabs(fib - ten) / ((fib > ten ? fib : ten) + 1e-5 * p->fmax);
            if (rel > worst) worst = rel;
            if (fabs(fib - ten) > 1e-8 * (fib > ten ? fib : ten) + 1e-13 * p->fmax) nbad++;
            if (fabs(o.norm_fiber_velocity) > 1e-8 || fabs(o.residual) > 1e-8 * (ten + 1e-3 * p->fmax))
                nbad++;
        }
    }
    /* near slack: path just longer than slack tendon + fiber at rest length, so the
     * tendon strain is tiny (1e-7 .. 1e-3) */
    for (i = 0; i < 5; i++) {
        double eps = pow(10.0, -7 + i), lm, fib, ten, rel;
        double lmt = p->lts * (1.0 + eps) + sqrt(p->lopt * p->lopt - p->h * p->h) * 0.9;
        int f = stance_muscle_equilibrium(p, lmt, 0.2, &lm, &o);
        if (f & (STANCE_MUSCLE_NOCONV | STANCE_MUSCLE_CLAMPED)) nbad++;
        static_balance(p, lmt, 0.2, lm, &fib, &ten);
        rel = fabs(fib - ten) / ((fib > ten ? fib : ten) + 1e-5 * p->fmax);
        if (rel > worst) worst = rel;
        if (fabs(fib - ten) > 1e-8 * (fib > ten ? fib : ten) + 1e-13 * p->fmax) nbad++;
    }
    printf("  %s: %d solved (%d with slack tendon), %d clamped, worst relative imbalance %.2e\n",
           name, nsolved, nslack, nclamp, worst);
    CHECK_MSG(nbad == 0, "%s: %d equilibrium failures", name, nbad);
    CHECK(nsolved > 200);
}

/* velocity solve at random states */
static void test_velocity(const stance_muscle_params *p, const char *name)
{
    unsigned long long s = 12345;
    int i, nbad = 0, maxit = 0;
    double worst = 0;
    stance_muscle_out o;
    for (i = 0; i < 20000; i++) {
        double lm = tr_uniform(&s, p->lmin * 1.0001, 1.8 * p->lopt), w = sqrt(lm * lm - p->h * p->h);
        double lt = p->lts * tr_uniform(&s, 0.97, 1.09), lmt = w + lt, a = tr_uniform(&s, -0.1, 1.1), r, scale;
        int f;
        if (i % 7 == 0) a = 0.0;
        f = stance_muscle_eval(p, lmt, tr_uniform(&s, -1, 1), a, lm, &o);
        if (f & (STANCE_MUSCLE_NOCONV | STANCE_MUSCLE_BADINPUT)) nbad++;
        if (f & STANCE_MUSCLE_CLAMPED) continue;
        r = eq_residual(p, lmt, &o);
        /* relative to the forces in the balance (the tendon may be slack) */
        scale = o.tendon_force + (fabs(o.active_force) + fabs(o.passive_force)
                                  + fabs(o.damping_force)) * o.cos_pennation + 1e-9 * p->fmax;
        if (fabs(r) / scale > worst) worst = fabs(r) / scale;
        if (fabs(r) > 1e-8 * scale) nbad++;
        if (fabs(o.residual - r) > 1e-9 * scale) nbad++;
        if (fabs(o.active_force + o.passive_force + o.damping_force - o.fiber_force) > 1e-9 * p->fmax)
            nbad++;
        if (o.iterations > maxit) maxit = o.iterations;
    }
    printf("  %s: worst relative residual %.2e, max iterations %d\n", name, worst, maxit);
    CHECK_MSG(nbad == 0, "%s: %d velocity-solve failures", name, nbad);
}

/* integrate dl_M/dt = v_M along a prescribed l_MT(t) */
static void test_integration(const stance_muscle_params *p, const char *name, double amp,
                             double freq, double dur, double a, double track_tol)
{
    const double dt = 1e-4, two_pi = 6.283185307179586;
    double lmt0 = p->lts * 1.02 + p->lopt * cos(p->alpha0), lm, worst_r = 0, worst_track = 0;
    double worst_vt = 0, t, lt_prev = NAN, vt_prev = NAN;
    int n, nbad = 0, steps = (int)(dur / dt + 0.5);
    stance_muscle_out o;
    stance_muscle_equilibrium(p, lmt0, a, &lm, NULL);
    for (n = 0; n <= steps; n++) {
        double k[4], lmt, vmt, lmeq;
        int j, f;
        t = n * dt;
        for (j = 0; j < 4; j++) {
            double tt = t + (j == 0 ? 0 : (j == 3 ? dt : 0.5 * dt));
            double yy = j == 0 ? lm : lm + (j == 3 ? dt : 0.5 * dt) * k[j - 1];
            lmt = lmt0 + amp * sin(two_pi * freq * tt);
            vmt = amp * two_pi * freq * cos(two_pi * freq * tt);
            f = stance_muscle_eval(p, lmt, vmt, a, yy, &o);
            if (f & (STANCE_MUSCLE_NOCONV | STANCE_MUSCLE_BADINPUT | STANCE_MUSCLE_CLAMPED)) nbad++;
            k[j] = o.fiber_velocity;
            if (j == 0) {
                double r = fabs(eq_residual(p, lmt, &o)) / (o.tendon_force + 1e-6 * p->fmax);
                if (r > worst_r) worst_r = r;
                /* tendon velocity output vs the difference quotient of tendon length */
                if (n > 0) {
                    double fdv = (o.tendon_length - lt_prev) / dt, avg = 0.5 * (o.tendon_velocity + vt_prev);
                    if (fabs(fdv - avg) > worst_vt) worst_vt = fabs(fdv - avg);
                }
                lt_prev = o.tendon_length;
                vt_prev = o.tendon_velocity;
                stance_muscle_equilibrium(p, lmt, a, &lmeq, NULL);
                if (fabs(lmeq - yy) / p->lopt > worst_track) worst_track = fabs(lmeq - yy) / p->lopt;
            }
        }
        lm += dt * (k[0] + 2 * k[1] + 2 * k[2] + k[3]) / 6;
    }
    printf("  %s (%.0f mm, %.2f Hz): residual %.1e rel, |v_T - dl_T/dt| %.1e m/s, "
           "|l_M - l_M,static| %.2e l_opt\n", name, amp * 1e3, freq, worst_r, worst_vt, worst_track);
    CHECK_MSG(nbad == 0, "%s: %d bad steps", name, nbad);
    CHECK(worst_r < 1e-8);
    CHECK(worst_vt < 2e-4 * amp * two_pi * freq);   /* trapezoid error of the quotient */
    CHECK(worst_track < track_tol);
}

/* the partials (stance_muscle_partials_eval) against central differences of
 * stance_muscle_eval at random states: tendon force and fiber velocity in l_MT, l_M and
 * v_MT. Relative to the largest |partial| of its kind over the states, as differences of
 * the velocity solve (converged to 1e-12 of the force) carry its error / step. */
static void test_partials(stance_muscle_params *p, const char *name, int rigid)
{
    unsigned long long seed = 99;
    double err[5] = { 0 }, mx[5] = { 0 };
    int k, i, nclamp = 0;
    p->rigid = rigid;
    for (k = 0; k < 200; k++) {
        double a = tr_uniform(&seed, 0.05, 1.0), lm = p->lopt * tr_uniform(&seed, 0.6, 1.4);
        double lmt = rigid ? p->lts + p->lopt * tr_uniform(&seed, 0.6, 1.3)
                           : p->lts * tr_uniform(&seed, 1.0, 1.05) + lm * cos(p->alpha0);
        double vmt = rigid ? p->vmax_mps * tr_uniform(&seed, -0.5, 0.5) : 0.0;
        double hl = 1e-7 * p->lopt, hv = 1e-6 * p->vmax_mps, fd[5], an[5];
        stance_muscle_out o, op, om;
        stance_muscle_partials d;
        if (stance_muscle_eval(p, lmt, vmt, a, lm, &o) & (STANCE_MUSCLE_CLAMPED | STANCE_MUSCLE_NOCONV)) {
            nclamp++;
            continue;
        }
        stance_muscle_partials_eval(p, &o, lmt, vmt, &d);
        an[0] = d.dF_dlmt; an[1] = d.dF_dlm; an[2] = d.dF_dvmt; an[3] = d.dv_dlmt; an[4] = d.dv_dlm;
        stance_muscle_eval(p, lmt + hl, vmt, a, lm, &op);
        stance_muscle_eval(p, lmt - hl, vmt, a, lm, &om);
        fd[0] = (op.tendon_force - om.tendon_force) / (2 * hl);
        fd[3] = rigid ? 0.0 : (op.fiber_velocity - om.fiber_velocity) / (2 * hl);
        stance_muscle_eval(p, lmt, vmt, a, lm + hl, &op);
        stance_muscle_eval(p, lmt, vmt, a, lm - hl, &om);
        fd[1] = (op.tendon_force - om.tendon_force) / (2 * hl);
        fd[4] = rigid ? 0.0 : (op.fiber_velocity - om.fiber_velocity) / (2 * hl);
        stance_muscle_eval(p, lmt, vmt + hv, a, lm, &op);
        stance_muscle_eval(p, lmt, vmt - hv, a, lm, &om);
        fd[2] = (op.tendon_force - om.tendon_force) / (2 * hv);
        for (i = 0; i < 5; i++) {
            if (fabs(an[i] - fd[i]) > err[i]) err[i] = fabs(an[i] - fd[i]);
            if (fabs(fd[i]) > mx[i]) mx[i] = fabs(fd[i]);
        }
    }
    printf("  %s %s: max |partial| dF/dlmt %.3g, dF/dlm %.3g, dF/dvmt %.3g, dv/dlmt %.3g, dv/dlm %.3g; "
           "errors %.2g %.2g %.2g %.2g %.2g (%d clamped states skipped)\n", name,
           rigid ? "rigid" : "elastic", mx[0], mx[1], mx[2], mx[3], mx[4], err[0], err[1], err[2],
           err[3], err[4], nclamp);
    CHECK(nclamp < 100);
    CHECK_MSG(mx[0] > 0 && err[0] < 1e-5 * mx[0], "%s dF/dl_MT: %.3g of %.3g", name, err[0], mx[0]);
    if (rigid) {
        CHECK_MSG(mx[2] > 0 && err[2] < 1e-5 * mx[2], "%s dF/dv_MT: %.3g of %.3g", name, err[2], mx[2]);
        CHECK(mx[1] == 0.0 && err[1] == 0.0);
    } else {
        CHECK_MSG(mx[1] > 0 && err[1] < 1e-5 * mx[1], "%s dF/dl_M: %.3g of %.3g", name, err[1], mx[1]);
        CHECK_MSG(mx[3] > 0 && err[3] < 1e-5 * mx[3], "%s dv/dl_MT: %.3g of %.3g", name, err[3], mx[3]);
        CHECK_MSG(mx[4] > 0 && err[4] < 1e-5 * mx[4], "%s dv/dl_M: %.3g of %.3g", name, err[4], mx[4]);
        CHECK(mx[2] == 0.0 && err[2] == 0.0);
    }
    p->rigid = 0;
}

/* the table's value at x by a linear search of the cells (the last cell starting at
 * or before x) and the cell's quintic, as stance_curve_eval writes it */
static double table_by_search(const stance_curve *c, double x)
{
    const stance_curve_cell *q;
    double t;
    int k = 0;
    while (k + 1 < c->ncell && c->cell[k + 1].x0 <= x) k++;
    q = &c->cell[k];
    t = (x - q->x0) * q->invh;
    return q->q[0] + t * (q->q[1] + t * (q->q[2] + t * (q->q[3] + t * (q->q[4] + t * q->q[5]))));
}

/* the bucket lookup of stance_curve_eval finds the same cell as a linear search, bit
 * for bit, at random points and on both sides of every bucket and cell boundary */
static int lookup_mismatches(const stance_curve *c, unsigned long long *seed)
{
    int j, bad = 0;
    double d, x;
    for (j = 0; j < 4000; j++) {
        double y;
        x = tr_uniform(seed, c->x_lo, c->x_hi);
        y = stance_curve_eval(c, x, &d);
        if (x > c->x_lo && x < c->x_hi && memcmp(&(double){ table_by_search(c, x) }, &y, sizeof y)) bad++;
    }
    for (j = 1; j < STANCE_CURVE_NBUCKET + c->ncell; j++) {
        int side;
        x = j < STANCE_CURVE_NBUCKET ? c->x_lo + j / c->bucket_scale
                                     : c->cell[j - STANCE_CURVE_NBUCKET].x0;
        for (side = -1; side <= 1; side++) {
            double xs = side < 0 ? nextafter(x, -HUGE_VAL) : side > 0 ? nextafter(x, HUGE_VAL) : x, y;
            if (!(xs > c->x_lo && xs < c->x_hi)) continue;
            y = stance_curve_eval(c, xs, &d);
            if (memcmp(&(double){ table_by_search(c, xs) }, &y, sizeof y)) bad++;
        }
    }
    return bad;
}

/* the outputs of two evaluations, bit for bit, but the pennation angle */
static int same_but_pennation(stance_muscle_out a, stance_muscle_out b)
{
    a.pennation = b.pennation = 0.0;
    return memcmp(&a, &b, sizeof a) == 0;
}

/* curves shared between the muscles of the rigid22 model (elastic and rigid tendons):
 * a muscle reads another's curve only where the two tables give the same bits at 400
 * points each (across the table and its extensions), and the evaluation with the
 * shared curves equals the one with the muscle's own, bit for bit, on random states */
static void test_shared_curves(void)
{
    char err[STANCE_ERR_MAX];
    stance_model *m = stance_model_load(MODEL70 "_rigid22", err, sizeof err);
    stance_muscle_params *mp;
    static int src[STANCE_MAX_MTU][4];
    unsigned long long seed = 11;
    int i, k, j, nshared = 0, nbad_src = 0, nbad_val = 0, nbad_eval = 0, nnan = 0;
    if (!m) {
        printf("(%s not loadable, shared curves skipped: %s)\n", MODEL70 "_rigid22", err);
        return;
    }
    printf("curves shared between muscles\n");
    mp = calloc((size_t)m->nmtu, sizeof *mp);
    CHECK(mp != NULL);
    if (!mp) { stance_model_free(m); return; }
    CHECK(stance_muscle_params_build_all(m, mp, err, sizeof err) == 0);
    stance_muscle_curves_share(mp, m->nmtu, src);
    for (i = 0; i < m->nmtu; i++)
        for (k = 0; k < 4; k++) {
            const stance_curve *a, *b;
            if (src[i][k] < 0 || src[i][k] > i) { nbad_src++; continue; }
            if (src[i][k] == i) continue;
            nshared++;
            a = k == 0 ? &mp[i].fl : k == 1 ? &mp[i].fv : k == 2 ? &mp[i].fpe : &mp[i].ft;
            j = src[i][k];
            b = k == 0 ? &mp[j].fl : k == 1 ? &mp[j].fv : k == 2 ? &mp[j].fpe : &mp[j].ft;
            for (j = 0; j < 400; j++) {
                double x = a->x_lo + (a->x_hi - a->x_lo) * (j / 399.0 * 1.2 - 0.1), da, db;
                double ya = stance_curve_eval(a, x, &da), yb = stance_curve_eval(b, x, &db);
                if (memcmp(&ya, &yb, sizeof ya) || memcmp(&da, &db, sizeof da)) nbad_val++;
            }
        }
    printf("  %d of %d curves read from another muscle\n", nshared, 4 * m->nmtu);
    for (k = 0; k < 4; k++) {
        const stance_curve *c = k == 0 ? &mp[0].fl : k == 1 ? &mp[0].fv : k == 2 ? &mp[0].fpe : &mp[0].ft;
        int inside = 0;
        for (j = 0; j < STANCE_CURVE_NBUCKET; j++) inside += (c->bucket[j] & STANCE_CURVE_INSIDE) != 0;
        printf("  curve %d: %d cells, %d of %d buckets inside one cell\n", k, c->ncell, inside,
               STANCE_CURVE_NBUCKET);
        CHECK(c->exact || lookup_mismatches(c, &seed) == 0);
    }
    CHECK(nbad_src == 0);
    CHECK(nbad_val == 0);
    CHECK(nshared >= 3 * (m->nmtu - 1));     /* fL, fV, fPE: the same for every muscle */
    for (j = 0; j < 50; j++)
        for (i = 0; i < m->nmtu; i++) {
            const stance_muscle_params *p = &mp[i];
            stance_muscle_curves c;
            stance_muscle_out o1, o2;
            double lmt = p->lts * tr_uniform(&seed, 0.95, 1.06) + p->lopt * tr_uniform(&seed, 0.5, 1.5);
            double vmt = tr_uniform(&seed, -0.5, 0.5), a = tr_uniform(&seed, 0.0, 1.0);
            double lm = p->lopt * tr_uniform(&seed, 0.4, 1.6);
            c.fl = &mp[src[i][0]].fl;
            c.fv = &mp[src[i][1]].fv;
            c.fpe = &mp[src[i][2]].fpe;
            c.ft = &mp[src[i][3]].ft;
            stance_muscle_eval(p, lmt, vmt, a, lm, &o1);
            stance_muscle_eval_forces(p, &c, lmt, vmt, a, lm, &o2);
            if (!same_but_pennation(o1, o2)) nbad_eval++;
            nnan += isnan(o2.pennation);
            stance_muscle_eval_forces(p, NULL, lmt, vmt, a, lm, &o2);
            if (!same_but_pennation(o1, o2)) nbad_eval++;
        }
    CHECK(nbad_eval == 0);
    CHECK(nnan == 50 * m->nmtu);
    /* all muscles at once (four solves side by side) against one at a time, bit for
     * bit, with a bad input among them or last, and for counts not a multiple of four */
    {
        static stance_muscle_curves cv[STANCE_MAX_MTU];
        static stance_muscle_out ob[STANCE_MAX_MTU], os[STANCE_MAX_MTU];
        double lmt[STANCE_MAX_MTU], vmt[STANCE_MAX_MTU], act[STANCE_MAX_MTU], lmv[STANCE_MAX_MTU];
        int nb = 0, trial, nrun = 0;
        for (trial = 0; trial < 40; trial++) {
            int n = trial % 2 ? m->nmtu : 5;
            for (i = 0; i < n; i++) {
                const stance_muscle_params *p = &mp[i];
                lmt[i] = p->lts * tr_uniform(&seed, 0.95, 1.06) + p->lopt * tr_uniform(&seed, 0.5, 1.5);
                vmt[i] = tr_uniform(&seed, -0.5, 0.5);
                act[i] = tr_uniform(&seed, -0.1, 1.1);
                lmv[i] = p->lopt * tr_uniform(&seed, 0.4, 1.6);
                cv[i].fl = &mp[src[i][0]].fl;
                cv[i].fv = &mp[src[i][1]].fv;
                cv[i].fpe = &mp[src[i][2]].fpe;
                cv[i].ft = &mp[src[i][3]].ft;
            }
            if (trial == 3) lmv[2] = NAN;
            if (trial == 4) lmv[4] = NAN;
            stance_muscles_eval_forces(n, mp, cv, lmt, vmt, act, lmv, ob);
            for (i = 0; i < n; i++) {
                stance_muscle_eval_forces(&mp[i], &cv[i], lmt[i], vmt[i], act[i], lmv[i], &os[i]);
                if (memcmp(&ob[i], &os[i], sizeof ob[i])) nb++;
                nrun++;
            }
        }
        CHECK(nb == 0);
        CHECK(nrun == 20 * 5 + 20 * m->nmtu);
    }
    /* a table differing in one coefficient is not shared */
    mp[5].ft.cell[mp[5].ft.ncell / 2].q[0] += 1e-9;
    stance_muscle_curves_share(mp, m->nmtu, src);
    CHECK(src[5][3] == 5);
    for (i = 6, j = 0; i < m->nmtu; i++) j += src[i][3] == 5;
    CHECK(j == 0);
    free(mp);
    stance_model_free(m);
}

int main(void)
{
    stance_muscle_params *p = calloc(1, sizeof *p), *q = calloc(1, sizeof *q);
    stance_muscle_out o;
    char err[STANCE_ERR_MAX];
    double lm, lmt;
    int f, i;

    if (!p || !q) return 1;

    /* --- isometric F = F0 --- */
    printf("isometric force at optimal length\n");
    CHECK(stance_muscle_params_init(p, "iso", 1000, 0.1, 0.3, 0.0, 10, NULL, err, sizeof err) == 0);
    CHECK(!p->rigid);
    CHECK(stance_muscle_nstate(p) == 2);
    lmt = 0.1 + 0.3 * 1.049;                   /* tendon at the strain of one F0 */
    f = stance_muscle_eval(p, lmt, 0.0, 1.0, 0.1, &o);
    CHECK(f == 0);
    CHECK_REL(o.tendon_force, 1000.0, 1e-11);
    CHECK_REL(o.active_force, 1000.0, 1e-11);
    CHECK_NEAR(o.passive_force, 0.0, 1e-12);
    CHECK_NEAR(o.damping_force, 0.0, 1e-8);
    CHECK_NEAR(o.norm_fiber_velocity, 0.0, 1e-11);
    CHECK_NEAR(o.pennation, 0.0, 0);
    CHECK_REL(o.tendon_length, 0.3 * 1.049, 1e-14);
    CHECK(stance_muscle_equilibrium(p, lmt, 1.0, &lm, &o) == 0);
    CHECK_NEAR(lm, 0.1, 1e-10);
    CHECK_REL(o.tendon_force, 1000.0, 1e-9);
    /* the same in rigid mode, tendon at its slack length */
    p->rigid = 1;
    CHECK(stance_muscle_nstate(p) == 1);
    f = stance_muscle_eval(p, 0.1 + 0.3, 0.0, 1.0, NAN, &o);
    CHECK(f == 0);
    CHECK_REL(o.tendon_force, 1000.0, 1e-12);
    CHECK_NEAR(o.fiber_length, 0.1, 1e-15);
    CHECK_NEAR(o.fiber_velocity, 0.0, 0);
    /* pennated: tendon force = F0 cos(alpha0) at the optimal fiber length */
    CHECK(stance_muscle_params_init(p, "iso", 1000, 0.1, 0.3, 0.3, 10, NULL, err, sizeof err) == 0);
    p->rigid = 1;
    f = stance_muscle_eval(p, 0.1 * cos(0.3) + 0.3, 0.0, 1.0, 0, &o);
    CHECK_REL(o.tendon_force, 1000.0 * cos(0.3), 1e-12);
    CHECK_REL(o.pennation, 0.3, 1e-12);

    /* --- rigid tendon mode --- */
    printf("rigid tendon\n");
    CHECK(stance_muscle_params_init(p, "sar", 156, 0.52, 0.1, 0.0, 10, NULL, err, sizeof err) == 0);
    CHECK(!p->rigid);                          /* compliant unless told: l_ts < l_opt too */
    CHECK(stance_muscle_params_init(p, "rigid", 1000, 0.1, 0.08, 0.2, 10, NULL, err, sizeof err) == 0);
    p->rigid = 1;
    {
        double x = 0.17 - 0.08, lmg = sqrt(p->h * p->h + x * x), ca = x / lmg, vm = -0.3 * ca;
        double vn = vm / (10 * 0.1), d;
        double fm = 1000 * (0.4 * stance_curve_eval(&p->fl, lmg / 0.1, &d) * stance_curve_eval(&p->fv, vn, &d)
                            + stance_curve_eval(&p->fpe, lmg / 0.1, &d) + 0.1 * vn);
        f = stance_muscle_eval(p, 0.17, -0.3, 0.4, 123.0, &o);
        CHECK(f == 0);
        CHECK_REL(o.fiber_length, lmg, 1e-14);
        CHECK_REL(o.fiber_velocity, vm, 1e-14);
        CHECK_REL(o.tendon_force, fm * ca, 1e-12);
        CHECK_NEAR(o.tendon_length, 0.08, 1e-15);
        CHECK(stance_muscle_equilibrium(p, 0.17, 0.4, &lm, NULL) == 0);
        CHECK_REL(lm, lmg, 1e-14);
        /* fast shortening at low activation: the damping cannot push */
        f = stance_muscle_eval(p, 0.17, -3.0, 0.01, 0, &o);
        CHECK(o.tendon_force >= 0.0);
        CHECK_NEAR(o.fiber_force, 0.0, 0);
        /* path shorter than slack tendon + minimum fiber */
        f = stance_muscle_eval(p, 0.08 + 0.3 * 0.1, 0.0, 0.5, 0, &o);
        CHECK(f & STANCE_MUSCLE_SLACK);
        CHECK(f & STANCE_MUSCLE_CLAMPED);
        CHECK_NEAR(o.fiber_length, p->lmin, 0);
        CHECK(o.tendon_force >= 0.0);
    }

    /* --- equilibrium: soleus and rect_fem of gait2392 --- */
    printf("static equilibrium\n");
    CHECK(stance_muscle_params_init(p, "soleus", 3549, 0.05, 0.25, 0.43633231, 10, NULL, err, sizeof err) == 0);
    CHECK(stance_muscle_params_init(q, "rect_fem", 1169, 0.114, 0.31, 0.08726646, 10, NULL, err, sizeof err) == 0);
    CHECK(!p->rigid && !q->rigid);
    test_equilibrium(p, "soleus");
    test_equilibrium(q, "rect_fem");

    /* --- velocity solve --- */
    printf("fiber velocity solve\n");
    test_velocity(p, "soleus");
    test_velocity(q, "rect_fem");
    /* extreme: slack tendon (fast shortening), very stretched tendon (fast lengthening) */
    f = stance_muscle_eval(p, 0.25 * 0.98 + 0.04, 0.0, 0.5, 0.05, &o);
    CHECK(f & STANCE_MUSCLE_SLACK);
    CHECK(!(f & STANCE_MUSCLE_NOCONV));
    CHECK(o.fiber_velocity < 0);
    CHECK_NEAR(eq_residual(p, 0.25 * 0.98 + 0.04, &o), 0.0, 1e-8 * 3549);
    f = stance_muscle_eval(p, 0.25 * 1.2 + 0.04, 0.0, 0.01, 0.05, &o);
    CHECK(!(f & STANCE_MUSCLE_NOCONV));
    CHECK(o.norm_fiber_velocity > 1);
    CHECK_NEAR(eq_residual(p, 0.25 * 1.2 + 0.04, &o) / o.tendon_force, 0.0, 1e-10);

    /* --- clamped fiber, bad input --- */
    printf("clamping and bad input\n");
    f = stance_muscle_eval(p, 0.29, 0.0, 1.0, 0.5 * p->lmin, &o);
    CHECK(f & STANCE_MUSCLE_CLAMPED);
    CHECK_NEAR(o.fiber_velocity, 0.0, 0);
    CHECK_NEAR(o.fiber_length, p->lmin, 0);
    CHECK(stance_muscle_equilibrium(p, 0.25 + 0.001, 0.5, &lm, &o) & STANCE_MUSCLE_CLAMPED);
    CHECK_NEAR(lm, p->lmin, 0);
    f = stance_muscle_eval(p, NAN, 0.0, 0.5, 0.05, &o);
    CHECK(f == STANCE_MUSCLE_BADINPUT);
    CHECK(isnan(o.tendon_force));
    CHECK(stance_muscle_eval(p, 0.3, INFINITY, 0.5, 0.05, &o) == STANCE_MUSCLE_BADINPUT);
    CHECK(stance_muscle_eval(p, 0.3, 0.0, 0.5, NAN, &o) == STANCE_MUSCLE_BADINPUT);
    CHECK(stance_muscle_equilibrium(p, NAN, 0.5, &lm, &o) == STANCE_MUSCLE_BADINPUT);
    CHECK(isnan(lm));

    /* --- partial derivatives --- */
    printf("partial derivatives\n");
    test_partials(p, "soleus", 0);
    test_partials(q, "rect_fem", 0);
    test_partials(p, "soleus", 1);
    test_partials(q, "rect_fem", 1);

    /* --- integration with a prescribed path --- */
    printf("integration along a prescribed path length\n");
    test_integration(p, "soleus slow", 0.005, 0.1, 1.0, 0.3, 0.01);
    test_integration(p, "soleus fast", 0.02, 2.0, 1.0, 0.3, 1.0);
    test_integration(q, "rect_fem slow", 0.005, 0.1, 1.0, 0.2, 0.01);
    test_integration(q, "rect_fem fast", 0.03, 3.0, 0.7, 0.8, 1.0);

    /* --- activation --- */
    CHECK(stance_muscle_params_init(p, "act", 1000, 0.1, 0.3, 0.0, 10, NULL, err, sizeof err) == 0);
    test_activation(p);

    /* --- the 70-muscle models: all compliant, and the 22 short tendons rigid --- */
    {
        static const char *const dirs[2] = { MODEL70, MODEL70 "_rigid22" };
        int v;
        for (v = 0; v < 2; v++) {
            stance_model *m = stance_model_load(dirs[v], err, sizeof err);
            int nrigid = 0, nbad = 0, nshort = 0;
            if (!m) {
                printf("(%s not loadable, skipped: %s)\n", dirs[v], err);
                continue;
            }
            printf("%s muscles\n", dirs[v]);
            CHECK(m->nmtu == 70);
            for (i = 0; i < m->nmtu; i++) {
                double fib, ten;
                if (stance_muscle_params_build(m, i, p, err, sizeof err)) {
                    printf("  %s\n", err);
                    nbad++;
                    continue;
                }
                nrigid += p->rigid;
                nshort += p->lts < p->lopt;
                if (p->rigid != (m->mtu_tendon[i] == STANCE_TENDON_RIGID)) nbad++;
                if (p->rigid) {
                    if (p->lts >= p->lopt) nbad++;   /* rigid22: exactly the short ones */
                    continue;
                }
                lmt = p->lts * 1.02 + p->lopt * cos(p->alpha0);
                f = stance_muscle_equilibrium(p, lmt, 0.2, &lm, &o);
                static_balance(p, lmt, 0.2, lm, &fib, &ten);
                if (f || fabs(fib - ten) > 1e-8 * ten) nbad++;
            }
            printf("  %d muscles, %d rigid-tendon, %d with l_ts < l_opt\n", m->nmtu, nrigid, nshort);
            CHECK(nbad == 0);
            CHECK(nshort == 22);
            CHECK(nrigid == (v ? 22 : 0));
            stance_model_free(m);
        }
    }

    test_shared_curves();
    free(p);
    free(q);
    return check_report("test_muscle");
}
