/* stance — delay lines: ring buffers of m signals sampled at the integrator's accepted
 * step times (variable steps), read back at past times. Used for the neural feedback
 * delay tau_fb (muscle lengths and lengthening velocities read at t - tau_fb, Eq 3 of
 * Kaminishi et al. 2019) and the transmission delay tau_trans (controls read at
 * t - tau_trans, Eq 4). Knows nothing of the model.
 *
 * Samples. stance_delay_push(d, t, v) stores one sample (times strictly increasing);
 * the caller pushes after every ACCEPTED integrator step (the post_step hook of
 * stance/integrate/integrator.h) and once at the start time t0 before integrating. Rejected
 * steps never push, so nothing is rolled back.
 *
 * Reads. stance_delay_read(d, tq, out) gives every signal at time tq:
 *   - tq before the first sample t0: the first sample's values (constant history
 *     before the start, e.g. the posture held for t < 0);
 *   - t0 <= tq <= newest: cubic Lagrange interpolation through 4 stored samples: with
 *     tq in [t_j, t_j+1], samples j-1 .. j+2, shifted to the first / last 4 samples at
 *     the ends (so near the newest sample the last 4 are used); exact for signals that
 *     are polynomials of degree <= 3 in t, and exactly the stored values at a stored
 *     time. With 1–3 samples stored, the polynomial through all of them. Rounding is
 *     amplified where neighbouring steps differ by orders of magnitude (about
 *     eps (h_long / h_short)^2 relative: 1e-10 for a factor 1000, 1e-14 for the
 *     factors of 5 an error-controlled integrator allows between steps).
 *   - tq newer than the newest sample (by more than 8 eps max(1, |t_newest|), which is
 *     taken as rounding and read as the newest): STANCE_DELAY_ERR_FUTURE — never an
 *     extrapolation. out gets the newest values.
 *   - tq older than the oldest sample still kept, after samples were dropped:
 *     STANCE_DELAY_ERR_OLD, out gets the oldest values.
 *
 * Contract with the integrator. A stage of a step from t (the newest sample) to t + h
 * reads at t_stage - tau <= t + h - tau, which is <= t when h <= tau: the caller sets
 * the integrator's hmax <= the smallest nonzero delay it reads. read() checks it (the
 * FUTURE error above); a derivative callback that gets it should return < 0 (a hard
 * failure: a programming error, not a numerical one).
 *
 * Zero delay. With tau = 0 a stage needs the signal at its own time, which no buffer
 * holds: the caller uses its current values. stance_delay_lookup does exactly that —
 * delay 0: copy `current`; delay > 0: read at t - delay — so one code path serves both.
 *
 * Capacity. A fixed number of samples, chosen at init. Reads happen at
 * tq >= t_newest - tau (tau: the longest delay this buffer serves), and such a read
 * needs every sample newer than t_newest - tau plus two before it (the margin of the
 * 4-point stencil). With steps no shorter than h_small that is at most
 * ceil(tau / h_small) + 2 samples; stance_delay_capacity(tau, h_small) returns that
 * plus 2 (the sample being pushed, rounding). When the buffer is full, push drops the
 * oldest sample if it is no longer needed (the normal ring-buffer wrap-around); if it
 * still is (more samples within the window than the capacity — steps shorter than
 * h_small), push drops it anyway, stores the new sample, counts noverflow and returns
 * STANCE_DELAY_ERR_OVERFLOW; reads older than the oldest sample kept then fail with
 * STANCE_DELAY_ERR_OLD instead of returning wrong values (reads just after it use a
 * stencil shifted towards newer samples: still exact for cubics).
 *
 * Checkpoints. The whole buffer (samples, initial values, counters) goes into a flat
 * array of stance_delay_state_len(d) doubles (a fixed length for a given m and
 * capacity) and back; reads after a restore are bit-identical to reads before.
 *
 * Usage for Eqs 3–4 (two buffers, hmax <= min(tau_fb, tau_trans)):
 *   setup:      push (0, [L, dL/dt] of every muscle) into A (tau_fb) and (0, u) into B
 *               (tau_trans), u from A read at -tau_fb (the initial values);
 *   f(t, y):    lookup(A, t, tau_fb, current L and dL/dt) -> u_fb (Eq 3);
 *               lookup(B, t, tau_trans, u(t)) -> u(t - tau_trans) for Eq 4;
 *   post_step:  push (t, [L, dL/dt]) into A, then (t, u(t)) into B.
 *
 * Memory: the caller's (stance_delay_size bytes, aligned for double, to
 * stance_delay_init) or stance_delay_create/free. Nothing is allocated after init.
 * read() does not modify the buffer, so several readers may share one. */
