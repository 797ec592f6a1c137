/* Tests of the delay lines: polynomial signals of degree <= 3 read back exactly (1e-12
 * relative) under random variable step sequences — at the delay horizon, anywhere in
 * the window, just after the newest sample's predecessor, at stored times (bit-exact),
 * at the newest time, before the first sample (the constant initial history) — with
 * 1, 2 and 3 samples; a degree-4 signal is NOT exact (small nonzero error); reads newer
 * than the newest sample are errors; wrap-around over 10^5 pushes without overflow at
 * the documented capacity; overflow detected when steps are shorter than planned;
 * save/restore gives bit-identical reads; zero delay through stance_delay_lookup; and
 * the contract with the integrator on the delay equation y'(t) = -y(t - 1). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "stance/control/delay.h"
#include "stance/integrate/integrator.h"

/* a small seeded generator, its state passed explicitly */
typedef struct { uint64_t s; } rng;

static double uniform(rng *r)
{
    r->s ^= r->s << 13;
    r->s ^= r->s >> 7;
    r->s ^= r->s << 17;
    return (double)(r->s >> 11) * (1.0 / 9007199254740992.0);
}

/* step length log-uniform in [lo, hi] */
static double random_step(rng *r, double lo, double hi)
{
    return lo * exp(log(hi / lo) * uniform(r));
}

/* the next step of a random walk like an error-controlled integrator's: a factor
 * between 1/5 and 5 of the last one, kept within [lo, hi] */
static double walk_step(rng *r, double h, double lo, double hi)
{
    h *= random_step(r, 0.2, 5.0);
    return h < lo ? lo : h > hi ? hi : h;
}

#define NSIG 5
/* signals 0..3: degree 0..3; signal 4: degree 4 */
static void signals(double t, double v[NSIG])
{
    v[0] = 2.5;
    v[1] = -0.7 + 1.3 * t;
    v[2] = 0.4 - 0.9 * t + 0.6 * t * t;
    v[3] = 0.3 - 1.1 * t + 0.7 * t * t - 0.05 * t * t * t;
    v[4] = 1.0 + t * t * t * t - 0.5 * t;
}

/* largest error of signals 0..3, relative to max(1, |exact|) */
static double cubic_err(double t, const double got[NSIG])
{
    double ex[NSIG], e = 0.0;
    int i;
    signals(t, ex);
    for (i = 0; i < 4; i++) {
        double s = fabs(ex[i]) > 1.0 ? fabs(ex[i]) : 1.0, r = fabs(got[i] - ex[i]) / s;
        if (!(r <= e)) e = r;
    }
    return e;
}

static void test_few_samples(void)
{
    stance_delay *d = stance_delay_create(NSIG, 16, 0.1);
    double v[NSIG], out[NSIG], t;
    CHECK(d != NULL);
    if (!d) return;
    CHECK(stance_delay_read(d, 0.0, out) == STANCE_DELAY_ERR_EMPTY);
    signals(0.0, v);
    CHECK(stance_delay_push(d, 0.0, v) == STANCE_DELAY_OK);
    /* one sample: that sample everywhere up to it */
    CHECK(stance_delay_read(d, 0.0, out) == STANCE_DELAY_OK);
    CHECK(memcmp(out, v, sizeof v) == 0);
    CHECK(stance_delay_read(d, -3.0, out) == STANCE_DELAY_OK);
    CHECK(memcmp(out, v, sizeof v) == 0);
    /* two samples: lines exact */
    signals(0.03, v);
    CHECK(stance_delay_push(d, 0.03, v) == STANCE_DELAY_OK);
    for (t = 0.0; t <= 0.03; t += 0.0037) {
        double ex[NSIG];
        signals(t, ex);
        stance_delay_read(d, t, out);
        CHECK_NEAR(out[0], ex[0], 1e-14);
        CHECK_NEAR(out[1], ex[1], 1e-14);
    }
    /* three: parabolas exact */
    signals(0.05, v);
    CHECK(stance_delay_push(d, 0.05, v) == STANCE_DELAY_OK);
    for (t = 0.0; t <= 0.05; t += 0.0041) {
        double ex[NSIG];
        signals(t, ex);
        stance_delay_read(d, t, out);
        CHECK_NEAR(out[2], ex[2], 1e-14);
    }
    /* the same time again, or an older one: refused, not stored */
    CHECK(stance_delay_push(d, 0.05, v) == STANCE_DELAY_ERR_ORDER);
    CHECK(stance_delay_push(d, 0.01, v) == STANCE_DELAY_ERR_ORDER);
    CHECK(d->count == 3);
    stance_delay_free(d);
}

