/* stance — body spatial inertias for the dynamics modules (internal). */
#ifndef STANCE_INERTIA_H
#define STANCE_INERTIA_H

#include "stance/model/model.h"
#include "stance/math/spatial.h"

#include <string.h>

/* spatial inertia of body b about its origin, in body coordinates (derived by
 * stance_model_finalize) */
static inline void stance_body_spatial_inertia(const stance_model *m, int b, double I[36])
{
    memcpy(I, m->body_spI[b], 36 * sizeof(double));
}

/* external force on body b, given in ground (moment about ground origin, force),
 * in body coordinates about the body origin */
static inline void stance_fext_body(const double xmat[9], const double xpos[3],
                                    const double fext[6], double fb[6])
{
    double E[9];
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) E[3 * i + j] = xmat[3 * j + i];
    stm_sp_xform_force(E, xpos, fext, fb);
}

#endif
