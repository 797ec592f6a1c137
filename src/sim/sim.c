/* stance — one simulation of the perturbed stance (include/stance/sim/sim.h). */
#include "stance/base/clock.h"
#include "stance/sim/sim.h"
#include "stance/model/limit.h"
#include "stance/dynamics/bushing.h"

#include "stance/math/spatial.h"
#include "stance/sim/stiff.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* smallest step the delay line is sized for; shorter steps only cost capacity */
#define DELAY_H_SMALL 2e-5

int stance_joint_dofs(const stance_model *m, int *dof)
{
    int b, k, n = 0, pelvis_joint = -1;
    for (b = 1; b < m->nbody; b++)
        if (m->body_parent[b] == 0) pelvis_joint = b;
    for (k = 0; k < m->nq; k++)
        if (m->coord_joint[m->dof_coord[k]] != pelvis_joint) dof[n++] = k;
    return n;
}

double stance_sim_delay_hmax(double tau, double rtol)
{
    return tau / STANCE_DELAY_STEPS * cbrt(rtol / 1e-3);
}

int stance_sim_prepare(stance_sim *s, char *err, size_t errlen)
{
    const stance_model *m = s->m;
    stance_data *d;
    int i;
    if (s->ctl.nmtu != m->nmtu) {
        snprintf(err, errlen, "the controller is for %d muscles, the model has %d",
                 s->ctl.nmtu, m->nmtu);
        return -1;
    }
    if (!(s->duration > 0)) {
        snprintf(err, errlen, "the duration must be > 0");
        return -1;
    }
    s->nlm = 0;
    for (i = 0; i < m->nmtu; i++)
        s->lmadr[i] = s->mus[i].rigid ? -1 : 2 * m->nq + m->nmtu + s->nlm++;
    s->ny = 2 * m->nq + m->nmtu + s->nlm;
    stance_muscle_curves_share(s->mus, m->nmtu, s->curve_src);
    for (i = 0; i < s->contact->nmesh; i++) {
        s->mesh_body[i] = stance_body_index(m, s->contact->mesh[i].body);
        if (s->mesh_body[i] < 0) {
            snprintf(err, errlen, "contact mesh %s is on body %s, which the model lacks",
                     s->contact->mesh[i].name, s->contact->mesh[i].body);
            return -1;
        }
    }
    if (s->implicit_contact) {
        if (!(s->h > 0)) {
            snprintf(err, errlen, "implicit contact needs a fixed step h > 0");
            return -1;
        }
        s->method = STANCE_INT_EULER_SI;
    }
    /* ROS2's first-order error estimate lets the step grow into the explicit terms'
     * stability limit before it sees trouble (measured): it runs with a
     * fixed step, validated by convergence (tests/test_stiff.c) */
    if (s->method == STANCE_INT_ROS2 && !(s->h > 0)) {
        snprintf(err, errlen, "ros2 needs a fixed step h > 0");
        return -1;
    }
    s->tau = s->ctl.tau_fb + s->ctl.tau_trans;
    if (s->tau > 0 && (s->hmax <= 0 || s->hmax > s->tau)) s->hmax = s->tau;
    /* J_pos runs over the joint coordinates */
    s->njoint = stance_joint_dofs(m, s->joint_dof);
    /* L0: the muscle-tendon lengths in the initial posture */
    d = calloc(1, sizeof *d);
    if (!d) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    stance_data_init(m, d);
    memcpy(d->q, s->q0, sizeof d->q);
    stance_kinematics(m, d);
    for (i = 0; i < m->nmtu; i++) s->L0[i] = stance_path_length(m, d, i, NULL, NULL);
    free(d);
    return 0;
}

