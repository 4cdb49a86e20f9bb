/* fmi2_fuzz.c - FMI 2.0 co-simulation call-sequence fuzzer (see fuzz_common.h and tests/test_fmi_fuzz.py).
 *
 * Compiled together with one FMU's sources/ (so the fmi2XXX functions are linked in directly):
 *     gcc -std=c99 -D_POSIX_C_SOURCE=200809L -g -O1 -fsanitize=address,undefined ... fmi2_fuzz.c sources/\*.c
 * Usage: fmi2_fuzz TABLE RESOURCE_URI SEED SEQUENCES [--first K] [--leak CYCLES] [--no-checks] [--label L]
 */
#include "fmi2Functions.h"
#include "fuzz_common.h"

#define MAX_SLOTS 12

typedef struct {
    fmi2Component c;
    fmi2CallbackFunctions *callbacks; /* valid from fmi2Instantiate to fmi2FreeInstance */
    Shadow shadow;
    double time;   /* the FMU time as far as the driver knows it (shadow step / initialization) */
    int dirty;     /* values or a start time were set since instantiation or reset: success not required */
    int odd_resources; /* instantiated with another resource location than resources/ (a model may need it) */
    fmi2FMUstate saved;
} Slot;

static Slot slots[MAX_SLOTS];
static unsigned n_slots;
static int environment_tags[MAX_SLOTS + 1]; /* componentEnvironment points at one of them */
static const char *resource_uri;
static long outstanding; /* allocateMemory minus freeMemory */
static int verbose_log;

static VrList reals, real_inputs, real_tunable, real_parameters, real_fixed, real_not_settable, real_outputs;
static VrList integers, booleans, strings;

static const char *status_name(fmi2Status s) {
    switch (s) {
    case fmi2OK: return "fmi2OK";
    case fmi2Warning: return "fmi2Warning";
    case fmi2Discard: return "fmi2Discard";
    case fmi2Error: return "fmi2Error";
    case fmi2Fatal: return "fmi2Fatal";
    case fmi2Pending: return "fmi2Pending";
    default: return "(not an fmi2Status)";
    }
}

/* ---- callbacks ---- */

static void *fuzz_allocate(size_t n, size_t size) {
    void *p = calloc(n, size);
    if (p != NULL) outstanding++;
    return p;
}

static void fuzz_free(void *p) {
    if (p != NULL) outstanding--;
    free(p);
}

static void fuzz_logger(fmi2ComponentEnvironment environment, fmi2String instanceName, fmi2Status status,
                        fmi2String category, fmi2String message, ...) {
    char text[4096];
    va_list args;
    int known_environment = environment == NULL;
    unsigned i;
    logs_seen++;
    for (i = 0; i <= MAX_SLOTS; i++) known_environment |= environment == (void *)&environment_tags[i];
    if (!known_environment) fail("logger: componentEnvironment %p was never passed to the FMU", environment);
    if (message == NULL) fail("logger: message is NULL");
    if (category == NULL) fail("logger: category is NULL");
    if ((int)status < (int)fmi2OK || (int)status > (int)fmi2Fatal) fail("logger: invalid status %d", (int)status);
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args); /* the message is a format string (the FMU passes "%s", text) */
    va_end(args);
    if (instanceName != NULL && strlen(instanceName) > 100000) fail("logger: instance name is not terminated");
    if (text[0] == '\0') fail("logger: empty message (category %s)", category);
    if (verbose_log) fprintf(stderr, "  log [%s] %s %s: %s\n", status_name(status), instanceName, category, text);
}

static fmi2CallbackFunctions *new_callbacks(int slot, int variant) {
    fmi2CallbackFunctions *cb = (fmi2CallbackFunctions *)array(1, sizeof *cb);
    cb->logger = variant == 1 ? NULL : fuzz_logger;
    cb->allocateMemory = variant == 2 ? NULL : fuzz_allocate;
    cb->freeMemory = variant == 3 ? NULL : fuzz_free;
    cb->stepFinished = NULL;
    cb->componentEnvironment = chance(10) ? NULL : (void *)&environment_tags[slot];
    return cb;
}

/* ---- checks of returned statuses ---- */

static void valid_status(fmi2Status s) {
    if ((int)s < (int)fmi2OK || (int)s > (int)fmi2Fatal)
        fail("%s returned %d (%s): not a status it may return", current_call, (int)s, status_name(s));
}

static void expect_error(fmi2Status s, const char *why) {
    valid_status(s);
    if (s != fmi2Error) fail("%s returned %s, but fmi2Error is required: %s", current_call, status_name(s), why);
    checks_passed++;
}

static void expect_ok(fmi2Status s, const char *why) {
    valid_status(s);
    if (s > fmi2Warning) fail("%s returned %s, but success is required: %s", current_call, status_name(s), why);
    checks_passed++;
}

/* After a call on a live instance: what its status tells about the state. */
static void settle(Slot *sl, fmi2Status s) {
    /* every error enters the error state; a discard leaves the state as it was; after fatal nothing is known */
    if (s == fmi2Error) sl->shadow = S_ERROR;
    else if (s == fmi2Fatal) sl->shadow = S_UNKNOWN;
}

static int known(const Slot *sl) {
    return sl->shadow == S_INSTANTIATED || sl->shadow == S_INITIALIZATION || sl->shadow == S_STEP ||
           sl->shadow == S_TERMINATED || sl->shadow == S_ERROR;
}

/* ---- value-reference arrays ---- */

typedef struct {
    fmi2ValueReference *vr;
    size_t n;
    int unknown;   /* some value reference is not a variable of the type */
    int null;      /* vr passed as NULL although n > 0 */
    int all_step;  /* all settable in step mode */
} Refs;

