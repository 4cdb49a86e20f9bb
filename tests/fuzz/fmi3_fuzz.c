/* fmi3_fuzz.c - FMI 3.0 call-sequence fuzzer (see fuzz_common.h and tests/test_fmi_fuzz.py).
 *
 * Compiled together with one FMU's sources/ (so the fmi3XXX functions are linked in directly):
 *     gcc -std=c99 -D_POSIX_C_SOURCE=200809L -g -O1 -fsanitize=address,undefined ... fmi3_fuzz.c sources/\*.c
 * Usage: fmi3_fuzz TABLE RESOURCE_PATH SEED SEQUENCES [--first K] [--leak CYCLES] [--no-checks] [--label L]
 */
#include "fmi3Functions.h"
#include "fuzz_common.h"

#define MAX_SLOTS 12

typedef struct {
    fmi3Instance c;
    Shadow shadow;
    double time;
    int dirty;         /* values or a start time were set since instantiation or reset: success not required */
    int odd_resources; /* instantiated with another resource path than resources/ */
    fmi3FMUState saved;
} Slot;

static Slot slots[MAX_SLOTS];
static unsigned n_slots;
static int environment_tags[MAX_SLOTS + 1];
static const char *resource_path;
static int verbose_log;

static VrList reals, real_inputs, real_tunable, real_parameters, real_fixed, real_not_settable, real_outputs;

/* The other variable types: value references of each (none in our FMUs, but read from the table). */
#define N_OTHER 14
static const char *OTHER_TYPES[N_OTHER] = {"Float32", "Int8",   "UInt8",   "Int16",   "UInt16",
                                           "Int32",   "UInt32", "Int64",   "UInt64",  "Boolean",
                                           "String",  "Binary", "Clock",   "Enumeration"};
static VrList others[N_OTHER];

static const char *status_name(fmi3Status s) {
    switch (s) {
    case fmi3OK: return "fmi3OK";
    case fmi3Warning: return "fmi3Warning";
    case fmi3Discard: return "fmi3Discard";
    case fmi3Error: return "fmi3Error";
    case fmi3Fatal: return "fmi3Fatal";
    default: return "(not an fmi3Status)";
    }
}

/* ---- callbacks ---- */

static void fuzz_log(fmi3InstanceEnvironment environment, fmi3Status status, fmi3String category,
                     fmi3String message) {
    int known_environment = environment == NULL;
    unsigned i;
    logs_seen++;
    for (i = 0; i <= MAX_SLOTS; i++) known_environment |= environment == (void *)&environment_tags[i];
    if (!known_environment) fail("logMessage: instanceEnvironment %p was never passed to the FMU", environment);
    if (message == NULL) fail("logMessage: message is NULL");
    if (category == NULL) fail("logMessage: category is NULL");
    if ((int)status < (int)fmi3OK || (int)status > (int)fmi3Fatal) fail("logMessage: invalid status %d", (int)status);
    if (strlen(message) > 100000 || message[0] == '\0') fail("logMessage: empty or unterminated message");
    if (verbose_log) fprintf(stderr, "  log [%s] %s: %s\n", status_name(status), category, message);
}

static void fuzz_intermediate_update(fmi3InstanceEnvironment environment, fmi3Float64 time, fmi3Boolean a,
                                     fmi3Boolean b, fmi3Boolean c, fmi3Boolean d, fmi3Boolean *early,
                                     fmi3Float64 *early_time) {
    (void)environment;
    (void)time;
    (void)a;
    (void)b;
    (void)c;
    (void)d;
    if (early != NULL) *early = fmi3False;
    if (early_time != NULL) *early_time = 0.0;
}

/* ---- status checks ---- */

static void valid_status(fmi3Status s) {
    if ((int)s < (int)fmi3OK || (int)s > (int)fmi3Fatal)
        fail("%s returned %d: not an fmi3Status", current_call, (int)s);
}

static void expect_error(fmi3Status s, const char *why) {
    valid_status(s);
    if (s != fmi3Error) fail("%s returned %s, but fmi3Error is required: %s", current_call, status_name(s), why);
    checks_passed++;
}

static void expect_ok(fmi3Status s, const char *why) {
    valid_status(s);
    if (s > fmi3Warning) fail("%s returned %s, but success is required: %s", current_call, status_name(s), why);
    checks_passed++;
}

static void settle(Slot *sl, fmi3Status s) {
    /* every error enters the error state; a discard leaves the state as it was; after fatal nothing is known */
    if (s == fmi3Error) sl->shadow = S_ERROR;
    else if (s == fmi3Fatal) sl->shadow = S_UNKNOWN;
}

static int known(const Slot *sl) {
    return sl->shadow == S_INSTANTIATED || sl->shadow == S_INITIALIZATION || sl->shadow == S_STEP ||
           sl->shadow == S_TERMINATED || sl->shadow == S_ERROR;
}

/* ---- value-reference arrays ---- */

typedef struct {
    fmi3ValueReference *vr;
    size_t n;
    int unknown; /* some value reference is not a variable of the type */
    int null;
    int all_step;
} Refs;

static int in_list(const VrList *list, unsigned vr) {
    unsigned k;
    for (k = 0; k < list->n; k++)
        if (list->vr[k] == vr) return 1;
    return 0;
}

static Refs make_refs(const VrList *preferred, const VrList *type_list, int clean) {
    Refs r;
    size_t i;
    r.n = pick_count(clean);
    r.vr = (fmi3ValueReference *)array(r.n, sizeof *r.vr);
    r.unknown = 0;
    r.all_step = 1;
    for (i = 0; i < r.n; i++) {
        int unknown = 0;
        r.vr[i] = pick_vr(chance(70) ? preferred : type_list, clean, &unknown);
        unknown |= !in_list(type_list, r.vr[i]);
        r.unknown |= unknown;
        if (unknown || !settable_in_step_mode(find_var(r.vr[i]))) r.all_step = 0;
    }
    r.null = 0;
    if (!clean && r.n > 0 && chance(4)) {
        free(r.vr);
        r.vr = NULL;
        r.null = 1;
    }
    return r;
}

static void free_refs(Refs *r) { free(r->vr); }

/* nValues for n value references: equal (scalars), or sometimes not */
static size_t pick_n_values(size_t n, int clean, int *mismatch) {
    size_t m = n;
    if (!clean && chance(8)) m = chance(50) ? n + 1 + below(3) : (n > 0 ? n - 1 : 2);
    *mismatch = m != n;
    return m;
}

/* ---- calls ---- */

