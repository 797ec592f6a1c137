/* stance plot RUN_DIR — SVG time plots of a run folder of `stance simulate --out`
 * (include/stance/view/plot.h). */
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "cli/cmd.h"
#include "cli/options.h"
#include "stance/base/error.h"
#include "stance/base/file.h"
#include "stance/model/model.h"
#include "stance/view/plot.h"

#define WHO "stance plot"

static void usage(FILE *f)
{
    fprintf(f,
        "usage: stance plot RUN_DIR [-o DIR] [--force]\n\n"
        "Time plots of the run in RUN_DIR (a folder of `stance simulate --out`), one SVG\n"
        "per quantity, every recorded row a point:\n"
        "  com_height.svg      mass center height above the floor (m)\n"
        "  com_sway.svg        mass center sway from its first position, AP and ML (cm)\n"
        "  joints.svg          the rotational joint coordinates outside the pelvis (deg)\n"
        "  activations.svg     activations of the six muscles of the paper's Fig 6\n"
        "  floor.svg           floor displacement, AP and ML (cm)\n"
        "  contact_forces.svg  each foot's floor force, x, y, z (N)\n"
        "  cop.svg             each foot's centre of pressure, AP and ML (cm)\n\n"
        "  -o DIR, --out DIR   where (default RUN_DIR/plots; created if needed, its parent\n"
        "                      must exist)\n"
        "  --force             replace the plots of a folder that holds them already\n\n"
        "Prints one line on stdout: `plots N dir DIR`.\n\n"
        "Examples:\n"
        "  stance simulate --out run && stance plot run\n"
        "  stance plot run -o run_plots --force\n\n"
        "exit status: 0 success, 1 bad input or write error, 2 usage error\n");
}

/* create dir if needed; refuse one holding plots unless force. 0, or -1 after saying why */
static int plot_dir(const char *dir, int force)
{
    char path[4200];
    int k;
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, WHO ": %s: cannot create the folder: %s\n", dir, strerror(errno));
        return -1;
    }
    if (!stance_is_dir(dir)) {
        fprintf(stderr, WHO ": %s: not a folder\n", dir);
        return -1;
    }
    for (k = 0; k < STANCE_VIEW_NPLOT && !force; k++) {
        snprintf(path, sizeof path, "%s/%s", dir, stance_view_plot_file[k]);
        if (stance_is_file(path)) {
            fprintf(stderr, WHO ": %s: the folder already holds plots (%s); give --force to "
                    "replace them\n", dir, stance_view_plot_file[k]);
            return -1;
        }
    }
    return 0;
}

int stance_cmd_plot(int argc, char **argv)
{
    const char *dir = NULL, *out = NULL;
    char path[4096], err[2 * STANCE_ERR_MAX] = "";
    stance_view_run r;
    int i, force = 0, literal = 0, rc;
    if (stance_cli_help_requested(argc, argv)) {
        usage(stdout);
        return fflush(stdout) == EOF || ferror(stdout) ? STANCE_EXIT_INPUT : STANCE_EXIT_OK;
    }
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!literal && !strcmp(a, "--")) { literal = 1; continue; }
        if (!literal && !strcmp(a, "-o")) {
            if (!(out = stance_cli_value(argc, argv, &i, WHO))) return STANCE_EXIT_USAGE;
            continue;
        }
        if (!literal && !strcmp(a, "--force")) { force = 1; continue; }
        if (stance_cli_run_dir_arg(WHO, a, literal, &dir, usage)) return STANCE_EXIT_USAGE;
    }
    if (stance_cli_run_dir_given(WHO, dir, usage)) return STANCE_EXIT_USAGE;
    if (!stance_is_dir(dir)) {
        fprintf(stderr, WHO ": %s: not a folder (expected a run folder of `stance simulate --out`)\n", dir);
        return STANCE_EXIT_INPUT;
    }
    if (!out) {
        if ((size_t)snprintf(path, sizeof path, "%s/plots", dir) >= sizeof path) {
            fprintf(stderr, WHO ": %s: path too long\n", dir);
            return STANCE_EXIT_INPUT;
        }
        out = path;
    }
    if (stance_view_run_load(dir, &r, err, sizeof err)) {
        fprintf(stderr, WHO ": %s\n", err);
        return STANCE_EXIT_INPUT;
    }
    rc = plot_dir(out, force) == 0 && stance_view_plot(&r, out, err, sizeof err) == 0;
    if (!rc && err[0]) fprintf(stderr, WHO ": %s\n", err);
    stance_view_run_free(&r);
    if (!rc) return STANCE_EXIT_INPUT;
    printf("plots %d dir %s\n", STANCE_VIEW_NPLOT, out);
    return fflush(stdout) == EOF || ferror(stdout) ? STANCE_EXIT_INPUT : STANCE_EXIT_OK;
}
