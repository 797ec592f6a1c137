/* Tests of the support-surface translation (Eq 6) against the paper's formula in cm and
 * ms, finite differences, the end conditions and the direction convention. */
#include <math.h>

#include "check.h"
#include "stance/sim/perturb.h"

int main(void)
{
    stance_perturb p;
    double pos[3], vel[3], acc[3], pp[3], pm[3], vp[3], vm[3], h = 1e-6;
    int i, k;
    stance_perturb_paper(&p, 90.0, 0.5);
    /* the paper's Eq 6 in cm with t in ms after onset */
    for (i = 0; i <= 40; i++) {
        double tms = 5.0 * i, r = tms / 200.0;
        double ycm = 30 * r * r * r - 45 * r * r * r * r + 18 * r * r * r * r * r;
        stance_perturb_eval(&p, 0.5 + tms / 1000.0, pos, vel, acc);
        CHECK_NEAR(pos[0], ycm / 100.0, 1e-15);              /* 90°: forward = +X */
        CHECK_NEAR(pos[1], 0.0, 0.0);
        CHECK_NEAR(pos[2], 0.0, 1e-17);
    }
    /* velocity and acceleration vs central differences, inside and across the ends */
    for (k = 0; k < 12; k++) {
        stance_perturb_paper(&p, 30.0 * k, 0.5);
        for (i = 0; i <= 30; i++) {
            double t = 0.45 + 0.01 * i;
            stance_perturb_eval(&p, t, pos, vel, acc);
            stance_perturb_eval(&p, t + h, pp, vp, NULL);
            stance_perturb_eval(&p, t - h, pm, vm, NULL);
            CHECK_NEAR((pp[0] - pm[0]) / (2 * h), vel[0], 1e-8);
            CHECK_NEAR((pp[2] - pm[2]) / (2 * h), vel[2], 1e-8);
            /* 1e-4: at the two ends the jerk jumps, the difference quotient errs by 15 A h / T^3 */
            CHECK_NEAR((vp[0] - vm[0]) / (2 * h), acc[0], 1e-4);
            CHECK_NEAR((vp[2] - vm[2]) / (2 * h), acc[2], 1e-4);
        }
    }
    /* zero velocity and acceleration at both ends, 3 cm after 200 ms */
    stance_perturb_paper(&p, 0.0, 0.5);
    stance_perturb_eval(&p, 0.5, pos, vel, acc);
    CHECK_NEAR(vel[2], 0, 1e-15); CHECK_NEAR(acc[2], 0, 1e-15); CHECK_NEAR(pos[2], 0, 1e-15);
    stance_perturb_eval(&p, 0.7, pos, vel, acc);
    CHECK_NEAR(pos[2], 0.03, 1e-15); CHECK_NEAR(vel[2], 0, 1e-12); CHECK_NEAR(acc[2], 0, 1e-9);
    stance_perturb_eval(&p, 3.0, pos, vel, acc);
    CHECK_NEAR(pos[2], 0.03, 1e-15); CHECK_NEAR(vel[2], 0, 0); CHECK_NEAR(acc[2], 0, 0);
    /* peak velocity 1.875 A / T and the directions: 0° right (+Z), 270° backward (-X) */
    stance_perturb_eval(&p, 0.6, pos, vel, acc);
    CHECK_NEAR(vel[2], 1.875 * 0.03 / 0.2, 1e-12);
    stance_perturb_paper(&p, 270.0, 0.5);
    stance_perturb_eval(&p, 1.0, pos, vel, acc);
    CHECK_NEAR(pos[0], -0.03, 1e-15);
    CHECK_NEAR(pos[2], 0.0, 1e-15);
    stance_perturb_paper(&p, 180.0, 0.5);
    stance_perturb_eval(&p, 1.0, pos, vel, acc);
    CHECK_NEAR(pos[2], -0.03, 1e-15);
    /* another size: A (10 s^3 - 15 s^4 + 6 s^5) with s = (t - onset) / T, so A at the end and
     * the peak speed 1.875 A / T at the midpoint; the paper's size is the default */
    stance_perturb_sized(&p, 90.0, 0.25, 0.012, 0.5);
    stance_perturb_eval(&p, 0.5, pos, vel, acc);
    CHECK_NEAR(pos[0], 0.006, 1e-15);
    CHECK_NEAR(vel[0], 1.875 * 0.012 / 0.5, 1e-15);
    CHECK_NEAR(acc[0], 0.0, 1e-15);
    stance_perturb_eval(&p, 0.25 + 0.1, pos, vel, acc);
    {
        double s1 = 0.2, y = 0.012 * (10 * pow(s1, 3) - 15 * pow(s1, 4) + 6 * pow(s1, 5));
        CHECK_NEAR(pos[0], y, 1e-16);
    }
    stance_perturb_eval(&p, 0.76, pos, vel, acc);
    CHECK_NEAR(pos[0], 0.012, 1e-16); CHECK_NEAR(vel[0], 0.0, 0.0);
    {
        stance_perturb q;
        stance_perturb_paper(&q, 45.0, 0.5);
        stance_perturb_sized(&p, 45.0, 0.5, 0.03, 0.2);
        CHECK(q.amplitude == p.amplitude && q.duration == p.duration && q.onset == p.onset
              && q.direction_deg == p.direction_deg && q.enabled == p.enabled);
    }
    /* disabled: the floor stays put */
    p.enabled = 0;
    stance_perturb_eval(&p, 0.6, pos, vel, acc);
    CHECK_NEAR(pos[2] + vel[2] + acc[2], 0.0, 0.0);
    return check_report("test_perturb");
}
