/* stance — the CMA-ES state seen from outside (include/stance/search/cmaes.h): the
 * queries, the names of the stop criteria, and the checkpoint blob (save, blob_info,
 * restore, create_from_blob; little-endian fields closed by a CRC-32). The update itself
 * is in src/search/cmaes.c. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "stance/base/bytes.h"
#include "stance/base/error.h"
#include "stance/search/cmaes.h"
#include "search/cmaes_layout.h"

/* ---------------------------------------------------------------- queries */

int stance_cmaes_dim(const stance_cmaes *es) { return es->n; }
int stance_cmaes_lambda(const stance_cmaes *es) { return es->lambda; }
const double *stance_cmaes_best_x(const stance_cmaes *es) { return es->best_x; }
double stance_cmaes_best_f(const stance_cmaes *es) { return es->best_f; }
long stance_cmaes_generation(const stance_cmaes *es) { return es->gen; }
long stance_cmaes_evaluations(const stance_cmaes *es) { return es->evals; }
double stance_cmaes_sigma(const stance_cmaes *es) { return es->sigma; }
int stance_cmaes_stop(const stance_cmaes *es) { return es->stop; }

double stance_cmaes_condition(const stance_cmaes *es)
{
    int i;
    double dmax = 0.0, dmin = INFINITY;
    for (i = 0; i < es->n; i++) {
        if (es->D[i] > dmax) dmax = es->D[i];
        if (es->D[i] < dmin) dmin = es->D[i];
    }
    return dmin > 0.0 ? (dmax / dmin) * (dmax / dmin) : INFINITY;
}

const char *stance_cmaes_stop_name(int bit)
{
    switch (bit) {
    case STANCE_CMAES_STOP_MAXITER: return "maxiter";
    case STANCE_CMAES_STOP_MAXEVALS: return "maxevals";
    case STANCE_CMAES_STOP_FTARGET: return "ftarget";
    case STANCE_CMAES_STOP_TOLFUN: return "tolfun";
    case STANCE_CMAES_STOP_TOLX: return "tolx";
    case STANCE_CMAES_STOP_TOLUPSIGMA: return "tolupsigma";
    case STANCE_CMAES_STOP_CONDITION: return "conditioncov";
    case STANCE_CMAES_STOP_NOEFFECTAXIS: return "noeffectaxis";
    case STANCE_CMAES_STOP_NOEFFECTCOORD: return "noeffectcoord";
    case STANCE_CMAES_STOP_NUMERIC: return "numeric";
    default: return "";
    }
}

char *stance_cmaes_stop_text(int mask, char *buf, size_t len)
{
    size_t pos = 0;
    int b;
    if (!buf || len == 0) return buf;
    buf[0] = '\0';
    for (b = 0; b < STANCE_CMAES_NSTOP; b++) {
        if (mask & (1 << b)) {
            int w = snprintf(buf + pos, len - pos, "%s%s", pos ? " " : "",
                             stance_cmaes_stop_name(1 << b));
            if (w < 0 || (size_t)w >= len - pos) break;
            pos += (size_t)w;
        }
    }
    return buf;
}

/* ---------------------------------------------------------------- checkpoints */

#define BLOB_HEAD 28       /* magic, version, n, lambda, length */
#define BLOB_SCALARS 48    /* 8-byte fields after the head, see put_scalars */

static const char blob_magic[8] = { 's', 't', 'C', 'M', 'A', 'E', 'S', '\0' };

typedef struct {
    unsigned char *p;      /* write cursor target (save), or NULL      */
    const unsigned char *r;/* read source (restore)                    */
    size_t pos;
} cursor;

static void put(cursor *c, uint64_t v, int nbytes)
{
    stance_le_put(c->p + c->pos, v, nbytes);
    c->pos += (size_t)nbytes;
}

static uint64_t get(cursor *c, int nbytes)
{
    uint64_t v = stance_le_get(c->r + c->pos, nbytes);
    c->pos += (size_t)nbytes;
    return v;
}

static void put_u64(cursor *c, uint64_t v) { put(c, v, 8); }
static void put_u32(cursor *c, uint32_t v) { put(c, v, 4); }
static void put_f64(cursor *c, double x) { put(c, stance_f64_bits(x), 8); }
static void put_i64(cursor *c, long long x) { put(c, (uint64_t)x, 8); }
static uint64_t get_u64(cursor *c) { return get(c, 8); }
static uint32_t get_u32(cursor *c) { return (uint32_t)get(c, 4); }
static double get_f64(cursor *c) { return stance_f64_from_bits(get(c, 8)); }

