/* Lifecycle and the state machine: the normal call sequence, every FMI
 * function in every state against tests/fmi2_states.json, and fmi2Reset. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi_driver.h"

/* ---- scenario: the normal sequence --------------------------------------- */

void scenario_normal(void)
{
    EXPECT(strcmp(api.GetTypesPlatform(), fmi2TypesPlatform) == 0, "fmi2GetTypesPlatform() = %s",
           api.GetTypesPlatform());
    EXPECT(strcmp(api.GetVersion(), fmi2Version) == 0, "fmi2GetVersion() = %s", api.GetVersion());

    /* Twice: quiet, then with every log category on (exercises the FMU's
     * formatting of events and solver statistics), once with input
     * derivatives supplied. */
    for (int pass = 0; pass < 3; pass++) {
        Inst in;
        const fmi2Boolean logging = pass == 1 ? fmi2True : fmi2False;
        if (!inst_new(&in, pass == 1 ? "normal-logging" : "normal", logging)) {
            FAILED("fmi2Instantiate returned NULL");
            continue;
        }
        EXPECT_OK(api.SetDebugLogging(in.c, logging, 0, NULL), "fmi2SetDebugLogging");
        EXPECT_OK(api.SetupExperiment(in.c, fmi2True, 1e-6, 0.0, fmi2True, 2.0), "fmi2SetupExperiment");
        EXPECT_OK(api.EnterInitializationMode(in.c), "fmi2EnterInitializationMode");
        EXPECT_OK(set_input(in.c, 0.0), "fmi2SetReal(a_floor) in initialization mode");
        double out[N_OUT];
        EXPECT(read_outputs(in.c, out) == fmi2OK && all_finite(out, N_OUT), "outputs in initialization mode");
        EXPECT_OK(api.ExitInitializationMode(in.c), "fmi2ExitInitializationMode");

        const double dt = 1e-3, amp = 8.0, freq = 2.0;
        const int n = 2000;
        int bad_status = 0, not_finite = 0;
        double peak = 0.0;
        const int i_seat = output_index("a_seat");
        for (int k = 0; k < n; k++) {
            const double t = k * dt;
            if (set_input(in.c, sine_at(k, dt, amp, freq)) != fmi2OK) bad_status++;
            if (pass == 2) {
                const fmi2Integer order = 1;
                const fmi2Real du = amp * 2.0 * 3.14159265358979323846 * freq *
                                    cos(2.0 * 3.14159265358979323846 * freq * t);
                if (api.SetRealInputDerivatives(in.c, &VR_INPUT, 1, &order, &du) != fmi2OK) bad_status++;
            }
            if (api.DoStep(in.c, t, dt, fmi2True) != fmi2OK) {
                bad_status++;
                break;
            }
            if (read_outputs(in.c, out) != fmi2OK) bad_status++;
            if (!all_finite(out, N_OUT)) not_finite++;
            if (fabs(out[i_seat]) > peak) peak = fabs(out[i_seat]);
        }
        EXPECT(bad_status == 0, "pass %d: %d calls did not return fmi2OK", pass, bad_status);
        EXPECT(not_finite == 0, "pass %d: outputs not finite at %d steps", pass, not_finite);
        EXPECT(peak > 0.0 && peak < 1e3, "pass %d: peak |a_seat| = %g m/s2 is implausible", pass, peak);
        fmi2Real t_last = -1.0;
        EXPECT_OK(api.GetRealStatus(in.c, fmi2LastSuccessfulTime, &t_last), "fmi2GetRealStatus");
        EXPECT(fabs(t_last - 2.0) < 1e-9, "fmi2LastSuccessfulTime = %.17g, expected 2", t_last);
        fmi2Boolean terminated = fmi2True;
        EXPECT_OK(api.GetBooleanStatus(in.c, fmi2Terminated, &terminated), "fmi2GetBooleanStatus");
        EXPECT(terminated == fmi2False, "fmi2Terminated is true");
        EXPECT_OK(api.Terminate(in.c), "fmi2Terminate");
        EXPECT(read_outputs(in.c, out) == fmi2OK && all_finite(out, N_OUT), "outputs after fmi2Terminate");
        check_log_hygiene(&in);
        EXPECT(in.log.count[fmi2Error] == 0, "pass %d: %d errors logged in a normal run: %s", pass,
               in.log.count[fmi2Error], in.log.last_error);
        if (pass == 1)
            EXPECT(in.log.count[fmi2OK] > n, "with logging on only %d messages were logged", in.log.count[fmi2OK]);
        if (pass == 0) info("2 s sine %g m/s2 at %g Hz, 1 ms steps: peak |a_seat| = %.4g m/s2", amp, freq, peak);
        inst_free(&in);
    }
}

