/* stance — SVG figures (include/stance/evaluate/svg.h): Fig 3B, Fig 5, Fig 6A of Kaminishi et
 * al. (2019) drawn from our data. Plain fprintf; coordinates in px, y down. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "stance/base/consts.h"
#include "stance/sim/perturb.h"
#include "stance/evaluate/svg.h"

#define NDIR 12

/* eleven distinguishable colours, one per controller group */
static const char *const palette[11] = {
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b",
    "#e377c2", "#7f7f7f", "#bcbd22", "#17becf", "#000000"
};

int stance_svg_escape(FILE *f, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '&':  fputs("&amp;", f); break;
        case '<':  fputs("&lt;", f); break;
        case '>':  fputs("&gt;", f); break;
        case '"':  fputs("&quot;", f); break;
        case '\'': fputs("&apos;", f); break;
        default:   fputc(*s, f); break;
        }
    }
    return ferror(f) ? -1 : 0;
}

static void doc_open(FILE *f, int w, int h, const char *title)
{
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
               "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"%d\" "
               "height=\"%d\" viewBox=\"0 0 %d %d\" font-family=\"Helvetica, Arial, sans-serif\">\n",
            w, h, w, h);
    fprintf(f, "<title>");
    stance_svg_escape(f, title);
    fprintf(f, "</title>\n<rect x=\"0\" y=\"0\" width=\"%d\" height=\"%d\" fill=\"#ffffff\"/>\n", w, h);
}

static int doc_close(FILE *f)
{
    fprintf(f, "</svg>\n");
    return ferror(f) ? -1 : 0;
}

/* text at (x, y) with an anchor and a size */
static void text_at(FILE *f, double x, double y, const char *anchor, double size,
                    const char *cls, const char *s)
{
    fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"%s\" font-size=\"%.1f\"", x, y,
            anchor, size);
    if (cls) fprintf(f, " class=\"%s\"", cls);
    fputc('>', f);
    stance_svg_escape(f, s);
    fprintf(f, "</text>\n");
}

/* a "nice" tick step (1, 2 or 5 × 10^k) giving about n ticks over span */
static double nice_step(double span, int n)
{
    double raw = span / (n > 0 ? n : 1), p, r;
    if (!(raw > 0)) return 1.0;
    p = pow(10.0, floor(log10(raw)));
    r = raw / p;
    return (r <= 1.0 ? 1.0 : r <= 2.0 ? 2.0 : r <= 5.0 ? 5.0 : 10.0) * p;
}

/* ------------------------------------------------------------ Fig 3B */

