/* stance — the output folder of `stance evaluate` (include/stance/evaluate/outdir.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "io/xml.h"
#include "stance/base/file.h"
#include "stance/evaluate/outdir.h"

FILE *stance_outdir_open(stance_outdir *od, const char *name, char *tmp, size_t tmplen,
                         char *path, size_t plen)
{
    char err[512];
    FILE *f;
    snprintf(path, plen, "%s/%s", od->dir, name);
    f = stance_atomic_open(path, tmp, tmplen, err, sizeof err);
    if (!f) {
        fprintf(stderr, "stance evaluate: %s\n", err);
        od->bad = 1;
    }
    return f;
}

void stance_outdir_commit(stance_outdir *od, FILE *f, const char *tmp, const char *path)
{
    char err[512];
    if (!f) return;
    if (ferror(f)) {
        fclose(f);
        remove(tmp);
        fprintf(stderr, "stance evaluate: writing %s failed\n", path);
        od->bad = 1;
        return;
    }
    if (stance_atomic_commit(f, tmp, path, err, sizeof err)) {
        fprintf(stderr, "stance evaluate: %s\n", err);
        od->bad = 1;
    }
}

void stance_outdir_check_svg(stance_outdir *od, const char *path)
{
    char err[512];
    stance_xml_node *root = stance_xml_load(path, err, sizeof err);
    if (!root || strcmp(root->name, "svg")) {
        fprintf(stderr, "stance evaluate: %s is not a well-formed SVG document: %s\n", path,
                root ? "root is not <svg>" : err);
        od->bad = 1;
    }
    stance_xml_free(root);
}

void stance_outdir_csv_num(FILE *f, double v)
{
    if (isfinite(v)) fprintf(f, "%.10g", v + 0.0);
}
