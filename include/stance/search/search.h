/* stance — the parameter search of Kaminishi et al. (2019), "Parameter adjustment":
 * many simulations of one setting, evaluated in parallel, and the CMA-ES optimisation
 * of the 22 PD gains (Eqs 9–12) that checkpoints after every generation.
 *
 * Pieces, bottom up:
 *  - stance_world: the constant inputs of a simulation (model, muscle parameters,
 *    contact, initial posture), loaded once; stance_world_sim makes a stance_sim of it
 *    for a controller and a few run settings (duration, perturbation, integrator).
 *  - stance_pool: N worker threads, each owning one stance_run of one shared, read-only
 *    stance_sim. stance_pool_run evaluates a batch of jobs — each its own controller
 *    (stance_run.ctl) and optional recorder — and writes job k's result into jobs[k]
 *    whatever thread ran it. A run's result depends only on (sim, controller): every
 *    run starts from stance_run_reset, so the results are the same bits for any
 *    number of threads and any order.
 *  - stance_optimize: CMA-ES (include/stance/search/cmaes.h, ask/tell) over the gains
 *    x = (kp[0..10], kd[0..10]) in group order (controller.h), lower bound 0, the
 *    sim's controller supplying u_ff, groups and delays. One generation = ask λ
 *    candidates, run them on the pool, tell their J; then checkpoint (atomically) and
 *    rewrite the output files. See "Files" below.
 *  - helpers for the u_ff stage (Eq 7): the time mean of every activation over
 *    [t1, t2] (a recorder), u_ff per muscle type, ||u_ff||², selection at equal
 *    intervals of ||u_ff||², and writers for u_ff and controller files.
 *
 * Threads and signals: nothing here touches global state. A cancel flag (the
 * caller's `volatile sig_atomic_t`, set by its signal handler) is polled by the
 * workers before they start a job: once it is nonzero no new job starts, running jobs
 * finish, and the batch reports itself cancelled (the optimizer then abandons the
 * generation: the last checkpoint stays the valid state).
 *
 * Files written by stance_optimize into out_dir (every write: temp file, fsync,
 * rename, fsync of the folder — a reader never sees a torn file):
 *   checkpoint.bin  the run state (format below), written first after each generation
 *   history.tsv     one row per generation: generation, evaluations, best_j (of the
 *                   generation), best_stood, median_j, sigma (after the update), stood
 *                   (candidates that stood), best_ever_j, best_ever_stood (%.17g)
 *   best.txt        the best candidate so far as a controller file (params/README.md
 *                   format, accepted by stance_controller_load / `simulate
 *                   --controller`): `groups groups.txt`, the 22 gains, both delays,
 *                   u_ff inline (one line per muscle type when r = l)
 *   groups.txt      the controller's groups (groups-file format), so the folder is
 *                   self-contained and can be moved
 *   start.txt       (when the run starts, not on resume) the start controller: the
 *                   template's gains as read then, with the run's u_ff and delays. The
 *                   start gains are hashed, so a template that changes later (another
 *                   run's best.txt) would strand the run; resume from this file instead
 *   record.txt      `key value` lines: generations, evaluations, best_j, best_stood,
 *                   best_t_fall, stop_reason, wall_time_s (this invocation), resumed_from
 *                   (generation, 0 = fresh start), jobs, machine (uname), settings_hash,
 *                   settings (the caller's description)
 * checkpoint.bin, history.tsv, best.txt and groups.txt depend only on the settings and
 * the number of generations: a run resumed from a checkpoint ends with the same bytes
 * as one that was never interrupted (tests/test_search.c, tests/cli_optimize.sh).
 * record.txt also holds wall time and the machine.
 *
 * Checkpoint format (version STANCE_OPT_CKPT_VERSION; integers and IEEE doubles
 * little-endian whatever the host):
 *   0..7    magic "stOPTCK\0"
 *   8..11   version (u32)        12..15  dimension (u32, 22)    16..19  lambda (u32)
 *   20..27  settings hash (u64, stance_opt_settings_hash)
 *   28..31  generations G (u32)  32..39  evaluations (u64)
 *   40..    best-ever candidate: x (22 f64), j, j_fail, j_pos, t_fall (f64), stood,
 *           generation (u32)
 *           history: G records of gen (u32), evals (u64), best_j (f64), best_stood (u32),
 *           median_j, sigma (f64), stood (u32), best_ever_j (f64), best_ever_stood (u32)
 *           CMA-ES blob length (u64), the blob (stance_cmaes_save, its own CRC inside)
 *   last 4  CRC-32 (IEEE, reflected 0xEDB88320) of every byte before it
 * --resume refuses a checkpoint with a bad magic, version, length or CRC, another
 * dimension or lambda, or another settings hash.
 *
 * Settings hash: FNV-1a 64 over everything that changes the sequence of generations —
 * the start gains, λ, σ0, seed, the sim's controller (u_ff, groups, delays), model
 * size, initial posture, floor height, duration, perturbation and integrator settings.
 * Not hashed (may change on resume): max_iter, the early-stop window and threshold,
 * the number of threads, the output folder, verbosity.
 *
 * Stopping (checked before every generation, so a resumed run decides as the
 * uninterrupted one):
 *   max-iter    G >= max_iter
 *   converged   the best-ever candidate stood and over the last stop_window generations
 *               the best-ever J improved by less than stop_rel relative:
 *               best_ever_j[G - w] - best_ever_j[G] <= stop_rel |best_ever_j[G - w]|
 *   stood       (stop_stood = N > 0) at least half the candidates stood in each of the
 *               last N generations
 *   cmaes: ...  one of CMA-ES's own termination criteria (tolfun, tolx, tolupsigma,
 *               condition, noeffectaxis, noeffectcoord, numeric; cmaes.h)
 *   interrupted the cancel flag was raised (not a stop: resume continues). */
