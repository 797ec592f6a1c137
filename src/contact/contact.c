/* stance — foot–floor contact (include/stance/contact/contact.h; file formats in
 * params/README.md, "Contact").
 *
 * The law is that of Simbody's ElasticFoundationForce (the GeneralContactSubsystem
 * version that OpenSim 3.3 and 4 build for an ElasticFoundationForce between a
 * ContactMesh and a ContactHalfSpace), written here from its documented behaviour. The
 * choices it makes, which we reproduce, and the few places we differ:
 *
 *  - One spring per face, at the face centroid (mean of the three vertices), with the
 *    face's full area. The face normal plays no part: a steep face under the floor gets
 *    the same spring as a flat one, and the force is along the floor normal.
 *  - Which faces: Simbody's collision step keeps the faces with at least one vertex
 *    inside the half-space, then the force step drops those whose centroid is not
 *    inside and those at zero distance. The result is exactly "centroid strictly below
 *    the surface" (a face with its centroid inside always has a vertex inside), which is
 *    our test d > 0. The other faces contribute nothing.
 *  - Depth: the distance from the centroid to its nearest point on the surface, i.e.
 *    d = h - c_y for the horizontal floor.
 *  - Point of application and of velocity: that nearest point q on the surface, not the
 *    centroid. The body's velocity is the velocity of its material point at q
 *    (v0 + w x (q - p)); the floor's is its translation velocity. Moving the point to
 *    the centroid would change the friction moment by d x F_t and the slip velocity by
 *    w x (d n): a few millimetres of lever arm, which we do not take.
 *  - v_n is the normal component of (v_floor - v_body(q)), positive while penetrating.
 *    The normal force k A d (1 + c_d v_n) and the friction act only when it is > 0;
 *    friction is skipped when the slip speed is exactly 0.
 *  - The half-space's own area scaling (0.5 when both surfaces are meshes) is 1 here.
 *  - Not done: Simbody's potential-energy cache entry (1/2 k A d^2 per face); no
 *    effect on the forces.
 *
 * Culling: a binary tree of bounding volumes around the face centroids (pre-order with
 * skip links, no stack), built once by stance_mesh_finalize: each node has a sphere and
 * an axis-aligned box (body axes) with the same center, and the height span of the node
 * in ground is bounded by the smaller of the two (the box is much tighter for the flat
 * sole, the sphere for oblique poses). A node whose lowest point
 * is on or above the floor (with a margin of 1e-12 relative, far above the floating-
 * point error of the depth computation, so the skip is exact) drops its whole subtree;
 * a node wholly below the floor sends its faces to the kernel without further tests.
 * The faces are stored in tree order, so the culled and the brute-force sums add the
 * same non-zero terms in the same order and agree bit for bit.
 *
 * The kernel: the faces whose centroid is below the floor are gathered, in tree order,
 * into blocks of CT_BLOCK; each face of a block gets its force and moment on its own,
 * without a branch (a loop the compiler runs on two faces at once: the slip speed's
 * square root and the friction's divisions are the cost), then the block's forces are
 * added face after face in tree order, as a face-by-face loop adds them. */
#include "stance/base/error.h"
#include "stance/contact/contact.h"
#include "stance/math/spatial.h"
#include "stance/io/textline.h"
#include "contact/mesh_file.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CULL_REL   1e-12     /* relative safety margin of the sphere test */

/* ------------------------------------------------------------------ parameters */

int stance_contact_params_check(const stance_contact_params *p, char *err, size_t errlen)
{
    const double v[6] = { p->stiffness, p->dissipation, p->static_friction, p->dynamic_friction,
                          p->viscous_friction, p->transition_velocity };
    static const char *const nm[6] = { "stiffness", "dissipation", "static_friction",
                                       "dynamic_friction", "viscous_friction", "transition_velocity" };
    int i;
    for (i = 0; i < 6; i++) {
        if (!isfinite(v[i])) { stance_err_set(err, errlen, "%s is not finite", nm[i]); return -1; }
        if (v[i] < 0.0) { stance_err_set(err, errlen, "%s must be >= 0, got %g", nm[i], v[i]); return -1; }
    }
    if (!(p->stiffness > 0.0)) { stance_err_set(err, errlen, "stiffness must be > 0"); return -1; }
    if (!(p->transition_velocity > 0.0)) {
        stance_err_set(err, errlen, "transition_velocity must be > 0");
        return -1;
    }
    return 0;
}

