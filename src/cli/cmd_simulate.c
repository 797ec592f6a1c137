/* stance simulate — one perturbed-stance simulation (include/stance/sim/sim.h): builds the
 * simulation from the model, contact, controller and posture files, runs it, prints a
 * one-line summary and, with --out DIR, writes OpenSim Storage files of the run and a
 * summary.txt. Every output file is written atomically (temporary file, fsync, rename).
 *
 * Centre of pressure (contact.sto). The wrench of a foot is (M about the ground origin,
 * F). On the floor plane y = h the point p = (p_x, h, p_z) about which the horizontal
 * moment vanishes solves M - p x F = (0, T_y, 0):
 *     p_x = (M_z + h F_x) / F_y,   p_z = (h F_z - M_x) / F_y,
 *     T_y = M_y - (p_z F_x - p_x F_z)     (the free moment about the vertical).
 * Every elastic-foundation force acts at a point of that plane, so p is the mean of the
 * contact points weighted by their (positive) normal forces: it lies under the foot. A
 * foot carrying no more than COP_MIN_FY is off the floor: its row has zero force and
 * moment, and the last centre of pressure it had (or, before its first contact, the
 * projection of its body origin onto the floor), so the file never holds a NaN. */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli/cmd.h"
#include "cli/options.h"

/* --method implicit: semi-implicit Euler with implicit contact damping (sim.h) */
#define STANCE_METHOD_IMPLICIT 100
#include "stance/base/clock.h"
#include "stance/base/error.h"
#include "stance/base/file.h"
#include "stance/contact/contact.h"
#include "stance/control/controller.h"
#include "stance/integrate/integrator.h"
#include "stance/io/storage.h"
#include "stance/sim/setup.h"
#include "stance/sim/world.h"
#include "stance/sim/perturb.h"
#include "stance/sim/sim.h"
#include "stance/sim/stiff.h"
#include "stance/view/animate.h"

#define WHO "stance simulate"
#define LABEL_MAX 128           /* bytes of one column label                         */
#define COP_MIN_FY 1e-6         /* N: a foot carrying less is off the floor           */
#define MAX_ROWS 10000000.0     /* duration / output_dt above this is refused        */
#define MAX_TABLE_BYTES 1073741824.0   /* the recorded tables are held in memory: 1 GiB */
#define STANCE_STUDY_DIR_STEP 30.0     /* degrees between the study's directions        */

#define DEFAULT_STUDY "knee_limit/paper_40"  /* of the data folder's study/: the default
                                                 controller's study                  */
#define DEFAULT_UFF_NORM 4.97   /* ||u_ff||^2 of the default study controller         */

/* the Storage tables written with --out */
enum { T_STATES, T_ACT, T_CTRL, T_FORCE, T_CONTACT, T_PLATFORM, T_COM, NTAB };
static const char *const tab_file[NTAB] = {
    "states.sto", "activations.sto", "controls.sto", "muscle_forces.sto", "contact.sto",
    "platform.sto", "com.sto"
};
static const char *const tab_name[NTAB] = {
    "states", "activations", "controls", "muscle_forces", "contact", "platform", "com"
};

/* the default controller (in the data folder): default.txt if it exists, else the
 * zero-delay one */
static const char *controller_default(void)
{
    const stance_cli_data *D = stance_cli_data_get();
    return stance_is_file(D->controller) ? D->controller : D->zero_delay;
}

