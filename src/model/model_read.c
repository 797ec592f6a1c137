/* stance — the model folder's reader: stance_model_load and stance_model_load_limits
 * (include/stance/model/model.h; file format in params/README.md).
 *
 * Load = parse model.txt, bodies.txt, functions.txt (optional), joints.txt,
 * wraps.txt (optional), muscles.txt (optional), limits.txt (optional), tendons.txt
 * (optional), bushings.txt (optional) into a heap model, then
 * stance_model_finalize (model_check.c). Every parse error names
 * "PATH:LINE: what was expected".
 *
 * Conventions the writer (model_write.c) and the reader agree on (so that
 * write -> load -> write is byte-identical):
 *  - an axis with no coordinate (`-`) and `constant 0` is stored as func -1; any other
 *    inline `constant V` / `linear A B` becomes an anonymous function (func_name ""),
 *    appended after the named functions of functions.txt in the order of joints.txt;
 *  - a locked coordinate is always written with its VALUE;
 *  - non-spline functions have func_knotadr = func_nknot = 0, non-multipliers
 *    func_base = -1; unused path fields are -1 (coordinates, functions) or 0. */
#include "stance/base/error.h"
#include "stance/model/limit.h"
#include "stance/model/model.h"
#include "stance/model/function.h"
#include "stance/io/textline.h"
#include "model/model_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PATHBUF 4096
#define MAXTOK  16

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
    const char *why = stance_model_name_problem(r->tok[i]);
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
    if (stance_model_join_path(path, PATHBUF, dir, "", file, "")) {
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
        if ((why = stance_inertia_problem(m->body_inertia[b])) != NULL)
            return stance_textline_fail(r, "body: %s (IXX IYY IZZ IXY IXZ IYZ)", why);
        m->body_parent[b] = -2;   /* set by joints.txt */
        m->nbody++;
    }
    if (k < 0) return -1;
    if (m->nbody < 2) return stance_textline_fail(r, "end of file: expected at least one `body` line");
    return 0;
}

/* ---- functions.txt */

/* the least number of knots (or, for a polynomial, coefficients) of function f */
static int least_knots(const stance_model *m, int f)
{
    switch (m->func_type[f]) {
    case STANCE_FN_SIMM_SPLINE:
    case STANCE_FN_NATURAL_SPLINE: return 2;
    case STANCE_FN_GCV_SPLINE: return 2 * m->func_order[f];
    default: return 1;
    }
}

static int close_open(stance_textline_reader *r, stance_model *m, int f, int line)
{
    int n, least;
    if (f < 0) return 0;
    least = least_knots(m, f);
    if (m->func_type[f] == STANCE_FN_POLYNOMIAL) {
        if (m->func_ncoef[f] < least)
            return stance_textline_fail_at(r, line, "function %s: a polynomial needs at least one "
                                     "`coefficient` line", m->func_name[f]);
        return 0;
    }
    n = m->func_nknot[f];
    if (n < least)
        return stance_textline_fail_at(r, line, "function %s: needs at least %d knots, has %d",
                                 m->func_name[f], least, n);
    return 0;
}

/* the knotted kinds: TYPE word, stance_fn_type */
static const char *const knotted_word[5] = { "simm_spline", "natural_spline", "piecewise_linear",
                                             "piecewise_constant", "gcv_spline" };
static const int knotted_type[5] = { STANCE_FN_SIMM_SPLINE, STANCE_FN_NATURAL_SPLINE,
                                     STANCE_FN_PIECEWISE_LINEAR, STANCE_FN_PIECEWISE_CONSTANT,
                                     STANCE_FN_GCV_SPLINE };

