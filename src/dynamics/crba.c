/* stance — joint-space mass matrix by the composite-rigid-body algorithm (RBDA Table 6.2). */
#include "stance/dynamics/dynamics.h"

#include <string.h>

#include "dynamics/inertia.h"

void stance_crba(const stance_model *m, stance_data *d, double *M)
{
    int n = m->nq, b, i, j, k;
    stance_kinematics(m, d);
    /* composite inertias, leaves to root (d->IA as scratch) */
    for (b = 1; b < m->nbody; b++) stance_body_spatial_inertia(m, b, d->IA[b]);
    for (b = m->nbody - 1; b >= 1; b--)
        if (m->body_parent[b] > 0)
            stm_sp_inertia_to_parent(d->Xup_E[b], d->Xup_r[b], d->IA[b], d->IA[m->body_parent[b]]);
    memset(M, 0, (size_t)n * (size_t)n * sizeof *M);
    for (b = 1; b < m->nbody; b++) {
        int a = m->jnt_dofadr[b], nd = m->jnt_ndof[b];
        for (j = 0; j < nd; j++) {
            double F[6], up[6];
            int body = b;
            stm_sp_mulv(d->IA[b], d->S[a + j], F);
            for (k = 0; k < nd; k++) M[n * (a + j) + a + k] = stm_sp_dot(d->S[a + k], F);
            /* up the tree: the coupling with every ancestor's dofs */
            while (m->body_parent[body] > 0) {
                int pb, pa;
                stm_sp_xform_force_inv(d->Xup_E[body], d->Xup_r[body], F, up);
                memcpy(F, up, sizeof F);
                body = m->body_parent[body];
                pb = m->jnt_ndof[body];
                pa = m->jnt_dofadr[body];
                for (i = 0; i < pb; i++) {
                    double s = stm_sp_dot(d->S[pa + i], F);
                    M[n * (a + j) + pa + i] = s;
                    M[n * (pa + i) + a + j] = s;
                }
            }
        }
    }
}
