/* tests of src/evaluate/evaluate.c and src/evaluate/svg.c: the measures of Kaminishi et al. (2019) on
 * synthetic traces with closed-form answers, the random baseline against its closed
 * form (mean 0, s.d. 1/√12 for any experimental vector) and against a second,
 * independent generator, the CDF and relative stiffness against the paper's own
 * numbers (Tables 1 and 2), the least-squares fit recovering exact coefficients, the
 * mass above the ankles of gait2392_70 (the paper's 72.0 kg), and the SVG figures
 * parsed back by our XML reader with their elements counted. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "stance/dynamics/dynamics.h"
#include "stance/base/rng.h"
#include "stance/evaluate/evaluate.h"
#include "stance/model/model.h"
#include "stance/sim/posture.h"
#include "stance/evaluate/svg.h"
#include "io/xml.h"

#define PI 3.14159265358979323846
#define MODEL70 "params/model/gait2392_70"

/* ------------------------------------------------------------ integrals (Eq 13) */

static void test_integral(void)
{
    double t[2001], x[2001], v;
    int k, n = 0;
    /* a line, irregular samples, window ends between samples: exact */
    for (k = 0; k <= 40; k++) {
        t[n] = 0.1 * k + 0.013 * (k % 3);
        x[n] = 3.0 - 2.0 * t[n];
        n++;
    }
    v = stance_eval_integral(n, t, x, 0.55, 3.21);
    /* ∫ (3 − 2t) = 3 (b − a) − (b² − a²) */
    CHECK_NEAR(v, 3.0 * (3.21 - 0.55) - (3.21 * 3.21 - 0.55 * 0.55), 1e-12);
    CHECK_NEAR(stance_eval_window_mean(n, t, x, 1.0, 3.0), 3.0 - 2.0 * 2.0, 1e-12);
    /* a window outside the samples, a reversed window, too few samples: NaN */
    CHECK(isnan(stance_eval_integral(n, t, x, -0.1, 1.0)));
    CHECK(isnan(stance_eval_integral(n, t, x, 1.0, 10.0)));
    CHECK(isnan(stance_eval_integral(n, t, x, 2.0, 1.0)));
    CHECK(isnan(stance_eval_integral(1, t, x, 0.0, 0.0)));
    /* empty window */
    CHECK_NEAR(stance_eval_integral(n, t, x, 1.5, 1.5), 0.0, 0.0);
    /* a parabola on a uniform grid h, window on grid points: the trapezoidal rule is
     * exact + h² (b − a) f'' / 12 with f'' = 2 */
    n = 0;
    for (k = 0; k <= 2000; k++) {
        t[n] = 0.001 * k;
        x[n] = t[n] * t[n];
        n++;
    }
    v = stance_eval_integral(n, t, x, 0.3, 1.7);
    CHECK_NEAR(v, (1.7 * 1.7 * 1.7 - 0.3 * 0.3 * 0.3) / 3.0 + 1e-6 * 1.4 * 2.0 / 12.0, 1e-12);
}

static void test_integrated_activation(void)
{
    /* onset 0.5 s, samples every 1 ms from 0 to 1 s. Baseline: a line 0.1 + 0.2 (t −
     * 0.5) before the onset, so its mean over [0.35, 0.45] is 0.1 + 0.2 (−0.1) = 0.08.
     * After the onset a = 0.08 + 0.5 (t − onset) on [0.5, 1]: the response
     * ∫_{0.57}^{0.77} 0.5 (t − 0.5) dt = 0.25 (0.27² − 0.07²) = 0.017. */
    double t[1001], a[1001], base, ia;
    int k;
    for (k = 0; k <= 1000; k++) {
        t[k] = 0.001 * k;
        a[k] = t[k] < 0.5 ? 0.1 + 0.2 * (t[k] - 0.5) : 0.08 + 0.5 * (t[k] - 0.5);
    }
    /* the samples straddle the kink at 0.5 only at a sample (k = 500): exact.
     * a(0.5) from the first branch is 0.1, from the second 0.08: use the second */
    ia = stance_eval_integrated_activation(1001, t, a, 0.5, &base);
    CHECK_NEAR(base, 0.08, 1e-12);
    CHECK_NEAR(ia, 0.25 * (0.27 * 0.27 - 0.07 * 0.07), 1e-12);
    /* a constant activation has no response */
    for (k = 0; k <= 1000; k++) a[k] = 0.3;
    CHECK_NEAR(stance_eval_integrated_activation(1001, t, a, 0.5, NULL), 0.0, 1e-14);
    /* a rectangular pulse of height 0.2 over [0.6, 0.7] on a baseline 0.05: 0.02 */
    for (k = 0; k <= 1000; k++) a[k] = (k >= 600 && k <= 700) ? 0.25 : 0.05;
    /* the interpolant ramps over one sample at each edge: 0.2 (0.1 + 0.001) */
    CHECK_NEAR(stance_eval_integrated_activation(1001, t, a, 0.5, &base), 0.2 * 0.101, 1e-12);
    CHECK_NEAR(base, 0.05, 1e-15);
    /* a run that ended before onset + 0.27: NaN */
    CHECK(isnan(stance_eval_integrated_activation(760, t, a, 0.5, NULL)));
    /* an onset earlier than the baseline window: NaN */
    CHECK(isnan(stance_eval_integrated_activation(1001, t, a, 0.1, NULL)));
}

