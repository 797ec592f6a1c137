/* stance — an embedded (mu/mu_w, lambda)-CMA-ES with ask/tell, after N. Hansen, "The CMA
 * Evolution Strategy: A Tutorial" (arXiv:1604.00772, 2016 version): weighted
 * recombination, cumulative step-size adaptation (CSA), rank-one and rank-mu covariance
 * updates, and (by default) the active update with negative weights of its Table 1.
 *
 * Ask/tell: the optimizer never calls the objective. stance_cmaes_ask writes the lambda
 * candidates of a generation into caller memory (candidate k at x + k n); the caller
 * evaluates them in any order, on any number of threads, and hands the costs back to
 * stance_cmaes_tell as f[k] for candidate k. Ranking is by (f, k), NaN counts as worse
 * than +inf, so neither the evaluation order nor ties change the result.
 *
 * Strategy parameters (n = dimension, all as in the tutorial's Table 1):
 *   lambda = 4 + floor(3 ln n), mu = floor(lambda / 2)
 *   w'_i = ln((lambda + 1) / 2) - ln i, i = 1..lambda; positive ones scaled to sum 1
 *   mu_eff = (sum_{i<=mu} w_i)^2 / sum_{i<=mu} w_i^2
 *   c_sigma = (mu_eff + 2) / (n + mu_eff + 5)
 *   d_sigma = 1 + 2 max(0, sqrt((mu_eff - 1) / (n + 1)) - 1) + c_sigma
 *   c_c = (4 + mu_eff / n) / (n + 4 + 2 mu_eff / n)
 *   c_1 = 2 / ((n + 1.3)^2 + mu_eff)
 *   c_mu = min(1 - c_1, 2 (mu_eff - 2 + 1 / mu_eff) / ((n + 2)^2 + mu_eff))
 *   negative weights (active = 1) scaled to sum -min(alpha_mu, alpha_mueff, alpha_posdef)
 *   with alpha_mu = 1 + c_1 / c_mu, alpha_mueff = 1 + 2 mu_eff^- / (mu_eff + 2),
 *   alpha_posdef = (1 - c_1 - c_mu) / (n c_mu); active = 0: zero negative weights.
 * The eigendecomposition C = B D^2 B^T (Householder tridiagonalisation, then implicit
 * QR steps with Wilkinson shifts; our own code) is refreshed lazily, once more than
 * lambda / ((c_1 + c_mu) n 10) evaluations have passed since the last one (every
 * generation at n = 22, lambda = 18).
 *
 * Bounds (lower[i] <= x_i <= upper[i], either may be infinite): resample-free
 * reflection. The strategy lives in an unbounded "genotype" space; a candidate is
 * mirrored at the bounds (periodically when both are finite) into the box before the
 * caller sees it, and the update uses the unmirrored genotype. The optimizer thus runs
 * unconstrained CMA-ES on g(x) = f(T(x)) with T the reflection, a continuous,
 * piecewise-isometric map: every sample stays Gaussian (so step-size and covariance
 * adaptation stay unbiased), no candidate is ever rejected or resampled (the
 * generation cost stays lambda evaluations, and the caller's evaluation count is
 * exact), no penalty weight needs tuning, and every candidate, mean and best point
 * given to the caller is inside the box. Near a boundary optimum with a nonzero
 * gradient g behaves like |x_i| there, which ranking-based CMA-ES handles like a
 * quadratic of growing condition: convergence to such an optimum is linear but slower
 * (tests/test_cmaes.c: a 22-D sphere with 11 coordinates held at the bound x >= 0
 * needs about 41 000 evaluations to f - f* < 1e-10, the free sphere about 3 700).
 * A smooth transform (quadratic near the bound) would be faster there but needs a
 * margin, i.e. a scale, per bound; reflection is scale-free. Without bounds T is the
 * identity.
 *
 * Termination (stance_cmaes_stop, a mask of STANCE_CMAES_STOP_* bits, re-evaluated by
 * every tell): max_iter, max_evals, ftarget, TolFun (range of the best costs of the last
 * 10 + ceil(30 n / lambda) generations and of the current costs below tol_fun), TolX
 * (sigma max(|p_c,i|, sqrt(C_ii)) < tol_x for all i), TolUpSigma (sigma / sigma0 >
 * tol_upsigma sqrt(max eigenvalue of C)), ConditionCov (max/min eigenvalue of C >
 * tol_condition), NoEffectAxis (0.1 sigma along principal axis g mod n leaves the mean
 * unchanged), NoEffectCoord (0.2 sigma sqrt(C_ii) along a coordinate leaves it
 * unchanged), and a numerical failure (non-finite state, eigensolver without
 * convergence). A flat generation (best cost equal to the ceil(0.7 lambda)-th) raises
 * sigma by exp(0.2 + c_sigma / d_sigma), as the tutorial suggests. Stopping is advice:
 * ask/tell keep working after it.
 *
 * Memory: the caller owns it. stance_cmaes_size(n, lambda) bytes (aligned for double,
 * e.g. from malloc) given to stance_cmaes_init, or stance_cmaes_create/free. Nothing is
 * allocated by ask, tell, save or restore; there are no globals and no static buffers.
 * The struct holds pointers into its own block: do not memcpy it, checkpoint it with
 * stance_cmaes_save/restore.
 *
 * Random numbers: xoshiro256** seeded through splitmix64, normals by Marsaglia's polar
 * method (only sqrt and log), state inside the struct. The same seed and the same costs
 * give the same bits whatever the C library's rand().
 *
 * Checkpoint blob (format version STANCE_CMAES_BLOB_VERSION), all integers and IEEE
 * doubles little-endian whatever the host:
 *   bytes 0..7   magic "stCMAES\0"
 *   8..11        format version (u32)
 *   12..15       n (u32), 16..19 lambda (u32)
 *   20..27       total blob length in bytes (u64)
 *   28..         the complete run state: options, strategy parameters, counters, RNG
 *                state, mean, sigma, paths, C, B, D, the pending generation (if asked
 *                and not yet told), best-ever point and cost, cost history, stop mask
 *   last 4       CRC-32 (IEEE 802.3, reflected 0xEDB88320) of all bytes before it
 * A restored optimizer continues bit-identically, also between ask and tell. */
