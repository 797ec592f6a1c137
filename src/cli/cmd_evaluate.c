/* stance evaluate / stance reproduce — the paper's measures, tables and figures from a
 * study folder in the layout of scripts/merge_study.sh: STUDY/<u_ff name>/<deg>/best.txt
 * (a controller file, `simulate --controller` format, with its groups.txt beside it),
 * deg = 0, 30, ..., 330 written without padding; a <deg>/MIRROR file marks a direction
 * the merge script filled with the controller of its mirror 180° − deg.
 *
 * evaluate: loads every controller, derives any direction still missing whose mirror
 * 180° − θ exists (stance_controller_mirror: right and left muscles swapped), sorts
 * the u_ff by ||u_ff||² (by muscle type, stance_uff_by_type), runs the 12 perturbed
 * simulations of each u_ff in parallel (POSIX threads; one stance_sim and stance_run
 * per job, results stored by job index, so the output does not depend on the number
 * of threads), records what the measures need (include/stance/evaluate/evaluate.h) and writes
 * into --out:
 *   runs.csv             one row per simulation: u_ff, direction, source, stood, t_fall...
 *   responses.csv        Eq 13 per u_ff, direction and muscle: baseline, integrated
 *                        activation, radar value
 *   table1.txt/.csv      Table 1 (only with --experiment)
 *   fig6b.txt/.csv       per muscle and u_ff: similarity (with --experiment), direction
 *                        of maximal response, resultant direction and its half-plane,
 *                        beside the published statements
 *   table2.txt/.csv      Table 2: K, B, I, C, relative stiffness per u_ff
 *   fig5.csv             the Fig 5 means and s.d.s
 *   fig3b.svg fig5.svg fig6a.svg stance.svg
 * Every file is written atomically; every SVG is parsed back by our XML reader before
 * the command reports success.
 *
 * reproduce: evaluate on params/study/ and print the tables beside the paper's. */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "stance/base/file.h"
#include "stance/base/consts.h"
#include "cli/cmd.h"
#include "stance/control/controller.h"
#include "stance/evaluate/evaluate.h"
#include "stance/model/model.h"
#include "stance/base/pool.h"
#include "stance/search/uff_stage.h"
#include "stance/sim/world.h"
#include "stance/sim/setup.h"
#include "stance/sim/sim.h"
#include "stance/evaluate/svg.h"
#include "io/xml.h"

#define NDIR STANCE_EVAL_NDIR
#define NMUS STANCE_EVAL_NMUSCLE
#define NGAIN (2 * STANCE_NGROUP)
#define MAX_UFF 64                  /* u_ff folders in a study                       */
#define PATH_LEN 4096
#define NFIG5 7                     /* directions 270 ... 90 of Fig 5               */
#define K270 9                      /* index of 270° among the 12                    */

static const int fig5_dir[NFIG5] = { 9, 10, 11, 0, 1, 2, 3 };   /* 270 300 330 0 30 60 90 */

enum { SRC_NONE = 0, SRC_FILE, SRC_MERGED_MIRROR, SRC_MIRROR };
/* file: an optimised controller; merged-mirror: a file scripts/merge_study.sh copied
 * from the mirror direction (MIRROR marker); mirror: derived here */
static const char *const src_name[4] = { "none", "file", "merged-mirror", "mirror" };

/* the published statements on directions of maximal response (Kaminishi et al. 2019,
 * "Results of evaluation" and "Directional features...", quoting Henry et al. 1998) */
static const char *const published[NMUS] = {
    "human: maximal at 30 deg, silent for backward and leftward translations; "
    "paper's simulation: maximal at 90 deg, not activated by backward translations",
    "human: maximal at 0 deg (rightward); RFM and TFL respond most to lateral translations; "
    "paper's simulation: maximal at 270-300 deg (backward)",
    "human: RFM and TFL respond most to lateral translations",
    "(no statement in the paper)",
    "(no statement in the paper)",
    "(no statement in the paper)"
};

/* the paper's numbers, typed from Kaminishi et al. 2019, PLoS ONE 14(3): e0212613 */
static const double paper_t1_sim[NMUS] = { 0.698, 0.261, 0.871, 0.559, 0.929, 0.627 };
static const double paper_t1_rmean[NMUS] = { 1.40e-3, 1.70e-3, -2.91e-4, 1.31e-5, 1.64e-4, -3.94e-4 };
static const double paper_t1_rsd[NMUS] = { 0.288, 0.289, 0.290, 0.289, 0.290, 0.289 };
static const double paper_t1_cdf[NMUS] = { 0.992, 0.815, 0.999, 0.973, 0.999, 0.985 };
#define PAPER_T2_N 6
static const double paper_t2[PAPER_T2_N][6] = {   /* ||u_ff||², K, B, I, C, relative */
    { 2.01, 1.17, 0.0508, 2.17e-3, -9.64, 0.208 },
    { 2.98, 1.42, 0.0921, -1.34e-3, 2.10, 0.252 },
    { 4.02, 2.40, 0.146, 1.75e-4, -1.06, 0.425 },
    { 4.97, 3.73, 0.121, -2.49e-4, -5.25, 0.662 },
    { 5.95, 3.55, 0.142, -4.85e-4, -4.74, 0.631 },
    { 6.39, 4.55, 0.134, -7.86e-4, -9.45, 0.808 },
};

/* ------------------------------------------------------------ options */

typedef struct {
    const char *study, *out, *experiment, *model, *limits, *contact, *posture;
    double onset, duration, output_dt, rtol, atol;
    int jobs, quiet, robustness;
    int given[STANCE_SETUP_NKEY];  /* --model, --limits, --contact, --posture given      */
    stance_setup setup;            /* STUDY/setup.txt, if there is one                  */
} options;

static void usage_evaluate(FILE *f)
{
    fprintf(f,
        "usage: stance evaluate STUDY_DIR [--out DIR] [--jobs N] [--experiment FILE]\n"
        "                       [--onset S] [--duration S] [--output-dt S] [--rtol X] [--atol X]\n"
        "                       [--model DIR] [--limits FILE] [--contact DIR] [--posture FILE] [--robustness]\n"
        "                       [--quiet]\n\n"
        "The evaluation of Kaminishi et al. (2019) on a study folder in the layout of\n"
        "scripts/merge_study.sh: STUDY_DIR/<u_ff name>/<deg>/best.txt, one controller file\n"
        "per u_ff and direction deg = 0, 30, ..., 330; a missing direction is derived from\n"
        "its mirror 180 - deg by swapping the sides of the controller. The u_ff are sorted\n"
        "by ||u_ff||^2. Runs the 12 perturbed simulations of every u_ff in parallel and\n"
        "writes into DIR (default: evaluation):\n"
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
        "  --rtol X, --atol X  integrator tolerances (default 1e-4, 1e-5)\n"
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
        "  --quiet             no progress on stderr\n\n"
        "exit status: 0 success, 1 bad input or write error, 2 usage error\n");
}

static void usage_reproduce(FILE *f)
{
    fprintf(f,
        "usage: stance reproduce [--study DIR] [--out DIR] [--jobs N] [--experiment FILE]\n"
        "                        [--robustness] [--quiet]\n\n"
        "Runs `stance evaluate params/study` (or --study DIR, e.g. params/study/zero-delay:\n"
        "the study we can run today; default --out evaluation; --experiment\n"
        "defaults to params/experiment/henry1998.txt if that file exists) and prints our\n"
        "Table 1, Fig 6B and Table 2 beside the values printed in Kaminishi et al. (2019),\n"
        "PLoS ONE 14(3): e0212613 (Tables 1 and 2, Fig 6B). If params/study/ holds no\n"
        "controllers yet it says so and exits 1: nothing is compared with numbers that were\n"
        "not computed. --robustness: as stance evaluate. The world (model, limits,\n"
        "contact, posture) is STUDY/setup.txt's if there is one (see stance evaluate\n"
        "--help), else the defaults; the output's first lines name it.\n\n"
        "exit status: 0 success, 1 no study / bad input / write error, 2 usage error\n");
}

static int parse_num(const char *who, const char *opt, const char *s, double *v)
{
    char *end;
    errno = 0;
    *v = strtod(s, &end);
    if (end == s || *end || errno == ERANGE || !isfinite(*v)) {
        fprintf(stderr, "%s: %s: expected a number, got '%s'\n", who, opt, s);
        return -1;
    }
    return 0;
}

/* note which of the world's options (model, limits, contact, posture) the command line set */
static void world_slots(options *o, const char **slot[STANCE_SETUP_NKEY])
{
    slot[STANCE_SETUP_MODEL] = &o->model;
    slot[STANCE_SETUP_LIMITS] = &o->limits;
    slot[STANCE_SETUP_CONTACT] = &o->contact;
    slot[STANCE_SETUP_POSTURE] = &o->posture;
}

static void mark_world_option(options *o, const char **str)
{
    const char **slot[STANCE_SETUP_NKEY];
    world_slots(o, slot);
    stance_setup_mark_given(slot, o->given, str);
}

/* parse argv (argv[0] the command); reproduce = 1 allows no positional argument.
 * Returns -1 to go on, else the exit status. */
