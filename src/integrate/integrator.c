/* stance — ODE integration: semi-implicit Euler, RK4, Runge–Kutta–Merson, Dormand–Prince
 * 5(4), the Rosenbrock W-method ROS2, with error-controlled step size for the last
 * three. See stance/integrate/integrator.h. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "stance/integrate/integrator.h"

#define STATE_MAGIC 73111.0         /* first entry of a saved integrator state */
#define STATE_HEAD  10              /* doubles before the two n-vectors        */

/* a block of n doubles, rounded so every array stays aligned for double */
static size_t vec_bytes(int n)
{
    return (size_t)n * sizeof(double);
}

static size_t head_bytes(void)
{
    size_t s = sizeof(stance_integrator), a = sizeof(double);
    return (s + a - 1) / a * a;
}

size_t stance_integrator_size(int n)
{
    if (n < 1) return 0;
    /* 7 stages, ytmp, ynew, atol_scale, yold */
    return head_bytes() + 11 * vec_bytes(n);
}

stance_integrator *stance_integrator_init(void *mem, int n)
{
    stance_integrator *it = mem;
    double *p;
    int i;
    if (!mem || n < 1) return NULL;
    memset(mem, 0, stance_integrator_size(n));
    p = (double *)((char *)mem + head_bytes());
    it->n = n;
    it->method = STANCE_INT_DOPRI5;
    it->adaptive = 1;
    it->h = 0.0;
    it->hmin = 0.0;
    it->hmax = INFINITY;
    it->npos = 0;
    it->rtol = 1e-6;
    it->atol = 1e-6;
    it->use_max_norm = 0;
    it->safety = 0.9;
    it->fac_min = 0.2;
    it->fac_max = 5.0;
    it->pi_beta = 0.0;
    it->err_old = 1e-4;
    for (i = 0; i < 7; i++) it->k[i] = p + (size_t)i * (size_t)n;
    it->ytmp = p + (size_t)7 * (size_t)n;
    it->ynew = p + (size_t)8 * (size_t)n;
    it->atol_scale = p + (size_t)9 * (size_t)n;
    it->yold = p + (size_t)10 * (size_t)n;
    for (i = 0; i < n; i++) it->atol_scale[i] = 1.0;
    it->status = STANCE_INT_OK;
    it->t_fail = NAN;
    it->fsal_valid = 0;
    it->t_fsal = NAN;
    it->dense_valid = 0;
    return it;
}

stance_integrator *stance_integrator_create(int n)
{
    void *mem;
    if (n < 1) return NULL;
    mem = malloc(stance_integrator_size(n));
    if (!mem) return NULL;
    return stance_integrator_init(mem, n);
}

void stance_integrator_free(stance_integrator *it)
{
    free(it);
}

void stance_integrator_reset(stance_integrator *it)
{
    it->fsal_valid = 0;
    it->t_fsal = NAN;
    it->err_old = 1e-4;
    it->dense_valid = 0;
}

void stance_integrator_reset_stats(stance_integrator *it)
{
    it->naccept = it->nreject = it->nfailed_eval = it->nfev = it->nwprep = 0;
}

/* ---- evaluation ---------------------------------------------------------------- */

/* evaluation outcome: 0 ok; else a status, with *hard = 1 if no retry may help */
static int eval(stance_integrator *it, double t, const double *y, double *dy, int *hard)
{
    int r, i, n = it->n;
    it->nfev++;
    r = it->f(it->ctx, t, y, dy);
    if (r != 0) {
        *hard = r < 0;
        it->t_fail = t;
        return STANCE_INT_FAIL_F;
    }
    for (i = 0; i < n; i++)
        if (!isfinite(dy[i])) {
            *hard = 0;
            it->t_fail = t;
            return STANCE_INT_FAIL_NAN;
        }
    return 0;
}

