/* stance — wrapping one straight path segment over a surface: OpenSim's WrapCylinder,
 * WrapSphere and WrapEllipsoid (the geometry only; the muscle paths that use it are in
 * path.h).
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
 * tangent to within a degree; here they are exact, from the unrolled cylinder.
 *
 * The ellipsoid (semi-axes a, b, c along x, y, z, centred on the origin) follows
 * OpenSim's WrapEllipsoid, whose path is not a geodesic: it lies in a plane through P,
 * S and a point c1 on the surface, and its length depends on P and S through that plane
 * as well as the tangent points, so stance_wrap_ellipsoid returns its exact gradient.
 * Its decisions, OpenSim's, in coordinates scaled by 3 / (a + b + c):
 *  - an end with (x/a)^2 + (y/b)^2 + (z/c)^2 - 1 < -1e-4: INSIDE; the unit vectors to
 *    P and S within 1e-4 of parallel (|p.s - 1| < 1e-4): NONE; the line P + l (S - P)
 *    must meet the surface at two l in (0, 1), else NONE; otherwise MANDATORY (an
 *    ellipsoid never wraps a segment that misses it, quadrant or not);
 *  - c1 by the path wrap's method: midpoint — the closest surface point to the chord's
 *    midpoint; axial — the closest point, in the plane where the coordinate most
 *    parallel to the chord is 0, to where the chord's line crosses that plane; hybrid —
 *    that point while the chord's largest direction cosine mu exceeds 0.9, the fan
 *    (the closest point to the chord's midpoint plus the mean unit vector from 298 of
 *    its points to their closest points) below 0.7073, the closest point to a blend of
 *    the two between (mu reduced toward 0.7073 when the axial point falls off the
 *    chord or within 0.3 of its ends); closest points as OpenSim computes them (a
 *    point within 2e-13 of a coordinate plane goes to that plane's ellipse, with its
 *    special cases on the axes);
 *  - quadrant (axis, sign): c1 on the inactive side (DSIGN) is mirrored; if the fan was
 *    used it is then moved toward the plane by the fan weight and put back on the
 *    surface (OpenSim never sets the weight otherwise);
 *  - the tangent points lie on c1's side of P -> S (axial with the crossing off the
 *    chord, where OpenSim starts its search from the chord's ends: the side away from
 *    the section's centre); an end within 1e-4 of the surface is its own tangent point
 *    (the run starts at its radial projection onto the section);
 *  - the run turns from T1 to T2 the shorter way as seen from a0, where the coordinate
 *    axis most normal to the plane meets it; with a quadrant, the other way if the
 *    first or last chord of OpenSim's ~1 mm polyline (at least two chords) turns back
 *    toward its end point (an end on the surface, its own tangent point, never does).
 *    When a0 lies outside the section, OpenSim's rays from it cross the section twice
 *    and its polyline of the far crossings is no path on the surface (up to 0.9 m too
 *    long in the tests); the run then goes the tangent points' way.
 * The run's length is the exact arc length of the section (Gauss-Legendre panels over
 * its parametrisation), where OpenSim sums at most 499 chords of about 1 mm (shorter by
 * about 1e-3 of the arc); OpenSim's tangent points solve tangency to residuals of 1e-4,
 * here they are exact; its closest points stop at a polynomial residual of 1e-9, here
 * at convergence. */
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
