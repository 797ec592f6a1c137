/* stance — OpenSim 4.0 model import (see include/stance/import/osim.h and the "OpenSim
 * import rules" of params/README.md): the entry point, the walk over <Model> and its
 * ForceSet, and what the parts share: messages, text values, the ignore rules. The
 * bodies, joints, functions and limits are read in osim_joints.c, the muscles in
 * osim_muscles.c (src/import/osim_internal.h).
 *
 * Every element the importer walks through is either read, ignored by a rule
 * (display geometry, documentation, empty sets, analysis-only sets) or an error that
 * names the element and its line: nothing that changes the dynamics is dropped
 * silently. */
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

/* ------------------------------------------------------------------ messages */

int stance_osim_fail(ctx *x, const stance_xml_node *n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    stance_err_vat(x->err, x->errlen, x->file, n ? n->line : 0, fmt, ap);
    va_end(ap);
    return -1;
}

void stance_osim_note(ctx *x, const stance_xml_node *n, const char *fmt, ...)
{
    char msg[STANCE_ERR_MAX];
    va_list ap;
    if (!x->opt || !x->opt->note) return;
    va_start(ap, fmt);
    stance_err_vat(msg, sizeof msg, x->file, n ? n->line : 0, fmt, ap);
    va_end(ap);
    x->opt->note(x->opt->note_arg, msg);
}

/* `<Tag name="x">` or `<Tag>` into buf */
const char *stance_osim_desc(const stance_xml_node *n, char *buf, size_t len)
{
    const char *nm = stance_xml_attr_get(n, "name");
    if (nm) snprintf(buf, len, "<%s name=\"%s\">", n->name, nm);
    else snprintf(buf, len, "<%s>", n->name);
    return buf;
}

int stance_osim_unsupported(ctx *x, const stance_xml_node *k, const stance_xml_node *in, const char *why)
{
    char a[160], b[160];
    return stance_osim_fail(x, k, "unsupported element %s in %s%s%s", stance_osim_desc(k, a, sizeof a), stance_osim_desc(in, b, sizeof b),
                why ? ": " : "", why ? why : "");
}

/* --------------------------------------------------------------- text values */

/* copy the trimmed text of n into buf (error if too long) */
int stance_osim_get_word(ctx *x, const stance_xml_node *n, char *buf, size_t len)
{
    const char *s = n->text, *e;
    size_t k;
    while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r') s++;
    e = s + strlen(s);
    while (e > s && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\n' || e[-1] == '\r')) e--;
    k = (size_t)(e - s);
    if (k >= len) return stance_osim_fail(x, n, "<%s>: value too long (%lu bytes, max %lu)", n->name,
                              (unsigned long)k, (unsigned long)len - 1);
    memcpy(buf, s, k);
    buf[k] = '\0';
    return 0;
}

/* numbers of n's text into out (at most cap); *count gets how many */
int stance_osim_get_vec(ctx *x, const stance_xml_node *n, double *out, int cap, int *count)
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
            return stance_osim_fail(x, n, "<%s>: expected a number, got '%.*s'", n->name,
                                    (int)(t - s), s);
        }
        if (!isfinite(v)) return stance_osim_fail(x, n, "<%s>: number is not finite ('%.*s')",
                                                  n->name, (int)(end - s), s);
        if (k >= cap) return stance_osim_fail(x, n, "<%s>: more than %d number%s", n->name, cap,
                                              cap == 1 ? "" : "s");
        out[k++] = v;
        s = end;
    }
    *count = k;
    return 0;
}

int stance_osim_get_nums(ctx *x, const stance_xml_node *n, double *out, int want)
{
    double tmp[16];
    int got = 0, i;
    for (i = 0; i < want; i++) out[i] = 0.0;
    if (stance_osim_get_vec(x, n, tmp, 16, &got)) return -1;   /* want <= 6 here */
    if (got != want)
        return stance_osim_fail(x, n, "<%s>: expected %d number%s, got %d", n->name, want,
                                want == 1 ? "" : "s", got);
    for (i = 0; i < want; i++) out[i] = tmp[i];
    return 0;
}

