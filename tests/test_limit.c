/* Coordinate limit forces (src/model/limit.c, limits.txt in src/model/model_read.c), against
 * independent computations: the torque against the central difference of the closed-form
 * potential, the linear law beyond the transition, smoothness at the boundaries, energy
 * conserved by an undamped limit (and lost at the rate c w qd^2 by a damped one) in an
 * RK4 run of the fixture skeleton, OpenSim's units in the file, clear errors for bad
 * lines, and a write/read round trip of a model folder. */
#include "check.h"
#include "files.h"
#include "energy.h"
#include "fixture.h"
#include "stance/dynamics/dynamics.h"
#include "stance/model/limit.h"
#include "stance/model/model.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const double DEG = 3.14159265358979323846 / 180.0;

/* the fixture with two limits: the knee (rotational) and the pelvis height (translational) */
static stance_model *limited_fixture(double damping)
{
    char err[STANCE_ERR_MAX];
    stance_model *m = fixture_model(err, sizeof err);
    if (!m) { fprintf(stderr, "fixture: %s\n", err); return NULL; }
    m->nlimit = 2;
    strcpy(m->lim_name[0], "knee_stop");
    m->lim_coord[0] = stance_coord_index(m, "knee_angle");
    m->lim_lower[0] = -2.0;
    m->lim_upper[0] = -0.1;
    m->lim_k_lower[0] = 300.0;
    m->lim_k_upper[0] = 120.0;
    m->lim_damping[0] = damping;
    m->lim_transition[0] = 0.15;
    strcpy(m->lim_name[1], "height_stop");
    m->lim_coord[1] = stance_coord_index(m, "pelvis_ty");
    m->lim_lower[1] = 0.5;
    m->lim_upper[1] = 1.5;
    m->lim_k_lower[1] = 2e4;
    m->lim_k_upper[1] = 5e3;
    m->lim_damping[1] = damping * 10;
    m->lim_transition[1] = 0.02;
    if (stance_model_finalize(m, err, sizeof err)) {
        fprintf(stderr, "finalize: %s\n", err);
        free(m);
        return NULL;
    }
    return m;
}

/* the spring part is the gradient of the energy: -dE/dq by central differences */
static void test_gradient(const stance_model *m)
{
    double worst = 0;
    int k, i;
    for (k = 0; k < m->nlimit; k++) {
        double lo = m->lim_lower[k], hi = m->lim_upper[k], T = m->lim_transition[k];
        for (i = 0; i <= 400; i++) {
            /* from 3 T below the lower limit to 3 T above the upper one */
            double q = (lo - 3 * T) + (hi - lo + 6 * T) * i / 400.0, e = 1e-6 * T;
            double fd = -(stance_limit_energy(m, k, q + e) - stance_limit_energy(m, k, q - e)) / (2 * e);
            double f = stance_limit_force(m, k, q, 0.0);
            double scale = (k == 0 ? m->lim_k_upper[0] : m->lim_k_lower[1]) * T;
            if (fabs(f - fd) / scale > worst) worst = fabs(f - fd) / scale;
        }
    }
    CHECK_MSG(worst < 1e-7, "force vs -dE/dq: worst relative error %.3g", worst);
}

/* closed-form cases: zero inside, linear with slope -k beyond the transition, the ramp
 * value at mid-transition, and damping that acts only beyond a limit */
static void test_closed_form(const stance_model *m)
{
    double hi = m->lim_upper[0], lo = m->lim_lower[0], T = m->lim_transition[0];
    double k = m->lim_k_upper[0], c = m->lim_damping[0];
    double x1 = 1.5 * T, x2 = 2.7 * T;
    CHECK(stance_limit_force(m, 0, 0.5 * (lo + hi), 3.0) == 0.0);
    CHECK(stance_limit_force(m, 0, hi, 3.0) == 0.0);
    CHECK(stance_limit_energy(m, 0, 0.5 * (lo + hi)) == 0.0);
    CHECK_REL(stance_limit_force(m, 0, hi + x2, 0) - stance_limit_force(m, 0, hi + x1, 0),
              -k * (x2 - x1), 1e-12);
    CHECK_REL(stance_limit_force(m, 0, hi + x1, 0), -k * x1, 1e-12);
    /* at half the transition the ramp is 1/2: force -k (T/2) / 2 */
    CHECK_REL(stance_limit_force(m, 0, hi + 0.5 * T, 0), -0.25 * k * T, 1e-12);
    /* below the lower limit the force pushes up */
    CHECK_REL(stance_limit_force(m, 0, lo - x1, 0), m->lim_k_lower[0] * x1, 1e-12);
    /* damping: -c qd w(x), both sides */
    CHECK_REL(stance_limit_force(m, 0, hi + 0.5 * T, 2.0) - stance_limit_force(m, 0, hi + 0.5 * T, 0),
              -c * 2.0 * 0.5, 1e-12);
    CHECK_REL(stance_limit_force(m, 0, lo - x2, -4.0) - stance_limit_force(m, 0, lo - x2, 0),
              c * 4.0, 1e-12);
    /* energy beyond the transition: k (0.35 T^2 + (x^2 - T^2) / 2), from the integral of
     * x w(x) = x (3u^2 - 2u^3) over the ramp */
    CHECK_REL(stance_limit_energy(m, 0, hi + x2), k * (0.35 * T * T + 0.5 * (x2 * x2 - T * T)), 1e-12);
}

