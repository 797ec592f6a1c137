/* stance — foot–floor contact: a triangle mesh fixed to a body against a horizontal
 * floor, with the elastic-foundation law of Simbody's ElasticFoundationForce (as
 * OpenSim 3.3 / 4 use it for ElasticFoundationForce with a ContactMesh and a
 * ContactHalfSpace).
 *
 * The law, per face of area A (one "spring" per face, at the face centroid c):
 *   the face counts only if c is below the floor surface, depth d = h - c_y > 0;
 *   the contact point is q = c projected onto the surface, (c_x, h, c_z);
 *   v = v_floor - v_body(q), the floor's velocity relative to the body's material
 *       point at q; v_n = v_y (> 0 while penetrating further), v_t = (v_x, 0, v_z),
 *       v_s = |v_t|, v_r = v_s / v_trans;
 *   normal force  f = k A d (1 + c_d v_n), applied only when f > 0;
 *   friction of magnitude f [min(v_r, 1) (mu_d + 2 (mu_s - mu_d) / (1 + v_r^2)) + mu_v v_s]
 *       along v_t (i.e. opposing the body's slip over the floor), none when v_s = 0;
 *   the force (friction, f, friction) acts on the body at q.
 * Where this follows Simbody's exact choices, and what differs from a naive reading of
 * the law (which point, which normal, which area), is listed in src/contact/contact.c.
 *
 * Spatial conventions are those of dynamics.h: wrenches are (moment about the ground
 * origin, force) in ground coordinates, the layout of stance_data.fext[b]; body poses
 * map body to ground, v_ground = R v_body + p.
 *
 * The mesh and the parameters are constant once loaded (const, shared by threads); every
 * per-call function writes only to caller-owned outputs, allocates nothing, and keeps no
 * state. File formats: params/README.md, section "Contact". */
#ifndef STANCE_CONTACT_H
#define STANCE_CONTACT_H

#include <stddef.h>

#include "stance/model/model.h"
#include "stance/dynamics/dynamics.h"
#include "stance/contact/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_CONTACT_MAX_MESH 4

/* ElasticFoundationForce parameters (OpenSim names) */
typedef struct stance_contact_params {
    double stiffness;            /* k, N/m^3 (force per area per depth)                 */
    double dissipation;          /* c_d, s/m                                             */
    double static_friction;      /* mu_s                                                 */
    double dynamic_friction;     /* mu_d                                                 */
    double viscous_friction;     /* mu_v, s/m                                            */
    double transition_velocity;  /* v_trans, m/s (> 0)                                   */
} stance_contact_params;

/* A contact set as loaded from a folder: the parameters and the meshes of contact.txt */
typedef struct stance_contact {
    stance_contact_params par;
    int         nmesh;
    stance_mesh mesh[STANCE_CONTACT_MAX_MESH];
} stance_contact;

/* The floor: the plane y = pos[1] with normal +Y, translating with velocity vel. pos is
 * the platform's position in ground (its x and z do not change the force: the floor is
 * unbounded and uniform). */
typedef struct stance_plane {
    double pos[3];               /* a point of the floor surface, ground (m)             */
    double vel[3];               /* velocity of the floor, ground (m/s)                  */
} stance_plane;

/* Pose and velocity of the mesh's body, all in ground coordinates */
typedef struct stance_body_state {
    double R[9];                 /* orientation, row-major, v_ground = R v_body         */
    double p[3];                 /* body origin                                          */
    double w[3];                 /* angular velocity                                     */
    double v[3];                 /* velocity of the body origin                          */
} stance_body_state;

typedef struct stance_contact_stats {
    int nodes;                   /* bounding spheres tested against the floor           */
    int tested;                  /* faces whose depth was computed (not culled)          */
    int contact;                 /* faces with the centroid below the floor (d > 0)      */
    int active;                  /* of those, faces with a positive normal force         */
} stance_contact_stats;

/* ---- loading (allocation and files here only) ---- */

/* Load DIR/contact.txt and the mesh files it names (relative to DIR). Returns a heap
 * contact set (free with stance_contact_free) or NULL with "FILE:LINE: what was
 * expected" in err (STANCE_ERR_MAX bytes hold it for paths of ordinary length). */
stance_contact *stance_contact_load(const char *dir, char *err, size_t errlen);
void            stance_contact_free(stance_contact *c);

/* Check parameter values (finite; k > 0; c_d, mu_s, mu_d, mu_v >= 0; v_trans > 0).
 * Returns 0, or -1 with a message in err. */
int stance_contact_params_check(const stance_contact_params *par, char *err, size_t errlen);

/* ---- per-call force (pure, no allocation) ---- */

/* Contact wrench on the body (moment about the ground origin, force; ground coords):
 * written to wrench (not accumulated). st may be NULL. Faces are culled by the sphere
 * tree; a face is skipped only if its centroid provably lies on or above the floor. */
void stance_contact_wrench(const stance_mesh *mesh, const stance_contact_params *par,
                           const stance_body_state *b, const stance_plane *pl,
                           double wrench[6], stance_contact_stats *st);

/* The same, visiting every face in the same order (no culling): equal bit for bit to
 * stance_contact_wrench. For tests and benchmarks. */
void stance_contact_wrench_brute(const stance_mesh *mesh, const stance_contact_params *par,
                                 const stance_body_state *b, const stance_plane *pl,
                                 double wrench[6], stance_contact_stats *st);

/* The wrench and its derivatives (row-major 6x6, rows = wrench components):
 *   dvel[6*i+j]  = d wrench_i / d (w, v)_j            (body angular velocity, origin velocity)
 *   dpose[6*i+j] = d wrench_i / d (theta, dp)_j       for R -> exp(theta x) R, p -> p + dp
 * (a small rotation about the body origin, in ground axes, and a translation), with w
 * and v held fixed. One-sided at the switches (faces entering contact, f = 0, v_r = 1):
 * the derivative of the branch in force at the given state. dvel or dpose may be NULL. */
void stance_contact_wrench_deriv(const stance_mesh *mesh, const stance_contact_params *par,
                                 const stance_body_state *b, const stance_plane *pl,
                                 double wrench[6], double dvel[36], double dpose[36],
                                 stance_contact_stats *st);

/* For every mesh of c, add its wrench to d->fext of the mesh's body, from the body poses
 * and velocities of stance_kinematics (d->xmat, d->xpos, d->v). st (may be NULL) gets
 * the totals. Returns 0, or -1 if a mesh names a body the model does not have (nothing
 * is added then). */
int stance_contact_apply(const stance_model *m, const stance_contact *c,
                         const stance_plane *pl, stance_data *d, stance_contact_stats *st);

#ifdef __cplusplus
}
#endif

#endif
