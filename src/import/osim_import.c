/* stance — OpenSim 4.0 model import (see include/stance/import/osim.h and the "OpenSim
 * import rules" of params/README.md).
 *
 * Every element the importer walks through is either read, ignored by a rule
 * (display geometry, documentation, empty sets, analysis-only sets) or an error that
 * names the element and its line: nothing that changes the dynamics is dropped
 * silently. */
#include "stance/base/error.h"
#include "stance/model/limit.h"
#include "stance/import/osim.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/xml.h"

typedef struct {
    const char *file;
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
} ctx;

/* ------------------------------------------------------------------ messages */

static int fail(ctx *x, const stance_xml_node *n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    stance_err_vat(x->err, x->errlen, x->file, n ? n->line : 0, fmt, ap);
    va_end(ap);
    return -1;
}

/* `<Tag name="x">` or `<Tag>` into buf */
static const char *desc(const stance_xml_node *n, char *buf, size_t len)
{
    const char *nm = stance_xml_attr_get(n, "name");
    if (nm) snprintf(buf, len, "<%s name=\"%s\">", n->name, nm);
    else snprintf(buf, len, "<%s>", n->name);
    return buf;
}

static int unsupported(ctx *x, const stance_xml_node *k, const stance_xml_node *in, const char *why)
{
    char a[160], b[160];
    return fail(x, k, "unsupported element %s in %s%s%s", desc(k, a, sizeof a), desc(in, b, sizeof b),
                why ? ": " : "", why ? why : "");
}

/* --------------------------------------------------------------- text values */

static int is_blank(const char *s)
{
    for (; *s; s++)
        if (*s != ' ' && *s != '\t' && *s != '\n' && *s != '\r') return 0;
    return 1;
}

/* copy the trimmed text of n into buf (error if too long) */
static int get_word(ctx *x, const stance_xml_node *n, char *buf, size_t len)
{
    const char *s = n->text, *e;
    size_t k;
    while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r') s++;
    e = s + strlen(s);
    while (e > s && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\n' || e[-1] == '\r')) e--;
    k = (size_t)(e - s);
    if (k >= len) return fail(x, n, "<%s>: value too long (%lu bytes, max %lu)", n->name,
                              (unsigned long)k, (unsigned long)len - 1);
    memcpy(buf, s, k);
    buf[k] = '\0';
    return 0;
}

/* numbers of n's text into out (at most cap); *count gets how many */
static int get_vec(ctx *x, const stance_xml_node *n, double *out, int cap, int *count)
{
    const char *s = n->text;
    int k = 0;
    for (;;) {
        char *end;
        double v;
        while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r') s++;
        if (!*s) break;
        v = strtod(s, &end);
        if (end == s || (*end && *end != ' ' && *end != '\t' && *end != '\n' && *end != '\r')) {
            const char *t = s;
            while (*t && *t != ' ' && *t != '\t' && *t != '\n' && *t != '\r') t++;
            return fail(x, n, "<%s>: expected a number, got '%.*s'", n->name, (int)(t - s), s);
        }
        if (!isfinite(v)) return fail(x, n, "<%s>: number is not finite ('%.*s')", n->name, (int)(end - s), s);
        if (k >= cap) return fail(x, n, "<%s>: more than %d number%s", n->name, cap, cap == 1 ? "" : "s");
        out[k++] = v;
        s = end;
    }
    *count = k;
    return 0;
}

static int get_nums(ctx *x, const stance_xml_node *n, double *out, int want)
{
    double tmp[16];
    int got = 0, i;
    for (i = 0; i < want; i++) out[i] = 0.0;
    if (get_vec(x, n, tmp, 16, &got)) return -1;   /* want <= 6 here */
    if (got != want)
        return fail(x, n, "<%s>: expected %d number%s, got %d", n->name, want, want == 1 ? "" : "s", got);
    for (i = 0; i < want; i++) out[i] = tmp[i];
    return 0;
}

static int get_bool(ctx *x, const stance_xml_node *n, int *v)
{
    char w[16];
    if (get_word(x, n, w, sizeof w)) return fail(x, n, "<%s>: expected true or false", n->name);
    if (!strcmp(w, "true")) *v = 1;
    else if (!strcmp(w, "false")) *v = 0;
    else return fail(x, n, "<%s>: expected true or false, got '%s'", n->name, w);
    return 0;
}

/* names of the model: letters, digits, _ . - ; shorter than STANCE_NAME_MAX */
static int check_name(ctx *x, const stance_xml_node *n, const char *name, const char *what)
{
    const char *p;
    if (!name || !*name) return fail(x, n, "%s <%s> has no name attribute", what, n->name);
    if (strlen(name) >= STANCE_NAME_MAX)
        return fail(x, n, "%s name '%s' is too long (max %d bytes)", what, name, STANCE_NAME_MAX - 1);
    for (p = name; *p; p++) {
        char c = *p;
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_'
              || c == '.' || c == '-'))
            return fail(x, n, "%s name '%s': only letters, digits and _ . - are allowed", what, name);
    }
    return 0;
}

static int need(ctx *x, const stance_xml_node *parent, const stance_xml_node *k, const char *name)
{
    char a[160];
    if (!k) return fail(x, parent, "%s: missing <%s>", desc(parent, a, sizeof a), name);
    return 0;
}

static int dup(ctx *x, const stance_xml_node *k, const stance_xml_node *seen)
{
    char a[160];
    if (seen) return fail(x, k, "duplicate <%s> in %s (first at line %d)", k->name,
                          desc(k->parent, a, sizeof a), seen->line);
    return 0;
}

/* ---------------------------------------------------------- ignore rules */

/* display-only elements, ignored wherever they appear */
static int is_display(const char *name)
{
    return !strcmp(name, "FrameGeometry") || !strcmp(name, "attached_geometry")
           || !strcmp(name, "Appearance") || !strcmp(name, "VisibleObject");
}

/* the first object of a Set (<objects> child), NULL if the set is empty; error on
 * anything but <objects> and <groups> */
static int set_first(ctx *x, const stance_xml_node *set, const stance_xml_node **first)
{
    const stance_xml_node *k;
    *first = NULL;
    for (k = set->child; k; k = k->next) {
        if (!strcmp(k->name, "objects")) {
            if (k->child && !*first) *first = k->child;
        } else if (!strcmp(k->name, "groups")) {
            /* ObjectGroups only name subsets: no dynamics */
        } else
            return unsupported(x, k, set, NULL);
    }
    return 0;
}

/* a set that must be empty (WrapObjectSet, PathWrapSet, ConstraintSet, ...) */
static int set_empty(ctx *x, const stance_xml_node *set, const char *why)
{
    const stance_xml_node *first;
    if (set_first(x, set, &first)) return -1;
    if (first) return unsupported(x, first, set, why);
    return 0;
}

/* <components> (an OpenSim 4 list of subcomponents): must be empty */
static int components_empty(ctx *x, const stance_xml_node *n)
{
    if (n->child) return unsupported(x, n->child, n, "subcomponents are not supported");
    return 0;
}

/* --------------------------------------------------------------- functions */

static int is_function_element(const char *name)
{
    return !strcmp(name, "Constant") || !strcmp(name, "LinearFunction") || !strcmp(name, "SimmSpline")
           || !strcmp(name, "NaturalCubicSpline") || !strcmp(name, "MultiplierFunction")
           || !strcmp(name, "GCVSpline") || !strcmp(name, "PiecewiseLinearFunction")
           || !strcmp(name, "PiecewiseConstantFunction") || !strcmp(name, "PolynomialFunction")
           || !strcmp(name, "StepFunction") || !strcmp(name, "Sine")
           || !strcmp(name, "ExpressionBasedFunction");
}

static int new_func(ctx *x, const stance_xml_node *n, const char *name, int type)
{
    stance_model *m = x->m;
    int f;
    if (m->nfunc >= STANCE_MAX_FUNC) return fail(x, n, "too many functions (max %d)", STANCE_MAX_FUNC);
    if (name && strlen(name) >= STANCE_NAME_MAX)
        return fail(x, n, "function name '%s' is too long (max %d bytes)", name, STANCE_NAME_MAX - 1);
    f = m->nfunc++;
    if (name) strcpy(m->func_name[f], name);
    else m->func_name[f][0] = '\0';
    m->func_type[f] = type;
    m->func_a[f] = m->func_b[f] = 0.0;
    m->func_base[f] = -1;
    m->func_knotadr[f] = 0;
    m->func_nknot[f] = 0;
    return f;
}

