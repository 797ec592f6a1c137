/* stance — a recorded run read back (include/stance/view/run.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stance/base/error.h"
#include "stance/sim/setup.h"
#include "stance/view/run.h"

const char *const stance_view_table_file[STANCE_VIEW_NTAB] = {
    "states.sto", "activations.sto", "contact.sto", "platform.sto", "com.sto"
};

void stance_view_run_free(stance_view_run *r)
{
    int k;
    stance_world_free(r->w);
    for (k = 0; k < STANCE_VIEW_NTAB; k++) stance_table_free(&r->tab[k]);
    memset(r, 0, sizeof *r);
}

/* the world of DIR/world.txt; NULL with a message */
static stance_world *load_world(const char *dir, char *err, size_t errlen)
{
    char path[4096];
    stance_setup s;
    int st;
    const char *p[STANCE_SETUP_NKEY] = { NULL, NULL, NULL, NULL };
    int k;
    if ((size_t)snprintf(path, sizeof path, "%s/world.txt", dir) >= sizeof path) {
        stance_err_set(err, errlen, "%s/world.txt: path too long", dir);
        return NULL;
    }
    st = stance_setup_read(path, &s, err, errlen);
    if (st == 1) {
        stance_err_set(err, errlen, "%s: no such file (not a run folder of `stance simulate "
                       "--out`, or one written before world.txt was recorded)", path);
        return NULL;
    }
    if (st) return NULL;
    for (k = 0; k < STANCE_SETUP_NKEY; k++) {
        if (s.has[k]) p[k] = s.path[k];
        else if (k != STANCE_SETUP_LIMITS) {
            stance_err_set(err, errlen, "%s: no %s line (a run's world names its model, contact "
                           "and posture)", path, stance_setup_key(k));
            return NULL;
        }
    }
    return stance_world_load(p[STANCE_SETUP_MODEL], p[STANCE_SETUP_LIMITS],
                             p[STANCE_SETUP_CONTACT], p[STANCE_SETUP_POSTURE], err, errlen);
}

/* column `label` of table k, or -1 after the message "FILE: no column LABEL" */
static int need_col(const stance_view_run *r, const char *dir, int k, const char *label,
                    char *err, size_t errlen)
{
    int c = stance_table_col(&r->tab[k], label);
    if (c < 0)
        stance_err_set(err, errlen, "%s/%s: no column '%s'", dir, stance_view_table_file[k], label);
    return c;
}

/* the columns the frames read; 0 or -1 with a message */
static int find_columns(stance_view_run *r, const char *dir, char *err, size_t errlen)
{
    const stance_model *m = r->w->m;
    const stance_contact *c = r->w->contact;
    static const char *const plat[3] = { "platform_x", "platform_y", "platform_z" };
    static const char *const com[3] = { "center_of_mass_X", "center_of_mass_Y",
                                        "center_of_mass_Z" };
    char label[256];
    int k;
    for (k = 0; k < m->nq; k++) {
        int co = m->dof_coord[k];
        snprintf(label, sizeof label, "/jointset/%s/%s/value", m->jnt_name[m->coord_joint[co]],
                 m->coord_name[co]);
        if ((r->q_col[k] = need_col(r, dir, STANCE_VIEW_STATES, label, err, errlen)) < 0) return -1;
    }
    for (k = 0; k < m->nmtu; k++)
        if ((r->act_col[k] = need_col(r, dir, STANCE_VIEW_ACT, m->mtu_name[k], err, errlen)) < 0)
            return -1;
    for (k = 0; k < c->nmesh; k++) {
        int i;
        static const char *const suf[6] = { "vx", "vy", "vz", "px", "py", "pz" };
        for (i = 0; i < 6; i++) {
            snprintf(label, sizeof label, "%s_ground_force_%s", c->mesh[k].name, suf[i]);
            if ((r->foot_col[k][i] = need_col(r, dir, STANCE_VIEW_CONTACT, label, err, errlen)) < 0)
                return -1;
        }
    }
    for (k = 0; k < 3; k++)
        if ((r->plat_col[k] = need_col(r, dir, STANCE_VIEW_PLATFORM, plat[k], err, errlen)) < 0
            || (r->com_col[k] = need_col(r, dir, STANCE_VIEW_COM, com[k], err, errlen)) < 0)
            return -1;
    return 0;
}

