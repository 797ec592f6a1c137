/* stance animate RUN_DIR — the animated SVG of a run folder of `stance simulate --out`
 * (include/stance/view/animate.h). */
#include <stdio.h>
#include <string.h>

#include "cli/cmd.h"
#include "cli/options.h"
#include "stance/base/error.h"
#include "stance/base/file.h"
#include "stance/model/model.h"
#include "stance/view/animate.h"

#define WHO "stance animate"

static void usage(FILE *f)
{
    fprintf(f,
        "usage: stance animate RUN_DIR [-o FILE.svg] [--fps N]\n\n"
        "The run in RUN_DIR (a folder of `stance simulate --out`: its tables and world.txt,\n"
        "the model, limits, contact and posture it ran on) as one animated SVG that plays\n"
        "in a browser, no script needed, looping over the run in real time: a sagittal view\n"
        "(seen from the right, forward to the right) and a frontal view (seen from behind)\n"
        "side by side at one scale, each with the segments between the joint centres, the\n"
        "feet's contact meshes in outline, the muscle paths coloured by activation (grey 0,\n"
        "red 1), the moving floor (a grey mark under it shows where it rests), the mass\n"
        "center, its projection on the floor and the floor forces at the centres of\n"
        "pressure (0.4 m per 1000 N).\n\n"
        "  -o FILE, --out FILE  the SVG (default RUN_DIR/animation.svg; replaced if there)\n"
        "  --fps N              frames per second (default %g, at most %g): a 5 s run\n"
        "                       at 25 fps is 126 frames, 1.3 to 1.5 MB\n\n"
        "Prints one line on stdout: `frames N fps N file PATH`.\n\n"
        "Examples:\n"
        "  stance simulate --out run && stance animate run\n"
        "  stance animate run -o run.svg --fps 10\n\n"
        "exit status: 0 success, 1 bad input or write error, 2 usage error\n",
        STANCE_VIEW_FPS, STANCE_VIEW_FPS_MAX);
}

int stance_cmd_animate(int argc, char **argv)
{
    const char *dir = NULL, *out = NULL;
    char path[4096], err[2 * STANCE_ERR_MAX];
    double fps = STANCE_VIEW_FPS;
    int i, nframes = 0, literal = 0;
    if (stance_cli_help_requested(argc, argv)) {
        usage(stdout);
        return fflush(stdout) == EOF || ferror(stdout) ? STANCE_EXIT_INPUT : STANCE_EXIT_OK;
    }
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v;
        if (!literal && !strcmp(a, "--")) { literal = 1; continue; }
        if (!literal && (!strcmp(a, "-o") || !strcmp(a, "--fps"))) {
            if (!(v = stance_cli_value(argc, argv, &i, WHO))) return STANCE_EXIT_USAGE;
            if (a[1] == 'o') out = v;
            else if (stance_cli_number(WHO, a, v, 0, &fps)) return STANCE_EXIT_USAGE;
            continue;
        }
        if (stance_cli_run_dir_arg(WHO, a, literal, &dir, usage)) return STANCE_EXIT_USAGE;
    }
    if (stance_cli_run_dir_given(WHO, dir, usage)) return STANCE_EXIT_USAGE;
    if (!(fps > 0 && fps <= STANCE_VIEW_FPS_MAX)) {
        fprintf(stderr, WHO ": --fps must be in (0, %g]\n", STANCE_VIEW_FPS_MAX);
        return STANCE_EXIT_USAGE;
    }
    if (!out) {
        if ((size_t)snprintf(path, sizeof path, "%s/animation.svg", dir) >= sizeof path) {
            fprintf(stderr, WHO ": %s: path too long\n", dir);
            return STANCE_EXIT_INPUT;
        }
        out = path;
    }
    if (!stance_is_dir(dir)) {
        fprintf(stderr, WHO ": %s: not a folder (expected a run folder of `stance simulate --out`)\n", dir);
        return STANCE_EXIT_INPUT;
    }
    if (stance_view_animate_file(dir, out, fps, &nframes, err, sizeof err)) {
        fprintf(stderr, WHO ": %s\n", err);
        return STANCE_EXIT_INPUT;
    }
    printf("frames %d fps %g file %s\n", nframes, fps, out);
    return fflush(stdout) == EOF || ferror(stdout) ? STANCE_EXIT_INPUT : STANCE_EXIT_OK;
}
