/* stance — the cubic spline of the model's functions of one coordinate (the knee's
 * SimmSplines): coefficients and evaluation (include/stance/math/spline.h). */
#include "stance/math/spline.h"

#include <math.h>

/* OpenSim's floor on a knot interval and its "equal within round-off" tolerance */
#define TINY_WIDTH 1e-7
#define ROUNDOFF   2e-13

/* Forsythe–Malcolm–Moler cubic spline (natural = 0) or natural spline (natural = 1).
 * Solves the tridiagonal system for the second derivatives (sigma = c here, scaled),
 * then converts to the b, c, d polynomial coefficients of each interval. */
void stance_spline_coeffs(int n, const double *x, const double *y, int natural,
                          double *b, double *c, double *d)
{
    int nm1 = n - 1, i;
    if (n < 3) {
        /* two knots: the line through them */
        b[0] = b[1] = (y[1] - y[0]) / fmax(TINY_WIDTH, x[1] - x[0]);
        c[0] = c[1] = d[0] = d[1] = 0.0;
        return;
    }
    /* d: interval widths; c: divided differences, then their differences; b: diagonal */
    d[0] = fmax(TINY_WIDTH, x[1] - x[0]);
    c[1] = (y[1] - y[0]) / d[0];
    for (i = 1; i < nm1; i++) {
        d[i] = fmax(TINY_WIDTH, x[i + 1] - x[i]);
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
            c[0] = c[2] / fmax(TINY_WIDTH, x[3] - x[1]) - c[1] / fmax(TINY_WIDTH, x[2] - x[0]);
            c[nm1] = c[n - 2] / fmax(TINY_WIDTH, x[nm1] - x[n - 3])
                     - c[n - 3] / fmax(TINY_WIDTH, x[n - 2] - x[n - 4]);
            c[0] = c[0] * d[0] * d[0] / fmax(TINY_WIDTH, x[3] - x[0]);
            c[nm1] = -c[nm1] * d[n - 2] * d[n - 2] / fmax(TINY_WIDTH, x[nm1] - x[n - 4]);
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
    /* polynomial coefficients; the last knot keeps the end slope, the end curvature
     * (2 c) and the last interval's d */
    b[nm1] = (y[nm1] - y[n - 2]) / d[n - 2] + d[n - 2] * (c[n - 2] + 2.0 * c[nm1]);
    for (i = 0; i < nm1; i++) {
        b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2.0 * c[i]);
        d[i] = (c[i + 1] - c[i]) / d[i];
        c[i] = 3.0 * c[i];
    }
    c[nm1] = 3.0 * c[nm1];
    d[nm1] = d[n - 2];
}

/* OpenSim's bisection: some k with x_k <= v <= x_{k+1} (at an interior knot, the one
 * its search path meets first), for x_0 < v < x_{n-1} */
int stance_spline_interval(const double *x, int n, double v)
{
    int i = 0, j = n, k;
    for (;;) {
        k = (i + j) / 2;
        if (v < x[k]) j = k;
        else if (v > x[k + 1]) i = k;
        else return k;
    }
}

int stance_spline_at_end(const double *x, int n, double v)
{
    if (v < x[0]) return -2;
    if (v > x[n - 1]) return 2;
    if (fabs(v - x[0]) <= ROUNDOFF) return -1;
    if (fabs(v - x[n - 1]) <= ROUNDOFF) return 1;
    return 0;
}

double stance_spline_eval(int n, const double *x, const double *y, const double *b,
                          const double *c, const double *d, double v, double *d1, double *d2)
{
    int i, e = stance_spline_at_end(x, n, v);
    double dx;
    /* beyond the ends: the line with the end slope; at an end (within round-off): the
     * knot's value, the end slope and the end curvature */
    if (e != 0) {
        int k = e < 0 ? 0 : n - 1;
        if (d1) *d1 = b[k];
        if (d2) *d2 = (e == -2 || e == 2) ? 0.0 : 2.0 * c[k];
        return (e == -2 || e == 2) ? y[k] + (v - x[k]) * b[k] : y[k];
    }
    i = n < 3 ? 0 : stance_spline_interval(x, n, v);
    dx = v - x[i];
    if (d1) *d1 = b[i] + dx * (2.0 * c[i] + 3.0 * d[i] * dx);
    if (d2) *d2 = 2.0 * c[i] + 6.0 * d[i] * dx;
    return y[i] + dx * (b[i] + dx * (c[i] + dx * d[i]));
}
