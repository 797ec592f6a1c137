/* Tests of the OpenSim function kinds of include/stance/model/function.h against closed
 * forms, finite differences and the conditions that define them: PiecewiseLinear-
 * and PiecewiseConstantFunction (inside, at knots along OpenSim's search path, beyond
 * the ends), PolynomialFunction, GCVSpline (the natural spline of degree 2m - 1: knots
 * met, derivatives 0 .. 2m-2 continuous, derivatives m .. 2m-2 zero at the ends,
 * polynomials of degree < m reproduced, the natural cubic for m = 2, degree m - 1
 * beyond the ends), nested multipliers, SimmSpline at its end knots; then a small
 * .osim using every kind through import, the model folder written and read back bit
 * for bit, and an unsupported kind refused with its element and line. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "files.h"
#include "fixture.h"
#include "stance/import/osim.h"
#include "stance/import/osim_export.h"
#include "stance/math/nspline.h"
#include "stance/math/spline.h"
#include "stance/model/function.h"

static char tmpdir[64];

static int knotted(stance_model *m, const char *name, int type, int n, const double *x,
                   const double *y)
{
    int f = fx_spline(m, name, n, x, y);
    m->func_type[f] = type;
    return f;
}

/* central differences of f at v: first and second derivative */
static void fd(const stance_model *m, int f, double v, double h, double *g1, double *g2)
{
    double p = stance_fn_eval(m, f, v + h, NULL, NULL), q = stance_fn_eval(m, f, v - h, NULL, NULL);
    double c = stance_fn_eval(m, f, v, NULL, NULL);
    *g1 = (p - q) / (2 * h);
    *g2 = (p - 2 * c + q) / (h * h);
}

static void test_piecewise_linear(void)
{
    static const double x[4] = { -1, 0, 0.5, 2 }, y[4] = { 1, 3, 2, 2.6 };
    char err[STANCE_ERR_MAX];
    stance_model *m = calloc(1, sizeof *m);
    double d1, d2, v;
    int f = knotted(m, "pl", STANCE_FN_PIECEWISE_LINEAR, 4, x, y), g, i;
    CHECK_MSG(stance_fn_fit(m, f, err, sizeof err) == 0, "%s", err);
    /* inside: the chord of the segment */
    for (i = 0; i < 3; i++) {
        double s = (y[i + 1] - y[i]) / (x[i + 1] - x[i]), t = x[i] + 0.3 * (x[i + 1] - x[i]), g1, g2;
        CHECK_NEAR(stance_fn_eval(m, f, t, &d1, &d2), y[i] + s * (t - x[i]), 1e-15);
        CHECK_NEAR(d1, s, 1e-15);
        CHECK_NEAR(d2, 0.0, 0.0);
        fd(m, f, t, 1e-6, &g1, &g2);
        CHECK_NEAR(g1, d1, 1e-8);
    }
    /* at the knots: their values; beyond the ends: the end segments' lines */
    for (i = 0; i < 4; i++) CHECK_NEAR(stance_fn_eval(m, f, x[i], NULL, NULL), y[i], 1e-15);
    CHECK_NEAR(stance_fn_eval(m, f, -3, &d1, NULL), 1 + 2 * -2, 1e-15);
    CHECK_NEAR(d1, 2.0, 0.0);
    CHECK_NEAR(stance_fn_eval(m, f, 3, &d1, NULL), 2.6 + 0.4 * 1, 1e-15);
    CHECK_NEAR(d1, 0.4, 1e-15);
    /* within 2e-13 of an end knot: that knot's value (OpenSim's round-off test) */
    CHECK(stance_fn_eval(m, f, 2 - 1e-13, NULL, NULL) == 2.6);
    /* one knot: a constant */
    g = knotted(m, "one", STANCE_FN_PIECEWISE_LINEAR, 1, x + 1, y + 1);
    CHECK(stance_fn_fit(m, g, err, sizeof err) == 0);
    v = stance_fn_eval(m, g, 7, &d1, &d2);
    CHECK(v == 3 && d1 == 0 && d2 == 0);
    free(m);
}