int stance_osim_get_bool(ctx *x, const stance_xml_node *n, int *v)
{
    char w[16];
    if (stance_osim_get_word(x, n, w, sizeof w)) return stance_osim_fail(x, n,
            "<%s>: expected true or false", n->name);
    if (!strcmp(w, "true")) *v = 1;
    else if (!strcmp(w, "false")) *v = 0;
    else return stance_osim_fail(x, n, "<%s>: expected true or false, got '%s'", n->name, w);
    return 0;
}

/* names of the model: letters, digits, _ . - ; shorter than STANCE_NAME_MAX */
int stance_osim_check_name(ctx *x, const stance_xml_node *n, const char *name, const char *what)
{
    const char *p;
    if (!name || !*name) return stance_osim_fail(x, n, "%s <%s> has no name attribute", what,
                                                 n->name);
    if (strlen(name) >= STANCE_NAME_MAX)
        return stance_osim_fail(x, n, "%s name '%s' is too long (max %d bytes)", what, name,
                                STANCE_NAME_MAX - 1);
    for (p = name; *p; p++) {
        char c = *p;
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_'
              || c == '.' || c == '-'))
            return stance_osim_fail(x, n,
                    "%s name '%s': only letters, digits and _ . - are allowed", what, name);
    }
    return 0;
}

int stance_osim_need(ctx *x, const stance_xml_node *parent, const stance_xml_node *k, const char *name)
{
    char a[160];
    if (!k) return stance_osim_fail(x, parent, "%s: missing <%s>",
                                    stance_osim_desc(parent, a, sizeof a), name);
    return 0;
}

int stance_osim_dup(ctx *x, const stance_xml_node *k, const stance_xml_node *seen)
{
    char a[160];
    if (seen) return stance_osim_fail(x, k, "duplicate <%s> in %s (first at line %d)", k->name,
                          stance_osim_desc(k->parent, a, sizeof a), seen->line);
    return 0;
}

/* ---------------------------------------------------------- ignore rules */

/* display-only elements, ignored wherever they appear */
int stance_osim_is_display(const char *name)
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
            return stance_osim_unsupported(x, k, set, NULL);
    }
    return 0;
}

/* a set that must be empty (WrapObjectSet, PathWrapSet, ConstraintSet, ...) */
int stance_osim_set_empty(ctx *x, const stance_xml_node *set, const char *why)
{
    const stance_xml_node *first;
    if (set_first(x, set, &first)) return -1;
    if (first) return stance_osim_unsupported(x, first, set, why);
    return 0;
}

/* <components> (an OpenSim 4 list of subcomponents): must be empty */
int stance_osim_components_empty(ctx *x, const stance_xml_node *n)
{
    if (n->child) return stance_osim_unsupported(x, n->child, n, "subcomponents are not supported");
    return 0;
}

/* a child of a body, a frame or ground besides its own properties: display elements
 * (ignored), an empty WrapObjectSet, empty <components>; anything else is unsupported */
int stance_osim_frame_child(ctx *x, const stance_xml_node *k, const stance_xml_node *in)
{
    if (stance_osim_is_display(k->name)) return 0;
    if (!strcmp(k->name, "WrapObjectSet")) return stance_osim_set_empty(x, k,
            "wrap objects are supported on bodies and ground only");
    if (!strcmp(k->name, "components")) return stance_osim_components_empty(x, k);
    return stance_osim_unsupported(x, k, in, NULL);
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
        if (!nl) return stance_osim_fail(x, o, "out of memory");
        *list = nl;
        *cap = nc;
    }
    (*list)[(*n)++] = o;
    return 0;
}

/* contact forces between contact geometries, which stance's contact folder replaces */
static int is_contact_force(const char *name)
{
    return !strcmp(name, "ElasticFoundationForce") || !strcmp(name, "HuntCrossleyForce")
           || !strcmp(name, "SmoothSphereHalfSpaceForce");
}

/* 1 if the force element o says it applies no force (OpenSim 4 appliesForce false,
 * OpenSim 3 isDisabled true), 0 if not, -1 on a bad value */
