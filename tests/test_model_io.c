/* tests of the model folder (src/model/model_read.c, model_write.c, model_check.c):
 * build a small model in C, finalize, write, load back and
 * compare every field; write again and compare bytes; derived rotations against closed
 * forms; then one broken file per error class of params/README.md. */
#include "stance/model/model.h"
#include "stance/model/function.h"
#include "stance/math/spatial.h"
#include "check.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define PI 3.14159265358979323846

static const char *const model_files[5] = { "model.txt", "bodies.txt", "functions.txt",
                                            "joints.txt", "muscles.txt" };

/* ------------------------------------------------------------------ file helpers */

static void path2(char *buf, size_t n, const char *dir, const char *name)
{
    snprintf(buf, n, "%s/%s", dir, name);
}

static int put_file(const char *dir, const char *name, const char *text)
{
    char p[1024];
    FILE *f;
    path2(p, sizeof p, dir, name);
    f = fopen(p, "w");
    if (!f) return -1;
    if (fputs(text, f) < 0) { fclose(f); return -1; }
    return fclose(f);
}

/* whole file into a heap string (NULL if unreadable); *len its size */
static char *slurp(const char *dir, const char *name, size_t *len)
{
    char p[1024];
    FILE *f;
    char *s;
    long n;
    path2(p, sizeof p, dir, name);
    f = fopen(p, "rb");
    if (!f) return NULL;
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        return NULL;
    }
    s = malloc((size_t)n + 1);
    if (s && fread(s, 1, (size_t)n, f) != (size_t)n) { free(s); s = NULL; }
    if (s) s[n] = '\0';
    fclose(f);
    if (len) *len = (size_t)n;
    return s;
}

/* remove a model folder (our five files and their temporaries) */
static void rm_model_dir(const char *dir)
{
    char p[1024], t[128];
    int i;
    for (i = 0; i < 7; i++) {
        const char *f = i < 5 ? model_files[i] : i == 5 ? "limits.txt" : "tendons.txt";
        path2(p, sizeof p, dir, f);
        unlink(p);
        snprintf(t, sizeof t, ".%s.tmp", f);
        path2(p, sizeof p, dir, t);
        unlink(p);
    }
    rmdir(dir);
}

static int dir_entries(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    int n = 0;
    if (!d) return -1;
    while ((e = readdir(d)) != NULL)
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0) n++;
    closedir(d);
    return n;
}

/* ------------------------------------------------------------------ the model in C */

static int add_func(stance_model *m, const char *name, int type, double a, double b)
{
    int f = m->nfunc++;
    strcpy(m->func_name[f], name);
    m->func_type[f] = type;
    m->func_a[f] = a;
    m->func_b[f] = b;
    m->func_base[f] = -1;
    m->func_knotadr[f] = 0;
    m->func_nknot[f] = 0;
    return f;
}

static int add_spline(stance_model *m, const char *name, int type, int n, const double *x,
                      const double *y)
{
    int f = add_func(m, name, type, 0.0, 0.0), i;
    m->func_knotadr[f] = m->nknot;
    m->func_nknot[f] = n;
    for (i = 0; i < n; i++) {
        m->knot_x[m->nknot] = x[i];
        m->knot_y[m->nknot] = y[i];
        m->nknot++;
    }
    return f;
}

static int add_body(stance_model *m, const char *name, int parent, double mass,
                    const double com[3], const double I[6])
{
    int b = m->nbody++;
    strcpy(m->body_name[b], name);
    m->body_parent[b] = parent;
    m->body_mass[b] = mass;
    memcpy(m->body_com[b], com, sizeof m->body_com[b]);
    memcpy(m->body_inertia[b], I, sizeof m->body_inertia[b]);
    return b;
}

static void set_joint(stance_model *m, int b, const char *name, const double pf[6],
                      const double cf[6])
{
    int k;
    strcpy(m->jnt_name[b], name);
    memcpy(m->jnt_parent_pos[b], pf, 3 * sizeof(double));
    memcpy(m->jnt_parent_ori[b], pf + 3, 3 * sizeof(double));
    memcpy(m->jnt_child_pos[b], cf, 3 * sizeof(double));
    memcpy(m->jnt_child_ori[b], cf + 3, 3 * sizeof(double));
    for (k = 0; k < 6; k++) {
        m->jnt_axis_coord[b][k] = -1;
        m->jnt_axis_func[b][k] = -1;
        m->jnt_axis[b][k][0] = k % 3 == 0;
        m->jnt_axis[b][k][1] = k % 3 == 1;
        m->jnt_axis[b][k][2] = k % 3 == 2;
    }
}

static void set_axis(stance_model *m, int b, int k, double x, double y, double z, int c, int f)
{
    m->jnt_axis[b][k][0] = x;
    m->jnt_axis[b][k][1] = y;
    m->jnt_axis[b][k][2] = z;
    m->jnt_axis_coord[b][k] = c;
    m->jnt_axis_func[b][k] = f;
}

static int add_coord(stance_model *m, const char *name, int joint, int type, double def,
                     double lo, double hi, int locked, double value)
{
    int c = m->ncoord++;
    strcpy(m->coord_name[c], name);
    m->coord_joint[c] = joint;
    m->coord_type[c] = type;
    m->coord_default[c] = def;
    m->coord_default_speed[c] = 0.0;
    m->coord_range[c][0] = lo;
    m->coord_range[c][1] = hi;
    m->coord_locked[c] = locked;
    m->coord_lock_value[c] = locked ? value : def;
    return c;
}

static int add_mtu(stance_model *m, const char *name, int type, double fmax, double lopt,
                   double lts, double penn, double vmax)
{
    int i = m->nmtu++, k;
    strcpy(m->mtu_name[i], name);
    m->mtu_type[i] = type;
    m->mtu_fmax[i] = fmax;
    m->mtu_lopt[i] = lopt;
    m->mtu_lts[i] = lts;
    m->mtu_penn[i] = penn;
    m->mtu_vmax[i] = vmax;
    for (k = 0; k < STANCE_MP_COUNT; k++) m->mtu_param[i][k] = NAN;
    m->mtu_pathadr[i] = m->npath;
    m->mtu_npath[i] = 0;
    return i;
}

static int add_point(stance_model *m, int type, int body, double x, double y, double z)
{
    int p = m->npath++, k;
    m->path_type[p] = type;
    m->path_body[p] = body;
    m->path_pos[p][0] = x;
    m->path_pos[p][1] = y;
    m->path_pos[p][2] = z;
    m->path_coord[p] = -1;
    m->path_range[p][0] = m->path_range[p][1] = 0.0;
    for (k = 0; k < 3; k++) m->path_mcoord[p][k] = m->path_mfunc[p][k] = -1;
    m->mtu_npath[m->nmtu - 1]++;
    return p;
}

/* ground -> pelvis (OpenSim-like 6-coordinate free CustomJoint) -> thigh (rotation, a
 * locked coordinate, SimmSpline and multiplier translations) -> toe (no coordinate).
 * Named functions first, then the inline ones in the order of the axes, as a load of
 * the written folder produces them. */