int stance_svg_fig3b(FILE *f, int samples)
{
    const int W = 640, H = 400;
    const double x0 = 70, x1 = 610, y0 = 40, y1 = 340;     /* plot area */
    const double tmin = -50, tmax = 350, ymax = 3.5;       /* ms, cm     */
    stance_perturb p;
    char buf[64];
    double t;
    int k;
#define PX(tms) (x0 + ((tms) - tmin) / (tmax - tmin) * (x1 - x0))
#define PY(cm) (y1 - (cm) / ymax * (y1 - y0))
    if (samples < 2) samples = 2;
    stance_perturb_paper(&p, 0.0, 0.0);
    doc_open(f, W, H, "Fig 3B: support surface translation (Eq 6) and the 70-270 ms window");
    /* the response window of Eq 13 */
    fprintf(f, "<rect class=\"window\" x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" "
               "fill=\"#e03030\" fill-opacity=\"0.25\" stroke=\"none\"/>\n",
            PX(70.0), y0, PX(270.0) - PX(70.0), y1 - y0);
    text_at(f, 0.5 * (PX(70.0) + PX(270.0)), y0 + 16, "middle", 12, NULL,
            "70-270 ms: integrated activation (Eq 13)");
    /* axes and ticks */
    fprintf(f, "<g stroke=\"#000000\" stroke-width=\"1\">\n"
               "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n"
               "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n",
            x0, y1, x1, y1, x0, y1, x0, y0);
    for (t = 0; t <= tmax + 1e-9; t += 50)
        fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n", PX(t), y1, PX(t), y1 + 5);
    for (k = 0; k <= 3; k++)
        fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n", x0 - 5, PY(k), x0, PY(k));
    fprintf(f, "</g>\n");
    for (t = 0; t <= tmax + 1e-9; t += 50) {
        snprintf(buf, sizeof buf, "%g", t);
        text_at(f, PX(t), y1 + 20, "middle", 12, NULL, buf);
    }
    for (k = 0; k <= 3; k++) {
        snprintf(buf, sizeof buf, "%d", k);
        text_at(f, x0 - 9, PY(k) + 4, "end", 12, NULL, buf);
    }
    text_at(f, 0.5 * (x0 + x1), H - 12, "middle", 13, NULL, "time after perturbation onset (ms)");
    fprintf(f, "<text x=\"18\" y=\"%.2f\" text-anchor=\"middle\" font-size=\"13\" "
               "transform=\"rotate(-90 18 %.2f)\">translation (cm)</text>\n",
            0.5 * (y0 + y1), 0.5 * (y0 + y1));
    /* the profile */
    fprintf(f, "<polyline class=\"profile\" fill=\"none\" stroke=\"#000000\" stroke-width=\"2\" points=\"");
    for (k = 0; k < samples; k++) {
        double tms = tmin + (tmax - tmin) * k / (samples - 1), pos[3];
        stance_perturb_eval(&p, tms / 1000.0, pos, NULL, NULL);
        fprintf(f, "%s%.2f,%.2f", k ? " " : "", PX(tms), PY(100.0 * pos[2]));
    }
    fprintf(f, "\"/>\n");
    text_at(f, x1, y0 - 12, "end", 12, NULL,
            "y(t) = 30(t/200)^3 - 45(t/200)^4 + 18(t/200)^5 cm, 0 <= t <= 200 ms");
#undef PX
#undef PY
    return doc_close(f);
}

/* ------------------------------------------------------------ Fig 5 */

