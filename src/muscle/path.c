/* stance — muscle paths (include/stance/muscle/path.h). */
#include "stance/muscle/path.h"

#include <math.h>
#include <string.h>

#include "muscle/path_point.h"
#include "stance/math/spatial.h"
#include "stance/model/function.h"

/* tolerance of OpenSim's ConditionalPathPoint range test */
#define COND_TOL 1e-5

int stance_path_point_active(const stance_model *m, const stance_data *d, int k)
{
    double q;
    if (m->path_type[k] != STANCE_PATH_CONDITIONAL) return 1;
    q = d->coord_q[m->path_coord[k]];
    return q >= m->path_range[k][0] - COND_TOL && q <= m->path_range[k][1] + COND_TOL;
}

/* a moving point driven by a coupled coordinate moves with the coordinate that one
 * follows (the chain rule) */
static void coupled_moving(const stance_model *m, const stance_data *d, path_point *p)
{
    int a;
    for (a = 0; a < 3; a++) {
        int c = p->dcoord[a];
        if (c < 0 || !m->coord_coupled[c]) continue;
        p->dcoord[a] = m->coord_couple_coord[c];
        p->dlocal[a] *= d->coord_dcouple[c];
    }
}

/* the position (into pos and show) and velocity (ground) of the point at local in body
 * b: the arithmetic of stance_point_pos and stance_point_vel, inlined here; show is
 * stored from the same values, not copied from pos (a wide load of the fresh narrow
 * stores would wait for them) */
static inline void point_motion(const stance_data *d, int b, const double local[3],
                                double pos[3], double show[3], double vel[3])
{
    const double *R = d->xmat[b], *v = d->v[b];
    double t[3], x, y, z;
    stm_m3_mulv(R, local, t);
    x = d->xpos[b][0] + t[0];
    y = d->xpos[b][1] + t[1];
    z = d->xpos[b][2] + t[2];
    pos[0] = show[0] = x;
    pos[1] = show[1] = y;
    pos[2] = show[2] = z;
    stm_v3_cross(v, local, t);
    t[0] += v[3]; t[1] += v[4]; t[2] += v[5];
    stm_m3_mulv(R, t, vel);
}

static inline void point_eval(const stance_model *m, const stance_data *d, int k, path_point *p)
{
    double rel[3] = { 0, 0, 0 }, t[3];
    int a;
    p->body = m->path_body[k];
    for (a = 0; a < 3; a++) { p->dcoord[a] = -1; p->dlocal[a] = 0.0; }
    if (m->path_type[k] == STANCE_PATH_MOVING) {
        for (a = 0; a < 3; a++) {
            int c = m->path_mcoord[k][a];
            double q = d->coord_q[c], lo = m->coord_range[c][0], hi = m->coord_range[c][1], s;
            /* the coordinate is clamped to its range before evaluation; at the clamp
             * the location does not move with q */
            int clamped = 0;
            if (q < lo) { q = lo; clamped = 1; }
            if (q > hi) { q = hi; clamped = 1; }
            p->local[a] = stance_fn_eval(m, m->path_mfunc[k][a], q, &s, NULL);
            if (!clamped) {
                p->dcoord[a] = c;
                p->dlocal[a] = s;
                rel[a] = s * d->coord_qd[c];
            }
        }
    } else {
        memcpy(p->local, m->path_pos[k], sizeof p->local);
    }
    point_motion(d, p->body, p->local, p->pos, p->show, p->vel);
    if (m->path_type[k] == STANCE_PATH_MOVING) {
        stm_m3_mulv(d->xmat[p->body], rel, t);
        for (a = 0; a < 3; a++) p->vel[a] += t[a];
        if (m->ncoupled) coupled_moving(m, d, p);
    }
}

/* the active points of muscle i, in order (*n of them), the unit vectors e of its
 * segments and its length: each segment as soon as its end point is there, from the
 * values just computed */
