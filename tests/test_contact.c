/* stance tests — foot–floor contact (src/contact/contact.c) against independent computations:
 * closed-form single faces, a box settling under gravity with our own integrator,
 * friction below/above its limit, a moving floor, mirror symmetry of the two feet,
 * culling against brute force, the face kernel against a face-by-face sum (bit for bit),
 * derivatives against finite differences, the file formats and their errors. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "stance/contact/contact.h"
#include "stance/math/spatial.h"

#define PARAMS_DIR "params/contact"
#define OBJ_REF    "../shared/ref/r_foot_surface_x1.1.obj"
#define G_ACC      9.80665

/* ------------------------------------------------------------------ helpers */

typedef struct { uint64_t s; } rng_t;

static double rnd(rng_t *r)            /* uniform [0, 1) */
{
    r->s ^= r->s << 13;
    r->s ^= r->s >> 7;
    r->s ^= r->s << 17;
    return (double)(r->s >> 11) / 9007199254740992.0;
}

static double rndu(rng_t *r, double a, double b) { return a + (b - a) * rnd(r); }

static void rnd_rot(rng_t *r, double maxang, double R[9])
{
    double u[3], n;
    do {
        u[0] = rndu(r, -1, 1); u[1] = rndu(r, -1, 1); u[2] = rndu(r, -1, 1);
        n = sqrt(stm_v3_dot(u, u));
    } while (n < 0.1 || n > 1.0);
    u[0] /= n; u[1] /= n; u[2] /= n;
    stance_rot_axis_angle(u, rndu(r, -maxang, maxang), R);
}

static stance_contact_params shipped_params(void)
{
    stance_contact_params p = { 5e7, 5, 0.9, 0.9, 0.9, 0.1 };
    return p;
}

static stance_mesh *mesh_new(void)
{
    stance_mesh *m = calloc(1, sizeof *m);
    if (!m) { fprintf(stderr, "out of memory\n"); abort(); }
    return m;
}

/* one triangle on `body`, vertices in body coordinates */
static stance_mesh *tri_mesh(const double a[3], const double b[3], const double c[3])
{
    stance_mesh *m = mesh_new();
    char err[STANCE_ERR_MAX];
    int j;
    strcpy(m->name, "tri");
    strcpy(m->body, "b");
    for (j = 0; j < 3; j++) { m->vert[0][j] = a[j]; m->vert[1][j] = b[j]; m->vert[2][j] = c[j]; }
    m->nvert = 3;
    m->nface = 1;
    m->face_vert[0][0] = 0; m->face_vert[0][1] = 1; m->face_vert[0][2] = 2;
    if (stance_mesh_finalize(m, err, sizeof err)) { fprintf(stderr, "%s\n", err); abort(); }
    return m;
}

/* a box [-ax, ax] x [0, hy] x [-az, az] in body coordinates, each side split into
 * n x n squares of two triangles, counter-clockwise seen from outside */
static stance_mesh *box_mesh(double ax, double hy, double az, int n)
{
    stance_mesh *m = mesh_new();
    char err[STANCE_ERR_MAX];
    double lo[3] = { -ax, 0, -az }, hi[3] = { ax, hy, az };
    int side, i, j;
    strcpy(m->name, "box");
    strcpy(m->body, "box");
    for (side = 0; side < 6; side++) {
        int ax_n = side / 2, pos = side % 2;       /* normal axis, +/- side */
        int e1 = (ax_n + 1) % 3, e2 = (ax_n + 2) % 3;
        int base = m->nvert;
        for (i = 0; i <= n; i++)
            for (j = 0; j <= n; j++) {
                double *x = m->vert[m->nvert++];
                x[ax_n] = pos ? hi[ax_n] : lo[ax_n];
                x[e1] = lo[e1] + (hi[e1] - lo[e1]) * i / n;
                x[e2] = lo[e2] + (hi[e2] - lo[e2]) * j / n;
            }
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) {
                int v00 = base + i * (n + 1) + j, v10 = v00 + n + 1, v01 = v00 + 1, v11 = v10 + 1;
                /* e1 x e2 = +normal axis: counter-clockwise (e1 then e2) on the + side */
                int *f1 = m->face_vert[m->nface++], *f2 = m->face_vert[m->nface++];
                if (pos) {
                    f1[0] = v00; f1[1] = v10; f1[2] = v11;
                    f2[0] = v00; f2[1] = v11; f2[2] = v01;
                } else {
                    f1[0] = v00; f1[1] = v11; f1[2] = v10;
                    f2[0] = v00; f2[1] = v01; f2[2] = v11;
                }
            }
    }
    if (stance_mesh_finalize(m, err, sizeof err)) { fprintf(stderr, "%s\n", err); abort(); }
    return m;
}

/* area by Kahan's stable Heron formula (independent of the cross product) */
static double heron(const double a[3], const double b[3], const double c[3])
{
    double x = sqrt((a[0]-b[0])*(a[0]-b[0]) + (a[1]-b[1])*(a[1]-b[1]) + (a[2]-b[2])*(a[2]-b[2]));
    double y = sqrt((b[0]-c[0])*(b[0]-c[0]) + (b[1]-c[1])*(b[1]-c[1]) + (b[2]-c[2])*(b[2]-c[2]));
    double z = sqrt((c[0]-a[0])*(c[0]-a[0]) + (c[1]-a[1])*(c[1]-a[1]) + (c[2]-a[2])*(c[2]-a[2]));
    double t;
    if (x < y) { t = x; x = y; y = t; }
    if (y < z) { t = y; y = z; z = t; }
    if (x < y) { t = x; x = y; y = t; }
    return 0.25 * sqrt((x + (y + z)) * (z - (x - y)) * (z + (x - y)) * (x + (y - z)));
}

/* reference wrench: every face in file order, straight from vertices, the moment of
 * each face force about the ground origin summed directly */
static void ref_wrench(const stance_mesh *m, const stance_contact_params *par,
                       const stance_body_state *b, const stance_plane *pl, double W[6],
                       int *ncontact)
{
    int f, j;
    for (j = 0; j < 6; j++) W[j] = 0;
    *ncontact = 0;
    for (f = 0; f < m->nface; f++) {
        const double *A = m->vert[m->face_vert[f][0]], *B = m->vert[m->face_vert[f][1]];
        const double *C = m->vert[m->face_vert[f][2]];
        double cb[3], x[3], q[3], vq[3], vrel[3], d, fn, vs, F[3], mo[3], area = heron(A, B, C);
        for (j = 0; j < 3; j++) cb[j] = (A[j] + B[j] + C[j]) / 3.0;
        for (j = 0; j < 3; j++)
            x[j] = b->p[j] + b->R[3 * j] * cb[0] + b->R[3 * j + 1] * cb[1] + b->R[3 * j + 2] * cb[2];
        d = pl->pos[1] - x[1];
        if (!(d > 0)) continue;
        (*ncontact)++;
        q[0] = x[0]; q[1] = pl->pos[1]; q[2] = x[2];
        {
            double u[3] = { q[0] - b->p[0], q[1] - b->p[1], q[2] - b->p[2] }, wu[3];
            stm_v3_cross(b->w, u, wu);
            for (j = 0; j < 3; j++) { vq[j] = b->v[j] + wu[j]; vrel[j] = pl->vel[j] - vq[j]; }
        }
        fn = par->stiffness * area * d * (1 + par->dissipation * vrel[1]);
        if (!(fn > 0)) continue;
        F[0] = F[2] = 0;
        F[1] = fn;
        vs = hypot(vrel[0], vrel[2]);
        if (vs > 0) {
            double vr = vs / par->transition_velocity;
            double mu = fmin(vr, 1.0) * (par->dynamic_friction + 2 * (par->static_friction - par->dynamic_friction) / (1 + vr * vr))
                        + par->viscous_friction * vs;
            F[0] = fn * mu * vrel[0] / vs;
            F[2] = fn * mu * vrel[2] / vs;
        }
        stm_v3_cross(q, F, mo);
        for (j = 0; j < 3; j++) { W[j] += mo[j]; W[3 + j] += F[j]; }
    }
}

