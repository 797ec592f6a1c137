/* stance — the model folder's writer: stance_model_write (include/stance/model/model.h;
 * file format in params/README.md). Every file of the folder is first written to a
 * temporary beside it (fsync'ed); only when all of them are complete are they renamed
 * over the final names, so a failed write leaves the folder as it was. What the writer
 * and the reader agree on is listed in model_read.c. */
#include "stance/base/error.h"
#include "stance/model/limit.h"
#include "stance/model/model.h"
#include "stance/model/function.h"
#include "model/model_internal.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#define PATHBUF 4096

/* ------------------------------------------------------------------ writer */

typedef struct {
    FILE *f;
    int   bad;        /* a write failed */
    int   nonfinite;  /* a number to write was NaN or infinite */
    const char *what; /* first problem with the model itself, or NULL */
} writer;

static void wp(writer *w, const char *fmt, ...)
{
    va_list ap;
    if (w->bad) return;
    va_start(ap, fmt);
    if (vfprintf(w->f, fmt, ap) < 0) w->bad = 1;
    va_end(ap);
}

/* " NUMBER", shortest of %.15g/%.16g/%.17g that reads back exactly */
static void wn(writer *w, double v)
{
    char b[40];
    int p;
    if (!isfinite(v)) w->nonfinite = 1;
    for (p = 15; p <= 17; p++) {
        snprintf(b, sizeof b, "%.*g", p, v);
        if (strtod(b, NULL) == v) break;
    }
    wp(w, " %s", b);
}

static void wns(writer *w, const double *v, int n)
{
    int i;
    for (i = 0; i < n; i++) wn(w, v[i]);
}

static void header(writer *w, const char *source, const char *file)
{
    const char *s;
    wp(w, "# source: ");
    for (s = source ? source : ""; *s; s++)
        wp(w, "%c", (*s == '\n' || *s == '\r') ? ' ' : *s);
    wp(w, "\n# format: params/README.md (stance model folder, %s)\n", file);
}

static int ok_index(int i, int n) { return i >= 0 && i < n; }

static void write_model_txt(writer *w, const stance_model *m)
{
    wp(w, "name %s\n", m->name);
    wp(w, "gravity");
    wns(w, m->gravity, 3);
    wp(w, "\n");
}

static void write_bodies(writer *w, const stance_model *m)
{
    int b;
    for (b = 1; b < m->nbody; b++) {
        wp(w, "body %s", m->body_name[b]);
        wn(w, m->body_mass[b]);
        wns(w, m->body_com[b], 3);
        wns(w, m->body_inertia[b], 6);
        wp(w, "\n");
    }
}

static void write_functions(writer *w, const stance_model *m)
{
    int f, i;
    for (f = 0; f < m->nfunc; f++) {
        if (!m->func_name[f][0]) continue;
        wp(w, "function %s", m->func_name[f]);
        switch (m->func_type[f]) {
        case STANCE_FN_CONSTANT:
            wp(w, " constant");
            wn(w, m->func_a[f]);
            wp(w, "\n");
            break;
        case STANCE_FN_LINEAR:
            wp(w, " linear");
            wn(w, m->func_a[f]);
            wn(w, m->func_b[f]);
            wp(w, "\n");
            break;
        case STANCE_FN_MULTIPLIER:
            if (!ok_index(m->func_base[f], m->nfunc) || !m->func_name[m->func_base[f]][0]) {
                if (!w->what) w->what = "a multiplier's base is not a named function";
                return;
            }
            wp(w, " multiplier");
            wn(w, m->func_a[f]);
            wp(w, " %s\n", m->func_name[m->func_base[f]]);
            break;
        case STANCE_FN_SIMM_SPLINE:
        case STANCE_FN_NATURAL_SPLINE:
        case STANCE_FN_PIECEWISE_LINEAR:
        case STANCE_FN_PIECEWISE_CONSTANT:
        case STANCE_FN_GCV_SPLINE:
            if (m->func_knotadr[f] < 0 || m->func_nknot[f] < 0
                || m->func_knotadr[f] > m->nknot - m->func_nknot[f]) {
                if (!w->what) w->what = "a knotted function's knots are out of range";
                return;
            }
            switch (m->func_type[f]) {
            case STANCE_FN_SIMM_SPLINE: wp(w, " simm_spline\n"); break;
            case STANCE_FN_NATURAL_SPLINE: wp(w, " natural_spline\n"); break;
            case STANCE_FN_PIECEWISE_LINEAR: wp(w, " piecewise_linear\n"); break;
            case STANCE_FN_PIECEWISE_CONSTANT: wp(w, " piecewise_constant\n"); break;
            default: wp(w, " gcv_spline %d\n", m->func_order[f]); break;
            }
            for (i = m->func_knotadr[f]; i < m->func_knotadr[f] + m->func_nknot[f]; i++) {
                wp(w, "knot");
                wn(w, m->knot_x[i]);
                wn(w, m->knot_y[i]);
                wp(w, "\n");
            }
            break;
        case STANCE_FN_POLYNOMIAL:
            if (m->func_coefadr[f] < 0 || m->func_ncoef[f] < 0
                || m->func_coefadr[f] > m->nfcoef - m->func_ncoef[f]) {
                if (!w->what) w->what = "a polynomial's coefficients are out of range";
                return;
            }
            wp(w, " polynomial\n");
            for (i = m->func_coefadr[f]; i < m->func_coefadr[f] + m->func_ncoef[f]; i++) {
                wp(w, "coefficient");
                wn(w, m->fcoef[i]);
                wp(w, "\n");
            }
            break;
        default:
            if (!w->what) w->what = "a function has an unknown type";
            return;
        }
    }
}

