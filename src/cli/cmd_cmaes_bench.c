/* stance cmaes-bench FUNC [options] — runs the embedded CMA-ES (src/search/cmaes.c) on a
 * classic test function and reports its progress and the evaluations it needed. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cmd.h"
#include "stance/base/parse.h"
#include "stance/search/cmaes.h"

static void usage(FILE *f)
{
    fprintf(f,
        "usage: stance cmaes-bench FUNC [--dim 22] [--lambda 18] [--seed 1] [--target 1e-10]\n"
        "                          [--sigma 0.5] [--max-evals N] [--every 50]\n\n"
        "Minimises FUNC with the built-in CMA-ES until the best cost is below the target:\n"
        "  sphere      f = sum x_i^2, from x0 = 0.3 (all coordinates)\n"
        "  ellipsoid   f = sum 10^(6 i / (n - 1)) x_i^2 (condition 1e6), from x0 = 0.3\n"
        "  rosenbrock  f = sum 100 (x_i^2 - x_{i+1})^2 + (1 - x_i)^2, from x0 = 0\n"
        "Options: --dim n, --lambda population size (0: 4 + 3 ln n), --seed RNG seed,\n"
        "--target cost to reach, --sigma initial step size, --max-evals evaluation budget\n"
        "(default 100 + 150 (n + 3)^2 / sqrt(lambda) generations), --every print a progress\n"
        "line every so many generations.\n\n"
        "Prints progress lines 'gen G evals E best F sigma S cond C' and ends with the line\n"
        "'evaluations N' (whole generations, up to the one that reached the target).\n\n"
        "Examples:\n"
        "  stance cmaes-bench rosenbrock --dim 10\n"
        "  stance cmaes-bench sphere --seed 2\n\n"
        "exit status: 0 target reached, 1 stopped before reaching it, 2 usage error\n");
}

static double bench_fun(int which, int n, const double *x)
{
    double f = 0.0;
    int i;
    if (which == 0) {
        for (i = 0; i < n; i++) f += x[i] * x[i];
    } else if (which == 1) {
        for (i = 0; i < n; i++)
            f += (n > 1 ? pow(10.0, 6.0 * i / (n - 1)) : 1.0) * x[i] * x[i];
    } else {
        for (i = 0; i + 1 < n; i++) {
            double a = x[i] * x[i] - x[i + 1], b = 1.0 - x[i];
            f += 100.0 * a * a + b * b;
        }
    }
    return f;
}

static const char *const bench_name[3] = { "sphere", "ellipsoid", "rosenbrock" };

/* the command line */
typedef struct {
    long dim, lambda, seed, max_evals, every;
    double target, sigma;
    int which;                   /* index into bench_name */
} bench_options;

/* an option and its value into o; 0, or -1 after saying why */
static int bench_option(const char *a, const char *v, bench_options *o)
{
    int bad;
    if (!v) {
        fprintf(stderr, "stance cmaes-bench: option '%s' needs a value\n", a);
        return -1;
    }
    if (!strcmp(a, "--dim")) bad = stance_parse_long(v, 1, 10000, &o->dim);
    else if (!strcmp(a, "--lambda")) bad = stance_parse_long(v, 0, 1000000, &o->lambda);
    else if (!strcmp(a, "--seed")) bad = stance_parse_long(v, 0, 2147483647L, &o->seed);
    else if (!strcmp(a, "--max-evals")) bad = stance_parse_long(v, 1, 2147483647L, &o->max_evals);
    else if (!strcmp(a, "--every")) bad = stance_parse_long(v, 1, 2147483647L, &o->every);
    else if (!strcmp(a, "--target")) bad = stance_parse_double(v, &o->target);
    else if (!strcmp(a, "--sigma")) bad = stance_parse_double(v, &o->sigma) || !(o->sigma > 0);
    else {
        fprintf(stderr, "stance cmaes-bench: unknown option '%s'\n", a);
        return -1;
    }
    if (bad) fprintf(stderr, "stance cmaes-bench: bad value '%s' for %s\n", v, a);
    return bad ? -1 : 0;
}