/* the one function element inside a <function> / <x_location> wrapper */
static int wrapped_function(ctx *x, const stance_xml_node *w, const stance_xml_node **fn)
{
    const stance_xml_node *k;
    *fn = NULL;
    for (k = w->child; k; k = k->next) {
        if (!is_function_element(k->name)) return unsupported(x, k, w, "expected a function");
        if (*fn) return fail(x, k, "<%s> holds more than one function", w->name);
        *fn = k;
    }
    if (!*fn) return fail(x, w, "<%s> holds no function", w->name);
    return 0;
}

/* Read a function element into the model. `name`: the name it gets if it must be
 * named (splines and multipliers always, constants and lines only if named != 0).
 * Returns the function index or -1. */
static int read_function(ctx *x, const stance_xml_node *fn, const char *name, int named)
{
    stance_model *m = x->m;
    const stance_xml_node *k;
    char a[160];
    int f;
    if (!strcmp(fn->name, "Constant")) {
        const stance_xml_node *v = NULL;
        for (k = fn->child; k; k = k->next) {
            if (!strcmp(k->name, "value")) { if (dup(x, k, v)) return -1; v = k; }
            else return unsupported(x, k, fn, NULL);
        }
        if (need(x, fn, v, "value")) return -1;
        f = new_func(x, fn, named ? name : NULL, STANCE_FN_CONSTANT);
        if (f < 0) return -1;
        if (get_nums(x, v, &m->func_a[f], 1)) return -1;
        return f;
    }
    if (!strcmp(fn->name, "LinearFunction")) {
        const stance_xml_node *c = NULL;
        double ab[2];
        for (k = fn->child; k; k = k->next) {
            if (!strcmp(k->name, "coefficients")) { if (dup(x, k, c)) return -1; c = k; }
            else return unsupported(x, k, fn, NULL);
        }
        if (need(x, fn, c, "coefficients")) return -1;
        if (get_nums(x, c, ab, 2)) return -1;
        f = new_func(x, fn, named ? name : NULL, STANCE_FN_LINEAR);
        if (f < 0) return -1;
        m->func_a[f] = ab[0];
        m->func_b[f] = ab[1];
        return f;
    }
    if (!strcmp(fn->name, "SimmSpline") || !strcmp(fn->name, "NaturalCubicSpline")) {
        const stance_xml_node *xs = NULL, *ys = NULL;
        int nx = 0, ny = 0, room = STANCE_MAX_KNOT - m->nknot, k2;
        for (k = fn->child; k; k = k->next) {
            if (!strcmp(k->name, "x")) { if (dup(x, k, xs)) return -1; xs = k; }
            else if (!strcmp(k->name, "y")) { if (dup(x, k, ys)) return -1; ys = k; }
            else return unsupported(x, k, fn, NULL);
        }
        if (need(x, fn, xs, "x") || need(x, fn, ys, "y")) return -1;
        if (get_vec(x, xs, &m->knot_x[m->nknot], room, &nx)) return -1;
        if (get_vec(x, ys, &m->knot_y[m->nknot], room, &ny)) return -1;
        if (nx != ny) return fail(x, fn, "%s: %d x values but %d y values", desc(fn, a, sizeof a), nx, ny);
        if (nx < 2) return fail(x, fn, "%s: a spline needs at least 2 knots, got %d", desc(fn, a, sizeof a), nx);
        for (k2 = 1; k2 < nx; k2++)
            if (!(m->knot_x[m->nknot + k2] > m->knot_x[m->nknot + k2 - 1]))
                return fail(x, xs, "%s (function %s): <x> must be strictly increasing (value %d: "
                            "%.17g after %.17g)", desc(fn, a, sizeof a), name ? name : "?", k2 + 1,
                            m->knot_x[m->nknot + k2],
                            m->knot_x[m->nknot + k2 - 1]);
        f = new_func(x, fn, name, !strcmp(fn->name, "SimmSpline") ? STANCE_FN_SIMM_SPLINE
                                                                  : STANCE_FN_NATURAL_SPLINE);
        if (f < 0) return -1;
        m->func_knotadr[f] = m->nknot;
        m->func_nknot[f] = nx;
        m->nknot += nx;
        return f;
    }
    if (!strcmp(fn->name, "MultiplierFunction")) {
        const stance_xml_node *inner = NULL, *scale = NULL, *innerfn = NULL;
        char base[STANCE_NAME_MAX + 8];
        double s;
        int b;
        for (k = fn->child; k; k = k->next) {
            if (!strcmp(k->name, "scale")) { if (dup(x, k, scale)) return -1; scale = k; }
            else if (!strcmp(k->name, "function") || is_function_element(k->name)) {
                if (inner) return fail(x, k, "%s holds more than one function", desc(fn, a, sizeof a));
                inner = k;
            } else return unsupported(x, k, fn, NULL);
        }
        if (need(x, fn, scale, "scale")) return -1;
        if (!inner) return fail(x, fn, "%s: missing the function it scales", desc(fn, a, sizeof a));
        if (get_nums(x, scale, &s, 1)) return -1;
        if (!strcmp(inner->name, "function")) {
            if (wrapped_function(x, inner, &innerfn)) return -1;
        } else innerfn = inner;
        snprintf(base, sizeof base, "%s.base", name);
        b = read_function(x, innerfn, base, 1);   /* defined before the multiplier */
        if (b < 0) return -1;
        f = new_func(x, fn, name, STANCE_FN_MULTIPLIER);
        if (f < 0) return -1;
        m->func_a[f] = s;
        m->func_base[f] = b;
        return f;
    }
    return fail(x, fn, "unsupported function type <%s> (supported: Constant, LinearFunction, "
                       "SimmSpline, NaturalCubicSpline, MultiplierFunction)", fn->name);
}

/* ------------------------------------------------------------------ bodies */

static int body_from_path(ctx *x, const stance_xml_node *n, int *fidx)
{
    char w[STANCE_NAME_MAX + 16];
    int i;
    if (get_word(x, n, w, sizeof w)) return -1;
    if (!strcmp(w, "/ground")) { *fidx = -1; return 0; }
    if (!strncmp(w, "/bodyset/", 9)) {
        for (i = 0; i < x->nfb; i++)
            if (!strcmp(x->fbody_name[i], w + 9)) { *fidx = i; return 0; }
        return fail(x, n, "<%s>: no body '%s' in the BodySet", n->name, w + 9);
    }
    return fail(x, n, "<%s>: expected /ground or /bodyset/NAME, got '%s'", n->name, w);
}

static int read_body(ctx *x, const stance_xml_node *bn, int b)
{
    stance_model *m = x->m;
    const stance_xml_node *k, *mass = NULL, *com = NULL, *in = NULL;
    for (k = bn->child; k; k = k->next) {
        if (!strcmp(k->name, "mass")) { if (dup(x, k, mass)) return -1; mass = k; }
        else if (!strcmp(k->name, "mass_center")) { if (dup(x, k, com)) return -1; com = k; }
        else if (!strcmp(k->name, "inertia")) { if (dup(x, k, in)) return -1; in = k; }
        else if (is_display(k->name)) continue;
        else if (!strcmp(k->name, "WrapObjectSet")) {
            if (set_empty(x, k, "wrap objects are not supported")) return -1;
        } else if (!strcmp(k->name, "components")) {
            if (components_empty(x, k)) return -1;
        } else return unsupported(x, k, bn, NULL);
    }
    if (need(x, bn, mass, "mass") || need(x, bn, com, "mass_center") || need(x, bn, in, "inertia"))
        return -1;
    strcpy(m->body_name[b], stance_xml_attr_get(bn, "name"));
    if (get_nums(x, mass, &m->body_mass[b], 1)) return -1;
    if (!(m->body_mass[b] > 0))
        return fail(x, mass, "<mass>: expected a value > 0, got %.17g", m->body_mass[b]);
    if (get_nums(x, com, m->body_com[b], 3)) return -1;
    if (get_nums(x, in, m->body_inertia[b], 6)) return -1;
    return 0;
}

