/* stance — parallel evaluation of controller candidates, the CMA-ES gain optimisation
 * with atomic checkpoints, and the u_ff-stage helpers (include/stance/search/search.h). */
#include "stance/base/file.h"
#include "stance/base/pool.h"
#include "stance/base/clock.h"
#include "stance/base/error.h"
#include "stance/search/search.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/utsname.h>
#include <time.h>
#include <unistd.h>

#include "stance/search/cmaes.h"
#include "stance/sim/posture.h"

/* ------------------------------------------------------------ Eq 8 */

void stance_eq8_paper_gains(double P, double D, double kp[STANCE_NGROUP], double kd[STANCE_NGROUP])
{
    /* Kaminishi et al. 2019, Eq 8 as printed, in the order of stance_group */
    static const double rp[STANCE_NGROUP] = {
        0.50, 0.48, 0.45, 0.50, 0.33, 0.28, 0.17, 0.30, 0.50, 0.49, 0.39
    };
    static const double rd[STANCE_NGROUP] = {
        0.23, 0.11, 0.05, 0.16, 0.05, 0.23, 0.06, 0.27, 0.11, 0.05, 0.05
    };
    int g;
    for (g = 0; g < STANCE_NGROUP; g++) {
        kp[g] = P * rp[g];
        kd[g] = D * rd[g];
    }
}

/* ------------------------------------------------------------ world and sim */

stance_world *stance_world_load(const char *model_dir, const char *limits_file,
                                const char *contact_dir, const char *posture_file,
                                char *err, size_t errlen)
{
    stance_world *w = calloc(1, sizeof *w);
    int i;
    if (!w) { stance_err_set(err, errlen, "out of memory"); return NULL; }
    w->m = stance_model_load(model_dir, err, errlen);
    if (!w->m) goto fail;
    if (limits_file && stance_model_load_limits(w->m, limits_file, err, errlen)) goto fail;
    w->mus = calloc((size_t)(w->m->nmtu > 0 ? w->m->nmtu : 1), sizeof *w->mus);
    if (!w->mus) { stance_err_set(err, errlen, "out of memory"); goto fail; }
    for (i = 0; i < w->m->nmtu; i++) {
        char e[STANCE_ERR_MAX];
        if (stance_muscle_params_build(w->m, i, &w->mus[i], e, sizeof e)) {
            stance_err_set(err, errlen, "%s: muscle %s: %s", model_dir, w->m->mtu_name[i], e);
            goto fail;
        }
    }
    w->contact = stance_contact_load(contact_dir, err, errlen);
    if (!w->contact) goto fail;
    if (stance_posture_load(posture_file, w->m, w->q0, &w->floor_y, err, errlen)) goto fail;
    return w;
fail:
    stance_world_free(w);
    return NULL;
}

void stance_world_free(stance_world *w)
{
    if (!w) return;
    stance_contact_free(w->contact);
    free(w->mus);
    stance_model_free(w->m);
    free(w);
}

void stance_sim_settings_default(stance_sim_settings *st)
{
    memset(st, 0, sizeof *st);
    st->duration = 5.0;
    st->perturbed = 1;
    st->direction_deg = 0.0;
    st->onset = 0.5;
    st->amplitude = STANCE_PERTURB_AMPLITUDE;
    st->rise = STANCE_PERTURB_RISE;
    st->method = STANCE_INT_DOPRI5;
    st->rtol = 1e-4;
    st->atol = 1e-5;
    st->h = 0.0;
    st->hmax = 0.0;
    st->output_dt = 0.0;
}

stance_sim *stance_world_sim(const stance_world *w, const stance_controller *ctl,
                             const stance_sim_settings *st, char *err, size_t errlen)
{
    stance_sim *s = calloc(1, sizeof *s);
    if (!s) { stance_err_set(err, errlen, "out of memory"); return NULL; }
    s->m = w->m;
    s->mus = w->mus;
    s->contact = w->contact;
    s->ctl = *ctl;
    if (st->perturbed)
        stance_perturb_sized(&s->pert, st->direction_deg, st->onset, st->amplitude, st->rise);
    else memset(&s->pert, 0, sizeof s->pert);
    memcpy(s->q0, w->q0, sizeof s->q0);
    s->floor_y = w->floor_y;
    s->duration = st->duration;
    s->method = st->method;
    s->rtol = st->rtol;
    s->atol = st->atol;
    s->h = st->h;
    s->hmax = st->hmax;
    s->output_dt = st->output_dt;
    if (stance_sim_prepare(s, err, errlen)) {
        free(s);
        return NULL;
    }
    return s;
}

/* ------------------------------------------------------------ batches of runs */

struct stance_batch {
    const stance_sim *s;
    stance_pool *pool;
    int nthreads;
    stance_run **run;                  /* nthreads: one run per worker              */
    stance_job *jobs;                  /* the current batch                         */
};

/* a stability job: the growth rate as the job's J. A sim of another delay than the
 * run was made for (the delay margin) needs a delay line of its own: a run of its own,
 * made for the job (a few MB, against a second of analysis). */
static void run_stability_job(stance_run *r, const stance_sim *own, stance_job *j)
{
    stance_stability *st = malloc(sizeof *st);
    stance_run *tmp = NULL;
    char err[STANCE_ERR_MAX];
    memset(&j->res, 0, sizeof j->res);
    j->status = 0;
    j->res.stood = 1;
    j->res.t_fall = r->s->duration;
    if (r->s->tau != own->tau) {
        tmp = stance_run_create(r->s);
        if (tmp) tmp->ctl = r->ctl;
        r = tmp;
    }
    if (!st || !r || stance_stability_analyze(r, j->stability, 1, 1e-3, st, err, sizeof err)) {
        j->res.j = STANCE_OPT_RATE_FAILED;
    } else {
        j->res.j = st->g.rate;
        j->res.steps = st->steps;
        j->res.evaluations = st->evaluations;
        j->res.wall_s = st->wall_s;
    }
    stance_run_free(tmp);
    free(st);
}

/* one job on run r: its own controller and recorder, from the reset state */
static void run_job(stance_run *r, stance_job *j)
{
    const stance_sim *own = r->s;
    if (j->sim) r->s = j->sim;   /* same sizes and delay: the run's buffers fit */
    r->ctl = j->ctl;
    r->record = j->record;
    r->record_ctx = j->record_ctx;
    if (j->stability) {
        run_stability_job(r, own, j);
    } else {
        stance_run_reset(r);
        j->status = stance_run_simulate(r, &j->res);
    }
    j->done = 1;
    r->s = own;
    r->ctl = NULL;
    r->record = NULL;
    r->record_ctx = NULL;
}

static void batch_task(void *ctx, int worker, int k)
{
    stance_batch *b = ctx;
    run_job(b->run[worker], &b->jobs[k]);
}