/* ------------------------------------------------------------ vectors (Eq 14) */

static void test_vectors(void)
{
    double x[5] = { 1, 2, 4, -1, 0 }, n[5], s[5];
    double a[3] = { 1, 0, 0 }, b[3] = { 1, 1, 0 }, c[3] = { -2, 0, 0 }, z[3] = { 0, 0, 0 };
    double w[12];
    int k, half;
    CHECK(stance_eval_normalize_max(5, x, n) == 0);
    CHECK_NEAR(n[0], 0.25, 0);
    CHECK_NEAR(n[1], 0.5, 0);
    CHECK_NEAR(n[2], 1.0, 0);
    CHECK_NEAR(n[3], 0.0, 0);       /* below baseline: no response */
    CHECK_NEAR(n[4], 0.0, 0);
    stance_eval_to_signed(5, n, s);
    CHECK_NEAR(s[0], -0.5, 0);
    CHECK_NEAR(s[2], 1.0, 0);
    CHECK_NEAR(s[3], -1.0, 0);
    x[0] = -1; x[1] = 0; x[2] = -3; x[3] = -1; x[4] = 0;
    CHECK(stance_eval_normalize_max(5, x, n) == -1 && isnan(n[0]));
    x[1] = NAN; x[2] = 1;
    CHECK(stance_eval_normalize_max(5, x, n) == -1);

    CHECK_NEAR(stance_eval_cosine(3, a, b), 1.0 / sqrt(2.0), 1e-15);
    CHECK_NEAR(stance_eval_cosine(3, a, c), -1.0, 0);
    CHECK_NEAR(stance_eval_cosine(3, b, b), 1.0, 1e-15);
    {
        double o[3] = { 0, 0, 5 }, b3[3] = { 3, 6, 9 }, e[3] = { 1, 2, 2 };
        CHECK_NEAR(stance_eval_cosine(3, a, o), 0.0, 0);
        /* scale invariance and a closed form: (1,2,2)·(1,2,3) = 11, |.| 3 and √14 */
        CHECK_NEAR(stance_eval_cosine(3, e, b3), 11.0 / (3.0 * sqrt(14.0)), 1e-15);
    }
    CHECK(isnan(stance_eval_cosine(3, a, z)));

    /* argmax and the resultant */
    for (k = 0; k < 12; k++) w[k] = 0.0;
    w[3] = 1.0;
    CHECK(stance_eval_argmax(12, w) == 3);
    CHECK_NEAR(stance_eval_resultant(w, &half), 90.0, 1e-12);
    CHECK(half == 90 && !strcmp(stance_eval_half_name(half), "forward"));
    w[3] = 0.0; w[1] = 1.0;           /* 30°: nearest axis 0° */
    CHECK_NEAR(stance_eval_resultant(w, &half), 30.0, 1e-12);
    CHECK(half == 0);
    w[1] = 0.0; w[10] = 1.0; w[8] = 1.0;   /* 300° + 240° → 270° */
    CHECK_NEAR(stance_eval_resultant(w, &half), 270.0, 1e-9);
    CHECK(half == 270);
    for (k = 0; k < 12; k++) w[k] = 1.0;    /* uniform: no resultant */
    CHECK(isnan(stance_eval_resultant(w, &half)) && half == -1);
    w[0] = NAN;
    CHECK(stance_eval_argmax(12, w) == 1);
    CHECK(stance_eval_muscle_index("esp") == 0 && stance_eval_muscle_index("med_gas_l") == 5
          && stance_eval_muscle_index("soleus_r") == -1);
}

