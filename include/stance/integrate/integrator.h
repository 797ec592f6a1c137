/* stance — integration of y' = f(t, y) on a plain state vector of n doubles. Knows
 * nothing of the model: the caller's callback computes the derivative.
 *
 * Methods (stance_integrator.method):
 *   STANCE_INT_EULER_SI  semi-implicit (symplectic) Euler, order 1, fixed step. The
 *                        components [npos, n) ("velocities": speeds, activations, fiber
 *                        lengths, ...) take an explicit Euler step from y_n; then the
 *                        components [0, npos) ("positions") take an Euler step with the
 *                        derivative evaluated at (t_n, positions_n, velocities_{n+1}).
 *                        Two evaluations of f per step. npos = 0 is explicit Euler.
 *   STANCE_INT_RK4       classical Runge–Kutta, order 4, fixed step, 4 evaluations.
 *   STANCE_INT_MERSON    Runge–Kutta–Merson (Simbody/OpenSim's default): 5 stages,
 *                        order 4, error estimate (h/30)(2k1 - 9k3 + 8k4 - k5) (one fifth
 *                        of the difference to the embedded order-3 result).
 *   STANCE_INT_DOPRI5    Dormand–Prince 5(4): 7 stages, the last one is the first of the
 *                        next step (FSAL), so 6 evaluations per accepted step.
 *   STANCE_INT_ROS2      the linearly implicit Rosenbrock W-method ROS2 of Verwer, Spee,
 *                        Blom & Hundsdorfer (1999), gamma = 1 + 1/sqrt(2):
 *                            W k1 = f(t, y) + gamma h f_t
 *                            W k2 = f(t + h, y + h k1) - 2 k1 - gamma h f_t
 *                            W = I - gamma h J,  f_t = df/dt (the autonomous form of
 *                            the method with t as a state of derivative 1)
 *                            y_new = y + h (3/2 k1 + 1/2 k2)
 *                        Order 2 for ANY matrix J (a W-method): J only has to hold the
 *                        stiff terms, for stability, and may be rough or partial. With
 *                        the exact Jacobian it is L-stable. 2 evaluations per step, one
 *                        w_prepare (J at (t, y), W formed and factored) and two w_solve.
 *                        Error estimate: y_new - (y + h k1) = h/2 (k1 + k2), the
 *                        difference to the linearly implicit Euler result (order 1).
 *                        Without the callbacks W = I: an explicit 2-stage method of
 *                        order 2 (Heun's).
 *   STANCE_INT_ROS3      the Rosenbrock W-method ROS34PW2 of Rang & Angermann (2005):
 *                        4 stages, order 3 for ANY matrix J (like ROS2, J only has to
 *                        hold the stiff terms), stiffly accurate, L-stable with the exact
 *                        J, gamma = 0.4358665215; embedded order-2 solution for the error
 *                        estimate. Per step one w_prepare (W = I - gamma h J), four
 *                        w_solve and three evaluations of f: f at the accepted point is
 *                        evaluated at once and serves as the next step's first stage
 *                        and as the end slope of the dense output (a cubic Hermite
 *                        interpolant, order 3), so recording leaves the steps alone.
 *                        Without the callbacks W = I: an explicit 4-stage method of
 *                        order 3.
 * MERSON, DOPRI5, ROS2 and ROS3 are error-controlled when adaptive = 1 (the default for
 * them); with adaptive = 0 every method steps with the fixed h.
 *
 * Landing. A step never passes the time limit of the call (t_end, or the next time of
 * next_stop): a step that would reach it (within 1e-8 h in fixed mode, 1% of h when
 * adaptive) is shortened or stretched to end exactly on it (never beyond hmax), and
 * when less than two steps remain they share the rest equally, so no sliver step is
 * left — slivers would also spoil the conditioning of delay-line interpolation.
 *
 * Accuracy knob (adaptive mode). Per component the error scale is
 *     sc_i = atol * atol_scale[i] + rtol * max(|y_i|, |y_new_i|)
 * and a step is accepted when the norm of (estimated local error_i / sc_i) is <= 1
 * (norm: root mean square, or max if use_max_norm). atol_scale[] (n, default 1) lets
 * the caller give components different absolute scales (radians vs metres of fiber
 * length); atol_scale[i] = INFINITY removes component i from error control. The
 * tolerance bounds the estimated error made in ONE step, not the global error:
 * DOPRI5 propagates its order-5 result, whose error is far below the order-4
 * estimate, and on smooth problems ends within ~10 tol (global error ~ tol^1);
 * MERSON propagates the result it estimates, so its global error grows like
 * (number of steps) x tol (~ tol^0.8). tests/test_integrator.c measures both.
 * Step-size control: h_new = h * clamp(safety * err^(-1/(q+1)), fac_min, fac_max) with
 * q = 3 (MERSON), 4 (DOPRI5), 1 (ROS2) or 2 (ROS3), no growth right after a rejection,
 * hmin <= h <= hmax.
 *
 * Memory: the caller owns it. stance_integrator_size(n) bytes (aligned for double,
 * e.g. from malloc) given to stance_integrator_init, or stance_integrator_create/free.
 * Nothing is allocated while stepping. The struct holds pointers into its own block:
 * do not copy it with memcpy; checkpoint it with stance_integrator_save/restore.
 *
 * Failure is data: every function returns a status; on failure t and y stay at the
 * last accepted step and t_fail holds the time of the evaluation (or step) that failed.
 *
 * The callback f returns 0 on success, > 0 on a recoverable numerical failure (a NaN,
 * a fiber length out of range: the adaptive methods then reject the step and retry with
 * h / 4, failing only at hmin; fixed steps fail at once), < 0 on a hard failure (stop
 * at once, STANCE_INT_FAIL_F). A non-finite value in a derivative is treated like a
 * return value of 1.
 *
 * Contract with delay lines (stance/control/delay.h): stance_integrate calls post_step after
 * every ACCEPTED step — that is where the caller pushes samples into its delay buffers.
 * Rejected steps and stage evaluations never reach the hook, so nothing needs rolling
 * back. A stage at time t_s <= t + h reads a delayed signal at t_s - tau, which is at or
 * before the last accepted time t (the newest sample) provided h <= tau: the caller
 * sets hmax <= the smallest nonzero delay. The DOPRI5 FSAL derivative at the end of a
 * step is evaluated before post_step runs (before that step's samples are pushed).
 *
 * Determinism: no global state, no time-bounded numerics; identical inputs (including
 * a restored checkpoint) give identical bits. */
