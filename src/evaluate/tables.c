/* stance — the tables of `stance evaluate` (include/stance/evaluate/tables.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "stance/base/consts.h"
#include "stance/evaluate/tables.h"

#define NDIR STANCE_EVAL_NDIR
#define NMUS STANCE_EVAL_NMUSCLE
#define PATH_LEN STANCE_OUTDIR_PATH_LEN

/* the published statements on directions of maximal response (Kaminishi et al. 2019,
 * "Results of evaluation" and "Directional features...", quoting Henry et al. 1998) */
static const char *const published[NMUS] = {
    "human: maximal at 30 deg, silent for backward and leftward translations; "
    "paper's simulation: maximal at 90 deg, not activated by backward translations",
    "human: maximal at 0 deg (rightward); RFM and TFL respond most to lateral translations; "
    "paper's simulation: maximal at 270-300 deg (backward)",
    "human: RFM and TFL respond most to lateral translations",
    "(no statement in the paper)",
    "(no statement in the paper)",
    "(no statement in the paper)"
};

/* the paper's numbers, typed from Kaminishi et al. 2019, PLoS ONE 14(3): e0212613 */
static const double paper_t1_sim[NMUS] = { 0.698, 0.261, 0.871, 0.559, 0.929, 0.627 };
static const double paper_t1_rmean[NMUS] = { 1.40e-3, 1.70e-3, -2.91e-4, 1.31e-5, 1.64e-4, -3.94e-4 };
static const double paper_t1_rsd[NMUS] = { 0.288, 0.289, 0.290, 0.289, 0.290, 0.289 };
static const double paper_t1_cdf[NMUS] = { 0.992, 0.815, 0.999, 0.973, 0.999, 0.985 };
#define PAPER_T2_N 6
static const double paper_t2[PAPER_T2_N][6] = {   /* ||u_ff||², K, B, I, C, relative */
    { 2.01, 1.17, 0.0508, 2.17e-3, -9.64, 0.208 },
    { 2.98, 1.42, 0.0921, -1.34e-3, 2.10, 0.252 },
    { 4.02, 2.40, 0.146, 1.75e-4, -1.06, 0.425 },
    { 4.97, 3.73, 0.121, -2.49e-4, -5.25, 0.662 },
    { 5.95, 3.55, 0.142, -4.85e-4, -4.74, 0.631 },
    { 6.39, 4.55, 0.134, -7.86e-4, -9.45, 0.808 },
};

/* a number for the text tables: "-" when not finite */
static const char *num(char *buf, size_t len, const char *fmt, double v)
{
    if (!isfinite(v)) snprintf(buf, len, "-");
    else snprintf(buf, len, fmt, v);
    return buf;
}

static void write_runs(stance_outdir *od, const stance_eval_results *R)
{
    char tmp[PATH_LEN + 64], path[PATH_LEN];
    FILE *f = stance_outdir_open(od, "runs.csv", tmp, sizeof tmp, path, sizeof path);
    int u, k;
    if (!f) return;
    fprintf(f, "uff,uff_norm2,direction,source,ran,stood,blowup,t_fall,t_end,j%s\n",
            R->robustness ? ",stood_dir_plus1,t_fall_dir_plus1,stood_tol_half,t_fall_tol_half,"
                            "stood_unperturbed,t_fall_unperturbed,stood_third,t_fall_third,"
                            "stood_long,t_fall_long,stood_gain_up,t_fall_gain_up,"
                            "stood_gain_down,t_fall_gain_down,robust" : "");
    for (u = 0; u < R->S.nuff; u++)
        for (k = 0; k < NDIR; k++) {
            fprintf(f, "%s,%.10g,%d,%s,%d,%d,%d,", R->S.name[u], R->S.norm2[u], 30 * k,
                    stance_study_source_name[R->src[u][k]], R->ran[u][k], R->ran[u][k] ? R->stood[u][k] : 0,
                    R->ran[u][k] ? R->blowup[u][k] : 0);
            stance_outdir_csv_num(f, R->t_fall[u][k]);
            fputc(',', f);
            stance_outdir_csv_num(f, R->t_end[u][k]);
            fputc(',', f);
            stance_outdir_csv_num(f, R->jval[u][k]);
            if (R->robustness) {
                int v;
                for (v = 0; v < STANCE_NROB; v++) {
                    fprintf(f, ",%d,", R->rob_ran[u][k] ? R->rob_stood[u][k][v] : 0);
                    stance_outdir_csv_num(f, R->rob_t_fall[u][k][v]);
                }
                fprintf(f, ",%d", stance_eval_results_robust(R, u, k));
            }
            fputc('\n', f);
        }
    stance_outdir_commit(od, f, tmp, path);
}