/* moment of a ground wrench about point P */
static void moment_about(const double W[6], const double P[3], double M[3])
{
    double pf[3];
    stm_v3_cross(P, W + 3, pf);
    M[0] = W[0] - pf[0]; M[1] = W[1] - pf[1]; M[2] = W[2] - pf[2];
}

static int write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    fputs(text, f);
    return fclose(f);
}

/* ------------------------------------------------------------------ single face */

static void test_single_face(void)
{
    /* a horizontal triangle, area 3e-4 m^2, centroid (0.02/3, 0, 0.01) in the body */
    const double A[3] = { 0, 0, 0 }, B[3] = { 0.02, 0, 0 }, C[3] = { 0, 0, 0.03 };
    stance_mesh *m = tri_mesh(A, B, C);
    stance_contact_params par = { 5e7, 0, 1.0, 0.6, 0.3, 0.1 };
    stance_body_state b;
    stance_plane pl = { { 0.7, 0.0, -0.4 }, { 0, 0, 0 } };
    stance_contact_stats st;
    double th = 0.3, W[6], M[3], P[3] = { 0.1, 0.05, -0.2 }, q[3], e[3], cx = 0.02 / 3, cz = 0.01;
    int j;

    CHECK_NEAR(m->face_area[0], 3e-4, 1e-18);
    /* pose: rotation th about the vertical (the face stays horizontal), 2 mm deep */
    memset(&b, 0, sizeof b);
    b.R[0] = cos(th);  b.R[2] = sin(th); b.R[4] = 1; b.R[6] = -sin(th); b.R[8] = cos(th);
    b.p[0] = 0.3; b.p[1] = -0.002; b.p[2] = 0.1;
    q[0] = 0.3 + cos(th) * cx + sin(th) * cz;
    q[1] = 0.0;
    q[2] = 0.1 - sin(th) * cx + cos(th) * cz;

    /* at rest, no dissipation: f = k A d = 5e7 * 3e-4 * 2e-3 = 30 N, at q */
    stance_contact_wrench(m, &par, &b, &pl, W, &st);
    CHECK(st.contact == 1 && st.active == 1 && st.tested == 1);
    CHECK_NEAR(W[3], 0, 1e-12); CHECK_NEAR(W[4], 30.0, 1e-10); CHECK_NEAR(W[5], 0, 1e-12);
    moment_about(W, P, M);
    {
        double r[3] = { q[0] - P[0], q[1] - P[1], q[2] - P[2] }, F[3] = { 0, 30, 0 };
        stm_v3_cross(r, F, e);
        for (j = 0; j < 3; j++) CHECK_NEAR(M[j], e[j], 1e-10);
    }

    /* dissipation 5 s/m, sinking at 0.04 m/s: f = 30 (1 + 5 * 0.04) = 36 N */
    par.dissipation = 5;
    b.v[1] = -0.04;
    stance_contact_wrench(m, &par, &b, &pl, W, &st);
    CHECK_NEAR(W[4], 36.0, 1e-10);
    CHECK_NEAR(W[3], 0, 1e-12);
    /* a floor rising at 0.04 m/s under a still body is the same approach */
    b.v[1] = 0; pl.vel[1] = 0.04;
    stance_contact_wrench(m, &par, &b, &pl, W, &st);
    CHECK_NEAR(W[4], 36.0, 1e-10);
    pl.vel[1] = 0;
    /* leaving at 0.3 m/s: 1 + 5 (-0.3) < 0, no force at all */
    b.v[1] = 0.3;
    stance_contact_wrench(m, &par, &b, &pl, W, &st);
    CHECK(st.contact == 1 && st.active == 0);
    for (j = 0; j < 6; j++) CHECK(W[j] == 0.0);
    b.v[1] = 0;
    /* above the floor: nothing */
    b.p[1] = 0.001;
    stance_contact_wrench(m, &par, &b, &pl, W, &st);
    CHECK(st.contact == 0);
    for (j = 0; j < 6; j++) CHECK(W[j] == 0.0);
    b.p[1] = -0.002;
    par.dissipation = 0;

    /* slip along +x at v_s: friction along -x, mu(v_s) of the law */
    {
        const double vs[3] = { 0.001, 0.1, 2.0 };    /* << v_t, = v_t, >> v_t */
        const double mu[3] = {
            0.01 * (0.6 + 0.8 / 1.0001) + 0.3 * 0.001,
            1.0 * (0.6 + 0.8 / 2.0) + 0.3 * 0.1,
            0.6 + 0.8 / 401.0 + 0.3 * 2.0 };
        int k;
        for (k = 0; k < 3; k++) {
            double r[3], F[3];
            b.v[0] = vs[k];
            stance_contact_wrench(m, &par, &b, &pl, W, &st);
            CHECK_NEAR(W[4], 30.0, 1e-10);
            CHECK_REL(W[3], -30.0 * mu[k], 1e-13);
            CHECK_NEAR(W[5], 0, 1e-13);
            moment_about(W, P, M);
            r[0] = q[0] - P[0]; r[1] = q[1] - P[1]; r[2] = q[2] - P[2];
            F[0] = -30.0 * mu[k]; F[1] = 30.0; F[2] = 0;
            stm_v3_cross(r, F, e);
            for (j = 0; j < 3; j++) CHECK_NEAR(M[j], e[j], 1e-10);
        }
        b.v[0] = 0;
    }

    /* oblique slip: the floor moves (0.05, 0, 0.02), the body spins about the vertical
     * (w_y = 0.5): the body point at q moves w x (q - p) = (w_y u_z, 0, -w_y u_x) */
    {
        double wy = 0.5, u[3] = { q[0] - 0.3, 0.002, q[2] - 0.1 }, vrel[3], vsl, vr, mu;
        pl.vel[0] = 0.05; pl.vel[2] = 0.02;
        b.w[1] = wy;
        vrel[0] = 0.05 - wy * u[2];
        vrel[2] = 0.02 + wy * u[0];
        vsl = sqrt(vrel[0] * vrel[0] + vrel[2] * vrel[2]);
        vr = vsl / 0.1;
        mu = fmin(vr, 1) * (0.6 + 0.8 / (1 + vr * vr)) + 0.3 * vsl;
        stance_contact_wrench(m, &par, &b, &pl, W, &st);
        CHECK_REL(W[3], 30.0 * mu * vrel[0] / vsl, 1e-12);
        CHECK_REL(W[5], 30.0 * mu * vrel[2] / vsl, 1e-12);
        CHECK_NEAR(W[4], 30.0, 1e-10);
        pl.vel[0] = pl.vel[2] = 0;
        b.w[1] = 0;
    }

    /* Simbody's point: velocity at q (on the floor), not at the centroid. Rolling about
     * x at 2 rad/s: at the centroid (u_y = 0) the slip would be 0; at q, u_y = 2 mm and
     * the body point slides at w_x u_y = 0.004 m/s along +z, so friction pulls along -z.
     * The approach speed -w_x u_z also changes f. */
    {
        double wx = 2.0, uz = q[2] - 0.1, vn = wx * uz, vsl = 0.004, vr = vsl / 0.1;
        double f = 30.0 * (1 + 5 * vn), mu = vr * (0.6 + 0.8 / (1 + vr * vr)) + 0.3 * vsl;
        par.dissipation = 5;
        b.w[0] = wx;
        stance_contact_wrench(m, &par, &b, &pl, W, &st);
        CHECK_REL(W[4], f, 1e-12);
        CHECK_REL(W[5], -f * mu, 1e-12);
        CHECK_NEAR(W[3], 0, 1e-13);
        b.w[0] = 0;
        par.dissipation = 0;
    }

    /* a tilted face: the spring is at the centroid depth, along the floor normal, with
     * the full face area (the face normal plays no part) */
    {
        const double A2[3] = { 0, 0, 0 }, B2[3] = { 0.02, 0.02, 0 }, C2[3] = { 0, 0, 0.03 };
        stance_mesh *m2 = tri_mesh(A2, B2, C2);
        double area = 0.5 * sqrt(0.0006 * 0.0006 + 0.0006 * 0.0006);  /* |(B-A)x(C-A)|/2 */
        memset(&b, 0, sizeof b);
        b.R[0] = b.R[4] = b.R[8] = 1;
        b.p[1] = -0.01;                        /* centroid at y = 0.02/3 - 0.01 */
        stance_contact_wrench(m2, &par, &b, &pl, W, &st);
        CHECK_REL(W[4], 5e7 * area * (0.01 - 0.02 / 3), 1e-12);
        CHECK_NEAR(W[3], 0, 1e-12);
        free(m2);
    }
    free(m);
}

