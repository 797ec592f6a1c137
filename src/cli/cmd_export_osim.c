/* stance export-osim — write a model folder as an OpenSim 4.0 model (.osim), with the
 * floor as a body and the foot contact meshes as OBJ files beside it
 * (include/stance/import/osim_export.h). Every file is written atomically; an existing
 * output is replaced only with --force. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cmd.h"
#include "cli/options.h"
#include "stance/base/error.h"
#include "stance/base/file.h"
#include "stance/contact/contact.h"
#include "stance/import/osim_export.h"
#include "stance/io/storage.h"
#include "stance/model/model.h"

#define WHO "stance export-osim"
#define PATHBUF 4096

static void usage(FILE *f)
{
    fprintf(f,
        "usage: stance export-osim MODEL_DIR -o FILE.osim [--contact DIR] [--no-contact]\n"
        "                          [--no-floor] [--floor-height M] [--run DIR] [--force]\n\n"
        "Writes the model folder MODEL_DIR as an OpenSim 4.0 model: bodies, CustomJoints\n"
        "with their PhysicalOffsetFrames and SpatialTransform functions, coordinates\n"
        "(range, default value and speed, locked), Millard2012EquilibriumMuscle /\n"
        "Thelen2003Muscle with their parameters and path points (PathPoint,\n"
        "ConditionalPathPoint, MovingPathPoint) and CoordinateLimitForces. Also:\n"
        "  the floor     a body `platform` on the CustomJoint `ground_platform` with the\n"
        "                translational coordinates platform_x, platform_y, platform_z (the\n"
        "                columns of `stance simulate --out`'s platform.sto), a thin box to\n"
        "                show it and a ContactHalfSpace `floor` on it\n"
        "  the feet      each contact mesh of the contact folder as a ContactMesh and as\n"
        "                its body's display Mesh, both of the file STEM.MESH.obj (Wavefront\n"
        "                OBJ, vertices in body coordinates) written beside FILE.osim\n"
        "                (STEM: FILE without .osim)\n"
        "`stance import` reads the file back to the same model folder, byte for byte\n"
        "(it leaves the floor out: the engine has its own); params/README.md, \"OpenSim\n"
        "export\", says what OpenSim reads and what cannot be carried.\n\n"
        "options:\n"
        "  -o FILE.osim      the model file to write (its folder must exist)\n"
        "  --contact DIR     foot contact folder (default %s)\n"
        "  --no-contact      no contact meshes\n"
        "  --no-floor        no floor body (nor its ContactHalfSpace)\n"
        "  --floor-height M  height of the floor at rest (default 0, the posture files'\n"
        "                    floor_height)\n"
        "  --run DIR         also STEM.states.sto: a run's DIR/states.sto (`stance simulate\n"
        "                    --out DIR` on this model) with the floor's coordinates from\n"
        "                    DIR/platform.sto, /jointset/ground_platform/platform_x/value...\n"
        "                    and /speed, as one motion of the exported model\n"
        "  --force           replace FILE.osim, the OBJ files and STEM.states.sto if they exist\n"
        "  -h, --help        this help\n\n"
        "Examples:\n"
        "  stance export-osim params/model/gait2392_70 -o gait2392_70.osim\n"
        "      gait2392_70.osim, gait2392_70.foot_r.obj, gait2392_70.foot_l.obj\n"
        "  stance simulate --out run && stance export-osim params/model/gait2392_70 -o run/model.osim --run run\n"
        "      then in OpenSim's GUI: File > Open Model run/model.osim, File > Load Motion\n"
        "      run/model.states.sto: the body and the floor move as they did in the run\n"
        "      (run/states.sto alone moves the body, run/platform.sto alone the floor)\n"
        "  stance export-osim params/model/gait2392_70 -o m.osim --no-floor --no-contact --force\n\n"
        "exit status: 0 success, 1 bad input or write error (also: an output exists\n"
        "without --force), 2 usage error\n", stance_cli_data_get()->contact);
}

/* FILE.osim without its extension, into buf */
static int stem_of(const char *path, char *buf, size_t len)
{
    size_t n = strlen(path);
    if (n > 5 && !strcmp(path + n - 5, ".osim")) n -= 5;
    if (n + 1 > len) return -1;
    memcpy(buf, path, n);
    buf[n] = '\0';
    return 0;
}

