/* tests of the XML writer (src/io/xml_write.c) and the OpenSim export
 * (src/import/osim_export.c): escaping and exact numbers; the export of
 * params/model/gait2392_70 parses as XML and holds as many bodies, joints, coordinates,
 * muscles and path points of each kind as the folder's own text files list (counted
 * line by line, not through the model loader); importing the export gives the model
 * back bit for bit (every field the files hold, NaN parameters included), also for
 * limits and axes whose OpenSim form needs a chosen number; the floor is left out on
 * import (and only a body `platform` on ground); the floor's names may not clash. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "files.h"
#include "io/xml.h"
#include "io/xml_write.h"
#include "import/osim_internal.h"
#include "stance/base/rng.h"
#include "stance/contact/contact.h"
#include "stance/import/osim.h"
#include "stance/import/osim_export.h"
#include "stance/model/limit.h"
#include "stance/model/model.h"

#define MODEL_DIR "params/model/gait2392_70"
#define CONTACT_DIR "params/contact"

static char tmpdir[64];

/* ------------------------------------------------------------ helpers */

/* lines of path whose first word is kw */
static int count_lines(const char *path, const char *kw)
{
    char line[4096], w[128];
    int n = 0;
    FILE *f = fopen(path, "r");
    if (!f) { perror(path); exit(2); }
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "%127s", w) == 1 && !strcmp(w, kw)) n++;
    fclose(f);
    return n;
}

/* coordinate lines of joints.txt whose STATE field (7th) is `locked` */
static int count_locked(const char *path)
{
    char line[4096], w[8][64];
    int n = 0;
    FILE *f = fopen(path, "r");
    if (!f) { perror(path); exit(2); }
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "%63s %63s %63s %63s %63s %63s %63s %63s", w[0], w[1], w[2], w[3], w[4],
                   w[5], w[6], w[7]) >= 8 && !strcmp(w[0], "coordinate") && !strcmp(w[7], "locked"))
            n++;
    fclose(f);
    return n;
}

/* axis lines of joints.txt whose FUNCTION is `function FNAME` (a named function) */
static int count_axis_functions(const char *path)
{
    char line[4096], w[8][64];
    int n = 0;
    FILE *f = fopen(path, "r");
    if (!f) { perror(path); exit(2); }
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "%63s %63s %63s %63s %63s %63s %63s %63s", w[0], w[1], w[2], w[3], w[4],
                   w[5], w[6], w[7]) == 8 && !strcmp(w[0], "axis") && !strcmp(w[6], "function"))
            n++;
    fclose(f);
    return n;
}

/* elements named tag anywhere below n */
static int count_elements(const stance_xml_node *n, const char *tag)
{
    const stance_xml_node *k;
    int c = 0;
    for (k = n->child; k; k = k->next) c += (!strcmp(k->name, tag)) + count_elements(k, tag);
    return c;
}

/* the first element named tag below n (depth first), or NULL */
static const stance_xml_node *find_element(const stance_xml_node *n, const char *tag)
{
    const stance_xml_node *k, *r;
    for (k = n->child; k; k = k->next) {
        if (!strcmp(k->name, tag)) return k;
        if ((r = find_element(k, tag))) return r;
    }
    return NULL;
}

/* elements named tag whose text is `text`, anywhere below n */
static int count_text(const stance_xml_node *n, const char *tag, const char *text)
{
    const stance_xml_node *k;
    int c = 0;
    for (k = n->child; k; k = k->next)
        c += (!strcmp(k->name, tag) && !strcmp(k->text, text)) + count_text(k, tag, text);
    return c;
}

/* export m to tmpdir/NAME; 0 or -1 (message in err) */
static int export_to(const stance_model *m, const stance_osim_export_options *opt, const char *name,
                     char *path, size_t n, char *err, size_t errlen)
{
    FILE *f;
    int rc;
    snprintf(path, n, "%s/%s", tmpdir, name);
    f = fopen(path, "wb");
    if (!f) { perror(path); exit(2); }
    rc = stance_osim_export(m, opt, f, err, errlen);
    fclose(f);
    return rc;
}

/* bitwise equality of n doubles (NaN patterns included) */
#define SAME(a, b, n) (memcmp((a), (b), (size_t)(n) * sizeof *(a)) == 0)

/* function fa of a and fb of b alike: type, name, numbers and knots bit for bit, the
 * base of a multiplier alike (the loader numbers named functions first, the import in
 * reading order: indices may differ) */
static int same_func(const stance_model *a, int fa, const stance_model *b, int fb)
{
    if (fa < 0 || fb < 0) return fa == fb;
    if (strcmp(a->func_name[fa], b->func_name[fb]) || a->func_type[fa] != b->func_type[fb]
        || !SAME(&a->func_a[fa], &b->func_a[fb], 1) || !SAME(&a->func_b[fa], &b->func_b[fb], 1)
        || a->func_nknot[fa] != b->func_nknot[fb])
        return 0;
    if (!SAME(a->knot_x + a->func_knotadr[fa], b->knot_x + b->func_knotadr[fb], a->func_nknot[fa])
        || !SAME(a->knot_y + a->func_knotadr[fa], b->knot_y + b->func_knotadr[fb], a->func_nknot[fa]))
        return 0;
    return a->func_type[fa] != STANCE_FN_MULTIPLIER || same_func(a, a->func_base[fa], b, b->func_base[fb]);
}

