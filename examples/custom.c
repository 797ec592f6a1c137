/* custom — your own controller through the hook of the embedding API: a C function
 * that gets the muscles' lengths and lengthening speeds as the paper's controller sees
 * them (delayed by tau_fb + tau_trans = 80 ms) and the time, and returns u for every
 * muscle. Three trials of the shipped study's 270 deg controller on its world (its
 * model gait2392_70_rigid22, the knee stops, the knee_limit posture), the floor
 * moving 3 cm backward, 1.5 s:
 *   builtin   the engine's Eqs 1-3;
 *   hook      Eqs 1-3 written here: the same bits as the engine's;
 *   no_d      the same without the speed term (kd = 0): position feedback only.
 *     cc custom.c $(pkg-config --cflags --libs stance) -o custom && ./custom */
#include <stdio.h>

#include "stance/stance.h"

#define CTL "study/knee_limit/paper_40/uff_balanced_n4.97/270/best.txt"

typedef struct {
    const stance_controller *c;         /* u_ff, the groups' gains                    */
    double kd_scale;                    /* 1: Eqs 1-3; 0: no speed feedback           */
} my_controller;

/* Eqs 1-3: u = clamp(u_ff + kp (L - L0) / L0 + kd dL/dt / Vmax, 0, 1) per muscle */
static int my_control(void *user, const stance_control_input *in, double *u)
{
    const my_controller *my = user;
    const stance_controller *c = my->c;
    int i;
    for (i = 0; i < in->nmtu; i++) {
        int g = c->group[i];
        double v = c->uff[i] + c->kp[g] * (in->L[i] - in->L0[i]) / in->L0[i]
                   + my->kd_scale * c->kd[g] * in->Ld[i] / in->vmax[i];
        u[i] = v < 0 ? 0 : v > 1 ? 1 : v;
    }
    return 0;
}

/* one trial of w with controller c, through my_control unless my is NULL */
static int trial(const stance_world *w, const stance_controller *c, my_controller *my,
                 stance_result *res, char *err, size_t errlen)
{
    stance_trial_spec sp;
    stance_trial *t;
    stance_trial_spec_default(&sp);
    sp.controller = c;
    sp.run.direction_deg = 270;
    sp.run.duration = 1.5;
    if (my) {
        sp.control = my_control;
        sp.control_user = my;
    }
    t = stance_trial_create(w, &sp, err, errlen);
    if (!t) return -1;
    stance_trial_run(t, res);
    stance_trial_free(t);
    return 0;
}

int main(void)
{
    char dir[STANCE_DATA_PATH], path[4][STANCE_DATA_PATH], err[STANCE_DATA_PATH];
    static stance_controller c;
    stance_world *w = NULL;
    stance_result r0, r1, r2;
    my_controller eqs = { &c, 1.0 }, no_d = { &c, 0.0 };
    if (stance_data_find(NULL, NULL, dir, sizeof dir, err, sizeof err)
        || stance_data_join(path[0], sizeof path[0], dir, "model/gait2392_70_rigid22", err, sizeof err)
        || stance_data_join(path[1], sizeof path[1], dir, "limits/demers2017.txt", err, sizeof err)
        || stance_data_join(path[2], sizeof path[2], dir, "contact", err, sizeof err)
        || stance_data_join(path[3], sizeof path[3], dir, "posture/knee_limit.txt", err, sizeof err)
        || !(w = stance_world_load(path[0], path[1], path[2], path[3], err, sizeof err))
        || stance_data_join(path[0], sizeof path[0], dir, CTL, err, sizeof err)
        || stance_controller_load(path[0], w->m, &c, err, sizeof err)
        || trial(w, &c, NULL, &r0, err, sizeof err) || trial(w, &c, &eqs, &r1, err, sizeof err)
        || trial(w, &c, &no_d, &r2, err, sizeof err)) {
        fprintf(stderr, "custom: %s\n", err);
        stance_world_free(w);
        return 1;
    }
    printf("builtin stood %d t_fall %.17g j %.17g\n", r0.stood, r0.t_fall, r0.j);
    printf("hook    stood %d t_fall %.17g j %.17g\n", r1.stood, r1.t_fall, r1.j);
    printf("no_d    stood %d t_fall %.17g j %.17g\n", r2.stood, r2.t_fall, r2.j);
    printf("the hook's Eqs 1-3 give the engine's bits: %s\n",
           r0.j == r1.j && r0.t_fall == r1.t_fall && r0.steps == r1.steps ? "yes" : "no");
    stance_world_free(w);
    return 0;
}
