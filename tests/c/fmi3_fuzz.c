/* Random call sequences against the FMI 3.0 Co-Simulation API of the
 * SeatSuspension FMU's shared library, checked against a model of the FMI
 * 3.0 state machine (restricted to the states this FMU can be in: no event
 * mode, no clocks, no configuration mode), and meant to run under
 * AddressSanitizer/UBSan and valgrind (tests/c/test_fmi3_fuzz.py builds both).
 *
 *   fmi3_fuzz LIBRARY TOKEN SEQUENCES CALLS [SEED]
 *
 * Every call's status is checked:
 * - a call not allowed in the current state returns fmi3Error, logs
 *   "<function> is not allowed in state ..." and moves to the error state;
 * - an allowed call with a bad argument (unknown or wrongly typed value
 *   reference, wrong number of values, NULL, non-finite time or step, wrong
 *   communication point, a corrupted serialised state) returns fmi3Error
 *   with a logged message;
 * - an allowed call with good arguments returns fmi3OK or fmi3Warning (a step
 *   may also return fmi3Discard: the discarded-step state);
 * - after a step, lastSuccessfulTime is the step's end, or with early return
 *   a time inside it, and fmi3GetFloat64(time) agrees;
 * - fmi3Reset always leads back to a working instance;
 * - with an intermediate update callback (half the sequences), a random
 *   call inside it: reading an output works, anything else (a parameter,
 *   setting the input, a nested step, fmi3Reset, fmi3GetFMUState,
 *   fmi3FreeInstance) is refused and the step returns fmi3Error.
 * Calls on a NULL or freed instance return fmi3Error without reading it.
 * Exit code 0 when every check held; the first failure is printed. */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

/* The value references used, from the FMU's modelDescription.xml: the
 * test compiles this with -DVR_<name>=... for each. */
#if !defined(VR_A_FLOOR) || !defined(VR_A_SEAT) || !defined(VR_TRAVEL) || !defined(VR_STOP_IMPACTS) ||         \
    !defined(VR_FRICTION_LOCKED) || !defined(VR_M0) || !defined(VR_DRIVER) || !defined(VR_MAX_INTERNAL_STEPS) || \
    !defined(VR_TIME)
#error "compile with -DVR_<name>=<value reference> for every variable used (tests/c/test_fmi3_fuzz.py does)"
#endif

enum { S_INST, S_INIT, S_STEP, S_FAILED, S_TERM, S_ERR, N_STATES };
static const char *const STATE_NAMES[] = {"instantiated", "initialization mode", "step mode", "step discarded",
                                          "terminated", "error"};
#define B(s) (1 << (s))
#define ANY (B(S_INST) | B(S_INIT) | B(S_STEP) | B(S_FAILED) | B(S_TERM) | B(S_ERR))
#define READABLE (B(S_INIT) | B(S_STEP) | B(S_FAILED) | B(S_TERM) | B(S_ERR))

static struct {
#define F(name) fmi3##name##TYPE *name
    F(InstantiateCoSimulation);
    F(FreeInstance);
    F(SetDebugLogging);
    F(EnterInitializationMode);
    F(ExitInitializationMode);
    F(Terminate);
    F(Reset);
    F(GetFloat64);
    F(GetInt32);
    F(GetBoolean);
    F(SetFloat64);
    F(SetInt32);
    F(GetFloat32);
    F(SetString);
    F(GetFMUState);
    F(SetFMUState);
    F(FreeFMUState);
    F(SerializedFMUStateSize);
    F(SerializeFMUState);
    F(DeserializeFMUState);
    F(DoStep);
    F(EnterEventMode);
    F(EnterStepMode);
    F(GetOutputDerivatives);
    F(GetDirectionalDerivative);
#undef F
} api;

static uint64_t rng = 88172645463325252ull;
static uint64_t next(void)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return rng;
}
static int pick(int n) { return (int)(next() % (uint64_t)n); }
static double uniform(double lo, double hi) { return lo + (hi - lo) * (double)(next() >> 11) / 9007199254740992.0; }

static char last_message[600];
static int messages;
static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message)
{
    (void)env, (void)status, (void)category;
    snprintf(last_message, sizeof last_message, "%s", message ? message : "(null)");
    messages++;
}

static const char *TOKEN;
static long calls, sequence, discards, early_returns, restores, corrupt_refused;
static const char *current = "";