/* write one file atomically through fn; 0, or -1 after saying why */
typedef int (*write_fn)(void *ctx, FILE *f, char *err, size_t errlen);

static int write_file(const char *path, write_fn fn, void *ctx)
{
    char tmp[PATHBUF + 32], err[STANCE_ERR_MAX];
    FILE *f = stance_atomic_open(path, tmp, sizeof tmp, err, sizeof err);
    if (!f) {
        fprintf(stderr, WHO ": %s\n", err);
        return -1;
    }
    if (fn(ctx, f, err, sizeof err)) {
        fclose(f);
        remove(tmp);
        fprintf(stderr, WHO ": %s: %s\n", path, err);
        return -1;
    }
    if (stance_atomic_commit(f, tmp, path, err, sizeof err)) {
        fprintf(stderr, WHO ": %s\n", err);
        return -1;
    }
    return 0;
}

typedef struct {
    const stance_model *m;
    const stance_osim_export_options *opt;
} osim_job;

static int write_osim(void *ctx, FILE *f, char *err, size_t errlen)
{
    osim_job *j = ctx;
    return stance_osim_export(j->m, j->opt, f, err, errlen);
}

static int write_obj(void *ctx, FILE *f, char *err, size_t errlen)
{
    return stance_osim_export_obj(ctx, f, err, errlen);
}

/* ------------------------------------------------------------ --run */

typedef struct {
    stance_table st, pl;        /* DIR/states.sto, DIR/platform.sto                     */
    char  **label;              /* the merged file's columns                            */
    char   *labelbuf;
    double *data;
    int     ncol;
} run_tables;

static void run_free(run_tables *r)
{
    stance_table_free(&r->st);
    stance_table_free(&r->pl);
    free(r->label);
    free(r->labelbuf);
    free(r->data);
}

/* Read DIR's states.sto and platform.sto and merge them: states.sto's columns, then
 * the floor's coordinate values and speeds. Every /jointset/JOINT/COORD/ column of
 * states.sto must name a coordinate of m on that joint, and the two files must have the
 * same times. 0, or -1 after saying why. */
static int run_merge(const char *dir, const stance_model *m, const char *model_dir, int floor,
                     run_tables *r)
{
    static const char *const xyz = "xyz";
    char path[PATHBUF], err[STANCE_ERR_MAX];
    int pc[6], i, k, row, extra = floor ? 6 : 0;
    memset(r, 0, sizeof *r);
    snprintf(path, sizeof path, "%s/states.sto", dir);
    if (stance_table_read(path, &r->st, err, sizeof err)) {
        fprintf(stderr, WHO ": --run: %s\n", err);
        return -1;
    }
    for (i = 1; i < r->st.ncol; i++) {
        const char *l = r->st.label[i];
        char jc[2 * STANCE_NAME_MAX + 16], *slash;
        int ci = -1;
        if (strncmp(l, "/jointset/", 10)) continue;
        /* /jointset/JOINT/COORD/STATE: JOINT/COORD into jc, split at the slash */
        snprintf(jc, sizeof jc, "%s", l + 10);
        if ((slash = strrchr(jc, '/'))) *slash = '\0';
        if ((slash = strchr(jc, '/'))) {
            *slash = '\0';
            ci = stance_coord_index(m, slash + 1);
            if (ci >= 0 && strcmp(m->jnt_name[m->coord_joint[ci]], jc)) ci = -1;
        }
        if (ci < 0) {
            fprintf(stderr, WHO ": --run: %s: column '%s' is not a coordinate of %s\n", path, l,
                    model_dir);
            return -1;
        }
    }
    if (floor) {
        snprintf(path, sizeof path, "%s/platform.sto", dir);
        if (stance_table_read(path, &r->pl, err, sizeof err)) {
            fprintf(stderr, WHO ": --run: %s\n", err);
            return -1;
        }
        for (k = 0; k < 6; k++) {
            char want[32];
            snprintf(want, sizeof want, k < 3 ? "platform_%c" : "platform_v%c", xyz[k % 3]);
            pc[k] = stance_table_col(&r->pl, want);
            if (pc[k] < 0) {
                fprintf(stderr, WHO ": --run: %s: no column %s\n", path, want);
                return -1;
            }
        }
        if (r->pl.nrow != r->st.nrow) {
            fprintf(stderr, WHO ": --run: %s: %d rows, but states.sto has %d\n", path, r->pl.nrow,
                    r->st.nrow);
            return -1;
        }
        for (row = 0; row < r->st.nrow; row++)
            if (r->pl.data[(size_t)row * (size_t)r->pl.ncol] != r->st.data[(size_t)row * (size_t)r->st.ncol]) {
                fprintf(stderr, WHO ": --run: %s: row %d is at another time than states.sto's\n",
                        path, row + 1);
                return -1;
            }
    }
    r->ncol = r->st.ncol + extra;
    r->label = calloc((size_t)r->ncol, sizeof *r->label);
    r->labelbuf = calloc((size_t)extra + 1, 64);
    r->data = calloc((size_t)r->st.nrow * (size_t)r->ncol + 1, sizeof *r->data);
    if (!r->label || !r->labelbuf || !r->data) {
        fprintf(stderr, WHO ": out of memory\n");
        return -1;
    }
    for (i = 0; i < r->st.ncol; i++) r->label[i] = r->st.label[i];
    for (k = 0; k < extra; k++) {
        r->label[r->st.ncol + k] = r->labelbuf + 64 * k;
        snprintf(r->label[r->st.ncol + k], 64, "/jointset/%s/platform_%c/%s", STANCE_OSIM_FLOOR_JOINT,
                 xyz[k % 3], k < 3 ? "value" : "speed");
    }
    for (row = 0; row < r->st.nrow; row++) {
        double *o = r->data + (size_t)row * (size_t)r->ncol;
        memcpy(o, r->st.data + (size_t)row * (size_t)r->st.ncol, (size_t)r->st.ncol * sizeof *o);
        for (k = 0; k < extra; k++) o[r->st.ncol + k] = r->pl.data[(size_t)row * (size_t)r->pl.ncol + (size_t)pc[k]];
    }
    return 0;
}

