/* stance — OpenSim CustomJoint kinematics (internal to the dynamics modules). */
#ifndef STANCE_JOINT_H
#define STANCE_JOINT_H

#include "stance/model/model.h"

/* Joint b (child body b) at the coordinate values coord_q and rates coord_qd (all
 * coordinates of the model, locked ones at their lock value with zero rate):
 *   R, p  child body frame in the parent body frame (v_parent = R v_child + p)
 *   S     motion subspace, one 6-column per free coordinate of the joint, expressed in
 *         the child body frame (S[k] for dof jnt_dofadr[b] + k), may be NULL
 *   cJ    velocity-product term (d/dt S) qd, apparent derivative in the child body
 *         frame, may be NULL
 * Exact for q-dependent axes and translations (splines included). */
void stance_joint_eval(const stance_model *m, int b, const double *coord_q,
                       const double *coord_qd, double R[9], double p[3],
                       double (*S)[6], double cJ[6]);

/* The motion columns of joint b's coupled coordinates (coordinate order), child body
 * frame, as S for the free ones: Sc[j] for the joint's j-th coupled coordinate. */
void stance_joint_coupled_motion(const stance_model *m, int b, const double *coord_q,
                                 const double *coord_qd, double (*Sc)[6]);

#endif