/* ------------------------------------------------------------------ box at rest */

/* 6-DoF rigid body (mass center c_b in body coordinates, diagonal inertia I_b about it)
 * under gravity and contact, semi-implicit Euler with step h. State: mass center xc,
 * its velocity vc, R, w (ground). */
typedef struct {
    double xc[3], vc[3], R[9], w[3];
} rb_state;

static void rb_step(const stance_mesh *m, const stance_contact_params *par, const stance_plane *pl,
                    double mass, const double cb[3], const double Ib[3], const double fapp[3],
                    int rotate, double h, rb_state *s)
{
    stance_body_state b;
    double W[6], Mc[3], rc[3], xf[3], Iw[3], L[3], t[3], a[3], wb[3];
    int j;
    /* body origin p = xc - R cb and its velocity vc + w x (p - xc) */
    stm_m3_mulv(s->R, cb, rc);
    memcpy(b.R, s->R, sizeof b.R);
    for (j = 0; j < 3; j++) b.p[j] = s->xc[j] - rc[j];
    stm_v3_cross(s->w, rc, t);
    for (j = 0; j < 3; j++) { b.v[j] = s->vc[j] - t[j]; b.w[j] = s->w[j]; }
    stance_contact_wrench(m, par, &b, pl, W, NULL);
    /* moment about the mass center */
    stm_v3_cross(s->xc, W + 3, xf);
    for (j = 0; j < 3; j++) Mc[j] = W[j] - xf[j];
    for (j = 0; j < 3; j++) s->vc[j] += h * ((W[3 + j] + fapp[j]) / mass + (j == 1 ? -G_ACC : 0.0));
    if (rotate) {
        /* I w in ground = R Ib R^T w; w' = I^-1 (M - w x I w) */
        stm_m3_tmulv(s->R, s->w, wb);
        for (j = 0; j < 3; j++) Iw[j] = Ib[j] * wb[j];
        stm_m3_mulv(s->R, Iw, L);
        stm_v3_cross(s->w, L, t);
        for (j = 0; j < 3; j++) t[j] = Mc[j] - t[j];
        stm_m3_tmulv(s->R, t, a);
        for (j = 0; j < 3; j++) a[j] /= Ib[j];
        stm_m3_mulv(s->R, a, t);
        for (j = 0; j < 3; j++) s->w[j] += h * t[j];
    }
    for (j = 0; j < 3; j++) s->xc[j] += h * s->vc[j];
    if (rotate) {
        double n = sqrt(stm_v3_dot(s->w, s->w));
        if (n > 0) {
            double u[3] = { s->w[0] / n, s->w[1] / n, s->w[2] / n }, Rd[9], Rn[9];
            stance_rot_axis_angle(u, n * h, Rd);
            stm_m3_mul(Rd, s->R, Rn);
            memcpy(s->R, Rn, sizeof Rn);
        }
    }
}

static void test_box_rest(void)
{
    /* box 0.2 x 0.1 x 0.1 m, 10 kg, bottom area 0.02 m^2: rest depth m g / (k A) */
    stance_mesh *m = box_mesh(0.1, 0.1, 0.05, 6);
    stance_contact_params par = shipped_params();
    stance_plane pl = { { 0.2, 0.05, -0.1 }, { 0, 0, 0 } };
    double mass = 10, cb[3] = { 0, 0.05, 0 }, fz[3] = { 0, 0, 0 }, d_exp, d, h = 1e-5, tilt;
    double Ib[3] = { mass / 12 * (0.1 * 0.1 + 0.1 * 0.1), mass / 12 * (0.2 * 0.2 + 0.1 * 0.1),
                     mass / 12 * (0.2 * 0.2 + 0.1 * 0.1) };
    rb_state s;
    int k;
    CHECK_NEAR(m->area_total, 2 * (0.2 * 0.1 + 0.2 * 0.1 + 0.1 * 0.1), 1e-15);
    memset(&s, 0, sizeof s);
    /* dropped from 1 mm, slightly rotated and spinning, so the rest is found, not given */
    {
        double u[3] = { 0.6, 0, 0.8 };
        stance_rot_axis_angle(u, 0.01, s.R);
    }
    s.xc[0] = 0.2; s.xc[1] = 0.05 + 0.05 + 0.001; s.xc[2] = -0.1;
    s.w[1] = 0.2;
    for (k = 0; k < 60000; k++) rb_step(m, &par, &pl, mass, cb, Ib, fz, 1, h, &s);
    d_exp = mass * G_ACC / (par.stiffness * 0.02);
    /* body origin is the bottom center: depth = floor - (xc - R cb)_y */
    d = pl.pos[1] - (s.xc[1] - (s.R[3] * cb[0] + s.R[4] * cb[1] + s.R[5] * cb[2]));
    tilt = hypot(s.R[1], s.R[7]);            /* horizontal part of the body's y axis */
    CHECK_MSG(fabs(d - d_exp) <= 1e-3 * d_exp, "rest depth %.9g, expected %.9g", d, d_exp);
    CHECK_MSG(tilt < 1e-6, "tilt %g rad", tilt);
    CHECK_NEAR(s.vc[1], 0, 1e-6);
    CHECK_NEAR(s.w[0], 0, 1e-6);
    CHECK_NEAR(s.w[2], 0, 1e-6);
    free(m);
}

/* ------------------------------------------------------------------ friction, moving floor */

