/* stance — functions of one coordinate (see include/stance/model/function.h). */
#include "stance/model/function.h"

#include "stance/math/spline.h"

#include <math.h>
#include <stdio.h>

int stance_fn_fit(stance_model *m, int f, char *err, size_t errlen)
{
    int t = m->func_type[f], n = m->func_nknot[f], a = m->func_knotadr[f], i;
    if (t != STANCE_FN_SIMM_SPLINE && t != STANCE_FN_NATURAL_SPLINE) return 0;
    if (n < 2 || a < 0 || a + n > m->nknot) {
        snprintf(err, errlen, "function %s: a spline needs at least 2 knots, has %d",
                 m->func_name[f], n);
        return -1;
    }
    for (i = 0; i < n; i++) {
        if (!isfinite(m->knot_x[a + i]) || !isfinite(m->knot_y[a + i])) {
            snprintf(err, errlen, "function %s: knot %d is not finite", m->func_name[f], i + 1);
            return -1;
        }
        if (i > 0 && !(m->knot_x[a + i] > m->knot_x[a + i - 1])) {
            snprintf(err, errlen, "function %s: knot x values must be strictly increasing "
                     "(knot %d: %.17g after %.17g)", m->func_name[f], i + 1,
                     m->knot_x[a + i], m->knot_x[a + i - 1]);
            return -1;
        }
    }
    stance_spline_coeffs(n, m->knot_x + a, m->knot_y + a, t == STANCE_FN_NATURAL_SPLINE,
                         m->knot_b + a, m->knot_c + a, m->knot_d + a);
    return 0;
}

static double spline_eval(const stance_model *m, int f, double v, double *d1, double *d2)
{
    int a = m->func_knotadr[f];
    return stance_spline_eval(m->func_nknot[f], m->knot_x + a, m->knot_y + a, m->knot_b + a,
                              m->knot_c + a, m->knot_d + a, v, d1, d2);
}

double stance_fn_eval(const stance_model *m, int f, double x, double *d1, double *d2)
{
    double v, s1 = 0.0, s2 = 0.0;
    if (f < 0) {
        if (d1) *d1 = 0.0;
        if (d2) *d2 = 0.0;
        return 0.0;
    }
    switch (m->func_type[f]) {
    case STANCE_FN_CONSTANT:
        v = m->func_a[f];
        break;
    case STANCE_FN_LINEAR:
        v = m->func_a[f] * x + m->func_b[f];
        s1 = m->func_a[f];
        break;
    case STANCE_FN_SIMM_SPLINE:
    case STANCE_FN_NATURAL_SPLINE:
        return spline_eval(m, f, x, d1, d2);
    case STANCE_FN_MULTIPLIER:
        /* scales the function and its derivatives (OpenSim MultiplierFunction) */
        v = m->func_a[f] * stance_fn_eval(m, m->func_base[f], x, &s1, &s2);
        s1 *= m->func_a[f];
        s2 *= m->func_a[f];
        break;
    default:
        v = NAN; s1 = s2 = NAN;
        break;
    }
    if (d1) *d1 = s1;
    if (d2) *d2 = s2;
    return v;
}
