/* stance — growth rate of the standing equilibrium (include/stance/analysis/stability.h). */
#include "stance/base/clock.h"
#include "stance/base/error.h"
#include "stance/analysis/stability.h"
#include "stance/sim/stiff.h"

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* weight of a speed against a position in the size of z: 0.1 s (a deviation of
 * 1 rad/s counts like 0.1 rad), so that neither dominates at the frequencies of
 * standing (0.5–10 Hz) */
#define SPEED_WEIGHT 0.1
/* z's absolute tolerance relative to eps: a normal run's 1e-5 against states of
 * order 1e-1..1, i.e. the same relative accuracy */
#define ATOL_PER_EPS 1e-4

/* ------------------------------------------------------------ the engine */

void stance_growth_defaults(stance_growth_opts *o)
{
    o->eps = 1e-6;
    o->segment = 0.1;
    o->duration = 8.0;
    o->transient = 4.0;
}

int stance_growth_rate(const stance_growth_ops *ops, void *ctx, const stance_growth_opts *o,
                       stance_growth *g)
{
    int nseg, k, first = -1, nwin, half;
    double sum = 0.0, sum1 = 0.0, sum2 = 0.0;
    memset(g, 0, sizeof *g);
    if (!(o->eps > 0) || !(o->segment > 0) || !(o->duration >= o->segment) ||
        !(o->transient >= 0) || !(o->transient < o->duration))
        return -1;
    nseg = (int)floor(o->duration / o->segment + 0.5);
    if (nseg < 1 || nseg > STANCE_GROWTH_MAX_SEG) return -1;
    for (k = 0; k < nseg; k++) {
        double nrm;
        int rc = ops->advance(ctx, (k + 1) * o->segment);
        if (rc) return rc;
        nrm = ops->norm(ctx);
        if (!(nrm > 0) || !isfinite(nrm)) return -2;
        g->seg_rate[k] = log(nrm / o->eps) / o->segment;
        g->nseg = k + 1;
        ops->scale(ctx, o->eps / nrm);
        if (first < 0 && k * o->segment >= o->transient - 1e-9 * o->segment) first = k;
    }
    if (first < 0) first = nseg - 1;
    nwin = nseg - first;
    half = nwin / 2;
    for (k = first; k < nseg; k++) {
        sum += g->seg_rate[k];
        if (k - first < half) sum1 += g->seg_rate[k];
        else sum2 += g->seg_rate[k];
    }
    g->rate = sum / nwin;
    g->rate_first = half > 0 ? sum1 / half : g->rate;
    g->rate_second = sum2 / (nwin - half);
    return 0;
}

/* ------------------------------------------------------------ the body */

typedef struct stab_ctx {
    stance_run *r;
    const stance_sim *s;
    int nq, ny;
    double *yeq, *feq, *yabs, *z;          /* ny each                                   */
    double ref[2 * STANCE_MAX_MTU];        /* the delay line at the equilibrium          */
    int    nneutral, neutral[6];           /* dofs whose positions are neutral           */
    int    nmeasured, measured[STANCE_MAX_COORD];
    double t;
    double t_window;                       /* start of the averaging window              */
    int    sign[STANCE_MAX_COORD];         /* last sign of each measured position        */
    int    crossings[STANCE_MAX_COORD];
    int    failed;                         /* the delay line refused a sample            */
} stab_ctx;

static void absolute_state(stab_ctx *c, const double *z)
{
    int i;
    for (i = 0; i < c->ny; i++) c->yabs[i] = c->yeq[i] + z[i];
}

static int dev_deriv(void *ctx, double t, const double *z, double *dzdt)
{
    stab_ctx *c = ctx;
    int i, rc;
    absolute_state(c, z);
    rc = stance_sim_deriv(c->r, t, c->yabs, dzdt);
    for (i = 0; i < c->ny; i++) dzdt[i] -= c->feq[i];
    return rc;
}

static int dev_accept(void *ctx, double t, const double *z)
{
    stab_ctx *c = ctx;
    absolute_state(c, z);
    if (stance_run_accept(c->r, t, c->yabs)) { c->failed = 1; return -1; }
    if (t >= c->t_window) {
        int k;
        for (k = 0; k < c->nmeasured; k++) {
            double v = z[c->measured[k]];
            int sg = v > 0 ? 1 : v < 0 ? -1 : 0;
            if (sg && c->sign[k] && sg != c->sign[k]) c->crossings[k]++;
            if (sg) c->sign[k] = sg;
        }
    }
    return 0;
}

