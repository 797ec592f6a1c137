/* Tests of the functions of one coordinate against closed forms: a cubic reproduced
 * exactly by the SimmSpline (its end conditions are exact for cubics), the parabola of
 * three knots, the line of two, the FMM third-derivative end condition, C2 joins,
 * linear extrapolation, a natural spline against an independent dense solve, the
 * multiplier, and the knee translation spline of gait2392 at its knots. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "fixture.h"
#include "stance/math/spline.h"
#include "stance/model/function.h"

static stance_model *model_with(int type, int n, const double *x, const double *y, char *err)
{
    stance_model *m = calloc(1, sizeof *m);
    int f = fx_spline(m, "s", n, x, y);
    m->func_type[f] = type;
    if (stance_fn_fit(m, f, err, STANCE_ERR_MAX) != 0) { free(m); return NULL; }
    return m;
}

static double cubic(double x, double *d1, double *d2)
{
    *d1 = 0.5 - 1.2 * x + 0.9 * x * x;
    *d2 = -1.2 + 1.8 * x;
    return 0.3 + 0.5 * x - 0.6 * x * x + 0.3 * x * x * x;
}

static void test_cubic_reproduced(void)
{
    double x[7] = { -2.0, -1.3, -0.2, 0.1, 0.9, 1.7, 3.0 }, y[7], d1, d2, e1, e2, v;
    char err[STANCE_ERR_MAX];
    stance_model *m;
    int i;
    for (i = 0; i < 7; i++) y[i] = cubic(x[i], &d1, &d2);
    m = model_with(STANCE_FN_SIMM_SPLINE, 7, x, y, err);
    CHECK(m != NULL);
    if (!m) return;
    for (i = 0; i <= 100; i++) {
        double t = -2.0 + 5.0 * i / 100.0;
        v = stance_fn_eval(m, 0, t, &e1, &e2);
        CHECK_NEAR(v, cubic(t, &d1, &d2), 1e-12);
        CHECK_NEAR(e1, d1, 1e-11);
        CHECK_NEAR(e2, d2, 1e-10);
    }
    /* outside: the line with the end slope */
    v = stance_fn_eval(m, 0, 4.0, &e1, &e2);
    cubic(3.0, &d1, &d2);
    CHECK_NEAR(v, cubic(3.0, &d1, &d2) + d1 * 1.0, 1e-12);
    CHECK_NEAR(e1, d1, 1e-11);
    CHECK_NEAR(e2, 0.0, 0.0);
    v = stance_fn_eval(m, 0, -2.5, &e1, &e2);
    cubic(-2.0, &d1, &d2);
    CHECK_NEAR(v, cubic(-2.0, &d1, &d2) - 0.5 * d1, 1e-12);
    CHECK_NEAR(e1, d1, 1e-11);
    free(m);
}

static void test_three_and_two_knots(void)
{
    /* three knots: the parabola through them (Lagrange form, by hand) */
    double x[3] = { 0.0, 1.0, 3.0 }, y[3] = { 1.0, 2.0, -1.0 }, d1, d2, v;
    char err[STANCE_ERR_MAX];
    stance_model *m = model_with(STANCE_FN_SIMM_SPLINE, 3, x, y, err);
    int i;
    CHECK(m != NULL);
    if (m) {
        for (i = 0; i <= 30; i++) {
            double t = 3.0 * i / 30.0;
            double p = y[0] * (t - 1) * (t - 3) / 3.0 + y[1] * t * (t - 3) / (-2.0) + y[2] * t * (t - 1) / 6.0;
            double dp = y[0] * (2 * t - 4) / 3.0 + y[1] * (2 * t - 3) / (-2.0) + y[2] * (2 * t - 1) / 6.0;
            v = stance_fn_eval(m, 0, t, &d1, &d2);
            CHECK_NEAR(v, p, 1e-13);
            CHECK_NEAR(d1, dp, 1e-12);
        }
        free(m);
    }
    {
        double x2[2] = { -1.0, 2.0 }, y2[2] = { 0.5, 2.0 };
        m = model_with(STANCE_FN_SIMM_SPLINE, 2, x2, y2, err);
        CHECK(m != NULL);
        if (m) {
            v = stance_fn_eval(m, 0, 0.4, &d1, &d2);
            CHECK_NEAR(v, 0.5 + 0.5 * 1.4, 1e-14);
            CHECK_NEAR(d1, 0.5, 1e-14);
            CHECK_NEAR(d2, 0.0, 0.0);
            v = stance_fn_eval(m, 0, 5.0, &d1, &d2);
            CHECK_NEAR(v, 0.5 + 0.5 * 6.0, 1e-14);
            free(m);
        }
    }
}

