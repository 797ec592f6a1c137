/* stance — the CMA-ES optimisation of the 22 PD gains of Kaminishi et al. (2019),
 * "Parameter adjustment" (Eqs 8–12), that checkpoints after every generation.
 *
 * stance_optimize runs CMA-ES (include/stance/search/cmaes.h, ask/tell) over the gains
 * x = (kp[0..10], kd[0..10]) in group order (controller.h), lower bound 0, the sim's
 * controller supplying u_ff, groups and delays. One generation = ask λ candidates, run
 * them in a batch (include/stance/search/batch.h), tell their J; then checkpoint
 * (atomically) and rewrite the output files. A raised cancel flag abandons the
 * generation: the last checkpoint stays the valid state.
 *
 * Files written by stance_optimize into out_dir (every write: temp file, fsync,
 * rename, fsync of the folder — a reader never sees a torn file):
 *   checkpoint.bin  the run state (format: src/search/checkpoint.h), written first after
 *                   each generation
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
 * --resume refuses a checkpoint with a bad magic, version, length or CRC, another
 * dimension or lambda, or another settings hash.
 *
 * Settings hash (stance_opt_settings_hash, src/search/checkpoint.c): FNV-1a 64 over
 * everything that changes the sequence of generations — the start gains, λ, σ0, seed,
 * the sim's controller (u_ff, groups, delays), model size, initial posture, floor
 * height, duration, perturbation and integrator settings. Not hashed (may change on
 * resume): max_iter, the early-stop window and threshold, the number of threads, the
 * output folder, verbosity.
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
#ifndef STANCE_OPTIMIZE_H
#define STANCE_OPTIMIZE_H

#include <signal.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "stance/sim/sim.h"
#include "stance/analysis/stability.h"

#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_OPT_DIM          (2 * STANCE_NGROUP)   /* kp[11] then kd[11]          */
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

#ifdef __cplusplus
}
#endif

#endif
