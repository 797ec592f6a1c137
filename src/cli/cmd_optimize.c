/* stance optimize — CMA-ES over the 22 PD gains for one u_ff and one perturbation
 * direction (Kaminishi et al. 2019, "PD gain optimization"), parallel, checkpointed
 * after every generation, resumable (src/search/optimize.c does the work).
 *
 * Signals: SIGINT/SIGTERM raise the flag of src/cli/options.h, which the optimizer's
 * workers read before they start a candidate. */
#include <errno.h>
#include <signal.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cmd.h"
#include "cli/options.h"
#include "stance/base/pool.h"
#include "stance/search/optimize.h"
#include "stance/sim/world.h"
#include "stance/sim/setup.h"
#include "stance/sim/stiff.h"

#define WHO "stance optimize"

static void usage(FILE *f)
{
    const stance_cli_data *D = stance_cli_data_get();
    fprintf(f,
        "usage: stance optimize --uff FILE --direction DEG [--lambda 18] [--sigma 0.005]\n"
        "                       [--max-iter 1500] [--seed 1] [--jobs N] [--out DIR] [--resume | --force]\n"
        "                       [--quiet] [--controller-template FILE] [--duration 5]\n"
        "                       [--stop-window 100] [--stop-rel 0.001] [--onset 0.5]\n"
        "                       [--amplitude 0.03] [--rise 0.2]\n"
        "                       [--model DIR] [--limits FILE] [--contact DIR] [--posture FILE]\n"
        "                       [--setup FILE]\n"
        "                       [--rtol 1e-4] [--atol 1e-5] [--method dopri5|ros34pw2|ros2] [--step S]\n"
        "                       [--space gains|log]\n"
        "                       [--delay-feedback 0.04] [--delay-transmission 0.04]\n"
        "                       [--stop-stood N] [--robust] [--quiet-stance]\n"
        "                       [--stability W | --stability-only] [--stability-target S]\n"
        "                       [--stability-duration S] [--stability-margin D]\n\n"
        "CMA-ES (lambda candidates per generation, initial step sigma, bound gain >= 0) over\n"
        "the 22 PD gains (kp, kd of the 11 muscle groups) minimising J = 10000 J_fail + J_pos\n"
        "(Eqs 9-12) of a DURATION-second run whose floor translates 3 cm in 200 ms in\n"
        "direction DEG (0 rightward, 90 forward, 270 backward) at ONSET s, with the u_ff of\n"
        "FILE (a params/uff file) and the delays tau_fb, tau_trans (default the paper's\n"
        "40 + 40 ms; smaller ones for the stages of a delay continuation, see\n"
        "scripts/delay_continuation.sh).\n\n"
        "--amplitude M --rise S: the translation moves M m in S s instead of the paper's\n"
        "0.03 m in 0.2 s (Eq 6 scaled: peak speed 1.875 M / S), for a continuation in the\n"
        "perturbation's size (optimise a smaller one, start the paper's from its best).\n\n"
        "--space log: CMA-ES searches z = ln(gain / start gain) (start z = 0, sigma in log\n"
        "units) instead of the gains themselves (the paper's setting, default), for\n"
        "gains of very different scales; no bound is needed then.\n\n"
        "Start point: the 22 gains of the controller file --controller-template FILE, whose\n"
        "groups are used too (its u_ff and delays are replaced). Default\n"
        "%s: the Eq 8 ratios x P = D = 2, our own ratios\n"
        "for this model (params/controller/README.md; the paper's printed ones are in\n"
        "zero-delay-p2d2-paper.txt).\n\n"
        "--method ros34pw2: the linearly implicit Rosenbrock W-method of order 3 with the\n"
        "floor's stiffness and damping implicit, error-controlled by --rtol/--atol like\n"
        "DOPRI5 (make bench: 2-4x the simulations per second at rtol 1e-3, less accurate;\n"
        "verify what it finds with DOPRI5).\n\n"
        "--method ros2 [--step 0.001]: the linearly implicit Rosenbrock method with the\n"
        "floor's stiffness and damping implicit (include/stance/sim/stiff.h), fixed steps of S\n"
        "instead of DOPRI5's error control: about 2x the simulations per second, at about\n"
        "0.2-5 %% of J_pos (README, Integration); verify what it finds with DOPRI5.\n\n"
        "--robust: every candidate also runs with the direction + 1 deg and with rtol and\n"
        "atol halved (ros2: the step halved), and its J is the worst of the three (stood\n"
        "only if all three stood): under delays a candidate can 'stand' by a chaotic fluke\n"
        "of one trajectory, which these variants expose (3x the simulations; not the\n"
        "paper's objective).\n\n"
        "--quiet-stance: every candidate also runs without the perturbation, and its J is\n"
        "the worst of the runs: the quiet stance must hold by itself. With a u_ff that\n"
        "balances the posture (stance uff-static) the body starts at rest, so this run\n"
        "tests the stability of the delayed loop about its equilibrium; a candidate that\n"
        "stands only in a limit cycle entrained by the translation fails it. Combines with\n"
        "--robust (not the paper's objective).\n\n", D->zero_delay);
    fprintf(f,
        "--stability W: every candidate also gets the growth rate sigma (1/s) of the quiet\n"
        "stance about its equilibrium (stance stability: the linearised delayed loop, a\n"
        "--stability-duration S run [8] of a tiny deviation, renormalised, the rate\n"
        "averaged over its second half), and\n"
        "J += W max(0, sigma - TARGET); it stands only if also sigma <= TARGET [0].\n"
        "--stability-only: J = sigma alone, no perturbed run: a search for gains that hold\n"
        "the posture under the delays, as the start of one that also rejects the\n"
        "perturbation; 'stands' means sigma <= TARGET. Both need a u_ff that balances the\n"
        "posture (stance uff-static): checked on the start gains before the search, whose\n"
        "rate is printed (not the paper's objective). --stability-margin D: sigma is the\n"
        "larger of the rates with the delays and with both delays D longer (stable with a\n"
        "margin, not at the edge of an oscillation a few ms more would set off).\n\n"
        "Candidates run on N threads (default: all online processors); results are the same\n"
        "bits for any N. After every generation DIR/checkpoint.bin is replaced atomically\n"
        "(temp file, fsync, rename), then history.tsv, best.txt (+ groups.txt) and\n"
        "record.txt. --resume continues from the checkpoint (a fresh start if there is none)\n"
        "and ends exactly where an uninterrupted run ends; it refuses a corrupted checkpoint\n"
        "or one made with other settings (max-iter, stop-window, stop-rel, stop-stood and jobs may\n"
        "differ). Without --resume an existing checkpoint is never overwritten; --force\n"
        "removes it and starts the run afresh.\n\n"
        "Stops at --max-iter generations; or when the best candidate stands and the best J\n"
        "improved by less than STOP-REL (relative) over the last STOP-WINDOW generations\n"
        "(0 disables); or, with --stop-stood N > 0, once at least half the candidates stood\n"
        "in each of the last N generations; or at a CMA-ES termination criterion (tolfun, tolx, ...).\n"
        "SIGINT/SIGTERM: no new candidate starts, the generation is abandoned, the last\n"
        "checkpoint stays valid; exit status 128 + the signal number.\n\n"
        "Progress on stderr, one line per generation (--quiet: none).\n"
        "Defaults: --out out/optimize-UFFNAME-DEG --model %s\n"
        "--contact %s --posture %s; --limits FILE replaces\n"
        "the model folder's coordinate limits (params/README.md, limits.txt) and is hashed with\n"
        "the settings; --setup FILE (a study's setup.txt) gives the model, limits, contact,\n"
        "posture, method, rtol and atol that are not given as options (hashed as if given)\n\n"
        "Examples:\n"
        "  stance optimize --uff params/uff/uff_p2.70_d2.70.txt --direction 270 --jobs 2 --out opt270\n"
        "  stance optimize --uff params/uff/uff_p2.70_d2.70.txt --direction 270 --jobs 2 --out opt270 --resume\n\n"
        "exit status: 0 stopped, 1 bad input or checkpoint refused or write error, 2 usage\n"
        "error, 128+N interrupted by signal N\n", D->model, D->contact, D->posture);
}