static stance_model *build_model(void)
{
    static const double ktx_x[12] = { -2.0944, -1.74533, -1.39626, -1.0472, -0.698132,
                                      -0.349066, -0.174533, 0.197344, 0.337395, 0.490178,
                                      1.52146, 2.0944 };
    static const double ktx_y[12] = { -0.0032, 0.00179, 0.00411, 0.0041, 0.00212, -0.001,
                                      -0.0031, -0.005227, -0.005435, -0.005574, -0.005435,
                                      -0.00525 };
    static const double kty_x[5] = { -2.0944, -1.22173, -0.523599, 0, 0.174533 };
    static const double kty_y[5] = { -0.4226, -0.4082, -0.399, -0.3953, -0.396 };
    static const double com1[3] = { -0.0707, 0, 0 }, I1[6] = { 0.1028, 0.0871, 0.0579, 0, 0, 0 };
    static const double com2[3] = { 0, -0.17, 0 }, I2[6] = { 0.1339, 0.0351, 0.1412, 0.001, -0.002, 0.0005 };
    static const double com3[3] = { 0.0346, 0.006, -0.0175 }, I3[6] = { 0.0001, 0.0002, 0.0001, 0, 0, 0 };
    static const double zero6[6] = { 0, 0, 0, 0, 0, 0 };
    static const double hip_pf[6] = { -0.0707, -0.0661, 0.0835, 0.1, -0.2, 0.3 };
    static const double hip_cf[6] = { 0, 0.4, 0, 0, 0, 0 };
    static const double toe_pf[6] = { 0.1788, -0.002, 0.00108, 0, 0, 0 };
    stance_model *m = calloc(1, sizeof *m);
    int fktx, fkty, fmul, fmpx, fcon, c0, knee, klock, i, p;
    if (!m) return NULL;
    strcpy(m->name, "tiny_model");
    m->gravity[1] = -9.80665;
    strcpy(m->body_name[0], "ground");
    m->body_parent[0] = -1;
    m->nbody = 1;
    add_body(m, "pelvis", 0, 11.777, com1, I1);
    add_body(m, "thigh", 1, 9.3014, com2, I2);
    add_body(m, "toe", 2, 0.2166, com3, I3);

    fktx = add_spline(m, "knee_tx", STANCE_FN_SIMM_SPLINE, 12, ktx_x, ktx_y);
    fkty = add_spline(m, "knee_ty", STANCE_FN_NATURAL_SPLINE, 5, kty_x, kty_y);
    fmul = add_func(m, "knee_ty_s", STANCE_FN_MULTIPLIER, 0.96, 0.0);
    m->func_base[fmul] = fkty;
    fmpx = add_func(m, "mp_x", STANCE_FN_LINEAR, 0.01, 0.02);
    fcon = add_func(m, "c_named", STANCE_FN_CONSTANT, 0.5, 0.0);

    /* ground_pelvis: tilt about z, list about x, rotation about y, then tx ty tz */
    set_joint(m, 1, "ground_pelvis", zero6, zero6);
    c0 = add_coord(m, "pelvis_tilt", 1, STANCE_COORD_ROTATIONAL, 0, -1.5708, 1.5708, 0, 0);
    add_coord(m, "pelvis_list", 1, STANCE_COORD_ROTATIONAL, 0, -1.5708, 1.5708, 0, 0);
    add_coord(m, "pelvis_rotation", 1, STANCE_COORD_ROTATIONAL, 0, -1.5708, 1.5708, 0, 0);
    add_coord(m, "pelvis_tx", 1, STANCE_COORD_TRANSLATIONAL, 0, -5, 5, 0, 0);
    add_coord(m, "pelvis_ty", 1, STANCE_COORD_TRANSLATIONAL, 0.95, -1, 2, 0, 0);
    add_coord(m, "pelvis_tz", 1, STANCE_COORD_TRANSLATIONAL, 0, -3, 3, 0, 0);
    m->coord_default_speed[c0 + 3] = 1.2;
    set_axis(m, 1, 0, 0, 0, 1, c0 + 0, add_func(m, "", STANCE_FN_LINEAR, 1, 0));
    set_axis(m, 1, 1, 1, 0, 0, c0 + 1, add_func(m, "", STANCE_FN_LINEAR, 1, 0));
    set_axis(m, 1, 2, 0, 1, 0, c0 + 2, add_func(m, "", STANCE_FN_LINEAR, 1, 0));
    set_axis(m, 1, 3, 1, 0, 0, c0 + 3, add_func(m, "", STANCE_FN_LINEAR, 1, 0));
    set_axis(m, 1, 4, 0, 1, 0, c0 + 4, add_func(m, "", STANCE_FN_LINEAR, 1, 0));
    set_axis(m, 1, 5, 0, 0, 1, c0 + 5, add_func(m, "", STANCE_FN_LINEAR, 1, 0));

    /* hip (knee-like): rotation about a non-unit z, a locked coordinate on a skew axis,
     * spline and multiplier translations, a constant offset */
    set_joint(m, 2, "hip", hip_pf, hip_cf);
    knee = add_coord(m, "knee_angle", 2, STANCE_COORD_ROTATIONAL, -0.1, -2.0944, 0.174533, 0, 0);
    klock = add_coord(m, "knee_lock", 2, STANCE_COORD_ROTATIONAL, 0, -1, 1, 1, 0.1);
    set_axis(m, 2, 0, 0, 0, 2, knee, add_func(m, "", STANCE_FN_LINEAR, 1, 0));
    set_axis(m, 2, 1, 1, 1, 0, klock, add_func(m, "", STANCE_FN_LINEAR, -1, 0.25));
    set_axis(m, 2, 2, 0, 1, 0, -1, -1);
    set_axis(m, 2, 3, 1, 0, 0, knee, fktx);
    set_axis(m, 2, 4, 0, 1, 0, knee, fmul);
    set_axis(m, 2, 5, 0, 0, 1, -1, add_func(m, "", STANCE_FN_CONSTANT, 0.05, 0));

    /* toe: no coordinate, a named constant rotation */
    set_joint(m, 3, "toe_weld", toe_pf, zero6);
    set_axis(m, 3, 0, 1, 0, 0, -1, fcon);

    i = add_mtu(m, "rect_fem", STANCE_MTU_MILLARD2012, 1169, 0.114, 0.31, 0.0872665, 10);
    m->mtu_param[i][STANCE_MP_FIBER_DAMPING] = 0.01;
    m->mtu_param[i][STANCE_MP_AFL_MINIMUM_VALUE] = 0.1;
    m->mtu_param[i][STANCE_MP_TFL_STRAIN_AT_ONE_NORM_FORCE] = 0.049;
    add_point(m, STANCE_PATH_FIXED, 1, -0.0295, -0.0311, 0.0968);
    p = add_point(m, STANCE_PATH_CONDITIONAL, 2, 0.0334, -0.403, 0.0019);
    m->path_coord[p] = knee;
    m->path_range[p][0] = -2.61799;
    m->path_range[p][1] = -1.45997;
    p = add_point(m, STANCE_PATH_MOVING, 2, 0, 0, 0);
    m->path_mcoord[p][0] = knee; m->path_mfunc[p][0] = fmpx;
    m->path_mcoord[p][1] = knee; m->path_mfunc[p][1] = fkty;
    m->path_mcoord[p][2] = klock; m->path_mfunc[p][2] = fmpx;
    add_point(m, STANCE_PATH_FIXED, 3, 0.05, -0.45, 0);

    i = add_mtu(m, "glut_max", STANCE_MTU_THELEN2003, 382, 0.142, 0.125, 0, 10);
    m->mtu_tendon[i] = STANCE_TENDON_RIGID;
    m->mtu_param[i][STANCE_MP_THELEN_KSHAPE_ACTIVE] = 0.5;
    m->mtu_param[i][STANCE_MP_THELEN_ACTIVATION_TIME_CONSTANT] = 0.02;
    add_point(m, STANCE_PATH_FIXED, 1, -0.1195, 0.0612, 0.07);
    add_point(m, STANCE_PATH_FIXED, 0, 0.5, 0, 0);
    add_point(m, STANCE_PATH_FIXED, 2, -0.0457, -0.0248, 0.0392);
    return m;
}

/* ------------------------------------------------------------------ comparison */

static int same_d(double a, double b) { return (isnan(a) && isnan(b)) || a == b; }

static void cmp_d(const char *what, const double *x, const double *y, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (!same_d(x[i], y[i])) {
            CHECK_MSG(0, "%s[%d]: %.17g vs %.17g", what, i, x[i], y[i]);
            return;
        }
    check_npass++;
}