/* interpolation, C2 joins, and FMM's end condition on data that is not a cubic */
static void test_fmm_conditions(void)
{
    double x[8] = { 0.0, 0.4, 1.1, 1.5, 2.6, 3.0, 3.3, 4.5 };
    double y[8] = { 0.0, 0.9, -0.3, 0.2, 1.7, 1.1, 1.0, -0.6 };
    char err[STANCE_ERR_MAX];
    stance_model *m = model_with(STANCE_FN_SIMM_SPLINE, 8, x, y, err);
    int i;
    CHECK(m != NULL);
    if (!m) return;
    for (i = 0; i < 8; i++) CHECK_NEAR(stance_fn_eval(m, 0, x[i], NULL, NULL), y[i], 1e-14);
    for (i = 1; i < 7; i++) {
        double eps = 1e-9, l1, l2, r1, r2, lv, rv;
        lv = stance_fn_eval(m, 0, x[i] - eps, &l1, &l2);
        rv = stance_fn_eval(m, 0, x[i] + eps, &r1, &r2);
        CHECK_NEAR(lv, rv, 1e-7);
        CHECK_NEAR(l1, r1, 1e-6);
        CHECK_NEAR(l2, r2, 1e-5);
    }
    {
        /* third derivative on the first and last interval = 6 x third divided
         * difference of the four end knots */
        double dd[4], t3, a, b, s0, s1;
        int k, j;
        for (j = 0; j < 2; j++) {
            const double *xx = j ? x + 4 : x, *yy = j ? y + 4 : y;
            for (k = 0; k < 4; k++) dd[k] = yy[k];
            for (k = 1; k < 4; k++) {
                int r;
                for (r = 3; r >= k; r--) dd[r] = (dd[r] - dd[r - 1]) / (xx[r] - xx[r - k]);
            }
            t3 = 6.0 * dd[3];
            /* spline's third derivative from two second derivatives inside the end interval */
            a = j ? x[6] + 0.2 * (x[7] - x[6]) : x[0] + 0.2 * (x[1] - x[0]);
            b = j ? x[6] + 0.7 * (x[7] - x[6]) : x[0] + 0.7 * (x[1] - x[0]);
            stance_fn_eval(m, 0, a, NULL, &s0);
            stance_fn_eval(m, 0, b, NULL, &s1);
            CHECK_NEAR((s1 - s0) / (b - a), t3, 1e-9 * (1 + fabs(t3)));
        }
    }
    free(m);
}

/* natural spline vs. an independent dense solve for the second derivatives */
static void test_natural(void)
{
    double x[6] = { 0.0, 0.5, 1.2, 2.0, 2.3, 3.1 }, y[6] = { 1.0, 0.2, 0.7, -0.4, 0.3, 0.9 };
    double A[4][5], M2[6] = { 0 };
    char err[STANCE_ERR_MAX];
    stance_model *m = model_with(STANCE_FN_NATURAL_SPLINE, 6, x, y, err);
    int i, j, k;
    CHECK(m != NULL);
    if (!m) return;
    /* h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (δ_i - δ_{i-1}), M_0 = M_5 = 0 */
    memset(A, 0, sizeof A);
    for (i = 1; i <= 4; i++) {
        double hl = x[i] - x[i - 1], hr = x[i + 1] - x[i];
        if (i > 1) A[i - 1][i - 2] = hl;
        A[i - 1][i - 1] = 2 * (hl + hr);
        if (i < 4) A[i - 1][i] = hr;
        A[i - 1][4] = 6 * ((y[i + 1] - y[i]) / hr - (y[i] - y[i - 1]) / hl);
    }
    for (k = 0; k < 4; k++)                  /* Gauss-Jordan */
        for (i = 0; i < 4; i++) {
            double f;
            if (i == k) continue;
            f = A[i][k] / A[k][k];
            for (j = 0; j < 5; j++) A[i][j] -= f * A[k][j];
        }
    for (i = 1; i <= 4; i++) M2[i] = A[i - 1][4] / A[i - 1][i - 1];
    for (i = 0; i < 6; i++) {
        double d2;
        double xi = (i == 5) ? x[5] - 1e-12 : x[i];
        stance_fn_eval(m, 0, xi, NULL, &d2);
        CHECK_NEAR(d2, M2[i], 1e-8);
        CHECK_NEAR(stance_fn_eval(m, 0, x[i], NULL, NULL), y[i], 1e-14);
    }
    free(m);
}