/* the command line; the world's four paths may come from --setup instead */
typedef struct {
    const char *uff_file, *out, *tmpl;
    stance_cli_world world;      /* --model, --limits, --contact, --posture, --setup */
    stance_sim_settings run;     /* the nominal run: --duration, --direction, --onset,
                                    --amplitude, --rise, --rtol, --atol, --step (h) */
    double lambda, sigma, max_iter, jobs, stop_window, stop_rel, tau_fb, tau_trans, stop_stood;
    double stab_weight, stab_target, stab_duration, stab_margin;
    int have_dir, resume, quiet, log_space, robust, still, stab_only, stab_on, ros2, ros3, force;
    int method_given, rtol_given, atol_given;   /* over a --setup's */
    unsigned long long seed;
    char outbuf[600];            /* the default --out */
} options;

static void options_default(options *o)
{
    /* the paper's settings (λ 18, σ0 0.005, 1500 generations, 40 + 40 ms) */
    static const options def = {
        .lambda = 18, .sigma = 0.005, .max_iter = 1500, .stop_window = 100, .stop_rel = 0.001,
        .tau_fb = STANCE_OPT_TAU_FB, .tau_trans = STANCE_OPT_TAU_TRANS, .stab_duration = 8,
        .seed = 1
    };
    *o = def;
    o->tmpl = stance_cli_data_get()->zero_delay;
    stance_cli_world_default(&o->world, 1);
    stance_sim_settings_default(&o->run);
}