/* ---- scenario: every function in every state, against the state table ---- */

/* One call of each FMI function with arguments that are valid wherever the
 * state allows the function, so that only the state can make it fail. */
typedef enum {
    P_SET_DEBUG_LOGGING, P_SETUP, P_ENTER_INIT, P_EXIT_INIT, P_TERMINATE, P_RESET, P_GET_REAL, P_GET_INTEGER,
    P_GET_BOOLEAN, P_GET_STRING, P_SET_REAL, P_SET_INTEGER, P_SET_BOOLEAN, P_SET_STRING, P_GET_FMU_STATE,
    P_SET_FMU_STATE, P_FREE_FMU_STATE, P_SERIALIZED_SIZE, P_SERIALIZE, P_DESERIALIZE, P_DIRECTIONAL_DER,
    P_SET_INPUT_DER, P_GET_OUTPUT_DER, P_DO_STEP, P_CANCEL_STEP, P_GET_STATUS, P_GET_REAL_STATUS,
    P_GET_INTEGER_STATUS, P_GET_BOOLEAN_STATUS, P_GET_STRING_STATUS, N_PROBES
} Probe;

static const struct {
    const char *function; /* as in the state table */
    const char *what;
    fmi2Status allowed; /* the answer where the state allows the call */
} PROBES[N_PROBES] = {
    [P_SET_DEBUG_LOGGING] = {"fmi2SetDebugLogging", "fmi2SetDebugLogging(off, all)", fmi2OK},
    [P_SETUP] = {"fmi2SetupExperiment", "fmi2SetupExperiment", fmi2OK},
    [P_ENTER_INIT] = {"fmi2EnterInitializationMode", "fmi2EnterInitializationMode", fmi2OK},
    [P_EXIT_INIT] = {"fmi2ExitInitializationMode", "fmi2ExitInitializationMode", fmi2OK},
    [P_TERMINATE] = {"fmi2Terminate", "fmi2Terminate", fmi2OK},
    [P_RESET] = {"fmi2Reset", "fmi2Reset", fmi2OK},
    [P_GET_REAL] = {"fmi2GetReal", "fmi2GetReal(a_seat)", fmi2OK},
    [P_GET_INTEGER] = {"fmi2GetInteger", "fmi2GetInteger(stop_contact)", fmi2OK},
    [P_GET_BOOLEAN] = {"fmi2GetBoolean", "fmi2GetBoolean(friction_locked)", fmi2OK},
    [P_GET_STRING] = {"fmi2GetString", "fmi2GetString(nvr = 0)", fmi2OK},
    [P_SET_REAL] = {"fmi2SetReal", "fmi2SetReal(a_floor)", fmi2OK},
    [P_SET_INTEGER] = {"fmi2SetInteger", "fmi2SetInteger(nvr = 0)", fmi2OK},
    [P_SET_BOOLEAN] = {"fmi2SetBoolean", "fmi2SetBoolean(nvr = 0)", fmi2OK},
    [P_SET_STRING] = {"fmi2SetString", "fmi2SetString(nvr = 0)", fmi2OK},
    [P_GET_FMU_STATE] = {"fmi2GetFMUstate", "fmi2GetFMUstate", fmi2OK},
    [P_SET_FMU_STATE] = {"fmi2SetFMUstate", "fmi2SetFMUstate(a state from instantiated)", fmi2OK},
    [P_FREE_FMU_STATE] = {"fmi2FreeFMUstate", "fmi2FreeFMUstate", fmi2OK},
    [P_SERIALIZED_SIZE] = {"fmi2SerializedFMUstateSize", "fmi2SerializedFMUstateSize", fmi2OK},
    [P_SERIALIZE] = {"fmi2SerializeFMUstate", "fmi2SerializeFMUstate", fmi2OK},
    [P_DESERIALIZE] = {"fmi2DeSerializeFMUstate", "fmi2DeSerializeFMUstate", fmi2OK},
    [P_DIRECTIONAL_DER] = {"fmi2GetDirectionalDerivative", "fmi2GetDirectionalDerivative(a_seat, a_floor)", fmi2OK},
    [P_SET_INPUT_DER] = {"fmi2SetRealInputDerivatives", "fmi2SetRealInputDerivatives(a_floor, 1)", fmi2OK},
    [P_GET_OUTPUT_DER] = {"fmi2GetRealOutputDerivatives", "fmi2GetRealOutputDerivatives(nvr = 0)", fmi2OK},
    [P_DO_STEP] = {"fmi2DoStep", "fmi2DoStep(at the FMU time, 1 ms)", fmi2OK},
    [P_CANCEL_STEP] = {"fmi2CancelStep", "fmi2CancelStep", fmi2OK},
    /* no asynchronous step: only the last successful time and 'terminated' have an answer */
    [P_GET_STATUS] = {"fmi2GetStatus", "fmi2GetStatus(fmi2DoStepStatus)", fmi2Discard},
    [P_GET_REAL_STATUS] = {"fmi2GetRealStatus", "fmi2GetRealStatus(fmi2LastSuccessfulTime)", fmi2OK},
    [P_GET_INTEGER_STATUS] = {"fmi2GetIntegerStatus", "fmi2GetIntegerStatus(fmi2DoStepStatus)", fmi2Discard},
    [P_GET_BOOLEAN_STATUS] = {"fmi2GetBooleanStatus", "fmi2GetBooleanStatus(fmi2Terminated)", fmi2OK},
    [P_GET_STRING_STATUS] = {"fmi2GetStringStatus", "fmi2GetStringStatus(fmi2PendingStatus)", fmi2Discard},
};

