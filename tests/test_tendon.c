/* Tests of the compliant tendons of the 70-muscle model against an independent
 * computation of OpenSim 4.0's Millard2012EquilibriumMuscle at static equilibrium:
 * at random standing-range poses and activation 0.5, every muscle's tendon force from
 * stance_muscle_equilibrium (params/model/gait2392_70, all tendons compliant as the
 * .osim file says) against a second implementation written here from OpenSim's
 * definitions, sharing nothing with src/muscle/ but the path length:
 *  - the curves as SmoothSegmentedFunctionFactory builds them: quintic Bezier corners
 *    between given points and slopes, inner control points a fraction
 *    c = 0.1 + 0.8 curviness of the way to the tangents' intersection; the active
 *    force-length curve of five corners (curviness 1, shoulder half-width 0.05, minimum
 *    value 0 in the damped model), the passive one of two (foot, then to strain_at_one
 *    with stiffness_at_one), the tendon's of two (toe, then the linear part); each
 *    evaluated by bisection on the Bezier parameter, linear beyond its ends;
 *  - constant-thickness pennation, h = l_opt sin(alpha0), and OpenSim's minimum fiber
 *    length max(min_norm_active_fiber_length l_opt, h / sin(acos 0.1));
 *  - the equilibrium F0 fT(l_T / l_ts) = F0 (a fL + fPE) cos(alpha) at zero fiber
 *    velocity, l_T = l_MT - l_M cos(alpha), solved by bisection on l_M between the
 *    minimum fiber length and the fiber length that leaves the tendon at its slack
 *    length (a fiber at its minimum that still outpulls the tendon stays there, as
 *    OpenSim clamps it).
 * Asserted: agreement to 1e-3 N for all 70 muscles at every pose. Printed (and asserted
 * above 1 N): how far the 22 rigid tendons of params/model/gait2392_70_rigid22 are
 * from the same reference, the difference the compliant model removes. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "rand.h"
#include "stance/model/model.h"
#include "stance/muscle/muscle.h"
#include "stance/muscle/path.h"

#define MODEL70   "params/model/gait2392_70"
#define RIGID22   "params/model/gait2392_70_rigid22"
#define NPOSE     48
#define ACT       0.5

/* ------------------------------------------------------------ the reference curves */

typedef struct {
    int nseg;
    double px[5][6], py[5][6];       /* control points of each corner                 */
    double xlo, xhi, ylo, yhi;       /* the Bezier domain and its end values          */
    double slo, shi;                 /* slopes of the lines beyond it                 */
} ref_curve;

/* the corner from (x0, y0) with slope d0 to (x1, y1) with slope d1 into segment s */
static void corner(ref_curve *k, int s, double x0, double y0, double d0, double x1, double y1,
                   double d1, double curviness)
{
    double c = 0.1 + 0.8 * curviness, xc, yc;
    if (fabs(d0 - d1) > 1.4901161193847656e-08) xc = (y1 - y0 - x1 * d1 + x0 * d0) / (d0 - d1);
    else xc = 0.5 * (x0 + x1);
    yc = (xc - x1) * d1 + y1;
    k->px[s][0] = x0;
    k->py[s][0] = y0;
    k->px[s][1] = k->px[s][2] = x0 + c * (xc - x0);
    k->py[s][1] = k->py[s][2] = y0 + c * (yc - y0);
    k->px[s][3] = k->px[s][4] = x1 + c * (xc - x1);
    k->py[s][3] = k->py[s][4] = y1 + c * (yc - y1);
    k->px[s][5] = x1;
    k->py[s][5] = y1;
}

static double bezier(const double *p, double u)
{
    double v = 1.0 - u;
    return v * v * v * v * v * p[0] + 5.0 * u * v * v * v * v * p[1] + 10.0 * u * u * v * v * v * p[2]
         + 10.0 * u * u * u * v * v * p[3] + 5.0 * u * u * u * u * v * p[4] + u * u * u * u * u * p[5];
}

