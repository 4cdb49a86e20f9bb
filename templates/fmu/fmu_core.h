/* fmu_core.h - the generic co-simulation layer shared by FMI 2.0 and FMI 3.0.
 *
 * Written once (rendered verbatim into every FMU's sources/).  The standard's
 * entry points (fmi2_functions.c, fmi3_functions.c) translate their types to
 * the calls below; the per-model part is config.h (value references, the
 * ModelData struct, the variable table) and model.c (the equations:
 * model_defaults, model_initialize, model_step).
 *
 * Every entry point first checks that the call is allowed in the current
 * state (a bit mask per function) and returns FMU_ERROR with a log message
 * otherwise.  Every FMU_ERROR (a call in a wrong state, a refused argument, a
 * failed step) leaves the instance in the error state, as FMI 2.0 (2.1.3) and
 * FMI 3.0 (2.2.3) say: "the simulation cannot be continued"; there only the
 * Get functions (values for diagnosis), SetDebugLogging, Reset and
 * FreeInstance are allowed.  A status kind the FMU does not provide is
 * FMU_DISCARD (the state unchanged).  No memory is allocated after
 * instantiation.
 *
 * Resources: the resource location given at instantiation (FMI 2: a file://
 * URI, FMI 3: a directory path) is kept as given; fmu_resource_file turns it
 * into the path of one file under resources/ (decoding the URI) when a model
 * needs it, and logs why it cannot otherwise.
 */
#ifndef FMU_CORE_H
#define FMU_CORE_H

#include <stddef.h>

#include "config.h"
#include "rt_text.h"

typedef enum { FMU_OK = 0, FMU_WARNING = 1, FMU_DISCARD = 2, FMU_ERROR = 3, FMU_FATAL = 4 } FmuStatus;

typedef enum {
    STATE_INSTANTIATED = 1 << 0,
    STATE_INITIALIZATION = 1 << 1,
    STATE_STEP_COMPLETE = 1 << 2,
    STATE_TERMINATED = 1 << 3,
    STATE_ERROR = 1 << 4,
    STATE_FATAL = 1 << 5
} FmuState;

#define STATES_ANY (STATE_INSTANTIATED | STATE_INITIALIZATION | STATE_STEP_COMPLETE | STATE_TERMINATED | STATE_ERROR)
#define STATES_GET (STATE_INITIALIZATION | STATE_STEP_COMPLETE | STATE_TERMINATED | STATE_ERROR)

/* Longest resource location / resource file path (bytes, with the final NUL). */
#define FMU_PATH_MAX 4096

/* A buffer for rt_printable of a path in a log message (bytes, with the final NUL): its last 200 or so
 * characters, so that a message with a path still fits fmu_log's buffer (512 bytes). */
#define FMU_PRINTABLE_PATH 208

/* How the resource location was given (FmuInstance.resource_kind). */
typedef enum { RESOURCE_NONE = 0, RESOURCE_URI = 1, RESOURCE_DIRECTORY = 2, RESOURCE_TOO_LONG = 3 } FmuResourceKind;

/* Variable kinds of the table in config.h: causality and variability.  ModelData
 * (config.h) must have a field "double time", kept equal to the FMU time. */
typedef enum { CAUS_PARAMETER, CAUS_INPUT, CAUS_OUTPUT, CAUS_LOCAL, CAUS_INDEPENDENT } FmuCausality;
typedef enum { VAR_CONSTANT, VAR_FIXED, VAR_TUNABLE, VAR_DISCRETE, VAR_CONTINUOUS } FmuVariability;

typedef struct {
    unsigned int vr;
    const char *name;
    FmuCausality causality;
    FmuVariability variability;
    size_t offset; /* offsetof(ModelData, field) */
} FmuRealVariable;

struct FmuInstance;

/* Host logger: one complete message per call. */
typedef void (*FmuLogger)(const struct FmuInstance *instance, FmuStatus status, const char *category,
                          const char *message);

