/* stance uff-candidates — the first stage of "Parameter adjustment" (Kaminishi et al.
 * 2019): zero-delay, zero-u_ff runs with the Eq 8 gains on a (P, D) grid; every run
 * that stands gives a u_ff candidate, the mean activations over [t1, t2] (Eq 7).
 *
 * Signals: SIGINT/SIGTERM raise the flag of src/cli/options.h, which the workers poll. */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stance/base/file.h"
#include "cli/cmd.h"
#include "cli/options.h"
#include "stance/search/batch.h"
#include "stance/search/uff_stage.h"
#include "stance/sim/world.h"

#define WHO "stance uff-candidates"

static void usage(FILE *f)
{
    const stance_cli_data *D = stance_cli_data_get();
    fprintf(f,
        "usage: stance uff-candidates [--out DIR] [--jobs N] [--pmin 1] [--pmax 3] [--step 0.1]\n"
        "                             [--duration 5] [--t1 3] [--count 7] [--gain-scale 1]\n"
        "                             [--model DIR] [--limits FILE] [--contact DIR] [--posture FILE]\n"
        "                             [--ratios FILE] [--rtol 1e-4] [--atol 1e-5] [--quiet] [--force]\n\n"
        "u_ff candidates (Eq 7): for every P and D on the grid PMIN, PMIN + STEP, ..., PMAX\n"
        "(21 x 21 = 441 runs by default, on N threads, default all processors), one unperturbed\n"
        "DURATION-second run with tau_fb = tau_trans = 0, u_ff = 0 and the Eq 8 gains\n"
        "kp = ratio_p P, kd = ratio_d D, the ratios being half the gains of the controller\n"
        "file --ratios (its P = D = 2 gains; its groups are used too). Default\n"
        "%s, our own Eq 8 ratios for this model\n"
        "(params/controller/README.md); zero-delay-p2d2-paper.txt has the paper's printed\n"
        "ones.\n\n"
        "For each run that stands the whole duration, the mean activation of every muscle\n"
        "over [T1, DURATION] s (activations recorded every 5 ms, exact integral of their\n"
        "linear interpolant), averaged over the right and left muscle of each type, is a\n"
        "candidate u_ff. ||u_ff||^2 is the sum of squares over the 35 muscle TYPES (each\n"
        "r/l pair counted once, as the paper adjusts 35 values; the 70-muscle sum would be\n"
        "exactly twice it).\n\n"
        "--gain-scale S multiplies both P and D by S (a deviation knob for a model that does\n"
        "not stand with the literal Eq 8 gains; default 1 = the paper).\n\n"
        "Writes into DIR (default out/uff-candidates; one that holds candidates.tsv is\n"
        "refused unless --force):\n"
        "  uff_pP_dD.txt   each candidate, a params/uff file (accepted by optimize --uff)\n"
        "  candidates.tsv  every run: P, D, stood, t_fall, J, ||u_ff||^2 (- if it fell), file\n"
        "  selected.tsv    COUNT candidates at equal intervals of ||u_ff||^2 between the\n"
        "                  smallest and largest that stood (the nearest unused candidate to\n"
        "                  each of COUNT equally spaced targets; all of them if fewer)\n"
        "If no run stands, says so, writes the tables with an empty selection and exits 0.\n\n"
        "Examples:\n"
        "  stance uff-candidates --out candidates --jobs 2\n\n"
        "exit status: 0 success, 1 bad input or write error, 2 usage error, 128+N\n"
        "interrupted by signal N\n", D->zero_delay);
}

/* progress every 5 % (called under the pool's lock) */
typedef struct {
    FILE *f;
    int last;
} progress_ctx;

static void on_progress(void *ctx, int ndone, int njob)
{
    progress_ctx *p = ctx;
    int pct = (int)(100.0 * ndone / njob);
    if (!p->f || (pct / 5 == p->last / 5 && ndone != njob)) return;
    p->last = pct;
    fprintf(p->f, WHO ": %d/%d runs done\n", ndone, njob);
    fflush(p->f);
}

