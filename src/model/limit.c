/* Coordinate limit forces (see include/stance/model/limit.h for the law). */
#include "stance/model/limit.h"

/* the ramp w(x) of a penetration x >= 0 over the transition T, and the integral
 * P(x) = ∫0^x s w(s) ds that makes the spring's potential k P(x) */
static double ramp(double x, double T)
{
    double u = x / T;
    if (u >= 1.0) return 1.0;
    return u * u * (3.0 - 2.0 * u);
}

static double ramp_moment(double x, double T)
{
    double u = x / T;
    if (u >= 1.0) return T * T * 0.35 + 0.5 * (x * x - T * T);   /* 0.35 = 3/4 - 2/5 */
    return T * T * u * u * u * u * (0.75 - 0.4 * u);
}

double stance_limit_unit(int coord_type)
{
    return coord_type == STANCE_COORD_ROTATIONAL ? 3.14159265358979323846 / 180.0 : 1.0;
}

void stance_limit_set_opensim(stance_model *m, int k, int c, const double v[6])
{
    const double u = stance_limit_unit(m->coord_type[c]);
    m->lim_coord[k] = c;
    m->lim_lower[k] = v[0] * u;
    m->lim_upper[k] = v[1] * u;
    m->lim_k_lower[k] = v[2] / u;     /* N m per degree -> per rad */
    m->lim_k_upper[k] = v[3] / u;
    m->lim_damping[k] = v[4] / u;     /* N m per (degree/s) -> per (rad/s) */
    m->lim_transition[k] = v[5] * u;
}

double stance_limit_force(const stance_model *m, int k, double q, double qd)
{
    const double T = m->lim_transition[k];
    if (q > m->lim_upper[k]) {
        double x = q - m->lim_upper[k], w = ramp(x, T);
        return -(m->lim_k_upper[k] * x + m->lim_damping[k] * qd) * w;
    }
    if (q < m->lim_lower[k]) {
        double x = m->lim_lower[k] - q, w = ramp(x, T);
        return (m->lim_k_lower[k] * x - m->lim_damping[k] * qd) * w;
    }
    return 0.0;
}

double stance_limit_energy(const stance_model *m, int k, double q)
{
    const double T = m->lim_transition[k];
    if (q > m->lim_upper[k]) return m->lim_k_upper[k] * ramp_moment(q - m->lim_upper[k], T);
    if (q < m->lim_lower[k]) return m->lim_k_lower[k] * ramp_moment(m->lim_lower[k] - q, T);
    return 0.0;
}

void stance_limits_apply(const stance_model *m, const double *q, const double *qd,
                         double *tau)
{
    int k;
    for (k = 0; k < m->nlimit; k++) {
        int j = m->coord_dof[m->lim_coord[k]];
        tau[j] += stance_limit_force(m, k, q[j], qd[j]);
    }
}

double stance_limits_energy(const stance_model *m, const double *q)
{
    double e = 0.0;
    int k;
    for (k = 0; k < m->nlimit; k++) e += stance_limit_energy(m, k, q[m->coord_dof[m->lim_coord[k]]]);
    return e;
}
