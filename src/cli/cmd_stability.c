/* stance stability — the growth rate of the standing equilibrium under the delayed
 * feedback loop (include/stance/analysis/stability.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cmd.h"
#include "cli/options.h"
#include "stance/sim/world.h"
#include "stance/analysis/stability.h"
#include "stance/sim/stiff.h"

#define WHO "stance stability"

static void usage(FILE *f)
{
    const stance_cli_data *D = stance_cli_data_get();
    fprintf(f,
        "usage: stance stability [--controller FILE] [--delay S] [--model DIR] [--limits FILE]\n"
        "                        [--contact DIR] [--posture FILE] [--eps X] [--segment S]\n"
        "                        [--duration S] [--transient S] [--seed N] [--max-residual X]\n"
        "                        [--rtol X] [--atol X] [--method dopri5|ros2] [--step S]\n"
        "                        [--segments] [--quiet]\n\n"
        "Linear stability of quiet stance: the growth rate sigma (1/s) of the leading mode of\n"
        "the closed loop (body, muscles, delayed PD feedback) linearised about the initial\n"
        "posture at rest, on a floor that stands still. sigma < 0: small deviations decay as\n"
        "e^(sigma t); sigma > 0: the posture is unstable and the body leaves it even without\n"
        "a perturbation. Found by integrating a deviation of size eps and scaling it (with its\n"
        "delay history) back to eps every segment; the rate is the mean log growth per second\n"
        "after the transient. The posture must be an equilibrium: a u_ff from\n"
        "`stance uff-static` holds it, an Eq 7 u_ff does not.\n\n"
        "  --controller FILE  controller (default %s)\n"
        "  --delay S          set tau_fb = tau_trans = S (default: the controller file's)\n"
        "  --model DIR        default %s\n"
        "  --limits FILE      coordinate limits replacing the model folder's\n"
        "  --contact DIR      default %s\n"
        "  --posture FILE     default %s\n"
        "  --eps X            deviation size (rad, rad with speeds x 0.1 s) [1e-6]\n"
        "  --segment S        time between renormalisations [0.1]\n"
        "  --duration S       total time [8]\n"
        "  --transient S      time before the rate is averaged [half the duration]\n"
        "  --seed N           seed of the initial deviation (a random velocity) [1]\n"
        "  --max-residual X   largest |qdd| at t = 0 accepted as an equilibrium [1e-3]\n"
        "  --rtol X, --atol X tolerances of a normal run (the deviation's atol is\n"
        "                     1e-4 eps; rtol is used as is) [1e-4, 1e-5]\n"
        "  --method ros2      integrate the deviation with ROS2 at fixed steps of --step S\n"
        "                     [0.001] (the floor implicit; about twice as fast, see\n"
        "                     README) instead of DOPRI5 with error control on it\n"
        "  --segments         also print the growth rate of every segment\n"
        "  --quiet            no mode table on stderr\n\n"
        "Prints on stdout:\n"
        "  rate R rate_first R1 rate_second R2 freq F dominant COORD residual X steps N\n"
        "  evaluations N wall_s W\n"
        "(R1, R2: the rate over the two halves of the window, a convergence check; F, Hz:\n"
        "the dominant coordinate's sign changes / 2 per second), and on stderr the shape\n"
        "of the mode: the coordinates with the largest deviation, signed, largest = 1.\n\n"
        "Examples:\n"
        "  stance stability --duration 2\n"
        "  stance stability --controller params/controller/default.txt --delay 0.04\n\n"
        "exit status: 0 success, 1 bad input (not an equilibrium...), 2 usage error\n",
        D->controller, D->model, D->contact, D->posture);
}

typedef struct {
    const char *controller;
    stance_cli_world world;      /* --model, --limits, --contact, --posture */
    double delay, max_residual, rtol, atol, step;
    stance_growth_opts g;
    unsigned long seed;
    int segments, quiet, ros2;
} options;