/* the option that takes a path, or NULL */
static const char **path_option(options *o, const char *a)
{
    if (!strcmp(a, "--uff")) return &o->uff_file;
    if (!strcmp(a, "--out")) return &o->out;
    if (!strcmp(a, "--controller-template")) return &o->tmpl;
    return stance_cli_world_option(&o->world, a);
}

/* the option that takes a number, or NULL; --direction and --stability also say they
 * were given */
static double *number_option(options *o, const char *a)
{
    static const struct { const char *name; size_t at; } opt[] = {
        { "--direction", offsetof(options, run.direction_deg) }, { "--lambda", offsetof(options, lambda) },
        { "--sigma", offsetof(options, sigma) }, { "--max-iter", offsetof(options, max_iter) },
        { "--jobs", offsetof(options, jobs) }, { "--duration", offsetof(options, run.duration) },
        { "--stop-window", offsetof(options, stop_window) },
        { "--stop-rel", offsetof(options, stop_rel) }, { "--onset", offsetof(options, run.onset) },
        { "--amplitude", offsetof(options, run.amplitude) }, { "--rise", offsetof(options, run.rise) },
        { "--rtol", offsetof(options, run.rtol) }, { "--atol", offsetof(options, run.atol) },
        { "--step", offsetof(options, run.h) },
        { "--delay-feedback", offsetof(options, tau_fb) },
        { "--delay-transmission", offsetof(options, tau_trans) },
        { "--stop-stood", offsetof(options, stop_stood) },
        { "--stability", offsetof(options, stab_weight) },
        { "--stability-target", offsetof(options, stab_target) },
        { "--stability-duration", offsetof(options, stab_duration) },
        { "--stability-margin", offsetof(options, stab_margin) },
    };
    size_t k;
    for (k = 0; k < sizeof opt / sizeof opt[0]; k++)
        if (!strcmp(a, opt[k].name)) {
            if (!strcmp(a, "--direction")) o->have_dir = 1;
            if (!strcmp(a, "--stability")) o->stab_on = 1;
            return (double *)((char *)o + opt[k].at);
        }
    return NULL;
}

/* the value of --seed: a non-negative integer; 0 or -1 */
static int parse_seed(const char *s, unsigned long long *seed)
{
    char *end;
    errno = 0;
    *seed = strtoull(s, &end, 10);
    return (end == s || *end || errno || s[0] == '-') ? -1 : 0;
}

/* an option that takes one of two words: --space gains|log */
static int word_option(const char *a, const char *v, const char *no, const char *yes, int *flag)
{
    if (!v || (strcmp(v, no) && strcmp(v, yes))) {
        fprintf(stderr, WHO ": %s: expected %s or %s\n", a, no, yes);
        return -1;
    }
    *flag = !strcmp(v, yes);
    return 0;
}

