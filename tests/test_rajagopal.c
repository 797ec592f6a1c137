/* Tests of the Rajagopal et al. (2016) model as imported from OpenSim's file (run when
 * ../shared/ref/opensim-models exists): its 40 WrapCylinders, 2 coordinate couplers and
 * PinJoints, and the lengths and moment arms of its 80 muscles against independent
 * computations:
 *  - every muscle with one wrap over a cylinder without a quadrant, at random poses:
 *    its length vs a reference that knows only the path points and the cylinder: the
 *    first segment in the wrap's range found (by sampling it) to pass through the
 *    cylinder is replaced by the shortest path round the cylinder that does not enter
 *    it, found by brute-force minimisation over both contact points and both ways
 *    round; the tangent points' being beyond the cylinder's ends straightens it;
 *  - the moment arms of every muscle about every degree of freedom vs central
 *    differences of the length (at the points where the length is smooth: two step
 *    sizes agree), dL/dt vs a difference along a motion;
 *  - the patella follows the knee: knee_angle_r_beta = knee_angle_r; in free fall at
 *    rest every body falls alike (joint accelerations 0, the pelvis's translations g);
 *  - the model folder written, loaded and written again gives the same files, and the
 *    loaded model the same lengths and moment arms, bit for bit;
 *  - exported as an .osim (wrap objects, path wraps, couplers) and imported again: the
 *    same folder;
 *  - (without the file) a PinJoint and a UniversalJoint between rotated frames: the body
 *    orientations vs rotations multiplied out here. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "rand.h"
#include "paths.h"
#include "files.h"
#include "stance/import/osim.h"
#include "stance/import/osim_export.h"
#include "stance/math/spatial.h"
#include "stance/muscle/path.h"

#define RAJ "../shared/ref/opensim-models/Rajagopal2016.osim"
#define PI 3.14159265358979323846

static void random_pose(const stance_model *m, stance_data *d, unsigned long long *s)
{
    int k;
    stance_data_init(m, d);
    for (k = 0; k < m->nq; k++) {
        int c = m->dof_coord[k];
        double lo = m->coord_range[c][0], hi = m->coord_range[c][1];
        if (m->coord_type[c] == STANCE_COORD_ROTATIONAL) {
            double v = m->coord_default[c] + tr_uniform(s, -0.5, 0.5);
            if (v < lo + 0.01) v = lo + 0.01;
            if (v > hi - 0.01) v = hi - 0.01;
            d->q[k] = v;
        }
        d->qd[k] = tr_uniform(s, -1, 1);
    }
}

static double dist(const double a[3], const double b[3])
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

/* ---------------------------------------------------------- the reference */

typedef struct {
    double r, p[3], s[3];
    int dir;
} cyl_ctx;

/* contact points at angles x[0], x[2] and heights x[1], x[3] of a cylinder about z; the
 * helix between them turns dir * (x[2] - x[0]) mod 2 pi; the straight parts may not
 * enter the cylinder (an exact penalty on the wrong side of the tangent plane) */
static double cyl_len(const double *x, const cyl_ctx *c)
{
    double t1[3] = { c->r * cos(x[0]), c->r * sin(x[0]), x[1] };
    double t2[3] = { c->r * cos(x[2]), c->r * sin(x[2]), x[3] };
    double turn = fmod(c->dir * (x[2] - x[0]), 2 * PI);
    double o1 = (c->p[0] - t1[0]) * cos(x[0]) + (c->p[1] - t1[1]) * sin(x[0]);
    double o2 = (c->s[0] - t2[0]) * cos(x[2]) + (c->s[1] - t2[1]) * sin(x[2]);
    if (turn < 0) turn += 2 * PI;
    return dist(c->p, t1) + hypot(c->r * turn, x[3] - x[1]) + dist(t2, c->s)
           + 10.0 * (fmax(0.0, -o1) + fmax(0.0, -o2));
}

