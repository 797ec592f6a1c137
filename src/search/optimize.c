/* stance — the CMA-ES gain optimisation: generations of candidates run in batches,
 * the output files, the stop criteria (include/stance/search/optimize.h); the state
 * and its checkpoint are in checkpoint.c. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/utsname.h>

#include "stance/base/clock.h"
#include "stance/base/error.h"
#include "stance/base/file.h"
#include "stance/search/batch.h"
#include "stance/search/cmaes.h"
#include "stance/search/optimize.h"
#include "search/checkpoint.h"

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

/* ------------------------------------------------------------ optimizer */

void stance_opt_config_default(stance_opt_config *c)
{
    /* the fields not named are 0 or NULL */
    static const stance_opt_config def = {
        .lambda = 18, .sigma0 = 0.005, .seed = 1, .max_iter = 1500,
        .stop_window = 100, .stop_rel = 0.001, .jobs = 1
    };
    *c = def;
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

static int write_history(const char *path, const stance_opt_state *st, char *err, size_t errlen)
{
    char tmp[4200];
    FILE *f = stance_atomic_open(path, tmp, sizeof tmp, err, errlen);
    long g;
    if (!f) return -1;
    fprintf(f, "generation\tevaluations\tbest_j\tbest_stood\tmedian_j\tsigma\tstood\tbest_ever_j\tbest_ever_stood\n");
    for (g = 0; g < st->ngen; g++) {
        const stance_opt_gen *h = &st->hist[g];
        fprintf(f, "%u\t%llu\t%.17g\t%u\t%.17g\t%.17g\t%u\t%.17g\t%u\n", (unsigned)h->gen,
                (unsigned long long)h->evals, h->best_j, (unsigned)h->best_stood, h->median_j,
                h->sigma, (unsigned)h->nstood, h->best_ever_j, (unsigned)h->best_ever_stood);
    }
    return stance_atomic_commit(f, tmp, path, err, errlen);
}

static int write_best(const char *path, const stance_opt_config *c, const stance_opt_state *st,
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

static int write_record(const char *path, const stance_opt_config *c, const stance_opt_state *st,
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
static void stop_check(const stance_opt_config *c, const stance_opt_state *st, const stance_cmaes *es,
                       char *reason, size_t len)
{
    int mask;
    reason[0] = '\0';
    if (st->ngen >= c->max_iter) {
        snprintf(reason, len, "max-iter (%ld generations)", c->max_iter);
        return;
    }
    if (c->stop_window > 0 && st->ngen > c->stop_window) {
        const stance_opt_gen *now = &st->hist[st->ngen - 1], *then = &st->hist[st->ngen - 1 - c->stop_window];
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
    stance_opt_state st;
    uint64_t hash;
    stance_cmaes *es;
    stance_batch *batch;
    int lambda, nrun, stab_slot;   /* runs per candidate; where the growth rates go */
    double *X, *F, *tmp;           /* lambda candidates, their costs, scratch        */
    stance_controller *ctls;       /* lambda                                         */
    stance_job *jobs;              /* nrun x lambda, run-major                       */
    long resumed_from;             /* generation of the checkpoint resumed, 0: fresh */
    long gen_here;                 /* generations run by this invocation            */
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
        stance_err_set(err, errlen, "%s exists: pass --resume to continue that run, --force "
                "to start it again, or use another --out", R->path.ckpt);
        return -1;
    }
    if (stance_opt_ckpt_read(R->path.ckpt, &R->st, R->hash, R->lambda, R->es, err, errlen))
        return -1;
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
    stance_opt_state *st = &R->st;
    stance_opt_gen g;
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
    return stance_opt_state_push(st, &g);
}

/* the generation just recorded, one line */
static void print_progress(const stance_opt_config *c, const opt_run *R, double gen_t0)
{
    const stance_opt_state *st = &R->st;
    const stance_opt_gen *g = &st->hist[st->ngen - 1];
    double el = stance_clock_seconds() - R->t0, per = el / (double)R->gen_here;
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
    R->gen_here++;
    if (stance_opt_ckpt_write(R->path.ckpt, &R->st, R->hash, R->lambda, R->es, err, errlen)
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
    stance_opt_state *st = &R->st;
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
    const stance_opt_state *st = &R->st;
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
