/* stance — what the parts of the OpenSim import share (src/import/osim_import.c:
 * the entry point, the walk over <Model> and its ForceSet, messages and text values;
 * osim_joints.c: functions, bodies, joints and coordinate limits; osim_pin.c: PinJoint
 * and UniversalJoint; osim_wrap.c: wrap objects and path wraps; osim_coupler.c:
 * coordinate couplers; osim_muscles.c: muscles and their paths; osim_bushing.c:
 * bushings). Private to the import layer. Every function returning int
 * returns 0, or -1 with "FILE:LINE: what is wrong" in the context's buffer. */
#ifndef STANCE_OSIM_INTERNAL_H
#define STANCE_OSIM_INTERNAL_H

#include <stddef.h>

#include "stance/model/model.h"
#include "io/xml.h"

/* the import's context: the file, the caller's error buffer, the model being filled and
 * the bodies of the BodySet before they are put in tree order */
typedef struct {
    const char *file;
    const struct stance_osim_options *opt;   /* the caller's options, NULL: none */
    int v3;                /* OpenSim 3 layout (Version 30000 .. 39999): joints inside bodies */
    char *err;
    size_t errlen;
    stance_model *m;
    /* bodies of the BodySet in file order; model index of each (after ordering) */
    int nfb;
    const stance_xml_node *fbody[STANCE_MAX_BODY];
    const char *fbody_name[STANCE_MAX_BODY];
    const stance_xml_node *fjoint[STANCE_MAX_BODY];   /* joint whose child it is */
    int fparent[STANCE_MAX_BODY];                     /* file index, -1 = ground */
    double fppos[STANCE_MAX_BODY][3], fpori[STANCE_MAX_BODY][3];
    double fcpos[STANCE_MAX_BODY][3], fcori[STANCE_MAX_BODY][3];
    int fmodel[STANCE_MAX_BODY];                      /* model body index */
    const stance_xml_node *ground;                    /* <Ground>, NULL if absent */
    /* the floor (a body `platform` on a joint from ground), left out; NULL if none */
    const stance_xml_node *floor_body, *floor_joint;
} ctx;

/* ---- osim_import.c: messages, text values, ignore rules */

/* names of the model: letters, digits, _ . - ; shorter than STANCE_NAME_MAX */
int stance_osim_check_name(ctx *x, const stance_xml_node *n, const char *name, const char *what);

/* <components> (an OpenSim 4 list of subcomponents): must be empty */
int stance_osim_components_empty(ctx *x, const stance_xml_node *n);

/* `<Tag name="x">` or `<Tag>` into buf */
const char *stance_osim_desc(const stance_xml_node *n, char *buf, size_t len);

/* -1 with a message if k repeats an element already seen (seen: the first, or NULL) */
int stance_osim_dup(ctx *x, const stance_xml_node *k, const stance_xml_node *seen);

/* "FILE:LINE: message" (the line of n; none if n is NULL) into the caller's buffer;
 * returns -1 */
int stance_osim_fail(ctx *x, const stance_xml_node *n, const char *fmt, ...);

/* a note "FILE:LINE: message" (the line of n) to the options' note callback, if any */
void stance_osim_note(ctx *x, const stance_xml_node *n, const char *fmt, ...);

/* a child of a body, a frame or ground besides its own properties: display elements
 * (ignored), an empty WrapObjectSet, empty <components>; anything else is unsupported */
int stance_osim_frame_child(ctx *x, const stance_xml_node *k, const stance_xml_node *in);

/* the text of n, true or false, into *v */
int stance_osim_get_bool(ctx *x, const stance_xml_node *n, int *v);

/* exactly want (<= 16) numbers of n's text into out */
int stance_osim_get_nums(ctx *x, const stance_xml_node *n, double *out, int want);

/* numbers of n's text into out (at most cap); *count gets how many */
int stance_osim_get_vec(ctx *x, const stance_xml_node *n, double *out, int cap, int *count);

/* copy the trimmed text of n into buf (error if too long) */
int stance_osim_get_word(ctx *x, const stance_xml_node *n, char *buf, size_t len);

/* display-only elements, ignored wherever they appear */
int stance_osim_is_display(const char *name);

/* -1 with a message if the child `name` of parent is missing (k == NULL) */
int stance_osim_need(ctx *x, const stance_xml_node *parent, const stance_xml_node *k, const char *name);

/* a set that must be empty (WrapObjectSet, PathWrapSet, ConstraintSet, ...) */
int stance_osim_set_empty(ctx *x, const stance_xml_node *set, const char *why);

/* -1 with "unsupported element <k> in <in>[: why]" */
int stance_osim_unsupported(ctx *x, const stance_xml_node *k, const stance_xml_node *in, const char *why);

/* ---- osim_joints.c: functions, bodies, joints, coordinate limits */

/* "/ground" or "/bodyset/NAME" into *fidx: -1 for ground, else the body's index in
 * the BodySet */
int stance_osim_body_from_path(ctx *x, const stance_xml_node *n, int *fidx);

