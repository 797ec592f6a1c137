/* Benchmark: per-step overhead of each integrator for n = 200, excluding the cost of f
 * (a cheap linear f, timed alone and subtracted per evaluation), one core, median of
 * 7 runs; plus the cost of a delay-line push and read for m = 140 signals (70 muscle
 * lengths and velocities). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "stance/control/delay.h"
#include "stance/integrate/integrator.h"

#define N 200

static double median7(double *r)
{
    qsort(r, 7, sizeof *r, bench_cmp);
    return r[3];
}

/* a cheap, smooth f: weakly coupled oscillators */
static int f_lin(void *ctx, double t, const double *y, double *dy)
{
    int i;
    (void)ctx; (void)t;
    for (i = 0; i < N / 2; i++) {
        dy[i] = y[N / 2 + i];
        dy[N / 2 + i] = -y[i] - 0.01 * y[(i + 1) % (N / 2)];
    }
    return 0;
}

/* nanoseconds per call of f alone */
static double time_f(void)
{
    double y[N], dy[N], r[7], sink = 0.0;
    int k, i, reps = 200000;
    for (i = 0; i < N; i++) y[i] = 1e-3 * i;
    for (k = 0; k < 7; k++) {
        double t0 = bench_now();
        for (i = 0; i < reps; i++) {
            y[i % N] += 1e-12;
            f_lin(NULL, 0.0, y, dy);
            sink += dy[3];
        }
        r[k] = (bench_now() - t0) / reps * 1e9;
    }
    if (sink == 12345.0) printf(" ");
    return median7(r);
}

/* microseconds per accepted step, and evaluations per step */
static double time_method(int method, int adaptive, double *fev_per_step, long *steps)
{
    stance_integrator *it = stance_integrator_create(N);
    double y[N], r[7], t;
    int k, i;
    if (!it) return -1.0;
    for (k = 0; k < 7; k++) {
        double t0, T = adaptive ? 200.0 : 20.0;
        it = stance_integrator_init(it, N);
        it->method = method;
        it->adaptive = adaptive;
        it->h = adaptive ? 0.0 : 1e-3;
        it->npos = N / 2;
        it->rtol = it->atol = 1e-8;
        it->f = f_lin;
        for (i = 0; i < N; i++) y[i] = i < N / 2 ? 1.0 : 0.0;
        t = 0.0;
        t0 = bench_now();
        stance_integrate(it, &t, y, T);
        r[k] = (bench_now() - t0) / (double)it->naccept * 1e6;
    }
    *fev_per_step = (double)it->nfev / (double)it->naccept;
    *steps = it->naccept;
    stance_integrator_free(it);
    return median7(r);
}

static void bench_delay(void)
{
    const int m = 140, cap = stance_delay_capacity(0.04, 1e-4);
    stance_delay *d = stance_delay_create(m, cap, 0.04);
    double *v = malloc((size_t)m * sizeof *v), rp[7], rr[7], t, sink = 0.0;
    int k, i, reps = 200000;
    if (!d || !v) return;
    for (i = 0; i < m; i++) v[i] = i;
    for (k = 0; k < 7; k++) {
        double t0;
        stance_delay_clear(d);
        t = 0.0;
        t0 = bench_now();
        for (i = 0; i < reps; i++) {
            t += 2e-4;
            v[i % m] += 1e-9;
            stance_delay_push(d, t, v);
        }
        rp[k] = (bench_now() - t0) / reps * 1e9;
        t0 = bench_now();
        for (i = 0; i < reps; i++) {
            stance_delay_read(d, t - 0.04 + 1e-7 * (i % 1000), v);
            sink += v[7];
        }
        rr[k] = (bench_now() - t0) / reps * 1e9;
    }
    printf("delay line m = %d, capacity %d: push %.0f ns, read %.0f ns%s\n", m, cap,
           median7(rp), median7(rr), sink == 1.5 ? " " : "");
    free(v);
    stance_delay_free(d);
}

int main(void)
{
    static const struct { int method, adaptive; } c[] = {
        { STANCE_INT_EULER_SI, 0 }, { STANCE_INT_RK4, 0 }, { STANCE_INT_MERSON, 0 },
        { STANCE_INT_DOPRI5, 0 }, { STANCE_INT_MERSON, 1 }, { STANCE_INT_DOPRI5, 1 },
    };
    double tf = time_f();
    size_t i;
    printf("bench_integrator: n = %d, f alone %.0f ns per call (subtracted below)\n", N, tf);
    for (i = 0; i < sizeof c / sizeof c[0]; i++) {
        double fev, us;
        long steps;
        us = time_method(c[i].method, c[i].adaptive, &fev, &steps);
        printf("  %-8s %-8s %6.2f evaluations/step  total %7.3f us/step  overhead %7.3f us/step"
               " (%.1f ns per component)\n",
               stance_integrator_method_name(c[i].method), c[i].adaptive ? "adaptive" : "fixed",
               fev, us, us - fev * tf * 1e-3, (us - fev * tf * 1e-3) * 1e3 / N);
    }
    bench_delay();
    return 0;
}
