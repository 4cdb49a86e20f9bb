/* fmu_core.c - the generic co-simulation layer (see fmu_core.h). */
#include "fmu_core.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* a file separator of the host: '\\' is one on Windows only (elsewhere it is a file name character) */
#ifdef _WIN32
#define FMU_IS_SEPARATOR(c) ((c) == '/' || (c) == '\\')
#else
#define FMU_IS_SEPARATOR(c) ((c) == '/')
#endif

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

static void log_message(const FmuInstance *instance, FmuStatus status, const char *category, const char *format,
                        va_list args) {
    char message[512];
    if (instance == NULL || instance->logger == NULL) return;
    if (status == FMU_OK && !instance->logging_on) return;
    vsnprintf(message, sizeof message, format, args);
    instance->logger(instance, status, category, message);
}

void fmu_log(const FmuInstance *instance, FmuStatus status, const char *category, const char *format, ...) {
    va_list args;
    va_start(args, format);
    log_message(instance, status, category, format, args);
    va_end(args);
}

/* The state after a call's status: an error (or worse) enters the error state (FMI 2.0 2.1.3, FMI 3.0 2.2.3);
 * for the layer's own refusals (fmu_refuse) and the model callbacks' failures (logged by the model) alike. */
static FmuStatus settle_state(FmuInstance *instance, FmuStatus status) {
    if (status > FMU_WARNING && instance->state != STATE_FATAL) instance->state = STATE_ERROR;
    return status;
}

FmuStatus fmu_refuse(FmuInstance *instance, const char *format, ...) {
    va_list args;
    if (instance == NULL) return FMU_ERROR;
    va_start(args, format);
    log_message(instance, FMU_ERROR, "logStatusError", format, args);
    va_end(args);
    return settle_state(instance, FMU_ERROR);
}

int fmu_allowed(FmuInstance *instance, const char *function, int states) {
    if (instance == NULL) return 0;
    if ((int)instance->state & states) return 1;
    fmu_refuse(instance, "%s must not be called in state '%s'", function, state_name(instance->state));
    return 0;
}

FmuInstance *fmu_instantiate(const char *name, const char *token, const char *resource_location, int resource_is_uri,
                             FmuLogger logger, const void *host, void *host_environment, int logging_on,
                             void *(*calloc_fn)(size_t, size_t), void (*free_fn)(void *)) {
    FmuInstance *instance;
    if (calloc_fn == NULL || free_fn == NULL || name == NULL || name[0] == '\0') return NULL;
    instance = (FmuInstance *)calloc_fn(1, sizeof(FmuInstance));
    if (instance == NULL) return NULL;
    strncpy(instance->name, name, sizeof instance->name - 1);
    if (resource_location == NULL || resource_location[0] == '\0') {
        instance->resource_kind = RESOURCE_NONE;
    } else if (strlen(resource_location) >= sizeof instance->resource_location) {
        instance->resource_kind = RESOURCE_TOO_LONG; /* reported by fmu_resource_file, if a model needs it */
    } else {
        strcpy(instance->resource_location, resource_location);
        instance->resource_kind = resource_is_uri ? RESOURCE_URI : RESOURCE_DIRECTORY;
    }
    instance->logger = logger;
    instance->host = host;
    instance->host_environment = host_environment;
    instance->logging_on = logging_on;
    instance->free_memory = free_fn;
    if (token == NULL || strcmp(token, FMU_INSTANTIATION_TOKEN) != 0) {
        char shown[80];
        fmu_log(instance, FMU_ERROR, "logStatusError", "wrong GUID/instantiation token '%s', expected '%s'",
                rt_printable(shown, sizeof shown, token, 0), FMU_INSTANTIATION_TOKEN);
        free_fn(instance);
        return NULL;
    }
    model_defaults(&instance->data);
    instance->defaults = instance->data;
    instance->state = STATE_INSTANTIATED;
    return instance;
}

