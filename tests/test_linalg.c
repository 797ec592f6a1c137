/* Tests of the small dense linear algebra (src/math/linalg.c), each against an
 * independent computation: the symmetric eigensolver on matrices with known spectra and
 * by reconstruction V D V^T = A, LU by the residual A x - b on random matrices and a
 * closed-form 3 x 3, Cholesky by L L^T = A on random SPD matrices, by A x = b and
 * A A^-1 = I, and by a closed-form 2 x 2; the refusals of singular or indefinite ones. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "stance/base/rng.h"
#include "stance/math/linalg.h"

#define NMAX 24

/* the eigensolver on matrices with known decompositions */
static void check_eigen(int n, const double *A, const double *known, const char *what)
{
    double *V = malloc(sizeof(double) * n * n), *ev = malloc(sizeof(double) * n);
    double *work = malloc(sizeof(double) * (n * n + 3 * n));
    double scale = 0, err_rec = 0, err_orth = 0, err_ev = 0;
    int i, j, k, rc;
    if (!V || !ev || !work) goto done;
    rc = stance_eigen_sym(n, A, V, ev, work);
    CHECK_MSG(rc == 0, "%s: no convergence", what);
    for (i = 0; i < n * n; i++) scale = fmax(scale, fabs(A[i]));
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            double r = 0, o = 0;
            for (k = 0; k < n; k++) {
                r += V[i * n + k] * ev[k] * V[j * n + k];
                o += V[k * n + i] * V[k * n + j];
            }
            err_rec = fmax(err_rec, fabs(r - A[i * n + j]));
            err_orth = fmax(err_orth, fabs(o - (i == j)));
        }
    for (i = 0; i + 1 < n; i++) CHECK(ev[i] <= ev[i + 1]);
    if (known)
        for (i = 0; i < n; i++) err_ev = fmax(err_ev, fabs(ev[i] - known[i]));
    CHECK_MSG(err_rec <= 1e-12 * fmax(1.0, scale), "%s: |V L V^T - A| = %g", what, err_rec);
    CHECK_MSG(err_orth <= 1e-12, "%s: |V^T V - I| = %g", what, err_orth);
    CHECK_MSG(err_ev <= 1e-12 * fmax(1.0, scale), "%s: eigenvalue error %g", what, err_ev);
done:
    free(V);
    free(ev);
    free(work);
}

static void test_eigen(void)
{
    enum { M = 22 };
    double A[M * M], Q[M * M], lam[M], v[M], vv = 0;
    int i, j, k, n;

    /* the second-difference matrix tridiag(-1, 2, -1): 2 - 2 cos(k pi / (n + 1)) */
    for (n = 1; n <= M; n += 7) {
        for (i = 0; i < n * n; i++) A[i] = 0;
        for (i = 0; i < n; i++) {
            A[i * n + i] = 2;
            if (i + 1 < n) A[i * n + i + 1] = A[(i + 1) * n + i] = -1;
        }
        for (k = 0; k < n; k++) lam[k] = 2 - 2 * cos((k + 1) * 3.14159265358979323846 / (n + 1));
        check_eigen(n, A, lam, "second difference");
    }
    /* Q diag(lam) Q^T with the reflection Q = I - 2 v v^T / v^T v, a dense matrix with
     * spread, repeated and negative eigenvalues */
    for (i = 0; i < M; i++) { v[i] = sin(1.0 + i) + 0.1 * i; vv += v[i] * v[i]; }
    for (i = 0; i < M; i++)
        for (j = 0; j < M; j++) Q[i * M + j] = (i == j) - 2 * v[i] * v[j] / vv;
    for (k = 0; k < M; k++) lam[k] = k < 3 ? -2.0 : k < 6 ? 1.0 : pow(10.0, 0.4 * (k - 6));
    for (i = 0; i < M; i++)
        for (j = 0; j < M; j++) {
            double s = 0;
            for (k = 0; k < M; k++) s += Q[i * M + k] * lam[k] * Q[j * M + k];
            A[i * M + j] = s;
        }
    for (i = 0; i < M; i++)
        for (j = 0; j < i; j++) A[i * M + j] = A[j * M + i];   /* exactly symmetric */
    check_eigen(M, A, lam, "reflected diagonal");
    /* diagonal, unsorted; and a 2 x 2 */
    for (i = 0; i < M * M; i++) A[i] = 0;
    for (i = 0; i < M; i++) A[i * M + i] = (double)((i * 7) % M);
    for (k = 0; k < M; k++) lam[k] = k;
    check_eigen(M, A, lam, "diagonal");
    {
        double A2[4] = { 2, 1, 1, 2 }, l2[2] = { 1, 3 };
        check_eigen(2, A2, l2, "2 x 2");
    }
}

