/* stance — OpenSim 4.0 model export (include/stance/import/osim_export.h): a stance_model
 * written as an .osim document that stance_osim_import reads back to the same model,
 * and that OpenSim 4.0 loads. The layout follows OpenSim's gait2392 file (4.0 format):
 * a joint's frames are PhysicalOffsetFrames named BODY_offset; a TransformAxis holds its
 * function directly (`<LinearFunction name="function">`), a MultiplierFunction and a
 * MovingPathPoint in a wrapper (`<function>`, `<x_location>`); wrap surfaces sit in
 * their body's (or ground's) WrapObjectSet, in body order as the import orders them.
 * tests/test_osim_export.c checks the layout element for element against OpenSim's own
 * gait2392 and Rajagopal 2016 files.
 *
 * Where the import would not give back the same doubles by itself, the export chooses
 * the number it writes:
 *   - axes: the import divides an axis by its norm; the export writes an axis whose
 *     normalisation is the model's (checked with the import's own
 *     stance_osim_unit_axis): the model's unit axis or a neighbour a few units in the
 *     last place away, else the axis in the fewest digits, else a scaled neighbour
 *     (exact_axis);
 *   - limits: the import converts degrees to radians; the export writes the double
 *     nearest to value / (pi/180) (or * for stiffness and damping) whose conversion is
 *     the model's value.
 * Function and path point names follow the import's naming (JOINT.AXIS, MUSCLE-Pk,
 * POINT.x), so they come back as they were. */
#include "stance/base/error.h"
#include "stance/model/function.h"
#include "stance/model/limit.h"
#include "stance/import/osim_export.h"
#include "import/osim_internal.h"
#include "io/xml_write.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const axis_names[6] = { "rotation1", "rotation2", "rotation3",
                                           "translation1", "translation2", "translation3" };

/* -------------------------------------------------------------- exact numbers */

/* whether v, scaled by lam and moved by s[i] units in the last place of each
 * component, normalises to u on import; the moved vector in out */
static int axis_try(const double u[3], double lam, const int s[3], double out[3])
{
    double v[3], n[3];
    int i, k;
    for (i = 0; i < 3; i++) {
        v[i] = u[i] * lam;
        for (k = 0; k < abs(s[i]); k++) v[i] = nextafter(v[i], s[i] > 0 ? INFINITY : -INFINITY);
    }
    if (!(stance_osim_unit_axis(v, n) > 0.0)) return 0;
    if (n[0] != u[0] || n[1] != u[1] || n[2] != u[2]) return 0;
    for (i = 0; i < 3; i++) out[i] = v[i];
    return 1;
}

/* an axis whose import normalisation is the unit axis u (0 found, -1 none), tried in
 * this order:
 *   1. u itself or a neighbour within 3 units in the last place of each component
 *      (an axis normalised again);
 *   2. u rounded to 1 ... 17 significant digits (an axis a file gave in a few digits,
 *      normalised once: the file's own numbers come back);
 *   3. u scaled by 1 - k/2048 (k = 1 ... 1023: the rounding of the norm differs from
 *      scale to scale) and moved within 4 units in the last place. */
static int exact_axis(const double u[3], double out[3])
{
    static const int step[9] = { 0, 1, -1, 2, -2, 3, -3, 4, -4 };
    int a, b, c, d, k, i;
    for (a = 0; a < 7; a++)
        for (b = 0; b < 7; b++)
            for (c = 0; c < 7; c++) {
                const int s[3] = { step[a], step[b], step[c] };
                if (axis_try(u, 1.0, s, out)) return 0;
            }
    for (d = 1; d <= 17; d++) {
        double r[3], n[3];
        char buf[40];
        for (i = 0; i < 3; i++) {
            snprintf(buf, sizeof buf, "%.*g", d, u[i]);
            r[i] = strtod(buf, NULL);
        }
        if (stance_osim_unit_axis(r, n) > 0.0 && n[0] == u[0] && n[1] == u[1] && n[2] == u[2]) {
            for (i = 0; i < 3; i++) out[i] = r[i];
            return 0;
        }
    }
    for (k = 1; k < 1024; k++)
        for (a = 0; a < 9; a++)
            for (b = 0; b < 9; b++)
                for (c = 0; c < 9; c++) {
                    const int s[3] = { step[a], step[b], step[c] };
                    if (axis_try(u, 1.0 - k / 2048.0, s, out)) return 0;
                }
    return -1;
}

/* the OpenSim value v with conv(v) == x, conv multiplying by u (mul) or dividing by it:
 * the nearest double to the inverse or one within 8 units in the last place of it;
 * 0 found, -1 none (*v then the plain inverse) */
static int exact_unit(double x, double u, int mul, double *v)
{
    double c = mul ? x / u : x * u, t = c, lo = c, hi = c;
    int k;
    *v = c;
    for (k = 0; k <= 8; k++) {
        t = lo;
        if ((mul ? t * u : t / u) == x) { *v = t; return 0; }
        t = hi;
        if ((mul ? t * u : t / u) == x) { *v = t; return 0; }
        lo = nextafter(lo, -INFINITY);
        hi = nextafter(hi, INFINITY);
    }
    return -1;
}

/* ---------------------------------------------------------------- writing */

typedef struct {
    stance_xmlw w;
    const stance_model *m;
    const char *problem;      /* the first value that cannot be written exactly */
    char why[256];
} exporter;

