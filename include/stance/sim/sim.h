/* stance — one simulation of the paper's experiment: the 70-muscle model stands on a
 * floor that translates (Eq 6), its muscles driven by the neural controller (Eqs 1–5),
 * feet in elastic-foundation contact with the floor.
 *
 * State vector y (the one thing a checkpoint saves, with the delay line):
 *   [ q (nq) | qd (nq) | a (nmtu activations) | l_M (fiber lengths of the elastic-tendon
 *     muscles, sim_lmadr order) ]
 * Derivative (stance_sim_deriv), in order: kinematics; muscle paths (L^MT, dL^MT/dt);
 * the controller on (L^MT, dL^MT/dt) delayed by τ_fb + τ_trans (see controller.h: the
 * controller is memoryless, so the two delays in series are one delay on its inputs);
 * activation dynamics; the muscle equilibrium (tendon force, dl_M/dt); path forces and
 * foot contact as body forces; ABA.
 *
 * stance_sim is constant during a run (share it between threads); stance_run is the
 * mutable part, one per thread. */
#ifndef STANCE_SIM_H
#define STANCE_SIM_H

#include <stddef.h>

#include "stance/contact/contact.h"
#include "stance/control/controller.h"
#include "stance/control/delay.h"
#include "stance/dynamics/dynamics.h"
#include "stance/integrate/integrator.h"
#include "stance/muscle/muscle.h"
#include "stance/muscle/path.h"
#include "stance/sim/objective.h"
#include "stance/sim/perturb.h"

