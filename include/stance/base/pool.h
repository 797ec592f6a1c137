/* stance — a pool of worker threads that runs a batch of numbered tasks.
 *
 * stance_pool_run hands out tasks 0..n-1 in order to the first free worker; task k
 * calls fn(ctx, worker, k) with worker in [0, nthreads), so the caller can keep one
 * mutable object per worker (MuJoCo's one mjData per thread) and share the rest
 * read-only. Which worker runs which task depends on timing; a task's result must
 * therefore depend only on k (the same bits for any number of threads). One thread
 * runs the tasks in the calling thread, in order.
 *
 * Cancelling: cancel (the caller's `volatile sig_atomic_t`, set by a signal handler;
 * may be NULL) is polled before every task: once nonzero no new task starts, running
 * tasks finish. After each finished task progress (may be NULL) is called from the
 * worker that ran it, serialised (under the pool's lock), with the count finished. */
#ifndef STANCE_BASE_POOL_H
#define STANCE_BASE_POOL_H

#include <signal.h>
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct stance_pool stance_pool;

typedef void (*stance_pool_task_fn)(void *ctx, int worker, int task);
typedef void (*stance_pool_progress_fn)(void *ctx, int ndone, int ntask);

/* nthreads >= 1 workers (1: none started, the caller's thread works). NULL with a
 * message. */
stance_pool *stance_pool_create(int nthreads, char *err, size_t errlen);
void stance_pool_free(stance_pool *p);
int  stance_pool_threads(const stance_pool *p);

/* Run tasks 0..n-1 and wait for them. done (may be NULL; n entries) gets 1 for every
 * task that ran, 0 for one that did not start. Returns 0 when every task ran, 1 if
 * cancelled. */
int stance_pool_run(stance_pool *p, int n, stance_pool_task_fn fn, void *ctx, int *done,
                    const volatile sig_atomic_t *cancel,
                    stance_pool_progress_fn progress, void *progress_ctx);

/* online processors (at least 1, at most 1024) */
int stance_cpu_count(void);

#ifdef __cplusplus
}
#endif

#endif