static void write_axis_func(writer *w, const stance_model *m, int f)
{
    if (f < 0) {
        wp(w, " constant 0");
    } else if (f >= m->nfunc) {
        if (!w->what) w->what = "an axis refers to a function that does not exist";
    } else if (m->func_name[f][0]) {
        wp(w, " function %s", m->func_name[f]);
    } else if (m->func_type[f] == STANCE_FN_CONSTANT) {
        wp(w, " constant");
        wn(w, m->func_a[f]);
    } else if (m->func_type[f] == STANCE_FN_LINEAR) {
        wp(w, " linear");
        wn(w, m->func_a[f]);
        wn(w, m->func_b[f]);
    } else if (!w->what) {
        w->what = "an axis has an anonymous function that is not constant or linear (an "
                  "anonymous spline or multiplier cannot be written inline: name it)";
    }
}

static void write_joints(writer *w, const stance_model *m)
{
    int b, c, k;
    for (b = 1; b < m->nbody; b++) {
        if (!ok_index(m->body_parent[b], m->nbody)) {
            if (!w->what) w->what = "a body's parent does not exist";
            return;
        }
        if (b > 1) wp(w, "\n");
        wp(w, "joint %s %s %s\n", m->jnt_name[b], m->body_name[m->body_parent[b]],
           m->body_name[b]);
        wp(w, "parent_frame");
        wns(w, m->jnt_parent_pos[b], 3);
        wns(w, m->jnt_parent_ori[b], 3);
        wp(w, "\nchild_frame");
        wns(w, m->jnt_child_pos[b], 3);
        wns(w, m->jnt_child_ori[b], 3);
        wp(w, "\n");
        for (c = 0; c < m->ncoord; c++) {
            if (m->coord_joint[c] != b) continue;
            wp(w, "coordinate %s %s", m->coord_name[c],
               m->coord_type[c] == STANCE_COORD_TRANSLATIONAL ? "translational" : "rotational");
            wn(w, m->coord_default[c]);
            wn(w, m->coord_default_speed[c]);
            wns(w, m->coord_range[c], 2);
            if (m->coord_coupled[c]) {
                int ic = m->coord_couple_coord[c], f = m->coord_couple_func[c];
                if (!ok_index(ic, m->ncoord) || !ok_index(f, m->nfunc) || !m->func_name[f][0]) {
                    if (!w->what) w->what = "a coupled coordinate needs an existing independent "
                                            "coordinate and a named function";
                    return;
                }
                wp(w, " coupled %s %s", m->coord_name[ic], m->func_name[f]);
            } else if (m->coord_locked[c]) {
                wp(w, " locked");
                wn(w, m->coord_lock_value[c]);
            } else {
                wp(w, " free");
            }
            wp(w, "\n");
        }
        for (k = 0; k < 6; k++) {
            int ac = m->jnt_axis_coord[b][k];
            wp(w, "axis %s", stance_axis_name[k]);
            wns(w, m->jnt_axis[b][k], 3);
            if (ac >= m->ncoord) {
                if (!w->what) w->what = "an axis refers to a coordinate that does not exist";
                return;
            }
            wp(w, " %s", ac < 0 ? "-" : m->coord_name[ac]);
            write_axis_func(w, m, m->jnt_axis_func[b][k]);
            wp(w, "\n");
        }
    }
}

