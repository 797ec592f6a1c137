/* Coordinate limit forces: the passive torque (or force) that keeps a coordinate inside
 * its range of motion, as OpenSim's CoordinateLimitForce does (ligaments and bony stops:
 * the knee's against hyperextension). Parameters live in the model (stance_model lim_*,
 * loaded from a model folder's limits.txt).
 *
 * Beyond the upper limit, with x = q - upper > 0 and the ramp w(x) = smoothstep(x / T)
 * (3u^2 - 2u^3, u clamped to [0, 1], T the transition):
 *     tau = -k_upper x w(x) - c qd w(x)
 * and mirrored below the lower limit; zero in between. The spring part is the gradient
 * of a potential E (stance_limit_energy), so without damping a limit conserves energy;
 * tau and dtau/dq are continuous everywhere (the step integrator needs no event). */
#ifndef STANCE_LIMIT_H
#define STANCE_LIMIT_H

#include "stance/model/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* OpenSim's CoordinateLimitForce takes rotations in degrees: the factor from its unit
 * to ours for a coordinate of type coord_type (pi/180 rotational, 1 translational) */
double stance_limit_unit(int coord_type);

/* set limit k on coordinate c from v = LOWER UPPER K_LOWER K_UPPER DAMPING TRANSITION
 * in OpenSim's units (limits.txt and .osim share this conversion); values unchecked */
void stance_limit_set_opensim(stance_model *m, int k, int c, const double v[6]);

/* generalized force of limit k at coordinate value q and speed qd */
double stance_limit_force(const stance_model *m, int k, double q, double qd);

/* its potential energy at q (J; zero inside the range) */
double stance_limit_energy(const stance_model *m, int k, double q);

/* add every limit's generalized force to tau (indexed by dof), q and qd by dof */
void stance_limits_apply(const stance_model *m, const double *q, const double *qd,
                         double *tau);

/* total potential energy of the limits at q (by dof) */
double stance_limits_energy(const stance_model *m, const double *q);

#ifdef __cplusplus
}
#endif

#endif
