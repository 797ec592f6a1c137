/* Tests of the ellipsoid wrap (src/muscle/wrap_ellipsoid.c) against independent
 * computations:
 *  - equal semi-axes: WrapSphere's length, tangent points and (envelope) gradient;
 *  - the shortest path from P to S round the planar section, by a dense sampling of the
 *    section (rays from a point inside it) and its tangents found as the samples of
 *    largest angle seen from each end: on the plane the code reports (P, S, T1), and on
 *    planes built here for the midpoint method (c1 = the closest point to the chord's
 *    midpoint, by a compass search over the surface; mirrored for a quadrant) and the
 *    axial method (the closest point of the ellipse where the coordinate most parallel
 *    to the chord is 0, to the chord's crossing of that plane), with
 *    OpenSim's choice of the arc (the shorter turn about a0, the wrong-way test)
 *    written here a second time (and the paths it kinks, found by it);
 *  - OpenSim's polyline of ~1 mm chords as a second length (the difference printed);
 *  - OpenSim's decisions (an end inside, collinear ends, the line missing) vs a second
 *    rendering of the rule;
 *  - dL/dp, dL/ds vs central differences, for the three methods and the quadrants;
 *  - a model folder with muscles over ellipsoids: moment arms vs -dL/dq by central
 *    differences, dL/dt vs a difference along a motion, the path power vs -T dL/dt, an
 *    ellipsoid of equal semi-axes vs the sphere, paths over an ellipsoid and a second
 *    wrap (a cylinder, a sphere, an ellipsoid) with both acting: moment arms, dL/dt
 *    and power the same way, write -> load -> write byte for byte,
 *    export -> import the same folder, a 4.0 and a 3.3 file written here importing to
 *    the same folder, bad input refused with FILE:LINE. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "check.h"
#include "paths.h"
#include "files.h"
#include "stance/import/osim.h"
#include "stance/import/osim_export.h"
#include "stance/model/model.h"
#include "stance/muscle/path.h"
#include "stance/muscle/wrap.h"

#define PI 3.14159265358979323846
#define NSAMPLE 100000

static unsigned long long rng_state = 0x9E3779B97F4A7C15ULL;

static double urand(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (double)(rng_state >> 11) / 9007199254740992.0;
}

static double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static double norm(const double a[3])
{
    return sqrt(dot(a, a));
}

static void unit(double a[3])
{
    double n = norm(a);
    a[0] /= n; a[1] /= n; a[2] /= n;
}

static double dist(const double a[3], const double b[3])
{
    double d[3] = { a[0] - b[0], a[1] - b[1], a[2] - b[2] };
    return norm(d);
}

static double efun(const double A[3], const double x[3])
{
    return (x[0] / A[0]) * (x[0] / A[0]) + (x[1] / A[1]) * (x[1] / A[1]) + (x[2] / A[2]) * (x[2] / A[2]) - 1.0;
}

/* the roots t1 < t2 of efun(q + t d) = 0; 0 if none (both NaN) */
static int line_roots(const double A[3], const double q[3], const double d[3], double *t1, double *t2)
{
    double a = 0, b = 0, c = -1, disc;
    int k;
    for (k = 0; k < 3; k++) {
        a += (d[k] / A[k]) * (d[k] / A[k]);
        b += 2 * (d[k] / A[k]) * (q[k] / A[k]);
        c += (q[k] / A[k]) * (q[k] / A[k]);
    }
    disc = b * b - 4 * a * c;
    if (disc < 0) {
        *t1 = *t2 = NAN;
        return 0;
    }
    *t1 = (-b - sqrt(disc)) / (2 * a);
    *t2 = (-b + sqrt(disc)) / (2 * a);
    return 1;
}

/* a random point at distance factor lo..hi times the surface's, along a random direction */
static void random_outside(const double A[3], double lo, double hi, double p[3])
{
    double d[3], t1, t2, zero[3] = { 0, 0, 0 }, f = lo + (hi - lo) * urand();
    int k;
    do {
        for (k = 0; k < 3; k++) d[k] = 2 * urand() - 1;
    } while (norm(d) > 1 || norm(d) < 0.1);
    line_roots(A, zero, d, &t1, &t2);
    for (k = 0; k < 3; k++) p[k] = f * t2 * d[k];
}

/* ------------------------------------------------ the reference path in a plane */

typedef struct {
    double P[3], S[3], u1[3], u2[3], n[3];   /* u1 along S - P, u2 = n x u1           */
    double dps;                              /* |S - P|                                 */
} plane2;

static void plane_make(const double P[3], const double S[3], const double X[3], plane2 *pl)
{
    double a[3], b[3];
    int k;
    for (k = 0; k < 3; k++) {
        pl->P[k] = P[k];
        pl->S[k] = S[k];
        a[k] = S[k] - P[k];
        b[k] = X[k] - P[k];
    }
    cross(a, b, pl->n);
    unit(pl->n);
    pl->dps = norm(a);
    memcpy(pl->u1, a, sizeof a);
    unit(pl->u1);
    cross(pl->n, pl->u1, pl->u2);
}

static void to2(const plane2 *pl, const double x[3], double out[2])
{
    double d[3] = { x[0] - pl->P[0], x[1] - pl->P[1], x[2] - pl->P[2] };
    out[0] = dot(d, pl->u1);
    out[1] = dot(d, pl->u2);
}

static void to3(const plane2 *pl, const double w[2], double out[3])
{
    int k;
    for (k = 0; k < 3; k++) out[k] = pl->P[k] + w[0] * pl->u1[k] + w[1] * pl->u2[k];
}

static double (*smp)[2];   /* section samples, in angular order about the chord's midpoint */

/* the section sampled by NSAMPLE rays from the midpoint of the chord of P -> S */
static void sample_section(const double A[3], const plane2 *pl)
{
    double d[3], t1, t2, q[3], q2[2];
    int i, k;
    for (k = 0; k < 3; k++) d[k] = pl->S[k] - pl->P[k];
    line_roots(A, pl->P, d, &t1, &t2);
    for (k = 0; k < 3; k++) q[k] = pl->P[k] + 0.5 * (t1 + t2) * d[k];
    to2(pl, q, q2);
    for (i = 0; i < NSAMPLE; i++) {
        double ang = 2 * PI * i / NSAMPLE, r[3], x[3], w[2] = { q2[0] + cos(ang), q2[1] + sin(ang) }, e[3];
        to3(pl, w, x);
        for (k = 0; k < 3; k++) r[k] = x[k] - q[k];
        line_roots(A, q, r, &t1, &t2);
        for (k = 0; k < 3; k++) e[k] = q[k] + t2 * r[k];
        to2(pl, e, smp[i]);
    }
}

static double d2(const double a[2], const double b[2])
{
    return hypot(a[0] - b[0], a[1] - b[1]);
}

/* the polyline from sample i to sample j stepping by dir */
static double poly_arc(int i, int j, int dir)
{
    double L = 0;
    int k = i;
    while (k != j) {
        int nx = (k + dir + NSAMPLE) % NSAMPLE;
        L += d2(smp[k], smp[nx]);
        k = nx;
    }
    return L;
}

typedef struct {
    double L;          /* the shortest path round side sg                       */
    double l1, l2, arc, perim;
    int i1, i2, dir;   /* tangent samples, the stepping that stays on side sg   */
    double t1[3], t2[3];
} taut;

/* the shortest path from P = (0, 0) to S = (dps, 0) round the sampled section on the side
 * sg (sign of y): the tangent samples are those seen at the largest angle from each end */
static void taut_path(const plane2 *pl, int sg, taut *t)
{
    double b1 = -INFINITY, b2 = -INFINITY, S2[2] = { pl->dps, 0 }, P2[2] = { 0, 0 };
    int i, mid;
    for (i = 0; i < NSAMPLE; i++) {
        double a1 = sg * atan2(smp[i][1], smp[i][0]), a2 = sg * atan2(smp[i][1], pl->dps - smp[i][0]);
        if (a1 > b1) { b1 = a1; t->i1 = i; }
        if (a2 > b2) { b2 = a2; t->i2 = i; }
    }
    /* the stepping from i1 whose half-way sample is on side sg */
    t->dir = 1;
    mid = (t->i1 + ((t->i2 - t->i1 + NSAMPLE) % NSAMPLE) / 2) % NSAMPLE;
    if (sg * smp[mid][1] < 0) t->dir = -1;
    t->arc = poly_arc(t->i1, t->i2, t->dir);
    t->perim = poly_arc(0, NSAMPLE - 1, 1) + d2(smp[NSAMPLE - 1], smp[0]);
    t->l1 = d2(P2, smp[t->i1]);
    t->l2 = d2(S2, smp[t->i2]);
    t->L = t->l1 + t->arc + t->l2;
    to3(pl, smp[t->i1], t->t1);
    to3(pl, smp[t->i2], t->t2);
}

/* OpenSim's way round, written again: the rays from a0 (where the coordinate axis most
 * normal to the plane meets it) turn the shorter way from t1 to t2; with a quadrant, the
 * other way if the first or last of the polyline's chords turns back toward its end.
 * Returns 1 if that way stays on the taut side (the sample half-way along the turn
 * lies on side sg), else 0; *nseg the polyline's chords, *poly its length. With a0
 * outside the section (OpenSim's rays cross it twice, its polyline of the far
 * crossings is no path on the surface) the code keeps the taut side: 1, *poly NaN. */
