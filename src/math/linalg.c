/* stance — small dense linear algebra (include/stance/math/linalg.h). */
#include "stance/math/linalg.h"

#include <float.h>
#include <math.h>
#include <stddef.h>

/* ---------------------------------------------------------------- eigendecomposition */

/* sqrt(a^2 + b^2) without overflow or harmful underflow */
static double hyp(double a, double b)
{
    double m, p, q;
    a = fabs(a);
    b = fabs(b);
    m = a > b ? a : b;
    if (m == 0.0) return 0.0;
    p = a / m;
    q = b / m;
    return m * sqrt(p * p + q * q);
}

/* is the off-diagonal e negligible next to the diagonal entries a, b? */
static int negligible(double e, double a, double b)
{
    return fabs(e) <= DBL_EPSILON * (fabs(a) + fabs(b)) || fabs(e) < DBL_MIN;
}

/* Householder reduction of the full symmetric T (n x n) to tridiagonal form: step k
 * zeroes column k below the sub-diagonal with H = I - beta v v^T acting on indices
 * k+1..n-1; v is kept in column k of T, alpha in e[k] (p: n scratch) */
static void householder_tridiagonalize(int n, double *T, double *e, double *beta, double *p)
{
    int i, j, k;
    for (k = 0; k < n; k++) { e[k] = 0.0; beta[k] = 0.0; }
    for (k = 0; k + 2 < n; k++) {
        int m = n - k - 1;
        double *S = T + (size_t)(k + 1) * n + (k + 1);   /* sub-block, row stride n */
        double scale = 0.0, ss = 0.0, alpha, vtv = 0.0, K = 0.0;
        for (i = 0; i < m; i++) {
            double a = fabs(T[(size_t)(k + 1 + i) * n + k]);
            if (a > scale) scale = a;
        }
        if (scale == 0.0) continue;
        for (i = 0; i < m; i++) {
            double a = T[(size_t)(k + 1 + i) * n + k] / scale;
            ss += a * a;
        }
        alpha = scale * sqrt(ss);
        if (T[(size_t)(k + 1) * n + k] >= 0.0) alpha = -alpha;
        /* v = x - alpha e_1 (no cancellation: alpha has the opposite sign of x_0) */
        T[(size_t)(k + 1) * n + k] -= alpha;
        for (i = 0; i < m; i++) {
            double a = T[(size_t)(k + 1 + i) * n + k];
            vtv += a * a;
        }
        e[k] = alpha;
        beta[k] = 2.0 / vtv;
        /* S <- H S H = S - v q^T - q v^T with p = beta S v, q = p - (beta/2)(v^T p) v */
        for (i = 0; i < m; i++) {
            double acc = 0.0;
            for (j = 0; j < m; j++) acc += S[(size_t)i * n + j] * T[(size_t)(k + 1 + j) * n + k];
            p[i] = beta[k] * acc;
        }
        for (i = 0; i < m; i++) K += T[(size_t)(k + 1 + i) * n + k] * p[i];
        K *= 0.5 * beta[k];
        for (i = 0; i < m; i++) p[i] -= K * T[(size_t)(k + 1 + i) * n + k];
        for (i = 0; i < m; i++) {
            double vi = T[(size_t)(k + 1 + i) * n + k], qi = p[i];
            for (j = 0; j < m; j++)
                S[(size_t)i * n + j] -= vi * p[j] + qi * T[(size_t)(k + 1 + j) * n + k];
        }
    }
}

/* V = H_0 H_1 ... H_{n-3}, accumulated from the last reflection backwards */
static void accumulate_reflections(int n, const double *T, const double *beta, double *V)
{
    int i, j, k;
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) V[(size_t)i * n + j] = i == j ? 1.0 : 0.0;
    for (k = n - 3; k >= 0; k--) {
        int m = n - k - 1;
        if (beta[k] == 0.0) continue;
        for (j = k + 1; j < n; j++) {
            double t = 0.0;
            for (i = 0; i < m; i++) t += T[(size_t)(k + 1 + i) * n + k] * V[(size_t)(k + 1 + i) * n + j];
            t *= beta[k];
            for (i = 0; i < m; i++) V[(size_t)(k + 1 + i) * n + j] -= t * T[(size_t)(k + 1 + i) * n + k];
        }
    }

}

/* implicit symmetric QR on the tridiagonal (ev, e), rotating V along: deflate converged
 * eigenvalues at the bottom, then chase a Givens bulge through the lowest unreduced
 * block [l, h] with the Wilkinson shift of its trailing 2 x 2. -1 if it does not
 * converge in 50 n sweeps */
