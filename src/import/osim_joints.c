/* stance — OpenSim import, the skeleton: functions of one variable, bodies, CustomJoints
 * (frames, coordinates, the six axes of the SpatialTransform) and CoordinateLimitForces
 * (src/import/osim_import.c has the entry point and the rules). */
#include "stance/base/error.h"
#include "stance/model/limit.h"
#include "stance/import/osim.h"
#include "import/osim_internal.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/xml.h"
#include "model/model_internal.h"

/* --------------------------------------------------------------- functions */

static int is_function_element(const char *name)
{
    return !strcmp(name, "Constant") || !strcmp(name, "LinearFunction") || !strcmp(name, "SimmSpline")
           || !strcmp(name, "NaturalCubicSpline") || !strcmp(name, "natCubicSpline")
           || !strcmp(name, "MultiplierFunction")
           || !strcmp(name, "GCVSpline") || !strcmp(name, "PiecewiseLinearFunction")
           || !strcmp(name, "PiecewiseConstantFunction") || !strcmp(name, "PolynomialFunction")
           || !strcmp(name, "StepFunction") || !strcmp(name, "Sine")
           || !strcmp(name, "ExpressionBasedFunction");
}

static int new_func(ctx *x, const stance_xml_node *n, const char *name, int type)
{
    stance_model *m = x->m;
    int f;
    if (m->nfunc >= STANCE_MAX_FUNC) return stance_osim_fail(x, n, "too many functions (max %d)",
                                                             STANCE_MAX_FUNC);
    if (name && strlen(name) >= STANCE_NAME_MAX)
        return stance_osim_fail(x, n, "function name '%s' is too long (max %d bytes)", name,
                                STANCE_NAME_MAX - 1);
    f = m->nfunc++;
    if (name) strcpy(m->func_name[f], name);
    else m->func_name[f][0] = '\0';
    m->func_type[f] = type;
    m->func_a[f] = m->func_b[f] = 0.0;
    m->func_base[f] = -1;
    m->func_knotadr[f] = 0;
    m->func_nknot[f] = 0;
    m->func_order[f] = 0;
    m->func_coefadr[f] = 0;
    m->func_ncoef[f] = 0;
    return f;
}

/* the one function element inside a <function> / <x_location> wrapper */
int stance_osim_wrapped_function(ctx *x, const stance_xml_node *w, const stance_xml_node **fn)
{
    const stance_xml_node *k;
    *fn = NULL;
    for (k = w->child; k; k = k->next) {
        if (!is_function_element(k->name)) return stance_osim_unsupported(x, k, w,
                                                                          "expected a function");
        if (*fn) return stance_osim_fail(x, k, "<%s> holds more than one function", w->name);
        *fn = k;
    }
    if (!*fn) return stance_osim_fail(x, w, "<%s> holds no function", w->name);
    return 0;
}

int stance_osim_constant_function(const stance_xml_node *fn)
{
    while (fn && !strcmp(fn->name, "MultiplierFunction")) {
        const stance_xml_node *k, *inner = NULL;
        for (k = fn->child; k; k = k->next)
            if (!strcmp(k->name, "function") || is_function_element(k->name)) inner = k;
        if (inner && !strcmp(inner->name, "function")) inner = inner->child;
        fn = inner;
    }
    return fn && !strcmp(fn->name, "Constant");
}

/* the knots <x> and <y> of a knotted function into knot_*: at least `least`, x
 * strictly increasing; *nx gets how many */
static int read_knots(ctx *x, const stance_xml_node *fn, const stance_xml_node *xs,
                      const stance_xml_node *ys, const char *name, int least, int *nx)
{
    stance_model *m = x->m;
    int ny = 0, room = STANCE_MAX_KNOT - m->nknot, k2;
    char a[160];
    if (stance_osim_need(x, fn, xs, "x") || stance_osim_need(x, fn, ys, "y")) return -1;
    if (stance_osim_get_vec(x, xs, &m->knot_x[m->nknot], room, nx)) return -1;
    if (stance_osim_get_vec(x, ys, &m->knot_y[m->nknot], room, &ny)) return -1;
    if (*nx != ny) return stance_osim_fail(x, fn, "%s: %d x values but %d y values",
                                           stance_osim_desc(fn, a, sizeof a), *nx, ny);
    if (*nx < least) return stance_osim_fail(x, fn, "%s: needs at least %d knots, got %d",
                                             stance_osim_desc(fn, a, sizeof a), least, *nx);
    for (k2 = 1; k2 < *nx; k2++)
        if (!(m->knot_x[m->nknot + k2] > m->knot_x[m->nknot + k2 - 1]))
            return stance_osim_fail(x, xs, "%s (function %s): <x> must be strictly increasing (value %d: "
                        "%.17g after %.17g)", stance_osim_desc(fn, a, sizeof a), name ? name : "?", k2 + 1,
                        m->knot_x[m->nknot + k2],
                        m->knot_x[m->nknot + k2 - 1]);
    return 0;
}

/* SimmSpline (NaturalCubicSpline and natCubicSpline are OpenSim's old names for it),
 * PiecewiseLinearFunction, PiecewiseConstantFunction: <x>, <y> */