#define FAIL(...)                                                                                            \
    do {                                                                                                     \
        printf("FAIL (sequence %ld, call %ld, %s): ", sequence, calls, current);                           \
        printf(__VA_ARGS__);                                                                                 \
        printf("\n  last message: %s\n", last_message);                                                     \
        exit(1);                                                                                             \
    } while (0)

/* The intermediate update callback: at each internal point of a step it
 * makes one random call, allowed there (reading outputs) or not (reading a
 * parameter, setting the input, a nested fmi3DoStep, fmi3Reset,
 * fmi3GetFMUState, fmi3FreeInstance); a refused one must fail the step. */
static fmi3Instance iu_instance;
static int iu_calls, iu_refused, iu_wrong;
static long iu_total, iu_refused_total;
static void intermediate(fmi3InstanceEnvironment env, fmi3Float64 t, fmi3Boolean set_requested,
                         fmi3Boolean get_allowed, fmi3Boolean finished, fmi3Boolean can_return,
                         fmi3Boolean *early_requested, fmi3Float64 *early_time)
{
    (void)env, (void)t, (void)early_requested, (void)early_time;
    iu_calls++, iu_total++;
    if (set_requested || !get_allowed || !finished || can_return) iu_wrong = 1;
    if (iu_refused) return; /* the step is failing already */
    const fmi3ValueReference out = VR_A_SEAT, param = VR_M0, in = VR_A_FLOOR;
    fmi3Float64 x = 0.0;
    fmi3FMUState s = NULL;
    fmi3Boolean b;
    fmi3Status st = fmi3OK;
    int allowed_call = 0;
    switch (pick(40)) {
    case 0: st = api.GetFloat64(iu_instance, &param, 1, &x, 1); break;
    case 1: st = api.SetFloat64(iu_instance, &in, 1, &x, 1); break;
    case 2: st = api.DoStep(iu_instance, 0.0, 1e-3, fmi3True, &b, &b, &b, &x); break;
    case 3: st = api.Reset(iu_instance); break;
    case 4: st = api.GetFMUState(iu_instance, &s); break;
    case 5: api.FreeInstance(iu_instance); st = fmi3Error; break; /* refused: it returns nothing */
    default: st = api.GetFloat64(iu_instance, &out, 1, &x, 1), allowed_call = 1;
    }
    if (allowed_call && st != fmi3OK) iu_wrong = 2;
    if (!allowed_call) {
        if (st != fmi3Error || s) iu_wrong = 3;
        iu_refused = 1, iu_refused_total++;
    }
}

typedef struct {
    fmi3Instance c;
    int state;
    double t;     /* the FMU time the model expects */
    int u_bad;    /* a non-finite input is set: the next step must fail */
    int early;    /* instantiated with earlyReturnAllowed */
    int iu;       /* with an intermediate update callback */
    fmi3FMUState saved[3];
    int saved_state[3]; /* the model state each saved one restores; -1 none */
    double saved_t[3];
    int saved_u_bad[3];
} Model;

/* An allowed call returned: check it against what its arguments deserve. */
static void judge(Model *m, const char *name, fmi3Status st, int good)
{
    current = name;
    if (good) {
        if (st != fmi3OK && st != fmi3Warning) FAIL("%s with good arguments returned %d", name, (int)st);
    } else {
        if (st != fmi3Error) FAIL("%s with a bad argument returned %d, not fmi3Error", name, (int)st);
        if (!last_message[0]) FAIL("%s refused without a message", name);
        m->state = S_ERR;
    }
}

static int allowed(const Model *m, int mask) { return (mask & B(m->state)) != 0; }

static void refused(Model *m, const char *name, fmi3Status st)
{
    current = name;
    if (st != fmi3Error) FAIL("%s in state %s returned %d, not fmi3Error", name, STATE_NAMES[m->state], (int)st);
    if (!strstr(last_message, "is not allowed in state"))
        FAIL("%s refused in state %s without saying why", name, STATE_NAMES[m->state]);
    m->state = S_ERR;
}

#define CALL(m, name, mask, good, expr)                                                                      \
    do {                                                                                                     \
        last_message[0] = '\0';                                                                              \
        calls++;                                                                                             \
        const fmi3Status st_ = (expr);                                                                       \
        if (allowed((m), (mask)))                                                                            \
            judge((m), name, st_, (good));                                                                   \
        else                                                                                                 \
            refused((m), name, st_);                                                                         \
    } while (0)

