/* stance — bushing forces (include/stance/dynamics/bushing.h for the law). */
#include "stance/dynamics/bushing.h"

#include <math.h>

#include "stance/math/expr.h"
#include "stance/math/spatial.h"

/* the two frames in ground: rotations, origins, and each origin's offset from its body's
 * origin (ground coords) */
typedef struct {
    double R_GF[9], R_GM[9], p_GF[3], p_GM[3], r1[3], r2[3];
} bush_frames;

static void frames(const stance_model *m, const stance_data *d, int k, bush_frames *f)
{
    const int b1 = m->bush_body[k][0], b2 = m->bush_body[k][1];
    int i;
    stm_m3_mul(d->xmat[b1], m->bush_rot[k][0], f->R_GF);
    stm_m3_mul(d->xmat[b2], m->bush_rot[k][1], f->R_GM);
    stm_m3_mulv(d->xmat[b1], m->bush_pos[k][0], f->r1);
    stm_m3_mulv(d->xmat[b2], m->bush_pos[k][1], f->r2);
    for (i = 0; i < 3; i++) {
        f->p_GF[i] = d->xpos[b1][i] + f->r1[i];
        f->p_GM[i] = d->xpos[b2][i] + f->r2[i];
    }
}

/* N(q), row-major: the angle rates of body-fixed X-Y-Z angles q[0..2] from the angular
 * velocity in the rotated (M) frame */
static void n_matrix(const double q[3], double N[9])
{
    const double sb = sin(q[1]), cb = cos(q[1]), sc = sin(q[2]), cc = cos(q[2]);
    N[0] = cc / cb;       N[1] = -sc / cb;      N[2] = 0.0;
    N[3] = sc;            N[4] = cc;            N[5] = 0.0;
    N[6] = -sb * cc / cb; N[7] = sb * sc / cb;  N[8] = 1.0;
}

static void deflection(const stance_model *m, const stance_data *d, int k,
                       const bush_frames *f, double q[6], double qd[6])
{
    const int b1 = m->bush_body[k][0], b2 = m->bush_body[k][1];
    double R_FM[9], dp[3], w1[3], w2[3], v1[3], v2[3], t[3], dw[3], dv[3], wM[3], N[9];
    int i;
    stm_m3_tmul(f->R_GF, f->R_GM, R_FM);
    stance_rot_to_xyz(R_FM, q);
    for (i = 0; i < 3; i++) dp[i] = f->p_GM[i] - f->p_GF[i];
    stm_m3_tmulv(f->R_GF, dp, q + 3);
    /* velocities of the frames' origins and angular velocities, ground coords */
    stm_m3_mulv(d->xmat[b1], d->v[b1], w1);
    stm_m3_mulv(d->xmat[b1], d->v[b1] + 3, v1);
    stm_m3_mulv(d->xmat[b2], d->v[b2], w2);
    stm_m3_mulv(d->xmat[b2], d->v[b2] + 3, v2);
    stm_v3_cross(w1, f->r1, t);
    for (i = 0; i < 3; i++) v1[i] += t[i];
    stm_v3_cross(w2, f->r2, t);
    for (i = 0; i < 3; i++) v2[i] += t[i];
    /* relative motion of M in F: the origin's rate taken in F (less w1 x dp) */
    stm_v3_cross(w1, dp, t);
    for (i = 0; i < 3; i++) {
        dw[i] = w2[i] - w1[i];
        dv[i] = v2[i] - v1[i] - t[i];
    }
    stm_m3_tmulv(f->R_GM, dw, wM);
    n_matrix(q, N);
    stm_m3_mulv(N, wM, qd);
    stm_m3_tmulv(f->R_GF, dv, qd + 3);
}

void stance_bushing_deflection(const stance_model *m, const stance_data *d, int k,
                               double q[6], double qd[6])
{
    bush_frames f;
    frames(m, d, k, &f);
    deflection(m, d, k, &f, q, qd);
}

void stance_bushing_gen_force(const stance_model *m, int k, const double q[6],
                              const double qd[6], double f[6])
{
    int i;
    if (m->bush_type[k] == STANCE_BUSH_LINEAR) {
        for (i = 0; i < 6; i++) f[i] = -(m->bush_k[k][i] * q[i] + m->bush_c[k][i] * qd[i]);
        return;
    }
    for (i = 0; i < 6; i++) {
        int a = m->bush_exadr[k][i];
        double e = stance_expr_eval(m->exop_code + a, m->exop_val + a, m->bush_exlen[k][i], q);
        f[i] = -(e + m->bush_c[k][i] * qd[i]);
    }
}

void stance_bushings_apply(const stance_model *m, stance_data *d)
{
    int k, i;
    for (k = 0; k < m->nbush; k++) {
        const int b1 = m->bush_body[k][0], b2 = m->bush_body[k][1];
        bush_frames fr;
        double q[6], qd[6], g[6], N[9], mM[3], mG[3], fG[3], n[3];
        frames(m, d, k, &fr);
        deflection(m, d, k, &fr, q, qd);
        stance_bushing_gen_force(m, k, q, qd, g);
        /* the moment on M: N^T times the angle components, M coords, then ground */
        n_matrix(q, N);
        stm_m3_tmulv(N, g, mM);
        stm_m3_mulv(fr.R_GM, mM, mG);
        /* the force at M's origin, from F coords; its moment about the ground origin */
        stm_m3_mulv(fr.R_GF, g + 3, fG);
        stm_v3_cross(fr.p_GM, fG, n);
        for (i = 0; i < 3; i++) {
            n[i] += mG[i];
            if (b2 > 0) {
                d->fext[b2][i] += n[i];
                d->fext[b2][3 + i] += fG[i];
            }
            if (b1 > 0) {
                d->fext[b1][i] -= n[i];
                d->fext[b1][3 + i] -= fG[i];
            }
        }
    }
}

double stance_bushings_energy(const stance_model *m, const stance_data *d)
{
    double e = 0.0;
    int k, i;
    for (k = 0; k < m->nbush; k++) {
        double q[6], qd[6];
        if (m->bush_type[k] != STANCE_BUSH_LINEAR) continue;
        stance_bushing_deflection(m, d, k, q, qd);
        for (i = 0; i < 6; i++) e += 0.5 * m->bush_k[k][i] * q[i] * q[i];
    }
    return e;
}
