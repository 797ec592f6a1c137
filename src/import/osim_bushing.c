/* stance — OpenSim import, bushings: a BushingForce (stiffness and damping) or an
 * ExpressionBasedBushingForce (the Mx ... Fz expressions and damping) between two
 * frames, into the model's bushings (include/stance/model/model.h; the force is
 * src/dynamics/bushing.c). OpenSim 3 names the two bodies and places each frame in its
 * body (body_1, location_body_1, orientation_body_1, ...); OpenSim 4 names two frames
 * (socket_frame1, socket_frame2), each /ground, /bodyset/NAME or one of the force's own
 * PhysicalOffsetFrames (<frames>). An absent value is OpenSim's default: frames at the
 * body origin, stiffness and damping 0, an expression "0.0". OpenSim removes the white
 * space of an expression before it parses it; so does the import. */
#include "stance/import/osim.h"
#include "stance/math/expr.h"
#include "import/osim_internal.h"

#include <stdio.h>
#include <string.h>

#include "io/xml.h"

int stance_osim_is_bushing_element(const char *name)
{
    return !strcmp(name, "BushingForce") || !strcmp(name, "ExpressionBasedBushingForce");
}

/* the children a bushing reads, by kind */
enum {
    P_BODY1, P_BODY2, P_LOC1, P_ORI1, P_LOC2, P_ORI2,       /* OpenSim 3 */
    P_SOCK1, P_SOCK2, P_FRAMES,                             /* OpenSim 4 */
    P_ROT_K, P_TR_K, P_ROT_C, P_TR_C,                       /* linear (damping: both) */
    P_EXPR0, P_N = P_EXPR0 + 6
};

static const char *const prop_name[P_N] = {
    "body_1", "body_2", "location_body_1", "orientation_body_1", "location_body_2",
    "orientation_body_2", "socket_frame1", "socket_frame2", "frames", "rotational_stiffness",
    "translational_stiffness", "rotational_damping", "translational_damping", "Mx_expression",
    "My_expression", "Mz_expression", "Fx_expression", "Fy_expression", "Fz_expression"
};

/* 1 if property p belongs to a bushing of this kind in this layout */
static int prop_allowed(const ctx *x, int p, int expr)
{
    if (p <= P_ORI2) return x->v3;
    if (p <= P_FRAMES) return !x->v3;
    if (p == P_ROT_K || p == P_TR_K) return !expr;
    if (p >= P_EXPR0) return expr;
    return 1;
}

/* sort the children of bn into prop; *disabled from isDisabled / appliesForce */
static int scan(ctx *x, const stance_xml_node *bn, int expr, const stance_xml_node *prop[P_N], int *disabled)
{
    const stance_xml_node *k, *onoff = NULL;
    int p, v;
    *disabled = 0;
    for (p = 0; p < P_N; p++) prop[p] = NULL;
    for (k = bn->child; k; k = k->next) {
        for (p = 0; p < P_N; p++)
            if (!strcmp(k->name, prop_name[p]) && prop_allowed(x, p, expr)) break;
        if (p < P_N) {
            if (stance_osim_dup(x, k, prop[p])) return -1;
            prop[p] = k;
        } else if (!strcmp(k->name, x->v3 ? "isDisabled" : "appliesForce")) {
            if (stance_osim_dup(x, k, onoff) || stance_osim_get_bool(x, k, &v)) return -1;
            onoff = k;
            *disabled = x->v3 ? v : !v;
        } else if (expr && (!strcmp(k->name, "moment_visual_scale") || !strcmp(k->name, "force_visual_scale")
                            || !strcmp(k->name, "visual_aspect_ratio"))) {
            continue;   /* how the GUI draws the force */
        } else if (stance_osim_is_display(k->name)) {
            continue;
        } else if (!strcmp(k->name, "components")) {
            if (stance_osim_components_empty(x, k)) return -1;
        } else
            return stance_osim_unsupported(x, k, bn, NULL);
    }
    return 0;
}

/* OpenSim 3: body `which` (0, 1) by name, its frame's location and orientation */
static int frame3(ctx *x, const stance_xml_node *bn, const stance_xml_node *const prop[P_N], int which,
                  int *b, double pos[3], double ori[3])
{
    const stance_xml_node *bp = prop[P_BODY1 + which], *lp = prop[which ? P_LOC2 : P_LOC1],
                          *op = prop[which ? P_ORI2 : P_ORI1];
    char w[STANCE_NAME_MAX + 16], a[160];
    if (stance_osim_need(x, bn, bp, prop_name[P_BODY1 + which])) return -1;
    if (stance_osim_get_word(x, bp, w, sizeof w)) return -1;
    *b = stance_body_index(x->m, w);
    if (*b < 0)
        return stance_osim_fail(x, bp, "%s: <%s>: no body '%s' in the BodySet", stance_osim_desc(bn, a, sizeof a),
                                bp->name, w);
    pos[0] = pos[1] = pos[2] = ori[0] = ori[1] = ori[2] = 0.0;
    if (lp && stance_osim_get_nums(x, lp, pos, 3)) return -1;
    if (op && stance_osim_get_nums(x, op, ori, 3)) return -1;
    return 0;
}

