/* stance — an experiment file: the experimental response vectors of the six muscles
 * over the 12 directions, which the similarity of Table 1 and Fig 6B compares with
 * (format: params/experiment/README.md). Lines: `source TEXT` (optional), one
 * `directions D1 ... D12` line (0, 30, ..., 330 in any order), then per muscle
 * `ABBR V1 ... V12` (ESP RFM TFL TIB SOL MGS) in the directions' order; `#` starts a
 * comment. Every muscle vector needs a value > 0 (it is normalised by its maximum). */
#ifndef STANCE_EVALUATE_EXPERIMENT_H
#define STANCE_EVALUATE_EXPERIMENT_H

#include <stddef.h>

#include "stance/evaluate/evaluate.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct stance_experiment {
    int    have[STANCE_EVAL_NMUSCLE];
    double v[STANCE_EVAL_NMUSCLE][STANCE_EVAL_NDIR];   /* raw values, direction order
                                                          0, 30, ..., 330            */
    char   source[512];                                /* the `source` line, or ""   */
} stance_experiment;

/* read an experiment file into e; 0, or -1 with a "PATH:LINE: " message */
int stance_experiment_load(const char *path, stance_experiment *e, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