/* ------------------------------------------------------------------ joints */

/* Resolve a joint's socket_parent_frame / socket_child_frame: the name of one of
 * its <frames> (a PhysicalOffsetFrame), or directly /ground or /bodyset/NAME. */
static int resolve_frame(ctx *x, const stance_xml_node *jn, const stance_xml_node *sock,
                         const stance_xml_node *frames, int *fidx, double pos[3], double ori[3])
{
    char w[128];
    const stance_xml_node *f, *k;
    if (get_word(x, sock, w, sizeof w)) return -1;
    pos[0] = pos[1] = pos[2] = ori[0] = ori[1] = ori[2] = 0.0;
    for (f = frames ? frames->child : NULL; f; f = f->next) {
        const char *nm = stance_xml_attr_get(f, "name");
        const stance_xml_node *sp = NULL, *tr = NULL, *orn = NULL;
        if (!nm || strcmp(nm, w)) continue;
        for (k = f->child; k; k = k->next) {
            if (!strcmp(k->name, "socket_parent")) { if (dup(x, k, sp)) return -1; sp = k; }
            else if (!strcmp(k->name, "translation")) { if (dup(x, k, tr)) return -1; tr = k; }
            else if (!strcmp(k->name, "orientation")) { if (dup(x, k, orn)) return -1; orn = k; }
            else if (is_display(k->name)) continue;
            else if (!strcmp(k->name, "WrapObjectSet")) {
                if (set_empty(x, k, "wrap objects are not supported")) return -1;
            } else if (!strcmp(k->name, "components")) {
                if (components_empty(x, k)) return -1;
            } else return unsupported(x, k, f, NULL);
        }
        if (need(x, f, sp, "socket_parent")) return -1;
        if (body_from_path(x, sp, fidx)) return -1;
        if (tr && get_nums(x, tr, pos, 3)) return -1;
        if (orn && get_nums(x, orn, ori, 3)) return -1;
        return 0;
    }
    if (!strcmp(w, "/ground") || !strncmp(w, "/bodyset/", 9)) return body_from_path(x, sock, fidx);
    {
        char a[160];
        return fail(x, sock, "%s: frame '%s' is neither one of the joint's <frames> nor /ground or "
                             "/bodyset/NAME", desc(jn, a, sizeof a), w);
    }
}

/* first pass over a joint: its child body, parent body and frames */
static int scan_joint(ctx *x, const stance_xml_node *jn)
{
    const stance_xml_node *k, *ps = NULL, *cs = NULL, *frames = NULL;
    int parent, child;
    double pp[3], po[3], cp[3], co[3];
    char a[160];
    for (k = jn->child; k; k = k->next) {
        if (!strcmp(k->name, "socket_parent_frame")) { if (dup(x, k, ps)) return -1; ps = k; }
        else if (!strcmp(k->name, "socket_child_frame")) { if (dup(x, k, cs)) return -1; cs = k; }
        else if (!strcmp(k->name, "frames")) {
            const stance_xml_node *f;
            if (dup(x, k, frames)) return -1;
            frames = k;
            for (f = k->child; f; f = f->next)
                if (strcmp(f->name, "PhysicalOffsetFrame"))
                    return unsupported(x, f, k, "only PhysicalOffsetFrame is supported");
        }
    }
    if (need(x, jn, ps, "socket_parent_frame") || need(x, jn, cs, "socket_child_frame")) return -1;
    if (resolve_frame(x, jn, ps, frames, &parent, pp, po)) return -1;
    if (resolve_frame(x, jn, cs, frames, &child, cp, co)) return -1;
    if (child < 0) return fail(x, cs, "%s: the child frame is on ground (reversed joints are not supported)",
                               desc(jn, a, sizeof a));
    if (child == parent) return fail(x, cs, "%s: parent and child are the same body", desc(jn, a, sizeof a));
    if (x->fjoint[child])
        return fail(x, jn, "%s: body '%s' is already the child of the joint at line %d (closed loops are "
                           "not supported)", desc(jn, a, sizeof a), x->fbody_name[child], x->fjoint[child]->line);
    x->fjoint[child] = jn;
    x->fparent[child] = parent;
    memcpy(x->fppos[child], pp, sizeof pp);
    memcpy(x->fpori[child], po, sizeof po);
    memcpy(x->fcpos[child], cp, sizeof cp);
    memcpy(x->fcori[child], co, sizeof co);
    return 0;
}