/* Resolve a socket (a joint's socket_parent_frame / socket_child_frame, a bushing's
 * socket_frame1 / socket_frame2) of element jn: the name of one of its <frames> (a
 * PhysicalOffsetFrame: *fidx its body, pos and ori its translation and orientation), or
 * directly /ground or /bodyset/NAME (pos = ori = 0). *fidx as stance_osim_body_from_path. */
int stance_osim_resolve_frame(ctx *x, const stance_xml_node *jn, const stance_xml_node *sock,
                              const stance_xml_node *frames, int *fidx, double pos[3], double ori[3]);

/* the <Body> bn into model body b: mass, mass center, inertia */
int stance_osim_read_body(ctx *x, const stance_xml_node *bn, int b);

/* Read a function element into the model. `name`: the name it gets if it must be
 * named (splines and multipliers always, constants and lines only if named != 0).
 * Returns the function index or -1. */
int stance_osim_read_function(ctx *x, const stance_xml_node *fn, const char *name, int named);

/* the unit vector of an axis as the import computes it (v / |v|) into out; returns |v|
 * (out untouched if it is not > 0). The export checks its axes against it. */
double stance_osim_unit_axis(const double v[3], double out[3]);

/* the CustomJoint jn of model body b: its coordinates and the six axes of its
 * SpatialTransform */
int stance_osim_read_joint(ctx *x, const stance_xml_node *jn, int b);

/* One CoordinateLimitForce into the model's limits. A disabled one is skipped; one on
 * a locked coordinate (in the file or by --lock) is dropped: locking removes the degree
 * of freedom it acts on, so it cannot change the motion. */
int stance_osim_read_limit(ctx *x, const stance_xml_node *ln);

/* first pass over a joint: its child body, parent body and frames */
int stance_osim_scan_joint(ctx *x, const stance_xml_node *jn);

/* OpenSim 3: a child k of a joint that scan_joint3 reads (1), its CoordinateSet (1:
 * *cset = k, *objs = its <objects>, NULL if none), or neither (0); -1 on a duplicate */
int stance_osim_joint_child3(ctx *x, const stance_xml_node *k, const stance_xml_node **cset,
                             const stance_xml_node **objs);

/* One child k of a joint element jn that every joint type reads alike: the 3.x frames
 * and CoordinateSet (stance_osim_joint_child3, into *cset and *coords), the 4.0 frames
 * and sockets (read by the joint's scan), display elements, the 4.0 <coordinates>
 * (into *coords), <reverse> (refused when true) and an empty <components>. Returns 1
 * when it took k, 0 when k is none of these (the joint type's own, or unsupported),
 * -1 after an error. */
int stance_osim_joint_child(ctx *x, const stance_xml_node *k, const stance_xml_node *jn,
                            const stance_xml_node **cset, const stance_xml_node **coords);

/* the same for an OpenSim 3 joint, the CustomJoint inside the <Joint> of BodySet body
 * `child` (file index): parent_body, location_in_parent, orientation_in_parent,
 * location, orientation */
int stance_osim_scan_joint3(ctx *x, const stance_xml_node *jn, int child);

/* 1 if the function element fn is constant: a Constant, or a MultiplierFunction of
 * one (nested or not) */
int stance_osim_constant_function(const stance_xml_node *fn);

/* the one function element inside a <function> / <x_location> wrapper */
int stance_osim_wrapped_function(ctx *x, const stance_xml_node *w, const stance_xml_node **fn);

/* one <Coordinate> of the joint of model body b into the model (osim_joints.c) */
int stance_osim_read_coordinate(ctx *x, const stance_xml_node *cn, int b);

/* ---- osim_pin.c: PinJoint and UniversalJoint, as the CustomJoints they are */

/* the PinJoint or UniversalJoint jn of model body b: its coordinates and axes */
int stance_osim_read_pin_joint(ctx *x, const stance_xml_node *jn, int b);

/* ---- osim_wrap.c: wrap objects and path wraps */

/* the WrapObjectSet of model body b (0 = ground): its active WrapCylinders and
 * WrapSpheres into the model's wrap surfaces */
int stance_osim_read_wrap_set(ctx *x, const stance_xml_node *set, int b);

/* the wrap surfaces read so far in body order (each body's in file order) */
void stance_osim_order_wraps(ctx *x);

/* the PathWrapSet of muscle i (NULL: none) into its path wraps */
int stance_osim_read_path_wraps(ctx *x, const stance_xml_node *set, int i);

/* ---- osim_coupler.c: CoordinateCouplerConstraints */

/* the ConstraintSet: each enforced CoordinateCouplerConstraint makes its dependent
 * coordinate follow its function of the independent one */
int stance_osim_read_constraints(ctx *x, const stance_xml_node *set);

/* ---- osim_bushing.c: BushingForce and ExpressionBasedBushingForce */

/* 1 if name is a bushing element the import reads */
int stance_osim_is_bushing_element(const char *name);

/* a bushing element into the model's bushings (one the file disables is skipped with a
 * note) */
int stance_osim_read_bushing(ctx *x, const stance_xml_node *bn);

/* ---- osim_muscles.c: muscles and their paths */

/* the muscle elements the import reads */
int stance_osim_is_muscle_element(const char *name);

/* a muscle element into the model: its core values, parameters, curves and path */
int stance_osim_read_muscle(ctx *x, const stance_xml_node *mn);

#endif
