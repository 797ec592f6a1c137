/* stance — one path segment over a wrap surface (include/stance/muscle/wrap.h). */
#include "stance/muscle/wrap.h"

#include <math.h>
#include <string.h>

#define TWO_PI 6.283185307179586476925286766559

/* OpenSim's DSIGN: +1 for a >= 0 */
static int dsign(double a)
{
    return a >= 0.0 ? 1 : -1;
}

/* x reduced to [0, 2 pi) */
static double angle_mod(double x)
{
    x = fmod(x, TWO_PI);
    if (x < 0.0) x += TWO_PI;
    if (x >= TWO_PI) x = 0.0;
    return x;
}

void stance_wrap_circle(double r, const double p[2], const double s[2], int dir,
                        double t1[2], double t2[2], double *theta, double *l1, double *l2)
{
    double dp = hypot(p[0], p[1]), ds = hypot(s[0], s[1]);
    double fp = atan2(p[1], p[0]), fs = atan2(s[1], s[0]);
    double ap = acos(fmin(1.0, r / dp)), as = acos(fmin(1.0, r / ds));
    /* travelling counter-clockwise, the line from p touches the circle ahead of p's
     * direction (at fp + ap) and the line to s leaves it behind s's (at fs - as) */
    double a1 = dir > 0 ? fp + ap : fp - ap, a2 = dir > 0 ? fs - as : fs + as;
    *theta = angle_mod(dir > 0 ? a2 - a1 : a1 - a2);
    t1[0] = r * cos(a1); t1[1] = r * sin(a1);
    t2[0] = r * cos(a2); t2[1] = r * sin(a2);
    *l1 = sqrt(fmax(0.0, dp * dp - r * r));
    *l2 = sqrt(fmax(0.0, ds * ds - r * r));
}

/* both ways round the circle: index 0 counter-clockwise, 1 clockwise */
typedef struct {
    double t1[2][2], t2[2][2], theta[2], l1, l2;
} two_ways;

static void both_ways(double r, const double p[2], const double s[2], two_ways *w)
{
    stance_wrap_circle(r, p, s, 1, w->t1[0], w->t2[0], &w->theta[0], &w->l1, &w->l2);
    stance_wrap_circle(r, p, s, -1, w->t1[1], w->t2[1], &w->theta[1], &w->l1, &w->l2);
}

static double dist3(const double a[3], const double b[3])
{
    double d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
    return sqrt(d0 * d0 + d1 * d1 + d2 * d2);
}

static int no_wrap(stance_wrap_result *w, int status, const double p[3], const double s[3])
{
    memset(w, 0, sizeof *w);
    w->status = status;
    w->length = dist3(p, s);
    return status;
}

/* OpenSim's choice of the way round a cylinder with a quadrant, from which tangent
 * candidates lie on the active side: r1a, r1b are the counter-clockwise and clockwise
 * tangent points from P, r2b, r2a those toward S; 0 = counter-clockwise (r1a, r2b) */
static int quadrant_way(int axis, int sign, const two_ways *tw)
{
    int a1a = dsign(tw->t1[0][axis]) == sign, a1b = dsign(tw->t1[1][axis]) == sign;
    int a2a = dsign(tw->t2[1][axis]) == sign, a2b = dsign(tw->t2[0][axis]) == sign;
    double alpha, beta;
    if (a1a && a1b) return a2a ? 1 : 0;
    if (a1a) return 0;
    if (a1b) return 1;
    if (a2a) return 1;
    if (a2b) return 0;
    /* no candidate is active: the pair with the wider angle between its points */
    alpha = acos(fmax(-1.0, fmin(1.0, (tw->t1[0][0] * tw->t2[0][0] + tw->t1[0][1] * tw->t2[0][1])
                                      / (hypot(tw->t1[0][0], tw->t1[0][1]) * hypot(tw->t2[0][0], tw->t2[0][1])))));
    beta = acos(fmax(-1.0, fmin(1.0, (tw->t1[1][0] * tw->t2[1][0] + tw->t1[1][1] * tw->t2[1][1])
                                     / (hypot(tw->t1[1][0], tw->t1[1][1]) * hypot(tw->t2[1][0], tw->t2[1][1])))));
    return alpha > beta ? 0 : 1;
}

