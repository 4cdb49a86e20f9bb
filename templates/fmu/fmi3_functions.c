/* fmi3_functions.c - FMI 3.0 co-simulation entry points over fmu_core.
 *
 * Our FMUs are Co-Simulation only, without Event Mode, early return, clocks,
 * FMU states or derivatives, and expose Float64 scalars only.  Everything
 * else is rejected with a log message and fmi3Error (or NULL for the
 * instantiation functions).  A NULL instance never crashes: every function
 * taking one returns fmi3Error for it (fmi3FreeInstance ignores it).
 */
#include "fmi3Functions.h"
#include "fmu_core.h"

#include <stdio.h>
#include <stdlib.h>

#define FMU(instance) ((FmuInstance *)(instance))
#define CHECK_INSTANCE(instance)                  \
    do {                                          \
        if ((instance) == NULL) return fmi3Error; \
    } while (0)

/* What the FMI 3 logger adapter needs from the importer.  ISO C forbids
 * converting a function pointer to void *, so FmuInstance.host points at this
 * small struct (calloc'ed in fmi3InstantiateCoSimulation, freed in
 * fmi3FreeInstance) instead of at the callback itself. */
typedef struct {
    fmi3LogMessageCallback log_message;
} Fmi3Host;

/* FmuStatus and fmi3Status use the same numbering; map explicitly anyway. */
static fmi3Status to_fmi3(FmuStatus status) {
    switch (status) {
    case FMU_OK: return fmi3OK;
    case FMU_WARNING: return fmi3Warning;
    case FMU_DISCARD: return fmi3Discard;
    case FMU_ERROR: return fmi3Error;
    case FMU_FATAL: return fmi3Fatal;
    default: return fmi3Error;
    }
}

/* The FmuLogger handed to fmu_instantiate. */
static void fmi3_logger(const FmuInstance *instance, FmuStatus status, const char *category, const char *message) {
    const Fmi3Host *host = (const Fmi3Host *)instance->host;
    if (host != NULL && host->log_message != NULL)
        host->log_message(instance->host_environment, to_fmi3(status), category, message);
}

/* For failures before an instance exists (nothing to fmu_log on).  Errors
 * are reported whatever loggingOn says, as fmu_log does. */
static void log_without_instance(fmi3LogMessageCallback logMessage, fmi3InstanceEnvironment instanceEnvironment,
                                 fmi3String instanceName, const char *function, const char *message) {
    char text[512];
    if (logMessage == NULL) return;
    snprintf(text, sizeof text, "%s: %s: %s",
             instanceName != NULL && instanceName[0] != '\0' ? instanceName : "(unnamed)", function, message);
    logMessage(instanceEnvironment, fmi3Error, "logStatusError", text);
}

static fmi3Status unsupported(fmi3Instance instance, const char *function) {
    CHECK_INSTANCE(instance);
    return to_fmi3(fmu_unsupported(FMU(instance), function));
}

/* All our variables are scalars: one value per value reference. */
static int scalar_counts(FmuInstance *instance, const char *function, size_t nValueReferences, size_t nValues) {
    if (nValues == nValueReferences) return 1;
    fmu_refuse(instance, "%s: nValues (%lu) must equal nValueReferences (%lu): all variables of this FMU are scalars",
               function, (unsigned long)nValues, (unsigned long)nValueReferences);
    return 0;
}

/* ---- Inquire version number, set debug logging ------------------------- */

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    CHECK_INSTANCE(instance);
    (void)nCategories;
    (void)categories;
    if (!fmu_allowed(FMU(instance), "fmi3SetDebugLogging", STATES_ANY)) return fmi3Error;
    FMU(instance)->logging_on = loggingOn ? 1 : 0;
    return fmi3OK;
}

