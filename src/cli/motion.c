/* stance — poses from OpenSim motion files (src/cli/motion.h). */
#include "stance/base/consts.h"
#include "cli/motion.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>


/* column of coordinate `name`: label == name, or a state path ".../name/value" */
static int coord_column(const stance_table *t, const char *name)
{
    size_t n = strlen(name);
    int i = stance_table_col(t, name);
    if (i >= 0) return i;
    for (i = 0; i < t->ncol; i++) {
        const char *l = t->label[i];
        size_t ll = strlen(l);
        if (ll >= n + 6 && !strcmp(l + ll - 6, "/value") &&
            !strncmp(l + ll - 6 - n, name, n) && (ll == n + 6 || l[ll - 7 - n] == '/'))
            return i;
    }
    return -1;
}

int stance_motion_columns(const stance_model *m, const stance_table *t, int *col,
                          const char *who)
{
    int c, nused = 0;
    for (c = 0; c < m->ncoord; c++) {
        col[c] = coord_column(t, m->coord_name[c]);
        if (col[c] == 0) col[c] = -1;            /* the time column is no coordinate */
        if (col[c] < 0) continue;
        if (m->coord_dof[c] < 0 && m->coord_coupled[c]) {
            fprintf(stderr, "%s: coordinate '%s' follows '%s' in the model; its column '%s' "
                    "is ignored\n", who, m->coord_name[c], m->coord_name[m->coord_couple_coord[c]],
                    t->label[col[c]]);
            col[c] = -1;
            continue;
        }
        if (m->coord_dof[c] < 0) {
            fprintf(stderr, "%s: coordinate '%s' is locked in the model; its column '%s' "
                    "is ignored (held at %.10g)\n", who, m->coord_name[c], t->label[col[c]],
                    m->coord_lock_value[c]);
            col[c] = -1;
            continue;
        }
        nused++;
    }
    return nused;
}

void stance_motion_pose(const stance_model *m, const stance_table *t, const int *col,
                        int r, stance_data *d)
{
    const double *row = t->data + (size_t)r * (size_t)t->ncol;
    int c;
    for (c = 0; c < m->ncoord; c++) {
        int k = m->coord_dof[c];
        double v;
        if (k < 0) continue;
        d->qd[k] = 0.0;
        if (col[c] < 0) {
            d->q[k] = m->coord_default[c];
            continue;
        }
        v = row[col[c]];
        if (t->in_degrees && m->coord_type[c] == STANCE_COORD_ROTATIONAL) v *= STANCE_DEG;
        d->q[k] = v;
    }
}

int stance_cli_two_args(int argc, char **argv, const char *who, const char *what,
                        void (*usage)(FILE *), const char *pos[2])
{
    int npos = 0, i, options = 1;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (options && (!strcmp(a, "--help") || !strcmp(a, "-h"))) {
            usage(stdout);
            if (fflush(stdout) == EOF || ferror(stdout)) {
                fprintf(stderr, "%s: writing to stdout failed\n", who);
                return 1;
            }
            return 0;
        }
        if (options && !strcmp(a, "--")) { options = 0; continue; }
        if (options && a[0] == '-' && a[1] != '\0') {
            fprintf(stderr, "%s: unknown option '%s'\n", who, a);
            usage(stderr);
            return 2;
        }
        if (npos == 2) {
            fprintf(stderr, "%s: too many arguments\n", who);
            usage(stderr);
            return 2;
        }
        pos[npos++] = a;
    }
    if (npos != 2) {
        fprintf(stderr, "%s: expected %s\n", who, what);
        usage(stderr);
        return 2;
    }
    return -1;
}

int stance_motion_input_open(int argc, char **argv, const char *who, const char *what,
                             void (*usage)(FILE *), stance_motion_input *in)
{
    char err[STANCE_ERR_MAX];
    const char *pos[2];
    int r;
    memset(in, 0, sizeof *in);
    r = stance_cli_two_args(argc, argv, who, what, usage, pos);
    if (r >= 0) return r;
    in->model_dir = pos[0];
    in->file = pos[1];
    in->m = stance_model_load(pos[0], err, sizeof err);
    if (!in->m || stance_table_read(pos[1], &in->t, err, sizeof err)) {
        fprintf(stderr, "%s: %s\n", who, err);
    } else if (!(in->d = calloc(1, sizeof *in->d))) {
        fprintf(stderr, "%s: out of memory\n", who);
    } else {
        stance_data_init(in->m, in->d);
        return -1;
    }
    stance_motion_input_free(in);
    return 1;
}

void stance_motion_input_free(stance_motion_input *in)
{
    free(in->d);
    stance_table_free(&in->t);
    stance_model_free(in->m);
}

int stance_motion_finish(const char *who, const char *suffix, int in_degrees, int ok,
                         stance_motion_table *t, stance_motion_input *in)
{
    char name[STANCE_NAME_MAX + 32], what[600];
    int status = 1;
    if (ok) {
        snprintf(name, sizeof name, "%s%s", in->m->name, suffix);
        if (stance_motion_table_write(stdout, name, in_degrees, t)) {
            int e = errno;
            snprintf(what, sizeof what, "%s: writing to stdout", who);
            errno = e;
            perror(what);
        } else {
            status = 0;
        }
    }
    stance_motion_table_free(t);
    stance_motion_input_free(in);
    return status;
}

int stance_motion_table_alloc(stance_motion_table *t, int nrow, int ncol)
{
    int i;
    t->nrow = nrow;
    t->ncol = ncol;
    t->data = calloc((size_t)nrow * (size_t)ncol, sizeof *t->data);
    t->label = calloc((size_t)ncol, sizeof *t->label);
    t->labelbuf = calloc((size_t)ncol, STANCE_MOTION_LABEL);
    if (!t->data || !t->label || !t->labelbuf) return -1;
    for (i = 0; i < ncol; i++) t->label[i] = t->labelbuf + (size_t)i * STANCE_MOTION_LABEL;
    if (ncol > 0) strcpy(t->label[0], "time");
    return 0;
}

void stance_motion_table_free(stance_motion_table *t)
{
    free(t->data);
    free(t->label);
    free(t->labelbuf);
}

int stance_motion_table_write(FILE *f, const char *name, int in_degrees,
                              const stance_motion_table *t)
{
    return stance_table_write(f, name, in_degrees, t->ncol, (const char *const *)t->label,
                              t->nrow, t->data);
}