static void write_responses(stance_outdir *od, const stance_eval_results *R)
{
    char tmp[PATH_LEN + 64], path[PATH_LEN];
    FILE *f = stance_outdir_open(od, "responses.csv", tmp, sizeof tmp, path, sizeof path);
    int u, k, mi;
    if (!f) return;
    fprintf(f, "uff,direction,muscle,model_muscle,baseline,integrated_activation_s,radar\n");
    for (u = 0; u < R->S.nuff; u++)
        for (k = 0; k < NDIR; k++)
            for (mi = 0; mi < NMUS; mi++) {
                fprintf(f, "%s,%d,%s,%s,", R->S.name[u], 30 * k, stance_eval_muscle_abbr[mi],
                        stance_eval_muscle_name[mi]);
                stance_outdir_csv_num(f, R->base[u][k][mi]);
                fputc(',', f);
                stance_outdir_csv_num(f, R->ia[u][k][mi]);
                fputc(',', f);
                stance_outdir_csv_num(f, R->radar[u][mi][k]);
                fputc('\n', f);
            }
    stance_outdir_commit(od, f, tmp, path);
}

/* Table 1 as text into f */
static void print_table1(FILE *f, const stance_eval_results *R, int beside_paper)
{
    char b[64];
    int mi;
    fprintf(f, "Table 1. Cosine similarity (Eq 14) of the simulated and experimental 12-direction\n"
               "responses, mean over u_ff; random: Eq 15, %ld vectors uniform in [-1,1]^12 (seed %u);\n"
               "cumulative distribution: Phi((simulation - mean) / s.d.)\n",
            STANCE_EVAL_RANDOM_TRIALS, STANCE_EVAL_RANDOM_SEED);
    if (R->ex.source[0]) fprintf(f, "experimental vectors: %s\n", R->ex.source);
    fprintf(f, "%-26s", "");
    for (mi = 0; mi < NMUS; mi++) fprintf(f, " %10s", stance_eval_muscle_abbr[mi]);
    fprintf(f, "\n%-26s", "Simulation");
    for (mi = 0; mi < NMUS; mi++) fprintf(f, " %10s", num(b, sizeof b, "%.3f", R->t1_sim[mi]));
    fprintf(f, "\n%-26s", "  (u_ff averaged)");
    for (mi = 0; mi < NMUS; mi++) fprintf(f, " %10d", R->t1_n[mi]);
    fprintf(f, "\n%-26s", "Random mean");
    for (mi = 0; mi < NMUS; mi++) fprintf(f, " %10s", num(b, sizeof b, "%.3g", R->t1_rmean[mi]));
    fprintf(f, "\n%-26s", "Random s.d.");
    for (mi = 0; mi < NMUS; mi++) fprintf(f, " %10s", num(b, sizeof b, "%.3f", R->t1_rsd[mi]));
    fprintf(f, "\n%-26s", "Cumulative distribution");
    for (mi = 0; mi < NMUS; mi++) fprintf(f, " %10s", num(b, sizeof b, "%.3f", R->t1_cdf[mi]));
    fputc('\n', f);
    if (beside_paper) {
        fprintf(f, "%-26s", "paper: Simulation");
        for (mi = 0; mi < NMUS; mi++) fprintf(f, " %10.3f", paper_t1_sim[mi]);
        fprintf(f, "\n%-26s", "paper: Random mean");
        for (mi = 0; mi < NMUS; mi++) fprintf(f, " %10.3g", paper_t1_rmean[mi]);
        fprintf(f, "\n%-26s", "paper: Random s.d.");
        for (mi = 0; mi < NMUS; mi++) fprintf(f, " %10.3f", paper_t1_rsd[mi]);
        fprintf(f, "\n%-26s", "paper: Cumulative distr.");
        for (mi = 0; mi < NMUS; mi++) fprintf(f, " %10.3f", paper_t1_cdf[mi]);
        fprintf(f, "\n(paper: Kaminishi et al. 2019, PLoS ONE 14(3): e0212613, Table 1)\n");
    }
}

