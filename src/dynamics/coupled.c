/* stance — forward dynamics with coupled coordinates (src/dynamics/coupled.h).
 *
 * A coupled body moves with a degree of freedom of another joint (the patella with the
 * knee), so the tree recursion of the articulated-body algorithm does not apply. The
 * equations of motion are formed instead from the body Jacobians, which the kinematics
 * already carries through the coupling (a coupled coordinate's column times f'):
 *   M = sum_b J_b^T I_b J_b,   C = sum_b J_b^T (I_b a0_b + v_b x* I_b v_b - f_b),
 *   M qdd = tau - C,
 * with a0_b the body accelerations at qdd = 0 (gravity as an upward base acceleration,
 * the velocity products c_b, the coupled f'' qd^2 terms included) and f_b the external
 * forces in body coordinates. O(nbody nq^2) plus a Cholesky solve: used only for models
 * with coupled coordinates. The implicit terms Iadd, fadd act as in the ABA. */
#include "dynamics/coupled.h"

#include <math.h>
#include <string.h>

#include "dynamics/inertia.h"
#include "stance/math/linalg.h"
#include "stance/math/spatial.h"

int stance_coupled_fd(const stance_model *m, stance_data *d)
{
    double J[STANCE_MAX_BODY][STANCE_MAX_COORD][6], a0[STANCE_MAX_BODY][6], f[STANCE_MAX_BODY][6];
    double I[STANCE_MAX_BODY][36], M[STANCE_MAX_COORD * STANCE_MAX_COORD];
    double L[STANCE_MAX_COORD * STANCE_MAX_COORD], rhs[STANCE_MAX_COORD];
    int nq = m->nq, b, k, l, i, c;
    memset(J[0], 0, sizeof J[0]);
    memset(a0[0], 0, sizeof a0[0]);
    for (i = 0; i < 3; i++) a0[0][3 + i] = -m->gravity[i];
    for (b = 1; b < m->nbody; b++) {
        int par = m->body_parent[b], adr = m->jnt_dofadr[b];
        double Iv[6], vf[6], fb[6];
        /* Jacobian columns: the parent's carried over, plus the joint's own */
        for (k = 0; k < nq; k++) stm_sp_xform_motion(d->Xup_E[b], d->Xup_r[b], J[par][k], J[b][k]);
        for (k = 0; k < m->jnt_ndof[b]; k++)
            for (i = 0; i < 6; i++) J[b][adr + k][i] += d->S[adr + k][i];
        if (m->jnt_ncoupled[b])
            for (c = 0; c < m->ncoord; c++) {
                int dof;
                if (m->coord_joint[c] != b || !m->coord_coupled[c]) continue;
                dof = m->coord_dof[m->coord_couple_coord[c]];
                if (dof < 0) continue;
                for (i = 0; i < 6; i++) J[b][dof][i] += d->coord_dcouple[c] * d->Sc[c][i];
            }
        /* acceleration at qdd = 0 and the force it takes */
        stm_sp_xform_motion(d->Xup_E[b], d->Xup_r[b], a0[par], a0[b]);
        for (i = 0; i < 6; i++) a0[b][i] += d->c[b][i];
        memcpy(I[b], m->body_spI[b], sizeof I[b]);
        stm_sp_mulv(I[b], d->v[b], Iv);
        stm_sp_crossf(d->v[b], Iv, vf);
        if (d->has_Iadd)
            for (i = 0; i < 36; i++) I[b][i] += d->Iadd[b][i];
        stm_sp_mulv(I[b], a0[b], f[b]);
        stance_fext_body(d->xmat[b], d->xpos[b], d->fext[b], fb);
        for (i = 0; i < 6; i++) {
            f[b][i] += vf[i] - fb[i];
            if (d->has_Iadd) f[b][i] -= d->fadd[b][i];
        }
    }
    /* M and tau - C */
    for (k = 0; k < nq; k++) {
        rhs[k] = d->tau[k];
        for (l = 0; l < nq; l++) M[nq * k + l] = 0.0;
    }
    for (b = 1; b < m->nbody; b++) {
        double IJ[STANCE_MAX_COORD][6];
        for (l = 0; l < nq; l++) stm_sp_mulv(I[b], J[b][l], IJ[l]);
        for (k = 0; k < nq; k++) {
            rhs[k] -= stm_sp_dot(J[b][k], f[b]);
            for (l = 0; l <= k; l++) M[nq * k + l] += stm_sp_dot(J[b][k], IJ[l]);
        }
    }
    for (k = 0; k < nq; k++)
        for (l = 0; l < k; l++) M[nq * l + k] = M[nq * k + l];
    if (stance_cholesky_factor(nq, M, L)) {
        d->warning |= STANCE_WARN_SINGULAR_JOINT;
        for (k = 0; k < nq; k++) d->qdd[k] = NAN;
        return -1;
    }
    stance_cholesky_solve(nq, L, rhs, d->qdd);
    for (k = 0; k < nq; k++)
        if (!isfinite(d->qdd[k])) d->warning |= STANCE_WARN_NONFINITE;
    return 0;
}