static double ref_eval(const ref_curve *k, double x)
{
    double lo = 0.0, hi = 1.0;
    int s, it;
    if (x <= k->xlo) return k->ylo + k->slo * (x - k->xlo);
    if (x >= k->xhi) return k->yhi + k->shi * (x - k->xhi);
    for (s = 0; s < k->nseg - 1 && x > k->px[s][5]; s++) {}
    for (it = 0; it < 200 && hi - lo > 0.0; it++) {
        double mid = 0.5 * (lo + hi);
        if (mid == lo || mid == hi) break;
        if (bezier(k->px[s], mid) < x) lo = mid; else hi = mid;
    }
    return bezier(k->py[s], 0.5 * (lo + hi));
}

/* active force-length: five corners through the shoulder, the plateau and the
 * descending limb (x2 = 1, the optimal length) */
static void ref_fl(ref_curve *k, double x0, double x1, double x3, double dydx, double ylow)
{
    double x2 = 1.0, dx = 0.05 * x2, xs = x2 - dx;
    double y1 = 1.0 - dydx * (xs - x1), d01 = 1.25 * y1 / (x1 - x0);
    double x01 = x0 + 0.5 * (x1 - x0), y01 = 0.5 * y1;
    double x1s = x1 + 0.5 * (xs - x1), y1s = y1 + 0.5 * (1.0 - y1);
    double x23 = (x2 + dx) + 0.5 * (x3 - (x2 + dx)), y23 = 0.5;
    double d23 = -1.0 / ((x3 - dx) - (x2 + dx));
    k->nseg = 5;
    corner(k, 0, x0, ylow, 0.0, x01, y01, d01, 1.0);
    corner(k, 1, x01, y01, d01, x1s, y1s, dydx, 1.0);
    corner(k, 2, x1s, y1s, dydx, x2, 1.0, 0.0, 1.0);
    corner(k, 3, x2, 1.0, 0.0, x23, y23, d23, 1.0);
    corner(k, 4, x23, y23, d23, x3, ylow, 0.0, 1.0);
    k->xlo = x0; k->xhi = x3; k->ylo = k->yhi = ylow; k->slo = k->shi = 0.0;
}

/* passive fiber force-length: a foot of slope kLow, then to (1 + e1, 1) with slope kIso */
static void ref_fpe(ref_curve *k, double e0, double e1, double klow, double kiso, double curv)
{
    double xz = 1.0 + e0, xi = 1.0 + e1;
    double dx = fmin(0.1 / kiso, 0.1 * (xi - xz));
    double xlow = xz + dx, xfoot = xz + 0.5 * (xlow - xz), ylow = klow * (xlow - xfoot);
    k->nseg = 2;
    corner(k, 0, xz, 0.0, 0.0, xlow, ylow, klow, curv);
    corner(k, 1, xlow, ylow, klow, xi, 1.0, kiso, curv);
    k->xlo = xz; k->xhi = xi; k->ylo = 0.0; k->yhi = 1.0; k->slo = 0.0; k->shi = kiso;
}

/* tendon force-length: the toe up to fToe, then the line of slope kIso through (1 + e, 1) */
static void ref_ft(ref_curve *k, double e, double kiso, double ftoe, double curv)
{
    double xiso = 1.0 + e, xtoe = (ftoe - 1.0) / kiso + xiso;
    double xfoot = 1.0 + (xtoe - 1.0) / 10.0;
    double ymid = 0.5 * ftoe, xmid = (ymid - 1.0) / kiso + xiso;
    double dmid = ymid / (xmid - xfoot);
    double xctl = xfoot + 0.5 * (xmid - xfoot), yctl = dmid * (xctl - xfoot);
    k->nseg = 2;
    corner(k, 0, 1.0, 0.0, 0.0, xctl, yctl, dmid, curv);
    corner(k, 1, xctl, yctl, dmid, xtoe, ftoe, kiso, curv);
    k->xlo = 1.0; k->xhi = xtoe; k->ylo = 0.0; k->yhi = ftoe; k->slo = 0.0; k->shi = kiso;
}

