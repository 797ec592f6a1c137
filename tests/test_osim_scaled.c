/* A model written by OpenSim's Scale tool (gait2392_subject01_scaled.osim: every joint
 * translation wrapped in a MultiplierFunction holding its parent segment's scale
 * factor) imports, and its kinematics are those of the unscaled gait2392 with the same
 * scale factors applied: at random poses each body's position and orientation from
 * stance_kinematics on the scaled model match a forward kinematics written here from
 * the unscaled model's axis functions times the scale factors and the scaled file's
 * joint frames. The same forward kinematics with unit factors and the unscaled frames
 * reproduces the unscaled model (the check of the check). Skipped when ../shared/ref
 * is absent. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "stance/dynamics/dynamics.h"
#include "stance/import/osim.h"
#include "stance/model/function.h"

#define REF_DIR "../shared/ref/opensim-models/"
#define REF_2392 REF_DIR "gait2392_millard2012muscle.osim"
#define REF_SCALED REF_DIR "gait2392_subject01_scaled.osim"

/* the Scale tool's factor of each joint's translations: its parent segment's, as the
 * scaled file's MultiplierFunctions and scale_factors give them */
static const struct { const char *joint; double s; } factors[] = {
    { "hip_r", 1.02457703783319 }, { "hip_l", 1.02457703783319 }, { "back", 1.02457703783319 },
    { "knee_r", 1.14724 }, { "knee_l", 1.14724 }, { "ankle_r", 0.988523 }, { "ankle_l", 0.988523 },
    { "subtalar_r", 1.11397807405311 }, { "subtalar_l", 1.11397807405311 },
    { "mtp_r", 1.02708476828216 }, { "mtp_l", 1.02708476828216 },
};

static double factor_of(const char *joint)
{
    size_t i;
    for (i = 0; i < sizeof factors / sizeof factors[0]; i++)
        if (!strcmp(factors[i].joint, joint)) return factors[i].s;
    return 1.0;   /* ground_pelvis: the pelvis translations are coordinates */
}

/* 3x3 helpers, row-major */
static void mul(const double a[9], const double b[9], double c[9])
{
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) c[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
}

static void mulv(const double a[9], const double v[3], double r[3])
{
    int i;
    for (i = 0; i < 3; i++) r[i] = a[3 * i] * v[0] + a[3 * i + 1] * v[1] + a[3 * i + 2] * v[2];
}

static void transpose(const double a[9], double t[9])
{
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) t[3 * j + i] = a[3 * i + j];
}

/* rotation by angle t about unit axis u (Rodrigues) */
static void rot(const double u0[3], double t, double R[9])
{
    double n = sqrt(u0[0] * u0[0] + u0[1] * u0[1] + u0[2] * u0[2]), u[3], c = cos(t), s = sin(t), k = 1 - c;
    u[0] = u0[0] / n; u[1] = u0[1] / n; u[2] = u0[2] / n;
    R[0] = c + u[0] * u[0] * k;        R[1] = u[0] * u[1] * k - u[2] * s; R[2] = u[0] * u[2] * k + u[1] * s;
    R[3] = u[1] * u[0] * k + u[2] * s; R[4] = c + u[1] * u[1] * k;        R[5] = u[1] * u[2] * k - u[0] * s;
    R[6] = u[2] * u[0] * k - u[1] * s; R[7] = u[2] * u[1] * k + u[0] * s; R[8] = c + u[2] * u[2] * k;
}

/* OpenSim's frame orientation: body-fixed x, then y, then z */
static void xyz(const double o[3], double R[9])
{
    static const double ex[3] = { 1, 0, 0 }, ey[3] = { 0, 1, 0 }, ez[3] = { 0, 0, 1 };
    double A[9], B[9], C[9], AB[9];
    rot(ex, o[0], A);
    rot(ey, o[1], B);
    rot(ez, o[2], C);
    mul(A, B, AB);
    mul(AB, C, R);
}

