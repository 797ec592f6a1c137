/* Tests of the embedded CMA-ES (src/search/cmaes.c): convergence and evaluation counts on the
 * 22-dimensional sphere, ellipsoid and Rosenbrock functions against pycma / python
 * cmaes, determinism, tell-order independence, checkpoints, bounds, the termination criteria and argument checking. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "stance/search/cmaes.h"

#define N 22
#define LAM 18

enum { SPHERE, ELLI, ROSEN, SHIFTED };

static double fun(int which, int n, const double *x)
{
    double f = 0.0;
    int i;
    switch (which) {
    case SPHERE:
        for (i = 0; i < n; i++) f += x[i] * x[i];
        break;
    case ELLI:
        for (i = 0; i < n; i++) f += pow(10.0, 6.0 * i / (n - 1)) * x[i] * x[i];
        break;
    case ROSEN:
        for (i = 0; i + 1 < n; i++) {
            double a = x[i] * x[i] - x[i + 1], b = 1.0 - x[i];
            f += 100.0 * a * a + b * b;
        }
        break;
    default:   /* sphere centred at c_i = -1 (even i) or 0.5 (odd i) */
        for (i = 0; i < n; i++) {
            double c = i % 2 ? 0.5 : -1.0;
            f += (x[i] - c) * (x[i] - c);
        }
        break;
    }
    return f;
}

static stance_cmaes *make(int n, int lambda, uint64_t seed, double x0v, stance_cmaes_opts *o)
{
    stance_cmaes_opts def;
    double x0[64];
    char err[256];
    int i;
    stance_cmaes *es;
    if (!o) { stance_cmaes_opts_default(&def); o = &def; }
    o->lambda = lambda;
    o->seed = seed;
    for (i = 0; i < n; i++) x0[i] = x0v;
    es = stance_cmaes_create(n, x0, o, err, sizeof err);
    CHECK_MSG(es != NULL, "%s", err);
    return es;
}

/* one generation: ask, evaluate (in the order perm, or 0..lambda-1), tell */
static void generation(stance_cmaes *es, int which, double *X, double *F, const int *perm)
{
    int n = stance_cmaes_dim(es), lam = stance_cmaes_lambda(es), k;
    stance_cmaes_ask(es, X);
    for (k = 0; k < lam; k++) {
        int c = perm ? perm[k] : k;
        F[c] = fun(which, n, X + (size_t)c * n);
    }
    stance_cmaes_tell(es, F);
}

/* FNV-1a over the bytes of an array */
static uint64_t fnv(uint64_t h, const void *p, size_t len)
{
    const unsigned char *b = p;
    size_t i;
    for (i = 0; i < len; i++) { h ^= b[i]; h *= 1099511628211ULL; }
    return h;
}

static int cmp_long(const void *a, const void *b)
{
    long x = *(const long *)a, y = *(const long *)b;
    return x < y ? -1 : x > y;
}

/* evaluations until the best cost < 1e-10 (whole generations), -1 if it stopped first */
static long run_to_target(int which, uint64_t seed, double *fbest)
{
    stance_cmaes_opts o;
    double X[LAM * N], F[LAM];
    stance_cmaes *es;
    long evals = -1;
    stance_cmaes_opts_default(&o);
    o.sigma0 = 0.5;
    o.ftarget = 1e-10;
    o.max_evals = 200000;
    es = make(N, LAM, seed, which == ROSEN ? 0.0 : 0.3, &o);
    if (!es) return -1;
    while (!stance_cmaes_stop(es)) generation(es, which, X, F, NULL);
    *fbest = stance_cmaes_best_f(es);
    if (*fbest < 1e-10) evals = stance_cmaes_evaluations(es);
    stance_cmaes_free(es);
    return evals;
}

/* Median evaluations over 5 converged seeds against python cmaes 0.9.1 (limit 1.3x)
 * and pycma 4.4.0 with active CMA (printed for comparison). Sphere and ellipsoid use
 * seeds 1..5. On Rosenbrock a few percent of runs end in its local minimum near
 * (-1, 1, ..., 1), f = 3.9866 (5 of seeds 1..200 here, seeds 3 and 6 among them), so
 * it takes the first 5 converged of seeds 1..8 and fails if more than 2 are trapped. */