/* ------------------------------------------------------------ random baseline (Eq 15) */

/* a second generator for the independent estimate: the 64-bit LCG of Knuth's MMIX,
 * top 53 bits */
static double lcg_uniform(uint64_t *s)
{
    *s = *s * UINT64_C(6364136223846793005) + UINT64_C(1442695040888963407);
    return (double)(*s >> 11) * (1.0 / 9007199254740992.0);
}

static void test_random_baseline(void)
{
    const double sd_exact = 1.0 / sqrt(12.0);
    double v1[12], v2[12], mean, sd, mean2, sd2, um = 0.0, uv = 0.0;
    stance_rng r1, r2;
    uint64_t s = 12345;
    long i;
    int k, same = 1;
    /* a one-hot vector, a generic one (as a normalised response mapped to [−1, 1]) */
    for (k = 0; k < 12; k++) {
        v1[k] = k == 2 ? 1.0 : -1.0;
        v2[k] = cos(0.7 * k) * 0.8 + 0.1 * k - 0.3;
    }
    /* the generator: determinism, uniform moments over 1e6 draws */
    stance_rng_seed(&r1, 7);
    stance_rng_seed(&r2, 7);
    for (i = 0; i < 1000; i++)
        if (stance_rng_next(&r1) != stance_rng_next(&r2)) same = 0;
    CHECK(same);
    stance_rng_seed(&r2, 8);
    CHECK(stance_rng_next(&r1) != stance_rng_next(&r2));
    for (i = 0; i < 1000000; i++) {
        double u = stance_rng_uniform(&r1);
        if (!(u >= 0 && u < 1)) same = 0;
        um += u;
        uv += (u - 0.5) * (u - 0.5);
    }
    CHECK(same);
    CHECK_NEAR(um / 1e6, 0.5, 2e-3);          /* s.e. 2.9e-4 */
    CHECK_NEAR(uv / 1e6, 1.0 / 12.0, 1e-3);   /* s.e. 7.5e-5 */

    /* the baseline: closed form mean 0, s.d. 1/√12 for ANY vector. With 1e5 trials
     * the standard error of the mean is sd/√1e5 = 9.1e-4 and that of the s.d. about
     * 6e-4: tolerances 4.5e-3 and 3e-3 (5 standard errors) */
    CHECK(stance_eval_random_baseline(12, v1, STANCE_EVAL_RANDOM_TRIALS, STANCE_EVAL_RANDOM_SEED,
                                      &mean, &sd) == 0);
    CHECK_NEAR(mean, 0.0, 4.5e-3);
    CHECK_NEAR(sd, sd_exact, 3e-3);
    CHECK(stance_eval_random_baseline(12, v2, STANCE_EVAL_RANDOM_TRIALS, 99, &mean2, &sd2) == 0);
    CHECK_NEAR(mean2, 0.0, 4.5e-3);
    CHECK_NEAR(sd2, sd_exact, 3e-3);
    /* same seed, same bits */
    {
        double m3, s3;
        stance_eval_random_baseline(12, v1, STANCE_EVAL_RANDOM_TRIALS, STANCE_EVAL_RANDOM_SEED, &m3, &s3);
        CHECK(m3 == mean && s3 == sd);
    }
    /* independent estimate: another generator, a two-pass mean and s.d. */
    {
        const long N = 200000;
        double *c = malloc((size_t)N * sizeof *c), m = 0.0, q = 0.0, vv = 0.0;
        if (!c) { CHECK(!"out of memory"); return; }
        for (k = 0; k < 12; k++) vv += v2[k] * v2[k];
        for (i = 0; i < N; i++) {
            double dot = 0.0, rr = 0.0;
            for (k = 0; k < 12; k++) {
                double x = -1.0 + 2.0 * lcg_uniform(&s);
                dot += x * v2[k];
                rr += x * x;
            }
            c[i] = dot / sqrt(rr * vv);
            m += c[i];
        }
        m /= (double)N;
        for (i = 0; i < N; i++) q += (c[i] - m) * (c[i] - m);
        q = sqrt(q / (double)(N - 1));
        free(c);
        /* both estimates of the same quantities: difference of two estimates, each
         * with the standard errors above (N = 2e5 halves the variance of this one) */
        CHECK_NEAR(mean2, m, 5e-3);
        CHECK_NEAR(sd2, q, 3.5e-3);
        CHECK_NEAR(q, sd_exact, 2.5e-3);
    }
    /* the paper's Table 1 random rows are consistent with the closed form */
    CHECK_NEAR(0.288, sd_exact, 2e-3);
    CHECK_NEAR(0.290, sd_exact, 2e-3);
    /* refusals */
    for (k = 0; k < 12; k++) v1[k] = 0.0;
    CHECK(stance_eval_random_baseline(12, v1, 1000, 1, &mean, &sd) == -1 && isnan(mean) && isnan(sd));
    CHECK(stance_eval_random_baseline(12, v2, 1, 1, &mean, &sd) == -1);
}