static void cmp_i(const char *what, const int *x, const int *y, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (x[i] != y[i]) {
            CHECK_MSG(0, "%s[%d]: %d vs %d", what, i, x[i], y[i]);
            return;
        }
    check_npass++;
}

static void cmp_s(const char *what, const char (*x)[STANCE_NAME_MAX],
                  const char (*y)[STANCE_NAME_MAX], int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (strcmp(x[i], y[i]) != 0) {
            CHECK_MSG(0, "%s[%d]: \"%s\" vs \"%s\"", what, i, x[i], y[i]);
            return;
        }
    check_npass++;
}

#define CD(f, n) cmp_d(#f, &(a->f)[0], &(b->f)[0], (n))
#define CD2(f, n, w) cmp_d(#f, &(a->f)[0][0], &(b->f)[0][0], (n) * (w))
#define CD3(f, n, w) cmp_d(#f, &(a->f)[0][0][0], &(b->f)[0][0][0], (n) * (w))
#define CI(f, n) cmp_i(#f, &(a->f)[0], &(b->f)[0], (n))
#define CI2(f, n, w) cmp_i(#f, &(a->f)[0][0], &(b->f)[0][0], (n) * (w))
#define CS(f, n) cmp_s(#f, (const char (*)[STANCE_NAME_MAX])(a->f), \
                       (const char (*)[STANCE_NAME_MAX])(b->f), (n))

static void compare_models(const stance_model *a, const stance_model *b)
{
    CHECK(strcmp(a->name, b->name) == 0);
    CD(gravity, 3);
    CHECK(a->nbody == b->nbody);
    CHECK(a->ncoord == b->ncoord);
    CHECK(a->nq == b->nq);
    CHECK(a->nfunc == b->nfunc);
    CHECK(a->nknot == b->nknot);
    CHECK(a->nmtu == b->nmtu);
    CHECK(a->npath == b->npath);
    if (a->nbody != b->nbody || a->ncoord != b->ncoord || a->nfunc != b->nfunc
        || a->nknot != b->nknot || a->nmtu != b->nmtu || a->npath != b->npath || a->nq != b->nq)
        return;
    CS(body_name, a->nbody);
    CI(body_parent, a->nbody);
    CD(body_mass, a->nbody);
    CD2(body_com, a->nbody, 3);
    CD2(body_inertia, a->nbody, 6);
    CS(jnt_name + 1, a->nbody - 1);
    CD2(jnt_parent_pos + 1, a->nbody - 1, 3);
    CD2(jnt_parent_ori + 1, a->nbody - 1, 3);
    CD2(jnt_parent_rot, a->nbody, 9);
    CD2(jnt_child_pos + 1, a->nbody - 1, 3);
    CD2(jnt_child_ori + 1, a->nbody - 1, 3);
    CD2(jnt_child_rot, a->nbody, 9);
    CD3(jnt_axis + 1, a->nbody - 1, 18);
    CI2(jnt_axis_coord + 1, a->nbody - 1, 6);
    CI2(jnt_axis_func + 1, a->nbody - 1, 6);
    CI(jnt_dofadr, a->nbody);
    CI(jnt_ndof, a->nbody);
    CS(coord_name, a->ncoord);
    CI(coord_joint, a->ncoord);
    CI(coord_type, a->ncoord);
    CD(coord_default, a->ncoord);
    CD(coord_default_speed, a->ncoord);
    CD2(coord_range, a->ncoord, 2);
    CI(coord_locked, a->ncoord);
    CD(coord_lock_value, a->ncoord);
    CI(coord_dof, a->ncoord);
    CI(dof_coord, a->nq);
    CS(func_name, a->nfunc);
    CI(func_type, a->nfunc);
    CD(func_a, a->nfunc);
    CD(func_b, a->nfunc);
    CI(func_base, a->nfunc);
    CI(func_knotadr, a->nfunc);
    CI(func_nknot, a->nfunc);
    CD(knot_x, a->nknot);
    CD(knot_y, a->nknot);
    CD(knot_b, a->nknot);
    CD(knot_c, a->nknot);
    CD(knot_d, a->nknot);
    CS(mtu_name, a->nmtu);
    CI(mtu_type, a->nmtu);
    CI(mtu_tendon, a->nmtu);
    CD(mtu_fmax, a->nmtu);
    CD(mtu_lopt, a->nmtu);
    CD(mtu_lts, a->nmtu);
    CD(mtu_penn, a->nmtu);
    CD(mtu_vmax, a->nmtu);
    CD2(mtu_param, a->nmtu, STANCE_MP_COUNT);
    CI(mtu_pathadr, a->nmtu);
    CI(mtu_npath, a->nmtu);
    CI(path_type, a->npath);
    CI(path_body, a->npath);
    CD2(path_pos, a->npath, 3);
    CI(path_coord, a->npath);
    CD2(path_range, a->npath, 2);
    CI2(path_mcoord, a->npath, 3);
    CI2(path_mfunc, a->npath, 3);
}

static void check_same_files(const char *d1, const char *d2)
{
    int i;
    for (i = 0; i < 5; i++) {
        size_t n1 = 0, n2 = 0;
        char *s1 = slurp(d1, model_files[i], &n1), *s2 = slurp(d2, model_files[i], &n2);
        CHECK_MSG(s1 && s2 && n1 == n2 && memcmp(s1, s2, n1) == 0,
                  "%s differs between %s and %s", model_files[i], d1, d2);
        free(s1);
        free(s2);
    }
}

/* ------------------------------------------------------------------ rotations */

static void matmul3(const double A[9], const double B[9], double C[9])
{
    int i, j, k;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            double s = 0;
            for (k = 0; k < 3; k++) s += A[3 * i + k] * B[3 * k + j];
            C[3 * i + j] = s;
        }
}

static void test_rotations(void)
{
    double R[9], A[9], B[9], C[9], T[9], P[9];
    double a1[3] = { PI / 2, 0, 0 }, a2[3] = { 0, PI / 2, 0 }, a3[3] = { 0, 0, PI / 2 };
    double a4[3] = { PI / 2, PI / 2, 0 }, a5[3] = { 0.3, -0.7, 1.1 };
    int i, j;

    /* 90 deg about X maps Y to Z and Z to -Y (columns = images of the local axes) */
    stance_rot_xyz(a1, R);
    CHECK_NEAR(R[1], 0, 1e-15); CHECK_NEAR(R[4], 0, 1e-15); CHECK_NEAR(R[7], 1, 1e-15);
    CHECK_NEAR(R[2], 0, 1e-15); CHECK_NEAR(R[5], -1, 1e-15); CHECK_NEAR(R[8], 0, 1e-15);
    /* 90 deg about Y maps Z to X */
    stance_rot_xyz(a2, R);
    CHECK_NEAR(R[2], 1, 1e-15); CHECK_NEAR(R[5], 0, 1e-15); CHECK_NEAR(R[8], 0, 1e-15);
    /* 90 deg about Z maps X to Y */
    stance_rot_xyz(a3, R);
    CHECK_NEAR(R[0], 0, 1e-15); CHECK_NEAR(R[3], 1, 1e-15); CHECK_NEAR(R[6], 0, 1e-15);
    /* body-fixed X then Y: Ry(90) sends X to -Z, Rx(90) sends -Z to Y; Y stays, then goes to Z */
    stance_rot_xyz(a4, R);
    CHECK_NEAR(R[0], 0, 1e-15); CHECK_NEAR(R[3], 1, 1e-15); CHECK_NEAR(R[6], 0, 1e-15);
    CHECK_NEAR(R[1], 0, 1e-15); CHECK_NEAR(R[4], 0, 1e-15); CHECK_NEAR(R[7], 1, 1e-15);
    /* generic angles: product of the three elementary rotations */
    stance_rot_xyz(a5, R);
    memset(A, 0, sizeof A); memset(B, 0, sizeof B); memset(C, 0, sizeof C);
    A[0] = 1; A[4] = cos(a5[0]); A[5] = -sin(a5[0]); A[7] = sin(a5[0]); A[8] = cos(a5[0]);
    B[4] = 1; B[0] = cos(a5[1]); B[2] = sin(a5[1]); B[6] = -sin(a5[1]); B[8] = cos(a5[1]);
    C[8] = 1; C[0] = cos(a5[2]); C[1] = -sin(a5[2]); C[3] = sin(a5[2]); C[4] = cos(a5[2]);
    matmul3(A, B, T);
    matmul3(T, C, P);
    for (i = 0; i < 9; i++) CHECK_NEAR(R[i], P[i], 1e-15);
    /* orthonormal */
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            CHECK_NEAR(R[i] * R[j] + R[3 + i] * R[3 + j] + R[6 + i] * R[6 + j], i == j, 1e-15);
}

