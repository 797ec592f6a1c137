/* stance — the model: everything that is constant during a run.
 *
 * One stance_model is loaded (or imported) once and then only read; every engine
 * function takes it as `const stance_model *m`, so threads share it without locks.
 * Arrays are flat, fixed capacity, prefixed by the object they describe
 * (body_, jnt_, coord_, func_, knot_, mtu_, path_), with their shape in the comment.
 *
 * Units are SI (m, kg, s, rad, N). Body 0 is ground. Body b > 0 is attached to its
 * parent by joint b (joint index == child body index), so the bodies form a tree
 * listed parents-before-children (loader and importer guarantee this order).
 *
 * Frames (OpenSim 4 semantics): the child body frame in ground is
 *   X_ground_child = X_ground_parent * P * J(q) * C^-1
 * where P = (jnt_parent_pos, jnt_parent_rot) places the joint's parent frame in the
 * parent body, C = (jnt_child_pos, jnt_child_rot) places the joint's child frame in the
 * child body, and J(q) is the CustomJoint's SpatialTransform:
 *   rotation R = R(a0, f0) R(a1, f1) R(a2, f2)   (successive, body-fixed),
 *   translation p = f3 a3 + f4 a4 + f5 a5        (along axes of the unrotated parent frame),
 * with a_k the (normalised) axes and f_k = func_k(coord_k). Rotation matrices here map
 * vectors from the child/local frame into the parent frame: v_parent = R v_local.
 */
#ifndef STANCE_MODEL_H
#define STANCE_MODEL_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_NAME_MAX   48     /* bytes of a name, including the terminating NUL */
#define STANCE_MAX_BODY   32     /* ground included */
#define STANCE_MAX_COORD  64
#define STANCE_MAX_FUNC   1024
#define STANCE_MAX_KNOT   8192
#define STANCE_MAX_FCOEF  16384  /* polynomial coefficients and GCVSpline Taylor coefficients */
#define STANCE_GCV_MAX_HALF_ORDER 4   /* GCVSpline half_order 1..4 (degree 1, 3, 5, 7) */
#define STANCE_MAX_MTU    128
#define STANCE_MAX_PATH   1024   /* path points, all muscles together */
#define STANCE_MAX_LIMIT  64     /* coordinate limit forces */
#define STANCE_MAX_WRAP   64     /* wrap surfaces */
#define STANCE_MAX_PWRAP  256    /* path wraps, all muscles together */
#define STANCE_MAX_MTU_POINTS 32 /* points of one muscle's path, 2 per acting wrap included */
#define STANCE_MAX_BUSH   16     /* bushings                                          */
#define STANCE_BUSH_EXPR  256    /* bytes of a bushing's expression, NUL included      */
#define STANCE_MAX_EXOP   4096   /* compiled expression instructions, all bushings together */
#define STANCE_ERR_MAX    512    /* size of a caller's error buffer that never truncates */

/* kinds of function of one coordinate */
typedef enum {
    STANCE_FN_CONSTANT = 0,   /* f = a                                              */
    STANCE_FN_LINEAR,         /* f = a x + b                                        */
    STANCE_FN_SIMM_SPLINE,    /* OpenSim SimmSpline: cubic, FMM end conditions      */
    STANCE_FN_NATURAL_SPLINE, /* natural cubic spline: f'' = 0 at both ends         */
    STANCE_FN_MULTIPLIER,     /* f = a * base(x) (OpenSim MultiplierFunction)       */
    STANCE_FN_PIECEWISE_LINEAR,   /* OpenSim PiecewiseLinearFunction (knots)        */
    STANCE_FN_PIECEWISE_CONSTANT, /* OpenSim PiecewiseConstantFunction (knots)      */
    STANCE_FN_POLYNOMIAL,     /* OpenSim PolynomialFunction: coefficients in fcoef  */
    STANCE_FN_GCV_SPLINE      /* OpenSim GCVSpline (error_variance 0): the natural
                                 interpolating spline of degree 2 order - 1        */
} stance_fn_type;

typedef enum { STANCE_COORD_ROTATIONAL = 0, STANCE_COORD_TRANSLATIONAL = 1 } stance_coord_type;