/* the method and tolerances of --setup that the command line left alone; 0, or -1 after
 * saying why (a method optimize does not run) */
static int setup_integration(options *o)
{
    int method = o->ros3 ? STANCE_INT_ROS3 : o->ros2 ? STANCE_INT_ROS2 : STANCE_INT_DOPRI5;
    stance_setup_integration(&o->world.setup, &method, &o->run.rtol, &o->run.atol,
                             o->method_given, o->rtol_given, o->atol_given, o->world.setup_file,
                             WHO, o->quiet ? NULL : stderr);
    if (method != STANCE_INT_DOPRI5 && method != STANCE_INT_ROS3 && method != STANCE_INT_ROS2) {
        fprintf(stderr, WHO ": %s:%d: method %s: optimize runs dopri5, ros34pw2 or ros2\n",
                o->world.setup_file, o->world.setup.line_method, stance_integrator_method_name(method));
        return -1;
    }
    o->ros3 = method == STANCE_INT_ROS3;
    o->ros2 = method == STANCE_INT_ROS2;
    return 0;
}

/* the command line into o; -1 to go on, else the exit status (--help: 0) */
static int parse_options(int argc, char **argv, options *o)
{
    int i;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL, **str;
        double *num;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(stdout); return STANCE_EXIT_OK; }
        if (!strcmp(a, "--resume")) { o->resume = 1; continue; }
        if (!strcmp(a, "--force")) { o->force = 1; continue; }
        if (!strcmp(a, "--quiet")) { o->quiet = 1; continue; }
        if (!strcmp(a, "--robust")) { o->robust = 1; continue; }
        if (!strcmp(a, "--quiet-stance")) { o->still = 1; continue; }
        if (!strcmp(a, "--stability-only")) { o->stab_only = 1; continue; }
        if (!strcmp(a, "--method")) {
            if (!v || (strcmp(v, "dopri5") && strcmp(v, "ros34pw2") && strcmp(v, "ros2"))) {
                fprintf(stderr, WHO ": --method: expected dopri5, ros34pw2 or ros2\n");
                return STANCE_EXIT_USAGE;
            }
            o->ros2 = !strcmp(v, "ros2");
            o->ros3 = !strcmp(v, "ros34pw2");
            o->method_given = 1;
            i++;
            continue;
        }
        if (!strcmp(a, "--space")) {
            if (word_option(a, v, "gains", "log", &o->log_space)) return STANCE_EXIT_USAGE;
            i++;
            continue;
        }
        str = path_option(o, a);
        num = str ? NULL : number_option(o, a);
        if (!str && !num && strcmp(a, "--seed")) {
            fprintf(stderr, WHO ": unknown option '%s'\n", a);
            usage(stderr);
            return STANCE_EXIT_USAGE;
        }
        if (!stance_cli_value(argc, argv, &i, WHO)) return STANCE_EXIT_USAGE;
        if (str) {
            *str = v;
            stance_cli_world_mark(&o->world, str);
        } else if (num && stance_cli_number(WHO, a, v, STANCE_CLI_INF, num)) {
            return STANCE_EXIT_USAGE;
        } else if (num == &o->run.rtol || num == &o->run.atol) {
            if (num == &o->run.rtol) o->rtol_given = 1;
            else o->atol_given = 1;
        } else if (!num && parse_seed(v, &o->seed)) {
            fprintf(stderr, WHO ": --seed: expected a non-negative integer, got '%s'\n", v);
            return STANCE_EXIT_USAGE;
        }
    }
    return -1;
}

/* the values' ranges and the options that go together; fills in the defaults that
 * depend on others (the ROS2 step, --out). 0, or the usage exit status after saying why */
