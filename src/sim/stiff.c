/* The stiff terms of the simulation for ROS34PW2 and ROS2 (see include/stance/sim/stiff.h). */
#include "stance/sim/stiff.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "stance/contact/contact.h"
#include "stance/dynamics/dynamics.h"
#include "stance/sim/perturb.h"
#include "stance/math/linalg.h"
#include "stance/math/spatial.h"
#include "stance/muscle/muscle.h"
#include "stance/muscle/path.h"

struct stance_stiff {
    int     nq, nmtu, nbody;
    int     muscles;        /* 1: J has the muscles' terms and is reused by the ROS3
                               rule, 0: the floor's terms only, the ROS2 rule (stiff.h) */
    double *M, *K, *D;      /* nq x nq: mass matrix, floor stiffness and damping      */
    double *Km, *Dm;        /* nq x nq: the muscles' stiffness and damping through
                               their paths: -R^T diag(dF/dl_MT) R, -R^T diag(dF/dv_MT) R */
    double *Ke;             /* nq x nq: K + Km - g R_c^T diag(b c lam) R_c (this g)    */
    double *W;              /* nq x nq: LU of M - g (D + Dm) - g^2 Ke                  */
    int    *piv;            /* nq: row swaps of the LU                                */
    double *Jg, *Jo;        /* 6 x nq: a mesh body's twist, and about the ground origin */
    double *tmp;            /* 6 x nq                                                  */
    double *Jb;             /* nbody x 6 x nq: every body's twist about the origin      */
    /* moment arms R = -dL^MT/dq, row i sparse: Rn[i] entries Rval[i nq + k] at the dofs
     * Ridx[i nq + k] */
    int    *Rn, *Ridx;
    double *Rval;
    stance_muscle_partials *mp;   /* nmtu: the muscles' partials                      */
    double *lam;            /* nmtu: 1 / (1 - g dv/dl_M) of each elastic fiber (this g) */
    double  g;
    int     age;            /* W prepares since M, K, D were computed (-1: never)      */
    double  tj;             /* the time of the last prepare                            */
    int     retry;          /* prepares at the same t in a row (retried steps)         */
    int     w_valid;        /* W, Ke and lam hold the factorisation for (this J, g)    */
    double  qj[STANCE_MAX_COORD];  /* the q M, K, D were computed at                  */
    int     has_ft;         /* the floor accelerated then: df/dt = (0, ft, 0)          */
    double  ft[STANCE_MAX_COORD];  /* M^-1 (the floor's force rate) then              */
};

stance_stiff *stance_stiff_create(const stance_sim *s)
{
    const size_t nq = (size_t)s->m->nq, na = (size_t)s->m->nmtu, nb = (size_t)s->m->nbody;
    stance_stiff *w = calloc(1, sizeof *w);
    if (!w) return NULL;
    w->nq = (int)nq;
    w->nmtu = (int)na;
    w->nbody = (int)nb;
    w->muscles = s->method == STANCE_INT_ROS3;
    w->age = -1;
    w->tj = NAN;
    /* one block: M, K, D, Km, Dm, Ke, W (nq x nq each), Jg, Jo, tmp (6 x nq each), Jb
     * (nbody x 6 x nq), Rval (nmtu x nq), lam (nmtu) */
    w->M = calloc(7 * nq * nq + 18 * nq + 6 * nb * nq + na * nq + na, sizeof *w->M);
    w->piv = calloc(nq, sizeof *w->piv);
    w->Rn = calloc(na + na * nq + 1, sizeof *w->Rn);         /* (+ 1: a model without muscles) */
    w->mp = calloc(na + 1, sizeof *w->mp);
    if (!w->M || !w->piv || !w->Rn || !w->mp) {
        stance_stiff_free(w);
        return NULL;
    }
    w->K = w->M + nq * nq;
    w->D = w->K + nq * nq;
    w->Km = w->D + nq * nq;
    w->Dm = w->Km + nq * nq;
    w->Ke = w->Dm + nq * nq;
    w->W = w->Ke + nq * nq;
    w->Jg = w->W + nq * nq;
    w->Jo = w->Jg + 6 * nq;
    w->tmp = w->Jo + 6 * nq;
    w->Jb = w->tmp + 6 * nq;
    w->Rval = w->Jb + 6 * nb * nq;
    w->lam = w->Rval + na * nq;
    w->Ridx = w->Rn + na;
    return w;
}