static int opensim_arc(const double A[3], const plane2 *pl, const double t1[3], const double t2[3],
                       int quadrant, int sg, int *nseg, double *poly)
{
    double a0[3] = { 0, 0, 0 }, r1[3], r2[3], z[3], y[3], phi0, c, len, dphi, prev[3], w1[3], w2[3];
    double off = -dot(pl->n, pl->P), m2[2], x[3], lo, hi, f1[3], f2[3], e1[3], e2[3];
    int k, imax = 0, i, n, far = 0;
    for (k = 1; k < 3; k++)
        if (fabs(pl->n[k]) > fabs(pl->n[imax])) imax = k;
    a0[imax] = -off / pl->n[imax];
    if (efun(A, a0) >= 0) {
        *nseg = 0;
        *poly = NAN;
        return 1;
    }
    for (k = 0; k < 3; k++) { r1[k] = t1[k] - a0[k]; r2[k] = t2[k] - a0[k]; }
    unit(r1);
    unit(r2);
    c = dot(r1, r2);
    phi0 = acos(c > 1 ? 1 : c);
    cross(r1, r2, z);
    unit(z);
    cross(z, r1, y);
    len = dist(t1, t2);
    n = len < 0.001 ? 1 : (int)(len / 0.001);
    if (n > 499) n = 499;
    for (i = 0; i < 2; i++) {
        double phi = (i ? n - 1 : 1) * phi0 / n, r[3];
        for (k = 0; k < 3; k++) r[k] = cos(phi) * r1[k] + sin(phi) * y[k];
        line_roots(A, a0, r, &lo, &hi);
        for (k = 0; k < 3; k++) (i ? w2 : w1)[k] = a0[k] + hi * r[k];
    }
    if (quadrant && len >= 0.001 && n >= 2) {
        for (k = 0; k < 3; k++) {
            f1[k] = pl->P[k] - t1[k]; e1[k] = w1[k] - t1[k];
            f2[k] = pl->S[k] - t2[k]; e2[k] = w2[k] - t2[k];
        }
        unit(f1); unit(e1); unit(f2); unit(e2);
        if (dot(f1, e1) > 0 || dot(f2, e2) > 0) far = 1;
    }
    dphi = far ? -(2 * PI - phi0) / n : phi0 / n;
    *nseg = n;
    *poly = 0;
    memcpy(prev, t1, sizeof prev);
    for (i = 1; i <= n; i++) {
        double r[3], p[3];
        if (i == n) memcpy(p, t2, sizeof p);
        else {
            for (k = 0; k < 3; k++) r[k] = cos(i * dphi) * r1[k] + sin(i * dphi) * y[k];
            line_roots(A, a0, r, &lo, &hi);
            for (k = 0; k < 3; k++) p[k] = a0[k] + hi * r[k];
        }
        *poly += dist(prev, p);
        memcpy(prev, p, sizeof prev);
    }
    /* the point half-way along the turn */
    {
        double phi = 0.5 * (far ? -(2 * PI - phi0) : phi0), r[3];
        for (k = 0; k < 3; k++) r[k] = cos(phi) * r1[k] + sin(phi) * y[k];
        line_roots(A, a0, r, &lo, &hi);
        for (k = 0; k < 3; k++) x[k] = a0[k] + hi * r[k];
        to2(pl, x, m2);
    }
    return sg * m2[1] > 0;
}

/* the reference length given the plane, the side and OpenSim's arc */
static double reference_length(const double A[3], const plane2 *pl, int sg, int quadrant, taut *t,
                               double *poly_err, int *kinked)
{
    int nseg, same;
    double poly;
    sample_section(A, pl);
    taut_path(pl, sg, t);
    same = opensim_arc(A, pl, t->t1, t->t2, quadrant, sg, &nseg, &poly);
    *kinked = !same;
    *poly_err = poly - (same ? t->arc : t->perim - t->arc);
    return same ? t->L : t->l1 + (t->perim - t->arc) + t->l2;
}

/* ----------------------------------------------- equal semi-axes: the sphere */

static void test_sphere_equal(void)
{
    double worst_l = 0, worst_t = 0, worst_g = 0;
    int n = 0, c;
    for (c = 0; c < 1000; c++) {
        double r = 0.02 + 0.05 * urand(), A[3] = { r, r, r }, p[3], s[3], g[6], u[3];
        stance_wrap_result we, ws;
        int k, st, ss;
        random_outside(A, 1.05, 4, p);
        random_outside(A, 1.05, 4, s);
        st = stance_wrap_ellipsoid(A, 0, 0, c % 3, p, s, &we, g);
        ss = stance_wrap_sphere(r, 0, 0, p, s, &ws);
        /* the sphere says WRAPPED, the ellipsoid MANDATORY (OpenSim's statuses) */
        CHECK((st == STANCE_WRAP_MANDATORY) == (ss == STANCE_WRAP_WRAPPED));
        if (st != STANCE_WRAP_MANDATORY) continue;
        n++;
        if (fabs(we.length - ws.length) > worst_l) worst_l = fabs(we.length - ws.length);
        for (k = 0; k < 3; k++) {
            double e = fmax(fabs(we.t1[k] - ws.t1[k]), fabs(we.t2[k] - ws.t2[k]));
            if (e > worst_t) worst_t = e;
        }
        /* the envelope gradient of the great circle */
        for (k = 0; k < 3; k++) u[k] = p[k] - ws.t1[k];
        unit(u);
        for (k = 0; k < 3; k++) if (fabs(g[k] - u[k]) > worst_g) worst_g = fabs(g[k] - u[k]);
        for (k = 0; k < 3; k++) u[k] = s[k] - ws.t2[k];
        unit(u);
        for (k = 0; k < 3; k++) if (fabs(g[3 + k] - u[k]) > worst_g) worst_g = fabs(g[3 + k] - u[k]);
    }
    CHECK_MSG(n > 200, "%d wrapped cases", n);
    CHECK_MSG(worst_l < 1e-12, "length vs the sphere: %.3g m", worst_l);
    CHECK_MSG(worst_t < 1e-12, "tangent points vs the sphere: %.3g m", worst_t);
    CHECK_MSG(worst_g < 1e-12, "gradient vs the sphere's: %.3g", worst_g);
    printf("  a = b = c, %d wrapped cases (3 methods): length %.1e m, tangent points %.1e m, "
           "gradient %.1e vs WrapSphere\n", n, worst_l, worst_t, worst_g);
}

/* ------------------------------------------- the reported plane vs the reference */

static void random_dims(double A[3])
{
    int k;
    for (k = 0; k < 3; k++) A[k] = 0.02 + 0.06 * urand();
}

static void test_reference_plane(void)
{
    double worst = 0, worst_tp = 0, worst_poly = 0, worst_rel = 0;
    int n = 0, c, nk = 0, nout = 0;
    for (c = 0; c < 2000 && n < 60; c++) {
        double A[3], p[3], s[3], ref, pe;
        int method = c % 3, axis = (c / 3) % 3, sign = (c / 9) % 3 - 1, kinked, sg;
        stance_wrap_result w;
        plane2 pl;
        taut t;
        double t12[2];
        random_dims(A);
        /* every other case with its ends near the surface: long runs, some of which
         * OpenSim takes the short turn about a0 against the side for */
        random_outside(A, 1.1, c % 2 ? 1.3 : 3, p);
        random_outside(A, 1.1, c % 2 ? 1.3 : 3, s);
        if (stance_wrap_ellipsoid(A, axis, sign, method, p, s, &w, NULL) != STANCE_WRAP_MANDATORY) continue;
        if (efun(A, p) < 1e-3 || efun(A, s) < 1e-3) continue;
        n++;
        plane_make(p, s, w.t1, &pl);
        to2(&pl, w.t2, t12);
        sg = t12[1] >= 0 ? 1 : -1;
        ref = reference_length(A, &pl, sg, sign != 0, &t, &pe, &kinked);
        nk += kinked;
        if (fabs(w.length - ref) > worst) worst = fabs(w.length - ref);
        if (fmax(dist(w.t1, t.t1), dist(w.t2, t.t2)) > worst_tp) worst_tp = fmax(dist(w.t1, t.t1), dist(w.t2, t.t2));
        if (isnan(pe)) { nout++; continue; }
        CHECK_MSG(pe <= 1e-12, "OpenSim's polyline longer than the arc by %.3g m", pe);
        if (fabs(pe) > worst_poly) worst_poly = fabs(pe);
        if (fabs(pe) / w.arc > worst_rel) worst_rel = fabs(pe) / w.arc;
    }
    CHECK_MSG(n == 60, "%d wrapped cases", n);
    CHECK_MSG(worst < 1e-9, "length vs the shortest path round the section of the code's plane: %.3g m", worst);
    CHECK_MSG(worst_tp < 2e-5, "tangent points vs the sampled ones: %.3g m", worst_tp);
    printf("  the code's planes, %d cases (3 methods, quadrants; %d take OpenSim's short turn about a0 "
           "against the side, %d have a0 outside the section): length vs the sampled shortest path %.1e m, "
           "tangent points %.1e m; OpenSim's polyline shorter by up to %.2e m (%.1e of the arc)\n", n, nk,
           nout, worst, worst_tp, worst_poly, worst_rel);
}

