/* stance — Millard 2012 muscle curves: quintic Bezier corner chains (as OpenSim 4.0's
 * SmoothSegmentedFunctionFactory defines them), their exact evaluation and the C2
 * quintic-Hermite tables used in the hot path. See include/stance/muscle/muscle.h. */
#include "stance/base/error.h"
#include "stance/muscle/muscle.h"

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

void stance_curve_shape_default(stance_curve_shape *s)
{
    s->fl_min_active = 0.47 - 0.0259;
    s->fl_transition = 0.73;
    s->fl_max_active = 1.8123;
    s->fl_shallow_slope = 0.8616;
    s->fl_min_value = 0.1;
    s->fv_conc_slope_vmax = 0.0;
    s->fv_conc_slope_near = 0.25;
    s->fv_iso_slope = 5.0;
    s->fv_ecc_slope_vmax = 0.0;
    s->fv_ecc_slope_near = 0.15;
    s->fv_ecc_max = 1.4;
    s->fv_conc_curviness = 0.6;
    s->fv_ecc_curviness = 0.9;
    s->fpe_strain_zero = 0.0;
    s->fpe_strain_one = 0.7;
    s->fpe_k_low = 0.2;
    s->fpe_k_one = 2.0 / 0.7;
    s->fpe_curviness = 0.75;
    s->ft_strain_one = 0.049;
    s->ft_k_one = 1.375 / 0.049;
    s->ft_force_toe = 2.0 / 3.0;
    s->ft_curviness = 0.5;
}

/* ---------------------------------------------------------------------------- */
/* Bezier building blocks                                                        */
/* ---------------------------------------------------------------------------- */

/* user curviness in [0,1] -> fraction of the way to the tangent intersection */
static double curviness_fraction(double curviness) { return 0.1 + 0.8 * curviness; }

/* One corner segment from (x0, y0) with slope d0 to (x1, y1) with slope d1. The two
 * tangent lines meet at (xc, yc); the inner control points are doubled at
 * P0 + c (C - P0) and P5 + c (C - P5). The corner must be C-shaped: the chord must be
 * longer than either distance to the intersection. */
static int corner(double x0, double y0, double d0, double x1, double y1, double d1,
                  double c, double px[6], double py[6])
{
    double xc, yc, a2, b2, c2;
    if (fabs(d0 - d1) > sqrt(DBL_EPSILON))
        xc = (y1 - y0 - x1 * d1 + x0 * d0) / (d0 - d1);
    else
        xc = 0.5 * (x0 + x1);
    yc = (xc - x1) * d1 + y1;
    a2 = (xc - x0) * (xc - x0) + (yc - y0) * (yc - y0);
    b2 = (xc - x1) * (xc - x1) + (yc - y1) * (yc - y1);
    c2 = (x1 - x0) * (x1 - x0) + (y1 - y0) * (y1 - y0);
    if (!(c2 > a2 && c2 > b2)) return -1;
    px[0] = x0;
    px[1] = px[2] = x0 + c * (xc - x0);
    px[3] = px[4] = x1 + c * (xc - x1);
    px[5] = x1;
    py[0] = y0;
    py[1] = py[2] = y0 + c * (yc - y0);
    py[3] = py[4] = y1 + c * (yc - y1);
    py[5] = y1;
    return 0;
}

/* quintic Bernstein form: value and first two derivatives in u */
static double bez(const double p[6], double u, double *d1, double *d2)
{
    double v = 1.0 - u;
    double u2 = u * u, u3 = u2 * u, u4 = u3 * u;
    double v2 = v * v, v3 = v2 * v, v4 = v3 * v;
    double q0 = p[1] - p[0], q1 = p[2] - p[1], q2 = p[3] - p[2], q3 = p[4] - p[3],
           q4 = p[5] - p[4];
    if (d1) *d1 = 5.0 * (q0 * v4 + 4.0 * q1 * u * v3 + 6.0 * q2 * u2 * v2 + 4.0 * q3 * u3 * v
                         + q4 * u4);
    if (d2) *d2 = 20.0 * ((q1 - q0) * v3 + 3.0 * (q2 - q1) * u * v2 + 3.0 * (q3 - q2) * u2 * v
                          + (q4 - q3) * u3);
    return p[0] * v4 * v + 5.0 * p[1] * u * v4 + 10.0 * p[2] * u2 * v3 + 10.0 * p[3] * u3 * v2
         + 5.0 * p[4] * u4 * v + p[5] * u4 * u;
}