typedef enum {
    STANCE_MTU_MILLARD2012 = 0,  /* Millard2012EquilibriumMuscle */
    STANCE_MTU_THELEN2003 = 1    /* Thelen2003Muscle (imported and kept, not simulated) */
} stance_mtu_type;

/* kinds of wrap surface (src/muscle/wrap.c) */
typedef enum {
    STANCE_WRAP_CYLINDER = 0,    /* WrapCylinder: axis z of its frame, centred      */
    STANCE_WRAP_SPHERE = 1,      /* WrapSphere: centred on its frame's origin       */
    STANCE_WRAP_ELLIPSOID = 2    /* WrapEllipsoid: centred, semi-axes along x, y, z */
} stance_wrap_type;

/* how a path wrap picks an ellipsoid's wrapping plane (OpenSim's PathWrap method) */
typedef enum {
    STANCE_WRAP_HYBRID = 0,      /* the most parallel axis, the fan, or their blend  */
    STANCE_WRAP_MIDPOINT = 1,    /* the closest point to the chord's midpoint        */
    STANCE_WRAP_AXIAL = 2        /* the most parallel axis alone                      */
} stance_wrap_method;

/* kinds of bushing (src/dynamics/bushing.c) */
typedef enum {
    STANCE_BUSH_LINEAR = 0,      /* BushingForce: f = -(k q + c qdot)                  */
    STANCE_BUSH_EXPRESSION = 1   /* ExpressionBasedBushingForce: f_i = -(E_i(q) + c_i qdot_i) */
} stance_bush_type;

typedef enum {
    STANCE_PATH_FIXED = 0,       /* PathPoint: fixed in its body                     */
    STANCE_PATH_CONDITIONAL = 1, /* ConditionalPathPoint: active while coord in range */
    STANCE_PATH_MOVING = 2       /* MovingPathPoint: x, y, z are functions of coords */
} stance_path_type;

/* How a muscle's tendon is simulated (a model folder's tendons.txt: `tendon MUSCLE
 * compliant|rigid`; no line, or no file, is compliant). Compliant is
 * OpenSim's default; rigid is OpenSim's ignore_tendon_compliance true: the fiber length
 * follows from the path length, with no fiber-length state (src/muscle/muscle.c). */
typedef enum {
    STANCE_TENDON_COMPLIANT = 0, /* elastic tendon, fiber length a state             */
    STANCE_TENDON_RIGID = 1      /* inextensible tendon at its slack length          */
} stance_tendon;

/* Muscle parameters beyond the five core ones, by index into mtu_param.
 * NaN means "not set by the model file": the muscle module then uses OpenSim's default
 * (documented in params/README.md). Names are those of the OpenSim XML elements. */
