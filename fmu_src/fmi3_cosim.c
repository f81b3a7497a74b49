/* FMI 3.0 Co-Simulation interface of SeatSuspension, over the same instance
 * services as fmi2_cosim.c (fmu_instance.h): each function checks the call
 * (a live instance, allowed in its state: fmu_states.h) and forwards.
 *
 * What FMI 3.0 adds and this FMU declares: an importer that instantiates
 * with earlyReturnAllowed gets fmi3DoStep back early (earlyReturn = true,
 * lastSuccessfulTime at the contact) at the start of each stop impact; an
 * importer that gives an intermediateUpdate callback is called at every
 * internal point of a step, where it may read the outputs. FMI
 * 3.0 has no input derivatives: the input a_floor_rate (0: a_floor held
 * over the step) carries the slope that FMI 2.0's
 * fmi2SetRealInputDerivatives does. No event mode or clocks. The functions of the other interface types and of
 * the features not provided exist (an importer loads every symbol) and
 * refuse with the reason. */
#include <string.h>

#include "fmi3Functions.h"
#include "fmu_instance.h"
#include "fmu_states.h"

#define CHECK(c, allowed) CHECK_NAMED(c, __func__, allowed, fmi3Error)

/* ---- the importer's callbacks ----------------------------------------- */

static void log_adapter(const Instance *inst, FmuStatus status, const char *category, const char *message)
{
    ((fmi3LogMessageCallback)inst->importer_logger)(inst->env, (fmi3Status)status, category, message);
}

/* Intermediate update at an internal point of fmi3DoStep: the outputs
 * there may be read (intermediateVariableGetAllowed); no input is asked
 * for and no early return offered (canReturnEarlyAfterIntermediateUpdate =
 * false). */
static void intermediate_adapter(const Instance *inst, double t)
{
    fmi3Boolean early_requested = fmi3False;
    fmi3Float64 early_time = 0.0;
    ((fmi3IntermediateUpdateCallback)inst->importer_intermediate)(inst->env, t, fmi3False, fmi3True, fmi3True,
                                                                  fmi3False, &early_requested, &early_time);
}

/* ---- version, logging, lifecycle --------------------------------------- */

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[])
{
    CHECK(instance, MASK_fmi3SetDebugLogging);
    return (fmi3Status)fmu_set_debug_logging(inst, __func__, loggingOn, nCategories, categories);
}

static void refuse_instantiation(fmi3InstanceEnvironment env, fmi3LogMessageCallback logMessage, const char *text)
{
    if (logMessage) logMessage(env, fmi3Error, "logStatusError", text);
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    (void)instanceName, (void)instantiationToken, (void)resourcePath, (void)visible, (void)loggingOn;
    refuse_instantiation(instanceEnvironment, logMessage,
                         "fmi3InstantiateModelExchange: SeatSuspension is a Co-Simulation FMU only");
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible,
                                               fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instanceName, (void)instantiationToken, (void)resourcePath, (void)visible, (void)loggingOn;
    (void)clockUpdate, (void)lockPreemption, (void)unlockPreemption;
    refuse_instantiation(instanceEnvironment, logMessage,
                         "fmi3InstantiateScheduledExecution: SeatSuspension is a Co-Simulation FMU only");
    return NULL;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate)
{
    (void)resourcePath, (void)visible;
    if (!instanceName || !instanceName[0]) {
        refuse_instantiation(instanceEnvironment, logMessage, "fmi3InstantiateCoSimulation: missing instance name");
        return NULL;
    }
    if (!instantiationToken || strcmp(instantiationToken, MODEL_GUID) != 0) {
        refuse_instantiation(instanceEnvironment, logMessage,
                             "fmi3InstantiateCoSimulation: instantiationToken does not match this FMU's "
                             "modelDescription.xml");
        return NULL;
    }
    if (eventModeUsed) {
        refuse_instantiation(instanceEnvironment, logMessage,
                             "fmi3InstantiateCoSimulation: eventModeUsed, but the FMU has no event mode "
                             "(hasEventMode = false)");
        return NULL;
    }
    if (nRequiredIntermediateVariables > 0 && !requiredIntermediateVariables) {
        refuse_instantiation(instanceEnvironment, logMessage,
                             "fmi3InstantiateCoSimulation: requiredIntermediateVariables is NULL");
        return NULL;
    }
    for (size_t i = 0; i < nRequiredIntermediateVariables; i++)
        if (!fmu_is_output(requiredIntermediateVariables[i])) {
            refuse_instantiation(instanceEnvironment, logMessage,
                                 "fmi3InstantiateCoSimulation: a required intermediate variable is not an output "
                                 "(only the outputs have intermediateUpdate = true)");
            return NULL;
        }
    Instance proto;
    memset(&proto, 0, sizeof proto);
    proto.env = instanceEnvironment;
    if (logMessage) {
        proto.importer_logger = (void (*)(void))logMessage;
        proto.log_adapter = log_adapter;
    }
    proto.early_return_allowed = earlyReturnAllowed ? 1 : 0;
    proto.rate_is_input = 1;
    if (intermediateUpdate) {
        proto.importer_intermediate = (void (*)(void))intermediateUpdate;
        proto.intermediate_adapter = intermediate_adapter;
    }
    Instance *inst = fmu_instantiate(&proto, instanceName, loggingOn);
    if (!inst) refuse_instantiation(instanceEnvironment, logMessage, "fmi3InstantiateCoSimulation: out of memory");
    return inst;
}

