/* Tests of wrapping (src/muscle/wrap.c, path_wrap.c) and coupled coordinates against
 * independent computations:
 *  - one segment over a cylinder and a sphere vs closed forms (symmetric cases worked
 *    by hand in the plane) and vs a brute-force minimisation of the path length over
 *    both contact points on the surface (no tangency formula used);
 *  - tangency: each straight part meets the surface along it (perpendicular to the
 *    normal, at the helix's pitch on a cylinder);
 *  - the inactive cases (segment misses, an end inside, beyond a cylinder's ends) and
 *    the quadrants (the side taken, forced wraps);
 *  - a model folder with a cylinder, a sphere, a constrained cylinder on a moving body,
 *    a muscle over two surfaces and a coordinate coupled through a spline: moment arms
 *    vs central differences of L over every dof, dL/dt vs a difference along a motion,
 *    the power of the path forces vs -T dL/dt, kinematics of the coupled body vs the
 *    same body driven by a free coordinate, forward dynamics vs the free model's CRBA
 *    and RNEA constrained by the coupling, and write -> load -> write byte for byte. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "paths.h"
#include "files.h"
#include "stance/muscle/path.h"
#include "stance/math/linalg.h"
#include "stance/model/function.h"
#include "stance/muscle/wrap.h"

#define PI 3.14159265358979323846

static double dist(const double a[3], const double b[3])
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

/* ---------------------------------------------------------- brute force */

/* compass search: minimise f over n variables from x, steps from h down to tol */
static double compass(double (*f)(const double *, const void *), const void *ctx, double *x,
                      int n, double h, double tol)
{
    double best = f(x, ctx);
    while (h > tol) {
        int improved = 0, k, sgn;
        for (k = 0; k < n; k++)
            for (sgn = -1; sgn <= 1; sgn += 2) {
                double v;
                x[k] += sgn * h;
                v = f(x, ctx);
                if (v < best) { best = v; improved = 1; }
                else x[k] -= sgn * h;
            }
        if (!improved) h *= 0.5;
    }
    return best;
}

/* the least of f over 4 variables in the box [lo, hi]: the best point of a grid of 10
 * per variable, then compass searches restarted until they stop improving */
static double minimise(double (*f)(const double *, const void *), const void *ctx,
                       const double lo[4], const double hi[4], double *x)
{
    double best = INFINITY, y[4], v, prev;
    int i[4], k, g = 10;
    for (i[0] = 0; i[0] < g; i[0]++)
        for (i[1] = 0; i[1] < g; i[1]++)
            for (i[2] = 0; i[2] < g; i[2]++)
                for (i[3] = 0; i[3] < g; i[3]++) {
                    for (k = 0; k < 4; k++) y[k] = lo[k] + (hi[k] - lo[k]) * (i[k] + 0.5) / g;
                    v = f(y, ctx);
                    if (v < best) { best = v; memcpy(x, y, sizeof y); }
                }
    do {
        prev = best;
        best = compass(f, ctx, x, 4, 0.05, 1e-12);
    } while (best < prev - 1e-15);
    return best;
}

typedef struct {
    double r, p[3], s[3];
    int dir;           /* cylinder: way round, +1 counter-clockwise about z */
} bf_ctx;

/* cylinder: contact points at angles a1, a2 and heights z1, z2; the run on the surface
 * is the helix between them, turning dir * (a2 - a1) mod 2 pi. The brute force knows
 * only that the path may not pass through the surface, nothing of tangency. */
static double cyl_len(const double *x, const void *vc)
{
    const bf_ctx *c = vc;
    double t1[3] = { c->r * cos(x[0]), c->r * sin(x[0]), x[1] };
    double t2[3] = { c->r * cos(x[2]), c->r * sin(x[2]), x[3] };
    double turn = fmod(c->dir * (x[2] - x[0]), 2 * PI);
    /* the straight parts may not enter the cylinder: each end on the outer side of the
     * tangent plane at its contact point (an exact penalty) */
    double o1 = (c->p[0] - t1[0]) * cos(x[0]) + (c->p[1] - t1[1]) * sin(x[0]);
    double o2 = (c->s[0] - t2[0]) * cos(x[2]) + (c->s[1] - t2[1]) * sin(x[2]);
    if (turn < 0) turn += 2 * PI;
    return dist(c->p, t1) + hypot(c->r * turn, x[3] - x[1]) + dist(t2, c->s)
           + 10.0 * (fmax(0.0, -o1) + fmax(0.0, -o2));
}

/* sphere: contact points by their spherical angles; the run is the great circle */
static double sph_len(const double *x, const void *vc)
{
    const bf_ctx *c = vc;
    double t1[3] = { c->r * sin(x[0]) * cos(x[1]), c->r * sin(x[0]) * sin(x[1]), c->r * cos(x[0]) };
    double t2[3] = { c->r * sin(x[2]) * cos(x[3]), c->r * sin(x[2]) * sin(x[3]), c->r * cos(x[2]) };
    double cg = (t1[0] * t2[0] + t1[1] * t2[1] + t1[2] * t2[2]) / (c->r * c->r);
    double o1 = ((c->p[0] - t1[0]) * t1[0] + (c->p[1] - t1[1]) * t1[1] + (c->p[2] - t1[2]) * t1[2]) / c->r;
    double o2 = ((c->s[0] - t2[0]) * t2[0] + (c->s[1] - t2[1]) * t2[1] + (c->s[2] - t2[2]) * t2[2]) / c->r;
    if (cg > 1) cg = 1;
    if (cg < -1) cg = -1;
    return dist(c->p, t1) + c->r * acos(cg) + dist(t2, c->s)
           + 10.0 * (fmax(0.0, -o1) + fmax(0.0, -o2));
}

/* ---------------------------------------------------------- one segment */

