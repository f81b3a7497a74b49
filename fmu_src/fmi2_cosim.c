/* FMI 2.0 Co-Simulation interface of SeatSuspension: each function checks
 * the call (a live instance, allowed in its state: fmu_states.h) and
 * forwards to the instance services (fmu_instance.h), which fmi3_cosim.c
 * uses too. The GUID and log categories come from variables.h, generated
 * by build_fmu.py from modelDescription.xml. */
#include <string.h>

#include "fmi2Functions.h"
#include "fmu_instance.h"
#include "fmu_states.h"

#define CHECK(c, allowed) CHECK_NAMED(c, __func__, allowed, fmi2Error)

/* ---- the importer's callbacks ----------------------------------------- */

static void log_adapter(const Instance *inst, FmuStatus status, const char *category, const char *message)
{
    /* FMI 2.0's logger treats the message as a printf format: escape '%'. */
    char msg[1024];
    size_t j = 0;
    for (size_t i = 0; message[i] && j + 2 < sizeof msg; i++) {
        if (message[i] == '%') msg[j++] = '%';
        msg[j++] = message[i];
    }
    msg[j] = '\0';
    ((fmi2CallbackLogger)inst->importer_logger)(inst->env, inst->name, (fmi2Status)status, category, msg);
}

/* ---- platform and lifecycle ------------------------------------------- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    (void)fmuResourceLocation;
    (void)visible;
    fmi2CallbackLogger logger = functions ? functions->logger : NULL;
    fmi2ComponentEnvironment env = functions ? functions->componentEnvironment : NULL;
    const char *name = instanceName && instanceName[0] ? instanceName : "SeatSuspension";

    if (!instanceName || !instanceName[0]) {
        if (logger) logger(env, name, fmi2Error, "logStatusError", "fmi2Instantiate: missing instance name");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        if (logger)
            logger(env, name, fmi2Error, "logStatusError",
                   "fmi2Instantiate: SeatSuspension is a Co-Simulation FMU only (no Model Exchange)");
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, MODEL_GUID) != 0) {
        if (logger)
            logger(env, name, fmi2Error, "logStatusError",
                   "fmi2Instantiate: GUID does not match this FMU's modelDescription.xml");
        return NULL;
    }
    Instance proto;
    memset(&proto, 0, sizeof proto);
    proto.env = env;
    if (logger) {
        proto.importer_logger = (void (*)(void))logger;
        proto.log_adapter = log_adapter;
    }
    if (functions) {
        proto.alloc = functions->allocateMemory;
        proto.release = functions->freeMemory;
    }
    Instance *inst = fmu_instantiate(&proto, instanceName, loggingOn);
    if (!inst && logger) logger(env, name, fmi2Error, "logStatusError", "fmi2Instantiate: out of memory");
    return inst;
}

void fmi2FreeInstance(fmi2Component c) { fmu_free_instance((Instance *)c, fmu_free_states); }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    CHECK(c, MASK_fmi2SetDebugLogging);
    return (fmi2Status)fmu_set_debug_logging(inst, __func__, loggingOn, nCategories, categories);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    CHECK(c, MASK_fmi2SetupExperiment);
    return (fmi2Status)fmu_setup_experiment(inst, __func__, toleranceDefined, tolerance, startTime, stopTimeDefined,
                                            stopTime);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    CHECK(c, MASK_fmi2EnterInitializationMode);
    return (fmi2Status)fmu_enter_initialization(inst);
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    CHECK(c, MASK_fmi2ExitInitializationMode);
    return (fmi2Status)fmu_exit_initialization(inst);
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    CHECK(c, MASK_fmi2Terminate);
    return (fmi2Status)fmu_terminate(inst);
}

fmi2Status fmi2Reset(fmi2Component c)
{
    CHECK(c, MASK_fmi2Reset);
    return (fmi2Status)fmu_reset(inst);
}

/* ---- variables ---------------------------------------------------------- */

#define GET(c, type, vr, nvr, value)                                                                         \
    CHECK(c, MASK_fmi2GetVariables);                                                                         \
    return (fmi2Status)fmu_get_values(inst, __func__, type, vr, nvr, value, sizeof(fmi2Boolean))