/* ------------------------------------------------------------------ round trip */

static void test_round_trip(const char *root)
{
    char d1[512], d2[512], err[STANCE_ERR_MAX];
    stance_model *m = build_model(), *l = NULL, *l2 = NULL, *bad;
    char *s;
    int i, rc;
    double inv = 1.0 / sqrt(2.0);
    snprintf(d1, sizeof d1, "%s/a", root);
    snprintf(d2, sizeof d2, "%s/b", root);
    CHECK(m != NULL);
    if (!m) return;
    rc = stance_model_finalize(m, err, sizeof err);
    CHECK_MSG(rc == 0, "finalize: %s", err);

    /* derived fields */
    CHECK(m->nq == 7);
    CHECK(m->coord_dof[6] == 6 && m->coord_dof[7] == -1);
    CHECK(m->dof_coord[6] == 6);
    CHECK(m->jnt_dofadr[1] == 0 && m->jnt_ndof[1] == 6);
    CHECK(m->jnt_dofadr[2] == 6 && m->jnt_ndof[2] == 1);
    CHECK(m->jnt_dofadr[3] == 7 && m->jnt_ndof[3] == 0);
    CHECK(m->jnt_axis[2][0][2] == 1.0);
    CHECK_NEAR(m->jnt_axis[2][1][0], inv, 1e-16);
    CHECK_NEAR(m->jnt_axis[2][1][1], inv, 1e-16);
    {
        double R[9];
        stance_rot_xyz(m->jnt_parent_ori[2], R);
        for (i = 0; i < 9; i++) CHECK(R[i] == m->jnt_parent_rot[2][i]);
        CHECK(m->jnt_child_rot[2][0] == 1.0 && m->jnt_child_rot[2][4] == 1.0);
    }
    /* the splines were fitted: they pass through their knots */
    for (i = 0; i < m->func_nknot[0]; i++) {
        int k = m->func_knotadr[0] + i;
        CHECK_NEAR(stance_fn_eval(m, 0, m->knot_x[k], NULL, NULL), m->knot_y[k], 1e-15);
    }
    for (i = 0; i < m->func_nknot[1]; i++) {
        int k = m->func_knotadr[1] + i;
        CHECK_NEAR(stance_fn_eval(m, 1, m->knot_x[k], NULL, NULL), m->knot_y[k], 1e-15);
    }
    /* lookups */
    CHECK(stance_body_index(m, "ground") == 0);
    CHECK(stance_body_index(m, "thigh") == 2);
    CHECK(stance_body_index(m, "femur") == -1);
    CHECK(stance_coord_index(m, "knee_lock") == 7);
    CHECK(stance_coord_index(m, "nope") == -1);
    CHECK(stance_func_index(m, "knee_ty_s") == 2);
    CHECK(stance_func_index(m, "") == -1);
    CHECK(stance_mtu_index(m, "glut_max") == 1);
    CHECK(stance_mtu_index(m, "soleus") == -1);
    CHECK(strcmp(stance_mtu_param_name[0], "fiber_damping") == 0);
    CHECK(strcmp(stance_mtu_param_name[STANCE_MP_FPE_CURVINESS], "fpe_curviness") == 0);
    CHECK(strcmp(stance_mtu_param_name[STANCE_MP_COUNT - 1],
                 "thelen_deactivation_time_constant") == 0);

    rc = stance_model_write(m, d1, "test_model_io build_model()", err, sizeof err);
    CHECK_MSG(rc == 0, "write: %s", err);
    CHECK(dir_entries(d1) == 6);   /* the five files and tendons.txt, no temporaries left */
    l = stance_model_load(d1, err, sizeof err);
    CHECK_MSG(l != NULL, "load: %s", err);
    if (l) {
        compare_models(m, l);
        rc = stance_model_write(l, d2, "test_model_io build_model()", err, sizeof err);
        CHECK_MSG(rc == 0, "write 2: %s", err);
        check_same_files(d1, d2);
        /* overwrite an existing folder */
        rc = stance_model_write(l, d1, "test_model_io build_model()", err, sizeof err);
        CHECK_MSG(rc == 0, "overwrite: %s", err);
        check_same_files(d1, d2);
        l2 = stance_model_load(d2, err, sizeof err);
        CHECK_MSG(l2 != NULL, "load 2: %s", err);
        if (l2) compare_models(l, l2);
    }

    /* text details: header lines, shortest round-trip numbers, inline functions */
    s = slurp(d1, "bodies.txt", NULL);
    {
        const char *hd = "# source: test_model_io build_model()\n# format: ";
        CHECK(s && strncmp(s, hd, strlen(hd)) == 0);
    }
    CHECK(s && strstr(s, "body pelvis 11.777 -0.0707 0 0 0.1028 0.0871 0.0579 0 0 0\n") != NULL);
    free(s);
    s = slurp(d1, "joints.txt", NULL);
    CHECK(s && strstr(s, "axis rotation3 0 1 0 - constant 0\n") != NULL);
    CHECK(s && strstr(s, "axis translation3 0 0 1 - constant 0.05\n") != NULL);
    CHECK(s && strstr(s, "axis rotation2 0.70710678118654") != NULL);
    CHECK(s && strstr(s, "knee_lock linear -1 0.25\n") != NULL);
    CHECK(s && strstr(s, "axis translation2 0 1 0 knee_angle function knee_ty_s\n") != NULL);
    CHECK(s && strstr(s, "axis rotation1 1 0 0 - function c_named\n") != NULL);
    CHECK(s && strstr(s, "coordinate knee_lock rotational 0 0 -1 1 locked 0.1\n") != NULL);
    CHECK(s && strstr(s, "coordinate pelvis_tx translational 0 1.2 -5 5 free\n") != NULL);
    free(s);
    s = slurp(d1, "functions.txt", NULL);
    CHECK(s && strstr(s, "function knee_ty_s multiplier 0.96 knee_ty\n") != NULL);
    CHECK(s && strstr(s, "function knee_tx simm_spline\nknot -2.0944 -0.0032\n") != NULL);
    free(s);
    s = slurp(d1, "muscles.txt", NULL);
    CHECK(s && strstr(s, "muscle rect_fem millard2012\nmax_isometric_force 1169\n"
                         "optimal_fiber_length 0.114\ntendon_slack_length 0.31\n"
                         "pennation_angle_at_optimal 0.0872665\nmax_contraction_velocity 10\n"
                         "param fiber_damping 0.01\nparam minimum_value 0.1\n"
                         "param tendon_strain_at_one_norm_force 0.049\n"
                         "point pelvis -0.0295 -0.0311 0.0968\n"
                         "conditional_point thigh 0.0334 -0.403 0.0019 knee_angle -2.61799 -1.45997\n"
                         "moving_point thigh knee_angle mp_x knee_angle knee_ty knee_lock mp_x\n")
                != NULL);
    CHECK(s && strstr(s, "point ground 0.5 0 0\n") != NULL);
    free(s);
    /* tendons.txt: every muscle, written because glut_max's tendon is rigid */
    s = slurp(d1, "tendons.txt", NULL);
    CHECK(s && strstr(s, "# format: params/README.md (stance model folder, tendons.txt)\n"
                         "tendon rect_fem compliant\ntendon glut_max rigid\n") != NULL);
    free(s);

    /* writer errors: an anonymous spline on an axis; a folder whose parent is missing */
    bad = malloc(sizeof *bad);
    if (bad) {
        char d3[512];
        memcpy(bad, m, sizeof *bad);
        bad->func_type[13] = STANCE_FN_SIMM_SPLINE;   /* the inline constant of hip */
        bad->func_knotadr[13] = 0;
        bad->func_nknot[13] = 2;
        snprintf(d3, sizeof d3, "%s/c", root);
        err[0] = '\0';
        CHECK(stance_model_write(bad, d3, "x", err, sizeof err) == -1);
        CHECK_MSG(strstr(err, "anonymous") != NULL, "%s", err);
        CHECK(dir_entries(d3) == 0);   /* temporaries removed */
        rm_model_dir(d3);
        snprintf(d3, sizeof d3, "%s/missing/deeper", root);
        err[0] = '\0';
        CHECK(stance_model_write(m, d3, "x", err, sizeof err) == -1);
        CHECK_MSG(strstr(err, "cannot create directory") != NULL, "%s", err);
        free(bad);
    }

    /* written again with every tendon compliant: the older tendons.txt goes */
    if (l) {
        l->mtu_tendon[1] = STANCE_TENDON_COMPLIANT;
        rc = stance_model_write(l, d1, "test_model_io build_model()", err, sizeof err);
        CHECK_MSG(rc == 0, "all compliant: %s", err);
        CHECK(dir_entries(d1) == 5);
    }

    stance_model_free(l2);
    stance_model_free(l);
    stance_model_free(m);
    rm_model_dir(d1);
    rm_model_dir(d2);
}