stance_batch *stance_batch_create(const stance_sim *s, int nthreads, char *err, size_t errlen)
{
    stance_batch *b;
    int i;
    if (nthreads < 1) {
        stance_err_set(err, errlen, "the number of threads must be >= 1, got %d", nthreads);
        return NULL;
    }
    b = calloc(1, sizeof *b);
    if (!b) { stance_err_set(err, errlen, "out of memory"); return NULL; }
    b->s = s;
    b->nthreads = nthreads;
    b->run = calloc((size_t)nthreads, sizeof *b->run);
    if (!b->run) { stance_err_set(err, errlen, "out of memory"); goto fail; }
    for (i = 0; i < nthreads; i++) {
        b->run[i] = stance_run_create(s);
        if (!b->run[i]) { stance_err_set(err, errlen, "out of memory"); goto fail; }
    }
    b->pool = stance_pool_create(nthreads, err, errlen);
    if (!b->pool) goto fail;
    return b;
fail:
    stance_batch_free(b);
    return NULL;
}

void stance_batch_free(stance_batch *b)
{
    int i;
    if (!b) return;
    stance_pool_free(b->pool);
    if (b->run)
        for (i = 0; i < b->nthreads; i++) stance_run_free(b->run[i]);
    free(b->run);
    free(b);
}

int stance_batch_threads(const stance_batch *b)
{
    return b->nthreads;
}

int stance_batch_run(stance_batch *b, stance_job *jobs, int n,
                     const volatile sig_atomic_t *cancel,
                     stance_pool_progress_fn progress, void *progress_ctx)
{
    int k, r;
    for (k = 0; k < n; k++) {
        jobs[k].done = 0;
        jobs[k].status = 0;
        memset(&jobs[k].res, 0, sizeof jobs[k].res);
    }
    if (n <= 0) return 0;
    b->jobs = jobs;
    r = stance_pool_run(b->pool, n, batch_task, b, NULL, cancel, progress, progress_ctx);
    b->jobs = NULL;
    /* a flag raised after the last job started still counts when a job is missing */
    for (k = 0; k < n; k++)
        if (!jobs[k].done) r = 1;
    return r;
}

/* the stem of a muscle name with a mirror ("soleus" of "soleus_r") into buf; 0, or -1
 * if the muscle has no mirror */
static int mtu_stem(const stance_model *m, int i, char *buf, size_t len)
{
    size_t n = strlen(m->mtu_name[i]);
    if (stance_mtu_mirror(m, i) < 0 || n < 2 || n - 2 >= len) return -1;
    memcpy(buf, m->mtu_name[i], n - 2);
    buf[n - 2] = '\0';
    return 0;
}

/* u_ff lines: one per type where both sides have the same bits, else per muscle */
static void write_uff_lines(FILE *f, const stance_model *m, const double *uff)
{
    char stem[STANCE_NAME_MAX];
    int i;
    for (i = 0; i < m->nmtu; i++) {
        int j = stance_mtu_mirror(m, i);
        if (j >= 0 && memcmp(&uff[i], &uff[j], sizeof uff[i]) == 0
            && mtu_stem(m, i, stem, sizeof stem) == 0) {
            if (i < j) fprintf(f, "uff %-12s %.17g\n", stem, uff[i]);
            continue;
        }
        fprintf(f, "uff %-12s %.17g\n", m->mtu_name[i], uff[i]);
    }
}

static void write_comments(FILE *f, const char *const *comment, int n)
{
    int k;
    for (k = 0; k < n; k++)
        if (comment[k]) fprintf(f, "# %s\n", comment[k]);
}

int stance_uff_write(const char *path, const stance_model *m, const double *uff,
                     const char *const *comment, int ncomment, char *err, size_t errlen)
{
    char tmp[4200];
    FILE *f = stance_atomic_open(path, tmp, sizeof tmp, err, errlen);
    if (!f) return -1;
    write_comments(f, comment, ncomment);
    fprintf(f, "# format: params/README.md (Controller, u_ff file)\n");
    write_uff_lines(f, m, uff);
    return stance_atomic_commit(f, tmp, path, err, errlen);
}

int stance_groups_write(const char *path, const stance_model *m, const int *group,
                        char *err, size_t errlen)
{
    char tmp[4200], stem[STANCE_NAME_MAX];
    FILE *f = stance_atomic_open(path, tmp, sizeof tmp, err, errlen);
    int i;
    if (!f) return -1;
    fprintf(f, "# the controller's muscle groups (one line per muscle type when both sides agree)\n"
               "# format: params/README.md (Controller, groups file)\n");
    for (i = 0; i < m->nmtu; i++) {
        int j = stance_mtu_mirror(m, i);
        if (j >= 0 && group[i] == group[j] && mtu_stem(m, i, stem, sizeof stem) == 0) {
            if (i < j) fprintf(f, "muscle %-12s %s\n", stem, stance_group_name[group[i]]);
            continue;
        }
        fprintf(f, "muscle %-12s %s\n", m->mtu_name[i], stance_group_name[group[i]]);
    }
    return stance_atomic_commit(f, tmp, path, err, errlen);
}

int stance_controller_write(const char *path, const stance_model *m,
                            const stance_controller *c, const char *groups_rel,
                            const char *const *comment, int ncomment,
                            char *err, size_t errlen)
{
    char tmp[4200];
    FILE *f = stance_atomic_open(path, tmp, sizeof tmp, err, errlen);
    int g;
    if (!f) return -1;
    write_comments(f, comment, ncomment);
    fprintf(f, "# format: params/README.md (Controller, controller file)\n");
    fprintf(f, "groups %s\n\n", groups_rel);
    fprintf(f, "#    group              KP  KD\n");
    for (g = 0; g < STANCE_NGROUP; g++)
        fprintf(f, "gain %-18s %.17g %.17g\n", stance_group_name[g], c->kp[g], c->kd[g]);
    fprintf(f, "\ndelay_feedback     %.17g   # s\n", c->tau_fb);
    fprintf(f, "delay_transmission %.17g   # s\n\n", c->tau_trans);
    write_uff_lines(f, m, c->uff);
    return stance_atomic_commit(f, tmp, path, err, errlen);
}

/* ------------------------------------------------------------ mirroring */

double stance_mirror_direction(double deg)
{
    double d = fmod(180.0 - deg, 360.0);
    if (d < 0) d += 360.0;
    if (d >= 360.0) d -= 360.0;
    return d;
}

void stance_controller_mirror(const stance_model *m, const stance_controller *c,
                              stance_controller *out)
{
    int i;
    stance_controller src = *c;        /* out may be c */
    *out = src;
    for (i = 0; i < src.nmtu; i++) {
        int j = stance_mtu_mirror(m, i);
        if (j < 0) j = i;
        out->uff[i] = src.uff[j];
        out->group[i] = src.group[j];
    }
}

/* ------------------------------------------------------------ u_ff stage */

void stance_amean_init(stance_amean *a, double t1, double t2)
{
    memset(a, 0, sizeof *a);
    a->t1 = t1;
    a->t2 = t2;
    a->t_last = -INFINITY;
}