static int parse_options(int argc, char **argv, options *o)
{
    double seed = 1.0;
    const stance_cli_num num[] = {
        { "--delay", &o->delay }, { "--eps", &o->g.eps }, { "--segment", &o->g.segment },
        { "--duration", &o->g.duration }, { "--transient", &o->g.transient },
        { "--seed", &seed }, { "--max-residual", &o->max_residual }, { "--rtol", &o->rtol },
        { "--atol", &o->atol }, { "--step", &o->step }
    };
    int i;
    memset(o, 0, sizeof *o);
    stance_cli_world_default(&o->world, 0);
    o->controller = stance_cli_data_get()->controller;
    o->delay = -1.0;
    o->max_residual = 1e-3;
    o->rtol = 1e-4;
    o->atol = 1e-5;
    stance_growth_defaults(&o->g);
    if (stance_cli_help_requested(argc, argv)) {
        usage(stdout);
        return fflush(stdout) == EOF ? STANCE_EXIT_INPUT : STANCE_EXIT_OK;
    }
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], **str = NULL, *v;
        double *dst = NULL;
        if (!strcmp(a, "--segments")) { o->segments = 1; continue; }
        if (!strcmp(a, "--quiet")) { o->quiet = 1; continue; }
        if (!strcmp(a, "--method")) {
            if (i + 1 >= argc || (strcmp(argv[i + 1], "dopri5") && strcmp(argv[i + 1], "ros2"))) {
                fprintf(stderr, WHO ": --method: expected dopri5 or ros2\n");
                return STANCE_EXIT_USAGE;
            }
            o->ros2 = !strcmp(argv[++i], "ros2");
            continue;
        }
        if (!strcmp(a, "--controller")) str = &o->controller;
        else str = stance_cli_world_option(&o->world, a);
        if (!str) dst = stance_cli_num_find(num, (int)(sizeof num / sizeof num[0]), a);
        if (!str && !dst) {
            fprintf(stderr, WHO ": %s '%s'\n", a[0] == '-' ? "unknown option" : "unexpected argument", a);
            usage(stderr);
            return STANCE_EXIT_USAGE;
        }
        if (!(v = stance_cli_value(argc, argv, &i, WHO))) return STANCE_EXIT_USAGE;
        if (str) *str = v;
        else if (stance_cli_number(WHO, a, v, 0, dst)) return STANCE_EXIT_USAGE;
    }
    for (i = 1; i < argc; i++)
        if (!strcmp(argv[i], "--transient")) break;
    if (i == argc) o->g.transient = 0.5 * o->g.duration;
    {
        const char *why = NULL;
        if (o->delay != -1.0 && !(o->delay >= 0)) why = "--delay must be >= 0";
        else if (!(o->g.eps > 0 && o->g.eps <= 1e-2)) why = "--eps must be in (0, 0.01]";
        else if (!(o->g.segment > 0)) why = "--segment must be > 0";
        else if (!(o->g.duration >= o->g.segment)) why = "--duration must be >= --segment";
        else if (o->g.duration / o->g.segment > STANCE_GROWTH_MAX_SEG + 0.5)
            why = "--duration / --segment: at most 4096 segments";
        else if (!(o->g.transient >= 0 && o->g.transient < o->g.duration))
            why = "--transient must be >= 0 and < --duration";
        else if (!(seed >= 0 && seed <= 4294967295.0 && seed == floor(seed)))
            why = "--seed must be an integer in [0, 2^32 - 1]";
        else if (!(o->max_residual > 0)) why = "--max-residual must be > 0";
        else if (!(o->rtol > 0)) why = "--rtol must be > 0";
        else if (!(o->atol > 0)) why = "--atol must be > 0";
        else if (!(o->step >= 0 && o->step <= 0.01) || (o->step > 0 && !o->ros2))
            why = "--step S (in (0, 0.01] s) goes with --method ros2";
        if (why) {
            fprintf(stderr, WHO ": %s\n", why);
            return STANCE_EXIT_USAGE;
        }
    }
    o->seed = (unsigned long)seed;
    if (o->ros2 && o->step == 0) o->step = STANCE_ROS2_STEP;
    return -1;
}

