/* stance fk MODEL_DIR MOTION_FILE — forward kinematics along a motion, written to stdout
 * as OpenSim's BodyKinematics "pos_global" table: for ground and every body its mass
 * center in ground (m) and the body-fixed X-Y-Z angles of its frame (degrees), then the
 * whole-body mass center. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stance/base/consts.h"
#include "cli/cmd.h"
#include "stance/dynamics/dynamics.h"
#include "stance/math/spatial.h"
#include "stance/model/model.h"
#include "stance/io/storage.h"
#include "cli/motion.h"


static void usage(FILE *f)
{
    fprintf(f,
        "usage: stance fk MODEL_DIR MOTION_FILE\n\n"
        "Forward kinematics of the model in MODEL_DIR along the motion in MOTION_FILE (an\n"
        "OpenSim Storage .mot/.sto file). Columns are matched to coordinates by name\n"
        "(COORD, or an OpenSim 4 state path ending in /COORD/value); rotational values are\n"
        "in degrees if the header says inDegrees=yes, else radians; translations in metres.\n"
        "Coordinates without a column stay at their default value; columns of locked\n"
        "coordinates are ignored (they stay at their lock value); other columns are ignored.\n\n"
        "Writes to stdout a Storage table like OpenSim's BodyKinematics pos_global output:\n"
        "time, then for ground and each body NAME_X NAME_Y NAME_Z (mass center in ground, m)\n"
        "and NAME_Ox NAME_Oy NAME_Oz (body-fixed X-Y-Z angles of the body frame, degrees),\n"
        "then center_of_mass_X/Y/Z (whole body, m); inDegrees=yes.\n\n"
        "Examples:\n"
        "  stance fk params/model/gait2392_70 params/motion/stand_and_squat.mot\n\n"
        "exit status: 0 success, 1 bad input or write error, 2 usage error\n");
}

/* the labels: time, NAME_X NAME_Y NAME_Z NAME_Ox NAME_Oy NAME_Oz per body (ground
 * first), center_of_mass_X/Y/Z */
static void fk_labels(const stance_model *m, stance_motion_table *t)
{
    static const char *const suf[6] = { "X", "Y", "Z", "Ox", "Oy", "Oz" };
    int b, i;
    for (b = 0; b < m->nbody; b++)
        for (i = 0; i < 6; i++)
            snprintf(t->label[1 + 6 * b + i], STANCE_MOTION_LABEL, "%s_%s", m->body_name[b], suf[i]);
    strcpy(t->label[t->ncol - 3], "center_of_mass_X");
    strcpy(t->label[t->ncol - 2], "center_of_mass_Y");
    strcpy(t->label[t->ncol - 1], "center_of_mass_Z");
}

/* row r of the output at the pose of row r of the motion (d->q set, kinematics done):
 * each body's mass center and X-Y-Z angles, the whole-body mass center. 0, or -1 after
 * saying which column is not finite */
static int fk_row(const stance_model *m, stance_data *d, double time, const char *file,
                  stance_motion_table *t, int r)
{
    double *o = t->data + (size_t)r * (size_t)t->ncol, com[3], vcom[3];
    int b, i;
    o[0] = time;
    for (b = 0; b < m->nbody; b++) {
        double p[3], ang[3];
        if (b == 0) {        /* ground: its frame is the ground frame */
            p[0] = m->body_com[0][0]; p[1] = m->body_com[0][1]; p[2] = m->body_com[0][2];
            ang[0] = ang[1] = ang[2] = 0.0;
        } else {
            stance_body_com_pos(m, d, b, p);
            stance_rot_to_xyz(d->xmat[b], ang);
        }
        for (i = 0; i < 3; i++) {
            o[1 + 6 * b + i] = p[i] + 0.0;              /* + 0.0: no "-0" */
            o[1 + 6 * b + 3 + i] = ang[i] / STANCE_DEG + 0.0;
        }
    }
    stance_com(m, d, com, vcom);
    for (i = 0; i < 3; i++) o[t->ncol - 3 + i] = com[i];
    for (i = 0; i < t->ncol; i++)
        if (!isfinite(o[i])) {
            fprintf(stderr, "stance fk: %s: time %.10g: column %s is not finite\n", file, time,
                    t->label[i]);
            return -1;
        }
    return 0;
}

int stance_cmd_fk(int argc, char **argv)
{
    char who[600];
    stance_motion_input in;
    stance_motion_table out;
    int col[STANCE_MAX_COORD];
    int r, ok = 0;

    memset(&out, 0, sizeof out);
    r = stance_motion_input_open(argc, argv, "stance fk", "MODEL_DIR and MOTION_FILE", usage, &in);
    if (r >= 0) return r;
    snprintf(who, sizeof who, "stance fk: %s", in.file);
    if (stance_motion_columns(in.m, &in.t, col, who) == 0)
        fprintf(stderr, "stance fk: %s: warning: no column names a free coordinate of "
                "model '%s'; every row is the default pose\n", in.file, in.m->name);
    if (stance_motion_table_alloc(&out, in.t.nrow, 1 + 6 * in.m->nbody + 3)) {
        fprintf(stderr, "stance fk: out of memory\n");
        goto done;
    }
    fk_labels(in.m, &out);
    for (r = 0; r < in.t.nrow; r++) {
        stance_motion_pose(in.m, &in.t, col, r, in.d);
        stance_kinematics(in.m, in.d);
        if (fk_row(in.m, in.d, in.t.data[(size_t)r * (size_t)in.t.ncol], in.file, &out, r))
            goto done;
    }
    ok = 1;
done:
    return stance_motion_finish("stance fk", "_BodyKinematics_pos_global", 1, ok, &out, &in);
}
