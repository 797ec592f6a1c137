/* stance — the model's checks and derived fields: stance_model_finalize
 * (include/stance/model/model.h). The loader and the importer both call it: it checks
 * the counts, names, tree order, values and references, and fills what the dynamics
 * reads on every call (joint frame rotations, degrees of freedom, spatial inertias,
 * welded leaves folded into their parents, spline coefficients). */
#include "stance/base/error.h"
#include "stance/model/model.h"
#include "stance/math/spatial.h"
#include "stance/model/function.h"
#include "model/joint.h"
#include "model/model_internal.h"

#include <float.h>
#include <math.h>
#include <string.h>

/* ------------------------------------------------------------------ value rules */

const char *stance_inertia_problem(const double I[6])
{
    double xx = I[0], yy = I[1], zz = I[2], xy = I[3], xz = I[4], yz = I[5];
    double m2, det;
    int i;
    for (i = 0; i < 6; i++)
        if (!isfinite(I[i])) return "inertia is not finite";
    m2 = xx * yy - xy * xy;
    det = xx * (yy * zz - yz * yz) - xy * (xy * zz - yz * xz) + xz * (xy * yz - yy * xz);
    if (!(xx > 0) || !(m2 > 0) || !(det > 0))
        return "inertia is not positive definite";
    return NULL;
}

int stance_inertia_physical(const double I[6])
{
    double xx = I[0], yy = I[1], zz = I[2], xy = I[3], xz = I[4], yz = I[5];
    double p1, q, p2, p, e1, e2, e3, tol;
    /* principal moments: eigenvalues of the symmetric matrix (trigonometric form) */
    p1 = xy * xy + xz * xz + yz * yz;
    q = (xx + yy + zz) / 3.0;
    if (p1 == 0.0) {
        e1 = xx; e2 = yy; e3 = zz;
    } else {
        double b[6], r, phi;
        p2 = (xx - q) * (xx - q) + (yy - q) * (yy - q) + (zz - q) * (zz - q) + 2.0 * p1;
        p = sqrt(p2 / 6.0);
        b[0] = (xx - q) / p; b[1] = (yy - q) / p; b[2] = (zz - q) / p;
        b[3] = xy / p; b[4] = xz / p; b[5] = yz / p;
        r = 0.5 * (b[0] * (b[1] * b[2] - b[5] * b[5]) - b[3] * (b[3] * b[2] - b[5] * b[4])
                   + b[4] * (b[3] * b[5] - b[1] * b[4]));
        if (r < -1.0) r = -1.0;
        if (r > 1.0) r = 1.0;
        phi = acos(r) / 3.0;
        e1 = q + 2.0 * p * cos(phi);
        e3 = q + 2.0 * p * cos(phi + 2.0 * 3.14159265358979323846 / 3.0);
        e2 = 3.0 * q - e1 - e3;
    }
    tol = 1e-9 * 3.0 * q;
    return !(e1 + e2 < e3 - tol || e1 + e3 < e2 - tol || e2 + e3 < e1 - tol);
}

const char *stance_mtu_core_problem(int k, double v)
{
    if (!isfinite(v)) return "must be finite";
    if (k == 3) {
        if (!(v >= 0.0 && v < 1.57079632679489661923)) return "must be in [0, pi/2)";
    } else if (!(v > 0.0)) {
        return "must be > 0";
    }
    return NULL;
}

/* ------------------------------------------------------------------ finalize */

/* the coordinate limits refer to free coordinates and make sense (the importer's path;
 * the limits.txt reader checks the same line by line) */
static int check_limits(const stance_model *m, char *err, size_t errlen)
{
    int k;
    for (k = 0; k < m->nlimit; k++) {
        const char *why = stance_model_name_problem(m->lim_name[k]);
        int c = m->lim_coord[k];
        if (why) {
            stance_err_set(err, errlen, "limit %d name \"%s\" %s", k, m->lim_name[k], why);
            return -1;
        }
        if (c < 0 || c >= m->ncoord || m->coord_locked[c]) {
            stance_err_set(err, errlen, "limit %s: its coordinate must exist and be free", m->lim_name[k]);
            return -1;
        }
        if (!(m->lim_lower[k] < m->lim_upper[k]) || !(m->lim_k_lower[k] >= 0.0)
            || !(m->lim_k_upper[k] >= 0.0) || !(m->lim_damping[k] >= 0.0)
            || !(m->lim_transition[k] > 0.0) || !isfinite(m->lim_upper[k] - m->lim_lower[k])
            || !isfinite(m->lim_k_lower[k] + m->lim_k_upper[k] + m->lim_damping[k]
                         + m->lim_transition[k])) {
            stance_err_set(err, errlen, "limit %s: expected lower < upper, stiffnesses and damping "
                    ">= 0, transition > 0, all finite", m->lim_name[k]);
            return -1;
        }
    }
    return 0;
}