static void usage(FILE *f)
{
    const stance_cli_data *D = stance_cli_data_get();
    fprintf(f,
        "usage: stance simulate [--uff-norm N] [--study DIR] [--zero-delay] [--controller FILE]\n"
        "                       [--model DIR] [--limits FILE] [--contact DIR] [--posture FILE]\n"
        "                       [--setup FILE] [--direction DEG] [--onset S] [--duration S]\n"
        "                       [--amplitude M] [--rise S] [--no-perturbation] [--out DIR] [--force]\n"
        "                       [--animate | --no-animate] [--fps N]\n"
        "                       [--method dopri5|ros34pw2|merson|ros2|rk4|euler|implicit] [--rtol X] [--atol X]\n"
        "                       [--hmax S] [--step S] [--output-dt S] [--quiet]\n\n"
        "One simulation of the perturbed stance (Kaminishi et al. 2019): the model stands in\n"
        "the posture of the posture file on a floor that translates 3 cm in 200 ms (Eq 6)\n"
        "in direction DEG (cos DEG right + sin DEG forward: 0 right, 90 forward, 180 left,\n"
        "270 backward) from time ONSET, its muscles driven by the controller. The run ends\n"
        "at DURATION or when the mass center falls below 0.9 m above the floor (Eq 11).\n\n"
        "The controller. Without --controller or --zero-delay: the paper's condition, the\n"
        "shipped study's controller for 40 + 40 ms delays (feedback and transmission) at the\n"
        "direction (one of 0, 30, ..., 330) and ||u_ff||^2 = N, the file\n"
        "STUDY/uff_balanced_nN/DEG/best.txt, on the world of STUDY/setup.txt (the knee\n"
        "stops and the posture those controllers were optimised under; --setup FILE and\n"
        "the world options below replace it).\n"
        "  --uff-norm N       ||u_ff||^2 of the study's controller (default %.2f; the\n"
        "                     shipped study has 1.00 2.01 2.98 4.02 4.97 5.95 6.39)\n"
        "  --study DIR        the study (default %s/%s)\n"
        "  --zero-delay       the zero-delay controller, on the default world below:\n"
        "                     %s if it exists, else\n"
        "                     %s\n"
        "                     (here and now: %s)\n"
        "  --controller FILE  any controller file, on the default world below\n\n",
        DEFAULT_UFF_NORM, D->study, DEFAULT_STUDY, D->controller, D->zero_delay,
        controller_default());
    fprintf(f,
        "The world (the study's for the paper's condition, else these defaults):\n"
        "  --model DIR        model folder (default %s)\n"
        "  --limits FILE      coordinate limits replacing the model folder's (limits.txt\n"
        "                     format, params/README.md; e.g. %s)\n"
        "  --contact DIR      foot contact folder (default %s)\n"
        "  --posture FILE     initial posture (default %s)\n"
        "  --setup FILE       a study's world (setup.txt: model, limits, contact, posture,\n"
        "                     method, rtol, atol; params/README.md) for those not given\n"
        "                     here, e.g.\n"
        "                     %s/knee_limit/study_40/setup.txt\n"
        "  --direction DEG    perturbation direction (default 270)\n"
        "  --onset S          perturbation onset (default 0.5)\n"
        "  --amplitude M      how far the floor moves (default 0.03 m, the paper's)\n"
        "  --rise S           in how long (default 0.2 s, the paper's; Eq 6 scaled)\n"
        "  --duration S       simulated time T_simu (default 5)\n"
        "  --no-perturbation  the floor stays put\n"
        "  --method M         dopri5 (default, error-controlled), ros34pw2 (linearly\n"
        "                     implicit Rosenbrock W-method, order 3, error-controlled, the\n"
        "                     floor's stiffness and damping and the muscles' coupling\n"
        "                     implicit; at rtol 1e-3 2-4x faster than dopri5; under a\n"
        "                     delayed controller its steps are at most 1/40 of the delay;\n"
        "                     make bench gives the errors against a tight run),\n"
        "                     merson (error-controlled),\n"
        "                     ros2 (linearly implicit Rosenbrock, order 2, the floor's\n"
        "                     stiffness and damping implicit; fixed step, default 1 ms:\n"
        "                     about 2x faster than dopri5, J_pos within 0.2-5 %%),\n"
        "                     rk4 or euler (semi-implicit; both fixed step), implicit\n"
        "                     (semi-implicit Euler with the contact's velocity dependence\n"
        "                     implicit: stable to 4 ms steps but first order)\n"
        "  --rtol X, --atol X error tolerances of dopri5/ros34pw2/merson (default 1e-4, 1e-5)\n"
        "  --hmax S           largest step (default: none; always capped at the delay,\n"
        "                     and for ros34pw2 at 1/40 of it)\n"
        "  --step S           fixed step of rk4/euler (default 1e-4) and ros2 (1e-3), first trial step of\n"
        "                     dopri5/ros34pw2/merson (default 0: automatic)\n"
        "  --output-dt S      recording interval with --out (default 0.01). The tables are\n"
        "                     held in memory, at most 1 GiB (3.2 KB a row for the\n"
        "                     70-muscle model). dopri5's and ros34pw2's rows are\n"
        "                     interpolated (order 4 and 3): the steps, and so the run,\n"
        "                     are those of the unrecorded\n"
        "                     run; the fixed-step methods and merson land on these times\n"
        "  --out DIR          write the run there (created if needed; its parent must exist);\n"
        "                     a folder that holds a run already is refused\n"
        "  --force            replace the run of such a folder\n"
        "  --animate          write DIR/animation.svg too (`stance animate`); the default\n"
        "                     for the paper's condition\n"
        "  --no-animate       do not\n"
        "  --fps N            frames per second of the animation (default %g)\n"
        "  --quiet            no notes on stderr (errors and blow-ups are still reported);\n"
        "                     a run of more than 2 s on a terminal shows its progress there\n\n",
        D->model, D->limits, D->contact, D->posture, D->study, STANCE_VIEW_FPS);
    fprintf(f,
        "Prints one line on stdout:\n"
        "  stood 1 t_fall 5 j_fail 0 j_pos .. j .. steps N evaluations N wall_s .. rate ..\n"
        "(Eqs 9-12; rate = simulated seconds per wall-clock second). With --out, DIR gets\n"
        "OpenSim Storage files, rows at every output time and at the final time:\n"
        "  states.sto        /jointset/JOINT/COORD/value and /speed of every free\n"
        "                    coordinate (rad, m; inDegrees=no), /forceset/MUSCLE/activation\n"
        "                    and /forceset/MUSCLE/fiber_length (elastic-tendon muscles)\n"
        "  activations.sto   activation state of each muscle\n"
        "  controls.sto      controller output u of each muscle\n"
        "  muscle_forces.sto tendon force of each muscle (N)\n"
        "  contact.sto       per foot mesh F: F_ground_force_vx/vy/vz (N, floor on foot),\n"
        "                    F_ground_force_px/py/pz (centre of pressure on the floor, m),\n"
        "                    F_ground_torque_y (moment about the vertical through it, N m);\n"
        "                    a foot off the floor has zero force and keeps its last centre\n"
        "                    of pressure (before any contact: its body origin's projection)\n"
        "  platform.sto      floor displacement platform_x/y/z (m) and velocity\n"
        "                    platform_vx/vy/vz (m/s)\n"
        "  com.sto           whole-body mass center center_of_mass_X/Y/Z (m) and velocity\n"
        "                    center_of_mass_vX/vY/vZ (m/s)\n"
        "  summary.txt       `key value` lines: stood t_fall j_fail j_pos j steps rejected\n"
        "                    evaluations muscle_faults blowup integrator_status com_min\n"
        "                    wall_s sim_per_wall direction onset duration perturbation\n"
        "                    amplitude rise controller posture method rtol atol step\n"
        "  world.txt         the world of the run (a setup file: model, limits, contact,\n"
        "                    posture; absolute paths), read by `stance animate` and `plot`\n"
        "  animation.svg     with --animate (the default for the paper's condition)\n\n"
        "A fall ends the run early; it is a result, not an error. A numerical blow-up (NaN,\n"
        "step-size underflow) is reported on stderr with its time, scored as a fall at the\n"
        "last good time (blowup 1 in summary.txt) and also exits 0.\n\n"
        "Examples:\n"
        "  stance simulate --out run\n"
        "  stance simulate --uff-norm 2.01 --direction 90 --out run90 --force\n"
        "  stance simulate --zero-delay --direction 45 --duration 2\n"
        "  stance simulate --controller params/controller/zero-delay-p2d2.txt --no-perturbation\n\n"
        "exit status: 0 success (stood or fell), 1 bad input or write error, 2 usage error\n");
}

