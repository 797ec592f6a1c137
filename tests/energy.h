/* stance tests — energy checks of forward dynamics: the kinetic energy qd^T M qd / 2
 * (through CRBA), and one classical RK4 step of (q, qd) whose accelerations a caller's
 * function computes (ABA with or without forces). */
#ifndef STANCE_TEST_ENERGY_H
#define STANCE_TEST_ENERGY_H

#include <string.h>

#include "stance/dynamics/dynamics.h"

/* kinetic energy qd^T M qd / 2 at d's q and qd */
static inline double te_kinetic(const stance_model *m, stance_data *d)
{
    static double M[STANCE_MAX_COORD * STANCE_MAX_COORD];
    double e = 0;
    int i, j, n = m->nq;
    stance_crba(m, d, M);
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) e += 0.5 * d->qd[i] * M[n * i + j] * d->qd[j];
    return e;
}

/* one RK4 step of length h on (d->q, d->qd); accel(m, d) leaves qdd in d->qdd */
static inline void te_rk4_step(const stance_model *m, stance_data *d, double h,
                               void (*accel)(const stance_model *m, stance_data *d))
{
    int n = m->nq, k, st;
    double q0[STANCE_MAX_COORD], v0[STANCE_MAX_COORD], kq[4][STANCE_MAX_COORD], kv[4][STANCE_MAX_COORD];
    static const double cw[4] = { 0, 0.5, 0.5, 1 };
    memcpy(q0, d->q, sizeof q0);
    memcpy(v0, d->qd, sizeof v0);
    for (st = 0; st < 4; st++) {
        if (st > 0)
            for (k = 0; k < n; k++) {
                d->q[k] = q0[k] + cw[st] * h * kq[st - 1][k];
                d->qd[k] = v0[k] + cw[st] * h * kv[st - 1][k];
            }
        accel(m, d);
        for (k = 0; k < n; k++) { kq[st][k] = d->qd[k]; kv[st][k] = d->qdd[k]; }
    }
    for (k = 0; k < n; k++) {
        d->q[k] = q0[k] + h / 6 * (kq[0][k] + 2 * kq[1][k] + 2 * kq[2][k] + kq[3][k]);
        d->qd[k] = v0[k] + h / 6 * (kv[0][k] + 2 * kv[1][k] + 2 * kv[2][k] + kv[3][k]);
    }
}

#endif