/* the counts against the capacities, the model's name and gravity: everything the
 * checks below index with or read first */
static int check_header(const stance_model *m, char *err, size_t errlen)
{
    const char *why;
    int i;

    if (m->nbody < 1 || m->nbody > STANCE_MAX_BODY) {
        stance_err_set(err, errlen, "nbody = %d: expected 1..%d", m->nbody, STANCE_MAX_BODY);
        return -1;
    }
    if (m->ncoord < 0 || m->ncoord > STANCE_MAX_COORD || m->nfunc < 0
        || m->nfunc > STANCE_MAX_FUNC || m->nknot < 0 || m->nknot > STANCE_MAX_KNOT
        || m->nfcoef < 0 || m->nfcoef > STANCE_MAX_FCOEF
        || m->nmtu < 0 || m->nmtu > STANCE_MAX_MTU || m->npath < 0
        || m->npath > STANCE_MAX_PATH || m->nbush < 0 || m->nbush > STANCE_MAX_BUSH) {
        stance_err_set(err, errlen, "a count (ncoord %d, nfunc %d, nknot %d, nmtu %d, npath %d, "
                "nbush %d) is negative or exceeds its capacity", m->ncoord, m->nfunc, m->nknot,
                m->nmtu, m->npath, m->nbush);
        return -1;
    }
    if ((why = stance_model_name_problem(m->name)) != NULL) {
        stance_err_set(err, errlen, "model name \"%s\" %s", m->name, why);
        return -1;
    }
    for (i = 0; i < 3; i++)
        if (!isfinite(m->gravity[i])) {
            stance_err_set(err, errlen, "gravity is not finite");
            return -1;
        }
    return 0;
}

/* names, tree order (parents before children), masses and inertias; body 0 is ground */
static int check_bodies(stance_model *m, char *err, size_t errlen)
{
    const char *why;
    int b, i;

    if (strcmp(m->body_name[0], "ground") != 0) {
        stance_err_set(err, errlen, "body 0 must be named ground, is \"%s\"", m->body_name[0]);
        return -1;
    }
    m->body_parent[0] = -1;
    for (b = 1; b < m->nbody; b++) {
        if ((why = stance_model_name_problem(m->body_name[b])) != NULL
            || strcmp(m->body_name[b], "ground") == 0) {
            stance_err_set(err, errlen, "body %d name \"%s\" %s", b, m->body_name[b],
                    why ? why : "is reserved for body 0");
            return -1;
        }
        if (stance_body_index(m, m->body_name[b]) != b) {
            stance_err_set(err, errlen, "body %s: duplicate name", m->body_name[b]);
            return -1;
        }
        if (m->body_parent[b] < 0 || m->body_parent[b] >= b) {
            stance_err_set(err, errlen, "body %s: parent %d is not a body listed earlier (bodies "
                    "must be listed parents before children)", m->body_name[b],
                    m->body_parent[b]);
            return -1;
        }
        if (!(m->body_mass[b] > 0.0) || !isfinite(m->body_mass[b])) {
            stance_err_set(err, errlen, "body %s: mass must be finite and > 0, is %g",
                    m->body_name[b], m->body_mass[b]);
            return -1;
        }
        for (i = 0; i < 3; i++)
            if (!isfinite(m->body_com[b][i])) {
                stance_err_set(err, errlen, "body %s: mass center is not finite", m->body_name[b]);
                return -1;
            }
        if ((why = stance_inertia_problem(m->body_inertia[b])) != NULL) {
            stance_err_set(err, errlen, "body %s: %s", m->body_name[b], why);
            return -1;
        }
    }
    return 0;
}

/* the name of `what` i is valid and found (the index of the first object of that name)
 * only at i */
