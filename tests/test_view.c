/* Tests of the view layer (include/stance/view/): a synthetic run folder written here
 * (the shipped model's posture with a swaying ankle, ramps for the activations, a floor
 * moving 3 cm forward in 1 s, fixed floor forces) read back, its frames against the
 * closed forms they interpolate, its animation and plots parsed back with our XML reader:
 * frame counts, the elements of every frame, every coordinate inside the viewBox, the
 * floor's shift against the written displacement, the plots' series and their lengths. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "io/xml.h"
#include "stance/base/consts.h"
#include "stance/base/file.h"
#include "stance/dynamics/dynamics.h"
#include "stance/io/storage.h"
#include "stance/sim/world.h"
#include "stance/view/animate.h"
#include "stance/view/plot.h"
#include "stance/view/run.h"

#define NROW 101                /* t = 0, 0.01, ..., 1 */
#define LBL 128

static char dir[256];

static double row_t(int i) { return 0.01 * i; }
static double ankle(double t) { return 0.1 * sin(2.0 * STANCE_PI * t); }
static double plat_x(double t) { return 0.03 * t; }

/* one table: ncol labels, NROW rows of f(row, col) */
static void write_tab(const char *name, int ncol, char (*label)[LBL],
                      double (*f)(const stance_world *, int, int), const stance_world *w)
{
    char path[512];
    const char *lab[512];
    double *data = malloc((size_t)NROW * (size_t)ncol * sizeof *data);
    FILE *fp;
    int i, c;
    for (c = 0; c < ncol; c++) lab[c] = label[c];
    for (i = 0; i < NROW; i++)
        for (c = 0; c < ncol; c++) data[i * ncol + c] = c ? f(w, i, c) : row_t(i);
    snprintf(path, sizeof path, "%s/%s", dir, name);
    fp = fopen(path, "w");
    CHECK(fp && stance_table_write(fp, name, 0, ncol, lab, NROW, data) == 0);
    if (fp) fclose(fp);
    free(data);
}

static int ankle_dof = -1;
static double f_states(const stance_world *w, int i, int c)
{
    return w->q0[c - 1] + (c - 1 == ankle_dof ? ankle(row_t(i)) : 0.0);
}
static double f_act(const stance_world *w, int i, int c)
{
    (void)w;
    return fmod(0.013 * c + row_t(i), 1.0);
}
static double f_contact(const stance_world *w, int i, int c)
{
    int k = (c - 1) / 7, j = (c - 1) % 7;
    (void)i;
    return j == 1 ? 400.0 : j == 3 ? 0.05 : j == 4 ? w->floor_y : j == 5 ? (k ? -0.1 : 0.1) : 0.0;
}
static double f_platform(const stance_world *w, int i, int c)
{
    (void)w;
    return c == 1 ? plat_x(row_t(i)) : c == 4 ? 0.03 : 0.0;
}
static double f_com(const stance_world *w, int i, int c)
{
    (void)w;
    return c == 1 ? 0.01 * row_t(i) : c == 2 ? 0.95 : 0.0;
}

static stance_world *make_run(void)
{
    static char label[512][LBL];
    char err[STANCE_ERR_MAX], path[512];
    static const char *const xyz[3] = { "x", "y", "z" }, *const XYZ[3] = { "X", "Y", "Z" };
    stance_world *w = stance_world_load("params/model/gait2392_70", NULL, "params/contact",
                                        "params/posture/quiet_stance.txt", err, sizeof err);
    const stance_model *m;
    FILE *fp;
    int k, n;
    CHECK_MSG(w != NULL, "%s", err);
    if (!w) return NULL;
    m = w->m;
    strcpy(label[0], "time");
    for (k = 0; k < m->nq; k++) {
        int co = m->dof_coord[k];
        snprintf(label[1 + k], LBL, "/jointset/%s/%s/value", m->jnt_name[m->coord_joint[co]],
                 m->coord_name[co]);
        if (!strcmp(m->coord_name[co], "ankle_angle_r")) ankle_dof = k;
    }
    CHECK(ankle_dof >= 0);
    write_tab("states.sto", 1 + m->nq, label, f_states, w);
    for (k = 0; k < m->nmtu; k++) snprintf(label[1 + k], LBL, "%s", m->mtu_name[k]);
    write_tab("activations.sto", 1 + m->nmtu, label, f_act, w);
    for (n = 1, k = 0; k < w->contact->nmesh; k++) {
        int i;
        for (i = 0; i < 3; i++) snprintf(label[n++], LBL, "%s_ground_force_v%s", w->contact->mesh[k].name, xyz[i]);
        for (i = 0; i < 3; i++) snprintf(label[n++], LBL, "%s_ground_force_p%s", w->contact->mesh[k].name, xyz[i]);
        snprintf(label[n++], LBL, "%s_ground_torque_y", w->contact->mesh[k].name);
    }
    write_tab("contact.sto", n, label, f_contact, w);
    for (k = 0; k < 3; k++) {
        snprintf(label[1 + k], LBL, "platform_%s", xyz[k]);
        snprintf(label[4 + k], LBL, "platform_v%s", xyz[k]);
    }
    write_tab("platform.sto", 7, label, f_platform, w);
    for (k = 0; k < 3; k++) {
        snprintf(label[1 + k], LBL, "center_of_mass_%s", XYZ[k]);
        snprintf(label[4 + k], LBL, "center_of_mass_v%s", XYZ[k]);
    }
    write_tab("com.sto", 7, label, f_com, w);
    snprintf(path, sizeof path, "%s/world.txt", dir);
    fp = fopen(path, "w");
    if (fp) {
        fprintf(fp, "model params/model/gait2392_70\ncontact params/contact\n"
                    "posture params/posture/quiet_stance.txt\n");
        fclose(fp);
    }
    return w;
}