/* the u in [0,1] with B(u) = t for nondecreasing control values p: Newton inside a
 * shrinking bisection bracket, to machine precision */
static double bez_solve(const double p[6], double t)
{
    double lo = 0.0, hi = 1.0, u, f, d, un;
    int it;
    if (t <= p[0]) return 0.0;
    if (t >= p[5]) return 1.0;
    u = (t - p[0]) / (p[5] - p[0]);
    for (it = 0; it < 200; it++) {
        f = bez(p, u, &d, NULL) - t;
        if (f == 0.0) return u;
        if (f < 0.0) lo = u; else hi = u;
        if (hi - lo <= 2.0 * DBL_EPSILON) break;
        un = (d > 0.0) ? u - f / d : 0.5 * (lo + hi);
        if (!(un > lo && un < hi)) un = 0.5 * (lo + hi);
        if (fabs(un - u) <= DBL_EPSILON * 0.5) { u = un; break; }
        u = un;
    }
    return u;
}

/* exact value and x-derivatives on segment s at x inside the segment */
static double seg_exact(const stance_curve *c, int s, double x, double *d1, double *d2)
{
    double u = bez_solve(c->ctl_x[s], x);
    double xu, xuu, yu, yuu, y;
    bez(c->ctl_x[s], u, &xu, &xuu);
    y = bez(c->ctl_y[s], u, &yu, &yuu);
    if (d1) *d1 = yu / xu;
    if (d2) *d2 = (xu * yuu - yu * xuu) / (xu * xu * xu);
    return y;
}

static int seg_of(const stance_curve *c, double x)
{
    int s = 0;
    while (s < c->nseg - 1 && x > c->ctl_x[s][5]) s++;
    return s;
}

double stance_curve_eval_exact(const stance_curve *c, double x, double *dydx, double *d2ydx2)
{
    double d1, d2, y;
    if (x != x) {
        if (dydx) *dydx = x;
        if (d2ydx2) *d2ydx2 = x;
        return x;
    }
    if (x <= c->x_lo) {
        if (dydx) *dydx = c->dy_lo;
        if (d2ydx2) *d2ydx2 = 0.0;
        return c->y_lo + c->dy_lo * (x - c->x_lo);
    }
    if (x >= c->x_hi) {
        if (dydx) *dydx = c->dy_hi;
        if (d2ydx2) *d2ydx2 = 0.0;
        return c->y_hi + c->dy_hi * (x - c->x_hi);
    }
    y = seg_exact(c, seg_of(c, x), x, &d1, &d2);
    if (dydx) *dydx = d1;
    if (d2ydx2) *d2ydx2 = d2;
    return y;
}

double stance_curve_inverse(const stance_curve *c, double y, double *dxdy)
{
    int s = 0;
    double u, xu, yu, x;
    if (y != y) {
        if (dxdy) *dxdy = y;
        return y;
    }
    if (y <= c->y_lo) {
        if (c->dy_lo > 0.0) {
            if (dxdy) *dxdy = 1.0 / c->dy_lo;
            return c->x_lo + (y - c->y_lo) / c->dy_lo;
        }
        if (dxdy) *dxdy = HUGE_VAL;
        return c->x_lo;
    }
    if (y >= c->y_hi) {
        if (c->dy_hi > 0.0) {
            if (dxdy) *dxdy = 1.0 / c->dy_hi;
            return c->x_hi + (y - c->y_hi) / c->dy_hi;
        }
        if (dxdy) *dxdy = HUGE_VAL;
        return c->x_hi;
    }
    while (s < c->nseg - 1 && y > c->ctl_y[s][5]) s++;
    u = bez_solve(c->ctl_y[s], y);
    x = bez(c->ctl_x[s], u, &xu, NULL);
    bez(c->ctl_y[s], u, &yu, NULL);
    if (dxdy) *dxdy = (yu > 0.0) ? xu / yu : HUGE_VAL;
    return x;
}

/* ---------------------------------------------------------------------------- */
/* Hermite table                                                                 */
/* ---------------------------------------------------------------------------- */

