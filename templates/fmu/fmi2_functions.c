/* fmi2_functions.c - FMI 2.0 co-simulation entry points over fmu_core. */
#include "fmi2Functions.h"
#include "fmu_core.h"

#define INSTANCE ((FmuInstance *)c)
#define CHECK_INSTANCE(c) \
    if ((c) == NULL) return fmi2Error

static void fmi2_logger(const FmuInstance *instance, FmuStatus status, const char *category, const char *message) {
    const fmi2CallbackFunctions *functions = (const fmi2CallbackFunctions *)instance->host;
    if (functions != NULL && functions->logger != NULL)
        functions->logger(instance->host_environment, instance->name, (fmi2Status)status, category, "%s", message);
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    CHECK_INSTANCE(c);
    (void)nCategories;
    (void)categories;
    if (!fmu_allowed(INSTANCE, "fmi2SetDebugLogging", STATES_ANY)) return fmi2Error;
    INSTANCE->logging_on = loggingOn ? 1 : 0;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    (void)visible;
    if (functions == NULL || functions->allocateMemory == NULL || functions->freeMemory == NULL) return NULL;
    if (fmuType != fmi2CoSimulation) {
        if (functions->logger != NULL)
            functions->logger(functions->componentEnvironment, instanceName, fmi2Error, "logStatusError",
                              "%s", "this FMU supports co-simulation only");
        return NULL;
    }
    return fmu_instantiate(instanceName, fmuGUID, fmuResourceLocation, 1, fmi2_logger, functions,
                           functions->componentEnvironment, loggingOn ? 1 : 0, functions->allocateMemory,
                           functions->freeMemory);
}

void fmi2FreeInstance(fmi2Component c) { fmu_free(INSTANCE); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    CHECK_INSTANCE(c);
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    return (fmi2Status)fmu_setup(INSTANCE, startTime);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    CHECK_INSTANCE(c);
    return (fmi2Status)fmu_enter_initialization(INSTANCE);
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    CHECK_INSTANCE(c);
    return (fmi2Status)fmu_exit_initialization(INSTANCE);
}

fmi2Status fmi2Terminate(fmi2Component c) {
    CHECK_INSTANCE(c);
    return (fmi2Status)fmu_terminate(INSTANCE);
}

fmi2Status fmi2Reset(fmi2Component c) {
    CHECK_INSTANCE(c);
    return (fmi2Status)fmu_reset(INSTANCE);
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    CHECK_INSTANCE(c);
    return (fmi2Status)fmu_get_real(INSTANCE, vr, nvr, value);
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    CHECK_INSTANCE(c);
    return (fmi2Status)fmu_set_real(INSTANCE, vr, nvr, value);
}

#define NO_VARIABLES(name, type, qualifier)                                                      \
    fmi2Status name(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, qualifier type value[]) { \
        CHECK_INSTANCE(c);                                                                       \
        (void)vr;                                                                                \
        (void)value;                                                                             \
        return (fmi2Status)fmu_no_variables(INSTANCE, #name, nvr);                               \
    }

NO_VARIABLES(fmi2GetInteger, fmi2Integer, )
NO_VARIABLES(fmi2GetBoolean, fmi2Boolean, )
NO_VARIABLES(fmi2GetString, fmi2String, )
NO_VARIABLES(fmi2SetInteger, fmi2Integer, const)
NO_VARIABLES(fmi2SetBoolean, fmi2Boolean, const)
NO_VARIABLES(fmi2SetString, fmi2String, const)

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    CHECK_INSTANCE(c);
    (void)noSetFMUStatePriorToCurrentPoint;
    return (fmi2Status)fmu_do_step(INSTANCE, currentCommunicationPoint, communicationStepSize);
}

/* The status inquiries: allowed once initialization started (else fmi2Error, as for every function called in
 * a wrong state, and for a NULL value); a status kind this FMU does not provide gives fmi2Discard (FMI 2.0,
 * 4.2.3), the state unchanged.  can_inquire: 1 if the inquiry may be answered, else the error is logged. */
