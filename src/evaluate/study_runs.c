/* stance — the simulations of a study, in parallel, recorded
 * (include/stance/evaluate/study_runs.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stance/base/clock.h"
#include "stance/base/pool.h"
#include "stance/evaluate/study_runs.h"
#include "stance/muscle/path.h"

#define NDIR STANCE_EVAL_NDIR
#define NMUS STANCE_EVAL_NMUSCLE
#define RUN_NOT_MADE (-100)

int stance_study_runs_init(stance_study_runs *R, const stance_world *w,
                           const stance_sim_settings *st, int robustness, char *err,
                           size_t errlen)
{
    int k, i;
    R->w = w;
    R->st = *st;
    R->robustness = robustness;
    for (k = 0; k < NMUS; k++) {
        R->mus[k] = -1;
        for (i = 0; i < w->m->nmtu; i++)
            if (!strcmp(w->m->mtu_name[i], stance_eval_muscle_name[k])) R->mus[k] = i;
        if (R->mus[k] < 0) {
            snprintf(err, errlen, "the model has no muscle %s (%s)", stance_eval_muscle_name[k],
                     stance_eval_muscle_abbr[k]);
            return -1;
        }
    }
    for (k = 0; k < 2; k++) {
        const char *nm = k ? "ankle_angle_l" : "ankle_angle_r";
        R->ankle_c[k] = stance_coord_index(w->m, nm);
        R->ankle_dof[k] = R->ankle_c[k] >= 0 ? w->m->coord_dof[R->ankle_c[k]] : -1;
        if (R->ankle_dof[k] < 0) {
            snprintf(err, errlen, "the model has no free coordinate %s", nm);
            return -1;
        }
    }
    return 0;
}

/* a run's recording buffers; -1 out of memory */
static int alloc_buffers(stance_study_run *J, int cap, int pcap)
{
    J->cap = cap;
    J->t = malloc(sizeof(double) * (size_t)cap);
    J->act = malloc(sizeof(double) * (size_t)cap * NMUS);
    if (!J->t || !J->act) return -1;
    if (J->dir != STANCE_STUDY_K270) return 0;
    J->passive = 1;
    J->pcap = pcap;
    J->pt = malloc(sizeof(double) * (size_t)pcap);
    J->pth = malloc(sizeof(double) * (size_t)pcap * 2);
    J->pdth = malloc(sizeof(double) * (size_t)pcap * 2);
    J->pddth = malloc(sizeof(double) * (size_t)pcap * 2);
    J->ptq = malloc(sizeof(double) * (size_t)pcap * 2);
    return !J->pt || !J->pth || !J->pdth || !J->pddth || !J->ptq ? -1 : 0;
}

int stance_study_runs_alloc(stance_study_runs *R, const stance_study *S, char *err,
                            size_t errlen)
{
    const double span = STANCE_EVAL_RESP_T1 - STANCE_EVAL_BASE_T0;
    const int cap = (int)ceil(span / R->st.output_dt) + 8;
    const int pcap = (int)ceil(STANCE_EVAL_PASSIVE_T1 / R->st.output_dt) + 8;
    int j;
    R->S = S;
    R->nrun = S->nuff * NDIR;
    R->run = calloc((size_t)(R->nrun > 0 ? R->nrun : 1), sizeof *R->run);
    R->todo = calloc((size_t)(R->nrun > 0 ? R->nrun : 1), sizeof *R->todo);
    R->done = calloc((size_t)(R->nrun > 0 ? R->nrun : 1), sizeof *R->done);
    if (!R->run || !R->todo || !R->done) { snprintf(err, errlen, "out of memory"); return -1; }
    for (j = 0; j < R->nrun; j++) {
        stance_study_run *J = &R->run[j];
        J->uff = j / NDIR;
        J->dir = j % NDIR;
        J->source = S->source[J->uff][J->dir];
        J->ctl = S->ctl[J->uff][J->dir];
        if (J->source == STANCE_STUDY_SRC_NONE) continue;
        R->todo[R->ntodo++] = j;
        if (alloc_buffers(J, cap, pcap)) { snprintf(err, errlen, "out of memory"); return -1; }
    }
    return 0;
}

int stance_study_runs_count(const stance_study_runs *R)
{
    return R->ntodo;
}

/* what the recorder of a run sees */
typedef struct {
    const stance_study_runs *R;
    stance_study_run *J;
} recording;