/* quintic Hermite cell on [0,1] from value f, slope d and curvature s at both ends
 * (slopes and curvatures already scaled by the cell width h and h^2) */
static void hermite5(double f0, double d0, double s0, double f1, double d1, double s1,
                     double q[6])
{
    double A = f1 - f0 - d0 - 0.5 * s0;
    double B = d1 - d0 - s0;
    double C = s1 - s0;
    q[0] = f0;
    q[1] = d0;
    q[2] = 0.5 * s0;
    q[3] = 10.0 * A - 4.0 * B + 0.5 * C;
    q[4] = -15.0 * A + 7.0 * B - C;
    q[5] = 6.0 * A - 3.0 * B + 0.5 * C;
}

/* exact value, slope and curvature at Bezier parameter u of segment s */
static void seg_at_u(const stance_curve *c, int s, double u, double *x, double *f,
                     double *d, double *k)
{
    double xu, xuu, yu, yuu;
    *x = bez(c->ctl_x[s], u, &xu, &xuu);
    *f = bez(c->ctl_y[s], u, &yu, &yuu);
    *d = yu / xu;
    *k = (xu * yuu - yu * xuu) / (xu * xu * xu);
}

/* tabulate segment s with n cells (equal steps in u) starting at cell index c0 */
static void seg_tabulate(stance_curve *c, int s, int n, int c0)
{
    double xa, fa, da, sa, xb, fb, db, sb, h;
    int k;
    seg_at_u(c, s, 0.0, &xa, &fa, &da, &sa);
    xa = c->ctl_x[s][0];
    for (k = 0; k < n; k++) {
        seg_at_u(c, s, (double)(k + 1) / n, &xb, &fb, &db, &sb);
        if (k == n - 1) xb = c->ctl_x[s][5];
        h = xb - xa;
        c->cell[c0 + k].x0 = xa;
        c->cell[c0 + k].invh = 1.0 / h;
        hermite5(fa, da * h, sa * h * h, fb, db * h, sb * h * h, c->cell[c0 + k].q);
        if (fabs(da) > c->max_slope) c->max_slope = fabs(da);
        if (fabs(db) > c->max_slope) c->max_slope = fabs(db);
        xa = xb; fa = fb; da = db; sa = sb;
    }
    c->seg_ncell[s] = n;
}

/* errors of n cells of segment s (from index c0) at interior check points */
static void seg_check(const stance_curve *c, int s, int n, int c0, double *verr, double *derr)
{
    static const double tc[5] = { 0.1, 0.3, 0.5, 0.7, 0.9 };
    int k, j;
    *verr = 0.0;
    *derr = 0.0;
    for (k = 0; k < n; k++) {
        const stance_curve_cell *q = &c->cell[c0 + k];
        double h = 1.0 / q->invh;
        for (j = 0; j < 5; j++) {
            double t = tc[j], x = q->x0 + t * h, de, ye, yt, dt;
            ye = seg_exact(c, s, x, &de, NULL);
            yt = q->q[0] + t * (q->q[1] + t * (q->q[2] + t * (q->q[3] + t * (q->q[4] + t * q->q[5]))));
            dt = (q->q[1] + t * (2 * q->q[2] + t * (3 * q->q[3] + t * (4 * q->q[4] + t * 5 * q->q[5]))))
                 * q->invh;
            if (fabs(yt - ye) > *verr) *verr = fabs(yt - ye);
            if (fabs(dt - de) > *derr) *derr = fabs(dt - de);
        }
    }
}

/* fill the table: each segment gets the fewest cells (powers of two) that meet the
 * tolerances, within the capacity left for it; then the lookup buckets */
