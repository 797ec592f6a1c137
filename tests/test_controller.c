/* Tests of the neural controller (include/stance/control/controller.h):
 *  - Eqs 1–3 against the formula evaluated here, on random and on recorded inputs
 *    (lengths of the 70-muscle model at a perturbed pose), clamps at 0 and 1 included;
 *  - the grouping rule against params/controller/groups.txt for all 70 muscles, against
 *    anatomy (sign conventions), its use of the pose, its topology against moment arms;
 *  - the shipped zero-delay-p2d2-paper.txt against 2 x Eq 8 typed here;
 *  - parser errors by class, each with its file and line;
 *  - mirroring r <-> l. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "rand.h"
#include "stance/control/controller.h"
#include "stance/muscle/path.h"

#define MODEL70  "params/model/gait2392_70"
#define GROUPS   "params/controller/groups.txt"
#define P2D2     "params/controller/zero-delay-p2d2-paper.txt"

/* Eq 8 of Kaminishi et al. (2019): [kp, kd] = [rp P, rd D] per group, typed from the paper */
static const struct { const char *group; double rp, rd; } eq8[11] = {
    { "lumbar_extensor",   0.50, 0.23 },
    { "lumbar_flexor",     0.48, 0.11 },
    { "hip_extensor",      0.45, 0.05 },
    { "hip_flexor",        0.50, 0.16 },
    { "knee_extensor",     0.33, 0.05 },
    { "knee_flexor",       0.28, 0.23 },
    { "ankle_extensor",    0.17, 0.06 },
    { "ankle_flexor",      0.30, 0.27 },
    { "subtalar_evertor",  0.50, 0.11 },
    { "subtalar_invertor", 0.49, 0.05 },
    { "biarticular",       0.39, 0.05 },
};

/* Eqs 1–3, written out independently of src/control/controller.c */
static double eq123(double uff, double kp, double kd, double L, double Ld, double L0,
                    double vmax_fibre_lengths, double lopt)
{
    double vmax_mps = vmax_fibre_lengths * lopt;
    double ufb = kp * (L - L0) / L0 + kd * (Ld - 0.0) / vmax_mps;
    double u = uff + ufb;
    return u < 0 ? 0 : (u > 1 ? 1 : u);
}

/* ------------------------------------------------------------ Eqs 1–3 */

static void test_eval_random(const stance_model *m)
{
    stance_controller c;
    double L0[STANCE_MAX_MTU], L[STANCE_MAX_MTU], Ld[STANCE_MAX_MTU], u[STANCE_MAX_MTU];
    unsigned long long s = 12345;
    int trial, i, g, nlo = 0, nhi = 0, nmid = 0, worst_ok = 1;
    memset(&c, 0, sizeof c);
    c.nmtu = m->nmtu;
    stance_controller_vmax(m, c.vmax);
    for (i = 0; i < m->nmtu; i++)
        CHECK_NEAR(c.vmax[i], m->mtu_vmax[i] * m->mtu_lopt[i], 0.0);
    for (trial = 0; trial < 200; trial++) {
        for (g = 0; g < STANCE_NGROUP; g++) {
            c.kp[g] = tr_uniform(&s, 0, 8);
            c.kd[g] = tr_uniform(&s, 0, 3);
        }
        for (i = 0; i < m->nmtu; i++) {
            c.group[i] = (int)tr_uniform(&s, 0, STANCE_NGROUP - 1e-9);
            c.uff[i] = tr_uniform(&s, 0, 1);
            L0[i] = tr_uniform(&s, 0.05, 0.6);
            L[i] = L0[i] * (1 + tr_uniform(&s, -0.15, 0.15));
            Ld[i] = tr_uniform(&s, -0.4, 0.4);
        }
        CHECK(stance_controller_eval(&c, L, Ld, L0, u) == 0);
        for (i = 0; i < m->nmtu; i++) {
            double e = eq123(c.uff[i], c.kp[c.group[i]], c.kd[c.group[i]], L[i], Ld[i], L0[i],
                             m->mtu_vmax[i], m->mtu_lopt[i]);
            if (!(fabs(u[i] - e) <= 1e-14)) worst_ok = 0;
            if (e == 0) { nlo++; if (u[i] != 0.0) worst_ok = 0; }
            else if (e == 1) { nhi++; if (u[i] != 1.0) worst_ok = 0; }
            else nmid++;
        }
    }
    CHECK_MSG(worst_ok, "controller output differs from Eqs 1-3");
    /* the random inputs visit both clamps and the linear range */
    CHECK(nlo > 100);
    CHECK(nhi > 100);
    CHECK(nmid > 100);

    /* hand-made cases around the clamps: muscle 0, group of gain kp = 2, kd = 0 */
    c.group[0] = STANCE_GROUP_HIP_FLEXOR;
    c.kp[STANCE_GROUP_HIP_FLEXOR] = 2.0;
    c.kd[STANCE_GROUP_HIP_FLEXOR] = 0.0;
    c.uff[0] = 0.5;
    L0[0] = 0.2; Ld[0] = 0.0;
    L[0] = 0.2 * 1.1;                     /* 0.5 + 2 * 0.1 = 0.7 */
    stance_controller_eval(&c, L, Ld, L0, u);
    CHECK_NEAR(u[0], 0.7, 1e-15);
    L[0] = 0.2 * 1.3;                     /* 0.5 + 0.6 = 1.1 -> 1 */
    stance_controller_eval(&c, L, Ld, L0, u);
    CHECK(u[0] == 1.0);
    L[0] = 0.2 * 0.7;                     /* 0.5 - 0.6 = -0.1 -> 0 */
    stance_controller_eval(&c, L, Ld, L0, u);
    CHECK(u[0] == 0.0);
    /* the D term alone: kd = 1, Ld = -0.25 Vmax -> 0.5 - 0.25 */
    c.kp[STANCE_GROUP_HIP_FLEXOR] = 0.0;
    c.kd[STANCE_GROUP_HIP_FLEXOR] = 1.0;
    L[0] = 0.2;
    Ld[0] = -0.25 * m->mtu_vmax[0] * m->mtu_lopt[0];
    stance_controller_eval(&c, L, Ld, L0, u);
    CHECK_NEAR(u[0], 0.25, 1e-15);
    /* a NaN input gives a NaN output, counted */
    Ld[0] = NAN;
    CHECK(stance_controller_eval(&c, L, Ld, L0, u) == 1);
    CHECK(isnan(u[0]));
}

