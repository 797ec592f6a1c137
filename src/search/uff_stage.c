/* stance — the u_ff stage's helpers (Eq 7): activation means, u_ff per muscle type,
 * selection at equal intervals (include/stance/search/uff_stage.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "stance/search/uff_stage.h"

void stance_amean_init(stance_amean *a, double t1, double t2)
{
    memset(a, 0, sizeof *a);
    a->t1 = t1;
    a->t2 = t2;
    a->t_last = -INFINITY;
}

int stance_amean_record(void *ctx, const struct stance_run *r)
{
    stance_amean *a = ctx;
    const int nq = r->s->m->nq, na = r->s->m->nmtu;
    const double *act = r->y + 2 * nq, t = r->t;
    int i;
    if (a->started && t > a->t_prev) {
        double lo = a->t_prev > a->t1 ? a->t_prev : a->t1;
        double hi = t < a->t2 ? t : a->t2;
        if (hi > lo) {
            double span = t - a->t_prev, flo = (lo - a->t_prev) / span, fhi = (hi - a->t_prev) / span;
            for (i = 0; i < na; i++) {
                double d = act[i] - a->a_prev[i];
                a->integral[i] += 0.5 * ((a->a_prev[i] + flo * d) + (a->a_prev[i] + fhi * d)) * (hi - lo);
            }
        }
    }
    if (!a->started || t > a->t_prev) {
        memcpy(a->a_prev, act, (size_t)na * sizeof *act);
        a->t_prev = t;
        a->started = 1;
    }
    if (t > a->t_last) a->t_last = t;
    return 0;
}

int stance_amean_result(const stance_amean *a, int nmtu, double *mean)
{
    int i;
    if (!a->started || !(a->t2 > a->t1) || a->t_last < a->t2 - 1e-9) return -1;
    for (i = 0; i < nmtu; i++) mean[i] = a->integral[i] / (a->t2 - a->t1);
    return 0;
}

double stance_uff_by_type(const stance_model *m, const double *v, double *uff)
{
    double sum = 0.0, tmp[STANCE_MAX_MTU];
    int i;
    for (i = 0; i < m->nmtu; i++) {
        int j = stance_mtu_mirror(m, i);
        tmp[i] = j >= 0 ? 0.5 * (v[i] + v[j]) : v[i];
    }
    for (i = 0; i < m->nmtu; i++) {
        int j = stance_mtu_mirror(m, i);
        uff[i] = tmp[i];
        if (j < 0 || i < j) sum += tmp[i] * tmp[i];
    }
    return sum;
}

int stance_select_equal_intervals(const double *v, int n, int count, int *sel)
{
    double lo = INFINITY, hi = -INFINITY;
    int k, i, nsel = 0;
    unsigned char *used;
    if (n <= 0 || count <= 0) return 0;
    if (n <= count) {
        /* everything, by value (insertion sort, ties by index) */
        for (i = 0; i < n; i++) {
            int j = nsel++;
            while (j > 0 && v[sel[j - 1]] > v[i]) { sel[j] = sel[j - 1]; j--; }
            sel[j] = i;
        }
        return nsel;
    }
    used = calloc((size_t)n, 1);
    if (!used) return 0;
    for (i = 0; i < n; i++) {
        if (v[i] < lo) lo = v[i];
        if (v[i] > hi) hi = v[i];
    }
    for (k = 0; k < count; k++) {
        double target = count == 1 ? lo : lo + (hi - lo) * (double)k / (double)(count - 1);
        int best = -1;
        for (i = 0; i < n; i++)
            if (!used[i] && (best < 0 || fabs(v[i] - target) < fabs(v[best] - target))) best = i;
        used[best] = 1;
        sel[nsel++] = best;
    }
    free(used);
    return nsel;
}
