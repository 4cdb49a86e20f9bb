/* fmu_core.c - the generic co-simulation layer (see fmu_core.h). */
#include "fmu_core.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static const char *state_name(FmuState state) {
    switch (state) {
    case STATE_INSTANTIATED: return "instantiated";
    case STATE_INITIALIZATION: return "initialization mode";
    case STATE_STEP_COMPLETE: return "step complete";
    case STATE_TERMINATED: return "terminated";
    case STATE_ERROR: return "error";
    default: return "fatal";
    }
}

void fmu_log(const FmuInstance *instance, FmuStatus status, const char *category, const char *format, ...) {
    char message[512];
    va_list args;
    if (instance == NULL || instance->logger == NULL) return;
    if (status == FMU_OK && !instance->logging_on) return;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    instance->logger(instance, status, category, message);
}

int fmu_allowed(FmuInstance *instance, const char *function, int states) {
    if (instance == NULL) return 0;
    if ((int)instance->state & states) return 1;
    fmu_log(instance, FMU_ERROR, "logStatusError", "%s must not be called in state '%s'", function,
            state_name(instance->state));
    if (instance->state != STATE_FATAL) instance->state = STATE_ERROR;
    return 0;
}

FmuInstance *fmu_instantiate(const char *name, const char *token, const char *resource_location, FmuLogger logger,
                             const void *host, void *host_environment, int logging_on,
                             void *(*calloc_fn)(size_t, size_t), void (*free_fn)(void *)) {
    FmuInstance *instance;
    (void)resource_location;
    if (calloc_fn == NULL || free_fn == NULL || name == NULL || name[0] == '\0') return NULL;
    instance = (FmuInstance *)calloc_fn(1, sizeof(FmuInstance));
    if (instance == NULL) return NULL;
    strncpy(instance->name, name, sizeof instance->name - 1);
    instance->logger = logger;
    instance->host = host;
    instance->host_environment = host_environment;
    instance->logging_on = logging_on;
    instance->free_memory = free_fn;
    if (token == NULL || strcmp(token, FMU_INSTANTIATION_TOKEN) != 0) {
        fmu_log(instance, FMU_ERROR, "logStatusError", "wrong GUID/instantiation token '%s', expected '%s'",
                token ? token : "(null)", FMU_INSTANTIATION_TOKEN);
        free_fn(instance);
        return NULL;
    }
    model_defaults(&instance->data);
    instance->defaults = instance->data;
    instance->state = STATE_INSTANTIATED;
    return instance;
}

void fmu_free(FmuInstance *instance) {
    if (instance != NULL) instance->free_memory(instance);
}

FmuStatus fmu_setup(FmuInstance *instance, double start_time) {
    if (!fmu_allowed(instance, "setup/start time", STATE_INSTANTIATED)) return FMU_ERROR;
    if (!isfinite(start_time)) {
        fmu_log(instance, FMU_ERROR, "logStatusError", "start time is not finite");
        instance->state = STATE_ERROR;
        return FMU_ERROR;
    }
    instance->start_time = start_time;
    instance->time = start_time;
    instance->data.time = start_time;
    return FMU_OK;
}

FmuStatus fmu_enter_initialization(FmuInstance *instance) {
    if (!fmu_allowed(instance, "EnterInitializationMode", STATE_INSTANTIATED)) return FMU_ERROR;
    instance->state = STATE_INITIALIZATION;
    return model_initialize(instance);
}

FmuStatus fmu_exit_initialization(FmuInstance *instance) {
    FmuStatus status;
    if (!fmu_allowed(instance, "ExitInitializationMode", STATE_INITIALIZATION)) return FMU_ERROR;
    status = model_initialize(instance);
    if (status > FMU_WARNING) {
        instance->state = STATE_ERROR;
        return status;
    }
    instance->state = STATE_STEP_COMPLETE;
    instance->inputs_changed = 0;
    return status;
}

FmuStatus fmu_terminate(FmuInstance *instance) {
    if (!fmu_allowed(instance, "Terminate", STATE_STEP_COMPLETE | STATE_INITIALIZATION | STATE_ERROR)) return FMU_ERROR;
    instance->state = STATE_TERMINATED;
    return FMU_OK;
}

FmuStatus fmu_reset(FmuInstance *instance) {
    if (!fmu_allowed(instance, "Reset", STATES_ANY)) return FMU_ERROR;
    instance->data = instance->defaults;
    instance->time = 0.0;
    instance->start_time = 0.0;
    instance->state = STATE_INSTANTIATED;
    return FMU_OK;
}

static const FmuRealVariable *find_real(FmuInstance *instance, unsigned int vr, const char *function) {
    /* value references are 0 .. FMU_N_REALS-1 in table order */
    if (vr < FMU_N_REALS && FMU_REAL_VARIABLES[vr].vr == vr) return &FMU_REAL_VARIABLES[vr];
    fmu_log(instance, FMU_ERROR, "logStatusError", "%s: unknown value reference %u", function, vr);
    return NULL;
}

