/* stance — inverse dynamics by the recursive Newton–Euler algorithm (RBDA Table 5.1). */
#include "stance/dynamics/dynamics.h"

#include <string.h>

#include "dynamics/inertia.h"

void stance_rnea(const stance_model *m, stance_data *d, const double *qdd, double *tau_out)
{
    double f[STANCE_MAX_BODY][6];
    int b, i, j;
    stance_kinematics(m, d);
    memset(d->a[0], 0, sizeof d->a[0]);
    for (i = 0; i < 3; i++) d->a[0][3 + i] = -m->gravity[i];

    /* outward: accelerations and the net force each body needs */
    for (b = 1; b < m->nbody; b++) {
        int a = m->jnt_dofadr[b], nd = m->jnt_ndof[b], par = m->body_parent[b];
        double I[36], Ia[6], Iv[6], vxIv[6], fb[6];
        stm_sp_xform_motion(d->Xup_E[b], d->Xup_r[b], d->a[par], d->a[b]);
        for (i = 0; i < 6; i++) {
            d->a[b][i] += d->c[b][i];
            for (j = 0; j < nd; j++) d->a[b][i] += d->S[a + j][i] * qdd[a + j];
        }
        stance_body_spatial_inertia(m, b, I);
        stm_sp_mulv(I, d->a[b], Ia);
        stm_sp_mulv(I, d->v[b], Iv);
        stm_sp_crossf(d->v[b], Iv, vxIv);
        stance_fext_body(d->xmat[b], d->xpos[b], d->fext[b], fb);
        for (i = 0; i < 6; i++) f[b][i] = Ia[i] + vxIv[i] - fb[i];
    }
    /* inward: joint forces */
    for (b = m->nbody - 1; b >= 1; b--) {
        int a = m->jnt_dofadr[b], nd = m->jnt_ndof[b], par = m->body_parent[b];
        for (j = 0; j < nd; j++) tau_out[a + j] = stm_sp_dot(d->S[a + j], f[b]);
        if (par > 0) {
            double up[6];
            stm_sp_xform_force_inv(d->Xup_E[b], d->Xup_r[b], f[b], up);
            for (i = 0; i < 6; i++) f[par][i] += up[i];
        }
    }
}