int stance_view_run_load(const char *dir, stance_view_run *r, char *err, size_t errlen)
{
    char path[4096];
    int k, i;
    memset(r, 0, sizeof *r);
    if (!(r->w = load_world(dir, err, errlen))) goto fail;
    for (k = 0; k < STANCE_VIEW_NTAB; k++) {
        if ((size_t)snprintf(path, sizeof path, "%s/%s", dir, stance_view_table_file[k]) >= sizeof path) {
            stance_err_set(err, errlen, "%s/%s: path too long", dir, stance_view_table_file[k]);
            goto fail;
        }
        if (stance_table_read(path, &r->tab[k], err, errlen)) goto fail;
    }
    r->nrow = r->tab[0].nrow;
    for (k = 1; k < STANCE_VIEW_NTAB; k++) {
        const stance_table *t = &r->tab[k];
        if (t->nrow != r->nrow) {
            stance_err_set(err, errlen, "%s/%s: %d rows, %s has %d (one run records every "
                           "table at the same times)", dir, stance_view_table_file[k], t->nrow,
                           stance_view_table_file[0], r->nrow);
            goto fail;
        }
        for (i = 0; i < r->nrow; i++)
            if (t->data[(size_t)i * (size_t)t->ncol] != r->tab[0].data[(size_t)i * (size_t)r->tab[0].ncol]) {
                stance_err_set(err, errlen, "%s/%s: row %d: time %.10g, %s has %.10g", dir,
                               stance_view_table_file[k], i + 1, t->data[(size_t)i * (size_t)t->ncol],
                               stance_view_table_file[0],
                               r->tab[0].data[(size_t)i * (size_t)r->tab[0].ncol]);
                goto fail;
            }
    }
    if (find_columns(r, dir, err, errlen)) goto fail;
    r->t0 = r->tab[0].data[0];
    r->t1 = r->tab[0].data[(size_t)(r->nrow - 1) * (size_t)r->tab[0].ncol];
    return 0;
fail:
    stance_view_run_free(r);
    return -1;
}

/* the row i and weight w with t = (1 - w) time[i] + w time[i + 1] (clamped) */
static void locate(const stance_view_run *r, double t, int *i, double *w)
{
    const stance_table *s = &r->tab[0];
    int lo = 0, hi = r->nrow - 1;
    double ta, tb;
    if (r->nrow < 2 || t <= r->t0) { *i = 0; *w = 0.0; return; }
    if (t >= r->t1) { *i = r->nrow - 1; *w = 0.0; return; }
    while (hi - lo > 1) {            /* time[lo] <= t < time[hi] */
        int mid = (lo + hi) / 2;
        if (s->data[(size_t)mid * (size_t)s->ncol] <= t) lo = mid; else hi = mid;
    }
    ta = s->data[(size_t)lo * (size_t)s->ncol];
    tb = s->data[(size_t)hi * (size_t)s->ncol];
    *i = lo;
    *w = tb > ta ? (t - ta) / (tb - ta) : 0.0;
}

static double value(const stance_table *t, int i, double w, int c)
{
    double a = t->data[(size_t)i * (size_t)t->ncol + (size_t)c];
    if (w == 0.0) return a;
    return a + w * (t->data[(size_t)(i + 1) * (size_t)t->ncol + (size_t)c] - a);
}

double stance_view_value(const stance_view_run *r, int k, int c, double t)
{
    int i;
    double w;
    locate(r, t, &i, &w);
    return value(&r->tab[k], i, w, c);
}

void stance_view_frame_at(const stance_view_run *r, double t, stance_view_frame *f)
{
    const stance_model *m = r->w->m;
    const stance_table *pl = &r->tab[STANCE_VIEW_PLATFORM], *cm = &r->tab[STANCE_VIEW_COM];
    const stance_table *ct = &r->tab[STANCE_VIEW_CONTACT];
    int i, k, j;
    double w;
    locate(r, t, &i, &w);
    f->t = t < r->t0 ? r->t0 : t > r->t1 ? r->t1 : t;
    for (k = 0; k < m->nq; k++) f->q[k] = value(&r->tab[STANCE_VIEW_STATES], i, w, r->q_col[k]);
    for (k = 0; k < m->nmtu; k++) f->act[k] = value(&r->tab[STANCE_VIEW_ACT], i, w, r->act_col[k]);
    for (k = 0; k < r->w->contact->nmesh; k++)
        for (j = 0; j < 3; j++) {
            f->force[k][j] = value(ct, i, w, r->foot_col[k][j]);
            f->cop[k][j] = value(ct, i, w, r->foot_col[k][3 + j]);
        }
    for (j = 0; j < 3; j++) {
        f->platform[j] = value(pl, i, w, r->plat_col[j]);
        f->com[j] = value(cm, i, w, r->com_col[j]);
    }
}