int stance_svg_fig5(FILE *f, int ndir, const double *dir_deg, int nline,
                    const char *const *name, const double *mean, const double *sd,
                    const char *title)
{
    const int W = 980, H = 40 + (nline * 18 > 460 ? nline * 18 : 460) + 60;
    const double x0 = 70, x1 = 650, y0 = 40, y1 = H - 60.0;
    double ymax = 0.0, step, v;
    char buf[96];
    int l, k, first;
    for (l = 0; l < nline; l++)
        for (k = 0; k < ndir; k++) {
            double m = mean[l * ndir + k], s = sd ? sd[l * ndir + k] : 0.0;
            if (!isfinite(m)) continue;
            if (!isfinite(s)) s = 0.0;
            if (m + s > ymax) ymax = m + s;
        }
    if (!(ymax > 0)) ymax = 1.0;
    step = nice_step(ymax, 6);
    ymax = step * ceil(ymax / step - 1e-9);
#define PX(k) (ndir > 1 ? x0 + 20 + (x1 - x0 - 40) * (double)(k) / (ndir - 1) : 0.5 * (x0 + x1))
#define PY(val) (y1 - (val) / ymax * (y1 - y0))
    doc_open(f, W, H, title ? title : "Fig 5: normalised PD gains against perturbation direction");
    if (title) text_at(f, 0.5 * (x0 + x1), 22, "middle", 14, NULL, title);
    /* axes, grid and ticks */
    fprintf(f, "<g stroke=\"#000000\" stroke-width=\"1\">\n"
               "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n"
               "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n</g>\n",
            x0, y1, x1, y1, x0, y1, x0, y0);
    for (v = 0; v <= ymax + 1e-9 * ymax; v += step) {
        fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#dddddd\"/>\n",
                x0, PY(v), x1, PY(v));
        snprintf(buf, sizeof buf, "%g", v);
        text_at(f, x0 - 6, PY(v) + 4, "end", 11, NULL, buf);
    }
    for (k = 0; k < ndir; k++) {
        snprintf(buf, sizeof buf, "%g\xc2\xb0", dir_deg[k]);
        text_at(f, PX(k), y1 + 18, "middle", 12, NULL, buf);
    }
    text_at(f, 0.5 * (x0 + x1), y1 + 40, "middle", 13, NULL, "perturbation direction");
    fprintf(f, "<text x=\"18\" y=\"%.2f\" text-anchor=\"middle\" font-size=\"13\" "
               "transform=\"rotate(-90 18 %.2f)\">gain / mean of the 22 gains</text>\n",
            0.5 * (y0 + y1), 0.5 * (y0 + y1));
    /* one line per gain, error bars, legend */
    for (l = 0; l < nline; l++) {
        const char *col = palette[(l / 2) % 11];
        const char *dash = (l % 2) ? " stroke-dasharray=\"6,3\"" : "";
        fprintf(f, "<polyline class=\"mean\" fill=\"none\" stroke=\"%s\" stroke-width=\"1.5\"%s points=\"",
                col, dash);
        first = 1;
        for (k = 0; k < ndir; k++) {
            double m = mean[l * ndir + k];
            if (!isfinite(m)) continue;
            fprintf(f, "%s%.2f,%.2f", first ? "" : " ", PX(k), PY(m));
            first = 0;
        }
        fprintf(f, "\"/>\n");
        for (k = 0; k < ndir && sd; k++) {
            double m = mean[l * ndir + k], s = sd[l * ndir + k];
            double xk = PX(k) + (l - 0.5 * (nline - 1)) * 0.6;   /* spread the bars */
            if (!isfinite(m) || !isfinite(s) || !(s > 0)) continue;
            fprintf(f, "<line class=\"sd\" x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" "
                       "stroke=\"%s\" stroke-width=\"0.8\"/>\n",
                    xk, PY(m - s), xk, PY(m + s), col);
        }
        fprintf(f, "<g class=\"legend\"><line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" "
                   "stroke=\"%s\" stroke-width=\"1.5\"%s/>",
                x1 + 30, y0 + 18.0 * l, x1 + 60, y0 + 18.0 * l, col, dash);
        fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" font-size=\"12\">", x1 + 66, y0 + 18.0 * l + 4);
        stance_svg_escape(f, name[l]);
        fprintf(f, "</text></g>\n");
    }
#undef PX
#undef PY
    return doc_close(f);
}

/* ------------------------------------------------------------ Fig 6A */

static int all_finite(const double *v, int n)
{
    int k;
    for (k = 0; k < n; k++)
        if (!isfinite(v[k])) return 0;
    return 1;
}

/* the 12 points of a radar polygon of values v (clamped to [0, 1]) */
static void radar_points(FILE *f, double cx, double cy, double R, const double *v)
{
    int k;
    for (k = 0; k < NDIR; k++) {
        double th = k * (STANCE_PI / 6.0), r = v[k];
        if (r < 0) r = 0;
        if (r > 1) r = 1;
        fprintf(f, "%s%.2f,%.2f", k ? " " : "", cx + R * r * cos(th), cy - R * r * sin(th));
    }
}

/* A row label of Fig 6A in the 150 px left margin: a label such as "uff_name
   (|u_ff|^2 = 6.39)" is too wide for one line (it ran into the first radar), so it is
   broken before its " (" into a name line and a norm line below it. */
static void row_label_at(FILE *f, double x, double y, const char *s)
{
    const char *br = strstr(s, " (");
    char name[128];
    size_t n;
    if (!br || br == s) {
        text_at(f, x, y, "start", 12, "rowlabel", s);
        return;
    }
    n = (size_t)(br - s);
    if (n >= sizeof name) n = sizeof name - 1;
    memcpy(name, s, n);
    name[n] = '\0';
    text_at(f, x, y - 7, "start", 12, "rowlabel", name);
    text_at(f, x, y + 8, "start", 11, "rowlabel", br + 1);
}

