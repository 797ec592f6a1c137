/* stance — a muscle's path over its wrap surfaces (src/muscle/path_point.h; the
 * geometry of one segment over one surface is in wrap.c).
 *
 * OpenSim stops repeating the wraps of a path with two or more of them once the length
 * changes by less than 0.5 mm (at most 8 rounds); here they repeat until it changes by
 * less than WRAP_TOL (at most WRAP_ROUNDS rounds), so that every tangent point is that
 * of its neighbours and the path is stationary in all of them: the length's
 * derivatives through the end points alone are then exact (but for a run over an
 * ellipsoid next to another wrap's tangent point, whose plane moves that point:
 * path.c differences stance_path_wrap_length, the same fixed point to rounding). */
#include "muscle/path_point.h"

#include <math.h>
#include <string.h>

#include "stance/math/spatial.h"
#include "stance/muscle/wrap.h"

#define WRAP_TOL    1e-12   /* m */
#define WRAP_ROUNDS 50
/* the same for the lengths differenced by path.c (wraps_pulls): to rounding */
#define WRAP_TOL_FINE    1e-15
#define WRAP_ROUNDS_FINE 200

/* a point in ground into surface w's frame; fr (if not NULL) is that frame in ground */
static void to_surface(const stance_model *m, const stance_data *d, int w, const path_frame *fr,
                       const double pos[3], double out[3])
{
    int b = m->wrap_body[w], k;
    double t[3], u[3];
    if (fr) {
        for (k = 0; k < 3; k++) t[k] = pos[k] - fr->org[k];
        stm_m3_tmulv(fr->rot, t, out);
        return;
    }
    for (k = 0; k < 3; k++) t[k] = pos[k] - d->xpos[b][k];
    stm_m3_tmulv(d->xmat[b], t, u);
    for (k = 0; k < 3; k++) u[k] -= m->wrap_pos[w][k];
    stm_m3_tmulv(m->wrap_rot[w], u, out);
}

/* the frame of path wrap e's surface, if fr moves it */
static const path_frame *frame_of(const path_frame *fr, int e)
{
    return fr && fr->pwrap == e ? fr : NULL;
}

/* segment p -> s over path wrap e's surface w, both in ground; an ellipsoid's exact
 * gradient into grad (ground frame) if grad is not NULL (fr is NULL then) */
static int wrap_segment(const stance_model *m, const stance_data *d, int e, const path_frame *fr,
                        const double p[3], const double s[3], stance_wrap_result *r, double grad[2][3])
{
    int w = m->pwrap_wrap[e], st, j;
    double pl[3], sl[3], g[6], u[3];
    to_surface(m, d, w, frame_of(fr, e), p, pl);
    to_surface(m, d, w, frame_of(fr, e), s, sl);
    if (m->wrap_type[w] == STANCE_WRAP_CYLINDER)
        return stance_wrap_cylinder(m->wrap_radius[w], m->wrap_length[w], m->wrap_axis[w],
                                    m->wrap_sign[w], pl, sl, r);
    if (m->wrap_type[w] == STANCE_WRAP_SPHERE)
        return stance_wrap_sphere(m->wrap_radius[w], m->wrap_axis[w], m->wrap_sign[w], pl, sl, r);
    st = stance_wrap_ellipsoid(m->wrap_dim[w], m->wrap_axis[w], m->wrap_sign[w], m->pwrap_method[e],
                               pl, sl, r, grad ? g : NULL);
    if (grad)
        for (j = 0; j < 2; j++) {
            /* L depends on the surface-frame points W^T (R^T (x - o) - pos): dL/dx = R W g */
            stm_m3_mulv(m->wrap_rot[w], g + 3 * j, u);
            stm_m3_mulv(d->xmat[m->wrap_body[w]], u, grad[j]);
        }
    return st;
}

/* tangent point t (surface frame of w) as a point of the surface's body; with the
 * surface moved by fr, its position alone */
