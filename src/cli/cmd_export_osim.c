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
#include "stance/model/model.h"

#define WHO "stance export-osim"
#define PATHBUF 4096

static void usage(FILE *f)
{
    fprintf(f,
        "usage: stance export-osim MODEL_DIR -o FILE.osim [--contact DIR] [--no-contact]\n"
        "                          [--no-floor] [--floor-height M] [--force]\n\n"
        "Writes the model folder MODEL_DIR as an OpenSim 4.0 model: bodies, CustomJoints\n"
        "with their PhysicalOffsetFrames and SpatialTransform functions, coordinates\n"
        "(range, default value and speed, locked), Millard2012EquilibriumMuscle /\n"
        "Thelen2003Muscle with their parameters and path points (PathPoint,\n"
        "ConditionalPathPoint, MovingPathPoint) and CoordinateLimitForces. Also:\n"
        "  the floor     a body `platform` on the CustomJoint `ground_platform` with the\n"
        "                translational coordinates platform_x, platform_y, platform_z (the\n"
        "                columns of `stance simulate --out`'s platform.sto), a thin box to\n"
        "                show it and a ContactHalfSpace `floor` on it\n"
        "  the feet      each contact mesh of the contact folder as a ContactMesh whose\n"
        "                file STEM.MESH.obj (Wavefront OBJ, vertices in body coordinates)\n"
        "                is written beside FILE.osim (STEM: FILE without .osim)\n"
        "`stance import` reads the file back to the same model folder, byte for byte\n"
        "(it leaves the floor out: the engine has its own); params/README.md, \"OpenSim\n"
        "export\", says what OpenSim reads and what cannot be carried.\n\n"
        "options:\n"
        "  -o FILE.osim      the model file to write (its folder must exist)\n"
        "  --contact DIR     foot contact folder (default params/contact)\n"
        "  --no-contact      no contact meshes\n"
        "  --no-floor        no floor body (nor its ContactHalfSpace)\n"
        "  --floor-height M  height of the floor at rest (default 0, the posture files'\n"
        "                    floor_height)\n"
        "  --force           replace FILE.osim and the OBJ files if they exist\n"
        "  -h, --help        this help\n\n"
        "Examples:\n"
        "  stance export-osim params/model/gait2392_70 -o gait2392_70.osim\n"
        "      gait2392_70.osim, gait2392_70.foot_r.obj, gait2392_70.foot_l.obj\n"
        "  stance simulate --out run && stance export-osim params/model/gait2392_70 -o run/model.osim\n"
        "      then in OpenSim's GUI: File > Open Model run/model.osim, File > Load Motion\n"
        "      run/states.sto (the coordinates /jointset/JOINT/COORD/value) and\n"
        "      run/platform.sto (the floor's coordinates platform_x/y/z)\n"
        "  stance export-osim params/model/gait2392_70 -o m.osim --no-floor --no-contact --force\n\n"
        "exit status: 0 success, 1 bad input or write error (also: an output exists\n"
        "without --force), 2 usage error\n");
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
    const char *dir = NULL, *out = NULL, *contact_dir = "params/contact";
    int floor = 1, with_contact = 1, force = 0, i, k, rc = STANCE_EXIT_USAGE;
    double floor_height = 0.0;
    char err[STANCE_ERR_MAX], stem[PATHBUF], credits[256], bn[STANCE_NAME_MAX + 64];
    char obj_path[STANCE_CONTACT_MAX_MESH][PATHBUF + STANCE_NAME_MAX + 8];
    const char *obj_name[STANCE_CONTACT_MAX_MESH];
    stance_model *m = NULL;
    stance_contact *c = NULL;
    stance_osim_export_options opt;
    osim_job job;

    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage(stdout);
            return STANCE_EXIT_OK;
        }
        if (!strcmp(a, "-o") || !strcmp(a, "--contact") || !strcmp(a, "--floor-height")) {
            if (!(v = stance_cli_value(argc, argv, &i, WHO))) goto usage_error;
            if (a[1] == 'o') {
                if (out) {
                    fprintf(stderr, WHO ": -o given twice\n");
                    goto usage_error;
                }
                out = v;
            } else if (!strcmp(a, "--contact")) contact_dir = v;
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
    if (stance_is_dir(out)) {
        fprintf(stderr, WHO ": %s: is a folder, expected a file\n", out);
        return rc;
    }
    if (stem_of(out, stem, sizeof stem)) {
        fprintf(stderr, WHO ": %s: path too long\n", out);
        return rc;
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
    /* refuse to replace anything unless asked */
    if (!force) {
        const char *exists = stance_is_file(out) ? out : NULL;
        for (k = 0; !exists && c && k < c->nmesh; k++)
            if (stance_is_file(obj_path[k])) exists = obj_path[k];
        if (exists) {
            fprintf(stderr, WHO ": %s exists; --force replaces it\n", exists);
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
    printf(WHO ": %s: %d bodies, %d coordinates, %d muscles, %d path points, %d limits",
           dir, m->nbody - 1, m->ncoord, m->nmtu, m->npath, m->nlimit);
    if (floor) printf(", the floor");
    if (c) printf(", %d contact mesh%s", c->nmesh, c->nmesh == 1 ? "" : "es");
    printf(" -> %s\n", out);
    rc = STANCE_EXIT_OK;
    goto done;

usage_error:
    fprintf(stderr, "usage: stance export-osim MODEL_DIR -o FILE.osim [options]\n"
                    "       stance export-osim --help\n");
    return STANCE_EXIT_USAGE;
done:
    stance_contact_free(c);
    stance_model_free(m);
    return rc;
}