static void problem(exporter *e, const char *fmt, const char *a, const char *b)
{
    if (e->problem) return;
    snprintf(e->why, sizeof e->why, fmt, a, b);
    e->problem = e->why;
}

static void num1(exporter *e, const char *tag, double v)
{
    stance_xmlw_nums(&e->w, tag, &v, 1);
}

/* function f as the element `tag` (a type name is chosen by f) with name attribute
 * `name` (NULL: none); f = -1 is the constant 0 */
static void write_function(exporter *e, int f, const char *name)
{
    const stance_model *m = e->m;
    stance_xmlw *w = &e->w;
    double ab[2];
    if (f < 0) {
        stance_xmlw_open(w, "Constant", name);
        num1(e, "value", 0.0);
        stance_xmlw_close(w);
        return;
    }
    switch (m->func_type[f]) {
    case STANCE_FN_CONSTANT:
        stance_xmlw_open(w, "Constant", name);
        num1(e, "value", m->func_a[f]);
        break;
    case STANCE_FN_LINEAR:
        stance_xmlw_open(w, "LinearFunction", name);
        ab[0] = m->func_a[f];
        ab[1] = m->func_b[f];
        stance_xmlw_nums(w, "coefficients", ab, 2);
        break;
    case STANCE_FN_SIMM_SPLINE:
    case STANCE_FN_PIECEWISE_LINEAR:
    case STANCE_FN_PIECEWISE_CONSTANT:
        stance_xmlw_open(w, m->func_type[f] == STANCE_FN_SIMM_SPLINE ? "SimmSpline"
                            : m->func_type[f] == STANCE_FN_PIECEWISE_LINEAR ? "PiecewiseLinearFunction"
                            : "PiecewiseConstantFunction", name);
        stance_xmlw_nums(w, "x", m->knot_x + m->func_knotadr[f], m->func_nknot[f]);
        stance_xmlw_nums(w, "y", m->knot_y + m->func_knotadr[f], m->func_nknot[f]);
        break;
    case STANCE_FN_NATURAL_SPLINE:
    case STANCE_FN_GCV_SPLINE:
        /* OpenSim reads a NaturalCubicSpline as a SimmSpline; the natural cubic spline
         * is its GCVSpline of half order 2 (error variance 0), read back as gcv_spline */
        stance_xmlw_open(w, "GCVSpline", name);
        num1(e, "half_order", m->func_type[f] == STANCE_FN_GCV_SPLINE ? m->func_order[f] : 2);
        num1(e, "error_variance", 0.0);
        stance_xmlw_nums(w, "x", m->knot_x + m->func_knotadr[f], m->func_nknot[f]);
        stance_xmlw_nums(w, "y", m->knot_y + m->func_knotadr[f], m->func_nknot[f]);
        break;
    case STANCE_FN_POLYNOMIAL:
        stance_xmlw_open(w, "PolynomialFunction", name);
        stance_xmlw_nums(w, "coefficients", m->fcoef + m->func_coefadr[f], m->func_ncoef[f]);
        break;
    case STANCE_FN_MULTIPLIER:
        stance_xmlw_open(w, "MultiplierFunction", name);
        stance_xmlw_open(w, "function", NULL);
        write_function(e, m->func_base[f], NULL);
        stance_xmlw_close(w);
        num1(e, "scale", m->func_a[f]);
        break;
    default:
        problem(e, "function %s: a type OpenSim export does not know%s", m->func_name[f], "");
        stance_xmlw_open(w, "Constant", name);
    }
    stance_xmlw_close(w);
}

/* "/ground" or "/bodyset/NAME" */
static const char *body_path(const stance_model *m, int b, char *buf, size_t len)
{
    if (b == 0) snprintf(buf, len, "/ground");
    else snprintf(buf, len, "/bodyset/%s", m->body_name[b]);
    return buf;
}

/* "/jointset/JOINT/COORD" */
static const char *coord_path(const stance_model *m, int c, char *buf, size_t len)
{
    snprintf(buf, len, "/jointset/%s/%s", m->jnt_name[m->coord_joint[c]], m->coord_name[c]);
    return buf;
}

/* the contact meshes on body b as display geometry (OpenSim shows a ContactMesh only
 * once a contact force has loaded it) */
static void write_mesh_geometry(exporter *e, const stance_osim_export_options *opt, int b)
{
    static const double green[3] = { 0, 0.8, 0.2 };
    stance_xmlw *w = &e->w;
    char name[STANCE_NAME_MAX + 16];
    int k, any = 0;
    for (k = 0; opt->contact && opt->mesh_file && k < opt->contact->nmesh; k++) {
        if (strcmp(opt->contact->mesh[k].body, e->m->body_name[b])) continue;
        if (!any++) stance_xmlw_open(w, "attached_geometry", NULL);
        snprintf(name, sizeof name, "%s_geom", opt->contact->mesh[k].name);
        stance_xmlw_open(w, "Mesh", name);
        stance_xmlw_text(w, "socket_frame", "..");
        stance_xmlw_open(w, "Appearance", NULL);
        stance_xmlw_nums(w, "color", green, 3);
        stance_xmlw_close(w);
        stance_xmlw_text(w, "mesh_file", opt->mesh_file[k]);
        stance_xmlw_close(w);
    }
    if (any) stance_xmlw_close(w);
}

