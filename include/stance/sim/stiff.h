/* stance — the stiff terms of the simulation, for the linearly implicit Rosenbrock
 * methods ROS34PW2 and ROS2 (stance/integrate/integrator.h, STANCE_INT_ROS3, _ROS2).
 *
 * Why: what holds the explicit methods at ~1 ms steps is not accuracy but a few stiff
 * terms: the friction law's steep viscous branch (about 2400/s for half the body weight
 * on a 1.5 kg foot), the elastic foundation under the feet and, with compliant tendons,
 * the fibers of short tendons (dl_M'/dl_M down to -2600/s on the all-compliant model).
 * Both methods keep their order for any matrix J (W-methods), so J only has to contain
 * the stiff terms; the rest of the dynamics stays explicit.
 *
 * J, at (t, y), y = (q, qd, a, l_M) as in sim.h:
 *   dq'/dqd   = I                                  (q' = qd)
 *   dqd'/dq   = M^-1 (K - R^T diag(dF/dl_MT) R)
 *   dqd'/dqd  = M^-1 (D - R^T diag(dF/dv_MT) R)
 *   dqd'/dl_M = M^-1 R^T diag(dF/dl_M)
 *   dl_M'/dq  = -diag(dv/dl_MT) R,   dl_M'/dl_M = diag(dv/dl_M),   dl_M'/dqd = 0
 *     K, D: the floor's generalized stiffness and damping, J_o^T (dwrench/dpose) J_b
 *     and J_o^T (dwrench/dtwist) J_b over the contact meshes (J_b: the mesh body's
 *     twist (w, v_origin) per unit qd; J_o: the twist about the ground origin, which the
 *     wrench's moment refers to); M the mass matrix (CRBA); R = -dL^MT/dq the moment
 *     arms (nmtu x nq, each row nonzero only between the muscle's first and last body);
 *     F the tendon forces and v = dl_M/dt, their partials analytic from the curves
 *     (stance_muscle_partials: dF/dv_MT of the rigid tendons, the rest of the elastic
 *     ones). Left out: the moment arms' own change with q at a fixed tension, the
 *     limits, the bushings, Coriolis and gravity terms; every entry of the activations (explicit, and
 *     so is the feedback).
 *   Measured (tests/test_stiff.c, all-compliant model at 0.55 s of the 270 deg run):
 *   the blocks with the muscles agree with central differences of the whole derivative
 *   to 1e-8 of their largest entry.
 *   ROS2 (fixed step) takes the floor's terms only: with the muscles' terms its error
 *   stops converging (1.5 s at 270 deg, rigid22: joint errors 1.1e-3, 1.7e-3, 2.2e-3
 *   rad at 2, 1, 0.5 ms against 2.7e-3, 6.6e-4, 7.5e-4 without them). ROS34PW2 takes
 *   them all: on the all-compliant model, 5 s at 270 deg, rtol 1e-3, 1 995 steps instead
 *   of 5 243 (J 2.9 % off the reference instead of 29 %); rigid22: 1 342 instead of
 *   1 643. Activation blocks (da'/da, and the undelayed controller's slopes da'/dq,
 *   da'/dqd, with dF/da and dv/da) are left out: 1 912-2 160 steps, no
 *   fewer; the steps are held by accuracy, not stability (see src/sim/README.md).
 * df/dt: the floor's acceleration through the friction law (dqd'/dt = -M^-1 J_o^T
 * (dwrench/dv_origin) a_floor); a horizontal shift of the unbounded floor changes nothing.
 *
 * The solve W k = r (W = I - g J): each fiber eliminated through its own row,
 *   k_l = lam (r_l - g (dv/dl_MT) R k_q),   lam = 1 / (1 - g dv/dl_M),
 * leaves one nq x nq system,
 *   (M - g D' - g^2 Ke) k_qd = M r_qd + g Ke r_q + g R^T diag(lam dF/dl_M) r_l,
 *   k_q = r_q + g k_qd,   k_a = r_a,
 *   D' = D - R^T diag(dF/dv_MT) R,
 *   Ke = K - R^T diag(dF/dl_MT) R - g R^T diag(lam (dF/dl_M) (dv/dl_MT)) R,
 * factored once per step by LU with partial pivoting (D and K are not symmetric); the
 * R^T diag R sums run over each muscle's nonzero moment arms only. */
#ifndef STANCE_STIFF_H
#define STANCE_STIFF_H

#include "stance/sim/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* the default fixed step of ROS2 (s): see tests/test_stiff.c and README for what it
 * costs in accuracy */
#define STANCE_ROS2_STEP 1e-3

/* Reuse of J. ROS34PW2: J (df/dt with it) is computed afresh at most every
 * STANCE_STIFF_REUSE steps, as soon as a coordinate moved by more than
 * STANCE_STIFF_REUSE_DQ since, or when a step is retried a second time from the same t;
 * in between only W is formed and factored again (g changes with h). Measured, 5 s at
 * 270 deg, rtol 1e-3, user CPU: all-compliant 0.30 s, against 0.41 s with the ROS2
 * rule below and 0.48 s with a fresh J every step, the same steps within 1 %.
 * ROS2: J afresh every STANCE_ROS2_REUSE steps, beyond STANCE_ROS2_REUSE_DQ, while the
 * floor accelerates and on every retry. */
#define STANCE_STIFF_REUSE    16
#define STANCE_STIFF_REUSE_DQ 3e-2
#define STANCE_ROS2_REUSE     8
#define STANCE_ROS2_REUSE_DQ  1e-3

typedef struct stance_stiff stance_stiff;

/* workspace for runs of s (NULL if out of memory); free with stance_stiff_free */
stance_stiff *stance_stiff_create(const stance_sim *s);
void stance_stiff_free(stance_stiff *w);

/* forget the reused J and everything its reuse rule counts (the prepares since, the
 * last prepare's time: no retry is counted across runs): the next prepare computes it
 * afresh, as on a fresh workspace (stance_run_reset calls it, so that a run never
 * depends on the run before it) */
void stance_stiff_reset(stance_stiff *w);

/* The integrator's callbacks (ctx = the run, whose r->stiff is the workspace):
 * w_prepare forms and factors W at (t, y) with g = gamma h and writes df/dt into ft;
 * w_solve applies W^-1 in place. 0 ok, 1 if W is singular. */
int stance_stiff_prepare(void *ctx, double t, const double *y, double g, double *ft);
int stance_stiff_solve(void *ctx, double *v);

/* The Jacobian blocks of the last stance_stiff_prepare, for tests: M, K, D (nq x nq,
 * row-major). */
const double *stance_stiff_mass(const stance_stiff *w);
const double *stance_stiff_K(const stance_stiff *w);
const double *stance_stiff_D(const stance_stiff *w);
/* the moment arms R = -dL^MT/dq into R (nmtu x nq, row-major) and the muscles'
 * partials (nmtu) of the last prepare that computed J afresh */
void stance_stiff_moment_arms(const stance_stiff *w, double *R);
const stance_muscle_partials *stance_stiff_partials(const stance_stiff *w);

#ifdef __cplusplus
}
#endif

#endif