/* random symmetric matrices from a fixed seed: reconstruction and orthogonality */
static void test_eigen_random(void)
{
    stance_rng g;
    double A[NMAX * NMAX];
    int n, i, j;
    stance_rng_seed(&g, 11);
    for (n = 1; n <= NMAX; n += 5) {
        for (i = 0; i < n; i++)
            for (j = i; j < n; j++)
                A[i * n + j] = A[j * n + i] = 2.0 * stance_rng_uniform(&g) - 1.0;
        check_eigen(n, A, NULL, "random symmetric");
    }
    {
        double work[3];
        CHECK(stance_eigen_sym(0, A, A, A, work) == -1);
    }
}

/* random A (n x n) with a dominant diagonal; b random; residual |A x - b| */
static void test_lu(void)
{
    stance_rng g;
    double A[NMAX * NMAX], F[NMAX * NMAX], b[NMAX], x[NMAX];
    int piv[NMAX], n, i, j;
    stance_rng_seed(&g, 7);
    for (n = 1; n <= NMAX; n += 4) {
        double worst = 0.0;
        for (i = 0; i < n * n; i++) A[i] = 2.0 * stance_rng_uniform(&g) - 1.0;
        for (i = 0; i < n; i++) b[i] = 2.0 * stance_rng_uniform(&g) - 1.0;
        memcpy(F, A, sizeof(double) * n * n);
        memcpy(x, b, sizeof(double) * n);
        CHECK(stance_lu_factor(n, F, piv) == 0);
        for (i = 0; i < n; i++) CHECK(piv[i] >= i && piv[i] < n);
        stance_lu_solve(n, F, piv, x);
        for (i = 0; i < n; i++) {
            double r = -b[i];
            for (j = 0; j < n; j++) r += A[i * n + j] * x[j];
            worst = fmax(worst, fabs(r));
        }
        CHECK_MSG(worst < 1e-10, "lu n = %d: |A x - b| = %g", n, worst);
    }
    /* closed form: a permutation-needing 3 x 3 with x = (1, 2, 3) */
    {
        double A3[9] = { 0, 2, 1,  1, 1, 1,  2, 0, 3 }, b3[3], F3[9];
        int p3[3];
        b3[0] = 0 * 1 + 2 * 2 + 1 * 3;
        b3[1] = 1 * 1 + 1 * 2 + 1 * 3;
        b3[2] = 2 * 1 + 0 * 2 + 3 * 3;
        memcpy(F3, A3, sizeof F3);
        CHECK(stance_lu_factor(3, F3, p3) == 0);
        CHECK(p3[0] == 2);                  /* the largest |a_i0| is row 2 */
        stance_lu_solve(3, F3, p3, b3);
        CHECK_NEAR(b3[0], 1.0, 1e-14);
        CHECK_NEAR(b3[1], 2.0, 1e-14);
        CHECK_NEAR(b3[2], 3.0, 1e-14);
    }
    /* singular: two equal rows */
    {
        double S[9] = { 1, 2, 3,  1, 2, 3,  0, 1, 5 };
        int p3[3];
        CHECK(stance_lu_factor(3, S, p3) == 1);
    }
}

/* A^-1 from the factor L written out column by column: L y = e_k forward, then
 * L^T x = y backward, each element's sum in a local */
static void ref_cholesky_inverse(int n, const double *L, double *Ai)
{
    double x[NMAX];
    int i, j, k;
    for (k = 0; k < n; k++) {
        for (i = 0; i < n; i++) {
            double t = i == k ? 1.0 : 0.0;
            for (j = 0; j < i; j++) t -= L[n * i + j] * x[j];
            x[i] = t / L[n * i + i];
        }
        for (i = n - 1; i >= 0; i--) {
            double t = x[i];
            for (j = i + 1; j < n; j++) t -= L[n * j + i] * x[j];
            x[i] = t / L[n * i + i];
        }
        for (i = 0; i < n; i++) Ai[n * i + k] = x[i];
    }
}

/* the inverse from the factor is the column-by-column substitution, bit for bit, for
 * every size 1..6 (the ABA's joint inverses) and for NMAX, at random SPD matrices */
static void test_cholesky_inverse_bits(void)
{
    stance_rng g;
    double B[NMAX * NMAX], A[NMAX * NMAX], L[NMAX * NMAX], Ai[NMAX * NMAX], Ar[NMAX * NMAX];
    int n, i, j, k, trial, same = 1, ntried = 0;
    stance_rng_seed(&g, 11);
    for (trial = 0; trial < 200; trial++) {
        n = trial < 190 ? 1 + trial % 6 : NMAX;
        for (i = 0; i < n * n; i++) B[i] = 2.0 * stance_rng_uniform(&g) - 1.0;
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) {
                double s = i == j ? 0.01 * (trial % 7) : 0.0;
                for (k = 0; k < n; k++) s += B[i * n + k] * B[j * n + k];
                A[i * n + j] = s;
            }
        if (stance_cholesky_factor(n, A, L)) continue;
        stance_cholesky_inverse(n, L, Ai);
        ref_cholesky_inverse(n, L, Ar);
        same &= memcmp(Ai, Ar, (size_t)(n * n) * sizeof *Ai) == 0;
        ntried++;
    }
    CHECK_MSG(same, "cholesky inverse differs from the column-by-column substitution in its bits");
    CHECK_MSG(ntried > 180, "%d matrices inverted", ntried);
}