static int write_run(void *ctx, FILE *f, char *err, size_t errlen)
{
    run_tables *r = ctx;
    if (stance_table_write(f, "states", 0, r->ncol, (const char *const *)r->label, r->st.nrow, r->data))
        return stance_err_fail(err, errlen, "write failed: %s", strerror(errno ? errno : EIO));
    return 0;
}

/* the last component of a path (for the credits: the output must not depend on
 * where the folder lives) */
static const char *base_name(const char *p, char *buf, size_t len)
{
    size_t n = strlen(p);
    const char *s;
    while (n > 1 && p[n - 1] == '/') n--;
    for (s = p + n; s > p && s[-1] != '/'; s--) {}
    n -= (size_t)(s - p);
    if (n >= len) n = len - 1;
    memcpy(buf, s, n);
    buf[n] = '\0';
    return buf;
}

int stance_cmd_export_osim(int argc, char **argv)
{
    const char *dir = NULL, *out = NULL, *contact_dir = stance_cli_data_get()->contact, *run = NULL;
    int floor = 1, with_contact = 1, force = 0, i, k, rc = STANCE_EXIT_USAGE;
    double floor_height = 0.0;
    char err[STANCE_ERR_MAX], stem[PATHBUF], credits[256], bn[STANCE_NAME_MAX + 64];
    char obj_path[STANCE_CONTACT_MAX_MESH][PATHBUF + STANCE_NAME_MAX + 8], run_path[PATHBUF + 16];
    const char *obj_name[STANCE_CONTACT_MAX_MESH];
    stance_model *m = NULL;
    stance_contact *c = NULL;
    stance_osim_export_options opt;
    osim_job job;
    run_tables rt;

    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage(stdout);
            return STANCE_EXIT_OK;
        }
        if (!strcmp(a, "-o") || !strcmp(a, "--contact") || !strcmp(a, "--floor-height")
            || !strcmp(a, "--run")) {
            if (!(v = stance_cli_value(argc, argv, &i, WHO))) goto usage_error;
            if (a[1] == 'o') {
                if (out) {
                    fprintf(stderr, WHO ": -o given twice\n");
                    goto usage_error;
                }
                out = v;
            } else if (!strcmp(a, "--contact")) contact_dir = v;
            else if (!strcmp(a, "--run")) run = v;
            else if (stance_cli_number(WHO, a, v, 0, &floor_height)) goto usage_error;
        } else if (!strcmp(a, "--no-floor")) floor = 0;
        else if (!strcmp(a, "--no-contact")) with_contact = 0;
        else if (!strcmp(a, "--force")) force = 1;
        else if (a[0] == '-' && a[1] != '\0') {
            fprintf(stderr, WHO ": unknown option '%s'\n", a);
            goto usage_error;
        } else if (dir) {
            fprintf(stderr, WHO ": more than one model folder ('%s', '%s')\n", dir, a);
            goto usage_error;
        } else dir = a;
    }
    if (!dir) {
        fprintf(stderr, WHO ": no model folder given\n");
        goto usage_error;
    }
    if (!out || !*out) {
        fprintf(stderr, WHO ": no output file given (-o FILE.osim)\n");
        goto usage_error;
    }

    rc = STANCE_EXIT_INPUT;
    memset(&rt, 0, sizeof rt);
    if (stance_is_dir(out)) {
        fprintf(stderr, WHO ": %s: is a folder, expected a file\n", out);
        return rc;
    }
    if (stem_of(out, stem, sizeof stem)) {
        fprintf(stderr, WHO ": %s: path too long\n", out);
        return rc;
    }
    {
        /* the folder the files go to must exist */
        char folder[PATHBUF];
        const char *slash = strrchr(out, '/');
        size_t n = slash ? (size_t)(slash - out) : 0;
        if (slash && n == 0) n = 1;                 /* "/x.osim": the root */
        if (slash && n < sizeof folder) {
            memcpy(folder, out, n);
            folder[n] = '\0';
            if (!stance_is_dir(folder)) {
                fprintf(stderr, WHO ": -o %s: the folder %s does not exist\n", out, folder);
                return rc;
            }
        }
    }
    m = stance_model_load(dir, err, sizeof err);
    if (!m) {
        fprintf(stderr, WHO ": %s\n", err);
        return rc;
    }
    if (with_contact && !(c = stance_contact_load(contact_dir, err, sizeof err))) {
        fprintf(stderr, WHO ": %s\n", err);
        goto done;
    }
    for (k = 0; c && k < c->nmesh; k++) {
        const char *s;
        snprintf(obj_path[k], sizeof obj_path[k], "%s.%s.obj", stem, c->mesh[k].name);
        s = strrchr(obj_path[k], '/');
        obj_name[k] = s ? s + 1 : obj_path[k];
    }
    snprintf(run_path, sizeof run_path, "%s.states.sto", stem);
    if (run && run_merge(run, m, dir, floor, &rt)) goto done;
    /* refuse to replace anything unless asked */
    if (!force) {
        const char *exists = stance_is_file(out) ? out : NULL;
        if (!exists && run && stance_is_file(run_path)) exists = run_path;
        for (k = 0; !exists && c && k < c->nmesh; k++)
            if (stance_is_file(obj_path[k])) exists = obj_path[k];
        if (exists) {
            fprintf(stderr, WHO ": %s: the file exists; give --force to replace it\n", exists);
            goto done;
        }
    }

    snprintf(credits, sizeof credits, "Written by stance export-osim from the stance model folder %s.",
             base_name(dir, bn, sizeof bn));
    memset(&opt, 0, sizeof opt);
    opt.floor = floor;
    opt.floor_height = floor_height;
    opt.contact = c;
    opt.mesh_file = c ? obj_name : NULL;
    opt.credits = credits;
    for (k = 0; c && k < c->nmesh; k++)
        if (write_file(obj_path[k], write_obj, &c->mesh[k])) goto done;
    job.m = m;
    job.opt = &opt;
    if (write_file(out, write_osim, &job)) goto done;
    if (run && write_file(run_path, write_run, &rt)) goto done;
    printf(WHO ": %s: %d bodies, %d coordinates, %d muscles, %d path points, %d limits",
           dir, m->nbody - 1, m->ncoord, m->nmtu, m->npath, m->nlimit);
    if (floor) printf(", the floor");
    if (c) printf(", %d contact mesh%s", c->nmesh, c->nmesh == 1 ? "" : "es");
    printf(" -> %s", out);
    if (run) printf(", %s (%d rows)", run_path, rt.st.nrow);
    printf("\n");
    rc = STANCE_EXIT_OK;
    goto done;

usage_error:
    fprintf(stderr, "usage: stance export-osim MODEL_DIR -o FILE.osim [options]\n"
                    "       stance export-osim --help\n");
    return STANCE_EXIT_USAGE;
done:
    run_free(&rt);
    stance_contact_free(c);
    stance_model_free(m);
    return rc;
}