/* the force and its slope are continuous at the limit and at the end of the ramp */
static void test_smooth(const stance_model *m)
{
    int k;
    for (k = 0; k < m->nlimit; k++) {
        double T = m->lim_transition[k], e = 1e-7 * T;
        double pts[4] = { m->lim_upper[k], m->lim_upper[k] + T, m->lim_lower[k], m->lim_lower[k] - T };
        double kmax = m->lim_k_upper[k] > m->lim_k_lower[k] ? m->lim_k_upper[k] : m->lim_k_lower[k];
        int i;
        for (i = 0; i < 4; i++) {
            double q = pts[i];
            double f0 = stance_limit_force(m, k, q, 0.5);
            double fl = stance_limit_force(m, k, q - e, 0.5), fr = stance_limit_force(m, k, q + e, 0.5);
            double fll = stance_limit_force(m, k, q - 2 * e, 0.5), frr = stance_limit_force(m, k, q + 2 * e, 0.5);
            double sl = (f0 - fll) / (2 * e), sr = (frr - f0) / (2 * e);
            CHECK_MSG(fabs(fl - fr) < 1e-5 * kmax * T, "limit %d point %d: force jump %.3g", k, i, fl - fr);
            CHECK_MSG(fabs(sl - sr) < 1e-4 * kmax, "limit %d point %d: slope %.6g left, %.6g right",
                      k, i, sl, sr);
        }
    }
}


/* one RK4 step of (q, qd, dissipated energy) with the limits as the only force */
static void rk4_step(const stance_model *m, stance_data *d, double h, double *lost)
{
    int n = m->nq, k, st;
    double q0[STANCE_MAX_COORD], v0[STANCE_MAX_COORD];
    double kq[4][STANCE_MAX_COORD], kv[4][STANCE_MAX_COORD], kl[4];
    static const double cw[4] = { 0, 0.5, 0.5, 1 };
    memcpy(q0, d->q, sizeof q0);
    memcpy(v0, d->qd, sizeof v0);
    for (st = 0; st < 4; st++) {
        int j;
        if (st > 0)
            for (k = 0; k < n; k++) {
                d->q[k] = q0[k] + cw[st] * h * kq[st - 1][k];
                d->qd[k] = v0[k] + cw[st] * h * kv[st - 1][k];
            }
        memset(d->tau, 0, sizeof d->tau);
        stance_limits_apply(m, d->q, d->qd, d->tau);
        /* dissipation rate: minus the power of the damping part of each limit */
        kl[st] = 0;
        for (j = 0; j < m->nlimit; j++) {
            int i = m->coord_dof[m->lim_coord[j]];
            double f = stance_limit_force(m, j, d->q[i], d->qd[i]) - stance_limit_force(m, j, d->q[i], 0.0);
            kl[st] -= f * d->qd[i];
        }
        stance_aba(m, d);
        for (k = 0; k < n; k++) { kq[st][k] = d->qd[k]; kv[st][k] = d->qdd[k]; }
    }
    for (k = 0; k < n; k++) {
        d->q[k] = q0[k] + h / 6 * (kq[0][k] + 2 * kq[1][k] + 2 * kq[2][k] + kq[3][k]);
        d->qd[k] = v0[k] + h / 6 * (kv[0][k] + 2 * kv[1][k] + 2 * kv[2][k] + kv[3][k]);
    }
    *lost += h / 6 * (kl[0] + 2 * kl[1] + 2 * kl[2] + kl[3]);
}

/* weightless fixture, knee and pelvis height thrown into their limits: kinetic + limit
 * energy is conserved without damping; with damping, what is lost is what the damping
 * dissipated */