void stance_stiff_free(stance_stiff *w)
{
    if (!w) return;
    free(w->M);                 /* the block of every matrix */
    free(w->piv);
    free(w->Rn);
    free(w->mp);
    free(w);
}

const double *stance_stiff_mass(const stance_stiff *w) { return w->M; }
const double *stance_stiff_K(const stance_stiff *w) { return w->K; }
const double *stance_stiff_D(const stance_stiff *w) { return w->D; }
const stance_muscle_partials *stance_stiff_partials(const stance_stiff *w) { return w->mp; }

void stance_stiff_moment_arms(const stance_stiff *w, double *R)
{
    const int nq = w->nq;
    int i, k;
    memset(R, 0, (size_t)w->nmtu * nq * sizeof *R);
    for (i = 0; i < w->nmtu; i++)
        for (k = 0; k < w->Rn[i]; k++)
            R[(size_t)i * nq + w->Ridx[(size_t)i * nq + k]] = w->Rval[(size_t)i * nq + k];
}

void stance_stiff_reset(stance_stiff *w)
{
    w->age = -1;
    w->retry = 0;
    w->tj = NAN;            /* no prepare yet: a run's first is never a retry */
    w->has_ft = 0;
    w->w_valid = 0;
}

/* Jg (6 x nq, rows w then v_origin, ground coordinates): the twist of body b per unit
 * speed of each dof. A dof of ancestor a moves b by its motion subspace column carried
 * down the chain a -> b by the parent-to-child transforms. Jo: the same twist taken to
 * the ground origin, (w, v_origin - w x p). */
static void body_jacobian(const stance_model *m, const stance_data *d, int b, int nq,
                          double *Jg, double *Jo)
{
    int chain[STANCE_MAX_BODY], len = 0, i, j, c;
    const double *R = d->xmat[b], *p = d->xpos[b];
    memset(Jg, 0, 6 * (size_t)nq * sizeof *Jg);
    for (c = b; c > 0; c = m->body_parent[c]) chain[len++] = c;
    for (i = 0; i < len; i++) {
        int a = chain[i], adr = m->jnt_dofadr[a];
        for (j = 0; j < m->jnt_ndof[a]; j++) {
            double col[6], nxt[6], g[6];
            int k;
            memcpy(col, d->S[adr + j], sizeof col);
            for (k = i - 1; k >= 0; k--) {
                stm_sp_xform_motion(d->Xup_E[chain[k]], d->Xup_r[chain[k]], col, nxt);
                memcpy(col, nxt, sizeof col);
            }
            stm_m3_mulv(R, col, g);
            stm_m3_mulv(R, col + 3, g + 3);
            for (k = 0; k < 6; k++) Jg[(size_t)k * nq + adr + j] = g[k];
        }
    }
    for (j = 0; j < nq; j++) {
        double w[3], v[3], wp[3];
        for (i = 0; i < 3; i++) {
            w[i] = Jg[(size_t)i * nq + j];
            v[i] = Jg[(size_t)(3 + i) * nq + j];
        }
        stm_v3_cross(w, p, wp);
        for (i = 0; i < 3; i++) {
            Jo[(size_t)i * nq + j] = w[i];
            Jo[(size_t)(3 + i) * nq + j] = v[i] - wp[i];
        }
    }
}

/* out (nq x nq) += Jo^T A Jg, A 6 x 6 */
static void add_congruence(int nq, const double *Jo, const double *A, const double *Jg,
                           double *tmp, double *out)
{
    int i, j, k;
    for (i = 0; i < 6; i++)           /* tmp = A Jg */
        for (j = 0; j < nq; j++) {
            double s = 0.0;
            for (k = 0; k < 6; k++) s += A[6 * i + k] * Jg[(size_t)k * nq + j];
            tmp[(size_t)i * nq + j] = s;
        }
    for (i = 0; i < nq; i++)
        for (j = 0; j < nq; j++) {
            double s = 0.0;
            for (k = 0; k < 6; k++) s += Jo[(size_t)k * nq + i] * tmp[(size_t)k * nq + j];
            out[(size_t)i * nq + j] += s;
        }
}

/* the floor under the feet: K, D and the generalized force rate Qt of the floor's
 * acceleration, summed over the meshes */
