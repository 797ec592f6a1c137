/* stance — muscle-tendon units: the Millard 2012 equilibrium muscle of OpenSim 4.0.
 *
 * Two parts:
 *
 * 1. Curves (src/muscle/muscle_curves.c). The four normalised characteristic curves of
 *    Millard et al. 2013 (J Biomech Eng 135:021005), built as OpenSim 4.0's
 *    SmoothSegmentedFunctionFactory builds them: a chain of quintic Bezier "corner"
 *    segments, each joining two points with given slopes, the inner control points
 *    placed a fraction c = 0.1 + 0.8*curviness of the way towards the intersection of
 *    the two tangent lines. Curves are C2 (curvature is zero at every join), and are
 *    extended linearly outside their Bezier domain with the end slopes.
 *      fL(l)   active force-length, l = fiber length / optimal fiber length
 *      fV(v)   force-velocity, v = fiber velocity / (l_opt * v_max), v < 0 shortening
 *      fPE(l)  passive fiber force-length
 *      fT(lt)  tendon force-length, lt = tendon length / tendon slack length
 *    The exact curve y(x) needs the Bezier parameter u with x(u) = x: this is solved
 *    to machine precision by stance_curve_eval_exact (the reference). The fast
 *    evaluator stance_curve_eval reads a per-curve table of quintic Hermite cells
 *    (exact value, slope and curvature at nodes equally spaced in the Bezier
 *    parameter of each segment, so the table is itself C2). Each segment is refined
 *    (cells doubled) at build until the table is within STANCE_CURVE_TABLE_TOL
 *    (value) and STANCE_CURVE_TABLE_DTOL (slope) of the exact curve at 5 check
 *    points inside every cell; the errors found are stored in the curve (tab_err,
 *    tab_derr). Stated bound, verified by the tests on dense sampling:
 *        |table - exact|   <= STANCE_CURVE_ERR_BOUND = 1e-10   (normalised force)
 *        |table' - exact'| <= STANCE_CURVE_DERR_BOUND = 1e-7 * max(1, max |slope|)
 *    (measured for the default curves: value <= 1.0e-11, slope <= 4.2e-9 relative,
 *    with 320 / 352 / 160 / 256 cells for fL / fV / fPE / fT). If a curve's shape
 *    parameters are so extreme that 512 cells cannot meet the bound, the curve is
 *    flagged exact and evaluated by the Bezier solve instead (slower, same API).
 *
 * 2. The muscle (src/muscle/muscle.c): per-muscle parameters built once from a const model,
 *    the fiber-velocity solve of the elastic-tendon equilibrium model with fiber
 *    damping, the rigid-tendon mode, static equilibrium initialisation and the
 *    first-order activation dynamics of Kaminishi et al. 2019, Eqs 4-5.
 *
 * Everything here is reentrant: parameters are built once and then only read (share
 * them between threads); there is no global or static mutable state.
 *
 * Model equations (elastic tendon). With fiber length l_M, pennation alpha (constant
 * thickness h = l_opt sin alpha0, sin alpha = h / l_M), tendon length
 * l_T = l_MT - l_M cos alpha, normalised fiber length l = l_M / l_opt, normalised fiber
 * velocity v = (dl_M/dt) / (l_opt v_max):
 *     tendon force      F_T = F0 fT(l_T / l_ts)
 *     fiber force       F_M = F0 (a fL(l) fV(v) + fPE(l) + beta v)         (along fiber)
 *     equilibrium       F_M cos alpha = F_T                                  (Eq 17 of
 *                       Kaminishi 2019 is F_M without the damping term)
 * Given l_MT (the path), a and l_M (the states), the equilibrium is solved for v, and
 * dl_M/dt = v l_opt v_max is the fiber-length state derivative. dl_MT/dt (v_MT) is
 * not needed by the elastic solve; it is used in rigid-tendon mode and for the
 * tendon velocity output.
 */
#ifndef STANCE_MUSCLE_H
#define STANCE_MUSCLE_H

#include <stddef.h>
#include "stance/model/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------------------ */
/* curves                                                                          */
/* ------------------------------------------------------------------------------ */

