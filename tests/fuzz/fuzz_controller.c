/* fuzz target: a controller file with the files it may name (stance_controller_load,
 * src/control/controller.c) against the shipped model. Sections, in order: controller.txt,
 * groups.txt, uff.txt (the seeds name the last two as `groups groups.txt` and
 * `uff_file uff.txt`). */
#include "fuzz.h"
#include <math.h>
#include "stance/control/controller.h"

static const char *const names[] = { "controller.txt", "groups.txt", "uff.txt" };

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const stance_model *m = fuzz_shipped_model();
    static stance_controller c;
    char err[STANCE_ERR_MAX], path[512];
    int i;
    fuzz_dir(names, 3);
    fuzz_write_sections(data, size, names, 3);
    snprintf(path, sizeof path, "%s/%s", fuzz_dir_, names[0]);
    err[0] = '\0';
    if (stance_controller_load(path, m, &c, err, sizeof err) != 0) {
        fuzz_check_msg(err);
        return 0;
    }
    /* what the format promises of an accepted controller */
    if (c.nmtu != m->nmtu || !(c.tau_fb >= 0) || !(c.tau_trans >= 0)) abort();
    for (i = 0; i < STANCE_NGROUP; i++)
        if (!(c.kp[i] >= 0) || !(c.kd[i] >= 0) || !isfinite(c.kp[i]) || !isfinite(c.kd[i])) abort();
    for (i = 0; i < c.nmtu; i++)
        if (c.group[i] < 0 || c.group[i] >= STANCE_NGROUP || !(c.uff[i] >= 0 && c.uff[i] <= 1)) abort();
    return 0;
}