/* What the FMU-state probes work on, made in the instantiated state before
 * the instance is brought to the state under test. */
typedef struct {
    fmi2FMUstate fs; /* the instance's own, from fmi2GetFMUstate */
    unsigned char *blob;
    size_t size;
} Prepared;

static fmi2Status probe(Inst *in, Probe p, double t, Prepared *prep)
{
    fmi2Component c = in->c;
    fmi2Real r[2] = {0};
    fmi2Integer i[2] = {0};
    fmi2Boolean b[2] = {0};
    fmi2String s[2] = {NULL, NULL};
    const fmi2ValueReference vr_seat = VR_a_seat, vr_contact = VR_stop_contact, vr_locked = VR_friction_locked;
    const fmi2Integer order = 1;
    switch (p) {
    case P_SET_DEBUG_LOGGING: return api.SetDebugLogging(c, fmi2False, 0, NULL);
    case P_SETUP: return api.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
    case P_ENTER_INIT: return api.EnterInitializationMode(c);
    case P_EXIT_INIT: return api.ExitInitializationMode(c);
    case P_TERMINATE: return api.Terminate(c);
    case P_RESET: return api.Reset(c);
    case P_GET_REAL: return api.GetReal(c, &vr_seat, 1, r);
    case P_GET_INTEGER: return api.GetInteger(c, &vr_contact, 1, i);
    case P_GET_BOOLEAN: return api.GetBoolean(c, &vr_locked, 1, b);
    case P_GET_STRING: return api.GetString(c, NULL, 0, s);
    case P_SET_REAL: return set_input(c, 0.5);
    case P_SET_INTEGER: return api.SetInteger(c, NULL, 0, i);
    case P_SET_BOOLEAN: return api.SetBoolean(c, NULL, 0, b);
    case P_SET_STRING: return api.SetString(c, NULL, 0, s);
    case P_GET_FMU_STATE: {
        fmi2FMUstate fs = NULL;
        const fmi2Status st = api.GetFMUstate(c, &fs);
        if (fs) api.FreeFMUstate(c, &fs); /* (allowed wherever GetFMUstate is) */
        return st;
    }
    case P_SET_FMU_STATE: return api.SetFMUstate(c, prep->fs);
    case P_FREE_FMU_STATE: return api.FreeFMUstate(c, &prep->fs);
    case P_SERIALIZED_SIZE: {
        size_t size = 0;
        return api.SerializedFMUstateSize(c, prep->fs, &size);
    }
    case P_SERIALIZE: return api.SerializeFMUstate(c, prep->fs, (fmi2Byte *)prep->blob, prep->size);
    case P_DESERIALIZE: {
        fmi2FMUstate fs = NULL;
        const fmi2Status st = api.DeSerializeFMUstate(c, (const fmi2Byte *)prep->blob, prep->size, &fs);
        if (fs) api.FreeFMUstate(c, &fs);
        return st;
    }
    case P_DIRECTIONAL_DER: r[1] = 1.0; return api.GetDirectionalDerivative(c, &vr_seat, 1, &VR_INPUT, 1, r + 1, r);
    case P_SET_INPUT_DER: r[0] = 1.0; return api.SetRealInputDerivatives(c, &VR_INPUT, 1, &order, r);
    case P_GET_OUTPUT_DER: return api.GetRealOutputDerivatives(c, NULL, 0, NULL, NULL);
    case P_DO_STEP: return api.DoStep(c, t, 1e-3, fmi2True);
    case P_CANCEL_STEP: return api.CancelStep(c);
    case P_GET_STATUS: {
        fmi2Status v = fmi2OK;
        return api.GetStatus(c, fmi2DoStepStatus, &v);
    }
    case P_GET_REAL_STATUS: return api.GetRealStatus(c, fmi2LastSuccessfulTime, r);
    case P_GET_INTEGER_STATUS: return api.GetIntegerStatus(c, fmi2DoStepStatus, i);
    case P_GET_BOOLEAN_STATUS: return api.GetBooleanStatus(c, fmi2Terminated, b);
    case P_GET_STRING_STATUS: return api.GetStringStatus(c, fmi2PendingStatus, s);
    case N_PROBES: break;
    }
    return fmi2Fatal;
}

