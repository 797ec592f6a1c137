/* stance — the Millard 2012 equilibrium muscle-tendon unit (OpenSim 4.0 semantics),
 * rigid-tendon mode, static equilibrium and activation dynamics. See
 * include/stance/muscle/muscle.h for the equations and conventions. */
#include "stance/base/error.h"
#include "stance/muscle/muscle.h"

#include <float.h>
#include <stddef.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static double clampd(double x, double lo, double hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

static int is_set(const double *mp, int k) { return mp && !isnan(mp[k]); }

static double param_or(const double *mp, int k, double def)
{
    return is_set(mp, k) ? mp[k] : def;
}

/* ---------------------------------------------------------------------------- */
/* parameters                                                                    */
/* ---------------------------------------------------------------------------- */

/* fiber damping and activation dynamics (Eqs 4-5): the file's values or OpenSim's */
static int init_activation(stance_muscle_params *p, const char *nm, const double *mp,
                           char *err, size_t errlen)
{
    p->beta = param_or(mp, STANCE_MP_FIBER_DAMPING, 0.1);
    if (!(p->beta >= 0))
        return stance_err_fail(err, errlen, "muscle %s: fiber_damping %g must be >= 0", nm, p->beta);
    p->damped = p->beta >= STANCE_MIN_DAMPING;
    if (!p->damped) p->beta = 0.0;
    p->a_min = param_or(mp, STANCE_MP_MINIMUM_ACTIVATION, 0.01);
    p->a_min = p->damped ? clampd(p->a_min, 0.0, 1.0) : clampd(p->a_min, 0.01, 1.0);
    p->a_default = clampd(param_or(mp, STANCE_MP_DEFAULT_ACTIVATION, 0.05), p->a_min, 1.0);
    p->t_act = param_or(mp, STANCE_MP_ACTIVATION_TIME_CONSTANT, 0.010);
    p->t_deact = param_or(mp, STANCE_MP_DEACTIVATION_TIME_CONSTANT, 0.040);
    if (!(p->t_act > 0 && p->t_deact > 0))
        return stance_err_fail(err, errlen, "muscle %s: activation time constants (%g, %g) must be > 0",
                    nm, p->t_act, p->t_deact);
    return 0;
}

/* three parameters of one curve, all set in the file (taken from mp) or all unset
 * (dflt); names: how the message names them, curve: OpenSim's class of the curve */
static int param_triple(const double *mp, const int key[3], const double dflt[3],
                        double *out[3], const char *nm, const char *names, const char *curve,
                        char *err, size_t errlen)
{
    int nset = is_set(mp, key[0]) + is_set(mp, key[1]) + is_set(mp, key[2]), i;
    if (nset != 3 && nset != 0)
        return stance_err_fail(err, errlen, "muscle %s: %s must be all set or all unset "
                               "(OpenSim %s)", nm, names, curve);
    for (i = 0; i < 3; i++) *out[i] = nset == 3 ? mp[key[i]] : dflt[i];
    return 0;
}

/* the passive fiber curve's stiffnesses and curviness, then the tendon curve's: each
 * three all from the file or all OpenSim's defaults */
static int init_triples(stance_curve_shape *s, const char *nm, const double *mp,
                        char *err, size_t errlen)
{
    const int fpe_key[3] = { STANCE_MP_FPE_STIFFNESS_AT_LOW_FORCE,
                             STANCE_MP_FPE_STIFFNESS_AT_ONE_NORM_FORCE, STANCE_MP_FPE_CURVINESS };
    const int ft_key[3] = { STANCE_MP_TFL_STIFFNESS_AT_ONE_NORM_FORCE,
                            STANCE_MP_TFL_NORM_FORCE_AT_TOE_END, STANCE_MP_TFL_CURVINESS };
    double dflt[3], *out[3];
    dflt[0] = 0.2;
    dflt[1] = 2.0 / (s->fpe_strain_one - s->fpe_strain_zero);
    dflt[2] = 0.75;
    out[0] = &s->fpe_k_low;
    out[1] = &s->fpe_k_one;
    out[2] = &s->fpe_curviness;
    if (param_triple(mp, fpe_key, dflt, out, nm, "fpe_stiffness_at_low_force, "
                     "fpe_stiffness_at_one_norm_force and fpe_curviness",
                     "FiberForceLengthCurve", err, errlen))
        return -1;
    s->ft_strain_one = param_or(mp, STANCE_MP_TFL_STRAIN_AT_ONE_NORM_FORCE, s->ft_strain_one);
    dflt[0] = 1.375 / s->ft_strain_one;
    dflt[1] = 2.0 / 3.0;
    dflt[2] = 0.5;
    out[0] = &s->ft_k_one;
    out[1] = &s->ft_force_toe;
    out[2] = &s->ft_curviness;
    return param_triple(mp, ft_key, dflt, out, nm, "tendon_stiffness_at_one_norm_force, "
                        "tendon_norm_force_at_toe_end and tendon_curviness",
                        "TendonForceLengthCurve", err, errlen);
}