/* ------------------------------------------------------------ recording */

typedef struct {
    int     ncol;
    char   *labelbuf;           /* ncol x LABEL_MAX                                   */
    char  **label;              /* ncol                                               */
    double *data;               /* cap x ncol                                         */
} rec_table;

typedef struct {
    const stance_sim *s;
    int cap, nrow;
    rec_table tab[NTAB];
    int    mesh_body[STANCE_CONTACT_MAX_MESH];   /* body of each foot mesh           */
    int    cop_valid[STANCE_CONTACT_MAX_MESH];   /* a centre of pressure is known     */
    double cop[STANCE_CONTACT_MAX_MESH][3];      /* the last one                      */
} recorder;

static void recorder_free(recorder *rc)
{
    int k;
    for (k = 0; k < NTAB; k++) {
        free(rc->tab[k].labelbuf);
        free(rc->tab[k].label);
        free(rc->tab[k].data);
    }
}

static int tab_alloc(rec_table *t, int ncol, int cap)
{
    int i;
    t->ncol = ncol;
    t->labelbuf = calloc((size_t)ncol, LABEL_MAX);
    t->label = calloc((size_t)ncol, sizeof *t->label);
    t->data = calloc((size_t)cap * (size_t)ncol, sizeof *t->data);
    if (!t->labelbuf || !t->label || !t->data) return -1;
    for (i = 0; i < ncol; i++) t->label[i] = t->labelbuf + (size_t)i * LABEL_MAX;
    strcpy(t->label[0], "time");
    return 0;
}

/* the columns of each table, time included */
static void table_columns(const stance_sim *s, int ncol[NTAB])
{
    const stance_model *m = s->m;
    ncol[T_STATES] = 1 + 2 * m->nq + m->nmtu + s->nlm;
    ncol[T_ACT] = ncol[T_CTRL] = ncol[T_FORCE] = 1 + m->nmtu;
    ncol[T_CONTACT] = 1 + 7 * s->contact->nmesh;
    ncol[T_PLATFORM] = ncol[T_COM] = 1 + 6;
}

/* the bytes of the tables' numbers for cap rows */
static double table_bytes(const stance_sim *s, int cap)
{
    int ncol[NTAB], k;
    double n = 0;
    table_columns(s, ncol);
    for (k = 0; k < NTAB; k++) n += ncol[k];
    return n * cap * (double)sizeof(double);
}

/* allocate the tables for cap rows and name their columns; -1 if out of memory */
static int recorder_init(recorder *rc, const stance_sim *s, int cap)
{
    const stance_model *m = s->m;
    const stance_contact *c = s->contact;
    static const char *const xyz[3] = { "x", "y", "z" };
    static const char *const XYZ[3] = { "X", "Y", "Z" };
    int k, i, n;
    int ncol[NTAB];
    memset(rc, 0, sizeof *rc);
    rc->s = s;
    rc->cap = cap;
    table_columns(s, ncol);
    for (k = 0; k < NTAB; k++)
        if (tab_alloc(&rc->tab[k], ncol[k], cap)) return -1;
    /* states: each coordinate's value and speed, then each muscle's states */
    n = 1;
    for (k = 0; k < m->nq; k++) {
        int co = m->dof_coord[k];
        const char *jn = m->jnt_name[m->coord_joint[co]], *cn = m->coord_name[co];
        snprintf(rc->tab[T_STATES].label[n++], LABEL_MAX, "/jointset/%s/%s/value", jn, cn);
        snprintf(rc->tab[T_STATES].label[n++], LABEL_MAX, "/jointset/%s/%s/speed", jn, cn);
    }
    for (i = 0; i < m->nmtu; i++) {
        snprintf(rc->tab[T_STATES].label[n++], LABEL_MAX, "/forceset/%s/activation", m->mtu_name[i]);
        if (s->lmadr[i] >= 0)
            snprintf(rc->tab[T_STATES].label[n++], LABEL_MAX, "/forceset/%s/fiber_length",
                     m->mtu_name[i]);
    }
    for (i = 0; i < m->nmtu; i++) {
        snprintf(rc->tab[T_ACT].label[1 + i], LABEL_MAX, "%s", m->mtu_name[i]);
        snprintf(rc->tab[T_CTRL].label[1 + i], LABEL_MAX, "%s", m->mtu_name[i]);
        snprintf(rc->tab[T_FORCE].label[1 + i], LABEL_MAX, "%s", m->mtu_name[i]);
    }
    for (k = 0; k < c->nmesh; k++) {
        char **L = rc->tab[T_CONTACT].label + 1 + 7 * k;
        const char *mn = c->mesh[k].name;
        for (i = 0; i < 3; i++) {
            snprintf(L[i], LABEL_MAX, "%s_ground_force_v%s", mn, xyz[i]);
            snprintf(L[3 + i], LABEL_MAX, "%s_ground_force_p%s", mn, xyz[i]);
        }
        snprintf(L[6], LABEL_MAX, "%s_ground_torque_y", mn);
        rc->mesh_body[k] = stance_body_index(m, c->mesh[k].body);
    }
    for (i = 0; i < 3; i++) {
        snprintf(rc->tab[T_PLATFORM].label[1 + i], LABEL_MAX, "platform_%s", xyz[i]);
        snprintf(rc->tab[T_PLATFORM].label[4 + i], LABEL_MAX, "platform_v%s", xyz[i]);
        snprintf(rc->tab[T_COM].label[1 + i], LABEL_MAX, "center_of_mass_%s", XYZ[i]);
        snprintf(rc->tab[T_COM].label[4 + i], LABEL_MAX, "center_of_mass_v%s", XYZ[i]);
    }
    return 0;
}

