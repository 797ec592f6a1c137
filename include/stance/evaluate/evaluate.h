/* stance — the evaluation measures of Kaminishi et al. (2019), "Evaluation index"
 * (Eqs 13–19), as pure functions of sampled traces. Nothing here simulates: the
 * caller records the traces (src/cli/cmd_evaluate.c) and passes arrays.
 *
 * Conventions
 *  - Times in seconds, relative to any origin; windows are given relative to the
 *    perturbation onset.
 *  - A sampled trace (t[k], x[k]), k = 0..n-1, t non-decreasing, stands for its
 *    piecewise-linear interpolant. Every integral and window mean below is the EXACT
 *    integral of that interpolant over the window (the trapezoidal rule on the samples,
 *    with the end cells clipped at the window ends by linear interpolation), so the
 *    samples need not fall on the window ends. A window not covered by the samples
 *    gives NaN.
 *  - Directions: the paper's 12, 0°, 30°, ..., 330° (0° right, 90° forward, Henry et al.
 *    1998); a 12-vector is indexed by direction / 30.
 *
 * Eq 13, integrated muscle activation of muscle i for one perturbation:
 *     IA = ∫_{onset+0.07}^{onset+0.27} (a(t) − a_base) dt,
 *     a_base = mean of a(t) over [onset − 0.15, onset − 0.05]
 *   (the paper's printed integral bounds "0 to 270" contradict its text, "70–270 ms
 *   after the onset ... in the range of 200 ms"; we follow the text). Unit: s.
 *
 * Normalisations
 *  - Radar (Fig 6): n_k = max(IA_k, 0) / max_j IA_j — "the maximum value among all 12
 *    directions as one". A response below baseline (IA < 0) is drawn as no response
 *    (0): a radar cannot show a negative radius. If no direction has IA > 0 the
 *    vector cannot be normalised (all NaN, return -1).
 *  - Cosine similarity (Eq 14): v_k = 2 n_k − 1, the [0, 1]-normalised vector mapped
 *    linearly onto [−1, 1] ("normalized between −1 and +1 as a general normalization
 *    for cosine similarity"): the direction of maximal response is +1, silent
 *    directions −1. The experimental vector goes through the same two steps.
 *
 * Eq 15, random baseline: ntrial vectors uniform in [−1, 1]^12 (xoshiro256** seeded
 * by splitmix64, below), the mean and the standard deviation (divisor ntrial − 1) of
 * their cosine similarity with v_exp. Closed form, for any v_exp ≠ 0 (used by the
 * tests as the independent check): the distribution of the random vector r is
 * invariant under sign changes and permutations of its coordinates, so
 * E[r_k / |r|] = 0 and E[r_j r_k / |r|²] = δ_jk / 12; hence E[cos] = 0 and
 * E[cos²] = Σ_k e_k² / 12 = 1/12 with e = v_exp / |v_exp|: sd = 1/√12 = 0.288675.
 * (Table 1 of the paper reports 0.288–0.290.) The cumulative distribution row of
 * Table 1 is Φ((s − mean) / sd), Φ the standard normal CDF.
 *
 * Eq 18, passive ankle torque at one sample:
 *     T = Σ_i F0_i (a_ff,i fL_i fV_i + fPE_i) r_i
 *   over the muscles crossing the ankle, r_i = −dL_i/dq the moment arm about
 *   ankle_angle (OpenSim's sign: T is the generalized force on ankle_angle, positive
 *   dorsiflexing), a_ff,i = clamp(u_ff,i, a_min,i, 1) the activation that u_ff alone
 *   holds, fL, fV, fPE the curve values of the muscle's state at the sample. As in the
 *   paper's Eq 18 the fiber force is not projected on the tendon (no cos α).
 *
 * Eq 19, least squares fit over the samples of 0–70 ms after the onset of the 270°
 * translation. We fit the RESTORING (plantarflexing) torque −T:
 *     −T = K θ + B θ̇ + I θ̈ + C
 *   so that a spring that resists dorsiflexion has K > 0 (the paper reports K > 0; with
 *   T of OpenSim's sign a stable spring has ∂T/∂θ < 0). θ in rad, θ̇ and θ̈ its
 *   recorded speed and acceleration (the state q̇ and the q̈ of the forward dynamics at
 *   the sample — no differencing). Solved by Givens QR (stable, no normal equations).
 *   Units of the fit: K N m/rad, B N m s/rad, I N m s²/rad, C N m; the paper's Table 2
 *   gives K, B, I per degree (multiply by π/180).
 *
 * Eq 16, relative stiffness 2K / (m g h): K of ONE ankle (N m/rad), m the mass above the
 * ankles (whole body minus both feet: talus, calcaneus and toes of each side, i.e. the
 * bodies in the subtrees of the two ankle joints' child bodies: 72.03 kg for gait2392,
 * the paper's 72.0), h the height of the WHOLE-BODY mass center above the ankle joints
 * (the mean height of the two talus origins). That h is the paper's: in our quiet
 * stance posture it is 0.9655 − 0.0510 = 0.9145 m against the paper's 0.914 m, where
 * the center of the mass above the ankles would give 0.955 m.
 * Table 2 of the paper: K = 1.17 N m/deg, m = 72.0 kg, g = 9.80665, h = 0.914 m: 0.208.
 */