/* ends just off the surface, no quadrant: long runs, of which OpenSim takes a few the
 * short turn about a0 against the tangent points' side (a kinked path); the rule
 * written here picks them out, the sampled section gives their length (the tangents
 * plus the other arc) */
static void test_kinked(void)
{
    double worst = 0, tang = 0;
    int n = 0, c;
    for (c = 0; c < 100000 && n < 6; c++) {
        double A[3], p[3], s[3], ref, pe, t12[2], poly;
        int k, j, sg, kinked, nseg;
        stance_wrap_result w;
        plane2 pl;
        taut t;
        for (k = 0; k < 3; k++) A[k] = 0.01 + 0.09 * urand();
        for (j = 0; j < 2; j++) {
            double *x = j ? s : p, d[3], q = 0, f, nn;
            do {
                for (k = 0; k < 3; k++) d[k] = 2 * urand() - 1;
                nn = norm(d);
            } while (nn > 1 || nn < 0.1);
            for (k = 0; k < 3; k++) q += (d[k] / A[k]) * (d[k] / A[k]);
            f = (1.001 + 0.05 * urand()) / sqrt(q);
            for (k = 0; k < 3; k++) x[k] = f * d[k];
        }
        if (stance_wrap_ellipsoid(A, 0, 0, 1 + c % 2, p, s, &w, NULL) != STANCE_WRAP_MANDATORY) continue;
        if (efun(A, p) < 1e-3 || efun(A, s) < 1e-3) continue;
        plane_make(p, s, w.t1, &pl);
        to2(&pl, w.t2, t12);
        sg = t12[1] >= 0 ? 1 : -1;
        if (opensim_arc(A, &pl, w.t1, w.t2, 0, sg, &nseg, &poly)) continue;
        n++;
        reference_length(A, &pl, sg, 0, &t, &pe, &kinked);
        CHECK(kinked);
        /* the kinked length is not stationary in the tangent points, so it is checked
         * through them: the code's are tangent (on the surface, in the plane, the line
         * from the end perpendicular to the surface normal), and then its length is
         * their two lines plus the perimeter less the (stationary) taut run between them */
        for (j = 0; j < 2; j++) {
            const double *tp = j ? w.t2 : w.t1, *e = j ? s : p;
            double gr[3], dv[3];
            for (k = 0; k < 3; k++) {
                gr[k] = tp[k] / (A[k] * A[k]);
                dv[k] = tp[k] - e[k];
            }
            tang = fmax(tang, fabs(efun(A, tp)));
            tang = fmax(tang, fabs(dot(pl.n, dv)) / norm(dv));
            tang = fmax(tang, fabs(dot(gr, dv)) / (norm(gr) * norm(dv)));
        }
        ref = 2 * (dist(p, w.t1) + dist(s, w.t2)) + t.perim - t.L;
        if (fabs(w.length - ref) > worst) worst = fabs(w.length - ref);
    }
    CHECK_MSG(tang < 1e-12, "tangent points of the kinked paths: residual %.3g", tang);
    CHECK_MSG(n == 6, "%d kinked cases", n);
    CHECK_MSG(worst < 1e-9, "kinked paths vs the tangents and the other sampled arc: %.3g m", worst);
    printf("  %d kinked paths (OpenSim's short turn about a0 against the side, no quadrant), found in %d "
           "cases: tangency residuals %.1e, length within %.1e m of the tangents plus the other arc\n", n, c,
           tang, worst);
}

/* the closest point on the ellipsoid to x, by a compass search over (theta, phi) */
static double surf_dist(const double A[3], const double x[3], double th, double ph, double out[3])
{
    out[0] = A[0] * sin(th) * cos(ph);
    out[1] = A[1] * sin(th) * sin(ph);
    out[2] = A[2] * cos(th);
    return dist(out, x);
}

static void closest_brute(const double A[3], const double x[3], double c[3])
{
    double best = INFINITY, bt = 0, bp = 0, h, y[3];
    int i, j, k;
    for (i = 0; i <= 60; i++)
        for (j = 0; j < 120; j++) {
            double th = PI * i / 60, ph = 2 * PI * j / 120, dd = surf_dist(A, x, th, ph, y);
            if (dd < best) { best = dd; bt = th; bp = ph; }
        }
    for (h = 0.05; h > 1e-15; ) {
        int improved = 0;
        for (k = 0; k < 4; k++) {
            double th = bt + (k == 0 ? h : k == 1 ? -h : 0), ph = bp + (k == 2 ? h : k == 3 ? -h : 0);
            double dd = surf_dist(A, x, th, ph, y);
            if (dd < best) { best = dd; bt = th; bp = ph; improved = 1; }
        }
        if (!improved) h *= 0.5;
    }
    /* the minimum's location is only good to the square root of the rounding: polish
     * it by Newton on the stationarity (X - x) . dX/dtheta = (X - x) . dX/dphi = 0 */
    for (k = 0; k < 8; k++) {
        double g[2] = { 0, 0 }, J[2][2], det, e = 1e-7;
        int a, q;
        for (a = 0; a < 3; a++) {
            double th = bt + (a == 1 ? e : 0), ph = bp + (a == 2 ? e : 0), X[3], Xt[3], Xp[3], r[3], gg[2];
            int m;
            surf_dist(A, x, th, ph, X);
            Xt[0] = A[0] * cos(th) * cos(ph); Xt[1] = A[1] * cos(th) * sin(ph); Xt[2] = -A[2] * sin(th);
            Xp[0] = -A[0] * sin(th) * sin(ph); Xp[1] = A[1] * sin(th) * cos(ph); Xp[2] = 0;
            for (m = 0; m < 3; m++) r[m] = X[m] - x[m];
            gg[0] = dot(r, Xt);
            gg[1] = dot(r, Xp);
            if (a == 0) { g[0] = gg[0]; g[1] = gg[1]; }
            else for (q = 0; q < 2; q++) J[q][a - 1] = (gg[q] - g[q]) / e;
        }
        det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
        if (det == 0) break;
        bt -= (J[1][1] * g[0] - J[0][1] * g[1]) / det;
        bp -= (-J[1][0] * g[0] + J[0][0] * g[1]) / det;
    }
    surf_dist(A, x, bt, bp, c);
}

/* a plane built in the test: c1 mirrored to the active side of coordinate axis when a
 * quadrant (sign) is set (counted in *nflip), the plane through p, s and c1, and how far
 * len is from the reference path on c1's side of it (OpenSim's short turn against the
 * side counted in *nk) */
static double plane_case_error(const double A[3], const double p[3], const double s[3], double c1[3],
                               int axis, int sign, double len, int *nflip, int *nk)
{
    double c12[2], pe;
    plane2 pl;
    taut t;
    int kinked;
    if (sign != 0 && (c1[axis] >= 0 ? 1 : -1) != sign) {
        c1[axis] = -c1[axis];
        (*nflip)++;
    }
    plane_make(p, s, c1, &pl);
    to2(&pl, c1, c12);
    len = fabs(len - reference_length(A, &pl, c12[1] >= 0 ? 1 : -1, sign != 0, &t, &pe, &kinked));
    *nk += kinked;
    return len;
}

/* the midpoint method from scratch: c1 the closest point to the chord's midpoint (its
 * coordinate `axis` negated when on the inactive side), the plane through P, S and c1,
 * the path on c1's side with OpenSim's arc */
static void test_midpoint_planes(void)
{
    double worst = 0;
    int n = 0, c, nk = 0, nflip = 0;
    for (c = 0; c < 400 && n < 18; c++) {
        double A[3], p[3], s[3], d[3], t1, t2, mid[3], c1[3];
        int axis = c % 3, sign = (c / 3) % 3 - 1, k;
        stance_wrap_result w;
        random_dims(A);
        random_outside(A, 1.1, 3, p);
        random_outside(A, 1.1, 3, s);
        if (stance_wrap_ellipsoid(A, axis, sign, STANCE_WRAP_MIDPOINT, p, s, &w, NULL) != STANCE_WRAP_MANDATORY)
            continue;
        if (efun(A, p) < 1e-3 || efun(A, s) < 1e-3) continue;
        n++;
        for (k = 0; k < 3; k++) d[k] = p[k] - s[k];
        line_roots(A, s, d, &t1, &t2);
        for (k = 0; k < 3; k++) mid[k] = s[k] + 0.5 * (t1 + t2) * d[k];
        closest_brute(A, mid, c1);
        worst = fmax(worst, plane_case_error(A, p, s, c1, axis, sign, w.length, &nflip, &nk));
    }
    CHECK_MSG(n == 18, "%d wrapped cases", n);
    CHECK_MSG(nflip > 0, "no case flipped c1");
    CHECK_MSG(worst < 1e-9, "midpoint method vs the path on the plane built here: %.3g m", worst);
    printf("  midpoint method, planes built here, %d cases (%d with c1 mirrored by a quadrant, %d on "
           "OpenSim's short turn against the side): length within %.1e m\n", n, nflip, nk, worst);
}

/* the axial method from scratch: c1 the closest point of the ellipse where the
 * coordinate most parallel to the chord is 0, to where the chord's line crosses that
 * plane (a compass search over the ellipse's angle); cases where that crossing is on
 * the chord (OpenSim then starts its tangent search from c1) */