/* translation only (the block does not rotate), from rest on the floor */
static void slide(const stance_mesh *m, const stance_contact_params *par, const stance_plane *pl,
                  double mass, double fx, double T, double h, double v[3], double x[3])
{
    double cb[3] = { 0, 0.05, 0 }, Ib[3] = { 1, 1, 1 }, f[3] = { fx, 0, 0 };
    rb_state s;
    int k, n = (int)(T / h + 0.5);
    memset(&s, 0, sizeof s);
    s.R[0] = s.R[4] = s.R[8] = 1;
    s.xc[1] = pl->pos[1] + 0.05 - mass * G_ACC / (par->stiffness * 0.02);
    for (k = 0; k < n; k++) rb_step(m, par, pl, mass, cb, Ib, f, 0, h, &s);
    memcpy(v, s.vc, 3 * sizeof(double));
    memcpy(x, s.xc, 3 * sizeof(double));
}

static void test_friction_limit(void)
{
    stance_mesh *m = box_mesh(0.1, 0.1, 0.05, 4);
    stance_plane pl = { { 0, 0, 0 }, { 0, 0, 0 } };
    double mass = 10, W = mass * G_ACC, v[3], x[3];
    /* shipped law (mu_s = mu_d = mu_v = 0.9, v_t = 0.1): below v_t the coefficient is
     * 9.9 v_s, so a push of 0.3 W creeps at 0.3/9.9 m/s < v_t (Simbody's friction has
     * no true sticking); 1.2 W slides at the v_s > v_t where 0.9 + 0.9 v_s = 1.2 */
    {
        stance_contact_params par = shipped_params();
        slide(m, &par, &pl, mass, 0.3 * W, 0.5, 2e-5, v, x);
        CHECK_REL(v[0], 0.3 / 9.9, 1e-6);
        CHECK(v[0] < par.transition_velocity);
        CHECK_NEAR(v[2], 0, 1e-12);
        slide(m, &par, &pl, mass, 1.2 * W, 2.5, 2e-5, v, x);
        CHECK_REL(v[0], 0.3 / 0.9, 1e-6);
    }
    /* a law with a real peak: mu_s = 1, mu_d = 0.6, mu_v = 0: the coefficient peaks at
     * 1.0 at v_s = v_t. A push of 0.5 W holds the block at the creep speed where
     * v_r (0.6 + 0.8 / (1 + v_r^2)) = 0.5; 1.1 W exceeds the peak and the block
     * accelerates without bound (at least (1.1 - 1.0) g) */
    {
        stance_contact_params par = { 5e7, 5, 1.0, 0.6, 0.0, 0.1 };
        double lo = 0, hi = 1, vr;
        int k;
        for (k = 0; k < 200; k++) {            /* bisection on [0, 1] (monotone there) */
            double mid = 0.5 * (lo + hi);
            if (mid * (0.6 + 0.8 / (1 + mid * mid)) < 0.5) lo = mid; else hi = mid;
        }
        vr = 0.5 * (lo + hi);
        slide(m, &par, &pl, mass, 0.5 * W, 0.5, 2e-5, v, x);
        CHECK_REL(v[0], vr * 0.1, 1e-6);
        CHECK(x[0] < 0.5 * 0.1);               /* it crept less than v_t * 0.5 s */
        slide(m, &par, &pl, mass, 1.1 * W, 1.0, 2e-5, v, x);
        CHECK_MSG(v[0] > 0.1 * G_ACC * 1.0 && v[0] > 1.0, "v after 1 s = %g", v[0]);
    }
    free(m);
}

static void test_moving_floor(void)
{
    stance_mesh *m = box_mesh(0.1, 0.1, 0.05, 4);
    stance_contact_params par = shipped_params();
    stance_plane pl = { { 1.0, -0.2, 0.5 }, { 0.3, 0, -0.2 } };
    double v[3], x[3];
    /* the floor starts moving under a block at rest: friction carries the block along */
    slide(m, &par, &pl, 10, 0, 0.3, 2e-5, v, x);
    CHECK_NEAR(v[0], 0.3, 1e-6);
    CHECK_NEAR(v[2], -0.2, 1e-6);
    CHECK_NEAR(v[1], 0, 1e-6);
    free(m);
}

/* ------------------------------------------------------------------ shipped meshes */

static void test_shipped(stance_contact *c)
{
    const stance_mesh *r = &c->mesh[0], *l = &c->mesh[1];
    int v, f, j, ok = 1;
    CHECK(c->nmesh == 2);
    CHECK(strcmp(r->name, "foot_r") == 0 && strcmp(r->body, "calcn_r") == 0);
    CHECK(strcmp(l->name, "foot_l") == 0 && strcmp(l->body, "calcn_l") == 0 && l->mirrored);
    CHECK(r->nvert == 999 && r->nface == 1994 && l->nvert == 999 && l->nface == 1994);
    CHECK(c->par.stiffness == 5e7 && c->par.dissipation == 5 && c->par.static_friction == 0.9
          && c->par.dynamic_friction == 0.9 && c->par.viscous_friction == 0.9
          && c->par.transition_velocity == 0.1);
    CHECK(r->place_pos[0] == 0 && r->place_pos[1] == -0.005 && r->place_pos[2] == 0.005);
    CHECK(l->place_pos[2] == -0.005);
    CHECK_NEAR(l->area_total, r->area_total, 1e-15);
    for (v = 0; v < r->nvert; v++)
        ok &= l->vert[v][0] == r->vert[v][0] && l->vert[v][1] == r->vert[v][1]
              && l->vert[v][2] == -r->vert[v][2];
    for (f = 0; f < r->nface; f++)
        ok &= l->face_vert[f][0] == r->face_vert[f][0] && l->face_vert[f][1] == r->face_vert[f][2]
              && l->face_vert[f][2] == r->face_vert[f][1];
    CHECK(ok);
    /* closed and consistently oriented (each directed edge once, its reverse once) and
     * enclosing a positive volume: the winding is outward */
    {
        int nf = r->nface, bad = 0, a, bb;
        double vol = 0;
        for (a = 0; a < nf && !bad; a++)
            for (j = 0; j < 3; j++) {
                int p0 = r->face_vert[a][j], p1 = r->face_vert[a][(j + 1) % 3], same = 0, rev = 0, k;
                for (bb = 0; bb < nf; bb++)
                    for (k = 0; k < 3; k++) {
                        int q0 = r->face_vert[bb][k], q1 = r->face_vert[bb][(k + 1) % 3];
                        same += (q0 == p0 && q1 == p1);
                        rev += (q0 == p1 && q1 == p0);
                    }
                if (same != 1 || rev != 1) bad = 1;
            }
        CHECK(!bad);
        for (a = 0; a < nf; a++) {
            double n[3];
            stm_v3_cross(r->vert[r->face_vert[a][1]], r->vert[r->face_vert[a][2]], n);
            vol += stm_v3_dot(r->vert[r->face_vert[a][0]], n) / 6;
        }
        CHECK_MSG(vol > 0.001 && vol < 0.0013, "foot volume %g m^3", vol);
    }
    /* against the reference OBJ, when it is there: vertices + placement, faces - 1 */
    {
        FILE *fp = fopen(OBJ_REF, "r");
        if (fp) {
            char line[512];
            int nv = 0, nf = 0, good = 1;
            while (fgets(line, sizeof line, fp)) {
                double x, y, z;
                int i0, i1, i2;
                if (sscanf(line, "v %lf %lf %lf", &x, &y, &z) == 3) {
                    good &= nv < r->nvert && fabs(r->vert[nv][0] - x) < 1e-15
                            && fabs(r->vert[nv][1] - (y - 0.005)) < 1e-15
                            && fabs(r->vert[nv][2] - (z + 0.005)) < 1e-15;
                    nv++;
                } else if (sscanf(line, "f %d//%*d %d//%*d %d//%*d", &i0, &i1, &i2) == 3) {
                    good &= nf < r->nface && r->face_vert[nf][0] == i0 - 1
                            && r->face_vert[nf][1] == i1 - 1 && r->face_vert[nf][2] == i2 - 1;
                    nf++;
                }
            }
            fclose(fp);
            CHECK(good && nv == 999 && nf == 1994);
        } else {
            printf("note: %s not found, skipping the OBJ comparison\n", OBJ_REF);
        }
    }
}

