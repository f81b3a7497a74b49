/* Shared by the files of the C driver (fmi_driver*.c): the loaded FMI API,
 * checks and reporting, the importer's callbacks, instances, and helpers to
 * reach a state and run the reference trajectory.
 *
 * What the driver knows of the FMU's interface comes from
 * fmi_driver_generated.h, written by gen_header.py from the FMU's
 * modelDescription.xml and tests/fmi2_states.json (see the Makefile): the
 * GUID, the log categories, VR_<name> for every variable, the outputs and the
 * FMI state table. Of the FMU's own sources only fmi2Functions.h is used. */
#ifndef FMI_DRIVER_H
#define FMI_DRIVER_H

#include <pthread.h>
#include <stddef.h>
#include <stdint.h>

#include "fmi2Functions.h"
#include "fmi_driver_generated.h"

/* ---- the FMI 2.0 co-simulation API, loaded with dlsym ------------------- */

typedef struct {
#define X(name, fmi_mask, fmu_mask) fmi2##name##TYPE *name;
    FMI2_FUNCTIONS(X)
#undef X
} Api;

extern Api api;
int load_api(const char *path);
void unload_api(void);

/* ---- the FMI state table (tests/fmi2_states.json) ----------------------- */

/* instantiated, initialization mode, stepComplete, stepFailed (fmi2DoStep
 * returned fmi2Discard), terminated, error: the order of the JSON's states */
enum { ST_I, ST_N, ST_S, ST_F, ST_T, ST_E };
extern const char *const STATE_NAMES[FMI2_N_STATES];

typedef struct {
    const char *name; /* "fmi2DoStep" */
    int fmi_mask;     /* states FMI 2.0 allows it in (bit k = state k), -1: no instance */
    int fmu_mask;     /* states this FMU accepts it in */
} Fmi2Function;
extern const Fmi2Function FMI2_TABLE[];
extern const int N_FMI2_FUNCTIONS;
const Fmi2Function *fmi2_function(const char *name); /* NULL if not in the table */

/* ---- checks and reporting ---------------------------------------------- */

extern const char *g_scenario;
extern int g_failed_checks; /* in the current scenario */
extern int g_quick;         /* --quick: fewer steps in the long loops */
extern int g_verbose;

