/* Tests of the embedding API (src/sim/trial.c) and the run in pieces (stance_run_begin,
 * _advance, _finish of src/sim/sim.c) on the shipped world, 40 + 40 ms delays, short
 * perturbed runs:
 *  - a trial run whole, and cut into pieces (every 0.05 s, and at uneven times), ends
 *    with the bits of stance_run_simulate on its own sim and run (result, steps,
 *    evaluations, the final state); run again after a reset, the same bits;
 *  - a user controller (the hook) that computes Eqs 1-3 itself, written out here from
 *    the paper, gives the bits of the built-in controller; one that returns u_ff alone
 *    (the feedback gains zero) the bits of a controller file with zero gains;
 *  - the hook sees its inputs delayed: at every call t - tau <= the newest time the run
 *    had accepted (no input from the future), L = L0 and Ld = 0 at t = 0;
 *  - nothing is allocated by reset, advance and the readers (glibc: the allocation
 *    functions counted; not under the sanitizers);
 *  - the readers: the mass center height is stance_run_com_height's; at t = 0 the feet
 *    carry the body's weight (sum of the vertical contact forces = m g within 1 %);
 *    coordinate and muscle names round-trip through their indices; out-of-range
 *    indices give NaN, NULL or -1;
 *  - errors: a missing controller file, a controller for another model, a bad data
 *    folder: NULL with a message naming what was wrong.
 * Prints "test_trial: N passed, N failed". */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "stance/base/error.h"
#include "stance/sim/trial.h"

#define CTL "params/study/knee_limit/paper_40/uff_balanced_n4.97/270/best.txt"

/* Allocations counted (glibc, not under a sanitizer, which has its own malloc): this
 * program's malloc, calloc and realloc take the place of the C library's for the whole
 * process and pass on to glibc's own entry points. */
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define COUNT_ALLOCS 1
extern void *__libc_malloc(size_t n);
extern void *__libc_calloc(size_t k, size_t n);
extern void *__libc_realloc(void *p, size_t n);
static long nalloc;
void *malloc(size_t n) { nalloc++; return __libc_malloc(n); }
void *calloc(size_t k, size_t n) { nalloc++; return __libc_calloc(k, n); }
void *realloc(void *p, size_t n) { nalloc++; return __libc_realloc(p, n); }
#endif

/* the same bits of two results (wall time aside) */
static int same_result(const stance_result *a, const stance_result *b)
{
    return a->stood == b->stood && a->blowup == b->blowup && a->t_end == b->t_end
           && a->t_fall == b->t_fall && a->j == b->j && a->j_pos == b->j_pos
           && a->j_fail == b->j_fail && a->steps == b->steps && a->rejected == b->rejected
           && a->evaluations == b->evaluations && a->com_min == b->com_min;
}

static void spec_short(stance_trial_spec *sp)
{
    stance_trial_spec_default(sp);
    sp->controller_file = CTL;
    sp->run.duration = 0.8;
    sp->run.onset = 0.2;
    sp->run.direction_deg = 90;
}

/* Eqs 1-3 (Kaminishi et al. 2019) for every muscle, from the paper */
static int eqs_1_3(void *user, const stance_control_input *in, double *u)
{
    const stance_controller *c = user;
    int i;
    for (i = 0; i < in->nmtu; i++) {
        int g = c->group[i];
        double v = c->uff[i] + c->kp[g] * (in->L[i] - in->L0[i]) / in->L0[i]
                   + c->kd[g] * in->Ld[i] / in->vmax[i];
        u[i] = v < 0 ? 0 : v > 1 ? 1 : v;
    }
    return 0;
}

static int uff_only(void *user, const stance_control_input *in, double *u)
{
    const stance_controller *c = user;
    int i;
    for (i = 0; i < in->nmtu; i++) u[i] = c->uff[i];
    return 0;
}

/* what the hook saw */
typedef struct {
    const stance_controller *c;
    const stance_trial *t;
    int calls, future, start_bad;
} watch;

static int watching(void *user, const stance_control_input *in, double *u)
{
    watch *wt = user;
    const stance_run *r = wt->t ? stance_trial_state(wt->t) : NULL;
    int i;
    wt->calls++;
    if (r && in->t > 0 && in->t - in->tau > r->t + 1e-12) wt->future++;
    if (in->t == 0)
        for (i = 0; i < in->nmtu; i++)
            if (in->L[i] != in->L0[i] || in->Ld[i] != 0) wt->start_bad++;
    return eqs_1_3((void *)wt->c, in, u);
}

