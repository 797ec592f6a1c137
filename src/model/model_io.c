/* stance — the model folder: reader, writer, derived fields and checks
 * (include/stance/model/model.h; file format in params/README.md).
 *
 * Load = parse model.txt, bodies.txt, functions.txt (optional), joints.txt,
 * muscles.txt (optional) into a heap model, then stance_model_finalize. Every parse
 * error names "PATH:LINE: what was expected". Write = one temporary file per model
 * file (fsync'ed), then renamed over the final names.
 *
 * Conventions the writer and the reader agree on (so that write -> load -> write is
 * byte-identical):
 *  - an axis with no coordinate (`-`) and `constant 0` is stored as func -1; any other
 *    inline `constant V` / `linear A B` becomes an anonymous function (func_name ""),
 *    appended after the named functions of functions.txt in the order of joints.txt;
 *  - a locked coordinate is always written with its VALUE;
 *  - non-spline functions have func_knotadr = func_nknot = 0, non-multipliers
 *    func_base = -1; unused path fields are -1 (coordinates, functions) or 0. */
#include "stance/base/error.h"
#include "stance/model/limit.h"
#include "stance/model/model.h"
#include "stance/math/spatial.h"
#include "stance/model/function.h"
#include "stance/io/textline.h"
#include "model/joint.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <fcntl.h>
#include <unistd.h>

const char *const stance_mtu_param_name[STANCE_MP_COUNT] = {
    "fiber_damping",
    "default_activation",
    "minimum_activation",
    "activation_time_constant",
    "deactivation_time_constant",
    "min_norm_active_fiber_length",
    "transition_norm_fiber_length",
    "max_norm_active_fiber_length",
    "shallow_ascending_slope",
    "minimum_value",
    "concentric_slope_at_vmax",
    "concentric_slope_near_vmax",
    "isometric_slope",
    "eccentric_slope_at_vmax",
    "eccentric_slope_near_vmax",
    "max_eccentric_velocity_force_multiplier",
    "concentric_curviness",
    "eccentric_curviness",
    "fpe_strain_at_zero_force",
    "fpe_strain_at_one_norm_force",
    "fpe_stiffness_at_low_force",
    "fpe_stiffness_at_one_norm_force",
    "fpe_curviness",
    "tendon_strain_at_one_norm_force",
    "tendon_stiffness_at_one_norm_force",
    "tendon_norm_force_at_toe_end",
    "tendon_curviness",
    "FmaxTendonStrain",
    "FmaxMuscleStrain",
    "KshapeActive",
    "KshapePassive",
    "Af",
    "Flen",
    "thelen_activation_time_constant",
    "thelen_deactivation_time_constant"
};

static const char *const axis_name[6] = {
    "rotation1", "rotation2", "rotation3", "translation1", "translation2", "translation3"
};

/* the five core muscle lines, in file order */
static const char *const core_name[5] = {
    "max_isometric_force", "optimal_fiber_length", "tendon_slack_length",
    "pennation_angle_at_optimal", "max_contraction_velocity"
};

#define PATHBUF 4096
#define MAXTOK  16

/* ------------------------------------------------------------------ small helpers */

/* DIR/NAME into buf; -1 if it does not fit */
static int join_path(char *buf, size_t len, const char *dir, const char *pre,
                     const char *name, const char *suf)
{
    size_t n = strlen(dir);
    const char *sep = (n > 0 && dir[n - 1] == '/') ? "" : "/";
    int k = snprintf(buf, len, "%s%s%s%s%s", dir, sep, pre, name, suf);
    return (k < 0 || (size_t)k >= len) ? -1 : 0;
}

/* NULL if s is a valid name, else what is wrong with it */
static const char *name_problem(const char *s)
{
    size_t i, n = strlen(s);
    if (n == 0) return "is empty";
    if (n >= STANCE_NAME_MAX) return "is too long (47 bytes max)";
    if (strcmp(s, "-") == 0) return "is `-`, which is reserved for \"none\"";
    for (i = 0; i < n; i++) {
        char c = s[i];
        int ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9')
                 || c == '_' || c == '.' || c == '-';
        if (!ok) return "has a bad character (names are letters, digits and _ . -)";
    }
    return NULL;
}

/* NULL if the inertia (xx yy zz xy xz yz) is acceptable, else what is wrong */
static const char *inertia_problem(const double I[6])
{
    double xx = I[0], yy = I[1], zz = I[2], xy = I[3], xz = I[4], yz = I[5];
    double m2, det, p1, q, p2, p, e1, e2, e3, tol;
    int i;
    for (i = 0; i < 6; i++)
        if (!isfinite(I[i])) return "inertia is not finite";
    m2 = xx * yy - xy * xy;
    det = xx * (yy * zz - yz * yz) - xy * (xy * zz - yz * xz) + xz * (xy * yz - yy * xz);
    if (!(xx > 0) || !(m2 > 0) || !(det > 0))
        return "inertia is not positive definite";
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
    if (e1 + e2 < e3 - tol || e1 + e3 < e2 - tol || e2 + e3 < e1 - tol)
        return "principal moments of inertia violate the triangle inequality";
    return NULL;
}

/* NULL if core muscle parameter k has an acceptable value v */
static const char *core_problem(int k, double v)
{
    if (!isfinite(v)) return "must be finite";
    if (k == 3) {
        if (!(v >= 0.0 && v < 1.57079632679489661923)) return "must be in [0, pi/2)";
    } else if (!(v > 0.0)) {
        return "must be > 0";
    }
    return NULL;
}

void stance_rot_xyz(const double ang[3], double R[9])
{
    double ca = cos(ang[0]), sa = sin(ang[0]);
    double cb = cos(ang[1]), sb = sin(ang[1]);
    double cc = cos(ang[2]), sc = sin(ang[2]);
    /* Rx(a) Ry(b) Rz(c) */
    R[0] = cb * cc;                 R[1] = -cb * sc;                R[2] = sb;
    R[3] = sa * sb * cc + ca * sc;  R[4] = -sa * sb * sc + ca * cc; R[5] = -sa * cb;
    R[6] = -ca * sb * cc + sa * sc; R[7] = ca * sb * sc + sa * cc;  R[8] = ca * cb;
}

/* ------------------------------------------------------------------ lookups */

int stance_body_index(const stance_model *m, const char *name)
{
    int i;
    for (i = 0; i < m->nbody; i++)
        if (strcmp(m->body_name[i], name) == 0) return i;
    return -1;
}

int stance_coord_index(const stance_model *m, const char *name)
{
    int i;
    for (i = 0; i < m->ncoord; i++)
        if (strcmp(m->coord_name[i], name) == 0) return i;
    return -1;
}

int stance_func_index(const stance_model *m, const char *name)
{
    int i;
    if (name[0] == '\0') return -1;
    for (i = 0; i < m->nfunc; i++)
        if (strcmp(m->func_name[i], name) == 0) return i;
    return -1;
}

int stance_mtu_index(const stance_model *m, const char *name)
{
    int i;
    for (i = 0; i < m->nmtu; i++)
        if (strcmp(m->mtu_name[i], name) == 0) return i;
    return -1;
}

static int joint_index(const stance_model *m, int upto, const char *name)
{
    int j;
    for (j = 1; j < upto; j++)
        if (strcmp(m->jnt_name[j], name) == 0) return j;
    return -1;
}

void stance_model_free(stance_model *m)
{
    free(m);
}

/* ------------------------------------------------------------------ finalize */

/* the coordinate limits refer to free coordinates and make sense (the importer's path;
 * the limits.txt reader checks the same line by line) */