static int disabled_force(ctx *x, const stance_xml_node *o)
{
    const stance_xml_node *k = stance_xml_child(o, x->v3 ? "isDisabled" : "appliesForce");
    int v;
    if (!k) return 0;
    if (stance_osim_get_bool(x, k, &v)) return -1;
    return x->v3 ? v : !v;
}

/* each object of a ControllerSet or ContactGeometrySet, skipped with a note (why) */
static int skip_set(ctx *x, const stance_xml_node *set, const char *why)
{
    const stance_xml_node *k, *o;
    char a[160];
    for (k = set->child; k; k = k->next) {
        if (!strcmp(k->name, "groups")) continue;
        if (strcmp(k->name, "objects")) return stance_osim_unsupported(x, k, set, NULL);
        for (o = k->child; o; o = o->next) stance_osim_note(x, o, "%s skipped: %s", stance_osim_desc(o, a, sizeof a), why);
    }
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
    int limit = !strcmp(o->name, "CoordinateLimitForce"), rc;
    char a[160];
    if (!strcmp(o->name, "CoordinateActuator") || !strcmp(o->name, "TorqueActuator")
        || !strcmp(o->name, "PointActuator")) {
        /* actuators other than muscles act only through a control signal, which stance
         * gives to the muscles alone: without one (OpenSim's default control 0) they
         * apply no force */
        return 0;
    }
    if (is_contact_force(o->name)) {
        stance_osim_note(x, o, "%s skipped: stance's foot contact comes from a contact folder "
                         "(params/contact, --contact)", stance_osim_desc(o, a, sizeof a));
        return 0;
    }
    if (stance_osim_is_bushing_element(o->name)) return stance_osim_read_bushing(x, o);
    if (!limit && !stance_osim_is_muscle_element(o->name)) {
        if (strstr(o->name, "Muscle"))   /* a muscle stance does not read: never dropped */
            return stance_osim_unsupported(x, o, fs, "only Millard2012EquilibriumMuscle, Thelen2003Muscle, "
                                         "CoordinateLimitForce, BushingForce, ExpressionBasedBushingForce and "
                                         "(ignored) CoordinateActuator, TorqueActuator and PointActuator are "
                                         "supported");
        if ((rc = disabled_force(x, o)) != 0) {
            if (rc < 0) return -1;
            stance_osim_note(x, o, "%s skipped: the file disables it (%s)", stance_osim_desc(o, a, sizeof a),
                             x->v3 ? "isDisabled true" : "appliesForce false");
            return 0;
        }
        if (x->opt && x->opt->skip_forces) {
            stance_osim_note(x, o, "%s skipped (--skip-forces): stance does not model this force",
                             stance_osim_desc(o, a, sizeof a));
            return 0;
        }
        return stance_osim_unsupported(x, o, fs, "only Millard2012EquilibriumMuscle, Thelen2003Muscle, "
                                     "CoordinateLimitForce, BushingForce, ExpressionBasedBushingForce and "
                                     "(ignored) CoordinateActuator, TorqueActuator and PointActuator are "
                                     "supported; --skip-forces drops it");
    }
    if (stance_osim_check_name(x, o, nm, limit ? "limit" : "muscle")) return -1;
    first = limit ? find_named(*lims, *nlims, nm) : find_named(*mus, *nmus, nm);
    if (first)
        return stance_osim_fail(x, o, "duplicate %s name '%s' (first at line %d)", limit ? "limit" : "muscle", nm,
                    first->line);
    if (!limit) return push_node(x, mus, nmus, capmus, o);
    if (push_node(x, lims, nlims, caplims, o)) return -1;
    return stance_osim_read_limit(x, o);
}