static int check_name(const char *what, int i, const char *name, int found, char *err,
                      size_t errlen)
{
    const char *why = stance_model_name_problem(name);
    if (why) {
        stance_err_set(err, errlen, "%s %d name \"%s\" %s", what, i, name, why);
        return -1;
    }
    if (found != i) {
        stance_err_set(err, errlen, "%s %s: duplicate name", what, name);
        return -1;
    }
    return 0;
}

/* before the joints, whose axes refer to them; fits the splines */
static int check_functions(stance_model *m, char *err, size_t errlen)
{
    int f;

    for (f = 0; f < m->nfunc; f++) {
        const char *fn = m->func_name[f][0] ? m->func_name[f] : "(anonymous)";
        if (m->func_name[f][0]
            && check_name("function", f, fn, stance_func_index(m, fn), err, errlen))
            return -1;
        switch (m->func_type[f]) {
        case STANCE_FN_CONSTANT:
        case STANCE_FN_LINEAR:
            if (!isfinite(m->func_a[f]) || !isfinite(m->func_b[f])) {
                stance_err_set(err, errlen, "function %d %s: value is not finite", f, fn);
                return -1;
            }
            break;
        case STANCE_FN_MULTIPLIER:
            if (!isfinite(m->func_a[f])) {
                stance_err_set(err, errlen, "function %d %s: scale is not finite", f, fn);
                return -1;
            }
            if (m->func_base[f] < 0 || m->func_base[f] >= f) {
                stance_err_set(err, errlen, "function %d %s: multiplier base %d is not a function "
                        "defined earlier", f, fn, m->func_base[f]);
                return -1;
            }
            break;
        case STANCE_FN_SIMM_SPLINE:
        case STANCE_FN_NATURAL_SPLINE:
        case STANCE_FN_PIECEWISE_LINEAR:
        case STANCE_FN_PIECEWISE_CONSTANT:
        case STANCE_FN_GCV_SPLINE:
            if (m->func_knotadr[f] < 0 || m->func_nknot[f] < 1
                || m->func_knotadr[f] > m->nknot - m->func_nknot[f]) {
                stance_err_set(err, errlen, "function %d %s: knots [%d, +%d) are not inside the "
                        "%d knots", f, fn, m->func_knotadr[f], m->func_nknot[f], m->nknot);
                return -1;
            }
            if (stance_fn_fit(m, f, err, errlen) != 0) return -1;
            break;
        case STANCE_FN_POLYNOMIAL:
            if (stance_fn_fit(m, f, err, errlen) != 0) return -1;
            break;
        default:
            stance_err_set(err, errlen, "function %d %s: unknown type %d", f, fn, m->func_type[f]);
            return -1;
        }
    }
    return 0;
}

/* coordinates come grouped joint by joint in body order */
static int check_coordinates(const stance_model *m, char *err, size_t errlen)
{
    int c;

    for (c = 0; c < m->ncoord; c++) {
        const char *cn = m->coord_name[c];
        if (check_name("coordinate", c, cn, stance_coord_index(m, cn), err, errlen)) return -1;
        if (m->coord_joint[c] < 1 || m->coord_joint[c] >= m->nbody) {
            stance_err_set(err, errlen, "coordinate %s: joint %d does not exist", cn,
                    m->coord_joint[c]);
            return -1;
        }
        if (c > 0 && m->coord_joint[c] < m->coord_joint[c - 1]) {
            stance_err_set(err, errlen, "coordinate %s: coordinates must be grouped joint by joint "
                    "in body order (joint %s after joint %s)", cn,
                    m->jnt_name[m->coord_joint[c]], m->jnt_name[m->coord_joint[c - 1]]);
            return -1;
        }
        if (m->coord_type[c] != STANCE_COORD_ROTATIONAL
            && m->coord_type[c] != STANCE_COORD_TRANSLATIONAL) {
            stance_err_set(err, errlen, "coordinate %s: unknown type %d", cn, m->coord_type[c]);
            return -1;
        }
        if (m->coord_locked[c] != 0 && m->coord_locked[c] != 1) {
            stance_err_set(err, errlen, "coordinate %s: locked must be 0 or 1", cn);
            return -1;
        }
        if (m->coord_coupled[c]) {
            int ic = m->coord_couple_coord[c], f = m->coord_couple_func[c];
            if (m->coord_coupled[c] != 1 || m->coord_locked[c]) {
                stance_err_set(err, errlen, "coordinate %s: coupled must be 0 or 1, and a coupled "
                        "coordinate is not locked", cn);
                return -1;
            }
            if (ic < 0 || ic >= m->ncoord || ic == c || m->coord_coupled[ic]) {
                stance_err_set(err, errlen, "coordinate %s: coupled to coordinate %d, which is not "
                        "a free or locked coordinate", cn, ic);
                return -1;
            }
            if (f < 0 || f >= m->nfunc) {
                stance_err_set(err, errlen, "coordinate %s: coupling function %d does not exist",
                        cn, f);
                return -1;
            }
        }
        if (!isfinite(m->coord_default[c]) || !isfinite(m->coord_default_speed[c])
            || !isfinite(m->coord_range[c][0]) || !isfinite(m->coord_range[c][1])
            || !isfinite(m->coord_lock_value[c])) {
            stance_err_set(err, errlen, "coordinate %s: a value is not finite", cn);
            return -1;
        }
        if (!(m->coord_range[c][0] <= m->coord_range[c][1])) {
            stance_err_set(err, errlen, "coordinate %s: range MIN %.17g > MAX %.17g", cn,
                    m->coord_range[c][0], m->coord_range[c][1]);
            return -1;
        }
    }
    return 0;
}