/* random steps of lengths from 1e-5 to 1e-2 (changing by up to a factor 5 from one
 * step to the next); every kind of read after every push */
static void test_cubic_exact_random_steps(void)
{
    const double tau = 0.04, hlo = 1e-5, hhi = 0.01;
    int cap = stance_delay_capacity(tau, hlo), k, i, bad_status = 0, bitexact = 1;
    stance_delay *d = stance_delay_create(NSIG, cap, tau);
    double t = 0.0, v[NSIG], v0[NSIG], out[NSIG], tprev = 0.0, h = 1e-3, hseen_lo = 1, hseen_hi = 0;
    double e_horizon = 0, e_window = 0, e_pred = 0, e_newest = 0;
    rng r = { 0x9e3779b97f4a7c15ULL };
    CHECK(d != NULL);
    if (!d) return;
    signals(0.0, v0);
    stance_delay_push(d, 0.0, v0);
    for (k = 0; k < 20000; k++) {
        double tq, e;
        h = walk_step(&r, h, hlo, hhi);
        if (h < hseen_lo) hseen_lo = h;
        if (h > hseen_hi) hseen_hi = h;
        tprev = t;
        t += h;
        signals(t, v);
        if (stance_delay_push(d, t, v) != STANCE_DELAY_OK) bad_status++;
        /* at the delay horizon (before t = tau: the initial values) */
        tq = t - tau;
        if (stance_delay_read(d, tq, out) != STANCE_DELAY_OK) bad_status++;
        if (tq < 0.0) {
            for (i = 0; i < NSIG; i++) if (out[i] != v0[i]) bitexact = 0;
            e = 0.0;
        } else {
            e = cubic_err(tq, out);
        }
        if (e > e_horizon && d->count >= 4) e_horizon = e;
        /* anywhere in the window */
        tq = t - tau * uniform(&r);
        if (tq >= 0.0) {
            if (stance_delay_read(d, tq, out) != STANCE_DELAY_OK) bad_status++;
            e = cubic_err(tq, out);
            if (e > e_window && d->count >= 4) e_window = e;
        }
        /* just after the newest sample's predecessor (the last interval) */
        tq = tprev + 1e-3 * (t - tprev);
        if (stance_delay_read(d, tq, out) != STANCE_DELAY_OK) bad_status++;
        e = cubic_err(tq, out);
        if (e > e_pred && d->count >= 4) e_pred = e;   /* fewer: lower degree only */
        /* at the newest and at the predecessor: the stored values, bit for bit */
        if (stance_delay_read(d, t, out) != STANCE_DELAY_OK) bad_status++;
        for (i = 0; i < NSIG; i++) if (out[i] != v[i]) bitexact = 0;
        e = cubic_err(t, out);
        if (e > e_newest) e_newest = e;
        if (stance_delay_read(d, tprev, out) != STANCE_DELAY_OK) bad_status++;
        {
            double ex[NSIG];
            signals(tprev, ex);
            for (i = 0; i < NSIG; i++) if (out[i] != ex[i]) bitexact = 0;
        }
        /* before the first sample: the initial values (until the first is dropped) */
        if (d->dropped == 0) {
            if (stance_delay_read(d, -0.5 * tau, out) != STANCE_DELAY_OK) bad_status++;
            for (i = 0; i < NSIG; i++) if (out[i] != v0[i]) bitexact = 0;
        } else if (stance_delay_read(d, -0.5 * tau, out) != STANCE_DELAY_ERR_OLD) {
            bad_status++;
        }
    }
    CHECK(bad_status == 0);
    CHECK_MSG(bitexact, "stored times / initial history not returned bit-exactly");
    CHECK_MSG(e_horizon <= 1e-12, "horizon %.3g", e_horizon);
    CHECK_MSG(e_window <= 1e-12, "window %.3g", e_window);
    CHECK_MSG(e_pred <= 1e-12, "after predecessor %.3g", e_pred);
    CHECK_MSG(e_newest <= 1e-12, "newest %.3g", e_newest);
    CHECK(d->dropped > 0);   /* it did wrap around */
    CHECK(hseen_lo < 2 * hlo && hseen_hi > 0.5 * hhi);
    printf("cubic reads, 20000 random steps in [%.2g, %.2g]: max rel error %.2g (horizon), "
           "%.2g (window), %.2g (last interval), %.2g (newest)\n",
           hseen_lo, hseen_hi, e_horizon, e_window, e_pred, e_newest);
    stance_delay_free(d);
}

