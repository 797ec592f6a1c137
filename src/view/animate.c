/* stance — the animation of a recorded run (include/stance/view/animate.h). Two passes
 * over the frames: the first finds the bounds of everything drawn, the second writes.
 * Each frame's geometry comes from the run's tables at that time: the pose by forward
 * kinematics of the interpolated coordinates, the muscle paths at that pose. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stance/base/error.h"
#include "stance/base/file.h"
#include "stance/dynamics/dynamics.h"
#include "stance/evaluate/svg.h"
#include "stance/muscle/path.h"
#include "stance/view/animate.h"

#define NVIEW 2
#define NBIN 10                 /* activation classes of the muscle paths            */
#define PANEL_H 480.0           /* px: the height the bounds are scaled to            */
#define MARGIN 24.0             /* px around each view                                */
#define TOP 56.0                /* px: title and time above the views                 */
#define BOTTOM 56.0             /* px: legend below                                   */
#define PLATFORM_HALF 0.4       /* m: half length of the drawn platform               */
#define PLATFORM_THICK 0.03     /* m                                                  */
#define FORCE_MIN 1.0           /* N: a foot carrying less draws no arrow             */

static const char *const view_name[NVIEW] = { "sagittal (seen from the right)",
                                              "frontal (seen from behind)" };
static const int view_axis[NVIEW] = { 0, 2 };       /* the ground axis drawn across */

/* the world of one frame, in ground coordinates */
typedef struct {
    stance_data d;
    stance_path_geom g;
    double lmt[STANCE_MAX_MTU], vmt[STANCE_MAX_MTU];
    int nseg;
    double seg[2 * STANCE_MAX_BODY][2][3];
    double vert[STANCE_MESH_MAX_VERT][3];
    double hull[STANCE_MESH_MAX_VERT + 1][2];
    double pts[STANCE_MESH_MAX_VERT][2];
    stance_view_frame fr;
} scratch;

/* px of the views: u across, v up */
typedef struct {
    double umin[NVIEW], umax[NVIEW], vmin, vmax;
    double scale, x0[NVIEW], y0;         /* px = x0 + scale (u - umin), py = y0 - scale (v - vmin) */
    double W, H;
} layout;

static void mat_vec(const double *R, const double *v, double *o)
{
    int i;
    for (i = 0; i < 3; i++) o[i] = R[3 * i] * v[0] + R[3 * i + 1] * v[1] + R[3 * i + 2] * v[2];
}

/* body b's point p (body coordinates) in ground */
static void body_point(const stance_data *d, int b, const double *p, double *o)
{
    int i;
    mat_vec(d->xmat[b], p, o);
    for (i = 0; i < 3; i++) o[i] += d->xpos[b][i];
}

/* the pose of frame k: kinematics, muscle paths, segments */
static void frame_pose(const stance_view_run *r, double t, scratch *s)
{
    const stance_model *m = r->w->m;
    double jc[STANCE_MAX_BODY][3];
    int b, c;
    stance_view_frame_at(r, t, &s->fr);
    stance_data_set_state(m, &s->d, s->fr.q, s->d.qd);
    stance_kinematics(m, &s->d);
    stance_paths_eval(m, &s->d, &s->g, s->lmt, s->vmt);
    for (b = 1; b < m->nbody; b++) body_point(&s->d, b, m->jnt_child_pos[b], jc[b]);
    s->nseg = 0;
    for (b = 1; b < m->nbody; b++) {
        int children = 0;
        for (c = b + 1; c < m->nbody; c++)
            if (m->body_parent[c] == b) {
                memcpy(s->seg[s->nseg][0], jc[b], sizeof jc[b]);
                memcpy(s->seg[s->nseg][1], jc[c], sizeof jc[c]);
                s->nseg++;
                children++;
            }
        if (!children) {        /* a leaf: to twice its mass center's offset */
            double com[3];
            int i;
            body_point(&s->d, b, m->body_com[b], com);
            memcpy(s->seg[s->nseg][0], jc[b], sizeof jc[b]);
            for (i = 0; i < 3; i++) s->seg[s->nseg][1][i] = 2.0 * com[i] - jc[b][i];
            s->nseg++;
        }
    }
}

/* ---------------------------------------------------------------- the convex hull */

