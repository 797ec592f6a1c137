/* stance — forward kinematics: body poses and velocities, points, mass center, and the
 * generalized force of a point force (J^T f). */
#include "stance/dynamics/dynamics.h"

#include <math.h>
#include <string.h>

#include "model/joint.h"
#include "stance/math/spatial.h"
#include "stance/model/function.h"

void stance_data_init(const stance_model *m, stance_data *d)
{
    int c;
    memset(d, 0, sizeof *d);
    for (c = 0; c < m->ncoord; c++) {
        int k = m->coord_dof[c];
        if (k < 0) continue;
        d->q[k] = m->coord_default[c];
        d->qd[k] = m->coord_default_speed[c];
    }
}

void stance_data_set_state(const stance_model *m, stance_data *d, const double *q,
                           const double *qd)
{
    const size_t bytes = (size_t)m->nq * sizeof *q;
    memcpy(d->q, q, bytes);
    memcpy(d->qd, qd, bytes);
    d->stage = STANCE_STAGE_NONE;
}

void stance_data_invalidate(stance_data *d)
{
    d->stage = STANCE_STAGE_NONE;
}

int stance_data_mark_forces(stance_data *d)
{
    if (d->stage < STANCE_STAGE_VELOCITY) return STANCE_STAGE_ERR;
    d->stage = STANCE_STAGE_FORCE;
    return 0;
}

/* coupled coordinates: value f(q_i), rate f'(q_i) q̇_i of the independent coordinate i */
static void couple_coords(const stance_model *m, stance_data *d)
{
    int c;
    for (c = 0; c < m->ncoord; c++) {
        int ic = m->coord_couple_coord[c];
        double d1;
        if (!m->coord_coupled[c]) continue;
        d->coord_q[c] = stance_fn_eval(m, m->coord_couple_func[c], d->coord_q[ic], &d1, NULL);
        d->coord_dcouple[c] = d1;
        d->coord_qd[c] = d1 * d->coord_qd[ic];
        if (!isfinite(d->coord_q[c]) || !isfinite(d->coord_qd[c])) d->warning |= STANCE_WARN_NONFINITE;
    }
}

/* joint b's coupled coordinates: their motion columns into d->Sc, their share of the
 * joint velocity into vJ and of the velocity product (S f'' q̇_i^2) into d->cJ[b] */
static void coupled_motion(const stance_model *m, stance_data *d, int b, double vJ[6])
{
    double Sc[6][6];
    int c, i, j = 0;
    stance_joint_coupled_motion(m, b, d->coord_q, d->coord_qd, Sc);
    for (c = 0; c < m->ncoord; c++) {
        int ic = m->coord_couple_coord[c];
        double d2, w;
        if (m->coord_joint[c] != b || !m->coord_coupled[c]) continue;
        memcpy(d->Sc[c], Sc[j++], sizeof d->Sc[c]);
        stance_fn_eval(m, m->coord_couple_func[c], d->coord_q[ic], NULL, &d2);
        w = d2 * d->coord_qd[ic] * d->coord_qd[ic];
        for (i = 0; i < 6; i++) {
            vJ[i] += d->Sc[c][i] * d->coord_qd[c];
            d->cJ[b][i] += d->Sc[c][i] * w;
        }
    }
}

void stance_kinematics(const stance_model *m, stance_data *d)
{
    int c, b, i;
    /* every coordinate's value: free ones from q, locked ones held */
    for (c = 0; c < m->ncoord; c++) {
        int k = m->coord_dof[c];
        d->coord_q[c] = k >= 0 ? d->q[k] : m->coord_lock_value[c];
        d->coord_qd[c] = k >= 0 ? d->qd[k] : 0.0;
        if (!isfinite(d->coord_q[c]) || !isfinite(d->coord_qd[c])) d->warning |= STANCE_WARN_NONFINITE;
    }
    if (m->ncoupled) couple_coords(m, d);
    stm_m3_identity(d->xmat[0]);
    memset(d->xpos[0], 0, sizeof d->xpos[0]);
    memset(d->v[0], 0, sizeof d->v[0]);
    memset(d->c[0], 0, sizeof d->c[0]);
    for (b = 1; b < m->nbody; b++) {
        int par = m->body_parent[b], a = m->jnt_dofadr[b], nd = m->jnt_ndof[b], j;
        double R[9], p[3], vJ[6] = { 0, 0, 0, 0, 0, 0 }, vp[6], t[3], cr[6];
        stance_joint_eval(m, b, d->coord_q, d->coord_qd, R, p, d->S + a, d->cJ[b]);
        /* Plücker transform parent -> body: E = R^T, r = p */
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++) d->Xup_E[b][3 * i + j] = R[3 * j + i];
        memcpy(d->Xup_r[b], p, sizeof p);
        /* pose in ground */
        stm_m3_mul(d->xmat[par], R, d->xmat[b]);
        stm_m3_mulv(d->xmat[par], p, t);
        for (i = 0; i < 3; i++) d->xpos[b][i] = d->xpos[par][i] + t[i];
        /* velocity: v = X v_parent + S qd; velocity-dependent acceleration c = cJ + v × vJ */
        for (j = 0; j < nd; j++)
            for (i = 0; i < 6; i++) vJ[i] += d->S[a + j][i] * d->qd[a + j];
        if (m->jnt_ncoupled[b]) coupled_motion(m, d, b, vJ);
        stm_sp_xform_motion(d->Xup_E[b], d->Xup_r[b], d->v[par], vp);
        for (i = 0; i < 6; i++) d->v[b][i] = vp[i] + vJ[i];
        stm_sp_crossm(d->v[b], vJ, cr);
        for (i = 0; i < 6; i++) d->c[b][i] = d->cJ[b][i] + cr[i];
    }
    d->kin_epoch++;
    d->stage = STANCE_STAGE_VELOCITY;
}

