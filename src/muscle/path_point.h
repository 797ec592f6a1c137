/* stance — a point of a muscle's current path, as the path evaluation (path.c) and the
 * wrapping of the path over its surfaces (path_wrap.c) share it. Private to the muscle
 * layer. */
#ifndef STANCE_PATH_POINT_H
#define STANCE_PATH_POINT_H

#include "stance/dynamics/dynamics.h"

/* a point of the current path: an active path point of the model, or a tangent point
 * of a wrap (fixed, for this evaluation, in the surface's body) */
typedef struct {
    int body;
    double local[3];        /* position in body coords                        */
    double pos[3];          /* position in ground (where its pull acts)       */
    double show[3];         /* where the path passes (pos, but for tangent points
                               whose pulls act elsewhere: path.c, exact_runs and
                               fixed_point_pulls)                                */
    double vel[3];          /* velocity in ground                             */
    int dcoord[3];          /* moving: coordinate of x, y, z (-1 if clamped/none) */
    double dlocal[3];       /* moving: d local[axis] / d coord                */
} path_point;

/* what a path with wraps knows besides of each of its points (a path without wraps
 * does without it) */
typedef struct {
    int src;                /* path point of the model it is; -1 for a tangent point */
    int wrap;               /* tangent point: its path wrap (index in pwrap_*); else -1 */
    int on_arc;             /* 1 if the path runs on a wrap surface from here to the next point */
    double arc;             /* that run's length (m)                          */
    int exact;              /* on_arc over an ellipsoid: grad holds the run's exact gradient */
    double grad[2][3];      /* d(length from the point before to the one after the run) /
                               d(those two points), ground frame                          */
} path_link;

/* Wrap muscle i's current path pts[0..*n) (its active path points, in order; ln[k].src
 * the model's path point of each, wrap -1, on_arc 0) over the muscle's surfaces,
 * OpenSim's way (GeometryPath::applyWrapObjects): each path wrap in turn takes the
 * segment within its range that crosses its surface (the first), or else the one a
 * quadrant makes wrap with the least lengthening, and puts its two tangent points into
 * the path; with several wraps this repeats until the length settles. *n grows by two
 * per wrap that acts (at most cap points in all). need_grad: the runs over ellipsoids
 * get their exact gradient (path_link.grad, exact = 1); 0 when only the length is
 * wanted. */
void stance_path_wrap(const stance_model *m, const stance_data *d, int i, path_point *pts,
                      path_link *ln, int *n, int cap, int need_grad);

/* one path wrap's surface frame in ground (rot: surface to ground; org: its origin),
 * standing in for where its body puts it */
typedef struct {
    int pwrap;              /* the path wrap (index in pwrap_*) it moves */
    double rot[9];
    double org[3];
} path_frame;

/* the same, the length alone (the return value): the tangent points get their
 * positions only, and the wraps repeat until the length changes by less than 1e-15 m
 * (at most 200 rounds), so that differences of it are smooth; fr (if not NULL) moves
 * one wrap's surface */
double stance_path_wrap_length(const stance_model *m, const stance_data *d, int i,
                               const path_frame *fr, path_point *pts, path_link *ln, int *n, int cap);

#endif