/* finalize on models built in memory (the importer's path) */
static void test_finalize_checks(void)
{
    struct { const char *word; int which; } cases[] = {
        { "parent", 0 }, { "grouped", 1 }, { "path points", 2 }, { "earlier", 3 },
        { "mass", 4 }, { "zero", 5 }, { "range", 6 }, { "positive definite", 7 },
        { "conditional path point", 8 }, { "coordinate of this joint", 9 },
        { "must be constant", 10 }, { "duplicate", 11 }, { "bad character", 12 },
        { "increasing", 13 }, { "unknown tendon kind 2", 14 }
    };
    char err[STANCE_ERR_MAX];
    int i;
    for (i = 0; i < (int)(sizeof cases / sizeof cases[0]); i++) {
        stance_model *m = build_model();
        if (!m) continue;
        switch (cases[i].which) {
        case 0: m->body_parent[2] = 2; break;
        case 1: m->coord_joint[0] = 2; break;
        case 2: m->mtu_pathadr[1] += 1; break;
        case 3: m->func_base[2] = 3; break;
        case 4: m->body_mass[3] = 0; break;
        case 5: m->jnt_axis[2][3][0] = 0; break;
        case 6: m->coord_range[6][0] = 1; break;
        case 7: m->body_inertia[2][3] = 1.0; break;
        case 8: m->path_coord[1] = -1; break;
        case 9: m->jnt_axis_coord[2][0] = 0; break;
        case 10: m->jnt_axis_func[2][2] = 0; break;
        case 11: strcpy(m->body_name[3], "thigh"); break;
        case 12: strcpy(m->coord_name[1], "pelvis list"); break;
        case 13: m->knot_x[3] = m->knot_x[2]; break;
        case 14: m->mtu_tendon[1] = 2; break;
        }
        err[0] = '\0';
        CHECK_MSG(stance_model_finalize(m, err, sizeof err) == -1, "case %d", cases[i].which);
        CHECK_MSG(strstr(err, cases[i].word) != NULL, "case %d: want \"%s\" in: %s",
                  cases[i].which, cases[i].word, err);
        stance_model_free(m);
    }
}

/* stance_inertia_physical against principal moments known by construction: I = R D R^T
 * for a rotation R (Rodrigues, random axis and angle) and D = diag(d) with random d; the
 * answer is whether d obeys the triangle inequality (cases within 1e-6 of the trace of
 * the boundary left out), including DeMers 2017's toes (d0 + d1 < d2) */
static void test_inertia_physical(void)
{
    unsigned long s = 12345;
    int t, agree = 1, n = 0, nbad = 0;
    static const double toes[6] = { 9.81682521716739e-005, 0.000196336504343348, 0.000981682521716739, 0, 0, 0 };
    CHECK(stance_inertia_physical(toes) == 0);
    for (t = 0; t < 2000; t++) {
        double u[7], ax[3], an, c, sn, nr, R[3][3], d[3], I[6], full[3][3], margin, tr;
        int i, j, k, want;
        for (i = 0; i < 7; i++) {
            s = s * 6364136223846793005UL + 1442695040888963407UL;
            u[i] = (double)((s >> 11) & 0xFFFFFFFFUL) / 4294967296.0;
        }
        ax[0] = u[0] - 0.5; ax[1] = u[1] - 0.5; ax[2] = u[2] - 0.5;
        nr = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
        if (nr < 1e-3) continue;
        for (i = 0; i < 3; i++) ax[i] /= nr;
        an = 6.0 * u[3];
        c = cos(an); sn = sin(an);
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++) R[i][j] = (1 - c) * ax[i] * ax[j] + (i == j ? c : 0);
        R[0][1] -= sn * ax[2]; R[1][0] += sn * ax[2];
        R[0][2] += sn * ax[1]; R[2][0] -= sn * ax[1];
        R[1][2] -= sn * ax[0]; R[2][1] += sn * ax[0];
        d[0] = 0.01 + u[4]; d[1] = 0.01 + u[5]; d[2] = 0.01 + 2.0 * u[6];
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++) {
                full[i][j] = 0;
                for (k = 0; k < 3; k++) full[i][j] += R[i][k] * d[k] * R[j][k];
            }
        I[0] = full[0][0]; I[1] = full[1][1]; I[2] = full[2][2];
        I[3] = full[0][1]; I[4] = full[0][2]; I[5] = full[1][2];
        tr = d[0] + d[1] + d[2];
        margin = d[0] + d[1] - d[2];
        if (d[0] + d[2] - d[1] < margin) margin = d[0] + d[2] - d[1];
        if (d[1] + d[2] - d[0] < margin) margin = d[1] + d[2] - d[0];
        if (fabs(margin) < 1e-6 * tr) continue;
        want = margin > 0;
        if (stance_inertia_physical(I) != want) agree = 0;
        n++;
        nbad += !want;
    }
    CHECK_MSG(agree && n > 1500 && nbad > 200 && n - nbad > 200, "%d cases, %d unphysical", n, nbad);
}

/* ------------------------------------------------------------------ broken files */

static const char base_model[] =
    "# source: test\n"
    "name tiny\n"
    "gravity 0 -9.81 0\n";

static const char base_bodies[] =
    "# source: test\n"
    "body pelvis 10 0 0 0 0.1 0.1 0.1 0 0 0\n"
    "body thigh 5 0 -0.2 0 0.05 0.01 0.05 0 0 0\n";

static const char base_functions[] =
    "# source: test\n"
    "function ktx simm_spline\n"
    "knot 0 0\n"
    "knot 1 0.01\n"
    "knot 2 0.015\n"
    "function kty linear 0.5 0\n";