static int can_inquire(FmuInstance *instance, const char *function, const void *value) {
    if (!fmu_allowed(instance, function, STATES_GET)) return 0;
    if (value != NULL) return 1;
    fmu_refuse(instance, "%s: value is NULL", function);
    return 0;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    CHECK_INSTANCE(c);
    if (!can_inquire(INSTANCE, "fmi2GetStatus", value)) return fmi2Error;
    if (s == fmi2DoStepStatus) {
        *value = INSTANCE->state == STATE_ERROR ? fmi2Error : fmi2OK;
        return fmi2OK;
    }
    return (fmi2Status)fmu_not_available(INSTANCE, "fmi2GetStatus for this status kind");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    CHECK_INSTANCE(c);
    if (!can_inquire(INSTANCE, "fmi2GetRealStatus", value)) return fmi2Error;
    if (s == fmi2LastSuccessfulTime) {
        *value = INSTANCE->time;
        return fmi2OK;
    }
    return (fmi2Status)fmu_not_available(INSTANCE, "fmi2GetRealStatus for this status kind");
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    CHECK_INSTANCE(c);
    (void)s;
    if (!can_inquire(INSTANCE, "fmi2GetIntegerStatus", value)) return fmi2Error;
    return (fmi2Status)fmu_not_available(INSTANCE, "fmi2GetIntegerStatus");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    CHECK_INSTANCE(c);
    if (!can_inquire(INSTANCE, "fmi2GetBooleanStatus", value)) return fmi2Error;
    if (s == fmi2Terminated) {
        *value = fmi2False;
        return fmi2OK;
    }
    return (fmi2Status)fmu_not_available(INSTANCE, "fmi2GetBooleanStatus for this status kind");
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    CHECK_INSTANCE(c);
    (void)s;
    if (!can_inquire(INSTANCE, "fmi2GetStringStatus", value)) return fmi2Error;
    return (fmi2Status)fmu_not_available(INSTANCE, "fmi2GetStringStatus");
}

/* Not supported (capability flags say so in modelDescription.xml): log and fail. */
fmi2Status fmi2CancelStep(fmi2Component c) {
    CHECK_INSTANCE(c);
    return (fmi2Status)fmu_unsupported(INSTANCE, "fmi2CancelStep");
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    CHECK_INSTANCE(c);
    (void)state;
    return (fmi2Status)fmu_unsupported(INSTANCE, "fmi2GetFMUstate");
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    CHECK_INSTANCE(c);
    (void)state;
    return (fmi2Status)fmu_unsupported(INSTANCE, "fmi2SetFMUstate");
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    CHECK_INSTANCE(c);
    (void)state;
    return (fmi2Status)fmu_unsupported(INSTANCE, "fmi2FreeFMUstate");
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    CHECK_INSTANCE(c);
    (void)state;
    (void)size;
    return (fmi2Status)fmu_unsupported(INSTANCE, "fmi2SerializedFMUstateSize");
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
    CHECK_INSTANCE(c);
    (void)state;
    (void)bytes;
    (void)size;
    return (fmi2Status)fmu_unsupported(INSTANCE, "fmi2SerializeFMUstate");
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state) {
    CHECK_INSTANCE(c);
    (void)bytes;
    (void)size;
    (void)state;
    return (fmi2Status)fmu_unsupported(INSTANCE, "fmi2DeSerializeFMUstate");
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown[], size_t nUnknown,
                                        const fmi2ValueReference vKnown[], size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[]) {
    CHECK_INSTANCE(c);
    (void)vUnknown;
    (void)nUnknown;
    (void)vKnown;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    return (fmi2Status)fmu_unsupported(INSTANCE, "fmi2GetDirectionalDerivative");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    CHECK_INSTANCE(c);
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return (fmi2Status)fmu_unsupported(INSTANCE, "fmi2SetRealInputDerivatives");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    CHECK_INSTANCE(c);
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return (fmi2Status)fmu_unsupported(INSTANCE, "fmi2GetRealOutputDerivatives");
}