/* the least of cyl_len: a grid, then compass searches until they stop improving */
static double cyl_min(cyl_ctx *c, double x[4])
{
    double best = INFINITY, y[4], lo = fmin(c->p[2], c->s[2]), hi = fmax(c->p[2], c->s[2]), prev;
    int i, j, a, b, g = 16, k, sgn;
    for (i = 0; i < g; i++)
        for (j = 0; j < g; j++)
            for (a = 0; a < 4; a++)
                for (b = 0; b < 4; b++) {
                    double v;
                    y[0] = -PI + 2 * PI * (i + 0.5) / g;
                    y[2] = -PI + 2 * PI * (j + 0.5) / g;
                    y[1] = lo + (hi - lo) * (a + 0.5) / 4;
                    y[3] = lo + (hi - lo) * (b + 0.5) / 4;
                    v = cyl_len(y, c);
                    if (v < best) { best = v; memcpy(x, y, sizeof y); }
                }
    do {
        double h = 0.05;
        prev = best;
        while (h > 1e-12) {
            int improved = 0;
            for (k = 0; k < 4; k++)
                for (sgn = -1; sgn <= 1; sgn += 2) {
                    double v;
                    x[k] += sgn * h;
                    v = cyl_len(x, c);
                    if (v < best) { best = v; improved = 1; }
                    else x[k] -= sgn * h;
                }
            if (!improved) h *= 0.5;
        }
    } while (best < prev - 1e-15);
    return best;
}

/* a point in ground into the frame of wrap surface w */
static void to_surface(const stance_model *m, const stance_data *d, int w, const double g[3], double out[3])
{
    int b = m->wrap_body[w], k;
    double t[3], u[3];
    for (k = 0; k < 3; k++) t[k] = g[k] - d->xpos[b][k];
    stm_m3_tmulv(d->xmat[b], t, u);
    for (k = 0; k < 3; k++) u[k] -= m->wrap_pos[w][k];
    stm_m3_tmulv(m->wrap_rot[w], u, out);
}

/* does the segment a -> b (surface frame) pass through the cylinder of radius r: any
 * of 4000 points along it nearer the axis than r */
static int passes_through(const double a[3], const double b[3], double r)
{
    int k;
    for (k = 1; k < 4000; k++) {
        double t = k / 4000.0, x = a[0] + t * (b[0] - a[0]), y = a[1] + t * (b[1] - a[1]);
        if (x * x + y * y < r * r) return 1;
    }
    return 0;
}

/* the reference length of muscle i (one wrap, a cylinder without a quadrant); *wrapped
 * says whether a segment went round the cylinder */
static double reference_length(const stance_model *m, const stance_data *d, int i, int *wrapped)
{
    double pos[STANCE_MAX_PATH][3], L = 0.0;
    int idx[STANCE_MAX_PATH], n = 0, k, e = m->mtu_wrapadr[i], w = m->pwrap_wrap[e], done = 0;
    int lo = m->pwrap_range[e][0] < 1 ? 0 : m->pwrap_range[e][0] - 1;
    int hi = m->pwrap_range[e][1] < 1 ? m->mtu_npath[i] - 1 : m->pwrap_range[e][1] - 1;
    *wrapped = 0;
    for (k = 0; k < m->mtu_npath[i]; k++) {
        int p = m->mtu_pathadr[i] + k;
        if (!stance_path_point_active(m, d, p)) continue;
        stance_point_pos(m, d, m->path_body[p], m->path_pos[p], pos[n]);
        idx[n++] = k;
    }
    for (k = 0; k + 1 < n; k++) {
        double a[3], b[3];
        to_surface(m, d, w, pos[k], a);
        to_surface(m, d, w, pos[k + 1], b);
        if (!done && idx[k] >= lo && idx[k + 1] <= hi && a[0] * a[0] + a[1] * a[1] >= m->wrap_radius[w] * m->wrap_radius[w]
            && b[0] * b[0] + b[1] * b[1] >= m->wrap_radius[w] * m->wrap_radius[w]
            && passes_through(a, b, m->wrap_radius[w])) {
            cyl_ctx c;
            double x1[4], x2[4], l1, l2, *x;
            c.r = m->wrap_radius[w];
            memcpy(c.p, a, sizeof a);
            memcpy(c.s, b, sizeof b);
            c.dir = 1;
            l1 = cyl_min(&c, x1);
            c.dir = -1;
            l2 = cyl_min(&c, x2);
            x = l1 <= l2 ? x1 : x2;
            done = 1;
            if (fabs(x[1]) <= 0.5 * m->wrap_length[w] || fabs(x[3]) <= 0.5 * m->wrap_length[w]) {
                L += fmin(l1, l2);
                *wrapped = 1;
                continue;
            }
        }
        L += dist(pos[k], pos[k + 1]);
    }
    return L;
}