static void test_cdf(void)
{
    /* Table 1 of the paper: simulation row, random mean ± s.d., cumulative row */
    static const double sim[6] = { 0.698, 0.261, 0.871, 0.559, 0.929, 0.627 };
    static const double rm[6] = { 1.40e-3, 1.70e-3, -2.91e-4, 1.31e-5, 1.64e-4, -3.94e-4 };
    static const double rs[6] = { 0.288, 0.289, 0.290, 0.289, 0.290, 0.289 };
    static const double cum[6] = { 0.992, 0.815, 0.999, 0.973, 0.999, 0.985 };
    int k;
    CHECK_NEAR(stance_normal_cdf(0.0), 0.5, 1e-16);
    CHECK_NEAR(stance_normal_cdf(1.959963984540054), 0.975, 1e-12);
    CHECK_NEAR(stance_normal_cdf(-1.0), 0.15865525393145705, 1e-14);
    CHECK_NEAR(stance_normal_cdf(3.0) + stance_normal_cdf(-3.0), 1.0, 1e-15);
    CHECK_NEAR(stance_normal_cdf(-8.0), 6.22096057427178e-16, 1e-27);
    for (k = 0; k < 6; k++) {
        /* the paper's values are rounded to 3 digits: half a unit of the last */
        double p = stance_eval_cdf(sim[k], rm[k], rs[k]);
        CHECK_MSG(fabs(p - cum[k]) <= 0.0005 + 1e-9, "muscle %d: %.5f vs %.3f", k, p, cum[k]);
    }
    CHECK(isnan(stance_eval_cdf(0.5, 0.0, 0.0)));
}

/* ------------------------------------------------------------ passive stiffness */

static void test_passive(void)
{
    double f0[3] = { 1000, 2000, 500 }, aff[3] = { 0.1, 0.2, 0.5 }, fl[3] = { 0.9, 1.0, 0.7 };
    double fv[3] = { 1.1, 1.0, 0.8 }, fpe[3] = { 0.05, 0.0, 0.3 }, arm[3] = { 0.04, -0.05, 0.0 };
    double T = stance_eval_passive_torque(3, f0, aff, fl, fv, fpe, arm);
    CHECK_NEAR(T, 1000 * (0.1 * 0.9 * 1.1 + 0.05) * 0.04 + 2000 * (0.2) * -0.05, 1e-12);
    CHECK_NEAR(stance_eval_ff_activation(0.0, 0.01), 0.01, 0);
    CHECK_NEAR(stance_eval_ff_activation(0.3, 0.01), 0.3, 0);
    CHECK_NEAR(stance_eval_ff_activation(1.5, 0.01), 1.0, 0);
    CHECK_NEAR(stance_eval_ff_activation(NAN, 0.01), 0.01, 0);
}

