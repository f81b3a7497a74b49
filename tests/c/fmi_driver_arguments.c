/* Arguments: NULL pointers and bad instantiation, NaN/infinite/huge
 * inputs, communication step sizes, extreme but valid parameters. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi_driver.h"

/* ---- scenario: NULL pointers and bad instantiation ---------------------- */

void scenario_nulls(void)
{
    /* A NULL instance: fmi2Error from every function, no crash. */
    fmi2Real r[2] = {0};
    fmi2Integer i[2] = {0};
    fmi2Boolean b[2] = {0};
    fmi2String s[2] = {NULL, NULL};
    fmi2Status st = fmi2OK;
    fmi2FMUstate fs = NULL;
    size_t size = 0;
    char bytes[16] = {0};
    const fmi2ValueReference vr = VR_a_seat;
    const fmi2Integer order = 1;
    struct {
        const char *name;
        fmi2Status status;
    } r0[] = {
        {"fmi2SetDebugLogging", api.SetDebugLogging(NULL, fmi2True, 0, NULL)},
        {"fmi2SetupExperiment", api.SetupExperiment(NULL, fmi2False, 0, 0, fmi2False, 0)},
        {"fmi2EnterInitializationMode", api.EnterInitializationMode(NULL)},
        {"fmi2ExitInitializationMode", api.ExitInitializationMode(NULL)},
        {"fmi2Terminate", api.Terminate(NULL)},
        {"fmi2Reset", api.Reset(NULL)},
        {"fmi2GetReal", api.GetReal(NULL, &vr, 1, r)},
        {"fmi2GetInteger", api.GetInteger(NULL, &vr, 1, i)},
        {"fmi2GetBoolean", api.GetBoolean(NULL, &vr, 1, b)},
        {"fmi2GetString", api.GetString(NULL, &vr, 1, s)},
        {"fmi2SetReal", api.SetReal(NULL, &vr, 1, r)},
        {"fmi2SetInteger", api.SetInteger(NULL, &vr, 1, i)},
        {"fmi2SetBoolean", api.SetBoolean(NULL, &vr, 1, b)},
        {"fmi2SetString", api.SetString(NULL, &vr, 1, s)},
        {"fmi2GetFMUstate", api.GetFMUstate(NULL, &fs)},
        {"fmi2SetFMUstate", api.SetFMUstate(NULL, fs)},
        {"fmi2FreeFMUstate", api.FreeFMUstate(NULL, &fs)},
        {"fmi2SerializedFMUstateSize", api.SerializedFMUstateSize(NULL, fs, &size)},
        {"fmi2SerializeFMUstate", api.SerializeFMUstate(NULL, fs, bytes, sizeof bytes)},
        {"fmi2DeSerializeFMUstate", api.DeSerializeFMUstate(NULL, bytes, sizeof bytes, &fs)},
        {"fmi2GetDirectionalDerivative", api.GetDirectionalDerivative(NULL, &vr, 1, &vr, 1, r, r + 1)},
        {"fmi2SetRealInputDerivatives", api.SetRealInputDerivatives(NULL, &VR_INPUT, 1, &order, r)},
        {"fmi2GetRealOutputDerivatives", api.GetRealOutputDerivatives(NULL, &vr, 1, &order, r)},
        {"fmi2DoStep", api.DoStep(NULL, 0.0, 1e-3, fmi2True)},
        {"fmi2CancelStep", api.CancelStep(NULL)},
        {"fmi2GetStatus", api.GetStatus(NULL, fmi2DoStepStatus, &st)},
        {"fmi2GetRealStatus", api.GetRealStatus(NULL, fmi2LastSuccessfulTime, r)},
        {"fmi2GetIntegerStatus", api.GetIntegerStatus(NULL, fmi2DoStepStatus, i)},
        {"fmi2GetBooleanStatus", api.GetBooleanStatus(NULL, fmi2Terminated, b)},
        {"fmi2GetStringStatus", api.GetStringStatus(NULL, fmi2PendingStatus, s)},
    };
    for (size_t k = 0; k < sizeof r0 / sizeof r0[0]; k++)
        EXPECT(r0[k].status == fmi2Error, "%s(NULL instance) returned %s", r0[k].name, status_name(r0[k].status));
    EXPECT(fs == NULL, "an FMU state came back for a NULL instance");
    api.FreeInstance(NULL); /* must simply return */

    /* Bad instantiation: NULL, with a logged reason. */
    {
        LogStats ls;
        log_stats_init(&ls, NULL);
        fmi2CallbackFunctions cb = {logger, cb_allocate, cb_free, NULL, &ls};
        struct {
            const char *what;
            fmi2String name;
            fmi2Type type;
            fmi2String guid;
        } bad[] = {
            {"NULL instance name", NULL, fmi2CoSimulation, MD_GUID},
            {"empty instance name", "", fmi2CoSimulation, MD_GUID},
            {"Model Exchange", "x", fmi2ModelExchange, MD_GUID},
            {"NULL GUID", "x", fmi2CoSimulation, NULL},
            {"wrong GUID", "x", fmi2CoSimulation, "{00000000-0000-0000-0000-000000000000}"},
            {"GUID with a suffix", "x", fmi2CoSimulation, MD_GUID "x"},
            {"truncated GUID", "x", fmi2CoSimulation, "{5b6fb531"},
        };
        const long blocks = live_blocks();
        for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
            const int before = ls.count[fmi2Error];
            fmi2Component c = api.Instantiate(bad[k].name, bad[k].type, bad[k].guid, g_resource_uri, &cb, fmi2False,
                                              fmi2False);
            EXPECT(c == NULL, "fmi2Instantiate with %s did not return NULL", bad[k].what);
            if (c) api.FreeInstance(c);
            EXPECT(ls.count[fmi2Error] > before, "fmi2Instantiate with %s logged no error", bad[k].what);
        }
        EXPECT(ls.empty == 0 && ls.bad_category == 0, "bad instantiation: empty message or bad category");
        EXPECT(live_blocks() == blocks, "refused instantiations leaked %ld blocks", live_blocks() - blocks);
        pthread_mutex_destroy(&ls.lock);

        /* No callbacks at all, and no logger: the FMU must not call through NULL. */
        fmi2Component c = api.Instantiate("no-callbacks", fmi2CoSimulation, MD_GUID, NULL, NULL, fmi2False,
                                          fmi2True);
        if (c) {
            EXPECT_OK(initialize(c, 0.0), "initialization without callbacks");
            EXPECT(api.CancelStep(c) == fmi2Error, "error without a logger");
            api.FreeInstance(c);
        }
        fmi2CallbackFunctions no_logger = {NULL, NULL, NULL, NULL, NULL};
        c = api.Instantiate("no-logger", fmi2CoSimulation, MD_GUID, NULL, &no_logger, fmi2False, fmi2True);
        EXPECT(c != NULL, "fmi2Instantiate without a logger returned NULL");
        if (c) {
            EXPECT_OK(initialize(c, 0.0), "initialization without a logger");
            EXPECT(set_input(c, NAN) == fmi2OK && api.DoStep(c, 0.0, 1e-3, fmi2True) == fmi2Error,
                   "NaN input without a logger");
            api.FreeInstance(c);
        }
        EXPECT(api.Instantiate("x", fmi2CoSimulation, "wrong", NULL, NULL, fmi2False, fmi2False) == NULL,
               "wrong GUID without callbacks was accepted");
    }

    /* NULL arrays with nvr > 0 on a live instance: fmi2Error, no crash. */
    Inst in;
    if (!inst_new(&in, "nulls", fmi2False)) {
        FAILED("fmi2Instantiate returned NULL");
        return;
    }
    fmi2ValueReference vrs[2] = {VR_a_seat, VR_travel};
    const fmi2ValueReference vin = VR_a_floor, vr_contact = VR_stop_contact, vr_locked = VR_friction_locked;