/* frames (their rotation matrices are computed here) and the six axes, normalised */
static int check_joints(stance_model *m, char *err, size_t errlen)
{
    const char *why;
    int b, c, i, k;

    for (i = 0; i < 9; i++) m->jnt_parent_rot[0][i] = m->jnt_child_rot[0][i] = (i % 4 == 0);
    m->jnt_dofadr[0] = 0;
    m->jnt_ndof[0] = 0;
    for (b = 1; b < m->nbody; b++) {
        const char *jn = m->jnt_name[b];
        int ncj = 0;
        if ((why = stance_model_name_problem(jn)) != NULL) {
            stance_err_set(err, errlen, "joint %d name \"%s\" %s", b, jn, why);
            return -1;
        }
        if (stance_joint_index(m, b, jn) >= 0) {
            stance_err_set(err, errlen, "joint %s: duplicate name", jn);
            return -1;
        }
        for (i = 0; i < 3; i++)
            if (!isfinite(m->jnt_parent_pos[b][i]) || !isfinite(m->jnt_parent_ori[b][i])
                || !isfinite(m->jnt_child_pos[b][i]) || !isfinite(m->jnt_child_ori[b][i])) {
                stance_err_set(err, errlen, "joint %s: a frame value is not finite", jn);
                return -1;
            }
        stance_rot_xyz(m->jnt_parent_ori[b], m->jnt_parent_rot[b]);
        stance_rot_xyz(m->jnt_child_ori[b], m->jnt_child_rot[b]);
        for (c = 0; c < m->ncoord; c++)
            if (m->coord_joint[c] == b) ncj++;
        if (ncj > 6) {
            stance_err_set(err, errlen, "joint %s: %d coordinates, at most 6", jn, ncj);
            return -1;
        }
        for (k = 0; k < 6; k++) {
            double *a = m->jnt_axis[b][k];
            double n2 = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
            int ac = m->jnt_axis_coord[b][k], af = m->jnt_axis_func[b][k];
            if (!isfinite(n2) || !(n2 > 0.0)) {
                stance_err_set(err, errlen, "joint %s: axis %s must be finite and not zero", jn,
                        stance_axis_name[k]);
                return -1;
            }
            /* normalise; leave (almost) unit axes alone so that it is idempotent */
            if (fabs(n2 - 1.0) > 8.0 * DBL_EPSILON) {
                double n = sqrt(n2);
                a[0] /= n; a[1] /= n; a[2] /= n;
            }
            if (ac < -1 || ac >= m->ncoord || (ac >= 0 && m->coord_joint[ac] != b)) {
                stance_err_set(err, errlen, "joint %s: axis %s: coordinate %d is not a coordinate "
                        "of this joint", jn, stance_axis_name[k], ac);
                return -1;
            }
            if (af < -1 || af >= m->nfunc) {
                stance_err_set(err, errlen, "joint %s: axis %s: function %d does not exist", jn,
                        stance_axis_name[k], af);
                return -1;
            }
            if (ac < 0 && af >= 0 && !stance_fn_is_constant(m, af)) {
                stance_err_set(err, errlen, "joint %s: axis %s has no coordinate, so its function "
                        "must be constant", jn, stance_axis_name[k]);
                return -1;
            }
        }
    }
    return 0;
}

