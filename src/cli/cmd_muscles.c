/* stance muscles / stance moment-arms — muscle quantities along a motion, one table per
 * quantity and one column per muscle, like OpenSim's MuscleAnalysis. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stance/base/consts.h"
#include "cli/cmd.h"
#include "cli/motion.h"
#include "cli/options.h"
#include "stance/muscle/muscle.h"
#include "stance/muscle/path.h"


static const char *const quantities[] = {
    "length", "fiber_length", "tendon_length", "pennation", "tendon_force",
    "passive_fiber_force", "active_fiber_force", "norm_fiber_length", "moment_arm"
};
enum { Q_LENGTH, Q_FIBER_LENGTH, Q_TENDON_LENGTH, Q_PENNATION, Q_TENDON_FORCE,
       Q_PASSIVE, Q_ACTIVE, Q_NORM_FIBER_LENGTH, Q_MOMENT_ARM };

static void usage_muscles(FILE *f)
{
    fprintf(f,
        "usage: stance muscles MODEL_DIR [MOTION_FILE] [--quantity Q] [--activation A]\n\n"
        "Muscle quantities at the default pose, or at every frame of MOTION_FILE (an OpenSim\n"
        "Storage/motion file; columns matched to coordinates as in `stance fk`), written to\n"
        "stdout as a Storage table: time, then one column per muscle (like OpenSim's\n"
        "MuscleAnalysis). Q is one of\n"
        "  length               muscle-tendon length L^MT (m) (default)\n"
        "  fiber_length         fiber length (m)           \\\n"
        "  tendon_length        tendon length (m)           | at static equilibrium:\n"
        "  pennation            pennation angle (degrees)   | activation A (default 0,\n"
        "  tendon_force         tendon force (N)            | raised to the muscle's\n"
        "  passive_fiber_force  F0 fPE (N)                  | minimum activation), zero\n"
        "  active_fiber_force   F0 a fL fV (N)              | fiber velocity\n"
        "  norm_fiber_length    fiber length / optimal     /\n\n"
        "Examples:\n"
        "  stance muscles params/model/gait2392_70 params/motion/stand_and_squat.mot\n"
        "  stance muscles params/model/gait2392_70 --quantity tendon_force --activation 0.2\n\n"
        "exit status: 0 success, 1 bad input or write error, 2 usage error\n");
}

static void usage_arms(FILE *f)
{
    fprintf(f,
        "usage: stance moment-arms MODEL_DIR COORD [MOTION_FILE]\n\n"
        "Moment arm of every muscle about coordinate COORD (OpenSim's convention: -dL^MT/dq,\n"
        "m for rotational coordinates, dimensionless for translational ones) at the default\n"
        "pose or at every frame of MOTION_FILE, as a Storage table on stdout. For a locked\n"
        "coordinate the moment arm is that of the same model with the coordinate free at its\n"
        "held value.\n\n"
        "Examples:\n"
        "  stance moment-arms params/model/gait2392_70 knee_angle_r\n"
        "  stance moment-arms params/model/gait2392_70 ankle_angle_r params/motion/stand_and_squat.mot\n\n"
        "exit status: 0 success, 1 bad input or write error, 2 usage error\n");
}

/* the table: rows x (1 + nmtu), labels time + muscle names */
typedef struct {
    int nrow, ncol;
    double *data;
    char **label;
} out_table;

static int table_alloc(out_table *o, const stance_model *m, int nrow)
{
    int i;
    o->nrow = nrow;
    o->ncol = 1 + m->nmtu;
    o->data = calloc((size_t)nrow * (size_t)o->ncol, sizeof *o->data);
    o->label = calloc((size_t)o->ncol, sizeof *o->label);
    if (!o->data || !o->label) return -1;
    o->label[0] = "time";
    for (i = 0; i < m->nmtu; i++) o->label[1 + i] = (char *)m->mtu_name[i];
    return 0;
}

static void table_free(out_table *o)
{
    free(o->data);
    free(o->label);
}

