/* Minimal reproductions of FMU bugs found by fmi_driver.c's authors, one per
 * name. Each exits 1 if the bug is still there, 0 if it is fixed, 2 if the
 * reproduction itself could not run.
 *
 *   repro_bugs PATH/TO/SeatSuspension.so NAME
 *
 *   input-derivative-order   fmi2SetRealInputDerivatives stops at the first
 *                            entry whose order is not 1: a first derivative
 *                            given after it in the same call is dropped.
 *   deserialize-tolerances   fmi2DeSerializeFMUstate accepts a (well-sealed)
 *                            blob with atol = +inf or rtol >= 1 in the
 *                            stepping state, values fmi2ExitInitializationMode
 *                            refuses; the run then continues without error
 *                            control.
 *   tight-tolerance-message  rtol = atol = 1e-300 ends fmi2DoStep with "the
 *                            state became NaN or infinite" although the state
 *                            and every output stay finite (the RMS error norm
 *                            overflows). Now a step-size underflow,
 *                            answered with fmi2Discard.
 *
 * Build: see the Makefile (target repro). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi_driver.h" /* the API, callbacks and blob helpers of fmi_driver_common.c */

/* An instance in initialization mode (from fmi_driver_common.c's callbacks). */
static fmi2Component start(Inst *in)
{
    if (!inst_new(in, "repro", fmi2False)) return NULL;
    if (api.SetupExperiment(in->c, fmi2False, 0, 0, fmi2False, 0) != fmi2OK ||
        api.EnterInitializationMode(in->c) != fmi2OK)
        return NULL;
    return in->c;
}

static int init_done(fmi2Component c)
{
    return api.ExitInitializationMode(c) == fmi2OK;
}

static double get(fmi2Component c, fmi2ValueReference vr)
{
    fmi2Real v = NAN;
    api.GetReal(c, &vr, 1, &v);
    return v;
}

/* One 10 ms step with a_floor = 0 and da_floor/dt = 500 m/s3, given once
 * alone and once after an (ignored) second-order entry. */
static int repro_input_derivative_order(void)
{
    const fmi2ValueReference vr_in = VR_a_floor;
    Inst ia, ib;
    fmi2Component a = start(&ia), b = start(&ib);
    if (!a || !b || !init_done(a) || !init_done(b)) return 2;
    const fmi2ValueReference vr_a[1] = {vr_in}, vr_b[2] = {vr_in, vr_in};
    const fmi2Integer order_a[1] = {1}, order_b[2] = {2, 1};
    const fmi2Real value_a[1] = {500.0}, value_b[2] = {0.0, 500.0};
    const fmi2Status sa = api.SetRealInputDerivatives(a, vr_a, 1, order_a, value_a);
    const fmi2Status sb = api.SetRealInputDerivatives(b, vr_b, 2, order_b, value_b);
    api.DoStep(a, 0.0, 0.01, fmi2True);
    api.DoStep(b, 0.0, 0.01, fmi2True);
    const double ta = get(a, VR_cushion_deflection), tb = get(b, VR_cushion_deflection);
    printf("order {1}: status %d, cushion_deflection %.17g\n", (int)sa, ta);
    printf("order {2, 1}: status %d, cushion_deflection %.17g\n", (int)sb, tb);
    inst_free(&ia);
    inst_free(&ib);
    if (ta != tb) {
        printf("BUG: the first derivative that followed the order-2 entry was dropped\n");
        return 1;
    }
    return 0;
}