static void test_benchmarks(void)
{
    static const char *const name[3] = { "sphere", "ellipsoid", "rosenbrock" };
    static const long ref_cmaes[3] = { 3888, 16164, 23040 };
    static const long ref_pycma[3] = { 3888, 15786, 22230 };
    int which;
    for (which = SPHERE; which <= ROSEN; which++) {
        long ev[5], sorted[5];
        int got = 0, trapped = 0;
        uint64_t seed;
        char line[256];
        size_t pos = 0;
        for (seed = 1; got < 5 && seed <= (which == ROSEN ? 8u : 5u); seed++) {
            double fb = 0;
            long e = run_to_target(which, seed, &fb);
            if (e > 0) {
                ev[got++] = e;
                pos += (size_t)snprintf(line + pos, sizeof line - pos, " s%d:%ld", (int)seed, e);
            } else {
                trapped++;
                pos += (size_t)snprintf(line + pos, sizeof line - pos, " s%d:stuck(f=%.3g)",
                                        (int)seed, fb);
            }
        }
        CHECK_MSG(got == 5, "%s: only %d of the seeds reached 1e-10", name[which], got);
        CHECK(trapped <= (which == ROSEN ? 2 : 0));
        if (got == 5) {
            memcpy(sorted, ev, sizeof ev);
            qsort(sorted, 5, sizeof sorted[0], cmp_long);
            printf("  %-10s median %6ld evaluations (python cmaes %ld, pycma %ld) |%s\n",
                   name[which], sorted[2], ref_cmaes[which], ref_pycma[which], line);
            CHECK_MSG(sorted[2] <= 1.3 * ref_cmaes[which], "%s median %ld > 1.3 x %ld",
                      name[which], sorted[2], ref_cmaes[which]);
        }
    }
}

/* strategy parameters against the formulas of the tutorial's Table 1 */
static void test_parameters(void)
{
    stance_cmaes *es = make(N, LAM, 1, 0.3, NULL);
    double wp[LAM], sp = 0, sp2 = 0, mueff, c1, cmu, sneg = 0, sn = 0, sn2 = 0;
    int i;
    if (!es) return;
    for (i = 0; i < LAM; i++) wp[i] = log(9.5) - log(i + 1.0);
    for (i = 0; i < 9; i++) { sp += wp[i]; sp2 += wp[i] * wp[i]; }
    for (i = 9; i < LAM; i++) { sn += wp[i]; sn2 += wp[i] * wp[i]; }
    mueff = sp * sp / sp2;
    c1 = 2.0 / (23.3 * 23.3 + mueff);
    cmu = 2.0 * (mueff - 2.0 + 1.0 / mueff) / (24.0 * 24.0 + mueff);
    CHECK(es->mu == 9);
    CHECK_REL(es->mueff, mueff, 1e-14);
    CHECK_REL(es->c1, c1, 1e-14);
    CHECK_REL(es->cmu, cmu, 1e-14);
    CHECK_REL(es->cs, (mueff + 2) / (N + mueff + 5), 1e-14);
    CHECK_REL(es->cc, (4 + mueff / N) / (N + 4 + 2 * mueff / N), 1e-14);
    CHECK_REL(es->ds, 1 + es->cs, 1e-14);   /* sqrt((mueff-1)/(n+1)) < 1 here */
    for (i = 0; i < 9; i++) CHECK_REL(es->w[i], wp[i] / sp, 1e-14);
    for (i = 9; i < LAM; i++) sneg += es->w[i];
    {
        double amu = 1 + c1 / cmu, ameff = 1 + 2 * (sn * sn / sn2) / (mueff + 2);
        double apos = (1 - c1 - cmu) / (N * cmu);
        double a = fmin(amu, fmin(ameff, apos));
        CHECK_REL(sneg, -a, 1e-13);
    }
    CHECK(es->eigen_gap < LAM);   /* eigendecomposition every generation at n = 22 */
    stance_cmaes_free(es);
}

