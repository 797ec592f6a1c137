/* stance — a trial: the embedding API. One perturbed-stance simulation of the paper's
 * experiment (a world, a controller, the floor's translation, one run) behind a few
 * calls, for a program that embeds the engine (a teaching lab, a study of its own):
 *
 *     char err[STANCE_ERR_MAX];
 *     stance_world *w = stance_world_load_default(NULL, err, sizeof err);   (world.h)
 *     stance_trial_spec sp;
 *     stance_trial_spec_default(&sp);            (the shipped controller, 5 s, 270 deg)
 *     sp.run.direction_deg = 90;                 (the floor moves forward)
 *     stance_trial *t = stance_trial_create(w, &sp, err, sizeof err);
 *     stance_result res;
 *     stance_trial_run(t, &res);                 (res.stood, res.t_fall, res.j: Eqs 9-12)
 *     stance_trial_free(t);  stance_world_free(w);
 *
 * Step by step: stance_trial_advance(t, until) runs on to the first accepted step at or
 * after `until` and returns 1 once the trial has ended; between calls the state is
 * readable (time, mass center, joint angles, activations, controls, floor, contact
 * forces, J so far). The steps are the integrator's own, never shortened to land on
 * `until`: a trial cut into any pieces gives the bits of one whole run.
 *
 * Your own controller: sp.control = a function that gets the delayed muscle lengths
 * and speeds (stance_control_input of sim.h: what the paper's controller sees, after
 * the delays tau_fb + tau_trans of the controller given or sp.tau_fb/tau_trans) and
 * the time, and returns u for every muscle; sp.control_user is passed to it.
 *
 * Contracts: every function that can fail takes (err, errlen) and returns NULL or
 * nonzero with a message (include/stance/base/error.h); nothing is allocated after
 * stance_trial_create (advance, run, reset and the readers allocate nothing); the same
 * world, spec and controller give the same bits. A trial is used by one thread at a time;
 * several trials may share one world. The lower layers (world.h, sim.h) give the full
 * API when this one is not enough: stance_trial_sim and stance_trial_state reach them. */
#ifndef STANCE_TRIAL_H
#define STANCE_TRIAL_H

#include <stddef.h>

#include "stance/sim/sim.h"
#include "stance/sim/world.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------ the spec */

/* what a trial is made of (stance_trial_spec_default gives the values in brackets) */
typedef struct stance_trial_spec {
    const stance_controller *controller; /* the controller, or NULL to read
                                            controller_file [NULL]                    */
    const char *controller_file;        /* controller file, or NULL for the data
                                           folder's controller/default.txt [NULL]     */
    const char *data;                   /* the data folder for the file above, NULL:
                                           searched (base/data.h) [NULL]              */
    double tau_fb, tau_trans;           /* s: >= 0 replaces the controller's delays
                                           (the paper's: 0.04, 0.04) [-1: keep]       */
    stance_sim_settings run;            /* duration, the translation (direction_deg,
                                           onset, amplitude, rise; perturbed = 0: none),
                                           integrator [stance_sim_settings_default,
                                           direction 270 deg as stance simulate]      */
    stance_control_fn control;          /* your controller, NULL: Eqs 1-3 [NULL]       */
    void *control_user;                 /* passed to it [NULL]                         */
} stance_trial_spec;

void stance_trial_spec_default(stance_trial_spec *sp);

/* ------------------------------------------------------------ the trial */

typedef struct stance_trial stance_trial;

/* A trial of world w (which must outlive it) as sp says, reset to t = 0. NULL with a
 * message (an unreadable controller file, settings stance_sim_prepare refuses, out of
 * memory). */
stance_trial *stance_trial_create(const stance_world *w, const stance_trial_spec *sp,
                                  char *err, size_t errlen);
void stance_trial_free(stance_trial *t);

/* back to t = 0 (the initial posture at rest), to run again */
void stance_trial_reset(stance_trial *t);

/* Run on to the first accepted step at or after `until` (s), or to the end. Returns 0
 * (the trial goes on), 1 (it has ended: the duration reached, a fall, or a numerical
 * blow-up, scored as a fall). */
int stance_trial_advance(stance_trial *t, double until);

/* the whole trial from where it is to its end; its result into res (as
 * stance_trial_result). 0 */
int stance_trial_run(stance_trial *t, stance_result *res);

/* 1 once the trial has ended */
int stance_trial_ended(const stance_trial *t);

/* The result (Eqs 9-12) into res: of the whole trial once it has ended, else of the
 * trial so far as if it ended now standing (J_pos so far, t_end the time reached). */
void stance_trial_result(const stance_trial *t, stance_result *res);

/* ------------------------------------------------------------ the state (between steps) */

/* time (s) */
double stance_trial_time(const stance_trial *t);

/* whole-body mass center position com[3] and velocity vcom[3] (m, m/s, ground frame:
 * x right... as the model's ground; the floor at rest is at height floor_y) (vcom may
 * be NULL); returns the height above the floor at rest (Eq 11's h_CoM) */
double stance_trial_com(const stance_trial *t, double com[3], double vcom[3]);

/* the free coordinates (joint angles in rad, pelvis translations in m): how many, the
 * name of coordinate k, its value and speed; -1 / NULL / NaN for a k out of range.
 * stance_trial_coord_index: k of a name, -1 if none */
int stance_trial_ncoord(const stance_trial *t);
const char *stance_trial_coord_name(const stance_trial *t, int k);
int stance_trial_coord_index(const stance_trial *t, const char *name);
double stance_trial_coord(const stance_trial *t, int k);
double stance_trial_coord_speed(const stance_trial *t, int k);

/* the muscles: how many, the name of muscle i, its activation a, the controller's u,
 * its tendon force (N); NULL / NaN for i out of range. stance_trial_muscle_index: i of
 * a name, -1 if none */
int stance_trial_nmuscle(const stance_trial *t);
const char *stance_trial_muscle_name(const stance_trial *t, int i);
int stance_trial_muscle_index(const stance_trial *t, const char *name);
double stance_trial_activation(const stance_trial *t, int i);
double stance_trial_control(const stance_trial *t, int i);
double stance_trial_muscle_force(const stance_trial *t, int i);

/* the floor's displacement pos[3] (m) and velocity vel[3] (m/s) (vel may be NULL) */
void stance_trial_floor(const stance_trial *t, double pos[3], double vel[3]);

/* the feet: how many contact meshes, the name of mesh k, the floor's force on it
 * force[3] (N, ground frame) and the moment about the ground origin moment[3] (N m;
 * may be NULL); -1 for a k out of range (force zeroed) */
int stance_trial_nfoot(const stance_trial *t);
const char *stance_trial_foot_name(const stance_trial *t, int k);
int stance_trial_foot_force(const stance_trial *t, int k, double force[3], double moment[3]);

/* the layers below: the trial's sim (world, controller, settings: sim.h) and run (the
 * full state y, the delay line, the integrator) */
const stance_sim *stance_trial_sim(const stance_trial *t);
const stance_run *stance_trial_state(const stance_trial *t);

#ifdef __cplusplus
}
#endif

#endif