static int read_knotted(ctx *x, const stance_xml_node *fn, const char *name, int type)
{
    stance_model *m = x->m;
    const stance_xml_node *k, *xs = NULL, *ys = NULL;
    int nx = 0, f;
    for (k = fn->child; k; k = k->next) {
        if (!strcmp(k->name, "x")) { if (stance_osim_dup(x, k, xs)) return -1; xs = k; }
        else if (!strcmp(k->name, "y")) { if (stance_osim_dup(x, k, ys)) return -1; ys = k; }
        else return stance_osim_unsupported(x, k, fn, NULL);
    }
    if (read_knots(x, fn, xs, ys, name, type == STANCE_FN_SIMM_SPLINE ? 2 : 1, &nx)) return -1;
    f = new_func(x, fn, name, type);
    if (f < 0) return -1;
    m->func_knotadr[f] = m->nknot;
    m->func_nknot[f] = nx;
    m->nknot += nx;
    return f;
}

/* GCVSpline: half_order, x, y; error_variance must be 0 (OpenSim's default: the
 * spline through the knots). OpenSim fits the spline anew with unit weights when it
 * builds it, so <weights> and <coefficients> do not matter and are ignored. */
static int read_gcv(ctx *x, const stance_xml_node *fn, const char *name)
{
    stance_model *m = x->m;
    const stance_xml_node *k, *xs = NULL, *ys = NULL, *ho = NULL, *ev = NULL, *wt = NULL, *co = NULL;
    double h = 0.0, var = 0.0;
    int nx = 0, f;
    char a[160];
    for (k = fn->child; k; k = k->next) {
        if (!strcmp(k->name, "x")) { if (stance_osim_dup(x, k, xs)) return -1; xs = k; }
        else if (!strcmp(k->name, "y")) { if (stance_osim_dup(x, k, ys)) return -1; ys = k; }
        else if (!strcmp(k->name, "half_order")) { if (stance_osim_dup(x, k, ho)) return -1; ho = k; }
        else if (!strcmp(k->name, "error_variance")) { if (stance_osim_dup(x, k, ev)) return -1; ev = k; }
        else if (!strcmp(k->name, "weights")) { if (stance_osim_dup(x, k, wt)) return -1; wt = k; }
        else if (!strcmp(k->name, "coefficients")) { if (stance_osim_dup(x, k, co)) return -1; co = k; }
        else return stance_osim_unsupported(x, k, fn, NULL);
    }
    if (stance_osim_need(x, fn, ho, "half_order")) return -1;
    if (stance_osim_get_nums(x, ho, &h, 1)) return -1;
    if (!(h >= 1 && h <= STANCE_GCV_MAX_HALF_ORDER && h == (int)h))
        return stance_osim_fail(x, ho, "%s: <half_order>: expected an integer 1 to %d, got %.17g",
                                stance_osim_desc(fn, a, sizeof a), STANCE_GCV_MAX_HALF_ORDER, h);
    if (ev && stance_osim_get_nums(x, ev, &var, 1)) return -1;
    if (var != 0.0)
        return stance_osim_fail(x, ev, "%s: <error_variance> %.17g: only 0 is supported (the spline "
                                "through the knots; a smoothing GCV fit is not)",
                                stance_osim_desc(fn, a, sizeof a), var);
    if (read_knots(x, fn, xs, ys, name, 2 * (int)h, &nx)) return -1;
    f = new_func(x, fn, name, STANCE_FN_GCV_SPLINE);
    if (f < 0) return -1;
    m->func_knotadr[f] = m->nknot;
    m->func_nknot[f] = nx;
    m->func_order[f] = (int)h;
    m->nknot += nx;
    return f;
}

/* PolynomialFunction: <coefficients>, highest power first */
static int read_polynomial(ctx *x, const stance_xml_node *fn, const char *name)
{
    stance_model *m = x->m;
    const stance_xml_node *k, *c = NULL;
    int n = 0, f;
    char a[160];
    for (k = fn->child; k; k = k->next) {
        if (!strcmp(k->name, "coefficients")) { if (stance_osim_dup(x, k, c)) return -1; c = k; }
        else return stance_osim_unsupported(x, k, fn, NULL);
    }
    if (stance_osim_need(x, fn, c, "coefficients")) return -1;
    if (stance_osim_get_vec(x, c, &m->fcoef[m->nfcoef], STANCE_MAX_FCOEF - m->nfcoef, &n)) return -1;
    if (n < 1) return stance_osim_fail(x, c, "%s: <coefficients>: expected at least one number",
                                       stance_osim_desc(fn, a, sizeof a));
    f = new_func(x, fn, name, STANCE_FN_POLYNOMIAL);
    if (f < 0) return -1;
    m->func_coefadr[f] = m->nfcoef;
    m->func_ncoef[f] = n;
    m->nfcoef += n;
    return f;
}

/* Read a function element into the model. `name`: the name it gets if it must be
 * named (all but constants and lines, which only get it if named != 0).
 * Returns the function index or -1. */
