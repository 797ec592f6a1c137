/* stance — forward dynamics by Featherstone's articulated-body algorithm (RBDA
 * Table 7.1), for multi-dof CustomJoints with q-dependent motion subspaces. */
#include "stance/dynamics/dynamics.h"

#include <math.h>
#include <string.h>

#include "dynamics/coupled.h"
#include "dynamics/inertia.h"
#include "stance/math/linalg.h"

/* Invert the symmetric positive definite n x n matrix D (row-major, n <= 6) into Dinv
 * by Cholesky. Returns -1 if a pivot is not positive relative to the diagonal scale:
 * the joint's motion subspace has lost rank. */
static int spd_inverse(int n, const double *D, double *Dinv)
{
    double L[36];
    if (n == 1) {
        /* the operations of the general path for one dof, inline */
        double scale = D[0] > 0.0 ? D[0] : 0.0, l;
        if (!(D[0] > 1e-12 * scale)) return -1;
        l = sqrt(D[0]);
        Dinv[0] = (1.0 / l) / l;
        return 0;
    }
    if (stance_cholesky_factor(n, D, L)) return -1;
    stance_cholesky_inverse(n, L, Dinv);
    return 0;
}

/* dst = src, 36 doubles, as plain moves (a memcpy of this size becomes a string
 * instruction, slow to start, on the hot path) */
static inline void copy36(double *dst, const double *src)
{
    int r;
    for (r = 0; r < 36; r += 6) {
        double x0 = src[r], x1 = src[r + 1], x2 = src[r + 2];
        double x3 = src[r + 3], x4 = src[r + 4], x5 = src[r + 5];
        dst[r] = x0; dst[r + 1] = x1; dst[r + 2] = x2;
        dst[r + 3] = x3; dst[r + 4] = x4; dst[r + 5] = x5;
    }
}

int stance_aba(const stance_model *m, stance_data *d)
{
    stance_kinematics(m, d);
    stance_data_mark_forces(d);
    return stance_aba_current(m, d);
}