/* the inputs of each curve's builder, as bits: two muscles whose inputs are the same
 * bits get the same curve, bit for bit */
static void fl_key(const stance_curve_shape *s, double k[5])
{
    k[0] = s->fl_min_active; k[1] = s->fl_transition; k[2] = s->fl_max_active;
    k[3] = s->fl_shallow_slope; k[4] = s->fl_min_value;
}
static void fv_key(const stance_curve_shape *s, double k[8])
{
    k[0] = s->fv_conc_slope_vmax; k[1] = s->fv_conc_slope_near; k[2] = s->fv_iso_slope;
    k[3] = s->fv_ecc_slope_vmax; k[4] = s->fv_ecc_slope_near; k[5] = s->fv_ecc_max;
    k[6] = s->fv_conc_curviness; k[7] = s->fv_ecc_curviness;
}
static void fpe_key(const stance_curve_shape *s, double k[5])
{
    k[0] = s->fpe_strain_zero; k[1] = s->fpe_strain_one; k[2] = s->fpe_k_low;
    k[3] = s->fpe_k_one; k[4] = s->fpe_curviness;
}
static void ft_key(const stance_curve_shape *s, double k[4])
{
    k[0] = s->ft_strain_one; k[1] = s->ft_k_one; k[2] = s->ft_force_toe;
    k[3] = s->ft_curviness;
}

/* the first of done[0..ndone) whose curve `which` (0 fl, 1 fv, 2 fpe, 3 ft) has the
 * same builder inputs as shape s, or NULL */
static const stance_muscle_params *same_curve(const stance_curve_shape *s, int which,
                                              const stance_muscle_params *done, int ndone)
{
    static void (*const key[4])(const stance_curve_shape *, double *) = {
        fl_key, fv_key, fpe_key, ft_key
    };
    static const int len[4] = { 5, 8, 5, 4 };
    double a[8], b[8];
    int j;
    key[which](s, a);
    for (j = 0; j < ndone; j++) {
        key[which](&done[j].shape, b);
        if (memcmp(a, b, (size_t)len[which] * sizeof *a) == 0) return &done[j];
    }
    return NULL;
}

/* the four curves' shapes (OpenSim defaults, then the file's values, then OpenSim 4.0's
 * adjustments of Millard2012EquilibriumMuscle) and the curves, each copied from the
 * first of done[0..ndone) with the same builder inputs, else built */