static void test_fit(void)
{
    enum { N = 71 };
    double th[N], dth[N], ddth[N], T[N], kbic[4], c[4], rms;
    const double K = 67.0, B = 2.9, I = 0.12, C = -9.6;
    int i;
    /* a trajectory like the first 70 ms of a perturbation: θ = 0.07 + 0.3 t² + 0.02
     * sin(40 t) (rad), with its exact derivatives */
    for (i = 0; i < N; i++) {
        double t = 0.001 * i;
        th[i] = 0.07 + 0.3 * t * t + 0.02 * sin(40.0 * t);
        dth[i] = 0.6 * t + 0.8 * cos(40.0 * t);
        ddth[i] = 0.6 - 32.0 * sin(40.0 * t);
        /* the restoring torque is −T */
        T[i] = -(K * th[i] + B * dth[i] + I * ddth[i] + C);
    }
    CHECK(stance_eval_fit_passive(N, th, dth, ddth, T, kbic, &rms) == 0);
    CHECK_REL(kbic[0], K, 1e-9);
    CHECK_REL(kbic[1], B, 1e-9);
    CHECK_REL(kbic[2], I, 1e-9);
    CHECK_REL(kbic[3], C, 1e-9);
    CHECK(rms < 1e-10);
    /* noisy data: the least-squares residual is orthogonal to every column */
    for (i = 0; i < N; i++) T[i] = 5.0 * th[i] - 0.3 * dth[i] + 0.01 * ddth[i] + 2.0 + 0.05 * sin(7.3 * i * i);
    CHECK(stance_eval_lsq4(N, th, dth, ddth, T, c, &rms) == 0);
    {
        double g[4] = { 0, 0, 0, 0 }, ss = 0.0;
        for (i = 0; i < N; i++) {
            double r = T[i] - (c[0] * th[i] + c[1] * dth[i] + c[2] * ddth[i] + c[3]);
            g[0] += r * th[i];
            g[1] += r * dth[i];
            g[2] += r * ddth[i];
            g[3] += r;
            ss += r * r;
        }
        CHECK_NEAR(g[0], 0.0, 1e-10);
        CHECK_NEAR(g[1], 0.0, 1e-10);
        CHECK_NEAR(g[2], 0.0, 1e-9);
        CHECK_NEAR(g[3], 0.0, 1e-10);
        CHECK_NEAR(rms, sqrt(ss / N), 1e-12);
        CHECK(rms > 0.01);
    }
    /* rank deficiency (θ̇ a multiple of θ), too few samples: refused */
    for (i = 0; i < N; i++) dth[i] = 3.0 * th[i];
    CHECK(stance_eval_lsq4(N, th, dth, ddth, T, c, NULL) == -1 && isnan(c[0]));
    CHECK(stance_eval_lsq4(3, th, ddth, T, T, c, NULL) == -1);
}

static void test_relative_stiffness(void)
{
    /* Table 2, first row: K = 1.17 N m/deg, m = 72.0 kg, g = 9.80665, h = 0.914 m */
    double K = 1.17 * 180.0 / PI;
    CHECK_NEAR(stance_eval_relative_stiffness(K, 72.0, STANCE_EVAL_G, 0.914), 0.208, 5e-4);
    /* last row: 4.55 N m/deg → 0.808 */
    CHECK_NEAR(stance_eval_relative_stiffness(4.55 * 180.0 / PI, 72.0, STANCE_EVAL_G, 0.914), 0.808, 5e-4);
    CHECK(isnan(stance_eval_relative_stiffness(1.0, 0.0, 9.8, 1.0)));
}

static void test_above_ankle(void)
{
    char err[STANCE_ERR_MAX];
    stance_model *m = stance_model_load(MODEL70, err, sizeof err);
    stance_data *d;
    double mass, h, expect = 0.0, floor_y;
    int b;
    if (!m) {
        CHECK_MSG(0, "%s", err);
        return;
    }
    d = calloc(1, sizeof *d);
    if (!d) { CHECK(!"out of memory"); stance_model_free(m); return; }
    stance_data_init(m, d);
    if (stance_posture_load("params/posture/quiet_stance.txt", m, d->q, &floor_y, err, sizeof err))
        CHECK_MSG(0, "%s", err);
    stance_kinematics(m, d);
    CHECK(stance_eval_above_ankle(m, d, &mass, &h) == 0);
    /* independently: every body but those named talus, calcn, toes */
    for (b = 1; b < m->nbody; b++)
        if (strncmp(m->body_name[b], "talus", 5) && strncmp(m->body_name[b], "calcn", 5)
            && strncmp(m->body_name[b], "toes", 4))
            expect += m->body_mass[b];
    CHECK_NEAR(mass, expect, 1e-12);
    /* the paper's Table 2 caption: 72.0 kg (gait2392) */
    CHECK_NEAR(mass, 72.0, 0.05);
    /* the paper's h = 0.914 m (0.914 ± 3.65e-4 over its simulations) */
    CHECK_MSG(fabs(h - 0.914) < 2e-3, "h = %.4f m", h);
    printf("mass above the ankles %.4f kg, body mass center %.4f m above the ankles\n", mass, h);
    free(d);
    stance_model_free(m);
}

/* ------------------------------------------------------------ SVG */

