/* stance — muscle paths: OpenSim's GeometryPath of fixed, conditional and moving path
 * points, wrapping over the surfaces of its PathWrapSet (cylinders, spheres, ellipsoids:
 * include/stance/muscle/wrap.h). Everything here is evaluated at the kinematics last
 * computed by stance_kinematics (positions and velocities of the bodies).
 *
 * Length L^MT is the sum of the straight segments between the active points and of the
 * runs on wrap surfaces between their tangent points; its rate dL^MT/dt is exact, from
 * the point velocities (moving points included, a tangent point moving with its
 * surface's body), not a difference quotient. A tension T pulls each point toward its
 * neighbours (a tangent point only toward its straight neighbour: the rest is the
 * surface's reaction); its generalized force is -T dL^MT/dq, so the moment arm about
 * a coordinate is r = -dL^MT/dq (OpenSim's convention). A run over an ellipsoid is not
 * a geodesic: its length depends on the points before and after it through the
 * wrapping plane too, so those two are pulled by its exact gradient and the ellipsoid's
 * body takes the reaction on the lines of those pulls. When one of those two is
 * another wrap's tangent point (a cylinder's, a sphere's, a second ellipsoid's: two
 * runs sharing one straight segment), the plane slides that point on its surface, so
 * the whole path is pulled by the gradient of its wraps' fixed point instead: fourth-
 * order central differences of that fixed point (converged to 1e-15 m) in the ground
 * position of each active path point and the ground pose of each acting surface, each
 * surface's wrench carried by its two tangent points' pulls (src/muscle/path.c,
 * fixed_point_pulls). Moment arms are then within about 1e-11 m of -dL/dq, dL/dt is
 * that gradient's rate and the path forces' power is -T dL/dt to rounding; it costs
 * (3 per active point + 6 per acting surface) x 4 evaluations of the path, about 20 ms
 * a muscle with the hybrid method. A path without wraps costs what it did before there
 * were any. */
#ifndef STANCE_PATH_H
#define STANCE_PATH_H

#include "stance/dynamics/dynamics.h"

#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_PATH_MAX_POINTS STANCE_MAX_MTU_POINTS   /* path points of one muscle */

/* Length of muscle i's path; *speed (if not NULL) gets dL/dt. If gen is not NULL the
 * moment arms -dL/dq are ADDED to gen[nq] (the generalized force of a unit tension). */
double stance_path_length(const stance_model *m, const stance_data *d, int i,
                          double *speed, double *gen);

/* Apply tension T (N, pulling) along muscle i's path: the spatial forces on the bodies
 * are ADDED to fbody[body] (ground frame, moment about the ground origin: the layout of
 * stance_data.fext), and the part due to moving points' own motion with q is ADDED to
 * gen[nq]. Together they equal -T dL/dq. */
void stance_path_apply(const stance_model *m, const stance_data *d, int i, double T,
                       double (*fbody)[6], double *gen);

/* moment arm -dL/dq of muscle i about coordinate c; NaN for a locked coordinate
 * (not in q: unlock it in a copy of the model to get its moment arm) and for a coupled
 * one (its share is in the moment arm about the coordinate it follows) */
double stance_path_moment_arm(const stance_model *m, const stance_data *d, int i, int c);

/* Geometry of every muscle's path at the current kinematics, kept between the length
 * pass and the force pass of one derivative evaluation (caller-owned scratch). */
typedef struct stance_path_geom {
    int    adr[STANCE_MAX_MTU];             /* first active point of each muscle        */
    int    npt[STANCE_MAX_MTU];             /* its number of active points              */
    int    pt_body[STANCE_MAX_PATH];        /* body of each active point                */
    double pt_pos[STANCE_MAX_PATH][3];      /* position in ground (where the pull acts) */
    double pt_show[STANCE_MAX_PATH][3];     /* where the path passes: pt_pos, but for the
                                               tangent points whose pulls act elsewhere
                                               (round an ellipsoid, and every surface of
                                               a path pulled by its fixed point) */
    double pt_pull[STANCE_MAX_PATH][3];     /* net pull per unit tension (ground)       */
    int    pt_moving[STANCE_MAX_PATH];      /* 1 if any of pt_mdof is >= 0              */
    int    pt_mdof[STANCE_MAX_PATH][3];     /* moving points: dof of x, y, z (-1 none)  */
    double pt_mdir[STANCE_MAX_PATH][3][3];  /* and d(position)/d(that dof), ground      */
} stance_path_geom;

/* all muscles: lengths lmt[nmtu], speeds vmt[nmtu], geometry into g. Returns 0, or
 * STANCE_STAGE_ERR (nothing computed) unless d's kinematics are current (stage >=
 * STANCE_STAGE_VELOCITY). */
int  stance_paths_eval(const stance_model *m, const stance_data *d, stance_path_geom *g,
                       double *lmt, double *vmt);

/* all muscles: tensions T[nmtu] along the paths of g, ADDED to fbody (ground frame,
 * moment about the ground origin) and gen[nq] (moving-point terms) */
void stance_paths_apply(const stance_model *m, const stance_path_geom *g, const double *T,
                        double (*fbody)[6], double *gen);

/* is path point k active at the current coordinates (conditional points) */
int stance_path_point_active(const stance_model *m, const stance_data *d, int k);

#ifdef __cplusplus
}
#endif

#endif