static void floor_terms(const stance_run *r, stance_stiff *w, double t, double *Qt)
{
    const stance_sim *s = r->s;
    const stance_model *m = s->m;
    const stance_data *d = r->d;
    const int nq = w->nq;
    double pos[3], vel[3], acc[3];
    stance_plane pl;
    int k, i, j;
    stance_perturb_eval(&s->pert, t, pos, vel, acc);
    pl.pos[0] = pos[0];
    pl.pos[1] = s->floor_y;
    pl.pos[2] = pos[2];
    memcpy(pl.vel, vel, sizeof vel);
    memset(w->K, 0, (size_t)nq * nq * sizeof *w->K);
    memset(w->D, 0, (size_t)nq * nq * sizeof *w->D);
    memset(Qt, 0, (size_t)nq * sizeof *Qt);
    for (k = 0; k < s->contact->nmesh; k++) {
        const int b = s->mesh_body[k];
        stance_body_state bs;
        double wrench[6], dvel[36], dpose[36], wt[6];
        memcpy(bs.R, d->xmat[b], sizeof bs.R);
        memcpy(bs.p, d->xpos[b], sizeof bs.p);
        stm_m3_mulv(d->xmat[b], d->v[b], bs.w);
        stm_m3_mulv(d->xmat[b], d->v[b] + 3, bs.v);
        stance_contact_wrench_deriv(&s->contact->mesh[k], &s->contact->par, &bs, &pl, wrench,
                                    dvel, dpose, NULL);
        body_jacobian(m, d, b, nq, w->Jg, w->Jo);
        add_congruence(nq, w->Jo, dvel, w->Jg, w->tmp, w->D);
        add_congruence(nq, w->Jo, dpose, w->Jg, w->tmp, w->K);
        /* the floor speeding up by a dv is the body slowing down by it: dwrench/dt =
         * -dvel[:, v] a_floor */
        for (i = 0; i < 6; i++)
            wt[i] = -(dvel[6 * i + 3] * acc[0] + dvel[6 * i + 4] * acc[1] + dvel[6 * i + 5] * acc[2]);
        for (j = 0; j < nq; j++)
            for (i = 0; i < 6; i++) Qt[j] += w->Jo[(size_t)i * nq + j] * wt[i];
    }
}

/* the moment arms R = -dL^MT/dq of every muscle at the run's path geometry (r->geom,
 * the kinematics of r->d): the generalized force of a unit tension, J_o^T of each path
 * point's pull (the point's twist about the ground origin, as the path forces are
 * applied) plus the moving points' own terms. Kept sparse: a dof moves the length of a
 * muscle only between its first and last body; what the sum leaves there is rounding. */
static void moment_arms(const stance_run *r, stance_stiff *w)
{
    const stance_model *m = r->s->m;
    const stance_path_geom *g = r->geom;
    const int nq = w->nq;
    double row[STANCE_MAX_COORD];
    int b, i, k, a, j;
    for (b = 1; b < m->nbody; b++)
        body_jacobian(m, r->d, b, nq, w->tmp, w->Jb + (size_t)b * 6 * nq);
    for (i = 0; i < m->nmtu; i++) {
        double mx = 0.0;
        memset(row, 0, (size_t)nq * sizeof *row);
        for (k = g->adr[i]; k < g->adr[i] + g->npt[i]; k++) {
            const double *f = g->pt_pull[k], *Jo = w->Jb + (size_t)g->pt_body[k] * 6 * nq;
            double sf[6];
            if (g->pt_body[k] == 0) continue;            /* ground */
            stm_v3_cross(g->pt_pos[k], f, sf);
            memcpy(sf + 3, f, 3 * sizeof *f);
            for (j = 0; j < nq; j++) {
                double sum = 0.0;
                for (a = 0; a < 6; a++) sum += Jo[(size_t)a * nq + j] * sf[a];
                row[j] += sum;
            }
            for (a = 0; a < 3; a++)
                if (g->pt_mdof[k][a] >= 0) row[g->pt_mdof[k][a]] += stm_v3_dot(f, g->pt_mdir[k][a]);
        }
        for (j = 0; j < nq; j++) if (fabs(row[j]) > mx) mx = fabs(row[j]);
        w->Rn[i] = 0;
        for (j = 0; j < nq; j++)
            if (fabs(row[j]) > 1e-9 * mx) {
                w->Ridx[(size_t)i * nq + w->Rn[i]] = j;
                w->Rval[(size_t)i * nq + w->Rn[i]++] = row[j];
            }
    }
}