/* a random pose of a foot near the floor: orientation near flat (or any), the lowest
 * vertex between 2 cm below and 1 cm above the floor */
static void rnd_foot_state(rng_t *g, const stance_mesh *m, int any, stance_body_state *b,
                           stance_plane *pl)
{
    double ymin = HUGE_VAL;
    int v, j;
    rnd_rot(g, any ? 3.14159 : 0.3, b->R);
    pl->pos[0] = rndu(g, -1, 1); pl->pos[1] = rndu(g, -0.5, 0.5); pl->pos[2] = rndu(g, -1, 1);
    for (v = 0; v < m->nvert; v++) {
        double y = b->R[3] * m->vert[v][0] + b->R[4] * m->vert[v][1] + b->R[5] * m->vert[v][2];
        if (y < ymin) ymin = y;
    }
    b->p[0] = rndu(g, -1, 1);
    b->p[2] = rndu(g, -1, 1);
    b->p[1] = pl->pos[1] - ymin + rndu(g, -0.02, 0.01);
    for (j = 0; j < 3; j++) {
        b->w[j] = rndu(g, -3, 3);
        b->v[j] = rndu(g, -0.5, 0.5);
        pl->vel[j] = (j == 1) ? 0 : rndu(g, -0.5, 0.5);
    }
}

/* the wrench written out face after face in tree order with the law's own arithmetic
 * (each face's force and its moment about p added as it comes), the counts of faces
 * in contact and pushing: what the block kernel must give bit for bit */
static void ref_wrench_tree(const stance_mesh *m, const stance_contact_params *par,
                            const stance_body_state *b, const stance_plane *pl, double W[6],
                            int *ncontact, int *nactive)
{
    const double *R = b->R, *p = b->p, *w = b->w, h = pl->pos[1];
    double F[3] = { 0, 0, 0 }, M[3] = { 0, 0, 0 }, pf[3];
    int k, j;
    *ncontact = *nactive = 0;
    for (k = 0; k < m->nface; k++) {
        double cb[3] = { m->ord_cx[k], m->ord_cy[k], m->ord_cz[k] }, r[3], u[3], wu[3];
        double vrel[3], Fv[3], mo[3], d, kA, f, vs;
        r[1] = R[3] * cb[0] + R[4] * cb[1] + R[5] * cb[2];
        d = h - (r[1] + p[1]);
        if (!(d > 0.0)) continue;
        (*ncontact)++;
        r[0] = R[0] * cb[0] + R[1] * cb[1] + R[2] * cb[2];
        r[2] = R[6] * cb[0] + R[7] * cb[1] + R[8] * cb[2];
        u[0] = r[0];
        u[1] = h - p[1];
        u[2] = r[2];
        stm_v3_cross(w, u, wu);
        for (j = 0; j < 3; j++) vrel[j] = pl->vel[j] - (b->v[j] + wu[j]);
        kA = par->stiffness * m->ord_area[k];
        f = kA * d * (1.0 + par->dissipation * vrel[1]);
        if (!(f > 0.0)) continue;
        (*nactive)++;
        Fv[0] = Fv[2] = 0.0;
        Fv[1] = f;
        vs = sqrt(vrel[0] * vrel[0] + vrel[2] * vrel[2]);
        if (vs != 0.0) {
            double vr = vs * (1.0 / par->transition_velocity);
            double g = (vr < 1.0 ? vr : 1.0)
                       * (par->dynamic_friction
                          + 2.0 * (par->static_friction - par->dynamic_friction) / (1.0 + vr * vr));
            double ff = f * (g + par->viscous_friction * vs) / vs;
            Fv[0] = ff * vrel[0];
            Fv[2] = ff * vrel[2];
        }
        stm_v3_cross(u, Fv, mo);
        for (j = 0; j < 3; j++) { F[j] += Fv[j]; M[j] += mo[j]; }
    }
    stm_v3_cross(p, F, pf);
    for (j = 0; j < 3; j++) { W[j] = M[j] + pf[j]; W[3 + j] = F[j]; }
}

/* the culled, the brute-force and the derivative evaluations' wrenches are the
 * straightforward sum above, bit for bit, at random foot states (sliding and still) */
static void test_kernel_bits(stance_contact *c)
{
    rng_t g = { 0x2545f4914f6cdd1dULL };
    int it, same = 1, counts = 1, incontact = 0, still = 0;
    for (it = 0; it < 400; it++) {
        const stance_mesh *m = &c->mesh[it % 2];
        stance_body_state b;
        stance_plane pl;
        stance_contact_stats s1, s2, s3;
        double W1[6], W2[6], W3[6], Wr[6], dv[36], dp[36];
        int nc, na;
        rnd_foot_state(&g, m, it % 5 == 0, &b, &pl);
        if (it % 4 == 1) {                       /* at rest on a still floor: no slip */
            int j;
            for (j = 0; j < 3; j++) b.w[j] = b.v[j] = pl.vel[j] = 0.0;
            still++;
        }
        stance_contact_wrench(m, &c->par, &b, &pl, W1, &s1);
        stance_contact_wrench_brute(m, &c->par, &b, &pl, W2, &s2);
        stance_contact_wrench_deriv(m, &c->par, &b, &pl, W3, dv, dp, &s3);
        ref_wrench_tree(m, &c->par, &b, &pl, Wr, &nc, &na);
        same &= memcmp(W1, Wr, sizeof Wr) == 0 && memcmp(W2, Wr, sizeof Wr) == 0
                && memcmp(W3, Wr, sizeof Wr) == 0;
        counts &= s1.contact == nc && s2.contact == nc && s3.contact == nc && s1.active == na
                  && s2.active == na && s3.active == na;
        incontact += na > 0;
    }
    CHECK_MSG(same, "contact wrenches differ from the face-by-face sum in their bits");
    CHECK(counts);
    CHECK_MSG(incontact > 200 && still == 100, "%d of 400 states pushing, %d still", incontact, still);
}