#ifndef STANCE_SEARCH_H
#define STANCE_SEARCH_H

#include <signal.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "stance/base/pool.h"
#include "stance/sim/sim.h"
#include "stance/analysis/stability.h"

#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_OPT_DIM          (2 * STANCE_NGROUP)   /* kp[11] then kd[11]          */
#define STANCE_OPT_CKPT_VERSION 1
#define STANCE_OPT_MAXVAR       4       /* robustness variants per candidate, at most */
#define STANCE_OPT_TAU_FB       0.04    /* s: the paper's τ_fb ("Neurological time delay") */
#define STANCE_OPT_TAU_TRANS    0.04    /* s: the paper's τ_trans                           */

/* ------------------------------------------------------------ Eq 8 */

/* The paper's Eq 8 as printed: kp[g] = P ratio_p[g], kd[g] = D ratio_d[g], group order.
 * These ratios were tuned on the authors' model and do not hold gait2392_70 up (it
 * falls after 0.27 s, params/controller/README.md); the commands therefore read the
 * ratios from a controller file holding the P = D = 2 gains — by default our own Eq 8,
 * params/controller/zero-delay-p2d2.txt (ratio = gain / 2). Kept for reference and
 * tests. */
void stance_eq8_paper_gains(double P, double D, double kp[STANCE_NGROUP], double kd[STANCE_NGROUP]);

/* ------------------------------------------------------------ world and sim */

typedef struct stance_world {
    stance_model *m;
    stance_muscle_params *mus;          /* nmtu                                        */
    stance_contact *contact;
    double q0[STANCE_MAX_COORD];        /* posture (nq)                                */
    double floor_y;                     /* floor height (m)                            */
} stance_world;

/* Load model folder, contact folder and posture file; limits_file, if not NULL,
 * replaces the model folder's coordinate limits (stance_model_load_limits). NULL with
 * a message. */
stance_world *stance_world_load(const char *model_dir, const char *limits_file,
                                const char *contact_dir, const char *posture_file,
                                char *err, size_t errlen);
void stance_world_free(stance_world *w);

/* how a sim runs (defaults from stance_sim_settings_default in brackets: those of
 * `stance simulate`, so its J reproduces the optimizer's) */
typedef struct stance_sim_settings {
    double duration;        /* T_simu, s [5]                                           */
    int    perturbed;       /* 1: the paper's floor translation [1]                     */
    double direction_deg;   /* θ [0]                                                   */
    double onset;           /* s: start of the translation [0.5] (the paper gives none;
                               its baseline window needs >= 0.15 s of quiet stance)    */
    double amplitude;       /* m: size of the translation [0.03, the paper's]          */
    double rise;            /* s: its duration [0.2, the paper's]                      */
    int    method;          /* STANCE_INT_* [DOPRI5, adaptive]                          */
    double rtol, atol;      /* [1e-4, 1e-5]                                            */
    double h;               /* first trial step [0: automatic]                         */
    double hmax;            /* largest step [0: none], capped at τ by stance_sim_prepare */
    double output_dt;       /* recording interval, 0 = none [0]                        */
} stance_sim_settings;