int stance_wrap_cylinder(double r, double length, int axis, int sign, const double p[3],
                         const double s[3], stance_wrap_result *w)
{
    double d[3], dxy2, t = 0.0, near[3], H, dz, z1, z2, rt;
    int k, cross, way;
    two_ways tw;
    if (p[0] * p[0] + p[1] * p[1] < r * r || s[0] * s[0] + s[1] * s[1] < r * r)
        return no_wrap(w, STANCE_WRAP_INSIDE, p, s);
    /* the point of the segment's line nearest the axis; the segment crosses the
     * cylinder if that point is inside it and between the ends */
    for (k = 0; k < 3; k++) d[k] = s[k] - p[k];
    dxy2 = d[0] * d[0] + d[1] * d[1];
    if (dxy2 > 0.0) t = -(p[0] * d[0] + p[1] * d[1]) / dxy2;
    for (k = 0; k < 3; k++) near[k] = p[k] + t * d[k];
    cross = near[0] * near[0] + near[1] * near[1] < r * r && t > 0.0 && t < 1.0;
    if (sign == 0) {
        if (!cross) return no_wrap(w, STANCE_WRAP_NONE, p, s);
        w->status = STANCE_WRAP_MANDATORY;
    } else if (dsign(p[axis]) == sign || dsign(s[axis]) == sign) {
        if (cross) w->status = STANCE_WRAP_MANDATORY;
        else if (dsign(p[axis]) != dsign(s[axis]) && dsign(near[axis]) != sign)
            w->status = STANCE_WRAP_WRAPPED;
        else return no_wrap(w, STANCE_WRAP_NONE, p, s);
    } else {
        w->status = STANCE_WRAP_WRAPPED;
    }
    both_ways(r, p, s, &tw);
    if (sign == 0) {
        way = tw.theta[1] < tw.theta[0];
    } else {
        way = quadrant_way(axis, sign, &tw);
    }
    /* unrolled, the path is one straight line: z grows in proportion to the distance
     * travelled across the axis */
    rt = r * tw.theta[way];
    H = tw.l1 + rt + tw.l2;
    dz = s[2] - p[2];
    z1 = p[2] + dz * tw.l1 / H;
    z2 = p[2] + dz * (tw.l1 + rt) / H;
    if (fabs(z1) > 0.5 * length && fabs(z2) > 0.5 * length)
        return no_wrap(w, STANCE_WRAP_NONE, p, s);
    w->t1[0] = tw.t1[way][0]; w->t1[1] = tw.t1[way][1]; w->t1[2] = z1;
    w->t2[0] = tw.t2[way][0]; w->t2[1] = tw.t2[way][1]; w->t2[2] = z2;
    w->arc = rt * sqrt(1.0 + (dz / H) * (dz / H));
    w->length = dist3(p, w->t1) + w->arc + dist3(w->t2, s);
    return w->status;
}

/* the wrap plane of the sphere: e1 toward p, e2 in the plane of p and s (or, when the
 * segment's line passes through the centre, the plane holding the quadrant axis or
 * the coordinate axis least aligned with p) */