static long long get_i64(cursor *c)
{
    uint64_t v = get_u64(c);
    /* two's complement back to signed without implementation-defined conversion */
    if (v >> 63) return -(long long)(~v) - 1;
    return (long long)v;
}

static void put_arr(cursor *c, const double *a, size_t len)
{
    size_t i;
    for (i = 0; i < len; i++) put_f64(c, a[i]);
}

static void get_arr(cursor *c, double *a, size_t len)
{
    size_t i;
    for (i = 0; i < len; i++) a[i] = get_f64(c);
}

static size_t blob_size(int n, int lambda)
{
    size_t N = (size_t)n, L = (size_t)lambda;
    size_t arrays = L + 5 * N + 2 * N * N + N + 3 * L * N + N
                  + (size_t)stance_cmaes_history_length(n, lambda);
    return BLOB_HEAD + 8 * BLOB_SCALARS + 8 * arrays + 4;
}

size_t stance_cmaes_save_size(const stance_cmaes *es)
{
    return blob_size(es->n, es->lambda);
}

/* the scalar fields in blob order; write = 1 saves es into c, else reads into es */
static void scalars(stance_cmaes *es, cursor *c, int write)
{
#define F64(field) do { if (write) put_f64(c, es->field); else es->field = get_f64(c); } while (0)
#define I64(field) do { if (write) put_i64(c, (long long)es->field); \
                        else es->field = get_i64(c); } while (0)
    int i;
    I64(mu); I64(active); I64(max_iter); I64(max_evals);
    F64(ftarget); F64(tol_fun); F64(tol_x); F64(tol_upsigma); F64(tol_condition);
    F64(sigma0); F64(mueff); F64(cs); F64(ds); F64(cc); F64(c1); F64(cmu); F64(chin);
    F64(wsum); F64(eigen_gap); I64(hist_len);
    I64(gen); I64(evals); I64(eigen_evals); I64(asked); I64(stop); I64(hist_count);
    for (i = 0; i < 4; i++) {
        if (write) put_u64(c, es->rng.s[i]); else es->rng.s[i] = get_u64(c);
    }
    I64(have_spare); F64(spare); F64(sigma); F64(best_f);
    /* reserved (zero) to keep BLOB_SCALARS fields */
    for (i = 0; i < BLOB_SCALARS - 34; i++) {
        if (write) put_u64(c, 0); else (void)get_u64(c);
    }
#undef F64
#undef I64
}

/* the arrays in blob order */
static void arrays(stance_cmaes *es, cursor *c, int write)
{
    size_t N = (size_t)es->n, L = (size_t)es->lambda;
    double *a[] = { es->w, es->lower, es->upper, es->mean, es->ps, es->pc, es->C, es->B,
                    es->D, es->z, es->y, es->xg, es->best_x, es->hist };
    size_t len[] = { L, N, N, N, N, N, N * N, N * N, N, L * N, L * N, L * N, N,
                     (size_t)es->hist_len };
    size_t i;
    for (i = 0; i < sizeof a / sizeof a[0]; i++) {
        if (write) put_arr(c, a[i], len[i]);
        else get_arr(c, a[i], len[i]);
    }
}

size_t stance_cmaes_save(const stance_cmaes *es, void *buf, size_t cap)
{
    size_t sz = stance_cmaes_save_size(es);
    cursor c;
    if (!buf || cap < sz) return 0;
    c.p = buf;
    c.r = NULL;
    c.pos = 0;
    memcpy(c.p, blob_magic, 8);
    c.pos = 8;
    put_u32(&c, STANCE_CMAES_BLOB_VERSION);
    put_u32(&c, (uint32_t)es->n);
    put_u32(&c, (uint32_t)es->lambda);
    put_u64(&c, (uint64_t)sz);
    /* save never modifies es: the cast serves the shared read/write walker */
    scalars((stance_cmaes *)es, &c, 1);
    arrays((stance_cmaes *)es, &c, 1);
    put_u32(&c, stance_crc32(c.p, c.pos));
    return c.pos;
}