static int tridiagonal_qr(int n, double *ev, double *e, double *V)
{
    int i, k, h, l, iter = 0;
    h = n - 1;
    while (h > 0) {
        double del, eh, den, mu, x, z;
        if (negligible(e[h - 1], ev[h - 1], ev[h])) {
            e[h - 1] = 0.0;
            h--;
            continue;
        }
        l = h - 1;
        while (l > 0 && !negligible(e[l - 1], ev[l - 1], ev[l])) l--;
        if (++iter > 50 * n) return -1;
        del = 0.5 * (ev[h - 1] - ev[h]);
        eh = e[h - 1];
        den = del + (del >= 0.0 ? 1.0 : -1.0) * hyp(del, eh);
        mu = ev[h] - eh * eh / den;
        x = ev[l] - mu;
        z = e[l];
        for (k = l; k < h; k++) {
            double r = hyp(x, z), c, s, a, b, d, cc, ss, cs;
            if (r == 0.0) { c = 1.0; s = 0.0; } else { c = x / r; s = z / r; }
            /* rotation G = [c s; -s c] on rows/columns k, k+1: T <- G T G^T */
            if (k > l) e[k - 1] = r;
            a = ev[k]; b = e[k]; d = ev[k + 1];
            cc = c * c; ss = s * s; cs = c * s;
            ev[k] = cc * a + 2.0 * cs * b + ss * d;
            ev[k + 1] = ss * a - 2.0 * cs * b + cc * d;
            e[k] = cs * (d - a) + (cc - ss) * b;
            if (k + 1 < h) {
                z = s * e[k + 1];        /* the bulge at (k+2, k) */
                e[k + 1] *= c;
                x = e[k];
            }
            /* V <- V G^T */
            for (i = 0; i < n; i++) {
                double vk = V[(size_t)i * n + k], vk1 = V[(size_t)i * n + k + 1];
                V[(size_t)i * n + k] = c * vk + s * vk1;
                V[(size_t)i * n + k + 1] = c * vk1 - s * vk;
            }
        }
    }

    return 0;
}

/* eigenvalues ascending, the columns of V following (selection sort) */
static void sort_eigen(int n, double *ev, double *V)
{
    int i, j, k;
    for (i = 0; i + 1 < n; i++) {
        int mi = i;
        for (j = i + 1; j < n; j++)
            if (ev[j] < ev[mi]) mi = j;
        if (mi != i) {
            double t = ev[i];
            ev[i] = ev[mi];
            ev[mi] = t;
            for (k = 0; k < n; k++) {
                t = V[(size_t)k * n + i];
                V[(size_t)k * n + i] = V[(size_t)k * n + mi];
                V[(size_t)k * n + mi] = t;
            }
        }
    }
}

int stance_eigen_sym(int n, const double *A, double *V, double *ev, double *work)
{
    double *T = work;                  /* n x n: the matrix being reduced            */
    double *e = work + (size_t)n * n;  /* n: sub-diagonal, e[i] couples i and i + 1  */
    double *beta = e + n;              /* n: Householder factors (0: no reflection)  */
    double *p = beta + n;              /* n: Householder scratch                     */
    int i, j;

    if (n < 1) return -1;
    /* full symmetric copy from the upper triangle */
    for (i = 0; i < n; i++)
        for (j = i; j < n; j++) T[(size_t)i * n + j] = T[(size_t)j * n + i] = A[(size_t)i * n + j];
    householder_tridiagonalize(n, T, e, beta, p);
    if (n >= 2) e[n - 2] = T[(size_t)(n - 1) * n + (n - 2)];
    for (i = 0; i < n; i++) ev[i] = T[(size_t)i * n + i];
    accumulate_reflections(n, T, beta, V);
    if (tridiagonal_qr(n, ev, e, V)) return -1;
    sort_eigen(n, ev, V);
    for (i = 0; i < n; i++)
        if (!isfinite(ev[i])) return -1;
    return 0;
}

/* ---------------------------------------------------------------- LU */