void fmi3FreeInstance(fmi3Instance instance) { fmu_free_instance((Instance *)instance, fmu_free_states); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    CHECK(instance, MASK_fmi3EnterInitializationMode);
    const FmuStatus status =
        fmu_setup_experiment(inst, __func__, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime);
    if (status != FMU_OK) return (fmi3Status)status;
    return (fmi3Status)fmu_enter_initialization(inst);
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    CHECK(instance, MASK_fmi3ExitInitializationMode);
    return (fmi3Status)fmu_exit_initialization(inst); /* no event mode: straight into step mode */
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    CHECK(instance, MASK_fmi3Terminate);
    return (fmi3Status)fmu_terminate(inst);
}

fmi3Status fmi3Reset(fmi3Instance instance)
{
    CHECK(instance, MASK_fmi3Reset);
    return (fmi3Status)fmu_reset(inst);
}

/* ---- variables ---------------------------------------------------------- */

/* FMI 3.0 passes the number of values too: one per (scalar) variable. */
#define COUNT_MATCHES(nvr, nValues)                                                                          \
    if ((nValues) != (nvr))                                                                                  \
    return (fmi3Status)fmu_fail(inst, "%s: %lu values for %lu scalar variables", __func__,                   \
                                (unsigned long)(nValues), (unsigned long)(nvr))

/* In intermediate update mode only the outputs (intermediateUpdate = true). */
#define ONLY_OUTPUTS_IN_INTERMEDIATE_UPDATE(vr, nvr)                                                         \
    if (inst->state == ST_INTERMEDIATE && (vr))                                                              \
        for (size_t i_ = 0; i_ < (nvr); i_++)                                                                \
            if (!fmu_is_output((vr)[i_]))                                                                    \
                return (fmi3Status)fmu_fail(inst, "%s: value reference %u is not updated in intermediate "    \
                                            "update mode (only the outputs are)", __func__, (unsigned)(vr)[i_])

#define GET(type, vr, nvr, values, nValues)                                                                  \
    CHECK(instance, MASK_fmi3GetVariables);                                                                  \
    COUNT_MATCHES(nvr, nValues);                                                                             \
    ONLY_OUTPUTS_IN_INTERMEDIATE_UPDATE(vr, nvr);                                                            \
    return (fmi3Status)fmu_get_values(inst, __func__, type, vr, nvr, values, sizeof(fmi3Boolean))
