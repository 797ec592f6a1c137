/* stance — the time plots of a recorded run (include/stance/view/plot.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stance/base/consts.h"
#include "stance/base/error.h"
#include "stance/base/file.h"
#include "stance/evaluate/evaluate.h"
#include "stance/evaluate/svg.h"
#include "stance/view/plot.h"

#define MAX_SERIES (STANCE_MAX_COORD + 8)
#define NAME_LEN 96

const char *const stance_view_plot_file[STANCE_VIEW_NPLOT] = {
    "com_height.svg", "com_sway.svg", "joints.svg", "activations.svg", "floor.svg",
    "contact_forces.svg", "cop.svg"
};

/* the series of one plot: column col[s] of table tab[s], times scale[s], minus its first
 * value if rel[s] or minus offset[s] */
typedef struct {
    int nser;
    int tab[MAX_SERIES], col[MAX_SERIES], rel[MAX_SERIES];
    double scale[MAX_SERIES], offset[MAX_SERIES];
    char name[MAX_SERIES][NAME_LEN];
    const char *title, *ylabel;
} plot_spec;

static void add(plot_spec *p, int tab, int col, double scale, int rel, double offset,
                const char *name)
{
    int s = p->nser++;
    p->tab[s] = tab;
    p->col[s] = col;
    p->scale[s] = scale;
    p->rel[s] = rel;
    p->offset[s] = offset;
    snprintf(p->name[s], NAME_LEN, "%s", name);
}

/* the joint coordinates: free, rotational, outside the joint whose parent is ground */
static void joints_spec(const stance_view_run *r, plot_spec *p)
{
    const stance_model *m = r->w->m;
    int k;
    for (k = 0; k < m->nq; k++) {
        int co = m->dof_coord[k], j = m->coord_joint[co];
        if (m->body_parent[j] == 0 || m->coord_type[co] != STANCE_COORD_ROTATIONAL) continue;
        if (p->nser < MAX_SERIES)
            add(p, STANCE_VIEW_STATES, r->q_col[k], 1.0 / STANCE_DEG, 0, 0.0, m->coord_name[co]);
    }
}

/* plot i of r */
static void spec_of(const stance_view_run *r, int i, plot_spec *p)
{
    const stance_contact *c = r->w->contact;
    char name[NAME_LEN];
    int k;
    memset(p, 0, sizeof *p);
    switch (i) {
    case 0:
        p->title = "mass center height above the floor";
        p->ylabel = "height (m)";
        add(p, STANCE_VIEW_COM, r->com_col[1], 1.0, 0, r->w->floor_y, "mass center height");
        break;
    case 1:
        p->title = "mass center sway from its first position";
        p->ylabel = "displacement (cm)";
        add(p, STANCE_VIEW_COM, r->com_col[0], 100.0, 1, 0.0, "AP (+ forward)");
        add(p, STANCE_VIEW_COM, r->com_col[2], 100.0, 1, 0.0, "ML (+ right)");
        break;
    case 2:
        p->title = "joint angles";
        p->ylabel = "angle (deg)";
        joints_spec(r, p);
        break;
    case 3:
        p->title = "activations of the muscles of Fig 6";
        p->ylabel = "activation";
        for (k = 0; k < STANCE_EVAL_NMUSCLE; k++) {
            int mu = stance_mtu_index(r->w->m, stance_eval_muscle_name[k]);
            if (mu < 0) continue;
            snprintf(name, sizeof name, "%s (%s)", stance_eval_muscle_abbr[k], stance_eval_muscle_name[k]);
            add(p, STANCE_VIEW_ACT, r->act_col[mu], 1.0, 0, 0.0, name);
        }
        break;
    case 4:
        p->title = "floor displacement";
        p->ylabel = "displacement (cm)";
        add(p, STANCE_VIEW_PLATFORM, r->plat_col[0], 100.0, 0, 0.0, "AP (+ forward)");
        add(p, STANCE_VIEW_PLATFORM, r->plat_col[2], 100.0, 0, 0.0, "ML (+ right)");
        break;
    case 5:
        p->title = "floor forces on the feet";
        p->ylabel = "force (N)";
        for (k = 0; k < c->nmesh; k++) {
            static const char *const ax[3] = { "x (forward)", "y (up)", "z (right)" };
            int j;
            for (j = 0; j < 3; j++) {
                snprintf(name, sizeof name, "%s %s", c->mesh[k].name, ax[j]);
                add(p, STANCE_VIEW_CONTACT, r->foot_col[k][j], 1.0, 0, 0.0, name);
            }
        }
        break;
    default:
        p->title = "centres of pressure";
        p->ylabel = "position (cm)";
        for (k = 0; k < c->nmesh; k++) {
            snprintf(name, sizeof name, "%s AP (x)", c->mesh[k].name);
            add(p, STANCE_VIEW_CONTACT, r->foot_col[k][3], 100.0, 0, 0.0, name);
            snprintf(name, sizeof name, "%s ML (z)", c->mesh[k].name);
            add(p, STANCE_VIEW_CONTACT, r->foot_col[k][5], 100.0, 0, 0.0, name);
        }
        break;
    }
}

/* one plot into path; 0 or -1 with a message */
static int write_plot(const stance_view_run *r, const plot_spec *p, const char *path,
                      double *t, double *y, char *err, size_t errlen)
{
    const char *names[MAX_SERIES];
    char tmp[4200];
    FILE *f;
    int s, k;
    const int n = r->nrow;
    for (k = 0; k < n; k++) t[k] = r->tab[0].data[(size_t)k * (size_t)r->tab[0].ncol];
    for (s = 0; s < p->nser; s++) {
        const stance_table *tb = &r->tab[p->tab[s]];
        double first = tb->data[(size_t)p->col[s]];
        names[s] = p->name[s];
        for (k = 0; k < n; k++) {
            double v = tb->data[(size_t)k * (size_t)tb->ncol + (size_t)p->col[s]];
            v = p->rel[s] ? v - first : v - p->offset[s];
            y[(size_t)s * (size_t)n + (size_t)k] = v * p->scale[s];
        }
    }
    if (!(f = stance_atomic_open(path, tmp, sizeof tmp, err, errlen))) return -1;
    if (stance_svg_timeplot(f, p->title, p->ylabel, n, t, p->nser > 0 ? p->nser : 1, names, y)) {
        fclose(f);
        remove(tmp);
        stance_err_set(err, errlen, "%s: write failed", path);
        return -1;
    }
    return stance_atomic_commit(f, tmp, path, err, errlen);
}

int stance_view_plot(const stance_view_run *r, const char *dir, char *err, size_t errlen)
{
    double *t = malloc((size_t)r->nrow * sizeof *t);
    double *y = malloc((size_t)r->nrow * MAX_SERIES * sizeof *y);
    plot_spec *p = malloc(sizeof *p);
    char path[4096];
    int i, rc = 0;
    if (!t || !y || !p) {
        stance_err_set(err, errlen, "out of memory");
        rc = -1;
    }
    for (i = 0; i < STANCE_VIEW_NPLOT && !rc; i++) {
        spec_of(r, i, p);
        if (p->nser == 0) {     /* nothing to draw: one flat series of NaN */
            add(p, STANCE_VIEW_COM, 0, NAN, 0, 0.0, "(none)");
        }
        if ((size_t)snprintf(path, sizeof path, "%s/%s", dir, stance_view_plot_file[i]) >= sizeof path) {
            stance_err_set(err, errlen, "%s: path too long", dir);
            rc = -1;
        } else rc = write_plot(r, p, path, t, y, err, errlen);
    }
    free(t);
    free(y);
    free(p);
    return rc;
}