static void test_reference_lengths(const stance_model *m)
{
    stance_data *d = calloc(1, sizeof *d);
    unsigned long long s = 2016;
    double worst = 0;
    int t, i, nwrapped = 0, nstraight = 0, nmus = 0;
    for (i = 0; i < m->nmtu; i++)
        if (m->mtu_nwrap[i] == 1 && m->wrap_sign[m->pwrap_wrap[m->mtu_wrapadr[i]]] == 0) nmus++;
    for (t = 0; t < 4; t++) {
        random_pose(m, d, &s);
        stance_kinematics(m, d);
        for (i = 0; i < m->nmtu; i++) {
            double L, R;
            int wrapped;
            if (m->mtu_nwrap[i] != 1 || m->wrap_sign[m->pwrap_wrap[m->mtu_wrapadr[i]]] != 0) continue;
            L = stance_path_length(m, d, i, NULL, NULL);
            R = reference_length(m, d, i, &wrapped);
            if (wrapped) nwrapped++; else nstraight++;
            if (fabs(L - R) > worst) worst = fabs(L - R);
        }
    }
    CHECK_MSG(nmus >= 25, "%d muscles with one unconstrained cylinder", nmus);
    CHECK_MSG(nwrapped >= 20, "only %d wrapped cases", nwrapped);
    CHECK_MSG(worst < 1e-9, "length vs brute-force reference: %.3g m", worst);
    printf("  %d muscles over one unconstrained cylinder, 4 random poses (%d wrapped, %d straight): "
           "length vs brute-force reference within %.1e m\n", nmus, nwrapped, nstraight, worst);
    free(d);
}

static void test_moment_arms(const stance_model *m)
{
    stance_data *d = calloc(1, sizeof *d), *e = calloc(1, sizeof *e);
    unsigned long long s = 7;
    double worst = 0, worst_v = 0, h = 1e-6;
    int t, i, k, nsmooth = 0, nkink = 0;
    for (t = 0; t < 3; t++) {
        random_pose(m, d, &s);
        stance_kinematics(m, d);
        for (i = 0; i < m->nmtu; i++) {
            double gen[STANCE_MAX_COORD] = { 0 }, v, lp, lm, f1, f2;
            stance_path_length(m, d, i, &v, gen);
            for (k = 0; k < m->nq; k++) {
                memcpy(e, d, sizeof *e);
                e->q[k] += h; lp = tp_length_at(m, e, i);
                e->q[k] -= 2 * h; lm = tp_length_at(m, e, i);
                f1 = -(lp - lm) / (2 * h);
                e->q[k] += 1.5 * h; lp = tp_length_at(m, e, i);
                e->q[k] -= h; lm = tp_length_at(m, e, i);
                f2 = -(lp - lm) / h;
                /* a wrap switching on or off inside the step: not a smooth point */
                if (fabs(f1 - f2) > 1e-6) { nkink++; continue; }
                nsmooth++;
                if (fabs(f1 - gen[k]) > worst) worst = fabs(f1 - gen[k]);
            }
            memcpy(e, d, sizeof *e);
            for (k = 0; k < m->nq; k++) e->q[k] = d->q[k] + h * d->qd[k];
            lp = tp_length_at(m, e, i);
            for (k = 0; k < m->nq; k++) e->q[k] = d->q[k] - h * d->qd[k];
            lm = tp_length_at(m, e, i);
            if (fabs((lp - lm) / (2 * h) - v) > worst_v) worst_v = fabs((lp - lm) / (2 * h) - v);
        }
    }
    CHECK_MSG(nkink * 1000 < nsmooth, "%d of %d moment arms at a kink", nkink, nkink + nsmooth);
    CHECK_MSG(worst < 1e-7, "moment arm vs -dL/dq (central difference): %.3g m", worst);
    CHECK_MSG(worst_v < 1e-7, "dL/dt vs difference along a motion: %.3g m/s", worst_v);
    printf("  moment arms of %d muscles x %d dof at 3 poses vs central differences: max error %.1e m "
           "(%d smooth, %d at a kink); dL/dt %.1e m/s\n", m->nmtu, m->nq, worst, nsmooth, nkink, worst_v);
    free(d);
    free(e);
}