/* every field of the model files, bit for bit (derived fields are recomputed from them) */
static int same_model(const stance_model *a, const stance_model *b)
{
    int i, j, ok = 1;
    ok &= !strcmp(a->name, b->name) && SAME(a->gravity, b->gravity, 3);
    ok &= a->nbody == b->nbody && a->ncoord == b->ncoord && a->nfunc == b->nfunc
          && a->nknot == b->nknot && a->nmtu == b->nmtu && a->npath == b->npath
          && a->nlimit == b->nlimit;
    if (!ok) return 0;
    for (i = 0; i < a->nbody; i++) {
        ok &= !strcmp(a->body_name[i], b->body_name[i]) && a->body_parent[i] == b->body_parent[i];
        ok &= SAME(&a->body_mass[i], &b->body_mass[i], 1) && SAME(a->body_com[i], b->body_com[i], 3)
              && SAME(a->body_inertia[i], b->body_inertia[i], 6);
        if (i == 0) continue;
        ok &= !strcmp(a->jnt_name[i], b->jnt_name[i]);
        ok &= SAME(a->jnt_parent_pos[i], b->jnt_parent_pos[i], 3) && SAME(a->jnt_parent_ori[i], b->jnt_parent_ori[i], 3)
              && SAME(a->jnt_child_pos[i], b->jnt_child_pos[i], 3) && SAME(a->jnt_child_ori[i], b->jnt_child_ori[i], 3);
        ok &= SAME(&a->jnt_axis[i][0][0], &b->jnt_axis[i][0][0], 18)
              && !memcmp(a->jnt_axis_coord[i], b->jnt_axis_coord[i], sizeof a->jnt_axis_coord[i]);
        for (j = 0; j < 6; j++) ok &= same_func(a, a->jnt_axis_func[i][j], b, b->jnt_axis_func[i][j]);
    }
    for (i = 0; i < a->ncoord; i++) {
        ok &= !strcmp(a->coord_name[i], b->coord_name[i]) && a->coord_joint[i] == b->coord_joint[i]
              && a->coord_type[i] == b->coord_type[i] && a->coord_locked[i] == b->coord_locked[i];
        ok &= SAME(&a->coord_default[i], &b->coord_default[i], 1)
              && SAME(&a->coord_default_speed[i], &b->coord_default_speed[i], 1)
              && SAME(a->coord_range[i], b->coord_range[i], 2)
              && SAME(&a->coord_lock_value[i], &b->coord_lock_value[i], 1);
    }
    /* the named functions, in order */
    for (i = j = 0; i < a->nfunc && j <= b->nfunc; i++) {
        if (!a->func_name[i][0]) continue;
        while (j < b->nfunc && !b->func_name[j][0]) j++;
        ok &= j < b->nfunc && same_func(a, i, b, j);
        j++;
    }
    for (i = 0; i < a->nmtu; i++)
        ok &= !strcmp(a->mtu_name[i], b->mtu_name[i]) && a->mtu_type[i] == b->mtu_type[i]
              && SAME(&a->mtu_fmax[i], &b->mtu_fmax[i], 1) && SAME(&a->mtu_lopt[i], &b->mtu_lopt[i], 1)
              && SAME(&a->mtu_lts[i], &b->mtu_lts[i], 1) && SAME(&a->mtu_penn[i], &b->mtu_penn[i], 1)
              && SAME(&a->mtu_vmax[i], &b->mtu_vmax[i], 1)
              && SAME(a->mtu_param[i], b->mtu_param[i], STANCE_MP_COUNT)
              && a->mtu_pathadr[i] == b->mtu_pathadr[i] && a->mtu_npath[i] == b->mtu_npath[i];
    for (i = 0; i < a->npath; i++)
        ok &= a->path_type[i] == b->path_type[i] && a->path_body[i] == b->path_body[i]
              && SAME(a->path_pos[i], b->path_pos[i], 3) && a->path_coord[i] == b->path_coord[i]
              && SAME(a->path_range[i], b->path_range[i], 2)
              && !memcmp(a->path_mcoord[i], b->path_mcoord[i], sizeof a->path_mcoord[i])
              && same_func(a, a->path_mfunc[i][0], b, b->path_mfunc[i][0])
              && same_func(a, a->path_mfunc[i][1], b, b->path_mfunc[i][1])
              && same_func(a, a->path_mfunc[i][2], b, b->path_mfunc[i][2]);
    for (i = 0; i < a->nlimit; i++)
        ok &= !strcmp(a->lim_name[i], b->lim_name[i]) && a->lim_coord[i] == b->lim_coord[i]
              && SAME(&a->lim_lower[i], &b->lim_lower[i], 1) && SAME(&a->lim_upper[i], &b->lim_upper[i], 1)
              && SAME(&a->lim_k_lower[i], &b->lim_k_lower[i], 1) && SAME(&a->lim_k_upper[i], &b->lim_k_upper[i], 1)
              && SAME(&a->lim_damping[i], &b->lim_damping[i], 1)
              && SAME(&a->lim_transition[i], &b->lim_transition[i], 1);
    return ok;
}

/* ------------------------------------------------------------ the XML writer */

