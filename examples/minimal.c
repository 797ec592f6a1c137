/* minimal — one perturbed-stance trial through the embedding API (stance/sim/trial.h):
 * the shipped world and controller, the floor moving 3 cm forward; prints the mass
 * center's height every half second, then the result (Eqs 9-12).
 *     cc minimal.c $(pkg-config --cflags --libs stance) -o minimal && ./minimal */
#include <stdio.h>

#include "stance/stance.h"

int main(void)
{
    char err[STANCE_ERR_MAX];
    double com[3];
    stance_result res;
    stance_trial_spec sp;
    stance_trial *t;
    stance_world *w = stance_world_load_default(NULL, err, sizeof err);
    if (!w) { fprintf(stderr, "minimal: %s\n", err); return 1; }
    stance_trial_spec_default(&sp);
    sp.run.direction_deg = 90;           /* forward */
    sp.run.duration = 2;                 /* s */
    t = stance_trial_create(w, &sp, err, sizeof err);
    if (!t) { fprintf(stderr, "minimal: %s\n", err); stance_world_free(w); return 1; }
    while (!stance_trial_advance(t, stance_trial_time(t) + 0.5))
        printf("t %.4f s  mass center %.4f m above the floor\n", stance_trial_time(t),
               stance_trial_com(t, com, NULL));
    stance_trial_result(t, &res);
    printf("stood %d t_fall %.9g j_fail %.9g j_pos %.9g j %.9g\n", res.stood, res.t_fall,
           res.j_fail, res.j_pos, res.j);
    stance_trial_free(t);
    stance_world_free(w);
    return 0;
}
