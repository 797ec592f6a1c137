/* fuzz target: a u_ff file (stance_uff_load, src/control/controller.c) against the shipped model */
#include "fuzz.h"
#include "stance/control/controller.h"

static const char *const names[] = { "uff.txt" };

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const stance_model *m = fuzz_shipped_model();
    double uff[STANCE_MAX_MTU];
    char err[STANCE_ERR_MAX], path[512];
    int i;
    fuzz_dir(names, 1);
    fuzz_write(names[0], data, size, path, sizeof path);
    err[0] = '\0';
    if (stance_uff_load(path, m, uff, err, sizeof err) != 0) {
        fuzz_check_msg(err);
        return 0;
    }
    for (i = 0; i < m->nmtu; i++) if (!(uff[i] >= 0 && uff[i] <= 1)) abort();
    return 0;
}