/* OpenSim 4: the frame socket `which` names */
static int frame4(ctx *x, const stance_xml_node *bn, const stance_xml_node *const prop[P_N], int which,
                  int *b, double pos[3], double ori[3])
{
    const stance_xml_node *sp = prop[P_SOCK1 + which], *f;
    int fidx;
    if (stance_osim_need(x, bn, sp, prop_name[P_SOCK1 + which])) return -1;
    for (f = prop[P_FRAMES] ? prop[P_FRAMES]->child : NULL; f; f = f->next)
        if (strcmp(f->name, "PhysicalOffsetFrame"))
            return stance_osim_unsupported(x, f, prop[P_FRAMES], "only PhysicalOffsetFrame is supported");
    if (stance_osim_resolve_frame(x, bn, sp, prop[P_FRAMES], &fidx, pos, ori)) return -1;
    *b = fidx < 0 ? 0 : x->fmodel[fidx];
    return 0;
}

/* three values >= 0 of property p (absent: 0) into v */
static int three(ctx *x, const stance_xml_node *bn, const stance_xml_node *n, double v[3])
{
    char a[160];
    int i;
    v[0] = v[1] = v[2] = 0.0;
    if (!n) return 0;
    if (stance_osim_get_nums(x, n, v, 3)) return -1;
    for (i = 0; i < 3; i++)
        if (!(v[i] >= 0.0))
            return stance_osim_fail(x, n, "%s: <%s>: expected values >= 0, got %.17g %.17g %.17g",
                                    stance_osim_desc(bn, a, sizeof a), n->name, v[0], v[1], v[2]);
    return 0;
}

/* expression e of bushing k: the text of n without its white space (absent: "0.0"),
 * compiled once to check it (the model's finalize compiles it for good) */
static int expression(ctx *x, const stance_xml_node *bn, const stance_xml_node *n, int k, int e)
{
    stance_model *m = x->m;
    char *out = m->bush_expr[k][e], why[200], a[160];
    int orig[STANCE_BUSH_EXPR], len = 0, i, pos, n0 = m->nexop;
    const char *s = n ? n->text : "0.0";
    for (i = 0; s[i]; i++) {
        char c = s[i];
        if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f') continue;
        if (len >= STANCE_BUSH_EXPR - 1)
            return stance_osim_fail(x, n, "%s: <%s>: longer than %d characters", stance_osim_desc(bn, a, sizeof a),
                                    n->name, STANCE_BUSH_EXPR - 1);
        orig[len] = i;
        out[len++] = c;
    }
    out[len] = '\0';
    if (stance_bush_compile(m, k, e, &pos, why, sizeof why)) {
        int at = pos >= 1 && pos <= len ? orig[pos - 1] + 1 : pos;
        return stance_osim_fail(x, n, "%s: <%s>: character %d of '%s': %s", stance_osim_desc(bn, a, sizeof a),
                                n->name, at, s, why);
    }
    m->nexop = n0;
    return 0;
}

int stance_osim_read_bushing(ctx *x, const stance_xml_node *bn)
{
    stance_model *m = x->m;
    const stance_xml_node *prop[P_N];
    const char *nm = stance_xml_attr_get(bn, "name");
    const int expr = !strcmp(bn->name, "ExpressionBasedBushingForce");
    double v[3];
    char a[160];
    int disabled, j, k = m->nbush;
    if (scan(x, bn, expr, prop, &disabled)) return -1;
    if (disabled) {
        stance_osim_note(x, bn, "%s skipped: the file disables it (%s)", stance_osim_desc(bn, a, sizeof a),
                         x->v3 ? "isDisabled true" : "appliesForce false");
        return 0;
    }
    if (stance_osim_check_name(x, bn, nm, "bushing")) return -1;
    if (stance_bush_index(m, nm) >= 0)
        return stance_osim_fail(x, bn, "duplicate bushing name '%s'", nm);
    if (k >= STANCE_MAX_BUSH) return stance_osim_fail(x, bn, "too many bushings (max %d)", STANCE_MAX_BUSH);
    memset(m->bush_k[k], 0, sizeof m->bush_k[k]);
    memset(m->bush_expr[k], 0, sizeof m->bush_expr[k]);
    strcpy(m->bush_name[k], nm);
    m->bush_type[k] = expr ? STANCE_BUSH_EXPRESSION : STANCE_BUSH_LINEAR;
    for (j = 0; j < 2; j++)
        if ((x->v3 ? frame3 : frame4)(x, bn, prop, j, &m->bush_body[k][j], m->bush_pos[k][j], m->bush_ori[k][j]))
            return -1;
    if (m->bush_body[k][0] == m->bush_body[k][1])
        return stance_osim_fail(x, bn, "%s: both frames are on body '%s'", stance_osim_desc(bn, a, sizeof a),
                                m->body_name[m->bush_body[k][0]]);
    if (!expr) {
        if (three(x, bn, prop[P_ROT_K], v)) return -1;
        memcpy(m->bush_k[k], v, sizeof v);
        if (three(x, bn, prop[P_TR_K], v)) return -1;
        memcpy(m->bush_k[k] + 3, v, sizeof v);
    }
    if (three(x, bn, prop[P_ROT_C], v)) return -1;
    memcpy(m->bush_c[k], v, sizeof v);
    if (three(x, bn, prop[P_TR_C], v)) return -1;
    memcpy(m->bush_c[k] + 3, v, sizeof v);
    for (j = 0; expr && j < 6; j++)
        if (expression(x, bn, prop[P_EXPR0 + j], k, j)) return -1;
    m->nbush++;
    return 0;
}