static int parse_options(int argc, char **argv, options *o, int reproduce)
{
    const char *who = reproduce ? "stance reproduce" : "stance evaluate";
    int i;
    double jobs = 0;
    memset(o, 0, sizeof *o);
    o->out = "evaluation";
    o->model = "params/model/gait2392_70";
    o->contact = "params/contact";
    o->posture = "params/posture/quiet_stance.txt";
    o->onset = 0.5;
    o->duration = 5.0;
    o->output_dt = 0.001;
    o->rtol = 1e-4;
    o->atol = 1e-5;
    for (i = 1; i < argc; i++)
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            if (reproduce) usage_reproduce(stdout);
            else usage_evaluate(stdout);
            return fflush(stdout) == EOF ? STANCE_EXIT_INPUT : STANCE_EXIT_OK;
        }
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char **str = NULL;
        double *num = NULL;
        if (!strcmp(a, "--quiet")) { o->quiet = 1; continue; }
        if (!strcmp(a, "--robustness")) { o->robustness = 1; continue; }
        if (!strcmp(a, "--out")) str = &o->out;
        else if (!strcmp(a, "--experiment")) str = &o->experiment;
        else if (reproduce && !strcmp(a, "--study")) str = &o->study;
        else if (!reproduce && !strcmp(a, "--model")) str = &o->model;
        else if (!reproduce && !strcmp(a, "--limits")) str = &o->limits;
        else if (!reproduce && !strcmp(a, "--contact")) str = &o->contact;
        else if (!reproduce && !strcmp(a, "--posture")) str = &o->posture;
        else if (!strcmp(a, "--jobs")) num = &jobs;
        else if (!reproduce && !strcmp(a, "--onset")) num = &o->onset;
        else if (!reproduce && !strcmp(a, "--duration")) num = &o->duration;
        else if (!reproduce && !strcmp(a, "--output-dt")) num = &o->output_dt;
        else if (!reproduce && !strcmp(a, "--rtol")) num = &o->rtol;
        else if (!reproduce && !strcmp(a, "--atol")) num = &o->atol;
        else if (a[0] == '-') {
            fprintf(stderr, "%s: unknown option '%s'\n", who, a);
            return STANCE_EXIT_USAGE;
        } else if (!reproduce && !o->study) {
            o->study = a;
            continue;
        } else {
            fprintf(stderr, "%s: unexpected argument '%s'\n", who, a);
            return STANCE_EXIT_USAGE;
        }
        if (i + 1 >= argc) {
            fprintf(stderr, "%s: %s needs a value\n", who, a);
            return STANCE_EXIT_USAGE;
        }
        i++;
        if (str) *str = argv[i];
        else if (parse_num(who, a, argv[i], num)) return STANCE_EXIT_USAGE;
        mark_world_option(o, str);
    }
    if (reproduce && !o->study) o->study = "params/study";
    if (!o->study) {
        fprintf(stderr, "%s: a study folder is required (see --help)\n", who);
        return STANCE_EXIT_USAGE;
    }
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

/* ------------------------------------------------------------ experiment file */

typedef struct {
    int    have[NMUS];
    double v[NMUS][NDIR];          /* raw values, direction order 0, 30, ..., 330 */
    char   source[512];
} experiment;

static int fail_at(char *err, size_t len, const char *path, int line, const char *what)
{
    snprintf(err, len, "%s:%d: %s", path, line, what);
    return -1;
}

/* read an experiment file (params/experiment/README.md); 0, or -1 with a message */
static int experiment_load(const char *path, experiment *e, char *err, size_t errlen)
{
    FILE *f = fopen(path, "r");
    char line[4096];
    int ln = 0, order[NDIR], have_order = 0, k, nmus = 0;
    memset(e, 0, sizeof *e);
    if (!f) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    while (fgets(line, sizeof line, f)) {
        char *p = line, *tok, *save = NULL, *hash;
        ln++;
        if (!strchr(line, '\n') && !feof(f)) { fclose(f); return fail_at(err, errlen, path, ln, "line too long"); }
        hash = strchr(p, '#');
        if (hash) *hash = '\0';
        tok = strtok_r(p, " \t\r\n", &save);
        if (!tok) continue;
        if (!strcmp(tok, "source")) {
            char *rest = strtok_r(NULL, "\r\n", &save);
            snprintf(e->source, sizeof e->source, "%s", rest ? rest : "");
            continue;
        }
        if (!strcmp(tok, "directions")) {
            int seen[NDIR] = { 0 };
            if (have_order) { fclose(f); return fail_at(err, errlen, path, ln, "a second 'directions' line"); }
            for (k = 0; k < NDIR; k++) {
                char *t = strtok_r(NULL, " \t\r\n", &save), *end;
                double d;
                int idx;
                if (!t) { fclose(f); return fail_at(err, errlen, path, ln, "expected 12 directions (0 30 ... 330 in any order)"); }
                d = strtod(t, &end);
                idx = (int)floor(d / STANCE_EVAL_DIR_STEP + 0.5);
                if (*end || d != idx * STANCE_EVAL_DIR_STEP || idx < 0 || idx >= NDIR || seen[idx]) {
                    fclose(f);
                    return fail_at(err, errlen, path, ln, "each direction must be one of 0, 30, ..., 330, once");
                }
                seen[idx] = 1;
                order[k] = idx;
            }
            if (strtok_r(NULL, " \t\r\n", &save)) { fclose(f); return fail_at(err, errlen, path, ln, "more than 12 directions"); }
            have_order = 1;
            continue;
        }
        {
            int mi = stance_eval_muscle_index(tok);
            if (mi < 0) { fclose(f); return fail_at(err, errlen, path, ln, "expected 'source', 'directions' or a muscle (ESP RFM TFL TIB SOL MGS)"); }
            if (!have_order) { fclose(f); return fail_at(err, errlen, path, ln, "the 'directions' line must come before the values"); }
            if (e->have[mi]) { fclose(f); return fail_at(err, errlen, path, ln, "muscle given twice"); }
            for (k = 0; k < NDIR; k++) {
                char *t = strtok_r(NULL, " \t\r\n", &save), *end;
                double v;
                if (!t) { fclose(f); return fail_at(err, errlen, path, ln, "expected 12 values"); }
                errno = 0;
                v = strtod(t, &end);
                if (*end || errno == ERANGE || !isfinite(v)) { fclose(f); return fail_at(err, errlen, path, ln, "expected a finite number"); }
                e->v[mi][order[k]] = v;
            }
            if (strtok_r(NULL, " \t\r\n", &save)) { fclose(f); return fail_at(err, errlen, path, ln, "more than 12 values"); }
            {
                double tmp[NDIR];
                if (stance_eval_normalize_max(NDIR, e->v[mi], tmp)) {
                    fclose(f);
                    return fail_at(err, errlen, path, ln, "no value is > 0: the vector cannot be normalised");
                }
            }
            e->have[mi] = 1;
            nmus++;
        }
    }
    fclose(f);
    if (!nmus) {
        snprintf(err, errlen, "%s: no muscle lines", path);
        return -1;
    }
    return 0;
}

/* ------------------------------------------------------------ study and jobs */

typedef struct eval_ctx eval_ctx;

/* the --robustness variants of a run: the direction + 1 deg, half the tolerances, no
 * translation, a third of its amplitude, the same run carried on past the horizon it
 * was optimised for (ROB_LONG_FACTOR x the duration), and all 22 gains (KP and KD)
 * times 1 + ROB_GAIN_STEP and times 1 - ROB_GAIN_STEP */
enum { ROB_DIR, ROB_TOL, ROB_STILL, ROB_SMALL, ROB_LONG, ROB_GAIN_UP, ROB_GAIN_DOWN, NROB };
#define ROB_LONG_FACTOR 4.0
#define ROB_GAIN_STEP 0.001

typedef struct {
    const eval_ctx *E;
    int uff, dir;                  /* indices                                         */
    int source;                    /* SRC_*                                           */
    stance_controller *ctl;        /* heap                                            */
    /* recorded */
    int cap, n;                    /* response window samples                         */
    double *t, *act;               /* n, n x NMUS                                     */
    int passive;                   /* the 270° run: Eq 18 samples                     */
    int pcap, np;
    double *pt, *pth, *pdth, *pddth, *ptq;   /* np, np x 2 (right, left)              */
    int have_h;
    double mass, h;
    /* result */
    int ran, status;
    stance_result res;
    int rob_ran;                   /* the robustness variants ran (--robustness)      */
    stance_result rob[NROB];       /* the ROB_* variants                              */
    char err[256];
} job;

struct eval_ctx {
    const options *o;
    const stance_world *w;
    stance_sim_settings st;
    int mus[NMUS];                 /* model index of the six muscles                  */
    int ankle_c[2], ankle_dof[2];  /* right, left                                     */
    const char (*uff_name)[256];   /* the study's u_ff folder names                   */
    job *jobs;
    int njob, next, ndone;
    pthread_mutex_t lock;
};

typedef struct {
    int nuff;
    char name[MAX_UFF][256];
    double norm2[MAX_UFF];         /* ||u_ff||² by type                               */
} study;

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

static int is_file(const char *p)
{
    struct stat sb;
    return stat(p, &sb) == 0 && S_ISREG(sb.st_mode);
}

static int is_dir(const char *p)
{
    struct stat sb;
    return stat(p, &sb) == 0 && S_ISDIR(sb.st_mode);
}

/* STUDY/setup.txt: the world the study's controllers were optimised under, for each
 * world option the command line left alone (a given option wins, with a note).
 * Returns -1 to go on, else the exit status. */
static int apply_setup(options *o, const char *who)
{
    char path[4096], err[STANCE_ERR_MAX];
    const char **slot[STANCE_SETUP_NKEY];
    int st;
    world_slots(o, slot);
    if (!is_dir(o->study)) return -1;      /* evaluate() says what is wrong with it */
    if (snprintf(path, sizeof path, "%s/setup.txt", o->study) >= (int)sizeof path) {
        fprintf(stderr, "%s: %s: study path too long\n", who, o->study);
        return STANCE_EXIT_INPUT;
    }
    st = stance_setup_read(path, &o->setup, err, sizeof err);
    if (st < 0) {
        fprintf(stderr, "%s: %s\n", who, err);
        return STANCE_EXIT_INPUT;
    }
    if (st == 0) stance_setup_apply(&o->setup, slot, o->given, path, who, stderr);
    return -1;
}

/* the world a run uses, one line */
static void print_world(FILE *f, const options *o)
{
    fprintf(f, "world: model %s, limits %s, contact %s, posture %s%s\n", o->model,
            o->limits ? o->limits : "(the model folder's)", o->contact, o->posture,
            o->setup.has[0] || o->setup.has[1] || o->setup.has[2] || o->setup.has[3]
                ? " (study setup.txt)" : "");
}

static void dir_file(char *buf, size_t len, const char *study_dir, const char *uff, int k)
{
    snprintf(buf, len, "%s/%s/%d/best.txt", study_dir, uff, 30 * k);
}

/* does folder STUDY/NAME hold a controller for some direction */
static int uff_has_controller(const char *study_dir, const char *name)
{
    char p[PATH_LEN];
    int k;
    for (k = 0; k < NDIR; k++) {
        dir_file(p, sizeof p, study_dir, name, k);
        if (is_file(p)) return 1;
    }
    return 0;
}

/* the u_ff folders of the study (sub-folders holding a <deg>/best.txt), sorted by name;
 * -1 with a message if unreadable */