#define STANCE_CURVE_MAX_SEG    5      /* Bezier segments per curve (fL has 5)       */
#define STANCE_CURVE_MAX_CELLS  512    /* Hermite cells per curve (all segments)     */
#define STANCE_CURVE_NBUCKET    2048   /* uniform lookup buckets per curve           */
#define STANCE_CURVE_INSIDE     0x8000 /* bucket flag: the bucket lies inside its cell */
#define STANCE_CURVE_TABLE_TOL  1e-11  /* refinement target at build (value)         */
#define STANCE_CURVE_TABLE_DTOL 1e-8   /* refinement target (slope / max(1,|y'|max)) */
#define STANCE_CURVE_ERR_BOUND  1e-10  /* stated max |table - exact| (value)         */
#define STANCE_CURVE_DERR_BOUND 1e-7   /* stated max |table' - exact'| / max(1,|y'|max) */

/* one table cell: y = sum_j q[j] t^j, t = (x - x0) * invh in [0,1] */
typedef struct stance_curve_cell {
    double x0, invh;
    double q[6];
} stance_curve_cell;

typedef struct stance_curve {
    int    nseg;                                  /* Bezier segments                 */
    double ctl_x[STANCE_CURVE_MAX_SEG][6];        /* control points, x               */
    double ctl_y[STANCE_CURVE_MAX_SEG][6];        /* control points, y               */
    double x_lo, x_hi;                            /* Bezier domain                   */
    double y_lo, y_hi;                            /* y(x_lo), y(x_hi)                */
    double dy_lo, dy_hi;                          /* slopes of the linear extensions */
    /* Hermite table. Segment s is cut into seg_ncell[s] cells at equal steps of the
     * Bezier parameter u (so cells are short where the curve bends sharply); each cell
     * interpolates the exact value, slope and curvature at its ends. A uniform bucket
     * array gives the first candidate cell for x, flagged STANCE_CURVE_INSIDE when the
     * bucket (widened by 1e-9 of its width, far more than the rounding of the bucket
     * index) lies inside that cell, which is then x's cell without a search. If the refinement cannot meet the
     * tolerance within the capacity, exact = 1 and stance_curve_eval falls back to the
     * exact (slow) evaluation, so the error bound always holds. */
    int    exact;
    int    ncell;
    int    seg_ncell[STANCE_CURVE_MAX_SEG];
    double tab_err;                               /* max value error found at build  */
    double tab_derr;                              /* max slope error found at build  */
    double max_slope;                             /* max |dy/dx| at the table nodes  */
    double bucket_scale;                          /* STANCE_CURVE_NBUCKET / (x_hi - x_lo) */
    unsigned short bucket[STANCE_CURVE_NBUCKET];
    stance_curve_cell cell[STANCE_CURVE_MAX_CELLS + 1];   /* + sentinel (x0 = x_hi)  */
} stance_curve;

/* The shape parameters of the four curves (OpenSim property names in comments).
 * stance_curve_shape_default fills OpenSim 4.0's class defaults. */
typedef struct stance_curve_shape {
    /* ActiveForceLengthCurve */
    double fl_min_active;        /* min_norm_active_fiber_length   0.47 - 0.0259 */
    double fl_transition;        /* transition_norm_fiber_length   0.73          */
    double fl_max_active;        /* max_norm_active_fiber_length   1.8123        */
    double fl_shallow_slope;     /* shallow_ascending_slope        0.8616        */
    double fl_min_value;         /* minimum_value                  0.1           */
    /* ForceVelocityCurve */
    double fv_conc_slope_vmax;   /* concentric_slope_at_vmax       0             */
    double fv_conc_slope_near;   /* concentric_slope_near_vmax     0.25          */
    double fv_iso_slope;         /* isometric_slope                5             */
    double fv_ecc_slope_vmax;    /* eccentric_slope_at_vmax        0             */
    double fv_ecc_slope_near;    /* eccentric_slope_near_vmax      0.15          */
    double fv_ecc_max;           /* max_eccentric_velocity_force_multiplier 1.4  */
    double fv_conc_curviness;    /* concentric_curviness           0.6           */
    double fv_ecc_curviness;     /* eccentric_curviness            0.9           */
    /* FiberForceLengthCurve */
    double fpe_strain_zero;      /* strain_at_zero_force           0             */
    double fpe_strain_one;       /* strain_at_one_norm_force       0.7           */
    double fpe_k_low;            /* stiffness_at_low_force         0.2           */
    double fpe_k_one;            /* stiffness_at_one_norm_force    2/(e1-e0)     */
    double fpe_curviness;        /* curviness                      0.75          */
    /* TendonForceLengthCurve */
    double ft_strain_one;        /* strain_at_one_norm_force       0.049         */
    double ft_k_one;             /* stiffness_at_one_norm_force    1.375/e       */
    double ft_force_toe;         /* norm_force_at_toe_end          2/3           */
    double ft_curviness;         /* curviness                      0.5           */
} stance_curve_shape;