#define SET(type, vr, nvr, values, nValues)                                                                  \
    CHECK(instance, MASK_fmi3SetVariables);                                                                  \
    COUNT_MATCHES(nvr, nValues);                                                                             \
    return (fmi3Status)fmu_set_values(inst, __func__, type, vr, nvr, values, sizeof(fmi3Boolean))

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues)
{
    GET(VT_REAL, valueReferences, nValueReferences, values, nValues);
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        fmi3Int32 values[], size_t nValues)
{
    GET(VT_INTEGER, valueReferences, nValueReferences, values, nValues);
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Boolean values[], size_t nValues)
{
    GET(VT_BOOLEAN, valueReferences, nValueReferences, values, nValues);
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues)
{
    SET(VT_REAL, valueReferences, nValueReferences, values, nValues);
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        const fmi3Int32 values[], size_t nValues)
{
    SET(VT_INTEGER, valueReferences, nValueReferences, values, nValues);
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Boolean values[], size_t nValues)
{
    SET(VT_BOOLEAN, valueReferences, nValueReferences, values, nValues);
}

/* The functions below take arguments they never read: they refuse, or
 * accept an empty call. */
#if defined(__GNUC__)
#pragma GCC diagnostic ignored "-Wunused-parameter"
#endif

/* The types the FMU has no variables of: an empty call is fine, any value
 * reference is not one of that type. */
#define NO_VARIABLES_OF(name, mask, what, ...)                                                               \
    fmi3Status name(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, \
                    __VA_ARGS__)                                                                             \
    {                                                                                                        \
        CHECK(instance, mask);                                                                               \
        if (nValueReferences == 0) return fmi3OK;                                                            \
        return (fmi3Status)fmu_fail(inst, "%s: the FMU has no %s variables (value reference %u)", __func__,  \
                                    what, valueReferences ? (unsigned)valueReferences[0] : 0u);              \
    }

NO_VARIABLES_OF(fmi3GetFloat32, MASK_fmi3GetVariables, "Float32", fmi3Float32 values[], size_t nValues)
NO_VARIABLES_OF(fmi3GetInt8, MASK_fmi3GetVariables, "Int8", fmi3Int8 values[], size_t nValues)
NO_VARIABLES_OF(fmi3GetUInt8, MASK_fmi3GetVariables, "UInt8", fmi3UInt8 values[], size_t nValues)
NO_VARIABLES_OF(fmi3GetInt16, MASK_fmi3GetVariables, "Int16", fmi3Int16 values[], size_t nValues)
NO_VARIABLES_OF(fmi3GetUInt16, MASK_fmi3GetVariables, "UInt16", fmi3UInt16 values[], size_t nValues)
NO_VARIABLES_OF(fmi3GetUInt32, MASK_fmi3GetVariables, "UInt32", fmi3UInt32 values[], size_t nValues)
NO_VARIABLES_OF(fmi3GetInt64, MASK_fmi3GetVariables, "Int64", fmi3Int64 values[], size_t nValues)
NO_VARIABLES_OF(fmi3GetUInt64, MASK_fmi3GetVariables, "UInt64", fmi3UInt64 values[], size_t nValues)
NO_VARIABLES_OF(fmi3GetString, MASK_fmi3GetVariables, "String", fmi3String values[], size_t nValues)
NO_VARIABLES_OF(fmi3GetBinary, MASK_fmi3GetVariables, "Binary", size_t valueSizes[], fmi3Binary values[],
                size_t nValues)
NO_VARIABLES_OF(fmi3GetClock, MASK_fmi3GetVariables, "Clock", fmi3Clock values[])
NO_VARIABLES_OF(fmi3SetFloat32, MASK_fmi3SetVariables, "Float32", const fmi3Float32 values[], size_t nValues)
NO_VARIABLES_OF(fmi3SetInt8, MASK_fmi3SetVariables, "Int8", const fmi3Int8 values[], size_t nValues)
NO_VARIABLES_OF(fmi3SetUInt8, MASK_fmi3SetVariables, "UInt8", const fmi3UInt8 values[], size_t nValues)
NO_VARIABLES_OF(fmi3SetInt16, MASK_fmi3SetVariables, "Int16", const fmi3Int16 values[], size_t nValues)
NO_VARIABLES_OF(fmi3SetUInt16, MASK_fmi3SetVariables, "UInt16", const fmi3UInt16 values[], size_t nValues)
NO_VARIABLES_OF(fmi3SetUInt32, MASK_fmi3SetVariables, "UInt32", const fmi3UInt32 values[], size_t nValues)
NO_VARIABLES_OF(fmi3SetInt64, MASK_fmi3SetVariables, "Int64", const fmi3Int64 values[], size_t nValues)
NO_VARIABLES_OF(fmi3SetUInt64, MASK_fmi3SetVariables, "UInt64", const fmi3UInt64 values[], size_t nValues)
NO_VARIABLES_OF(fmi3SetString, MASK_fmi3SetVariables, "String", const fmi3String values[], size_t nValues)
NO_VARIABLES_OF(fmi3SetBinary, MASK_fmi3SetVariables, "Binary", const size_t valueSizes[],
                const fmi3Binary values[], size_t nValues)
