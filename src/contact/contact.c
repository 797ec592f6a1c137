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
 * same non-zero terms in the same order and agree bit for bit. */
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

/* one face's force, centroid cb (body coords), area A: 0 if the centroid is not below
 * the floor, 1 if it is but the force is not positive, 2 if the face pushes; then Fv
 * is its force at the contact point q = p + u (u = the centroid projected on the
 * floor, minus p), r the centroid relative to p, vrel the floor's velocity relative to
 * the body's at q, vs the slip speed, kA and d the spring's k A and depth */
static inline int face_kernel(const ct_call *c, const double cb[3], double A, double r[3],
                              double u[3], double vrel[3], double *d_out, double *vs_out,
                              double *kA_out, double Fv[3])
{
    const double *R = c->R, *p = c->p, *w = c->w;
    const stance_contact_params *par = c->par;
    double wu[3], d, vn, f, vs, kA;
    r[1] = R[3] * cb[0] + R[4] * cb[1] + R[5] * cb[2];
    d = c->h - (r[1] + p[1]);
    if (!(d > 0.0)) return 0;
    r[0] = R[0] * cb[0] + R[1] * cb[1] + R[2] * cb[2];
    r[2] = R[6] * cb[0] + R[7] * cb[1] + R[8] * cb[2];
    /* contact point q = centroid projected on the floor; u = q - p */
    u[0] = r[0];
    u[1] = c->h - p[1];
    u[2] = r[2];
    stm_v3_cross(w, u, wu);
    vrel[0] = c->vp[0] - (c->v[0] + wu[0]);
    vrel[1] = c->vp[1] - (c->v[1] + wu[1]);
    vrel[2] = c->vp[2] - (c->v[2] + wu[2]);
    vn = vrel[1];
    kA = par->stiffness * A;
    f = kA * d * (1.0 + par->dissipation * vn);
    if (!(f > 0.0)) return 1;
    Fv[0] = 0.0;
    Fv[1] = f;
    Fv[2] = 0.0;
    vs = sqrt(vrel[0] * vrel[0] + vrel[2] * vrel[2]);
    if (vs != 0.0) {
        double vr = vs * c->inv_vt;
        double g = (vr < 1.0 ? vr : 1.0)
                   * (par->dynamic_friction
                      + 2.0 * (par->static_friction - par->dynamic_friction) / (1.0 + vr * vr));
        double ff = f * (g + par->viscous_friction * vs) / vs;
        Fv[0] = ff * vrel[0];
        Fv[2] = ff * vrel[2];
    }
    *d_out = d;
    *vs_out = vs;
    *kA_out = kA;
    return 2;
}

/* the derivatives of a pushing face's force (face_kernel's outputs) */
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

/* faces [f0, f1) of the mesh (tree order) into the sums (kept in locals over the loop,
 * the kernel inlined: its one call) */
static void faces(ct_call *c, const stance_mesh *mesh, int f0, int f1)
{
    const int deriv = c->dvel || c->dpose;
    double r[3], u[3], vrel[3], d, vs, kA, Fv[3], m[3];
    double F0 = c->F[0], F1 = c->F[1], F2 = c->F[2], M0 = c->M[0], M1 = c->M[1], M2 = c->M[2];
    int ncontact = 0, nactive = 0;
    int k, z;
    for (k = f0; k < f1; k++) {
        z = face_kernel(c, mesh->ord_cen[k], mesh->ord_area[k], r, u, vrel, &d, &vs, &kA, Fv);
        if (z == 0) continue;
        ncontact++;
        if (z == 1) continue;
        nactive++;
        F0 += Fv[0];
        F1 += Fv[1];
        F2 += Fv[2];
        stm_v3_cross(u, Fv, m);
        M0 += m[0];
        M1 += m[1];
        M2 += m[2];
        if (deriv) face_derivs(c, r, u, vrel, d, vs, kA, Fv);
    }
    c->F[0] = F0; c->F[1] = F1; c->F[2] = F2;
    c->M[0] = M0; c->M[1] = M1; c->M[2] = M2;
    c->st.tested += f1 - f0;
    c->st.contact += ncontact;
    c->st.active += nactive;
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
    int i, k;
    memset(&c, 0, sizeof c);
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
        faces(&c, mesh, 0, mesh->nface);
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
                faces(&c, mesh, f0, f0 + mesh->node_nface[i]);
                i = mesh->node_skip[i];
            } else {
                i++;
            }
        }
    }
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
