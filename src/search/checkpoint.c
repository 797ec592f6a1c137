/* stance — the optimizer's checkpoint: its state in bytes and back, the file's CRC,
 * and the settings hash that names what a checkpoint was made with (format:
 * src/search/checkpoint.h; hash: include/stance/search/optimize.h). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stance/base/bytes.h"
#include "stance/base/error.h"
#include "stance/base/file.h"
#include "search/checkpoint.h"

/* ------------------------------------------------------------ byte buffers */

typedef struct {
    unsigned char *b;
    size_t len, cap;
    int oom;
} bytes;

static void put_raw(bytes *o, const void *p, size_t n)
{
    if (o->oom) return;
    if (o->len + n > o->cap) {
        size_t cap = o->cap ? o->cap : 4096;
        unsigned char *nb;
        while (cap < o->len + n) cap *= 2;
        nb = realloc(o->b, cap);
        if (!nb) { o->oom = 1; return; }
        o->b = nb;
        o->cap = cap;
    }
    memcpy(o->b + o->len, p, n);
    o->len += n;
}

/* n little-endian bytes of v */
static void put_le(bytes *o, uint64_t v, int n)
{
    unsigned char b[8];
    stance_le_put(b, v, n);
    put_raw(o, b, (size_t)n);
}

static void put_u32(bytes *o, uint32_t v) { put_le(o, v, 4); }
static void put_u64(bytes *o, uint64_t v) { put_le(o, v, 8); }
static void put_f64(bytes *o, double x) { put_le(o, stance_f64_bits(x), 8); }

/* reading: a cursor that turns an overrun into a flag */
typedef struct {
    const unsigned char *b;
    size_t len, pos;
    int bad;
} cursor;

static uint64_t get_n(cursor *c, int n)
{
    uint64_t v;
    if (c->bad || c->len - c->pos < (size_t)n) { c->bad = 1; return 0; }
    v = stance_le_get(c->b + c->pos, n);
    c->pos += (size_t)n;
    return v;
}

static uint32_t get_u32(cursor *c) { return (uint32_t)get_n(c, 4); }
static uint64_t get_u64(cursor *c) { return get_n(c, 8); }
static double get_f64(cursor *c) { return stance_f64_from_bits(get_n(c, 8)); }

/* ------------------------------------------------------------ settings hash */

/* the problem a sim poses: model, controller base, posture, perturbation, integrator */
static void hash_sim(stance_fnv *fp, const stance_sim *s)
{
    const stance_model *m = s->m;
    stance_fnv f = *fp;
    int i;
    stance_fnv_str(&f, m->name);
    stance_fnv_u64(&f, (uint64_t)m->nq);
    stance_fnv_u64(&f, (uint64_t)m->nmtu);
    for (i = 0; i < m->nmtu; i++) {
        stance_fnv_str(&f, m->mtu_name[i]);
        stance_fnv_u64(&f, (uint64_t)s->ctl.group[i]);
        stance_fnv_f64(&f, s->ctl.uff[i]);
        stance_fnv_f64(&f, s->ctl.vmax[i]);
    }
    stance_fnv_f64(&f, s->ctl.tau_fb);
    stance_fnv_f64(&f, s->ctl.tau_trans);
    if (m->nlimit > 0) {   /* only then: checkpoints made before limits existed stay valid */
        stance_fnv_str(&f, "coordinate limits");
        stance_fnv_u64(&f, (uint64_t)m->nlimit);
        for (i = 0; i < m->nlimit; i++) {
            stance_fnv_u64(&f, (uint64_t)m->lim_coord[i]);
            stance_fnv_f64(&f, m->lim_lower[i]);
            stance_fnv_f64(&f, m->lim_upper[i]);
            stance_fnv_f64(&f, m->lim_k_lower[i]);
            stance_fnv_f64(&f, m->lim_k_upper[i]);
            stance_fnv_f64(&f, m->lim_damping[i]);
            stance_fnv_f64(&f, m->lim_transition[i]);
        }
    }
    for (i = 0; i < m->nq; i++) stance_fnv_f64(&f, s->q0[i]);
    stance_fnv_f64(&f, s->floor_y);
    stance_fnv_f64(&f, s->duration);
    stance_fnv_u64(&f, (uint64_t)s->pert.enabled);
    if (s->pert.enabled) {
        stance_fnv_f64(&f, s->pert.direction_deg);
        stance_fnv_f64(&f, s->pert.onset);
        stance_fnv_f64(&f, s->pert.amplitude);
        stance_fnv_f64(&f, s->pert.duration);
    }
    stance_fnv_u64(&f, (uint64_t)s->method);
    stance_fnv_f64(&f, s->rtol);
    stance_fnv_f64(&f, s->atol);
    stance_fnv_f64(&f, s->h);
    stance_fnv_f64(&f, s->hmax);
    stance_fnv_f64(&f, s->output_dt);
    *fp = f;
}

