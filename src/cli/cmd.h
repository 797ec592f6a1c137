/* stance CLI commands. Each command is `int cmd_NAME(int argc, char **argv)` with
 * argv[0] = the command name; it returns the process exit status:
 *   0 success, 1 bad input (a file that does not parse, a model error...), 2 usage
 * (unknown option, missing argument). Every command answers --help with its usage on
 * stdout and status 0. Errors go to stderr as "stance COMMAND: message". */
#ifndef STANCE_CMD_H
#define STANCE_CMD_H

#define STANCE_EXIT_OK    0
#define STANCE_EXIT_INPUT 1
#define STANCE_EXIT_USAGE 2

int stance_cmd_import(int argc, char **argv);   /* src/cli/cmd_import.c */
int stance_cmd_export_osim(int argc, char **argv); /* src/cli/cmd_export_osim.c */
int stance_cmd_fk(int argc, char **argv);       /* src/cli/cmd_fk.c */
int stance_cmd_fd(int argc, char **argv);       /* src/cli/cmd_fd.c */
int stance_cmd_muscles(int argc, char **argv);  /* src/cli/cmd_muscles.c */
int stance_cmd_moment_arms(int argc, char **argv); /* src/cli/cmd_muscles.c */
int stance_cmd_posture(int argc, char **argv);  /* src/cli/cmd_posture.c */
int stance_cmd_simulate(int argc, char **argv); /* src/cli/cmd_simulate.c */
int stance_cmd_optimize(int argc, char **argv); /* src/cli/cmd_optimize.c */
int stance_cmd_uff_candidates(int argc, char **argv); /* src/cli/cmd_uff_candidates.c */
int stance_cmd_uff_static(int argc, char **argv); /* src/cli/cmd_uff_static.c */
int stance_cmd_stability(int argc, char **argv); /* src/cli/cmd_stability.c */
int stance_cmd_evaluate(int argc, char **argv); /* src/cli/cmd_evaluate.c */
int stance_cmd_reproduce(int argc, char **argv); /* src/cli/cmd_evaluate.c */
int stance_cmd_animate(int argc, char **argv);  /* src/cli/cmd_animate.c */
int stance_cmd_plot(int argc, char **argv);     /* src/cli/cmd_plot.c */
int stance_cmd_cmaes_bench(int argc, char **argv); /* src/cli/cmd_cmaes_bench.c */

#endif
