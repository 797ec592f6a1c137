/* Tests of the Millard 2012 curves (src/muscle/muscle_curves.c): values and slopes at the
 * points that define them, monotonicity, fV(fV^-1(y)) = y, C1/C2 continuity at the
 * segment joins and domain ends, derivatives against central differences, the Hermite
 * table against the exact Bezier curve (the stated error bound), parameter checks and
 * OpenSim's adjustments of the curve parameters in the damped / undamped muscle. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "stance/model/model.h"
#include "stance/muscle/muscle.h"

static double both(const stance_curve *c, double x, double *d_tab, double *y_ex, double *d_ex)
{
    double y = stance_curve_eval(c, x, d_tab);
    *y_ex = stance_curve_eval_exact(c, x, d_ex, NULL);
    return y;
}

/* value and slope at x, table and exact, against expected values */
static void check_point(const stance_curve *c, double x, double y, double dydx, double tol)
{
    double dt, ye, de, yt = both(c, x, &dt, &ye, &de);
    CHECK_NEAR(ye, y, tol);
    CHECK_NEAR(yt, y, tol + STANCE_CURVE_ERR_BOUND);
    if (!isnan(dydx)) {
        CHECK_NEAR(de, dydx, tol * (1 + fabs(dydx)));
        CHECK_NEAR(dt, dydx, tol * (1 + fabs(dydx)) + STANCE_CURVE_DERR_BOUND * (1 + c->max_slope));
    }
}

/* max |table - exact| on n points covering the domain and a margin outside */
static void table_error(const stance_curve *c, int n, double *ev, double *ed)
{
    int i;
    double span = c->x_hi - c->x_lo;
    *ev = 0;
    *ed = 0;
    for (i = 0; i <= n; i++) {
        double x = c->x_lo - 0.05 * span + 1.1 * span * i / n, dt, ye, de, yt;
        yt = both(c, x, &dt, &ye, &de);
        if (fabs(yt - ye) > *ev) *ev = fabs(yt - ye);
        if (fabs(dt - de) > *ed) *ed = fabs(dt - de);
    }
    *ed /= (c->max_slope > 1 ? c->max_slope : 1);
}

static void check_table(const char *what, const stance_curve *c, int n, int expect_table)
{
    double ev, ed;
    table_error(c, n, &ev, &ed);
    printf("  %-34s cells %4d%s  max|tab-exact| %.2e  slope %.2e (rel)\n", what, c->ncell,
           c->exact ? " (exact fallback)" : "", ev, ed);
    CHECK_MSG(ev <= STANCE_CURVE_ERR_BOUND, "%s: value error %.3g", what, ev);
    CHECK_MSG(ed <= STANCE_CURVE_DERR_BOUND, "%s: slope error %.3g", what, ed);
    CHECK_MSG(ev <= c->tab_err * 2 + 1e-15, "%s: dense error %.3g above the build estimate %.3g",
              what, ev, c->tab_err);
    if (expect_table) CHECK_MSG(!c->exact, "%s: table not in use", what);
}

/* derivative = central difference of the value, for table and exact, on [a, b] */
static void check_fd(const char *what, const stance_curve *c, double a, double b, int n)
{
    int i, bad = 0;
    double worst = 0, h = 1e-7, tol = 2e-6 * (1 + c->max_slope);
    for (i = 0; i <= n; i++) {
        double x = a + (b - a) * (i + 0.37) / (n + 1), d, de, d2e, dd, fd, fde, fd2;
        stance_curve_eval(c, x, &d);
        stance_curve_eval_exact(c, x, &de, &d2e);
        fd = (stance_curve_eval(c, x + h, &dd) - stance_curve_eval(c, x - h, &dd)) / (2 * h);
        fde = (stance_curve_eval_exact(c, x + h, NULL, NULL)
               - stance_curve_eval_exact(c, x - h, NULL, NULL)) / (2 * h);
        {
            double dp, dm;
            stance_curve_eval_exact(c, x + h, &dp, NULL);
            stance_curve_eval_exact(c, x - h, &dm, NULL);
            fd2 = (dp - dm) / (2 * h);
        }
        if (fabs(d - fd) > worst) worst = fabs(d - fd);
        if (fabs(de - fde) > worst) worst = fabs(de - fde);
        if (fabs(d - fd) > tol || fabs(de - fde) > tol
            || fabs(d2e - fd2) > 1e-4 * (1 + fabs(d2e)) + 1e-3) bad++;
    }
    CHECK_MSG(bad == 0, "%s: %d derivative mismatches (worst slope diff %.3g)", what, bad, worst);
}