static void test_multiplier_and_simple(void)
{
    char err[STANCE_ERR_MAX];
    double x[4] = { 0, 1, 2, 4 }, y[4] = { 0, 1, 0, 2 }, d1, d2, b1, b2, v;
    stance_model *m = model_with(STANCE_FN_SIMM_SPLINE, 4, x, y, err);
    int f;
    CHECK(m != NULL);
    if (!m) return;
    f = fx_func(m, "mult", STANCE_FN_MULTIPLIER, -2.5, 0);
    m->func_base[f] = 0;
    v = stance_fn_eval(m, f, 1.3, &d1, &d2);
    CHECK_NEAR(v, -2.5 * stance_fn_eval(m, 0, 1.3, &b1, &b2), 1e-15);
    CHECK_NEAR(d1, -2.5 * b1, 1e-15);
    CHECK_NEAR(d2, -2.5 * b2, 1e-15);
    f = fx_func(m, "lin", STANCE_FN_LINEAR, 1.5, -0.2);
    CHECK_NEAR(stance_fn_eval(m, f, 2.0, &d1, &d2), 2.8, 1e-15);
    CHECK_NEAR(d1, 1.5, 0);
    f = fx_func(m, "con", STANCE_FN_CONSTANT, 0.7, 0);
    CHECK_NEAR(stance_fn_eval(m, f, 9.0, &d1, &d2), 0.7, 0);
    CHECK_NEAR(d1, 0, 0);
    CHECK_NEAR(stance_fn_eval(m, -1, 3.0, &d1, &d2), 0.0, 0);
    free(m);
}

static void test_fit_errors(void)
{
    char err[STANCE_ERR_MAX] = "";
    double x[3] = { 0, 1, 1 }, y[3] = { 0, 1, 2 };
    stance_model *m = model_with(STANCE_FN_SIMM_SPLINE, 3, x, y, err);
    CHECK(m == NULL);
    CHECK(strstr(err, "strictly increasing") != NULL);
    m = model_with(STANCE_FN_SIMM_SPLINE, 1, x, y, err);
    CHECK(m == NULL);
    CHECK(strstr(err, "at least 2 knots") != NULL);
    x[2] = NAN;
    m = model_with(STANCE_FN_NATURAL_SPLINE, 3, x, y, err);
    CHECK(m == NULL);
    CHECK(strstr(err, "not finite") != NULL);
}

/* the pure spline of include/stance/math/spline.h on caller arrays, without a model:
 * the cubic reproduced, the interval search, NULL derivative pointers */
static void test_math_spline(void)
{
    double x[6] = { -1.0, -0.4, 0.1, 0.5, 1.2, 2.0 }, y[6], b[6], c[6], d[6];
    double v, e1, e2, d1, d2;
    int i;
    for (i = 0; i < 6; i++) y[i] = cubic(x[i], &e1, &e2);
    stance_spline_coeffs(6, x, y, 0, b, c, d);
    for (v = -0.95; v < 1.95; v += 0.1) {
        double f = cubic(v, &e1, &e2);
        CHECK_NEAR(stance_spline_eval(6, x, y, b, c, d, v, &d1, &d2), f, 1e-12);
        CHECK_NEAR(d1, e1, 1e-11);
        CHECK_NEAR(d2, e2, 1e-10);
        CHECK_NEAR(stance_spline_eval(6, x, y, b, c, d, v, NULL, NULL), f, 1e-12);
    }
    CHECK(stance_spline_interval(x, 6, -1.0) == 0);
    CHECK(stance_spline_interval(x, 6, 0.1) == 1);   /* at a knot: OpenSim's search path */
    CHECK(stance_spline_interval(x, 6, 0.49) == 2);
    CHECK(stance_spline_interval(x, 6, 1.99) == 4);
    /* beyond the ends: the line with the end slope */
    CHECK_NEAR(stance_spline_eval(6, x, y, b, c, d, 3.0, &d1, &d2), y[5] + b[5], 1e-15);
    CHECK_NEAR(d1, b[5], 0.0);
    CHECK_NEAR(d2, 0.0, 0.0);
}

int main(void)
{
    test_cubic_reproduced();
    test_three_and_two_knots();
    test_fmm_conditions();
    test_natural();
    test_multiplier_and_simple();
    test_fit_errors();
    test_math_spline();
    return check_report("test_spline");
}
