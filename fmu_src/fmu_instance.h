/* The FMU instance and the instance services that both FMI API files
 * (fmi2_cosim.c, fmi3_cosim.c) call: lifecycle, logging, the experiment,
 * the step, variable access (fmu_vars.c) and the FMU state (fmu_state.c).
 * Nothing here names an FMI version: the API files check the call against
 * the state masks of fmu_states.h and forward. */
#ifndef SEAT_FMU_INSTANCE_H
#define SEAT_FMU_INSTANCE_H

#include <stddef.h>
#include <stdint.h>

#include "model.h"
#include "solver.h"
#include "variables.h"

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility push(hidden)
#define PRINTF_LIKE(f, a) __attribute__((format(printf, f, a)))
#else
#define PRINTF_LIKE(f, a)
#endif

/* The status codes of FMI 2.0 and 3.0, which have the same values. */
typedef enum { FMU_OK = 0, FMU_WARNING = 1, FMU_DISCARD = 2, FMU_ERROR = 3, FMU_FATAL = 4 } FmuStatus;

/* Co-simulation states, one bit each so that every function can state
 * where it is allowed as one mask (fmu_states.h). FMI 3.0's step mode is
 * ST_STEP and its discarded step ST_STEP_FAILED. */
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
    ST_STEP_FAILED = 1 << 6,
    /* FMI 3.0 intermediate update mode: inside fmi3DoStep, in the importer's
     * intermediateUpdate callback (never saved in an FMU state) */
    ST_INTERMEDIATE = 1 << 7
};
#define ST_ANY_BUT_FATAL (ST_INSTANTIATED | ST_INIT | ST_STEP | ST_TERMINATED | ST_ERROR | ST_STEP_FAILED)
#define ST_READABLE (ST_INIT | ST_STEP | ST_TERMINATED | ST_ERROR | ST_STEP_FAILED)

enum { CMD_DAMPER = 0, CMD_FORCE, N_COMMANDS };
extern const char *const COMMAND_NAMES[N_COMMANDS];

typedef struct StateBlob StateBlob;
typedef struct Instance Instance;

/* The importer's callbacks, adapted by the API file that created the
 * instance: the message goes to the importer's logger with its own types. */
typedef void (*FmuLogAdapter)(const Instance *inst, FmuStatus status, const char *category, const char *message);

struct Instance {
    /* the importer's callbacks as the API file received them; only the
     * API file's adapter calls the logger, with its real type */
    void *env;
    void (*importer_logger)(void);
    FmuLogAdapter log_adapter;
    void *(*alloc)(size_t n, size_t size); /* NULL: calloc */
    void (*release)(void *p);              /* NULL: free */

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
    /* the command inputs as last set (damper_command, actuator_force: the
     * inputs after a_floor in the model description, build_fmu.py's
     * input_slot 2 and 3); held over each step */
    double command_in[N_COMMANDS];
    double v_floor;        /* floor velocity at solver.t, from 0 at the start */
    int command_saturated; /* steps whose command saturated */
    double t_start, t_stop;
    int stop_defined;
    double importer_rtol; /* the experiment's tolerance, 0 if none */
    StateBlob *states;    /* FMU states allocated by this instance */

    /* FMI 3.0: the rate of a_floor is an input (a_floor_rate) that holds
     * until set again, not a derivative for the next step only */
    int rate_is_input;
    /* FMI 3.0: end fmi3DoStep early at the start of each stop impact */
    int early_return_allowed;
    /* FMI 3.0 intermediate update: the importer's callback, called through
     * the API file's adapter at each internal point of a step */
    void (*importer_intermediate)(void);
    void (*intermediate_adapter)(const Instance *inst, double t);
    int impact_started; /* set by a switch into a stop during the current step */
};

void fmu_log(Instance *inst, FmuStatus status, int category, const char *fmt, ...) PRINTF_LIKE(4, 5);
/* Logs the error, moves the instance to the error state, returns FMU_ERROR. */
FmuStatus fmu_fail(Instance *inst, const char *fmt, ...) PRINTF_LIKE(2, 3);
/* Every function that takes an instance starts here: NULL if the pointer
 * is not a live instance (fmu_registry.h: a dead one is never read) or the
 * call is not allowed in its state. */