static void test_cull(stance_contact *c)
{
    rng_t g = { 0x9e3779b97f4a7c15ULL };
    int it, j, same = 1, counts = 1, refok = 1, anycontact = 0, culled = 0;
    double worst = 0;
    for (it = 0; it < 600; it++) {
        const stance_mesh *m = &c->mesh[it % 2];
        stance_body_state b;
        stance_plane pl;
        stance_contact_stats s1, s2;
        double W1[6], W2[6], Wr[6], scale;
        int nref;
        rnd_foot_state(&g, m, it % 3 == 0, &b, &pl);
        stance_contact_wrench(m, &c->par, &b, &pl, W1, &s1);
        stance_contact_wrench_brute(m, &c->par, &b, &pl, W2, &s2);
        ref_wrench(m, &c->par, &b, &pl, Wr, &nref);
        for (j = 0; j < 6; j++) same &= memcmp(&W1[j], &W2[j], sizeof(double)) == 0;
        counts &= s1.contact == s2.contact && s1.active == s2.active && s1.contact == nref
                  && s2.tested == m->nface && s1.tested <= m->nface;
        culled += s1.tested < m->nface;
        anycontact += s1.contact > 0;
        scale = 1 + sqrt(stm_v3_dot(Wr + 3, Wr + 3)) * (1 + sqrt(stm_v3_dot(b.p, b.p)));
        for (j = 0; j < 6; j++) {
            double e = fabs(W1[j] - Wr[j]) / scale;
            if (e > worst) worst = e;
        }
    }
    refok = worst < 1e-12;
    CHECK(same);
    CHECK(counts);
    CHECK_MSG(refok, "culled vs independent reference: worst relative error %g", worst);
    CHECK_MSG(anycontact > 300 && culled > 500, "%d poses in contact, %d culled", anycontact, culled);
    /* a non-finite input gives NaN, not a silent zero */
    {
        stance_body_state b;
        stance_plane pl;
        double W[6];
        rnd_foot_state(&g, &c->mesh[0], 0, &b, &pl);
        b.v[0] = NAN;
        stance_contact_wrench(&c->mesh[0], &c->par, &b, &pl, W, NULL);
        CHECK(isnan(W[0]) && isnan(W[4]));
    }
}

/* mirror: M = diag(1, 1, -1). Left pose R_l = M R M, p_l = M p, v_l = M v, and the
 * angular velocity (a pseudovector) w_l = -M w; then F_l = M F and moment_l = -M moment */
static void test_mirror(stance_contact *c)
{
    rng_t g = { 12345 };
    int it, j;
    double worst = 0;
    for (it = 0; it < 200; it++) {
        stance_body_state br, bl;
        stance_plane pr, pll;
        double Wr[6], Wl[6], e[6], scale;
        rnd_foot_state(&g, &c->mesh[0], it % 4 == 0, &br, &pr);
        for (j = 0; j < 9; j++) {
            int row = j / 3, col = j % 3;
            bl.R[j] = br.R[j] * ((row == 2) != (col == 2) ? -1 : 1);
        }
        for (j = 0; j < 3; j++) {
            double s = j == 2 ? -1 : 1;
            bl.p[j] = s * br.p[j];
            bl.v[j] = s * br.v[j];
            bl.w[j] = -s * br.w[j];
            pll.pos[j] = s * pr.pos[j];
            pll.vel[j] = s * pr.vel[j];
        }
        stance_contact_wrench(&c->mesh[0], &c->par, &br, &pr, Wr, NULL);
        stance_contact_wrench(&c->mesh[1], &c->par, &bl, &pll, Wl, NULL);
        e[0] = Wl[0] + Wr[0]; e[1] = Wl[1] + Wr[1]; e[2] = Wl[2] - Wr[2];
        e[3] = Wl[3] - Wr[3]; e[4] = Wl[4] - Wr[4]; e[5] = Wl[5] + Wr[5];
        scale = 1 + sqrt(stm_v3_dot(Wr + 3, Wr + 3)) * (1 + sqrt(stm_v3_dot(br.p, br.p)));
        for (j = 0; j < 6; j++) if (fabs(e[j]) / scale > worst) worst = fabs(e[j]) / scale;
    }
    CHECK_MSG(worst < 1e-12, "mirror: worst relative error %g", worst);
}

/* ------------------------------------------------------------------ derivatives */

static void perturb(const stance_body_state *b, int kind, int j, double h, stance_body_state *o)
{
    *o = *b;
    if (kind == 0) {                       /* velocity: (w, v) */
        if (j < 3) o->w[j] += h; else o->v[j - 3] += h;
    } else {                               /* pose: R -> exp(h e_j x) R, p -> p + h e_j */
        if (j < 3) {
            double u[3] = { 0, 0, 0 }, Rd[9];
            u[j] = 1;
            stance_rot_axis_angle(u, h, Rd);
            stm_m3_mul(Rd, b->R, o->R);
        } else {
            o->p[j - 3] += h;
        }
    }
}

/* worst |analytic - central difference| / (column max + 1) over both Jacobians */
static double deriv_err(const stance_mesh *m, const stance_contact_params *par,
                        const stance_body_state *b, const stance_plane *pl, double hv, double hp)
{
    double W[6], Dv[36], Dp[36], W0[6], worst = 0;
    int kind, i, j;
    stance_contact_wrench_deriv(m, par, b, pl, W, Dv, Dp, NULL);
    stance_contact_wrench(m, par, b, pl, W0, NULL);
    for (i = 0; i < 6; i++) if (W[i] != W0[i]) worst = HUGE_VAL;
    for (kind = 0; kind < 2; kind++)
        for (j = 0; j < 6; j++) {
            stance_body_state bp, bm;
            double Wp[6], Wm[6], h = kind ? hp : hv, cmax = 0;
            const double *D = kind ? Dp : Dv;
            perturb(b, kind, j, h, &bp);
            perturb(b, kind, j, -h, &bm);
            stance_contact_wrench(m, par, &bp, pl, Wp, NULL);
            stance_contact_wrench(m, par, &bm, pl, Wm, NULL);
            for (i = 0; i < 6; i++) if (fabs(D[6 * i + j]) > cmax) cmax = fabs(D[6 * i + j]);
            for (i = 0; i < 6; i++) {
                double fd = (Wp[i] - Wm[i]) / (2 * h), e = fabs(fd - D[6 * i + j]) / (cmax + 1);
                if (e > worst) worst = e;
            }
        }
    return worst;
}

static void test_deriv(stance_contact *c)
{
    /* one face, each friction regime, spinning, with dissipation */
    {
        const double A[3] = { 0.01, 0.002, -0.01 }, B[3] = { 0.03, -0.001, 0.0 }, C[3] = { 0.0, 0.0, 0.03 };
        stance_mesh *m = tri_mesh(A, B, C);
        stance_contact_params par = { 5e7, 5, 1.0, 0.6, 0.3, 0.1 };
        const double vsl[4] = { 0.0, 0.02, 0.3, 3.0 };
        rng_t g = { 777 };
        int k;
        for (k = 0; k < 4; k++) {
            stance_body_state b;
            stance_plane pl = { { 0.1, 0.02, 0.3 }, { 0.1, 0, -0.05 } };
            double e;
            rnd_rot(&g, 0.2, b.R);
            b.p[0] = 0.2; b.p[1] = 0.02 - 0.003; b.p[2] = -0.1;
            b.w[0] = 0.4; b.w[1] = -0.7; b.w[2] = 0.3;
            b.v[0] = 0.1 + vsl[k]; b.v[1] = -0.02; b.v[2] = -0.05;
            if (k == 0) { b.w[0] = b.w[1] = b.w[2] = 0; }   /* exactly no slip */
            e = deriv_err(m, &par, &b, &pl, 1e-7, 1e-7);
            CHECK_MSG(e < 1e-6, "single face, slip %g: derivative error %g", vsl[k], e);
        }
        free(m);
    }
    /* the foot, random standing-like states */
    {
        rng_t g = { 4242 };
        int it, n = 0;
        double worst = 0;
        for (it = 0; it < 30; it++) {
            const stance_mesh *m = &c->mesh[it % 2];
            stance_body_state b;
            stance_plane pl;
            stance_contact_stats st;
            double W[6], e;
            rnd_foot_state(&g, m, 0, &b, &pl);
            stance_contact_wrench(m, &c->par, &b, &pl, W, &st);
            if (st.active == 0) continue;
            n++;
            e = deriv_err(m, &c->par, &b, &pl, 1e-7, 1e-9);
            if (e > worst) worst = e;
        }
        CHECK_MSG(n >= 10 && worst < 3e-5, "foot: %d states, worst derivative error %g", n, worst);
    }
}