int stance_amean_record(void *ctx, const struct stance_run *r)
{
    stance_amean *a = ctx;
    const int nq = r->s->m->nq, na = r->s->m->nmtu;
    const double *act = r->y + 2 * nq, t = r->t;
    int i;
    if (a->started && t > a->t_prev) {
        double lo = a->t_prev > a->t1 ? a->t_prev : a->t1;
        double hi = t < a->t2 ? t : a->t2;
        if (hi > lo) {
            double span = t - a->t_prev, flo = (lo - a->t_prev) / span, fhi = (hi - a->t_prev) / span;
            for (i = 0; i < na; i++) {
                double d = act[i] - a->a_prev[i];
                a->integral[i] += 0.5 * ((a->a_prev[i] + flo * d) + (a->a_prev[i] + fhi * d)) * (hi - lo);
            }
        }
    }
    if (!a->started || t > a->t_prev) {
        memcpy(a->a_prev, act, (size_t)na * sizeof *act);
        a->t_prev = t;
        a->started = 1;
    }
    if (t > a->t_last) a->t_last = t;
    return 0;
}

int stance_amean_result(const stance_amean *a, int nmtu, double *mean)
{
    int i;
    if (!a->started || !(a->t2 > a->t1) || a->t_last < a->t2 - 1e-9) return -1;
    for (i = 0; i < nmtu; i++) mean[i] = a->integral[i] / (a->t2 - a->t1);
    return 0;
}

double stance_uff_by_type(const stance_model *m, const double *v, double *uff)
{
    double sum = 0.0, tmp[STANCE_MAX_MTU];
    int i;
    for (i = 0; i < m->nmtu; i++) {
        int j = stance_mtu_mirror(m, i);
        tmp[i] = j >= 0 ? 0.5 * (v[i] + v[j]) : v[i];
    }
    for (i = 0; i < m->nmtu; i++) {
        int j = stance_mtu_mirror(m, i);
        uff[i] = tmp[i];
        if (j < 0 || i < j) sum += tmp[i] * tmp[i];
    }
    return sum;
}

int stance_select_equal_intervals(const double *v, int n, int count, int *sel)
{
    double lo = INFINITY, hi = -INFINITY;
    int k, i, nsel = 0;
    unsigned char *used;
    if (n <= 0 || count <= 0) return 0;
    if (n <= count) {
        /* everything, by value (insertion sort, ties by index) */
        for (i = 0; i < n; i++) {
            int j = nsel++;
            while (j > 0 && v[sel[j - 1]] > v[i]) { sel[j] = sel[j - 1]; j--; }
            sel[j] = i;
        }
        return nsel;
    }
    used = calloc((size_t)n, 1);
    if (!used) return 0;
    for (i = 0; i < n; i++) {
        if (v[i] < lo) lo = v[i];
        if (v[i] > hi) hi = v[i];
    }
    for (k = 0; k < count; k++) {
        double target = count == 1 ? lo : lo + (hi - lo) * (double)k / (double)(count - 1);
        int best = -1;
        for (i = 0; i < n; i++)
            if (!used[i] && (best < 0 || fabs(v[i] - target) < fabs(v[best] - target))) best = i;
        used[best] = 1;
        sel[nsel++] = best;
    }
    free(used);
    return nsel;
}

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

static void put_u32(bytes *o, uint32_t v)
{
    unsigned char b[4];
    int i;
    for (i = 0; i < 4; i++) b[i] = (unsigned char)(v >> (8 * i));
    put_raw(o, b, 4);
}

static void put_u64(bytes *o, uint64_t v)
{
    unsigned char b[8];
    int i;
    for (i = 0; i < 8; i++) b[i] = (unsigned char)(v >> (8 * i));
    put_raw(o, b, 8);
}

static void put_f64(bytes *o, double x)
{
    uint64_t v;
    memcpy(&v, &x, sizeof v);
    put_u64(o, v);
}

/* reading: a cursor that turns an overrun into a flag */
typedef struct {
    const unsigned char *b;
    size_t len, pos;
    int bad;
} cursor;

static uint64_t get_n(cursor *c, int n)
{
    uint64_t v = 0;
    int i;
    if (c->bad || c->len - c->pos < (size_t)n) { c->bad = 1; return 0; }
    for (i = 0; i < n; i++) v |= (uint64_t)c->b[c->pos + (size_t)i] << (8 * i);
    c->pos += (size_t)n;
    return v;
}

static uint32_t get_u32(cursor *c) { return (uint32_t)get_n(c, 4); }
static uint64_t get_u64(cursor *c) { return get_n(c, 8); }

static double get_f64(cursor *c)
{
    uint64_t v = get_n(c, 8);
    double x;
    memcpy(&x, &v, sizeof x);
    return x;
}