/* out (nq x nq) += c R_i^T R_i */
static void add_outer(const stance_stiff *w, int i, double c, double *out)
{
    const int nq = w->nq, n = w->Rn[i];
    const int *idx = w->Ridx + (size_t)i * nq;
    const double *v = w->Rval + (size_t)i * nq;
    int a, b;
    for (a = 0; a < n; a++) {
        double ca = c * v[a];
        double *o = out + (size_t)idx[a] * nq;
        for (b = 0; b < n; b++) o[idx[b]] += ca * v[b];
    }
}

/* the muscles at (y, the run's paths): their partials, the moment arms, and the
 * generalized stiffness and damping of their forces through the paths, Km and Dm
 * (the activations held; the moment arms' own change with q at a fixed tension left
 * out) */
static void muscle_terms(const stance_run *r, stance_stiff *w, const double *y)
{
    const stance_sim *s = r->s;
    const int nq = w->nq;
    int i;
    moment_arms(r, w);
    memset(w->Km, 0, (size_t)nq * nq * sizeof *w->Km);
    memset(w->Dm, 0, (size_t)nq * nq * sizeof *w->Dm);
    for (i = 0; i < w->nmtu; i++) {
        stance_muscle_out o;
        double a = y[2 * nq + i], lm = s->lmadr[i] >= 0 ? y[s->lmadr[i]] : 0.0;
        stance_muscle_eval(&s->mus[i], r->lmt[i], r->vmt[i], a, lm, &o);
        stance_muscle_partials_eval(&s->mus[i], &o, r->lmt[i], r->vmt[i], &w->mp[i]);
        if (w->mp[i].dF_dlmt != 0.0) add_outer(w, i, -w->mp[i].dF_dlmt, w->Km);
        if (w->mp[i].dF_dvmt != 0.0) add_outer(w, i, -w->mp[i].dF_dvmt, w->Dm);
    }
}

/* must J be computed afresh at (t, y)? Yes for the first step and after
 * STANCE_STIFF_REUSE steps. With the muscles' terms (ROS3), also once a coordinate has
 * moved by more than STANCE_STIFF_REUSE_DQ (rad or m) since, and when the integrator
 * retries a step from the same t a second time (two rejections in a row: the old J may
 * be what fails); df/dt is reused with the rest (a W-method keeps its order with any J
 * and any df/dt: the J of the system with t as a state). The floor's terms alone
 * (ROS2), as they were measured: also while the floor accelerates, on every retry and
 * beyond STANCE_ROS2_REUSE_DQ. Otherwise the last J is used again: a W-method keeps its
 * order with any J, and a J only needs to hold the stiff terms for stability. */
static int jacobian_stale(const stance_run *r, stance_stiff *w, double t, const double *y)
{
    const double dq = w->muscles ? STANCE_STIFF_REUSE_DQ : STANCE_ROS2_REUSE_DQ;
    const int reuse = w->muscles ? STANCE_STIFF_REUSE : STANCE_ROS2_REUSE;
    int i;
    w->retry = t == w->tj ? w->retry + 1 : 0;
    if (w->age < 0 || w->age + 1 >= reuse || w->retry >= (w->muscles ? 2 : 1)) return 1;
    if (!w->muscles) {
        double pos[3], vel[3], acc[3];
        stance_perturb_eval(&r->s->pert, t, pos, vel, acc);
        if (acc[0] != 0.0 || acc[1] != 0.0 || acc[2] != 0.0) return 1;
    }
    for (i = 0; i < w->nq; i++)
        if (fabs(y[i] - w->qj[i]) > dq) return 1;
    return 0;
}

