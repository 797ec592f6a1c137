/* stance evaluate / stance reproduce — the paper's measures, tables and figures from a
 * study folder in the layout of scripts/merge_study.sh (include/stance/evaluate/study.h).
 *
 * evaluate: reads the study's controllers (deriving missing directions from their
 * mirrors, the u_ff sorted by ||u_ff||²), runs the 12 perturbed simulations of each
 * u_ff in parallel (include/stance/evaluate/study_runs.h), computes the measures
 * (results.h) and writes the tables (tables.h) and figures (figures.h) into --out,
 * every file atomically, every SVG parsed back before the command reports success.
 *
 * reproduce: evaluate on params/study/ and print the tables beside the paper's.
 *
 * This file holds the options and the order of the steps; the work is in
 * src/evaluate/. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cmd.h"
#include "cli/options.h"
#include "stance/base/error.h"
#include "stance/base/file.h"
#include "stance/base/parse.h"
#include "stance/base/pool.h"
#include "stance/evaluate/evaluate.h"
#include "stance/evaluate/experiment.h"
#include "stance/evaluate/figures.h"
#include "stance/evaluate/results.h"
#include "stance/evaluate/study.h"
#include "stance/evaluate/study_runs.h"
#include "stance/evaluate/tables.h"
#include "stance/model/model.h"
#include "stance/base/pool.h"
#include "stance/search/uff_stage.h"
#include "stance/sim/world.h"
#include "stance/integrate/integrator.h"
#include "stance/sim/setup.h"

/* ------------------------------------------------------------ options */

/* the world's options, in setup.h's key order */
static const char *const world_option[STANCE_SETUP_NKEY] = {
    "--model", "--limits", "--contact", "--posture"
};

typedef struct {
    const char *study, *out, *experiment;
    const char *world[STANCE_SETUP_NKEY];  /* model, limits, contact, posture          */
    double onset, duration, output_dt, rtol, atol;
    int method;                    /* STANCE_INT_*: DOPRI5, or the setup's               */
    int rtol_given, atol_given;    /* over the setup's                                   */
    int jobs, quiet, robustness, force;
    int given[STANCE_SETUP_NKEY];  /* the world options given on the command line       */
    stance_setup setup;            /* STUDY/setup.txt, if there is one                  */
} options;