/* the value of quantity q for muscle i at the current kinematics */
static int muscle_value(const stance_model *m, const stance_data *d,
                        const stance_muscle_params *mp, int i, int q, double act, double *v)
{
    stance_muscle_out mo;
    double lm, lmt = stance_path_length(m, d, i, NULL, NULL);
    if (q == Q_LENGTH) { *v = lmt; return 0; }
    stance_muscle_equilibrium(&mp[i], lmt, act, &lm, &mo);
    switch (q) {
    case Q_FIBER_LENGTH: *v = mo.fiber_length; break;
    case Q_TENDON_LENGTH: *v = mo.tendon_length; break;
    case Q_PENNATION: *v = mo.pennation / STANCE_DEG; break;
    case Q_TENDON_FORCE: *v = mo.tendon_force; break;
    case Q_PASSIVE: *v = mo.passive_force; break;
    case Q_ACTIVE: *v = mo.active_force; break;
    default: *v = mo.norm_fiber_length; break;
    }
    return (mo.flags & (STANCE_MUSCLE_NOCONV | STANCE_MUSCLE_BADINPUT)) ? -1 : 0;
}

/* shared driver of both commands; q = Q_MOMENT_ARM for moment-arms */
static int run(const char *who, const char *model_dir, const char *motion, int q,
               double act, const char *coord_name)
{
    char err[STANCE_ERR_MAX], whob[600];
    stance_model *m = stance_model_load(model_dir, err, sizeof err);
    stance_data *d = NULL;
    stance_muscle_params *mp = NULL;
    stance_table mot;
    out_table o = { 0, 0, NULL, NULL };
    int col[STANCE_MAX_COORD], nrow = 1, r, i, coord = -1, status = STANCE_EXIT_INPUT;
    char name[STANCE_NAME_MAX + 64];

    memset(&mot, 0, sizeof mot);
    if (!m) {
        fprintf(stderr, "%s: %s\n", who, err);
        return STANCE_EXIT_INPUT;
    }
    if (coord_name) {
        coord = stance_coord_index(m, coord_name);
        if (coord < 0) {
            fprintf(stderr, "%s: model %s has no coordinate '%s'\n", who, model_dir, coord_name);
            goto done;
        }
        if (m->coord_coupled[coord]) {
            fprintf(stderr, "%s: coordinate '%s' follows '%s' (a coupler): its moment arms are "
                    "part of those about '%s'\n", who, coord_name,
                    m->coord_name[m->coord_couple_coord[coord]], m->coord_name[m->coord_couple_coord[coord]]);
            goto done;
        }
        if (m->coord_dof[coord] < 0) {
            /* a locked coordinate: free it in this copy, held at its lock value */
            m->coord_locked[coord] = 0;
            m->coord_default[coord] = m->coord_lock_value[coord];
            if (stance_model_finalize(m, err, sizeof err)) {
                fprintf(stderr, "%s: %s\n", who, err);
                goto done;
            }
        }
    }
    if (q != Q_LENGTH && q != Q_MOMENT_ARM) {
        mp = calloc((size_t)(m->nmtu > 0 ? m->nmtu : 1), sizeof *mp);
        if (!mp) { fprintf(stderr, "%s: out of memory\n", who); goto done; }
        if (stance_muscle_params_build_all(m, mp, err, sizeof err)) {
            fprintf(stderr, "%s: %s: %s\n", who, model_dir, err);
            goto done;
        }
    }
    if (motion) {
        if (stance_table_read(motion, &mot, err, sizeof err)) {
            fprintf(stderr, "%s: %s\n", who, err);
            goto done;
        }
        snprintf(whob, sizeof whob, "%s: %s", who, motion);
        if (stance_motion_columns(m, &mot, col, whob) == 0)
            fprintf(stderr, "%s: warning: no column names a free coordinate; every row is "
                    "the default pose\n", whob);
        nrow = mot.nrow;
    }
    d = calloc(1, sizeof *d);
    if (!d || table_alloc(&o, m, nrow)) { fprintf(stderr, "%s: out of memory\n", who); goto done; }
    stance_data_init(m, d);
    for (r = 0; r < nrow; r++) {
        double *row = o.data + (size_t)r * (size_t)o.ncol;
        if (motion) stance_motion_pose(m, &mot, col, r, d);
        stance_kinematics(m, d);
        row[0] = motion ? mot.data[(size_t)r * (size_t)mot.ncol] : 0.0;
        for (i = 0; i < m->nmtu; i++) {
            double v;
            if (q == Q_MOMENT_ARM) {
                v = stance_path_moment_arm(m, d, i, coord);
            } else if (muscle_value(m, d, mp, i, q, act, &v)) {
                fprintf(stderr, "%s: time %.10g: muscle %s: the equilibrium did not converge\n",
                        who, row[0], m->mtu_name[i]);
                goto done;
            }
            if (!isfinite(v)) {
                fprintf(stderr, "%s: time %.10g: muscle %s: value not finite\n", who, row[0],
                        m->mtu_name[i]);
                goto done;
            }
            row[1 + i] = v + 0.0;
        }
    }
    if (q == Q_MOMENT_ARM) snprintf(name, sizeof name, "MuscleAnalysis_MomentArm_%s", coord_name);
    else snprintf(name, sizeof name, "MuscleAnalysis_%s", quantities[q]);
    if (stance_table_write(stdout, name, q == Q_PENNATION, o.ncol, (const char *const *)o.label,
                           o.nrow, o.data)) {
        fprintf(stderr, "%s: writing to stdout failed\n", who);
        goto done;
    }
    status = STANCE_EXIT_OK;
done:
    table_free(&o);
    free(mp);
    free(d);
    stance_table_free(&mot);
    stance_model_free(m);
    return status;
}