/* Every function of the table with an instance has a probe (fmi2FreeInstance
 * is checked on its own), and every probe a row of the table. */
static int probes_cover_the_table(void)
{
    int ok = 1;
    for (int k = 0; k < N_FMI2_FUNCTIONS; k++) {
        if (FMI2_TABLE[k].fmi_mask < 0 || strcmp(FMI2_TABLE[k].name, "fmi2FreeInstance") == 0) continue;
        int found = 0;
        for (int p = 0; p < N_PROBES; p++) found |= strcmp(PROBES[p].function, FMI2_TABLE[k].name) == 0;
        if (!found) FAILED("the state table's %s has no probe in scenario_states", FMI2_TABLE[k].name), ok = 0;
    }
    for (int p = 0; p < N_PROBES; p++)
        if (!fmi2_function(PROBES[p].function)) FAILED("%s is not in the state table", PROBES[p].function), ok = 0;
    return ok;
}

/* A refused call: fmi2Error with a reason, and the instance in the error state. */
static void expect_refused_in_state(Inst *in, Probe p, int state, double t, Prepared *prep, int k)
{
    char what[200];
    snprintf(what, sizeof what, "%s in state %s", PROBES[p].what, STATE_NAMES[state]);
    EXPECT_ERROR(in, probe(in, p, t, prep), what);
    /* The FMU accepts the function somewhere: then the refusal names the state. */
    char needle[96];
    snprintf(needle, sizeof needle, "%s is not allowed in state", PROBES[p].function);
    if (fmi2_function(PROBES[p].function)->fmu_mask != 0)
        EXPECT(strstr(in->log.last_error, needle) != NULL, "%s: the message does not say so: %s", what,
               in->log.last_error);
    char w2[320];
    snprintf(w2, sizeof w2, "fmi2DoStep after the refused %s", what);
    EXPECT_ERROR(in, api.DoStep(in->c, 1e-3, 1e-3, fmi2True), w2);
    EXPECT_OK(api.Reset(in->c), "fmi2Reset after an error");
    /* Reset must give exactly a fresh instance; checked fully for some cases. */
    if (k % 8 == 0) {
        snprintf(w2, sizeof w2, "run after fmi2Reset following the refused %s", what);
        matches_reference(in->c, w2);
        api.Reset(in->c);
    }
}