/* the command line */
typedef struct {
    const char *out, *ratios;
    stance_cli_world world;       /* --model, --limits, --contact, --posture */
    stance_sim_settings run;      /* each run: unperturbed, --duration, --rtol, --atol */
    double jobs, pmin, pmax, step, t1, count, gain_scale;
    int quiet, force;
    int n;                        /* grid points per axis, from pmin, pmax and step */
} options;

static void options_default(options *o)
{
    memset(o, 0, sizeof *o);
    stance_cli_world_default(&o->world, 0);
    o->out = "out/uff-candidates";
    o->ratios = stance_cli_data_get()->zero_delay;
    o->pmin = 1;
    o->pmax = 3;
    stance_sim_settings_default(&o->run);
    o->run.perturbed = 0;
    o->run.output_dt = 0.005;    /* the activations' record (stance_amean) */
    o->step = 0.1;
    o->t1 = 3;
    o->count = 7;
    o->gain_scale = 1;
}

/* the option that takes a path, or NULL */
static const char **path_option(options *o, const char *a)
{
    if (!strcmp(a, "--out")) return &o->out;
    if (!strcmp(a, "--ratios")) return &o->ratios;
    return stance_cli_world_option(&o->world, a);
}

/* the command line into o, its values checked; -1 to go on, else the exit status
 * (--help: 0) */
static int parse_options(int argc, char **argv, options *o)
{
    const stance_cli_num numbers[] = {
        { "--jobs", &o->jobs }, { "--pmin", &o->pmin }, { "--pmax", &o->pmax },
        { "--step", &o->step }, { "--duration", &o->run.duration }, { "--t1", &o->t1 },
        { "--count", &o->count }, { "--gain-scale", &o->gain_scale }, { "--rtol", &o->run.rtol },
        { "--atol", &o->run.atol }
    };
    int i;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], **str, *v;
        double *num;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(stdout); return STANCE_EXIT_OK; }
        if (!strcmp(a, "--quiet")) { o->quiet = 1; continue; }
        if (!strcmp(a, "--force")) { o->force = 1; continue; }
        str = path_option(o, a);
        num = str ? NULL : stance_cli_num_find(numbers, (int)(sizeof numbers / sizeof numbers[0]), a);
        if (!str && !num) {
            fprintf(stderr, WHO ": unknown option '%s'\n", a);
            usage(stderr);
            return STANCE_EXIT_USAGE;
        }
        if (!(v = stance_cli_value(argc, argv, &i, WHO))) return STANCE_EXIT_USAGE;
        if (str) *str = v;
        else if (stance_cli_number(WHO, a, v, STANCE_CLI_INF, num)) return STANCE_EXIT_USAGE;
    }
    if (!(o->step > 0) || !(o->pmax >= o->pmin) || !(o->pmin >= 0) || !(o->run.duration > 0)
        || !(o->t1 >= 0) || !(o->t1 < o->run.duration) || o->count < 1 || o->count != (int)o->count
        || o->count > 100000 || o->jobs < 0 || o->jobs > 1024 || o->jobs != (int)o->jobs
        || !(o->gain_scale >= 0) || !(o->run.rtol > 0) || !(o->run.atol > 0)) {
        fprintf(stderr, WHO ": bad value: need step > 0, 0 <= pmin <= pmax, duration > 0, "
                "0 <= t1 < duration, integer count >= 1, integer jobs >= 0, gain-scale >= 0, "
                "rtol, atol > 0\n");
        return STANCE_EXIT_USAGE;
    }
    o->n = (int)floor((o->pmax - o->pmin) / o->step + 0.5) + 1;
    if (o->n > 1000 || fabs(o->pmin + (o->n - 1) * o->step - o->pmax) > 1e-9 * (1 + fabs(o->pmax))) {
        fprintf(stderr, WHO ": the grid %g, %g + %g, ... does not end on %g (or has more than "
                "1000 points)\n", o->pmin, o->pmin, o->step, o->pmax);
        return STANCE_EXIT_USAGE;
    }
    if (o->jobs == 0) o->jobs = stance_cpu_count();
    return -1;
}

