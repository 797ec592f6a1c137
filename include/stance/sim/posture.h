/* stance — the initial standing posture: a quiet-standing pose found from a few
 * choices (hip, knee and lumbar angles, how far the mass center is in front of the
 * ankles), and the pelvis height at which the feet carry the body weight at rest.
 *
 * The search (stance_posture_find), deterministic:
 *  1. Start from the model's default pose; set the chosen hip flexion, knee angle and
 *     lumbar extension on both sides.
 *  2. Newton (finite-difference Jacobian) on pelvis_tilt, ankle_angle and
 *     subtalar_angle (the same on both sides) until both feet are flat — the calcaneus
 *     frame level: its forward (x) and lateral (z) axes horizontal, so the heel and
 *     first-metatarsal landmarks of the lab model are at one height — and the
 *     whole-body mass center is `com_ahead` metres in front of the midpoint of the two
 *     ankle joint centres (talus origins).
 *  3. Pelvis height: bisection on pelvis_ty until the feet's elastic-foundation force
 *     at rest (zero velocity) equals the body weight.
 *  4. Static balance: with the joints held, Newton on pelvis_ty and pelvis_tilt (the
 *     body rocking rigidly on its feet, by a fraction of a degree) until the floor
 *     carries the weight with its centre of pressure under the mass center — the feet
 *     are then level to within that fraction of a degree, and the body starts at rest
 *     in force and sagittal-moment balance with the floor.
 * A posture file lists every free coordinate (`coordinate NAME VALUE`, SI units) and
 * the floor height (`floor_height Y`). */
#ifndef STANCE_POSTURE_H
#define STANCE_POSTURE_H

#include <stddef.h>

#include "stance/contact/contact.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct stance_posture_spec {
    double hip_flexion;       /* rad, both sides                                      */
    double knee_angle;        /* rad, both sides (negative = flexion in gait2392)     */
    double lumbar_extension;  /* rad                                                  */
    double com_ahead;         /* m, mass center in front of the ankle midpoint        */
    double floor_y;           /* floor height (m)                                     */
} stance_posture_spec;

typedef struct stance_posture_report {
    int    iterations;        /* Newton iterations                                    */
    double residual;          /* final max |residual| (rad, m)                        */
    double com[3];            /* whole-body mass center, ground (m)                   */
    double com_height;        /* above the floor (m)                                  */
    double ankle_mid[3];      /* midpoint of the ankle joint centres (m)              */
    double support_x[2];      /* fore-aft extent of the faces in contact (m, ground)  */
    double weight;            /* body weight (N)                                      */
    double contact_force;     /* vertical floor force at rest (N)                     */
    int    faces_in_contact;  /* both feet                                            */
    double mass;              /* kg                                                   */
    double cop_x;             /* centre of pressure at rest, fore-aft (m, ground)     */
    double foot_pitch;        /* calcaneus pitch after the balance step (rad, + = toes up) */
    int    balance_iterations;
    double balance_residual;  /* max(|F_y - W| / W, |x_cop - x_com| in m)            */
} stance_posture_report;

/* the default choices (see params/posture/README.md) */
void stance_posture_spec_default(stance_posture_spec *spec);

/* Find the posture; q[nq] gets it. Returns 0, or -1 with a message in err. */
int stance_posture_find(const stance_model *m, const stance_contact *c,
                        const stance_posture_spec *spec, double *q,
                        stance_posture_report *rep, char *err, size_t errlen);

/* Read / write a posture file. load: every free coordinate exactly once, q[nq] and
 * *floor_y filled; "FILE:LINE: what was expected" errors. write: atomic (temp + rename);
 * `comment` lines are written at the top after "# ". Both return 0 or -1. */
int stance_posture_load(const char *path, const stance_model *m, double *q, double *floor_y,
                        char *err, size_t errlen);
int stance_posture_write(const char *path, const stance_model *m, const double *q,
                         double floor_y, const char *const *comment, int ncomment,
                         char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
