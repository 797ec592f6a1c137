/* stance — OpenSim 4.0 model export (.osim): the inverse of stance_osim_import.
 *
 * Writes a stance_model as an OpenSim 4.0 document in the layout of OpenSim's own
 * gait2392 file: bodies (mass, mass_center, inertia), CustomJoints with their
 * PhysicalOffsetFrames (PARENT_offset, CHILD_offset) and SpatialTransforms, coordinates
 * (default value and speed, range, locked) and every function kind of the model,
 * wrap surfaces (WrapCylinder, WrapSphere in the WrapObjectSets of bodies and ground),
 * CoordinateCouplerConstraints for coupled coordinates, Millard2012EquilibriumMuscle /
 * Thelen2003Muscle with the parameters the model sets (ignore_tendon_compliance for a
 * rigid tendon) and their GeometryPaths (PathPoint, ConditionalPathPoint,
 * MovingPathPoint, PathWrapSet), and CoordinateLimitForces.
 * Optionally the floor, as a body `platform` on the CustomJoint `ground_platform` with the
 * translational coordinates platform_x, platform_y, platform_z (the column names of
 * `stance simulate`'s platform.sto), and the foot contact meshes as ContactMeshes and as
 * their bodies' display Meshes (their OBJ files written by stance_osim_export_obj) with a
 * ContactHalfSpace on the floor.
 *
 * Every number is written with the fewest digits that read back exactly; axes and
 * limits are written so that the importer's normalisation and unit conversion give the
 * model's own doubles back. So for a model in the importer's form (what `stance import`
 * writes), importing the export gives the model again, bit for bit; what cannot be
 * carried is listed in params/README.md, "OpenSim export". */
#ifndef STANCE_OSIM_EXPORT_H
#define STANCE_OSIM_EXPORT_H

#include <stddef.h>
#include <stdio.h>

#include "stance/model/model.h"
#include "stance/contact/contact.h"

#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_OSIM_FLOOR_BODY  "platform"          /* the floor's body               */
#define STANCE_OSIM_FLOOR_JOINT "ground_platform"   /* its joint                      */

typedef struct stance_osim_export_options {
    int floor;                   /* 1: write the floor body, joint and coordinates       */
    double floor_height;         /* height of the floor surface at rest (m)              */
    const stance_contact *contact;   /* meshes to write as ContactMesh, or NULL          */
    const char *const *mesh_file;    /* per mesh of contact: the <filename> (an OBJ file
                                        beside the .osim)                                 */
    const char *credits;         /* the <credits> text, or NULL for none                 */
} stance_osim_export_options;

/* Write m as an OpenSim 4.0 document to f. opt may be NULL (no floor, no meshes).
 * Returns 0, or -1 with a message in err (a name that clashes with the floor's, a
 * value OpenSim cannot hold, a write error). */
int stance_osim_export(const stance_model *m, const stance_osim_export_options *opt,
                       FILE *f, char *err, size_t errlen);

/* Write a contact mesh as a Wavefront OBJ file (`v X Y Z` in body coordinates, then
 * `f I J K`, 1-based, counter-clockwise from outside) to f, after a `#` comment line
 * naming it. Returns 0, or -1 with a message in err. */
int stance_osim_export_obj(const stance_mesh *mesh, FILE *f, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