static uint32_t crc32_ieee(const unsigned char *p, size_t n)
{
    uint32_t c = 0xFFFFFFFFu;
    size_t i;
    int k;
    for (i = 0; i < n; i++) {
        c ^= p[i];
        for (k = 0; k < 8; k++) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return c ^ 0xFFFFFFFFu;
}

/* ------------------------------------------------------------ settings hash */

typedef struct { uint64_t h; } fnv;

static void fnv_raw(fnv *f, const void *p, size_t n)
{
    const unsigned char *b = p;
    size_t i;
    for (i = 0; i < n; i++) {
        f->h ^= b[i];
        f->h *= 1099511628211ull;
    }
}

static void fnv_u64(fnv *f, uint64_t v)
{
    unsigned char b[8];
    int i;
    for (i = 0; i < 8; i++) b[i] = (unsigned char)(v >> (8 * i));
    fnv_raw(f, b, 8);
}

static void fnv_f64(fnv *f, double x)
{
    uint64_t v;
    if (x == 0) x = 0.0;               /* -0 and +0 hash alike */
    memcpy(&v, &x, sizeof v);
    fnv_u64(f, v);
}

static void fnv_str(fnv *f, const char *s)
{
    fnv_u64(f, strlen(s));
    fnv_raw(f, s, strlen(s));
}

/* the problem a sim poses: model, controller base, posture, perturbation, integrator */
static void hash_sim(fnv *fp, const stance_sim *s)
{
    const stance_model *m = s->m;
    fnv f = *fp;
    int i;
    fnv_str(&f, m->name);
    fnv_u64(&f, (uint64_t)m->nq);
    fnv_u64(&f, (uint64_t)m->nmtu);
    for (i = 0; i < m->nmtu; i++) {
        fnv_str(&f, m->mtu_name[i]);
        fnv_u64(&f, (uint64_t)s->ctl.group[i]);
        fnv_f64(&f, s->ctl.uff[i]);
        fnv_f64(&f, s->ctl.vmax[i]);
    }
    fnv_f64(&f, s->ctl.tau_fb);
    fnv_f64(&f, s->ctl.tau_trans);
    if (m->nlimit > 0) {   /* only then: checkpoints made before limits existed stay valid */
        fnv_str(&f, "coordinate limits");
        fnv_u64(&f, (uint64_t)m->nlimit);
        for (i = 0; i < m->nlimit; i++) {
            fnv_u64(&f, (uint64_t)m->lim_coord[i]);
            fnv_f64(&f, m->lim_lower[i]);
            fnv_f64(&f, m->lim_upper[i]);
            fnv_f64(&f, m->lim_k_lower[i]);
            fnv_f64(&f, m->lim_k_upper[i]);
            fnv_f64(&f, m->lim_damping[i]);
            fnv_f64(&f, m->lim_transition[i]);
        }
    }
    for (i = 0; i < m->nq; i++) fnv_f64(&f, s->q0[i]);
    fnv_f64(&f, s->floor_y);
    fnv_f64(&f, s->duration);
    fnv_u64(&f, (uint64_t)s->pert.enabled);
    if (s->pert.enabled) {
        fnv_f64(&f, s->pert.direction_deg);
        fnv_f64(&f, s->pert.onset);
        fnv_f64(&f, s->pert.amplitude);
        fnv_f64(&f, s->pert.duration);
    }
    fnv_u64(&f, (uint64_t)s->method);
    fnv_f64(&f, s->rtol);
    fnv_f64(&f, s->atol);
    fnv_f64(&f, s->h);
    fnv_f64(&f, s->hmax);
    fnv_f64(&f, s->output_dt);
    *fp = f;
}

uint64_t stance_opt_settings_hash(const stance_opt_config *c)
{
    const stance_sim *s = c->sim;
    fnv f;
    int i;
    f.h = 14695981039346656037ull;
    fnv_str(&f, "stance optimize settings v1");
    fnv_u64(&f, STANCE_OPT_DIM);
    for (i = 0; i < STANCE_OPT_DIM; i++) fnv_f64(&f, c->x0[i]);
    if (c->log_space) fnv_str(&f, "log space");
    fnv_u64(&f, (uint64_t)c->lambda);
    fnv_f64(&f, c->sigma0);
    fnv_u64(&f, c->seed);
    hash_sim(&f, s);
    if (c->nvariant > 0) {
        fnv_str(&f, "robustness variants");
        fnv_u64(&f, (uint64_t)c->nvariant);
        for (i = 0; i < c->nvariant; i++) hash_sim(&f, c->variant[i]);
    }
    if (c->stab_mode) {
        fnv_str(&f, "stability");
        fnv_u64(&f, (uint64_t)c->stab_mode);
        fnv_f64(&f, c->stab_weight);
        fnv_f64(&f, c->stab_target);
        fnv_f64(&f, c->stab_opts.eps);
        fnv_f64(&f, c->stab_opts.segment);
        fnv_f64(&f, c->stab_opts.duration);
        fnv_f64(&f, c->stab_opts.transient);
        hash_sim(&f, c->stab_sim);
        if (c->stab_margin_sim) {
            fnv_str(&f, "delay margin");
            fnv_f64(&f, c->stab_margin_sim->tau);
            hash_sim(&f, c->stab_margin_sim);
        }
    }
    return f.h;
}

/* ------------------------------------------------------------ optimizer */

void stance_opt_config_default(stance_opt_config *c)
{
    memset(c, 0, sizeof *c);
    c->lambda = 18;
    c->sigma0 = 0.005;
    c->seed = 1;
    c->max_iter = 1500;
    c->stop_window = 100;
    c->stop_rel = 0.001;
    c->jobs = 1;
}

/* the gains of a search point: the point itself, or x0 exp(z) in log space */
static void search_gains(const stance_opt_config *c, const double *z, double *g)
{
    int i;
    for (i = 0; i < STANCE_OPT_DIM; i++) g[i] = c->log_space ? c->x0[i] * exp(z[i]) : z[i];
}

void stance_opt_controller(const stance_controller *base, const double *x,
                           stance_controller *out)
{
    *out = *base;
    memcpy(out->kp, x, STANCE_NGROUP * sizeof *x);
    memcpy(out->kd, x + STANCE_NGROUP, STANCE_NGROUP * sizeof *x);
}

/* one generation's summary (a history row) */
typedef struct {
    uint32_t gen;
    uint64_t evals;
    double   best_j;
    uint32_t best_stood;
    double   median_j;
    double   sigma;
    uint32_t nstood;
    double   best_ever_j;
    uint32_t best_ever_stood;
} opt_gen;

/* the optimizer's state beyond CMA-ES */
typedef struct {
    long     ngen;                        /* completed generations                    */
    long     evals;
    opt_gen *hist;                        /* ngen rows                                */
    long     cap;
    double   best_x[STANCE_OPT_DIM];
    double   best_j, best_j_fail, best_j_pos, best_t_fall;
    uint32_t best_stood, best_gen;        /* best_gen 0: none yet                     */
} opt_state;

static int hist_push(opt_state *st, const opt_gen *g)
{
    if (st->ngen >= st->cap) {
        long cap = st->cap ? 2 * st->cap : 256;
        opt_gen *nh = realloc(st->hist, (size_t)cap * sizeof *nh);
        if (!nh) return -1;
        st->hist = nh;
        st->cap = cap;
    }
    st->hist[st->ngen++] = *g;
    return 0;
}

/* paths inside the output folder */
typedef struct {
    char ckpt[4200], hist[4200], best[4200], groups[4200], record[4200], start[4200];
} opt_paths;

static int make_paths(const char *dir, opt_paths *p, char *err, size_t errlen)
{
    if (strlen(dir) > 4000) { stance_err_set(err, errlen, "%s: path too long", dir); return -1; }
    snprintf(p->ckpt, sizeof p->ckpt, "%s/checkpoint.bin", dir);
    snprintf(p->hist, sizeof p->hist, "%s/history.tsv", dir);
    snprintf(p->best, sizeof p->best, "%s/best.txt", dir);
    snprintf(p->groups, sizeof p->groups, "%s/groups.txt", dir);
    snprintf(p->record, sizeof p->record, "%s/record.txt", dir);
    snprintf(p->start, sizeof p->start, "%s/start.txt", dir);
    return 0;
}

static int ckpt_write(const char *path, const opt_state *st, uint64_t hash, int lambda,
                      const stance_cmaes *es, char *err, size_t errlen)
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
        const opt_gen *h = &st->hist[g];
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
    if (!o.oom) put_u32(&o, crc32_ieee(o.b, o.len));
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

/* the whole file into memory; -1 with a message */
static int read_all(const char *path, unsigned char **buf, size_t *len, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    unsigned char *b = NULL;
    size_t n = 0, cap = 0;
    if (!f) { stance_err_set(err, errlen, "%s: cannot read: %s", path, strerror(errno)); return -1; }
    for (;;) {
        size_t got;
        if (n == cap) {
            unsigned char *nb;
            cap = cap ? 2 * cap : 65536;
            if (cap > ((size_t)1 << 30)) {
                stance_err_set(err, errlen, "%s: larger than 1 GiB, not a checkpoint", path);
                goto fail;
            }
            nb = realloc(b, cap);
            if (!nb) { stance_err_set(err, errlen, "%s: out of memory", path); goto fail; }
            b = nb;
        }
        got = fread(b + n, 1, cap - n, f);
        n += got;
        if (got == 0) break;
    }
    if (ferror(f)) { stance_err_set(err, errlen, "%s: read error", path); goto fail; }
    fclose(f);
    *buf = b;
    *len = n;
    return 0;
fail:
    fclose(f);
    free(b);
    return -1;
}

/* load a checkpoint into st and es; -1 with a message naming the file */
static int ckpt_read(const char *path, opt_state *st, uint64_t hash, int lambda,
                     stance_cmaes *es, char *err, size_t errlen)
{
    unsigned char *b = NULL;
    size_t len = 0, blen;
    cursor c;
    uint32_t ver, dim, lam, ngen, crc;
    uint64_t h;
    long g;
    int i;
    char e[STANCE_ERR_MAX];
    if (read_all(path, &b, &len, err, errlen)) return -1;
    if (len < 44 || memcmp(b, "stOPTCK", 8) != 0) {
        stance_err_set(err, errlen, "%s: not a stance optimize checkpoint (bad magic or too short)", path);
        goto fail;
    }
    memset(&c, 0, sizeof c);
    c.b = b;
    c.len = len - 4;
    c.pos = 8;
    crc = (uint32_t)b[len - 4] | (uint32_t)b[len - 3] << 8 | (uint32_t)b[len - 2] << 16
          | (uint32_t)b[len - 1] << 24;
    if (crc != crc32_ieee(b, len - 4)) {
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
        opt_gen r;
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
        if (hist_push(st, &r)) { stance_err_set(err, errlen, "%s: out of memory", path); goto fail; }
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

static int write_history(const char *path, const opt_state *st, char *err, size_t errlen)
{
    char tmp[4200];
    FILE *f = stance_atomic_open(path, tmp, sizeof tmp, err, errlen);
    long g;
    if (!f) return -1;
    fprintf(f, "generation\tevaluations\tbest_j\tbest_stood\tmedian_j\tsigma\tstood\tbest_ever_j\tbest_ever_stood\n");
    for (g = 0; g < st->ngen; g++) {
        const opt_gen *h = &st->hist[g];
        fprintf(f, "%u\t%llu\t%.17g\t%u\t%.17g\t%.17g\t%u\t%.17g\t%u\n", (unsigned)h->gen,
                (unsigned long long)h->evals, h->best_j, (unsigned)h->best_stood, h->median_j,
                h->sigma, (unsigned)h->nstood, h->best_ever_j, (unsigned)h->best_ever_stood);
    }
    return stance_atomic_commit(f, tmp, path, err, errlen);
}

static int write_best(const char *path, const stance_opt_config *c, const opt_state *st,
                      char *err, size_t errlen)
{
    stance_controller *ctl = malloc(sizeof *ctl);
    char line[3][400];
    const char *cm[3];
    int rc;
    if (!ctl) { stance_err_set(err, errlen, "out of memory"); return -1; }
    {
        double g[STANCE_OPT_DIM];
        search_gains(c, st->best_x, g);
        stance_opt_controller(&c->sim->ctl, g, ctl);
    }
    snprintf(line[0], sizeof line[0], "source: stance optimize, best candidate of %ld "
             "generations (%ld evaluations), found in generation %u",
             st->ngen, st->evals, (unsigned)st->best_gen);
    snprintf(line[1], sizeof line[1], "J %.17g (J_fail %.17g, J_pos %.17g rad s), stood %u, "
             "T_fall %.17g s", st->best_j, st->best_j_fail, st->best_j_pos,
             (unsigned)st->best_stood, st->best_t_fall);
    snprintf(line[2], sizeof line[2], "settings: %s", c->settings ? c->settings : "-");
    cm[0] = line[0];
    cm[1] = line[1];
    cm[2] = line[2];
    rc = stance_controller_write(path, c->sim->m, ctl, "groups.txt", cm, 3, err, errlen);
    free(ctl);
    return rc;
}

/* start.txt: the controller the run starts from, its gains as they were read from the
 * template: the template file may change later (another run's best.txt), and a resume
 * needs the same start (it is hashed) */
static int write_start(const char *path, const stance_opt_config *c, char *err, size_t errlen)
{
    stance_controller *ctl = malloc(sizeof *ctl);
    const char *cm[2];
    char line[400];
    int rc;
    if (!ctl) { stance_err_set(err, errlen, "out of memory"); return -1; }
    stance_opt_controller(&c->sim->ctl, c->x0, ctl);
    cm[0] = "source: stance optimize, the start gains of this run as read from its "
            "--controller-template (resume with --controller-template DIR/start.txt if that "
            "file has changed since)";
    snprintf(line, sizeof line, "settings: %s", c->settings ? c->settings : "-");
    cm[1] = line;
    rc = stance_controller_write(path, c->sim->m, ctl, "groups.txt", cm, 2, err, errlen);
    free(ctl);
    return rc;
}

/* totals over the invocations before this one, read back from record.txt on resume */
typedef struct { double wall, core; } opt_totals;

/* record.txt of an earlier invocation: its totals (older records without totals: their
 * wall_time_s, the only invocation they knew of); none or unreadable: zeros */
static opt_totals read_prior_totals(const char *path)
{
    opt_totals t = { 0, 0 };
    double wall = 0, jobs = 1, v;
    int have_total = 0, have_core = 0;
    char line[4400], key[64];
    FILE *f = fopen(path, "r");
    if (!f) return t;
    while (fgets(line, sizeof line, f)) {
        if (sscanf(line, "%63s %lf", key, &v) != 2 || !isfinite(v) || v < 0) continue;
        if (!strcmp(key, "wall_time_total_s")) { t.wall = v; have_total = 1; }
        else if (!strcmp(key, "core_time_total_s")) { t.core = v; have_core = 1; }
        else if (!strcmp(key, "wall_time_s")) wall = v;
        else if (!strcmp(key, "jobs")) jobs = v;
    }
    fclose(f);
    if (!have_total) t.wall = wall;
    if (!have_core) t.core = wall * jobs;
    return t;
}

static int write_record(const char *path, const stance_opt_config *c, const opt_state *st,
                        uint64_t hash, long resumed_from, const char *reason, double wall,
                        opt_totals prior, char *err, size_t errlen)
{
    char tmp[4200];
    struct utsname u;
    FILE *f = stance_atomic_open(path, tmp, sizeof tmp, err, errlen);
    if (!f) return -1;
    fprintf(f, "# stance optimize: where the run stands (rewritten after every generation)\n");
    fprintf(f, "generations %ld\n", st->ngen);
    fprintf(f, "max_iter %ld\n", c->max_iter);
    fprintf(f, "evaluations %ld\n", st->evals);
    fprintf(f, "best_j %.17g\n", st->best_j);
    fprintf(f, "best_stood %u\n", (unsigned)st->best_stood);
    fprintf(f, "best_t_fall %.17g\n", st->best_t_fall);
    fprintf(f, "best_generation %u\n", (unsigned)st->best_gen);
    fprintf(f, "stop_reason %s\n", reason);
    fprintf(f, "wall_time_s %.3f\n", wall);
    /* compute spent on this optimisation over all its invocations (resumes): wall clock
     * and wall x threads; the time of abandoned generations is not counted */
    fprintf(f, "wall_time_total_s %.3f\n", prior.wall + wall);
    fprintf(f, "core_time_total_s %.3f\n", prior.core + wall * c->jobs);
    fprintf(f, "resumed_from %ld\n", resumed_from);
    fprintf(f, "jobs %d\n", c->jobs);
    if (uname(&u) == 0)
        fprintf(f, "machine %s %s %s %s\n", u.sysname, u.nodename, u.release, u.machine);
    else
        fprintf(f, "machine unknown\n");
    fprintf(f, "settings_hash %016llx\n", (unsigned long long)hash);
    fprintf(f, "settings %s\n", c->settings ? c->settings : "-");
    return stance_atomic_commit(f, tmp, path, err, errlen);
}

/* ranking order: NaN after everything, ties by index */
static int less_j(double a, double b)
{
    if (isnan(a)) return 0;
    if (isnan(b)) return 1;
    return a < b;
}

static double median_of(const double *f, int n, double *tmp)
{
    int i, j;
    for (i = 0; i < n; i++) {
        double v = f[i];
        for (j = i; j > 0 && less_j(v, tmp[j - 1]); j--) tmp[j] = tmp[j - 1];
        tmp[j] = v;
    }
    return n % 2 ? tmp[n / 2] : 0.5 * (tmp[n / 2 - 1] + tmp[n / 2]);
}

/* the stop reason before the next generation, "" to go on */
static void stop_check(const stance_opt_config *c, const opt_state *st, const stance_cmaes *es,
                       char *reason, size_t len)
{
    int mask;
    reason[0] = '\0';
    if (st->ngen >= c->max_iter) {
        snprintf(reason, len, "max-iter (%ld generations)", c->max_iter);
        return;
    }
    if (c->stop_window > 0 && st->ngen > c->stop_window) {
        const opt_gen *now = &st->hist[st->ngen - 1], *then = &st->hist[st->ngen - 1 - c->stop_window];
        if (now->best_ever_stood && then->best_ever_j - now->best_ever_j <= c->stop_rel * fabs(then->best_ever_j)) {
            snprintf(reason, len, "converged (the best candidate stands; best J improved by "
                     "less than %g relative over the last %d generations)",
                     c->stop_rel, c->stop_window);
            return;
        }
    }
    if (c->stop_stood > 0 && st->ngen >= c->stop_stood) {
        long g, n = 0;
        /* half the population, not just the best candidate: the search distribution
         * itself must sit in the standing region, so that the next rung starts from a
         * robust point rather than from one lucky candidate */
        for (g = st->ngen - 1; g >= 0 && 2 * (long)st->hist[g].nstood >= c->lambda; g--) n++;
        if (n >= c->stop_stood) {
            snprintf(reason, len, "stood (at least half the candidates stood in each of the "
                     "last %d generations)", c->stop_stood);
            return;
        }
    }
    mask = st->ngen > 0 ? stance_cmaes_stop(es) & ~(STANCE_CMAES_STOP_MAXITER | STANCE_CMAES_STOP_MAXEVALS) : 0;
    if (mask) {
        char names[200];
        snprintf(reason, len, "cmaes: %s", stance_cmaes_stop_text(mask, names, sizeof names));
    }
}

static void fmt_time(double s, char *buf, size_t len)
{
    if (!(s >= 0) || s > 1e9) snprintf(buf, len, "?");
    else if (s < 120) snprintf(buf, len, "%.1f s", s);
    else if (s < 7200) snprintf(buf, len, "%.1f min", s / 60);
    else snprintf(buf, len, "%.1f h", s / 3600);
}

/* --stability / --stability-only: the growth rate's sims fit the problem */
static int check_stability_config(const stance_opt_config *c, char *err, size_t errlen)
{
    const stance_sim *v = c->stab_sim;
    if (c->stab_mode < 0 || c->stab_mode > 2 || !v || v->m != c->sim->m || v->ny != c->sim->ny
        || v->tau != c->sim->tau || v->pert.enabled) {
        stance_err_set(err, errlen, "stability: mode 1 or 2 and an unperturbed sim of the same "
                "model, state and delay");
        return -1;
    }
    v = c->stab_margin_sim;
    if (v && (v->m != c->sim->m || v->ny != c->sim->ny || v->pert.enabled)) {
        stance_err_set(err, errlen, "stability delay margin: an unperturbed sim of the same model "
                "and state");
        return -1;
    }
    if (c->stab_mode == 2 && c->nvariant) {
        stance_err_set(err, errlen, "stability alone (mode 2) takes no robustness variants");
        return -1;
    }
    if (!(c->stab_weight >= 0) || !isfinite(c->stab_target)) {
        stance_err_set(err, errlen, "stability: weight >= 0 and a finite target");
        return -1;
    }
    return 0;
}

/* the config's settings and problem make sense; 0, or -1 with err set */
static int check_config(const stance_opt_config *c, char *err, size_t errlen)
{
    int i;
    if (!c->sim || !c->out_dir || !c->out_dir[0]) { stance_err_set(err, errlen, "no problem or no output folder"); return -1; }
    if (c->lambda < 2) { stance_err_set(err, errlen, "lambda must be >= 2, got %d", c->lambda); return -1; }
    if (!(c->sigma0 > 0) || !isfinite(c->sigma0)) { stance_err_set(err, errlen, "sigma must be > 0"); return -1; }
    if (c->max_iter < 0 || c->stop_window < 0 || !(c->stop_rel >= 0) || c->stop_stood < 0) {
        stance_err_set(err, errlen, "max-iter, stop-window, stop-rel and stop-stood must be >= 0");
        return -1;
    }
    if (c->jobs < 1) { stance_err_set(err, errlen, "jobs must be >= 1"); return -1; }
    for (i = 0; i < STANCE_OPT_DIM; i++)
        if (!(c->x0[i] >= 0) || !isfinite(c->x0[i]) || (c->log_space && !(c->x0[i] > 0))) {
            stance_err_set(err, errlen, "start gain %d is %g: gains must be finite and >= 0 (> 0 in "
                    "log space)", i, c->x0[i]);
            return -1;
        }
    if (c->nvariant < 0 || c->nvariant > STANCE_OPT_MAXVAR) {
        stance_err_set(err, errlen, "%d robustness variants: at most %d", c->nvariant, STANCE_OPT_MAXVAR);
        return -1;
    }
    for (i = 0; i < c->nvariant; i++) {
        const stance_sim *v = c->variant[i];
        if (!v || v->m != c->sim->m || v->ny != c->sim->ny || v->tau != c->sim->tau) {
            stance_err_set(err, errlen, "robustness variant %d: not a sim of the same model, state and "
                    "delay", i + 1);
            return -1;
        }
    }
    return c->stab_mode ? check_stability_config(c, err, errlen) : 0;
}

/* CMA-ES with bounds 0 <= gain (none in log space, where it starts at z = 0); the
 * iteration limit is kept outside it so that a different --max-iter can resume the same
 * state. NULL with err set */
static stance_cmaes *create_cmaes(const stance_opt_config *c, char *err, size_t errlen)
{
    stance_cmaes_opts o;
    stance_cmaes *es;
    double lower[STANCE_OPT_DIM], z0[STANCE_OPT_DIM];
    char e[STANCE_ERR_MAX];
    int i;
    stance_cmaes_opts_default(&o);
    for (i = 0; i < STANCE_OPT_DIM; i++) lower[i] = 0.0;
    o.lambda = c->lambda;
    o.sigma0 = c->sigma0;
    o.seed = c->seed;
    o.lower = c->log_space ? NULL : lower;
    o.max_iter = 1000000000L;
    for (i = 0; i < STANCE_OPT_DIM; i++) z0[i] = c->log_space ? 0.0 : c->x0[i];
    es = stance_cmaes_create(STANCE_OPT_DIM, z0, &o, e, sizeof e);
    if (!es) stance_err_set(err, errlen, "CMA-ES: %s", e);
    return es;
}

/* one optimization in progress: the state, the files, and the generation's buffers */
typedef struct {
    opt_paths path;
    opt_state st;
    uint64_t hash;
    stance_cmaes *es;
    stance_batch *batch;
    int lambda, nrun, stab_slot;   /* runs per candidate; where the growth rates go */
    double *X, *F, *tmp;           /* lambda candidates, their costs, scratch        */
    stance_controller *ctls;       /* lambda                                         */
    stance_job *jobs;              /* nrun x lambda, run-major                       */
    long resumed_from, gen_session;
    opt_totals prior;              /* wall and core time of the earlier invocations  */
    double t0;
} opt_run;

static void opt_run_free(opt_run *R)
{
    free(R->jobs);
    free(R->ctls);
    free(R->tmp);
    free(R->F);
    free(R->X);
    stance_batch_free(R->batch);
    stance_cmaes_free(R->es);
    free(R->st.hist);
}

/* a checkpoint in the folder: resume it (with --resume) or refuse to overwrite it.
 * Sets *fresh when this invocation starts the run. 0, or -1 with err set */
static int resume_or_start(const stance_opt_config *c, opt_run *R, int *fresh, char *err,
                           size_t errlen)
{
    struct stat sb;
    *fresh = 1;
    if (stat(R->path.ckpt, &sb) != 0) {
        if (c->resume && c->progress)
            fprintf(c->progress, "no checkpoint in %s: starting fresh\n", c->out_dir);
        return 0;
    }
    if (!c->resume) {
        stance_err_set(err, errlen, "%s exists: pass --resume to continue that run, or use "
                "another --out", R->path.ckpt);
        return -1;
    }
    if (ckpt_read(R->path.ckpt, &R->st, R->hash, R->lambda, R->es, err, errlen)) return -1;
    R->resumed_from = R->st.ngen;
    *fresh = 0;
    R->prior = read_prior_totals(R->path.record);
    if (c->progress)
        fprintf(c->progress, "resuming %s at generation %ld (%ld evaluations, best J %.6g)\n",
                R->path.ckpt, R->st.ngen, R->st.evals, R->st.best_j);
    return 0;
}

/* the pool and the generation's buffers. Runs per candidate: nominal, variants, then
 * (mode 1) the growth rate; mode 2: the growth rate in the nominal slot; either way the
 * delay-margin rate right after it. 0, or -1 with err set */
static int alloc_generation(const stance_opt_config *c, opt_run *R, char *err, size_t errlen)
{
    size_t lambda = (size_t)R->lambda;
    R->batch = stance_batch_create(c->sim, c->jobs, err, errlen);
    R->X = calloc(lambda * STANCE_OPT_DIM, sizeof *R->X);
    R->F = calloc(lambda, sizeof *R->F);
    R->tmp = calloc(lambda, sizeof *R->tmp);
    R->ctls = calloc(lambda, sizeof *R->ctls);
    R->nrun = 1 + c->nvariant + (c->stab_mode == 1) + (c->stab_mode && c->stab_margin_sim);
    R->stab_slot = c->stab_mode == 2 ? 0 : 1 + c->nvariant;
    R->jobs = calloc(lambda * (size_t)R->nrun, sizeof *R->jobs);
    if (!R->batch) return -1;
    if (!R->X || !R->F || !R->tmp || !R->ctls || !R->jobs) {
        stance_err_set(err, errlen, "out of memory");
        return -1;
    }
    return 0;
}

/* the jobs of the candidates in R->X: job k is candidate k's nominal run (mode 2: its
 * growth rate); job v lambda + k its variant v; the last (mode 1) its growth rate */
static void fill_jobs(const stance_opt_config *c, opt_run *R)
{
    int i, k;
    for (k = 0; k < R->lambda; k++) {
        double g[STANCE_OPT_DIM];
        search_gains(c, R->X + (size_t)k * STANCE_OPT_DIM, g);
        stance_opt_controller(&c->sim->ctl, g, &R->ctls[k]);
        for (i = 0; i < R->nrun; i++) {
            stance_job *jb = &R->jobs[(size_t)i * (size_t)R->lambda + (size_t)k];
            memset(jb, 0, sizeof *jb);
            jb->ctl = &R->ctls[k];
            jb->sim = i == 0 || i > c->nvariant ? NULL : c->variant[i - 1];
            if (c->stab_mode && (i == R->stab_slot || i == R->stab_slot + 1)) {
                jb->sim = i == R->stab_slot ? c->stab_sim : c->stab_margin_sim;
                jb->stability = &c->stab_opts;
            }
        }
    }
}

/* each candidate's result into its nominal job and its cost into R->F: the worst of the
 * nominal run and its variants; then the growth rate (the larger of the two delays'),
 * which is the cost (mode 2) or adds to it above the target (mode 1), and above the
 * target counts as a fall */
static void combine_results(const stance_opt_config *c, opt_run *R)
{
    stance_job *jobs = R->jobs;
    size_t lambda = (size_t)R->lambda;
    int i, k;
    for (k = 0; k < R->lambda; k++)
        for (i = 1; i <= c->nvariant; i++) {
            const stance_result *v = &jobs[(size_t)i * lambda + (size_t)k].res;
            int stood = jobs[k].res.stood && v->stood;
            if (less_j(jobs[k].res.j, v->j)) jobs[k].res = *v;
            jobs[k].res.stood = stood;
        }
    for (k = 0; k < R->lambda && c->stab_mode; k++) {
        double rate = jobs[(size_t)R->stab_slot * lambda + (size_t)k].res.j;
        if (c->stab_margin_sim) {
            double rm = jobs[(size_t)(R->stab_slot + 1) * lambda + (size_t)k].res.j;
            if (less_j(rate, rm)) rate = rm;
        }
        if (c->stab_mode == 2) jobs[k].res.j = rate;
        else if (rate > c->stab_target)
            jobs[k].res.j += c->stab_weight * (rate - c->stab_target);
        if (!(rate <= c->stab_target)) jobs[k].res.stood = 0;
    }
    for (k = 0; k < R->lambda; k++) R->F[k] = jobs[k].res.j;
}

/* the generation's history row, and the best-ever candidate (first strict improvement).
 * 0, or -1 out of memory */
static int record_generation(opt_run *R)
{
    opt_state *st = &R->st;
    opt_gen g;
    int k, best = 0;
    memset(&g, 0, sizeof g);
    for (k = 1; k < R->lambda; k++)
        if (less_j(R->F[k], R->F[best])) best = k;
    for (k = 0; k < R->lambda; k++) g.nstood += R->jobs[k].res.stood ? 1u : 0u;
    st->evals += R->lambda * R->nrun;
    g.gen = (uint32_t)(st->ngen + 1);
    g.evals = (uint64_t)st->evals;
    g.best_j = R->F[best];
    g.best_stood = (uint32_t)R->jobs[best].res.stood;
    g.median_j = median_of(R->F, R->lambda, R->tmp);
    g.sigma = stance_cmaes_sigma(R->es);
    if (st->best_gen == 0 || less_j(R->F[best], st->best_j)) {
        const stance_result *r = &R->jobs[best].res;
        memcpy(st->best_x, R->X + (size_t)best * STANCE_OPT_DIM, sizeof st->best_x);
        st->best_j = r->j;
        st->best_j_fail = r->j_fail;
        st->best_j_pos = r->j_pos;
        st->best_t_fall = r->t_fall;
        st->best_stood = (uint32_t)r->stood;
        st->best_gen = g.gen;
    }
    g.best_ever_j = st->best_j;
    g.best_ever_stood = st->best_stood;
    return hist_push(st, &g);
}

/* the generation just recorded, one line */
static void print_progress(const stance_opt_config *c, const opt_run *R, double gen_t0)
{
    const opt_state *st = &R->st;
    const opt_gen *g = &st->hist[st->ngen - 1];
    double el = stance_clock_seconds() - R->t0, per = el / (double)R->gen_session;
    char elb[32], left[32];
    fmt_time(el, elb, sizeof elb);
    fmt_time(per * (double)(c->max_iter - st->ngen), left, sizeof left);
    fprintf(c->progress, "gen %ld/%ld  evals %ld  best J %.6g (ever %.6g)  median J %.6g  "
            "sigma %.4g  stood %u/%d  elapsed %s (%.2f s/gen)  left ~%s\n",
            st->ngen, c->max_iter, st->evals, g->best_j, st->best_j, g->median_j, g->sigma,
            (unsigned)g->nstood, R->lambda, elb, stance_clock_seconds() - gen_t0, left);
    fflush(c->progress);
}

/* one generation: ask, evaluate in parallel (by candidate index), tell, record; the
 * checkpoint first, for it is the state and the other files follow from it.
 * STANCE_OPT_STOPPED to go on, STANCE_OPT_INTERRUPTED, or STANCE_OPT_ERROR with err set */
static int run_generation(const stance_opt_config *c, opt_run *R, char *err, size_t errlen)
{
    double gen_t0 = stance_clock_seconds();
    stance_cmaes_ask(R->es, R->X);
    fill_jobs(c, R);
    if (stance_batch_run(R->batch, R->jobs, R->lambda * R->nrun, c->cancel, NULL, NULL))
        return STANCE_OPT_INTERRUPTED;
    combine_results(c, R);
    if (stance_cmaes_tell(R->es, R->F) != STANCE_CMAES_OK) {
        stance_err_set(err, errlen, "CMA-ES refused the costs");
        return STANCE_OPT_ERROR;
    }
    if (record_generation(R)) { stance_err_set(err, errlen, "out of memory"); return STANCE_OPT_ERROR; }
    R->gen_session++;
    if (ckpt_write(R->path.ckpt, &R->st, R->hash, R->lambda, R->es, err, errlen)
        || write_history(R->path.hist, &R->st, err, errlen)
        || write_best(R->path.best, c, &R->st, err, errlen)
        || write_record(R->path.record, c, &R->st, R->hash, R->resumed_from, "running",
                        stance_clock_seconds() - R->t0, R->prior, err, errlen))
        return STANCE_OPT_ERROR;
    if (c->progress) print_progress(c, R, gen_t0);
    return STANCE_OPT_STOPPED;
}

/* generations until a stop criterion or a cancel; the stop reason in reason, the
 * record written. The status */
static int run_generations(const stance_opt_config *c, opt_run *R, char *reason, size_t len,
                           char *err, size_t errlen)
{
    opt_state *st = &R->st;
    int status = STANCE_OPT_STOPPED;
    for (;;) {
        stop_check(c, st, R->es, reason, len);
        if (reason[0]) break;
        if (c->cancel && *c->cancel) { status = STANCE_OPT_INTERRUPTED; break; }
        status = run_generation(c, R, err, errlen);
        if (status == STANCE_OPT_ERROR) return status;
        if (status == STANCE_OPT_INTERRUPTED) break;
    }
    if (status == STANCE_OPT_INTERRUPTED)
        snprintf(reason, len, "interrupted (generation %ld abandoned; the "
                 "checkpoint holds %ld generations: rerun with --resume)", st->ngen + 1, st->ngen);
    if (st->ngen > 0 || status == STANCE_OPT_STOPPED) {
        if (st->ngen == 0 && write_history(R->path.hist, st, err, errlen)) return STANCE_OPT_ERROR;
        if (write_record(R->path.record, c, st, R->hash, R->resumed_from, reason,
                         stance_clock_seconds() - R->t0, R->prior, err, errlen))
            return STANCE_OPT_ERROR;
    }
    return status;
}

static void fill_summary(const opt_run *R, const char *reason, stance_opt_summary *sum)
{
    const opt_state *st = &R->st;
    sum->generations = st->ngen;
    sum->evaluations = st->evals;
    sum->resumed_from = R->resumed_from;
    sum->best_j = st->best_j;
    sum->best_stood = (int)st->best_stood;
    sum->best_t_fall = st->best_t_fall;
    memcpy(sum->best_x, st->best_x, sizeof sum->best_x);
    snprintf(sum->stop_reason, sizeof sum->stop_reason, "%s", reason);
    sum->wall_s = stance_clock_seconds() - R->t0;
    sum->settings_hash = R->hash;
}

int stance_optimize(const stance_opt_config *c, stance_opt_summary *sum,
                    char *err, size_t errlen)
{
    opt_run R;
    char reason[200] = "";
    int fresh, status = STANCE_OPT_ERROR;

    memset(&R, 0, sizeof R);
    R.t0 = stance_clock_seconds();
    R.st.best_j = INFINITY;
    R.lambda = c->lambda;
    if (sum) memset(sum, 0, sizeof *sum);
    if (check_config(c, err, errlen)) return STANCE_OPT_ERROR;
    R.hash = stance_opt_settings_hash(c);
    if (make_paths(c->out_dir, &R.path, err, errlen) || stance_mkdirs(c->out_dir, err, errlen))
        return STANCE_OPT_ERROR;
    R.es = create_cmaes(c, err, errlen);
    if (R.es && !resume_or_start(c, &R, &fresh, err, errlen)
        && !alloc_generation(c, &R, err, errlen)
        && !stance_groups_write(R.path.groups, c->sim->m, c->sim->ctl.group, err, errlen)
        && !(fresh && write_start(R.path.start, c, err, errlen))
        && !(R.st.ngen > 0 && (write_history(R.path.hist, &R.st, err, errlen)
                               || write_best(R.path.best, c, &R.st, err, errlen))))
        status = run_generations(c, &R, reason, sizeof reason, err, errlen);
    if (sum) fill_summary(&R, reason, sum);
    opt_run_free(&R);
    return status;
}