static void write_muscles(writer *w, const stance_model *m)
{
    int i, k, p;
    for (i = 0; i < m->nmtu; i++) {
        double core[5];
        core[0] = m->mtu_fmax[i]; core[1] = m->mtu_lopt[i]; core[2] = m->mtu_lts[i];
        core[3] = m->mtu_penn[i]; core[4] = m->mtu_vmax[i];
        if (i > 0) wp(w, "\n");
        wp(w, "muscle %s %s\n", m->mtu_name[i],
           m->mtu_type[i] == STANCE_MTU_THELEN2003 ? "thelen2003" : "millard2012");
        for (k = 0; k < 5; k++) {
            wp(w, "%s", stance_mtu_core_name[k]);
            wn(w, core[k]);
            wp(w, "\n");
        }
        for (k = 0; k < STANCE_MP_COUNT; k++) {
            if (isnan(m->mtu_param[i][k])) continue;
            wp(w, "param %s", stance_mtu_param_name[k]);
            wn(w, m->mtu_param[i][k]);
            wp(w, "\n");
        }
        if (m->mtu_pathadr[i] < 0 || m->mtu_npath[i] < 0
            || m->mtu_pathadr[i] > m->npath - m->mtu_npath[i]) {
            if (!w->what) w->what = "a muscle's path points are out of range";
            return;
        }
        for (p = m->mtu_pathadr[i]; p < m->mtu_pathadr[i] + m->mtu_npath[i]; p++) {
            int t = m->path_type[p];
            if (!ok_index(m->path_body[p], m->nbody)) {
                if (!w->what) w->what = "a path point's body does not exist";
                return;
            }
            if (t == STANCE_PATH_MOVING) {
                wp(w, "moving_point %s", m->body_name[m->path_body[p]]);
                for (k = 0; k < 3; k++) {
                    int c = m->path_mcoord[p][k], f = m->path_mfunc[p][k];
                    if (!ok_index(c, m->ncoord) || !ok_index(f, m->nfunc) || !m->func_name[f][0]) {
                        if (!w->what) w->what = "a moving path point needs existing coordinates "
                                                "and named functions";
                        return;
                    }
                    wp(w, " %s %s", m->coord_name[c], m->func_name[f]);
                }
            } else {
                wp(w, "%s %s", t == STANCE_PATH_CONDITIONAL ? "conditional_point" : "point",
                   m->body_name[m->path_body[p]]);
                wns(w, m->path_pos[p], 3);
                if (t == STANCE_PATH_CONDITIONAL) {
                    if (!ok_index(m->path_coord[p], m->ncoord)) {
                        if (!w->what) w->what = "a conditional path point's coordinate does "
                                                "not exist";
                        return;
                    }
                    wp(w, " %s", m->coord_name[m->path_coord[p]]);
                    wns(w, m->path_range[p], 2);
                }
            }
            wp(w, "\n");
        }
        for (p = m->mtu_wrapadr[i]; p < m->mtu_wrapadr[i] + m->mtu_nwrap[i]; p++) {
            if (!ok_index(p, m->npwrap) || !ok_index(m->pwrap_wrap[p], m->nwrap)) {
                if (!w->what) w->what = "a muscle's path wrap refers to no wrap surface";
                return;
            }
            wp(w, "wrap %s %d %d", m->wrap_name[m->pwrap_wrap[p]], m->pwrap_range[p][0],
               m->pwrap_range[p][1]);
            if (m->pwrap_method[p] != STANCE_WRAP_HYBRID)
                wp(w, " %s", stance_wrap_method_name(m->pwrap_method[p]));
            wp(w, "\n");
        }
    }
}

/* wraps.txt: the wrap surfaces */
static void write_wraps(writer *w, const stance_model *m)
{
    int k, any_ell = 0;
    for (k = 0; k < m->nwrap; k++) any_ell |= m->wrap_type[k] == STANCE_WRAP_ELLIPSOID;
    wp(w, "# cylinder NAME BODY X Y Z OX OY OZ QUADRANT RADIUS LENGTH\n"
          "# sphere   NAME BODY X Y Z OX OY OZ QUADRANT RADIUS\n");
    if (any_ell) wp(w, "# ellipsoid NAME BODY X Y Z OX OY OZ QUADRANT A B C\n");
    for (k = 0; k < m->nwrap; k++) {
        int cyl = m->wrap_type[k] == STANCE_WRAP_CYLINDER, ell = m->wrap_type[k] == STANCE_WRAP_ELLIPSOID;
        if (!ok_index(m->wrap_body[k], m->nbody)) {
            if (!w->what) w->what = "a wrap surface's body does not exist";
            return;
        }
        wp(w, "%s %s %s", cyl ? "cylinder" : ell ? "ellipsoid" : "sphere", m->wrap_name[k],
           m->body_name[m->wrap_body[k]]);
        wns(w, m->wrap_pos[k], 3);
        wns(w, m->wrap_ori[k], 3);
        wp(w, " %s", stance_wrap_quadrant_name(m->wrap_axis[k], m->wrap_sign[k]));
        if (ell) wns(w, m->wrap_dim[k], 3);
        else wn(w, m->wrap_radius[k]);
        if (cyl) wn(w, m->wrap_length[k]);
        wp(w, "\n");
    }
}

