/* stance — OpenSim import, wrapping: the WrapObjectSet of a body (WrapCylinder,
 * WrapSphere, WrapEllipsoid) and the PathWrapSet of a muscle's GeometryPath
 * (src/import/osim_import.c has the entry point and the rules).
 *
 * A wrap object that is not <active> never acts (OpenSim skips it when it computes a
 * path), so it is not imported and the path wraps that name it are dropped. A PathWrap's
 * <method> (hybrid, midpoint, axial) chooses how OpenSim wraps an ellipsoid; it is kept
 * for every path wrap and has no effect on a cylinder or sphere. */
#include "stance/import/osim.h"
#include "import/osim_internal.h"

#include <string.h>

#include "io/xml.h"

/* elements of a wrap object that only draw it */
static int wrap_display(const char *name)
{
    return stance_osim_is_display(name) || !strcmp(name, "display_preference")
           || !strcmp(name, "color");
}

/* the <active> flag of a wrap object element (true when absent) */
static int wrap_active(ctx *x, const stance_xml_node *o, int *active)
{
    const stance_xml_node *k = stance_xml_child(o, "active");
    *active = 1;
    return k ? stance_osim_get_bool(x, k, active) : 0;
}

/* one WrapCylinder / WrapSphere / WrapEllipsoid into the model's wrap surfaces, fixed
 * in body b */
static int read_wrap_object(ctx *x, const stance_xml_node *o, int b)
{
    stance_model *m = x->m;
    const stance_xml_node *k, *rot = NULL, *tr = NULL, *quad = NULL, *rad = NULL, *len = NULL, *act = NULL;
    const stance_xml_node *dims = NULL;
    const char *nm = stance_xml_attr_get(o, "name");
    int cyl = !strcmp(o->name, "WrapCylinder"), ell = !strcmp(o->name, "WrapEllipsoid"), w = m->nwrap;
    int active = 1, j;
    char q[16], a[160];
    if (!cyl && !ell && strcmp(o->name, "WrapSphere"))
        return stance_osim_unsupported(x, o, o->parent,
                                       "only WrapCylinder, WrapSphere and WrapEllipsoid are supported");
    if (stance_osim_check_name(x, o, nm, "wrap object")) return -1;
    for (k = o->child; k; k = k->next) {
        if (!strcmp(k->name, "active")) { if (stance_osim_dup(x, k, act)) return -1; act = k; }
        else if (!strcmp(k->name, "xyz_body_rotation")) { if (stance_osim_dup(x, k, rot)) return -1; rot = k; }
        else if (!strcmp(k->name, "translation")) { if (stance_osim_dup(x, k, tr)) return -1; tr = k; }
        else if (!strcmp(k->name, "quadrant")) { if (stance_osim_dup(x, k, quad)) return -1; quad = k; }
        else if (!ell && !strcmp(k->name, "radius")) { if (stance_osim_dup(x, k, rad)) return -1; rad = k; }
        else if (ell && !strcmp(k->name, "dimensions")) { if (stance_osim_dup(x, k, dims)) return -1; dims = k; }
        else if (cyl && !strcmp(k->name, "length")) { if (stance_osim_dup(x, k, len)) return -1; len = k; }
        else if (wrap_display(k->name)) continue;
        else return stance_osim_unsupported(x, k, o, NULL);
    }
    if (act && stance_osim_get_bool(x, act, &active)) return -1;
    if (!active) return 0;
    if (stance_wrap_index(m, nm) >= 0)
        return stance_osim_fail(x, o, "duplicate wrap object name '%s'", nm);
    if (w >= STANCE_MAX_WRAP) return stance_osim_fail(x, o, "too many wrap objects (max %d)", STANCE_MAX_WRAP);
    /* OpenSim's defaults: no rotation, no translation, all quadrants */
    memset(m->wrap_pos[w], 0, sizeof m->wrap_pos[w]);
    memset(m->wrap_ori[w], 0, sizeof m->wrap_ori[w]);
    m->wrap_axis[w] = m->wrap_sign[w] = 0;
    m->wrap_length[w] = 0.0;
    m->wrap_radius[w] = 0.0;
    memset(m->wrap_dim[w], 0, sizeof m->wrap_dim[w]);
    if (rot && stance_osim_get_nums(x, rot, m->wrap_ori[w], 3)) return -1;
    if (tr && stance_osim_get_nums(x, tr, m->wrap_pos[w], 3)) return -1;
    if (quad) {
        if (stance_osim_get_word(x, quad, q, sizeof q)) return -1;
        if (strcmp(q, "Unassigned") && stance_wrap_quadrant_parse(q, &m->wrap_axis[w], &m->wrap_sign[w]))
            return stance_osim_fail(x, quad, "%s: <quadrant> must be all, +x, -x, +y, -y, +z or -z, got '%s'",
                                    stance_osim_desc(o, a, sizeof a), q);
        if (cyl && m->wrap_sign[w] != 0 && m->wrap_axis[w] == 2)
            return stance_osim_fail(x, quad, "%s: a cylinder's quadrant must be across its axis (x or y), "
                                    "got '%s'", stance_osim_desc(o, a, sizeof a), q);
    }
    if (ell) {
        /* OpenSim's default: 0.05 m along each axis */
        for (j = 0; j < 3; j++) m->wrap_dim[w][j] = 0.05;
        if (dims && stance_osim_get_nums(x, dims, m->wrap_dim[w], 3)) return -1;
        for (j = 0; j < 3; j++)
            if (!(m->wrap_dim[w][j] > 0.0))
                return stance_osim_fail(x, dims, "%s: <dimensions> must be three numbers > 0",
                                        stance_osim_desc(o, a, sizeof a));
    } else {
        if (stance_osim_need(x, o, rad, "radius") || (cyl && stance_osim_need(x, o, len, "length"))) return -1;
        if (stance_osim_get_nums(x, rad, &m->wrap_radius[w], 1)) return -1;
        if (!(m->wrap_radius[w] > 0.0))
            return stance_osim_fail(x, rad, "%s: <radius> must be > 0", stance_osim_desc(o, a, sizeof a));
    }
    if (cyl) {
        if (stance_osim_get_nums(x, len, &m->wrap_length[w], 1)) return -1;
        if (!(m->wrap_length[w] > 0.0))
            return stance_osim_fail(x, len, "%s: <length> must be > 0", stance_osim_desc(o, a, sizeof a));
    }
    strcpy(m->wrap_name[w], nm);
    m->wrap_type[w] = cyl ? STANCE_WRAP_CYLINDER : ell ? STANCE_WRAP_ELLIPSOID : STANCE_WRAP_SPHERE;
    m->wrap_body[w] = b;
    m->nwrap++;
    return 0;
}

