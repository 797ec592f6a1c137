/* The stiff terms of the simulation for ROS2 (see include/stance/sim/stiff.h). */
#include "stance/sim/stiff.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "stance/contact/contact.h"
#include "stance/dynamics/dynamics.h"
#include "stance/sim/perturb.h"
#include "stance/math/linalg.h"
#include "stance/math/spatial.h"

struct stance_stiff {
    int     nq;
    double *M, *K, *D;      /* nq x nq: mass matrix, floor stiffness and damping      */
    double *W;              /* nq x nq: LU of M - g D - g^2 K                         */
    int    *piv;            /* nq: row swaps of the LU                                */
    double *Jg, *Jo;        /* 6 x nq: a mesh body's twist, and about the ground origin */
    double *tmp;            /* 6 x nq                                                  */
    double  g;
    int     age;            /* W prepares since M, K, D were computed (-1: never)      */
    double  tj;             /* the time of the last prepare                            */
    double  qj[STANCE_MAX_COORD];  /* the q M, K, D were computed at                  */
};

stance_stiff *stance_stiff_create(const stance_sim *s)
{
    const size_t nq = (size_t)s->m->nq;
    stance_stiff *w = calloc(1, sizeof *w);
    if (!w) return NULL;
    w->nq = (int)nq;
    w->age = -1;
    /* one block: M, K, D, W (nq x nq each), then Jg, Jo, tmp (6 x nq each) */
    w->M = calloc(4 * nq * nq + 18 * nq, sizeof *w->M);
    w->piv = calloc(nq, sizeof *w->piv);
    if (!w->M || !w->piv) {
        stance_stiff_free(w);
        return NULL;
    }
    w->K = w->M + nq * nq;
    w->D = w->K + nq * nq;
    w->W = w->D + nq * nq;
    w->Jg = w->W + nq * nq;
    w->Jo = w->Jg + 6 * nq;
    w->tmp = w->Jo + 6 * nq;
    return w;
}

void stance_stiff_free(stance_stiff *w)
{
    if (!w) return;
    free(w->M);                 /* the block of every matrix */
    free(w->piv);
    free(w);
}

const double *stance_stiff_mass(const stance_stiff *w) { return w->M; }
const double *stance_stiff_K(const stance_stiff *w) { return w->K; }
const double *stance_stiff_D(const stance_stiff *w) { return w->D; }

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

/* must M, K, D be computed afresh at (t, y)? Yes for the first step, after
 * STANCE_STIFF_REUSE steps, once a coordinate has moved by more than STANCE_STIFF_REUSE_DQ
 * (rad or m) since they were, while the floor accelerates (df/dt needs them), and when
 * the integrator retries a step from the same t (the last trial was rejected: the old J
 * may be what failed). Otherwise the last ones are used again: a W-method keeps its order
 * with any J, and a J only needs to hold the stiff terms for stability. */
static int jacobian_stale(const stance_run *r, const stance_stiff *w, double t, const double *y)
{
    double pos[3], vel[3], acc[3];
    int i;
    if (w->age < 0 || w->age + 1 >= STANCE_STIFF_REUSE || t == w->tj) return 1;
    stance_perturb_eval(&r->s->pert, t, pos, vel, acc);
    if (acc[0] != 0.0 || acc[1] != 0.0 || acc[2] != 0.0) return 1;
    for (i = 0; i < w->nq; i++)
        if (fabs(y[i] - w->qj[i]) > STANCE_STIFF_REUSE_DQ) return 1;
    return 0;
}

int stance_stiff_prepare(void *ctx, double t, const double *y, double g, double *ft)
{
    stance_run *r = ctx;
    stance_stiff *w = r->stiff;
    const stance_model *m = r->s->m;
    const int nq = w->nq;
    double Qt[STANCE_MAX_COORD];
    int i;
    /* the kinematics of (q, qd), computed by the CRBA into r->d, move r->d's kin_epoch
     * on: the run's stage (its paths at kin_y) lapses by itself (stance_run_stage) */
    if (jacobian_stale(r, w, t, y)) {
        stance_data_set_state(m, r->d, y, y + nq);
        stance_crba(m, r->d, w->M);
        floor_terms(r, w, t, Qt);
        memcpy(w->qj, y, (size_t)nq * sizeof *y);
        w->age = 0;
    } else {
        w->age++;
        memset(Qt, 0, sizeof Qt);     /* stale only while the floor does not accelerate */
    }
    w->tj = t;
    w->g = g;
    /* df/dt: M^-1 Qt, through the LU of M; none while the floor does not accelerate
     * (ft stays the caller's zeros: the same bits as M^-1 0 would give) */
    for (i = 0; i < nq && Qt[i] == 0.0; i++) {}
    if (i < nq) {
        memcpy(w->W, w->M, (size_t)nq * nq * sizeof *w->W);
        if (stance_lu_factor(nq, w->W, w->piv)) return 1;
        stance_lu_solve(nq, w->W, w->piv, Qt);
        for (i = 0; i < nq; i++) ft[nq + i] = Qt[i];
    }
    for (i = 0; i < nq * nq; i++) w->W[i] = w->M[i] - g * w->D[i] - g * g * w->K[i];
    return stance_lu_factor(nq, w->W, w->piv);
}

int stance_stiff_solve(void *ctx, double *v)
{
    stance_run *r = ctx;
    const stance_stiff *w = r->stiff;
    const int nq = w->nq;
    const double g = w->g;
    double rhs[STANCE_MAX_COORD];
    int i, j;
    for (i = 0; i < nq; i++) {
        double sum = 0.0;
        for (j = 0; j < nq; j++)
            sum += w->M[(size_t)i * nq + j] * v[nq + j] + g * w->K[(size_t)i * nq + j] * v[j];
        rhs[i] = sum;
    }
    stance_lu_solve(nq, w->W, w->piv, rhs);
    for (i = 0; i < nq; i++) {
        v[nq + i] = rhs[i];
        v[i] += g * rhs[i];
    }
    return 0;
}