static void test_writer(void)
{
    char path[128], err[STANCE_ERR_MAX], buf[40];
    stance_xmlw w;
    stance_xml_node *root;
    const stance_xml_node *k;
    stance_rng rng;
    double v[3] = { 0.1, -1e-300, 12345.678 };
    FILE *f;
    int i, exact = 1;

    /* escaping and structure read back by the reader */
    snprintf(path, sizeof path, "%s/w.xml", tmpdir);
    f = fopen(path, "wb");
    stance_xmlw_begin(&w, f);
    stance_xmlw_open_attr(&w, "doc", "name", "a\"b<c>&'d");
    stance_xmlw_text(&w, "t", "x < y && z > \"q\" 'r'");
    stance_xmlw_nums(&w, "n", v, 3);
    stance_xmlw_bool(&w, "b", 1);
    stance_xmlw_comment(&w, "a comment");
    stance_xmlw_text(&w, "e", "");
    stance_xmlw_close(&w);
    CHECK(stance_xmlw_end(&w, err, sizeof err) == 0);
    fclose(f);
    root = stance_xml_load(path, err, sizeof err);
    CHECK_MSG(root != NULL, "%s", err);
    if (root) {
        CHECK(!strcmp(stance_xml_attr_get(root, "name"), "a\"b<c>&'d"));
        k = stance_xml_child(root, "t");
        CHECK(k && !strcmp(k->text, "x < y && z > \"q\" 'r'"));
        k = stance_xml_child(root, "n");
        if (CHECK(k != NULL)) {
            double r[3];
            CHECK(sscanf(k->text, "%lf %lf %lf", &r[0], &r[1], &r[2]) == 3);
            CHECK(SAME(r, v, 3));
        }
        k = stance_xml_child(root, "b");
        CHECK(k && !strcmp(k->text, "true"));
        k = stance_xml_child(root, "e");
        CHECK(k && !strcmp(k->text, ""));
        CHECK(root->nchild == 4);
        stance_xml_free(root);
    }

    /* numbers: the fewest digits that read back exactly, over random doubles of every
     * magnitude, and 0.1 as "0.1" */
    stance_rng_seed(&rng, 7);
    for (i = 0; i < 20000; i++) {
        double x = (stance_rng_uniform(&rng) - 0.5) * pow(10.0, (int)(stance_rng_uniform(&rng) * 40) - 20);
        if (strtod(stance_xmlw_fmt(x, buf, sizeof buf), NULL) != x) exact = 0;
    }
    CHECK(exact);
    CHECK(!strcmp(stance_xmlw_fmt(0.1, buf, sizeof buf), "0.1"));
    CHECK(!strcmp(stance_xmlw_fmt(-0.0707, buf, sizeof buf), "-0.0707"));

    /* misuse is reported at the end: an open element, a non-finite number, a stray close */
    f = fopen(path, "wb");
    stance_xmlw_begin(&w, f);
    stance_xmlw_open(&w, "a", NULL);
    CHECK(stance_xmlw_end(&w, err, sizeof err) == -1 && strstr(err, "left open"));
    stance_xmlw_begin(&w, f);
    v[1] = NAN;
    stance_xmlw_nums(&w, "n", v, 3);
    CHECK(stance_xmlw_end(&w, err, sizeof err) == -1 && strstr(err, "not finite"));
    stance_xmlw_begin(&w, f);
    stance_xmlw_close(&w);
    CHECK(stance_xmlw_end(&w, err, sizeof err) == -1 && strstr(err, "close"));
    fclose(f);
}

/* ------------------------------------------------------------ the export */