/* a degree-4 signal is not reproduced: the error is nonzero, of the size of the cubic
 * interpolation error, while the cubic in the same buffer is exact */
static void test_quartic_not_exact(void)
{
    stance_delay *d = stance_delay_create(NSIG, 64, 1.0);
    double t = 0.0, v[NSIG], out[NSIG], e4 = 0.0, e3 = 0.0, tq;
    rng r = { 12345 };
    CHECK(d != NULL);
    if (!d) return;
    signals(0.0, v);
    stance_delay_push(d, 0.0, v);
    while (t < 2.0) {
        t += random_step(&r, 0.05, 0.2);
        signals(t, v);
        stance_delay_push(d, t, v);
    }
    for (tq = 0.0; tq <= t; tq += 0.0123) {
        double ex[NSIG], e;
        stance_delay_read(d, tq, out);
        signals(tq, ex);
        e = fabs(out[4] - ex[4]);
        if (e > e4) e4 = e;
        e = cubic_err(tq, out);
        if (e > e3) e3 = e;
    }
    CHECK_MSG(e4 > 1e-9 && e4 < 1e-2, "quartic error %.3g", e4);
    CHECK_MSG(e3 <= 1e-12, "cubic error %.3g", e3);
    printf("degree 4, steps 0.05-0.2: interpolation error %.2g (degree <= 3: %.2g)\n", e4, e3);
    stance_delay_free(d);
}

/* the price of abrupt step changes: 3 steps of 1e-5 next to one of 1e-2 (a factor
 * 1000) amplify rounding to about eps 1000^2; documented in delay.h */
static void test_conditioning(void)
{
    const double tn[4] = { 5.0, 5.00001, 5.00002, 5.01002 };
    stance_delay *d = stance_delay_create(NSIG, 8, 1.0);
    double v[NSIG], out[NSIG], e = 0.0;
    int k;
    CHECK(d != NULL);
    if (!d) return;
    for (k = 0; k < 4; k++) {
        signals(tn[k], v);
        stance_delay_push(d, tn[k], v);
    }
    for (k = 0; k <= 1000; k++) {
        double tq = tn[0] + (tn[3] - tn[0]) * k / 1000.0, ek;
        stance_delay_read(d, tq, out);
        ek = cubic_err(tq, out);
        if (ek > e) e = ek;
    }
    CHECK_MSG(e < 1e-8, "step ratio 1000: %.3g", e);
    printf("step ratio 1000 in the stencil: max rel error %.2g\n", e);
    stance_delay_free(d);
}

static void test_future_is_error(void)
{
    stance_delay *d = stance_delay_create(NSIG, 16, 0.04);
    double v[NSIG], out[NSIG], t;
    int k;
    CHECK(d != NULL);
    if (!d) return;
    for (k = 0; k <= 5; k++) {
        t = 0.01 * k;
        signals(t, v);
        stance_delay_push(d, t, v);
    }
    t = 0.05;
    CHECK(stance_delay_newest(d) == t);
    CHECK(stance_delay_read(d, t + 1e-6, out) == STANCE_DELAY_ERR_FUTURE);
    CHECK(memcmp(out, v, sizeof v) == 0);   /* the newest values, not an extrapolation */
    /* rounding of t + h - tau is not an error */
    CHECK(stance_delay_read(d, nextafter(t, 1.0), out) == STANCE_DELAY_OK);
    CHECK(memcmp(out, v, sizeof v) == 0);
    CHECK(stance_delay_read(d, NAN, out) != STANCE_DELAY_OK);
    stance_delay_free(d);
}