static void test_cylinder_closed_form(void)
{
    /* P, S at (-/+2, -0.5) about a unit circle, 0.3 apart along z: the wrap goes under
     * (y < 0). By hand: each tangent length sqrt(4.25 - 1); the ends subtend
     * pi - 2 atan(0.25) at the axis through the bottom, the tangents take acos(1/sqrt(4.25))
     * each; unrolled, the path is the hypotenuse with the z offset. */
    double p[3] = { -2, -0.5, -0.1 }, s[3] = { 2, -0.5, 0.2 }, n1, n2, lt;
    double Lh = 2 * sqrt(3.25) + (PI - 2 * atan(0.25) - 2 * acos(1 / sqrt(4.25)));
    stance_wrap_result w;
    int st = stance_wrap_cylinder(1.0, 10.0, 0, 0, p, s, &w);
    CHECK(st == STANCE_WRAP_MANDATORY);
    CHECK_NEAR(w.length, hypot(Lh, 0.3), 1e-12);
    CHECK(w.t1[1] < 0 && w.t2[1] < 0);
    /* the tangent points are on the surface, each straight part tangent to it */
    CHECK_NEAR(hypot(w.t1[0], w.t1[1]), 1.0, 1e-12);
    CHECK_NEAR(hypot(w.t2[0], w.t2[1]), 1.0, 1e-12);
    n1 = (w.t1[0] - p[0]) * w.t1[0] + (w.t1[1] - p[1]) * w.t1[1];
    n2 = (s[0] - w.t2[0]) * w.t2[0] + (s[1] - w.t2[1]) * w.t2[1];
    CHECK_NEAR(n1, 0.0, 1e-12);
    CHECK_NEAR(n2, 0.0, 1e-12);
    /* the same pitch on the straight parts and the helix: dz per length */
    lt = (w.t2[2] - w.t1[2]) / w.arc;
    CHECK_NEAR((w.t1[2] - p[2]) / dist(p, w.t1), lt, 1e-12);
    CHECK_NEAR((s[2] - w.t2[2]) / dist(w.t2, s), lt, 1e-12);
    /* above the axis the mirror image goes over the top, same length */
    p[1] = s[1] = 0.5;
    st = stance_wrap_cylinder(1.0, 10.0, 0, 0, p, s, &w);
    CHECK(st == STANCE_WRAP_MANDATORY && w.t1[1] > 0 && w.t2[1] > 0);
    CHECK_NEAR(w.length, hypot(Lh, 0.3), 1e-12);
}

static void test_cylinder_brute_force(void)
{
    /* general positions: the wrap's length equals the least length over all contact
     * points of that way round */
    static const double cases[4][6] = {
        { -0.09, -0.02, -0.03, 0.08, -0.035, 0.05 },
        { 0.01, -0.12, 0.0, -0.03, 0.1, 0.07 },
        { -0.2, 0.01, 0.1, 0.15, 0.03, -0.05 },
        { 0.07, 0.05, -0.02, -0.06, -0.04, 0.02 },
    };
    double worst = 0;
    int k, done = 0;
    for (k = 0; k < 4; k++) {
        bf_ctx c;
        stance_wrap_result w;
        double x[4], L, cw;
        int st;
        c.r = 0.04;
        memcpy(c.p, cases[k], sizeof c.p);
        memcpy(c.s, cases[k] + 3, sizeof c.s);
        st = stance_wrap_cylinder(c.r, 1.0, 0, 0, c.p, c.s, &w);
        if (st != STANCE_WRAP_MANDATORY) continue;
        /* the least length over both ways round and all contact points */
        {
            double lo[4] = { -PI, 0, -PI, 0 }, hi[4] = { PI, 0, PI, 0 };
            lo[1] = lo[3] = fmin(c.p[2], c.s[2]);
            hi[1] = hi[3] = fmax(c.p[2], c.s[2]);
            c.dir = 1;
            L = minimise(cyl_len, &c, lo, hi, x);
            c.dir = -1;
            cw = minimise(cyl_len, &c, lo, hi, x);
            if (cw < L) L = cw;
        }
        if (fabs(L - w.length) > worst) worst = fabs(L - w.length);
        done++;
    }
    CHECK_MSG(done == 4, "%d of 4 brute-force cylinder cases wrapped", done);
    CHECK_MSG(worst < 1e-9, "cylinder wrap vs brute-force minimum: %.3g m", worst);
    printf("  cylinder: %d general cases vs brute-force minimisation, max error %.1e m\n", done, worst);
}

