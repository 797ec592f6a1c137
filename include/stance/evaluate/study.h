/* stance — a study folder in the layout of scripts/merge_study.sh:
 * STUDY/<u_ff name>/<deg>/best.txt (a controller file, `simulate --controller` format,
 * with its groups.txt beside it), deg = 0, 30, ..., 330 written without padding; a
 * <deg>/MIRROR file marks a direction the merge script filled with the controller of
 * its mirror 180° − deg.
 *
 * stance_study_list finds the u_ff folders (sorted by name), stance_study_sort orders
 * them by ||u_ff||² (by muscle type, stance_uff_by_type), stance_study_load loads every
 * controller and derives any direction still missing whose mirror 180° − θ exists
 * (stance_controller_mirror: right and left muscles swapped). */
#ifndef STANCE_EVALUATE_STUDY_H
#define STANCE_EVALUATE_STUDY_H

#include <stddef.h>
#include <stdio.h>

#include "stance/control/controller.h"
#include "stance/evaluate/evaluate.h"
#include "stance/model/model.h"

#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_STUDY_MAX_UFF  64       /* u_ff folders in a study                      */
#define STANCE_STUDY_NAME_LEN 256      /* a u_ff folder name, with its '\0'            */

/* where the controller of a direction comes from */
enum {
    STANCE_STUDY_SRC_NONE = 0,         /* none (no file, nor one for its mirror)        */
    STANCE_STUDY_SRC_FILE,             /* an optimised controller                      */
    STANCE_STUDY_SRC_MERGED_MIRROR,    /* a file scripts/merge_study.sh copied from the
                                          mirror direction (MIRROR marker)              */
    STANCE_STUDY_SRC_MIRROR            /* derived here from the mirror's file           */
};

/* "none", "file", "merged-mirror", "mirror" (runs.csv's source column) */
extern const char *const stance_study_source_name[4];

typedef struct stance_study {
    int    nuff;
    char   name[STANCE_STUDY_MAX_UFF][STANCE_STUDY_NAME_LEN];
    double norm2[STANCE_STUDY_MAX_UFF];           /* ||u_ff||² by type (NaN: unknown)  */
    int    source[STANCE_STUDY_MAX_UFF][STANCE_EVAL_NDIR];       /* STANCE_STUDY_SRC_*  */
    stance_controller *ctl[STANCE_STUDY_MAX_UFF][STANCE_EVAL_NDIR];  /* heap; NULL: none */
} stance_study;

/* DIR/UFF/<30 k>/best.txt into buf */
void stance_study_path(char *buf, size_t len, const char *dir, const char *uff, int k);

/* S starts zeroed (calloc) and ends with stance_study_free.
 *
 * the u_ff folders of study folder dir (sub-folders holding a <deg>/best.txt), sorted
 * by name, into S (nuff and name; nothing else is touched); 0, or -1 with a message */
int stance_study_list(const char *dir, stance_study *S, char *err, size_t errlen);

/* 1 if study folder dir holds at least one controller file */
int stance_study_has_controllers(const char *dir);

/* order S's u_ff by ||u_ff||² of their first controller (ties: name), norm2 set;
 * 0, or -1 with a message */
int stance_study_sort(const char *dir, const stance_model *m, stance_study *S, char *err,
                      size_t errlen);

/* load the controllers of S's u_ff (ctl, source; the norm2 of each u_ff from its first
 * file), the missing directions from their mirrors. A u_ff whose files disagree on
 * u_ff gets a note on note (NULL: none). 0, or -1 with a message (the controllers
 * loaded so far stay, for stance_study_free). */
int stance_study_load(const char *dir, const stance_model *m, stance_study *S, FILE *note,
                      char *err, size_t errlen);

/* free S's controllers (S itself is the caller's) */
void stance_study_free(stance_study *S);

#ifdef __cplusplus
}
#endif

#endif