/* the shipped controller on recorded inputs: L0 at the default pose, (L, dL/dt) at a
 * perturbed pose and speed of the 70-muscle model */
static void test_eval_recorded(const stance_model *m, const stance_controller *c)
{
    stance_data *d = calloc(1, sizeof *d);
    double L0[STANCE_MAX_MTU], Ld0[STANCE_MAX_MTU], L[STANCE_MAX_MTU], Ld[STANCE_MAX_MTU];
    double u[STANCE_MAX_MTU];
    unsigned long long s = 777;
    int i, k, pass, ok = 1, nclamp = 0, nmid = 0;
    stance_data_init(m, d);
    stance_kinematics(m, d);
    stance_controller_sense(m, d, L0, Ld0);
    for (i = 0; i < m->nmtu; i++) {
        CHECK(L0[i] > 0);
        CHECK_NEAR(Ld0[i], 0.0, 1e-15);              /* default speeds are 0 */
        CHECK_NEAR(L0[i], stance_path_length(m, d, i, NULL, NULL), 0.0);
    }
    for (pass = 0; pass < 5; pass++) {
        stance_data_init(m, d);
        for (k = 6; k < m->nq; k++) {                /* joints only, pelvis at default */
            d->q[k] += tr_uniform(&s, -0.15, 0.15);
            d->qd[k] = tr_uniform(&s, -1.5, 1.5);
        }
        stance_kinematics(m, d);
        stance_controller_sense(m, d, L, Ld);
        CHECK(stance_controller_eval(c, L, Ld, L0, u) == 0);
        for (i = 0; i < m->nmtu; i++) {
            double sp, len = stance_path_length(m, d, i, &sp, NULL);
            int g = stance_group_index(eq8[c->group[i]].group);
            double e = eq123(0.0, 2 * eq8[g].rp, 2 * eq8[g].rd, len, sp, L0[i],
                             m->mtu_vmax[i], m->mtu_lopt[i]);
            if (!(fabs(u[i] - e) <= 1e-14)) ok = 0;
            if (e == 0 || e == 1) nclamp++; else nmid++;
        }
    }
    CHECK_MSG(ok, "shipped controller on recorded inputs differs from Eqs 1-3");
    CHECK(nclamp > 0);
    CHECK(nmid > 0);
    free(d);
}

/* ------------------------------------------------------------ shipped file */