static const char base_joints[] =
    "# source: test\n"                                      /* 1 */
    "joint gp ground pelvis\n"                              /* 2 */
    "parent_frame 0 0 0 0 0 0\n"                            /* 3 */
    "child_frame 0 0 0 0 0 0\n"                             /* 4 */
    "coordinate tilt rotational 0 0 -1.57 1.57 free\n"      /* 5 */
    "axis rotation1 0 0 1 tilt linear 1 0\n"                /* 6 */
    "axis rotation2 1 0 0 - constant 0\n"                   /* 7 */
    "axis rotation3 0 1 0 - constant 0\n"                   /* 8 */
    "axis translation1 1 0 0 - constant 0\n"                /* 9 */
    "axis translation2 0 1 0 - constant 0\n"                /* 10 */
    "axis translation3 0 0 1 - constant 0\n"                /* 11 */
    "joint hip pelvis thigh  # the hip\n"                   /* 12 */
    "parent_frame 0 -0.1 0.08 0 0 0\n"                      /* 13 */
    "child_frame 0 0 0 0 0 0\n"                             /* 14 */
    "coordinate flex rotational 0 0 -2 2 free\n"            /* 15 */
    "coordinate lk rotational 0 0 -1 1 locked 0.1\n"        /* 16 */
    "axis rotation1 0 0 1 flex linear 1 0\n"                /* 17 */
    "\taxis rotation2 1 0 0 lk linear 1 0\n"                /* 18 */
    "axis rotation3 0 1 0 - constant 0\n"                   /* 19 */
    "axis translation1 1 0 0 flex function ktx\n"           /* 20 */
    "axis translation2 0 1 0 flex function kty\n"           /* 21 */
    "axis translation3 0 0 1 - constant 0\n";               /* 22 */

static const char base_muscles[] =
    "# source: test\n"                                      /* 1 */
    "muscle m1 millard2012\n"                               /* 2 */
    "max_isometric_force 1000\n"                            /* 3 */
    "optimal_fiber_length 0.1\n"                            /* 4 */
    "tendon_slack_length 0.2\n"                             /* 5 */
    "pennation_angle_at_optimal 0.1\n"                      /* 6 */
    "max_contraction_velocity 10\n"                         /* 7 */
    "param fiber_damping 0.01\n"                            /* 8 */
    "point pelvis 0 0 0\n"                                  /* 9 */
    "conditional_point thigh 0 -0.1 0 flex -1 1\n"          /* 10 */
    "moving_point thigh flex ktx flex kty flex ktx\n"       /* 11 */
    "point thigh 0 -0.3 0\n";                               /* 12 */

/* base with lines [line, line + nrep) replaced by text (NULL: deleted; nrep 0: inserted) */
static char *mutate(const char *base, int line, int nrep, const char *text)
{
    size_t cap = strlen(base) + (text ? strlen(text) : 0) + 2;
    char *out = malloc(cap), *o = out;
    const char *s = base;
    int ln = 1;
    if (!out) return NULL;
    while (*s || ln == line) {
        const char *e = strchr(s, '\n');
        size_t n = e ? (size_t)(e - s) + 1 : strlen(s);
        if (ln == line && text) {
            size_t t = strlen(text);
            memcpy(o, text, t);
            o += t;
            *o++ = '\n';
        }
        if (ln < line || ln >= line + nrep) {
            memcpy(o, s, n);
            o += n;
        }
        if (!*s) break;
        s += n;
        ln++;
    }
    *o = '\0';
    return out;
}

typedef struct {
    int file;            /* index in model_files */
    int line, nrep;
    const char *text;
    int expect_line;     /* 0: the load must succeed */
    const char *word;
} broken_case;

enum { FM, FB, FF, FJ, FU };