static void do_instantiate(Slot *sl, unsigned index, int clean) {
    static char long_name[300], long_path[5000];
    char name_buffer[32];
    const char *name = name_buffer, *tok = token, *resources = resource_path;
    fmi3Boolean event_mode = fmi3False, early_return = fmi3False;
    fmi3LogMessageCallback log = fuzz_log;
    fmi3IntermediateUpdateCallback update = chance(50) ? fuzz_intermediate_update : NULL;
    size_t n_required = 0;
    fmi3ValueReference *required;
    int valid = 1, must_refuse = 0, kind = 0;
    void *environment = chance(10) ? NULL : (void *)&environment_tags[index];
    fmi3Instance c;
    if (sl->c != NULL) return;
    snprintf(name_buffer, sizeof name_buffer, "inst%u", index);
    if (!clean) {
        if (long_name[0] == '\0') {
            memset(long_name, 'n', sizeof long_name - 1);
            memset(long_path, 'p', sizeof long_path - 1);
            long_path[0] = '/';
        }
        switch (below(15)) {
        case 0: name = NULL, valid = 0; break;
        case 1: name = "", valid = 0; break;
        case 2: name = long_name; break;
        case 3: name = "%s%n%x%s %99999999s"; break;
        case 4: tok = "{00000000-0000-0000-0000-000000000000}", valid = 0, must_refuse = 1; break;
        case 5: tok = NULL, valid = 0; break;
        case 6: tok = "", valid = 0, must_refuse = 1; break;
        case 7: event_mode = fmi3True, valid = 0; break;
        case 8: early_return = fmi3True, valid = 0; break;
        case 9: log = NULL; break;
        case 10: resources = NULL; break;
        case 11: resources = ""; break;
        case 12: {
            static const char *paths[] = {"/nonexistent/dir/", "relative/dir", "file:///tmp/", "/", "/tmp"};
            resources = paths[below(5)];
            break;
        }
        case 13: resources = long_path; break;
        default: kind = 1 + (int)below(2); break; /* Model Exchange / Scheduled Execution: not provided */
        }
    }
    if (chance(20)) n_required = below(2 * n_vars + 2);
    required = (fmi3ValueReference *)array(n_required, sizeof *required);
    {
        size_t i;
        int unknown = 0;
        for (i = 0; i < n_required; i++) required[i] = pick_vr(&reals, clean, &unknown);
    }
    tracef("fmi3Instantiate%s(slot %u, name %.20s, token %s, path %.40s, eventMode %d, earlyReturn %d, log %s)",
           kind == 0 ? "CoSimulation" : kind == 1 ? "ModelExchange" : "ScheduledExecution", index,
           name ? name : "NULL", tok == token ? "ok" : (tok ? tok : "NULL"), resources ? resources : "NULL",
           event_mode, early_return, log ? "ok" : "NULL");
    if (kind == 0) {
        CALL(c, "fmi3InstantiateCoSimulation",
             fmi3InstantiateCoSimulation(name, tok, resources, (fmi3Boolean)chance(50), (fmi3Boolean)chance(50),
                                         event_mode, early_return, n_required == 0 && chance(50) ? NULL : required,
                                         n_required, environment, log, update));
    } else if (kind == 1) {
        CALL(c, "fmi3InstantiateModelExchange",
             fmi3InstantiateModelExchange(name, tok, resources, fmi3False, fmi3True, environment, log));
        must_refuse = 1;
    } else {
        CALL(c, "fmi3InstantiateScheduledExecution",
             fmi3InstantiateScheduledExecution(name, tok, resources, fmi3False, fmi3True, environment, log, NULL,
                                               NULL, NULL));
        must_refuse = 1;
    }
    free(required);
    if (kind == 0 && valid && c == NULL) fail("fmi3InstantiateCoSimulation refused a valid instantiation");
    if (must_refuse && c != NULL) fail("%s accepted a wrong token or an interface the FMU does not provide", current_call);
    if (c == NULL) return;
    sl->c = c;
    sl->shadow = S_INSTANTIATED;
    sl->time = 0.0;
    sl->odd_resources = resources != resource_path;
    sl->dirty = sl->odd_resources;
    sl->saved = NULL;
}

static void do_free(Slot *sl) {
    if (sl->saved != NULL) {
        fmi3Status s;
        CALL(s, "fmi3FreeFMUState", fmi3FreeFMUState(sl->c, &sl->saved));
        valid_status(s);
    }
    tracef("fmi3FreeInstance(%p)", (void *)sl->c);
    CALL_VOID("fmi3FreeInstance", fmi3FreeInstance(sl->c));
    memset(sl, 0, sizeof *sl);
}

static void do_get_float64(Slot *sl, fmi3Instance c, int clean) {
    Refs r = make_refs(chance(50) ? &real_outputs : &reals, &reals, clean);
    int mismatch;
    size_t m = pick_n_values(r.n, clean, &mismatch);
    size_t size = m > r.n ? m : r.n;
    fmi3Float64 *values = (!clean && r.n > 0 && chance(3)) ? NULL : (fmi3Float64 *)array(size, sizeof *values);
    fmi3Status s;
    Shadow before = sl->shadow;
    tracef("fmi3GetFloat64(n %zu, nValues %zu, unknown %d, NULL vr %d, NULL values %d) [%s]", r.n, m, r.unknown,
           r.null, values == NULL, shadow_name(before));
    CALL(s, "fmi3GetFloat64", fmi3GetFloat64(c, r.vr, r.n, values, m));
    valid_status(s);
    if (c == NULL) expect_error(s, "NULL instance");
    else if (mismatch) expect_error(s, "nValues differs from nValueReferences (all variables are scalars)");
    else if (r.n > 0 && r.unknown) expect_error(s, "a value reference that is not a Float64 variable");
    else if (r.n > 0 && (r.null || values == NULL)) expect_error(s, "NULL array for n > 0");
    else if (known(sl) && before == S_INSTANTIATED) expect_error(s, "fmi3GetFloat64 before initialization");
    else if (before == S_ERROR) expect_ok(s, "fmi3GetFloat64 is allowed after an error (values for diagnosis)");
    else if (known(sl) && !sl->dirty) expect_ok(s, "fmi3GetFloat64 of valid variables after default initialization");
    if (s == fmi3OK && values != NULL && before == S_STEP) {
        size_t i;
        for (i = 0; i < r.n; i++) {
            const Var *v = find_var(r.vr[i]);
            if (v != NULL && keep_output(v) && !isfinite(values[i])) nonfinite_outputs++;
        }
    }
    if (c != NULL) settle(sl, s);
    free(values);
    free_refs(&r);
}

static void do_set_float64(Slot *sl, fmi3Instance c, int clean) {
    const VrList *preferred = sl->shadow == S_STEP ? &real_tunable : &real_parameters;
    Refs r;
    int mismatch;
    size_t m, size, i;
    fmi3Float64 *values;
    fmi3Status s;
    Shadow before = sl->shadow;
    if (!clean && chance(20)) preferred = chance(50) ? &real_not_settable : &real_fixed;
    r = make_refs(preferred, &reals, clean);
    m = pick_n_values(r.n, clean, &mismatch);
    size = m > r.n ? m : r.n;
    values = (!clean && r.n > 0 && chance(3)) ? NULL : (fmi3Float64 *)array(size, sizeof *values);
    for (i = 0; values != NULL && i < size; i++) values[i] = any_value(clean);
    tracef("fmi3SetFloat64(n %zu, nValues %zu, vr[0] %u = %g, unknown %d, NULL vr %d, NULL values %d) [%s]", r.n, m,
           r.n && r.vr ? r.vr[0] : 0, r.n && values ? values[0] : 0.0, r.unknown, r.null, values == NULL,
           shadow_name(before));
    CALL(s, "fmi3SetFloat64", fmi3SetFloat64(c, r.vr, r.n, values, m));
    valid_status(s);
    if (c == NULL) expect_error(s, "NULL instance");
    else if (mismatch) expect_error(s, "nValues differs from nValueReferences (all variables are scalars)");
    else if (r.n > 0 && r.unknown) expect_error(s, "a value reference that is not a Float64 variable");
    else if (r.n > 0 && (r.null || values == NULL)) expect_error(s, "NULL array for n > 0");
    else if (known(sl) && before == S_TERMINATED) expect_error(s, "fmi3SetFloat64 after fmi3Terminate");
    else if (before == S_ERROR) expect_error(s, "fmi3SetFloat64 after an error (the error state)");
    else if (known(sl) && before == S_STEP && r.n > 0 && !r.all_step)
        expect_error(s, "only inputs and tunable parameters may be set in Step Mode");
    if (c != NULL) {
        if (s <= fmi3Warning && r.n > 0) sl->dirty = 1;
        settle(sl, s);
    }
    free(values);
    free_refs(&r);
}

