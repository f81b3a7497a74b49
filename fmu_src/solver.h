/* Adaptive Dormand-Prince 5(4) integrator with dense output and location of
 * mode switches. Knows nothing of the physics or of FMI. */
#ifndef SEAT_SOLVER_H
#define SEAT_SOLVER_H

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility push(hidden)
#endif

#define SOLVER_MAX_N 20 /* >= MODEL_MAX_STATES */
#define SOLVER_MAX_GUARDS 8

/* A hybrid ODE: y' = rhs(t, y) in the current mode; the mode holds while
 * every guard is >= 0; when one turns negative the solver locates the
 * crossing and calls on_switch with the state just past it. */
typedef struct {
    int n;  /* states */
    int ng; /* guards */
    void (*rhs)(void *ctx, double t, const double *y, double *dydt);
    void (*guards)(void *ctx, double t, const double *y, double *g);
    int (*on_switch)(void *ctx, double t, double *y);
    /* Called (if not NULL) at each accepted point inside the interval, the
     * solver's t and y at it; ``switched``: a located switch. 0 goes on;
     * SOLVER_RETURNED_EARLY ends solver_advance there (a call from that point
     * on continues exactly as if it had not stopped); SOLVER_STOPPED ends it
     * as failed. */
    int (*after_step)(void *ctx, int switched);
    void *ctx;
} OdeSystem;

typedef struct {
    double t;                 /* current time */
    double y[SOLVER_MAX_N];   /* current state */
    double h;                 /* next step-size proposal; 0 = choose one */
    double rtol, atol;
    /* statistics since the start */
    long steps, rejected, switches;
} Solver;

typedef enum {
    SOLVER_OK = 0,
    SOLVER_TOO_MANY_STEPS,
    SOLVER_STEP_TOO_SMALL,
    SOLVER_NOT_FINITE,
    SOLVER_CHATTERING,
    SOLVER_RETURNED_EARLY, /* not a failure: stopped at a point, as after_step asked */
    SOLVER_STOPPED         /* after_step reported a failure */
} SolverStatus;

/* Integrates from s->t to exactly t_end. max_steps caps the attempted steps
 * and switches of this call. On failure s->t and s->y hold the last
 * accepted point. */
SolverStatus solver_advance(Solver *s, const OdeSystem *sys, double t_end, long max_steps);

/* Applies switches while a guard is negative at the current point (at the
 * start, or after the input jumped). */
SolverStatus solver_settle_modes(Solver *s, const OdeSystem *sys);

const char *solver_status_text(SolverStatus status);

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility pop
#endif

#endif
