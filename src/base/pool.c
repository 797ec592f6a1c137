/* stance — a pool of worker threads (include/stance/base/pool.h). */
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "stance/base/error.h"
#include "stance/base/pool.h"

typedef struct pool_worker {
    stance_pool *p;
    int id;
} pool_worker;

struct stance_pool {
    int nthreads;
    int nstarted;                      /* threads running                            */
    pthread_t *thread;
    pool_worker *arg;
    int sync_ready;                    /* mutex and conditions initialised           */
    pthread_mutex_t mu;
    pthread_cond_t go;                 /* a batch is out, or quit                    */
    pthread_cond_t idle;               /* the batch is finished                      */
    /* the current batch (under mu) */
    stance_pool_task_fn fn;
    void *ctx;
    int *done;
    int ntask, next, ndone, busy, quit, cancelled;
    const volatile sig_atomic_t *cancel;
    stance_pool_progress_fn progress;
    void *progress_ctx;
};

static void *pool_main(void *arg)
{
    pool_worker *w = arg;
    stance_pool *p = w->p;
    pthread_mutex_lock(&p->mu);
    for (;;) {
        if (p->quit) break;
        if (p->next < p->ntask) {
            int k;
            /* a raised cancel flag: start nothing more */
            if (p->cancel && *p->cancel) {
                p->cancelled = 1;
                p->next = p->ntask;
                if (p->busy == 0) pthread_cond_broadcast(&p->idle);
                continue;
            }
            k = p->next++;
            p->busy++;
            pthread_mutex_unlock(&p->mu);
            p->fn(p->ctx, w->id, k);
            pthread_mutex_lock(&p->mu);
            if (p->done) p->done[k] = 1;
            p->busy--;
            p->ndone++;
            if (p->progress) p->progress(p->progress_ctx, p->ndone, p->ntask);
            if (p->next >= p->ntask && p->busy == 0) pthread_cond_broadcast(&p->idle);
            continue;
        }
        pthread_cond_wait(&p->go, &p->mu);
    }
    pthread_mutex_unlock(&p->mu);
    return NULL;
}

stance_pool *stance_pool_create(int nthreads, char *err, size_t errlen)
{
    stance_pool *p;
    int i;
    if (nthreads < 1) {
        stance_err_set(err, errlen, "the number of threads must be >= 1, got %d", nthreads);
        return NULL;
    }
    p = calloc(1, sizeof *p);
    if (!p) { stance_err_set(err, errlen, "out of memory"); return NULL; }
    p->nthreads = nthreads;
    if (nthreads == 1) return p;
    p->thread = calloc((size_t)nthreads, sizeof *p->thread);
    p->arg = calloc((size_t)nthreads, sizeof *p->arg);
    if (!p->thread || !p->arg) { stance_err_set(err, errlen, "out of memory"); goto fail; }
    if (pthread_mutex_init(&p->mu, NULL)) { stance_err_set(err, errlen, "pthread_mutex_init failed"); goto fail; }
    if (pthread_cond_init(&p->go, NULL)) {
        pthread_mutex_destroy(&p->mu);
        stance_err_set(err, errlen, "pthread_cond_init failed");
        goto fail;
    }
    if (pthread_cond_init(&p->idle, NULL)) {
        pthread_cond_destroy(&p->go);
        pthread_mutex_destroy(&p->mu);
        stance_err_set(err, errlen, "pthread_cond_init failed");
        goto fail;
    }
    p->sync_ready = 1;
    for (i = 0; i < nthreads; i++) {
        p->arg[i].p = p;
        p->arg[i].id = i;
        if (pthread_create(&p->thread[i], NULL, pool_main, &p->arg[i])) {
            stance_err_set(err, errlen, "could not start thread %d of %d", i + 1, nthreads);
            goto fail;
        }
        p->nstarted++;
    }
    return p;
fail:
    stance_pool_free(p);
    return NULL;
}

void stance_pool_free(stance_pool *p)
{
    int i;
    if (!p) return;
    if (p->nstarted) {
        pthread_mutex_lock(&p->mu);
        p->quit = 1;
        pthread_cond_broadcast(&p->go);
        pthread_mutex_unlock(&p->mu);
        for (i = 0; i < p->nstarted; i++) pthread_join(p->thread[i], NULL);
    }
    if (p->sync_ready) {
        pthread_cond_destroy(&p->idle);
        pthread_cond_destroy(&p->go);
        pthread_mutex_destroy(&p->mu);
    }
    free(p->arg);
    free(p->thread);
    free(p);
}

int stance_pool_threads(const stance_pool *p)
{
    return p->nthreads;
}

int stance_pool_run(stance_pool *p, int n, stance_pool_task_fn fn, void *ctx, int *done,
                    const volatile sig_atomic_t *cancel,
                    stance_pool_progress_fn progress, void *progress_ctx)
{
    int k, cancelled = 0;
    if (done) memset(done, 0, (size_t)(n > 0 ? n : 0) * sizeof *done);
    if (n <= 0) return 0;
    if (p->nthreads == 1) {
        /* in the calling thread */
        for (k = 0; k < n; k++) {
            if (cancel && *cancel) return 1;
            fn(ctx, 0, k);
            if (done) done[k] = 1;
            if (progress) progress(progress_ctx, k + 1, n);
        }
        return 0;
    }
    pthread_mutex_lock(&p->mu);
    p->fn = fn;
    p->ctx = ctx;
    p->done = done;
    p->ntask = n;
    p->next = 0;
    p->ndone = 0;
    p->busy = 0;
    p->cancelled = 0;
    p->cancel = cancel;
    p->progress = progress;
    p->progress_ctx = progress_ctx;
    pthread_cond_broadcast(&p->go);
    while (p->next < p->ntask || p->busy > 0) pthread_cond_wait(&p->idle, &p->mu);
    cancelled = p->cancelled;
    /* a flag raised after the last task started still counts when a task is missing */
    if (p->ndone < n) cancelled = 1;
    p->fn = NULL;
    p->ctx = NULL;
    p->done = NULL;
    p->ntask = p->next = 0;
    p->cancel = NULL;
    p->progress = NULL;
    p->progress_ctx = NULL;
    pthread_mutex_unlock(&p->mu);
    return cancelled ? 1 : 0;
}

int stance_cpu_count(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n >= 1 ? (n > 1024 ? 1024 : (int)n) : 1;
}