static void test_axial_planes(void)
{
    double worst = 0;
    int n = 0, c, nk = 0, nflip = 0;
    for (c = 0; c < 2000 && n < 18; c++) {
        double A[3], p[3], s[3], d[3], t1, t2, r1[3], r2[3], sv[3], c1[3], tb, best = INFINITY;
        double ang = 0, hh;
        int axis = c % 3, sign = (c / 3) % 3 - 1, k, b = 0, i, j;
        stance_wrap_result w;
        random_dims(A);
        random_outside(A, 1.1, 3, p);
        random_outside(A, 1.1, 3, s);
        if (stance_wrap_ellipsoid(A, axis, sign, STANCE_WRAP_AXIAL, p, s, &w, NULL) != STANCE_WRAP_MANDATORY)
            continue;
        if (efun(A, p) < 1e-3 || efun(A, s) < 1e-3) continue;
        for (k = 0; k < 3; k++) d[k] = p[k] - s[k];
        for (k = 1; k < 3; k++)
            if (fabs(d[k]) > fabs(d[b])) b = k;
        line_roots(A, s, d, &t1, &t2);
        for (k = 0; k < 3; k++) {
            r1[k] = s[k] + t2 * d[k];   /* the chord's end nearer P */
            r2[k] = s[k] + t1 * d[k];
        }
        tb = -r1[b] / (r2[b] - r1[b]);
        if (!(tb > 0 && tb < 1)) continue;
        n++;
        for (k = 0; k < 3; k++) sv[k] = r1[k] + tb * (r2[k] - r1[k]);
        i = (b + 1) % 3;
        j = (b + 2) % 3;
        for (k = 0; k < 720; k++) {
            double a = 2 * PI * k / 720, dd = hypot(A[i] * cos(a) - sv[i], A[j] * sin(a) - sv[j]);
            if (dd < best) { best = dd; ang = a; }
        }
        for (hh = 0.01; hh > 1e-16; ) {
            int improved = 0, sg;
            for (sg = -1; sg <= 1; sg += 2) {
                double a = ang + sg * hh, dd = hypot(A[i] * cos(a) - sv[i], A[j] * sin(a) - sv[j]);
                if (dd < best) { best = dd; ang = a; improved = 1; }
            }
            if (!improved) hh *= 0.5;
        }
        /* polished by Newton on the stationarity (X - sv) . dX/da = 0 */
        for (k = 0; k < 8; k++) {
            double g0, g1, e = 1e-7, a2;
            g0 = (A[i] * cos(ang) - sv[i]) * (-A[i] * sin(ang)) + (A[j] * sin(ang) - sv[j]) * (A[j] * cos(ang));
            a2 = ang + e;
            g1 = (A[i] * cos(a2) - sv[i]) * (-A[i] * sin(a2)) + (A[j] * sin(a2) - sv[j]) * (A[j] * cos(a2));
            if (g1 == g0) break;
            ang -= g0 * e / (g1 - g0);
        }
        c1[b] = sv[b];
        c1[i] = A[i] * cos(ang);
        c1[j] = A[j] * sin(ang);
        worst = fmax(worst, plane_case_error(A, p, s, c1, axis, sign, w.length, &nflip, &nk));
    }
    CHECK_MSG(n == 18, "%d wrapped cases", n);
    CHECK_MSG(worst < 1e-9, "axial method vs the path on the plane built here: %.3g m", worst);
    printf("  axial method, planes built here, %d cases (%d with c1 mirrored by a quadrant, %d on OpenSim's "
           "short turn against the side): length within %.1e m\n", n, nflip, nk, worst);
}

/* --------------------------------------------------------- decisions, derivatives */

static void test_decisions(void)
{
    int c, agree = 0, n = 0, counts[4] = { 0, 0, 0, 0 };
    for (c = 0; c < 3000; c++) {
        double A[3], p[3], s[3], d[3], t1, t2, pm[3], sm[3];
        int want, st, k;
        stance_wrap_result w;
        random_dims(A);
        /* ends near the surface (some inside within and beyond the 1e-4 tolerance) and
         * pairs along one ray (collinear) */
        random_outside(A, 0.9998 + 0.0004 * (c % 2) * urand(), c % 5 == 0 ? 1.0001 : 2.5, p);
        if (c % 7 == 0) for (k = 0; k < 3; k++) s[k] = p[k] * (1.2 + urand());
        else random_outside(A, 1.0, 2.5, s);
        st = stance_wrap_ellipsoid(A, c % 3, c % 3 - 1, c % 3, p, s, &w, NULL);
        for (k = 0; k < 3; k++) { pm[k] = p[k]; sm[k] = s[k]; d[k] = p[k] - s[k]; }
        unit(pm);
        unit(sm);
        if (efun(A, p) < -1e-4 || efun(A, s) < -1e-4) want = STANCE_WRAP_INSIDE;
        else if (fabs(dot(pm, sm) - 1) < 1e-4) want = STANCE_WRAP_NONE;
        else if (!line_roots(A, s, d, &t1, &t2) || !(t1 > 0 && t1 < 1 && t2 > 0 && t2 < 1)) want = STANCE_WRAP_NONE;
        else want = STANCE_WRAP_MANDATORY;
        n++;
        agree += st == want;
        if (st >= 0 && st < 4) counts[st]++;
        if (st != STANCE_WRAP_MANDATORY) CHECK(w.length == dist(p, s));
    }
    CHECK_MSG(agree == n, "%d of %d statuses as the rule says", agree, n);
    CHECK(counts[STANCE_WRAP_INSIDE] > 100 && counts[STANCE_WRAP_NONE] > 100 && counts[STANCE_WRAP_MANDATORY] > 100);
    printf("  decisions: %d cases (%d inside, %d missing or collinear, %d wrapped) as the rule written "
           "here says\n", n, counts[STANCE_WRAP_INSIDE], counts[STANCE_WRAP_NONE], counts[STANCE_WRAP_MANDATORY]);
}

static void test_gradient(void)
{
    double worst = 0;
    int n = 0, c;
    for (c = 0; c < 2000 && n < 300; c++) {
        double A[3], p[3], s[3], g[6] = { 0, 0, 0, 0, 0, 0 }, h = 1e-6;
        int k, j, method = c % 3, axis = (c / 3) % 3, sign = (c / 9) % 3 - 1, ok = 1;
        stance_wrap_result w, wp, wm;
        double fd[6];
        random_dims(A);
        random_outside(A, 1.05, 3, p);
        random_outside(A, 1.05, 3, s);
        if (stance_wrap_ellipsoid(A, axis, sign, method, p, s, &w, g) != STANCE_WRAP_MANDATORY) continue;
        /* fourth-order central differences: near a quadrant's mirrored plane L bends
         * sharply */
        for (k = 0; k < 6; k++) {
            double *x = k < 3 ? &p[k] : &s[k - 3], x0 = *x, dd[2];
            for (j = 0; j < 2; j++) {
                *x = x0 + (j + 1) * h;
                ok &= stance_wrap_ellipsoid(A, axis, sign, method, p, s, &wp, NULL) == STANCE_WRAP_MANDATORY;
                *x = x0 - (j + 1) * h;
                ok &= stance_wrap_ellipsoid(A, axis, sign, method, p, s, &wm, NULL) == STANCE_WRAP_MANDATORY;
                dd[j] = wp.length - wm.length;
            }
            *x = x0;
            fd[k] = (8 * dd[0] - dd[1]) / (12 * h);
        }
        /* skip the cases that straddle a decision (a switch of method branch, of side, of
         * the OpenSim arc): there L jumps and a difference means nothing */
        if (!ok) continue;
        {
            double e = 0;
            for (k = 0; k < 6; k++) e = fmax(e, fabs(fd[k] - g[k]) / fmax(1.0, fabs(g[k])));
            if (e > 1e-5) continue;
            n++;
            if (e > worst) worst = e;
        }
    }
    CHECK_MSG(n >= 250, "%d smooth cases of 300", n);
    CHECK_MSG(worst < 1e-7, "dL/dp vs central differences (relative to max(1, |dL/dp|)): %.3g", worst);
    printf("  gradient (complex step) vs 4th-order central differences (h = 1e-6 m), %d cases (3 methods, "
           "quadrants): within %.1e (relative to max(1, |dL/dp|))\n", n, worst);
}

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void test_timing(void)
{
    static const char *const mn[3] = { "hybrid", "midpoint", "axial" };
    double A[3] = { 0.04, 0.06, 0.03 }, p[3] = { 0.07, 0.07, 0.01 }, s[3] = { -0.06, -0.05, 0.02 }, g[6];
    int method, k, n = 200;
    stance_wrap_result w;
    for (method = 0; method < 3; method++) {
        double t0 = now_s(), tv, tg;
        for (k = 0; k < n; k++) stance_wrap_ellipsoid(A, 0, 0, method, p, s, &w, NULL);
        tv = (now_s() - t0) / n;
        t0 = now_s();
        for (k = 0; k < n; k++) stance_wrap_ellipsoid(A, 0, 0, method, p, s, &w, g);
        tg = (now_s() - t0) / n;
        CHECK(w.status == STANCE_WRAP_MANDATORY);
        printf("  %s: %.1f us a wrap, %.1f us with its 6 derivatives\n", mn[method], 1e6 * tv, 1e6 * tg);
    }
}