static int check_limits(const stance_model *m, char *err, size_t errlen)
{
    int k;
    for (k = 0; k < m->nlimit; k++) {
        const char *why = name_problem(m->lim_name[k]);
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
        || m->nmtu < 0 || m->nmtu > STANCE_MAX_MTU || m->npath < 0
        || m->npath > STANCE_MAX_PATH) {
        stance_err_set(err, errlen, "a count (ncoord %d, nfunc %d, nknot %d, nmtu %d, npath %d) "
                "is negative or exceeds its capacity", m->ncoord, m->nfunc, m->nknot,
                m->nmtu, m->npath);
        return -1;
    }
    if ((why = name_problem(m->name)) != NULL) {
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
        if ((why = name_problem(m->body_name[b])) != NULL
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
        if ((why = inertia_problem(m->body_inertia[b])) != NULL) {
            stance_err_set(err, errlen, "body %s: %s", m->body_name[b], why);
            return -1;
        }
    }
    return 0;
}

/* before the joints, whose axes refer to them; fits the splines */
static int check_functions(stance_model *m, char *err, size_t errlen)
{
    const char *why;
    int f;

    for (f = 0; f < m->nfunc; f++) {
        const char *fn = m->func_name[f][0] ? m->func_name[f] : "(anonymous)";
        if (m->func_name[f][0]) {
            if ((why = name_problem(m->func_name[f])) != NULL) {
                stance_err_set(err, errlen, "function %d name \"%s\" %s", f, m->func_name[f], why);
                return -1;
            }
            if (stance_func_index(m, m->func_name[f]) != f) {
                stance_err_set(err, errlen, "function %s: duplicate name", fn);
                return -1;
            }
        }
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
            if (m->func_knotadr[f] < 0 || m->func_nknot[f] < 2
                || m->func_knotadr[f] > m->nknot - m->func_nknot[f]) {
                stance_err_set(err, errlen, "function %d %s: knots [%d, +%d) are not inside the "
                        "%d knots (a spline needs at least 2)", f, fn, m->func_knotadr[f],
                        m->func_nknot[f], m->nknot);
                return -1;
            }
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
    const char *why;
    int c;

    for (c = 0; c < m->ncoord; c++) {
        const char *cn = m->coord_name[c];
        if ((why = name_problem(cn)) != NULL) {
            stance_err_set(err, errlen, "coordinate %d name \"%s\" %s", c, cn, why);
            return -1;
        }
        if (stance_coord_index(m, cn) != c) {
            stance_err_set(err, errlen, "coordinate %s: duplicate name", cn);
            return -1;
        }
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
        if ((why = name_problem(jn)) != NULL) {
            stance_err_set(err, errlen, "joint %d name \"%s\" %s", b, jn, why);
            return -1;
        }
        if (joint_index(m, b, jn) >= 0) {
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
                        axis_name[k]);
                return -1;
            }
            /* normalise; leave (almost) unit axes alone so that it is idempotent */
            if (fabs(n2 - 1.0) > 8.0 * DBL_EPSILON) {
                double n = sqrt(n2);
                a[0] /= n; a[1] /= n; a[2] /= n;
            }
            if (ac < -1 || ac >= m->ncoord || (ac >= 0 && m->coord_joint[ac] != b)) {
                stance_err_set(err, errlen, "joint %s: axis %s: coordinate %d is not a coordinate "
                        "of this joint", jn, axis_name[k], ac);
                return -1;
            }
            if (af < -1 || af >= m->nfunc) {
                stance_err_set(err, errlen, "joint %s: axis %s: function %d does not exist", jn,
                        axis_name[k], af);
                return -1;
            }
            if (ac < 0 && af >= 0 && m->func_type[af] != STANCE_FN_CONSTANT) {
                stance_err_set(err, errlen, "joint %s: axis %s has no coordinate, so its function "
                        "must be constant", jn, axis_name[k]);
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

    for (b = 1; b < m->nbody; b++) {
        m->jnt_dofadr[b] = q;
        m->jnt_ndof[b] = 0;
        for (c = 0; c < m->ncoord; c++) {
            if (m->coord_joint[c] != b) continue;
            if (m->coord_locked[c]) {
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
        if ((why = name_problem(mn)) != NULL) {
            stance_err_set(err, errlen, "muscle %d name \"%s\" %s", i, mn, why);
            return -1;
        }
        if (stance_mtu_index(m, mn) != i) {
            stance_err_set(err, errlen, "muscle %s: duplicate name", mn);
            return -1;
        }
        if (m->mtu_type[i] != STANCE_MTU_MILLARD2012 && m->mtu_type[i] != STANCE_MTU_THELEN2003) {
            stance_err_set(err, errlen, "muscle %s: unknown type %d", mn, m->mtu_type[i]);
            return -1;
        }
        core[0] = m->mtu_fmax[i]; core[1] = m->mtu_lopt[i]; core[2] = m->mtu_lts[i];
        core[3] = m->mtu_penn[i]; core[4] = m->mtu_vmax[i];
        for (k = 0; k < 5; k++)
            if ((why = core_problem(k, core[k])) != NULL) {
                stance_err_set(err, errlen, "muscle %s: %s %s, is %g", mn, core_name[k], why, core[k]);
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
        m->body_welded_leaf[b] = b > 0 && m->jnt_ndof[b] == 0;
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
    if (check_muscles(m, err, errlen)) return -1;
    derive_inertias(m);
    fold_welded_leaves(m);
    return check_limits(m, err, errlen);
}

/* ------------------------------------------------------------------ reader */

static int nums(stance_textline_reader *r, int i0, int n, const char *const *what, double *v)
{
    int i;
    for (i = 0; i < n; i++)
        if (stance_textline_num(r, i0 + i, what[i], v + i)) return -1;
    return 0;
}

static int name_tok(stance_textline_reader *r, int i, const char *what, char *out)
{
    const char *why = name_problem(r->tok[i]);
    if (why) return stance_textline_fail(r, "%s: %s \"%s\" %s", r->tok[0], what, r->tok[i], why);
    memcpy(out, r->tok[i], strlen(r->tok[i]) + 1);
    return 0;
}

/* DIR/FILE, joined into path, opened with sixteen tokens a line; an optional file that
 * does not exist sets *absent */
static int rd_open(stance_textline_reader *r, char path[PATHBUF], const char *dir, const char *file,
                   int optional, int *absent, char *err, size_t errlen)
{
    unsigned flags = STANCE_TL_NONFINITE_NOTE | (optional ? STANCE_TL_OPTIONAL : 0u);
    int rc;
    *absent = 0;
    if (join_path(path, PATHBUF, dir, "", file, "")) {
        stance_err_set(err, errlen, "%s: path too long", dir);
        return -1;
    }
    rc = stance_textline_open(r, path, MAXTOK, flags, err, errlen);
    if (rc == 1) *absent = 1;
    return rc < 0 ? -1 : 0;
}

static const char *const xyz3[3] = { "X", "Y", "Z" };

/* ---- model.txt */
static int parse_model_txt(stance_textline_reader *r, stance_model *m)
{
    int k, name_line = 0, grav_line = 0;
    while ((k = stance_textline_next(r)) > 0) {
        const char *kw = r->tok[0];
        if (strcmp(kw, "name") == 0) {
            if (stance_textline_arity(r, 1, "NAME")) return -1;
            if (name_line)
                return stance_textline_fail(r, "name: duplicate (first on line %d)", name_line);
            if (name_tok(r, 1, "NAME", m->name)) return -1;
            name_line = r->line;
        } else if (strcmp(kw, "gravity") == 0) {
            static const char *const g[3] = { "GX", "GY", "GZ" };
            if (stance_textline_arity(r, 3, "GX GY GZ")) return -1;
            if (grav_line)
                return stance_textline_fail(r, "gravity: duplicate (first on line %d)", grav_line);
            if (nums(r, 1, 3, g, m->gravity)) return -1;
            grav_line = r->line;
        } else {
            return stance_textline_fail(r, "unknown keyword \"%s\" (expected name or gravity)", kw);
        }
    }
    if (k < 0) return -1;
    if (!name_line) return stance_textline_fail(r, "end of file: missing the `name NAME` line");
    if (!grav_line) return stance_textline_fail(r, "end of file: missing the `gravity GX GY GZ` line");
    return 0;
}

/* ---- bodies.txt */
static int parse_bodies(stance_textline_reader *r, stance_model *m)
{
    static const char *const bw[10] = { "MASS", "COMX", "COMY", "COMZ", "IXX", "IYY", "IZZ",
                                        "IXY", "IXZ", "IYZ" };
    int k;
    while ((k = stance_textline_next(r)) > 0) {
        double v[10];
        const char *why;
        int b = m->nbody;
        if (strcmp(r->tok[0], "body") != 0)
            return stance_textline_fail(r, "unknown keyword \"%s\" (expected body)", r->tok[0]);
        if (stance_textline_arity(r, 11, "NAME MASS COMX COMY COMZ IXX IYY IZZ IXY IXZ IYZ")) return -1;
        if (b >= STANCE_MAX_BODY)
            return stance_textline_fail(r, "body: too many bodies (capacity STANCE_MAX_BODY = %d, ground "
                                  "included)", STANCE_MAX_BODY);
        if (name_tok(r, 1, "NAME", m->body_name[b])) return -1;
        if (strcmp(m->body_name[b], "ground") == 0)
            return stance_textline_fail(r, "body: ground is implicit (body 0) and must not be listed");
        if (stance_body_index(m, m->body_name[b]) >= 0)
            return stance_textline_fail(r, "body: duplicate name \"%s\"", m->body_name[b]);
        if (nums(r, 2, 10, bw, v)) return -1;
        if (!(v[0] > 0.0)) return stance_textline_fail(r, "body: MASS must be > 0, got %s", r->tok[2]);
        m->body_mass[b] = v[0];
        memcpy(m->body_com[b], v + 1, sizeof m->body_com[b]);
        memcpy(m->body_inertia[b], v + 4, sizeof m->body_inertia[b]);
        if ((why = inertia_problem(m->body_inertia[b])) != NULL)
            return stance_textline_fail(r, "body: %s (IXX IYY IZZ IXY IXZ IYZ)", why);
        m->body_parent[b] = -2;   /* set by joints.txt */
        m->nbody++;
    }
    if (k < 0) return -1;
    if (m->nbody < 2) return stance_textline_fail(r, "end of file: expected at least one `body` line");
    return 0;
}

/* ---- functions.txt */
static int close_spline(stance_textline_reader *r, stance_model *m, int f, int line)
{
    if (f >= 0 && m->func_nknot[f] < 2)
        return stance_textline_fail_at(r, line, "function %s: a spline needs at least 2 knots, has %d",
                                 m->func_name[f], m->func_nknot[f]);
    return 0;
}

static int parse_functions(stance_textline_reader *r, stance_model *m)
{
    int k, open = -1, open_line = 0;
    while ((k = stance_textline_next(r)) > 0) {
        const char *kw = r->tok[0];
        if (strcmp(kw, "function") == 0) {
            int f = m->nfunc, nf = r->ntok - 1;
            const char *t;
            if (nf < 2 || nf > 4)
                return stance_textline_fail(r, "function: expected 2 to 4 fields (function NAME TYPE "
                                      "[VALUES...]), got %d", nf);
            if (close_spline(r, m, open, open_line)) return -1;
            open = -1;
            if (f >= STANCE_MAX_FUNC)
                return stance_textline_fail(r, "function: too many functions (capacity "
                                      "STANCE_MAX_FUNC = %d)", STANCE_MAX_FUNC);
            if (name_tok(r, 1, "NAME", m->func_name[f])) return -1;
            if (stance_func_index(m, m->func_name[f]) >= 0)
                return stance_textline_fail(r, "function: duplicate name \"%s\"", m->func_name[f]);
            t = r->tok[2];
            m->func_a[f] = m->func_b[f] = 0.0;
            m->func_base[f] = -1;
            m->func_knotadr[f] = m->func_nknot[f] = 0;
            if (strcmp(t, "simm_spline") == 0 || strcmp(t, "natural_spline") == 0) {
                if (stance_textline_arity(r, 2, t[0] == 's' ? "NAME simm_spline" : "NAME natural_spline"))
                    return -1;
                m->func_type[f] = t[0] == 's' ? STANCE_FN_SIMM_SPLINE : STANCE_FN_NATURAL_SPLINE;
                m->func_knotadr[f] = m->nknot;
                open = f;
                open_line = r->line;
            } else if (strcmp(t, "constant") == 0) {
                static const char *const w[1] = { "V" };
                if (stance_textline_arity(r, 3, "NAME constant V") || nums(r, 3, 1, w, &m->func_a[f]))
                    return -1;
                m->func_type[f] = STANCE_FN_CONSTANT;
            } else if (strcmp(t, "linear") == 0) {
                static const char *const w[2] = { "A", "B" };
                double v[2];
                if (stance_textline_arity(r, 4, "NAME linear A B") || nums(r, 3, 2, w, v)) return -1;
                m->func_type[f] = STANCE_FN_LINEAR;
                m->func_a[f] = v[0];
                m->func_b[f] = v[1];
            } else if (strcmp(t, "multiplier") == 0) {
                static const char *const w[1] = { "SCALE" };
                int base;
                if (stance_textline_arity(r, 4, "NAME multiplier SCALE BASE")
                    || nums(r, 3, 1, w, &m->func_a[f]))
                    return -1;
                base = stance_func_index(m, r->tok[4]);
                if (base < 0)
                    return stance_textline_fail(r, "function: unknown function \"%s\" (BASE must be "
                                          "defined earlier)", r->tok[4]);
                m->func_type[f] = STANCE_FN_MULTIPLIER;
                m->func_base[f] = base;
            } else {
                return stance_textline_fail(r, "function: unknown TYPE \"%s\" (expected simm_spline, "
                                      "natural_spline, constant, linear or multiplier)", t);
            }
            m->nfunc++;
        } else if (strcmp(kw, "knot") == 0) {
            static const char *const w[2] = { "X", "Y" };
            double v[2];
            int n;
            if (open < 0)
                return stance_textline_fail(r, "knot: no spline open (knots follow a `function NAME "
                                      "simm_spline|natural_spline` line)");
            if (stance_textline_arity(r, 2, "X Y") || nums(r, 1, 2, w, v)) return -1;
            if (m->nknot >= STANCE_MAX_KNOT)
                return stance_textline_fail(r, "knot: too many knots (capacity STANCE_MAX_KNOT = %d)",
                                      STANCE_MAX_KNOT);
            n = m->func_nknot[open];
            if (n > 0 && !(v[0] > m->knot_x[m->nknot - 1]))
                return stance_textline_fail(r, "knot: X must be strictly increasing (%s after %.17g)",
                                      r->tok[1], m->knot_x[m->nknot - 1]);
            m->knot_x[m->nknot] = v[0];
            m->knot_y[m->nknot] = v[1];
            m->nknot++;
            m->func_nknot[open]++;
        } else {
            return stance_textline_fail(r, "unknown keyword \"%s\" (expected function or knot)", kw);
        }
    }
    if (k < 0) return -1;
    return close_spline(r, m, open, open_line);
}

/* ---- joints.txt */
typedef struct {
    int j;                 /* open joint (child body), 0 = none */
    int line;              /* its `joint` line */
    int pf_line, cf_line;  /* parent_frame / child_frame lines, 0 = not seen */
    int axis_line[6];
    int ncoord;            /* coordinates of this joint */
} joint_block;

static int close_joint(stance_textline_reader *r, stance_model *m, joint_block *jb)
{
    int k;
    if (jb->j == 0) return 0;
    if (!jb->pf_line)
        return stance_textline_fail_at(r, jb->line, "joint %s: missing the parent_frame line",
                                 m->jnt_name[jb->j]);
    if (!jb->cf_line)
        return stance_textline_fail_at(r, jb->line, "joint %s: missing the child_frame line",
                                 m->jnt_name[jb->j]);
    for (k = 0; k < 6; k++)
        if (!jb->axis_line[k])
            return stance_textline_fail_at(r, jb->line, "joint %s: missing axis %s (all six axes "
                                     "must appear)", m->jnt_name[jb->j], axis_name[k]);
    jb->j = 0;
    return 0;
}

static int new_anon(stance_textline_reader *r, stance_model *m, int type, double a, double b)
{
    int f = m->nfunc;
    if (f >= STANCE_MAX_FUNC)
        return stance_textline_fail(r, "axis: too many functions (capacity STANCE_MAX_FUNC = %d, inline "
                              "ones included)", STANCE_MAX_FUNC);
    m->func_name[f][0] = '\0';
    m->func_type[f] = type;
    m->func_a[f] = a;
    m->func_b[f] = b;
    m->func_base[f] = -1;
    m->func_knotadr[f] = m->func_nknot[f] = 0;
    m->nfunc++;
    return f;
}

static int parse_axis(stance_textline_reader *r, stance_model *m, joint_block *jb)
{
    static const char *const aw[3] = { "AX", "AY", "AZ" };
    int nf = r->ntok - 1, k, j = jb->j, c = -1, f = -1;
    const char *kind;
    if (nf != 7 && nf != 8)
        return stance_textline_fail(r, "axis: expected 7 or 8 fields (axis NAME AX AY AZ COORD "
                              "FUNCTION...), got %d", nf);
    for (k = 0; k < 6; k++)
        if (strcmp(r->tok[1], axis_name[k]) == 0) break;
    if (k == 6)
        return stance_textline_fail(r, "axis: unknown axis NAME \"%s\" (expected rotation1, rotation2, "
                              "rotation3, translation1, translation2 or translation3)", r->tok[1]);
    if (jb->axis_line[k])
        return stance_textline_fail(r, "axis: duplicate axis %s (first on line %d)", axis_name[k],
                              jb->axis_line[k]);
    if (nums(r, 2, 3, aw, m->jnt_axis[j][k])) return -1;
    if (m->jnt_axis[j][k][0] == 0.0 && m->jnt_axis[j][k][1] == 0.0 && m->jnt_axis[j][k][2] == 0.0)
        return stance_textline_fail(r, "axis: the axis (AX AY AZ) must not be zero");
    if (strcmp(r->tok[5], "-") != 0) {
        c = stance_coord_index(m, r->tok[5]);
        if (c < 0)
            return stance_textline_fail(r, "axis: unknown coordinate \"%s\" (COORD is a coordinate of "
                                  "this joint, listed before the axes, or -)", r->tok[5]);
        if (m->coord_joint[c] != j)
            return stance_textline_fail(r, "axis: coordinate %s belongs to joint %s, not to %s",
                                  r->tok[5], m->jnt_name[m->coord_joint[c]], m->jnt_name[j]);
    }
    kind = r->tok[6];
    if (strcmp(kind, "constant") == 0) {
        static const char *const w[1] = { "V" };
        double v;
        if (nf != 7)
            return stance_textline_fail(r, "axis: expected 7 fields (axis NAME AX AY AZ COORD "
                                  "constant V), got %d", nf);
        if (nums(r, 7, 1, w, &v)) return -1;
        if (c < 0 && v == 0.0) f = -1;
        else if ((f = new_anon(r, m, STANCE_FN_CONSTANT, v, 0.0)) < 0) return -1;
    } else if (strcmp(kind, "linear") == 0) {
        static const char *const w[2] = { "SLOPE", "INTERCEPT" };
        double v[2];
        if (nf != 8)
            return stance_textline_fail(r, "axis: expected 8 fields (axis NAME AX AY AZ COORD linear "
                                  "SLOPE INTERCEPT), got %d", nf);
        if (c < 0)
            return stance_textline_fail(r, "axis: an axis without coordinate (-) must have a "
                                  "constant function");
        if (nums(r, 7, 2, w, v)) return -1;
        if ((f = new_anon(r, m, STANCE_FN_LINEAR, v[0], v[1])) < 0) return -1;
    } else if (strcmp(kind, "function") == 0) {
        if (nf != 7)
            return stance_textline_fail(r, "axis: expected 7 fields (axis NAME AX AY AZ COORD function "
                                  "FNAME), got %d", nf);
        f = stance_func_index(m, r->tok[7]);
        if (f < 0) return stance_textline_fail(r, "axis: unknown function \"%s\" (not in functions.txt)", r->tok[7]);
        if (c < 0 && m->func_type[f] != STANCE_FN_CONSTANT)
            return stance_textline_fail(r, "axis: an axis without coordinate (-) must have a constant "
                                  "function, %s is not", r->tok[7]);
    } else {
        return stance_textline_fail(r, "axis: unknown FUNCTION \"%s\" (expected constant V, linear SLOPE "
                              "INTERCEPT or function FNAME)", kind);
    }
    m->jnt_axis_coord[j][k] = c;
    m->jnt_axis_func[j][k] = f;
    jb->axis_line[k] = r->line;
    return 0;
}

static int parse_coordinate(stance_textline_reader *r, stance_model *m, joint_block *jb)
{
    static const char *const cw[4] = { "DEFAULT", "SPEED", "MIN", "MAX" };
    int nf = r->ntok - 1, c = m->ncoord;
    double v[4];
    if (nf != 7 && nf != 8)
        return stance_textline_fail(r, "coordinate: expected 7 or 8 fields (coordinate NAME TYPE DEFAULT "
                              "SPEED MIN MAX STATE [VALUE]), got %d", nf);
    if (c >= STANCE_MAX_COORD)
        return stance_textline_fail(r, "coordinate: too many coordinates (capacity "
                              "STANCE_MAX_COORD = %d)", STANCE_MAX_COORD);
    if (jb->ncoord >= 6)
        return stance_textline_fail(r, "coordinate: a joint has at most 6 coordinates");
    if (name_tok(r, 1, "NAME", m->coord_name[c])) return -1;
    if (stance_coord_index(m, m->coord_name[c]) >= 0)
        return stance_textline_fail(r, "coordinate: duplicate name \"%s\"", m->coord_name[c]);
    if (strcmp(r->tok[2], "rotational") == 0) m->coord_type[c] = STANCE_COORD_ROTATIONAL;
    else if (strcmp(r->tok[2], "translational") == 0) m->coord_type[c] = STANCE_COORD_TRANSLATIONAL;
    else return stance_textline_fail(r, "coordinate: TYPE must be rotational or "
                               "translational, got \"%s\"", r->tok[2]);
    if (nums(r, 3, 4, cw, v)) return -1;
    if (!(v[2] <= v[3]))
        return stance_textline_fail(r, "coordinate: range MIN %s > MAX %s", r->tok[5], r->tok[6]);
    m->coord_default[c] = v[0];
    m->coord_default_speed[c] = v[1];
    m->coord_range[c][0] = v[2];
    m->coord_range[c][1] = v[3];
    m->coord_lock_value[c] = v[0];
    if (strcmp(r->tok[7], "free") == 0) {
        m->coord_locked[c] = 0;
        if (nf == 8)
            return stance_textline_fail(r, "coordinate: VALUE is only for locked coordinates "
                                  "(STATE is free)");
    } else if (strcmp(r->tok[7], "locked") == 0) {
        static const char *const w[1] = { "VALUE" };
        m->coord_locked[c] = 1;
        if (nf == 8 && nums(r, 8, 1, w, &m->coord_lock_value[c])) return -1;
    } else {
        return stance_textline_fail(r, "coordinate: STATE must be free or locked, got \"%s\"", r->tok[7]);
    }
    m->coord_joint[c] = jb->j;
    m->coord_dof[c] = -1;
    m->ncoord++;
    jb->ncoord++;
    return 0;
}

static int parse_joints(stance_textline_reader *r, stance_model *m)
{
    joint_block jb;
    int k, njoint = 0;
    memset(&jb, 0, sizeof jb);
    while ((k = stance_textline_next(r)) > 0) {
        const char *kw = r->tok[0];
        if (strcmp(kw, "joint") == 0) {
            int child, parent, j, a;
            if (stance_textline_arity(r, 3, "NAME PARENT CHILD")) return -1;
            if (close_joint(r, m, &jb)) return -1;
            j = njoint + 1;
            if (j >= m->nbody)
                return stance_textline_fail(r, "joint: more joints than bodies (one joint per body of "
                                      "bodies.txt)");
            if (name_tok(r, 1, "NAME", m->jnt_name[j])) return -1;
            if (joint_index(m, j, m->jnt_name[j]) >= 0)
                return stance_textline_fail(r, "joint: duplicate name \"%s\"", m->jnt_name[j]);
            child = stance_body_index(m, r->tok[3]);
            if (child < 0) return stance_textline_fail(r, "joint: CHILD: unknown body \"%s\"", r->tok[3]);
            if (child != j)
                return stance_textline_fail(r, "joint: expected the joint of body %s next (one block per "
                                      "body, in the order of bodies.txt), got CHILD %s",
                                      m->body_name[j], r->tok[3]);
            parent = stance_body_index(m, r->tok[2]);
            if (parent < 0)
                return stance_textline_fail(r, "joint: PARENT: unknown body \"%s\"", r->tok[2]);
            if (parent >= child)
                return stance_textline_fail(r, "joint: parent body %s is not defined earlier than %s "
                                      "(bodies are listed parents before children; a cycle?)",
                                      r->tok[2], r->tok[3]);
            m->body_parent[child] = parent;
            for (a = 0; a < 6; a++) {
                m->jnt_axis_coord[j][a] = -1;
                m->jnt_axis_func[j][a] = -1;
            }
            memset(&jb, 0, sizeof jb);
            jb.j = j;
            jb.line = r->line;
            njoint++;
        } else if (strcmp(kw, "parent_frame") == 0 || strcmp(kw, "child_frame") == 0) {
            static const char *const fw[6] = { "X", "Y", "Z", "OX", "OY", "OZ" };
            int isp = kw[0] == 'p', *seen = isp ? &jb.pf_line : &jb.cf_line;
            double v[6];
            if (jb.j == 0)
                return stance_textline_fail(r, "%s: no open joint (expected a `joint` line first)", kw);
            if (stance_textline_arity(r, 6, "X Y Z OX OY OZ")) return -1;
            if (*seen) return stance_textline_fail(r, "%s: duplicate (first on line %d)", kw, *seen);
            if (nums(r, 1, 6, fw, v)) return -1;
            memcpy(isp ? m->jnt_parent_pos[jb.j] : m->jnt_child_pos[jb.j], v, 3 * sizeof(double));
            memcpy(isp ? m->jnt_parent_ori[jb.j] : m->jnt_child_ori[jb.j], v + 3,
                   3 * sizeof(double));
            *seen = r->line;
        } else if (strcmp(kw, "coordinate") == 0) {
            if (jb.j == 0) return stance_textline_fail(r, "coordinate: no open joint (expected a `joint` line first)");
            if (parse_coordinate(r, m, &jb)) return -1;
        } else if (strcmp(kw, "axis") == 0) {
            if (jb.j == 0)
                return stance_textline_fail(r, "axis: no open joint (expected a `joint` line first)");
            if (parse_axis(r, m, &jb)) return -1;
        } else {
            return stance_textline_fail(r, "unknown keyword \"%s\" (expected joint, parent_frame, "
                                  "child_frame, coordinate or axis)", kw);
        }
    }
    if (k < 0) return -1;
    if (close_joint(r, m, &jb)) return -1;
    if (njoint + 1 < m->nbody)
        return stance_textline_fail(r, "end of file: body %s has no joint (expected one joint block per "
                              "body of bodies.txt, in order)", m->body_name[njoint + 1]);
    return 0;
}

/* ---- muscles.txt */
typedef struct {
    int i;              /* open muscle, -1 = none */
    int line;
    int core_line[5];
    int param_line[STANCE_MP_COUNT];
} muscle_block;

static int close_muscle(stance_textline_reader *r, stance_model *m, muscle_block *mb)
{
    int k, i = mb->i;
    if (i < 0) return 0;
    for (k = 0; k < 5; k++)
        if (!mb->core_line[k])
            return stance_textline_fail_at(r, mb->line, "muscle %s: missing the %s line", m->mtu_name[i],
                                     core_name[k]);
    if (m->mtu_npath[i] < 2)
        return stance_textline_fail_at(r, mb->line, "muscle %s: needs at least 2 path points, has %d",
                                 m->mtu_name[i], m->mtu_npath[i]);
    mb->i = -1;
    return 0;
}

static int path_body(stance_textline_reader *r, stance_model *m, int p)
{
    int b = stance_body_index(m, r->tok[1]);
    if (b < 0) return stance_textline_fail(r, "%s: BODY: unknown body \"%s\"", r->tok[0], r->tok[1]);
    m->path_body[p] = b;
    return 0;
}

static int path_coord(stance_textline_reader *r, stance_model *m, int t, const char *what, int *c)
{
    *c = stance_coord_index(m, r->tok[t]);
    if (*c < 0)
        return stance_textline_fail(r, "%s: %s: unknown coordinate \"%s\"", r->tok[0], what, r->tok[t]);
    return 0;
}

static int parse_muscles(stance_textline_reader *r, stance_model *m)
{
    muscle_block mb;
    int k;
    mb.i = -1;
    while ((k = stance_textline_next(r)) > 0) {
        const char *kw = r->tok[0];
        int i = mb.i, ck, p = m->npath;
        for (ck = 0; ck < 5; ck++)
            if (strcmp(kw, core_name[ck]) == 0) break;
        if (strcmp(kw, "muscle") == 0) {
            int a;
            if (stance_textline_arity(r, 2, "NAME TYPE")) return -1;
            if (close_muscle(r, m, &mb)) return -1;
            i = m->nmtu;
            if (i >= STANCE_MAX_MTU)
                return stance_textline_fail(r, "muscle: too many muscles (capacity STANCE_MAX_MTU = %d)",
                                      STANCE_MAX_MTU);
            if (name_tok(r, 1, "NAME", m->mtu_name[i])) return -1;
            if (stance_mtu_index(m, m->mtu_name[i]) >= 0)
                return stance_textline_fail(r, "muscle: duplicate name \"%s\"", m->mtu_name[i]);
            if (strcmp(r->tok[2], "millard2012") == 0) m->mtu_type[i] = STANCE_MTU_MILLARD2012;
            else if (strcmp(r->tok[2], "thelen2003") == 0) m->mtu_type[i] = STANCE_MTU_THELEN2003;
            else return stance_textline_fail(r, "muscle: TYPE must be millard2012 or "
                                       "thelen2003, got \"%s\"", r->tok[2]);
            for (a = 0; a < STANCE_MP_COUNT; a++) m->mtu_param[i][a] = NAN;
            m->mtu_pathadr[i] = m->npath;
            m->mtu_npath[i] = 0;
            memset(&mb, 0, sizeof mb);
            mb.i = i;
            mb.line = r->line;
            m->nmtu++;
            continue;
        }
        if (ck == 5 && strcmp(kw, "param") != 0 && strcmp(kw, "point") != 0
            && strcmp(kw, "conditional_point") != 0 && strcmp(kw, "moving_point") != 0)
            return stance_textline_fail(r, "unknown keyword \"%s\" (expected muscle, "
                                  "max_isometric_force, optimal_fiber_length, tendon_slack_length, "
                                  "pennation_angle_at_optimal, max_contraction_velocity, param, "
                                  "point, conditional_point or moving_point)", kw);
        if (i < 0) return stance_textline_fail(r, "%s: no open muscle (expected a `muscle NAME TYPE` line first)", kw);
        if (ck < 5) {
            static const char *const w[1] = { "VALUE" };
            double v, *dst[5];
            const char *why;
            dst[0] = &m->mtu_fmax[i]; dst[1] = &m->mtu_lopt[i]; dst[2] = &m->mtu_lts[i];
            dst[3] = &m->mtu_penn[i]; dst[4] = &m->mtu_vmax[i];
            if (stance_textline_arity(r, 1, "VALUE")) return -1;
            if (mb.core_line[ck])
                return stance_textline_fail(r, "%s: duplicate (first on line %d)", kw, mb.core_line[ck]);
            if (nums(r, 1, 1, w, &v)) return -1;
            if ((why = core_problem(ck, v)) != NULL)
                return stance_textline_fail(r, "%s: %s, got %s", kw, why, r->tok[1]);
            *dst[ck] = v;
            mb.core_line[ck] = r->line;
        } else if (strcmp(kw, "param") == 0) {
            static const char *const w[1] = { "VALUE" };
            int a;
            if (stance_textline_arity(r, 2, "NAME VALUE")) return -1;
            for (a = 0; a < STANCE_MP_COUNT; a++)
                if (strcmp(r->tok[1], stance_mtu_param_name[a]) == 0) break;
            if (a == STANCE_MP_COUNT)
                return stance_textline_fail(r, "param: unknown param NAME \"%s\" (see the list in "
                                      "params/README.md)", r->tok[1]);
            if (mb.param_line[a])
                return stance_textline_fail(r, "param: duplicate %s (first on line %d)", r->tok[1],
                                      mb.param_line[a]);
            if (nums(r, 2, 1, w, &m->mtu_param[i][a])) return -1;
            mb.param_line[a] = r->line;
        } else {
            int t;
            if (strcmp(kw, "point") == 0) {
                t = STANCE_PATH_FIXED;
                if (stance_textline_arity(r, 4, "BODY X Y Z")) return -1;
            } else if (strcmp(kw, "conditional_point") == 0) {
                t = STANCE_PATH_CONDITIONAL;
                if (stance_textline_arity(r, 7, "BODY X Y Z COORD MIN MAX")) return -1;
            } else {
                t = STANCE_PATH_MOVING;
                if (stance_textline_arity(r, 7, "BODY CX FX CY FY CZ FZ")) return -1;
            }
            if (p >= STANCE_MAX_PATH)
                return stance_textline_fail(r, "%s: too many path points (capacity STANCE_MAX_PATH = %d, "
                                      "all muscles together)", kw, STANCE_MAX_PATH);
            if (path_body(r, m, p)) return -1;
            m->path_type[p] = t;
            m->path_coord[p] = -1;
            m->path_range[p][0] = m->path_range[p][1] = 0.0;
            m->path_pos[p][0] = m->path_pos[p][1] = m->path_pos[p][2] = 0.0;
            for (ck = 0; ck < 3; ck++) m->path_mcoord[p][ck] = m->path_mfunc[p][ck] = -1;
            if (t != STANCE_PATH_MOVING && nums(r, 2, 3, xyz3, m->path_pos[p])) return -1;
            if (t == STANCE_PATH_CONDITIONAL) {
                static const char *const w[2] = { "MIN", "MAX" };
                if (path_coord(r, m, 5, "COORD", &m->path_coord[p])) return -1;
                if (nums(r, 6, 2, w, m->path_range[p])) return -1;
                if (!(m->path_range[p][0] <= m->path_range[p][1]))
                    return stance_textline_fail(r, "%s: range MIN %s > MAX %s", kw, r->tok[6], r->tok[7]);
            } else if (t == STANCE_PATH_MOVING) {
                static const char *const cw[3] = { "CX", "CY", "CZ" };
                for (ck = 0; ck < 3; ck++) {
                    int f;
                    if (path_coord(r, m, 2 + 2 * ck, cw[ck], &m->path_mcoord[p][ck])) return -1;
                    f = stance_func_index(m, r->tok[3 + 2 * ck]);
                    if (f < 0)
                        return stance_textline_fail(r, "%s: F%s: unknown function \"%s\" (not in "
                                              "functions.txt)", kw, xyz3[ck], r->tok[3 + 2 * ck]);
                    m->path_mfunc[p][ck] = f;
                }
            }
            m->npath++;
            m->mtu_npath[i]++;
        }
    }
    if (k < 0) return -1;
    return close_muscle(r, m, &mb);
}

/* ---- limits.txt: coordinate limit forces, in OpenSim's units (degrees for rotations) */

static int parse_limit_line(stance_textline_reader *r, stance_model *m)
{
    static const char *const lw[6] = { "LOWER", "UPPER", "K_LOWER", "K_UPPER", "DAMPING",
                                       "TRANSITION" };
    double v[6];
    int k = m->nlimit, c, j;
    if (stance_textline_arity(r, 8, "NAME COORD LOWER UPPER K_LOWER K_UPPER DAMPING TRANSITION"))
        return -1;
    if (k >= STANCE_MAX_LIMIT)
        return stance_textline_fail(r, "limit: too many limits (capacity STANCE_MAX_LIMIT = %d)",
                              STANCE_MAX_LIMIT);
    if (name_tok(r, 1, "NAME", m->lim_name[k])) return -1;
    for (j = 0; j < k; j++)
        if (!strcmp(m->lim_name[j], m->lim_name[k]))
            return stance_textline_fail(r, "limit: duplicate name \"%s\"", m->lim_name[k]);
    c = stance_coord_index(m, r->tok[2]);
    if (c < 0)
        return stance_textline_fail(r, "limit: unknown coordinate \"%s\" (not in joints.txt)", r->tok[2]);
    if (m->coord_locked[c])
        return stance_textline_fail(r, "limit: coordinate \"%s\" is locked (a limit needs a free "
                              "coordinate)", r->tok[2]);
    if (nums(r, 3, 6, lw, v)) return -1;
    if (!(v[0] < v[1]))
        return stance_textline_fail(r, "limit: LOWER must be < UPPER, got %s and %s", r->tok[3], r->tok[4]);
    for (j = 2; j < 5; j++)
        if (!(v[j] >= 0.0))
            return stance_textline_fail(r, "limit: %s must be >= 0, got %s", lw[j], r->tok[3 + j]);
    if (!(v[5] > 0.0))
        return stance_textline_fail(r, "limit: TRANSITION must be > 0, got %s", r->tok[8]);
    stance_limit_set_opensim(m, k, c, v);
    m->nlimit++;
    return 0;
}

static int parse_limits(stance_textline_reader *r, stance_model *m)
{
    int k;
    m->nlimit = 0;
    while ((k = stance_textline_next(r)) > 0) {
        if (strcmp(r->tok[0], "limit") != 0)
            return stance_textline_fail(r, "unknown keyword \"%s\" (expected limit)", r->tok[0]);
        if (parse_limit_line(r, m)) return -1;
    }
    return k < 0 ? -1 : 0;
}

int stance_model_load_limits(stance_model *m, const char *path, char *err, size_t errlen)
{
    stance_textline_reader *r = malloc(sizeof *r);
    stance_model *tmp = malloc(sizeof *tmp);
    int rc = -1;
    if (!r || !tmp) {
        stance_err_set(err, errlen, "%s: out of memory", path);
        goto out;
    }
    memcpy(tmp, m, sizeof *tmp);
    if (stance_textline_open(r, path, MAXTOK, STANCE_TL_NONFINITE_NOTE, err, errlen) < 0) goto out;
    rc = parse_limits(r, tmp);
    stance_textline_close(r);
    if (rc == 0) {
        m->nlimit = tmp->nlimit;
        memcpy(m->lim_name, tmp->lim_name, sizeof m->lim_name);
        memcpy(m->lim_coord, tmp->lim_coord, sizeof m->lim_coord);
        memcpy(m->lim_lower, tmp->lim_lower, sizeof m->lim_lower);
        memcpy(m->lim_upper, tmp->lim_upper, sizeof m->lim_upper);
        memcpy(m->lim_k_lower, tmp->lim_k_lower, sizeof m->lim_k_lower);
        memcpy(m->lim_k_upper, tmp->lim_k_upper, sizeof m->lim_k_upper);
        memcpy(m->lim_damping, tmp->lim_damping, sizeof m->lim_damping);
        memcpy(m->lim_transition, tmp->lim_transition, sizeof m->lim_transition);
    }
out:
    free(r);
    free(tmp);
    return rc;
}

typedef int (*parse_fn)(stance_textline_reader *r, stance_model *m);

stance_model *stance_model_load(const char *dir, char *err, size_t errlen)
{
    static const char *const file[6] = { "model.txt", "bodies.txt", "functions.txt",
                                         "joints.txt", "muscles.txt", "limits.txt" };
    static const int optional[6] = { 0, 0, 1, 0, 1, 1 };
    const parse_fn parse[6] = { parse_model_txt, parse_bodies, parse_functions, parse_joints,
                                parse_muscles, parse_limits };
    stance_model *m = calloc(1, sizeof *m);
    stance_textline_reader *r = malloc(sizeof *r);
    char msg[STANCE_ERR_MAX], path[PATHBUF];
    int i;
    if (!m || !r) {
        stance_err_set(err, errlen, "%s: out of memory", dir);
        free(m);
        free(r);
        return NULL;
    }
    memcpy(m->body_name[0], "ground", 7);
    m->body_parent[0] = -1;
    m->nbody = 1;
    for (i = 0; i < 6; i++) {
        int absent, rc;
        if (rd_open(r, path, dir, file[i], optional[i], &absent, err, errlen)) goto fail;
        if (absent) continue;
        rc = parse[i](r, m);
        stance_textline_close(r);
        if (rc) goto fail;
    }
    free(r);
    r = NULL;
    if (stance_model_finalize(m, msg, sizeof msg)) {
        stance_err_set(err, errlen, "%s: %s", dir, msg);
        goto fail;
    }
    return m;
fail:
    free(r);
    free(m);
    return NULL;
}

/* ------------------------------------------------------------------ writer */

typedef struct {
    FILE *f;
    int   bad;        /* a write failed */
    int   nonfinite;  /* a number to write was NaN or infinite */
    const char *what; /* first problem with the model itself, or NULL */
} writer;

static void wp(writer *w, const char *fmt, ...)
{
    va_list ap;
    if (w->bad) return;
    va_start(ap, fmt);
    if (vfprintf(w->f, fmt, ap) < 0) w->bad = 1;
    va_end(ap);
}

/* " NUMBER", shortest of %.15g/%.16g/%.17g that reads back exactly */
static void wn(writer *w, double v)
{
    char b[40];
    int p;
    if (!isfinite(v)) w->nonfinite = 1;
    for (p = 15; p <= 17; p++) {
        snprintf(b, sizeof b, "%.*g", p, v);
        if (strtod(b, NULL) == v) break;
    }
    wp(w, " %s", b);
}

static void wns(writer *w, const double *v, int n)
{
    int i;
    for (i = 0; i < n; i++) wn(w, v[i]);
}

static void header(writer *w, const char *source, const char *file)
{
    const char *s;
    wp(w, "# source: ");
    for (s = source ? source : ""; *s; s++)
        wp(w, "%c", (*s == '\n' || *s == '\r') ? ' ' : *s);
    wp(w, "\n# format: params/README.md (stance model folder, %s)\n", file);
}

static int ok_index(int i, int n) { return i >= 0 && i < n; }

static void write_model_txt(writer *w, const stance_model *m)
{
    wp(w, "name %s\n", m->name);
    wp(w, "gravity");
    wns(w, m->gravity, 3);
    wp(w, "\n");
}

static void write_bodies(writer *w, const stance_model *m)
{
    int b;
    for (b = 1; b < m->nbody; b++) {
        wp(w, "body %s", m->body_name[b]);
        wn(w, m->body_mass[b]);
        wns(w, m->body_com[b], 3);
        wns(w, m->body_inertia[b], 6);
        wp(w, "\n");
    }
}

static void write_functions(writer *w, const stance_model *m)
{
    int f, i;
    for (f = 0; f < m->nfunc; f++) {
        if (!m->func_name[f][0]) continue;
        wp(w, "function %s", m->func_name[f]);
        switch (m->func_type[f]) {
        case STANCE_FN_CONSTANT:
            wp(w, " constant");
            wn(w, m->func_a[f]);
            wp(w, "\n");
            break;
        case STANCE_FN_LINEAR:
            wp(w, " linear");
            wn(w, m->func_a[f]);
            wn(w, m->func_b[f]);
            wp(w, "\n");
            break;
        case STANCE_FN_MULTIPLIER:
            if (!ok_index(m->func_base[f], m->nfunc) || !m->func_name[m->func_base[f]][0]) {
                if (!w->what) w->what = "a multiplier's base is not a named function";
                return;
            }
            wp(w, " multiplier");
            wn(w, m->func_a[f]);
            wp(w, " %s\n", m->func_name[m->func_base[f]]);
            break;
        case STANCE_FN_SIMM_SPLINE:
        case STANCE_FN_NATURAL_SPLINE:
            if (m->func_knotadr[f] < 0 || m->func_nknot[f] < 0
                || m->func_knotadr[f] > m->nknot - m->func_nknot[f]) {
                if (!w->what) w->what = "a spline's knots are out of range";
                return;
            }
            wp(w, m->func_type[f] == STANCE_FN_SIMM_SPLINE ? " simm_spline\n" : " natural_spline\n");
            for (i = m->func_knotadr[f]; i < m->func_knotadr[f] + m->func_nknot[f]; i++) {
                wp(w, "knot");
                wn(w, m->knot_x[i]);
                wn(w, m->knot_y[i]);
                wp(w, "\n");
            }
            break;
        default:
            if (!w->what) w->what = "a function has an unknown type";
            return;
        }
    }
}

static void write_axis_func(writer *w, const stance_model *m, int f)
{
    if (f < 0) {
        wp(w, " constant 0");
    } else if (f >= m->nfunc) {
        if (!w->what) w->what = "an axis refers to a function that does not exist";
    } else if (m->func_name[f][0]) {
        wp(w, " function %s", m->func_name[f]);
    } else if (m->func_type[f] == STANCE_FN_CONSTANT) {
        wp(w, " constant");
        wn(w, m->func_a[f]);
    } else if (m->func_type[f] == STANCE_FN_LINEAR) {
        wp(w, " linear");
        wn(w, m->func_a[f]);
        wn(w, m->func_b[f]);
    } else if (!w->what) {
        w->what = "an axis has an anonymous function that is not constant or linear (an "
                  "anonymous spline or multiplier cannot be written inline: name it)";
    }
}

static void write_joints(writer *w, const stance_model *m)
{
    int b, c, k;
    for (b = 1; b < m->nbody; b++) {
        if (!ok_index(m->body_parent[b], m->nbody)) {
            if (!w->what) w->what = "a body's parent does not exist";
            return;
        }
        if (b > 1) wp(w, "\n");
        wp(w, "joint %s %s %s\n", m->jnt_name[b], m->body_name[m->body_parent[b]],
           m->body_name[b]);
        wp(w, "parent_frame");
        wns(w, m->jnt_parent_pos[b], 3);
        wns(w, m->jnt_parent_ori[b], 3);
        wp(w, "\nchild_frame");
        wns(w, m->jnt_child_pos[b], 3);
        wns(w, m->jnt_child_ori[b], 3);
        wp(w, "\n");
        for (c = 0; c < m->ncoord; c++) {
            if (m->coord_joint[c] != b) continue;
            wp(w, "coordinate %s %s", m->coord_name[c],
               m->coord_type[c] == STANCE_COORD_TRANSLATIONAL ? "translational" : "rotational");
            wn(w, m->coord_default[c]);
            wn(w, m->coord_default_speed[c]);
            wns(w, m->coord_range[c], 2);
            if (m->coord_locked[c]) {
                wp(w, " locked");
                wn(w, m->coord_lock_value[c]);
            } else {
                wp(w, " free");
            }
            wp(w, "\n");
        }
        for (k = 0; k < 6; k++) {
            int ac = m->jnt_axis_coord[b][k];
            wp(w, "axis %s", axis_name[k]);
            wns(w, m->jnt_axis[b][k], 3);
            if (ac >= m->ncoord) {
                if (!w->what) w->what = "an axis refers to a coordinate that does not exist";
                return;
            }
            wp(w, " %s", ac < 0 ? "-" : m->coord_name[ac]);
            write_axis_func(w, m, m->jnt_axis_func[b][k]);
            wp(w, "\n");
        }
    }
}

static void write_muscles(writer *w, const stance_model *m)
{
    int i, k, p;
    for (i = 0; i < m->nmtu; i++) {
        double core[5];
        core[0] = m->mtu_fmax[i]; core[1] = m->mtu_lopt[i]; core[2] = m->mtu_lts[i];
        core[3] = m->mtu_penn[i]; core[4] = m->mtu_vmax[i];
        if (i > 0) wp(w, "\n");
        wp(w, "muscle %s %s\n", m->mtu_name[i],
           m->mtu_type[i] == STANCE_MTU_THELEN2003 ? "thelen2003" : "millard2012");
        for (k = 0; k < 5; k++) {
            wp(w, "%s", core_name[k]);
            wn(w, core[k]);
            wp(w, "\n");
        }
        for (k = 0; k < STANCE_MP_COUNT; k++) {
            if (isnan(m->mtu_param[i][k])) continue;
            wp(w, "param %s", stance_mtu_param_name[k]);
            wn(w, m->mtu_param[i][k]);
            wp(w, "\n");
        }
        if (m->mtu_pathadr[i] < 0 || m->mtu_npath[i] < 0
            || m->mtu_pathadr[i] > m->npath - m->mtu_npath[i]) {
            if (!w->what) w->what = "a muscle's path points are out of range";
            return;
        }
        for (p = m->mtu_pathadr[i]; p < m->mtu_pathadr[i] + m->mtu_npath[i]; p++) {
            int t = m->path_type[p];
            if (!ok_index(m->path_body[p], m->nbody)) {
                if (!w->what) w->what = "a path point's body does not exist";
                return;
            }
            if (t == STANCE_PATH_MOVING) {
                wp(w, "moving_point %s", m->body_name[m->path_body[p]]);
                for (k = 0; k < 3; k++) {
                    int c = m->path_mcoord[p][k], f = m->path_mfunc[p][k];
                    if (!ok_index(c, m->ncoord) || !ok_index(f, m->nfunc) || !m->func_name[f][0]) {
                        if (!w->what) w->what = "a moving path point needs existing coordinates "
                                                "and named functions";
                        return;
                    }
                    wp(w, " %s %s", m->coord_name[c], m->func_name[f]);
                }
            } else {
                wp(w, "%s %s", t == STANCE_PATH_CONDITIONAL ? "conditional_point" : "point",
                   m->body_name[m->path_body[p]]);
                wns(w, m->path_pos[p], 3);
                if (t == STANCE_PATH_CONDITIONAL) {
                    if (!ok_index(m->path_coord[p], m->ncoord)) {
                        if (!w->what) w->what = "a conditional path point's coordinate does "
                                                "not exist";
                        return;
                    }
                    wp(w, " %s", m->coord_name[m->path_coord[p]]);
                    wns(w, m->path_range[p], 2);
                }
            }
            wp(w, "\n");
        }
    }
}

/* limits.txt, back in OpenSim's units (degrees for rotations) */
static void write_limits(writer *w, const stance_model *m)
{
    int k;
    wp(w, "#     NAME COORD LOWER UPPER K_LOWER K_UPPER DAMPING TRANSITION\n");
    for (k = 0; k < m->nlimit; k++) {
        double u, v[6];
        if (!ok_index(m->lim_coord[k], m->ncoord)) {
            if (!w->what) w->what = "a limit's coordinate does not exist";
            return;
        }
        u = stance_limit_unit(m->coord_type[m->lim_coord[k]]);
        v[0] = m->lim_lower[k] / u;
        v[1] = m->lim_upper[k] / u;
        v[2] = m->lim_k_lower[k] * u;
        v[3] = m->lim_k_upper[k] * u;
        v[4] = m->lim_damping[k] * u;
        v[5] = m->lim_transition[k] / u;
        wp(w, "limit %s %s", m->lim_name[k], m->coord_name[m->lim_coord[k]]);
        wns(w, v, 6);
        wp(w, "\n");
    }
}

typedef void (*write_fn)(writer *w, const stance_model *m);

int stance_model_write(const stance_model *m, const char *dir, const char *source,
                       char *err, size_t errlen)
{
    static const char *const file[6] = { "model.txt", "bodies.txt", "functions.txt",
                                         "joints.txt", "muscles.txt", "limits.txt" };
    const write_fn body[6] = { write_model_txt, write_bodies, write_functions, write_joints,
                               write_muscles, write_limits };
    const int nfile = m->nlimit > 0 ? 6 : 5;   /* limits.txt only for a model with limits */
    char tmp[PATHBUF], fin[PATHBUF];
    struct stat st;
    int i, made = 0, rc = -1, fd;

    if (m->nbody < 1 || m->nbody > STANCE_MAX_BODY || m->ncoord < 0
        || m->ncoord > STANCE_MAX_COORD || m->nfunc < 0 || m->nfunc > STANCE_MAX_FUNC
        || m->nknot < 0 || m->nknot > STANCE_MAX_KNOT || m->nmtu < 0
        || m->nmtu > STANCE_MAX_MTU || m->npath < 0 || m->npath > STANCE_MAX_PATH
        || m->nlimit < 0 || m->nlimit > STANCE_MAX_LIMIT) {
        stance_err_set(err, errlen, "%s: the model's counts are out of range (not finalized?)", dir);
        return -1;
    }
    if (mkdir(dir, 0755) != 0) {
        int e = errno;
        if (e != EEXIST || stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
            stance_err_set(err, errlen, "%s: cannot create directory: %s", dir,
                    strerror(e == EEXIST ? ENOTDIR : e));
            return -1;
        }
    }
    for (i = 0; i < nfile; i++) {
        writer w;
        if (join_path(tmp, sizeof tmp, dir, ".", file[i], ".tmp")) {
            stance_err_set(err, errlen, "%s: path too long", dir);
            goto cleanup;
        }
        memset(&w, 0, sizeof w);
        w.f = fopen(tmp, "w");
        if (!w.f) {
            stance_err_set(err, errlen, "%s: cannot create: %s", tmp, strerror(errno));
            goto cleanup;
        }
        made = i + 1;
        header(&w, source, file[i]);
        body[i](&w, m);
        if (!w.bad && fflush(w.f) != 0) w.bad = 1;
        if (!w.bad && fsync(fileno(w.f)) != 0) w.bad = 1;
        if (fclose(w.f) != 0) w.bad = 1;
        if (w.what) {
            stance_err_set(err, errlen, "%s: cannot write %s: %s", dir, file[i], w.what);
            goto cleanup;
        }
        if (w.nonfinite) {
            stance_err_set(err, errlen, "%s: cannot write %s: a value is NaN or infinite", dir, file[i]);
            goto cleanup;
        }
        if (w.bad) {
            stance_err_set(err, errlen, "%s: write failed: %s", tmp, strerror(errno));
            goto cleanup;
        }
    }
    for (i = 0; i < nfile; i++) {
        if (join_path(tmp, sizeof tmp, dir, ".", file[i], ".tmp")
            || join_path(fin, sizeof fin, dir, "", file[i], "")) {
            stance_err_set(err, errlen, "%s: path too long", dir);
            goto cleanup;
        }
        if (rename(tmp, fin) != 0) {
            stance_err_set(err, errlen, "%s: cannot rename to %s: %s", tmp, fin, strerror(errno));
            goto cleanup;
        }
    }
    made = 0;
    if (nfile == 5 && join_path(fin, sizeof fin, dir, "", file[5], "") == 0) {
        /* a folder re-imported without limits must not keep an older limits.txt */
        if (remove(fin) != 0 && errno != ENOENT) {
            stance_err_set(err, errlen, "%s: cannot remove: %s", fin, strerror(errno));
            goto cleanup;
        }
    }
    rc = 0;
    /* make the renames durable too (best effort: not every file system syncs a folder) */
    fd = open(dir, O_RDONLY);
    if (fd >= 0) {
        (void)fsync(fd);
        close(fd);
    }
cleanup:
    for (i = 0; i < made; i++)
        if (join_path(tmp, sizeof tmp, dir, ".", file[i], ".tmp") == 0) remove(tmp);
    return rc;
}