/* the counts of the exported gait2392_70 against the folder's text files */
static void test_counts(const stance_model *m, const stance_contact *c)
{
    static const char *const files[2] = { "x.foot_r.obj", "x.foot_l.obj" };
    stance_osim_export_options opt;
    char path[128], err[STANCE_ERR_MAX];
    stance_xml_node *root;
    const stance_xml_node *n;
    int nb = count_lines(MODEL_DIR "/bodies.txt", "body");
    int nj = count_lines(MODEL_DIR "/joints.txt", "joint");
    int nc = count_lines(MODEL_DIR "/joints.txt", "coordinate");
    int nl = count_locked(MODEL_DIR "/joints.txt");
    int nm = count_lines(MODEL_DIR "/muscles.txt", "muscle");
    int np = count_lines(MODEL_DIR "/muscles.txt", "point");
    int ncp = count_lines(MODEL_DIR "/muscles.txt", "conditional_point");
    int nmp = count_lines(MODEL_DIR "/muscles.txt", "moving_point");
    int nmesh = count_lines(CONTACT_DIR "/contact.txt", "mesh");
    int nspline = count_lines(MODEL_DIR "/functions.txt", "function");

    /* the folder holds what the paper's model has (so the counts below test something) */
    CHECK(nb == 12 && nj == 12 && nc == 23 && nl == 2 && nm == 70 && nmesh == 2);
    CHECK(np > 0 && ncp > 0 && nmp > 0);

    memset(&opt, 0, sizeof opt);
    opt.floor = 1;
    opt.contact = c;
    opt.mesh_file = files;
    opt.credits = "test";
    CHECK_MSG(export_to(m, &opt, "x.osim", path, sizeof path, err, sizeof err) == 0, "%s", err);
    root = stance_xml_load(path, err, sizeof err);
    CHECK_MSG(root != NULL, "%s", err);
    if (!root) return;
    CHECK(!strcmp(root->name, "OpenSimDocument") && !strcmp(stance_xml_attr_get(root, "Version"), "40000"));
    /* bodies and joints: the folder's plus the floor */
    n = find_element(root, "BodySet");
    CHECK(n && count_elements(n, "Body") == nb + 1);
    CHECK(n && count_elements(n, "Mesh") == nmesh && count_text(n, "mesh_file", "x.foot_r.obj") == 1);
    n = find_element(root, "JointSet");
    CHECK(n && count_elements(n, "CustomJoint") == nj + 1);
    CHECK(n && count_elements(n, "PhysicalOffsetFrame") == 2 * (nj + 1));
    CHECK(n && count_elements(n, "TransformAxis") == 6 * (nj + 1));
    CHECK(n && count_elements(n, "Coordinate") == nc + 3);
    CHECK(n && count_text(n, "locked", "true") == nl);
    CHECK(n && count_elements(n, "SimmSpline") + count_elements(n, "NaturalCubicSpline")
               + count_elements(n, "MultiplierFunction") == count_axis_functions(MODEL_DIR "/joints.txt"));
    n = find_element(root, "ForceSet");
    CHECK(n && count_elements(n, "Millard2012EquilibriumMuscle") + count_elements(n, "Thelen2003Muscle") == nm);
    CHECK(n && count_elements(n, "PathPoint") == np);
    CHECK(n && count_elements(n, "ConditionalPathPoint") == ncp);
    CHECK(n && count_elements(n, "MovingPathPoint") == nmp);
    CHECK(n && count_elements(n, "GeometryPath") == nm);
    /* every named function of functions.txt is a joint spline or a moving point's */
    CHECK(nspline == 4 + 3 * nmp);
    n = find_element(root, "ContactGeometrySet");
    CHECK(n && count_elements(n, "ContactMesh") == nmesh && count_elements(n, "ContactHalfSpace") == 1);
    CHECK(n && count_text(n, "filename", "x.foot_r.obj") == 1 && count_text(n, "filename", "x.foot_l.obj") == 1);
    stance_xml_free(root);
}

/* import(export(m)) == m, bit for bit, with and without the floor and meshes; the floor
 * is left out by the import */
static void test_round_trip(const stance_model *m, const stance_contact *c)
{
    static const char *const files[2] = { "r.foot_r.obj", "r.foot_l.obj" };
    stance_osim_export_options opt;
    stance_model *b = calloc(1, sizeof *b);
    char path[128], err[STANCE_ERR_MAX];
    int k;
    memset(&opt, 0, sizeof opt);
    for (k = 0; k < 2; k++) {
        opt.floor = k;
        opt.floor_height = k ? 0.25 : 0.0;
        opt.contact = k ? c : NULL;
        opt.mesh_file = files;
        CHECK_MSG(export_to(m, &opt, "r.osim", path, sizeof path, err, sizeof err) == 0, "%s", err);
        CHECK_MSG(stance_osim_import(path, NULL, b, err, sizeof err) == 0, "%s", err);
        CHECK(same_model(m, b));
        CHECK(stance_body_index(b, STANCE_OSIM_FLOOR_BODY) < 0 && stance_coord_index(b, "platform_y") < 0);
    }
    free(b);
}

/* numbers the import transforms: limits (degrees to radians) and axes (normalised), on
 * awkward values; a locked coordinate held away from its default */
