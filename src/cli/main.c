/* stance — command-line entry point: dispatches to the commands of cmd.h. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cmd.h"
#include "cli/options.h"
#include "stance/base/version.h"

typedef struct {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} command;

/* the commands whose output option is spelled -o; the others spell it --out */
static const char *const short_out[] = { "import", "export-osim", "posture", "uff-static",
                                          "animate", "plot" };

static const command commands[] = {
    { "import", stance_cmd_import, "convert an OpenSim .osim model into a stance model folder" },
    { "export-osim", stance_cmd_export_osim, "write a model folder as an OpenSim 4.0 .osim model (floor, foot meshes)" },
    { "fk",     stance_cmd_fk,     "body positions and orientations along a motion (BodyKinematics pos_global)" },
    { "fd",     stance_cmd_fd,     "accelerations of the free coordinates for given states and forces" },
    { "muscles", stance_cmd_muscles, "muscle lengths, fiber lengths, forces... along a motion (MuscleAnalysis)" },
    { "moment-arms", stance_cmd_moment_arms, "moment arms of every muscle about a coordinate" },
    { "posture", stance_cmd_posture, "find the initial quiet-standing posture (feet flat, weight carried at rest)" },
    { "simulate", stance_cmd_simulate, "one perturbed-stance simulation; summary line, OpenSim .sto files with --out" },
    { "animate", stance_cmd_animate, "an animated SVG of a simulate --out run: sagittal and frontal views" },
    { "plot", stance_cmd_plot, "SVG time plots of a simulate --out run: mass center, joints, muscles, floor" },
    { "optimize", stance_cmd_optimize, "CMA-ES over the 22 PD gains for one u_ff and direction (parallel, resumable)" },
    { "uff-candidates", stance_cmd_uff_candidates, "u_ff candidates from zero-delay runs on a (P, D) grid (Eq 7)" },
    { "uff-static", stance_cmd_uff_static, "u_ff that holds the posture at rest (static optimisation)" },
    { "stability", stance_cmd_stability, "growth rate of quiet stance under the delayed loop (linear stability)" },
    { "evaluate", stance_cmd_evaluate, "the paper's measures, Tables 1-2 and Figs 3B, 5, 6 (SVG) from a study folder" },
    { "reproduce", stance_cmd_reproduce, "evaluate params/study/ and print the tables beside the paper's" },
    { "cmaes-bench", stance_cmd_cmaes_bench, "run the built-in CMA-ES on a test function (sphere, ellipsoid, rosenbrock)" },
};

static void usage(FILE *f)
{
    size_t i;
    fprintf(f, "usage: stance COMMAND [OPTIONS] [ARGS]\n\n"
               "Simulates a musculoskeletal model standing on a moving floor.\n\n"
               "commands:\n");
    for (i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(f, "  %-15s %s\n", commands[i].name, commands[i].summary);
    fprintf(f, "\n`stance COMMAND --help` or `stance help COMMAND` describes a command;\n"
               "`stance --version` prints the version. Options take `--opt value` or\n"
               "`--opt=value`; `-o` and `--out` name the output of every command that has one.\n"
               "--data DIR (any command, before or after its name): the data folder, where the\n"
               "defaults (model, contact, postures, controllers, limits, study) are; else\n"
               "$" STANCE_DATA_ENV ", else beside the binary (../share/stance, ../params), else\n"
               "./params. Here and now: %s\n"
               "exit status: 0 success, 1 bad input, 2 usage error\n", stance_cli_data_get()->dir);
}

static const command *find_command(const char *name)
{
    size_t i;
    for (i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (!strcmp(name, commands[i].name)) return &commands[i];
    return NULL;
}

/* The command line as the command reads it, in nargv (argc + number of `=` splits
 * entries): every `--opt=value` before a bare `--` becomes `--opt` `value`, and the
 * output option takes the command's own spelling (-o or --out). Returns the count. */
static int normalize(const char *cmd, int argc, char **argv, char **nargv, char *buf)
{
    int i, n = 0, is_short = 0, literal = 0;
    size_t k;
    for (k = 0; k < sizeof short_out / sizeof short_out[0]; k++)
        if (!strcmp(cmd, short_out[k])) is_short = 1;
    for (i = 0; i < argc; i++) {
        char *a = argv[i], *eq;
        if (i == 0 || literal) { nargv[n++] = a; continue; }
        if (!strcmp(a, "--")) { literal = 1; nargv[n++] = a; continue; }
        eq = strchr(a, '=');
        if (a[0] == '-' && a[1] == '-' && a[2] && a[2] != '=' && eq) {
            size_t len = (size_t)(eq - a);
            memcpy(buf, a, len);
            buf[len] = '\0';
            nargv[n++] = buf;
            buf += len + 1;
            a = eq + 1;
            nargv[n++] = a;
            if (!strcmp(nargv[n - 2], "--out") || !strcmp(nargv[n - 2], "-o"))
                nargv[n - 2] = is_short ? "-o" : "--out";
            continue;
        }
        if (!strcmp(a, "--out") || !strcmp(a, "-o")) a = is_short ? "-o" : "--out";
        nargv[n++] = a;
    }
    nargv[n] = NULL;
    return n;
}

/* --data DIR and --data=DIR (before a bare `--`) out of argv, in place: the folder
 * into *data (the last one given; NULL if none). Returns the new argc, or -1 after
 * saying that --data has no value. */
static int take_data(int argc, char **argv, const char **data)
{
    int i, n = 1;
    *data = NULL;
    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--")) {
            while (i < argc) argv[n++] = argv[i++];
            break;
        }
        if (!strncmp(argv[i], "--data=", 7)) { *data = argv[i] + 7; continue; }
        if (!strcmp(argv[i], "--data")) {
            if (i + 1 >= argc) {
                fprintf(stderr, "stance: --data needs a value\n");
                return -1;
            }
            *data = argv[++i];
            continue;
        }
        argv[n++] = argv[i];
    }
    argv[n] = NULL;
    return n;
}

int main(int argc, char **argv)
{
    const command *c;
    const char *data;
    char **nargv, *buf;
    size_t total = 0;
    int i, n, rc;
    argc = take_data(argc, argv, &data);
    if (argc < 0) return 2;
    if (stance_cli_data_init(data, argv[0])) return 1;
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (!strcmp(argv[1], "--version") || !strcmp(argv[1], "version")) {
        printf("stance %s\n", STANCE_VERSION);
        return 0;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        if (!strcmp(argv[1], "help") && argc > 2) {
            static char help_opt[] = "--help";
            char *hargv[3];
            c = find_command(argv[2]);
            if (!c) {
                fprintf(stderr, "stance help: unknown command '%s'\n", argv[2]);
                usage(stderr);
                return 2;
            }
            hargv[0] = argv[2];
            hargv[1] = help_opt;
            hargv[2] = NULL;
            return c->run(2, hargv);
        }
        usage(stdout);
        return 0;
    }
    c = find_command(argv[1]);
    if (!c) {
        fprintf(stderr, "stance: unknown command '%s'\n", argv[1]);
        usage(stderr);
        return 2;
    }
    for (i = 1; i < argc; i++) total += strlen(argv[i]) + 1;
    nargv = malloc((size_t)(2 * argc) * sizeof *nargv);
    buf = malloc(total + 1);
    if (!nargv || !buf) {
        fprintf(stderr, "stance: out of memory\n");
        free(nargv);
        free(buf);
        return 1;
    }
    n = normalize(argv[1], argc - 1, argv + 1, nargv, buf);
    rc = c->run(n, nargv);
    free(nargv);
    free(buf);
    return rc;
}