/* LU with partial pivoting of the n x n matrix A in place; 0, or 1 if singular */
int stance_lu_factor(int n, double *A, int *piv)
{
    int i, j, k;
    double scale = 0.0;
    for (i = 0; i < n * n; i++) if (fabs(A[i]) > scale) scale = fabs(A[i]);
    for (k = 0; k < n; k++) {
        int p = k;
        for (i = k + 1; i < n; i++)
            if (fabs(A[i * n + k]) > fabs(A[p * n + k])) p = i;
        piv[k] = p;
        if (!(fabs(A[p * n + k]) > 1e-14 * scale)) return 1;
        if (p != k)
            for (j = 0; j < n; j++) {
                double t = A[k * n + j];
                A[k * n + j] = A[p * n + j];
                A[p * n + j] = t;
            }
        for (i = k + 1; i < n; i++) {
            double l = A[i * n + k] /= A[k * n + k];
            for (j = k + 1; j < n; j++) A[i * n + j] -= l * A[k * n + j];
        }
    }
    return 0;
}

void stance_lu_solve(int n, const double *A, const int *piv, double *x)
{
    int i, j;
    for (i = 0; i < n; i++) {
        double t;
        if (piv[i] != i) { t = x[i]; x[i] = x[piv[i]]; x[piv[i]] = t; }
    }
    for (i = 1; i < n; i++)
        for (j = 0; j < i; j++) x[i] -= A[i * n + j] * x[j];
    for (i = n - 1; i >= 0; i--) {
        for (j = i + 1; j < n; j++) x[i] -= A[i * n + j] * x[j];
        x[i] /= A[i * n + i];
    }
}

/* ---------------------------------------------------------------- Cholesky */

int stance_cholesky_factor(int n, const double *A, double *L)
{
    double scale = 0.0;
    int i, j, k;
    for (i = 0; i < n; i++)
        if (A[n * i + i] > scale) scale = A[n * i + i];
    for (j = 0; j < n; j++) {
        double s = A[n * j + j];
        for (k = 0; k < j; k++) s -= L[n * j + k] * L[n * j + k];
        if (!(s > 1e-12 * scale)) return -1;
        L[n * j + j] = sqrt(s);
        for (i = j + 1; i < n; i++) {
            double t = A[n * i + j];
            for (k = 0; k < j; k++) t -= L[n * i + k] * L[n * j + k];
            L[n * i + j] = t / L[n * j + j];
        }
    }
    return 0;
}

/* L y = b forward, then L^T x = y backward, in place in x */
static void cholesky_subst(int n, const double *L, const double *b, double *x)
{
    int i, j;
    for (i = 0; i < n; i++) {
        double t = b[i];
        for (j = 0; j < i; j++) t -= L[n * i + j] * x[j];
        x[i] = t / L[n * i + i];
    }
    for (i = n - 1; i >= 0; i--) {
        double t = x[i];
        for (j = i + 1; j < n; j++) t -= L[n * j + i] * x[j];
        x[i] = t / L[n * i + i];
    }
}

void stance_cholesky_solve(int n, const double *L, const double *b, double *x)
{
    cholesky_subst(n, L, b, x);
}

/* column k of Ainv solves L L^T x = e_k: the forward then the backward substitution of
 * cholesky_subst, each column's operations in their order; three columns at a time
 * (their chains of divisions are independent and overlap), the last group repeating its
 * last column when fewer are left (the same operations on the same values) */
void stance_cholesky_inverse(int n, const double *L, double *Ainv)
{
    int k, i, j;
    for (k = 0; k < n; k += 3) {
        const int k0 = k, k1 = k + 1 < n ? k + 1 : n - 1, k2 = k + 2 < n ? k + 2 : n - 1;
        for (i = 0; i < n; i++) {
            double t0 = (i == k0) ? 1.0 : 0.0, t1 = (i == k1) ? 1.0 : 0.0;
            double t2 = (i == k2) ? 1.0 : 0.0, d = L[n * i + i];
            for (j = 0; j < i; j++) {
                double l = L[n * i + j];
                t0 -= l * Ainv[n * j + k0];
                t1 -= l * Ainv[n * j + k1];
                t2 -= l * Ainv[n * j + k2];
            }
            Ainv[n * i + k0] = t0 / d;
            Ainv[n * i + k1] = t1 / d;
            Ainv[n * i + k2] = t2 / d;
        }
        for (i = n - 1; i >= 0; i--) {
            double t0 = Ainv[n * i + k0], t1 = Ainv[n * i + k1], t2 = Ainv[n * i + k2];
            double d = L[n * i + i];
            for (j = i + 1; j < n; j++) {
                double l = L[n * j + i];
                t0 -= l * Ainv[n * j + k0];
                t1 -= l * Ainv[n * j + k1];
                t2 -= l * Ainv[n * j + k2];
            }
            Ainv[n * i + k0] = t0 / d;
            Ainv[n * i + k1] = t1 / d;
            Ainv[n * i + k2] = t2 / d;
        }
    }
}