/* the wrap surfaces fixed in body b (0 = ground) as its WrapObjectSet, if it has any */
static void write_wraps(exporter *e, int b)
{
    const stance_model *m = e->m;
    stance_xmlw *w = &e->w;
    int k, any = 0;
    for (k = 0; k < m->nwrap; k++) {
        int cyl = m->wrap_type[k] == STANCE_WRAP_CYLINDER, ell = m->wrap_type[k] == STANCE_WRAP_ELLIPSOID;
        if (m->wrap_body[k] != b) continue;
        if (!any++) {
            stance_xmlw_open(w, "WrapObjectSet", "wrapobjectset");
            stance_xmlw_open(w, "objects", NULL);
        }
        stance_xmlw_open(w, cyl ? "WrapCylinder" : ell ? "WrapEllipsoid" : "WrapSphere", m->wrap_name[k]);
        stance_xmlw_bool(w, "active", 1);
        stance_xmlw_nums(w, "xyz_body_rotation", m->wrap_ori[k], 3);
        stance_xmlw_nums(w, "translation", m->wrap_pos[k], 3);
        stance_xmlw_text(w, "quadrant", stance_wrap_quadrant_name(m->wrap_axis[k], m->wrap_sign[k]));
        if (ell) stance_xmlw_nums(w, "dimensions", m->wrap_dim[k], 3);
        else num1(e, "radius", m->wrap_radius[k]);
        if (cyl) num1(e, "length", m->wrap_length[k]);
        stance_xmlw_close(w);
    }
    if (any) {
        stance_xmlw_close(w);
        stance_xmlw_close(w);
    }
}

/* muscle u's path wraps as its PathWrapSet, if it has any */
static void write_path_wraps(exporter *e, int u)
{
    const stance_model *m = e->m;
    stance_xmlw *w = &e->w;
    char name[32], range[32];
    int k;
    if (!m->mtu_nwrap[u]) return;
    stance_xmlw_open(w, "PathWrapSet", NULL);
    stance_xmlw_open(w, "objects", NULL);
    for (k = 0; k < m->mtu_nwrap[u]; k++) {
        int p = m->mtu_wrapadr[u] + k;
        snprintf(name, sizeof name, "pathwrap%d", k + 1);
        snprintf(range, sizeof range, "%d %d", m->pwrap_range[p][0], m->pwrap_range[p][1]);
        stance_xmlw_open(w, "PathWrap", name);
        stance_xmlw_text(w, "wrap_object", m->wrap_name[m->pwrap_wrap[p]]);
        stance_xmlw_text(w, "method", stance_wrap_method_name(m->pwrap_method[p]));
        stance_xmlw_text(w, "range", range);
        stance_xmlw_close(w);
    }
    stance_xmlw_close(w);
    stance_xmlw_close(w);
}

/* each coupled coordinate as a CoordinateCouplerConstraint named for its function (the
 * import names the function for the constraint) */
static void write_couplers(exporter *e)
{
    const stance_model *m = e->m;
    stance_xmlw *w = &e->w;
    int c;
    if (!m->ncoupled) return;
    stance_xmlw_open(w, "ConstraintSet", "constraintset");
    stance_xmlw_open(w, "objects", NULL);
    for (c = 0; c < m->ncoord; c++) {
        int f = m->coord_couple_func[c];
        if (!m->coord_coupled[c]) continue;
        stance_xmlw_open(w, "CoordinateCouplerConstraint", m->func_name[f]);
        stance_xmlw_bool(w, "isEnforced", 1);
        stance_xmlw_open(w, "coupled_coordinates_function", NULL);
        write_function(e, f, NULL);
        stance_xmlw_close(w);
        stance_xmlw_text(w, "independent_coordinate_names", m->coord_name[m->coord_couple_coord[c]]);
        stance_xmlw_text(w, "dependent_coordinate_name", m->coord_name[c]);
        stance_xmlw_close(w);
    }
    stance_xmlw_close(w);
    stance_xmlw_close(w);
}

static void write_body(exporter *e, const stance_osim_export_options *opt, int b)
{
    const stance_model *m = e->m;
    stance_xmlw *w = &e->w;
    stance_xmlw_open(w, "Body", m->body_name[b]);
    write_mesh_geometry(e, opt, b);
    num1(e, "mass", m->body_mass[b]);
    stance_xmlw_nums(w, "mass_center", m->body_com[b], 3);
    stance_xmlw_nums(w, "inertia", m->body_inertia[b], 6);
    write_wraps(e, b);
    stance_xmlw_close(w);
}

/* the floor's body: 1 kg, unit inertia (the engine moves it kinematically; a mass only
 * keeps OpenSim's dynamics well posed), a thin box to show it */
static void write_floor_body(exporter *e)
{
    static const double zero[3] = { 0, 0, 0 }, inertia[6] = { 1, 1, 1, 0, 0, 0 };
    static const double half[3] = { 0.6, 0.001, 0.6 }, grey[3] = { 0.6, 0.6, 0.6 };
    stance_xmlw *w = &e->w;
    stance_xmlw_open(w, "Body", STANCE_OSIM_FLOOR_BODY);
    stance_xmlw_open(w, "attached_geometry", NULL);
    stance_xmlw_open(w, "Brick", STANCE_OSIM_FLOOR_BODY "_geom");
    stance_xmlw_text(w, "socket_frame", "..");
    stance_xmlw_open(w, "Appearance", NULL);
    stance_xmlw_nums(w, "color", grey, 3);
    stance_xmlw_close(w);
    stance_xmlw_nums(w, "half_lengths", half, 3);
    stance_xmlw_close(w);
    stance_xmlw_close(w);
    num1(e, "mass", 1.0);
    stance_xmlw_nums(w, "mass_center", zero, 3);
    stance_xmlw_nums(w, "inertia", inertia, 6);
    stance_xmlw_close(w);
}

