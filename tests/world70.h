/* stance tests — the shipped 70-muscle world for tests that simulate it: the model
 * folder, the contact folder, every muscle's parameters, a controller file and the quiet
 * stance posture, gathered into a sim whose integration settings the test then sets. */
#ifndef STANCE_TEST_WORLD70_H
#define STANCE_TEST_WORLD70_H

#include <stdlib.h>
#include <string.h>

#include "stance/contact/contact.h"
#include "stance/control/controller.h"
#include "stance/model/model.h"
#include "stance/muscle/muscle.h"
#include "stance/sim/posture.h"
#include "stance/sim/sim.h"

typedef struct {
    stance_model *m;
    stance_contact *c;
    stance_muscle_params *mus;
    stance_sim *s;
} world70;

/* load it all (err: STANCE_ERR_MAX bytes); 0, or -1 with a message (call
 * world70_free either way) */
static inline int world70_load(world70 *f, const char *controller, char *err)
{
    int i;
    memset(f, 0, sizeof *f);
    f->m = stance_model_load("params/model/gait2392_70", err, STANCE_ERR_MAX);
    if (!f->m) return -1;
    f->c = stance_contact_load("params/contact", err, STANCE_ERR_MAX);
    if (!f->c) return -1;
    f->mus = calloc((size_t)f->m->nmtu, sizeof *f->mus);
    f->s = calloc(1, sizeof *f->s);
    if (!f->mus || !f->s) return -1;
    for (i = 0; i < f->m->nmtu; i++)
        if (stance_muscle_params_build(f->m, i, &f->mus[i], err, STANCE_ERR_MAX)) return -1;
    f->s->m = f->m;
    f->s->mus = f->mus;
    f->s->contact = f->c;
    if (stance_controller_load(controller, f->m, &f->s->ctl, err, STANCE_ERR_MAX)) return -1;
    return stance_posture_load("params/posture/quiet_stance.txt", f->m, f->s->q0, &f->s->floor_y,
                               err, STANCE_ERR_MAX);
}

static inline void world70_free(world70 *f)
{
    free(f->s);
    free(f->mus);
    stance_contact_free(f->c);
    stance_model_free(f->m);
}

#endif