static int parse_functions(stance_textline_reader *r, stance_model *m)
{
    int k, open = -1, open_line = 0;
    while ((k = stance_textline_next(r)) > 0) {
        const char *kw = r->tok[0];
        if (strcmp(kw, "function") == 0) {
            int f = m->nfunc, nf = r->ntok - 1, i;
            const char *t;
            if (nf < 2 || nf > 4)
                return stance_textline_fail(r, "function: expected 2 to 4 fields (function NAME TYPE "
                                      "[VALUES...]), got %d", nf);
            if (close_open(r, m, open, open_line)) return -1;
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
            m->func_order[f] = 0;
            m->func_coefadr[f] = m->func_ncoef[f] = 0;
            for (i = 0; i < 5; i++)
                if (strcmp(t, knotted_word[i]) == 0) break;
            if (i < 5) {
                if (knotted_type[i] == STANCE_FN_GCV_SPLINE) {
                    static const char *const w[1] = { "HALF_ORDER" };
                    double h;
                    if (stance_textline_arity(r, 3, "NAME gcv_spline HALF_ORDER") || nums(r, 3, 1, w, &h))
                        return -1;
                    if (!(h >= 1 && h <= STANCE_GCV_MAX_HALF_ORDER && h == (int)h))
                        return stance_textline_fail(r, "function: HALF_ORDER must be an integer 1 to %d, "
                                              "got %s", STANCE_GCV_MAX_HALF_ORDER, r->tok[3]);
                    m->func_order[f] = (int)h;
                } else {
                    char want[48];
                    snprintf(want, sizeof want, "NAME %s", t);
                    if (stance_textline_arity(r, 2, want)) return -1;
                }
                m->func_type[f] = knotted_type[i];
                m->func_knotadr[f] = m->nknot;
                open = f;
                open_line = r->line;
            } else if (strcmp(t, "polynomial") == 0) {
                if (stance_textline_arity(r, 2, "NAME polynomial")) return -1;
                m->func_type[f] = STANCE_FN_POLYNOMIAL;
                m->func_coefadr[f] = m->nfcoef;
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
                return stance_textline_fail(r, "function: unknown TYPE \"%s\" (expected constant, "
                                      "linear, multiplier, simm_spline, natural_spline, "
                                      "piecewise_linear, piecewise_constant, polynomial or "
                                      "gcv_spline)", t);
            }
            m->nfunc++;
        } else if (strcmp(kw, "knot") == 0) {
            static const char *const w[2] = { "X", "Y" };
            double v[2];
            int n;
            if (open < 0 || m->func_type[open] == STANCE_FN_POLYNOMIAL)
                return stance_textline_fail(r, "knot: no knotted function open (knots follow a "
                                      "`function NAME simm_spline|natural_spline|piecewise_linear|"
                                      "piecewise_constant|gcv_spline` line)");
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
        } else if (strcmp(kw, "coefficient") == 0) {
            static const char *const w[1] = { "C" };
            double v;
            if (open < 0 || m->func_type[open] != STANCE_FN_POLYNOMIAL)
                return stance_textline_fail(r, "coefficient: no polynomial open (coefficients follow "
                                      "a `function NAME polynomial` line, highest power first)");
            if (stance_textline_arity(r, 1, "C") || nums(r, 1, 1, w, &v)) return -1;
            if (m->nfcoef >= STANCE_MAX_FCOEF)
                return stance_textline_fail(r, "coefficient: too many coefficients (capacity "
                                      "STANCE_MAX_FCOEF = %d)", STANCE_MAX_FCOEF);
            m->fcoef[m->nfcoef++] = v;
            m->func_ncoef[open]++;
        } else {
            return stance_textline_fail(r, "unknown keyword \"%s\" (expected function, knot or "
                                  "coefficient)", kw);
        }
    }
    if (k < 0) return -1;
    return close_open(r, m, open, open_line);
}