static double plain_path(const stance_model *m, const stance_data *d, int i, path_point *pts,
                         double (*e)[3], int *n_out)
{
    double L = 0.0, prev[3] = { 0.0, 0.0, 0.0 };
    int k, n = 0, a = m->mtu_pathadr[i], np = m->mtu_npath[i];
    for (k = a; k < a + np && n < STANCE_PATH_MAX_POINTS; k++) {
        double cur[3];
        int c;
        if (!stance_path_point_active(m, d, k)) continue;
        point_eval(m, d, k, &pts[n]);
        for (c = 0; c < 3; c++) cur[c] = pts[n].pos[c];
        if (n > 0) {
            double *es = e[n - 1], len;
            for (c = 0; c < 3; c++) es[c] = cur[c] - prev[c];
            len = sqrt(stm_v3_dot(es, es));
            L += len;
            for (c = 0; c < 3; c++) es[c] = len > 0 ? es[c] / len : 0.0;
        }
        for (c = 0; c < 3; c++) prev[c] = cur[c];
        n++;
    }
    *n_out = n;
    return L;
}

/* the same with the tangent points of the muscle's wraps; ln says what each point is */
static int wrapped_points(const stance_model *m, const stance_data *d, int i, path_point *pts,
                          path_link *ln, int need_grad)
{
    int k, n = 0, a = m->mtu_pathadr[i], np = m->mtu_npath[i];
    for (k = a; k < a + np && n < STANCE_PATH_MAX_POINTS; k++)
        if (stance_path_point_active(m, d, k)) {
            ln[n].src = k;
            ln[n].wrap = -1;
            ln[n].on_arc = 0;
            ln[n].arc = 0.0;
            ln[n].exact = 0;
            point_eval(m, d, k, &pts[n++]);
        }
    stance_path_wrap(m, d, i, pts, ln, &n, STANCE_PATH_MAX_POINTS, need_grad);
    return n;
}

/* the unit vectors of the segments of a path with wraps and its length (a straight
 * segment: the arithmetic of plain_path): a run on a wrap surface adds its length and
 * no pull (e = 0), so its tangent points are pulled only by their straight neighbours,
 * which is the surface's reaction (include/stance/muscle/wrap.h) */
static double wrapped_segments(int n, const path_point *pts, const path_link *ln, double (*e)[3])
{
    double L = 0.0;
    int s, a;
    for (s = 0; s + 1 < n; s++) {
        double len;
        if (ln[s].on_arc) {
            L += ln[s].arc;
            e[s][0] = e[s][1] = e[s][2] = 0.0;
            continue;
        }
        for (a = 0; a < 3; a++) e[s][a] = pts[s + 1].pos[a] - pts[s].pos[a];
        len = sqrt(stm_v3_dot(e[s], e[s]));
        L += len;
        for (a = 0; a < 3; a++) e[s][a] = len > 0 ? e[s][a] / len : 0.0;
    }
    return L;
}

/* is the run from point j over an ellipsoid with its exact gradient */
static int exact_run(const path_link *ln, int n, int j)
{
    return j >= 0 && j + 1 < n && ln[j].on_arc && ln[j].exact;
}

/* The runs over ellipsoids: their length depends on the points before (P) and after
 * (S) through the wrapping plane as well as the tangent points, so the straight
 * segments' unit vectors are replaced by the exact gradient: e = -dL/dP on P -> T1 and
 * dL/dS on T2 -> S. The reaction on the ellipsoid's body, dL/dP + dL/dS, must act on
 * the lines of those gradients through P and S (the length is unchanged by a rigid
 * motion of the three together, so its moment about any point is that of the two
 * pulls): T1 and T2 become the surface body's points on those lines nearest to where
 * they are, moving with that body (their `show` stays at the tangent points). Two such
 * runs meeting on one straight segment keep the tangent-point form (the envelope
 * theorem's pulls) there. */
static void exact_runs(const stance_model *m, const stance_data *d, path_point *pts,
                       const path_link *ln, double (*e)[3], int n)
{
    double at[STANCE_PATH_MAX_POINTS][3];
    int j, a;
    for (j = 0; j < n; j++) memcpy(at[j], pts[j].pos, sizeof at[j]);
    for (j = 1; j + 2 < n; j++) {
        int b = pts[j].body, k;
        if (!exact_run(ln, n, j) || exact_run(ln, n, j - 2) || exact_run(ln, n, j + 2)) continue;
        for (k = 0; k < 2; k++) {
            path_point *t = &pts[j + k];
            const double *x = at[k ? j + 2 : j - 1], *g = ln[j].grad[k];
            double r[3], y[3], gg = stm_v3_dot(g, g), lam = 0.0;
            /* y: the point of the line x + lam g nearest to the tangent point */
            if (gg > 0.0)
                for (a = 0; a < 3; a++) lam += (at[j + k][a] - x[a]) * g[a] / gg;
            for (a = 0; a < 3; a++) {
                e[k ? j + 1 : j - 1][a] = k ? g[a] : -g[a];
                y[a] = x[a] + lam * g[a];
                r[a] = y[a] - d->xpos[b][a];
            }
            stm_m3_tmulv(d->xmat[b], r, t->local);
            memcpy(t->pos, y, sizeof t->pos);
            stance_point_vel(m, d, b, t->local, t->vel);
        }
    }
}