static void tangent_point(const stance_model *m, const stance_data *d, int e, const path_frame *fr,
                          const double t[3], path_point *p, path_link *l)
{
    int w = m->pwrap_wrap[e], k;
    double u[3];
    memset(p, 0, sizeof *p);
    memset(l, 0, sizeof *l);
    p->body = m->wrap_body[w];
    l->src = -1;
    l->wrap = e;
    if (frame_of(fr, e)) {
        stm_m3_mulv(fr->rot, t, u);
        for (k = 0; k < 3; k++) p->pos[k] = fr->org[k] + u[k];
        return;
    }
    stm_m3_mulv(m->wrap_rot[w], t, u);
    for (k = 0; k < 3; k++) {
        p->local[k] = m->wrap_pos[w][k] + u[k];
        p->dcoord[k] = -1;
    }
    stance_point_pos(m, d, p->body, p->local, p->pos);
    memcpy(p->show, p->pos, sizeof p->show);
    stance_point_vel(m, d, p->body, p->local, p->vel);
}

/* remove path wrap e's two tangent points from the path, if it has them */
static void remove_wrap(path_point *pts, path_link *ln, int *n, int e)
{
    int j;
    for (j = 0; j + 1 < *n; j++)
        if (ln[j].wrap == e) {
            memmove(pts + j, pts + j + 2, (size_t)(*n - j - 2) * sizeof *pts);
            memmove(ln + j, ln + j + 2, (size_t)(*n - j - 2) * sizeof *ln);
            *n -= 2;
            return;
        }
}

static double path_length(const path_point *pts, const path_link *ln, int n)
{
    double L = 0.0;
    int s, k;
    for (s = 0; s + 1 < n; s++) {
        double d2 = 0.0;
        if (ln[s].on_arc) { L += ln[s].arc; continue; }
        for (k = 0; k < 3; k++) d2 += (pts[s + 1].pos[k] - pts[s].pos[k]) * (pts[s + 1].pos[k] - pts[s].pos[k]);
        L += sqrt(d2);
    }
    return L;
}

/* index in pts of the first (dir > 0) or last active model point of [lo, hi] (muscle's
 * path point indices), -1 if none is active */
static int range_end(const path_link *ln, int n, int adr, int lo, int hi, int dir)
{
    int j, k;
    for (k = dir > 0 ? lo : hi; dir > 0 ? k <= hi : k >= lo; k += dir)
        for (j = 0; j < n; j++)
            if (ln[j].src == adr + k) return j;
    return -1;
}

/* path wrap e over the current path: the status of the last segment tried (or of the
 * one taken, if it crossed the surface); 0 with nothing done if its range has no
 * active point (OpenSim then stops wrapping the path: -1) */
