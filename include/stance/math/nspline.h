/* stance — the natural spline of odd degree 2m - 1 through knots (x_i, y_i): the
 * function OpenSim's GCVSpline evaluates when its error variance is 0 (Woltring's
 * GCVSPL smoothing spline with the smoothing parameter at its floor, which
 * interpolates the knots). It is a polynomial of degree 2m - 1 on each interval,
 * 2m - 2 times continuously differentiable, with derivatives m .. 2m - 2 zero at both
 * end knots; beyond them it continues as the polynomial of degree m - 1 that matches
 * the first m - 1 derivatives at the end knot (m = 1: the broken line, constant
 * beyond the ends; m = 2: the natural cubic spline, linear beyond). Pure arithmetic on
 * caller arrays. */
#ifndef STANCE_MATH_NSPLINE_H
#define STANCE_MATH_NSPLINE_H

#ifdef __cplusplus
extern "C" {
#endif

/* Taylor coefficients e[i (2m-1) + j - 1] = f^(j)(x_i+) / j!, j = 1 .. 2m-1, of the
 * natural spline of half order m through (x[i], y[i]), i < n, into e (n (2m - 1)
 * values; the last knot's hold the continuation beyond it: zero from j = m on).
 * x strictly increasing, m >= 1, n >= 2m (caller checks). Allocates its work space
 * and frees it. Returns 0, or -1 if out of memory or the system is singular. */
int stance_nspline_fit(int n, const double *x, const double *y, int m, double *e);

/* value at v of that spline, with first and second derivative (either pointer may be
 * NULL) */
double stance_nspline_eval(int n, const double *x, const double *y, int m, const double *e,
                           double v, double *d1, double *d2);

#ifdef __cplusplus
}
#endif

#endif
