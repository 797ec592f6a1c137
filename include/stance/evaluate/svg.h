/* stance — the paper's figures as standalone SVG 1.1 documents (our own writer).
 *
 * Every function writes one complete document to f: an XML declaration, one <svg>
 * root (xmlns="http://www.w3.org/2000/svg", width/height/viewBox in px), no DOCTYPE,
 * text escaped (& < > " '). Numbers are printed with '.' (the C locale of a fresh
 * process). The elements a test or a reader can count carry a class:
 *   Fig 3B  rect.window (the 70–270 ms window), polyline.profile (the Eq 6 profile)
 *   Fig 5   polyline.mean (one per line, its finite points only), line.sd (one error
 *           bar per finite mean with a finite s.d. > 0), g.legend (one entry per line)
 *   Fig 6A  g.chart (one per row × column), polygon.sim (one per chart with data:
 *           12 points), polygon.exp (one per chart of a column with an experimental
 *           vector: 12 points), text.similarity (one per chart with a similarity)
 *   stance map  g.cell (one per row × direction) with a second class robust, stood,
 *           fell or none; text.still (one per standing cell that fell unperturbed)
 *   time plot   polyline.series (one per series, its finite points only, in time
 *           order), g.legend (one entry per series), rect.plot (the plot area)
 * Returns 0, or -1 if a write failed (ferror). */
#ifndef STANCE_SVG_H
#define STANCE_SVG_H

#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Fig 3B: the floor displacement of Eq 6 (cm) against time after onset (ms, −50 to
 * 350), the Eq 13 response window 70–270 ms shaded; `samples` points (>= 2) on the
 * profile. */
int stance_svg_fig3b(FILE *f, int samples);

/* Fig 5: nline lines over ndir categories (x positions in the given order, labelled
 * by dir_deg, e.g. 270 300 330 0 30 60 90): mean[l * ndir + k] ± sd[l * ndir + k]
 * (NaN = no value; sd may be NULL). name[l] labels line l in the legend. Lines are
 * coloured by l / 2 (pairs P, D of one group share a colour) and the odd ones dashed.
 * title may be NULL. */
int stance_svg_fig5(FILE *f, int ndir, const double *dir_deg, int nline,
                    const char *const *name, const double *mean, const double *sd,
                    const char *title);

/* Fig 6A: a grid of radar charts, nrow rows (row_label[r], e.g. "||u_ff||² = 2.01") ×
 * ncol columns (col_label[c], e.g. "ESP"). sim[(r * ncol + c) * 12 + k] is the
 * [0, 1]-normalised response to direction 30 k degrees (a chart whose 12 values are
 * not all finite is drawn empty, "no data"); exp[c * 12 + k] (exp may be NULL; a
 * column whose values are not all finite has none) the experimental vector drawn in
 * the same chart; simil[r * ncol + c] (may be NULL; NaN = none) printed under the
 * chart. Direction θ is drawn at angle θ counter-clockwise from the right: 0° right,
 * 90° (forward) up, as in the paper. */
int stance_svg_fig6(FILE *f, int nrow, const char *const *row_label, int ncol,
                    const char *const *col_label, const double *sim, const double *exp,
                    const double *simil);

/* The stance map: which directions stood, per u_ff. A grid of nrow rows (row_label[r])
 * × the 12 directions 0, 30, ..., 330; state[r * 12 + k] one of the cell states below;
 * a fallen cell prints t_fall[i] (s), a standing one j[i] (either array may be NULL;
 * NaN prints nothing); marks[i] (may be NULL) flags of a standing cell: MARK_STILL
 * prints "u" (it fell without the translation), MARK_SMALL "a" (it fell under a third
 * of it), MARK_LONG "h" (it fell when run on past its duration), MARK_GAIN "g" (it fell
 * with its gains 0.1 % up or down). with_robust: the legend lists the robust state
 * (evaluate --robustness). title may be NULL. */
enum { STANCE_SVG_CELL_NONE, STANCE_SVG_CELL_FELL, STANCE_SVG_CELL_STOOD, STANCE_SVG_CELL_ROBUST };
enum { STANCE_SVG_MARK_STILL = 1, STANCE_SVG_MARK_SMALL = 2, STANCE_SVG_MARK_LONG = 4,
       STANCE_SVG_MARK_GAIN = 8 };
int stance_svg_stance_map(FILE *f, int nrow, const char *const *row_label, const int *state,
                          const double *t_fall, const double *j, const int *marks,
                          int with_robust, const char *title);

/* A time plot: nser series over the n samples t[k] (s, non-decreasing), series s
 * having the values y[s * n + k] (NaN: no point), named name[s] in the legend. The y
 * axis spans the finite values (a flat series gets ±1 around its value); title and
 * ylabel label the plot. Series are coloured in turn by the palette of Fig 5, dashed
 * from the twelfth on. n >= 1, nser >= 1. */
int stance_svg_timeplot(FILE *f, const char *title, const char *ylabel, int n,
                        const double *t, int nser, const char *const *name, const double *y);

/* write s with the five XML special characters escaped */
int stance_svg_escape(FILE *f, const char *s);

#ifdef __cplusplus
}
#endif

#endif
