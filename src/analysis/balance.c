/* stance — static balance: the activations that hold the posture at rest
 * (include/stance/analysis/balance.h describes the problem and the method). */
#include "stance/base/error.h"
#include "stance/analysis/balance.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stance/math/linalg.h"
#include "stance/model/limit.h"
#include "stance/dynamics/bushing.h"
#include "stance/muscle/muscle.h"
#include "stance/muscle/path.h"

#define QP_MAX_ITER   200
#define QP_BISECT     60
#define QP_STALL      25      /* iterations without progress before giving up */
#define QP_REG        1e-6    /* weight of the all-variables Hessian added to the free-set one */
#define QP_PINV_CUT   1e-12   /* eigenvalues below this fraction of the largest are dropped */
#define DF_STEP       1e-6    /* activation step of dF/du */

static double clampd(double x, double lo, double hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

/* ------------------------------------------------------------ the quadratic programme */

/* the minimiser of the Lagrangian for multipliers lambda; free[i] = 1 if u_i is
 * strictly inside its bounds */
static void qp_primal(int n, int mrow, const double *A, const double *w, const double *r,
                      const double *lo, const double *hi, const double *lambda,
                      double *u, int *free_)
{
    int i, j;
    for (i = 0; i < n; i++) {
        double t = r ? r[i] : 0.0;
        for (j = 0; j < mrow; j++) t += A[j * n + i] * lambda[j] / w[i];
        u[i] = clampd(t, lo[i], hi[i]);
        free_[i] = t > lo[i] && t < hi[i];
    }
}

/* b − A u into res; returns max |res| */
static double qp_residual(int n, int mrow, const double *A, const double *b, const double *u,
                          double *res)
{
    double worst = 0.0;
    int i, j;
    for (j = 0; j < mrow; j++) {
        double s = b[j];
        for (i = 0; i < n; i++) s -= A[j * n + i] * u[i];
        res[j] = s;
        if (fabs(s) > worst || s != s) worst = s != s ? INFINITY : fabs(s);
    }
    return worst;
}

/* Newton direction: pinv(H_free + QP_REG H_all) res. The regularising term moves the
 * multipliers along rows no free variable can serve (so that clamped variables can come
 * free); the pseudo-inverse leaves out redundant rows. */
static int qp_direction(int n, int mrow, const double *A, const double *w, const int *free_,
                        const double *res, double *dir)
{
    double H[STANCE_BALANCE_MAX_ROW * STANCE_BALANCE_MAX_ROW];
    double V[STANCE_BALANCE_MAX_ROW * STANCE_BALANCE_MAX_ROW], ev[STANCE_BALANCE_MAX_ROW];
    double work[STANCE_BALANCE_MAX_ROW * STANCE_BALANCE_MAX_ROW + 3 * STANCE_BALANCE_MAX_ROW];
    double cut;
    int i, j, k;
    memset(H, 0, sizeof H);
    for (j = 0; j < mrow; j++)
        for (k = j; k < mrow; k++) {
            double s = 0.0;
            for (i = 0; i < n; i++)
                s += A[j * n + i] * A[k * n + i] / w[i] * (free_[i] ? 1.0 + QP_REG : QP_REG);
            H[j * mrow + k] = H[k * mrow + j] = s;
        }
    if (stance_eigen_sym(mrow, H, V, ev, work)) return -1;
    cut = QP_PINV_CUT * ev[mrow - 1];
    memset(dir, 0, (size_t)mrow * sizeof *dir);
    for (k = 0; k < mrow; k++) {
        double p = 0.0;
        if (!(ev[k] > cut)) continue;
        for (j = 0; j < mrow; j++) p += V[j * mrow + k] * res[j];
        for (j = 0; j < mrow; j++) dir[j] += V[j * mrow + k] * p / ev[k];
    }
    return 0;
}

/* slope of the dual along dir at lam + alpha dir; lt, ut, fr, rt get that point's
 * multipliers, primal point, free set and residual */
static double qp_slope(int n, int mrow, const double *A, const double *b, const double *w,
                       const double *r, const double *lo, const double *hi,
                       const double *lam, const double *dir, double alpha,
                       double *lt, double *ut, int *fr, double *rt)
{
    double s = 0.0;
    int j;
    for (j = 0; j < mrow; j++) lt[j] = lam[j] + alpha * dir[j];
    qp_primal(n, mrow, A, w, r, lo, hi, lt, ut, fr);
    qp_residual(n, mrow, A, b, ut, rt);
    for (j = 0; j < mrow; j++) s += rt[j] * dir[j];
    return s;
}

int stance_balance_qp(int n, int mrow, const double *A, const double *b, const double *w,
                      const double *r, const double *lo, const double *hi, double tol,
                      double *u, double *lambda, int *iters)
{
    double lam[STANCE_BALANCE_MAX_ROW], res[STANCE_BALANCE_MAX_ROW];
    double dir[STANCE_BALANCE_MAX_ROW], lt[STANCE_BALANCE_MAX_ROW], rt[STANCE_BALANCE_MAX_ROW];
    double *ut = malloc((size_t)(n > 0 ? n : 1) * sizeof *ut);
    int *fr = malloc((size_t)(n > 0 ? n : 1) * sizeof *fr);
    double best = INFINITY;
    int it = 0, ok = -1, j, stalled = 0;
    if (!ut || !fr || mrow < 0 || mrow > STANCE_BALANCE_MAX_ROW) {
        free(ut);
        free(fr);
        return -1;
    }
    memset(lam, 0, sizeof lam);
    qp_primal(n, mrow, A, w, r, lo, hi, lam, u, fr);
    for (it = 0; it < QP_MAX_ITER; it++) {
        double worst = qp_residual(n, mrow, A, b, u, res), slope = 0.0;
        if (worst <= tol) { ok = 0; break; }
        /* an infeasible problem: the dual rises without bound along a ray on which u no
         * longer changes, and the residual stalls */
        if (worst < best * (1.0 - 1e-9)) { best = worst; stalled = 0; }
        else if (++stalled >= QP_STALL) break;
        if (!isfinite(worst) || qp_direction(n, mrow, A, w, fr, res, dir)) break;
        for (j = 0; j < mrow; j++) slope += res[j] * dir[j];
        if (!(slope > 0.0)) break;
        /* exact line search: the dual is concave along dir, its slope
         * phi'(alpha) = (b - A u(lam + alpha dir)) . dir decreases; take alpha = 1 if the
         * slope is still >= 0 there, else bisect for its zero (slopes need no
         * differences of large dual values, so this holds to the last digits) */
        if (qp_slope(n, mrow, A, b, w, r, lo, hi, lam, dir, 1.0, lt, ut, fr, rt) < 0.0) {
            double a0 = 0.0, a1 = 1.0;
            int h;
            for (h = 0; h < QP_BISECT; h++) {
                double mid = 0.5 * (a0 + a1);
                if (qp_slope(n, mrow, A, b, w, r, lo, hi, lam, dir, mid, lt, ut, fr, rt) >= 0.0)
                    a0 = mid;
                else
                    a1 = mid;
            }
            if (!(a0 > 0.0)) break;
            qp_slope(n, mrow, A, b, w, r, lo, hi, lam, dir, a0, lt, ut, fr, rt);
        }
        memcpy(lam, lt, (size_t)mrow * sizeof *lam);
        memcpy(u, ut, (size_t)n * sizeof *u);
    }
    if (ok && it == QP_MAX_ITER && qp_residual(n, mrow, A, b, u, res) <= tol) ok = 0;
    if (lambda) memcpy(lambda, lam, (size_t)mrow * sizeof *lam);
    if (iters) *iters = it;
    free(ut);
    free(fr);
    return ok;
}

/* ------------------------------------------------------------ the posture's torques */

void stance_balance_spec_default(stance_balance_spec *spec)
{
    memset(spec, 0, sizeof *spec);
    spec->umin = 0.0;
    spec->umax = 1.0;
    spec->symmetric = 1;
    spec->tol = 1e-6;
    spec->max_rounds = 50;
}

/* kinematics at q, at rest */
static void at_rest(const stance_model *m, const double *q, stance_data *d)
{
    stance_data_init(m, d);
    memcpy(d->q, q, (size_t)m->nq * sizeof *q);
    memset(d->qd, 0, sizeof d->qd);
    stance_kinematics(m, d);
}

void stance_balance_required(const stance_model *m, const stance_contact *c,
                             const double *q, double floor_y, stance_data *d,
                             double *tau_req)
{
    double qdd[STANCE_MAX_COORD], tau_lim[STANCE_MAX_COORD], zero[STANCE_MAX_COORD];
    stance_plane pl;
    int k;
    at_rest(m, q, d);
    memset(&pl, 0, sizeof pl);
    pl.pos[1] = floor_y;
    memset(d->fext, 0, sizeof d->fext);
    stance_contact_apply(m, c, &pl, d, NULL);
    stance_bushings_apply(m, d);
    memset(qdd, 0, sizeof qdd);
    stance_rnea(m, d, qdd, tau_req);
    memset(tau_lim, 0, sizeof tau_lim);
    memset(zero, 0, sizeof zero);
    stance_limits_apply(m, q, zero, tau_lim);
    for (k = 0; k < m->nq; k++) tau_req[k] -= tau_lim[k];
}

/* tendon force of muscle i at rest in static equilibrium at activation a */
static double rest_force(const stance_muscle_params *p, double lmt, double a)
{
    double lm;
    stance_muscle_out o;
    stance_muscle_equilibrium(p, lmt, a, &lm, &o);
    return o.tendon_force;
}

/* the problem at the posture, built once */
typedef struct {
    int    nvar, var[STANCE_MAX_MTU];              /* variable of each muscle       */
    double wv[STANCE_MAX_MTU], rv[STANCE_MAX_MTU]; /* weight, reference per variable */
    double lo[STANCE_MAX_MTU], hi[STANCE_MAX_MTU];
    double lmt[STANCE_MAX_MTU];
    double *g;                                     /* nmtu × nq unit-tension forces  */
} balance_problem;

static int build_problem(const stance_world *w, const stance_balance_spec *spec,
                         stance_data *d, balance_problem *P, char *err, size_t errlen)
{
    const stance_model *m = w->m;
    int i, v;
    P->g = calloc((size_t)(m->nmtu > 0 ? m->nmtu : 1) * (size_t)m->nq, sizeof *P->g);
    if (!P->g) { stance_err_set(err, errlen, "out of memory"); return -1; }
    at_rest(m, w->q0, d);
    P->nvar = 0;
    for (i = 0; i < m->nmtu; i++) {
        int j = spec->symmetric ? stance_mtu_mirror(m, i) : -1;
        P->lmt[i] = stance_path_length(m, d, i, NULL, P->g + (size_t)i * m->nq);
        if (j >= 0 && j < i) { P->var[i] = P->var[j]; continue; }
        v = P->var[i] = P->nvar++;
        P->wv[v] = 0.0;
        P->rv[v] = 0.0;
        P->lo[v] = spec->umin;
        P->hi[v] = spec->umax;
    }
    for (i = 0; i < m->nmtu; i++) {
        v = P->var[i];
        P->wv[v] += 1.0;
        P->rv[v] += spec->uref ? spec->uref[i] : 0.0;
        if (w->mus[i].a_min > P->lo[v]) P->lo[v] = w->mus[i].a_min;
    }
    for (v = 0; v < P->nvar; v++) {
        P->rv[v] /= P->wv[v];
        if (P->lo[v] > P->hi[v]) {
            stance_err_set(err, errlen, "the upper bound %g is below a muscle's minimum activation %g",
                    P->hi[v], P->lo[v]);
            return -1;
        }
    }
    return 0;
}

/* τ_mus(u) (nq) and, if A is not NULL, the joint rows' Jacobian A (nrow × nvar) */
static void muscle_torques(const stance_world *w, const balance_problem *P, const double *uv,
                           int nrow, const int *dof, double *tau, double *A)
{
    const stance_model *m = w->m;
    int i, j, k;
    memset(tau, 0, (size_t)m->nq * sizeof *tau);
    if (A) memset(A, 0, (size_t)nrow * (size_t)P->nvar * sizeof *A);
    for (i = 0; i < m->nmtu; i++) {
        const double *g = P->g + (size_t)i * m->nq;
        double a = uv[P->var[i]], F = rest_force(&w->mus[i], P->lmt[i], a);
        for (k = 0; k < m->nq; k++) tau[k] += F * g[k];
        if (A) {
            double h = a + DF_STEP <= 1.0 ? DF_STEP : -DF_STEP;
            double dF = (rest_force(&w->mus[i], P->lmt[i], a + h) - F) / h;
            for (j = 0; j < nrow; j++) A[j * P->nvar + P->var[i]] += dF * g[dof[j]];
        }
    }
}

/* "hip_flexion_r 12.3 N m, knee_angle_r ..." : the rows with the largest residuals */
static void name_residuals(const stance_model *m, int nrow, const int *dof,
                           const double *res, char *buf, size_t len)
{
    int j, used = 0;
    buf[0] = '\0';
    for (j = 0; j < nrow && (size_t)used < len; j++) {
        if (fabs(res[j]) < 1e-3) continue;
        used += snprintf(buf + used, len - (size_t)used, "%s%s %.3g",
                         used ? ", " : "", m->coord_name[m->dof_coord[dof[j]]], res[j]);
    }
}

int stance_balance_uff(const stance_world *w, const stance_balance_spec *spec, double *u,
                       stance_balance_report *rep, char *err, size_t errlen)
{
    const stance_model *m = w->m;
    stance_balance_report local = { 0 };
    stance_balance_report *R = rep ? rep : &local;
    balance_problem P;
    stance_data *d = calloc(1, sizeof *d);
    double uv[STANCE_MAX_MTU], un[STANCE_MAX_MTU], b[STANCE_BALANCE_MAX_ROW];
    double res[STANCE_BALANCE_MAX_ROW], *A = NULL;
    int i, j, k, round, status = -1, nrow;
    memset(R, 0, sizeof *R);
    memset(&P, 0, sizeof P);
    memset(uv, 0, sizeof uv);
    if (!d) { stance_err_set(err, errlen, "out of memory"); return -1; }
    nrow = R->njoint = stance_joint_dofs(m, R->joint_dof);
    if (nrow > STANCE_BALANCE_MAX_ROW) {
        stance_err_set(err, errlen, "%d joint coordinates: at most %d", nrow, STANCE_BALANCE_MAX_ROW);
        goto done;
    }
    stance_balance_required(m, w->contact, w->q0, w->floor_y, d, R->tau_req);
    if (build_problem(w, spec, d, &P, err, errlen)) goto done;
    A = malloc((size_t)(nrow > 0 ? nrow : 1) * (size_t)(P.nvar > 0 ? P.nvar : 1) * sizeof *A);
    if (!A) { stance_err_set(err, errlen, "out of memory"); goto done; }
    for (k = 0; k < P.nvar; k++) uv[k] = P.lo[k];
    muscle_torques(w, &P, uv, 0, R->joint_dof, R->tau_passive, NULL);
    for (k = 0; k < P.nvar; k++) uv[k] = clampd(P.rv[k], P.lo[k], P.hi[k]);
    for (round = 0; round < spec->max_rounds; round++) {
        int it = 0;
        double worst = 0.0;
        muscle_torques(w, &P, uv, nrow, R->joint_dof, R->tau_mus, A);
        for (j = 0; j < nrow; j++) {
            res[j] = R->tau_req[R->joint_dof[j]] - R->tau_mus[R->joint_dof[j]];
            if (!(fabs(res[j]) <= worst)) worst = fabs(res[j]);
        }
        R->joint_residual = worst;
        if (worst <= spec->tol) { status = 0; break; }
        for (j = 0; j < nrow; j++) {
            b[j] = res[j];
            for (k = 0; k < P.nvar; k++) b[j] += A[j * P.nvar + k] * uv[k];
        }
        if (stance_balance_qp(P.nvar, nrow, A, b, P.wv, P.rv, P.lo, P.hi, 0.01 * spec->tol,
                              un, NULL, &it)) {
            char names[1024];
            R->qp_iterations += it;
            qp_residual(P.nvar, nrow, A, b, un, res);
            name_residuals(m, nrow, R->joint_dof, res, names, sizeof names);
            stance_err_set(err, errlen, "no activations in [%g, %g] balance the posture: the muscles "
                    "fall short by (N m) %s", spec->umin, spec->umax, names);
            goto done;
        }
        R->qp_iterations += it;
        memcpy(uv, un, (size_t)P.nvar * sizeof *uv);
        R->rounds = round + 1;
    }
    if (status) {
        stance_err_set(err, errlen, "static balance did not converge in %d rounds (joint torque "
                "residual %.3g N m)", spec->max_rounds, R->joint_residual);
        goto done;
    }
    for (i = 0; i < m->nmtu; i++) {
        double e;
        u[i] = uv[P.var[i]];
        e = u[i] - (spec->uref ? spec->uref[i] : 0.0);
        R->sumsq += u[i] * u[i];
        R->dist2 += e * e;
        if (u[i] <= P.lo[P.var[i]]) R->at_lower++;
        if (u[i] >= P.hi[P.var[i]]) R->at_upper++;
    }
    for (k = 0; k < m->nq; k++) {
        int is_joint = 0;
        for (j = 0; j < nrow; j++) is_joint |= R->joint_dof[j] == k;
        if (is_joint) continue;
        if (fabs(R->tau_req[k]) > R->base_residual) R->base_residual = fabs(R->tau_req[k]);
        if (fabs(R->tau_mus[k]) > R->muscle_base) R->muscle_base = fabs(R->tau_mus[k]);
    }
done:
    free(A);
    free(P.g);
    free(d);
    return status;
}

/* Σ u² over the variables: each right/left pair once when symmetric */
static double var_sumsq(const stance_balance_spec *spec, const stance_balance_report *rep)
{
    return spec->symmetric ? rep->sumsq / 2.0 : rep->sumsq;
}

/* balanced pattern nearest to c·base; 0 or -1 */
static int solve_scaled(const stance_world *w, const stance_balance_spec *spec,
                        const double *base, double c, double *u, stance_balance_report *rep,
                        char *err, size_t errlen)
{
    stance_balance_spec sc = *spec;
    double ref[STANCE_MAX_MTU];
    int i;
    for (i = 0; i < w->m->nmtu; i++) ref[i] = c * base[i];
    sc.uref = ref;
    return stance_balance_uff(w, &sc, u, rep, err, errlen);
}

int stance_balance_uff_norm(const stance_world *w, const stance_balance_spec *spec,
                            double target, double *u, double *c_out,
                            stance_balance_report *rep, char *err, size_t errlen)
{
    double base[STANCE_MAX_MTU], lo = 0.0, hi = 1.0, n;
    stance_balance_report r;
    int i, k;
    for (i = 0; i < w->m->nmtu; i++) base[i] = spec->uref ? spec->uref[i] : 1.0;
    if (solve_scaled(w, spec, base, 0.0, u, &r, err, errlen)) return -1;
    n = var_sumsq(spec, &r);
    if (target < n) {
        stance_err_set(err, errlen, "||u||^2 = %g is below the least a balanced pattern needs (%g)",
                target, n);
        return -1;
    }
    /* grow c until the norm passes the target (or balance becomes impossible) */
    for (k = 0;; k++) {
        char e[STANCE_ERR_MAX];
        if (solve_scaled(w, spec, base, hi, u, &r, e, sizeof e)) {
            stance_err_set(err, errlen, "||u||^2 = %g is not reached: at reference scale %g: %s",
                    target, hi, e);
            return -1;
        }
        n = var_sumsq(spec, &r);
        if (n >= target) break;
        if (k == 30) {
            stance_err_set(err, errlen, "||u||^2 = %g is not reached (%g at reference scale %g)",
                    target, n, hi);
            return -1;
        }
        lo = hi;
        hi *= 2.0;
    }
    for (k = 0; k < 60 && hi - lo > 1e-12 * hi; k++) {
        double mid = 0.5 * (lo + hi);
        if (solve_scaled(w, spec, base, mid, u, &r, err, errlen)) return -1;
        if (var_sumsq(spec, &r) < target) lo = mid; else hi = mid;
    }
    if (solve_scaled(w, spec, base, hi, u, rep ? rep : &r, err, errlen)) return -1;
    if (c_out) *c_out = hi;
    return 0;
}