NO_VARIABLES_OF(fmi3SetClock, MASK_fmi3SetVariables, "Clock", const fmi3Clock values[])

/* ---- FMU state ---------------------------------------------------------- */

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    CHECK(instance, MASK_fmi3FMUState);
    return (fmi3Status)fmu_get_state(inst, __func__, FMUState);
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{
    CHECK(instance, MASK_fmi3FMUState);
    return (fmi3Status)fmu_set_state(inst, __func__, FMUState);
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    CHECK(instance, MASK_fmi3FMUState);
    return (fmi3Status)fmu_free_state(inst, __func__, FMUState);
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size)
{
    CHECK(instance, MASK_fmi3FMUState);
    return (fmi3Status)fmu_serialized_state_size(inst, __func__, FMUState, size);
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[],
                                 size_t size)
{
    CHECK(instance, MASK_fmi3FMUState);
    return (fmi3Status)fmu_serialize_state(inst, __func__, FMUState, serializedState, size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState)
{
    CHECK(instance, MASK_fmi3FMUState);
    return (fmi3Status)fmu_deserialize_state(inst, __func__, serializedState, size, FMUState);
}

/* ---- co-simulation ---------------------------------------------------- */

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues)
{
    CHECK(instance, MASK_fmi3GetOutputDerivatives);
    (void)valueReferences, (void)orders, (void)values, (void)nValues;
    if (nValueReferences == 0) return fmi3OK;
    return (fmi3Status)fmu_fail(inst, "fmi3GetOutputDerivatives: not provided (maxOutputDerivativeOrder = 0)");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                      fmi3Float64 *lastSuccessfulTime)
{
    CHECK(instance, MASK_fmi3DoStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!eventHandlingNeeded || !terminateSimulation || !earlyReturn || !lastSuccessfulTime)
        return (fmi3Status)fmu_fail(inst, "fmi3DoStep: an output argument is NULL");
    int early = 0;
    const FmuStatus status =
        fmu_do_step(inst, __func__, currentCommunicationPoint, communicationStepSize, &early);
    *eventHandlingNeeded = fmi3False; /* no event mode */
    *terminateSimulation = fmi3False; /* the FMU never asks to stop the simulation */
    *earlyReturn = early ? fmi3True : fmi3False;
    *lastSuccessfulTime = inst->solver.t; /* the step's end, the contact, or after a discard the step's start */
    return (fmi3Status)status;
}

/* ---- what the FMU does not provide ------------------------------------ */

#define NOT_PROVIDED(name, why, ...)                                                                         \
    fmi3Status name(fmi3Instance instance, __VA_ARGS__)                                                      \
    {                                                                                                        \
        CHECK(instance, MASK_fmi3NotProvided);                                                               \
        return (fmi3Status)fmu_fail(inst, "%s: not provided (%s)", __func__, why);                           \
    }
#define NOT_PROVIDED0(name, why)                                                                             \
    fmi3Status name(fmi3Instance instance)                                                                   \
    {                                                                                                        \
        CHECK(instance, MASK_fmi3NotProvided);                                                               \
        return (fmi3Status)fmu_fail(inst, "%s: not provided (%s)", __func__, why);                           \
    }

#define NO_EVENT_MODE "hasEventMode = false"
#define CS_ONLY "a Co-Simulation FMU only"
#define NO_CLOCKS "the FMU has no clocks"