static void test_exact_numbers(const stance_model *m0)
{
    stance_model *m = malloc(sizeof *m), *b = calloc(1, sizeof *b);
    char path[128], err[STANCE_ERR_MAX];
    stance_rng rng;
    int knee, tx, k, i, j, ok = 1, moved = 0;
    memcpy(m, m0, sizeof *m);
    knee = stance_coord_index(m, "knee_angle_r");
    tx = stance_coord_index(m, "pelvis_tx");
    CHECK(knee >= 0 && tx >= 0);
    stance_rng_seed(&rng, 11);
    /* 40 limits on a rotational and a translational coordinate, from OpenSim values of
     * every size (as the import and the limits.txt reader make them: not every double
     * is a stiffness per degree divided by pi/180) */
    m->nlimit = 40;
    for (k = 0; k < m->nlimit; k++) {
        double r[6], v[6];
        for (i = 0; i < 6; i++) r[i] = stance_rng_uniform(&rng);
        snprintf(m->lim_name[k], STANCE_NAME_MAX, "lim%d", k);
        v[0] = -r[0] * pow(10.0, k % 5 - 1);
        v[1] = r[1] * 100;
        v[2] = r[2] * pow(10.0, k % 7);
        v[3] = r[3] * 3e3;
        v[4] = r[4] * 0.01;
        v[5] = 1e-3 + r[5] * 20;
        stance_limit_set_opensim(m, k, k % 2 ? tx : knee, v);
    }
    /* awkward unit axes on the hips' rotation1: as a model folder holds them, the
     * normalisation of a file's axis normalised again on load */
    for (j = 0; j < 60; j++) {
        double v[3], u[3], w[3];
        int b2 = stance_body_index(m, j % 2 ? "femur_l" : "femur_r");
        for (i = 0; i < 3; i++) v[i] = stance_rng_uniform(&rng) - 0.5;
        v[j % 3] += 1.0;
        stance_osim_unit_axis(v, u);
        stance_osim_unit_axis(u, m->jnt_axis[b2][0]);
        /* axes the import would not give back if written as they are */
        stance_osim_unit_axis(m->jnt_axis[b2][0], w);
        if (memcmp(w, m->jnt_axis[b2][0], sizeof w)) moved++;
        CHECK_MSG(export_to(m, NULL, "e.osim", path, sizeof path, err, sizeof err) == 0, "%s", err);
        CHECK_MSG(stance_osim_import(path, NULL, b, err, sizeof err) == 0, "%s", err);
        ok &= same_model(m, b);
    }
    CHECK(ok);
    CHECK_MSG(moved > 0, "%d of 60 axes needed a neighbour", moved);
    /* axes as a file gives them, in 6 decimals, normalised once (DeMers 2017's
     * radioulnar axes are such): most have no preimage within a few units in the last
     * place; the file's own numbers are found; and axes of full precision normalised
     * once (no short preimage) through a scaled neighbour */
    moved = 0;
    for (j = 0; j < 120; j++) {
        double v[3], w[3];
        char num[32];
        int b2 = stance_body_index(m, j % 2 ? "femur_l" : "femur_r");
        for (i = 0; i < 3; i++) {
            v[i] = stance_rng_uniform(&rng) - 0.5;
            if (j < 60) {
                snprintf(num, sizeof num, "%.6f", v[i]);
                v[i] = strtod(num, NULL);
            }
        }
        stance_osim_unit_axis(v, m->jnt_axis[b2][0]);
        stance_osim_unit_axis(m->jnt_axis[b2][0], w);
        if (memcmp(w, m->jnt_axis[b2][0], sizeof w)) moved++;
        CHECK_MSG(export_to(m, NULL, "e.osim", path, sizeof path, err, sizeof err) == 0, "axis %d: %s", j, err);
        CHECK_MSG(stance_osim_import(path, NULL, b, err, sizeof err) == 0, "%s", err);
        ok &= same_model(m, b);
    }
    CHECK(ok);
    CHECK_MSG(moved > 0, "%d of 120 axes are not their own normalisation", moved);
    CHECK(b->nlimit == 40);
    free(m);
    free(b);
}

/* the floor's names may not be taken by the model; a missing mesh body is an error */
static void test_refusals(const stance_model *m0, const stance_contact *c0)
{
    stance_model *m = malloc(sizeof *m);
    stance_contact *c = malloc(sizeof *c);
    stance_osim_export_options opt;
    char path[128], err[STANCE_ERR_MAX];
    memset(&opt, 0, sizeof opt);
    opt.floor = 1;
    memcpy(m, m0, sizeof *m);
    strcpy(m->body_name[3], STANCE_OSIM_FLOOR_BODY);
    CHECK(export_to(m, &opt, "f.osim", path, sizeof path, err, sizeof err) == -1 && strstr(err, "body named platform"));
    memcpy(m, m0, sizeof *m);
    strcpy(m->coord_name[2], "platform_z");
    CHECK(export_to(m, &opt, "f.osim", path, sizeof path, err, sizeof err) == -1 && strstr(err, "coordinate"));
    opt.floor = 0;
    CHECK(export_to(m, &opt, "f.osim", path, sizeof path, err, sizeof err) == 0);
    memcpy(m, m0, sizeof *m);
    memcpy(c, c0, sizeof *c);
    strcpy(c->mesh[1].body, "nosuchbody");
    opt.contact = c;
    CHECK(export_to(m, &opt, "f.osim", path, sizeof path, err, sizeof err) == -1 && strstr(err, "nosuchbody"));
    opt.floor_height = NAN;
    opt.contact = NULL;
    CHECK(export_to(m, &opt, "f.osim", path, sizeof path, err, sizeof err) == -1);
    free(m);
    free(c);
}

/* the OBJ file: one v line per vertex (body coordinates, exact), one f line per face */
static void test_obj(const stance_contact *c)
{
    char path[128], err[STANCE_ERR_MAX], line[256];
    const stance_mesh *me = &c->mesh[1];
    int nv = 0, nf = 0, same = 1, idx = 1;
    FILE *f;
    snprintf(path, sizeof path, "%s/m.obj", tmpdir);
    f = fopen(path, "wb");
    CHECK(stance_osim_export_obj(me, f, err, sizeof err) == 0);
    fclose(f);
    f = fopen(path, "r");
    while (f && fgets(line, sizeof line, f)) {
        double x, y, z;
        int a, b, d;
        if (sscanf(line, "v %lf %lf %lf", &x, &y, &z) == 3) {
            if (nv < me->nvert && !(x == me->vert[nv][0] && y == me->vert[nv][1] && z == me->vert[nv][2])) same = 0;
            nv++;
        } else if (sscanf(line, "f %d %d %d", &a, &b, &d) == 3) {
            if (nf < me->nface && !(a == me->face_vert[nf][0] + 1 && b == me->face_vert[nf][1] + 1
                                    && d == me->face_vert[nf][2] + 1)) idx = 0;
            nf++;
        }
    }
    if (f) fclose(f);
    CHECK(nv == me->nvert && nf == me->nface && same && idx);
    CHECK(nv == 999 && nf == 1994);
}

/* the import's floor rule on small inline models: a body `platform` on a joint from
 * ground (sockets direct or through frames) is left out; on another body it is an
 * ordinary body; a path point on a left-out floor is an error naming it */
