/* stance — what the commands' command lines share (src/cli/options.h). */
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cmd.h"
#include "cli/options.h"
#include "stance/base/parse.h"

/* ------------------------------------------------------------ numbers */

int stance_cli_parse(const char *s, int flags, double *v)
{
    char *end;
    double x;
    if (stance_parse_double(s, v) == 0) return 0;
    if (!flags || !s) return -1;
    /* not finite, or out of range: what the flags accept */
    errno = 0;
    x = strtod(s, &end);
    if (end == s || *end || x != x) return -1;
    if (errno == ERANGE ? !(flags & STANCE_CLI_RANGE) : !(flags & STANCE_CLI_INF)) return -1;
    *v = x;
    return 0;
}

int stance_cli_number(const char *who, const char *opt, const char *s, int flags, double *v)
{
    if (stance_cli_parse(s, flags, v) == 0) return 0;
    fprintf(stderr, "%s: %s: expected a number, got '%s'\n", who, opt, s);
    return -1;
}

int stance_cli_fraction(const char *who, const char *opt, const char *s, double *v)
{
    double x = 0.0;
    if (stance_cli_parse(s, STANCE_CLI_RANGE, &x) == 0 && x >= 0.0 && x <= 1.0) {
        *v = x;
        return 0;
    }
    fprintf(stderr, "%s: %s: expected a number in [0, 1], got '%s'\n", who, opt, s);
    return -1;
}

double *stance_cli_num_find(const stance_cli_num *t, int n, const char *a)
{
    int k;
    for (k = 0; k < n; k++)
        if (!strcmp(a, t[k].name)) return t[k].dst;
    return NULL;
}

const char *stance_cli_value(int argc, char **argv, int *i, const char *who)
{
    if (*i + 1 >= argc) {
        fprintf(stderr, "%s: %s needs a value\n", who, argv[*i]);
        return NULL;
    }
    return argv[++*i];
}

int stance_cli_help_requested(int argc, char **argv)
{
    int i;
    for (i = 1; i < argc; i++)
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) return 1;
    return 0;
}

/* ------------------------------------------------------------ the data folder */

/* the data folder and its defaults (options.h): set once by main, before any command */
static stance_cli_data data = {
    "params", 1, "", "params/model/gait2392_70", "params/contact",
    "params/posture/quiet_stance.txt", "params/limits/demers2017.txt",
    "params/controller/default.txt", "params/controller/zero-delay-p2d2.txt", "params/study",
    "params/experiment/henry1998.txt"
};

int stance_cli_data_init(const char *given, const char *argv0)
{
    static const struct { size_t off; const char *rel; } def[] = {
        { offsetof(stance_cli_data, model), "model/gait2392_70" },
        { offsetof(stance_cli_data, contact), "contact" },
        { offsetof(stance_cli_data, posture), "posture/quiet_stance.txt" },
        { offsetof(stance_cli_data, limits), "limits/demers2017.txt" },
        { offsetof(stance_cli_data, controller), "controller/default.txt" },
        { offsetof(stance_cli_data, zero_delay), "controller/zero-delay-p2d2.txt" },
        { offsetof(stance_cli_data, study), "study" },
        { offsetof(stance_cli_data, experiment), "experiment/henry1998.txt" }
    };
    char err[STANCE_DATA_PATH];
    size_t k;
    int st = stance_data_find(given, argv0, data.dir, sizeof data.dir, err, sizeof err);
    if (st < 0) {
        fprintf(stderr, "stance: %s%s\n", given ? "--data " : STANCE_DATA_ENV "=", err);
        return -1;
    }
    data.found = st == 0;
    memcpy(data.why, st ? err : "", st ? sizeof err : 1);
    for (k = 0; k < sizeof def / sizeof def[0]; k++)
        if (stance_data_join((char *)&data + def[k].off, STANCE_DATA_PATH, data.dir, def[k].rel,
                             err, sizeof err)) {
            fprintf(stderr, "stance: %s\n", err);
            return -1;
        }
    return 0;
}

const stance_cli_data *stance_cli_data_get(void)
{
    return &data;
}

void stance_cli_data_hint(const char *who)
{
    if (!data.found)
        fprintf(stderr, "%s: note: %s: give the data folder with --data DIR or %s=DIR\n", who,
                data.why, STANCE_DATA_ENV);
}

/* ------------------------------------------------------------ the world */

void stance_cli_world_default(stance_cli_world *w, int with_setup)
{
    memset(w, 0, sizeof *w);
    w->model = data.model;
    w->limits = NULL;
    w->contact = data.contact;
    w->posture = data.posture;
    w->with_setup = with_setup;
}