static void write_coordinate(exporter *e, int c)
{
    const stance_model *m = e->m;
    stance_xmlw *w = &e->w;
    stance_xmlw_open(w, "Coordinate", m->coord_name[c]);
    /* OpenSim holds a locked coordinate at its default value */
    num1(e, "default_value", m->coord_locked[c] ? m->coord_lock_value[c] : m->coord_default[c]);
    num1(e, "default_speed_value", m->coord_default_speed[c]);
    stance_xmlw_nums(w, "range", m->coord_range[c], 2);
    stance_xmlw_bool(w, "clamped", 0);
    stance_xmlw_bool(w, "locked", m->coord_locked[c]);
    stance_xmlw_close(w);
}

/* a PhysicalOffsetFrame NAME on body b at (pos, ori) */
static void write_offset_frame(exporter *e, const char *name, int b, const double pos[3],
                               const double ori[3])
{
    stance_xmlw *w = &e->w;
    char path[STANCE_NAME_MAX + 16];
    stance_xmlw_open(w, "PhysicalOffsetFrame", name);
    stance_xmlw_text(w, "socket_parent", body_path(e->m, b, path, sizeof path));
    stance_xmlw_nums(w, "translation", pos, 3);
    stance_xmlw_nums(w, "orientation", ori, 3);
    stance_xmlw_close(w);
}

/* one TransformAxis: its coordinate (or none), the axis, its function */
static void write_axis(exporter *e, const char *jname, int k6, const double axis[3], int coord,
                       int func)
{
    const stance_model *m = e->m;
    stance_xmlw *w = &e->w;
    double v[3];
    stance_xmlw_open(w, "TransformAxis", axis_names[k6]);
    stance_xmlw_text(w, "coordinates", coord >= 0 ? m->coord_name[coord] : "");
    if (exact_axis(axis, v)) {
        problem(e, "joint %s, %s: no axis that the import normalises to the model's", jname,
                axis_names[k6]);
        memcpy(v, axis, sizeof v);
    }
    stance_xmlw_nums(w, "axis", v, 3);
    if (coord < 0 && func >= 0 && !stance_fn_is_constant(m, func))
        problem(e, "joint %s, %s: an axis without a coordinate must be a constant", jname,
                axis_names[k6]);
    write_function(e, func, "function");
    stance_xmlw_close(w);
}

static void write_joint(exporter *e, int b)
{
    const stance_model *m = e->m;
    stance_xmlw *w = &e->w;
    const int parent = m->body_parent[b];
    char pf[STANCE_NAME_MAX + 8], cf[STANCE_NAME_MAX + 8];
    int c, k;
    snprintf(pf, sizeof pf, "%s_offset", m->body_name[parent]);
    snprintf(cf, sizeof cf, "%s_offset", m->body_name[b]);
    stance_xmlw_open(w, "CustomJoint", m->jnt_name[b]);
    stance_xmlw_text(w, "socket_parent_frame", pf);
    stance_xmlw_text(w, "socket_child_frame", cf);
    stance_xmlw_open(w, "coordinates", NULL);
    for (c = 0; c < m->ncoord; c++)
        if (m->coord_joint[c] == b) write_coordinate(e, c);
    stance_xmlw_close(w);
    stance_xmlw_open(w, "frames", NULL);
    write_offset_frame(e, pf, parent, m->jnt_parent_pos[b], m->jnt_parent_ori[b]);
    write_offset_frame(e, cf, b, m->jnt_child_pos[b], m->jnt_child_ori[b]);
    stance_xmlw_close(w);
    stance_xmlw_open(w, "SpatialTransform", NULL);
    for (k = 0; k < 6; k++)
        write_axis(e, m->jnt_name[b], k, m->jnt_axis[b][k], m->jnt_axis_coord[b][k],
                   m->jnt_axis_func[b][k]);
    stance_xmlw_close(w);
    stance_xmlw_close(w);
}

