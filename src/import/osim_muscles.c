/* stance — OpenSim import, the muscles: Millard2012EquilibriumMuscle and
 * Thelen2003Muscle with their curves, and their paths of fixed, conditional and moving
 * points (src/import/osim_import.c has the entry point and the rules). */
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

/* ----------------------------------------------------------------- muscles */

/* OpenSim 3's <body>NAME</body>: ground (-1) or a body of the BodySet */
static int body_by_name(ctx *x, const stance_xml_node *n, int *fidx)
{
    char w[STANCE_NAME_MAX + 16];
    int i;
    if (stance_osim_get_word(x, n, w, sizeof w)) return -1;
    if (!strcmp(w, "ground")) { *fidx = -1; return 0; }
    for (i = 0; i < x->nfb; i++)
        if (!strcmp(x->fbody_name[i], w)) { *fidx = i; return 0; }
    return stance_osim_fail(x, n, "<%s>: no body '%s' in the BodySet", n->name, w);
}

/* "/jointset/JOINT/COORD" (OpenSim 3: "COORD") → coordinate index */
static int coord_from_path(ctx *x, const stance_xml_node *n, int *c)
{
    stance_model *m = x->m;
    char w[160], *slash;
    int i;
    if (stance_osim_get_word(x, n, w, sizeof w)) return -1;
    if (x->v3) {
        if ((i = stance_coord_index(m, w)) < 0) return stance_osim_fail(x, n, "<%s>: no coordinate '%s'", n->name, w);
        *c = i;
        return 0;
    }
    if (strncmp(w, "/jointset/", 10) || !(slash = strchr(w + 10, '/')))
        return stance_osim_fail(x, n, "<%s>: expected /jointset/JOINT/COORDINATE, got '%s'",
                                n->name, w);
    *slash = '\0';
    for (i = 0; i < m->ncoord; i++)
        if (!strcmp(m->coord_name[i], slash + 1)) {
            if (strcmp(m->jnt_name[m->coord_joint[i]], w + 10))
                return stance_osim_fail(x, n, "<%s>: coordinate '%s' belongs to joint '%s', not '%s'", n->name, slash + 1,
                            m->jnt_name[m->coord_joint[i]], w + 10);
            *c = i;
            return 0;
        }
    return stance_osim_fail(x, n, "<%s>: no coordinate '%s'", n->name, slash + 1);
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
    else return stance_osim_unsupported(x, pn, pn->parent,
            "supported: PathPoint, ConditionalPathPoint, MovingPathPoint");
    if (m->npath >= STANCE_MAX_PATH) return stance_osim_fail(x, pn,
            "too many path points (max %d)", STANCE_MAX_PATH);
    for (k = pn->child; k; k = k->next) {
        const char *kn = k->name;
        if (!strcmp(kn, x->v3 ? "body" : "socket_parent_frame")) { if (stance_osim_dup(x, k, pf)) return -1; pf = k; }
        else if (x->v3 && type == STANCE_PATH_MOVING && !strcmp(kn, "location")) continue;   /* unused */
        else if (type != STANCE_PATH_MOVING && !strcmp(kn, "location")) { if (stance_osim_dup(x, k, loc)) return -1; loc = k; }
        else if (type == STANCE_PATH_CONDITIONAL && !strcmp(kn, x->v3 ? "coordinate" : "socket_coordinate")) {
            if (stance_osim_dup(x, k, sc)) return -1;
            sc = k;
        } else if (type == STANCE_PATH_CONDITIONAL && !strcmp(kn, "range")) { if (stance_osim_dup(x, k, rg)) return -1; rg = k; }
        else if (type == STANCE_PATH_MOVING && !x->v3 && !strncmp(kn, "socket_", 7) && kn[7] >= 'x' && kn[7] <= 'z'
                 && !strcmp(kn + 8, "_coordinate")) {
            if (stance_osim_dup(x, k, mc[kn[7] - 'x'])) return -1;
            mc[kn[7] - 'x'] = k;
        } else if (type == STANCE_PATH_MOVING && x->v3 && kn[0] >= 'x' && kn[0] <= 'z' && !strcmp(kn + 1, "_coordinate")) {
            if (stance_osim_dup(x, k, mc[kn[0] - 'x'])) return -1;
            mc[kn[0] - 'x'] = k;
        } else if (type == STANCE_PATH_MOVING && kn[0] >= 'x' && kn[0] <= 'z' && !strcmp(kn + 1, "_location")) {
            if (stance_osim_dup(x, k, ml[kn[0] - 'x'])) return -1;
            ml[kn[0] - 'x'] = k;
        } else if (stance_osim_is_display(kn)) continue;
        else return stance_osim_unsupported(x, k, pn, NULL);
    }
    if (stance_osim_need(x, pn, pf, x->v3 ? "body" : "socket_parent_frame")) return -1;
    if (x->v3 ? body_by_name(x, pf, &fb) : stance_osim_body_from_path(x, pf, &fb)) return -1;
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
        if (stance_osim_need(x, pn, loc, "location")) return -1;
        if (stance_osim_get_nums(x, loc, m->path_pos[p], 3)) return -1;
    }
    if (type == STANCE_PATH_CONDITIONAL) {
        if (stance_osim_need(x, pn, sc, x->v3 ? "coordinate" : "socket_coordinate")
            || stance_osim_need(x, pn, rg, "range"))
            return -1;
        if (coord_from_path(x, sc, &m->path_coord[p])) return -1;
        if (stance_osim_get_nums(x, rg, m->path_range[p], 2)) return -1;
        if (m->path_range[p][0] > m->path_range[p][1])
            return stance_osim_fail(x, rg, "%s: range minimum > maximum",
                                    stance_osim_desc(pn, a, sizeof a));
    }
    if (type == STANCE_PATH_MOVING) {
        if (pname && *pname) snprintf(base, sizeof base, "%s", pname);
        else snprintf(base, sizeof base, "%s-P%d", muscle, index + 1);
        for (i = 0; i < 3; i++) {
            const char *cn4[3] = { "socket_x_coordinate", "socket_y_coordinate", "socket_z_coordinate" };
            const char *cn3[3] = { "x_coordinate", "y_coordinate", "z_coordinate" };
            const char *const *cn = x->v3 ? cn3 : cn4;
            const char *ln[3] = { "x_location", "y_location", "z_location" };
            const stance_xml_node *fn;
            char fname[STANCE_NAME_MAX + 24];
            int f;
            if (stance_osim_need(x, pn, mc[i], cn[i]) || stance_osim_need(x, pn, ml[i], ln[i])) return -1;
            if (coord_from_path(x, mc[i], &m->path_mcoord[p][i])) return -1;
            if (stance_osim_wrapped_function(x, ml[i], &fn)) return -1;
            snprintf(fname, sizeof fname, "%s.%c", base, 'x' + i);
            if (stance_osim_check_name(x, pn, fname, "function")) return -1;
            f = stance_osim_read_function(x, fn, fname, 1);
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
        if (!strcmp(k->name, "PathPointSet")) { if (stance_osim_dup(x, k, pps)) return -1; pps = k; }
        else if (!strcmp(k->name, "PathWrapSet")) { if (stance_osim_dup(x, k, pws)) return -1; pws = k; }
        else if (stance_osim_is_display(k->name) || !strcmp(k->name, "default_color")) continue;
        else return stance_osim_unsupported(x, k, gp, NULL);
    }
    if (stance_osim_need(x, gp, pps, "PathPointSet")) return -1;
    m->mtu_pathadr[u] = m->npath;
    for (k = pps->child; k; k = k->next) {
        const stance_xml_node *pt;
        if (!strcmp(k->name, "groups")) continue;
        if (strcmp(k->name, "objects")) return stance_osim_unsupported(x, k, pps, NULL);
        for (pt = k->child; pt; pt = pt->next)
            if (read_point(x, pt, muscle, m->npath - m->mtu_pathadr[u])) return -1;
    }
    m->mtu_npath[u] = m->npath - m->mtu_pathadr[u];
    if (m->mtu_npath[u] < 2)
        return stance_osim_fail(x, pps, "muscle %s: %d path point%s (at least 2 needed)", muscle, m->mtu_npath[u],
                    m->mtu_npath[u] == 1 ? "" : "s");
    return stance_osim_read_path_wraps(x, pws, u);   /* osim_wrap.c */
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
                return stance_osim_fail(x, k, "duplicate <%s> in <%s>", k->name, k->parent->name);
            if (stance_osim_get_nums(x, k, &param[map->param], 1)) return -1;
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
        if (r == 0) return stance_osim_unsupported(x, k, cv, NULL);
    }
    return 0;
}