static void sphere_plane(const double p[3], const double s[3], int axis, int sign,
                         double e1[3], double e2[3])
{
    double n[3], np, dp = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    int k;
    for (k = 0; k < 3; k++) e1[k] = p[k] / dp;
    n[0] = e1[1] * s[2] - e1[2] * s[1];
    n[1] = e1[2] * s[0] - e1[0] * s[2];
    n[2] = e1[0] * s[1] - e1[1] * s[0];
    np = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(np > 1e-9 * sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]))) {
        double a[3] = { 0, 0, 0 };
        int c = 0;
        if (sign != 0 && fabs(e1[axis]) < 1.0 - 1e-9) c = axis;
        else
            for (k = 1; k < 3; k++)
                if (fabs(e1[k]) < fabs(e1[c])) c = k;
        a[c] = 1.0;
        n[0] = e1[1] * a[2] - e1[2] * a[1];
        n[1] = e1[2] * a[0] - e1[0] * a[2];
        n[2] = e1[0] * a[1] - e1[1] * a[0];
        np = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    }
    for (k = 0; k < 3; k++) n[k] /= np;
    e2[0] = n[1] * e1[2] - n[2] * e1[1];
    e2[1] = n[2] * e1[0] - n[0] * e1[2];
    e2[2] = n[0] * e1[1] - n[1] * e1[0];
}

int stance_wrap_sphere(double r, int axis, int sign, const double p[3], const double s[3],
                       stance_wrap_result *w)
{
    double d[3], a, b, c, disc, q1, q2, e1[3], e2[3], p2[2], s2[2], T1[2][3], T2[2][3];
    int k, way;
    two_ways tw;
    if (p[0] * p[0] + p[1] * p[1] + p[2] * p[2] < r * r || s[0] * s[0] + s[1] * s[1] + s[2] * s[2] < r * r)
        return no_wrap(w, STANCE_WRAP_INSIDE, p, s);
    /* the segment must cross the sphere: both roots of |p + t d| = r in (0, 1) */
    for (k = 0; k < 3; k++) d[k] = s[k] - p[k];
    a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    b = 2.0 * (p[0] * d[0] + p[1] * d[1] + p[2] * d[2]);
    c = p[0] * p[0] + p[1] * p[1] + p[2] * p[2] - r * r;
    disc = b * b - 4.0 * a * c;
    if (!(a > 0.0) || disc < 0.0) return no_wrap(w, STANCE_WRAP_NONE, p, s);
    q1 = (-b - sqrt(disc)) / (2.0 * a);
    q2 = (-b + sqrt(disc)) / (2.0 * a);
    if (!(q1 > 0.0 && q1 < 1.0 && q2 > 0.0 && q2 < 1.0)) return no_wrap(w, STANCE_WRAP_NONE, p, s);
    w->status = (sign != 0 && (dsign(p[axis]) == sign || dsign(s[axis]) == sign))
                ? STANCE_WRAP_MANDATORY : STANCE_WRAP_WRAPPED;
    sphere_plane(p, s, axis, sign, e1, e2);
    p2[0] = p[0] * e1[0] + p[1] * e1[1] + p[2] * e1[2];
    p2[1] = 0.0;
    s2[0] = s[0] * e1[0] + s[1] * e1[1] + s[2] * e1[2];
    s2[1] = s[0] * e2[0] + s[1] * e2[1] + s[2] * e2[2];
    both_ways(r, p2, s2, &tw);
    for (way = 0; way < 2; way++)
        for (k = 0; k < 3; k++) {
            T1[way][k] = tw.t1[way][0] * e1[k] + tw.t1[way][1] * e2[k];
            T2[way][k] = tw.t2[way][0] * e1[k] + tw.t2[way][1] * e2[k];
        }
    if (sign == 0 || (dsign(p[axis]) == sign && dsign(s[axis]) == sign)) {
        way = tw.theta[1] < tw.theta[0];
    } else {
        /* the way whose bulge (T1 - P) + (T2 - S) points furthest along the active axis */
        double g0 = sign * (T1[0][axis] - p[axis] + T2[0][axis] - s[axis]);
        double g1 = sign * (T1[1][axis] - p[axis] + T2[1][axis] - s[axis]);
        way = g1 > g0 || (g1 == g0 && tw.theta[1] < tw.theta[0]);
    }
    memcpy(w->t1, T1[way], sizeof w->t1);
    memcpy(w->t2, T2[way], sizeof w->t2);
    w->arc = r * tw.theta[way];
    w->length = dist3(p, w->t1) + w->arc + dist3(w->t2, s);
    return w->status;
}