/* degrees of freedom: the free coordinates, in coordinate order */
static void assign_dofs(stance_model *m)
{
    int b, c, q = 0;

    m->ncoupled = 0;
    for (b = 1; b < m->nbody; b++) {
        m->jnt_dofadr[b] = q;
        m->jnt_ndof[b] = 0;
        m->jnt_ncoupled[b] = 0;
        for (c = 0; c < m->ncoord; c++) {
            if (m->coord_joint[c] != b) continue;
            if (m->coord_coupled[c]) {
                m->coord_dof[c] = -1;
                m->jnt_ncoupled[b]++;
                m->ncoupled++;
            } else if (m->coord_locked[c]) {
                m->coord_dof[c] = -1;
            } else {
                m->coord_dof[c] = q;
                m->dof_coord[q] = c;
                q++;
                m->jnt_ndof[b]++;
            }
        }
    }
    m->nq = q;
}

/* point p of muscle i: an existing body, a finite location and, by its type, an existing
 * coordinate and range (conditional) or coordinates and functions (moving) */
static int check_path_point(const stance_model *m, int i, int p, char *err, size_t errlen)
{
    const char *mn = m->mtu_name[i];
    int k, t = m->path_type[p];

    if (m->path_body[p] < 0 || m->path_body[p] >= m->nbody) {
        stance_err_set(err, errlen, "muscle %s: path point %d: body %d does not exist", mn,
                p - m->mtu_pathadr[i] + 1, m->path_body[p]);
        return -1;
    }
    for (k = 0; k < 3; k++)
        if (!isfinite(m->path_pos[p][k])) {
            stance_err_set(err, errlen, "muscle %s: path point %d: location is not finite",
                    mn, p - m->mtu_pathadr[i] + 1);
            return -1;
        }
    if (t == STANCE_PATH_CONDITIONAL) {
        if (m->path_coord[p] < 0 || m->path_coord[p] >= m->ncoord
            || !isfinite(m->path_range[p][0]) || !isfinite(m->path_range[p][1])
            || !(m->path_range[p][0] <= m->path_range[p][1])) {
            stance_err_set(err, errlen, "muscle %s: conditional path point %d: needs an "
                    "existing coordinate and a finite range MIN <= MAX", mn,
                    p - m->mtu_pathadr[i] + 1);
            return -1;
        }
    } else if (t == STANCE_PATH_MOVING) {
        for (k = 0; k < 3; k++)
            if (m->path_mcoord[p][k] < 0 || m->path_mcoord[p][k] >= m->ncoord
                || m->path_mfunc[p][k] < 0 || m->path_mfunc[p][k] >= m->nfunc) {
                stance_err_set(err, errlen, "muscle %s: moving path point %d: needs an "
                        "existing coordinate and function for x, y and z", mn,
                        p - m->mtu_pathadr[i] + 1);
                return -1;
            }
    } else if (t != STANCE_PATH_FIXED) {
        stance_err_set(err, errlen, "muscle %s: path point %d: unknown type %d", mn,
                p - m->mtu_pathadr[i] + 1, t);
        return -1;
    }
    return 0;
}

/* muscles and their paths: each muscle's path points follow the previous muscle's, and
 * together they use all the path points */