stance_contact *stance_contact_load(const char *dir, char *err, size_t errlen)
{
    static const char *const nm[6] = { "stiffness", "dissipation", "static_friction",
                                       "dynamic_friction", "viscous_friction", "transition_velocity" };
    static const char *const what[6] = { "K", "C", "MU_S", "MU_D", "MU_V", "V" };
    stance_textline_reader r;
    char path[CT_PATHBUF], mfile[STANCE_CONTACT_MAX_MESH][CT_PATHBUF];
    int mline[STANCE_CONTACT_MAX_MESH], seen[6] = { 0, 0, 0, 0, 0, 0 }, rc, i, nmesh = 0;
    double val[6] = { 0, 0, 0, 0, 0, 0 };
    stance_contact *c;
    size_t n = strlen(dir);
    int k = snprintf(path, sizeof path, "%s%scontact.txt", dir, (n > 0 && dir[n - 1] == '/') ? "" : "/");
    if (k < 0 || (size_t)k >= sizeof path) { stance_err_set(err, errlen, "%s: path too long", dir); return NULL; }
    if (stance_mesh_open_text(&r, path, err, errlen)) return NULL;
    while ((rc = stance_textline_next(&r)) == 1) {
        const char *kw = r.tok[0];
        for (i = 0; i < 6; i++)
            if (strcmp(kw, nm[i]) == 0) break;
        if (i < 6) {
            if (stance_textline_arity(&r, 1, what[i])) goto fail;
            if (seen[i]) { stance_textline_fail(&r, "%s: duplicate (first given at line %d)", kw, seen[i]); goto fail; }
            if (stance_textline_num(&r, 1, what[i], val + i)) goto fail;
            if (val[i] < 0.0 || ((i == 0 || i == 5) && !(val[i] > 0.0))) {
                stance_textline_fail(&r, "%s: expected a value %s 0, got %s", kw, (i == 0 || i == 5) ? ">" : ">=", r.tok[1]);
                goto fail;
            }
            seen[i] = r.line;
        } else if (strcmp(kw, "mesh") == 0) {
            if (stance_textline_arity(&r, 1, "FILE")) goto fail;
            if (nmesh >= STANCE_CONTACT_MAX_MESH) {
                stance_textline_fail(&r, "mesh: too many meshes (%d max)", STANCE_CONTACT_MAX_MESH);
                goto fail;
            }
            if (stance_mesh_sibling_path(mfile[nmesh], CT_PATHBUF, path, r.tok[1])) {
                stance_textline_fail(&r, "mesh: path too long");
                goto fail;
            }
            mline[nmesh++] = r.line;
        } else {
            stance_textline_fail(&r, "unknown keyword \"%s\" (expected stiffness, dissipation, static_friction, dynamic_friction, viscous_friction, transition_velocity or mesh)", kw);
            goto fail;
        }
    }
    if (rc < 0) goto fail;
    for (i = 0; i < 6; i++)
        if (!seen[i]) { stance_textline_fail(&r, "end of file: expected a %s line", nm[i]); goto fail; }
    if (nmesh == 0) {
        stance_textline_fail(&r, "end of file: expected at least one mesh line");
        goto fail;
    }
    c = malloc(sizeof *c);
    if (!c) { stance_err_set(err, errlen, "%s: out of memory", path); goto fail; }
    c->par.stiffness = val[0];
    c->par.dissipation = val[1];
    c->par.static_friction = val[2];
    c->par.dynamic_friction = val[3];
    c->par.viscous_friction = val[4];
    c->par.transition_velocity = val[5];
    c->nmesh = nmesh;
    for (i = 0; i < nmesh; i++) {
        int j;
        if (stance_mesh_load(mfile[i], &c->mesh[i], err, errlen)) {
            char tmp[STANCE_ERR_MAX];
            snprintf(tmp, sizeof tmp, "%s", err ? err : "");
            stance_textline_fail_at(&r, mline[i], "mesh: %s", tmp);
            free(c);
            goto fail;
        }
        for (j = 0; j < i; j++)
            if (strcmp(c->mesh[j].name, c->mesh[i].name) == 0) {
                stance_textline_fail_at(&r, mline[i], "mesh: duplicate mesh name \"%s\" "
                                  "(also at line %d)", c->mesh[i].name, mline[j]);
                free(c);
                goto fail;
            }
    }
    stance_textline_close(&r);
    return c;
fail:
    stance_textline_close(&r);
    return NULL;
}

