/* Rejections of bad input, class by class, where the parsers' own tests do not already
 * cover them (test_model_io, test_osim, test_storage, test_contact, test_controller do
 * most): every rejection names the file, the line and what was expected.
 *
 *  - posture files (stance_posture_load, src/sim/posture.c): truncated / empty (end of file,
 *    at the last line), wrong arity, NaN / Inf / overflow / not a number, unknown and
 *    locked coordinates, duplicates, unknown keywords, over-long lines; and a good file
 *    loads to the shipped values;
 *  - .osim files (stance_osim_import): truncated, a cycle of joints, a missing parent
 *    body, duplicate bodies, a coordinate range with min > max, mass <= 0 and
 *    non-increasing spline knots (at their element's line), NaN, wrong arity, unknown
 *    names;
 *  - a file cut short for every line-oriented parser (model folder, Storage, contact
 *    folder, mesh, controller, groups, u_ff, posture): the error names FILE:LINE;
 *  - an input with a NUL byte or with no newline at the end does not confuse a reader.
 * Runs from the repository root (uses params/). Prints "test_errors: N passed, N failed". */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "check.h"
#include "stance/contact/contact.h"
#include "stance/control/controller.h"
#include "stance/model/model.h"
#include "stance/import/osim.h"
#include "stance/sim/posture.h"
#include "stance/io/storage.h"

static char root[] = "/tmp/stance_test_errors.XXXXXX";

/* ------------------------------------------------------------------ files */

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    char *b;
    long n;
    if (!f) { perror(path); exit(2); }
    if (fseek(f, 0, SEEK_END) || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET)) exit(2);
    b = malloc((size_t)n + 1);
    if (!b || fread(b, 1, (size_t)n, f) != (size_t)n) exit(2);
    b[n] = '\0';
    fclose(f);
    return b;
}

/* write n bytes to ROOT/name; returns the path (static buffer per call site use) */
static const char *put_n(const char *name, const char *text, size_t n)
{
    static char path[512];
    FILE *f;
    if (snprintf(path, sizeof path, "%s/%s", root, name) >= (int)sizeof path) {
        fprintf(stderr, "%s/%s: path too long\n", root, name);
        exit(2);
    }
    f = fopen(path, "wb");
    if (!f) { perror(path); exit(2); }
    if (fwrite(text, 1, n, f) != n || fclose(f)) { perror(path); exit(2); }
    return path;
}

static const char *put(const char *name, const char *text)
{
    return put_n(name, text, strlen(text));
}

/* text with the first occurrence of `from` replaced by `to` (malloc'd); exits if absent */
static char *replace(const char *text, const char *from, const char *to)
{
    const char *p = strstr(text, from);
    size_t a, n;
    char *r;
    if (!p) { fprintf(stderr, "replace: '%s' not found\n", from); exit(2); }
    a = (size_t)(p - text);
    n = strlen(text) - strlen(from) + strlen(to);
    r = malloc(n + 1);
    if (!r) exit(2);
    memcpy(r, text, a);
    memcpy(r + a, to, strlen(to));
    strcpy(r + a + strlen(to), p + strlen(from));
    return r;
}

/* the first `lines` lines of text (malloc'd) */
static char *head_lines(const char *text, int lines)
{
    const char *p = text;
    char *r;
    int k;
    for (k = 0; k < lines && *p; k++) {
        const char *nl = strchr(p, '\n');
        p = nl ? nl + 1 : p + strlen(p);
    }
    r = malloc((size_t)(p - text) + 1);
    if (!r) exit(2);
    memcpy(r, text, (size_t)(p - text));
    r[p - text] = '\0';
    return r;
}

static int count_lines(const char *text)
{
    int n = 0;
    for (; *text; text++) n += *text == '\n';
    return n;
}

/* the line number (1-based) of the first line containing `what` */
static int line_of(const char *text, const char *what)
{
    const char *p = strstr(text, what), *q;
    int n = 1;
    if (!p) { fprintf(stderr, "line_of: '%s' not found\n", what); exit(2); }
    for (q = text; q < p; q++) n += *q == '\n';
    return n;
}

/* err starts with "PATH:LINE: " and contains word */
static void expect_msg(int rc, const char *err, const char *path, int line, const char *word,
                       const char *label, int srcline)
{
    char want[600];
    snprintf(want, sizeof want, "%s:%d: ", path, line);
    CHECK_MSG(rc != 0, "%s (test_errors.c:%d): accepted, expected an error", label, srcline);
    CHECK_MSG(strncmp(err, want, strlen(want)) == 0,
              "%s (test_errors.c:%d): want prefix \"%s\" in: %s", label, srcline, want, err);
    CHECK_MSG(strstr(err, word) != NULL, "%s (test_errors.c:%d): want \"%s\" in: %s", label,
              srcline, word, err);
}