static int check_muscles(const stance_model *m, char *err, size_t errlen)
{
    const char *why;
    int i, k;

    for (i = 0; i < m->nmtu; i++) {
        const char *mn = m->mtu_name[i];
        double core[5];
        int p, expect = i == 0 ? 0 : m->mtu_pathadr[i - 1] + m->mtu_npath[i - 1];
        if (check_name("muscle", i, mn, stance_mtu_index(m, mn), err, errlen)) return -1;
        if (m->mtu_type[i] != STANCE_MTU_MILLARD2012 && m->mtu_type[i] != STANCE_MTU_THELEN2003) {
            stance_err_set(err, errlen, "muscle %s: unknown type %d", mn, m->mtu_type[i]);
            return -1;
        }
        if (m->mtu_tendon[i] != STANCE_TENDON_COMPLIANT && m->mtu_tendon[i] != STANCE_TENDON_RIGID) {
            stance_err_set(err, errlen, "muscle %s: unknown tendon kind %d", mn, m->mtu_tendon[i]);
            return -1;
        }
        core[0] = m->mtu_fmax[i]; core[1] = m->mtu_lopt[i]; core[2] = m->mtu_lts[i];
        core[3] = m->mtu_penn[i]; core[4] = m->mtu_vmax[i];
        for (k = 0; k < 5; k++)
            if ((why = stance_mtu_core_problem(k, core[k])) != NULL) {
                stance_err_set(err, errlen, "muscle %s: %s %s, is %g", mn, stance_mtu_core_name[k], why, core[k]);
                return -1;
            }
        for (k = 0; k < STANCE_MP_COUNT; k++)
            if (isinf(m->mtu_param[i][k])) {
                stance_err_set(err, errlen, "muscle %s: param %s is infinite", mn,
                        stance_mtu_param_name[k]);
                return -1;
            }
        if (m->mtu_pathadr[i] != expect || m->mtu_npath[i] < 2
            || m->mtu_npath[i] > m->npath - m->mtu_pathadr[i]) {
            stance_err_set(err, errlen, "muscle %s: path points [%d, +%d) must follow the previous "
                    "muscle's (at %d), be at least 2 and lie inside the %d path points", mn,
                    m->mtu_pathadr[i], m->mtu_npath[i], expect, m->npath);
            return -1;
        }
        for (p = m->mtu_pathadr[i]; p < m->mtu_pathadr[i] + m->mtu_npath[i]; p++)
            if (check_path_point(m, i, p, err, errlen)) return -1;
    }
    if (m->nmtu > 0) {
        int end = m->mtu_pathadr[m->nmtu - 1] + m->mtu_npath[m->nmtu - 1];
        if (end != m->npath) {
            stance_err_set(err, errlen, "path points: the muscles use %d of the %d", end, m->npath);
            return -1;
        }
    } else if (m->npath != 0) {
        stance_err_set(err, errlen, "path points: %d but no muscles", m->npath);
        return -1;
    }
    return 0;
}

/* wrap surfaces: an existing body, a finite frame (its rotation computed here), a
 * positive radius and (cylinder) length, a quadrant */
static int check_wraps(stance_model *m, char *err, size_t errlen)
{
    int w, i;
    for (w = 0; w < m->nwrap; w++) {
        const char *wn = m->wrap_name[w];
        int t = m->wrap_type[w];
        if (check_name("wrap surface", w, wn, stance_wrap_index(m, wn), err, errlen)) return -1;
        if (t != STANCE_WRAP_CYLINDER && t != STANCE_WRAP_SPHERE && t != STANCE_WRAP_ELLIPSOID) {
            stance_err_set(err, errlen, "wrap surface %s: unknown type %d", wn, t);
            return -1;
        }
        if (m->wrap_body[w] < 0 || m->wrap_body[w] >= m->nbody) {
            stance_err_set(err, errlen, "wrap surface %s: body %d does not exist", wn, m->wrap_body[w]);
            return -1;
        }
        for (i = 0; i < 3; i++)
            if (!isfinite(m->wrap_pos[w][i]) || !isfinite(m->wrap_ori[w][i])) {
                stance_err_set(err, errlen, "wrap surface %s: its frame is not finite", wn);
                return -1;
            }
        if (t == STANCE_WRAP_ELLIPSOID) {
            if (m->wrap_radius[w] != 0.0 || m->wrap_length[w] != 0.0 || !(m->wrap_dim[w][0] > 0.0)
                || !(m->wrap_dim[w][1] > 0.0) || !(m->wrap_dim[w][2] > 0.0) || !isfinite(m->wrap_dim[w][0])
                || !isfinite(m->wrap_dim[w][1]) || !isfinite(m->wrap_dim[w][2])) {
                stance_err_set(err, errlen, "wrap surface %s: an ellipsoid's semi-axes must be finite and "
                        "> 0, its radius and length 0", wn);
                return -1;
            }
        } else if (!(m->wrap_radius[w] > 0.0) || !isfinite(m->wrap_radius[w])
            || (t == STANCE_WRAP_CYLINDER && !(m->wrap_length[w] > 0.0 && isfinite(m->wrap_length[w])))
            || (t == STANCE_WRAP_SPHERE && m->wrap_length[w] != 0.0)
            || m->wrap_dim[w][0] != 0.0 || m->wrap_dim[w][1] != 0.0 || m->wrap_dim[w][2] != 0.0) {
            stance_err_set(err, errlen, "wrap surface %s: the radius (and a cylinder's length) must be "
                    "finite and > 0, a sphere's length 0, the semi-axes of either 0", wn);
            return -1;
        }
        if (m->wrap_axis[w] < 0 || m->wrap_axis[w] > (t == STANCE_WRAP_CYLINDER ? 1 : 2)
            || m->wrap_sign[w] < -1 || m->wrap_sign[w] > 1) {
            stance_err_set(err, errlen, "wrap surface %s: quadrant axis %d sign %d (a cylinder's "
                    "quadrant is across its axis: x or y)", wn, m->wrap_axis[w], m->wrap_sign[w]);
            return -1;
        }
        stance_rot_xyz(m->wrap_ori[w], m->wrap_rot[w]);
    }
    return 0;
}