static void test_sphere(void)
{
    /* closed form: ends at distance d = 2 from the centre of a unit sphere, 120 degrees
     * apart (as seen from the centre), in a tilted plane: 2 sqrt(3) + (2pi/3 - 2 acos(1/2)) */
    double u[3] = { 0.6, 0.0, 0.8 }, v[3] = { 0.0, 1.0, 0.0 }, p[3], s[3], L, n1, n2;
    double a = 2 * PI / 3;
    stance_wrap_result w;
    int k, st, done = 0;
    double worst = 0;
    for (k = 0; k < 3; k++) {
        p[k] = 2 * u[k];
        s[k] = 2 * (cos(a) * u[k] + sin(a) * v[k]);
    }
    st = stance_wrap_sphere(1.0, 0, 0, p, s, &w);
    CHECK(st == STANCE_WRAP_WRAPPED);   /* OpenSim: an unconstrained sphere "wraps", not "mandatory" */
    L = 2 * sqrt(3.0) + (a - 2 * acos(0.5));
    CHECK_NEAR(w.length, L, 1e-12);
    CHECK_NEAR(sqrt(w.t1[0] * w.t1[0] + w.t1[1] * w.t1[1] + w.t1[2] * w.t1[2]), 1.0, 1e-12);
    n1 = (w.t1[0] - p[0]) * w.t1[0] + (w.t1[1] - p[1]) * w.t1[1] + (w.t1[2] - p[2]) * w.t1[2];
    n2 = (s[0] - w.t2[0]) * w.t2[0] + (s[1] - w.t2[1]) * w.t2[1] + (s[2] - w.t2[2]) * w.t2[2];
    CHECK_NEAR(n1, 0.0, 1e-12);
    CHECK_NEAR(n2, 0.0, 1e-12);
    /* brute force over both contact points on the sphere */
    {
        static const double cases[3][6] = {
            { -0.1, 0.02, 0.01, 0.09, -0.01, 0.03 },
            { 0.02, -0.08, 0.05, -0.01, 0.1, -0.04 },
            { 0.06, 0.06, -0.07, -0.05, -0.07, 0.06 },
        };
        for (k = 0; k < 3; k++) {
            bf_ctx c;
            double x[4], Lb, lo[4] = { 0, -PI, 0, -PI }, hi[4] = { PI, PI, PI, PI };
            c.r = 0.05;
            memcpy(c.p, cases[k], sizeof c.p);
            memcpy(c.s, cases[k] + 3, sizeof c.s);
            if (stance_wrap_sphere(c.r, 0, 0, c.p, c.s, &w) < STANCE_WRAP_WRAPPED) continue;
            Lb = minimise(sph_len, &c, lo, hi, x);
            if (fabs(Lb - w.length) > worst) worst = fabs(Lb - w.length);
            done++;
        }
    }
    CHECK_MSG(done == 3, "%d of 3 brute-force sphere cases wrapped", done);
    CHECK_MSG(worst < 1e-9, "sphere wrap vs brute-force minimum: %.3g m", worst);
    printf("  sphere: closed form and %d cases vs brute-force minimisation, max error %.1e m\n",
           done, worst);
}

static void test_inactive_and_quadrants(void)
{
    stance_wrap_result w;
    double p[3] = { -2, -1.5, 0 }, s[3] = { 2, -1.5, 0 };
    double pin[3] = { 0.5, 0.2, 0 }, far[3] = { -2, -0.5, 4 }, far2[3] = { 2, -0.5, 5 };
    double top, bottom;
    /* the line passes below a unit cylinder / sphere: straight */
    CHECK(stance_wrap_cylinder(1.0, 10.0, 0, 0, p, s, &w) == STANCE_WRAP_NONE);
    CHECK_NEAR(w.length, 4.0, 1e-15);
    CHECK(stance_wrap_sphere(1.0, 0, 0, p, s, &w) == STANCE_WRAP_NONE);
    /* an end inside */
    CHECK(stance_wrap_cylinder(1.0, 10.0, 0, 0, pin, s, &w) == STANCE_WRAP_INSIDE);
    CHECK(stance_wrap_sphere(1.0, 0, 0, pin, s, &w) == STANCE_WRAP_INSIDE);
    /* crossing the axis line, but both tangent points beyond the cylinder's ends */
    CHECK(stance_wrap_cylinder(1.0, 2.0, 0, 0, far, far2, &w) == STANCE_WRAP_NONE);
    CHECK(stance_wrap_cylinder(1.0, 20.0, 0, 0, far, far2, &w) == STANCE_WRAP_MANDATORY);
    /* quadrant +y: a segment passing below is forced over the top (both ends on the
     * inactive side), the long way: by hand as in the closed-form case */
    p[1] = s[1] = -0.5;
    CHECK(stance_wrap_cylinder(1.0, 10.0, 1, 1, p, s, &w) == STANCE_WRAP_WRAPPED);
    CHECK(w.t1[1] > 0 && w.t2[1] > 0);
    top = 2 * sqrt(3.25) + (PI + 2 * atan(0.25) - 2 * acos(1 / sqrt(4.25)));
    CHECK_NEAR(w.length, top, 1e-12);
    /* quadrant -y: the same segment goes under, as with no quadrant (mandatory) */
    CHECK(stance_wrap_cylinder(1.0, 10.0, 1, -1, p, s, &w) == STANCE_WRAP_WRAPPED
          || w.status == STANCE_WRAP_MANDATORY);
    bottom = 2 * sqrt(3.25) + (PI - 2 * atan(0.25) - 2 * acos(1 / sqrt(4.25)));
    CHECK_NEAR(w.length, bottom, 1e-12);
    /* quadrant -y with one end on the active side and the line missing below: no wrap */
    p[1] = -1.5; s[1] = -1.2;
    CHECK(stance_wrap_cylinder(1.0, 10.0, 1, -1, p, s, &w) == STANCE_WRAP_NONE);
    /* quadrant +y, ends on both sides of y = 0 and the line passing x < 0 of a cylinder
     * whose active half is y >= 0: the line's nearest point to the axis is on the
     * inactive side, so it wraps */
    {
        double a[3] = { -1.5, -2, 0 }, b[3] = { -1.2, 2, 0 };
        CHECK(stance_wrap_cylinder(1.0, 10.0, 0, 1, a, b, &w) == STANCE_WRAP_WRAPPED);
        CHECK(w.t1[0] > 0 || w.t2[0] > 0);
    }
    /* sphere, quadrant +y, both ends below: crossing, it goes over the top (y > 0) */
    {
        double a[3] = { -2, -0.5, 0 }, b[3] = { 2, -0.5, 0 };
        CHECK(stance_wrap_sphere(1.0, 1, 1, a, b, &w) == STANCE_WRAP_WRAPPED);
        CHECK(w.t1[1] > 0 && w.t2[1] > 0);
        CHECK_NEAR(w.length, top, 1e-12);
        CHECK(stance_wrap_sphere(1.0, 1, -1, a, b, &w) == STANCE_WRAP_MANDATORY);
        CHECK_NEAR(w.length, bottom, 1e-12);
    }
}

