/* stance — a study's setup file: the model, coordinate limits, contact and posture its
 * controllers were optimised under, so that `stance evaluate` and `stance reproduce`
 * re-simulate them on the same world without the user retyping the options.
 *
 * Format (params/README.md, "Study setup"): '#' comments; one line per key, each key at
 * most once, one value each:
 *     model   DIR     the model folder         (default params/model/gait2392_70)
 *     limits  FILE    coordinate limits replacing the model folder's (default: the
 *                     model folder's own)
 *     contact DIR     the contact folder       (default params/contact)
 *     posture FILE    the initial posture      (default params/posture/quiet_stance.txt)
 * and how its runs were integrated (a study's stances are needles: another method or
 * tolerance changes them, so a study names the ones it was optimised with):
 *     method  NAME    dopri5, ros34pw2 or merson (the error-controlled methods)
 *     rtol    X       relative tolerance, > 0
 *     atol    X       absolute tolerance, > 0
 * A path is resolved against the file (stance_setup_resolve, stance_data_resolve of
 * stance/base/data.h): "params/REST" names REST in the data folder (the shipped data,
 * wherever it is installed), any other relative path is relative to the setup file's
 * own folder, an absolute path is taken as written. So a setup file naming the shipped
 * data works from any folder and when copied into another study. A key that is absent
 * keeps the default. */
#ifndef STANCE_SETUP_H
#define STANCE_SETUP_H

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_SETUP_PATH 1024   /* longest path a setup line may hold, NUL included */

enum { STANCE_SETUP_MODEL, STANCE_SETUP_LIMITS, STANCE_SETUP_CONTACT, STANCE_SETUP_POSTURE,
       STANCE_SETUP_NKEY };

typedef struct {
    int  has[STANCE_SETUP_NKEY];                     /* the key was given          */
    int  line[STANCE_SETUP_NKEY];                    /* where (for messages)       */
    char path[STANCE_SETUP_NKEY][STANCE_SETUP_PATH]; /* its value                  */
    /* the integration: method (STANCE_INT_*), rtol, atol, each with has_ and line_ */
    int    has_method, has_rtol, has_atol;
    int    line_method, line_rtol, line_atol;
    int    method;
    double rtol, atol;
} stance_setup;

/* The integration settings the setup names into *method, *rtol, *atol, each only if the
 * setup has it and the command line did not give it (given_*: nonzero if given). A note
 * naming both goes to f (NULL: none) where a given one differs from the setup's. */
void stance_setup_integration(const stance_setup *s, int *method, double *rtol, double *atol,
                              int given_method, int given_rtol, int given_atol,
                              const char *path, const char *who, FILE *f);

/* The key's name in the file ("model", "limits", "contact", "posture"). */
const char *stance_setup_key(int key);

/* Read a setup file into s. Returns 0; 1 if the file does not exist (s all absent);
 * -1 with "PATH:LINE: what was expected" in err. */
int stance_setup_read(const char *path, stance_setup *s, char *err, size_t errlen);

/* Resolve the paths s read from setup file `path` in place (data: the data folder).
 * Returns 0, or -1 with "PATH:LINE: KEY: path too long" in err. */
int stance_setup_resolve(stance_setup *s, const char *path, const char *data,
                         char *err, size_t errlen);

/* Put the setup's paths into the option slots (slot[key] points at the command's option
 * string) whose option was not given on the command line (given[key] == 0). A given
 * option wins; where it differs from the setup's, a note naming both goes to f (NULL:
 * no notes), prefixed with who, e.g. "stance simulate: note: --posture X replaces Y of
 * PATH". The slots then point into s, which must outlive them. */
void stance_setup_apply(const stance_setup *s, const char **slot[STANCE_SETUP_NKEY],
                        const int given[STANCE_SETUP_NKEY], const char *path, const char *who,
                        FILE *f);

/* A command line set the option str points at: if it is one of the slots, mark that key
 * given (for stance_setup_apply). */
void stance_setup_mark_given(const char **const slot[STANCE_SETUP_NKEY],
                             int given[STANCE_SETUP_NKEY], const char **str);

/* --setup FILE of a command: read FILE (it must exist), resolve its paths (data: the
 * data folder) and apply them as above. Returns 0, or -1 after printing "WHO: what is
 * wrong" to stderr. */
int stance_setup_option(const char *file, const char *data, stance_setup *s,
                        const char **slot[STANCE_SETUP_NKEY], const int given[STANCE_SETUP_NKEY],
                        const char *who, FILE *notes);

#ifdef __cplusplus
}
#endif

#endif