#ifndef STANCE_EVALUATE_H
#define STANCE_EVALUATE_H

#include <stdint.h>

#include "stance/dynamics/dynamics.h"

#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_EVAL_NDIR        12      /* 0, 30, ..., 330 degrees                    */
#define STANCE_EVAL_DIR_STEP    30.0    /* degrees                                    */
#define STANCE_EVAL_NMUSCLE     6       /* the six left muscles of Fig 6              */

/* windows, seconds after (negative: before) the onset of the translation */
#define STANCE_EVAL_RESP_T0     0.070   /* Eq 13 response window                      */
#define STANCE_EVAL_RESP_T1     0.270
#define STANCE_EVAL_BASE_T0    (-0.150) /* Eq 13 baseline window                      */
#define STANCE_EVAL_BASE_T1    (-0.050)
#define STANCE_EVAL_PASSIVE_T0  0.0     /* Eq 19 fitting window (270° translation)    */
#define STANCE_EVAL_PASSIVE_T1  0.070
#define STANCE_EVAL_PASSIVE_DIR 270.0

#define STANCE_EVAL_RANDOM_TRIALS 100000L   /* Eq 15                                  */
#define STANCE_EVAL_RANDOM_SEED   2019u     /* our seed (the paper gives none)        */
#define STANCE_EVAL_G             9.80665   /* m/s², as the paper                     */

/* the six muscles of Fig 6 in the paper's order: abbreviation and model name */
extern const char *const stance_eval_muscle_abbr[STANCE_EVAL_NMUSCLE];  /* "ESP", ... */
extern const char *const stance_eval_muscle_name[STANCE_EVAL_NMUSCLE];  /* "ercspn_l", ... */

/* index (0..5) of a muscle by abbreviation (case-insensitive) or model name; -1 if none */
int stance_eval_muscle_index(const char *name);

/* ------------------------------------------------------------ traces (Eq 13) */

/* ∫_{t0}^{t1} of the piecewise-linear interpolant of (t[k], x[k]); NaN if n < 2,
 * t1 < t0, t is decreasing somewhere, a value in the window is not finite, or the
 * samples do not cover [t0, t1] (t[0] > t0 or t[n-1] < t1, to 1e-9 s). */
double stance_eval_integral(int n, const double *t, const double *x, double t0, double t1);

/* the interpolant's mean over [t0, t1] (t1 > t0): integral / (t1 − t0); NaN as above */
double stance_eval_window_mean(int n, const double *t, const double *x, double t0, double t1);

/* Eq 13 for a trace with the translation starting at `onset`; *baseline (may be
 * NULL) receives a_base. NaN if a window is not covered. */
double stance_eval_integrated_activation(int n, const double *t, const double *a,
                                         double onset, double *baseline);

/* ------------------------------------------------------------ vectors (Eq 14) */

/* radar normalisation of x[n] into out[n] (see the top); 0, or -1 (out all NaN) if no
 * x is > 0 or some x is not finite */