/* the measured coordinates by decreasing |mode|, at most 8 of them */
static void print_mode(const stance_model *m, const stance_stability *st)
{
    int order[STANCE_MAX_COORD], n = st->nmeasured, i, j;
    for (i = 0; i < n; i++) order[i] = i;
    for (i = 1; i < n; i++)
        for (j = i; j > 0 && fabs(st->mode[order[j]]) > fabs(st->mode[order[j - 1]]); j--) {
            int t = order[j];
            order[j] = order[j - 1];
            order[j - 1] = t;
        }
    fprintf(stderr, "%-22s %10s %10s\n", "coordinate", "mode", "freq_Hz");
    for (i = 0; i < n && i < 8; i++) {
        int k = order[i];
        fprintf(stderr, "%-22s %10.4f %10.3g\n",
                m->coord_name[m->dof_coord[st->measured[k]]], st->mode[k], st->freq[k]);
    }
}

int stance_cmd_stability(int argc, char **argv)
{
    options o;
    stance_world *w = NULL;
    stance_controller *ctl = NULL;
    stance_sim_settings set;
    stance_sim *s = NULL;
    stance_run *r = NULL;
    stance_stability *st = NULL;
    char err[STANCE_ERR_MAX];
    int i, status = STANCE_EXIT_INPUT;
    i = parse_options(argc, argv, &o);
    if (i >= 0) return i;
    w = stance_cli_world_load(&o.world, WHO);
    if (!w) return STANCE_EXIT_INPUT;
    ctl = stance_cli_controller_load(o.controller, w, WHO);
    if (!ctl) goto done;
    if (o.delay >= 0) ctl->tau_fb = ctl->tau_trans = o.delay;
    stance_sim_settings_default(&set);
    set.perturbed = 0;
    set.duration = o.g.duration;
    set.rtol = o.rtol;
    set.atol = o.atol;
    if (o.ros2) {
        set.method = STANCE_INT_ROS2;
        set.h = o.step;
    }
    s = stance_world_sim(w, ctl, &set, err, sizeof err);
    if (!s) { fprintf(stderr, WHO ": %s\n", err); goto done; }
    r = stance_run_create(s);
    st = malloc(sizeof *st);
    if (!r || !st) { fprintf(stderr, WHO ": out of memory\n"); goto done; }
    if (stance_stability_analyze(r, &o.g, o.seed, o.max_residual, st, err, sizeof err)) {
        fprintf(stderr, WHO ": %s: %s\n", o.controller, err);
        goto done;
    }
    if (!o.quiet) print_mode(w->m, st);
    printf("rate %.6g rate_first %.6g rate_second %.6g freq %.3g dominant %s residual %.3g "
           "steps %ld evaluations %ld wall_s %.3g\n", st->g.rate, st->g.rate_first,
           st->g.rate_second, st->freq[st->dominant],
           w->m->coord_name[w->m->dof_coord[st->measured[st->dominant]]], st->residual,
           st->steps, st->evaluations, st->wall_s);
    if (o.segments)
        for (i = 0; i < st->g.nseg; i++)
            printf("segment %d t_end %.6g rate %.6g\n", i + 1, (i + 1) * o.g.segment,
                   st->g.seg_rate[i]);
    if (fflush(stdout) == EOF || ferror(stdout)) {
        fprintf(stderr, WHO ": writing to stdout failed\n");
        goto done;
    }
    status = STANCE_EXIT_OK;
done:
    free(st);
    stance_run_free(r);
    free(s);
    free(ctl);
    stance_world_free(w);
    return status;
}