static void test_shipped_p2d2(const stance_model *m, stance_controller *c)
{
    char err[STANCE_ERR_MAX] = "";
    int g, i, gf[STANCE_MAX_MTU];
    CHECK_MSG(stance_controller_load(P2D2, m, c, err, sizeof err) == 0, "%s", err);
    CHECK(c->nmtu == 70);
    for (g = 0; g < 11; g++) {
        int k = stance_group_index(eq8[g].group);
        CHECK(k >= 0);
        if (k < 0) continue;
        CHECK_NEAR(c->kp[k], 2.0 * eq8[g].rp, 1e-12);
        CHECK_NEAR(c->kd[k], 2.0 * eq8[g].rd, 1e-12);
    }
    CHECK(c->tau_fb == 0.0);
    CHECK(c->tau_trans == 0.0);
    for (i = 0; i < m->nmtu; i++) {
        CHECK(c->uff[i] == 0.0);
        CHECK_NEAR(c->vmax[i], m->mtu_vmax[i] * m->mtu_lopt[i], 0.0);
    }
    /* its groups are those of groups.txt */
    CHECK_MSG(stance_groups_load(GROUPS, m, gf, err, sizeof err) == 0, "%s", err);
    for (i = 0; i < m->nmtu; i++) CHECK(c->group[i] == gf[i]);
}

/* ------------------------------------------------------------ grouping rule */

static int coord_of(const stance_model *m, const char *name)
{
    int c = stance_coord_index(m, name);
    CHECK_MSG(c >= 0, "no coordinate %s", name);
    return c;
}