int stance_osim_read_function(ctx *x, const stance_xml_node *fn, const char *name, int named)
{
    stance_model *m = x->m;
    const stance_xml_node *k;
    char a[160];
    int f;
    if (!strcmp(fn->name, "Constant")) {
        const stance_xml_node *v = NULL;
        for (k = fn->child; k; k = k->next) {
            if (!strcmp(k->name, "value")) { if (stance_osim_dup(x, k, v)) return -1; v = k; }
            else return stance_osim_unsupported(x, k, fn, NULL);
        }
        if (stance_osim_need(x, fn, v, "value")) return -1;
        f = new_func(x, fn, named ? name : NULL, STANCE_FN_CONSTANT);
        if (f < 0) return -1;
        if (stance_osim_get_nums(x, v, &m->func_a[f], 1)) return -1;
        return f;
    }
    if (!strcmp(fn->name, "LinearFunction")) {
        const stance_xml_node *c = NULL;
        double ab[2];
        for (k = fn->child; k; k = k->next) {
            if (!strcmp(k->name, "coefficients")) { if (stance_osim_dup(x, k, c)) return -1; c = k; }
            else return stance_osim_unsupported(x, k, fn, NULL);
        }
        if (stance_osim_need(x, fn, c, "coefficients")) return -1;
        if (stance_osim_get_nums(x, c, ab, 2)) return -1;
        f = new_func(x, fn, named ? name : NULL, STANCE_FN_LINEAR);
        if (f < 0) return -1;
        m->func_a[f] = ab[0];
        m->func_b[f] = ab[1];
        return f;
    }
    if (!strcmp(fn->name, "SimmSpline") || !strcmp(fn->name, "NaturalCubicSpline")
        || !strcmp(fn->name, "natCubicSpline"))
        return read_knotted(x, fn, name, STANCE_FN_SIMM_SPLINE);
    if (!strcmp(fn->name, "PiecewiseLinearFunction"))
        return read_knotted(x, fn, name, STANCE_FN_PIECEWISE_LINEAR);
    if (!strcmp(fn->name, "PiecewiseConstantFunction"))
        return read_knotted(x, fn, name, STANCE_FN_PIECEWISE_CONSTANT);
    if (!strcmp(fn->name, "PolynomialFunction")) return read_polynomial(x, fn, name);
    if (!strcmp(fn->name, "GCVSpline")) return read_gcv(x, fn, name);
    if (!strcmp(fn->name, "MultiplierFunction")) {
        const stance_xml_node *inner = NULL, *scale = NULL, *innerfn = NULL;
        char base[STANCE_NAME_MAX + 8];
        double s;
        int b;
        for (k = fn->child; k; k = k->next) {
            if (!strcmp(k->name, "scale")) { if (stance_osim_dup(x, k, scale)) return -1; scale = k; }
            else if (!strcmp(k->name, "function") || is_function_element(k->name)) {
                if (inner) return stance_osim_fail(x, k, "%s holds more than one function",
                                                   stance_osim_desc(fn, a, sizeof a));
                inner = k;
            } else return stance_osim_unsupported(x, k, fn, NULL);
        }
        if (stance_osim_need(x, fn, scale, "scale")) return -1;
        if (!inner) return stance_osim_fail(x, fn, "%s: missing the function it scales",
                                            stance_osim_desc(fn, a, sizeof a));
        if (stance_osim_get_nums(x, scale, &s, 1)) return -1;
        if (!strcmp(inner->name, "function")) {
            if (stance_osim_wrapped_function(x, inner, &innerfn)) return -1;
        } else innerfn = inner;
        snprintf(base, sizeof base, "%s.base", name);
        b = stance_osim_read_function(x, innerfn, base, 1);   /* defined before the multiplier */
        if (b < 0) return -1;
        f = new_func(x, fn, name, STANCE_FN_MULTIPLIER);
        if (f < 0) return -1;
        m->func_a[f] = s;
        m->func_base[f] = b;
        return f;
    }
    return stance_osim_fail(x, fn, "unsupported function type %s (supported: Constant, LinearFunction, "
                       "SimmSpline, NaturalCubicSpline, PiecewiseLinearFunction, "
                       "PiecewiseConstantFunction, PolynomialFunction, MultiplierFunction, "
                       "GCVSpline)", stance_osim_desc(fn, a, sizeof a));
}

/* ------------------------------------------------------------------ bodies */

int stance_osim_body_from_path(ctx *x, const stance_xml_node *n, int *fidx)
{
    char w[STANCE_NAME_MAX + 16];
    int i;
    if (stance_osim_get_word(x, n, w, sizeof w)) return -1;
    if (!strcmp(w, "/ground")) { *fidx = -1; return 0; }
    if (!strncmp(w, "/bodyset/", 9)) {
        for (i = 0; i < x->nfb; i++)
            if (!strcmp(x->fbody_name[i], w + 9)) { *fidx = i; return 0; }
        if (x->floor_body && !strcmp(w + 9, "platform"))
            return stance_osim_fail(x, n, "<%s>: body 'platform' is the floor, which the import leaves out "
                                    "(the engine's own floor; params/README.md)", n->name);
        return stance_osim_fail(x, n, "<%s>: no body '%s' in the BodySet", n->name, w + 9);
    }
    return stance_osim_fail(x, n, "<%s>: expected /ground or /bodyset/NAME, got '%s'", n->name, w);
}

/* OpenSim 3 writes the inertia as six elements, in the order of OpenSim 4's <inertia> */
static const char *const inertia3[6] = { "inertia_xx", "inertia_yy", "inertia_zz",
                                         "inertia_xy", "inertia_xz", "inertia_yz" };

/* a positive definite inertia whose principal moments violate the triangle inequality
 * (no rigid body has one) is kept as the file has it, as OpenSim keeps it, with a note */
static void note_inertia(ctx *x, const stance_xml_node *n, const char *body, const double I[6])
{
    if (stance_inertia_problem(I) || stance_inertia_physical(I)) return;   /* the model check's, or fine */
    stance_osim_note(x, n, "body '%s': inertia %.15g %.15g %.15g %.15g %.15g %.15g (xx yy zz xy xz yz): "
                     "its principal moments violate the triangle inequality; kept as OpenSim keeps it",
                     body, I[0], I[1], I[2], I[3], I[4], I[5]);
}

