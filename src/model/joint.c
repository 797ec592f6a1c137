/* stance — OpenSim CustomJoint: SpatialTransform of three rotation axes (successive,
 * body-fixed) and three translation axes (in the unrotated parent frame), each a
 * function of at most one coordinate. See include/stance/model/model.h for the frames. */
#include "model/joint.h"

#include "stance/math/spatial.h"
#include "stance/model/function.h"

#include <string.h>

/* the six axis functions of one joint at the coordinates, and what follows from them */
typedef struct {
    double val[6], d1[6], d2[6], rate[6];   /* value, slope, curvature, coordinate rate */
    double RJ[9];                           /* rotation of the joint (R1 R2 R3)         */
    double bax[3][3];                       /* rotation axes carried by the preceding rotations */
} axis_state;

/* value, slope and curvature of each axis function of its coordinate, and the rate */
static void axis_values(const stance_model *m, int b, const double *coord_q,
                        const double *coord_qd, axis_state *A)
{
    int k;
    for (k = 0; k < 6; k++) {
        int c = m->jnt_axis_coord[b][k], f = m->jnt_axis_func[b][k];
        if (f < 0) {                         /* identically zero (unused axis) */
            A->val[k] = A->d1[k] = A->d2[k] = A->rate[k] = 0.0;
        } else if (m->func_type[f] == STANCE_FN_LINEAR && c >= 0) {
            A->val[k] = m->func_a[f] * coord_q[c] + m->func_b[f];
            A->d1[k] = m->func_a[f];
            A->d2[k] = 0.0;
            A->rate[k] = coord_qd[c];
        } else {
            A->val[k] = stance_fn_eval(m, f, c >= 0 ? coord_q[c] : 0.0, &A->d1[k], &A->d2[k]);
            A->rate[k] = (c >= 0) ? coord_qd[c] : 0.0;
        }
    }
}

/* rotation: R1 R2 R3 about axes a1, R1 a2, R1 R2 a3 (a zero angle is the identity: skip
 * the trigonometry, most axes are constant 0) */
static void joint_rotation(const double (*ax)[3], axis_state *A)
{
    /* each product goes where it is wanted, the last one into RJ: no copy of a matrix
     * just stored (the copy's wide loads would wait for the narrow stores) */
    double R1[9], R2[9], R3[9], R12[9];
    double *P1 = (A->val[1] != 0.0 || A->val[2] != 0.0) ? R1 : A->RJ, *P12 = P1;
    int i;
    for (i = 0; i < 3; i++) A->bax[0][i] = ax[0][i];
    if (A->val[0] != 0.0) stance_rot_axis_angle(ax[0], A->val[0], P1); else stm_m3_identity(P1);
    if (A->val[1] != 0.0) {
        P12 = A->val[2] != 0.0 ? R12 : A->RJ;
        stance_rot_axis_angle(ax[1], A->val[1], R2);
        stm_m3_mul(P1, R2, P12);
    }
    if (A->val[2] != 0.0) {
        stance_rot_axis_angle(ax[2], A->val[2], R3);
        stm_m3_mul(P12, R3, A->RJ);
    }
    stm_m3_mulv(P1, ax[1], A->bax[1]);
    stm_m3_mulv(P12, ax[2], A->bax[2]);
}

/* angular velocity (parent joint frame) and its q̈ = 0 derivative:
 * ω = Σ ṙ_i b_i,  ω̇ = Σ r̈_i b_i + ṙ_2 (ω_1 × b_2) + ṙ_3 (ω_12 × b_3) */
static void angular_rates(const axis_state *A, double wp[3], double wdp[3])
{
    const double (*bax)[3] = A->bax;
    const double *d2 = A->d2, *rate = A->rate;
    double rd[3], w1[3], w12[3], t[3];
    int i, k;
    for (k = 0; k < 3; k++) rd[k] = A->d1[k] * rate[k];
    for (i = 0; i < 3; i++) {
        wp[i] = rd[0] * bax[0][i] + rd[1] * bax[1][i] + rd[2] * bax[2][i];
        wdp[i] = d2[0] * rate[0] * rate[0] * bax[0][i] + d2[1] * rate[1] * rate[1] * bax[1][i]
               + d2[2] * rate[2] * rate[2] * bax[2][i];
        w1[i] = rd[0] * bax[0][i];
        w12[i] = w1[i] + rd[1] * bax[1][i];
    }
    stm_v3_cross(w1, bax[1], t);
    for (i = 0; i < 3; i++) wdp[i] += rd[1] * t[i];
    stm_v3_cross(w12, bax[2], t);
    for (i = 0; i < 3; i++) wdp[i] += rd[2] * t[i];
}

/* child body in parent body: R = R_P RJ R_C^T, p = p_P + R_P (pJ - RJ R_C^T p_C) */
static void child_in_parent(const stance_model *m, int b, const double RJ[9],
                            const double pJ[3], double R[9], double p[3])
{
    const double *RP = m->jnt_parent_rot[b], *RC = m->jnt_child_rot[b];
    double RPJ[9], t[3], u[3];
    int i;
    if (m->jnt_parent_trivial[b]) memcpy(RPJ, RJ, sizeof RPJ);
    else stm_m3_mul(RP, RJ, RPJ);
    if (m->jnt_child_trivial[b]) {
        memcpy(R, RPJ, sizeof RPJ);
        memcpy(u, pJ, sizeof u);
    } else {
        stm_m3_mult(RPJ, RC, R);
        stm_m3_tmulv(RC, m->jnt_child_pos[b], t);
        stm_m3_mulv(RJ, t, u);
        for (i = 0; i < 3; i++) u[i] = pJ[i] - u[i];
    }
    if (m->jnt_parent_trivial[b]) {
        for (i = 0; i < 3; i++) p[i] = m->jnt_parent_pos[b][i] + u[i];
    } else {
        stm_m3_mulv(RP, u, t);
        for (i = 0; i < 3; i++) p[i] = m->jnt_parent_pos[b][i] + t[i];
    }
}