/* free fall: at any pose at rest, with no forces but gravity, every body falls alike,
 * so the joints do not accelerate and the pelvis's translations take gravity (the
 * coupled patella included: the equations of src/dynamics/coupled.c) */
static void test_free_fall(const stance_model *m)
{
    stance_data *d = calloc(1, sizeof *d);
    unsigned long long s = 11;
    double worst = 0;
    int t, k;
    for (t = 0; t < 3; t++) {
        random_pose(m, d, &s);
        memset(d->qd, 0, sizeof d->qd);
        CHECK(stance_aba(m, d) == 0);
        for (k = 0; k < m->nq; k++) {
            const char *cn = m->coord_name[m->dof_coord[k]];
            double want = !strcmp(cn, "pelvis_ty") ? m->gravity[1]
                        : !strcmp(cn, "pelvis_tx") ? m->gravity[0]
                        : !strcmp(cn, "pelvis_tz") ? m->gravity[2] : 0.0;
            if (fabs(d->qdd[k] - want) > worst) worst = fabs(d->qdd[k] - want);
        }
    }
    CHECK_MSG(worst < 1e-9, "free fall: qdd off by %.3g", worst);
    printf("  free fall at 3 random poses (coupled patellae): qdd = gravity on the pelvis "
           "translations, 0 elsewhere, within %.1e\n", worst);
    free(d);
}

static void test_structure(const stance_model *m)
{
    stance_data *d = calloc(1, sizeof *d);
    unsigned long long s = 99;
    int kr = stance_coord_index(m, "knee_angle_r"), br = stance_coord_index(m, "knee_angle_r_beta");
    CHECK(m->nbody == 23);
    CHECK(m->nwrap == 40);
    CHECK(m->ncoupled == 2);
    CHECK(br >= 0 && m->coord_coupled[br] && m->coord_couple_coord[br] == kr);
    CHECK_MSG(m->npwrap == 46, "%d path wraps", m->npwrap);
    random_pose(m, d, &s);
    stance_kinematics(m, d);
    CHECK(d->coord_q[br] == d->coord_q[kr] && d->coord_qd[br] == d->coord_qd[kr]);
    free(d);
}

/* the imported model written, loaded and written again: the same files, and the loaded
 * model's lengths and moment arms the same bits as the imported one's */
static void test_round_trip(const stance_model *m)
{
    static const char *const files[6] = { "model.txt", "bodies.txt", "functions.txt", "joints.txt",
                                          "wraps.txt", "muscles.txt" };
    char dir[] = "/tmp/stance_raj_XXXXXX", d1[64], d2[64], a[96], b[96], err[STANCE_ERR_MAX], cmd[96];
    stance_model *m2;
    stance_data *d = calloc(1, sizeof *d), *e = calloc(1, sizeof *e);
    unsigned long long s = 3;
    int k, i, same = 1;
    if (!mkdtemp(dir)) { CHECK_MSG(0, "mkdtemp"); free(d); free(e); return; }
    snprintf(d1, sizeof d1, "%s/a", dir);
    snprintf(d2, sizeof d2, "%s/b", dir);
    CHECK_MSG(stance_model_write(m, d1, "test", err, sizeof err) == 0, "%s", err);
    m2 = stance_model_load(d1, err, sizeof err);
    CHECK_MSG(m2 != NULL, "%s", err);
    if (m2) {
        CHECK_MSG(stance_model_write(m2, d2, "test", err, sizeof err) == 0, "%s", err);
        for (k = 0; k < 6; k++) {
            snprintf(a, sizeof a, "%s/%s", d1, files[k]);
            snprintf(b, sizeof b, "%s/%s", d2, files[k]);
            CHECK_MSG(tf_same_file(a, b), "%s differs after write -> load -> write", files[k]);
        }
        random_pose(m, d, &s);
        memcpy(e, d, sizeof *e);
        stance_kinematics(m, d);
        stance_kinematics(m2, e);
        for (i = 0; i < m->nmtu; i++) {
            double g1[STANCE_MAX_COORD] = { 0 }, g2[STANCE_MAX_COORD] = { 0 }, v1, v2;
            double l1 = stance_path_length(m, d, i, &v1, g1), l2 = stance_path_length(m2, e, i, &v2, g2);
            if (l1 != l2 || v1 != v2 || memcmp(g1, g2, sizeof g1)) same = 0;
        }
        CHECK_MSG(same, "the loaded folder's paths differ from the imported model's");
        stance_model_free(m2);
    }
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0) fprintf(stderr, "could not remove %s\n", dir);
    free(d);
    free(e);
}

