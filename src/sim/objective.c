/* stance — the objective J, Eqs 9–12 (include/stance/sim/objective.h). */
#include <math.h>

#include "stance/sim/objective.h"

double stance_objective_jpos_integrand(int n, const int *dof, const double *q,
                                       const double *q0)
{
    double sum = 0.0;
    int j;
    for (j = 0; j < n; j++) sum += fabs(q[dof[j]] - q0[dof[j]]);
    return sum;
}

double stance_objective_trapezoid(double t_prev, double g_prev, double t, double g)
{
    return 0.5 * (g + g_prev) * (t - t_prev);
}

int stance_objective_fell(double h)
{
    return h < STANCE_FALL_HEIGHT;
}

double stance_objective_j(double duration, double t_fall, double j_pos, double *t_fall_used,
                          double *j_fail)
{
    double jf;
    if (t_fall <= 0) t_fall = 1e-9;
    jf = (duration - t_fall) / t_fall;
    if (t_fall_used) *t_fall_used = t_fall;
    if (j_fail) *j_fail = jf;
    return STANCE_W_FAIL * jf + STANCE_W_POS * j_pos;
}