static void usage_evaluate(FILE *f)
{
    fprintf(f,
        "usage: stance evaluate STUDY_DIR [--out DIR] [--jobs N] [--experiment FILE]\n"
        "                       [--onset S] [--duration S] [--output-dt S] [--rtol X] [--atol X]\n"
        "                       [--model DIR] [--limits FILE] [--contact DIR] [--posture FILE] [--robustness]\n"
        "                       [--quiet] [--force]\n\n"
        "The evaluation of Kaminishi et al. (2019) on a study folder in the layout of\n"
        "scripts/merge_study.sh: STUDY_DIR/<u_ff name>/<deg>/best.txt, one controller file\n"
        "per u_ff and direction deg = 0, 30, ..., 330; a missing direction is derived from\n"
        "its mirror 180 - deg by swapping the sides of the controller. The u_ff are sorted\n"
        "by ||u_ff||^2. Runs the 12 perturbed simulations of every u_ff in parallel and\n"
        "writes into DIR (default: evaluation; a folder that holds results already is\n"
        "refused unless --force):\n"
        "  runs.csv            every simulation: u_ff, direction, controller source, stood,\n"
        "                      t_fall, t_end, blowup, J\n"
        "  responses.csv       Eq 13 (70-270 ms after onset, baseline 50-150 ms before)\n"
        "                      per u_ff, direction and muscle, and the [0,1] radar value\n"
        "  table1.txt/.csv     Table 1: mean cosine similarity over u_ff, the random row\n"
        "                      (Eq 15, 100000 vectors), the cumulative distribution row\n"
        "                      (needs --experiment)\n"
        "  fig6b.txt/.csv      per muscle and u_ff: similarity (needs --experiment),\n"
        "                      direction of maximal response, resultant direction and\n"
        "                      half-plane, beside the published statements\n"
        "  table2.txt/.csv     Table 2: K, B, I, C (Eq 19, 0-70 ms of the 270 deg run, per\n"
        "                      degree), relative stiffness (Eq 16) per u_ff\n"
        "  fig5.csv, fig5.svg  PD gains / mean of the 22, mean and s.d. over u_ff, 270..90\n"
        "  fig3b.svg           the translation of Eq 6 with the 70-270 ms window\n"
        "  fig6a.svg           radar charts of the six left muscles per u_ff\n"
        "  stance.svg          which directions stood, per u_ff (with --robustness: which\n"
        "                      also stood at +1 deg and with the tolerances halved; marks\n"
        "                      u, a, h and g: fell without the translation, under a third\n"
        "                      of it, when run on to 4x the duration, with the gains\n"
        "                      0.1 %% up or down)\n\n"
        "  --experiment FILE   experimental response vectors (format:\n"
        "                      params/experiment/README.md). None is shipped: the human EMG\n"
        "                      tuning curves of Henry et al. 1998 are not available here.\n"
        "                      Without it no similarity is computed; everything else is.\n"
        "  --jobs N            threads (default: the online processors)\n"
        "  --onset S           translation onset (default 0.5, as stance optimize)\n"
        "  --duration S        simulated time (default 5, the paper's T_simu; at least\n"
        "                      onset + 0.27 s). A run that falls still has its measures if it\n"
        "                      reached onset + 0.27 s (the 270 deg fit: onset + 0.07 s).\n"
        "  --output-dt S       recording interval (default 0.001); rows are interpolated\n"
        "                      within the integrator's steps, so every run is bit for bit\n"
        "                      the optimizer's (same steps, stance and J)\n");
    fprintf(f,
        "  --rtol X, --atol X  integrator tolerances (default: the study setup.txt's, else\n"
        "                      1e-4, 1e-5; the method is the setup's, else dopri5)\n"
        "  --model DIR, --limits FILE, --contact DIR, --posture FILE  as stance simulate;\n"
        "                      defaults from STUDY_DIR/setup.txt if there is one (the world\n"
        "                      the controllers were optimised under: lines `model DIR`,\n"
        "                      `limits FILE`, `contact DIR`, `posture FILE`, each optional;\n"
        "                      an option given here replaces its line, with a note)\n"
        "  --robustness        run every controller seven times more, unrecorded: with the\n"
        "                      direction + 1 deg, with rtol, atol halved, without the\n"
        "                      perturbation, with a third of its amplitude (1 cm),\n"
        "                      carried on to 4x the duration (20 s for the paper's 5: does\n"
        "                      it stand past the horizon it was optimised for?), and with\n"
        "                      all 22 gains x1.001 and x0.999 (is it a needle in the gains?);\n"
        "                      runs.csv gets stood and t_fall of each and 'robust' (1:\n"
        "                      the nominal, +1 deg and halved-tolerance runs stood).\n"
        "                      Under delays a controller can stand on one trajectory only\n"
        "                      (a chaotic fluke); this tells them apart. About 11x the\n"
        "                      simulated time.\n"
        "  --quiet             no progress on stderr\n"
        "  --force             replace the results of a DIR that holds them\n\n"
        "Examples:\n"
        "  stance evaluate params/study/knee_limit/paper_40 --out eval --jobs 2\n"
        "  stance evaluate params/study/knee_limit/paper_40 --out eval --jobs 2 --robustness --force\n\n"
        "exit status: 0 success, 1 bad input or write error, 2 usage error\n");
}

static void usage_reproduce(FILE *f)
{
    const stance_cli_data *D = stance_cli_data_get();
    fprintf(f,
        "usage: stance reproduce [--study DIR] [--out DIR] [--jobs N] [--experiment FILE]\n"
        "                        [--robustness] [--quiet] [--force]\n\n"
        "Runs `stance evaluate %s` (or --study DIR, e.g. %s/zero-delay:\n"
        "the study we can run today; default --out evaluation; --experiment\n"
        "defaults to %s if that file exists) and prints our\n"
        "Table 1, Fig 6B and Table 2 beside the values printed in Kaminishi et al. (2019),\n"
        "PLoS ONE 14(3): e0212613 (Tables 1 and 2, Fig 6B). If %s/ holds no\n"
        "controllers yet it says so and exits 1: nothing is compared with numbers that were\n"
        "not computed. --robustness, --force: as stance evaluate. The world (model, limits,\n"
        "contact, posture) is STUDY/setup.txt's if there is one (see stance evaluate\n"
        "--help), else the defaults; the output's first lines name it.\n\n"
        "Examples:\n"
        "  stance reproduce --jobs 2\n"
        "  stance reproduce --study params/study/zero-delay --out repro --jobs 2\n\n"
        "exit status: 0 success, 1 no study / bad input / write error, 2 usage error\n",
        D->study, D->study, D->experiment, D->study);
}

