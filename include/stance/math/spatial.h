/* stance — spatial (6D) vector algebra, with the names of Featherstone's
 * "Rigid Body Dynamics Algorithms" (2008).
 *
 * Convention, stated once: a spatial vector is [angular; linear].
 *   motion m = [ω; v]  (v: velocity of the body-fixed point at the frame origin)
 *   force  f = [n; f]  (n: moment about the frame origin)
 * A Plücker transform X from frame A to frame B is stored as (E, r): E (3x3, row-major)
 * maps A coordinates to B coordinates and r is B's origin in A coordinates, so
 *   X m   = [E ω; E (v - r × ω)]         (motion, A -> B)
 *   X* f  = [E (n - r × f); E f]          (force,  A -> B)
 *   X^T f = [E^T n + r × E^T f; E^T f]    (force,  B -> A)
 * 6x6 matrices (spatial inertias) are row-major double[36].
 * All functions are pure: no state, safe from any thread.
 *
 * Names: the spatial algebra carries the sub-prefix stm_ ("stance math", as MuJoCo's
 * mju_), then the kind of operand: stm_v3_ 3-vectors, stm_m3_ 3x3 matrices, stm_sp_
 * spatial 6-vectors and 6x6 inertias. Everything else of the project is stance_. */
#ifndef STANCE_SPATIAL_H
#define STANCE_SPATIAL_H

#include <string.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---- 3-vectors and 3x3 matrices ---- */

static inline void stm_v3_cross(const double a[3], const double b[3], double c[3])
{
    double x = a[1] * b[2] - a[2] * b[1];
    double y = a[2] * b[0] - a[0] * b[2];
    double z = a[0] * b[1] - a[1] * b[0];
    c[0] = x; c[1] = y; c[2] = z;
}

static inline double stm_v3_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* y = R x */
static inline void stm_m3_mulv(const double R[9], const double x[3], double y[3])
{
    double a = R[0] * x[0] + R[1] * x[1] + R[2] * x[2];
    double b = R[3] * x[0] + R[4] * x[1] + R[5] * x[2];
    double c = R[6] * x[0] + R[7] * x[1] + R[8] * x[2];
    y[0] = a; y[1] = b; y[2] = c;
}

/* y = R^T x */
static inline void stm_m3_tmulv(const double R[9], const double x[3], double y[3])
{
    double a = R[0] * x[0] + R[3] * x[1] + R[6] * x[2];
    double b = R[1] * x[0] + R[4] * x[1] + R[7] * x[2];
    double c = R[2] * x[0] + R[5] * x[1] + R[8] * x[2];
    y[0] = a; y[1] = b; y[2] = c;
}

/* C = A B (C may not alias A or B) */
static inline void stm_m3_mul(const double A[9], const double B[9], double C[9])
{
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}

/* C = A^T B */
static inline void stm_m3_tmul(const double A[9], const double B[9], double C[9])
{
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            C[3 * i + j] = A[i] * B[j] + A[3 + i] * B[3 + j] + A[6 + i] * B[6 + j];
}

/* C = A B^T */
static inline void stm_m3_mult(const double A[9], const double B[9], double C[9])
{
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            C[3 * i + j] = A[3 * i] * B[3 * j] + A[3 * i + 1] * B[3 * j + 1] + A[3 * i + 2] * B[3 * j + 2];
}

static inline void stm_m3_identity(double R[9])
{
    memset(R, 0, 9 * sizeof(double));
    R[0] = R[4] = R[8] = 1.0;
}

/* rotation by angle about unit axis u (Rodrigues), v_parent = R v_rotated */
void stance_rot_axis_angle(const double u[3], double angle, double R[9]);

/* rotation matrix (row-major, v_parent = R v_local) of X-Y-Z body-fixed angles (rad):
 * R = Rx(ang[0]) Ry(ang[1]) Rz(ang[2]) */
void stance_rot_xyz(const double ang[3], double R[9]);

/* its inverse: the body-fixed X-Y-Z angles (rad) of a rotation matrix (v_ground =
 * R v_body), as OpenSim's BodyKinematics reports them; ang[1] in [-pi/2, pi/2], and at
 * gimbal lock (|sin ang[1]| = 1) the whole rotation about X (ang[2] = 0) */
void stance_rot_to_xyz(const double R[9], double ang[3]);

/* ---- spatial vectors ---- */

