/* stance — the simulations of a study: the 12 perturbed runs of every u_ff (one per
 * direction with a controller, include/stance/evaluate/study.h), on the project's
 * thread pool (include/stance/base/pool.h), one stance_sim and stance_run per run,
 * results stored by run index, so the output does not depend on the number of
 * threads. Each run records what the measures need (include/stance/evaluate/
 * evaluate.h): the six muscles' activations around the Eq 13 windows, and in the 270°
 * run the Eq 18 samples of both ankles (angle, velocity, acceleration, passive torque)
 * and the mass and height above the ankles.
 *
 * With robustness each controller that stood runs seven times more, unrecorded (the
 * STANCE_ROB_* variants): the direction + 1 deg, half the tolerances, no translation,
 * a third of its amplitude, the same run carried on past the horizon it was optimised
 * for (STANCE_ROB_LONG_FACTOR x the duration), and all 22 gains (KP and KD) times
 * 1 + STANCE_ROB_GAIN_STEP and times 1 - STANCE_ROB_GAIN_STEP. */
#ifndef STANCE_EVALUATE_STUDY_RUNS_H
#define STANCE_EVALUATE_STUDY_RUNS_H

#include <stddef.h>
#include <stdio.h>

#include "stance/evaluate/evaluate.h"
#include "stance/evaluate/study.h"
#include "stance/sim/world.h"
#include "stance/sim/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

enum {
    STANCE_ROB_DIR, STANCE_ROB_TOL, STANCE_ROB_STILL, STANCE_ROB_SMALL, STANCE_ROB_LONG,
    STANCE_ROB_GAIN_UP, STANCE_ROB_GAIN_DOWN, STANCE_NROB
};
#define STANCE_ROB_LONG_FACTOR 4.0
#define STANCE_ROB_GAIN_STEP   0.001
#define STANCE_STUDY_K270      9           /* index of 270° among the 12 directions    */

typedef struct stance_study_run {
    int uff, dir;                  /* indices                                         */
    int source;                    /* STANCE_STUDY_SRC_*                              */
    const stance_controller *ctl;  /* the study's; NULL: none                         */
    /* recorded */
    int cap, n;                    /* response window samples                         */
    double *t, *act;               /* n, n x STANCE_EVAL_NMUSCLE                      */
    int passive;                   /* the 270° run: Eq 18 samples                     */
    int pcap, np;
    double *pt, *pth, *pdth, *pddth, *ptq;   /* np, np x 2 (right, left)              */
    int have_h;
    double mass, h;
    /* result */
    int ran, status;
    stance_result res;
    int rob_ran;                   /* the robustness variants ran                     */
    stance_result rob[STANCE_NROB];
    char err[256];
    int reported;                  /* progress line printed                           */
} stance_study_run;

typedef struct stance_study_runs {
    const stance_world *w;
    const stance_study *S;
    stance_sim_settings st;        /* of every run (direction_deg set per run)        */
    int robustness;
    int mus[STANCE_EVAL_NMUSCLE];  /* model index of the six muscles                  */
    int ankle_c[2], ankle_dof[2];  /* right, left                                     */
    int nrun;                      /* S->nuff x 12, u_ff-major                        */
    stance_study_run *run;
    FILE *progress;                /* one line per finished run; NULL: none           */
    double t_start;                /* clock at the start of the runs (time left)      */
    int *todo, ntodo, *done;       /* the runs with a controller, and which finished  */
} stance_study_runs;

/* R for world w with settings st (perturbed; the direction is set per run): the
 * model's indices of the six muscles and the two ankles. R starts zeroed and ends
 * with stance_study_runs_free. 0, or -1 with a message. */
int stance_study_runs_init(stance_study_runs *R, const stance_world *w,
                           const stance_sim_settings *st, int robustness, char *err,
                           size_t errlen);

/* one run per u_ff and direction of S (loaded), with its recording buffers; 0, or -1
 * out of memory (with a message) */
int stance_study_runs_alloc(stance_study_runs *R, const stance_study *S, char *err,
                            size_t errlen);

/* the number of runs with a controller */
int stance_study_runs_count(const stance_study_runs *R);

/* run them on nthreads (>= 1) threads; progress (NULL: none) gets a line per finished
 * run. 0, or -1 with a message (no thread pool). */
int stance_study_runs_run(stance_study_runs *R, int nthreads, FILE *progress, char *err,
                          size_t errlen);

/* a run with a controller that failed: -1 with "UFF DEG deg: why"; else 0 */
int stance_study_runs_failed(const stance_study_runs *R, char *err, size_t errlen);

/* notes on f, "WHO: note: ...": a direction without a controller, a run that ended
 * before the response window */
void stance_study_runs_notes(const stance_study_runs *R, FILE *f, const char *who);

void stance_study_runs_free(stance_study_runs *R);

#ifdef __cplusplus
}
#endif

#endif