static void options_default(options *o)
{
    memset(o, 0, sizeof *o);
    o->out = "evaluation";
    o->world[STANCE_SETUP_MODEL] = stance_cli_data_get()->model;
    o->world[STANCE_SETUP_CONTACT] = stance_cli_data_get()->contact;
    o->world[STANCE_SETUP_POSTURE] = stance_cli_data_get()->posture;
    o->onset = 0.5;
    o->duration = 5.0;
    o->output_dt = 0.001;
    o->rtol = 1e-4;
    o->atol = 1e-5;
    o->method = STANCE_INT_DOPRI5;
}

/* the option a takes a string or a number: *str or *num set to where it goes (NULL
 * both: unknown); reproduce takes --study and none of the world or run options */
static void option_slot(options *o, const char *a, int reproduce, double *jobs,
                        const char ***str, double **num)
{
    int k;
    *str = NULL;
    *num = NULL;
    if (!strcmp(a, "--out")) *str = &o->out;
    else if (!strcmp(a, "--experiment")) *str = &o->experiment;
    else if (!strcmp(a, "--jobs")) *num = jobs;
    else if (reproduce) {
        if (!strcmp(a, "--study")) *str = &o->study;
    } else if (!strcmp(a, "--onset")) *num = &o->onset;
    else if (!strcmp(a, "--duration")) *num = &o->duration;
    else if (!strcmp(a, "--output-dt")) *num = &o->output_dt;
    else if (!strcmp(a, "--rtol")) { *num = &o->rtol; o->rtol_given = 1; }
    else if (!strcmp(a, "--atol")) { *num = &o->atol; o->atol_given = 1; }
    else
        for (k = 0; k < STANCE_SETUP_NKEY; k++)
            if (!strcmp(a, world_option[k])) {
                *str = &o->world[k];
                o->given[k] = 1;
            }
}

/* the checks of the numbers once all are read; -1 to go on, else the exit status */
static int check_numbers(options *o, double jobs, const char *who)
{
    if (!(jobs >= 0) || jobs != floor(jobs) || jobs > 1024) {
        fprintf(stderr, "%s: --jobs must be a whole number in 0..1024\n", who);
        return STANCE_EXIT_USAGE;
    }
    o->jobs = jobs > 0 ? (int)jobs : stance_cpu_count();
    if (!(o->onset >= -STANCE_EVAL_BASE_T0)) {
        fprintf(stderr, "%s: --onset must be >= 0.15 s (the baseline window)\n", who);
        return STANCE_EXIT_USAGE;
    }
    if (!(o->duration >= o->onset + STANCE_EVAL_RESP_T1)) {
        fprintf(stderr, "%s: --duration must be >= onset + 0.27 s\n", who);
        return STANCE_EXIT_USAGE;
    }
    if (!(o->output_dt >= 1e-5 && o->output_dt <= 0.01)) {
        fprintf(stderr, "%s: --output-dt must be in [1e-5, 0.01]\n", who);
        return STANCE_EXIT_USAGE;
    }
    if (!(o->rtol > 0) || !(o->atol > 0)) {
        fprintf(stderr, "%s: --rtol and --atol must be > 0\n", who);
        return STANCE_EXIT_USAGE;
    }
    return -1;
}

/* parse argv (argv[0] the command); reproduce = 1 allows no positional argument.
 * Returns -1 to go on, else the exit status. */
