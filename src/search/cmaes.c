/* stance — the (mu/mu_w, lambda)-CMA-ES of Hansen's tutorial (arXiv:1604.00772) as an
 * ask/tell optimizer in caller memory: the memory layout, the strategy parameters, ask
 * (sampling and the bound reflection), and tell (ranking, the termination criteria, the
 * update of mean, step size, evolution paths and covariance). See
 * include/stance/search/cmaes.h for the algorithm, the bound handling and the
 * checkpoint format; the queries and checkpoints are in src/search/cmaes_state.c. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stance/base/rng.h"
#include "stance/base/error.h"
#include "stance/math/linalg.h"
#include "stance/search/cmaes.h"
#include "search/cmaes_layout.h"

/* ---------------------------------------------------------------- random numbers */

/* standard normal by Marsaglia's polar method; the second value of a pair is cached */
static double rng_normal(stance_cmaes *es)
{
    double u, v, s, f;
    if (es->have_spare) {
        es->have_spare = 0;
        return es->spare;
    }
    do {
        u = 2.0 * stance_rng_uniform(&es->rng) - 1.0;
        v = 2.0 * stance_rng_uniform(&es->rng) - 1.0;
        s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    f = sqrt(-2.0 * log(s) / s);
    es->spare = v * f;
    es->have_spare = 1;
    return u * f;
}

/* ---------------------------------------------------------------- layout */

static int default_lambda(int n)
{
    return 4 + (int)floor(3.0 * log((double)n));
}

int stance_cmaes_history_length(int n, int lambda)
{
    return 10 + (int)ceil(30.0 * n / lambda);
}

/* doubles after the struct: see stance_cmaes_init */
static size_t n_doubles(int n, int lambda)
{
    size_t N = (size_t)n, L = (size_t)lambda;
    return L                     /* w */
         + 6 * N                 /* lower, upper, mean, ps, pc, D */
         + 2 * N * N             /* C, B */
         + 3 * L * N             /* z, y, xg */
         + N                     /* best_x */
         + (size_t)stance_cmaes_history_length(n, lambda)
         + 2 * N * N + 8 * N + L;   /* work */
}

static size_t header_bytes(void)
{
    size_t s = sizeof(stance_cmaes);
    return (s + 15) / 16 * 16;
}

size_t stance_cmaes_size(int n, int lambda)
{
    if (n < 1) return 0;
    if (lambda <= 0) lambda = default_lambda(n);
    return header_bytes() + n_doubles(n, lambda) * sizeof(double)
         + (size_t)lambda * sizeof(int);
}

void stance_cmaes_opts_default(stance_cmaes_opts *o)
{
    memset(o, 0, sizeof *o);
    o->lambda = 0;
    o->sigma0 = 0.5;
    o->seed = 1;
    o->lower = NULL;
    o->upper = NULL;
    o->max_iter = 0;
    o->max_evals = 0;
    o->ftarget = -INFINITY;
    o->tol_fun = 1e-12;
    o->tol_x = 0.0;
    o->tol_upsigma = 1e20;
    o->tol_condition = 1e14;
    o->active = 1;
}

void stance_cmaes_layout(stance_cmaes *es)
{
    size_t N = (size_t)es->n, L = (size_t)es->lambda;
    double *q = (double *)(void *)((char *)es + header_bytes());
    es->w = q;      q += L;
    es->lower = q;  q += N;
    es->upper = q;  q += N;
    es->mean = q;   q += N;
    es->ps = q;     q += N;
    es->pc = q;     q += N;
    es->D = q;      q += N;
    es->C = q;      q += N * N;
    es->B = q;      q += N * N;
    es->z = q;      q += L * N;
    es->y = q;      q += L * N;
    es->xg = q;     q += L * N;
    es->best_x = q; q += N;
    es->hist = q;   q += (size_t)es->hist_len;
    es->work = q;   q += 2 * N * N + 8 * N + L;
    es->order = (int *)(void *)q;
}

/* strategy parameters of Table 1 (weights, learning rates, damping) */
static void set_parameters(stance_cmaes *es)
{
    int n = es->n, lam = es->lambda, mu = lam / 2, i;
    double *w = es->w, sp = 0.0, sp2 = 0.0, sn = 0.0, sn2 = 0.0, mueffm;
    double dn = (double)n, amu, ameff, apos, aneg;

    es->mu = mu;
    for (i = 0; i < lam; i++) w[i] = log((lam + 1) / 2.0) - log(i + 1.0);
    for (i = 0; i < mu; i++) { sp += w[i]; sp2 += w[i] * w[i]; }
    for (i = mu; i < lam; i++) { sn += w[i]; sn2 += w[i] * w[i]; }
    es->mueff = sp * sp / sp2;
    mueffm = sn2 > 0.0 ? sn * sn / sn2 : 0.0;

    es->cs = (es->mueff + 2.0) / (dn + es->mueff + 5.0);
    es->ds = 1.0 + 2.0 * fmax(0.0, sqrt((es->mueff - 1.0) / (dn + 1.0)) - 1.0) + es->cs;
    es->cc = (4.0 + es->mueff / dn) / (dn + 4.0 + 2.0 * es->mueff / dn);
    es->c1 = 2.0 / ((dn + 1.3) * (dn + 1.3) + es->mueff);
    es->cmu = fmin(1.0 - es->c1,
                   2.0 * (es->mueff - 2.0 + 1.0 / es->mueff)
                       / ((dn + 2.0) * (dn + 2.0) + es->mueff));
    es->chin = sqrt(dn) * (1.0 - 1.0 / (4.0 * dn) + 1.0 / (21.0 * dn * dn));

    /* positive weights sum to 1; negative ones to -min(alpha_mu, alpha_mueff, alpha_posdef) */
    amu = 1.0 + es->c1 / es->cmu;
    ameff = 1.0 + 2.0 * mueffm / (es->mueff + 2.0);
    apos = (1.0 - es->c1 - es->cmu) / (dn * es->cmu);
    aneg = fmin(amu, fmin(ameff, apos));
    for (i = 0; i < mu; i++) w[i] /= sp;
    for (i = mu; i < lam; i++) w[i] = es->active && sn < 0.0 ? aneg * w[i] / -sn : 0.0;
    es->wsum = 0.0;
    for (i = 0; i < lam; i++) es->wsum += w[i];
    es->eigen_gap = lam / ((es->c1 + es->cmu) * dn * 10.0);
}

/* genotype -> phenotype: reflect x_i into [lower_i, upper_i] */
static double reflect(double x, double lo, double hi)
{
    if (x >= lo && x <= hi) return x;
    if (isinf(hi)) return isinf(lo) ? x : 2.0 * lo - x;   /* only x < lo possible */
    if (isinf(lo)) return 2.0 * hi - x;
    if (hi == lo) return lo;
    {
        double w = hi - lo, per = 2.0 * w, u = fmod(x - lo, per);
        if (u < 0.0) u += per;
        if (u > w) u = per - u;
        return lo + u;
    }
}

static void to_box(const stance_cmaes *es, const double *g, double *x)
{
    int i;
    for (i = 0; i < es->n; i++) x[i] = reflect(g[i], es->lower[i], es->upper[i]);
}

/* the eigendecomposition of C into B and D (kept as they were on failure) */
static int update_eigen(stance_cmaes *es)
{
    int n = es->n, i;
    double *V = es->work, *ev = V + (size_t)n * n, *wk = ev + n;
    if (stance_eigen_sym(n, es->C, V, ev, wk) != 0) return -1;
    memcpy(es->B, V, (size_t)n * n * sizeof(double));
    for (i = 0; i < n; i++) es->D[i] = ev[i] > 0.0 ? sqrt(ev[i]) : 0.0;
    return 0;
}

stance_cmaes *stance_cmaes_init(void *mem, size_t size, int n, const double *x0,
                                const stance_cmaes_opts *o, char *err, size_t errlen)
{
    stance_cmaes_opts def;
    stance_cmaes *es = mem;
    int i, lam;

    if (!o) { stance_cmaes_opts_default(&def); o = &def; }
    if (n < 1) { stance_err_set(err, errlen, "cmaes: dimension %d < 1", n); return NULL; }
    lam = o->lambda > 0 ? o->lambda : default_lambda(n);
    if (lam < 2) { stance_err_set(err, errlen, "cmaes: lambda %d < 2", lam); return NULL; }
    if (!mem || size < stance_cmaes_size(n, lam)) {
        stance_err_set(err, errlen, "cmaes: memory block of %zu bytes, %zu needed", mem ? size : 0,
                stance_cmaes_size(n, lam));
        return NULL;
    }
    if (!(o->sigma0 > 0.0) || !isfinite(o->sigma0)) {
        stance_err_set(err, errlen, "cmaes: sigma0 = %g must be positive and finite", o->sigma0);
        return NULL;
    }
    for (i = 0; i < n; i++) {
        double lo = o->lower ? o->lower[i] : -INFINITY, hi = o->upper ? o->upper[i] : INFINITY;
        double x = x0 ? x0[i] : 0.0;
        if (isnan(lo) || isnan(hi) || lo > hi || lo == INFINITY || hi == -INFINITY) {
            stance_err_set(err, errlen, "cmaes: bounds of coordinate %d are [%g, %g]", i, lo, hi);
            return NULL;
        }
        if (!isfinite(x) || x < lo || x > hi) {
            stance_err_set(err, errlen, "cmaes: x0[%d] = %g is not finite or outside [%g, %g]",
                    i, x, lo, hi);
            return NULL;
        }
    }

    memset(es, 0, sizeof *es);
    es->n = n;
    es->lambda = lam;
    es->hist_len = stance_cmaes_history_length(n, lam);
    stance_cmaes_layout(es);
    es->active = o->active ? 1 : 0;
    set_parameters(es);
    es->sigma0 = o->sigma0;
    es->max_iter = o->max_iter > 0 ? o->max_iter
                 : 100 + (long)(150.0 * (n + 3.0) * (n + 3.0) / sqrt((double)lam));
    es->max_evals = o->max_evals > 0 ? o->max_evals : 0;
    es->ftarget = o->ftarget;
    es->tol_fun = o->tol_fun;
    es->tol_x = o->tol_x == 0.0 ? 1e-12 * o->sigma0 : o->tol_x;
    es->tol_upsigma = o->tol_upsigma;
    es->tol_condition = o->tol_condition;

    for (i = 0; i < n; i++) {
        es->lower[i] = o->lower ? o->lower[i] : -INFINITY;
        es->upper[i] = o->upper ? o->upper[i] : INFINITY;
        es->mean[i] = x0 ? x0[i] : 0.0;
        es->ps[i] = es->pc[i] = 0.0;
        es->D[i] = 1.0;
        es->best_x[i] = es->mean[i];
    }
    for (i = 0; i < n * n; i++) es->C[i] = es->B[i] = 0.0;
    for (i = 0; i < n; i++) es->C[(size_t)i * n + i] = es->B[(size_t)i * n + i] = 1.0;
    memset(es->z, 0, (size_t)3 * lam * n * sizeof(double));
    for (i = 0; i < es->hist_len; i++) es->hist[i] = 0.0;
    for (i = 0; i < lam; i++) es->order[i] = i;
    es->sigma = o->sigma0;
    es->best_f = INFINITY;
    stance_rng_seed(&es->rng, o->seed);
    return es;
}

stance_cmaes *stance_cmaes_create(int n, const double *x0, const stance_cmaes_opts *o,
                                  char *err, size_t errlen)
{
    size_t sz;
    void *mem;
    stance_cmaes *es;
    int lam = o ? o->lambda : 0;
    if (n < 1) { stance_err_set(err, errlen, "cmaes: dimension %d < 1", n); return NULL; }
    sz = stance_cmaes_size(n, lam);
    mem = malloc(sz);
    if (!mem) { stance_err_set(err, errlen, "cmaes: out of memory (%zu bytes)", sz); return NULL; }
    es = stance_cmaes_init(mem, sz, n, x0, o, err, errlen);
    if (!es) free(mem);
    return es;
}

void stance_cmaes_free(stance_cmaes *es)
{
    free(es);
}

/* ---------------------------------------------------------------- ask / tell */

int stance_cmaes_ask(stance_cmaes *es, double *x)
{
    int n, lam, k, i, j;
    if (!es || !x) return STANCE_CMAES_ERR_ARG;
    n = es->n;
    lam = es->lambda;
    if (!es->asked) {
        /* z ~ N(0, I), y = B D z ~ N(0, C), genotype = mean + sigma y */
        for (k = 0; k < lam; k++) {
            double *z = es->z + (size_t)k * n, *y = es->y + (size_t)k * n;
            double *g = es->xg + (size_t)k * n, *dz = es->work;
            for (j = 0; j < n; j++) z[j] = rng_normal(es);
            for (j = 0; j < n; j++) dz[j] = es->D[j] * z[j];
            for (i = 0; i < n; i++) {
                const double *Bi = es->B + (size_t)i * n;
                double acc = 0.0;
                for (j = 0; j < n; j++) acc += Bi[j] * dz[j];
                y[i] = acc;
                g[i] = es->mean[i] + es->sigma * acc;
            }
        }
        es->asked = 1;
    }
    for (k = 0; k < lam; k++) to_box(es, es->xg + (size_t)k * n, x + (size_t)k * n);
    return STANCE_CMAES_OK;
}

/* does candidate a rank before candidate b? (cost, NaN last, then index) */
static int ranks_before(const double *f, int a, int b)
{
    double fa = f[a], fb = f[b];
    int na = isnan(fa), nb = isnan(fb);
    if (na != nb) return nb;
    if (!na && fa != fb) return fa < fb;
    return a < b;
}

/* the termination criteria after a tell; f are this generation's costs */
static int check_stop(stance_cmaes *es, const double *f)
{
    int n = es->n, lam = es->lambda, i, k, stop = 0;
    double dmax = 0.0, dmin = INFINITY;

    for (i = 0; i < n; i++) {
        if (es->D[i] > dmax) dmax = es->D[i];
        if (es->D[i] < dmin) dmin = es->D[i];
    }
    if (es->gen >= es->max_iter) stop |= STANCE_CMAES_STOP_MAXITER;
    if (es->max_evals > 0 && es->evals >= es->max_evals) stop |= STANCE_CMAES_STOP_MAXEVALS;
    if (es->best_f <= es->ftarget) stop |= STANCE_CMAES_STOP_FTARGET;

    /* TolFun: recent best costs and the current costs within tol_fun */
    if (es->tol_fun > 0.0 && es->hist_count >= es->hist_len) {
        double lo = INFINITY, hi = -INFINITY;
        for (i = 0; i < es->hist_len; i++) {
            lo = fmin(lo, es->hist[i]);
            hi = fmax(hi, es->hist[i]);
        }
        for (k = 0; k < lam; k++) {
            if (isnan(f[k])) { hi = INFINITY; break; }
            lo = fmin(lo, f[k]);
            hi = fmax(hi, f[k]);
        }
        if (isfinite(hi) && isfinite(lo) && hi - lo < es->tol_fun) stop |= STANCE_CMAES_STOP_TOLFUN;
    }

    /* TolX: every coordinate's standard deviation and sigma p_c below tol_x */
    if (es->tol_x > 0.0) {
        int all = 1;
        for (i = 0; i < n && all; i++) {
            double sd = sqrt(es->C[(size_t)i * n + i]);
            if (!(es->sigma * fmax(fabs(es->pc[i]), sd) < es->tol_x)) all = 0;
        }
        if (all) stop |= STANCE_CMAES_STOP_TOLX;
    }

    if (es->tol_upsigma > 0.0 && es->sigma / es->sigma0 > es->tol_upsigma * dmax)
        stop |= STANCE_CMAES_STOP_TOLUPSIGMA;
    if (es->tol_condition > 0.0 && !(dmax * dmax <= es->tol_condition * dmin * dmin))
        stop |= STANCE_CMAES_STOP_CONDITION;

    /* NoEffectAxis: a tenth of a standard deviation along axis gen mod n */
    {
        int a = (int)(es->gen % n), same = 1;
        double step = 0.1 * es->sigma * es->D[a];
        for (i = 0; i < n && same; i++)
            if (es->mean[i] + step * es->B[(size_t)i * n + a] != es->mean[i]) same = 0;
        if (same) stop |= STANCE_CMAES_STOP_NOEFFECTAXIS;
    }
    /* NoEffectCoord: a fifth of a standard deviation in one coordinate */
    for (i = 0; i < n; i++)
        if (es->mean[i] + 0.2 * es->sigma * sqrt(es->C[(size_t)i * n + i]) == es->mean[i]) {
            stop |= STANCE_CMAES_STOP_NOEFFECTCOORD;
            break;
        }

    /* numerical failure */
    {
        int bad = !isfinite(es->sigma) || !(es->sigma > 0.0);
        for (i = 0; i < n && !bad; i++)
            if (!isfinite(es->mean[i]) || !isfinite(es->pc[i]) || !isfinite(es->ps[i])
                || !isfinite(es->C[(size_t)i * n + i]))
                bad = 1;
        if (bad) stop |= STANCE_CMAES_STOP_NUMERIC;
    }
    return stop;
}

/* rank the candidates (insertion sort on (cost, index)) into es->order; count the
 * generation, keep the best-ever and the history of the generations' best */
static void rank_candidates(stance_cmaes *es, const double *f)
{
    int *ord = es->order, lam = es->lambda, j, k;
    double fbest;
    for (k = 0; k < lam; k++) ord[k] = k;
    for (k = 1; k < lam; k++) {
        int c = ord[k];
        j = k - 1;
        while (j >= 0 && ranks_before(f, c, ord[j])) { ord[j + 1] = ord[j]; j--; }
        ord[j + 1] = c;
    }
    es->asked = 0;
    es->gen++;
    es->evals += lam;
    fbest = f[ord[0]];
    if (fbest < es->best_f) {
        es->best_f = fbest;
        to_box(es, es->xg + (size_t)ord[0] * es->n, es->best_x);
    }
    es->hist[(es->gen - 1) % es->hist_len] = fbest;
    if (es->hist_count < es->hist_len) es->hist_count++;
}

/* recombination: y_w and z_w over the mu best; m <- m + sigma y_w (c_m = 1) */
static void recombine(stance_cmaes *es, double *yw, double *zw)
{
    int n = es->n, i, k;
    for (i = 0; i < n; i++) yw[i] = zw[i] = 0.0;
    for (k = 0; k < es->mu; k++) {
        const double *y = es->y + (size_t)es->order[k] * n, *z = es->z + (size_t)es->order[k] * n;
        double wk = es->w[k];
        for (i = 0; i < n; i++) { yw[i] += wk * y[i]; zw[i] += wk * z[i]; }
    }
    for (i = 0; i < n; i++) es->mean[i] += es->sigma * yw[i];
}

/* step-size path: p_s <- (1 - c_s) p_s + sqrt(c_s (2 - c_s) mu_eff) C^-1/2 y_w, where
 * C^-1/2 y_w = B z_w for the B, D the candidates were sampled with; |p_s| returned
 * (bz: n scratch) */
static double update_step_path(stance_cmaes *es, const double *zw, double *bz)
{
    int n = es->n, i, j;
    double csn = sqrt(es->cs * (2.0 - es->cs) * es->mueff), nps = 0.0;
    for (i = 0; i < n; i++) {
        const double *Bi = es->B + (size_t)i * n;
        double acc = 0.0;
        for (j = 0; j < n; j++) acc += Bi[j] * zw[j];
        bz[i] = acc;
    }
    for (i = 0; i < n; i++) {
        es->ps[i] = (1.0 - es->cs) * es->ps[i] + csn * bz[i];
        nps += es->ps[i] * es->ps[i];
    }
    return sqrt(nps);
}

/* weights of the rank-mu update into wo: negative ones scaled by n / |C^-1/2 y|^2 =
 * n / |z|^2 */
static void active_weights(const stance_cmaes *es, double *wo)
{
    int n = es->n, i, k;
    for (k = 0; k < es->lambda; k++) {
        double wk = es->w[k];
        if (wk < 0.0) {
            const double *z = es->z + (size_t)es->order[k] * n;
            double zz = 0.0;
            for (i = 0; i < n; i++) zz += z[i] * z[i];
            wk = zz > 0.0 ? wk * n / zz : 0.0;
        }
        wo[k] = wk;
    }
}

/* C <- (1 + c1 delta(h) - c1 - cmu sum w) C + c1 pc pc^T + cmu sum w°_k y_k y_k^T */
static void update_covariance(stance_cmaes *es, int hsig, const double *wo)
{
    int n = es->n, i, j, k;
    double c1a = es->c1 * (hsig ? 0.0 : es->cc * (2.0 - es->cc));
    double decay = 1.0 + c1a - es->c1 - es->cmu * es->wsum;
    for (i = 0; i < n; i++) {
        for (j = i; j < n; j++) {
            double acc = 0.0, v;
            for (k = 0; k < es->lambda; k++) {
                const double *y;
                if (wo[k] == 0.0) continue;
                y = es->y + (size_t)es->order[k] * n;
                acc += wo[k] * y[i] * y[j];
            }
            v = decay * es->C[(size_t)i * n + j] + es->c1 * es->pc[i] * es->pc[j]
              + es->cmu * acc;
            es->C[(size_t)i * n + j] = es->C[(size_t)j * n + i] = v;
        }
    }
}

int stance_cmaes_tell(stance_cmaes *es, const double *f)
{
    int n, lam, i, hsig;
    double *yw, *zw, *bz, *wo, ccn, nps;

    if (!es || !f) return STANCE_CMAES_ERR_ARG;
    if (!es->asked) return STANCE_CMAES_ERR_ORDER;
    n = es->n;
    lam = es->lambda;
    yw = es->work;
    zw = yw + n;
    bz = zw + n;
    wo = bz + n;   /* lambda */

    rank_candidates(es, f);
    recombine(es, yw, zw);
    nps = update_step_path(es, zw, bz);
    /* covariance path with the stall indicator h_sigma */
    hsig = nps / sqrt(1.0 - pow(1.0 - es->cs, 2.0 * (double)es->gen))
           < (1.4 + 2.0 / (n + 1.0)) * es->chin;
    ccn = sqrt(es->cc * (2.0 - es->cc) * es->mueff);
    for (i = 0; i < n; i++) es->pc[i] = (1.0 - es->cc) * es->pc[i] + (hsig ? ccn * yw[i] : 0.0);
    active_weights(es, wo);
    update_covariance(es, hsig, wo);

    /* cumulative step-size adaptation */
    es->sigma *= exp(es->cs / es->ds * (nps / es->chin - 1.0));
    /* flat fitness: escape by enlarging sigma */
    {
        int q = (int)ceil(0.7 * lam) - 1;
        if (q > 0 && f[es->order[0]] == f[es->order[q]]) es->sigma *= exp(0.2 + es->cs / es->ds);
    }
    /* lazy eigendecomposition */
    if ((double)(es->evals - es->eigen_evals) > es->eigen_gap) {
        es->eigen_evals = es->evals;
        if (update_eigen(es) != 0) {
            es->stop = check_stop(es, f) | STANCE_CMAES_STOP_NUMERIC;
            return STANCE_CMAES_OK;
        }
    }
    es->stop = check_stop(es, f);
    return STANCE_CMAES_OK;
}

/* the mean in the box (the other queries: src/search/cmaes_state.c) */
void stance_cmaes_mean(const stance_cmaes *es, double *x)
{
    to_box(es, es->mean, x);
}
