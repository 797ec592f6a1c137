/* stance tests — muscle paths at a pose: the length after fresh kinematics, a body's
 * twist in ground coordinates about the ground origin (what a path's pulls are
 * checked against), and the power of a path's forces. */
#ifndef STANCE_TEST_PATHS_H
#define STANCE_TEST_PATHS_H

#include <string.h>

#include "stance/dynamics/dynamics.h"
#include "stance/muscle/path.h"

/* path length of muscle i at d's q (kinematics computed here) */
static inline double tp_length_at(const stance_model *m, stance_data *d, int i)
{
    stance_kinematics(m, d);
    return stance_path_length(m, d, i, NULL, NULL);
}

/* body b's angular velocity w and the velocity v0 of the point of b at the ground
 * origin, both in ground coordinates */
static inline void tp_ground_twist(const stance_data *d, int b, double w[3], double v0[3])
{
    double zero[3] = { 0, 0, 0 }, vo[3];
    int k;
    for (k = 0; k < 3; k++)
        w[k] = d->xmat[b][3 * k] * d->v[b][0] + d->xmat[b][3 * k + 1] * d->v[b][1] + d->xmat[b][3 * k + 2] * d->v[b][2];
    stance_point_vel(NULL, d, b, zero, vo);
    /* v(ground origin) = v(body origin) - w x xpos */
    v0[0] = vo[0] - (w[1] * d->xpos[b][2] - w[2] * d->xpos[b][1]);
    v0[1] = vo[1] - (w[2] * d->xpos[b][0] - w[0] * d->xpos[b][2]);
    v0[2] = vo[2] - (w[0] * d->xpos[b][1] - w[1] * d->xpos[b][0]);
}

/* the power (W) of muscle i's path forces at tension T and d's speeds: the body forces
 * (into fb, zeroed here) against each body's twist about the ground origin, then the
 * moving points' generalized forces (into gm, nq, zeroed here) against qd; -T dL/dt
 * when the path's forces are right */
static inline double tp_path_power(const stance_model *m, const stance_data *d, int i, double T,
                                   double fb[][6], double *gm)
{
    double power = 0.0;
    int b, k;
    memset(fb, 0, (size_t)m->nbody * sizeof *fb);
    memset(gm, 0, (size_t)m->nq * sizeof *gm);
    stance_path_apply(m, d, i, T, fb, gm);
    for (b = 0; b < m->nbody; b++) {
        double w[3], v0[3];
        tp_ground_twist(d, b, w, v0);
        for (k = 0; k < 3; k++) power += fb[b][k] * w[k] + fb[b][3 + k] * v0[k];
    }
    for (k = 0; k < m->nq; k++) power += gm[k] * d->qd[k];
    return power;
}

#endif
