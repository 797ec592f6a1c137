/* stance — delay lines: ring buffers of sampled signals, read back by cubic Lagrange
 * interpolation. See stance/control/delay.h. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "stance/control/delay.h"

#define STATE_MAGIC 51170.0   /* first entry of a saved delay line */
#define STATE_HEAD  7         /* doubles before the initial values  */

static size_t head_bytes(void)
{
    size_t s = sizeof(stance_delay), a = sizeof(double);
    return (s + a - 1) / a * a;
}

int stance_delay_capacity(double tau, double h_small)
{
    double k;
    if (!(tau >= 0.0) || !(h_small > 0.0)) return 4;
    /* the window's samples, 2 before it for the stencil, the new one and rounding */
    k = ceil(tau / h_small * (1.0 + 1e-9)) + 4.0;
    if (k > 1e9) k = 1e9;
    return (int)k;
}

size_t stance_delay_size(int m, int cap)
{
    if (m < 1 || cap < 4) return 0;
    return head_bytes() + (size_t)cap * sizeof(double) * (1 + (size_t)m)
           + (size_t)m * sizeof(double);
}

stance_delay *stance_delay_init(void *mem, int m, int cap, double tau)
{
    stance_delay *d = mem;
    double *p;
    if (!mem || m < 1 || cap < 4 || !(tau >= 0.0)) return NULL;
    memset(mem, 0, stance_delay_size(m, cap));
    p = (double *)((char *)mem + head_bytes());
    d->m = m;
    d->cap = cap;
    d->tau = tau;
    d->t = p;
    d->v = p + cap;
    d->v0 = p + cap + (size_t)cap * (size_t)m;
    stance_delay_clear(d);
    return d;
}

stance_delay *stance_delay_create(int m, int cap, double tau)
{
    void *mem;
    if (!stance_delay_size(m, cap)) return NULL;
    mem = malloc(stance_delay_size(m, cap));
    if (!mem) return NULL;
    if (!stance_delay_init(mem, m, cap, tau)) { free(mem); return NULL; }
    return mem;
}

void stance_delay_free(stance_delay *d)
{
    free(d);
}

void stance_delay_clear(stance_delay *d)
{
    d->head = 0;
    d->count = 0;
    d->dropped = 0;
    d->noverflow = 0;
}

/* slot of the k-th oldest sample */
static int slot(const stance_delay *d, int k)
{
    int s = d->head + k;
    return s >= d->cap ? s - d->cap : s;
}

static double time_at(const stance_delay *d, int k)
{
    return d->t[slot(d, k)];
}

double stance_delay_newest(const stance_delay *d)
{
    return d->count ? time_at(d, d->count - 1) : -INFINITY;
}

void stance_delay_scale(stance_delay *d, const double *ref, double s)
{
    int k, j;
    for (k = 0; k < d->count; k++) {
        double *v = d->v + (size_t)slot(d, k) * (size_t)d->m;
        for (j = 0; j < d->m; j++) v[j] = ref[j] + s * (v[j] - ref[j]);
    }
    for (j = 0; j < d->m; j++) d->v0[j] = ref[j] + s * (d->v0[j] - ref[j]);
}

int stance_delay_push(stance_delay *d, double t, const double *values)
{
    int rc = STANCE_DELAY_OK, s;
    if (!isfinite(t)) return STANCE_DELAY_ERR_ARG;
    if (d->count > 0 && !(t > time_at(d, d->count - 1))) return STANCE_DELAY_ERR_ORDER;
    if (d->count == 0 && d->dropped == 0)
        memcpy(d->v0, values, (size_t)d->m * sizeof *values);
    if (d->count == d->cap) {
        /* the oldest is still needed unless the third oldest is at or before the read
         * horizon t - tau (reads then start in an interval whose stencil begins at the
         * second oldest or later) */
        if (!(time_at(d, 2) <= t - d->tau)) {
            d->noverflow++;
            rc = STANCE_DELAY_ERR_OVERFLOW;
        }
        d->head = slot(d, 1);
        d->count--;
        d->dropped++;
    }
    s = slot(d, d->count);
    d->t[s] = t;
    memcpy(d->v + (size_t)s * (size_t)d->m, values, (size_t)d->m * sizeof *values);
    d->count++;
    return rc;
}

static void copy_sample(const stance_delay *d, int k, double *out)
{
    memcpy(out, d->v + (size_t)slot(d, k) * (size_t)d->m, (size_t)d->m * sizeof *out);
}