/* ---- Creation and destruction of instances ----------------------------- */

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    log_without_instance(logMessage, instanceEnvironment, instanceName, "fmi3InstantiateModelExchange",
                         "Model Exchange is not supported by this FMU (Co-Simulation only)");
    return NULL;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    static const char function[] = "fmi3InstantiateCoSimulation";
    Fmi3Host *host;
    FmuInstance *instance;
    (void)visible;
    /* The intermediate update callback is never called (no early return,
     * no intermediate variable access), so these need no checking. */
    (void)requiredIntermediateVariables;
    (void)nRequiredIntermediateVariables;
    (void)intermediateUpdate;
    if (instanceName == NULL || instanceName[0] == '\0') {
        log_without_instance(logMessage, instanceEnvironment, instanceName, function,
                             "instanceName must be a non-empty string");
        return NULL;
    }
    if (eventModeUsed) {
        log_without_instance(logMessage, instanceEnvironment, instanceName, function,
                             "eventModeUsed = true is not supported by this FMU (hasEventMode = false)");
        return NULL;
    }
    if (earlyReturnAllowed) {
        log_without_instance(logMessage, instanceEnvironment, instanceName, function,
                             "earlyReturnAllowed = true is not supported by this FMU");
        return NULL;
    }
    host = (Fmi3Host *)calloc(1, sizeof *host);
    if (host == NULL) {
        log_without_instance(logMessage, instanceEnvironment, instanceName, function, "out of memory");
        return NULL;
    }
    host->log_message = logMessage;
    /* fmu_instantiate checks the instantiation token (and logs a mismatch). */
    instance = fmu_instantiate(instanceName, instantiationToken, resourcePath, 0, fmi3_logger, host,
                               instanceEnvironment, loggingOn ? 1 : 0, calloc, free);
    if (instance == NULL) {
        free(host);
        return NULL;
    }
    return instance;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    (void)clockUpdate;
    (void)lockPreemption;
    (void)unlockPreemption;
    log_without_instance(logMessage, instanceEnvironment, instanceName, "fmi3InstantiateScheduledExecution",
                         "Scheduled Execution is not supported by this FMU (Co-Simulation only)");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) {
    void *host;
    if (instance == NULL) return;
    host = (void *)FMU(instance)->host; /* our own calloc'ed Fmi3Host */
    fmu_free(FMU(instance));
    free(host);
}

/* ---- Initialization, events, termination, reset ------------------------ */

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    FmuStatus status, init;
    CHECK_INSTANCE(instance);
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    status = fmu_setup(FMU(instance), startTime);
    if (status > FMU_WARNING) return to_fmi3(status);
    init = fmu_enter_initialization(FMU(instance));
    return to_fmi3(init > status ? init : status);
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    CHECK_INSTANCE(instance);
    return to_fmi3(fmu_exit_initialization(FMU(instance)));
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) { return unsupported(instance, "fmi3EnterEventMode"); }

fmi3Status fmi3Terminate(fmi3Instance instance) {
    CHECK_INSTANCE(instance);
    return to_fmi3(fmu_terminate(FMU(instance)));
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    CHECK_INSTANCE(instance);
    return to_fmi3(fmu_reset(FMU(instance)));
}

/* ---- Getting and setting variable values ------------------------------- */

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues) {
    CHECK_INSTANCE(instance);
    if (!scalar_counts(FMU(instance), "fmi3GetFloat64", nValueReferences, nValues)) return fmi3Error;
    return to_fmi3(fmu_get_real(FMU(instance), valueReferences, nValueReferences, values));
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues) {
    CHECK_INSTANCE(instance);
    if (!scalar_counts(FMU(instance), "fmi3SetFloat64", nValueReferences, nValues)) return fmi3Error;
    return to_fmi3(fmu_set_real(FMU(instance), valueReferences, nValueReferences, values));
}