static int list_uff(const char *dir, study *S, char *err, size_t errlen)
{
    DIR *d = opendir(dir);
    struct dirent *de;
    char *names[MAX_UFF];
    int n = 0, k;
    if (!d) {
        snprintf(err, errlen, "%s: cannot open the study folder: %s", dir, strerror(errno));
        return -1;
    }
    while ((de = readdir(d))) {
        char p[PATH_LEN];
        if (de->d_name[0] == '.' || strlen(de->d_name) >= sizeof S->name[0]) continue;
        snprintf(p, sizeof p, "%s/%s", dir, de->d_name);
        if (!is_dir(p) || !uff_has_controller(dir, de->d_name)) continue;
        if (n >= MAX_UFF) {
            snprintf(err, errlen, "%s: more than %d u_ff folders", dir, MAX_UFF);
            for (k = 0; k < n; k++) free(names[k]);
            closedir(d);
            return -1;
        }
        names[n] = malloc(strlen(de->d_name) + 1);
        if (!names[n]) break;
        strcpy(names[n], de->d_name);
        n++;
    }
    closedir(d);
    qsort(names, (size_t)n, sizeof names[0], cmp_str);
    for (k = 0; k < n; k++) {
        snprintf(S->name[k], sizeof S->name[k], "%s", names[k]);
        free(names[k]);
    }
    S->nuff = n;
    return 0;
}

/* does the study have at least one controller file */
static int study_has_controllers(const char *study_dir)
{
    study *S = calloc(1, sizeof *S);
    char err[256];
    int found = 0;
    if (!S) return 0;
    if (list_uff(study_dir, S, err, sizeof err) == 0) found = S->nuff > 0;
    free(S);
    return found;
}

/* order the study's u_ff by ||u_ff||² of their first controller (ties: name) */
static int sort_by_norm(const char *study_dir, const stance_model *m, study *S, char *err,
                        size_t errlen)
{
    stance_controller *c = malloc(sizeof *c);
    double tmp[STANCE_MAX_MTU];
    int u, k, i;
    if (!c) { snprintf(err, errlen, "out of memory"); return -1; }
    for (u = 0; u < S->nuff; u++) {
        char p[PATH_LEN];
        S->norm2[u] = NAN;
        for (k = 0; k < NDIR; k++) {
            dir_file(p, sizeof p, study_dir, S->name[u], k);
            if (!is_file(p)) continue;
            if (stance_controller_load(p, m, c, err, errlen)) { free(c); return -1; }
            S->norm2[u] = stance_uff_by_type(m, c->uff, tmp);
            break;
        }
    }
    free(c);
    /* insertion sort (a handful of entries) */
    for (i = 1; i < S->nuff; i++) {
        char nm[256];
        double v = S->norm2[i];
        int j = i;
        memcpy(nm, S->name[i], sizeof nm);
        while (j > 0 && (S->norm2[j - 1] > v || (S->norm2[j - 1] == v && strcmp(S->name[j - 1], nm) > 0))) {
            memcpy(S->name[j], S->name[j - 1], sizeof nm);
            S->norm2[j] = S->norm2[j - 1];
            j--;
        }
        memcpy(S->name[j], nm, sizeof nm);
        S->norm2[j] = v;
    }
    return 0;
}

/* the recorder of every run */
static int record(void *ctx, const stance_run *r)
{
    job *J = ctx;
    const eval_ctx *E = J->E;
    const stance_sim *s = r->s;
    const stance_model *m = s->m;
    const int nq = m->nq;
    const double t = r->t, on = E->o->onset, dt = E->o->output_dt;
    int k, side;
    if (t >= on + STANCE_EVAL_BASE_T0 - 1.5 * dt && t <= on + STANCE_EVAL_RESP_T1 + 1.5 * dt
        && J->n < J->cap) {
        J->t[J->n] = t;
        for (k = 0; k < NMUS; k++) J->act[J->n * NMUS + k] = r->y[2 * nq + E->mus[k]];
        J->n++;
    }
    if (!J->passive || t < on - 1e-9) return 0;
    if (!J->have_h) {
        J->have_h = stance_eval_above_ankle(m, r->d, &J->mass, &J->h) == 0;
    }
    if (t <= on + STANCE_EVAL_PASSIVE_T1 + 1e-9 && J->np < J->pcap) {
        const int i0 = J->np;
        J->pt[i0] = t;
        for (side = 0; side < 2; side++) {
            double f0[STANCE_MAX_MTU], aff[STANCE_MAX_MTU], fl[STANCE_MAX_MTU], fv[STANCE_MAX_MTU];
            double fpe[STANCE_MAX_MTU], arm[STANCE_MAX_MTU];
            const int dof = E->ankle_dof[side];
            int i;
            for (i = 0; i < m->nmtu; i++) {
                double a = stance_path_moment_arm(m, r->d, i, E->ankle_c[side]);
                f0[i] = s->mus[i].fmax;
                aff[i] = stance_eval_ff_activation(s->ctl.uff[i], s->mus[i].a_min);
                fl[i] = r->mo[i].fl;
                fv[i] = r->mo[i].fv;
                fpe[i] = r->mo[i].fpe;
                arm[i] = isfinite(a) ? a : 0.0;
            }
            J->pth[2 * i0 + side] = r->y[dof];
            J->pdth[2 * i0 + side] = r->y[nq + dof];
            J->pddth[2 * i0 + side] = r->dydt[nq + dof];
            J->ptq[2 * i0 + side] = stance_eval_passive_torque(m->nmtu, f0, aff, fl, fv, fpe, arm);
        }
        J->np++;
    }
    return 0;
}

/* one run of ctl under settings st, recorded by rec (may be NULL): the run's status
 * (stance_run_simulate), or RUN_NOT_MADE with a message when the sim or the run cannot
 * be made */
#define RUN_NOT_MADE (-100)
static int run_once(const eval_ctx *E, const stance_controller *ctl, const stance_sim_settings *st,
                    stance_record_fn rec, void *ctx, stance_result *res, char *err, size_t len)
{
    stance_sim *sim = stance_world_sim(E->w, ctl, st, err, len);
    stance_run *r = sim ? stance_run_create(sim) : NULL;
    int status;
    if (!r) {
        if (sim) snprintf(err, len, "out of memory");
        free(sim);
        return RUN_NOT_MADE;
    }
    r->record = rec;
    r->record_ctx = ctx;
    stance_run_reset(r);
    status = stance_run_simulate(r, res);
    stance_run_free(r);
    free(sim);
    return status;
}

/* ctl with every group's KP and KD times f */
static void scale_gains(const stance_controller *ctl, double f, stance_controller *out)
{
    int g;
    *out = *ctl;
    for (g = 0; g < STANCE_NGROUP; g++) {
        out->kp[g] *= f;
        out->kd[g] *= f;
    }
}

/* --robustness: the same controller, unrecorded, with the direction + 1 deg, with half
 * the tolerances, without the perturbation, with a third of its amplitude, run on to
 * ROB_LONG_FACTOR x the duration, and with its gains ROB_GAIN_STEP up and down (if one
 * cannot be made the variants stay "not run") */
static void run_variants(job *J)
{
    stance_controller scaled;
    int v;
    for (v = 0; v < NROB; v++) {
        stance_sim_settings st = J->E->st;
        const stance_controller *ctl = J->ctl;
        char err[256];
        st.direction_deg = STANCE_EVAL_DIR_STEP * J->dir + (v == ROB_DIR ? 1.0 : 0.0);
        if (v == ROB_TOL) {
            st.rtol *= 0.5;
            st.atol *= 0.5;
        }
        if (v == ROB_STILL) st.perturbed = 0;
        if (v == ROB_SMALL) st.amplitude /= 3.0;
        if (v == ROB_LONG) st.duration *= ROB_LONG_FACTOR;
        if (v == ROB_GAIN_UP || v == ROB_GAIN_DOWN) {
            scale_gains(J->ctl, v == ROB_GAIN_UP ? 1.0 + ROB_GAIN_STEP : 1.0 - ROB_GAIN_STEP, &scaled);
            ctl = &scaled;
        }
        if (run_once(J->E, ctl, &st, NULL, NULL, &J->rob[v], err, sizeof err) == RUN_NOT_MADE)
            return;
    }
    J->rob_ran = 1;
}

static void run_job(job *J)
{
    stance_sim_settings st = J->E->st;
    st.direction_deg = STANCE_EVAL_DIR_STEP * J->dir;
    J->status = run_once(J->E, J->ctl, &st, record, J, &J->res, J->err, sizeof J->err);
    if (J->status == RUN_NOT_MADE) {
        J->status = -1;
        return;
    }
    if (J->status) snprintf(J->err, sizeof J->err, "recording failed");
    J->ran = 1;
    if (J->E->o->robustness && !J->status) run_variants(J);
}

static void *worker(void *arg)
{
    eval_ctx *E = arg;
    for (;;) {
        job *J;
        int k;
        pthread_mutex_lock(&E->lock);
        while (E->next < E->njob && E->jobs[E->next].source == SRC_NONE) E->next++;
        k = E->next < E->njob ? E->next++ : -1;
        pthread_mutex_unlock(&E->lock);
        if (k < 0) break;
        J = &E->jobs[k];
        run_job(J);
        pthread_mutex_lock(&E->lock);
        E->ndone++;
        if (!E->o->quiet)
            fprintf(stderr, "stance evaluate: %d runs done (%s %3d deg: %s%s)\n", E->ndone,
                    E->uff_name[J->uff], 30 * J->dir,
                    J->status ? "error" : J->res.blowup ? "blow-up" : J->res.stood ? "stood" : "fell",
                    J->source == SRC_MIRROR ? ", mirrored here" :
                    J->source == SRC_MERGED_MIRROR ? ", merged mirror" : "");
        pthread_mutex_unlock(&E->lock);
    }
    return NULL;
}

/* ------------------------------------------------------------ results */

