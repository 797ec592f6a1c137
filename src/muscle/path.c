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

/* the position and velocity (ground) of the point at local in body b: the arithmetic
 * of stance_point_pos and stance_point_vel, inlined here */
static inline void point_motion(const stance_data *d, int b, const double local[3],
                                double pos[3], double vel[3])
{
    const double *R = d->xmat[b], *v = d->v[b];
    double t[3];
    stm_m3_mulv(R, local, t);
    pos[0] = d->xpos[b][0] + t[0];
    pos[1] = d->xpos[b][1] + t[1];
    pos[2] = d->xpos[b][2] + t[2];
    stm_v3_cross(v, local, t);
    t[0] += v[3]; t[1] += v[4]; t[2] += v[5];
    stm_m3_mulv(R, t, vel);
}

static void point_eval(const stance_model *m, const stance_data *d, int k, path_point *p)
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
    point_motion(d, p->body, p->local, p->pos, p->vel);
    memcpy(p->show, p->pos, sizeof p->show);
    if (m->path_type[k] == STANCE_PATH_MOVING) {
        stm_m3_mulv(d->xmat[p->body], rel, t);
        for (a = 0; a < 3; a++) p->vel[a] += t[a];
        if (m->ncoupled) coupled_moving(m, d, p);
    }
}

/* the active points of muscle i, in order; returns their number */
static int active_points(const stance_model *m, const stance_data *d, int i, path_point *pts)
{
    int k, n = 0, a = m->mtu_pathadr[i], np = m->mtu_npath[i];
    for (k = a; k < a + np && n < STANCE_PATH_MAX_POINTS; k++)
        if (stance_path_point_active(m, d, k)) point_eval(m, d, k, &pts[n++]);
    return n;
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

/* unit vectors of the segments and the length */
static double segments(int n, const path_point *pts, double (*e)[3])
{
    double L = 0.0;
    int s, a;
    for (s = 0; s + 1 < n; s++) {
        double len;
        for (a = 0; a < 3; a++) e[s][a] = pts[s + 1].pos[a] - pts[s].pos[a];
        len = sqrt(stm_v3_dot(e[s], e[s]));
        L += len;
        for (a = 0; a < 3; a++) e[s][a] = len > 0 ? e[s][a] / len : 0.0;
    }
    return L;
}

/* the same for a path with wraps: a run on a wrap surface adds its length and no pull
 * (e = 0), so its tangent points are pulled only by their straight neighbours, which is
 * the surface's reaction (include/stance/muscle/wrap.h) */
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

/* the current path of muscle i into pts (and ln), its length; *n its number of points;
 * need_grad 0: the length alone is wanted (pulls and anchors not exact over ellipsoids) */
static double current_path(const stance_model *m, const stance_data *d, int i, path_point *pts,
                           path_link *ln, double (*e)[3], int *n, int need_grad)
{
    double L;
    if (!m->mtu_nwrap[i]) {
        *n = active_points(m, d, i, pts);
        return segments(*n, pts, e);
    }
    *n = wrapped_points(m, d, i, pts, ln, need_grad);
    L = wrapped_segments(*n, pts, ln, e);
    if (need_grad) exact_runs(m, d, pts, ln, e, *n);
    return L;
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
    double e[STANCE_PATH_MAX_POINTS][3], L;
    int n, s;
    L = current_path(m, d, i, pts, ln, e, &n, speed || gen);
    if (speed) {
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
            point_pull(n, s, (const double (*)[3])e, f);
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
    double e[STANCE_PATH_MAX_POINTS][3];
    int n, s, a;
    current_path(m, d, i, pts, ln, e, &n, 1);
    for (s = 0; s < n; s++) {
        double f[3], mom[3];
        point_pull(n, s, (const double (*)[3])e, f);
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
    double e[STANCE_PATH_MAX_POINTS][3];
    int i, n, s, a, j, top = 0;
    if (d->stage < STANCE_STAGE_VELOCITY) return STANCE_STAGE_ERR;
    for (i = 0; i < m->nmtu; i++) {
        double v = 0.0, dv[3];
        lmt[i] = current_path(m, d, i, pts, ln, e, &n, 1);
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
            point_pull(n, s, (const double (*)[3])e, g->pt_pull[top]);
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