static int init_curves(stance_muscle_params *p, const char *nm, const double *mp,
                       const stance_muscle_params *done, int ndone, char *err, size_t errlen)
{
    const stance_muscle_params *same;
    stance_curve_shape *s = &p->shape;
    char cerr[STANCE_ERR_MAX];
    stance_curve_shape_default(s);
    s->fl_min_active = param_or(mp, STANCE_MP_AFL_MIN_ACTIVE_LENGTH, s->fl_min_active);
    s->fl_transition = param_or(mp, STANCE_MP_AFL_TRANSITION_LENGTH, s->fl_transition);
    s->fl_max_active = param_or(mp, STANCE_MP_AFL_MAX_ACTIVE_LENGTH, s->fl_max_active);
    s->fl_shallow_slope = param_or(mp, STANCE_MP_AFL_SHALLOW_ASCENDING_SLOPE, s->fl_shallow_slope);
    s->fl_min_value = param_or(mp, STANCE_MP_AFL_MINIMUM_VALUE, s->fl_min_value);
    s->fv_conc_slope_vmax = param_or(mp, STANCE_MP_FV_CONCENTRIC_SLOPE_AT_VMAX, s->fv_conc_slope_vmax);
    s->fv_conc_slope_near = param_or(mp, STANCE_MP_FV_CONCENTRIC_SLOPE_NEAR_VMAX, s->fv_conc_slope_near);
    s->fv_iso_slope = param_or(mp, STANCE_MP_FV_ISOMETRIC_SLOPE, s->fv_iso_slope);
    s->fv_ecc_slope_vmax = param_or(mp, STANCE_MP_FV_ECCENTRIC_SLOPE_AT_VMAX, s->fv_ecc_slope_vmax);
    s->fv_ecc_slope_near = param_or(mp, STANCE_MP_FV_ECCENTRIC_SLOPE_NEAR_VMAX, s->fv_ecc_slope_near);
    s->fv_ecc_max = param_or(mp, STANCE_MP_FV_MAX_ECCENTRIC_MULTIPLIER, s->fv_ecc_max);
    s->fv_conc_curviness = param_or(mp, STANCE_MP_FV_CONCENTRIC_CURVINESS, s->fv_conc_curviness);
    s->fv_ecc_curviness = param_or(mp, STANCE_MP_FV_ECCENTRIC_CURVINESS, s->fv_ecc_curviness);
    s->fpe_strain_zero = param_or(mp, STANCE_MP_FPE_STRAIN_AT_ZERO_FORCE, s->fpe_strain_zero);
    s->fpe_strain_one = param_or(mp, STANCE_MP_FPE_STRAIN_AT_ONE_NORM_FORCE, s->fpe_strain_one);
    if (init_triples(s, nm, mp, err, errlen))
        return -1;
    if (p->damped) {
        s->fl_min_value = 0.0;
        s->fv_conc_slope_vmax = 0.0;
        s->fv_ecc_slope_vmax = 0.0;
    } else {
        if (s->fl_min_value < 0.1) s->fl_min_value = 0.1;
        if (s->fv_conc_slope_vmax < 0.1 || s->fv_ecc_slope_vmax < 0.1) {
            s->fv_conc_slope_vmax = 0.1;
            s->fv_ecc_slope_vmax = 0.1;
        }
    }

    if ((same = same_curve(s, 0, done, ndone)) != NULL) p->fl = same->fl;
    else if (stance_curve_build_fl(&p->fl, s->fl_min_active, s->fl_transition, s->fl_max_active,
                                   s->fl_shallow_slope, s->fl_min_value, cerr, sizeof cerr))
        return stance_err_fail(err, errlen, "muscle %s: %s", nm, cerr);
    if ((same = same_curve(s, 1, done, ndone)) != NULL) p->fv = same->fv;
    else if (stance_curve_build_fv(&p->fv, s->fv_conc_slope_vmax, s->fv_conc_slope_near,
                                   s->fv_iso_slope, s->fv_ecc_slope_vmax, s->fv_ecc_slope_near,
                                   s->fv_ecc_max, s->fv_conc_curviness, s->fv_ecc_curviness,
                                   cerr, sizeof cerr))
        return stance_err_fail(err, errlen, "muscle %s: %s", nm, cerr);
    if ((same = same_curve(s, 2, done, ndone)) != NULL) p->fpe = same->fpe;
    else if (stance_curve_build_fpe(&p->fpe, s->fpe_strain_zero, s->fpe_strain_one, s->fpe_k_low,
                                    s->fpe_k_one, s->fpe_curviness, cerr, sizeof cerr))
        return stance_err_fail(err, errlen, "muscle %s: %s", nm, cerr);
    if ((same = same_curve(s, 3, done, ndone)) != NULL) p->ft = same->ft;
    else if (stance_curve_build_ft(&p->ft, s->ft_strain_one, s->ft_k_one, s->ft_force_toe,
                                   s->ft_curviness, cerr, sizeof cerr))
        return stance_err_fail(err, errlen, "muscle %s: %s", nm, cerr);
    return 0;
}

static int params_init(stance_muscle_params *p, const char *name, double fmax,
                       double lopt, double lts, double alpha0, double vmax,
                       const double *mp, const stance_muscle_params *done, int ndone,
                       char *err, size_t errlen)
{
    const stance_curve_shape *s = &p->shape;
    const char *nm = name ? name : "muscle";

    memset(p, 0, sizeof *p);
    snprintf(p->name, sizeof p->name, "%s", nm);
    if (!(isfinite(fmax) && fmax > 0))
        return stance_err_fail(err, errlen, "muscle %s: max_isometric_force %g must be > 0", nm, fmax);
    if (!(isfinite(lopt) && lopt > 0))
        return stance_err_fail(err, errlen, "muscle %s: optimal_fiber_length %g must be > 0", nm, lopt);
    if (!(isfinite(lts) && lts > 0))
        return stance_err_fail(err, errlen, "muscle %s: tendon_slack_length %g must be > 0", nm, lts);
    if (!(alpha0 >= 0 && alpha0 < acos(0.1)))
        return stance_err_fail(err, errlen, "muscle %s: pennation_angle_at_optimal %g must be in "
                    "[0, acos(0.1))", nm, alpha0);
    if (!(isfinite(vmax) && vmax > 0))
        return stance_err_fail(err, errlen, "muscle %s: max_contraction_velocity %g must be > 0", nm, vmax);
    p->fmax = fmax;
    p->lopt = lopt;
    p->lts = lts;
    p->alpha0 = alpha0;
    p->vmax = vmax;
    p->vmax_mps = vmax * lopt;

    if (init_activation(p, nm, mp, err, errlen)
        || init_curves(p, nm, mp, done, ndone, err, errlen))
        return -1;
    /* geometry: constant-thickness pennation, OpenSim's minimum fiber length */
    p->h = lopt * sin(alpha0);
    p->alpha_max = acos(0.1);
    p->lmin = s->fl_min_active * lopt;
    if (p->h / sin(p->alpha_max) > p->lmin) p->lmin = p->h / sin(p->alpha_max);
    if (p->lmin < 1e-9 * lopt) p->lmin = 1e-9 * lopt;
    p->rigid = 0;
    return 0;
}