int stance_svg_fig6(FILE *f, int nrow, const char *const *row_label, int ncol,
                    const char *const *col_label, const double *sim, const double *exp,
                    const double *simil)
{
    const double cw = 190, ch = 210, left = 150, top = 70, R = 62;
    const int W = (int)(left + cw * ncol + 20), H = (int)(top + ch * nrow + 50);
    char buf[64];
    int r, c, k;
    doc_open(f, W, H, "Fig 6A: normalised integrated muscle activation against perturbation direction");
    text_at(f, 0.5 * W, 24, "middle", 14, NULL,
            "Integrated activation 70-270 ms after onset (Eq 13), normalised to the maximum of the 12 directions");
    fprintf(f, "<g font-size=\"11\"><rect x=\"%.2f\" y=\"34\" width=\"12\" height=\"10\" fill=\"#e03030\" "
               "fill-opacity=\"0.45\"/><text x=\"%.2f\" y=\"43\">simulation</text>"
               "<rect x=\"%.2f\" y=\"34\" width=\"12\" height=\"10\" fill=\"#000000\" fill-opacity=\"0.35\"/>"
               "<text x=\"%.2f\" y=\"43\">experiment (file)</text></g>\n",
            left, left + 16, left + 110, left + 126);
    for (c = 0; c < ncol; c++)
        text_at(f, left + cw * (c + 0.5), top - 4, "middle", 14, NULL, col_label[c]);
    for (r = 0; r < nrow; r++) {
        row_label_at(f, 10, top + ch * (r + 0.5) + 4, row_label[r]);
        for (c = 0; c < ncol; c++) {
            const double cx = left + cw * (c + 0.5), cy = top + ch * r + 20 + R + 12;
            const double *v = sim + ((size_t)r * (size_t)ncol + (size_t)c) * NDIR;
            const double *e = exp ? exp + (size_t)c * NDIR : NULL;
            fprintf(f, "<g class=\"chart\">\n");
            /* grid: rings at 0.25 .. 1, spokes at the 12 directions */
            for (k = 1; k <= 4; k++)
                fprintf(f, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"%.2f\" fill=\"none\" stroke=\"#bbbbbb\" "
                           "stroke-width=\"0.6\"/>\n", cx, cy, R * k / 4.0);
            for (k = 0; k < NDIR; k++) {
                double th = k * (STANCE_PI / 6.0);
                fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#cccccc\" "
                           "stroke-width=\"0.5\"/>\n", cx, cy, cx + R * cos(th), cy - R * sin(th));
            }
            for (k = 0; k < NDIR; k += 3) {
                double th = k * (STANCE_PI / 6.0);
                snprintf(buf, sizeof buf, "%d\xc2\xb0", 30 * k);
                text_at(f, cx + (R + 11) * cos(th), cy - (R + 11) * sin(th) + 3, "middle", 9, NULL, buf);
            }
            if (e && all_finite(e, NDIR)) {
                fprintf(f, "<polygon class=\"exp\" fill=\"#000000\" fill-opacity=\"0.30\" stroke=\"#000000\" "
                           "stroke-width=\"1\" points=\"");
                radar_points(f, cx, cy, R, e);
                fprintf(f, "\"/>\n");
            }
            if (all_finite(v, NDIR)) {
                fprintf(f, "<polygon class=\"sim\" fill=\"#e03030\" fill-opacity=\"0.40\" stroke=\"#c00000\" "
                           "stroke-width=\"1.2\" points=\"");
                radar_points(f, cx, cy, R, v);
                fprintf(f, "\"/>\n");
            } else {
                text_at(f, cx, cy + 4, "middle", 11, NULL, "no data");
            }
            if (simil && isfinite(simil[r * ncol + c])) {
                snprintf(buf, sizeof buf, "%.3f", simil[r * ncol + c]);
                text_at(f, cx, cy + R + 30, "middle", 12, "similarity", buf);
            }
            fprintf(f, "</g>\n");
        }
    }
    text_at(f, 10, H - 16, "start", 11, NULL,
            "0\xc2\xb0 rightward, 90\xc2\xb0 forward (up), 180\xc2\xb0 leftward, 270\xc2\xb0 backward "
            "translation of the support surface (Henry et al. 1998). Numbers: cosine similarity (Eq 14).");
    return doc_close(f);
}

