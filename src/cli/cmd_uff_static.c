/* stance uff-static — feed-forward activations that hold the initial posture at rest
 * (static optimisation; include/stance/analysis/balance.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cmd.h"
#include "cli/options.h"
#include "stance/analysis/balance.h"

#define WHO "stance uff-static"

static void usage(FILE *f)
{
    const stance_cli_data *D = stance_cli_data_get();
    fprintf(f,
        "usage: stance uff-static -o FILE [--near UFF] [--norm X] [--min U] [--max U] [--per-muscle]\n"
        "                         [--model DIR] [--limits FILE] [--contact DIR] [--posture FILE]\n\n"
        "Static optimisation: the feed-forward activations u_ff whose muscle forces, with every\n"
        "fiber in static equilibrium, hold the posture at rest against gravity, the floor and\n"
        "the coordinate limits: the joint torques they produce equal the inverse dynamics of\n"
        "the posture at zero speed and acceleration (to 1e-6 N m on every joint coordinate).\n"
        "Of all such patterns it takes the one with the least sum of squared activations, or,\n"
        "with --near UFF, the one nearest to the u_ff file UFF (sum of squared differences),\n"
        "which keeps UFF's co-contraction and removes its net torques.\n\n"
        "  -o FILE        the u_ff file to write (params/uff format; accepted by --uff)\n"
        "  --near UFF     reference u_ff (default: all zero)\n"
        "  --norm X       co-contraction: the balanced pattern nearest to c UFF (or to c\n"
        "                 times all ones without --near), c found by bisection such that\n"
        "                 ||u_ff||^2 = X (over the muscle types; over the muscles with\n"
        "                 --per-muscle)\n"
        "  --min U        lowest activation (default 0; never below a muscle's minimum\n"
        "                 activation, 0.01 in gait2392)\n"
        "  --max U        highest activation (default 1)\n"
        "  --per-muscle   a value per muscle (default: one per right/left pair)\n"
        "  --model DIR    default %s\n"
        "  --limits FILE  coordinate limits replacing the model folder's\n"
        "  --contact DIR  default %s\n"
        "  --posture FILE default %s\n\n"
        "Prints per joint coordinate the torque required, what the muscles give at their\n"
        "lowest activation and at the solution, and a summary (||u_ff||^2 over the muscle\n"
        "types, the pelvis residual the muscles cannot remove) on stderr.\n\n"
        "Examples:\n"
        "  stance uff-static -o uff_static.txt\n"
        "  stance uff-static -o uff_n4.txt --norm 4\n\n"
        "exit status: 0 success, 1 bad input or no balancing activations, 2 usage error\n",
        D->model, D->contact, D->posture);
}

static void print_report(const stance_world *w, const stance_balance_report *rep,
                         int symmetric)
{
    const stance_model *m = w->m;
    int j;
    fprintf(stderr, "%-20s %12s %12s %12s\n", "coordinate", "required", "passive", "u_ff");
    for (j = 0; j < rep->njoint; j++) {
        int k = rep->joint_dof[j];
        fprintf(stderr, "%-20s %12.4f %12.4f %12.4f\n", m->coord_name[m->dof_coord[k]],
                rep->tau_req[k], rep->tau_passive[k], rep->tau_mus[k]);
    }
    fprintf(stderr, "rounds %d, QP iterations %d, joint residual %.2e N m\n",
            rep->rounds, rep->qp_iterations, rep->joint_residual);
    fprintf(stderr, "pelvis residual (the posture's own, no muscle can remove it) %.3g; "
            "muscles' pelvis rows %.2e\n", rep->base_residual, rep->muscle_base);
    fprintf(stderr, "||u_ff||^2 = %.6f (%s), distance^2 to the reference %.6f; "
            "%d muscles at the lower bound, %d at the upper\n",
            symmetric ? rep->sumsq / 2.0 : rep->sumsq,
            symmetric ? "sum over the muscle types" : "sum over the muscles",
            symmetric ? rep->dist2 / 2.0 : rep->dist2, rep->at_lower, rep->at_upper);
}

int stance_cmd_uff_static(int argc, char **argv)
{
    stance_cli_world wo;
    const char *near = NULL, *out = NULL;
    stance_balance_spec spec;
    stance_balance_report rep;
    stance_world *w = NULL;
    double u[STANCE_MAX_MTU], uref[STANCE_MAX_MTU], norm = 0.0, scale = 0.0;
    char err[STANCE_ERR_MAX], line[3][600];
    const char *comment[3];
    int i, status = STANCE_EXIT_INPUT;
    stance_balance_spec_default(&spec);
    stance_cli_world_default(&wo, 0);
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], **str, *v;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(stdout); return STANCE_EXIT_OK; }
        if (!strcmp(a, "--per-muscle")) { spec.symmetric = 0; continue; }
        str = !strcmp(a, "--near") ? &near : !strcmp(a, "-o") ? &out
                                            : stance_cli_world_option(&wo, a);
        if (!str && strcmp(a, "--min") && strcmp(a, "--max") && strcmp(a, "--norm")) {
            fprintf(stderr, WHO ": unknown option '%s'\n", a);
            usage(stderr);
            return STANCE_EXIT_USAGE;
        }
        if (!(v = stance_cli_value(argc, argv, &i, WHO))) {
            usage(stderr);
            return STANCE_EXIT_USAGE;
        }
        if (str) {
            *str = v;
        } else if (strcmp(a, "--norm")) {
            if (stance_cli_fraction(WHO, a, v, !strcmp(a, "--min") ? &spec.umin : &spec.umax))
                return STANCE_EXIT_USAGE;
        } else if (stance_cli_parse(v, STANCE_CLI_RANGE, &norm) || !(norm > 0.0 && norm < 1e6)) {
            fprintf(stderr, WHO ": --norm: expected a positive number, got '%s'\n", v);
            return STANCE_EXIT_USAGE;
        }
    }
    if (!out) {
        fprintf(stderr, WHO ": -o FILE is required\n");
        usage(stderr);
        return STANCE_EXIT_USAGE;
    }
    if (spec.umin > spec.umax) {
        fprintf(stderr, WHO ": --min %g is above --max %g\n", spec.umin, spec.umax);
        return STANCE_EXIT_USAGE;
    }
    w = stance_cli_world_load(&wo, WHO);
    if (!w) return STANCE_EXIT_INPUT;
    if (near) {
        if (stance_uff_load(near, w->m, uref, err, sizeof err)) {
            fprintf(stderr, WHO ": %s\n", err);
            goto done;
        }
        spec.uref = uref;
    }
    if (norm > 0.0 ? stance_balance_uff_norm(w, &spec, norm, u, &scale, &rep, err, sizeof err)
                   : stance_balance_uff(w, &spec, u, &rep, err, sizeof err)) {
        fprintf(stderr, WHO ": %s\n", err);
        goto done;
    }
    print_report(w, &rep, spec.symmetric);
    if (norm > 0.0) fprintf(stderr, "reference scale c = %.9g\n", scale);
    snprintf(line[0], sizeof line[0], "source: stance uff-static: static balance of %s "
             "(model %s, contact %s%s%s)", wo.posture, wo.model, wo.contact,
             wo.limits ? ", limits " : "", wo.limits ? wo.limits : "");
    if (norm > 0.0)
        snprintf(line[1], sizeof line[1], "the pattern in [%g, %g] whose muscle forces hold the "
                 "posture at rest nearest to %.9g x %s (--norm %g)", spec.umin, spec.umax, scale,
                 near ? near : "all ones", norm);
    else
        snprintf(line[1], sizeof line[1], "the %s pattern in [%g, %g] whose muscle forces hold "
                 "the posture at rest; %s", near ? "nearest" : "least-squares", spec.umin,
                 spec.umax, near ? near : "reference 0");
    snprintf(line[2], sizeof line[2], "||u_ff||^2 = %.6f (sum of squares over the muscle %s); "
             "joint torque residual %.2e N m", spec.symmetric ? rep.sumsq / 2.0 : rep.sumsq,
             spec.symmetric ? "types" : "s", rep.joint_residual);
    for (i = 0; i < 3; i++) comment[i] = line[i];
    if (stance_uff_write(out, w->m, u, comment, 3, err, sizeof err)) {
        fprintf(stderr, WHO ": %s\n", err);
        goto done;
    }
    status = STANCE_EXIT_OK;
done:
    stance_world_free(w);
    return status;
}