/* Types this FMU has no variables of: fine for zero value references. */
#define NO_VARIABLES(name, qualifier, type)                                                                 \
    fmi3Status name(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, \
                    qualifier type values[], size_t nValues) {                                               \
        CHECK_INSTANCE(instance);                                                                            \
        (void)valueReferences;                                                                               \
        (void)values;                                                                                        \
        (void)nValues;                                                                                       \
        return to_fmi3(fmu_no_variables(FMU(instance), #name, nValueReferences));                            \
    }

NO_VARIABLES(fmi3GetFloat32, , fmi3Float32)
NO_VARIABLES(fmi3GetInt8, , fmi3Int8)
NO_VARIABLES(fmi3GetUInt8, , fmi3UInt8)
NO_VARIABLES(fmi3GetInt16, , fmi3Int16)
NO_VARIABLES(fmi3GetUInt16, , fmi3UInt16)
NO_VARIABLES(fmi3GetInt32, , fmi3Int32)
NO_VARIABLES(fmi3GetUInt32, , fmi3UInt32)
NO_VARIABLES(fmi3GetInt64, , fmi3Int64)
NO_VARIABLES(fmi3GetUInt64, , fmi3UInt64)
NO_VARIABLES(fmi3GetBoolean, , fmi3Boolean)
NO_VARIABLES(fmi3GetString, , fmi3String)

NO_VARIABLES(fmi3SetFloat32, const, fmi3Float32)
NO_VARIABLES(fmi3SetInt8, const, fmi3Int8)
NO_VARIABLES(fmi3SetUInt8, const, fmi3UInt8)
NO_VARIABLES(fmi3SetInt16, const, fmi3Int16)
NO_VARIABLES(fmi3SetUInt16, const, fmi3UInt16)
NO_VARIABLES(fmi3SetInt32, const, fmi3Int32)
NO_VARIABLES(fmi3SetUInt32, const, fmi3UInt32)
NO_VARIABLES(fmi3SetInt64, const, fmi3Int64)
NO_VARIABLES(fmi3SetUInt64, const, fmi3UInt64)
NO_VARIABLES(fmi3SetBoolean, const, fmi3Boolean)
NO_VARIABLES(fmi3SetString, const, fmi3String)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         size_t valueSizes[], fmi3Binary values[], size_t nValues) {
    CHECK_INSTANCE(instance);
    (void)valueReferences;
    (void)valueSizes;
    (void)values;
    (void)nValues;
    return to_fmi3(fmu_no_variables(FMU(instance), "fmi3GetBinary", nValueReferences));
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         const size_t valueSizes[], const fmi3Binary values[], size_t nValues) {
    CHECK_INSTANCE(instance);
    (void)valueReferences;
    (void)valueSizes;
    (void)values;
    (void)nValues;
    return to_fmi3(fmu_no_variables(FMU(instance), "fmi3SetBinary", nValueReferences));
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        fmi3Clock values[]) {
    CHECK_INSTANCE(instance);
    (void)valueReferences;
    (void)values;
    return to_fmi3(fmu_no_variables(FMU(instance), "fmi3GetClock", nValueReferences));
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        const fmi3Clock values[]) {
    CHECK_INSTANCE(instance);
    (void)valueReferences;
    (void)values;
    return to_fmi3(fmu_no_variables(FMU(instance), "fmi3SetClock", nValueReferences));
}

/* ---- Variable dependency information (not provided) -------------------- */

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    (void)valueReference;
    (void)nDependencies;
    return unsupported(instance, "fmi3GetNumberOfVariableDependencies");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies) {
    (void)dependent;
    (void)elementIndicesOfDependent;
    (void)independents;
    (void)elementIndicesOfIndependents;
    (void)dependencyKinds;
    (void)nDependencies;
    return unsupported(instance, "fmi3GetVariableDependencies");
}

/* ---- FMU state (canGetAndSetFMUState = false) -------------------------- */

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    (void)FMUState;
    return unsupported(instance, "fmi3GetFMUState");
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
    (void)FMUState;
    return unsupported(instance, "fmi3SetFMUState");
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    (void)FMUState;
    return unsupported(instance, "fmi3FreeFMUState");
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size) {
    (void)FMUState;
    (void)size;
    return unsupported(instance, "fmi3SerializedFMUStateSize");
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[],
                                 size_t size) {
    (void)FMUState;
    (void)serializedState;
    (void)size;
    return unsupported(instance, "fmi3SerializeFMUState");
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState) {
    (void)serializedState;
    (void)size;
    (void)FMUState;
    return unsupported(instance, "fmi3DeserializeFMUState");
}

/* ---- Partial derivatives (not provided) -------------------------------- */

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                        size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns,
                                        const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[],
                                        size_t nSensitivity) {
    (void)unknowns;
    (void)nUnknowns;
    (void)knowns;
    (void)nKnowns;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    return unsupported(instance, "fmi3GetDirectionalDerivative");
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)unknowns;
    (void)nUnknowns;
    (void)knowns;
    (void)nKnowns;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    return unsupported(instance, "fmi3GetAdjointDerivative");
}

/* ---- Configuration mode (no structural parameters) --------------------- */

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    return unsupported(instance, "fmi3EnterConfigurationMode");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    return unsupported(instance, "fmi3ExitConfigurationMode");
}