/* OpenSim's own choice of the way round a cylinder with a quadrant (WrapCylinder.cpp,
 * written out again here): the tangent candidates r1a, r1b (from P) and r2a, r2b (to S),
 * the pair taken by which candidates lie on the active side, then the turn the spiral
 * makes (the short angle from r1 to r2, reversed for a long wrap). Returns the pair's
 * way round (+1 counter-clockwise about z: r1a, r2b) and *turn the spiral's. */
static int opensim_way(double r, int ax, int sg, const double p[3], const double s[3], int *turn)
{
    double fp = atan2(p[1], p[0]), fs = atan2(s[1], s[0]);
    double ap = acos(r / hypot(p[0], p[1])), as = acos(r / hypot(s[0], s[1]));
    double r1a[2], r1b[2], r2a[2], r2b[2], *t1, *t2, sm[2], sr[2], th;
    int pair, a1a, a1b, a2a, a2b;
    r1a[0] = r * cos(fp + ap); r1a[1] = r * sin(fp + ap);
    r1b[0] = r * cos(fp - ap); r1b[1] = r * sin(fp - ap);
    r2a[0] = r * cos(fs + as); r2a[1] = r * sin(fs + as);
    r2b[0] = r * cos(fs - as); r2b[1] = r * sin(fs - as);
    a1a = (r1a[ax] >= 0 ? 1 : -1) == sg; a1b = (r1b[ax] >= 0 ? 1 : -1) == sg;
    a2a = (r2a[ax] >= 0 ? 1 : -1) == sg; a2b = (r2b[ax] >= 0 ? 1 : -1) == sg;
    if (a1a && a1b) pair = a2a ? -1 : 1;
    else if (a1a) pair = 1;
    else if (a1b) pair = -1;
    else if (a2a) pair = -1;
    else if (a2b) pair = 1;
    else {
        double alpha = acos((r1a[0] * r2b[0] + r1a[1] * r2b[1]) / (r * r));
        double beta = acos((r1b[0] * r2a[0] + r1b[1] * r2a[1]) / (r * r));
        pair = alpha > beta ? 1 : -1;
    }
    t1 = pair > 0 ? r1a : r1b;
    t2 = pair > 0 ? r2b : r2a;
    sm[0] = t1[0] - p[0] + t2[0] - s[0]; sm[1] = t1[1] - p[1] + t2[1] - s[1];
    sr[0] = t1[0] + t2[0]; sr[1] = t1[1] + t2[1];
    th = atan2(t1[0] * t2[1] - t1[1] * t2[0], t1[0] * t2[0] + t1[1] * t2[1]);
    *turn = th >= 0 ? 1 : -1;
    if (sm[0] * sr[0] + sm[1] * sr[1] < 0) *turn = -*turn;   /* a long wrap */
    return pair;
}

/* the way round a quadrant makes the path take, against OpenSim's rule written out
 * above, at random ends about a unit cylinder (cases where OpenSim's pair and turn
 * disagree, a kinked path, are counted and left out) */
static void test_quadrant_side(void)
{
    unsigned long long seed = 77;
    int k, q, n = 0, same = 0, kinked = 0;
    for (q = 0; q < 4; q++)
        for (k = 0; k < 4000; k++) {
            double p[3], s[3], u[6];
            stance_wrap_result w;
            int j, ax = q / 2, sg = q % 2 ? -1 : 1, turn, pair, mine;
            for (j = 0; j < 6; j++) {
                seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
                u[j] = -3.0 + 6.0 * (double)(seed >> 11) / 9007199254740992.0;
            }
            p[0] = u[0]; p[1] = u[1]; p[2] = 0.2 * u[2];
            s[0] = u[3]; s[1] = u[4]; s[2] = 0.2 * u[5];
            if (stance_wrap_cylinder(1.0, 10.0, ax, sg, p, s, &w) < STANCE_WRAP_WRAPPED) continue;
            pair = opensim_way(1.0, ax, sg, p, s, &turn);
            if (pair != turn) { kinked++; continue; }
            /* ours: the way the path leaves t1, seen from the axis */
            mine = (w.t1[0] - p[0]) * -w.t1[1] + (w.t1[1] - p[1]) * w.t1[0] > 0 ? 1 : -1;
            n++;
            if (mine == pair) same++;
        }
    CHECK_MSG(n > 1000 && same == n, "quadrant side: %d of %d as OpenSim's rule", same, n);
    printf("  quadrants: %d forced or crossing wraps at random ends, %d the same way round as "
           "OpenSim's rule (%d where OpenSim's own path kinks, left out)\n", n, same, kinked);
}

/* ---------------------------------------------------------- a model with wraps */

/* hip (ground -> thigh, flexion and a translation), knee (thigh -> shank), patella
 * (thigh -> patella) coupled to the knee by a spline, a twin of the patella driven by a
 * free coordinate; a knee cylinder on the thigh, a constrained cylinder on the shank, a
 * sphere at the hip on ground */
static const char *const MODEL_TXT = "name wraptest\ngravity 0 -9.80665 0\n";
static const char *const BODIES_TXT =
    "body thigh 8 0 -0.2 0 0.1 0.02 0.1 0 0 0\n"
    "body shank 3 0 -0.2 0 0.04 0.005 0.04 0 0 0\n"
    "body patella 0.1 0 0 0 0.0001 0.0001 0.0001 0 0 0\n"
    "body twin 0.1 0 0 0 0.0001 0.0001 0.0001 0 0 0\n";
static const char *const FUNCTIONS_TXT =
    "function patf simm_spline\nknot -2 -1.1\nknot -1 -0.6\nknot 0 0.05\nknot 1 0.4\nknot 2 0.9\n"
    "function pattx simm_spline\nknot -2 0.01\nknot 0 0.03\nknot 2 0.02\n";