static void write_table1(stance_outdir *od, const stance_eval_results *R)
{
    char tmp[PATH_LEN + 64], path[PATH_LEN];
    FILE *f = stance_outdir_open(od, "table1.txt", tmp, sizeof tmp, path, sizeof path);
    int mi;
    if (f) {
        print_table1(f, R, 0);
        stance_outdir_commit(od, f, tmp, path);
    }
    f = stance_outdir_open(od, "table1.csv", tmp, sizeof tmp, path, sizeof path);
    if (!f) return;
    fprintf(f, "row");
    for (mi = 0; mi < NMUS; mi++) fprintf(f, ",%s", stance_eval_muscle_abbr[mi]);
    fprintf(f, "\nsimulation");
    for (mi = 0; mi < NMUS; mi++) { fputc(',', f); stance_outdir_csv_num(f, R->t1_sim[mi]); }
    fprintf(f, "\nuff_count");
    for (mi = 0; mi < NMUS; mi++) fprintf(f, ",%d", R->t1_n[mi]);
    fprintf(f, "\nrandom_mean");
    for (mi = 0; mi < NMUS; mi++) { fputc(',', f); stance_outdir_csv_num(f, R->t1_rmean[mi]); }
    fprintf(f, "\nrandom_sd");
    for (mi = 0; mi < NMUS; mi++) { fputc(',', f); stance_outdir_csv_num(f, R->t1_rsd[mi]); }
    fprintf(f, "\ncumulative_distribution");
    for (mi = 0; mi < NMUS; mi++) { fputc(',', f); stance_outdir_csv_num(f, R->t1_cdf[mi]); }
    fputc('\n', f);
    stance_outdir_commit(od, f, tmp, path);
}

static void print_fig6b(FILE *f, const stance_eval_results *R)
{
    char b1[64], b2[64], b3[64], lab[300];
    const int w = stance_eval_results_label_width(R);
    int mi, u;
    fprintf(f, "Fig 6B. Per muscle and u_ff: cosine similarity (Eq 14%s), direction of maximal\n"
               "integrated activation (Eq 13), resultant direction of the radar vector and the\n"
               "axis half-plane it points into (0 rightward, 90 forward, 180 leftward, 270 backward)\n",
            R->have_exp ? "" : "; not computed: no --experiment file");
    for (mi = 0; mi < NMUS; mi++) {
        fprintf(f, "\n%s (%s)\n  published: %s\n", stance_eval_muscle_abbr[mi], stance_eval_muscle_name[mi],
                published[mi]);
        fprintf(f, "  %-*s %10s %8s %10s  %s\n", w, "u_ff", "similarity", "max_dir", "resultant", "half-plane");
        for (u = 0; u < R->S.nuff; u++) {
            stance_eval_results_label(R, u, lab, sizeof lab);
            fprintf(f, "  %-*s %10s %8s %10s  %s\n", w, lab, num(b1, sizeof b1, "%.3f", R->simil[u][mi]),
                    R->maxdir[u][mi] >= 0 ? (snprintf(b2, sizeof b2, "%d", R->maxdir[u][mi]), b2) : "-",
                    num(b3, sizeof b3, "%.1f", R->resdir[u][mi]),
                    R->half[u][mi] >= 0 ? stance_eval_half_name(R->half[u][mi]) : "-");
        }
    }
}

