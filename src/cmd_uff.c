/* stance uff-candidates — the first stage of "Parameter adjustment" (Kaminishi et al.
 * 2019): zero-delay, zero-u_ff runs with the Eq 8 gains on a (P, D) grid; every run
 * that stands gives a u_ff candidate, the mean activations over [t1, t2] (Eq 7).
 *
 * Signals: as in cmd_optimize.c, the one piece of mutable file-scope state is the
 * flag written by the SIGINT/SIGTERM handler and polled by the workers. */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "stance/search.h"

#define WHO "stance uff-candidates"

/* the signal that asked us to stop (0: none) — see the file comment */
static volatile sig_atomic_t stop_signal = 0;

static void on_signal(int sig)
{
    stop_signal = sig;
}

static void usage(FILE *f)
{
    fprintf(f,
        "usage: stance uff-candidates [--out DIR] [--jobs N] [--pmin 1] [--pmax 3] [--step 0.1]\n"
        "                             [--duration 5] [--t1 3] [--count 7] [--gain-scale 1]\n"
        "                             [--model DIR] [--limits FILE] [--contact DIR] [--posture FILE]\n"
        "                             [--ratios FILE] [--rtol 1e-4] [--atol 1e-5] [--quiet]\n\n"
        "u_ff candidates (Eq 7): for every P and D on the grid PMIN, PMIN + STEP, ..., PMAX\n"
        "(21 x 21 = 441 runs by default, on N threads, default all processors), one unperturbed\n"
        "DURATION-second run with tau_fb = tau_trans = 0, u_ff = 0 and the Eq 8 gains\n"
        "kp = ratio_p P, kd = ratio_d D, the ratios being half the gains of the controller\n"
        "file --ratios (its P = D = 2 gains; its groups are used too). Default\n"
        "params/controller/zero-delay-p2d2.txt, our own Eq 8 ratios for this model\n"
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
        "Writes into DIR (default out/uff-candidates):\n"
        "  uff_pP_dD.txt   each candidate, a params/uff file (accepted by optimize --uff)\n"
        "  candidates.tsv  every run: P, D, stood, t_fall, J, ||u_ff||^2 (- if it fell), file\n"
        "  selected.tsv    COUNT candidates at equal intervals of ||u_ff||^2 between the\n"
        "                  smallest and largest that stood (the nearest unused candidate to\n"
        "                  each of COUNT equally spaced targets; all of them if fewer)\n"
        "If no run stands, says so, writes the tables with an empty selection and exits 0.\n\n"
        "exit status: 0 success, 1 bad input or write error, 2 usage error, 128+N\n"
        "interrupted by signal N\n");
}

