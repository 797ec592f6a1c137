/* stance — the objective of Kaminishi et al. (2019), Eqs 9–12, as small pure functions
 * of what a run records; src/sim/sim.c calls them after every accepted step.
 *
 *   J      = w_fail J_fail + w_pos J_pos                        (Eq 9)
 *   J_fail = (T_simu − T_fall) / T_fall                         (Eq 10; 0 for a run that stands)
 *   T_fall = the first accepted time with h_CoM < 0.9 m, else T_simu   (Eq 11)
 *   J_pos  = ∫_0^T_fall Σ_j |θ_j(t) − θ_j(0)| dt                (Eq 12, with the absolute
 *            value; j over the joint coordinates, stance_joint_dofs), by the trapezoidal
 *            rule over the accepted steps
 *
 * A numerical blow-up is scored as a fall at the last good time. */
#ifndef STANCE_SIM_OBJECTIVE_H
#define STANCE_SIM_OBJECTIVE_H

#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_FALL_HEIGHT 0.9      /* m: h_CoM below this is a fall (Eq 11)         */
#define STANCE_W_FAIL      10000.0  /* w_fail of Eq 9                                */
#define STANCE_W_POS       1.0      /* w_pos of Eq 9                                 */

/* the integrand of Eq 12: Σ_j |q[dof[j]] − q0[dof[j]]| over n joint coordinates */
double stance_objective_jpos_integrand(int n, const int *dof, const double *q,
                                       const double *q0);

/* one trapezoid of J_pos: from (t_prev, g_prev) to (t, g) */
double stance_objective_trapezoid(double t_prev, double g_prev, double t, double g);

/* 1 if a mass-center height h above the floor is a fall (h < STANCE_FALL_HEIGHT) */
int stance_objective_fell(double h);

/* Eqs 9 and 10: J of a run of duration T_simu that fell at t_fall (t_fall = T_simu
 * if it stood; t_fall <= 0 is taken as 1e-9 s) with J_pos = j_pos; *t_fall_used and
 * *j_fail (may be NULL) get the T_fall and J_fail used */
double stance_objective_j(double duration, double t_fall, double j_pos, double *t_fall_used,
                          double *j_fail);

#ifdef __cplusplus
}
#endif

#endif
