/* Tests of the search layer (src/search/batch.c, optimize.c, checkpoint.c, uff_stage.c)
 * and of the controller's writers and mirroring (src/control/controller_write.c,
 * mirror.c): a batch gives the same bits for 1, 2 and 3 threads
 * (and as a sim whose own controller is the candidate); the optimizer resumed from a
 * checkpoint ends with the same files, byte for byte, as an uninterrupted run, and
 * refuses existing, mismatched and corrupted checkpoints; a run at direction θ and
 * one at 180° − θ give mirrored activations (muscle i ↔ stance_mtu_mirror(i)), also
 * for an asymmetric u_ff against its mirrored controller; the
 * u_ff helpers (Eq 7 window mean, per-type average and ||u_ff||², selection at
 * equal intervals, file round trips). Short runs (0.2–0.3 s) keep it fast; nothing
 * depends on the model standing. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "check.h"
#include "stance/search/batch.h"
#include "stance/search/optimize.h"
#include "stance/search/uff_stage.h"
#include "stance/sim/world.h"

#define NCAND 7

static stance_world *load_world(void)
{
    char err[STANCE_ERR_MAX];
    /* the study's model (the 22 short tendons rigid), on which the runs below were measured */
    stance_world *w = stance_world_load("params/model/gait2392_70_rigid22", NULL, "params/contact",
                                        "params/posture/quiet_stance.txt", err, sizeof err);
    if (!w) fprintf(stderr, "test_search: %s\n", err);
    return w;
}

/* the Eq 8 controller with P, D, the shipped groups, u_ff = uff, delays tau_each */
static void eq8_controller(const stance_world *w, double P, double D, double uff,
                           double tau_each, stance_controller *c)
{
    char err[STANCE_ERR_MAX];
    int i;
    memset(c, 0, sizeof *c);
    c->nmtu = w->m->nmtu;
    if (stance_groups_load("params/controller/groups.txt", w->m, c->group, err, sizeof err))
        fprintf(stderr, "test_search: %s\n", err);
    stance_controller_vmax(w->m, c->vmax);
    stance_eq8_paper_gains(P, D, c->kp, c->kd);
    for (i = 0; i < c->nmtu; i++) c->uff[i] = uff;
    c->tau_fb = c->tau_trans = tau_each;
}

/* a 0.3 s run of the direction dir with onset 0.05 s: the quick problem of these tests */
static stance_sim *short_sim(const stance_world *w, const stance_controller *c, double dir,
                             stance_sim_settings *st, char *err, size_t errlen)
{
    stance_sim_settings_default(st);
    st->duration = 0.3;
    st->direction_deg = dir;
    st->onset = 0.05;
    return stance_world_sim(w, c, st, err, errlen);
}