stance_run *stance_run_create(const stance_sim *s)
{
    stance_run *r = calloc(1, sizeof *r);
    if (!r) return NULL;
    r->s = s;
    r->d = calloc(1, sizeof *r->d);
    r->geom = calloc(1, sizeof *r->geom);
    r->y = calloc((size_t)s->ny, sizeof *r->y);
    r->dydt = calloc((size_t)s->ny, sizeof *r->dydt);
    r->yout = calloc((size_t)s->ny, sizeof *r->yout);
    r->it = stance_integrator_create(s->ny);
    if (s->tau > 0)
        r->delay = stance_delay_create(2 * s->m->nmtu, stance_delay_capacity(s->tau, DELAY_H_SMALL), s->tau);
    if (s->method == STANCE_INT_ROS2 || s->method == STANCE_INT_ROS3)
        r->stiff = stance_stiff_create(s);
    if (!r->d || !r->geom || !r->y || !r->dydt || !r->yout || !r->it || (s->tau > 0 && !r->delay)
        || ((s->method == STANCE_INT_ROS2 || s->method == STANCE_INT_ROS3) && !r->stiff)) {
        stance_run_free(r);
        return NULL;
    }
    return r;
}

void stance_run_free(stance_run *r)
{
    if (!r) return;
    free(r->d);
    free(r->geom);
    free(r->y);
    free(r->dydt);
    free(r->yout);
    stance_integrator_free(r->it);
    stance_delay_free(r->delay);
    stance_stiff_free(r->stiff);
    free(r);
}

/* the controller the run uses: its override, else the sim's */
static const stance_controller *run_ctl(const stance_run *r)
{
    return r->ctl ? r->ctl : &r->s->ctl;
}

/* the floor: at rest at height floor_y, translated by the perturbation */
static void floor_at(const stance_sim *s, double t, stance_plane *pl)
{
    double pos[3], vel[3];
    stance_perturb_eval(&s->pert, t, pos, vel, NULL);
    pl->pos[0] = pos[0];
    pl->pos[1] = s->floor_y;
    pl->pos[2] = pos[2];
    memcpy(pl->vel, vel, sizeof vel);
}

/* Implicit contact damping (MuJoCo's "implicit in velocity" idea): the floor's wrench
 * on body b at the end of a step of h is f + h D a, D its derivative with respect to the
 * body's twist. Moving h D a to the left of the body's equation of motion adds -h D to
 * its spatial inertia; with ABA's gravity offset (its accelerations are the true ones
 * plus the base acceleration -g) the force gains h D [0; R^T g]. D is the ground-frame
 * derivative dvel (wrench about the ground origin by (w, v_origin) in ground) taken to
 * body coordinates, and only its symmetric part is used, so the articulated inertias
 * stay symmetric positive definite (friction and dissipation make it negative
 * semidefinite). */
static void implicit_terms(const stance_model *m, stance_data *d, int b, const double dvel[36],
                           double h)
{
    const double *R = d->xmat[b], *p = d->xpos[b];
    double Tf[36], Tv[36], A[36], Db[36], g6[6], gb[3];
    int i, j, k;
    /* Tv: body twist (w_b, v_b) -> ground (R w_b, R v_b); Tf: ground wrench about the
     * ground origin -> body coordinates about the body origin: [R^T, -R^T p x; 0, R^T] */
    memset(Tv, 0, sizeof Tv);
    memset(Tf, 0, sizeof Tf);
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            Tv[6 * i + j] = Tv[6 * (3 + i) + 3 + j] = R[3 * i + j];
            Tf[6 * i + j] = Tf[6 * (3 + i) + 3 + j] = R[3 * j + i];
        }
    {
        double px[9] = { 0, -p[2], p[1], p[2], 0, -p[0], -p[1], p[0], 0 }, RtP[9];
        stm_m3_tmul(R, px, RtP);
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++) Tf[6 * i + 3 + j] = -RtP[3 * i + j];
    }
    for (i = 0; i < 6; i++)
        for (j = 0; j < 6; j++) {
            double sum = 0;
            for (k = 0; k < 6; k++) sum += dvel[6 * i + k] * Tv[6 * k + j];
            A[6 * i + j] = sum;
        }
    for (i = 0; i < 6; i++)
        for (j = 0; j < 6; j++) {
            double sum = 0;
            for (k = 0; k < 6; k++) sum += Tf[6 * i + k] * A[6 * k + j];
            Db[6 * i + j] = sum;
        }
    for (i = 0; i < 6; i++)
        for (j = 0; j < 6; j++) d->Iadd[b][6 * i + j] = -h * 0.5 * (Db[6 * i + j] + Db[6 * j + i]);
    stm_m3_tmulv(R, m->gravity, gb);
    g6[0] = g6[1] = g6[2] = 0.0;
    g6[3] = gb[0]; g6[4] = gb[1]; g6[5] = gb[2];
    for (i = 0; i < 6; i++) {
        double sum = 0;
        for (j = 0; j < 6; j++) sum += d->Iadd[b][6 * i + j] * g6[j];
        d->fadd[b][i] = -sum;     /* h D_sym [0; R^T g] = -Iadd [0; R^T g] */
    }
}