/* ------------------------------------------------------------------ posture */

static int posture_load(const stance_model *m, const char *path, char *err, double *q, double *fy)
{
    err[0] = '\0';
    return stance_posture_load(path, m, q, fy, err, STANCE_ERR_MAX);
}

static void posture_case(const stance_model *m, const char *text, int line, const char *word,
                         const char *label, int srcline)
{
    char err[STANCE_ERR_MAX];
    double q[STANCE_MAX_COORD], fy;
    const char *p = put("posture.txt", text);
    char path[512];
    int rc;
    snprintf(path, sizeof path, "%s", p);
    rc = posture_load(m, path, err, q, &fy);
    expect_msg(rc, err, path, line, word, label, srcline);
}

static void test_posture(const stance_model *m)
{
    const char *shipped = "params/posture/quiet_stance.txt";
    char *base = slurp(shipped), *t, err[STANCE_ERR_MAX], *longline;
    double q[STANCE_MAX_COORD], fy = -1, q2[STANCE_MAX_COORD], fy2 = -2;
    int kl = line_of(base, "coordinate knee_angle_r"), n = count_lines(base), k;

    /* the shipped file loads, and a copy gives the same values */
    CHECK_MSG(posture_load(m, shipped, err, q, &fy) == 0, "%s", err);
    CHECK_MSG(posture_load(m, put("ok.txt", base), err, q2, &fy2) == 0, "%s", err);
    CHECK(fy == fy2 && memcmp(q, q2, (size_t)m->nq * sizeof *q) == 0);

    /* truncated: half the lines, or nothing */
    t = head_lines(base, n / 2);
    posture_case(m, t, n / 2, "end of file", "posture truncated", __LINE__);
    posture_case(m, t, n / 2, "missing", "posture truncated", __LINE__);
    free(t);
    posture_case(m, "", 1, "missing", "posture empty", __LINE__);
    /* cut inside the last line (no newline at the end): still a clean error */
    t = head_lines(base, n);
    t[strlen(t) - 3] = '\0';
    {
        char err2[STANCE_ERR_MAX];
        double qq[STANCE_MAX_COORD], yy;
        int rc = posture_load(m, put("cut.txt", t), err2, qq, &yy);
        CHECK_MSG(rc == 0 || strstr(err2, "cut.txt:") != NULL, "cut posture: %s", err2);
    }
    free(t);

    /* wrong arity */
    t = replace(base, "coordinate knee_angle_r", "coordinate knee_angle_r 1");
    posture_case(m, t, kl, "expected 2 fields", "posture arity +1", __LINE__);
    free(t);
    t = replace(base, "coordinate knee_angle_r", "coordinate");
    posture_case(m, t, kl, "expected 2 fields", "posture arity -1", __LINE__);
    free(t);
    t = replace(base, "floor_height ", "floor_height 1 ");
    posture_case(m, t, line_of(base, "floor_height"), "expected 1 field", "posture floor arity", __LINE__);
    free(t);

    /* NaN, Inf, overflow, not a number */
    {
        static const char *const bad[] = { "nan", "-inf", "1e999", "0.1x", "Infinity" };
        for (k = 0; k < 5; k++) {
            char rep[128];
            snprintf(rep, sizeof rep, "coordinate knee_angle_r %s #", bad[k]);
            t = replace(base, "coordinate knee_angle_r", rep);
            posture_case(m, t, kl, "finite", bad[k], __LINE__);
            free(t);
        }
        t = replace(base, "floor_height ", "floor_height nan #");
        posture_case(m, t, line_of(base, "floor_height"), "finite", "posture floor nan", __LINE__);
        free(t);
    }

    /* unknown and locked names, duplicates, unknown keywords */
    t = replace(base, "coordinate knee_angle_r", "coordinate knee_angle_x");
    posture_case(m, t, kl, "not in the model", "posture unknown coordinate", __LINE__);
    free(t);
    {
        char extra[64];
        size_t len = strlen(base);
        t = malloc(len + 64);
        if (!t) exit(2);
        snprintf(extra, sizeof extra, "coordinate mtp_angle_r 0\n");
        memcpy(t, base, len);
        strcpy(t + len, extra);
        posture_case(m, t, n + 1, "locked", "posture locked coordinate", __LINE__);
        strcpy(t + len, "coordinate knee_angle_r 0\n");
        posture_case(m, t, n + 1, "given twice", "posture duplicate coordinate", __LINE__);
        strcpy(t + len, "floor_height 0\n");
        posture_case(m, t, n + 1, "given twice", "posture duplicate floor", __LINE__);
        strcpy(t + len, "coordinates knee_angle_r 0\n");
        posture_case(m, t, n + 1, "unknown keyword", "posture unknown keyword", __LINE__);
        free(t);
    }

    /* an over-long line */
    longline = malloc(3000);
    if (!longline) exit(2);
    strcpy(longline, "coordinate ");
    for (k = 11; k < 2990; k++) longline[k] = 'x';
    strcpy(longline + 2990, " 1\n");
    t = malloc(strlen(base) + 3001);
    if (!t) exit(2);
    strcpy(t, base);
    strcat(t, longline);
    posture_case(m, t, n + 1, "too long", "posture long line", __LINE__);
    free(t);
    free(longline);

    /* a NUL byte inside a line: an error at that line, not a silent cut */
    {
        size_t len = strlen(base);
        char *b = malloc(len + 1);
        int rc;
        const char *p;
        if (!b) exit(2);
        memcpy(b, base, len + 1);
        b[strstr(b, "coordinate knee_angle_r") - b + 10] = '\0';   /* "coordinate\0knee..." */
        p = put_n("nul.txt", b, len);
        rc = posture_load(m, p, err, q2, &fy2);
        CHECK_MSG(rc != 0 && strstr(err, "nul.txt:") != NULL, "posture NUL byte: %s", err);
        free(b);
    }
    free(base);
}