static int parse_options(int argc, char **argv, options *o, int reproduce)
{
    const char *who = reproduce ? "stance reproduce" : "stance evaluate";
    int i;
    double jobs = 0;
    options_default(o);
    for (i = 1; i < argc; i++)
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            if (reproduce) usage_reproduce(stdout);
            else usage_evaluate(stdout);
            return fflush(stdout) == EOF ? STANCE_EXIT_INPUT : STANCE_EXIT_OK;
        }
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char **str;
        double *num;
        if (!strcmp(a, "--quiet")) { o->quiet = 1; continue; }
        if (!strcmp(a, "--robustness")) { o->robustness = 1; continue; }
        if (!strcmp(a, "--force")) { o->force = 1; continue; }
        option_slot(o, a, reproduce, &jobs, &str, &num);
        if (!str && !num) {
            if (a[0] == '-') {
                fprintf(stderr, "%s: unknown option '%s'\n", who, a);
                return STANCE_EXIT_USAGE;
            }
            if (!reproduce && !o->study) {
                o->study = a;
                continue;
            }
            fprintf(stderr, "%s: unexpected argument '%s'\n", who, a);
            return STANCE_EXIT_USAGE;
        }
        if (i + 1 >= argc) {
            fprintf(stderr, "%s: %s needs a value\n", who, a);
            return STANCE_EXIT_USAGE;
        }
        i++;
        if (str) *str = argv[i];
        else if (stance_parse_double(argv[i], num)) {
            fprintf(stderr, "%s: %s: expected a number, got '%s'\n", who, a, argv[i]);
            return STANCE_EXIT_USAGE;
        }
    }
    if (reproduce && !o->study) o->study = stance_cli_data_get()->study;
    if (!o->study) {
        fprintf(stderr, "%s: a study folder is required (see --help)\n", who);
        return STANCE_EXIT_USAGE;
    }
    return check_numbers(o, jobs, who);
}

/* STUDY/setup.txt: the world the study's controllers were optimised under, for each
 * world option the command line left alone (a given option wins, with a note).
 * Returns -1 to go on, else the exit status. */
static int apply_setup(options *o, const char *who)
{
    char path[4096], err[STANCE_ERR_MAX];
    const char **slot[STANCE_SETUP_NKEY];
    int st, k;
    for (k = 0; k < STANCE_SETUP_NKEY; k++) slot[k] = &o->world[k];
    if (!stance_is_dir(o->study)) return -1;   /* evaluate() says what is wrong with it */
    if (snprintf(path, sizeof path, "%s/setup.txt", o->study) >= (int)sizeof path) {
        fprintf(stderr, "%s: %s: study path too long\n", who, o->study);
        return STANCE_EXIT_INPUT;
    }
    st = stance_setup_read(path, &o->setup, err, sizeof err);
    if (st < 0) {
        fprintf(stderr, "%s: %s\n", who, err);
        return STANCE_EXIT_INPUT;
    }
    if (st == 0 && stance_setup_resolve(&o->setup, path, stance_cli_data_get()->dir, err, sizeof err)) {
        fprintf(stderr, "%s: %s\n", who, err);
        return STANCE_EXIT_INPUT;
    }
    if (st == 0) {
        stance_setup_apply(&o->setup, slot, o->given, path, who, stderr);
        stance_setup_integration(&o->setup, &o->method, &o->rtol, &o->atol, 0, o->rtol_given,
                                 o->atol_given, path, who, stderr);
    }
    return -1;
}

/* the world a run uses, one line */
static void print_world(FILE *f, const options *o)
{
    const char *const *w = o->world;
    fprintf(f, "world: model %s, limits %s, contact %s, posture %s%s\n", w[STANCE_SETUP_MODEL],
            w[STANCE_SETUP_LIMITS] ? w[STANCE_SETUP_LIMITS] : "(the model folder's)",
            w[STANCE_SETUP_CONTACT], w[STANCE_SETUP_POSTURE],
            o->setup.has[0] || o->setup.has[1] || o->setup.has[2] || o->setup.has[3]
                ? " (study setup.txt)" : "");
}

/* ------------------------------------------------------------ the evaluation */