static double *real_slot(FmuInstance *instance, const FmuRealVariable *var) {
    return (double *)((char *)&instance->data + var->offset);
}

FmuStatus fmu_get_real(FmuInstance *instance, const unsigned int vr[], size_t n, double value[]) {
    size_t i;
    if (!fmu_allowed(instance, "GetReal", STATES_GET)) return FMU_ERROR;
    if (n > 0 && (vr == NULL || value == NULL)) {
        fmu_log(instance, FMU_ERROR, "logStatusError", "GetReal: NULL array");
        return FMU_ERROR;
    }
    if (instance->inputs_changed && instance->state != STATE_ERROR) {
        FmuStatus status = model_outputs(instance);
        if (status > FMU_WARNING) {
            instance->state = STATE_ERROR;
            return status;
        }
        instance->inputs_changed = 0;
    }
    for (i = 0; i < n; i++) {
        const FmuRealVariable *var = find_real(instance, vr[i], "GetReal");
        if (var == NULL) return FMU_ERROR;
        value[i] = *real_slot(instance, var);
    }
    return FMU_OK;
}

FmuStatus fmu_set_real(FmuInstance *instance, const unsigned int vr[], size_t n, const double value[]) {
    size_t i;
    if (!fmu_allowed(instance, "SetReal", STATE_INSTANTIATED | STATE_INITIALIZATION | STATE_STEP_COMPLETE))
        return FMU_ERROR;
    if (n > 0 && (vr == NULL || value == NULL)) {
        fmu_log(instance, FMU_ERROR, "logStatusError", "SetReal: NULL array");
        return FMU_ERROR;
    }
    for (i = 0; i < n; i++) {
        const FmuRealVariable *var = find_real(instance, vr[i], "SetReal");
        int settable;
        if (var == NULL) return FMU_ERROR;
        switch (var->causality) {
        case CAUS_INPUT:
            settable = 1;
            break;
        case CAUS_PARAMETER:
            settable = var->variability == VAR_TUNABLE ||
                       (var->variability == VAR_FIXED &&
                        (instance->state & (STATE_INSTANTIATED | STATE_INITIALIZATION)));
            break;
        default:
            settable = 0;
        }
        if (!settable) {
            fmu_log(instance, FMU_ERROR, "logStatusError", "SetReal: variable '%s' (vr %u) cannot be set in state '%s'",
                    var->name, var->vr, state_name(instance->state));
            return FMU_ERROR;
        }
        if (!isfinite(value[i])) {
            fmu_log(instance, FMU_ERROR, "logStatusError", "SetReal: variable '%s' (vr %u) set to a non-finite value",
                    var->name, var->vr);
            return FMU_ERROR;
        }
        *real_slot(instance, var) = value[i];
        instance->inputs_changed = 1;
    }
    return FMU_OK;
}

FmuStatus fmu_do_step(FmuInstance *instance, double current_time, double step) {
    FmuStatus status;
    size_t i;
    if (!fmu_allowed(instance, "DoStep", STATE_STEP_COMPLETE)) return FMU_ERROR;
    if (!(step > 0.0) || !isfinite(step)) {
        fmu_log(instance, FMU_ERROR, "logStatusError", "DoStep: communication step %g must be positive", step);
        return FMU_ERROR;
    }
    if (fabs(current_time - instance->time) > 1e-9 * (1.0 + fabs(instance->time))) {
        fmu_log(instance, FMU_ERROR, "logStatusError", "DoStep: current time %.17g differs from the FMU's time %.17g",
                current_time, instance->time);
        return FMU_ERROR;
    }
    status = model_step(instance, instance->time, step);
    if (status > FMU_WARNING) {
        instance->state = STATE_ERROR;
        return status;
    }
    for (i = 0; i < FMU_N_REALS; i++) {
        const FmuRealVariable *var = &FMU_REAL_VARIABLES[i];
        if ((var->causality == CAUS_OUTPUT || var->causality == CAUS_LOCAL) && !isfinite(*real_slot(instance, var))) {
            fmu_log(instance, FMU_ERROR, "logStatusError", "DoStep: '%s' became non-finite at t = %.17g", var->name,
                    current_time + step);
            instance->state = STATE_ERROR;
            return FMU_ERROR;
        }
    }
    instance->time = current_time + step;
    instance->data.time = instance->time;
    return status;
}

FmuStatus fmu_no_variables(FmuInstance *instance, const char *function, size_t n) {
    if (!fmu_allowed(instance, function, STATES_ANY)) return FMU_ERROR;
    if (n == 0) return FMU_OK;
    fmu_log(instance, FMU_ERROR, "logStatusError", "%s: this FMU has no variables of that type", function);
    return FMU_ERROR;
}

FmuStatus fmu_unsupported(FmuInstance *instance, const char *function) {
    if (instance == NULL) return FMU_ERROR;
    fmu_log(instance, FMU_ERROR, "logStatusError", "%s is not supported by this FMU", function);
    return FMU_ERROR;
}