int stance_eval_normalize_max(int n, const double *x, double *out);

/* out[k] = 2 unit[k] − 1 (out may be unit) */
void stance_eval_to_signed(int n, const double *unit, double *out);

/* cosine similarity a·b / (|a| |b|); NaN if either vector is zero or not finite */
double stance_eval_cosine(int n, const double *a, const double *b);

/* index of the largest x (first of equals; NaN never wins); -1 if none is finite */
int stance_eval_argmax(int n, const double *x);

/* Resultant direction (degrees in [0, 360)) of the 12-direction response w (weights,
 * normally the radar values): atan2(Σ w_k sin θ_k, Σ w_k cos θ_k); NaN if the
 * resultant vanishes. *half (may be NULL) gets the axis half-plane it points into:
 * the nearest of 0 (rightward), 90 (forward), 180 (leftward), 270 (backward), i.e.
 * the half-plane centred on that axis that holds the largest projected response. */
double stance_eval_resultant(const double w[STANCE_EVAL_NDIR], int *half);

/* "rightward", "forward", "leftward", "backward" for 0, 90, 180, 270; "?" otherwise */
const char *stance_eval_half_name(int half_deg);

/* ------------------------------------------------------------ random baseline (Eq 15) */

/* mean and standard deviation (divisor ntrial − 1) of the cosine similarity of v[n]
 * with ntrial vectors uniform in [−1, 1]^n drawn from stance_rng seeded by seed.
 * Returns 0, or -1 (NaN outputs) if v is zero, n < 1 or ntrial < 2. */
int stance_eval_random_baseline(int n, const double *v, long ntrial, uint64_t seed,
                                double *mean, double *sd);

/* standard normal CDF Φ(z) = erfc(−z/√2) / 2 (C99 libm) */
double stance_normal_cdf(double z);

/* Φ((s − mean) / sd); NaN if sd <= 0 or an input is not finite */
double stance_eval_cdf(double s, double mean, double sd);

/* ------------------------------------------------------------ passive stiffness */

/* Eq 18 at one sample over n muscles: Σ f0[i] (a_ff[i] fl[i] fv[i] + fpe[i]) arm[i].
 * A muscle with arm[i] == 0 does not cross the joint and adds nothing. */
double stance_eval_passive_torque(int n, const double *f0, const double *a_ff,
                                  const double *fl, const double *fv, const double *fpe,
                                  const double *arm);

/* a_ff = clamp(u_ff, a_min, 1) */
double stance_eval_ff_activation(double u_ff, double a_min);

/* Linear least squares y ≈ c0 x0 + c1 x1 + c2 x2 + c3 over n samples (Givens QR on the
 * columns scaled to unit max-norm). coef[4] = (c0, c1, c2, c3); *rms (may be NULL)
 * the root-mean-square residual. Returns 0, or -1 (NaN coefficients) if n < 4, a
 * value is not finite, or the columns are rank deficient (|R_jj| <= 1e-12 √n after
 * scaling). */
int stance_eval_lsq4(int n, const double *x0, const double *x1, const double *x2,
                     const double *y, double coef[4], double *rms);

/* Eq 19: (K, B, I, C) of the restoring torque −T = K θ + B θ̇ + I θ̈ + C (see the top)
 * over the samples; returns stance_eval_lsq4's status. */
int stance_eval_fit_passive(int n, const double *theta, const double *dtheta,
                            const double *ddtheta, const double *torque, double kbic[4],
                            double *rms);

/* Eq 16: 2 K / (m g h), K in N m/rad; NaN if m g h <= 0 */
double stance_eval_relative_stiffness(double k_per_rad, double mass, double g, double h);

/* The mass above the ankles and the whole-body mass center's height above the ankle
 * joints (see the top) at the kinematics last computed in d; ankle coordinates named ankle_angle_r and
 * ankle_angle_l. Returns 0, or -1 if the model lacks them. */
int stance_eval_above_ankle(const stance_model *m, const stance_data *d, double *mass,
                            double *height);

#ifdef __cplusplus
}
#endif

#endif