uint64_t stance_opt_settings_hash(const stance_opt_config *c)
{
    const stance_sim *s = c->sim;
    stance_fnv f;
    int i;
    f.h = STANCE_FNV_BASIS;
    stance_fnv_str(&f, "stance optimize settings v1");
    stance_fnv_u64(&f, STANCE_OPT_DIM);
    for (i = 0; i < STANCE_OPT_DIM; i++) stance_fnv_f64(&f, c->x0[i]);
    if (c->log_space) stance_fnv_str(&f, "log space");
    stance_fnv_u64(&f, (uint64_t)c->lambda);
    stance_fnv_f64(&f, c->sigma0);
    stance_fnv_u64(&f, c->seed);
    hash_sim(&f, s);
    if (c->nvariant > 0) {
        stance_fnv_str(&f, "robustness variants");
        stance_fnv_u64(&f, (uint64_t)c->nvariant);
        for (i = 0; i < c->nvariant; i++) hash_sim(&f, c->variant[i]);
    }
    if (c->stab_mode) {
        stance_fnv_str(&f, "stability");
        stance_fnv_u64(&f, (uint64_t)c->stab_mode);
        stance_fnv_f64(&f, c->stab_weight);
        stance_fnv_f64(&f, c->stab_target);
        stance_fnv_f64(&f, c->stab_opts.eps);
        stance_fnv_f64(&f, c->stab_opts.segment);
        stance_fnv_f64(&f, c->stab_opts.duration);
        stance_fnv_f64(&f, c->stab_opts.transient);
        hash_sim(&f, c->stab_sim);
        if (c->stab_margin_sim) {
            stance_fnv_str(&f, "delay margin");
            stance_fnv_f64(&f, c->stab_margin_sim->tau);
            hash_sim(&f, c->stab_margin_sim);
        }
    }
    return f.h;
}

/* ------------------------------------------------------------ state and checkpoint */

int stance_opt_state_push(stance_opt_state *st, const stance_opt_gen *g)
{
    if (st->ngen >= st->cap) {
        long cap = st->cap ? 2 * st->cap : 256;
        stance_opt_gen *nh = realloc(st->hist, (size_t)cap * sizeof *nh);
        if (!nh) return -1;
        st->hist = nh;
        st->cap = cap;
    }
    st->hist[st->ngen++] = *g;
    return 0;
}

int stance_opt_ckpt_write(const char *path, const stance_opt_state *st, uint64_t hash,
                          int lambda, const stance_cmaes *es, char *err, size_t errlen)
{
    bytes o;
    size_t blen = stance_cmaes_save_size(es);
    unsigned char *blob = malloc(blen ? blen : 1);
    char tmp[4200];
    FILE *f;
    long g;
    int i, rc;
    memset(&o, 0, sizeof o);
    if (!blob || stance_cmaes_save(es, blob, blen) != blen) {
        free(blob);
        stance_err_set(err, errlen, "%s: out of memory", path);
        return -1;
    }
    put_raw(&o, "stOPTCK", 8);
    put_u32(&o, STANCE_OPT_CKPT_VERSION);
    put_u32(&o, STANCE_OPT_DIM);
    put_u32(&o, (uint32_t)lambda);
    put_u64(&o, hash);
    put_u32(&o, (uint32_t)st->ngen);
    put_u64(&o, (uint64_t)st->evals);
    for (i = 0; i < STANCE_OPT_DIM; i++) put_f64(&o, st->best_x[i]);
    put_f64(&o, st->best_j);
    put_f64(&o, st->best_j_fail);
    put_f64(&o, st->best_j_pos);
    put_f64(&o, st->best_t_fall);
    put_u32(&o, st->best_stood);
    put_u32(&o, st->best_gen);
    for (g = 0; g < st->ngen; g++) {
        const stance_opt_gen *h = &st->hist[g];
        put_u32(&o, h->gen);
        put_u64(&o, h->evals);
        put_f64(&o, h->best_j);
        put_u32(&o, h->best_stood);
        put_f64(&o, h->median_j);
        put_f64(&o, h->sigma);
        put_u32(&o, h->nstood);
        put_f64(&o, h->best_ever_j);
        put_u32(&o, h->best_ever_stood);
    }
    put_u64(&o, (uint64_t)blen);
    put_raw(&o, blob, blen);
    free(blob);
    if (!o.oom) put_u32(&o, stance_crc32(o.b, o.len));
    if (o.oom) {
        free(o.b);
        stance_err_set(err, errlen, "%s: out of memory", path);
        return -1;
    }
    f = stance_atomic_open(path, tmp, sizeof tmp, err, errlen);
    if (!f) { free(o.b); return -1; }
    if (fwrite(o.b, 1, o.len, f) != o.len) {
        fclose(f);
        remove(tmp);
        free(o.b);
        stance_err_set(err, errlen, "%s: write failed: %s", tmp, strerror(errno));
        return -1;
    }
    free(o.b);
    rc = stance_atomic_commit(f, tmp, path, err, errlen);
    return rc;
}