void stance_sim_settings_default(stance_sim_settings *st);

/* A prepared sim (heap; free()) of w with controller ctl (copied) and settings st.
 * NULL with a message. The world must outlive the sim. */
stance_sim *stance_world_sim(const stance_world *w, const stance_controller *ctl,
                             const stance_sim_settings *st, char *err, size_t errlen);

/* ------------------------------------------------------------ batches of runs */

typedef struct stance_job {
    /* in */
    const stance_sim *sim;         /* NULL: the pool's sim; else another sim of the same
                                      model, state size and delay (a robustness variant:
                                      other direction, onset or tolerances)             */
    const stance_controller *ctl;  /* the controller of this run; NULL: the sim's     */
    stance_record_fn record;       /* optional recorder (the sim's output_dt applies)  */
    void *record_ctx;
    /* non-NULL: not a simulation but the growth rate of the quiet stance
     * (stance_stability_analyze with these options, seed 1, max residual 1e-3) on sim,
     * which must then be unperturbed; res.j = the rate (1/s; STANCE_OPT_RATE_FAILED if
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

/* ------------------------------------------------------------ optimizer */

typedef struct stance_opt_config {
    const stance_sim *sim;            /* the problem; sim->ctl gives u_ff, groups, delays */
    double   x0[STANCE_OPT_DIM];     /* start gains (>= 0): kp[11], kd[11] [all 0: set
                                        them; the command takes a controller file's]    */
    int      log_space;              /* 0: CMA-ES searches the gains themselves (bound
                                        >= 0, the paper's setting); 1: their natural logs
                                        relative to x0, gain = x0 exp(z), z0 = 0, sigma0
                                        in log units (for gains of very different scales;
                                        x0 must then be > 0) [0]                         */
    int      lambda;                 /* population [18]                                 */
    double   sigma0;                 /* [0.005]                                         */
    uint64_t seed;                   /* [1]                                             */
    long     max_iter;               /* generations [1500]                              */
    int      stop_window;            /* [100]; 0: no convergence test                   */
    double   stop_rel;               /* [0.001]                                         */
    int      stop_stood;             /* [0]; N > 0: stop once at least half the candidates
                                        stood in each of the last N generations (for the
                                        intermediate stages of a delay continuation)     */
    int      jobs;                   /* threads [1]                                     */
    const char *out_dir;             /* required, created if missing                    */
    int      resume;                 /* 1: continue from out_dir/checkpoint.bin (a fresh
                                        start when there is none)                        */
    FILE    *progress;               /* one line per generation; NULL: quiet            */
    const volatile sig_atomic_t *cancel;  /* NULL: none                                 */
    /* robustness variants: each candidate also runs on these sims (same model, state
     * size and delays as sim; e.g. the direction + 1 deg, half the tolerances) and its
     * cost is the worst: J = max over the nominal and the variants, stood only if it
     * stood in all. A candidate that stands by a chaotic fluke of one trajectory falls
     * in a variant. [0: none, the paper's objective]                                   */
    const stance_sim *variant[STANCE_OPT_MAXVAR];
    int      nvariant;
    /* linear stability (stability.h): every candidate also gets the growth rate sigma
     * of the quiet stance on stab_sim (unperturbed; same model, state and delays).
     * stab_mode 1: J += stab_weight max(0, sigma - stab_target), and a candidate stands
     * only if also sigma <= stab_target; stab_mode 2: J = sigma alone (no other run; no
     * variants), standing = sigma <= stab_target: a search for gains that hold the
     * posture, before one for gains that also reject the perturbation. [0: off]        */
    int      stab_mode;
    double   stab_weight, stab_target;
    stance_growth_opts stab_opts;
    const stance_sim *stab_sim;
    /* optional: a second unperturbed sim with longer delays; sigma is then the larger of
     * the two rates (stable with a delay margin, so that the gains are not tuned to the
     * edge of a fast oscillation that a few ms more delay sets off) [NULL]            */
    const stance_sim *stab_margin_sim;
    const char *settings;            /* one line describing the settings, written into
                                        best.txt and record.txt (keep it free of
                                        unhashed settings so resumed files match)        */
} stance_opt_config;

void stance_opt_config_default(stance_opt_config *c);

/* res.j of a stability job whose deviation could not be integrated (a blow-up) */
#define STANCE_OPT_RATE_FAILED 1000.0

/* return values of stance_optimize */
enum {
    STANCE_OPT_STOPPED     = 0,   /* a stop criterion was met (reason in the summary)  */
    STANCE_OPT_INTERRUPTED = 1,   /* cancelled: the last checkpoint is valid            */
    STANCE_OPT_ERROR       = -1   /* bad settings, checkpoint refused, I/O: message     */
};

typedef struct stance_opt_summary {
    long   generations, evaluations;
    long   resumed_from;             /* generation of the checkpoint resumed, 0: fresh  */
    double best_j;
    int    best_stood;
    double best_t_fall;
    double best_x[STANCE_OPT_DIM];
    char   stop_reason[200];
    double wall_s;                   /* this invocation                                  */
    uint64_t settings_hash;
} stance_opt_summary;

/* Run (or resume) the optimisation. Returns STANCE_OPT_*; sum (may be NULL) filled. */
int stance_optimize(const stance_opt_config *c, stance_opt_summary *sum,
                    char *err, size_t errlen);

/* the settings hash of a configuration (see above) */
uint64_t stance_opt_settings_hash(const stance_opt_config *c);

/* candidate controller: base with kp = x[0..10], kd = x[11..21] */
void stance_opt_controller(const stance_controller *base, const double *x,
                           stance_controller *out);

/* ------------------------------------------------------------ u_ff stage (Eq 7) */

/* recorder state: time mean of every activation over [t1, t2] from the recorded
 * samples (exact integral of their linear interpolant, clipped to the window) */
typedef struct stance_amean {
    double t1, t2;
    int    started;                     /* a previous sample exists                    */
    double t_prev;
    double a_prev[STANCE_MAX_MTU];
    double integral[STANCE_MAX_MTU];
    double t_last;                      /* newest sample time                          */
} stance_amean;

void stance_amean_init(stance_amean *a, double t1, double t2);
/* a stance_record_fn: ctx = a stance_amean */
int stance_amean_record(void *ctx, const struct stance_run *r);
/* the means (nmtu); -1 if the samples did not reach t2 */
int stance_amean_result(const stance_amean *a, int nmtu, double *mean);

/* u_ff per muscle type: uff[i] = (v[i] + v[mirror(i)]) / 2 for muscles with a mirror,
 * v[i] otherwise (nmtu values, so both sides get the type's value). Returns
 * ||u_ff||² summed over the TYPES (each r/l pair counted once; a muscle without a
 * mirror once): 35 values for gait2392_70. */
double stance_uff_by_type(const stance_model *m, const double *v, double *uff);

/* Select count indices of v[0..n) at equal intervals: targets min + k (max - min) /
 * (count - 1), k = 0..count-1 (count 1: min); for each target the nearest unused
 * value (ties: lower index). sel[] gets the indices in target order; returns their
 * number, min(count, n). */
int stance_select_equal_intervals(const double *v, int n, int count, int *sel);

/* Write a u_ff file (params/uff format): `uff TYPE VALUE` where both sides are equal,
 * else `uff MUSCLE VALUE`; %.17g. comment lines (may be NULL) go first after "# ".
 * Atomic. 0, or -1 with a message. */
int stance_uff_write(const char *path, const stance_model *m, const double *uff,
                     const char *const *comment, int ncomment, char *err, size_t errlen);

/* Write a groups file and a controller file naming it by groups_rel (a path relative
 * to the controller file's folder). Atomic. 0, or -1 with a message. */
int stance_groups_write(const char *path, const stance_model *m, const int *group,
                        char *err, size_t errlen);
int stance_controller_write(const char *path, const stance_model *m,
                            const stance_controller *c, const char *groups_rel,
                            const char *const *comment, int ncomment,
                            char *err, size_t errlen);

/* mirror direction: 180 - θ, in [0, 360) */
double stance_mirror_direction(double deg);

/* The mirror image of a controller: muscle i takes the u_ff and group of
 * stance_mtu_mirror(i) (itself if none); gains are per group, so unchanged. */
void stance_controller_mirror(const stance_model *m, const stance_controller *c,
                              stance_controller *out);

#ifdef __cplusplus
}
#endif

#endif