static int repro_deserialize_tolerances(void)
{
    /* where the layout holds the tolerances */
    const long at_rtol = locate_parameter(VR_rtol, 0, 1e-6, 3.3e-5), at_atol = locate_parameter(VR_atol, 0, 1e-9, 7.7e-8);
    Inst in;
    fmi2Component c = start(&in);
    if (at_rtol < 0 || at_atol < 0 || !c || !init_done(c)) return 2;
    const fmi2ValueReference vr_in = VR_a_floor;
    const fmi2Real u = 3.0;
    api.SetReal(c, &vr_in, 1, &u);
    api.DoStep(c, 0.0, 0.1, fmi2True);
    fmi2FMUstate s = NULL;
    size_t n = 0;
    api.GetFMUstate(c, &s);
    api.SerializedFMUstateSize(c, s, &n);
    unsigned char *blob = malloc(n), *edit = malloc(n);
    if (!blob || !edit) return 2;
    api.SerializeFMUstate(c, s, (fmi2Byte *)blob, n);
    const struct {
        const char *what;
        long offset;
        double value;
    } edits[] = {{"atol = +inf", at_atol, INFINITY}, {"rtol = 5", at_rtol, 5.0}};
    int accepted = 0;
    for (size_t k = 0; k < 2; k++) {
        memcpy(edit, blob, n);
        put_field(edit, (size_t)edits[k].offset, 0, edits[k].value);
        reseal(edit, n);
        fmi2FMUstate t = NULL;
        const fmi2Status st = api.DeSerializeFMUstate(c, (const fmi2Byte *)edit, n, &t);
        printf("blob with %s: fmi2DeSerializeFMUstate -> %d%s %s\n", edits[k].what, (int)st,
               st == fmi2OK ? " (accepted)" : "", st == fmi2OK ? "" : in.log.last_error);
        if (st == fmi2OK) accepted++;
        if (t) api.FreeFMUstate(c, &t);
    }
    if (accepted) { /* and the run goes on with such a state */
        memcpy(edit, blob, n);
        put_field(edit, (size_t)at_atol, 0, INFINITY);
        reseal(edit, n);
        fmi2FMUstate t = NULL;
        api.DeSerializeFMUstate(c, (const fmi2Byte *)edit, n, &t);
        const fmi2Status st1 = api.SetFMUstate(c, t);
        const fmi2Status st2 = api.DoStep(c, 0.1, 1.0, fmi2True);
        printf("fmi2SetFMUstate(atol = +inf) -> %d, then a 1 s fmi2DoStep -> %d, travel %g m\n", (int)st1, (int)st2,
               get(c, VR_travel));
        api.FreeFMUstate(c, &t);
    }
    api.FreeFMUstate(c, &s);
    inst_free(&in);
    free(blob);
    free(edit);
    if (accepted) {
        printf("BUG: deserialization accepts tolerances that fmi2ExitInitializationMode refuses\n");
        return 1;
    }
    return 0;
}

static int repro_tight_tolerance_message(void)
{
    Inst in;
    if (!inst_new(&in, "repro", fmi2False)) return 2;
    fmi2Component c = in.c;
    const fmi2ValueReference vr[2] = {VR_rtol, VR_atol};
    const fmi2Real tol[2] = {1e-300, 1e-300};
    api.SetReal(c, vr, 2, tol);
    api.SetupExperiment(c, fmi2False, 0, 0, fmi2False, 0);
    api.EnterInitializationMode(c);
    if (!init_done(c)) return 2;
    /* a first step at rest goes through (nothing moves); the second, with
     * the floor moving, cannot meet the tolerance */
    const fmi2ValueReference vr_in = VR_a_floor;
    const fmi2Real u = 0.4;
    fmi2Status st = api.DoStep(c, 0.0, 0.001, fmi2True);
    printf("first step at rest -> %d\n", (int)st);
    api.SetReal(c, &vr_in, 1, &u);
    st = api.DoStep(c, 0.001, 0.001, fmi2True);
    const double travel = get(c, VR_travel), a_seat = get(c, VR_a_seat);
    /* the reason is logged with the status returned (fmi2Discard or fmi2Error) */
    const char *reason = st == fmi2Error ? in.log.last_error : in.log.last;
    printf("fmi2DoStep -> %d, logged: %s\n", (int)st, reason);
    printf("outputs after the failed step: travel %g m, a_seat %g m/s2\n", travel, a_seat);
    const int nan_message = strstr(reason, "NaN") != NULL;
    inst_free(&in);
    if (st == fmi2OK) {
        printf("the step went through: the reproduction no longer reaches the failure\n");
        return 2;
    }
    if (nan_message && isfinite(travel) && isfinite(a_seat)) {
        printf("BUG: an unattainable tolerance is reported as a non-finite state\n");
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: %s PATH/TO/SeatSuspension.so NAME\n", argv[0]);
        return 2;
    }
    log_stats_init(&g_log_orphan, NULL);
    init_outputs();
    if (!load_api(argv[1])) return 2;
    int rc = 2;
    if (strcmp(argv[2], "input-derivative-order") == 0)
        rc = repro_input_derivative_order();
    else if (strcmp(argv[2], "deserialize-tolerances") == 0)
        rc = repro_deserialize_tolerances();
    else if (strcmp(argv[2], "tight-tolerance-message") == 0)
        rc = repro_tight_tolerance_message();
    else
        fprintf(stderr, "unknown reproduction %s\n", argv[2]);
    unload_api();
    return rc;
}