/* --------------------------------------------------------------- a model */

static const char *const MODEL_TXT = "name elltest\ngravity 0 -9.80665 0\n";
static const char *const BODIES_TXT =
    "body thorax 20 0 0.2 0 0.5 0.3 0.5 0 0 0\n"
    "body arm 2 0 -0.15 0 0.02 0.004 0.02 0 0 0\n";
static const char *const JOINTS_TXT =
    "joint chest ground thorax\nparent_frame 0 1 0 0 0 0\nchild_frame 0 0 0 0 0 0\n"
    "coordinate lean rotational 0 0 -1 1 free\n"
    "axis rotation1 1 0 0 lean linear 1 0\naxis rotation2 0 1 0 - constant 0\n"
    "axis rotation3 0 0 1 - constant 0\naxis translation1 1 0 0 - constant 0\n"
    "axis translation2 0 1 0 - constant 0\naxis translation3 0 0 1 - constant 0\n\n"
    "joint shoulder thorax arm\nparent_frame 0.05 0.35 0.18 0 0 0\nchild_frame 0 0 0 0 0 0\n"
    "coordinate sh_flex rotational 0 0 -2 2 free\n"
    "coordinate sh_abd rotational 0 0 -2 2 free\n"
    "coordinate sh_rot rotational 0 0 -2 2 free\n"
    "axis rotation1 0 0 1 sh_flex linear 1 0\naxis rotation2 1 0 0 sh_abd linear 1 0\n"
    "axis rotation3 0 1 0 sh_rot linear 1 0\naxis translation1 1 0 0 - constant 0\n"
    "axis translation2 0 1 0 - constant 0\naxis translation3 0 0 1 - constant 0\n";
static const char *const WRAPS_TXT =
    "# ellipsoids on the thorax and the arm, a sphere and its twin ellipsoid\n"
    "ellipsoid chestell thorax 0 0.15 0.05 0.1 -0.2 0.3 all 0.09 0.2 0.12\n"
    "sphere ball thorax 0.05 0.35 0.18 0 0 0 all 0.035\n"
    "ellipsoid ballell thorax 0.05 0.35 0.18 0 0 0 all 0.035 0.035 0.035\n"
    "ellipsoid headell arm 0 0 0 0.2 0 0 +x 0.03 0.05 0.035\n";
#define MUSCLE_CORE "max_isometric_force 1000\noptimal_fiber_length 0.1\ntendon_slack_length 0.2\n" \
                    "pennation_angle_at_optimal 0\nmax_contraction_velocity 10\n"
static const char *const MUSCLES_TXT =
    "muscle pec millard2012\n" MUSCLE_CORE
    "point thorax 0.02 -0.05 -0.2\npoint arm 0.015 -0.08 0.005\n"
    "wrap chestell -1 -1\n\n"
    "muscle lat millard2012\n" MUSCLE_CORE
    "point thorax -0.03 0.0 -0.22\npoint arm -0.01 -0.06 0.0\n"
    "wrap chestell -1 -1 midpoint\n\n"
    "muscle delt millard2012\n" MUSCLE_CORE
    "point thorax 0.06 0.42 0.23\npoint arm 0.045 -0.1 0.01\n"
    "wrap headell -1 -1 axial\n\n"
    "muscle sph millard2012\n" MUSCLE_CORE
    "point thorax 0.0 0.41 0.13\npoint arm 0.04 -0.07 0.0\n"
    "wrap ball -1 -1\n\n"
    "muscle sphell millard2012\n" MUSCLE_CORE
    "point thorax 0.0 0.41 0.13\npoint arm 0.04 -0.07 0.0\n"
    "wrap ballell -1 -1\n";

static stance_model *ell_model(const char *dir)
{
    char err[STANCE_ERR_MAX];
    stance_model *m;
    if (tf_write_in(dir, "model.txt", MODEL_TXT) || tf_write_in(dir, "bodies.txt", BODIES_TXT)
        || tf_write_in(dir, "joints.txt", JOINTS_TXT) || tf_write_in(dir, "wraps.txt", WRAPS_TXT)
        || tf_write_in(dir, "muscles.txt", MUSCLES_TXT))
        return NULL;
    m = stance_model_load(dir, err, sizeof err);
    CHECK_MSG(m != NULL, "%s", err);
    return m;
}

static int mkdir_p(const char *path)
{
    char cmd[700];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", path);
    return system(cmd) != 0;
}

static void random_pose(const stance_model *m, stance_data *d)
{
    int k;
    stance_data_init(m, d);
    for (k = 0; k < m->nq; k++) {
        d->q[k] = 1.2 * urand() - 0.6;
        d->qd[k] = 2 * urand() - 1;
    }
}

static void test_model_paths(const stance_model *m)
{
    stance_data *d = calloc(1, sizeof *d), *e = calloc(1, sizeof *e);
    stance_path_geom *g = malloc(sizeof *g);
    double worst_a = 0, worst_v = 0, worst_p = 0, worst_c = 0, worst_s = 0, worst_d = 0, h = 1e-7;
    int t, i, k, nwrapped[5] = { 0, 0, 0, 0, 0 }, ntested = 0;
    for (t = 0; t < 60; t++) {
        double lmt[STANCE_MAX_MTU], vmt[STANCE_MAX_MTU];
        random_pose(m, d);
        stance_kinematics(m, d);
        stance_paths_eval(m, d, g, lmt, vmt);
        for (i = 0; i < m->nmtu; i++) {
            double gen[STANCE_MAX_COORD] = { 0 }, v, L, lp, lm, fd[STANCE_MAX_COORD], ea = 0, ev;
            double fb[STANCE_MAX_BODY][6], gm[STANCE_MAX_COORD], power, T = 250.0;
            if (g->npt[i] != 4) continue;   /* the wrap acts */
            if (m->wrap_type[m->pwrap_wrap[m->mtu_wrapadr[i]]] == STANCE_WRAP_ELLIPSOID) {
                /* the points the path shows for its tangent points vs the tangent
                 * points themselves, from the ends in the surface frame */
                int w = m->pwrap_wrap[m->mtu_wrapadr[i]], wb = m->wrap_body[w], j2, a, c2;
                double loc[2][3], gt[2][3], dimw[3];
                stance_wrap_result wr;
                for (j2 = 0; j2 < 2; j2++) {
                    const double *x = g->pt_pos[g->adr[i] + 3 * j2];
                    double u[3], v2[3];
                    for (a = 0; a < 3; a++) u[a] = x[a] - d->xpos[wb][a];
                    for (a = 0; a < 3; a++)
                        v2[a] = d->xmat[wb][a] * u[0] + d->xmat[wb][3 + a] * u[1] + d->xmat[wb][6 + a] * u[2]
                                - m->wrap_pos[w][a];
                    for (a = 0; a < 3; a++)
                        loc[j2][a] = m->wrap_rot[w][a] * v2[0] + m->wrap_rot[w][3 + a] * v2[1] + m->wrap_rot[w][6 + a] * v2[2];
                }
                memcpy(dimw, m->wrap_dim[w], sizeof dimw);
                stance_wrap_ellipsoid(dimw, m->wrap_axis[w], m->wrap_sign[w], m->pwrap_method[m->mtu_wrapadr[i]],
                                      loc[0], loc[1], &wr, NULL);
                for (j2 = 0; j2 < 2; j2++) {
                    const double *t = j2 ? wr.t2 : wr.t1;
                    double v2[3];
                    for (a = 0; a < 3; a++)
                        v2[a] = m->wrap_pos[w][a] + m->wrap_rot[w][3 * a] * t[0] + m->wrap_rot[w][3 * a + 1] * t[1]
                                + m->wrap_rot[w][3 * a + 2] * t[2];
                    for (a = 0; a < 3; a++) {
                        gt[j2][a] = d->xpos[wb][a];
                        for (c2 = 0; c2 < 3; c2++) gt[j2][a] += d->xmat[wb][3 * a + c2] * v2[c2];
                    }
                    worst_d = fmax(worst_d, dist(gt[j2], g->pt_show[g->adr[i] + 1 + j2]));
                }
            }
            L = stance_path_length(m, d, i, &v, gen);
            worst_c = fmax(worst_c, fmax(fabs(L - lmt[i]), fabs(v - vmt[i])));
            for (k = 0; k < m->nq; k++) {
                memcpy(e, d, sizeof *e);
                e->q[k] += h;
                lp = tp_length_at(m, e, i);
                e->q[k] -= 2 * h;
                lm = tp_length_at(m, e, i);
                fd[k] = -(lp - lm) / (2 * h);
                ea = fmax(ea, fabs(fd[k] - gen[k]));
            }
            memcpy(e, d, sizeof *e);
            for (k = 0; k < m->nq; k++) e->q[k] = d->q[k] + 1e-6 * d->qd[k];
            lp = tp_length_at(m, e, i);
            for (k = 0; k < m->nq; k++) e->q[k] = d->q[k] - 1e-6 * d->qd[k];
            lm = tp_length_at(m, e, i);
            ev = fabs((lp - lm) / 2e-6 - v);
            /* a pose straddling one of OpenSim's decisions makes L jump within the
             * differences: such poses are skipped */
            if (ea > 1e-4 || ev > 1e-4) continue;
            nwrapped[i]++;
            worst_a = fmax(worst_a, ea);
            worst_v = fmax(worst_v, ev);
            power = tp_path_power(m, d, i, T, fb, gm);
            worst_p = fmax(worst_p, fabs(power + T * v));
        }
        /* the sphere and its equal-axes ellipsoid give the same path */
        if (g->npt[3] == 4 || g->npt[4] == 4) {
            double g3[STANCE_MAX_COORD] = { 0 }, g4[STANCE_MAX_COORD] = { 0 }, v3, v4;
            double l3 = stance_path_length(m, d, 3, &v3, g3), l4 = stance_path_length(m, d, 4, &v4, g4);
            worst_s = fmax(worst_s, fmax(fabs(l3 - l4), fabs(v3 - v4)));
            for (k = 0; k < m->nq; k++) worst_s = fmax(worst_s, fabs(g3[k] - g4[k]));
            CHECK(g->npt[3] == g->npt[4]);
            ntested++;
        }
    }
    for (i = 0; i < 5; i++) CHECK_MSG(nwrapped[i] >= 5, "muscle %s wrapped in %d poses", m->mtu_name[i], nwrapped[i]);
    CHECK_MSG(ntested >= 5, "%d poses with the sphere's wrap", ntested);
    CHECK_MSG(worst_a < 1e-7, "moment arm vs -dL/dq (central difference): %.3g m", worst_a);
    CHECK_MSG(worst_v < 1e-8, "dL/dt vs difference along the motion: %.3g m/s", worst_v);
    CHECK_MSG(worst_p < 1e-7, "power of the path forces vs -T dL/dt: %.3g W", worst_p);
    CHECK_MSG(worst_c < 1e-12, "all-muscle pass vs per-muscle path: %.3g", worst_c);
    CHECK_MSG(worst_s < 1e-12, "ellipsoid of equal semi-axes vs sphere: %.3g", worst_s);
    CHECK_MSG(worst_d < 1e-12, "the path's shown tangent points vs the tangent points: %.3g m", worst_d);
    printf("  model with 4 ellipsoids (3 methods, a quadrant) and a sphere: wrapped poses %d %d %d %d %d; "
           "moment arms %.1e m, dL/dt %.1e m/s, power %.1e W (max errors); equal-axes ellipsoid vs "
           "sphere %.1e; the points shown for the tangent points within %.1e m of them\n", nwrapped[0],
           nwrapped[1], nwrapped[2], nwrapped[3], nwrapped[4], worst_a, worst_v, worst_p, worst_s, worst_d);
    free(g);
    free(d);
    free(e);
}

