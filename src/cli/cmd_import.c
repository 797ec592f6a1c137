/* stance import — convert an OpenSim .osim model into a stance model folder. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cmd.h"
#include "cli/options.h"
#include "stance/base/file.h"
#include "stance/model/model.h"
#include "stance/import/osim.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: stance import MODEL.osim -o DIR [--lock COORD,...] [--keep-muscles NAME,...] [--force]\n"
            "                    [--name NAME] [--rigid-tendons RATIO] [--skip-forces]\n"
            "\n"
            "Converts an OpenSim 4.0 or 3.x model (CustomJoint, PinJoint, UniversalJoint;\n"
            "Millard2012EquilibriumMuscle / Thelen2003Muscle; WrapCylinder, WrapSphere;\n"
            "CoordinateCouplerConstraint) into a stance model folder (model.txt bodies.txt\n"
            "joints.txt functions.txt wraps.txt muscles.txt, params/README.md).\n"
            "What is read, ignored or refused: params/README.md, \"OpenSim import rules\".\n"
            "\n"
            "options:\n"
            "  -o DIR                   output folder (created if needed); one that holds a model\n"
            "                           (model.txt) is refused\n"
            "  --force                  replace the model files of such a folder\n"
            "  --lock COORD,...         lock these coordinates at their default value\n"
            "  --keep-muscles NAME,...  keep only these muscles, in this order (default: all, file order)\n"
            "  --name NAME              the model's name (default: the file's; OpenSim allows any text,\n"
            "                           a stance name is letters, digits and _ . -)\n"
            "  --rigid-tendons RATIO    give a rigid tendon to every muscle whose tendon slack length is\n"
            "                           shorter than RATIO optimal fiber lengths (default: none; tendons\n"
            "                           are compliant unless the file says ignore_tendon_compliance\n"
            "                           true, as in OpenSim; params/model/gait2392_70_rigid22 is\n"
            "                           gait2392_70 with --rigid-tendons 1)\n"
            "  --skip-forces            drop every force the import does not read (PathSpring,\n"
            "                           PointToPointSpring, ...; muscles aside) with a note, instead\n"
            "                           of refusing the file (BushingForce and\n"
            "                           ExpressionBasedBushingForce are read: bushings.txt)\n"
            "  -h, --help               this help\n"
            "\n"
            "Options may be repeated (lists add up).\n\n"
            "Skipped with a note on stderr (FILE:LINE: the element): every controller of the\n"
            "ControllerSet (stance's controller drives the muscles); ElasticFoundationForce,\n"
            "HuntCrossleyForce, SmoothSphereHalfSpaceForce and the ContactGeometrySet (stance's foot\n"
            "contact comes from a contact folder, params/contact, --contact). Noted, kept: an inertia\n"
            "whose principal moments violate the triangle inequality (OpenSim keeps it); spaces in\n"
            "the model's name become _.\n\n"
            "Examples:\n"
            "  stance import gait2392_millard2012muscle.osim -o mymodel\n"
            "  stance import gait2392_millard2012muscle.osim -o mymodel --lock mtp_angle_r,mtp_angle_l --force\n\n"
            "exit status: 0 success, 1 bad input, 2 usage error\n");
}

/* a note of the import on stderr */
static void note(void *arg, const char *msg)
{
    (void)arg;
    fprintf(stderr, "stance import: note: %s\n", msg);
}

/* split a comma list into list (appending); items point into the string s (modified) */
static int add_list(char *s, char ***list, int *n, const char *opt)
{
    char *p = s;
    for (;;) {
        char *comma = strchr(p, ',');
        char **nl;
        if (comma) *comma = '\0';
        if (!*p) {
            fprintf(stderr, "stance import: %s: empty name in the list\n", opt);
            return -1;
        }
        nl = realloc(*list, (size_t)(*n + 1) * sizeof *nl);
        if (!nl) {
            fprintf(stderr, "stance import: out of memory\n");
            return -1;
        }
        *list = nl;
        nl[(*n)++] = p;
        if (!comma) return 0;
        p = comma + 1;
    }
}

