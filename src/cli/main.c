/* stance — command-line entry point: dispatches to the commands of cmd.h. */
#include <stdio.h>
#include <string.h>

#include "cli/cmd.h"

typedef struct {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} command;

static const command commands[] = {
    { "import", stance_cmd_import, "convert an OpenSim .osim model into a stance model folder" },
    { "fk",     stance_cmd_fk,     "body positions and orientations along a motion (BodyKinematics pos_global)" },
    { "fd",     stance_cmd_fd,     "accelerations of the free coordinates for given states and forces" },
    { "muscles", stance_cmd_muscles, "muscle lengths, fiber lengths, forces... along a motion (MuscleAnalysis)" },
    { "moment-arms", stance_cmd_moment_arms, "moment arms of every muscle about a coordinate" },
    { "posture", stance_cmd_posture, "find the initial quiet-standing posture (feet flat, weight carried at rest)" },
    { "simulate", stance_cmd_simulate, "one perturbed-stance simulation; summary line, OpenSim .sto files with --out" },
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
    fprintf(f, "\n`stance COMMAND --help` describes a command.\n"
               "exit status: 0 success, 1 bad input, 2 usage error\n");
}

int main(int argc, char **argv)
{
    size_t i;
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        usage(stdout);
        return 0;
    }
    for (i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (!strcmp(argv[1], commands[i].name)) return commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "stance: unknown command '%s'\n", argv[1]);
    usage(stderr);
    return 2;
}