/* the floor's joint: ground to platform, translations along ground x, y, z */
static void write_floor_joint(exporter *e, double height)
{
    static const char *const cname[3] = { "platform_x", "platform_y", "platform_z" };
    static const double zero[3] = { 0, 0, 0 }, range[2] = { -1, 1 };
    static const double unit[3][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
    static const double one[2] = { 1, 0 };
    stance_xmlw *w = &e->w;
    const double at[3] = { 0, height, 0 };
    int k;
    stance_xmlw_open(w, "CustomJoint", STANCE_OSIM_FLOOR_JOINT);
    stance_xmlw_text(w, "socket_parent_frame", "ground_offset");
    stance_xmlw_text(w, "socket_child_frame", STANCE_OSIM_FLOOR_BODY "_offset");
    stance_xmlw_open(w, "coordinates", NULL);
    for (k = 0; k < 3; k++) {
        stance_xmlw_open(w, "Coordinate", cname[k]);
        num1(e, "default_value", 0.0);
        num1(e, "default_speed_value", 0.0);
        stance_xmlw_nums(w, "range", range, 2);
        stance_xmlw_bool(w, "clamped", 0);
        stance_xmlw_bool(w, "locked", 0);
        stance_xmlw_close(w);
    }
    stance_xmlw_close(w);
    stance_xmlw_open(w, "frames", NULL);
    stance_xmlw_open(w, "PhysicalOffsetFrame", "ground_offset");
    stance_xmlw_text(w, "socket_parent", "/ground");
    stance_xmlw_nums(w, "translation", at, 3);
    stance_xmlw_nums(w, "orientation", zero, 3);
    stance_xmlw_close(w);
    stance_xmlw_open(w, "PhysicalOffsetFrame", STANCE_OSIM_FLOOR_BODY "_offset");
    stance_xmlw_text(w, "socket_parent", "/bodyset/" STANCE_OSIM_FLOOR_BODY);
    stance_xmlw_nums(w, "translation", zero, 3);
    stance_xmlw_nums(w, "orientation", zero, 3);
    stance_xmlw_close(w);
    stance_xmlw_close(w);
    stance_xmlw_open(w, "SpatialTransform", NULL);
    for (k = 0; k < 6; k++) {
        stance_xmlw_open(w, "TransformAxis", axis_names[k]);
        stance_xmlw_text(w, "coordinates", k < 3 ? "" : cname[k - 3]);
        stance_xmlw_nums(w, "axis", unit[k % 3], 3);
        if (k < 3) {
            stance_xmlw_open(w, "Constant", "function");
            num1(e, "value", 0.0);
        } else {
            stance_xmlw_open(w, "LinearFunction", "function");
            stance_xmlw_nums(w, "coefficients", one, 2);
        }
        stance_xmlw_close(w);
        stance_xmlw_close(w);
    }
    stance_xmlw_close(w);
    stance_xmlw_close(w);
}

/* the set parameters of map[0..n) (stance_mtu_param, NaN = unset) as elements */
static void write_params(exporter *e, int u, const int *map, const char *const *tag, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        double v = e->m->mtu_param[u][map[i]];
        if (!isnan(v)) num1(e, tag[i], v);
    }
}

/* a curve element MUSCLE_KIND holding the set parameters, if any is set */
static void write_curve(exporter *e, int u, const char *kind, const int *map,
                        const char *const *tag, int n)
{
    char name[STANCE_NAME_MAX + 32];
    int i, any = 0;
    for (i = 0; i < n; i++)
        if (!isnan(e->m->mtu_param[u][map[i]])) any = 1;
    if (!any) return;
    snprintf(name, sizeof name, "%s_%s", e->m->mtu_name[u], kind);
    stance_xmlw_open(&e->w, kind, name);
    write_params(e, u, map, tag, n);
    stance_xmlw_close(&e->w);
}

/* the name of moving point p (of muscle u, k-th, 0-based): the stem of its functions'
 * names if they are STEM.x, STEM.y, STEM.z (as the import names them), else MUSCLE-Pk */
static void moving_name(const stance_model *m, int u, int p, int k, char *buf, size_t len)
{
    const char *fx = m->path_mfunc[p][0] >= 0 ? m->func_name[m->path_mfunc[p][0]] : "";
    size_t n = strlen(fx);
    int i, same = n > 2 && fx[n - 2] == '.' && fx[n - 1] == 'x';
    for (i = 1; i < 3 && same; i++) {
        const char *fi = m->path_mfunc[p][i] >= 0 ? m->func_name[m->path_mfunc[p][i]] : "";
        same = strlen(fi) == n && !strncmp(fi, fx, n - 1) && fi[n - 1] == 'x' + i;
    }
    if (same && n - 2 < len) {
        memcpy(buf, fx, n - 2);
        buf[n - 2] = '\0';
    } else
        snprintf(buf, len, "%s-P%d", m->mtu_name[u], k + 1);
}

static void write_point(exporter *e, int u, int p, int k)
{
    static const char *const sock[3] = { "socket_x_coordinate", "socket_y_coordinate",
                                         "socket_z_coordinate" };
    static const char *const loc[3] = { "x_location", "y_location", "z_location" };
    const stance_model *m = e->m;
    stance_xmlw *w = &e->w;
    char name[STANCE_NAME_MAX + 16], path[2 * STANCE_NAME_MAX + 16];
    int i;
    switch (m->path_type[p]) {
    case STANCE_PATH_CONDITIONAL:
        snprintf(name, sizeof name, "%s-P%d", m->mtu_name[u], k + 1);
        stance_xmlw_open(w, "ConditionalPathPoint", name);
        stance_xmlw_text(w, "socket_parent_frame", body_path(m, m->path_body[p], path, sizeof path));
        stance_xmlw_nums(w, "location", m->path_pos[p], 3);
        stance_xmlw_text(w, "socket_coordinate", coord_path(m, m->path_coord[p], path, sizeof path));
        stance_xmlw_nums(w, "range", m->path_range[p], 2);
        break;
    case STANCE_PATH_MOVING:
        moving_name(m, u, p, k, name, sizeof name);
        stance_xmlw_open(w, "MovingPathPoint", name);
        stance_xmlw_text(w, "socket_parent_frame", body_path(m, m->path_body[p], path, sizeof path));
        for (i = 0; i < 3; i++)
            stance_xmlw_text(w, sock[i], coord_path(m, m->path_mcoord[p][i], path, sizeof path));
        for (i = 0; i < 3; i++) {
            stance_xmlw_open(w, loc[i], NULL);
            write_function(e, m->path_mfunc[p][i], NULL);
            stance_xmlw_close(w);
        }
        break;
    default:
        snprintf(name, sizeof name, "%s-P%d", m->mtu_name[u], k + 1);
        stance_xmlw_open(w, "PathPoint", name);
        stance_xmlw_text(w, "socket_parent_frame", body_path(m, m->path_body[p], path, sizeof path));
        stance_xmlw_nums(w, "location", m->path_pos[p], 3);
    }
    stance_xmlw_close(w);
}