int stance_delay_read(const stance_delay *d, double tq, double *out)
{
    int n = d->count, m = d->m, lo, hi, j, s, np, a, b, i;
    double tn, w[4], ta[4];
    const double *row[4];
    if (n == 0) return STANCE_DELAY_ERR_EMPTY;
    tn = time_at(d, n - 1);
    /* newer than the newest sample: an error, except for rounding */
    if (tq > tn) {
        double slack = 8.0 * DBL_EPSILON * (fabs(tn) > 1.0 ? fabs(tn) : 1.0);
        copy_sample(d, n - 1, out);
        return tq - tn <= slack ? STANCE_DELAY_OK : STANCE_DELAY_ERR_FUTURE;
    }
    if (!(tq >= time_at(d, 0))) {
        if (tq != tq) return STANCE_DELAY_ERR_ARG;
        /* before the first sample: constant history; before the samples kept: error */
        if (d->dropped == 0) {
            memcpy(out, d->v0, (size_t)m * sizeof *out);
            return STANCE_DELAY_OK;
        }
        copy_sample(d, 0, out);
        return STANCE_DELAY_ERR_OLD;
    }
    if (n == 1) {
        copy_sample(d, 0, out);
        return STANCE_DELAY_OK;
    }
    /* interval: the largest j < n - 1 with t_j <= tq */
    lo = 0;
    hi = n - 1;
    while (hi - lo > 1) {
        int mid = lo + (hi - lo) / 2;
        if (time_at(d, mid) <= tq) lo = mid; else hi = mid;
    }
    j = lo;
    /* stencil j-1 .. j+2, shifted inside [0, n) */
    np = n < 4 ? n : 4;
    s = j - 1;
    if (s > n - np) s = n - np;
    if (s < 0) s = 0;
    for (a = 0; a < np; a++) {
        ta[a] = time_at(d, s + a);
        row[a] = d->v + (size_t)slot(d, s + a) * (size_t)m;
    }
    /* Lagrange weights */
    for (a = 0; a < np; a++) {
        double num = 1.0, den = 1.0;
        for (b = 0; b < np; b++) {
            if (b == a) continue;
            num *= tq - ta[b];
            den *= ta[a] - ta[b];
        }
        w[a] = num / den;
    }
    if (np == 4) {
        for (i = 0; i < m; i++)
            out[i] = w[0] * row[0][i] + w[1] * row[1][i] + w[2] * row[2][i] + w[3] * row[3][i];
    } else {
        for (i = 0; i < m; i++) {
            double acc = 0.0;
            for (a = 0; a < np; a++) acc += w[a] * row[a][i];
            out[i] = acc;
        }
    }
    return STANCE_DELAY_OK;
}

int stance_delay_lookup(const stance_delay *d, double t, double delay, const double *current,
                        double *out)
{
    if (delay == 0.0) {
        /* zero delay: the caller's own values at t (the buffer holds nothing newer than
         * the last accepted step) */
        int i, m = d ? d->m : -1;
        if (!current) return STANCE_DELAY_ERR_ARG;
        if (m < 0) return STANCE_DELAY_ERR_ARG;
        for (i = 0; i < m; i++) out[i] = current[i];
        return STANCE_DELAY_OK;
    }
    if (!d || !(delay > 0.0)) return STANCE_DELAY_ERR_ARG;
    return stance_delay_read(d, t - delay, out);
}

size_t stance_delay_state_len(const stance_delay *d)
{
    return STATE_HEAD + (size_t)d->m + (size_t)d->cap * (1 + (size_t)d->m);
}

void stance_delay_save(const stance_delay *d, double *st)
{
    int k, m = d->m;
    double *p;
    st[0] = STATE_MAGIC;
    st[1] = m;
    st[2] = d->cap;
    st[3] = d->tau;
    st[4] = d->count;
    st[5] = d->dropped;
    st[6] = (double)d->noverflow;
    memcpy(st + STATE_HEAD, d->v0, (size_t)m * sizeof *st);
    /* samples oldest first, then zeros up to the capacity (a fixed length) */
    p = st + STATE_HEAD + m;
    for (k = 0; k < d->count; k++) {
        *p++ = time_at(d, k);
        copy_sample(d, k, p);
        p += m;
    }
    memset(p, 0, (size_t)(d->cap - d->count) * (1 + (size_t)m) * sizeof *p);
}

int stance_delay_restore(stance_delay *d, const double *st)
{
    int k, m = d->m, count;
    const double *p;
    if (st[0] != STATE_MAGIC || st[1] != m || st[2] != d->cap) return STANCE_DELAY_ERR_ARG;
    count = (int)st[4];
    if (count < 0 || count > d->cap || !(st[3] >= 0.0)) return STANCE_DELAY_ERR_ARG;
    d->tau = st[3];
    d->head = 0;
    d->count = count;
    /* counters kept as doubles: exact far beyond any run length */
    d->dropped = (long)st[5];
    d->noverflow = (long)st[6];
    memcpy(d->v0, st + STATE_HEAD, (size_t)m * sizeof *st);
    p = st + STATE_HEAD + m;
    for (k = 0; k < count; k++) {
        d->t[k] = *p++;
        memcpy(d->v + (size_t)k * (size_t)m, p, (size_t)m * sizeof *p);
        p += m;
    }
    return STANCE_DELAY_OK;
}