int stance_opt_ckpt_read(const char *path, stance_opt_state *st, uint64_t hash, int lambda,
                         stance_cmaes *es, char *err, size_t errlen)
{
    unsigned char *b = NULL;
    size_t len = 0, blen;
    cursor c;
    uint32_t ver, dim, lam, ngen, crc;
    uint64_t h;
    long g;
    int i, rc;
    char e[STANCE_ERR_MAX];
    rc = stance_file_read(path, (size_t)1 << 30, &b, &len, err, errlen);
    if (rc == -2) stance_err_set(err, errlen, "%s: larger than 1 GiB, not a checkpoint", path);
    if (rc) return -1;
    if (len < 44 || memcmp(b, "stOPTCK", 8) != 0) {
        stance_err_set(err, errlen, "%s: not a stance optimize checkpoint (bad magic or too short)", path);
        goto fail;
    }
    memset(&c, 0, sizeof c);
    c.b = b;
    c.len = len - 4;
    c.pos = 8;
    crc = (uint32_t)stance_le_get(b + len - 4, 4);
    if (crc != stance_crc32(b, len - 4)) {
        stance_err_set(err, errlen, "%s: checksum mismatch: the file is corrupted (truncated or "
                "modified); delete it to start over", path);
        goto fail;
    }
    ver = get_u32(&c);
    dim = get_u32(&c);
    lam = get_u32(&c);
    h = get_u64(&c);
    if (ver != STANCE_OPT_CKPT_VERSION) {
        stance_err_set(err, errlen, "%s: checkpoint format version %u, this program reads %d", path,
                (unsigned)ver, STANCE_OPT_CKPT_VERSION);
        goto fail;
    }
    if (dim != STANCE_OPT_DIM || lam != (uint32_t)lambda || h != hash) {
        stance_err_set(err, errlen, "%s: the checkpoint was made with different settings "
                "(dimension %u, lambda %u, settings hash %016llx; these settings: %d, %d, "
                "%016llx) — resume with the same settings (if the template file has changed "
                "since, start.txt beside the checkpoint holds the start gains) or use another "
                "--out", path,
                (unsigned)dim, (unsigned)lam, (unsigned long long)h, STANCE_OPT_DIM, lambda,
                (unsigned long long)hash);
        goto fail;
    }
    ngen = get_u32(&c);
    st->evals = (long)get_u64(&c);
    for (i = 0; i < STANCE_OPT_DIM; i++) st->best_x[i] = get_f64(&c);
    st->best_j = get_f64(&c);
    st->best_j_fail = get_f64(&c);
    st->best_j_pos = get_f64(&c);
    st->best_t_fall = get_f64(&c);
    st->best_stood = get_u32(&c);
    st->best_gen = get_u32(&c);
    if (c.bad || ngen > 100000000u) {
        stance_err_set(err, errlen, "%s: truncated checkpoint", path);
        goto fail;
    }
    st->ngen = 0;
    for (g = 0; g < (long)ngen; g++) {
        stance_opt_gen r;
        r.gen = get_u32(&c);
        r.evals = get_u64(&c);
        r.best_j = get_f64(&c);
        r.best_stood = get_u32(&c);
        r.median_j = get_f64(&c);
        r.sigma = get_f64(&c);
        r.nstood = get_u32(&c);
        r.best_ever_j = get_f64(&c);
        r.best_ever_stood = get_u32(&c);
        if (c.bad) break;
        if (stance_opt_state_push(st, &r)) { stance_err_set(err, errlen, "%s: out of memory", path); goto fail; }
    }
    blen = (size_t)get_u64(&c);
    if (c.bad || c.len - c.pos != blen) {
        stance_err_set(err, errlen, "%s: inconsistent checkpoint length", path);
        goto fail;
    }
    if (stance_cmaes_restore(es, c.b + c.pos, blen, e, sizeof e)) {
        stance_err_set(err, errlen, "%s: CMA-ES state: %s", path, e);
        goto fail;
    }
    if (stance_cmaes_generation(es) != (long)ngen) {
        stance_err_set(err, errlen, "%s: CMA-ES state at generation %ld, history at %u", path,
                stance_cmaes_generation(es), (unsigned)ngen);
        goto fail;
    }
    free(b);
    return 0;
fail:
    free(b);
    return -1;
}
