/* stance — a trial: the embedding API (include/stance/sim/trial.h) over the world, the
 * sim and one run. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "stance/base/data.h"
#include "stance/base/error.h"
#include "stance/sim/trial.h"

struct stance_trial {
    const stance_world *w;
    stance_sim *s;
    stance_run *r;
    int ended;                  /* stance_run_advance has returned nonzero            */
    stance_result res;          /* then: the result                                    */
};

void stance_trial_spec_default(stance_trial_spec *sp)
{
    memset(sp, 0, sizeof *sp);
    sp->tau_fb = sp->tau_trans = -1.0;
    stance_sim_settings_default(&sp->run);
    sp->run.direction_deg = 270.0;
}

/* the controller of the spec into c: given, or read from its file (the data folder's
 * controller/default.txt when none is named). 0, or -1 with a message */
static int spec_controller(const stance_world *w, const stance_trial_spec *sp,
                           stance_controller *c, char *err, size_t errlen)
{
    char dir[STANCE_DATA_PATH], path[STANCE_DATA_PATH];
    const char *file = sp->controller_file;
    if (sp->controller) {
        if (sp->controller->nmtu != w->m->nmtu)
            return stance_err_fail(err, errlen, "the controller is for %d muscles, the model "
                                   "has %d", sp->controller->nmtu, w->m->nmtu);
        *c = *sp->controller;
        return 0;
    }
    if (!file) {
        int st = stance_data_find(sp->data, NULL, dir, sizeof dir, err, errlen);
        if (st < 0) return -1;
        if (stance_data_join(path, sizeof path, dir, "controller/default.txt", err, errlen))
            return -1;
        file = path;
    }
    return stance_controller_load(file, w->m, c, err, errlen);
}

stance_trial *stance_trial_create(const stance_world *w, const stance_trial_spec *sp,
                                  char *err, size_t errlen)
{
    stance_trial *t = calloc(1, sizeof *t);
    stance_controller *c = calloc(1, sizeof *c);
    if (!t || !c) {
        stance_err_set(err, errlen, "out of memory");
        goto fail;
    }
    t->w = w;
    if (spec_controller(w, sp, c, err, errlen)) goto fail;
    if (sp->tau_fb >= 0) c->tau_fb = sp->tau_fb;
    if (sp->tau_trans >= 0) c->tau_trans = sp->tau_trans;
    t->s = stance_world_sim(w, c, &sp->run, err, errlen);
    if (!t->s) goto fail;
    t->s->control = sp->control;
    t->s->control_user = sp->control_user;
    t->r = stance_run_create(t->s);
    if (!t->r) {
        stance_err_set(err, errlen, "out of memory");
        goto fail;
    }
    free(c);
    stance_trial_reset(t);
    return t;
fail:
    free(c);
    stance_trial_free(t);
    return NULL;
}

void stance_trial_free(stance_trial *t)
{
    if (!t) return;
    stance_run_free(t->r);
    free(t->s);
    free(t);
}

void stance_trial_reset(stance_trial *t)
{
    stance_run_reset(t->r);
    stance_run_begin(t->r);
    t->ended = 0;
    memset(&t->res, 0, sizeof t->res);
}

int stance_trial_advance(stance_trial *t, double until)
{
    if (t->ended) return 1;
    if (stance_run_advance(t->r, until) == 0) return 0;
    stance_run_finish(t->r, &t->res);
    t->ended = 1;
    return 1;
}

int stance_trial_run(stance_trial *t, stance_result *res)
{
    stance_trial_advance(t, INFINITY);
    stance_trial_result(t, res);
    return 0;
}

int stance_trial_ended(const stance_trial *t)
{
    return t->ended;
}

