/* stance — the measures of a study from its runs (include/stance/evaluate/results.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stance/evaluate/results.h"

#define NDIR STANCE_EVAL_NDIR
#define NMUS STANCE_EVAL_NMUSCLE
#define NGAIN STANCE_RES_NGAIN
#define NFIG5 STANCE_RES_NFIG5
#define MAX_UFF STANCE_RES_MAX_UFF
#define K270 STANCE_STUDY_K270

const int stance_res_fig5_dir[NFIG5] = { 9, 10, 11, 0, 1, 2, 3 };   /* 270 300 330 0 30 60 90 */

/* mean and s.d. (n − 1) of the finite values of v[n]; count returned */
static int mean_sd(const double *v, int n, double *mean, double *sd)
{
    double s = 0.0, q = 0.0;
    int k, c = 0;
    for (k = 0; k < n; k++)
        if (isfinite(v[k])) { s += v[k]; c++; }
    *mean = c ? s / c : NAN;
    for (k = 0; k < n; k++)
        if (isfinite(v[k])) q += (v[k] - *mean) * (v[k] - *mean);
    *sd = c > 1 ? sqrt(q / (c - 1)) : NAN;
    return c;
}

/* per run: its outcome, robustness variants, gains, and Eq 13 per muscle (a: scratch of
 * the longest response window) */
static void collect_runs(const stance_study_runs *E, stance_eval_results *R, double *a)
{
    int u, k, mi, j;
    for (u = 0; u < R->S.nuff; u++)
        for (k = 0; k < NDIR; k++) {
            const stance_study_run *J = &E->run[u * NDIR + k];
            R->src[u][k] = J->source;
            R->ran[u][k] = J->ran && !J->status;
            R->stood[u][k] = J->res.stood;
            R->blowup[u][k] = J->res.blowup;
            R->t_fall[u][k] = J->ran ? J->res.t_fall : NAN;
            R->t_end[u][k] = J->ran ? J->res.t_end : NAN;
            R->jval[u][k] = J->ran ? J->res.j : NAN;
            R->robustness = E->robustness;
            R->rob_ran[u][k] = J->rob_ran;
            for (j = 0; j < STANCE_NROB; j++) {
                R->rob_stood[u][k][j] = J->rob_ran ? J->rob[j].stood : 0;
                R->rob_t_fall[u][k][j] = J->rob_ran ? J->rob[j].t_fall : NAN;
            }
            /* the gains: kp of every group, then kd of every group */
            for (j = 0; j < STANCE_NGROUP; j++)
                R->gains[u][k][j] = J->ctl ? J->ctl->kp[j] : NAN;
            for (j = 0; j < STANCE_NGROUP; j++)
                R->gains[u][k][STANCE_NGROUP + j] = J->ctl ? J->ctl->kd[j] : NAN;
            for (mi = 0; mi < NMUS; mi++) {
                int i;
                R->ia[u][k][mi] = R->base[u][k][mi] = NAN;
                if (!R->ran[u][k] || J->n < 2) continue;
                for (i = 0; i < J->n; i++) a[i] = J->act[i * NMUS + mi];
                R->ia[u][k][mi] = stance_eval_integrated_activation(J->n, J->t, a, E->st.onset,
                                                                     &R->base[u][k][mi]);
            }
        }
}

/* the radar vectors (Eq 14) of the runs and of the experiment, the similarity (Eqs
 * 15-16) and the directions of maximal and resultant response */
static void radar_vectors(stance_eval_results *R)
{
    int u, k, mi;
    for (mi = 0; mi < NMUS; mi++) {
        if (R->have_exp && R->ex.have[mi]) stance_eval_normalize_max(NDIR, R->ex.v[mi], R->exp_radar[mi]);
        else for (k = 0; k < NDIR; k++) R->exp_radar[mi][k] = NAN;
    }
    for (u = 0; u < R->S.nuff; u++)
        for (mi = 0; mi < NMUS; mi++) {
            double x[NDIR], vs[NDIR], ve[NDIR];
            for (k = 0; k < NDIR; k++) x[k] = R->ia[u][k][mi];
            R->simil[u][mi] = NAN;
            R->maxdir[u][mi] = -1;
            R->resdir[u][mi] = NAN;
            R->half[u][mi] = -1;
            if (stance_eval_normalize_max(NDIR, x, R->radar[u][mi])) continue;
            R->maxdir[u][mi] = 30 * stance_eval_argmax(NDIR, R->radar[u][mi]);
            R->resdir[u][mi] = stance_eval_resultant(R->radar[u][mi], &R->half[u][mi]);
            if (!isfinite(R->exp_radar[mi][0])) continue;
            stance_eval_to_signed(NDIR, R->radar[u][mi], vs);
            stance_eval_to_signed(NDIR, R->exp_radar[mi], ve);
            R->simil[u][mi] = stance_eval_cosine(NDIR, vs, ve);
        }
}

/* Table 1: the mean similarity over u_ff against the random baseline (Eq 17) */
static void compute_table1(stance_eval_results *R)
{
    int u, mi;
    for (mi = 0; mi < NMUS; mi++) {
        double v[MAX_UFF], sd, ve[NDIR];
        for (u = 0; u < R->S.nuff; u++) v[u] = R->simil[u][mi];
        R->t1_n[mi] = mean_sd(v, R->S.nuff, &R->t1_sim[mi], &sd);
        R->t1_rmean[mi] = R->t1_rsd[mi] = R->t1_cdf[mi] = NAN;
        if (!isfinite(R->exp_radar[mi][0])) continue;
        stance_eval_to_signed(NDIR, R->exp_radar[mi], ve);
        stance_eval_random_baseline(NDIR, ve, STANCE_EVAL_RANDOM_TRIALS, STANCE_EVAL_RANDOM_SEED,
                                    &R->t1_rmean[mi], &R->t1_rsd[mi]);
        R->t1_cdf[mi] = stance_eval_cdf(R->t1_sim[mi], R->t1_rmean[mi], R->t1_rsd[mi]);
    }
}

