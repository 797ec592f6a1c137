/* fuzz target: a contact folder (stance_contact_load, src/contact/contact.c). Sections, in
 * order: contact.txt, a.mesh, b.mesh (the seeds name the meshes `mesh a.mesh`...). */
#include "fuzz.h"
#include <math.h>
#include "stance/contact/contact.h"

static const char *const names[] = { "contact.txt", "a.mesh", "b.mesh" };

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[STANCE_ERR_MAX];
    const char *dir = fuzz_dir(names, 3);
    stance_contact *c;
    int k, i;
    fuzz_write_sections(data, size, names, 3);
    err[0] = '\0';
    c = stance_contact_load(dir, err, sizeof err);
    if (!c) {
        fuzz_check_msg(err);
        return 0;
    }
    /* every accepted face has a positive, finite area */
    for (k = 0; k < c->nmesh; k++)
        for (i = 0; i < c->mesh[k].nface; i++)
            if (!(c->mesh[k].face_area[i] > 0) || !isfinite(c->mesh[k].face_area[i])) abort();
    stance_contact_free(c);
    return 0;
}