/* ------------------------------------------------------------ the stance map */

/* fill colour and class of a cell state (STANCE_SVG_CELL_*) */
static const char *cell_fill(int state)
{
    switch (state) {
    case STANCE_SVG_CELL_ROBUST: return "#1a7f37";
    case STANCE_SVG_CELL_STOOD:  return "#8fd19e";
    case STANCE_SVG_CELL_FELL:   return "#e8837c";
    default:                     return "#e6e6e6";
    }
}

static const char *cell_class(int state)
{
    switch (state) {
    case STANCE_SVG_CELL_ROBUST: return "cell robust";
    case STANCE_SVG_CELL_STOOD:  return "cell stood";
    case STANCE_SVG_CELL_FELL:   return "cell fell";
    default:                     return "cell none";
    }
}

/* the legend of the stance map: one swatch per state, from x along y */
static void stance_map_legend(FILE *f, double x, double y, int with_robust)
{
    static const int st[4] = { STANCE_SVG_CELL_ROBUST, STANCE_SVG_CELL_STOOD,
                               STANCE_SVG_CELL_FELL, STANCE_SVG_CELL_NONE };
    static const char *const what[4] = { "stood, also at +1\xc2\xb0 and tolerances / 2",
                                         "stood (number: J)", "fell (number: T_fall, s)",
                                         "no controller" };
    int i;
    for (i = with_robust ? 0 : 1; i < 4; i++) {
        fprintf(f, "<rect x=\"%.2f\" y=\"%.2f\" width=\"14\" height=\"11\" fill=\"%s\" "
                   "stroke=\"#666666\" stroke-width=\"0.5\"/>\n", x, y - 10, cell_fill(st[i]));
        text_at(f, x + 18, y, "start", 11, NULL, what[i]);
        x += 18 + 6.2 * (double)strlen(what[i]) + 16;
    }
}