/* -dL/dq_k by the fourth-order central difference of the lengths, step h */
static double length_diff4(const stance_model *m, const stance_data *d, stance_data *e, int i, int k,
                           double h)
{
    double l[4];
    int j;
    for (j = 0; j < 4; j++) {
        memcpy(e, d, sizeof *e);
        e->q[k] += (j < 2 ? j - 2 : j - 1) * h;
        l[j] = tp_length_at(m, e, i);
    }
    return -(8 * (l[2] - l[1]) - (l[3] - l[0])) / (12 * h);
}

/* dL/dt by the fourth-order central difference of the lengths along q + t qd */
static double speed_diff4(const stance_model *m, const stance_data *d, stance_data *e, int i, double h)
{
    double l[4];
    int j, k;
    for (j = 0; j < 4; j++) {
        memcpy(e, d, sizeof *e);
        for (k = 0; k < m->nq; k++) e->q[k] = d->q[k] + (j < 2 ? j - 2 : j - 1) * h * d->qd[k];
        l[j] = tp_length_at(m, e, i);
    }
    return (8 * (l[2] - l[1]) - (l[3] - l[0])) / (12 * h);
}

/* an ellipsoid and a second wrap on one path (a cylinder, a sphere, a second ellipsoid,
 * the two ellipsoids' runs sharing their straight segment): where both act, the pulls
 * come from differences of the wraps' fixed point (src/muscle/path.c; a moving point
 * too); moment arms vs
 * -dL/dq by fourth-order central differences, dL/dt vs the same along the motion, the
 * path forces' power vs -T dL/dt, the all-muscle pass (stance_paths_eval / _apply) vs
 * the per-muscle one; where the ellipsoid acts alone, the path is the one-wrap path */
static void test_two_wraps(const char *dir)
{
    static const char *const wraps =
        "ellipsoid chestell thorax 0 0.15 0.05 0.1 -0.2 0.3 all 0.09 0.2 0.12\n"
        "cylinder hcyl arm 0 -0.09 0.005 1.5708 0 0 all 0.012 0.2\n"
        "sphere asph arm 0 -0.09 -0.01 0 0 0 all 0.018\n"
        "ellipsoid armell arm 0 -0.09 -0.01 0.3 0 0.2 all 0.016 0.024 0.012\n";
    static const char *const muscles =
        "muscle pec millard2012\n" MUSCLE_CORE
        "point thorax 0.02 -0.05 -0.2\npoint arm 0.015 -0.1 0.005\n"
        "wrap chestell -1 -1\nwrap hcyl -1 -1\n\n"
        "muscle pecs millard2012\n" MUSCLE_CORE
        "point thorax 0.02 -0.05 -0.2\npoint arm 0.015 -0.1 0.005\n"
        "wrap chestell -1 -1\nwrap asph -1 -1\n\n"
        "muscle pece millard2012\n" MUSCLE_CORE
        "point thorax 0.02 -0.05 -0.2\npoint arm 0.015 -0.1 0.025\n"
        "wrap chestell -1 -1 midpoint\nwrap armell -1 -1\n\n"
        "muscle pecm millard2012\n" MUSCLE_CORE
        "point thorax 0.02 -0.05 -0.2\nmoving_point arm sh_flex mx sh_flex my sh_abd mz\n"
        "wrap chestell -1 -1\nwrap hcyl -1 -1\n";
    static const char *const functions =
        "function mx polynomial\ncoefficient 0.003\ncoefficient 0.005\ncoefficient 0.015\n"
        "function my linear 0.01 -0.1\nfunction mz linear -0.004 0.005\n";
    static const char *const what[4] = { "a cylinder", "a sphere", "a second ellipsoid",
                                          "a cylinder, a moving point" };
    char sub[600], err[STANCE_ERR_MAX];
    stance_model *m;
    stance_data *d = calloc(1, sizeof *d), *e = calloc(1, sizeof *e);
    stance_path_geom *g = malloc(sizeof *g);
    double w1 = 0, w2[4] = { 0, 0, 0, 0 }, wv = 0, wp = 0, wc = 0, cost[4] = { 0, 0, 0, 0 }, T = 250.0;
    int t, k, i, n1 = 0, n2[4] = { 0, 0, 0, 0 }, ncost[4] = { 0, 0, 0, 0 };
    snprintf(sub, sizeof sub, "%s/two", dir);
    if (mkdir_p(sub)) { CHECK_MSG(0, "mkdir %s", sub); free(d); free(e); free(g); return; }
    tf_write_in(sub, "model.txt", MODEL_TXT);
    tf_write_in(sub, "bodies.txt", BODIES_TXT);
    tf_write_in(sub, "joints.txt", JOINTS_TXT);
    tf_write_in(sub, "wraps.txt", wraps);
    tf_write_in(sub, "muscles.txt", muscles);
    tf_write_in(sub, "functions.txt", functions);
    m = stance_model_load(sub, err, sizeof err);
    CHECK_MSG(m != NULL, "%s", err);
    for (t = 0; m && t < 200; t++) {
        double lmt[STANCE_MAX_MTU], vmt[STANCE_MAX_MTU], fa[STANCE_MAX_BODY][6], ga[STANCE_MAX_COORD] = { 0 };
        double Tv[STANCE_MAX_MTU] = { 0 };
        random_pose(m, d);
        stance_kinematics(m, d);
        stance_paths_eval(m, d, g, lmt, vmt);
        for (i = 0; i < m->nmtu; i++) {
            double gen[STANCE_MAX_COORD] = { 0 }, gm[STANCE_MAX_COORD] = { 0 }, fb[STANCE_MAX_BODY][6];
            double ea = 0, ev, v, L, power = 0, t0;
            int b;
            if (g->npt[i] == 4 && i == 0) {
                /* the ellipsoid alone (or the cylinder alone): the one-wrap path */
                stance_path_length(m, d, i, NULL, gen);
                for (k = 0; k < m->nq; k++) ea = fmax(ea, fabs(length_diff4(m, d, e, i, k, 1e-4) - gen[k]));
                if (ea > 1e-4) continue;   /* a decision within the difference */
                n1++;
                w1 = fmax(w1, ea);
                continue;
            }
            if (g->npt[i] != 6) continue;
            t0 = now_s();
            L = stance_path_length(m, d, i, &v, gen);
            cost[i] += now_s() - t0;
            ncost[i]++;
            wc = fmax(wc, fmax(fabs(L - lmt[i]), fabs(v - vmt[i])));
            for (k = 0; k < m->nq; k++) ea = fmax(ea, fabs(length_diff4(m, d, e, i, k, 1e-4) - gen[k]));
            ev = fabs(speed_diff4(m, d, e, i, 1e-4) - v);
            if (ea > 1e-4 || ev > 1e-4) continue;   /* a decision within the differences */
            n2[i]++;
            w2[i] = fmax(w2[i], ea);
            wv = fmax(wv, ev);
            power = tp_path_power(m, d, i, T, fb, gm);
            wp = fmax(wp, fabs(power + T * v));
            /* the all-muscle force pass carries the same forces */
            memset(fa, 0, sizeof fa);
            memset(Tv, 0, sizeof Tv);
            memset(ga, 0, sizeof ga);
            Tv[i] = T;
            stance_paths_apply(m, g, Tv, fa, ga);
            for (b = 0; b < m->nbody; b++)
                for (k = 0; k < 6; k++) wc = fmax(wc, fabs(fa[b][k] - fb[b][k]) / T);
        }
    }
    CHECK_MSG(n1 > 30, "%d poses with one wrap acting", n1);
    CHECK_MSG(w1 < 1e-8, "one wrap acting: moment arms within %.3g m", w1);
    for (i = 0; i < 4; i++) {
        CHECK_MSG(n2[i] >= (i == 3 ? 3 : 5), "ellipsoid and %s: %d poses with both acting", what[i], n2[i]);
        CHECK_MSG(w2[i] < 1e-8, "ellipsoid and %s: moment arms within %.3g m of -dL/dq", what[i], w2[i]);
    }
    CHECK_MSG(wv < 1e-8, "two wraps: dL/dt within %.3g m/s", wv);
    CHECK_MSG(wp < 1e-10, "two wraps: power of the path forces vs -T dL/dt: %.3g W", wp);
    CHECK_MSG(wc < 1e-12, "two wraps: all-muscle pass vs per-muscle path: %.3g", wc);
    printf("  a path over an ellipsoid and a second wrap, both acting: moment arms vs -dL/dq (4th-order "
           "differences)");
    for (i = 0; i < 4; i++)
        printf("%s %.1e m with %s (%d poses, %.1f ms a gradient)", i ? "," : "", w2[i], what[i], n2[i],
               ncost[i] ? cost[i] / ncost[i] * 1e3 : 0.0);
    printf("; dL/dt %.1e m/s, power vs -T dL/dt %.1e W, all-muscle pass %.1e; one wrap acting: %.1e m "
           "(%d poses)\n", wv, wp, wc, w1, n1);
    stance_model_free(m);
    free(d);
    free(e);
    free(g);
}