int stance_osim_read_body(ctx *x, const stance_xml_node *bn, int b)
{
    stance_model *m = x->m;
    const stance_xml_node *k, *mass = NULL, *com = NULL, *in = NULL, *in3[6] = { 0 };
    int i;
    for (k = bn->child; k; k = k->next) {
        if (!strcmp(k->name, "mass")) { if (stance_osim_dup(x, k, mass)) return -1; mass = k; }
        else if (!strcmp(k->name, "mass_center")) { if (stance_osim_dup(x, k, com)) return -1; com = k; }
        else if (!x->v3 && !strcmp(k->name, "inertia")) { if (stance_osim_dup(x, k, in)) return -1; in = k; }
        else if (!strcmp(k->name, "WrapObjectSet")) { if (stance_osim_read_wrap_set(x, k, b)) return -1; }
        else if (x->v3 && !strcmp(k->name, "Joint")) continue;   /* read by scan_joint3 */
        else if (x->v3 && !strncmp(k->name, "inertia_", 8)) {
            for (i = 0; i < 6; i++)
                if (!strcmp(k->name, inertia3[i])) break;
            if (i == 6) return stance_osim_unsupported(x, k, bn, NULL);
            if (stance_osim_dup(x, k, in3[i])) return -1;
            in3[i] = k;
        } else if (stance_osim_frame_child(x, k, bn)) return -1;
    }
    if (stance_osim_need(x, bn, mass, "mass") || stance_osim_need(x, bn, com, "mass_center")) return -1;
    if (!x->v3 && stance_osim_need(x, bn, in, "inertia")) return -1;
    for (i = 0; x->v3 && i < 6; i++)
        if (stance_osim_need(x, bn, in3[i], inertia3[i])) return -1;
    strcpy(m->body_name[b], stance_xml_attr_get(bn, "name"));
    if (stance_osim_get_nums(x, mass, &m->body_mass[b], 1)) return -1;
    if (!(m->body_mass[b] > 0))
        return stance_osim_fail(x, mass, "<mass>: expected a value > 0, got %.17g",
                                m->body_mass[b]);
    if (stance_osim_get_nums(x, com, m->body_com[b], 3)) return -1;
    if (!x->v3) {
        if (stance_osim_get_nums(x, in, m->body_inertia[b], 6)) return -1;
    } else
        for (i = 0; i < 6; i++)
            if (stance_osim_get_nums(x, in3[i], &m->body_inertia[b][i], 1)) return -1;
    note_inertia(x, x->v3 ? in3[0] : in, m->body_name[b], m->body_inertia[b]);
    return 0;
}

/* ------------------------------------------------------------------ joints */

int stance_osim_resolve_frame(ctx *x, const stance_xml_node *jn, const stance_xml_node *sock,
                              const stance_xml_node *frames, int *fidx, double pos[3], double ori[3])
{
    char w[128];
    const stance_xml_node *f, *k;
    if (stance_osim_get_word(x, sock, w, sizeof w)) return -1;
    pos[0] = pos[1] = pos[2] = ori[0] = ori[1] = ori[2] = 0.0;
    for (f = frames ? frames->child : NULL; f; f = f->next) {
        const char *nm = stance_xml_attr_get(f, "name");
        const stance_xml_node *sp = NULL, *tr = NULL, *orn = NULL;
        if (!nm || strcmp(nm, w)) continue;
        for (k = f->child; k; k = k->next) {
            if (!strcmp(k->name, "socket_parent")) { if (stance_osim_dup(x, k, sp)) return -1; sp = k; }
            else if (!strcmp(k->name, "translation")) { if (stance_osim_dup(x, k, tr)) return -1; tr = k; }
            else if (!strcmp(k->name, "orientation")) { if (stance_osim_dup(x, k, orn)) return -1; orn = k; }
            else if (stance_osim_frame_child(x, k, f)) return -1;
        }
        if (stance_osim_need(x, f, sp, "socket_parent")) return -1;
        if (stance_osim_body_from_path(x, sp, fidx)) return -1;
        if (tr && stance_osim_get_nums(x, tr, pos, 3)) return -1;
        if (orn && stance_osim_get_nums(x, orn, ori, 3)) return -1;
        return 0;
    }
    if (!strcmp(w, "/ground") || !strncmp(w, "/bodyset/", 9)) return stance_osim_body_from_path(x,
            sock, fidx);
    {
        char a[160];
        return stance_osim_fail(x, sock, "%s: frame '%s' is neither one of its <frames> nor /ground or "
                             "/bodyset/NAME", stance_osim_desc(jn, a, sizeof a), w);
    }
}