/* same seed: the same bits, generation by generation; another seed: different */
static void test_determinism(void)
{
    uint64_t h[3] = { 14695981039346656037ULL, 14695981039346656037ULL,
                      14695981039346656037ULL };
    stance_cmaes *es[3];
    double X[LAM * N], F[LAM];
    int r, g, same = 1;
    es[0] = make(N, LAM, 7, 0.3, NULL);
    es[1] = make(N, LAM, 7, 0.3, NULL);
    es[2] = make(N, LAM, 8, 0.3, NULL);
    if (!es[0] || !es[1] || !es[2]) return;
    for (g = 0; g < 150; g++) {
        uint64_t hg[3];
        for (r = 0; r < 3; r++) {
            generation(es[r], ELLI, X, F, NULL);
            h[r] = fnv(h[r], X, sizeof X);
            h[r] = fnv(h[r], F, sizeof F);
            hg[r] = h[r];
        }
        if (hg[0] != hg[1]) same = 0;
    }
    CHECK(same);
    CHECK(h[0] != h[2]);
    CHECK(stance_cmaes_sigma(es[0]) == stance_cmaes_sigma(es[1]));
    CHECK(stance_cmaes_best_f(es[0]) == stance_cmaes_best_f(es[1]));
    CHECK(stance_cmaes_best_f(es[0]) != stance_cmaes_best_f(es[2]));
    for (r = 0; r < 3; r++) stance_cmaes_free(es[r]);
}

static void shuffle(int *p, int n, uint64_t *s)
{
    int i;
    for (i = 0; i < n; i++) p[i] = i;
    for (i = n - 1; i > 0; i--) {
        int j, t;
        *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
        j = (int)((*s >> 33) % (uint64_t)(i + 1));
        t = p[i]; p[i] = p[j]; p[j] = t;
    }
}

/* evaluation order does not matter; neither do ties between costs */
static void test_order_independence(void)
{
    stance_cmaes *a = make(N, LAM, 3, 0.3, NULL), *b = make(N, LAM, 3, 0.3, NULL);
    double X[LAM * N], F[LAM], Xb[LAM * N], Fb[LAM];
    int perm[LAM], g, same = 1, k;
    uint64_t s = 12345;
    size_t len;
    unsigned char *ba, *bb;
    if (!a || !b) return;
    for (g = 0; g < 200; g++) {
        shuffle(perm, LAM, &s);
        generation(a, ROSEN, X, F, NULL);
        generation(b, ROSEN, Xb, Fb, perm);
        if (memcmp(X, Xb, sizeof X) || memcmp(F, Fb, sizeof F)) same = 0;
    }
    /* ties: costs rounded to a coarse grid, told after evaluating in reverse */
    for (g = 0; g < 50; g++) {
        stance_cmaes_ask(a, X);
        stance_cmaes_ask(b, Xb);
        for (k = 0; k < LAM; k++) F[k] = floor(fun(ROSEN, N, X + k * N));
        for (k = LAM - 1; k >= 0; k--) Fb[k] = floor(fun(ROSEN, N, Xb + k * N));
        stance_cmaes_tell(a, F);
        stance_cmaes_tell(b, Fb);
    }
    CHECK(same);
    len = stance_cmaes_save_size(a);
    ba = malloc(len);
    bb = malloc(len);
    if (ba && bb) {
        CHECK(stance_cmaes_save(a, ba, len) == len);
        CHECK(stance_cmaes_save(b, bb, len) == len);
        CHECK(memcmp(ba, bb, len) == 0);
    }
    free(ba);
    free(bb);
    stance_cmaes_free(a);
    stance_cmaes_free(b);
}