int stance_muscle_params_init(stance_muscle_params *p, const char *name, double fmax,
                              double lopt, double lts, double alpha0, double vmax,
                              const double *mp, char *err, size_t errlen)
{
    return params_init(p, name, fmax, lopt, lts, alpha0, vmax, mp, NULL, 0, err, errlen);
}

int stance_muscle_params_build_all(const stance_model *m, stance_muscle_params *p,
                                   char *err, size_t errlen)
{
    int i;
    for (i = 0; i < m->nmtu; i++) {
        char e[STANCE_ERR_MAX];
        if (m->mtu_type[i] != STANCE_MTU_MILLARD2012)
            return stance_err_fail(err, errlen, "muscle %s: type is not millard2012 (not simulated)",
                                   m->mtu_name[i]);
        if (params_init(&p[i], m->mtu_name[i], m->mtu_fmax[i], m->mtu_lopt[i], m->mtu_lts[i],
                        m->mtu_penn[i], m->mtu_vmax[i], m->mtu_param[i], p, i, e, sizeof e))
            return stance_err_fail(err, errlen, "muscle %s: %s", m->mtu_name[i], e);
        p[i].rigid = m->mtu_tendon[i] == STANCE_TENDON_RIGID;
    }
    return 0;
}

int stance_muscle_params_build(const stance_model *m, int i, stance_muscle_params *p,
                               char *err, size_t errlen)
{
    if (!m || i < 0 || i >= m->nmtu)
        return stance_err_fail(err, errlen, "muscle index %d out of range (model has %d)", i, m ? m->nmtu : 0);
    if (m->mtu_type[i] != STANCE_MTU_MILLARD2012)
        return stance_err_fail(err, errlen, "muscle %s: type is not millard2012 (not simulated)",
                    m->mtu_name[i]);
    if (stance_muscle_params_init(p, m->mtu_name[i], m->mtu_fmax[i], m->mtu_lopt[i],
                                  m->mtu_lts[i], m->mtu_penn[i], m->mtu_vmax[i],
                                  m->mtu_param[i], err, errlen))
        return -1;
    p->rigid = m->mtu_tendon[i] == STANCE_TENDON_RIGID;
    return 0;
}

/* ---------------------------------------------------------------------------- */
/* evaluation                                                                    */
/* ---------------------------------------------------------------------------- */

static void out_nan(stance_muscle_out *o, int flags)
{
    double n = NAN;
    o->tendon_force = o->active_force = o->passive_force = o->damping_force = n;
    o->fiber_force = o->fiber_force_along_tendon = o->fiber_length = o->fiber_velocity = n;
    o->norm_fiber_length = o->norm_fiber_velocity = o->tendon_length = n;
    o->norm_tendon_length = o->tendon_velocity = o->pennation = o->cos_pennation = n;
    o->activation = o->fl = o->fv = o->fpe = o->ft = o->residual = n;
    o->iterations = 0;
    o->flags = flags;
}

/* muscles whose velocity solves run side by side */
#define MUSCLE_GROUP 4

/* Solve a_fl fV(v) + beta v = T for v: safeguarded Newton with bracket tracking.
 * r(v) = a_fl fV(v) + beta v - T is nondecreasing (strictly if beta > 0 or a_fl > 0
 * with positive end slopes). The solve is kept as a state advanced one iteration at a
 * time (vsolve_step), so that two muscles' solves can run side by side: each takes
 * exactly the iterations it takes alone. */
typedef struct {
    const stance_curve *fvc;
    double afl, beta, T, tol;
    double lo, hi, v, best_v, best_r, best_y;
    int it, done, ok;
} vsolve;