/* left/right difference quotients agree at joins and domain ends (C1), curvature ~0
 * on both sides of joins (C2), value continuous */
static void check_joins(const char *what, const stance_curve *c)
{
    int s;
    for (s = 0; s <= c->nseg; s++) {
        double x = s < c->nseg ? c->ctl_x[s][0] : c->x_hi, h = 1e-7, k;
        double yl, yr, y0, ql, qr, kl, kr, d;
        int use;
        for (use = 0; use < 2; use++) {     /* 0 exact, 1 table */
            if (use == 0) {
                y0 = stance_curve_eval_exact(c, x, NULL, NULL);
                yl = stance_curve_eval_exact(c, x - h, NULL, NULL);
                yr = stance_curve_eval_exact(c, x + h, NULL, NULL);
            } else {
                y0 = stance_curve_eval(c, x, &d);
                yl = stance_curve_eval(c, x - h, &d);
                yr = stance_curve_eval(c, x + h, &d);
            }
            ql = (y0 - yl) / h;
            qr = (yr - y0) / h;
            CHECK_MSG(fabs(ql - qr) <= 1e-5 * (1 + c->max_slope),
                      "%s join %d (x=%.6f, %s): slopes %.12g | %.12g", what, s, x,
                      use ? "table" : "exact", ql, qr);
            CHECK_MSG(fabs(stance_curve_eval_exact(c, x - 1e-12, NULL, NULL)
                           - stance_curve_eval_exact(c, x + 1e-12, NULL, NULL)) < 1e-10,
                      "%s join %d: value jump", what, s);
        }
        /* curvature just left and right of the join (it is 0 at the join itself, but
         * the third derivative can be ~1e7 in sharp toes, hence the tiny offset) */
        stance_curve_eval_exact(c, x - 1e-12, NULL, &kl);
        stance_curve_eval_exact(c, x + 1e-12, NULL, &kr);
        k = fabs(kl - kr);
        CHECK_MSG(k <= 1e-4 * (1 + c->max_slope), "%s join %d: curvature jump %.3g (%.6g | %.6g)",
                  what, s, k, kl, kr);
    }
}

/* stance_muscle_params_build_all shares the curves of muscles whose curve inputs are
 * the same: every muscle must come out bit for bit as built alone, also with one
 * muscle's passive curve and another's tendon curve made different from the rest, and
 * a third's tendon rigid */
static void test_build_all(void)
{
    char err[STANCE_ERR_MAX];
    stance_model *m = stance_model_load("params/model/gait2392_70", err, sizeof err);
    stance_muscle_params *all, *one;
    int round, i, nsame;
    if (!m) {
        printf("(params/model/gait2392_70 not loadable, skipped: %s)\n", err);
        return;
    }
    printf("build_all: the same bits as each muscle built alone\n");
    all = calloc((size_t)m->nmtu, sizeof *all);
    one = calloc(1, sizeof *one);
    if (!all || !one) { free(all); free(one); stance_model_free(m); CHECK(0); return; }
    for (round = 0; round < 2; round++) {
        if (round == 1) {
            m->mtu_param[5][STANCE_MP_FPE_STRAIN_AT_ONE_NORM_FORCE] = 0.6;
            m->mtu_param[9][STANCE_MP_FV_MAX_ECCENTRIC_MULTIPLIER] = 1.5;
            m->mtu_tendon[3] = STANCE_TENDON_RIGID;
        }
        CHECK(stance_muscle_params_build_all(m, all, err, sizeof err) == 0);
        nsame = 0;
        for (i = 0; i < m->nmtu; i++) {
            CHECK(stance_muscle_params_build(m, i, one, err, sizeof err) == 0);
            nsame += memcmp(one, &all[i], sizeof *one) == 0;
        }
        CHECK(nsame == m->nmtu);
        if (round == 1) {
            /* the changed curves really differ from muscle 0's */
            CHECK(memcmp(&all[5].fpe, &all[0].fpe, sizeof all[0].fpe) != 0);
            CHECK(memcmp(&all[9].fv, &all[0].fv, sizeof all[0].fv) != 0);
            CHECK(memcmp(&all[5].fl, &all[0].fl, sizeof all[0].fl) == 0);
            CHECK(all[3].rigid && !all[0].rigid);   /* the tendon as the model says */
        }
    }
    free(all);
    free(one);
    stance_model_free(m);
}

