/* stance — one path segment over an ellipsoid (include/stance/muscle/wrap.h): OpenSim's
 * WrapEllipsoid decisions, the exact length of its planar path and that length's exact
 * derivatives.
 *
 * One routine (ell_eval) computes the wrapped path in complex arithmetic: run with real
 * end points it gives the path, run with an end point coordinate moved by i h (h =
 * 2^-600) its imaginary part is h times the length's derivative along that coordinate
 * (complex-step differentiation). Every branch looks at real parts only, and every
 * operation is first-order exact (the helpers below: a product of two imaginary parts
 * underflows to 0), so the real parts are those of a real computation bit for bit and
 * the derivatives are exact to rounding, through the tangent points and the plane
 * alike. The closest points on the ellipsoid that choose the plane are roots of
 * OpenSim's secular equation: found once by Newton in real arithmetic, their
 * imaginary parts follow from the implicit function theorem, so the six derivative
 * passes reuse the roots of the first. The hybrid method's fan (298 closest points) is
 * summed once, in real arithmetic, with its Jacobians with respect to the chord's ends;
 * the passes take its imaginary part from those.
 *
 * Everything is done, as OpenSim does, in coordinates scaled by 3 / (a + b + c), where
 * its thresholds apply. */
#include "stance/muscle/wrap.h"

#include <complex.h>
#include <math.h>
#include <string.h>

#include "stance/model/model.h"

typedef double complex cx;

#define TWO_PI        6.283185307179586476925286766559
#define END_TOL       1e-4      /* an end inside below -END_TOL, on the surface within it  */
#define COLLINEAR_TOL 1e-4      /* p1m . p2m - 1 closer to 0: collinear ends               */
#define ZERO_TOL      2e-13     /* OpenSim's ROUNDOFF_ERROR: on a coordinate plane          */
#define MU_BLEND_MIN  0.7073    /* below: the fan alone                                    */
#define MU_BLEND_MAX  0.9       /* above: the most parallel axis alone                     */
#define SV_BLEND      0.3       /* the axial point fades out this close to the chord ends  */
#define FAN_SAMPLES   300
#define SEG_LEN       0.001     /* m: OpenSim's polyline segment                          */
#define MAX_SEGS      499
#define HSTEP         0x1p-600  /* the imaginary step                                     */
#define NCACHE        (FAN_SAMPLES + 8)

/* 16-point Gauss-Legendre rule on [-1, 1]: nodes +-x, weights w */
static const double gl_x[8] = {
    0.0950125098376374401853193, 0.2816035507792589132304605, 0.4580167776572273863424194,
    0.6178762444026437484466718, 0.7554044083550030338951012, 0.8656312023878317438804679,
    0.9445750230732325760779884, 0.9894009349916499325961542 };
static const double gl_w[8] = {
    0.1894506104550684962853967, 0.1826034150449235888667637, 0.1691565193950025381893121,
    0.1495959888165767320815017, 0.1246289712555338720524763, 0.0951585116824927848099251,
    0.0622535239386478928628438, 0.0271524594117540948517806 };

/* ---- first-order complex arithmetic: real parts exactly those of real arithmetic */

static cx mk(double re, double im)
{
    return re + im * I;
}

static cx cdiv(cx a, cx b)
{
    double br = creal(b);
    return mk(creal(a) / br, (cimag(a) * br - creal(a) * cimag(b)) / (br * br));
}

static cx csq(cx a)
{
    return a * a;
}

static cx csqrt1(cx a)
{
    double s = sqrt(creal(a));
    return mk(s, s > 0.0 ? cimag(a) / (2.0 * s) : 0.0);
}

static cx cabs1(cx a)
{
    return creal(a) < 0.0 ? -a : a;
}

static cx catan2_1(cx y, cx x)
{
    double xr = creal(x), yr = creal(y);
    return mk(atan2(yr, xr), (xr * cimag(y) - yr * cimag(x)) / (xr * xr + yr * yr));
}

static cx cacos1(cx u)
{
    double ur = creal(u);
    return mk(acos(ur), -cimag(u) / sqrt(1.0 - ur * ur));
}

static cx ccos1(cx a)
{
    return mk(cos(creal(a)), -cimag(a) * sin(creal(a)));
}

static cx csin1(cx a)
{
    return mk(sin(creal(a)), cimag(a) * cos(creal(a)));
}

