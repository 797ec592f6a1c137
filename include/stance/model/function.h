/* stance — functions of one coordinate, with OpenSim's semantics: Constant,
 * LinearFunction, SimmSpline, PiecewiseLinearFunction, PiecewiseConstantFunction,
 * PolynomialFunction, MultiplierFunction (scaling any of them, multipliers included),
 * GCVSpline, and the natural cubic spline. They drive CustomJoint axes (the knee's
 * translations are SimmSplines of the knee angle) and MovingPathPoint locations.
 *
 * SimmSpline is not a natural spline: it is the cubic spline of Forsythe, Malcolm and
 * Moler (Computer Methods for Mathematical Computations, 1977, routine SPLINE), whose
 * end conditions match the third derivative at each end to that of the cubic through
 * the four end knots; with three knots it is the parabola through them, with two the
 * line (OpenSim reads a file's NaturalCubicSpline as a SimmSpline). Outside
 * [x_0, x_{n-1}] it and the natural spline extrapolate linearly with the end slopes,
 * so f'' = 0 out there (include/stance/math/spline.h).
 *
 * PiecewiseLinearFunction: the broken line through the knots, continued beyond the
 * ends with the end segments' slopes; one knot is a constant. f'' = 0.
 * PiecewiseConstantFunction: y_k on [x_k, x_{k+1}], y_0 before x_0, y_{n-1} after
 * x_{n-1}; at an interior knot the value of the interval OpenSim's bisection meets
 * first; f' = f'' = 0. PolynomialFunction: coefficients from the highest power down,
 * evaluated by Horner's rule. GCVSpline of half order m (error variance 0): the
 * natural spline of degree 2m - 1 through the knots, continued beyond the ends as a
 * polynomial of degree m - 1 (include/stance/math/nspline.h); it needs 2m knots. */
#ifndef STANCE_MODEL_FUNCTION_H
#define STANCE_MODEL_FUNCTION_H

#include <stddef.h>
#include "stance/model/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Value of function f at x, with first and second derivative (either pointer may be
 * NULL). f = -1 is the zero function. */
double stance_fn_eval(const stance_model *m, int f, double x, double *d1, double *d2);

/* Compute the derived coefficients of function f from its knots (splines: knot_b/c/d;
 * piecewise linear: the slopes in knot_b; GCVSpline: its Taylor coefficients, placed
 * at the end of fcoef the first time). Fails (-1, message naming the function) on too
 * few knots (2 for splines, 1 for piecewise functions, 2m for a GCVSpline), knots
 * that are not strictly increasing or not finite, a half order outside
 * 1 .. STANCE_GCV_MAX_HALF_ORDER, a polynomial without coefficients or with one that
 * is not finite, or no room left in fcoef. Other kinds: nothing to do, returns 0. */
int stance_fn_fit(stance_model *m, int f, char *err, size_t errlen);

/* 1 if f is constant whatever its argument: a Constant, or a multiplier of one
 * (nested or not); 0 otherwise */
int stance_fn_is_constant(const stance_model *m, int f);

#ifdef __cplusplus
}
#endif

#endif