void stance_contact_free(stance_contact *c)
{
    free(c);
}

/* ------------------------------------------------------------------ the force */

/* per-call constants and accumulators */
typedef struct {
    const stance_contact_params *par;
    const double *R, *p, *w, *v;
    double h, vp[3];
    double inv_vt;                /* 1 / transition velocity                             */
    double F[3], M[3];            /* total force; moment about the body origin p        */
    double *dvel, *dpose;         /* derivatives (moment about the ground origin), or NULL */
    stance_contact_stats st;
} ct_call;

/* a = [x]× as a row-major 3x3 (a y = x × y) */
static void skew(const double x[3], double a[9])
{
    a[0] = 0;     a[1] = -x[2]; a[2] = x[1];
    a[3] = x[2];  a[4] = 0;     a[5] = -x[0];
    a[6] = -x[1]; a[7] = x[0];  a[8] = 0;
}

/* friction coefficient G = g(v_s)/v_s with g the bracket of the law, and dG/dv_s;
 * continuous at v_s = 0, where G = (2 mu_s - mu_d)/v_t */
static void fric_G(const stance_contact_params *par, double vs, double *G, double *dG)
{
    double vt = par->transition_velocity, del = par->static_friction - par->dynamic_friction;
    double vr = vs / vt, q = 1.0 + vr * vr;
    if (vr <= 1.0) {
        *G = (par->dynamic_friction + 2.0 * del / q) / vt;
        *dG = -4.0 * del * vr / (vt * vt * q * q);
    } else {
        double g = par->dynamic_friction + 2.0 * del / q;
        double dg = -4.0 * del * vr / (vt * q * q);
        *G = g / vs;
        *dG = dg / vs - g / (vs * vs);
    }
}

/* derivative of one active face's force Fv (applied at q) into the accumulators.
 * Jv: d vrel / d x (3x6) for the input x; Dd: d depth / d x (1x6); Dq: d q / d x (3x6) */
static void face_deriv(const ct_call *c, double kA, double d, double a, double vs,
                       const double vrel[3], const double q[3], const double Fv[3],
                       const double Jv[18], const double Dd[6], const double *Dq, double *out)
{
    const stance_contact_params *par = c->par;
    double G, dG, phi[2], Dphi[4], t = par->viscous_friction;
    int j;
    fric_G(par, vs, &G, &dG);
    /* phi(vt) = (G + mu_v) vt, Dphi = (G + mu_v) I + G' vt vt^T / vs */
    phi[0] = (vs != 0.0 ? (G + t) : 0.0) * vrel[0];
    phi[1] = (vs != 0.0 ? (G + t) : 0.0) * vrel[2];
    Dphi[0] = Dphi[3] = G + t;
    Dphi[1] = Dphi[2] = 0.0;
    if (vs != 0.0) {
        double s = dG / vs;
        Dphi[0] += s * vrel[0] * vrel[0];
        Dphi[1] += s * vrel[0] * vrel[2];
        Dphi[2] += s * vrel[2] * vrel[0];
        Dphi[3] += s * vrel[2] * vrel[2];
    }
    for (j = 0; j < 6; j++) {
        double df = kA * (Dd[j] * a + d * par->dissipation * Jv[6 + j]);
        double dF[3], dq[3], m1[3], m2[3];
        dF[1] = df;
        dF[0] = phi[0] * df + kA * d * a * (Dphi[0] * Jv[j] + Dphi[1] * Jv[12 + j]);
        dF[2] = phi[1] * df + kA * d * a * (Dphi[2] * Jv[j] + Dphi[3] * Jv[12 + j]);
        stm_v3_cross(q, dF, m2);
        if (Dq) {
            dq[0] = Dq[j]; dq[1] = Dq[6 + j]; dq[2] = Dq[12 + j];
            stm_v3_cross(dq, Fv, m1);
        } else {
            m1[0] = m1[1] = m1[2] = 0.0;
        }
        out[j] += m1[0] + m2[0];
        out[6 + j] += m1[1] + m2[1];
        out[12 + j] += m1[2] + m2[2];
        out[18 + j] += dF[0];
        out[24 + j] += dF[1];
        out[30 + j] += dF[2];
    }
}