#define SET(c, type, vr, nvr, value)                                                                         \
    CHECK(c, MASK_fmi2SetVariables);                                                                         \
    return (fmi2Status)fmu_set_values(inst, __func__, type, vr, nvr, value, sizeof(fmi2Boolean))

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    GET(c, VT_REAL, vr, nvr, value);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{
    GET(c, VT_INTEGER, vr, nvr, value);
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{
    GET(c, VT_BOOLEAN, vr, nvr, value);
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    CHECK(c, MASK_fmi2GetVariables);
    (void)value;
    if (nvr > 0)
        return (fmi2Status)fmu_fail(inst, "fmi2GetString: the FMU has no String variables (value reference %u)",
                                    vr ? (unsigned)vr[0] : 0u);
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    SET(c, VT_REAL, vr, nvr, value);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{
    SET(c, VT_INTEGER, vr, nvr, value);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{
    SET(c, VT_BOOLEAN, vr, nvr, value);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    CHECK(c, MASK_fmi2SetVariables);
    (void)value;
    if (nvr > 0)
        return (fmi2Status)fmu_fail(inst, "fmi2SetString: the FMU has no String variables (value reference %u)",
                                    vr ? (unsigned)vr[0] : 0u);
    return fmi2OK;
}

/* ---- FMU state ---------------------------------------------------------- */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    CHECK(c, MASK_fmi2FMUstate);
    return (fmi2Status)fmu_get_state(inst, __func__, FMUstate);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    CHECK(c, MASK_fmi2FMUstate);
    return (fmi2Status)fmu_set_state(inst, __func__, FMUstate);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    CHECK(c, MASK_fmi2FMUstate);
    return (fmi2Status)fmu_free_state(inst, __func__, FMUstate);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    CHECK(c, MASK_fmi2FMUstate);
    return (fmi2Status)fmu_serialized_state_size(inst, __func__, FMUstate, size);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size)
{
    CHECK(c, MASK_fmi2FMUstate);
    return (fmi2Status)fmu_serialize_state(inst, __func__, FMUstate, (unsigned char *)serializedState, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    CHECK(c, MASK_fmi2FMUstate);
    return (fmi2Status)fmu_deserialize_state(inst, __func__, (const unsigned char *)serializedState, size,
                                             FMUstate);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    CHECK(c, MASK_fmi2GetDirectionalDerivative);
    (void)vUnknown_ref, (void)nUnknown, (void)vKnown_ref, (void)nKnown, (void)dvKnown, (void)dvUnknown;
    return (fmi2Status)fmu_fail(
        inst, "fmi2GetDirectionalDerivative: not provided (providesDirectionalDerivative = false)");
}

/* ---- co-simulation ---------------------------------------------------- */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    CHECK(c, MASK_fmi2SetRealInputDerivatives);
    return (fmi2Status)fmu_set_input_derivatives(inst, __func__, vr, nvr, order, value);
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    CHECK(c, MASK_fmi2GetRealOutputDerivatives);
    (void)vr, (void)order, (void)value;
    if (nvr == 0) return fmi2OK;
    return (fmi2Status)fmu_fail(inst, "fmi2GetRealOutputDerivatives: not provided (maxOutputDerivativeOrder = 0)");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    CHECK(c, MASK_fmi2DoStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    int early; /* never: FMI 2.0 instances do not allow early return */
    return (fmi2Status)fmu_do_step(inst, __func__, currentCommunicationPoint, communicationStepSize, &early);
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    CHECK(c, MASK_fmi2CancelStep);
    return (fmi2Status)fmu_fail(inst, "fmi2CancelStep: no step is in progress (fmi2DoStep is synchronous)");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    CHECK(c, MASK_fmi2GetStatus);
    if (s == fmi2DoStepStatus && value && inst->state == ST_STEP_FAILED) {
        *value = fmi2Discard; /* the status the last fmi2DoStep returned */
        return fmi2OK;
    }
    /* logged with the status returned, so that the importer's log and the return value agree */
    fmu_log(inst, FMU_DISCARD, LOG_logStatusWarning, "fmi2GetStatus: no status to report (fmi2DoStep is synchronous)");
    return fmi2Discard;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    CHECK(c, MASK_fmi2GetStatus);
    if (s == fmi2LastSuccessfulTime && value) {
        *value = inst->solver.t; /* after a discarded step: that step's start */
        return fmi2OK;
    }
    return fmi2Discard;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    CHECK(c, MASK_fmi2GetStatus);
    (void)s, (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    CHECK(c, MASK_fmi2GetStatus);
    if (s == fmi2Terminated && value) {
        *value = fmi2False; /* the FMU never asks to stop the simulation */
        return fmi2OK;
    }
    return fmi2Discard;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    CHECK(c, MASK_fmi2GetStatus);
    (void)s, (void)value;
    return fmi2Discard;
}