static void instantiate(Model *m)
{
    m->early = pick(2);
    m->iu = pick(2);
    m->c = api.InstantiateCoSimulation("fuzz", TOKEN, NULL, fmi3False, pick(2) ? fmi3True : fmi3False, fmi3False,
                                       m->early ? fmi3True : fmi3False, NULL, 0, NULL, logger,
                                       m->iu ? intermediate : NULL);
    if (!m->c) FAIL("fmi3InstantiateCoSimulation failed");
    iu_instance = m->c;
    m->state = S_INST;
    m->t = 0.0;
    m->u_bad = 0;
    for (int i = 0; i < 3; i++) m->saved[i] = NULL, m->saved_state[i] = -1;
}

static double odd_double(void)
{
    static const double odd[] = {0.0, -0.0, 1e-300, -1.0, 1e300, INFINITY, -INFINITY, NAN, 5e-324};
    return odd[pick((int)(sizeof odd / sizeof odd[0]))];
}

static void step(Model *m)
{
    const int kind = pick(10);
    double tc = m->t, h = pick(2) ? 1e-3 : uniform(1e-4, 0.05);
    int good = 1;
    if (kind == 0) tc = m->t + 0.5, good = 0;        /* wrong communication point */
    if (kind == 1) h = pick(2) ? -1e-3 : NAN, good = 0; /* not a step */
    if (m->u_bad) good = 0;
    fmi3Boolean event = fmi3True, terminate = fmi3True, early = fmi3True;
    fmi3Float64 last = -1.0;
    const int null_out = kind == 2;
    if (null_out) good = 0;
    last_message[0] = '\0';
    calls++;
    iu_calls = iu_refused = iu_wrong = 0;
    const fmi3Status st = api.DoStep(m->c, tc, h, fmi3True, null_out ? NULL : &event, &terminate, &early, &last);
    current = "fmi3DoStep";
    if (iu_wrong) FAIL("intermediate update: wrong flags or an unexpected status (case %d)", iu_wrong);
    if (iu_calls && (!m->iu || !good || !(B(S_STEP) & B(m->state))))
        FAIL("intermediate update called though the step was not run or no callback was given");
    if (iu_refused) {
        if (st != fmi3Error) FAIL("a call refused in intermediate update mode, but fmi3DoStep returned %d", (int)st);
        m->state = S_ERR;
        return;
    }
    if (!(B(S_STEP) & B(m->state))) {
        refused(m, "fmi3DoStep", st);
        return;
    }
    if (!good) {
        if (st != fmi3Error)
            FAIL("fmi3DoStep(%.17g, %.17g) at FMU time %.17g (input %s, outputs %s) returned %d, not fmi3Error", tc,
                 h, m->t, m->u_bad ? "not finite" : "finite", null_out ? "NULL" : "given", (int)st);
        judge(m, "fmi3DoStep", st, 0);
        return;
    }
    if (st == fmi3Discard) {
        if (last != m->t) FAIL("discarded step: lastSuccessfulTime %.17g is not the step's start %.17g", last, m->t);
        m->state = S_FAILED;
        discards++;
        return;
    }
    judge(m, "fmi3DoStep", st, 1);
    if (event || terminate) FAIL("fmi3DoStep: eventHandlingNeeded or terminateSimulation set");
    if (early) {
        if (!m->early) FAIL("fmi3DoStep returned early though the importer did not allow it");
        if (!(last > m->t && last < tc + h)) FAIL("early return at %.17g outside (%.17g, %.17g)", last, m->t, tc + h);
        m->t = last;
        early_returns++;
    } else {
        if (last != tc + h) FAIL("lastSuccessfulTime %.17g is not the step's end %.17g", last, tc + h);
        m->t = last;
    }
    const fmi3ValueReference vr = VR_TIME;
    fmi3Float64 now = -1.0;
    if (api.GetFloat64(m->c, &vr, 1, &now, 1) != fmi3OK || now != m->t)
        FAIL("fmi3GetFloat64(time) = %.17g, expected %.17g", now, m->t);
}