/* the foot's row of contact.sto from its wrench (see the top of the file) */
static void contact_row(recorder *rc, const stance_run *r, int k, double *o)
{
    const double *w = r->wrench[k], *M = w, *F = w + 3;
    const double h = r->s->floor_y;
    int i;
    if (F[1] > COP_MIN_FY) {
        double px = (M[2] + h * F[0]) / F[1], pz = (h * F[2] - M[0]) / F[1];
        rc->cop[k][0] = px;
        rc->cop[k][1] = h;
        rc->cop[k][2] = pz;
        rc->cop_valid[k] = 1;
        for (i = 0; i < 3; i++) o[i] = F[i];
        o[6] = M[1] - (pz * F[0] - px * F[2]);
    } else {
        if (!rc->cop_valid[k]) {
            const double *p = r->d->xpos[rc->mesh_body[k]];
            rc->cop[k][0] = p[0];
            rc->cop[k][1] = h;
            rc->cop[k][2] = p[2];
        }
        for (i = 0; i < 3; i++) o[i] = 0.0;
        o[6] = 0.0;
    }
    for (i = 0; i < 3; i++) o[3 + i] = rc->cop[k][i];
}

/* the record callback: one row of every table at the run's current (synced) state */
static int record_row(void *ctx, const stance_run *r)
{
    recorder *rc = ctx;
    const stance_sim *s = rc->s;
    const stance_model *m = s->m;
    const int nq = m->nq;
    double *o, pos[3], vel[3];
    int k, i, n;
    if (rc->nrow >= rc->cap) return -1;
    for (k = 0; k < NTAB; k++)
        rc->tab[k].data[(size_t)rc->nrow * (size_t)rc->tab[k].ncol] = r->t;

#define ROW(T) (rc->tab[T].data + (size_t)rc->nrow * (size_t)rc->tab[T].ncol + 1)
    o = ROW(T_STATES);
    n = 0;
    for (k = 0; k < nq; k++) {
        o[n++] = r->y[k];
        o[n++] = r->y[nq + k];
    }
    for (i = 0; i < m->nmtu; i++) {
        o[n++] = r->y[2 * nq + i];
        if (s->lmadr[i] >= 0) o[n++] = r->y[s->lmadr[i]];
    }
    for (i = 0; i < m->nmtu; i++) {
        ROW(T_ACT)[i] = r->y[2 * nq + i];
        ROW(T_CTRL)[i] = r->u[i];
        ROW(T_FORCE)[i] = r->mo[i].tendon_force;
    }
    for (k = 0; k < s->contact->nmesh; k++) contact_row(rc, r, k, ROW(T_CONTACT) + 7 * k);
    stance_perturb_eval(&s->pert, r->t, pos, vel, NULL);
    o = ROW(T_PLATFORM);
    for (i = 0; i < 3; i++) {
        o[i] = pos[i];
        o[3 + i] = vel[i];
    }
    o = ROW(T_COM);
    stance_com(m, r->d, o, o + 3);
#undef ROW
    /* -0 and 0 print alike; the files should not depend on the sign of a zero */
    for (k = 0; k < NTAB; k++) {
        double *row = rc->tab[k].data + (size_t)rc->nrow * (size_t)rc->tab[k].ncol;
        for (i = 0; i < rc->tab[k].ncol; i++) row[i] += 0.0;
    }
    rc->nrow++;
    return 0;
}

/* ------------------------------------------------------------ atomic files */

/* Open DIR/NAME's temporary file (include/stance/base/file.h): path and tmp get the
 * names. NULL after saying why. */
static FILE *out_open(const char *dir, const char *name, char *path, size_t pathlen,
                      char *tmp, size_t tmplen)
{
    char err[STANCE_ERR_MAX];
    FILE *f = NULL;
    if ((size_t)snprintf(path, pathlen, "%s/%s", dir, name) >= pathlen)
        stance_err_set(err, sizeof err, "%s/%s: path too long", dir, name);
    else
        f = stance_atomic_open(path, tmp, tmplen, err, sizeof err);
    if (!f) fprintf(stderr, WHO ": %s\n", err);
    return f;
}

/* Rename f (already written, `bad` if a write failed) onto path, durably. Returns 0, or
 * -1 with a message (the temporary removed). */
static int out_commit(FILE *f, int bad, const char *tmp, const char *path)
{
    char err[STANCE_ERR_MAX];
    if (bad) {
        int e = errno;
        fclose(f);
        remove(tmp);
        fprintf(stderr, WHO ": writing %s failed: %s\n", path, strerror(e ? e : EIO));
        return -1;
    }
    if (stance_atomic_commit(f, tmp, path, err, sizeof err)) {
        fprintf(stderr, WHO ": %s\n", err);
        return -1;
    }
    return 0;
}

static int write_table(const char *dir, const char *file, const char *name,
                       const rec_table *t, int nrow)
{
    char path[4096], tmp[4200];
    FILE *f = out_open(dir, file, path, sizeof path, tmp, sizeof tmp);
    if (!f) return -1;
    return out_commit(f, stance_table_write(f, name, 0, t->ncol, (const char *const *)t->label,
                                            nrow, t->data) != 0, tmp, path);
}

static int write_text(const char *dir, const char *file, const char *text)
{
    char path[4096], tmp[4200];
    FILE *f = out_open(dir, file, path, sizeof path, tmp, sizeof tmp);
    if (!f) return -1;
    return out_commit(f, fputs(text, f) == EOF, tmp, path);
}

/* the first file of a run that DIR holds, NULL if none */
static const char *holds_run(const char *dir)
{
    static const char *const extra[] = { "summary.txt", "world.txt", "animation.svg" };
    char path[4096];
    int k;
    for (k = 0; k < NTAB + 3; k++) {
        const char *name = k < NTAB ? tab_file[k] : extra[k - NTAB];
        snprintf(path, sizeof path, "%s/%s", dir, name);
        if (stance_is_file(path)) return name;
    }
    return NULL;
}

/* create DIR if needed (its parent must exist); one that holds a run is refused unless
 * force. 0, or -1 with a message */
