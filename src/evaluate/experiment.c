/* stance — an experiment file (include/stance/evaluate/experiment.h). */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stance/base/error.h"
#include "stance/base/parse.h"
#include "stance/evaluate/experiment.h"

#define NDIR STANCE_EVAL_NDIR

static int fail_at(char *err, size_t len, const char *path, int line, const char *fmt, ...)
    STANCE_PRINTF(5, 6);

/* "PATH:LINE: message" into err; -1 */
static int fail_at(char *err, size_t len, const char *path, int line, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    stance_err_vat(err, len, path, line, fmt, ap);
    va_end(ap);
    return -1;
}

/* the `directions` line after its keyword (save: strtok_r's state): order[k] = the
 * index of the k-th direction; 0, or -1 with a message */
static int read_directions(char **save, int order[NDIR], const char *path, int ln, char *err,
                           size_t errlen)
{
    int seen[NDIR] = { 0 }, k;
    for (k = 0; k < NDIR; k++) {
        char *t = strtok_r(NULL, " \t\r\n", save), *end;
        double d;
        int idx;
        if (!t) return fail_at(err, errlen, path, ln, "expected 12 directions (0 30 ... 330 in any order)");
        d = strtod(t, &end);
        idx = (int)floor(d / STANCE_EVAL_DIR_STEP + 0.5);
        if (*end || d != idx * STANCE_EVAL_DIR_STEP || idx < 0 || idx >= NDIR || seen[idx])
            return fail_at(err, errlen, path, ln, "each direction must be one of 0, 30, ..., 330, once");
        seen[idx] = 1;
        order[k] = idx;
    }
    if (strtok_r(NULL, " \t\r\n", save)) return fail_at(err, errlen, path, ln, "more than 12 directions");
    return 0;
}

/* the values of muscle mi after its name, in the order of the directions; 0, or -1
 * with a message */
static int read_values(char **save, const int order[NDIR], stance_experiment *e, int mi,
                       const char *path, int ln, char *err, size_t errlen)
{
    double tmp[NDIR];
    int k;
    if (e->have[mi]) return fail_at(err, errlen, path, ln, "muscle given twice");
    for (k = 0; k < NDIR; k++) {
        char *t = strtok_r(NULL, " \t\r\n", save);
        if (!t) return fail_at(err, errlen, path, ln, "expected 12 values");
        if (stance_parse_double(t, &e->v[mi][order[k]]))
            return fail_at(err, errlen, path, ln, "expected a finite number");
    }
    if (strtok_r(NULL, " \t\r\n", save)) return fail_at(err, errlen, path, ln, "more than 12 values");
    if (stance_eval_normalize_max(NDIR, e->v[mi], tmp))
        return fail_at(err, errlen, path, ln, "no value is > 0: the vector cannot be normalised");
    e->have[mi] = 1;
    return 0;
}

/* one line (comment removed in place); 0, or -1 with a message */
static int read_line(char *line, stance_experiment *e, int order[NDIR], int *have_order, int *nmus,
                     const char *path, int ln, char *err, size_t errlen)
{
    char *tok, *save = NULL, *hash = strchr(line, '#');
    int mi;
    if (hash) *hash = '\0';
    tok = strtok_r(line, " \t\r\n", &save);
    if (!tok) return 0;
    if (!strcmp(tok, "source")) {
        char *rest = strtok_r(NULL, "\r\n", &save);
        snprintf(e->source, sizeof e->source, "%s", rest ? rest : "");
        return 0;
    }
    if (!strcmp(tok, "directions")) {
        if (*have_order) return fail_at(err, errlen, path, ln, "a second 'directions' line");
        if (read_directions(&save, order, path, ln, err, errlen)) return -1;
        *have_order = 1;
        return 0;
    }
    mi = stance_eval_muscle_index(tok);
    if (mi < 0) return fail_at(err, errlen, path, ln, "expected 'source', 'directions' or a muscle (ESP RFM TFL TIB SOL MGS)");
    if (!*have_order) return fail_at(err, errlen, path, ln, "the 'directions' line must come before the values");
    if (read_values(&save, order, e, mi, path, ln, err, errlen)) return -1;
    (*nmus)++;
    return 0;
}

int stance_experiment_load(const char *path, stance_experiment *e, char *err, size_t errlen)
{
    FILE *f = fopen(path, "r");
    char line[4096];
    int ln = 0, order[NDIR], have_order = 0, nmus = 0;
    memset(e, 0, sizeof *e);
    if (!f) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    while (fgets(line, sizeof line, f)) {
        ln++;
        if (!strchr(line, '\n') && !feof(f)) { fclose(f); return fail_at(err, errlen, path, ln, "line too long"); }
        if (read_line(line, e, order, &have_order, &nmus, path, ln, err, errlen)) {
            fclose(f);
            return -1;
        }
    }
    fclose(f);
    if (!nmus) {
        snprintf(err, errlen, "%s: no muscle lines", path);
        return -1;
    }
    return 0;
}