typedef struct {
    study S;
    int have_exp;
    experiment ex;
    double ia[MAX_UFF][NDIR][NMUS], base[MAX_UFF][NDIR][NMUS];
    double radar[MAX_UFF][NMUS][NDIR];     /* NaN: no complete vector                */
    double exp_radar[NMUS][NDIR];          /* NaN row: no experimental vector         */
    double simil[MAX_UFF][NMUS];
    int    maxdir[MAX_UFF][NMUS];          /* degrees, -1 none                        */
    double resdir[MAX_UFF][NMUS];
    int    half[MAX_UFF][NMUS];
    double t1_sim[NMUS], t1_rmean[NMUS], t1_rsd[NMUS], t1_cdf[NMUS];
    int    t1_n[NMUS];
    /* Table 2: per u_ff, side (0 right, 1 left): K B I C (per rad), rms, n */
    double kbic[MAX_UFF][2][4], rms[MAX_UFF][2];
    int    nfit[MAX_UFF], fit_ok[MAX_UFF][2];
    double mass[MAX_UFF], h[MAX_UFF], rel[MAX_UFF];
    /* Fig 5 */
    double f5_mean[NGAIN][NFIG5], f5_sd[NGAIN][NFIG5];
    int    f5_n[NFIG5];
    /* runs */
    int    src[MAX_UFF][NDIR], ran[MAX_UFF][NDIR], stood[MAX_UFF][NDIR], blowup[MAX_UFF][NDIR];
    double t_fall[MAX_UFF][NDIR], t_end[MAX_UFF][NDIR], jval[MAX_UFF][NDIR];
    int    robustness;                     /* --robustness: the columns below exist    */
    int    rob_ran[MAX_UFF][NDIR], rob_stood[MAX_UFF][NDIR][NROB];
    double rob_t_fall[MAX_UFF][NDIR][NROB];
    double gains[MAX_UFF][NDIR][NGAIN];    /* kp then kd; NaN: no controller           */
} results;

/* mean and s.d. (n − 1) of the finite values of v[n]; count returned */
static int mean_sd(const double *v, int n, double *mean, double *sd)
{
    double s = 0.0, q = 0.0;
    int k, c = 0;
    for (k = 0; k < n; k++)
        if (isfinite(v[k])) { s += v[k]; c++; }
    *mean = c ? s / c : NAN;
    for (k = 0; k < n; k++)
        if (isfinite(v[k])) q += (v[k] - *mean) * (v[k] - *mean);
    *sd = c > 1 ? sqrt(q / (c - 1)) : NAN;
    return c;
}

/* per run: its outcome, robustness variants, gains, and Eq 13 per muscle (a: scratch of
 * the longest response window) */
static void collect_runs(const eval_ctx *E, results *R, double *a)
{
    int u, k, mi, j;
    for (u = 0; u < R->S.nuff; u++)
        for (k = 0; k < NDIR; k++) {
            const job *J = &E->jobs[u * NDIR + k];
            R->src[u][k] = J->source;
            R->ran[u][k] = J->ran && !J->status;
            R->stood[u][k] = J->res.stood;
            R->blowup[u][k] = J->res.blowup;
            R->t_fall[u][k] = J->ran ? J->res.t_fall : NAN;
            R->t_end[u][k] = J->ran ? J->res.t_end : NAN;
            R->jval[u][k] = J->ran ? J->res.j : NAN;
            R->robustness = E->o->robustness;
            R->rob_ran[u][k] = J->rob_ran;
            for (j = 0; j < NROB; j++) {
                R->rob_stood[u][k][j] = J->rob_ran ? J->rob[j].stood : 0;
                R->rob_t_fall[u][k][j] = J->rob_ran ? J->rob[j].t_fall : NAN;
            }
            for (j = 0; j < NGAIN; j++)
                R->gains[u][k][j] = J->ctl ? (j < STANCE_NGROUP ? J->ctl->kp[j] : J->ctl->kd[j - STANCE_NGROUP]) : NAN;
            for (mi = 0; mi < NMUS; mi++) {
                int i;
                R->ia[u][k][mi] = R->base[u][k][mi] = NAN;
                if (!R->ran[u][k] || J->n < 2) continue;
                for (i = 0; i < J->n; i++) a[i] = J->act[i * NMUS + mi];
                R->ia[u][k][mi] = stance_eval_integrated_activation(J->n, J->t, a, E->o->onset,
                                                                     &R->base[u][k][mi]);
            }
        }
}

/* the radar vectors (Eq 14) of the runs and of the experiment, the similarity (Eqs
 * 15-16) and the directions of maximal and resultant response */
static void radar_vectors(results *R)
{
    int u, k, mi;
    for (mi = 0; mi < NMUS; mi++) {
        if (R->have_exp && R->ex.have[mi]) stance_eval_normalize_max(NDIR, R->ex.v[mi], R->exp_radar[mi]);
        else for (k = 0; k < NDIR; k++) R->exp_radar[mi][k] = NAN;
    }
    for (u = 0; u < R->S.nuff; u++)
        for (mi = 0; mi < NMUS; mi++) {
            double x[NDIR], vs[NDIR], ve[NDIR];
            for (k = 0; k < NDIR; k++) x[k] = R->ia[u][k][mi];
            R->simil[u][mi] = NAN;
            R->maxdir[u][mi] = -1;
            R->resdir[u][mi] = NAN;
            R->half[u][mi] = -1;
            if (stance_eval_normalize_max(NDIR, x, R->radar[u][mi])) continue;
            R->maxdir[u][mi] = 30 * stance_eval_argmax(NDIR, R->radar[u][mi]);
            R->resdir[u][mi] = stance_eval_resultant(R->radar[u][mi], &R->half[u][mi]);
            if (!isfinite(R->exp_radar[mi][0])) continue;
            stance_eval_to_signed(NDIR, R->radar[u][mi], vs);
            stance_eval_to_signed(NDIR, R->exp_radar[mi], ve);
            R->simil[u][mi] = stance_eval_cosine(NDIR, vs, ve);
        }
}

/* Table 1: the mean similarity over u_ff against the random baseline (Eq 17) */
static void compute_table1(results *R)
{
    int u, mi;
    for (mi = 0; mi < NMUS; mi++) {
        double v[MAX_UFF], sd, ve[NDIR];
        for (u = 0; u < R->S.nuff; u++) v[u] = R->simil[u][mi];
        R->t1_n[mi] = mean_sd(v, R->S.nuff, &R->t1_sim[mi], &sd);
        R->t1_rmean[mi] = R->t1_rsd[mi] = R->t1_cdf[mi] = NAN;
        if (!isfinite(R->exp_radar[mi][0])) continue;
        stance_eval_to_signed(NDIR, R->exp_radar[mi], ve);
        stance_eval_random_baseline(NDIR, ve, STANCE_EVAL_RANDOM_TRIALS, STANCE_EVAL_RANDOM_SEED,
                                    &R->t1_rmean[mi], &R->t1_rsd[mi]);
        R->t1_cdf[mi] = stance_eval_cdf(R->t1_sim[mi], R->t1_rmean[mi], R->t1_rsd[mi]);
    }
}

/* Table 2: the passive ankle fit (Eq 18) of each u_ff's 270° run, per side, and the
 * relative stiffness (Eq 19) of the two sides' mean K; th, dth, ddth, tq: scratch of
 * the longest passive window */
static void compute_table2(const eval_ctx *E, results *R, double *th, double *dth, double *ddth,
                           double *tq)
{
    int u, side, i, j;
    for (u = 0; u < R->S.nuff; u++) {
        const job *J = &E->jobs[u * NDIR + K270];
        R->nfit[u] = J->np;
        R->mass[u] = J->have_h ? J->mass : NAN;
        R->h[u] = J->have_h ? J->h : NAN;
        R->rel[u] = NAN;
        for (side = 0; side < 2; side++) {
            R->fit_ok[u][side] = 0;
            for (j = 0; j < 4; j++) R->kbic[u][side][j] = NAN;
            R->rms[u][side] = NAN;
            if (!R->ran[u][K270] || J->np < 4
                || J->pt[J->np - 1] < E->o->onset + STANCE_EVAL_PASSIVE_T1 - 1e-9) continue;
            for (i = 0; i < J->np; i++) {
                th[i] = J->pth[2 * i + side];
                dth[i] = J->pdth[2 * i + side];
                ddth[i] = J->pddth[2 * i + side];
                tq[i] = J->ptq[2 * i + side];
            }
            R->fit_ok[u][side] = stance_eval_fit_passive(J->np, th, dth, ddth, tq, R->kbic[u][side],
                                                         &R->rms[u][side]) == 0;
        }
        if (R->fit_ok[u][0] && R->fit_ok[u][1] && J->have_h)
            R->rel[u] = stance_eval_relative_stiffness(0.5 * (R->kbic[u][0][0] + R->kbic[u][1][0]),
                                                       J->mass, STANCE_EVAL_G, J->h);
    }
}

/* Fig 5: each gain over the mean of the 22, mean and s.d. over u_ff */
static void compute_fig5(results *R)
{
    int k, u, j;
    for (k = 0; k < NFIG5; k++) {
        const int d = fig5_dir[k];
        double norm[NGAIN][MAX_UFF];
        int c = 0;
        for (u = 0; u < R->S.nuff; u++) {
            double s = 0.0;
            if (!isfinite(R->gains[u][d][0])) continue;
            for (j = 0; j < NGAIN; j++) s += R->gains[u][d][j];
            s /= NGAIN;
            if (!(s > 0)) continue;
            for (j = 0; j < NGAIN; j++) norm[j][c] = R->gains[u][d][j] / s;
            c++;
        }
        R->f5_n[k] = c;
        for (j = 0; j < NGAIN; j++) mean_sd(norm[j], c, &R->f5_mean[j][k], &R->f5_sd[j][k]);
    }
}

/* the study's measures from the finished jobs; -1 out of memory */
static int analyse(const eval_ctx *E, results *R)
{
    int j, cap = 1;
    double *a;
    for (j = 0; j < E->njob; j++) {
        if (E->jobs[j].cap > cap) cap = E->jobs[j].cap;
        if (E->jobs[j].pcap > cap) cap = E->jobs[j].pcap;
    }
    a = malloc(5 * sizeof(double) * (size_t)cap);
    if (!a) return -1;
    collect_runs(E, R, a);
    radar_vectors(R);
    compute_table1(R);
    compute_table2(E, R, a + cap, a + 2 * cap, a + 3 * cap, a + 4 * cap);
    compute_fig5(R);
    free(a);
    return 0;
}

/* ------------------------------------------------------------ writing */

typedef struct {
    const char *dir;
    int bad;
} outdir;