/* Table 2: the passive ankle fit (Eq 18) of each u_ff's 270° run, per side, and the
 * relative stiffness (Eq 19) of the two sides' mean K; th, dth, ddth, tq: scratch of
 * the longest passive window */
static void compute_table2(const stance_study_runs *E, stance_eval_results *R, double *th, double *dth, double *ddth,
                           double *tq)
{
    int u, side, i, j;
    for (u = 0; u < R->S.nuff; u++) {
        const stance_study_run *J = &E->run[u * NDIR + K270];
        R->nfit[u] = J->np;
        R->mass[u] = J->have_h ? J->mass : NAN;
        R->h[u] = J->have_h ? J->h : NAN;
        R->rel[u] = NAN;
        for (side = 0; side < 2; side++) {
            R->fit_ok[u][side] = 0;
            for (j = 0; j < 4; j++) R->kbic[u][side][j] = NAN;
            R->rms[u][side] = NAN;
            if (!R->ran[u][K270] || J->np < 4
                || J->pt[J->np - 1] < E->st.onset + STANCE_EVAL_PASSIVE_T1 - 1e-9) continue;
            for (i = 0; i < J->np; i++) {
                th[i] = J->pth[2 * i + side];
                dth[i] = J->pdth[2 * i + side];
                ddth[i] = J->pddth[2 * i + side];
                tq[i] = J->ptq[2 * i + side];
            }
            R->fit_ok[u][side] = stance_eval_fit_passive(J->np, th, dth, ddth, tq, R->kbic[u][side],
                                                         &R->rms[u][side]) == 0;
        }
        if (R->fit_ok[u][0] && R->fit_ok[u][1] && J->have_h)
            R->rel[u] = stance_eval_relative_stiffness(0.5 * (R->kbic[u][0][0] + R->kbic[u][1][0]),
                                                       J->mass, STANCE_EVAL_G, J->h);
    }
}

/* Fig 5: each gain over the mean of the 22, mean and s.d. over u_ff */
static void compute_fig5(stance_eval_results *R)
{
    int k, u, j;
    for (k = 0; k < NFIG5; k++) {
        const int d = stance_res_fig5_dir[k];
        double norm[NGAIN][MAX_UFF];
        int c = 0;
        for (u = 0; u < R->S.nuff; u++) {
            double s = 0.0;
            if (!isfinite(R->gains[u][d][0])) continue;
            for (j = 0; j < NGAIN; j++) s += R->gains[u][d][j];
            s /= NGAIN;
            if (!(s > 0)) continue;
            for (j = 0; j < NGAIN; j++) norm[j][c] = R->gains[u][d][j] / s;
            c++;
        }
        R->f5_n[k] = c;
        for (j = 0; j < NGAIN; j++) mean_sd(norm[j], c, &R->f5_mean[j][k], &R->f5_sd[j][k]);
    }
}

int stance_eval_results_compute(stance_eval_results *R, const stance_study_runs *E)
{
    int j, cap = 1;
    double *a;
    for (j = 0; j < E->nrun; j++) {
        if (E->run[j].cap > cap) cap = E->run[j].cap;
        if (E->run[j].pcap > cap) cap = E->run[j].pcap;
    }
    a = malloc(5 * sizeof(double) * (size_t)cap);
    if (!a) return -1;
    collect_runs(E, R, a);
    radar_vectors(R);
    compute_table1(R);
    compute_table2(E, R, a + cap, a + 2 * cap, a + 3 * cap, a + 4 * cap);
    compute_fig5(R);
    free(a);
    return 0;
}

int stance_eval_results_robust(const stance_eval_results *R, int u, int k)
{
    return R->robustness && R->ran[u][k] && R->stood[u][k] && R->rob_ran[u][k]
           && R->rob_stood[u][k][STANCE_ROB_DIR] && R->rob_stood[u][k][STANCE_ROB_TOL];
}

int stance_eval_results_fell_in(const stance_eval_results *R, int u, int k, int v)
{
    return R->robustness && R->ran[u][k] && R->stood[u][k] && R->rob_ran[u][k]
           && !R->rob_stood[u][k][v];
}

int stance_eval_results_fell_gains(const stance_eval_results *R, int u, int k)
{
    return stance_eval_results_fell_in(R, u, k, STANCE_ROB_GAIN_UP)
           || stance_eval_results_fell_in(R, u, k, STANCE_ROB_GAIN_DOWN);
}

void stance_eval_results_label(const stance_eval_results *R, int u, char *buf, size_t len)
{
    snprintf(buf, len, "%s (|u_ff|^2 = %.3g)", R->S.name[u], R->S.norm2[u]);
}

char (*stance_eval_results_labels(const stance_eval_results *R, const char **rows))[300]
{
    char (*rl)[300] = malloc(sizeof(*rl) * (size_t)(R->S.nuff > 0 ? R->S.nuff : 1));
    int u;
    if (!rl) return NULL;
    for (u = 0; u < R->S.nuff; u++) {
        stance_eval_results_label(R, u, rl[u], sizeof rl[u]);
        rows[u] = rl[u];
    }
    return rl;
}

int stance_eval_results_label_width(const stance_eval_results *R)
{
    char lab[300];
    int u, w = 34, n;
    for (u = 0; u < R->S.nuff; u++) {
        stance_eval_results_label(R, u, lab, sizeof lab);
        n = (int)strlen(lab);
        if (n > w) w = n;
    }
    return w;
}