/* fmi2FreeInstance wherever the table allows it: nothing leaks. */
static void free_instance_in_every_state(void)
{
    const int mask = fmi2_function("fmi2FreeInstance")->fmu_mask;
    for (int state = ST_I; state <= ST_E; state++) {
        if (!(mask & 1 << state)) continue;
        const long blocks0 = live_blocks();
        Inst in;
        if (!inst_new(&in, "free", fmi2False)) {
            FAILED("fmi2Instantiate returned NULL");
            return;
        }
        EXPECT(bring_to(&in, state), "could not reach state %s", STATE_NAMES[state]);
        fmi2FMUstate fs = NULL; /* left for fmi2FreeInstance to free */
        if (fmi2_function("fmi2GetFMUstate")->fmu_mask & 1 << state) api.GetFMUstate(in.c, &fs);
        inst_free(&in);
        EXPECT(live_blocks() == blocks0, "fmi2FreeInstance in state %s left %ld blocks", STATE_NAMES[state],
               live_blocks() - blocks0);
    }
}

void scenario_states(void)
{
    if (!probes_cover_the_table()) return;
    Inst in;
    if (!inst_new(&in, "states", fmi2False)) {
        FAILED("fmi2Instantiate returned NULL");
        return;
    }
    Prepared prep = {NULL, NULL, 0};
    EXPECT_OK(api.GetFMUstate(in.c, &prep.fs), "fmi2GetFMUstate");
    EXPECT_OK(api.SerializedFMUstateSize(in.c, prep.fs, &prep.size), "fmi2SerializedFMUstateSize");
    prep.blob = calloc(1, prep.size);
    if (!prep.blob) {
        FAILED("out of memory");
        inst_free(&in);
        return;
    }
    EXPECT_OK(api.SerializeFMUstate(in.c, prep.fs, (fmi2Byte *)prep.blob, prep.size), "fmi2SerializeFMUstate");
    int refused = 0, accepted = 0;
    for (int p = 0; p < N_PROBES; p++) {
        const int mask = fmi2_function(PROBES[p].function)->fmu_mask;
        for (int state = ST_I; state <= ST_E; state++) {
            if (!prep.fs) EXPECT_OK(api.GetFMUstate(in.c, &prep.fs), "fmi2GetFMUstate (instantiated)");
            if (!bring_to(&in, state)) {
                FAILED("%s in state %s: could not reach the state", PROBES[p].what, STATE_NAMES[state]);
                api.Reset(in.c);
                continue;
            }
            /* at the FMU's own time, so that only the state can be the reason */
            const double t = state == ST_I || state == ST_N ? 0.0 : STEP_FAILED_AT;
            if (mask & 1 << state) {
                char what[200];
                snprintf(what, sizeof what, "%s in state %s", PROBES[p].what, STATE_NAMES[state]);
                const int errors0 = in.log.count[fmi2Error];
                const fmi2Status st = probe(&in, p, t, &prep);
                /* after a discarded step fmi2DoStepStatus has an answer (fmi2Discard) */
                const fmi2Status expected = p == P_GET_STATUS && state == ST_F ? fmi2OK : PROBES[p].allowed;
                EXPECT(st == expected, "%s: expected %s, got %s (%s)", what, status_name(expected), status_name(st),
                       in.log.count[fmi2Error] > errors0 ? in.log.last_error : "no error logged");
                accepted++;
            } else {
                expect_refused_in_state(&in, p, state, t, &prep, refused++);
            }
            EXPECT_OK(api.Reset(in.c), "fmi2Reset");
        }
    }
    info("%d calls refused and %d accepted as tests/fmi2_states.json says", refused, accepted);
    if (prep.fs) EXPECT_OK(api.FreeFMUstate(in.c, &prep.fs), "fmi2FreeFMUstate");
    free(prep.blob);
    free_instance_in_every_state();

    /* A discarded step: the instance stays at the step's start (the last
     * successful time, the outputs there), says why, and continues from a
     * state saved before the step. */
    {
        fmi2FMUstate fs = NULL;
        double before[N_OUT], after[N_OUT];
        fmi2Real t_last = -1.0;
        fmi2Status kind = fmi2OK;
        /* as bring_to(ST_F), with the state saved before the long step */
        EXPECT_OK(set_real(in.c, VR_m0, 1e-3), "m0");
        EXPECT_OK(set_real(in.c, VR_Kc, 1e9), "Kc");
        EXPECT_OK(set_int(in.c, VR_max_internal_steps, 2000), "max_internal_steps");
        EXPECT_OK(initialize(in.c, 0.0), "initialize");
        EXPECT_OK(set_input(in.c, 1.0), "a_floor");
        EXPECT_OK(api.DoStep(in.c, 0.0, STEP_FAILED_AT, fmi2True), "the first 1 ms step of the stiff seat");
        EXPECT(read_outputs(in.c, before) == fmi2OK, "outputs before the long step");
        EXPECT_OK(api.GetFMUstate(in.c, &fs), "fmi2GetFMUstate before the long step");
        const int discards0 = in.log.count[fmi2Discard];
        const fmi2Status st = api.DoStep(in.c, STEP_FAILED_AT, 1.0, fmi2True);
        EXPECT(st == fmi2Discard, "a 1 s step over a budget of 2000 internal steps: %s", status_name(st));
        EXPECT(in.log.count[fmi2Discard] > discards0, "fmi2Discard without a logged reason");
        EXPECT(strstr(in.log.last, "too many internal steps") != NULL, "the reason is not the budget: %s",
               in.log.last);
        EXPECT_OK(api.GetRealStatus(in.c, fmi2LastSuccessfulTime, &t_last), "fmi2GetRealStatus in stepFailed");
        EXPECT(t_last == STEP_FAILED_AT, "fmi2LastSuccessfulTime = %.17g after the discarded step, expected %g",
               t_last, STEP_FAILED_AT);
        EXPECT_OK(api.GetStatus(in.c, fmi2DoStepStatus, &kind), "fmi2GetStatus(fmi2DoStepStatus) in stepFailed");
        EXPECT(kind == fmi2Discard, "fmi2DoStepStatus = %s, expected fmi2Discard", status_name(kind));
        EXPECT(read_outputs(in.c, after) == fmi2OK && memcmp(before, after, sizeof before) == 0,
               "the outputs in stepFailed are not those at the last successful time");
        EXPECT_OK(api.SetFMUstate(in.c, fs), "fmi2SetFMUstate (saved before the step) in stepFailed");
        EXPECT_OK(api.DoStep(in.c, STEP_FAILED_AT, STEP_FAILED_AT, fmi2True), "a 1 ms step after the restore");
        EXPECT_OK(api.FreeFMUstate(in.c, &fs), "fmi2FreeFMUstate");
        api.Reset(in.c);
    }

    /* Fixed parameters: settable before initialization ends, not after
     * (variability, not the state table, which allows fmi2SetReal there). */
    for (int state = ST_I; state <= ST_S; state++) {
        char what[160];
        bring_to(&in, state);
        snprintf(what, sizeof what, "fmi2SetReal(m0) in state %s", STATE_NAMES[state]);
        if (state <= ST_N)
            EXPECT_OK(set_real(in.c, VR_m0, 60.0), what);
        else
            EXPECT_ERROR(&in, set_real(in.c, VR_m0, 60.0), what);
        api.Reset(in.c);
        bring_to(&in, state);
        snprintf(what, sizeof what, "fmi2SetInteger(driver) in state %s", STATE_NAMES[state]);
        if (state <= ST_N)
            EXPECT_OK(set_int(in.c, VR_driver, 1), what);
        else
            EXPECT_ERROR(&in, set_int(in.c, VR_driver, 1), what);
        api.Reset(in.c);
    }
    /* Provided nowhere: output derivatives (maxOutputDerivativeOrder = 0). */
    {
        const fmi2ValueReference vr_seat = VR_a_seat;
        const fmi2Integer order = 1;
        fmi2Real r = 0;
        bring_to(&in, ST_S);
        EXPECT_ERROR(&in, api.GetRealOutputDerivatives(in.c, &vr_seat, 1, &order, &r),
                     "fmi2GetRealOutputDerivatives(a_seat, 1) in stepComplete");
        api.Reset(in.c);
    }

    /* Arguments a state allows but the FMU cannot honour. */
    {
        bring_to(&in, ST_S);
        const fmi2ValueReference bad = 9999, out = VR_a_seat, hd = VR_HD;
        fmi2Real r = 1.0;
        fmi2Integer i = 1;
        EXPECT_ERROR(&in, api.GetReal(in.c, &bad, 1, &r), "fmi2GetReal of an unknown value reference");
        api.Reset(in.c), bring_to(&in, ST_S);
        EXPECT_ERROR(&in, api.SetReal(in.c, &out, 1, &r), "fmi2SetReal of an output");
        api.Reset(in.c), bring_to(&in, ST_I);
        EXPECT_ERROR(&in, api.SetReal(in.c, &hd, 1, &r), "fmi2SetReal of a calculated parameter");
        api.Reset(in.c), bring_to(&in, ST_I);
        EXPECT_ERROR(&in, api.SetInteger(in.c, &VR_INPUT, 1, &i), "fmi2SetInteger of the Real input");
        api.Reset(in.c), bring_to(&in, ST_S);
        EXPECT_ERROR(&in, api.DoStep(in.c, 0.5, 1e-3, fmi2True), "fmi2DoStep at a wrong communication point");
        api.Reset(in.c), bring_to(&in, ST_S);
        EXPECT_ERROR(&in, api.DoStep(in.c, 1e-3, 0.0, fmi2True), "fmi2DoStep with step 0");
        api.Reset(in.c), bring_to(&in, ST_S);
        EXPECT_ERROR(&in, api.DoStep(in.c, 1e-3, -1e-3, fmi2True), "fmi2DoStep with a negative step");
        api.Reset(in.c), bring_to(&in, ST_S);
        EXPECT_ERROR(&in, api.DoStep(in.c, 1e-3, NAN, fmi2True), "fmi2DoStep with a NaN step");
        api.Reset(in.c), bring_to(&in, ST_S);
        EXPECT_ERROR(&in, api.DoStep(in.c, 1e-3, INFINITY, fmi2True), "fmi2DoStep with an infinite step");
        api.Reset(in.c), bring_to(&in, ST_S);
        EXPECT_ERROR(&in, api.DoStep(in.c, NAN, 1e-3, fmi2True), "fmi2DoStep at a NaN communication point");
        api.Reset(in.c);
        EXPECT_ERROR(&in, api.SetupExperiment(in.c, fmi2True, -1.0, 0.0, fmi2False, 0.0),
                     "fmi2SetupExperiment with a negative tolerance");
        api.Reset(in.c);
        EXPECT_ERROR(&in, api.SetupExperiment(in.c, fmi2False, 0.0, NAN, fmi2False, 0.0),
                     "fmi2SetupExperiment with a NaN start time");
        api.Reset(in.c);
        EXPECT_ERROR(&in, api.SetupExperiment(in.c, fmi2False, 0.0, 1.0, fmi2True, 0.5),
                     "fmi2SetupExperiment with stop before start");
        api.Reset(in.c);
        EXPECT_OK(api.SetupExperiment(in.c, fmi2False, 0.0, 0.0, fmi2True, 0.01), "fmi2SetupExperiment stop 0.01");
        EXPECT_OK(api.EnterInitializationMode(in.c), "enter");
        EXPECT_OK(api.ExitInitializationMode(in.c), "exit");
        EXPECT_OK(api.DoStep(in.c, 0.0, 0.01, fmi2True), "fmi2DoStep to the stop time");
        EXPECT_ERROR(&in, api.DoStep(in.c, 0.01, 0.01, fmi2True), "fmi2DoStep past the stop time");
        api.Reset(in.c);
        EXPECT_OK(set_real(in.c, VR_m0, -1.0), "fmi2SetReal(m0 = -1) in instantiated");
        EXPECT_OK(api.SetupExperiment(in.c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "setup");
        EXPECT_OK(api.EnterInitializationMode(in.c), "enter");
        EXPECT_ERROR(&in, api.ExitInitializationMode(in.c), "fmi2ExitInitializationMode with m0 = -1");
        EXPECT(strstr(in.log.last_error, "m0") != NULL, "the message does not name m0: %s", in.log.last_error);
        api.Reset(in.c);
        EXPECT_OK(set_int(in.c, VR_driver, 7), "fmi2SetInteger(driver = 7)");
        bring_to(&in, ST_N);
        EXPECT_ERROR(&in, api.ExitInitializationMode(in.c), "fmi2ExitInitializationMode with driver = 7");
        api.Reset(in.c);
        EXPECT_OK(set_int(in.c, VR_max_internal_steps, 0), "fmi2SetInteger(max_internal_steps = 0)");
        bring_to(&in, ST_N);
        EXPECT_ERROR(&in, api.ExitInitializationMode(in.c), "fmi2ExitInitializationMode with max_internal_steps = 0");
        api.Reset(in.c);
        /* A message built from importer text must reach the logger escaped:
         * the logger formats it, so an unescaped "%n" would write memory. */
        const fmi2String evil[1] = {"no%s%n%such%d%n"};
        EXPECT_ERROR(&in, api.SetDebugLogging(in.c, fmi2True, 1, evil), "fmi2SetDebugLogging(unknown category)");
        EXPECT(strstr(in.log.last_error, evil[0]) != NULL, "a '%%' in the category was not escaped: \"%s\"",
               in.log.last_error);
        api.Reset(in.c);
        const fmi2String cats[2] = {"logEvents", "logSolver"};
        EXPECT_OK(api.SetDebugLogging(in.c, fmi2True, 2, cats), "fmi2SetDebugLogging(logEvents, logSolver)");
        EXPECT(matches_reference(in.c, "run with logEvents and logSolver on"), "logging changed the result");
        api.Reset(in.c);
        EXPECT(matches_reference(in.c, "final run after all refusals"), "not recovered");
    }
    check_log_hygiene(&in);
    inst_free(&in);
}

/* ---- scenario: reset ------------------------------------------------------ */

void scenario_reset(void)
{
    Inst in;
    if (!inst_new(&in, "reset", fmi2False)) {
        FAILED("fmi2Instantiate returned NULL");
        return;
    }
    EXPECT(matches_reference(in.c, "first run"), "first run");
    for (int state = ST_I; state <= ST_E; state++) {
        EXPECT_OK(api.Reset(in.c), "fmi2Reset");
        /* Change parameters, tolerance and the logging before the reset. */
        EXPECT_OK(set_real(in.c, VR_ms, 25.0), "fmi2SetReal(ms)");
        EXPECT_OK(set_driver(in.c, 3), "fmi2SetInteger(driver)");
        EXPECT_OK(api.SetDebugLogging(in.c, fmi2True, 0, NULL), "fmi2SetDebugLogging");
        EXPECT(bring_to(&in, state), "could not reach state %s", STATE_NAMES[state]);
        if (state >= ST_S) run_sine(in.c, 1, 50, 1e-3, 20.0, 5.0, NULL);
        EXPECT_OK(api.Reset(in.c), "fmi2Reset");
        char what[80];
        snprintf(what, sizeof what, "run after fmi2Reset in state %s", STATE_NAMES[state]);
        matches_reference(in.c, what);
    }
    check_log_hygiene(&in);
    inst_free(&in);
}