static int parse_num(const char *s, double *v)
{
    char *end;
    errno = 0;
    *v = strtod(s, &end);
    return (end == s || *end || errno == ERANGE || *v != *v) ? -1 : 0;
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

int cmd_uff_candidates(int argc, char **argv)
{
    const char *out = "out/uff-candidates", *model = "params/model/gait2392_70", *limits = NULL;
    const char *contact = "params/contact", *posture = "params/posture/quiet_stance.txt";
    const char *ratios = "params/controller/zero-delay-p2d2.txt";
    double jobs = 0, pmin = 1, pmax = 3, step = 0.1, duration = 5, t1 = 3, count = 7;
    double gain_scale = 1, rtol = 1e-4, atol = 1e-5;
    double ratio_p[STANCE_NGROUP], ratio_d[STANCE_NGROUP];
    int quiet = 0, i, k, g, n, njob, nstood = 0, nsel = 0, status = STANCE_EXIT_INPUT;
    char err[STANCE_ERR_MAX], path[4200], tmp[4300];
    stance_world *w = NULL;
    stance_controller *base = NULL, *ctls = NULL;
    stance_sim *sim = NULL;
    stance_pool *pool = NULL;
    stance_job *jobs_v = NULL;
    stance_amean *am = NULL;
    double *norm2 = NULL, *uff = NULL, *P = NULL, *D = NULL, *stood_norm = NULL;
    int *stood_idx = NULL, *sel = NULL;
    stance_sim_settings st;
    struct sigaction sa, old_int, old_term;
    progress_ctx pc;
    FILE *f;

    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        double *num = NULL;
        const char **str = NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(stdout); return STANCE_EXIT_OK; }
        if (!strcmp(a, "--quiet")) { quiet = 1; continue; }
        if (!strcmp(a, "--out")) str = &out;
        else if (!strcmp(a, "--model")) str = &model;
        else if (!strcmp(a, "--limits")) str = &limits;
        else if (!strcmp(a, "--contact")) str = &contact;
        else if (!strcmp(a, "--posture")) str = &posture;
        else if (!strcmp(a, "--ratios")) str = &ratios;
        else if (!strcmp(a, "--jobs")) num = &jobs;
        else if (!strcmp(a, "--pmin")) num = &pmin;
        else if (!strcmp(a, "--pmax")) num = &pmax;
        else if (!strcmp(a, "--step")) num = &step;
        else if (!strcmp(a, "--duration")) num = &duration;
        else if (!strcmp(a, "--t1")) num = &t1;
        else if (!strcmp(a, "--count")) num = &count;
        else if (!strcmp(a, "--gain-scale")) num = &gain_scale;
        else if (!strcmp(a, "--rtol")) num = &rtol;
        else if (!strcmp(a, "--atol")) num = &atol;
        else {
            fprintf(stderr, WHO ": unknown option '%s'\n", a);
            usage(stderr);
            return STANCE_EXIT_USAGE;
        }
        if (i + 1 >= argc) {
            fprintf(stderr, WHO ": %s needs a value\n", a);
            return STANCE_EXIT_USAGE;
        }
        i++;
        if (str) { *str = argv[i]; continue; }
        if (parse_num(argv[i], num)) {
            fprintf(stderr, WHO ": %s: expected a number, got '%s'\n", a, argv[i]);
            return STANCE_EXIT_USAGE;
        }
    }
    if (!(step > 0) || !(pmax >= pmin) || !(pmin >= 0) || !(duration > 0) || !(t1 >= 0)
        || !(t1 < duration) || count < 1 || count != (int)count || count > 100000 || jobs < 0
        || jobs > 1024 || jobs != (int)jobs || !(gain_scale >= 0) || !(rtol > 0) || !(atol > 0)) {
        fprintf(stderr, WHO ": bad value: need step > 0, 0 <= pmin <= pmax, duration > 0, "
                "0 <= t1 < duration, integer count >= 1, integer jobs >= 0, gain-scale >= 0, "
                "rtol, atol > 0\n");
        return STANCE_EXIT_USAGE;
    }
    n = (int)floor((pmax - pmin) / step + 0.5) + 1;
    if (n > 1000 || fabs(pmin + (n - 1) * step - pmax) > 1e-9 * (1 + fabs(pmax))) {
        fprintf(stderr, WHO ": the grid %g, %g + %g, ... does not end on %g (or has more than "
                "1000 points)\n", pmin, pmin, step, pmax);
        return STANCE_EXIT_USAGE;
    }
    njob = n * n;

    w = stance_world_load(model, limits, contact, posture, err, sizeof err);
    if (!w) { fprintf(stderr, WHO ": %s\n", err); goto done; }
    base = calloc(1, sizeof *base);
    ctls = calloc((size_t)njob, sizeof *ctls);
    jobs_v = calloc((size_t)njob, sizeof *jobs_v);
    am = calloc((size_t)njob, sizeof *am);
    norm2 = calloc((size_t)njob, sizeof *norm2);
    stood_norm = calloc((size_t)njob, sizeof *stood_norm);
    stood_idx = calloc((size_t)njob, sizeof *stood_idx);
    sel = calloc((size_t)njob, sizeof *sel);
    P = calloc((size_t)njob, sizeof *P);
    D = calloc((size_t)njob, sizeof *D);
    uff = calloc(STANCE_MAX_MTU, sizeof *uff);
    if (!base || !ctls || !jobs_v || !am || !norm2 || !stood_norm || !stood_idx || !sel || !P
        || !D || !uff) {
        fprintf(stderr, WHO ": out of memory\n");
        goto done;
    }
    /* the zero-delay, zero-u_ff controller of the grid point (P, D): the ratios are
     * the P = D = 2 gains of the --ratios file halved */
    if (stance_controller_load(ratios, w->m, base, err, sizeof err)) {
        fprintf(stderr, WHO ": %s\n", err);
        goto done;
    }
    for (i = 0; i < STANCE_NGROUP; i++) {
        ratio_p[i] = 0.5 * base->kp[i];
        ratio_d[i] = 0.5 * base->kd[i];
    }
    memset(base->uff, 0, sizeof base->uff);
    base->tau_fb = base->tau_trans = 0.0;
    stance_sim_settings_default(&st);
    st.duration = duration;
    st.perturbed = 0;
    st.rtol = rtol;
    st.atol = atol;
    st.output_dt = 0.005;
    sim = stance_world_sim(w, base, &st, err, sizeof err);
    if (!sim) { fprintf(stderr, WHO ": %s\n", err); goto done; }
    for (i = 0; i < n; i++)
        for (k = 0; k < n; k++) {
            int j = i * n + k;
            P[j] = pmin + i * step;
            D[j] = pmin + k * step;
            ctls[j] = *base;
            for (g = 0; g < STANCE_NGROUP; g++) {
                ctls[j].kp[g] = ratio_p[g] * P[j] * gain_scale;
                ctls[j].kd[g] = ratio_d[g] * D[j] * gain_scale;
            }
            stance_amean_init(&am[j], t1, duration);
            jobs_v[j].ctl = &ctls[j];
            jobs_v[j].record = stance_amean_record;
            jobs_v[j].record_ctx = &am[j];
        }
    if (stance_mkdirs(out, err, sizeof err)) { fprintf(stderr, WHO ": %s\n", err); goto done; }
    if (jobs == 0) jobs = stance_cpu_count();
    pool = stance_pool_create(sim, (int)jobs, err, sizeof err);
    if (!pool) { fprintf(stderr, WHO ": %s\n", err); goto done; }

    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND | SA_RESTART;
    stop_signal = 0;
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
    if (!quiet)
        fprintf(stderr, WHO ": %d runs (P, D in %g..%g step %g, gain scale %g), %g s each, "
                "%d thread%s\n", njob, pmin, pmax, step, gain_scale, duration, (int)jobs,
                jobs == 1 ? "" : "s");
    pc.f = quiet ? NULL : stderr;
    pc.last = 0;
    k = stance_pool_run(pool, jobs_v, njob, &stop_signal, on_progress, &pc);
    sigaction(SIGINT, &old_int, NULL);
    sigaction(SIGTERM, &old_term, NULL);
    if (k) {
        fprintf(stderr, WHO ": interrupted by signal %d: nothing written\n", (int)stop_signal);
        status = 128 + (stop_signal ? (int)stop_signal : SIGINT);
        goto done;
    }

    /* the candidates, and the table of all runs */
    snprintf(path, sizeof path, "%s/candidates.tsv", out);
    f = stance_atomic_open(path, tmp, sizeof tmp, err, sizeof err);
    if (!f) { fprintf(stderr, WHO ": %s\n", err); goto done; }
    fprintf(f, "P\tD\tstood\tt_fall\tj\tuff_norm2\tfile\n");
    for (i = 0; i < njob; i++) {
        const stance_result *r = &jobs_v[i].res;
        double mean[STANCE_MAX_MTU];
        char name[64];
        int ok = r->stood && jobs_v[i].status == 0
                 && stance_amean_result(&am[i], w->m->nmtu, mean) == 0;
        norm2[i] = NAN;
        if (ok) {
            char c0[300], c1[200], c2[200];
            const char *cm[3];
            norm2[i] = stance_uff_by_type(w->m, mean, uff);
            snprintf(name, sizeof name, "uff_p%.2f_d%.2f.txt", P[i], D[i]);
            snprintf(c0, sizeof c0, "source: stance uff-candidates: unperturbed %g s run, "
                     "tau_fb = tau_trans = 0, u_ff = 0, Eq 8 gains with P = %.17g, D = %.17g "
                     "(gain scale %.17g) on the ratios of %s", duration, P[i], D[i], gain_scale,
                     ratios);
            snprintf(c1, sizeof c1, "u_ff = mean activation over [%g, %g] s (Eq 7), right "
                     "and left averaged per muscle type", t1, duration);
            snprintf(c2, sizeof c2, "||u_ff||^2 = %.6f (sum of squares over the muscle types)",
                     norm2[i]);
            cm[0] = c0;
            cm[1] = c1;
            cm[2] = c2;
            snprintf(path, sizeof path, "%s/%s", out, name);
            if (stance_uff_write(path, w->m, uff, cm, 3, err, sizeof err)) {
                fclose(f);
                fprintf(stderr, WHO ": %s\n", err);
                goto done;
            }
            stood_norm[nstood] = norm2[i];
            stood_idx[nstood++] = i;
        }
        fprintf(f, "%.4g\t%.4g\t%d\t%.17g\t%.17g\t", P[i], D[i], ok, r->t_fall, r->j);
        if (ok) fprintf(f, "%.17g\t%s\n", norm2[i], name);
        else fprintf(f, "-\t-\n");
    }
    snprintf(path, sizeof path, "%s/candidates.tsv", out);
    if (stance_atomic_commit(f, tmp, path, err, sizeof err)) {
        fprintf(stderr, WHO ": %s\n", err);
        goto done;
    }

    /* the selection */
    nsel = stance_select_equal_intervals(stood_norm, nstood, (int)count, sel);
    snprintf(path, sizeof path, "%s/selected.tsv", out);
    f = stance_atomic_open(path, tmp, sizeof tmp, err, sizeof err);
    if (!f) { fprintf(stderr, WHO ": %s\n", err); goto done; }
    fprintf(f, "rank\tuff_norm2\tP\tD\tfile\n");
    for (k = 0; k < nsel; k++) {
        int j = stood_idx[sel[k]];
        fprintf(f, "%d\t%.17g\t%.4g\t%.4g\tuff_p%.2f_d%.2f.txt\n", k + 1, norm2[j], P[j], D[j],
                P[j], D[j]);
    }
    if (stance_atomic_commit(f, tmp, path, err, sizeof err)) {
        fprintf(stderr, WHO ": %s\n", err);
        goto done;
    }
    if (nstood == 0) {
        double longest = 0;
        int at = 0;
        for (i = 0; i < njob; i++)
            if (jobs_v[i].res.t_fall > longest) { longest = jobs_v[i].res.t_fall; at = i; }
        fprintf(stderr, WHO ": no run stood for the whole %g s (the longest stood %.3g s, at "
                "P = %g, D = %g): no u_ff candidate; %s/selected.tsv is empty\n", duration,
                longest, P[at], D[at], out);
    } else if (!quiet) {
        fprintf(stderr, WHO ": %d of %d runs stood; %d selected (||u_ff||^2", nstood, njob, nsel);
        for (k = 0; k < nsel; k++) fprintf(stderr, "%s%.3f", k ? ", " : " ", stood_norm[sel[k]]);
        fprintf(stderr, "); %s/selected.tsv\n", out);
    }
    status = STANCE_EXIT_OK;
done:
    stance_pool_free(pool);
    free(sim);
    free(uff);
    free(D);
    free(P);
    free(sel);
    free(stood_idx);
    free(stood_norm);
    free(norm2);
    free(am);
    free(jobs_v);
    free(ctls);
    free(base);
    stance_world_free(w);
    return status;
}