static void write_fig6b(stance_outdir *od, const stance_eval_results *R)
{
    char tmp[PATH_LEN + 64], path[PATH_LEN];
    FILE *f = stance_outdir_open(od, "fig6b.txt", tmp, sizeof tmp, path, sizeof path);
    int mi, u;
    if (f) {
        print_fig6b(f, R);
        stance_outdir_commit(od, f, tmp, path);
    }
    f = stance_outdir_open(od, "fig6b.csv", tmp, sizeof tmp, path, sizeof path);
    if (!f) return;
    fprintf(f, "muscle,uff,uff_norm2,similarity,max_direction,resultant_direction,half_plane\n");
    for (mi = 0; mi < NMUS; mi++)
        for (u = 0; u < R->S.nuff; u++) {
            fprintf(f, "%s,%s,%.10g,", stance_eval_muscle_abbr[mi], R->S.name[u], R->S.norm2[u]);
            stance_outdir_csv_num(f, R->simil[u][mi]);
            fputc(',', f);
            if (R->maxdir[u][mi] >= 0) fprintf(f, "%d", R->maxdir[u][mi]);
            fputc(',', f);
            stance_outdir_csv_num(f, R->resdir[u][mi]);
            fprintf(f, ",%s\n", R->half[u][mi] >= 0 ? stance_eval_half_name(R->half[u][mi]) : "");
        }
    stance_outdir_commit(od, f, tmp, path);
}

static void print_table2(FILE *f, const stance_eval_results *R, int beside_paper)
{
    char b[7][64], lab[300];
    const int w = stance_eval_results_label_width(R);
    int u, j;
    fprintf(f, "Table 2. Passive response of the ankle during 0-70 ms of the 270 deg translation (Eq 19\n"
               "fitted to the restoring torque -T of Eq 18, per ankle, mean of the two sides) and\n"
               "relative stiffness 2K/(m g h) (Eq 16), g = 9.80665\n");
    fprintf(f, "%-*s %10s %10s %11s %10s %9s %8s %7s %4s\n", w, "u_ff", "K Nm/deg", "B Nms/deg",
            "I Nms2/deg", "C Nm", "relative", "m kg", "h m", "n");
    for (u = 0; u < R->S.nuff; u++) {
        double v[4];
        for (j = 0; j < 4; j++)
            v[j] = 0.5 * (R->kbic[u][0][j] + R->kbic[u][1][j]) * (j < 3 ? STANCE_DEG : 1.0);
        stance_eval_results_label(R, u, lab, sizeof lab);
        fprintf(f, "%-*s %10s %10s %11s %10s %9s %8s %7s %4d\n", w, lab,
                num(b[0], 64, "%.3g", v[0]), num(b[1], 64, "%.3g", v[1]), num(b[2], 64, "%.3g", v[2]),
                num(b[3], 64, "%.3g", v[3]), num(b[4], 64, "%.3f", R->rel[u]),
                num(b[5], 64, "%.2f", R->mass[u]), num(b[6], 64, "%.4f", R->h[u]), R->nfit[u]);
    }
    if (beside_paper) {
        fprintf(f, "paper (Kaminishi et al. 2019, Table 2; m = 72.0 kg, h = 0.914 m):\n");
        for (u = 0; u < PAPER_T2_N; u++)
            fprintf(f, "  |u_ff|^2 = %-*.2f %10.3g %10.3g %11.3g %10.3g %9.3f\n", w - 13, paper_t2[u][0],
                    paper_t2[u][1], paper_t2[u][2], paper_t2[u][3], paper_t2[u][4], paper_t2[u][5]);
    }
}

static void write_table2(stance_outdir *od, const stance_eval_results *R)
{
    char tmp[PATH_LEN + 64], path[PATH_LEN];
    FILE *f = stance_outdir_open(od, "table2.txt", tmp, sizeof tmp, path, sizeof path);
    int u, s, j;
    if (f) {
        print_table2(f, R, 0);
        stance_outdir_commit(od, f, tmp, path);
    }
    f = stance_outdir_open(od, "table2.csv", tmp, sizeof tmp, path, sizeof path);
    if (!f) return;
    fprintf(f, "uff,uff_norm2,K_Nm_per_deg,B_Nms_per_deg,I_Nms2_per_deg,C_Nm,relative_stiffness,"
               "mass_kg,h_m,samples,K_right,B_right,I_right,C_right,rms_right,K_left,B_left,I_left,C_left,rms_left\n");
    for (u = 0; u < R->S.nuff; u++) {
        fprintf(f, "%s,%.10g", R->S.name[u], R->S.norm2[u]);
        for (j = 0; j < 4; j++) {
            fputc(',', f);
            stance_outdir_csv_num(f, 0.5 * (R->kbic[u][0][j] + R->kbic[u][1][j]) * (j < 3 ? STANCE_DEG : 1.0));
        }
        fputc(',', f); stance_outdir_csv_num(f, R->rel[u]);
        fputc(',', f); stance_outdir_csv_num(f, R->mass[u]);
        fputc(',', f); stance_outdir_csv_num(f, R->h[u]);
        fprintf(f, ",%d", R->nfit[u]);
        for (s = 0; s < 2; s++) {
            for (j = 0; j < 4; j++) {
                fputc(',', f);
                stance_outdir_csv_num(f, R->kbic[u][s][j] * (j < 3 ? STANCE_DEG : 1.0));
            }
            fputc(',', f);
            stance_outdir_csv_num(f, R->rms[u][s]);
        }
        fputc('\n', f);
    }
    stance_outdir_commit(od, f, tmp, path);
}