/* 10^5 pushes at the documented capacity: no overflow, reads at the horizon exact */
static void test_long_run_wraparound(void)
{
    const double tau = 0.04, hlo = 2e-4;
    int cap = stance_delay_capacity(tau, hlo), k, status_bad = 0, maxcount = 0;
    stance_delay *d = stance_delay_create(NSIG, cap, tau);
    double t = 0.0, v[NSIG], out[NSIG], emax = 0.0;
    rng r = { 777 };
    CHECK(d != NULL);
    if (!d) return;
    signals(0.0, v);
    stance_delay_push(d, 0.0, v);
    for (k = 0; k < 100000; k++) {
        /* every step at least hlo; runs at exactly hlo (the worst case) */
        t += (k / 1000) % 2 ? hlo : random_step(&r, hlo, 5 * hlo);
        signals(t, v);
        if (stance_delay_push(d, t, v) != STANCE_DELAY_OK) status_bad++;
        if (d->count > maxcount) maxcount = d->count;
        if (k % 7 == 0 || (k / 1000) % 2) {
            double tq = t - tau, e;
            if (stance_delay_read(d, tq, out) != STANCE_DELAY_OK) status_bad++;
            if (tq >= 0.0) {
                e = cubic_err(tq, out);
                if (e > emax) emax = e;
            }
        }
    }
    CHECK(status_bad == 0);
    CHECK(d->noverflow == 0);
    CHECK(maxcount == cap);
    CHECK(d->dropped == 100001 - cap);
    CHECK_MSG(emax <= 1e-12, "max rel error %.3g at t up to %.1f", emax, t);
    printf("10^5 pushes to t = %.2f, capacity %d: max rel error at t - tau %.2g\n", t, cap, emax);
    stance_delay_free(d);
}

/* steps shorter than the capacity was planned for: overflow reported, and the lost
 * part of the window is an error to read, not a wrong value */
static void test_overflow(void)
{
    const double tau = 0.04, h = 1e-3;
    int cap = stance_delay_capacity(tau, h), k, nover = 0;
    stance_delay *d = stance_delay_create(NSIG, cap, tau);
    double t = 0.0, v[NSIG], out[NSIG];
    CHECK(d != NULL);
    if (!d) return;
    signals(0.0, v);
    stance_delay_push(d, 0.0, v);
    /* first at the planned step: fine */
    for (k = 0; k < 200; k++) {
        t += h;
        signals(t, v);
        if (stance_delay_push(d, t, v) != STANCE_DELAY_OK) nover++;
    }
    CHECK(nover == 0);
    /* then a third of it */
    for (k = 0; k < 200; k++) {
        t += h / 3;
        signals(t, v);
        if (stance_delay_push(d, t, v) == STANCE_DELAY_ERR_OVERFLOW) nover++;
    }
    CHECK(nover > 0);
    CHECK(d->noverflow == nover);
    CHECK(stance_delay_read(d, t - tau, out) == STANCE_DELAY_ERR_OLD);
    /* the recent part is still right */
    CHECK(stance_delay_read(d, t - 0.25 * tau, out) == STANCE_DELAY_OK);
    CHECK(cubic_err(t - 0.25 * tau, out) <= 1e-12);
    stance_delay_free(d);

    /* the boundary, 5 slots, unit steps: after pushing t = 5 a read at 5 - tau needs the
     * samples from the one before the interval holding 5 - tau: with tau = 3 (interval
     * [2,3]) samples 1..5, so t = 0 may go; with tau = 3.5 (interval [1,2]) it may not */
    {
        static const double taus[2] = { 3.0, 3.5 };
        int w;
        for (w = 0; w < 2; w++) {
            stance_delay *e = stance_delay_create(NSIG, 5, taus[w]);
            int rc = STANCE_DELAY_OK;
            if (!e) return;
            for (k = 0; k <= 5; k++) {
                signals(k, v);
                rc = stance_delay_push(e, k, v);
            }
            CHECK(rc == (w == 0 ? STANCE_DELAY_OK : STANCE_DELAY_ERR_OVERFLOW));
            CHECK(e->noverflow == w);
            stance_delay_free(e);
        }
    }
}