static void test_piecewise_constant(void)
{
    static const double x[5] = { 0, 1, 2, 3, 4 }, y[5] = { 10, 11, 12, 13, 14 };
    char err[STANCE_ERR_MAX];
    stance_model *m = calloc(1, sizeof *m);
    double d1, d2;
    int f = knotted(m, "pc", STANCE_FN_PIECEWISE_CONSTANT, 5, x, y);
    CHECK(stance_fn_fit(m, f, err, sizeof err) == 0);
    CHECK(stance_fn_eval(m, f, 0.5, &d1, &d2) == 10 && d1 == 0 && d2 == 0);
    CHECK(stance_fn_eval(m, f, 2.7, NULL, NULL) == 12);
    CHECK(stance_fn_eval(m, f, 3.999, NULL, NULL) == 13);
    CHECK(stance_fn_eval(m, f, -5, NULL, NULL) == 10);
    CHECK(stance_fn_eval(m, f, 9, NULL, NULL) == 14);
    CHECK(stance_fn_eval(m, f, 4, NULL, NULL) == 14);
    /* at interior knots, the interval OpenSim's bisection meets first (i = 0, j = 5:
     * k = 2, then k = 1 for x = 1, which lies in [x_1, x_2]; x = 3 lies in [x_2, x_3]) */
    CHECK(stance_fn_eval(m, f, 1, NULL, NULL) == 11);
    CHECK(stance_fn_eval(m, f, 3, NULL, NULL) == 12);
    CHECK(stance_fn_eval(m, f, 2, NULL, NULL) == 12);
    free(m);
}

static int polynomial(stance_model *m, const char *name, int n, const double *c)
{
    int f = fx_func(m, name, STANCE_FN_POLYNOMIAL, 0, 0), i;
    m->func_coefadr[f] = m->nfcoef;
    m->func_ncoef[f] = n;
    for (i = 0; i < n; i++) m->fcoef[m->nfcoef++] = c[i];
    return f;
}

static void test_polynomial(void)
{
    static const double c[4] = { 2, 0, -1, 0.5 }, one[1] = { 1.25 };
    char err[STANCE_ERR_MAX];
    stance_model *m = calloc(1, sizeof *m);
    double d1, d2, v, t, g1, g2;
    int f = polynomial(m, "p", 4, c), g;
    CHECK(stance_fn_fit(m, f, err, sizeof err) == 0);
    for (t = -2; t <= 2; t += 0.37) {
        v = stance_fn_eval(m, f, t, &d1, &d2);
        CHECK_NEAR(v, 2 * t * t * t - t + 0.5, 1e-13);
        CHECK_NEAR(d1, 6 * t * t - 1, 1e-13);
        CHECK_NEAR(d2, 12 * t, 1e-13);
        fd(m, f, t, 1e-4, &g1, &g2);
        CHECK_NEAR(g1, d1, 1e-7);
        CHECK_NEAR(g2, d2, 1e-5);
    }
    g = polynomial(m, "q", 1, one);
    CHECK(stance_fn_fit(m, g, err, sizeof err) == 0);
    v = stance_fn_eval(m, g, 3, &d1, &d2);
    CHECK(v == 1.25 && d1 == 0 && d2 == 0);
    m->func_ncoef[g] = 0;
    CHECK(stance_fn_fit(m, g, err, sizeof err) != 0 && strstr(err, "at least one coefficient"));
    free(m);
}

/* the j-th derivative of the polynomial y + sum_k e_k dx^k at dx */
static double taylor_deriv(double y, const double *e, int K, int j, double dx)
{
    double s = 0.0;
    int k, i;
    for (k = j; k <= K; k++) {
        double c = k == 0 ? y : e[k - 1];
        for (i = 0; i < j; i++) c *= k - i;
        s += c * pow(dx, k - j);
    }
    if (j == 0 && K < 0) s = y;
    return s;
}

static int gcv(stance_model *m, const char *name, int half, int n, const double *x, const double *y,
               char *err)
{
    int f = knotted(m, name, STANCE_FN_GCV_SPLINE, n, x, y);
    m->func_order[f] = half;
    return stance_fn_fit(m, f, err, STANCE_ERR_MAX) == 0 ? f : -1;
}