static int make_out_dir(const char *dir, int force)
{
    struct stat st;
    const char *held;
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, WHO ": --out %s: cannot create the folder: %s\n", dir, strerror(errno));
        return -1;
    }
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
        fprintf(stderr, WHO ": --out %s: not a folder\n", dir);
        return -1;
    }
    if (access(dir, W_OK) != 0) {
        fprintf(stderr, WHO ": --out %s: not writable: %s\n", dir, strerror(errno));
        return -1;
    }
    if (!force && (held = holds_run(dir)) != NULL) {
        fprintf(stderr, WHO ": --out %s: the folder already holds a run (%s); give --force to "
                "replace it\n", dir, held);
        return -1;
    }
    return 0;
}

/* ------------------------------------------------------------ options */

typedef struct {
    const char *controller, *out;
    const char *study;                 /* --study: the study of the default controller  */
    double uff_norm;                   /* --uff-norm: its u_ff                          */
    stance_cli_world world;            /* --model, --limits, --contact, --posture, --setup */
    stance_sim_settings run;           /* the run's settings; run.method see `method`  */
    int method, quiet, step_given;     /* method: STANCE_INT_* or STANCE_METHOD_IMPLICIT */
    int method_given, rtol_given, atol_given;   /* over a --setup's */
    int zero_delay, study_given, uff_given, force;
    int animate;                       /* -1: with --out when the controller is the study's */
    double fps;                        /* --fps of the animation                        */
    char study_dir[4200];              /* the default study                             */
    char study_ctl[4200];              /* the study controller's path                   */
    char study_setup[4200];            /* the study's setup.txt                         */
} options;

static void options_default(options *o)
{
    stance_cli_world_default(&o->world, 1);
    o->controller = NULL;
    o->out = NULL;
    stance_sim_settings_default(&o->run);
    o->run.direction_deg = 270.0;
    o->run.output_dt = 0.01;
    o->method = o->run.method;
    o->quiet = 0;
    o->step_given = 0;
    o->method_given = o->rtol_given = o->atol_given = 0;
    snprintf(o->study_dir, sizeof o->study_dir, "%s/%s", stance_cli_data_get()->study,
             DEFAULT_STUDY);
    o->study = o->study_dir;
    o->uff_norm = DEFAULT_UFF_NORM;
    o->zero_delay = o->study_given = o->uff_given = o->force = 0;
    o->animate = -1;
    o->fps = STANCE_VIEW_FPS;
}

/* --method NAME; 0, or -1 after saying why */
static int method_option(const char *v, int *method)
{
    static const struct { const char *name; int method; } known[] = {
        { "dopri5", STANCE_INT_DOPRI5 }, { "merson", STANCE_INT_MERSON },
        { "rk4", STANCE_INT_RK4 }, { "euler", STANCE_INT_EULER_SI },
        { "implicit", STANCE_METHOD_IMPLICIT }, { "ros2", STANCE_INT_ROS2 },
        { "ros34pw2", STANCE_INT_ROS3 }
    };
    size_t k;
    for (k = 0; k < sizeof known / sizeof known[0]; k++)
        if (!strcmp(v, known[k].name)) {
            *method = known[k].method;
            return 0;
        }
    fprintf(stderr, WHO ": --method: expected dopri5, ros34pw2, merson, ros2, rk4, euler or implicit, got '%s'\n", v);
    return -1;
}

/* the values' ranges; fills in the fixed methods' default step. 0, or the usage exit
 * status after saying why */
static int check_options(options *o)
{
    const int fixed = o->method == STANCE_INT_RK4 || o->method == STANCE_INT_EULER_SI
                      || o->method == STANCE_METHOD_IMPLICIT || o->method == STANCE_INT_ROS2;
    const char *why = NULL;
    o->run.direction_deg = stance_cli_direction(WHO, o->run.direction_deg, o->quiet);
    if (fixed && !o->step_given) o->run.h = o->method == STANCE_INT_ROS2 ? STANCE_ROS2_STEP : 1e-4;
    if (!(o->run.duration > 0)) why = "--duration must be > 0";
    else if (!(o->run.onset >= 0)) why = "--onset must be >= 0";
    else if (!(o->run.amplitude >= 0 && o->run.amplitude <= 1)) why = "--amplitude must be in [0, 1] m";
    else if (!(o->run.rise > 0 && o->run.rise <= 10)) why = "--rise must be in (0, 10] s";
    else if (!(o->run.rtol > 0)) why = "--rtol must be > 0";
    else if (!(o->run.atol > 0)) why = "--atol must be > 0";
    else if (!(o->run.hmax >= 0)) why = "--hmax must be >= 0";
    else if (fixed ? !(o->run.h > 0) : !(o->run.h >= 0)) why = fixed ? "--step must be > 0" : "--step must be >= 0";
    else if (!(o->run.output_dt > 0)) why = "--output-dt must be > 0";
    else if (o->out && o->run.duration / o->run.output_dt > MAX_ROWS)
        why = "--output-dt too small for the duration (more than 1e7 rows to record)";
    if (!why) return 0;
    fprintf(stderr, WHO ": %s\n", why);
    return STANCE_EXIT_USAGE;
}

/* the uff_balanced_n* folders of the study, into buf ("1.00, 2.01, ...") */
static int cmp_name(const void *a, const void *b)
{
    return strcmp(a, b);
}

static void study_norms(const char *study, char *buf, size_t len)
{
    DIR *dir = opendir(study);
    struct dirent *e;
    char name[32][16];
    size_t n = 0;
    int k = 0, i;
    buf[0] = '\0';
    if (!dir) return;
    while ((e = readdir(dir)) != NULL && k < 32)
        if (!strncmp(e->d_name, "uff_balanced_n", 14) && strlen(e->d_name + 14) < sizeof name[0])
            strcpy(name[k++], e->d_name + 14);
    closedir(dir);
    qsort(name, (size_t)k, sizeof name[0], cmp_name);
    for (i = 0; i < k && n < len; i++)
        n += (size_t)snprintf(buf + n, len - n, "%s%s", i ? ", " : "", name[i]);
}