/* ---------------------------------------------------------------- the stages */

int stance_run_stage(const stance_run *r)
{
    return r->d->kin_epoch == r->kin_epoch ? r->stage : STANCE_STAGE_NONE;
}

/* is the run at stage `at least` for the (q, qd) of y? */
static int run_at(const stance_run *r, int at_least, const double *y)
{
    return stance_run_stage(r) >= at_least
        && memcmp(r->kin_y, y, 2 * (size_t)r->s->m->nq * sizeof *y) == 0;
}

int stance_sim_velocity(stance_run *r, const double *y)
{
    const stance_model *m = r->s->m;
    const size_t bytes = (size_t)m->nq * sizeof *y;
    stance_data_set_state(m, r->d, y, y + m->nq);
    stance_kinematics(m, r->d);
    stance_paths_eval(m, r->d, r->geom, r->lmt, r->vmt);
    memcpy(r->kin_y, y, 2 * bytes);
    r->kin_epoch = r->d->kin_epoch;
    r->stage = STANCE_STAGE_VELOCITY;
    return 0;
}

/* the floor's contact wrench on every mesh, added to d->fext; r->wrench, r->cstats */
static void contact_forces(stance_run *r, double t)
{
    const stance_sim *s = r->s;
    const stance_model *m = s->m;
    stance_data *d = r->d;
    stance_plane pl;
    int i, k;
    floor_at(s, t, &pl);
    memcpy(r->floor_pos, pl.pos, sizeof pl.pos);
    memcpy(r->floor_vel, pl.vel, sizeof pl.vel);
    memset(&r->cstats, 0, sizeof r->cstats);
    d->has_Iadd = s->implicit_contact;
    for (k = 0; k < s->contact->nmesh; k++) {
        int b = s->mesh_body[k];
        stance_body_state bs;
        stance_contact_stats st;
        memcpy(bs.R, d->xmat[b], sizeof bs.R);
        memcpy(bs.p, d->xpos[b], sizeof bs.p);
        stm_m3_mulv(d->xmat[b], d->v[b], bs.w);
        stm_m3_mulv(d->xmat[b], d->v[b] + 3, bs.v);
        if (s->implicit_contact) {
            double dvel[36];
            stance_contact_wrench_deriv(&s->contact->mesh[k], &s->contact->par, &bs, &pl,
                                        r->wrench[k], dvel, NULL, &st);
            implicit_terms(m, d, b, dvel, s->h);
        } else {
            stance_contact_wrench(&s->contact->mesh[k], &s->contact->par, &bs, &pl,
                                  r->wrench[k], &st);
        }
        for (i = 0; i < 6; i++) d->fext[b][i] += r->wrench[k][i];
        r->cstats.nodes += st.nodes;
        r->cstats.tested += st.tested;
        r->cstats.contact += st.contact;
        r->cstats.active += st.active;
    }
}

/* the controller's output u (nmtu) at t from its inputs (L, Ld), delayed: Eqs 1-3 of
 * the run's controller, or the user's controller (clamped to [0, 1], a NaN passed on).
 * 0, or 1 if a result is bad */
static int control_eval(stance_run *r, double t, const double *L, const double *Ld)
{
    const stance_sim *s = r->s;
    stance_control_input in;
    int i, bad;
    if (!s->control) return stance_controller_eval(run_ctl(r), L, Ld, s->L0, r->u) != 0;
    in.t = t;
    in.nmtu = s->m->nmtu;
    in.L = L;
    in.Ld = Ld;
    in.L0 = s->L0;
    in.vmax = s->ctl.vmax;
    in.tau = s->tau;
    bad = s->control(s->control_user, &in, r->u) != 0;
    for (i = 0; i < in.nmtu; i++) {
        if (r->u[i] < 0.0) r->u[i] = 0.0;
        else if (r->u[i] > 1.0) r->u[i] = 1.0;
        else if (!(r->u[i] == r->u[i])) bad = 1;
    }
    return bad;
}

