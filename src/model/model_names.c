/* stance — names in a model: the lookups by name (include/stance/model/model.h), the
 * rules a name obeys, the names of the joint axes, the core muscle lines and the further
 * muscle parameters, and the paths of a model folder's files. */
#include "stance/model/model.h"
#include "model/model_internal.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

const char *const stance_axis_name[6] = {
    "rotation1", "rotation2", "rotation3", "translation1", "translation2", "translation3"
};

/* the five core muscle lines, in file order */
const char *const stance_mtu_core_name[5] = {
    "max_isometric_force", "optimal_fiber_length", "tendon_slack_length",
    "pennation_angle_at_optimal", "max_contraction_velocity"
};

/* ------------------------------------------------------------------ names and paths */

/* DIR/NAME into buf; -1 if it does not fit */
int stance_model_join_path(char *buf, size_t len, const char *dir, const char *pre,
                           const char *name, const char *suf)
{
    size_t n = strlen(dir);
    const char *sep = (n > 0 && dir[n - 1] == '/') ? "" : "/";
    int k = snprintf(buf, len, "%s%s%s%s%s", dir, sep, pre, name, suf);
    return (k < 0 || (size_t)k >= len) ? -1 : 0;
}

const char *stance_name_problem(const char *s)
{
    size_t i, n = strlen(s);
    if (n == 0) return "is empty";
    if (n >= STANCE_NAME_MAX) return "is too long (47 bytes max)";
    for (i = 0; i < n; i++) {
        char c = s[i];
        int ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9')
                 || c == '_' || c == '.' || c == '-';
        if (!ok) return "has a bad character (names are letters, digits and _ . -)";
    }
    return NULL;
}

const char *stance_model_name_problem(const char *s)
{
    const char *why = stance_name_problem(s);
    if (!why && strcmp(s, "-") == 0) return "is `-`, which is reserved for \"none\"";
    return why;
}

/* ------------------------------------------------------------------ lookups */

/* index of name among names[from .. n-1]; -1 if absent */
static int name_find(const char (*names)[STANCE_NAME_MAX], int from, int n, const char *name)
{
    int i;
    for (i = from; i < n; i++)
        if (strcmp(names[i], name) == 0) return i;
    return -1;
}

int stance_body_index(const stance_model *m, const char *name)
{
    return name_find(m->body_name, 0, m->nbody, name);
}

int stance_coord_index(const stance_model *m, const char *name)
{
    return name_find(m->coord_name, 0, m->ncoord, name);
}

int stance_func_index(const stance_model *m, const char *name)
{
    if (name[0] == '\0') return -1;
    return name_find(m->func_name, 0, m->nfunc, name);
}

int stance_mtu_index(const stance_model *m, const char *name)
{
    return name_find(m->mtu_name, 0, m->nmtu, name);
}

int stance_wrap_index(const stance_model *m, const char *name)
{
    return name_find(m->wrap_name, 0, m->nwrap, name);
}

int stance_bush_index(const stance_model *m, const char *name)
{
    return name_find(m->bush_name, 0, m->nbush, name);
}

int stance_wrap_quadrant_parse(const char *s, int *axis, int *sign)
{
    const char *c = s;
    int sg = 1;
    if (!strcmp(s, "all") || !strcmp(s, "ALL") || !strcmp(s, "All")) {
        *axis = 0;
        *sign = 0;
        return 0;
    }
    if (*c == '+' || *c == '-') sg = *c++ == '-' ? -1 : 1;
    if (c[0] == '\0' || c[1] != '\0') return -1;
    if (*c == 'x' || *c == 'X') *axis = 0;
    else if (*c == 'y' || *c == 'Y') *axis = 1;
    else if (*c == 'z' || *c == 'Z') *axis = 2;
    else return -1;
    *sign = sg;
    return 0;
}

const char *stance_wrap_quadrant_name(int axis, int sign)
{
    static const char *const pos[3] = { "+x", "+y", "+z" }, *const neg[3] = { "-x", "-y", "-z" };
    if (sign == 0 || axis < 0 || axis > 2) return "all";
    return sign > 0 ? pos[axis] : neg[axis];
}

int stance_wrap_method_parse(const char *s, int *method)
{
    static const char *const names[3][3] = { { "hybrid", "Hybrid", "HYBRID" },
                                             { "midpoint", "Midpoint", "MIDPOINT" },
                                             { "axial", "Axial", "AXIAL" } };
    int k, j;
    for (k = 0; k < 3; k++)
        for (j = 0; j < 3; j++)
            if (!strcmp(s, names[k][j])) {
                *method = k;
                return 0;
            }
    return -1;
}

const char *stance_wrap_method_name(int method)
{
    static const char *const names[3] = { "hybrid", "midpoint", "axial" };
    return method >= 0 && method < 3 ? names[method] : "hybrid";
}

int stance_joint_index(const stance_model *m, int upto, const char *name)
{
    return name_find(m->jnt_name, 1, upto, name);
}

void stance_model_free(stance_model *m)
{
    free(m);
}
