/* stance fd MODEL_DIR STATES_FILE — forward dynamics: the accelerations of the free
 * coordinates for each row of states (values, speeds, generalized forces), by the
 * articulated-body algorithm, gravity and the model's coordinate limits included, no
 * external forces. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "motion.h"
#include "stance/dynamics.h"
#include "stance/limit.h"
#include "stance/model.h"
#include "stance/storage.h"

static const double DEG = 3.14159265358979323846 / 180.0;

static void usage(FILE *f)
{
    fprintf(f,
        "usage: stance fd MODEL_DIR STATES_FILE\n\n"
        "Forward dynamics of the model in MODEL_DIR (gravity and the folder's coordinate\n"
        "limits, limits.txt, included; no muscles, contact or other external force) for\n"
        "each row of STATES_FILE, an OpenSim Storage .sto/.mot file with columns:\n"
        "  COORD        value of a coordinate (rad or m; degrees if inDegrees=yes)\n"
        "  COORD_u      its speed (rad/s or m/s; deg/s if inDegrees=yes)\n"
        "  COORD_force  generalized force on it (N m or N; optional, default 0)\n"
        "OpenSim 4 state paths ending in /COORD/value and /COORD/speed are accepted too.\n"
        "Missing coordinates are at their default value and speed; columns of locked\n"
        "coordinates and unknown columns are ignored.\n\n"
        "Writes to stdout a Storage table: time, then COORD_dudt for every free coordinate\n"
        "(rad/s^2 or m/s^2, inDegrees=no).\n\n"
        "exit status: 0 success, 1 bad input, singular joint or write error, 2 usage error\n");
}

/* column labelled exactly `label`, else -1; column 0 (time) never matches */
static int col_exact(const stance_table *t, const char *label)
{
    int i = stance_table_col(t, label);
    return i > 0 ? i : -1;
}

/* column of a state path ".../name/leaf" (or "name/leaf"), -1 if none */
static int col_path(const stance_table *t, const char *name, const char *leaf)
{
    size_t n = strlen(name), nl = strlen(leaf);
    int i;
    for (i = 1; i < t->ncol; i++) {
        const char *l = t->label[i];
        size_t ll = strlen(l);
        if (ll >= n + nl + 1 && l[ll - nl - 1] == '/' && !strcmp(l + ll - nl, leaf) &&
            !strncmp(l + ll - nl - 1 - n, name, n) &&
            (ll == n + nl + 1 || l[ll - nl - 2 - n] == '/'))
            return i;
    }
    return -1;
}