typedef enum {
    /* Millard2012EquilibriumMuscle */
    STANCE_MP_FIBER_DAMPING = 0,            /* fiber_damping                           */
    STANCE_MP_DEFAULT_ACTIVATION,           /* default_activation                      */
    STANCE_MP_MINIMUM_ACTIVATION,           /* minimum_activation                      */
    STANCE_MP_ACTIVATION_TIME_CONSTANT,     /* activation_time_constant (s)            */
    STANCE_MP_DEACTIVATION_TIME_CONSTANT,   /* deactivation_time_constant (s)          */
    STANCE_MP_AFL_MIN_ACTIVE_LENGTH,        /* ActiveForceLengthCurve/min_norm_active_fiber_length */
    STANCE_MP_AFL_TRANSITION_LENGTH,        /* .../transition_norm_fiber_length        */
    STANCE_MP_AFL_MAX_ACTIVE_LENGTH,        /* .../max_norm_active_fiber_length        */
    STANCE_MP_AFL_SHALLOW_ASCENDING_SLOPE,  /* .../shallow_ascending_slope             */
    STANCE_MP_AFL_MINIMUM_VALUE,            /* .../minimum_value                       */
    STANCE_MP_FV_CONCENTRIC_SLOPE_AT_VMAX,  /* ForceVelocityCurve/concentric_slope_at_vmax */
    STANCE_MP_FV_CONCENTRIC_SLOPE_NEAR_VMAX,/* .../concentric_slope_near_vmax          */
    STANCE_MP_FV_ISOMETRIC_SLOPE,           /* .../isometric_slope                     */
    STANCE_MP_FV_ECCENTRIC_SLOPE_AT_VMAX,   /* .../eccentric_slope_at_vmax             */
    STANCE_MP_FV_ECCENTRIC_SLOPE_NEAR_VMAX, /* .../eccentric_slope_near_vmax           */
    STANCE_MP_FV_MAX_ECCENTRIC_MULTIPLIER,  /* .../max_eccentric_velocity_force_multiplier */
    STANCE_MP_FV_CONCENTRIC_CURVINESS,      /* .../concentric_curviness                */
    STANCE_MP_FV_ECCENTRIC_CURVINESS,       /* .../eccentric_curviness                 */
    STANCE_MP_FPE_STRAIN_AT_ZERO_FORCE,     /* FiberForceLengthCurve/strain_at_zero_force */
    STANCE_MP_FPE_STRAIN_AT_ONE_NORM_FORCE, /* .../strain_at_one_norm_force            */
    STANCE_MP_FPE_STIFFNESS_AT_LOW_FORCE,   /* .../stiffness_at_low_force              */
    STANCE_MP_FPE_STIFFNESS_AT_ONE_NORM_FORCE, /* .../stiffness_at_one_norm_force      */
    STANCE_MP_FPE_CURVINESS,                /* .../curviness                           */
    STANCE_MP_TFL_STRAIN_AT_ONE_NORM_FORCE, /* TendonForceLengthCurve/strain_at_one_norm_force */
    STANCE_MP_TFL_STIFFNESS_AT_ONE_NORM_FORCE, /* .../stiffness_at_one_norm_force      */
    STANCE_MP_TFL_NORM_FORCE_AT_TOE_END,    /* .../norm_force_at_toe_end               */
    STANCE_MP_TFL_CURVINESS,                /* .../curviness                           */
    /* Thelen2003Muscle */
    STANCE_MP_THELEN_FMAX_TENDON_STRAIN,    /* FmaxTendonStrain                        */
    STANCE_MP_THELEN_FMAX_MUSCLE_STRAIN,    /* FmaxMuscleStrain                        */
    STANCE_MP_THELEN_KSHAPE_ACTIVE,         /* KshapeActive                            */
    STANCE_MP_THELEN_KSHAPE_PASSIVE,        /* KshapePassive                           */
    STANCE_MP_THELEN_AF,                    /* Af                                      */
    STANCE_MP_THELEN_FLEN,                  /* Flen                                    */
    STANCE_MP_THELEN_ACTIVATION_TIME_CONSTANT,   /* activation_time_constant           */
    STANCE_MP_THELEN_DEACTIVATION_TIME_CONSTANT, /* deactivation_time_constant         */
    STANCE_MP_COUNT
} stance_mtu_param;

/* the file/XML name of each stance_mtu_param, e.g. "fiber_damping" (src/model/model_names.c) */
extern const char *const stance_mtu_param_name[STANCE_MP_COUNT];

