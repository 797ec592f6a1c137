/* fuzz target: an OpenSim Storage file (stance_table_read, src/io/storage.c) */
#include "fuzz.h"
#include <math.h>
#include "stance/io/storage.h"

static const char *const names[] = { "table.sto" };

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[STANCE_ERR_MAX], path[512];
    stance_table t;
    int i;
    fuzz_dir(names, 1);
    fuzz_write(names[0], data, size, path, sizeof path);
    err[0] = '\0';
    memset(&t, 0, sizeof t);
    if (stance_table_read(path, &t, err, sizeof err) != 0) {
        fuzz_check_msg(err);
        return 0;
    }
    /* an accepted table is what the header promises: finite, time non-decreasing */
    if (t.ncol < 1 || t.nrow < 1) abort();
    for (i = 0; i < t.ncol; i++) if (!t.label[i]) abort();
    for (i = 0; i < t.nrow * t.ncol; i++) if (!isfinite(t.data[i])) abort();
    for (i = 1; i < t.nrow; i++) if (t.data[i * t.ncol] < t.data[(i - 1) * t.ncol]) abort();
    stance_table_free(&t);
    return 0;
}