/* The Get/Set functions of every other type: which = 0..(2 * 13 - 1). */
static void do_other_type(Slot *sl, fmi3Instance c, int clean, int which) {
    static const char *names[] = {
        "fmi3GetFloat32", "fmi3GetInt8",   "fmi3GetUInt8",  "fmi3GetInt16", "fmi3GetUInt16", "fmi3GetInt32",
        "fmi3GetUInt32",  "fmi3GetInt64",  "fmi3GetUInt64", "fmi3GetBoolean", "fmi3GetString", "fmi3GetBinary",
        "fmi3GetClock",   "fmi3SetFloat32", "fmi3SetInt8",   "fmi3SetUInt8",  "fmi3SetInt16",  "fmi3SetUInt16",
        "fmi3SetInt32",   "fmi3SetUInt32",  "fmi3SetInt64",  "fmi3SetUInt64", "fmi3SetBoolean", "fmi3SetString",
        "fmi3SetBinary",  "fmi3SetClock"};
    static const char *texts[] = {"", "x", "%s%n", "\xff"};
    static const fmi3Byte bytes[8] = {1, 2, 3, 4, 5, 6, 7, 8};
    int type = which % 13;
    const VrList *list = &others[type];
    Refs r = make_refs(list, list, clean);
    int mismatch;
    size_t m = pick_n_values(r.n, clean, &mismatch), size = (m > r.n ? m : r.n), i;
    unsigned char *buffer = (unsigned char *)array(size, 8);
    size_t *sizes = (size_t *)array(size, sizeof *sizes);
    const char **strs = (const char **)array(size, sizeof *strs);
    const fmi3Byte **bins = (const fmi3Byte **)array(size, sizeof *bins);
    fmi3Status s = fmi3OK;
    for (i = 0; i < size * 8; i++) buffer[i] = (unsigned char)below(2); /* valid booleans too */
    for (i = 0; i < size; i++) {
        strs[i] = texts[below(4)];
        bins[i] = bytes;
        sizes[i] = below(9);
    }
    tracef("%s(n %zu, nValues %zu, unknown %d) [%s]", names[which], r.n, m, r.unknown, shadow_name(sl->shadow));
#define G(k, fn, type_) \
    case k: CALL(s, names[k], fn(c, r.vr, r.n, (type_ *)buffer, m)); break
#define S(k, fn, type_) \
    case k: CALL(s, names[k], fn(c, r.vr, r.n, (const type_ *)buffer, m)); break
    switch (which) {
        G(0, fmi3GetFloat32, fmi3Float32);
        G(1, fmi3GetInt8, fmi3Int8);
        G(2, fmi3GetUInt8, fmi3UInt8);
        G(3, fmi3GetInt16, fmi3Int16);
        G(4, fmi3GetUInt16, fmi3UInt16);
        G(5, fmi3GetInt32, fmi3Int32);
        G(6, fmi3GetUInt32, fmi3UInt32);
        G(7, fmi3GetInt64, fmi3Int64);
        G(8, fmi3GetUInt64, fmi3UInt64);
        G(9, fmi3GetBoolean, fmi3Boolean);
    case 10: CALL(s, names[10], fmi3GetString(c, r.vr, r.n, (fmi3String *)strs, m)); break;
    case 11: CALL(s, names[11], fmi3GetBinary(c, r.vr, r.n, sizes, (fmi3Binary *)bins, m)); break;
    case 12: CALL(s, names[12], fmi3GetClock(c, r.vr, r.n, (fmi3Clock *)buffer)); break;
        S(13, fmi3SetFloat32, fmi3Float32);
        S(14, fmi3SetInt8, fmi3Int8);
        S(15, fmi3SetUInt8, fmi3UInt8);
        S(16, fmi3SetInt16, fmi3Int16);
        S(17, fmi3SetUInt16, fmi3UInt16);
        S(18, fmi3SetInt32, fmi3Int32);
        S(19, fmi3SetUInt32, fmi3UInt32);
        S(20, fmi3SetInt64, fmi3Int64);
        S(21, fmi3SetUInt64, fmi3UInt64);
        S(22, fmi3SetBoolean, fmi3Boolean);
    case 23: CALL(s, names[23], fmi3SetString(c, r.vr, r.n, (const fmi3String *)strs, m)); break;
    case 24: CALL(s, names[24], fmi3SetBinary(c, r.vr, r.n, sizes, (const fmi3Binary *)bins, m)); break;
    default: CALL(s, names[25], fmi3SetClock(c, r.vr, r.n, (const fmi3Clock *)buffer)); break;
    }
#undef G
#undef S
    valid_status(s);
    if (c == NULL) expect_error(s, "NULL instance");
    else if (r.n > 0 && r.unknown) expect_error(s, "a value reference that is not a variable of this type");
    if (which == 10 && s <= fmi3Warning) {
        for (i = 0; i < r.n; i++)
            if (strs[i] == NULL || strlen(strs[i]) > 1000000) fail("fmi3GetString returned OK with a bad string");
    }
    if (c != NULL) settle(sl, s);
    free(buffer);
    free(sizes);
    free(strs);
    free(bins);
    free_refs(&r);
}

static void do_enter_initialization(Slot *sl, fmi3Instance c, int clean) {
    static const double clean_starts[] = {0.0, 0.0, 1.0, -1.0, 10.0};
    double start = clean_starts[below(5)], stop = 1.0, tolerance = 1e-6;
    int start_clean = 1;
    fmi3Status s;
    Shadow before = sl->shadow;
    if (!clean && chance(30)) {
        start = special_value();
        start_clean = 0;
    }
    if (chance(30)) stop = special_value();
    if (chance(20)) tolerance = special_value();
    tracef("fmi3EnterInitializationMode(start %g, stop %g) [%s]", start, stop, shadow_name(before));
    CALL(s, "fmi3EnterInitializationMode", fmi3EnterInitializationMode(c, (fmi3Boolean)chance(50), tolerance, start,
                                                                         (fmi3Boolean)chance(50), stop));
    valid_status(s);
    if (c == NULL) {
        expect_error(s, "NULL instance");
        return;
    }
    if (known(sl) && before != S_INSTANTIATED) expect_error(s, "fmi3EnterInitializationMode only when instantiated");
    else if (known(sl) && start_clean && !sl->dirty) expect_ok(s, "initialization with default parameters");
    if (s <= fmi3Warning) {
        sl->shadow = S_INITIALIZATION;
        sl->time = start;
        if (!start_clean) sl->dirty = 1;
    }
    settle(sl, s);
}

static void do_transition(Slot *sl, fmi3Instance c, int which) {
    static const char *names[] = {"fmi3ExitInitializationMode", "fmi3Terminate", "fmi3Reset"};
    static const Shadow from[] = {S_INITIALIZATION, S_STEP, S_NONE};
    static const Shadow to[] = {S_STEP, S_TERMINATED, S_INSTANTIATED};
    fmi3Status s = fmi3OK;
    Shadow before = sl->shadow;
    tracef("%s [%s]", names[which], shadow_name(before));
    switch (which) {
    case 0: CALL(s, names[which], fmi3ExitInitializationMode(c)); break;
    case 1: CALL(s, names[which], fmi3Terminate(c)); break;
    default: CALL(s, names[which], fmi3Reset(c)); break;
    }
    valid_status(s);
    if (c == NULL) {
        expect_error(s, "NULL instance");
        return;
    }
    if (known(sl) && from[which] != S_NONE && before != from[which]) {
        char why[160];
        snprintf(why, sizeof why, "%s is not allowed in state %s", names[which], shadow_name(before));
        expect_error(s, why);
    } else if (known(sl) && which == 2) {
        expect_ok(s, "fmi3Reset is allowed in every state, also after an error");
    } else if (known(sl) && !sl->dirty) {
        expect_ok(s, "a valid state transition with default parameters");
    }
    if (s <= fmi3Warning) {
        sl->shadow = to[which];
        if (which == 2) {
            sl->time = 0.0;
            sl->dirty = sl->odd_resources;
        }
    }
    settle(sl, s);
}