/* ROS2 on the deviation: the stiff terms of the run at y_eq + z (stiff.h) */
static int dev_w_prepare(void *ctx, double t, const double *z, double g, double *ft)
{
    stab_ctx *c = ctx;
    absolute_state(c, z);
    return stance_stiff_prepare(c->r, t, c->yabs, g, ft);
}

static int dev_w_solve(void *ctx, double *v)
{
    stab_ctx *c = ctx;
    return stance_stiff_solve(c->r, v);
}

static int dev_advance(void *ctx, double t_end)
{
    stab_ctx *c = ctx;
    int st = stance_integrate(c->r->it, &c->t, c->z, t_end);
    if (st != STANCE_INT_OK) return c->failed ? -3 : st < 0 ? st : -3;
    return 0;
}

static double dev_norm(void *ctx)
{
    const stab_ctx *c = ctx;
    double s2 = 0.0;
    int k;
    for (k = 0; k < c->nmeasured; k++) {
        double p = c->z[c->measured[k]], v = SPEED_WEIGHT * c->z[c->nq + c->measured[k]];
        s2 += p * p + v * v;
    }
    return sqrt(s2);
}

static void dev_scale(void *ctx, double s)
{
    stab_ctx *c = ctx;
    int i;
    for (i = 0; i < c->ny; i++) c->z[i] *= s;
    for (i = 0; i < c->nneutral; i++) c->z[c->neutral[i]] = 0.0;
    if (c->r->delay) stance_delay_scale(c->r->delay, c->ref, s);
    /* the state jumped: the integrator's last derivative no longer belongs to it */
    stance_integrator_reset(c->r->it);
}

/* The root joint's motions that leave the body's relation to the floor (the plane
 * y = const, contact.h) unchanged: translations perpendicular to y and rotations about
 * an axis along y. An axis that follows other rotations of the joint (gait2392's
 * pelvis_rotation after tilt and list) is judged by its default direction: at the
 * posture's small tilts the error is the tilt angle (0.02 rad), harmless here. */
static int neutral_dofs(const stance_model *m, int *dof)
{
    int b, k, n = 0;
    for (b = 1; b < m->nbody; b++) {
        if (m->body_parent[b] != 0) continue;
        for (k = 0; k < 6; k++) {
            int c = m->jnt_axis_coord[b][k], d;
            double ay = fabs(m->jnt_axis[b][k][1]);
            if (c < 0 || m->jnt_axis_func[b][k] < 0) continue;
            d = m->coord_dof[c];
            if (d < 0) continue;
            if ((k >= 3 && ay < 1e-9) || (k < 3 && ay > 1.0 - 1e-9)) dof[n++] = d;
            if (n == 6) return n;
        }
    }
    return n;
}

static int is_in(const int *list, int n, int v)
{
    int i;
    for (i = 0; i < n; i++)
        if (list[i] == v) return 1;
    return 0;
}

static double uniform_pm1(uint64_t *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return 2.0 * ((double)(*s >> 11) * (1.0 / 9007199254740992.0)) - 1.0;
}

static void setup_integrator(stab_ctx *c, double eps)
{
    stance_integrator *it = c->r->it;
    const stance_sim *s = c->s;
    /* the sim's ROS2 (fixed steps, the floor implicit) if it has one, else DOPRI5 with
     * the error control on z */
    const int ros2 = s->method == STANCE_INT_ROS2 && c->r->stiff;
    it->method = ros2 ? STANCE_INT_ROS2 : STANCE_INT_DOPRI5;
    it->adaptive = !ros2;
    it->w_prepare = ros2 ? dev_w_prepare : NULL;
    it->w_solve = ros2 ? dev_w_solve : NULL;
    it->f = dev_deriv;
    it->post_step = dev_accept;
    it->next_stop = NULL;
    it->ctx = c;
    it->rtol = s->rtol;
    it->atol = ATOL_PER_EPS * eps;
    it->h = ros2 ? s->h : 0.0;
    it->hmax = s->hmax > 0 ? s->hmax : INFINITY;
    it->npos = s->m->nq;
    it->pos_rate_is_vel = 1;
    it->pi_beta = 0.04;
    stance_integrator_reset(it);
    stance_integrator_reset_stats(it);
}

/* z = a seeded random position and velocity of the measured coordinates, of size eps.
 * Both: a slow mode (the whole body leaning over the ankles) lives mostly in the
 * positions, and a velocity kick alone excites it so weakly that it takes 5 s to
 * emerge from the faster ones. */