/* ---- Clocks (none) ----------------------------------------------------- */

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)intervals;
    (void)qualifiers;
    return unsupported(instance, "fmi3GetIntervalDecimal");
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    (void)qualifiers;
    return unsupported(instance, "fmi3GetIntervalFraction");
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, fmi3Float64 shifts[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)shifts;
    return unsupported(instance, "fmi3GetShiftDecimal");
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    return unsupported(instance, "fmi3GetShiftFraction");
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, const fmi3Float64 intervals[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)intervals;
    return unsupported(instance, "fmi3SetIntervalDecimal");
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    return unsupported(instance, "fmi3SetIntervalFraction");
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, const fmi3Float64 shifts[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)shifts;
    return unsupported(instance, "fmi3SetShiftDecimal");
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, const fmi3UInt64 counters[],
                                const fmi3UInt64 resolutions[]) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    return unsupported(instance, "fmi3SetShiftFraction");
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
    return unsupported(instance, "fmi3EvaluateDiscreteStates");
}

/* No discrete states and no events: a no-op that reports "nothing to do".
 * Strictly this belongs to Event Mode, which our FMUs never enter; it is
 * accepted after fmi3ExitInitializationMode (Step Mode, STATE_STEP_COMPLETE)
 * for importers that iterate events there anyway, and is an error elsewhere. */
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    CHECK_INSTANCE(instance);
    if (discreteStatesNeedUpdate != NULL) *discreteStatesNeedUpdate = fmi3False;
    if (terminateSimulation != NULL) *terminateSimulation = fmi3False;
    if (nominalsOfContinuousStatesChanged != NULL) *nominalsOfContinuousStatesChanged = fmi3False;
    if (valuesOfContinuousStatesChanged != NULL) *valuesOfContinuousStatesChanged = fmi3False;
    if (nextEventTimeDefined != NULL) *nextEventTimeDefined = fmi3False;
    if (nextEventTime != NULL) *nextEventTime = 0.0;
    if (!fmu_allowed(FMU(instance), "fmi3UpdateDiscreteStates", STATE_STEP_COMPLETE)) return fmi3Error;
    return fmi3OK;
}

/* ---- Model Exchange (not supported) ------------------------------------ */

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    return unsupported(instance, "fmi3EnterContinuousTimeMode");
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    (void)noSetFMUStatePriorToCurrentPoint;
    (void)enterEventMode;
    (void)terminateSimulation;
    return unsupported(instance, "fmi3CompletedIntegratorStep");
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    (void)time;
    return unsupported(instance, "fmi3SetTime");
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    (void)continuousStates;
    (void)nContinuousStates;
    return unsupported(instance, "fmi3SetContinuousStates");
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates) {
    (void)derivatives;
    (void)nContinuousStates;
    return unsupported(instance, "fmi3GetContinuousStateDerivatives");
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators) {
    (void)eventIndicators;
    (void)nEventIndicators;
    return unsupported(instance, "fmi3GetEventIndicators");
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    (void)continuousStates;
    (void)nContinuousStates;
    return unsupported(instance, "fmi3GetContinuousStates");
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                             size_t nContinuousStates) {
    (void)nominals;
    (void)nContinuousStates;
    return unsupported(instance, "fmi3GetNominalsOfContinuousStates");
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators) {
    (void)nEventIndicators;
    return unsupported(instance, "fmi3GetNumberOfEventIndicators");
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates) {
    (void)nContinuousStates;
    return unsupported(instance, "fmi3GetNumberOfContinuousStates");
}

/* ---- Co-Simulation ----------------------------------------------------- */

fmi3Status fmi3EnterStepMode(fmi3Instance instance) { return unsupported(instance, "fmi3EnterStepMode"); }

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues) {
    (void)valueReferences;
    (void)nValueReferences;
    (void)orders;
    (void)values;
    (void)nValues;
    return unsupported(instance, "fmi3GetOutputDerivatives");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                      fmi3Float64 *lastSuccessfulTime) {
    FmuStatus status;
    CHECK_INSTANCE(instance);
    (void)noSetFMUStatePriorToCurrentPoint;
    status = fmu_do_step(FMU(instance), currentCommunicationPoint, communicationStepSize);
    if (eventHandlingNeeded != NULL) *eventHandlingNeeded = fmi3False;
    if (terminateSimulation != NULL) *terminateSimulation = fmi3False;
    if (earlyReturn != NULL) *earlyReturn = fmi3False;
    if (lastSuccessfulTime != NULL) *lastSuccessfulTime = FMU(instance)->time;
    return to_fmi3(status);
}

/* ---- Scheduled Execution (not supported) ------------------------------- */

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
    (void)clockReference;
    (void)activationTime;
    return unsupported(instance, "fmi3ActivateModelPartition");
}
