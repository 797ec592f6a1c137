/* stance tests — the shipped 70-muscle world for tests that simulate it: the model
 * folder, the contact folder, every muscle's parameters and the quiet stance posture
 * (stance_world_load), with a controller file, made into a sim (stance_world_sim,
 * unperturbed) whose integration settings the test then sets before it prepares the
 * sim again (stance_sim_prepare). */
#ifndef STANCE_TEST_WORLD70_H
#define STANCE_TEST_WORLD70_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stance/contact/contact.h"
#include "stance/control/controller.h"
#include "stance/model/model.h"
#include "stance/muscle/muscle.h"
#include "stance/sim/sim.h"
#include "stance/sim/world.h"

/* the model the shipped study was optimised on (the 22 short tendons rigid): the
 * behaviours these tests assert (a controller stands, how fast runs converge) were
 * measured on it */
#define WORLD70_MODEL "params/model/gait2392_70_rigid22"

typedef struct {
    stance_world *w;
    stance_model *m;                    /* w's, for short */
    stance_contact *c;
    stance_muscle_params *mus;
    stance_sim *s;
} world70;

/* load it all (err: STANCE_ERR_MAX bytes); 0, or -1 with a message (call
 * world70_free either way) */
static inline int world70_load(world70 *f, const char *controller, char *err)
{
    stance_controller *ctl = malloc(sizeof *ctl);
    stance_sim_settings st;
    int rc = -1;
    memset(f, 0, sizeof *f);
    if (!ctl) { snprintf(err, STANCE_ERR_MAX, "out of memory"); return -1; }
    f->w = stance_world_load(WORLD70_MODEL, NULL, "params/contact",
                             "params/posture/quiet_stance.txt", err, STANCE_ERR_MAX);
    if (f->w) {
        f->m = f->w->m;
        f->c = f->w->contact;
        f->mus = f->w->mus;
        stance_sim_settings_default(&st);
        st.perturbed = 0;
        if (!stance_controller_load(controller, f->m, ctl, err, STANCE_ERR_MAX)) {
            f->s = stance_world_sim(f->w, ctl, &st, err, STANCE_ERR_MAX);
            if (f->s) rc = 0;
        }
    }
    free(ctl);
    return rc;
}

static inline void world70_free(world70 *f)
{
    free(f->s);
    stance_world_free(f->w);
}

#endif
