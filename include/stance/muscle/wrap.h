/* stance — wrapping one straight path segment over a surface: OpenSim's WrapCylinder
 * and WrapSphere (the geometry only; the muscle paths that use it are in path.h).
 *
 * Everything here is in the surface's own frame: the cylinder's axis is its z axis
 * through the origin (it is `length` long, centred on z = 0), the sphere is centred on
 * the origin. A segment from P to S either stays straight or becomes
 *   P -> T1 (straight, tangent to the surface at T1), T1 -> T2 (on the surface),
 *   T2 -> S (straight, tangent at T2),
 * the shortest such path on the chosen side: on the cylinder a helix (a straight line
 * once the cylinder is unrolled), on the sphere a great circle in the plane through P,
 * S and the centre. The path is a true geodesic with both ends tangent, so its length
 * is stationary in T1 and T2: dL/dP = (P - T1)/|P - T1| and dL/dS = (S - T2)/|S - T2|
 * exactly (the envelope theorem), which is what makes the path's speed and moment arms
 * exact without differentiating the tangent points.
 *
 * When the segment wraps (OpenSim's rules, WrapCylinder.cpp / WrapSphere.cpp):
 *  - either end inside the surface (cylinder: closer than the radius to the axis):
 *    STANCE_WRAP_INSIDE, no wrap;
 *  - no quadrant ("all"): the segment must cross the surface (MANDATORY); the path goes
 *    round the side the segment crosses (the shorter way);
 *  - quadrant (axis a = x, y or z, sign ±; the active half of the surface is where
 *    sign * coordinate a >= 0, DSIGN(0) = +1 as in OpenSim):
 *    cylinder — if either end is on the active side: MANDATORY if the segment crosses
 *    the cylinder, else WRAPPED if the ends are on opposite sides and the point of the
 *    segment's line nearest the axis is on the inactive side, else no wrap; if neither
 *    end is on the active side: WRAPPED. The way round is OpenSim's: the one whose
 *    tangent point from P lies on the active side (if both or neither do, the one whose
 *    tangent point toward S does; if none of the four does, the pair further apart);
 *    sphere — the segment must cross the sphere; MANDATORY if either end is on the
 *    active side, else WRAPPED; unless both ends are on the active side (then the
 *    shorter way) the path goes the way round whose bulge (T1 - P) + (T2 - S) points
 *    furthest along the active axis;
 *  - cylinder only: no wrap if both tangent points lie beyond the cylinder's ends
 *    (|z| > length / 2).
 * OpenSim finds the cylinder's tangent points by sliding them until the path is
 * tangent to within a degree; here they are exact, from the unrolled cylinder. */
#ifndef STANCE_WRAP_H
#define STANCE_WRAP_H

#ifdef __cplusplus
extern "C" {
#endif

/* what happened to a segment (OpenSim's WrapAction) */
typedef enum {
    STANCE_WRAP_NONE = 0,        /* straight: the segment misses the surface        */
    STANCE_WRAP_INSIDE = 1,      /* straight: an end is inside the surface           */
    STANCE_WRAP_WRAPPED = 2,     /* wrapped because a quadrant forces it              */
    STANCE_WRAP_MANDATORY = 3    /* wrapped because the segment crosses the surface  */
} stance_wrap_status;

/* a wrapped segment, in the surface frame */
typedef struct stance_wrap_result {
    int    status;      /* stance_wrap_status                                  */
    double t1[3];       /* tangent point reached from P                        */
    double t2[3];       /* tangent point that leaves toward S                  */
    double arc;         /* length on the surface from t1 to t2 (m)            */
    double length;      /* |P - t1| + arc + |t2 - S|, the wrapped length (m)  */
} stance_wrap_result;

/* Round a circle of radius r about the origin of the plane, from p to s (2-D points
 * outside the circle) in the direction dir (+1 counter-clockwise, -1 clockwise):
 * tangent points t1 (reached from p) and t2 (leaving toward s), the angle turned on the
 * circle theta in [0, 2 pi), and the tangent lengths l1 = |p - t1|, l2 = |s - t2|. */
void stance_wrap_circle(double r, const double p[2], const double s[2], int dir,
                        double t1[2], double t2[2], double *theta, double *l1, double *l2);

/* Wrap the segment p -> s over a cylinder of radius r and the given length (axis z,
 * centred on the origin), quadrant (axis, sign) with axis 0 or 1 (sign 0 = all).
 * Fills w and returns its status. */
int stance_wrap_cylinder(double r, double length, int axis, int sign, const double p[3],
                         const double s[3], stance_wrap_result *w);

/* Wrap the segment p -> s over a sphere of radius r centred on the origin, quadrant
 * (axis, sign). Fills w and returns its status. */
int stance_wrap_sphere(double r, int axis, int sign, const double p[3], const double s[3],
                       stance_wrap_result *w);

/* Wrap the segment p -> s over the ellipsoid of semi-axes dim (along x, y, z, centred
 * on the origin; OpenSim's WrapEllipsoid), quadrant (axis, sign), plane by `method`
 * (stance_wrap_method of stance/model/model.h). Fills w and returns its status (MANDATORY when it wraps: an
 * ellipsoid wraps only a segment that crosses it). If grad is not NULL it gets the
 * exact derivatives of w->length: dL/dp (grad[0..2]) and dL/ds (grad[3..5]), through
 * the tangent points and the plane alike (the straight segment's when it does not
 * wrap). */
int stance_wrap_ellipsoid(const double dim[3], int axis, int sign, int method, const double p[3],
                          const double s[3], stance_wrap_result *w, double grad[6]);

#ifdef __cplusplus
}
#endif

#endif