/* first pass over a joint: its child body, parent body and frames */
int stance_osim_scan_joint(ctx *x, const stance_xml_node *jn)
{
    const stance_xml_node *k, *ps = NULL, *cs = NULL, *frames = NULL;
    int parent, child;
    double pp[3], po[3], cp[3], co[3];
    char a[160];
    for (k = jn->child; k; k = k->next) {
        if (!strcmp(k->name, "socket_parent_frame")) { if (stance_osim_dup(x, k, ps)) return -1; ps = k; }
        else if (!strcmp(k->name, "socket_child_frame")) { if (stance_osim_dup(x, k, cs)) return -1; cs = k; }
        else if (!strcmp(k->name, "frames")) {
            const stance_xml_node *f;
            if (stance_osim_dup(x, k, frames)) return -1;
            frames = k;
            for (f = k->child; f; f = f->next)
                if (strcmp(f->name, "PhysicalOffsetFrame"))
                    return stance_osim_unsupported(x, f, k,
                                                   "only PhysicalOffsetFrame is supported");
        }
    }
    if (stance_osim_need(x, jn, ps, "socket_parent_frame") || stance_osim_need(x, jn, cs, "socket_child_frame")) return -1;
    if (stance_osim_resolve_frame(x, jn, ps, frames, &parent, pp, po)) return -1;
    if (stance_osim_resolve_frame(x, jn, cs, frames, &child, cp, co)) return -1;
    if (child < 0) return stance_osim_fail(x, cs, "%s: the child frame is on ground (reversed joints are not supported)",
                               stance_osim_desc(jn, a, sizeof a));
    if (child == parent) return stance_osim_fail(x, cs, "%s: parent and child are the same body",
                                                 stance_osim_desc(jn, a, sizeof a));
    if (x->fjoint[child])
        return stance_osim_fail(x, jn, "%s: body '%s' is already the child of the joint at line %d (closed loops are "
                           "not supported)", stance_osim_desc(jn, a, sizeof a), x->fbody_name[child], x->fjoint[child]->line);
    x->fjoint[child] = jn;
    x->fparent[child] = parent;
    memcpy(x->fppos[child], pp, sizeof pp);
    memcpy(x->fpori[child], po, sizeof po);
    memcpy(x->fcpos[child], cp, sizeof cp);
    memcpy(x->fcori[child], co, sizeof co);
    return 0;
}

int stance_osim_scan_joint3(ctx *x, const stance_xml_node *jn, int child)
{
    static const char *const props[4] = { "location_in_parent", "orientation_in_parent", "location",
                                          "orientation" };
    const stance_xml_node *k, *pb = NULL, *pr[4] = { 0 };
    double v[4][3];
    char w[STANCE_NAME_MAX + 16], a[160];
    int parent = -2, i;
    for (k = jn->child; k; k = k->next) {
        if (!strcmp(k->name, "parent_body")) { if (stance_osim_dup(x, k, pb)) return -1; pb = k; continue; }
        for (i = 0; i < 4; i++)
            if (!strcmp(k->name, props[i])) {
                if (stance_osim_dup(x, k, pr[i])) return -1;
                pr[i] = k;
            }
    }
    if (stance_osim_need(x, jn, pb, "parent_body")) return -1;
    if (stance_osim_get_word(x, pb, w, sizeof w)) return -1;
    if (!strcmp(w, "ground")) parent = -1;
    for (i = 0; i < x->nfb && parent == -2; i++)
        if (!strcmp(x->fbody_name[i], w)) parent = i;
    if (parent == -2) return stance_osim_fail(x, pb, "%s: <parent_body>: no body '%s' in the BodySet",
                                              stance_osim_desc(jn, a, sizeof a), w);
    if (parent == child) return stance_osim_fail(x, pb, "%s: parent and child are the same body",
                                                 stance_osim_desc(jn, a, sizeof a));
    /* absent: zero, OpenSim's default */
    for (i = 0; i < 4; i++) {
        v[i][0] = v[i][1] = v[i][2] = 0.0;
        if (pr[i] && stance_osim_get_nums(x, pr[i], v[i], 3)) return -1;
    }
    x->fjoint[child] = jn;
    x->fparent[child] = parent;
    memcpy(x->fppos[child], v[0], sizeof v[0]);
    memcpy(x->fpori[child], v[1], sizeof v[1]);
    memcpy(x->fcpos[child], v[2], sizeof v[2]);
    memcpy(x->fcori[child], v[3], sizeof v[3]);
    return 0;
}

/* only white space */
static int is_blank(const char *s)
{
    for (; *s; s++)
        if (*s != ' ' && *s != '\t' && *s != '\n' && *s != '\r') return 0;
    return 1;
}