static const char floor_xml[] =
    "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n"
    "<OpenSimDocument Version=\"40000\"><Model name=\"m\"><gravity>0 -9.8 0</gravity>\n"
    "<BodySet><objects>\n"
    "<Body name=\"rod\"><mass>2</mass><mass_center>0 -0.5 0</mass_center><inertia>0.2 0.01 0.2 0 0 0</inertia></Body>\n"
    "<Body name=\"platform\"><mass>1</mass><mass_center>0 0 0</mass_center><inertia>1 1 1 0 0 0</inertia></Body>\n"
    "</objects></BodySet><JointSet><objects>\n"
    "<CustomJoint name=\"pin\"><socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/rod</socket_child_frame>\n"
    "<coordinates><Coordinate name=\"swing\"><range>-3 3</range></Coordinate></coordinates><SpatialTransform>\n"
    "<TransformAxis name=\"rotation1\"><coordinates>swing</coordinates><axis>0 0 1</axis></TransformAxis>\n"
    "<TransformAxis name=\"rotation2\"><axis>1 0 0</axis></TransformAxis><TransformAxis name=\"rotation3\"><axis>0 1 0</axis></TransformAxis>\n"
    "<TransformAxis name=\"translation1\"><axis>1 0 0</axis></TransformAxis><TransformAxis name=\"translation2\"><axis>0 1 0</axis></TransformAxis>\n"
    "<TransformAxis name=\"translation3\"><axis>0 0 1</axis></TransformAxis></SpatialTransform></CustomJoint>\n"
    "<CustomJoint name=\"fl\"><socket_parent_frame>PARENT</socket_parent_frame><socket_child_frame>c</socket_child_frame>\n"
    "<coordinates><Coordinate name=\"platform_y\"><range>-1 1</range></Coordinate></coordinates>\n"
    "<frames><PhysicalOffsetFrame name=\"p\"><socket_parent>/ground</socket_parent><translation>0 0.1 0</translation></PhysicalOffsetFrame>\n"
    "<PhysicalOffsetFrame name=\"c\"><socket_parent>/bodyset/platform</socket_parent></PhysicalOffsetFrame></frames><SpatialTransform>\n"
    "<TransformAxis name=\"rotation1\"><axis>0 0 1</axis></TransformAxis>\n"
    "<TransformAxis name=\"rotation2\"><axis>1 0 0</axis></TransformAxis><TransformAxis name=\"rotation3\"><axis>0 1 0</axis></TransformAxis>\n"
    "<TransformAxis name=\"translation1\"><axis>1 0 0</axis></TransformAxis><TransformAxis name=\"translation2\"><coordinates>platform_y</coordinates><axis>0 1 0</axis></TransformAxis>\n"
    "<TransformAxis name=\"translation3\"><axis>0 0 1</axis></TransformAxis></SpatialTransform></CustomJoint>\n"
    "</objects></JointSet>FORCES</Model></OpenSimDocument>\n";

static const char floor_muscle[] =
    "<ForceSet><objects><Thelen2003Muscle name=\"mus\"><GeometryPath><PathPointSet><objects>\n"
    "<PathPoint><socket_parent_frame>/bodyset/rod</socket_parent_frame><location>0.1 0 0</location></PathPoint>\n"
    "<PathPoint><socket_parent_frame>/bodyset/platform</socket_parent_frame><location>0 -0.3 0</location></PathPoint>\n"
    "</objects></PathPointSet></GeometryPath><max_isometric_force>100</max_isometric_force><optimal_fiber_length>0.1</optimal_fiber_length>\n"
    "<tendon_slack_length>0.2</tendon_slack_length><pennation_angle_at_optimal>0</pennation_angle_at_optimal>\n"
    "<max_contraction_velocity>10</max_contraction_velocity></Thelen2003Muscle></objects></ForceSet>\n";

/* floor_xml with PARENT and FORCES replaced, imported into b; the import's status */
static int import_floor(const char *parent, const char *forces, stance_model *b, char *err, size_t errlen)
{
    char path[128], *text = malloc(sizeof floor_xml + sizeof floor_muscle + 64), *p;
    const char *t;
    FILE *f;
    int rc;
    for (t = floor_xml, p = text; *t; ) {
        if (!strncmp(t, "PARENT", 6)) { p += sprintf(p, "%s", parent); t += 6; }
        else if (!strncmp(t, "FORCES", 6)) { p += sprintf(p, "%s", forces); t += 6; }
        else *p++ = *t++;
    }
    *p = '\0';
    snprintf(path, sizeof path, "%s/floor.osim", tmpdir);
    f = fopen(path, "wb");
    fputs(text, f);
    fclose(f);
    free(text);
    rc = stance_osim_import(path, NULL, b, err, errlen);
    return rc;
}