static void test_energy(double damping)
{
    stance_model *m = limited_fixture(damping);
    stance_data *d = calloc(1, sizeof *d);
    double e0, drift = 0, lost = 0, h = 2e-5, deepest = 0, ke0;
    int step, knee, ty;
    if (!m || !d) { CHECK(m && d); free(m); free(d); return; }
    m->gravity[0] = m->gravity[1] = m->gravity[2] = 0.0;
    stance_data_init(m, d);
    knee = m->coord_dof[m->lim_coord[0]];
    ty = m->coord_dof[m->lim_coord[1]];
    d->q[knee] = m->lim_upper[0] - 0.02;
    d->qd[knee] = 6.0;                    /* into the stop */
    d->q[ty] = 0.52;
    d->qd[ty] = -1.0;                     /* down into the lower height stop */
    d->qd[m->coord_dof[stance_coord_index(m, "hip_flexion")]] = 1.5;
    stance_kinematics(m, d);
    ke0 = te_kinetic(m, d);
    e0 = ke0 + stance_limits_energy(m, d->q);
    for (step = 0; step < 20000; step++) {         /* 0.4 s */
        double e, x;
        rk4_step(m, d, h, &lost);
        stance_kinematics(m, d);
        e = te_kinetic(m, d) + stance_limits_energy(m, d->q) + lost;
        if (fabs(e - e0) > drift) drift = fabs(e - e0);
        x = d->q[knee] - m->lim_upper[0];
        if (x > deepest) deepest = x;
    }
    /* undamped past the whole ramp (the linear part acts); damped at least half-way */
    CHECK_MSG(deepest > (damping > 0 ? 0.5 : 1.0) * m->lim_transition[0], "the knee went %.3g rad into its stop (transition %.3g)",
              deepest, m->lim_transition[0]);
    if (damping > 0)
        CHECK_MSG(lost > 0.05 * ke0, "damping dissipated %.3g J of %.3g J", lost, ke0);
    CHECK_MSG(drift < 1e-8 * ke0, "damping %g: energy balance off by %.3g J of %.3g J", damping,
              drift, ke0);
    printf("  damping %g: knee %.3f rad into the stop, dissipated %.4f J, balance error %.2e J of %.3f J\n",
           damping, deepest, lost, drift, ke0);
    free(m);
    free(d);
}

/* a limits file in OpenSim's units, and errors that name the file and line */
static void test_file(const char *dir)
{
    char path[512], err[STANCE_ERR_MAX];
    stance_model *m = limited_fixture(0.0);
    int i, knee;
    static const struct { const char *text, *expect; } bad[] = {
        { "limit a knee_angle -120 -5 10 20 0.25\n", ":1: limit: expected" },
        { "limit a nowhere -120 -5 10 20 0.25 10\n", ":1: limit: unknown coordinate \"nowhere\"" },
        { "limit a foot_twist -10 5 10 20 0.25 10\n", ":1: limit: coordinate \"foot_twist\" is locked" },
        { "\nlimit a knee_angle -5 -5 10 20 0.25 10\n", ":2: limit: LOWER must be < UPPER" },
        { "limit a knee_angle -120 -5 -1 20 0.25 10\n", ":1: limit: K_LOWER must be >= 0" },
        { "limit a knee_angle -120 -5 10 20 -0.1 10\n", ":1: limit: DAMPING must be >= 0" },
        { "limit a knee_angle -120 -5 10 20 0.25 0\n", ":1: limit: TRANSITION must be > 0" },
        { "limit a knee_angle -120 -5 10 20 x 10\n", ":1:" },
        { "limit a knee_angle -120 -5 10 20 0.25 10\nlimit a hip_flexion -1 1 1 1 0 1\n",
          ":2: limit: duplicate name \"a\"" },
        { "stop a knee_angle -120 -5 10 20 0.25 10\n", ":1: unknown keyword \"stop\" (expected limit)" },
    };
    if (!m) { CHECK(m); return; }
    snprintf(path, sizeof path, "%s/limits.txt", dir);
    CHECK(tf_write(path, "# knee as DeMers 2017; pelvis height in metres\n"
                           "limit knee_stop knee_angle -120 -5 10 20 0.25 10\n"
                           "limit height pelvis_ty 0.5 1.5 20000 5000 30 0.02\n") == 0);
    CHECK_MSG(stance_model_load_limits(m, path, err, sizeof err) == 0, "%s", err);
    knee = 0;
    CHECK(m->nlimit == 2 && m->lim_coord[knee] == stance_coord_index(m, "knee_angle"));
    CHECK_REL(m->lim_lower[0], -120 * DEG, 1e-15);
    CHECK_REL(m->lim_upper[0], -5 * DEG, 1e-15);
    CHECK_REL(m->lim_k_lower[0], 10 / DEG, 1e-15);     /* N m/degree -> N m/rad */
    CHECK_REL(m->lim_k_upper[0], 20 / DEG, 1e-15);
    CHECK_REL(m->lim_damping[0], 0.25 / DEG, 1e-15);
    CHECK_REL(m->lim_transition[0], 10 * DEG, 1e-15);
    CHECK(m->lim_lower[1] == 0.5 && m->lim_k_lower[1] == 2e4 && m->lim_transition[1] == 0.02);
    for (i = 0; i < (int)(sizeof bad / sizeof bad[0]); i++) {
        double keep = m->lim_upper[0];
        int rc;
        CHECK(tf_write(path, bad[i].text) == 0);
        err[0] = 0;
        rc = stance_model_load_limits(m, path, err, sizeof err);
        CHECK_MSG(rc != 0 && strstr(err, path) && strstr(err, bad[i].expect),
                  "case %d: rc %d, message \"%s\", expected \"%s\"", i, rc, err, bad[i].expect);
        CHECK(m->nlimit == 2 && m->lim_upper[0] == keep);   /* unchanged on error */
    }
    /* an empty file removes the limits */
    CHECK(tf_write(path, "# none\n") == 0);
    CHECK(stance_model_load_limits(m, path, err, sizeof err) == 0 && m->nlimit == 0);
    remove(path);
    free(m);
}

