/* fuzz target: a muscle groups file (stance_groups_load, src/control/controller.c) against the
 * shipped model */
#include "fuzz.h"
#include "stance/control/controller.h"

static const char *const names[] = { "groups.txt" };

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const stance_model *m = fuzz_shipped_model();
    int group[STANCE_MAX_MTU], i;
    char err[STANCE_ERR_MAX], path[512];
    fuzz_dir(names, 1);
    fuzz_write(names[0], data, size, path, sizeof path);
    err[0] = '\0';
    if (stance_groups_load(path, m, group, err, sizeof err) != 0) {
        fuzz_check_msg(err);
        return 0;
    }
    for (i = 0; i < m->nmtu; i++) if (group[i] < 0 || group[i] >= STANCE_NGROUP) abort();
    return 0;
}