static int curve_finish(stance_curve *c, char *err, size_t errlen)
{
    int s, b, k, used = 0;
    c->tab_err = 0.0;
    c->tab_derr = 0.0;
    c->max_slope = 0.0;
    c->exact = 0;
    c->x_lo = c->ctl_x[0][0];
    c->x_hi = c->ctl_x[c->nseg - 1][5];
    c->y_lo = c->ctl_y[0][0];
    c->y_hi = c->ctl_y[c->nseg - 1][5];
    for (s = 0; s < c->nseg; s++) {
        int j;
        for (j = 0; j < 5; j++)
            if (!(c->ctl_x[s][j + 1] >= c->ctl_x[s][j]))
                return stance_err_fail(err, errlen, "curve segment %d: x control points not increasing", s);
        if (!(c->ctl_x[s][5] > c->ctl_x[s][0]))
            return stance_err_fail(err, errlen, "curve segment %d: empty", s);
    }
    /* slopes first, for the relative slope tolerance */
    for (s = 0; s < c->nseg; s++) {
        double x, f, d, kk;
        for (k = 0; k <= 64; k++) {
            seg_at_u(c, s, k / 64.0, &x, &f, &d, &kk);
            if (fabs(d) > c->max_slope) c->max_slope = fabs(d);
        }
    }
    for (s = 0; s < c->nseg; s++) {
        int left = c->nseg - 1 - s;              /* segments still to come */
        int cap = STANCE_CURVE_MAX_CELLS - used - 4 * left;
        int n = 4;
        double ve, de, dtol = STANCE_CURVE_TABLE_DTOL * (c->max_slope > 1 ? c->max_slope : 1);
        for (;;) {
            seg_tabulate(c, s, n, used);
            seg_check(c, s, n, used, &ve, &de);
            if (ve <= STANCE_CURVE_TABLE_TOL && de <= dtol) break;
            if (2 * n > cap) break;
            n *= 2;
        }
        if (ve > c->tab_err) c->tab_err = ve;
        if (de / (c->max_slope > 1 ? c->max_slope : 1) > c->tab_derr)
            c->tab_derr = de / (c->max_slope > 1 ? c->max_slope : 1);
        used += n;
    }
    c->ncell = used;
    c->cell[used].x0 = c->x_hi;                  /* sentinel */
    c->cell[used].invh = 0.0;
    memset(c->cell[used].q, 0, sizeof c->cell[used].q);
    /* tab_derr is relative to max(1, max slope) */
    if (c->tab_err > 0.5 * STANCE_CURVE_ERR_BOUND || c->tab_derr > 0.5 * STANCE_CURVE_DERR_BOUND)
        c->exact = 1;                            /* the table cannot guarantee the bound */
    c->bucket_scale = STANCE_CURVE_NBUCKET / (c->x_hi - c->x_lo);
    for (b = 0, k = 0; b < STANCE_CURVE_NBUCKET; b++) {
        double xb = c->x_lo + b / c->bucket_scale;
        while (k + 1 < used && c->cell[k + 1].x0 <= xb) k++;
        c->bucket[b] = (unsigned short)k;   /* the evaluator walks either way from it */
    }
    return 0;
}

/* ---------------------------------------------------------------------------- */
/* the four curves                                                               */
/* ---------------------------------------------------------------------------- */

static int add_corner(stance_curve *c, double x0, double y0, double d0, double x1,
                      double y1, double d1, double cv, const char *what,
                      char *err, size_t errlen)
{
    if (c->nseg >= STANCE_CURVE_MAX_SEG)
        return stance_err_fail(err, errlen, "%s: too many segments", what);
    if (corner(x0, y0, d0, x1, y1, d1, cv, c->ctl_x[c->nseg], c->ctl_y[c->nseg]))
        return stance_err_fail(err, errlen, "%s: segment %d is not a C-shaped corner "
                         "(parameters out of range)", what, c->nseg);
    c->nseg++;
    return 0;
}