/* open DIR/NAME atomically; NULL (and bad set) on failure */
static FILE *out_open(outdir *od, const char *name, char *tmp, size_t tmplen, char *path, size_t plen)
{
    char err[512];
    FILE *f;
    snprintf(path, plen, "%s/%s", od->dir, name);
    f = stance_atomic_open(path, tmp, tmplen, err, sizeof err);
    if (!f) {
        fprintf(stderr, "stance evaluate: %s\n", err);
        od->bad = 1;
    }
    return f;
}

static void out_commit(outdir *od, FILE *f, const char *tmp, const char *path)
{
    char err[512];
    if (!f) return;
    if (ferror(f)) {
        fclose(f);
        remove(tmp);
        fprintf(stderr, "stance evaluate: writing %s failed\n", path);
        od->bad = 1;
        return;
    }
    if (stance_atomic_commit(f, tmp, path, err, sizeof err)) {
        fprintf(stderr, "stance evaluate: %s\n", err);
        od->bad = 1;
    }
}

/* a number for the text tables: "-" when not finite */
static const char *num(char *buf, size_t len, const char *fmt, double v)
{
    if (!isfinite(v)) snprintf(buf, len, "-");
    else snprintf(buf, len, fmt, v);
    return buf;
}

/* a number for CSV: empty when not finite */
static void csvnum(FILE *f, double v)
{
    if (isfinite(v)) fprintf(f, "%.10g", v + 0.0);
}

static void uff_label(const results *R, int u, char *buf, size_t len)
{
    snprintf(buf, len, "%s (|u_ff|^2 = %.3g)", R->S.name[u], R->S.norm2[u]);
}

/* --robustness: the run stood, and stood again at +1 deg and with half the tolerances */
static int robust_at(const results *R, int u, int k)
{
    return R->robustness && R->ran[u][k] && R->stood[u][k] && R->rob_ran[u][k]
           && R->rob_stood[u][k][ROB_DIR] && R->rob_stood[u][k][ROB_TOL];
}

/* --robustness: the run stood, but the same controller fell in variant v (ROB_STILL:
 * without the translation; ROB_SMALL: under a third of it; ROB_LONG: when run on;
 * ROB_GAIN_UP/DOWN: with its gains scaled) */
static int stood_but_fell_in(const results *R, int u, int k, int v)
{
    return R->robustness && R->ran[u][k] && R->stood[u][k] && R->rob_ran[u][k]
           && !R->rob_stood[u][k][v];
}

static int fell_unperturbed(const results *R, int u, int k)
{
    return stood_but_fell_in(R, u, k, ROB_STILL);
}

/* --robustness: the run stood, but fell with its gains ROB_GAIN_STEP up or down */
static int fell_with_gains_scaled(const results *R, int u, int k)
{
    return stood_but_fell_in(R, u, k, ROB_GAIN_UP) || stood_but_fell_in(R, u, k, ROB_GAIN_DOWN);
}

/* the row labels of the u_ff, "name (|u_ff|^2 = x)", into rows (malloc'd storage, which
 * the caller frees; NULL if out of memory) */
static char (*uff_labels(const results *R, const char **rows))[300]
{
    char (*rl)[300] = malloc(sizeof(*rl) * (size_t)(R->S.nuff > 0 ? R->S.nuff : 1));
    int u;
    if (!rl) return NULL;
    for (u = 0; u < R->S.nuff; u++) {
        uff_label(R, u, rl[u], sizeof rl[u]);
        rows[u] = rl[u];
    }
    return rl;
}

/* the width of the u_ff column of the text tables: the longest label, at least 34,
   so that a long u_ff name does not push its row's numbers out of their columns */
static int uff_label_width(const results *R)
{
    char lab[300];
    int u, w = 34, n;
    for (u = 0; u < R->S.nuff; u++) {
        uff_label(R, u, lab, sizeof lab);
        n = (int)strlen(lab);
        if (n > w) w = n;
    }
    return w;
}

static void write_runs(outdir *od, const results *R)
{
    char tmp[PATH_LEN + 64], path[PATH_LEN];
    FILE *f = out_open(od, "runs.csv", tmp, sizeof tmp, path, sizeof path);
    int u, k;
    if (!f) return;
    fprintf(f, "uff,uff_norm2,direction,source,ran,stood,blowup,t_fall,t_end,j%s\n",
            R->robustness ? ",stood_dir_plus1,t_fall_dir_plus1,stood_tol_half,t_fall_tol_half,"
                            "stood_unperturbed,t_fall_unperturbed,stood_third,t_fall_third,"
                            "stood_long,t_fall_long,stood_gain_up,t_fall_gain_up,"
                            "stood_gain_down,t_fall_gain_down,robust" : "");
    for (u = 0; u < R->S.nuff; u++)
        for (k = 0; k < NDIR; k++) {
            fprintf(f, "%s,%.10g,%d,%s,%d,%d,%d,", R->S.name[u], R->S.norm2[u], 30 * k,
                    src_name[R->src[u][k]], R->ran[u][k], R->ran[u][k] ? R->stood[u][k] : 0,
                    R->ran[u][k] ? R->blowup[u][k] : 0);
            csvnum(f, R->t_fall[u][k]);
            fputc(',', f);
            csvnum(f, R->t_end[u][k]);
            fputc(',', f);
            csvnum(f, R->jval[u][k]);
            if (R->robustness) {
                int v;
                for (v = 0; v < NROB; v++) {
                    fprintf(f, ",%d,", R->rob_ran[u][k] ? R->rob_stood[u][k][v] : 0);
                    csvnum(f, R->rob_t_fall[u][k][v]);
                }
                fprintf(f, ",%d", robust_at(R, u, k));
            }
            fputc('\n', f);
        }
    out_commit(od, f, tmp, path);
}

static void write_responses(outdir *od, const results *R)
{
    char tmp[PATH_LEN + 64], path[PATH_LEN];
    FILE *f = out_open(od, "responses.csv", tmp, sizeof tmp, path, sizeof path);
    int u, k, mi;
    if (!f) return;
    fprintf(f, "uff,direction,muscle,model_muscle,baseline,integrated_activation_s,radar\n");
    for (u = 0; u < R->S.nuff; u++)
        for (k = 0; k < NDIR; k++)
            for (mi = 0; mi < NMUS; mi++) {
                fprintf(f, "%s,%d,%s,%s,", R->S.name[u], 30 * k, stance_eval_muscle_abbr[mi],
                        stance_eval_muscle_name[mi]);
                csvnum(f, R->base[u][k][mi]);
                fputc(',', f);
                csvnum(f, R->ia[u][k][mi]);
                fputc(',', f);
                csvnum(f, R->radar[u][mi][k]);
                fputc('\n', f);
            }
    out_commit(od, f, tmp, path);
}

/* Table 1 as text into f */
static void print_table1(FILE *f, const results *R, int beside_paper)
{
    char b[64];
    int mi;
    fprintf(f, "Table 1. Cosine similarity (Eq 14) of the simulated and experimental 12-direction\n"
               "responses, mean over u_ff; random: Eq 15, %ld vectors uniform in [-1,1]^12 (seed %u);\n"
               "cumulative distribution: Phi((simulation - mean) / s.d.)\n",
            STANCE_EVAL_RANDOM_TRIALS, STANCE_EVAL_RANDOM_SEED);
    if (R->ex.source[0]) fprintf(f, "experimental vectors: %s\n", R->ex.source);
    fprintf(f, "%-26s", "");
    for (mi = 0; mi < NMUS; mi++) fprintf(f, " %10s", stance_eval_muscle_abbr[mi]);
    fprintf(f, "\n%-26s", "Simulation");
    for (mi = 0; mi < NMUS; mi++) fprintf(f, " %10s", num(b, sizeof b, "%.3f", R->t1_sim[mi]));
    fprintf(f, "\n%-26s", "  (u_ff averaged)");
    for (mi = 0; mi < NMUS; mi++) fprintf(f, " %10d", R->t1_n[mi]);
    fprintf(f, "\n%-26s", "Random mean");
    for (mi = 0; mi < NMUS; mi++) fprintf(f, " %10s", num(b, sizeof b, "%.3g", R->t1_rmean[mi]));
    fprintf(f, "\n%-26s", "Random s.d.");
    for (mi = 0; mi < NMUS; mi++) fprintf(f, " %10s", num(b, sizeof b, "%.3f", R->t1_rsd[mi]));
    fprintf(f, "\n%-26s", "Cumulative distribution");
    for (mi = 0; mi < NMUS; mi++) fprintf(f, " %10s", num(b, sizeof b, "%.3f", R->t1_cdf[mi]));
    fputc('\n', f);
    if (beside_paper) {
        fprintf(f, "%-26s", "paper: Simulation");
        for (mi = 0; mi < NMUS; mi++) fprintf(f, " %10.3f", paper_t1_sim[mi]);
        fprintf(f, "\n%-26s", "paper: Random mean");
        for (mi = 0; mi < NMUS; mi++) fprintf(f, " %10.3g", paper_t1_rmean[mi]);
        fprintf(f, "\n%-26s", "paper: Random s.d.");
        for (mi = 0; mi < NMUS; mi++) fprintf(f, " %10.3f", paper_t1_rsd[mi]);
        fprintf(f, "\n%-26s", "paper: Cumulative distr.");
        for (mi = 0; mi < NMUS; mi++) fprintf(f, " %10.3f", paper_t1_cdf[mi]);
        fprintf(f, "\n(paper: Kaminishi et al. 2019, PLoS ONE 14(3): e0212613, Table 1)\n");
    }
}