/* the force stage at the run's velocity stage for y (checked by the caller) */
void stance_sim_curves(const stance_sim *s, int i, stance_muscle_curves *c)
{
    const int *src = s->curve_src[i];
    c->fl = &s->mus[src[0]].fl;
    c->fv = &s->mus[src[1]].fv;
    c->fpe = &s->mus[src[2]].fpe;
    c->ft = &s->mus[src[3]].ft;
}

static int forces_at(stance_run *r, double t, const double *y, double *dydt)
{
    const stance_sim *s = r->s;
    const stance_model *m = s->m;
    stance_data *d = r->d;
    const int nq = m->nq, na = m->nmtu;
    const double *Ls = r->lmt, *Lds = r->vmt;
    double delayed[2 * STANCE_MAX_MTU], F[STANCE_MAX_MTU], lm[STANCE_MAX_MTU];
    stance_muscle_curves cv[STANCE_MAX_MTU];
    int i, bad = 0;

    /* the controller reads its inputs as they were τ_fb + τ_trans ago */
    if (s->tau > 0) {
        if (stance_delay_read(r->delay, t - s->tau, delayed) != STANCE_DELAY_OK) return -1;
        Ls = delayed;
        Lds = delayed + na;
    }
    if (control_eval(r, t, Ls, Lds)) bad = 1;

    /* muscles: activation dynamics and the fiber-tendon equilibrium */
    for (i = 0; i < na; i++) {
        lm[i] = s->lmadr[i] >= 0 ? y[s->lmadr[i]] : 0.0;
        stance_sim_curves(s, i, &cv[i]);
    }
    stance_muscles_eval_forces(na, s->mus, cv, r->lmt, r->vmt, y + 2 * nq, lm, r->mo);
    for (i = 0; i < na; i++) {
        int fl = r->mo[i].flags;
        if (fl & STANCE_MUSCLE_BADINPUT) bad = 1;
        if (fl & STANCE_MUSCLE_NOCONV) r->muscle_faults++;
        F[i] = r->mo[i].tendon_force;
        dydt[2 * nq + i] = stance_activation_deriv(&s->mus[i], y[2 * nq + i], r->u[i]);
        if (s->lmadr[i] >= 0) dydt[s->lmadr[i]] = r->mo[i].fiber_velocity;
    }

    /* forces on the skeleton: muscles along their paths, the coordinate limits, the
     * bushings, the floor under the feet */
    memset(d->fext, 0, sizeof d->fext);
    memset(d->tau, 0, sizeof d->tau);
    stance_paths_apply(m, r->geom, F, d->fext, d->tau);
    stance_limits_apply(m, d->q, d->qd, d->tau);
    stance_bushings_apply(m, d);
    contact_forces(r, t);
    stance_data_mark_forces(d);
    r->stage = STANCE_STAGE_FORCE;
    return bad;
}

/* the acceleration stage at the run's force stage for y (checked by the caller) */
static int acceleration_at(stance_run *r, const double *y, double *dydt)
{
    const stance_model *m = r->s->m;
    stance_data *d = r->d;
    const int nq = m->nq;
    int bad = 0;
    if (stance_aba_current(m, d)) bad = 1;
    memcpy(dydt, y + nq, (size_t)nq * sizeof *y);
    memcpy(dydt + nq, d->qdd, (size_t)nq * sizeof *y);
    r->stage = STANCE_STAGE_ACCELERATION;
    return bad;
}

int stance_sim_forces(stance_run *r, double t, const double *y, double *dydt)
{
    if (!run_at(r, STANCE_STAGE_VELOCITY, y)) return STANCE_STAGE_ERR;
    return forces_at(r, t, y, dydt);
}