/* the child joint frame in the child body: E = R_C, r = -R_C^T p_C (computed once per
 * call, shared by the motion subspace and the velocity product) */
typedef struct {
    const double *E;
    double r[3];
    int trivial;                 /* E = I, r = 0: motions carry over unchanged */
} child_frame;

static void child_frame_of(const stance_model *m, int b, child_frame *F)
{
    int i;
    F->E = m->jnt_child_rot[b];
    F->trivial = m->jnt_child_trivial[b];
    if (F->trivial) return;
    stm_m3_tmulv(F->E, m->jnt_child_pos[b], F->r);
    for (i = 0; i < 3; i++) F->r[i] = -F->r[i];
}

/* a motion in the child joint frame carried to the child body */
static void to_child_body(const child_frame *F, const double col[6], double out[6])
{
    if (F->trivial) memcpy(out, col, 6 * sizeof *col);
    else stm_sp_xform_motion(F->E, F->r, col, out);
}

/* the motion column of coordinate c of the joint, child body frame */
static void motion_column(const stance_model *m, int b, int c, const axis_state *A,
                          const child_frame *F, double S[6])
{
    const double (*ax)[3] = m->jnt_axis[b];
    double w[3] = { 0, 0, 0 }, v[3] = { 0, 0, 0 }, col[6];
    int i, k;
    for (k = 0; k < 3; k++)
        if (m->jnt_axis_coord[b][k] == c)
            for (i = 0; i < 3; i++) w[i] += A->d1[k] * A->bax[k][i];
    for (k = 3; k < 6; k++)
        if (m->jnt_axis_coord[b][k] == c)
            for (i = 0; i < 3; i++) v[i] += A->d1[k] * ax[k][i];
    if (F->trivial) {                  /* straight into S (to_child_body, no copy) */
        stm_m3_tmulv(A->RJ, w, S);
        stm_m3_tmulv(A->RJ, v, S + 3);
        return;
    }
    stm_m3_tmulv(A->RJ, w, col);
    stm_m3_tmulv(A->RJ, v, col + 3);
    to_child_body(F, col, S);
}

void stance_joint_coupled_motion(const stance_model *m, int b, const double *coord_q,
                                 const double *coord_qd, double (*Sc)[6])
{
    axis_state A;
    child_frame F;
    int c, j = 0;
    axis_values(m, b, coord_q, coord_qd, &A);
    joint_rotation(m->jnt_axis[b], &A);
    child_frame_of(m, b, &F);
    for (c = 0; c < m->ncoord; c++)
        if (m->coord_joint[c] == b && m->coord_coupled[c]) motion_column(m, b, c, &A, &F, Sc[j++]);
}

/* motion subspace: the column of each free coordinate of the joint, child body frame */
static void motion_subspace(const stance_model *m, int b, const axis_state *A,
                            const child_frame *F, double (*S)[6])
{
    int j;
    for (j = 0; j < m->jnt_ndof[b]; j++)
        motion_column(m, b, m->dof_coord[m->jnt_dofadr[b] + j], A, F, S[j]);
}

void stance_joint_eval(const stance_model *m, int b, const double *coord_q,
                       const double *coord_qd, double R[9], double p[3],
                       double (*S)[6], double cJ[6])
{
    const double (*ax)[3] = m->jnt_axis[b];
    axis_state A;
    child_frame F;
    double pJ[3] = { 0, 0, 0 }, pd[3] = { 0, 0, 0 }, pdd[3] = { 0, 0, 0 };
    double wp[3] = { 0, 0, 0 }, wdp[3] = { 0, 0, 0 };
    int k, i;

    axis_values(m, b, coord_q, coord_qd, &A);
    joint_rotation(ax, &A);
    angular_rates(&A, wp, wdp);
    /* translation along the unrotated axes, its rate and q̈ = 0 acceleration */
    for (k = 3; k < 6; k++)
        for (i = 0; i < 3; i++) {
            pJ[i] += A.val[k] * ax[k][i];
            pd[i] += A.d1[k] * A.rate[k] * ax[k][i];
            pdd[i] += A.d2[k] * A.rate[k] * A.rate[k] * ax[k][i];
        }
    child_in_parent(m, b, A.RJ, pJ, R, p);
    if (S || cJ) child_frame_of(m, b, &F);
    if (S) motion_subspace(m, b, &A, &F, S);
    /* velocity product, child joint frame: [RJ^T ω̇; -ω_c × v_c + RJ^T p̈] */
    if (cJ) {
        double wc[3], vc[3], col[6], t[3];
        stm_m3_tmulv(A.RJ, wp, wc);
        stm_m3_tmulv(A.RJ, pd, vc);
        stm_m3_tmulv(A.RJ, wdp, col);
        stm_m3_tmulv(A.RJ, pdd, col + 3);
        stm_v3_cross(wc, vc, t);
        for (i = 0; i < 3; i++) col[3 + i] -= t[i];
        to_child_body(&F, col, cJ);
    }
}