/* the study folder's u_ff, and the --experiment file. 0, or -1 after saying why */
static int load_study(const options *o, stance_eval_results *R, const char *who)
{
    char err[STANCE_ERR_MAX];
    if (!stance_is_dir(o->study)) {
        fprintf(stderr, "%s: %s: not a folder\n", who, o->study);
        return -1;
    }
    if (stance_study_list(o->study, &R->S, err, sizeof err)) {
        fprintf(stderr, "%s: %s\n", who, err);
        return -1;
    }
    if (!R->S.nuff) {
        fprintf(stderr, "%s: %s has no controllers (no %s/<u_ff>/<deg>/best.txt; layout: "
                        "scripts/merge_study.sh)\n", who, o->study, o->study);
        return -1;
    }
    if (o->experiment) {
        if (stance_experiment_load(o->experiment, &R->ex, err, sizeof err)) {
            fprintf(stderr, "%s: %s\n", who, err);
            return -1;
        }
        R->have_exp = 1;
    }
    return 0;
}

/* the first file of an evaluation that dir holds, NULL if none */
static const char *holds_results(const char *dir)
{
    static const char *const name[] = { "responses.csv", "runs.csv", "table1.txt", "table2.txt",
                                        "fig6a.svg", "stance.svg" };
    char path[4200];
    size_t k;
    for (k = 0; k < sizeof name / sizeof name[0]; k++) {
        snprintf(path, sizeof path, "%s/%s", dir, name[k]);
        if (stance_is_file(path)) return name[k];
    }
    return NULL;
}

/* the runs' settings and the model's muscles and ankles; the study's controllers, the
 * u_ff sorted by ||u_ff||², and a run for each; and the output folder (no point in
 * running what cannot be written). 0, or -1 after saying why */
static int prepare(const options *o, const stance_world *w, stance_eval_results *R,
                   stance_study_runs *E, const char *who)
{
    char err[STANCE_ERR_MAX];
    stance_sim_settings st;
    const char *held = o->force ? NULL : holds_results(o->out);
    if (held) {
        fprintf(stderr, "%s: --out %s: the folder already holds results (%s); give --force to "
                "replace them\n", who, o->out, held);
        return -1;
    }
    stance_sim_settings_default(&st);
    st.perturbed = 1;
    st.onset = o->onset;
    st.duration = o->duration;
    st.output_dt = o->output_dt;
    st.method = o->method;
    st.rtol = o->rtol;
    st.atol = o->atol;
    if (stance_study_runs_init(E, w, &st, o->robustness, err, sizeof err)
        || stance_study_sort(o->study, w->m, &R->S, err, sizeof err)
        || stance_study_load(o->study, w->m, &R->S, o->quiet ? NULL : stderr, err, sizeof err)
        || stance_study_runs_alloc(E, &R->S, err, sizeof err)
        || stance_mkdirs(o->out, err, sizeof err)) {
        fprintf(stderr, "%s: %s\n", who, err);
        return -1;
    }
    return 0;
}

/* the runs on --jobs threads; a run that failed is an error, a direction without a
 * controller and a run that ended before the response window are notes. 0, or -1
 * after saying why */
static int run(const options *o, const stance_eval_results *R, stance_study_runs *E,
               const char *who)
{
    char err[STANCE_ERR_MAX];
    const int nrun = stance_study_runs_count(E);
    if (!o->quiet)
        fprintf(stderr, "%s: %d u_ff, %d simulations of %g s (onset %g s) on %d thread%s\n", who,
                R->S.nuff, nrun, o->duration, o->onset, o->jobs, o->jobs == 1 ? "" : "s");
    if (stance_study_runs_run(E, o->jobs, o->quiet ? NULL : stderr, err, sizeof err)
        || stance_study_runs_failed(E, err, sizeof err)) {
        fprintf(stderr, "%s: %s\n", who, err);
        return -1;
    }
    if (!o->quiet) stance_study_runs_notes(E, stderr, who);
    return 0;
}

/* the tables and figures in --out. 0, or -1 (a write failed, said) */
static int write_results(const options *o, const stance_eval_results *R, const char *who)
{
    stance_outdir od;
    od.dir = o->out;
    od.bad = 0;
    stance_eval_write_tables(&od, R);
    stance_eval_write_figures(&od, R);
    if (od.bad) return -1;
    if (!R->have_exp)
        fprintf(stderr, "%s: no --experiment file: cosine similarities (Table 1, the similarity "
                        "column of Fig 6B) not computed. The human EMG tuning curves of Henry et al. "
                        "1998 are not shipped; give your own vectors (params/experiment/README.md).\n", who);
    return 0;
}