/* The study's controller for --uff-norm and the direction (taken modulo 360 already):
 * STUDY/uff_balanced_nN.NN/DEG/best.txt. 0, or the exit status after saying why. */
static int study_controller(options *o)
{
    double d = o->run.direction_deg, k = floor(d / STANCE_STUDY_DIR_STEP + 0.5);
    char norms[512];
    if (fabs(d - k * STANCE_STUDY_DIR_STEP) > 1e-9) {
        fprintf(stderr, WHO ": direction %g deg: the study's controllers are for 0, 30, ..., "
                "330 deg; give one of those, or --controller FILE (or --zero-delay) for another "
                "direction\n", d);
        return STANCE_EXIT_USAGE;
    }
    snprintf(o->study_ctl, sizeof o->study_ctl, "%s/uff_balanced_n%.2f/%d/best.txt", o->study,
             o->uff_norm, (int)k % 12 * (int)STANCE_STUDY_DIR_STEP);
    if (stance_is_file(o->study_ctl)) {
        o->controller = o->study_ctl;
        return 0;
    }
    study_norms(o->study, norms, sizeof norms);
    fprintf(stderr, WHO ": --uff-norm %g: no controller %s (%s%s)\n", o->uff_norm, o->study_ctl,
            norms[0] ? "the study's norms: " : "no uff_balanced_n* folder in ", norms[0] ? norms : o->study);
    return STANCE_EXIT_INPUT;
}

/* parse argv into o; returns -1 to go on, else the exit status */
static int parse_options(int argc, char **argv, options *o)
{
    const stance_cli_num num[] = {
        { "--direction", &o->run.direction_deg }, { "--onset", &o->run.onset },
        { "--duration", &o->run.duration }, { "--rtol", &o->run.rtol }, { "--atol", &o->run.atol },
        { "--hmax", &o->run.hmax }, { "--step", &o->run.h }, { "--output-dt", &o->run.output_dt },
        { "--amplitude", &o->run.amplitude }, { "--rise", &o->run.rise },
        { "--uff-norm", &o->uff_norm }, { "--fps", &o->fps }
    };
    int i;
    options_default(o);
    if (stance_cli_help_requested(argc, argv)) {
        usage(stdout);
        return fflush(stdout) == EOF || ferror(stdout) ? STANCE_EXIT_INPUT : STANCE_EXIT_OK;
    }
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v;
        const char **str = NULL;
        double *dst = NULL;
        if (!strcmp(a, "--no-perturbation")) { o->run.perturbed = 0; continue; }
        if (!strcmp(a, "--quiet")) { o->quiet = 1; continue; }
        if (!strcmp(a, "--zero-delay")) { o->zero_delay = 1; continue; }
        if (!strcmp(a, "--force")) { o->force = 1; continue; }
        if (!strcmp(a, "--animate")) { o->animate = 1; continue; }
        if (!strcmp(a, "--no-animate")) { o->animate = 0; continue; }
        if (!strcmp(a, "--controller")) str = &o->controller;
        else if (!strcmp(a, "--study")) { str = &o->study; o->study_given = 1; }
        else if (!strcmp(a, "--out")) str = &o->out;
        else str = stance_cli_world_option(&o->world, a);
        if (!str) dst = stance_cli_num_find(num, (int)(sizeof num / sizeof num[0]), a);
        if (!str && !dst && strcmp(a, "--method")) {
            fprintf(stderr, WHO ": %s '%s'\n", a[0] == '-' ? "unknown option" : "unexpected argument", a);
            usage(stderr);
            return STANCE_EXIT_USAGE;
        }
        if (!(v = stance_cli_value(argc, argv, &i, WHO))) return STANCE_EXIT_USAGE;
        if (str) {
            *str = v;
            stance_cli_world_mark(&o->world, str);
        } else if (dst) {
            if (stance_cli_number(WHO, a, v, 0, dst)) return STANCE_EXIT_USAGE;
            if (dst == &o->run.h) o->step_given = 1;
            if (dst == &o->run.rtol) o->rtol_given = 1;
            if (dst == &o->run.atol) o->atol_given = 1;
            if (dst == &o->uff_norm) o->uff_given = 1;
        } else if (method_option(v, &o->method)) {
            return STANCE_EXIT_USAGE;
        } else {
            o->method_given = 1;
        }
    }
    if (o->controller && o->zero_delay) {
        fprintf(stderr, WHO ": --zero-delay is a controller: not with --controller\n");
        return STANCE_EXIT_USAGE;
    }
    if ((o->controller || o->zero_delay) && (o->uff_given || o->study_given)) {
        fprintf(stderr, WHO ": --uff-norm and --study pick the study's controller: not with %s\n",
                o->controller ? "--controller" : "--zero-delay");
        return STANCE_EXIT_USAGE;
    }
    if (o->animate == 1 && !o->out) {
        fprintf(stderr, WHO ": --animate writes DIR/animation.svg: it needs --out DIR\n");
        return STANCE_EXIT_USAGE;
    }
    if (!(o->fps > 0 && o->fps <= STANCE_VIEW_FPS_MAX)) {
        fprintf(stderr, WHO ": --fps must be in (0, %g]\n", STANCE_VIEW_FPS_MAX);
        return STANCE_EXIT_USAGE;
    }
    if (o->zero_delay) o->controller = controller_default();
    if (!o->controller && !o->world.setup_file) {
        /* the paper's condition: the study's world */
        snprintf(o->study_setup, sizeof o->study_setup, "%s/setup.txt", o->study);
        o->world.setup_file = o->study_setup;
    }
    if (stance_cli_world_setup(&o->world, WHO, o->quiet ? NULL : stderr)) {
        if (o->world.setup_file == o->study_setup) stance_cli_data_hint(WHO);
        return STANCE_EXIT_INPUT;
    }
    if (o->world.setup_file)
        stance_setup_integration(&o->world.setup, &o->method, &o->run.rtol, &o->run.atol,
                                 o->method_given, o->rtol_given, o->atol_given,
                                 o->world.setup_file, WHO, o->quiet ? NULL : stderr);
    if (check_options(o)) return STANCE_EXIT_USAGE;
    if (!o->controller) {
        int r = study_controller(o);
        if (r) return r;
    }
    if (o->animate < 0) o->animate = o->out && o->controller == o->study_ctl;
    return -1;
}