/* checkpoint mid-run (between generations and between ask and tell) and continue */
static void test_checkpoint(void)
{
    stance_cmaes *ref = make(N, LAM, 11, 0.3, NULL), *res = NULL, *res2 = NULL;
    double X[LAM * N], F[LAM], X2[LAM * N], F2[LAM];
    size_t len = ref ? stance_cmaes_save_size(ref) : 0;
    unsigned char *blob = malloc(len ? len : 1), *blob2 = malloc(len ? len : 1);
    unsigned char *end1 = malloc(len ? len : 1), *end2 = malloc(len ? len : 1);
    char err[256];
    int g, same = 1;
    if (!ref || !blob || !blob2 || !end1 || !end2) goto done;
    for (g = 0; g < 80; g++) generation(ref, ELLI, X, F, NULL);
    CHECK(stance_cmaes_save(ref, blob, len) == len);
    CHECK(stance_cmaes_save(ref, blob, len - 1) == 0);
    res = stance_cmaes_create_from_blob(blob, len, err, sizeof err);
    CHECK_MSG(res != NULL, "%s", err);
    if (!res) goto done;
    /* the reference continues; the restored copy follows, and is checkpointed again
     * between its ask and its tell halfway */
    for (g = 0; g < 120; g++) {
        generation(ref, ELLI, X, F, NULL);
        if (g == 60) {
            stance_cmaes_opts o;
            stance_cmaes_opts_default(&o);
            o.lambda = LAM;
            o.seed = 999;          /* replaced by the blob */
            o.sigma0 = 3.0;
            stance_cmaes_ask(res, X2);
            CHECK(stance_cmaes_save(res, blob2, len) == len);
            stance_cmaes_free(res);
            res = NULL;
            res2 = stance_cmaes_create(N, NULL, &o, err, sizeof err);
            CHECK_MSG(res2 && stance_cmaes_restore(res2, blob2, len, err, sizeof err) == 0,
                      "%s", err);
            if (!res2) goto done;
            stance_cmaes_ask(res2, X2);   /* the same pending candidates again */
            if (memcmp(X, X2, sizeof X)) same = 0;
            for (int k = 0; k < LAM; k++) F2[k] = fun(ELLI, N, X2 + k * N);
            stance_cmaes_tell(res2, F2);
        } else {
            generation(g < 60 ? res : res2, ELLI, X2, F2, NULL);
            if (memcmp(X, X2, sizeof X)) same = 0;
        }
    }
    CHECK(same);
    CHECK(stance_cmaes_save(ref, end1, len) == len);
    CHECK(stance_cmaes_save(res2, end2, len) == len);
    CHECK(memcmp(end1, end2, len) == 0);
    CHECK(stance_cmaes_generation(res2) == 200);
    CHECK(stance_cmaes_evaluations(res2) == 200 * LAM);
done:
    stance_cmaes_free(ref);
    stance_cmaes_free(res);
    stance_cmaes_free(res2);
    free(blob);
    free(blob2);
    free(end1);
    free(end2);
}

/* damaged blobs are refused with a message, and the target is left as it was */
static void test_corrupted(void)
{
    stance_cmaes *es = make(N, LAM, 5, 0.3, NULL), *other = make(5, 8, 5, 0.3, NULL);
    double X[LAM * N], F[LAM];
    size_t len = es ? stance_cmaes_save_size(es) : 0, i;
    unsigned char *blob = malloc(len + 8), *bad = malloc(len + 8), *before = malloc(len);
    unsigned char *after = malloc(len);
    char err[256];
    int g, n = 0, lam = 0;
    if (!es || !other || !blob || !bad || !before || !after) goto done;
    for (g = 0; g < 20; g++) generation(es, SPHERE, X, F, NULL);
    stance_cmaes_save(es, blob, len);
    for (g = 0; g < 5; g++) generation(es, SPHERE, X, F, NULL);
    stance_cmaes_save(es, before, len);
    CHECK(stance_cmaes_blob_info(blob, len, &n, &lam, err, sizeof err) == 0);
    CHECK(n == N && lam == LAM);

    /* one flipped bit anywhere in the middle */
    for (i = 30; i < len - 4; i += len / 7) {
        memcpy(bad, blob, len);
        bad[i] ^= 0x10;
        err[0] = '\0';
        CHECK(stance_cmaes_restore(es, bad, len, err, sizeof err) == -1);
        CHECK_MSG(strstr(err, "checksum") != NULL, "message: %s", err);
    }
    /* truncated, extended */
    CHECK(stance_cmaes_restore(es, blob, len - 9, err, sizeof err) == -1);
    CHECK_MSG(strstr(err, "length") != NULL, "message: %s", err);
    memcpy(bad, blob, len);
    memset(bad + len, 0, 8);
    CHECK(stance_cmaes_restore(es, bad, len + 8, err, sizeof err) == -1);
    /* magic, version */
    memcpy(bad, blob, len);
    bad[0] = 'X';
    CHECK(stance_cmaes_restore(es, bad, len, err, sizeof err) == -1);
    CHECK_MSG(strstr(err, "magic") != NULL, "message: %s", err);
    memcpy(bad, blob, len);
    bad[8] = 2;
    CHECK(stance_cmaes_restore(es, bad, len, err, sizeof err) == -1);
    CHECK_MSG(strstr(err, "version") != NULL, "message: %s", err);
    CHECK(stance_cmaes_restore(es, blob, 10, err, sizeof err) == -1);
    CHECK(stance_cmaes_restore(es, NULL, len, err, sizeof err) == -1);
    CHECK(stance_cmaes_create_from_blob(bad, len, err, sizeof err) == NULL);
    /* a valid blob for another dimension */
    CHECK(stance_cmaes_restore(other, blob, len, err, sizeof err) == -1);
    CHECK_MSG(strstr(err, "n = 22") != NULL, "message: %s", err);
    /* nothing changed by the refused restores */
    stance_cmaes_save(es, after, len);
    CHECK(memcmp(before, after, len) == 0);
    /* and the good blob still loads */
    CHECK(stance_cmaes_restore(es, blob, len, err, sizeof err) == 0);
    CHECK(stance_cmaes_generation(es) == 20);
done:
    stance_cmaes_free(es);
    stance_cmaes_free(other);
    free(blob);
    free(bad);
    free(before);
    free(after);
}