/* ------------------------------------------------------------------ osim */

static const char osim_min[] =
    "<?xml version=\"1.0\"?>\n"                                                          /* 1 */
    "<OpenSimDocument Version=\"40000\">\n"                                              /* 2 */
    "<Model name=\"m\">\n"                                                               /* 3 */
    "<gravity>0 -9.8 0</gravity><length_units>meters</length_units><force_units>N</force_units>\n"
    "<BodySet><objects>\n"                                                               /* 5 */
    "<Body name=\"b\"><mass>1</mass><mass_center>0 0 0</mass_center><inertia>1 1 1 0 0 0</inertia></Body>\n"
    "<Body name=\"c\"><mass>2</mass><mass_center>0 0 0</mass_center><inertia>1 1 1 0 0 0</inertia></Body>\n"
    "</objects></BodySet>\n"                                                             /* 8 */
    "<JointSet><objects>\n"                                                              /* 9 */
    "<CustomJoint name=\"j\"><socket_parent_frame>/ground</socket_parent_frame>\n"       /* 10 */
    "<socket_child_frame>/bodyset/b</socket_child_frame>\n"                              /* 11 */
    "<coordinates><Coordinate name=\"q\"><range>-1 1</range></Coordinate></coordinates>\n"
    "<SpatialTransform>\n"                                                               /* 13 */
    "<TransformAxis name=\"rotation1\"><coordinates>q</coordinates><axis>0 0 1</axis></TransformAxis>\n"
    "<TransformAxis name=\"rotation2\"><axis>1 0 0</axis></TransformAxis>\n"             /* 15 */
    "<TransformAxis name=\"rotation3\"><axis>0 1 0</axis></TransformAxis>\n"             /* 16 */
    "<TransformAxis name=\"translation1\"><coordinates>q</coordinates><axis>1 0 0</axis>\n"
    "<SimmSpline><x>-1 0 1</x><y>0 0.1 0.3</y></SimmSpline></TransformAxis>\n"           /* 18 */
    "<TransformAxis name=\"translation2\"><axis>0 1 0</axis></TransformAxis>\n"          /* 19 */
    "<TransformAxis name=\"translation3\"><axis>0 0 1</axis></TransformAxis>\n"          /* 20 */
    "</SpatialTransform></CustomJoint>\n"                                                /* 21 */
    "<CustomJoint name=\"k\"><socket_parent_frame>/bodyset/b</socket_parent_frame>\n"    /* 22 */
    "<socket_child_frame>/bodyset/c</socket_child_frame>\n"                              /* 23 */
    "<coordinates><Coordinate name=\"r\"><range>-1 1</range></Coordinate></coordinates>\n"
    "<SpatialTransform>\n"                                                               /* 25 */
    "<TransformAxis name=\"rotation1\"><coordinates>r</coordinates><axis>0 0 1</axis></TransformAxis>\n"
    "<TransformAxis name=\"rotation2\"><axis>1 0 0</axis></TransformAxis>\n"             /* 27 */
    "<TransformAxis name=\"rotation3\"><axis>0 1 0</axis></TransformAxis>\n"             /* 28 */
    "<TransformAxis name=\"translation1\"><axis>1 0 0</axis></TransformAxis>\n"          /* 29 */
    "<TransformAxis name=\"translation2\"><axis>0 1 0</axis></TransformAxis>\n"          /* 30 */
    "<TransformAxis name=\"translation3\"><axis>0 0 1</axis></TransformAxis>\n"          /* 31 */
    "</SpatialTransform></CustomJoint>\n"                                                /* 32 */
    "</objects></JointSet>\n"                                                            /* 33 */
    "<ForceSet><objects /></ForceSet>\n"                                                 /* 34 */
    "</Model>\n</OpenSimDocument>\n";                                                    /* 35, 36 */