/* the file f rewound into a NUL-terminated heap buffer */
static char *slurp(FILE *f, size_t *len)
{
    long n;
    char *buf;
    fflush(f);
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) return NULL;
    buf = malloc((size_t)n + 1);
    if (!buf) return NULL;
    if (fread(buf, 1, (size_t)n, f) != (size_t)n) { free(buf); return NULL; }
    buf[n] = '\0';
    *len = (size_t)n;
    return buf;
}

/* elements named `name` (with class cls if not NULL) in the tree, and the number of
 * coordinate pairs in the points attribute of each into pts (if not NULL, cap slots) */
static int count_elems(const stance_xml_node *n, const char *name, const char *cls, int *pts, int cap)
{
    int c = 0;
    const stance_xml_node *k;
    if (!strcmp(n->name, name)) {
        const char *a = stance_xml_attr_get(n, "class");
        if (!cls || (a && !strcmp(a, cls))) {
            const char *p = stance_xml_attr_get(n, "points");
            if (pts && c < cap) {
                int np = 0;
                for (; p && *p; p++)
                    if (*p == ',') np++;
                pts[0] = np;
            }
            c = 1;
        }
    }
    for (k = n->child; k; k = k->next) {
        int got = count_elems(k, name, cls, pts ? pts + c : NULL, cap - c);
        c += got;
    }
    return c;
}

static stance_xml_node *parse_svg(FILE *f, const char *what)
{
    char err[512];
    size_t len = 0;
    char *text = slurp(f, &len);
    stance_xml_node *root;
    if (!text) { CHECK_MSG(0, "%s: cannot read back", what); return NULL; }
    root = stance_xml_parse(text, len, what, err, sizeof err);
    CHECK_MSG(root != NULL, "%s: not well-formed XML: %s", what, err);
    if (root) CHECK(!strcmp(root->name, "svg") && stance_xml_attr_get(root, "xmlns")
                    && !strcmp(stance_xml_attr_get(root, "xmlns"), "http://www.w3.org/2000/svg"));
    free(text);
    return root;
}