/* does a run over an ellipsoid have another wrap's tangent point for its straight
 * neighbour (its plane then moves that point on its surface) */
static int coupled_runs(const path_link *ln, int n)
{
    int j;
    for (j = 1; j + 2 < n; j++)
        if (exact_run(ln, n, j) && (ln[j - 1].src < 0 || ln[j + 2].src < 0)) return 1;
    return 0;
}

/* dL/dx by the fourth-order central difference of the lengths at x -2h, -h, +h, +2h */
static double diff4(const double l[4], double h)
{
    return (8.0 * (l[2] - l[1]) - (l[3] - l[0])) / (12.0 * h);
}

/* muscle i's length (the wraps' fixed point to rounding) with its active points at
 * pts0[0..n0) (ln0 says which they are) and one surface moved by fr */
static double length_moved(const stance_model *m, const stance_data *d, int i,
                           const path_point *pts0, const path_link *ln0, int n0,
                           const path_frame *fr)
{
    path_point pts[STANCE_PATH_MAX_POINTS];
    path_link ln[STANCE_PATH_MAX_POINTS];
    int n = n0;
    memcpy(pts, pts0, (size_t)n0 * sizeof *pts);
    memcpy(ln, ln0, (size_t)n0 * sizeof *ln);
    return stance_path_wrap_length(m, d, i, fr, pts, ln, &n, STANCE_PATH_MAX_POINTS);
}