#ifdef __cplusplus
extern "C" {
#endif


/* What a user-written controller sees at time t (stance_control_fn): the controller's
 * inputs as the paper's controller reads them, i.e. delayed by tau = tau_fb + tau_trans
 * (controller.h: the two delays in series are one delay on the inputs). */
/* With a delayed controller ros34pw2 steps at most stance_sim_delay_hmax(tau, rtol) =
 * tau / STANCE_DELAY_STEPS at rtol 1e-3, scaled by (rtol / 1e-3)^(1/3) as the method's
 * own step scales with its tolerance: the delay line keeps a sample at every accepted
 * step and reads t - tau back by interpolation, and an error made in one step returns
 * through the delayed high-gain loop, neither of which the method's estimate sees.
 * Measured on shipped 40 + 40 ms study controllers (5 s, rtol 1e-3, against dopri5
 * rtol 1e-8; make bench): u_ff 4.97 at 300 deg, steps up to tau / 10 (8 ms) end 9.4 mm
 * and 2.3e-2 rad off, tau / 20 2.3 mm and 6.0e-3 rad, tau / 40 (2 ms) 0.04 mm and
 * 1.8e-4 rad; at 270 deg 2 / 1.5 / 1 ms end 3.4e-3 / 1.4e-3 / 2.9e-4 rad off. DOPRI5's
 * steps are held near 1 ms by its stability and are left alone. */
#define STANCE_DELAY_STEPS 40
double stance_sim_delay_hmax(double tau, double rtol);

typedef struct stance_control_input {
    double t;               /* time (s)                                                */
    int    nmtu;            /* muscles                                                 */
    const double *L;        /* nmtu: muscle-tendon lengths L^MT(t - tau) (m)           */
    const double *Ld;       /* nmtu: lengthening speeds dL^MT/dt(t - tau) (m/s)        */
    const double *L0;       /* nmtu: L^MT in the initial posture (m)                   */
    const double *vmax;     /* nmtu: Vmax_i = mtu_vmax x mtu_lopt (m/s)                */
    double tau;             /* the delay (s)                                           */
} stance_control_input;

/* A user-written controller: u (nmtu) for every muscle from the delayed signals; u is
 * clamped to [0, 1] after the call. Called for every derivative evaluation (also the
 * rejected trial steps) and once by stance_run_reset at t = 0 with L = L0, Ld = 0 (the
 * initial activations are its output there). It must be a function of its inputs and
 * of constant user data only (a run's steps and rejections must not change it): then
 * runs are deterministic. Returns 0, or nonzero for a bad result (the step is rejected
 * and retried shorter, as for a NaN). */
typedef int (*stance_control_fn)(void *user, const stance_control_input *in, double *u);

typedef struct stance_sim {
    const stance_model *m;
    const stance_muscle_params *mus;        /* nmtu, built once                      */
    const stance_contact *contact;          /* foot meshes and parameters           */
    stance_controller ctl;                  /* u_ff, gains, delays, groups          */
    stance_perturb pert;                    /* the floor's translation              */
    double q0[STANCE_MAX_COORD];            /* initial posture (nq)                 */
    double floor_y;                         /* floor height at rest (m)             */
    double duration;                        /* T_simu (s)                           */
    /* integration */
    int    method;                          /* STANCE_INT_*; ROS2 steps with the fixed
                                               h, its stiff terms from stiff.h       */
    double rtol, atol;                      /* error control (adaptive methods)      */
    double h;                               /* fixed step (fixed methods), first step */
    double hmax;                            /* largest step (s), capped at the delay;
                                               a run of ros34pw2 with a delay steps at
                                               most stance_sim_delay_hmax(tau, rtol) */
    int    delay_cap_off;                   /* 1: ros34pw2 steps up to hmax under a
                                               delay too (its error then goes unseen:
                                               stance_sim_delay_hmax) [0]             */
    double output_dt;                       /* recording interval (s), 0 = none      */
    int    implicit_contact;                /* 1: fixed-step semi-implicit Euler (step h)
                                               with the contact's velocity dependence
                                               implicit (MuJoCo-style added inertia)  */
    stance_control_fn control;              /* NULL: Eqs 1-3 with ctl; else the user's
                                               controller (ctl still gives the delays) */
    void  *control_user;                    /* its user data                         */
    /* derived by stance_sim_prepare */
    int    ny;                              /* state size                            */
    int    nlm;                             /* elastic-tendon muscles                */
    int    lmadr[STANCE_MAX_MTU];           /* index of l_M in y, -1 = rigid tendon  */
    int    curve_src[STANCE_MAX_MTU][4];    /* the muscle whose bit-identical curves
                                               each muscle reads (its fl, fv, fpe, ft;
                                               stance_muscle_curves_share)           */
    double L0[STANCE_MAX_MTU];              /* L^MT in the initial posture          */
    double tau;                             /* τ_fb + τ_trans                        */
    int    mesh_body[STANCE_CONTACT_MAX_MESH]; /* body of each contact mesh          */
    int    joint_dof[STANCE_MAX_COORD];     /* the dofs of J_pos (non-pelvis)        */
    int    njoint;
} stance_sim;

/* what a run found (Eqs 9–12) */
typedef struct stance_result {
    int    stood;          /* 1 if h_CoM >= 0.9 m throughout and no numerical failure */
    int    blowup;         /* 1 if the integration failed (NaN, step underflow)       */
    int    int_status;     /* integrator status of the failure                        */
    double t_end;          /* time reached                                            */
    double t_fall;         /* T_fall (Eq 11): time of the fall, or T_simu             */
    double j_fail;         /* Eq 10                                                   */
    double j_pos;          /* Eq 12 with |θ_j(t) - θ_j(0)|, rad s                     */
    double j;              /* Eq 9                                                    */
    double com_min;        /* lowest h_CoM (m)                                        */
    long   steps, rejected, evaluations;
    long   muscle_faults;  /* muscle solves that did not converge                     */
    double wall_s;         /* wall-clock seconds                                      */
} stance_result;

/* recorder called at t = 0 and every output_dt (and at the end), with the run */
struct stance_run;
typedef int (*stance_record_fn)(void *ctx, const struct stance_run *r);

typedef struct stance_run {
    const stance_sim *s;
    /* NULL: the run uses s->ctl. Else the controller this run uses instead (u_ff, gains
     * and groups; one sim, many candidates). Its delays are ignored: the delay line,
     * τ and the step cap are s's (derived from s->ctl by stance_sim_prepare). */
    const stance_controller *ctl;
    stance_data *d;
    stance_path_geom *geom;
    stance_integrator *it;
    stance_delay *delay;                    /* (L, dL) of every muscle, NULL if τ = 0 */
    struct stance_stiff *stiff;             /* the Rosenbrock methods' J (stiff.h), NULL for
                                               the other methods                     */
    double t;
    double *y;                              /* ny                                    */
    double *dydt;                           /* ny                                    */
    /* the last derivative evaluation (consistent with (t, y) after stance_run_sync) */
    double lmt[STANCE_MAX_MTU], vmt[STANCE_MAX_MTU];
    double u[STANCE_MAX_MTU];
    stance_muscle_out mo[STANCE_MAX_MTU];   /* stance_muscle_eval_forces: no pennation */
    double wrench[STANCE_CONTACT_MAX_MESH][6];
    stance_contact_stats cstats;
    double floor_pos[3], floor_vel[3];
    long   muscle_faults;
    /* objective bookkeeping */
    double jpos, jpos_prev_integrand, t_prev, com_min;
    int    fell;
    double t_fall;
    /* recording */
    stance_record_fn record;
    void  *record_ctx;
    double next_output;                     /* noutput * output_dt                  */
    long   noutput;                         /* outputs recorded after t = 0         */
    /* progress: called after every accepted step (NULL: none); it only reads the run */
    void (*progress)(void *ctx, const struct stance_run *r);
    void  *progress_ctx;
    double *yout;                           /* ny: a state interpolated for output  */
    /* the run's stage (stance_stage of dynamics.h) at the (q, qd) kin_y: VELOCITY once
     * r->d's kinematics and the paths (geom, lmt, vmt) are computed there, FORCE once
     * the controller, muscles, limits and floor have applied their forces, ACCELERATION
     * once qdd is known. It holds while r->d's kin_epoch is kin_epoch: kinematics
     * computed into r->d by anyone else (e.g. the ROS2 mass matrix) void it. Read it
     * with stance_run_stage. */
    double kin_y[2 * STANCE_MAX_COORD];
    int    stage;
    unsigned long kin_epoch;
    /* the run in pieces (stance_run_begin/advance/finish) */
    double wall_t0;                         /* wall clock at the start                */
    int    piece_ended;                     /* 1 once the run has ended               */
    int    piece_status;                    /* then how (STANCE_INT_*)                */
    int    piece_rec_failed;                /* the recorder failed at t = 0           */
} stance_run;

/* Derive the fields of s marked derived (after the caller filled the others; the
 * controller must belong to s->m). Returns 0, or -1 with a message. */
int stance_sim_prepare(stance_sim *s, char *err, size_t errlen);

/* The joint coordinates: every free coordinate outside the joint of the pelvis (the
 * body whose parent is ground). dof[] gets their indices in q; returns how many. */
int stance_joint_dofs(const stance_model *m, int *dof);

/* Allocate a run for s (NULL if out of memory); free with stance_run_free. */
stance_run *stance_run_create(const stance_sim *s);
void stance_run_free(stance_run *r);

/* Put the run at t = 0: posture q0 at rest, activations at the controller's steady
 * output clamp(u_ff), fiber lengths at static equilibrium, delay line cleared. */
void stance_run_reset(stance_run *r);

/* Run to s->duration or a fall; fills res. Returns 0 (stood or fell: both are results),
 * or -1 if a recorder failed. */
int stance_run_simulate(stance_run *r, stance_result *res);

/* The same run in pieces, with the state readable in between: stance_run_begin (after
 * stance_run_reset), then stance_run_advance until it returns nonzero, then
 * stance_run_finish for the result. advance takes the integrator's own steps until the
 * first that reaches time `until` or later (none is shortened to land on it), so the
 * steps, the trajectory and J are those of stance_run_simulate bit for bit, however the
 * run is cut. Between calls r->t and r->y are the accepted state and the diagnostics
 * (lmt, u, mo, wrench...) are synced to it (stance_run_sync). advance returns 0 (until
 * reached, the run goes on), 1 (the run has ended: duration reached, a fall or a
 * numerical blow-up) or -1 (a recorder failed); finish fills res as
 * stance_run_simulate does and returns the same. Nothing is allocated. */
void stance_run_begin(stance_run *r);
int stance_run_advance(stance_run *r, double until);
int stance_run_finish(stance_run *r, stance_result *res);

/* Take (t, y) as the run's accepted state after a step: r->t, r->y, the kinematics and
 * muscle paths of r->d, a sample in the delay line. Returns 0, or -1 if t is not after
 * the delay line's newest sample. (stance_run_simulate's step hook calls it; so do
 * other drivers of the run's integrator, e.g. stability.c.) */
int stance_run_accept(stance_run *r, double t, const double *y);
/* The derivative at (t, y) (the integrator's callback; ctx = the run): the three stages
 * below in order. Returns 0, 1 if an input or result was bad (non-finite inputs, a
 * singular joint), or -1 if the delay line cannot serve t - tau. */
int stance_sim_deriv(void *ctx, double t, const double *y, double *dydt);

/* The stages of stance_sim_deriv, each needing the one before:
 * velocity: r->d at (q, qd) = y, its kinematics and the muscle paths (lengths, speeds,
 *   geometry) -> stage VELOCITY. Returns 0.
 * forces: the controller on its delayed inputs, the muscles (activation and fiber
 *   derivatives into dydt), and the forces on the skeleton (muscles along their paths,
 *   coordinate limits, the floor's contact wrenches) -> FORCE. Returns 0, 1 if an input
 *   was bad, -1 if the delay line cannot serve t - tau, or STANCE_STAGE_ERR (nothing
 *   computed) if the run is not at stage VELOCITY for this y.
 * acceleration: qdd by the articulated-body algorithm, dydt's first 2 nq entries ->
 *   ACCELERATION. Returns 0, 1 if a joint is singular, or STANCE_STAGE_ERR if the run is
 *   not at stage FORCE. */
int stance_sim_velocity(stance_run *r, const double *y);
int stance_sim_forces(stance_run *r, double t, const double *y, double *dydt);
int stance_sim_acceleration(stance_run *r, const double *y, double *dydt);

/* the curves muscle i is evaluated with in the forces stage: those of the muscles
 * s->curve_src[i] names (bit-identical to its own; set by stance_sim_prepare) */
void stance_sim_curves(const stance_sim *s, int i, stance_muscle_curves *c);

/* the run's stage (stance_stage) at kin_y: NONE if r->d's kinematics have been computed
 * again since the run's stage was reached */
int stance_run_stage(const stance_run *r);

/* Recompute the run's diagnostics (lmt, u, muscle outputs, contact wrenches...) at its
 * current (t, y), e.g. before recording. */
void stance_run_sync(stance_run *r);

/* whole-body mass center height at the run's current state (after sync) */
double stance_run_com_height(const stance_run *r);

#ifdef __cplusplus
}
#endif

#endif