/* the derivatives of a pushing face's force (face_block's values of the face) */
static void face_derivs(ct_call *c, const double r[3], const double u[3], const double vrel[3],
                        double d, double vs, double kA, const double Fv[3])
{
    const double *p = c->p, *w = c->w;
    const stance_contact_params *par = c->par;
    double q[3], a = 1.0 + par->dissipation * vrel[1];
    double Jv[18], Dd[6], Dq[18], S[9];
    int i, j;
    q[0] = p[0] + r[0];
    q[1] = c->h;
    q[2] = p[2] + r[2];
    if (c->dvel) {
        /* vrel = vp - v0 - w × u: d/dw = [u]×, d/dv0 = -I; depth and q fixed */
        skew(u, S);
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++) {
                Jv[6 * i + j] = S[3 * i + j];
                Jv[6 * i + 3 + j] = (i == j) ? -1.0 : 0.0;
            }
        for (j = 0; j < 6; j++) Dd[j] = 0.0;
        face_deriv(c, kA, d, a, vs, vrel, q, Fv, Jv, Dd, NULL, c->dvel);
    }
    if (c->dpose) {
        /* dr = theta × r = -[r]× theta; dx = dr + dp; d = h - x_y;
         * q = (x_x, h, x_z); u = q - p: du = (dr_x, -dp_y, dr_z); dvrel = -w × du */
        double Du[18], W[9];
        skew(r, S);
        for (j = 0; j < 18; j++) Du[j] = Dq[j] = 0.0;
        for (j = 0; j < 3; j++) {
            Dq[j] = -S[j];            Dq[3 + j] = (j == 0) ? 1.0 : 0.0;
            Dq[12 + j] = -S[6 + j];   Dq[15 + j] = (j == 2) ? 1.0 : 0.0;
            Du[j] = -S[j];
            Du[12 + j] = -S[6 + j];
            Dd[j] = S[3 + j];
            Dd[3 + j] = (j == 1) ? -1.0 : 0.0;
        }
        Du[6 + 4] = -1.0;
        skew(w, W);
        for (i = 0; i < 3; i++)
            for (j = 0; j < 6; j++)
                Jv[6 * i + j] = -(W[3 * i] * Du[j] + W[3 * i + 1] * Du[6 + j] + W[3 * i + 2] * Du[12 + j]);
        face_deriv(c, kA, d, a, vs, vrel, q, Fv, Jv, Dd, Dq, c->dpose);
    }
}

/* faces per block of the face kernel */
#define CT_BLOCK 64

/* the faces in contact, gathered in tree order, a block at a time: their centroids and
 * areas, then the face kernel's values, face j of the block in slot j */
typedef struct {
    int n;                        /* faces in the block                                  */
    double cx[CT_BLOCK], cy[CT_BLOCK], cz[CT_BLOCK];   /* centroid, body coordinates     */
    double area[CT_BLOCK];
    double r[3][CT_BLOCK];        /* centroid relative to p (ground axes)                */
    double vrel[3][CT_BLOCK];     /* floor velocity relative to the body's at q          */
    double d[CT_BLOCK];           /* depth                                               */
    double kA[CT_BLOCK];          /* the spring's k A                                    */
    double vs[CT_BLOCK];          /* slip speed                                          */
    double Fv[3][CT_BLOCK];       /* force at q (the face pushes if Fv[1] > 0); x and z
                                     are the friction's, to be taken only if vs != 0 (else
                                     0: see face_block)                                  */
    double mom[3][CT_BLOCK];      /* its moment about p: u × Fv                         */
} ct_block;

/* the forces of the block's faces, each on its own (a loop the compiler may run on
 * several faces at once; nothing is summed here). A face: centroid in ground relative
 * to p, r = R cb; depth d = h - (r_y + p_y); contact point q = the centroid projected on
 * the floor, u = q - p = (r_x, h - p_y, r_z); vrel = v_floor - (v + w × u); the normal
 * force f = k A d (1 + c_d vrel_y); friction along the slip (vrel_x, vrel_z) if the slip
 * speed vs is not 0. A face that does not push (f not > 0) gets values that
 * block_sums never reads. */
