/* stance — the world: the constant inputs of a simulation (model, muscle parameters,
 * contact, initial posture), loaded once, and the simulations made of it. The entry
 * point for a program that embeds the engine:
 *
 *     stance_world *w = stance_world_load(model, NULL, contact, posture, err, len);
 *     stance_sim_settings st;  stance_sim_settings_default(&st);
 *     stance_sim *s = stance_world_sim(w, &ctl, &st, err, len);   (ctl: controller.h)
 *     stance_run *r = stance_run_create(s);  stance_run_reset(r);
 *     stance_run_simulate(r, &res);                                  (sim.h)
 *
 * One world serves any number of sims (other controllers, directions, integrators),
 * and one sim any number of runs, one per thread (sim.h). */
#ifndef STANCE_WORLD_H
#define STANCE_WORLD_H

#include <stddef.h>

#include "stance/sim/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct stance_world {
    stance_model *m;
    stance_muscle_params *mus;          /* nmtu                                        */
    stance_contact *contact;
    double q0[STANCE_MAX_COORD];        /* posture (nq)                                */
    double floor_y;                     /* floor height (m)                            */
} stance_world;

/* Load model folder, contact folder and posture file; limits_file, if not NULL,
 * replaces the model folder's coordinate limits (stance_model_load_limits). NULL with
 * a message. */
stance_world *stance_world_load(const char *model_dir, const char *limits_file,
                                const char *contact_dir, const char *posture_file,
                                char *err, size_t errlen);
void stance_world_free(stance_world *w);

/* The shipped world of data folder `data` (NULL: found as stance_data_find does,
 * include/stance/base/data.h, a program's own folder taken from /proc/self/exe):
 * DATA/model/gait2392_70 with its own limits, DATA/contact,
 * DATA/posture/quiet_stance.txt. NULL with a message. */
stance_world *stance_world_load_default(const char *data, char *err, size_t errlen);

/* how a sim runs (defaults from stance_sim_settings_default in brackets: those of
 * `stance simulate`, so its J reproduces the optimizer's) */
typedef struct stance_sim_settings {
    double duration;        /* T_simu, s [5]                                           */
    int    perturbed;       /* 1: the paper's floor translation [1]                     */
    double direction_deg;   /* θ [0]                                                   */
    double onset;           /* s: start of the translation [0.5] (the paper gives none;
                               its baseline window needs >= 0.15 s of quiet stance)    */
    double amplitude;       /* m: size of the translation [0.03, the paper's]          */
    double rise;            /* s: its duration [0.2, the paper's]                      */
    int    method;          /* STANCE_INT_* [DOPRI5, adaptive]                          */
    double rtol, atol;      /* [1e-4, 1e-5]                                            */
    double h;               /* first trial step [0: automatic]                         */
    double hmax;            /* largest step [0: none], capped at τ by stance_sim_prepare */
    double output_dt;       /* recording interval, 0 = none [0]                        */
} stance_sim_settings;

void stance_sim_settings_default(stance_sim_settings *st);

/* A prepared sim (heap; free()) of w with controller ctl (copied) and settings st.
 * NULL with a message. The world must outlive the sim. */
stance_sim *stance_world_sim(const stance_world *w, const stance_controller *ctl,
                             const stance_sim_settings *st, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