/* every candidate inside the bounds; a boundary optimum with nonzero gradient found */
static void test_bounds(void)
{
    stance_cmaes_opts o;
    double lo[N], hi[N], X[LAM * N], F[LAM], x0[N], m[N];
    stance_cmaes *es;
    char err[256];
    int i, k, inside = 1, inside2 = 1;
    long g;
    double fstar = 11.0;   /* 11 coordinates with c = -1 held at 0 */

    for (i = 0; i < N; i++) { lo[i] = 0.0; hi[i] = INFINITY; x0[i] = 0.3; }
    stance_cmaes_opts_default(&o);
    o.lambda = LAM;
    o.seed = 2;
    o.lower = lo;
    o.upper = hi;
    o.sigma0 = 0.5;
    o.ftarget = fstar + 1e-10;
    o.max_evals = 200000;
    es = stance_cmaes_create(N, x0, &o, err, sizeof err);
    CHECK_MSG(es != NULL, "%s", err);
    if (!es) return;
    while (!stance_cmaes_stop(es)) {
        stance_cmaes_ask(es, X);
        for (k = 0; k < LAM * N; k++)
            if (!(X[k] >= 0.0)) inside = 0;
        for (k = 0; k < LAM; k++) F[k] = fun(SHIFTED, N, X + k * N);
        stance_cmaes_tell(es, F);
    }
    CHECK(inside);
    CHECK_MSG(stance_cmaes_best_f(es) - fstar < 1e-10, "bounded: f - f* = %g after %ld evals",
              stance_cmaes_best_f(es) - fstar, stance_cmaes_evaluations(es));
    printf("  bounded shifted sphere (x >= 0): f - f* < 1e-10 after %ld evaluations\n",
           stance_cmaes_evaluations(es));
    for (i = 0; i < N; i++) {
        double xs = i % 2 ? 0.5 : 0.0;
        CHECK(stance_cmaes_best_x(es)[i] >= 0.0);
        CHECK_NEAR(stance_cmaes_best_x(es)[i], xs, 1e-4);
    }
    stance_cmaes_mean(es, m);
    for (i = 0; i < N; i++) CHECK(m[i] >= 0.0);
    stance_cmaes_free(es);

    /* sphere with its optimum at the corner 0 of the bound */
    o.ftarget = 1e-10;
    o.seed = 3;
    es = stance_cmaes_create(N, x0, &o, err, sizeof err);
    if (!es) return;
    while (!stance_cmaes_stop(es)) generation(es, SPHERE, X, F, NULL);
    CHECK(stance_cmaes_best_f(es) < 1e-10);
    stance_cmaes_free(es);

    /* a box [0, 1] with a large step size: reflections at both ends */
    for (i = 0; i < N; i++) { hi[i] = 1.0; x0[i] = 0.9; }
    o.sigma0 = 3.0;
    o.ftarget = fstar + 1e-8;
    o.max_iter = 6000;
    es = stance_cmaes_create(N, x0, &o, err, sizeof err);
    if (!es) return;
    for (g = 0; !stance_cmaes_stop(es); g++) {
        stance_cmaes_ask(es, X);
        for (k = 0; k < LAM * N; k++)
            if (!(X[k] >= 0.0 && X[k] <= 1.0)) inside2 = 0;
        for (k = 0; k < LAM; k++) F[k] = fun(SHIFTED, N, X + k * N);
        stance_cmaes_tell(es, F);
    }
    CHECK(inside2);
    CHECK_MSG(stance_cmaes_best_f(es) - fstar < 1e-8, "box: f - f* = %g, sigma %g",
              stance_cmaes_best_f(es) - fstar, stance_cmaes_sigma(es));
    printf("  box [0, 1], sigma0 = 3: f - f* < 1e-8 after %ld evaluations\n",
           stance_cmaes_evaluations(es));
    stance_cmaes_free(es);

    /* x0 outside the bounds and inverted bounds are refused */
    x0[3] = -0.1;
    for (i = 0; i < N; i++) hi[i] = INFINITY;
    CHECK(stance_cmaes_create(N, x0, &o, err, sizeof err) == NULL);
    CHECK(strstr(err, "x0[3]") != NULL);
    x0[3] = 0.3;
    hi[5] = -1.0;
    CHECK(stance_cmaes_create(N, x0, &o, err, sizeof err) == NULL);
    CHECK(strstr(err, "coordinate 5") != NULL);
}