int stance_curve_build_fl(stance_curve *c, double x0, double x1, double x3,
                          double dydx, double ylow, char *err, size_t errlen)
{
    const char *w = "ActiveForceLengthCurve";
    double x2 = 1.0, re = sqrt(DBL_EPSILON), cv = curviness_fraction(1.0);
    double xd, xs, y1, d01, x01, y01, x1s, y1s, x23, y23, d23;
    memset(c, 0, sizeof *c);
    if (!(x0 >= 0 && x1 > x0 + re && x2 > x1 + re && x3 > x2 + re))
        return stance_err_fail(err, errlen, "%s: need 0 <= min_norm_active_fiber_length (%g) < "
                         "transition_norm_fiber_length (%g) < 1 < max_norm_active_fiber_length (%g)",
                         w, x0, x1, x3);
    if (!(ylow >= 0 && ylow < 1))
        return stance_err_fail(err, errlen, "%s: minimum_value (%g) must be in [0, 1)", w, ylow);
    if (!(dydx >= 0 && dydx < (1 - ylow) / (x2 - x1)))
        return stance_err_fail(err, errlen, "%s: shallow_ascending_slope (%g) must be in [0, %g)",
                         w, dydx, (1 - ylow) / (x2 - x1));
    xd = 0.05 * x2;                 /* half width of the plateau shoulder */
    xs = x2 - xd;
    y1 = 1.0 - dydx * (xs - x1);
    d01 = 1.25 * y1 / (x1 - x0);
    x01 = x0 + 0.5 * (x1 - x0);
    y01 = 0.5 * y1;
    x1s = x1 + 0.5 * (xs - x1);
    y1s = y1 + 0.5 * (1.0 - y1);
    x23 = (x2 + xd) + 0.5 * (x3 - (x2 + xd));
    y23 = 0.5;
    d23 = -1.0 / ((x3 - xd) - (x2 + xd));
    if (add_corner(c, x0, ylow, 0.0, x01, y01, d01, cv, w, err, errlen)
        || add_corner(c, x01, y01, d01, x1s, y1s, dydx, cv, w, err, errlen)
        || add_corner(c, x1s, y1s, dydx, x2, 1.0, 0.0, cv, w, err, errlen)
        || add_corner(c, x2, 1.0, 0.0, x23, y23, d23, cv, w, err, errlen)
        || add_corner(c, x23, y23, d23, x3, ylow, 0.0, cv, w, err, errlen))
        return -1;
    c->dy_lo = 0.0;
    c->dy_hi = 0.0;
    return curve_finish(c, err, errlen);
}

int stance_curve_build_fv(stance_curve *c, double dC, double dNearC, double dIso,
                          double dE, double dNearE, double fmax, double curvC,
                          double curvE, char *err, size_t errlen)
{
    const char *w = "ForceVelocityCurve";
    double cC, cE, yNearC, yNearE;
    memset(c, 0, sizeof *c);
    if (!(fmax > 1.0))
        return stance_err_fail(err, errlen, "%s: max_eccentric_velocity_force_multiplier (%g) must be > 1", w, fmax);
    if (!(dC >= 0.0 && dC < 1.0))
        return stance_err_fail(err, errlen, "%s: concentric_slope_at_vmax (%g) must be in [0, 1)", w, dC);
    if (!(dNearC > dC && dNearC <= 1.0))
        return stance_err_fail(err, errlen, "%s: concentric_slope_near_vmax (%g) must be in "
                         "(concentric_slope_at_vmax, 1]", w, dNearC);
    if (!(dIso > 1.0))
        return stance_err_fail(err, errlen, "%s: isometric_slope (%g) must be > 1", w, dIso);
    if (!(dE >= 0.0 && dE < fmax - 1.0))
        return stance_err_fail(err, errlen, "%s: eccentric_slope_at_vmax (%g) must be in [0, %g)", w, dE, fmax - 1);
    if (!(dNearE >= dE && dNearE < fmax - 1.0))
        return stance_err_fail(err, errlen, "%s: eccentric_slope_near_vmax (%g) must be in "
                         "[eccentric_slope_at_vmax, %g)", w, dNearE, fmax - 1);
    if (!(curvC >= 0 && curvC <= 1 && curvE >= 0 && curvE <= 1))
        return stance_err_fail(err, errlen, "%s: curviness (%g, %g) must be in [0, 1]", w, curvC, curvE);
    cC = curviness_fraction(curvC);
    cE = curviness_fraction(curvE);
    yNearC = 0.5 * (dNearC + dC) * 0.1;            /* from (-1, 0) to x = -0.9 */
    yNearE = fmax - 0.5 * (dNearE + dE) * 0.1;     /* from x = 0.9 to (1, fmax) */
    if (add_corner(c, -1.0, 0.0, dC, -0.9, yNearC, dNearC, cC, w, err, errlen)
        || add_corner(c, -0.9, yNearC, dNearC, 0.0, 1.0, dIso, cC, w, err, errlen)
        || add_corner(c, 0.0, 1.0, dIso, 0.9, yNearE, dNearE, cE, w, err, errlen)
        || add_corner(c, 0.9, yNearE, dNearE, 1.0, fmax, dE, cE, w, err, errlen))
        return -1;
    c->dy_lo = dC;
    c->dy_hi = dE;
    return curve_finish(c, err, errlen);
}

