/* stance fd MODEL_DIR STATES_FILE — forward dynamics: the accelerations of the free
 * coordinates for each row of states (values, speeds, generalized forces), by the
 * articulated-body algorithm, gravity and the model's coordinate limits included, no
 * external forces. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stance/base/consts.h"
#include "cli/cmd.h"
#include "cli/motion.h"
#include "stance/dynamics/dynamics.h"
#include "stance/model/limit.h"
#include "stance/dynamics/bushing.h"
#include "stance/model/model.h"
#include "stance/io/storage.h"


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
        "Examples:\n"
        "  stance fd params/model/gait2392_70 run/states.sto\n\n"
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

/* where a row's state comes from: per coordinate the state file's column of its value
 * (COORD or .../COORD/value), speed (COORD_u or .../speed) and generalized force
 * (COORD_force), -1 where absent; the model's default state for the rest */
typedef struct {
    int cval[STANCE_MAX_COORD], cspd[STANCE_MAX_COORD], cfrc[STANCE_MAX_COORD];
    double q0[STANCE_MAX_COORD], qd0[STANCE_MAX_COORD];
    const char *file;
} fd_input;

/* the columns of each coordinate into in; none for a locked coordinate (a note if it
 * has columns). The count of columns used */
static int map_columns(const stance_model *m, const stance_table *st, fd_input *in)
{
    char name[STANCE_NAME_MAX + 32];
    int *cval = in->cval, *cspd = in->cspd, *cfrc = in->cfrc;
    int c, nused = 0;
    for (c = 0; c < m->ncoord; c++) {
        const char *cn = m->coord_name[c];
        snprintf(name, sizeof name, "%s_u", cn);
        cspd[c] = col_exact(st, name);
        if (cspd[c] < 0) cspd[c] = col_path(st, cn, "speed");
        snprintf(name, sizeof name, "%s_force", cn);
        cfrc[c] = col_exact(st, name);
        cval[c] = col_exact(st, cn);
        if (cval[c] < 0) cval[c] = col_path(st, cn, "value");
        if (m->coord_dof[c] < 0) {
            if (cval[c] >= 0 || cspd[c] >= 0 || cfrc[c] >= 0)
                fprintf(stderr, "stance fd: %s: coordinate '%s' is locked in the model; "
                        "its columns are ignored (held at %.10g)\n", in->file, cn,
                        m->coord_lock_value[c]);
            cval[c] = cspd[c] = cfrc[c] = -1;
            continue;
        }
        nused += (cval[c] >= 0) + (cspd[c] >= 0) + (cfrc[c] >= 0);
    }
    return nused;
}

/* the output table: time, then COORD_dudt of each degree of freedom */
static int fd_table_alloc(const stance_model *m, int nrow, stance_motion_table *t)
{
    int k;
    if (stance_motion_table_alloc(t, nrow, 1 + m->nq)) return -1;
    for (k = 0; k < m->nq; k++)
        snprintf(t->label[1 + k], STANCE_MOTION_LABEL, "%s_dudt", m->coord_name[m->dof_coord[k]]);
    return 0;
}

/* row r: the default state with the file's values, speeds and forces, the model's
 * passive stops, then ABA's accelerations. 0, or -1 after saying why */
static int fd_row(const stance_model *m, stance_data *d, const stance_table *st, int r,
                  const fd_input *in, stance_motion_table *t)
{
    const double *row = st->data + (size_t)r * (size_t)st->ncol;
    double *o = t->data + (size_t)r * (size_t)t->ncol;
    const char *file = in->file;
    int c, k;
    stance_data_init(m, d);            /* zero tau, fext, warnings */
    memcpy(d->q, in->q0, sizeof in->q0);
    memcpy(d->qd, in->qd0, sizeof in->qd0);
    for (c = 0; c < m->ncoord; c++) {
        int dof = m->coord_dof[c];
        double s = (st->in_degrees && m->coord_type[c] == STANCE_COORD_ROTATIONAL) ? STANCE_DEG : 1.0;
        if (dof < 0) continue;
        if (in->cval[c] >= 0) d->q[dof] = row[in->cval[c]] * s;
        if (in->cspd[c] >= 0) d->qd[dof] = row[in->cspd[c]] * s;
        if (in->cfrc[c] >= 0) d->tau[dof] = row[in->cfrc[c]];
    }
    stance_limits_apply(m, d->q, d->qd, d->tau);   /* the model's own passive stops */
    if (m->nbush > 0) {                            /* and its bushings, at this state */
        stance_kinematics(m, d);
        stance_bushings_apply(m, d);
    }
    if (stance_aba(m, d)) {
        fprintf(stderr, "stance fd: %s: time %.10g (row %d): a joint is singular at "
                "this pose; the accelerations are undefined\n", file, row[0], r + 1);
        return -1;
    }
    o[0] = row[0];
    for (k = 0; k < m->nq; k++) {
        o[1 + k] = d->qdd[k];
        if (!isfinite(o[1 + k])) {
            fprintf(stderr, "stance fd: %s: time %.10g (row %d): %s is not finite\n",
                    file, row[0], r + 1, t->label[1 + k]);
            return -1;
        }
    }
    return 0;
}

int stance_cmd_fd(int argc, char **argv)
{
    stance_motion_input io;
    stance_motion_table out;
    fd_input in;
    int r, ok = 0;

    memset(&out, 0, sizeof out);
    r = stance_motion_input_open(argc, argv, "stance fd", "MODEL_DIR and STATES_FILE", usage, &io);
    if (r >= 0) return r;
    memcpy(in.q0, io.d->q, sizeof in.q0);
    memcpy(in.qd0, io.d->qd, sizeof in.qd0);
    in.file = io.file;
    if (map_columns(io.m, &io.t, &in) == 0)
        fprintf(stderr, "stance fd: %s: warning: no column names a free coordinate of "
                "model '%s' (COORD, COORD_u, COORD_force); every row is the default state\n",
                io.file, io.m->name);
    if (fd_table_alloc(io.m, io.t.nrow, &out)) { fprintf(stderr, "stance fd: out of memory\n"); goto done; }
    for (r = 0; r < io.t.nrow; r++)
        if (fd_row(io.m, io.d, &io.t, r, &in, &out)) goto done;
    ok = 1;
done:
    return stance_motion_finish("stance fd", "_forward_dynamics", 0, ok, &out, &io);
}
