/* stance tests — small models built inline, exercising every joint feature:
 * a 6-coordinate ground-pelvis CustomJoint as OpenSim's, ball joints with offset and
 * oriented frames, a knee whose translations are SimmSplines of its angle, an oblique
 * ankle axis, a locked coordinate, a multiplier function. */
#ifndef STANCE_TEST_FIXTURE_H
#define STANCE_TEST_FIXTURE_H

#include <stdlib.h>
#include <string.h>

#include "stance/model/model.h"

static inline int fx_func(stance_model *m, const char *name, int type, double a, double b)
{
    int f = m->nfunc++;
    strcpy(m->func_name[f], name);
    m->func_type[f] = type;
    m->func_a[f] = a;
    m->func_b[f] = b;
    m->func_base[f] = -1;
    m->func_knotadr[f] = m->nknot;
    m->func_nknot[f] = 0;
    return f;
}

static inline int fx_spline(stance_model *m, const char *name, int n, const double *x, const double *y)
{
    int f = fx_func(m, name, STANCE_FN_SIMM_SPLINE, 0, 0), i;
    for (i = 0; i < n; i++) {
        m->knot_x[m->nknot] = x[i];
        m->knot_y[m->nknot] = y[i];
        m->nknot++;
    }
    m->func_nknot[f] = n;
    return f;
}

static inline int fx_body(stance_model *m, const char *name, int parent, double mass,
                   double cx, double cy, double cz, double ixx, double iyy, double izz,
                   double ixy, double ixz, double iyz)
{
    int b = m->nbody++, k;
    strcpy(m->body_name[b], name);
    m->body_parent[b] = parent;
    m->body_mass[b] = mass;
    m->body_com[b][0] = cx; m->body_com[b][1] = cy; m->body_com[b][2] = cz;
    m->body_inertia[b][0] = ixx; m->body_inertia[b][1] = iyy; m->body_inertia[b][2] = izz;
    m->body_inertia[b][3] = ixy; m->body_inertia[b][4] = ixz; m->body_inertia[b][5] = iyz;
    strcpy(m->jnt_name[b], name);
    for (k = 0; k < 6; k++) {
        m->jnt_axis_coord[b][k] = -1;
        m->jnt_axis_func[b][k] = -1;
        m->jnt_axis[b][k][k % 3] = 1.0;
    }
    return b;
}

static inline void fx_frames(stance_model *m, int b, const double pp[3], const double po[3],
                      const double cp[3], const double co[3])
{
    memcpy(m->jnt_parent_pos[b], pp, 3 * sizeof(double));
    memcpy(m->jnt_parent_ori[b], po, 3 * sizeof(double));
    memcpy(m->jnt_child_pos[b], cp, 3 * sizeof(double));
    memcpy(m->jnt_child_ori[b], co, 3 * sizeof(double));
}

static inline int fx_coord(stance_model *m, const char *name, int b, int type, double def,
                    double lo, double hi)
{
    int c = m->ncoord++;
    strcpy(m->coord_name[c], name);
    m->coord_joint[c] = b;
    m->coord_type[c] = type;
    m->coord_default[c] = def;
    m->coord_range[c][0] = lo;
    m->coord_range[c][1] = hi;
    m->coord_lock_value[c] = def;
    return c;
}

static inline void fx_axis(stance_model *m, int b, int k, double x, double y, double z, int c, int f)
{
    m->jnt_axis[b][k][0] = x; m->jnt_axis[b][k][1] = y; m->jnt_axis[b][k][2] = z;
    m->jnt_axis_coord[b][k] = c;
    m->jnt_axis_func[b][k] = f;
}