static void vsolve_init(vsolve *s, const stance_curve *fvc, double afl, double beta, double T,
                        double tol, double v0)
{
    s->fvc = fvc;
    s->afl = afl;
    s->beta = beta;
    s->T = T;
    s->tol = tol;
    s->lo = -HUGE_VAL;
    s->hi = HUGE_VAL;
    s->v = s->best_v = v0;
    s->best_r = HUGE_VAL;
    s->best_y = 1.0;
    s->it = 0;
    s->done = s->ok = 0;
}

/* one iteration (of at most 100); done is set when the solve stops */
static inline void vsolve_step(vsolve *s)
{
    double v = s->v, y, d, r, dr, vn, lo, hi;
    s->it++;
    y = stance_curve_eval(s->fvc, v, &d);
    r = s->afl * y + s->beta * v - s->T;
    if (fabs(r) < fabs(s->best_r)) { s->best_r = r; s->best_v = v; s->best_y = y; }
    if (fabs(r) <= s->tol) { s->ok = s->done = 1; return; }
    if (r < 0) s->lo = v; else s->hi = v;
    lo = s->lo;
    hi = s->hi;
    if (hi - lo <= 4.0 * DBL_EPSILON * (fabs(v) > 1 ? fabs(v) : 1)) { s->ok = s->done = 1; return; }
    dr = s->afl * d + s->beta;
    vn = dr > 0 ? v - r / dr : NAN;
    if (!(vn > lo && vn < hi)) {
        if (isfinite(lo) && isfinite(hi)) vn = 0.5 * (lo + hi);
        else if (isfinite(lo)) vn = lo + 2.0 * (fabs(lo) > 1 ? fabs(lo) : 1);
        else vn = hi - 2.0 * (fabs(hi) > 1 ? fabs(hi) : 1);
    }
    s->v = vn;
    if (s->it == 100) s->done = 1;
}

/* the fibre's forces (N) and length (m) into o */
static void put_fiber(stance_muscle_out *o, double fa, double fp, double fd, double fm,
                      double cosa, double lm)
{
    o->active_force = fa;
    o->passive_force = fp;
    o->damping_force = fd;
    o->fiber_force = fm;
    o->fiber_force_along_tendon = fm * cosa;
    o->fiber_length = lm;
}

/* pennation (rad), its cosine, the activation and the curve values into o */
static void put_shape(stance_muscle_out *o, double pennation, double cosa, double a,
                      double fl, double fv, double fpe)
{
    o->pennation = pennation;
    o->cos_pennation = cosa;
    o->activation = a;
    o->fl = fl;
    o->fv = fv;
    o->fpe = fpe;
}

/* c: the curves; penn: whether to compute the pennation angle (else NaN) */
static int eval_rigid(const stance_muscle_params *p, const stance_muscle_curves *c,
                      double lmt, double vmt, double a, stance_muscle_out *o, int penn)
{
    int flags = 0;
    double x = lmt - p->lts, wmin = sqrt(p->lmin * p->lmin - p->h * p->h);
    double lm, w, cosa, ln, fl, fpe, fv, dfl, dfpe, dfv, vn, v, fa, fp, fd, fm;
    if (x <= wmin) {                 /* tendon buckles: fiber held at its minimum */
        lm = p->lmin;
        w = wmin;
        v = 0.0;
        flags |= STANCE_MUSCLE_SLACK | STANCE_MUSCLE_CLAMPED;
    } else {
        w = x;
        lm = sqrt(p->h * p->h + x * x);
        v = vmt * (w / lm);           /* d/dt sqrt(h^2 + x^2) */
    }
    cosa = w / lm;
    ln = lm / p->lopt;
    vn = v / p->vmax_mps;
    fl = stance_curve_eval(c->fl, ln, &dfl);
    fpe = stance_curve_eval(c->fpe, ln, &dfpe);
    fv = stance_curve_eval(c->fv, vn, &dfv);
    fa = p->fmax * a * fl * fv;
    fp = p->fmax * fpe;
    fd = p->fmax * p->beta * vn;
    fm = fa + fp + fd;
    if (fm < 0) {                     /* a rigid tendon cannot push: saturate damping */
        fd = -(fa + fp);
        fm = 0.0;
    }
    o->tendon_force = fm * cosa;
    put_fiber(o, fa, fp, fd, fm, cosa, lm);
    o->fiber_velocity = v;
    o->norm_fiber_length = ln;
    o->norm_fiber_velocity = vn;
    o->tendon_length = lmt - w;
    o->norm_tendon_length = (lmt - w) / p->lts;
    o->tendon_velocity = (flags & STANCE_MUSCLE_SLACK) ? vmt : 0.0;
    put_shape(o, penn ? atan2(p->h, w) : NAN, cosa, a, fl, fv, fpe);
    o->ft = o->tendon_force / p->fmax;
    o->residual = 0.0;
    o->iterations = 0;
    o->flags = flags;
    return flags;
}