static void test_save_restore(void)
{
    const double tau = 0.04;
    int cap = stance_delay_capacity(tau, 1e-3), k, same = 1;
    stance_delay *a = stance_delay_create(NSIG, cap, tau), *b = stance_delay_create(NSIG, cap, tau);
    stance_delay *c = stance_delay_create(NSIG, cap + 1, tau);
    double t = 0.0, v[NSIG], oa[NSIG], ob[NSIG], *st;
    size_t len;
    rng r = { 4242 };
    CHECK(a && b && c);
    if (!a || !b || !c) return;
    len = stance_delay_state_len(a);
    CHECK(len == stance_delay_state_len(b));
    st = malloc(len * sizeof *st);
    signals(0.0, v);
    stance_delay_push(a, 0.0, v);
    for (k = 0; k < 777; k++) {            /* wraps several times: head is not 0 */
        t += random_step(&r, 1e-3, 4e-3);
        signals(t, v);
        stance_delay_push(a, t, v);
    }
    CHECK(a->head != 0);
    stance_delay_save(a, st);
    CHECK(stance_delay_restore(b, st) == STANCE_DELAY_OK);
    CHECK(stance_delay_restore(c, st) == STANCE_DELAY_ERR_ARG);
    CHECK(b->count == a->count && b->dropped == a->dropped);
    /* identical reads, then identical after identical pushes to both */
    for (k = 0; k < 2000; k++) {
        double tq = t - 1.2 * tau * uniform(&r);
        int ra = stance_delay_read(a, tq, oa), rb = stance_delay_read(b, tq, ob);
        if (ra != rb || memcmp(oa, ob, sizeof oa) != 0) same = 0;
        if (k % 10 == 0) {
            t += random_step(&r, 1e-3, 4e-3);
            signals(t, v);
            stance_delay_push(a, t, v);
            stance_delay_push(b, t, v);
        }
    }
    CHECK_MSG(same, "reads differ after restore");
    /* a save of the restored buffer equals a save of the original */
    {
        double *s2 = malloc(len * sizeof *s2);
        stance_delay_save(a, st);
        stance_delay_save(b, s2);
        CHECK(memcmp(st, s2, len * sizeof *st) == 0);
        free(s2);
    }
    free(st);
    stance_delay_free(a);
    stance_delay_free(b);
    stance_delay_free(c);
}

static void test_zero_delay_lookup(void)
{
    stance_delay *d = stance_delay_create(NSIG, 8, 0.0);
    double v[NSIG], cur[NSIG], out[NSIG], rd[NSIG];
    int k;
    CHECK(d != NULL);
    if (!d) return;
    for (k = 0; k < 20; k++) {
        signals(0.01 * k, v);
        CHECK(stance_delay_push(d, 0.01 * k, v) == STANCE_DELAY_OK);   /* tau 0: ring of 4+ */
    }
    /* delay 0: the caller's current values, whatever the buffer holds */
    signals(0.1234, cur);
    CHECK(stance_delay_lookup(d, 0.1234, 0.0, cur, out) == STANCE_DELAY_OK);
    CHECK(memcmp(out, cur, sizeof cur) == 0);
    /* delay > 0: a read at t - delay */
    CHECK(stance_delay_lookup(d, 0.2, 0.03, cur, out) == STANCE_DELAY_OK);
    CHECK(stance_delay_read(d, 0.17, rd) == STANCE_DELAY_OK);
    CHECK(memcmp(out, rd, sizeof rd) == 0);
    CHECK(stance_delay_lookup(d, 0.2, -0.01, cur, out) == STANCE_DELAY_ERR_ARG);
    stance_delay_free(d);
}

/* ---- the contract with the integrator -------------------------------------------- */

typedef struct {
    stance_delay *d;
    double tau;
    int smooth;          /* 1: y' = p'(t) - p(t - tau) + y(t - tau), solution y = p */
    int read_errors;
} dde;

static double poly3(double t, double *d1)
{
    if (d1) *d1 = -1.1 + 1.4 * t - 0.15 * t * t;
    return 0.3 - 1.1 * t + 0.7 * t * t - 0.05 * t * t * t;
}

static int dde_f(void *ctx, double t, const double *y, double *dydt)
{
    dde *p = ctx;
    double past, d1;
    int rc = stance_delay_lookup(p->d, t, p->tau, y, &past);
    if (rc != STANCE_DELAY_OK) { p->read_errors++; return -1; }
    if (p->smooth) {
        poly3(t, &d1);
        dydt[0] = d1 - poly3(t - p->tau, NULL) + past;
    } else {
        dydt[0] = -past;
    }
    return 0;
}

static int dde_push(void *ctx, double t, const double *y)
{
    dde *p = ctx;
    return stance_delay_push(p->d, t, y) == STANCE_DELAY_OK ? 0 : 1;
}

static double dde_stop(void *ctx, double t)
{
    /* land on the multiples of the delay, where the solution has kinks */
    dde *p = ctx;
    return (floor(t / p->tau + 1e-9) + 1.0) * p->tau;
}

/* A smooth history (samples of the cubic p before t = 0) and an equation whose
 * solution is p: every stage reads the buffer at t_stage - tau, between samples and
 * up to the newest, and the result is exact to rounding. */
