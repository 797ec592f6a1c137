/* stance — OpenSim import, the joints with fixed axes: a PinJoint turns about the z axis
 * of its joint frames (one coordinate); a UniversalJoint turns about their x axis, then
 * about the y axis so turned (two coordinates, OpenSim's Rotation1X, Rotation2Y). Each
 * becomes the CustomJoint it is: its coordinates drive rotation axes through the
 * identity, the other axes are zero (src/import/osim_import.c has the rules). */
#include "stance/import/osim.h"
#include "import/osim_internal.h"

#include <string.h>

#include "io/xml.h"

/* an anonymous f = x, the identity OpenSim uses for a coordinate's own axis */
static int identity_func(ctx *x, const stance_xml_node *n)
{
    stance_model *m = x->m;
    int f = m->nfunc;
    if (f >= STANCE_MAX_FUNC) return stance_osim_fail(x, n, "too many functions (max %d)", STANCE_MAX_FUNC);
    m->func_name[f][0] = '\0';
    m->func_type[f] = STANCE_FN_LINEAR;
    m->func_a[f] = 1.0;
    m->func_b[f] = 0.0;
    m->func_base[f] = -1;
    m->func_knotadr[f] = m->func_nknot[f] = 0;
    m->nfunc++;
    return f;
}

int stance_osim_read_pin_joint(ctx *x, const stance_xml_node *jn, int b)
{
    /* rotation axes in order: a pin's z (then x, y unused), a universal's x then y */
    static const double pin_axes[3][3] = { { 0, 0, 1 }, { 1, 0, 0 }, { 0, 1, 0 } };
    static const double uni_axes[3][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
    static const double tr_axes[3][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
    stance_model *m = x->m;
    const stance_xml_node *k, *coords = NULL, *cset = NULL;
    const char *jname = stance_xml_attr_get(jn, "name");
    int pin = !strcmp(jn->name, "PinJoint"), want, first = m->ncoord, i;
    const double (*rax)[3];
    char a[160];
    if (!pin && strcmp(jn->name, "UniversalJoint"))
        return stance_osim_unsupported(x, jn, jn->parent, "only CustomJoint, PinJoint and UniversalJoint are supported");
    want = pin ? 1 : 2;
    rax = pin ? pin_axes : uni_axes;
    if (stance_osim_check_name(x, jn, jname, "joint")) return -1;
    for (i = 1; i < b; i++)
        if (!strcmp(m->jnt_name[i], jname)) return stance_osim_fail(x, jn, "duplicate joint name '%s'", jname);
    strcpy(m->jnt_name[b], jname);
    for (k = jn->child; k; k = k->next) {
        int r = stance_osim_joint_child(x, k, jn, &cset, &coords);
        if (r < 0) return -1;
        if (!r) return stance_osim_unsupported(x, k, jn, NULL);
    }
    if (stance_osim_need(x, cset ? cset : jn, coords, x->v3 ? (cset ? "objects" : "CoordinateSet") : "coordinates"))
        return -1;
    for (k = coords->child; k; k = k->next) {
        if (strcmp(k->name, "Coordinate")) return stance_osim_unsupported(x, k, coords, NULL);
        if (m->ncoord - first >= want)
            return stance_osim_fail(x, k, "%s: a %s has %d coordinate%s", stance_osim_desc(jn, a, sizeof a),
                                    jn->name, want, want == 1 ? "" : "s");
        if (stance_osim_read_coordinate(x, k, b)) return -1;
    }
    if (m->ncoord - first != want)
        return stance_osim_fail(x, coords, "%s: a %s has %d coordinate%s, got %d", stance_osim_desc(jn, a, sizeof a),
                                jn->name, want, want == 1 ? "" : "s", m->ncoord - first);
    for (i = 0; i < 3; i++) {
        int f = -1;
        memcpy(m->jnt_axis[b][i], rax[i], sizeof m->jnt_axis[b][i]);
        memcpy(m->jnt_axis[b][3 + i], tr_axes[i], sizeof m->jnt_axis[b][3 + i]);
        m->jnt_axis_coord[b][i] = i < want ? first + i : -1;
        m->jnt_axis_coord[b][3 + i] = -1;
        m->jnt_axis_func[b][3 + i] = -1;
        if (i < want && (f = identity_func(x, jn)) < 0) return -1;
        m->jnt_axis_func[b][i] = f;
    }
    for (i = first; i < m->ncoord; i++) m->coord_type[i] = STANCE_COORD_ROTATIONAL;
    return 0;
}