static void write_table1(outdir *od, const results *R)
{
    char tmp[PATH_LEN + 64], path[PATH_LEN];
    FILE *f = out_open(od, "table1.txt", tmp, sizeof tmp, path, sizeof path);
    int mi;
    if (f) {
        print_table1(f, R, 0);
        out_commit(od, f, tmp, path);
    }
    f = out_open(od, "table1.csv", tmp, sizeof tmp, path, sizeof path);
    if (!f) return;
    fprintf(f, "row");
    for (mi = 0; mi < NMUS; mi++) fprintf(f, ",%s", stance_eval_muscle_abbr[mi]);
    fprintf(f, "\nsimulation");
    for (mi = 0; mi < NMUS; mi++) { fputc(',', f); csvnum(f, R->t1_sim[mi]); }
    fprintf(f, "\nuff_count");
    for (mi = 0; mi < NMUS; mi++) fprintf(f, ",%d", R->t1_n[mi]);
    fprintf(f, "\nrandom_mean");
    for (mi = 0; mi < NMUS; mi++) { fputc(',', f); csvnum(f, R->t1_rmean[mi]); }
    fprintf(f, "\nrandom_sd");
    for (mi = 0; mi < NMUS; mi++) { fputc(',', f); csvnum(f, R->t1_rsd[mi]); }
    fprintf(f, "\ncumulative_distribution");
    for (mi = 0; mi < NMUS; mi++) { fputc(',', f); csvnum(f, R->t1_cdf[mi]); }
    fputc('\n', f);
    out_commit(od, f, tmp, path);
}

static void print_fig6b(FILE *f, const results *R)
{
    char b1[64], b2[64], b3[64], lab[300];
    const int w = uff_label_width(R);
    int mi, u;
    fprintf(f, "Fig 6B. Per muscle and u_ff: cosine similarity (Eq 14%s), direction of maximal\n"
               "integrated activation (Eq 13), resultant direction of the radar vector and the\n"
               "axis half-plane it points into (0 rightward, 90 forward, 180 leftward, 270 backward)\n",
            R->have_exp ? "" : "; not computed: no --experiment file");
    for (mi = 0; mi < NMUS; mi++) {
        fprintf(f, "\n%s (%s)\n  published: %s\n", stance_eval_muscle_abbr[mi], stance_eval_muscle_name[mi],
                published[mi]);
        fprintf(f, "  %-*s %10s %8s %10s  %s\n", w, "u_ff", "similarity", "max_dir", "resultant", "half-plane");
        for (u = 0; u < R->S.nuff; u++) {
            uff_label(R, u, lab, sizeof lab);
            fprintf(f, "  %-*s %10s %8s %10s  %s\n", w, lab, num(b1, sizeof b1, "%.3f", R->simil[u][mi]),
                    R->maxdir[u][mi] >= 0 ? (snprintf(b2, sizeof b2, "%d", R->maxdir[u][mi]), b2) : "-",
                    num(b3, sizeof b3, "%.1f", R->resdir[u][mi]),
                    R->half[u][mi] >= 0 ? stance_eval_half_name(R->half[u][mi]) : "-");
        }
    }
}

static void write_fig6b(outdir *od, const results *R)
{
    char tmp[PATH_LEN + 64], path[PATH_LEN];
    FILE *f = out_open(od, "fig6b.txt", tmp, sizeof tmp, path, sizeof path);
    int mi, u;
    if (f) {
        print_fig6b(f, R);
        out_commit(od, f, tmp, path);
    }
    f = out_open(od, "fig6b.csv", tmp, sizeof tmp, path, sizeof path);
    if (!f) return;
    fprintf(f, "muscle,uff,uff_norm2,similarity,max_direction,resultant_direction,half_plane\n");
    for (mi = 0; mi < NMUS; mi++)
        for (u = 0; u < R->S.nuff; u++) {
            fprintf(f, "%s,%s,%.10g,", stance_eval_muscle_abbr[mi], R->S.name[u], R->S.norm2[u]);
            csvnum(f, R->simil[u][mi]);
            fputc(',', f);
            if (R->maxdir[u][mi] >= 0) fprintf(f, "%d", R->maxdir[u][mi]);
            fputc(',', f);
            csvnum(f, R->resdir[u][mi]);
            fprintf(f, ",%s\n", R->half[u][mi] >= 0 ? stance_eval_half_name(R->half[u][mi]) : "");
        }
    out_commit(od, f, tmp, path);
}

static void print_table2(FILE *f, const results *R, int beside_paper)
{
    char b[7][64], lab[300];
    const int w = uff_label_width(R);
    int u, j;
    fprintf(f, "Table 2. Passive response of the ankle during 0-70 ms of the 270 deg translation (Eq 19\n"
               "fitted to the restoring torque -T of Eq 18, per ankle, mean of the two sides) and\n"
               "relative stiffness 2K/(m g h) (Eq 16), g = 9.80665\n");
    fprintf(f, "%-*s %10s %10s %11s %10s %9s %8s %7s %4s\n", w, "u_ff", "K Nm/deg", "B Nms/deg",
            "I Nms2/deg", "C Nm", "relative", "m kg", "h m", "n");
    for (u = 0; u < R->S.nuff; u++) {
        double v[4];
        for (j = 0; j < 4; j++)
            v[j] = 0.5 * (R->kbic[u][0][j] + R->kbic[u][1][j]) * (j < 3 ? STANCE_DEG : 1.0);
        uff_label(R, u, lab, sizeof lab);
        fprintf(f, "%-*s %10s %10s %11s %10s %9s %8s %7s %4d\n", w, lab,
                num(b[0], 64, "%.3g", v[0]), num(b[1], 64, "%.3g", v[1]), num(b[2], 64, "%.3g", v[2]),
                num(b[3], 64, "%.3g", v[3]), num(b[4], 64, "%.3f", R->rel[u]),
                num(b[5], 64, "%.2f", R->mass[u]), num(b[6], 64, "%.4f", R->h[u]), R->nfit[u]);
    }
    if (beside_paper) {
        fprintf(f, "paper (Kaminishi et al. 2019, Table 2; m = 72.0 kg, h = 0.914 m):\n");
        for (u = 0; u < PAPER_T2_N; u++)
            fprintf(f, "  |u_ff|^2 = %-*.2f %10.3g %10.3g %11.3g %10.3g %9.3f\n", w - 13, paper_t2[u][0],
                    paper_t2[u][1], paper_t2[u][2], paper_t2[u][3], paper_t2[u][4], paper_t2[u][5]);
    }
}

static void write_table2(outdir *od, const results *R)
{
    char tmp[PATH_LEN + 64], path[PATH_LEN];
    FILE *f = out_open(od, "table2.txt", tmp, sizeof tmp, path, sizeof path);
    int u, s, j;
    if (f) {
        print_table2(f, R, 0);
        out_commit(od, f, tmp, path);
    }
    f = out_open(od, "table2.csv", tmp, sizeof tmp, path, sizeof path);
    if (!f) return;
    fprintf(f, "uff,uff_norm2,K_Nm_per_deg,B_Nms_per_deg,I_Nms2_per_deg,C_Nm,relative_stiffness,"
               "mass_kg,h_m,samples,K_right,B_right,I_right,C_right,rms_right,K_left,B_left,I_left,C_left,rms_left\n");
    for (u = 0; u < R->S.nuff; u++) {
        fprintf(f, "%s,%.10g", R->S.name[u], R->S.norm2[u]);
        for (j = 0; j < 4; j++) {
            fputc(',', f);
            csvnum(f, 0.5 * (R->kbic[u][0][j] + R->kbic[u][1][j]) * (j < 3 ? STANCE_DEG : 1.0));
        }
        fputc(',', f); csvnum(f, R->rel[u]);
        fputc(',', f); csvnum(f, R->mass[u]);
        fputc(',', f); csvnum(f, R->h[u]);
        fprintf(f, ",%d", R->nfit[u]);
        for (s = 0; s < 2; s++) {
            for (j = 0; j < 4; j++) {
                fputc(',', f);
                csvnum(f, R->kbic[u][s][j] * (j < 3 ? STANCE_DEG : 1.0));
            }
            fputc(',', f);
            csvnum(f, R->rms[u][s]);
        }
        fputc('\n', f);
    }
    out_commit(od, f, tmp, path);
}

static void gain_name(int j, char *buf, size_t len)
{
    /* legend order: p_, d_ of group 0, then group 1 ... (pairs share a colour) */
    snprintf(buf, len, "%s_%s", (j % 2) ? "d" : "p", stance_group_name[j / 2]);
}

/* the Fig 5 value of legend line j at direction k */
static double f5_val(const double (*a)[NFIG5], int j, int k)
{
    const int g = j / 2, pd = j % 2;
    return a[pd ? STANCE_NGROUP + g : g][k];
}

/* write an SVG through fn-specific code, then parse it back */
static void check_svg(outdir *od, const char *path)
{
    char err[512];
    stance_xml_node *root = stance_xml_load(path, err, sizeof err);
    if (!root || strcmp(root->name, "svg")) {
        fprintf(stderr, "stance evaluate: %s is not a well-formed SVG document: %s\n", path,
                root ? "root is not <svg>" : err);
        od->bad = 1;
    }
    stance_xml_free(root);
}

/* stance.svg: which directions stood, per u_ff (the stance table as a picture) */
static void write_stance_map(outdir *od, const results *R)
{
    char tmp[PATH_LEN + 64], path[PATH_LEN];
    const char *rows[MAX_UFF];
    char (*rl)[300] = uff_labels(R, rows);
    int state[MAX_UFF * NDIR], marks[MAX_UFF * NDIR];
    double tf[MAX_UFF * NDIR], jv[MAX_UFF * NDIR];
    FILE *f;
    int u, k;
    if (!rl) {
        fprintf(stderr, "stance evaluate: out of memory\n");
        od->bad = 1;
        return;
    }
    for (u = 0; u < R->S.nuff; u++)
        for (k = 0; k < NDIR; k++) {
            const int i = u * NDIR + k;
            state[i] = !R->ran[u][k] ? STANCE_SVG_CELL_NONE
                       : !R->stood[u][k] ? STANCE_SVG_CELL_FELL
                       : robust_at(R, u, k) ? STANCE_SVG_CELL_ROBUST : STANCE_SVG_CELL_STOOD;
            marks[i] = (fell_unperturbed(R, u, k) ? STANCE_SVG_MARK_STILL : 0)
                       | (stood_but_fell_in(R, u, k, ROB_SMALL) ? STANCE_SVG_MARK_SMALL : 0)
                       | (stood_but_fell_in(R, u, k, ROB_LONG) ? STANCE_SVG_MARK_LONG : 0)
                       | (fell_with_gains_scaled(R, u, k) ? STANCE_SVG_MARK_GAIN : 0);
            tf[i] = R->t_fall[u][k];
            jv[i] = R->jval[u][k];
        }
    f = out_open(od, "stance.svg", tmp, sizeof tmp, path, sizeof path);
    if (f) {
        stance_svg_stance_map(f, R->S.nuff, rows, state, tf, jv, R->robustness ? marks : NULL,
                              R->robustness, NULL);
        out_commit(od, f, tmp, path);
        if (!od->bad) check_svg(od, path);
    }
    free(rl);
}