#ifndef STANCE_CMAES_H
#define STANCE_CMAES_H

#include <stddef.h>
#include <stdint.h>

#include "stance/base/rng.h"

#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_CMAES_BLOB_VERSION 1

/* termination criteria (bits of stance_cmaes_stop) */
enum {
    STANCE_CMAES_STOP_MAXITER     = 1 << 0,
    STANCE_CMAES_STOP_MAXEVALS    = 1 << 1,
    STANCE_CMAES_STOP_FTARGET     = 1 << 2,
    STANCE_CMAES_STOP_TOLFUN      = 1 << 3,
    STANCE_CMAES_STOP_TOLX        = 1 << 4,
    STANCE_CMAES_STOP_TOLUPSIGMA  = 1 << 5,
    STANCE_CMAES_STOP_CONDITION   = 1 << 6,
    STANCE_CMAES_STOP_NOEFFECTAXIS  = 1 << 7,
    STANCE_CMAES_STOP_NOEFFECTCOORD = 1 << 8,
    STANCE_CMAES_STOP_NUMERIC     = 1 << 9,
    STANCE_CMAES_NSTOP            = 10
};

/* return status of ask / tell */
enum {
    STANCE_CMAES_OK        = 0,
    STANCE_CMAES_ERR_ORDER = -1,   /* tell without a pending ask                  */
    STANCE_CMAES_ERR_ARG   = -2    /* NULL pointer                                */
};

/* Options. Fill with stance_cmaes_opts_default, then change what you need. */
typedef struct stance_cmaes_opts {
    int      lambda;         /* population size; 0: 4 + floor(3 ln n)                   */
    double   sigma0;         /* initial step size (> 0); default 0.5                    */
    uint64_t seed;           /* RNG seed; default 1                                     */
    const double *lower;     /* n lower bounds (-INFINITY allowed) or NULL: none; copied */
    const double *upper;     /* n upper bounds (INFINITY allowed) or NULL: none; copied  */
    long     max_iter;       /* generations; 0: 100 + 150 (n + 3)^2 / sqrt(lambda)      */
    long     max_evals;      /* evaluations; 0: no limit (checked after whole generations) */
    double   ftarget;        /* stop when the best cost <= ftarget; default -INFINITY   */
    double   tol_fun;        /* default 1e-12; 0: off                                   */
    double   tol_x;          /* 0: 1e-12 sigma0 (default); < 0: off                     */
    double   tol_upsigma;    /* default 1e20; 0: off                                    */
    double   tol_condition;  /* default 1e14; 0: off                                    */
    int      active;         /* 1: negative recombination weights (default), 0: none    */
} stance_cmaes_opts;

/* The optimizer. Read-only for the caller (use the accessors); arrays point into the
 * same block. Shapes in comments. */