int stance_cmaes_blob_info(const void *blob, size_t len, int *n, int *lambda,
                           char *err, size_t errlen)
{
    cursor c;
    uint32_t ver, bn, bl, crc;
    uint64_t blen;
    if (!blob || len < BLOB_HEAD + 4) {
        stance_err_set(err, errlen, "cmaes checkpoint: %zu bytes, too short", blob ? len : 0);
        return -1;
    }
    c.p = NULL;
    c.r = blob;
    c.pos = 0;
    if (memcmp(c.r, blob_magic, 8) != 0) {
        stance_err_set(err, errlen, "cmaes checkpoint: not a stance CMA-ES checkpoint (bad magic)");
        return -1;
    }
    c.pos = 8;
    ver = get_u32(&c);
    bn = get_u32(&c);
    bl = get_u32(&c);
    blen = get_u64(&c);
    if (ver != STANCE_CMAES_BLOB_VERSION) {
        stance_err_set(err, errlen, "cmaes checkpoint: format version %u, this build reads %d",
                (unsigned)ver, STANCE_CMAES_BLOB_VERSION);
        return -1;
    }
    if (bn < 1 || bn > 100000 || bl < 2 || bl > 10000000) {
        stance_err_set(err, errlen, "cmaes checkpoint: implausible n = %u, lambda = %u",
                (unsigned)bn, (unsigned)bl);
        return -1;
    }
    if (blen != len || blen != blob_size((int)bn, (int)bl)) {
        stance_err_set(err, errlen, "cmaes checkpoint: length %zu, header says %llu, n = %u and "
                "lambda = %u need %zu (truncated or damaged)", len, (unsigned long long)blen,
                (unsigned)bn, (unsigned)bl, blob_size((int)bn, (int)bl));
        return -1;
    }
    c.pos = len - 4;
    crc = get_u32(&c);
    if (crc != stance_crc32(c.r, len - 4)) {
        stance_err_set(err, errlen, "cmaes checkpoint: checksum mismatch (corrupted)");
        return -1;
    }
    if (n) *n = (int)bn;
    if (lambda) *lambda = (int)bl;
    return 0;
}

int stance_cmaes_restore(stance_cmaes *es, const void *blob, size_t len,
                         char *err, size_t errlen)
{
    stance_cmaes t;
    cursor c;
    int n, lam, i, bad = 0;
    if (!es) { stance_err_set(err, errlen, "cmaes checkpoint: no optimizer"); return -1; }
    if (stance_cmaes_blob_info(blob, len, &n, &lam, err, errlen) != 0) return -1;
    if (n != es->n || lam != es->lambda) {
        stance_err_set(err, errlen, "cmaes checkpoint: saved for n = %d, lambda = %d; optimizer has "
                "n = %d, lambda = %d", n, lam, es->n, es->lambda);
        return -1;
    }
    /* scalars into a copy first, checked before anything of es changes */
    t = *es;
    c.p = NULL;
    c.r = blob;
    c.pos = BLOB_HEAD;
    scalars(&t, &c, 0);
    if (t.mu < 1 || t.mu >= lam || t.hist_len != es->hist_len || t.hist_count < 0
        || t.hist_count > t.hist_len || (t.asked != 0 && t.asked != 1)
        || (t.have_spare != 0 && t.have_spare != 1) || t.gen < 0 || t.evals < 0
        || t.eigen_evals < 0 || t.eigen_evals > t.evals || !(t.sigma > 0.0)
        || !(t.sigma0 > 0.0) || t.max_iter < 1 || t.max_evals < 0
        || (t.rng.s[0] | t.rng.s[1] | t.rng.s[2] | t.rng.s[3]) == 0)
        bad = 1;
    if (bad) {
        stance_err_set(err, errlen, "cmaes checkpoint: invalid content (checksum good, fields not)");
        return -1;
    }
    *es = t;
    stance_cmaes_layout(es);
    arrays(es, &c, 0);
    for (i = 0; i < lam; i++) es->order[i] = i;
    return 0;
}

stance_cmaes *stance_cmaes_create_from_blob(const void *blob, size_t len,
                                            char *err, size_t errlen)
{
    stance_cmaes_opts o;
    stance_cmaes *es;
    int n, lam;
    if (stance_cmaes_blob_info(blob, len, &n, &lam, err, errlen) != 0) return NULL;
    stance_cmaes_opts_default(&o);
    o.lambda = lam;
    es = stance_cmaes_create(n, NULL, &o, err, errlen);
    if (!es) return NULL;
    if (stance_cmaes_restore(es, blob, len, err, errlen) != 0) {
        stance_cmaes_free(es);
        return NULL;
    }
    return es;
}