static void fmu_state_call(Model *m)
{
    const int slot = pick(3), kind = pick(6);
    if (kind <= 1) { /* get (into a new or the existing one) */
        /* a state saved in the discarded-step state is the step's start, in step mode */
        const int saved_as = m->state == S_FAILED ? S_STEP : m->state;
        CALL(m, "fmi3GetFMUState", ANY, 1, api.GetFMUState(m->c, &m->saved[slot]));
        m->saved_state[slot] = saved_as;
        m->saved_t[slot] = m->t;
        m->saved_u_bad[slot] = m->u_bad;
    } else if (kind == 2 && m->saved[slot]) { /* restore: wherever the state was saved, it comes back */
        CALL(m, "fmi3SetFMUState", ANY, 1, api.SetFMUState(m->c, m->saved[slot]));
        m->state = m->saved_state[slot];
        m->t = m->saved_t[slot];
        m->u_bad = m->saved_u_bad[slot];
        restores++;
    } else if (kind == 3 && m->saved[slot]) { /* free */
        CALL(m, "fmi3FreeFMUState", ANY, 1, api.FreeFMUState(m->c, &m->saved[slot]));
        if (m->saved[slot] == NULL) m->saved_state[slot] = -1;
    } else if (kind >= 4 && m->saved[slot]) { /* serialise, maybe corrupt, deserialise */
        size_t size = 0;
        CALL(m, "fmi3SerializedFMUStateSize", ANY, 1, api.SerializedFMUStateSize(m->c, m->saved[slot], &size));
        if (m->state == S_ERR && size == 0) return;
        unsigned char *buf = malloc(size);
        if (!buf) FAIL("out of memory");
        CALL(m, "fmi3SerializeFMUState", ANY, 1, api.SerializeFMUState(m->c, m->saved[slot], buf, size));
        const int corrupt = kind == 5;
        size_t n = size;
        if (corrupt) {
            if (pick(2))
                buf[pick((int)size)] ^= (unsigned char)(1 + pick(255));
            else
                n = (size_t)pick((int)size);
        }
        fmi3FMUState copy = NULL;
        CALL(m, "fmi3DeserializeFMUState", ANY, !corrupt, api.DeserializeFMUState(m->c, buf, n, &copy));
        if (copy) api.FreeFMUState(m->c, &copy);
        corrupt_refused += corrupt;
        free(buf);
    }
}