int stance_cmd_import(int argc, char **argv)
{
    const char *in = NULL, *out = NULL, *name = NULL;
    char **lock = NULL, **keep = NULL, **copies = NULL;
    int nlock = 0, nkeep = 0, ncopies = 0, i, rc = STANCE_EXIT_USAGE, force = 0, skip_forces = 0;
    stance_osim_options opt;
    double ratio = 0.0;
    stance_model *m = NULL;
    char err[STANCE_ERR_MAX], source[1024];

    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *val = NULL;
        int is_lock = 0, is_keep = 0;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage(stdout);
            rc = STANCE_EXIT_OK;
            goto done;
        }
        if (!strcmp(a, "--rigid-tendons") || !strncmp(a, "--rigid-tendons=", 16)) {
            const char *v = a[15] == '=' ? a + 16 : NULL;
            if (!v) {
                if (i + 1 >= argc) {
                    fprintf(stderr, "stance import: %s needs a value\n", a);
                    goto usage_error;
                }
                v = argv[++i];
            }
            if (stance_cli_parse(v, 0, &ratio) || !(ratio >= 0.0)) {
                fprintf(stderr, "stance import: --rigid-tendons: expected a number >= 0, got '%s'\n", v);
                goto usage_error;
            }
            continue;
        }
        if (!strcmp(a, "--force")) {
            force = 1;
            continue;
        }
        if (!strcmp(a, "--skip-forces")) {
            skip_forces = 1;
            continue;
        }
        if (!strcmp(a, "-o") || !strcmp(a, "--lock") || !strcmp(a, "--keep-muscles") || !strcmp(a, "--name")) {
            if (i + 1 >= argc) {
                fprintf(stderr, "stance import: %s needs a value\n", a);
                goto usage_error;
            }
            val = argv[++i];
        } else if (!strncmp(a, "--lock=", 7)) {
            val = a + 7;
            a = "--lock";
        } else if (!strncmp(a, "--name=", 7)) {
            val = a + 7;
            a = "--name";
        } else if (!strncmp(a, "--keep-muscles=", 15)) {
            val = a + 15;
            a = "--keep-muscles";
        } else if (a[0] == '-' && a[1] != '\0') {
            fprintf(stderr, "stance import: unknown option '%s'\n", a);
            goto usage_error;
        } else {
            if (in) {
                fprintf(stderr, "stance import: more than one model file ('%s', '%s')\n", in, a);
                goto usage_error;
            }
            in = a;
            continue;
        }
        is_lock = !strcmp(a, "--lock");
        is_keep = !strcmp(a, "--keep-muscles");
        if (!strcmp(a, "--name")) {
            if (name) {
                fprintf(stderr, "stance import: --name given twice\n");
                goto usage_error;
            }
            if (!*val) {
                fprintf(stderr, "stance import: --name needs a value\n");
                goto usage_error;
            }
            name = val;
            continue;
        }
        if (!is_lock && !is_keep) {
            if (out) {
                fprintf(stderr, "stance import: -o given twice\n");
                goto usage_error;
            }
            out = val;
            continue;
        }
        {
            char **nc = realloc(copies, (size_t)(ncopies + 1) * sizeof *nc);
            char *copy;
            if (!nc) goto oom;
            copies = nc;
            copy = malloc(strlen(val) + 1);
            if (!copy) goto oom;
            strcpy(copy, val);
            copies[ncopies++] = copy;
            if (add_list(copy, is_lock ? &lock : &keep, is_lock ? &nlock : &nkeep, a)) goto usage_error;
        }
    }
    if (!in) {
        fprintf(stderr, "stance import: no model file given\n");
        goto usage_error;
    }
    if (!out || !*out) {
        fprintf(stderr, "stance import: no output folder given (-o DIR)\n");
        goto usage_error;
    }

    if (!force) {
        char path[4200];
        snprintf(path, sizeof path, "%s/model.txt", out);
        if (stance_is_file(path)) {
            fprintf(stderr, "stance import: -o %s: the folder already holds a model (model.txt); "
                    "give --force to replace it\n", out);
            rc = STANCE_EXIT_INPUT;
            goto done;
        }
    }
    opt.lock = (const char *const *)lock;
    opt.nlock = nlock;
    opt.keep_muscles = (const char *const *)keep;
    opt.nkeep = nkeep;
    opt.rigid_tendon_ratio = ratio;
    opt.name = name;
    opt.skip_forces = skip_forces;
    opt.note = note;
    opt.note_arg = NULL;
    m = calloc(1, sizeof *m);
    if (!m) goto oom;
    rc = STANCE_EXIT_INPUT;
    if (stance_osim_import(in, &opt, m, err, sizeof err)) {
        fprintf(stderr, "stance import: %s\n", err);
        goto done;
    }
    if (stance_osim_source_line(in, &opt, source, sizeof source)) {
        fprintf(stderr, "stance import: %s: file name too long\n", in);
        goto done;
    }
    if (stance_model_write(m, out, source, err, sizeof err)) {
        fprintf(stderr, "stance import: %s\n", err);
        goto done;
    }
    printf("stance import: %s: %d bodies, %d coordinates (%d free), %d muscles, %d coordinate "
           "limits -> %s\n", in, m->nbody - 1, m->ncoord, m->nq, m->nmtu, m->nlimit, out);
    rc = STANCE_EXIT_OK;
    goto done;

oom:
    fprintf(stderr, "stance import: out of memory\n");
    rc = STANCE_EXIT_INPUT;
    goto done;
usage_error:
    fprintf(stderr, "usage: stance import MODEL.osim -o DIR [--lock COORD,...] [--keep-muscles NAME,...] [--force]\n"
                    "                    [--name NAME] [--rigid-tendons RATIO] [--skip-forces]\n"
                    "       stance import --help\n");
    rc = STANCE_EXIT_USAGE;
done:
    for (i = 0; i < ncopies; i++) free(copies[i]);
    free(copies);
    free(lock);
    free(keep);
    free(m);
    return rc;
}