/* limits.txt, back in OpenSim's units (degrees for rotations) */
static void write_limits(writer *w, const stance_model *m)
{
    int k;
    wp(w, "#     NAME COORD LOWER UPPER K_LOWER K_UPPER DAMPING TRANSITION\n");
    for (k = 0; k < m->nlimit; k++) {
        double u, v[6];
        if (!ok_index(m->lim_coord[k], m->ncoord)) {
            if (!w->what) w->what = "a limit's coordinate does not exist";
            return;
        }
        u = stance_limit_unit(m->coord_type[m->lim_coord[k]]);
        v[0] = m->lim_lower[k] / u;
        v[1] = m->lim_upper[k] / u;
        v[2] = m->lim_k_lower[k] * u;
        v[3] = m->lim_k_upper[k] * u;
        v[4] = m->lim_damping[k] * u;
        v[5] = m->lim_transition[k] / u;
        wp(w, "limit %s %s", m->lim_name[k], m->coord_name[m->lim_coord[k]]);
        wns(w, v, 6);
        wp(w, "\n");
    }
}

/* tendons.txt: every muscle's tendon, written when one of them is rigid */
static void write_tendons(writer *w, const stance_model *m)
{
    int i;
    for (i = 0; i < m->nmtu; i++)
        wp(w, "tendon %s %s\n", m->mtu_name[i],
           m->mtu_tendon[i] == STANCE_TENDON_RIGID ? "rigid" : "compliant");
}

static int any_rigid(const stance_model *m)
{
    int i;
    for (i = 0; i < m->nmtu; i++)
        if (m->mtu_tendon[i] == STANCE_TENDON_RIGID) return 1;
    return 0;
}

/* bushings.txt: a block per bushing */
static void write_bushings(writer *w, const stance_model *m)
{
    int k, j;
    for (k = 0; k < m->nbush; k++) {
        const int lin = m->bush_type[k] == STANCE_BUSH_LINEAR;
        for (j = 0; j < 2; j++)
            if (!ok_index(m->bush_body[k][j], m->nbody)) {
                if (!w->what) w->what = "a bushing's body does not exist";
                return;
            }
        wp(w, "bushing %s %s\n", m->bush_name[k], lin ? "linear" : "expression");
        for (j = 0; j < 2; j++) {
            wp(w, "frame%d %s", j + 1, m->body_name[m->bush_body[k][j]]);
            wns(w, m->bush_pos[k][j], 3);
            wns(w, m->bush_ori[k][j], 3);
            wp(w, "\n");
        }
        if (lin) {
            wp(w, "stiffness");
            wns(w, m->bush_k[k], 6);
            wp(w, "\n");
        }
        wp(w, "damping");
        wns(w, m->bush_c[k], 6);
        wp(w, "\n");
        for (j = 0; !lin && j < 6; j++) {
            const char *e = m->bush_expr[k][j], *c;
            for (c = e; *c; c++)
                if (*c == ' ' || *c == '\t' || *c == '\n' || *c == '\r' || *c == '\v' || *c == '\f'
                    || *c == '#') {
                    if (!w->what) w->what = "a bushing expression holds white space or '#'";
                    return;
                }
            if (!*e) {
                if (!w->what) w->what = "a bushing expression is empty";
                return;
            }
            wp(w, "expression %s %s\n", stance_bush_expr_name[j], e);
        }
    }
}

typedef void (*write_fn)(writer *w, const stance_model *m);