/* SPD A = B B^T + n I from a fixed seed: L L^T = A, A x = b, A A^-1 = I */
static void test_cholesky(void)
{
    stance_rng g;
    double B[NMAX * NMAX], A[NMAX * NMAX], L[NMAX * NMAX], Ai[NMAX * NMAX];
    double b[NMAX], x[NMAX];
    int n, i, j, k;
    stance_rng_seed(&g, 3);
    for (n = 1; n <= NMAX; n += 3) {
        double e_llt = 0.0, e_res = 0.0, e_inv = 0.0;
        for (i = 0; i < n * n; i++) B[i] = 2.0 * stance_rng_uniform(&g) - 1.0;
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) {
                double s = i == j ? (double)n : 0.0;
                for (k = 0; k < n; k++) s += B[i * n + k] * B[j * n + k];
                A[i * n + j] = s;
            }
        for (i = 0; i < n; i++) b[i] = 2.0 * stance_rng_uniform(&g) - 1.0;
        for (i = 0; i < n * n; i++) L[i] = NAN;      /* the upper triangle stays unwritten */
        CHECK(stance_cholesky_factor(n, A, L) == 0);
        for (i = 0; i < n; i++) {
            CHECK(L[i * n + i] > 0.0);
            for (j = i + 1; j < n; j++) CHECK(isnan(L[i * n + j]));
        }
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) {
                double s = 0.0;
                for (k = 0; k <= (i < j ? i : j); k++) s += L[i * n + k] * L[j * n + k];
                e_llt = fmax(e_llt, fabs(s - A[i * n + j]));
            }
        stance_cholesky_solve(n, L, b, x);
        for (i = 0; i < n; i++) {
            double r = -b[i];
            for (j = 0; j < n; j++) r += A[i * n + j] * x[j];
            e_res = fmax(e_res, fabs(r));
        }
        stance_cholesky_inverse(n, L, Ai);
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) {
                double s = 0.0;
                for (k = 0; k < n; k++) s += A[i * n + k] * Ai[k * n + j];
                e_inv = fmax(e_inv, fabs(s - (i == j)));
            }
        CHECK_MSG(e_llt < 1e-12 * n * n, "cholesky n = %d: |L L^T - A| = %g", n, e_llt);
        CHECK_MSG(e_res < 1e-12, "cholesky n = %d: |A x - b| = %g", n, e_res);
        CHECK_MSG(e_inv < 1e-12, "cholesky n = %d: |A A^-1 - I| = %g", n, e_inv);
    }
    /* closed form: [[4, 2], [2, 5]] = L L^T with L = [[2, 0], [1, 2]] */
    {
        double A2[4] = { 4, 2, 2, 5 }, L2[4] = { 0, 0, 0, 0 }, I2[4], b2[2] = { 6, 7 }, x2[2];
        CHECK(stance_cholesky_factor(2, A2, L2) == 0);
        CHECK_NEAR(L2[0], 2.0, 0.0);
        CHECK_NEAR(L2[2], 1.0, 0.0);
        CHECK_NEAR(L2[3], 2.0, 0.0);
        stance_cholesky_solve(2, L2, b2, x2);     /* 4 x + 2 y = 6, 2 x + 5 y = 7: (1, 1) */
        CHECK_NEAR(x2[0], 1.0, 1e-15);
        CHECK_NEAR(x2[1], 1.0, 1e-15);
        stance_cholesky_inverse(2, L2, I2);       /* (1/16) [[5, -2], [-2, 4]] */
        CHECK_NEAR(I2[0], 5.0 / 16, 1e-15);
        CHECK_NEAR(I2[1], -2.0 / 16, 1e-15);
        CHECK_NEAR(I2[2], -2.0 / 16, 1e-15);
        CHECK_NEAR(I2[3], 4.0 / 16, 1e-15);
    }
    /* indefinite and rank-deficient matrices are refused */
    {
        double Aind[4] = { 1, 2, 2, 1 }, Arank[4] = { 1, 1, 1, 1 }, L2[4];
        CHECK(stance_cholesky_factor(2, Aind, L2) == -1);
        CHECK(stance_cholesky_factor(2, Arank, L2) == -1);
    }
}

int main(void)
{
    test_eigen();
    test_eigen_random();
    test_lu();
    test_cholesky();
    test_cholesky_inverse_bits();
    return check_report("test_linalg");
}