static inline void face_block(const ct_call *c, ct_block *b, const int keep)
{
    const stance_contact_params *par = c->par;
    const double *R = c->R, *w = c->w;
    const double R0 = R[0], R1 = R[1], R2 = R[2], R3 = R[3], R4 = R[4], R5 = R[5];
    const double R6 = R[6], R7 = R[7], R8 = R[8];
    const double h = c->h, p1 = c->p[1], u1 = h - p1, w0 = w[0], w1 = w[1], w2 = w[2];
    const double v0 = c->v[0], v1 = c->v[1], v2 = c->v[2];
    const double vp0 = c->vp[0], vp1 = c->vp[1], vp2 = c->vp[2], inv_vt = c->inv_vt;
    const double stiff = par->stiffness, diss = par->dissipation, mud = par->dynamic_friction;
    const double dmu2 = 2.0 * (par->static_friction - par->dynamic_friction);
    const double muv = par->viscous_friction;
    const int nf = b->n;
    int j;
    for (j = 0; j < nf; j++) {
        double x = b->cx[j], y = b->cy[j], z = b->cz[j];
        double r0 = R0 * x + R1 * y + R2 * z;
        double r1 = R3 * x + R4 * y + R5 * z;
        double r2 = R6 * x + R7 * y + R8 * z;
        double d = h - (r1 + p1);
        /* w × u, u = (r0, u1, r2) */
        double wu0 = w1 * r2 - w2 * u1, wu1 = w2 * r0 - w0 * r2, wu2 = w0 * u1 - w1 * r0;
        double e0 = vp0 - (v0 + wu0), e1 = vp1 - (v1 + wu1), e2 = vp2 - (v2 + wu2);
        double kA = stiff * b->area[j];
        double f = kA * d * (1.0 + diss * e1);
        double vs = sqrt(e0 * e0 + e2 * e2);
        double vr = vs * inv_vt;
        double g = (vr < 1.0 ? vr : 1.0) * (mud + dmu2 / (1.0 + vr * vr));
        double ff = f * (g + muv * vs) / vs, t0 = ff * e0, t2 = ff * e2;
        /* the friction kept in Fv whatever vs (the reader chooses it or 0): so it is
         * computed for every face, and the choice below is a choice of values, which
         * the compiler can make on several faces at once */
        double F0 = vs != 0.0 ? t0 : 0.0, F2 = vs != 0.0 ? t2 : 0.0;
        if (keep) {
            b->r[0][j] = r0; b->r[1][j] = r1; b->r[2][j] = r2;
            b->vrel[0][j] = e0; b->vrel[1][j] = e1; b->vrel[2][j] = e2;
            b->d[j] = d;
            b->kA[j] = kA;
        }
        b->vs[j] = vs;
        b->Fv[0][j] = t0; b->Fv[1][j] = f; b->Fv[2][j] = t2;
        /* u × Fv */
        b->mom[0][j] = u1 * F2 - r2 * f;
        b->mom[1][j] = r2 * F0 - r0 * F2;
        b->mom[2][j] = r0 * f - u1 * F0;
    }
}

/* the block's faces into the sums, face after face in tree order (the sums kept in
 * locals over the loop), then their derivatives if wanted (in the same order, into
 * their own sums); the block is emptied */
static void block_sums(ct_call *c, ct_block *b)
{
    double F0 = c->F[0], F1 = c->F[1], F2 = c->F[2], M0 = c->M[0], M1 = c->M[1], M2 = c->M[2];
    int nactive = 0, j;
    if (c->dvel || c->dpose) face_block(c, b, 1);
    else face_block(c, b, 0);
    for (j = 0; j < b->n; j++) {
        double vs = b->vs[j];
        if (!(b->Fv[1][j] > 0.0)) continue;
        nactive++;
        F0 += vs != 0.0 ? b->Fv[0][j] : 0.0;
        F1 += b->Fv[1][j];
        F2 += vs != 0.0 ? b->Fv[2][j] : 0.0;
        M0 += b->mom[0][j];
        M1 += b->mom[1][j];
        M2 += b->mom[2][j];
    }
    c->F[0] = F0; c->F[1] = F1; c->F[2] = F2;
    c->M[0] = M0; c->M[1] = M1; c->M[2] = M2;
    c->st.contact += b->n;
    c->st.active += nactive;
    if (c->dvel || c->dpose)
        for (j = 0; j < b->n; j++) {
            double r[3], u[3], vrel[3], Fv[3], vs = b->vs[j];
            if (!(b->Fv[1][j] > 0.0)) continue;
            r[0] = u[0] = b->r[0][j]; r[1] = b->r[1][j]; r[2] = u[2] = b->r[2][j];
            u[1] = c->h - c->p[1];
            vrel[0] = b->vrel[0][j]; vrel[1] = b->vrel[1][j]; vrel[2] = b->vrel[2][j];
            Fv[0] = vs != 0.0 ? b->Fv[0][j] : 0.0;
            Fv[1] = b->Fv[1][j];
            Fv[2] = vs != 0.0 ? b->Fv[2][j] : 0.0;
            face_derivs(c, r, u, vrel, b->d[j], vs, b->kA[j], Fv);
        }
    b->n = 0;
}