/* an elastic-tendon evaluation up to its velocity solve: the fibre's geometry, the
 * three curves of length, the equilibrium's terms and the solve's start */
typedef struct {
    int flags, clamped;
    double a, lm, w, cosa, ln, lt, ltn, fl, fpe, ft, afl;
} mprep;

static void elastic_prep(const stance_muscle_params *p, const stance_muscle_curves *c,
                         double lmt, double a, double lm, mprep *e, vsolve *vs)
{
    double dfl, dfpe, dft, T, tol;
    e->flags = 0;
    e->clamped = 0;
    e->a = a;
    if (!(lm > p->lmin)) {
        e->clamped = lm < p->lmin ? 2 : 1;    /* 2: below the minimum, 1: at it */
        lm = p->lmin;
    }
    e->lm = lm;
    e->w = sqrt(lm * lm - p->h * p->h);       /* fiber length along the tendon */
    e->cosa = e->w / lm;
    e->ln = lm / p->lopt;
    e->fl = stance_curve_eval(c->fl, e->ln, &dfl);
    e->fpe = stance_curve_eval(c->fpe, e->ln, &dfpe);
    e->lt = lmt - e->w;
    e->ltn = e->lt / p->lts;
    e->ft = stance_curve_eval(c->ft, e->ltn, &dft);
    if (e->ltn < 1.0) e->flags |= STANCE_MUSCLE_SLACK;

    /* equilibrium along the fiber: a fL fV(v) + fPE + beta v = fT / cos(alpha) */
    e->afl = a * e->fl;
    T = e->ft / e->cosa - e->fpe;
    tol = 1e-13 + 1e-12 * (e->ft / e->cosa);
    vsolve_init(vs, c->fv, e->afl, p->beta, T, tol,
                (T - e->afl) / (e->afl * p->shape.fv_iso_slope + p->beta + 1e-300));   /* linearised */
}

/* the rest of the evaluation after the solve vs */
static int elastic_finish(const stance_muscle_params *p, const mprep *e, const vsolve *vs,
                          double vmt, stance_muscle_out *o, int penn)
{
    int flags = e->flags;
    double v = vs->best_v, fv = vs->best_y, fa, fp, fd, fm;
    if (!vs->ok) flags |= STANCE_MUSCLE_NOCONV;
    if (e->clamped == 2 || (e->clamped == 1 && v <= 0.0)) {
        v = 0.0;                                 /* OpenSim's clamped fiber state */
        fv = 1.0;
        flags |= STANCE_MUSCLE_CLAMPED;
    }
    fa = p->fmax * e->afl * fv;
    fp = p->fmax * e->fpe;
    fd = p->fmax * p->beta * v;
    fm = fa + fp + fd;

    o->tendon_force = p->fmax * e->ft;
    put_fiber(o, fa, fp, fd, fm, e->cosa, e->lm);
    o->fiber_velocity = v * p->vmax_mps;
    o->norm_fiber_length = e->ln;
    o->norm_fiber_velocity = v;
    o->tendon_length = e->lt;
    o->norm_tendon_length = e->ltn;
    o->tendon_velocity = vmt - o->fiber_velocity / e->cosa;
    put_shape(o, penn ? atan2(p->h, e->w) : NAN, e->cosa, e->a, e->fl, fv, e->fpe);
    o->ft = e->ft;
    o->residual = fm * e->cosa - o->tendon_force;
    o->iterations = vs->it;
    o->flags = flags;
    return flags;
}

/* the inputs' check and the activation's clamp; 1 if the evaluation is done here
 * (bad input, rigid tendon) */
static int eval_front(const stance_muscle_params *p, const stance_muscle_curves *c,
                      double lmt, double vmt, double *a, double lm, stance_muscle_out *o,
                      int penn)
{
    if (!(isfinite(lmt) && isfinite(vmt) && isfinite(*a) && (p->rigid || isfinite(lm)))) {
        out_nan(o, STANCE_MUSCLE_BADINPUT);
        return 1;
    }
    *a = clampd(*a, p->a_min, 1.0);
    if (p->rigid) {
        eval_rigid(p, c, lmt, vmt, *a, o, penn);
        return 1;
    }
    return 0;
}