/* the four slots in setup.h's key order */
static void world_slots(stance_cli_world *w, const char **slot[STANCE_SETUP_NKEY])
{
    slot[STANCE_SETUP_MODEL] = &w->model;
    slot[STANCE_SETUP_LIMITS] = &w->limits;
    slot[STANCE_SETUP_CONTACT] = &w->contact;
    slot[STANCE_SETUP_POSTURE] = &w->posture;
}

const char **stance_cli_world_option(stance_cli_world *w, const char *a)
{
    if (!strcmp(a, "--model")) return &w->model;
    if (!strcmp(a, "--limits")) return &w->limits;
    if (!strcmp(a, "--contact")) return &w->contact;
    if (!strcmp(a, "--posture")) return &w->posture;
    if (w->with_setup && !strcmp(a, "--setup")) return &w->setup_file;
    return NULL;
}

void stance_cli_world_mark(stance_cli_world *w, const char **str)
{
    const char **slot[STANCE_SETUP_NKEY];
    world_slots(w, slot);
    stance_setup_mark_given(slot, w->given, str);
}

int stance_cli_world_setup(stance_cli_world *w, const char *who, FILE *notes)
{
    const char **slot[STANCE_SETUP_NKEY];
    if (!w->setup_file) return 0;
    world_slots(w, slot);
    if (stance_setup_option(w->setup_file, data.dir, &w->setup, slot, w->given, who, notes) == 0)
        return 0;
    stance_cli_data_hint(who);
    return -1;
}

stance_world *stance_cli_world_load(const stance_cli_world *w, const char *who)
{
    char err[STANCE_ERR_MAX];
    stance_world *world = stance_world_load(w->model, w->limits, w->contact, w->posture, err,
                                            sizeof err);
    if (!world) {
        fprintf(stderr, "%s: %s\n", who, err);
        stance_cli_data_hint(who);
    }
    return world;
}

stance_controller *stance_cli_controller_load(const char *path, const stance_world *w,
                                              const char *who)
{
    char err[STANCE_ERR_MAX];
    stance_controller *ctl = calloc(1, sizeof *ctl);
    if (!ctl) {
        fprintf(stderr, "%s: out of memory\n", who);
        return NULL;
    }
    if (stance_controller_load(path, w->m, ctl, err, sizeof err)) {
        fprintf(stderr, "%s: %s\n", who, err);
        stance_cli_data_hint(who);
        free(ctl);
        return NULL;
    }
    return ctl;
}

/* ------------------------------------------------------------ interruption */

/* the signal that asked the running command to stop (0: none) — see options.h */
static volatile sig_atomic_t stop_signal = 0;

static void on_signal(int sig)
{
    stop_signal = sig;
}

const volatile sig_atomic_t *stance_cli_signals_catch(stance_cli_signals *saved)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND | SA_RESTART;
    stop_signal = 0;
    sigaction(SIGINT, &sa, &saved->old_int);
    sigaction(SIGTERM, &sa, &saved->old_term);
    return &stop_signal;
}

void stance_cli_signals_restore(const stance_cli_signals *saved)
{
    sigaction(SIGINT, &saved->old_int, NULL);
    sigaction(SIGTERM, &saved->old_term, NULL);
}

/* ------------------------------------------------------------ helpers */

void stance_cli_file_stem(const char *path, char *buf, size_t len)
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

double stance_cli_direction(const char *who, double deg, int quiet)
{
    double d = fmod(deg, 360.0);
    if (d < 0) d += 360.0;
    if (d >= 360.0) d = 0.0;            /* -1e-17 + 360 rounds to 360 */
    if (d != deg && !quiet)
        fprintf(stderr, "%s: note: direction %g deg taken as %g deg\n", who, deg, d);
    return d;
}

int stance_cli_run_dir_arg(const char *who, const char *a, int literal, const char **dir,
                           void (*usage)(FILE *))
{
    if (!literal && a[0] == '-' && a[1]) {
        fprintf(stderr, "%s: unknown option '%s'\n", who, a);
        usage(stderr);
        return STANCE_EXIT_USAGE;
    }
    if (*dir) {
        fprintf(stderr, "%s: unexpected argument '%s' (one RUN_DIR)\n", who, a);
        usage(stderr);
        return STANCE_EXIT_USAGE;
    }
    *dir = a;
    return 0;
}

int stance_cli_run_dir_given(const char *who, const char *dir, void (*usage)(FILE *))
{
    if (dir) return 0;
    fprintf(stderr, "%s: expected RUN_DIR, a folder of `stance simulate --out`\n", who);
    usage(stderr);
    return STANCE_EXIT_USAGE;
}
