/* A study's setup file (format in include/stance/sim/setup.h). */
#include "stance/sim/setup.h"

#include <string.h>

#include "stance/base/data.h"
#include "stance/base/error.h"
#include "stance/base/parse.h"
#include "stance/integrate/integrator.h"
#include "stance/io/textline.h"

static const char *const key_name[STANCE_SETUP_NKEY] = { "model", "limits", "contact",
                                                          "posture" };

const char *stance_setup_key(int key)
{
    return key >= 0 && key < STANCE_SETUP_NKEY ? key_name[key] : "?";
}

static int key_of(const char *word)
{
    int k;
    for (k = 0; k < STANCE_SETUP_NKEY; k++)
        if (!strcmp(word, key_name[k])) return k;
    return -1;
}

/* the error-controlled methods a setup may name */
static const struct { const char *name; int method; } setup_methods[] = {
    { "dopri5", STANCE_INT_DOPRI5 }, { "ros34pw2", STANCE_INT_ROS3 }, { "merson", STANCE_INT_MERSON }
};

/* one "method NAME", "rtol X" or "atol X" line into s; 1 if the line is none of them */
static int read_integration(stance_textline_reader *r, stance_setup *s)
{
    const char *key = r->tok[0];
    int *has, *line;
    if (!strcmp(key, "method")) { has = &s->has_method; line = &s->line_method; }
    else if (!strcmp(key, "rtol")) { has = &s->has_rtol; line = &s->line_rtol; }
    else if (!strcmp(key, "atol")) { has = &s->has_atol; line = &s->line_atol; }
    else return 1;
    if (*has) return stance_textline_fail(r, "%s given twice (first on line %d)", key, *line);
    if (r->ntok != 2)
        return stance_textline_fail(r, "%s: expected one value, got %d fields", key, r->ntok - 1);
    if (!strcmp(key, "method")) {
        size_t k;
        for (k = 0; k < sizeof setup_methods / sizeof setup_methods[0]; k++)
            if (!strcmp(r->tok[1], setup_methods[k].name)) break;
        if (k == sizeof setup_methods / sizeof setup_methods[0])
            return stance_textline_fail(r, "method: expected dopri5, ros34pw2 or merson, got '%s'",
                                        r->tok[1]);
        s->method = setup_methods[k].method;
    } else {
        double v;
        if (stance_parse_double(r->tok[1], &v) || !(v > 0) || !(v < 1))
            return stance_textline_fail(r, "%s: expected a number in (0, 1), got '%s'", key, r->tok[1]);
        if (!strcmp(key, "rtol")) s->rtol = v;
        else s->atol = v;
    }
    *has = 1;
    *line = r->line;
    return 0;
}

/* one "KEY VALUE" line into s */
static int read_line(stance_textline_reader *r, stance_setup *s)
{
    int k = key_of(r->tok[0]), st;
    if (k < 0 && (st = read_integration(r, s)) != 1) return st;
    if (k < 0)
        return stance_textline_fail(r, "unknown key '%s': expected model, limits, contact, "
                                    "posture, method, rtol or atol", r->tok[0]);
    if (s->has[k])
        return stance_textline_fail(r, "%s given twice (first on line %d)", key_name[k], s->line[k]);
    if (r->ntok != 2)
        return stance_textline_fail(r, "%s: expected one path (%s PATH), got %d fields", key_name[k],
                              key_name[k], r->ntok - 1);
    if (strlen(r->tok[1]) >= STANCE_SETUP_PATH)
        return stance_textline_fail(r, "%s: path longer than %d characters", key_name[k],
                              STANCE_SETUP_PATH - 1);
    strcpy(s->path[k], r->tok[1]);
    s->has[k] = 1;
    s->line[k] = r->line;
    return 0;
}