static void write_figures(outdir *od, const results *R)
{
    char tmp[PATH_LEN + 64], path[PATH_LEN], names[NGAIN][64];
    const char *np[NGAIN];
    double dirs[NFIG5], mean[NGAIN * NFIG5], sd[NGAIN * NFIG5];
    FILE *f;
    int j, k, u, mi;
    /* Fig 3B */
    f = out_open(od, "fig3b.svg", tmp, sizeof tmp, path, sizeof path);
    if (f) {
        stance_svg_fig3b(f, 401);
        out_commit(od, f, tmp, path);
        if (!od->bad) check_svg(od, path);
    }
    /* Fig 5 */
    for (k = 0; k < NFIG5; k++) dirs[k] = 30.0 * fig5_dir[k];
    for (j = 0; j < NGAIN; j++) {
        gain_name(j, names[j], sizeof names[j]);
        np[j] = names[j];
        for (k = 0; k < NFIG5; k++) {
            mean[j * NFIG5 + k] = f5_val((const double (*)[NFIG5])R->f5_mean, j, k);
            sd[j * NFIG5 + k] = f5_val((const double (*)[NFIG5])R->f5_sd, j, k);
        }
    }
    f = out_open(od, "fig5.svg", tmp, sizeof tmp, path, sizeof path);
    if (f) {
        char title[200];
        snprintf(title, sizeof title, "Fig 5: PD gains / mean of the 22, mean +- s.d. over %d u_ff", R->S.nuff);
        stance_svg_fig5(f, NFIG5, dirs, NGAIN, np, mean, sd, title);
        out_commit(od, f, tmp, path);
        if (!od->bad) check_svg(od, path);
    }
    f = out_open(od, "fig5.csv", tmp, sizeof tmp, path, sizeof path);
    if (f) {
        fprintf(f, "gain,direction,uff_count,mean,sd\n");
        for (j = 0; j < NGAIN; j++)
            for (k = 0; k < NFIG5; k++) {
                fprintf(f, "%s,%d,%d,", names[j], 30 * fig5_dir[k], R->f5_n[k]);
                csvnum(f, mean[j * NFIG5 + k]);
                fputc(',', f);
                csvnum(f, sd[j * NFIG5 + k]);
                fputc('\n', f);
            }
        out_commit(od, f, tmp, path);
    }
    write_stance_map(od, R);
    /* Fig 6A */
    {
        double *sim = malloc(sizeof(double) * (size_t)(R->S.nuff > 0 ? R->S.nuff : 1) * NMUS * NDIR);
        double ex[NMUS * NDIR], simil[MAX_UFF * NMUS];
        const char *rows[MAX_UFF];
        char (*rl)[300] = uff_labels(R, rows);
        if (!sim || !rl) {
            fprintf(stderr, "stance evaluate: out of memory\n");
            od->bad = 1;
            free(sim);
            free(rl);
            return;
        }
        for (u = 0; u < R->S.nuff; u++) {
            for (mi = 0; mi < NMUS; mi++) {
                for (k = 0; k < NDIR; k++) sim[(u * NMUS + mi) * NDIR + k] = R->radar[u][mi][k];
                simil[u * NMUS + mi] = R->simil[u][mi];
            }
        }
        for (mi = 0; mi < NMUS; mi++)
            for (k = 0; k < NDIR; k++) ex[mi * NDIR + k] = R->exp_radar[mi][k];
        f = out_open(od, "fig6a.svg", tmp, sizeof tmp, path, sizeof path);
        if (f) {
            stance_svg_fig6(f, R->S.nuff, rows, NMUS, stance_eval_muscle_abbr, sim, ex, simil);
            out_commit(od, f, tmp, path);
            if (!od->bad) check_svg(od, path);
        }
        free(sim);
        free(rl);
    }
}

/* ------------------------------------------------------------ the evaluation */

/* load the study's controllers into jobs (ctx E, study S); 0 or -1 with a message */
static int load_jobs(eval_ctx *E, results *R, char *err, size_t errlen)
{
    const stance_model *m = E->w->m;
    const char *sd = E->o->study;
    int u, k;
    for (u = 0; u < R->S.nuff; u++) {
        const double *ref = NULL;
        int ref_k = -1;
        for (k = 0; k < NDIR; k++) {
            job *J = &E->jobs[u * NDIR + k];
            char p[PATH_LEN];
            J->E = E;
            J->uff = u;
            J->dir = k;
            dir_file(p, sizeof p, sd, R->S.name[u], k);
            if (!is_file(p)) continue;
            J->ctl = calloc(1, sizeof *J->ctl);
            if (!J->ctl) { snprintf(err, errlen, "out of memory"); return -1; }
            if (stance_controller_load(p, m, J->ctl, err, errlen)) return -1;
            J->source = SRC_FILE;
            snprintf(p, sizeof p, "%s/%s/%d/MIRROR", sd, R->S.name[u], 30 * k);
            if (is_file(p)) J->source = SRC_MERGED_MIRROR;
        }
        /* the missing directions from their mirrors */
        for (k = 0; k < NDIR; k++) {
            job *J = &E->jobs[u * NDIR + k];
            int mk = (int)floor(stance_mirror_direction(30.0 * k) / 30.0 + 0.5) % NDIR;
            const job *M = &E->jobs[u * NDIR + mk];
            if (J->source != SRC_NONE || (M->source != SRC_FILE && M->source != SRC_MERGED_MIRROR))
                continue;
            J->ctl = calloc(1, sizeof *J->ctl);
            if (!J->ctl) { snprintf(err, errlen, "out of memory"); return -1; }
            stance_controller_mirror(m, M->ctl, J->ctl);
            J->source = SRC_MIRROR;
        }
        for (k = 0; k < NDIR; k++) {
            job *J = &E->jobs[u * NDIR + k];
            double tmp[STANCE_MAX_MTU];
            if (J->source != SRC_FILE && J->source != SRC_MERGED_MIRROR) continue;
            if (!ref) {
                ref = J->ctl->uff;
                ref_k = k;
                R->S.norm2[u] = stance_uff_by_type(m, J->ctl->uff, tmp);
            } else if (memcmp(ref, J->ctl->uff, (size_t)m->nmtu * sizeof *ref) && !E->o->quiet) {
                fprintf(stderr, "stance evaluate: note: %s: the controller of %d deg has another u_ff "
                                "than that of %d deg (||u_ff||^2 reported from %d deg)\n",
                        R->S.name[u], 30 * k, 30 * ref_k, 30 * ref_k);
            }
        }
    }
    return 0;
}

/* allocate each job's recording buffers */
static int alloc_buffers(eval_ctx *E)
{
    const double span = STANCE_EVAL_RESP_T1 - STANCE_EVAL_BASE_T0;
    const int cap = (int)ceil(span / E->o->output_dt) + 8;
    const int pcap = (int)ceil(STANCE_EVAL_PASSIVE_T1 / E->o->output_dt) + 8;
    int j;
    for (j = 0; j < E->njob; j++) {
        job *J = &E->jobs[j];
        if (J->source == SRC_NONE) continue;
        J->cap = cap;
        J->t = malloc(sizeof(double) * (size_t)cap);
        J->act = malloc(sizeof(double) * (size_t)cap * NMUS);
        if (!J->t || !J->act) return -1;
        if (J->dir == K270) {
            J->passive = 1;
            J->pcap = pcap;
            J->pt = malloc(sizeof(double) * (size_t)pcap);
            J->pth = malloc(sizeof(double) * (size_t)pcap * 2);
            J->pdth = malloc(sizeof(double) * (size_t)pcap * 2);
            J->pddth = malloc(sizeof(double) * (size_t)pcap * 2);
            J->ptq = malloc(sizeof(double) * (size_t)pcap * 2);
            if (!J->pt || !J->pth || !J->pdth || !J->pddth || !J->ptq) return -1;
        }
    }
    return 0;
}

static void free_jobs(job *jobs, int n)
{
    int j;
    if (!jobs) return;
    for (j = 0; j < n; j++) {
        free(jobs[j].ctl);
        free(jobs[j].t);
        free(jobs[j].act);
        free(jobs[j].pt);
        free(jobs[j].pth);
        free(jobs[j].pdth);
        free(jobs[j].pddth);
        free(jobs[j].ptq);
    }
    free(jobs);
}

/* the whole evaluation into R and the files of o->out; returns an exit status */
/* the study folder's u_ff and controllers, and the --experiment file. 0, or -1 after
 * saying why */
static int load_study(const options *o, results *R, const char *who)
{
    char err[STANCE_ERR_MAX];
    if (!is_dir(o->study)) {
        fprintf(stderr, "%s: %s: not a folder\n", who, o->study);
        return -1;
    }
    if (list_uff(o->study, &R->S, err, sizeof err)) {
        fprintf(stderr, "%s: %s\n", who, err);
        return -1;
    }
    if (!R->S.nuff) {
        fprintf(stderr, "%s: %s has no controllers (no %s/<u_ff>/<deg>/best.txt; layout: "
                        "scripts/merge_study.sh)\n", who, o->study, o->study);
        return -1;
    }
    if (o->experiment) {
        if (experiment_load(o->experiment, &R->ex, err, sizeof err)) {
            fprintf(stderr, "%s: %s\n", who, err);
            return -1;
        }
        R->have_exp = 1;
    }
    return 0;
}

/* the runs' settings, and the model's indices of the six muscles and the two ankles.
 * 0, or -1 after saying why */