/* TolX on the sphere, max iterations, condition number */
static void test_termination(void)
{
    stance_cmaes_opts o;
    double X[LAM * N], F[LAM];
    stance_cmaes *es;
    char txt[128];
    int s;

    stance_cmaes_opts_default(&o);
    o.tol_fun = 0;   /* off, so that TolX (1e-12 sigma0) fires */
    es = make(N, LAM, 4, 0.3, &o);
    if (!es) return;
    while (!stance_cmaes_stop(es) && stance_cmaes_generation(es) < 5000)
        generation(es, SPHERE, X, F, NULL);
    s = stance_cmaes_stop(es);
    CHECK_MSG(s == STANCE_CMAES_STOP_TOLX, "stop: %s", stance_cmaes_stop_text(s, txt, sizeof txt));
    CHECK(stance_cmaes_best_f(es) < 1e-20);
    stance_cmaes_free(es);

    stance_cmaes_opts_default(&o);
    o.max_iter = 50;
    es = make(N, LAM, 4, 0.3, &o);
    if (!es) return;
    while (!stance_cmaes_stop(es)) generation(es, ROSEN, X, F, NULL);
    CHECK(stance_cmaes_stop(es) == STANCE_CMAES_STOP_MAXITER);
    CHECK(stance_cmaes_generation(es) == 50);
    stance_cmaes_free(es);

    stance_cmaes_opts_default(&o);
    o.max_evals = 100;
    es = make(N, LAM, 4, 0.3, &o);
    if (!es) return;
    while (!stance_cmaes_stop(es)) generation(es, SPHERE, X, F, NULL);
    CHECK(stance_cmaes_stop(es) == STANCE_CMAES_STOP_MAXEVALS);
    CHECK(stance_cmaes_evaluations(es) == 6 * LAM);
    stance_cmaes_free(es);

    /* an ellipsoid of condition 1e20 in 5-D: ConditionCov beyond 1e14 */
    {
        double X5[8 * 5], F5[8], x0[5] = { 1, 1, 1, 1, 1 };
        int k, i;
        char err[128];
        stance_cmaes_opts_default(&o);
        o.seed = 9;
        o.tol_fun = 0;
        es = stance_cmaes_create(5, x0, &o, err, sizeof err);
        if (!es) return;
        CHECK(stance_cmaes_lambda(es) == 8);
        while (!stance_cmaes_stop(es)) {
            stance_cmaes_ask(es, X5);
            for (k = 0; k < 8; k++) {
                F5[k] = 0;
                for (i = 0; i < 5; i++) F5[k] += pow(10.0, 5.0 * i) * X5[k * 5 + i] * X5[k * 5 + i];
            }
            stance_cmaes_tell(es, F5);
        }
        CHECK_MSG(stance_cmaes_stop(es) & STANCE_CMAES_STOP_CONDITION, "stop: %s",
                  stance_cmaes_stop_text(stance_cmaes_stop(es), txt, sizeof txt));
        CHECK(stance_cmaes_condition(es) > 1e14);
        stance_cmaes_free(es);
    }
    /* NaN costs are the worst, and do not poison the state */
    es = make(N, LAM, 4, 0.3, NULL);
    if (!es) return;
    {
        int g, k;
        for (g = 0; g < 100; g++) {
            stance_cmaes_ask(es, X);
            for (k = 0; k < LAM; k++) F[k] = k % 3 == 0 ? NAN : fun(SPHERE, N, X + k * N);
            stance_cmaes_tell(es, F);
        }
        CHECK(isfinite(stance_cmaes_best_f(es)) && stance_cmaes_best_f(es) < 1e-2);
        CHECK(!(stance_cmaes_stop(es) & STANCE_CMAES_STOP_NUMERIC));
    }
    stance_cmaes_free(es);
    CHECK(strcmp(stance_cmaes_stop_name(STANCE_CMAES_STOP_TOLX), "tolx") == 0);
    CHECK(strcmp(stance_cmaes_stop_text(STANCE_CMAES_STOP_TOLX | STANCE_CMAES_STOP_MAXITER,
                                        txt, sizeof txt), "maxiter tolx") == 0);
}