/* the whole evaluation into R and the files of o->out; returns an exit status */
static int evaluate(const options *o, stance_eval_results *R, const char *who)
{
    char err[STANCE_ERR_MAX];
    const char *const *wo = o->world;
    stance_world *w;
    stance_study_runs E;
    int status = STANCE_EXIT_INPUT;

    memset(R, 0, sizeof *R);
    memset(&E, 0, sizeof E);
    if (load_study(o, R, who)) return STANCE_EXIT_INPUT;
    w = stance_world_load(wo[STANCE_SETUP_MODEL], wo[STANCE_SETUP_LIMITS], wo[STANCE_SETUP_CONTACT],
                          wo[STANCE_SETUP_POSTURE], err, sizeof err);
    if (!w) {
        fprintf(stderr, "%s: %s\n", who, err);
        return STANCE_EXIT_INPUT;
    }
    if (!prepare(o, w, R, &E, who) && !run(o, R, &E, who)) {
        if (stance_eval_results_compute(R, &E)) fprintf(stderr, "%s: out of memory\n", who);
        else if (!write_results(o, R, who)) status = STANCE_EXIT_OK;
    }
    stance_study_runs_free(&E);
    stance_study_free(&R->S);
    stance_world_free(w);
    return status;
}

/* the text tables on stdout (beside the paper's for reproduce) */
static int print_all(const stance_eval_results *R, int beside_paper)
{
    stance_eval_print_tables(stdout, R, beside_paper);
    if (fflush(stdout) == EOF || ferror(stdout)) {
        fprintf(stderr, "stance: writing to stdout failed\n");
        return STANCE_EXIT_INPUT;
    }
    return STANCE_EXIT_OK;
}

int stance_cmd_evaluate(int argc, char **argv)
{
    options o;
    stance_eval_results *R;
    int st = parse_options(argc, argv, &o, 0);
    if (st >= 0) return st;
    R = calloc(1, sizeof *R);
    if (!R) {
        fprintf(stderr, "stance evaluate: out of memory\n");
        return STANCE_EXIT_INPUT;
    }
    st = apply_setup(&o, "stance evaluate");
    if (st >= 0) {
        free(R);
        return st;
    }
    if (!o.quiet) print_world(stderr, &o);
    st = evaluate(&o, R, "stance evaluate");
    if (st == STANCE_EXIT_OK) st = print_all(R, 0);
    free(R);
    return st;
}

int stance_cmd_reproduce(int argc, char **argv)
{
    const char *default_exp = stance_cli_data_get()->experiment;
    options o;
    stance_eval_results *R;
    int st = parse_options(argc, argv, &o, 1);
    if (st >= 0) return st;
    if (!stance_is_dir(o.study) || !stance_study_has_controllers(o.study)) {
        fprintf(stderr, "stance reproduce: %s/ has no controllers yet (no %s/<u_ff>/<deg>/best.txt): "
                        "run the parameter search first (README.md, \"Running a study\"). Nothing "
                        "to compare with the paper.\n", o.study, o.study);
        return STANCE_EXIT_INPUT;
    }
    if (!o.experiment && stance_is_file(default_exp)) o.experiment = default_exp;
    st = apply_setup(&o, "stance reproduce");
    if (st >= 0) return st;
    R = calloc(1, sizeof *R);
    if (!R) {
        fprintf(stderr, "stance reproduce: out of memory\n");
        return STANCE_EXIT_INPUT;
    }
    st = evaluate(&o, R, "stance reproduce");
    if (st == STANCE_EXIT_OK) {
        printf("Reproduction of Kaminishi et al. (2019), PLoS ONE 14(3): e0212613, from %s/ "
               "(files in %s/)\n", o.study, o.out);
        print_world(stdout, &o);
        printf("\n");
        st = print_all(R, 1);
    }
    free(R);
    return st;
}
