/* stance — the natural spline of odd degree 2m - 1 (include/stance/math/nspline.h).
 *
 * Unknowns: on each interval i (width h_i) the scaled coefficients
 * b_ij = a_ij h_i^j, j = 1 .. K = 2m - 1, of p_i(dx) = y_i + sum_j a_ij dx^j. Equations,
 * in this order (which keeps the matrix banded, m on each side of the diagonal):
 * the left end (f^(j)(x_0) = 0, j = m .. 2m-2, i.e. b_0j = 0); then for each interval
 * its right knot (sum_j b_ij = y_{i+1} - y_i) and, at each interior knot, the match of
 * derivatives 1 .. 2m-2 with the next interval (sum_k C(k,j) b_ik = (h_i/h_{i+1})^j
 * b_{i+1,j}); last the right end (sum_k C(k,j) b_{n-2,k} = 0, j = m .. 2m-2). Solved by
 * banded Gaussian elimination with partial pivoting. */
#include "stance/math/nspline.h"

#include <math.h>
#include <stdlib.h>

/* binomial coefficient C(k, j), small arguments */
static double binom(int k, int j)
{
    double r = 1.0;
    int i;
    for (i = 1; i <= j; i++) r = r * (double)(k - j + i) / (double)i;
    return r;
}

/* the banded system: A(r, c) at a[r * w + c - r + kl], c - r in [-kl, ku + kl] */
typedef struct {
    int n, kl, ku, w;
    double *a, *rhs;
} band;

static double *at(band *B, int r, int c) { return &B->a[(size_t)r * (size_t)B->w + (size_t)(c - r + B->kl)]; }

/* Gaussian elimination with partial pivoting; the solution into rhs; -1 if singular */
static int band_solve(band *B)
{
    int n = B->n, kl = B->kl, ku = B->ku, k, r, c;
    for (k = 0; k < n; k++) {
        int p = k, rmax = k + kl < n - 1 ? k + kl : n - 1, cmax = k + kl + ku < n - 1 ? k + kl + ku : n - 1;
        double big = fabs(*at(B, k, k)), t;
        for (r = k + 1; r <= rmax; r++)
            if (fabs(*at(B, r, k)) > big) { big = fabs(*at(B, r, k)); p = r; }
        if (!(big > 0.0)) return -1;
        if (p != k) {
            for (c = k; c <= cmax; c++) { t = *at(B, k, c); *at(B, k, c) = *at(B, p, c); *at(B, p, c) = t; }
            t = B->rhs[k]; B->rhs[k] = B->rhs[p]; B->rhs[p] = t;
        }
        for (r = k + 1; r <= rmax; r++) {
            double l = *at(B, r, k) / *at(B, k, k);
            if (l == 0.0) continue;
            for (c = k + 1; c <= cmax; c++) *at(B, r, c) -= l * *at(B, k, c);
            *at(B, r, k) = 0.0;
            B->rhs[r] -= l * B->rhs[k];
        }
    }
    for (k = n - 1; k >= 0; k--) {
        int cmax = k + kl + ku < n - 1 ? k + kl + ku : n - 1;
        double s = B->rhs[k];
        for (c = k + 1; c <= cmax; c++) s -= *at(B, k, c) * B->rhs[c];
        B->rhs[k] = s / *at(B, k, k);
    }
    return 0;
}

int stance_nspline_fit(int n, const double *x, const double *y, int m, double *e)
{
    int K = 2 * m - 1, N = (n - 1) * K, i, j, k, row = 0;
    band B;
    B.n = N;
    B.kl = B.ku = m;   /* the rows above reach m left and m - 1 right of the diagonal */
    B.w = 2 * B.kl + B.ku + 1;
    B.a = calloc((size_t)N * (size_t)B.w, sizeof *B.a);
    B.rhs = calloc((size_t)N, sizeof *B.rhs);
    if (!B.a || !B.rhs) {
        free(B.a);
        free(B.rhs);
        return -1;
    }
    /* left end */
    for (j = m; j <= 2 * m - 2; j++, row++) *at(&B, row, j - 1) = 1.0;
    for (i = 0; i < n - 1; i++) {
        /* the interval's right knot */
        for (k = 1; k <= K; k++) *at(&B, row, i * K + k - 1) = 1.0;
        B.rhs[row++] = y[i + 1] - y[i];
        if (i == n - 2) break;
        /* derivatives 1 .. 2m-2 continuous at x_{i+1} */
        for (j = 1; j <= 2 * m - 2; j++, row++) {
            double q = pow((x[i + 1] - x[i]) / (x[i + 2] - x[i + 1]), (double)j);
            for (k = j; k <= K; k++) *at(&B, row, i * K + k - 1) = binom(k, j);
            *at(&B, row, (i + 1) * K + j - 1) = -q;
        }
    }
    /* right end */
    for (j = m; j <= 2 * m - 2; j++, row++)
        for (k = j; k <= K; k++) *at(&B, row, (n - 2) * K + k - 1) = binom(k, j);
    if (band_solve(&B)) {
        free(B.a);
        free(B.rhs);
        return -1;
    }
    /* unscale; the last knot: the derivatives below m of the last interval at its end */
    for (i = 0; i < n - 1; i++) {
        double h = x[i + 1] - x[i];
        for (k = 1; k <= K; k++) e[i * K + k - 1] = B.rhs[i * K + k - 1] / pow(h, (double)k);
    }
    {
        double h = x[n - 1] - x[n - 2];
        for (j = 1; j <= K; j++) {
            double s = 0.0;
            if (j < m)
                for (k = j; k <= K; k++) s += binom(k, j) * B.rhs[(n - 2) * K + k - 1];
            e[(n - 1) * K + j - 1] = s / pow(h, (double)j);
        }
    }
    free(B.a);
    free(B.rhs);
    return 0;
}

/* the interval l with x_l <= v < x_{l+1}; -1 below x_0, n - 1 from x_{n-1} on */
static int nspline_interval(int n, const double *x, double v)
{
    int lo = 0, hi = n - 1;
    if (v < x[0]) return -1;
    if (v >= x[n - 1]) return n - 1;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (v >= x[mid]) lo = mid; else hi = mid;
    }
    return lo;
}

double stance_nspline_eval(int n, const double *x, const double *y, int m, const double *e,
                           double v, double *d1, double *d2)
{
    int K = 2 * m - 1, l = nspline_interval(n, x, v), top, j;
    const double *c;
    double dx, f = 0.0, g = 0.0, h = 0.0;
    /* below x_0: the first knot's coefficients below m continue the spline */
    if (l < 0) { c = e; top = m - 1; dx = v - x[0]; l = 0; }
    else { c = e + (size_t)l * (size_t)K; top = l == n - 1 ? m - 1 : K; dx = v - x[l]; }
    /* Horner for the polynomial and its first two derivatives */
    for (j = top; j >= 1; j--) {
        h = h * dx + 2.0 * g;
        g = g * dx + f;
        f = f * dx + c[j - 1];
    }
    /* f holds sum c_j dx^(j-1); value y + dx f, derivatives from the Horner sums */
    if (d1) *d1 = f + dx * g;
    if (d2) *d2 = 2.0 * g + dx * h;
    return y[l] + dx * f;
}