/* the n x n runs of the grid and what they give */
typedef struct {
    stance_world *w;
    stance_sim *sim;
    int njob;
    stance_controller *ctl;       /* per run: zero delays, zero u_ff, the Eq 8 gains */
    stance_job *job;
    stance_amean *am;             /* per run: the mean activations over [t1, duration] */
    double *P, *D, *norm2;        /* per run; norm2 NAN where no candidate */
    int nstood, *stood_idx;       /* the runs that gave a candidate, in run order */
    double *stood_norm;           /* their ||u_ff||^2 */
} grid;

static void grid_free(grid *G)
{
    free(G->sim);
    free(G->stood_norm);
    free(G->stood_idx);
    free(G->norm2);
    free(G->D);
    free(G->P);
    free(G->am);
    free(G->job);
    free(G->ctl);
    stance_world_free(G->w);
}

static int grid_alloc(grid *G, int njob)
{
    G->njob = njob;
    G->ctl = calloc((size_t)njob, sizeof *G->ctl);
    G->job = calloc((size_t)njob, sizeof *G->job);
    G->am = calloc((size_t)njob, sizeof *G->am);
    G->P = calloc((size_t)njob, sizeof *G->P);
    G->D = calloc((size_t)njob, sizeof *G->D);
    G->norm2 = calloc((size_t)njob, sizeof *G->norm2);
    G->stood_idx = calloc((size_t)njob, sizeof *G->stood_idx);
    G->stood_norm = calloc((size_t)njob, sizeof *G->stood_norm);
    if (G->ctl && G->job && G->am && G->P && G->D && G->norm2 && G->stood_idx && G->stood_norm)
        return 0;
    fprintf(stderr, WHO ": out of memory\n");
    return -1;
}

/* the world, the unperturbed sim and, per grid point (P, D), the zero-delay, zero-u_ff
 * controller: the ratios are the P = D = 2 gains of the --ratios file halved.
 * 0, or -1 after saying why */
static int grid_build(const options *o, grid *G)
{
    char err[STANCE_ERR_MAX];
    stance_controller *base;
    int i, k, g;

    G->w = stance_cli_world_load(&o->world, WHO);
    if (!G->w) return -1;
    if (grid_alloc(G, o->n * o->n)) return -1;
    base = stance_cli_controller_load(o->ratios, G->w, WHO);
    if (!base) return -1;
    memset(base->uff, 0, sizeof base->uff);
    base->tau_fb = base->tau_trans = 0.0;
    G->sim = stance_world_sim(G->w, base, &o->run, err, sizeof err);
    if (!G->sim) { fprintf(stderr, WHO ": %s\n", err); free(base); return -1; }
    for (i = 0; i < o->n; i++)
        for (k = 0; k < o->n; k++) {
            int j = i * o->n + k;
            G->P[j] = o->pmin + i * o->step;
            G->D[j] = o->pmin + k * o->step;
            G->ctl[j] = *base;
            for (g = 0; g < STANCE_NGROUP; g++) {
                G->ctl[j].kp[g] = 0.5 * base->kp[g] * G->P[j] * o->gain_scale;
                G->ctl[j].kd[g] = 0.5 * base->kd[g] * G->D[j] * o->gain_scale;
            }
            stance_amean_init(&G->am[j], o->t1, o->run.duration);
            G->job[j].ctl = &G->ctl[j];
            G->job[j].record = stance_amean_record;
            G->job[j].record_ctx = &G->am[j];
        }
    free(base);
    return 0;
}

/* the runs in parallel, SIGINT / SIGTERM stopping them (a second signal acts as usual).
 * -1 to go on, else the exit status */