#ifndef STANCE_INTEGRATOR_H
#define STANCE_INTEGRATOR_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

enum {
    STANCE_INT_EULER_SI = 0,
    STANCE_INT_RK4      = 1,
    STANCE_INT_MERSON   = 2,
    STANCE_INT_DOPRI5   = 3,
    STANCE_INT_ROS2     = 4,
    STANCE_INT_ROS3     = 5
};

/* return status of the stepping functions */
enum {
    STANCE_INT_OK        = 0,    /* reached the requested time                            */
    STANCE_INT_STOPPED   = 1,    /* post_step returned nonzero (e.g. a fall): t, y at that step */
    STANCE_INT_FAIL_F    = -1,   /* f returned < 0, or > 0 at hmin / in a fixed step      */
    STANCE_INT_FAIL_NAN  = -2,   /* non-finite derivative or state at hmin / in a fixed step */
    STANCE_INT_FAIL_HMIN = -3,   /* error test failed with h = hmin (step-size underflow) */
    STANCE_INT_FAIL_ARG  = -4    /* bad call: t_end < t, h <= 0 in fixed mode, bad method */
};

/* derivative dydt (n) at (t, y (n)); 0 ok, > 0 recoverable failure, < 0 hard failure */
typedef int (*stance_ode_fn)(void *ctx, double t, const double *y, double *dydt);
/* after each accepted step, with the new t and y (n); nonzero stops the integration */
typedef int (*stance_step_hook)(void *ctx, double t, const double *y);
/* the next time > t at which a step must end exactly (output times, a perturbation
 * onset); a value <= t or INFINITY means no cap */
typedef double (*stance_stop_fn)(void *ctx, double t);
/* ROS2: form and factor W = I - g J with J an approximation of df/dy at (t, y) (g =
 * gamma h), and put into ft (n, zeroed by the caller) df/dt at (t, y) where f depends
 * on t explicitly through stiff terms (or leave it zero); 0 ok, nonzero: W is singular
 * or J could not be computed (the step is rejected and retried with h / 4, like a
 * failed evaluation) */
typedef int (*stance_w_prepare_fn)(void *ctx, double t, const double *y, double g,
                                   double *ft);
/* ROS2: v (n) := W^-1 v, with the W of the last w_prepare; 0 ok, nonzero as above */
typedef int (*stance_w_solve_fn)(void *ctx, double *v);