typedef struct stance_model {
    char   name[STANCE_NAME_MAX];               /* model name                          */
    double gravity[3];                          /* gravity in ground (m/s^2)           */

    /* bodies (0 = ground) */
    int    nbody;                               /* number of bodies incl. ground       */
    char   body_name[STANCE_MAX_BODY][STANCE_NAME_MAX];
    int    body_parent[STANCE_MAX_BODY];        /* parent body; -1 for ground          */
    double body_mass[STANCE_MAX_BODY];          /* kg                                  */
    double body_com[STANCE_MAX_BODY][3];        /* mass center in body frame (m)       */
    double body_inertia[STANCE_MAX_BODY][6];    /* about com, body axes: xx yy zz xy xz yz */
    double body_spI[STANCE_MAX_BODY][36];       /* derived: spatial inertia about the body origin, body coords */
    int    body_welded_leaf[STANCE_MAX_BODY];   /* derived: 1 if the body has no children and no free
                                                   coordinate: ABA folds it into its parent */
    double body_spI_comp[STANCE_MAX_BODY][36];  /* derived: body_spI plus the welded leaf children's
                                                   inertias, in this body's coords (ABA) */

    /* joints, one per body b > 0 (index = child body) */
    char   jnt_name[STANCE_MAX_BODY][STANCE_NAME_MAX];
    double jnt_parent_pos[STANCE_MAX_BODY][3];  /* joint parent frame origin in parent body */
    double jnt_parent_ori[STANCE_MAX_BODY][3];  /* its XYZ body-fixed angles (rad), as in the file */
    double jnt_parent_rot[STANCE_MAX_BODY][9];  /* derived: row-major R, v_body = R v_jointframe */
    double jnt_child_pos[STANCE_MAX_BODY][3];   /* joint child frame origin in child body */
    double jnt_child_ori[STANCE_MAX_BODY][3];   /* its XYZ body-fixed angles (rad)     */
    double jnt_child_rot[STANCE_MAX_BODY][9];   /* derived, as jnt_parent_rot          */
    double jnt_axis[STANCE_MAX_BODY][6][3];     /* rotation1..3 then translation1..3, normalised */
    int    jnt_axis_coord[STANCE_MAX_BODY][6];  /* coordinate driving the axis; -1 = none */
    int    jnt_axis_func[STANCE_MAX_BODY][6];   /* function of that coordinate; -1 = identically 0 */
    int    jnt_dofadr[STANCE_MAX_BODY];         /* derived: first dof (free coordinate) of the joint */
    int    jnt_ndof[STANCE_MAX_BODY];           /* derived: number of free coordinates (0..6) */
    int    jnt_child_trivial[STANCE_MAX_BODY];  /* derived: 1 if the joint's child frame is the body frame */
    int    jnt_parent_trivial[STANCE_MAX_BODY]; /* derived: 1 if the joint's parent frame is not rotated */
    int    jnt_ncoupled[STANCE_MAX_BODY];       /* derived: coupled coordinates of the joint */
    int    ncoupled;                            /* derived: coupled coordinates in all   */

    /* coordinates (generalized coordinates of OpenSim, locked ones included), listed
     * joint by joint in body order, so each joint's dofs are contiguous in q */
    int    ncoord;
    char   coord_name[STANCE_MAX_COORD][STANCE_NAME_MAX];
    int    coord_joint[STANCE_MAX_COORD];       /* joint (= child body) it belongs to  */
    int    coord_type[STANCE_MAX_COORD];        /* stance_coord_type                   */
    double coord_default[STANCE_MAX_COORD];     /* default value (rad or m)            */
    double coord_default_speed[STANCE_MAX_COORD]; /* default speed                     */
    double coord_range[STANCE_MAX_COORD][2];    /* [min, max]                          */
    int    coord_locked[STANCE_MAX_COORD];      /* 1 = held at coord_lock_value         */
    double coord_lock_value[STANCE_MAX_COORD];  /* value while locked                  */
    int    coord_coupled[STANCE_MAX_COORD];     /* 1 = follows another coordinate (OpenSim's
                                                   CoordinateCouplerConstraint): its value is
                                                   func(value of coord_couple_coord); not in q */
    int    coord_couple_coord[STANCE_MAX_COORD];/* coupled: the independent coordinate (not coupled) */
    int    coord_couple_func[STANCE_MAX_COORD]; /* coupled: the function of it               */
    int    coord_dof[STANCE_MAX_COORD];         /* derived: index in q (free coords), -1 if locked or coupled */

    /* degrees of freedom = free coordinates, in coordinate order */
    int    nq;
    int    dof_coord[STANCE_MAX_COORD];         /* derived: coordinate of each dof     */

    /* functions of one variable (joint axes, moving path points) */
    int    nfunc;
    char   func_name[STANCE_MAX_FUNC][STANCE_NAME_MAX]; /* "" for inline (anonymous) ones */
    int    func_type[STANCE_MAX_FUNC];          /* stance_fn_type                      */
    double func_a[STANCE_MAX_FUNC];             /* constant value / slope / multiplier scale */
    double func_b[STANCE_MAX_FUNC];             /* intercept of a linear function       */
    int    func_base[STANCE_MAX_FUNC];          /* multiplier: the function it scales   */
    int    func_knotadr[STANCE_MAX_FUNC];       /* knotted kinds: first knot in knot_*  */
    int    func_nknot[STANCE_MAX_FUNC];         /* knotted kinds: number of knots       */
    int    func_order[STANCE_MAX_FUNC];         /* GCVSpline: half order m (degree 2m-1) */
    int    func_coefadr[STANCE_MAX_FUNC];       /* polynomial, GCVSpline: first in fcoef */
    int    func_ncoef[STANCE_MAX_FUNC];         /* polynomial, GCVSpline: how many       */

    /* spline knots and cubic coefficients on [x_i, x_{i+1}]:
     * f = y_i + b_i dx + c_i dx^2 + d_i dx^3, dx = x - x_i (b, c, d derived) */
    int    nknot;
    double knot_x[STANCE_MAX_KNOT];
    double knot_y[STANCE_MAX_KNOT];
    double knot_b[STANCE_MAX_KNOT];
    double knot_c[STANCE_MAX_KNOT];
    double knot_d[STANCE_MAX_KNOT];

    /* coefficients: a polynomial's, highest power first (read); a GCVSpline's Taylor
     * coefficients, 2m - 1 per knot: f = y_i + sum_j e_ij dx^j on [x_i, x_{i+1}),
     * the last knot's (j < m) continuing the spline beyond it (derived by the fit) */
    int    nfcoef;
    double fcoef[STANCE_MAX_FCOEF];

    /* muscle-tendon units */
    int    nmtu;
    char   mtu_name[STANCE_MAX_MTU][STANCE_NAME_MAX];
    int    mtu_type[STANCE_MAX_MTU];            /* stance_mtu_type                     */
    double mtu_fmax[STANCE_MAX_MTU];            /* max isometric force (N)             */
    double mtu_lopt[STANCE_MAX_MTU];            /* optimal fiber length (m)            */
    double mtu_lts[STANCE_MAX_MTU];             /* tendon slack length (m)             */
    double mtu_penn[STANCE_MAX_MTU];            /* pennation angle at optimal length (rad) */
    double mtu_vmax[STANCE_MAX_MTU];            /* max contraction velocity (optimal fiber lengths/s) */
    double mtu_param[STANCE_MAX_MTU][STANCE_MP_COUNT]; /* further parameters; NaN = unset */
    int    mtu_tendon[STANCE_MAX_MTU];          /* stance_tendon                       */
    int    mtu_pathadr[STANCE_MAX_MTU];         /* first path point of the muscle      */
    int    mtu_npath[STANCE_MAX_MTU];           /* number of path points (>= 2)        */
    int    mtu_wrapadr[STANCE_MAX_MTU];         /* first path wrap of the muscle       */
    int    mtu_nwrap[STANCE_MAX_MTU];           /* number of path wraps (0 = straight segments) */

    /* path points, muscle by muscle, origin to insertion */
    int    npath;
    int    path_type[STANCE_MAX_PATH];          /* stance_path_type                    */
    int    path_body[STANCE_MAX_PATH];          /* body the point is fixed in          */
    double path_pos[STANCE_MAX_PATH][3];        /* location in body (fixed, conditional) */
    int    path_coord[STANCE_MAX_PATH];         /* conditional: coordinate; else -1    */
    double path_range[STANCE_MAX_PATH][2];      /* conditional: active range [min, max] */
    int    path_mcoord[STANCE_MAX_PATH][3];     /* moving: coordinate of x, y, z       */
    int    path_mfunc[STANCE_MAX_PATH][3];      /* moving: function of x, y, z         */

    /* wrap surfaces (OpenSim's WrapObjectSet of each body), each fixed in a body: its
     * frame has its origin at wrap_pos and the XYZ body-fixed angles wrap_ori there */
    int    nwrap;
    char   wrap_name[STANCE_MAX_WRAP][STANCE_NAME_MAX];
    int    wrap_type[STANCE_MAX_WRAP];          /* stance_wrap_type                    */
    int    wrap_body[STANCE_MAX_WRAP];          /* body it is fixed in                 */
    double wrap_pos[STANCE_MAX_WRAP][3];        /* its frame's origin in the body (m)  */
    double wrap_ori[STANCE_MAX_WRAP][3];        /* its frame's XYZ body-fixed angles (rad) */
    double wrap_rot[STANCE_MAX_WRAP][9];        /* derived: row-major R, v_body = R v_surface */
    double wrap_radius[STANCE_MAX_WRAP];        /* radius (m, > 0); ellipsoid: 0        */
    double wrap_length[STANCE_MAX_WRAP];        /* cylinder: length along its axis (m, > 0); else 0 */
    double wrap_dim[STANCE_MAX_WRAP][3];        /* ellipsoid: semi-axes along x, y, z (m, > 0); else 0 */
    int    wrap_axis[STANCE_MAX_WRAP];          /* quadrant: axis 0, 1, 2 (x, y, z)     */
    int    wrap_sign[STANCE_MAX_WRAP];          /* quadrant: +1, -1 (the active half), 0 = all */

    /* path wraps (OpenSim's PathWrapSet), muscle by muscle in the order applied */
    int    npwrap;
    int    pwrap_wrap[STANCE_MAX_PWRAP];        /* the wrap surface                    */
    int    pwrap_range[STANCE_MAX_PWRAP][2];    /* first and last path point it may wrap between,
                                                   1-based among the muscle's points; -1 = the
                                                   path's first / last point               */
    int    pwrap_method[STANCE_MAX_PWRAP];      /* stance_wrap_method: how an ellipsoid's
                                                   wrapping plane is chosen (no effect on a
                                                   cylinder or sphere)                     */

    /* coordinate limit forces (OpenSim's CoordinateLimitForce; src/model/limit.c): a passive
     * spring-damper on one free coordinate that acts only outside [lower, upper], its
     * stiffness and damping ramping in smoothly over `transition` beyond each limit.
     * SI units here (rad, Nm/rad, Nm s/rad or m, N/m, N s/m); limits.txt holds OpenSim's
     * (degrees for rotations). */
    int    nlimit;
    char   lim_name[STANCE_MAX_LIMIT][STANCE_NAME_MAX];
    int    lim_coord[STANCE_MAX_LIMIT];         /* the coordinate (must be free)       */
    double lim_lower[STANCE_MAX_LIMIT];         /* the force is zero on [lower, upper] */
    double lim_upper[STANCE_MAX_LIMIT];
    double lim_k_lower[STANCE_MAX_LIMIT];       /* stiffness below lower (>= 0)        */
    double lim_k_upper[STANCE_MAX_LIMIT];       /* stiffness above upper (>= 0)        */
    double lim_damping[STANCE_MAX_LIMIT];       /* damping outside the range (>= 0)    */
    double lim_transition[STANCE_MAX_LIMIT];    /* ramp width beyond each limit (> 0)  */

    /* bushings (OpenSim's BushingForce and ExpressionBasedBushingForce; src/dynamics/
     * bushing.c): a six-component spring-damper between frame 1 (F, fixed in body 1)
     * and frame 2 (M, fixed in body 2). Its deflection q is the X-Y-Z body-fixed angles
     * of M in F, then the origin of M in F coordinates; index 0..5 of the per-component
     * arrays is rotation x y z, translation x y z. */
    int    nbush;
    char   bush_name[STANCE_MAX_BUSH][STANCE_NAME_MAX];
    int    bush_type[STANCE_MAX_BUSH];          /* stance_bush_type                    */
    int    bush_body[STANCE_MAX_BUSH][2];       /* body of frame 1, of frame 2 (0 = ground) */
    double bush_pos[STANCE_MAX_BUSH][2][3];     /* each frame's origin in its body (m) */
    double bush_ori[STANCE_MAX_BUSH][2][3];     /* each frame's XYZ body-fixed angles (rad) */
    double bush_rot[STANCE_MAX_BUSH][2][9];     /* derived: row-major R, v_body = R v_frame */
    double bush_k[STANCE_MAX_BUSH][6];          /* linear: stiffness (Nm/rad, N/m; >= 0); expression: 0 */
    double bush_c[STANCE_MAX_BUSH][6];          /* damping (Nm s/rad, N s/m; >= 0)     */
    char   bush_expr[STANCE_MAX_BUSH][6][STANCE_BUSH_EXPR]; /* expression: Mx My Mz Fx Fy Fz of
                                                   theta_x..z, delta_x..z (Lepton syntax,
                                                   stance/math/expr.h); linear: "" */
    int    bush_exadr[STANCE_MAX_BUSH][6];      /* derived: first instruction in exop_* */
    int    bush_exlen[STANCE_MAX_BUSH][6];      /* derived: its number of instructions (0: linear) */
    int    nexop;                               /* derived: instructions in all        */
    int    exop_code[STANCE_MAX_EXOP];          /* derived: compiled expressions (expr.h) */
    double exop_val[STANCE_MAX_EXOP];
} stance_model;

