/* sweep — how the response depends on the direction of the floor's translation: the
 * controller the shipped study optimised for 270 deg (backward; 40 + 40 ms delays,
 * ||u_ff||^2 = 4.97) on its world (its model with the 22 short tendons rigid, the knee
 * stops of DeMers 2017, the knee_limit posture), the floor moved 12 cm in 150 ms at 0.2 s in each of the 12 directions 0, 30,
 * ..., 330 deg, 1.2 s each. Prints one line per direction and how many stood.
 *     cc sweep.c $(pkg-config --cflags --libs stance) -o sweep && ./sweep */
#include <stdio.h>

#include "stance/stance.h"

#define STUDY "study/knee_limit/paper_40"

int main(void)
{
    char dir[STANCE_DATA_PATH], model[STANCE_DATA_PATH], limits[STANCE_DATA_PATH],
        contact[STANCE_DATA_PATH], posture[STANCE_DATA_PATH], ctl[STANCE_DATA_PATH],
        err[STANCE_DATA_PATH];
    stance_world *w;
    stance_trial_spec sp;
    int d, nstood = 0;
    if (stance_data_find(NULL, NULL, dir, sizeof dir, err, sizeof err)
        || stance_data_join(model, sizeof model, dir, "model/gait2392_70_rigid22", err, sizeof err)
        || stance_data_join(limits, sizeof limits, dir, "limits/demers2017.txt", err, sizeof err)
        || stance_data_join(contact, sizeof contact, dir, "contact", err, sizeof err)
        || stance_data_join(posture, sizeof posture, dir, "posture/knee_limit.txt", err, sizeof err)
        || stance_data_join(ctl, sizeof ctl, dir, STUDY "/uff_balanced_n4.97/270/best.txt", err,
                            sizeof err)) {
        fprintf(stderr, "sweep: %s\n", err);
        return 1;
    }
    w = stance_world_load(model, limits, contact, posture, err, sizeof err);
    if (!w) { fprintf(stderr, "sweep: %s\n", err); return 1; }
    stance_trial_spec_default(&sp);
    sp.controller_file = ctl;
    sp.run.onset = 0.2;
    sp.run.amplitude = 0.12;             /* m */
    sp.run.rise = 0.15;                  /* s */
    sp.run.duration = 1.2;
    for (d = 0; d < 360; d += 30) {
        stance_result res;
        stance_trial *t;
        sp.run.direction_deg = d;
        t = stance_trial_create(w, &sp, err, sizeof err);
        if (!t) { fprintf(stderr, "sweep: %s\n", err); stance_world_free(w); return 1; }
        stance_trial_run(t, &res);
        printf("%3d deg  %s  t_fall %.9g j %.9g\n", d, res.stood ? "stands" : "falls ", res.t_fall,
               res.j);
        nstood += res.stood;
        stance_trial_free(t);
    }
    printf("stood in %d of 12 directions\n", nstood);
    stance_world_free(w);
    return 0;
}
