/* stance — the writers of the controller's files, beside their readers in
 * controller.c: u_ff files, groups files and controller files (format in
 * params/README.md, "Controller"; include/stance/control/controller.h). */
#include <stdio.h>
#include <string.h>

#include "stance/base/file.h"
#include "stance/control/controller.h"

/* the stem of a muscle name with a mirror ("soleus" of "soleus_r") into buf; 0, or -1
 * if the muscle has no mirror */
static int mtu_stem(const stance_model *m, int i, char *buf, size_t len)
{
    size_t n = strlen(m->mtu_name[i]);
    if (stance_mtu_mirror(m, i) < 0 || n < 2 || n - 2 >= len) return -1;
    memcpy(buf, m->mtu_name[i], n - 2);
    buf[n - 2] = '\0';
    return 0;
}

/* u_ff lines: one per type where both sides have the same bits, else per muscle */
static void write_uff_lines(FILE *f, const stance_model *m, const double *uff)
{
    char stem[STANCE_NAME_MAX];
    int i;
    for (i = 0; i < m->nmtu; i++) {
        int j = stance_mtu_mirror(m, i);
        if (j >= 0 && memcmp(&uff[i], &uff[j], sizeof uff[i]) == 0
            && mtu_stem(m, i, stem, sizeof stem) == 0) {
            if (i < j) fprintf(f, "uff %-12s %.17g\n", stem, uff[i]);
            continue;
        }
        fprintf(f, "uff %-12s %.17g\n", m->mtu_name[i], uff[i]);
    }
}

static void write_comments(FILE *f, const char *const *comment, int n)
{
    int k;
    for (k = 0; k < n; k++)
        if (comment[k]) fprintf(f, "# %s\n", comment[k]);
}

int stance_uff_write(const char *path, const stance_model *m, const double *uff,
                     const char *const *comment, int ncomment, char *err, size_t errlen)
{
    char tmp[4200];
    FILE *f = stance_atomic_open(path, tmp, sizeof tmp, err, errlen);
    if (!f) return -1;
    write_comments(f, comment, ncomment);
    fprintf(f, "# format: params/README.md (Controller, u_ff file)\n");
    write_uff_lines(f, m, uff);
    return stance_atomic_commit(f, tmp, path, err, errlen);
}

int stance_groups_write(const char *path, const stance_model *m, const int *group,
                        char *err, size_t errlen)
{
    char tmp[4200], stem[STANCE_NAME_MAX];
    FILE *f = stance_atomic_open(path, tmp, sizeof tmp, err, errlen);
    int i;
    if (!f) return -1;
    fprintf(f, "# the controller's muscle groups (one line per muscle type when both sides agree)\n"
               "# format: params/README.md (Controller, groups file)\n");
    for (i = 0; i < m->nmtu; i++) {
        int j = stance_mtu_mirror(m, i);
        if (j >= 0 && group[i] == group[j] && mtu_stem(m, i, stem, sizeof stem) == 0) {
            if (i < j) fprintf(f, "muscle %-12s %s\n", stem, stance_group_name[group[i]]);
            continue;
        }
        fprintf(f, "muscle %-12s %s\n", m->mtu_name[i], stance_group_name[group[i]]);
    }
    return stance_atomic_commit(f, tmp, path, err, errlen);
}

int stance_controller_write(const char *path, const stance_model *m,
                            const stance_controller *c, const char *groups_rel,
                            const char *const *comment, int ncomment,
                            char *err, size_t errlen)
{
    char tmp[4200];
    FILE *f = stance_atomic_open(path, tmp, sizeof tmp, err, errlen);
    int g;
    if (!f) return -1;
    write_comments(f, comment, ncomment);
    fprintf(f, "# format: params/README.md (Controller, controller file)\n");
    fprintf(f, "groups %s\n\n", groups_rel);
    fprintf(f, "#    group              KP  KD\n");
    for (g = 0; g < STANCE_NGROUP; g++)
        fprintf(f, "gain %-18s %.17g %.17g\n", stance_group_name[g], c->kp[g], c->kd[g]);
    fprintf(f, "\ndelay_feedback     %.17g   # s\n", c->tau_fb);
    fprintf(f, "delay_transmission %.17g   # s\n\n", c->tau_trans);
    write_uff_lines(f, m, c->uff);
    return stance_atomic_commit(f, tmp, path, err, errlen);
}