/* the parameter elements of each kind, in params/README.md's order */
static const int millard_p[] = { STANCE_MP_FIBER_DAMPING, STANCE_MP_DEFAULT_ACTIVATION,
    STANCE_MP_MINIMUM_ACTIVATION, STANCE_MP_ACTIVATION_TIME_CONSTANT,
    STANCE_MP_DEACTIVATION_TIME_CONSTANT };
static const char *const millard_t[] = { "fiber_damping", "default_activation",
    "minimum_activation", "activation_time_constant", "deactivation_time_constant" };
static const int afl_p[] = { STANCE_MP_AFL_MIN_ACTIVE_LENGTH, STANCE_MP_AFL_TRANSITION_LENGTH,
    STANCE_MP_AFL_MAX_ACTIVE_LENGTH, STANCE_MP_AFL_SHALLOW_ASCENDING_SLOPE,
    STANCE_MP_AFL_MINIMUM_VALUE };
static const char *const afl_t[] = { "min_norm_active_fiber_length",
    "transition_norm_fiber_length", "max_norm_active_fiber_length", "shallow_ascending_slope",
    "minimum_value" };
static const int fv_p[] = { STANCE_MP_FV_CONCENTRIC_SLOPE_AT_VMAX,
    STANCE_MP_FV_CONCENTRIC_SLOPE_NEAR_VMAX, STANCE_MP_FV_ISOMETRIC_SLOPE,
    STANCE_MP_FV_ECCENTRIC_SLOPE_AT_VMAX, STANCE_MP_FV_ECCENTRIC_SLOPE_NEAR_VMAX,
    STANCE_MP_FV_MAX_ECCENTRIC_MULTIPLIER, STANCE_MP_FV_CONCENTRIC_CURVINESS,
    STANCE_MP_FV_ECCENTRIC_CURVINESS };
static const char *const fv_t[] = { "concentric_slope_at_vmax", "concentric_slope_near_vmax",
    "isometric_slope", "eccentric_slope_at_vmax", "eccentric_slope_near_vmax",
    "max_eccentric_velocity_force_multiplier", "concentric_curviness", "eccentric_curviness" };
static const int fpe_p[] = { STANCE_MP_FPE_STRAIN_AT_ZERO_FORCE,
    STANCE_MP_FPE_STRAIN_AT_ONE_NORM_FORCE, STANCE_MP_FPE_STIFFNESS_AT_LOW_FORCE,
    STANCE_MP_FPE_STIFFNESS_AT_ONE_NORM_FORCE, STANCE_MP_FPE_CURVINESS };
static const char *const fpe_t[] = { "strain_at_zero_force", "strain_at_one_norm_force",
    "stiffness_at_low_force", "stiffness_at_one_norm_force", "curviness" };
static const int tfl_p[] = { STANCE_MP_TFL_STRAIN_AT_ONE_NORM_FORCE,
    STANCE_MP_TFL_STIFFNESS_AT_ONE_NORM_FORCE, STANCE_MP_TFL_NORM_FORCE_AT_TOE_END,
    STANCE_MP_TFL_CURVINESS };
static const char *const tfl_t[] = { "strain_at_one_norm_force", "stiffness_at_one_norm_force",
    "norm_force_at_toe_end", "curviness" };
static const int thelen_p[] = { STANCE_MP_THELEN_FMAX_TENDON_STRAIN,
    STANCE_MP_THELEN_FMAX_MUSCLE_STRAIN, STANCE_MP_THELEN_KSHAPE_ACTIVE,
    STANCE_MP_THELEN_KSHAPE_PASSIVE, STANCE_MP_THELEN_AF, STANCE_MP_THELEN_FLEN,
    STANCE_MP_THELEN_ACTIVATION_TIME_CONSTANT, STANCE_MP_THELEN_DEACTIVATION_TIME_CONSTANT };
static const char *const thelen_t[] = { "FmaxTendonStrain", "FmaxMuscleStrain", "KshapeActive",
    "KshapePassive", "Af", "Flen", "activation_time_constant", "deactivation_time_constant" };

#define N_OF(a) ((int)(sizeof a / sizeof a[0]))

static void write_muscle(exporter *e, int u)
{
    const stance_model *m = e->m;
    stance_xmlw *w = &e->w;
    const int millard = m->mtu_type[u] == STANCE_MTU_MILLARD2012;
    int k;
    stance_xmlw_open(w, millard ? "Millard2012EquilibriumMuscle" : "Thelen2003Muscle", m->mtu_name[u]);
    stance_xmlw_bool(w, "appliesForce", 1);
    stance_xmlw_open(w, "GeometryPath", "geometrypath");
    stance_xmlw_open(w, "PathPointSet", NULL);
    stance_xmlw_open(w, "objects", NULL);
    for (k = 0; k < m->mtu_npath[u]; k++) write_point(e, u, m->mtu_pathadr[u] + k, k);
    stance_xmlw_close(w);
    stance_xmlw_close(w);
    write_path_wraps(e, u);
    stance_xmlw_close(w);
    num1(e, "max_isometric_force", m->mtu_fmax[u]);
    num1(e, "optimal_fiber_length", m->mtu_lopt[u]);
    num1(e, "tendon_slack_length", m->mtu_lts[u]);
    num1(e, "pennation_angle_at_optimal", m->mtu_penn[u]);
    num1(e, "max_contraction_velocity", m->mtu_vmax[u]);
    if (m->mtu_tendon[u] == STANCE_TENDON_RIGID) stance_xmlw_bool(w, "ignore_tendon_compliance", 1);
    if (millard) {
        write_params(e, u, millard_p, millard_t, N_OF(millard_p));
        write_curve(e, u, "ActiveForceLengthCurve", afl_p, afl_t, N_OF(afl_p));
        write_curve(e, u, "ForceVelocityCurve", fv_p, fv_t, N_OF(fv_p));
        write_curve(e, u, "FiberForceLengthCurve", fpe_p, fpe_t, N_OF(fpe_p));
        write_curve(e, u, "TendonForceLengthCurve", tfl_p, tfl_t, N_OF(tfl_p));
    } else
        write_params(e, u, thelen_p, thelen_t, N_OF(thelen_p));
    stance_xmlw_close(w);
}

