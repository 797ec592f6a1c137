/* stance — the partial derivatives of the Millard 2012 muscle's tendon force and fiber
 * velocity in its inputs (include/stance/muscle/muscle.h, stance_muscle_partials). */
#include "stance/muscle/muscle.h"

#include <string.h>

/* rigid tendon: l_M = sqrt(h^2 + x^2), x = l_MT - l_ts, cos alpha = x / l_M,
 * v = v_MT x / l_M, F_T = F_M cos alpha, F_M = F0 (a fL + fPE + beta v / v_max) */
static void rigid_partials(const stance_muscle_params *p, const stance_muscle_out *o,
                           double vmt, stance_muscle_partials *d)
{
    const double lm = o->fiber_length, cosa = o->cos_pennation, a = o->activation;
    double dfl, dfpe, dfv, dfm_dl, dfm_dv, s2;
    if (o->flags & STANCE_MUSCLE_SLACK || !(o->fiber_force > 0.0)) return;
    stance_curve_eval(&p->fl, o->norm_fiber_length, &dfl);
    stance_curve_eval(&p->fpe, o->norm_fiber_length, &dfpe);
    stance_curve_eval(&p->fv, o->norm_fiber_velocity, &dfv);
    dfm_dl = p->fmax * (a * dfl * o->fv + dfpe) / p->lopt;           /* dF_M / dl_M */
    dfm_dv = p->fmax * (a * o->fl * dfv + p->beta) / p->vmax_mps;    /* dF_M / dv   */
    s2 = (1.0 - cosa * cosa) / lm;          /* d cos(alpha) / dx = h^2 / l_M^3 */
    /* dl_M/dx = cos alpha, dv/dx = v_MT h^2 / l_M^3, dv/dv_MT = cos alpha */
    d->dF_dlmt = (dfm_dl * cosa + dfm_dv * vmt * s2) * cosa + o->fiber_force * s2;
    d->dF_dvmt = dfm_dv * cosa * cosa;
}

/* elastic tendon: the equilibrium R(v, l_MT, l_M) = 0 of muscle.h */
static void elastic_partials(const stance_muscle_params *p, const stance_muscle_out *o,
                             stance_muscle_partials *d)
{
    const double lm = o->fiber_length, cosa = o->cos_pennation, a = o->activation;
    const double w = lm * cosa;             /* fiber length along the tendon */
    double dfl, dfpe, dfv, dft, dr_dv, dr_dlmt, dr_dlm;
    stance_curve_eval(&p->ft, o->norm_tendon_length, &dft);
    d->dF_dlmt = p->fmax * dft / p->lts;
    d->dF_dlm = -d->dF_dlmt / cosa;         /* dl_T / dl_M = -dw/dl_M = -1 / cos alpha */
    if (o->flags & STANCE_MUSCLE_CLAMPED) return;
    stance_curve_eval(&p->fl, o->norm_fiber_length, &dfl);
    stance_curve_eval(&p->fpe, o->norm_fiber_length, &dfpe);
    stance_curve_eval(&p->fv, o->norm_fiber_velocity, &dfv);
    dr_dv = a * o->fl * dfv + p->beta;
    if (!(dr_dv > 0.0)) return;
    /* d(fT / cos alpha): through l_T, and d(1 / cos alpha)/dl_M = -h^2 / w^3 */
    dr_dlmt = -dft / (p->lts * cosa);
    dr_dlm = (a * dfl * o->fv + dfpe) / p->lopt + dft / (p->lts * cosa * cosa)
           + o->ft * p->h * p->h / (w * w * w);
    d->dv_dlmt = -p->vmax_mps * dr_dlmt / dr_dv;
    d->dv_dlm = -p->vmax_mps * dr_dlm / dr_dv;
}

void stance_muscle_partials_eval(const stance_muscle_params *p, const stance_muscle_out *o,
                                 double lmt, double vmt, stance_muscle_partials *d)
{
    (void)lmt;
    memset(d, 0, sizeof *d);
    if (o->flags & STANCE_MUSCLE_BADINPUT) return;
    if (p->rigid) rigid_partials(p, o, vmt, d);
    else elastic_partials(p, o, d);
}