/* a model folder keeps its limits through write and load; a folder rewritten without
 * limits loses its limits.txt */
static void test_round_trip(const char *dir)
{
    char err[STANCE_ERR_MAX], sub[512], path[600];
    stance_model *m = limited_fixture(0.7), *back;
    int k;
    if (!m) { CHECK(m); return; }
    snprintf(sub, sizeof sub, "%s/model", dir);
    CHECK_MSG(stance_model_write(m, sub, "test_limit", err, sizeof err) == 0, "%s", err);
    back = stance_model_load(sub, err, sizeof err);
    CHECK_MSG(back != NULL, "%s", err);
    if (back) {
        CHECK(back->nlimit == m->nlimit);
        for (k = 0; k < m->nlimit && k < back->nlimit; k++) {
            CHECK(!strcmp(back->lim_name[k], m->lim_name[k]) && back->lim_coord[k] == m->lim_coord[k]);
            CHECK_REL(back->lim_lower[k], m->lim_lower[k], 1e-15);
            CHECK_REL(back->lim_upper[k], m->lim_upper[k], 1e-15);
            CHECK_REL(back->lim_k_lower[k], m->lim_k_lower[k], 1e-15);
            CHECK_REL(back->lim_k_upper[k], m->lim_k_upper[k], 1e-15);
            CHECK_REL(back->lim_damping[k], m->lim_damping[k], 1e-15);
            CHECK_REL(back->lim_transition[k], m->lim_transition[k], 1e-15);
        }
        stance_model_free(back);
    }
    m->nlimit = 0;
    CHECK_MSG(stance_model_write(m, sub, "test_limit", err, sizeof err) == 0, "%s", err);
    snprintf(path, sizeof path, "%s/limits.txt", sub);
    CHECK_MSG(access(path, F_OK) != 0, "%s still exists after writing a model without limits", path);
    back = stance_model_load(sub, err, sizeof err);
    CHECK(back && back->nlimit == 0);
    stance_model_free(back);
    {
        static const char *const f[5] = { "model.txt", "bodies.txt", "functions.txt", "joints.txt",
                                          "muscles.txt" };
        for (k = 0; k < 5; k++) {
            snprintf(path, sizeof path, "%s/%s", sub, f[k]);
            remove(path);
        }
        rmdir(sub);
    }
    free(m);
}

int main(void)
{
    char dir[] = "/tmp/stance_test_limit_XXXXXX";
    stance_model *m = limited_fixture(0.8);
    CHECK(m != NULL);
    if (m) {
        test_gradient(m);
        test_closed_form(m);
        test_smooth(m);
        free(m);
    }
    test_energy(0.0);
    test_energy(3.0);
    if (mkdtemp(dir)) {
        test_file(dir);
        test_round_trip(dir);
        rmdir(dir);
    } else {
        CHECK(!"mkdtemp");
    }
    return check_report("test_limit");
}