int stance_osim_read_wrap_set(ctx *x, const stance_xml_node *set, int b)
{
    const stance_xml_node *k, *o;
    for (k = set->child; k; k = k->next) {
        if (!strcmp(k->name, "groups")) continue;
        if (strcmp(k->name, "objects")) return stance_osim_unsupported(x, k, set, NULL);
        for (o = k->child; o; o = o->next)
            if (read_wrap_object(x, o, b)) return -1;
    }
    return 0;
}

/* the wrap surfaces in body order (stable: each body's in file order), as the export
 * writes them, so that a folder comes back from export and import the same */
void stance_osim_order_wraps(ctx *x)
{
    stance_model *m = x->m;
    int i, j;
    for (i = 1; i < m->nwrap; i++)
        for (j = i; j > 0 && m->wrap_body[j - 1] > m->wrap_body[j]; j--) {
            char nm[STANCE_NAME_MAX];
            double t[3], r;
            int k;
            memcpy(nm, m->wrap_name[j], sizeof nm);
            memcpy(m->wrap_name[j], m->wrap_name[j - 1], sizeof nm);
            memcpy(m->wrap_name[j - 1], nm, sizeof nm);
            k = m->wrap_type[j]; m->wrap_type[j] = m->wrap_type[j - 1]; m->wrap_type[j - 1] = k;
            k = m->wrap_body[j]; m->wrap_body[j] = m->wrap_body[j - 1]; m->wrap_body[j - 1] = k;
            k = m->wrap_axis[j]; m->wrap_axis[j] = m->wrap_axis[j - 1]; m->wrap_axis[j - 1] = k;
            k = m->wrap_sign[j]; m->wrap_sign[j] = m->wrap_sign[j - 1]; m->wrap_sign[j - 1] = k;
            memcpy(t, m->wrap_pos[j], sizeof t);
            memcpy(m->wrap_pos[j], m->wrap_pos[j - 1], sizeof t);
            memcpy(m->wrap_pos[j - 1], t, sizeof t);
            memcpy(t, m->wrap_ori[j], sizeof t);
            memcpy(m->wrap_ori[j], m->wrap_ori[j - 1], sizeof t);
            memcpy(m->wrap_ori[j - 1], t, sizeof t);
            r = m->wrap_radius[j]; m->wrap_radius[j] = m->wrap_radius[j - 1]; m->wrap_radius[j - 1] = r;
            r = m->wrap_length[j]; m->wrap_length[j] = m->wrap_length[j - 1]; m->wrap_length[j - 1] = r;
            memcpy(t, m->wrap_dim[j], sizeof t);
            memcpy(m->wrap_dim[j], m->wrap_dim[j - 1], sizeof t);
            memcpy(m->wrap_dim[j - 1], t, sizeof t);
        }
}

/* is there a wrap object named nm (on a body of the BodySet or on ground) that is not
 * active */