static const broken_case cases[] = {
    /* model.txt */
    { FM, 2, 1, "nmae tiny", 2, "unknown keyword" },
    { FM, 3, 1, "gravity 0 -9.81", 3, "gravity: expected 3 fields (gravity GX GY GZ), got 2" },
    { FM, 3, 1, "gravity 0 nan 0", 3, "finite" },
    { FM, 3, 1, "gravity 0 inf 0", 3, "finite" },
    { FM, 3, 1, "gravity 0 -Infinity 0", 3, "finite" },
    { FM, 3, 1, "gravity 0 1e999 0", 3, "not a finite number" },
    { FM, 3, 1, "gravity 0 -9.81x 0", 3, "number" },
    { FM, 3, 1, "gravity 0 0x10 0", 3, "number" },
    { FM, 2, 1, NULL, 2, "missing the `name" },
    { FM, 3, 0, "name tiny2", 3, "duplicate" },
    { FM, 1, 99, NULL, 1, "missing" },                       /* empty file */
    { FM, 2, 1, "name tiny\r", 0, NULL },                    /* CRLF is fine */
    { FM, 3, 1, "gravity 0 -9.81 0 # comment", 0, NULL },
    { FM, 3, 1, "gravity 0 1e-999 0", 0, NULL },             /* underflow is finite */
    /* bodies.txt */
    { FB, 2, 1, "body pelvis 10 0 0", 2, "body: expected 11 fields (body NAME MASS" },
    { FB, 2, 1, "body pelvis ten 0 0 0 0.1 0.1 0.1 0 0 0", 2, "MASS: expected a decimal number" },
    { FB, 2, 1, "body pelvis 10 0 0 0 0.1 NaN 0.1 0 0 0", 2, "finite" },
    { FB, 2, 1, "body abcdefghijabcdefghijabcdefghijabcdefghijabcdefgh 10 0 0 0 0.1 0.1 0.1 0 0 0",
      2, "too long" },
    { FB, 2, 1, "body pel/vis 10 0 0 0 0.1 0.1 0.1 0 0 0", 2, "bad character" },
    { FB, 3, 1, "body pelvis 5 0 -0.2 0 0.05 0.01 0.05 0 0 0", 3, "duplicate" },
    { FB, 2, 1, "body pelvis 0 0 0 0 0.1 0.1 0.1 0 0 0", 2, "MASS must be > 0" },
    { FB, 2, 1, "body pelvis 10 0 0 0 0.1 -0.1 0.1 0 0 0", 2, "positive definite" },
    { FB, 2, 1, "body pelvis 10 0 0 0 0.1 0.1 0.3 0 0 0", 0, NULL },   /* Ixx + Iyy < Izz: OpenSim keeps it too */
    { FB, 2, 1, "body ground 10 0 0 0 0.1 0.1 0.1 0 0 0", 2, "implicit" },
    { FB, 2, 1, "bdy pelvis 10 0 0 0 0.1 0.1 0.1 0 0 0", 2, "unknown keyword" },
    { FB, 1, 99, NULL, 1, "at least one" },                  /* empty file */
    /* functions.txt */
    { FF, 2, 0, "knot 0 0", 2, "no knotted function open" },
    { FF, 7, 0, "knot 3 3", 7, "no knotted function open" },
    { FF, 4, 1, "knot 0 0.01", 4, "strictly increasing" },
    { FF, 4, 2, NULL, 2, "at least 2 knots" },
    { FF, 6, 1, "function ktx linear 0.5 0", 6, "duplicate" },
    { FF, 7, 0, "function km multiplier 2 kzz", 7, "unknown function" },
    { FF, 6, 1, "function kty cubic 0.5 0", 6, "unknown TYPE" },
    { FF, 6, 1, "function kty linear 0.5", 6, "expected 4 fields (function NAME linear A B)" },
    { FF, 5, 1, "knot 2 inf", 5, "finite" },
    { FF, 1, 99, NULL, 0, NULL },   /* empty functions.txt: fine for a model not using them? no */
    /* joints.txt */
    { FJ, 20, 1, "axis translation1 1 0 0 flex", 20,
      "axis: expected 7 or 8 fields (axis NAME AX AY AZ COORD FUNCTION...), got 5" },
    { FJ, 12, 1, "joint hip pelvis femur", 12, "unknown body" },
    { FJ, 12, 1, "joint hip pelvs thigh", 12, "unknown body" },
    { FJ, 17, 1, "axis rotation1 0 0 1 flx linear 1 0", 17, "unknown coordinate" },
    { FJ, 20, 1, "axis translation1 1 0 0 flex function ktz", 20, "unknown function" },
    { FJ, 11, 1, NULL, 2, "missing axis translation3" },
    { FJ, 11, 1, "axis translation2 0 1 0 - constant 0", 11, "duplicate axis" },
    { FJ, 19, 1, "axis rotation3 0 1 0 - linear 1 0", 19, "constant" },
    { FJ, 19, 1, "axis rotation3 0 1 0 - function ktx", 19, "constant" },
    { FJ, 12, 11, NULL, 11, "body thigh has no joint" },
    { FJ, 2, 1, "joint gp thigh pelvis", 2, "not defined earlier" },
    { FJ, 12, 1, "joint hip thigh thigh", 12, "not defined earlier" },
    { FJ, 2, 1, "joint gp ground thigh", 2, "expected the joint of body pelvis" },
    { FJ, 5, 1, "coordinate tilt rotational 0 0 1.57 -1.57 free", 5, "MIN" },
    { FJ, 6, 1, "axis rotation1 0 0 0 tilt linear 1 0", 6, "zero" },
    { FJ, 17, 1, "axis rotation1 0 0 1 tilt linear 1 0", 17, "belongs to joint gp" },
    { FJ, 16, 1, "coordinate flex rotational 0 0 -1 1 locked 0.1", 16, "duplicate" },
    { FJ, 15, 1, "coordinate flex rotational 0 0 -2 2 free 0.3", 15, "only for locked" },
    { FJ, 11, 1, "axis translation4 0 0 1 - constant 0", 11, "unknown axis NAME" },
    { FJ, 2, 1, NULL, 2, "no open joint" },
    { FJ, 13, 1, NULL, 12, "missing the parent_frame" },
    { FJ, 14, 0, "child_frame 0 0 0 0 0 0", 15, "duplicate" },
    { FJ, 12, 1, "joint gp pelvis thigh", 12, "duplicate" },
    { FJ, 5, 1, "coordinate tilt rotational 0 0 -1.57 1.57", 5, "expected 7 to 9 fields" },
    { FJ, 5, 1, "coordinate tilt angular 0 0 -1.57 1.57 free", 5, "rotational or translational" },
    { FJ, 5, 1, "coordinate tilt rotational 0 0 -1.57 1.57 stuck", 5, "free, locked or coupled" },
    { FJ, 23, 0, "joint extra thigh pelvis", 23, "more joints than bodies" },
    { FJ, 19, 1, "axis rotation3 0 1 0 - constant 0 1", 19, "expected 7 fields" },
    { FJ, 19, 1, "axis rotation3 0 1 0 - spline 0", 19, "unknown FUNCTION" },
    { FJ, 3, 1, "parent_frame 0 0 0 0 0", 3, "parent_frame: expected 6 fields (parent_frame X Y Z OX OY OZ), got 5" },
    { FJ, 2, 1, "joint gp ground pelvis extra", 2, "expected 3 fields" },
    { FJ, 6, 1, "axis rotation1 0 0 1 tilt linear 1 1e999", 6, "finite" },
    { FJ, 19, 1, "axis rotation3 0 1 0 - constant 0.1", 0, NULL },
    { FJ, 19, 1, "axis rotation3 0 1 0 flex constant 0", 0, NULL },
    /* muscles.txt */
    { FU, 5, 1, NULL, 2, "missing the tendon_slack_length" },
    { FU, 5, 1, "optimal_fiber_length 0.1", 5, "duplicate" },
    { FU, 8, 1, "param fibre_damping 0.01", 8, "unknown param" },
    { FU, 10, 3, NULL, 2, "at least 2 path points" },
    { FU, 9, 1, "point femur 0 0 0", 9, "unknown body" },
    { FU, 10, 1, "conditional_point thigh 0 -0.1 0 flx -1 1", 10, "unknown coordinate" },
    { FU, 11, 1, "moving_point thigh flex ktx flex kzz flex ktx", 11, "unknown function" },
    { FU, 2, 1, NULL, 2, "no open muscle" },
    { FU, 2, 1, "muscle m1 hill", 2, "millard2012 or thelen2003" },
    { FU, 6, 1, "pennation_angle_at_optimal 1.6", 6, "pi/2" },
    { FU, 9, 0, "param fiber_damping 0.02", 9, "duplicate" },
    { FU, 13, 0, "muscle m1 thelen2003", 13, "duplicate" },
    { FU, 10, 1, "conditional_point thigh 0 -0.1 0 flex 1 -1", 10, "MIN" },
    { FU, 9, 1, "point pelvis 0 0", 9, "point: expected 4 fields (point BODY X Y Z), got 3" },
    { FU, 3, 1, "max_isometric_force -5", 3, "> 0" },
    { FU, 3, 1, "max_isometric_force", 3, "expected 1 field" },
    { FU, 8, 1, "param fiber_damping nan", 8, "finite" },
    { FU, 9, 1, "origin pelvis 0 0 0", 9, "unknown keyword" },
    { FU, 1, 99, NULL, 0, NULL },                            /* empty: no muscles */
    { FU, 8, 1, "param thelen_deactivation_time_constant 0.06", 0, NULL },
};

static void write_base(const char *dir, int skip)
{
    const char *base[5] = { base_model, base_bodies, base_functions, base_joints, base_muscles };
    int i;
    for (i = 0; i < 5; i++)
        if (i != skip) CHECK(put_file(dir, model_files[i], base[i]) == 0);
}

static void expect_error(const char *dir, const char *file, int line, const char *word,
                         const char *label)
{
    char err[STANCE_ERR_MAX], want[256];
    stance_model *m;
    err[0] = '\0';
    m = stance_model_load(dir, err, sizeof err);
    CHECK_MSG(m == NULL, "%s: loaded, expected an error", label);
    stance_model_free(m);
    if (line > 0) snprintf(want, sizeof want, "%s/%s:%d: ", dir, file, line);
    else snprintf(want, sizeof want, "%s/%s", dir, file);
    CHECK_MSG(strstr(err, want) == err, "%s: want prefix \"%s\" in: %s", label, want, err);
    CHECK_MSG(strstr(err, word) != NULL, "%s: want \"%s\" in: %s", label, word, err);
}

