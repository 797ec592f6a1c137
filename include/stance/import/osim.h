/* stance — OpenSim 4.0 and 3.x model import (.osim, gait2354/gait2392 family).
 *
 * Reads bodies, CustomJoints (SpatialTransform, PhysicalOffsetFrames), coordinates,
 * and Millard2012EquilibriumMuscle / Thelen2003Muscle with their path points
 * (PathPoint, ConditionalPathPoint, MovingPathPoint) and CoordinateLimitForces (the
 * model's coordinate limits, converted to SI) into a stance_model, then calls
 * stance_model_finalize. What is read, what is ignored and what is an error is listed
 * in params/README.md, "OpenSim import rules". */
#ifndef STANCE_OSIM_H
#define STANCE_OSIM_H

#include <stddef.h>
#include "stance/model/model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct stance_osim_options {
    /* coordinates to lock at their default value (in addition to those the file
     * locks); each must exist. NULL or nlock = 0: none */
    const char *const *lock;
    int nlock;
    /* muscles to keep, in this order (the model's muscle order); each must exist,
     * once. NULL or nkeep = 0: all muscles, in file order */
    const char *const *keep_muscles;
    int nkeep;
    /* the model's name instead of the file's (which OpenSim lets be any text, a stance
     * name may not); NULL: the file's */
    const char *name;
    /* > 0: a muscle whose tendon slack length is shorter than rigid_tendon_ratio optimal
     * fiber lengths gets a rigid tendon (as if the file said ignore_tendon_compliance
     * true); 0: the tendons are as the file says (compliant unless it says
     * ignore_tendon_compliance true, OpenSim's default). Must be finite and >= 0. */
    double rigid_tendon_ratio;
    /* nonzero: a force element of a type the import does not read (PathSpring,
     * ExternalForce, ...; muscles aside) is dropped with a note instead of refusing the
     * file */
    int skip_forces;
    /* where the notes go (what was skipped, or accepted that a stance model folder would
     * not say by itself): one call per note, "FILE:LINE: message" without a newline;
     * NULL: no notes */
    void (*note)(void *arg, const char *msg);
    void *note_arg;
} stance_osim_options;

/* Import osim_path into *m (caller-allocated, ~1 MB: heap it). opt may be NULL
 * (no locks, all muscles, tendons as the file says). Returns 0, or -1 with "FILE:LINE: message" in err
 * (errlen >= STANCE_ERR_MAX never truncates). */
int stance_osim_import(const char *osim_path, const stance_osim_options *opt,
                       stance_model *m, char *err, size_t errlen);

/* The `source` line that `stance import` passes to stance_model_write: it names the
 * input by its basename only (so output does not depend on where the file lives) and
 * the options, e.g. "gait2392_millard2012muscle.osim (OpenSim) via stance import
 * --lock mtp_angle_r,mtp_angle_l --keep-muscles <70 muscles>", with
 * " --rigid-tendons RATIO" after them when the ratio is > 0. Returns 0, or -1 if
 * buf is too small. */
int stance_osim_source_line(const char *osim_path, const stance_osim_options *opt,
                            char *buf, size_t n);

#ifdef __cplusplus
}
#endif

#endif