/* path wraps: each muscle's follow the previous muscle's, name existing surfaces once,
 * and their ranges lie inside the muscle's points */
static int check_path_wraps(const stance_model *m, char *err, size_t errlen)
{
    int i, e, k, top = 0;
    for (i = 0; i < m->nmtu; i++) {
        const char *mn = m->mtu_name[i];
        if (m->mtu_wrapadr[i] != top || m->mtu_nwrap[i] < 0 || m->mtu_nwrap[i] > m->npwrap - top) {
            stance_err_set(err, errlen, "muscle %s: path wraps [%d, +%d) must follow the previous "
                    "muscle's (at %d) inside the %d path wraps", mn, m->mtu_wrapadr[i],
                    m->mtu_nwrap[i], top, m->npwrap);
            return -1;
        }
        for (e = top; e < top + m->mtu_nwrap[i]; e++) {
            const int *r = m->pwrap_range[e];
            if (m->pwrap_wrap[e] < 0 || m->pwrap_wrap[e] >= m->nwrap) {
                stance_err_set(err, errlen, "muscle %s: path wrap %d: wrap surface %d does not exist",
                        mn, e - top + 1, m->pwrap_wrap[e]);
                return -1;
            }
            if (m->pwrap_method[e] < STANCE_WRAP_HYBRID || m->pwrap_method[e] > STANCE_WRAP_AXIAL) {
                stance_err_set(err, errlen, "muscle %s: path wrap %d: unknown method %d", mn, e - top + 1,
                        m->pwrap_method[e]);
                return -1;
            }
            for (k = top; k < e; k++)
                if (m->pwrap_wrap[k] == m->pwrap_wrap[e]) {
                    stance_err_set(err, errlen, "muscle %s: wrap surface %s listed twice", mn,
                            m->wrap_name[m->pwrap_wrap[e]]);
                    return -1;
                }
            for (k = 0; k < 2; k++)
                if (r[k] != -1 && (r[k] < 1 || r[k] > m->mtu_npath[i])) {
                    stance_err_set(err, errlen, "muscle %s: path wrap over %s: range %d %d must be -1 "
                            "or path points of the muscle (1..%d)", mn,
                            m->wrap_name[m->pwrap_wrap[e]], r[0], r[1], m->mtu_npath[i]);
                    return -1;
                }
            if (r[0] > 0 && r[1] > 0 && !(r[0] < r[1])) {
                stance_err_set(err, errlen, "muscle %s: path wrap over %s: range %d %d is empty", mn,
                        m->wrap_name[m->pwrap_wrap[e]], r[0], r[1]);
                return -1;
            }
        }
        if (m->mtu_nwrap[i] > 0 && m->mtu_npath[i] + 2 * m->mtu_nwrap[i] > STANCE_MAX_MTU_POINTS) {
            stance_err_set(err, errlen, "muscle %s: %d path points and %d path wraps (2 tangent points "
                    "each) exceed the %d points of one path (STANCE_MAX_MTU_POINTS)", mn,
                    m->mtu_npath[i], m->mtu_nwrap[i], STANCE_MAX_MTU_POINTS);
            return -1;
        }
        top += m->mtu_nwrap[i];
    }
    if (top != m->npwrap) {
        stance_err_set(err, errlen, "path wraps: the muscles use %d of the %d", top, m->npwrap);
        return -1;
    }
    /* each wrap that acts adds two points to the path: all of them must fit the path
     * points' capacity */
    if (m->npath + 2 * m->npwrap > STANCE_MAX_PATH) {
        stance_err_set(err, errlen, "path wraps: %d path points and %d path wraps (2 tangent points "
                "each) exceed the capacity STANCE_MAX_PATH = %d", m->npath, m->npwrap, STANCE_MAX_PATH);
        return -1;
    }
    return 0;
}