static cx dot3(const cx a[3], const cx b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const cx a[3], const cx b[3], cx c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* OpenSim's NormalizeOrZero; returns the norm */
static cx unit3(const cx a[3], cx u[3])
{
    cx n = csqrt1(dot3(a, a));
    int k;
    for (k = 0; k < 3; k++) u[k] = creal(n) >= 2.220446049250313e-16 ? cdiv(a[k], n) : 0.0;
    return n;
}

static double rdot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* ---- the ellipsoid and the closest points on it */

typedef struct {
    double a[3];            /* semi-axes, scaled                                     */
    double factor;          /* 3 / (a + b + c)                                       */
    int axis, sign, method;
    int nroot, iroot;       /* secular roots found (first pass), reused (later ones) */
    double root[NCACHE];
    int nocache;            /* 1: closest points solved afresh, not cached           */
    int fan_done;           /* the fan's sum and its Jacobians are computed          */
    int want_grad;          /* the Jacobians are wanted (derivative passes follow)   */
    double fan_sum[3], fan_k1[3][3], fan_k2[3][3];
} ell;

/* sum a2 u^2 / (t + a2)^2 over n axes, and (if D) sum a2 u^2 / (t + a2)^3 */
static double secular_sum(const double *a2, const double *u, int n, double t, double *D)
{
    double S = 0.0, Ds = 0.0;
    int i;
    for (i = 0; i < n; i++) {
        double d = t + a2[i], q = a2[i] * u[i] * u[i] / (d * d);
        S += q;
        Ds += q / d;
    }
    if (D) *D = Ds;
    return S;
}

/* the root t > -min a2 of S(t) = sum a2 u^2 / (t + a2)^2 = 1 over n axes: Newton on
 * S^(-1/2) - 1, concave and increasing there (a power mean of exponent -2 of the
 * t + a2), so that from the left it climbs monotonically onto the root; it is nearly
 * linear near a pole, where Newton on S itself crawls. The start is the largest of the
 * one-axis roots a |u| - a2 (S >= 1 there), or `hint` if that is nearer and still left
 * of the root (the previous root of the fan) */
static double secular_root(const double *a2, const double *u, int n, double hint)
{
    double t = -INFINITY, top = 0.0;
    int i, it;
    for (i = 0; i < n; i++) {
        double c = sqrt(a2[i]) * fabs(u[i]) - a2[i];
        if (c > t) t = c;
        if (a2[i] > top) top = a2[i];
    }
    if (hint > t && secular_sum(a2, u, n, hint, NULL) >= 1.0) t = hint;
    for (it = 0; it < 200; it++) {
        double D, S = secular_sum(a2, u, n, t, &D), step;
        if (!(D > 0.0)) break;
        step = (S * sqrt(S) - S) / D;
        if (!(step > 0.0)) break;
        t += step;
        if (step <= 1e-16 * (fabs(t) + top)) break;
    }
    return t;
}

/* x = the closest point to u on the ellipse (n = 2) or ellipsoid (n = 3) of the axes
 * ax[]: x_i = a_i^2 u_i / (t + a_i^2) at the secular root t, whose imaginary part is
 * the implicit function theorem's */
static void closest_secular(ell *E, const int *ax, int n, const cx u[3], cx x[3])
{
    double a2[3], ur[3], t, num = 0.0, den = 0.0;
    cx tc;
    int i;
    for (i = 0; i < n; i++) {
        a2[i] = E->a[ax[i]] * E->a[ax[i]];
        ur[i] = creal(u[ax[i]]);
    }
    if (!E->nocache && E->iroot < E->nroot) {
        t = E->root[E->iroot++];
    } else {
        t = secular_root(a2, ur, n, NAN);
        if (!E->nocache && E->nroot < NCACHE) E->root[E->nroot++] = t;
        if (!E->nocache) E->iroot = E->nroot;
    }
    for (i = 0; i < n; i++) {
        double d = t + a2[i];
        num += a2[i] * ur[i] * cimag(u[ax[i]]) / (d * d);
        den += a2[i] * ur[i] * ur[i] / (d * d * d);
    }
    tc = mk(t, den != 0.0 ? num / den : 0.0);
    for (i = 0; i < n; i++) x[ax[i]] = cdiv(a2[i] * u[ax[i]], tc + a2[i]);
}

/* OpenSim's closestPointToEllipse over axes i, j (its special cases on the axes) */
static void closest_ellipse(ell *E, int i, int j, const cx u[3], cx x[3])
{
    double a = E->a[i], b = E->a[j], ur = creal(u[i]), vr = creal(u[j]);
    int nx = fabs(ur) <= ZERO_TOL, ny = fabs(vr) <= ZERO_TOL, ax[2];
    if (nx && ny) {
        if (a < b) { x[i] = ur < 0.0 ? -a : a; x[j] = u[j]; }
        else { x[i] = u[i]; x[j] = vr < 0.0 ? -b : b; }
        return;
    }
    if (nx) {
        if (a >= b || fabs(vr) >= b - a * a / b) {
            x[i] = u[i];
            x[j] = vr >= 0.0 ? b : -b;
        } else {
            cx y = b * b * u[j] / (b * b - a * a);
            x[i] = a * csqrt1(cabs1(1.0 - csq(y / b)));
            x[j] = y;
        }
        return;
    }
    if (ny) {
        if (b >= a || fabs(ur) >= a - b * b / a) {
            x[i] = ur >= 0.0 ? a : -a;
            x[j] = u[j];
        } else {
            cx y = a * a * u[i] / (a * a - b * b);
            x[j] = b * csqrt1(cabs1(1.0 - csq(y / a)));
            x[i] = y;
        }
        return;
    }
    ax[0] = i;
    ax[1] = j;
    closest_secular(E, ax, 2, u, x);
}

/* OpenSim's findClosestPoint: a point on (or within ROUNDOFF_ERROR of) a coordinate
 * plane, or any point when `special` names a plane, goes to that plane's ellipse (of
 * several planes, the one of the narrowest section) */
static void closest(ell *E, const cx u[3], int special, cx x[3])
{
    static const int all[3] = { 0, 1, 2 };
    if (special < 0) {
        double best = INFINITY;
        int i;
        for (i = 0; i < 3; i++)
            if (fabs(creal(u[i])) <= ZERO_TOL) {
                double sum = E->a[(i + 1) % 3] + E->a[(i + 2) % 3];
                if (best > sum) { special = i; best = sum; }
            }
    }
    if (special >= 0) {
        x[special] = u[special];
        closest_ellipse(E, (special + 1) % 3, (special + 2) % 3, u, x);
        return;
    }
    closest_secular(E, all, 3, u, x);
}

/* ---- the plane's point c1, OpenSim's three methods */

/* The fan: the sum of the unit vectors from the chord's points r1 + tau (r2 - r1), tau =
 * 1/300 ... 298/300, to their closest points, with its Jacobians k1, k2 with respect to
 * r1 and r2, in real arithmetic (the derivative passes then need only these: the
 * fan's imaginary part is k1 Im r1 + k2 Im r2). A closest point's Jacobian is the
 * implicit function theorem's; for one of OpenSim's special cases (a point within
 * ROUNDOFF_ERROR of a coordinate plane) it comes from complex steps of closest(). */
static void fan_sums(ell *E, const double r1[3], const double r2[3])
{
    double hint = -INFINITY, a2[3];
    int i, j, k, l;
    memset(E->fan_sum, 0, sizeof E->fan_sum);
    memset(E->fan_k1, 0, sizeof E->fan_k1);
    memset(E->fan_k2, 0, sizeof E->fan_k2);
    for (k = 0; k < 3; k++) a2[k] = E->a[k] * E->a[k];
    for (i = 1; i < FAN_SAMPLES - 1; i++) {
        double tau = (double)i / FAN_SAMPLES, u[3], x[3], jx[3][3], w[3], nw, v[3], jv[3][3];
        int special = 0;
        for (k = 0; k < 3; k++) {
            u[k] = r1[k] + tau * (r2[k] - r1[k]);
            if (fabs(u[k]) <= ZERO_TOL) special = 1;
        }
        if (special) {
            cx uc[3], xc[3];
            E->nocache = 1;
            for (j = 0; j < (E->want_grad ? 3 : 1); j++) {
                for (k = 0; k < 3; k++) uc[k] = mk(u[k], k == j ? HSTEP : 0.0);
                closest(E, uc, -1, xc);
                for (k = 0; k < 3; k++) {
                    x[k] = creal(xc[k]);
                    jx[k][j] = cimag(xc[k]) / HSTEP;
                }
            }
            E->nocache = 0;
        } else {
            double d[3], den = 0.0, t = secular_root(a2, u, 3, hint);
            hint = t;
            for (k = 0; k < 3; k++) {
                d[k] = t + a2[k];
                x[k] = a2[k] * u[k] / d[k];
                den += a2[k] * u[k] * u[k] / (d[k] * d[k] * d[k]);
            }
            for (k = 0; k < 3 && E->want_grad; k++)
                for (j = 0; j < 3; j++)
                    jx[k][j] = (k == j ? a2[k] / d[k] : 0.0) - x[k] / d[k] * (a2[j] * u[j] / (d[j] * d[j])) / den;
        }
        for (k = 0; k < 3; k++) w[k] = x[k] - u[k];
        nw = sqrt(rdot(w, w));
        if (!(nw >= 2.220446049250313e-16)) continue;   /* OpenSim's NormalizeOrZero: 0 */
        for (k = 0; k < 3; k++) v[k] = w[k] / nw;
        for (k = 0; k < 3; k++) E->fan_sum[k] += v[k];
        if (!E->want_grad) continue;
        /* d v = (I - v v^T) (dx - du) / |w| */
        for (k = 0; k < 3; k++)
            for (j = 0; j < 3; j++) {
                double acc = 0.0;
                for (l = 0; l < 3; l++) acc += ((k == l) - v[k] * v[l]) * (jx[l][j] - (l == j));
                jv[k][j] = acc / nw;
            }
        for (k = 0; k < 3; k++) {
            for (j = 0; j < 3; j++) {
                E->fan_k1[k][j] += (1.0 - tau) * jv[k][j];
                E->fan_k2[k][j] += tau * jv[k][j];
            }
        }
    }
}

static void lerp3(const cx a[3], cx t, const cx d[3], cx out[3])
{
    int k;
    for (k = 0; k < 3; k++) out[k] = a[k] + t * d[k];
}

/* c1 from the chord r1 -> r2; *fan gets OpenSim's fan weight (-inf when the fan was not
 * used), *mub the blended parallelism of the most parallel axis. Returns 0 when OpenSim
 * starts its tangent search from the chord's ends rather than from c1 (axial, the
 * point of the most parallel axis's plane off the chord), else 1. */
static int plane_point(ell *E, const cx P[3], const cx S[3], const cx r1[3], const cx r2[3],
                       cx c1[3], cx *fan, int *has_fan, cx *mub)
{
    cx d[3], u[3], mu[3], tb, sv[3], tc1[3], mid[3];
    int k, b = 0;
    for (k = 0; k < 3; k++) {
        d[k] = r2[k] - r1[k];
        u[k] = P[k] - S[k];
    }
    unit3(u, u);
    for (k = 0; k < 3; k++) mu[k] = cabs1(u[k]);
    for (k = 1; k < 3; k++)
        if (creal(mu[k]) > creal(mu[b])) b = k;
    *has_fan = 0;
    *fan = 0.0;
    for (k = 0; k < 3; k++) mid[k] = r1[k] + 0.5 * d[k];
    if (E->method == STANCE_WRAP_MIDPOINT) {
        *mub = mu[b];
        closest(E, mid, -1, c1);
        return 1;
    }
    /* the Frans point: where the chord's line crosses the plane of the most parallel axis */
    tb = cdiv(-r1[b], d[b]);
    lerp3(r1, tb, d, sv);
    closest(E, sv, b, tc1);
    *mub = mu[b];
    if (E->method == STANCE_WRAP_HYBRID && creal(*mub) > MU_BLEND_MIN) {
        cx s = 1.0;
        double t = creal(tb);
        if (t < 0.0 || t > 1.0) s = 0.0;
        else if (t < SV_BLEND) s = tb / SV_BLEND;
        else if (t > 1.0 - SV_BLEND) s = (1.0 - tb) / SV_BLEND;
        if (creal(s) < 1.0) *mub = MU_BLEND_MIN + s * (*mub - MU_BLEND_MIN);
    }
    if (E->method == STANCE_WRAP_AXIAL || creal(*mub) > MU_BLEND_MIN) memcpy(c1, tc1, sizeof tc1);
    if (E->method == STANCE_WRAP_HYBRID && creal(*mub) < MU_BLEND_MAX) {
        /* the fan: the mean direction from the chord's points to their closest points */
        cx sum[3], tip[3], c[3];
        int j;
        if (!E->fan_done) {
            double q1[3], q2[3];
            for (k = 0; k < 3; k++) {
                q1[k] = creal(r1[k]);
                q2[k] = creal(r2[k]);
            }
            fan_sums(E, q1, q2);
            E->fan_done = 1;
        }
        for (k = 0; k < 3; k++) {
            double im = 0.0;
            for (j = 0; j < 3; j++) im += E->fan_k1[k][j] * cimag(r1[j]) + E->fan_k2[k][j] * cimag(r2[j]);
            sum[k] = mk(E->fan_sum[k], im);
        }
        unit3(sum, sum);
        for (k = 0; k < 3; k++) tip[k] = mid[k] + sum[k];
        *has_fan = 1;
        if (creal(*mub) <= MU_BLEND_MIN) {
            closest(E, tip, -1, c1);
            *fan = 1.0;
        } else {
            cx tt = (*mub - MU_BLEND_MIN) / (MU_BLEND_MAX - MU_BLEND_MIN);
            closest(E, tip, -1, c);
            for (k = 0; k < 3; k++) tip[k] = tt * c1[k] + (1.0 - tt) * c[k];
            closest(E, tip, -1, c1);
            *fan = 1.0 - tt;
        }
    }
    return E->method != STANCE_WRAP_AXIAL || (creal(tb) > 0.0 && creal(tb) < 1.0);
}

/* ---- the path in the plane */

typedef struct {
    int status;
    cx t1[3], t2[3];        /* tangent points (scaled)                 */
    cx l1, arc, l2;         /* the three parts of the length (scaled)  */
} ell_path;

/* x reduced to [0, 2 pi) by the real part */
static cx angle_mod(cx x)
{
    double k = floor(creal(x) / TWO_PI);
    x -= k * TWO_PI;
    if (creal(x) >= TWO_PI) x -= TWO_PI;
    if (creal(x) < 0.0) x = 0.0;
    return x;
}

/* length of the section ellipse X(th) = X0 + B (cos th, sin th) from th = a1 turning by
 * delta in direction dir, |dX/dth| = sqk |((sin + rho cos) / L11, cos / L22)|; Gauss-
 * Legendre panels narrow enough (half-width 0.8 atanh(ratio), ratio = minor / major
 * semi-axis: the integrand's branch points lie atanh(ratio) off the real axis) that
 * each is exact to rounding */
static cx section_arc(cx a1, cx delta, int dir, cx L11, cx L22, cx rho, cx sqk, double ratio)
{
    double dmin = ratio < 1.0 - 1e-12 ? 1.6 * atanh(ratio) : INFINITY, panels;
    int np, k, j, sgn;
    cx h, sum = 0.0;
    if (!(dmin > 1e-3)) dmin = 1e-3;   /* a section 1e-3 as wide as long, or worse */
    panels = ceil(creal(delta) / dmin);
    np = panels > 4096.0 ? 4096 : panels < 1.0 ? 1 : (int)panels;
    h = delta / np;
    for (k = 0; k < np; k++) {
        cx c = a1 + dir * h * (k + 0.5);
        for (j = 0; j < 8; j++)
            for (sgn = -1; sgn <= 1; sgn += 2) {
                cx th = c + sgn * dir * 0.5 * gl_x[j] * h, s = csin1(th), co = ccos1(th);
                sum += gl_w[j] * csqrt1(csq(cdiv(s + rho * co, L11)) + csq(cdiv(co, L22)));
            }
    }
    return sqk * sum * h * 0.5;
}

static void runit(double a[3])
{
    double n = sqrt(rdot(a, a));
    int k;
    for (k = 0; k < 3; k++) a[k] = n >= 2.220446049250313e-16 ? a[k] / n : 0.0;
}

/* OpenSim's ray from a0 at angle phi (rotating from ar1 toward vsy) to the surface */
static void ray_point(const ell *E, const double a0[3], const double ar1[3], const double vsy[3],
                      double phi, double out[3])
{
    double r[3], aa = 0.0, bb = 0.0, cc = -1.0, mu;
    int k;
    for (k = 0; k < 3; k++) {
        r[k] = cos(phi) * ar1[k] + sin(phi) * vsy[k];
        aa += (r[k] / E->a[k]) * (r[k] / E->a[k]);
        bb += 2.0 * (r[k] / E->a[k]) * (a0[k] / E->a[k]);
        cc += (a0[k] / E->a[k]) * (a0[k] / E->a[k]);
    }
    mu = (-bb + sqrt(bb * bb - 4.0 * aa * cc)) / (2.0 * aa);
    for (k = 0; k < 3; k++) out[k] = a0[k] + mu * r[k];
}

/* OpenSim's way round from r1 to r2 (+1: counter-clockwise about the plane normal n):
 * the shorter turn seen from a0, the point where the coordinate axis most normal to the
 * plane meets it; with a quadrant, the other way if the polyline's first or last
 * segment turns back toward its end point (the wrong-way test). When a0 is not inside
 * the section, OpenSim's rays from it cross the section twice and its polyline (of the
 * far crossings) is no path on the surface: then the way of the tangent points, dir. */
static int opensim_way(const ell *E, const double n[3], double n4, const double r1[3],
                       const double r2[3], const double p1[3], const double p2[3], int dir)
{
    double a0[3] = { 0, 0, 0 }, ar1[3], ar2[3], vsz[3], vsy[3], phi0, len, c;
    int k, imax = 0, way, nseg;
    for (k = 1; k < 3; k++)
        if (fabs(n[k]) > fabs(n[imax])) imax = k;
    a0[imax] = -n4 / n[imax];
    if ((a0[imax] / E->a[imax]) * (a0[imax] / E->a[imax]) >= 1.0) return dir;
    for (k = 0; k < 3; k++) {
        ar1[k] = r1[k] - a0[k];
        ar2[k] = r2[k] - a0[k];
    }
    runit(ar1);
    runit(ar2);
    c = rdot(ar1, ar2);
    phi0 = acos(c > 1.0 ? 1.0 : c < -1.0 ? -1.0 : c);
    vsz[0] = ar1[1] * ar2[2] - ar1[2] * ar2[1];
    vsz[1] = ar1[2] * ar2[0] - ar1[0] * ar2[2];
    vsz[2] = ar1[0] * ar2[1] - ar1[1] * ar2[0];
    runit(vsz);
    way = rdot(vsz, n) >= 0.0 ? 1 : -1;
    if (E->sign == 0) return way;
    for (k = 0, len = 0.0; k < 3; k++) len += (r1[k] - r2[k]) * (r1[k] - r2[k]);
    len = sqrt(len) / E->factor;
    if (len < SEG_LEN) return way;
    nseg = (int)(len / SEG_LEN);
    if (nseg > MAX_SEGS) nseg = MAX_SEGS;
    if (nseg < 2) return way;
    vsy[0] = vsz[1] * ar1[2] - vsz[2] * ar1[1];
    vsy[1] = vsz[2] * ar1[0] - vsz[0] * ar1[2];
    vsy[2] = vsz[0] * ar1[1] - vsz[1] * ar1[0];
    {
        double w1[3], w2[3], d1[3], e1[3], d2[3], e2[3], dphi = phi0 / nseg;
        ray_point(E, a0, ar1, vsy, dphi, w1);
        ray_point(E, a0, ar1, vsy, (nseg - 1) * dphi, w2);
        for (k = 0; k < 3; k++) {
            d1[k] = p1[k] - r1[k];
            e1[k] = w1[k] - r1[k];
            d2[k] = p2[k] - r2[k];
            e2[k] = w2[k] - r2[k];
        }
        runit(d1); runit(e1); runit(d2); runit(e2);
        if (rdot(d1, e1) > 0.0 || rdot(d2, e2) > 0.0) way = -way;
    }
    return way;
}

static int ell_none(ell_path *o, int status)
{
    memset(o, 0, sizeof *o);
    o->status = status;
    return status;
}

/* the wrapped path of P -> S (scaled coordinates) */
static int ell_eval(ell *E, const cx P[3], const cx S[3], ell_path *o)
{
    const double *a = E->a;
    cx p1e = -1.0, p2e = -1.0, pm[3], sm[3], f1[3], f2[3], aa, bb, cc, disc, l1, l2, r1[3], r2[3];
    cx c1[3], fan, mub, d[3], pc[3], n[3], e1[3], e2[3], M11 = 0, M12 = 0, M22 = 0, g1 = 0, g2 = 0;
    cx det, w0[2], kap, sqk, L11, L21, L22, rho, zp[2], zs[2], zc[2], wsx, wcx, wcy, ang[2], z[2][2];
    double side, t1r[3], t2r[3], pr[3], sr[3], nr[3], lam, dis, ratio;
    int k, has_fan, dir, way, j, from_c1;
    E->iroot = 0;
    for (k = 0; k < 3; k++) {
        p1e += csq(P[k] / a[k]);
        p2e += csq(S[k] / a[k]);
    }
    if (creal(p1e) < -END_TOL || creal(p2e) < -END_TOL) return ell_none(o, STANCE_WRAP_INSIDE);
    unit3(P, pm);
    unit3(S, sm);
    if (fabs(creal(dot3(pm, sm)) - 1.0) < COLLINEAR_TOL) return ell_none(o, STANCE_WRAP_NONE);
    /* the line P + l (P - S)... as OpenSim: S + l (P - S), both roots in (0, 1) */
    for (k = 0; k < 3; k++) {
        f1[k] = (P[k] - S[k]) / a[k];
        f2[k] = S[k] / a[k];
    }
    aa = dot3(f1, f1);
    bb = 2.0 * dot3(f1, f2);
    cc = dot3(f2, f2) - 1.0;
    disc = bb * bb - 4.0 * aa * cc;
    if (creal(disc) < 0.0) return ell_none(o, STANCE_WRAP_NONE);
    l1 = cdiv(-bb + csqrt1(disc), 2.0 * aa);
    l2 = cdiv(-bb - csqrt1(disc), 2.0 * aa);
    if (!(creal(l1) > 0.0 && creal(l1) < 1.0) || !(creal(l2) > 0.0 && creal(l2) < 1.0))
        return ell_none(o, STANCE_WRAP_NONE);
    for (k = 0; k < 3; k++) {
        r1[k] = S[k] + l1 * (P[k] - S[k]);
        r2[k] = S[k] + l2 * (P[k] - S[k]);
    }
    from_c1 = plane_point(E, P, S, r1, r2, c1, &fan, &has_fan, &mub);
    /* a quadrant: c1 on the inactive side is mirrored across the plane; after the fan
     * (OpenSim tests its weight against -infinity in a way that is never true, so an
     * unset weight stays unset) it is moved toward that plane by the fan weight and put
     * back on the surface */
    if (E->sign != 0 && (creal(c1[E->axis]) >= 0.0 ? 1 : -1) != E->sign) {
        c1[E->axis] = -c1[E->axis];
        from_c1 = 1;
        if (has_fan && creal(fan) > 0.0) {
            cx tc[3];
            if (creal(fan) > 1.0) fan = 1.0;
            memcpy(tc, c1, sizeof tc);
            tc[E->axis] = c1[E->axis] - fan * c1[E->axis];
            closest(E, tc, -1, c1);
        }
    }
    /* the plane through P, S and c1 */
    for (k = 0; k < 3; k++) {
        d[k] = P[k] - S[k];
        pc[k] = P[k] - c1[k];
    }
    cross3(d, pc, n);
    unit3(n, n);
    if (creal(dot3(n, n)) == 0.0) return ell_none(o, STANCE_WRAP_NONE);
    /* plane coordinates w about P along e1 = (S - P) / |S - P| and e2 = n x e1; the
     * section is w^T M w + 2 g.w + p1e = 0, centre w0, (w - w0)^T M (w - w0) = kap, and
     * z = L^T (w - w0) / sqrt(kap) (M = L L^T) maps it onto the unit circle */
    for (k = 0; k < 3; k++) d[k] = S[k] - P[k];
    unit3(d, e1);
    cross3(n, e1, e2);
    for (k = 0; k < 3; k++) {
        double ia2 = 1.0 / (a[k] * a[k]);
        M11 += e1[k] * e1[k] * ia2;
        M12 += e1[k] * e2[k] * ia2;
        M22 += e2[k] * e2[k] * ia2;
        g1 += P[k] * e1[k] * ia2;
        g2 += P[k] * e2[k] * ia2;
    }
    det = M11 * M22 - M12 * M12;
    w0[0] = cdiv(-(M22 * g1 - M12 * g2), det);
    w0[1] = cdiv(-(M11 * g2 - M12 * g1), det);
    kap = -(g1 * w0[0] + g2 * w0[1]) - p1e;
    if (!(creal(kap) > 0.0)) return ell_none(o, STANCE_WRAP_NONE);
    sqk = csqrt1(kap);
    L11 = csqrt1(M11);
    L21 = cdiv(M12, L11);
    L22 = csqrt1(M22 - L21 * L21);
    rho = cdiv(L21, L22);
    wsx = dot3(d, e1);
    for (k = 0; k < 3; k++) pc[k] = c1[k] - P[k];
    wcx = dot3(pc, e1);
    wcy = dot3(pc, e2);
    zp[0] = cdiv(L11 * (-w0[0]) + L21 * (-w0[1]), sqk);
    zp[1] = cdiv(L22 * (-w0[1]), sqk);
    zs[0] = cdiv(L11 * (wsx - w0[0]) + L21 * (-w0[1]), sqk);
    zs[1] = zp[1];
    zc[0] = cdiv(L11 * (wcx - w0[0]) + L21 * (wcy - w0[1]), sqk);
    zc[1] = cdiv(L22 * (wcy - w0[1]), sqk);
    /* the tangent points on c1's side of the chord: counter-clockwise round the circle
     * when c1 is right of P -> S. When OpenSim starts its tangent search from the
     * chord's ends instead (axial, see plane_point), the side away from the section's
     * centre (z = 0): the shorter way. */
    if (from_c1) {
        side = creal(zs[0] - zp[0]) * creal(zc[1] - zp[1]) - creal(zs[1] - zp[1]) * creal(zc[0] - zp[0]);
    } else {
        side = -(creal(zs[0] - zp[0]) * creal(-zp[1]) - creal(zs[1] - zp[1]) * creal(-zp[0]));
    }
    if (side == 0.0) return ell_none(o, STANCE_WRAP_NONE);
    dir = side < 0.0 ? 1 : -1;
    for (j = 0; j < 2; j++) {
        const cx *zq = j ? zs : zp;
        cx e = j ? p2e : p1e, phi = catan2_1(zq[1], zq[0]);
        if (fabs(creal(e)) < END_TOL) {
            ang[j] = phi;   /* the end is on the surface: the path starts there */
        } else {
            cx beta = cacos1(cdiv(1.0, csqrt1(zq[0] * zq[0] + zq[1] * zq[1])));
            ang[j] = j ? phi - dir * beta : phi + dir * beta;
        }
        z[j][0] = ccos1(ang[j]);
        z[j][1] = csin1(ang[j]);
    }
    /* back to 3-D: w = w0 + sqrt(kap) L^-T z */
    for (j = 0; j < 2; j++) {
        cx wy = w0[1] + sqk * cdiv(z[j][1], L22);
        cx wx = w0[0] + cdiv(sqk * z[j][0] - L21 * (wy - w0[1]), L11);
        cx *t = j ? o->t2 : o->t1;
        for (k = 0; k < 3; k++) t[k] = P[k] + wx * e1[k] + wy * e2[k];
    }
    /* OpenSim's r1, r2 for its choice of the way: an end on the surface is its own */
    for (k = 0; k < 3; k++) {
        pr[k] = creal(P[k]);
        sr[k] = creal(S[k]);
        t1r[k] = fabs(creal(p1e)) < END_TOL ? pr[k] : creal(o->t1[k]);
        t2r[k] = fabs(creal(p2e)) < END_TOL ? sr[k] : creal(o->t2[k]);
        nr[k] = creal(n[k]);
    }
    way = opensim_way(E, nr, -creal(dot3(n, c1)), t1r, t2r, pr, sr, dir);
    /* the semi-axis ratio of the section: sqrt of M's eigenvalue ratio */
    dis = sqrt((creal(M11) - creal(M22)) * (creal(M11) - creal(M22)) + 4.0 * creal(M12) * creal(M12));
    lam = 0.5 * (creal(M11) + creal(M22));
    ratio = sqrt(fmax(0.0, lam - 0.5 * dis) / (lam + 0.5 * dis));
    o->arc = section_arc(ang[0], angle_mod(way > 0 ? ang[1] - ang[0] : ang[0] - ang[1]), way, L11, L22,
                         rho, sqk, ratio);
    for (k = 0; k < 3; k++) {
        f1[k] = P[k] - o->t1[k];
        f2[k] = S[k] - o->t2[k];
    }
    o->l1 = creal(dot3(f1, f1)) > 0.0 ? csqrt1(dot3(f1, f1)) : 0.0;
    o->l2 = creal(dot3(f2, f2)) > 0.0 ? csqrt1(dot3(f2, f2)) : 0.0;
    o->status = STANCE_WRAP_MANDATORY;
    return o->status;
}

int stance_wrap_ellipsoid(const double dim[3], int axis, int sign, int method, const double p[3],
                          const double s[3], stance_wrap_result *w, double grad[6])
{
    ell E;
    ell_path o;
    cx P[3], S[3];
    int pass, k, npass = grad ? 6 : 1;
    E.factor = 3.0 / (dim[0] + dim[1] + dim[2]);
    for (k = 0; k < 3; k++) E.a[k] = dim[k] * E.factor;
    E.axis = axis;
    E.sign = sign;
    E.method = method;
    E.nroot = 0;
    E.nocache = 0;
    E.fan_done = 0;
    E.want_grad = grad != NULL;
    for (pass = 0; pass < npass; pass++) {
        double L;
        for (k = 0; k < 3; k++) {
            P[k] = mk(p[k] * E.factor, grad && pass == k ? HSTEP * E.factor : 0.0);
            S[k] = mk(s[k] * E.factor, grad && pass == k + 3 ? HSTEP * E.factor : 0.0);
        }
        ell_eval(&E, P, S, &o);
        if (o.status < STANCE_WRAP_WRAPPED) {
            double d[3], len;
            for (k = 0; k < 3; k++) d[k] = p[k] - s[k];
            len = sqrt(rdot(d, d));
            memset(w, 0, sizeof *w);
            w->status = o.status;
            w->length = len;
            if (grad)
                for (k = 0; k < 3; k++) {
                    grad[k] = len > 0.0 ? d[k] / len : 0.0;
                    grad[3 + k] = -grad[k];
                }
            return w->status;
        }
        L = creal(o.l1 + o.arc + o.l2) / E.factor;
        if (grad) grad[pass] = cimag(o.l1 + o.arc + o.l2) / E.factor / HSTEP;
        if (pass == 0) {
            w->status = o.status;
            for (k = 0; k < 3; k++) {
                w->t1[k] = creal(o.t1[k]) / E.factor;
                w->t2[k] = creal(o.t2[k]) / E.factor;
            }
            w->arc = creal(o.arc) / E.factor;
            w->length = L;
        }
    }
    return w->status;
}