static int muscle_eval(const stance_muscle_params *p, const stance_muscle_curves *c,
                       double lmt, double vmt, double a, double lm, stance_muscle_out *o,
                       int penn)
{
    mprep e;
    vsolve vs;
    if (eval_front(p, c, lmt, vmt, &a, lm, o, penn)) return o->flags;
    elastic_prep(p, c, lmt, a, lm, &e, &vs);
    while (!vs.done) vsolve_step(&vs);
    return elastic_finish(p, &e, &vs, vmt, o, penn);
}

/* p's own curves */
static stance_muscle_curves own_curves(const stance_muscle_params *p)
{
    stance_muscle_curves c;
    c.fl = &p->fl;
    c.fv = &p->fv;
    c.fpe = &p->fpe;
    c.ft = &p->ft;
    return c;
}

/* curve k (0 fl, 1 fv, 2 fpe, 3 ft) of p */
static const stance_curve *curve_k(const stance_muscle_params *p, int k)
{
    return k == 0 ? &p->fl : k == 1 ? &p->fv : k == 2 ? &p->fpe : &p->ft;
}

/* the same table: the fields before the cells and the cells in use (with the
 * sentinel), byte for byte */
static int same_table(const stance_curve *a, const stance_curve *b)
{
    const size_t head = offsetof(stance_curve, cell);
    if (a->ncell != b->ncell || a->exact != b->exact) return 0;
    return memcmp(a, b, head) == 0
           && memcmp(a->cell, b->cell, (size_t)(a->ncell + 1) * sizeof a->cell[0]) == 0;
}

void stance_muscle_curves_share(const stance_muscle_params *p, int n, int (*src)[4])
{
    int i, j, k;
    for (k = 0; k < 4; k++)
        for (i = 0; i < n; i++) {
            const stance_curve *c = curve_k(&p[i], k);
            src[i][k] = i;
            /* compare with the first muscle of each table met so far */
            for (j = 0; j < i; j++)
                if (src[j][k] == j && same_table(curve_k(&p[j], k), c)) {
                    src[i][k] = j;
                    break;
                }
        }
}

int stance_muscle_eval(const stance_muscle_params *p, double lmt, double vmt, double a,
                       double lm, stance_muscle_out *o)
{
    stance_muscle_curves c = own_curves(p);
    return muscle_eval(p, &c, lmt, vmt, a, lm, o, 1);
}

int stance_muscle_eval_forces(const stance_muscle_params *p, const stance_muscle_curves *c,
                              double lmt, double vmt, double a, double lm,
                              stance_muscle_out *o)
{
    stance_muscle_curves own;
    if (!c) {
        own = own_curves(p);
        c = &own;
    }
    return muscle_eval(p, c, lmt, vmt, a, lm, o, 0);
}

void stance_muscles_eval_forces(int n, const stance_muscle_params *p,
                                const stance_muscle_curves *c, const double *lmt,
                                const double *vmt, const double *a, const double *lm,
                                stance_muscle_out *o)
{
    mprep e[MUSCLE_GROUP];
    vsolve vs[MUSCLE_GROUP];
    int idx[MUSCLE_GROUP], np = 0, i, k;
    for (i = 0; i < n; i++) {
        double ai = a[i];
        int left;
        if (eval_front(&p[i], &c[i], lmt[i], vmt[i], &ai, lm[i], &o[i], 0)) {
            if (i + 1 < n || np == 0) continue;
        } else {
            elastic_prep(&p[i], &c[i], lmt[i], ai, lm[i], &e[np], &vs[np]);
            idx[np++] = i;
            if (np < MUSCLE_GROUP && i + 1 < n) continue;
        }
        /* independent solves side by side: the processor overlaps their chains */
        do {
            left = 0;
            for (k = 0; k < np; k++)
                if (!vs[k].done) {
                    vsolve_step(&vs[k]);
                    left |= !vs[k].done;
                }
        } while (left);
        for (k = 0; k < np; k++) elastic_finish(&p[idx[k]], &e[k], &vs[k], vmt[idx[k]], &o[idx[k]], 0);
        np = 0;
    }
}

/* ---------------------------------------------------------------------------- */
/* static equilibrium                                                            */
/* ---------------------------------------------------------------------------- */

/* normalised residual (fiber along tendon - tendon) / F0 at zero fiber velocity, its
 * derivative in l_M and the two forces */
