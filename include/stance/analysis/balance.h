/* stance — static balance: feed-forward activations that hold the initial posture at
 * rest (static optimisation), an alternative to the paper's Eq 7 u_ff.
 *
 * Why: Eq 7's u_ff is the mean activation of a zero-delay feedback run over 3–5 s. It
 * reflects what the feedback did while the body moved, not what holds it still; with
 * low gains it tips the body from t = 0 (params/study/knee_limit/README.md). A u_ff
 * whose muscle forces balance gravity, the floor and the coordinate limits at rest
 * leaves the feedback only the disturbance to fight.
 *
 * The problem, at the posture q0 with q̇ = 0 and every fiber in static equilibrium:
 *   required generalized force   τ_req = ID(q0, q̇ = 0, q̈ = 0; floor at rest) − τ_limits
 *   muscles                      τ_mus(u) = Σ_i F_i(u_i) g_i,
 * g_i = −dL_i/dq (the generalized force of a unit tension, moving points included),
 * F_i(u) the tendon force of muscle i in static equilibrium at activation u. Find
 *   min ½ Σ_i (u_i − r_i)²   s.t.  τ_mus(u) = τ_req on the joint coordinates,
 *                                  lo ≤ u_i ≤ hi,
 * r = 0 (minimal activation, the classic static optimisation with exponent 2) or a
 * reference u_ff (the nearest balanced pattern to, e.g., an Eq 7 candidate: it keeps
 * the candidate's co-contraction and removes its net torque). The pelvis rows cannot
 * be changed by muscles (internal forces do no work on a rigid motion of the whole
 * body); they are the posture's own imbalance and are reported.
 *
 * F_i is nonlinear in u (the tendon stretch moves the fiber on its force-length
 * curve), so the constraint is linearised at the current u (dF_i/du by differences of
 * the equilibrium solve) and the quadratic programme solved again until the torque
 * residual is below tolerance (sequential QP, usually 3–5 rounds).
 *
 * The quadratic programme (stance_balance_qp) is solved in its dual: for multipliers
 * λ the minimiser is u_i(λ) = clamp(r_i + (Aᵀλ)_i / w_i, lo_i, hi_i), the dual function
 * is concave and piecewise quadratic, and semismooth Newton steps with an exact line
 * search (bisection on the dual's slope) maximise it. Redundant equality rows (the left
 * and right hip of a symmetric pattern) are handled by a pseudo-inverse of the free-set
 * Hessian. An infeasible problem shows as a residual that stops decreasing. */
#ifndef STANCE_BALANCE_H
#define STANCE_BALANCE_H

#include <stddef.h>

#include "stance/sim/world.h"

#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_BALANCE_MAX_ROW 32   /* equality rows of the QP */

/* min Σ_i ½ w_i (u_i − r_i)² s.t. A u = b, lo ≤ u ≤ hi, for n variables and mrow rows
 * (A row-major mrow × n). w_i > 0; r may be NULL (0). Converged when
 * max_j |(A u − b)_j| <= tol. u[n] gets the solution, lambda[mrow] (may be NULL) the
 * multipliers; *iters (may be NULL) the Newton iterations. Returns 0, or -1 if the
 * residual could not be brought below tol (the constraints are infeasible within the
 * bounds; u then holds the best point found and lambda its multipliers). */
int stance_balance_qp(int n, int mrow, const double *A, const double *b, const double *w,
                      const double *r, const double *lo, const double *hi, double tol,
                      double *u, double *lambda, int *iters);

typedef struct stance_balance_spec {
    const double *uref;   /* reference activation per muscle (nmtu), NULL = 0            */
    double umin, umax;    /* bounds; umin is raised to each muscle's a_min [0, 1]        */
    int    symmetric;     /* 1: one value per right/left pair (a u_ff file per type) [1] */
    double tol;           /* joint-torque residual, N m [1e-6]                           */
    int    max_rounds;    /* sequential-QP rounds [50]                                   */
} stance_balance_spec;

void stance_balance_spec_default(stance_balance_spec *spec);

typedef struct stance_balance_report {
    int    rounds;                          /* sequential-QP rounds                     */
    int    qp_iterations;                   /* Newton iterations, all rounds            */
    int    njoint;                          /* joint coordinates (rows)                 */
    int    joint_dof[STANCE_MAX_COORD];     /* their indices in q                       */
    double tau_req[STANCE_MAX_COORD];       /* required generalized force (nq), N m / N */
    double tau_passive[STANCE_MAX_COORD];   /* muscles at their lowest activation (nq)  */
    double tau_mus[STANCE_MAX_COORD];       /* muscles at the solution (nq)             */
    double joint_residual;                  /* max |τ_mus − τ_req| over the joint rows  */
    double base_residual;                   /* max |τ_req| over the pelvis rows         */
    double muscle_base;                     /* max |τ_mus| over the pelvis rows (≈ 0)   */
    double sumsq;                           /* Σ u² over the muscles                    */
    double dist2;                           /* Σ (u − uref)² over the muscles           */
    int    at_lower, at_upper;              /* muscles at a bound                       */
} stance_balance_report;

/* The generalized force the muscles must supply to hold q (at rest, floor at floor_y)
 * and that of the limits: tau_req[nq] = ID − τ_limits. d is scratch (its state is
 * overwritten). */
void stance_balance_required(const stance_model *m, const stance_contact *c,
                             const double *q, double floor_y, stance_data *d,
                             double *tau_req);

/* Solve for the balancing activations u[nmtu] of world w at its posture. Returns 0,
 * or -1 with a message (infeasible: the residual per joint coordinate is named). rep
 * (may be NULL) gets the details. */
int stance_balance_uff(const stance_world *w, const stance_balance_spec *spec, double *u,
                       stance_balance_report *rep, char *err, size_t errlen);

/* The same with a prescribed co-contraction: the balanced pattern nearest to c·uref
 * (uref = spec->uref, or all ones if NULL) with c >= 0 chosen by bisection so that
 * Σ u² over the variables (the muscle types when symmetric) equals target. *c_out (may
 * be NULL) gets c. Returns 0, or -1 with a message (target outside what balanced
 * patterns reach). */
int stance_balance_uff_norm(const stance_world *w, const stance_balance_spec *spec,
                            double target, double *u, double *c_out,
                            stance_balance_report *rep, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