/* derived quantities the dynamics reads on every call */
static void derive_inertias(stance_model *m)
{
    int b;

    for (b = 0; b < m->nbody; b++) {
        const double *J = m->body_inertia[b];
        double Ic[9] = { J[0], J[3], J[4], J[3], J[1], J[5], J[4], J[5], J[2] };
        stm_sp_inertia(m->body_mass[b], m->body_com[b], Ic, m->body_spI[b]);
        m->jnt_child_trivial[b] = b > 0 && m->jnt_child_pos[b][0] == 0.0 && m->jnt_child_pos[b][1] == 0.0
            && m->jnt_child_pos[b][2] == 0.0 && m->jnt_child_ori[b][0] == 0.0
            && m->jnt_child_ori[b][1] == 0.0 && m->jnt_child_ori[b][2] == 0.0;
        m->jnt_parent_trivial[b] = b > 0 && m->jnt_parent_ori[b][0] == 0.0
            && m->jnt_parent_ori[b][1] == 0.0 && m->jnt_parent_ori[b][2] == 0.0;
    }
}

/* welded leaves (no children, no free coordinate: gait2392's toes with mtp locked)
 * are rigidly fixed to their parents, so ABA treats parent and leaf as one rigid
 * body: the leaf's inertia, carried to the parent's frame through the joint at its
 * held values, is added to the parent's once here */
static void fold_welded_leaves(stance_model *m)
{
    int b, c;

    for (b = 0; b < m->nbody; b++) {
        memcpy(m->body_spI_comp[b], m->body_spI[b], sizeof m->body_spI_comp[b]);
        m->body_welded_leaf[b] = b > 0 && m->jnt_ndof[b] == 0 && m->jnt_ncoupled[b] == 0;
    }
    for (b = 1; b < m->nbody; b++)
        if (m->body_parent[b] > 0) m->body_welded_leaf[m->body_parent[b]] = 0;
    for (b = 1; b < m->nbody; b++)
        if (m->body_welded_leaf[b] && m->body_parent[b] > 0) {
            double cq[STANCE_MAX_COORD], cqd[STANCE_MAX_COORD], R[9], p[3], E[9];
            int r2, c2;
            for (c = 0; c < m->ncoord; c++) {
                cq[c] = m->coord_locked[c] ? m->coord_lock_value[c] : m->coord_default[c];
                cqd[c] = 0.0;
            }
            stance_joint_eval(m, b, cq, cqd, R, p, NULL, NULL);
            for (r2 = 0; r2 < 3; r2++)
                for (c2 = 0; c2 < 3; c2++) E[3 * r2 + c2] = R[3 * c2 + r2];
            stm_sp_inertia_to_parent(E, p, m->body_spI[b], m->body_spI_comp[m->body_parent[b]]);
        } else {
            m->body_welded_leaf[b] = 0;
        }
}

int stance_model_finalize(stance_model *m, char *err, size_t errlen)
{
    if (check_header(m, err, errlen) || check_bodies(m, err, errlen)
        || check_functions(m, err, errlen) || check_coordinates(m, err, errlen)
        || check_joints(m, err, errlen))
        return -1;
    assign_dofs(m);
    if (check_wraps(m, err, errlen) || check_muscles(m, err, errlen)
        || check_path_wraps(m, err, errlen))
        return -1;
    derive_inertias(m);
    fold_welded_leaves(m);
    if (check_limits(m, err, errlen)) return -1;
    return stance_bush_finalize(m, err, errlen);
}