/* from face k of the mesh (tree order) up to f1, while the block has room: the faces
 * whose centroid is below the floor (depth h - (r_y + p_y) > 0, r_y as face_block
 * computes it) into the block. Every face is written to the block's next slot, which
 * only a face in contact keeps. Returns the face it stopped at. */
static int gather(const ct_call *c, const stance_mesh *mesh, int k, int f1, ct_block *b)
{
    const double R3 = c->R[3], R4 = c->R[4], R5 = c->R[5], h = c->h, p1 = c->p[1];
    int n = b->n;
    for (; k < f1 && n < CT_BLOCK; k++) {
        double x = mesh->ord_cx[k], y = mesh->ord_cy[k], z = mesh->ord_cz[k];
        double d = h - ((R3 * x + R4 * y + R5 * z) + p1);
        b->cx[n] = x;
        b->cy[n] = y;
        b->cz[n] = z;
        b->area[n] = mesh->ord_area[k];
        n += d > 0.0;
    }
    b->n = n;
    return k;
}

/* faces [f0, f1) of the mesh (tree order) into the block, the block summed whenever
 * it is full */
static void faces(ct_call *c, const stance_mesh *mesh, int f0, int f1, ct_block *b)
{
    int k = f0;
    while (k < f1) {
        k = gather(c, mesh, k, f1, b);
        if (b->n == CT_BLOCK) block_sums(c, b);
    }
    c->st.tested += f1 - f0;
}

static int state_finite(const stance_body_state *b, const stance_plane *pl)
{
    int i;
    for (i = 0; i < 9; i++) if (!isfinite(b->R[i])) return 0;
    for (i = 0; i < 3; i++)
        if (!isfinite(b->p[i]) || !isfinite(b->w[i]) || !isfinite(b->v[i])
            || !isfinite(pl->pos[i]) || !isfinite(pl->vel[i])) return 0;
    return 1;
}