typedef struct stance_cmaes {
    /* configuration */
    int      n;              /* dimension                                               */
    int      lambda;         /* population size                                         */
    int      mu;             /* number of positive weights                              */
    int      active;
    long     max_iter, max_evals;
    double   ftarget, tol_fun, tol_x, tol_upsigma, tol_condition;
    double   sigma0;
    /* strategy parameters */
    double   mueff, cs, ds, cc, c1, cmu, chin;
    double   wsum;           /* sum of all lambda weights                              */
    double   eigen_gap;      /* evaluations between eigendecompositions                 */
    int      hist_len;       /* 10 + ceil(30 n / lambda)                                */
    /* run state */
    long     gen;            /* completed generations (tells)                           */
    long     evals;          /* evaluations told                                        */
    long     eigen_evals;    /* evals at the last eigendecomposition                    */
    int      asked;          /* 1: a generation is out (ask done, tell pending)         */
    int      stop;           /* STANCE_CMAES_STOP_* mask after the last tell            */
    int      hist_count;     /* valid entries of hist                                   */
    stance_rng rng;          /* xoshiro256** state                                      */
    int      have_spare;     /* the polar method's second normal is cached              */
    double   spare;
    double   sigma;
    double   best_f;         /* best cost told so far (INFINITY before)                 */
    double   *w;             /* lambda: recombination weights, sorted rank order        */
    double   *lower, *upper; /* n each: bounds (infinite when absent)                   */
    double   *mean;          /* n: genotype mean                                        */
    double   *ps, *pc;       /* n each: evolution paths                                 */
    double   *C;             /* n x n, row-major, symmetric                             */
    double   *B;             /* n x n: eigenvectors of C in columns                     */
    double   *D;             /* n: square roots of the eigenvalues of C                 */
    double   *z;             /* lambda x n: standard normal samples of the generation   */
    double   *y;             /* lambda x n: B D z                                       */
    double   *xg;            /* lambda x n: genotypes mean + sigma y                    */
    double   *best_x;        /* n: best candidate so far (inside the bounds)            */
    double   *hist;          /* hist_len: best cost of recent generations (ring)        */
    /* scratch (not part of the state) */
    double   *work;          /* n x n + 4 n + lambda                                    */
    int      *order;         /* lambda: rank -> candidate                               */
} stance_cmaes;

void stance_cmaes_opts_default(stance_cmaes_opts *o);

/* bytes needed for dimension n and population lambda (0: default); 0 if n < 1 */
size_t stance_cmaes_size(int n, int lambda);

/* Lay out and start an optimizer in mem (size bytes >= stance_cmaes_size(n, o->lambda),
 * aligned for double) from the start point x0 (n, inside the bounds; NULL: the origin).
 * o NULL: defaults. Everything o points to is copied.
 * Returns the optimizer (== mem), or NULL with a message in err (bad n, lambda < 2,
 * sigma0 <= 0 or not finite, x0 not finite or outside the bounds, lower > upper,
 * memory too small). */
stance_cmaes *stance_cmaes_init(void *mem, size_t size, int n, const double *x0,
                                const stance_cmaes_opts *o, char *err, size_t errlen);

/* malloc + init; NULL with a message on failure. stance_cmaes_free(NULL) is a no-op. */
stance_cmaes *stance_cmaes_create(int n, const double *x0, const stance_cmaes_opts *o,
                                  char *err, size_t errlen);
void stance_cmaes_free(stance_cmaes *es);

/* Write the lambda candidates (lambda x n, candidate k at x + k n, inside the bounds).
 * Asking again before tell rewrites the same candidates. */
int stance_cmaes_ask(stance_cmaes *es, double *x);

/* Costs f (lambda) of the asked candidates, by candidate index; updates the
 * distribution and the stop mask. STANCE_CMAES_ERR_ORDER without a pending ask. */
int stance_cmaes_tell(stance_cmaes *es, const double *f);

/* queries */
int stance_cmaes_dim(const stance_cmaes *es);
int stance_cmaes_lambda(const stance_cmaes *es);
const double *stance_cmaes_best_x(const stance_cmaes *es);   /* n, inside the bounds */
double stance_cmaes_best_f(const stance_cmaes *es);          /* INFINITY before a tell */
long stance_cmaes_generation(const stance_cmaes *es);
long stance_cmaes_evaluations(const stance_cmaes *es);
double stance_cmaes_sigma(const stance_cmaes *es);
/* the distribution mean mapped into the bounds (n) */
void stance_cmaes_mean(const stance_cmaes *es, double *x);
/* max / min eigenvalue of C at the last eigendecomposition */
double stance_cmaes_condition(const stance_cmaes *es);
int stance_cmaes_stop(const stance_cmaes *es);
/* name of one stop bit ("tolx", ...); "" if not a single known bit */
const char *stance_cmaes_stop_name(int bit);
/* the names of the set bits of mask, separated by spaces, into buf; returns buf */
char *stance_cmaes_stop_text(int mask, char *buf, size_t len);

/* Checkpoints. save writes the blob into buf (cap bytes) and returns its length, or 0
 * if cap < stance_cmaes_save_size(es). restore loads a blob into an optimizer of the
 * same n and lambda (made by init/create with any options: all of them are replaced),
 * returning 0, or -1 with a message (bad magic, unknown version, wrong length, checksum
 * mismatch, other n/lambda, invalid content) and es unchanged. blob_info reads n and
 * lambda of a valid blob (0, or -1 with a message) so the caller can size the memory;
 * create_from_blob does blob_info + create + restore. */
size_t stance_cmaes_save_size(const stance_cmaes *es);
size_t stance_cmaes_save(const stance_cmaes *es, void *buf, size_t cap);
int stance_cmaes_restore(stance_cmaes *es, const void *blob, size_t len,
                         char *err, size_t errlen);
int stance_cmaes_blob_info(const void *blob, size_t len, int *n, int *lambda,
                           char *err, size_t errlen);
stance_cmaes *stance_cmaes_create_from_blob(const void *blob, size_t len,
                                            char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