/* the defining conditions of the natural spline of half order h through the data */
static void check_natural(int h, int n, const double *x, const double *y)
{
    char err[STANCE_ERR_MAX];
    stance_model *m = calloc(1, sizeof *m);
    int f = gcv(m, "g", h, n, x, y, err), K = 2 * h - 1, i, j;
    const double *e;
    double scale = 0.0;
    CHECK_MSG(f >= 0, "%s", err);
    if (f < 0) { free(m); return; }
    e = m->fcoef + m->func_coefadr[f];
    for (i = 0; i < n; i++) {
        CHECK_NEAR(stance_fn_eval(m, f, x[i], NULL, NULL), y[i], 1e-12);
        if (fabs(y[i]) > scale) scale = fabs(y[i]);
    }
    /* derivatives 0 .. 2h-2 continuous at the interior knots; the last interval's right
     * end meets the last knot's value and its continuation */
    for (i = 0; i + 1 < n; i++) {
        double dx = x[i + 1] - x[i];
        for (j = 0; j <= 2 * h - 2; j++) {
            double left = taylor_deriv(y[i], e + i * K, K, j, dx);
            double right = taylor_deriv(y[i + 1], e + (i + 1) * K, i + 1 == n - 1 ? h - 1 : K, j, 0.0);
            CHECK_MSG(fabs(left - right) <= 1e-8 * (1 + fabs(left)) * pow(1 + 1 / dx, j),
                      "h %d knot %d derivative %d: %.17g vs %.17g", h, i + 1, j, left, right);
        }
    }
    /* natural end conditions */
    for (j = h; j <= 2 * h - 2; j++) {
        double a = taylor_deriv(y[0], e, K, j, 0.0);
        double b = taylor_deriv(y[n - 2], e + (n - 2) * K, K, j, x[n - 1] - x[n - 2]);
        CHECK_MSG(fabs(a) <= 1e-7 * (1 + scale) && fabs(b) <= 1e-7 * (1 + scale),
                  "h %d end derivative %d: %.3g %.3g", h, j, a, b);
    }
    /* finite differences inside and beyond the ends */
    {
        double pts[5] = { x[0] - 0.7, 0.5 * (x[0] + x[1]), 0.3 * x[1] + 0.7 * x[2],
                          0.5 * (x[n - 2] + x[n - 1]), x[n - 1] + 0.9 };
        for (i = 0; i < 5; i++) {
            double d1, d2, g1, g2;
            stance_fn_eval(m, f, pts[i], &d1, &d2);
            fd(m, f, pts[i], 1e-4, &g1, &g2);
            CHECK_MSG(fabs(g1 - d1) <= 1e-6 * (1 + fabs(d1)), "h %d at %g: d1 %.10g fd %.10g", h, pts[i], d1, g1);
            CHECK_MSG(fabs(g2 - d2) <= 1e-4 * (1 + fabs(d2)), "h %d at %g: d2 %.10g fd %.10g", h, pts[i], d2, g2);
        }
    }
    /* beyond the ends a polynomial of degree h - 1: derivative h - 1 constant there */
    if (h >= 1) {
        double a1, a2, b1, b2;
        stance_fn_eval(m, f, x[n - 1] + 0.5, &a1, &a2);
        stance_fn_eval(m, f, x[n - 1] + 3.0, &b1, &b2);
        if (h == 1) CHECK(a1 == 0 && b1 == 0 && stance_fn_eval(m, f, x[n - 1] + 9, NULL, NULL) == y[n - 1]);
        if (h == 2) { CHECK_NEAR(a1, b1, 1e-12); CHECK(a2 == 0 && b2 == 0); }
        if (h == 3) CHECK_NEAR(a2, b2, 1e-10);
        stance_fn_eval(m, f, x[0] - 0.5, &a1, &a2);
        stance_fn_eval(m, f, x[0] - 3.0, &b1, &b2);
        if (h == 2) CHECK_NEAR(a1, b1, 1e-12);
        if (h == 3) CHECK_NEAR(a2, b2, 1e-10);
    }
    free(m);
}