static void one_call(Model *m)
{
    const fmi3ValueReference in = VR_A_FLOOR, out[] = {VR_A_SEAT, VR_TRAVEL}, ints[] = {VR_STOP_IMPACTS},
                             bools[] = {VR_FRICTION_LOCKED}, m0 = VR_M0, driver = VR_DRIVER,
                             max_steps = VR_MAX_INTERNAL_STEPS;
    fmi3Float64 r[2];
    fmi3Int32 i32[1];
    fmi3Boolean b[1];
    switch (pick(30)) {
    case 24:
    case 25:
    case 26:
    case 27:
    case 28:
    case 29: /* (re)start a simulation, each call checked as any other */
        if (m->state != S_INST) {
            CALL(m, "fmi3Reset", ANY, 1, api.Reset(m->c));
            m->state = S_INST, m->t = 0.0, m->u_bad = 0;
        }
        {
            const double start = uniform(-1.0, 1.0), u = uniform(-10.0, 10.0);
            CALL(m, "fmi3SetFloat64(a_floor)", B(S_INST), 1, api.SetFloat64(m->c, &in, 1, &u, 1));
            m->u_bad = 0;
            CALL(m, "fmi3EnterInitializationMode", B(S_INST), 1,
                 api.EnterInitializationMode(m->c, fmi3False, 0.0, start, fmi3False, 0.0));
            m->state = S_INIT, m->t = start;
            CALL(m, "fmi3ExitInitializationMode", B(S_INIT), 1, api.ExitInitializationMode(m->c));
            m->state = S_STEP;
        }
        break;
    case 0:
    case 1:
    case 2:
    case 3:
    case 4:
    case 5:
        step(m);
        break;
    case 6: {
        const int bad = pick(6) == 0;
        const double u = bad ? odd_double() : uniform(-15.0, 15.0);
        const int was_allowed = allowed(m, B(S_INST) | B(S_INIT) | B(S_STEP));
        CALL(m, "fmi3SetFloat64(a_floor)", B(S_INST) | B(S_INIT) | B(S_STEP), 1, api.SetFloat64(m->c, &in, 1, &u, 1));
        if (was_allowed) m->u_bad = !isfinite(u); /* stored as given; the next step refuses a non-finite one */
        break;
    }
    case 7: /* a parameter: settable only before initialisation ends */
    {
        const double v = uniform(40.0, 90.0);
        const int settable = m->state == S_INST || m->state == S_INIT;
        CALL(m, "fmi3SetFloat64(m0)", B(S_INST) | B(S_INIT) | B(S_STEP), settable,
             api.SetFloat64(m->c, &m0, 1, &v, 1));
        break;
    }
    case 8: { /* the driver model, or an internal-step budget small enough for a step to be discarded */
        const int budget = pick(2);
        const fmi3Int32 d = budget ? 1 + pick(3) : 1 + pick(3);
        const int settable = m->state == S_INST || m->state == S_INIT;
        CALL(m, budget ? "fmi3SetInt32(max_internal_steps)" : "fmi3SetInt32(driver)",
             B(S_INST) | B(S_INIT) | B(S_STEP), settable,
             api.SetInt32(m->c, budget ? &max_steps : &driver, 1, &d, 1));
        break;
    }
    case 9:
        CALL(m, "fmi3GetFloat64", READABLE, 1, api.GetFloat64(m->c, out, 2, r, 2));
        break;
    case 10:
        CALL(m, "fmi3GetInt32", READABLE, 1, api.GetInt32(m->c, ints, 1, i32, 1));
        CALL(m, "fmi3GetBoolean", READABLE, 1, api.GetBoolean(m->c, bools, 1, b, 1));
        break;
    case 11: { /* bad variable access: wrong type, unknown, count mismatch, a Float32 */
        const fmi3ValueReference unknown = 12345;
        switch (pick(4)) {
        case 0: CALL(m, "fmi3GetInt32(a_seat)", READABLE, 0, api.GetInt32(m->c, out, 1, i32, 1)); break;
        case 1: CALL(m, "fmi3GetFloat64(unknown)", READABLE, 0, api.GetFloat64(m->c, &unknown, 1, r, 1)); break;
        case 2: CALL(m, "fmi3GetFloat64(nValues)", READABLE, 0, api.GetFloat64(m->c, out, 2, r, 1)); break;
        default: {
            float f = 0.0f;
            CALL(m, "fmi3GetFloat32", READABLE, 0, api.GetFloat32(m->c, &in, 1, &f, 1));
        }
        }
        break;
    }
    case 12: {
        const int kind = pick(4);
        /* (a huge finite start time is a valid experiment whose steps fall below the time
         * resolution: not drawn; the non-finite ones must be refused) */
        static const double not_finite[] = {NAN, INFINITY, -INFINITY};
        const double start = kind == 0 ? not_finite[pick(3)] : uniform(-5.0, 5.0);
        const int good = isfinite(start);
        CALL(m, "fmi3EnterInitializationMode", B(S_INST), good,
             api.EnterInitializationMode(m->c, fmi3False, 0.0, start, fmi3False, 0.0));
        if (m->state == S_INST) m->state = S_INIT, m->t = start;
        break;
    }
    case 13:
    case 14: {
        const int before = m->state;
        CALL(m, "fmi3ExitInitializationMode", B(S_INIT), !m->u_bad, api.ExitInitializationMode(m->c));
        if (before == S_INIT && m->state == S_INIT) m->state = S_STEP;
        break;
    }
    case 15:
        CALL(m, "fmi3Terminate", B(S_STEP) | B(S_FAILED), 1, api.Terminate(m->c));
        if (m->state == S_STEP || m->state == S_FAILED) m->state = S_TERM;
        break;
    case 16:
        if (pick(3) == 0 || m->state == S_ERR || m->state == S_TERM) {
            CALL(m, "fmi3Reset", ANY, 1, api.Reset(m->c));
            m->state = S_INST, m->t = 0.0, m->u_bad = 0;
        }
        break;
    case 17:
    case 18:
    case 19:
        fmu_state_call(m);
        break;
    case 20: /* never allowed: no event mode */
        last_message[0] = '\0';
        calls++;
        if (api.EnterEventMode(m->c) != fmi3Error || api.EnterStepMode(m->c) != fmi3Error)
            FAIL("fmi3EnterEventMode / fmi3EnterStepMode not refused");
        m->state = S_ERR;
        break;
    case 21: {
        const char *cats[] = {pick(2) ? "logEvents" : "noSuchCategory"};
        const int good = strcmp(cats[0], "logEvents") == 0;
        CALL(m, "fmi3SetDebugLogging", ANY, good, api.SetDebugLogging(m->c, fmi3True, 1, cats));
        break;
    }
    case 22: {
        const fmi3Int32 order = 1;
        CALL(m, "fmi3GetOutputDerivatives", B(S_STEP) | B(S_FAILED) | B(S_TERM) | B(S_ERR), 0,
             api.GetOutputDerivatives(m->c, out, 1, &order, r, 1));
        break;
    }
    default: /* NULL and freed handles */
        calls++;
        if (api.DoStep(NULL, 0.0, 1e-3, fmi3True, b, b, b, r) != fmi3Error || api.Reset(NULL) != fmi3Error)
            FAIL("a call on a NULL instance was not refused");
        if (pick(8) == 0) {
            for (int i = 0; i < 3; i++)
                if (m->saved[i]) api.FreeFMUState(m->c, &m->saved[i]);
            fmi3Instance dead = m->c;
            api.FreeInstance(m->c);
            if (api.Reset(dead) != fmi3Error || api.Terminate(dead) != fmi3Error)
                FAIL("a call on a freed instance was not refused");
            api.FreeInstance(dead); /* twice: ignored */
            instantiate(m);
        }
    }
}