/* Body poses of model `fm` (frames) with axis functions of model `am` (same joint and
 * axis structure) times each joint's translation factor (unit if !scaled), at the
 * coordinate values q (by coordinate index of fm). */
static void fk(const stance_model *fm, const stance_model *am, int scaled, const double *q,
               double pos[][3], double R[][9])
{
    int b, k;
    pos[0][0] = pos[0][1] = pos[0][2] = 0;
    for (k = 0; k < 9; k++) R[0][k] = (k % 4 == 0);
    for (b = 1; b < fm->nbody; b++) {
        int p = fm->body_parent[b], ab = stance_body_index(am, fm->body_name[b]);
        double s = scaled ? factor_of(fm->jnt_name[b]) : 1.0, Rpf[9], Rc[9], Rct[9], RJ[9], t[3] = { 0, 0, 0 };
        double A[9], B[9], v[3], w[3], nc[3];
        xyz(fm->jnt_parent_ori[b], Rpf);
        xyz(fm->jnt_child_ori[b], Rc);
        transpose(Rc, Rct);
        for (k = 0; k < 9; k++) RJ[k] = (k % 4 == 0);
        for (k = 0; k < 6; k++) {
            int c = am->jnt_axis_coord[ab][k], cf = c >= 0 ? stance_coord_index(fm, am->coord_name[c]) : -1;
            double val = stance_fn_eval(am, am->jnt_axis_func[ab][k], c >= 0 ? q[cf] : 0.0, NULL, NULL);
            if (k < 3) {
                rot(am->jnt_axis[ab][k], val, A);
                mul(RJ, A, B);
                memcpy(RJ, B, sizeof B);
            } else {
                int i;
                for (i = 0; i < 3; i++) t[i] += s * val * am->jnt_axis[ab][k][i];
            }
        }
        /* X_GB = X_GP X_PF X_FM(q) X_MB */
        mul(R[p], Rpf, A);
        mul(A, RJ, B);
        mul(B, Rct, R[b]);
        mulv(Rct, fm->jnt_child_pos[b], nc);
        mulv(RJ, nc, v);
        for (k = 0; k < 3; k++) v[k] = t[k] - v[k];
        mulv(Rpf, v, w);
        for (k = 0; k < 3; k++) w[k] += fm->jnt_parent_pos[b][k];
        mulv(R[p], w, v);
        for (k = 0; k < 3; k++) pos[b][k] = pos[p][k] + v[k];
    }
}

static double lcg(unsigned long *s)
{
    *s = *s * 6364136223846793005UL + 1442695040888963407UL;
    return (double)((*s >> 11) & ((1UL << 53) - 1)) / 9007199254740992.0;
}

/* stance_kinematics of m against fk at the given coordinate values: the largest
 * position and rotation-entry differences */
static void compare(const stance_model *m, const stance_model *am, int scaled, const double *q,
                    double *dpos, double *drot)
{
    static stance_data d;
    double pos[STANCE_MAX_BODY][3], R[STANCE_MAX_BODY][9];
    int c, b, k;
    stance_data_init(m, &d);
    for (c = 0; c < m->ncoord; c++)
        if (m->coord_dof[c] >= 0) d.q[m->coord_dof[c]] = q[c];
    stance_data_invalidate(&d);
    stance_kinematics(m, &d);
    fk(m, am, scaled, q, pos, R);
    *dpos = *drot = 0;
    for (b = 1; b < m->nbody; b++) {
        for (k = 0; k < 3; k++) if (fabs(pos[b][k] - d.xpos[b][k]) > *dpos) *dpos = fabs(pos[b][k] - d.xpos[b][k]);
        for (k = 0; k < 9; k++) if (fabs(R[b][k] - d.xmat[b][k]) > *drot) *drot = fabs(R[b][k] - d.xmat[b][k]);
    }
}