/* the Eq 18 samples of both ankles at this output row */
static void record_passive(const stance_study_runs *E, stance_study_run *J, const stance_run *r)
{
    const stance_sim *s = r->s;
    const stance_model *m = s->m;
    const int nq = m->nq, i0 = J->np;
    int side;
    J->pt[i0] = r->t;
    for (side = 0; side < 2; side++) {
        double f0[STANCE_MAX_MTU], aff[STANCE_MAX_MTU], fl[STANCE_MAX_MTU], fv[STANCE_MAX_MTU];
        double fpe[STANCE_MAX_MTU], arm[STANCE_MAX_MTU];
        const int dof = E->ankle_dof[side];
        int i;
        for (i = 0; i < m->nmtu; i++) {
            double a = stance_path_moment_arm(m, r->d, i, E->ankle_c[side]);
            f0[i] = s->mus[i].fmax;
            aff[i] = stance_eval_ff_activation(s->ctl.uff[i], s->mus[i].a_min);
            fl[i] = r->mo[i].fl;
            fv[i] = r->mo[i].fv;
            fpe[i] = r->mo[i].fpe;
            arm[i] = isfinite(a) ? a : 0.0;
        }
        J->pth[2 * i0 + side] = r->y[dof];
        J->pdth[2 * i0 + side] = r->y[nq + dof];
        J->pddth[2 * i0 + side] = r->dydt[nq + dof];
        J->ptq[2 * i0 + side] = stance_eval_passive_torque(m->nmtu, f0, aff, fl, fv, fpe, arm);
    }
    J->np++;
}

/* the recorder of every run */
static int record(void *ctx, const stance_run *r)
{
    const recording *rc = ctx;
    const stance_study_runs *E = rc->R;
    stance_study_run *J = rc->J;
    const stance_model *m = r->s->m;
    const int nq = m->nq;
    const double t = r->t, on = E->st.onset, dt = E->st.output_dt;
    int k;
    if (t >= on + STANCE_EVAL_BASE_T0 - 1.5 * dt && t <= on + STANCE_EVAL_RESP_T1 + 1.5 * dt
        && J->n < J->cap) {
        J->t[J->n] = t;
        for (k = 0; k < NMUS; k++) J->act[J->n * NMUS + k] = r->y[2 * nq + E->mus[k]];
        J->n++;
    }
    if (!J->passive || t < on - 1e-9) return 0;
    if (!J->have_h) {
        J->have_h = stance_eval_above_ankle(m, r->d, &J->mass, &J->h) == 0;
    }
    if (t <= on + STANCE_EVAL_PASSIVE_T1 + 1e-9 && J->np < J->pcap) record_passive(E, J, r);
    return 0;
}

/* one run of ctl under settings st, recorded by rec (may be NULL): the run's status
 * (stance_run_simulate), or RUN_NOT_MADE with a message when the sim or the run cannot
 * be made */
static int run_once(const stance_study_runs *E, const stance_controller *ctl,
                    const stance_sim_settings *st, stance_record_fn rec, void *ctx,
                    stance_result *res, char *err, size_t len)
{
    stance_sim *sim = stance_world_sim(E->w, ctl, st, err, len);
    stance_run *r = sim ? stance_run_create(sim) : NULL;
    int status;
    if (!r) {
        if (sim) snprintf(err, len, "out of memory");
        free(sim);
        return RUN_NOT_MADE;
    }
    r->record = rec;
    r->record_ctx = ctx;
    stance_run_reset(r);
    status = stance_run_simulate(r, res);
    stance_run_free(r);
    free(sim);
    return status;
}

/* ctl with every group's KP and KD times f */
static void scale_gains(const stance_controller *ctl, double f, stance_controller *out)
{
    int g;
    *out = *ctl;
    for (g = 0; g < STANCE_NGROUP; g++) {
        out->kp[g] *= f;
        out->kd[g] *= f;
    }
}

/* the robustness variants of run J, unrecorded (if one cannot be made the variants
 * stay "not run") */
static void run_variants(const stance_study_runs *E, stance_study_run *J)
{
    stance_controller scaled;
    int v;
    for (v = 0; v < STANCE_NROB; v++) {
        stance_sim_settings st = E->st;
        const stance_controller *ctl = J->ctl;
        char err[256];
        st.direction_deg = STANCE_EVAL_DIR_STEP * J->dir + (v == STANCE_ROB_DIR ? 1.0 : 0.0);
        if (v == STANCE_ROB_TOL) {
            st.rtol *= 0.5;
            st.atol *= 0.5;
        }
        if (v == STANCE_ROB_STILL) st.perturbed = 0;
        if (v == STANCE_ROB_SMALL) st.amplitude /= 3.0;
        if (v == STANCE_ROB_LONG) st.duration *= STANCE_ROB_LONG_FACTOR;
        if (v == STANCE_ROB_GAIN_UP || v == STANCE_ROB_GAIN_DOWN) {
            scale_gains(J->ctl, v == STANCE_ROB_GAIN_UP ? 1.0 + STANCE_ROB_GAIN_STEP
                                                        : 1.0 - STANCE_ROB_GAIN_STEP, &scaled);
            ctl = &scaled;
        }
        if (run_once(E, ctl, &st, NULL, NULL, &J->rob[v], err, sizeof err) == RUN_NOT_MADE)
            return;
    }
    J->rob_ran = 1;
}

