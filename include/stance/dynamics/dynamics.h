/* stance — multibody kinematics and dynamics of a stance_model (Featherstone).
 *
 * Spatial vectors are 6-vectors, angular part first, then linear (Featherstone's
 * convention). Body velocities and accelerations are expressed in the body's own frame
 * at its origin. Generalized coordinates q are the model's free coordinates (locked ones
 * removed), in coordinate order; q̇ = u (OpenSim's speeds are the coordinate rates).
 *
 * Coupled coordinates (OpenSim's CoordinateCouplerConstraint, model.h) are not in q:
 * the kinematics gives each the value f(q_i) and rate f'(q_i) q̇_i of its independent
 * coordinate i, so body poses and velocities, points and stance_point_force_gen (the
 * chain rule J^T f through f') honour them. So does stance_aba, by the equations of
 * motion formed from the body Jacobians (src/dynamics/coupled.c: the tree recursion
 * cannot carry a body that moves with another joint's degree of freedom); RNEA and CRBA
 * do not.
 *
 * Usage: stance_data_init(m, d); set d->q, d->qd; stance_kinematics(m, d); then any of
 * the queries below. stance_aba / stance_rnea / stance_crba call stance_kinematics
 * themselves.
 *
 * Stages. A derivative is evaluated in a fixed order, as MuJoCo's mj_fwdPosition /
 * Velocity / Acceleration or Simbody's realization stages, and d->stage records how far
 * d is at its current (q, qd):
 *   STANCE_STAGE_NONE          q, qd written, nothing derived yet
 *   STANCE_STAGE_POSITION      body poses (reached with the velocities: see VELOCITY)
 *   STANCE_STAGE_VELOCITY      body poses and velocities (stance_kinematics); what uses
 *                              them may run: muscle paths, contact, the queries below
 *   STANCE_STAGE_FORCE         tau and fext hold the forces applied at this state
 *                              (stance_data_mark_forces)
 *   STANCE_STAGE_ACCELERATION  qdd (stance_aba_current)
 * Write q, qd through stance_data_set_state (or call stance_data_invalidate after
 * writing them directly): the stage drops to NONE. A function that needs a stage checks
 * it and refuses with STANCE_STAGE_ERR instead of computing with stale kinematics.
 * d->kin_epoch counts the kinematics computed into d, so that whoever keeps results
 * derived from them (the simulation's muscle paths) can tell whether d has moved on. */
#ifndef STANCE_DYNAMICS_H
#define STANCE_DYNAMICS_H

#include "stance/model/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* the stages of a derivative evaluation, in order (see above) */
typedef enum stance_stage {
    STANCE_STAGE_NONE = 0,
    STANCE_STAGE_POSITION,
    STANCE_STAGE_VELOCITY,
    STANCE_STAGE_FORCE,
    STANCE_STAGE_ACCELERATION
} stance_stage;

/* returned by a function whose input stage has not been reached */
#define STANCE_STAGE_ERR (-2)

/* warnings set in stance_data.warning (bit flags), never fatal */
#define STANCE_WARN_SINGULAR_JOINT 1   /* a joint's motion subspace lost rank (e.g. pelvis_list = ±90°) */
#define STANCE_WARN_NONFINITE      2   /* NaN/Inf in inputs or results                                */