/* ------------------------------------------------------------ the reference muscle */

typedef struct {
    double fmax, lopt, lts, h, lmin;
    ref_curve fl, fpe, ft;
} ref_muscle;

/* a model parameter, or OpenSim 4.0's default when the file leaves it unset */
static double par(const stance_model *m, int i, int k, double dflt)
{
    return isnan(m->mtu_param[i][k]) ? dflt : m->mtu_param[i][k];
}

static void ref_build(const stance_model *m, int i, ref_muscle *r)
{
    double a0 = m->mtu_penn[i], damping = par(m, i, STANCE_MP_FIBER_DAMPING, 0.1);
    double flmin = par(m, i, STANCE_MP_AFL_MIN_ACTIVE_LENGTH, 0.47 - 0.0259);
    double e0 = par(m, i, STANCE_MP_FPE_STRAIN_AT_ZERO_FORCE, 0.0);
    double e1 = par(m, i, STANCE_MP_FPE_STRAIN_AT_ONE_NORM_FORCE, 0.7);
    double et = par(m, i, STANCE_MP_TFL_STRAIN_AT_ONE_NORM_FORCE, 0.049);
    /* the damped model (OpenSim's default damping 0.1) takes the active curve down to 0 */
    CHECK(damping >= 0.001);
    r->fmax = m->mtu_fmax[i];
    r->lopt = m->mtu_lopt[i];
    r->lts = m->mtu_lts[i];
    r->h = r->lopt * sin(a0);
    r->lmin = fmax(flmin * r->lopt, r->h / sin(acos(0.1)));
    ref_fl(&r->fl, flmin, par(m, i, STANCE_MP_AFL_TRANSITION_LENGTH, 0.73),
           par(m, i, STANCE_MP_AFL_MAX_ACTIVE_LENGTH, 1.8123),
           par(m, i, STANCE_MP_AFL_SHALLOW_ASCENDING_SLOPE, 0.8616), 0.0);
    ref_fpe(&r->fpe, e0, e1, par(m, i, STANCE_MP_FPE_STIFFNESS_AT_LOW_FORCE, 0.2),
            par(m, i, STANCE_MP_FPE_STIFFNESS_AT_ONE_NORM_FORCE, 2.0 / (e1 - e0)),
            par(m, i, STANCE_MP_FPE_CURVINESS, 0.75));
    ref_ft(&r->ft, et, par(m, i, STANCE_MP_TFL_STIFFNESS_AT_ONE_NORM_FORCE, 1.375 / et),
           par(m, i, STANCE_MP_TFL_NORM_FORCE_AT_TOE_END, 2.0 / 3.0),
           par(m, i, STANCE_MP_TFL_CURVINESS, 0.5));
}

/* fiber force along the tendon minus tendon force (N) at fiber length lm; *ft the
 * tendon force */
static double ref_residual(const ref_muscle *r, double lmt, double a, double lm, double *ft)
{
    double w = sqrt(lm * lm - r->h * r->h), ln = lm / r->lopt;
    *ft = r->fmax * ref_eval(&r->ft, (lmt - w) / r->lts);
    return r->fmax * (a * ref_eval(&r->fl, ln) + ref_eval(&r->fpe, ln)) * (w / lm) - *ft;
}

