/* stance — the paper's evaluation measures (include/stance/evaluate/evaluate.h): pure functions
 * of sampled traces, the random baseline with our own xoshiro256**, the Eq 19 fit by
 * Givens QR. */
#include <math.h>
#include <string.h>
#include <strings.h>

#include "stance/base/rng.h"
#include "stance/base/consts.h"
#include "stance/evaluate/evaluate.h"
#include "stance/model/model.h"

#define COVER_EPS 1e-9          /* s: a window end may lie this far outside the samples */

const char *const stance_eval_muscle_abbr[STANCE_EVAL_NMUSCLE] = {
    "ESP", "RFM", "TFL", "TIB", "SOL", "MGS"
};
const char *const stance_eval_muscle_name[STANCE_EVAL_NMUSCLE] = {
    "ercspn_l", "rect_fem_l", "tfl_l", "tib_ant_l", "soleus_l", "med_gas_l"
};

int stance_eval_muscle_index(const char *name)
{
    int k;
    for (k = 0; k < STANCE_EVAL_NMUSCLE; k++)
        if (!strcasecmp(name, stance_eval_muscle_abbr[k]) || !strcmp(name, stance_eval_muscle_name[k]))
            return k;
    return -1;
}

/* ------------------------------------------------------------ traces */

double stance_eval_integral(int n, const double *t, const double *x, double t0, double t1)
{
    double sum = 0.0;
    int k;
    if (n < 2 || !(t1 >= t0) || !(t[0] <= t0 + COVER_EPS) || !(t[n - 1] >= t1 - COVER_EPS))
        return NAN;
    for (k = 0; k + 1 < n; k++) {
        double ta = t[k], tb = t[k + 1], lo, hi, xa, xb, span;
        if (!(tb >= ta)) return NAN;
        lo = ta > t0 ? ta : t0;
        hi = tb < t1 ? tb : t1;
        if (!(hi > lo)) continue;
        if (!isfinite(x[k]) || !isfinite(x[k + 1])) return NAN;
        span = tb - ta;
        /* the interpolant at the clipped ends, then the trapezoid between them */
        xa = x[k] + (x[k + 1] - x[k]) * ((lo - ta) / span);
        xb = x[k] + (x[k + 1] - x[k]) * ((hi - ta) / span);
        sum += 0.5 * (xa + xb) * (hi - lo);
    }
    return sum;
}

double stance_eval_window_mean(int n, const double *t, const double *x, double t0, double t1)
{
    if (!(t1 > t0)) return NAN;
    return stance_eval_integral(n, t, x, t0, t1) / (t1 - t0);
}

double stance_eval_integrated_activation(int n, const double *t, const double *a,
                                         double onset, double *baseline)
{
    const double r0 = onset + STANCE_EVAL_RESP_T0, r1 = onset + STANCE_EVAL_RESP_T1;
    double base = stance_eval_window_mean(n, t, a, onset + STANCE_EVAL_BASE_T0,
                                          onset + STANCE_EVAL_BASE_T1);
    if (baseline) *baseline = base;
    /* ∫ (a − a_base) = ∫ a − a_base (r1 − r0) */
    return stance_eval_integral(n, t, a, r0, r1) - base * (r1 - r0);
}

/* ------------------------------------------------------------ vectors */

int stance_eval_normalize_max(int n, const double *x, double *out)
{
    double mx = 0.0;
    int k, bad = 0;
    for (k = 0; k < n; k++) {
        if (!isfinite(x[k])) bad = 1;
        else if (x[k] > mx) mx = x[k];
    }
    if (bad || !(mx > 0)) {
        for (k = 0; k < n; k++) out[k] = NAN;
        return -1;
    }
    for (k = 0; k < n; k++) out[k] = x[k] > 0 ? x[k] / mx : 0.0;
    return 0;
}

void stance_eval_to_signed(int n, const double *unit, double *out)
{
    int k;
    for (k = 0; k < n; k++) out[k] = 2.0 * unit[k] - 1.0;
}

