/* stance optimize — CMA-ES over the 22 PD gains for one u_ff and one perturbation
 * direction (Kaminishi et al. 2019, "PD gain optimization"), parallel, checkpointed
 * after every generation, resumable (src/search.c does the work).
 *
 * Signals: the one piece of mutable file-scope state is the flag below, written only
 * by the SIGINT/SIGTERM handler (the signal number) and read by the optimizer's
 * workers before they start a candidate. */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "stance/search.h"
#include "stance/setup.h"
#include "stance/stiff.h"

#define WHO "stance optimize"

/* the signal that asked us to stop (0: none) — see the file comment */
static volatile sig_atomic_t stop_signal = 0;

static void on_signal(int sig)
{
    stop_signal = sig;
}

static void usage(FILE *f)
{
    fprintf(f,
        "usage: stance optimize --uff FILE --direction DEG [--lambda 18] [--sigma 0.005]\n"
        "                       [--max-iter 1500] [--seed 1] [--jobs N] [--out DIR] [--resume]\n"
        "                       [--quiet] [--controller-template FILE] [--duration 5]\n"
        "                       [--stop-window 100] [--stop-rel 0.001] [--onset 0.5]\n"
        "                       [--amplitude 0.03] [--rise 0.2]\n"
        "                       [--model DIR] [--limits FILE] [--contact DIR] [--posture FILE]\n"
        "                       [--setup FILE]\n"
        "                       [--rtol 1e-4] [--atol 1e-5] [--method dopri5|ros2] [--step S]\n"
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
        "params/controller/zero-delay-p2d2.txt: the Eq 8 ratios x P = D = 2, our own ratios\n"
        "for this model (params/controller/README.md; the paper's printed ones are in\n"
        "zero-delay-p2d2-paper.txt).\n\n"
        "--method ros2 [--step 0.001]: the linearly implicit Rosenbrock method with the\n"
        "floor's stiffness and damping implicit (include/stance/stiff.h), fixed steps of S\n"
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
        "--robust (not the paper's objective).\n\n");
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
        "differ). Without --resume an existing checkpoint is never overwritten.\n\n"
        "Stops at --max-iter generations; or when the best candidate stands and the best J\n"
        "improved by less than STOP-REL (relative) over the last STOP-WINDOW generations\n"
        "(0 disables); or, with --stop-stood N > 0, once at least half the candidates stood\n"
        "in each of the last N generations; or at a CMA-ES termination criterion (tolfun, tolx, ...).\n"
        "SIGINT/SIGTERM: no new candidate starts, the generation is abandoned, the last\n"
        "checkpoint stays valid; exit status 128 + the signal number.\n\n"
        "Progress on stderr, one line per generation (--quiet: none).\n"
        "Defaults: --out out/optimize-UFFNAME-DEG --model params/model/gait2392_70\n"
        "--contact params/contact --posture params/posture/quiet_stance.txt; --limits FILE replaces\n"
        "the model folder's coordinate limits (params/README.md, limits.txt) and is hashed with\n"
        "the settings; --setup FILE (a study's setup.txt) gives the model, limits, contact and\n"
        "posture that are not given as options (the paths it names are hashed, as if given)\n\n"
        "exit status: 0 stopped, 1 bad input or checkpoint refused or write error, 2 usage\n"
        "error, 128+N interrupted by signal N\n");
}

/* a strict number; 0 or -1 */
static int parse_num(const char *s, double *v)
{
    char *end;
    errno = 0;
    *v = strtod(s, &end);
    return (end == s || *end || errno == ERANGE || *v != *v) ? -1 : 0;
}

/* the name of a file without folder and extension */
static void file_stem(const char *path, char *buf, size_t len)
{
    const char *b = strrchr(path, '/'), *dot;
    size_t n;
    b = b ? b + 1 : path;
    dot = strrchr(b, '.');
    n = dot && dot != b ? (size_t)(dot - b) : strlen(b);
    if (n >= len) n = len - 1;
    memcpy(buf, b, n);
    buf[n] = '\0';
}