static int check_options(options *o)
{
    if (!o->uff_file || !o->have_dir) {
        fprintf(stderr, WHO ": --uff FILE and --direction DEG are required\n");
        usage(stderr);
        return STANCE_EXIT_USAGE;
    }
    if (o->resume && o->force) {
        fprintf(stderr, WHO ": --resume continues the folder's run, --force starts it again: "
                "give one\n");
        return STANCE_EXIT_USAGE;
    }
    o->run.direction_deg = stance_cli_direction(WHO, o->run.direction_deg, o->quiet);
    if (o->lambda < 2 || o->lambda > 10000 || o->lambda != (int)o->lambda || o->max_iter < 0
        || o->max_iter > 1e9 || o->max_iter != (long)o->max_iter || o->jobs < 0 || o->jobs > 1024
        || o->jobs != (int)o->jobs || !(o->sigma > 0) || !(o->run.duration > 0) || o->stop_window < 0
        || o->stop_window > 1e8 || o->stop_window != (int)o->stop_window || !(o->stop_rel >= 0)
        || !(o->run.onset >= 0) || !(o->run.rtol > 0) || !(o->run.atol > 0)
        || !(o->tau_fb >= 0 && o->tau_fb <= 1) || !(o->tau_trans >= 0 && o->tau_trans <= 1)
        || o->stop_stood < 0 || o->stop_stood > 1e8 || o->stop_stood != (int)o->stop_stood
        || !(o->run.amplitude >= 0 && o->run.amplitude <= 1) || !(o->run.rise > 0 && o->run.rise <= 10)) {
        fprintf(stderr, WHO ": bad value: need integers lambda >= 2, max-iter >= 0, jobs >= 0 "
                "(0: all processors), stop-window >= 0, stop-stood >= 0; sigma, duration, "
                "rtol, atol > 0; stop-rel, onset >= 0; delays in [0, 1] s; amplitude in "
                "[0, 1] m; rise in (0, 10] s\n");
        return STANCE_EXIT_USAGE;
    }
    if (o->ros2 && o->run.h == 0) o->run.h = STANCE_ROS2_STEP;
    if (!(o->run.h >= 0 && o->run.h <= 0.01) || (o->run.h > 0 && !o->ros2)) {
        fprintf(stderr, WHO ": --step S (in (0, 0.01] s) goes with --method ros2\n");
        return STANCE_EXIT_USAGE;
    }
    if ((o->stab_only && o->stab_on) || !(o->stab_weight >= 0)
        || !(o->stab_duration > 1 && o->stab_duration <= 100)
        || (o->stab_only && (o->robust || o->still))
        || !(o->stab_margin >= 0 && o->stab_margin <= 0.5)
        || (o->stab_margin > 0 && !o->stab_only && !o->stab_on)) {
        fprintf(stderr, WHO ": --stability W needs W >= 0, --stability-duration S > 1 s (at "
                "most 100), --stability-margin D in [0, 0.5] s with --stability or "
                "--stability-only; --stability-only excludes --stability, --robust and "
                "--quiet-stance\n");
        return STANCE_EXIT_USAGE;
    }
    if (!o->out) {
        char stem[200];
        stance_cli_file_stem(o->uff_file, stem, sizeof stem);
        snprintf(o->outbuf, sizeof o->outbuf, "out/optimize-%s-%g", stem, o->run.direction_deg);
        o->out = o->outbuf;
    }
    return 0;
}

/* what the optimizer needs and frees after it */
typedef struct {
    stance_world *w;
    stance_controller *base;      /* u_ff, groups, delays; the template's gains start CMA-ES */
    stance_sim *sim, *var[3], *stab_sim, *stab_msim;
    stance_opt_config *cfg;
    char settings[2400];          /* the settings line of record.txt, hashed for --resume */
} problem;

static void problem_free(problem *p)
{
    int k;
    free(p->cfg);
    for (k = 0; k < 3; k++) free(p->var[k]);
    free(p->stab_sim);
    free(p->stab_msim);
    free(p->sim);
    free(p->base);
    stance_world_free(p->w);
}

/* the simulation settings of the nominal run */
static void sim_settings(const options *o, stance_sim_settings *st)
{
    *st = o->run;                /* h > 0 only with --method ros2 (check_options) */
    if (o->ros2) st->method = STANCE_INT_ROS2;
    if (o->ros3) st->method = STANCE_INT_ROS3;
}

/* --robust: the direction + 1 deg and half the error tolerances; --quiet-stance: no
 * translation. The optimizer scores a candidate by the worst of these and the nominal */
