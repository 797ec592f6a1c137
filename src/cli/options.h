/* stance — what the commands' command lines share (private to src/cli): number
 * options with their messages, the world options (--model, --limits, --contact,
 * --posture, --setup FILE) and the world they load, the SIGINT/SIGTERM flag of the
 * commands that can be interrupted, and small helpers. Every message is
 * "WHO: ..." on stderr, WHO the command's prefix ("stance simulate"). */
#ifndef STANCE_CLI_OPTIONS_H
#define STANCE_CLI_OPTIONS_H

#include <signal.h>
#include <stddef.h>
#include <stdio.h>

#include "stance/base/data.h"
#include "stance/sim/world.h"
#include "stance/sim/setup.h"

/* ------------------------------------------------------------ the data folder */

/* The data folder (include/stance/base/data.h) and the shipped defaults in it, found
 * once by main before any command runs (--data DIR, $STANCE_DATA, beside the binary,
 * params/) and read-only afterwards: the second piece of file-scope state of src/cli. */
typedef struct {
    char dir[STANCE_DATA_PATH];         /* the data folder ("params" if it is ./params) */
    int  found;                         /* 0: none found (dir "params")                */
    char why[STANCE_DATA_PATH];         /* where it looked, when none was found        */
    char model[STANCE_DATA_PATH];       /* DIR/model/gait2392_70                       */
    char contact[STANCE_DATA_PATH];     /* DIR/contact                                 */
    char posture[STANCE_DATA_PATH];     /* DIR/posture/quiet_stance.txt                */
    char limits[STANCE_DATA_PATH];      /* DIR/limits/demers2017.txt (an example)      */
    char controller[STANCE_DATA_PATH];  /* DIR/controller/default.txt                  */
    char zero_delay[STANCE_DATA_PATH];  /* DIR/controller/zero-delay-p2d2.txt          */
    char study[STANCE_DATA_PATH];       /* DIR/study                                   */
    char experiment[STANCE_DATA_PATH];  /* DIR/experiment/henry1998.txt                */
} stance_cli_data;

/* find the data folder (given: --data's value or NULL; argv0: the program's); 0, or -1
 * after "stance: --data DIR: why" (or $STANCE_DATA's) on stderr */
int stance_cli_data_init(const char *given, const char *argv0);

/* what stance_cli_data_init found (before it: the working folder's params/) */
const stance_cli_data *stance_cli_data_get(void);

/* after a failed load: "WHO: note: ..." on stderr if no data folder was found */
void stance_cli_data_hint(const char *who);

/* ------------------------------------------------------------ numbers */

/* what a number option accepts beyond a finite number (stance_parse_double) */
#define STANCE_CLI_INF   1      /* +-infinity ("inf", "infinity")                      */
#define STANCE_CLI_RANGE 2      /* out of range: strtod's +-HUGE_VAL or underflowed value */

/* the number s into *v; never NaN. 0, or -1 with *v unchanged (no message) */
int stance_cli_parse(const char *s, int flags, double *v);

/* as stance_cli_parse; on failure "WHO: OPT: expected a number, got 'S'" and -1 */
int stance_cli_number(const char *who, const char *opt, const char *s, int flags, double *v);

/* a number in [0, 1] (out-of-range magnitudes as STANCE_CLI_RANGE); on failure
 * "WHO: OPT: expected a number in [0, 1], got 'S'" and -1 */
int stance_cli_fraction(const char *who, const char *opt, const char *s, double *v);

/* a command's number options: name and where the value goes */
typedef struct {
    const char *name;
    double *dst;
} stance_cli_num;

/* the destination of option a in t[0..n), or NULL */
double *stance_cli_num_find(const stance_cli_num *t, int n, const char *a);

/* the value of option argv[*i]: argv[*i + 1] with *i advanced to it; NULL after
 * "WHO: OPT needs a value" if there is none */
const char *stance_cli_value(int argc, char **argv, int *i, const char *who);

/* The one positional RUN_DIR of a command that reads a run folder (animate, plot): an
 * argument a that is no option it knows. literal: after "--", where a dash is no
 * option. Sets *dir; 0, or STANCE_EXIT_USAGE after saying why (an unknown option, a
 * second folder) and printing usage(stderr). */
int stance_cli_run_dir_arg(const char *who, const char *a, int literal, const char **dir,
                           void (*usage)(FILE *));

/* The folder was given: 0, or STANCE_EXIT_USAGE after saying so and printing usage. */
int stance_cli_run_dir_given(const char *who, const char *dir, void (*usage)(FILE *));

/* 1 if argv[1..argc) holds --help or -h */
int stance_cli_help_requested(int argc, char **argv);

/* ------------------------------------------------------------ the world */

/* the four paths of a world (include/stance/sim/world.h stance_world) from the
 * command line, and --setup FILE (a study's setup.txt, include/stance/sim/setup.h)
 * for those of them not given */
typedef struct {
    const char *model, *limits, *contact, *posture;
    const char *setup_file;
    int with_setup;                    /* the command takes --setup                   */
    int given[STANCE_SETUP_NKEY];      /* given on the command line                   */
    stance_setup setup;                /* what --setup read; the paths may point into it */
} stance_cli_world;

/* the defaults: DATA/model/gait2392_70, no limits file, DATA/contact,
 * DATA/posture/quiet_stance.txt (stance_cli_data_get); with_setup: the command takes
 * --setup */
void stance_cli_world_default(stance_cli_world *w, int with_setup);

/* the slot of option a (--model, --limits, --contact, --posture, and --setup if the
 * command takes it), or NULL */
const char **stance_cli_world_option(stance_cli_world *w, const char *a);

/* the command line set *str (any of the command's string options): if str is one of
 * the world's four slots, mark it given */
void stance_cli_world_mark(stance_cli_world *w, const char **str);

/* --setup FILE, if given: its paths (resolved as include/stance/sim/setup.h says, in
 * the data folder) for the options not given (notes to `notes`, NULL: none). 0, or -1
 * after saying why */
int stance_cli_world_setup(stance_cli_world *w, const char *who, FILE *notes);

/* stance_world_load of the four paths; NULL after "WHO: why" */
stance_world *stance_cli_world_load(const stance_cli_world *w, const char *who);

/* the controller file path for the world's model (heap; free()); NULL after "WHO: why" */
stance_controller *stance_cli_controller_load(const char *path, const stance_world *w,
                                              const char *who);

/* ------------------------------------------------------------ interruption */

/* SIGINT / SIGTERM caught while a long batch runs: the handler stores the signal's
 * number in the flag (with the data folder, the file-scope state of src/cli), which
 * the workers poll (include/stance/search/batch.h); a second signal acts as usual
 * (SA_RESETHAND). */
typedef struct {
    struct sigaction old_int, old_term;
} stance_cli_signals;

/* clear the flag, install the handler (the previous ones into saved); the flag */
const volatile sig_atomic_t *stance_cli_signals_catch(stance_cli_signals *saved);
/* put the previous handlers back */
void stance_cli_signals_restore(const stance_cli_signals *saved);

/* ------------------------------------------------------------ helpers */

/* the name of a file without folder and extension into buf */
void stance_cli_file_stem(const char *path, char *buf, size_t len);

/* a perturbation direction taken modulo 360 into [0, 360), with a note on stderr
 * ("WHO: note: direction 720 deg taken as 0 deg") when that changed it, unless quiet */
double stance_cli_direction(const char *who, double deg, int quiet);

#endif
