/* stance — the world: the constant inputs of a simulation, and the sims made of it
 * (include/stance/sim/world.h). */
#include <stdlib.h>
#include <string.h>

#include "stance/base/data.h"
#include "stance/base/error.h"
#include "stance/sim/posture.h"
#include "stance/sim/world.h"


stance_world *stance_world_load(const char *model_dir, const char *limits_file,
                                const char *contact_dir, const char *posture_file,
                                char *err, size_t errlen)
{
    stance_world *w = calloc(1, sizeof *w);
    if (!w) { stance_err_set(err, errlen, "out of memory"); return NULL; }
    w->m = stance_model_load(model_dir, err, errlen);
    if (!w->m) goto fail;
    if (w->m->ncoupled > 0) {
        stance_err_set(err, errlen, "%s: the model has %d coupled coordinates (CoordinateCouplerConstraint), "
                       "which the simulation does not support", model_dir, w->m->ncoupled);
        goto fail;
    }
    if (limits_file && stance_model_load_limits(w->m, limits_file, err, errlen)) goto fail;
    w->mus = calloc((size_t)(w->m->nmtu > 0 ? w->m->nmtu : 1), sizeof *w->mus);
    if (!w->mus) { stance_err_set(err, errlen, "out of memory"); goto fail; }
    {
        char e[STANCE_ERR_MAX];
        if (stance_muscle_params_build_all(w->m, w->mus, e, sizeof e)) {
            stance_err_set(err, errlen, "%s: %s", model_dir, e);
            goto fail;
        }
    }
    w->contact = stance_contact_load(contact_dir, err, errlen);
    if (!w->contact) goto fail;
    if (stance_posture_load(posture_file, w->m, w->q0, &w->floor_y, err, errlen)) goto fail;
    return w;
fail:
    stance_world_free(w);
    return NULL;
}

stance_world *stance_world_load_default(const char *data, char *err, size_t errlen)
{
    char dir[STANCE_DATA_PATH], model[STANCE_DATA_PATH], contact[STANCE_DATA_PATH],
        posture[STANCE_DATA_PATH], why[STANCE_DATA_PATH];
    int st = stance_data_find(data, NULL, dir, sizeof dir, why, sizeof why);
    if (st < 0) return stance_err_set(err, errlen, "%s", why), NULL;
    if (st > 0) {
        stance_err_set(err, errlen, "%s: name one, or set %s", why, STANCE_DATA_ENV);
        return NULL;
    }
    if (stance_data_join(model, sizeof model, dir, "model/gait2392_70", err, errlen)
        || stance_data_join(contact, sizeof contact, dir, "contact", err, errlen)
        || stance_data_join(posture, sizeof posture, dir, "posture/quiet_stance.txt", err, errlen))
        return NULL;
    return stance_world_load(model, NULL, contact, posture, err, errlen);
}

void stance_world_free(stance_world *w)
{
    if (!w) return;
    stance_contact_free(w->contact);
    free(w->mus);
    stance_model_free(w->m);
    free(w);
}

void stance_sim_settings_default(stance_sim_settings *st)
{
    /* the fields not named are 0: direction 0 deg, automatic first step, no largest
     * step, no recording */
    static const stance_sim_settings def = {
        .duration = 5.0, .perturbed = 1, .onset = 0.5,
        .amplitude = STANCE_PERTURB_AMPLITUDE, .rise = STANCE_PERTURB_RISE,
        .method = STANCE_INT_DOPRI5, .rtol = 1e-4, .atol = 1e-5
    };
    *st = def;
}

stance_sim *stance_world_sim(const stance_world *w, const stance_controller *ctl,
                             const stance_sim_settings *st, char *err, size_t errlen)
{
    stance_sim *s = calloc(1, sizeof *s);
    if (!s) { stance_err_set(err, errlen, "out of memory"); return NULL; }
    s->m = w->m;
    s->mus = w->mus;
    s->contact = w->contact;
    s->ctl = *ctl;
    if (st->perturbed)
        stance_perturb_sized(&s->pert, st->direction_deg, st->onset, st->amplitude, st->rise);
    else memset(&s->pert, 0, sizeof s->pert);
    memcpy(s->q0, w->q0, sizeof s->q0);
    s->floor_y = w->floor_y;
    s->duration = st->duration;
    s->method = st->method;
    s->rtol = st->rtol;
    s->atol = st->atol;
    s->h = st->h;
    s->hmax = st->hmax;
    s->output_dt = st->output_dt;
    if (stance_sim_prepare(s, err, errlen)) {
        free(s);
        return NULL;
    }
    return s;
}