static int grid_run(const options *o, grid *G)
{
    char err[STANCE_ERR_MAX];
    stance_cli_signals saved;
    const volatile sig_atomic_t *stop_signal;
    stance_batch *pool;
    progress_ctx pc;
    int rc;

    if (stance_mkdirs(o->out, err, sizeof err)) {
        fprintf(stderr, WHO ": %s\n", err);
        return STANCE_EXIT_INPUT;
    }
    if (!o->force) {
        char path[4200];
        snprintf(path, sizeof path, "%s/candidates.tsv", o->out);
        if (stance_is_file(path)) {
            fprintf(stderr, WHO ": --out %s: the folder already holds candidates (candidates.tsv); "
                    "give --force to replace them\n", o->out);
            return STANCE_EXIT_INPUT;
        }
    }
    pool = stance_batch_create(G->sim, (int)o->jobs, err, sizeof err);
    if (!pool) { fprintf(stderr, WHO ": %s\n", err); return STANCE_EXIT_INPUT; }
    stop_signal = stance_cli_signals_catch(&saved);
    if (!o->quiet)
        fprintf(stderr, WHO ": %d runs (P, D in %g..%g step %g, gain scale %g), %g s each, "
                "%d thread%s\n", G->njob, o->pmin, o->pmax, o->step, o->gain_scale, o->run.duration,
                (int)o->jobs, o->jobs == 1 ? "" : "s");
    pc.f = o->quiet ? NULL : stderr;
    pc.last = 0;
    rc = stance_batch_run(pool, G->job, G->njob, stop_signal, on_progress, &pc);
    stance_cli_signals_restore(&saved);
    stance_batch_free(pool);
    if (rc) {
        fprintf(stderr, WHO ": interrupted by signal %d: nothing written\n", (int)*stop_signal);
        return 128 + (*stop_signal ? (int)*stop_signal : SIGINT);
    }
    return -1;
}

/* run j stood: its u_ff file (Eq 7, right and left averaged per muscle type) and
 * ||u_ff||^2 in G->norm2[j]. 0, or -1 after saying why */
static int write_candidate(const options *o, grid *G, int j, const double *mean,
                           const char *name)
{
    char err[STANCE_ERR_MAX], path[4200], c0[300], c1[200], c2[200];
    const char *cm[3];
    double *uff = calloc(STANCE_MAX_MTU, sizeof *uff);
    int rc;
    if (!uff) { fprintf(stderr, WHO ": out of memory\n"); return -1; }
    G->norm2[j] = stance_uff_by_type(G->w->m, mean, uff);
    snprintf(c0, sizeof c0, "source: stance uff-candidates: unperturbed %g s run, "
             "tau_fb = tau_trans = 0, u_ff = 0, Eq 8 gains with P = %.17g, D = %.17g "
             "(gain scale %.17g) on the ratios of %s", o->run.duration, G->P[j], G->D[j],
             o->gain_scale, o->ratios);
    snprintf(c1, sizeof c1, "u_ff = mean activation over [%g, %g] s (Eq 7), right "
             "and left averaged per muscle type", o->t1, o->run.duration);
    snprintf(c2, sizeof c2, "||u_ff||^2 = %.6f (sum of squares over the muscle types)",
             G->norm2[j]);
    cm[0] = c0;
    cm[1] = c1;
    cm[2] = c2;
    snprintf(path, sizeof path, "%s/%s", o->out, name);
    rc = stance_uff_write(path, G->w->m, uff, cm, 3, err, sizeof err);
    free(uff);
    if (rc) fprintf(stderr, WHO ": %s\n", err);
    return rc ? -1 : 0;
}

/* candidates.tsv, one row per run, and a u_ff file per run that stood. 0, or -1 after
 * saying why */
