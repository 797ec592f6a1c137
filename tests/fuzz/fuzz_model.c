/* fuzz target: a model folder (stance_model_load, src/model/model_read.c). Sections, in order:
 * model.txt, bodies.txt, functions.txt, joints.txt, muscles.txt, wraps.txt, bushings.txt
 * (see fuzz.h).
 * An accepted model must also survive the writer: stance_model_write to a second
 * folder, loaded again, gives the same counts and the same numbers, bit for bit (the
 * writer prints the shortest exact form) — a model the reader accepts but its own
 * writer cannot reproduce would be a corrupted result. */
#include "fuzz.h"

static const char *const names[] = { "model.txt", "bodies.txt", "functions.txt",
                                      "joints.txt", "muscles.txt", "wraps.txt", "bushings.txt" };
#define NNAMES 7

static int same(const double *a, const double *b, size_t n)
{
    return memcmp(a, b, n * sizeof *a) == 0;
}

static void round_trip(const char *dir, const stance_model *m)
{
    char dir2[600], err[STANCE_ERR_MAX], p[700];
    stance_model *l;
    int i, b, c;
    snprintf(dir2, sizeof dir2, "%s/rt", dir);
    err[0] = '\0';
    if (stance_model_write(m, dir2, "fuzz", err, sizeof err) != 0) {
        fprintf(stderr, "fuzz_model: an accepted model cannot be written: %s\n", err);
        abort();
    }
    l = stance_model_load(dir2, err, sizeof err);
    if (!l) {
        fprintf(stderr, "fuzz_model: the written model does not load: %s\n", err);
        abort();
    }
    if (l->nbody != m->nbody || l->ncoord != m->ncoord || l->nq != m->nq || l->nmtu != m->nmtu
        || l->npath != m->npath || !same(l->gravity, m->gravity, 3) || l->nwrap != m->nwrap
        || l->npwrap != m->npwrap || l->ncoupled != m->ncoupled || l->nbush != m->nbush
        || l->nexop != m->nexop) abort();
    for (i = 0; i < m->nbush; i++)
        if (strcmp(l->bush_name[i], m->bush_name[i]) || l->bush_type[i] != m->bush_type[i]
            || memcmp(l->bush_body[i], m->bush_body[i], sizeof m->bush_body[i])
            || !same(l->bush_pos[i][0], m->bush_pos[i][0], 6) || !same(l->bush_ori[i][0], m->bush_ori[i][0], 6)
            || !same(l->bush_k[i], m->bush_k[i], 6) || !same(l->bush_c[i], m->bush_c[i], 6)
            || memcmp(l->bush_expr[i], m->bush_expr[i], sizeof m->bush_expr[i])) abort();
    if (memcmp(l->exop_code, m->exop_code, (size_t)m->nexop * sizeof m->exop_code[0])
        || !same(l->exop_val, m->exop_val, (size_t)m->nexop)) abort();
    for (i = 0; i < m->nwrap; i++)
        if (!same(l->wrap_pos[i], m->wrap_pos[i], 3) || !same(l->wrap_ori[i], m->wrap_ori[i], 3)
            || !same(&l->wrap_radius[i], &m->wrap_radius[i], 1) || l->wrap_sign[i] != m->wrap_sign[i]
            || l->wrap_type[i] != m->wrap_type[i] || !same(l->wrap_dim[i], m->wrap_dim[i], 3))
            abort();
    for (i = 0; i < m->npwrap; i++)
        if (l->pwrap_wrap[i] != m->pwrap_wrap[i] || l->pwrap_range[i][0] != m->pwrap_range[i][0]
            || l->pwrap_range[i][1] != m->pwrap_range[i][1] || l->pwrap_method[i] != m->pwrap_method[i]) abort();
    for (b = 0; b < m->nbody; b++)
        if (!same(&l->body_mass[b], &m->body_mass[b], 1) || !same(l->body_com[b], m->body_com[b], 3)
            || !same(l->body_inertia[b], m->body_inertia[b], 6)
            || !same(l->jnt_parent_pos[b], m->jnt_parent_pos[b], 3)
            || !same(l->jnt_child_ori[b], m->jnt_child_ori[b], 3)) abort();
    for (c = 0; c < m->ncoord; c++)
        if (!same(l->coord_range[c], m->coord_range[c], 2) || l->coord_locked[c] != m->coord_locked[c]
            || !same(&l->coord_default[c], &m->coord_default[c], 1)
            || l->coord_coupled[c] != m->coord_coupled[c]
            || (m->coord_coupled[c] && l->coord_couple_coord[c] != m->coord_couple_coord[c])) abort();
    for (i = 0; i < m->nmtu; i++)
        if (!same(&l->mtu_fmax[i], &m->mtu_fmax[i], 1) || !same(&l->mtu_lts[i], &m->mtu_lts[i], 1))
            abort();
    stance_model_free(l);
    for (i = 0; i < NNAMES; i++) {
        snprintf(p, sizeof p, "%s/%s", dir2, names[i]);
        unlink(p);
    }
    rmdir(dir2);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[STANCE_ERR_MAX];
    const char *dir = fuzz_dir(names, NNAMES);
    stance_model *m;
    fuzz_write_sections(data, size, names, NNAMES);
    err[0] = '\0';
    m = stance_model_load(dir, err, sizeof err);
    if (!m) fuzz_check_msg(err);
    else round_trip(dir, m);
    stance_model_free(m);
    return 0;
}
