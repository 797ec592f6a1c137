/* stance — the neural controller of Kaminishi et al. (2019), Eqs 1–3: feed-forward
 * plus PD feedback on the delayed muscle-tendon length and lengthening speed,
 *
 *   u_i(t) = clamp( u_ff,i
 *                   + kp_g(i) (L_i(t − τ_fb) − L0_i) / L0_i
 *                   + kd_g(i) dL_i/dt(t − τ_fb) / Vmax_i ,  0, 1 )
 *
 * with g(i) the muscle's group (one of the 11 below), L0 the muscle-tendon length in
 * the initial posture, dL0/dt = 0 (the initial posture is at rest, as in the paper),
 * and Vmax_i = mtu_vmax × mtu_lopt (m/s; mtu_vmax is in optimal fibre lengths per
 * second). The muscle reads u_i(t − τ_trans) (Eq 4).
 *
 * Delays. stance_controller_eval is memoryless and time-invariant (u_ff and the gains
 * are constants), so for every t
 *     u_i(t − τ_trans) = C(L(t − τ_trans − τ_fb), dL/dt(t − τ_trans − τ_fb))
 * where C is the evaluation below: the paper's two delays in series (sensing τ_fb, then
 * transmission τ_trans) equal ONE delay of τ_fb + τ_trans applied to (L, dL/dt),
 * followed by C, whose output goes to the muscle undelayed. This holds exactly when
 *  - the history before t = 0 is consistent: the two-buffer version's u before
 *    t = τ_trans must be C of the (L, dL/dt) history before t = −τ_fb (with the paper's
 *    rest start, L = L0 and dL/dt = 0 for t < 0, both give u = clamp(u_ff));
 *  - the delayed values are read at exact past samples (delays that are integer
 *    multiples of the step, or a step-independent history). With interpolation between
 *    samples the two differ slightly, because clamp is not linear: interpolating
 *    clamp(C(·)) is not C of interpolated inputs. The single delay on (L, dL/dt) is the
 *    smoother of the two (no interpolation across a clamp corner).
 * The simulation loop may use either; stance_controller holds both delays.
 *
 * Muscle groups (params/controller/groups.txt; the rule that makes them is
 * stance_groups_from_rule below and params/README.md, "Controller"). */
#ifndef STANCE_CONTROLLER_H
#define STANCE_CONTROLLER_H

#include <stddef.h>

#include "stance/dynamics/dynamics.h"