Instance *fmu_check(void *c, const char *function, int allowed);
#define CHECK_NAMED(c, function, allowed, error)            \
    Instance *inst = fmu_check((c), (function), (allowed)); \
    if (!inst) return (error)

void *fmu_alloc(const Instance *inst, size_t n);
void fmu_free(const Instance *inst, void *p);

/* A new instance at the start values, in the instantiated state, with the
 * callbacks of ``proto`` (env, logger, adapter, memory); NULL if out of
 * memory (nothing is left allocated). */
Instance *fmu_instantiate(const Instance *proto, const char *name, int logging_on);
/* Frees a live instance (a stale or foreign pointer is ignored); first
 * ``release`` frees what other files keep for it (the API files pass
 * fmu_free_states), so that this file calls none of them. */
void fmu_free_instance(Instance *inst, void (*release)(Instance *inst));

FmuStatus fmu_set_debug_logging(Instance *inst, const char *function, int logging_on, size_t n,
                                const char *const categories[]);
FmuStatus fmu_setup_experiment(Instance *inst, const char *function, int tolerance_defined, double tolerance,
                               double start, int stop_defined, double stop);
FmuStatus fmu_enter_initialization(Instance *inst);
FmuStatus fmu_exit_initialization(Instance *inst);
FmuStatus fmu_terminate(Instance *inst);
FmuStatus fmu_reset(Instance *inst);
/* The input's first time derivative over the next step (FMI 2.0). */
FmuStatus fmu_set_input_derivatives(Instance *inst, const char *function, const unsigned int vr[], size_t nvr,
                                    const int order[], const double value[]);
/* One communication step from t_c over h. With inst->early_return_allowed
 * it may end at the start of a stop impact: *early = 1 and the instance's
 * time is then the contact time. FMU_DISCARD: the integrator gave up, the
 * instance is in ST_STEP_FAILED at the step's start. */
FmuStatus fmu_do_step(Instance *inst, const char *function, double t_c, double h, int *early);

double fmu_effective_rtol(const Instance *inst);
/* Everything that must hold before stepping: parameters, solver settings
 * and the experiment. Also applied to a restored FMU state. */
int fmu_check_settings(const Instance *inst, char *msg, size_t len);

/* Outputs from the current state (during initialisation: of the initial
 * state with the parameters as set so far). */
void fmu_outputs(const Instance *inst, ModelOutputs *o);

/* Variable access (fmu_vars.c); Booleans are written and read as
 * ``bool_size`` bytes (an int in FMI 2.0, a bool in FMI 3.0). */
enum { VT_REAL, VT_INTEGER, VT_BOOLEAN };
/* (fmu_values.c) */
FmuStatus fmu_get_values(Instance *inst, const char *function, int type, const unsigned int vr[], size_t nvr,
                         void *value, size_t bool_size);
FmuStatus fmu_set_values(Instance *inst, const char *function, int type, const unsigned int vr[], size_t nvr,
                         const void *value, size_t bool_size);
/* Whether vr is an output (FMI 3.0: the variables intermediate update mode updates). */
int fmu_is_output(unsigned int vr);

/* The FMU state (fmu_state.c); a state is a handle the registry knows. */
FmuStatus fmu_get_state(Instance *inst, const char *function, void **state);
FmuStatus fmu_set_state(Instance *inst, const char *function, const void *state);
FmuStatus fmu_free_state(Instance *inst, const char *function, void **state);
FmuStatus fmu_serialized_state_size(Instance *inst, const char *function, const void *state, size_t *size);
FmuStatus fmu_serialize_state(Instance *inst, const char *function, const void *state, unsigned char *buf,
                              size_t size);
FmuStatus fmu_deserialize_state(Instance *inst, const char *function, const unsigned char *buf, size_t size,
                                void **state);
/* Frees the FMU states the importer left. */
void fmu_free_states(Instance *inst);

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility pop
#endif

#endif