int main(int argc, char **argv)
{
    if (argc < 5) {
        fprintf(stderr, "usage: %s LIBRARY TOKEN SEQUENCES CALLS [SEED]\n", argv[0]);
        return 2;
    }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "cannot load %s: %s\n", argv[1], dlerror());
        return 2;
    }
#define LOAD(name)                                                                                           \
    do {                                                                                                     \
        *(void **)(&api.name) = dlsym(lib, "fmi3" #name);                                                    \
        if (!api.name) {                                                                                     \
            fprintf(stderr, "missing fmi3" #name "\n");                                                       \
            return 2;                                                                                        \
        }                                                                                                    \
    } while (0)
    LOAD(InstantiateCoSimulation); LOAD(FreeInstance); LOAD(SetDebugLogging); LOAD(EnterInitializationMode);
    LOAD(ExitInitializationMode); LOAD(Terminate); LOAD(Reset); LOAD(GetFloat64); LOAD(GetInt32); LOAD(GetBoolean);
    LOAD(SetFloat64); LOAD(SetInt32); LOAD(GetFloat32); LOAD(SetString); LOAD(GetFMUState); LOAD(SetFMUState);
    LOAD(FreeFMUState); LOAD(SerializedFMUStateSize); LOAD(SerializeFMUState); LOAD(DeserializeFMUState);
    LOAD(DoStep); LOAD(EnterEventMode); LOAD(EnterStepMode); LOAD(GetOutputDerivatives);
    LOAD(GetDirectionalDerivative);
    TOKEN = argv[2];
    const long n_sequences = atol(argv[3]), n_calls = atol(argv[4]);
    if (argc > 5) rng ^= (uint64_t)atoll(argv[5]) * 0x9E3779B97F4A7C15ull;
    /* refused instantiations */
    if (api.InstantiateCoSimulation("x", "{wrong}", NULL, 0, 0, 0, 0, NULL, 0, NULL, logger, NULL) ||
        api.InstantiateCoSimulation("x", TOKEN, NULL, 0, 0, fmi3True, 0, NULL, 0, NULL, logger, NULL) ||
        api.InstantiateCoSimulation("", TOKEN, NULL, 0, 0, 0, 0, NULL, 0, NULL, NULL, NULL))
        FAIL("a bad instantiation gave an instance");
    long steps_done = 0;
    for (sequence = 0; sequence < n_sequences; sequence++) {
        Model m;
        instantiate(&m);
        for (long k = 0; k < n_calls; k++) {
            one_call(&m);
            if (m.state == S_STEP) steps_done++;
        }
        for (int i = 0; i < 3; i++)
            if (m.saved[i] && pick(2)) api.FreeFMUState(m.c, &m.saved[i]); /* the rest: fmi3FreeInstance's */
        api.FreeInstance(m.c);
    }
    printf("fmi3_fuzz: %ld sequences, %ld calls (%ld in step mode; %ld steps discarded, %ld early returns, %ld "
           "states restored, %ld corrupted states refused, %ld intermediate updates, %ld calls refused in them), "
           "%d messages: all as the model expects\n",
           n_sequences, calls, steps_done, discards, early_returns, restores, corrupt_refused, iu_total,
           iu_refused_total, messages);
    dlclose(lib);
    return 0;
}