static int hex_value(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* 1 if text starts with prefix, ignoring ASCII case. */
static int starts_with_nocase(const char *text, const char *prefix) {
    for (; *prefix != '\0'; text++, prefix++) {
        if (rt_lower(*text) != rt_lower(*prefix)) return 0;
    }
    return 1;
}

/* The directory of a file URI (RFC 8089: file:///dir, file://localhost/dir,
 * file:/dir), percent-decoded, into out[size].  NULL on success, else why not. */
static const char *directory_from_uri(const char *uri, char *out, size_t size) {
    const char *p = uri, *drive = NULL; /* Windows: the ':' (or legacy '|') after a drive letter */
    size_t n = 0;
    if (!starts_with_nocase(p, "file:")) return "it is not a file: URI";
    p += 5;
    if (p[0] == '/' && p[1] == '/') {
        p += 2;
        if (starts_with_nocase(p, "localhost/")) {
            p += 9;
        } else if (*p != '/') {
            return "only file URIs without a host (or with host 'localhost') are supported";
        }
    }
    if (*p != '/') return "it has no absolute path (expected file:///path or file:/path)";
#ifdef _WIN32
    /* file:///C:/dir -> C:/dir; the legacy form file:///C|/dir -> C:/dir */
    if (((p[1] >= 'A' && p[1] <= 'Z') || (p[1] >= 'a' && p[1] <= 'z')) && (p[2] == ':' || p[2] == '|')) {
        drive = p + 2;
        p++;
    }
#endif
    for (; *p != '\0' && *p != '?' && *p != '#'; p++) {
        char c = p == drive ? ':' : *p;
        if (c == '%') {
            int high = hex_value(p[1]), low = high < 0 ? -1 : hex_value(p[2]);
            if (high < 0 || low < 0) return "it has a '%' not followed by two hexadecimal digits";
            c = (char)(high * 16 + low);
            if (c == '\0') return "it encodes a NUL byte (%00)";
            p += 2;
        }
        if (n + 1 >= size) return "its path is too long";
        out[n++] = c;
    }
    out[n] = '\0';
    return NULL;
}

FmuStatus fmu_resource_file(FmuInstance *instance, const char *file, char *path, size_t size) {
    const char *why = NULL;
    size_t n;
    if (size == 0) return FMU_ERROR;
    path[0] = '\0';
    switch (instance->resource_kind) {
    case RESOURCE_NONE:
        why = "no resource location was given at instantiation";
        break;
    case RESOURCE_TOO_LONG:
        why = "the resource location given at instantiation is too long";
        break;
    case RESOURCE_URI:
        why = directory_from_uri(instance->resource_location, path, size);
        break;
    default:
        if (strlen(instance->resource_location) >= size) {
            why = "its path is too long";
        } else {
            strcpy(path, instance->resource_location);
        }
    }
    if (why == NULL) {
        n = strlen(path);
        if (n == 0 || !FMU_IS_SEPARATOR(path[n - 1])) {
            if (n + 1 >= size) {
                why = "its path is too long";
            } else {
                path[n++] = '/';
                path[n] = '\0';
            }
        }
        if (why == NULL && n + strlen(file) >= size) why = "its path is too long";
    }
    if (why != NULL) { /* the reason first: the location may be long (shown: its end) */
        char shown[FMU_PRINTABLE_PATH];
        fmu_log(instance, FMU_ERROR, "logStatusError", "cannot locate resource file '%s': %s (resource location '%s')",
                file, why,
                instance->resource_kind == RESOURCE_TOO_LONG
                    ? "(too long)"
                    : rt_printable(shown, sizeof shown, instance->resource_location, 1));
        path[0] = '\0';
        return FMU_ERROR;
    }
    strcat(path, file);
    return FMU_OK;
}

void fmu_free(FmuInstance *instance) {
    if (instance != NULL) instance->free_memory(instance);
}

FmuStatus fmu_setup(FmuInstance *instance, double start_time) {
    if (!fmu_allowed(instance, "setup/start time", STATE_INSTANTIATED)) return FMU_ERROR;
    if (!isfinite(start_time)) return fmu_refuse(instance, "start time is not finite");
    instance->start_time = start_time;
    instance->time = start_time;
    instance->data.time = start_time;
    instance->clock_step = 0.0;
    return FMU_OK;
}

FmuStatus fmu_enter_initialization(FmuInstance *instance) {
    if (!fmu_allowed(instance, "EnterInitializationMode", STATE_INSTANTIATED)) return FMU_ERROR;
    instance->state = STATE_INITIALIZATION;
    return settle_state(instance, model_initialize(instance));
}

FmuStatus fmu_exit_initialization(FmuInstance *instance) {
    FmuStatus status;
    if (!fmu_allowed(instance, "ExitInitializationMode", STATE_INITIALIZATION)) return FMU_ERROR;
    status = settle_state(instance, model_initialize(instance));
    if (status > FMU_WARNING) return status;
    instance->state = STATE_STEP_COMPLETE;
    instance->inputs_changed = 0;
    return status;
}

FmuStatus fmu_terminate(FmuInstance *instance) {
    /* FMI 2 (slaveInitialized) and FMI 3 (Step Mode): not in Initialization Mode, not after an error */
    if (!fmu_allowed(instance, "Terminate", STATE_STEP_COMPLETE)) return FMU_ERROR;
    instance->state = STATE_TERMINATED;
    return FMU_OK;
}

FmuStatus fmu_reset(FmuInstance *instance) {
    if (!fmu_allowed(instance, "Reset", STATES_ANY)) return FMU_ERROR;
    instance->data = instance->defaults;
    instance->time = 0.0;
    instance->start_time = 0.0;
    instance->clock_step = 0.0;
    instance->state = STATE_INSTANTIATED;
    return FMU_OK;
}

static const FmuRealVariable *find_real(FmuInstance *instance, unsigned int vr, const char *function) {
    /* value references are 0 .. FMU_N_REALS-1 in table order */
    if (vr < FMU_N_REALS && FMU_REAL_VARIABLES[vr].vr == vr) return &FMU_REAL_VARIABLES[vr];
    fmu_refuse(instance, "%s: unknown value reference %u", function, vr);
    return NULL;
}

static double *real_slot(FmuInstance *instance, const FmuRealVariable *var) {
    return (double *)((char *)&instance->data + var->offset);
}

FmuStatus fmu_get_real(FmuInstance *instance, const unsigned int vr[], size_t n, double value[]) {
    size_t i;
    if (!fmu_allowed(instance, "GetReal", STATES_GET)) return FMU_ERROR;
    if (n > 0 && (vr == NULL || value == NULL)) return fmu_refuse(instance, "GetReal: NULL array");
    if (instance->inputs_changed && instance->state != STATE_ERROR) {
        FmuStatus status = settle_state(instance, model_outputs(instance));
        if (status > FMU_WARNING) return status;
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
    if (n > 0 && (vr == NULL || value == NULL)) return fmu_refuse(instance, "SetReal: NULL array");
    /* every value is checked before any is applied: a rejected call changes nothing */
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
        if (!settable)
            return fmu_refuse(instance, "SetReal: variable '%s' (vr %u) cannot be set in state '%s'", var->name,
                              var->vr, state_name(instance->state));
        if (!isfinite(value[i]))
            return fmu_refuse(instance,
                              "SetReal: variable '%s' (vr %u) set to a non-finite value (nothing of this call applied)",
                              var->name, var->vr);
    }
    for (i = 0; i < n; i++) {
        *real_slot(instance, find_real(instance, vr[i], "SetReal")) = value[i];
        instance->inputs_changed = 1;
    }
    return FMU_OK;
}

FmuStatus fmu_do_step(FmuInstance *instance, double current_time, double step) {
    FmuStatus status;
    double end;
    size_t i;
    if (!fmu_allowed(instance, "DoStep", STATE_STEP_COMPLETE)) return FMU_ERROR;
    if (!(step > 0.0) || !isfinite(step))
        return fmu_refuse(instance, "DoStep: communication step %g must be positive and finite", step);
    if (!(fabs(current_time - instance->time) <= 1e-9 * (1.0 + fabs(instance->time)))) /* NaN fails too */
        return fmu_refuse(instance, "DoStep: current time %.17g differs from the FMU's time %.17g", current_time,
                          instance->time);
    if (step != instance->clock_step) { /* a step of another length: count from here */
        instance->clock_base = instance->time;
        instance->clock_step = step;
        instance->clock_steps = 0;
    }
    end = instance->clock_base + (double)(instance->clock_steps + 1) * step;
    status = settle_state(instance, model_step(instance, instance->time, step, end));
    if (status > FMU_WARNING) return status;
    for (i = 0; i < FMU_N_REALS; i++) {
        const FmuRealVariable *var = &FMU_REAL_VARIABLES[i];
        if ((var->causality == CAUS_OUTPUT || var->causality == CAUS_LOCAL) && !isfinite(*real_slot(instance, var)))
            return fmu_refuse(instance, "DoStep: '%s' became non-finite at t = %.17g", var->name, end);
    }
    instance->clock_steps++;
    instance->time = end;
    instance->data.time = end;
    return status;
}

FmuStatus fmu_no_variables(FmuInstance *instance, const char *function, size_t n) {
    if (!fmu_allowed(instance, function, STATES_ANY)) return FMU_ERROR;
    if (n == 0) return FMU_OK;
    return fmu_refuse(instance, "%s: this FMU has no variables of that type", function);
}

FmuStatus fmu_unsupported(FmuInstance *instance, const char *function) {
    return fmu_refuse(instance, "%s is not supported by this FMU", function);
}

FmuStatus fmu_not_available(FmuInstance *instance, const char *function) {
    if (instance == NULL) return FMU_ERROR;
    fmu_log(instance, FMU_DISCARD, "logStatusDiscard", "%s: this FMU does not provide that status", function);
    return FMU_DISCARD;
}