static double static_residual(const stance_muscle_params *p, double lmt, double a, double lm,
                              double *dR, double *ffib, double *ften)
{
    double h2 = p->h * p->h, w = sqrt(lm * lm - h2), cosa = w / lm, ln = lm / p->lopt;
    double dfl, dfpe, dft, fl, fpe, ft, fib, dfib;
    fl = stance_curve_eval(&p->fl, ln, &dfl);
    fpe = stance_curve_eval(&p->fpe, ln, &dfpe);
    ft = stance_curve_eval(&p->ft, (lmt - w) / p->lts, &dft);
    fib = cosa * (a * fl + fpe);
    dfib = (w > 0 ? h2 / (w * lm * lm) : 0.0) * (a * fl + fpe)
         + cosa * (a * dfl + dfpe) / p->lopt;
    *dR = dfib + dft * (lm / w) / p->lts;
    *ffib = fib;
    *ften = ft;
    return fib - ft;
}

int stance_muscle_equilibrium(const stance_muscle_params *p, double lmt, double a,
                              double *lm_out, stance_muscle_out *out)
{
    int flags = 0, it;
    double wmin, ws, lo, hi, lm, R, dR, ffib, ften, lmn, width, Rprev = HUGE_VAL;
    stance_muscle_out tmp;

    if (!(isfinite(lmt) && isfinite(a))) {
        *lm_out = NAN;
        if (out) out_nan(out, STANCE_MUSCLE_BADINPUT);
        return STANCE_MUSCLE_BADINPUT;
    }
    a = clampd(a, p->a_min, 1.0);
    if (p->rigid) {
        stance_muscle_curves c = own_curves(p);
        flags = eval_rigid(p, &c, lmt, 0.0, a, out ? out : &tmp, 1);
        *lm_out = (out ? out : &tmp)->fiber_length;
        return flags;
    }
    wmin = sqrt(p->lmin * p->lmin - p->h * p->h);
    ws = lmt - p->lts;                         /* fiber along tendon with tendon at slack */
    if (ws <= wmin) {
        /* even the shortest fiber leaves the tendon slack */
        lm = p->lmin;
        flags |= STANCE_MUSCLE_CLAMPED | STANCE_MUSCLE_SLACK;
        goto done;
    }
    lo = p->lmin;
    hi = sqrt(p->h * p->h + ws * ws);
    R = static_residual(p, lmt, a, lo, &dR, &ffib, &ften);
    if (R > 0) {                               /* the shortest fiber outpulls the tendon */
        lm = lo;
        flags |= STANCE_MUSCLE_CLAMPED;
        goto done;
    }
    if (R == 0) { lm = lo; goto done; }
    R = static_residual(p, lmt, a, hi, &dR, &ffib, &ften);
    if (R <= 1e-13) { lm = hi; goto done; }    /* fiber slack at the slack tendon */

    /* start as OpenSim does: tendon stretched by 1 %, fiber takes the rest */
    lm = lmt - 1.01 * p->lts;
    lm = sqrt(p->h * p->h + lm * lm);
    if (!(lm > lo && lm < hi)) lm = 0.5 * (lo + hi);
    for (it = 0; it < 200; it++) {
        R = static_residual(p, lmt, a, lm, &dR, &ffib, &ften);
        if (fabs(R) <= 1e-10 * (ffib > ften ? ffib : ften) + 1e-14) break;
        if (R < 0) lo = lm; else hi = lm;
        width = hi - lo;
        if (width <= 4.0 * DBL_EPSILON * lm) break;
        lmn = dR > 0 ? lm - R / dR : NAN;
        /* bisect when Newton leaves the bracket or stops halving the residual */
        if (!(lmn > lo && lmn < hi) || fabs(R) > 0.5 * fabs(Rprev)) lmn = 0.5 * (lo + hi);
        Rprev = R;
        lm = lmn;
    }
    if (it >= 200) flags |= STANCE_MUSCLE_NOCONV;
done:
    *lm_out = lm;
    if (out) {
        int f = stance_muscle_eval(p, lmt, 0.0, a, lm, out);
        out->flags = f | flags;
        return out->flags;
    }
    return flags;
}

/* ---------------------------------------------------------------------------- */
/* activation dynamics                                                           */
/* ---------------------------------------------------------------------------- */

double stance_activation_deriv(const stance_muscle_params *p, double a, double u)
{
    double ue, ac, tau;
    if (!(u >= 0.0)) u = 0.0;                  /* also catches NaN */
    if (u > 1.0) u = 1.0;
    ue = u < p->a_min ? p->a_min : u;
    ac = clampd(a, p->a_min, 1.0);
    if (ue > ac)
        tau = p->t_act * (0.5 + 1.5 * ac);
    else
        tau = p->t_deact / (0.5 + 1.5 * ac);
    return (ue - a) / tau;
}