int stance_osim_read_muscle(ctx *x, const stance_xml_node *mn)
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
    if (m->nmtu >= STANCE_MAX_MTU) return stance_osim_fail(x, mn, "too many muscles (max %d)",
                                                           STANCE_MAX_MTU);
    u = m->nmtu;
    strcpy(m->mtu_name[u], name);
    m->mtu_type[u] = millard ? STANCE_MTU_MILLARD2012 : STANCE_MTU_THELEN2003;
    for (i = 0; i < STANCE_MP_COUNT; i++) m->mtu_param[u][i] = NAN;
    m->mtu_tendon[u] = STANCE_TENDON_COMPLIANT;
    for (k = mn->child; k; k = k->next) {
        int r;
        for (i = 0; i < 5; i++)
            if (!strcmp(k->name, core_names[i])) break;
        if (i < 5) {
            if (stance_osim_dup(x, k, core[i])) return -1;
            core[i] = k;
            continue;
        }
        if (!strcmp(k->name, "GeometryPath")) { if (stance_osim_dup(x, k, gp)) return -1; gp = k; continue; }
        if (!strcmp(k->name, "appliesForce") || (x->v3 && !strcmp(k->name, "isDisabled"))) {
            int v;
            if (stance_osim_get_bool(x, k, &v)) return -1;
            if (k->name[0] == 'i') v = !v;   /* OpenSim 3: isDisabled */
            if (!v) return stance_osim_fail(x, k, "%s: disabled muscles (appliesForce false) are not supported; leave it "
                                      "out with --keep-muscles", stance_osim_desc(mn, a, sizeof a));
            continue;
        }
        if (!strcmp(k->name, "ignore_tendon_compliance")) {
            int v;
            if (stance_osim_get_bool(x, k, &v)) return -1;
            m->mtu_tendon[u] = v ? STANCE_TENDON_RIGID : STANCE_TENDON_COMPLIANT;
            continue;
        }
        if (!strcmp(k->name, "ignore_activation_dynamics")) {
            int v;
            if (stance_osim_get_bool(x, k, &v)) return -1;
            if (v) return stance_osim_fail(x, k, "%s: <%s> true is not supported",
                                           stance_osim_desc(mn, a, sizeof a), k->name);
            continue;
        }
        /* optimal_force only scales static-optimization/CMC controls; min_control and
         * max_control only bound what a controller may choose (OpenSim's muscles do not
         * clamp their excitation to them); default_fiber_length, and a Thelen muscle's
         * default_activation, are initial values of states the simulation sets itself */
        if (!strcmp(k->name, "optimal_force") || !strcmp(k->name, "default_fiber_length")
            || !strcmp(k->name, "min_control") || !strcmp(k->name, "max_control")
            || (!millard && !strcmp(k->name, "default_activation"))) {
            double v;
            if (stance_osim_get_nums(x, k, &v, 1)) return -1;
            continue;
        }
        r = map_param(x, k, millard ? millard_map : thelen_map, m->mtu_param[u]);
        if (r < 0) return -1;
        if (r) continue;
        if (millard && !strcmp(k->name, "ActiveForceLengthCurve")) r = read_curve(x, k, afl_map, m->mtu_param[u]);
        else if (millard && !strcmp(k->name, "ForceVelocityCurve")) r = read_curve(x, k, fv_map, m->mtu_param[u]);
        else if (millard && !strcmp(k->name, "FiberForceLengthCurve")) r = read_curve(x, k, fpe_map, m->mtu_param[u]);
        else if (millard && !strcmp(k->name, "TendonForceLengthCurve")) r = read_curve(x, k, tfl_map, m->mtu_param[u]);
        else return stance_osim_unsupported(x, k, mn, NULL);
        if (r) return -1;
    }
    for (i = 0; i < 5; i++) {
        if (i == 4 && !core[i]) {
            core_v[i] = 10.0;   /* OpenSim's Muscle default, optimal fiber lengths per second */
            continue;
        }
        if (stance_osim_need(x, mn, core[i], core_names[i])) return -1;
        if (stance_osim_get_nums(x, core[i], &core_v[i], 1)) return -1;
    }
    m->mtu_fmax[u] = core_v[0];
    m->mtu_lopt[u] = core_v[1];
    m->mtu_lts[u] = core_v[2];
    m->mtu_penn[u] = core_v[3];
    m->mtu_vmax[u] = core_v[4];
    if (stance_osim_need(x, mn, gp, "GeometryPath")) return -1;
    m->nmtu++;
    if (read_path(x, gp, u)) { m->nmtu--; return -1; }
    return 0;
}

int stance_osim_is_muscle_element(const char *name)
{
    return !strcmp(name, "Millard2012EquilibriumMuscle") || !strcmp(name, "Thelen2003Muscle");
}