int stance_sim_acceleration(stance_run *r, const double *y, double *dydt)
{
    if (!run_at(r, STANCE_STAGE_FORCE, y)) return STANCE_STAGE_ERR;
    return acceleration_at(r, y, dydt);
}

/* the three stages in order: each follows the one before at the same y, so the stage
 * checks of the public entry points are not repeated on this, the hot path */
int stance_sim_deriv(void *ctx, double t, const double *y, double *dydt)
{
    stance_run *r = ctx;
    int bad;
    stance_sim_velocity(r, y);
    bad = forces_at(r, t, y, dydt);
    if (bad < 0) return -1;
    if (acceleration_at(r, y, dydt)) bad = 1;
    return bad;
}

void stance_run_sync(stance_run *r)
{
    stance_sim_deriv(r, r->t, r->y, r->dydt);
}

double stance_run_com_height(const stance_run *r)
{
    double com[3], vcom[3];
    stance_com(r->s->m, r->d, com, vcom);
    return com[1] - r->s->floor_y;
}

/* the integrand of Eq 12 at state y */
static double jpos_integrand(const stance_sim *s, const double *y)
{
    return stance_objective_jpos_integrand(s->njoint, s->joint_dof, y, s->q0);
}

/* the controller's inputs (L, dL/dt) at the run's current state, into the delay line */
static int push_delay(stance_run *r)
{
    double v[2 * STANCE_MAX_MTU];
    const int na = r->s->m->nmtu;
    if (!r->delay) return 0;
    memcpy(v, r->lmt, (size_t)na * sizeof *v);
    memcpy(v + na, r->vmt, (size_t)na * sizeof *v);
    return stance_delay_push(r->delay, r->t, v) == STANCE_DELAY_ERR_ORDER ? -1 : 0;
}

void stance_run_reset(stance_run *r)
{
    const stance_sim *s = r->s;
    const stance_model *m = s->m;
    const int nq = m->nq;
    double zero[STANCE_MAX_MTU];
    int i;
    r->t = 0.0;
    stance_data_init(m, r->d);
    memset(r->y, 0, (size_t)s->ny * sizeof *r->y);
    memcpy(r->y, s->q0, (size_t)nq * sizeof *r->y);
    stance_sim_velocity(r, r->y);
    /* at rest in the initial posture the controller outputs clamp(u_ff) (a user's
     * controller: its output for L0 at rest): start there */
    memset(zero, 0, sizeof zero);
    control_eval(r, 0.0, s->L0, zero);
    for (i = 0; i < m->nmtu; i++) {
        const stance_muscle_params *p = &s->mus[i];
        double a = r->u[i] < p->a_min ? p->a_min : r->u[i], lm;
        r->y[2 * nq + i] = a;
        stance_muscle_equilibrium(p, r->lmt[i], a, &lm, NULL);
        if (s->lmadr[i] >= 0) r->y[s->lmadr[i]] = lm;
    }
    if (r->delay) {
        stance_delay_clear(r->delay);
        push_delay(r);
    }
    stance_integrator_reset(r->it);
    stance_integrator_reset_stats(r->it);
    if (r->stiff) stance_stiff_reset(r->stiff);
    r->muscle_faults = 0;
    r->jpos = 0.0;
    r->jpos_prev_integrand = 0.0;
    r->t_prev = 0.0;
    r->fell = 0;
    r->t_fall = s->duration;
    r->com_min = INFINITY;
    r->next_output = 0.0;
    r->noutput = 0;
}

int stance_run_accept(stance_run *r, double t, const double *y)
{
    const stance_sim *s = r->s;
    r->t = t;
    if (y != r->y) memcpy(r->y, y, (size_t)s->ny * sizeof *y);
    /* the delay line (and the objective) need only the kinematics and the muscle paths
     * at the accepted state; a recorder gets a full evaluation (stance_run_sync). The
     * step's last evaluation is usually at this very state (DOPRI5's FSAL stage): then
     * they are already there, bit for bit, and are not computed again */
    if (!run_at(r, STANCE_STAGE_VELOCITY, y)) stance_sim_velocity(r, y);
    return push_delay(r);
}