/* import(export(M)) = M: the model exported as an .osim (no floor, no meshes), imported
 * again and written as a folder gives the files the model itself gives */
static void test_export_round_trip(const stance_model *m)
{
    static const char *const files[6] = { "model.txt", "bodies.txt", "functions.txt", "joints.txt",
                                          "wraps.txt", "muscles.txt" };
    char dir[] = "/tmp/stance_rajx_XXXXXX", osim[64], d1[64], d2[64], a[96], b[96], err[STANCE_ERR_MAX], cmd[96];
    stance_model *m2 = malloc(sizeof *m2);
    FILE *f;
    int k;
    if (!mkdtemp(dir)) { CHECK_MSG(0, "mkdtemp"); free(m2); return; }
    snprintf(osim, sizeof osim, "%s/m.osim", dir);
    snprintf(d1, sizeof d1, "%s/a", dir);
    snprintf(d2, sizeof d2, "%s/b", dir);
    f = fopen(osim, "w");
    CHECK(f != NULL);
    if (f) {
        CHECK_MSG(stance_osim_export(m, NULL, f, err, sizeof err) == 0, "%s", err);
        fclose(f);
        CHECK_MSG(stance_osim_import(osim, NULL, m2, err, sizeof err) == 0, "%s", err);
        CHECK_MSG(stance_model_write(m, d1, "test", err, sizeof err) == 0, "%s", err);
        CHECK_MSG(stance_model_write(m2, d2, "test", err, sizeof err) == 0, "%s", err);
        for (k = 0; k < 6; k++) {
            snprintf(a, sizeof a, "%s/%s", d1, files[k]);
            snprintf(b, sizeof b, "%s/%s", d2, files[k]);
            CHECK_MSG(tf_same_file(a, b), "%s differs after export -> import", files[k]);
        }
    }
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0) fprintf(stderr, "could not remove %s\n", dir);
    free(m2);
}

/* ---- PinJoint and UniversalJoint against rotations built here */

static void rot(int axis, double a, double R[9])
{
    double c = cos(a), s = sin(a);
    int i;
    for (i = 0; i < 9; i++) R[i] = (i % 4 == 0);
    if (axis == 0) { R[4] = c; R[5] = -s; R[7] = s; R[8] = c; }
    if (axis == 1) { R[0] = c; R[2] = s; R[6] = -s; R[8] = c; }
    if (axis == 2) { R[0] = c; R[1] = -s; R[3] = s; R[4] = c; }
}

static void mul(const double A[9], const double B[9], double C[9])
{
    int i, j, k;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            C[3 * i + j] = 0;
            for (k = 0; k < 3; k++) C[3 * i + j] += A[3 * i + k] * B[3 * k + j];
        }
}

/* OpenSim's X-Y-Z body-fixed orientation */
static void xyz(const double o[3], double R[9])
{
    double a[9], b[9], c[9], t[9];
    rot(0, o[0], a);
    rot(1, o[1], b);
    rot(2, o[2], c);
    mul(a, b, t);
    mul(t, c, R);
}