static void test_gcv(void)
{
    static const double x[8] = { -1.0, -0.6, -0.1, 0.3, 0.35, 1.0, 1.6, 2.5 };
    static const double y[8] = { 0.2, -0.4, 0.1, 0.8, 0.75, -0.3, 0.0, 0.5 };
    char err[STANCE_ERR_MAX];
    stance_model *m = calloc(1, sizeof *m);
    double q[8], d1, d2, t;
    int h, f, g, i;
    for (h = 1; h <= 4; h++) check_natural(h, 8, x, y);
    check_natural(3, 6, x, y);   /* the fewest knots a quintic takes */
    /* m = 1: the broken line, constant beyond the ends */
    f = gcv(m, "g1", 1, 8, x, y, err);
    CHECK_MSG(f >= 0, "%s", err);
    CHECK_NEAR(stance_fn_eval(m, f, 0.2, &d1, &d2), 0.1 + 0.7 * 0.3 / 0.4, 1e-14);
    CHECK_NEAR(d1, 0.7 / 0.4, 1e-13);
    CHECK(stance_fn_eval(m, f, -4, &d1, NULL) == 0.2 && d1 == 0);
    /* m = 2: the natural cubic spline of the tridiagonal solve */
    f = gcv(m, "g2", 2, 8, x, y, err);
    g = knotted(m, "nat", STANCE_FN_NATURAL_SPLINE, 8, x, y);
    CHECK(f >= 0 && stance_fn_fit(m, g, err, sizeof err) == 0);
    for (t = -1.5; t < 3.0; t += 0.13) {
        double a1, a2, b1, b2;
        CHECK_NEAR(stance_fn_eval(m, f, t, &a1, &a2), stance_fn_eval(m, g, t, &b1, &b2), 1e-12);
        CHECK_NEAR(a1, b1, 1e-11);
        CHECK_NEAR(a2, b2, 1e-10);
    }
    /* polynomials of degree < m are reproduced, beyond the ends too */
    for (i = 0; i < 8; i++) q[i] = 0.3 - 1.1 * x[i] + 0.45 * x[i] * x[i];
    f = gcv(m, "g3", 3, 8, x, q, err);
    CHECK(f >= 0);
    for (t = -3; t < 5; t += 0.41) {
        CHECK_NEAR(stance_fn_eval(m, f, t, &d1, &d2), 0.3 - 1.1 * t + 0.45 * t * t, 1e-11);
        CHECK_NEAR(d1, -1.1 + 0.9 * t, 1e-10);
        CHECK_NEAR(d2, 0.9, 1e-9);
    }
    for (i = 0; i < 8; i++) q[i] = 1 - x[i] + 0.5 * x[i] * x[i] * x[i];
    f = gcv(m, "g4", 4, 8, x, q, err);
    CHECK(f >= 0);
    for (t = -3; t < 5; t += 0.41) CHECK_NEAR(stance_fn_eval(m, f, t, NULL, NULL), 1 - t + 0.5 * t * t * t, 1e-9);
    /* fewer than 2m knots, a half order out of range */
    CHECK(gcv(m, "few", 3, 5, x, y, err) < 0 && strstr(err, "at least 6 knots"));
    CHECK(gcv(m, "ho", 5, 8, x, y, err) < 0 && strstr(err, "half order"));
    free(m);
}

static void test_multiplier_nesting_and_ends(void)
{
    static const double x[5] = { -2, -1, 0, 0.5, 1.5 }, y[5] = { 0.1, -0.2, 0.3, 0.0, 0.4 };
    char err[STANCE_ERR_MAX];
    stance_model *m = calloc(1, sizeof *m);
    double d1, d2, b1, b2, v, t;
    int s = knotted(m, "s", STANCE_FN_SIMM_SPLINE, 5, x, y), m1, m2, c, mc;
    CHECK(stance_fn_fit(m, s, err, sizeof err) == 0);
    m1 = fx_func(m, "m1", STANCE_FN_MULTIPLIER, 1.5, 0);
    m->func_base[m1] = s;
    m2 = fx_func(m, "m2", STANCE_FN_MULTIPLIER, -0.25, 0);
    m->func_base[m2] = m1;
    for (t = -3; t < 2.5; t += 0.3) {
        v = stance_fn_eval(m, m2, t, &d1, &d2);
        CHECK_NEAR(v, -0.25 * 1.5 * stance_fn_eval(m, s, t, &b1, &b2), 1e-15);
        CHECK_NEAR(d1, -0.375 * b1, 1e-15);
        CHECK_NEAR(d2, -0.375 * b2, 1e-15);
    }
    c = fx_func(m, "c", STANCE_FN_CONSTANT, 0.02, 0);
    mc = fx_func(m, "mc", STANCE_FN_MULTIPLIER, 1.1, 0);
    m->func_base[mc] = c;
    CHECK(stance_fn_is_constant(m, c) && stance_fn_is_constant(m, mc) && !stance_fn_is_constant(m, m2));
    CHECK(stance_fn_eval(m, mc, 5, &d1, &d2) == 0.02 * 1.1 && d1 == 0 && d2 == 0);
    /* SimmSpline at its end knots (OpenSim: the knot's value, the end slope, the end
     * curvature) agrees with the limit from inside */
    {
        double e1, e2;
        v = stance_fn_eval(m, s, 1.5 - 1e-13, &d1, &d2);
        CHECK(v == 0.4);
        stance_fn_eval(m, s, 1.5 - 1e-9, &e1, &e2);
        CHECK_NEAR(d1, e1, 1e-7);
        CHECK_NEAR(d2, e2, 1e-6);
        v = stance_fn_eval(m, s, -2 + 1e-13, &d1, &d2);
        CHECK(v == 0.1);
        stance_fn_eval(m, s, -2 + 1e-9, &e1, &e2);
        CHECK_NEAR(d2, e2, 1e-6);
    }
    free(m);
}

