/* Growth rate of the standing equilibrium (src/analysis/stability.c).
 *
 * The renormalisation engine against the exact rightmost root of scalar delay
 * equations x' = a x(t) + b x(t - tau) (found here by Newton's method on the
 * characteristic equation from a grid of complex starts: an independent computation),
 * real and complex, stable and unstable. The delay line's scaling against reads before
 * it. On the 70-muscle model: the rate against the growth of the difference of two
 * ordinary nonlinear runs (stance_run_simulate, tight tolerances, no renormalisation)
 * started a tiny velocity apart; independence of eps, the segment and the seed (the
 * homogeneity the method rests on); and the errors (not an equilibrium, a moving
 * floor). */
#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "stance/control/delay.h"
#include "stance/integrate/integrator.h"
#include "stance/sim/world.h"
#include "stance/analysis/stability.h"

/* the study's model (the 22 short tendons rigid): the balanced u_ff files hold its posture */
#define MODEL70 "params/model/gait2392_70_rigid22"

/* ------------------------------------------------------------ scalar DDE */

typedef struct {
    double a, b, tau, t, x;
    stance_delay *d;
    stance_integrator *it;
} dde;

static int dde_f(void *ctx, double t, const double *y, double *dydt)
{
    dde *p = ctx;
    double past;
    if (stance_delay_lookup(p->d, t, p->tau, y, &past) != STANCE_DELAY_OK) return -1;
    dydt[0] = p->a * y[0] + p->b * past;
    return 0;
}

static int dde_push(void *ctx, double t, const double *y)
{
    dde *p = ctx;
    return stance_delay_push(p->d, t, y) == STANCE_DELAY_OK ? 0 : 1;
}

static int dde_advance(void *ctx, double t_end)
{
    dde *p = ctx;
    return stance_integrate(p->it, &p->t, &p->x, t_end) == STANCE_INT_OK ? 0 : 5;
}

/* the state of a DDE is its history: measure x now and one delay ago */
static double dde_norm(void *ctx)
{
    dde *p = ctx;
    double past = 0.0;
    stance_delay_read(p->d, p->t - p->tau, &past);
    return sqrt(p->x * p->x + past * past);
}

static void dde_scale(void *ctx, double s)
{
    dde *p = ctx;
    double zero = 0.0;
    p->x *= s;
    stance_delay_scale(p->d, &zero, s);
    stance_integrator_reset(p->it);
}

/* rightmost root of lambda = a + b exp(-lambda tau), by Newton from a grid of starts */
static double complex rightmost_root(double a, double b, double tau)
{
    double complex best = -1e300;
    int i, j, k;
    for (i = 0; i <= 40; i++)
        for (j = 0; j <= 40; j++) {
            double complex l = (-4.0 + 0.2 * i) / tau + I * (0.5 * j) / tau;
            for (k = 0; k < 100; k++) {
                double complex e = cexp(-l * tau), df, f;
                f = l - a - b * e;
                df = 1.0 + b * tau * e;
                if (cabs(df) < 1e-14) break;
                l -= f / df;
                if (cabs(f) < 1e-14) break;
            }
            if (cabs(l - a - b * cexp(-l * tau)) < 1e-11 && creal(l) > creal(best)) best = l;
        }
    return best;
}

/* duration: long against the leading mode's period, which the phase of the end points
 * otherwise biases (the rate telescopes to log |z(T)| / |z(T0)| over the window) */
static void test_engine_case(double a, double b, double tau, double duration, double tol)
{
    dde p;
    stance_growth_opts o;
    stance_growth *g = malloc(sizeof *g);
    double complex root = rightmost_root(a, b, tau);
    double x0 = 1e-3;
    int rc;
    memset(&p, 0, sizeof p);
    p.a = a;
    p.b = b;
    p.tau = tau;
    p.it = stance_integrator_create(1);
    p.d = stance_delay_create(1, stance_delay_capacity(tau, 1e-5), tau);
    CHECK(g && p.it && p.d);
    if (!g || !p.it || !p.d) return;
    p.it->method = STANCE_INT_DOPRI5;
    p.it->adaptive = 1;
    p.it->f = dde_f;
    p.it->post_step = dde_push;
    p.it->ctx = &p;
    p.it->hmax = tau;
    p.it->rtol = 1e-9;
    p.it->atol = 1e-14;
    stance_growth_defaults(&o);
    o.eps = x0;
    o.segment = 0.5 * tau;
    o.duration = duration;
    o.transient = 0.2 * duration;
    /* history x = x0 before t = 0: a deviation of size about eps */
    stance_delay_push(p.d, 0.0, &x0);
    p.x = x0;
    rc = stance_growth_rate(&(stance_growth_ops){ dde_advance, dde_norm, dde_scale }, &p, &o, g);
    CHECK(rc == 0);
    CHECK_NEAR(g->rate, creal(root), tol);
    CHECK_NEAR(g->rate_first, g->rate_second, 3.0 * tol);
    stance_integrator_free(p.it);
    stance_delay_free(p.d);
    free(g);
}

