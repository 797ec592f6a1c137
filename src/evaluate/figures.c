/* stance — the figures of `stance evaluate` (include/stance/evaluate/figures.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stance/evaluate/figures.h"
#include "stance/evaluate/svg.h"

#define NDIR STANCE_EVAL_NDIR
#define NMUS STANCE_EVAL_NMUSCLE
#define NGAIN STANCE_RES_NGAIN
#define NFIG5 STANCE_RES_NFIG5
#define MAX_UFF STANCE_RES_MAX_UFF
#define PATH_LEN STANCE_OUTDIR_PATH_LEN

static void gain_name(int j, char *buf, size_t len)
{
    /* legend order: p_, d_ of group 0, then group 1 ... (pairs share a colour) */
    snprintf(buf, len, "%s_%s", (j % 2) ? "d" : "p", stance_group_name[j / 2]);
}

/* the Fig 5 value of legend line j at direction k */
static double f5_val(const double (*a)[NFIG5], int j, int k)
{
    const int g = j / 2, pd = j % 2;
    return a[pd ? STANCE_NGROUP + g : g][k];
}

/* stance.svg: which directions stood, per u_ff (the stance table as a picture) */
static void write_stance_map(stance_outdir *od, const stance_eval_results *R)
{
    char tmp[PATH_LEN + 64], path[PATH_LEN];
    const char *rows[MAX_UFF];
    char (*rl)[300] = stance_eval_results_labels(R, rows);
    int state[MAX_UFF * NDIR], marks[MAX_UFF * NDIR];
    double tf[MAX_UFF * NDIR], jv[MAX_UFF * NDIR];
    FILE *f;
    int u, k;
    if (!rl) {
        fprintf(stderr, "stance evaluate: out of memory\n");
        od->bad = 1;
        return;
    }
    for (u = 0; u < R->S.nuff; u++)
        for (k = 0; k < NDIR; k++) {
            const int i = u * NDIR + k;
            state[i] = !R->ran[u][k] ? STANCE_SVG_CELL_NONE
                       : !R->stood[u][k] ? STANCE_SVG_CELL_FELL
                       : stance_eval_results_robust(R, u, k) ? STANCE_SVG_CELL_ROBUST : STANCE_SVG_CELL_STOOD;
            marks[i] = (stance_eval_results_fell_in(R, u, k, STANCE_ROB_STILL) ? STANCE_SVG_MARK_STILL : 0)
                       | (stance_eval_results_fell_in(R, u, k, STANCE_ROB_SMALL) ? STANCE_SVG_MARK_SMALL : 0)
                       | (stance_eval_results_fell_in(R, u, k, STANCE_ROB_LONG) ? STANCE_SVG_MARK_LONG : 0)
                       | (stance_eval_results_fell_gains(R, u, k) ? STANCE_SVG_MARK_GAIN : 0);
            tf[i] = R->t_fall[u][k];
            jv[i] = R->jval[u][k];
        }
    f = stance_outdir_open(od, "stance.svg", tmp, sizeof tmp, path, sizeof path);
    if (f) {
        stance_svg_stance_map(f, R->S.nuff, rows, state, tf, jv, R->robustness ? marks : NULL,
                              R->robustness, NULL);
        stance_outdir_commit(od, f, tmp, path);
        if (!od->bad) stance_outdir_check_svg(od, path);
    }
    free(rl);
}

/* fig6a.svg: the radar charts of the six left muscles per u_ff */
static void write_fig6a(stance_outdir *od, const stance_eval_results *R)
{
    char tmp[PATH_LEN + 64], path[PATH_LEN];
    FILE *f;
    int k, u, mi;
    double *sim = malloc(sizeof(double) * (size_t)(R->S.nuff > 0 ? R->S.nuff : 1) * NMUS * NDIR);
    double ex[NMUS * NDIR], simil[MAX_UFF * NMUS];
    const char *rows[MAX_UFF];
    char (*rl)[300] = stance_eval_results_labels(R, rows);
    if (!sim || !rl) {
        fprintf(stderr, "stance evaluate: out of memory\n");
        od->bad = 1;
        free(sim);
        free(rl);
        return;
    }
    for (u = 0; u < R->S.nuff; u++) {
        for (mi = 0; mi < NMUS; mi++) {
            for (k = 0; k < NDIR; k++) sim[(u * NMUS + mi) * NDIR + k] = R->radar[u][mi][k];
            simil[u * NMUS + mi] = R->simil[u][mi];
        }
    }
    for (mi = 0; mi < NMUS; mi++)
        for (k = 0; k < NDIR; k++) ex[mi * NDIR + k] = R->exp_radar[mi][k];
    f = stance_outdir_open(od, "fig6a.svg", tmp, sizeof tmp, path, sizeof path);
    if (f) {
        stance_svg_fig6(f, R->S.nuff, rows, NMUS, stance_eval_muscle_abbr, sim, ex, simil);
        stance_outdir_commit(od, f, tmp, path);
        if (!od->bad) stance_outdir_check_svg(od, path);
    }
    free(sim);
    free(rl);
}

void stance_eval_write_figures(stance_outdir *od, const stance_eval_results *R)
{
    char tmp[PATH_LEN + 64], path[PATH_LEN], names[NGAIN][64];
    const char *np[NGAIN];
    double dirs[NFIG5], mean[NGAIN * NFIG5], sd[NGAIN * NFIG5];
    FILE *f;
    int j, k;
    /* Fig 3B */
    f = stance_outdir_open(od, "fig3b.svg", tmp, sizeof tmp, path, sizeof path);
    if (f) {
        stance_svg_fig3b(f, 401);
        stance_outdir_commit(od, f, tmp, path);
        if (!od->bad) stance_outdir_check_svg(od, path);
    }
    /* Fig 5 */
    for (k = 0; k < NFIG5; k++) dirs[k] = 30.0 * stance_res_fig5_dir[k];
    for (j = 0; j < NGAIN; j++) {
        gain_name(j, names[j], sizeof names[j]);
        np[j] = names[j];
        for (k = 0; k < NFIG5; k++) {
            mean[j * NFIG5 + k] = f5_val((const double (*)[NFIG5])R->f5_mean, j, k);
            sd[j * NFIG5 + k] = f5_val((const double (*)[NFIG5])R->f5_sd, j, k);
        }
    }
    f = stance_outdir_open(od, "fig5.svg", tmp, sizeof tmp, path, sizeof path);
    if (f) {
        char title[200];
        snprintf(title, sizeof title, "Fig 5: PD gains / mean of the 22, mean +- s.d. over %d u_ff", R->S.nuff);
        stance_svg_fig5(f, NFIG5, dirs, NGAIN, np, mean, sd, title);
        stance_outdir_commit(od, f, tmp, path);
        if (!od->bad) stance_outdir_check_svg(od, path);
    }
    f = stance_outdir_open(od, "fig5.csv", tmp, sizeof tmp, path, sizeof path);
    if (f) {
        fprintf(f, "gain,direction,uff_count,mean,sd\n");
        for (j = 0; j < NGAIN; j++)
            for (k = 0; k < NFIG5; k++) {
                fprintf(f, "%s,%d,%d,", names[j], 30 * stance_res_fig5_dir[k], R->f5_n[k]);
                stance_outdir_csv_num(f, mean[j * NFIG5 + k]);
                fputc(',', f);
                stance_outdir_csv_num(f, sd[j * NFIG5 + k]);
                fputc('\n', f);
            }
        stance_outdir_commit(od, f, tmp, path);
    }
    write_stance_map(od, R);
    write_fig6a(od, R);
}