int stance_cmd_muscles(int argc, char **argv)
{
    const char *pos[2] = { NULL, NULL };
    int npos = 0, i, q = Q_LENGTH;
    double act = 0.0;
    if (stance_cli_help_requested(argc, argv)) {
        usage_muscles(stdout);
        return fflush(stdout) ? STANCE_EXIT_INPUT : STANCE_EXIT_OK;
    }
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--quantity") || !strcmp(a, "--activation")) {
            if (i + 1 >= argc) {
                fprintf(stderr, "stance muscles: %s needs a value\n", a);
                return STANCE_EXIT_USAGE;
            }
            if (!strcmp(a, "--quantity")) {
                int k, n = (int)(sizeof quantities / sizeof quantities[0]) - 1;
                for (k = 0; k < n; k++)
                    if (!strcmp(argv[i + 1], quantities[k])) break;
                if (k == n) {
                    fprintf(stderr, "stance muscles: unknown quantity '%s'\n", argv[i + 1]);
                    usage_muscles(stderr);
                    return STANCE_EXIT_USAGE;
                }
                q = k;
            } else {
                if (stance_cli_fraction("stance muscles", a, argv[i + 1], &act))
                    return STANCE_EXIT_USAGE;
            }
            i++;
        } else if (a[0] == '-' && a[1]) {
            fprintf(stderr, "stance muscles: unknown option '%s'\n", a);
            usage_muscles(stderr);
            return STANCE_EXIT_USAGE;
        } else if (npos < 2) {
            pos[npos++] = a;
        } else {
            fprintf(stderr, "stance muscles: too many arguments\n");
            return STANCE_EXIT_USAGE;
        }
    }
    if (npos < 1) {
        fprintf(stderr, "stance muscles: expected MODEL_DIR\n");
        usage_muscles(stderr);
        return STANCE_EXIT_USAGE;
    }
    return run("stance muscles", pos[0], pos[1], q, act, NULL);
}

int stance_cmd_moment_arms(int argc, char **argv)
{
    const char *pos[3] = { NULL, NULL, NULL };
    int npos = 0, i;
    if (stance_cli_help_requested(argc, argv)) {
        usage_arms(stdout);
        return fflush(stdout) ? STANCE_EXIT_INPUT : STANCE_EXIT_OK;
    }
    for (i = 1; i < argc; i++) {
        if (argv[i][0] == '-' && argv[i][1]) {
            fprintf(stderr, "stance moment-arms: unknown option '%s'\n", argv[i]);
            usage_arms(stderr);
            return STANCE_EXIT_USAGE;
        }
        if (npos == 3) {
            fprintf(stderr, "stance moment-arms: too many arguments\n");
            return STANCE_EXIT_USAGE;
        }
        pos[npos++] = argv[i];
    }
    if (npos < 2) {
        fprintf(stderr, "stance moment-arms: expected MODEL_DIR and COORD\n");
        usage_arms(stderr);
        return STANCE_EXIT_USAGE;
    }
    return run("stance moment-arms", pos[0], pos[2], Q_MOMENT_ARM, 0.0, pos[1]);
}