int main(void)
{
    char err[STANCE_ERR_MAX];
    stance_model *u = calloc(1, sizeof *u), *s = calloc(1, sizeof *s);
    FILE *probe = fopen(REF_SCALED, "r");
    unsigned long seed = 26;
    double q[STANCE_MAX_COORD], worst[4] = { 0, 0, 0, 0 };
    int rc, i, c, b;
    if (!probe || !u || !s) {
        if (probe) fclose(probe);
        else printf("test_osim_scaled: %s absent, skipped\n", REF_SCALED);
        CHECK(probe == NULL);     /* out of memory otherwise */
        free(u);
        free(s);
        return check_report("test_osim_scaled");
    }
    fclose(probe);
    rc = stance_osim_import(REF_2392, NULL, u, err, sizeof err);
    CHECK_MSG(rc == 0, "%s", err);
    rc = rc || stance_osim_import(REF_SCALED, NULL, s, err, sizeof err);
    CHECK_MSG(rc == 0, "%s", err);
    if (rc) {
        free(u);
        free(s);
        return check_report("test_osim_scaled");
    }
    /* the same tree, coordinates and muscles; a frame as the file gives it */
    CHECK(s->nbody == u->nbody && s->ncoord == u->ncoord && s->nmtu == u->nmtu && s->nq == 23);
    b = stance_body_index(s, "femur_r");
    CHECK(b > 0 && s->jnt_parent_pos[b][0] == -0.072437600000000005 && s->jnt_parent_pos[b][1] == -0.067724500000000007
          && s->jnt_parent_pos[b][2] == 0.085552199999999995);
    for (b = 1; b < s->nbody; b++) {
        int ub = stance_body_index(u, s->body_name[b]), k;
        CHECK(ub > 0 && !strcmp(u->jnt_name[ub], s->jnt_name[b]));
        for (k = 0; ub > 0 && k < 6; k++) {
            int cu = u->jnt_axis_coord[ub][k], cs = s->jnt_axis_coord[b][k];
            CHECK(!memcmp(u->jnt_axis[ub][k], s->jnt_axis[b][k], sizeof u->jnt_axis[ub][k]));
            CHECK((cu < 0 && cs < 0) || (cu >= 0 && cs >= 0 && !strcmp(u->coord_name[cu], s->coord_name[cs])));
        }
    }
    /* 20 random poses inside the coordinate ranges */
    for (i = 0; i < 20; i++) {
        double dp, dr;
        for (c = 0; c < s->ncoord; c++)
            q[c] = s->coord_range[c][0] + lcg(&seed) * (s->coord_range[c][1] - s->coord_range[c][0]);
        compare(s, u, 1, q, &dp, &dr);
        if (dp > worst[0]) worst[0] = dp;
        if (dr > worst[1]) worst[1] = dr;
        {
            double qu[STANCE_MAX_COORD];
            for (c = 0; c < u->ncoord; c++) qu[c] = q[stance_coord_index(s, u->coord_name[c])];
            compare(u, u, 0, qu, &dp, &dr);
            if (dp > worst[2]) worst[2] = dp;
            if (dr > worst[3]) worst[3] = dr;
        }
    }
    CHECK_MSG(worst[0] < 1e-12 && worst[1] < 1e-12, "scaled: position %.3g m, rotation %.3g", worst[0], worst[1]);
    CHECK_MSG(worst[2] < 1e-12 && worst[3] < 1e-12, "unscaled: position %.3g m, rotation %.3g", worst[2], worst[3]);
    printf("test_osim_scaled: scaled vs unscaled x factors: |dpos| %.3g m, |dR| %.3g; unscaled check %.3g m, %.3g\n",
           worst[0], worst[1], worst[2], worst[3]);
    /* the knee translation really is scaled: at q = 0 the tibia sits 1.14724 times
     * farther below the femur origin than in the unscaled model */
    {
        int fs = s->jnt_axis_func[stance_body_index(s, "tibia_r")][4];
        int fu = u->jnt_axis_func[stance_body_index(u, "tibia_r")][4];
        CHECK_NEAR(stance_fn_eval(s, fs, -0.5, NULL, NULL), 1.14724 * stance_fn_eval(u, fu, -0.5, NULL, NULL), 1e-16);
    }
    free(u);
    free(s);
    return check_report("test_osim_scaled");
}
