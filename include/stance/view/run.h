/* stance — a recorded run read back: the folder `stance simulate --out DIR` writes
 * (states.sto, activations.sto, contact.sto, platform.sto, com.sto and world.txt, the
 * run's world in the format of a study's setup.txt: include/stance/sim/setup.h), with
 * the world it ran on loaded again, so that the run can be drawn (animate.h, plot.h).
 *
 * Every table of the folder holds the same row times (simulate records them together);
 * stance_view_frame interpolates the tables linearly between rows. */
#ifndef STANCE_VIEW_RUN_H
#define STANCE_VIEW_RUN_H
#include <stddef.h>
#include "stance/contact/contact.h"
#include "stance/io/storage.h"
#include "stance/sim/world.h"
#ifdef __cplusplus
extern "C" {
#endif

/* the tables of a run folder, by index */
enum { STANCE_VIEW_STATES, STANCE_VIEW_ACT, STANCE_VIEW_CONTACT, STANCE_VIEW_PLATFORM,
       STANCE_VIEW_COM, STANCE_VIEW_NTAB };
/* their file names ("states.sto", ...) */
extern const char *const stance_view_table_file[STANCE_VIEW_NTAB];

typedef struct stance_view_run {
    stance_world *w;                          /* the world of world.txt                */
    stance_table tab[STANCE_VIEW_NTAB];       /* the tables                            */
    int q_col[STANCE_MAX_COORD];              /* states column of each dof's value     */
    int act_col[STANCE_MAX_MTU];              /* activations column of each muscle     */
    int foot_col[STANCE_CONTACT_MAX_MESH][6]; /* contact columns of each mesh: force
                                                 vx vy vz, centre of pressure px py pz  */
    int plat_col[3], com_col[3];              /* platform_x/y/z, center_of_mass_X/Y/Z   */
    int nrow;                                 /* rows (of every table)                 */
    double t0, t1;                            /* first and last row time (s)           */
} stance_view_run;

/* One instant of the run: the tables interpolated at time t (clamped to [t0, t1]) */
typedef struct stance_view_frame {
    double t;
    double q[STANCE_MAX_COORD];               /* free coordinates (nq)                 */
    double act[STANCE_MAX_MTU];               /* activations (nmtu)                    */
    double force[STANCE_CONTACT_MAX_MESH][3]; /* floor on foot (N)                     */
    double cop[STANCE_CONTACT_MAX_MESH][3];   /* its centre of pressure (m)            */
    double platform[3];                       /* floor displacement (m)                */
    double com[3];                            /* whole-body mass center (m)            */
} stance_view_frame;

/* Read the run folder dir into r (zeroed first). Returns 0, or -1 with "FILE:LINE: what
 * was expected" (or "FILE: what is wrong") in err; r is then freed. */
int  stance_view_run_load(const char *dir, stance_view_run *r, char *err, size_t errlen);
void stance_view_run_free(stance_view_run *r);

/* the run at time t */
void stance_view_frame_at(const stance_view_run *r, double t, stance_view_frame *f);

/* column c of table k at time t, interpolated linearly between rows (clamped) */
double stance_view_value(const stance_view_run *r, int k, int c, double t);

#ifdef __cplusplus
}
#endif
#endif