typedef struct FmuInstance {
    char name[128];
    FmuState state;
    double time;
    double start_time;
    /* The clock: time = clock_base + clock_steps * clock_step, counted in communication steps of one length
     * (no drift from adding steps, and the same bits whatever the master's own representation of time). */
    double clock_base;
    double clock_step;
    long long clock_steps;
    int logging_on;
    int inputs_changed;        /* set by fmu_set_real, cleared after model_outputs */
    FmuLogger logger;
    const void *host;          /* the FMI version's callback data (opaque here) */
    void *host_environment;    /* fmi2ComponentEnvironment / fmi3InstanceEnvironment */
    void (*free_memory)(void *);
    FmuResourceKind resource_kind;
    char resource_location[FMU_PATH_MAX]; /* as given (FMI 2 URI / FMI 3 path); "" if none */
    ModelData data;            /* parameters, inputs, outputs, internal states */
    ModelData defaults;        /* restored by fmu_reset */
} FmuInstance;

/* The variable table and the per-model callbacks (config.h / model.c). */
extern const FmuRealVariable FMU_REAL_VARIABLES[FMU_N_REALS];
void model_defaults(ModelData *data);
FmuStatus model_initialize(FmuInstance *instance);
/* Advance from time over step (inputs held), the outputs at end (the FMU's clock after the step). */
FmuStatus model_step(FmuInstance *instance, double time, double step, double end);
/* Recompute outputs that depend directly on inputs (direct feedthrough); called
 * by fmu_get_real when inputs or parameters were set since the last call. */
FmuStatus model_outputs(FmuInstance *instance);

/* Generic layer (fmu_core.c).  resource_is_uri: 1 if resource_location is a
 * file:// URI (FMI 2), 0 if it is a directory path (FMI 3); it may be NULL. */
FmuInstance *fmu_instantiate(const char *name, const char *token, const char *resource_location, int resource_is_uri,
                             FmuLogger logger, const void *host, void *host_environment, int logging_on,
                             void *(*calloc_fn)(size_t, size_t), void (*free_fn)(void *));
/* Write the path of resources/<file> into path[size].  FMI 2: the URI must be
 * file:///dir, file://localhost/dir or file:/dir, %XX escapes are decoded.
 * Logs an error and returns FMU_ERROR if no usable location was given or the
 * path does not fit. */
FmuStatus fmu_resource_file(FmuInstance *instance, const char *file, char *path, size_t size);
void fmu_free(FmuInstance *instance);
/* Format a message (at most 511 bytes: put the reason before any path) and hand it to the host logger. */
void fmu_log(const FmuInstance *instance, FmuStatus status, const char *category, const char *format, ...);
/* Log an error (format as for fmu_log), enter the error state, return FMU_ERROR (also for a NULL instance). */
FmuStatus fmu_refuse(FmuInstance *instance, const char *format, ...);
/* 1 if the instance's state is one of states, else fmu_refuse naming function and state, and 0. */
int fmu_allowed(FmuInstance *instance, const char *function, int states);
FmuStatus fmu_setup(FmuInstance *instance, double start_time);
FmuStatus fmu_enter_initialization(FmuInstance *instance);
FmuStatus fmu_exit_initialization(FmuInstance *instance);
FmuStatus fmu_terminate(FmuInstance *instance);
FmuStatus fmu_reset(FmuInstance *instance);
FmuStatus fmu_get_real(FmuInstance *instance, const unsigned int vr[], size_t n, double value[]);
FmuStatus fmu_set_real(FmuInstance *instance, const unsigned int vr[], size_t n, const double value[]);
FmuStatus fmu_do_step(FmuInstance *instance, double current_time, double step);
FmuStatus fmu_no_variables(FmuInstance *instance, const char *function, size_t n);
FmuStatus fmu_unsupported(FmuInstance *instance, const char *function);
/* A status inquiry this FMU cannot answer: logged at Discard, FMU_DISCARD, the state unchanged. */
FmuStatus fmu_not_available(FmuInstance *instance, const char *function);

#endif /* FMU_CORE_H */
