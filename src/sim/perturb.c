/* stance — the support-surface translation, Eq 6 (include/stance/sim/perturb.h). */
#include "stance/sim/perturb.h"

#include <math.h>

void stance_perturb_paper(stance_perturb *p, double direction_deg, double onset)
{
    stance_perturb_sized(p, direction_deg, onset, STANCE_PERTURB_AMPLITUDE, STANCE_PERTURB_RISE);
}

void stance_perturb_sized(stance_perturb *p, double direction_deg, double onset,
                          double amplitude, double rise)
{
    p->enabled = 1;
    p->direction_deg = direction_deg;
    p->onset = onset;
    p->amplitude = amplitude;
    p->duration = rise;
}

void stance_perturb_eval(const stance_perturb *p, double t, double pos[3], double vel[3],
                         double acc[3])
{
    double s, y = 0.0, yd = 0.0, ydd = 0.0, th, dir[3];
    int i;
    if (p->enabled && t > p->onset) {
        s = (t - p->onset) / p->duration;
        if (s >= 1.0) {
            y = p->amplitude;
        } else {
            double s2 = s * s, T = p->duration;
            /* 10 s^3 - 15 s^4 + 6 s^5 and its derivatives in t */
            y = p->amplitude * s2 * s * (10.0 - 15.0 * s + 6.0 * s2);
            yd = p->amplitude * 30.0 * s2 * (1.0 - 2.0 * s + s2) / T;
            ydd = p->amplitude * 60.0 * s * (1.0 - 3.0 * s + 2.0 * s2) / (T * T);
        }
    }
    th = p->direction_deg * (3.14159265358979323846 / 180.0);
    dir[0] = sin(th);   /* forward = +X */
    dir[1] = 0.0;
    dir[2] = cos(th);   /* right = +Z   */
    for (i = 0; i < 3; i++) {
        if (pos) pos[i] = y * dir[i];
        if (vel) vel[i] = yd * dir[i];
        if (acc) acc[i] = ydd * dir[i];
    }
}