/* the tendon force at static equilibrium (N), and the fiber length in *lm_out */
static double ref_equilibrium(const ref_muscle *r, double lmt, double a, double *lm_out)
{
    double wmin = sqrt(r->lmin * r->lmin - r->h * r->h), ws = lmt - r->lts, lo, hi, ft;
    int it;
    if (ws <= wmin) {                       /* slack even with the shortest fiber */
        *lm_out = r->lmin;
        return r->fmax * ref_eval(&r->ft, (lmt - wmin) / r->lts);
    }
    lo = r->lmin;
    hi = sqrt(r->h * r->h + ws * ws);
    if (ref_residual(r, lmt, a, lo, &ft) >= 0.0) {   /* clamped at the minimum */
        *lm_out = lo;
        return ft;
    }
    for (it = 0; it < 400; it++) {
        double mid = 0.5 * (lo + hi);
        if (mid == lo || mid == hi) break;
        if (ref_residual(r, lmt, a, mid, &ft) < 0.0) lo = mid; else hi = mid;
    }
    *lm_out = 0.5 * (lo + hi);
    ref_residual(r, lmt, a, *lm_out, &ft);
    return ft;
}

/* ------------------------------------------------------------ the test */

/* a standing-range pose: every joint angle within 0.7 rad of its default, in range */
static void random_pose(const stance_model *m, stance_data *d, unsigned long long *s)
{
    int k;
    stance_data_init(m, d);
    for (k = 0; k < m->nq; k++) {
        int c = m->dof_coord[k];
        double lo = m->coord_range[c][0], hi = m->coord_range[c][1];
        if (m->coord_type[c] == STANCE_COORD_ROTATIONAL)
            d->q[k] = fmin(hi, fmax(lo, m->coord_default[c] + tr_uniform(s, -0.7, 0.7)));
    }
    stance_kinematics(m, d);
}

