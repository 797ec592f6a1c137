/* The objective J of Eqs 9–12 (src/sim/objective.c) against closed forms: the Eq 12
 * integrand of hand-made poses, the trapezoidal rule exact on a line and the area of a
 * triangle, the fall threshold on both sides of 0.9 m, J of a run that stands (J_pos
 * alone), J of a run that falls halfway (w_fail + J_pos), and the guard on T_fall <= 0. */
#include "check.h"
#include "stance/sim/objective.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>

static void test_integrand(void)
{
    const double q0[5] = { 1.0, 0.1, -0.2, 0.3, 7.0 };
    const double q[5]  = { 9.0, 0.4, -0.5, 0.3, -7.0 };
    const int dof[3] = { 1, 2, 3 };           /* q[0] and q[4] are not joints */
    CHECK_NEAR(stance_objective_jpos_integrand(3, dof, q, q0), 0.3 + 0.3 + 0.0, 1e-15);
    CHECK_NEAR(stance_objective_jpos_integrand(0, dof, q, q0), 0.0, 0.0);
    CHECK_NEAR(stance_objective_jpos_integrand(3, dof, q0, q0), 0.0, 0.0);
    {   /* every joint counted by its absolute deviation: the sign does not cancel */
        const double qa[5] = { 0, 0.1 + 0.25, -0.2 - 0.25, 0.3, 0 };
        CHECK_NEAR(stance_objective_jpos_integrand(3, dof, qa, q0), 0.5, 1e-15);
    }
}

static void test_trapezoid(void)
{
    /* g(t) = 2 + 3 t is integrated exactly: ∫_1^4 = 3 * 2 + 1.5 (16 - 1) = 28.5 */
    CHECK_NEAR(stance_objective_trapezoid(1.0, 5.0, 4.0, 14.0), 28.5, 1e-12);
    /* a triangle of base 2 and height 1 */
    CHECK_NEAR(stance_objective_trapezoid(0.0, 0.0, 2.0, 1.0), 1.0, 1e-15);
    /* summed over a fine grid, |sin t| on [0, π] gives 2 to O(h²) */
    {
        const int n = 2000;
        double sum = 0.0, h = 3.14159265358979323846 / n;
        int k;
        for (k = 0; k < n; k++)
            sum += stance_objective_trapezoid(k * h, fabs(sin(k * h)), (k + 1) * h,
                                              fabs(sin((k + 1) * h)));
        CHECK_NEAR(sum, 2.0, 1e-6);
    }
}

static void test_fall_and_j(void)
{
    double tf, jf, j;
    CHECK(stance_objective_fell(0.8999999));
    CHECK(!stance_objective_fell(0.9));
    CHECK(!stance_objective_fell(1.2));
    /* stands: T_fall = T_simu, J_fail = 0, J = J_pos */
    j = stance_objective_j(5.0, 5.0, 0.2, &tf, &jf);
    CHECK_NEAR(tf, 5.0, 0.0);
    CHECK_NEAR(jf, 0.0, 0.0);
    CHECK_NEAR(j, 0.2, 1e-15);
    /* falls at 2.5 s of 5: J_fail = 1, J = 10000 + J_pos */
    j = stance_objective_j(5.0, 2.5, 0.7, &tf, &jf);
    CHECK_NEAR(jf, 1.0, 1e-15);
    CHECK_NEAR(j, 10000.7, 1e-9);
    /* falls at 1 s of 5: J_fail = 4 */
    j = stance_objective_j(5.0, 1.0, 0.0, NULL, &jf);
    CHECK_NEAR(jf, 4.0, 1e-15);
    CHECK_NEAR(j, 40000.0, 1e-9);
    /* T_fall <= 0 (a blow-up before the first step) is taken as 1e-9 s: finite J */
    j = stance_objective_j(5.0, 0.0, 0.0, &tf, &jf);
    CHECK_NEAR(tf, 1e-9, 0.0);
    CHECK(isfinite(j) && j > 1e13);
    /* the earlier the fall, the larger J */
    CHECK(stance_objective_j(5.0, 1.0, 0.0, NULL, NULL) > stance_objective_j(5.0, 2.0, 0.0, NULL, NULL));
}

int main(void)
{
    test_integrand();
    test_trapezoid();
    test_fall_and_j();
    return check_report("test_objective");
}