/* Output times are landed on by the steps, except with DOPRI5, whose rows are
 * interpolated: then the steps, and so the trajectory and J, do not depend on whether
 * or how often the run is recorded (the optimizer's runs are not recorded). */
static int dense_output(const stance_run *r)
{
    return (r->it->method == STANCE_INT_DOPRI5 || r->it->method == STANCE_INT_ROS3)
        && r->it->adaptive;
}

/* one recorded row at (t_out, the state there): the recorder gets a full evaluation
 * (stance_run_sync); what it costs is not counted in the run's statistics */
static int record_at(stance_run *r, double t_out, double *y_out)
{
    double t = r->t, *y = r->y;
    long faults = r->muscle_faults;
    int rc;
    r->t = t_out;
    r->y = y_out;
    stance_run_sync(r);
    rc = r->record(r->record_ctx, r);
    r->t = t;
    r->y = y;
    r->muscle_faults = faults;
    return rc;
}

/* the rows due in the step that has just ended at t (at most one when steps land) */
static int record_outputs(stance_run *r, double t)
{
    const stance_sim *s = r->s;
    while (t >= r->next_output - 1e-12) {
        double t_out = t, *y_out = r->y;
        if (r->next_output < t - 1e-12) {
            t_out = r->next_output;
            y_out = r->yout;
            if (stance_integrator_dense(r->it, t_out, y_out)) return -1;
        }
        if (record_at(r, t_out, y_out)) return 2;
        r->noutput++;
        r->next_output = (double)r->noutput * s->output_dt;
    }
    return 0;
}

/* after every accepted step: delay line, objective, fall test, recording */
static int after_step(void *ctx, double t, const double *y)
{
    stance_run *r = ctx;
    const stance_sim *s = r->s;
    double g, h;
    int rc;
    if (stance_run_accept(r, t, y)) return -1;
    /* J_pos by the trapezoidal rule over the accepted steps */
    g = jpos_integrand(s, y);
    r->jpos += stance_objective_trapezoid(r->t_prev, r->jpos_prev_integrand, t, g);
    r->jpos_prev_integrand = g;
    r->t_prev = t;
    h = stance_run_com_height(r);
    if (h < r->com_min) r->com_min = h;
    if (r->record && (rc = record_outputs(r, t)) != 0) return rc;
    if (r->progress) r->progress(r->progress_ctx, r);
    if (stance_objective_fell(h)) {
        r->fell = 1;
        r->t_fall = t;
        return 1;
    }
    return 0;
}

static double next_stop(void *ctx, double t)
{
    const stance_run *r = ctx;
    const stance_sim *s = r->s;
    double stop = INFINITY;
    if (r->record && s->output_dt > 0 && r->next_output > t && !dense_output(r))
        stop = r->next_output;
    if (s->pert.enabled && s->pert.onset > t && s->pert.onset < stop) stop = s->pert.onset;
    return stop;
}

/* the integrator set up for the run, the recorder shown the initial state: what comes
 * before the first step. 1 if the recorder failed there */
static int run_begin(stance_run *r)
{
    const stance_sim *s = r->s;
    stance_integrator *it = r->it;
    int rec_failed = 0;
    r->wall_t0 = stance_clock_seconds();
    it->method = s->method;
    it->adaptive = (s->method == STANCE_INT_MERSON || s->method == STANCE_INT_DOPRI5
                    || s->method == STANCE_INT_ROS3);
    it->f = stance_sim_deriv;
    it->w_prepare = r->stiff ? stance_stiff_prepare : NULL;
    it->w_solve = r->stiff ? stance_stiff_solve : NULL;
    it->post_step = after_step;
    it->next_stop = next_stop;
    it->ctx = r;
    it->rtol = s->rtol;
    it->atol = s->atol;
    it->h = s->h;
    it->hmax = s->hmax > 0 ? s->hmax : INFINITY;
    /* ros34pw2 steps as far as its error estimate allows, and that estimate sees neither
     * the delay line's interpolation nor an error's return through the delayed loop */
    if (s->tau > 0 && s->method == STANCE_INT_ROS3 && !s->delay_cap_off
        && it->hmax > stance_sim_delay_hmax(s->tau, s->rtol))
        it->hmax = stance_sim_delay_hmax(s->tau, s->rtol);
    it->npos = s->m->nq;
    it->pos_rate_is_vel = 1;
    /* PI step-size control (Hairer's DOPRI5 setting): where stability, not accuracy,
     * limits the step it saves 9-12 % of the evaluations at the same accuracy */
    it->pi_beta = 0.04;
    /* the recorder sees the initial state */
    stance_run_sync(r);
    r->jpos_prev_integrand = jpos_integrand(s, r->y);
    r->com_min = stance_run_com_height(r);
    if (r->record) {
        if (r->record(r->record_ctx, r)) rec_failed = 1;
        r->noutput = 1;
        r->next_output = s->output_dt > 0 ? s->output_dt : INFINITY;
    }
    return rec_failed;
}