int stance_svg_stance_map(FILE *f, int nrow, const char *const *row_label, const int *state,
                          const double *t_fall, const double *j, const int *marks,
                          int with_robust, const char *title)
{
    const double cw = 58, chh = 36, left = 150, top = 92;
    /* the legend lines below the grid, 16 px apart; the marks' two only with marks */
    static const char *const legend[4] = {
        "Direction of the support surface translation (3 cm in 200 ms, Eq 6): 0\xc2\xb0 rightward, "
        "90\xc2\xb0 forward, 180\xc2\xb0 leftward, 270\xc2\xb0 backward.",
        "Stood: the mass center stayed above 0.9 m for the whole run (Eq 11).",
        "Marks on a standing cell: u fell without the translation; a fell under a third of it "
        "(1 cm); h fell when run on to 4x its duration;",
        "g fell with all its gains 0.1 % up or down (x1.001 or x0.999)." };
    const int nlegend = marks ? 4 : 2;
    const int W = (int)(left + cw * NDIR + 20), H = (int)(top + chh * nrow + 24 + 16 * nlegend);
    static const char *const word[4] = { "right", "forward", "left", "backward" };
    char buf[64];
    int r, k;
    doc_open(f, W, H, title ? title : "Which perturbation directions the model stood");
    text_at(f, 0.5 * W, 24, "middle", 14, NULL, title ? title : "Which perturbation directions the model stood");
    stance_map_legend(f, left, 48, with_robust);
    for (k = 0; k < NDIR; k++) {
        snprintf(buf, sizeof buf, "%d\xc2\xb0", 30 * k);
        text_at(f, left + cw * (k + 0.5), top - 8, "middle", 12, NULL, buf);
        if (k % 3 == 0) text_at(f, left + cw * (k + 0.5), top - 22, "middle", 10, NULL, word[k / 3]);
    }
    for (r = 0; r < nrow; r++) {
        row_label_at(f, 10, top + chh * (r + 0.5) + 4, row_label[r]);
        for (k = 0; k < NDIR; k++) {
            const int i = r * NDIR + k, sv = state[i];
            const double x = left + cw * k, y = top + chh * r;
            fprintf(f, "<g class=\"%s\"><rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" "
                       "fill=\"%s\" stroke=\"#ffffff\" stroke-width=\"2\"/>",
                    cell_class(sv), x, y, cw, chh, cell_fill(sv));
            buf[0] = '\0';
            if (sv == STANCE_SVG_CELL_FELL && t_fall && isfinite(t_fall[i]))
                snprintf(buf, sizeof buf, "%.2f", t_fall[i]);
            else if ((sv == STANCE_SVG_CELL_STOOD || sv == STANCE_SVG_CELL_ROBUST) && j && isfinite(j[i]))
                snprintf(buf, sizeof buf, "%.2g", j[i]);
            else if (sv == STANCE_SVG_CELL_NONE)
                snprintf(buf, sizeof buf, "-");
            if (buf[0])
                fprintf(f, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"middle\" font-size=\"11\" "
                           "fill=\"%s\">%s</text>", x + 0.5 * cw, y + 0.5 * chh + 4,
                        sv == STANCE_SVG_CELL_ROBUST ? "#ffffff" : "#000000", buf);
            if (marks && sv != STANCE_SVG_CELL_FELL && sv != STANCE_SVG_CELL_NONE) {
                const char *ink = sv == STANCE_SVG_CELL_ROBUST ? "#ffffff" : "#000000";
                if (marks[i] & STANCE_SVG_MARK_STILL)
                    fprintf(f, "<text class=\"still\" x=\"%.2f\" y=\"%.2f\" text-anchor=\"end\" "
                               "font-size=\"9\" fill=\"%s\">u</text>", x + cw - 4, y + 11, ink);
                if (marks[i] & STANCE_SVG_MARK_SMALL)
                    fprintf(f, "<text class=\"small\" x=\"%.2f\" y=\"%.2f\" text-anchor=\"start\" "
                               "font-size=\"9\" fill=\"%s\">a</text>", x + 4, y + 11, ink);
                if (marks[i] & STANCE_SVG_MARK_LONG)
                    fprintf(f, "<text class=\"long\" x=\"%.2f\" y=\"%.2f\" text-anchor=\"end\" "
                               "font-size=\"9\" fill=\"%s\">h</text>", x + cw - 4, y + chh - 4, ink);
                if (marks[i] & STANCE_SVG_MARK_GAIN)
                    fprintf(f, "<text class=\"gain\" x=\"%.2f\" y=\"%.2f\" text-anchor=\"start\" "
                               "font-size=\"9\" fill=\"%s\">g</text>", x + 4, y + chh - 4, ink);
            }
            fprintf(f, "</g>\n");
        }
    }
    for (r = 0; r < nlegend; r++)
        text_at(f, 10, H - 14 - 16 * (nlegend - 1 - r), "start", 11, NULL, legend[r]);
    return doc_close(f);
}

/* ------------------------------------------------------------ time plot */

