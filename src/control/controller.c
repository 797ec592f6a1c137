/* stance — the neural controller (include/stance/control/controller.h): the grouping rule,
 * the groups / controller / u_ff file readers (format in params/README.md,
 * "Controller") and Eqs 1–3; their writers are in controller_write.c, mirroring in
 * mirror.c. */
#include "stance/base/error.h"
#include "stance/control/controller.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stance/muscle/path.h"
#include "stance/io/textline.h"

const char *const stance_group_name[STANCE_NGROUP] = {
    "lumbar_extensor", "lumbar_flexor", "hip_extensor", "hip_flexor",
    "knee_extensor", "knee_flexor", "ankle_extensor", "ankle_flexor",
    "subtalar_evertor", "subtalar_invertor", "biarticular"
};

int stance_group_index(const char *name)
{
    int g;
    for (g = 0; g < STANCE_NGROUP; g++)
        if (strcmp(stance_group_name[g], name) == 0) return g;
    return -1;
}

/* ------------------------------------------------------------ line reader */

#define CT_PATHBUF 1024
#define CT_MAXTOK  8

/* a controller, groups or u_ff file: eight tokens a line; paths longer than the buffers
 * the files named inside are joined in are refused */
static int ct_open(stance_textline_reader *r, const char *path, char *err, size_t errlen)
{
    if (strlen(path) >= CT_PATHBUF) {
        stance_err_set(err, errlen, "%s: path too long", path);
        return -1;
    }
    return stance_textline_open(r, path, CT_MAXTOK, STANCE_TL_FINITE_WORD, err, errlen);
}

/* a number in [lo, hi] */
static int ct_num_in(stance_textline_reader *r, int i, const char *what, double lo, double hi, double *v)
{
    if (stance_textline_num(r, i, what, v)) return -1;
    if (*v < lo || *v > hi) {
        if (hi == HUGE_VAL)
            return stance_textline_fail(r, "%s: %s: expected a value >= %g, got %s", r->tok[0], what, lo,
                                  r->tok[i]);
        return stance_textline_fail(r, "%s: %s: expected a value in [%g, %g], got %s", r->tok[0], what,
                              lo, hi, r->tok[i]);
    }
    return 0;
}

/* the message for a group name that is none of the eleven */
static void unknown_group(stance_textline_reader *r, const char *kw, const char *name)
{
    stance_textline_fail(r, "%s: unknown group \"%s\" (expected one of lumbar_extensor, "
                         "lumbar_flexor, hip_extensor, hip_flexor, knee_extensor, knee_flexor, "
                         "ankle_extensor, ankle_flexor, subtalar_evertor, subtalar_invertor, "
                         "biarticular)", kw, name);
}

