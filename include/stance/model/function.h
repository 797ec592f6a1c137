/* stance — functions of one coordinate: constants, lines, OpenSim's SimmSpline and
 * NaturalCubicSpline, and MultiplierFunction. They drive CustomJoint axes (the knee's
 * translations are SimmSplines of the knee angle) and MovingPathPoint locations.
 *
 * SimmSpline is not a natural spline: it is the cubic spline of Forsythe, Malcolm and
 * Moler (Computer Methods for Mathematical Computations, 1977, routine SPLINE), whose
 * end conditions match the third derivative at each end to that of the cubic through
 * the four end knots; with three knots it is the parabola through them, with two the
 * line. Outside [x_0, x_{n-1}] both spline kinds extrapolate linearly with the end
 * slopes (OpenSim's behaviour), so f'' = 0 out there. The spline's arithmetic is in
 * include/stance/math/spline.h. */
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

/* Compute knot_b/c/d of spline function f from its knots. Fails (-1, message naming
 * the function) if it has fewer than 2 knots or knots that are not strictly increasing
 * or not finite. Non-spline functions: nothing to do, returns 0. */
int stance_fn_fit(stance_model *m, int f, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