static void test_svg(void)
{
    FILE *f;
    stance_xml_node *root;
    int pts[64], k, i, ok;
    /* Fig 3B */
    f = tmpfile();
    if (!f) { CHECK(!"tmpfile"); return; }
    CHECK(stance_svg_fig3b(f, 201) == 0);
    root = parse_svg(f, "fig3b");
    if (root) {
        CHECK(count_elems(root, "rect", "window", NULL, 0) == 1);
        CHECK(count_elems(root, "polyline", "profile", pts, 64) == 1);
        CHECK(pts[0] == 201);
    }
    stance_xml_free(root);
    fclose(f);

    /* Fig 5: 22 lines over 7 directions, one missing mean, one missing s.d. */
    {
        double dirs[7] = { 270, 300, 330, 0, 30, 60, 90 }, mean[22 * 7], sd[22 * 7];
        const char *names[22];
        char nb[22][32];
        for (i = 0; i < 22; i++) {
            snprintf(nb[i], sizeof nb[i], "%c_group<%d>&", i % 2 ? 'd' : 'p', i / 2);
            names[i] = nb[i];
            for (k = 0; k < 7; k++) {
                mean[i * 7 + k] = 1.0 + 0.1 * sin(i + k);
                sd[i * 7 + k] = 0.05;
            }
        }
        mean[3 * 7 + 2] = NAN;
        sd[4 * 7 + 1] = NAN;
        f = tmpfile();
        if (!f) { CHECK(!"tmpfile"); return; }
        CHECK(stance_svg_fig5(f, 7, dirs, 22, names, mean, sd, "test & title") == 0);
        root = parse_svg(f, "fig5");
        if (root) {
            CHECK(count_elems(root, "polyline", "mean", pts, 64) == 22);
            ok = 1;
            for (i = 0; i < 22; i++) ok &= pts[i] == (i == 3 ? 6 : 7);
            CHECK(ok);
            CHECK(count_elems(root, "line", "sd", NULL, 0) == 22 * 7 - 2);
            CHECK(count_elems(root, "g", "legend", NULL, 0) == 22);
        }
        stance_xml_free(root);
        fclose(f);
    }

    /* Fig 6A: 2 rows × 6 columns, one chart without data, experiment for 2 columns */
    {
        double sim[2 * 6 * 12], ex[6 * 12], simil[12];
        const char *rows[2] = { "u1", "u2" };
        for (i = 0; i < 2 * 6 * 12; i++) sim[i] = 0.5 + 0.5 * sin(0.3 * i);
        for (i = 0; i < 6 * 12; i++) ex[i] = (i / 12 == 1 || i / 12 == 4) ? 0.5 + 0.4 * cos(0.5 * i) : NAN;
        for (i = 0; i < 12; i++) simil[i] = (i == 5) ? NAN : 0.1 * i;
        sim[(1 * 6 + 3) * 12 + 4] = NAN;
        f = tmpfile();
        if (!f) { CHECK(!"tmpfile"); return; }
        CHECK(stance_svg_fig6(f, 2, rows, 6, stance_eval_muscle_abbr, sim, ex, simil) == 0);
        root = parse_svg(f, "fig6");
        if (root) {
            CHECK(count_elems(root, "g", "chart", NULL, 0) == 12);
            CHECK(count_elems(root, "polygon", "sim", pts, 64) == 11);
            ok = 1;
            for (i = 0; i < 11; i++) ok &= pts[i] == 12;
            CHECK(ok);
            CHECK(count_elems(root, "polygon", "exp", pts, 64) == 4);
            CHECK(pts[0] == 12);
            CHECK(count_elems(root, "text", "similarity", NULL, 0) == 11);
        }
        stance_xml_free(root);
        fclose(f);
    }
    /* a long row label ("name (|u_ff|^2 = x)") is broken into two lines that fit
       the 150 px margin left of the first radar (at 12 px, a character is at most
       about 7.5 px wide); a short one stays on one line */
    {
        double sim[2 * 12];
        const char *rows[2] = { "uff_balanced_n6.39 (|u_ff|^2 = 6.39)", "short" };
        const char *cols[1] = { "c" };
        const stance_xml_node *t;
        int nlab = 0, fits = 1;
        for (i = 0; i < 2 * 12; i++) sim[i] = 0.5;
        f = tmpfile();
        if (!f) { CHECK(!"tmpfile"); return; }
        stance_svg_fig6(f, 2, rows, 1, cols, sim, NULL, NULL);
        root = parse_svg(f, "fig6 labels");
        if (root) {
            for (t = root->child; t; t = t->next) {
                const char *cl = stance_xml_attr_get(t, "class");
                if (strcmp(t->name, "text") || !cl || strcmp(cl, "rowlabel")) continue;
                nlab++;
                if (atof(stance_xml_attr_get(t, "x")) + 7.5 * (double)strlen(t->text ? t->text : "") > 150) fits = 0;
            }
            CHECK(nlab == 3);
            CHECK(fits);
        }
        stance_xml_free(root);
        fclose(f);
    }
    /* a radar point lands where the paper draws it: 90° (forward) straight up */
    {
        double sim[12] = { 0 }, cx, cy;
        const char *rows[1] = { "r" }, *cols[1] = { "c" };
        const stance_xml_node *poly;
        sim[3] = 1.0;
        f = tmpfile();
        if (!f) { CHECK(!"tmpfile"); return; }
        stance_svg_fig6(f, 1, rows, 1, cols, sim, NULL, NULL);
        root = parse_svg(f, "fig6 single");
        poly = NULL;
        if (root) {
            const stance_xml_node *g;
            for (g = root->child; g && !poly; g = g->next)
                if (!strcmp(g->name, "g") && stance_xml_attr_get(g, "class")
                    && !strcmp(stance_xml_attr_get(g, "class"), "chart")) {
                    const stance_xml_node *c1;
                    for (c1 = g->child; c1; c1 = c1->next)
                        if (!strcmp(c1->name, "polygon")) poly = c1;
                    /* the centre from the first ring */
                    cx = atof(stance_xml_attr_get(g->child, "cx"));
                    cy = atof(stance_xml_attr_get(g->child, "cy"));
                    if (poly) {
                        double px[12], py[12];
                        const char *p = stance_xml_attr_get(poly, "points");
                        int np = 0;
                        while (np < 12 && sscanf(p, "%lf,%lf", &px[np], &py[np]) == 2) {
                            np++;
                            p = strchr(p, ' ');
                            if (!p) break;
                            p++;
                        }
                        CHECK(np == 12);
                        CHECK_NEAR(px[3], cx, 0.01);
                        CHECK(py[3] < cy - 50);           /* up: smaller y */
                        CHECK_NEAR(px[0], cx, 0.01);      /* zero radius elsewhere */
                    }
                }
        }
        CHECK(poly != NULL);
        stance_xml_free(root);
        fclose(f);
    }
}