static void do_step(Slot *sl, fmi3Instance c, int clean) {
    double h = step_size(clean), t = sl->time;
    int time_ok = 1, null = !clean && chance(15);
    fmi3Boolean event = 7, terminate = 7, early = 7;
    fmi3Float64 last = -12345.0;
    fmi3Status s;
    Shadow before = sl->shadow;
    if (!clean && chance(15)) {
        switch (below(4)) {
        case 0: t = NAN; break;
        case 1: t = sl->time + 1.0; break;
        case 2: t = sl->time - 0.5; break;
        default: t = special_value(); break;
        }
        time_ok = fabs(t - sl->time) <= 1e-9 * (1.0 + fabs(sl->time));
    }
    tracef("fmi3DoStep(t %.17g, h %g, NULL outputs %d) [%s, time %.17g]", t, h, null, shadow_name(before), sl->time);
    CALL(s, "fmi3DoStep", fmi3DoStep(c, t, h, (fmi3Boolean)chance(50), null ? NULL : &event, null ? NULL : &terminate,
                                     null ? NULL : &early, null ? NULL : &last));
    valid_status(s);
    if (c == NULL) {
        expect_error(s, "NULL instance");
        return;
    }
    if (known(sl) && before != S_STEP) expect_error(s, "fmi3DoStep is only allowed in Step Mode");
    else if (!(h > 0.0) || !isfinite(h)) expect_error(s, "the communication step size must be positive and finite");
    else if (before == S_STEP && !time_ok && fabs(t - sl->time) > 1e-6 * (1.0 + fabs(sl->time)))
        expect_error(s, "currentCommunicationPoint differs from the FMU's time");
    if (s <= fmi3Warning) {
        if (!null) {
            if (early != fmi3False) fail("fmi3DoStep returned earlyReturn = %d (early return was not allowed)", early);
            if (event != fmi3False) fail("fmi3DoStep returned eventHandlingNeeded = %d without Event Mode", event);
            if (terminate != fmi3False && terminate != fmi3True) fail("fmi3DoStep: terminateSimulation = %d", terminate);
            if (!(fabs(last - (t + h)) <= 1e-9 * (1.0 + fabs(t + h))))
                fail("fmi3DoStep: lastSuccessfulTime %.17g, expected %.17g", last, t + h);
        }
        sl->shadow = S_STEP;
        sl->time = t + h;
    }
    settle(sl, s);
}

/* Functions that take only the instance, or simple out-arguments: which = 0..17. */
static void do_simple(Slot *sl, fmi3Instance c, int clean, int which) {
    static const char *names[] = {"fmi3EnterEventMode",
                                  "fmi3EnterStepMode",
                                  "fmi3EnterConfigurationMode",
                                  "fmi3ExitConfigurationMode",
                                  "fmi3EvaluateDiscreteStates",
                                  "fmi3EnterContinuousTimeMode",
                                  "fmi3UpdateDiscreteStates",
                                  "fmi3CompletedIntegratorStep",
                                  "fmi3SetTime",
                                  "fmi3SetContinuousStates",
                                  "fmi3GetContinuousStateDerivatives",
                                  "fmi3GetEventIndicators",
                                  "fmi3GetContinuousStates",
                                  "fmi3GetNominalsOfContinuousStates",
                                  "fmi3GetNumberOfEventIndicators",
                                  "fmi3GetNumberOfContinuousStates",
                                  "fmi3ActivateModelPartition",
                                  "fmi3SetDebugLogging"};
    int null = !clean && chance(20);
    size_t n = pick_count(clean), count = 99, i;
    fmi3Float64 *values = (fmi3Float64 *)array(n, sizeof *values);
    fmi3Boolean b[6] = {7, 7, 7, 7, 7, 7};
    fmi3Float64 next_time = -1.0;
    fmi3Status s = fmi3OK;
    Shadow before = sl->shadow;
    int unknown = 0;
    for (i = 0; i < n; i++) values[i] = any_value(clean);
    tracef("%s(n %zu, NULL pointers %d) [%s]", names[which], n, null, shadow_name(before));
    switch (which) {
    case 0: CALL(s, names[which], fmi3EnterEventMode(c)); break;
    case 1: CALL(s, names[which], fmi3EnterStepMode(c)); break;
    case 2: CALL(s, names[which], fmi3EnterConfigurationMode(c)); break;
    case 3: CALL(s, names[which], fmi3ExitConfigurationMode(c)); break;
    case 4: CALL(s, names[which], fmi3EvaluateDiscreteStates(c)); break;
    case 5: CALL(s, names[which], fmi3EnterContinuousTimeMode(c)); break;
    case 6:
        CALL(s, names[which],
             fmi3UpdateDiscreteStates(c, null ? NULL : &b[0], chance(80) ? &b[1] : NULL, chance(80) ? &b[2] : NULL,
                                      chance(80) ? &b[3] : NULL, chance(80) ? &b[4] : NULL,
                                      chance(80) ? &next_time : NULL));
        break;
    case 7:
        CALL(s, names[which],
             fmi3CompletedIntegratorStep(c, (fmi3Boolean)chance(50), null ? NULL : &b[0], null ? NULL : &b[1]));
        break;
    case 8: CALL(s, names[which], fmi3SetTime(c, clean ? sl->time : special_value())); break;
    case 9: CALL(s, names[which], fmi3SetContinuousStates(c, values, n)); break;
    case 10: CALL(s, names[which], fmi3GetContinuousStateDerivatives(c, values, n)); break;
    case 11: CALL(s, names[which], fmi3GetEventIndicators(c, values, n)); break;
    case 12: CALL(s, names[which], fmi3GetContinuousStates(c, values, n)); break;
    case 13: CALL(s, names[which], fmi3GetNominalsOfContinuousStates(c, values, n)); break;
    case 14: CALL(s, names[which], fmi3GetNumberOfEventIndicators(c, null ? NULL : &count)); break;
    case 15: CALL(s, names[which], fmi3GetNumberOfContinuousStates(c, null ? NULL : &count)); break;
    case 16:
        CALL(s, names[which], fmi3ActivateModelPartition(c, pick_vr(&reals, clean, &unknown), special_value()));
        break;
    default: {
        static const char *categories[] = {"logStatusError", "logAll", "", "noSuchCategory", "logEvents"};
        size_t k = below(6);
        const char **cats = (const char **)array(k, sizeof *cats);
        for (i = 0; i < k; i++) cats[i] = categories[below(5)];
        CALL(s, names[which], fmi3SetDebugLogging(c, (fmi3Boolean)chance(50), k, k == 0 && chance(50) ? NULL : cats));
        free(cats);
        break;
    }
    }
    valid_status(s);
    if (c == NULL) expect_error(s, "NULL instance");
    else if (which == 6 && known(sl) && before != S_STEP)
        expect_error(s, "fmi3UpdateDiscreteStates outside Step Mode (no Event Mode)");
    if (c != NULL) settle(sl, s);
    free(values);
}