static void test_pin_universal(void)
{
    static const char text[] =
        "<OpenSimDocument Version=\"40000\"><Model name=\"pu\"><gravity>0 -9.8 0</gravity>"
        "<BodySet><objects>"
        "<Body name=\"a\"><mass>1</mass><mass_center>0 0 0</mass_center><inertia>1 1 1 0 0 0</inertia></Body>"
        "<Body name=\"b\"><mass>1</mass><mass_center>0 0 0</mass_center><inertia>1 1 1 0 0 0</inertia></Body>"
        "</objects></BodySet><JointSet><objects>"
        "<PinJoint name=\"pin\"><socket_parent_frame>g_off</socket_parent_frame><socket_child_frame>a_off</socket_child_frame>"
        "<coordinates><Coordinate name=\"qa\"><range>-3 3</range></Coordinate></coordinates>"
        "<frames><PhysicalOffsetFrame name=\"g_off\"><socket_parent>/ground</socket_parent><translation>0.1 0.9 0</translation>"
        "<orientation>0.3 -0.2 0.1</orientation></PhysicalOffsetFrame>"
        "<PhysicalOffsetFrame name=\"a_off\"><socket_parent>/bodyset/a</socket_parent><translation>0 0 0</translation>"
        "<orientation>-0.1 0.25 0.05</orientation></PhysicalOffsetFrame></frames></PinJoint>"
        "<UniversalJoint name=\"uni\"><socket_parent_frame>/bodyset/a</socket_parent_frame><socket_child_frame>/bodyset/b</socket_child_frame>"
        "<coordinates><Coordinate name=\"qx\"><range>-3 3</range></Coordinate><Coordinate name=\"qy\"><range>-3 3</range></Coordinate></coordinates>"
        "</UniversalJoint></objects></JointSet></Model></OpenSimDocument>\n";
    char path[] = "/tmp/stance_pin_XXXXXX", err[STANCE_ERR_MAX];
    stance_model *m = malloc(sizeof *m);
    stance_data *d = calloc(1, sizeof *d);
    int fd = mkstemp(path), k, i;
    double worst = 0;
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    CHECK(f != NULL);
    if (!f) { free(m); free(d); return; }
    fputs(text, f);
    fclose(f);
    CHECK_MSG(stance_osim_import(path, NULL, m, err, sizeof err) == 0, "%s", err);
    remove(path);
    CHECK(m->nq == 3);
    for (k = 0; k < 3 && m->nq == 3; k++) {
        static const double P[3] = { 0.3, -0.2, 0.1 }, C[3] = { -0.1, 0.25, 0.05 };
        double q[3], RP[9], RC[9], RCt[9], Rz[9], Rx[9], Ry[9], t[9], Ra[9], Rb[9];
        for (i = 0; i < 3; i++) q[i] = 0.4 * (k + 1) - 0.3 * i;
        stance_data_init(m, d);
        memcpy(d->q, q, sizeof q);
        stance_kinematics(m, d);
        /* a = parent frame * Rz(qa) * child frame^-1; b = a * Rx(qx) Ry(qy) */
        xyz(P, RP);
        xyz(C, RC);
        for (i = 0; i < 9; i++) RCt[i] = RC[3 * (i % 3) + i / 3];
        rot(2, q[0], Rz);
        mul(RP, Rz, t);
        mul(t, RCt, Ra);
        rot(0, q[1], Rx);
        rot(1, q[2], Ry);
        mul(Rx, Ry, t);
        mul(Ra, t, Rb);
        for (i = 0; i < 9; i++) {
            if (fabs(d->xmat[1][i] - Ra[i]) > worst) worst = fabs(d->xmat[1][i] - Ra[i]);
            if (fabs(d->xmat[2][i] - Rb[i]) > worst) worst = fabs(d->xmat[2][i] - Rb[i]);
        }
        CHECK_NEAR(d->xpos[1][0], 0.1, 1e-15);
        CHECK_NEAR(d->xpos[1][1], 0.9, 1e-15);
    }
    CHECK_MSG(worst < 1e-14, "PinJoint / UniversalJoint rotations vs built by hand: %.3g", worst);
    free(m);
    free(d);
}

