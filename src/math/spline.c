/* stance — the cubic spline of the model's functions of one coordinate (the knee's
 * SimmSplines): coefficients and evaluation (include/stance/math/spline.h). */
#include "stance/math/spline.h"

/* Forsythe–Malcolm–Moler cubic spline (natural = 0) or natural spline (natural = 1).
 * Solves the tridiagonal system for the second derivatives (sigma = c here, scaled),
 * then converts to the b, c, d polynomial coefficients of each interval. */
void stance_spline_coeffs(int n, const double *x, const double *y, int natural,
                          double *b, double *c, double *d)
{
    int nm1 = n - 1, i;
    if (n < 3) {
        /* two knots: the line through them */
        b[0] = b[1] = (y[1] - y[0]) / (x[1] - x[0]);
        c[0] = c[1] = d[0] = d[1] = 0.0;
        return;
    }
    /* d: interval widths; c: divided differences, then their differences; b: diagonal */
    d[0] = x[1] - x[0];
    c[1] = (y[1] - y[0]) / d[0];
    for (i = 1; i < nm1; i++) {
        d[i] = x[i + 1] - x[i];
        b[i] = 2.0 * (d[i - 1] + d[i]);
        c[i + 1] = (y[i + 1] - y[i]) / d[i];
        c[i] = c[i + 1] - c[i];
    }
    if (natural) {
        /* sigma_0 = sigma_{n-1} = 0: Thomas algorithm on the interior rows 1..n-2
         * (sub-diagonal d[i-1], diagonal b[i], super-diagonal d[i]) */
        for (i = 2; i < nm1; i++) {
            double t = d[i - 1] / b[i - 1];
            b[i] -= t * d[i - 1];
            c[i] -= t * c[i - 1];
        }
        c[nm1 - 1] /= b[nm1 - 1];
        for (i = nm1 - 2; i >= 1; i--) c[i] = (c[i] - d[i] * c[i + 1]) / b[i];
        c[0] = c[nm1] = 0.0;
    } else {
        /* FMM end conditions: third derivative at each end equals that of the cubic
         * through the four end knots (zero for three knots: the parabola) */
        b[0] = -d[0];
        b[nm1] = -d[n - 2];
        c[0] = c[nm1] = 0.0;
        if (n > 3) {
            c[0] = c[2] / (x[3] - x[1]) - c[1] / (x[2] - x[0]);
            c[nm1] = c[n - 2] / (x[nm1] - x[n - 3]) - c[n - 3] / (x[n - 2] - x[n - 4]);
            c[0] = c[0] * d[0] * d[0] / (x[3] - x[0]);
            c[nm1] = -c[nm1] * d[n - 2] * d[n - 2] / (x[nm1] - x[n - 4]);
        }
        /* forward elimination and back substitution */
        for (i = 1; i <= nm1; i++) {
            double t = d[i - 1] / b[i - 1];
            b[i] -= t * d[i - 1];
            c[i] -= t * c[i - 1];
        }
        c[nm1] /= b[nm1];
        for (i = n - 2; i >= 0; i--) c[i] = (c[i] - d[i] * c[i + 1]) / b[i];
    }
    /* polynomial coefficients */
    b[nm1] = (y[nm1] - y[n - 2]) / d[n - 2] + d[n - 2] * (c[n - 2] + 2.0 * c[nm1]);
    for (i = 0; i < nm1; i++) {
        b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2.0 * c[i]);
        d[i] = (c[i + 1] - c[i]) / d[i];
        c[i] = 3.0 * c[i];
    }
    /* beyond the last knot: the line with the end slope */
    c[nm1] = 0.0;
    d[nm1] = 0.0;
}

/* index i of the interval [x_i, x_{i+1}] holding v, for x_0 <= v < x_{n-1} */
int stance_spline_interval(const double *x, int n, double v)
{
    int lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (v >= x[mid]) lo = mid; else hi = mid;
    }
    return lo;
}

double stance_spline_eval(int n, const double *x, const double *y, const double *b,
                          const double *c, const double *d, double v, double *d1, double *d2)
{
    int i;
    double dx;
    /* linear extrapolation with the end slopes */
    if (v < x[0]) {
        if (d1) *d1 = b[0];
        if (d2) *d2 = 0.0;
        return y[0] + b[0] * (v - x[0]);
    }
    if (v > x[n - 1]) {
        if (d1) *d1 = b[n - 1];
        if (d2) *d2 = 0.0;
        return y[n - 1] + b[n - 1] * (v - x[n - 1]);
    }
    i = stance_spline_interval(x, n, v);
    dx = v - x[i];
    if (d1) *d1 = b[i] + dx * (2.0 * c[i] + 3.0 * d[i] * dx);
    if (d2) *d2 = 2.0 * c[i] + 6.0 * d[i] * dx;
    return y[i] + dx * (b[i] + dx * (c[i] + dx * d[i]));
}