static const char *const JOINTS_TXT =
    "joint hip ground thigh\nparent_frame 0 0.9 0 0 0 0\nchild_frame 0 0 0 0 0 0\n"
    "coordinate hip_flex rotational 0 0 -2 2 free\n"
    "coordinate hip_add rotational 0 0 -2 2 free\n"
    "coordinate hip_tx translational 0 0 -1 1 free\n"
    "axis rotation1 0 0 1 hip_flex linear 1 0\naxis rotation2 1 0 0 hip_add linear 1 0\n"
    "axis rotation3 0 1 0 - constant 0\naxis translation1 1 0 0 hip_tx linear 1 0\n"
    "axis translation2 0 1 0 - constant 0\naxis translation3 0 0 1 - constant 0\n\n"
    "joint knee thigh shank\nparent_frame 0 -0.4 0 0 0 0\nchild_frame 0 0 0 0 0 0\n"
    "coordinate knee rotational 0 0 -2.5 0.5 free\n"
    "axis rotation1 0 0 1 knee linear 1 0\naxis rotation2 1 0 0 - constant 0\n"
    "axis rotation3 0 1 0 - constant 0\naxis translation1 1 0 0 - constant 0\n"
    "axis translation2 0 1 0 - constant 0\naxis translation3 0 0 1 - constant 0\n\n"
    "joint patfem thigh patella\nparent_frame 0.03 -0.38 0 0 0 0.2\nchild_frame 0 0 0 0 0 0\n"
    "coordinate pat rotational 0 0 -3 3 coupled knee patf\n"
    "axis rotation1 0 0 1 pat linear 1 0\naxis rotation2 1 0 0 - constant 0\n"
    "axis rotation3 0 1 0 - constant 0\naxis translation1 1 0 0 pat function pattx\n"
    "axis translation2 0 1 0 - constant 0\naxis translation3 0 0 1 - constant 0\n\n"
    "joint twinjoint thigh twin\nparent_frame 0.03 -0.38 0 0 0 0.2\nchild_frame 0 0 0 0 0 0\n"
    "coordinate twin_q rotational 0 0 -3 3 free\n"
    "axis rotation1 0 0 1 twin_q linear 1 0\naxis rotation2 1 0 0 - constant 0\n"
    "axis rotation3 0 1 0 - constant 0\naxis translation1 1 0 0 twin_q function pattx\n"
    "axis translation2 0 1 0 - constant 0\naxis translation3 0 0 1 - constant 0\n";
static const char *const WRAPS_TXT =
    "cylinder kneecyl thigh 0 -0.4 0 0 0 0 all 0.035 0.12\n"
    "cylinder calfcyl shank -0.03 -0.15 0 0.1 -0.2 0 -x 0.03 0.2\n"
    "cylinder hamcyl thigh -0.07 -0.3 0 0 0 0 all 0.03 0.2\n"
    "sphere hipball ground 0 0.9 0 0 0 0 all 0.04\n";
#define MUSCLE_CORE "max_isometric_force 1000\noptimal_fiber_length 0.1\ntendon_slack_length 0.2\n" \
                    "pennation_angle_at_optimal 0\nmax_contraction_velocity 10\n"
static const char *const MUSCLES_TXT =
    "muscle quad millard2012\n" MUSCLE_CORE
    "point thigh 0.04 -0.15 0\npoint patella 0.03 0.01 0.005\npoint shank 0.035 -0.08 0\n"
    "wrap kneecyl 2 3\n\n"
    "muscle ham millard2012\n" MUSCLE_CORE
    "point ground 0.005 0.96 0.01\npoint shank -0.02 -0.12 0.01\n"
    "wrap hipball -1 -1\nwrap hamcyl -1 -1\n\n"
    "muscle calf millard2012\n" MUSCLE_CORE
    "point thigh -0.02 -0.36 0.005\npoint shank -0.05 -0.3 0\npoint shank 0.005 -0.42 0\n"
    "wrap calfcyl -1 -1\n";

static stance_model *wrap_model(char *dir)
{
    char err[STANCE_ERR_MAX];
    stance_model *m;
    if (!mkdtemp(dir)) return NULL;
    if (tf_write_in(dir, "model.txt", MODEL_TXT) || tf_write_in(dir, "bodies.txt", BODIES_TXT)
        || tf_write_in(dir, "functions.txt", FUNCTIONS_TXT) || tf_write_in(dir, "joints.txt", JOINTS_TXT)
        || tf_write_in(dir, "wraps.txt", WRAPS_TXT) || tf_write_in(dir, "muscles.txt", MUSCLES_TXT))
        return NULL;
    m = stance_model_load(dir, err, sizeof err);
    CHECK_MSG(m != NULL, "%s", err);
    return m;
}

/* pose t of a scan over hip flexion and knee angle (away from the spline's end knots) */
static void pose(const stance_model *m, stance_data *d, int t)
{
    stance_data_init(m, d);
    d->q[0] = -0.3 + 0.1 * (t % 10);
    d->q[1] = 0.02 * (t % 3) - 0.02;
    d->q[2] = 0.01 * (t % 5);
    d->q[3] = -1.85 + 0.13 * (t / 10);
    d->q[4] = 0.2;
    d->qd[0] = 0.7; d->qd[1] = -0.3; d->qd[2] = 0.2; d->qd[3] = -1.1; d->qd[4] = 0.5;
}