static void test_floor_rule(void)
{
    stance_model *b = calloc(1, sizeof *b);
    char err[STANCE_ERR_MAX];
    /* through the joint's frame p on ground: left out */
    CHECK_MSG(import_floor("p", "", b, err, sizeof err) == 0, "%s", err);
    CHECK(b->nbody == 2 && stance_body_index(b, "platform") < 0 && stance_coord_index(b, "platform_y") < 0);
    /* directly on /ground: left out */
    CHECK_MSG(import_floor("/ground", "", b, err, sizeof err) == 0, "%s", err);
    CHECK(b->nbody == 2 && b->ncoord == 1);
    /* on the rod: an ordinary body with its coordinate */
    CHECK_MSG(import_floor("/bodyset/rod", "", b, err, sizeof err) == 0, "%s", err);
    CHECK(b->nbody == 3 && stance_body_index(b, "platform") == 2 && stance_coord_index(b, "platform_y") == 1);
    /* a model's own platform on ground, on a coordinate that is not the floor's (as
     * DeMers 2017's landing platform): an ordinary body */
    {
        char *t1 = tf_replace(floor_xml, "<Coordinate name=\"platform_y\">", "<Coordinate name=\"platform_ry\">");
        char *t2 = tf_replace(t1, "<coordinates>platform_y</coordinates>", "<coordinates>platform_ry</coordinates>");
        char *t3 = tf_replace(t2, "PARENT", "p"), *t4 = tf_replace(t3, "FORCES", "");
        char path[128];
        FILE *f;
        snprintf(path, sizeof path, "%s/own.osim", tmpdir);
        f = fopen(path, "wb");
        if (f) { fputs(t4, f); fclose(f); }
        CHECK_MSG(stance_osim_import(path, NULL, b, err, sizeof err) == 0 && b->nbody == 3
                  && stance_body_index(b, "platform") == 2 && stance_coord_index(b, "platform_ry") == 1, "%s", err);
        free(t1); free(t2); free(t3); free(t4);
    }
    /* a muscle on the left-out floor: an error naming it, with its line */
    CHECK(import_floor("p", floor_muscle, b, err, sizeof err) == -1);
    CHECK_MSG(strstr(err, "floor.osim:23:") && strstr(err, "'platform' is the floor"), "%s", err);
    /* on the rod, the same muscle is fine */
    CHECK_MSG(import_floor("/bodyset/rod", floor_muscle, b, err, sizeof err) == 0, "%s", err);
    free(b);
}

/* ------------------------------------------------------------ against OpenSim's file */

#define REF_2392 "../shared/ref/opensim-models/gait2392_millard2012muscle.osim"
#define REF_RAJAGOPAL "../shared/ref/opensim-models/Rajagopal2016.osim"

typedef struct {
    int leaves_default; /* a leaf of ours may be absent from OpenSim's element (its
                           default there)                                           */
    int defaulted;      /* such leaves                                              */
    int numbers;        /* numbers compared                                         */
    int words;          /* words (socket paths, names, true/false) compared         */
    int differ;         /* leaves that differ                                        */
    int unknown;        /* leaves of ours with no counterpart in OpenSim's file     */
} ref_count;

static int trimmed_eq(const char *a, const char *b)
{
    size_t na, nb;
    while (*a == ' ' || *a == '\t' || *a == '\n' || *a == '\r') a++;
    while (*b == ' ' || *b == '\t' || *b == '\n' || *b == '\r') b++;
    na = strlen(a);
    nb = strlen(b);
    while (na && (a[na - 1] == ' ' || a[na - 1] == '\t' || a[na - 1] == '\n')) na--;
    while (nb && (b[nb - 1] == ' ' || b[nb - 1] == '\t' || b[nb - 1] == '\n')) nb--;
    return na == nb && !strncmp(a, b, na);
}

/* the numbers of a text (at most 64); -1 if it is not all numbers */
static int parse_nums(const char *s, double *v)
{
    int n = 0;
    for (;;) {
        char *end;
        while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r') s++;
        if (!*s) return n;
        if (n == 64) return -1;
        v[n] = strtod(s, &end);
        if (end == s) return -1;
        n++;
        s = end;
    }
}

/* the child of n with like's tag and name attribute; else the one with its tag at the
 * same place among the children of that tag (OpenSim names every PathWrap "pathwrap") */
static const stance_xml_node *partner(const stance_xml_node *n, const stance_xml_node *like)
{
    const char *nm = stance_xml_attr_get(like, "name");
    const stance_xml_node *k;
    int nth = 0;
    for (k = like->parent ? like->parent->child : NULL; k && k != like; k = k->next)
        nth += !strcmp(k->name, like->name);
    for (k = n ? n->child : NULL; k; k = k->next) {
        const char *kn = stance_xml_attr_get(k, "name");
        if (strcmp(k->name, like->name)) continue;
        if ((nm == NULL) != (kn == NULL) || (nm && strcmp(nm, kn))) continue;
        return k;
    }
    if (!nm) return NULL;
    for (k = n ? n->child : NULL; k; k = k->next)
        if (!strcmp(k->name, like->name) && nth-- == 0) return k;
    return NULL;
}

/* Compare our element o with OpenSim's r, recursively: children are paired by tag and
 * name; a leaf's numbers must be equal (an axis the same direction to 1e-15: ours is
 * normalised), its words equal; `clamped` is ours by choice (false). */