/* names: at most STANCE_NAME_MAX - 1 bytes of letters, digits, _ . - */
static int ct_name(stance_textline_reader *r, int i, const char *what)
{
    const char *s = r->tok[i];
    size_t n = strlen(s);
    if (n >= STANCE_NAME_MAX)
        return stance_textline_fail(r, "%s: %s \"%s\" is longer than %d bytes", r->tok[0], what, s,
                              STANCE_NAME_MAX - 1);
    if (strspn(s, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.-") != n)
        return stance_textline_fail(r, "%s: %s \"%s\" has a character other than letters, digits, _ . -",
                              r->tok[0], what, s);
    return 0;
}

/* the folder of `file` joined with `rel` (rel as is when absolute) */
static int ct_relpath(char *out, size_t len, const char *file, const char *rel)
{
    const char *slash = strrchr(file, '/');
    size_t dl = slash ? (size_t)(slash - file) + 1 : 0;
    if (rel[0] == '/') dl = 0;
    if (dl + strlen(rel) + 1 > len) return -1;
    memcpy(out, file, dl);
    memcpy(out + dl, rel, strlen(rel) + 1);
    return 0;
}

/* Muscles named by NAME: the muscle called NAME, else NAME_r and NAME_l (those that
 * exist). Returns their number (0..2) in idx. */
static int resolve_muscle(const stance_model *m, const char *name, int idx[2])
{
    char buf[STANCE_NAME_MAX + 2];
    int i, n = 0;
    const char *suf[2] = { "_r", "_l" };
    i = stance_mtu_index(m, name);
    if (i >= 0) { idx[0] = i; return 1; }
    if (strlen(name) + 3 > sizeof buf) return 0;
    for (i = 0; i < 2; i++) {
        int k;
        snprintf(buf, sizeof buf, "%s%s", name, suf[i]);
        k = stance_mtu_index(m, buf);
        if (k >= 0) idx[n++] = k;
    }
    return n;
}

/* where a value was given: file (index into a small list of paths) and line */
typedef struct {
    int file;                      /* -1 = not given */
    int line;
} ct_origin;

/* ------------------------------------------------------------ groups file */

int stance_groups_load(const char *path, const stance_model *m, int *group,
                       char *err, size_t errlen)
{
    stance_textline_reader r;
    int given[STANCE_MAX_MTU];     /* line that gave each muscle its group; 0 = none */
    int i, rc;
    if (ct_open(&r, path, err, errlen)) return -1;
    memset(given, 0, sizeof given);
    while ((rc = stance_textline_next(&r)) == 1) {
        int idx[2], n, k, g;
        if (strcmp(r.tok[0], "muscle") != 0) {
            stance_textline_fail(&r, "unknown keyword \"%s\" (expected muscle NAME GROUP)", r.tok[0]);
            goto fail;
        }
        if (stance_textline_arity(&r, 2, "NAME GROUP") || ct_name(&r, 1, "muscle")
            || ct_name(&r, 2, "group"))
            goto fail;
        n = resolve_muscle(m, r.tok[1], idx);
        if (n == 0) {
            stance_textline_fail(&r, "muscle: unknown muscle \"%s\" (expected a muscle of model %s, or a "
                           "type NAME with NAME_r/NAME_l in it)", r.tok[1], m->name);
            goto fail;
        }
        g = stance_group_index(r.tok[2]);
        if (g < 0) {
            unknown_group(&r, "muscle", r.tok[2]);
            goto fail;
        }
        for (k = 0; k < n; k++) {
            if (given[idx[k]]) {
                stance_textline_fail(&r, "muscle: %s already has a group (line %d)", m->mtu_name[idx[k]],
                               given[idx[k]]);
                goto fail;
            }
            given[idx[k]] = r.line;
            group[idx[k]] = g;
        }
    }
    if (rc < 0) goto fail;
    for (i = 0; i < m->nmtu; i++)
        if (!given[i]) {
            stance_textline_fail(&r, "end of file: no group for muscle %s (expected muscle NAME GROUP)",
                           m->mtu_name[i]);
            goto fail;
        }
    stance_textline_close(&r);
    return 0;
fail:
    stance_textline_close(&r);
    return -1;
}

/* ------------------------------------------------------------ u_ff lines */

#define CT_MAXFILE 2               /* the controller file and its one u_ff file */

typedef struct {
    char      path[CT_MAXFILE][CT_PATHBUF];
    double    uff[STANCE_MAX_MTU];
    ct_origin from[STANCE_MAX_MTU];
} uff_set;

/* a `uff NAME VALUE` or `uff_all VALUE` line of file number fid; 1 if the line was
 * one of these (0 = another keyword), -1 on error */
static int uff_line(stance_textline_reader *r, const stance_model *m, uff_set *s, int fid)
{
    int idx[STANCE_MAX_MTU], n, k;
    double v;
    if (strcmp(r->tok[0], "uff") == 0) {
        if (stance_textline_arity(r, 2, "NAME VALUE") || ct_name(r, 1, "muscle")
            || ct_num_in(r, 2, "VALUE", 0.0, 1.0, &v))
            return -1;
        n = resolve_muscle(m, r->tok[1], idx);
        if (n == 0)
            return stance_textline_fail(r, "uff: unknown muscle \"%s\" (expected a muscle of model %s, "
                                  "or a type NAME with NAME_r/NAME_l in it)", r->tok[1], m->name);
    } else if (strcmp(r->tok[0], "uff_all") == 0) {
        if (stance_textline_arity(r, 1, "VALUE") || ct_num_in(r, 1, "VALUE", 0.0, 1.0, &v)) return -1;
        for (k = 0; k < m->nmtu; k++) idx[k] = k;
        n = m->nmtu;
    } else {
        return 0;
    }
    for (k = 0; k < n; k++) {
        ct_origin *o = &s->from[idx[k]];
        if (o->file >= 0)
            return stance_textline_fail(r, "%s: muscle %s already has a u_ff (%s:%d)", r->tok[0],
                                  m->mtu_name[idx[k]], s->path[o->file], o->line);
        o->file = fid;
        o->line = r->line;
        s->uff[idx[k]] = v;
    }
    return 1;
}

static void uff_set_init(uff_set *s)
{
    int i;
    memset(s, 0, sizeof *s);
    for (i = 0; i < STANCE_MAX_MTU; i++) s->from[i].file = -1;
}

/* every muscle has a u_ff; else an error at the reader's current (last) line */
static int uff_complete(stance_textline_reader *r, const stance_model *m, const uff_set *s)
{
    int i;
    for (i = 0; i < m->nmtu; i++)
        if (s->from[i].file < 0)
            return stance_textline_fail(r, "end of file: no u_ff for muscle %s (expected uff NAME VALUE, "
                                  "or uff_all VALUE)", m->mtu_name[i]);
    return 0;
}

/* read a u_ff file as file number fid of s */
static int uff_file_read(const char *path, const stance_model *m, uff_set *s, int fid,
                         int complete, char *err, size_t errlen)
{
    stance_textline_reader r;
    int rc;
    if (ct_open(&r, path, err, errlen)) return -1;
    memcpy(s->path[fid], path, strlen(path) + 1);
    while ((rc = stance_textline_next(&r)) == 1) {
        int k = uff_line(&r, m, s, fid);
        if (k < 0) goto fail;
        if (k == 0) {
            stance_textline_fail(&r, "unknown keyword \"%s\" (a u_ff file has only uff NAME VALUE and "
                           "uff_all VALUE lines)", r.tok[0]);
            goto fail;
        }
    }
    if (rc < 0) goto fail;
    if (complete && uff_complete(&r, m, s)) goto fail;
    stance_textline_close(&r);
    return 0;
fail:
    stance_textline_close(&r);
    return -1;
}

int stance_uff_load(const char *path, const stance_model *m, double *uff,
                    char *err, size_t errlen)
{
    uff_set *s = calloc(1, sizeof *s);
    int rc;
    if (!s) { stance_err_set(err, errlen, "%s: out of memory", path); return -1; }
    uff_set_init(s);
    rc = uff_file_read(path, m, s, 0, 1, err, errlen);
    if (rc == 0) memcpy(uff, s->uff, (size_t)m->nmtu * sizeof *uff);
    free(s);
    return rc;
}

/* ------------------------------------------------------------ controller file */

void stance_controller_vmax(const stance_model *m, double *vmax)
{
    int i;
    for (i = 0; i < m->nmtu; i++) vmax[i] = m->mtu_vmax[i] * m->mtu_lopt[i];
}

int stance_controller_load(const char *path, const stance_model *m, stance_controller *c,
                           char *err, size_t errlen)
{
    stance_textline_reader r;
    uff_set *s = calloc(1, sizeof *s);
    int gain_line[STANCE_NGROUP];
    int groups_line = 0, fb_line = 0, trans_line = 0, uff_file_line = 0;
    int g, rc;
    if (!s) { stance_err_set(err, errlen, "%s: out of memory", path); return -1; }
    if (ct_open(&r, path, err, errlen)) { free(s); return -1; }
    uff_set_init(s);
    memcpy(s->path[0], path, strlen(path) + 1);
    memset(c, 0, sizeof *c);
    memset(gain_line, 0, sizeof gain_line);
    c->nmtu = m->nmtu;
    while ((rc = stance_textline_next(&r)) == 1) {
        const char *kw = r.tok[0];
        int k = uff_line(&r, m, s, 0);
        if (k < 0) goto fail;
        if (k == 1) continue;
        if (strcmp(kw, "groups") == 0 || strcmp(kw, "uff_file") == 0) {
            char sub[CT_PATHBUF];
            int is_groups = kw[0] == 'g';
            int *seen = is_groups ? &groups_line : &uff_file_line;
            if (stance_textline_arity(&r, 1, "PATH")) goto fail;
            if (*seen) { stance_textline_fail(&r, "%s: given twice (line %d)", kw, *seen); goto fail; }
            *seen = r.line;
            if (ct_relpath(sub, sizeof sub, r.path, r.tok[1])) {
                stance_textline_fail(&r, "%s: path too long", kw);
                goto fail;
            }
            if (is_groups) {
                if (stance_groups_load(sub, m, c->group, err, errlen)) goto fail_quiet;
            } else {
                if (uff_file_read(sub, m, s, 1, 0, err, errlen)) goto fail_quiet;
            }
        } else if (strcmp(kw, "gain") == 0) {
            double kp, kd;
            if (stance_textline_arity(&r, 3, "GROUP KP KD") || ct_name(&r, 1, "group")) goto fail;
            g = stance_group_index(r.tok[1]);
            if (g < 0) {
                unknown_group(&r, "gain", r.tok[1]);
                goto fail;
            }
            if (gain_line[g]) {
                stance_textline_fail(&r, "gain: group %s given twice (line %d)", r.tok[1], gain_line[g]);
                goto fail;
            }
            if (ct_num_in(&r, 2, "KP", 0.0, HUGE_VAL, &kp)
                || ct_num_in(&r, 3, "KD", 0.0, HUGE_VAL, &kd))
                goto fail;
            gain_line[g] = r.line;
            c->kp[g] = kp;
            c->kd[g] = kd;
        } else if (strcmp(kw, "delay_feedback") == 0 || strcmp(kw, "delay_transmission") == 0) {
            int is_fb = strcmp(kw, "delay_feedback") == 0;
            int *seen = is_fb ? &fb_line : &trans_line;
            double v;
            if (stance_textline_arity(&r, 1, "SECONDS")) goto fail;
            if (*seen) { stance_textline_fail(&r, "%s: given twice (line %d)", kw, *seen); goto fail; }
            if (ct_num_in(&r, 1, "SECONDS", 0.0, HUGE_VAL, &v)) goto fail;
            *seen = r.line;
            if (is_fb) c->tau_fb = v; else c->tau_trans = v;
        } else {
            stance_textline_fail(&r, "unknown keyword \"%s\" (expected groups, gain, delay_feedback, "
                           "delay_transmission, uff, uff_all or uff_file)", kw);
            goto fail;
        }
    }
    if (rc < 0) goto fail;
    /* everything required, reported at the last line */
    if (!groups_line) { stance_textline_fail(&r, "end of file: no groups PATH line"); goto fail; }
    for (g = 0; g < STANCE_NGROUP; g++)
        if (!gain_line[g]) {
            stance_textline_fail(&r, "end of file: no gains for group %s (expected gain %s KP KD)",
                           stance_group_name[g], stance_group_name[g]);
            goto fail;
        }
    if (!fb_line) { stance_textline_fail(&r, "end of file: no delay_feedback SECONDS line"); goto fail; }
    if (!trans_line) {
        stance_textline_fail(&r, "end of file: no delay_transmission SECONDS line");
        goto fail;
    }
    if (uff_complete(&r, m, s)) goto fail;
    memcpy(c->uff, s->uff, sizeof c->uff);
    stance_controller_vmax(m, c->vmax);
    stance_textline_close(&r);
    free(s);
    return 0;
fail:
fail_quiet:
    stance_textline_close(&r);
    free(s);
    return -1;
}

/* ------------------------------------------------------------ Eqs 1–3 */

int stance_controller_eval(const stance_controller *c, const double *L, const double *Ld,
                           const double *L0, double *u)
{
    int i, bad = 0;
    for (i = 0; i < c->nmtu; i++) {
        int g = c->group[i];
        double v = c->uff[i] + c->kp[g] * (L[i] - L0[i]) / L0[i] + c->kd[g] * Ld[i] / c->vmax[i];
        if (v < 0.0) v = 0.0;
        else if (v > 1.0) v = 1.0;
        if (!isfinite(v)) bad++;
        u[i] = v;
    }
    return bad;
}

void stance_controller_sense(const stance_model *m, const stance_data *d, double *L, double *Ld)
{
    int i;
    for (i = 0; i < m->nmtu; i++) {
        double sp = 0.0;
        L[i] = stance_path_length(m, d, i, &sp, NULL);
        if (Ld) Ld[i] = sp;
    }
}

/* ------------------------------------------------------------ grouping rule */

/* the level coordinates: lumbar, then per side hip, knee, ankle, subtalar */
enum { RC_LUMBAR = 0, RC_HIP, RC_KNEE, RC_ANKLE, RC_SUBTALAR, RC_N };
static const char *const rule_coord_stem[RC_N] = {
    "lumbar_extension", "hip_flexion", "knee_angle", "ankle_angle", "subtalar_angle"
};

/* is body b in the subtree of body root (root included) */
static int in_subtree(const stance_model *m, int b, int root)
{
    while (b > 0) {
        if (b == root) return 1;
        b = m->body_parent[b];
    }
    return b == root;
}

/* does muscle i's path span the joint whose child body is jb */
static int spans(const stance_model *m, int i, int jb)
{
    int k, in = 0, out = 0;
    for (k = m->mtu_pathadr[i]; k < m->mtu_pathadr[i] + m->mtu_npath[i]; k++) {
        if (in_subtree(m, m->path_body[k], jb)) in = 1; else out = 1;
    }
    return in && out;
}

int stance_groups_from_rule(const stance_model *m, const double *q, int *group,
                            stance_group_basis *basis, char *err, size_t errlen)
{
    int coord[2][RC_N];             /* [side r, l][level coordinate]; lumbar in both */
    const char sidec[2] = { 'r', 'l' };
    stance_data *d;
    int s, k, i;
    for (s = 0; s < 2; s++)
        for (k = 0; k < RC_N; k++) {
            char name[STANCE_NAME_MAX];
            int c;
            if (k == RC_LUMBAR) snprintf(name, sizeof name, "%s", rule_coord_stem[k]);
            else snprintf(name, sizeof name, "%s_%c", rule_coord_stem[k], sidec[s]);
            c = stance_coord_index(m, name);
            if (c < 0) {
                stance_err_set(err, errlen, "grouping rule: model %s has no coordinate %s", m->name, name);
                return -1;
            }
            if (m->coord_dof[c] < 0) {
                stance_err_set(err, errlen, "grouping rule: coordinate %s is locked (its moment arms "
                        "decide groups: unlock it)", name);
                return -1;
            }
            coord[s][k] = c;
        }
    d = calloc(1, sizeof *d);
    if (!d) { stance_err_set(err, errlen, "grouping rule: out of memory"); return -1; }
    stance_data_init(m, d);
    if (q) memcpy(d->q, q, (size_t)m->nq * sizeof *q);
    stance_kinematics(m, d);
    for (i = 0; i < m->nmtu; i++) {
        stance_group_basis b;
        int nlev = 0, side = -1, g = -1, dec = -1;
        memset(&b, 0, sizeof b);
        /* 1. levels crossed */
        if (spans(m, i, m->coord_joint[coord[0][RC_LUMBAR]])) {
            b.crosses |= STANCE_LEVEL_LUMBAR;
            nlev++;
        }
        for (s = 0; s < 2; s++) {
            int hip = spans(m, i, m->coord_joint[coord[s][RC_HIP]]);
            int knee = spans(m, i, m->coord_joint[coord[s][RC_KNEE]]);
            int ank = spans(m, i, m->coord_joint[coord[s][RC_ANKLE]])
                   || spans(m, i, m->coord_joint[coord[s][RC_SUBTALAR]]);
            if (hip) b.crosses |= STANCE_LEVEL_HIP;
            if (knee) b.crosses |= STANCE_LEVEL_KNEE;
            if (ank) b.crosses |= STANCE_LEVEL_ANKLE;
            if (hip || knee || ank) {
                nlev += hip + knee + ank;
                if (side < 0) side = s;
                else nlev++;               /* spans joints of both legs: several levels */
            }
        }
        if (nlev == 0) {
            stance_err_set(err, errlen, "grouping rule: muscle %s crosses none of the lumbar, hip, "
                    "knee, ankle/subtalar joints", m->mtu_name[i]);
            free(d);
            return -1;
        }
        /* moment arms at the pose about the level coordinates of the muscle's side */
        b.side = side < 0 ? 0 : sidec[side];
        for (k = 0; k < RC_N; k++) {
            int c = k == RC_LUMBAR || side < 0 ? coord[0][k] : coord[side][k];
            if ((k != RC_LUMBAR && side < 0) || !spans(m, i, m->coord_joint[c])) {
                b.arm[k] = 0.0;            /* not crossed: exactly 0, whatever the rounding */
                continue;
            }
            b.arm[k] = stance_path_moment_arm(m, d, i, c);
        }
        if (nlev >= 2) {
            g = STANCE_GROUP_BIARTICULAR;
        } else if (b.crosses & STANCE_LEVEL_LUMBAR) {
            dec = RC_LUMBAR;
        } else if (b.crosses & STANCE_LEVEL_HIP) {
            dec = RC_HIP;
        } else if (b.crosses & STANCE_LEVEL_KNEE) {
            dec = RC_KNEE;
        } else {
            double ra = fabs(b.arm[RC_ANKLE]), rs = fabs(b.arm[RC_SUBTALAR]);
            double hi = ra > rs ? ra : rs, lo = ra > rs ? rs : ra;
            dec = rs > ra ? RC_SUBTALAR : RC_ANKLE;
            if (lo > 0.0 && hi / lo < STANCE_RULE_NEAR_TIE) b.flags |= STANCE_RULE_FLAG_NEAR_TIE;
        }
        if (dec >= 0) {
            double a = b.arm[dec];
            if (!(a > 0.0 || a < 0.0)) {
                stance_err_set(err, errlen, "grouping rule: muscle %s: moment arm about %s is %g "
                        "at the pose: its group is undecided", m->mtu_name[i],
                        m->coord_name[dec == RC_LUMBAR ? coord[0][dec] : coord[side][dec]], a);
                free(d);
                return -1;
            }
            if (fabs(a) < STANCE_RULE_WEAK_ARM) b.flags |= STANCE_RULE_FLAG_WEAK;
            switch (dec) {
            case RC_LUMBAR:
                g = a > 0 ? STANCE_GROUP_LUMBAR_EXTENSOR : STANCE_GROUP_LUMBAR_FLEXOR; break;
            case RC_HIP:
                g = a > 0 ? STANCE_GROUP_HIP_FLEXOR : STANCE_GROUP_HIP_EXTENSOR; break;
            case RC_KNEE:
                g = a > 0 ? STANCE_GROUP_KNEE_EXTENSOR : STANCE_GROUP_KNEE_FLEXOR; break;
            case RC_ANKLE:
                g = a > 0 ? STANCE_GROUP_ANKLE_EXTENSOR : STANCE_GROUP_ANKLE_FLEXOR; break;
            default:
                g = a > 0 ? STANCE_GROUP_SUBTALAR_INVERTOR : STANCE_GROUP_SUBTALAR_EVERTOR; break;
            }
        }
        b.decider = dec;
        group[i] = g;
        if (basis) basis[i] = b;
    }
    free(d);
    return 0;
}