int main(void)
{
    stance_muscle_params *p = calloc(1, sizeof *p);
    stance_curve *c = calloc(1, sizeof *c);
    double mp[STANCE_MP_COUNT];
    char err[STANCE_ERR_MAX];
    int i, k, bad;
    const double kT = 1.375 / 0.049;

    if (!p || !c) return 1;
    CHECK(stance_muscle_params_init(p, "test", 1000, 0.1, 0.2, 0.0, 10, NULL, err, sizeof err) == 0);

    /* --- defining points (damped defaults: fL minimum 0, fV slopes at vmax 0) --- */
    printf("defining points\n");
    CHECK_NEAR(p->shape.fl_min_value, 0.0, 0);
    CHECK_NEAR(p->shape.fv_conc_curviness, 0.6, 0);
    CHECK_NEAR(p->shape.fv_ecc_curviness, 0.9, 0);
    check_point(&p->fl, 1.0, 1.0, 0.0, 1e-14);
    check_point(&p->fl, 0.47 - 0.0259, 0.0, 0.0, 1e-14);
    check_point(&p->fl, 1.8123, 0.0, 0.0, 1e-14);
    check_point(&p->fl, 0.2, 0.0, 0.0, 1e-14);
    check_point(&p->fl, 2.5, 0.0, 0.0, 1e-14);
    check_point(&p->fv, 0.0, 1.0, 5.0, 1e-13);
    check_point(&p->fv, -1.0, 0.0, 0.0, 1e-14);
    check_point(&p->fv, 1.0, 1.4, 0.0, 1e-14);
    check_point(&p->fv, -3.0, 0.0, 0.0, 1e-14);
    check_point(&p->fv, 3.0, 1.4, 0.0, 1e-14);
    check_point(&p->fv, -0.9, 0.5 * 0.25 * 0.1, 0.25, 1e-13);
    check_point(&p->fv, 0.9, 1.4 - 0.5 * 0.15 * 0.1, 0.15, 1e-13);
    check_point(&p->fpe, 1.0, 0.0, 0.0, 1e-14);
    check_point(&p->fpe, 1.7, 1.0, 2.0 / 0.7, 1e-13);
    check_point(&p->fpe, 0.8, 0.0, 0.0, 1e-14);
    check_point(&p->fpe, 1.9, 1.0 + 0.2 * 2.0 / 0.7, 2.0 / 0.7, 1e-13);
    check_point(&p->ft, 1.0, 0.0, 0.0, 1e-14);
    check_point(&p->ft, 0.95, 0.0, 0.0, 1e-14);
    check_point(&p->ft, 1.049, 1.0, kT, 1e-12);
    check_point(&p->ft, 1.049 + (2.0 / 3.0 - 1.0) / kT, 2.0 / 3.0, kT, 1e-12);
    check_point(&p->ft, 1.1, 1.0 + kT * 0.051, kT, 1e-12);
    /* a curve with a nonzero minimum (undamped muscles use it) */
    CHECK(stance_curve_build_fl(c, 0.4441, 0.73, 1.8123, 0.8616, 0.1, err, sizeof err) == 0);
    check_point(c, 0.4441, 0.1, 0.0, 1e-14);
    check_point(c, 0.3, 0.1, 0.0, 1e-14);
    check_point(c, 1.0, 1.0, 0.0, 1e-14);
    check_point(c, 2.0, 0.1, 0.0, 1e-14);

    /* --- monotonicity --- */
    printf("monotonicity\n");
    {
        double yp = -1, yq = -1, ys = -1, yr = -1, d;
        int bv = 0, bp = 0, bt = 0, bl = 0, bd = 0;
        for (i = 0; i <= 200000; i++) {
            double v = -1.0 + 2.0 * i / 200000, y = stance_curve_eval(&p->fv, v, &d);
            double ye = stance_curve_eval_exact(&p->fv, v, NULL, NULL);
            if (i > 0 && i < 200000 && !(y > yp && ye > yq)) bv++;
            if (i > 0 && i < 200000 && !(d > 0)) bv++;
            yp = y;
            yq = ye;
        }
        for (i = 0; i <= 200000; i++) {
            double x = 0.8 + 1.2 * i / 200000, y = stance_curve_eval(&p->fpe, x, &d);
            if (i > 0 && !(y >= ys && d >= 0)) bp++;
            ys = y;
            x = 0.95 + 0.15 * i / 200000;
            y = stance_curve_eval(&p->ft, x, &d);
            if (i > 0 && !(y >= yr && d >= 0)) bt++;
            yr = y;
        }
        yp = -1;
        for (i = 1; i < 200000; i++) {     /* ascending on (x0, 1), descending on (1, x3) */
            double x = 0.4441 + (1.0 - 0.4441) * i / 200000, y = stance_curve_eval(&p->fl, x, &d);
            if (i > 1 && !(y > yp && d > 0)) bl++;
            yp = y;
        }
        yp = 2;
        for (i = 1; i < 200000; i++) {
            double x = 1.0 + (1.8123 - 1.0) * i / 200000, y = stance_curve_eval(&p->fl, x, &d);
            if (i > 1 && !(y < yp && d < 0)) bd++;
            yp = y;
        }
        CHECK_MSG(bv == 0, "fV not strictly increasing at %d points", bv);
        CHECK_MSG(bp == 0, "fPE decreasing at %d points", bp);
        CHECK_MSG(bt == 0, "fT decreasing at %d points", bt);
        CHECK_MSG(bl == 0, "fL not increasing below 1 at %d points", bl);
        CHECK_MSG(bd == 0, "fL not decreasing above 1 at %d points", bd);
    }

    /* --- inverse force-velocity --- */
    printf("fV inverse\n");
    bad = 0;
    {
        double worst = 0, worst_t = 0;
        for (i = 1; i < 10000; i++) {
            double y = 1.4 * i / 10000, dxdy, d, x = stance_curve_inverse(&p->fv, y, &dxdy);
            double ye = stance_curve_eval_exact(&p->fv, x, &d, NULL), d2;
            double yt = stance_curve_eval(&p->fv, x, &d2);
            if (fabs(ye - y) > worst) worst = fabs(ye - y);
            if (fabs(yt - y) > worst_t) worst_t = fabs(yt - y);
            if (!(x > -1 && x < 1) || fabs(dxdy * d - 1) > 1e-9) bad++;
        }
        CHECK_MSG(worst <= 1e-14, "fV(fV^-1(y)) - y = %.3g (exact)", worst);
        CHECK_MSG(worst_t <= STANCE_CURVE_ERR_BOUND, "fV(fV^-1(y)) - y = %.3g (table)", worst_t);
        CHECK_MSG(bad == 0, "fV^-1 out of range or slope inconsistent at %d points", bad);
        CHECK_NEAR(stance_curve_inverse(&p->fv, 1.0, NULL), 0.0, 1e-15);
        CHECK_NEAR(stance_curve_inverse(&p->fv, -0.5, NULL), -1.0, 0);   /* flat ends: clamp */
        CHECK_NEAR(stance_curve_inverse(&p->fv, 2.0, NULL), 1.0, 0);
    }

    /* --- continuity at joins, derivatives vs finite differences --- */
    printf("continuity and derivatives\n");
    check_joins("fL", &p->fl);
    check_joins("fV", &p->fv);
    check_joins("fPE", &p->fpe);
    check_joins("fT", &p->ft);
    check_fd("fL", &p->fl, 0.3, 2.0, 20000);
    check_fd("fV", &p->fv, -1.2, 1.2, 20000);
    check_fd("fPE", &p->fpe, 0.9, 1.9, 20000);
    check_fd("fT", &p->ft, 0.98, 1.08, 20000);

    /* --- table vs exact: default curves and other shapes --- */
    printf("table error (dense sampling)\n");
    check_table("fL default", &p->fl, 400000, 1);
    check_table("fV default", &p->fv, 400000, 1);
    check_table("fPE default", &p->fpe, 400000, 1);
    check_table("fT default", &p->ft, 400000, 1);
    CHECK(stance_curve_build_fl(c, 0.4441, 0.73, 1.8123, 0.8616, 0.1, err, sizeof err) == 0);
    check_table("fL min 0.1", c, 200000, 1);
    CHECK(stance_curve_build_fl(c, 0.5, 0.8, 1.6, 0.5, 0.0, err, sizeof err) == 0);
    check_table("fL 0.5/0.8/1.6", c, 200000, 1);
    CHECK(stance_curve_build_fv(c, 0.1, 0.25, 5, 0.1, 0.15, 1.4, 0.6, 0.9, err, sizeof err) == 0);
    check_table("fV slopes 0.1 (undamped)", c, 200000, 1);
    check_fd("fV undamped", c, -1.5, 1.5, 5000);
    check_joins("fV undamped", c);
    CHECK(stance_curve_build_fv(c, 0, 0.25, 5, 0, 0.15, 1.4, 1.0, 1.0, err, sizeof err) == 0);
    check_table("fV curviness 1", c, 200000, 1);
    CHECK(stance_curve_build_fv(c, 0, 0.25, 5, 0, 0.15, 1.4, 0.0, 0.0, err, sizeof err) == 0);
    check_table("fV curviness 0", c, 200000, 0);
    CHECK(stance_curve_build_fv(c, 0, 0.5, 3, 0, 0.3, 1.8, 0.5, 0.5, err, sizeof err) == 0);
    check_table("fV fmax 1.8, iso 3", c, 200000, 1);
    CHECK(stance_curve_build_fpe(c, -0.1, 0.5, 0.3, 4.0, 0.2, err, sizeof err) == 0);
    check_table("fPE e0 -0.1 e1 0.5", c, 200000, 1);
    check_point(c, 1.5, 1.0, 4.0, 1e-13);
    check_point(c, 0.9, 0.0, 0.0, 1e-14);
    CHECK(stance_curve_build_fpe(c, 0, 0.7, 0.2, 2 / 0.7, 0.0, err, sizeof err) == 0);
    check_table("fPE curviness 0", c, 200000, 1);
    CHECK(stance_curve_build_ft(c, 0.033, 1.375 / 0.033, 2.0 / 3.0, 0.5, err, sizeof err) == 0);
    check_table("fT strain 0.033", c, 200000, 1);
    check_point(c, 1.033, 1.0, 1.375 / 0.033, 1e-12);
    CHECK(stance_curve_build_ft(c, 0.1, 20, 0.5, 1.0, err, sizeof err) == 0);
    check_table("fT strain 0.1 curviness 1", c, 200000, 1);
    CHECK(stance_curve_build_ft(c, 0.049, kT, 2.0 / 3.0, 0.0, err, sizeof err) == 0);
    check_table("fT curviness 0", c, 200000, 0);
    check_fd("fT curviness 0", c, 0.98, 1.08, 5000);

    /* --- parameter checks --- */
    printf("parameter checks\n");
    err[0] = 0;
    CHECK(stance_curve_build_fv(c, 0, 0.25, 5, 0, 0.15, 0.9, 0.6, 0.9, err, sizeof err) == -1);
    CHECK(strstr(err, "max_eccentric_velocity_force_multiplier") != NULL);
    CHECK(stance_curve_build_fv(c, 0, 0.25, 0.8, 0, 0.15, 1.4, 0.6, 0.9, err, sizeof err) == -1);
    CHECK(stance_curve_build_fv(c, 0, 0.25, 5, 0, 0.15, 1.4, 1.5, 0.9, err, sizeof err) == -1);
    CHECK(stance_curve_build_fl(c, 0.4441, 1.1, 1.8123, 0.8616, 0, err, sizeof err) == -1);
    CHECK(strstr(err, "transition_norm_fiber_length") != NULL);
    CHECK(stance_curve_build_fl(c, 0.4441, 0.73, 1.8123, 5.0, 0, err, sizeof err) == -1);
    CHECK(stance_curve_build_fpe(c, 0, 0.7, 0.2, 1.0, 0.75, err, sizeof err) == -1);
    CHECK(stance_curve_build_fpe(c, 0.7, 0.7, 0.2, 3.0, 0.75, err, sizeof err) == -1);
    CHECK(stance_curve_build_ft(c, 0.049, kT, 1.2, 0.5, err, sizeof err) == -1);
    CHECK(stance_curve_build_ft(c, 0.049, 10.0, 0.5, 0.5, err, sizeof err) == -1);
    CHECK(stance_curve_build_ft(c, 0.0, kT, 0.5, 0.5, NULL, 0) == -1);   /* NULL err ok */

    for (k = 0; k < STANCE_MP_COUNT; k++) mp[k] = NAN;
    mp[STANCE_MP_FPE_CURVINESS] = 0.5;                /* one of three optional: error */
    CHECK(stance_muscle_params_init(p, "m", 1000, 0.1, 0.2, 0, 10, mp, err, sizeof err) == -1);
    CHECK(strstr(err, "all set or all") != NULL);
    mp[STANCE_MP_FPE_CURVINESS] = NAN;
    mp[STANCE_MP_TFL_NORM_FORCE_AT_TOE_END] = 0.5;
    CHECK(stance_muscle_params_init(p, "m", 1000, 0.1, 0.2, 0, 10, mp, err, sizeof err) == -1);
    mp[STANCE_MP_TFL_STIFFNESS_AT_ONE_NORM_FORCE] = 30;
    mp[STANCE_MP_TFL_CURVINESS] = 0.3;                /* all three: accepted */
    CHECK(stance_muscle_params_init(p, "m", 1000, 0.1, 0.2, 0, 10, mp, err, sizeof err) == 0);
    CHECK_NEAR(p->shape.ft_k_one, 30, 0);
    CHECK(stance_muscle_params_init(p, "m", -1, 0.1, 0.2, 0, 10, NULL, err, sizeof err) == -1);
    CHECK(stance_muscle_params_init(p, "m", 1, 0.1, 0.2, 1.5, 10, NULL, err, sizeof err) == -1);
    CHECK(stance_muscle_params_init(p, "m", 1, 0.1, 0.2, 0, 0, NULL, err, sizeof err) == -1);

    /* --- OpenSim's adjustments: damped vs undamped --- */
    printf("damped / undamped adjustments\n");
    for (k = 0; k < STANCE_MP_COUNT; k++) mp[k] = NAN;
    mp[STANCE_MP_AFL_MINIMUM_VALUE] = 0.1;
    mp[STANCE_MP_FV_CONCENTRIC_SLOPE_AT_VMAX] = 0.2;
    CHECK(stance_muscle_params_init(p, "m", 1000, 0.1, 0.2, 0, 10, mp, err, sizeof err) == 0);
    CHECK(p->damped && p->beta == 0.1);
    CHECK_NEAR(p->shape.fl_min_value, 0.0, 0);
    CHECK_NEAR(p->shape.fv_conc_slope_vmax, 0.0, 0);
    mp[STANCE_MP_FIBER_DAMPING] = 0.0;
    mp[STANCE_MP_AFL_MINIMUM_VALUE] = 0.0;
    mp[STANCE_MP_FV_CONCENTRIC_SLOPE_AT_VMAX] = 0.2;
    mp[STANCE_MP_MINIMUM_ACTIVATION] = 0.0;
    CHECK(stance_muscle_params_init(p, "m", 1000, 0.1, 0.2, 0, 10, mp, err, sizeof err) == 0);
    CHECK(!p->damped && p->beta == 0.0);
    CHECK_NEAR(p->shape.fl_min_value, 0.1, 0);
    CHECK_NEAR(p->shape.fv_conc_slope_vmax, 0.1, 0);
    CHECK_NEAR(p->shape.fv_ecc_slope_vmax, 0.1, 0);
    CHECK_NEAR(p->a_min, 0.01, 0);
    check_point(&p->fl, 0.3, 0.1, 0.0, 1e-14);
    check_point(&p->fv, -1.5, -0.05, 0.1, 1e-13);
    mp[STANCE_MP_FIBER_DAMPING] = 0.0005;             /* below 0.001: undamped */
    CHECK(stance_muscle_params_init(p, "m", 1000, 0.1, 0.2, 0, 10, mp, err, sizeof err) == 0);
    CHECK(!p->damped && p->beta == 0.0);

    free(c);
    free(p);
    test_build_all();
    return check_report("test_muscle_curves");
}
