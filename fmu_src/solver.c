/* Dormand-Prince 5(4) (Dormand & Prince 1980) with Shampine's fourth-order
 * continuous extension, error-per-step control, steps that end exactly on
 * the requested time, and switch location on the dense output. */
#include "solver.h"

#include <float.h>
#include <math.h>
#include <string.h>

#include "portable_math.h"

#define NSTAGES 7

static const double C[NSTAGES] = {0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0};
static const double A[NSTAGES][NSTAGES] = {
    {0},
    {1.0 / 5.0},
    {3.0 / 40.0, 9.0 / 40.0},
    {44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0},
    {19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0},
    {9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0},
    {35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0},
};
/* Fifth-order weights minus the embedded fourth-order ones. */
static const double E[NSTAGES] = {71.0 / 57600.0,      0.0, -71.0 / 16695.0, 71.0 / 1920.0,
                                  -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0};
/* Dense output: y(t + th h) = y + h sum_j k_j (P[j][0] th + P[j][1] th^2 + P[j][2] th^3 + P[j][3] th^4). */
static const double P[NSTAGES][4] = {
    {1.0, -8048581381.0 / 2820520608.0, 8663915743.0 / 2820520608.0, -12715105075.0 / 11282082432.0},
    {0.0, 0.0, 0.0, 0.0},
    {0.0, 131558114200.0 / 32700410799.0, -68118460800.0 / 10900136933.0, 87487479700.0 / 32700410799.0},
    {0.0, -1754552775.0 / 470086768.0, 14199869525.0 / 1410260304.0, -10690763975.0 / 1880347072.0},
    {0.0, 127303824393.0 / 49829197408.0, -318862633887.0 / 49829197408.0, 701980252875.0 / 199316789632.0},
    {0.0, -282668133.0 / 205662961.0, 2019193451.0 / 616988883.0, -1453857185.0 / 822651844.0},
    {0.0, 40617522.0 / 29380423.0, -110615467.0 / 29380423.0, 69997945.0 / 29380423.0},
};

/* Interior points where guards are sampled too, so that a surface crossed
 * and recrossed within one step is not missed. */
#define GUARD_SAMPLES 4
#define MAX_SETTLE 8

typedef struct {
    double t0, h;
    double y0[SOLVER_MAX_N];
    double k[NSTAGES][SOLVER_MAX_N];
    int n;
} Step;

static void dense(const Step *st, double th, double *y)
{
    double b[NSTAGES];
    for (int j = 0; j < NSTAGES; j++)
        b[j] = th * (P[j][0] + th * (P[j][1] + th * (P[j][2] + th * P[j][3])));
    for (int i = 0; i < st->n; i++) {
        double acc = 0.0;
        for (int j = 0; j < NSTAGES; j++) acc += b[j] * st->k[j][i];
        y[i] = st->y0[i] + st->h * acc;
    }
}

/* err^(-1/5): the step-size ratio of a fifth-order error estimate. */
static double step_factor(double err) { return 1.0 / pm_fifth_root(err); }