/* Load a model folder (bodies.txt, joints.txt, functions.txt, wraps.txt, muscles.txt,
 * model.txt, limits.txt, tendons.txt, bushings.txt; functions, wraps, muscles, limits,
 * tendons and bushings optional).
 * Returns a heap model (free with stance_model_free) or NULL with a message
 * "FILE:LINE: what was expected" in err. */
stance_model *stance_model_load(const char *dir, char *err, size_t errlen);
void          stance_model_free(stance_model *m);

/* Replace the model's coordinate limits by those of a limits file (format of a model
 * folder's limits.txt; a file with no `limit` line removes them all). Returns 0, or -1
 * with "FILE:LINE: what was expected" in err (the model is then unchanged). */
int stance_model_load_limits(stance_model *m, const char *path, char *err, size_t errlen);

/* Write a model as a folder of our text files (creating dir; limits.txt only if the
 * model has limits, tendons.txt only if a tendon is rigid, bushings.txt only if it has
 * bushings, an older one removed otherwise). `source` is a line naming where the numbers come from, written at the top
 * of every file.
 * Returns 0, or -1 with a message in err. */
int stance_model_write(const stance_model *m, const char *dir, const char *source,
                       char *err, size_t errlen);

/* Fill the derived fields (jnt_*_rot, coord_dof, nq, dof_coord, jnt_dofadr, jnt_ndof,
 * jnt_child_trivial, body_spI, spline coefficients, bush_rot and the compiled bushing
 * expressions)
 * and check consistency (tree order, references). Importer and loader both call it.
 * Returns 0, or -1 with a message in err. */