static void test_rule(const stance_model *m)
{
    char err[STANCE_ERR_MAX] = "";
    int gr[STANCE_MAX_MTU], gf[STANCE_MAX_MTU], i, k, agree = 1;
    stance_group_basis b[STANCE_MAX_MTU];
    stance_data *d = calloc(1, sizeof *d);
    double q[STANCE_MAX_COORD];

    CHECK_MSG(stance_groups_from_rule(m, NULL, gr, b, err, sizeof err) == 0, "%s", err);
    CHECK_MSG(stance_groups_load(GROUPS, m, gf, err, sizeof err) == 0, "%s", err);
    for (i = 0; i < m->nmtu; i++) {
        if (gr[i] != gf[i]) {
            agree = 0;
            fprintf(stderr, "    %s: rule %s, groups.txt %s\n", m->mtu_name[i],
                    stance_group_name[gr[i]], stance_group_name[gf[i]]);
        }
    }
    CHECK_MSG(agree, "the rule and %s disagree", GROUPS);
    /* every group is used; both sides alike */
    for (k = 0; k < STANCE_NGROUP; k++) {
        int n = 0;
        for (i = 0; i < m->nmtu; i++) n += gr[i] == k;
        CHECK_MSG(n > 0 && n % 2 == 0, "group %s has %d muscles", stance_group_name[k], n);
    }
    for (i = 0; i < m->nmtu; i++) CHECK(gr[i] == gr[stance_mtu_mirror(m, i)]);

    /* sign conventions, against anatomy (typed here, not from the file) */
    {
        static const struct { const char *muscle, *group; } anat[] = {
            { "soleus_r", "ankle_flexor" },        /* plantarflexor */
            { "tib_ant_l", "ankle_extensor" },     /* dorsiflexor   */
            { "per_long_r", "subtalar_evertor" },
            { "tib_post_l", "subtalar_invertor" },
            { "vas_med_r", "knee_extensor" },
            { "bifemsh_l", "knee_flexor" },
            { "psoas_r", "hip_flexor" },
            { "glut_max2_l", "hip_extensor" },
            { "ercspn_r", "lumbar_extensor" },
            { "extobl_l", "lumbar_flexor" },
            { "rect_fem_r", "biarticular" },
            { "med_gas_l", "biarticular" },
            { "bifemlh_r", "biarticular" },
        };
        for (k = 0; k < (int)(sizeof anat / sizeof anat[0]); k++) {
            i = stance_mtu_index(m, anat[k].muscle);
            CHECK(i >= 0);
            if (i >= 0)
                CHECK_MSG(gr[i] == stance_group_index(anat[k].group), "%s: %s, expected %s",
                          anat[k].muscle, stance_group_name[gr[i]], anat[k].group);
        }
    }

    /* topology against moment arms computed here: a coordinate of a joint the muscle
     * does not cross has an arm of 0; a crossed level has one of > 0.1 mm */
    stance_data_init(m, d);
    stance_kinematics(m, d);
    {
        static const char *const lvl_coords[4][7] = {
            { "lumbar_extension", "lumbar_bending", "lumbar_rotation", 0 },
            { "hip_flexion_r", "hip_adduction_r", "hip_rotation_r",
              "hip_flexion_l", "hip_adduction_l", "hip_rotation_l", 0 },
            { "knee_angle_r", "knee_angle_l", 0 },
            { "ankle_angle_r", "subtalar_angle_r", "ankle_angle_l", "subtalar_angle_l", 0 },
        };
        static const int lvl_bit[4] = { STANCE_LEVEL_LUMBAR, STANCE_LEVEL_HIP,
                                        STANCE_LEVEL_KNEE, STANCE_LEVEL_ANKLE };
        int ok = 1;
        for (i = 0; i < m->nmtu; i++) {
            int lv;
            for (lv = 0; lv < 4; lv++) {
                double big = 0;
                int j;
                for (j = 0; lvl_coords[lv][j]; j++) {
                    double r = stance_path_moment_arm(m, d, i, coord_of(m, lvl_coords[lv][j]));
                    if (fabs(r) > big) big = fabs(r);
                }
                if ((b[i].crosses & lvl_bit[lv]) ? !(big > 1e-4) : !(big < 1e-12)) {
                    ok = 0;
                    fprintf(stderr, "    %s level %d: crosses %d, max |arm| %g\n",
                            m->mtu_name[i], lv, b[i].crosses, big);
                }
            }
        }
        CHECK_MSG(ok, "crossing (topology) disagrees with moment arms");
    }
    /* the reported arm of a one-joint muscle is its moment arm about the decider */
    i = stance_mtu_index(m, "soleus_l");
    CHECK(b[i].decider == 3 && b[i].side == 'l');
    CHECK_NEAR(b[i].arm[3], stance_path_moment_arm(m, d, i, coord_of(m, "ankle_angle_l")), 0.0);
    CHECK(b[stance_mtu_index(m, "gem_r")].flags & STANCE_RULE_FLAG_WEAK);
    CHECK(b[stance_mtu_index(m, "flex_hal_r")].flags & STANCE_RULE_FLAG_NEAR_TIE);
    CHECK(b[stance_mtu_index(m, "soleus_r")].flags == 0);
    CHECK(b[stance_mtu_index(m, "sar_r")].decider == -1);

    /* the pose is an input: with the right hip flexed 0.2 rad, gem_r and quad_fem_r
     * become hip extensors (their hip_flexion arms change sign), the left ones do not */
    for (k = 0; k < m->nq; k++) q[k] = d->q[k];
    q[m->coord_dof[coord_of(m, "hip_flexion_r")]] = 0.2;
    CHECK_MSG(stance_groups_from_rule(m, q, gr, NULL, err, sizeof err) == 0, "%s", err);
    CHECK(gr[stance_mtu_index(m, "gem_r")] == STANCE_GROUP_HIP_EXTENSOR);
    CHECK(gr[stance_mtu_index(m, "quad_fem_r")] == STANCE_GROUP_HIP_EXTENSOR);
    CHECK(gr[stance_mtu_index(m, "gem_l")] == STANCE_GROUP_HIP_FLEXOR);
    CHECK(gr[stance_mtu_index(m, "quad_fem_l")] == STANCE_GROUP_HIP_FLEXOR);
    CHECK(gr[stance_mtu_index(m, "psoas_r")] == STANCE_GROUP_HIP_FLEXOR);

    /* a locked level coordinate is an error */
    {
        stance_model *m2 = calloc(1, sizeof *m2);
        int c;
        memcpy(m2, m, sizeof *m2);
        c = coord_of(m2, "knee_angle_r");
        m2->coord_locked[c] = 1;
        m2->coord_lock_value[c] = 0;
        CHECK_MSG(stance_model_finalize(m2, err, sizeof err) == 0, "%s", err);
        err[0] = '\0';
        CHECK(stance_groups_from_rule(m2, NULL, gr, NULL, err, sizeof err) == -1);
        CHECK_MSG(strstr(err, "knee_angle_r is locked") != NULL, "got \"%s\"", err);
        free(m2);
    }
    free(d);
}

/* ------------------------------------------------------------ parser errors */

typedef struct {
    char dir[256];
    char groups_abs[1024];          /* absolute path of params/controller/groups.txt */
} tmpdir;

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    CHECK_MSG(f != NULL, "cannot write %s", path);
    if (!f) return;
    fputs(text, f);
    fclose(f);
}

/* the text of a valid controller file (groups by absolute path, uff_all 0) with
 * `extra` lines appended and the line starting with `drop` (if any) left out */