/* the pool's task: run todo[task] */
static void run_task(void *ctx, int worker, int task)
{
    const stance_study_runs *E = ctx;
    stance_study_run *J = &E->run[E->todo[task]];
    stance_sim_settings st = E->st;
    recording rc;
    (void)worker;
    rc.R = E;
    rc.J = J;
    st.direction_deg = STANCE_EVAL_DIR_STEP * J->dir;
    J->status = run_once(E, J->ctl, &st, record, &rc, &J->res, J->err, sizeof J->err);
    if (J->status == RUN_NOT_MADE) {
        J->status = -1;
        return;
    }
    if (J->status) snprintf(J->err, sizeof J->err, "recording failed");
    J->ran = 1;
    if (E->robustness && !J->status) run_variants(E, J);
}

/* the pool's progress (serialised, right after a task finished, in the worker that ran
 * it): the one task newly marked done gets its line */
static void progress(void *ctx, int ndone, int ntask)
{
    stance_study_runs *E = ctx;
    int i;
    double el = stance_clock_seconds() - E->t_start;
    double left = ndone > 0 ? el / ndone * (ntask - ndone) : 0.0;
    for (i = 0; i < E->ntodo; i++) {
        stance_study_run *J = &E->run[E->todo[i]];
        if (!E->done[i] || J->reported) continue;
        J->reported = 1;
        fprintf(E->progress, "stance evaluate: %d of %d runs done, %.0f s elapsed, ~%.0f s left "
                "(%s %3d deg: %s%s)\n", ndone, ntask, el, left,
                E->S->name[J->uff], 30 * J->dir,
                J->status ? "error" : J->res.blowup ? "blow-up" : J->res.stood ? "stood" : "fell",
                J->source == STANCE_STUDY_SRC_MIRROR ? ", mirrored here" :
                J->source == STANCE_STUDY_SRC_MERGED_MIRROR ? ", merged mirror" : "");
    }
}

int stance_study_runs_run(stance_study_runs *R, int nthreads, FILE *progress_f, char *err,
                          size_t errlen)
{
    stance_pool *pool;
    int nthr = nthreads < R->ntodo ? nthreads : R->ntodo;
    if (nthr < 1) nthr = 1;
    pool = stance_pool_create(nthr, err, errlen);
    if (!pool) pool = stance_pool_create(1, err, errlen);   /* no threads: run here */
    if (!pool) return -1;
    R->progress = progress_f;
    R->t_start = stance_clock_seconds();
    stance_pool_run(pool, R->ntodo, run_task, R, R->done, NULL, progress_f ? progress : NULL, R);
    stance_pool_free(pool);
    return 0;
}

int stance_study_runs_failed(const stance_study_runs *R, char *err, size_t errlen)
{
    int k;
    for (k = 0; k < R->nrun; k++) {
        const stance_study_run *J = &R->run[k];
        if (J->source != STANCE_STUDY_SRC_NONE && (J->status || !J->ran)) {
            snprintf(err, errlen, "%s %d deg: %s", R->S->name[J->uff], 30 * J->dir,
                     J->err[0] ? J->err : "did not run");
            return -1;
        }
    }
    return 0;
}

void stance_study_runs_notes(const stance_study_runs *R, FILE *f, const char *who)
{
    int u, k;
    for (u = 0; u < R->S->nuff; u++)
        for (k = 0; k < NDIR; k++) {
            const stance_study_run *J = &R->run[u * NDIR + k];
            if (J->source == STANCE_STUDY_SRC_NONE)
                fprintf(f, "%s: note: %s has no controller for %d deg (nor its mirror %d deg)\n",
                        who, R->S->name[u], 30 * k, (int)stance_mirror_direction(30.0 * k));
            else if (J->ran && J->res.t_end < R->st.onset + STANCE_EVAL_RESP_T1 - 1e-9)
                fprintf(f, "%s: note: %s %d deg ended at %.3f s, before onset + 0.27 s: no Eq 13 value\n",
                        who, R->S->name[u], 30 * k, J->res.t_end);
        }
}

void stance_study_runs_free(stance_study_runs *R)
{
    int j;
    if (R->run)
        for (j = 0; j < R->nrun; j++) {
            stance_study_run *J = &R->run[j];
            free(J->t);
            free(J->act);
            free(J->pt);
            free(J->pth);
            free(J->pdth);
            free(J->pddth);
            free(J->ptq);
        }
    free(R->run);
    free(R->todo);
    free(R->done);
    R->run = NULL;
    R->todo = R->done = NULL;
}
