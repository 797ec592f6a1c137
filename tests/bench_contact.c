/* stance benchmark — foot–floor contact: time per call of stance_contact_wrench for the
 * shipped right foot standing flat on the floor (calcn_r level, R = identity), at a few
 * penetrations of its lowest point, against the brute force over every face, and of
 * the wrench with its two 6x6 derivatives. Median of 7 runs, one core. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "stance/contact/contact.h"

#define RUNS  7
#define CALLS 20000

/* median over RUNS of the microseconds per call; kind 0 culled, 1 brute, 2 derivatives */
static double time_call(const stance_mesh *m, const stance_contact_params *par,
                        const stance_body_state *b, const stance_plane *pl, int kind, double *sink)
{
    double t[RUNS], W[6], Dv[36], Dp[36];
    int r, k;
    for (r = 0; r < RUNS; r++) {
        double t0 = bench_now();
        for (k = 0; k < CALLS; k++) {
            stance_body_state bb = *b;
            bb.p[0] += 1e-9 * (k & 7);          /* keep the compiler from hoisting the call */
            if (kind == 0) stance_contact_wrench(m, par, &bb, pl, W, NULL);
            else if (kind == 1) stance_contact_wrench_brute(m, par, &bb, pl, W, NULL);
            else stance_contact_wrench_deriv(m, par, &bb, pl, W, Dv, Dp, NULL);
            *sink += W[4];
        }
        t[r] = (bench_now() - t0) / CALLS * 1e6;
    }
    qsort(t, RUNS, sizeof t[0], bench_cmp);
    return t[RUNS / 2];
}

int main(void)
{
    char err[STANCE_ERR_MAX];
    stance_contact *c = stance_contact_load("params/contact", err, sizeof err);
    const double pen[4] = { 0.002, 0.003, 0.004, 0.006 };
    double sink = 0, ymin = 1e9;
    const stance_mesh *m;
    int i, v;
    if (!c) { fprintf(stderr, "%s\n", err); return 1; }
    m = &c->mesh[0];
    for (v = 0; v < m->nvert; v++) if (m->vert[v][1] < ymin) ymin = m->vert[v][1];
    printf("bench_contact: foot_r, %d faces, %d tree nodes; flat (R = I), floor at y = 0, "
           "slow slip 1 mm/s, median of %d x %d calls\n", m->nface, m->nnode, RUNS, CALLS);
    printf("%10s %8s %8s %8s %8s %12s %12s %12s\n", "pen (mm)", "Fy (N)", "nodes", "tested",
           "contact", "culled (us)", "brute (us)", "deriv (us)");
    for (i = 0; i < 4; i++) {
        stance_body_state b;
        stance_plane pl = { { 0, 0, 0 }, { 0, 0, 0 } };
        stance_contact_stats st;
        double W[6], tc, tb, td;
        memset(&b, 0, sizeof b);
        b.R[0] = b.R[4] = b.R[8] = 1;
        b.p[1] = -ymin - pen[i];
        b.v[0] = 0.001;
        stance_contact_wrench(m, &c->par, &b, &pl, W, &st);
        tc = time_call(m, &c->par, &b, &pl, 0, &sink);
        tb = time_call(m, &c->par, &b, &pl, 1, &sink);
        td = time_call(m, &c->par, &b, &pl, 2, &sink);
        printf("%10.1f %8.1f %8d %8d %8d %12.3f %12.3f %12.3f\n", 1e3 * pen[i], W[4], st.nodes,
               st.tested, st.contact, tc, tb, td);
    }
    if (sink == 12345.0) printf("(sink)\n");
    stance_contact_free(c);
    return 0;
}
