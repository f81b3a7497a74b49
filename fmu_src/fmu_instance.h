/* The FMU instance, shared by the FMI 2.0 state machine (fmi2_cosim.c),
 * variable access (fmu_vars.c) and the FMU state (fmu_state.c). */
#ifndef SEAT_FMU_INSTANCE_H
#define SEAT_FMU_INSTANCE_H

#include <stddef.h>
#include <stdint.h>

#include "fmi2Functions.h"
#include "model.h"
#include "solver.h"
#include "variables.h"

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility push(hidden)
#define PRINTF_LIKE(f, a) __attribute__((format(printf, f, a)))
#else
#define PRINTF_LIKE(f, a)
#endif

/* FMI 2.0 co-simulation states, one bit each so that every function can
 * state where it is allowed as one mask. */
enum {
    ST_INSTANTIATED = 1 << 0,
    ST_INIT = 1 << 1,
    ST_STEP = 1 << 2, /* stepComplete; doStep is synchronous, so never in progress */
    ST_TERMINATED = 1 << 3,
    ST_ERROR = 1 << 4,
    ST_FATAL = 1 << 5,
    /* stepFailed: fmi2DoStep returned fmi2Discard; the instance holds the
     * state at the failed step's start, to be read, restored to a saved
     * FMU state, reset or terminated. (The values of the bits are part of
     * the serialised FMU state: never renumber.) */
    ST_STEP_FAILED = 1 << 6
};
#define ST_ANY_BUT_FATAL (ST_INSTANTIATED | ST_INIT | ST_STEP | ST_TERMINATED | ST_ERROR | ST_STEP_FAILED)
#define ST_READABLE (ST_INIT | ST_STEP | ST_TERMINATED | ST_ERROR | ST_STEP_FAILED)

typedef struct StateBlob StateBlob;

typedef struct {
    fmi2CallbackFunctions cb;
    char *name;
    int state;
    int logging_at_instantiate;
    int log_on[N_LOG_CATEGORIES];

    ModelContext mc; /* parameters, modes, and the input over the current step */
    Solver solver;

    double u;     /* a_floor as last set */
    double du;    /* its time derivative, if set since the last doStep */
    int du_set;
    double u_out; /* input the outputs use: the set value, or after a step its left limit */
    double t_start, t_stop;
    int stop_defined;
    double importer_rtol; /* fmi2SetupExperiment's tolerance, 0 if none */
    StateBlob *states;    /* FMU states allocated by this instance */
} Instance;

void fmu_log(Instance *inst, fmi2Status status, int category, const char *fmt, ...) PRINTF_LIKE(4, 5);
/* Logs the error, moves the instance to the error state, returns fmi2Error. */
fmi2Status fmu_fail(Instance *inst, const char *fmt, ...) PRINTF_LIKE(2, 3);
/* Every function that takes an instance starts here: NULL if the pointer
 * is not a live instance (fmu_registry.h: a dead one is never read) or the
 * call is not allowed in its state. */
Instance *fmu_check(fmi2Component c, const char *function, int allowed);
#define CHECK_NAMED(c, function, allowed)                    \
    Instance *inst = fmu_check((c), (function), (allowed));  \
    if (!inst) return fmi2Error
#define CHECK(c, allowed) CHECK_NAMED(c, __func__, allowed)

void *fmu_alloc(const fmi2CallbackFunctions *cb, size_t n);
void fmu_free(const fmi2CallbackFunctions *cb, void *p);

double fmu_effective_rtol(const Instance *inst);
/* Everything that must hold before stepping: parameters, solver settings
 * and the experiment. Also applied to a restored FMU state. */
int fmu_check_settings(const Instance *inst, char *msg, size_t len);

/* Outputs from the current state (during initialisation: of the initial
 * state with the parameters as set so far). */
void fmu_outputs(const Instance *inst, ModelOutputs *o);

/* Frees the FMU states the importer left (fmu_state.c). */
void fmu_free_states(Instance *inst);

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility pop
#endif

#endif