void stance_curve_shape_default(stance_curve_shape *s);

/* Curve builders. Parameters are checked as OpenSim checks them; on error they return
 * -1 with a message in err (which may be NULL), else 0. */
int stance_curve_build_fl(stance_curve *c, double x0, double x1, double x3,
                          double shallow_slope, double min_value, char *err, size_t errlen);
int stance_curve_build_fv(stance_curve *c, double conc_slope_vmax, double conc_slope_near,
                          double iso_slope, double ecc_slope_vmax, double ecc_slope_near,
                          double ecc_max, double conc_curviness, double ecc_curviness,
                          char *err, size_t errlen);
int stance_curve_build_fpe(stance_curve *c, double strain_zero, double strain_one,
                           double k_low, double k_one, double curviness,
                           char *err, size_t errlen);
int stance_curve_build_ft(stance_curve *c, double strain_one, double k_one,
                          double force_toe, double curviness, char *err, size_t errlen);

/* Exact curve: solves x(u) = x on the Bezier segment to machine precision. Returns y;
 * dydx and d2ydx2 may be NULL. */
double stance_curve_eval_exact(const stance_curve *c, double x, double *dydx, double *d2ydx2);

/* Inverse of a strictly increasing curve (fV): the x with y(x) = y, exact (Bezier
 * solve on the y control points). Outside [y_lo, y_hi] it follows the linear
 * extensions when their slope is > 0 and is clamped to x_lo / x_hi otherwise.
 * dxdy may be NULL (it is +inf where the curve is flat). */
double stance_curve_inverse(const stance_curve *c, double y, double *dxdy);

/* Fast table evaluation: value, slope in *dydx (must not be NULL). */
static inline double stance_curve_eval(const stance_curve *c, double x, double *dydx)
{
    int b, k;
    double t;
    const stance_curve_cell *q;
    if (!(x > c->x_lo)) {
        if (x != x) { *dydx = x; return x; }       /* NaN in, NaN out */
        *dydx = c->dy_lo;
        return c->y_lo + c->dy_lo * (x - c->x_lo);
    }
    if (x >= c->x_hi) {
        *dydx = c->dy_hi;
        return c->y_hi + c->dy_hi * (x - c->x_hi);
    }
    if (c->exact) return stance_curve_eval_exact(c, x, dydx, NULL);
    b = (int)((x - c->x_lo) * c->bucket_scale);
    if (b >= STANCE_CURVE_NBUCKET) b = STANCE_CURVE_NBUCKET - 1;
    k = c->bucket[b];
    if (k & STANCE_CURVE_INSIDE) {
        k &= ~STANCE_CURVE_INSIDE;
    } else {
        while (x >= c->cell[k + 1].x0) k++;
        while (k > 0 && x < c->cell[k].x0) k--;
    }
    q = &c->cell[k];
    t = (x - q->x0) * q->invh;
    *dydx = (q->q[1] + t * (2.0 * q->q[2] + t * (3.0 * q->q[3] + t * (4.0 * q->q[4]
             + t * 5.0 * q->q[5])))) * q->invh;
    return q->q[0] + t * (q->q[1] + t * (q->q[2] + t * (q->q[3] + t * (q->q[4] + t * q->q[5]))));
}

/* ------------------------------------------------------------------------------ */
/* muscle parameters                                                               */
/* ------------------------------------------------------------------------------ */