static int cmp_pt(const void *a, const void *b)
{
    const double *p = a, *q = b;
    if (p[0] != q[0]) return p[0] < q[0] ? -1 : 1;
    if (p[1] != q[1]) return p[1] < q[1] ? -1 : 1;
    return 0;
}

static double cross(const double *o, const double *a, const double *b)
{
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

/* Andrew's monotone chain: the hull of pts[n] into hull (counter-clockwise, no repeat);
 * pts is sorted in place. Returns the number of hull points. */
static int convex_hull(double (*pts)[2], int n, double (*hull)[2])
{
    int i, k = 0, lo;
    qsort(pts, (size_t)n, sizeof pts[0], cmp_pt);
    if (n < 3) {
        for (i = 0; i < n; i++) memcpy(hull[i], pts[i], sizeof pts[i]);
        return n;
    }
    for (i = 0; i < n; i++) {
        while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) k--;
        memcpy(hull[k++], pts[i], sizeof pts[i]);
    }
    for (i = n - 2, lo = k + 1; i >= 0; i--) {
        while (k >= lo && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) k--;
        memcpy(hull[k++], pts[i], sizeof pts[i]);
    }
    return k - 1;
}

/* mesh k's vertices in ground, projected on view v: s->pts; their count */
static int mesh_points(const stance_view_run *r, scratch *s, int k, int v)
{
    const stance_mesh *me = &r->w->contact->mesh[k];
    int b = stance_body_index(r->w->m, me->body), i;
    if (b < 0) return 0;
    for (i = 0; i < me->nvert; i++) {
        double g[3];
        body_point(&s->d, b, me->vert[i], g);
        s->pts[i][0] = g[view_axis[v]];
        s->pts[i][1] = g[1];
    }
    return me->nvert;
}

/* ---------------------------------------------------------------- bounds */

static void grow(layout *L, int v, double u, double h)
{
    if (u < L->umin[v]) L->umin[v] = u;
    if (u > L->umax[v]) L->umax[v] = u;
    if (h < L->vmin) L->vmin = h;
    if (h > L->vmax) L->vmax = h;
}

static void grow3(layout *L, const double *p)
{
    int v;
    for (v = 0; v < NVIEW; v++) grow(L, v, p[view_axis[v]], p[1]);
}

/* the platform's rest centre: the mean of the feet's mesh origins at the first frame */
static void platform_centre(const stance_view_run *r, scratch *s, double c[3])
{
    const stance_contact *ct = r->w->contact;
    int k, n = 0, i;
    c[0] = c[1] = c[2] = 0.0;
    frame_pose(r, r->t0, s);
    for (k = 0; k < ct->nmesh; k++) {
        int b = stance_body_index(r->w->m, ct->mesh[k].body);
        double p[3];
        if (b < 0) continue;
        body_point(&s->d, b, ct->mesh[k].place_pos, p);
        for (i = 0; i < 3; i++) c[i] += p[i];
        n++;
    }
    for (i = 0; i < 3; i++) c[i] = n ? c[i] / n : 0.0;
    c[1] = r->w->floor_y;
}

/* everything frame k draws, into the bounds */
static void frame_bounds(const stance_view_run *r, scratch *s, const double pc[3], layout *L)
{
    const stance_model *m = r->w->m;
    int k, i, v;
    for (k = 0; k < s->nseg; k++) { grow3(L, s->seg[k][0]); grow3(L, s->seg[k][1]); }
    for (i = 0; i < m->nmtu; i++)
        for (k = 0; k < s->g.npt[i]; k++) grow3(L, s->g.pt_show[s->g.adr[i] + k]);
    for (v = 0; v < NVIEW; v++)
        for (k = 0; k < r->w->contact->nmesh; k++) {
            int n = mesh_points(r, s, k, v);
            for (i = 0; i < n; i++) grow(L, v, s->pts[i][0], s->pts[i][1]);
        }
    for (v = 0; v < NVIEW; v++) {
        double u = pc[view_axis[v]] + s->fr.platform[view_axis[v]];
        grow(L, v, u - PLATFORM_HALF, pc[1] - PLATFORM_THICK);
        grow(L, v, u + PLATFORM_HALF, pc[1]);
    }
    grow3(L, s->fr.com);
    for (k = 0; k < r->w->contact->nmesh; k++) {
        double e[3];
        for (i = 0; i < 3; i++) e[i] = s->fr.cop[k][i] + STANCE_VIEW_FORCE_M * s->fr.force[k][i];
        grow3(L, s->fr.cop[k]);
        grow3(L, e);
    }
}