/* ------------------------------------------------------ through an .osim */

static const char *const osim_head =
    "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n"
    "<OpenSimDocument Version=\"40000\">\n"
    "<Model name=\"fn\">\n"
    "  <gravity>0 -9.81 0</gravity>\n"
    "  <BodySet><objects>\n"
    "    <Body name=\"a\"><mass>2</mass><mass_center>0 -0.1 0</mass_center><inertia>0.1 0.1 0.1 0 0 0</inertia></Body>\n"
    "    <Body name=\"b\"><mass>1</mass><mass_center>0 -0.1 0</mass_center><inertia>0.1 0.1 0.1 0 0 0</inertia></Body>\n"
    "  </objects></BodySet>\n"
    "  <JointSet><objects>\n"
    "    <CustomJoint name=\"ja\">\n"
    "      <socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/a</socket_child_frame>\n"
    "      <coordinates><Coordinate name=\"qa\"><range>-1 1</range></Coordinate></coordinates>\n"
    "      <SpatialTransform>\n"
    "        <TransformAxis name=\"rotation1\"><coordinates>qa</coordinates><axis>0 0 1</axis>\n"
    "          <GCVSpline name=\"function\"><half_order>3</half_order><error_variance>0</error_variance>"
    "<x>-1 -0.5 -0.2 0.1 0.4 0.7 1</x><y>-0.9 -0.45 -0.2 0.12 0.38 0.71 0.95</y>"
    "<weights>1 1 1 1 1 1 1</weights><coefficients>0 0 0 0 0 0 0</coefficients></GCVSpline></TransformAxis>\n"
    "        <TransformAxis name=\"rotation2\"><coordinates>qa</coordinates><axis>1 0 0</axis>\n"
    "          <PolynomialFunction name=\"function\"><coefficients>0.3 -0.1 0.05</coefficients></PolynomialFunction></TransformAxis>\n"
    "        <TransformAxis name=\"rotation3\"><coordinates>qa</coordinates><axis>0 1 0</axis>\n"
    "          <PiecewiseLinearFunction name=\"function\"><x>-1 0 1</x><y>0.1 -0.05 0.2</y></PiecewiseLinearFunction></TransformAxis>\n"
    "        <TransformAxis name=\"translation1\"><coordinates>qa</coordinates><axis>1 0 0</axis>\n"
    "          <MultiplierFunction name=\"function\"><function><MultiplierFunction><function>"
    "<SimmSpline><x>-1 -0.3 0.2 1</x><y>0.01 0.02 0.0 -0.01</y></SimmSpline></function><scale>1.2</scale>"
    "</MultiplierFunction></function><scale>0.9</scale></MultiplierFunction></TransformAxis>\n"
    "        <TransformAxis name=\"translation2\"><coordinates>qa</coordinates><axis>0 1 0</axis>\n"
    "          <PiecewiseConstantFunction name=\"function\"><x>-1 0 1</x><y>0.5 0.6 0.7</y></PiecewiseConstantFunction></TransformAxis>\n"
    "        <TransformAxis name=\"translation3\"><coordinates></coordinates><axis>0 0 1</axis>\n"
    "          <MultiplierFunction name=\"function\"><function><Constant><value>0.03</value></Constant></function>"
    "<scale>1.07</scale></MultiplierFunction></TransformAxis>\n"
    "      </SpatialTransform>\n"
    "    </CustomJoint>\n"
    "    <CustomJoint name=\"jb\">\n"
    "      <socket_parent_frame>/bodyset/a</socket_parent_frame><socket_child_frame>/bodyset/b</socket_child_frame>\n"
    "      <coordinates><Coordinate name=\"qb\"><range>-1 1</range></Coordinate></coordinates>\n"
    "      <SpatialTransform>\n"
    "        <TransformAxis name=\"rotation1\"><coordinates>qb</coordinates><axis>0 0 1</axis></TransformAxis>\n"
    "        <TransformAxis name=\"rotation2\"><axis>1 0 0</axis></TransformAxis>\n"
    "        <TransformAxis name=\"rotation3\"><axis>0 1 0</axis></TransformAxis>\n"
    "        <TransformAxis name=\"translation1\"><coordinates>qb</coordinates><axis>1 0 0</axis>\n"
    "          <NaturalCubicSpline name=\"function\"><x>-1 0 0.5 1</x><y>0 0.01 0.03 0.02</y></NaturalCubicSpline></TransformAxis>\n"
    "        <TransformAxis name=\"translation2\"><coordinates>qb</coordinates><axis>0 1 0</axis>\n"
    "          <GCVSpline name=\"function\"><half_order>2</half_order><x>-1 -0.2 0.3 1</x><y>-0.4 -0.41 -0.43 -0.42</y></GCVSpline></TransformAxis>\n"
    "        <TransformAxis name=\"translation3\"><axis>0 0 1</axis></TransformAxis>\n"
    "      </SpatialTransform>\n"
    "    </CustomJoint>\n"
    "  </objects></JointSet>\n"
    "</Model>\n"
    "</OpenSimDocument>\n";

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (!f || fputs(text, f) < 0 || fclose(f) != 0) {
        perror(path);
        exit(2);
    }
}