/* rotation by angle th about ground axis a, times R */
static void turn(int a, double th, const double R[9], double out[9])
{
    double c = cos(th), s = sin(th), Q[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    int b = (a + 1) % 3, k = (a + 2) % 3;
    Q[4 * b] = c;
    Q[4 * k] = c;
    Q[3 * b + k] = -s;
    Q[3 * k + b] = s;
    stm_m3_mul(Q, R, out);
}

/* the point of body b at ground position x, with its velocity */
static void body_point_at(const stance_model *m, const stance_data *d, int b, const double x[3],
                          path_point *p)
{
    double r[3];
    int a;
    for (a = 0; a < 3; a++) r[a] = x[a] - d->xpos[b][a];
    stm_m3_tmulv(d->xmat[b], r, p->local);
    memcpy(p->pos, x, sizeof p->pos);
    stance_point_vel(m, d, b, p->local, p->vel);
}

#define DIFF_H_POS 1e-5   /* m: step of the differences in a point's position   */
#define DIFF_H_ROT 1e-4   /* rad: step in a surface's orientation              */

/* The pulls of a path whose run over an ellipsoid has another wrap's tangent point
 * for a neighbour (coupled_runs): the length depends on every active path point and
 * every acting surface through the wraps' fixed point, so its gradient is taken by
 * differences of that fixed point (to rounding) in the ground position of each
 * active path point (pull -dL/dx there) and in the ground pose of each acting
 * surface: translations give dL/do, turns about the surface origin o the moment
 * dL/dth. That wrench, -(dL/do, dL/dth about o), is carried by the surface's two
 * tangent points: T1 takes the force F less f and stays put, T2 moves to T1 + u and
 * takes f, with u x f the couple F leaves about T1 (their `show` stays at the tangent
 * points). pull[n]: each point's pull per unit tension; pts' positions and
 * velocities are where those act. */
static void fixed_point_pulls(const stance_model *m, const stance_data *d, int i, path_point *pts,
                              const path_link *ln, int n, double (*pull)[3])
{
    path_point pts0[STANCE_PATH_MAX_POINTS];
    path_link ln0[STANCE_PATH_MAX_POINTS];
    int n0 = 0, s, k, a, j, e;
    /* the active path points, unwrapped: each length is the wraps' fixed point anew */
    for (s = 0; s < n; s++)
        if (ln[s].src >= 0) {
            pts0[n0] = pts[s];
            ln0[n0] = ln[s];
            ln0[n0].on_arc = 0;
            ln0[n0].arc = 0.0;
            ln0[n0].exact = 0;
            n0++;
        }
    /* the path points */
    for (s = 0, k = 0; s < n; s++) {
        double l[4];
        if (ln[s].src < 0) continue;
        for (a = 0; a < 3; a++) {
            double x = pts0[k].pos[a];
            for (j = 0; j < 4; j++) {
                pts0[k].pos[a] = x + (j < 2 ? j - 2 : j - 1) * DIFF_H_POS;
                l[j] = length_moved(m, d, i, pts0, ln0, n0, NULL);
            }
            pts0[k].pos[a] = x;
            pull[s][a] = -diff4(l, DIFF_H_POS);
        }
        k++;
    }
    /* the surfaces that act: their tangent points s, s + 1 */
    for (s = 0; s + 1 < n; s++) {
        int w, b;
        path_frame fr;
        double R[9], o[3], F[3], M[3], C[3], u[3], f[3], x2[3], l[4], cc;
        if (ln[s].src >= 0 || !ln[s].on_arc) continue;
        e = ln[s].wrap;
        w = m->pwrap_wrap[e];
        b = m->wrap_body[w];
        stm_m3_mul(d->xmat[b], m->wrap_rot[w], R);
        stm_m3_mulv(d->xmat[b], m->wrap_pos[w], o);
        for (a = 0; a < 3; a++) o[a] += d->xpos[b][a];
        fr.pwrap = e;
        for (a = 0; a < 3; a++) {
            memcpy(fr.rot, R, sizeof R);
            for (j = 0; j < 4; j++) {
                memcpy(fr.org, o, sizeof o);
                fr.org[a] += (j < 2 ? j - 2 : j - 1) * DIFF_H_POS;
                l[j] = length_moved(m, d, i, pts0, ln0, n0, &fr);
            }
            F[a] = -diff4(l, DIFF_H_POS);
            memcpy(fr.org, o, sizeof o);
            for (j = 0; j < 4; j++) {
                turn(a, (j < 2 ? j - 2 : j - 1) * DIFF_H_ROT, R, fr.rot);
                l[j] = length_moved(m, d, i, pts0, ln0, n0, &fr);
            }
            M[a] = -diff4(l, DIFF_H_ROT);
        }
        /* the couple about T1: C = M - (T1 - o) x F; u: 0.1 m across it */
        for (a = 0; a < 3; a++) u[a] = pts[s].show[a] - o[a];
        stm_v3_cross(u, F, C);
        for (a = 0; a < 3; a++) C[a] = M[a] - C[a];
        cc = sqrt(stm_v3_dot(C, C));
        memset(u, 0, sizeof u);
        if (cc > 0.0) {
            double ax[3] = { 0, 0, 0 }, un;
            int lo = 0;
            for (a = 1; a < 3; a++) if (fabs(C[a]) < fabs(C[lo])) lo = a;
            ax[lo] = 1.0;
            stm_v3_cross(C, ax, u);
            un = sqrt(stm_v3_dot(u, u));
            for (a = 0; a < 3; a++) u[a] *= 0.1 / un;
        }
        /* u x f = C with f = C x u / |u|^2 (u is across C) */
        stm_v3_cross(C, u, f);
        for (a = 0; a < 3; a++) {
            f[a] = cc > 0.0 ? f[a] / 0.01 : 0.0;
            pull[s][a] = F[a] - f[a];
            pull[s + 1][a] = f[a];
            x2[a] = pts[s].show[a] + u[a];
        }
        body_point_at(m, d, b, pts[s].show, &pts[s]);
        body_point_at(m, d, b, x2, &pts[s + 1]);
        s++;
    }
}

/* the current path of muscle i into pts (and ln), its length; *n its number of points;
 * need_grad 0: the length alone is wanted (pulls and anchors not exact over ellipsoids).
 * pull (if need_grad) gets each point's pull per unit tension, *direct 1, when those
 * are not the segments' e (fixed_point_pulls); else *direct is 0. */
static double current_path(const stance_model *m, const stance_data *d, int i, path_point *pts,
                           path_link *ln, double (*e)[3], int *n, int need_grad,
                           double (*pull)[3], int *direct)
{
    double L;
    *direct = 0;
    if (!m->mtu_nwrap[i]) return plain_path(m, d, i, pts, e, n);
    *n = wrapped_points(m, d, i, pts, ln, need_grad);
    L = wrapped_segments(*n, pts, ln, e);
    if (need_grad && coupled_runs(ln, *n)) {
        fixed_point_pulls(m, d, i, pts, ln, *n, pull);
        *direct = 1;
    } else if (need_grad) {
        exact_runs(m, d, pts, ln, e, *n);
    }
    return L;
}

/* the rate -sum pull . vel of pulls acting at points moving with vel */
static double pulls_rate(int n, const path_point *pts, const double (*pull)[3])
{
    double v = 0.0;
    int s;
    for (s = 0; s < n; s++) v -= stm_v3_dot(pull[s], pts[s].vel);
    return v;
}

/* net pull on point s per unit tension: toward the next point and toward the previous */
static inline void point_pull(int n, int s, const double (*e)[3], double f[3])
{
    int a;
    if (s + 1 < n && s > 0)
        for (a = 0; a < 3; a++) f[a] = (0.0 + e[s][a]) - e[s - 1][a];
    else if (s + 1 < n)
        for (a = 0; a < 3; a++) f[a] = 0.0 + e[s][a];
    else if (s > 0)
        for (a = 0; a < 3; a++) f[a] = 0.0 - e[s - 1][a];
    else
        for (a = 0; a < 3; a++) f[a] = 0.0;
}

/* generalized force of the moving points' own q-dependence: f . R dlocal/dq */
static void moving_terms(const stance_model *m, const stance_data *d, const path_point *p,
                         const double f[3], double T, double *gen)
{
    double fb[3];
    int a;
    stm_m3_tmulv(d->xmat[p->body], f, fb);
    for (a = 0; a < 3; a++) {
        int c = p->dcoord[a], k;
        if (c < 0) continue;
        k = m->coord_dof[c];
        if (k >= 0) gen[k] += T * fb[a] * p->dlocal[a];
    }
}

double stance_path_length(const stance_model *m, const stance_data *d, int i,
                          double *speed, double *gen)
{
    path_point pts[STANCE_PATH_MAX_POINTS];
    path_link ln[STANCE_PATH_MAX_POINTS];
    double e[STANCE_PATH_MAX_POINTS][3], pull[STANCE_PATH_MAX_POINTS][3], L;
    int n, s, direct;
    L = current_path(m, d, i, pts, ln, e, &n, speed || gen, pull, &direct);
    if (speed && direct) *speed = pulls_rate(n, pts, (const double (*)[3])pull);
    else if (speed) {
        double v = 0.0, dv[3];
        int a;
        for (s = 0; s + 1 < n; s++) {
            for (a = 0; a < 3; a++) dv[a] = pts[s + 1].vel[a] - pts[s].vel[a];
            v += stm_v3_dot(e[s], dv);
        }
        *speed = v;
    }
    if (gen)
        for (s = 0; s < n; s++) {
            double f[3];
            if (direct) memcpy(f, pull[s], sizeof f);
            else point_pull(n, s, (const double (*)[3])e, f);
            stance_point_force_gen(m, d, pts[s].body, pts[s].local, f, gen);
            moving_terms(m, d, &pts[s], f, 1.0, gen);
        }
    return L;
}

void stance_path_apply(const stance_model *m, const stance_data *d, int i, double T,
                       double (*fbody)[6], double *gen)
{
    path_point pts[STANCE_PATH_MAX_POINTS];
    path_link ln[STANCE_PATH_MAX_POINTS];
    double e[STANCE_PATH_MAX_POINTS][3], pull[STANCE_PATH_MAX_POINTS][3];
    int n, s, a, direct;
    current_path(m, d, i, pts, ln, e, &n, 1, pull, &direct);
    for (s = 0; s < n; s++) {
        double f[3], mom[3];
        if (direct) memcpy(f, pull[s], sizeof f);
        else point_pull(n, s, (const double (*)[3])e, f);
        for (a = 0; a < 3; a++) f[a] *= T;
        /* force at a point: moment about the ground origin is pos × f */
        stm_v3_cross(pts[s].pos, f, mom);
        for (a = 0; a < 3; a++) {
            fbody[pts[s].body][a] += mom[a];
            fbody[pts[s].body][3 + a] += f[a];
        }
        moving_terms(m, d, &pts[s], f, 1.0, gen);
    }
}

double stance_path_moment_arm(const stance_model *m, const stance_data *d, int i, int c)
{
    double gen[STANCE_MAX_COORD];
    int k = m->coord_dof[c];
    if (k < 0) return NAN;
    memset(gen, 0, sizeof gen);
    stance_path_length(m, d, i, NULL, gen);
    return gen[k];
}

int stance_paths_eval(const stance_model *m, const stance_data *d, stance_path_geom *g,
                      double *lmt, double *vmt)
{
    path_point pts[STANCE_PATH_MAX_POINTS];
    path_link ln[STANCE_PATH_MAX_POINTS];
    double e[STANCE_PATH_MAX_POINTS][3], pull[STANCE_PATH_MAX_POINTS][3];
    int i, n, s, a, j, top = 0, direct;
    if (d->stage < STANCE_STAGE_VELOCITY) return STANCE_STAGE_ERR;
    for (i = 0; i < m->nmtu; i++) {
        double v = 0.0, dv[3];
        lmt[i] = current_path(m, d, i, pts, ln, e, &n, 1, pull, &direct);
        if (direct) v = pulls_rate(n, pts, (const double (*)[3])pull);
        else
            for (s = 0; s + 1 < n; s++) {
                for (a = 0; a < 3; a++) dv[a] = pts[s + 1].vel[a] - pts[s].vel[a];
                v += stm_v3_dot(e[s], dv);
            }
        vmt[i] = v;
        g->adr[i] = top;
        g->npt[i] = n;
        for (s = 0; s < n; s++, top++) {
            const path_point *p = &pts[s];
            g->pt_body[top] = p->body;
            memcpy(g->pt_pos[top], p->pos, sizeof p->pos);
            memcpy(g->pt_show[top], p->show, sizeof p->show);
            if (direct) memcpy(g->pt_pull[top], pull[s], sizeof pull[s]);
            else point_pull(n, s, (const double (*)[3])e, g->pt_pull[top]);
            g->pt_moving[top] = p->dcoord[0] >= 0 || p->dcoord[1] >= 0 || p->dcoord[2] >= 0;
            if (!g->pt_moving[top]) {
                g->pt_mdof[top][0] = g->pt_mdof[top][1] = g->pt_mdof[top][2] = -1;
                continue;
            }
            for (a = 0; a < 3; a++) {
                int c = p->dcoord[a];
                g->pt_mdof[top][a] = c >= 0 ? m->coord_dof[c] : -1;
                if (c < 0) continue;
                /* d pos / d q = R e_a dlocal_a: column a of the body rotation, scaled */
                for (j = 0; j < 3; j++) g->pt_mdir[top][a][j] = d->xmat[p->body][3 * j + a] * p->dlocal[a];
            }
        }
    }
    return 0;
}

void stance_paths_apply(const stance_model *m, const stance_path_geom *g, const double *T,
                        double (*fbody)[6], double *gen)
{
    int i, s, a;
    for (i = 0; i < m->nmtu; i++) {
        double t = T[i];
        for (s = g->adr[i]; s < g->adr[i] + g->npt[i]; s++) {
            double f[3], mom[3];
            double *fb = fbody[g->pt_body[s]];
            for (a = 0; a < 3; a++) f[a] = t * g->pt_pull[s][a];
            stm_v3_cross(g->pt_pos[s], f, mom);
            fb[0] += mom[0]; fb[1] += mom[1]; fb[2] += mom[2];
            fb[3] += f[0]; fb[4] += f[1]; fb[5] += f[2];
            if (!g->pt_moving[s]) continue;
            for (a = 0; a < 3; a++)
                if (g->pt_mdof[s][a] >= 0) gen[g->pt_mdof[s][a]] += stm_v3_dot(f, g->pt_mdir[s][a]);
        }
    }
}
