/* stance — OpenSim import, the ConstraintSet: a CoordinateCouplerConstraint holds its
 * dependent coordinate at scale_factor * f(independent coordinate); the model folder
 * keeps the dependent one as a coupled coordinate (include/stance/model/model.h), not a
 * degree of freedom. The function becomes a named function (the constraint's name; a
 * scale factor other than 1 a multiplier of it). A constraint that is not enforced does
 * nothing and is skipped; any other kind of constraint is refused
 * (src/import/osim_import.c has the rules). */
#include "stance/import/osim.h"
#include "import/osim_internal.h"

#include <stdio.h>
#include <string.h>

#include "io/xml.h"

/* the coordinate named by the text of n */
static int coord_of(ctx *x, const stance_xml_node *n, const stance_xml_node *cc, int *c)
{
    char w[STANCE_NAME_MAX + 16], a[160];
    const char *s;
    int words = 0, in = 0;
    for (s = n->text; *s; s++) {
        int sp = (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r');
        if (!sp && !in) words++;
        in = !sp;
    }
    if (words != 1)
        return stance_osim_fail(x, n, "%s: <%s> must name exactly one coordinate (a coupler of several "
                                "independent coordinates is not supported)", stance_osim_desc(cc, a, sizeof a), n->name);
    if (stance_osim_get_word(x, n, w, sizeof w)) return -1;
    *c = stance_coord_index(x->m, w);
    if (*c < 0) return stance_osim_fail(x, n, "%s: <%s>: no coordinate '%s' in the JointSet",
                                        stance_osim_desc(cc, a, sizeof a), n->name, w);
    return 0;
}

static int read_coupler(ctx *x, const stance_xml_node *cc)
{
    stance_model *m = x->m;
    const stance_xml_node *k, *en = NULL, *fnw = NULL, *ind = NULL, *dep = NULL, *sc = NULL, *dis = NULL, *fn;
    const char *nm = stance_xml_attr_get(cc, "name");
    double scale = 1.0;
    int enforced = 1, ic, dc, f;
    char a[160];
    if (stance_osim_check_name(x, cc, nm, "constraint")) return -1;
    if (stance_func_index(m, nm) >= 0)
        return stance_osim_fail(x, cc, "%s: its name is already the name of a function",
                                stance_osim_desc(cc, a, sizeof a));
    for (k = cc->child; k; k = k->next) {
        if (!strcmp(k->name, "isEnforced")) { if (stance_osim_dup(x, k, en)) return -1; en = k; }
        else if (!strcmp(k->name, "isDisabled")) { if (stance_osim_dup(x, k, dis)) return -1; dis = k; }
        else if (!strcmp(k->name, "coupled_coordinates_function")) { if (stance_osim_dup(x, k, fnw)) return -1; fnw = k; }
        else if (!strcmp(k->name, "independent_coordinate_names")) { if (stance_osim_dup(x, k, ind)) return -1; ind = k; }
        else if (!strcmp(k->name, "dependent_coordinate_name")) { if (stance_osim_dup(x, k, dep)) return -1; dep = k; }
        else if (!strcmp(k->name, "scale_factor")) { if (stance_osim_dup(x, k, sc)) return -1; sc = k; }
        else if (stance_osim_is_display(k->name)) continue;
        else return stance_osim_unsupported(x, k, cc, NULL);
    }
    if (en && stance_osim_get_bool(x, en, &enforced)) return -1;
    if (dis) {
        int v;
        if (stance_osim_get_bool(x, dis, &v)) return -1;
        if (v) enforced = 0;
    }
    if (!enforced) return 0;
    if (stance_osim_need(x, cc, fnw, "coupled_coordinates_function") || stance_osim_need(x, cc, ind, "independent_coordinate_names")
        || stance_osim_need(x, cc, dep, "dependent_coordinate_name"))
        return -1;
    if (sc && stance_osim_get_nums(x, sc, &scale, 1)) return -1;
    if (coord_of(x, ind, cc, &ic) || coord_of(x, dep, cc, &dc)) return -1;
    if (ic == dc) return stance_osim_fail(x, dep, "%s: a coordinate cannot follow itself", stance_osim_desc(cc, a, sizeof a));
    if (m->coord_coupled[dc])
        return stance_osim_fail(x, dep, "%s: coordinate '%s' already follows another constraint",
                                stance_osim_desc(cc, a, sizeof a), m->coord_name[dc]);
    if (m->coord_coupled[ic])
        return stance_osim_fail(x, ind, "%s: the independent coordinate '%s' follows another constraint "
                                "(chains of couplers are not supported)", stance_osim_desc(cc, a, sizeof a), m->coord_name[ic]);
    if (m->coord_locked[dc])
        return stance_osim_fail(x, dep, "%s: the dependent coordinate '%s' is locked (locked in the file or "
                                "by --lock): it cannot also follow the coupler", stance_osim_desc(cc, a, sizeof a),
                                m->coord_name[dc]);
    {
        int j;
        for (j = 0; j < m->ncoord; j++)
            if (m->coord_coupled[j] && m->coord_couple_coord[j] == dc)
                return stance_osim_fail(x, dep, "%s: '%s' is the independent coordinate of another coupler "
                                        "(chains of couplers are not supported)", stance_osim_desc(cc, a, sizeof a),
                                        m->coord_name[dc]);
    }
    if (stance_osim_wrapped_function(x, fnw, &fn)) return -1;
    if (scale == 1.0) {
        f = stance_osim_read_function(x, fn, nm, 1);
        if (f < 0) return -1;
    } else {
        char base[STANCE_NAME_MAX + 8];
        int b;
        snprintf(base, sizeof base, "%s.base", nm);
        b = stance_osim_read_function(x, fn, base, 1);
        if (b < 0) return -1;
        if (m->nfunc >= STANCE_MAX_FUNC) return stance_osim_fail(x, cc, "too many functions (max %d)", STANCE_MAX_FUNC);
        f = m->nfunc++;
        strcpy(m->func_name[f], nm);
        m->func_type[f] = STANCE_FN_MULTIPLIER;
        m->func_a[f] = scale;
        m->func_b[f] = 0.0;
        m->func_base[f] = b;
        m->func_knotadr[f] = m->func_nknot[f] = 0;
    }
    m->coord_coupled[dc] = 1;
    m->coord_couple_coord[dc] = ic;
    m->coord_couple_func[dc] = f;
    return 0;
}

int stance_osim_read_constraints(ctx *x, const stance_xml_node *set)
{
    const stance_xml_node *k, *o;
    for (k = set->child; k; k = k->next) {
        if (!strcmp(k->name, "groups")) continue;
        if (strcmp(k->name, "objects")) return stance_osim_unsupported(x, k, set, NULL);
        for (o = k->child; o; o = o->next) {
            if (strcmp(o->name, "CoordinateCouplerConstraint"))
                return stance_osim_unsupported(x, o, set, "only CoordinateCouplerConstraint is supported");
            if (read_coupler(x, o)) return -1;
        }
    }
    return 0;
}