/* a CoordinateLimitForce in OpenSim's units, each number chosen so that the import's
 * conversion gives the model's value */
static void write_limit(exporter *e, int k)
{
    const stance_model *m = e->m;
    stance_xmlw *w = &e->w;
    const double u = stance_limit_unit(m->coord_type[m->lim_coord[k]]);
    const double si[6] = { m->lim_upper[k], m->lim_k_upper[k], m->lim_lower[k],
                           m->lim_k_lower[k], m->lim_damping[k], m->lim_transition[k] };
    static const int mul[6] = { 1, 0, 1, 0, 0, 1 };   /* import: value * u, or / u */
    static const char *const tag[6] = { "upper_limit", "upper_stiffness", "lower_limit",
                                        "lower_stiffness", "damping", "transition" };
    int i;
    stance_xmlw_open(w, "CoordinateLimitForce", m->lim_name[k]);
    stance_xmlw_bool(w, "appliesForce", 1);
    stance_xmlw_text(w, "coordinate", m->coord_name[m->lim_coord[k]]);
    for (i = 0; i < 6; i++) {
        double v;
        if (exact_unit(si[i], u, mul[i], &v))
            problem(e, "limit %s, %s: no value that converts back exactly", m->lim_name[k], tag[i]);
        num1(e, tag[i], v);
    }
    stance_xmlw_bool(w, "compute_dissipation_energy", 0);
    stance_xmlw_close(w);
}

/* a BushingForce or ExpressionBasedBushingForce: its two frames as PhysicalOffsetFrames
 * of its own (BODY_offset), then its law */
static void write_bushing(exporter *e, int k)
{
    static const char *const expr_tag[6] = { "Mx_expression", "My_expression", "Mz_expression",
                                             "Fx_expression", "Fy_expression", "Fz_expression" };
    const stance_model *m = e->m;
    stance_xmlw *w = &e->w;
    const int lin = m->bush_type[k] == STANCE_BUSH_LINEAR;
    char fname[2][STANCE_NAME_MAX + 8];
    int j;
    for (j = 0; j < 2; j++) snprintf(fname[j], sizeof fname[j], "%s_offset", m->body_name[m->bush_body[k][j]]);
    stance_xmlw_open(w, lin ? "BushingForce" : "ExpressionBasedBushingForce", m->bush_name[k]);
    stance_xmlw_text(w, "socket_frame1", fname[0]);
    stance_xmlw_text(w, "socket_frame2", fname[1]);
    stance_xmlw_bool(w, "appliesForce", 1);
    stance_xmlw_open(w, "frames", NULL);
    for (j = 0; j < 2; j++)
        write_offset_frame(e, fname[j], m->bush_body[k][j], m->bush_pos[k][j], m->bush_ori[k][j]);
    stance_xmlw_close(w);
    if (lin) {
        stance_xmlw_nums(w, "rotational_stiffness", m->bush_k[k], 3);
        stance_xmlw_nums(w, "translational_stiffness", m->bush_k[k] + 3, 3);
    } else
        for (j = 0; j < 6; j++) stance_xmlw_text(w, expr_tag[j], m->bush_expr[k][j]);
    stance_xmlw_nums(w, "rotational_damping", m->bush_c[k], 3);
    stance_xmlw_nums(w, "translational_damping", m->bush_c[k] + 3, 3);
    stance_xmlw_close(w);
}

/* the floor surface (normal +y of the platform) and the foot meshes */
static void write_contact(exporter *e, const stance_osim_export_options *opt)
{
    static const double zero[3] = { 0, 0, 0 };
    const double up[3] = { 0, 0, -1.5707963267948966 };   /* half-space normal -x -> +y */
    stance_xmlw *w = &e->w;
    char path[STANCE_NAME_MAX + 16];
    int k;
    stance_xmlw_open(w, "ContactGeometrySet", "contactgeometryset");
    stance_xmlw_open(w, "objects", NULL);
    if (opt->floor) {
        stance_xmlw_open(w, "ContactHalfSpace", "floor");
        stance_xmlw_text(w, "socket_frame", "/bodyset/" STANCE_OSIM_FLOOR_BODY);
        stance_xmlw_nums(w, "location", zero, 3);
        stance_xmlw_nums(w, "orientation", up, 3);
        stance_xmlw_close(w);
    }
    for (k = 0; opt->contact && k < opt->contact->nmesh; k++) {
        const stance_mesh *me = &opt->contact->mesh[k];
        int b = stance_body_index(e->m, me->body);
        if (b < 0) {
            problem(e, "contact mesh %s: no body %s in the model", me->name, me->body);
            b = 0;
        }
        stance_xmlw_open(w, "ContactMesh", me->name);
        stance_xmlw_text(w, "socket_frame", body_path(e->m, b, path, sizeof path));
        /* the mesh file holds the vertices in body coordinates */
        stance_xmlw_nums(w, "location", zero, 3);
        stance_xmlw_nums(w, "orientation", zero, 3);
        stance_xmlw_text(w, "filename", opt->mesh_file ? opt->mesh_file[k] : "");
        stance_xmlw_close(w);
    }
    stance_xmlw_close(w);
    stance_xmlw_close(w);
}