/* ---- joints.txt */
typedef struct {
    int j;                 /* open joint (child body), 0 = none */
    int line;              /* its `joint` line */
    int pf_line, cf_line;  /* parent_frame / child_frame lines, 0 = not seen */
    int axis_line[6];
    int ncoord;            /* coordinates of this joint */
    /* coupled coordinates: the independent coordinate's name, resolved at the end of
     * the file (it may belong to a later joint), and the line that named it */
    char (*couple_name)[STANCE_NAME_MAX];
    int *couple_line;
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
                                     "must appear)", m->jnt_name[jb->j], stance_axis_name[k]);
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
    m->func_order[f] = 0;
    m->func_coefadr[f] = m->func_ncoef[f] = 0;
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
        if (strcmp(r->tok[1], stance_axis_name[k]) == 0) break;
    if (k == 6)
        return stance_textline_fail(r, "axis: unknown axis NAME \"%s\" (expected rotation1, rotation2, "
                              "rotation3, translation1, translation2 or translation3)", r->tok[1]);
    if (jb->axis_line[k])
        return stance_textline_fail(r, "axis: duplicate axis %s (first on line %d)", stance_axis_name[k],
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
        if (c < 0 && !stance_fn_is_constant(m, f))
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
    if (nf != 7 && nf != 8 && nf != 9)
        return stance_textline_fail(r, "coordinate: expected 7 to 9 fields (coordinate NAME TYPE DEFAULT "
                              "SPEED MIN MAX STATE [VALUE | INDEP FUNC]), got %d", nf);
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
    m->coord_coupled[c] = 0;
    m->coord_couple_coord[c] = m->coord_couple_func[c] = -1;
    if (strcmp(r->tok[7], "free") == 0) {
        m->coord_locked[c] = 0;
        if (nf != 7)
            return stance_textline_fail(r, "coordinate: VALUE is only for locked coordinates "
                                  "(STATE is free)");
    } else if (strcmp(r->tok[7], "locked") == 0) {
        static const char *const w[1] = { "VALUE" };
        m->coord_locked[c] = 1;
        if (nf == 9)
            return stance_textline_fail(r, "coordinate: a locked coordinate has 7 or 8 fields "
                                  "(coordinate NAME TYPE DEFAULT SPEED MIN MAX locked [VALUE]), got 9");
        if (nf == 8 && nums(r, 8, 1, w, &m->coord_lock_value[c])) return -1;
    } else if (strcmp(r->tok[7], "coupled") == 0) {
        int f;
        if (nf != 9)
            return stance_textline_fail(r, "coordinate: a coupled coordinate has 9 fields (coordinate "
                                  "NAME TYPE DEFAULT SPEED MIN MAX coupled INDEP FUNC), got %d", nf);
        f = stance_func_index(m, r->tok[9]);
        if (f < 0)
            return stance_textline_fail(r, "coordinate: FUNC: unknown function \"%s\" (not in "
                                  "functions.txt)", r->tok[9]);
        if (stance_model_name_problem(r->tok[8]))
            return stance_textline_fail(r, "coordinate: INDEP \"%s\" is not a coordinate name", r->tok[8]);
        m->coord_locked[c] = 0;
        m->coord_coupled[c] = 1;
        m->coord_couple_func[c] = f;
        memcpy(jb->couple_name[c], r->tok[8], strlen(r->tok[8]) + 1);
        jb->couple_line[c] = r->line;
    } else {
        return stance_textline_fail(r, "coordinate: STATE must be free, locked or coupled, got \"%s\"",
                              r->tok[7]);
    }
    m->coord_joint[c] = jb->j;
    m->coord_dof[c] = -1;
    m->ncoord++;
    jb->ncoord++;
    return 0;
}

/* the independent coordinate of each coupled one: an existing coordinate that is not
 * coupled itself */
static int resolve_couplings(stance_textline_reader *r, stance_model *m,
                             char (*name)[STANCE_NAME_MAX], const int *line)
{
    int c;
    for (c = 0; c < m->ncoord; c++) {
        int ic;
        if (!m->coord_coupled[c]) continue;
        ic = stance_coord_index(m, name[c]);
        if (ic < 0)
            return stance_textline_fail_at(r, line[c], "coordinate: INDEP: unknown coordinate \"%s\"",
                                           name[c]);
        if (ic == c || m->coord_coupled[ic])
            return stance_textline_fail_at(r, line[c], "coordinate: INDEP: %s is coupled itself (a "
                                           "coupled coordinate follows a free or locked one)", name[c]);
        m->coord_couple_coord[c] = ic;
    }
    return 0;
}