static void test_pieces(const stance_world *w)
{
    char err[STANCE_ERR_MAX];
    stance_trial_spec sp;
    stance_trial *t;
    stance_run *r;
    stance_result whole, a, b, c;
    double *y;
    int ny, k;
    spec_short(&sp);
    t = stance_trial_create(w, &sp, err, sizeof err);
    CHECK_MSG(t != NULL, "%s", err);
    if (!t) return;
    /* the reference: stance_run_simulate on a run of the trial's own sim */
    r = stance_run_create(stance_trial_sim(t));
    stance_run_reset(r);
    CHECK(stance_run_simulate(r, &whole) == 0);
    ny = stance_trial_sim(t)->ny;
    y = malloc((size_t)ny * sizeof *y);
    memcpy(y, r->y, (size_t)ny * sizeof *y);
    CHECK(whole.steps > 100 && whole.stood == 1);

    CHECK(stance_trial_run(t, &a) == 0);
    CHECK_MSG(same_result(&a, &whole), "whole trial: j %.17g / %.17g, steps %ld / %ld", a.j,
              whole.j, a.steps, whole.steps);
    CHECK(memcmp(stance_trial_state(t)->y, y, (size_t)ny * sizeof *y) == 0);
    CHECK(stance_trial_ended(t) && stance_trial_advance(t, 10) == 1);

    stance_trial_reset(t);
    CHECK(!stance_trial_ended(t) && stance_trial_time(t) == 0);
    k = 0;
#ifdef COUNT_ALLOCS
    {
        /* nothing allocated by reset, advance and the readers */
        long n0 = nalloc;
        double com[3], f[3];
        stance_trial_reset(t);
        stance_trial_advance(t, 0.3);
        stance_trial_com(t, com, NULL);
        stance_trial_foot_force(t, 0, f, NULL);
        CHECK_MSG(nalloc == n0, "%ld allocations while stepping", nalloc - n0);
        n0 = nalloc;
        free(malloc(8));
        CHECK(nalloc == n0 + 1);          /* the counter counts */
        stance_trial_reset(t);
    }
#endif
    while (!stance_trial_advance(t, 0.05 * ++k)) {
        CHECK(stance_trial_time(t) >= 0.05 * k);
        if (k == 8) {
            stance_result so_far;
            stance_trial_result(t, &so_far);
            CHECK(so_far.t_end == stance_trial_time(t) && so_far.j_pos > 0
                  && so_far.j_pos < whole.j_pos && so_far.stood == 1);
        }
    }
    stance_trial_result(t, &b);
    CHECK_MSG(same_result(&b, &whole), "every 0.05 s: j %.17g / %.17g", b.j, whole.j);
    CHECK(memcmp(stance_trial_state(t)->y, y, (size_t)ny * sizeof *y) == 0);
    CHECK(k >= 16);

    stance_trial_reset(t);
    {
        static const double cut[] = { 0.0, 1e-4, 0.2, 0.2, 0.2000001, 0.33, 0.71 };
        for (k = 0; k < (int)(sizeof cut / sizeof cut[0]); k++) CHECK(stance_trial_advance(t, cut[k]) == 0);
    }
    stance_trial_run(t, &c);
    CHECK_MSG(same_result(&c, &whole), "uneven cuts: j %.17g / %.17g", c.j, whole.j);
    CHECK(memcmp(stance_trial_state(t)->y, y, (size_t)ny * sizeof *y) == 0);

    free(y);
    stance_run_free(r);
    stance_trial_free(t);
}

static void test_hook(const stance_world *w)
{
    char err[STANCE_ERR_MAX];
    stance_trial_spec sp;
    stance_trial *t;
    stance_controller *c = malloc(sizeof *c), *z = malloc(sizeof *z);
    stance_result builtin, hooked, zero, uffr;
    watch wt;
    int g;
    spec_short(&sp);
    CHECK(stance_controller_load(CTL, w->m, c, err, sizeof err) == 0);
    t = stance_trial_create(w, &sp, err, sizeof err);
    stance_trial_run(t, &builtin);
    stance_trial_free(t);

    memset(&wt, 0, sizeof wt);
    wt.c = c;
    sp.control = watching;
    sp.control_user = &wt;
    t = stance_trial_create(w, &sp, err, sizeof err);
    CHECK_MSG(t != NULL, "%s", err);
    wt.t = t;
    stance_trial_reset(t);
    stance_trial_run(t, &hooked);
    CHECK_MSG(same_result(&hooked, &builtin), "Eqs 1-3 by the hook: j %.17g / %.17g", hooked.j,
              builtin.j);
    CHECK(wt.calls >= hooked.evaluations && wt.future == 0 && wt.start_bad == 0);
    CHECK(stance_trial_sim(t)->tau == 0.08);
    stance_trial_free(t);

    /* u_ff alone = a controller with every gain zero */
    *z = *c;
    for (g = 0; g < STANCE_NGROUP; g++) z->kp[g] = z->kd[g] = 0;
    sp.control = NULL;
    sp.controller = z;
    t = stance_trial_create(w, &sp, err, sizeof err);
    stance_trial_run(t, &zero);
    stance_trial_free(t);
    sp.controller = c;
    sp.control = uff_only;
    sp.control_user = c;
    t = stance_trial_create(w, &sp, err, sizeof err);
    stance_trial_run(t, &uffr);
    stance_trial_free(t);
    CHECK_MSG(same_result(&zero, &uffr), "u_ff alone: j %.17g / %.17g", zero.j, uffr.j);
    CHECK(!same_result(&zero, &builtin));
    free(c);
    free(z);
}

