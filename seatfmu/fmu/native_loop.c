/* The harness's stepping loop in C, for any FMI 2.0 Co-Simulation FMU.
 *
 * It is handed the FMU's own function pointers (from the library the
 * importer loaded) and makes exactly the calls the Python loop makes, in the
 * same order, so that both give bit-identical results: per communication
 * step, fmi2SetReal of the input, fmi2SetRealInputDerivatives of its slope
 * (only when slopes are given), fmi2DoStep, then one getter call per type of
 * output. fmi2Warning continues; any worse status stops the loop and is
 * reported with the step index and the call, so that the caller can raise
 * the same error as its Python path (or retry an fmi2Discard).
 *
 * Plain C99 with no Python headers: loaded with ctypes. The FMI types are
 * spelled out as the FMI 2.0 headers define them (fmi2ValueReference is an
 * unsigned int, fmi2Integer and fmi2Boolean are int, fmi2Status an enum). */
#include <stddef.h>

typedef int (*SetRealFn)(void *, const unsigned int *, size_t, const double *);
typedef int (*SetRealInputDerivativesFn)(void *, const unsigned int *, size_t, const int *, const double *);
typedef int (*DoStepFn)(void *, double, double, int);
typedef int (*GetRealFn)(void *, const unsigned int *, size_t, double *);
typedef int (*GetIntegerFn)(void *, const unsigned int *, size_t, int *);

/* Which call stopped the loop (reported through *failed_call); 7 on: the closed loop's. */
enum { CALL_SET_REAL = 1, CALL_SET_DERIVATIVE, CALL_DO_STEP, CALL_GET_REAL, CALL_GET_INTEGER, CALL_GET_BOOLEAN,
       CALL_GET_SENSORS, CALL_CONTROLLER_GET_REAL, CALL_CONTROLLER_SET_REAL, CALL_SET_COMMANDS,
       CALL_CONTROLLER_DO_STEP };

/* A controller FMU in the loop (seatfmu.fmu.closed_loop), stepped as a Jacobi
 * master does: before the seat's step from t[k], the seat's sensor outputs at
 * t[k] go to the controller's inputs and the controller's outputs at t[k] to
 * the seat's command inputs; after the seat's fmi2DoStep, the controller's. */
typedef struct {
    void *component;
    GetRealFn get_real;
    SetRealFn set_real;
    DoStepFn do_step;
    const unsigned int *vr_sensor_seat, *vr_sensor_controller;
    size_t n_sensor;
    const unsigned int *vr_command_controller, *vr_command_seat;
    size_t n_command;
    double *sensor, *command; /* n_sensor and n_command values of work space */
    double *record;           /* NULL, or n_steps x n_command: each step's commands, to repeat a step */
} Controller;

/* Where a watchdog looks (seatfmu.fmu.watchdog.Beat, the same layout): the
 * call in progress and its time, written before each call, and a count that
 * grows with every call. NULL: no watchdog. */
typedef struct {
    volatile unsigned long long count;
    volatile int call;
    volatile double t;
} Beat;

#define BEAT(c, time) do { if (beat) { beat->call = (c); beat->t = (time); beat->count++; } } while (0)

#if defined(_WIN32)
#define EXPORT __declspec(dllexport)
#else
#define EXPORT __attribute__((visibility("default")))
#endif

/* Runs n_steps communication steps from t[0]: on [t[k], t[k+1]) the input
 * value reference vr_in gets a[k] (and slope[k] when slope is not NULL).
 * After step k the outputs go to row k of out_real (n_steps x n_real),
 * out_int (n_steps x n_int) and out_bool (n_steps x n_bool). Returns the
 * worst status seen (0 ok, 1 warning, or the status that stopped the loop);
 * on a stop, *failed_step is the step index and *failed_call the CALL_*.
 * beat: see Beat (NULL for none). */
/* one call of the closed loop at time ``time``: a status worse than fmi2Warning stops the step as ``which`` */
#define CALL(expr, which, time)                                                                             \
    if (!call) {                                                                                            \
        BEAT(which, time);                                                                                  \
        if ((status = (expr)) > 1) call = (which);                                                          \
        else if (status > worst) worst = status;                                                            \
    }