static void test_broken_files(const char *root)
{
    const char *base[5] = { base_model, base_bodies, base_functions, base_joints, base_muscles };
    char dir[512], err[STANCE_ERR_MAX], label[64];
    stance_model *m;
    int i, n = (int)(sizeof cases / sizeof cases[0]);
    snprintf(dir, sizeof dir, "%s/case", root);
    CHECK(mkdir(dir, 0755) == 0);

    /* the base folder loads */
    write_base(dir, -1);
    m = stance_model_load(dir, err, sizeof err);
    CHECK_MSG(m != NULL, "base: %s", err);
    if (m) {
        CHECK(m->nbody == 3 && m->ncoord == 3 && m->nq == 2 && m->nmtu == 1 && m->npath == 4);
        CHECK(m->nfunc == 2 + 3);   /* ktx, kty, then tilt/flex/lk inline lines */
        CHECK(m->jnt_axis_func[1][1] == -1 && m->jnt_axis_coord[1][1] == -1);
        CHECK(m->coord_locked[2] == 1 && m->coord_lock_value[2] == 0.1);
        CHECK(isnan(m->mtu_param[0][STANCE_MP_DEFAULT_ACTIVATION]));
        CHECK(m->mtu_param[0][STANCE_MP_FIBER_DAMPING] == 0.01);
        CHECK(m->mtu_tendon[0] == STANCE_TENDON_COMPLIANT);   /* no tendons.txt: compliant */
        stance_model_free(m);
    }

    for (i = 0; i < n; i++) {
        const broken_case *c = &cases[i];
        char *text = mutate(base[c->file], c->line, c->nrep, c->text);
        snprintf(label, sizeof label, "case %d (%s:%d)", i, model_files[c->file], c->line);
        write_base(dir, c->file);
        CHECK(text && put_file(dir, model_files[c->file], text) == 0);
        free(text);
        if (c->expect_line == 0) {
            if (c->file == FF && c->nrep == 99) {
                /* functions.txt empty: the joints' references then fail */
                expect_error(dir, "joints.txt", 20, "unknown function", label);
                continue;
            }
            err[0] = '\0';
            m = stance_model_load(dir, err, sizeof err);
            CHECK_MSG(m != NULL, "%s: expected to load: %s", label, err);
            stance_model_free(m);
        } else {
            expect_error(dir, model_files[c->file], c->expect_line, c->word, label);
        }
    }

    /* missing files: required ones are errors, optional ones mean "none" */
    write_base(dir, -1);
    rm_model_dir(dir);
    CHECK(mkdir(dir, 0755) == 0);
    write_base(dir, FJ);
    expect_error(dir, "joints.txt", 0, "cannot open", "no joints.txt");
    write_base(dir, -1);
    {
        char p[600];
        snprintf(p, sizeof p, "%s/model.txt", dir);
        unlink(p);
        expect_error(dir, "model.txt", 0, "cannot open", "no model.txt");
        write_base(dir, -1);
        snprintf(p, sizeof p, "%s/muscles.txt", dir);
        unlink(p);
        m = stance_model_load(dir, err, sizeof err);
        CHECK_MSG(m != NULL, "no muscles.txt: %s", err);
        if (m) CHECK(m->nmtu == 0 && m->npath == 0);
        stance_model_free(m);
        snprintf(p, sizeof p, "%s/functions.txt", dir);
        unlink(p);
        expect_error(dir, "joints.txt", 20, "unknown function", "no functions.txt");
    }
    expect_error(root, "model.txt", 0, "cannot open", "empty folder");

    /* capacity: one body too many, one knot too many */
    {
        size_t cap = 64 * STANCE_MAX_KNOT + 256, len = 0;
        char *t = malloc(cap);
        if (t) {
            write_base(dir, -1);
            len = (size_t)sprintf(t, "# many bodies\n");
            for (i = 0; i < STANCE_MAX_BODY; i++)
                len += (size_t)sprintf(t + len, "body b%d 1 0 0 0 0.1 0.1 0.1 0 0 0\n", i);
            CHECK(put_file(dir, "bodies.txt", t) == 0);
            expect_error(dir, "bodies.txt", STANCE_MAX_BODY + 1, "too many bodies", "bodies cap");
            write_base(dir, -1);
            len = (size_t)sprintf(t, "# many knots\nfunction ktx simm_spline\n");
            for (i = 0; i <= STANCE_MAX_KNOT; i++)
                len += (size_t)sprintf(t + len, "knot %d %d\n", i, i % 7);
            CHECK(put_file(dir, "functions.txt", t) == 0);
            expect_error(dir, "functions.txt", STANCE_MAX_KNOT + 3, "too many knots", "knot cap");
            free(t);
        }
    }
    /* tendons.txt: `tendon MUSCLE compliant|rigid`, each muscle at most once */
    {
        static const struct { const char *text; int line; const char *word; } tc[] = {
            { "# t\ntendon m1 stiff\n", 2, "tendon: KIND must be compliant or rigid, got \"stiff\"" },
            { "# t\ntendon m1\n", 2, "expected 2 fields" },
            { "# t\ntendon m2 rigid\n", 2, "unknown muscle \"m2\"" },
            { "# t\ntendon m1 rigid\ntendon m1 compliant\n", 3, "tendon: duplicate m1 (first on line 2)" },
            { "# t\nrigid m1\n", 2, "unknown keyword \"rigid\" (expected tendon)" },
        };
        for (i = 0; i < (int)(sizeof tc / sizeof tc[0]); i++) {
            write_base(dir, -1);
            CHECK(put_file(dir, "tendons.txt", tc[i].text) == 0);
            snprintf(label, sizeof label, "tendons.txt case %d", i);
            expect_error(dir, "tendons.txt", tc[i].line, tc[i].word, label);
        }
        CHECK(put_file(dir, "tendons.txt", "# t\ntendon m1 rigid\n") == 0);
        m = stance_model_load(dir, err, sizeof err);
        CHECK_MSG(m && m->mtu_tendon[0] == STANCE_TENDON_RIGID, "rigid: %s", m ? "compliant" : err);
        stance_model_free(m);
        CHECK(put_file(dir, "tendons.txt", "# t\ntendon m1 compliant\n") == 0);
        m = stance_model_load(dir, err, sizeof err);
        CHECK_MSG(m && m->mtu_tendon[0] == STANCE_TENDON_COMPLIANT, "compliant: %s", m ? "rigid" : err);
        stance_model_free(m);
        {
            char p[600];
            snprintf(p, sizeof p, "%s/tendons.txt", dir);
            unlink(p);
        }
    }
    /* a 47-byte name is fine */
    write_base(dir, -1);
    {
        char *t = mutate(base_model, 2, 1, "name abcdefghijabcdefghijabcdefghijabcdefghijabcdefg");
        CHECK(t && put_file(dir, "model.txt", t) == 0);
        free(t);
        m = stance_model_load(dir, err, sizeof err);
        CHECK_MSG(m != NULL, "47-byte name: %s", err);
        if (m) CHECK(strlen(m->name) == 47);
        stance_model_free(m);
    }
    rm_model_dir(dir);
}

/* the committed model, if present (tests run from the repository root): it loads, and
 * writing it back gives the same files but for the source line */
static void test_committed_model(const char *root)
{
    const char *src = "params/model/gait2392_70";
    char d[512], err[STANCE_ERR_MAX];
    stance_model *m, *l;
    struct stat st;
    int i;
    if (stat(src, &st) != 0) return;
    m = stance_model_load(src, err, sizeof err);
    CHECK_MSG(m != NULL, "%s: %s", src, err);
    if (!m) return;
    CHECK(m->nmtu == 70);
    snprintf(d, sizeof d, "%s/g", root);
    CHECK_MSG(stance_model_write(m, d, "test", err, sizeof err) == 0, "%s", err);
    l = stance_model_load(d, err, sizeof err);
    CHECK_MSG(l != NULL, "%s: %s", d, err);
    if (l) compare_models(m, l);
    for (i = 0; i < 5; i++) {
        char *a = slurp(src, model_files[i], NULL), *b = slurp(d, model_files[i], NULL);
        const char *a2 = a ? strchr(a, '\n') : NULL, *b2 = b ? strchr(b, '\n') : NULL;
        CHECK_MSG(a2 && b2 && strcmp(a2, b2) == 0, "%s differs after rewrite", model_files[i]);
        free(a);
        free(b);
    }
    stance_model_free(l);
    stance_model_free(m);
    rm_model_dir(d);
}

int main(void)
{
    char root[] = "/tmp/stance_test_model_io.XXXXXX";
    if (!mkdtemp(root)) {
        perror("mkdtemp");
        return 1;
    }
    test_rotations();
    test_round_trip(root);
    test_finalize_checks();
    test_inertia_physical();
    test_broken_files(root);
    test_committed_model(root);
    rmdir(root);
    CHECK(dir_entries(root) == -1);   /* everything removed */
    return check_report("test_model_io");
}