static void test_readers(const stance_world *w)
{
    char err[STANCE_ERR_MAX];
    stance_trial_spec sp;
    stance_trial *t;
    double com[3], f[3], mom[3], fy = 0, mass = 0, pos[3];
    int k;
    spec_short(&sp);
    t = stance_trial_create(w, &sp, err, sizeof err);
    if (!t) return;
    CHECK(stance_trial_com(t, com, NULL) == stance_run_com_height(stance_trial_state(t)));
    CHECK(stance_trial_com(t, com, NULL) > 0.9);
    for (k = 0; k < stance_trial_nfoot(t); k++) {
        CHECK(stance_trial_foot_force(t, k, f, mom) == 0);
        fy += f[1];
    }
    for (k = 1; k < w->m->nbody; k++) mass += w->m->body_mass[k];
    CHECK_MSG(fabs(fy - mass * 9.80665) < 0.01 * mass * 9.80665, "feet carry %g N, weight %g N",
              fy, mass * 9.80665);
    CHECK(stance_trial_nfoot(t) == 2 && stance_trial_foot_name(t, 2) == NULL);
    CHECK(stance_trial_foot_force(t, 5, f, NULL) == -1 && f[1] == 0);
    CHECK(stance_trial_ncoord(t) == w->m->nq);
    for (k = 0; k < stance_trial_ncoord(t); k++)
        CHECK(stance_trial_coord_index(t, stance_trial_coord_name(t, k)) == k);
    k = stance_trial_coord_index(t, "knee_angle_r");
    CHECK(k >= 0 && stance_trial_coord(t, k) == w->q0[k] && stance_trial_coord_speed(t, k) == 0);
    CHECK(stance_trial_coord_index(t, "nosuch") == -1 && isnan(stance_trial_coord(t, -1)));
    CHECK(stance_trial_nmuscle(t) == 70);
    k = stance_trial_muscle_index(t, "soleus_r");
    CHECK(k >= 0 && !strcmp(stance_trial_muscle_name(t, k), "soleus_r"));
    CHECK(stance_trial_activation(t, k) > 0 && stance_trial_control(t, k) >= 0
          && stance_trial_muscle_force(t, k) > 0);
    CHECK(isnan(stance_trial_activation(t, 70)) && stance_trial_muscle_name(t, -1) == NULL);
    stance_trial_advance(t, 0.3);       /* in the translation (onset 0.2 s) */
    stance_trial_floor(t, pos, NULL);
    CHECK_MSG(pos[0] > 0 && fabs(pos[2]) < 1e-12 * pos[0], "%g %g", pos[0], pos[2]);   /* 90 deg: forward (x) */
    stance_trial_free(t);
}

static void test_errors(const stance_world *w)
{
    char err[STANCE_ERR_MAX];
    stance_trial_spec sp;
    stance_controller c;
    stance_trial_spec_default(&sp);
    sp.controller_file = "no/such.txt";
    CHECK(stance_trial_create(w, &sp, err, sizeof err) == NULL);
    CHECK_MSG(strstr(err, "no/such.txt") != NULL, "%s", err);
    memset(&c, 0, sizeof c);
    c.nmtu = 3;
    sp.controller = &c;
    CHECK(stance_trial_create(w, &sp, err, sizeof err) == NULL);
    CHECK_MSG(strstr(err, "the controller is for 3 muscles, the model has 70") != NULL, "%s", err);
    sp.controller = NULL;
    sp.controller_file = NULL;
    sp.data = "no/such/data";
    CHECK(stance_trial_create(w, &sp, err, sizeof err) == NULL);
    CHECK_MSG(strstr(err, "no/such/data: no such folder") != NULL, "%s", err);
    CHECK(stance_world_load_default("no/such/data", err, sizeof err) == NULL);
    CHECK_MSG(strstr(err, "no/such/data: no such folder") != NULL, "%s", err);
    sp.data = NULL;
    sp.run.duration = 0;
    CHECK(stance_trial_create(w, &sp, err, sizeof err) == NULL);
    CHECK_MSG(strstr(err, "duration") != NULL, "%s", err);
}

int main(void)
{
    char err[STANCE_ERR_MAX];
    stance_world *w = stance_world_load_default("params", err, sizeof err), *w2;
    stance_world_free(w);
    /* the knee_limit world of the study's controllers */
    w = stance_world_load("params/model/gait2392_70", "params/limits/demers2017.txt",
                          "params/contact", "params/posture/knee_limit.txt", err, sizeof err);
    CHECK_MSG(w != NULL, "%s", err);
    if (!w) return check_report("test_trial");
    w2 = stance_world_load_default(NULL, err, sizeof err);
    CHECK_MSG(w2 != NULL && w2->m->nmtu == 70, "%s", err);
    stance_world_free(w2);
    test_pieces(w);
    test_hook(w);
    test_readers(w);
    test_errors(w);
    stance_world_free(w);
    return check_report("test_trial");
}