static int add_variants(const options *o, const stance_sim_settings *st, problem *p,
                        char *err, size_t errlen)
{
    stance_opt_config *cfg = p->cfg;
    stance_sim_settings v;
    if (o->robust) {
        v = *st;
        v.direction_deg = o->run.direction_deg + 1.0;
        p->var[0] = stance_world_sim(p->w, p->base, &v, err, errlen);
        v = *st;
        v.rtol = 0.5 * o->run.rtol;
        v.atol = 0.5 * o->run.atol;
        if (o->ros2) v.h = 0.5 * o->run.h;     /* ROS2 steps fixed: half the step */
        p->var[1] = p->var[0] ? stance_world_sim(p->w, p->base, &v, err, errlen) : NULL;
        if (!p->var[1]) return -1;
        cfg->variant[0] = p->var[0];
        cfg->variant[1] = p->var[1];
        cfg->nvariant = 2;
    }
    if (o->still) {
        v = *st;
        v.perturbed = 0;
        p->var[cfg->nvariant] = stance_world_sim(p->w, p->base, &v, err, errlen);
        if (!p->var[cfg->nvariant]) return -1;
        cfg->variant[cfg->nvariant] = p->var[cfg->nvariant];
        cfg->nvariant++;
    }
    return 0;
}

/* the start gains' growth rate in the quiet stance: they must sit at an equilibrium
 * (else every candidate would fail the same way: say so now). 0, or -1 after saying why */
static int check_start_stability(const options *o, problem *p)
{
    char err[STANCE_ERR_MAX];
    stance_run *r0 = stance_run_create(p->stab_sim);
    stance_stability *s0 = malloc(sizeof *s0);
    int rc;
    if (!r0 || !s0) {
        fprintf(stderr, WHO ": out of memory\n");
        stance_run_free(r0);
        free(s0);
        return -1;
    }
    rc = stance_stability_analyze(r0, &p->cfg->stab_opts, 1, 1e-3, s0, err, sizeof err);
    if (!rc && !o->quiet)
        fprintf(stderr, WHO ": start gains: growth rate %.4g 1/s (target %g)\n", s0->g.rate,
                o->stab_target);
    stance_run_free(r0);
    free(s0);
    if (rc) fprintf(stderr, WHO ": %s: %s\n", o->uff_file, err);
    return rc ? -1 : 0;
}

/* --stability W / --stability-only: the unperturbed sims of the growth rate (with
 * --stability-margin D also one with tau_fb and tau_trans each longer by D).
 * 0, or -1 after saying why */
static int add_stability(const options *o, const stance_sim_settings *st, problem *p)
{
    char err[STANCE_ERR_MAX];
    stance_opt_config *cfg = p->cfg;
    stance_sim_settings v = *st;
    v.perturbed = 0;
    p->stab_sim = stance_world_sim(p->w, p->base, &v, err, sizeof err);
    if (!p->stab_sim) { fprintf(stderr, WHO ": %s\n", err); return -1; }
    cfg->stab_mode = o->stab_only ? 2 : 1;
    cfg->stab_weight = o->stab_only ? 0.0 : o->stab_weight;
    cfg->stab_target = o->stab_target;
    stance_growth_defaults(&cfg->stab_opts);
    cfg->stab_opts.duration = o->stab_duration;
    cfg->stab_opts.transient = 0.5 * o->stab_duration;
    cfg->stab_sim = p->stab_sim;
    if (o->stab_margin > 0) {
        stance_controller *mc = malloc(sizeof *mc);
        if (!mc) { fprintf(stderr, WHO ": out of memory\n"); return -1; }
        *mc = *p->base;
        mc->tau_fb += o->stab_margin;
        mc->tau_trans += o->stab_margin;
        p->stab_msim = stance_world_sim(p->w, mc, &v, err, sizeof err);
        free(mc);
        if (!p->stab_msim) { fprintf(stderr, WHO ": %s\n", err); return -1; }
        cfg->stab_margin_sim = p->stab_msim;
    }
    return check_start_stability(o, p);
}

/* the world, the base controller (the template's groups and start gains, the u_ff, the
 * delays) and the nominal sim. 0, or -1 after saying why */