static int all_finite(int n, const double *v)
{
    int i;
    for (i = 0; i < n; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

/* norm of v_i / (atol atol_scale_i + rtol max(|a_i|, |b_i|)) */
static double scaled_norm(const stance_integrator *it, const double *v, const double *a,
                          const double *b)
{
    double s = 0.0, mx = 0.0;
    int i, n = it->n;
    for (i = 0; i < n; i++) {
        double sc, r, ya = fabs(a[i]), yb = fabs(b[i]);
        if (v[i] == 0.0) continue;
        sc = it->atol * it->atol_scale[i] + it->rtol * (ya > yb ? ya : yb);
        r = sc > 0.0 ? fabs(v[i]) / sc : INFINITY;
        if (it->use_max_norm) { if (r > mx || r != r) mx = r; }
        else s += r * r;
    }
    return it->use_max_norm ? mx : sqrt(s / n);
}

/* ---- one trial step of each method: ynew from (t, y) with step h ------------------ */
/* k[0] holds f(t, y) on entry for MERSON and DOPRI5. Returns 0 or an eval status.     */

static int trial_euler_si(stance_integrator *it, double t, const double *y, double h, int *hard)
{
    double *k0 = it->k[0], *k1 = it->k[1], *yn = it->ynew;
    int i, n = it->n, np = it->npos, rc;
    if ((rc = eval(it, t, y, k0, hard))) return rc;
    /* velocities: explicit Euler from y_n */
    for (i = 0; i < np; i++) yn[i] = y[i];
    for (i = np; i < n; i++) yn[i] = y[i] + h * k0[i];
    if (np == 0) return 0;
    /* mechanical systems: d(position i)/dt is velocity component np + i, so the
     * positions follow from the new velocities without a second evaluation */
    if (it->pos_rate_is_vel && 2 * np <= n) {
        for (i = 0; i < np; i++) yn[i] = y[i] + h * yn[np + i];
        return 0;
    }
    /* positions: with the derivative at (positions_n, velocities_{n+1}) */
    if ((rc = eval(it, t, yn, k1, hard))) return rc;
    for (i = 0; i < np; i++) yn[i] = y[i] + h * k1[i];
    return 0;
}

static int trial_rk4(stance_integrator *it, double t, const double *y, double h, int *hard)
{
    double **k = it->k, *yt = it->ytmp, *yn = it->ynew, h2 = 0.5 * h, h6 = h / 6.0;
    int i, n = it->n, rc;
    if ((rc = eval(it, t, y, k[0], hard))) return rc;
    for (i = 0; i < n; i++) yt[i] = y[i] + h2 * k[0][i];
    if ((rc = eval(it, t + h2, yt, k[1], hard))) return rc;
    for (i = 0; i < n; i++) yt[i] = y[i] + h2 * k[1][i];
    if ((rc = eval(it, t + h2, yt, k[2], hard))) return rc;
    for (i = 0; i < n; i++) yt[i] = y[i] + h * k[2][i];
    if ((rc = eval(it, t + h, yt, k[3], hard))) return rc;
    for (i = 0; i < n; i++)
        yn[i] = y[i] + h6 * (k[0][i] + 2.0 * (k[1][i] + k[2][i]) + k[3][i]);
    return 0;
}

/* Merson: error estimate into ytmp after the last stage */
static int trial_merson(stance_integrator *it, double t, const double *y, double h, int *hard)
{
    double **k = it->k, *yt = it->ytmp, *yn = it->ynew;
    const double h3 = h / 3.0, h6 = h / 6.0, h8 = 0.125 * h, h30 = h / 30.0;
    int i, n = it->n, rc;
    for (i = 0; i < n; i++) yt[i] = y[i] + h3 * k[0][i];
    if ((rc = eval(it, t + h3, yt, k[1], hard))) return rc;
    for (i = 0; i < n; i++) yt[i] = y[i] + h6 * (k[0][i] + k[1][i]);
    if ((rc = eval(it, t + h3, yt, k[2], hard))) return rc;
    for (i = 0; i < n; i++) yt[i] = y[i] + h8 * (k[0][i] + 3.0 * k[2][i]);
    if ((rc = eval(it, t + 0.5 * h, yt, k[3], hard))) return rc;
    for (i = 0; i < n; i++) yt[i] = y[i] + h * (0.5 * k[0][i] - 1.5 * k[2][i] + 2.0 * k[3][i]);
    if ((rc = eval(it, t + h, yt, k[4], hard))) return rc;
    for (i = 0; i < n; i++) {
        yn[i] = y[i] + h6 * (k[0][i] + 4.0 * k[3][i] + k[4][i]);
        yt[i] = h30 * (2.0 * k[0][i] - 9.0 * k[2][i] + 8.0 * k[3][i] - k[4][i]);
    }
    return 0;
}

/* Dormand–Prince 5(4) coefficients */
#define DP_C2 (1.0 / 5.0)
#define DP_C3 (3.0 / 10.0)
#define DP_C4 (4.0 / 5.0)
#define DP_C5 (8.0 / 9.0)
#define DP_A21 (1.0 / 5.0)
#define DP_A31 (3.0 / 40.0)
#define DP_A32 (9.0 / 40.0)
#define DP_A41 (44.0 / 45.0)
#define DP_A42 (-56.0 / 15.0)
#define DP_A43 (32.0 / 9.0)
#define DP_A51 (19372.0 / 6561.0)
#define DP_A52 (-25360.0 / 2187.0)
#define DP_A53 (64448.0 / 6561.0)
#define DP_A54 (-212.0 / 729.0)
#define DP_A61 (9017.0 / 3168.0)
#define DP_A62 (-355.0 / 33.0)
#define DP_A63 (46732.0 / 5247.0)
#define DP_A64 (49.0 / 176.0)
#define DP_A65 (-5103.0 / 18656.0)
#define DP_B1 (35.0 / 384.0)
#define DP_B3 (500.0 / 1113.0)
#define DP_B4 (125.0 / 192.0)
#define DP_B5 (-2187.0 / 6784.0)
#define DP_B6 (11.0 / 84.0)
/* b - bhat (the order-4 solution), for the error estimate */
#define DP_E1 (71.0 / 57600.0)
#define DP_E3 (-71.0 / 16695.0)
#define DP_E4 (71.0 / 1920.0)
#define DP_E5 (-17253.0 / 339200.0)
#define DP_E6 (22.0 / 525.0)
#define DP_E7 (-1.0 / 40.0)

/* DOPRI5: k[6] = f(t + h, ynew) (the next step's k[0]); error estimate into ytmp */
static int trial_dopri5(stance_integrator *it, double t, const double *y, double h, int *hard)
{
    double **k = it->k, *yt = it->ytmp, *yn = it->ynew;
    int i, n = it->n, rc;
    for (i = 0; i < n; i++) yt[i] = y[i] + h * (DP_A21 * k[0][i]);
    if ((rc = eval(it, t + DP_C2 * h, yt, k[1], hard))) return rc;
    for (i = 0; i < n; i++) yt[i] = y[i] + h * (DP_A31 * k[0][i] + DP_A32 * k[1][i]);
    if ((rc = eval(it, t + DP_C3 * h, yt, k[2], hard))) return rc;
    for (i = 0; i < n; i++)
        yt[i] = y[i] + h * (DP_A41 * k[0][i] + DP_A42 * k[1][i] + DP_A43 * k[2][i]);
    if ((rc = eval(it, t + DP_C4 * h, yt, k[3], hard))) return rc;
    for (i = 0; i < n; i++)
        yt[i] = y[i] + h * (DP_A51 * k[0][i] + DP_A52 * k[1][i] + DP_A53 * k[2][i]
                            + DP_A54 * k[3][i]);
    if ((rc = eval(it, t + DP_C5 * h, yt, k[4], hard))) return rc;
    for (i = 0; i < n; i++)
        yt[i] = y[i] + h * (DP_A61 * k[0][i] + DP_A62 * k[1][i] + DP_A63 * k[2][i]
                            + DP_A64 * k[3][i] + DP_A65 * k[4][i]);
    if ((rc = eval(it, t + h, yt, k[5], hard))) return rc;
    for (i = 0; i < n; i++)
        yn[i] = y[i] + h * (DP_B1 * k[0][i] + DP_B3 * k[2][i] + DP_B4 * k[3][i]
                            + DP_B5 * k[4][i] + DP_B6 * k[5][i]);
    if ((rc = eval(it, t + h, yn, k[6], hard))) return rc;
    for (i = 0; i < n; i++)
        yt[i] = h * (DP_E1 * k[0][i] + DP_E3 * k[2][i] + DP_E4 * k[3][i]
                     + DP_E5 * k[4][i] + DP_E6 * k[5][i] + DP_E7 * k[6][i]);
    return 0;
}

#define ROS2_GAMMA (1.0 + 0.70710678118654752440)   /* 1 + 1/sqrt(2) */

/* W solve in place; a failure counts like a failed evaluation at t */
static int w_solve(stance_integrator *it, double t, double *v, int *hard)
{
    if (!it->w_solve) return 0;
    if (it->w_solve(it->ctx, v) != 0) {
        *hard = 0;
        it->t_fail = t;
        return STANCE_INT_FAIL_F;
    }
    return 0;
}

/* ROS2 (integrator.h); k[0] = f(t, y) on entry; k[1], k[2] the stages, k[3] df/dt;
 * error estimate into ytmp */
static int all_finite(int n, const double *v);

static int trial_ros2(stance_integrator *it, double t, const double *y, double h, int *hard)
{
    double **k = it->k, *yt = it->ytmp, *yn = it->ynew, *k1 = k[1], *k2 = k[2], *ft = k[3];
    const double gh = ROS2_GAMMA * h;
    size_t bytes = (size_t)it->n * sizeof *y;
    int i, n = it->n, rc;
    memset(ft, 0, bytes);
    if (it->w_prepare && it->w_solve) {
        it->nwprep++;
        if (it->w_prepare(it->ctx, t, y, gh, ft) != 0 || !all_finite(n, ft)) {
            *hard = 0;
            it->t_fail = t;
            return STANCE_INT_FAIL_F;
        }
    }
    for (i = 0; i < n; i++) k1[i] = k[0][i] + gh * ft[i];
    if ((rc = w_solve(it, t, k1, hard))) return rc;
    for (i = 0; i < n; i++) yt[i] = y[i] + h * k1[i];
    if ((rc = eval(it, t + h, yt, k2, hard))) return rc;
    for (i = 0; i < n; i++) k2[i] -= 2.0 * k1[i] + gh * ft[i];
    if ((rc = w_solve(it, t + h, k2, hard))) return rc;
    for (i = 0; i < n; i++) {
        yn[i] = y[i] + h * (1.5 * k1[i] + 0.5 * k2[i]);
        yt[i] = 0.5 * h * (k1[i] + k2[i]);
    }
    return 0;
}

/* ROS34PW2 (Rang & Angermann 2005, BIT 45: 761-787, table of "ROS34PW2"), in the
 * notation of Hairer & Wanner (Solving ODEs II, IV.7):
 *     (I - gamma h J) k_i = h f(t + alpha_i h, y + sum_j a_ij k_j)
 *                           + h J sum_{j<i} gamma_ij k_j + gamma_i h^2 f_t
 *     y1 = y + sum_i b_i k_i,  embedded y1^ = y + sum_i bh_i k_i (order 2)
 * alpha_i = sum_j a_ij, gamma_i = gamma + sum_{j<i} gamma_ij. A W-method: order 3 for
 * any J; stiffly accurate (b is the last row of A + Gamma), L-stable with the exact J. */
#define R3_GAMMA 0.435866521508459
static const double R3_A[4][4] = {
    { 0, 0, 0, 0 },
    { 0.87173304301691801, 0, 0, 0 },
    { 0.84457060015369423, -0.11299064236484185, 0, 0 },
    { 0, 0, 1, 0 } };
static const double R3_G[4][4] = {      /* gamma_ij below the diagonal */
    { 0, 0, 0, 0 },
    { -0.87173304301691801, 0, 0, 0 },
    { -0.90338057013044082, 0.054180672388095326, 0, 0 },
    { 0.24212380706095346, -1.2232505839045147, 0.54526025533510214, 0 } };
static const double R3_B[4] = { 0.24212380706095346, -1.2232505839045147,
                                1.5452602553351020, 0.435866521508459 };
static const double R3_BH[4] = { 0.37810903145819369, -0.096042292212423178, 0.5,
                                 0.2179332607542295 };

/* The method in the variables u_i = sum_{j<=i} Gamma_ij k_j (Gamma = the gamma_ij with
 * gamma on the diagonal), which need only W solves and no product with J: with
 * G = Gamma^-1,
 *     W u_i = gamma (h f(t + alpha_i h, y + sum_j ap_ij u_j) - sum_{j<i} G_ij u_j
 *                    + gamma_i h^2 f_t),   W = I - gamma h J,
 *     ap = A G,  y1 = y + sum_i m_i u_i,  m = b G, mh = bh G.
 * Computed once from the table above (the same operations every time: same bits). */
typedef struct {
    double ap[4][4], g[4][4], m[4], mh[4], alpha[4], gsum[4];
} ros3_table;

static void ros3_table_make(ros3_table *T)
{
    double Gm[4][4] = { { 0 } }, Ginv[4][4] = { { 0 } };
    int i, j, k;
    for (i = 0; i < 4; i++) {
        for (j = 0; j < i; j++) Gm[i][j] = R3_G[i][j];
        Gm[i][i] = R3_GAMMA;
    }
    /* inverse of the lower-triangular Gamma, column by column */
    for (j = 0; j < 4; j++)
        for (i = j; i < 4; i++) {
            double s = i == j ? 1.0 : 0.0;
            for (k = j; k < i; k++) s -= Gm[i][k] * Ginv[k][j];
            Ginv[i][j] = s / Gm[i][i];
        }
    for (i = 0; i < 4; i++) {
        T->alpha[i] = 0.0;
        T->gsum[i] = R3_GAMMA;
        for (j = 0; j < 4; j++) {
            double s = 0.0;
            for (k = 0; k < 4; k++) s += R3_A[i][k] * Ginv[k][j];
            T->ap[i][j] = s;
            T->g[i][j] = Ginv[i][j];
            T->alpha[i] += R3_A[i][j];
            if (j < i) T->gsum[i] += R3_G[i][j];
        }
    }
    for (j = 0; j < 4; j++) {
        double s = 0.0, sh = 0.0;
        for (k = 0; k < 4; k++) {
            s += R3_B[k] * Ginv[k][j];
            sh += R3_BH[k] * Ginv[k][j];
        }
        T->m[j] = s;
        T->mh[j] = sh;
    }
}

/* ROS34PW2: k[0] = f(t, y) on entry; u_1..u_4 in k[1..4], df/dt in k[5]; error
 * estimate into ytmp */
static int trial_ros3(stance_integrator *it, double t, const double *y, double h, int *hard)
{
    ros3_table T;
    double **k = it->k, *yt = it->ytmp, *yn = it->ynew, *ft = k[5];
    const double gh = R3_GAMMA * h;
    int i, j, s, n = it->n, rc;
    ros3_table_make(&T);      /* ~200 flops: cheaper than sharing it between threads */
    memset(ft, 0, (size_t)n * sizeof *ft);
    if (it->w_prepare && it->w_solve) {
        it->nwprep++;
        if (it->w_prepare(it->ctx, t, y, gh, ft) != 0 || !all_finite(n, ft)) {
            *hard = 0;
            it->t_fail = t;
            return STANCE_INT_FAIL_F;
        }
    }
    for (s = 0; s < 4; s++) {
        double *u = k[1 + s];
        const double ts = t + T.alpha[s] * h, cft = T.gsum[s] * h * h;
        if (s == 0) {
            memcpy(u, k[0], (size_t)n * sizeof *u);
        } else {
            for (i = 0; i < n; i++) {
                double v = y[i];
                for (j = 0; j < s; j++) v += T.ap[s][j] * k[1 + j][i];
                yt[i] = v;
            }
            if ((rc = eval(it, ts, yt, u, hard))) return rc;
        }
        for (i = 0; i < n; i++) {
            double v = h * u[i] + cft * ft[i];
            for (j = 0; j < s; j++) v -= T.g[s][j] * k[1 + j][i];
            u[i] = R3_GAMMA * v;
        }
        if ((rc = w_solve(it, ts, u, hard))) return rc;
    }
    for (i = 0; i < n; i++) {
        double v = y[i], e = 0.0;
        for (j = 0; j < 4; j++) {
            v += T.m[j] * k[1 + j][i];
            e += (T.m[j] - T.mh[j]) * k[1 + j][i];
        }
        yn[i] = v;
        yt[i] = e;
    }
    return 0;
}

static int trial(stance_integrator *it, double t, const double *y, double h, int *hard)
{
    it->dense_valid = 0;      /* the stages are about to be overwritten */
    switch (it->method) {
    case STANCE_INT_EULER_SI: return trial_euler_si(it, t, y, h, hard);
    case STANCE_INT_RK4:      return trial_rk4(it, t, y, h, hard);
    case STANCE_INT_MERSON:   return trial_merson(it, t, y, h, hard);
    case STANCE_INT_ROS2:     return trial_ros2(it, t, y, h, hard);
    case STANCE_INT_ROS3:     return trial_ros3(it, t, y, h, hard);
    default:                  return trial_dopri5(it, t, y, h, hard);
    }
}

/* ---- stepping ------------------------------------------------------------------- */

static int fail(stance_integrator *it, int status)
{
    it->fsal_valid = 0;
    it->dense_valid = 0;
    it->status = status;
    return status;
}

/* accept ynew at time tn */
static void accept(stance_integrator *it, double *t, double *y, double tn)
{
    int n = it->n;
    if (it->method == STANCE_INT_DOPRI5 || it->method == STANCE_INT_ROS3) {
        /* the step's start, for the dense output */
        memcpy(it->yold, y, (size_t)n * sizeof *y);
        it->t_old = *t;
        it->h_old = tn - *t;
    }
    memcpy(y, it->ynew, (size_t)n * sizeof *y);
    *t = tn;
    it->naccept++;
    if (it->method == STANCE_INT_DOPRI5) {
        /* FSAL: the last stage is f at the new (t, y); k[6] keeps the step's first */
        double *s = it->k[0];
        it->k[0] = it->k[6];
        it->k[6] = s;
        it->fsal_valid = 1;
        it->t_fsal = tn;
        it->dense_valid = 1;
    } else if (it->method == STANCE_INT_ROS3) {
        /* f at the new (t, y): the next step's first stage (a Rosenbrock method's first
         * stage does not depend on h, so it serves whatever step comes next) and the
         * end slope of the dense output; k[6] keeps the step's first. A failure here is
         * left to the next step's first stage to meet and report. */
        int hard = 0;
        double *s = it->k[6];
        if (eval(it, tn, y, s, &hard) == 0) {
            it->k[6] = it->k[0];
            it->k[0] = s;
            it->fsal_valid = 1;
            it->t_fsal = tn;
            it->dense_valid = 1;
        } else {
            it->fsal_valid = 0;
            it->t_fail = NAN;
        }
    } else {
        it->fsal_valid = 0;
    }
    it->status = STANCE_INT_OK;
}

/* k[0] = f(t, y), reusing the FSAL derivative when it is for this very (t, y) */
static int first_stage(stance_integrator *it, double t, const double *y, int *hard)
{
    size_t bytes = (size_t)it->n * sizeof *y;
    if ((it->method == STANCE_INT_DOPRI5 || it->method == STANCE_INT_ROS3) && it->fsal_valid
        && it->t_fsal == t
        && memcmp(it->ynew, y, bytes) == 0)
        return 0;
    it->fsal_valid = 0;
    return eval(it, t, y, it->k[0], hard);
}

/* starting step (Hairer, Nørsett & Wanner, Solving ODEs I, II.4), k[0] = f(t, y) */
static double initial_step(stance_integrator *it, double t, const double *y, double hcap,
                           int order)
{
    double d0, d1, d2, h0, h1, dm, *y1 = it->ytmp, *f1 = it->k[1];
    int i, n = it->n, hard = 0;
    d0 = scaled_norm(it, y, y, y);
    d1 = scaled_norm(it, it->k[0], y, y);
    h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    if (!(h0 > 0.0) || !isfinite(h0)) h0 = 1e-6;
    if (h0 > hcap) h0 = hcap;
    for (i = 0; i < n; i++) y1[i] = y[i] + h0 * it->k[0][i];
    if (eval(it, t + h0, y1, f1, &hard) != 0) {
        it->t_fail = NAN;     /* the real steps will meet (and report) the trouble */
        return h0;
    }
    for (i = 0; i < n; i++) f1[i] -= it->k[0][i];
    d2 = scaled_norm(it, f1, y, y) / h0;
    dm = d1 > d2 ? d1 : d2;
    h1 = dm <= 1e-15 ? (h0 * 1e-3 > 1e-6 ? h0 * 1e-3 : 1e-6) : pow(0.01 / dm, 1.0 / (order + 1));
    if (!isfinite(h1)) h1 = h0;
    return 100.0 * h0 < h1 ? 100.0 * h0 : h1;
}

static int step_fixed(stance_integrator *it, double *t, double *y, double t_limit)
{
    double h = it->h, remain = t_limit - *t, tn;
    int hard = 0, rc, land = 0;
    if (!(h > 0.0)) return fail(it, STANCE_INT_FAIL_ARG);
    if (h > it->hmax) h = it->hmax;
    /* land exactly on t_limit (never with a step longer than hmax); when the rest is
     * less than two steps, share it between the two so no sliver step is left */
    if (remain <= h * (1.0 + 1e-8) && remain <= it->hmax) { h = remain; land = 1; }
    else if (remain < 2.0 * h) h = 0.5 * remain;
    if (it->method == STANCE_INT_MERSON || it->method == STANCE_INT_DOPRI5
        || it->method == STANCE_INT_ROS2 || it->method == STANCE_INT_ROS3)
        if ((rc = first_stage(it, *t, y, &hard))) return fail(it, rc);
    if ((rc = trial(it, *t, y, h, &hard))) return fail(it, rc);
    tn = land ? t_limit : *t + h;
    if (!all_finite(it->n, it->ynew)) {
        it->t_fail = tn;
        return fail(it, STANCE_INT_FAIL_NAN);
    }
    accept(it, t, y, tn);
    return STANCE_INT_OK;
}

static int step_adaptive(stance_integrator *it, double *t, double *y, double t_limit)
{
    /* order of the error estimate */
    const int q = it->method == STANCE_INT_MERSON ? 3 : it->method == STANCE_INT_ROS2 ? 1
                : it->method == STANCE_INT_ROS3 ? 2 : 4;
    const double expo = -1.0 / (q + 1);
    double t0 = *t, hmin, h, remain = t_limit - t0, fac;
    int hard = 0, rc, rejected = 0;

    hmin = 64.0 * DBL_EPSILON * (fabs(t0) > 1.0 ? fabs(t0) : 1.0);
    if (it->hmin > hmin) hmin = it->hmin;
    if ((rc = first_stage(it, t0, y, &hard))) return fail(it, rc);

    h = it->h;
    if (!(h > 0.0)) {
        double cap = it->hmax < remain ? it->hmax : remain;
        h = initial_step(it, t0, y, cap, q + 1);
    }
    if (h > it->hmax) h = it->hmax;
    if (h < hmin) h = hmin;

    for (;;) {
        double h_planned = h, err, tn;
        int land = 0;
        if (h * 1.01 >= remain && remain <= it->hmax) { h = remain; land = 1; }
        else if (remain < 2.0 * h) h = 0.5 * remain;   /* no sliver step before t_limit */
        tn = land ? t_limit : t0 + h;
        rc = trial(it, t0, y, h, &hard);
        if (rc == 0) {
            err = scaled_norm(it, it->ytmp, y, it->ynew);
            if (!isfinite(err) || !all_finite(it->n, it->ynew)) {
                rc = STANCE_INT_FAIL_NAN;
                it->t_fail = tn;
            }
        }
        if (rc != 0) {
            /* failed evaluation: retry with a quarter of the step, down to hmin */
            if (hard) return fail(it, rc);
            it->nreject++;
            it->nfailed_eval++;
            if (h <= hmin) return fail(it, rc);
            h *= 0.25;
            if (h < hmin) h = hmin;
            rejected = 1;
            continue;
        }
        if (err <= 1.0) {
            if (it->pi_beta > 0.0) {
                fac = err > 0.0 ? it->safety * pow(err, expo + 0.75 * it->pi_beta)
                                  * pow(it->err_old, it->pi_beta) : it->fac_max;
                it->err_old = err > 1e-4 ? err : 1e-4;
            } else {
                fac = err > 0.0 ? it->safety * pow(err, expo) : it->fac_max;
            }
            if (fac > it->fac_max) fac = it->fac_max;
            if (fac < it->fac_min) fac = it->fac_min;
            if (rejected && fac > 1.0) fac = 1.0;
            fac *= h;
            /* a step cut short to land on t_limit keeps the step it had planned */
            if (land && !rejected && fac < h_planned) fac = h_planned;
            it->h = fac < it->hmax ? fac : it->hmax;
            accept(it, t, y, tn);
            return STANCE_INT_OK;
        }
        /* error test failed */
        it->nreject++;
        if (h <= hmin) {
            it->t_fail = t0;
            return fail(it, STANCE_INT_FAIL_HMIN);
        }
        fac = it->safety * pow(err, expo);
        if (fac > 0.9) fac = 0.9;
        if (fac < it->fac_min) fac = it->fac_min;
        h *= fac;
        if (h < hmin) h = hmin;
        rejected = 1;
    }
}

int stance_integrator_step(stance_integrator *it, double *t, double *y, double t_limit)
{
    it->t_fail = NAN;
    if (!it->f || it->method < STANCE_INT_EULER_SI || it->method > STANCE_INT_ROS3
        || it->npos < 0 || it->npos > it->n || !(t_limit >= *t))
        return fail(it, STANCE_INT_FAIL_ARG);
    if (t_limit == *t) {
        it->status = STANCE_INT_OK;
        return STANCE_INT_OK;
    }
    if (it->adaptive && (it->method == STANCE_INT_MERSON || it->method == STANCE_INT_DOPRI5
                         || it->method == STANCE_INT_ROS2 || it->method == STANCE_INT_ROS3))
        return step_adaptive(it, t, y, t_limit);
    return step_fixed(it, t, y, t_limit);
}

int stance_integrate(stance_integrator *it, double *t, double *y, double t_end)
{
    if (!(t_end >= *t)) return fail(it, STANCE_INT_FAIL_ARG);
    it->status = STANCE_INT_OK;
    while (*t < t_end) {
        double lim = t_end;
        int rc;
        if (it->next_stop) {
            double s = it->next_stop(it->ctx, *t);
            if (s > *t && s < lim) lim = s;
        }
        rc = stance_integrator_step(it, t, y, lim);
        if (rc != STANCE_INT_OK) return rc;
        if (it->post_step && it->post_step(it->ctx, *t, y) != 0) {
            it->status = STANCE_INT_STOPPED;
            return STANCE_INT_STOPPED;
        }
    }
    return STANCE_INT_OK;
}

/* ---- dense output ---------------------------------------------------------------- */

/* Shampine's (1986) continuous extension of DOPRI5, order 4, in the form of Hairer,
 * Nørsett & Wanner (Solving ODEs I, II.6): with D = y1 - y0,
 *     y(t0 + s h) = y0 + s (D + (1-s) (c3 + s (c4 + (1-s) c5)))
 *     c3 = h k1 - D,  c4 = D - h k7 - c3,  c5 = h (d1 k1 + d3 k3 + ... + d7 k7)
 * It is exact at both ends and matches f there (c3, c4 make it Hermite at s = 0, 1). */
#define DP_D1 (-12715105075.0 / 11282082432.0)
#define DP_D3 (87487479700.0 / 32700410799.0)
#define DP_D4 (-10690763975.0 / 1880347072.0)
#define DP_D5 (701980252875.0 / 199316789632.0)
#define DP_D6 (-1453857185.0 / 822651844.0)
#define DP_D7 (69997945.0 / 29380423.0)

int stance_integrator_dense(const stance_integrator *it, double t, double *out)
{
    /* after accept: k[6] = k1 of the step, k[2..5] = k3..k6, k[0] = k7 = f(t1, y1) */
    const double *k1 = it->k[6], *k3 = it->k[2], *k4 = it->k[3], *k5 = it->k[4],
                 *k6 = it->k[5], *k7 = it->k[0], *y0 = it->yold, *y1 = it->ynew;
    const double h = it->h_old, slack = 1e-9 * h;
    double s, u;
    int i;
    if (!it->dense_valid || !(h > 0.0) || !(t >= it->t_old - slack)
        || !(t <= it->t_old + h + slack))
        return -1;
    s = (t - it->t_old) / h;
    u = 1.0 - s;
    if (it->method == STANCE_INT_ROS3) {
        /* the cubic Hermite interpolant of y0, y1 and their slopes k[6] = f(t0, y0),
         * k[0] = f(t1, y1): order 3, like the method */
        for (i = 0; i < it->n; i++) {
            double d = y1[i] - y0[i], c3 = h * k1[i] - d, c4 = d - h * k7[i] - c3;
            out[i] = y0[i] + s * (d + u * (c3 + s * c4));
        }
        return 0;
    }
    for (i = 0; i < it->n; i++) {
        double d = y1[i] - y0[i], c3 = h * k1[i] - d, c4 = d - h * k7[i] - c3;
        double c5 = h * (DP_D1 * k1[i] + DP_D3 * k3[i] + DP_D4 * k4[i] + DP_D5 * k5[i]
                         + DP_D6 * k6[i] + DP_D7 * k7[i]);
        out[i] = y0[i] + s * (d + u * (c3 + s * (c4 + u * c5)));
    }
    return 0;
}

/* ---- checkpoint ------------------------------------------------------------------ */

size_t stance_integrator_state_len(int n)
{
    return n < 1 ? 0 : STATE_HEAD + 2 * (size_t)n;
}

void stance_integrator_save(const stance_integrator *it, double *s)
{
    size_t bytes = (size_t)it->n * sizeof *s;
    s[0] = STATE_MAGIC;
    s[1] = it->n;
    s[2] = it->h;
    s[3] = it->fsal_valid;
    s[4] = it->t_fsal;
    s[5] = (double)it->naccept;
    s[6] = (double)it->nreject;
    s[7] = (double)it->nfailed_eval;
    s[8] = (double)it->nfev;
    s[9] = it->err_old;
    memcpy(s + STATE_HEAD, it->k[0], bytes);
    memcpy(s + STATE_HEAD + it->n, it->ynew, bytes);
}

int stance_integrator_restore(stance_integrator *it, const double *s)
{
    size_t bytes = (size_t)it->n * sizeof *s;
    if (s[0] != STATE_MAGIC || s[1] != it->n) return -1;
    it->h = s[2];
    it->fsal_valid = s[3] != 0.0;
    it->t_fsal = s[4];
    it->naccept = (long)s[5];
    it->nreject = (long)s[6];
    it->nfailed_eval = (long)s[7];
    it->nfev = (long)s[8];
    it->err_old = s[9];
    memcpy(it->k[0], s + STATE_HEAD, bytes);
    memcpy(it->ynew, s + STATE_HEAD + it->n, bytes);
    it->dense_valid = 0;
    it->status = STANCE_INT_OK;
    it->t_fail = NAN;
    return 0;
}

const char *stance_integrator_method_name(int method)
{
    switch (method) {
    case STANCE_INT_EULER_SI: return "euler_si";
    case STANCE_INT_RK4:      return "rk4";
    case STANCE_INT_MERSON:   return "merson";
    case STANCE_INT_DOPRI5:   return "dopri5";
    case STANCE_INT_ROS2:     return "ros2";
    case STANCE_INT_ROS3:     return "ros34pw2";
    default:                  return "unknown";
    }
}

const char *stance_integrator_status_name(int status)
{
    switch (status) {
    case STANCE_INT_OK:        return "ok";
    case STANCE_INT_STOPPED:   return "stopped";
    case STANCE_INT_FAIL_F:    return "callback failed";
    case STANCE_INT_FAIL_NAN:  return "non-finite value";
    case STANCE_INT_FAIL_HMIN: return "step size underflow";
    case STANCE_INT_FAIL_ARG:  return "bad argument";
    default:                   return "unknown";
    }
}