static Refs make_refs(const VrList *preferred, const VrList *type_list, int clean) {
    Refs r;
    size_t i;
    r.n = pick_count(clean);
    r.vr = (fmi2ValueReference *)array(r.n, sizeof *r.vr);
    r.unknown = 0;
    r.all_step = 1;
    for (i = 0; i < r.n; i++) {
        int unknown = 0;
        r.vr[i] = pick_vr(chance(70) ? preferred : type_list, clean, &unknown);
        if (!unknown) { /* of this type? */
            unsigned k;
            int found = 0;
            for (k = 0; k < type_list->n; k++) found |= type_list->vr[k] == r.vr[i];
            unknown = !found;
        }
        r.unknown |= unknown;
        if (!settable_in_step_mode(find_var(r.vr[i])) || unknown) r.all_step = 0;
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

/* ---- one call of each kind ---- */

static const char *start_times_clean[] = {"0", "1", "-1", "10"};

static void do_instantiate(Slot *sl, unsigned index, int clean) {
    static char long_name[300], long_uri[5000];
    const char *name = "inst";
    char name_buffer[32];
    const char *guid = token;
    const char *resources = resource_uri;
    fmi2Type type = fmi2CoSimulation;
    int variant = 0, valid = 1, must_refuse = 0;
    fmi2CallbackFunctions *cb;
    fmi2Component c;
    if (sl->c != NULL) return;
    snprintf(name_buffer, sizeof name_buffer, "inst%u", index);
    name = name_buffer;
    if (!clean) {
        if (long_name[0] == '\0') {
            memset(long_name, 'n', sizeof long_name - 1);
            memset(long_uri, 'x', sizeof long_uri - 1);
            memcpy(long_uri, "file:///", 8);
        }
        switch (below(14)) {
        case 0: name = NULL, valid = 0; break;
        case 1: name = "", valid = 0; break;
        case 2: name = long_name; break;
        case 3: name = "%s%n%x%s %99999999s"; break;
        case 4: guid = "{00000000-0000-0000-0000-000000000000}", valid = 0, must_refuse = 1; break;
        case 5: guid = NULL, valid = 0; break;
        case 6: guid = "", valid = 0, must_refuse = 1; break;
        case 7: type = fmi2ModelExchange, valid = 0, must_refuse = 1; break;
        case 8: variant = 1 + (int)below(3), valid = variant == 1; break; /* NULL logger is tolerated */
        case 9: resources = NULL; break;
        case 10: resources = ""; break;
        case 11: {
            static const char *uris[] = {"file:///nonexistent/dir/", "http://example.com/x", "file://host/x",
                                         "file:///%ZZ", "file:%2", "file:", "/not/a/uri", "file:///tmp/%00x"};
            resources = uris[below(8)];
            break;
        }
        case 12: resources = long_uri; break;
        default: break;
        }
    }
    cb = chance(clean ? 0 : 3) ? NULL : new_callbacks((int)index, variant);
    if (cb == NULL) valid = 0;
    tracef("fmi2Instantiate(slot %u, name %.20s%s, guid %s, uri %.40s, callbacks %s)", index,
           name ? name : "NULL", name && strlen(name) > 20 ? "..." : "", guid == token ? "ok" : (guid ? guid : "NULL"),
           resources ? resources : "NULL", cb ? (variant ? "partial" : "ok") : "NULL");
    CALL(c, "fmi2Instantiate", fmi2Instantiate(name, type, guid, resources, cb, (fmi2Boolean)chance(50),
                                                (fmi2Boolean)chance(50)));
    if (valid && c == NULL) fail("fmi2Instantiate refused a valid instantiation (slot %u)", index);
    if (must_refuse && c != NULL) {
        fail("fmi2Instantiate accepted a wrong GUID or fmuType (the standard requires refusing it)");
    }
    if (c == NULL) {
        free(cb);
        return;
    }
    sl->c = c;
    sl->callbacks = cb;
    sl->shadow = S_INSTANTIATED;
    sl->time = 0.0;
    sl->odd_resources = resources != resource_uri;
    sl->dirty = sl->odd_resources;
    sl->saved = NULL;
}

static void do_free(Slot *sl) {
    if (sl->saved != NULL) {
        fmi2Status s;
        CALL(s, "fmi2FreeFMUstate", fmi2FreeFMUstate(sl->c, &sl->saved));
        valid_status(s);
    }
    tracef("fmi2FreeInstance(%p)", (void *)sl->c);
    CALL_VOID("fmi2FreeInstance", fmi2FreeInstance(sl->c));
    free(sl->callbacks);
    memset(sl, 0, sizeof *sl);
}

static void do_get_real(Slot *sl, fmi2Component c, int clean) {
    Refs r = make_refs(chance(50) ? &real_outputs : &reals, &reals, clean);
    fmi2Real *values = (!clean && r.n > 0 && chance(3)) ? NULL : (fmi2Real *)array(r.n, sizeof *values);
    fmi2Status s;
    Shadow before = sl->shadow;
    tracef("fmi2GetReal(n %zu, vr[0] %u, unknown %d, NULL vr %d, NULL values %d) [%s]", r.n, r.n ? (r.vr ? r.vr[0] : 0) : 0,
           r.unknown, r.null, values == NULL, shadow_name(before));
    CALL(s, "fmi2GetReal", fmi2GetReal(c, r.vr, r.n, values));
    valid_status(s);
    if (c == NULL) expect_error(s, "NULL instance");
    else if (r.n > 0 && r.unknown) expect_error(s, "a value reference that is not a Real variable");
    else if (r.n > 0 && (r.null || values == NULL)) expect_error(s, "NULL array for n > 0");
    else if (known(sl) && before == S_INSTANTIATED) expect_error(s, "fmi2GetReal is not allowed before initialization");
    else if (before == S_ERROR) expect_ok(s, "fmi2GetReal is allowed in the error state (values for diagnosis)");
    else if (known(sl) && !sl->dirty) expect_ok(s, "fmi2GetReal of valid variables after default initialization");
    if (s == fmi2OK && values != NULL && before == S_STEP) {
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

static void do_set_real(Slot *sl, fmi2Component c, int clean) {
    const VrList *preferred = sl->shadow == S_STEP ? &real_tunable : &real_parameters;
    Refs r;
    fmi2Real *values;
    fmi2Status s;
    size_t i;
    Shadow before = sl->shadow;
    if (!clean && chance(20)) preferred = chance(50) ? &real_not_settable : &real_fixed;
    r = make_refs(preferred, &reals, clean);
    values = (!clean && r.n > 0 && chance(3)) ? NULL : (fmi2Real *)array(r.n, sizeof *values);
    for (i = 0; values != NULL && i < r.n; i++) values[i] = any_value(clean);
    tracef("fmi2SetReal(n %zu, vr[0] %u = %g, unknown %d, NULL vr %d, NULL values %d) [%s]", r.n,
           r.n && r.vr ? r.vr[0] : 0, r.n && values ? values[0] : 0.0, r.unknown, r.null, values == NULL,
           shadow_name(before));
    CALL(s, "fmi2SetReal", fmi2SetReal(c, r.vr, r.n, values));
    valid_status(s);
    if (c == NULL) expect_error(s, "NULL instance");
    else if (r.n > 0 && r.unknown) expect_error(s, "a value reference that is not a Real variable");
    else if (r.n > 0 && (r.null || values == NULL)) expect_error(s, "NULL array for n > 0");
    else if (known(sl) && before == S_TERMINATED) expect_error(s, "fmi2SetReal is not allowed after fmi2Terminate");
    else if (before == S_ERROR) expect_error(s, "fmi2SetReal is not allowed in the error state");
    else if (known(sl) && before == S_STEP && r.n > 0 && !r.all_step)
        expect_error(s, "only inputs and tunable parameters may be set after initialization");
    if (c != NULL) {
        if (s <= fmi2Warning && r.n > 0) sl->dirty = 1;
        settle(sl, s);
    }
    free(values);
    free_refs(&r);
}

/* fmi2Get/SetInteger, Boolean, String: which = 0..5. */
static void do_other_type(Slot *sl, fmi2Component c, int clean, int which) {
    static const char *names[] = {"fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString",
                                  "fmi2SetInteger", "fmi2SetBoolean", "fmi2SetString"};
    const VrList *list = which % 3 == 0 ? &integers : which % 3 == 1 ? &booleans : &strings;
    Refs r = make_refs(list, list, clean);
    size_t n = r.n, i;
    fmi2Status s = fmi2OK;
    Shadow before = sl->shadow;
    fmi2Integer *ints = (fmi2Integer *)array(n, sizeof *ints);
    fmi2Boolean *bools = (fmi2Boolean *)array(n, sizeof *bools);
    fmi2String *strs = (fmi2String *)array(n, sizeof *strs);
    static const char *texts[] = {"", "x", "a longer string with %s and %n", "\xff\xfe"};
    for (i = 0; i < n; i++) {
        ints[i] = (fmi2Integer)rnd();
        bools[i] = (fmi2Boolean)below(3);
        strs[i] = texts[below(4)];
    }
    tracef("%s(n %zu, unknown %d) [%s]", names[which], n, r.unknown, shadow_name(before));
    switch (which) {
    case 0: CALL(s, names[which], fmi2GetInteger(c, r.vr, n, ints)); break;
    case 1: CALL(s, names[which], fmi2GetBoolean(c, r.vr, n, bools)); break;
    case 2: CALL(s, names[which], fmi2GetString(c, r.vr, n, strs)); break;
    case 3: CALL(s, names[which], fmi2SetInteger(c, r.vr, n, ints)); break;
    case 4: CALL(s, names[which], fmi2SetBoolean(c, r.vr, n, bools)); break;
    default: CALL(s, names[which], fmi2SetString(c, r.vr, n, strs)); break;
    }
    valid_status(s);
    if (c == NULL) expect_error(s, "NULL instance");
    else if (n > 0 && r.unknown) expect_error(s, "a value reference that is not a variable of this type");
    if (which == 2 && s <= fmi2Warning) {
        for (i = 0; i < n; i++)
            if (strs[i] == NULL || strlen(strs[i]) > 1000000) fail("fmi2GetString returned OK with a bad string");
    }
    if (c != NULL) settle(sl, s);
    free(ints);
    free(bools);
    free(strs);
    free_refs(&r);
}

static void do_setup(Slot *sl, fmi2Component c, int clean) {
    double start = 0.0, stop = 1.0, tolerance = 1e-6;
    int start_clean = 1;
    fmi2Status s;
    Shadow before = sl->shadow;
    if (chance(60)) start = atof(start_times_clean[below(4)]);
    if (!clean && chance(30)) {
        start = special_value();
        start_clean = 0;
    }
    if (chance(30)) stop = special_value();
    if (chance(20)) tolerance = special_value();
    tracef("fmi2SetupExperiment(start %g, stop %g) [%s]", start, stop, shadow_name(before));
    CALL(s, "fmi2SetupExperiment", fmi2SetupExperiment(c, (fmi2Boolean)chance(50), tolerance, start,
                                                         (fmi2Boolean)chance(50), stop));
    valid_status(s);
    if (c == NULL) {
        expect_error(s, "NULL instance");
        return;
    }
    if (known(sl) && before != S_INSTANTIATED) expect_error(s, "fmi2SetupExperiment only before initialization");
    else if (known(sl) && start_clean) expect_ok(s, "fmi2SetupExperiment with a finite start time after fmi2Instantiate");
    if (s <= fmi2Warning) {
        sl->shadow = S_INSTANTIATED;
        sl->time = start;
        if (!start_clean) sl->dirty = 1;
    }
    settle(sl, s);
}

static void do_transition(Slot *sl, fmi2Component c, int which) {
    static const char *names[] = {"fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate",
                                  "fmi2Reset"};
    static const Shadow from[] = {S_INSTANTIATED, S_INITIALIZATION, S_STEP, S_NONE};
    static const Shadow to[] = {S_INITIALIZATION, S_STEP, S_TERMINATED, S_INSTANTIATED};
    fmi2Status s = fmi2OK;
    Shadow before = sl->shadow;
    tracef("%s [%s]", names[which], shadow_name(before));
    switch (which) {
    case 0: CALL(s, names[which], fmi2EnterInitializationMode(c)); break;
    case 1: CALL(s, names[which], fmi2ExitInitializationMode(c)); break;
    case 2: CALL(s, names[which], fmi2Terminate(c)); break;
    default: CALL(s, names[which], fmi2Reset(c)); break;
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
    } else if (known(sl) && which == 3) {
        expect_ok(s, "fmi2Reset is allowed in every state, the error state included");
    } else if (known(sl) && !sl->dirty) {
        expect_ok(s, "a valid state transition with default parameters");
    }
    if (s <= fmi2Warning) {
        sl->shadow = to[which];
        if (which == 3) {
            sl->time = 0.0;
            sl->dirty = sl->odd_resources;
        }
    }
    settle(sl, s);
}

static void do_step(Slot *sl, fmi2Component c, int clean) {
    double h = step_size(clean), t = sl->time;
    int time_ok = 1;
    fmi2Status s;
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
    tracef("fmi2DoStep(t %.17g, h %g) [%s, time %.17g]", t, h, shadow_name(before), sl->time);
    CALL(s, "fmi2DoStep", fmi2DoStep(c, t, h, (fmi2Boolean)chance(50)));
    valid_status(s);
    if (c == NULL) {
        expect_error(s, "NULL instance");
        return;
    }
    if (known(sl) && before != S_STEP) expect_error(s, "fmi2DoStep is only allowed after initialization");
    else if (!(h > 0.0) || !isfinite(h)) expect_error(s, "the communication step size must be positive and finite");
    else if (before == S_STEP && !time_ok && fabs(t - sl->time) > 1e-6 * (1.0 + fabs(sl->time)))
        expect_error(s, "currentCommunicationPoint differs from the FMU's time");
    if (s <= fmi2Warning) {
        sl->shadow = S_STEP;
        sl->time = t + h;
    }
    settle(sl, s);
}

static void do_status(Slot *sl, fmi2Component c, int clean, int which) {
    static const char *names[] = {"fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
                                  "fmi2GetBooleanStatus", "fmi2GetStringStatus"};
    fmi2StatusKind kind = (fmi2StatusKind)below(4);
    fmi2Status value_status = (fmi2Status)77, s = fmi2OK;
    fmi2Real real = -7.0;
    fmi2Integer integer = -7;
    fmi2Boolean boolean = 7;
    fmi2String string = NULL;
    int null = !clean && chance(15);
    Shadow before = sl->shadow;
    tracef("%s(kind %d, NULL value %d) [%s]", names[which], (int)kind, null, shadow_name(before));
    switch (which) {
    case 0: CALL(s, names[which], fmi2GetStatus(c, kind, null ? NULL : &value_status)); break;
    case 1: CALL(s, names[which], fmi2GetRealStatus(c, kind, null ? NULL : &real)); break;
    case 2: CALL(s, names[which], fmi2GetIntegerStatus(c, kind, null ? NULL : &integer)); break;
    case 3: CALL(s, names[which], fmi2GetBooleanStatus(c, kind, null ? NULL : &boolean)); break;
    default: CALL(s, names[which], fmi2GetStringStatus(c, kind, null ? NULL : &string)); break;
    }
    valid_status(s);
    if (c == NULL) {
        expect_error(s, "NULL instance");
        return;
    }
    if (known(sl) && before == S_INSTANTIATED && !null)
        expect_error(s, "the fmi2GetXXXStatus functions are not allowed before initialization (the FMI layer "
                        "rejects calls in a wrong state with fmi2Error)");
    else if (known(sl) && null) expect_error(s, "a NULL value pointer");
    else if (known(sl) && ((which == 0 && kind == fmi2DoStepStatus) || (which == 1 && kind == fmi2LastSuccessfulTime) ||
                           (which == 3 && kind == fmi2Terminated)))
        expect_ok(s, "a status the FMU provides (fmi2DoStepStatus, fmi2LastSuccessfulTime, fmi2Terminated)");
    else if (known(sl) && s != fmi2Discard)
        fail("%s returned %s for a status kind the FMU does not provide: fmi2Discard is required (FMI 2.0, 4.2.3)",
             current_call, status_name(s));
    if (which == 0 && s == fmi2OK && !null && kind == fmi2DoStepStatus && known(sl) &&
        value_status != (before == S_ERROR ? fmi2Error : fmi2OK))
        fail("fmi2GetStatus(fmi2DoStepStatus) is %s in state %s", status_name(value_status), shadow_name(before));
    if (s == fmi2OK && !null) {
        if (which == 0 && ((int)value_status < 0 || (int)value_status > (int)fmi2Pending))
            fail("fmi2GetStatus returned OK but an invalid status value %d", (int)value_status);
        if (which == 1 && kind == fmi2LastSuccessfulTime && !isfinite(real))
            fail("fmi2GetRealStatus(fmi2LastSuccessfulTime) returned OK with %g", real);
        if (which == 1 && kind == fmi2LastSuccessfulTime && before == S_STEP &&
            fabs(real - sl->time) > 1e-9 * (1.0 + fabs(sl->time)))
            fail("fmi2LastSuccessfulTime %.17g differs from the time %.17g", real, sl->time);
        if (which == 3 && boolean != fmi2True && boolean != fmi2False) fail("fmi2GetBooleanStatus: bad boolean");
        if (which == 4 && string == NULL) fail("fmi2GetStringStatus returned OK and a NULL string");
    }
    settle(sl, s);
}

static void do_fmu_state(Slot *sl, fmi2Component c, int clean, int which) {
    static const char *names[] = {"fmi2GetFMUstate",          "fmi2SetFMUstate",       "fmi2FreeFMUstate",
                                  "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate"};
    fmi2Status s = fmi2OK;
    fmi2FMUstate state = NULL;
    size_t size = 0, buffer_size = below(4) == 0 ? 0 : 1 + below(256);
    fmi2Byte *buffer = (fmi2Byte *)array(buffer_size, 1);
    int null = !clean && chance(10);
    tracef("%s(NULL pointer %d, saved %p) [%s]", names[which], null, (void *)(c ? sl->saved : NULL),
           shadow_name(sl->shadow));
    switch (which) {
    case 0: CALL(s, names[which], fmi2GetFMUstate(c, null ? NULL : &state)); break;
    case 1: CALL(s, names[which], fmi2SetFMUstate(c, c ? sl->saved : NULL)); break;
    case 2: CALL(s, names[which], fmi2FreeFMUstate(c, null || c == NULL ? NULL : &sl->saved)); break;
    case 3: CALL(s, names[which], fmi2SerializedFMUstateSize(c, c ? sl->saved : NULL, null ? NULL : &size)); break;
    case 4: CALL(s, names[which], fmi2SerializeFMUstate(c, c ? sl->saved : NULL, buffer, buffer_size)); break;
    default: CALL(s, names[which], fmi2DeSerializeFMUstate(c, buffer, buffer_size, null ? NULL : &state)); break;
    }
    valid_status(s);
    if (c == NULL) expect_error(s, "NULL instance");
    if (c != NULL && state != NULL) { /* a new FMU state: keep one, free the other */
        if (s > fmi2Warning) fail("%s returned %s but produced an FMU state", names[which], status_name(s));
        if (sl->saved != NULL) {
            fmi2Status t;
            CALL(t, "fmi2FreeFMUstate", fmi2FreeFMUstate(c, &sl->saved));
            valid_status(t);
        }
        sl->saved = state;
    }
    if (c != NULL) settle(sl, s);
    free(buffer);
}

static void do_derivatives(Slot *sl, fmi2Component c, int clean, int which) {
    Refs unknowns = make_refs(&real_outputs, &reals, clean), knowns = make_refs(&real_inputs, &reals, clean);
    fmi2Real *dv_known = (fmi2Real *)array(knowns.n, sizeof(fmi2Real));
    fmi2Real *dv_unknown = (fmi2Real *)array(unknowns.n, sizeof(fmi2Real));
    fmi2Integer *order = (fmi2Integer *)array(unknowns.n, sizeof(fmi2Integer));
    fmi2Status s = fmi2OK;
    size_t i;
    for (i = 0; i < knowns.n; i++) dv_known[i] = any_value(clean);
    for (i = 0; i < unknowns.n; i++) {
        static const fmi2Integer orders[] = {0, 1, 2, 3, -1, 2147483647};
        order[i] = orders[below(6)];
        dv_unknown[i] = any_value(clean);
    }
    tracef("derivative function %d (nUnknown %zu, nKnown %zu) [%s]", which, unknowns.n, knowns.n,
           shadow_name(sl->shadow));
    switch (which) {
    case 0:
        CALL(s, "fmi2GetDirectionalDerivative",
             fmi2GetDirectionalDerivative(c, unknowns.vr, unknowns.n, knowns.vr, knowns.n, dv_known, dv_unknown));
        break;
    case 1:
        CALL(s, "fmi2SetRealInputDerivatives", fmi2SetRealInputDerivatives(c, unknowns.vr, unknowns.n, order, dv_unknown));
        break;
    default:
        CALL(s, "fmi2GetRealOutputDerivatives",
             fmi2GetRealOutputDerivatives(c, unknowns.vr, unknowns.n, order, dv_unknown));
        break;
    }
    valid_status(s);
    if (c == NULL) expect_error(s, "NULL instance");
    else settle(sl, s);
    free(dv_known);
    free(dv_unknown);
    free(order);
    free_refs(&unknowns);
    free_refs(&knowns);
}

static void do_misc(Slot *sl, fmi2Component c, int which) {
    fmi2Status s = fmi2OK;
    if (which == 0) {
        static const char *categories[] = {"logStatusError", "logAll", "", "noSuchCategory", "logEvents"};
        size_t n = below(6);
        const char **cats = (const char **)array(n, sizeof *cats);
        size_t i;
        for (i = 0; i < n; i++) cats[i] = categories[below(5)];
        tracef("fmi2SetDebugLogging(n %zu) [%s]", n, shadow_name(sl->shadow));
        CALL(s, "fmi2SetDebugLogging",
             fmi2SetDebugLogging(c, (fmi2Boolean)chance(50), n, n == 0 && chance(50) ? NULL : cats));
        free(cats);
        valid_status(s);
        if (c == NULL) expect_error(s, "NULL instance");
        else settle(sl, s);
    } else if (which == 1) {
        const char *v;
        CALL(v, "fmi2GetVersion", fmi2GetVersion());
        if (v == NULL || strcmp(v, fmi2Version) != 0) fail("fmi2GetVersion returned %s", v ? v : "NULL");
    } else {
        const char *v;
        CALL(v, "fmi2GetTypesPlatform", fmi2GetTypesPlatform());
        if (v == NULL || strcmp(v, fmi2TypesPlatform) != 0) fail("fmi2GetTypesPlatform returned %s", v ? v : "NULL");
    }
}

static void do_cancel(Slot *sl, fmi2Component c) {
    fmi2Status s;
    tracef("fmi2CancelStep [%s]", shadow_name(sl->shadow));
    CALL(s, "fmi2CancelStep", fmi2CancelStep(c));
    valid_status(s);
    if (c == NULL) expect_error(s, "NULL instance");
    else settle(sl, s);
}

/* ---- sequences ---- */

static void one_call(void) {
    /* weights of the call kinds */
    static const unsigned weights[] = {4, 2, 5, 6, 6, 3, 4, 14, 14, 4, 4, 16, 1, 4, 3, 3, 2, 1};
    unsigned total = 0, r, op = 0, i;
    unsigned index = below(n_slots);
    Slot *sl = &slots[index];
    fmi2Component c;
    int clean = chance(65);
    for (i = 0; i < sizeof weights / sizeof weights[0]; i++) total += weights[i];
    r = below(total);
    while (r >= weights[op]) r -= weights[op++];
    if (op == 0 || (sl->c == NULL && chance(50))) {
        do_instantiate(sl, index, clean);
        return;
    }
    c = chance(4) ? NULL : sl->c; /* a NULL instance now and then (and always on an empty slot) */
    if (c == NULL) {
        Slot none;
        memset(&none, 0, sizeof none);
        none.shadow = S_NONE;
        sl = &none; /* nothing is learned from calls on NULL */
        switch (op) {
        case 1: tracef("fmi2FreeInstance(NULL)"); CALL_VOID("fmi2FreeInstance", fmi2FreeInstance(NULL)); return;
        case 2: do_setup(sl, NULL, clean); return;
        case 3: case 4: case 5: case 6: do_transition(sl, NULL, (int)op - 3); return;
        case 7: do_get_real(sl, NULL, clean); return;
        case 8: do_set_real(sl, NULL, clean); return;
        case 9: case 10: do_other_type(sl, NULL, clean, (int)below(6)); return;
        case 11: do_step(sl, NULL, clean); return;
        case 12: do_cancel(sl, NULL); return;
        case 13: do_status(sl, NULL, clean, (int)below(5)); return;
        case 14: do_fmu_state(sl, NULL, clean, (int)below(6)); return;
        case 15: do_derivatives(sl, NULL, clean, (int)below(3)); return;
        default: do_misc(sl, NULL, (int)below(3)); return;
        }
    }
    switch (op) {
    case 1: do_free(sl); break;
    case 2: do_setup(sl, c, clean); break;
    case 3: case 4: case 5: case 6: do_transition(sl, c, (int)op - 3); break;
    case 7: do_get_real(sl, c, clean); break;
    case 8: do_set_real(sl, c, clean); break;
    case 9: do_other_type(sl, c, clean, (int)below(3)); break;
    case 10: do_other_type(sl, c, clean, 3 + (int)below(3)); break;
    case 11: do_step(sl, c, clean); break;
    case 12: do_cancel(sl, c); break;
    case 13: do_status(sl, c, clean, (int)below(5)); break;
    case 14: do_fmu_state(sl, c, clean, (int)below(6)); break;
    case 15: do_derivatives(sl, c, clean, (int)below(3)); break;
    case 16: do_misc(sl, c, 0); break;
    default: do_misc(sl, c, 1 + (int)below(2)); break;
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
    if (outstanding != 0) fail("%ld blocks from allocateMemory not freed after all instances were freed", outstanding);
    alarm(0);
}

/* ---- the table of required statuses ---- */

/* IN_ERROR: after initialization, then a refused DoStep (step size 0) */
typedef enum { IN_INSTANTIATED, IN_INITIALIZATION, IN_STEP, IN_TERMINATED, IN_ERROR } CheckState;
typedef enum {
    K_DO_STEP,
    K_DO_STEP_ZERO,
    K_DO_STEP_NAN,
    K_DO_STEP_WRONG_TIME,
    K_GET_REAL_ALL,
    K_GET_REAL_UNKNOWN,
    K_SET_REAL_INPUT,
    K_SET_REAL_FIXED,
    K_SET_REAL_OUTPUT,
    K_GET_INTEGER_UNKNOWN,
    K_SETUP,
    K_ENTER,
    K_EXIT,
    K_TERMINATE,
    K_RESET_THEN_DO_STEP,
    K_RESET_THEN_RUN,
    K_GET_STATUS,
    K_NULL_INSTANCE
} CheckCall;

static const struct {
    CheckState state;
    CheckCall call;
    int error; /* 1: fmi2Error required, 0: success (OK or Warning) required */
    const char *rule;
} CHECKS[] = {
    {IN_INSTANTIATED, K_DO_STEP, 1, "DoStep before initialization"},
    {IN_INITIALIZATION, K_DO_STEP, 1, "DoStep in initialization mode"},
    {IN_TERMINATED, K_DO_STEP, 1, "DoStep after Terminate"},
    {IN_STEP, K_DO_STEP, 0, "DoStep after initialization (default parameters)"},
    {IN_STEP, K_DO_STEP_ZERO, 1, "DoStep with step size 0"},
    {IN_STEP, K_DO_STEP_NAN, 1, "DoStep with step size NaN"},
    {IN_STEP, K_DO_STEP_WRONG_TIME, 1, "DoStep at a communication point other than the FMU's time"},
    {IN_INSTANTIATED, K_GET_REAL_ALL, 1, "GetReal before initialization"},
    {IN_INITIALIZATION, K_GET_REAL_ALL, 0, "GetReal of every variable in initialization mode"},
    {IN_STEP, K_GET_REAL_ALL, 0, "GetReal of every variable after initialization"},
    {IN_TERMINATED, K_GET_REAL_ALL, 0, "GetReal of every variable after Terminate"},
    {IN_INITIALIZATION, K_GET_REAL_UNKNOWN, 1, "GetReal of an unknown value reference (initialization)"},
    {IN_STEP, K_GET_REAL_UNKNOWN, 1, "GetReal of an unknown value reference"},
    {IN_STEP, K_SET_REAL_INPUT, 0, "SetReal of an input after initialization"},
    {IN_TERMINATED, K_SET_REAL_INPUT, 1, "SetReal after Terminate"},
    {IN_INSTANTIATED, K_SET_REAL_FIXED, 0, "SetReal of a fixed parameter before initialization"},
    {IN_INITIALIZATION, K_SET_REAL_FIXED, 0, "SetReal of a fixed parameter in initialization mode"},
    {IN_STEP, K_SET_REAL_FIXED, 1, "SetReal of a non-tunable parameter after initialization"},
    {IN_STEP, K_SET_REAL_OUTPUT, 1, "SetReal of an output after initialization"},
    {IN_STEP, K_GET_INTEGER_UNKNOWN, 1, "GetInteger of a value reference that is no Integer"},
    {IN_STEP, K_SETUP, 1, "SetupExperiment after initialization"},
    {IN_STEP, K_ENTER, 1, "EnterInitializationMode after initialization"},
    {IN_INSTANTIATED, K_EXIT, 1, "ExitInitializationMode before EnterInitializationMode"},
    {IN_INSTANTIATED, K_TERMINATE, 1, "Terminate before initialization"},
    {IN_INITIALIZATION, K_TERMINATE, 1, "Terminate in initialization mode"},
    {IN_TERMINATED, K_TERMINATE, 1, "Terminate twice"},
    {IN_STEP, K_RESET_THEN_DO_STEP, 1, "DoStep after Reset (the instance is back to instantiated)"},
    {IN_INSTANTIATED, K_GET_STATUS, 1, "GetRealStatus(fmi2LastSuccessfulTime) before initialization"},
    {IN_ERROR, K_DO_STEP, 1, "DoStep in the error state (after fmi2Error the simulation cannot be continued)"},
    {IN_ERROR, K_SET_REAL_INPUT, 1, "SetReal of an input in the error state"},
    {IN_ERROR, K_SETUP, 1, "SetupExperiment in the error state"},
    {IN_ERROR, K_ENTER, 1, "EnterInitializationMode in the error state"},
    {IN_ERROR, K_EXIT, 1, "ExitInitializationMode in the error state"},
    {IN_ERROR, K_TERMINATE, 1, "Terminate in the error state"},
    {IN_ERROR, K_GET_REAL_ALL, 0, "GetReal of every variable in the error state (values for diagnosis)"},
    {IN_ERROR, K_GET_STATUS, 0, "GetRealStatus(fmi2LastSuccessfulTime) in the error state"},
    {IN_ERROR, K_RESET_THEN_RUN, 0, "Reset leaves the error state: a new run (setup, initialization, DoStep) works"},
    {IN_STEP, K_NULL_INSTANCE, 1, "every function with a NULL instance"},
};

static fmi2Component check_instance(CheckState state) {
    fmi2CallbackFunctions *cb = new_callbacks(MAX_SLOTS, 0);
    fmi2Component c;
    fmi2Status s;
    cb->componentEnvironment = &environment_tags[MAX_SLOTS];
    CALL(c, "fmi2Instantiate", fmi2Instantiate("check", fmi2CoSimulation, token, resource_uri, cb, fmi2False, fmi2False));
    if (c == NULL) fail("required-status table: fmi2Instantiate failed");
    slots[0].c = c;
    slots[0].callbacks = cb;
    CALL(s, "fmi2SetupExperiment", fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    expect_ok(s, "setting up a fresh instance");
    if (state == IN_INSTANTIATED) return c;
    CALL(s, "fmi2EnterInitializationMode", fmi2EnterInitializationMode(c));
    expect_ok(s, "entering initialization with default parameters");
    if (state == IN_INITIALIZATION) return c;
    CALL(s, "fmi2ExitInitializationMode", fmi2ExitInitializationMode(c));
    expect_ok(s, "leaving initialization with default parameters");
    if (state == IN_STEP) return c;
    if (state == IN_ERROR) {
        CALL(s, "fmi2DoStep", fmi2DoStep(c, 0.0, 0.0, fmi2True));
        expect_error(s, "DoStep with step size 0");
        return c;
    }
    CALL(s, "fmi2Terminate", fmi2Terminate(c));
    expect_ok(s, "terminating after initialization");
    return c;
}

static void null_instance_calls(void) {
    fmi2ValueReference vr[1] = {0};
    fmi2Real r[1] = {0.0};
    fmi2Integer i[1] = {0};
    fmi2Boolean b[1] = {0};
    fmi2String str[1] = {""};
    fmi2Status st;
    fmi2Real real;
    fmi2Integer integer;
    fmi2Boolean boolean;
    fmi2String string;
    fmi2FMUstate state = NULL;
    size_t size;
    fmi2Byte bytes[4] = {0};
    fmi2Status s;
#define NULL_CALL(name, expression)         \
    do {                                    \
        CALL(s, name, expression);          \
        expect_error(s, "a NULL instance"); \
    } while (0)
    CALL_VOID("fmi2FreeInstance", fmi2FreeInstance(NULL));
    NULL_CALL("fmi2SetDebugLogging", fmi2SetDebugLogging(NULL, fmi2True, 0, NULL));
    NULL_CALL("fmi2SetupExperiment", fmi2SetupExperiment(NULL, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    NULL_CALL("fmi2EnterInitializationMode", fmi2EnterInitializationMode(NULL));
    NULL_CALL("fmi2ExitInitializationMode", fmi2ExitInitializationMode(NULL));
    NULL_CALL("fmi2Terminate", fmi2Terminate(NULL));
    NULL_CALL("fmi2Reset", fmi2Reset(NULL));
    NULL_CALL("fmi2GetReal", fmi2GetReal(NULL, vr, 1, r));
    NULL_CALL("fmi2GetInteger", fmi2GetInteger(NULL, vr, 1, i));
    NULL_CALL("fmi2GetBoolean", fmi2GetBoolean(NULL, vr, 1, b));
    NULL_CALL("fmi2GetString", fmi2GetString(NULL, vr, 1, str));
    NULL_CALL("fmi2SetReal", fmi2SetReal(NULL, vr, 1, r));
    NULL_CALL("fmi2SetInteger", fmi2SetInteger(NULL, vr, 1, i));
    NULL_CALL("fmi2SetBoolean", fmi2SetBoolean(NULL, vr, 1, b));
    NULL_CALL("fmi2SetString", fmi2SetString(NULL, vr, 1, str));
    NULL_CALL("fmi2GetFMUstate", fmi2GetFMUstate(NULL, &state));
    NULL_CALL("fmi2SetFMUstate", fmi2SetFMUstate(NULL, NULL));
    NULL_CALL("fmi2FreeFMUstate", fmi2FreeFMUstate(NULL, &state));
    NULL_CALL("fmi2SerializedFMUstateSize", fmi2SerializedFMUstateSize(NULL, NULL, &size));
    NULL_CALL("fmi2SerializeFMUstate", fmi2SerializeFMUstate(NULL, NULL, bytes, sizeof bytes));
    NULL_CALL("fmi2DeSerializeFMUstate", fmi2DeSerializeFMUstate(NULL, bytes, sizeof bytes, &state));
    NULL_CALL("fmi2GetDirectionalDerivative", fmi2GetDirectionalDerivative(NULL, vr, 1, vr, 1, r, r));
    NULL_CALL("fmi2SetRealInputDerivatives", fmi2SetRealInputDerivatives(NULL, vr, 1, i, r));
    NULL_CALL("fmi2GetRealOutputDerivatives", fmi2GetRealOutputDerivatives(NULL, vr, 1, i, r));
    NULL_CALL("fmi2DoStep", fmi2DoStep(NULL, 0.0, 1e-3, fmi2False));
    NULL_CALL("fmi2CancelStep", fmi2CancelStep(NULL));
    NULL_CALL("fmi2GetStatus", fmi2GetStatus(NULL, fmi2DoStepStatus, &st));
    NULL_CALL("fmi2GetRealStatus", fmi2GetRealStatus(NULL, fmi2LastSuccessfulTime, &real));
    NULL_CALL("fmi2GetIntegerStatus", fmi2GetIntegerStatus(NULL, fmi2DoStepStatus, &integer));
    NULL_CALL("fmi2GetBooleanStatus", fmi2GetBooleanStatus(NULL, fmi2Terminated, &boolean));
    NULL_CALL("fmi2GetStringStatus", fmi2GetStringStatus(NULL, fmi2PendingStatus, &string));
#undef NULL_CALL
}

static int run_checks(void) {
    size_t k;
    int skipped = 0;
    current_sequence = -1;
    for (k = 0; k < sizeof CHECKS / sizeof CHECKS[0]; k++) {
        fmi2Component c = check_instance(CHECKS[k].state);
        fmi2Status s = fmi2OK;
        fmi2ValueReference *vr = (fmi2ValueReference *)array(n_vars, sizeof *vr);
        fmi2Real *values = (fmi2Real *)array(n_vars, sizeof *values);
        fmi2Integer integer = 0;
        const VrList *list = NULL;
        trace_count = 0;
        tracef("required-status check %zu: %s", k, CHECKS[k].rule);
        switch (CHECKS[k].call) {
        case K_DO_STEP: CALL(s, "fmi2DoStep", fmi2DoStep(c, 0.0, 1e-3, fmi2True)); break;
        case K_DO_STEP_ZERO: CALL(s, "fmi2DoStep", fmi2DoStep(c, 0.0, 0.0, fmi2True)); break;
        case K_DO_STEP_NAN: CALL(s, "fmi2DoStep", fmi2DoStep(c, 0.0, NAN, fmi2True)); break;
        case K_DO_STEP_WRONG_TIME: CALL(s, "fmi2DoStep", fmi2DoStep(c, 0.5, 1e-3, fmi2True)); break;
        case K_GET_REAL_ALL:
            CALL(s, "fmi2GetReal", fmi2GetReal(c, reals.vr, reals.n, values));
            break;
        case K_GET_REAL_UNKNOWN:
            vr[0] = max_vr + 1;
            CALL(s, "fmi2GetReal", fmi2GetReal(c, vr, 1, values));
            break;
        case K_SET_REAL_INPUT: list = &real_inputs; break;
        case K_SET_REAL_FIXED: list = &real_fixed; break;
        case K_SET_REAL_OUTPUT: list = &real_outputs; break;
        case K_GET_INTEGER_UNKNOWN:
            vr[0] = reals.n > 0 ? reals.vr[0] : 0;
            CALL(s, "fmi2GetInteger", fmi2GetInteger(c, vr, 1, &integer));
            break;
        case K_SETUP: CALL(s, "fmi2SetupExperiment", fmi2SetupExperiment(c, fmi2False, 0, 0, fmi2False, 0)); break;
        case K_ENTER: CALL(s, "fmi2EnterInitializationMode", fmi2EnterInitializationMode(c)); break;
        case K_EXIT: CALL(s, "fmi2ExitInitializationMode", fmi2ExitInitializationMode(c)); break;
        case K_TERMINATE: CALL(s, "fmi2Terminate", fmi2Terminate(c)); break;
        case K_RESET_THEN_DO_STEP:
            CALL(s, "fmi2Reset", fmi2Reset(c));
            expect_ok(s, "Reset after initialization");
            CALL(s, "fmi2DoStep", fmi2DoStep(c, 0.0, 1e-3, fmi2True));
            break;
        case K_RESET_THEN_RUN:
            CALL(s, "fmi2Reset", fmi2Reset(c));
            expect_ok(s, "Reset in the error state");
            CALL(s, "fmi2SetupExperiment", fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
            expect_ok(s, "SetupExperiment after Reset");
            CALL(s, "fmi2EnterInitializationMode", fmi2EnterInitializationMode(c));
            expect_ok(s, "EnterInitializationMode after Reset");
            CALL(s, "fmi2ExitInitializationMode", fmi2ExitInitializationMode(c));
            expect_ok(s, "ExitInitializationMode after Reset");
            CALL(s, "fmi2DoStep", fmi2DoStep(c, 0.0, 1e-3, fmi2True));
            break;
        case K_GET_STATUS: {
            fmi2Real real;
            CALL(s, "fmi2GetRealStatus", fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &real));
            break;
        }
        case K_NULL_INSTANCE: /* each call checked inside */
            null_instance_calls();
            s = fmi2Error;
            break;
        }
        if (list != NULL) {
            if (list->n == 0) {
                skipped++;
                printf("check skipped (no such variable): %s\n", CHECKS[k].rule);
                s = CHECKS[k].error ? fmi2Error : fmi2OK;
            } else {
                vr[0] = list->vr[0];
                values[0] = 0.25;
                CALL(s, "fmi2SetReal", fmi2SetReal(c, vr, 1, values));
            }
        }
        if (CHECKS[k].error) expect_error(s, CHECKS[k].rule);
        else expect_ok(s, CHECKS[k].rule);
        do_free(&slots[0]);
        free(vr);
        free(values);
    }
    if (outstanding != 0) fail("required-status table: %ld blocks from allocateMemory not freed", outstanding);
    printf("required-status checks: %zu passed, %d skipped\n", sizeof CHECKS / sizeof CHECKS[0] - (size_t)skipped,
           skipped);
    return 0;
}

/* ---- leak check: instantiate/free cycles ---- */

static void leak_cycles(long cycles) {
    long k;
    size_t after_first = 0;
    current_sequence = -2;
    for (k = 0; k < cycles; k++) {
        fmi2Component c;
        fmi2CallbackFunctions *cb = new_callbacks(0, 0);
        fmi2Status s;
        rng_state = (uint64_t)k;
        trace_count = 0;
        CALL(c, "fmi2Instantiate", fmi2Instantiate("leak", fmi2CoSimulation, "{wrong}", resource_uri, cb, 0, 0));
        if (c != NULL) fail("leak check: a wrong GUID was accepted");
        CALL(c, "fmi2Instantiate", fmi2Instantiate("leak", fmi2CoSimulation, token, resource_uri, cb, 0, 0));
        if (c == NULL) fail("leak check: fmi2Instantiate failed");
        if (k % 4 != 0) {
            CALL(s, "fmi2SetupExperiment", fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0));
            CALL(s, "fmi2EnterInitializationMode", fmi2EnterInitializationMode(c));
            if (k % 4 != 1) {
                CALL(s, "fmi2ExitInitializationMode", fmi2ExitInitializationMode(c));
                CALL(s, "fmi2DoStep", fmi2DoStep(c, 0.0, 1e-3, fmi2True));
                CALL(s, "fmi2DoStep", fmi2DoStep(c, 1e-3, 1e-3, fmi2True));
                if (k % 4 == 3) {
                    CALL(s, "fmi2Reset", fmi2Reset(c));
                    CALL(s, "fmi2DoStep", fmi2DoStep(c, 0.0, 1e-3, fmi2True)); /* an error: logged */
                } else {
                    CALL(s, "fmi2Terminate", fmi2Terminate(c));
                }
            }
            (void)s;
        }
        CALL_VOID("fmi2FreeInstance", fmi2FreeInstance(c));
        free(cb);
        if (outstanding != 0) fail("leak check: %ld blocks from allocateMemory not freed (cycle %ld)", outstanding, k);
        if (k == 0) after_first = allocated_bytes();
    }
    if (allocated_bytes() > after_first + 4096)
        fail("leak check: the heap grew from %zu to %zu bytes over %ld instantiate/free cycles", after_first,
             allocated_bytes(), cycles);
    printf("leak check: %ld instantiate/free cycles, no block left\n", cycles);
}

int main(int argc, char **argv) {
    Options o = parse_options(argc, argv);
    long k;
    install_handlers();
    verbose_log = getenv("FUZZ_VERBOSE") != NULL;
    load_table(o.table);
    resource_uri = o.resources;
    select_vrs(&reals, "Real", NULL);
    select_vrs(&real_inputs, "Real", keep_input);
    select_vrs(&real_tunable, "Real", keep_tunable);
    select_vrs(&real_parameters, "Real", keep_parameter);
    select_vrs(&real_fixed, "Real", keep_fixed_parameter);
    select_vrs(&real_not_settable, "Real", keep_not_settable);
    select_vrs(&real_outputs, "Real", keep_output);
    select_vrs(&integers, "Integer", NULL);
    select_vrs(&booleans, "Boolean", NULL);
    select_vrs(&strings, "String", NULL);
    if (o.checks) run_checks();
    for (k = o.first; k < o.first + o.sequences; k++) run_sequence(k, o.seed);
    if (o.sequences > 0)
        printf("fuzz: %ld sequences, %lu calls, %lu log messages, %lu required statuses checked, "
               "%lu non-finite outputs returned with fmi2OK\n",
               o.sequences, calls_made, logs_seen, checks_passed, nonfinite_outputs);
    if (o.leak_cycles > 0) leak_cycles(o.leak_cycles);
    return 0;
}