int stance_setup_read(const char *path, stance_setup *s, char *err, size_t errlen)
{
    stance_textline_reader r;
    int st, got;
    memset(s, 0, sizeof *s);
    st = stance_textline_open(&r, path, STANCE_TL_MAXTOK, STANCE_TL_OPTIONAL, err, errlen);
    if (st) {
        stance_textline_close(&r);
        return st;
    }
    while ((got = stance_textline_next(&r)) == 1)
        if (read_line(&r, s)) break;
    st = got == 0 ? 0 : -1;
    stance_textline_close(&r);
    if (st) {
        memset(s->has, 0, sizeof s->has);
        s->has_method = s->has_rtol = s->has_atol = 0;
    }
    return st;
}

void stance_setup_integration(const stance_setup *s, int *method, double *rtol, double *atol,
                              int given_method, int given_rtol, int given_atol,
                              const char *path, const char *who, FILE *f)
{
    if (s->has_method) {
        if (!given_method) *method = s->method;
        else if (f && *method != s->method)
            fprintf(f, "%s: note: --method %s replaces %s of %s\n", who,
                    stance_integrator_method_name(*method), stance_integrator_method_name(s->method),
                    path);
    }
    if (s->has_rtol) {
        if (!given_rtol) *rtol = s->rtol;
        else if (f && *rtol != s->rtol)
            fprintf(f, "%s: note: --rtol %g replaces %g of %s\n", who, *rtol, s->rtol, path);
    }
    if (s->has_atol) {
        if (!given_atol) *atol = s->atol;
        else if (f && *atol != s->atol)
            fprintf(f, "%s: note: --atol %g replaces %g of %s\n", who, *atol, s->atol, path);
    }
}

int stance_setup_resolve(stance_setup *s, const char *path, const char *data,
                         char *err, size_t errlen)
{
    char out[STANCE_SETUP_PATH];
    int k;
    for (k = 0; k < STANCE_SETUP_NKEY; k++) {
        if (!s->has[k]) continue;
        if (stance_data_resolve(out, sizeof out, data, path, s->path[k], NULL, 0))
            return stance_err_fail(err, errlen, "%s:%d: %s: path longer than %d characters once "
                                   "resolved", path, s->line[k], key_name[k], STANCE_SETUP_PATH - 1);
        strcpy(s->path[k], out);
    }
    return 0;
}

void stance_setup_apply(const stance_setup *s, const char **slot[STANCE_SETUP_NKEY],
                        const int given[STANCE_SETUP_NKEY], const char *path, const char *who,
                        FILE *f)
{
    int k;
    for (k = 0; k < STANCE_SETUP_NKEY; k++) {
        if (!s->has[k]) continue;
        if (!given[k]) *slot[k] = s->path[k];
        else if (f && (!*slot[k] || strcmp(*slot[k], s->path[k])))
            fprintf(f, "%s: note: --%s %s replaces %s of %s\n", who, key_name[k],
                    *slot[k] ? *slot[k] : "(none)", s->path[k], path);
    }
}

int stance_setup_option(const char *file, const char *data, stance_setup *s,
                        const char **slot[STANCE_SETUP_NKEY], const int given[STANCE_SETUP_NKEY],
                        const char *who, FILE *notes)
{
    char err[2 * STANCE_SETUP_PATH + 256];   /* a path and a line's message */
    int st = stance_setup_read(file, s, err, sizeof err);
    if (st == 0) st = stance_setup_resolve(s, file, data, err, sizeof err);
    if (st == 1) {
        fprintf(stderr, "%s: --setup %s: no such file\n", who, file);
        return -1;
    }
    if (st < 0) {
        fprintf(stderr, "%s: %s\n", who, err);
        return -1;
    }
    stance_setup_apply(s, slot, given, file, who, notes);
    return 0;
}

void stance_setup_mark_given(const char **const slot[STANCE_SETUP_NKEY],
                             int given[STANCE_SETUP_NKEY], const char **str)
{
    int k;
    for (k = 0; k < STANCE_SETUP_NKEY; k++)
        if (str == slot[k]) given[k] = 1;
}