static int loop(void *component, SetRealFn set_real, SetRealInputDerivativesFn set_derivative,
                DoStepFn do_step, GetRealFn get_real, GetIntegerFn get_integer,
                GetIntegerFn get_boolean, unsigned int vr_in, const double *t, const double *a,
                const double *slope, size_t n_steps, const unsigned int *vr_real, size_t n_real,
                double *out_real, const unsigned int *vr_int, size_t n_int, int *out_int,
                const unsigned int *vr_bool, size_t n_bool, int *out_bool, const Controller *c,
                size_t *failed_step, int *failed_call, Beat *beat)
{
    const int order = 1;
    int worst = 0;
    for (size_t k = 0; k < n_steps; k++) {
        int call = 0, status = 0;
        if (c) {
            CALL(get_real(component, c->vr_sensor_seat, c->n_sensor, c->sensor), CALL_GET_SENSORS, t[k])
            CALL(c->get_real(c->component, c->vr_command_controller, c->n_command, c->command),
                 CALL_CONTROLLER_GET_REAL, t[k])
            CALL(c->set_real(c->component, c->vr_sensor_controller, c->n_sensor, c->sensor), CALL_CONTROLLER_SET_REAL,
                 t[k])
            CALL(set_real(component, c->vr_command_seat, c->n_command, c->command), CALL_SET_COMMANDS, t[k])
            /* copied by hand: the loop needs nothing of libc (memcpy would bind GLIBC_2.14) */
            if (!call && c->record)
                for (size_t i = 0; i < c->n_command; i++) c->record[k * c->n_command + i] = c->command[i];
        }
        CALL(set_real(component, &vr_in, 1, &a[k]), CALL_SET_REAL, t[k])
        if (!call && slope) {
            BEAT(CALL_SET_DERIVATIVE, t[k]);
            if ((status = set_derivative(component, &vr_in, 1, &order, &slope[k])) > 1) call = CALL_SET_DERIVATIVE;
            else if (status > worst) worst = status;
        }
        if (!call) {
            /* noSetFMUStatePriorToCurrentPoint = fmi2True, as the Python loop passes */
            BEAT(CALL_DO_STEP, t[k]);
            if ((status = do_step(component, t[k], t[k + 1] - t[k], 1)) > 1) call = CALL_DO_STEP;
            else if (status > worst) worst = status;
        }
        if (c) CALL(c->do_step(c->component, t[k], t[k + 1] - t[k], 1), CALL_CONTROLLER_DO_STEP, t[k])
        if (!call && n_real) {
            BEAT(CALL_GET_REAL, t[k + 1]);
            if ((status = get_real(component, vr_real, n_real, out_real + k * n_real)) > 1) call = CALL_GET_REAL;
            else if (status > worst) worst = status;
        }
        if (!call && n_int) {
            BEAT(CALL_GET_INTEGER, t[k + 1]);
            if ((status = get_integer(component, vr_int, n_int, out_int + k * n_int)) > 1) call = CALL_GET_INTEGER;
            else if (status > worst) worst = status;
        }
        if (!call && n_bool) {
            BEAT(CALL_GET_BOOLEAN, t[k + 1]);
            if ((status = get_boolean(component, vr_bool, n_bool, out_bool + k * n_bool)) > 1)
                call = CALL_GET_BOOLEAN;
            else if (status > worst) worst = status;
        }
        if (call) {
            *failed_step = k;
            *failed_call = call;
            return status;
        }
    }
    return worst;
}

EXPORT int seat_native_loop(void *component, SetRealFn set_real, SetRealInputDerivativesFn set_derivative,
                            DoStepFn do_step, GetRealFn get_real, GetIntegerFn get_integer,
                            GetIntegerFn get_boolean, unsigned int vr_in, const double *t, const double *a,
                            const double *slope, size_t n_steps, const unsigned int *vr_real, size_t n_real,
                            double *out_real, const unsigned int *vr_int, size_t n_int, int *out_int,
                            const unsigned int *vr_bool, size_t n_bool, int *out_bool, size_t *failed_step,
                            int *failed_call, Beat *beat)
{
    return loop(component, set_real, set_derivative, do_step, get_real, get_integer, get_boolean, vr_in, t, a,
                slope, n_steps, vr_real, n_real, out_real, vr_int, n_int, out_int, vr_bool, n_bool, out_bool, NULL,
                failed_step, failed_call, beat);
}

/* seat_native_loop with the controller ``c`` in the loop (see Controller). */
EXPORT int seat_closed_loop(void *component, SetRealFn set_real, SetRealInputDerivativesFn set_derivative,
                            DoStepFn do_step, GetRealFn get_real, GetIntegerFn get_integer,
                            GetIntegerFn get_boolean, unsigned int vr_in, const double *t, const double *a,
                            const double *slope, size_t n_steps, const unsigned int *vr_real, size_t n_real,
                            double *out_real, const unsigned int *vr_int, size_t n_int, int *out_int,
                            const unsigned int *vr_bool, size_t n_bool, int *out_bool, const Controller *c,
                            size_t *failed_step, int *failed_call, Beat *beat)
{
    return loop(component, set_real, set_derivative, do_step, get_real, get_integer, get_boolean, vr_in, t, a,
                slope, n_steps, vr_real, n_real, out_real, vr_int, n_int, out_int, vr_bool, n_bool, out_bool, c,
                failed_step, failed_call, beat);
}