/* a name of the floor that the model uses already */
static const char *floor_clash(const stance_model *m)
{
    static const char *const cname[3] = { "platform_x", "platform_y", "platform_z" };
    int b, k;
    for (b = 0; b < m->nbody; b++) {
        if (!strcmp(m->body_name[b], STANCE_OSIM_FLOOR_BODY)) return "a body named " STANCE_OSIM_FLOOR_BODY;
        if (b > 0 && !strcmp(m->jnt_name[b], STANCE_OSIM_FLOOR_JOINT))
            return "a joint named " STANCE_OSIM_FLOOR_JOINT;
    }
    for (k = 0; k < 3; k++)
        if (stance_coord_index(m, cname[k]) >= 0) return "a coordinate named like the floor's";
    return NULL;
}

int stance_osim_export(const stance_model *m, const stance_osim_export_options *opt,
                       FILE *f, char *err, size_t errlen)
{
    static const stance_osim_export_options none = { 0, 0.0, NULL, NULL, NULL };
    exporter *e;
    stance_xmlw *w;
    const char *clash;
    int b, u, k, rc;
    if (!opt) opt = &none;
    if (opt->floor && (clash = floor_clash(m)))
        return stance_err_fail(err, errlen, "the model has %s: export it without the floor", clash);
    if (!isfinite(opt->floor_height))
        return stance_err_fail(err, errlen, "the floor height is not finite");
    e = calloc(1, sizeof *e);
    if (!e) return stance_err_fail(err, errlen, "out of memory");
    e->m = m;
    w = &e->w;
    stance_xmlw_begin(w, f);
    stance_xmlw_open_attr(w, "OpenSimDocument", "Version", "40000");
    stance_xmlw_open(w, "Model", m->name);
    stance_xmlw_open(w, "Ground", "ground");
    write_wraps(e, 0);
    stance_xmlw_close(w);
    stance_xmlw_nums(w, "gravity", m->gravity, 3);
    if (opt->credits) stance_xmlw_text(w, "credits", opt->credits);
    stance_xmlw_text(w, "length_units", "meters");
    stance_xmlw_text(w, "force_units", "N");

    stance_xmlw_open(w, "BodySet", "bodyset");
    stance_xmlw_open(w, "objects", NULL);
    for (b = 1; b < m->nbody; b++) write_body(e, opt, b);
    if (opt->floor) write_floor_body(e);
    stance_xmlw_close(w);
    stance_xmlw_close(w);

    stance_xmlw_open(w, "JointSet", "jointset");
    stance_xmlw_open(w, "objects", NULL);
    for (b = 1; b < m->nbody; b++) write_joint(e, b);
    if (opt->floor) write_floor_joint(e, opt->floor_height);
    stance_xmlw_close(w);
    stance_xmlw_close(w);

    write_couplers(e);

    stance_xmlw_open(w, "ForceSet", "forceset");
    stance_xmlw_open(w, "objects", NULL);
    for (u = 0; u < m->nmtu; u++) write_muscle(e, u);
    for (k = 0; k < m->nlimit; k++) write_limit(e, k);
    for (k = 0; k < m->nbush; k++) write_bushing(e, k);
    stance_xmlw_close(w);
    stance_xmlw_close(w);

    if (opt->floor || (opt->contact && opt->contact->nmesh > 0)) write_contact(e, opt);
    stance_xmlw_close(w);
    stance_xmlw_close(w);

    rc = stance_xmlw_end(w, err, errlen);
    if (!rc && e->problem) {
        stance_err_set(err, errlen, "%s", e->problem);
        rc = -1;
    }
    free(e);
    return rc;
}

int stance_osim_export_obj(const stance_mesh *mesh, FILE *f, char *err, size_t errlen)
{
    char a[40], b[40], c[40];
    int i, bad = 0;
    if (fprintf(f, "# contact mesh %s on body %s (vertices in body coordinates, m)\n",
                mesh->name, mesh->body) < 0) bad = 1;
    for (i = 0; i < mesh->nvert && !bad; i++) {
        const double *v = mesh->vert[i];
        if (!isfinite(v[0]) || !isfinite(v[1]) || !isfinite(v[2]))
            return stance_err_fail(err, errlen, "mesh %s: vertex %d is not finite", mesh->name, i);
        if (fprintf(f, "v %s %s %s\n", stance_xmlw_fmt(v[0], a, sizeof a),
                    stance_xmlw_fmt(v[1], b, sizeof b), stance_xmlw_fmt(v[2], c, sizeof c)) < 0) bad = 1;
    }
    for (i = 0; i < mesh->nface && !bad; i++) {
        const int *t = mesh->face_vert[i];
        if (fprintf(f, "f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1) < 0) bad = 1;
    }
    if (bad || ferror(f)) return stance_err_fail(err, errlen, "mesh %s: write failed", mesh->name);
    return 0;
}