int main(void)
{
    char err[STANCE_ERR_MAX];
    stance_model *m = stance_model_load(MODEL70, err, sizeof err);
    stance_model *mr = stance_model_load(RIGID22, err, sizeof err);
    stance_data *d = calloc(1, sizeof *d);
    stance_muscle_params *p = calloc(STANCE_MAX_MTU, sizeof *p), *pr = calloc(STANCE_MAX_MTU, sizeof *pr);
    ref_muscle *ref = calloc(STANCE_MAX_MTU, sizeof *ref);
    double worst = 0.0, worst_lm = 0.0, rigid_worst[STANCE_MAX_MTU], rigid_lm[STANCE_MAX_MTU];
    int i, k, nclamped = 0, nslack = 0, ncmp = 0, worst_i = -1, nbuilt = 0;
    unsigned long long seed = 20190626ULL;

    if (!m || !mr || !d || !p || !pr || !ref) {
        printf("test_tendon: %s (run from the repository root)\n", m && mr ? "out of memory" : err);
        return 2;
    }
    CHECK(m->nmtu == 70 && mr->nmtu == 70);
    for (i = 0; i < m->nmtu; i++) {
        CHECK(m->mtu_tendon[i] == STANCE_TENDON_COMPLIANT);
        CHECK(!strcmp(m->mtu_name[i], mr->mtu_name[i]));
        ref_build(m, i, &ref[i]);
        rigid_worst[i] = rigid_lm[i] = 0.0;
        if (stance_muscle_params_build(m, i, &p[i], err, sizeof err) == 0
            && stance_muscle_params_build(mr, i, &pr[i], err, sizeof err) == 0)
            nbuilt++;
        else
            CHECK_MSG(0, "%s", err);
    }
    CHECK(nbuilt == 70);
    /* the reference curves pass through their defining points */
    CHECK_NEAR(ref_eval(&ref[0].fl, 1.0), 1.0, 1e-15);
    CHECK_NEAR(ref_eval(&ref[0].fpe, 1.7), 1.0, 1e-15);
    CHECK_NEAR(ref_eval(&ref[0].ft, 1.049), 1.0, 1e-14);
    CHECK_NEAR(ref_eval(&ref[0].ft, 1.0), 0.0, 0.0);

    for (k = 0; k < NPOSE; k++) {
        random_pose(m, d, &seed);
        for (i = 0; i < m->nmtu; i++) {
            double lmt = stance_path_length(m, d, i, NULL, NULL), lm, lm_ref, f_ref, f;
            stance_muscle_out o, orr;
            int flags;
            f_ref = ref_equilibrium(&ref[i], lmt, ACT, &lm_ref);
            flags = stance_muscle_equilibrium(&p[i], lmt, ACT, &lm, &o);
            CHECK_MSG(!(flags & (STANCE_MUSCLE_NOCONV | STANCE_MUSCLE_BADINPUT)), "%s: flags %d", m->mtu_name[i], flags);
            f = o.tendon_force;
            ncmp++;
            nslack += f_ref == 0.0;
            nclamped += (flags & STANCE_MUSCLE_CLAMPED) && f_ref > 0.0;
            if (!(fabs(f - f_ref) <= 1e-3))
                CHECK_MSG(0, "pose %d %s: tendon force %.9g N, reference %.9g N (l_MT %.6g m)", k,
                          m->mtu_name[i], f, f_ref, lmt);
            if (fabs(f - f_ref) > worst) { worst = fabs(f - f_ref); worst_i = i; }
            if (fabs(lm - lm_ref) > worst_lm) worst_lm = fabs(lm - lm_ref);
            /* the same muscle with its tendon rigid, where gait2392_70_rigid22 makes it so */
            stance_muscle_equilibrium(&pr[i], lmt, ACT, &lm, &orr);
            if (pr[i].rigid) {
                if (fabs(orr.tendon_force - f_ref) > rigid_worst[i]) rigid_worst[i] = fabs(orr.tendon_force - f_ref);
                if (fabs(lm - lm_ref) > rigid_lm[i]) rigid_lm[i] = fabs(lm - lm_ref);
            } else {
                CHECK(orr.tendon_force == f);   /* compliant in both folders: same numbers */
            }
        }
    }
    printf("compliant tendons vs the independent Millard2012 equilibrium, activation %.1f, %d poses:\n",
           ACT, NPOSE);
    printf("  %d muscle states (%d slack, %d more at the minimum fiber length): worst |dF_T| %.3g N"
           " (%s), worst |dl_M| %.3g m\n", ncmp, nclamped, nslack, worst,
           worst_i >= 0 ? m->mtu_name[worst_i] : "-", worst_lm);
    CHECK(ncmp == NPOSE * 70 && worst <= 1e-3);
    CHECK(nslack < ncmp / 4);                 /* mostly taut: the test has teeth */
    {
        /* the rigid tendons of gait2392_70_rigid22, against the same reference */
        double big = 0.0, big_lm = 0.0;
        int n = 0, j;
        printf("  the 22 rigid tendons of %s against the same reference, largest first:\n", RIGID22);
        for (j = 0; j < 3; j++) {
            int b = -1;
            for (i = 0; i < m->nmtu; i++)
                if (mr->mtu_tendon[i] == STANCE_TENDON_RIGID && rigid_worst[i] >= 0.0
                    && (b < 0 || rigid_worst[i] > rigid_worst[b]))
                    b = i;
            if (b < 0) break;
            printf("    %-12s |dF_T| up to %6.2f N, |dl_M| up to %.2f mm\n", m->mtu_name[b], rigid_worst[b],
                   1e3 * rigid_lm[b]);
            if (j == 0) big = rigid_worst[b];
            rigid_worst[b] = -rigid_worst[b] - 1.0;   /* listed */
        }
        for (i = 0; i < m->nmtu; i++) {
            if (mr->mtu_tendon[i] != STANCE_TENDON_RIGID) continue;
            n++;
            if (rigid_lm[i] > big_lm) big_lm = rigid_lm[i];
        }
        printf("    (largest |dl_M| of the 22: %.2f mm)\n", 1e3 * big_lm);
        CHECK(n == 22);
        CHECK(big > 1.0);      /* the difference the compliant tendons remove */
    }
    free(ref);
    free(p);
    free(pr);
    free(d);
    stance_model_free(m);
    stance_model_free(mr);
    return check_report("test_tendon");
}