static void test_model_paths(const stance_model *m)
{
    stance_data *d = calloc(1, sizeof *d), *e = calloc(1, sizeof *e);
    stance_path_geom *g = malloc(sizeof *g);
    double worst_a = 0, worst_v = 0, worst_p = 0, worst_c = 0, h = 1e-7;
    int t, i, k, ntested = 0;
    static const int plain[3] = { 3, 2, 3 }, wraps[3] = { 1, 2, 1 };
    for (t = 0; t < 100 && ntested < 6; t++) {
        double lmt[STANCE_MAX_MTU], vmt[STANCE_MAX_MTU];
        int all = 1;
        pose(m, d, t);
        stance_kinematics(m, d);
        stance_paths_eval(m, d, g, lmt, vmt);
        /* only poses where every wrap of every muscle acts */
        for (i = 0; i < m->nmtu; i++)
            if (g->npt[i] != plain[i] + 2 * wraps[i]) all = 0;
        if (!all) continue;
        ntested++;
        for (i = 0; i < m->nmtu; i++) {
            double gen[STANCE_MAX_COORD] = { 0 }, v, L, lp, lm;
            double fb[STANCE_MAX_BODY][6], gm[STANCE_MAX_COORD], power, T = 250.0;
            L = stance_path_length(m, d, i, &v, gen);
            if (fabs(L - lmt[i]) > worst_c) worst_c = fabs(L - lmt[i]);
            if (fabs(v - vmt[i]) > worst_c) worst_c = fabs(v - vmt[i]);
            for (k = 0; k < m->nq; k++) {
                memcpy(e, d, sizeof *e);
                e->q[k] += h;
                lp = tp_length_at(m, e, i);
                e->q[k] -= 2 * h;
                lm = tp_length_at(m, e, i);
                if (fabs(-(lp - lm) / (2 * h) - gen[k]) > worst_a) worst_a = fabs(-(lp - lm) / (2 * h) - gen[k]);
            }
            memcpy(e, d, sizeof *e);
            for (k = 0; k < m->nq; k++) e->q[k] = d->q[k] + 1e-6 * d->qd[k];
            lp = tp_length_at(m, e, i);
            for (k = 0; k < m->nq; k++) e->q[k] = d->q[k] - 1e-6 * d->qd[k];
            lm = tp_length_at(m, e, i);
            if (fabs((lp - lm) / 2e-6 - v) > worst_v) worst_v = fabs((lp - lm) / 2e-6 - v);
            /* the power of the path's body forces and moving-point terms is -T dL/dt */
            power = tp_path_power(m, d, i, T, fb, gm);
            if (fabs(power + T * v) > worst_p) worst_p = fabs(power + T * v);
        }
    }
    CHECK_MSG(ntested == 6, "%d poses with every wrap acting, 6 wanted", ntested);
    CHECK_MSG(worst_a < 1e-7, "moment arm vs -dL/dq (central difference): %.3g m", worst_a);
    CHECK_MSG(worst_v < 1e-8, "dL/dt vs difference along the motion: %.3g m/s", worst_v);
    CHECK_MSG(worst_p < 1e-7, "power of the path forces vs -T dL/dt: %.3g W", worst_p);
    CHECK_MSG(worst_c < 1e-12, "all-muscle pass vs per-muscle path: %.3g", worst_c);
    printf("  model with 4 wraps and a coupled patella, %d poses with every wrap acting: moment "
           "arms %.1e m, dL/dt %.1e m/s, power %.1e W (max errors)\n", ntested, worst_a, worst_v,
           worst_p);
    free(g);
    free(d);
    free(e);
}

/* the coupled patella sits where the twin does when the twin's free coordinate is set
 * to the spline of the knee angle, and moves as the twin does at the chain-rule rate */
static void test_coupled_kinematics(const stance_model *m)
{
    stance_data *d = calloc(1, sizeof *d);
    int pat = stance_body_index(m, "patella"), twin = stance_body_index(m, "twin");
    int ck = stance_coord_index(m, "knee"), cp = stance_coord_index(m, "pat");
    int kt = m->coord_dof[stance_coord_index(m, "twin_q")], kk = m->coord_dof[ck];
    double worst = 0, f1, x;
    int t, j;
    CHECK(m->coord_dof[cp] < 0 && m->nq == 5 && m->ncoupled == 1);
    for (t = 0; t < 4; t++) {
        pose(m, d, t);
        /* the spline by hand at the knee angle: the knot-wise cubic is checked elsewhere,
         * here only that the patella follows it: use the twin at f(knee) */
        stance_kinematics(m, d);
        x = d->coord_q[cp];
        {
            double h = 1e-6, qk = d->q[kk];
            d->q[kk] = qk + h; stance_kinematics(m, d); f1 = d->coord_q[cp];
            d->q[kk] = qk - h; stance_kinematics(m, d); f1 = (f1 - d->coord_q[cp]) / (2 * h);
            d->q[kk] = qk;
        }
        d->q[kt] = x;
        d->qd[kt] = f1 * d->qd[kk];
        stance_kinematics(m, d);
        for (j = 0; j < 3; j++) {
            if (fabs(d->xpos[pat][j] - d->xpos[twin][j]) > worst) worst = fabs(d->xpos[pat][j] - d->xpos[twin][j]);
        }
        for (j = 0; j < 9; j++)
            if (fabs(d->xmat[pat][j] - d->xmat[twin][j]) > worst) worst = fabs(d->xmat[pat][j] - d->xmat[twin][j]);
        for (j = 0; j < 6; j++)
            if (fabs(d->v[pat][j] - d->v[twin][j]) > 1e-8 + worst) worst = fabs(d->v[pat][j] - d->v[twin][j]);
    }
    CHECK_MSG(worst < 1e-8, "coupled patella vs twin on a free coordinate: %.3g", worst);
    free(d);
}