/* the muscles of list[0..n) that --keep-muscles keeps (default all), in its order */
static int read_kept_muscles(ctx *x, const stance_xml_node *const *list, int n, const stance_osim_options *opt)
{
    int i, j;
    if (!opt || !opt->keep_muscles || opt->nkeep <= 0) {
        for (i = 0; i < n; i++)
            if (stance_osim_read_muscle(x, list[i])) return -1;
        return 0;
    }
    for (j = 0; j < opt->nkeep; j++) {
        const char *want = opt->keep_muscles[j];
        const stance_xml_node *mn;
        for (i = 0; i < j; i++)
            if (!strcmp(opt->keep_muscles[i], want))
                return stance_osim_fail(x, NULL, "keep-muscles: '%s' is listed twice", want);
        mn = find_named(list, n, want);
        if (!mn) return stance_osim_fail(x, NULL,
                                         "keep-muscles: no muscle named '%s' in the model", want);
        if (stance_osim_read_muscle(x, mn)) return -1;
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
            stance_osim_unsupported(x, k, fs, NULL);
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
    const stance_xml_node *model, *ground, *grav, *bodyset, *jointset, *forceset, *defaults, *constraints;
} model_parts;

/* <OpenSimDocument Version >= 40000> holding exactly one <Model>; the model's name */
static int find_model(ctx *x, const stance_xml_node *root, model_parts *p, const char *rename)
{
    const stance_xml_node *k;
    const char *ver, *mname;
    char spaced[STANCE_NAME_MAX];
    if (strcmp(root->name, "OpenSimDocument"))
        return stance_osim_fail(x, root,
                "expected <OpenSimDocument> as the root element, got <%s>", root->name);
    ver = stance_xml_attr_get(root, "Version");
    if (!ver || atol(ver) < 30000)
        return stance_osim_fail(x, root, "<OpenSimDocument Version=\"%s\">: OpenSim 3 or 4 format (Version >= 30000) "
                             "required; convert the file with OpenSim first", ver ? ver : "");
    x->v3 = atol(ver) < 40000;
    for (k = root->child; k; k = k->next) {
        if (strcmp(k->name, "Model")) return stance_osim_unsupported(x, k, root, NULL);
        if (p->model) return stance_osim_fail(x, k, "more than one <Model> (first at line %d)",
                                              p->model->line);
        p->model = k;
    }
    if (!p->model) return stance_osim_fail(x, root, "no <Model> in <OpenSimDocument>");
    if (rename && !*rename) return stance_osim_fail(x, NULL, "--name: the model name is empty");
    mname = rename ? rename : stance_xml_attr_get(p->model, "name");
    if (!rename && mname && strchr(mname, ' ') && strlen(mname) < sizeof spaced) {
        /* OpenSim lets a name be any text: its spaces become '_' */
        char *c;
        strcpy(spaced, mname);
        for (c = spaced; *c; c++)
            if (*c == ' ') *c = '_';
        if (!stance_osim_check_name(x, p->model, spaced, "model")) {
            stance_osim_note(x, p->model, "model name '%s' imported as '%s' (spaces become _; "
                             "--name NAME gives another)", mname, spaced);
            mname = spaced;
        }
        if (x->err && x->errlen) x->err[0] = '\0';
    }
    if (rename ? stance_osim_check_name(x, NULL, mname, "model (--name)")
               : stance_osim_check_name(x, p->model, mname, "model")) {
        if (!rename) {
            size_t k = strlen(x->err);
            snprintf(x->err + k, x->errlen > k ? x->errlen - k : 0, " (give it another with --name NAME)");
        }
        return -1;
    }
    strcpy(x->m->name, mname);
    return 0;
}

/* one child of <Model>: a part we read (once), one that does not act on the model, one
 * that must be empty or say meters and N; anything else is refused */
static int model_child(ctx *x, const stance_xml_node *k, model_parts *p)
{
    const char *kn = k->name;
    char w[64];
    if (!strcmp(kn, "Ground")) { if (stance_osim_dup(x, k, p->ground)) return -1; p->ground = k; }
    else if (!strcmp(kn, "gravity")) { if (stance_osim_dup(x, k, p->grav)) return -1; p->grav = k; }
    else if (!strcmp(kn, "BodySet")) { if (stance_osim_dup(x, k, p->bodyset)) return -1; p->bodyset = k; }
    else if (!strcmp(kn, "JointSet")) { if (stance_osim_dup(x, k, p->jointset)) return -1; p->jointset = k; }
    else if (!strcmp(kn, "ForceSet")) { if (stance_osim_dup(x, k, p->forceset)) return -1; p->forceset = k; }
    else if (!strcmp(kn, "defaults")) { if (stance_osim_dup(x, k, p->defaults)) return -1; p->defaults = k; }
    else if (!strcmp(kn, "credits") || !strcmp(kn, "publications") || stance_osim_is_display(kn)) return 0;
    else if (!strcmp(kn, "MarkerSet") || !strcmp(kn, "ProbeSet")) {
        /* markers and probes do not act on the model */
        return 0;
    } else if (!strcmp(kn, "ContactGeometrySet")) {
        return skip_set(x, k, "stance's foot contact comes from a contact folder (params/contact, --contact)");
    } else if (!strcmp(kn, "length_units") || !strcmp(kn, "force_units")) {
        const char *want = kn[0] == 'l' ? "meters" : "N";
        if (stance_osim_get_word(x, k, w, sizeof w)) return -1;
        if (strcmp(w, want)) return stance_osim_fail(x, k, "<%s> must be %s, got '%s'", kn, want,
                                                     w);
    } else if (!strcmp(kn, "ControllerSet")) {
        return skip_set(x, k, "stance's controller drives the muscles");
    } else if (!strcmp(kn, "ConstraintSet")) {
        if (stance_osim_dup(x, k, p->constraints)) return -1;
        p->constraints = k;   /* osim_coupler.c */
    } else if (!strcmp(kn, "ComponentSet")) {
        return stance_osim_set_empty(x, k, "components are not supported");
    } else if (!strcmp(kn, "components")) {
        return stance_osim_components_empty(x, k);
    } else return stance_osim_unsupported(x, k, p->model, NULL);
    return 0;
}

/* the node after n in document order within root's subtree, NULL at the end */
static stance_xml_node *next_node(const stance_xml_node *root, stance_xml_node *n)
{
    if (n->child) return n->child;
    while (n && n != root) {
        if (n->next) return n->next;
        n = n->parent;
    }
    return NULL;
}

/* <defaults>: OpenSim registers each object in it as the template of its type, so an
 * object of that type that leaves out a property takes the template's. So does the
 * import: each such object gets a copy of the template's property (display ones
 * aside), which keeps the template's line for messages. */
static int apply_defaults(ctx *x, stance_xml_node *model, const stance_xml_node *defs)
{
    const stance_xml_node *d, *pr, *k;
    stance_xml_node *e;
    for (d = defs->child; d; d = d->next)
        for (e = model->child; e; e = next_node(model, e)) {
            if (e == defs) {          /* not the templates themselves */
                while (e != model && !e->next) e = e->parent;
                if (e == model) break;
                e = e->next;
            }
            if (strcmp(e->name, d->name)) continue;
            for (pr = d->child; pr; pr = pr->next) {
                stance_xml_node *c;
                if (stance_osim_is_display(pr->name)) continue;
                for (k = e->child; k; k = k->next)
                    if (!strcmp(k->name, pr->name)) break;
                if (k) continue;
                if (!(c = stance_xml_copy(pr))) return stance_osim_fail(x, e, "out of memory");
                stance_xml_append(e, c);
            }
        }
    return 0;
}

/* <Ground> may hold display properties and nothing that acts */
static int check_ground(ctx *x, const stance_xml_node *ground)
{
    const stance_xml_node *k;
    for (k = ground->child; k; k = k->next) {
        if (!strcmp(k->name, "WrapObjectSet")) {
            if (stance_osim_read_wrap_set(x, k, 0)) return -1;
        } else if (stance_osim_frame_child(x, k, ground)) return -1;
    }
    return 0;
}

/* OpenSim 3's ground, a body of the BodySet: fixed, so its mass properties do not
 * matter; it has no joint (an empty <Joint/>), display elements, an empty
 * WrapObjectSet */
static int check_ground3(ctx *x, const stance_xml_node *g)
{
    const stance_xml_node *k;
    for (k = g->child; k; k = k->next) {
        if (!strcmp(k->name, "mass") || !strcmp(k->name, "mass_center") || !strncmp(k->name, "inertia_", 8)) {
            double v[3];
            int n;
            if (stance_osim_get_vec(x, k, v, 3, &n)) return -1;
        } else if (!strcmp(k->name, "Joint")) {
            if (k->child) return stance_osim_unsupported(x, k->child, g, "ground has no joint");
        } else if (stance_osim_frame_child(x, k, g)) return -1;
    }
    return 0;
}

/* 1 if the trimmed text of n is s */
static int text_is(const stance_xml_node *n, const char *s)
{
    const char *t = n->text;
    size_t k = strlen(s);
    while (*t == ' ' || *t == '\t' || *t == '\n' || *t == '\r') t++;
    if (strncmp(t, s, k)) return 0;
    for (t += k; *t; t++)
        if (*t != ' ' && *t != '\t' && *t != '\n' && *t != '\r') return 0;
    return 1;
}

/* 1 if the joint's socket `sock` is the frame `path` (/ground, /bodyset/NAME) directly
 * or through one of the joint's PhysicalOffsetFrames */
static int socket_on(const stance_xml_node *jn, const char *sock, const char *path)
{
    const stance_xml_node *s = stance_xml_child(jn, sock), *frames = stance_xml_child(jn, "frames");
    const stance_xml_node *f;
    if (!s) return 0;
    if (text_is(s, path)) return 1;
    for (f = frames ? frames->child : NULL; f; f = f->next) {
        const char *nm = stance_xml_attr_get(f, "name");
        const stance_xml_node *sp = stance_xml_child(f, "socket_parent");
        if (nm && text_is(s, nm) && sp && text_is(sp, path)) return 1;
    }
    return 0;
}

/* whether joint jn has coordinates and each is one of platform_x, platform_y,
 * platform_z (the floor's, as export-osim writes them), each once */
static int floor_coordinates(const stance_xml_node *jn)
{
    static const char *const floor_coord[3] = { "platform_x", "platform_y", "platform_z" };
    const stance_xml_node *cs = stance_xml_child(jn, "coordinates"), *c;
    int seen[3] = { 0, 0, 0 }, n = 0, i;
    for (c = cs ? cs->child : NULL; c; c = c->next) {
        const char *nm = stance_xml_attr_get(c, "name");
        if (strcmp(c->name, "Coordinate") || !nm) return 0;
        for (i = 0; i < 3 && strcmp(nm, floor_coord[i]); i++) continue;
        if (i == 3 || seen[i]++) return 0;
        n++;
    }
    return n > 0;
}

/* The floor: a body named `platform` that a joint with coordinates among platform_x,
 * platform_y, platform_z (and no other) attaches to ground is the moving floor (as `stance
 * export-osim` writes it), which the engine models itself (the perturbation moves it,
 * params/contact touches it). It and its joint are left out. A model's own `platform`
 * on other coordinates (DeMers 2017's landing platform) is a body like any other. */
static void find_floor(ctx *x, const stance_xml_node *bodyset, const stance_xml_node *jointset)
{
    const stance_xml_node *k, *o, *body = NULL;
    for (k = bodyset->child; k; k = k->next)
        for (o = !strcmp(k->name, "objects") ? k->child : NULL; o; o = o->next) {
            const char *nm = stance_xml_attr_get(o, "name");
            if (!strcmp(o->name, "Body") && nm && !strcmp(nm, "platform")) body = o;
        }
    if (!body) return;
    for (k = jointset->child; k; k = k->next)
        for (o = !strcmp(k->name, "objects") ? k->child : NULL; o; o = o->next)
            if (socket_on(o, "socket_child_frame", "/bodyset/platform")) {
                if (socket_on(o, "socket_parent_frame", "/ground") && floor_coordinates(o)) {
                    x->floor_body = body;
                    x->floor_joint = o;
                }
                return;
            }
}

/* the <Body> elements of the BodySet, in file order, named uniquely */
static int list_bodies(ctx *x, const stance_xml_node *bodyset)
{
    const stance_xml_node *k, *o;
    int i;
    x->nfb = 0;
    for (k = bodyset->child; k; k = k->next) {
        if (!strcmp(k->name, "groups")) continue;
        if (strcmp(k->name, "objects")) return stance_osim_unsupported(x, k, bodyset, NULL);
        for (o = k->child; o; o = o->next) {
            const char *nm = stance_xml_attr_get(o, "name");
            if (o == x->floor_body) continue;
            if (strcmp(o->name, "Body")) return stance_osim_unsupported(x, o, bodyset, NULL);
            if (stance_osim_check_name(x, o, nm, "body")) return -1;
            if (x->v3 && !strcmp(nm, "ground")) {
                if (check_ground3(x, o)) return -1;
                continue;
            }
            if (!strcmp(nm, "ground")) return stance_osim_fail(x, o,
                                                               "a body may not be called 'ground'");
            for (i = 0; i < x->nfb; i++)
                if (!strcmp(x->fbody_name[i], nm)) return stance_osim_fail(x, o,
                        "duplicate body name '%s'", nm);
            if (x->nfb >= STANCE_MAX_BODY - 1)
                return stance_osim_fail(x, o, "too many bodies (max %d besides ground)",
                                        STANCE_MAX_BODY - 1);
            x->fbody[x->nfb] = o;
            x->fbody_name[x->nfb] = nm;
            x->fjoint[x->nfb] = NULL;
            x->nfb++;
        }
    }
    return 0;
}

/* OpenSim 3: the CustomJoint in each body's <Joint> */
static int list_joints3(ctx *x)
{
    int i;
    for (i = 0; i < x->nfb; i++) {
        const stance_xml_node *k, *jw = NULL, *o;
        for (k = x->fbody[i]->child; k; k = k->next)
            if (!strcmp(k->name, "Joint")) {
                if (stance_osim_dup(x, k, jw)) return -1;
                jw = k;
            }
        if (!jw || !jw->child)
            return stance_osim_fail(x, jw ? jw : x->fbody[i], "body '%s' has no joint", x->fbody_name[i]);
        o = jw->child;
        if (o->next) return stance_osim_fail(x, o->next, "<Joint> of body '%s' holds more than one joint",
                                             x->fbody_name[i]);
        if (strcmp(o->name, "CustomJoint") && strcmp(o->name, "PinJoint") && strcmp(o->name, "UniversalJoint"))
            return stance_osim_unsupported(x, o, jw, "only CustomJoint, PinJoint and UniversalJoint are supported");
        if (stance_osim_scan_joint3(x, o, i)) return -1;
    }
    return 0;
}

/* the CustomJoints: who is whose parent; every body is some joint's child */
static int list_joints(ctx *x, const stance_xml_node *jointset)
{
    const stance_xml_node *k, *o;
    int i;
    if (x->v3) {
        if (jointset) return stance_osim_unsupported(x, jointset, jointset->parent,
                                                     "an OpenSim 3 model keeps its joints in its bodies");
        return list_joints3(x);
    }
    for (k = jointset->child; k; k = k->next) {
        if (!strcmp(k->name, "groups")) continue;
        if (strcmp(k->name, "objects")) return stance_osim_unsupported(x, k, jointset, NULL);
        for (o = k->child; o; o = o->next) {
            if (o == x->floor_joint) continue;
            if (strcmp(o->name, "CustomJoint") && strcmp(o->name, "PinJoint") && strcmp(o->name, "UniversalJoint"))
                return stance_osim_unsupported(x, o, jointset, "only CustomJoint, PinJoint and UniversalJoint "
                                               "are supported");
            if (stance_osim_scan_joint(x, o)) return -1;
        }
    }
    for (i = 0; i < x->nfb; i++)
        if (!x->fjoint[i])
            return stance_osim_fail(x, x->fbody[i], "body '%s' is not the child of any joint",
                                    x->fbody_name[i]);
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
            return stance_osim_fail(x, x->fjoint[i], "%s: the joints form a loop, not a tree rooted at ground",
                        stance_osim_desc(x->fjoint[i], a, sizeof a));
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
        if (stance_osim_read_body(x, x->fbody[i], b)) return -1;
    }
    for (i = 1; i < m->nbody; i++) {
        int fi;
        for (fi = 0; fi < x->nfb; fi++)
            if (x->fmodel[fi] == i) break;
        if (stance_osim_read_joint(x, x->fjoint[fi], i)) return -1;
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
        if (c < 0) return stance_osim_fail(x, NULL, "lock: no coordinate named '%s' in the model",
                                           opt->lock[i]);
        m->coord_locked[c] = 1;
        m->coord_lock_value[c] = m->coord_default[c];
    }
    return 0;
}