static void osim_case(stance_model *mdl, const char *text, int line, const char *word,
                      const char *label, int srcline)
{
    char err[STANCE_ERR_MAX], path[512];
    int rc;
    snprintf(path, sizeof path, "%s", put("m.osim", text));
    err[0] = '\0';
    rc = stance_osim_import(path, NULL, mdl, err, sizeof err);
    expect_msg(rc, err, path, line, word, label, srcline);
}

static void test_osim(void)
{
    stance_model *mdl = malloc(sizeof *mdl);
    char err[STANCE_ERR_MAX], *t;
    if (!mdl) exit(2);
    err[0] = '\0';
    CHECK_MSG(stance_osim_import(put("m.osim", osim_min), NULL, mdl, err, sizeof err) == 0,
              "the base .osim imports: %s", err);
    CHECK(mdl->nbody == 3 && mdl->nq == 2);

    /* truncated: inside the SpatialTransform, and inside a start tag */
    t = head_lines(osim_min, 16);
    osim_case(mdl, t, 17, "end of file", "osim truncated", __LINE__);
    t[strlen(t) - 20] = '\0';
    osim_case(mdl, t, 16, "expected </axis>", "osim cut in an end tag", __LINE__);
    free(t);
    {
        char *h = head_lines(osim_min, 15);
        size_t k = strlen(h);
        free(h);
        t = head_lines(osim_min, 16);
        t[k + 12] = '\0';                        /* "<TransformAx" */
        osim_case(mdl, t, 16, "end of file", "osim cut in a start tag", __LINE__);
        free(t);
    }
    /* a cycle: j from c to b and k from b to c (neither reaches ground) */
    {
        char *a = replace(osim_min, "<socket_parent_frame>/ground", "<socket_parent_frame>/bodyset/c");
        osim_case(mdl, a, 10, "loop", "osim cycle", __LINE__);
        free(a);
    }
    /* a missing parent body, a duplicate body */
    t = replace(osim_min, "<socket_parent_frame>/bodyset/b", "<socket_parent_frame>/bodyset/x");
    osim_case(mdl, t, 22, "no body 'x'", "osim missing parent", __LINE__);
    free(t);
    t = replace(osim_min, "<Body name=\"c\">", "<Body name=\"b\">");
    osim_case(mdl, t, 7, "duplicate body", "osim duplicate body", __LINE__);
    free(t);
    /* out of range: range min > max, mass <= 0 */
    t = replace(osim_min, "<range>-1 1</range>", "<range>1 -1</range>");
    osim_case(mdl, t, 12, "range minimum", "osim range", __LINE__);
    free(t);
    t = replace(osim_min, "<mass>2</mass>", "<mass>0</mass>");
    osim_case(mdl, t, 7, "> 0", "osim zero mass", __LINE__);
    free(t);
    t = replace(osim_min, "<mass>2</mass>", "<mass>-3</mass>");
    osim_case(mdl, t, 7, "> 0", "osim negative mass", __LINE__);
    free(t);
    /* non-increasing knots */
    t = replace(osim_min, "<x>-1 0 1</x>", "<x>-1 0 0</x>");
    osim_case(mdl, t, 18, "strictly increasing", "osim equal knots", __LINE__);
    free(t);
    t = replace(osim_min, "<x>-1 0 1</x>", "<x>-1 1 0</x>");
    osim_case(mdl, t, 18, "j.translation1", "osim decreasing knots", __LINE__);
    free(t);
    /* NaN and Inf, wrong arity, unknown names */
    t = replace(osim_min, "<mass>2</mass>", "<mass>nan</mass>");
    osim_case(mdl, t, 7, "not finite", "osim nan", __LINE__);
    free(t);
    t = replace(osim_min, "<y>0 0.1 0.3</y>", "<y>0 inf 0.3</y>");
    osim_case(mdl, t, 18, "not finite", "osim inf", __LINE__);
    free(t);
    t = replace(osim_min, "<y>0 0.1 0.3</y>", "<y>0 0.1</y>");
    osim_case(mdl, t, 18, "3 x values but 2 y values", "osim spline arity", __LINE__);
    free(t);
    t = replace(osim_min, "<inertia>1 1 1 0 0 0</inertia></Body>\n<Body name=\"c\">",
                "<inertia>1 1 1 0 0</inertia></Body>\n<Body name=\"c\">");
    osim_case(mdl, t, 6, "expected 6 numbers", "osim inertia arity", __LINE__);
    free(t);
    t = replace(osim_min, "<coordinates>r</coordinates>", "<coordinates>s</coordinates>");
    osim_case(mdl, t, 26, "'s' is not a coordinate", "osim unknown coordinate", __LINE__);
    free(t);
    t = replace(osim_min, "<TransformAxis name=\"rotation2\"><axis>1 0 0</axis></TransformAxis>\n"
                "<TransformAxis name=\"rotation3\"><axis>0 1 0</axis></TransformAxis>\n"
                "<TransformAxis name=\"translation1\"><axis>1 0 0</axis>",
                "<TransformAxis name=\"rotation2\"><axis>1 0 0</axis></TransformAxis>\n"
                "<TransformAxis name=\"rotation2\"><axis>0 1 0</axis></TransformAxis>\n"
                "<TransformAxis name=\"translation1\"><axis>1 0 0</axis>");
    osim_case(mdl, t, 28, "rotation2", "osim duplicate axis", __LINE__);
    free(t);
    free(mdl);
}