int stance_osim_read_coordinate(ctx *x, const stance_xml_node *cn, int b)
{
    stance_model *m = x->m;
    const stance_xml_node *k, *dv = NULL, *ds = NULL, *rg = NULL, *lk = NULL;
    const char *name = stance_xml_attr_get(cn, "name");
    int c, i, locked = 0;
    char a[160];
    if (stance_osim_check_name(x, cn, name, "coordinate")) return -1;
    for (i = 0; i < m->ncoord; i++)
        if (!strcmp(m->coord_name[i], name)) return stance_osim_fail(x, cn,
                "duplicate coordinate name '%s'", name);
    if (m->ncoord >= STANCE_MAX_COORD) return stance_osim_fail(x, cn,
            "too many coordinates (max %d)", STANCE_MAX_COORD);
    for (k = cn->child; k; k = k->next) {
        if (!strcmp(k->name, "default_value")) { if (stance_osim_dup(x, k, dv)) return -1; dv = k; }
        else if (!strcmp(k->name, "default_speed_value")) { if (stance_osim_dup(x, k, ds)) return -1; ds = k; }
        else if (!strcmp(k->name, "range")) { if (stance_osim_dup(x, k, rg)) return -1; rg = k; }
        else if (!strcmp(k->name, "locked")) { if (stance_osim_dup(x, k, lk)) return -1; lk = k; }
        else if (x->v3 && !strcmp(k->name, "motion_type")) {
            /* OpenSim 4 derives it from the axes, as stance does (the motion type rule) */
            char w[32];
            if (stance_osim_get_word(x, k, w, sizeof w)) return -1;
            if (strcmp(w, "rotational") && strcmp(w, "translational") && strcmp(w, "coupled"))
                return stance_osim_fail(x, k, "%s: <motion_type>: expected rotational, translational or "
                                        "coupled, got '%s'", stance_osim_desc(cn, a, sizeof a), w);
        } else if (!strcmp(k->name, "clamped") || !strcmp(k->name, "is_free_to_satisfy_constraints")) {
            /* clamped limits values set through the API, not the dynamics; the other
             * only matters with constraints, which are rejected */
            int v;
            if (stance_osim_get_bool(x, k, &v)) return -1;
        } else if (!strcmp(k->name, "prescribed_function")) {
            if (k->child || !is_blank(k->text))
                return stance_osim_unsupported(x, k, cn, "prescribed motion is not supported");
        } else if (!strcmp(k->name, "prescribed")) {
            int v;
            if (stance_osim_get_bool(x, k, &v)) return -1;
            if (v) return stance_osim_fail(x, k, "%s: prescribed motion is not supported",
                                           stance_osim_desc(cn, a, sizeof a));
        } else return stance_osim_unsupported(x, k, cn, NULL);
    }
    if (stance_osim_need(x, cn, rg, "range")) return -1;
    c = m->ncoord++;
    strcpy(m->coord_name[c], name);
    m->coord_joint[c] = b;
    m->coord_type[c] = STANCE_COORD_ROTATIONAL;
    m->coord_default[c] = 0.0;           /* OpenSim's defaults when absent */
    m->coord_default_speed[c] = 0.0;
    if (dv && stance_osim_get_nums(x, dv, &m->coord_default[c], 1)) return -1;
    if (ds && stance_osim_get_nums(x, ds, &m->coord_default_speed[c], 1)) return -1;
    if (stance_osim_get_nums(x, rg, m->coord_range[c], 2)) return -1;
    if (m->coord_range[c][0] > m->coord_range[c][1])
        return stance_osim_fail(x, rg, "%s: range minimum %g > maximum %g", stance_osim_desc(cn, a, sizeof a), m->coord_range[c][0],
                    m->coord_range[c][1]);
    if (lk && stance_osim_get_bool(x, lk, &locked)) return -1;
    m->coord_locked[c] = locked;
    m->coord_lock_value[c] = m->coord_default[c];
    m->coord_dof[c] = -1;
    return 0;
}

double stance_osim_unit_axis(const double v[3], double out[3])
{
    double norm = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    int i;
    if (norm > 0.0)
        for (i = 0; i < 3; i++) out[i] = v[i] / norm;
    return norm;
}

static const char *const axis_names[6] = { "rotation1", "rotation2", "rotation3",
                                           "translation1", "translation2", "translation3" };

