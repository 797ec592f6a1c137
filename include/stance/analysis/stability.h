/* stance — linear stability of the standing equilibrium under delayed feedback.
 *
 * Why: a delayed PD loop can hold the body for 5 s under a perturbation and still be
 * unstable about the posture it is meant to hold (controllers found by CMA-ES at
 * 40 + 40 ms can fall unperturbed, from an exact equilibrium, within 2.2 s). The
 * fall time of Eq 11 sees such an instability only once it has grown into a fall; the
 * growth rate sees it at once, and varies smoothly with the gains.
 *
 * What: the growth rate sigma (1/s) of the leading mode of the closed loop linearised
 * about the equilibrium — the real part of the rightmost root of its characteristic
 * equation det(s I - A - B K C e^{-s tau}) = 0. sigma < 0: every small deviation decays
 * (e^{sigma t}); sigma > 0: the equilibrium is unstable.
 *
 * How (Benettin's renormalisation, the standard way to get a Lyapunov exponent): a
 * deviation z of size eps is integrated with the full nonlinear model as
 *     dz/dt = f(y_eq + z, history_eq + history_z) - f(y_eq, history_eq),
 * and every `segment` seconds its size is measured, the logarithm of the growth
 * accumulated, and z — with its whole delay history, so that the delayed system sees a
 * scaled copy of itself — scaled back to eps. Subtracting f(y_eq) removes the small
 * residual acceleration an imperfect equilibrium leaves (|qdd| ~ 1e-6), which would
 * otherwise drive a drift larger than eps. With eps = 1e-6 the deviation stays linear;
 * where the loop is piecewise linear about the equilibrium (muscles at the activation
 * floor respond to stretch, not to shortening) the growth is still homogeneous in eps,
 * so the rate is still well defined. The error control runs on z with atol scaled to
 * eps, so z is integrated to the same relative accuracy as a normal run.
 *
 * Neutral motions: the floor is a uniform plane, so sliding or turning the whole body
 * on it changes nothing (a zero eigenvalue, and friction has no spring to return it).
 * The size of z is therefore measured without the root joint's horizontal translations
 * and its rotation about the vertical, and those position components are removed at
 * every renormalisation, so that a stable loop shows its slowest decay, not zero.
 *
 * The engine (stance_growth_rate) knows nothing of the body: it needs advance / norm /
 * scale callbacks, and is tested on scalar delay equations with known roots. */
#ifndef STANCE_STABILITY_H
#define STANCE_STABILITY_H
#include <stddef.h>
#include "stance/sim/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_GROWTH_MAX_SEG 4096

typedef struct stance_growth_ops {
    /* integrate the deviation to time t_end; 0 ok, nonzero failure */
    int    (*advance)(void *ctx, double t_end);
    /* size of the deviation now (> 0) */
    double (*norm)(void *ctx);
    /* multiply the deviation, and the history a delayed system reads, by s */
    void   (*scale)(void *ctx, double s);
} stance_growth_ops;

typedef struct stance_growth_opts {
    double eps;        /* size of the deviation (in the norm of the callbacks) [1e-6]  */
    double segment;    /* time between renormalisations (s) [0.1]                      */
    double duration;   /* total time (s) [8]                                           */
    double transient;  /* time before the rate is averaged (s) [4]: the initial
                          deviation is a mixture of modes, the leading one takes over
                          at the rate of the gap to the next one, which can be small
                          (a lean mode at 2.28/s emerged only after 4.5 s over others
                          at 1.5-2; with 4 s and 1 s CMA-ES learned to exploit the
                          transient: 0.77 measured, 2.28 true)                       */
} stance_growth_opts;

typedef struct stance_growth {
    double rate;           /* mean log growth per second over [transient, duration]   */
    double rate_first;     /* the same over the first and second halves of that window: */
    double rate_second;    /*   their difference says how well the rate has converged  */
    int    nseg;           /* segments integrated                                      */
    double seg_rate[STANCE_GROWTH_MAX_SEG];   /* log growth / segment length, per segment */
} stance_growth;

/* defaults above */
void stance_growth_defaults(stance_growth_opts *o);

/* Run the renormalisation from time 0 (the caller has put a deviation of size o->eps in
 * place). Returns 0, -1 for bad options, or the nonzero code of a failed advance. */
int stance_growth_rate(const stance_growth_ops *ops, void *ctx, const stance_growth_opts *o,
                       stance_growth *g);

/* what stance_stability_analyze found */
typedef struct stance_stability {
    stance_growth g;
    double residual;                     /* max |qdd| at the equilibrium (rad/s^2, m/s^2) */
    int    residual_dof;                 /* where                                         */
    int    nmeasured;                    /* coordinates in the size of z                  */
    int    measured[STANCE_MAX_COORD];   /* their dofs                                    */
    /* per measured coordinate k (dof measured[k]): */
    double mode[STANCE_MAX_COORD];       /* position part of z at the end, scaled so
                                            that the largest |value| is 1               */
    double freq[STANCE_MAX_COORD];       /* sign changes of its deviation in the
                                            averaging window / (2 window), Hz            */
    int    dominant;                     /* k with the largest |mode|                     */
    long   steps, evaluations;
    double wall_s;
} stance_stability;

/* The growth rate of the run's sim about its initial state. The sim must be unperturbed
 * (s->pert.enabled == 0) and its initial state an equilibrium: max |qdd| at t = 0 at
 * most max_residual (1e-3 is generous for a u_ff from `stance uff-static`; an Eq 7 u_ff
 * gives > 1), else an error naming the coordinate. The initial deviation is a seeded
 * pseudo-random velocity of the measured coordinates (same seed, same bits). Uses the
 * run's integrator, delay line and work arrays; the run must be reset before a normal
 * simulation afterwards. Returns 0, or -1 with a message. */
int stance_stability_analyze(stance_run *r, const stance_growth_opts *o, unsigned long seed,
                             double max_residual, stance_stability *res, char *err,
                             size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