/* ------------------------------------------------------------ SVG checking */

static double vb_w, vb_h;
static long n_coords, n_outside;

static int has_class(const stance_xml_node *n, const char *cls)
{
    const char *c = stance_xml_attr_get(n, "class");
    return c && !strcmp(c, cls);
}

static void coord(double v, int is_y)
{
    n_coords++;
    if (!(v >= 0.0 && v <= (is_y ? vb_h : vb_w))) n_outside++;
}

/* the numbers of a points or d attribute, alternately x and y; their count */
static int coord_list(const char *s)
{
    int n = 0;
    while (*s) {
        char *end;
        double v;
        if (!(*s == '-' || *s == '.' || (*s >= '0' && *s <= '9'))) { s++; continue; }
        v = strtod(s, &end);
        if (end == s) { s++; continue; }
        coord(v, n % 2);
        n++;
        s = end;
    }
    return n;
}

static void attr_coord(const stance_xml_node *n, const char *name, int is_y)
{
    const char *v = stance_xml_attr_get(n, name);
    if (v) coord(atof(v), is_y);
}

/* every coordinate of the element and its descendants */
static void check_coords(const stance_xml_node *n)
{
    const stance_xml_node *c;
    const char *v;
    static const char *const xs[] = { "x", "x1", "x2", "cx" }, *const ys[] = { "y", "y1", "y2", "cy" };
    int k;
    if (!strcmp(n->name, "animate")) return;
    for (k = 0; k < 4; k++) { attr_coord(n, xs[k], 0); attr_coord(n, ys[k], 1); }
    if (!strcmp(n->name, "rect")) {
        coord(atof(stance_xml_attr_get(n, "x")) + atof(stance_xml_attr_get(n, "width")), 0);
        coord(atof(stance_xml_attr_get(n, "y")) + atof(stance_xml_attr_get(n, "height")), 1);
    }
    if ((v = stance_xml_attr_get(n, "points")) != NULL) coord_list(v);
    if ((v = stance_xml_attr_get(n, "d")) != NULL) coord_list(v);
    for (c = n->child; c; c = c->next) check_coords(c);
}

static void read_viewbox(const stance_xml_node *root)
{
    const char *vb = stance_xml_attr_get(root, "viewBox");
    double x0 = -1, y0 = -1;
    vb_w = vb_h = 0;
    CHECK(vb && sscanf(vb, "%lf %lf %lf %lf", &x0, &y0, &vb_w, &vb_h) == 4 && x0 == 0 && y0 == 0
          && vb_w > 0 && vb_h > 0);
}

static int count_class(const stance_xml_node *n, const char *name, const char *cls)
{
    const stance_xml_node *c;
    int k = 0;
    for (c = n->child; c; c = c->next) k += !strcmp(c->name, name) && has_class(c, cls);
    return k;
}

static const stance_xml_node *nth_class(const stance_xml_node *n, const char *name,
                                        const char *cls, int i)
{
    const stance_xml_node *c;
    for (c = n->child; c; c = c->next)
        if (!strcmp(c->name, name) && has_class(c, cls) && i-- == 0) return c;
    return NULL;
}

/* ------------------------------------------------------------ the checks */