double stance_eval_cosine(int n, const double *a, const double *b)
{
    double ab = 0.0, aa = 0.0, bb = 0.0, c;
    int k;
    for (k = 0; k < n; k++) {
        ab += a[k] * b[k];
        aa += a[k] * a[k];
        bb += b[k] * b[k];
    }
    if (!(aa > 0) || !(bb > 0) || !isfinite(ab) || !isfinite(aa) || !isfinite(bb)) return NAN;
    c = ab / (sqrt(aa) * sqrt(bb));
    /* rounding may carry |c| a hair past 1 */
    if (c > 1.0) c = 1.0;
    if (c < -1.0) c = -1.0;
    return c;
}

int stance_eval_argmax(int n, const double *x)
{
    int k, best = -1;
    for (k = 0; k < n; k++)
        if (isfinite(x[k]) && (best < 0 || x[k] > x[best])) best = k;
    return best;
}

double stance_eval_resultant(const double w[STANCE_EVAL_NDIR], int *half)
{
    const double deg = STANCE_PI / 180.0;
    double sx = 0.0, sy = 0.0, ang, scale = 0.0;
    int k;
    for (k = 0; k < STANCE_EVAL_NDIR; k++) {
        double th = STANCE_EVAL_DIR_STEP * k * deg;
        if (!isfinite(w[k])) {
            if (half) *half = -1;
            return NAN;
        }
        sx += w[k] * cos(th);
        sy += w[k] * sin(th);
        scale += fabs(w[k]);
    }
    if (!(hypot(sx, sy) > 1e-12 * scale) || !(scale > 0)) {
        if (half) *half = -1;
        return NAN;
    }
    ang = atan2(sy, sx) / deg;
    if (ang < 0) ang += 360.0;
    if (ang >= 360.0) ang -= 360.0;
    if (half) {
        /* nearest axis; exact diagonals go to the sagittal axis (forward/backward) */
        int q = (int)floor(ang / 90.0 + 0.5) % 4;
        double off = fabs(ang - 90.0 * floor(ang / 90.0));
        if (fabs(off - 45.0) < 1e-9) q = (ang < 180.0) ? 1 : 3;
        *half = 90 * q;
    }
    return ang;
}

const char *stance_eval_half_name(int half_deg)
{
    switch (half_deg) {
    case 0:   return "rightward";
    case 90:  return "forward";
    case 180: return "leftward";
    case 270: return "backward";
    default:  return "?";
    }
}

int stance_eval_random_baseline(int n, const double *v, long ntrial, uint64_t seed,
                                double *mean, double *sd)
{
    stance_rng rng;
    double vv = 0.0, m = 0.0, m2 = 0.0;
    long i;
    int k;
    *mean = *sd = NAN;
    if (n < 1 || ntrial < 2) return -1;
    for (k = 0; k < n; k++) vv += v[k] * v[k];
    if (!(vv > 0) || !isfinite(vv)) return -1;
    stance_rng_seed(&rng, seed);
    /* Welford's running mean and sum of squared deviations */
    for (i = 0; i < ntrial; i++) {
        double rv = 0.0, rr = 0.0, c, dlt;
        for (k = 0; k < n; k++) {
            double x = 2.0 * stance_rng_uniform(&rng) - 1.0;
            rv += x * v[k];
            rr += x * x;
        }
        c = rr > 0 ? rv / (sqrt(rr) * sqrt(vv)) : 0.0;
        dlt = c - m;
        m += dlt / (double)(i + 1);
        m2 += dlt * (c - m);
    }
    *mean = m;
    *sd = sqrt(m2 / (double)(ntrial - 1));
    return 0;
}

double stance_normal_cdf(double z)
{
    return 0.5 * erfc(-z / sqrt(2.0));
}

double stance_eval_cdf(double s, double mean, double sd)
{
    if (!(sd > 0) || !isfinite(s) || !isfinite(mean) || !isfinite(sd)) return NAN;
    return stance_normal_cdf((s - mean) / sd);
}

/* ------------------------------------------------------------ passive stiffness */

double stance_eval_passive_torque(int n, const double *f0, const double *a_ff,
                                  const double *fl, const double *fv, const double *fpe,
                                  const double *arm)
{
    double T = 0.0;
    int i;
    for (i = 0; i < n; i++) {
        if (arm[i] == 0.0) continue;
        T += f0[i] * (a_ff[i] * fl[i] * fv[i] + fpe[i]) * arm[i];
    }
    return T;
}

double stance_eval_ff_activation(double u_ff, double a_min)
{
    double a = u_ff;
    if (a > 1.0) a = 1.0;
    if (!(a >= a_min)) a = a_min;
    return a;
}

