/* fuzz target: a posture file (stance_posture_load, src/sim/posture.c) against the shipped
 * model */
#include "fuzz.h"
#include <math.h>
#include "stance/sim/posture.h"

static const char *const names[] = { "posture.txt" };

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const stance_model *m = fuzz_shipped_model();
    double q[STANCE_MAX_COORD], floor_y = 0;
    char err[STANCE_ERR_MAX], path[512];
    int i;
    fuzz_dir(names, 1);
    fuzz_write(names[0], data, size, path, sizeof path);
    err[0] = '\0';
    if (stance_posture_load(path, m, q, &floor_y, err, sizeof err) != 0) {
        fuzz_check_msg(err);
        return 0;
    }
    for (i = 0; i < m->nq; i++) if (!isfinite(q[i])) abort();
    if (!isfinite(floor_y)) abort();
    return 0;
}