void stance_trial_result(const stance_trial *t, stance_result *res)
{
    const stance_run *r = t->r;
    if (t->ended) {
        *res = t->res;
        return;
    }
    memset(res, 0, sizeof *res);
    res->stood = 1;
    res->t_end = r->t;
    res->t_fall = t->s->duration;
    res->j_pos = r->jpos;
    res->j = r->jpos;
    res->com_min = r->com_min;
    res->steps = r->it->naccept;
    res->rejected = r->it->nreject;
    res->evaluations = r->it->nfev;
    res->muscle_faults = r->muscle_faults;
}

/* ------------------------------------------------------------ the state */

double stance_trial_time(const stance_trial *t)
{
    return t->r->t;
}

double stance_trial_com(const stance_trial *t, double com[3], double vcom[3])
{
    double v[3];
    stance_com(t->s->m, t->r->d, com, vcom ? vcom : v);
    return com[1] - t->s->floor_y;
}

int stance_trial_ncoord(const stance_trial *t)
{
    return t->s->m->nq;
}

const char *stance_trial_coord_name(const stance_trial *t, int k)
{
    const stance_model *m = t->s->m;
    return k >= 0 && k < m->nq ? m->coord_name[m->dof_coord[k]] : NULL;
}

int stance_trial_coord_index(const stance_trial *t, const char *name)
{
    int k;
    for (k = 0; k < t->s->m->nq; k++)
        if (!strcmp(stance_trial_coord_name(t, k), name)) return k;
    return -1;
}

double stance_trial_coord(const stance_trial *t, int k)
{
    return k >= 0 && k < t->s->m->nq ? t->r->y[k] : NAN;
}

double stance_trial_coord_speed(const stance_trial *t, int k)
{
    return k >= 0 && k < t->s->m->nq ? t->r->y[t->s->m->nq + k] : NAN;
}

int stance_trial_nmuscle(const stance_trial *t)
{
    return t->s->m->nmtu;
}

const char *stance_trial_muscle_name(const stance_trial *t, int i)
{
    return i >= 0 && i < t->s->m->nmtu ? t->s->m->mtu_name[i] : NULL;
}

int stance_trial_muscle_index(const stance_trial *t, const char *name)
{
    return stance_mtu_index(t->s->m, name);
}

double stance_trial_activation(const stance_trial *t, int i)
{
    return i >= 0 && i < t->s->m->nmtu ? t->r->y[2 * t->s->m->nq + i] : NAN;
}

double stance_trial_control(const stance_trial *t, int i)
{
    return i >= 0 && i < t->s->m->nmtu ? t->r->u[i] : NAN;
}

double stance_trial_muscle_force(const stance_trial *t, int i)
{
    return i >= 0 && i < t->s->m->nmtu ? t->r->mo[i].tendon_force : NAN;
}

void stance_trial_floor(const stance_trial *t, double pos[3], double vel[3])
{
    memcpy(pos, t->r->floor_pos, sizeof t->r->floor_pos);
    if (vel) memcpy(vel, t->r->floor_vel, sizeof t->r->floor_vel);
}

int stance_trial_nfoot(const stance_trial *t)
{
    return t->s->contact->nmesh;
}

const char *stance_trial_foot_name(const stance_trial *t, int k)
{
    return k >= 0 && k < t->s->contact->nmesh ? t->s->contact->mesh[k].name : NULL;
}

int stance_trial_foot_force(const stance_trial *t, int k, double force[3], double moment[3])
{
    if (k < 0 || k >= t->s->contact->nmesh) {
        force[0] = force[1] = force[2] = 0.0;
        if (moment) moment[0] = moment[1] = moment[2] = 0.0;
        return -1;
    }
    memcpy(force, t->r->wrench[k] + 3, 3 * sizeof *force);
    if (moment) memcpy(moment, t->r->wrench[k], 3 * sizeof *moment);
    return 0;
}

const stance_sim *stance_trial_sim(const stance_trial *t)
{
    return t->s;
}

const stance_run *stance_trial_state(const stance_trial *t)
{
    return t->r;
}