/* crossm: c = m × n (motion cross motion), Featherstone's v×. */
static inline void stm_sp_crossm(const double m[6], const double n[6], double c[6])
{
    double w[3], v[3], t[3];
    stm_v3_cross(m, n, w);                 /* ω × ω'                  */
    stm_v3_cross(m, n + 3, v);             /* ω × v'                  */
    stm_v3_cross(m + 3, n, t);             /* v × ω'                  */
    c[0] = w[0]; c[1] = w[1]; c[2] = w[2];
    c[3] = v[0] + t[0]; c[4] = v[1] + t[1]; c[5] = v[2] + t[2];
}

/* crossf: c = m ×* f (motion cross force), Featherstone's v×*. */
static inline void stm_sp_crossf(const double m[6], const double f[6], double c[6])
{
    double n[3], t[3], g[3];
    stm_v3_cross(m, f, n);                 /* ω × n                   */
    stm_v3_cross(m + 3, f + 3, t);         /* v × f                   */
    stm_v3_cross(m, f + 3, g);             /* ω × f                   */
    c[0] = n[0] + t[0]; c[1] = n[1] + t[1]; c[2] = n[2] + t[2];
    c[3] = g[0]; c[4] = g[1]; c[5] = g[2];
}

static inline double stm_sp_dot(const double a[6], const double b[6])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5];
}

/* y = M x for a 6x6 matrix */
static inline void stm_sp_mulv(const double M[36], const double x[6], double y[6])
{
    int i;
    for (i = 0; i < 6; i++)
        y[i] = M[6 * i] * x[0] + M[6 * i + 1] * x[1] + M[6 * i + 2] * x[2]
             + M[6 * i + 3] * x[3] + M[6 * i + 4] * x[4] + M[6 * i + 5] * x[5];
}

/* X m: motion from A to B coordinates */
static inline void stm_sp_xform_motion(const double E[9], const double r[3], const double m[6], double y[6])
{
    double t[3], rw[3];
    stm_v3_cross(r, m, rw);
    t[0] = m[3] - rw[0]; t[1] = m[4] - rw[1]; t[2] = m[5] - rw[2];
    stm_m3_mulv(E, m, y);
    stm_m3_mulv(E, t, y + 3);
}

/* X^-1 m: motion from B to A coordinates */
static inline void stm_sp_xform_motion_inv(const double E[9], const double r[3], const double m[6], double y[6])
{
    double w[3], v[3], rw[3];
    stm_m3_tmulv(E, m, w);
    stm_m3_tmulv(E, m + 3, v);
    stm_v3_cross(r, w, rw);
    y[0] = w[0]; y[1] = w[1]; y[2] = w[2];
    y[3] = v[0] + rw[0]; y[4] = v[1] + rw[1]; y[5] = v[2] + rw[2];
}

/* X* f: force from A to B coordinates */
static inline void stm_sp_xform_force(const double E[9], const double r[3], const double f[6], double y[6])
{
    double t[3], rf[3];
    stm_v3_cross(r, f + 3, rf);
    t[0] = f[0] - rf[0]; t[1] = f[1] - rf[1]; t[2] = f[2] - rf[2];
    stm_m3_mulv(E, t, y);
    stm_m3_mulv(E, f + 3, y + 3);
}

/* X^T f: force from B to A coordinates */
static inline void stm_sp_xform_force_inv(const double E[9], const double r[3], const double f[6], double y[6])
{
    double n[3], g[3], rg[3];
    stm_m3_tmulv(E, f, n);
    stm_m3_tmulv(E, f + 3, g);
    stm_v3_cross(r, g, rg);
    y[0] = n[0] + rg[0]; y[1] = n[1] + rg[1]; y[2] = n[2] + rg[2];
    y[3] = g[0]; y[4] = g[1]; y[5] = g[2];
}

/* Spatial inertia (6x6) about the frame origin of a body of mass m, mass center c and
 * rotational inertia Ic about the mass center (all in the frame's coordinates):
 * [Ic - m c× c×, m c×; -m c×, m 1] */
void stm_sp_inertia(double mass, const double c[3], const double Ic[9], double inertia[36]);

/* Ia_parent += X^T Ia X for X = (E, r): congruence of a 6x6 symmetric matrix from
 * B coordinates to A coordinates, accumulated into out (which may not alias Ia) */
void stm_sp_inertia_to_parent(const double E[9], const double r[3], const double Ia[36], double out[36]);

#ifdef __cplusplus
}
#endif

#endif