/* ------------------------------------------------------------ the command */

/* the --method name of a method */
static const char *method_name(int method)
{
    return method == STANCE_METHOD_IMPLICIT ? "implicit"
         : method == STANCE_INT_EULER_SI ? "euler" : stance_integrator_method_name(method);
}

/* a status name without spaces, for summary.txt */
static void status_token(int status, char *buf, size_t len)
{
    size_t i;
    snprintf(buf, len, "%s", stance_integrator_status_name(status));
    for (i = 0; buf[i]; i++)
        if (buf[i] == ' ') buf[i] = '_';
}

/* what one simulation is made of, freed together */
typedef struct {
    stance_world *w;
    stance_sim *s;
} sim_parts;

static void sim_parts_free(sim_parts *p)
{
    free(p->s);
    stance_world_free(p->w);
}

/* the world (include/stance/sim/world.h: model with --limits, muscles, contact,
 * posture), the controller and the sim of the options. 0, or -1 after saying why */
static int build_sim(const options *o, sim_parts *p)
{
    char err[STANCE_ERR_MAX];
    stance_controller *ctl;
    stance_sim_settings st;
    p->w = stance_cli_world_load(&o->world, WHO);
    if (!p->w) return -1;
    ctl = stance_cli_controller_load(o->controller, p->w, WHO);
    if (!ctl) return -1;
    st = o->run;
    st.method = o->method == STANCE_METHOD_IMPLICIT ? STANCE_INT_EULER_SI : o->method;
    p->s = stance_world_sim(p->w, ctl, &st, err, sizeof err);
    free(ctl);
    if (!p->s) {
        fprintf(stderr, WHO ": %s\n", err);
        return -1;
    }
    /* --method implicit: euler with the contact's velocity dependence implicit; what
     * stance_sim_prepare requires of it (h > 0, the euler method) holds already */
    p->s->implicit_contact = o->method == STANCE_METHOD_IMPLICIT;
    return 0;
}

/* the run's set-up, one line on stderr */
static void say_setup(const options *o)
{
    char text[200];
    if (o->run.perturbed)
        snprintf(text, sizeof text, "floor moving %g m in %g s at %g s, direction %g deg",
                 o->run.amplitude, o->run.rise, o->run.onset, o->run.direction_deg);
    else snprintf(text, sizeof text, "no perturbation");
    fprintf(stderr, WHO ": controller %s, posture %s, %s, %g s, %s (rtol %g, atol %g)\n",
            o->controller, o->world.posture, text, o->run.duration, method_name(o->method),
            o->run.rtol, o->run.atol);
}

/* how the run ended, on stderr: a blow-up always, a fall and muscle faults unless quiet */
static void say_outcome(const options *o, const stance_run *r, const stance_result *res)
{
    if (res->blowup)
        fprintf(stderr, WHO ": numerical blow-up at t = %.10g s (integrator: %s); scored as "
                "a fall at the last good time\n",
                isfinite(r->it->t_fail) ? r->it->t_fail : res->t_end,
                stance_integrator_status_name(res->int_status));
    else if (!res->stood && !o->quiet)
        fprintf(stderr, WHO ": fell at t = %.10g s (mass center below %g m)\n", res->t_fall,
                STANCE_FALL_HEIGHT);
    if (res->muscle_faults && !o->quiet)
        fprintf(stderr, WHO ": note: %ld muscle solves did not converge\n", res->muscle_faults);
}

/* world.txt: the run's world as a setup file (include/stance/sim/setup.h), each path
 * made absolute (the working folder before a relative one), so that `stance animate` and `stance plot` find it
 * from any folder */
static void world_text(const options *o, char *text, size_t len)
{
    const char *key[STANCE_SETUP_NKEY], *val[STANCE_SETUP_NKEY];
    char cwd[2048];
    size_t n;
    int k, have_cwd = getcwd(cwd, sizeof cwd) != NULL;
    key[0] = "model"; val[0] = o->world.model;
    key[1] = "limits"; val[1] = o->world.limits;
    key[2] = "contact"; val[2] = o->world.contact;
    key[3] = "posture"; val[3] = o->world.posture;
    n = (size_t)snprintf(text, len, "# the world of this run (format of a study's setup.txt)\n");
    for (k = 0; k < STANCE_SETUP_NKEY && n < len; k++) {
        int rel;
        if (!val[k]) continue;
        rel = val[k][0] != '/' && have_cwd;
        n += (size_t)snprintf(text + n, len - n, "%-8s %s%s%s\n", key[k], rel ? cwd : "",
                              rel ? "/" : "", val[k]);
    }
}