int cmd_fd(int argc, char **argv)
{
    const char *pos[2];
    int i;
    char err[STANCE_ERR_MAX];
    stance_model *m = NULL;
    stance_data *d = NULL;
    stance_table st;
    int cval[STANCE_MAX_COORD], cspd[STANCE_MAX_COORD], cfrc[STANCE_MAX_COORD];
    double q0[STANCE_MAX_COORD], qd0[STANCE_MAX_COORD];
    char **label = NULL;
    char *labelbuf = NULL;
    double *out = NULL;
    int ncol_out, r, c, k, nused = 0, status = STANCE_EXIT_INPUT;
    char name[STANCE_NAME_MAX + 32];

    memset(&st, 0, sizeof st);
    {
        int rc = stance_cli_two_args(argc, argv, "stance fd", "MODEL_DIR and STATES_FILE", usage, pos);
        if (rc >= 0) return rc;
    }

    m = stance_model_load(pos[0], err, sizeof err);
    if (!m) {
        fprintf(stderr, "stance fd: %s\n", err);
        return STANCE_EXIT_INPUT;
    }
    if (stance_table_read(pos[1], &st, err, sizeof err)) {
        fprintf(stderr, "stance fd: %s\n", err);
        goto done;
    }
    d = calloc(1, sizeof *d);
    if (!d) { fprintf(stderr, "stance fd: out of memory\n"); goto done; }
    stance_data_init(m, d);
    memcpy(q0, d->q, sizeof q0);
    memcpy(qd0, d->qd, sizeof qd0);

    for (c = 0; c < m->ncoord; c++) {
        const char *cn = m->coord_name[c];
        snprintf(name, sizeof name, "%s_u", cn);
        cspd[c] = col_exact(&st, name);
        if (cspd[c] < 0) cspd[c] = col_path(&st, cn, "speed");
        snprintf(name, sizeof name, "%s_force", cn);
        cfrc[c] = col_exact(&st, name);
        cval[c] = col_exact(&st, cn);
        if (cval[c] < 0) cval[c] = col_path(&st, cn, "value");
        if (m->coord_dof[c] < 0) {
            if (cval[c] >= 0 || cspd[c] >= 0 || cfrc[c] >= 0)
                fprintf(stderr, "stance fd: %s: coordinate '%s' is locked in the model; "
                        "its columns are ignored (held at %.10g)\n", pos[1], cn,
                        m->coord_lock_value[c]);
            cval[c] = cspd[c] = cfrc[c] = -1;
            continue;
        }
        nused += (cval[c] >= 0) + (cspd[c] >= 0) + (cfrc[c] >= 0);
    }
    if (nused == 0)
        fprintf(stderr, "stance fd: %s: warning: no column names a free coordinate of "
                "model '%s' (COORD, COORD_u, COORD_force); every row is the default state\n",
                pos[1], m->name);

    ncol_out = 1 + m->nq;
    label = calloc((size_t)ncol_out, sizeof *label);
    labelbuf = calloc((size_t)ncol_out, sizeof name);
    out = malloc((size_t)st.nrow * (size_t)ncol_out * sizeof *out);
    if (!label || !labelbuf || !out) { fprintf(stderr, "stance fd: out of memory\n"); goto done; }
    for (i = 0; i < ncol_out; i++) label[i] = labelbuf + (size_t)i * sizeof name;
    strcpy(label[0], "time");
    for (k = 0; k < m->nq; k++)
        snprintf(label[1 + k], sizeof name, "%s_dudt", m->coord_name[m->dof_coord[k]]);

    for (r = 0; r < st.nrow; r++) {
        const double *row = st.data + (size_t)r * (size_t)st.ncol;
        double *o = out + (size_t)r * (size_t)ncol_out;
        stance_data_init(m, d);            /* zero tau, fext, warnings */
        memcpy(d->q, q0, sizeof q0);
        memcpy(d->qd, qd0, sizeof qd0);
        for (c = 0; c < m->ncoord; c++) {
            int dof = m->coord_dof[c];
            double s = (st.in_degrees && m->coord_type[c] == STANCE_COORD_ROTATIONAL) ? DEG : 1.0;
            if (dof < 0) continue;
            if (cval[c] >= 0) d->q[dof] = row[cval[c]] * s;
            if (cspd[c] >= 0) d->qd[dof] = row[cspd[c]] * s;
            if (cfrc[c] >= 0) d->tau[dof] = row[cfrc[c]];
        }
        stance_limits_apply(m, d->q, d->qd, d->tau);   /* the model's own passive stops */
        if (stance_aba(m, d)) {
            fprintf(stderr, "stance fd: %s: time %.10g (row %d): a joint is singular at "
                    "this pose; the accelerations are undefined\n", pos[1], row[0], r + 1);
            goto done;
        }
        o[0] = row[0];
        for (k = 0; k < m->nq; k++) {
            o[1 + k] = d->qdd[k];
            if (!isfinite(o[1 + k])) {
                fprintf(stderr, "stance fd: %s: time %.10g (row %d): %s is not finite\n",
                        pos[1], row[0], r + 1, label[1 + k]);
                goto done;
            }
        }
    }

    snprintf(name, sizeof name, "%s_forward_dynamics", m->name);
    if (stance_table_write(stdout, name, 0, ncol_out, (const char *const *)label,
                           st.nrow, out)) {
        perror("stance fd: writing to stdout");
        goto done;
    }
    status = STANCE_EXIT_OK;
done:
    free(out);
    free(label);
    free(labelbuf);
    free(d);
    stance_table_free(&st);
    stance_model_free(m);
    return status;
}