static void layout_finish(layout *L)
{
    double vr = L->vmax - L->vmin, x = MARGIN;
    int v;
    if (!(vr > 0)) vr = 1.0;
    L->scale = PANEL_H / vr;
    for (v = 0; v < NVIEW; v++) {
        double w = L->scale * (L->umax[v] - L->umin[v]);
        if (w < 220.0) {          /* room for the view's name */
            double pad = (220.0 - w) / (2.0 * L->scale);
            L->umin[v] -= pad;
            L->umax[v] += pad;
            w = 220.0;
        }
        L->x0[v] = x;
        x += w + 2.0 * MARGIN;
    }
    L->W = ceil(x - MARGIN);
    if (L->W < 560.0) L->W = 560.0;
    L->y0 = TOP + PANEL_H;
    L->H = ceil(TOP + PANEL_H + BOTTOM);
}

static double PX(const layout *L, int v, double u) { return L->x0[v] + L->scale * (u - L->umin[v]); }
static double PY(const layout *L, double h) { return L->y0 - L->scale * (h - L->vmin); }

/* ---------------------------------------------------------------- writing */

static void moveto(FILE *f, const layout *L, int v, const double *p, char op)
{
    fprintf(f, "%c%.1f %.1f", op, PX(L, v, p[view_axis[v]]), PY(L, p[1]));
}

static const char *bin_colour(int b, char *buf)
{
    double a = (b + 0.5) / NBIN;
    int R = (int)lround(170 + 85 * a), G = (int)lround(170 - 150 * a), B = (int)lround(170 - 150 * a);
    sprintf(buf, "#%02x%02x%02x", R, G, B);
    return buf;
}