void check_failed(const char *file, int line, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
void info(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;
#define FAILED(...) check_failed(__FILE__, __LINE__, __VA_ARGS__)

#define EXPECT(cond, ...)                  \
    do {                                   \
        if (!(cond)) FAILED(__VA_ARGS__);  \
    } while (0)

const char *status_name(fmi2Status s);
double now_seconds(void);

/* ---- the importer's callbacks ------------------------------------------- */

typedef struct {
    pthread_mutex_t lock;    /* the FMU may log from several threads (threads scenario) */
    const char *expect_name; /* instanceName every message must carry, or NULL */
    int count[6];            /* messages by status */
    int empty;               /* messages with an empty text */
    int bad_category;        /* categories not declared in modelDescription.xml */
    int bad_name;            /* wrong or missing instance name */
    int bad_status;          /* status out of range */
    int error_not_in_error_category;
    char last[1024];       /* the last message, formatted */
    char last_error[1024]; /* the last fmi2Error message, formatted */
} LogStats;

extern LogStats g_log_orphan; /* for messages that come without an environment */
void log_stats_init(LogStats *ls, const char *expect_name);
void logger(fmi2ComponentEnvironment env, fmi2String instanceName, fmi2Status status, fmi2String category,
            fmi2String message, ...);

/* Counting allocator: every block the FMU takes must come back, and an
 * allocation can be made to fail on purpose. */
void *cb_allocate(size_t nobj, size_t size);
void cb_free(void *p);
long live_blocks(void);
void fail_allocation_after(long n); /* -1 never fail; 0 fail the next one; n: after n more */

/* ---- one instance as the importer holds it ------------------------------- */

typedef struct {
    fmi2Component c;
    fmi2CallbackFunctions cb;
    LogStats log;
    char name[64];
} Inst;

extern const char *g_resource_uri;
int inst_new(Inst *in, const char *name, fmi2Boolean logging);
void inst_free(Inst *in);
void check_log_hygiene(const Inst *in); /* text, declared category, instance name */

/* A call that must fail with fmi2Error and log a non-empty reason. */
#define EXPECT_ERROR(in, call, what)                                                                        \
    do {                                                                                                    \
        const int before_ = (in)->log.count[fmi2Error];                                                     \
        const int empty_before_ = (in)->log.empty;                                                          \
        const fmi2Status s_ = (call);                                                                       \
        EXPECT(s_ == fmi2Error, "%s: expected fmi2Error, got %s", (what), status_name(s_));                 \
        EXPECT((in)->log.count[fmi2Error] > before_, "%s: returned %s without logging an error", (what),    \
               status_name(s_));                                                                            \
        EXPECT((in)->log.empty == empty_before_, "%s: logged an empty message", (what));                    \
    } while (0)

/* After fmi2DoStep from t_start returned fmi2Discard: the reason was logged
 * with that status (more than discards0 such messages), and the instance
 * says it is back at the step's start. */
void expect_discarded(Inst *in, double t_start, int discards0, const char *what);

#define EXPECT_OK(call, what)                                                                               \
    do {                                                                                                    \
        const fmi2Status s_ = (call);                                                                       \
        EXPECT(s_ == fmi2OK, "%s: expected fmi2OK, got %s", (what), status_name(s_));                       \
    } while (0)

/* ---- the model's outputs (ModelStructure order) ---------------------------- */

#define N_OUT MD_N_OUTPUTS
typedef struct {
    const char *name;
    fmi2ValueReference vr;
    char type; /* 'R', 'I', 'B' */
    int feedthrough; /* ModelStructure declares it dependent on an input */
} Output;
extern const Output OUTPUTS[N_OUT];
int output_index(const char *name); /* its place in read_outputs' vector; -1 if there is none */
void init_outputs(void);            /* once, before any read_outputs */
/* All outputs as doubles, in OUTPUTS order; the worst status of the getters. */
fmi2Status read_outputs(fmi2Component c, double *out);
int all_finite(const double *v, int n);

extern const fmi2ValueReference VR_INPUT;
fmi2Status set_input(fmi2Component c, double a);
fmi2Status set_int(fmi2Component c, fmi2ValueReference vr, int value);
fmi2Status set_real(fmi2Component c, fmi2ValueReference vr, double value);
fmi2Status set_driver(fmi2Component c, int driver); /* with a body model's frame mass */
fmi2Status initialize(fmi2Component c, double t0);  /* setup, enter and exit initialization mode */
/* From instantiated to the state; 0 if it failed. stepFailed: with a stiff
 * seat and a small internal-step budget (set before initialization), a
 * long step after the first one is discarded, at t = STEP_FAILED_AT. */
int bring_to(Inst *in, int state);
#define STEP_FAILED_AT 1e-3

/* The shaker's sine a = amp sin(2 pi f t) at the communication points. */
double sine_at(int k, double dt, double amp, double freq);
/* Steps k0 .. k0+n-1 of the sine run; out (n * N_OUT doubles) may be NULL.
 * Returns the number of steps that went through with fmi2OK. */
int run_sine(fmi2Component c, int k0, int n, double dt, double amp, double freq, double *out);

/* The reference trajectory every recovered or reset instance must reproduce. */
#define REF_STEPS 300
#define REF_DT 1e-3
#define REF_AMP 6.0
#define REF_FREQ 3.0
extern double g_ref[REF_STEPS * N_OUT];
int compute_reference(void);
/* From the instantiated state: a full run that must match the reference bit for bit. */
int matches_reference(fmi2Component c, const char *what);

/* ---- serialised FMU states ------------------------------------------------- */

uint64_t fnv1a64(const unsigned char *p, size_t n);
void put_le(unsigned char *p, uint64_t v, int nbytes);
uint32_t get_le32(const unsigned char *p);
void put_field(unsigned char *blob, size_t offset, int is_int, double value);
/* Re-seal an edited blob (its last 8 bytes are FNV-1a 64 of the rest) so that
 * only the edit, not the checksum, can be the reason it is refused. */
void reseal(unsigned char *blob, size_t n);
int seal_matches(const unsigned char *blob, size_t n);
/* The offset of a value in the serialised state, found by configuring two
 * fresh instances with a and with b (configure gets arg and the value); -1
 * if it has no place of its own. locate_parameter: of a parameter. */
typedef void (*Configure)(fmi2Component c, const void *arg, double value);
long locate_field(Configure configure, const void *arg, int is_int, double a, double b);
long locate_parameter(fmi2ValueReference vr, int is_int, double a, double b);

/* ---- the scenarios, one group per file ------------------------------------ */

void scenario_normal(void);      /* fmi_driver_lifecycle.c */
void scenario_states(void);
void scenario_reset(void);
void scenario_nulls(void);       /* fmi_driver_arguments.c */
void scenario_inputs(void);
void scenario_steps(void);
void scenario_extremes(void);
void scenario_fmustate(void);    /* fmi_driver_fmustate.c */
void scenario_feedthrough(void); /* fmi_driver_feedthrough.c */
void scenario_alloc(void);       /* fmi_driver_instances.c */
void scenario_many(void);
void scenario_threads(void);

#endif