NOT_PROVIDED0(fmi3EnterEventMode, NO_EVENT_MODE)
NOT_PROVIDED0(fmi3EnterStepMode, NO_EVENT_MODE)
NOT_PROVIDED0(fmi3EnterConfigurationMode, "the FMU has no structural parameters")
NOT_PROVIDED0(fmi3ExitConfigurationMode, "the FMU has no structural parameters")
NOT_PROVIDED0(fmi3EvaluateDiscreteStates, NO_EVENT_MODE)
NOT_PROVIDED(fmi3UpdateDiscreteStates, NO_EVENT_MODE, fmi3Boolean *discreteStatesNeedUpdate,
             fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
             fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
             fmi3Float64 *nextEventTime)
NOT_PROVIDED(fmi3GetNumberOfVariableDependencies, "providesPerElementDependencies = false",
             fmi3ValueReference valueReference, size_t *nDependencies)
NOT_PROVIDED(fmi3GetVariableDependencies, "providesPerElementDependencies = false", fmi3ValueReference dependent,
             size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
             size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[], size_t nDependencies)
NOT_PROVIDED(fmi3GetDirectionalDerivative, "providesDirectionalDerivatives = false",
             const fmi3ValueReference unknowns[], size_t nUnknowns, const fmi3ValueReference knowns[],
             size_t nKnowns, const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[],
             size_t nSensitivity)
NOT_PROVIDED(fmi3GetAdjointDerivative, "providesAdjointDerivatives = false", const fmi3ValueReference unknowns[],
             size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
             size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
NOT_PROVIDED(fmi3GetIntervalDecimal, NO_CLOCKS, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[])
NOT_PROVIDED(fmi3GetIntervalFraction, NO_CLOCKS, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
             fmi3IntervalQualifier qualifiers[])
NOT_PROVIDED(fmi3GetShiftDecimal, NO_CLOCKS, const fmi3ValueReference valueReferences[], size_t nValueReferences,
             fmi3Float64 shifts[])
NOT_PROVIDED(fmi3GetShiftFraction, NO_CLOCKS, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[])
NOT_PROVIDED(fmi3SetIntervalDecimal, NO_CLOCKS, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, const fmi3Float64 intervals[])
NOT_PROVIDED(fmi3SetIntervalFraction, NO_CLOCKS, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
NOT_PROVIDED(fmi3SetShiftDecimal, NO_CLOCKS, const fmi3ValueReference valueReferences[], size_t nValueReferences,
             const fmi3Float64 shifts[])
NOT_PROVIDED(fmi3SetShiftFraction, NO_CLOCKS, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
NOT_PROVIDED(fmi3ActivateModelPartition, NO_CLOCKS, fmi3ValueReference clockReference, fmi3Float64 activationTime)
NOT_PROVIDED0(fmi3EnterContinuousTimeMode, CS_ONLY)
NOT_PROVIDED(fmi3CompletedIntegratorStep, CS_ONLY, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
             fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation)
NOT_PROVIDED(fmi3SetTime, CS_ONLY, fmi3Float64 time)
NOT_PROVIDED(fmi3SetContinuousStates, CS_ONLY, const fmi3Float64 continuousStates[], size_t nContinuousStates)
NOT_PROVIDED(fmi3GetContinuousStateDerivatives, CS_ONLY, fmi3Float64 derivatives[], size_t nContinuousStates)
NOT_PROVIDED(fmi3GetEventIndicators, CS_ONLY, fmi3Float64 eventIndicators[], size_t nEventIndicators)
NOT_PROVIDED(fmi3GetContinuousStates, CS_ONLY, fmi3Float64 continuousStates[], size_t nContinuousStates)
NOT_PROVIDED(fmi3GetNominalsOfContinuousStates, CS_ONLY, fmi3Float64 nominals[], size_t nContinuousStates)
NOT_PROVIDED(fmi3GetNumberOfEventIndicators, CS_ONLY, size_t *nEventIndicators)
NOT_PROVIDED(fmi3GetNumberOfContinuousStates, CS_ONLY, size_t *nContinuousStates)
