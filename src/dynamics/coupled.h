/* stance — forward dynamics of a model with coupled coordinates (internal to the
 * dynamics layer; src/dynamics/coupled.c). */
#ifndef STANCE_COUPLED_H
#define STANCE_COUPLED_H

#include "stance/dynamics/dynamics.h"

/* d->qdd at d's current kinematics (stage FORCE), tau, fext and gravity, for a model
 * whose coupled coordinates the articulated-body recursion cannot carry. Returns 0, or
 * -1 (STANCE_WARN_SINGULAR_JOINT) if the mass matrix is not positive definite. */
int stance_coupled_fd(const stance_model *m, stance_data *d);

#endif