int stance_model_write(const stance_model *m, const char *dir, const char *source,
                       char *err, size_t errlen)
{
    static const char *const file[9] = { "model.txt", "bodies.txt", "functions.txt",
                                         "joints.txt", "wraps.txt", "muscles.txt", "limits.txt",
                                         "tendons.txt", "bushings.txt" };
    const write_fn body[9] = { write_model_txt, write_bodies, write_functions, write_joints,
                               write_wraps, write_muscles, write_limits, write_tendons,
                               write_bushings };
    /* wraps.txt, limits.txt and bushings.txt only for a model with wrap surfaces, limits
     * or bushings, tendons.txt only for one with a rigid tendon (absent: every tendon
     * compliant) */
    const int want[9] = { 1, 1, 1, 1, m->nwrap > 0, 1, m->nlimit > 0, any_rigid(m), m->nbush > 0 };
    char tmp[PATHBUF], fin[PATHBUF];
    struct stat st;
    int i, made = 0, rc = -1, fd;

    if (m->nbody < 1 || m->nbody > STANCE_MAX_BODY || m->ncoord < 0
        || m->ncoord > STANCE_MAX_COORD || m->nfunc < 0 || m->nfunc > STANCE_MAX_FUNC
        || m->nknot < 0 || m->nknot > STANCE_MAX_KNOT || m->nmtu < 0
        || m->nmtu > STANCE_MAX_MTU || m->npath < 0 || m->npath > STANCE_MAX_PATH
        || m->nlimit < 0 || m->nlimit > STANCE_MAX_LIMIT || m->nwrap < 0
        || m->nwrap > STANCE_MAX_WRAP || m->npwrap < 0 || m->npwrap > STANCE_MAX_PWRAP
        || m->nbush < 0 || m->nbush > STANCE_MAX_BUSH) {
        stance_err_set(err, errlen, "%s: the model's counts are out of range (not finalized?)", dir);
        return -1;
    }
    if (mkdir(dir, 0755) != 0) {
        int e = errno;
        if (e != EEXIST || stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
            stance_err_set(err, errlen, "%s: cannot create directory: %s", dir,
                    strerror(e == EEXIST ? ENOTDIR : e));
            return -1;
        }
    }
    for (i = 0; i < 9; i++) {
        writer w;
        if (!want[i]) continue;
        if (stance_model_join_path(tmp, sizeof tmp, dir, ".", file[i], ".tmp")) {
            stance_err_set(err, errlen, "%s: path too long", dir);
            goto cleanup;
        }
        memset(&w, 0, sizeof w);
        w.f = fopen(tmp, "w");
        if (!w.f) {
            stance_err_set(err, errlen, "%s: cannot create: %s", tmp, strerror(errno));
            goto cleanup;
        }
        made = i + 1;
        header(&w, source, file[i]);
        body[i](&w, m);
        if (!w.bad && fflush(w.f) != 0) w.bad = 1;
        if (!w.bad && fsync(fileno(w.f)) != 0) w.bad = 1;
        if (fclose(w.f) != 0) w.bad = 1;
        if (w.what) {
            stance_err_set(err, errlen, "%s: cannot write %s: %s", dir, file[i], w.what);
            goto cleanup;
        }
        if (w.nonfinite) {
            stance_err_set(err, errlen, "%s: cannot write %s: a value is NaN or infinite", dir, file[i]);
            goto cleanup;
        }
        if (w.bad) {
            stance_err_set(err, errlen, "%s: write failed: %s", tmp, strerror(errno));
            goto cleanup;
        }
    }
    for (i = 0; i < 9; i++) {
        if (!want[i]) continue;
        if (stance_model_join_path(tmp, sizeof tmp, dir, ".", file[i], ".tmp")
            || stance_model_join_path(fin, sizeof fin, dir, "", file[i], "")) {
            stance_err_set(err, errlen, "%s: path too long", dir);
            goto cleanup;
        }
        if (rename(tmp, fin) != 0) {
            stance_err_set(err, errlen, "%s: cannot rename to %s: %s", tmp, fin, strerror(errno));
            goto cleanup;
        }
    }
    made = 0;
    for (i = 0; i < 9; i++)
        if (!want[i] && stance_model_join_path(fin, sizeof fin, dir, "", file[i], "") == 0) {
            /* a folder re-imported without limits (wraps, rigid tendons) must not keep an
             * older file */
            if (remove(fin) != 0 && errno != ENOENT) {
                stance_err_set(err, errlen, "%s: cannot remove: %s", fin, strerror(errno));
                goto cleanup;
            }
        }
    rc = 0;
    /* make the renames durable too (best effort: not every file system syncs a folder) */
    fd = open(dir, O_RDONLY);
    if (fd >= 0) {
        (void)fsync(fd);
        close(fd);
    }
cleanup:
    for (i = 0; i < made; i++)
        if (want[i] && stance_model_join_path(tmp, sizeof tmp, dir, ".", file[i], ".tmp") == 0) remove(tmp);
    return rc;
}