static void do_fmu_state(Slot *sl, fmi3Instance c, int clean, int which) {
    static const char *names[] = {"fmi3GetFMUState",          "fmi3SetFMUState",       "fmi3FreeFMUState",
                                  "fmi3SerializedFMUStateSize", "fmi3SerializeFMUState", "fmi3DeserializeFMUState"};
    fmi3Status s = fmi3OK;
    fmi3FMUState state = NULL;
    size_t size = 0, buffer_size = below(4) == 0 ? 0 : 1 + below(256);
    fmi3Byte *buffer = (fmi3Byte *)array(buffer_size, 1);
    int null = !clean && chance(10);
    tracef("%s(NULL pointer %d) [%s]", names[which], null, shadow_name(sl->shadow));
    switch (which) {
    case 0: CALL(s, names[which], fmi3GetFMUState(c, null ? NULL : &state)); break;
    case 1: CALL(s, names[which], fmi3SetFMUState(c, c ? sl->saved : NULL)); break;
    case 2: CALL(s, names[which], fmi3FreeFMUState(c, null || c == NULL ? NULL : &sl->saved)); break;
    case 3: CALL(s, names[which], fmi3SerializedFMUStateSize(c, c ? sl->saved : NULL, null ? NULL : &size)); break;
    case 4: CALL(s, names[which], fmi3SerializeFMUState(c, c ? sl->saved : NULL, buffer, buffer_size)); break;
    default: CALL(s, names[which], fmi3DeserializeFMUState(c, buffer, buffer_size, null ? NULL : &state)); break;
    }
    valid_status(s);
    if (c == NULL) expect_error(s, "NULL instance");
    if (c != NULL && state != NULL) {
        if (s > fmi3Warning) fail("%s returned %s but produced an FMU state", names[which], status_name(s));
        if (sl->saved != NULL) {
            fmi3Status t;
            CALL(t, "fmi3FreeFMUState", fmi3FreeFMUState(c, &sl->saved));
            valid_status(t);
        }
        sl->saved = state;
    }
    if (c != NULL) settle(sl, s);
    free(buffer);
}

/* Derivatives, dependencies, clocks: which = 0..12. */
static void do_arrays(Slot *sl, fmi3Instance c, int clean, int which) {
    Refs a = make_refs(&real_outputs, &reals, clean), b = make_refs(&real_inputs, &reals, clean);
    size_t na = a.n, nb = b.n, big = (na > nb ? na : nb) + 4, i;
    fmi3Float64 *f1 = (fmi3Float64 *)array(big, sizeof(fmi3Float64));
    fmi3Float64 *f2 = (fmi3Float64 *)array(big, sizeof(fmi3Float64));
    fmi3UInt64 *u1 = (fmi3UInt64 *)array(big, sizeof(fmi3UInt64));
    fmi3UInt64 *u2 = (fmi3UInt64 *)array(big, sizeof(fmi3UInt64));
    fmi3Int32 *orders = (fmi3Int32 *)array(big, sizeof(fmi3Int32));
    fmi3IntervalQualifier *q = (fmi3IntervalQualifier *)array(big, sizeof(fmi3IntervalQualifier));
    size_t *idx1 = (size_t *)array(big, sizeof(size_t)), *idx2 = (size_t *)array(big, sizeof(size_t));
    fmi3ValueReference *independents = (fmi3ValueReference *)array(big, sizeof(fmi3ValueReference));
    fmi3DependencyKind *kinds = (fmi3DependencyKind *)array(big, sizeof(fmi3DependencyKind));
    size_t n_deps = 99;
    int unknown = 0;
    fmi3Status s = fmi3OK;
    fmi3ValueReference vr = pick_vr(&reals, clean, &unknown);
    for (i = 0; i < big; i++) {
        static const fmi3Int32 order_values[] = {0, 1, 2, 3, -1, 2147483647};
        f1[i] = any_value(clean);
        orders[i] = order_values[below(6)];
        u1[i] = rnd();
        u2[i] = chance(10) ? 0 : rnd();
    }
    tracef("array function %d (n %zu, %zu) [%s]", which, na, nb, shadow_name(sl->shadow));
    switch (which) {
    case 0:
        CALL(s, "fmi3GetDirectionalDerivative", fmi3GetDirectionalDerivative(c, a.vr, na, b.vr, nb, f1, nb, f2, na));
        break;
    case 1: CALL(s, "fmi3GetAdjointDerivative", fmi3GetAdjointDerivative(c, a.vr, na, b.vr, nb, f1, na, f2, nb)); break;
    case 2: CALL(s, "fmi3GetOutputDerivatives", fmi3GetOutputDerivatives(c, a.vr, na, orders, f2, na)); break;
    case 3:
        CALL(s, "fmi3GetNumberOfVariableDependencies",
             fmi3GetNumberOfVariableDependencies(c, vr, chance(90) ? &n_deps : NULL));
        break;
    case 4:
        CALL(s, "fmi3GetVariableDependencies", fmi3GetVariableDependencies(c, vr, idx1, independents, idx2, kinds, na));
        break;
    case 5: CALL(s, "fmi3GetIntervalDecimal", fmi3GetIntervalDecimal(c, a.vr, na, f2, q)); break;
    case 6: CALL(s, "fmi3GetIntervalFraction", fmi3GetIntervalFraction(c, a.vr, na, u1, u2, q)); break;
    case 7: CALL(s, "fmi3GetShiftDecimal", fmi3GetShiftDecimal(c, a.vr, na, f2)); break;
    case 8: CALL(s, "fmi3GetShiftFraction", fmi3GetShiftFraction(c, a.vr, na, u1, u2)); break;
    case 9: CALL(s, "fmi3SetIntervalDecimal", fmi3SetIntervalDecimal(c, a.vr, na, f1)); break;
    case 10: CALL(s, "fmi3SetIntervalFraction", fmi3SetIntervalFraction(c, a.vr, na, u1, u2)); break;
    case 11: CALL(s, "fmi3SetShiftDecimal", fmi3SetShiftDecimal(c, a.vr, na, f1)); break;
    default: CALL(s, "fmi3SetShiftFraction", fmi3SetShiftFraction(c, a.vr, na, u1, u2)); break;
    }
    valid_status(s);
    if (c == NULL) expect_error(s, "NULL instance");
    else settle(sl, s);
    free(f1);
    free(f2);
    free(u1);
    free(u2);
    free(orders);
    free(q);
    free(idx1);
    free(idx2);
    free(independents);
    free(kinds);
    free_refs(&a);
    free_refs(&b);
}

static void do_version(void) {
    const char *v;
    CALL(v, "fmi3GetVersion", fmi3GetVersion());
    if (v == NULL || strcmp(v, fmi3Version) != 0) fail("fmi3GetVersion returned %s", v ? v : "NULL");
}

/* ---- sequences ---- */

static void dispatch(Slot *sl, fmi3Instance c, unsigned op, int clean) {
    switch (op) {
    case 1:
        if (c == NULL) {
            tracef("fmi3FreeInstance(NULL)");
            CALL_VOID("fmi3FreeInstance", fmi3FreeInstance(NULL));
        } else {
            do_free(sl);
        }
        break;
    case 2: do_enter_initialization(sl, c, clean); break;
    case 3: case 4: case 5: do_transition(sl, c, (int)op - 3); break;
    case 6: do_get_float64(sl, c, clean); break;
    case 7: do_set_float64(sl, c, clean); break;
    case 8: do_other_type(sl, c, clean, (int)below(13)); break;
    case 9: do_other_type(sl, c, clean, 13 + (int)below(13)); break;
    case 10: do_step(sl, c, clean); break;
    case 11: do_simple(sl, c, clean, (int)below(18)); break;
    case 12: do_fmu_state(sl, c, clean, (int)below(6)); break;
    case 13: do_arrays(sl, c, clean, (int)below(13)); break;
    default: do_version(); break;
    }
}

