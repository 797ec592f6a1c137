/* stance — the data folder: where the shipped defaults live (the model, postures,
 * controllers, contact meshes, limits, the study: the tree's params/, an installed
 * tree's share/stance/), found wherever the program runs, and the paths one file
 * names inside another.
 *
 * The search (stance_data_find), first match wins:
 *   1. the folder given (the command line's --data DIR; an embedding program's choice);
 *   2. the environment variable STANCE_DATA, when set and not empty;
 *   3. beside the program: BINDIR/../share/stance (an installed tree), then
 *      BINDIR/../params (the source tree's bin/stance), BINDIR the folder of
 *      /proc/self/exe, or of argv0 (through PATH when it has no '/') where that is
 *      unreadable;
 *   4. the folder the library was installed for (STANCE_DATADIR, set by
 *      `make install`; none in the source tree);
 *   5. the working folder's params/.
 * A folder given (1, 2) that is not a data folder is an error, never skipped. A data
 * folder is a folder holding model/. The folder found is named "params" when it is the
 * working folder's params/ (so messages and outputs name it as they always did), else as
 * found (1, 2 as spelled, 3, 4 made absolute).
 *
 * Nothing here keeps state: the caller keeps the folder found and passes it on. */
#ifndef STANCE_BASE_DATA_H
#define STANCE_BASE_DATA_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_DATA_ENV  "STANCE_DATA"  /* the environment variable of step 2          */
#define STANCE_DATA_PATH 4096           /* bytes of a path here, NUL included          */

/* The data folder into out (len bytes; STANCE_DATA_PATH is enough). given: the folder
 * chosen by the caller, or NULL; argv0: the program's argv[0], or NULL. Returns 0; 1 if
 * no data folder was found (out = "params", err says where it looked); -1 with a
 * message if the folder given or $STANCE_DATA is not a data folder. */
int stance_data_find(const char *given, const char *argv0, char *out, size_t len,
                     char *err, size_t errlen);

/* 0 if dir is a data folder (a folder holding model/); -1 with "DIR: why" */
int stance_data_check(const char *dir, char *err, size_t errlen);

/* data/rel into out. 0, or -1 with a message if it does not fit */
int stance_data_join(char *out, size_t len, const char *data, const char *rel,
                     char *err, size_t errlen);

/* A path written inside file `file` (a study's setup.txt) into out:
 * an absolute path as written; "params/REST" the data folder's REST (data/REST; the
 * shipped data is named params/ wherever it is); any other relative path relative to
 * the folder of `file`. 0, or -1 with a message if it does not fit. */
int stance_data_resolve(char *out, size_t len, const char *data, const char *file,
                        const char *rel, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
