/* stance — poses from OpenSim motion files, shared by the commands that walk a motion
 * (fk, muscles, moment-arms). */
#ifndef STANCE_MOTION_H
#define STANCE_MOTION_H

#include "stance/dynamics/dynamics.h"
#include <stdio.h>

#include "stance/io/storage.h"

/* Map each coordinate of m to its column of t (label COORD, or an OpenSim 4 state path
 * ending in /COORD/value); col[c] = -1 for none. Columns of locked coordinates are
 * ignored with one note each on stderr, prefixed by `who` (e.g. "stance fk: FILE").
 * Returns the number of free coordinates that have a column. */
int stance_motion_columns(const stance_model *m, const stance_table *t, int *col,
                          const char *who);

/* Set d->q for row r of t: coordinates with a column take its value (degrees converted
 * if the table says inDegrees=yes), the others their default. d->qd is zeroed. */
void stance_motion_pose(const stance_model *m, const stance_table *t, const int *col,
                        int r, stance_data *d);

/* The table such a command writes: nrow x ncol numbers, label[0] = "time", each label
 * STANCE_MOTION_LABEL bytes of labelbuf */
#define STANCE_MOTION_LABEL (STANCE_NAME_MAX + 32)
typedef struct {
    int nrow, ncol;
    double *data;
    char **label;
    char *labelbuf;
} stance_motion_table;

/* 0, or -1 out of memory (free it either way) */
int stance_motion_table_alloc(stance_motion_table *t, int nrow, int ncol);
void stance_motion_table_free(stance_motion_table *t);
/* as stance_table_write; 0 or -1 */
int stance_motion_table_write(FILE *f, const char *name, int in_degrees,
                              const stance_motion_table *t);

/* The input of a command that walks the rows of a table with a model (`stance fk`,
 * `stance fd`): the model folder, the table file and what they load */
typedef struct {
    const char *model_dir, *file;
    stance_model *m;
    stance_table t;
    stance_data *d;             /* stance_data_init'ed                                   */
} stance_motion_input;

/* The two arguments MODEL_DIR FILE (stance_cli_two_args below), the model, the table and
 * a stance_data. Returns -1 when the command should go on (free in with
 * stance_motion_input_free), else the exit status after saying why (in freed). */
int stance_motion_input_open(int argc, char **argv, const char *who, const char *what,
                             void (*usage)(FILE *), stance_motion_input *in);
void stance_motion_input_free(stance_motion_input *in);

/* The end of such a command: if ok, t written to stdout as the table MODELNAME+suffix
 * ("WHO: writing to stdout: why" if that fails); t and in freed. The exit status. */
int stance_motion_finish(const char *who, const char *suffix, int in_degrees, int ok,
                         stance_motion_table *t, stance_motion_input *in);

/* Arguments of a command that takes exactly two file arguments and no options
 * (`stance fk`, `stance fd`): --help / -h prints usage on stdout, `--` ends options.
 * Returns -1 with pos[0], pos[1] set when the command should go on, else the exit
 * status to return (0 after --help, 2 on a usage error, 1 if stdout fails). `who` is
 * the message prefix ("stance fk"), `what` names the two ("MODEL_DIR and MOTION_FILE"). */
int stance_cli_two_args(int argc, char **argv, const char *who, const char *what,
                        void (*usage)(FILE *), const char *pos[2]);

#endif
