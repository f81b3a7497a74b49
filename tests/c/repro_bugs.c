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
 *                            overflows).
 *
 * Build: see the Makefile (target repro). */
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmi_driver_generated.h" /* from the model description, see the Makefile */

static struct {
    fmi2InstantiateTYPE *Instantiate;
    fmi2FreeInstanceTYPE *FreeInstance;
    fmi2SetupExperimentTYPE *SetupExperiment;
    fmi2EnterInitializationModeTYPE *EnterInitializationMode;
    fmi2ExitInitializationModeTYPE *ExitInitializationMode;
    fmi2SetRealTYPE *SetReal;
    fmi2GetRealTYPE *GetReal;
    fmi2DoStepTYPE *DoStep;
    fmi2SetRealInputDerivativesTYPE *SetRealInputDerivatives;
    fmi2GetFMUstateTYPE *GetFMUstate;
    fmi2SetFMUstateTYPE *SetFMUstate;
    fmi2FreeFMUstateTYPE *FreeFMUstate;
    fmi2SerializedFMUstateSizeTYPE *SerializedFMUstateSize;
    fmi2SerializeFMUstateTYPE *SerializeFMUstate;
    fmi2DeSerializeFMUstateTYPE *DeSerializeFMUstate;
} api;

static char last_error[1024];

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    (void)env, (void)name, (void)category;
    char text[1024];
    va_list ap;
    va_start(ap, message);
    vsnprintf(text, sizeof text, message, ap);
    va_end(ap);
    if (status == fmi2Error) memcpy(last_error, text, sizeof text);
}

static fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

static fmi2Component start(void)
{
    fmi2Component c = api.Instantiate("repro", fmi2CoSimulation, MD_GUID, NULL, &callbacks, fmi2False, fmi2False);
    if (!c) return NULL;
    if (api.SetupExperiment(c, fmi2False, 0, 0, fmi2False, 0) != fmi2OK ||
        api.EnterInitializationMode(c) != fmi2OK) {
        api.FreeInstance(c);
        return NULL;
    }
    return c;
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
    fmi2Component a = start(), b = start();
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
    api.FreeInstance(a);
    api.FreeInstance(b);
    if (ta != tb) {
        printf("BUG: the first derivative that followed the order-2 entry was dropped\n");
        return 1;
    }
    return 0;
}

/* The FMU's checksum: FNV-1a 64 over all but the last 8 bytes. */
static void reseal(unsigned char *blob, size_t n)
{
    uint64_t h = 14695981039346656037ull;
    for (size_t k = 0; k < n - 8; k++) {
        h ^= blob[k];
        h *= 1099511628211ull;
    }
    for (int k = 0; k < 8; k++) blob[n - 8 + k] = (unsigned char)(h >> (8 * k));
}

static int repro_deserialize_tolerances(void)
{
    fmi2Component c = start();
    if (!c || !init_done(c)) return 2;
    const fmi2ValueReference vr_in = VR_a_floor;
    const fmi2Real u = 3.0;
    api.SetReal(c, &vr_in, 1, &u);
    api.DoStep(c, 0.0, 0.1, fmi2True);
    fmi2FMUstate s = NULL;
    size_t n = 0;
    api.GetFMUstate(c, &s);
    api.SerializedFMUstateSize(c, s, &n);
    unsigned char *blob = malloc(n), *edit = malloc(n);
    if (!blob || !edit || n != 440) return 2; /* offsets below are those of layout version 1 */
    api.SerializeFMUstate(c, s, (fmi2Byte *)blob, n);
    /* layout v1: header 56, FMI state 4, 21 parameters 168, driver 4, mount 4, rtol 8 at 236, atol 8 at 244 */
    const struct {
        const char *what;
        size_t offset;
        double value;
    } edits[] = {{"atol = +inf", 244, INFINITY}, {"rtol = 5", 236, 5.0}};
    int accepted = 0;
    for (size_t k = 0; k < 2; k++) {
        uint64_t bits;
        memcpy(&bits, &edits[k].value, 8);
        memcpy(edit, blob, n);
        for (int b = 0; b < 8; b++) edit[edits[k].offset + b] = (unsigned char)(bits >> (8 * b));
        reseal(edit, n);
        fmi2FMUstate t = NULL;
        const fmi2Status st = api.DeSerializeFMUstate(c, (const fmi2Byte *)edit, n, &t);
        printf("blob with %s: fmi2DeSerializeFMUstate -> %d%s %s\n", edits[k].what, (int)st,
               st == fmi2OK ? " (accepted)" : "", st == fmi2OK ? "" : last_error);
        if (st == fmi2OK) accepted++;
        if (t) api.FreeFMUstate(c, &t);
    }
    if (accepted) { /* and the run goes on with such a state */
        memcpy(edit, blob, n);
        const double inf = INFINITY;
        uint64_t bits;
        memcpy(&bits, &inf, 8);
        for (int b = 0; b < 8; b++) edit[244 + b] = (unsigned char)(bits >> (8 * b));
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
    api.FreeInstance(c);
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
    fmi2Component c = api.Instantiate("repro", fmi2CoSimulation, MD_GUID, NULL, &callbacks, fmi2False, fmi2False);
    if (!c) return 2;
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
    printf("fmi2DoStep -> %d, logged: %s\n", (int)st, last_error);
    printf("outputs after the error: travel %g m, a_seat %g m/s2\n", travel, a_seat);
    api.FreeInstance(c);
    if (st == fmi2Error && strstr(last_error, "NaN") && isfinite(travel) && isfinite(a_seat)) {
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
    void *h = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 2;
    }
#define LOAD(name)                                             \
    {                                                          \
        void *sym = dlsym(h, "fmi2" #name);                    \
        if (!sym) return 2;                                    \
        memcpy(&api.name, &sym, sizeof sym);                   \
    }
    LOAD(Instantiate) LOAD(FreeInstance) LOAD(SetupExperiment) LOAD(EnterInitializationMode)
    LOAD(ExitInitializationMode) LOAD(SetReal) LOAD(GetReal) LOAD(DoStep) LOAD(SetRealInputDerivatives)
    LOAD(GetFMUstate) LOAD(SetFMUstate) LOAD(FreeFMUstate) LOAD(SerializedFMUstateSize) LOAD(SerializeFMUstate)
    LOAD(DeSerializeFMUstate)
#undef LOAD
    int rc = 2;
    if (strcmp(argv[2], "input-derivative-order") == 0)
        rc = repro_input_derivative_order();
    else if (strcmp(argv[2], "deserialize-tolerances") == 0)
        rc = repro_deserialize_tolerances();
    else if (strcmp(argv[2], "tight-tolerance-message") == 0)
        rc = repro_tight_tolerance_message();
    else
        fprintf(stderr, "unknown reproduction %s\n", argv[2]);
    dlclose(h);
    return rc;
}