/* ------------------------------------------------------------------ cut short */

/* the k-th line-oriented file cut to its first `keep` lines must fail with FILE:LINE */
static void test_cut_short(const stance_model *m)
{
    char err[STANCE_ERR_MAX], dir[600], path[700], *text, *t;
    int n;

    /* model folder: joints.txt cut in the middle of a joint block */
    {
        static const char *const files[5] = { "model.txt", "bodies.txt", "functions.txt",
                                              "joints.txt", "muscles.txt" };
        stance_model *l;
        int i, jl = 0;
        snprintf(dir, sizeof dir, "%s/model", root);
        CHECK(mkdir(dir, 0755) == 0);
        for (i = 0; i < 5; i++) {
            char src[256];
            snprintf(src, sizeof src, "params/model/gait2392_70/%s", files[i]);
            text = slurp(src);
            if (i == 3) {
                jl = line_of(text, "joint hip_r");
                n = jl + 2;                              /* joint, parent_frame, child_frame */
                t = head_lines(text, n);
                free(text);
                text = t;
            }
            snprintf(path, sizeof path, "model/%s", files[i]);
            put(path, text);
            free(text);
        }
        err[0] = '\0';
        l = stance_model_load(dir, err, sizeof err);
        snprintf(path, sizeof path, "%s/joints.txt", dir);
        expect_msg(l == NULL, err, path, jl, "missing",
                   "model joints.txt cut short", __LINE__);
        stance_model_free(l);
        for (i = 0; i < 5; i++) {
            snprintf(path, sizeof path, "%s/%s", dir, files[i]);
            unlink(path);
        }
        rmdir(dir);
    }

    /* Storage: cut inside a row */
    {
        stance_table tb;
        text = slurp("params/motion/stand_and_squat.mot");
        n = line_of(text, "endheader") + 4;
        t = head_lines(text, n);
        t[strlen(t) - 12] = '\0';
        snprintf(path, sizeof path, "%s", put("cut.mot", t));
        err[0] = '\0';
        expect_msg(stance_table_read(path, &tb, err, sizeof err), err, path, n, "expected 20 numbers",
                   "storage cut in a row", __LINE__);
        free(t);
        free(text);
    }

    /* contact folder: contact.txt cut before its meshes; a mesh cut before its faces */
    {
        stance_contact *c;
        static const char mesh[] = "name a\nbody calcn_r\nplacement 0 0 0 0 0 0\n"
                                   "vertex 0 0 0\nvertex 0.1 0 0\nvertex 0 0 0.1\nface 0 1 2\n";
        static stance_mesh ms;
        snprintf(dir, sizeof dir, "%s/contact", root);
        CHECK(mkdir(dir, 0755) == 0);
        text = slurp("params/contact/contact.txt");
        n = line_of(text, "mesh foot_r.mesh") - 1;
        t = head_lines(text, n);
        put("contact/contact.txt", t);
        err[0] = '\0';
        c = stance_contact_load(dir, err, sizeof err);
        snprintf(path, sizeof path, "%s/contact.txt", dir);
        expect_msg(c == NULL, err, path, n, "mesh", "contact.txt cut short", __LINE__);
        stance_contact_free(c);
        free(t);
        free(text);
        snprintf(path, sizeof path, "%s/contact/contact.txt", root);
        unlink(path);
        rmdir(dir);

        t = head_lines(mesh, 6);
        snprintf(path, sizeof path, "%s", put("cut.mesh", t));
        err[0] = '\0';
        expect_msg(stance_mesh_load(path, &ms, err, sizeof err), err, path, 6, "face",
                   "mesh cut before its faces", __LINE__);
        free(t);
        t = head_lines(mesh, 4);
        t[strlen(t) - 3] = '\0';                 /* "vertex 0 " */
        snprintf(path, sizeof path, "%s", put("cut.mesh", t));
        err[0] = '\0';
        expect_msg(stance_mesh_load(path, &ms, err, sizeof err), err, path, 4, "expected 3 fields",
                   "mesh cut in a vertex", __LINE__);
        free(t);
    }

    /* controller, groups and u_ff files cut short */
    {
        stance_controller *ctl = malloc(sizeof *ctl);
        int group[STANCE_MAX_MTU];
        double uff[STANCE_MAX_MTU];
        char gpath[700];
        if (!ctl) exit(2);
        text = slurp("params/controller/groups.txt");
        n = line_of(text, "muscle soleus");
        t = head_lines(text, n);
        snprintf(gpath, sizeof gpath, "%s", put("groups.txt", t));
        err[0] = '\0';
        expect_msg(stance_groups_load(gpath, m, group, err, sizeof err), err, gpath, n,
                   "no group for muscle", "groups cut short", __LINE__);
        free(t);
        put("groups.txt", text);
        free(text);

        text = slurp("params/uff/zero.txt");
        n = line_of(text, "uff soleus");
        t = head_lines(text, n);
        snprintf(path, sizeof path, "%s", put("uff.txt", t));
        err[0] = '\0';
        expect_msg(stance_uff_load(path, m, uff, err, sizeof err), err, path, n, "no u_ff for muscle",
                   "u_ff cut short", __LINE__);
        free(t);
        free(text);

        text = slurp("params/controller/zero-delay-p2d2.txt");
        t = replace(text, "uff_file ../uff/zero.txt", "uff_all 0 #");
        free(text);
        text = t;
        n = line_of(text, "gain knee_flexor");
        t = head_lines(text, n);
        snprintf(path, sizeof path, "%s", put("ctl.txt", t));
        err[0] = '\0';
        expect_msg(stance_controller_load(path, m, ctl, err, sizeof err), err, path, n, "no gains for group",
                   "controller cut short", __LINE__);
        free(t);
        free(text);
        free(ctl);
        unlink(gpath);
    }
}

int main(void)
{
    stance_model *m;
    char err[STANCE_ERR_MAX];
    if (!mkdtemp(root)) { perror("mkdtemp"); return 2; }
    m = stance_model_load("params/model/gait2392_70", err, sizeof err);
    CHECK_MSG(m != NULL, "the shipped model (run from the repository root): %s", err);
    if (m) {
        test_posture(m);
        test_cut_short(m);
    }
    test_osim();
    stance_model_free(m);
    {
        static const char *const left[] = { "posture.txt", "ok.txt", "cut.txt", "nul.txt", "m.osim",
                                            "cut.mot", "cut.mesh", "uff.txt", "ctl.txt", "groups.txt" };
        char p[600];
        size_t i;
        for (i = 0; i < sizeof left / sizeof left[0]; i++) {
            snprintf(p, sizeof p, "%s/%s", root, left[i]);
            unlink(p);
        }
        CHECK_MSG(rmdir(root) == 0, "%s: not empty after the tests", root);
    }
    return check_report("test_errors");
}