static void test_engine(void)
{
    /* no delay: x' = -x, rate -1 exactly */
    test_engine_case(-1.0, 0.0, 1.0, 40.0, 1e-6);
    /* b tau = -0.2 (> -1/e): a real, stable leading root (-0.259) */
    test_engine_case(0.0, -0.2, 1.0, 40.0, 1e-3);
    /* b tau = -1.2: complex pair, stable (Re < 0, beyond -1/e, below pi/2) */
    test_engine_case(0.0, -1.2, 1.0, 40.0, 0.01);
    /* b tau = -2 (> pi/2): complex pair, unstable */
    test_engine_case(0.0, -2.0, 1.0, 40.0, 0.01);
    /* an unstable a held by delayed feedback at the paper's delays: a slow, strongly
     * damped pair (-9.28 +- 2.85i) */
    test_engine_case(3.0, -6.0, 0.08, 40.0, 0.05);
    /* positive delayed feedback: a real unstable root */
    test_engine_case(-1.0, 2.0, 0.5, 20.0, 1e-3);
}

static void test_bad_options(void)
{
    stance_growth_opts o;
    stance_growth *g = malloc(sizeof *g);
    dde p;
    memset(&p, 0, sizeof p);
    if (!g) { CHECK(!"alloc"); return; }
    stance_growth_defaults(&o);
    o.eps = 0.0;
    CHECK(stance_growth_rate(&(stance_growth_ops){ dde_advance, dde_norm, dde_scale }, &p, &o, g) == -1);
    stance_growth_defaults(&o);
    o.transient = o.duration;
    CHECK(stance_growth_rate(&(stance_growth_ops){ dde_advance, dde_norm, dde_scale }, &p, &o, g) == -1);
    stance_growth_defaults(&o);
    o.segment = o.duration / (STANCE_GROWTH_MAX_SEG + 10);
    CHECK(stance_growth_rate(&(stance_growth_ops){ dde_advance, dde_norm, dde_scale }, &p, &o, g) == -1);
    free(g);
}

/* scaling the stored history scales every read about the reference */
static void test_delay_scale(void)
{
    stance_delay *d = stance_delay_create(2, 64, 0.05);
    double ref[2] = { 0.3, -1.0 }, v[2], before[2], after[2];
    int k;
    CHECK(d != NULL);
    if (!d) return;
    for (k = 0; k < 40; k++) {
        double t = 0.001 * k * (1.0 + 0.3 * sin(k));
        v[0] = sin(30 * t);
        v[1] = 2.0 + t * t;
        stance_delay_push(d, t, v);
    }
    for (k = 0; k < 20; k++) {
        double tq = -0.01 + 0.003 * k;
        stance_delay_read(d, tq, before);
        stance_delay_scale(d, ref, 0.25);
        stance_delay_read(d, tq, after);
        CHECK_NEAR(after[0], ref[0] + 0.25 * (before[0] - ref[0]), 1e-14);
        CHECK_NEAR(after[1], ref[1] + 0.25 * (before[1] - ref[1]), 1e-14);
        stance_delay_scale(d, ref, 4.0);
    }
    stance_delay_free(d);
}

/* ------------------------------------------------------------ the body */

typedef struct {
    int nq;
    double t[64], q[64][STANCE_MAX_COORD];
    int nrow;
} trace;

static int trace_row(void *ctx, const stance_run *r)
{
    trace *tr = ctx;
    int k;
    if (tr->nrow >= 64) return 1;
    tr->t[tr->nrow] = r->t;
    for (k = 0; k < tr->nq; k++) tr->q[tr->nrow][k] = r->y[k];
    tr->nrow++;
    return 0;
}