static void one_call(void) {
    static const unsigned weights[] = {4, 2, 7, 6, 3, 4, 14, 14, 4, 4, 16, 8, 3, 4, 1};
    unsigned total = 0, r, op = 0, i;
    unsigned index = below(n_slots);
    Slot *sl = &slots[index];
    int clean = chance(65);
    for (i = 0; i < sizeof weights / sizeof weights[0]; i++) total += weights[i];
    r = below(total);
    while (r >= weights[op]) r -= weights[op++];
    if (op == 0 || (sl->c == NULL && chance(50))) {
        do_instantiate(sl, index, clean);
        return;
    }
    if (sl->c == NULL || chance(4)) {
        Slot none;
        memset(&none, 0, sizeof none);
        dispatch(&none, NULL, op, clean); /* nothing is learned from calls on NULL */
    } else {
        dispatch(sl, sl->c, op, clean);
    }
}

static void run_sequence(long index, uint64_t seed) {
    unsigned i, length;
    start_sequence(index, seed);
    n_slots = chance(10) ? 5 + below(MAX_SLOTS - 4) : 1 + below(4);
    for (i = 0; i < n_slots; i++) do_instantiate(&slots[i], i, 1);
    length = 1 + below(60);
    for (i = 0; i < length; i++) one_call();
    for (i = 0; i < MAX_SLOTS; i++)
        if (slots[i].c != NULL) do_free(&slots[i]);
    alarm(0);
}

/* ---- the table of required statuses ---- */

/* IN_ERROR: in Step Mode, then a refused DoStep (step size 0) */
typedef enum { IN_INSTANTIATED, IN_INITIALIZATION, IN_STEP, IN_TERMINATED, IN_ERROR } CheckState;
typedef enum {
    K_DO_STEP,
    K_DO_STEP_ZERO,
    K_DO_STEP_NAN,
    K_DO_STEP_WRONG_TIME,
    K_GET_ALL,
    K_GET_UNKNOWN,
    K_GET_COUNT_MISMATCH,
    K_SET_INPUT,
    K_SET_FIXED,
    K_SET_OUTPUT,
    K_GET_INT32_UNKNOWN,
    K_ENTER,
    K_EXIT,
    K_TERMINATE,
    K_RESET_THEN_DO_STEP,
    K_RESET_THEN_RUN,
    K_UPDATE_DISCRETE_STATES,
    K_NULL_INSTANCE
} CheckCall;

static const struct {
    CheckState state;
    CheckCall call;
    int error; /* 1: fmi3Error required, 0: success required */
    const char *rule;
} CHECKS[] = {
    {IN_INSTANTIATED, K_DO_STEP, 1, "DoStep before initialization"},
    {IN_INITIALIZATION, K_DO_STEP, 1, "DoStep in Initialization Mode"},
    {IN_TERMINATED, K_DO_STEP, 1, "DoStep after Terminate"},
    {IN_STEP, K_DO_STEP, 0, "DoStep in Step Mode (default parameters)"},
    {IN_STEP, K_DO_STEP_ZERO, 1, "DoStep with step size 0"},
    {IN_STEP, K_DO_STEP_NAN, 1, "DoStep with step size NaN"},
    {IN_STEP, K_DO_STEP_WRONG_TIME, 1, "DoStep at a communication point other than the FMU's time"},
    {IN_INSTANTIATED, K_GET_ALL, 1, "GetFloat64 before initialization"},
    {IN_INITIALIZATION, K_GET_ALL, 0, "GetFloat64 of every variable in Initialization Mode"},
    {IN_STEP, K_GET_ALL, 0, "GetFloat64 of every variable in Step Mode"},
    {IN_TERMINATED, K_GET_ALL, 0, "GetFloat64 of every variable after Terminate"},
    {IN_INITIALIZATION, K_GET_UNKNOWN, 1, "GetFloat64 of an unknown value reference (Initialization Mode)"},
    {IN_STEP, K_GET_UNKNOWN, 1, "GetFloat64 of an unknown value reference"},
    {IN_STEP, K_GET_COUNT_MISMATCH, 1, "GetFloat64 with nValues != nValueReferences for scalars"},
    {IN_STEP, K_SET_INPUT, 0, "SetFloat64 of an input in Step Mode"},
    {IN_TERMINATED, K_SET_INPUT, 1, "SetFloat64 after Terminate"},
    {IN_INSTANTIATED, K_SET_FIXED, 0, "SetFloat64 of a fixed parameter when instantiated"},
    {IN_INITIALIZATION, K_SET_FIXED, 0, "SetFloat64 of a fixed parameter in Initialization Mode"},
    {IN_STEP, K_SET_FIXED, 1, "SetFloat64 of a non-tunable parameter in Step Mode"},
    {IN_STEP, K_SET_OUTPUT, 1, "SetFloat64 of an output in Step Mode"},
    {IN_STEP, K_GET_INT32_UNKNOWN, 1, "GetInt32 of a value reference that is no Int32"},
    {IN_STEP, K_ENTER, 1, "EnterInitializationMode in Step Mode"},
    {IN_INSTANTIATED, K_EXIT, 1, "ExitInitializationMode before EnterInitializationMode"},
    {IN_INSTANTIATED, K_TERMINATE, 1, "Terminate before initialization"},
    {IN_INITIALIZATION, K_TERMINATE, 1, "Terminate in Initialization Mode"},
    {IN_TERMINATED, K_TERMINATE, 1, "Terminate twice"},
    {IN_STEP, K_RESET_THEN_DO_STEP, 1, "DoStep after Reset (the instance is back to Instantiated)"},
    {IN_INSTANTIATED, K_UPDATE_DISCRETE_STATES, 1, "UpdateDiscreteStates before initialization"},
    {IN_ERROR, K_DO_STEP, 1, "DoStep after an error (fmi3Error: the simulation cannot be continued)"},
    {IN_ERROR, K_SET_INPUT, 1, "SetFloat64 of an input after an error"},
    {IN_ERROR, K_ENTER, 1, "EnterInitializationMode after an error"},
    {IN_ERROR, K_EXIT, 1, "ExitInitializationMode after an error"},
    {IN_ERROR, K_TERMINATE, 1, "Terminate after an error"},
    {IN_ERROR, K_UPDATE_DISCRETE_STATES, 1, "UpdateDiscreteStates after an error"},
    {IN_ERROR, K_GET_ALL, 0, "GetFloat64 of every variable after an error (values for diagnosis)"},
    {IN_ERROR, K_RESET_THEN_RUN, 0, "Reset after an error: a new run (initialization, DoStep) works"},
    {IN_STEP, K_NULL_INSTANCE, 1, "every function with a NULL instance"},
};

static fmi3Instance check_instance(CheckState state) {
    fmi3Instance c;
    fmi3Status s;
    CALL(c, "fmi3InstantiateCoSimulation",
         fmi3InstantiateCoSimulation("check", token, resource_path, fmi3False, fmi3False, fmi3False, fmi3False, NULL,
                                     0, &environment_tags[MAX_SLOTS], fuzz_log, NULL));
    if (c == NULL) fail("required-status table: fmi3InstantiateCoSimulation failed");
    slots[0].c = c;
    if (state == IN_INSTANTIATED) return c;
    CALL(s, "fmi3EnterInitializationMode", fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0));
    expect_ok(s, "entering initialization with default parameters");
    if (state == IN_INITIALIZATION) return c;
    CALL(s, "fmi3ExitInitializationMode", fmi3ExitInitializationMode(c));
    expect_ok(s, "leaving initialization with default parameters");
    if (state == IN_STEP) return c;
    if (state == IN_ERROR) {
        fmi3Boolean b[3];
        fmi3Float64 last;
        CALL(s, "fmi3DoStep", fmi3DoStep(c, 0.0, 0.0, fmi3True, &b[0], &b[1], &b[2], &last));
        expect_error(s, "DoStep with step size 0");
        return c;
    }
    CALL(s, "fmi3Terminate", fmi3Terminate(c));
    expect_ok(s, "terminating in Step Mode");
    return c;
}

