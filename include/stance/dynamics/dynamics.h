/* stance — multibody kinematics and dynamics of a stance_model (Featherstone).
 *
 * Spatial vectors are 6-vectors, angular part first, then linear (Featherstone's
 * convention). Body velocities and accelerations are expressed in the body's own frame
 * at its origin. Generalized coordinates q are the model's free coordinates (locked ones
 * removed), in coordinate order; q̇ = u (OpenSim's speeds are the coordinate rates).
 *
 * Usage: stance_data_init(m, d); set d->q, d->qd; stance_kinematics(m, d); then any of
 * the queries below. stance_aba / stance_rnea / stance_crba call stance_kinematics
 * themselves. */
#ifndef STANCE_DYNAMICS_H
#define STANCE_DYNAMICS_H

#include "stance/model/model.h"

#ifdef __cplusplus
extern "C" {
#endif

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
} stance_data;

/* zero everything and put q, qd at the model's default values and speeds */
void stance_data_init(const stance_model *m, stance_data *d);

/* positions and velocities of every body from d->q, d->qd */
void stance_kinematics(const stance_model *m, stance_data *d);

/* Forward dynamics by the articulated-body algorithm: d->qdd from q, qd, tau, fext,
 * gravity. Returns 0, or -1 (and a warning bit) if a joint is singular. */
int  stance_aba(const stance_model *m, stance_data *d);

/* The same without recomputing the kinematics: d's kinematics must be those of its
 * current q, qd (as after stance_kinematics; changing tau or fext is fine). */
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