/* the result of a run that ended with integrator status st; -1 if a recorder failed */
static int run_finish(stance_run *r, int st, int rec_failed, stance_result *res)
{
    const stance_sim *s = r->s;
    stance_integrator *it = r->it;
    memset(res, 0, sizeof *res);
    if (st == STANCE_INT_STOPPED && !r->fell) rec_failed = 1;
    res->int_status = st;
    if (st < 0) {
        /* a numerical blow-up: reported as such, scored as a fall at the last good time */
        res->blowup = 1;
        r->fell = 1;
        r->t_fall = r->t > 0 ? r->t : it->t_fail;
    }
    res->t_end = r->t;
    res->stood = !r->fell;
    res->j_pos = r->jpos;
    res->j = stance_objective_j(s->duration, r->fell ? r->t_fall : s->duration, r->jpos,
                                &res->t_fall, &res->j_fail);
    res->com_min = r->com_min;
    res->steps = it->naccept;
    res->rejected = it->nreject;
    res->evaluations = it->nfev;
    res->muscle_faults = r->muscle_faults;
    res->wall_s = stance_clock_seconds() - r->wall_t0;
    /* the recorder sees the final state if it was not on an output time */
    if (r->record && !rec_failed && r->next_output - s->output_dt < r->t - 1e-12) {
        stance_run_sync(r);
        if (r->record(r->record_ctx, r)) rec_failed = 1;
    }
    return rec_failed ? -1 : 0;
}

int stance_run_simulate(stance_run *r, stance_result *res)
{
    double t;
    int rec_failed = run_begin(r), st;
    t = r->t;
    st = rec_failed ? STANCE_INT_OK : stance_integrate(r->it, &t, r->y, r->s->duration);
    return run_finish(r, st, rec_failed, res);
}

void stance_run_begin(stance_run *r)
{
    r->piece_rec_failed = run_begin(r);
    r->piece_ended = r->piece_rec_failed;
    r->piece_status = STANCE_INT_OK;
}

int stance_run_advance(stance_run *r, double until)
{
    stance_integrator *it = r->it;
    const double t_end = r->s->duration;
    long faults;
    /* stance_integrate's loop, one step at a time */
    while (!r->piece_ended && r->t < until) {
        double t = r->t, lim = t_end;
        int rc;
        if (!(t < t_end)) { r->piece_ended = 1; break; }
        if (it->next_stop) {
            double st = it->next_stop(it->ctx, t);
            if (st > t && st < lim) lim = st;
        }
        rc = stance_integrator_step(it, &t, r->y, lim);
        if (rc != STANCE_INT_OK) {
            r->piece_status = rc;
            r->piece_ended = 1;
        } else if (after_step(r, t, r->y) != 0) {
            r->piece_status = STANCE_INT_STOPPED;
            r->piece_ended = 1;
        } else if (!(t < t_end)) {
            r->piece_ended = 1;
        }
    }
    /* the diagnostics at the accepted state, not counted in the run's statistics */
    faults = r->muscle_faults;
    stance_run_sync(r);
    r->muscle_faults = faults;
    if (!r->piece_ended) return 0;
    return r->piece_rec_failed || (r->piece_status == STANCE_INT_STOPPED && !r->fell) ? -1 : 1;
}

int stance_run_finish(stance_run *r, stance_result *res)
{
    return run_finish(r, r->piece_status, r->piece_rec_failed, res);
}