typedef struct stance_integrator {
    /* problem (set by the caller after init) */
    int    n;                 /* state size (set by init)                               */
    int    method;            /* STANCE_INT_*                                           */
    stance_ode_fn f;          /* derivative callback                                    */
    stance_step_hook post_step;   /* optional, called by stance_integrate               */
    stance_stop_fn next_stop;     /* optional, used by stance_integrate                 */
    void  *ctx;               /* passed to f, post_step, next_stop and the W callbacks  */
    stance_w_prepare_fn w_prepare;  /* ROS2 (optional, with w_solve): the stiff Jacobian */
    stance_w_solve_fn   w_solve;

    /* step size */
    int    adaptive;          /* 1: error control (MERSON, DOPRI5 only); 0: fixed h     */
    double h;                 /* fixed step; adaptive: first trial step (0 = automatic),
                                 then the controller's proposal for the next step       */
    double hmin;              /* smallest step (adaptive); the effective one is at least
                                 64 eps max(1, |t|)                                      */
    double hmax;              /* largest step, both modes (<= the shortest delay)       */
    int    npos;              /* EULER_SI: number of leading position components        */
    int    pos_rate_is_vel;   /* EULER_SI: 1 if d(y[i])/dt = y[npos + i] for i < npos (a
                                 mechanical system): one evaluation per step            */

    /* error control */
    double rtol, atol;        /* relative and absolute tolerance (default 1e-6, 1e-6)   */
    double *atol_scale;       /* n: per-component factor on atol (default 1)            */
    int    use_max_norm;      /* 0: RMS norm of the scaled errors (default), 1: max     */
    double safety;            /* 0.9                                                    */
    double fac_min, fac_max;  /* step shrink / growth limits per step: 0.2, 5           */
    double pi_beta;           /* 0: classic control; > 0: PI control (Gustafsson; Hairer's
                                 DOPRI5 uses 0.04): h_new = h safety err^(-1/(q+1) +
                                 0.75 beta) err_prev^beta — smoother steps and fewer
                                 rejections where stability limits the step [0]      */

    /* statistics (since init or stance_integrator_reset_stats) */
    long   naccept;           /* accepted steps                                         */
    long   nreject;           /* rejected trial steps (error test or failed evaluation) */
    long   nfailed_eval;      /* of which rejected for a failed / non-finite evaluation */
    long   nfev;              /* evaluations of f                                       */
    long   nwprep;            /* ROS2: w_prepare calls                                  */

    /* last failure */
    int    status;            /* status of the last call                                */
    double t_fail;            /* time of the failing evaluation / step (NAN if none)    */

    /* internal */
    int    fsal_valid;        /* k[0] is f at (t_fsal, ynew)                            */
    double t_fsal;
    double err_old;           /* PI control: error of the last accepted step (>= 1e-4) */
    double *k[7];             /* stage derivatives, n each                              */
    double *ytmp;             /* stage state (n)                                        */
    double *ynew;             /* trial result (n); after a step: the accepted state     */
    double *yold;             /* DOPRI5, ROS3: the last accepted step's start (n), at t_old */
    double t_old, h_old;      /* and its start time and length                          */
    int    dense_valid;       /* DOPRI5, ROS3: the last accepted step's stages are intact */
} stance_integrator;

/* bytes needed for a state of size n (n >= 1) */
size_t stance_integrator_size(int n);

/* Lay out an integrator for n components in mem (stance_integrator_size(n) bytes,
 * aligned for double) with the defaults above and method DOPRI5 (adaptive). Returns
 * the integrator (== mem), or NULL if n < 1 or mem is NULL. */
stance_integrator *stance_integrator_init(void *mem, int n);

/* malloc + init; NULL if out of memory. stance_integrator_free(NULL) is a no-op. */
stance_integrator *stance_integrator_create(int n);
void stance_integrator_free(stance_integrator *it);

/* Forget the cached derivative (call after changing y, f or its parameters by hand
 * between calls; changing y is also detected automatically). */
void stance_integrator_reset(stance_integrator *it);
void stance_integrator_reset_stats(stance_integrator *it);

/* One accepted step from (*t, y) that does not pass t_limit (it lands exactly on
 * t_limit when the step would reach it). Rejected trials are retried inside. Hooks
 * are not called. Returns STANCE_INT_OK, or a failure with *t, y unchanged. */
int stance_integrator_step(stance_integrator *it, double *t, double *y, double t_limit);

/* Integrate from *t to t_end (landing exactly on t_end and on every time returned by
 * next_stop), calling post_step after every accepted step. Returns STANCE_INT_OK with
 * *t == t_end, STANCE_INT_STOPPED, or a failure status (it->t_fail). */
int stance_integrate(stance_integrator *it, double *t, double *y, double t_end);

/* Dense output (DOPRI5 and ROS3): y at t in the last accepted step [t_old, t_old + h_old]
 * into out (n), by Shampine's order-4 continuous extension (DOPRI5) or the cubic Hermite
 * interpolant of the step's ends (ROS3), at no extra evaluation.
 * Valid from the accept until the next trial: call it from post_step. Returns 0, or
 * -1 for another method, before the first step, after a failure or for t outside the
 * step (beyond 1e-9 h). Recording through it leaves the steps, hence the trajectory,
 * exactly as they are without recording. */
int stance_integrator_dense(const stance_integrator *it, double t, double *out);

/* Checkpoint: the integrator's run state (step proposal, statistics, cached derivative)
 * as stance_integrator_state_len(n) doubles. Configuration (method, tolerances,
 * callbacks, atol_scale) is not included. restore returns 0, or -1 if the array was
 * saved for another n. */
size_t stance_integrator_state_len(int n);
void stance_integrator_save(const stance_integrator *it, double *state);
int stance_integrator_restore(stance_integrator *it, const double *state);

/* name of a method ("dopri5", ...) and of a status ("ok", "nan", ...) */
const char *stance_integrator_method_name(int method);
const char *stance_integrator_status_name(int status);

#ifdef __cplusplus
}
#endif

#endif