typedef struct stance_data {
    /* inputs */
    double q[STANCE_MAX_COORD];              /* free coordinates (nq)                       */
    double qd[STANCE_MAX_COORD];             /* their rates (nq)                            */
    double tau[STANCE_MAX_COORD];            /* generalized forces (nq), for stance_aba     */
    double fext[STANCE_MAX_BODY][6];         /* external force on each body, ground frame:
                                                (moment about ground origin, force)         */

    /* kinematics (stance_kinematics) */
    double coord_q[STANCE_MAX_COORD];        /* every coordinate's value, locked included   */
    double coord_qd[STANCE_MAX_COORD];       /* every coordinate's rate (0 if locked)       */
    double xpos[STANCE_MAX_BODY][3];         /* body origin in ground                       */
    double xmat[STANCE_MAX_BODY][9];         /* body orientation, v_ground = R v_body       */
    double Xup_E[STANCE_MAX_BODY][9];        /* Plücker parent->body: rotation (parent coords -> body coords) */
    double Xup_r[STANCE_MAX_BODY][3];        /* and body origin in parent coords            */
    double S[STANCE_MAX_COORD][6];           /* motion subspace column of each dof, body coords */
    double cJ[STANCE_MAX_BODY][6];           /* velocity-product term S' qd of each joint, body coords */
    double v[STANCE_MAX_BODY][6];            /* spatial velocity of each body, body coords  */
    double Sc[STANCE_MAX_COORD][6];          /* coupled coordinates: motion column of each, body
                                                coords (indexed by coordinate)              */
    double coord_dcouple[STANCE_MAX_COORD];  /* coupled coordinates: d value / d independent value */

    /* dynamics results */
    double qdd[STANCE_MAX_COORD];            /* accelerations (stance_aba)                  */
    double a[STANCE_MAX_BODY][6];            /* spatial acceleration incl. gravity offset (scratch) */

    /* ABA scratch */
    double IA[STANCE_MAX_BODY][36];          /* articulated inertias                        */
    double pA[STANCE_MAX_BODY][6];           /* articulated bias forces                     */
    double U[STANCE_MAX_COORD][6];           /* IA S per dof                                */
    double Dinv[STANCE_MAX_BODY][36];        /* (S^T IA S)^-1, ndof x ndof per joint        */
    double uu[STANCE_MAX_COORD];             /* tau - S^T pA per dof                        */
    double c[STANCE_MAX_BODY][6];            /* velocity-dependent acceleration term        */

    /* implicit treatment of velocity-dependent external forces (MuJoCo-style): when
     * has_Iadd, stance_aba adds Iadd[b] (body coords, symmetric) to each body's spatial
     * inertia and fadd[b] (body coords, about the body origin) to its external force */
    int    has_Iadd;
    double Iadd[STANCE_MAX_BODY][36];
    double fadd[STANCE_MAX_BODY][6];

    int    warning;                          /* STANCE_WARN_* bits since stance_data_init   */

    int    stage;                            /* stance_stage reached at the current q, qd   */
    unsigned long kin_epoch;                 /* stance_kinematics calls since stance_data_init */
} stance_data;

/* zero everything and put q, qd at the model's default values and speeds (stage NONE) */
void stance_data_init(const stance_model *m, stance_data *d);

/* d->q, d->qd = q, qd (nq each); the stage drops to NONE */
void stance_data_set_state(const stance_model *m, stance_data *d, const double *q,
                           const double *qd);

/* after writing d->q or d->qd directly: the stage drops to NONE */
void stance_data_invalidate(stance_data *d);

/* tau and fext now hold the forces applied at the current state: the stage becomes FORCE.
 * Returns 0, or STANCE_STAGE_ERR (stage unchanged) unless the kinematics are current
 * (stage >= VELOCITY). */
int  stance_data_mark_forces(stance_data *d);

/* positions and velocities of every body from d->q, d->qd: the stage becomes VELOCITY
 * and kin_epoch counts one more */
void stance_kinematics(const stance_model *m, stance_data *d);

/* Forward dynamics by the articulated-body algorithm: d->qdd from q, qd, tau, fext,
 * gravity (runs the kinematics, takes tau and fext as applied). Returns 0, or -1 (and a
 * warning bit) if a joint is singular. The stage becomes ACCELERATION. A model with
 * coupled coordinates takes the equations of motion of src/dynamics/coupled.c instead
 * (d->a and the articulated-body scratch are then not filled). */
int  stance_aba(const stance_model *m, stance_data *d);

/* The same without recomputing the kinematics: d must be at stage FORCE or later (its
 * kinematics those of its current q, qd and the forces marked; changing tau or fext after
 * ACCELERATION is fine). Returns 0, -1 if a joint is singular (qdd still written), or
 * STANCE_STAGE_ERR (nothing computed) if the stage has not been reached. */
int  stance_aba_current(const stance_model *m, stance_data *d);

/* Inverse dynamics by recursive Newton–Euler: tau_out (nq) that produces qdd (nq) at
 * the current q, qd, fext and gravity. */
void stance_rnea(const stance_model *m, stance_data *d, const double *qdd, double *tau_out);

/* Joint-space mass matrix M (nq x nq, row-major) by the composite-rigid-body algorithm */
void stance_crba(const stance_model *m, stance_data *d, double *M);

/* point p_body (body coords) of body b: position and velocity in ground
 * (after stance_kinematics) */
void stance_point_pos(const stance_model *m, const stance_data *d, int b,
                      const double p_body[3], double pos[3]);
void stance_point_vel(const stance_model *m, const stance_data *d, int b,
                      const double p_body[3], double vel[3]);

/* whole-body mass (ground excluded), mass center and its velocity in ground */
double stance_com(const stance_model *m, const stance_data *d, double com[3], double vcom[3]);

/* mass center of body b in ground */
void stance_body_com_pos(const stance_model *m, const stance_data *d, int b, double pos[3]);

/* Add to gen (nq) the generalized force J^T f of a force f (ground coords) applied at
 * point p_body of body b: gen += J_p^T f. */
void stance_point_force_gen(const stance_model *m, const stance_data *d, int b,
                            const double p_body[3], const double f[3], double *gen);

#ifdef __cplusplus
}
#endif

#endif
