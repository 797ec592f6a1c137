/* stance — batches of runs: many simulations of one setting, evaluated in parallel.
 *
 * A stance_batch holds N worker threads (the pool of include/stance/base/pool.h), each
 * owning one stance_run of one shared, read-only stance_sim. stance_batch_run
 * evaluates a batch of jobs — each its own controller (stance_run.ctl) and optional
 * recorder — and writes job k's result into jobs[k] whatever thread ran it. A run's
 * result depends only on (sim, controller): every run starts from stance_run_reset, so
 * the results are the same bits for any number of threads and any order.
 *
 * Threads and signals: nothing here touches global state. A cancel flag (the
 * caller's `volatile sig_atomic_t`, set by its signal handler) is polled by the
 * workers before they start a job: once it is nonzero no new job starts, running jobs
 * finish, and the batch reports itself cancelled. */
#ifndef STANCE_BATCH_H
#define STANCE_BATCH_H

#include <signal.h>
#include <stddef.h>

#include "stance/base/pool.h"
#include "stance/sim/sim.h"
#include "stance/analysis/stability.h"

#ifdef __cplusplus
extern "C" {
#endif

/* res.j of a stability job whose deviation could not be integrated (a blow-up) */
#define STANCE_JOB_RATE_FAILED 1000.0

typedef struct stance_job {
    /* in */
    const stance_sim *sim;         /* NULL: the batch's sim; else another sim of the same
                                      model, state size and delay (a robustness variant:
                                      other direction, onset or tolerances)             */
    const stance_controller *ctl;  /* the controller of this run; NULL: the sim's     */
    stance_record_fn record;       /* optional recorder (the sim's output_dt applies)  */
    void *record_ctx;
    /* non-NULL: not a simulation but the growth rate of the quiet stance
     * (stance_stability_analyze with these options, seed 1, max residual 1e-3) on sim,
     * which must then be unperturbed; res.j = the rate (1/s; STANCE_JOB_RATE_FAILED if
     * the deviation could not be integrated), res.stood = 1                            */
    const stance_growth_opts *stability;
    /* out */
    int    done;                   /* 1: simulated; 0: not started (cancelled)         */
    int    status;                 /* stance_run_simulate's return (-1: recorder failed) */
    stance_result res;
} stance_job;

typedef struct stance_batch stance_batch;

/* A batch runner of nthreads (>= 1) workers (include/stance/base/pool.h), each with
 * its own stance_run of sim s (shared, read-only; must outlive the batch). nthreads =
 * 1 runs the jobs in the calling thread. NULL with a message. */
stance_batch *stance_batch_create(const stance_sim *s, int nthreads, char *err, size_t errlen);
void stance_batch_free(stance_batch *b);
int stance_batch_threads(const stance_batch *b);

/* Run jobs[0..n) and wait for them. cancel (may be NULL) is polled before each job;
 * progress (may be NULL) is called after each finished job, serialised. Returns 0 when
 * every job ran, 1 if cancelled (jobs with done = 0 did not run). */
int stance_batch_run(stance_batch *b, stance_job *jobs, int n,
                     const volatile sig_atomic_t *cancel,
                     stance_pool_progress_fn progress, void *progress_ctx);

#ifdef __cplusplus
}
#endif

#endif