static int write_candidates(const options *o, grid *G)
{
    char err[STANCE_ERR_MAX], path[4200], tmp[4300];
    FILE *f;
    int i;

    snprintf(path, sizeof path, "%s/candidates.tsv", o->out);
    f = stance_atomic_open(path, tmp, sizeof tmp, err, sizeof err);
    if (!f) { fprintf(stderr, WHO ": %s\n", err); return -1; }
    fprintf(f, "P\tD\tstood\tt_fall\tj\tuff_norm2\tfile\n");
    for (i = 0; i < G->njob; i++) {
        const stance_result *r = &G->job[i].res;
        double mean[STANCE_MAX_MTU];
        char name[64];
        int ok = r->stood && G->job[i].status == 0
                 && stance_amean_result(&G->am[i], G->w->m->nmtu, mean) == 0;
        G->norm2[i] = NAN;
        if (ok) {
            snprintf(name, sizeof name, "uff_p%.2f_d%.2f.txt", G->P[i], G->D[i]);
            if (write_candidate(o, G, i, mean, name)) {
                fclose(f);
                return -1;
            }
            G->stood_norm[G->nstood] = G->norm2[i];
            G->stood_idx[G->nstood++] = i;
        }
        fprintf(f, "%.4g\t%.4g\t%d\t%.17g\t%.17g\t", G->P[i], G->D[i], ok, r->t_fall, r->j);
        if (ok) fprintf(f, "%.17g\t%s\n", G->norm2[i], name);
        else fprintf(f, "-\t-\n");
    }
    if (stance_atomic_commit(f, tmp, path, err, sizeof err)) {
        fprintf(stderr, WHO ": %s\n", err);
        return -1;
    }
    return 0;
}

/* selected.tsv: --count candidates at equal intervals of ||u_ff||^2, and what was found
 * on stderr. 0, or -1 after saying why */
static int write_selection(const options *o, const grid *G)
{
    char err[STANCE_ERR_MAX], path[4200], tmp[4300];
    int *sel = calloc((size_t)G->njob, sizeof *sel), nsel, i, k;
    FILE *f;

    if (!sel) { fprintf(stderr, WHO ": out of memory\n"); return -1; }
    nsel = stance_select_equal_intervals(G->stood_norm, G->nstood, (int)o->count, sel);
    snprintf(path, sizeof path, "%s/selected.tsv", o->out);
    f = stance_atomic_open(path, tmp, sizeof tmp, err, sizeof err);
    if (!f) { fprintf(stderr, WHO ": %s\n", err); free(sel); return -1; }
    fprintf(f, "rank\tuff_norm2\tP\tD\tfile\n");
    for (k = 0; k < nsel; k++) {
        int j = G->stood_idx[sel[k]];
        fprintf(f, "%d\t%.17g\t%.4g\t%.4g\tuff_p%.2f_d%.2f.txt\n", k + 1, G->norm2[j], G->P[j],
                G->D[j], G->P[j], G->D[j]);
    }
    if (stance_atomic_commit(f, tmp, path, err, sizeof err)) {
        fprintf(stderr, WHO ": %s\n", err);
        free(sel);
        return -1;
    }
    if (G->nstood == 0) {
        double longest = 0;
        int at = 0;
        for (i = 0; i < G->njob; i++)
            if (G->job[i].res.t_fall > longest) { longest = G->job[i].res.t_fall; at = i; }
        fprintf(stderr, WHO ": no run stood for the whole %g s (the longest stood %.3g s, at "
                "P = %g, D = %g): no u_ff candidate; %s/selected.tsv is empty\n", o->run.duration,
                longest, G->P[at], G->D[at], o->out);
    } else if (!o->quiet) {
        fprintf(stderr, WHO ": %d of %d runs stood; %d selected (||u_ff||^2", G->nstood,
                G->njob, nsel);
        for (k = 0; k < nsel; k++) fprintf(stderr, "%s%.3f", k ? ", " : " ", G->stood_norm[sel[k]]);
        fprintf(stderr, "); %s/selected.tsv\n", o->out);
    }
    free(sel);
    return 0;
}

int stance_cmd_uff_candidates(int argc, char **argv)
{
    options o;
    grid G;
    int status;

    options_default(&o);
    memset(&G, 0, sizeof G);
    status = parse_options(argc, argv, &o);
    if (status < 0) {
        status = STANCE_EXIT_INPUT;
        if (grid_build(&o, &G) == 0) {
            status = grid_run(&o, &G);
            if (status < 0)
                status = write_candidates(&o, &G) || write_selection(&o, &G)
                             ? STANCE_EXIT_INPUT : STANCE_EXIT_OK;
        }
    }
    grid_free(&G);
    return status;
}