static int read_coordinate(ctx *x, const stance_xml_node *cn, int b)
{
    stance_model *m = x->m;
    const stance_xml_node *k, *dv = NULL, *ds = NULL, *rg = NULL, *lk = NULL;
    const char *name = stance_xml_attr_get(cn, "name");
    int c, i, locked = 0;
    char a[160];
    if (check_name(x, cn, name, "coordinate")) return -1;
    for (i = 0; i < m->ncoord; i++)
        if (!strcmp(m->coord_name[i], name)) return fail(x, cn, "duplicate coordinate name '%s'", name);
    if (m->ncoord >= STANCE_MAX_COORD) return fail(x, cn, "too many coordinates (max %d)", STANCE_MAX_COORD);
    for (k = cn->child; k; k = k->next) {
        if (!strcmp(k->name, "default_value")) { if (dup(x, k, dv)) return -1; dv = k; }
        else if (!strcmp(k->name, "default_speed_value")) { if (dup(x, k, ds)) return -1; ds = k; }
        else if (!strcmp(k->name, "range")) { if (dup(x, k, rg)) return -1; rg = k; }
        else if (!strcmp(k->name, "locked")) { if (dup(x, k, lk)) return -1; lk = k; }
        else if (!strcmp(k->name, "clamped") || !strcmp(k->name, "is_free_to_satisfy_constraints")) {
            /* clamped limits values set through the API, not the dynamics; the other
             * only matters with constraints, which are rejected */
            int v;
            if (get_bool(x, k, &v)) return -1;
        } else if (!strcmp(k->name, "prescribed_function")) {
            if (k->child || !is_blank(k->text))
                return unsupported(x, k, cn, "prescribed motion is not supported");
        } else if (!strcmp(k->name, "prescribed")) {
            int v;
            if (get_bool(x, k, &v)) return -1;
            if (v) return fail(x, k, "%s: prescribed motion is not supported", desc(cn, a, sizeof a));
        } else return unsupported(x, k, cn, NULL);
    }
    if (need(x, cn, rg, "range")) return -1;
    c = m->ncoord++;
    strcpy(m->coord_name[c], name);
    m->coord_joint[c] = b;
    m->coord_type[c] = STANCE_COORD_ROTATIONAL;
    m->coord_default[c] = 0.0;           /* OpenSim's defaults when absent */
    m->coord_default_speed[c] = 0.0;
    if (dv && get_nums(x, dv, &m->coord_default[c], 1)) return -1;
    if (ds && get_nums(x, ds, &m->coord_default_speed[c], 1)) return -1;
    if (get_nums(x, rg, m->coord_range[c], 2)) return -1;
    if (m->coord_range[c][0] > m->coord_range[c][1])
        return fail(x, rg, "%s: range minimum %g > maximum %g", desc(cn, a, sizeof a), m->coord_range[c][0],
                    m->coord_range[c][1]);
    if (lk && get_bool(x, lk, &locked)) return -1;
    m->coord_locked[c] = locked;
    m->coord_lock_value[c] = m->coord_default[c];
    m->coord_dof[c] = -1;
    return 0;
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
        if (!strcmp(k->name, "coordinates")) { if (dup(x, k, co)) return -1; co = k; }
        else if (!strcmp(k->name, "axis")) { if (dup(x, k, ax)) return -1; ax = k; }
        else if (!strcmp(k->name, "function") || is_function_element(k->name)) {
            if (fn) return fail(x, k, "%s has more than one function", desc(ta, a, sizeof a));
            fn = k;
        } else return unsupported(x, k, ta, NULL);
    }
    if (need(x, ta, ax, "axis")) return -1;
    if (get_nums(x, ax, v, 3)) return -1;
    norm = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (!(norm > 0.0)) return fail(x, ax, "%s of joint %s: the axis is zero", desc(ta, a, sizeof a), jname);
    for (i = 0; i < 3; i++) m->jnt_axis[b][k6][i] = v[i] / norm;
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
            return fail(x, co, "%s of joint %s: an axis driven by several coordinates is not supported",
                        desc(ta, a, sizeof a), jname);
        if (nwords == 1) {
            if (get_word(x, co, cname, sizeof cname)) return -1;
            for (i = first_coord; i < m->ncoord; i++)
                if (!strcmp(m->coord_name[i], cname)) c = i;
            if (c < 0) return fail(x, co, "%s of joint %s: '%s' is not a coordinate of this joint",
                                   desc(ta, a, sizeof a), jname, cname);
        }
    }
    m->jnt_axis_coord[b][k6] = c;
    snprintf(fname, sizeof fname, "%s.%s", jname, axis_names[k6]);
    if (fn && !strcmp(fn->name, "function")) {
        if (wrapped_function(x, fn, &fn)) return -1;
    }
    if (c < 0) {
        /* an axis without a coordinate contributes a constant (0 if no function) */
        if (fn && strcmp(fn->name, "Constant"))
            return fail(x, fn, "%s of joint %s: an axis without a coordinate must have a Constant function, "
                               "got <%s>", desc(ta, a, sizeof a), jname, fn->name);
        f = -1;   /* identically 0 (as the loader reads `axis ... - constant 0`) */
        if (fn) {
            f = read_function(x, fn, fname, 0);
            if (f >= 0 && m->func_a[f] == 0.0 && f == m->nfunc - 1) {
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
        f = read_function(x, fn, fname, 0);
    if (f < 0) return -1;
    m->jnt_axis_func[b][k6] = f;
    return 0;
}

static int read_joint(ctx *x, const stance_xml_node *jn, int b)
{
    stance_model *m = x->m;
    const stance_xml_node *k, *coords = NULL, *st = NULL, *axes[6] = { 0 };
    const char *jname = stance_xml_attr_get(jn, "name");
    int first = m->ncoord, i, c;
    char a[160];
    if (check_name(x, jn, jname, "joint")) return -1;
    for (i = 1; i < b; i++)
        if (!strcmp(m->jnt_name[i], jname)) return fail(x, jn, "duplicate joint name '%s'", jname);
    strcpy(m->jnt_name[b], jname);
    for (k = jn->child; k; k = k->next) {
        if (!strcmp(k->name, "socket_parent_frame") || !strcmp(k->name, "socket_child_frame")
            || !strcmp(k->name, "frames") || is_display(k->name))
            continue;   /* read by scan_joint */
        else if (!strcmp(k->name, "coordinates")) { if (dup(x, k, coords)) return -1; coords = k; }
        else if (!strcmp(k->name, "SpatialTransform")) { if (dup(x, k, st)) return -1; st = k; }
        else if (!strcmp(k->name, "reverse")) {
            int v;
            if (get_bool(x, k, &v)) return -1;
            if (v) return fail(x, k, "%s: reversed joints are not supported", desc(jn, a, sizeof a));
        } else if (!strcmp(k->name, "components")) {
            if (components_empty(x, k)) return -1;
        } else return unsupported(x, k, jn, NULL);
    }
    if (need(x, jn, st, "SpatialTransform")) return -1;
    if (coords)
        for (k = coords->child; k; k = k->next) {
            if (strcmp(k->name, "Coordinate")) return unsupported(x, k, coords, NULL);
            if (read_coordinate(x, k, b)) return -1;
        }
    for (k = st->child; k; k = k->next) {
        const char *an = stance_xml_attr_get(k, "name");
        if (strcmp(k->name, "TransformAxis")) return unsupported(x, k, st, NULL);
        for (i = 0; i < 6; i++)
            if (an && !strcmp(an, axis_names[i])) break;
        if (i == 6) return fail(x, k, "%s: expected TransformAxis rotation1..3 or translation1..3",
                                desc(k, a, sizeof a));
        if (axes[i]) return fail(x, k, "duplicate TransformAxis %s in joint %s (first at line %d)", an, jname,
                                 axes[i]->line);
        axes[i] = k;
    }
    for (i = 0; i < 6; i++) {
        if (!axes[i]) return fail(x, st, "joint %s: missing TransformAxis %s", jname, axis_names[i]);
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

/* ----------------------------------------------------------------- muscles */

/* "/jointset/JOINT/COORD" → coordinate index */
static int coord_from_path(ctx *x, const stance_xml_node *n, int *c)
{
    stance_model *m = x->m;
    char w[160], *slash;
    int i;
    if (get_word(x, n, w, sizeof w)) return -1;
    if (strncmp(w, "/jointset/", 10) || !(slash = strchr(w + 10, '/')))
        return fail(x, n, "<%s>: expected /jointset/JOINT/COORDINATE, got '%s'", n->name, w);
    *slash = '\0';
    for (i = 0; i < m->ncoord; i++)
        if (!strcmp(m->coord_name[i], slash + 1)) {
            if (strcmp(m->jnt_name[m->coord_joint[i]], w + 10))
                return fail(x, n, "<%s>: coordinate '%s' belongs to joint '%s', not '%s'", n->name, slash + 1,
                            m->jnt_name[m->coord_joint[i]], w + 10);
            *c = i;
            return 0;
        }
    return fail(x, n, "<%s>: no coordinate '%s'", n->name, slash + 1);
}

static int read_point(ctx *x, const stance_xml_node *pn, const char *muscle, int index)
{
    stance_model *m = x->m;
    const stance_xml_node *k, *pf = NULL, *loc = NULL, *sc = NULL, *rg = NULL;
    const stance_xml_node *mc[3] = { 0 }, *ml[3] = { 0 };
    const char *pname = stance_xml_attr_get(pn, "name");
    char base[STANCE_NAME_MAX + 16], a[160];
    int type, p, fb, i;
    if (!strcmp(pn->name, "PathPoint")) type = STANCE_PATH_FIXED;
    else if (!strcmp(pn->name, "ConditionalPathPoint")) type = STANCE_PATH_CONDITIONAL;
    else if (!strcmp(pn->name, "MovingPathPoint")) type = STANCE_PATH_MOVING;
    else return unsupported(x, pn, pn->parent, "supported: PathPoint, ConditionalPathPoint, MovingPathPoint");
    if (m->npath >= STANCE_MAX_PATH) return fail(x, pn, "too many path points (max %d)", STANCE_MAX_PATH);
    for (k = pn->child; k; k = k->next) {
        const char *kn = k->name;
        if (!strcmp(kn, "socket_parent_frame")) { if (dup(x, k, pf)) return -1; pf = k; }
        else if (type != STANCE_PATH_MOVING && !strcmp(kn, "location")) { if (dup(x, k, loc)) return -1; loc = k; }
        else if (type == STANCE_PATH_CONDITIONAL && !strcmp(kn, "socket_coordinate")) {
            if (dup(x, k, sc)) return -1;
            sc = k;
        } else if (type == STANCE_PATH_CONDITIONAL && !strcmp(kn, "range")) { if (dup(x, k, rg)) return -1; rg = k; }
        else if (type == STANCE_PATH_MOVING && !strncmp(kn, "socket_", 7) && kn[7] >= 'x' && kn[7] <= 'z'
                 && !strcmp(kn + 8, "_coordinate")) {
            if (dup(x, k, mc[kn[7] - 'x'])) return -1;
            mc[kn[7] - 'x'] = k;
        } else if (type == STANCE_PATH_MOVING && kn[0] >= 'x' && kn[0] <= 'z' && !strcmp(kn + 1, "_location")) {
            if (dup(x, k, ml[kn[0] - 'x'])) return -1;
            ml[kn[0] - 'x'] = k;
        } else if (is_display(kn)) continue;
        else return unsupported(x, k, pn, NULL);
    }
    if (need(x, pn, pf, "socket_parent_frame")) return -1;
    if (body_from_path(x, pf, &fb)) return -1;
    p = m->npath;
    m->path_type[p] = type;
    m->path_body[p] = fb < 0 ? 0 : x->fmodel[fb];
    m->path_coord[p] = -1;
    m->path_range[p][0] = m->path_range[p][1] = 0.0;
    for (i = 0; i < 3; i++) {
        m->path_pos[p][i] = 0.0;
        m->path_mcoord[p][i] = -1;
        m->path_mfunc[p][i] = -1;
    }
    if (type != STANCE_PATH_MOVING) {
        if (need(x, pn, loc, "location")) return -1;
        if (get_nums(x, loc, m->path_pos[p], 3)) return -1;
    }
    if (type == STANCE_PATH_CONDITIONAL) {
        if (need(x, pn, sc, "socket_coordinate") || need(x, pn, rg, "range")) return -1;
        if (coord_from_path(x, sc, &m->path_coord[p])) return -1;
        if (get_nums(x, rg, m->path_range[p], 2)) return -1;
        if (m->path_range[p][0] > m->path_range[p][1])
            return fail(x, rg, "%s: range minimum > maximum", desc(pn, a, sizeof a));
    }
    if (type == STANCE_PATH_MOVING) {
        if (pname && *pname) snprintf(base, sizeof base, "%s", pname);
        else snprintf(base, sizeof base, "%s-P%d", muscle, index + 1);
        for (i = 0; i < 3; i++) {
            const char *cn[3] = { "socket_x_coordinate", "socket_y_coordinate", "socket_z_coordinate" };
            const char *ln[3] = { "x_location", "y_location", "z_location" };
            const stance_xml_node *fn;
            char fname[STANCE_NAME_MAX + 24];
            int f;
            if (need(x, pn, mc[i], cn[i]) || need(x, pn, ml[i], ln[i])) return -1;
            if (coord_from_path(x, mc[i], &m->path_mcoord[p][i])) return -1;
            if (wrapped_function(x, ml[i], &fn)) return -1;
            snprintf(fname, sizeof fname, "%s.%c", base, 'x' + i);
            if (check_name(x, pn, fname, "function")) return -1;
            f = read_function(x, fn, fname, 1);
            if (f < 0) return -1;
            m->path_mfunc[p][i] = f;
        }
    }
    m->npath++;
    return 0;
}

static int read_path(ctx *x, const stance_xml_node *gp, int u)
{
    stance_model *m = x->m;
    const stance_xml_node *k, *pps = NULL, *pws = NULL;
    const char *muscle = m->mtu_name[u];
    for (k = gp->child; k; k = k->next) {
        if (!strcmp(k->name, "PathPointSet")) { if (dup(x, k, pps)) return -1; pps = k; }
        else if (!strcmp(k->name, "PathWrapSet")) { if (dup(x, k, pws)) return -1; pws = k; }
        else if (is_display(k->name) || !strcmp(k->name, "default_color")) continue;
        else return unsupported(x, k, gp, NULL);
    }
    if (need(x, gp, pps, "PathPointSet")) return -1;
    if (pws && set_empty(x, pws, "path wrapping is not supported")) return -1;
    m->mtu_pathadr[u] = m->npath;
    for (k = pps->child; k; k = k->next) {
        const stance_xml_node *pt;
        if (!strcmp(k->name, "groups")) continue;
        if (strcmp(k->name, "objects")) return unsupported(x, k, pps, NULL);
        for (pt = k->child; pt; pt = pt->next)
            if (read_point(x, pt, muscle, m->npath - m->mtu_pathadr[u])) return -1;
    }
    m->mtu_npath[u] = m->npath - m->mtu_pathadr[u];
    if (m->mtu_npath[u] < 2)
        return fail(x, pps, "muscle %s: %d path point%s (at least 2 needed)", muscle, m->mtu_npath[u],
                    m->mtu_npath[u] == 1 ? "" : "s");
    return 0;
}

typedef struct {
    const char *element;
    int param;
} param_map;

static const param_map afl_map[] = {
    { "min_norm_active_fiber_length", STANCE_MP_AFL_MIN_ACTIVE_LENGTH },
    { "transition_norm_fiber_length", STANCE_MP_AFL_TRANSITION_LENGTH },
    { "max_norm_active_fiber_length", STANCE_MP_AFL_MAX_ACTIVE_LENGTH },
    { "shallow_ascending_slope", STANCE_MP_AFL_SHALLOW_ASCENDING_SLOPE },
    { "minimum_value", STANCE_MP_AFL_MINIMUM_VALUE },
    { NULL, 0 } };
static const param_map fv_map[] = {
    { "concentric_slope_at_vmax", STANCE_MP_FV_CONCENTRIC_SLOPE_AT_VMAX },
    { "concentric_slope_near_vmax", STANCE_MP_FV_CONCENTRIC_SLOPE_NEAR_VMAX },
    { "isometric_slope", STANCE_MP_FV_ISOMETRIC_SLOPE },
    { "eccentric_slope_at_vmax", STANCE_MP_FV_ECCENTRIC_SLOPE_AT_VMAX },
    { "eccentric_slope_near_vmax", STANCE_MP_FV_ECCENTRIC_SLOPE_NEAR_VMAX },
    { "max_eccentric_velocity_force_multiplier", STANCE_MP_FV_MAX_ECCENTRIC_MULTIPLIER },
    { "concentric_curviness", STANCE_MP_FV_CONCENTRIC_CURVINESS },
    { "eccentric_curviness", STANCE_MP_FV_ECCENTRIC_CURVINESS },
    { NULL, 0 } };
static const param_map fpe_map[] = {
    { "strain_at_zero_force", STANCE_MP_FPE_STRAIN_AT_ZERO_FORCE },
    { "strain_at_one_norm_force", STANCE_MP_FPE_STRAIN_AT_ONE_NORM_FORCE },
    { "stiffness_at_low_force", STANCE_MP_FPE_STIFFNESS_AT_LOW_FORCE },
    { "stiffness_at_one_norm_force", STANCE_MP_FPE_STIFFNESS_AT_ONE_NORM_FORCE },
    { "curviness", STANCE_MP_FPE_CURVINESS },
    { NULL, 0 } };
static const param_map tfl_map[] = {
    { "strain_at_one_norm_force", STANCE_MP_TFL_STRAIN_AT_ONE_NORM_FORCE },
    { "stiffness_at_one_norm_force", STANCE_MP_TFL_STIFFNESS_AT_ONE_NORM_FORCE },
    { "norm_force_at_toe_end", STANCE_MP_TFL_NORM_FORCE_AT_TOE_END },
    { "curviness", STANCE_MP_TFL_CURVINESS },
    { NULL, 0 } };
static const param_map millard_map[] = {
    { "fiber_damping", STANCE_MP_FIBER_DAMPING },
    { "default_activation", STANCE_MP_DEFAULT_ACTIVATION },
    { "minimum_activation", STANCE_MP_MINIMUM_ACTIVATION },
    { "activation_time_constant", STANCE_MP_ACTIVATION_TIME_CONSTANT },
    { "deactivation_time_constant", STANCE_MP_DEACTIVATION_TIME_CONSTANT },
    { NULL, 0 } };
static const param_map thelen_map[] = {
    { "FmaxTendonStrain", STANCE_MP_THELEN_FMAX_TENDON_STRAIN },
    { "FmaxMuscleStrain", STANCE_MP_THELEN_FMAX_MUSCLE_STRAIN },
    { "KshapeActive", STANCE_MP_THELEN_KSHAPE_ACTIVE },
    { "KshapePassive", STANCE_MP_THELEN_KSHAPE_PASSIVE },
    { "Af", STANCE_MP_THELEN_AF },
    { "Flen", STANCE_MP_THELEN_FLEN },
    { "activation_time_constant", STANCE_MP_THELEN_ACTIVATION_TIME_CONSTANT },
    { "deactivation_time_constant", STANCE_MP_THELEN_DEACTIVATION_TIME_CONSTANT },
    { NULL, 0 } };

/* a parameter element of map: 1 read, 0 not in the map, -1 error */
static int map_param(ctx *x, const stance_xml_node *k, const param_map *map, double *param)
{
    for (; map->element; map++)
        if (!strcmp(k->name, map->element)) {
            if (!isnan(param[map->param]))
                return fail(x, k, "duplicate <%s> in <%s>", k->name, k->parent->name);
            if (get_nums(x, k, &param[map->param], 1)) return -1;
            return 1;
        }
    return 0;
}

static int read_curve(ctx *x, const stance_xml_node *cv, const param_map *map, double *param)
{
    const stance_xml_node *k;
    for (k = cv->child; k; k = k->next) {
        int r = map_param(x, k, map, param);
        if (r < 0) return -1;
        if (r == 0) return unsupported(x, k, cv, NULL);
    }
    return 0;
}

static int read_muscle(ctx *x, const stance_xml_node *mn)
{
    stance_model *m = x->m;
    const char *name = stance_xml_attr_get(mn, "name");
    const stance_xml_node *k, *gp = NULL, *core[5] = { 0 };
    static const char *const core_names[5] = { "max_isometric_force", "optimal_fiber_length",
                                               "tendon_slack_length", "pennation_angle_at_optimal",
                                               "max_contraction_velocity" };
    int millard = !strcmp(mn->name, "Millard2012EquilibriumMuscle");
    int u, i;
    double core_v[5];
    char a[160];
    if (m->nmtu >= STANCE_MAX_MTU) return fail(x, mn, "too many muscles (max %d)", STANCE_MAX_MTU);
    u = m->nmtu;
    strcpy(m->mtu_name[u], name);
    m->mtu_type[u] = millard ? STANCE_MTU_MILLARD2012 : STANCE_MTU_THELEN2003;
    for (i = 0; i < STANCE_MP_COUNT; i++) m->mtu_param[u][i] = NAN;
    for (k = mn->child; k; k = k->next) {
        int r;
        for (i = 0; i < 5; i++)
            if (!strcmp(k->name, core_names[i])) break;
        if (i < 5) {
            if (dup(x, k, core[i])) return -1;
            core[i] = k;
            continue;
        }
        if (!strcmp(k->name, "GeometryPath")) { if (dup(x, k, gp)) return -1; gp = k; continue; }
        if (!strcmp(k->name, "appliesForce")) {
            int v;
            if (get_bool(x, k, &v)) return -1;
            if (!v) return fail(x, k, "%s: disabled muscles (appliesForce false) are not supported; leave it "
                                      "out with --keep-muscles", desc(mn, a, sizeof a));
            continue;
        }
        if (!strcmp(k->name, "ignore_tendon_compliance") || !strcmp(k->name, "ignore_activation_dynamics")) {
            int v;
            if (get_bool(x, k, &v)) return -1;
            if (v) return fail(x, k, "%s: <%s> true is not supported", desc(mn, a, sizeof a), k->name);
            continue;
        }
        /* optimal_force only scales static-optimization/CMC controls; default_fiber_length
         * is an initial guess of a state that the muscle module computes itself */
        if (!strcmp(k->name, "optimal_force") || !strcmp(k->name, "default_fiber_length")) {
            double v;
            if (get_nums(x, k, &v, 1)) return -1;
            continue;
        }
        r = map_param(x, k, millard ? millard_map : thelen_map, m->mtu_param[u]);
        if (r < 0) return -1;
        if (r) continue;
        if (millard && !strcmp(k->name, "ActiveForceLengthCurve")) r = read_curve(x, k, afl_map, m->mtu_param[u]);
        else if (millard && !strcmp(k->name, "ForceVelocityCurve")) r = read_curve(x, k, fv_map, m->mtu_param[u]);
        else if (millard && !strcmp(k->name, "FiberForceLengthCurve")) r = read_curve(x, k, fpe_map, m->mtu_param[u]);
        else if (millard && !strcmp(k->name, "TendonForceLengthCurve")) r = read_curve(x, k, tfl_map, m->mtu_param[u]);
        else return unsupported(x, k, mn, NULL);
        if (r) return -1;
    }
    for (i = 0; i < 5; i++) {
        if (need(x, mn, core[i], core_names[i])) return -1;
        if (get_nums(x, core[i], &core_v[i], 1)) return -1;
    }
    m->mtu_fmax[u] = core_v[0];
    m->mtu_lopt[u] = core_v[1];
    m->mtu_lts[u] = core_v[2];
    m->mtu_penn[u] = core_v[3];
    m->mtu_vmax[u] = core_v[4];
    if (need(x, mn, gp, "GeometryPath")) return -1;
    m->nmtu++;
    if (read_path(x, gp, u)) { m->nmtu--; return -1; }
    return 0;
}

static int is_muscle_element(const char *name)
{
    return !strcmp(name, "Millard2012EquilibriumMuscle") || !strcmp(name, "Thelen2003Muscle");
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
            if (dup(x, k, prop[i])) return -1;
            prop[i] = k;
        } else if (!strcmp(k->name, "isDisabled")) {
            if (dup(x, k, dis) || get_bool(x, k, &v)) return -1;
            dis = k;
            if (v) *enabled = 0;
        } else if (!strcmp(k->name, "appliesForce")) {
            if (dup(x, k, app) || get_bool(x, k, &v)) return -1;
            app = k;
            if (!v) *enabled = 0;
        } else if (!strcmp(k->name, "compute_dissipation_energy")) {
            /* only adds a state that integrates the dissipated power: reporting */
            if (dup(x, k, cde) || get_bool(x, k, &v)) return -1;
            cde = k;
        } else
            return unsupported(x, k, ln, NULL);
    }
    return 0;
}

/* the limit's values v[6] (OpenSim units, file order of limits.txt), checked */
static int limit_values(ctx *x, const stance_xml_node *ln, const stance_xml_node *const prop[7], double v[6])
{
    char a[160];
    int i;
    for (i = 0; i < 6; i++)
        if (get_nums(x, prop[i + 1], &v[i], 1)) return -1;
    if (!(v[0] < v[1]))
        return fail(x, ln, "%s: expected lower_limit < upper_limit, got %.17g and %.17g", desc(ln, a, sizeof a),
                    v[0], v[1]);
    for (i = 2; i < 5; i++)
        if (!(v[i] >= 0.0))
            return fail(x, prop[i + 1], "%s: <%s>: expected a value >= 0, got %.17g", desc(ln, a, sizeof a),
                        limit_props[i + 1], v[i]);
    if (!(v[5] > 0.0))
        return fail(x, prop[6], "%s: <transition>: expected a value > 0, got %.17g", desc(ln, a, sizeof a), v[5]);
    return 0;
}

/* One CoordinateLimitForce into the model's limits. A disabled one is skipped; one on
 * a locked coordinate (in the file or by --lock) is dropped: locking removes the degree
 * of freedom it acts on, so it cannot change the motion. */
static int read_limit(ctx *x, const stance_xml_node *ln)
{
    stance_model *m = x->m;
    const stance_xml_node *prop[7];
    char cname[STANCE_NAME_MAX + 16], a[160];
    double v[6];
    int i, c, enabled, k = m->nlimit;
    if (scan_limit(x, ln, prop, &enabled)) return -1;
    if (!enabled) return 0;
    for (i = 0; i < 7; i++)
        if (need(x, ln, prop[i], limit_props[i])) return -1;
    if (get_word(x, prop[0], cname, sizeof cname)) return -1;
    c = stance_coord_index(m, cname);
    if (c < 0)
        return fail(x, prop[0], "%s: <coordinate>: expected a coordinate of the JointSet, got '%s'",
                    desc(ln, a, sizeof a), cname);
    if (limit_values(x, ln, prop, v)) return -1;
    if (m->coord_locked[c]) return 0;
    if (k >= STANCE_MAX_LIMIT)
        return fail(x, ln, "too many coordinate limits (max %d)", STANCE_MAX_LIMIT);
    strcpy(m->lim_name[k], stance_xml_attr_get(ln, "name"));
    stance_limit_set_opensim(m, k, c, v);
    m->nlimit++;
    return 0;
}

/* ------------------------------------------------------------------ forces */

/* the earlier node of list[0..n) named nm, or NULL */
static const stance_xml_node *find_named(const stance_xml_node *const *list, int n, const char *nm)
{
    int i;
    for (i = 0; i < n; i++)
        if (!strcmp(stance_xml_attr_get(list[i], "name"), nm)) return list[i];
    return NULL;
}

/* append o to the growing list (*list, *n used of *cap) */
static int push_node(ctx *x, const stance_xml_node ***list, int *n, int *cap, const stance_xml_node *o)
{
    if (*n == *cap) {
        int nc = *cap ? 2 * *cap : 64;
        const stance_xml_node **nl = realloc((void *)*list, (size_t)nc * sizeof *nl);
        if (!nl) return fail(x, o, "out of memory");
        *list = nl;
        *cap = nc;
    }
    (*list)[(*n)++] = o;
    return 0;
}

/* One object of the ForceSet: a limit is read at once (coordinates and locks are known
 * by now); a muscle only joins `mus`, read later in --keep-muscles order. `lims` holds
 * every limit element seen, skipped ones too, for the duplicate-name check. */
static int scan_force(ctx *x, const stance_xml_node *fs, const stance_xml_node *o, const stance_xml_node ***mus,
                      int *nmus, int *capmus, const stance_xml_node ***lims, int *nlims, int *caplims)
{
    const char *nm = stance_xml_attr_get(o, "name");
    const stance_xml_node *first;
    int limit = !strcmp(o->name, "CoordinateLimitForce");
    if (!limit && !is_muscle_element(o->name))
        return unsupported(x, o, fs, "only Millard2012EquilibriumMuscle, Thelen2003Muscle and "
                                     "CoordinateLimitForce are supported");
    if (check_name(x, o, nm, limit ? "limit" : "muscle")) return -1;
    first = limit ? find_named(*lims, *nlims, nm) : find_named(*mus, *nmus, nm);
    if (first)
        return fail(x, o, "duplicate %s name '%s' (first at line %d)", limit ? "limit" : "muscle", nm,
                    first->line);
    if (!limit) return push_node(x, mus, nmus, capmus, o);
    if (push_node(x, lims, nlims, caplims, o)) return -1;
    return read_limit(x, o);
}

/* the muscles of list[0..n) that --keep-muscles keeps (default all), in its order */
static int read_kept_muscles(ctx *x, const stance_xml_node *const *list, int n, const stance_osim_options *opt)
{
    int i, j;
    if (!opt || !opt->keep_muscles || opt->nkeep <= 0) {
        for (i = 0; i < n; i++)
            if (read_muscle(x, list[i])) return -1;
        return 0;
    }
    for (j = 0; j < opt->nkeep; j++) {
        const char *want = opt->keep_muscles[j];
        const stance_xml_node *mn;
        for (i = 0; i < j; i++)
            if (!strcmp(opt->keep_muscles[i], want))
                return fail(x, NULL, "keep-muscles: '%s' is listed twice", want);
        mn = find_named(list, n, want);
        if (!mn) return fail(x, NULL, "keep-muscles: no muscle named '%s' in the model", want);
        if (read_muscle(x, mn)) return -1;
    }
    return 0;
}

static int read_forces(ctx *x, const stance_xml_node *fs, const stance_osim_options *opt)
{
    const stance_xml_node *k, *o;
    const stance_xml_node **mus = NULL, **lims = NULL;
    int nmus = 0, capmus = 0, nlims = 0, caplims = 0, rc = -1;
    for (k = fs->child; k; k = k->next) {
        if (!strcmp(k->name, "groups")) continue;
        if (strcmp(k->name, "objects")) {
            unsupported(x, k, fs, NULL);
            goto out;
        }
        for (o = k->child; o; o = o->next)
            if (scan_force(x, fs, o, &mus, &nmus, &capmus, &lims, &nlims, &caplims)) goto out;
    }
    rc = read_kept_muscles(x, mus, nmus, opt);
out:
    free((void *)mus);
    free((void *)lims);
    return rc;
}

/* ------------------------------------------------------------------- model */

/* the parts of <Model> the import reads */
typedef struct {
    const stance_xml_node *model, *ground, *grav, *bodyset, *jointset, *forceset;
} model_parts;

/* <OpenSimDocument Version >= 40000> holding exactly one <Model>; the model's name */
static int find_model(ctx *x, const stance_xml_node *root, model_parts *p)
{
    const stance_xml_node *k;
    const char *ver, *mname;
    if (strcmp(root->name, "OpenSimDocument"))
        return fail(x, root, "expected <OpenSimDocument> as the root element, got <%s>", root->name);
    ver = stance_xml_attr_get(root, "Version");
    if (!ver || atol(ver) < 40000)
        return fail(x, root, "<OpenSimDocument Version=\"%s\">: OpenSim 4.0 format (Version >= 40000) required; "
                             "convert the file with OpenSim 4 first", ver ? ver : "");
    for (k = root->child; k; k = k->next) {
        if (strcmp(k->name, "Model")) return unsupported(x, k, root, NULL);
        if (p->model) return fail(x, k, "more than one <Model> (first at line %d)", p->model->line);
        p->model = k;
    }
    if (!p->model) return fail(x, root, "no <Model> in <OpenSimDocument>");
    mname = stance_xml_attr_get(p->model, "name");
    if (check_name(x, p->model, mname, "model")) return -1;
    strcpy(x->m->name, mname);
    return 0;
}

/* one child of <Model>: a part we read (once), one that does not act on the model, one
 * that must be empty or say meters and N; anything else is refused */
static int model_child(ctx *x, const stance_xml_node *k, model_parts *p)
{
    const char *kn = k->name;
    char w[64];
    if (!strcmp(kn, "Ground")) { if (dup(x, k, p->ground)) return -1; p->ground = k; }
    else if (!strcmp(kn, "gravity")) { if (dup(x, k, p->grav)) return -1; p->grav = k; }
    else if (!strcmp(kn, "BodySet")) { if (dup(x, k, p->bodyset)) return -1; p->bodyset = k; }
    else if (!strcmp(kn, "JointSet")) { if (dup(x, k, p->jointset)) return -1; p->jointset = k; }
    else if (!strcmp(kn, "ForceSet")) { if (dup(x, k, p->forceset)) return -1; p->forceset = k; }
    else if (!strcmp(kn, "credits") || !strcmp(kn, "publications") || is_display(kn)) return 0;
    else if (!strcmp(kn, "MarkerSet") || !strcmp(kn, "ContactGeometrySet") || !strcmp(kn, "ProbeSet")) {
        /* markers, probes and contact geometry (without a contact force, which the
         * ForceSet would reject) do not act on the model */
        return 0;
    } else if (!strcmp(kn, "length_units") || !strcmp(kn, "force_units")) {
        const char *want = kn[0] == 'l' ? "meters" : "N";
        if (get_word(x, k, w, sizeof w)) return -1;
        if (strcmp(w, want)) return fail(x, k, "<%s> must be %s, got '%s'", kn, want, w);
    } else if (!strcmp(kn, "ControllerSet")) {
        return set_empty(x, k, "controllers are not supported");
    } else if (!strcmp(kn, "ConstraintSet")) {
        return set_empty(x, k, "constraints are not supported");
    } else if (!strcmp(kn, "ComponentSet")) {
        return set_empty(x, k, "components are not supported");
    } else if (!strcmp(kn, "components")) {
        return components_empty(x, k);
    } else return unsupported(x, k, p->model, NULL);
    return 0;
}

/* <Ground> may hold display properties and nothing that acts */
static int check_ground(ctx *x, const stance_xml_node *ground)
{
    const stance_xml_node *k;
    for (k = ground->child; k; k = k->next) {
        if (is_display(k->name)) continue;
        if (!strcmp(k->name, "WrapObjectSet")) {
            if (set_empty(x, k, "wrap objects are not supported")) return -1;
        } else if (!strcmp(k->name, "components")) {
            if (components_empty(x, k)) return -1;
        } else return unsupported(x, k, ground, NULL);
    }
    return 0;
}

/* the <Body> elements of the BodySet, in file order, named uniquely */
static int list_bodies(ctx *x, const stance_xml_node *bodyset)
{
    const stance_xml_node *k, *o;
    int i;
    x->nfb = 0;
    for (k = bodyset->child; k; k = k->next) {
        if (!strcmp(k->name, "groups")) continue;
        if (strcmp(k->name, "objects")) return unsupported(x, k, bodyset, NULL);
        for (o = k->child; o; o = o->next) {
            const char *nm = stance_xml_attr_get(o, "name");
            if (strcmp(o->name, "Body")) return unsupported(x, o, bodyset, NULL);
            if (check_name(x, o, nm, "body")) return -1;
            if (!strcmp(nm, "ground")) return fail(x, o, "a body may not be called 'ground'");
            for (i = 0; i < x->nfb; i++)
                if (!strcmp(x->fbody_name[i], nm)) return fail(x, o, "duplicate body name '%s'", nm);
            if (x->nfb >= STANCE_MAX_BODY - 1)
                return fail(x, o, "too many bodies (max %d besides ground)", STANCE_MAX_BODY - 1);
            x->fbody[x->nfb] = o;
            x->fbody_name[x->nfb] = nm;
            x->fjoint[x->nfb] = NULL;
            x->nfb++;
        }
    }
    return 0;
}

/* the CustomJoints: who is whose parent; every body is some joint's child */
static int list_joints(ctx *x, const stance_xml_node *jointset)
{
    const stance_xml_node *k, *o;
    int i;
    for (k = jointset->child; k; k = k->next) {
        if (!strcmp(k->name, "groups")) continue;
        if (strcmp(k->name, "objects")) return unsupported(x, k, jointset, NULL);
        for (o = k->child; o; o = o->next) {
            if (strcmp(o->name, "CustomJoint"))
                return unsupported(x, o, jointset, "only CustomJoint is supported");
            if (scan_joint(x, o)) return -1;
        }
    }
    for (i = 0; i < x->nfb; i++)
        if (!x->fjoint[i])
            return fail(x, x->fbody[i], "body '%s' is not the child of any joint", x->fbody_name[i]);
    return 0;
}

/* the model's body order, parents first: repeatedly the first body (file order) whose
 * parent is placed; x->fmodel[i] is file body i's model index */
static int order_bodies(ctx *x)
{
    char a[160];
    int i, placed, nplaced;
    for (i = 0; i < x->nfb; i++) x->fmodel[i] = -1;
    for (nplaced = 0; nplaced < x->nfb; nplaced++) {
        placed = -1;
        for (i = 0; i < x->nfb && placed < 0; i++)
            if (x->fmodel[i] < 0 && (x->fparent[i] < 0 || x->fmodel[x->fparent[i]] >= 0)) placed = i;
        if (placed < 0) {
            for (i = 0; i < x->nfb; i++)
                if (x->fmodel[i] < 0) break;
            return fail(x, x->fjoint[i], "%s: the joints form a loop, not a tree rooted at ground",
                        desc(x->fjoint[i], a, sizeof a));
        }
        x->fmodel[placed] = nplaced + 1;
    }
    return 0;
}

/* the bodies with their joint frames, in model order, then the joints and coordinates */
static int read_tree(ctx *x)
{
    stance_model *m = x->m;
    int i;
    m->nbody = x->nfb + 1;
    strcpy(m->body_name[0], "ground");
    m->body_parent[0] = -1;
    for (i = 0; i < x->nfb; i++) {
        int b = x->fmodel[i];
        m->body_parent[b] = x->fparent[i] < 0 ? 0 : x->fmodel[x->fparent[i]];
        memcpy(m->jnt_parent_pos[b], x->fppos[i], sizeof x->fppos[i]);
        memcpy(m->jnt_parent_ori[b], x->fpori[i], sizeof x->fpori[i]);
        memcpy(m->jnt_child_pos[b], x->fcpos[i], sizeof x->fcpos[i]);
        memcpy(m->jnt_child_ori[b], x->fcori[i], sizeof x->fcori[i]);
        if (read_body(x, x->fbody[i], b)) return -1;
    }
    for (i = 1; i < m->nbody; i++) {
        int fi;
        for (fi = 0; fi < x->nfb; fi++)
            if (x->fmodel[fi] == i) break;
        if (read_joint(x, x->fjoint[fi], i)) return -1;
    }
    return 0;
}

/* --lock: the named coordinates held at their defaults */
static int apply_locks(ctx *x, const stance_osim_options *opt)
{
    stance_model *m = x->m;
    int i;
    for (i = 0; opt && opt->lock && i < opt->nlock; i++) {
        int c = -1, j;
        for (j = 0; j < m->ncoord; j++)
            if (!strcmp(m->coord_name[j], opt->lock[i])) c = j;
        if (c < 0) return fail(x, NULL, "lock: no coordinate named '%s' in the model", opt->lock[i]);
        m->coord_locked[c] = 1;
        m->coord_lock_value[c] = m->coord_default[c];
    }
    return 0;
}

static int read_model(ctx *x, const stance_xml_node *root, const stance_osim_options *opt)
{
    model_parts p;
    const stance_xml_node *k;

    memset(&p, 0, sizeof p);
    if (find_model(x, root, &p)) return -1;
    for (k = p.model->child; k; k = k->next)
        if (model_child(x, k, &p)) return -1;
    if (p.ground && check_ground(x, p.ground)) return -1;
    if (need(x, p.model, p.grav, "gravity") || need(x, p.model, p.bodyset, "BodySet")
        || need(x, p.model, p.jointset, "JointSet"))
        return -1;
    if (get_nums(x, p.grav, x->m->gravity, 3) || list_bodies(x, p.bodyset)
        || list_joints(x, p.jointset) || order_bodies(x) || read_tree(x) || apply_locks(x, opt))
        return -1;
    if (p.forceset) return read_forces(x, p.forceset, opt) ? -1 : 0;
    if (opt && opt->keep_muscles && opt->nkeep > 0)
        return fail(x, p.model, "keep-muscles: the model has no ForceSet");
    return 0;
}

int stance_osim_import(const char *osim_path, const stance_osim_options *opt,
                       stance_model *m, char *err, size_t errlen)
{
    ctx *x;
    stance_xml_node *root;
    int rc;
    if (err && errlen) err[0] = '\0';
    root = stance_xml_load(osim_path, err, errlen);
    if (!root) return -1;
    x = calloc(1, sizeof *x);
    if (!x) {
        stance_xml_free(root);
        if (err && errlen) snprintf(err, errlen, "%s: out of memory", osim_path);
        return -1;
    }
    x->file = osim_path;
    x->err = err;
    x->errlen = errlen;
    x->m = m;
    memset(m, 0, sizeof *m);
    rc = read_model(x, root, opt);
    stance_xml_free(root);
    free(x);
    if (rc) return -1;
    if (stance_model_finalize(m, err, errlen)) {
        /* name the input: the model's own message does not know the file */
        if (err && errlen) {
            size_t n = strlen(osim_path) + 2, k = strlen(err);
            if (n + k < errlen) {
                memmove(err + n, err, k + 1);
                memcpy(err, osim_path, n - 2);
                err[n - 2] = ':';
                err[n - 1] = ' ';
            }
        }
        return -1;
    }
    return 0;
}

int stance_osim_source_line(const char *osim_path, const stance_osim_options *opt,
                            char *buf, size_t n)
{
    const char *base = strrchr(osim_path, '/');
    size_t k;
    int i, r;
    base = base ? base + 1 : osim_path;
    r = snprintf(buf, n, "%s (OpenSim) via stance import", base);
    if (r < 0 || (size_t)r >= n) return -1;
    k = (size_t)r;
    if (opt && opt->lock && opt->nlock > 0) {
        r = snprintf(buf + k, n - k, " --lock ");
        if (r < 0 || (size_t)r >= n - k) return -1;
        k += (size_t)r;
        for (i = 0; i < opt->nlock; i++) {
            r = snprintf(buf + k, n - k, "%s%s", i ? "," : "", opt->lock[i]);
            if (r < 0 || (size_t)r >= n - k) return -1;
            k += (size_t)r;
        }
    }
    if (opt && opt->keep_muscles && opt->nkeep > 0) {
        r = snprintf(buf + k, n - k, " --keep-muscles <%d muscles>", opt->nkeep);
        if (r < 0 || (size_t)r >= n - k) return -1;
    }
    return 0;
}