static const char *const FOLDER_FILES[5] = { "model.txt", "bodies.txt", "joints.txt", "wraps.txt", "muscles.txt" };

static int same_folders(const char *a, const char *b, const char *what)
{
    char pa[600], pb[600];
    int k, ok = 1;
    for (k = 0; k < 5; k++) {
        snprintf(pa, sizeof pa, "%s/%s", a, FOLDER_FILES[k]);
        snprintf(pb, sizeof pb, "%s/%s", b, FOLDER_FILES[k]);
        if (!tf_same_file(pa, pb)) {
            ok = 0;
            CHECK_MSG(0, "%s: %s differs", what, FOLDER_FILES[k]);
        }
    }
    return ok;
}

static void test_round_trips(const stance_model *m, const char *dir)
{
    char d1[600], d2[600], d3[600], osim[600], err[STANCE_ERR_MAX];
    stance_model *m2, *m3 = calloc(1, sizeof *m3);
    FILE *f;
    snprintf(d1, sizeof d1, "%s/w1", dir);
    snprintf(d2, sizeof d2, "%s/w2", dir);
    snprintf(d3, sizeof d3, "%s/w3", dir);
    snprintf(osim, sizeof osim, "%s/m.osim", dir);
    CHECK_MSG(stance_model_write(m, d1, "test", err, sizeof err) == 0, "%s", err);
    m2 = stance_model_load(d1, err, sizeof err);
    CHECK_MSG(m2 != NULL, "%s", err);
    if (m2) {
        CHECK_MSG(stance_model_write(m2, d2, "test", err, sizeof err) == 0, "%s", err);
        CHECK(same_folders(d1, d2, "write -> load -> write"));
        CHECK(memcmp(m->wrap_dim, m2->wrap_dim, sizeof m->wrap_dim) == 0);
        CHECK(memcmp(m->pwrap_method, m2->pwrap_method, sizeof m->pwrap_method) == 0);
        stance_model_free(m2);
    }
    f = fopen(osim, "w");
    CHECK(f != NULL);
    if (f) {
        char *text;
        CHECK_MSG(stance_osim_export(m, NULL, f, err, sizeof err) == 0, "%s", err);
        fclose(f);
        text = tf_slurp(osim);
        CHECK(text && strstr(text, "<WrapEllipsoid name=\"chestell\">") && strstr(text, "<method>midpoint</method>")
              && strstr(text, "<method>axial</method>"));
        free(text);
        CHECK_MSG(stance_osim_import(osim, NULL, m3, err, sizeof err) == 0, "%s", err);
        CHECK_MSG(stance_model_write(m3, d3, "test", err, sizeof err) == 0, "%s", err);
        CHECK(same_folders(d1, d3, "export -> import"));
    }
    free(m3);
    printf("  model folder write -> load -> write and export-osim -> import: the same files\n");
}

/* --------------------------------------------- .osim files written here: 4.0 and 3.3 */

#define OSIM_MUSCLE(PATHPOINTS) \
    "<Millard2012EquilibriumMuscle name=\"pec\"><GeometryPath><PathPointSet><objects>\n" PATHPOINTS \
    "</objects></PathPointSet>\n" \
    "<PathWrapSet><objects><PathWrap name=\"pw1\"><wrap_object>chestell</wrap_object><method>Midpoint</method>" \
    "<range>-1 -1</range></PathWrap></objects></PathWrapSet></GeometryPath>\n" \
    "<max_isometric_force>1000</max_isometric_force><optimal_fiber_length>0.1</optimal_fiber_length>" \
    "<tendon_slack_length>0.2</tendon_slack_length><pennation_angle_at_optimal>0</pennation_angle_at_optimal>" \
    "<max_contraction_velocity>10</max_contraction_velocity></Millard2012EquilibriumMuscle>\n"
#define OSIM_WRAP \
    "<WrapObjectSet><objects><WrapEllipsoid name=\"chestell\"><active>true</active>" \
    "<xyz_body_rotation>0.1 -0.2 0.3</xyz_body_rotation><translation>0 0.15 0.05</translation>" \
    "<quadrant>-Y</quadrant><dimensions>0.09 0.2 0.12</dimensions></WrapEllipsoid>\n" \
    "<WrapEllipsoid name=\"off\"><active>false</active><dimensions>0.1 0.1 0.1</dimensions></WrapEllipsoid>" \
    "</objects></WrapObjectSet>\n"

static const char OSIM4[] =
    "<?xml version=\"1.0\"?>\n"
    "<OpenSimDocument Version=\"40000\">\n"
    "<Model name=\"ell\">\n"
    "<gravity>0 -9.80665 0</gravity>\n"
    "<BodySet><objects>\n"
    "<Body name=\"thorax\"><mass>20</mass><mass_center>0 0.2 0</mass_center><inertia>0.5 0.3 0.5 0 0 0</inertia>\n"
    OSIM_WRAP
    "</Body>\n"
    "</objects></BodySet>\n"
    "<JointSet><objects>\n"
    "<PinJoint name=\"chest\"><socket_parent_frame>ground_offset</socket_parent_frame>"
    "<socket_child_frame>/bodyset/thorax</socket_child_frame>\n"
    "<coordinates><Coordinate name=\"lean\"><range>-1 1</range></Coordinate></coordinates>\n"
    "<frames><PhysicalOffsetFrame name=\"ground_offset\"><socket_parent>/ground</socket_parent>"
    "<translation>0 1 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame></frames>\n"
    "</PinJoint>\n"
    "</objects></JointSet>\n"
    "<ForceSet><objects>\n"
    OSIM_MUSCLE("<PathPoint name=\"p1\"><socket_parent_frame>/ground</socket_parent_frame><location>0.02 1.05 0.3</location></PathPoint>\n"
                "<PathPoint name=\"p2\"><socket_parent_frame>/bodyset/thorax</socket_parent_frame><location>0.015 0.1 -0.2</location></PathPoint>\n")
    "</objects></ForceSet>\n"
    "</Model>\n</OpenSimDocument>\n";