/* Rigid tendon (model field mtu_tendon STANCE_TENDON_RIGID, OpenSim's
 * ignore_tendon_compliance true): l_M = sqrt(h^2 + (l_MT - l_ts)^2),
 * dl_M/dt = v_MT cos(alpha), no fiber-length state, tendon force = fiber force along the
 * tendon (>= 0: the damping force is saturated so that the fiber never pushes, as OpenSim
 * does). Compliant (the default, as in OpenSim): the elastic-tendon equilibrium above.
 * `stance import --rigid-tendons RATIO` makes the muscles with l_ts < RATIO l_opt rigid
 * (params/README.md, "OpenSim import rules"). */

/* OpenSim 4.0: fiber damping below this is treated as 0 (undamped model). */
#define STANCE_MIN_DAMPING 0.001

typedef struct stance_muscle_params {
    char   name[STANCE_NAME_MAX];
    double fmax;            /* F0, max isometric force (N)                           */
    double lopt;            /* optimal fiber length (m)                              */
    double lts;             /* tendon slack length (m)                               */
    double alpha0;          /* pennation angle at optimal fiber length (rad)         */
    double vmax;            /* max contraction velocity (l_opt / s)                  */
    double vmax_mps;        /* = vmax * lopt (m/s)                                   */
    double h;               /* parallelogram height l_opt sin(alpha0) (m)            */
    double alpha_max;       /* maximum pennation angle acos(0.1) (OpenSim 4.0)       */
    double lmin;            /* minimum fiber length (m):
                               max(fl_min_active l_opt, h / sin(alpha_max))          */
    double beta;            /* fiber damping (0 = undamped)                          */
    int    damped;          /* beta >= STANCE_MIN_DAMPING                            */
    int    rigid;           /* 1: rigid tendon (no fiber-length state)               */
    double a_min;           /* minimum activation                                    */
    double a_default;       /* default activation                                    */
    double t_act, t_deact;  /* activation / deactivation time constants (s)          */
    stance_curve_shape shape;  /* the curve parameters in use (after the adjustments
                                  below)                                             */
    stance_curve fl, fv, fpe, ft;
} stance_muscle_params;

/* Build the parameters of one Millard2012 muscle from the five core values and the
 * mtu_param vector (mp may be NULL: all unset; NaN entries = OpenSim default).
 * OpenSim 4.0 rules applied (Millard2012EquilibriumMuscle::extendFinalizeFromProperties):
 *   - damped model (beta >= 0.001, default 0.1): fL minimum_value := 0 and
 *     fV concentric/eccentric_slope_at_vmax := 0, whatever the file says;
 *     minimum_activation clamped to [0, 1];
 *   - undamped model: beta := 0, minimum_value := max(minimum_value, 0.1), both
 *     slopes at vmax := 0.1 if either is < 0.1, minimum_activation in [0.01, 1];
 *   - the optional FiberForceLengthCurve parameters (stiffness_at_low_force,
 *     stiffness_at_one_norm_force, curviness) must all be set or all unset, and
 *     likewise the TendonForceLengthCurve ones (stiffness, norm_force_at_toe_end,
 *     curviness).
 * rigid is 0 (compliant tendon); the caller may set it to 1 after building and before
 * the run. Returns 0, or -1 with a message in err. */
int stance_muscle_params_init(stance_muscle_params *p, const char *name, double fmax,
                              double lopt, double lts, double alpha0, double vmax,
                              const double *mp, char *err, size_t errlen);

/* The same for muscle i of a model (must be of type millard2012), rigid from the
 * model's mtu_tendon. */
int stance_muscle_params_build(const stance_model *m, int i, stance_muscle_params *p,
                               char *err, size_t errlen);

/* All m->nmtu muscles into p[0..nmtu), as stance_muscle_params_build each, bit for bit,
 * but each curve whose builder inputs equal an earlier muscle's is copied from it
 * instead of built again (the 70 muscles of gait2392 share OpenSim's default curves:
 * 4 builds instead of 280). Returns 0, or -1 with "muscle NAME: why" in err. */
int stance_muscle_params_build_all(const stance_model *m, stance_muscle_params *p,
                                   char *err, size_t errlen);

/* number of muscle states: 1 (activation) in rigid mode, 2 (activation, fiber length)
 * otherwise */
static inline int stance_muscle_nstate(const stance_muscle_params *p)
{
    return p->rigid ? 1 : 2;
}