/* which conditions stand: one letter per u_ff and direction */
static void print_stance(FILE *f, const stance_eval_results *R)
{
    char lab[300];
    const int w = stance_eval_results_label_width(R), cw = R->robustness ? 6 : 4;   /* "Suahg" */
    int u, k;
    fprintf(f, "Stance per direction (Eq 11 over the run: S stood, F fell, - no controller");
    if (R->robustness)
        fprintf(f, "; R: stood, and stood again with the direction + 1 deg and with half the "
                   "tolerances (--robustness); after S or R, u: fell without the translation, a: "
                   "fell under a third of it (1 cm), h: fell when run on to %gx the duration, g: "
                   "fell with all its gains x%g or x%g",
                STANCE_ROB_LONG_FACTOR, 1.0 + STANCE_ROB_GAIN_STEP, 1.0 - STANCE_ROB_GAIN_STEP);
    fprintf(f, ")\n");
    fprintf(f, "%-*s", w, "u_ff");
    for (k = 0; k < NDIR; k++) fprintf(f, " %*d", cw, 30 * k);
    fprintf(f, "\n");
    for (u = 0; u < R->S.nuff; u++) {
        stance_eval_results_label(R, u, lab, sizeof lab);
        fprintf(f, "%-*s", w, lab);
        for (k = 0; k < NDIR; k++) {
            char c[8] = "-";
            if (R->ran[u][k]) c[0] = stance_eval_results_robust(R, u, k) ? 'R' : R->stood[u][k] ? 'S' : 'F';
            if (stance_eval_results_fell_in(R, u, k, STANCE_ROB_STILL)) strcat(c, "u");
            if (stance_eval_results_fell_in(R, u, k, STANCE_ROB_SMALL)) strcat(c, "a");
            if (stance_eval_results_fell_in(R, u, k, STANCE_ROB_LONG)) strcat(c, "h");
            if (stance_eval_results_fell_gains(R, u, k)) strcat(c, "g");
            fprintf(f, " %*s", cw, c);
        }
        fprintf(f, "\n");
    }
    fprintf(f, "\n");
}

void stance_eval_print_tables(FILE *f, const stance_eval_results *R, int beside_paper)
{
    print_stance(f, R);
    if (R->have_exp) print_table1(f, R, beside_paper);
    else if (beside_paper) {
        print_table1(f, R, 1);
        fprintf(f, "(our rows are '-': no experimental vectors, see params/experiment/README.md)\n");
    }
    fprintf(f, "\n");
    print_fig6b(f, R);
    if (beside_paper) {
        int mi;
        fprintf(f, "\npaper's Fig 6B, average similarity per muscle:");
        for (mi = 0; mi < NMUS; mi++) fprintf(f, " %s %.3f", stance_eval_muscle_abbr[mi], paper_t1_sim[mi]);
        fprintf(f, "\n");
    }
    fprintf(f, "\n");
    print_table2(f, R, beside_paper);
}

void stance_eval_write_tables(stance_outdir *od, const stance_eval_results *R)
{
    write_runs(od, R);
    write_responses(od, R);
    if (R->have_exp) write_table1(od, R);
    write_fig6b(od, R);
    write_table2(od, R);
}
