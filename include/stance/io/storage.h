/* stance — OpenSim Storage / motion files (.sto, .mot): a header of `key=value` lines
 * (name on the first line; inDegrees, nRows, nColumns...) ended by `endheader`, then a
 * tab- or space-separated line of column labels (the first is `time`) and rows of
 * numbers. Both the version-1 headers OpenSim writes and older .mot headers are read. */
#ifndef STANCE_STORAGE_H
#define STANCE_STORAGE_H

#include <stdio.h>
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct stance_table {
    char    name[256];     /* first header line                                   */
    int     in_degrees;    /* 1 if the header says inDegrees=yes                   */
    int     ncol;          /* columns, time included                               */
    int     nrow;          /* data rows                                            */
    char  **label;         /* ncol labels                                          */
    double *data;          /* nrow x ncol, row-major                               */
} stance_table;

/* Read a Storage file. Returns 0, or -1 with "FILE:LINE: what was expected" in err
 * (missing endheader, row with the wrong number of columns, non-finite or non-numeric
 * value, time not non-decreasing, duplicate label, no rows). */
int  stance_table_read(const char *path, stance_table *t, char *err, size_t errlen);
void stance_table_free(stance_table *t);

/* column index of a label, -1 if absent */
int  stance_table_col(const stance_table *t, const char *label);

/* Write a Storage file in OpenSim's version-1 format: name, version=1, nRows,
 * nColumns, inDegrees, endheader, labels, rows (tab separated; each number in the
 * shortest of %.15g/%.16g/%.17g that reads back exactly).
 * Returns 0, or -1 if a write fails (errno preserved). */
int  stance_table_write(FILE *f, const char *name, int in_degrees, int ncol,
                        const char *const *label, int nrow, const double *data);

#ifdef __cplusplus
}
#endif

#endif