static void ref_compare(const stance_xml_node *o, const stance_xml_node *r, ref_count *c)
{
    const stance_xml_node *k;
    for (k = o->child; k; k = k->next) {
        const stance_xml_node *q = partner(r, k);
        if (!q && !k->child && c->leaves_default) {
            c->defaulted++;
            continue;
        }
        if (!q) {
            c->unknown++;
            fprintf(stderr, "    not in OpenSim's file: <%s name=\"%s\"> line %d\n", k->name,
                    stance_xml_attr_get(k, "name") ? stance_xml_attr_get(k, "name") : "", k->line);
            continue;
        }
        if (k->child) { ref_compare(k, q, c); continue; }
        if (!strcmp(k->name, "clamped") || !strcmp(k->name, "credits")) continue;
        {
            double a[64], b[64];
            int na = parse_nums(k->text, a), nb = parse_nums(q->text, b), i, same = na == nb;
            if (na > 0 && nb > 0) {
                if (!strcmp(k->name, "axis") && na == 3 && nb == 3) {
                    /* OpenSim's axes need not be unit vectors: the same direction */
                    double nrm = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
                    for (i = 0; same && i < 3; i++) same = fabs(a[i] - b[i] / nrm) <= 1e-15;
                } else
                    for (i = 0; same && i < na; i++) same = a[i] == b[i];
                c->numbers += na;
            } else {
                /* OpenSim reads the quadrant "+y" as "y" */
                same = trimmed_eq(k->text, q->text)
                       || (!strcmp(k->name, "quadrant") && k->text[0] == '+' && trimmed_eq(k->text + 1, q->text));
                c->words++;
            }
            if (!same) {
                c->differ++;
                fprintf(stderr, "    <%s> line %d: '%s' vs OpenSim's '%s' (line %d)\n", k->name, k->line,
                        k->text, q->text, q->line);
            }
        }
    }
}

/* An OpenSim file imported whole, exported without floor and meshes: every element and
 * number of the export (all of it, or the sets named in `only`) is where OpenSim's own
 * file has it, with the same value; at least min_numbers numbers compared. */
static void against_opensim(const char *ref_path, const char *const *only, int min_numbers,
                            int leaves_default)
{
    stance_model *m = calloc(1, sizeof *m);
    char path[128], err[STANCE_ERR_MAX];
    stance_xml_node *ours, *ref;
    ref_count c;
    if (access(ref_path, R_OK) != 0) {
        printf("test_osim_export: %s not found: the comparison with OpenSim's file is skipped\n", ref_path);
        free(m);
        return;
    }
    memset(&c, 0, sizeof c);
    c.leaves_default = leaves_default;
    ref = stance_xml_load(ref_path, err, sizeof err);
    CHECK_MSG(ref != NULL, "%s", err);
    if (!ref) { free(m); return; }
    CHECK_MSG(stance_osim_import(ref_path, NULL, m, err, sizeof err) == 0, "%s", err);
    CHECK_MSG(export_to(m, NULL, "ref.osim", path, sizeof path, err, sizeof err) == 0, "%s", err);
    ours = stance_xml_load(path, err, sizeof err);
    CHECK(ours != NULL);
    if (ours) {
        if (!only) ref_compare(ours, ref, &c);
        else {
            const stance_xml_node *om = stance_xml_child(ours, "Model"), *rm = stance_xml_child(ref, "Model");
            for (; *only; only++) {
                const stance_xml_node *o = om ? stance_xml_child(om, *only) : NULL;
                const stance_xml_node *r = rm ? stance_xml_child(rm, *only) : NULL;
                CHECK_MSG(o && r, "%s: no <%s> in both files", ref_path, *only);
                if (o && r) ref_compare(o, r, &c);
            }
        }
        CHECK_MSG(c.differ == 0 && c.unknown == 0, "%s: %d differ, %d not in OpenSim's file", ref_path,
                  c.differ, c.unknown);
        CHECK_MSG(c.numbers > min_numbers && c.words > 100, "%s: %d numbers, %d words compared", ref_path,
                  c.numbers, c.words);
        printf("test_osim_export: %s: %d numbers and %d words where OpenSim's file has them (%d muscles; "
               "%d leaves at OpenSim's default there)\n", ref_path, c.numbers, c.words, m->nmtu, c.defaulted);
    }
    stance_xml_free(ours);
    stance_xml_free(ref);
    free(m);
}

static void test_against_opensim(void)
{
    /* Rajagopal 2016: its PinJoints come out as the CustomJoints they are, so only the
     * bodies (wrap objects), forces (path wraps, rigid tendons) and constraints
     * (couplers); its muscles leave out properties gait2392's set
     * (max_contraction_velocity, appliesForce) */
    static const char *const sets[] = { "BodySet", "ForceSet", "ConstraintSet", NULL };
    /* gait2392: bodies, frames, coordinates, axes, functions, 92 muscles and their paths */
    against_opensim(REF_2392, NULL, 3000, 0);
    against_opensim(REF_RAJAGOPAL, sets, 1000, 1);
}

int main(void)
{
    char err[STANCE_ERR_MAX];
    stance_model *m;
    stance_contact *c;
    strcpy(tmpdir, "/tmp/stance_test_export.XXXXXX");
    if (!mkdtemp(tmpdir)) { perror("mkdtemp"); return 2; }
    test_writer();
    test_floor_rule();
    test_against_opensim();
    m = stance_model_load(MODEL_DIR, err, sizeof err);
    c = stance_contact_load(CONTACT_DIR, err, sizeof err);
    CHECK_MSG(m && c, "%s", err);
    if (m && c) {
        test_counts(m, c);
        test_round_trip(m, c);
        test_exact_numbers(m);
        test_refusals(m, c);
        test_obj(c);
    }
    stance_model_free(m);
    stance_contact_free(c);
    {
        char cmd[128];
        snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
        if (system(cmd)) {}
    }
    return check_report("test_osim_export");
}