static int inactive_wrap(ctx *x, const char *nm)
{
    int i;
    for (i = 0; i <= x->nfb; i++) {
        const stance_xml_node *node = i < x->nfb ? x->fbody[i] : x->ground, *set, *k, *o;
        if (!node) continue;
        for (set = node->child; set; set = set->next) {
            if (strcmp(set->name, "WrapObjectSet")) continue;
            for (k = set->child; k; k = k->next)
                for (o = strcmp(k->name, "objects") ? NULL : k->child; o; o = o->next) {
                    const char *on = stance_xml_attr_get(o, "name");
                    int active = 1;
                    if (on && !strcmp(on, nm) && wrap_active(x, o, &active) == 0 && !active) return 1;
                }
        }
    }
    return 0;
}

/* one PathWrap of muscle i: its wrap object, method and range */
static int read_path_wrap(ctx *x, const stance_xml_node *pw, int i)
{
    stance_model *m = x->m;
    const stance_xml_node *k, *wo = NULL, *me = NULL, *rg = NULL;
    char wn[STANCE_NAME_MAX + 16], meth[32], a[160];
    double r[2];
    int w, e = m->npwrap, j, method = STANCE_WRAP_HYBRID;
    if (strcmp(pw->name, "PathWrap")) return stance_osim_unsupported(x, pw, pw->parent, NULL);
    for (k = pw->child; k; k = k->next) {
        if (!strcmp(k->name, "wrap_object")) { if (stance_osim_dup(x, k, wo)) return -1; wo = k; }
        else if (!strcmp(k->name, "method")) { if (stance_osim_dup(x, k, me)) return -1; me = k; }
        else if (!strcmp(k->name, "range")) { if (stance_osim_dup(x, k, rg)) return -1; rg = k; }
        else if (stance_osim_is_display(k->name)) continue;
        else return stance_osim_unsupported(x, k, pw, NULL);
    }
    if (stance_osim_need(x, pw, wo, "wrap_object")) return -1;
    if (me) {
        if (stance_osim_get_word(x, me, meth, sizeof meth)) return -1;
        if (strcmp(meth, "Unassigned") && stance_wrap_method_parse(meth, &method))
            return stance_osim_fail(x, me, "%s: <method> must be hybrid, midpoint or axial, got '%s'",
                                    stance_osim_desc(pw, a, sizeof a), meth);
    }
    r[0] = r[1] = -1.0;   /* OpenSim's default: the whole path */
    if (rg && stance_osim_get_nums(x, rg, r, 2)) return -1;
    for (j = 0; j < 2; j++) {
        if (r[j] != (double)(int)r[j])
            return stance_osim_fail(x, rg, "%s: <range> must be two whole numbers", stance_osim_desc(pw, a, sizeof a));
        if (r[j] < 1.0) r[j] = -1.0;   /* below 1: the path's first / last point */
        if (r[j] > m->mtu_npath[i])
            return stance_osim_fail(x, rg, "%s: <range> %g is beyond the path's %d points",
                                    stance_osim_desc(pw, a, sizeof a), r[j], m->mtu_npath[i]);
    }
    if (r[0] > 0 && r[1] > 0 && !(r[0] < r[1]))
        return stance_osim_fail(x, rg, "%s: <range> %g %g: the first point must come before the last",
                                stance_osim_desc(pw, a, sizeof a), r[0], r[1]);
    if (stance_osim_get_word(x, wo, wn, sizeof wn)) return -1;
    w = stance_wrap_index(m, wn);
    if (w < 0) {
        if (inactive_wrap(x, wn)) return 0;
        return stance_osim_fail(x, wo, "%s: no wrap object named '%s' on any body",
                                stance_osim_desc(pw, a, sizeof a), wn);
    }
    for (j = m->mtu_wrapadr[i]; j < e; j++)
        if (m->pwrap_wrap[j] == w)
            return stance_osim_fail(x, wo, "%s: wrap object '%s' is already in this path",
                                    stance_osim_desc(pw, a, sizeof a), wn);
    if (e >= STANCE_MAX_PWRAP) return stance_osim_fail(x, pw, "too many path wraps (max %d)", STANCE_MAX_PWRAP);
    m->pwrap_wrap[e] = w;
    m->pwrap_method[e] = method;
    m->pwrap_range[e][0] = (int)r[0];
    m->pwrap_range[e][1] = (int)r[1];
    m->npwrap++;
    m->mtu_nwrap[i]++;
    return 0;
}

int stance_osim_read_path_wraps(ctx *x, const stance_xml_node *set, int i)
{
    const stance_xml_node *k, *o;
    x->m->mtu_wrapadr[i] = x->m->npwrap;
    x->m->mtu_nwrap[i] = 0;
    if (!set) return 0;
    for (k = set->child; k; k = k->next) {
        if (!strcmp(k->name, "groups")) continue;
        if (strcmp(k->name, "objects")) return stance_osim_unsupported(x, k, set, NULL);
        for (o = k->child; o; o = o->next)
            if (read_path_wrap(x, o, i)) return -1;
    }
    return 0;
}