/* ------------------------------------------------------------------ apply to stance_data */

static void test_apply(stance_contact *c)
{
    stance_model *m = calloc(1, sizeof *m);
    stance_data *d = calloc(1, sizeof *d);
    stance_plane pl = { { 0, 0, 0 }, { 0.1, 0, 0 } };
    rng_t g = { 99 };
    int b, j, ok = 1;
    if (!m || !d) { fprintf(stderr, "out of memory\n"); abort(); }
    m->nbody = 4;
    strcpy(m->body_name[0], "ground");
    strcpy(m->body_name[1], "pelvis");
    strcpy(m->body_name[2], "calcn_l");
    strcpy(m->body_name[3], "calcn_r");
    for (b = 1; b < 4; b++) {
        stance_body_state bs;
        stance_plane p2;
        rnd_foot_state(&g, &c->mesh[0], 0, &bs, &p2);
        memcpy(d->xmat[b], bs.R, sizeof bs.R);
        memcpy(d->xpos[b], bs.p, sizeof bs.p);
        d->xpos[b][1] += -p2.pos[1] - 0.01;        /* 0 to 3 cm into the floor at y = 0 */
        for (j = 0; j < 6; j++) d->v[b][j] = rndu(&g, -0.1, 0.1);  /* body coordinates */
        for (j = 0; j < 6; j++) d->fext[b][j] = j + 1.0;
    }
    CHECK(stance_contact_apply(m, c, &pl, d, NULL) == 0);
    for (b = 2; b <= 3; b++) {
        const stance_mesh *me = &c->mesh[b == 3 ? 0 : 1];
        stance_body_state bs;
        double W[6];
        memcpy(bs.R, d->xmat[b], sizeof bs.R);
        memcpy(bs.p, d->xpos[b], sizeof bs.p);
        stm_m3_mulv(bs.R, d->v[b], bs.w);
        stm_m3_mulv(bs.R, d->v[b] + 3, bs.v);
        stance_contact_wrench(me, &c->par, &bs, &pl, W, NULL);
        for (j = 0; j < 6; j++) {
            int good = fabs(d->fext[b][j] - (j + 1.0) - W[j]) <= 1e-9 * (1 + fabs(W[j]));
            if (!good) fprintf(stderr, "apply: body %d component %d: %g vs %g\n", b, j, d->fext[b][j] - (j + 1.0), W[j]);
            ok &= good;
        }
        CHECK_MSG(W[4] > 0, "apply: body %d: no contact force", b);
    }
    for (j = 0; j < 6; j++) ok &= d->fext[1][j] == j + 1.0;
    CHECK(ok);
    strcpy(m->body_name[3], "toes_r");
    CHECK(stance_contact_apply(m, c, &pl, d, NULL) == -1);
    free(m);
    free(d);
}

/* ------------------------------------------------------------------ files and errors */

static const char *GOOD_MESH =
    "# test mesh\nname t\nbody b\nplacement 0 0 0 0 0 0\n"
    "vertex 0 0 0\nvertex 1 0 0\nvertex 0 0 1\nface 0 1 2\n";

/* write FILE in dir, load it (mesh or contact folder) and expect an error naming
 * FILE:LINE and containing `what` */
static void expect_error(const char *dir, const char *file, const char *text, int line,
                         const char *what, int is_contact)
{
    char path[1024], err[STANCE_ERR_MAX], want[1200];
    stance_mesh *m = mesh_new();
    int rc;
    snprintf(path, sizeof path, "%s/%s", dir, file);
    if (write_text(path, text)) { CHECK_MSG(0, "cannot write %s", path); free(m); return; }
    err[0] = '\0';
    if (is_contact) {
        stance_contact *c = stance_contact_load(dir, err, sizeof err);
        rc = c ? 0 : -1;
        stance_contact_free(c);
    } else {
        rc = stance_mesh_load(path, m, err, sizeof err);
    }
    snprintf(want, sizeof want, "%s:%d: ", path, line);
    CHECK_MSG(rc == -1 && strncmp(err, want, strlen(want)) == 0 && strstr(err, what) != NULL,
              "%s line %d: expected \"%s...%s\", got \"%s\"", file, line, want, what, err);
    free(m);
}