static stance_sim *knee_limit_sim(const stance_world *w, double gain_scale, double delay,
                                  int perturbed, double rtol, double atol, double duration)
{
    stance_controller c;
    stance_sim_settings st;
    char err[STANCE_ERR_MAX];
    stance_sim *s;
    int g;
    if (stance_controller_load("params/study/knee_limit/template_uniform_k3.txt", w->m, &c,
                               err, sizeof err)) {
        CHECK_MSG(0, "%s", err);
        return NULL;
    }
    for (g = 0; g < STANCE_NGROUP; g++) {
        c.kp[g] *= gain_scale;
        c.kd[g] *= gain_scale;
    }
    c.tau_fb = c.tau_trans = delay;
    stance_sim_settings_default(&st);
    st.perturbed = perturbed;
    st.direction_deg = 270.0;
    st.rtol = rtol;
    st.atol = atol;
    st.duration = duration;
    s = stance_world_sim(w, &c, &st, err, sizeof err);
    CHECK_MSG(s != NULL, "%s", err);
    return s;
}

/* log growth per second of the difference of two ordinary runs between t1 and t2 */
static double twin_rate(const stance_world *w, double gain_scale, double delay,
                        const stance_stability *an, double t1, double t2)
{
    stance_sim *s = knee_limit_sim(w, gain_scale, delay, 0, 1e-10, 1e-13, t2);
    stance_run *r = s ? stance_run_create(s) : NULL;
    trace *A = calloc(2, sizeof *A), *B = A ? A + 1 : NULL;
    stance_result res;
    double n1 = 0.0, n2 = 0.0, rate = NAN;
    int k, i1, i2, nq;
    if (!s || !r || !A) { CHECK(!"alloc"); goto out; }
    nq = w->m->nq;
    s->output_dt = (t2 - t1) / 8.0;
    A->nq = B->nq = nq;
    r->record = trace_row;
    r->record_ctx = A;
    stance_run_reset(r);
    CHECK(stance_run_simulate(r, &res) == 0);
    r->record_ctx = B;
    stance_run_reset(r);
    for (k = 0; k < an->nmeasured; k++)   /* a velocity kick of 1e-9 rad/s, all joints */
        r->y[nq + an->measured[k]] += 1e-9 * (k % 2 ? 1.0 : -0.7);
    CHECK(stance_run_simulate(r, &res) == 0);
    CHECK(A->nrow == B->nrow && A->nrow >= 9);
    i1 = (int)floor(t1 / s->output_dt + 0.5);
    i2 = (int)floor(t2 / s->output_dt + 0.5);
    if (A->nrow != B->nrow || i2 >= A->nrow) goto out;
    for (k = 0; k < an->nmeasured; k++) {
        int d = an->measured[k];
        double e1 = B->q[i1][d] - A->q[i1][d], e2 = B->q[i2][d] - A->q[i2][d];
        n1 += e1 * e1;
        n2 += e2 * e2;
    }
    rate = 0.5 * log(n2 / n1) / (A->t[i2] - A->t[i1]);
out:
    free(A);
    stance_run_free(r);
    free(s);
    return rate;
}

static int analyze(const stance_world *w, double gain_scale, double delay, double eps,
                   double segment, unsigned long seed, stance_stability *an)
{
    stance_sim *s = knee_limit_sim(w, gain_scale, delay, 0, 1e-4, 1e-5, 5.0);
    stance_run *r = s ? stance_run_create(s) : NULL;
    stance_growth_opts o;
    char err[STANCE_ERR_MAX];
    int rc = -1;
    if (s && r) {
        stance_growth_defaults(&o);
        o.eps = eps;
        o.segment = segment;
        rc = stance_stability_analyze(r, &o, seed, 1e-3, an, err, sizeof err);
        CHECK_MSG(rc == 0, "%s", err);
    }
    stance_run_free(r);
    free(s);
    return rc;
}