static int init_ctx(eval_ctx *E, const options *o, const stance_world *w, const char *who)
{
    int k, i;
    E->o = o;
    E->w = w;
    stance_sim_settings_default(&E->st);
    E->st.perturbed = 1;
    E->st.onset = o->onset;
    E->st.duration = o->duration;
    E->st.output_dt = o->output_dt;
    E->st.rtol = o->rtol;
    E->st.atol = o->atol;
    for (k = 0; k < NMUS; k++) {
        E->mus[k] = -1;
        for (i = 0; i < w->m->nmtu; i++)
            if (!strcmp(w->m->mtu_name[i], stance_eval_muscle_name[k])) E->mus[k] = i;
        if (E->mus[k] < 0) {
            fprintf(stderr, "%s: the model has no muscle %s (%s)\n", who, stance_eval_muscle_name[k],
                    stance_eval_muscle_abbr[k]);
            return -1;
        }
    }
    for (k = 0; k < 2; k++) {
        const char *nm = k ? "ankle_angle_l" : "ankle_angle_r";
        E->ankle_c[k] = stance_coord_index(w->m, nm);
        E->ankle_dof[k] = E->ankle_c[k] >= 0 ? w->m->coord_dof[E->ankle_c[k]] : -1;
        if (E->ankle_dof[k] < 0) {
            fprintf(stderr, "%s: the model has no free coordinate %s\n", who, nm);
            return -1;
        }
    }
    return 0;
}

/* the jobs, one per (u_ff, direction) with its controller and buffers, the u_ff sorted
 * by ||u_ff||²; and the output folder (no point in running what cannot be written).
 * 0, or -1 after saying why */
static int prepare_jobs(eval_ctx *E, results *R, const char *who)
{
    char err[STANCE_ERR_MAX];
    const options *o = E->o;
    if (sort_by_norm(o->study, E->w->m, &R->S, err, sizeof err)) {
        fprintf(stderr, "%s: %s\n", who, err);
        return -1;
    }
    E->uff_name = (const char (*)[256])R->S.name;
    E->njob = R->S.nuff * NDIR;
    E->jobs = calloc((size_t)E->njob, sizeof *E->jobs);
    if (!E->jobs) { fprintf(stderr, "%s: out of memory\n", who); return -1; }
    if (load_jobs(E, R, err, sizeof err)) {
        fprintf(stderr, "%s: %s\n", who, err);
        return -1;
    }
    if (alloc_buffers(E)) { fprintf(stderr, "%s: out of memory\n", who); return -1; }
    if (stance_mkdirs(o->out, err, sizeof err)) {
        fprintf(stderr, "%s: %s\n", who, err);
        return -1;
    }
    return 0;
}

/* the jobs on --jobs threads (or here, if none could start). 0, or -1 out of memory or
 * no lock, after saying so */
static int run_jobs(eval_ctx *E, const results *R, const char *who)
{
    const options *o = E->o;
    pthread_t *th;
    int k, nthr, nrun = 0;
    for (k = 0; k < E->njob; k++) nrun += E->jobs[k].source != SRC_NONE;
    if (!o->quiet)
        fprintf(stderr, "%s: %d u_ff, %d simulations of %g s (onset %g s) on %d thread%s\n", who,
                R->S.nuff, nrun, o->duration, o->onset, o->jobs, o->jobs == 1 ? "" : "s");
    if (pthread_mutex_init(&E->lock, NULL)) return -1;
    nthr = o->jobs < nrun ? o->jobs : nrun;
    if (nthr < 1) nthr = 1;
    th = calloc((size_t)nthr, sizeof *th);
    if (!th) {
        pthread_mutex_destroy(&E->lock);
        fprintf(stderr, "%s: out of memory\n", who);
        return -1;
    }
    for (k = 0; k < nthr; k++)
        if (pthread_create(&th[k], NULL, worker, E)) break;
    if (k == 0) worker(E);           /* no thread could start: run here */
    nthr = k;
    for (k = 0; k < nthr; k++) pthread_join(th[k], NULL);
    pthread_mutex_destroy(&E->lock);
    free(th);
    return 0;
}

/* a run that failed is an error; a direction without a controller, and a run that
 * ended before the response window, are notes. 0, or -1 after saying why */
static int check_jobs(const eval_ctx *E, const results *R, const char *who)
{
    const options *o = E->o;
    int u, k;
    for (k = 0; k < E->njob; k++) {
        const job *J = &E->jobs[k];
        if (J->source != SRC_NONE && (J->status || !J->ran)) {
            fprintf(stderr, "%s: %s %d deg: %s\n", who, R->S.name[J->uff], 30 * J->dir,
                    J->err[0] ? J->err : "did not run");
            return -1;
        }
    }
    for (u = 0; u < R->S.nuff && !o->quiet; u++)
        for (k = 0; k < NDIR; k++) {
            const job *J = &E->jobs[u * NDIR + k];
            if (J->source == SRC_NONE)
                fprintf(stderr, "%s: note: %s has no controller for %d deg (nor its mirror %d deg)\n",
                        who, R->S.name[u], 30 * k, (int)stance_mirror_direction(30.0 * k));
            else if (J->ran && J->res.t_end < o->onset + STANCE_EVAL_RESP_T1 - 1e-9)
                fprintf(stderr, "%s: note: %s %d deg ended at %.3f s, before onset + 0.27 s: no Eq 13 value\n",
                        who, R->S.name[u], 30 * k, J->res.t_end);
        }
    return 0;
}

/* the tables and figures in --out. 0, or -1 (a write failed, said) */
static int write_results(const options *o, const results *R, const char *who)
{
    outdir od;
    od.dir = o->out;
    od.bad = 0;
    write_runs(&od, R);
    write_responses(&od, R);
    if (R->have_exp) write_table1(&od, R);
    write_fig6b(&od, R);
    write_table2(&od, R);
    write_figures(&od, R);
    if (od.bad) return -1;
    if (!R->have_exp)
        fprintf(stderr, "%s: no --experiment file: cosine similarities (Table 1, the similarity "
                        "column of Fig 6B) not computed. The human EMG tuning curves of Henry et al. "
                        "1998 are not shipped; give your own vectors (params/experiment/README.md).\n", who);
    return 0;
}

static int evaluate(const options *o, results *R, const char *who)
{
    char err[STANCE_ERR_MAX];
    stance_world *w;
    eval_ctx *E;
    int status = STANCE_EXIT_INPUT;

    memset(R, 0, sizeof *R);
    if (load_study(o, R, who)) return STANCE_EXIT_INPUT;
    w = stance_world_load(o->model, o->limits, o->contact, o->posture, err, sizeof err);
    if (!w) {
        fprintf(stderr, "%s: %s\n", who, err);
        return STANCE_EXIT_INPUT;
    }
    E = calloc(1, sizeof *E);
    if (!E) fprintf(stderr, "%s: out of memory\n", who);
    else if (!init_ctx(E, o, w, who) && !prepare_jobs(E, R, who) && !run_jobs(E, R, who)
             && !check_jobs(E, R, who)) {
        if (analyse(E, R)) fprintf(stderr, "%s: out of memory\n", who);
        else if (!write_results(o, R, who)) status = STANCE_EXIT_OK;
    }
    if (E) free_jobs(E->jobs, E->njob);
    free(E);
    stance_world_free(w);
    return status;
}

/* the text tables on stdout (beside the paper's for reproduce) */
/* which conditions stand: one letter per u_ff and direction */
static void print_stance(FILE *f, const results *R)
{
    char lab[300];
    const int w = uff_label_width(R), cw = R->robustness ? 6 : 4;   /* "Suahg" */
    int u, k;
    fprintf(f, "Stance per direction (Eq 11 over the run: S stood, F fell, - no controller");
    if (R->robustness)
        fprintf(f, "; R: stood, and stood again with the direction + 1 deg and with half the "
                   "tolerances (--robustness); after S or R, u: fell without the translation, a: "
                   "fell under a third of it (1 cm), h: fell when run on to %gx the duration, g: "
                   "fell with all its gains x%g or x%g",
                ROB_LONG_FACTOR, 1.0 + ROB_GAIN_STEP, 1.0 - ROB_GAIN_STEP);
    fprintf(f, ")\n");
    fprintf(f, "%-*s", w, "u_ff");
    for (k = 0; k < NDIR; k++) fprintf(f, " %*d", cw, 30 * k);
    fprintf(f, "\n");
    for (u = 0; u < R->S.nuff; u++) {
        uff_label(R, u, lab, sizeof lab);
        fprintf(f, "%-*s", w, lab);
        for (k = 0; k < NDIR; k++) {
            char c[8] = "-";
            if (R->ran[u][k]) c[0] = robust_at(R, u, k) ? 'R' : R->stood[u][k] ? 'S' : 'F';
            if (fell_unperturbed(R, u, k)) strcat(c, "u");
            if (stood_but_fell_in(R, u, k, ROB_SMALL)) strcat(c, "a");
            if (stood_but_fell_in(R, u, k, ROB_LONG)) strcat(c, "h");
            if (fell_with_gains_scaled(R, u, k)) strcat(c, "g");
            fprintf(f, " %*s", cw, c);
        }
        fprintf(f, "\n");
    }
    fprintf(f, "\n");
}

static int print_all(const results *R, int beside_paper)
{
    print_stance(stdout, R);
    if (R->have_exp) print_table1(stdout, R, beside_paper);
    else if (beside_paper) {
        print_table1(stdout, R, 1);
        printf("(our rows are '-': no experimental vectors, see params/experiment/README.md)\n");
    }
    printf("\n");
    print_fig6b(stdout, R);
    if (beside_paper) {
        int mi;
        printf("\npaper's Fig 6B, average similarity per muscle:");
        for (mi = 0; mi < NMUS; mi++) printf(" %s %.3f", stance_eval_muscle_abbr[mi], paper_t1_sim[mi]);
        printf("\n");
    }
    printf("\n");
    print_table2(stdout, R, beside_paper);
    if (fflush(stdout) == EOF || ferror(stdout)) {
        fprintf(stderr, "stance: writing to stdout failed\n");
        return STANCE_EXIT_INPUT;
    }
    return STANCE_EXIT_OK;
}

int stance_cmd_evaluate(int argc, char **argv)
{
    options o;
    results *R;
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
    static const char *const default_exp = "params/experiment/henry1998.txt";
    options o;
    results *R;
    int st = parse_options(argc, argv, &o, 1);
    if (st >= 0) return st;
    if (!is_dir(o.study) || !study_has_controllers(o.study)) {
        fprintf(stderr, "stance reproduce: %s/ has no controllers yet (no %s/<u_ff>/<deg>/best.txt): "
                        "run the parameter search first (README.md, \"Running a study\"). Nothing "
                        "to compare with the paper.\n", o.study, o.study);
        return STANCE_EXIT_INPUT;
    }
    if (!o.experiment && is_file(default_exp)) o.experiment = default_exp;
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