static int all_finite(const double *v, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

/* One trial step of size h from (t0, y0), k[0] = f(t0, y0) given. Returns
 * the scaled RMS error estimate; y5 the fifth-order solution. */
static double try_step(const OdeSystem *sys, Step *st, double rtol, double atol, double *y5)
{
    double ytmp[SOLVER_MAX_N];
    const int n = sys->n;
    for (int s = 1; s < NSTAGES; s++) {
        for (int i = 0; i < n; i++) {
            double acc = 0.0;
            for (int j = 0; j < s; j++) acc += A[s][j] * st->k[j][i];
            ytmp[i] = st->y0[i] + st->h * acc;
        }
        if (s == NSTAGES - 1) memcpy(y5, ytmp, sizeof(double) * (size_t)n);
        sys->rhs(sys->ctx, st->t0 + C[s] * st->h, ytmp, st->k[s]);
    }
    /* RMS of the scaled errors, scaled by the largest first so that tiny
     * tolerances do not overflow the squares. */
    double r[SOLVER_MAX_N], rmax = 0.0, sum = 0.0;
    for (int i = 0; i < n; i++) {
        double err = 0.0;
        for (int j = 0; j < NSTAGES; j++) err += E[j] * st->k[j][i];
        err *= st->h;
        const double scale = atol + rtol * fmax(fabs(st->y0[i]), fabs(y5[i]));
        r[i] = fabs(err / scale);
        rmax = fmax(rmax, r[i]); /* fmax ignores NaN: checked below */
    }
    if (rmax == 0.0 || !isfinite(rmax)) return rmax;
    for (int i = 0; i < n; i++) {
        if (!isfinite(r[i])) return r[i];
        sum += (r[i] / rmax) * (r[i] / rmax);
    }
    return rmax * sqrt(sum / n);
}

/* Not limited to the communication step: a proposal taken from a tiny
 * first step would be far below what the following steps need. */
static double initial_step(const OdeSystem *sys, double t, const double *y, const double *f, double rtol,
                           double atol)
{
    /* Hairer, Norsett & Wanner, Solving ODEs I, section II.4. */
    const int n = sys->n;
    double d0 = 0.0, d1 = 0.0, d2 = 0.0, y1[SOLVER_MAX_N], f1[SOLVER_MAX_N];
    for (int i = 0; i < n; i++) {
        const double sc = atol + rtol * fabs(y[i]);
        d0 += (y[i] / sc) * (y[i] / sc);
        d1 += (f[i] / sc) * (f[i] / sc);
    }
    d0 = sqrt(d0 / n);
    d1 = sqrt(d1 / n);
    const double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    for (int i = 0; i < n; i++) y1[i] = y[i] + h0 * f[i];
    sys->rhs(sys->ctx, t + h0, y1, f1);
    for (int i = 0; i < n; i++) {
        const double sc = atol + rtol * fabs(y[i]);
        d2 += ((f1[i] - f[i]) / sc) * ((f1[i] - f[i]) / sc);
    }
    d2 = sqrt(d2 / n) / h0;
    const double dmax = fmax(d1, d2);
    const double h1 = dmax <= 1e-15 ? fmax(1e-6, h0 * 1e-3) : pm_fifth_root(0.01 / dmax);
    return fmin(100.0 * h0, h1);
}

/* Earliest theta in (a, b] at which guard gi turns negative, by the
 * Illinois variant of regula falsi; returns the right end of a bracket of
 * width <= tol (in theta), so the guard is negative there. */
static double locate(const OdeSystem *sys, const Step *st, int gi, double a, double ga, double b, double gb,
                     double tol)
{
    double y[SOLVER_MAX_N], g[SOLVER_MAX_GUARDS];
    int side = 0;
    for (int it = 0; it < 200 && b - a > tol; it++) {
        double m = b - gb * (b - a) / (gb - ga);
        if (!(m > a && m < b)) m = 0.5 * (a + b);
        /* keep brackets shrinking from both sides */
        if (b - a > 4.0 * tol) m = fmin(fmax(m, a + 0.5 * tol), b - 0.5 * tol);
        dense(st, m, y);
        sys->guards(sys->ctx, st->t0 + m * st->h, y, g);
        if (g[gi] < 0.0) {
            b = m;
            gb = g[gi];
            if (side == -1) ga *= 0.5;
            side = -1;
        } else {
            a = m;
            ga = g[gi];
            if (side == 1) gb *= 0.5;
            side = 1;
        }
    }
    return b;
}

SolverStatus solver_settle_modes(Solver *s, const OdeSystem *sys)
{
    double g[SOLVER_MAX_GUARDS];
    for (int pass = 0; pass < MAX_SETTLE; pass++) {
        int negative = 0;
        sys->guards(sys->ctx, s->t, s->y, g);
        for (int j = 0; j < sys->ng; j++) negative |= g[j] < 0.0;
        if (!negative) return SOLVER_OK;
        sys->on_switch(sys->ctx, s->t, s->y);
        s->switches++;
    }
    return SOLVER_CHATTERING;
}

SolverStatus solver_advance(Solver *s, const OdeSystem *sys, double t_end, long max_steps)
{
    const int n = sys->n, ng = sys->ng;
    Step st;
    double y5[SOLVER_MAX_N], ys[SOLVER_MAX_N], g[SOLVER_MAX_GUARDS];
    long attempts = 0;
    st.n = n;

    SolverStatus status = solver_settle_modes(s, sys);
    if (status != SOLVER_OK) return status;
    sys->rhs(sys->ctx, s->t, s->y, st.k[0]);
    if (!all_finite(st.k[0], n)) return SOLVER_NOT_FINITE;
    if (!(s->h > 0.0)) s->h = initial_step(sys, s->t, s->y, st.k[0], s->rtol, s->atol);

    while (s->t < t_end) {
        if (attempts++ >= max_steps) return SOLVER_TOO_MANY_STEPS;
        const double remaining = t_end - s->t;
        /* Land exactly on t_end rather than leave a sliver to step over. */
        const int last = s->h >= remaining * (1.0 - 1e-9);
        const double h = last ? remaining : s->h;
        if (!last && h < 16.0 * DBL_EPSILON * fmax(fabs(s->t), 1.0)) return SOLVER_STEP_TOO_SMALL;

        st.t0 = s->t;
        st.h = h;
        memcpy(st.y0, s->y, sizeof(double) * (size_t)n);
        const double err = try_step(sys, &st, s->rtol, s->atol, y5);

        if (!(err <= 1.0)) { /* rejected, or not finite */
            s->rejected++;
            const int finite = all_finite(y5, n) && all_finite(st.k[NSTAGES - 1], n);
            const double factor = isfinite(err) ? fmax(0.2, 0.9 * step_factor(err)) : 0.1;
            s->h = h * factor;
            if (s->h < 16.0 * DBL_EPSILON * fmax(fabs(s->t), 1.0))
                return finite ? SOLVER_STEP_TOO_SMALL : SOLVER_NOT_FINITE;
            continue;
        }
        s->steps++;
        const double factor = err == 0.0 ? 5.0 : fmin(5.0, fmax(0.2, 0.9 * step_factor(err)));
        /* A step shortened to land on t_end says nothing about a longer one. */
        if (!(last && factor >= 1.0 && s->h > h)) s->h = h * factor;

        /* Look for a guard turning negative, first at interior samples. */
        int event = 0;
        double th_prev = 0.0, g_prev[SOLVER_MAX_GUARDS];
        sys->guards(sys->ctx, st.t0, st.y0, g_prev);
        for (int q = 1; q <= GUARD_SAMPLES && !event; q++) {
            const double th = (double)q / GUARD_SAMPLES;
            if (q == GUARD_SAMPLES)
                memcpy(ys, y5, sizeof(double) * (size_t)n);
            else
                dense(&st, th, ys);
            sys->guards(sys->ctx, st.t0 + th * h, ys, g);
            double th_event = 2.0;
            for (int j = 0; j < ng; j++) {
                if (g[j] < 0.0) {
                    const double tol_t = 1e-12 + 8.0 * DBL_EPSILON * fabs(st.t0);
                    const double r = locate(sys, &st, j, th_prev, g_prev[j] < 0.0 ? 0.0 : g_prev[j], th, g[j],
                                            tol_t / h);
                    if (r < th_event) th_event = r;
                }
            }
            if (th_event <= 1.0) {
                event = 1;
                if (th_event < 1.0) {
                    dense(&st, th_event, s->y);
                    s->t = st.t0 + th_event * h;
                } else {
                    memcpy(s->y, y5, sizeof(double) * (size_t)n);
                    s->t = last ? t_end : st.t0 + h;
                }
            }
            th_prev = th;
            memcpy(g_prev, g, sizeof(double) * (size_t)ng);
        }

        if (event) {
            sys->on_switch(sys->ctx, s->t, s->y);
            s->switches++;
            if (attempts++ >= max_steps) return SOLVER_TOO_MANY_STEPS;
            status = solver_settle_modes(s, sys);
            if (status != SOLVER_OK) return status;
            sys->rhs(sys->ctx, s->t, s->y, st.k[0]);
        } else {
            memcpy(s->y, y5, sizeof(double) * (size_t)n);
            s->t = last ? t_end : st.t0 + h;
            memcpy(st.k[0], st.k[NSTAGES - 1], sizeof(double) * (size_t)n); /* first same as last */
        }
        if (!all_finite(s->y, n)) return SOLVER_NOT_FINITE;
        if (s->t < t_end && sys->after_step) {
            const int after = sys->after_step(sys->ctx, event);
            if (after) return after == SOLVER_RETURNED_EARLY ? SOLVER_RETURNED_EARLY : SOLVER_STOPPED;
        }
    }
    return SOLVER_OK;
}

const char *solver_status_text(SolverStatus status)
{
    switch (status) {
    case SOLVER_OK: return "ok";
    case SOLVER_TOO_MANY_STEPS: return "too many internal steps in one communication step (see max_internal_steps)";
    case SOLVER_STEP_TOO_SMALL: return "internal step size fell below the time resolution (tolerance too tight?)";
    case SOLVER_NOT_FINITE: return "the state became NaN or infinite";
    case SOLVER_CHATTERING: return "mode switches did not settle at one instant (chattering)";
    case SOLVER_RETURNED_EARLY: return "returned early at a mode switch";
    case SOLVER_STOPPED: return "stopped by a failed call in intermediate update mode";
    }
    return "unknown solver status";
}
