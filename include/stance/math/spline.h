/* stance — the cubic spline through knots (x_i, y_i), pure arithmetic on caller arrays:
 * the coefficients of OpenSim's SimmSpline (the cubic spline of Forsythe, Malcolm and
 * Moler, Computer Methods for Mathematical Computations, 1977, routine SPLINE: the third
 * derivative at each end matches that of the cubic through the four end knots; three
 * knots give the parabola, two the line) or of the natural spline (zero second
 * derivative at both ends), and the evaluation of the piecewise cubic with linear
 * extrapolation beyond the end knots, both as OpenSim's SimmSpline does them: knot
 * intervals narrower than 1e-7 count as 1e-7, an argument within 2e-13 of an end knot
 * is that knot, and the interval is found by OpenSim's bisection. The model's
 * functions of one coordinate (include/stance/model/function.h) keep their knots and
 * coefficients in the model. */
#ifndef STANCE_MATH_SPLINE_H
#define STANCE_MATH_SPLINE_H

#ifdef __cplusplus
extern "C" {
#endif

/* Coefficients of the cubic spline through (x[i], y[i]), i < n, into b, c, d
 * (f = y_i + b_i dx + c_i dx^2 + d_i dx^3 on [x_i, x_{i+1}]; entry n-1 holds the end
 * slope in b, half the end curvature in c and the last interval's d).
 * natural = 0: SimmSpline end conditions; 1: natural. x strictly increasing, n >= 2
 * (caller checks). */
void stance_spline_coeffs(int n, const double *x, const double *y, int natural,
                          double *b, double *c, double *d);

/* OpenSim's bisection: an index k with x_k <= v <= x_{k+1}, for x_0 < v < x_{n-1}
 * (at an interior knot, the interval its search path meets first) */
int stance_spline_interval(const double *x, int n, double v);

/* where v lies for OpenSim's knotted functions: -2 below x_0, 2 above x_{n-1}, -1 / 1
 * within 2e-13 of x_0 / x_{n-1}, 0 inside */
int stance_spline_at_end(const double *x, int n, double v);

/* value at v of the spline with knots x, y and coefficients b, c, d (n knots), with its
 * first and second derivative (either pointer may be NULL); outside [x_0, x_{n-1}] the
 * line with the end slope, so f'' = 0 there; at an end knot its value, slope and
 * curvature */
double stance_spline_eval(int n, const double *x, const double *y, const double *b,
                          const double *c, const double *d, double v, double *d1, double *d2);

#ifdef __cplusplus
}
#endif

#endif