/* the .sto tables, summary.txt and world.txt in --out. 0, or -1 after saying why */
static int write_outputs(const options *o, const recorder *rc, const stance_result *res,
                         double rate)
{
    char text[16384], stat_tok[64];
    int k;
    for (k = 0; k < NTAB; k++)
        if (write_table(o->out, tab_file[k], tab_name[k], &rc->tab[k], rc->nrow)) return -1;
    status_token(res->int_status, stat_tok, sizeof stat_tok);
    snprintf(text, sizeof text,
             "stood %d\nt_fall %.17g\nj_fail %.17g\nj_pos %.17g\nj %.17g\nsteps %ld\n"
             "rejected %ld\nevaluations %ld\nmuscle_faults %ld\nblowup %d\n"
             "integrator_status %s\ncom_min %.17g\nwall_s %.6g\nsim_per_wall %.6g\n"
             "direction %.17g\nonset %.17g\nduration %.17g\nperturbation %d\n"
             "amplitude %.17g\nrise %.17g\ncontroller %s\nposture %s\n"
             "method %s\nrtol %.17g\natol %.17g\nstep %.17g\n",
             res->stood, res->t_fall, res->j_fail, res->j_pos, res->j, res->steps, res->rejected,
             res->evaluations, res->muscle_faults, res->blowup, stat_tok, res->com_min,
             res->wall_s, rate, o->run.direction_deg, o->run.onset, o->run.duration, o->run.perturbed,
             o->run.amplitude, o->run.rise, o->controller, o->world.posture, method_name(o->method),
             o->run.rtol, o->run.atol, o->run.h);
    if (write_text(o->out, "summary.txt", text)) return -1;
    world_text(o, text, sizeof text);
    if (write_text(o->out, "world.txt", text)) return -1;
    if (!o->quiet)
        fprintf(stderr, WHO ": wrote %d rows (t = 0 .. %.10g s) to %s/\n", rc->nrow,
                rc->nrow ? rc->tab[0].data[(size_t)(rc->nrow - 1) * (size_t)rc->tab[0].ncol] : 0.0,
                o->out);
    if (o->animate) {
        char path[4096], err[2 * STANCE_ERR_MAX];
        int nframes = 0;
        snprintf(path, sizeof path, "%s/animation.svg", o->out);
        if (stance_view_animate_file(o->out, path, o->fps, &nframes, err, sizeof err)) {
            fprintf(stderr, WHO ": %s\n", err);
            return -1;
        }
        if (!o->quiet)
            fprintf(stderr, WHO ": wrote %s (%d frames at %g per second)\n", path, nframes, o->fps);
    }
    return 0;
}

/* the progress line on a terminal: from PROGRESS_AFTER s of wall time on, every
 * PROGRESS_EVERY s, "t = .. of .. s, .. s elapsed, ~.. s left" rewritten in place */
#define PROGRESS_AFTER 2.0
#define PROGRESS_EVERY 0.5
typedef struct {
    double t0, last, duration;
    int shown;
} progress_ctx;

static void on_progress(void *ctx, const stance_run *r)
{
    progress_ctx *p = ctx;
    double now = stance_clock_seconds(), el = now - p->t0;
    if (el < PROGRESS_AFTER || now - p->last < PROGRESS_EVERY || !(r->t > 0)) return;
    p->last = now;
    p->shown = 1;
    fprintf(stderr, "\r" WHO ": t = %.2f of %g s, %.0f s elapsed, ~%.0f s left   ", r->t,
            p->duration, el, el / r->t * (p->duration - r->t));
    fflush(stderr);
}

/* the run, recorded when there is --out; its result in res. 0, or -1 after saying why */
static int run_recorded(const options *o, const stance_sim *s, recorder *rc, stance_run **rp,
                        stance_result *res)
{
    /* rows: t = 0, every output time, the final time, and a margin for rounding */
    int cap = (int)ceil(o->run.duration / o->run.output_dt) + 3, failed;
    stance_run *r;
    progress_ctx pc;
    if (o->out && table_bytes(s, cap) > MAX_TABLE_BYTES) {
        fprintf(stderr, WHO ": --output-dt %g: %d rows for %g s need %.3g GiB of memory for "
                "the recorded tables, more than the %g GiB allowed: raise --output-dt or "
                "shorten --duration\n", o->run.output_dt, cap, o->run.duration,
                table_bytes(s, cap) / 1073741824.0, MAX_TABLE_BYTES / 1073741824.0);
        return -1;
    }
    if (o->out && make_out_dir(o->out, o->force)) return -1;
    *rp = r = stance_run_create(s);
    if (!r) { fprintf(stderr, WHO ": out of memory\n"); return -1; }
    if (o->out) {
        if (recorder_init(rc, s, cap)) {
            fprintf(stderr, WHO ": out of memory for %d output rows (raise --output-dt)\n", cap);
            return -1;
        }
        r->record = record_row;
        r->record_ctx = rc;
    }
    if (!o->quiet) say_setup(o);
    stance_run_reset(r);
    if (!o->quiet && isatty(STDERR_FILENO)) {
        pc.t0 = pc.last = stance_clock_seconds();
        pc.duration = o->run.duration;
        pc.shown = 0;
        r->progress = on_progress;
        r->progress_ctx = &pc;
    }
    failed = stance_run_simulate(r, res);
    if (r->progress && pc.shown) fprintf(stderr, "\n");
    r->progress = NULL;
    if (failed) {
        fprintf(stderr, WHO ": recording failed at t = %.10g s (more rows than the %d "
                "allotted)\n", r->t, rc->cap);
        return -1;
    }
    say_outcome(o, r, res);
    return 0;
}

int stance_cmd_simulate(int argc, char **argv)
{
    options o;
    sim_parts p;
    stance_run *r = NULL;
    stance_result res;
    recorder rc;
    int status = STANCE_EXIT_INPUT;
    double rate;

    memset(&rc, 0, sizeof rc);
    memset(&p, 0, sizeof p);
    status = parse_options(argc, argv, &o);
    if (status >= 0) return status;
    status = STANCE_EXIT_INPUT;
    if (build_sim(&o, &p) == 0 && run_recorded(&o, p.s, &rc, &r, &res) == 0) {
        rate = res.wall_s > 0 ? res.t_end / res.wall_s : 0.0;
        if (!o.out || write_outputs(&o, &rc, &res, rate) == 0) {
            printf("stood %d t_fall %.9g j_fail %.9g j_pos %.9g j %.9g steps %ld evaluations %ld "
                   "wall_s %.3g rate %.3g\n", res.stood, res.t_fall, res.j_fail, res.j_pos, res.j,
                   res.steps, res.evaluations, res.wall_s, rate);
            if (fflush(stdout) == EOF || ferror(stdout))
                fprintf(stderr, WHO ": writing to stdout failed\n");
            else
                status = STANCE_EXIT_OK;
        }
    }
    recorder_free(&rc);
    stance_run_free(r);
    sim_parts_free(&p);
    return status;
}