/* view v of the current frame */
static void write_view(FILE *f, const stance_view_run *r, scratch *s, const double pc[3],
                       const layout *L, int v)
{
    const stance_model *m = r->w->m;
    const int ax = view_axis[v];
    double u = pc[ax] + s->fr.platform[ax], x0, x1, y0, y1, mk;
    char col[16];
    int k, i, b;
    /* the floor, with marks every 10 cm that move with it */
    x0 = PX(L, v, u - PLATFORM_HALF); x1 = PX(L, v, u + PLATFORM_HALF);
    y0 = PY(L, pc[1]); y1 = PY(L, pc[1] - PLATFORM_THICK);
    fprintf(f, "<rect class=\"floor\" x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" "
               "fill=\"#c9b68f\" stroke=\"#6b5a3a\"/>\n<path stroke=\"#6b5a3a\" d=\"", x0, y0,
            x1 - x0, y1 - y0);
    for (mk = -PLATFORM_HALF + 0.1; mk < PLATFORM_HALF - 1e-9; mk += 0.1)
        fprintf(f, "M%.1f %.1fL%.1f %.1f", PX(L, v, u + mk), y0, PX(L, v, u + mk), y1);
    fprintf(f, "\"/>\n");
    /* the feet */
    for (k = 0; k < r->w->contact->nmesh; k++) {
        int n = mesh_points(r, s, k, v), h = convex_hull(s->pts, n, s->hull);
        fprintf(f, "<polygon class=\"foot\" fill=\"none\" stroke=\"#4060a0\" points=\"");
        for (i = 0; i < h; i++)
            fprintf(f, "%s%.1f,%.1f", i ? " " : "", PX(L, v, s->hull[i][0]), PY(L, s->hull[i][1]));
        fprintf(f, "\"/>\n");
    }
    /* the muscles, by activation tenth */
    for (b = 0; b < NBIN; b++) {
        int any = 0;
        for (i = 0; i < m->nmtu; i++) {
            double a = s->fr.act[i];
            int bi = (int)floor(a * NBIN);
            if (bi < 0) bi = 0;
            if (bi >= NBIN) bi = NBIN - 1;
            if (bi != b || s->g.npt[i] < 2) continue;
            if (!any)
                fprintf(f, "<path class=\"muscles\" fill=\"none\" stroke=\"%s\" stroke-width=\"1.5\" d=\"",
                        bin_colour(b, col));
            any = 1;
            for (k = 0; k < s->g.npt[i]; k++)
                moveto(f, L, v, s->g.pt_show[s->g.adr[i] + k], k ? 'L' : 'M');
        }
        if (any) fprintf(f, "\"/>\n");
    }
    /* the skeleton */
    fprintf(f, "<path class=\"skeleton\" fill=\"none\" stroke=\"#202020\" stroke-width=\"3\" "
               "stroke-linecap=\"round\" d=\"");
    for (k = 0; k < s->nseg; k++) {
        moveto(f, L, v, s->seg[k][0], 'M');
        moveto(f, L, v, s->seg[k][1], 'L');
    }
    fprintf(f, "\"/>\n");
    /* the mass center, its plumb line and its projection on the floor */
    {
        double g[3];
        memcpy(g, s->fr.com, sizeof g);
        g[1] = pc[1];
        fprintf(f, "<path class=\"com-line\" stroke=\"#208020\" stroke-dasharray=\"4 3\" d=\"");
        moveto(f, L, v, s->fr.com, 'M');
        moveto(f, L, v, g, 'L');
        fprintf(f, "\"/>\n<circle class=\"com\" cx=\"%.1f\" cy=\"%.1f\" r=\"6\" fill=\"#20a020\" "
                   "stroke=\"#000000\"/>\n<circle class=\"com-ground\" cx=\"%.1f\" cy=\"%.1f\" "
                   "r=\"4\" fill=\"#20a020\"/>\n",
                PX(L, v, s->fr.com[ax]), PY(L, s->fr.com[1]), PX(L, v, g[ax]), PY(L, g[1]));
    }
    /* the floor forces */
    for (k = 0; k < r->w->contact->nmesh; k++) {
        double e[3], px, py, ex, ey, dx, dy, len;
        if (!(s->fr.force[k][1] > FORCE_MIN)) continue;
        for (i = 0; i < 3; i++) e[i] = s->fr.cop[k][i] + STANCE_VIEW_FORCE_M * s->fr.force[k][i];
        px = PX(L, v, s->fr.cop[k][ax]); py = PY(L, s->fr.cop[k][1]);
        ex = PX(L, v, e[ax]); ey = PY(L, e[1]);
        dx = ex - px; dy = ey - py; len = sqrt(dx * dx + dy * dy);
        fprintf(f, "<path class=\"force\" fill=\"none\" stroke=\"#d07000\" stroke-width=\"2\" "
                   "d=\"M%.1f %.1fL%.1f %.1f", px, py, ex, ey);
        if (len > 8.0) {        /* the head: two strokes back from the tip */
            double ux = dx / len, uy = dy / len;
            fprintf(f, "M%.1f %.1fL%.1f %.1fL%.1f %.1f", ex - 7 * ux + 4 * uy, ey - 7 * uy - 4 * ux,
                    ex, ey, ex - 7 * ux - 4 * uy, ey - 7 * uy + 4 * ux);
        }
        fprintf(f, "\"/>\n");
    }
}

int stance_view_frame_count(const stance_view_run *r, double fps)
{
    double span = r->t1 - r->t0;
    int n = (int)floor(span * fps + 1e-9) + 1;
    if (r->t0 + (n - 1) / fps < r->t1 - 1e-9) n++;     /* the last row's time */
    return n;
}

static double frame_time(const stance_view_run *r, double fps, int k)
{
    double t = r->t0 + k / fps;
    return t > r->t1 ? r->t1 : t;
}

/* the lines drawn once: titles, the floor's rest marks, the legend */
static void write_static(FILE *f, const double pc[3], const layout *L)
{
    char col[16];
    int v, b;
    for (v = 0; v < NVIEW; v++) {
        double cx = PX(L, v, pc[view_axis[v]]), y = PY(L, pc[1] - PLATFORM_THICK);
        fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\" font-size=\"14\">%s</text>\n",
                0.5 * (PX(L, v, L->umin[v]) + PX(L, v, L->umax[v])), TOP - 8.0, view_name[v]);
        /* where the floor's centre is at rest */
        fprintf(f, "<polygon class=\"rest\" fill=\"#808080\" points=\"%.1f,%.1f %.1f,%.1f %.1f,%.1f\"/>\n",
                cx, y + 2, cx - 6, y + 12, cx + 6, y + 12);
    }
    for (b = 0; b < NBIN; b++)
        fprintf(f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"14\" height=\"10\" fill=\"%s\"/>\n",
                MARGIN + 120 + 14.0 * b, L->H - 40.0, bin_colour(b, col));
    fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" font-size=\"12\">muscles: activation 0</text>\n"
               "<text x=\"%.1f\" y=\"%.1f\" font-size=\"12\">1</text>\n"
               "<text x=\"%.1f\" y=\"%.1f\" font-size=\"12\">green: mass center and its "
               "projection on the floor; orange: floor force (0.4 m per kN)</text>\n",
            MARGIN, L->H - 31.0, MARGIN + 126 + 14.0 * NBIN, L->H - 31.0, MARGIN, L->H - 12.0);
}