static void test_files(void)
{
    char tmpl[] = "/tmp/stance_contact_XXXXXX", path[1024], err[STANCE_ERR_MAX];
    char *dir = mkdtemp(tmpl);
    stance_mesh *m = mesh_new(), *m2;
    stance_contact *c;
    if (!dir) { CHECK_MSG(0, "mkdtemp failed"); free(m); return; }

    /* a good file, with a rotated and shifted placement */
    snprintf(path, sizeof path, "%s/p.mesh", dir);
    write_text(path, "name p\nbody b\nplacement 0.1 0.2 0.3 0 0 1.5707963267948966\n"
                     "vertex 1 0 0\nvertex 0 1 0\nvertex 0 0 1\nface 0 1 2\n");
    CHECK(stance_mesh_load(path, m, err, sizeof err) == 0);
    /* Rz(90 deg): (1,0,0) -> (0,1,0), (0,1,0) -> (-1,0,0), then + (0.1, 0.2, 0.3) */
    CHECK_NEAR(m->vert[0][0], 0.1, 1e-15); CHECK_NEAR(m->vert[0][1], 1.2, 1e-15);
    CHECK_NEAR(m->vert[1][0], -0.9, 1e-15); CHECK_NEAR(m->vert[1][1], 0.2, 1e-15);
    CHECK_NEAR(m->vert[2][2], 1.3, 1e-15);
    CHECK_NEAR(m->face_area[0], sqrt(3.0) / 2, 1e-15);

    /* mesh file errors */
    expect_error(dir, "e.mesh", "name t\nbody b\nplacement 0 0 0 0 0 0\nvertex 0 0\n", 4,
                 "vertex: expected 3 fields", 0);
    expect_error(dir, "e.mesh", "name t\nbody b\nplacement 0 0 0 0 0 0\nvertex 0 nan 0\n", 4,
                 "not finite", 0);
    expect_error(dir, "e.mesh", "name t\nbody b\nplacement 0 0 0 0 0 0\nvertex 0 1e999 0\n", 4,
                 "not a finite number", 0);
    expect_error(dir, "e.mesh", "name t\nbody b\nplacement 0 0 0 0 0 0\nvertex 0 0 0\n"
                 "vertex 1 0 0\nvertex 0 0 1\nface 0 1 3\n", 7, "out of range", 0);
    expect_error(dir, "e.mesh", "name t\nbody b\nplacement 0 0 0 0 0 0\nvertex 0 0 0\n"
                 "vertex 1 0 0\nvertex 0 0 1\nface 0 -1 2\n", 7, "expected a vertex index", 0);
    expect_error(dir, "e.mesh", "name t\nbody b\nplacement 0 0 0 0 0 0\nvertex 0 0 0\n"
                 "vertex 1 0 0\nvertex 2 0 0\nface 0 1 2\n", 7, "degenerate (zero area)", 0);
    expect_error(dir, "e.mesh", "name t\nbody b\nplacement 0 0 0 0 0 0\nvertex 0 0 0\n"
                 "vertex 1 0 0\nvertex 0 0 1\nface 0 1 1\n", 7, "repeats a vertex", 0);
    expect_error(dir, "e.mesh", "name t\nbody b\n# comment\nbody c\n", 4,
                 "body: duplicate (first given at line 2)", 0);
    expect_error(dir, "e.mesh", "name t\nbody b\nplacement 0 0 0 0 0\n", 3,
                 "placement: expected 6 fields", 0);
    expect_error(dir, "e.mesh", "name t\nbody b\nvertices 0 0 0\n", 3, "unknown keyword", 0);
    expect_error(dir, "e.mesh", "name t\nplacement 0 0 0 0 0 0\nvertex 0 0 0\nvertex 1 0 0\n"
                 "vertex 0 0 1\nface 0 1 2\n", 6, "expected a body line", 0);
    expect_error(dir, "e.mesh", "name t\nbody b\nplacement 0 0 0 0 0 0\nvertex 0 0 0\n"
                 "vertex 1 0 0\nvertex 0 0 1\n", 6, "expected at least 1 face line", 0);
    expect_error(dir, "e.mesh", "name t\nbody b&\n", 2, "bad character", 0);
    expect_error(dir, "e.mesh", "name t\nbody b\nmirror good.mesh\nvertex 0 0 0\n", 4,
                 "not allowed with mirror", 0);

    /* mirror: of a good file; of a mirror (a chain); of a missing file */
    snprintf(path, sizeof path, "%s/good.mesh", dir);
    write_text(path, GOOD_MESH);
    snprintf(path, sizeof path, "%s/mir.mesh", dir);
    write_text(path, "name tl\nbody bl\nmirror good.mesh\n");
    m2 = mesh_new();
    CHECK(stance_mesh_load(path, m2, err, sizeof err) == 0);
    CHECK(m2->mirrored && m2->vert[2][2] == -1.0 && m2->face_vert[0][1] == 2
          && strcmp(m2->body, "bl") == 0);
    free(m2);
    expect_error(dir, "e.mesh", "name t2\nbody b\nmirror mir.mesh\n", 3,
                 "itself a mirror", 0);
    expect_error(dir, "e.mesh", "name t2\nbody b\nmirror nothere.mesh\n", 3,
                 "cannot open", 0);

    /* contact.txt */
    snprintf(path, sizeof path, "%s/contact.txt", dir);
    write_text(path, "stiffness 5e7\ndissipation 5\nstatic_friction 0.9\ndynamic_friction 0.9\n"
                     "viscous_friction 0.9\ntransition_velocity 0.1\nmesh good.mesh\nmesh mir.mesh\n");
    c = stance_contact_load(dir, err, sizeof err);
    CHECK_MSG(c && c->nmesh == 2 && c->par.stiffness == 5e7, "%s", c ? "" : err);
    stance_contact_free(c);
    expect_error(dir, "contact.txt", "stiffness 5e7\nstiffness 1\n", 2,
                 "stiffness: duplicate (first given at line 1)", 1);
    expect_error(dir, "contact.txt", "stiffness 5e7\ndissipation -1\n", 2, "expected a value >= 0", 1);
    expect_error(dir, "contact.txt", "stiffness 0\n", 1, "expected a value > 0", 1);
    expect_error(dir, "contact.txt", "stiffness 5e7 1\n", 1, "expected 1 field", 1);
    expect_error(dir, "contact.txt", "stiffness 5e7\ndissipation 5\nstatic_friction 0.9\n"
                 "dynamic_friction 0.9\nviscous_friction 0.9\nmesh good.mesh\n", 6,
                 "expected a transition_velocity line", 1);
    expect_error(dir, "contact.txt", "stiffness 5e7\ndissipation 5\nstatic_friction 0.9\n"
                 "dynamic_friction 0.9\nviscous_friction 0.9\ntransition_velocity 0.1\n"
                 "mesh good.mesh\nmesh good.mesh\n", 8, "duplicate mesh name", 1);
    expect_error(dir, "contact.txt", "stiffness 5e7\ndissipation 5\nstatic_friction 0.9\n"
                 "dynamic_friction 0.9\nviscous_friction 0.9\ntransition_velocity 0.1\n"
                 "mesh e.mesh\n", 7, "mesh: ", 1);
    /* the inner message names the mesh file and its line too */
    CHECK(strstr(err, "") != NULL);
    {
        char e2[STANCE_ERR_MAX], want[1100];
        snprintf(path, sizeof path, "%s/e.mesh", dir);
        write_text(path, "name t\nbody b\nplacement 0 0 0 0 0 0\nvertex 0 0\n");
        c = stance_contact_load(dir, e2, sizeof e2);
        snprintf(want, sizeof want, "%s/e.mesh:4: vertex: expected 3 fields", dir);
        CHECK_MSG(!c && strstr(e2, want) != NULL, "got \"%s\"", e2);
        stance_contact_free(c);
    }
    snprintf(path, sizeof path, "%s/p.mesh", dir); unlink(path);
    snprintf(path, sizeof path, "%s/e.mesh", dir); unlink(path);
    snprintf(path, sizeof path, "%s/good.mesh", dir); unlink(path);
    snprintf(path, sizeof path, "%s/mir.mesh", dir); unlink(path);
    snprintf(path, sizeof path, "%s/contact.txt", dir); unlink(path);
    rmdir(dir);
    /* in-memory meshes are checked too */
    {
        const double A[3] = { 0, 0, 0 }, B[3] = { 1, 0, 0 }, C[3] = { 0, 0, 1 };
        stance_mesh *t = tri_mesh(A, B, C);
        t->face_vert[0][2] = 3;
        CHECK(stance_mesh_finalize(t, err, sizeof err) == -1 && strstr(err, "out of range"));
        t->face_vert[0][2] = 2;
        t->vert[1][0] = NAN;
        CHECK(stance_mesh_finalize(t, err, sizeof err) == -1 && strstr(err, "not finite"));
        free(t);
    }
    {
        stance_contact_params p = shipped_params();
        CHECK(stance_contact_params_check(&p, err, sizeof err) == 0);
        p.transition_velocity = 0;
        CHECK(stance_contact_params_check(&p, err, sizeof err) == -1);
    }
    free(m);
}

int main(void)
{
    char err[STANCE_ERR_MAX];
    stance_contact *c;
    test_single_face();
    test_box_rest();
    test_friction_limit();
    test_moving_floor();
    test_files();
    c = stance_contact_load(PARAMS_DIR, err, sizeof err);
    CHECK_MSG(c != NULL, "%s", err);
    if (c) {
        test_shipped(c);
        test_cull(c);
        test_kernel_bits(c);
        test_mirror(c);
        test_deriv(c);
        test_apply(c);
        stance_contact_free(c);
    }
    return check_report("test_contact");
}
