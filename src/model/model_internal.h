/* stance — what the model folder's reader (model_read.c), writer (model_write.c) and
 * checks (model_check.c) share: the names of the joint axes and of the core muscle
 * lines, the name and value rules, and the folder's paths. Private to the model layer. */
#ifndef STANCE_MODEL_INTERNAL_H
#define STANCE_MODEL_INTERNAL_H

#include <stddef.h>

#include "stance/model/model.h"

/* rotation1 .. translation3, the six axes of a joint in file order */
extern const char *const stance_axis_name[6];

/* the five core muscle lines, in file order (max_isometric_force .. max_contraction_velocity) */
extern const char *const stance_mtu_core_name[5];

/* DIR/PRE NAME SUF into buf (a '/' between DIR and the rest unless DIR ends in one);
 * -1 if it does not fit (model_names.c) */
int stance_model_join_path(char *buf, size_t len, const char *dir, const char *pre,
                           const char *name, const char *suf);

/* NULL if s is a valid name of a model object (stance_name_problem, and not `-`, which
 * the files use for "none"), else what is wrong with it (model_names.c) */
const char *stance_model_name_problem(const char *s);

/* index of the joint named name among joints 1 .. upto-1; -1 if absent (model_names.c) */
int stance_joint_index(const stance_model *m, int upto, const char *name);

/* NULL if the inertia (xx yy zz xy xz yz) is acceptable: finite and positive definite
 * (its principal moments may violate the triangle inequality, as OpenSim accepts:
 * stance_inertia_physical); else what is wrong (model_check.c) */
const char *stance_inertia_problem(const double I[6]);

/* NULL if core muscle parameter k (stance_mtu_core_name order) has an acceptable value v:
 * finite, the pennation angle in [0, pi/2), the others > 0 (model_check.c) */
const char *stance_mtu_core_problem(int k, double v);

/* the bushings' checks and derived fields (frame rotations, compiled expressions);
 * stance_model_finalize's last step (bush.c) */
int stance_bush_finalize(stance_model *m, char *err, size_t errlen);

#endif
