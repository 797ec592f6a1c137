/* fuzz target: one mesh file (stance_mesh_load, src/contact/mesh.c). Sections: m.mesh, then
 * o.mesh (the file a `mirror o.mesh` line may name; m.mesh may name itself too). */
#include "fuzz.h"
#include <math.h>
#include "stance/contact/contact.h"

static const char *const names[] = { "m.mesh", "o.mesh" };

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static stance_mesh *m;           /* ~1 MB, reused */
    char err[STANCE_ERR_MAX], path[512];
    int i;
    if (!m && !(m = malloc(sizeof *m))) return 0;
    fuzz_dir(names, 2);
    fuzz_write_sections(data, size, names, 2);
    snprintf(path, sizeof path, "%s/%s", fuzz_dir_, names[0]);
    err[0] = '\0';
    if (stance_mesh_load(path, m, err, sizeof err) != 0) {
        fuzz_check_msg(err);
        return 0;
    }
    if (m->nvert < 3 || m->nface < 1) abort();
    for (i = 0; i < m->nface; i++)
        if (!(m->face_area[i] > 0) || !isfinite(m->face_area[i])) abort();
    return 0;
}