static int apply_one(const stance_model *m, const stance_data *d, int i, int e, const path_frame *fr,
                     path_point *pts, path_link *ln, int *n, int cap, int need_grad)
{
    int w = m->pwrap_wrap[e], np = m->mtu_npath[i], adr = m->mtu_pathadr[i];
    int lo = m->pwrap_range[e][0] < 1 ? 0 : m->pwrap_range[e][0] - 1;
    int hi = m->pwrap_range[e][1] < 1 ? np - 1 : m->pwrap_range[e][1] - 1;
    int start, end, s, best = -1, status = STANCE_WRAP_NONE;
    double min_change = INFINITY, g[2][3], gb[2][3];
    int ell = need_grad && m->wrap_type[w] == STANCE_WRAP_ELLIPSOID;
    stance_wrap_result r, rb;
    remove_wrap(pts, ln, n, e);
    start = range_end(ln, *n, adr, lo, hi, 1);
    end = range_end(ln, *n, adr, lo, hi, -1);
    if (start < 0 || end < 0) return -1;
    for (s = start; s < end; s++) {
        if (ln[s].wrap >= 0 && ln[s].wrap == ln[s + 1].wrap) continue;  /* another wrap's arc */
        /* an ellipsoid's gradient with it (a segment that misses costs no more) */
        status = wrap_segment(m, d, e, fr, pts[s].pos, pts[s + 1].pos, &r, ell ? g : NULL);
        if (status == STANCE_WRAP_MANDATORY) {
            best = s;
            rb = r;
            if (ell) memcpy(gb, g, sizeof gb);
            break;
        }
        if (status == STANCE_WRAP_WRAPPED) {
            double straight = 0.0, change;
            int k;
            for (k = 0; k < 3; k++)
                straight += (pts[s + 1].pos[k] - pts[s].pos[k]) * (pts[s + 1].pos[k] - pts[s].pos[k]);
            change = r.length - sqrt(straight);
            if (change < min_change) {
                min_change = change;
                best = s;
                rb = r;
            }
        }
    }
    if (best >= 0 && *n + 2 <= cap) {
        memmove(pts + best + 3, pts + best + 1, (size_t)(*n - best - 1) * sizeof *pts);
        memmove(ln + best + 3, ln + best + 1, (size_t)(*n - best - 1) * sizeof *ln);
        tangent_point(m, d, e, fr, rb.t1, &pts[best + 1], &ln[best + 1]);
        tangent_point(m, d, e, fr, rb.t2, &pts[best + 2], &ln[best + 2]);
        ln[best + 1].on_arc = 1;
        ln[best + 1].arc = rb.arc;
        if (ell) {
            /* the length through the plane as well as the tangent points: its gradient
             * (an ellipsoid wraps only a segment it is MANDATORY for) */
            memcpy(ln[best + 1].grad, gb, sizeof gb);
            ln[best + 1].exact = 1;
        }
        *n += 2;
    }
    return status;
}

/* the wraps of muscle i repeated until the length changes by less than tol (at most
 * max_rounds rounds); returns the length */
static double wrap_all(const stance_model *m, const stance_data *d, int i, const path_frame *fr,
                       path_point *pts, path_link *ln, int *n, int cap, int need_grad, double tol,
                       int max_rounds)
{
    int nw = m->mtu_nwrap[i], a = m->mtu_wrapadr[i], order[STANCE_MAX_PWRAP], result[2] = { 0, 0 };
    int rounds = nw < 2 ? 1 : max_rounds, kk, j;
    double last = INFINITY;
    for (j = 0; j < nw; j++) order[j] = j;
    for (kk = 0; kk < rounds; kk++) {
        double L;
        for (j = 0; j < nw; j++) {
            int st = apply_one(m, d, i, a + order[j], fr, pts, ln, n, cap, need_grad);
            if (st < 0) return path_length(pts, ln, *n);
            if (j < 2) result[j] = st;
        }
        L = path_length(pts, ln, *n);
        if (fabs(L - last) < tol) break;
        last = L;
        /* the first wrap missed and the second had an end inside its surface: the
         * second goes first from now on (OpenSim's rule) */
        if (kk == 0 && nw > 1 && result[0] == STANCE_WRAP_NONE && result[1] == STANCE_WRAP_INSIDE) {
            order[0] = 1;
            order[1] = 0;
            remove_wrap(pts, ln, n, a);
        }
    }
    return path_length(pts, ln, *n);
}

void stance_path_wrap(const stance_model *m, const stance_data *d, int i, path_point *pts,
                      path_link *ln, int *n, int cap, int need_grad)
{
    wrap_all(m, d, i, NULL, pts, ln, n, cap, need_grad, WRAP_TOL, WRAP_ROUNDS);
}

double stance_path_wrap_length(const stance_model *m, const stance_data *d, int i,
                               const path_frame *fr, path_point *pts, path_link *ln, int *n, int cap)
{
    return wrap_all(m, d, i, fr, pts, ln, n, cap, 0, WRAP_TOL_FINE, WRAP_ROUNDS_FINE);
}
