/* stance — the measures of a study (Kaminishi et al. 2019) from its finished runs
 * (include/stance/evaluate/study_runs.h): Eq 13 per u_ff, direction and muscle; the
 * radar vectors (Eq 14), similarities (Eqs 15-16) and directions of maximal and
 * resultant response (Fig 6); Table 1 against the random baseline (Eq 17); Table 2,
 * the passive ankle fit (Eqs 18-19) of each u_ff's 270° run; the Fig 5 gains; and the
 * outcome of every run and its robustness variants. The tables and figures
 * (include/stance/evaluate/tables.h, figures.h) are written from it. */
#ifndef STANCE_EVALUATE_RESULTS_H
#define STANCE_EVALUATE_RESULTS_H

#include <stddef.h>

#include "stance/evaluate/evaluate.h"
#include "stance/evaluate/experiment.h"
#include "stance/evaluate/study.h"
#include "stance/evaluate/study_runs.h"

#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_RES_MAX_UFF STANCE_STUDY_MAX_UFF
#define STANCE_RES_NGAIN   (2 * STANCE_NGROUP)   /* kp then kd                         */
#define STANCE_RES_NFIG5   7                     /* directions 270 ... 90 of Fig 5     */

/* the direction indices of Fig 5: 270 300 330 0 30 60 90 */
extern const int stance_res_fig5_dir[STANCE_RES_NFIG5];

typedef struct stance_eval_results {
    stance_study S;                        /* the study (its u_ff, in order)           */
    int have_exp;
    stance_experiment ex;                  /* if have_exp                              */
    double ia[STANCE_RES_MAX_UFF][STANCE_EVAL_NDIR][STANCE_EVAL_NMUSCLE];
    double base[STANCE_RES_MAX_UFF][STANCE_EVAL_NDIR][STANCE_EVAL_NMUSCLE];
    double radar[STANCE_RES_MAX_UFF][STANCE_EVAL_NMUSCLE][STANCE_EVAL_NDIR]; /* NaN: no
                                              complete vector                          */
    double exp_radar[STANCE_EVAL_NMUSCLE][STANCE_EVAL_NDIR];  /* NaN row: none          */
    double simil[STANCE_RES_MAX_UFF][STANCE_EVAL_NMUSCLE];
    int    maxdir[STANCE_RES_MAX_UFF][STANCE_EVAL_NMUSCLE];   /* degrees, -1 none       */
    double resdir[STANCE_RES_MAX_UFF][STANCE_EVAL_NMUSCLE];
    int    half[STANCE_RES_MAX_UFF][STANCE_EVAL_NMUSCLE];
    double t1_sim[STANCE_EVAL_NMUSCLE], t1_rmean[STANCE_EVAL_NMUSCLE];
    double t1_rsd[STANCE_EVAL_NMUSCLE], t1_cdf[STANCE_EVAL_NMUSCLE];
    int    t1_n[STANCE_EVAL_NMUSCLE];
    /* Table 2: per u_ff, side (0 right, 1 left): K B I C (per rad), rms, n */
    double kbic[STANCE_RES_MAX_UFF][2][4], rms[STANCE_RES_MAX_UFF][2];
    int    nfit[STANCE_RES_MAX_UFF], fit_ok[STANCE_RES_MAX_UFF][2];
    double mass[STANCE_RES_MAX_UFF], h[STANCE_RES_MAX_UFF], rel[STANCE_RES_MAX_UFF];
    /* Fig 5 */
    double f5_mean[STANCE_RES_NGAIN][STANCE_RES_NFIG5], f5_sd[STANCE_RES_NGAIN][STANCE_RES_NFIG5];
    int    f5_n[STANCE_RES_NFIG5];
    /* runs */
    int    src[STANCE_RES_MAX_UFF][STANCE_EVAL_NDIR], ran[STANCE_RES_MAX_UFF][STANCE_EVAL_NDIR];
    int    stood[STANCE_RES_MAX_UFF][STANCE_EVAL_NDIR], blowup[STANCE_RES_MAX_UFF][STANCE_EVAL_NDIR];
    double t_fall[STANCE_RES_MAX_UFF][STANCE_EVAL_NDIR], t_end[STANCE_RES_MAX_UFF][STANCE_EVAL_NDIR];
    double jval[STANCE_RES_MAX_UFF][STANCE_EVAL_NDIR];
    int    robustness;                     /* the robustness columns below exist        */
    int    rob_ran[STANCE_RES_MAX_UFF][STANCE_EVAL_NDIR];
    int    rob_stood[STANCE_RES_MAX_UFF][STANCE_EVAL_NDIR][STANCE_NROB];
    double rob_t_fall[STANCE_RES_MAX_UFF][STANCE_EVAL_NDIR][STANCE_NROB];
    double gains[STANCE_RES_MAX_UFF][STANCE_EVAL_NDIR][STANCE_RES_NGAIN];  /* NaN: no
                                              controller                               */
} stance_eval_results;

/* the measures of R->S's runs E (finished) into R (S, have_exp and ex set by the
 * caller); -1 out of memory */
int stance_eval_results_compute(stance_eval_results *R, const stance_study_runs *E);

/* the run stood, and stood again at +1 deg and with half the tolerances (robustness) */
int stance_eval_results_robust(const stance_eval_results *R, int u, int k);

/* the run stood, but the same controller fell in variant v (robustness) */
int stance_eval_results_fell_in(const stance_eval_results *R, int u, int k, int v);

/* the run stood, but fell with its gains STANCE_ROB_GAIN_STEP up or down */
int stance_eval_results_fell_gains(const stance_eval_results *R, int u, int k);

/* the row label of u_ff u: "name (|u_ff|^2 = x)" */
void stance_eval_results_label(const stance_eval_results *R, int u, char *buf, size_t len);

/* the labels of all u_ff, pointed to by rows (malloc'd storage, which the caller
 * frees; NULL if out of memory) */
char (*stance_eval_results_labels(const stance_eval_results *R, const char **rows))[300];

/* the width of the u_ff column of the text tables: the longest label, at least 34 */
int stance_eval_results_label_width(const stance_eval_results *R);

#ifdef __cplusplus
}
#endif

#endif