int cmd_optimize(int argc, char **argv)
{
    const char *uff_file = NULL, *out = NULL, *tmpl = "params/controller/zero-delay-p2d2.txt";
    const char *model = "params/model/gait2392_70", *contact = "params/contact", *limits = NULL;
    const char *posture = "params/posture/quiet_stance.txt", *setup_file = NULL;
    stance_setup setup;
    int given[STANCE_SETUP_NKEY] = { 0, 0, 0, 0 };
    const char **world[STANCE_SETUP_NKEY];   /* the options a --setup file may fill */
    double direction = 0, lambda = 18, sigma = 0.005, max_iter = 1500, jobs = 0, duration = 5;
    double stop_window = 100, stop_rel = 0.001, onset = 0.5, rtol = 1e-4, atol = 1e-5;
    double amplitude = STANCE_PERTURB_AMPLITUDE, rise = STANCE_PERTURB_RISE;
    double tau_fb = STANCE_OPT_TAU_FB, tau_trans = STANCE_OPT_TAU_TRANS, stop_stood = 0;
    double stab_weight = 0, stab_target = 0, stab_duration = 8, stab_margin = 0;
    int stab_only = 0, stab_on = 0, ros2 = 0;
    double step = 0;
    stance_sim *stab_sim = NULL, *stab_msim = NULL;
    unsigned long long seed = 1;
    int have_dir = 0, resume = 0, quiet = 0, log_space = 0, robust = 0, still = 0, i, status = STANCE_EXIT_INPUT, rc;
    char err[STANCE_ERR_MAX], outbuf[600], stem[200], settings[2400], stab_text[300], margin_text[100];
    char method_text[80], size_text[80];
    stance_world *w = NULL;
    stance_controller *base = NULL;
    stance_sim *sim = NULL, *var[3] = { NULL, NULL, NULL };
    stance_opt_config *cfg = NULL;
    stance_sim_settings st;
    stance_opt_summary sum;
    struct sigaction sa, old_int, old_term;

    world[STANCE_SETUP_MODEL] = &model;
    world[STANCE_SETUP_LIMITS] = &limits;
    world[STANCE_SETUP_CONTACT] = &contact;
    world[STANCE_SETUP_POSTURE] = &posture;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        double *num = NULL;
        const char **str = NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(stdout); return STANCE_EXIT_OK; }
        if (!strcmp(a, "--resume")) { resume = 1; continue; }
        if (!strcmp(a, "--quiet")) { quiet = 1; continue; }
        if (!strcmp(a, "--robust")) { robust = 1; continue; }
        if (!strcmp(a, "--quiet-stance")) { still = 1; continue; }
        if (!strcmp(a, "--stability-only")) { stab_only = 1; continue; }
        if (!strcmp(a, "--method")) {
            if (i + 1 >= argc || (strcmp(argv[i + 1], "dopri5") && strcmp(argv[i + 1], "ros2"))) {
                fprintf(stderr, WHO ": --method: expected dopri5 or ros2\n");
                return STANCE_EXIT_USAGE;
            }
            ros2 = !strcmp(argv[++i], "ros2");
            continue;
        }
        if (!strcmp(a, "--space")) {
            if (i + 1 >= argc || (strcmp(argv[i + 1], "gains") && strcmp(argv[i + 1], "log"))) {
                fprintf(stderr, WHO ": --space: expected gains or log\n");
                return STANCE_EXIT_USAGE;
            }
            log_space = !strcmp(argv[++i], "log");
            continue;
        }
        if (!strcmp(a, "--uff")) str = &uff_file;
        else if (!strcmp(a, "--out")) str = &out;
        else if (!strcmp(a, "--controller-template")) str = &tmpl;
        else if (!strcmp(a, "--model")) str = &model;
        else if (!strcmp(a, "--limits")) str = &limits;
        else if (!strcmp(a, "--contact")) str = &contact;
        else if (!strcmp(a, "--posture")) str = &posture;
        else if (!strcmp(a, "--setup")) str = &setup_file;
        else if (!strcmp(a, "--direction")) { num = &direction; have_dir = 1; }
        else if (!strcmp(a, "--lambda")) num = &lambda;
        else if (!strcmp(a, "--sigma")) num = &sigma;
        else if (!strcmp(a, "--max-iter")) num = &max_iter;
        else if (!strcmp(a, "--jobs")) num = &jobs;
        else if (!strcmp(a, "--duration")) num = &duration;
        else if (!strcmp(a, "--stop-window")) num = &stop_window;
        else if (!strcmp(a, "--stop-rel")) num = &stop_rel;
        else if (!strcmp(a, "--onset")) num = &onset;
        else if (!strcmp(a, "--amplitude")) num = &amplitude;
        else if (!strcmp(a, "--rise")) num = &rise;
        else if (!strcmp(a, "--rtol")) num = &rtol;
        else if (!strcmp(a, "--atol")) num = &atol;
        else if (!strcmp(a, "--step")) num = &step;
        else if (!strcmp(a, "--delay-feedback")) num = &tau_fb;
        else if (!strcmp(a, "--delay-transmission")) num = &tau_trans;
        else if (!strcmp(a, "--stop-stood")) num = &stop_stood;
        else if (!strcmp(a, "--stability")) { num = &stab_weight; stab_on = 1; }
        else if (!strcmp(a, "--stability-target")) num = &stab_target;
        else if (!strcmp(a, "--stability-duration")) num = &stab_duration;
        else if (!strcmp(a, "--stability-margin")) num = &stab_margin;
        else if (strcmp(a, "--seed")) {
            fprintf(stderr, WHO ": unknown option '%s'\n", a);
            usage(stderr);
            return STANCE_EXIT_USAGE;
        }
        if (i + 1 >= argc) {
            fprintf(stderr, WHO ": %s needs a value\n", a);
            return STANCE_EXIT_USAGE;
        }
        i++;
        if (str) {
            *str = argv[i];
            stance_setup_mark_given(world, given, str);
            continue;
        }
        if (num) {
            if (parse_num(argv[i], num)) {
                fprintf(stderr, WHO ": %s: expected a number, got '%s'\n", a, argv[i]);
                return STANCE_EXIT_USAGE;
            }
            continue;
        }
        {
            char *end;
            errno = 0;
            seed = strtoull(argv[i], &end, 10);
            if (end == argv[i] || *end || errno || argv[i][0] == '-') {
                fprintf(stderr, WHO ": --seed: expected a non-negative integer, got '%s'\n", argv[i]);
                return STANCE_EXIT_USAGE;
            }
        }
    }
    /* the study's world: what --model, --limits, ... left alone */
    if (setup_file && stance_setup_option(setup_file, &setup, world, given, WHO, quiet ? NULL : stderr))
        return STANCE_EXIT_INPUT;
    if (!uff_file || !have_dir) {
        fprintf(stderr, WHO ": --uff FILE and --direction DEG are required\n");
        usage(stderr);
        return STANCE_EXIT_USAGE;
    }
    if (lambda < 2 || lambda > 10000 || lambda != (int)lambda || max_iter < 0 || max_iter > 1e9
        || max_iter != (long)max_iter || jobs < 0 || jobs > 1024 || jobs != (int)jobs
        || !(sigma > 0) || !(duration > 0) || stop_window < 0 || stop_window > 1e8
        || stop_window != (int)stop_window || !(stop_rel >= 0) || !(onset >= 0)
        || !(rtol > 0) || !(atol > 0) || !(tau_fb >= 0 && tau_fb <= 1)
        || !(tau_trans >= 0 && tau_trans <= 1) || stop_stood < 0 || stop_stood > 1e8
        || stop_stood != (int)stop_stood || !(amplitude >= 0 && amplitude <= 1)
        || !(rise > 0 && rise <= 10)) {
        fprintf(stderr, WHO ": bad value: need integers lambda >= 2, max-iter >= 0, jobs >= 0 "
                "(0: all processors), stop-window >= 0, stop-stood >= 0; sigma, duration, "
                "rtol, atol > 0; stop-rel, onset >= 0; delays in [0, 1] s; amplitude in "
                "[0, 1] m; rise in (0, 10] s\n");
        return STANCE_EXIT_USAGE;
    }
    if (ros2 && step == 0) step = STANCE_ROS2_STEP;
    if (!(step >= 0 && step <= 0.01) || (step > 0 && !ros2)) {
        fprintf(stderr, WHO ": --step S (in (0, 0.01] s) goes with --method ros2\n");
        return STANCE_EXIT_USAGE;
    }
    if ((stab_only && stab_on) || !(stab_weight >= 0)
        || !(stab_duration > 1 && stab_duration <= 100) || (stab_only && (robust || still))
        || !(stab_margin >= 0 && stab_margin <= 0.5) || (stab_margin > 0 && !stab_only && !stab_on)) {
        fprintf(stderr, WHO ": --stability W needs W >= 0, --stability-duration S > 1 s (at "
                "most 100), --stability-margin D in [0, 0.5] s with --stability or "
                "--stability-only; --stability-only excludes --stability, --robust and "
                "--quiet-stance\n");
        return STANCE_EXIT_USAGE;
    }
    if (!out) {
        file_stem(uff_file, stem, sizeof stem);
        snprintf(outbuf, sizeof outbuf, "out/optimize-%s-%g", stem, direction);
        out = outbuf;
    }

    /* the problem: the world, the base controller (u_ff, groups, delays), the sim */
    w = stance_world_load(model, limits, contact, posture, err, sizeof err);
    if (!w) { fprintf(stderr, WHO ": %s\n", err); goto done; }
    base = calloc(1, sizeof *base);
    cfg = calloc(1, sizeof *cfg);
    if (!base || !cfg) { fprintf(stderr, WHO ": out of memory\n"); goto done; }
    stance_opt_config_default(cfg);
    /* the template: groups and start gains */
    if (stance_controller_load(tmpl, w->m, base, err, sizeof err)) {
        fprintf(stderr, WHO ": %s\n", err);
        goto done;
    }
    memcpy(cfg->x0, base->kp, sizeof base->kp);
    memcpy(cfg->x0 + STANCE_NGROUP, base->kd, sizeof base->kd);
    if (stance_uff_load(uff_file, w->m, base->uff, err, sizeof err)) {
        fprintf(stderr, WHO ": %s\n", err);
        goto done;
    }
    base->tau_fb = tau_fb;
    base->tau_trans = tau_trans;
    stance_sim_settings_default(&st);
    st.duration = duration;
    st.perturbed = 1;
    st.direction_deg = direction;
    st.onset = onset;
    st.amplitude = amplitude;
    st.rise = rise;
    st.rtol = rtol;
    st.atol = atol;
    if (ros2) {
        st.method = STANCE_INT_ROS2;
        st.h = step;
    }
    sim = stance_world_sim(w, base, &st, err, sizeof err);
    if (!sim) { fprintf(stderr, WHO ": %s\n", err); goto done; }

    if (robust) {
        /* the variants: the direction + 1 deg; half the error tolerances */
        stance_sim_settings v = st;
        v.direction_deg = direction + 1.0;
        var[0] = stance_world_sim(w, base, &v, err, sizeof err);
        v = st;
        v.rtol = 0.5 * rtol;
        v.atol = 0.5 * atol;
        if (ros2) v.h = 0.5 * step;     /* ROS2 steps fixed: half the step */
        var[1] = var[0] ? stance_world_sim(w, base, &v, err, sizeof err) : NULL;
        if (!var[1]) { fprintf(stderr, WHO ": %s\n", err); goto done; }
        cfg->variant[0] = var[0];
        cfg->variant[1] = var[1];
        cfg->nvariant = 2;
    }
    if (still) {
        /* the variant: no translation */
        stance_sim_settings v = st;
        v.perturbed = 0;
        var[cfg->nvariant] = stance_world_sim(w, base, &v, err, sizeof err);
        if (!var[cfg->nvariant]) { fprintf(stderr, WHO ": %s\n", err); goto done; }
        cfg->variant[cfg->nvariant] = var[cfg->nvariant];
        cfg->nvariant++;
    }
    if (stab_only || stab_on) {
        /* the unperturbed sim of the growth rate; the start gains must sit at an
         * equilibrium (else every candidate would fail the same way: say so now) */
        stance_sim_settings v = st;
        stance_run *r0;
        stance_stability *s0;
        v.perturbed = 0;
        stab_sim = stance_world_sim(w, base, &v, err, sizeof err);
        if (!stab_sim) { fprintf(stderr, WHO ": %s\n", err); goto done; }
        cfg->stab_mode = stab_only ? 2 : 1;
        cfg->stab_weight = stab_only ? 0.0 : stab_weight;
        cfg->stab_target = stab_target;
        stance_growth_defaults(&cfg->stab_opts);
        cfg->stab_opts.duration = stab_duration;
        cfg->stab_opts.transient = 0.5 * stab_duration;
        cfg->stab_sim = stab_sim;
        if (stab_margin > 0) {
            /* the same with tau_fb and tau_trans each longer by the margin */
            stance_controller *mc = malloc(sizeof *mc);
            if (!mc) { fprintf(stderr, WHO ": out of memory\n"); goto done; }
            *mc = *base;
            mc->tau_fb += stab_margin;
            mc->tau_trans += stab_margin;
            stab_msim = stance_world_sim(w, mc, &v, err, sizeof err);
            free(mc);
            if (!stab_msim) { fprintf(stderr, WHO ": %s\n", err); goto done; }
            cfg->stab_margin_sim = stab_msim;
        }
        r0 = stance_run_create(stab_sim);
        s0 = malloc(sizeof *s0);
        if (!r0 || !s0) {
            fprintf(stderr, WHO ": out of memory\n");
            stance_run_free(r0);
            free(s0);
            goto done;
        }
        rc = stance_stability_analyze(r0, &cfg->stab_opts, 1, 1e-3, s0, err, sizeof err);
        if (!rc && !quiet)
            fprintf(stderr, WHO ": start gains: growth rate %.4g 1/s (target %g)\n", s0->g.rate,
                    stab_target);
        stance_run_free(r0);
        free(s0);
        if (rc) { fprintf(stderr, WHO ": %s: %s\n", uff_file, err); goto done; }
    }
    cfg->sim = sim;
    cfg->lambda = (int)lambda;
    cfg->sigma0 = sigma;
    cfg->log_space = log_space;
    cfg->seed = (uint64_t)seed;
    cfg->max_iter = (long)max_iter;
    cfg->stop_window = (int)stop_window;
    cfg->stop_rel = stop_rel;
    cfg->stop_stood = (int)stop_stood;
    cfg->jobs = jobs > 0 ? (int)jobs : stance_cpu_count();
    cfg->out_dir = out;
    cfg->resume = resume;
    cfg->progress = quiet ? NULL : stderr;
    cfg->cancel = &stop_signal;
    stab_text[0] = '\0';
    margin_text[0] = '\0';
    if (stab_margin > 0)
        snprintf(margin_text, sizeof margin_text, " --stability-margin %g (the larger rate of "
                 "tau and tau + %g s)", stab_margin, stab_margin);
    if (stab_only)
        snprintf(stab_text, sizeof stab_text, "; --stability-only (J = growth rate of the quiet "
                 "stance over %g s) --stability-target %g%s", stab_duration, stab_target, margin_text);
    else if (stab_on)
        snprintf(stab_text, sizeof stab_text, "; --stability %g --stability-target %g "
                 "--stability-duration %g%s", stab_weight, stab_target, stab_duration, margin_text);
    if (ros2) snprintf(method_text, sizeof method_text, "--method ros2 --step %g", step);
    else snprintf(method_text, sizeof method_text, "--rtol %g --atol %g", rtol, atol);
    /* the translation's size only when it is not the paper's: older records stay as they were */
    size_text[0] = '\0';
    if (amplitude != STANCE_PERTURB_AMPLITUDE || rise != STANCE_PERTURB_RISE)
        snprintf(size_text, sizeof size_text, " --amplitude %g --rise %g", amplitude, rise);
    snprintf(settings, sizeof settings, "--uff %s --direction %g --lambda %d --sigma %g --seed %llu "
             "--duration %g --onset %g%s %s --model %s%s%s --contact %s --posture %s "
             "--controller-template %s (start gains, groups); tau_fb %g tau_trans %g%s%s%s",
             uff_file, direction, cfg->lambda, sigma, seed, duration, onset, size_text, method_text, model,
             limits ? " --limits " : "", limits ? limits : "",
             contact, posture, tmpl, base->tau_fb, base->tau_trans,
             robust ? "; --robust (worst of: nominal, direction + 1 deg, tolerances / 2)" : "",
             still ? "; --quiet-stance (and unperturbed)" : "", stab_text);
    cfg->settings = settings;

    /* SIGINT / SIGTERM: stop starting candidates; a second signal acts as usual */
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND | SA_RESTART;
    stop_signal = 0;
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
    if (!quiet)
        fprintf(stderr, WHO ": %s, direction %g deg, lambda %d, sigma %g, %d thread%s, out %s\n",
                uff_file, direction, cfg->lambda, sigma, cfg->jobs, cfg->jobs == 1 ? "" : "s", out);
    rc = stance_optimize(cfg, &sum, err, sizeof err);
    sigaction(SIGINT, &old_int, NULL);
    sigaction(SIGTERM, &old_term, NULL);

    if (rc == STANCE_OPT_ERROR) {
        fprintf(stderr, WHO ": %s\n", err);
        goto done;
    }
    if (rc == STANCE_OPT_INTERRUPTED) {
        int sig = stop_signal ? (int)stop_signal : SIGINT;
        fprintf(stderr, WHO ": interrupted by signal %d (%s): %s/checkpoint.bin holds %ld "
                "generation%s; rerun with --resume to continue\n", sig,
                sig == SIGTERM ? "SIGTERM" : sig == SIGINT ? "SIGINT" : "?", out,
                sum.generations, sum.generations == 1 ? "" : "s");
        status = 128 + sig;
        goto done;
    }
    if (!quiet)
        fprintf(stderr, WHO ": stopped: %s; best J %.6g (%s, T_fall %.4g s) after %ld "
                "generations, %ld evaluations, %.1f s; %s/best.txt\n", sum.stop_reason,
                sum.best_j, sum.best_stood ? "stood" : "fell", sum.best_t_fall,
                sum.generations, sum.evaluations, sum.wall_s, out);
    status = STANCE_EXIT_OK;
done:
    free(cfg);
    free(var[0]);
    free(var[1]);
    free(var[2]);
    free(stab_sim);
    free(stab_msim);
    free(sim);
    free(base);
    stance_world_free(w);
    return status;
}
