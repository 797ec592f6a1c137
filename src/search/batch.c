/* stance — batches of runs over the thread pool, simulations and stability jobs
 * (include/stance/search/batch.h). */
#include <stdlib.h>
#include <string.h>

#include "stance/base/error.h"
#include "stance/search/batch.h"

struct stance_batch {
    const stance_sim *s;
    stance_pool *pool;
    int nthreads;
    stance_run **run;                  /* nthreads: one run per worker              */
    stance_job *jobs;                  /* the current batch                         */
};

/* a stability job: the growth rate as the job's J. A sim of another delay than the
 * run was made for (the delay margin) needs a delay line of its own: a run of its own,
 * made for the job (a few MB, against a second of analysis). */
static void run_stability_job(stance_run *r, const stance_sim *own, stance_job *j)
{
    stance_stability *st = malloc(sizeof *st);
    stance_run *tmp = NULL;
    char err[STANCE_ERR_MAX];
    memset(&j->res, 0, sizeof j->res);
    j->status = 0;
    j->res.stood = 1;
    j->res.t_fall = r->s->duration;
    if (r->s->tau != own->tau) {
        tmp = stance_run_create(r->s);
        if (tmp) tmp->ctl = r->ctl;
        r = tmp;
    }
    if (!st || !r || stance_stability_analyze(r, j->stability, 1, 1e-3, st, err, sizeof err)) {
        j->res.j = STANCE_JOB_RATE_FAILED;
    } else {
        j->res.j = st->g.rate;
        j->res.steps = st->steps;
        j->res.evaluations = st->evaluations;
        j->res.wall_s = st->wall_s;
    }
    stance_run_free(tmp);
    free(st);
}

/* one job on run r: its own controller and recorder, from the reset state */
static void run_job(stance_run *r, stance_job *j)
{
    const stance_sim *own = r->s;
    if (j->sim) r->s = j->sim;   /* same sizes and delay: the run's buffers fit */
    r->ctl = j->ctl;
    r->record = j->record;
    r->record_ctx = j->record_ctx;
    if (j->stability) {
        run_stability_job(r, own, j);
    } else {
        stance_run_reset(r);
        j->status = stance_run_simulate(r, &j->res);
    }
    j->done = 1;
    r->s = own;
    r->ctl = NULL;
    r->record = NULL;
    r->record_ctx = NULL;
}

static void batch_task(void *ctx, int worker, int k)
{
    stance_batch *b = ctx;
    run_job(b->run[worker], &b->jobs[k]);
}

stance_batch *stance_batch_create(const stance_sim *s, int nthreads, char *err, size_t errlen)
{
    stance_pool *pool = stance_pool_create(nthreads, err, errlen);   /* checks nthreads */
    stance_batch *b;
    int i;
    if (!pool) return NULL;
    b = calloc(1, sizeof *b);
    if (!b) {
        stance_pool_free(pool);
        stance_err_set(err, errlen, "out of memory");
        return NULL;
    }
    b->pool = pool;
    b->s = s;
    b->nthreads = nthreads;
    b->run = calloc((size_t)nthreads, sizeof *b->run);
    if (!b->run) { stance_err_set(err, errlen, "out of memory"); goto fail; }
    for (i = 0; i < nthreads; i++) {
        b->run[i] = stance_run_create(s);
        if (!b->run[i]) { stance_err_set(err, errlen, "out of memory"); goto fail; }
    }
    return b;
fail:
    stance_batch_free(b);
    return NULL;
}

void stance_batch_free(stance_batch *b)
{
    int i;
    if (!b) return;
    stance_pool_free(b->pool);
    if (b->run)
        for (i = 0; i < b->nthreads; i++) stance_run_free(b->run[i]);
    free(b->run);
    free(b);
}

int stance_batch_threads(const stance_batch *b)
{
    return b->nthreads;
}

int stance_batch_run(stance_batch *b, stance_job *jobs, int n,
                     const volatile sig_atomic_t *cancel,
                     stance_pool_progress_fn progress, void *progress_ctx)
{
    int k, r;
    for (k = 0; k < n; k++) {
        jobs[k].done = 0;
        jobs[k].status = 0;
        memset(&jobs[k].res, 0, sizeof jobs[k].res);
    }
    if (n <= 0) return 0;
    b->jobs = jobs;
    r = stance_pool_run(b->pool, n, batch_task, b, NULL, cancel, progress, progress_ctx);
    b->jobs = NULL;
    /* a flag raised after the last job started still counts when a job is missing */
    for (k = 0; k < n; k++)
        if (!jobs[k].done) r = 1;
    return r;
}