static char *replace(const char *s, const char *old, const char *new_)
{
    const char *at = strstr(s, old);
    char *r;
    if (!at) { fprintf(stderr, "replace: '%s' not found\n", old); exit(2); }
    r = malloc(strlen(s) - strlen(old) + strlen(new_) + 1);
    if (!r) exit(2);
    memcpy(r, s, (size_t)(at - s));
    strcpy(r + (at - s), new_);
    strcat(r, at + strlen(old));
    return r;
}

static int import_text(const char *text, stance_model *m, char *err)
{
    char p[128];
    int rc;
    snprintf(p, sizeof p, "%s/f.osim", tmpdir);
    write_text(p, text);
    rc = stance_osim_import(p, NULL, m, err, STANCE_ERR_MAX);
    remove(p);
    return rc;
}

/* the named functions of two models are the same, bit for bit, wherever they sit */
static int same_functions(const stance_model *a, const stance_model *b)
{
    int f, n = 0, i;
    for (f = 0; f < a->nfunc; f++) {
        int g, ka, kb;
        if (!a->func_name[f][0]) continue;
        n++;
        g = stance_func_index(b, a->func_name[f]);
        if (g < 0 || a->func_type[f] != b->func_type[g] || memcmp(&a->func_a[f], &b->func_a[g], sizeof(double))
            || memcmp(&a->func_b[f], &b->func_b[g], sizeof(double)) || a->func_nknot[f] != b->func_nknot[g]
            || a->func_order[f] != b->func_order[g] || a->func_ncoef[f] != b->func_ncoef[g])
            return 0;
        if ((a->func_base[f] >= 0) != (b->func_base[g] >= 0)
            || (a->func_base[f] >= 0 && strcmp(a->func_name[a->func_base[f]], b->func_name[b->func_base[g]])))
            return 0;
        ka = a->func_knotadr[f];
        kb = b->func_knotadr[g];
        for (i = 0; i < a->func_nknot[f]; i++)
            if (memcmp(&a->knot_x[ka + i], &b->knot_x[kb + i], sizeof(double))
                || memcmp(&a->knot_y[ka + i], &b->knot_y[kb + i], sizeof(double))
                || memcmp(&a->knot_b[ka + i], &b->knot_b[kb + i], sizeof(double))
                || memcmp(&a->knot_c[ka + i], &b->knot_c[kb + i], sizeof(double))
                || memcmp(&a->knot_d[ka + i], &b->knot_d[kb + i], sizeof(double)))
                return 0;
        for (i = 0; i < a->func_ncoef[f]; i++)
            if (memcmp(&a->fcoef[a->func_coefadr[f] + i], &b->fcoef[b->func_coefadr[g] + i], sizeof(double)))
                return 0;
    }
    for (f = 0; f < b->nfunc; f++) n -= b->func_name[f][0] != 0;
    return n == 0;
}

/* the axis functions of two models give the same bits at t */
static int same_axes(const stance_model *a, const stance_model *b, double t)
{
    int j, k;
    for (j = 1; j < a->nbody; j++)
        for (k = 0; k < 6; k++) {
            double a1, a2, b1, b2;
            double va = stance_fn_eval(a, a->jnt_axis_func[j][k], t, &a1, &a2);
            double vb = stance_fn_eval(b, b->jnt_axis_func[j][k], t, &b1, &b2);
            if (memcmp(&va, &vb, sizeof va) || memcmp(&a1, &b1, sizeof a1) || memcmp(&a2, &b2, sizeof a2))
                return 0;
        }
    return 1;
}

