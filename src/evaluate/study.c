/* stance — a study folder: its u_ff folders, their order and their controllers
 * (include/stance/evaluate/study.h). */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stance/base/file.h"
#include "stance/evaluate/study.h"
#include "stance/search/uff_stage.h"
#include "stance/sim/world.h"

#define NDIR STANCE_EVAL_NDIR
#define MAX_UFF STANCE_STUDY_MAX_UFF
#define PATH_LEN 4096

const char *const stance_study_source_name[4] = { "none", "file", "merged-mirror", "mirror" };

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

void stance_study_path(char *buf, size_t len, const char *dir, const char *uff, int k)
{
    snprintf(buf, len, "%s/%s/%d/best.txt", dir, uff, 30 * k);
}

/* does folder STUDY/NAME hold a controller for some direction */
static int uff_has_controller(const char *study_dir, const char *name)
{
    char p[PATH_LEN];
    int k;
    for (k = 0; k < NDIR; k++) {
        stance_study_path(p, sizeof p, study_dir, name, k);
        if (stance_is_file(p)) return 1;
    }
    return 0;
}

int stance_study_list(const char *dir, stance_study *S, char *err, size_t errlen)
{
    DIR *d = opendir(dir);
    struct dirent *de;
    char *names[MAX_UFF];
    int n = 0, k;
    if (!d) {
        snprintf(err, errlen, "%s: cannot open the study folder: %s", dir, strerror(errno));
        return -1;
    }
    while ((de = readdir(d))) {
        char p[PATH_LEN];
        if (de->d_name[0] == '.' || strlen(de->d_name) >= sizeof S->name[0]) continue;
        snprintf(p, sizeof p, "%s/%s", dir, de->d_name);
        if (!stance_is_dir(p) || !uff_has_controller(dir, de->d_name)) continue;
        if (n >= MAX_UFF) {
            snprintf(err, errlen, "%s: more than %d u_ff folders", dir, MAX_UFF);
            for (k = 0; k < n; k++) free(names[k]);
            closedir(d);
            return -1;
        }
        names[n] = malloc(strlen(de->d_name) + 1);
        if (!names[n]) break;
        strcpy(names[n], de->d_name);
        n++;
    }
    closedir(d);
    qsort(names, (size_t)n, sizeof names[0], cmp_str);
    for (k = 0; k < n; k++) {
        snprintf(S->name[k], sizeof S->name[k], "%s", names[k]);
        free(names[k]);
    }
    S->nuff = n;
    return 0;
}

int stance_study_has_controllers(const char *dir)
{
    stance_study *S = calloc(1, sizeof *S);
    char err[256];
    int found = 0;
    if (!S) return 0;
    if (stance_study_list(dir, S, err, sizeof err) == 0) found = S->nuff > 0;
    free(S);
    return found;
}

int stance_study_sort(const char *dir, const stance_model *m, stance_study *S, char *err,
                      size_t errlen)
{
    stance_controller *c = malloc(sizeof *c);
    double tmp[STANCE_MAX_MTU];
    int u, k, i;
    if (!c) { snprintf(err, errlen, "out of memory"); return -1; }
    for (u = 0; u < S->nuff; u++) {
        char p[PATH_LEN];
        S->norm2[u] = NAN;
        for (k = 0; k < NDIR; k++) {
            stance_study_path(p, sizeof p, dir, S->name[u], k);
            if (!stance_is_file(p)) continue;
            if (stance_controller_load(p, m, c, err, errlen)) { free(c); return -1; }
            S->norm2[u] = stance_uff_by_type(m, c->uff, tmp);
            break;
        }
    }
    free(c);
    /* insertion sort (a handful of entries) */
    for (i = 1; i < S->nuff; i++) {
        char nm[STANCE_STUDY_NAME_LEN];
        double v = S->norm2[i];
        int j = i;
        memcpy(nm, S->name[i], sizeof nm);
        while (j > 0 && (S->norm2[j - 1] > v || (S->norm2[j - 1] == v && strcmp(S->name[j - 1], nm) > 0))) {
            memcpy(S->name[j], S->name[j - 1], sizeof nm);
            S->norm2[j] = S->norm2[j - 1];
            j--;
        }
        memcpy(S->name[j], nm, sizeof nm);
        S->norm2[j] = v;
    }
    return 0;
}

/* the files of u_ff u, then its missing directions from their mirrors */
static int load_uff(const char *dir, const stance_model *m, stance_study *S, int u, char *err,
                    size_t errlen)
{
    int k;
    for (k = 0; k < NDIR; k++) {
        char p[PATH_LEN];
        stance_study_path(p, sizeof p, dir, S->name[u], k);
        if (!stance_is_file(p)) continue;
        S->ctl[u][k] = calloc(1, sizeof *S->ctl[u][k]);
        if (!S->ctl[u][k]) { snprintf(err, errlen, "out of memory"); return -1; }
        if (stance_controller_load(p, m, S->ctl[u][k], err, errlen)) return -1;
        S->source[u][k] = STANCE_STUDY_SRC_FILE;
        snprintf(p, sizeof p, "%s/%s/%d/MIRROR", dir, S->name[u], 30 * k);
        if (stance_is_file(p)) S->source[u][k] = STANCE_STUDY_SRC_MERGED_MIRROR;
    }
    for (k = 0; k < NDIR; k++) {
        int mk = (int)floor(stance_mirror_direction(30.0 * k) / 30.0 + 0.5) % NDIR;
        if (S->source[u][k] != STANCE_STUDY_SRC_NONE
            || (S->source[u][mk] != STANCE_STUDY_SRC_FILE && S->source[u][mk] != STANCE_STUDY_SRC_MERGED_MIRROR))
            continue;
        S->ctl[u][k] = calloc(1, sizeof *S->ctl[u][k]);
        if (!S->ctl[u][k]) { snprintf(err, errlen, "out of memory"); return -1; }
        stance_controller_mirror(m, S->ctl[u][mk], S->ctl[u][k]);
        S->source[u][k] = STANCE_STUDY_SRC_MIRROR;
    }
    return 0;
}

int stance_study_load(const char *dir, const stance_model *m, stance_study *S, FILE *note,
                      char *err, size_t errlen)
{
    int u, k;
    for (u = 0; u < S->nuff; u++) {
        const double *ref = NULL;
        int ref_k = -1;
        if (load_uff(dir, m, S, u, err, errlen)) return -1;
        for (k = 0; k < NDIR; k++) {
            double tmp[STANCE_MAX_MTU];
            if (S->source[u][k] != STANCE_STUDY_SRC_FILE && S->source[u][k] != STANCE_STUDY_SRC_MERGED_MIRROR)
                continue;
            if (!ref) {
                ref = S->ctl[u][k]->uff;
                ref_k = k;
                S->norm2[u] = stance_uff_by_type(m, S->ctl[u][k]->uff, tmp);
            } else if (memcmp(ref, S->ctl[u][k]->uff, (size_t)m->nmtu * sizeof *ref) && note) {
                fprintf(note, "stance evaluate: note: %s: the controller of %d deg has another u_ff "
                              "than that of %d deg (||u_ff||^2 reported from %d deg)\n",
                        S->name[u], 30 * k, 30 * ref_k, 30 * ref_k);
            }
        }
    }
    return 0;
}

void stance_study_free(stance_study *S)
{
    int u, k;
    for (u = 0; u < MAX_UFF; u++)
        for (k = 0; k < NDIR; k++) {
            free(S->ctl[u][k]);
            S->ctl[u][k] = NULL;
        }
}
