/* Where each FMI function may be called: one mask of co-simulation states
 * (fmu_instance.h) per function, for FMI 2.0 (tests/fmi2_states.json holds
 * the same table, with the standard's own where the FMU accepts fewer) and
 * FMI 3.0. The API files check a call against its mask and forward. */
#ifndef SEAT_FMU_STATES_H
#define SEAT_FMU_STATES_H

#include "fmu_instance.h"

/* ---- FMI 2.0 Co-Simulation ---- */
#define MASK_fmi2SetDebugLogging ST_ANY_BUT_FATAL
#define MASK_fmi2SetupExperiment ST_INSTANTIATED
#define MASK_fmi2EnterInitializationMode ST_INSTANTIATED
#define MASK_fmi2ExitInitializationMode ST_INIT
#define MASK_fmi2Terminate (ST_STEP | ST_STEP_FAILED)
#define MASK_fmi2Reset ST_ANY_BUT_FATAL
#define MASK_fmi2GetVariables ST_READABLE
#define MASK_fmi2SetVariables (ST_INSTANTIATED | ST_INIT | ST_STEP)
#define MASK_fmi2FMUstate ST_ANY_BUT_FATAL
#define MASK_fmi2GetDirectionalDerivative ST_ANY_BUT_FATAL /* refused with the reason: not provided */
#define MASK_fmi2SetRealInputDerivatives (ST_INSTANTIATED | ST_INIT | ST_STEP)
#define MASK_fmi2GetRealOutputDerivatives (ST_STEP | ST_TERMINATED | ST_ERROR | ST_STEP_FAILED)
#define MASK_fmi2DoStep ST_STEP
#define MASK_fmi2CancelStep ST_ANY_BUT_FATAL /* refused with the reason: no step in progress */
#define MASK_fmi2GetStatus (ST_STEP | ST_TERMINATED | ST_STEP_FAILED)

/* ---- FMI 3.0 Co-Simulation (no event mode, no clocks) ---- */
#define MASK_fmi3SetDebugLogging (ST_ANY_BUT_FATAL | ST_INTERMEDIATE)
#define MASK_fmi3EnterInitializationMode ST_INSTANTIATED
#define MASK_fmi3ExitInitializationMode ST_INIT
#define MASK_fmi3Terminate (ST_STEP | ST_STEP_FAILED)
#define MASK_fmi3Reset ST_ANY_BUT_FATAL
#define MASK_fmi3GetVariables (ST_READABLE | ST_INTERMEDIATE) /* in intermediate update: outputs only */
#define MASK_fmi3SetVariables (ST_INSTANTIATED | ST_INIT | ST_STEP)
#define MASK_fmi3FMUState ST_ANY_BUT_FATAL
#define MASK_fmi3NotProvided ST_ANY_BUT_FATAL /* refused with the reason: not provided */
#define MASK_fmi3GetOutputDerivatives (ST_STEP | ST_TERMINATED | ST_ERROR | ST_STEP_FAILED)
#define MASK_fmi3DoStep ST_STEP


#endif