#ifndef STANCE_DELAY_H
#define STANCE_DELAY_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

enum {
    STANCE_DELAY_OK           = 0,
    STANCE_DELAY_ERR_EMPTY    = -1,   /* read before any push                              */
    STANCE_DELAY_ERR_FUTURE   = -2,   /* read newer than the newest sample (hmax > tau?)   */
    STANCE_DELAY_ERR_OLD      = -3,   /* read older than the samples kept                  */
    STANCE_DELAY_ERR_ORDER    = -4,   /* push with a time not after the newest (not stored) */
    STANCE_DELAY_ERR_OVERFLOW = -5,   /* push had to drop a sample still needed (stored)   */
    STANCE_DELAY_ERR_ARG      = -6    /* bad argument / state array of another shape       */
};

typedef struct stance_delay {
    int    m;            /* signals per sample                                        */
    int    cap;          /* capacity in samples                                       */
    double tau;          /* longest delay read from this buffer (s)                   */
    int    head;         /* slot of the oldest stored sample                          */
    int    count;        /* samples stored                                            */
    long   dropped;      /* samples dropped so far (the first sample is gone if > 0)  */
    long   noverflow;    /* pushes that dropped a still-needed sample                 */
    double *t;           /* sample times (cap), slot (head + k) % cap is the k-th oldest */
    double *v;           /* sample values (cap x m), row per slot                     */
    double *v0;          /* values of the first sample (m): the history before it     */
} stance_delay;

/* samples needed for delay tau with steps no shorter than h_small (tau >= 0, h_small > 0) */
int stance_delay_capacity(double tau, double h_small);

/* bytes for m signals and cap samples (m >= 1, cap >= 4) */
size_t stance_delay_size(int m, int cap);

/* Lay out an empty buffer in mem; NULL on bad arguments. */
stance_delay *stance_delay_init(void *mem, int m, int cap, double tau);
stance_delay *stance_delay_create(int m, int cap, double tau);
void stance_delay_free(stance_delay *d);

/* forget every sample (a new run) */
void stance_delay_clear(stance_delay *d);

/* every stored value, and the history before the first sample, moved to
 * ref + s (value - ref) (ref: m values). Reads are linear in the stored values, so
 * afterwards every read gives ref + s (what it gave before - ref): the history of a
 * deviation from ref, scaled (stability.h). */
void stance_delay_scale(stance_delay *d, const double *ref, double s);

/* store values (m) at time t (after the newest); the first push defines the history
 * before it. Returns STANCE_DELAY_OK, _ERR_ORDER (not stored) or _ERR_OVERFLOW. */
int stance_delay_push(stance_delay *d, double t, const double *values);

/* every signal at time tq into out (m); status as described above */
int stance_delay_read(const stance_delay *d, double tq, double *out);

/* signals at t - delay: delay == 0 copies current (m, the caller's values at t; d may
 * then be NULL), delay > 0 is stance_delay_read(d, t - delay, out). */
int stance_delay_lookup(const stance_delay *d, double t, double delay, const double *current,
                        double *out);

/* newest sample time (-INFINITY if empty) */
double stance_delay_newest(const stance_delay *d);

/* checkpoint: state_len doubles; restore returns 0 or STANCE_DELAY_ERR_ARG if the array
 * was saved from a buffer of another m or capacity */
size_t stance_delay_state_len(const stance_delay *d);
void stance_delay_save(const stance_delay *d, double *state);
int stance_delay_restore(stance_delay *d, const double *state);

#ifdef __cplusplus
}
#endif

#endif