static void valid_text(const tmpdir *t, char *out, size_t len, const char *drop, const char *extra)
{
    char line[1100];
    int g;
    out[0] = '\0';
    snprintf(line, sizeof line, "groups %s\n", t->groups_abs);
    strncat(out, line, len - strlen(out) - 1);
    for (g = 0; g < 11; g++) {
        snprintf(line, sizeof line, "gain %s %g %g\n", eq8[g].group, eq8[g].rp, eq8[g].rd);
        if (drop && strncmp(line, drop, strlen(drop)) == 0) continue;
        strncat(out, line, len - strlen(out) - 1);
    }
    if (!drop || strcmp(drop, "delay_feedback") != 0)
        strncat(out, "delay_feedback 0.04\n", len - strlen(out) - 1);
    strncat(out, "delay_transmission 0.04\n", len - strlen(out) - 1);
    if (!drop || strcmp(drop, "uff_all") != 0) strncat(out, "uff_all 0\n", len - strlen(out) - 1);
    if (extra) strncat(out, extra, len - strlen(out) - 1);
}

static int count_lines(const char *s)
{
    int n = 0;
    for (; *s; s++) n += *s == '\n';
    return n;
}

/* load `text` as a controller file: expect failure with "FILE:LINE: " + `what` */
static void expect_ctl_error(const stance_model *m, const tmpdir *t, const char *name,
                             const char *text, const char *file, int line, const char *what,
                             int srcline)
{
    char path[512], want[1024], err[STANCE_ERR_MAX] = "";
    stance_controller c;
    int rc;
    snprintf(path, sizeof path, "%s/%s", t->dir, name);
    write_file(path, text);
    rc = stance_controller_load(path, m, &c, err, sizeof err);
    snprintf(want, sizeof want, "%s/%s:%d: ", t->dir, file ? file : name, line);
    if (!check_true_(rc == -1 && strncmp(err, want, strlen(want)) == 0
                         && strstr(err, what) != NULL,
                     "controller parse error", __FILE__, srcline))
        fprintf(stderr, "    rc %d, got \"%s\"\n    expected \"%s...%s\"\n", rc, err, want, what);
}