#ifdef __cplusplus
extern "C" {
#endif

/* the 11 groups of the paper ("Parameter adjustment"), in the order of its Eq 8 */
typedef enum {
    STANCE_GROUP_LUMBAR_EXTENSOR = 0,
    STANCE_GROUP_LUMBAR_FLEXOR,
    STANCE_GROUP_HIP_EXTENSOR,
    STANCE_GROUP_HIP_FLEXOR,
    STANCE_GROUP_KNEE_EXTENSOR,
    STANCE_GROUP_KNEE_FLEXOR,
    STANCE_GROUP_ANKLE_EXTENSOR,     /* dorsiflexors: moment arm about ankle_angle > 0   */
    STANCE_GROUP_ANKLE_FLEXOR,       /* plantarflexors: moment arm about ankle_angle < 0 */
    STANCE_GROUP_SUBTALAR_EVERTOR,
    STANCE_GROUP_SUBTALAR_INVERTOR,
    STANCE_GROUP_BIARTICULAR,
    STANCE_NGROUP
} stance_group;

/* file names of the groups: "lumbar_extensor", ..., "biarticular" */
extern const char *const stance_group_name[STANCE_NGROUP];

/* group by file name; -1 if unknown */
int stance_group_index(const char *name);

/* ------------------------------------------------------------ grouping rule */

/* Thresholds of the rule's flags (they never change a group, only flag it). */
#define STANCE_RULE_WEAK_ARM 0.005   /* m: a deciding moment arm smaller than this is "weak" */
#define STANCE_RULE_NEAR_TIE 1.25    /* ankle vs subtalar arms within this ratio: "near tie" */

/* joint levels a muscle can cross (bits of stance_group_basis.crosses) */
#define STANCE_LEVEL_LUMBAR 1        /* the joint of lumbar_extension (back)              */
#define STANCE_LEVEL_HIP    2        /* the joint of hip_flexion_r or _l                  */
#define STANCE_LEVEL_KNEE   4        /* the joint of knee_angle_r or _l                   */
#define STANCE_LEVEL_ANKLE  8        /* the joints of ankle_angle and/or subtalar_angle   */

/* flags of stance_group_basis.flags */
#define STANCE_RULE_FLAG_WEAK     1  /* |deciding arm| < STANCE_RULE_WEAK_ARM             */
#define STANCE_RULE_FLAG_NEAR_TIE 2  /* ankle-complex muscle: max/min of |ankle|, |subtalar| < STANCE_RULE_NEAR_TIE */

/* why a muscle is in its group (for reports and tests) */
typedef struct {
    int    crosses;   /* STANCE_LEVEL_* bits: joints the path spans (topology, pose-free) */
    int    side;      /* 'r', 'l', or 0 for the lumbar level                              */
    double arm[5];    /* moment arms −dL/dq (m) at the pose about lumbar_extension and the
                         crossed side's hip_flexion, knee_angle, ankle_angle,
                         subtalar_angle (0 for a joint not crossed)                        */
    int    decider;   /* index in arm[] of the coordinate whose sign decided; -1 = biarticular */
    int    flags;     /* STANCE_RULE_FLAG_*                                                 */
} stance_group_basis;

/* The grouping rule, evaluated at pose q (the model's free coordinates, nq values;
 * NULL = the model's default pose). For each muscle i:
 *  1. Levels crossed: the path spans a joint when some of its points (any type, active
 *     or not) lie on bodies in the subtree of the joint's child body and some do not.
 *     Levels: lumbar (the joint of lumbar_extension), hip, knee, ankle complex (the
 *     ankle and subtalar joints together), per side.
 *  2. Two or more levels crossed → biarticular.
 *  3. One level: the sign of the moment arm at q about the level's flexion coordinate
 *       lumbar: lumbar_extension  > 0 extensor, < 0 flexor
 *       hip:    hip_flexion       > 0 flexor,   < 0 extensor
 *       knee:   knee_angle        > 0 extensor, < 0 flexor   (knee_angle > 0 = extension)
 *       ankle complex: if |arm subtalar_angle| > |arm ankle_angle|:
 *                      subtalar_angle > 0 invertor, < 0 evertor (subtalar_angle > 0 = inversion)
 *                    else (ties included) ankle_angle < 0 flexor (plantarflexor),
 *                                                     > 0 extensor (dorsiflexor)
 *  A deciding arm that is exactly 0, a level coordinate that is missing or locked, or a
 *  muscle crossing no level is an error. group[nmtu] gets stance_group values; basis
 *  (nmtu entries, may be NULL) the reasons. Allocates one stance_data (freed before
 *  returning). Returns 0, or -1 with a message in err. */
int stance_groups_from_rule(const stance_model *m, const double *q, int *group,
                            stance_group_basis *basis, char *err, size_t errlen);

/* Read a groups file (`muscle NAME GROUP` lines; NAME a muscle or a muscle type NAME
 * meaning NAME_r and NAME_l). Every muscle of the model must get exactly one group.
 * group[nmtu]. Returns 0, or -1 with "FILE:LINE: what was expected" in err. */
int stance_groups_load(const char *path, const stance_model *m, int *group,
                       char *err, size_t errlen);

/* ------------------------------------------------------------ controller */

typedef struct stance_controller {
    int    nmtu;                        /* muscles of the model it was made for        */
    int    group[STANCE_MAX_MTU];       /* stance_group of each muscle                 */
    double uff[STANCE_MAX_MTU];         /* feed-forward control u_ff (0..1)            */
    double kp[STANCE_NGROUP];           /* P gain of each group (≥ 0)                  */
    double kd[STANCE_NGROUP];           /* D gain of each group (≥ 0)                  */
    double vmax[STANCE_MAX_MTU];        /* Vmax_i = mtu_vmax × mtu_lopt (m/s)          */
    double tau_fb;                      /* feedback (sensing) delay τ_fb (s, ≥ 0)      */
    double tau_trans;                   /* transmission delay τ_trans (s, ≥ 0)         */
} stance_controller;

/* Read a controller file (format: params/README.md, "Controller"): the groups file it
 * names, gains of all 11 groups, both delays, and a u_ff for every muscle (inline,
 * from the u_ff file it includes, or `uff_all`). Paths in the file are relative to
 * the file's own folder. Fills every field of c (vmax from the model). Returns 0, or
 * -1 with "FILE:LINE: what was expected" in err. */
int stance_controller_load(const char *path, const stance_model *m, stance_controller *c,
                           char *err, size_t errlen);

/* Read a u_ff file (params/uff/NAME.txt: `uff NAME VALUE` / `uff_all VALUE` lines) that
 * gives every muscle exactly one value; uff[nmtu]. Returns 0, or -1 with a message. */
int stance_uff_load(const char *path, const stance_model *m, double *uff,
                    char *err, size_t errlen);

/* Vmax_i = mtu_vmax[i] × mtu_lopt[i] (m/s) for every muscle; vmax[nmtu] */
void stance_controller_vmax(const stance_model *m, double *vmax);

/* Eqs 1–3 for all c->nmtu muscles: u[i] from the (already delayed) lengths L[i] (m)
 * and lengthening speeds Ld[i] (m/s, > 0 lengthening) and the initial lengths L0[i].
 * Pure: reads only its arguments. Results are clamped to [0, 1]; a NaN result (from a
 * NaN input) is passed through unclamped so the caller can see it. Returns the number
 * of non-finite results (0 normally). */
int stance_controller_eval(const stance_controller *c, const double *L, const double *Ld,
                           const double *L0, double *u);

/* the controller's inputs at the kinematics last computed by stance_kinematics: every
 * muscle's L^MT (m) into L[nmtu] and dL^MT/dt (m/s) into Ld[nmtu] (Ld may be NULL) */
void stance_controller_sense(const stance_model *m, const stance_data *d, double *L, double *Ld);

/* ------------------------------------------------------------ writers (controller_write.c) */

/* Write a u_ff file (params/uff format): `uff TYPE VALUE` where both sides are equal,
 * else `uff MUSCLE VALUE`; %.17g. comment lines (may be NULL) go first after "# ".
 * Atomic. 0, or -1 with a message. */
int stance_uff_write(const char *path, const stance_model *m, const double *uff,
                     const char *const *comment, int ncomment, char *err, size_t errlen);

/* Write a groups file and a controller file naming it by groups_rel (a path relative
 * to the controller file's folder). Atomic. 0, or -1 with a message. */
int stance_groups_write(const char *path, const stance_model *m, const int *group,
                        char *err, size_t errlen);
int stance_controller_write(const char *path, const stance_model *m,
                            const stance_controller *c, const char *groups_rel,
                            const char *const *comment, int ncomment,
                            char *err, size_t errlen);

/* ------------------------------------------------------------ mirroring (mirror.c) */

/* the mirror muscle of muscle i: the one whose name has the final "_r" replaced by
 * "_l" or vice versa; -1 if the name has no such suffix or the mirror is absent */
int stance_mtu_mirror(const stance_model *m, int i);

/* mirror direction: 180 - θ, in [0, 360) */
double stance_mirror_direction(double deg);

/* The mirror image of a controller: muscle i takes the u_ff and group of
 * stance_mtu_mirror(i) (itself if none); gains are per group, so unchanged. out may
 * be c. */
void stance_controller_mirror(const stance_model *m, const stance_controller *c,
                              stance_controller *out);

#ifdef __cplusplus
}
#endif

#endif