static void test_frames(const stance_view_run *r, const stance_world *w)
{
    stance_view_frame f;
    int k;
    CHECK(r->nrow == NROW);
    CHECK_NEAR(r->t0, 0.0, 0.0);
    CHECK_NEAR(r->t1, 1.0, 1e-15);
    /* midway between two rows: the mean of the two rows' values */
    stance_view_frame_at(r, 0.135, &f);
    CHECK_NEAR(f.q[ankle_dof], w->q0[ankle_dof] + 0.5 * (ankle(0.13) + ankle(0.14)), 1e-12);
    CHECK_NEAR(f.platform[0], plat_x(0.135), 1e-12);
    CHECK_NEAR(f.com[0], 0.00135, 1e-12);
    CHECK_NEAR(f.force[1][1], 400.0, 0.0);
    CHECK_NEAR(f.cop[1][2], -0.1, 0.0);
    /* on a row: that row; outside the run: clamped */
    stance_view_frame_at(r, 0.25, &f);
    CHECK_NEAR(f.q[ankle_dof], w->q0[ankle_dof] + ankle(0.25), 1e-12);
    stance_view_frame_at(r, 7.0, &f);
    CHECK_NEAR(f.platform[0], plat_x(1.0), 1e-15);
    CHECK_NEAR(f.t, 1.0, 1e-15);
    for (k = 0; k < w->m->nmtu; k++)
        if (f.act[k] < 0 || f.act[k] > 1) break;
    CHECK(k == w->m->nmtu);
    /* frames: every 1/fps from t0, and the last row's time */
    CHECK(stance_view_frame_count(r, 25.0) == 26);
    CHECK(stance_view_frame_count(r, 7.0) == 8);
    CHECK(stance_view_frame_count(r, 3.0) == 4);
    CHECK(stance_view_frame_count(r, 0.8) == 2);
}

static void test_animation(const stance_view_run *r, int nmesh)
{
    char path[512], err[2 * STANCE_ERR_MAX];
    stance_xml_node *root;
    const stance_xml_node *c, *first = NULL, *last = NULL;
    int nframe = 0, good = 0, nf;
    snprintf(path, sizeof path, "%s/animation.svg", dir);
    CHECK_MSG(stance_view_animate_file(dir, path, 25.0, &nf, err, sizeof err) == 0, "%s", err);
    CHECK(nf == 26);
    root = stance_xml_load(path, err, sizeof err);
    CHECK_MSG(root != NULL, "%s", err);
    if (!root) return;
    CHECK(!strcmp(root->name, "svg"));
    read_viewbox(root);
    CHECK(stance_xml_attr_get(root, "data-frames") && atoi(stance_xml_attr_get(root, "data-frames")) == 26);
    n_coords = n_outside = 0;
    for (c = root->child; c; c = c->next) {
        const stance_xml_node *a;
        char want[64];
        if (!has_class(c, "frame")) continue;
        a = stance_xml_child(c, "animate");
        snprintf(want, sizeof want, "%.6g", (double)nframe / 26);
        good += a && !strcmp(stance_xml_attr_get(a, "calcMode"), "discrete")
                && strstr(stance_xml_attr_get(a, "keyTimes"), nframe ? want : "0")
                && count_class(c, "rect", "floor") == 2 && count_class(c, "polygon", "foot") == 2 * nmesh
                && count_class(c, "path", "skeleton") == 2 && count_class(c, "circle", "com") == 2
                && count_class(c, "circle", "com-ground") == 2 && count_class(c, "text", "time") == 1
                && count_class(c, "path", "force") == 2 * nmesh;
        if (!first) first = c;
        last = c;
        nframe++;
    }
    CHECK(nframe == 26);
    CHECK_MSG(good == nframe, "%d of %d frames hold every element", good, nframe);
    check_coords(root);
    CHECK_MSG(n_coords > 10000 && n_outside == 0, "%ld coordinates, %ld outside the viewBox %g x %g",
              n_coords, n_outside, vb_w, vb_h);
    if (first && last) {
        /* the sagittal floor moved 3 cm forward of its 80 cm length; the frontal one not */
        const stance_xml_node *s0 = nth_class(first, "rect", "floor", 0), *s1 = nth_class(last, "rect", "floor", 0);
        const stance_xml_node *f0 = nth_class(first, "rect", "floor", 1), *f1 = nth_class(last, "rect", "floor", 1);
        double w = atof(stance_xml_attr_get(s0, "width"));
        double dx = atof(stance_xml_attr_get(s1, "x")) - atof(stance_xml_attr_get(s0, "x"));
        CHECK_NEAR(dx, w * plat_x(1.0) / 0.8, 0.15);
        CHECK(dx > 1.0);
        CHECK_NEAR(atof(stance_xml_attr_get(f1, "x")), atof(stance_xml_attr_get(f0, "x")), 0.0);
    }
    stance_xml_free(root);
    /* a bad frame rate */
    {
        FILE *f = fopen("/dev/null", "w");
        CHECK(f && stance_view_animate(f, r, 0.0, err, sizeof err) == -1 && strstr(err, "frame rate"));
        if (f) fclose(f);
    }
}