int stance_aba_current(const stance_model *m, stance_data *d)
{
    int b, i, j, k, singular = 0;

    if (d->stage < STANCE_STAGE_FORCE) return STANCE_STAGE_ERR;
    if (m->ncoupled) {
        /* a coupled coordinate moves bodies of two subtrees with one dof: not a tree */
        int rc = stance_coupled_fd(m, d);
        d->stage = STANCE_STAGE_ACCELERATION;
        return rc;
    }

    /* pass 1: rigid-body inertias and bias forces; a welded leaf moves with its parent
     * as one rigid body (composite inertia from stance_model_finalize), and its external
     * force, a spatial force in ground coordinates, acts on that body unchanged */
    for (b = 1; b < m->nbody; b++) {
        double Iv[6], fb[6], fx[6];
        if (m->body_welded_leaf[b]) continue;
        memcpy(fx, d->fext[b], sizeof fx);
        for (k = b + 1; k < m->nbody; k++)
            if (m->body_welded_leaf[k] && m->body_parent[k] == b)
                for (i = 0; i < 6; i++) fx[i] += d->fext[k][i];
        copy36(d->IA[b], m->body_spI_comp[b]);
        stm_sp_mulv(d->IA[b], d->v[b], Iv);
        stm_sp_crossf(d->v[b], Iv, d->pA[b]);
        stance_fext_body(d->xmat[b], d->xpos[b], fx, fb);
        for (i = 0; i < 6; i++) d->pA[b][i] -= fb[i];
        if (d->has_Iadd) {
            for (i = 0; i < 36; i++) d->IA[b][i] += d->Iadd[b][i];
            for (i = 0; i < 6; i++) d->pA[b][i] -= d->fadd[b][i];
            /* a welded leaf's implicit terms act on the composite body too */
            for (k = b + 1; k < m->nbody; k++)
                if (m->body_welded_leaf[k] && m->body_parent[k] == b) {
                    double up[6];
                    stm_sp_inertia_to_parent(d->Xup_E[k], d->Xup_r[k], d->Iadd[k], d->IA[b]);
                    stm_sp_xform_force_inv(d->Xup_E[k], d->Xup_r[k], d->fadd[k], up);
                    for (i = 0; i < 6; i++) d->pA[b][i] -= up[i];
                }
        }
    }

    /* pass 2: articulated inertias, leaves to root */
    for (b = m->nbody - 1; b >= 1; b--) {
        int a = m->jnt_dofadr[b], nd = m->jnt_ndof[b], par = m->body_parent[b];
        double *IA = d->IA[b], *pA = d->pA[b], Ia[36], pa[6], D[36];
        if (m->body_welded_leaf[b]) continue;
        for (j = 0; j < nd; j++) {
            stm_sp_mulv(IA, d->S[a + j], d->U[a + j]);
            d->uu[a + j] = d->tau[a + j] - stm_sp_dot(d->S[a + j], pA);
        }
        for (j = 0; j < nd; j++)
            for (k = 0; k < nd; k++) D[nd * j + k] = stm_sp_dot(d->S[a + j], d->U[a + k]);
        if (nd > 0 && spd_inverse(nd, D, d->Dinv[b]) != 0) {
            singular = 1;
            memset(d->Dinv[b], 0, sizeof d->Dinv[b]);
        }
        if (par == 0) continue;
        /* Ia = IA - U D^-1 U^T,  pa = pA + Ia c + U D^-1 u */
        copy36(Ia, IA);
        {
            double UD[6][6], Dinvu[6], Iac[6];
            for (j = 0; j < nd; j++)
                for (i = 0; i < 6; i++) {
                    double s = 0.0;
                    for (k = 0; k < nd; k++) s += d->U[a + k][i] * d->Dinv[b][nd * k + j];
                    UD[j][i] = s;           /* column j of U D^-1 */
                }
            for (j = 0; j < nd; j++)
                for (i = 0; i < 6; i++)
                    for (k = 0; k < 6; k++) Ia[6 * i + k] -= UD[j][i] * d->U[a + j][k];
            for (j = 0; j < nd; j++) {
                double s = 0.0;
                for (k = 0; k < nd; k++) s += d->Dinv[b][nd * j + k] * d->uu[a + k];
                Dinvu[j] = s;
            }
            stm_sp_mulv(Ia, d->c[b], Iac);
            for (i = 0; i < 6; i++) {
                pa[i] = pA[i] + Iac[i];
                for (j = 0; j < nd; j++) pa[i] += d->U[a + j][i] * Dinvu[j];
            }
        }
        stm_sp_inertia_to_parent(d->Xup_E[b], d->Xup_r[b], Ia, d->IA[par]);
        {
            double up[6];
            stm_sp_xform_force_inv(d->Xup_E[b], d->Xup_r[b], pa, up);
            for (i = 0; i < 6; i++) d->pA[par][i] += up[i];
        }
    }

    /* pass 3: accelerations, root to leaves; gravity as an upward base acceleration */
    memset(d->a[0], 0, sizeof d->a[0]);
    for (i = 0; i < 3; i++) d->a[0][3 + i] = -m->gravity[i];
    for (b = 1; b < m->nbody; b++) {
        int a = m->jnt_dofadr[b], nd = m->jnt_ndof[b], par = m->body_parent[b];
        double ap[6], r[6];
        stm_sp_xform_motion(d->Xup_E[b], d->Xup_r[b], d->a[par], ap);
        for (i = 0; i < 6; i++) ap[i] += d->c[b][i];
        for (j = 0; j < nd; j++) r[j] = d->uu[a + j] - stm_sp_dot(d->U[a + j], ap);
        for (j = 0; j < nd; j++) {
            double s = 0.0;
            for (k = 0; k < nd; k++) s += d->Dinv[b][nd * j + k] * r[k];
            d->qdd[a + j] = s;
        }
        for (i = 0; i < 6; i++) {
            d->a[b][i] = ap[i];
            for (j = 0; j < nd; j++) d->a[b][i] += d->S[a + j][i] * d->qdd[a + j];
        }
    }
    for (j = 0; j < m->nq; j++)
        if (!isfinite(d->qdd[j])) d->warning |= STANCE_WARN_NONFINITE;
    d->stage = STANCE_STAGE_ACCELERATION;
    if (singular) {
        d->warning |= STANCE_WARN_SINGULAR_JOINT;
        return -1;
    }
    return 0;
}