static void initial_deviation(stab_ctx *c, double eps, unsigned long seed)
{
    uint64_t st = 0x9e3779b97f4a7c15ULL ^ (uint64_t)seed;
    int k;
    double nrm;
    if (!st) st = 1;
    memset(c->z, 0, (size_t)c->ny * sizeof *c->z);
    for (k = 0; k < c->nmeasured; k++) {
        c->z[c->measured[k]] = uniform_pm1(&st);
        c->z[c->nq + c->measured[k]] = uniform_pm1(&st) / SPEED_WEIGHT;
    }
    nrm = dev_norm(c);
    for (k = 0; k < c->ny; k++) c->z[k] *= eps / nrm;
}

static int alloc_ctx(stab_ctx *c, stance_run *r)
{
    memset(c, 0, sizeof *c);
    c->r = r;
    c->s = r->s;
    c->nq = r->s->m->nq;
    c->ny = r->s->ny;
    c->yeq = malloc(4 * (size_t)c->ny * sizeof *c->yeq);
    if (!c->yeq) return -1;
    c->feq = c->yeq + c->ny;
    c->yabs = c->feq + c->ny;
    c->z = c->yabs + c->ny;
    return 0;
}

/* the equilibrium: state, derivative, delay-line values; max |qdd| */
static void take_equilibrium(stab_ctx *c, stance_stability *res)
{
    const stance_model *m = c->s->m;
    int k;
    stance_run_reset(c->r);
    memcpy(c->yeq, c->r->y, (size_t)c->ny * sizeof *c->yeq);
    stance_sim_deriv(c->r, 0.0, c->yeq, c->feq);
    memcpy(c->ref, c->r->lmt, (size_t)m->nmtu * sizeof *c->ref);
    memset(c->ref + m->nmtu, 0, (size_t)m->nmtu * sizeof *c->ref);
    res->residual = 0.0;
    res->residual_dof = 0;
    for (k = 0; k < c->nq; k++)
        if (fabs(c->feq[c->nq + k]) > res->residual) {
            res->residual = fabs(c->feq[c->nq + k]);
            res->residual_dof = k;
        }
}

int stance_stability_analyze(stance_run *r, const stance_growth_opts *o, unsigned long seed,
                             double max_residual, stance_stability *res, char *err,
                             size_t errlen)
{
    const stance_sim *s = r->s;
    const stance_model *m = s->m;
    stance_growth_ops ops = { dev_advance, dev_norm, dev_scale };
    stab_ctx c;
    double t0 = stance_clock_seconds(), big = 0.0, window;
    int k, rc;
    memset(res, 0, sizeof *res);
    if (s->pert.enabled) {
        stance_err_set(err, errlen, "the stability analysis needs a floor that stands still "
                "(the equilibrium of the unperturbed stance)");
        return -1;
    }
    if (alloc_ctx(&c, r)) { stance_err_set(err, errlen, "out of memory"); return -1; }
    take_equilibrium(&c, res);
    if (!(res->residual <= max_residual)) {
        stance_err_set(err, errlen, "the initial posture is not an equilibrium: |qdd| = %.3g at %s "
                "(more than %g); a u_ff from `stance uff-static` holds it", res->residual,
                m->coord_name[m->dof_coord[res->residual_dof]], max_residual);
        free(c.yeq);
        return -1;
    }
    c.nneutral = neutral_dofs(m, c.neutral);
    for (k = 0; k < m->nq; k++)
        if (!is_in(c.neutral, c.nneutral, k)) c.measured[c.nmeasured++] = k;
    res->nmeasured = c.nmeasured;
    memcpy(res->measured, c.measured, (size_t)c.nmeasured * sizeof *c.measured);
    c.t_window = o->transient;
    setup_integrator(&c, o->eps);
    initial_deviation(&c, o->eps, seed);
    rc = stance_growth_rate(&ops, &c, o, &res->g);
    if (rc) {
        stance_err_set(err, errlen, rc == -1 ? "bad options: eps, segment > 0, duration >= segment "
                "(at most %d segments), 0 <= transient < duration" :
                "the deviation could not be integrated (status %d at t = %.4g s)",
                rc == -1 ? STANCE_GROWTH_MAX_SEG : rc, c.t);
        free(c.yeq);
        return -1;
    }
    window = o->duration - o->transient;
    for (k = 0; k < c.nmeasured; k++) {
        double v = c.z[c.measured[k]];
        res->mode[k] = v;
        res->freq[k] = c.crossings[k] / (2.0 * window);
        if (fabs(v) > big) { big = fabs(v); res->dominant = k; }
    }
    for (k = 0; k < c.nmeasured && big > 0; k++) res->mode[k] /= big;
    res->steps = r->it->naccept;
    res->evaluations = r->it->nfev;
    res->wall_s = stance_clock_seconds() - t0;
    free(c.yeq);
    return 0;
}
