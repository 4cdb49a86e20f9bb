/* fuzz_common.h - what the FMI 2 and FMI 3 call-sequence fuzz drivers share (tests/test_fmi_fuzz.py).
 *
 * A driver is compiled together with one FMU's sources/ (no dynamic loading), with ASan and UBSan.  It reads
 * the FMU's variable table from a text file written by the test from modelDescription.xml:
 *
 *     token <instantiation token / GUID>
 *     var <value reference> <type> <causality> <variability>
 *
 * and runs, for a seed, (1) a small table of required statuses (state, call, expected status), (2) random call
 * sequences of every function of the FMI version, in random order whatever the state, with random and hostile
 * arguments, and (3) optionally instantiate/free cycles for the leak check.  Any failure prints what went wrong,
 * the sequence and its seed, and the calls of the sequence so far, and exits non-zero.
 *
 * Header-only (static functions): each driver includes it once.
 */
#ifndef FUZZ_COMMON_H
#define FUZZ_COMMON_H

#include <float.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#if defined(__SANITIZE_ADDRESS__)
/* from <sanitizer/common_interface_defs.h> and <sanitizer/allocator_interface.h> (not installed with every gcc) */
void __sanitizer_set_death_callback(void (*callback)(void));
size_t __sanitizer_get_current_allocated_bytes(void);
#define FUZZ_ASAN 1
#else
#define FUZZ_ASAN 0
#endif

/* ---- random numbers (splitmix64: reproducible from the seed of a sequence) ---- */

static uint64_t rng_state;

