/* stance — functions of one coordinate (see include/stance/model/function.h). */
#include "stance/model/function.h"

#include "stance/math/nspline.h"
#include "stance/math/spline.h"

#include <math.h>
#include <stdio.h>

/* at least `least` finite knots inside knot_*, x strictly increasing */
static int check_knots(const stance_model *m, int f, int least, char *err, size_t errlen)
{
    int n = m->func_nknot[f], a = m->func_knotadr[f], i;
    if (n < least || a < 0 || a > m->nknot - n) {
        snprintf(err, errlen, "function %s: needs at least %d knots, has %d", m->func_name[f],
                 least, n);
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
    return 0;
}

/* OpenSim PiecewiseLinearFunction: segment slopes (widths floored at 1e-7), the last
 * knot repeating the last slope, one knot a zero slope */
static void fit_piecewise_linear(stance_model *m, int f)
{
    int n = m->func_nknot[f], a = m->func_knotadr[f], i;
    const double *x = m->knot_x + a, *y = m->knot_y + a;
    double *b = m->knot_b + a;
    for (i = 0; i < n; i++) m->knot_c[a + i] = m->knot_d[a + i] = 0.0;
    if (n == 1) { b[0] = 0.0; return; }
    for (i = 0; i < n - 1; i++) b[i] = (y[i + 1] - y[i]) / fmax(1e-7, x[i + 1] - x[i]);
    b[n - 1] = b[n - 2];
}

static int fit_gcv(stance_model *m, int f, char *err, size_t errlen)
{
    int h = m->func_order[f], n = m->func_nknot[f], a = m->func_knotadr[f], need;
    if (h < 1 || h > STANCE_GCV_MAX_HALF_ORDER) {
        snprintf(err, errlen, "function %s: GCVSpline half order must be 1 to %d, is %d",
                 m->func_name[f], STANCE_GCV_MAX_HALF_ORDER, h);
        return -1;
    }
    if (check_knots(m, f, 2 * h, err, errlen)) return -1;
    need = n * (2 * h - 1);
    if (m->func_ncoef[f] == 0) {
        if (m->nfcoef > STANCE_MAX_FCOEF - need) {
            snprintf(err, errlen, "function %s: no room for its %d coefficients (capacity "
                     "STANCE_MAX_FCOEF = %d)", m->func_name[f], need, STANCE_MAX_FCOEF);
            return -1;
        }
        m->func_coefadr[f] = m->nfcoef;
        m->func_ncoef[f] = need;
        m->nfcoef += need;
    } else if (m->func_ncoef[f] != need || m->func_coefadr[f] < 0
               || m->func_coefadr[f] > m->nfcoef - need) {
        snprintf(err, errlen, "function %s: its coefficients [%d, +%d) are not the %d its knots "
                 "need inside the %d of fcoef", m->func_name[f], m->func_coefadr[f],
                 m->func_ncoef[f], need, m->nfcoef);
        return -1;
    }
    if (stance_nspline_fit(n, m->knot_x + a, m->knot_y + a, h, m->fcoef + m->func_coefadr[f])) {
        snprintf(err, errlen, "function %s: the GCVSpline's system is singular (or out of "
                 "memory)", m->func_name[f]);
        return -1;
    }
    return 0;
}

int stance_fn_fit(stance_model *m, int f, char *err, size_t errlen)
{
    int t = m->func_type[f], i;
    switch (t) {
    case STANCE_FN_SIMM_SPLINE:
    case STANCE_FN_NATURAL_SPLINE: {
        int a = m->func_knotadr[f];
        if (check_knots(m, f, 2, err, errlen)) return -1;
        stance_spline_coeffs(m->func_nknot[f], m->knot_x + a, m->knot_y + a,
                             t == STANCE_FN_NATURAL_SPLINE, m->knot_b + a, m->knot_c + a,
                             m->knot_d + a);
        return 0;
    }
    case STANCE_FN_PIECEWISE_LINEAR:
        if (check_knots(m, f, 1, err, errlen)) return -1;
        fit_piecewise_linear(m, f);
        return 0;
    case STANCE_FN_PIECEWISE_CONSTANT:
        return check_knots(m, f, 1, err, errlen);
    case STANCE_FN_POLYNOMIAL:
        if (m->func_ncoef[f] < 1 || m->func_coefadr[f] < 0
            || m->func_coefadr[f] > m->nfcoef - m->func_ncoef[f]) {
            snprintf(err, errlen, "function %s: a polynomial needs at least one coefficient "
                     "inside fcoef (has [%d, +%d) of %d)", m->func_name[f], m->func_coefadr[f],
                     m->func_ncoef[f], m->nfcoef);
            return -1;
        }
        for (i = 0; i < m->func_ncoef[f]; i++)
            if (!isfinite(m->fcoef[m->func_coefadr[f] + i])) {
                snprintf(err, errlen, "function %s: coefficient %d is not finite",
                         m->func_name[f], i + 1);
                return -1;
            }
        return 0;
    case STANCE_FN_GCV_SPLINE:
        return fit_gcv(m, f, err, errlen);
    default:
        return 0;
    }
}

int stance_fn_is_constant(const stance_model *m, int f)
{
    while (f >= 0 && f < m->nfunc && m->func_type[f] == STANCE_FN_MULTIPLIER) {
        if (m->func_base[f] >= f) return 0;
        f = m->func_base[f];
    }
    return f >= 0 && f < m->nfunc && m->func_type[f] == STANCE_FN_CONSTANT;
}

/* OpenSim PiecewiseLinearFunction */
static double piecewise_linear(const stance_model *m, int f, double v, double *s1)
{
    int n = m->func_nknot[f], a = m->func_knotadr[f], k;
    const double *x = m->knot_x + a, *y = m->knot_y + a, *b = m->knot_b + a;
    switch (stance_spline_at_end(x, n, v)) {
    case -2: *s1 = b[0]; return y[0] + (v - x[0]) * b[0];
    case 2: *s1 = b[n - 1]; return y[n - 1] + (v - x[n - 1]) * b[n - 1];
    case -1: *s1 = b[0]; return y[0];
    case 1: *s1 = b[n - 1]; return y[n - 1];
    default: break;
    }
    k = stance_spline_interval(x, n, v);
    *s1 = b[k];
    return y[k] + (v - x[k]) * b[k];
}

/* OpenSim PiecewiseConstantFunction */
static double piecewise_constant(const stance_model *m, int f, double v)
{
    int n = m->func_nknot[f], a = m->func_knotadr[f];
    const double *x = m->knot_x + a, *y = m->knot_y + a;
    switch (stance_spline_at_end(x, n, v)) {
    case -2: case -1: return y[0];
    case 2: case 1: return y[n - 1];
    default: return y[stance_spline_interval(x, n, v)];
    }
}

/* Horner's rule, highest power first, as SimTK's Function::Polynomial: the value and
 * the derivatives from the coefficients times their falling powers */
static double polynomial(const stance_model *m, int f, double v, double *s1, double *s2)
{
    const double *c = m->fcoef + m->func_coefadr[f];
    int p = m->func_ncoef[f] - 1, i;
    double y = 0.0, y1 = 0.0, y2 = 0.0;
    for (i = 0; i <= p; i++) y = y * v + c[i];
    for (i = 0; i <= p - 1; i++) {
        double k = c[i];
        k *= p - i;
        y1 = y1 * v + k;
    }
    for (i = 0; i <= p - 2; i++) {
        double k = c[i];
        k *= p - i;
        k *= p - i - 1;
        y2 = y2 * v + k;
    }
    *s1 = y1;
    *s2 = y2;
    return y;
}

double stance_fn_eval(const stance_model *m, int f, double x, double *d1, double *d2)
{
    double v, s1 = 0.0, s2 = 0.0;
    int a;
    if (f < 0) {
        if (d1) *d1 = 0.0;
        if (d2) *d2 = 0.0;
        return 0.0;
    }
    a = m->func_knotadr[f];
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
        return stance_spline_eval(m->func_nknot[f], m->knot_x + a, m->knot_y + a, m->knot_b + a,
                                  m->knot_c + a, m->knot_d + a, x, d1, d2);
    case STANCE_FN_MULTIPLIER:
        /* scales the function and its derivatives (OpenSim MultiplierFunction) */
        v = m->func_a[f] * stance_fn_eval(m, m->func_base[f], x, &s1, &s2);
        s1 *= m->func_a[f];
        s2 *= m->func_a[f];
        break;
    case STANCE_FN_PIECEWISE_LINEAR:
        v = piecewise_linear(m, f, x, &s1);
        break;
    case STANCE_FN_PIECEWISE_CONSTANT:
        v = piecewise_constant(m, f, x);
        break;
    case STANCE_FN_POLYNOMIAL:
        v = polynomial(m, f, x, &s1, &s2);
        break;
    case STANCE_FN_GCV_SPLINE:
        return stance_nspline_eval(m->func_nknot[f], m->knot_x + a, m->knot_y + a,
                                   m->func_order[f], m->fcoef + m->func_coefadr[f], x, d1, d2);
    default:
        v = NAN; s1 = s2 = NAN;
        break;
    }
    if (d1) *d1 = s1;
    if (d2) *d2 = s2;
    return v;
}