/* the stance map: one cell per row and direction, classed by its state; a fallen cell
 * prints T_fall, a standing one J, "u" only where a standing cell fell unperturbed */
static const stance_xml_node *cell_text(const stance_xml_node *n, int want, int *seen)
{
    const stance_xml_node *k, *got;
    const char *a = stance_xml_attr_get(n, "class");
    if (!strcmp(n->name, "g") && a && !strncmp(a, "cell", 4)) {
        if ((*seen)++ == want)
            for (k = n->child; k; k = k->next)
                if (!strcmp(k->name, "text") && !stance_xml_attr_get(k, "class")) return k;
        return NULL;
    }
    for (k = n->child; k; k = k->next)
        if ((got = cell_text(k, want, seen)) != NULL) return got;
    return NULL;
}

static void test_stance_map(void)
{
    int state[2 * 12], marks[2 * 12], i, seen;
    double tf[2 * 12], j[2 * 12];
    const char *rows[2] = { "a (|u_ff|^2 = 1.00)", "b & c" };
    const stance_xml_node *t;
    stance_xml_node *root;
    FILE *f;
    for (i = 0; i < 24; i++) {
        state[i] = i < 12 ? STANCE_SVG_CELL_STOOD : STANCE_SVG_CELL_ROBUST;
        tf[i] = 5.0;
        j[i] = 0.5 + i;
        marks[i] = 0;
    }
    state[2] = state[3] = STANCE_SVG_CELL_FELL;   /* 60, 90 deg of row a */
    tf[3] = 4.5;
    state[13] = STANCE_SVG_CELL_NONE;
    marks[0] = marks[20] = STANCE_SVG_MARK_STILL;
    marks[2] = STANCE_SVG_MARK_STILL | STANCE_SVG_MARK_SMALL;   /* fallen: no mark */
    marks[5] = STANCE_SVG_MARK_SMALL;
    marks[20] |= STANCE_SVG_MARK_SMALL;
    marks[13] = STANCE_SVG_MARK_SMALL;              /* no controller: no mark */
    marks[6] = STANCE_SVG_MARK_LONG;
    marks[3] = STANCE_SVG_MARK_LONG;                /* fallen: no mark */
    marks[7] = marks[14] = STANCE_SVG_MARK_GAIN | STANCE_SVG_MARK_LONG;
    marks[2] |= STANCE_SVG_MARK_GAIN;               /* fallen: no mark */
    f = tmpfile();
    if (!f) { CHECK(!"tmpfile"); return; }
    CHECK(stance_svg_stance_map(f, 2, rows, state, tf, j, marks, 1, NULL) == 0);
    root = parse_svg(f, "stance map");
    if (root) {
        CHECK(count_elems(root, "g", "cell stood", NULL, 0) == 10);
        CHECK(count_elems(root, "g", "cell fell", NULL, 0) == 2);
        CHECK(count_elems(root, "g", "cell robust", NULL, 0) == 11);
        CHECK(count_elems(root, "g", "cell none", NULL, 0) == 1);
        CHECK(count_elems(root, "text", "still", NULL, 0) == 2);
        CHECK(count_elems(root, "text", "small", NULL, 0) == 2);
        CHECK(count_elems(root, "text", "long", NULL, 0) == 3);
        CHECK(count_elems(root, "text", "gain", NULL, 0) == 2);
        seen = 0;
        t = cell_text(root, 3, &seen);             /* row a, 90 deg: fell at 4.5 s */
        CHECK(t && t->text && !strcmp(t->text, "4.50"));
        seen = 0;
        t = cell_text(root, 1, &seen);             /* row a, 30 deg: stood, J 1.5 */
        CHECK(t && t->text && !strcmp(t->text, "1.5"));
        seen = 0;
        t = cell_text(root, 13, &seen);            /* row b, 30 deg: no controller */
        CHECK(t && t->text && !strcmp(t->text, "-"));
        CHECK(count_elems(root, "text", "rowlabel", NULL, 0) == 3);
    }
    stance_xml_free(root);
    fclose(f);
}

int main(void)
{
    test_integral();
    test_integrated_activation();
    test_vectors();
    test_random_baseline();
    test_cdf();
    test_passive();
    test_fit();
    test_relative_stiffness();
    test_above_ankle();
    test_svg();
    test_stance_map();
    return check_report("test_evaluate");
}