static int same_bits(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

/* ------------------------------------------------------------ determinism */

static void test_threads(const stance_world *w)
{
    char err[STANCE_ERR_MAX];
    stance_controller *base = calloc(1, sizeof *base), *ctl = calloc(NCAND, sizeof *ctl);
    stance_job *jobs[3];
    stance_sim_settings st;
    stance_sim *sim;
    int t, k, nthreads[3] = { 1, 2, 3 };
    volatile sig_atomic_t cancel = 1;

    eq8_controller(w, 2, 2, 0.02, 0.04, base);
    sim = short_sim(w, base, 30, &st, err, sizeof err);
    CHECK_MSG(sim != NULL, "%s", err);
    if (!sim) return;
    for (k = 0; k < NCAND; k++) eq8_controller(w, 1.4 + 0.2 * k, 2.4 - 0.15 * k, 0.01 * k, 0.04, &ctl[k]);
    for (t = 0; t < 3; t++) {
        stance_batch *p = stance_batch_create(sim, nthreads[t], err, sizeof err);
        CHECK_MSG(p != NULL, "%s", err);
        jobs[t] = calloc(NCAND, sizeof *jobs[t]);
        if (!p) continue;
        CHECK(stance_batch_threads(p) == nthreads[t]);
        for (k = 0; k < NCAND; k++) jobs[t][k].ctl = &ctl[k];
        CHECK(stance_batch_run(p, jobs[t], NCAND, NULL, NULL, NULL) == 0);
        for (k = 0; k < NCAND; k++) CHECK(jobs[t][k].done && jobs[t][k].status == 0);
        /* a raised cancel flag: nothing starts */
        CHECK(stance_batch_run(p, jobs[t], NCAND, &cancel, NULL, NULL) == 1);
        for (k = 0; k < NCAND; k++) CHECK(!jobs[t][k].done);
        /* again, on the reused runs: the results of the first batch */
        for (k = 0; k < NCAND; k++) jobs[t][k].ctl = &ctl[NCAND - 1 - k];
        CHECK(stance_batch_run(p, jobs[t], NCAND, NULL, NULL, NULL) == 0);
        stance_batch_free(p);
    }
    /* the same J, bit for bit, whatever the thread count (batch order reversed) */
    for (t = 1; t < 3; t++)
        for (k = 0; k < NCAND; k++) {
            const stance_result *a = &jobs[0][k].res, *b = &jobs[t][k].res;
            CHECK_MSG(same_bits(a->j, b->j) && same_bits(a->j_pos, b->j_pos)
                      && same_bits(a->t_fall, b->t_fall) && a->steps == b->steps
                      && a->evaluations == b->evaluations,
                      "candidate %d: %d threads J %.17g, 1 thread J %.17g", k, nthreads[t], b->j, a->j);
        }
    /* the override equals a sim whose own controller is the candidate; candidates differ */
    for (k = 0; k < NCAND; k += 3) {
        stance_sim *own = stance_world_sim(w, &ctl[NCAND - 1 - k], &st, err, sizeof err);
        stance_run *r = own ? stance_run_create(own) : NULL;
        stance_result res;
        CHECK(r != NULL);
        if (!r) { free(own); continue; }
        stance_run_reset(r);
        CHECK(stance_run_simulate(r, &res) == 0);
        CHECK_MSG(same_bits(res.j, jobs[0][k].res.j), "candidate %d: own sim J %.17g, override %.17g",
                  k, res.j, jobs[0][k].res.j);
        stance_run_free(r);
        free(own);
    }
    CHECK(!same_bits(jobs[0][0].res.j, jobs[0][1].res.j));
    printf("test_search: %d candidates, J %.6g .. %.6g, identical on 1, 2, 3 threads\n", NCAND,
           jobs[0][0].res.j, jobs[0][NCAND - 1].res.j);
    for (t = 0; t < 3; t++) free(jobs[t]);
    free(sim);
    free(ctl);
    free(base);
}

/* ------------------------------------------------------------ resume */

static int files_equal(const char *a, const char *b)
{
    FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
    int ca, cb, eq = fa && fb;
    while (eq) {
        ca = fgetc(fa);
        cb = fgetc(fb);
        if (ca != cb) eq = 0;
        if (ca == EOF) break;
    }
    if (fa) fclose(fa);
    if (fb) fclose(fb);
    return eq;
}

static long file_size(const char *p)
{
    struct stat sb;
    return stat(p, &sb) == 0 ? (long)sb.st_size : -1;
}

static void rm_dir(const char *dir)
{
    const char *names[] = { "checkpoint.bin", "history.tsv", "best.txt", "groups.txt", "record.txt" };
    char p[600];
    size_t i;
    for (i = 0; i < sizeof names / sizeof names[0]; i++) {
        snprintf(p, sizeof p, "%s/%s", dir, names[i]);
        remove(p);
    }
    rmdir(dir);
}

static void test_resume(const stance_world *w, const char *root)
{
    char err[STANCE_ERR_MAX], a[300], b[300], c[300], pa[600], pb[600];
    stance_controller *base = calloc(1, sizeof *base), *back = calloc(1, sizeof *back);
    stance_opt_config *cfg = calloc(1, sizeof *cfg);
    stance_opt_summary sa, sb;
    stance_sim_settings st;
    stance_sim *sim;
    const char *files[] = { "checkpoint.bin", "history.tsv", "best.txt", "groups.txt" };
    volatile sig_atomic_t cancel = 0;
    size_t i;
    int rc;
    long size_before;

    snprintf(a, sizeof a, "%s/straight", root);
    snprintf(b, sizeof b, "%s/resumed", root);
    snprintf(c, sizeof c, "%s/other", root);
    eq8_controller(w, 2, 2, 0.03, STANCE_OPT_TAU_FB, base);
    sim = short_sim(w, base, 270, &st, err, sizeof err);
    CHECK_MSG(sim != NULL, "%s", err);
    if (!sim) return;
    stance_opt_config_default(cfg);
    cfg->sim = sim;
    cfg->lambda = 8;
    cfg->seed = 7;
    cfg->stop_window = 0;
    cfg->cancel = &cancel;
    cfg->settings = "test_search resume";

    /* three generations straight, on 2 threads */
    cfg->out_dir = a;
    cfg->max_iter = 3;
    cfg->jobs = 2;
    rc = stance_optimize(cfg, &sa, err, sizeof err);
    CHECK_MSG(rc == STANCE_OPT_STOPPED, "%s", err);
    CHECK(sa.generations == 3 && sa.evaluations == 24 && sa.resumed_from == 0);
    CHECK(strncmp(sa.stop_reason, "max-iter", 8) == 0);

    /* one generation on 1 thread, then resume to three on 3 threads */
    cfg->out_dir = b;
    cfg->max_iter = 1;
    cfg->jobs = 1;
    rc = stance_optimize(cfg, &sb, err, sizeof err);
    CHECK_MSG(rc == STANCE_OPT_STOPPED && sb.generations == 1, "%s", err);
    /* no --resume: the checkpoint is not overwritten */
    cfg->max_iter = 3;
    rc = stance_optimize(cfg, &sb, err, sizeof err);
    CHECK_MSG(rc == STANCE_OPT_ERROR && strstr(err, "--resume"), "%s", err);
    /* interrupted before the next generation: the checkpoint stays as it was */
    snprintf(pb, sizeof pb, "%s/checkpoint.bin", b);
    size_before = file_size(pb);
    cfg->resume = 1;
    cancel = 1;
    rc = stance_optimize(cfg, &sb, err, sizeof err);
    CHECK(rc == STANCE_OPT_INTERRUPTED && sb.generations == 1);
    CHECK(file_size(pb) == size_before);
    cancel = 0;
    cfg->jobs = 3;
    rc = stance_optimize(cfg, &sb, err, sizeof err);
    CHECK_MSG(rc == STANCE_OPT_STOPPED, "%s", err);
    CHECK(sb.generations == 3 && sb.resumed_from == 1 && sb.evaluations == 24);
    CHECK_MSG(same_bits(sa.best_j, sb.best_j), "best J %.17g straight, %.17g resumed", sa.best_j, sb.best_j);
    for (i = 0; i < sizeof files / sizeof files[0]; i++) {
        snprintf(pa, sizeof pa, "%s/%s", a, files[i]);
        snprintf(pb, sizeof pb, "%s/%s", b, files[i]);
        CHECK_MSG(files_equal(pa, pb), "%s differs between the straight and the resumed run", files[i]);
    }
    /* resuming a finished run changes nothing */
    rc = stance_optimize(cfg, &sb, err, sizeof err);
    CHECK(rc == STANCE_OPT_STOPPED && sb.generations == 3);
    snprintf(pa, sizeof pa, "%s/checkpoint.bin", a);
    snprintf(pb, sizeof pb, "%s/checkpoint.bin", b);
    CHECK(files_equal(pa, pb));

    /* best.txt is a controller file with the best gains, and reproduces best J */
    snprintf(pa, sizeof pa, "%s/best.txt", a);
    CHECK_MSG(stance_controller_load(pa, w->m, back, err, sizeof err) == 0, "%s", err);
    for (i = 0; i < STANCE_NGROUP; i++)
        CHECK(same_bits(back->kp[i], sa.best_x[i]) && same_bits(back->kd[i], sa.best_x[STANCE_NGROUP + i]));
    CHECK(same_bits(back->tau_fb, STANCE_OPT_TAU_FB) && same_bits(back->tau_trans, STANCE_OPT_TAU_TRANS));
    CHECK(memcmp(back->group, base->group, sizeof base->group) == 0);
    CHECK(memcmp(back->uff, base->uff, sizeof base->uff) == 0);
    {
        stance_sim *again = stance_world_sim(w, back, &st, err, sizeof err);
        stance_run *r = again ? stance_run_create(again) : NULL;
        stance_result res;
        if (r) {
            stance_run_reset(r);
            stance_run_simulate(r, &res);
            CHECK_MSG(same_bits(res.j, sa.best_j), "best.txt J %.17g, recorded %.17g", res.j, sa.best_j);
        }
        stance_run_free(r);
        free(again);
    }

    /* other settings (another seed) refuse the checkpoint */
    cfg->seed = 8;
    rc = stance_optimize(cfg, &sb, err, sizeof err);
    CHECK_MSG(rc == STANCE_OPT_ERROR && strstr(err, "different settings"), "%s", err);
    cfg->seed = 7;
    /* a corrupted checkpoint is refused */
    {
        FILE *f;
        snprintf(pa, sizeof pa, "%s/checkpoint.bin", a);
        snprintf(pb, sizeof pb, "%s/checkpoint.bin", c);
        mkdir(c, 0777);
        f = fopen(pb, "wb");
        if (f) {
            FILE *g = fopen(pa, "rb");
            int ch, n = 0;
            while (g && (ch = fgetc(g)) != EOF) fputc(n++ == 100 ? ch ^ 1 : ch, f);
            if (g) fclose(g);
            fclose(f);
        }
        cfg->out_dir = c;
        rc = stance_optimize(cfg, &sb, err, sizeof err);
        CHECK_MSG(rc == STANCE_OPT_ERROR && strstr(err, "checksum"), "%s", err);
    }
    rm_dir(a);
    rm_dir(b);
    rm_dir(c);
    free(sim);
    free(cfg);
    free(back);
    free(base);
}

/* --stop-stood: an intermediate stage of a delay continuation ends once the best
 * candidate has stood for N generations; the history must show exactly that */
static void test_stop_stood(const stance_world *w, const char *root)
{
    char err[STANCE_ERR_MAX], a[300], p[600], line[600];
    stance_controller *base = calloc(1, sizeof *base);
    stance_opt_config *cfg = calloc(1, sizeof *cfg);
    stance_opt_summary sa;
    stance_sim_settings st;
    stance_sim *sim;
    FILE *f;
    int rc, rows = 0, stood_rows = 0;

    snprintf(a, sizeof a, "%s/stood", root);
    /* the shipped zero-delay controller: it stands (tests/cli_reproduce.sh) */
    if (stance_controller_load("params/controller/default.txt", w->m, base, err, sizeof err)) {
        CHECK_MSG(0, "%s", err);
        free(cfg); free(base);
        return;
    }
    sim = short_sim(w, base, 270, &st, err, sizeof err);
    CHECK_MSG(sim != NULL, "%s", err);
    if (!sim) { free(cfg); free(base); return; }
    stance_opt_config_default(cfg);
    cfg->sim = sim;
    cfg->lambda = 6;
    cfg->seed = 3;
    cfg->stop_window = 0;
    cfg->stop_stood = 2;
    memcpy(cfg->x0, base->kp, sizeof base->kp);
    memcpy(cfg->x0 + STANCE_NGROUP, base->kd, sizeof base->kd);
    cfg->max_iter = 8;
    cfg->jobs = 2;
    cfg->out_dir = a;
    cfg->settings = "test_search stop-stood";
    rc = stance_optimize(cfg, &sa, err, sizeof err);
    CHECK_MSG(rc == STANCE_OPT_STOPPED, "%s", err);
    CHECK_MSG(strncmp(sa.stop_reason, "stood", 5) == 0, "stop reason '%s'", sa.stop_reason);
    CHECK_MSG(sa.best_stood == 1, "best J %g T_fall %g after %ld generations", sa.best_j,
              sa.best_t_fall, sa.generations);
    /* history.tsv: in the last 2 rows at least half of the 6 candidates stood (column
     * "stood"), in the row before (if any) fewer */
    snprintf(p, sizeof p, "%s/history.tsv", a);
    f = fopen(p, "r");
    CHECK(f != NULL);
    if (f) {
        int nst[16], n = 0;
        while (fgets(line, sizeof line, f)) {
            char *t = line;
            int col;
            if (rows++ == 0) continue;   /* header */
            for (col = 0; col < 6 && t; col++) { t = strchr(t, '\t'); if (t) t++; }
            if (t && n < 16) nst[n++] = atoi(t);
        }
        fclose(f);
        CHECK_MSG(n == sa.generations && n >= 2, "%d rows, %ld generations", n, sa.generations);
        if (n >= 2) CHECK(nst[n - 1] >= 3 && nst[n - 2] >= 3);
        if (n >= 3) CHECK(nst[n - 3] < 3);
        for (stood_rows = 0; stood_rows < n && nst[stood_rows] < 3; stood_rows++) {}
        CHECK(stood_rows == n - 2);
    }
    /* a negative value is refused */
    cfg->stop_stood = -1;
    cfg->resume = 1;
    rc = stance_optimize(cfg, &sa, err, sizeof err);
    CHECK_MSG(rc == STANCE_OPT_ERROR && strstr(err, "stop-stood"), "%s", err);
    rm_dir(a);
    free(sim);
    free(cfg);
    free(base);
}

/* robustness variants: a candidate's J is the worst of its nominal run and its runs on
 * the variant sims, each of which the test re-simulates on its own */
static void test_variants(const stance_world *w, const char *root)
{
    char err[STANCE_ERR_MAX], a[300], p[600];
    stance_controller *base = calloc(1, sizeof *base), *back = calloc(1, sizeof *back);
    stance_opt_config *cfg = calloc(1, sizeof *cfg);
    stance_opt_summary sa;
    stance_sim_settings st, sv;
    stance_sim *sim = NULL, *v1 = NULL, *v2 = NULL;
    uint64_t h_plain, h_var;
    int rc;

    snprintf(a, sizeof a, "%s/variants", root);
    eq8_controller(w, 2, 2, 0.03, 0.02, base);
    sim = short_sim(w, base, 300, &st, err, sizeof err);
    sv = st;
    sv.direction_deg = 301;
    v1 = sim ? stance_world_sim(w, base, &sv, err, sizeof err) : NULL;
    sv = st;
    sv.rtol *= 0.5;
    sv.atol *= 0.5;
    v2 = v1 ? stance_world_sim(w, base, &sv, err, sizeof err) : NULL;
    CHECK_MSG(v2 != NULL, "%s", err);
    if (!v2) goto out;
    stance_opt_config_default(cfg);
    cfg->sim = sim;
    cfg->lambda = 4;
    cfg->seed = 5;
    cfg->stop_window = 0;
    cfg->max_iter = 2;
    cfg->jobs = 2;
    cfg->out_dir = a;
    cfg->settings = "test_search variants";
    h_plain = stance_opt_settings_hash(cfg);
    cfg->variant[0] = v1;
    cfg->variant[1] = v2;
    cfg->nvariant = 2;
    h_var = stance_opt_settings_hash(cfg);
    CHECK(h_plain != h_var);
    rc = stance_optimize(cfg, &sa, err, sizeof err);
    CHECK_MSG(rc == STANCE_OPT_STOPPED, "%s", err);
    CHECK_MSG(sa.evaluations == 2 * 4 * 3, "%ld evaluations", sa.evaluations);
    /* the best candidate, re-simulated nominally and on each variant: J = the max */
    snprintf(p, sizeof p, "%s/best.txt", a);
    if (stance_controller_load(p, w->m, back, err, sizeof err) == 0) {
        const stance_sim *sims[3];
        double jmax = -1;
        int k, all = 1;
        sims[0] = sim; sims[1] = v1; sims[2] = v2;
        for (k = 0; k < 3; k++) {
            stance_run *r = stance_run_create(sims[k]);
            stance_result res;
            if (!r) { CHECK(0); continue; }
            r->ctl = back;
            stance_run_reset(r);
            stance_run_simulate(r, &res);
            if (res.j > jmax) jmax = res.j;
            all = all && res.stood;
            stance_run_free(r);
        }
        CHECK_MSG(same_bits(jmax, sa.best_j), "max of the three %.17g, recorded %.17g", jmax, sa.best_j);
        CHECK(all == sa.best_stood);
    } else {
        CHECK_MSG(0, "%s", err);
    }
    /* a variant of another delay is refused */
    {
        stance_controller *c2 = calloc(1, sizeof *c2);
        stance_sim *bad = NULL;
        if (c2) {
            *c2 = *base;
            c2->tau_fb = c2->tau_trans = 0.01;
            bad = stance_world_sim(w, c2, &st, err, sizeof err);
        }
        cfg->variant[1] = bad;
        cfg->resume = 1;
        rc = stance_optimize(cfg, &sa, err, sizeof err);
        CHECK_MSG(rc == STANCE_OPT_ERROR && strstr(err, "variant 2"), "%s", err);
        free(bad);
        free(c2);
    }
    rm_dir(a);
out:
    free(v2);
    free(v1);
    free(sim);
    free(cfg);
    free(back);
    free(base);
}

/* ------------------------------------------------------------ mirror */

#define MAXS 64

typedef struct {
    int n;
    double t[MAXS];
    double a[MAXS][STANCE_MAX_MTU];
} act_log;

static int log_act(void *ctx, const struct stance_run *r)
{
    act_log *l = ctx;
    if (l->n >= MAXS) return 0;
    l->t[l->n] = r->t;
    memcpy(l->a[l->n], r->y + 2 * r->s->m->nq, (size_t)r->s->m->nmtu * sizeof(double));
    l->n++;
    return 0;
}

/* run ctl at direction deg (0.2 s, translation from t = 0), activations every 5 ms */
static void run_logged(const stance_world *w, const stance_controller *ctl, double deg,
                       act_log *log, stance_result *res)
{
    char err[STANCE_ERR_MAX];
    stance_sim_settings st;
    stance_sim *s;
    stance_run *r;
    stance_sim_settings_default(&st);
    st.duration = 0.2;
    st.onset = 0.0;
    st.output_dt = 0.005;
    st.direction_deg = deg;
    s = stance_world_sim(w, ctl, &st, err, sizeof err);
    CHECK_MSG(s != NULL, "%s", err);
    r = s ? stance_run_create(s) : NULL;
    if (r) {
        r->record = log_act;
        r->record_ctx = log;
        stance_run_reset(r);
        CHECK(stance_run_simulate(r, res) == 0);
    }
    stance_run_free(r);
    free(s);
}

/* max over common samples and muscles of |a_i(run 0) - a_mirror(i)(run 1)| */
static double mirror_gap(const stance_model *m, const act_log *l0, const act_log *l1)
{
    double worst = 0;
    int n = l0->n < l1->n ? l0->n : l1->n, k, i;
    for (k = 0; k < n; k++)
        for (i = 0; i < m->nmtu; i++) {
            double d = fabs(l0->a[k][i] - l1->a[k][stance_mtu_mirror(m, i)]);
            if (d > worst) worst = d;
        }
    return worst;
}

static void test_mirror(const stance_world *w)
{
    const stance_model *m = w->m;
    stance_controller *ctl = calloc(1, sizeof *ctl), *mir = calloc(1, sizeof *mir);
    act_log *log = calloc(2, sizeof *log);
    stance_result res[2];
    double theta = 30, worst = 0, unmirrored = 0, amax = 0;
    int k, i, n;

    CHECK(stance_mirror_direction(30) == 150 && stance_mirror_direction(270) == 270);
    CHECK(stance_mirror_direction(0) == 180 && stance_mirror_direction(300) == 240);
    CHECK(stance_mirror_direction(90) == 90 && stance_mirror_direction(60) == 120);
    eq8_controller(w, 2, 2, 0.05, STANCE_OPT_TAU_FB, ctl);
    /* the controller's mirror image is itself (gains per group, groups and u_ff by type) */
    stance_controller_mirror(m, ctl, mir);
    CHECK(memcmp(mir, ctl, sizeof *ctl) == 0);
    for (i = 0; i < m->nmtu; i++) CHECK(stance_mtu_mirror(m, stance_mtu_mirror(m, i)) == i);

    run_logged(w, ctl, theta, &log[0], &res[0]);
    run_logged(w, ctl, stance_mirror_direction(theta), &log[1], &res[1]);
    n = log[0].n < log[1].n ? log[0].n : log[1].n;
    CHECK(n >= 30);
    for (k = 0; k < n; k++) {
        CHECK(fabs(log[0].t[k] - log[1].t[k]) < 1e-12);
        for (i = 0; i < m->nmtu; i++) {
            int j = stance_mtu_mirror(m, i);
            double d = fabs(log[0].a[k][i] - log[1].a[k][j]), u = fabs(log[0].a[k][i] - log[1].a[k][i]);
            if (d > worst) worst = d;
            if (u > unmirrored) unmirrored = u;
            if (fabs(log[0].a[k][i] - log[0].a[0][i]) > amax) amax = fabs(log[0].a[k][i] - log[0].a[0][i]);
        }
    }
    /* mirrored within a small tolerance; not mirrored, the two runs differ far more */
    CHECK(same_bits(worst, mirror_gap(m, &log[0], &log[1])));
    CHECK_MSG(worst < 1e-6, "max |a_i(%g) - a_mirror(i)(%g)| = %.3g", theta, 180 - theta, worst);
    CHECK_MSG(unmirrored > 1e3 * worst && unmirrored > 1e-3, "unmirrored difference %.3g", unmirrored);
    CHECK_REL(res[0].j, res[1].j, 1e-6);
    printf("test_search: mirror %g vs %g deg: %d samples, max activation change %.3g, "
           "max |a_i - a_mirror(i)| %.3g (same muscle: %.3g), J %.10g vs %.10g\n", theta,
           180 - theta, n, amax, worst, unmirrored, res[0].j, res[1].j);

    /* an asymmetric u_ff: mirror(mirror(c)) = c, u_ff swapped; run(θ, c) mirrors
     * run(180° − θ, mirror(c)) */
    {
        stance_controller *asym = calloc(1, sizeof *asym), *am = calloc(1, sizeof *am);
        act_log *l2 = calloc(2, sizeof *l2);
        stance_result r2[2];
        double gap;
        *asym = *ctl;
        for (i = 0; i < m->nmtu; i++) asym->uff[i] = 0.02 + 0.0005 * i;
        stance_controller_mirror(m, asym, am);
        for (i = 0; i < m->nmtu; i++) CHECK(same_bits(am->uff[stance_mtu_mirror(m, i)], asym->uff[i]));
        stance_controller_mirror(m, am, mir);
        CHECK(memcmp(mir, asym, sizeof *asym) == 0);
        run_logged(w, asym, theta, &l2[0], &r2[0]);
        run_logged(w, am, stance_mirror_direction(theta), &l2[1], &r2[1]);
        gap = mirror_gap(m, &l2[0], &l2[1]);
        CHECK(l2[0].n >= 30 && l2[0].n == l2[1].n);
        CHECK_MSG(gap < 1e-6, "asymmetric u_ff: max |a_i - a_mirror(i)| = %.3g", gap);
        CHECK_REL(r2[0].j, r2[1].j, 1e-6);
        printf("test_search: mirror with an asymmetric u_ff and its mirrored controller: %.3g\n", gap);
        free(l2);
        free(am);
        free(asym);
    }
    free(log);
    free(mir);
    free(ctl);
}

/* ------------------------------------------------------------ u_ff helpers */

static void test_uff_helpers(const stance_world *w, const char *root)
{
    const stance_model *m = w->m;
    char err[STANCE_ERR_MAX], path[400];
    double v[STANCE_MAX_MTU], uff[STANCE_MAX_MTU], back[STANCE_MAX_MTU], sum = 0, mean[STANCE_MAX_MTU];
    int i, ntype = 0, sel[8];
    stance_amean *am = calloc(1, sizeof *am);
    stance_sim *fake = calloc(1, sizeof *fake);
    stance_run *fr = calloc(1, sizeof *fr);
    double *y = calloc((size_t)(2 * m->nq + m->nmtu), sizeof *y);
    const double ts[] = { 0.0, 0.3, 0.55, 0.7, 1.0, 1.0 };
    const double vals[] = { 0, 1, 2, 3, 4, 5, 6, 7, 8, 9 }, clump[] = { 0, 0.1, 0.2, 10 };
    const double few[] = { 3, 1, 2 };

    /* per type: r and l averaged, ||u_ff||^2 over the 35 types */
    for (i = 0; i < m->nmtu; i++) v[i] = 0.001 * (i + 1);
    sum = stance_uff_by_type(m, v, uff);
    {
        double expect = 0;
        for (i = 0; i < m->nmtu; i++) {
            int j = stance_mtu_mirror(m, i);
            CHECK(j >= 0);
            if (j < 0) continue;
            CHECK(same_bits(uff[i], uff[j]));
            CHECK(same_bits(uff[i], 0.5 * (v[i] + v[j])));
            if (i < j) { ntype++; expect += uff[i] * uff[i]; }
        }
        CHECK(ntype == 35);
        CHECK(same_bits(sum, expect));
    }
    /* u_ff file round trip, bit for bit */
    snprintf(path, sizeof path, "%s/uff_test.txt", root);
    CHECK_MSG(stance_uff_write(path, m, uff, NULL, 0, err, sizeof err) == 0, "%s", err);
    CHECK_MSG(stance_uff_load(path, m, back, err, sizeof err) == 0, "%s", err);
    CHECK(memcmp(back, uff, (size_t)m->nmtu * sizeof *uff) == 0);
    remove(path);

    /* selection at equal intervals of the value */
    CHECK(stance_select_equal_intervals(vals, 10, 4, sel) == 4);
    CHECK(sel[0] == 0 && sel[1] == 3 && sel[2] == 6 && sel[3] == 9);
    CHECK(stance_select_equal_intervals(clump, 4, 3, sel) == 3);
    CHECK(sel[0] == 0 && sel[1] == 2 && sel[2] == 3);
    CHECK(stance_select_equal_intervals(clump, 4, 2, sel) == 2 && sel[0] == 0 && sel[1] == 3);
    CHECK(stance_select_equal_intervals(few, 3, 7, sel) == 3);
    CHECK(sel[0] == 1 && sel[1] == 2 && sel[2] == 0);
    CHECK(stance_select_equal_intervals(few, 0, 7, sel) == 0);

    /* Eq 7 window mean: activations linear in t, samples straddling [0.5, 0.9] */
    fake->m = m;
    fr->s = fake;
    fr->y = y;
    stance_amean_init(am, 0.5, 0.9);
    for (i = 0; i < (int)(sizeof ts / sizeof ts[0]); i++) {
        int k;
        fr->t = ts[i];
        for (k = 0; k < m->nmtu; k++) y[2 * m->nq + k] = 0.1 + 0.01 * k + (0.2 - 0.003 * k) * ts[i];
        stance_amean_record(am, fr);
        if (i == 2) CHECK(stance_amean_result(am, m->nmtu, mean) == -1);
    }
    CHECK(stance_amean_result(am, m->nmtu, mean) == 0);
    for (i = 0; i < m->nmtu; i++) CHECK_NEAR(mean[i], 0.1 + 0.01 * i + (0.2 - 0.003 * i) * 0.7, 1e-14);
    free(y);
    free(fr);
    free(fake);
    free(am);
}

int main(void)
{
    stance_world *w = load_world();
    char root[] = "/tmp/stance_test_search.XXXXXX";
    CHECK(w != NULL);
    if (!w) return check_report("test_search");
    CHECK(mkdtemp(root) != NULL);
    test_uff_helpers(w, root);
    test_threads(w);
    test_mirror(w);
    test_resume(w, root);
    test_stop_stood(w, root);
    test_variants(w, root);
    rmdir(root);
    stance_world_free(w);
    return check_report("test_search");
}