static void test_contract_smooth(int method, int adaptive)
{
    stance_integrator *it = stance_integrator_create(1);
    dde p;
    double t, y, err;
    int rc, k;
    p.tau = 0.04;
    p.smooth = 1;
    p.read_errors = 0;
    p.d = stance_delay_create(1, stance_delay_capacity(p.tau, 1e-4), p.tau);
    CHECK(it && p.d);
    if (!it || !p.d) return;
    it->method = method;
    it->adaptive = adaptive;
    it->h = adaptive ? 0.0 : 0.01;
    it->f = dde_f;
    it->post_step = dde_push;
    it->ctx = &p;
    it->hmax = p.tau;                  /* the contract: h <= tau */
    it->rtol = it->atol = 1e-8;
    for (k = -10; k <= 0; k++) {       /* history samples at -0.05 .. 0 */
        t = 0.005 * k;
        y = poly3(t, NULL);
        stance_delay_push(p.d, t, &y);
    }
    t = 0.0;
    y = poly3(0.0, NULL);
    rc = stance_integrate(it, &t, &y, 2.0);
    err = fabs(y - poly3(2.0, NULL));
    CHECK(rc == STANCE_INT_OK);
    CHECK(p.read_errors == 0);
    CHECK_MSG(err < 1e-12, "%s: |y(2) - p(2)| = %.3g", stance_integrator_method_name(method), err);
    stance_delay_free(p.d);
    stance_integrator_free(it);
}

/* y'(t) = -y(t - 1), y = 1 for t <= 0 (the constant history of delay.h): known in
 * closed form piece by piece; the second-derivative kink at t = 1 limits the cubic
 * interpolation to O(h^3) near it. Then hmax > tau: caught by the buffer. */
static void test_contract_kinks(void)
{
    stance_integrator *it = stance_integrator_create(1);
    dde p;
    double t = 0.0, y = 1.0;
    int rc;
    p.tau = 1.0;
    p.smooth = 0;
    p.read_errors = 0;
    p.d = stance_delay_create(1, stance_delay_capacity(1.0, 1e-4), 1.0);
    CHECK(it && p.d);
    if (!it || !p.d) return;
    it->f = dde_f;
    it->post_step = dde_push;
    it->next_stop = dde_stop;
    it->ctx = &p;
    it->hmax = 0.05 * p.tau;
    it->rtol = it->atol = 1e-10;
    stance_delay_push(p.d, 0.0, &y);
    rc = stance_integrate(it, &t, &y, 1.0);
    CHECK(rc == STANCE_INT_OK);
    CHECK_NEAR(y, 0.0, 1e-14);          /* [0,1]: y = 1 - t from the constant history */
    rc = stance_integrate(it, &t, &y, 2.0);
    CHECK(rc == STANCE_INT_OK);
    CHECK_NEAR(y, -0.5, 1e-5);          /* [1,2]: y = 1 - t + (t-1)^2/2 */
    rc = stance_integrate(it, &t, &y, 3.0);
    CHECK(rc == STANCE_INT_OK);
    CHECK_NEAR(y, -1.0 / 6.0, 1e-5);    /* [2,3]: y = -1/2 - int_2^t (1 - (s-1) + (s-2)^2/2) ds */
    CHECK(p.read_errors == 0);

    /* breaking the contract (hmax > tau) is caught by the buffer, not extrapolated */
    stance_delay_clear(p.d);
    stance_integrator_reset(it);
    it->hmax = 4.0;
    it->h = 1.5;
    it->next_stop = NULL;
    t = 0.0;
    y = 1.0;
    stance_delay_push(p.d, 0.0, &y);
    rc = stance_integrate(it, &t, &y, 5.0);
    CHECK(rc == STANCE_INT_FAIL_F);
    CHECK(p.read_errors > 0);
    CHECK(isfinite(it->t_fail) && it->t_fail > 1.0);
    CHECK(t == 0.0);
    stance_delay_free(p.d);
    stance_integrator_free(it);
}

int main(void)
{
    test_few_samples();
    test_cubic_exact_random_steps();
    test_quartic_not_exact();
    test_conditioning();
    test_future_is_error();
    test_long_run_wraparound();
    test_overflow();
    test_save_restore();
    test_zero_delay_lookup();
    test_contract_smooth(STANCE_INT_DOPRI5, 1);
    test_contract_smooth(STANCE_INT_MERSON, 1);
    test_contract_smooth(STANCE_INT_RK4, 0);
    test_contract_kinks();
    return check_report("test_delay");
}