static void test_plots(const stance_view_run *r)
{
    char pdir[512], path[700], err[2 * STANCE_ERR_MAX];
    int k, njoint = 0, expect[STANCE_VIEW_NPLOT];
    const stance_model *m = r->w->m;
    for (k = 0; k < m->nq; k++) {
        int co = m->dof_coord[k];
        njoint += m->body_parent[m->coord_joint[co]] != 0 && m->coord_type[co] == STANCE_COORD_ROTATIONAL;
    }
    expect[0] = 1; expect[1] = 2; expect[2] = njoint; expect[3] = 6; expect[4] = 2;
    expect[5] = 3 * r->w->contact->nmesh; expect[6] = 2 * r->w->contact->nmesh;
    CHECK(njoint >= 10);
    snprintf(pdir, sizeof pdir, "%s/plots", dir);
    CHECK(stance_mkdirs(pdir, err, sizeof err) == 0);
    CHECK_MSG(stance_view_plot(r, pdir, err, sizeof err) == 0, "%s", err);
    for (k = 0; k < STANCE_VIEW_NPLOT; k++) {
        stance_xml_node *root;
        const stance_xml_node *c;
        int nser = 0, full = 0;
        snprintf(path, sizeof path, "%s/%s", pdir, stance_view_plot_file[k]);
        root = stance_xml_load(path, err, sizeof err);
        CHECK_MSG(root != NULL, "%s", err);
        if (!root) continue;
        read_viewbox(root);
        n_coords = n_outside = 0;
        check_coords(root);
        CHECK_MSG(n_outside == 0, "%s: %ld of %ld coordinates outside the viewBox", path, n_outside, n_coords);
        for (c = root->child; c; c = c->next)
            if (!strcmp(c->name, "polyline") && has_class(c, "series")) {
                long before = n_coords;
                coord_list(stance_xml_attr_get(c, "points"));
                full += n_coords - before == 2 * NROW;
                nser++;
            }
        CHECK_MSG(nser == expect[k] && full == nser, "%s: %d series (%d of %d points), expected %d",
                  path, nser, full, NROW, expect[k]);
        CHECK(count_class(root, "g", "legend") == nser);
        stance_xml_free(root);
    }
}

/* a folder that is no run, and a run with a column missing: messages naming the file */
static void test_errors(void)
{
    char err[2 * STANCE_ERR_MAX], path[512], cmd[1200];
    stance_view_run r;
    snprintf(path, sizeof path, "%s/plots", dir);
    CHECK(stance_view_run_load(path, &r, err, sizeof err) == -1 && strstr(err, "world.txt")
          && strstr(err, "no such file"));
    /* a com.sto without center_of_mass_Y */
    snprintf(cmd, sizeof cmd, "%s/com.sto", dir);
    {
        FILE *f = fopen(cmd, "w");
        if (f) {
            fprintf(f, "com\nversion=1\nnRows=2\nnColumns=2\ninDegrees=no\nendheader\n"
                       "time\tcenter_of_mass_X\n0\t0\n1\t0\n");
            fclose(f);
        }
    }
    CHECK(stance_view_run_load(dir, &r, err, sizeof err) == -1);
    CHECK_MSG(strstr(err, "com.sto") != NULL, "%s", err);
}

/* remove the folder's files (and plots/) */
static void cleanup(void)
{
    char path[700];
    int k;
    for (k = 0; k < STANCE_VIEW_NPLOT; k++) {
        snprintf(path, sizeof path, "%s/plots/%s", dir, stance_view_plot_file[k]);
        remove(path);
    }
    snprintf(path, sizeof path, "%s/plots", dir);
    rmdir(path);
    for (k = 0; k < STANCE_VIEW_NTAB; k++) {
        snprintf(path, sizeof path, "%s/%s", dir, stance_view_table_file[k]);
        remove(path);
    }
    snprintf(path, sizeof path, "%s/world.txt", dir); remove(path);
    snprintf(path, sizeof path, "%s/animation.svg", dir); remove(path);
    rmdir(dir);
}

int main(void)
{
    char err[2 * STANCE_ERR_MAX];
    stance_view_run r;
    stance_world *w;
    strcpy(dir, "/tmp/stance_test_view.XXXXXX");
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 2;
    }
    w = make_run();
    if (w) {
        CHECK_MSG(stance_view_run_load(dir, &r, err, sizeof err) == 0, "%s", err);
        if (r.w) {
            test_frames(&r, w);
            test_animation(&r, w->contact->nmesh);
            test_plots(&r);
            stance_view_run_free(&r);
        }
        test_errors();
        stance_world_free(w);
    }
    cleanup();
    return check_report("test_view");
}