static int read_model(ctx *x, stance_xml_node *root, const stance_osim_options *opt)
{
    model_parts p;
    const stance_xml_node *k;
    stance_xml_node *model;

    memset(&p, 0, sizeof p);
    if (find_model(x, root, &p, opt ? opt->name : NULL)) return -1;
    for (model = root->child; model != p.model; model = model->next) {}   /* p.model, writable */
    for (k = p.model->child; k; k = k->next)
        if (model_child(x, k, &p)) return -1;
    x->ground = p.ground;
    x->m->nbody = 1;   /* ground, for a WrapObjectSet of its own */
    if (p.ground && check_ground(x, p.ground)) return -1;
    if (p.defaults && apply_defaults(x, model, p.defaults)) return -1;
    if (stance_osim_need(x, p.model, p.grav, "gravity") || stance_osim_need(x, p.model, p.bodyset, "BodySet")
        || (!x->v3 && stance_osim_need(x, p.model, p.jointset, "JointSet")))
        return -1;
    if (!x->v3) find_floor(x, p.bodyset, p.jointset);   /* the floor stance export-osim writes (4.0) */
    if (stance_osim_get_nums(x, p.grav, x->m->gravity, 3) || list_bodies(x, p.bodyset)
        || list_joints(x, p.jointset) || order_bodies(x) || read_tree(x) || apply_locks(x, opt))
        return -1;
    stance_osim_order_wraps(x);
    if (p.constraints && stance_osim_read_constraints(x, p.constraints)) return -1;
    if (p.forceset) return read_forces(x, p.forceset, opt) ? -1 : 0;
    if (opt && opt->keep_muscles && opt->nkeep > 0)
        return stance_osim_fail(x, p.model, "keep-muscles: the model has no ForceSet");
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
    x->opt = opt;
    x->err = err;
    x->errlen = errlen;
    x->m = m;
    memset(m, 0, sizeof *m);
    if (opt && !(isfinite(opt->rigid_tendon_ratio) && opt->rigid_tendon_ratio >= 0.0)) {
        rc = stance_osim_fail(x, NULL, "rigid-tendons: RATIO must be a finite number >= 0, got %g",
                              opt->rigid_tendon_ratio);
    } else {
        rc = read_model(x, root, opt);
    }
    stance_xml_free(root);
    free(x);
    if (rc) return -1;
    if (opt && opt->rigid_tendon_ratio > 0.0) {
        int i;
        for (i = 0; i < m->nmtu; i++)
            if (m->mtu_lts[i] < opt->rigid_tendon_ratio * m->mtu_lopt[i])
                m->mtu_tendon[i] = STANCE_TENDON_RIGID;
    }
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
    if (opt && opt->name) {
        r = snprintf(buf + k, n - k, " --name %s", opt->name);
        if (r < 0 || (size_t)r >= n - k) return -1;
        k += (size_t)r;
    }
    if (opt && opt->skip_forces) {
        r = snprintf(buf + k, n - k, " --skip-forces");
        if (r < 0 || (size_t)r >= n - k) return -1;
        k += (size_t)r;
    }
    if (opt && opt->keep_muscles && opt->nkeep > 0) {
        r = snprintf(buf + k, n - k, " --keep-muscles <%d muscles>", opt->nkeep);
        if (r < 0 || (size_t)r >= n - k) return -1;
        k += (size_t)r;
    }
    if (opt && opt->rigid_tendon_ratio > 0.0) {
        int p = 1;                      /* the fewest digits that give the ratio back */
        while (p < 17) {
            char t[40];
            snprintf(t, sizeof t, "%.*g", p, opt->rigid_tendon_ratio);
            if (strtod(t, NULL) == opt->rigid_tendon_ratio) break;
            p++;
        }
        r = snprintf(buf + k, n - k, " --rigid-tendons %.*g", p, opt->rigid_tendon_ratio);
        if (r < 0 || (size_t)r >= n - k) return -1;
    }
    return 0;
}