/* the muscles of the file, read from its text (not by the importer): name, number of
 * PathWrap elements, and whether ignore_tendon_compliance is true */
typedef struct {
    int n;
    char name[STANCE_MAX_MTU][STANCE_NAME_MAX];
    int nwrap[STANCE_MAX_MTU], rigid[STANCE_MAX_MTU];
} file_muscles;

static int scan_muscles(const char *path, file_muscles *fm)
{
    static const char open_tag[] = "<Millard2012EquilibriumMuscle name=\"", close_tag[] = "</Millard2012EquilibriumMuscle>";
    FILE *f = fopen(path, "rb");
    char *text, *p;
    long len;
    fm->n = 0;
    if (!f) return -1;
    fseek(f, 0, SEEK_END);
    len = ftell(f);
    fseek(f, 0, SEEK_SET);
    text = malloc((size_t)len + 1);
    if (!text || fread(text, 1, (size_t)len, f) != (size_t)len) { fclose(f); free(text); return -1; }
    fclose(f);
    text[len] = '\0';
    /* past the templates of <defaults> */
    p = strstr(text, "</defaults>");
    for (p = strstr(p ? p : text, open_tag); p && fm->n < STANCE_MAX_MTU; p = strstr(p, open_tag)) {
        char *nm = p + strlen(open_tag), *q = strchr(nm, '"'), *end = strstr(nm, close_tag), *w;
        if (!q || !end || q - nm >= STANCE_NAME_MAX) break;
        memcpy(fm->name[fm->n], nm, (size_t)(q - nm));
        fm->name[fm->n][q - nm] = '\0';
        *end = '\0';
        fm->nwrap[fm->n] = 0;
        for (w = strstr(nm, "<PathWrap name="); w; w = strstr(w + 1, "<PathWrap name=")) fm->nwrap[fm->n]++;
        fm->rigid[fm->n] = strstr(nm, "<ignore_tendon_compliance>true") != NULL;
        fm->n++;
        p = end + 1;
    }
    free(text);
    return 0;
}

int main(void)
{
    stance_model *m;
    file_muscles *fm;
    char err[STANCE_ERR_MAX];
    int i, nrigid = 0, same = 1;
    test_pin_universal();
    if (access(RAJ, R_OK) != 0) {
        printf("  %s not found: Rajagopal tests skipped\n", RAJ);
        return check_report("test_rajagopal");
    }
    m = malloc(sizeof *m);
    fm = malloc(sizeof *fm);
    CHECK(scan_muscles(RAJ, fm) == 0 && fm->n == 80);
    CHECK_MSG(stance_osim_import(RAJ, NULL, m, err, sizeof err) == 0, "%s", err);
    CHECK_MSG(m->nmtu == fm->n, "%d muscles imported of the file's %d", m->nmtu, fm->n);
    /* the file's rigid tendons (ignore_tendon_compliance true) are rigid in the model */
    for (i = 0; i < fm->n; i++) {
        int u = stance_mtu_index(m, fm->name[i]);
        if (u >= 0 && (m->mtu_tendon[u] == STANCE_TENDON_RIGID) != fm->rigid[i]) same = 0;
        if (fm->rigid[i]) nrigid++;
    }
    CHECK_MSG(same && nrigid == 34, "the tendons differ from the file's ignore_tendon_compliance (%d rigid)", nrigid);
    same = 1;
    if (m->nmtu == fm->n) {
        /* each muscle's path wraps: as many as the file's PathWrap elements */
        for (i = 0; i < fm->n; i++) {
            int u = stance_mtu_index(m, fm->name[i]);
            if (u >= 0 && m->mtu_nwrap[u] != fm->nwrap[i]) same = 0;
        }
        CHECK_MSG(same, "a muscle's path wraps differ from the file's PathWrap elements");
        test_structure(m);
        test_free_fall(m);
        test_reference_lengths(m);
        test_moment_arms(m);
        test_round_trip(m);
        test_export_round_trip(m);
    }
    free(fm);
    free(m);
    return check_report("test_rajagopal");
}