/* the command line into o; -1 to go on, else the exit status (--help: 0) */
static int bench_parse(int argc, char **argv, bench_options *o)
{
    const char *func = NULL;
    int i, options = 1;
    o->dim = 22; o->lambda = 18; o->seed = 1; o->max_evals = 0; o->every = 50;
    o->target = 1e-10; o->sigma = 0.5; o->which = -1;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (options && (!strcmp(a, "--help") || !strcmp(a, "-h"))) {
            usage(stdout);
            if (fflush(stdout) == EOF || ferror(stdout)) {
                perror("stance cmaes-bench: writing to stdout");
                return STANCE_EXIT_INPUT;
            }
            return STANCE_EXIT_OK;
        }
        if (options && !strcmp(a, "--")) { options = 0; continue; }
        if (options && a[0] == '-' && a[1] != '\0') {
            if (bench_option(a, v, o)) { usage(stderr); return STANCE_EXIT_USAGE; }
            i++;
            continue;
        }
        if (func) {
            fprintf(stderr, "stance cmaes-bench: too many arguments\n");
            usage(stderr);
            return STANCE_EXIT_USAGE;
        }
        func = a;
    }
    if (!func) {
        fprintf(stderr, "stance cmaes-bench: expected FUNC (sphere, ellipsoid, rosenbrock)\n");
        usage(stderr);
        return STANCE_EXIT_USAGE;
    }
    for (i = 0; i < 3; i++)
        if (!strcmp(func, bench_name[i])) o->which = i;
    if (o->which < 0) {
        fprintf(stderr, "stance cmaes-bench: unknown function '%s' (sphere, ellipsoid, "
                "rosenbrock)\n", func);
        usage(stderr);
        return STANCE_EXIT_USAGE;
    }
    if (o->lambda == 1) {
        fprintf(stderr, "stance cmaes-bench: --lambda must be 0 (default) or >= 2\n");
        return STANCE_EXIT_USAGE;
    }
    return -1;
}

/* ask, evaluate, tell until a stop criterion, with a line every o->every generations;
 * the exit status (1 if the target was not reached) */
static int bench_run(const bench_options *o, stance_cmaes *es, double *X, double *F)
{
    long lambda = stance_cmaes_lambda(es), dim = o->dim;
    char why[160];
    printf("# cmaes-bench %s: n = %ld, lambda = %ld, mu_eff = %.3f, sigma0 = %g, seed = %ld, "
           "target %g\n", bench_name[o->which], dim, lambda, es->mueff, o->sigma, o->seed,
           o->target);
    while (!stance_cmaes_stop(es)) {
        int k;
        long g;
        stance_cmaes_ask(es, X);
        for (k = 0; k < lambda; k++) F[k] = bench_fun(o->which, (int)dim, X + (size_t)k * dim);
        stance_cmaes_tell(es, F);
        g = stance_cmaes_generation(es);
        if (g % o->every == 0 || g == 1 || stance_cmaes_stop(es))
            printf("gen %6ld evals %8ld best %.6e sigma %.3e cond %.2e\n", g,
                   stance_cmaes_evaluations(es), stance_cmaes_best_f(es),
                   stance_cmaes_sigma(es), stance_cmaes_condition(es));
    }
    stance_cmaes_stop_text(stance_cmaes_stop(es), why, sizeof why);
    printf("# stop: %s\n", why);
    printf("evaluations %ld\n", stance_cmaes_evaluations(es));
    if (stance_cmaes_best_f(es) <= o->target) return STANCE_EXIT_OK;
    fprintf(stderr, "stance cmaes-bench: stopped (%s) at f = %.6e, target %g not reached\n",
            why, stance_cmaes_best_f(es), o->target);
    return STANCE_EXIT_INPUT;
}

int stance_cmd_cmaes_bench(int argc, char **argv)
{
    bench_options b;
    stance_cmaes_opts o;
    stance_cmaes *es = NULL;
    double *x0 = NULL, *X = NULL, *F = NULL;
    char err[256];
    int i, status = bench_parse(argc, argv, &b);

    if (status >= 0) return status;
    stance_cmaes_opts_default(&o);
    o.lambda = (int)b.lambda;
    o.seed = (uint64_t)b.seed;
    o.sigma0 = b.sigma;
    o.ftarget = b.target;
    o.max_evals = b.max_evals;
    status = STANCE_EXIT_INPUT;
    x0 = malloc(sizeof(double) * (size_t)b.dim);
    if (x0) {
        for (i = 0; i < b.dim; i++) x0[i] = b.which == 2 ? 0.0 : 0.3;
        es = stance_cmaes_create((int)b.dim, x0, &o, err, sizeof err);
        if (!es) fprintf(stderr, "stance cmaes-bench: %s\n", err);
    }
    if (es) {
        long lambda = stance_cmaes_lambda(es);
        X = malloc(sizeof(double) * (size_t)b.dim * (size_t)lambda);
        F = malloc(sizeof(double) * (size_t)lambda);
    }
    if (!x0 || (es && (!X || !F))) {
        fprintf(stderr, "stance cmaes-bench: out of memory\n");
    } else if (es) {
        status = bench_run(&b, es, X, F);
        if (fflush(stdout) == EOF || ferror(stdout)) {
            perror("stance cmaes-bench: writing to stdout");
            status = STANCE_EXIT_INPUT;
        }
    }
    stance_cmaes_free(es);
    free(x0);
    free(X);
    free(F);
    return status;
}