static void null_instance_calls(void) {
    fmi3ValueReference vr[1] = {0};
    fmi3Float64 f[1] = {0.0};
    fmi3Int32 i32[1] = {0};
    fmi3Boolean b[4] = {0, 0, 0, 0};
    fmi3FMUState state = NULL;
    size_t size, idx[1];
    fmi3Byte bytes[4] = {0};
    fmi3DependencyKind kind[1];
    fmi3Status s;
#define NULL_CALL(name, expression)         \
    do {                                    \
        CALL(s, name, expression);          \
        expect_error(s, "a NULL instance"); \
    } while (0)
    CALL_VOID("fmi3FreeInstance", fmi3FreeInstance(NULL));
    NULL_CALL("fmi3SetDebugLogging", fmi3SetDebugLogging(NULL, fmi3True, 0, NULL));
    NULL_CALL("fmi3EnterInitializationMode", fmi3EnterInitializationMode(NULL, fmi3False, 0, 0, fmi3False, 0));
    NULL_CALL("fmi3ExitInitializationMode", fmi3ExitInitializationMode(NULL));
    NULL_CALL("fmi3EnterEventMode", fmi3EnterEventMode(NULL));
    NULL_CALL("fmi3Terminate", fmi3Terminate(NULL));
    NULL_CALL("fmi3Reset", fmi3Reset(NULL));
    NULL_CALL("fmi3GetFloat64", fmi3GetFloat64(NULL, vr, 1, f, 1));
    NULL_CALL("fmi3SetFloat64", fmi3SetFloat64(NULL, vr, 1, f, 1));
    NULL_CALL("fmi3GetInt32", fmi3GetInt32(NULL, vr, 1, i32, 1));
    NULL_CALL("fmi3SetInt32", fmi3SetInt32(NULL, vr, 1, i32, 1));
    NULL_CALL("fmi3GetBoolean", fmi3GetBoolean(NULL, vr, 1, b, 1));
    NULL_CALL("fmi3GetNumberOfVariableDependencies", fmi3GetNumberOfVariableDependencies(NULL, 0, &size));
    NULL_CALL("fmi3GetVariableDependencies", fmi3GetVariableDependencies(NULL, 0, idx, vr, idx, kind, 1));
    NULL_CALL("fmi3GetFMUState", fmi3GetFMUState(NULL, &state));
    NULL_CALL("fmi3SetFMUState", fmi3SetFMUState(NULL, NULL));
    NULL_CALL("fmi3FreeFMUState", fmi3FreeFMUState(NULL, &state));
    NULL_CALL("fmi3SerializedFMUStateSize", fmi3SerializedFMUStateSize(NULL, NULL, &size));
    NULL_CALL("fmi3SerializeFMUState", fmi3SerializeFMUState(NULL, NULL, bytes, sizeof bytes));
    NULL_CALL("fmi3DeserializeFMUState", fmi3DeserializeFMUState(NULL, bytes, sizeof bytes, &state));
    NULL_CALL("fmi3GetDirectionalDerivative", fmi3GetDirectionalDerivative(NULL, vr, 1, vr, 1, f, 1, f, 1));
    NULL_CALL("fmi3GetAdjointDerivative", fmi3GetAdjointDerivative(NULL, vr, 1, vr, 1, f, 1, f, 1));
    NULL_CALL("fmi3EnterConfigurationMode", fmi3EnterConfigurationMode(NULL));
    NULL_CALL("fmi3ExitConfigurationMode", fmi3ExitConfigurationMode(NULL));
    NULL_CALL("fmi3EvaluateDiscreteStates", fmi3EvaluateDiscreteStates(NULL));
    NULL_CALL("fmi3UpdateDiscreteStates", fmi3UpdateDiscreteStates(NULL, &b[0], &b[1], &b[2], &b[3], &b[0], f));
    NULL_CALL("fmi3EnterContinuousTimeMode", fmi3EnterContinuousTimeMode(NULL));
    NULL_CALL("fmi3CompletedIntegratorStep", fmi3CompletedIntegratorStep(NULL, fmi3False, &b[0], &b[1]));
    NULL_CALL("fmi3SetTime", fmi3SetTime(NULL, 0.0));
    NULL_CALL("fmi3SetContinuousStates", fmi3SetContinuousStates(NULL, f, 1));
    NULL_CALL("fmi3GetContinuousStateDerivatives", fmi3GetContinuousStateDerivatives(NULL, f, 1));
    NULL_CALL("fmi3GetEventIndicators", fmi3GetEventIndicators(NULL, f, 1));
    NULL_CALL("fmi3GetContinuousStates", fmi3GetContinuousStates(NULL, f, 1));
    NULL_CALL("fmi3GetNominalsOfContinuousStates", fmi3GetNominalsOfContinuousStates(NULL, f, 1));
    NULL_CALL("fmi3GetNumberOfEventIndicators", fmi3GetNumberOfEventIndicators(NULL, &size));
    NULL_CALL("fmi3GetNumberOfContinuousStates", fmi3GetNumberOfContinuousStates(NULL, &size));
    NULL_CALL("fmi3EnterStepMode", fmi3EnterStepMode(NULL));
    NULL_CALL("fmi3GetOutputDerivatives", fmi3GetOutputDerivatives(NULL, vr, 1, i32, f, 1));
    NULL_CALL("fmi3DoStep", fmi3DoStep(NULL, 0.0, 1e-3, fmi3False, &b[0], &b[1], &b[2], f));
    NULL_CALL("fmi3ActivateModelPartition", fmi3ActivateModelPartition(NULL, 0, 0.0));
#undef NULL_CALL
}