static int parse_joints(stance_textline_reader *r, stance_model *m)
{
    joint_block jb;
    char couple_name[STANCE_MAX_COORD][STANCE_NAME_MAX];
    int couple_line[STANCE_MAX_COORD];
    int k, njoint = 0;
    memset(&jb, 0, sizeof jb);
    jb.couple_name = couple_name;
    jb.couple_line = couple_line;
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
            if (stance_joint_index(m, j, m->jnt_name[j]) >= 0)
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
            jb.couple_name = couple_name;
            jb.couple_line = couple_line;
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
    if (resolve_couplings(r, m, couple_name, couple_line)) return -1;
    if (njoint + 1 < m->nbody)
        return stance_textline_fail(r, "end of file: body %s has no joint (expected one joint block per "
                              "body of bodies.txt, in order)", m->body_name[njoint + 1]);
    return 0;
}

/* ---- wraps.txt: wrap surfaces fixed in bodies */
static int parse_wraps(stance_textline_reader *r, stance_model *m)
{
    static const char *const fw[6] = { "X", "Y", "Z", "OX", "OY", "OZ" };
    int k;
    while ((k = stance_textline_next(r)) > 0) {
        const char *kw = r->tok[0];
        int w = m->nwrap, cyl = !strcmp(kw, "cylinder"), ell = !strcmp(kw, "ellipsoid"), b;
        double v[6], dim[2] = { 0.0, 0.0 };
        if (!cyl && !ell && strcmp(kw, "sphere"))
            return stance_textline_fail(r, "unknown keyword \"%s\" (expected cylinder, sphere or ellipsoid)",
                                        kw);
        if (cyl ? stance_textline_arity(r, 11, "NAME BODY X Y Z OX OY OZ QUADRANT RADIUS LENGTH")
                : ell ? stance_textline_arity(r, 12, "NAME BODY X Y Z OX OY OZ QUADRANT A B C")
                      : stance_textline_arity(r, 10, "NAME BODY X Y Z OX OY OZ QUADRANT RADIUS"))
            return -1;
        if (w >= STANCE_MAX_WRAP)
            return stance_textline_fail(r, "%s: too many wrap surfaces (capacity STANCE_MAX_WRAP = %d)",
                                        kw, STANCE_MAX_WRAP);
        if (name_tok(r, 1, "NAME", m->wrap_name[w])) return -1;
        if (stance_wrap_index(m, m->wrap_name[w]) >= 0)
            return stance_textline_fail(r, "%s: duplicate name \"%s\"", kw, m->wrap_name[w]);
        b = stance_body_index(m, r->tok[2]);
        if (b < 0) return stance_textline_fail(r, "%s: BODY: unknown body \"%s\"", kw, r->tok[2]);
        if (nums(r, 3, 6, fw, v)) return -1;
        if (stance_wrap_quadrant_parse(r->tok[9], &m->wrap_axis[w], &m->wrap_sign[w]))
            return stance_textline_fail(r, "%s: QUADRANT must be all, +x, -x, +y, -y, +z or -z, got "
                                        "\"%s\"", kw, r->tok[9]);
        if (cyl && m->wrap_sign[w] != 0 && m->wrap_axis[w] == 2)
            return stance_textline_fail(r, "cylinder: QUADRANT must be across the axis (x or y), got "
                                        "\"%s\"", r->tok[9]);
        memset(m->wrap_dim[w], 0, sizeof m->wrap_dim[w]);
        if (ell) {
            static const char *const fa[3] = { "A", "B", "C" };
            int j;
            if (nums(r, 10, 3, fa, m->wrap_dim[w])) return -1;
            for (j = 0; j < 3; j++)
                if (!(m->wrap_dim[w][j] > 0.0))
                    return stance_textline_fail(r, "ellipsoid: %s must be > 0, got %s", fa[j], r->tok[10 + j]);
        } else {
            if (stance_textline_num(r, 10, "RADIUS", &dim[0])) return -1;
            if (!(dim[0] > 0.0)) return stance_textline_fail(r, "%s: RADIUS must be > 0, got %s", kw, r->tok[10]);
        }
        if (cyl) {
            if (stance_textline_num(r, 11, "LENGTH", &dim[1])) return -1;
            if (!(dim[1] > 0.0))
                return stance_textline_fail(r, "cylinder: LENGTH must be > 0, got %s", r->tok[11]);
        }
        m->wrap_type[w] = cyl ? STANCE_WRAP_CYLINDER : ell ? STANCE_WRAP_ELLIPSOID : STANCE_WRAP_SPHERE;
        m->wrap_body[w] = b;
        memcpy(m->wrap_pos[w], v, sizeof m->wrap_pos[w]);
        memcpy(m->wrap_ori[w], v + 3, sizeof m->wrap_ori[w]);
        m->wrap_radius[w] = dim[0];
        m->wrap_length[w] = dim[1];
        m->nwrap++;
    }
    return k < 0 ? -1 : 0;
}