int stance_svg_timeplot(FILE *f, const char *title, const char *ylabel, int n,
                        const double *t, int nser, const char *const *name, const double *y)
{
    const int legend_h = 16 * nser;
    const int W = 900, H = 60 + (legend_h > 360 ? legend_h : 360) + 60;
    const double x0 = 80, x1 = 660, y0 = 50, y1 = H - 60.0;
    double ymin = HUGE_VAL, ymax = -HUGE_VAL, tmin = t[0], tmax = t[n - 1], step, v;
    char buf[96];
    int s, k, first;
    for (k = 0; k < n * nser; k++)
        if (isfinite(y[k])) {
            if (y[k] < ymin) ymin = y[k];
            if (y[k] > ymax) ymax = y[k];
        }
    if (!(ymax >= ymin)) { ymin = 0.0; ymax = 1.0; }
    if (ymax - ymin < 1e-12 * (1.0 + fabs(ymax))) { ymin -= 1.0; ymax += 1.0; }
    step = nice_step(ymax - ymin, 6);
    ymin = step * floor(ymin / step + 1e-9);
    ymax = step * ceil(ymax / step - 1e-9);
    if (!(tmax > tmin)) tmax = tmin + 1.0;
#define PX(tt) (x0 + ((tt) - tmin) / (tmax - tmin) * (x1 - x0))
#define PY(val) (y1 - ((val) - ymin) / (ymax - ymin) * (y1 - y0))
    doc_open(f, W, H, title);
    text_at(f, 0.5 * (x0 + x1), 24, "middle", 15, NULL, title);
    fprintf(f, "<rect class=\"plot\" x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" "
               "fill=\"none\" stroke=\"#000000\"/>\n", x0, y0, x1 - x0, y1 - y0);
    for (v = ymin; v <= ymax + 1e-9 * step; v += step) {
        fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#dddddd\"/>\n",
                x0, PY(v), x1, PY(v));
        snprintf(buf, sizeof buf, "%g", fabs(v) < 1e-9 * step ? 0.0 : v);
        text_at(f, x0 - 6, PY(v) + 4, "end", 11, NULL, buf);
    }
    step = nice_step(tmax - tmin, 8);
    for (v = step * ceil(tmin / step - 1e-9); v <= tmax + 1e-9 * step; v += step) {
        fprintf(f, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#000000\"/>\n",
                PX(v), y1, PX(v), y1 + 5);
        snprintf(buf, sizeof buf, "%g", fabs(v) < 1e-9 * step ? 0.0 : v);
        text_at(f, PX(v), y1 + 19, "middle", 11, NULL, buf);
    }
    text_at(f, 0.5 * (x0 + x1), y1 + 40, "middle", 13, NULL, "time (s)");
    fprintf(f, "<text x=\"20\" y=\"%.2f\" text-anchor=\"middle\" font-size=\"13\" "
               "transform=\"rotate(-90 20 %.2f)\">", 0.5 * (y0 + y1), 0.5 * (y0 + y1));
    stance_svg_escape(f, ylabel);
    fprintf(f, "</text>\n");
    for (s = 0; s < nser; s++) {
        const char *col = palette[s % 11];
        const char *dash = s >= 11 ? " stroke-dasharray=\"6,3\"" : "";
        fprintf(f, "<polyline class=\"series\" fill=\"none\" stroke=\"%s\" stroke-width=\"1.3\"%s points=\"",
                col, dash);
        first = 1;
        for (k = 0; k < n; k++) {
            double val = y[(size_t)s * (size_t)n + (size_t)k];
            if (!isfinite(val)) continue;
            fprintf(f, "%s%.2f,%.2f", first ? "" : " ", PX(t[k]), PY(val));
            first = 0;
        }
        fprintf(f, "\"/>\n<g class=\"legend\"><line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" "
                   "stroke=\"%s\" stroke-width=\"1.5\"%s/><text x=\"%.2f\" y=\"%.2f\" font-size=\"12\">",
                x1 + 20, y0 + 8 + 16.0 * s, x1 + 50, y0 + 8 + 16.0 * s, col, dash, x1 + 56,
                y0 + 12 + 16.0 * s);
        stance_svg_escape(f, name[s]);
        fprintf(f, "</text></g>\n");
    }
#undef PX
#undef PY
    return doc_close(f);
}