#define AGAIN() (api.Reset(in.c), bring_to(&in, ST_S))
    AGAIN();
    EXPECT_ERROR(&in, api.GetReal(in.c, NULL, 2, r), "fmi2GetReal(vr NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.GetReal(in.c, vrs, 2, NULL), "fmi2GetReal(value NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.GetInteger(in.c, NULL, 1, i), "fmi2GetInteger(vr NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.GetInteger(in.c, &vr_contact, 1, NULL), "fmi2GetInteger(value NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.GetBoolean(in.c, NULL, 1, b), "fmi2GetBoolean(vr NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.GetBoolean(in.c, &vr_locked, 1, NULL), "fmi2GetBoolean(value NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.GetString(in.c, NULL, 1, s), "fmi2GetString(vr NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.GetString(in.c, vrs, 1, NULL), "fmi2GetString(value NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.SetReal(in.c, NULL, 1, r), "fmi2SetReal(vr NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.SetReal(in.c, &vin, 1, NULL), "fmi2SetReal(value NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.SetInteger(in.c, NULL, 1, i), "fmi2SetInteger(vr NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.SetInteger(in.c, vrs, 1, NULL), "fmi2SetInteger(value NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.SetBoolean(in.c, NULL, 1, b), "fmi2SetBoolean(vr NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.SetBoolean(in.c, vrs, 1, NULL), "fmi2SetBoolean(value NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.SetString(in.c, NULL, 1, s), "fmi2SetString(vr NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.SetString(in.c, vrs, 1, NULL), "fmi2SetString(value NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.SetRealInputDerivatives(in.c, NULL, 1, &order, r), "fmi2SetRealInputDerivatives(vr NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.SetRealInputDerivatives(in.c, &vin, 1, NULL, r),
                 "fmi2SetRealInputDerivatives(order NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.SetRealInputDerivatives(in.c, &vin, 1, &order, NULL),
                 "fmi2SetRealInputDerivatives(value NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.GetRealOutputDerivatives(in.c, NULL, 1, NULL, NULL),
                 "fmi2GetRealOutputDerivatives(all NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.GetDirectionalDerivative(in.c, NULL, 1, NULL, 1, NULL, NULL),
                 "fmi2GetDirectionalDerivative(all NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.SetDebugLogging(in.c, fmi2True, 2, NULL), "fmi2SetDebugLogging(categories NULL)");
    AGAIN();
    {
        const fmi2String cats[2] = {"logEvents", NULL};
        EXPECT_ERROR(&in, api.SetDebugLogging(in.c, fmi2True, 2, cats), "fmi2SetDebugLogging(a NULL category)");
    }
    AGAIN();
    EXPECT_ERROR(&in, api.GetFMUstate(in.c, NULL), "fmi2GetFMUstate(NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.SetFMUstate(in.c, NULL), "fmi2SetFMUstate(NULL)");
    AGAIN();
    {
        fmi2FMUstate none = NULL;
        EXPECT_OK(api.FreeFMUstate(in.c, &none), "fmi2FreeFMUstate(&NULL)");
        EXPECT_OK(api.FreeFMUstate(in.c, NULL), "fmi2FreeFMUstate(NULL)");
    }
    fmi2FMUstate good = NULL;
    EXPECT_OK(api.GetFMUstate(in.c, &good), "fmi2GetFMUstate");
    EXPECT_ERROR(&in, api.SerializedFMUstateSize(in.c, good, NULL), "fmi2SerializedFMUstateSize(size NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.SerializedFMUstateSize(in.c, NULL, &size), "fmi2SerializedFMUstateSize(state NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.SerializeFMUstate(in.c, good, NULL, 100000), "fmi2SerializeFMUstate(buffer NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.SerializeFMUstate(in.c, NULL, bytes, sizeof bytes), "fmi2SerializeFMUstate(state NULL)");
    AGAIN();
    EXPECT_ERROR(&in, api.DeSerializeFMUstate(in.c, NULL, 100, &fs), "fmi2DeSerializeFMUstate(buffer NULL)");
    EXPECT(fs == NULL, "fmi2DeSerializeFMUstate(buffer NULL) returned a state");
    AGAIN();
    EXPECT_ERROR(&in, api.DeSerializeFMUstate(in.c, bytes, sizeof bytes, NULL),
                 "fmi2DeSerializeFMUstate(state NULL)");
    AGAIN();
    EXPECT(api.GetRealStatus(in.c, fmi2LastSuccessfulTime, NULL) != fmi2OK, "fmi2GetRealStatus(value NULL) is OK");
    AGAIN();
    EXPECT(api.GetBooleanStatus(in.c, fmi2Terminated, NULL) != fmi2OK, "fmi2GetBooleanStatus(value NULL) is OK");
    AGAIN();
    EXPECT(api.GetStatus(in.c, fmi2DoStepStatus, NULL) != fmi2OK, "fmi2GetStatus(value NULL) is OK");
    AGAIN();
    EXPECT(api.GetIntegerStatus(in.c, fmi2DoStepStatus, NULL) != fmi2OK, "fmi2GetIntegerStatus(value NULL) is OK");
    AGAIN();
    EXPECT(api.GetStringStatus(in.c, fmi2PendingStatus, NULL) != fmi2OK, "fmi2GetStringStatus(value NULL) is OK");
    /* nvr = 0 with NULL arrays is a valid empty call. */
    AGAIN();
    EXPECT_OK(api.GetReal(in.c, NULL, 0, NULL), "fmi2GetReal(NULL, 0, NULL)");
    EXPECT_OK(api.SetReal(in.c, NULL, 0, NULL), "fmi2SetReal(NULL, 0, NULL)");
    EXPECT_OK(api.GetInteger(in.c, NULL, 0, NULL), "fmi2GetInteger(NULL, 0, NULL)");
    EXPECT_OK(api.SetInteger(in.c, NULL, 0, NULL), "fmi2SetInteger(NULL, 0, NULL)");
    EXPECT_OK(api.GetBoolean(in.c, NULL, 0, NULL), "fmi2GetBoolean(NULL, 0, NULL)");
    EXPECT_OK(api.SetBoolean(in.c, NULL, 0, NULL), "fmi2SetBoolean(NULL, 0, NULL)");
    EXPECT_OK(api.GetString(in.c, NULL, 0, NULL), "fmi2GetString(NULL, 0, NULL)");
    EXPECT_OK(api.SetString(in.c, NULL, 0, NULL), "fmi2SetString(NULL, 0, NULL)");
    EXPECT_OK(api.SetRealInputDerivatives(in.c, NULL, 0, NULL, NULL), "fmi2SetRealInputDerivatives(nvr = 0)");
    EXPECT_OK(api.GetRealOutputDerivatives(in.c, NULL, 0, NULL, NULL), "fmi2GetRealOutputDerivatives(nvr = 0)");
    EXPECT_OK(api.DoStep(in.c, 1e-3, 1e-3, fmi2True), "fmi2DoStep after the empty calls");
    EXPECT_OK(api.FreeFMUstate(in.c, &good), "fmi2FreeFMUstate");
    EXPECT(good == NULL, "fmi2FreeFMUstate did not clear the pointer");
    api.Reset(in.c);
    matches_reference(in.c, "run after the NULL-argument calls");
#undef AGAIN
    check_log_hygiene(&in);
    inst_free(&in);
}

/* ---- scenario: NaN, infinite and huge inputs ------------------------------ */

void scenario_inputs(void)
{
    const double bad[] = {NAN, INFINITY, -INFINITY};
    const char *const bad_names[] = {"NaN", "+inf", "-inf"};
    Inst in;
    if (!inst_new(&in, "inputs", fmi2False)) {
        FAILED("fmi2Instantiate returned NULL");
        return;
    }
    for (int k = 0; k < 3; k++) {
        char what[96];
        /* set while stepping: refused by the next doStep */
        bring_to(&in, ST_S);
        EXPECT_OK(set_input(in.c, bad[k]), "fmi2SetReal(non-finite) is stored");
        snprintf(what, sizeof what, "fmi2DoStep with a_floor = %s", bad_names[k]);
        EXPECT_ERROR(&in, api.DoStep(in.c, 1e-3, 1e-3, fmi2True), what);
        double out[N_OUT];
        EXPECT(read_outputs(in.c, out) == fmi2OK, "outputs are readable in the error state");
        EXPECT_OK(api.Reset(in.c), "fmi2Reset");
        /* set during initialization: refused by exitInitializationMode */
        bring_to(&in, ST_N);
        EXPECT_OK(set_input(in.c, bad[k]), "fmi2SetReal(non-finite) in initialization mode");
        snprintf(what, sizeof what, "fmi2ExitInitializationMode with a_floor = %s", bad_names[k]);
        EXPECT_ERROR(&in, api.ExitInitializationMode(in.c), what);
        EXPECT_OK(api.Reset(in.c), "fmi2Reset");
        /* as the input derivative */
        bring_to(&in, ST_S);
        const fmi2Integer order = 1;
        const fmi2Real du = bad[k];
        EXPECT_OK(api.SetRealInputDerivatives(in.c, &VR_INPUT, 1, &order, &du), "fmi2SetRealInputDerivatives");
        snprintf(what, sizeof what, "fmi2DoStep with da_floor/dt = %s", bad_names[k]);
        EXPECT_ERROR(&in, api.DoStep(in.c, 1e-3, 1e-3, fmi2True), what);
        EXPECT_OK(api.Reset(in.c), "fmi2Reset");
        /* as a parameter: refused at exitInitializationMode, naming it */
        EXPECT_OK(set_real(in.c, VR_Kc, bad[k]), "fmi2SetReal(Kc)");
        bring_to(&in, ST_N);
        snprintf(what, sizeof what, "fmi2ExitInitializationMode with Kc = %s", bad_names[k]);
        EXPECT_ERROR(&in, api.ExitInitializationMode(in.c), what);
        EXPECT(strstr(in.log.last_error, "Kc") != NULL, "message does not name Kc: %s", in.log.last_error);
        EXPECT_OK(api.Reset(in.c), "fmi2Reset");
    }
    matches_reference(in.c, "run after the non-finite inputs");
    api.Reset(in.c);

    /* Huge but finite inputs: either finite outputs or a logged error. */
    const double huge[] = {1e6, -1e6, 1e9, 1e15, 1e300, DBL_MAX, -DBL_MAX};
    const int nsteps = g_quick ? 100 : 500;
    for (size_t k = 0; k < sizeof huge / sizeof huge[0]; k++) {
        for (int alternating = 0; alternating < 2; alternating++) {
            EXPECT_OK(api.Reset(in.c), "fmi2Reset");
            EXPECT_OK(initialize(in.c, 0.0), "initialize");
            const int errors0 = in.log.count[fmi2Error], discards0 = in.log.count[fmi2Discard];
            const double t0 = now_seconds();
            int k_done = 0, finite = 1;
            fmi2Status st = fmi2OK;
            double out[N_OUT] = {0};
            for (; k_done < nsteps; k_done++) {
                const double a = alternating && (k_done & 1) ? -huge[k] : huge[k];
                set_input(in.c, a);
                st = api.DoStep(in.c, k_done * 1e-3, 1e-3, fmi2True);
                if (st != fmi2OK) break;
                if (read_outputs(in.c, out) != fmi2OK || !all_finite(out, N_OUT)) {
                    finite = 0;
                    break;
                }
            }
            char what[96];
            if (alternating)
                snprintf(what, sizeof what, "a_floor = %+g, %+g, ...", huge[k], -huge[k]);
            else
                snprintf(what, sizeof what, "a_floor = %g m/s2", huge[k]);
            if (st == fmi2OK && finite) {
                info("%-22s x %d steps of 1 ms: OK, outputs finite (travel %.3g m, a_seat %.3g m/s2) in %.2f s",
                     what, nsteps, out[output_index("travel")], out[output_index("a_seat")], now_seconds() - t0);
            } else if (st == fmi2Discard) { /* the integrator could not finish the step */
                expect_discarded(&in, k_done * 1e-3, discards0, what);
                info("%-22s: fmi2Discard at step %d (t = %g s), logged: %s", what, k_done, k_done * 1e-3,
                     in.log.last);
            } else if (st == fmi2Error) {
                EXPECT(in.log.count[fmi2Error] > errors0, "%s: fmi2Error without a logged message", what);
                info("%-22s: fmi2Error at step %d (t = %g s), logged: %s", what, k_done, k_done * 1e-3,
                     in.log.last_error);
            } else {
                FAILED("%s: step %d returned %s with %s outputs", what, k_done, status_name(st),
                             finite ? "finite" : "NON-FINITE");
            }
        }
    }
    api.Reset(in.c);
    matches_reference(in.c, "run after the huge inputs");
    check_log_hygiene(&in);
    inst_free(&in);
}

/* ---- scenario: communication steps from 1e-9 s to 10 s ------------------- */

void scenario_steps(void)
{
    struct {
        double h;
        int n;
        double t0;
        int max_steps; /* 0: default */
    } cases[] = {
        {1e-9, 1000, 0.0, 0}, {1e-7, 1000, 0.0, 0}, {1e-5, 1000, 0.0, 0}, {1e-4, 1000, 0.0, 0},
        {1e-3, 1000, 0.0, 0}, {1e-2, 200, 0.0, 0},  {0.1, 50, 0.0, 0},    {0.5, 10, 0.0, 0},
        {1.0, 10, 0.0, 0},    {10.0, 3, 0.0, 0},
        {1e-9, 100, 1e6, 0},  /* tiny steps at a large time */
        {1e-9, 10, 1e9, 0},   /* a step below the time resolution at t = 1e9 s */
        {10.0, 1, 0.0, 5},    /* a 10 s step with max_internal_steps = 5 */
    };
    Inst in;
    if (!inst_new(&in, "steps", fmi2False)) {
        FAILED("fmi2Instantiate returned NULL");
        return;
    }
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        const double h = cases[k].h, t0 = cases[k].t0;
        const int n = g_quick && cases[k].n > 100 ? 100 : cases[k].n;
        EXPECT_OK(api.Reset(in.c), "fmi2Reset");
        if (cases[k].max_steps) EXPECT_OK(set_int(in.c, VR_max_internal_steps, cases[k].max_steps), "max steps");
        EXPECT_OK(initialize(in.c, t0), "initialize");
        const int errors0 = in.log.count[fmi2Error], discards0 = in.log.count[fmi2Discard];
        const double wall0 = now_seconds();
        int done = 0, finite = 1;
        fmi2Status st = fmi2OK;
        double out[N_OUT] = {0};
        for (; done < n; done++) {
            /* a floor shake with a bias, sampled at the communication points */
            const double t = t0 + done * h;
            set_input(in.c, 2.0 + 5.0 * sin(2.0 * 3.14159265358979323846 * 1.3 * (t - t0) + 0.4));
            st = api.DoStep(in.c, t, h, fmi2True);
            if (st != fmi2OK) break;
            if (read_outputs(in.c, out) != fmi2OK || !all_finite(out, N_OUT)) {
                finite = 0;
                break;
            }
        }
        const double wall = now_seconds() - wall0;
        char reason[1024];
        memcpy(reason, in.log.last_error, sizeof reason);
        if (st == fmi2Discard) memcpy(reason, in.log.last, sizeof reason); /* logged with fmi2Discard */
        fmi2Real t_last = NAN;
        if (st == fmi2OK || st == fmi2Discard) api.GetRealStatus(in.c, fmi2LastSuccessfulTime, &t_last);
        char what[96];
        snprintf(what, sizeof what, "h = %g s x %d from t0 = %g s%s", h, n, t0,
                 cases[k].max_steps ? " (max_internal_steps 5)" : "");
        if (st == fmi2OK && finite) {
            info("%-48s OK, outputs finite, travel %.4g m, last time %.17g (%.3f s)", what,
                 out[output_index("travel")], t_last, wall);
            if (t0 + n * h == t0) info("  note: t0 + h == t0 in floating point; the FMU time did not advance");
        } else if (st == fmi2Discard && cases[k].max_steps) {
            info("%-48s fmi2Discard at step %d, last successful time %.17g: %s (%.3f s)", what, done, t_last,
                 reason, wall);
        } else if (st == fmi2Error) {
            EXPECT(in.log.count[fmi2Error] > errors0, "%s: fmi2Error without a logged message", what);
            info("%-48s fmi2Error at step %d: %s (%.3f s)", what, done, reason, wall);
        } else {
            FAILED("%s: step %d returned %s, outputs %s", what, done, status_name(st),
                         finite ? "finite" : "NON-FINITE");
        }
        if (cases[k].max_steps) {
            /* the integrator runs out of its budget: a step the master may retry shorter */
            EXPECT(st == fmi2Discard, "a 10 s step within 5 internal steps should be discarded, got %s",
                   status_name(st));
            EXPECT(done == 0, "discarded at step %d, expected the first", done);
            if (st == fmi2Discard) expect_discarded(&in, t0, discards0, what);
            EXPECT(strstr(reason, "too many internal steps") != NULL, "the reason is not the budget: %s", reason);
        }
        else if (t0 == 0.0)
            EXPECT(st == fmi2OK && finite, "%s should succeed", what);
    }
    api.Reset(in.c);
    matches_reference(in.c, "run after the step-size cases");
    check_log_hygiene(&in);
    inst_free(&in);
}

/* ---- scenario: extreme but valid parameters and tolerances --------------- */

void scenario_extremes(void)
{
    struct {
        const char *what;
        fmi2ValueReference vr[3];
        double value[3];
        int n;
    } cases[] = {
        {"Kc = 1e300", {VR_Kc}, {1e300}, 1},
        {"Kc = 1e-300", {VR_Kc}, {1e-300}, 1},
        {"ms = 1e-300", {VR_ms}, {1e-300}, 1},
        {"m0 = 1e300", {VR_m0}, {1e300}, 1},
        {"FCD = 1e300", {VR_FCD}, {1e300}, 1},
        {"FCD = 0", {VR_FCD}, {0.0}, 1},
        {"stiction_ratio = 1e300", {VR_stiction_ratio}, {1e300}, 1},
        {"beta = 1e-300", {VR_beta}, {1e-300}, 1},
        {"Vs = 0", {VR_Vs}, {0.0}, 1},
        {"all damping 0", {VR_C1A, VR_C1B, VR_Cc}, {0.0, 0.0, 0.0}, 3},
        {"K1B = 1e12", {VR_K1B_ext, VR_K1B_comp}, {1e12, 1e12}, 2},
        {"theta = 1e-300", {VR_theta}, {1e-300}, 1},
        {"MH = 1e300", {VR_MH}, {1e300}, 1},
        {"rtol = 1e-300", {VR_rtol}, {1e-300}, 1},
        {"rtol = 0.999999", {VR_rtol}, {0.999999}, 1},
        {"atol = 1e-300", {VR_atol}, {1e-300}, 1},
        {"atol = 1e300", {VR_atol}, {1e300}, 1},
        {"rtol = 1e-300, atol = 1e-300", {VR_rtol, VR_atol}, {1e-300, 1e-300}, 2},
    };
    const int n = g_quick ? 200 : 1000;
    Inst in;
    if (!inst_new(&in, "extremes", fmi2False)) {
        FAILED("fmi2Instantiate returned NULL");
        return;
    }
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        for (int drv = 1; drv <= 3; drv += 2) {
            EXPECT_OK(api.Reset(in.c), "fmi2Reset");
            set_driver(in.c, drv);
            EXPECT_OK(api.SetReal(in.c, cases[k].vr, (size_t)cases[k].n, cases[k].value), cases[k].what);
            const int errors0 = in.log.count[fmi2Error], discards0 = in.log.count[fmi2Discard];
            const double wall0 = now_seconds();
            fmi2Status st = initialize(in.c, 0.0);
            int done = 0, finite = 1;
            double out[N_OUT] = {0};
            for (; st == fmi2OK && done < n; done++) {
                set_input(in.c, sine_at(done, 1e-3, 30.0, 2.0));
                st = api.DoStep(in.c, done * 1e-3, 1e-3, fmi2True);
                if (st != fmi2OK) break;
                if (read_outputs(in.c, out) != fmi2OK || !all_finite(out, N_OUT)) {
                    finite = 0;
                    break;
                }
            }
            const double wall = now_seconds() - wall0;
            if (st == fmi2OK && finite) {
                info("%-30s driver %d: OK, %d steps, outputs finite (%.2f s)", cases[k].what, drv, n, wall);
            } else if (st == fmi2Discard) { /* the integrator could not finish the step */
                expect_discarded(&in, done * 1e-3, discards0, cases[k].what);
                info("%-30s driver %d: fmi2Discard at step %d: %s (%.2f s)", cases[k].what, drv, done, in.log.last,
                     wall);
            } else if (st == fmi2Error) {
                EXPECT(in.log.count[fmi2Error] > errors0, "%s: fmi2Error without a logged message", cases[k].what);
                info("%-30s driver %d: fmi2Error at step %d: %s (%.2f s)", cases[k].what, drv, done,
                     in.log.last_error, wall);
            } else {
                FAILED("%s, driver %d: step %d returned %s with %s outputs", cases[k].what, drv,
                             done, status_name(st), finite ? "finite" : "NON-FINITE");
            }
        }
    }
    check_log_hygiene(&in);
    inst_free(&in);
}