/* the fixture: returns a finalized heap model, or NULL (message in err) */
static inline stance_model *fixture_model(char *err, size_t errlen)
{
    static const double z3[3] = { 0, 0, 0 };
    stance_model *m = calloc(1, sizeof *m);
    int lin, pel, fem, tib, foot, tor, c;
    if (!m) return NULL;
    strcpy(m->name, "fixture");
    m->gravity[1] = -9.80665;
    strcpy(m->body_name[0], "ground");
    m->body_parent[0] = -1;
    m->nbody = 1;
    lin = fx_func(m, "", STANCE_FN_LINEAR, 1.0, 0.0);

    /* ground -> pelvis: Rz(tilt) Rx(list) Ry(rot), then tx, ty, tz along ground axes */
    pel = fx_body(m, "pelvis", 0, 11.777, -0.0707, 0, 0, 0.1028, 0.0871, 0.0579, 0.001, -0.002, 0.003);
    fx_frames(m, pel, z3, z3, z3, z3);
    c = fx_coord(m, "pelvis_tilt", pel, STANCE_COORD_ROTATIONAL, 0, -1.57, 1.57);
    fx_axis(m, pel, 0, 0, 0, 1, c, lin);
    c = fx_coord(m, "pelvis_list", pel, STANCE_COORD_ROTATIONAL, 0, -1.57, 1.57);
    fx_axis(m, pel, 1, 1, 0, 0, c, lin);
    c = fx_coord(m, "pelvis_rotation", pel, STANCE_COORD_ROTATIONAL, 0, -1.57, 1.57);
    fx_axis(m, pel, 2, 0, 1, 0, c, lin);
    c = fx_coord(m, "pelvis_tx", pel, STANCE_COORD_TRANSLATIONAL, 0, -5, 5);
    fx_axis(m, pel, 3, 1, 0, 0, c, lin);
    c = fx_coord(m, "pelvis_ty", pel, STANCE_COORD_TRANSLATIONAL, 0.95, -1, 2);
    fx_axis(m, pel, 4, 0, 1, 0, c, lin);
    c = fx_coord(m, "pelvis_tz", pel, STANCE_COORD_TRANSLATIONAL, 0, -3, 3);
    fx_axis(m, pel, 5, 0, 0, 1, c, lin);

    /* pelvis -> femur: ball joint, offset and oriented parent frame, non-unit axis */
    fem = fx_body(m, "femur", pel, 9.3, 0, -0.17, 0, 0.1339, 0.0351, 0.1412, 0, 0, 0);
    {
        double pp[3] = { -0.0707, -0.0661, 0.0835 }, po[3] = { 0.1, -0.2, 0.3 };
        double cp[3] = { 0.01, 0.02, -0.01 }, co[3] = { -0.05, 0.1, 0.02 };
        fx_frames(m, fem, pp, po, cp, co);
    }
    c = fx_coord(m, "hip_flexion", fem, STANCE_COORD_ROTATIONAL, 0, -2.09, 2.09);
    fx_axis(m, fem, 0, 0, 0, 2.0, c, lin);
    c = fx_coord(m, "hip_adduction", fem, STANCE_COORD_ROTATIONAL, 0, -2.09, 2.09);
    fx_axis(m, fem, 1, 1, 0, 0, c, lin);
    c = fx_coord(m, "hip_rotation", fem, STANCE_COORD_ROTATIONAL, 0, -2.09, 2.09);
    fx_axis(m, fem, 2, 0, 1, 0, c, lin);

    /* femur -> tibia: the gait2392 knee, translations are SimmSplines of the angle */
    tib = fx_body(m, "tibia", fem, 3.7, 0, -0.1867, 0, 0.0504, 0.0051, 0.0511, 0, 0, 0);
    fx_frames(m, tib, z3, z3, z3, z3);
    c = fx_coord(m, "knee_angle", tib, STANCE_COORD_ROTATIONAL, 0, -2.0944, 0.1745);
    fx_axis(m, tib, 0, 0, 0, 1, c, lin);
    fx_axis(m, tib, 1, 0, 1, 0, -1, -1);
    fx_axis(m, tib, 2, 1, 0, 0, -1, -1);
    {
        static const double x1[] = { -2.0944, -1.74533, -1.39626, -1.0472, -0.698132, -0.349066,
                                     -0.174533, 0.197344, 0.337395, 0.490178, 1.52146, 2.0944 };
        static const double y1[] = { -0.0032, 0.00179, 0.00411, 0.0041, 0.00212, -0.001, -0.0031,
                                     -0.005227, -0.005435, -0.005574, -0.005435, -0.00525 };
        static const double x2[] = { -2.0944, -1.22173, -0.523599, -0.349066, -0.174533, 0.159149, 2.0944 };
        static const double y2[] = { -0.4226, -0.4082, -0.399, -0.3976, -0.3966, -0.395264, -0.396 };
        int s1 = fx_spline(m, "knee.translation1", 12, x1, y1);
        int s2 = fx_spline(m, "knee.translation2", 7, x2, y2);
        int s3 = fx_func(m, "knee.translation2.scaled", STANCE_FN_MULTIPLIER, 1.05, 0);
        m->func_base[s3] = s2;
        fx_axis(m, tib, 3, 1, 0, 0, c, s1);
        fx_axis(m, tib, 4, 0, 1, 0, c, s3);
        fx_axis(m, tib, 5, 0, 0, 1, -1, -1);
    }

    /* tibia -> foot: oblique ankle axis, offset child frame, plus a locked coordinate */
    foot = fx_body(m, "foot", tib, 1.25, 0.1, 0.03, 0, 0.0014, 0.0039, 0.0041, 0.0002, 0, 0);
    {
        double pp[3] = { 0, -0.43, 0 }, co[3] = { 0.2, 0, -0.1 }, cp[3] = { 0.03, 0.01, 0.0 };
        fx_frames(m, foot, pp, z3, cp, co);
    }
    c = fx_coord(m, "ankle_angle", foot, STANCE_COORD_ROTATIONAL, 0, -0.7, 0.5);
    fx_axis(m, foot, 0, -0.105, -0.174, 0.979, c, lin);
    c = fx_coord(m, "foot_twist", foot, STANCE_COORD_ROTATIONAL, 0.1, -0.5, 0.5);
    m->coord_locked[c] = 1;
    m->coord_lock_value[c] = 0.15;
    fx_axis(m, foot, 1, 0.787, 0.605, -0.121, c, lin);
    fx_axis(m, foot, 2, 0, 1, 0, -1, -1);

    /* pelvis -> torso: three rotations, second and third through constant offsets */
    tor = fx_body(m, "torso", pel, 34.24, -0.03, 0.32, 0, 1.4745, 0.7555, 1.4314, 0, 0, 0);
    {
        double pp[3] = { -0.1007, 0.0815, 0 };
        fx_frames(m, tor, pp, z3, z3, z3);
    }
    c = fx_coord(m, "lumbar_extension", tor, STANCE_COORD_ROTATIONAL, 0, -1.57, 1.57);
    fx_axis(m, tor, 0, 0, 0, 1, c, lin);
    c = fx_coord(m, "lumbar_bending", tor, STANCE_COORD_ROTATIONAL, 0, -1.57, 1.57);
    fx_axis(m, tor, 1, 1, 0, 0, c, lin);
    c = fx_coord(m, "lumbar_rotation", tor, STANCE_COORD_ROTATIONAL, 0, -1.57, 1.57);
    fx_axis(m, tor, 2, 0, 1, 0, c, lin);

    if (stance_model_finalize(m, err, errlen) != 0) {
        free(m);
        return NULL;
    }
    return m;
}

#endif