/* remove the files of a written model folder, then the folder */
static void remove_folder(const char *dir)
{
    static const char *const files[7] = { "model.txt", "bodies.txt", "functions.txt", "joints.txt",
                                           "muscles.txt", "limits.txt", "params/README.md" };
    char p[256];
    int k;
    for (k = 0; k < 7; k++) {
        snprintf(p, sizeof p, "%s/%s", dir, files[k]);
        remove(p);
    }
    snprintf(p, sizeof p, "%s/params", dir);
    rmdir(p);
    rmdir(dir);
}

static void test_osim_round_trip(void)
{
    static const char *const files[4] = { "model.txt", "bodies.txt", "functions.txt", "joints.txt" };
    char err[STANCE_ERR_MAX], dir[128], dir2[128], p[256], q[256];
    stance_model *m = calloc(1, sizeof *m), *l = NULL;
    int rc = import_text(osim_head, m, err), f, k;
    double t, d1, d2;
    CHECK_MSG(rc == 0, "%s", err);
    if (rc) { free(m); return; }
    CHECK(m->nbody == 3);
    /* the kinds as the file says */
    f = stance_func_index(m, "ja.rotation1");
    CHECK(f >= 0 && m->func_type[f] == STANCE_FN_GCV_SPLINE && m->func_order[f] == 3 && m->func_nknot[f] == 7);
    f = stance_func_index(m, "ja.rotation2");
    CHECK(f >= 0 && m->func_type[f] == STANCE_FN_POLYNOMIAL);
    CHECK_NEAR(stance_fn_eval(m, f, 0.5, &d1, &d2), 0.3 * 0.25 - 0.05 + 0.05, 1e-15);
    CHECK_NEAR(d1, 0.6 * 0.5 - 0.1, 1e-15);
    f = stance_func_index(m, "ja.rotation3");
    CHECK(f >= 0 && m->func_type[f] == STANCE_FN_PIECEWISE_LINEAR);
    CHECK_NEAR(stance_fn_eval(m, f, 0.5, NULL, NULL), 0.075, 1e-15);
    f = stance_func_index(m, "ja.translation1");
    CHECK(f >= 0 && m->func_type[f] == STANCE_FN_MULTIPLIER && m->func_a[f] == 0.9);
    if (f >= 0) {
        int b1 = m->func_base[f], b2 = b1 >= 0 ? m->func_base[b1] : -1;
        CHECK(b1 >= 0 && m->func_type[b1] == STANCE_FN_MULTIPLIER && m->func_a[b1] == 1.2
              && !strcmp(m->func_name[b1], "ja.translation1.base"));
        CHECK(b2 >= 0 && m->func_type[b2] == STANCE_FN_SIMM_SPLINE
              && !strcmp(m->func_name[b2], "ja.translation1.base.base"));
        CHECK_NEAR(stance_fn_eval(m, f, 0.2, NULL, NULL), 0.9 * 1.2 * 0.0, 1e-17);
        CHECK_NEAR(stance_fn_eval(m, f, -0.3, NULL, NULL), 0.9 * (1.2 * 0.02), 1e-17);
    }
    f = stance_func_index(m, "ja.translation2");
    CHECK(f >= 0 && m->func_type[f] == STANCE_FN_PIECEWISE_CONSTANT
          && stance_fn_eval(m, f, 0.5, NULL, NULL) == 0.6);
    f = m->jnt_axis_func[1][5];
    CHECK(f >= 0 && m->jnt_axis_coord[1][5] == -1 && m->func_type[f] == STANCE_FN_MULTIPLIER
          && stance_fn_eval(m, f, 0, NULL, NULL) == 1.07 * 0.03);
    f = stance_func_index(m, "jb.translation1");
    CHECK(f >= 0 && m->func_type[f] == STANCE_FN_SIMM_SPLINE);   /* OpenSim's reading */
    f = stance_func_index(m, "jb.translation2");
    CHECK(f >= 0 && m->func_type[f] == STANCE_FN_GCV_SPLINE && m->func_order[f] == 2);
    /* the folder holds every kind: written, read back bit for bit, written again the same */
    snprintf(dir, sizeof dir, "%s/m1", tmpdir);
    snprintf(dir2, sizeof dir2, "%s/m2", tmpdir);
    rc = stance_model_write(m, dir, "test", err, sizeof err);
    CHECK_MSG(rc == 0, "%s", err);
    if (rc == 0) l = stance_model_load(dir, err, sizeof err);
    CHECK_MSG(l != NULL, "%s", err);
    if (l) {
        CHECK(same_functions(m, l) && same_functions(l, m));
        for (t = -1.3; t < 1.4; t += 0.07)
            if (!same_axes(m, l, t)) CHECK_MSG(0, "an axis function at %g differs after the round trip", t);
        CHECK(stance_model_write(l, dir2, "test", err, sizeof err) == 0);
        for (k = 0; k < 4; k++) {
            char *a, *b;
            snprintf(p, sizeof p, "%s/%s", dir, files[k]);
            snprintf(q, sizeof q, "%s/%s", dir2, files[k]);
            a = tf_slurp(p);
            b = tf_slurp(q);
            CHECK_MSG(a && b && !strcmp(a, b), "%s and %s differ", p, q);
            if (k == 2 && a)
                CHECK(strstr(a, "gcv_spline 3") && strstr(a, "polynomial") && strstr(a, "piecewise_linear")
                      && strstr(a, "piecewise_constant") && strstr(a, "coefficient 0.3"));
            free(a);
            free(b);
        }
        stance_model_free(l);
    }
    remove_folder(dir);
    remove_folder(dir2);
    /* and through stance export-osim: every kind comes back the same */
    {
        char path[160];
        FILE *fo;
        stance_model *e = calloc(1, sizeof *e);
        snprintf(path, sizeof path, "%s/e.osim", tmpdir);
        fo = fopen(path, "w");
        rc = fo ? stance_osim_export(m, NULL, fo, err, sizeof err) : -1;
        if (fo) fclose(fo);
        CHECK_MSG(rc == 0, "export: %s", err);
        if (rc == 0) rc = stance_osim_import(path, NULL, e, err, sizeof err);
        CHECK_MSG(rc == 0, "import of the export: %s", err);
        if (rc == 0) {
            CHECK(same_functions(m, e) && same_functions(e, m));
            for (t = -1.3; t < 1.4; t += 0.07)
                if (!same_axes(m, e, t)) CHECK_MSG(0, "an axis function at %g differs after export and import", t);
        }
        remove(path);
        free(e);
    }
    free(m);
}

