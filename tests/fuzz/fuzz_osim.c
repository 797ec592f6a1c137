/* fuzz target: an OpenSim model file (stance_osim_import, src/import/osim_*.c + src/io/xml.c).
 * An imported model must be what `stance import` can write and load back: it is
 * written with stance_model_write and loaded with stance_model_load, which must
 * succeed with the same counts (else the importer let through something the model
 * format refuses: a corrupted result). */
#include "fuzz.h"
#include "stance/import/osim.h"

static const char *const names[] = { "model.osim" };
static const char *const files[] = { "model.txt", "bodies.txt", "functions.txt", "joints.txt",
                                     "muscles.txt", "wraps.txt" };

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[STANCE_ERR_MAX], path[512], dir2[600], p[700];
    static stance_model *m;          /* ~1 MB, reused */
    stance_model *l;
    int i;
    if (!m && !(m = malloc(sizeof *m))) return 0;
    fuzz_dir(names, 1);
    fuzz_write(names[0], data, size, path, sizeof path);
    err[0] = '\0';
    if (stance_osim_import(path, NULL, m, err, sizeof err) != 0) {
        fuzz_check_msg(err);
        return 0;
    }
    snprintf(dir2, sizeof dir2, "%s/out", fuzz_dir_);
    if (stance_model_write(m, dir2, "fuzz", err, sizeof err) != 0) {
        fprintf(stderr, "fuzz_osim: an imported model cannot be written: %s\n", err);
        abort();
    }
    l = stance_model_load(dir2, err, sizeof err);
    if (!l) {
        fprintf(stderr, "fuzz_osim: an imported model does not load back: %s\n", err);
        abort();
    }
    if (l->nbody != m->nbody || l->ncoord != m->ncoord || l->nq != m->nq || l->nmtu != m->nmtu
        || l->npath != m->npath || l->nwrap != m->nwrap || l->npwrap != m->npwrap
        || l->ncoupled != m->ncoupled) abort();
    stance_model_free(l);
    for (i = 0; i < 6; i++) {
        snprintf(p, sizeof p, "%s/%s", dir2, files[i]);
        unlink(p);
    }
    rmdir(dir2);
    return 0;
}