/* forward dynamics with the coupled patella vs the same model with the patella's
 * coordinate free, constrained by the coupling: (G^T M G) qdd = G^T (tau - C - M gamma),
 * M and C of the free model by CRBA and RNEA, G = d q_free / d q (f' in the patella's
 * row), gamma = f'' qd_knee^2 */
static void test_coupled_dynamics(const stance_model *m)
{
    stance_model *r = malloc(sizeof *r);
    stance_data *d = calloc(1, sizeof *d), *e = calloc(1, sizeof *e);
    int cp = stance_coord_index(m, "pat"), ck = stance_coord_index(m, "knee"), shank = stance_body_index(m, "shank");
    double worst = 0, scale = 0;
    char err[STANCE_ERR_MAX];
    int t, n, nr, i, j, k, c;
    memcpy(r, m, sizeof *r);
    r->coord_coupled[cp] = 0;
    r->coord_couple_coord[cp] = r->coord_couple_func[cp] = -1;
    CHECK_MSG(stance_model_finalize(r, err, sizeof err) == 0, "%s", err);
    n = m->nq;
    nr = r->nq;
    CHECK(nr == n + 1);
    for (t = 0; t < 4 && nr == n + 1; t++) {
        double G[STANCE_MAX_COORD][STANCE_MAX_COORD], MR[STANCE_MAX_COORD * STANCE_MAX_COORD];
        double CR[STANCE_MAX_COORD], zero[STANCE_MAX_COORD] = { 0 }, gam[STANCE_MAX_COORD] = { 0 };
        double A[STANCE_MAX_COORD * STANCE_MAX_COORD], b[STANCE_MAX_COORD], LU[STANCE_MAX_COORD * STANCE_MAX_COORD];
        double d1, d2, x[STANCE_MAX_COORD], Mg[STANCE_MAX_COORD];
        int piv[STANCE_MAX_COORD];
        pose(m, d, 10 * t + 3);
        for (k = 0; k < n; k++) d->tau[k] = 3.0 * k - 4.0;
        d->fext[shank][0] = 1.5; d->fext[shank][4] = -20.0; d->fext[shank][5] = 7.0;
        CHECK(stance_aba(m, d) == 0);
        /* the free model's state: every coordinate's value and rate as the coupled model has them */
        stance_data_init(r, e);
        for (c = 0; c < r->ncoord; c++)
            if (r->coord_dof[c] >= 0) { e->q[r->coord_dof[c]] = d->coord_q[c]; e->qd[r->coord_dof[c]] = d->coord_qd[c]; }
        memcpy(e->fext, d->fext, sizeof e->fext);
        stance_crba(r, e, MR);
        stance_rnea(r, e, zero, CR);
        stance_fn_eval(m, m->coord_couple_func[cp], d->coord_q[ck], &d1, &d2);
        memset(G, 0, sizeof G);
        for (c = 0; c < m->ncoord; c++)
            if (m->coord_dof[c] >= 0) G[r->coord_dof[c]][m->coord_dof[c]] = 1.0;
        G[r->coord_dof[cp]][m->coord_dof[ck]] = d1;
        gam[r->coord_dof[cp]] = d2 * d->coord_qd[ck] * d->coord_qd[ck];
        for (i = 0; i < nr; i++) {
            Mg[i] = 0;
            for (j = 0; j < nr; j++) Mg[i] += MR[nr * i + j] * gam[j];
        }
        for (i = 0; i < n; i++) {
            /* tau acts on the model's dofs; the patella's coordinate has none */
            b[i] = d->tau[i];
            for (j = 0; j < nr; j++) b[i] -= G[j][i] * (CR[j] + Mg[j]);
            for (k = 0; k < n; k++) {
                double s = 0;
                for (j = 0; j < nr; j++) {
                    int l;
                    for (l = 0; l < nr; l++) s += G[j][i] * MR[nr * j + l] * G[l][k];
                }
                A[n * i + k] = s;
            }
        }
        memcpy(LU, A, sizeof LU);
        CHECK(stance_lu_factor(n, LU, piv) == 0);
        memcpy(x, b, sizeof x);
        stance_lu_solve(n, LU, piv, x);
        for (k = 0; k < n; k++) {
            if (fabs(x[k] - d->qdd[k]) > worst) worst = fabs(x[k] - d->qdd[k]);
            if (fabs(x[k]) > scale) scale = fabs(x[k]);
        }
    }
    CHECK_MSG(worst < 1e-9 * (1 + scale), "coupled forward dynamics vs constrained CRBA/RNEA: %.3g (scale %.3g)",
              worst, scale);
    printf("  forward dynamics with the coupled patella, 4 states: qdd vs the free model's CRBA/RNEA "
           "constrained by the coupling within %.1e rad/s^2 (largest %.1f)\n", worst, scale);
    free(r);
    free(d);
    free(e);
}

static void test_round_trip(const stance_model *m, const char *dir)
{
    static const char *const files[6] = { "model.txt", "bodies.txt", "functions.txt", "joints.txt",
                                          "wraps.txt", "muscles.txt" };
    char d1[600], d2[600], err[STANCE_ERR_MAX], a[700], b[700];
    stance_model *m2;
    int k;
    snprintf(d1, sizeof d1, "%s/w1", dir);
    snprintf(d2, sizeof d2, "%s/w2", dir);
    CHECK_MSG(stance_model_write(m, d1, "test", err, sizeof err) == 0, "%s", err);
    m2 = stance_model_load(d1, err, sizeof err);
    CHECK_MSG(m2 != NULL, "%s", err);
    if (!m2) return;
    CHECK(m2->nwrap == 4 && m2->npwrap == 4 && m2->ncoupled == 1);
    CHECK_MSG(stance_model_write(m2, d2, "test", err, sizeof err) == 0, "%s", err);
    for (k = 0; k < 6; k++) {
        snprintf(a, sizeof a, "%s/%s", d1, files[k]);
        snprintf(b, sizeof b, "%s/%s", d2, files[k]);
        CHECK_MSG(tf_same_file(a, b), "%s differs after write -> load -> write", files[k]);
    }
    CHECK(memcmp(m->wrap_pos, m2->wrap_pos, sizeof m->wrap_pos) == 0);
    CHECK(memcmp(m->pwrap_range, m2->pwrap_range, sizeof m->pwrap_range) == 0);
    stance_model_free(m2);
}