/* caller memory, misuse, bad arguments */
static void test_api(void)
{
    size_t sz = stance_cmaes_size(N, LAM);
    void *mem = malloc(sz);
    double x0[N], X[LAM * N], F[LAM];
    char err[256];
    stance_cmaes_opts o;
    stance_cmaes *es;
    int i;
    for (i = 0; i < N; i++) x0[i] = 0.3;
    stance_cmaes_opts_default(&o);
    o.lambda = LAM;
    CHECK(stance_cmaes_size(0, 0) == 0);
    CHECK(stance_cmaes_size(N, 0) == stance_cmaes_size(N, 4 + (int)(3 * log(22.0))));
    if (!mem) return;
    CHECK(stance_cmaes_init(mem, sz - 1, N, x0, &o, err, sizeof err) == NULL);
    CHECK(strstr(err, "memory") != NULL);
    es = stance_cmaes_init(mem, sz, N, x0, &o, err, sizeof err);
    CHECK(es == mem);
    if (es) {
        CHECK(stance_cmaes_tell(es, F) == STANCE_CMAES_ERR_ORDER);
        CHECK(stance_cmaes_ask(es, NULL) == STANCE_CMAES_ERR_ARG);
        CHECK(stance_cmaes_ask(es, X) == STANCE_CMAES_OK);
        for (i = 0; i < LAM; i++) F[i] = fun(SPHERE, N, X + i * N);
        CHECK(stance_cmaes_tell(es, F) == STANCE_CMAES_OK);
        CHECK(stance_cmaes_tell(es, F) == STANCE_CMAES_ERR_ORDER);
        CHECK(stance_cmaes_generation(es) == 1 && stance_cmaes_evaluations(es) == LAM);
        for (i = 0; i < LAM; i++) CHECK(stance_cmaes_best_f(es) <= F[i]);
    }
    free(mem);
    o.sigma0 = 0;
    CHECK(stance_cmaes_create(N, x0, &o, err, sizeof err) == NULL);
    CHECK(strstr(err, "sigma0") != NULL);
    o.sigma0 = 0.5;
    o.lambda = 1;
    CHECK(stance_cmaes_create(N, x0, &o, err, sizeof err) == NULL);
    x0[0] = NAN;
    o.lambda = 0;
    CHECK(stance_cmaes_create(N, x0, &o, err, sizeof err) == NULL);
    CHECK(stance_cmaes_create(0, x0, &o, err, sizeof err) == NULL);
    stance_cmaes_free(NULL);
}

int main(void)
{
    test_parameters();
    test_benchmarks();
    test_determinism();
    test_order_independence();
    test_checkpoint();
    test_corrupted();
    test_bounds();
    test_termination();
    test_api();
    return check_report("test_cmaes");
}