/* `wrap SURFACE FIRST LAST [METHOD]` in a muscle block: the path may wrap over SURFACE
 * between its points FIRST and LAST (1-based; -1 = the first / last point); METHOD
 * (hybrid, midpoint, axial; absent: hybrid) picks an ellipsoid's wrapping plane */
static int parse_path_wrap(stance_textline_reader *r, stance_model *m, int i)
{
    static const char *const w[2] = { "FIRST", "LAST" };
    int e = m->npwrap, k, sw;
    double v[2];
    if (r->ntok != 5 && stance_textline_arity(r, 3, "SURFACE FIRST LAST [METHOD]")) return -1;
    if (e >= STANCE_MAX_PWRAP)
        return stance_textline_fail(r, "wrap: too many path wraps (capacity STANCE_MAX_PWRAP = %d, all "
                                    "muscles together)", STANCE_MAX_PWRAP);
    sw = stance_wrap_index(m, r->tok[1]);
    if (sw < 0) return stance_textline_fail(r, "wrap: unknown wrap surface \"%s\" (not in wraps.txt)",
                                           r->tok[1]);
    for (k = m->mtu_wrapadr[i]; k < e; k++)
        if (m->pwrap_wrap[k] == sw)
            return stance_textline_fail(r, "wrap: duplicate wrap surface %s in muscle %s", r->tok[1],
                                        m->mtu_name[i]);
    if (nums(r, 2, 2, w, v)) return -1;
    for (k = 0; k < 2; k++)
        if (!(v[k] == -1.0 || (v[k] >= 1.0 && v[k] <= STANCE_MAX_PATH && v[k] == floor(v[k]))))
            return stance_textline_fail(r, "wrap: %s must be -1 or a path point number (1, 2, ...), "
                                        "got %s", w[k], r->tok[2 + k]);
    if (v[0] > 0 && v[1] > 0 && !(v[0] < v[1]))
        return stance_textline_fail(r, "wrap: FIRST %s must be before LAST %s", r->tok[2], r->tok[3]);
    m->pwrap_method[e] = STANCE_WRAP_HYBRID;
    if (r->ntok == 5 && stance_wrap_method_parse(r->tok[4], &m->pwrap_method[e]))
        return stance_textline_fail(r, "wrap: METHOD must be hybrid, midpoint or axial, got \"%s\"", r->tok[4]);
    m->pwrap_wrap[e] = sw;
    m->pwrap_range[e][0] = (int)v[0];
    m->pwrap_range[e][1] = (int)v[1];
    m->npwrap++;
    m->mtu_nwrap[i]++;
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
                                     stance_mtu_core_name[k]);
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
            if (strcmp(kw, stance_mtu_core_name[ck]) == 0) break;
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
            m->mtu_wrapadr[i] = m->npwrap;
            m->mtu_nwrap[i] = 0;
            memset(&mb, 0, sizeof mb);
            mb.i = i;
            mb.line = r->line;
            m->nmtu++;
            continue;
        }
        if (ck == 5 && strcmp(kw, "param") != 0 && strcmp(kw, "point") != 0
            && strcmp(kw, "conditional_point") != 0 && strcmp(kw, "moving_point") != 0
            && strcmp(kw, "wrap") != 0)
            return stance_textline_fail(r, "unknown keyword \"%s\" (expected muscle, "
                                  "max_isometric_force, optimal_fiber_length, tendon_slack_length, "
                                  "pennation_angle_at_optimal, max_contraction_velocity, param, "
                                  "point, conditional_point, moving_point or wrap)", kw);
        if (i < 0) return stance_textline_fail(r, "%s: no open muscle (expected a `muscle NAME TYPE` line first)", kw);
        if (strcmp(kw, "wrap") == 0) {
            if (parse_path_wrap(r, m, i)) return -1;
            continue;
        }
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
            if ((why = stance_mtu_core_problem(ck, v)) != NULL)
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