/* ------------------------------------------------------------------------------ */
/* muscle evaluation                                                               */
/* ------------------------------------------------------------------------------ */

/* flags (bits) of stance_muscle_out.flags and of the return values */
#define STANCE_MUSCLE_NOCONV    1  /* the velocity / equilibrium solve did not converge
                                      to tolerance: the best iterate is returned     */
#define STANCE_MUSCLE_CLAMPED   2  /* fiber at its minimum length and not lengthening:
                                      velocity set to 0 (OpenSim's clamped state)    */
#define STANCE_MUSCLE_SLACK     4  /* tendon shorter than its slack length           */
#define STANCE_MUSCLE_BADINPUT  8  /* non-finite input; outputs are NaN              */

typedef struct stance_muscle_out {
    double tendon_force;        /* N: force the unit applies to its path (F_T)        */
    double active_force;        /* N: F0 a fL fV, along the fiber                      */
    double passive_force;       /* N: F0 fPE, along the fiber                          */
    double damping_force;       /* N: F0 beta v, along the fiber                       */
    double fiber_force;         /* N: sum of the three                                 */
    double fiber_force_along_tendon; /* N: fiber_force cos(alpha)                     */
    double fiber_length;        /* m: l_M used (clamped to >= lmin)                    */
    double fiber_velocity;      /* m/s: dl_M/dt; the state derivative in elastic mode,
                                   v_MT cos(alpha) (not a state) in rigid mode        */
    double norm_fiber_length;   /* l_M / l_opt                                         */
    double norm_fiber_velocity; /* dl_M/dt / (l_opt v_max)                             */
    double tendon_length;       /* m                                                   */
    double norm_tendon_length;  /* l_T / l_ts                                          */
    double tendon_velocity;     /* m/s: v_MT - (dl_M/dt) / cos(alpha)                  */
    double pennation;           /* rad                                                 */
    double cos_pennation;
    double activation;          /* a used (clamped to [a_min, 1])                      */
    double fl, fv, fpe, ft;     /* curve values                                        */
    double residual;            /* N: F_M cos(alpha) - F_T after the solve            */
    int    iterations;          /* solver iterations                                   */
    int    flags;               /* STANCE_MUSCLE_* bits                                */
} stance_muscle_out;

/* Evaluate one muscle: given the path length l_MT and lengthening speed v_MT, the
 * activation a and (elastic mode) the fiber length state l_M, solve the force
 * equilibrium for the fiber velocity (safeguarded Newton on v with bracket
 * tracking and bisection fallback; the residual is strictly increasing in v since
 * fV' >= 0 and beta > 0) and fill out. In rigid mode l_M is ignored and follows from
 * the geometry. Never aborts: returns out->flags (0 = converged, normal state). */
int stance_muscle_eval(const stance_muscle_params *p, double lmt, double vmt, double a,
                       double lm, stance_muscle_out *out);

/* The four curves a muscle is evaluated with: its own (p->fl, ...) or another
 * muscle's bit-identical copies, so that muscles sharing curves read one table
 * (stance_sim_prepare finds them: a table is about 37 kB, 70 muscles' own copies do
 * not stay in cache). */
typedef struct stance_muscle_curves {
    const stance_curve *fl, *fv, *fpe, *ft;
} stance_muscle_curves;

/* For each muscle i of p[0..n) and each of its curves k (0 fl, 1 fv, 2 fpe, 3 ft), the
 * first muscle j <= i whose curve k is bit-identical (the same table: what
 * stance_curve_eval reads), into src[i][k]. */
void stance_muscle_curves_share(const stance_muscle_params *p, int n, int (*src)[4]);

/* stance_muscle_eval with the curves c (NULL: p's own) and without out->pennation,
 * which is NaN (the one output needing a trigonometric function; out->cos_pennation
 * is set): the simulation's derivative, which does not read the angle. With curves
 * bit-identical to p's, every other output is bit for bit that of stance_muscle_eval. */
int stance_muscle_eval_forces(const stance_muscle_params *p, const stance_muscle_curves *c,
                              double lmt, double vmt, double a, double lm,
                              stance_muscle_out *out);

/* stance_muscle_eval_forces of muscles 0..n-1 (p[i] with the curves c[i] at lmt[i],
 * vmt[i], a[i], lm[i], into out[i]; the flags in out[i].flags), bit for bit the same,
 * with the velocity solves of four elastic-tendon muscles at a time run side by side
 * (each solve is a chain of dependent curve evaluations; the chains overlap). */
void stance_muscles_eval_forces(int n, const stance_muscle_params *p,
                                const stance_muscle_curves *c, const double *lmt,
                                const double *vmt, const double *a, const double *lm,
                                stance_muscle_out *out);

/* Static equilibrium: the fiber length l_M that balances fiber (a fL + fPE, zero fiber
 * velocity) and tendon along the tendon at activation a and path length l_MT. Bracketed
 * between the minimum fiber length and the length at which the tendon is slack;
 * safeguarded Newton with bisection, converged to
 *   |F_M cos(alpha) - F_T| <= 1e-10 max(F_T, F_M cos alpha) + 1e-14 F0
 * (or the bracket shrunk to a few ulps).
 * *lm receives the length (lmin, with STANCE_MUSCLE_CLAMPED, when even the shortest
 * fiber pulls harder than the tendon). In rigid mode *lm is the geometric length.
 * out (may be NULL) receives stance_muscle_eval at (l_MT, v_MT = 0, a, *lm).
 * Returns the flags. */
int stance_muscle_equilibrium(const stance_muscle_params *p, double lmt, double a,
                              double *lm, stance_muscle_out *out);

/* The partial derivatives of a muscle's outputs in its inputs, at the point of a
 * stance_muscle_eval (src/muscle/muscle_partials.c), analytic from the curves' slopes
 * (for the stiff integrator's Jacobian, include/stance/sim/stiff.h). Activation held
 * fixed. Elastic mode: F_T = F0 fT((l_MT - l_M cos alpha) / l_ts) depends on l_MT and
 * l_M, and dl_M/dt = l_opt v_max v on both through the equilibrium
 *   R(v, l_MT, l_M) = a fL fV(v) + fPE + beta v - fT / cos alpha = 0,
 *   dv/dx = -(dR/dx) / (dR/dv),  dR/dv = a fL fV' + beta;
 * dl_M/dt does not depend on v_MT. Rigid mode: F_T = F_M cos alpha on l_MT and v_MT, no
 * fiber state. Where the output is held (clamped fiber: v = 0; slack rigid tendon;
 * a rigid tendon whose damping is saturated: F_T = 0) the held output's partials are
 * 0, and so are dl_M/dt's where dR/dv = 0. */
typedef struct stance_muscle_partials {
    double dF_dlmt;         /* dF_T / dl_MT (N/m)                                     */
    double dF_dvmt;         /* dF_T / dv_MT (N s/m), rigid mode only                  */
    double dF_dlm;          /* dF_T / dl_M (N/m), elastic mode only                   */
    double dv_dlmt;         /* d(dl_M/dt) / dl_MT (1/s), elastic mode only            */
    double dv_dlm;          /* d(dl_M/dt) / dl_M (1/s), elastic mode only             */
} stance_muscle_partials;

/* the partials at (l_MT, v_MT) of o, the output of stance_muscle_eval there (with the
 * same p) */
void stance_muscle_partials_eval(const stance_muscle_params *p, const stance_muscle_out *o,
                                 double lmt, double vmt, stance_muscle_partials *d);

/* Activation dynamics, Kaminishi 2019 Eqs 4-5 (= OpenSim 4.0 Millard2012):
 *   da/dt = (u' - a) / tau,   tau = t_act (0.5 + 1.5 a')    if u' > a'
 *                             tau = t_deact / (0.5 + 1.5 a') otherwise,
 * with u clamped to [0, 1] and then raised to a_min (u' = clamp(u, a_min, 1), as
 * OpenSim does), and a' = clamp(a, a_min, 1) used in tau and in the comparison.
 * The clamp of a to [a_min, 1] is enforced by the dynamics: at a = a_min the
 * derivative is >= 0 and at a = 1 it is <= 0, and an a that an integrator pushed
 * slightly outside is driven back (the numerator uses the unclamped a). Forces always
 * use clamp(a, a_min, 1). */
double stance_activation_deriv(const stance_muscle_params *p, double a, double u);

#ifdef __cplusplus
}
#endif

#endif