int stance_eval_lsq4(int n, const double *x0, const double *x1, const double *x2,
                     const double *y, double coef[4], double *rms)
{
    const double *col[3];
    double scale[4], R[4][5], ss = 0.0;
    int i, j, k;
    col[0] = x0;
    col[1] = x1;
    col[2] = x2;
    for (j = 0; j < 4; j++) coef[j] = NAN;
    if (rms) *rms = NAN;
    if (n < 4) return -1;
    /* column scales: the largest magnitude of each regressor (1 for the constant) */
    for (j = 0; j < 3; j++) {
        scale[j] = 0.0;
        for (i = 0; i < n; i++) {
            if (!isfinite(col[j][i]) || !isfinite(y[i])) return -1;
            if (fabs(col[j][i]) > scale[j]) scale[j] = fabs(col[j][i]);
        }
        if (!(scale[j] > 0)) return -1;
    }
    scale[3] = 1.0;
    /* R (4 x 4 upper triangular) and Q^T y (column 4), built row by row with Givens
     * rotations; ss collects the squared residual the rotations push out */
    memset(R, 0, sizeof R);
    for (i = 0; i < n; i++) {
        double row[5];
        for (j = 0; j < 3; j++) row[j] = col[j][i] / scale[j];
        row[3] = 1.0;
        row[4] = y[i];
        for (j = 0; j < 4; j++) {
            double a = R[j][j], b = row[j], r, c, s;
            if (b == 0.0) continue;
            r = hypot(a, b);
            c = a / r;
            s = b / r;
            for (k = j; k < 5; k++) {
                double p = R[j][k], q = row[k];
                R[j][k] = c * p + s * q;
                row[k] = -s * p + c * q;
            }
        }
        ss += row[4] * row[4];
    }
    for (j = 0; j < 4; j++)
        if (!(fabs(R[j][j]) > 1e-12 * sqrt((double)n))) return -1;
    /* back substitution */
    for (j = 3; j >= 0; j--) {
        double v = R[j][4];
        for (k = j + 1; k < 4; k++) v -= R[j][k] * coef[k];
        coef[j] = v / R[j][j];
    }
    for (j = 0; j < 4; j++) coef[j] /= scale[j];
    if (rms) *rms = sqrt(ss / (double)n);
    return 0;
}

int stance_eval_fit_passive(int n, const double *theta, const double *dtheta,
                            const double *ddtheta, const double *torque, double kbic[4],
                            double *rms)
{
    double c[4];
    int st = stance_eval_lsq4(n, theta, dtheta, ddtheta, torque, c, rms), j;
    /* the fit of T; the restoring torque −T has the opposite coefficients */
    for (j = 0; j < 4; j++) kbic[j] = -c[j] + 0.0;
    return st;
}

double stance_eval_relative_stiffness(double k_per_rad, double mass, double g, double h)
{
    double c = mass * g * h;
    if (!(c > 0)) return NAN;
    return 2.0 * k_per_rad / c;
}

/* is body b in the subtree of body root (root included) */
static int in_subtree(const stance_model *m, int b, int root)
{
    while (b > 0) {
        if (b == root) return 1;
        b = m->body_parent[b];
    }
    return b == root;
}

int stance_eval_above_ankle(const stance_model *m, const stance_data *d, double *mass,
                            double *height)
{
    static const char *const ankle[2] = { "ankle_angle_r", "ankle_angle_l" };
    int foot[2], s, b;
    double msum = 0.0, ankle_y = 0.0, com[3], vcom[3];
    *mass = *height = NAN;
    for (s = 0; s < 2; s++) {
        int c = stance_coord_index(m, ankle[s]);
        if (c < 0) return -1;
        foot[s] = m->coord_joint[c];
        if (foot[s] <= 0) return -1;
        ankle_y += 0.5 * d->xpos[foot[s]][1];
    }
    for (b = 1; b < m->nbody; b++)
        if (!in_subtree(m, b, foot[0]) && !in_subtree(m, b, foot[1])) msum += m->body_mass[b];
    if (!(msum > 0)) return -1;
    stance_com(m, d, com, vcom);
    *mass = msum;
    *height = com[1] - ankle_y;
    return 0;
}