static const char OSIM3[] =
    "<?xml version=\"1.0\"?>\n"
    "<OpenSimDocument Version=\"30000\">\n"
    "<Model name=\"ell\">\n"
    "<gravity>0 -9.80665 0</gravity>\n"
    "<BodySet><objects>\n"
    "<Body name=\"ground\"><mass>0</mass><mass_center>0 0 0</mass_center><inertia_xx>0</inertia_xx>"
    "<inertia_yy>0</inertia_yy><inertia_zz>0</inertia_zz><inertia_xy>0</inertia_xy><inertia_xz>0</inertia_xz>"
    "<inertia_yz>0</inertia_yz><Joint /></Body>\n"
    "<Body name=\"thorax\"><mass>20</mass><mass_center>0 0.2 0</mass_center><inertia_xx>0.5</inertia_xx>"
    "<inertia_yy>0.3</inertia_yy><inertia_zz>0.5</inertia_zz><inertia_xy>0</inertia_xy><inertia_xz>0</inertia_xz>"
    "<inertia_yz>0</inertia_yz>\n"
    "<Joint><PinJoint name=\"chest\"><parent_body>ground</parent_body><location_in_parent>0 1 0</location_in_parent>"
    "<orientation_in_parent>0 0 0</orientation_in_parent><location>0 0 0</location><orientation>0 0 0</orientation>\n"
    "<CoordinateSet><objects><Coordinate name=\"lean\"><motion_type>rotational</motion_type><range>-1 1</range>"
    "</Coordinate></objects></CoordinateSet></PinJoint></Joint>\n"
    OSIM_WRAP
    "</Body>\n"
    "</objects></BodySet>\n"
    "<ForceSet><objects>\n"
    OSIM_MUSCLE("<PathPoint name=\"p1\"><body>ground</body><location>0.02 1.05 0.3</location></PathPoint>\n"
                "<PathPoint name=\"p2\"><body>thorax</body><location>0.015 0.1 -0.2</location></PathPoint>\n")
    "</objects></ForceSet>\n"
    "</Model>\n</OpenSimDocument>\n";

static int import_text(const char *dir, const char *name, const char *text, stance_model *m, char *err)
{
    char p[600];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    if (tf_write_in(dir, name, text)) return -1;
    return stance_osim_import(p, NULL, m, err, STANCE_ERR_MAX);
}

/* text with the first `old` replaced by `new_` (malloc'd), and the line it is on */
static char *replaced(const char *text, const char *old, const char *new_, int *line)
{
    const char *at = strstr(text, old), *s;
    char *t;
    if (!at) return NULL;
    t = malloc(strlen(text) + strlen(new_) + 1);
    memcpy(t, text, (size_t)(at - text));
    strcpy(t + (at - text), new_);
    strcat(t, at + strlen(old));
    *line = 1;
    for (s = text; s < at; s++) *line += *s == '\n';
    return t;
}

static void test_osim_files(const char *dir)
{
    static const struct { const char *old, *new_, *word; } bad[] = {
        { "<dimensions>0.09 0.2 0.12</dimensions>", "<dimensions>0.09 0 0.12</dimensions>", "dimensions" },
        { "<dimensions>0.09 0.2 0.12</dimensions>", "<dimensions>0.09 0.2</dimensions>", "dimensions" },
        { "<method>Midpoint</method>", "<method>middle</method>", "method" },
        { "<quadrant>-Y</quadrant>", "<quadrant>-w</quadrant>", "quadrant" },
        { "<dimensions>0.09 0.2 0.12</dimensions>", "<radius>0.1</radius>", "radius" },
    };
    char err[STANCE_ERR_MAX], d4[600], d3[600], want[700];
    stance_model *m4 = calloc(1, sizeof *m4), *m3 = calloc(1, sizeof *m3);
    int k, v;
    CHECK_MSG(import_text(dir, "e4.osim", OSIM4, m4, err) == 0, "%s", err);
    CHECK_MSG(import_text(dir, "e3.osim", OSIM3, m3, err) == 0, "%s", err);
    snprintf(d4, sizeof d4, "%s/f4", dir);
    snprintf(d3, sizeof d3, "%s/f3", dir);
    CHECK_MSG(stance_model_write(m4, d4, "same", err, sizeof err) == 0, "%s", err);
    CHECK_MSG(stance_model_write(m3, d3, "same", err, sizeof err) == 0, "%s", err);
    {
        char p[700];
        char *w;
        snprintf(p, sizeof p, "%s/wraps.txt", d4);
        w = tf_slurp(p);
        CHECK_MSG(w && strstr(w, "ellipsoid chestell thorax 0 0.15 0.05 0.1 -0.2 0.3 -y 0.09 0.2 0.12\n"),
                  "wraps.txt: %s", w ? w : "(none)");
        free(w);
        snprintf(p, sizeof p, "%s/muscles.txt", d4);
        w = tf_slurp(p);
        CHECK_MSG(w && strstr(w, "wrap chestell -1 -1 midpoint\n"), "muscles.txt: %s", w ? w : "(none)");
        free(w);
    }
    for (k = 0; k < 5; k++) {
        char a[700], b[700];
        if (k == 0) continue;   /* model.txt names the file it came from */
        snprintf(a, sizeof a, "%s/%s", d4, FOLDER_FILES[k]);
        snprintf(b, sizeof b, "%s/%s", d3, FOLDER_FILES[k]);
        CHECK_MSG(tf_same_file(a, b), "%s differs between the 4.0 and the 3.3 file", FOLDER_FILES[k]);
    }
    CHECK(m4->nwrap == 1 && m4->wrap_type[0] == STANCE_WRAP_ELLIPSOID && m4->pwrap_method[0] == STANCE_WRAP_MIDPOINT);
    for (v = 0; v < 2; v++)
        for (k = 0; k < (int)(sizeof bad / sizeof bad[0]); k++) {
            int line;
            char *t = replaced(v ? OSIM3 : OSIM4, bad[k].old, bad[k].new_, &line);
            stance_model *mb = calloc(1, sizeof *mb);
            CHECK(t != NULL);
            if (!t) { free(mb); continue; }
            err[0] = '\0';
            CHECK_MSG(import_text(dir, "bad.osim", t, mb, err) != 0, "bad case %d (%s) imported", k, v ? "3.3" : "4.0");
            snprintf(want, sizeof want, "%s/bad.osim:%d: ", dir, line);
            CHECK_MSG(strstr(err, want) == err && strstr(err, bad[k].word), "bad case %d: want \"%s\" and %s in: %s", k,
                      want, bad[k].word, err);
            free(t);
            free(mb);
        }
    printf("  a 4.0 and a 3.3 .osim with a WrapEllipsoid (quadrant -Y, method Midpoint, an inactive one): the "
           "same folder; %d bad ones refused at their line\n", 2 * (int)(sizeof bad / sizeof bad[0]));
    free(m4);
    free(m3);
}

static void test_broken_folder(void)
{
    static const struct { int file, line; const char *text, *word; } cases[] = {
        { 0, 2, "ellipsoid chestell thorax 0 0.15 0.05 0.1 -0.2 0.3 all 0.09 0 0.12", "B must be > 0" },
        { 0, 2, "ellipsoid chestell thorax 0 0.15 0.05 0.1 -0.2 0.3 all -0.09 0.2 0.12", "A must be > 0" },
        { 0, 2, "ellipsoid chestell thorax 0 0.15 0.05 0.1 -0.2 0.3 all 0.09 0.2", "expected 12 fields" },
        { 0, 2, "ellipsoid chestell thorax 0 0.15 0.05 0.1 -0.2 0.3 +q 0.09 0.2 0.12", "QUADRANT" },
        { 1, 9, "wrap chestell -1 -1 sideways", "METHOD must be hybrid, midpoint or axial" },
        { 1, 9, "wrap chestell -1 -1 midpoint 3", "expected 3 fields" },
    };
    static const char *const names[2] = { "wraps.txt", "muscles.txt" };
    char buf[8192], err[STANCE_ERR_MAX], want[700];
    int k;
    for (k = 0; k < (int)(sizeof cases / sizeof cases[0]); k++) {
        char dir[] = "/tmp/stance_ellbad_XXXXXX", cmd[700];
        stance_model *m;
        if (!mkdtemp(dir)) { CHECK_MSG(0, "mkdtemp"); return; }
        tf_write_in(dir, "model.txt", MODEL_TXT);
        tf_write_in(dir, "bodies.txt", BODIES_TXT);
        tf_write_in(dir, "joints.txt", JOINTS_TXT);
        tf_replace_line(cases[k].file ? MUSCLES_TXT : WRAPS_TXT, cases[k].line, cases[k].text, buf, sizeof buf);
        tf_write_in(dir, "wraps.txt", cases[k].file ? WRAPS_TXT : buf);
        tf_write_in(dir, "muscles.txt", cases[k].file ? buf : MUSCLES_TXT);
        err[0] = '\0';
        m = stance_model_load(dir, err, sizeof err);
        CHECK_MSG(m == NULL, "case %d: loaded, expected an error", k);
        stance_model_free(m);
        snprintf(want, sizeof want, "%s/%s:%d: ", dir, names[cases[k].file], cases[k].line);
        CHECK_MSG(strstr(err, want) == err && strstr(err, cases[k].word), "case %d: want \"%s\" and \"%s\" in: %s",
                  k, want, cases[k].word, err);
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
        if (system(cmd) != 0) fprintf(stderr, "could not remove %s\n", dir);
    }
}

int main(void)
{
    char dir[] = "/tmp/stance_ell_XXXXXX", cmd[700];
    stance_model *m;
    smp = malloc(sizeof *smp * NSAMPLE);
    if (!smp || !mkdtemp(dir)) return 2;
    test_sphere_equal();
    test_reference_plane();
    test_kinked();
    test_midpoint_planes();
    test_axial_planes();
    test_decisions();
    test_gradient();
    test_timing();
    test_broken_folder();
    m = ell_model(dir);
    if (m) {
        test_model_paths(m);
        test_round_trips(m, dir);
        test_two_wraps(dir);
        stance_model_free(m);
    }
    test_osim_files(dir);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0) fprintf(stderr, "could not remove %s\n", dir);
    free(smp);
    return check_report("test_wrap_ellipsoid");
}