typedef struct {
    int file;              /* 0 wraps.txt, 1 muscles.txt, 2 joints.txt */
    int line;
    const char *text;
    int want_line;         /* 0: no line (the model's own checks) */
    const char *word;
} broken_case;

static void test_broken(void)
{
    static const broken_case cases[] = {
        { 0, 1, "cylinder kneecyl thigh 0 -0.4 0 0 0 0 all 0.035", 1, "expected 11 fields" },
        { 0, 1, "cylinder kneecyl femur 0 -0.4 0 0 0 0 all 0.035 0.12", 1, "unknown body" },
        { 0, 1, "cylinder kneecyl thigh 0 -0.4 0 0 0 0 +w 0.035 0.12", 1, "QUADRANT" },
        { 0, 1, "cylinder kneecyl thigh 0 -0.4 0 0 0 0 +z 0.035 0.12", 1, "across the axis" },
        { 0, 1, "cylinder kneecyl thigh 0 -0.4 0 0 0 0 all -0.035 0.12", 1, "RADIUS must be > 0" },
        { 0, 1, "cylinder kneecyl thigh 0 -0.4 0 0 0 0 all 0.035 0", 1, "LENGTH must be > 0" },
        { 0, 1, "cylinder kneecyl thigh 0 -0.4 0 nan 0 0 all 0.035 0.1", 1, "finite" },
        { 0, 1, "torus kneecyl thigh 0 -0.4 0 0 0 0 all 0.035 0.12", 1, "unknown keyword" },
        { 0, 2, "sphere kneecyl shank 0 0 0 0 0 0 all 0.03", 2, "duplicate" },
        { 1, 10, "wrap nosuch 2 3", 10, "unknown wrap surface" },
        { 1, 10, "wrap kneecyl 3 2", 10, "FIRST 3 must be before LAST 2" },
        { 1, 10, "wrap kneecyl 0 2", 10, "-1 or a path point" },
        { 1, 10, "wrap kneecyl 2", 10, "expected 3 fields" },
        { 1, 10, "wrap kneecyl 2 9", 0, "range 2 9" },
        { 1, 21, "wrap hipball -1 -1", 21, "duplicate wrap surface" },
        { 2, 28, "coordinate pat rotational 0 0 -3 3 coupled kneex patf", 28, "unknown coordinate" },
        { 2, 28, "coordinate pat rotational 0 0 -3 3 coupled knee nof", 28, "unknown function" },
        { 2, 28, "coordinate pat rotational 0 0 -3 3 coupled pat patf", 28, "coupled itself" },
        { 2, 28, "coordinate pat rotational 0 0 -3 3 coupled knee", 28, "9 fields" },
        { 2, 28, "coordinate pat rotational 0 0 -3 3 locked 0 1", 28, "7 or 8 fields" },
    };
    static const char *const names[3] = { "wraps.txt", "muscles.txt", "joints.txt" };
    const char *texts[3] = { WRAPS_TXT, MUSCLES_TXT, JOINTS_TXT };
    char buf[8192], err[STANCE_ERR_MAX], want[700];
    int k, n = (int)(sizeof cases / sizeof cases[0]);
    for (k = 0; k < n; k++) {
        char dir[] = "/tmp/stance_wrapbad_XXXXXX", cmd[700];
        const broken_case *c = &cases[k];
        stance_model *m;
        int f;
        if (!mkdtemp(dir)) { CHECK_MSG(0, "mkdtemp"); return; }
        tf_write_in(dir, "model.txt", MODEL_TXT);
        tf_write_in(dir, "bodies.txt", BODIES_TXT);
        tf_write_in(dir, "functions.txt", FUNCTIONS_TXT);
        for (f = 0; f < 3; f++) {
            if (f == c->file) {
                tf_replace_line(texts[f], c->line, c->text, buf, sizeof buf);
                tf_write_in(dir, names[f], buf);
            } else {
                tf_write_in(dir, names[f], texts[f]);
            }
        }
        err[0] = '\0';
        m = stance_model_load(dir, err, sizeof err);
        CHECK_MSG(m == NULL, "case %d: loaded, expected an error", k);
        stance_model_free(m);
        if (c->want_line) {
            snprintf(want, sizeof want, "%s/%s:%d: ", dir, names[c->file], c->want_line);
            CHECK_MSG(strstr(err, want) == err, "case %d: want \"%s\" first in: %s", k, want, err);
        }
        CHECK_MSG(strstr(err, c->word) != NULL, "case %d: want \"%s\" in: %s", k, c->word, err);
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
        if (system(cmd) != 0) fprintf(stderr, "could not remove %s\n", dir);
    }
}

int main(void)
{
    char dir[] = "/tmp/stance_wrap_XXXXXX";
    stance_model *m;
    test_cylinder_closed_form();
    test_cylinder_brute_force();
    test_sphere();
    test_inactive_and_quadrants();
    test_quadrant_side();
    test_broken();
    m = wrap_model(dir);
    if (m) {
        test_model_paths(m);
        test_coupled_kinematics(m);
        test_coupled_dynamics(m);
        test_round_trip(m, dir);
        stance_model_free(m);
    }
    {
        char cmd[700];
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
        if (system(cmd) != 0) fprintf(stderr, "could not remove %s\n", dir);
    }
    return check_report("test_wrap");
}