static int load_problem(const options *o, stance_sim_settings *st, problem *p)
{
    char err[STANCE_ERR_MAX];
    p->w = stance_cli_world_load(&o->world, WHO);
    if (!p->w) return -1;
    p->cfg = calloc(1, sizeof *p->cfg);
    if (!p->cfg) { fprintf(stderr, WHO ": out of memory\n"); return -1; }
    stance_opt_config_default(p->cfg);
    p->base = stance_cli_controller_load(o->tmpl, p->w, WHO);
    if (!p->base) return -1;
    memcpy(p->cfg->x0, p->base->kp, sizeof p->base->kp);
    memcpy(p->cfg->x0 + STANCE_NGROUP, p->base->kd, sizeof p->base->kd);
    if (stance_uff_load(o->uff_file, p->w->m, p->base->uff, err, sizeof err)) {
        fprintf(stderr, WHO ": %s\n", err);
        return -1;
    }
    p->base->tau_fb = o->tau_fb;
    p->base->tau_trans = o->tau_trans;
    sim_settings(o, st);
    p->sim = stance_world_sim(p->w, p->base, st, err, sizeof err);
    if (!p->sim || add_variants(o, st, p, err, sizeof err)) {
        fprintf(stderr, WHO ": %s\n", err);
        return -1;
    }
    return (o->stab_only || o->stab_on) ? add_stability(o, st, p) : 0;
}

/* record.txt's settings line. Its hash decides whether --resume may continue a
 * checkpoint, so what it says for a given command line must never change */
static void settings_text(const options *o, const problem *p, char *buf, size_t len)
{
    char stab_text[300], margin_text[100], method_text[80], size_text[80];
    stab_text[0] = '\0';
    margin_text[0] = '\0';
    if (o->stab_margin > 0)
        snprintf(margin_text, sizeof margin_text, " --stability-margin %g (the larger rate of "
                 "tau and tau + %g s)", o->stab_margin, o->stab_margin);
    if (o->stab_only)
        snprintf(stab_text, sizeof stab_text, "; --stability-only (J = growth rate of the quiet "
                 "stance over %g s) --stability-target %g%s", o->stab_duration, o->stab_target,
                 margin_text);
    else if (o->stab_on)
        snprintf(stab_text, sizeof stab_text, "; --stability %g --stability-target %g "
                 "--stability-duration %g%s", o->stab_weight, o->stab_target, o->stab_duration,
                 margin_text);
    if (o->ros2) snprintf(method_text, sizeof method_text, "--method ros2 --step %g", o->run.h);
    else if (o->ros3)
        snprintf(method_text, sizeof method_text, "--method ros34pw2 --rtol %g --atol %g",
                 o->run.rtol, o->run.atol);
    else snprintf(method_text, sizeof method_text, "--rtol %g --atol %g", o->run.rtol, o->run.atol);
    /* the translation's size only when it is not the paper's: older records stay as they were */
    size_text[0] = '\0';
    if (o->run.amplitude != STANCE_PERTURB_AMPLITUDE || o->run.rise != STANCE_PERTURB_RISE)
        snprintf(size_text, sizeof size_text, " --amplitude %g --rise %g", o->run.amplitude, o->run.rise);
    snprintf(buf, len, "--uff %s --direction %g --lambda %d --sigma %g --seed %llu "
             "--duration %g --onset %g%s %s --model %s%s%s --contact %s --posture %s "
             "--controller-template %s (start gains, groups); tau_fb %g tau_trans %g%s%s%s",
             o->uff_file, o->run.direction_deg, p->cfg->lambda, o->sigma, o->seed, o->run.duration, o->run.onset,
             size_text, method_text, o->world.model, o->world.limits ? " --limits " : "",
             o->world.limits ? o->world.limits : "", o->world.contact, o->world.posture, o->tmpl, p->base->tau_fb,
             p->base->tau_trans,
             o->robust ? "; --robust (worst of: nominal, direction + 1 deg, tolerances / 2)" : "",
             o->still ? "; --quiet-stance (and unperturbed)" : "", stab_text);
}