int stance_view_animate(FILE *f, const stance_view_run *r, double fps, char *err,
                        size_t errlen)
{
    scratch *s;
    layout L;
    double pc[3], dur;
    int n, k, v;
    if (!(fps > 0 && fps <= STANCE_VIEW_FPS_MAX)) {
        stance_err_set(err, errlen, "frame rate %g: expected (0, %g] frames per second", fps,
                       STANCE_VIEW_FPS_MAX);
        return -1;
    }
    if (!(s = calloc(1, sizeof *s))) {
        stance_err_set(err, errlen, "out of memory");
        return -1;
    }
    stance_data_init(r->w->m, &s->d);
    n = stance_view_frame_count(r, fps);
    dur = n / fps;
    for (v = 0; v < NVIEW; v++) { L.umin[v] = HUGE_VAL; L.umax[v] = -HUGE_VAL; }
    L.vmin = HUGE_VAL; L.vmax = -HUGE_VAL;
    platform_centre(r, s, pc);
    for (k = 0; k < n; k++) {
        frame_pose(r, frame_time(r, fps, k), s);
        frame_bounds(r, s, pc, &L);
    }
    layout_finish(&L);
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
               "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"%.0f\" "
               "height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\" font-family=\"Helvetica, Arial, "
               "sans-serif\" data-frames=\"%d\" data-fps=\"%g\">\n<title>stance run: %.4g s, "
               "%d frames at %g per second</title>\n"
               "<rect x=\"0\" y=\"0\" width=\"%.0f\" height=\"%.0f\" fill=\"#ffffff\"/>\n",
            L.W, L.H, L.W, L.H, n, fps, r->t1 - r->t0, n, fps, L.W, L.H);
    write_static(f, pc, &L);
    for (k = 0; k < n; k++) {
        double t = frame_time(r, fps, k), a = (double)k / n, b = (double)(k + 1) / n;
        frame_pose(r, t, s);
        fprintf(f, "<g class=\"frame\" visibility=\"hidden\"><animate attributeName=\"visibility\" "
                   "calcMode=\"discrete\" dur=\"%.6gs\" repeatCount=\"indefinite\" ", dur);
        if (n == 1) fprintf(f, "values=\"visible\" keyTimes=\"0\"/>\n");
        else if (k == 0) fprintf(f, "values=\"visible;hidden\" keyTimes=\"0;%.6g\"/>\n", b);
        else if (k == n - 1) fprintf(f, "values=\"hidden;visible\" keyTimes=\"0;%.6g\"/>\n", a);
        else fprintf(f, "values=\"hidden;visible;hidden\" keyTimes=\"0;%.6g;%.6g\"/>\n", a, b);
        for (v = 0; v < NVIEW; v++) write_view(f, r, s, pc, &L, v);
        fprintf(f, "<text class=\"time\" x=\"%.1f\" y=\"20\" font-size=\"15\">t = %.2f s</text>\n</g>\n",
                MARGIN, t);
    }
    fprintf(f, "</svg>\n");
    free(s);
    if (ferror(f)) {
        stance_err_set(err, errlen, "writing the animation failed");
        return -1;
    }
    return 0;
}

int stance_view_animate_file(const char *dir, const char *path, double fps, int *nframes,
                             char *err, size_t errlen)
{
    stance_view_run r;
    char tmp[4200];
    FILE *f;
    if (stance_view_run_load(dir, &r, err, errlen)) return -1;
    if (!(f = stance_atomic_open(path, tmp, sizeof tmp, err, errlen))) {
        stance_view_run_free(&r);
        return -1;
    }
    if (stance_view_animate(f, &r, fps, err, errlen)) {
        fclose(f);
        remove(tmp);
        stance_view_run_free(&r);
        return -1;
    }
    if (nframes) *nframes = stance_view_frame_count(&r, fps);
    stance_view_run_free(&r);
    return stance_atomic_commit(f, tmp, path, err, errlen);
}