/* ---- tendons.txt: how each muscle's tendon is simulated (a muscle not listed, or a
 * folder without the file: compliant) */
static int parse_tendons(stance_textline_reader *r, stance_model *m)
{
    int k, first[STANCE_MAX_MTU];
    memset(first, 0, sizeof first);
    while ((k = stance_textline_next(r)) > 0) {
        int i;
        if (strcmp(r->tok[0], "tendon") != 0)
            return stance_textline_fail(r, "unknown keyword \"%s\" (expected tendon)", r->tok[0]);
        if (stance_textline_arity(r, 2, "MUSCLE KIND")) return -1;
        i = stance_mtu_index(m, r->tok[1]);
        if (i < 0)
            return stance_textline_fail(r, "tendon: MUSCLE: unknown muscle \"%s\" (not in muscles.txt)",
                                  r->tok[1]);
        if (first[i])
            return stance_textline_fail(r, "tendon: duplicate %s (first on line %d)", r->tok[1], first[i]);
        if (strcmp(r->tok[2], "compliant") == 0) m->mtu_tendon[i] = STANCE_TENDON_COMPLIANT;
        else if (strcmp(r->tok[2], "rigid") == 0) m->mtu_tendon[i] = STANCE_TENDON_RIGID;
        else return stance_textline_fail(r, "tendon: KIND must be compliant or rigid, got \"%s\"",
                                   r->tok[2]);
        first[i] = r->line;
    }
    return k < 0 ? -1 : 0;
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

/* ---- bushings.txt: bushings, a block each */

/* the lines of a bushing block, and on which line each came (0: not yet) */
enum { BL_FRAME1, BL_FRAME2, BL_STIFFNESS, BL_DAMPING, BL_EXPR0, BL_N = BL_EXPR0 + 6 };

/* the block of bushing k is complete (at the line of the next block or the end) */
static int bushing_done(stance_textline_reader *r, const stance_model *m, int k, const int seen[BL_N],
                        int start)
{
    static const char *const need[4] = { "frame1", "frame2", "stiffness", "damping" };
    int j;
    for (j = 0; j < 4; j++) {
        if (j == BL_STIFFNESS && m->bush_type[k] != STANCE_BUSH_LINEAR) continue;
        if (!seen[j])
            return stance_textline_fail_at(r, start, "bushing %s: no %s line", m->bush_name[k], need[j]);
    }
    for (j = 0; m->bush_type[k] == STANCE_BUSH_EXPRESSION && j < 6; j++)
        if (!seen[BL_EXPR0 + j])
            return stance_textline_fail_at(r, start, "bushing %s: no expression %s line", m->bush_name[k],
                                     stance_bush_expr_name[j]);
    return 0;
}

/* `frame1 BODY X Y Z OX OY OZ` / `frame2 ...` of bushing k */
static int parse_bushing_frame(stance_textline_reader *r, stance_model *m, int k, int j)
{
    static const char *const w[6] = { "X", "Y", "Z", "OX", "OY", "OZ" };
    double v[6];
    int b;
    if (stance_textline_arity(r, 7, "BODY X Y Z OX OY OZ")) return -1;
    b = stance_body_index(m, r->tok[1]);
    if (b < 0)
        return stance_textline_fail(r, "%s: unknown body \"%s\" (not ground nor in bodies.txt)", r->tok[0],
                              r->tok[1]);
    if (nums(r, 2, 6, w, v)) return -1;
    if (j == 1 && b == m->bush_body[k][0])
        return stance_textline_fail(r, "frame2: body \"%s\" is frame1's too (a bushing joins two bodies)",
                              r->tok[1]);
    m->bush_body[k][j] = b;
    memcpy(m->bush_pos[k][j], v, sizeof m->bush_pos[k][j]);
    memcpy(m->bush_ori[k][j], v + 3, sizeof m->bush_ori[k][j]);
    return 0;
}

/* `stiffness ...` / `damping ...`: six values >= 0 */
static int parse_bushing_six(stance_textline_reader *r, double out[6])
{
    static const char *const w[6] = { "RX", "RY", "RZ", "TX", "TY", "TZ" };
    int j;
    if (stance_textline_arity(r, 6, "RX RY RZ TX TY TZ")) return -1;
    if (nums(r, 1, 6, w, out)) return -1;
    for (j = 0; j < 6; j++)
        if (!(out[j] >= 0.0))
            return stance_textline_fail(r, "%s: %s must be >= 0, got %s", r->tok[0], w[j], r->tok[1 + j]);
    return 0;
}

/* `expression NAME EXPR`, checked by compiling it (finalize compiles it again) */
static int parse_bushing_expr(stance_textline_reader *r, stance_model *m, int k, int seen[BL_N])
{
    char why[200];
    int e, pos, n0 = m->nexop;
    if (stance_textline_arity(r, 2, "NAME EXPR")) return -1;
    for (e = 0; e < 6; e++)
        if (!strcmp(r->tok[1], stance_bush_expr_name[e])) break;
    if (e == 6)
        return stance_textline_fail(r, "expression: NAME must be Mx, My, Mz, Fx, Fy or Fz, got \"%s\"",
                              r->tok[1]);
    if (seen[BL_EXPR0 + e])
        return stance_textline_fail(r, "expression: duplicate %s (first on line %d)", r->tok[1],
                              seen[BL_EXPR0 + e]);
    if (strlen(r->tok[2]) >= STANCE_BUSH_EXPR)
        return stance_textline_fail(r, "expression: %s longer than %d bytes", r->tok[1], STANCE_BUSH_EXPR - 1);
    strcpy(m->bush_expr[k][e], r->tok[2]);
    if (stance_bush_compile(m, k, e, &pos, why, sizeof why))
        return stance_textline_fail(r, "expression: %s \"%s\": character %d: %s", r->tok[1], r->tok[2], pos, why);
    m->nexop = n0;
    seen[BL_EXPR0 + e] = r->line;
    return 0;
}

static int parse_bushings(stance_textline_reader *r, stance_model *m)
{
    int rc, k = -1, start = 0, seen[BL_N];
    m->nbush = 0;
    m->nexop = 0;
    while ((rc = stance_textline_next(r)) > 0) {
        const char *kw = r->tok[0];
        int j = -1;
        if (!strcmp(kw, "bushing")) {
            if (k >= 0 && bushing_done(r, m, k, seen, start)) return -1;
            if (stance_textline_arity(r, 2, "NAME TYPE")) return -1;
            if (m->nbush >= STANCE_MAX_BUSH)
                return stance_textline_fail(r, "bushing: too many bushings (capacity STANCE_MAX_BUSH = %d)",
                                      STANCE_MAX_BUSH);
            k = m->nbush;
            memset(m->bush_expr[k], 0, sizeof m->bush_expr[k]);
            memset(m->bush_k[k], 0, sizeof m->bush_k[k]);
            if (name_tok(r, 1, "NAME", m->bush_name[k])) return -1;
            if (stance_bush_index(m, m->bush_name[k]) >= 0)
                return stance_textline_fail(r, "bushing: duplicate name \"%s\"", m->bush_name[k]);
            if (!strcmp(r->tok[2], "linear")) m->bush_type[k] = STANCE_BUSH_LINEAR;
            else if (!strcmp(r->tok[2], "expression")) m->bush_type[k] = STANCE_BUSH_EXPRESSION;
            else return stance_textline_fail(r, "bushing: TYPE must be linear or expression, got \"%s\"", r->tok[2]);
            m->bush_body[k][0] = m->bush_body[k][1] = -1;
            m->nbush++;
            memset(seen, 0, sizeof seen);
            start = r->line;
            continue;
        }
        if (k < 0)
            return stance_textline_fail(r, "\"%s\" before the first bushing line", kw);
        if (!strcmp(kw, "frame1")) j = BL_FRAME1;
        else if (!strcmp(kw, "frame2")) j = BL_FRAME2;
        else if (!strcmp(kw, "stiffness")) j = BL_STIFFNESS;
        else if (!strcmp(kw, "damping")) j = BL_DAMPING;
        else if (!strcmp(kw, "expression")) {
            if (m->bush_type[k] != STANCE_BUSH_EXPRESSION)
                return stance_textline_fail(r, "expression: bushing %s is linear (its law is stiffness and damping)",
                                      m->bush_name[k]);
            if (parse_bushing_expr(r, m, k, seen)) return -1;
            continue;
        } else
            return stance_textline_fail(r, "unknown keyword \"%s\" (expected bushing, frame1, frame2, "
                                  "stiffness, damping or expression)", kw);
        if (seen[j]) return stance_textline_fail(r, "%s: duplicate line (first on line %d)", kw, seen[j]);
        if (j == BL_FRAME2 && !seen[BL_FRAME1])
            return stance_textline_fail(r, "frame2 before frame1");
        if (j == BL_STIFFNESS && m->bush_type[k] != STANCE_BUSH_LINEAR)
            return stance_textline_fail(r, "stiffness: bushing %s is an expression bushing (its law is the "
                                  "expressions)", m->bush_name[k]);
        if (j <= BL_FRAME2 ? parse_bushing_frame(r, m, k, j)
                           : parse_bushing_six(r, j == BL_STIFFNESS ? m->bush_k[k] : m->bush_c[k]))
            return -1;
        seen[j] = r->line;
    }
    if (rc < 0) return -1;
    if (k >= 0 && bushing_done(r, m, k, seen, start)) return -1;
    return 0;
}

typedef int (*parse_fn)(stance_textline_reader *r, stance_model *m);

stance_model *stance_model_load(const char *dir, char *err, size_t errlen)
{
    static const char *const file[9] = { "model.txt", "bodies.txt", "functions.txt",
                                         "joints.txt", "wraps.txt", "muscles.txt", "limits.txt",
                                         "tendons.txt", "bushings.txt" };
    static const int optional[9] = { 0, 0, 1, 0, 1, 1, 1, 1, 1 };
    const parse_fn parse[9] = { parse_model_txt, parse_bodies, parse_functions, parse_joints,
                                parse_wraps, parse_muscles, parse_limits, parse_tendons,
                                parse_bushings };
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
    for (i = 0; i < 9; i++) {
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
