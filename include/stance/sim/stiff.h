/* stance — the stiff terms of the simulation, for the linearly implicit Rosenbrock
 * method ROS2 (stance/integrate/integrator.h, STANCE_INT_ROS2).
 *
 * Why: what holds the explicit methods at ~1 ms steps is not accuracy but a few stiff
 * terms — above all the friction law's steep viscous branch (about 2400/s for half the
 * body weight on a 1.5 kg foot) and the elastic foundation under the feet. ROS2 is of
 * order 2 for any matrix J, so J only has to contain those terms; the rest of the
 * dynamics stays explicit.
 *
 * J, at the step's start (t, y), y = (q, qd, a, l_M) as in sim.h:
 *   dq'/dqd  = I                       (q' = qd)
 *   dqd'/dq  = M^-1 K,  dqd'/dqd = M^-1 D
 *            K, D: the floor's generalized stiffness and damping, J_o^T (dwrench/dpose)
 *            J_b and J_o^T (dwrench/dtwist) J_b over the contact meshes (J_b: the mesh
 *            body's twist (w, v_origin) per unit qd; J_o: the twist about the ground
 *            origin, which the wrench's moment refers to); M the mass matrix (CRBA)
 *   every other entry 0: activations, fiber lengths, the muscles' and limits' forces on
 *   the skeleton, the delayed feedback are explicit.
 * Measured: a diagonal of dl_M'/dl_M (each compliant fiber against its own
 * length, |.| <= 180/s) made the method first order in practice — J_pos of 2 s at 270°
 * off by 14 %, 5 %, 1.5 % at 1, 0.5, 0.25 ms against 0.08 %, 0.03 %, 0.002 % without
 * it: the fiber velocity is tied as strongly to the path length as to l_M, and a J
 * with one and not the other is worse than none. Those terms are not stiff here.
 * df/dt: the floor's acceleration through the friction law (dqd'/dt = -M^-1 J_o^T
 * (dwrench/dv_origin) a_floor); a horizontal shift of the unbounded floor changes nothing.
 *
 * The solve W k = r (W = I - g J) reduces to one nq x nq system:
 *   (M - g D - g^2 K) k_qd = M r_qd + g K r_q,   k_q = r_q + g k_qd,
 *   and the other components k = r,
 * factored once per step by LU with partial pivoting (D and K are not symmetric). */
#ifndef STANCE_STIFF_H
#define STANCE_STIFF_H

#include "stance/sim/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* the default fixed step of ROS2 (s): see tests/test_stiff.c and README for what it
 * costs in accuracy */
#define STANCE_ROS2_STEP 1e-3

/* Reuse of J. M, K, D are computed afresh at most every STANCE_STIFF_REUSE steps, and
 * as soon as a coordinate moved by more than STANCE_STIFF_REUSE_DQ since, the floor
 * accelerates, or a step is retried; in between only W = M - g D - g^2 K is formed and
 * factored again (g changes with h). Measured on the 5 s default run with ros34pw2 at
 * rtol 1e-3: 15 % fewer instructions, the same steps, errors within 5 % of a fresh J
 * every step (tests/test_stiff.c checks the accuracy). */
#define STANCE_STIFF_REUSE    16
#define STANCE_STIFF_REUSE_DQ 3e-2
#define STANCE_ROS2_REUSE     8
#define STANCE_ROS2_REUSE_DQ  1e-3

typedef struct stance_stiff stance_stiff;

/* workspace for runs of s (NULL if out of memory); free with stance_stiff_free */
stance_stiff *stance_stiff_create(const stance_sim *s);
void stance_stiff_free(stance_stiff *w);

/* forget the reused J: the next prepare computes it afresh (stance_run_reset calls it,
 * so that a run never depends on the run before it) */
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