/* the search's settings in the config */
static void configure(const options *o, problem *p)
{
    stance_opt_config *cfg = p->cfg;
    cfg->sim = p->sim;
    cfg->lambda = (int)o->lambda;
    cfg->sigma0 = o->sigma;
    cfg->log_space = o->log_space;
    cfg->seed = (uint64_t)o->seed;
    cfg->max_iter = (long)o->max_iter;
    cfg->stop_window = (int)o->stop_window;
    cfg->stop_rel = o->stop_rel;
    cfg->stop_stood = (int)o->stop_stood;
    cfg->jobs = o->jobs > 0 ? (int)o->jobs : stance_cpu_count();
    cfg->out_dir = o->out;
    cfg->resume = o->resume;
    cfg->progress = o->quiet ? NULL : stderr;
    settings_text(o, p, p->settings, sizeof p->settings);
    cfg->settings = p->settings;
}

/* the search, with SIGINT / SIGTERM stopping it between candidates (a second signal acts
 * as usual); the exit status */
static int run_search(const options *o, stance_opt_config *cfg)
{
    char err[STANCE_ERR_MAX];
    stance_opt_summary sum;
    stance_cli_signals saved;
    const volatile sig_atomic_t *stop_signal;
    int rc;

    if (o->force && !o->resume) {       /* a fresh start over the folder's run */
        char path[4200];
        snprintf(path, sizeof path, "%s/checkpoint.bin", o->out);
        if (remove(path) == 0 && !o->quiet)
            fprintf(stderr, WHO ": --force: removed %s\n", path);
    }
    stop_signal = cfg->cancel = stance_cli_signals_catch(&saved);
    if (!o->quiet)
        fprintf(stderr, WHO ": %s, direction %g deg, lambda %d, sigma %g, %d thread%s, out %s\n",
                o->uff_file, o->run.direction_deg, cfg->lambda, o->sigma, cfg->jobs,
                cfg->jobs == 1 ? "" : "s", o->out);
    rc = stance_optimize(cfg, &sum, err, sizeof err);
    stance_cli_signals_restore(&saved);

    if (rc == STANCE_OPT_ERROR) {
        fprintf(stderr, WHO ": %s\n", err);
        return STANCE_EXIT_INPUT;
    }
    if (rc == STANCE_OPT_INTERRUPTED) {
        int sig = *stop_signal ? (int)*stop_signal : SIGINT;
        fprintf(stderr, WHO ": interrupted by signal %d (%s): %s/checkpoint.bin holds %ld "
                "generation%s; rerun with --resume to continue\n", sig,
                sig == SIGTERM ? "SIGTERM" : sig == SIGINT ? "SIGINT" : "?", o->out,
                sum.generations, sum.generations == 1 ? "" : "s");
        return 128 + sig;
    }
    if (!o->quiet)
        fprintf(stderr, WHO ": stopped: %s; best J %.6g (%s, T_fall %.4g s) after %ld "
                "generations, %ld evaluations, %.1f s; %s/best.txt\n", sum.stop_reason,
                sum.best_j, sum.best_stood ? "stood" : "fell", sum.best_t_fall,
                sum.generations, sum.evaluations, sum.wall_s, o->out);
    return STANCE_EXIT_OK;
}

int stance_cmd_optimize(int argc, char **argv)
{
    options *o = malloc(sizeof *o);
    problem p;
    stance_sim_settings st;
    int status;

    if (!o) { fprintf(stderr, WHO ": out of memory\n"); return STANCE_EXIT_INPUT; }
    options_default(o);
    memset(&p, 0, sizeof p);
    status = parse_options(argc, argv, o);
    /* the study's world: what --model, --limits, ... left alone */
    if (status < 0 && stance_cli_world_setup(&o->world, WHO, o->quiet ? NULL : stderr))
        status = STANCE_EXIT_INPUT;
    if (status < 0 && o->world.setup_file && setup_integration(o)) status = STANCE_EXIT_INPUT;
    if (status < 0 && (status = check_options(o)) == 0) {
        if (load_problem(o, &st, &p)) {
            status = STANCE_EXIT_INPUT;
        } else {
            configure(o, &p);
            status = run_search(o, p.cfg);
        }
    }
    problem_free(&p);
    free(o);
    return status;
}