static void test_parser(const stance_model *m)
{
    tmpdir t;
    char text[8192], extra[512], path[512], err[STANCE_ERR_MAX] = "", cwd[512];
    stance_controller c;
    double uff[STANCE_MAX_MTU];
    int n, i, gf[STANCE_MAX_MTU];

    snprintf(t.dir, sizeof t.dir, "/tmp/stance_test_controller_XXXXXX");
    CHECK(mkdtemp(t.dir) != NULL);
    CHECK(getcwd(cwd, sizeof cwd) != NULL);
    snprintf(t.groups_abs, sizeof t.groups_abs, "%s/%s", cwd, GROUPS);

    /* the valid base loads, with its values */
    valid_text(&t, text, sizeof text, NULL, NULL);
    snprintf(path, sizeof path, "%s/ok.txt", t.dir);
    write_file(path, text);
    CHECK_MSG(stance_controller_load(path, m, &c, err, sizeof err) == 0, "%s", err);
    CHECK(c.tau_fb == 0.04 && c.tau_trans == 0.04);
    CHECK(c.kp[STANCE_GROUP_KNEE_FLEXOR] == 0.28 && c.kd[STANCE_GROUP_KNEE_FLEXOR] == 0.23);

    /* unknown group (gain line, groups file) */
    valid_text(&t, text, sizeof text, NULL, "gain knee_bender 1 1\n");
    expect_ctl_error(m, &t, "a.txt", text, NULL, count_lines(text), "gain: unknown group \"knee_bender\"", __LINE__);
    write_file("/dev/null", "");
    {
        char gpath[512];
        snprintf(gpath, sizeof gpath, "%s/g.txt", t.dir);
        write_file(gpath, "# groups\nmuscle soleus ankle_flexor\nmuscle tib_ant ankle_bender\n");
        CHECK(stance_groups_load(gpath, m, gf, err, sizeof err) == -1);
        CHECK_MSG(strstr(err, "/g.txt:3: muscle: unknown group \"ankle_bender\"") != NULL, "%s", err);
        /* unknown muscle, duplicate, wrong arity, missing muscle in a groups file */
        write_file(gpath, "muscle soleus ankle_flexor\nmuscle solius ankle_flexor\n");
        CHECK(stance_groups_load(gpath, m, gf, err, sizeof err) == -1);
        CHECK_MSG(strstr(err, "/g.txt:2: muscle: unknown muscle \"solius\"") != NULL, "%s", err);
        write_file(gpath, "muscle soleus ankle_flexor\n\nmuscle soleus_l ankle_flexor\n");
        CHECK(stance_groups_load(gpath, m, gf, err, sizeof err) == -1);
        CHECK_MSG(strstr(err, "/g.txt:3: muscle: soleus_l already has a group (line 1)") != NULL, "%s", err);
        write_file(gpath, "muscle soleus\n");
        CHECK(stance_groups_load(gpath, m, gf, err, sizeof err) == -1);
        CHECK_MSG(strstr(err, "/g.txt:1: muscle: expected 2 fields") != NULL, "%s", err);
        write_file(gpath, "muscle soleus ankle_flexor\n# end\n");
        CHECK(stance_groups_load(gpath, m, gf, err, sizeof err) == -1);
        CHECK_MSG(strstr(err, "/g.txt:2: end of file: no group for muscle glut_med1_r") != NULL, "%s", err);
        /* a controller naming a broken groups file reports the groups file's line */
        valid_text(&t, text, sizeof text, NULL, NULL);
        memcpy(text, "groups g.txt", 12);
        memmove(text + 12, strchr(text, '\n'), strlen(strchr(text, '\n')) + 1);
        expect_ctl_error(m, &t, "b.txt", text, "g.txt", 2, "no group for muscle", __LINE__);
    }

    /* unknown muscle (uff line) */
    valid_text(&t, text, sizeof text, "uff_all", "uff soleus 0.1\nuff solius 0.1\n");
    expect_ctl_error(m, &t, "c.txt", text, NULL, count_lines(text), "uff: unknown muscle \"solius\"", __LINE__);

    /* missing group gains: reported at the last line */
    valid_text(&t, text, sizeof text, "gain knee_flexor", "# the end\n");
    expect_ctl_error(m, &t, "d.txt", text, NULL, count_lines(text),
                     "no gains for group knee_flexor (expected gain knee_flexor KP KD)", __LINE__);

    /* duplicates: a gain, a delay, a muscle's u_ff (type then side; uff_all then one) */
    valid_text(&t, text, sizeof text, NULL, "gain hip_flexor 1 1\n");
    expect_ctl_error(m, &t, "e.txt", text, NULL, count_lines(text), "gain: group hip_flexor given twice (line 5)", __LINE__);
    valid_text(&t, text, sizeof text, NULL, "delay_feedback 0.04\n");
    expect_ctl_error(m, &t, "f.txt", text, NULL, count_lines(text), "delay_feedback: given twice (line 13)", __LINE__);
    valid_text(&t, text, sizeof text, NULL, "uff soleus_r 0.2\n");
    snprintf(extra, sizeof extra, "muscle soleus_r already has a u_ff (%s/h.txt:15)", t.dir);
    expect_ctl_error(m, &t, "h.txt", text, NULL, count_lines(text), extra, __LINE__);
    valid_text(&t, text, sizeof text, "uff_all", "uff soleus 0.2\nuff soleus_l 0.3\n");
    expect_ctl_error(m, &t, "i.txt", text, NULL, count_lines(text), "muscle soleus_l already has a u_ff", __LINE__);

    /* wrong arity */
    valid_text(&t, text, sizeof text, NULL, "gain hip_flexor 1\n");
    expect_ctl_error(m, &t, "j.txt", text, NULL, count_lines(text),
                     "gain: expected 3 fields (gain GROUP KP KD), got 2", __LINE__);
    valid_text(&t, text, sizeof text, NULL, "delay_feedback\n");
    expect_ctl_error(m, &t, "k.txt", text, NULL, count_lines(text), "delay_feedback: expected 1 field", __LINE__);

    /* NaN, inf, junk, out of range */
    valid_text(&t, text, sizeof text, "gain hip_flexor", "gain hip_flexor nan 1\n");
    expect_ctl_error(m, &t, "l.txt", text, NULL, count_lines(text), "gain: KP: expected a finite decimal number, got \"nan\"", __LINE__);
    valid_text(&t, text, sizeof text, "gain hip_flexor", "gain hip_flexor 1 1e999\n");
    expect_ctl_error(m, &t, "m.txt", text, NULL, count_lines(text), "is not a finite number", __LINE__);
    valid_text(&t, text, sizeof text, "gain hip_flexor", "gain hip_flexor 1 -0.5\n");
    expect_ctl_error(m, &t, "n.txt", text, NULL, count_lines(text), "gain: KD: expected a value >= 0", __LINE__);
    valid_text(&t, text, sizeof text, "uff_all", "uff_all 1.5\n");
    expect_ctl_error(m, &t, "o.txt", text, NULL, count_lines(text), "uff_all: VALUE: expected a value in [0, 1], got 1.5", __LINE__);

    /* negative delay */
    valid_text(&t, text, sizeof text, "delay_feedback", "delay_feedback -0.04\n");
    expect_ctl_error(m, &t, "p.txt", text, NULL, count_lines(text),
                     "delay_feedback: SECONDS: expected a value >= 0, got -0.04", __LINE__);

    /* missing u_ff, missing groups / delay lines, unknown keyword */
    valid_text(&t, text, sizeof text, "uff_all", "uff soleus 0.1\n");
    expect_ctl_error(m, &t, "q.txt", text, NULL, count_lines(text), "no u_ff for muscle glut_med1_r", __LINE__);
    valid_text(&t, text, sizeof text, "delay_feedback", NULL);
    expect_ctl_error(m, &t, "r.txt", text, NULL, count_lines(text), "no delay_feedback SECONDS line", __LINE__);
    valid_text(&t, text, sizeof text, NULL, NULL);
    expect_ctl_error(m, &t, "s.txt", strchr(text, '\n') + 1, NULL, count_lines(text) - 1, "no groups PATH line", __LINE__);
    valid_text(&t, text, sizeof text, NULL, "kp hip_flexor 1\n");
    expect_ctl_error(m, &t, "t.txt", text, NULL, count_lines(text), "unknown keyword \"kp\"", __LINE__);

    /* u_ff files: an error inside one names that file and its line; a missing one;
     * a second uff_file line; a keyword a u_ff file does not have */
    snprintf(path, sizeof path, "%s/u1.txt", t.dir);
    write_file(path, "# u_ff\nuff soleus 0.1\nuff tib_ant x\n");
    valid_text(&t, text, sizeof text, "uff_all", "uff_file u1.txt\n");
    expect_ctl_error(m, &t, "u.txt", text, "u1.txt", 3, "uff: VALUE: expected a finite decimal number, got \"x\"", __LINE__);
    valid_text(&t, text, sizeof text, "uff_all", "uff_file nowhere.txt\n");
    snprintf(path, sizeof path, "%s/nowhere.txt", t.dir);
    snprintf(text + strlen(text), sizeof text - strlen(text), "%s", "");
    {
        char p2[512];
        snprintf(p2, sizeof p2, "%s/v.txt", t.dir);
        write_file(p2, text);
        CHECK(stance_controller_load(p2, m, &c, err, sizeof err) == -1);
        CHECK_MSG(strncmp(err, path, strlen(path)) == 0 && strstr(err, ": cannot open: ") != NULL, "%s", err);
    }
    snprintf(path, sizeof path, "%s/u2.txt", t.dir);
    write_file(path, "uff soleus 0.1\ngain hip_flexor 1 1\n");
    valid_text(&t, text, sizeof text, "uff_all", "uff_file u2.txt\n");
    expect_ctl_error(m, &t, "w.txt", text, "u2.txt", 2, "unknown keyword \"gain\" (a u_ff file", __LINE__);
    write_file(path, "uff soleus 0.1\n");
    valid_text(&t, text, sizeof text, "uff_all", "uff_file u2.txt\nuff_file u2.txt\n");
    expect_ctl_error(m, &t, "x.txt", text, NULL, count_lines(text), "uff_file: given twice", __LINE__);
    /* the same muscle in the u_ff file and inline */
    valid_text(&t, text, sizeof text, "uff_all", "uff_file u2.txt\nuff soleus_l 0.3\n");
    snprintf(extra, sizeof extra, "muscle soleus_l already has a u_ff (%s/u2.txt:1)", t.dir);
    expect_ctl_error(m, &t, "y.txt", text, NULL, count_lines(text), extra, __LINE__);

    /* include + inline values that complete each other, per type and per side */
    {
        char u[4096] = "";
        for (i = 0; i < 35; i++) {
            char nm[STANCE_NAME_MAX], line[128];
            snprintf(nm, sizeof nm, "%s", m->mtu_name[i]);
            nm[strlen(nm) - 2] = '\0';
            if (strcmp(nm, "soleus") == 0 || strcmp(nm, "tib_ant") == 0) continue;
            snprintf(line, sizeof line, "uff %s %.17g\n", nm, 0.01 * (i + 1));
            strncat(u, line, sizeof u - strlen(u) - 1);
        }
        snprintf(path, sizeof path, "%s/u3.txt", t.dir);
        write_file(path, u);
        valid_text(&t, text, sizeof text, "uff_all",
                   "uff_file u3.txt\nuff soleus 0.5\nuff tib_ant_r 0.25\nuff tib_ant_l 0.75\n");
        snprintf(path, sizeof path, "%s/z.txt", t.dir);
        write_file(path, text);
        CHECK_MSG(stance_controller_load(path, m, &c, err, sizeof err) == 0, "%s", err);
        for (i = 0; i < 70; i++) {
            int k = i % 35;
            const char *nm = m->mtu_name[i];
            double want = strncmp(nm, "soleus", 6) == 0 ? 0.5
                        : strcmp(nm, "tib_ant_r") == 0 ? 0.25
                        : strcmp(nm, "tib_ant_l") == 0 ? 0.75 : 0.01 * (k + 1);
            CHECK_NEAR(c.uff[i], want, 0.0);
        }
        /* the u_ff file alone is incomplete: stance_uff_load says so at its last line */
        snprintf(path, sizeof path, "%s/u3.txt", t.dir);
        CHECK(stance_uff_load(path, m, uff, err, sizeof err) == -1);
        snprintf(extra, sizeof extra, "%s/u3.txt:33: end of file: no u_ff for muscle soleus_r", t.dir);
        CHECK_MSG(strncmp(err, extra, strlen(extra)) == 0, "%s", err);
    }
    /* the shipped all-zero u_ff file */
    CHECK_MSG(stance_uff_load("params/uff/zero.txt", m, uff, err, sizeof err) == 0, "%s", err);
    for (i = 0, n = 0; i < m->nmtu; i++) n += uff[i] == 0.0;
    CHECK(n == 70);

    /* clean up the temporary folder */
    {
        static const char *const files[] = {
            "ok.txt", "a.txt", "b.txt", "c.txt", "d.txt", "e.txt", "f.txt", "g.txt", "h.txt",
            "i.txt", "j.txt", "k.txt", "l.txt", "m.txt", "n.txt", "o.txt", "p.txt", "q.txt",
            "r.txt", "s.txt", "t.txt", "u.txt", "u1.txt", "u2.txt", "u3.txt", "v.txt",
            "w.txt", "x.txt", "y.txt", "z.txt"
        };
        for (i = 0; i < (int)(sizeof files / sizeof files[0]); i++) {
            snprintf(path, sizeof path, "%s/%s", t.dir, files[i]);
            remove(path);
        }
        CHECK(rmdir(t.dir) == 0);
    }
}

