/* stance — spatial algebra pieces too large to inline (include/stance/math/spatial.h). */
#include "stance/math/spatial.h"

#include <math.h>

void stance_rot_axis_angle(const double u[3], double angle, double R[9])
{
    double c = cos(angle), s = sin(angle), t = 1.0 - c;
    double x = u[0], y = u[1], z = u[2];
    R[0] = t * x * x + c;     R[1] = t * x * y - s * z; R[2] = t * x * z + s * y;
    R[3] = t * x * y + s * z; R[4] = t * y * y + c;     R[5] = t * y * z - s * x;
    R[6] = t * x * z - s * y; R[7] = t * y * z + s * x; R[8] = t * z * z + c;
}

void stance_rot_xyz(const double ang[3], double R[9])
{
    double ca = cos(ang[0]), sa = sin(ang[0]);
    double cb = cos(ang[1]), sb = sin(ang[1]);
    double cc = cos(ang[2]), sc = sin(ang[2]);
    /* Rx(a) Ry(b) Rz(c) */
    R[0] = cb * cc;                 R[1] = -cb * sc;                R[2] = sb;
    R[3] = sa * sb * cc + ca * sc;  R[4] = -sa * sb * sc + ca * cc; R[5] = -sa * cb;
    R[6] = -ca * sb * cc + sa * sc; R[7] = ca * sb * sc + sa * cc;  R[8] = ca * cb;
}

void stance_rot_to_xyz(const double R[9], double ang[3])
{
    /* R = Rx(a) Ry(b) Rz(c): R02 = sin b, R12 = -sin a cos b, R22 = cos a cos b,
     * R01 = -cos b sin c, R00 = cos b cos c */
    double s = R[2];
    if (s > 1.0) s = 1.0;
    if (s < -1.0) s = -1.0;
    ang[1] = asin(s);
    if (fabs(s) < 1.0 - 1e-12) {
        ang[0] = atan2(-R[5], R[8]);
        ang[2] = atan2(-R[1], R[0]);
    } else {
        /* gimbal lock: put the whole rotation about X, c = 0 */
        ang[0] = atan2(R[7], R[4]);
        ang[2] = 0.0;
    }
}

void stm_sp_inertia(double mass, const double c[3], const double Ic[9], double I[36])
{
    /* C = c×; the rotational block about the origin is Ic - m C C (parallel axes) */
    double C[9] = { 0, -c[2], c[1], c[2], 0, -c[0], -c[1], c[0], 0 };
    double CC[9];
    int i, j;
    stm_m3_mul(C, C, CC);
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            I[6 * i + j] = Ic[3 * i + j] - mass * CC[3 * i + j];
            I[6 * i + 3 + j] = mass * C[3 * i + j];
            I[6 * (3 + i) + j] = -mass * C[3 * i + j];
            I[6 * (3 + i) + 3 + j] = (i == j) ? mass : 0.0;
        }
}

/* 3x3 block (bi, bj) of a row-major 6x6 matrix */
static inline void block_get(const double *M, int bi, int bj, double B[9])
{
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) B[3 * i + j] = M[6 * (3 * bi + i) + 3 * bj + j];
}

static inline void block_add(double *M, int bi, int bj, const double B[9])
{
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) M[6 * (3 * bi + i) + 3 * bj + j] += B[3 * i + j];
}

/* P = rx Q (rx = r×), column by column: r × q_j */
static inline void cross_cols(const double r[3], const double Q[9], double P[9])
{
    int j;
    for (j = 0; j < 3; j++) {
        double q[3] = { Q[j], Q[3 + j], Q[6 + j] }, p[3];
        stm_v3_cross(r, q, p);
        P[j] = p[0]; P[3 + j] = p[1]; P[6 + j] = p[2];
    }
}

void stm_sp_inertia_to_parent(const double E[9], const double r[3], const double Ia[36], double out[36])
{
    /* X = [E 0; -E r× E]. With Ia = [A B; B^T C], first rotate the blocks to parent
     * axes (A' = E^T A E, ...), then shift the origin by r:
     *   X^T Ia X = [A' - B' r× + r× B'^T - r× C' r×,  B' + r× C';  B'^T - C' r×,  C'] */
    double A[9], B[9], C[9], T[9], Ap[9], Bp[9], Cp[9], rC[9], rCr[9], Br[9], rBt[9], Bt[9], o[9];
    int i, j;
    block_get(Ia, 0, 0, A);
    block_get(Ia, 0, 1, B);
    block_get(Ia, 1, 1, C);
    stm_m3_tmul(E, A, T); stm_m3_mul(T, E, Ap);
    stm_m3_tmul(E, B, T); stm_m3_mul(T, E, Bp);
    stm_m3_tmul(E, C, T); stm_m3_mul(T, E, Cp);
    cross_cols(r, Cp, rC);                          /* r× C'              */
    for (i = 0; i < 3; i++)                          /* (r× C') r× = -(r× (r× C')^T)^T */
        for (j = 0; j < 3; j++) T[3 * i + j] = rC[3 * j + i];
    cross_cols(r, T, o);
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) rCr[3 * i + j] = -o[3 * j + i];
    for (i = 0; i < 3; i++)                          /* B' r× = -(r× B'^T)^T */
        for (j = 0; j < 3; j++) Bt[3 * i + j] = Bp[3 * j + i];
    cross_cols(r, Bt, rBt);                         /* r× B'^T            */
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) Br[3 * i + j] = -rBt[3 * j + i];
    for (i = 0; i < 9; i++) o[i] = Ap[i] - Br[i] + rBt[i] - rCr[i];
    block_add(out, 0, 0, o);
    for (i = 0; i < 9; i++) o[i] = Bp[i] + rC[i];
    block_add(out, 0, 1, o);
    /* lower-left = (upper-right)^T by symmetry of the result */
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) T[3 * i + j] = Bp[3 * j + i] + rC[3 * j + i];
    block_add(out, 1, 0, T);
    block_add(out, 1, 1, Cp);
}