/* import fails with "FILE:LINE: ..." naming `what`, LINE the line of `mark` */
static void osim_bad(const char *old, const char *new_, const char *what)
{
    char err[STANCE_ERR_MAX], pre[160];
    char *t = replace(osim_head, old, new_);
    stance_model *m = calloc(1, sizeof *m);
    const char *at = strstr(t, new_), *s;
    int line = 1, rc;
    for (s = t; s < at; s++) line += *s == '\n';
    rc = import_text(t, m, err);
    snprintf(pre, sizeof pre, "%s/f.osim:%d:", tmpdir, line);
    CHECK_MSG(rc != 0, "accepted (expected '%s')", what);
    CHECK_MSG(!strncmp(err, pre, strlen(pre)) && strstr(err, what), "expected '%s...%s', got '%s'", pre,
              what, err);
    free(m);
    free(t);
}

static void test_osim_errors(void)
{
    osim_bad("<PiecewiseConstantFunction name=\"function\"><x>-1 0 1</x><y>0.5 0.6 0.7</y></PiecewiseConstantFunction>",
             "<Sine name=\"function\"><amplitude>1</amplitude></Sine>", "unsupported function type <Sine name=\"function\">");
    osim_bad("<PolynomialFunction name=\"function\"><coefficients>0.3 -0.1 0.05</coefficients></PolynomialFunction>",
             "<StepFunction name=\"function\" />", "unsupported function type <StepFunction");
    osim_bad("<half_order>3</half_order><error_variance>0</error_variance>",
             "<half_order>3</half_order><error_variance>-1</error_variance>", "only 0 is supported");
    osim_bad("<half_order>3</half_order>", "<half_order>5</half_order>", "half_order");
    osim_bad("<half_order>2</half_order><x>-1 -0.2 0.3 1</x>", "<half_order>3</half_order><x>-1 -0.2 0.3 1</x>",
             "at least 6 knots");
    osim_bad("<Constant><value>0.03</value></Constant></function>",
             "<LinearFunction><coefficients>1 0</coefficients></LinearFunction></function>",
             "must have a Constant function");
}

int main(void)
{
    strcpy(tmpdir, "/tmp/stance_test_function_XXXXXX");
    if (!mkdtemp(tmpdir)) {
        perror("mkdtemp");
        return 2;
    }
    test_piecewise_linear();
    test_piecewise_constant();
    test_polynomial();
    test_gcv();
    test_multiplier_nesting_and_ends();
    test_osim_round_trip();
    test_osim_errors();
    rmdir(tmpdir);
    return check_report("test_function");
}