static int read_axis(ctx *x, const stance_xml_node *ta, const char *jname, int b, int first_coord, int k6)
{
    stance_model *m = x->m;
    const stance_xml_node *k, *co = NULL, *ax = NULL, *fn = NULL;
    char cname[128], fname[STANCE_NAME_MAX + 16], a[160];
    double v[3], norm;
    int c = -1, f, i;
    for (k = ta->child; k; k = k->next) {
        if (!strcmp(k->name, "coordinates")) { if (stance_osim_dup(x, k, co)) return -1; co = k; }
        else if (!strcmp(k->name, "axis")) { if (stance_osim_dup(x, k, ax)) return -1; ax = k; }
        else if (!strcmp(k->name, "function") || is_function_element(k->name)) {
            if (fn) return stance_osim_fail(x, k, "%s has more than one function",
                                            stance_osim_desc(ta, a, sizeof a));
            fn = k;
        } else return stance_osim_unsupported(x, k, ta, NULL);
    }
    if (stance_osim_need(x, ta, ax, "axis")) return -1;
    if (stance_osim_get_nums(x, ax, v, 3)) return -1;
    norm = stance_osim_unit_axis(v, m->jnt_axis[b][k6]);
    if (!(norm > 0.0)) return stance_osim_fail(x, ax, "%s of joint %s: the axis is zero",
                                               stance_osim_desc(ta, a, sizeof a), jname);
    cname[0] = '\0';
    if (co) {
        const char *s = co->text;
        int nwords = 0, in = 0;
        for (; *s; s++) {
            int sp = (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r');
            if (!sp && !in) nwords++;
            in = !sp;
        }
        if (nwords > 1)
            return stance_osim_fail(x, co, "%s of joint %s: an axis driven by several coordinates is not supported",
                        stance_osim_desc(ta, a, sizeof a), jname);
        if (nwords == 1) {
            if (stance_osim_get_word(x, co, cname, sizeof cname)) return -1;
            for (i = first_coord; i < m->ncoord; i++)
                if (!strcmp(m->coord_name[i], cname)) c = i;
            if (c < 0) return stance_osim_fail(x, co, "%s of joint %s: '%s' is not a coordinate of this joint",
                                   stance_osim_desc(ta, a, sizeof a), jname, cname);
        }
    }
    m->jnt_axis_coord[b][k6] = c;
    snprintf(fname, sizeof fname, "%s.%s", jname, axis_names[k6]);
    if (fn && !strcmp(fn->name, "function")) {
        if (stance_osim_wrapped_function(x, fn, &fn)) return -1;
    }
    if (c < 0) {
        /* an axis without a coordinate contributes a constant (0 if no function) */
        if (fn && !stance_osim_constant_function(fn))
            return stance_osim_fail(x, fn, "%s of joint %s: an axis without a coordinate must have a Constant function "
                               "(or a MultiplierFunction of one), got <%s>", stance_osim_desc(ta, a, sizeof a),
                               jname, fn->name);
        f = -1;   /* identically 0 (as the loader reads `axis ... - constant 0`) */
        if (fn) {
            f = stance_osim_read_function(x, fn, fname, 0);
            if (f >= 0 && m->func_type[f] == STANCE_FN_CONSTANT && m->func_a[f] == 0.0
                && f == m->nfunc - 1) {
                m->nfunc--;
                f = -1;
            }
        }
        m->jnt_axis_func[b][k6] = f;
        return 0;
    } else if (!fn) {
        f = new_func(x, ta, NULL, STANCE_FN_LINEAR);   /* OpenSim: identity */
        if (f >= 0) { m->func_a[f] = 1.0; m->func_b[f] = 0.0; }
    } else
        f = stance_osim_read_function(x, fn, fname, 0);
    if (f < 0) return -1;
    m->jnt_axis_func[b][k6] = f;
    return 0;
}

int stance_osim_joint_child3(ctx *x, const stance_xml_node *k, const stance_xml_node **cset,
                             const stance_xml_node **objs)
{
    const stance_xml_node *o;
    if (!strcmp(k->name, "parent_body") || !strcmp(k->name, "location_in_parent")
        || !strcmp(k->name, "orientation_in_parent") || !strcmp(k->name, "location")
        || !strcmp(k->name, "orientation"))
        return 1;
    if (strcmp(k->name, "CoordinateSet")) return 0;
    if (stance_osim_dup(x, k, *cset)) return -1;
    *cset = k;
    for (o = k->child; o; o = o->next) {
        if (!strcmp(o->name, "groups")) continue;
        if (strcmp(o->name, "objects")) return stance_osim_unsupported(x, o, k, NULL);
        if (stance_osim_dup(x, o, *objs)) return -1;
        *objs = o;
    }
    return 1;
}

int stance_osim_joint_child(ctx *x, const stance_xml_node *k, const stance_xml_node *jn,
                            const stance_xml_node **cset, const stance_xml_node **coords)
{
    char a[160];
    int r3 = x->v3 ? stance_osim_joint_child3(x, k, cset, coords) : 0;
    if (r3) return r3 < 0 ? -1 : 1;    /* frames (read by the 3.x scan) or the CoordinateSet */
    if ((!x->v3 && (!strcmp(k->name, "socket_parent_frame") || !strcmp(k->name, "socket_child_frame")
                    || !strcmp(k->name, "frames")))
        || stance_osim_is_display(k->name))
        return 1;                      /* read by the joint's scan */
    if (!x->v3 && !strcmp(k->name, "coordinates")) {
        if (stance_osim_dup(x, k, *coords)) return -1;
        *coords = k;
        return 1;
    }
    if (!strcmp(k->name, "reverse")) {
        int v;
        if (stance_osim_get_bool(x, k, &v)) return -1;
        if (v) return stance_osim_fail(x, k, "%s: reversed joints are not supported",
                                       stance_osim_desc(jn, a, sizeof a));
        return 1;
    }
    if (!strcmp(k->name, "components")) return stance_osim_components_empty(x, k) ? -1 : 1;
    return 0;
}

int stance_osim_read_joint(ctx *x, const stance_xml_node *jn, int b)
{
    stance_model *m = x->m;
    const stance_xml_node *k, *coords = NULL, *cset = NULL, *st = NULL, *axes[6] = { 0 };
    const char *jname = stance_xml_attr_get(jn, "name");
    int first = m->ncoord, i, c;
    char a[160];
    if (strcmp(jn->name, "CustomJoint")) return stance_osim_read_pin_joint(x, jn, b);   /* osim_pin.c */
    if (stance_osim_check_name(x, jn, jname, "joint")) return -1;
    for (i = 1; i < b; i++)
        if (!strcmp(m->jnt_name[i], jname)) return stance_osim_fail(x, jn,
                "duplicate joint name '%s'", jname);
    strcpy(m->jnt_name[b], jname);
    for (k = jn->child; k; k = k->next) {
        int r = stance_osim_joint_child(x, k, jn, &cset, &coords);
        if (r < 0) return -1;
        if (r) continue;
        if (!strcmp(k->name, "SpatialTransform")) { if (stance_osim_dup(x, k, st)) return -1; st = k; }
        else return stance_osim_unsupported(x, k, jn, NULL);
    }
    if (stance_osim_need(x, jn, st, "SpatialTransform")) return -1;
    if (coords)
        for (k = coords->child; k; k = k->next) {
            if (strcmp(k->name, "Coordinate")) return stance_osim_unsupported(x, k, coords, NULL);
            if (stance_osim_read_coordinate(x, k, b)) return -1;
        }
    for (k = st->child; k; k = k->next) {
        const char *an = stance_xml_attr_get(k, "name");
        if (strcmp(k->name, "TransformAxis")) return stance_osim_unsupported(x, k, st, NULL);
        for (i = 0; i < 6; i++)
            if (an && !strcmp(an, axis_names[i])) break;
        if (i == 6) return stance_osim_fail(x, k, "%s: expected TransformAxis rotation1..3 or translation1..3",
                                stance_osim_desc(k, a, sizeof a));
        if (axes[i]) return stance_osim_fail(x, k, "duplicate TransformAxis %s in joint %s (first at line %d)", an, jname,
                                 axes[i]->line);
        axes[i] = k;
    }
    for (i = 0; i < 6; i++) {
        if (!axes[i]) return stance_osim_fail(x, st, "joint %s: missing TransformAxis %s", jname,
                                              axis_names[i]);
        if (read_axis(x, axes[i], jname, b, first, i)) return -1;
    }
    /* motion type: translational iff the coordinate drives at least one axis and
     * only translation axes */
    for (c = first; c < m->ncoord; c++) {
        int nrot = 0, ntr = 0;
        for (i = 0; i < 6; i++)
            if (m->jnt_axis_coord[b][i] == c) { if (i < 3) nrot++; else ntr++; }
        m->coord_type[c] = (ntr > 0 && nrot == 0) ? STANCE_COORD_TRANSLATIONAL : STANCE_COORD_ROTATIONAL;
    }
    return 0;
}

/* ------------------------------------------------------ coordinate limits */

/* the seven properties a CoordinateLimitForce must set; after the coordinate, in the
 * order of a limits.txt line (LOWER UPPER K_LOWER K_UPPER DAMPING TRANSITION) */
static const char *const limit_props[7] = { "coordinate", "lower_limit", "upper_limit",
                                            "lower_stiffness", "upper_stiffness", "damping",
                                            "transition" };

/* Sort the children of a CoordinateLimitForce into prop[7]; *enabled = 0 if
 * isDisabled (OpenSim 3) is true or appliesForce (OpenSim 4) is false. */
static int scan_limit(ctx *x, const stance_xml_node *ln, const stance_xml_node *prop[7], int *enabled)
{
    const stance_xml_node *k, *dis = NULL, *app = NULL, *cde = NULL;
    int i, v;
    for (i = 0; i < 7; i++) prop[i] = NULL;
    *enabled = 1;
    for (k = ln->child; k; k = k->next) {
        for (i = 0; i < 7; i++)
            if (!strcmp(k->name, limit_props[i])) break;
        if (i < 7) {
            if (stance_osim_dup(x, k, prop[i])) return -1;
            prop[i] = k;
        } else if (!strcmp(k->name, "isDisabled")) {
            if (stance_osim_dup(x, k, dis) || stance_osim_get_bool(x, k, &v)) return -1;
            dis = k;
            if (v) *enabled = 0;
        } else if (!strcmp(k->name, "appliesForce")) {
            if (stance_osim_dup(x, k, app) || stance_osim_get_bool(x, k, &v)) return -1;
            app = k;
            if (!v) *enabled = 0;
        } else if (!strcmp(k->name, "compute_dissipation_energy")) {
            /* only adds a state that integrates the dissipated power: reporting */
            if (stance_osim_dup(x, k, cde) || stance_osim_get_bool(x, k, &v)) return -1;
            cde = k;
        } else
            return stance_osim_unsupported(x, k, ln, NULL);
    }
    return 0;
}

/* the limit's values v[6] (OpenSim units, file order of limits.txt), checked */
static int limit_values(ctx *x, const stance_xml_node *ln, const stance_xml_node *const prop[7], double v[6])
{
    char a[160];
    int i;
    for (i = 0; i < 6; i++)
        if (stance_osim_get_nums(x, prop[i + 1], &v[i], 1)) return -1;
    if (!(v[0] < v[1]))
        return stance_osim_fail(x, ln, "%s: expected lower_limit < upper_limit, got %.17g and %.17g", stance_osim_desc(ln, a, sizeof a),
                    v[0], v[1]);
    for (i = 2; i < 5; i++)
        if (!(v[i] >= 0.0))
            return stance_osim_fail(x, prop[i + 1], "%s: <%s>: expected a value >= 0, got %.17g", stance_osim_desc(ln, a, sizeof a),
                        limit_props[i + 1], v[i]);
    if (!(v[5] > 0.0))
        return stance_osim_fail(x, prop[6], "%s: <transition>: expected a value > 0, got %.17g",
                                stance_osim_desc(ln, a, sizeof a), v[5]);
    return 0;
}

/* One CoordinateLimitForce into the model's limits. A disabled one is skipped; one on
 * a locked coordinate (in the file or by --lock) is dropped: locking removes the degree
 * of freedom it acts on, so it cannot change the motion. */
int stance_osim_read_limit(ctx *x, const stance_xml_node *ln)
{
    stance_model *m = x->m;
    const stance_xml_node *prop[7];
    char cname[STANCE_NAME_MAX + 16], a[160];
    double v[6];
    int i, c, enabled, k = m->nlimit;
    if (scan_limit(x, ln, prop, &enabled)) return -1;
    if (!enabled) return 0;
    for (i = 0; i < 7; i++)
        if (stance_osim_need(x, ln, prop[i], limit_props[i])) return -1;
    if (stance_osim_get_word(x, prop[0], cname, sizeof cname)) return -1;
    c = stance_coord_index(m, cname);
    if (c < 0)
        return stance_osim_fail(x, prop[0], "%s: <coordinate>: expected a coordinate of the JointSet, got '%s'",
                    stance_osim_desc(ln, a, sizeof a), cname);
    if (limit_values(x, ln, prop, v)) return -1;
    if (m->coord_locked[c]) return 0;
    if (k >= STANCE_MAX_LIMIT)
        return stance_osim_fail(x, ln, "too many coordinate limits (max %d)", STANCE_MAX_LIMIT);
    strcpy(m->lim_name[k], stance_xml_attr_get(ln, "name"));
    stance_limit_set_opensim(m, k, c, v);
    m->nlimit++;
    return 0;
}