/* ------------------------------------------------------------ mirroring */

static void test_mirror(const stance_model *m)
{
    int i, ok = 1;
    for (i = 0; i < 35; i++) {
        int j = stance_mtu_mirror(m, i);
        size_t n = strlen(m->mtu_name[i]);
        if (j != i + 35 || stance_mtu_mirror(m, i + 35) != i) ok = 0;
        if (j >= 0 && (strncmp(m->mtu_name[i], m->mtu_name[j], n - 1) != 0
                       || m->mtu_name[i][n - 1] != 'r' || m->mtu_name[j][n - 1] != 'l'))
            ok = 0;
    }
    CHECK_MSG(ok, "mirror of muscle k is not muscle k + 35 with _r <-> _l");
    CHECK(stance_mtu_mirror(m, -1) == -1);
    CHECK(stance_mtu_mirror(m, m->nmtu) == -1);
    {
        stance_model *m2 = calloc(1, sizeof *m2);
        memcpy(m2, m, sizeof *m2);
        snprintf(m2->mtu_name[3], STANCE_NAME_MAX, "%s", "bifemlh");       /* no suffix   */
        snprintf(m2->mtu_name[39], STANCE_NAME_MAX, "%s", "bifemsh_x");    /* other suffix */
        CHECK(stance_mtu_mirror(m2, 3) == -1);
        CHECK(stance_mtu_mirror(m2, 38) == -1);                            /* bifemlh_r absent */
        CHECK(stance_mtu_mirror(m2, 39) == -1);
        CHECK(stance_mtu_mirror(m2, 4) == -1);                             /* bifemsh_l renamed */
        CHECK(stance_mtu_mirror(m2, 5) == 40);                             /* sar_r <-> sar_l */
        free(m2);
    }
}

int main(void)
{
    char err[STANCE_ERR_MAX] = "";
    stance_model *m = stance_model_load(MODEL70, err, sizeof err);
    stance_controller *c = calloc(1, sizeof *c);
    int g;
    CHECK_MSG(m != NULL, "%s", err);
    if (!m) return check_report("test_controller");
    CHECK(m->nmtu == 70);
    for (g = 0; g < STANCE_NGROUP; g++) CHECK(stance_group_index(stance_group_name[g]) == g);
    CHECK(stance_group_index("ankle") == -1);
    for (g = 0; g < 11; g++) CHECK(stance_group_index(eq8[g].group) == g);   /* Eq 8 order */

    test_eval_random(m);
    test_shipped_p2d2(m, c);
    test_eval_recorded(m, c);
    test_rule(m);
    test_parser(m);
    test_mirror(m);
    free(c);
    stance_model_free(m);
    return check_report("test_controller");
}