static void run(const stance_mesh *mesh, const stance_contact_params *par,
                const stance_body_state *b, const stance_plane *pl, int cull,
                double wrench[6], double *dvel, double *dpose, stance_contact_stats *st)
{
    ct_call c;
    ct_block blk;
    int i, k;
    memset(&c, 0, sizeof c);
    blk.n = 0;
    c.par = par;
    c.R = b->R; c.p = b->p; c.w = b->w; c.v = b->v;
    c.h = pl->pos[1];
    c.inv_vt = 1.0 / par->transition_velocity;
    c.vp[0] = pl->vel[0]; c.vp[1] = pl->vel[1]; c.vp[2] = pl->vel[2];
    c.dvel = dvel;
    c.dpose = dpose;
    if (dvel) for (k = 0; k < 36; k++) dvel[k] = 0.0;
    if (dpose) for (k = 0; k < 36; k++) dpose[k] = 0.0;
    if (!state_finite(b, pl)) {
        for (k = 0; k < 6; k++) wrench[k] = NAN;
        if (st) memset(st, 0, sizeof *st);
        return;
    }
    if (!cull) {
        faces(&c, mesh, 0, mesh->nface, &blk);
    } else {
        /* heights in ground of body points x: y = n . x + p_y, n = row 1 of R */
        const double *R = b->R;
        double s = sqrt(R[3] * R[3] + R[4] * R[4] + R[5] * R[5]);
        double rmax = fmax(fabs(R[3]), fmax(fabs(R[4]), fabs(R[5])));
        double margin = CULL_REL * (3.0 * rmax * mesh->extent + fabs(b->p[1]) + fabs(c.h));
        double sr = s * (1.0 + CULL_REL);
        double a0 = fabs(R[3]) * (1.0 + CULL_REL), a1 = fabs(R[4]) * (1.0 + CULL_REL);
        double a2 = fabs(R[5]) * (1.0 + CULL_REL);
        i = 0;
        while (i < mesh->nnode) {
            const double *nc = mesh->node_cen[i], *hb = mesh->node_half[i];
            double y = R[3] * nc[0] + R[4] * nc[1] + R[5] * nc[2] + b->p[1];
            /* half the height span of the node: the smaller of sphere and box bounds */
            double rs = sr * mesh->node_rad[i];
            double rb = a0 * hb[0] + a1 * hb[1] + a2 * hb[2];
            double rr = (rb < rs ? rb : rs) + margin;
            c.st.nodes++;
            if (y - rr >= c.h) {                     /* wholly on or above the floor */
                i = mesh->node_skip[i];
            } else if (mesh->node_leaf[i] || y + rr < c.h) {
                int f0 = mesh->node_first[i];
                faces(&c, mesh, f0, f0 + mesh->node_nface[i], &blk);
                i = mesh->node_skip[i];
            } else {
                i++;
            }
        }
    }
    if (blk.n) block_sums(&c, &blk);
    {
        /* moment about the ground origin: M_p + p × F */
        double pf[3];
        stm_v3_cross(b->p, c.F, pf);
        wrench[0] = c.M[0] + pf[0];
        wrench[1] = c.M[1] + pf[1];
        wrench[2] = c.M[2] + pf[2];
        wrench[3] = c.F[0];
        wrench[4] = c.F[1];
        wrench[5] = c.F[2];
    }
    if (st) *st = c.st;
}

void stance_contact_wrench(const stance_mesh *mesh, const stance_contact_params *par,
                           const stance_body_state *b, const stance_plane *pl,
                           double wrench[6], stance_contact_stats *st)
{
    run(mesh, par, b, pl, 1, wrench, NULL, NULL, st);
}

void stance_contact_wrench_brute(const stance_mesh *mesh, const stance_contact_params *par,
                                 const stance_body_state *b, const stance_plane *pl,
                                 double wrench[6], stance_contact_stats *st)
{
    run(mesh, par, b, pl, 0, wrench, NULL, NULL, st);
}

void stance_contact_wrench_deriv(const stance_mesh *mesh, const stance_contact_params *par,
                                 const stance_body_state *b, const stance_plane *pl,
                                 double wrench[6], double dvel[36], double dpose[36],
                                 stance_contact_stats *st)
{
    run(mesh, par, b, pl, 1, wrench, dvel, dpose, st);
}

int stance_contact_apply(const stance_model *m, const stance_contact *c,
                         const stance_plane *pl, stance_data *d, stance_contact_stats *st)
{
    int body[STANCE_CONTACT_MAX_MESH], i, k;
    stance_contact_stats tot;
    memset(&tot, 0, sizeof tot);
    for (i = 0; i < c->nmesh; i++) {
        body[i] = -1;
        for (k = 1; k < m->nbody; k++)
            if (strcmp(m->body_name[k], c->mesh[i].body) == 0) { body[i] = k; break; }
        if (body[i] < 0) {
            if (st) *st = tot;
            return -1;
        }
    }
    for (i = 0; i < c->nmesh; i++) {
        stance_body_state bs;
        stance_contact_stats s1;
        double wr[6];
        int b = body[i];
        memcpy(bs.R, d->xmat[b], sizeof bs.R);
        memcpy(bs.p, d->xpos[b], sizeof bs.p);
        stm_m3_mulv(d->xmat[b], d->v[b], bs.w);
        stm_m3_mulv(d->xmat[b], d->v[b] + 3, bs.v);
        stance_contact_wrench(&c->mesh[i], &c->par, &bs, pl, wr, &s1);
        for (k = 0; k < 6; k++) d->fext[b][k] += wr[k];
        if (!isfinite(wr[0]) || !isfinite(wr[4])) d->warning |= STANCE_WARN_NONFINITE;
        tot.nodes += s1.nodes;
        tot.tested += s1.tested;
        tot.contact += s1.contact;
        tot.active += s1.active;
    }
    if (st) *st = tot;
    return 0;
}