static uint64_t rnd(void) {
    uint64_t z = (rng_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static unsigned below(unsigned n) { return n == 0 ? 0 : (unsigned)(rnd() % n); }
static int chance(unsigned percent) { return below(100) < percent; }
static double uniform(double a, double b) { return a + (b - a) * ((double)(rnd() >> 11) / 9007199254740992.0); }

/* ---- the variable table ---- */

#define MAX_VARS 4096

typedef struct {
    unsigned vr;
    char type[24];        /* Real / Float64 / Integer / ... */
    char causality[24];   /* parameter / input / output / local / independent / calculatedParameter */
    char variability[24]; /* constant / fixed / tunable / discrete / continuous */
} Var;

static Var vars[MAX_VARS];
static unsigned n_vars;
static char token[256];
static unsigned max_vr; /* the largest valid value reference */

static int is_type(const Var *v, const char *type) { return strcmp(v->type, type) == 0; }
static int is_causality(const Var *v, const char *c) { return strcmp(v->causality, c) == 0; }
static int is_variability(const Var *v, const char *c) { return strcmp(v->variability, c) == 0; }

static void load_table(const char *path) {
    char line[512];
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        fprintf(stderr, "cannot open variable table %s\n", path);
        exit(2);
    }
    while (fgets(line, sizeof line, f) != NULL) {
        Var v;
        if (strncmp(line, "token ", 6) == 0) {
            size_t n;
            strncpy(token, line + 6, sizeof token - 1);
            n = strlen(token);
            while (n > 0 && (token[n - 1] == '\n' || token[n - 1] == '\r')) token[--n] = '\0';
        } else if (sscanf(line, "var %u %23s %23s %23s", &v.vr, v.type, v.causality, v.variability) == 4) {
            if (n_vars == MAX_VARS) {
                fprintf(stderr, "too many variables in %s\n", path);
                exit(2);
            }
            if (v.vr > max_vr) max_vr = v.vr;
            vars[n_vars++] = v;
        }
    }
    fclose(f);
    if (token[0] == '\0' || n_vars == 0) {
        fprintf(stderr, "%s: no token or no variables\n", path);
        exit(2);
    }
}

/* The value references of the variables of one type for which keep(v) holds. */
typedef struct {
    unsigned vr[MAX_VARS];
    unsigned n;
} VrList;

static void select_vrs(VrList *list, const char *type, int (*keep)(const Var *)) {
    unsigned i;
    list->n = 0;
    for (i = 0; i < n_vars; i++)
        if (is_type(&vars[i], type) && (keep == NULL || keep(&vars[i]))) list->vr[list->n++] = vars[i].vr;
}

static const Var *find_var(unsigned vr) {
    unsigned i;
    for (i = 0; i < n_vars; i++)
        if (vars[i].vr == vr) return &vars[i];
    return NULL;
}

static int keep_input(const Var *v) { return is_causality(v, "input"); }
static int keep_tunable(const Var *v) {
    return is_causality(v, "input") || (is_causality(v, "parameter") && is_variability(v, "tunable"));
}
static int keep_parameter(const Var *v) { return is_causality(v, "parameter") || is_causality(v, "input"); }
static int keep_fixed_parameter(const Var *v) {
    return is_causality(v, "parameter") && (is_variability(v, "fixed") || is_variability(v, "constant"));
}
static int keep_not_settable(const Var *v) {
    return is_causality(v, "output") || is_causality(v, "local") || is_causality(v, "independent") ||
           is_causality(v, "calculatedParameter");
}
static int keep_output(const Var *v) { return is_causality(v, "output") || is_causality(v, "local"); }

/* Settable in step mode (FMI 2 slaveInitialized / FMI 3 Step Mode): inputs and tunable parameters. */
static int settable_in_step_mode(const Var *v) { return v != NULL && keep_tunable(v); }

/* ---- random arguments ---- */

/* A hostile value: NaN, ±Inf, huge, denormal, ±0, or ordinary. */
static double special_value(void) {
    static const double table[] = {0.0, -0.0, 1.0, -1.0, 0.5, 2.0, 1e308, -1e308, DBL_MAX, -DBL_MAX, DBL_MIN,
                                   -DBL_MIN, 4.9406564584124654e-324, -4.9406564584124654e-324, 1e-310, 1e-300,
                                   1e-16, 1e9, -1e9, 1e17, 3.14159, 1e3, -1e3, 1e-6};
    switch (below(6)) {
    case 0: return NAN;
    case 1: return chance(50) ? INFINITY : -INFINITY;
    case 2: return ldexp(uniform(-1.0, 1.0), (int)below(2100) - 1074); /* any exponent */
    default: return table[below(sizeof table / sizeof table[0])];
    }
}

/* A value for a variable: usually ordinary (so that sequences get somewhere), sometimes hostile. */
static double any_value(int clean) {
    if (clean || chance(70)) return chance(10) ? 0.0 : uniform(-2.0, 2.0);
    return special_value();
}

/* A communication step size: ordinary, or 0, negative, NaN, ±Inf, 1e-300, 1e9, denormal. */
static double step_size(int clean) {
    static const double table[] = {0.0, -0.0, -1e-3, -1.0, 1e-300, 4.9406564584124654e-324, 1e9, 1e300, 1e-12,
                                   1e-9, 1.0, 10.0};
    if (clean || chance(70)) {
        static const double normal[] = {1e-3, 1e-3, 5e-4, 2e-3, 1e-2, 1e-4, 0.05};
        return chance(80) ? normal[below(sizeof normal / sizeof normal[0])] : uniform(1e-4, 0.05);
    }
    switch (below(5)) {
    case 0: return NAN;
    case 1: return chance(50) ? INFINITY : -INFINITY;
    default: return table[below(sizeof table / sizeof table[0])];
    }
}

/* A value reference: one of list (if any), or any valid one, or an unknown one. */
static unsigned pick_vr(const VrList *list, int clean, int *unknown) {
    unsigned vr;
    if (list->n > 0 && (clean || chance(80))) return list->vr[below(list->n)];
    if (!clean && chance(40)) {
        static const unsigned bad[] = {0xFFFFFFFFu, 0x80000000u, 0x7FFFFFFFu, 1000000u};
        switch (below(4)) {
        case 0: vr = max_vr + 1; break;
        case 1: vr = max_vr + 1 + below(10); break;
        case 2: vr = bad[below(4)]; break;
        default: vr = (unsigned)rnd(); break;
        }
    } else {
        vr = vars[below(n_vars)].vr;
    }
    if (find_var(vr) == NULL) *unknown = 1;
    return vr;
}

/* How many value references: 0, 1, a few, or more than there are variables (duplicates). */
static size_t pick_count(int clean) {
    unsigned r = below(100);
    if (r < 8) return 0;
    if (r < 40) return 1;
    if (r < 85 || clean) return 2 + below(8);
    return n_vars + 1 + below(2 * n_vars + 4);
}

/* An array of at least n (and at least 1) elements, zero-filled: freed by the caller. */
static void *array(size_t n, size_t size) {
    void *p = calloc(n > 0 ? n : 1, size);
    if (p == NULL) {
        fprintf(stderr, "out of memory\n");
        exit(2);
    }
    return p;
}

/* ---- trace, failures, timing ---- */

#define TRACE_LINES 96
#define TRACE_WIDTH 200

static char trace[TRACE_LINES][TRACE_WIDTH];
static unsigned long trace_count;
static long current_sequence = -1;
static uint64_t current_seed;
static const char *current_call = "(none)";
static const char *fmu_label = "?";
static unsigned long calls_made, logs_seen, checks_passed, nonfinite_outputs;

static void tracef(const char *format, ...) {
    va_list args;
    va_start(args, format);
    vsnprintf(trace[trace_count % TRACE_LINES], TRACE_WIDTH, format, args);
    va_end(args);
    trace_count++;
}

static void dump_trace(void) {
    unsigned long k = trace_count > TRACE_LINES ? trace_count - TRACE_LINES : 0;
    fprintf(stderr, "FMU %s: sequence %ld (seed %llu), current call %s; the calls of the sequence so far:\n",
            fmu_label, current_sequence, (unsigned long long)current_seed, current_call);
    if (k > 0) fprintf(stderr, "  ... (%lu earlier calls)\n", k);
    for (; k < trace_count; k++) fprintf(stderr, "  #%lu %s\n", k, trace[k % TRACE_LINES]);
    fflush(stderr);
}

static void fail(const char *format, ...) {
    va_list args;
    fprintf(stderr, "FUZZ FAILURE: ");
    va_start(args, format);
    vfprintf(stderr, format, args);
    va_end(args);
    fprintf(stderr, "\n");
    dump_trace();
    exit(2);
}

static void on_sanitizer_death(void) {
    fprintf(stderr, "FUZZ FAILURE: sanitizer report (above)\n");
    dump_trace();
}

static void on_watchdog(int signal_number) {
    /* async-signal context: only write(2) and _exit(2) */
    static const char message[] = "FUZZ FAILURE: an FMI call did not return within the watchdog time (hang): ";
    (void)signal_number;
    if (write(2, message, sizeof message - 1) < 0) _exit(24);
    if (write(2, current_call, strlen(current_call)) < 0) _exit(24);
    if (write(2, "\n", 1) < 0) _exit(24);
    _exit(24);
}

static void install_handlers(void) {
#if FUZZ_ASAN
    __sanitizer_set_death_callback(on_sanitizer_death);
#else
    (void)on_sanitizer_death;
#endif
    signal(SIGALRM, on_watchdog);
}

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#define CALL_TIME_LIMIT 1.0 /* s: any single FMI call taking longer fails */

static double call_started;

static void before_call(const char *name) {
    current_call = name;
    calls_made++;
    call_started = now();
}

static void after_call(void) {
    double elapsed = now() - call_started;
    if (elapsed > CALL_TIME_LIMIT) fail("%s took %.3f s (limit %.1f s)", current_call, elapsed, CALL_TIME_LIMIT);
}

/* CALL(result, "name", expression): a timed FMI call. */
#define CALL(result, name, expression) \
    do {                               \
        before_call(name);             \
        (result) = (expression);       \
        after_call();                  \
    } while (0)
#define CALL_VOID(name, expression) \
    do {                            \
        before_call(name);          \
        expression;                 \
        after_call();               \
    } while (0)

static void start_sequence(long index, uint64_t base_seed) {
    current_sequence = index;
    current_seed = base_seed * 1000003ull + (uint64_t)index;
    rng_state = current_seed;
    trace_count = 0;
    alarm(30); /* watchdog per sequence: a call that never returns (the 1 s limit catches slow ones) */
}

/* ---- shadow state: what the driver knows of an instance's state ---- */

/* S_ERROR: the FMU returned an error: FMI 2.0 (2.1.3) and 3.0 (2.2.3): "the simulation cannot be continued"
 * (the getters, SetDebugLogging, Reset and FreeInstance remain); our FMUs enforce it for every error. */
typedef enum { S_NONE, S_INSTANTIATED, S_INITIALIZATION, S_STEP, S_TERMINATED, S_ERROR, S_UNKNOWN } Shadow;

static const char *shadow_name(Shadow s) {
    static const char *names[] = {"none", "instantiated", "initialization", "step", "terminated", "error", "unknown"};
    return names[s];
}

/* The bytes the ASan allocator holds (0 without ASan): the leak check compares them across cycles. */
static size_t allocated_bytes(void) {
#if FUZZ_ASAN
    return __sanitizer_get_current_allocated_bytes();
#else
    return 0;
#endif
}

typedef struct {
    const char *table;
    const char *resources; /* FMI 2: file URI of resources/, FMI 3: its directory path; "-" for none */
    uint64_t seed;
    long sequences;
    long first;
    long leak_cycles;
    int checks;
} Options;

static Options parse_options(int argc, char **argv) {
    Options o;
    int i;
    memset(&o, 0, sizeof o);
    o.checks = 1;
    if (argc < 5) {
        fprintf(stderr,
                "usage: %s TABLE RESOURCES SEED SEQUENCES [--first K] [--leak CYCLES] [--no-checks] [--label L]\n",
                argv[0]);
        exit(2);
    }
    o.table = argv[1];
    o.resources = strcmp(argv[2], "-") == 0 ? NULL : argv[2];
    o.seed = strtoull(argv[3], NULL, 10);
    o.sequences = strtol(argv[4], NULL, 10);
    for (i = 5; i < argc; i++) {
        if (strcmp(argv[i], "--first") == 0 && i + 1 < argc) {
            o.first = strtol(argv[++i], NULL, 10);
        } else if (strcmp(argv[i], "--leak") == 0 && i + 1 < argc) {
            o.leak_cycles = strtol(argv[++i], NULL, 10);
        } else if (strcmp(argv[i], "--no-checks") == 0) {
            o.checks = 0;
        } else if (strcmp(argv[i], "--label") == 0 && i + 1 < argc) {
            fmu_label = argv[++i];
        } else {
            fprintf(stderr, "unknown argument %s\n", argv[i]);
            exit(2);
        }
    }
    return o;
}

#endif /* FUZZ_COMMON_H */