static void run_checks(void) {
    size_t k;
    int skipped = 0;
    current_sequence = -1;
    for (k = 0; k < sizeof CHECKS / sizeof CHECKS[0]; k++) {
        fmi3Instance c;
        fmi3Status s = fmi3OK;
        fmi3ValueReference *vr = (fmi3ValueReference *)array(n_vars + 2, sizeof *vr);
        fmi3Float64 *values = (fmi3Float64 *)array(n_vars + 2, sizeof *values);
        fmi3Int32 i32[1];
        fmi3Boolean b[4];
        fmi3Float64 next;
        const VrList *list = NULL;
        trace_count = 0;
        tracef("required-status check %zu: %s", k, CHECKS[k].rule);
        c = check_instance(CHECKS[k].state);
        switch (CHECKS[k].call) {
        case K_DO_STEP: CALL(s, "fmi3DoStep", fmi3DoStep(c, 0.0, 1e-3, fmi3True, &b[0], &b[1], &b[2], &next)); break;
        case K_DO_STEP_ZERO: CALL(s, "fmi3DoStep", fmi3DoStep(c, 0.0, 0.0, fmi3True, &b[0], &b[1], &b[2], &next)); break;
        case K_DO_STEP_NAN: CALL(s, "fmi3DoStep", fmi3DoStep(c, 0.0, NAN, fmi3True, &b[0], &b[1], &b[2], &next)); break;
        case K_DO_STEP_WRONG_TIME:
            CALL(s, "fmi3DoStep", fmi3DoStep(c, 0.5, 1e-3, fmi3True, &b[0], &b[1], &b[2], &next));
            break;
        case K_GET_ALL: CALL(s, "fmi3GetFloat64", fmi3GetFloat64(c, reals.vr, reals.n, values, reals.n)); break;
        case K_GET_UNKNOWN:
            vr[0] = max_vr + 1;
            CALL(s, "fmi3GetFloat64", fmi3GetFloat64(c, vr, 1, values, 1));
            break;
        case K_GET_COUNT_MISMATCH:
            vr[0] = reals.vr[0];
            CALL(s, "fmi3GetFloat64", fmi3GetFloat64(c, vr, 1, values, 2));
            break;
        case K_SET_INPUT: list = &real_inputs; break;
        case K_SET_FIXED: list = &real_fixed; break;
        case K_SET_OUTPUT: list = &real_outputs; break;
        case K_GET_INT32_UNKNOWN:
            vr[0] = reals.vr[0];
            CALL(s, "fmi3GetInt32", fmi3GetInt32(c, vr, 1, i32, 1));
            break;
        case K_ENTER:
            CALL(s, "fmi3EnterInitializationMode", fmi3EnterInitializationMode(c, fmi3False, 0, 0, fmi3False, 0));
            break;
        case K_EXIT: CALL(s, "fmi3ExitInitializationMode", fmi3ExitInitializationMode(c)); break;
        case K_TERMINATE: CALL(s, "fmi3Terminate", fmi3Terminate(c)); break;
        case K_RESET_THEN_DO_STEP:
            CALL(s, "fmi3Reset", fmi3Reset(c));
            expect_ok(s, "Reset in Step Mode");
            CALL(s, "fmi3DoStep", fmi3DoStep(c, 0.0, 1e-3, fmi3True, &b[0], &b[1], &b[2], &next));
            break;
        case K_RESET_THEN_RUN:
            CALL(s, "fmi3Reset", fmi3Reset(c));
            expect_ok(s, "Reset after an error");
            CALL(s, "fmi3EnterInitializationMode", fmi3EnterInitializationMode(c, fmi3False, 0, 0, fmi3False, 0));
            expect_ok(s, "EnterInitializationMode after Reset");
            CALL(s, "fmi3ExitInitializationMode", fmi3ExitInitializationMode(c));
            expect_ok(s, "ExitInitializationMode after Reset");
            CALL(s, "fmi3DoStep", fmi3DoStep(c, 0.0, 1e-3, fmi3True, &b[0], &b[1], &b[2], &next));
            break;
        case K_UPDATE_DISCRETE_STATES:
            CALL(s, "fmi3UpdateDiscreteStates", fmi3UpdateDiscreteStates(c, &b[0], &b[1], &b[2], &b[3], &b[0], &next));
            break;
        case K_NULL_INSTANCE: /* each call checked inside */
            null_instance_calls();
            s = fmi3Error;
            break;
        }
        if (list != NULL) {
            if (list->n == 0) {
                skipped++;
                printf("check skipped (no such variable): %s\n", CHECKS[k].rule);
                s = CHECKS[k].error ? fmi3Error : fmi3OK;
            } else {
                vr[0] = list->vr[0];
                values[0] = 0.25;
                CALL(s, "fmi3SetFloat64", fmi3SetFloat64(c, vr, 1, values, 1));
            }
        }
        if (CHECKS[k].error) expect_error(s, CHECKS[k].rule);
        else expect_ok(s, CHECKS[k].rule);
        do_free(&slots[0]);
        free(vr);
        free(values);
    }
    printf("required-status checks: %zu passed, %d skipped\n", sizeof CHECKS / sizeof CHECKS[0] - (size_t)skipped,
           skipped);
}

/* ---- leak check ---- */

static void leak_cycles(long cycles) {
    long k;
    size_t after_first = 0;
    current_sequence = -2;
    for (k = 0; k < cycles; k++) {
        fmi3Instance c;
        fmi3Status s;
        fmi3Boolean b[3];
        fmi3Float64 last;
        trace_count = 0;
        CALL(c, "fmi3InstantiateCoSimulation",
             fmi3InstantiateCoSimulation("leak", "{wrong}", resource_path, 0, 0, 0, 0, NULL, 0, NULL, fuzz_log, NULL));
        if (c != NULL) fail("leak check: a wrong instantiation token was accepted");
        CALL(c, "fmi3InstantiateCoSimulation",
             fmi3InstantiateCoSimulation("leak", token, resource_path, 0, 0, 0, 0, NULL, 0, NULL, fuzz_log, NULL));
        if (c == NULL) fail("leak check: fmi3InstantiateCoSimulation failed");
        if (k % 4 != 0) {
            CALL(s, "fmi3EnterInitializationMode", fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0));
            if (k % 4 != 1) {
                CALL(s, "fmi3ExitInitializationMode", fmi3ExitInitializationMode(c));
                CALL(s, "fmi3DoStep", fmi3DoStep(c, 0.0, 1e-3, fmi3True, &b[0], &b[1], &b[2], &last));
                CALL(s, "fmi3DoStep", fmi3DoStep(c, 1e-3, 1e-3, fmi3True, &b[0], &b[1], &b[2], &last));
                if (k % 4 == 3) {
                    CALL(s, "fmi3Reset", fmi3Reset(c));
                    CALL(s, "fmi3DoStep", fmi3DoStep(c, 0.0, 1e-3, fmi3True, &b[0], &b[1], &b[2], &last));
                } else {
                    CALL(s, "fmi3Terminate", fmi3Terminate(c));
                }
            }
            (void)s;
        }
        CALL_VOID("fmi3FreeInstance", fmi3FreeInstance(c));
        if (k == 0) after_first = allocated_bytes();
    }
    if (allocated_bytes() > after_first + 4096)
        fail("leak check: the heap grew from %zu to %zu bytes over %ld instantiate/free cycles", after_first,
             allocated_bytes(), cycles);
    printf("leak check: %ld instantiate/free cycles, heap %zu bytes after the first and after the last\n", cycles,
           allocated_bytes());
}

int main(int argc, char **argv) {
    Options o = parse_options(argc, argv);
    long k;
    int t;
    install_handlers();
    verbose_log = getenv("FUZZ_VERBOSE") != NULL;
    load_table(o.table);
    resource_path = o.resources;
    select_vrs(&reals, "Float64", NULL);
    select_vrs(&real_inputs, "Float64", keep_input);
    select_vrs(&real_tunable, "Float64", keep_tunable);
    select_vrs(&real_parameters, "Float64", keep_parameter);
    select_vrs(&real_fixed, "Float64", keep_fixed_parameter);
    select_vrs(&real_not_settable, "Float64", keep_not_settable);
    select_vrs(&real_outputs, "Float64", keep_output);
    for (t = 0; t < N_OTHER; t++) select_vrs(&others[t], OTHER_TYPES[t], NULL);
    if (reals.n == 0) {
        fprintf(stderr, "no Float64 variables\n");
        return 2;
    }
    if (o.checks) run_checks();
    for (k = o.first; k < o.first + o.sequences; k++) run_sequence(k, o.seed);
    if (o.sequences > 0)
        printf("fuzz: %ld sequences, %lu calls, %lu log messages, %lu required statuses checked, "
               "%lu non-finite outputs returned with fmi3OK\n",
               o.sequences, calls_made, logs_seen, checks_passed, nonfinite_outputs);
    if (o.leak_cycles > 0) leak_cycles(o.leak_cycles);
    return 0;
}
