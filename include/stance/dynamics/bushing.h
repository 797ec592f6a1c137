/* stance — bushing forces: OpenSim's BushingForce (Simbody's LinearBushing) and
 * ExpressionBasedBushingForce, a six-component spring-damper between frame F (frame 1,
 * fixed in body 1) and frame M (frame 2, fixed in body 2); parameters in the model
 * (stance_model bush_*, a model folder's bushings.txt).
 *
 * Deflection q (6): the X-Y-Z body-fixed angles of M in F (R_FM = Rx(q0) Ry(q1) Rz(q2)),
 * then the origin of M in F coordinates. Its rate qdot: N(q) w_FM_M for the angles
 * (w_FM_M the angular velocity of M in F, in M coordinates, and N the matrix that maps
 * it to the angle rates), and the rate of the origin of M taken in F, in F coordinates.
 * Generalised bushing forces on M (6):
 *   linear       f_i = -(k_i q_i + c_i qdot_i)
 *   expression   f_i = -(E_i(q) + c_i qdot_i), E the Mx My Mz Fx Fy Fz expressions of
 *                theta_x theta_y theta_z delta_x delta_y delta_z = q
 * They act on body 2 as the moment N(q)^T f[0..2] (in M coordinates; f . qdot is its
 * power) and the force f[3..5] (in F coordinates) at M's origin; body 1 takes the
 * opposite force and moment about the same point. Without damping, the linear bushing
 * is the gradient of V = 1/2 sum k_i q_i^2. N, and so the force, is singular where
 * cos q1 = 0 (a deflection of 90 degrees about F's y axis), as in OpenSim. */
#ifndef STANCE_BUSHING_H
#define STANCE_BUSHING_H

#include "stance/dynamics/dynamics.h"

#ifdef __cplusplus
extern "C" {
#endif

/* bushing k's deflection q and its rate qd (after stance_kinematics) */
void stance_bushing_deflection(const stance_model *m, const stance_data *d, int k,
                               double q[6], double qd[6]);

/* its generalised forces f on frame 2 at deflection q and rate qd (no allocation) */
void stance_bushing_gen_force(const stance_model *m, int k, const double q[6],
                              const double qd[6], double f[6]);

/* add every bushing's forces on its two bodies to d->fext (ground frame, moments about
 * the ground origin; nothing on ground itself), at d's kinematics (stage VELOCITY or
 * later). A model without bushings leaves fext as it is. */
void stance_bushings_apply(const stance_model *m, stance_data *d);

/* the potential energy of the linear bushings' springs, 1/2 sum k_i q_i^2, at d's
 * kinematics (J); an expression bushing has none here (its expressions need not be a
 * gradient) */
double stance_bushings_energy(const stance_model *m, const stance_data *d);

#ifdef __cplusplus
}
#endif

#endif