int stance_stiff_prepare(void *ctx, double t, const double *y, double g, double *ft)
{
    stance_run *r = ctx;
    stance_stiff *w = r->stiff;
    const stance_sim *s = r->s;
    const stance_model *m = s->m;
    const int nq = w->nq;
    double Qt[STANCE_MAX_COORD];
    int i;
    /* the kinematics and paths of (q, qd), and the kinematics the CRBA computes into
     * r->d, move r->d's kin_epoch on: the run's stage (its paths at kin_y) stays that of
     * y, or lapses by itself (stance_run_stage) */
    if (jacobian_stale(r, w, t, y)) {
        w->w_valid = 0;
        if (w->muscles) {
            stance_sim_velocity(r, y);
            muscle_terms(r, w, y);
        } else {
            stance_data_set_state(m, r->d, y, y + nq);
        }
        stance_crba(m, r->d, w->M);
        floor_terms(r, w, t, Qt);
        memcpy(w->qj, y, (size_t)nq * sizeof *y);
        w->age = 0;
        /* df/dt: M^-1 Qt, through the LU of M; none while the floor does not
         * accelerate (then ft stays the caller's zeros: the same bits as M^-1 0) */
        for (i = 0; i < nq && Qt[i] == 0.0; i++) {}
        w->has_ft = i < nq;
        if (w->has_ft) {
            memcpy(w->W, w->M, (size_t)nq * nq * sizeof *w->W);
            if (stance_lu_factor(nq, w->W, w->piv)) return 1;
            stance_lu_solve(nq, w->W, w->piv, Qt);
            memcpy(w->ft, Qt, (size_t)nq * sizeof *Qt);
        }
        if (w->has_ft) memcpy(ft + nq, w->ft, (size_t)nq * sizeof *ft);
    } else {
        w->age++;
        /* (without the muscles' terms J is reused only while the floor is still) */
        if (w->has_ft && w->muscles) memcpy(ft + nq, w->ft, (size_t)nq * sizeof *ft);
        /* the same J and the same g (steps held at hmax): the same W, factorised */
        if (w->w_valid && g == w->g) {
            w->tj = t;
            return 0;
        }
    }
    w->tj = t;
    w->g = g;
    w->w_valid = 0;
    /* the elastic fibers eliminated: Ke = K + Km - g R_c^T diag(b c lam) R_c */
    for (i = 0; i < nq * nq; i++) w->Ke[i] = w->K[i] + w->Km[i];
    for (i = 0; i < w->nmtu; i++) {
        const stance_muscle_partials *p = &w->mp[i];
        double den;
        if (s->lmadr[i] < 0) continue;
        den = 1.0 - g * p->dv_dlm;
        if (!(fabs(den) > 1e-12)) return 1;
        w->lam[i] = 1.0 / den;
        if (p->dF_dlm != 0.0 && p->dv_dlmt != 0.0)
            add_outer(w, i, -g * p->dF_dlm * p->dv_dlmt * w->lam[i], w->Ke);
    }
    for (i = 0; i < nq * nq; i++)
        w->W[i] = w->M[i] - g * (w->D[i] + w->Dm[i]) - g * g * w->Ke[i];
    if (stance_lu_factor(nq, w->W, w->piv)) return 1;
    w->w_valid = 1;
    return 0;
}

int stance_stiff_solve(void *ctx, double *v)
{
    stance_run *r = ctx;
    const stance_stiff *w = r->stiff;
    const stance_sim *s = r->s;
    const int nq = w->nq;
    const double g = w->g;
    double rhs[STANCE_MAX_COORD];
    int i, j, k;
    for (i = 0; i < nq; i++) {
        double sum = 0.0;
        for (j = 0; j < nq; j++)
            sum += w->M[(size_t)i * nq + j] * v[nq + j] + g * w->Ke[(size_t)i * nq + j] * v[j];
        rhs[i] = sum;
    }
    /* + g R_c^T diag(b lam) r_l */
    for (i = 0; i < w->nmtu; i++) {
        const int *idx = w->Ridx + (size_t)i * nq;
        const double *rv = w->Rval + (size_t)i * nq;
        double c;
        if (s->lmadr[i] < 0 || w->mp[i].dF_dlm == 0.0) continue;
        c = g * w->mp[i].dF_dlm * w->lam[i] * v[s->lmadr[i]];
        for (k = 0; k < w->Rn[i]; k++) rhs[idx[k]] += c * rv[k];
    }
    stance_lu_solve(nq, w->W, w->piv, rhs);
    for (i = 0; i < nq; i++) {
        v[nq + i] = rhs[i];
        v[i] += g * rhs[i];
    }
    /* the fibers: k_l = lam (r_l - g c R k_q) */
    for (i = 0; i < w->nmtu; i++) {
        const int *idx = w->Ridx + (size_t)i * nq;
        const double *rv = w->Rval + (size_t)i * nq;
        double dot = 0.0;
        if (s->lmadr[i] < 0) continue;
        for (k = 0; k < w->Rn[i]; k++) dot += rv[k] * v[idx[k]];
        v[s->lmadr[i]] = w->lam[i] * (v[s->lmadr[i]] - g * w->mp[i].dv_dlmt * dot);
    }
    return 0;
}