int stance_curve_build_fpe(stance_curve *c, double e0, double e1, double kLow, double kIso,
                           double curv, char *err, size_t errlen)
{
    const char *w = "FiberForceLengthCurve";
    double cv, xZero, xIso, dx, xLow, xFoot, yLow;
    memset(c, 0, sizeof *c);
    if (!(e1 > e0))
        return stance_err_fail(err, errlen, "%s: strain_at_one_norm_force (%g) must exceed "
                         "strain_at_zero_force (%g)", w, e1, e0);
    if (!(kIso > 1.0 / (e1 - e0)))
        return stance_err_fail(err, errlen, "%s: stiffness_at_one_norm_force (%g) must be > %g", w,
                         kIso, 1.0 / (e1 - e0));
    if (!(kLow > 0.0 && kLow < 1.0 / (e1 - e0)))
        return stance_err_fail(err, errlen, "%s: stiffness_at_low_force (%g) must be in (0, %g)", w,
                         kLow, 1.0 / (e1 - e0));
    if (!(curv >= 0 && curv <= 1))
        return stance_err_fail(err, errlen, "%s: curviness (%g) must be in [0, 1]", w, curv);
    cv = curviness_fraction(curv);
    xZero = 1.0 + e0;
    xIso = 1.0 + e1;
    dx = 0.1 / kIso;
    if (0.1 * (xIso - xZero) < dx) dx = 0.1 * (xIso - xZero);
    xLow = xZero + dx;
    xFoot = xZero + 0.5 * dx;
    yLow = kLow * (xLow - xFoot);
    if (add_corner(c, xZero, 0.0, 0.0, xLow, yLow, kLow, cv, w, err, errlen)
        || add_corner(c, xLow, yLow, kLow, xIso, 1.0, kIso, cv, w, err, errlen))
        return -1;
    c->dy_lo = 0.0;
    c->dy_hi = kIso;
    return curve_finish(c, err, errlen);
}

int stance_curve_build_ft(stance_curve *c, double eIso, double kIso, double fToe,
                          double curv, char *err, size_t errlen)
{
    const char *w = "TendonForceLengthCurve";
    double cv, xIso, xToe, xFoot, yToeMid, xToeMid, dToeMid, xToeCtrl, yToeCtrl;
    memset(c, 0, sizeof *c);
    if (!(eIso > 0))
        return stance_err_fail(err, errlen, "%s: strain_at_one_norm_force (%g) must be > 0", w, eIso);
    if (!(fToe > 0 && fToe < 1))
        return stance_err_fail(err, errlen, "%s: norm_force_at_toe_end (%g) must be in (0, 1)", w, fToe);
    if (!(kIso > 1.0 / eIso))
        return stance_err_fail(err, errlen, "%s: stiffness_at_one_norm_force (%g) must be > %g", w,
                         kIso, 1.0 / eIso);
    if (!(curv >= 0 && curv <= 1))
        return stance_err_fail(err, errlen, "%s: curviness (%g) must be in [0, 1]", w, curv);
    cv = curviness_fraction(curv);
    xIso = 1.0 + eIso;
    xToe = (fToe - 1.0) / kIso + xIso;           /* the linear part starts here */
    xFoot = 1.0 + (xToe - 1.0) / 10.0;
    yToeMid = 0.5 * fToe;
    xToeMid = (yToeMid - 1.0) / kIso + xIso;
    dToeMid = yToeMid / (xToeMid - xFoot);
    xToeCtrl = xFoot + 0.5 * (xToeMid - xFoot);
    yToeCtrl = dToeMid * (xToeCtrl - xFoot);
    if (add_corner(c, 1.0, 0.0, 0.0, xToeCtrl, yToeCtrl, dToeMid, cv, w, err, errlen)
        || add_corner(c, xToeCtrl, yToeCtrl, dToeMid, xToe, fToe, kIso, cv, w, err, errlen))
        return -1;
    c->dy_lo = 0.0;
    c->dy_hi = kIso;
    return curve_finish(c, err, errlen);
}