int stance_model_finalize(stance_model *m, char *err, size_t errlen);

/* NULL if s is a valid name (1 to 47 bytes of letters, digits and _ . -), else what is
 * wrong with it, as a phrase ("is empty", ...) to follow the name in a message */
const char *stance_name_problem(const char *s);

/* 1 if the principal moments of the positive definite inertia (xx yy zz xy xz yz)
 * obey the triangle inequality (each at most the sum of the other two, to 1e-9 of the
 * trace), as a rigid body's do; 0 if not. A model accepts such an inertia (OpenSim
 * does too): the dynamics need only a positive definite one. */
int stance_inertia_physical(const double inertia[6]);

/* lookups by name; -1 if absent */
int stance_body_index(const stance_model *m, const char *name);
int stance_coord_index(const stance_model *m, const char *name);
int stance_func_index(const stance_model *m, const char *name);
int stance_mtu_index(const stance_model *m, const char *name);
int stance_wrap_index(const stance_model *m, const char *name);
int stance_bush_index(const stance_model *m, const char *name);

/* the names of a bushing expression's six variables, in deflection order:
 * theta_x theta_y theta_z delta_x delta_y delta_z */
extern const char *const stance_bush_var[6];

/* the names of its six expressions, in the same order: Mx My Mz Fx Fy Fz */
extern const char *const stance_bush_expr_name[6];

/* Compile expression e (0..5) of bushing k's text into the model's program arrays at
 * nexop (advanced). Returns 0, or -1 with the 1-based character in *pos (0: the
 * arrays are full) and the reason in why. */
int stance_bush_compile(stance_model *m, int k, int e, int *pos, char *why, size_t whylen);

/* A wrap surface's quadrant from OpenSim's names ("all", "+x", "x", "-X", ...): axis
 * 0, 1, 2 (x, y, z) and sign +1 or -1, sign 0 for all. Returns 0, or -1 if s is none of
 * them. */
int stance_wrap_quadrant_parse(const char *s, int *axis, int *sign);

/* the name the model folder writes for a quadrant: "all", "+x", "-x", ... "-z" */
const char *stance_wrap_quadrant_name(int axis, int sign);

/* A path wrap's method from OpenSim's names (hybrid, midpoint, axial, each also
 * capitalised or in capitals): a stance_wrap_method. Returns 0, or -1 if s is none. */
int stance_wrap_method_parse(const char *s, int *method);

/* the name the model folder writes for a method: "hybrid", "midpoint" or "axial" */
const char *stance_wrap_method_name(int method);

#ifdef __cplusplus
}
#endif

#endif
