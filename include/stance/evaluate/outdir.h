/* stance — the output folder of `stance evaluate`: every file written atomically
 * (include/stance/base/file.h), a failure said on stderr ("stance evaluate: ...") and
 * remembered, so that the writers go on and the command reports it once at the end;
 * and the cell format of its CSV files. */
#ifndef STANCE_EVALUATE_OUTDIR_H
#define STANCE_EVALUATE_OUTDIR_H

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_OUTDIR_PATH_LEN 4096

typedef struct stance_outdir {
    const char *dir;
    int bad;                       /* a file could not be written                    */
} stance_outdir;

/* open DIR/NAME atomically (path gets its name, tmp the temporary's); NULL (and bad
 * set) on failure */
FILE *stance_outdir_open(stance_outdir *od, const char *name, char *tmp, size_t tmplen,
                         char *path, size_t plen);

/* commit f (NULL: nothing) onto path; bad set on failure */
void stance_outdir_commit(stance_outdir *od, FILE *f, const char *tmp, const char *path);

/* parse back the SVG document at path with our XML reader; bad set (and said) if it
 * is not one */
void stance_outdir_check_svg(stance_outdir *od, const char *path);

/* a number for CSV, %.10g: nothing when not finite */
void stance_outdir_csv_num(FILE *f, double v);

#ifdef __cplusplus
}
#endif

#endif