static void test_body(void)
{
    char err[STANCE_ERR_MAX];
    stance_world *w = stance_world_load(MODEL70, "params/limits/demers2017.txt", "params/contact",
                                        "params/posture/knee_limit.txt", err, sizeof err);
    stance_stability *an = malloc(4 * sizeof *an);
    double twin;
    int k, pelvis_measured = 0;
    CHECK_MSG(w != NULL, "%s", err);
    if (!w || !an) { free(an); stance_world_free(w); return; }

    /* zero gains: the knee buckles (a fast real mode); the rate matches the growth of
     * two ordinary runs' difference over [0.4, 1.0] s */
    if (analyze(w, 0.0, 0.0, 1e-6, 0.1, 1, &an[0]) == 0) {
        CHECK(an[0].g.rate > 5.0);
        CHECK(an[0].residual < 1e-4);
        CHECK_NEAR(an[0].g.rate_first, an[0].g.rate_second, 0.1);
        twin = twin_rate(w, 0.0, 0.0, &an[0], 0.4, 1.0);
        CHECK_REL(twin, an[0].g.rate, 0.05);
        /* the neutral motions (slide x, z, turn about y) are not measured: 3 of 21 */
        CHECK(an[0].nmeasured == w->m->nq - 3);
        for (k = 0; k < an[0].nmeasured; k++)
            if (w->m->coord_joint[w->m->dof_coord[an[0].measured[k]]] ==
                w->m->coord_joint[w->m->dof_coord[0]]) pelvis_measured++;
        CHECK(pelvis_measured == 3);
        /* homogeneity: the same rate for eps 1e-5 and 1e-7, another segment, seed */
        if (analyze(w, 0.0, 0.0, 1e-5, 0.1, 1, &an[1]) == 0)
            CHECK_NEAR(an[1].g.rate, an[0].g.rate, 1e-3);
        if (analyze(w, 0.0, 0.0, 1e-7, 0.2, 1, &an[1]) == 0)
            CHECK_NEAR(an[1].g.rate, an[0].g.rate, 0.02);
        if (analyze(w, 0.0, 0.0, 1e-6, 0.1, 2, &an[1]) == 0)
            CHECK_NEAR(an[1].g.rate, an[0].g.rate, 0.05);
    }

    /* kp 3, kd 0.3 at 40 + 40 ms: the delayed loop, checked the same way */
    if (analyze(w, 1.0, 0.04, 1e-6, 0.1, 1, &an[2]) == 0) {
        CHECK(an[2].g.rate > 0.5 && an[2].g.rate < an[0].g.rate);
        twin = twin_rate(w, 1.0, 0.04, &an[2], 1.0, 2.5);
        CHECK_REL(twin, an[2].g.rate, 0.1);
    }
    /* the same gains at zero delay are less unstable than at 40 + 40 ms */
    if (analyze(w, 3.0, 0.0, 1e-6, 0.1, 1, &an[3]) == 0 &&
        analyze(w, 3.0, 0.04, 1e-6, 0.1, 1, &an[1]) == 0)
        CHECK(an[1].g.rate > an[3].g.rate + 1.0);
    free(an);
    stance_world_free(w);
}

static void test_errors(void)
{
    char err[STANCE_ERR_MAX];
    stance_world *w = stance_world_load(MODEL70, "params/limits/demers2017.txt", "params/contact",
                                        "params/posture/knee_limit.txt", err, sizeof err);
    stance_stability *an = malloc(sizeof *an);
    stance_growth_opts o;
    stance_sim *s;
    stance_run *r;
    if (!w || !an) { CHECK(!"load"); free(an); stance_world_free(w); return; }
    stance_growth_defaults(&o);
    /* a moving floor */
    s = knee_limit_sim(w, 1.0, 0.04, 1, 1e-4, 1e-5, 5.0);
    r = s ? stance_run_create(s) : NULL;
    if (r) {
        err[0] = 0;
        CHECK(stance_stability_analyze(r, &o, 1, 1e-3, an, err, sizeof err) == -1);
        CHECK(strstr(err, "stands still") != NULL);
    }
    stance_run_free(r);
    free(s);
    /* not an equilibrium: the Eq 7 u_ff of the knee-limit study */
    s = knee_limit_sim(w, 1.0, 0.04, 0, 1e-4, 1e-5, 5.0);
    r = s ? stance_run_create(s) : NULL;
    if (r && stance_uff_load("params/study/knee_limit/uff/uff_p3.00_d3.00.txt", w->m,
                             s->ctl.uff, err, sizeof err) == 0) {
        err[0] = 0;
        CHECK(stance_stability_analyze(r, &o, 1, 1e-3, an, err, sizeof err) == -1);
        CHECK_MSG(strstr(err, "not an equilibrium") != NULL, "%s", err);
        /* and bad options */
        stance_uff_load("params/study/knee_limit/uff/uff_balanced_n2.01.txt", w->m, s->ctl.uff,
                        err, sizeof err);
        o.transient = 10.0;
        CHECK(stance_stability_analyze(r, &o, 1, 1e-3, an, err, sizeof err) == -1);
        CHECK(strstr(err, "bad options") != NULL);
    }
    stance_run_free(r);
    free(s);
    free(an);
    stance_world_free(w);
}

int main(void)
{
    test_engine();
    test_bad_options();
    test_delay_scale();
    test_body();
    test_errors();
    return check_report("test_stability");
}