void stance_point_pos(const stance_model *m, const stance_data *d, int b,
                      const double p_body[3], double pos[3])
{
    double t[3];
    (void)m;
    stm_m3_mulv(d->xmat[b], p_body, t);
    pos[0] = d->xpos[b][0] + t[0];
    pos[1] = d->xpos[b][1] + t[1];
    pos[2] = d->xpos[b][2] + t[2];
}

void stance_point_vel(const stance_model *m, const stance_data *d, int b,
                      const double p_body[3], double vel[3])
{
    /* body coords: v_p = v_o + ω × p, then to ground */
    double t[3];
    (void)m;
    stm_v3_cross(d->v[b], p_body, t);
    t[0] += d->v[b][3]; t[1] += d->v[b][4]; t[2] += d->v[b][5];
    stm_m3_mulv(d->xmat[b], t, vel);
}

void stance_body_com_pos(const stance_model *m, const stance_data *d, int b, double pos[3])
{
    stance_point_pos(m, d, b, m->body_com[b], pos);
}

double stance_com(const stance_model *m, const stance_data *d, double com[3], double vcom[3])
{
    double mt = 0.0, p[3], v[3];
    int b, i;
    for (i = 0; i < 3; i++) com[i] = vcom[i] = 0.0;
    for (b = 1; b < m->nbody; b++) {
        double mb = m->body_mass[b];
        stance_point_pos(m, d, b, m->body_com[b], p);
        stance_point_vel(m, d, b, m->body_com[b], v);
        for (i = 0; i < 3; i++) { com[i] += mb * p[i]; vcom[i] += mb * v[i]; }
        mt += mb;
    }
    if (mt > 0)
        for (i = 0; i < 3; i++) { com[i] /= mt; vcom[i] /= mt; }
    return mt;
}

/* a spatial force fs on body k (its coords) through joint k's coupled coordinates:
 * gen_i += f'(q_i) Sc^T fs for the dof i each follows (the chain rule) */
static void coupled_force_gen(const stance_model *m, const stance_data *d, int k,
                              const double fs[6], double *gen)
{
    int c;
    for (c = 0; c < m->ncoord; c++) {
        int dof;
        if (m->coord_joint[c] != k || !m->coord_coupled[c]) continue;
        dof = m->coord_dof[m->coord_couple_coord[c]];
        if (dof >= 0) gen[dof] += d->coord_dcouple[c] * stm_sp_dot(d->Sc[c], fs);
    }
}

void stance_point_force_gen(const stance_model *m, const stance_data *d, int b,
                            const double p_body[3], const double f[3], double *gen)
{
    /* spatial force in body coords, then up the tree: gen_k += S_k^T f, f_parent = X^T f */
    double fs[6], up[6];
    int k, j;
    stm_m3_tmulv(d->xmat[b], f, fs + 3);
    stm_v3_cross(p_body, fs + 3, fs);
    for (k = b; k > 0; k = m->body_parent[k]) {
        int a = m->jnt_dofadr[k];
        for (j = 0; j < m->jnt_ndof[k]; j++) gen[a + j] += stm_sp_dot(d->S[a + j], fs);
        if (m->jnt_ncoupled[k]) coupled_force_gen(m, d, k, fs, gen);
        stm_sp_xform_force_inv(d->Xup_E[k], d->Xup_r[k], fs, up);
        memcpy(fs, up, sizeof fs);
    }
}
