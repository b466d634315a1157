/* The 44 exported functions of FMI 2.0 (co-simulation and Model Exchange) of the rpsgen C FMU
 * runtime, and the small utilities of rps3_fmu.h section 1 (memory, messages). A port of the Rust runtime's fmu/src/exports.rs, logging.rs,
 * snapshot.rs and the checks of state_machine.rs: the same statuses and the same messages.
 *
 * Every entry point follows one pattern (after the Reference-FMUs' fmi2Functions.c): the
 * instance pointer and its magic number, then the state-machine check of the generated table
 * rps3_calls ("illegal call sequence" is logged and returned as fmi2Error), then the pointer
 * checks, then the work in the model files (rps3_fmu_model.c and the two it dispatches to).
 * Any fmi2Error moves the instance to the Error state (Fatal stays Fatal), as the standard
 * says; only inspection, fmi2SetFMUstate, fmi2Reset and fmi2FreeInstance remain. A state
 * the model refuses is not an error: the call returns fmi2Discard and logs the reason under
 * logStatusDiscard.
 *
 * Logging: the status categories (logStatusError, logStatusDiscard, logStatusWarning) are
 * always reported, because an importer must learn why a call did not return fmi2OK;
 * logCalls needs debug logging on and the category enabled. A message is always passed as
 * the argument of a "%s" format, so that a '%' in it (a value, a file name) is printed as it
 * is and never read as a conversion.
 *
 * FMU states: a state is the mode, the interface, the kind and a deep copy of rps3_data. Its
 * serialized form (little endian, format 6):
 *   magic "RPS3FMU" and the format version 6 (8 bytes), kind (u8: 0 inverse, 1 forward),
 *   mode (u8, RPS3_MODE_*), stop time defined (u8: 0 or 1), interface (u8: 0 co-simulation,
 *   1 Model Exchange), the number n of variable values (u32); then f64s: time, start time,
 *   stop time, x[6], input derivatives[2][3], the last valid outputs
 *   [RPS3_N_OUTPUT_SLOTS], the values of the instance's variables in ascending value
 *   reference [n]; then the strings, each a u32 byte count and UTF-8 bytes: motion_file, and
 *   a byte 1 followed by the path and the text of the motion file read at initialization
 *   (the state restores without the file; the text is parsed again), or a byte 0; last, the
 *   CRC-32 (IEEE 802.3) of all preceding bytes (u32).
 * Format 5 was the Rust runtime's (the same up to the checksum, values in table order).
 *
 * No globals (const tables only), no static mutable state: instances share nothing, and two
 * threads may drive two instances. Memory comes from the importer's callbacks; an importer
 * that gives neither allocateMemory nor freeMemory (the Rust runtime accepted that, and the
 * tests do it) gets the C library's calloc and free. */

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rps3_fmu.h"

/* ---- the exported functions (the standard's signatures; fmi2Type and fmi2StatusKind are
 * enums of the standard, passed as ints and checked) --------------------------------------- */

RPS3_FMI2_EXPORT const char *fmi2GetTypesPlatform(void);
RPS3_FMI2_EXPORT const char *fmi2GetVersion(void);
RPS3_FMI2_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn,
                                                size_t nCategories,
                                                const fmi2String categories[]);
RPS3_FMI2_EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, int fmuType,
                                               fmi2String fmuGUID,
                                               fmi2String fmuResourceLocation,
                                               const fmi2CallbackFunctions *functions,
                                               fmi2Boolean visible, fmi2Boolean loggingOn);
RPS3_FMI2_EXPORT void fmi2FreeInstance(fmi2Component c);
RPS3_FMI2_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                                                fmi2Real tolerance, fmi2Real startTime,
                                                fmi2Boolean stopTimeDefined,
                                                fmi2Real stopTime);
RPS3_FMI2_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c);
RPS3_FMI2_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c);
RPS3_FMI2_EXPORT fmi2Status fmi2Terminate(fmi2Component c);
RPS3_FMI2_EXPORT fmi2Status fmi2Reset(fmi2Component c);
RPS3_FMI2_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t nvr, fmi2Real value[]);
RPS3_FMI2_EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[],
                                           size_t nvr, fmi2Integer value[]);
RPS3_FMI2_EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[],
                                           size_t nvr, fmi2Boolean value[]);
RPS3_FMI2_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[],
                                          size_t nvr, fmi2String value[]);
RPS3_FMI2_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t nvr, const fmi2Real value[]);
RPS3_FMI2_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[],
                                           size_t nvr, const fmi2Integer value[]);
RPS3_FMI2_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[],
                                           size_t nvr, const fmi2Boolean value[]);
RPS3_FMI2_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[],
                                          size_t nvr, const fmi2String value[]);
RPS3_FMI2_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate);
RPS3_FMI2_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate);
RPS3_FMI2_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate);
RPS3_FMI2_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate,
                                                       size_t *size);
RPS3_FMI2_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate,
                                                  fmi2Byte serializedState[], size_t size);
RPS3_FMI2_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c,
                                                    const fmi2Byte serializedState[],
                                                    size_t size, fmi2FMUstate *FMUstate);
RPS3_FMI2_EXPORT fmi2Status fmi2GetDirectionalDerivative(
    fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
    const fmi2ValueReference vKnown_ref[], size_t nKnown, const fmi2Real dvKnown[],
    fmi2Real dvUnknown[]);
RPS3_FMI2_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c,
                                                        const fmi2ValueReference vr[],
                                                        size_t nvr, const fmi2Integer order[],
                                                        const fmi2Real value[]);
RPS3_FMI2_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c,
                                                         const fmi2ValueReference vr[],
                                                         size_t nvr,
                                                         const fmi2Integer order[],
                                                         fmi2Real value[]);
RPS3_FMI2_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                       fmi2Real communicationStepSize,
                                       fmi2Boolean noSetFMUStatePriorToCurrentPoint);
RPS3_FMI2_EXPORT fmi2Status fmi2CancelStep(fmi2Component c);
RPS3_FMI2_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const int s, fmi2Status *value);
RPS3_FMI2_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const int s, fmi2Real *value);
RPS3_FMI2_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const int s,
                                                 fmi2Integer *value);
RPS3_FMI2_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const int s,
                                                 fmi2Boolean *value);
RPS3_FMI2_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const int s,
                                                fmi2String *value);
RPS3_FMI2_EXPORT fmi2Status fmi2EnterEventMode(fmi2Component c);
RPS3_FMI2_EXPORT fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *eventInfo);
RPS3_FMI2_EXPORT fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c);
RPS3_FMI2_EXPORT fmi2Status fmi2CompletedIntegratorStep(
    fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint, fmi2Boolean *enterEventMode,
    fmi2Boolean *terminateSimulation);
RPS3_FMI2_EXPORT fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time);
RPS3_FMI2_EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[],
                                                    size_t nx);
RPS3_FMI2_EXPORT fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[],
                                               size_t nx);
RPS3_FMI2_EXPORT fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[],
                                                   size_t ni);
RPS3_FMI2_EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx);
RPS3_FMI2_EXPORT fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c,
                                                              fmi2Real x_nominal[], size_t nx);

/* ---- memory and messages (rps3_fmu.h section 1) ------------------------------------------- */

/* The importer's pair of functions, or the C library's when it gave not both: memory is
 * always freed by the allocator that made it. */
static int importer_allocates(const fmi2CallbackFunctions *cb)
{
    return cb != NULL && cb->allocateMemory != NULL && cb->freeMemory != NULL;
}

void *rps3_alloc(const fmi2CallbackFunctions *cb, size_t n, size_t size)
{
    void *p;
    /* Never a request of zero bytes: its result may be NULL, which would read as failure. */
    if (n == 0 || size == 0) {
        n = 1;
        size = 1;
    }
    if (n > (size_t)-1 / size) {
        return NULL;
    }
    p = importer_allocates(cb) ? cb->allocateMemory(n, size) : calloc(n, size);
    if (p != NULL) {
        /* calloc semantics, also from an importer whose allocator does not zero. */
        memset(p, 0, n * size);
    }
    return p;
}

void rps3_free(const fmi2CallbackFunctions *cb, void *p)
{
    if (p == NULL) {
        return;
    }
    if (importer_allocates(cb)) {
        cb->freeMemory(p);
    } else {
        free(p);
    }
}

char *rps3_strdup(const fmi2CallbackFunctions *cb, const char *s)
{
    size_t n;
    char *d;
    if (s == NULL) {
        return NULL;
    }
    n = strlen(s);
    d = (char *)rps3_alloc(cb, n + 1, 1);
    if (d != NULL) {
        memcpy(d, s, n + 1);
    }
    return d;
}

static void msg_vappend(char *msg, size_t size, size_t at, const char *fmt, va_list ap)
{
    if (msg == NULL || size == 0) {
        return;
    }
    if (at >= size) {
        at = size - 1;
    }
    (void)vsnprintf(msg + at, size - at, fmt, ap);
    /* Some C libraries do not terminate a truncated string. */
    msg[size - 1] = '\0';
}

void rps3_msg(char *msg, size_t size, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    msg_vappend(msg, size, 0, fmt, ap);
    va_end(ap);
}

void rps3_msg_append(char *msg, size_t size, const char *fmt, ...)
{
    va_list ap;
    size_t at;
    if (msg == NULL || size == 0) {
        return;
    }
    msg[size - 1] = '\0';
    at = strlen(msg);
    va_start(ap, fmt);
    msg_vappend(msg, size, at, fmt, ap);
    va_end(ap);
}

/* ---- instances, logging ------------------------------------------------------------------------ */

static const char *const interface_names[2] = {"co-simulation", "Model Exchange"};

static rps3_instance *instance_of(fmi2Component c)
{
    rps3_instance *inst = (rps3_instance *)c;
    if (inst == NULL || inst->magic != RPS3_INSTANCE_MAGIC) {
        return NULL;
    }
    return inst;
}

static void emit(const fmi2CallbackFunctions *cb, const char *name, fmi2Status status,
                 int category, const char *text)
{
    if (cb->logger == NULL) {
        return;
    }
    cb->logger(cb->componentEnvironment, name != NULL ? name : "", status,
               rps3_log_categories[category], "%s", text);
}

/* The status categories always; logCalls with debug logging on and the category enabled. */
static int wants(const rps3_instance *inst, int category)
{
    return category != RPS3_LOG_CALLS || (inst->logging_on && inst->log_enabled[category]);
}

static void log_as(const rps3_instance *inst, fmi2Status status, int category, const char *text)
{
    if (wants(inst, category)) {
        emit(&inst->cb, inst->name, status, category, text);
    }
}

static int calls_logged(const rps3_instance *inst)
{
    return wants(inst, RPS3_LOG_CALLS);
}

/* The trace of a call under logCalls, formatted only when it is wanted. */
static void trace(const rps3_instance *inst, const char *fmt, ...)
{
    char text[RPS3_MSG_MAX];
    va_list ap;
    if (!calls_logged(inst)) {
        return;
    }
    text[0] = '\0';
    va_start(ap, fmt);
    msg_vappend(text, sizeof text, 0, fmt, ap);
    va_end(ap);
    log_as(inst, fmi2OK, RPS3_LOG_CALLS, text);
}

/* Makes inst->msg start with "<func>: " (the model's messages mostly do already). */
static void prefix_msg(rps3_instance *inst, const char *func)
{
    size_t f = strlen(func), m, room = sizeof inst->msg;
    inst->msg[room - 1] = '\0';
    m = strlen(inst->msg);
    if (strncmp(inst->msg, func, f) == 0 && inst->msg[f] == ':') {
        return;
    }
    if (f + 2 >= room) {
        return;
    }
    if (m > room - 1 - (f + 2)) {
        m = room - 1 - (f + 2);
    }
    memmove(inst->msg + f + 2, inst->msg, m);
    memcpy(inst->msg, func, f);
    inst->msg[f] = ':';
    inst->msg[f + 1] = ' ';
    inst->msg[f + 2 + m] = '\0';
}

/* The end of every failing call: the message is logged, the instance is in Error. */
static fmi2Status fail_with_msg(rps3_instance *inst)
{
    log_as(inst, fmi2Error, RPS3_LOG_ERROR, inst->msg);
    if (inst->mode != RPS3_MODE_FATAL) {
        inst->mode = RPS3_MODE_ERROR;
    }
    return fmi2Error;
}

static fmi2Status fail(rps3_instance *inst, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    msg_vappend(inst->msg, sizeof inst->msg, 0, fmt, ap);
    va_end(ap);
    return fail_with_msg(inst);
}

/* A refusal of the model (its message in inst->msg), named after the entry point. */
static fmi2Status fail_model(rps3_instance *inst, const char *func)
{
    prefix_msg(inst, func);
    return fail_with_msg(inst);
}

/* The status of a call that evaluated the model: a discarded one is logged with the reason. */
static fmi2Status status_of(rps3_instance *inst, rps3_result r, const char *func)
{
    if (r == RPS3_DISCARD) {
        prefix_msg(inst, func);
        log_as(inst, fmi2Discard, RPS3_LOG_DISCARD, inst->msg);
        return fmi2Discard;
    }
    return fmi2OK;
}

/* The allowed modes of a call, for the "illegal call sequence" message. */
static void allowed_names(char *out, size_t size, unsigned allowed)
{
    int m, any = 0;
    out[0] = '\0';
    for (m = 0; m < RPS3_N_MODES; m++) {
        if (allowed & (1u << m)) {
            rps3_msg_append(out, size, "%s%s", any ? ", " : "", rps3_mode_names[m]);
            any = 1;
        }
    }
    if (!any) {
        rps3_msg(out, size, "no state of this FMU (it has no asynchronous steps)");
    }
}

/* The first step of every entry point with an instance: the instance (NULL or a pointer
 * that is not a live instance: fmi2Error, nothing to log to), the interface and the state
 * machine. NULL when the call must return fmi2Error (what was wrong is logged). */
static rps3_instance *enter(fmi2Component c, int call)
{
    rps3_instance *inst = instance_of(c);
    const rps3_call *k = &rps3_calls[call];
    if (inst == NULL) {
        return NULL;
    }
    if ((k->only == RPS3_ONLY_CS && inst->interface != RPS3_CS) ||
        (k->only == RPS3_ONLY_ME && inst->interface != RPS3_ME)) {
        (void)fail(inst,
                   "%s: illegal call: a function of %s only, and this instance was "
                   "instantiated for %s",
                   k->name, interface_names[k->only == RPS3_ONLY_CS ? RPS3_CS : RPS3_ME],
                   interface_names[inst->interface]);
        return NULL;
    }
    if (inst->mode < 0 || inst->mode >= RPS3_N_MODES || !(k->allowed & (1u << inst->mode))) {
        char allowed[512];
        allowed_names(allowed, sizeof allowed, k->allowed);
        (void)fail(inst,
                   "%s: illegal call sequence: the instance is in state %s, the call is allowed "
                   "in %s",
                   k->name,
                   (inst->mode >= 0 && inst->mode < RPS3_N_MODES) ? rps3_mode_names[inst->mode]
                                                                  : "(unknown)",
                   allowed);
        return NULL;
    }
    return inst;
}

/* `n` values at `p`: NULL is an error unless n = 0. Returns 0 after failing the call. */
static int array_ok(rps3_instance *inst, const void *p, size_t n, const char *what)
{
    if (n > 0 && p == NULL) {
        (void)fail(inst, "%s is NULL but %lu values were announced", what, (unsigned long)n);
        return 0;
    }
    return 1;
}

static int out_ok(rps3_instance *inst, const void *p, const char *what)
{
    if (p == NULL) {
        (void)fail(inst, "%s is NULL", what);
        return 0;
    }
    return 1;
}

/* ---- call traces: arrays as Rust's Debug prints them -------------------------------------------- */

#define TRACE_MAX 2048

static const char *fmt_vrs(char *out, const fmi2ValueReference *vr, size_t n)
{
    size_t i;
    rps3_msg(out, TRACE_MAX, "[");
    for (i = 0; i < n; i++) {
        rps3_msg_append(out, TRACE_MAX, "%s%u", i ? ", " : "", vr[i]);
    }
    rps3_msg_append(out, TRACE_MAX, "]");
    return out;
}

static const char *fmt_ints(char *out, const fmi2Integer *v, size_t n)
{
    size_t i;
    rps3_msg(out, TRACE_MAX, "[");
    for (i = 0; i < n; i++) {
        rps3_msg_append(out, TRACE_MAX, "%s%d", i ? ", " : "", v[i]);
    }
    rps3_msg_append(out, TRACE_MAX, "]");
    return out;
}

static const char *fmt_reals(char *out, const double *v, size_t n)
{
    char num[RPS3_F64_BUF];
    size_t i;
    rps3_msg(out, TRACE_MAX, "[");
    for (i = 0; i < n; i++) {
        rps3_msg_append(out, TRACE_MAX, "%s%s", i ? ", " : "",
                        rps3_fmt_f64(num, v[i], RPS3_FMT_DEBUG));
    }
    rps3_msg_append(out, TRACE_MAX, "]");
    return out;
}

/* A string as Rust's Debug prints it: quoted, with escapes. */
static void append_quoted(char *out, size_t size, const char *s)
{
    char q[TRACE_MAX];
    rps3_msg_append(out, size, "%s", rps3_fmt_debug_str(q, sizeof q, s != NULL ? s : ""));
}

static const char *fmt_strs(char *out, const fmi2String *v, size_t n)
{
    size_t i;
    rps3_msg(out, TRACE_MAX, "[");
    for (i = 0; i < n; i++) {
        if (i) {
            rps3_msg_append(out, TRACE_MAX, ", ");
        }
        append_quoted(out, TRACE_MAX, v[i]);
    }
    rps3_msg_append(out, TRACE_MAX, "]");
    return out;
}

static const char *fmt_real(char out[RPS3_F64_BUF], double v)
{
    return rps3_fmt_f64(out, v, RPS3_FMT_DISPLAY);
}

/* ---- common functions --------------------------------------------------------------------------- */

const char *fmi2GetTypesPlatform(void)
{
    return "default";
}

const char *fmi2GetVersion(void)
{
    return "2.0";
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    rps3_instance *inst = enter(c, RPS3_CALL_SET_DEBUG_LOGGING);
    unsigned char enabled[RPS3_N_LOG_CATEGORIES];
    size_t i, n_unknown = 0;
    int k;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!array_ok(inst, categories, nCategories, "fmi2SetDebugLogging: categories")) {
        return fmi2Error;
    }
    for (i = 0; i < nCategories; i++) {
        if (categories[i] == NULL) {
            return fail(inst, "fmi2SetDebugLogging: categories[%lu] is NULL", (unsigned long)i);
        }
    }
    /* An empty list enables every category, otherwise exactly the listed known ones. */
    for (k = 0; k < RPS3_N_LOG_CATEGORIES; k++) {
        enabled[k] = (unsigned char)(nCategories == 0);
    }
    for (i = 0; i < nCategories; i++) {
        int found = 0;
        for (k = 0; k < RPS3_N_LOG_CATEGORIES; k++) {
            if (strcmp(categories[i], rps3_log_categories[k]) == 0) {
                enabled[k] = 1;
                found = 1;
            }
        }
        n_unknown += !found;
    }
    inst->logging_on = loggingOn != fmi2False;
    memcpy(inst->log_enabled, enabled, sizeof enabled);
    if (calls_logged(inst)) {
        char list[TRACE_MAX];
        trace(inst, "fmi2SetDebugLogging(loggingOn = %d, categories = %s)", loggingOn,
              fmt_strs(list, categories, nCategories));
    }
    if (n_unknown == 0) {
        return fmi2OK;
    }
    /* Unknown names are ignored: a warning, the call did what it could. */
    rps3_msg(inst->msg, sizeof inst->msg, "fmi2SetDebugLogging: unknown log categor%s ",
             n_unknown == 1 ? "y" : "ies");
    for (i = 0, n_unknown = 0; i < nCategories; i++) {
        int found = 0;
        for (k = 0; k < RPS3_N_LOG_CATEGORIES; k++) {
            found |= strcmp(categories[i], rps3_log_categories[k]) == 0;
        }
        if (!found) {
            if (n_unknown++ > 0) {
                rps3_msg_append(inst->msg, sizeof inst->msg, ", ");
            }
            append_quoted(inst->msg, sizeof inst->msg, categories[i]);
        }
    }
    rps3_msg_append(inst->msg, sizeof inst->msg, " ignored (known: ");
    for (k = 0; k < RPS3_N_LOG_CATEGORIES; k++) {
        rps3_msg_append(inst->msg, sizeof inst->msg, "%s%s", k ? ", " : "",
                        rps3_log_categories[k]);
    }
    rps3_msg_append(inst->msg, sizeof inst->msg, "); the known ones listed are set");
    log_as(inst, fmi2Warning, RPS3_LOG_WARNING, inst->msg);
    return fmi2Warning;
}

/* Whether two parameter sets are the same robot, bit for bit (the same GUID). */
static int same_params(const rps3_param_set *a, const rps3_param_set *b)
{
    return memcmp(a->model, b->model, sizeof a->model) == 0 &&
           memcmp(a->limits, b->limits, sizeof a->limits) == 0 &&
           a->has_hydraulics == b->has_hydraulics && a->has_supply == b->has_supply &&
           (!a->has_hydraulics || memcmp(a->hydraulics, b->hydraulics, sizeof a->hydraulics) == 0);
}

static void free_instance_memory(rps3_instance *inst)
{
    fmi2CallbackFunctions cb = inst->cb;
    rps3_data_release(&cb, &inst->data);
    rps3_data_release(&cb, &inst->initial);
    rps3_free(&cb, inst->name);
    rps3_free(&cb, inst->resources_dir);
    inst->magic = 0;
    rps3_free(&cb, inst);
}

/* What fmi2Instantiate needs besides the instance itself, off the stack. */
typedef struct {
    rps3_resources res;
    rps3_param_set paper;
    char msg[RPS3_MSG_MAX];
} instantiate_work;

static fmi2Component instantiate_failed(const fmi2CallbackFunctions *cb, const char *name,
                                        instantiate_work *w)
{
    char text[RPS3_MSG_MAX];
    rps3_msg(text, sizeof text, "fmi2Instantiate: %s", w->msg);
    emit(cb, name, fmi2Error, RPS3_LOG_ERROR, text);
    rps3_resources_free(cb, &w->res);
    rps3_free(cb, w);
    return NULL;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, int fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn)
{
    fmi2CallbackFunctions cb;
    instantiate_work *w;
    rps3_instance *inst;
    const char *name;
    int kind, interface, k;
    (void)visible;
    /* Without callbacks (or a logger) nothing can be reported: refuse silently. */
    if (functions == NULL || functions->logger == NULL) {
        return NULL;
    }
    cb = *functions;
    name = instanceName != NULL ? instanceName : "";
    if (instanceName == NULL) {
        emit(&cb, name, fmi2Error, RPS3_LOG_ERROR, "fmi2Instantiate: instanceName is NULL");
        return NULL;
    }
    if (fmuType == RPS3_FMI2_CO_SIMULATION) {
        interface = RPS3_CS;
    } else if (fmuType == RPS3_FMI2_MODEL_EXCHANGE) {
        interface = RPS3_ME;
    } else {
        char text[256];
        rps3_msg(text, sizeof text,
                 "fmi2Instantiate: fmuType %d is not supported: expected fmi2ModelExchange = 0 "
                 "or fmi2CoSimulation = 1",
                 fmuType);
        emit(&cb, name, fmi2Error, RPS3_LOG_ERROR, text);
        return NULL;
    }
    if (fmuGUID == NULL) {
        emit(&cb, name, fmi2Error, RPS3_LOG_ERROR, "fmi2Instantiate: fmuGUID is NULL");
        return NULL;
    }
    w = (instantiate_work *)rps3_alloc(&cb, 1, sizeof *w);
    if (w == NULL) {
        emit(&cb, name, fmi2Error, RPS3_LOG_ERROR, "fmi2Instantiate: out of memory");
        return NULL;
    }
    if (rps3_resources_load(&cb, fmuResourceLocation, &w->res, w->msg, sizeof w->msg) !=
        RPS3_OK) {
        return instantiate_failed(&cb, name, w);
    }
    /* The archive records the model it was written for and the GUID of its description.
     * Without that record the model is told by the GUID: the C runtime knows the GUIDs of
     * the embedded paper robot's FMUs only (a GUID is a hash of the XML description). */
    if (w->res.has_record) {
        kind = w->res.kind;
        if (kind != RPS3_KIND_INVERSE && kind != RPS3_KIND_FORWARD) {
            rps3_msg(w->msg, sizeof w->msg, "unknown model kind %d in resources/model.txt", kind);
            return instantiate_failed(&cb, name, w);
        }
        if (strcmp(w->res.guid, fmuGUID) != 0) {
            rps3_msg(w->msg, sizeof w->msg,
                     "fmuGUID %s does not match the GUID %s that this %s archive was written "
                     "with",
                     fmuGUID, w->res.guid, rps3_model_identifiers[kind]);
            return instantiate_failed(&cb, name, w);
        }
    } else {
        rps3_paper_params(&w->paper);
        kind = -1;
        if (same_params(&w->res.params, &w->paper)) {
            for (k = 0; k < 2; k++) {
                if (strcmp(rps3_paper_guids[k], fmuGUID) == 0) {
                    kind = k;
                }
            }
        }
        if (kind < 0) {
            rps3_msg(w->msg, sizeof w->msg,
                     "fmuGUID %s is not one of this binary's models with the parameters of %s (",
                     fmuGUID, w->res.source);
            if (!same_params(&w->res.params, &w->paper)) {
                rps3_msg_append(w->msg, sizeof w->msg,
                                "without resources/model.txt only the embedded paper robot's "
                                "FMUs are known: ");
            }
            rps3_msg_append(w->msg, sizeof w->msg, "%s %s, %s %s)",
                            rps3_model_identifiers[RPS3_KIND_INVERSE],
                            rps3_paper_guids[RPS3_KIND_INVERSE],
                            rps3_model_identifiers[RPS3_KIND_FORWARD],
                            rps3_paper_guids[RPS3_KIND_FORWARD]);
            return instantiate_failed(&cb, name, w);
        }
    }
    inst = (rps3_instance *)rps3_alloc(&cb, 1, sizeof *inst);
    if (inst == NULL) {
        rps3_msg(w->msg, sizeof w->msg, "out of memory (an instance needs %lu bytes)",
                 (unsigned long)sizeof *inst);
        return instantiate_failed(&cb, name, w);
    }
    inst->magic = RPS3_INSTANCE_MAGIC;
    inst->kind = kind;
    inst->interface = interface;
    inst->mode = RPS3_MODE_INSTANTIATED;
    inst->vars = kind == RPS3_KIND_INVERSE ? rps3_inverse_vars : rps3_forward_vars;
    inst->n_vars = kind == RPS3_KIND_INVERSE ? rps3_inverse_n_vars : rps3_forward_n_vars;
    inst->resource_params = w->res.params;
    inst->cb = cb;
    inst->logging_on = loggingOn != fmi2False;
    memset(inst->log_enabled, 1, sizeof inst->log_enabled);
    inst->name = rps3_strdup(&cb, instanceName);
    inst->resources_dir = rps3_strdup(&cb, w->res.dir);
    if (inst->name == NULL || (w->res.dir != NULL && inst->resources_dir == NULL)) {
        free_instance_memory(inst);
        rps3_msg(w->msg, sizeof w->msg, "out of memory");
        return instantiate_failed(&cb, name, w);
    }
    if (rps3_model_instantiate(inst, inst->msg, sizeof inst->msg) != RPS3_OK) {
        rps3_msg(w->msg, sizeof w->msg, "%s", inst->msg);
        free_instance_memory(inst);
        return instantiate_failed(&cb, name, w);
    }
    trace(inst, "fmi2Instantiate: %s (%s) with parameters from %s",
          rps3_model_identifiers[kind], interface_names[interface], w->res.source);
    rps3_resources_free(&cb, &w->res);
    rps3_free(&cb, w);
    return (fmi2Component)inst;
}

void fmi2FreeInstance(fmi2Component c)
{
    rps3_instance *inst = enter(c, RPS3_CALL_FREE_INSTANCE);
    if (inst == NULL) {
        return;
    }
    trace(inst, "fmi2FreeInstance");
    free_instance_memory(inst);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                               fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    rps3_instance *inst = enter(c, RPS3_CALL_SETUP_EXPERIMENT);
    int stop_defined = stopTimeDefined != fmi2False;
    (void)toleranceDefined;
    (void)tolerance;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (calls_logged(inst)) {
        char start[RPS3_F64_BUF], stop[RPS3_F64_BUF + 8];
        if (stop_defined) {
            char num[RPS3_F64_BUF];
            rps3_msg(stop, sizeof stop, "Some(%s)",
                     rps3_fmt_f64(num, stopTime, RPS3_FMT_DEBUG));
        } else {
            rps3_msg(stop, sizeof stop, "None");
        }
        trace(inst, "fmi2SetupExperiment(startTime = %s, stopTime = %s)",
              fmt_real(start, startTime), stop);
    }
    if (rps3_setup_experiment(inst, startTime, stop_defined, stopTime, inst->msg,
                              sizeof inst->msg) != RPS3_OK) {
        return fail_model(inst, "fmi2SetupExperiment");
    }
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    rps3_instance *inst = enter(c, RPS3_CALL_ENTER_INITIALIZATION_MODE);
    if (inst == NULL) {
        return fmi2Error;
    }
    trace(inst, "fmi2EnterInitializationMode");
    inst->mode = RPS3_MODE_INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    rps3_instance *inst = enter(c, RPS3_CALL_EXIT_INITIALIZATION_MODE);
    if (inst == NULL) {
        return fmi2Error;
    }
    trace(inst, "fmi2ExitInitializationMode");
    if (rps3_exit_initialization(inst, inst->msg, sizeof inst->msg) != RPS3_OK) {
        return fail_model(inst, "fmi2ExitInitializationMode");
    }
    /* To StepComplete (co-simulation) or EventMode (Model Exchange). */
    if (inst->mode == RPS3_MODE_INITIALIZATION) {
        inst->mode = inst->interface == RPS3_CS ? RPS3_MODE_STEP_COMPLETE : RPS3_MODE_EVENT;
    }
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    rps3_instance *inst = enter(c, RPS3_CALL_TERMINATE);
    if (inst == NULL) {
        return fmi2Error;
    }
    trace(inst, "fmi2Terminate");
    inst->mode = RPS3_MODE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    rps3_instance *inst = enter(c, RPS3_CALL_RESET);
    if (inst == NULL) {
        return fmi2Error;
    }
    trace(inst, "fmi2Reset");
    if (rps3_model_reset(inst, inst->msg, sizeof inst->msg) != RPS3_OK) {
        return fail_model(inst, "fmi2Reset");
    }
    inst->mode = RPS3_MODE_INSTANTIATED;
    return fmi2OK;
}

/* ---- values ---------------------------------------------------------------------------------- */

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[])
{
    rps3_instance *inst = enter(c, RPS3_CALL_GET_REAL);
    rps3_result r;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!array_ok(inst, vr, nvr, "fmi2GetReal: vr") ||
        !array_ok(inst, value, nvr, "fmi2GetReal: value")) {
        return fmi2Error;
    }
    r = rps3_get_values(inst, vr, nvr, value, RPS3_REAL, "fmi2GetReal", inst->msg,
                        sizeof inst->msg);
    if (r == RPS3_ERROR) {
        return fail_model(inst, "fmi2GetReal");
    }
    if (calls_logged(inst)) {
        char a[TRACE_MAX], b[TRACE_MAX];
        trace(inst, "fmi2GetReal(vr = %s) -> %s", fmt_vrs(a, vr, nvr), fmt_reals(b, value, nvr));
    }
    return status_of(inst, r, "fmi2GetReal");
}

/* Integer values travel as exact doubles; the conversion saturates as Rust's `as` does. */
static fmi2Integer to_integer(double v)
{
    if (v != v) {
        return 0;
    }
    if (v >= 2147483647.0) {
        return 2147483647;
    }
    if (v <= -2147483648.0) {
        return (fmi2Integer)(-2147483647 - 1);
    }
    return (fmi2Integer)v;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[])
{
    rps3_instance *inst = enter(c, RPS3_CALL_GET_INTEGER);
    double *tmp;
    rps3_result r;
    size_t i;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!array_ok(inst, vr, nvr, "fmi2GetInteger: vr") ||
        !array_ok(inst, value, nvr, "fmi2GetInteger: value")) {
        return fmi2Error;
    }
    tmp = (double *)rps3_alloc(&inst->cb, nvr, sizeof *tmp);
    if (tmp == NULL) {
        return fail(inst, "fmi2GetInteger: out of memory for %lu values", (unsigned long)nvr);
    }
    /* No output is an Integer: this reads stored values and never evaluates the model. */
    r = rps3_get_values(inst, vr, nvr, tmp, RPS3_INTEGER, "fmi2GetInteger", inst->msg,
                        sizeof inst->msg);
    if (r != RPS3_ERROR) {
        for (i = 0; i < nvr; i++) {
            value[i] = to_integer(tmp[i]);
        }
    }
    rps3_free(&inst->cb, tmp);
    if (r == RPS3_ERROR) {
        return fail_model(inst, "fmi2GetInteger");
    }
    if (calls_logged(inst)) {
        char a[TRACE_MAX], b[TRACE_MAX];
        trace(inst, "fmi2GetInteger(vr = %s) -> %s", fmt_vrs(a, vr, nvr),
              fmt_ints(b, value, nvr));
    }
    return status_of(inst, r, "fmi2GetInteger");
}

static fmi2Status no_variables_of(rps3_instance *inst, const char *func, const char *type,
                                  const fmi2ValueReference *vr, size_t nvr)
{
    if (nvr == 0) {
        return fmi2OK;
    }
    return fail(inst, "%s: unknown value reference %u: this FMU has no %s variables", func,
                vr[0], type);
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[])
{
    rps3_instance *inst = enter(c, RPS3_CALL_GET_BOOLEAN);
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!array_ok(inst, vr, nvr, "fmi2GetBoolean: vr") ||
        !array_ok(inst, value, nvr, "fmi2GetBoolean: value")) {
        return fmi2Error;
    }
    return no_variables_of(inst, "fmi2GetBoolean", "Boolean", vr, nvr);
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[])
{
    rps3_instance *inst = enter(c, RPS3_CALL_GET_STRING);
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!array_ok(inst, vr, nvr, "fmi2GetString: vr") ||
        !array_ok(inst, value, nvr, "fmi2GetString: value")) {
        return fmi2Error;
    }
    /* The strings stay valid until the next call on the instance (FMI 2.0, 2.1.7). */
    if (rps3_get_strings(inst, vr, nvr, value, "fmi2GetString", inst->msg, sizeof inst->msg) !=
        RPS3_OK) {
        return fail_model(inst, "fmi2GetString");
    }
    if (calls_logged(inst)) {
        char a[TRACE_MAX], b[TRACE_MAX];
        trace(inst, "fmi2GetString(vr = %s) -> %s", fmt_vrs(a, vr, nvr), fmt_strs(b, value, nvr));
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[])
{
    rps3_instance *inst = enter(c, RPS3_CALL_SET_REAL);
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!array_ok(inst, vr, nvr, "fmi2SetReal: vr") ||
        !array_ok(inst, value, nvr, "fmi2SetReal: value")) {
        return fmi2Error;
    }
    if (calls_logged(inst)) {
        char a[TRACE_MAX], b[TRACE_MAX];
        trace(inst, "fmi2SetReal(vr = %s, value = %s)", fmt_vrs(a, vr, nvr),
              fmt_reals(b, value, nvr));
    }
    if (rps3_set_values(inst, vr, nvr, value, RPS3_REAL, "fmi2SetReal", inst->msg,
                        sizeof inst->msg) != RPS3_OK) {
        return fail_model(inst, "fmi2SetReal");
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[])
{
    rps3_instance *inst = enter(c, RPS3_CALL_SET_INTEGER);
    double *tmp;
    rps3_result r;
    size_t i;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!array_ok(inst, vr, nvr, "fmi2SetInteger: vr") ||
        !array_ok(inst, value, nvr, "fmi2SetInteger: value")) {
        return fmi2Error;
    }
    if (calls_logged(inst)) {
        char a[TRACE_MAX], b[TRACE_MAX];
        trace(inst, "fmi2SetInteger(vr = %s, value = %s)", fmt_vrs(a, vr, nvr),
              fmt_ints(b, value, nvr));
    }
    tmp = (double *)rps3_alloc(&inst->cb, nvr, sizeof *tmp);
    if (tmp == NULL) {
        return fail(inst, "fmi2SetInteger: out of memory for %lu values", (unsigned long)nvr);
    }
    for (i = 0; i < nvr; i++) {
        tmp[i] = (double)value[i];
    }
    r = rps3_set_values(inst, vr, nvr, tmp, RPS3_INTEGER, "fmi2SetInteger", inst->msg,
                        sizeof inst->msg);
    rps3_free(&inst->cb, tmp);
    if (r != RPS3_OK) {
        return fail_model(inst, "fmi2SetInteger");
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[])
{
    rps3_instance *inst = enter(c, RPS3_CALL_SET_BOOLEAN);
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!array_ok(inst, vr, nvr, "fmi2SetBoolean: vr") ||
        !array_ok(inst, value, nvr, "fmi2SetBoolean: value")) {
        return fmi2Error;
    }
    return no_variables_of(inst, "fmi2SetBoolean", "Boolean", vr, nvr);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[])
{
    rps3_instance *inst = enter(c, RPS3_CALL_SET_STRING);
    size_t i;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!array_ok(inst, vr, nvr, "fmi2SetString: vr") ||
        !array_ok(inst, value, nvr, "fmi2SetString: value")) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        if (value[i] == NULL) {
            return fail(inst, "fmi2SetString: value[%lu] is NULL", (unsigned long)i);
        }
    }
    if (calls_logged(inst)) {
        char a[TRACE_MAX], b[TRACE_MAX];
        trace(inst, "fmi2SetString(vr = %s, value = %s)", fmt_vrs(a, vr, nvr),
              fmt_strs(b, value, nvr));
    }
    if (rps3_set_strings(inst, vr, nvr, value, "fmi2SetString", inst->msg, sizeof inst->msg) !=
        RPS3_OK) {
        return fail_model(inst, "fmi2SetString");
    }
    return fmi2OK;
}

/* ---- FMU states -------------------------------------------------------------------------------- */

#define RPS3_STATE_MAGIC 0x5250533353544154ULL /* "RPS3STAT" */
#define STATE_FORMAT 6
#define STATE_HEADER 16
/* time, start time, stop time, x[6], input derivatives[6], the last valid outputs. */
#define STATE_FIXED_F64 (3 + 6 + 6 + RPS3_N_OUTPUT_SLOTS)

typedef struct {
    unsigned long long magic;
    int kind;
    int interface;
    int mode;
    size_t n_values;                 /* the variables of its instance: */
    unsigned char present[RPS3_VR_LIMIT]; /* by value reference (the serialized ones) */
    fmi2CallbackFunctions cb;        /* made the state and its data; frees them */
    rps3_data data;
} rps3_state;

/* The number of variables the instance has: the serialized values, in ascending value
 * reference. Two robots of one kind with the same number have the same variables (presence
 * classes are nested: always, with hydraulics, with a supply pressure). */
static size_t n_present(const rps3_instance *inst)
{
    size_t vr, n = 0;
    for (vr = 0; vr < RPS3_VR_LIMIT; vr++) {
        n += inst->var_of_vr[vr] != 0;
    }
    return n;
}

/* What a state records of its instance's variables. */
static void state_variables(rps3_state *st, const rps3_instance *inst)
{
    size_t vr;
    for (vr = 0; vr < RPS3_VR_LIMIT; vr++) {
        st->present[vr] = (unsigned char)(inst->var_of_vr[vr] != 0);
    }
    st->n_values = n_present(inst);
}

/* The state behind `s`, or NULL after failing the call. */
static rps3_state *state_of(rps3_instance *inst, fmi2FMUstate s, const char *func)
{
    rps3_state *st = (rps3_state *)s;
    if (st == NULL) {
        (void)fail(inst, "%s: FMUstate is NULL", func);
        return NULL;
    }
    if (st->magic != RPS3_STATE_MAGIC) {
        (void)fail(inst, "%s: FMUstate was not made by this FMU", func);
        return NULL;
    }
    return st;
}

/* Replaces the data of `st` by a deep copy of `src` (allocated with the state's callbacks,
 * so that the state is freed by the allocator that made it). */
static rps3_result state_take(rps3_state *st, const rps3_data *src, char *msg, size_t size)
{
    rps3_data copy;
    memset(&copy, 0, sizeof copy);
    if (rps3_data_copy(&st->cb, &copy, src, msg, size) != RPS3_OK) {
        rps3_data_release(&st->cb, &copy);
        return RPS3_ERROR;
    }
    rps3_data_release(&st->cb, &st->data);
    st->data = copy;
    return RPS3_OK;
}

static rps3_state *state_new(const fmi2CallbackFunctions *cb)
{
    rps3_state *st = (rps3_state *)rps3_alloc(cb, 1, sizeof *st);
    if (st != NULL) {
        st->magic = RPS3_STATE_MAGIC;
        st->cb = *cb;
    }
    return st;
}

static void state_free(rps3_state *st)
{
    fmi2CallbackFunctions cb = st->cb;
    rps3_data_release(&cb, &st->data);
    st->magic = 0;
    rps3_free(&cb, st);
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    rps3_instance *inst = enter(c, RPS3_CALL_GET_FMU_STATE);
    rps3_state *st;
    int made = 0;
    if (inst == NULL) {
        return fmi2Error;
    }
    trace(inst, "fmi2GetFMUstate");
    if (!out_ok(inst, FMUstate, "fmi2GetFMUstate: FMUstate")) {
        return fmi2Error;
    }
    if (*FMUstate == NULL) {
        st = state_new(&inst->cb);
        if (st == NULL) {
            return fail(inst, "fmi2GetFMUstate: out of memory");
        }
        made = 1;
    } else {
        /* The standard lets the importer pass a state back in, to be overwritten. */
        st = state_of(inst, *FMUstate, "fmi2GetFMUstate");
        if (st == NULL) {
            return fmi2Error;
        }
    }
    if (state_take(st, &inst->data, inst->msg, sizeof inst->msg) != RPS3_OK) {
        if (made) {
            state_free(st);
        }
        return fail_model(inst, "fmi2GetFMUstate");
    }
    st->kind = inst->kind;
    st->interface = inst->interface;
    st->mode = inst->mode;
    state_variables(st, inst);
    *FMUstate = (fmi2FMUstate)st;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    rps3_instance *inst = enter(c, RPS3_CALL_SET_FMU_STATE);
    rps3_state *st;
    rps3_data copy;
    size_t n;
    if (inst == NULL) {
        return fmi2Error;
    }
    trace(inst, "fmi2SetFMUstate");
    st = state_of(inst, FMUstate, "fmi2SetFMUstate");
    if (st == NULL) {
        return fmi2Error;
    }
    if (st->kind != inst->kind) {
        return fail(inst, "fmi2SetFMUstate: the state belongs to %s, this instance is %s",
                    rps3_model_identifiers[st->kind], rps3_model_identifiers[inst->kind]);
    }
    if (st->interface != inst->interface) {
        return fail(inst,
                    "fmi2SetFMUstate: the state belongs to a %s instance, this instance is %s",
                    interface_names[st->interface], interface_names[inst->interface]);
    }
    n = n_present(inst);
    if (st->n_values != n) {
        return fail(inst, "fmi2SetFMUstate: the state has %lu values, expected %lu",
                    (unsigned long)st->n_values, (unsigned long)n);
    }
    memset(&copy, 0, sizeof copy);
    if (rps3_data_copy(&inst->cb, &copy, &st->data, inst->msg, sizeof inst->msg) != RPS3_OK) {
        rps3_data_release(&inst->cb, &copy);
        return fail_model(inst, "fmi2SetFMUstate");
    }
    rps3_data_release(&inst->cb, &inst->data);
    inst->data = copy;
    inst->mode = st->mode;
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    rps3_instance *inst = enter(c, RPS3_CALL_FREE_FMU_STATE);
    rps3_state *st;
    if (inst == NULL) {
        return fmi2Error;
    }
    trace(inst, "fmi2FreeFMUstate");
    if (!out_ok(inst, FMUstate, "fmi2FreeFMUstate: FMUstate")) {
        return fmi2Error;
    }
    /* Freeing NULL is allowed. */
    if (*FMUstate != NULL) {
        st = state_of(inst, *FMUstate, "fmi2FreeFMUstate");
        if (st == NULL) {
            return fmi2Error;
        }
        state_free(st);
        *FMUstate = NULL;
    }
    return fmi2OK;
}

static const char *str_or_empty(const char *s)
{
    return s != NULL ? s : "";
}

/* The strings of a state: motion_file, and the motion's path and text when it has one. */
static size_t state_size(const rps3_state *st)
{
    size_t n = STATE_HEADER + 8 * (STATE_FIXED_F64 + st->n_values);
    n += 4 + strlen(str_or_empty(st->data.motion_file)) + 1;
    if (st->data.motion != NULL) {
        n += 8 + strlen(str_or_empty(rps3_motion_path(st->data.motion))) +
             strlen(str_or_empty(rps3_motion_text(st->data.motion)));
    }
    return n + 4;
}

/* CRC-32 of IEEE 802.3 (zlib's crc32, reflected polynomial 0xEDB88320), bit by bit: the
 * states are a few kilobytes. */
static unsigned long crc32_of(const unsigned char *b, size_t n)
{
    unsigned long crc = 0xFFFFFFFFUL;
    size_t i;
    int k;
    for (i = 0; i < n; i++) {
        crc ^= b[i];
        for (k = 0; k < 8; k++) {
            crc = (crc >> 1) ^ (0xEDB88320UL & (0UL - (crc & 1UL)));
        }
    }
    return (crc ^ 0xFFFFFFFFUL) & 0xFFFFFFFFUL;
}

static void put_u32(unsigned char *b, unsigned long v)
{
    b[0] = (unsigned char)(v & 0xFF);
    b[1] = (unsigned char)((v >> 8) & 0xFF);
    b[2] = (unsigned char)((v >> 16) & 0xFF);
    b[3] = (unsigned char)((v >> 24) & 0xFF);
}

static unsigned long get_u32(const unsigned char *b)
{
    return (unsigned long)b[0] | ((unsigned long)b[1] << 8) | ((unsigned long)b[2] << 16) |
           ((unsigned long)b[3] << 24);
}

static void put_f64(unsigned char *b, double v)
{
    unsigned long long u;
    int k;
    memcpy(&u, &v, 8);
    for (k = 0; k < 8; k++) {
        b[k] = (unsigned char)((u >> (8 * k)) & 0xFF);
    }
}

static double get_f64(const unsigned char *b)
{
    unsigned long long u = 0;
    double v;
    int k;
    for (k = 0; k < 8; k++) {
        u |= (unsigned long long)b[k] << (8 * k);
    }
    memcpy(&v, &u, 8);
    return v;
}

static size_t put_string(unsigned char *b, const char *s)
{
    size_t n = strlen(str_or_empty(s));
    put_u32(b, (unsigned long)n);
    memcpy(b + 4, str_or_empty(s), n);
    return 4 + n;
}

/* A state in the serialized order; b holds state_size(st) bytes. */
static void state_write(const rps3_state *st, unsigned char *b)
{
    const rps3_data *d = &st->data;
    size_t at = 0, i, vr;
    memcpy(b, "RPS3FMU", 7);
    b[7] = STATE_FORMAT;
    b[8] = (unsigned char)st->kind;
    b[9] = (unsigned char)st->mode;
    b[10] = (unsigned char)(d->stop_defined != 0);
    b[11] = (unsigned char)st->interface;
    put_u32(b + 12, (unsigned long)st->n_values);
    at = STATE_HEADER;
    put_f64(b + at, d->time), at += 8;
    put_f64(b + at, d->start_time), at += 8;
    put_f64(b + at, d->stop_defined ? d->stop_time : 0.0), at += 8;
    for (i = 0; i < 6; i++, at += 8) {
        put_f64(b + at, d->x[i]);
    }
    for (i = 0; i < 6; i++, at += 8) {
        put_f64(b + at, d->input_derivs[i / 3][i % 3]);
    }
    for (i = 0; i < RPS3_N_OUTPUT_SLOTS; i++, at += 8) {
        put_f64(b + at, d->last_outputs[i]);
    }
    for (vr = 0, i = 0; vr < RPS3_VR_LIMIT && i < st->n_values; vr++) {
        if (st->present[vr]) {
            put_f64(b + at, d->values[vr]);
            at += 8;
            i++;
        }
    }
    at += put_string(b + at, d->motion_file);
    if (d->motion == NULL) {
        b[at++] = 0;
    } else {
        b[at++] = 1;
        at += put_string(b + at, rps3_motion_path(d->motion));
        at += put_string(b + at, rps3_motion_text(d->motion));
    }
    put_u32(b + at, crc32_of(b, at));
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    rps3_instance *inst = enter(c, RPS3_CALL_SERIALIZED_FMU_STATE_SIZE);
    rps3_state *st;
    if (inst == NULL) {
        return fmi2Error;
    }
    st = state_of(inst, FMUstate, "fmi2SerializedFMUstateSize");
    if (st == NULL || !out_ok(inst, size, "fmi2SerializedFMUstateSize: size")) {
        return fmi2Error;
    }
    *size = state_size(st);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate,
                                 fmi2Byte serializedState[], size_t size)
{
    rps3_instance *inst = enter(c, RPS3_CALL_SERIALIZE_FMU_STATE);
    rps3_state *st;
    size_t need;
    if (inst == NULL) {
        return fmi2Error;
    }
    st = state_of(inst, FMUstate, "fmi2SerializeFMUstate");
    if (st == NULL) {
        return fmi2Error;
    }
    need = state_size(st);
    if (size < need) {
        return fail(inst,
                    "fmi2SerializeFMUstate: the buffer has %lu bytes, the state needs %lu "
                    "(fmi2SerializedFMUstateSize)",
                    (unsigned long)size, (unsigned long)need);
    }
    if (!array_ok(inst, serializedState, size, "fmi2SerializeFMUstate: serializedState")) {
        return fmi2Error;
    }
    state_write(st, (unsigned char *)serializedState);
    return fmi2OK;
}

/* The string section of a serialized state, read front to back. */
typedef struct {
    const unsigned char *b;
    size_t at, end;
} reader;

static const unsigned char *take(reader *r, size_t n, const char *what, char *msg, size_t size)
{
    const unsigned char *p;
    if (r->end - r->at < n) {
        rps3_msg(msg, size,
                 "fmi2DeSerializeFMUstate: the state ends at byte %lu inside %s (%lu bytes "
                 "announced, %lu left)",
                 (unsigned long)r->end, what, (unsigned long)n, (unsigned long)(r->end - r->at));
        return NULL;
    }
    p = r->b + r->at;
    r->at += n;
    return p;
}

/* A string: where its bytes are and how many. */
static int take_string(reader *r, const unsigned char **s, size_t *n, const char *what,
                       char *msg, size_t size)
{
    const unsigned char *len = take(r, 4, what, msg, size);
    if (len == NULL) {
        return 0;
    }
    *n = (size_t)get_u32(len);
    *s = take(r, *n, what, msg, size);
    return *s != NULL;
}

/* Well-formed UTF-8 without NUL bytes (C strings), or what is wrong. */
static const char *string_problem(const unsigned char *s, size_t n)
{
    if (n > 0 && memchr(s, 0, n) != NULL) {
        return "holds a NUL byte";
    }
    return rps3_is_utf8((const char *)s, n) ? NULL : "is not UTF-8";
}

static char *copy_bytes(const fmi2CallbackFunctions *cb, const unsigned char *s, size_t n)
{
    char *d = (char *)rps3_alloc(cb, n + 1, 1);
    if (d != NULL) {
        memcpy(d, s, n);
        d[n] = '\0';
    }
    return d;
}

/* Reads a serialized state for `inst` into `st` (its data allocated with st->cb): the
 * structure first (sizes, lengths, so that a short or long buffer is named as such), then
 * the checksum, then the meaning of every field. */
static rps3_result state_read(rps3_instance *inst, const unsigned char *b, size_t size,
                              rps3_state *st, char *msg, size_t msg_size)
{
    static const char *const F = "fmi2DeSerializeFMUstate";
    reader r;
    const unsigned char *mf, *path = NULL, *text = NULL, *crc, *flag;
    size_t mf_n, path_n = 0, text_n = 0, i, vr, n_expected;
    unsigned long n, stored, computed;
    double f[STATE_FIXED_F64];
    int kind, mode, interface, has_stop;
    rps3_data *d = &st->data;
    const char *problem;

    if (size < STATE_HEADER || memcmp(b, "RPS3FMU", 7) != 0) {
        rps3_msg(msg, msg_size, "%s: the %lu bytes are not a serialized rps3-fmu state (format %d)",
                 F, (unsigned long)size, STATE_FORMAT);
        return RPS3_ERROR;
    }
    if (b[7] != STATE_FORMAT) {
        rps3_msg(msg, msg_size,
                 "%s: format %u of the serialized state is not supported: this FMU reads "
                 "format %d (format 5 was the Rust runtime's)",
                 F, (unsigned)b[7], STATE_FORMAT);
        return RPS3_ERROR;
    }
    n = get_u32(b + 12);
    if ((size - STATE_HEADER) / 8 < STATE_FIXED_F64 ||
        ((size - STATE_HEADER) / 8 - STATE_FIXED_F64) < n) {
        rps3_msg(msg, msg_size, "%s: %lu bytes given, the header announces at least %.0f", F,
                 (unsigned long)size, STATE_HEADER + 8.0 * (STATE_FIXED_F64 + (double)n));
        return RPS3_ERROR;
    }
    r.b = b;
    r.at = STATE_HEADER + 8 * (STATE_FIXED_F64 + (size_t)n);
    r.end = size;
    if (!take_string(&r, &mf, &mf_n, "motion_file", msg, msg_size)) {
        return RPS3_ERROR;
    }
    flag = take(&r, 1, "the motion flag", msg, msg_size);
    if (flag == NULL) {
        return RPS3_ERROR;
    }
    if (*flag > 1) {
        rps3_msg(msg, msg_size, "%s: motion flag %u: expected 0 or 1", F, (unsigned)*flag);
        return RPS3_ERROR;
    }
    if (*flag == 1 &&
        (!take_string(&r, &path, &path_n, "the motion file's path", msg, msg_size) ||
         !take_string(&r, &text, &text_n, "the motion file's text", msg, msg_size))) {
        return RPS3_ERROR;
    }
    crc = take(&r, 4, "the checksum", msg, msg_size);
    if (crc == NULL) {
        return RPS3_ERROR;
    }
    if (r.at != r.end) {
        rps3_msg(msg, msg_size, "%s: %lu bytes follow the end of the state at byte %lu", F,
                 (unsigned long)(r.end - r.at), (unsigned long)r.at);
        return RPS3_ERROR;
    }
    stored = get_u32(crc);
    computed = crc32_of(b, (size_t)(crc - b));
    if (stored != computed) {
        rps3_msg(msg, msg_size,
                 "%s: checksum mismatch: the state is corrupted (CRC-32 0x%08lx stored, 0x%08lx "
                 "computed)",
                 F, stored, computed);
        return RPS3_ERROR;
    }

    kind = b[8];
    if (kind != RPS3_KIND_INVERSE && kind != RPS3_KIND_FORWARD) {
        rps3_msg(msg, msg_size, "%s: unknown model kind %d", F, kind);
        return RPS3_ERROR;
    }
    if (kind != inst->kind) {
        rps3_msg(msg, msg_size, "%s: the state belongs to %s, this instance is %s", F,
                 rps3_model_identifiers[kind], rps3_model_identifiers[inst->kind]);
        return RPS3_ERROR;
    }
    mode = b[9];
    if (mode >= RPS3_N_MODES) {
        rps3_msg(msg, msg_size, "%s: unknown instance state %d", F, mode);
        return RPS3_ERROR;
    }
    interface = b[11];
    if (interface != RPS3_CS && interface != RPS3_ME) {
        rps3_msg(msg, msg_size, "%s: unknown interface %d", F, interface);
        return RPS3_ERROR;
    }
    if (interface != inst->interface) {
        rps3_msg(msg, msg_size, "%s: the state belongs to a %s instance, this instance is %s", F,
                 interface_names[interface], interface_names[inst->interface]);
        return RPS3_ERROR;
    }
    /* A state of one interface in a mode of the other cannot be restored. */
    if ((interface == RPS3_CS && (mode == RPS3_MODE_EVENT || mode == RPS3_MODE_CONTINUOUS_TIME)) ||
        (interface == RPS3_ME &&
         (mode == RPS3_MODE_STEP_COMPLETE || mode == RPS3_MODE_STEP_FAILED ||
          mode == RPS3_MODE_STEP_CANCELED))) {
        rps3_msg(msg, msg_size, "%s: state %s is not a state of %s", F, rps3_mode_names[mode],
                 interface_names[interface]);
        return RPS3_ERROR;
    }
    if (b[10] > 1) {
        rps3_msg(msg, msg_size, "%s: stop time flag %u: expected 0 or 1", F, (unsigned)b[10]);
        return RPS3_ERROR;
    }
    has_stop = b[10];
    n_expected = n_present(inst);
    if (n != n_expected) {
        rps3_msg(msg, msg_size, "%s: the state has %lu values, expected %lu", F, n,
                 (unsigned long)n_expected);
        return RPS3_ERROR;
    }
    for (i = 0; i < STATE_FIXED_F64; i++) {
        f[i] = get_f64(b + STATE_HEADER + 8 * i);
    }
    /* The times, the integrator state, the input derivatives and the last valid outputs of
     * a state this FMU serialized are finite (variable values may be NaN before they are
     * first computed); anything else would surface as NaN outputs later. */
    for (i = 0; i < STATE_FIXED_F64; i++) {
        if ((i != 2 || has_stop) && !isfinite(f[i])) {
            char num[RPS3_F64_BUF];
            rps3_msg(msg, msg_size,
                     "%s: value %lu of the serialized state is %s: expected a finite number", F,
                     (unsigned long)i, fmt_real(num, f[i]));
            return RPS3_ERROR;
        }
    }
    problem = string_problem(mf, mf_n);
    if (problem == NULL && path != NULL) {
        problem = string_problem(path, path_n);
        if (problem == NULL) {
            problem = string_problem(text, text_n);
            if (problem != NULL) {
                rps3_msg(msg, msg_size, "%s: the motion file's text %s", F, problem);
                return RPS3_ERROR;
            }
        } else {
            rps3_msg(msg, msg_size, "%s: the motion file's path %s", F, problem);
            return RPS3_ERROR;
        }
    } else if (problem != NULL) {
        rps3_msg(msg, msg_size, "%s: motion_file %s", F, problem);
        return RPS3_ERROR;
    }

    st->kind = kind;
    st->interface = interface;
    st->mode = mode;
    state_variables(st, inst);
    d->time = f[0];
    d->start_time = f[1];
    d->stop_defined = has_stop;
    d->stop_time = has_stop ? f[2] : 0.0;
    for (i = 0; i < 6; i++) {
        d->x[i] = f[3 + i];
        d->input_derivs[i / 3][i % 3] = f[9 + i];
    }
    for (i = 0; i < RPS3_N_OUTPUT_SLOTS; i++) {
        d->last_outputs[i] = f[15 + i];
    }
    /* The variables the robot lacks keep their values from instantiation. */
    memcpy(d->values, inst->initial.values, sizeof d->values);
    for (vr = 0, i = 0; vr < RPS3_VR_LIMIT; vr++) {
        if (inst->var_of_vr[vr] != 0) {
            d->values[vr] = get_f64(b + STATE_HEADER + 8 * (STATE_FIXED_F64 + i));
            i++;
        }
    }
    if (mf_n > 0) {
        d->motion_file = copy_bytes(&st->cb, mf, mf_n);
        if (d->motion_file == NULL) {
            rps3_msg(msg, msg_size, "%s: out of memory", F);
            return RPS3_ERROR;
        }
    }
    if (path != NULL) {
        char *p = copy_bytes(&st->cb, path, path_n), *t = copy_bytes(&st->cb, text, text_n);
        char why[RPS3_MSG_MAX];
        why[0] = '\0';
        if (p == NULL || t == NULL) {
            rps3_msg(why, sizeof why, "out of memory");
        } else {
            d->motion = rps3_motion_parse(&st->cb, p, t, why, sizeof why);
        }
        rps3_free(&st->cb, p);
        rps3_free(&st->cb, t);
        if (d->motion == NULL) {
            rps3_msg(msg, msg_size, "%s: the state's motion file: %s", F, why);
            return RPS3_ERROR;
        }
    }
    return RPS3_OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[],
                                   size_t size, fmi2FMUstate *FMUstate)
{
    rps3_instance *inst = enter(c, RPS3_CALL_DESERIALIZE_FMU_STATE);
    rps3_state *st, *old;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!array_ok(inst, serializedState, size, "fmi2DeSerializeFMUstate: serializedState")) {
        return fmi2Error;
    }
    st = state_new(&inst->cb);
    if (st == NULL) {
        return fail(inst, "fmi2DeSerializeFMUstate: out of memory");
    }
    if (state_read(inst, (const unsigned char *)serializedState, size, st, inst->msg,
                   sizeof inst->msg) != RPS3_OK) {
        state_free(st);
        return fail_with_msg(inst);
    }
    if (FMUstate == NULL) {
        state_free(st);
        return fail(inst, "fmi2DeSerializeFMUstate: FMUstate is NULL");
    }
    if (*FMUstate == NULL) {
        *FMUstate = (fmi2FMUstate)st;
        return fmi2OK;
    }
    /* An existing state is overwritten (its own allocator keeps its memory). */
    old = state_of(inst, *FMUstate, "fmi2DeSerializeFMUstate");
    if (old == NULL) {
        state_free(st);
        return fmi2Error;
    }
    if (state_take(old, &st->data, inst->msg, sizeof inst->msg) != RPS3_OK) {
        state_free(st);
        return fail_model(inst, "fmi2DeSerializeFMUstate");
    }
    old->kind = st->kind;
    old->interface = st->interface;
    old->mode = st->mode;
    old->n_values = st->n_values;
    memcpy(old->present, st->present, sizeof old->present);
    state_free(st);
    return fmi2OK;
}

/* ---- derivatives ------------------------------------------------------------------------------ */

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[])
{
    static const char *const F = "fmi2GetDirectionalDerivative";
    rps3_instance *inst = enter(c, RPS3_CALL_GET_DIRECTIONAL_DERIVATIVE);
    rps3_result r;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!array_ok(inst, vUnknown_ref, nUnknown, "fmi2GetDirectionalDerivative: vUnknown_ref") ||
        !array_ok(inst, vKnown_ref, nKnown, "fmi2GetDirectionalDerivative: vKnown_ref") ||
        !array_ok(inst, dvKnown, nKnown, "fmi2GetDirectionalDerivative: dvKnown") ||
        !array_ok(inst, dvUnknown, nUnknown, "fmi2GetDirectionalDerivative: dvUnknown")) {
        return fmi2Error;
    }
    r = rps3_directional_derivative(inst, vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown,
                                    dvUnknown, inst->msg, sizeof inst->msg);
    if (r == RPS3_ERROR) {
        return fail_model(inst, F);
    }
    if (calls_logged(inst)) {
        char a[TRACE_MAX], b[TRACE_MAX], s[TRACE_MAX], o[TRACE_MAX];
        trace(inst, "%s(vUnknown_ref = %s, vKnown_ref = %s, dvKnown = %s) -> %s", F,
              fmt_vrs(a, vUnknown_ref, nUnknown), fmt_vrs(b, vKnown_ref, nKnown),
              fmt_reals(s, dvKnown, nKnown), fmt_reals(o, dvUnknown, nUnknown));
    }
    return status_of(inst, r, F);
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                       size_t nvr, const fmi2Integer order[],
                                       const fmi2Real value[])
{
    rps3_instance *inst = enter(c, RPS3_CALL_SET_REAL_INPUT_DERIVATIVES);
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!array_ok(inst, vr, nvr, "fmi2SetRealInputDerivatives: vr") ||
        !array_ok(inst, order, nvr, "fmi2SetRealInputDerivatives: order") ||
        !array_ok(inst, value, nvr, "fmi2SetRealInputDerivatives: value")) {
        return fmi2Error;
    }
    if (calls_logged(inst)) {
        char a[TRACE_MAX], b[TRACE_MAX], v[TRACE_MAX];
        trace(inst, "fmi2SetRealInputDerivatives(vr = %s, order = %s, value = %s)",
              fmt_vrs(a, vr, nvr), fmt_ints(b, order, nvr), fmt_reals(v, value, nvr));
    }
    if (rps3_set_input_derivatives(inst, vr, nvr, order, value, inst->msg, sizeof inst->msg) !=
        RPS3_OK) {
        return fail_model(inst, "fmi2SetRealInputDerivatives");
    }
    return fmi2OK;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t nvr, const fmi2Integer order[], fmi2Real value[])
{
    rps3_instance *inst = enter(c, RPS3_CALL_GET_REAL_OUTPUT_DERIVATIVES);
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    if (inst == NULL) {
        return fmi2Error;
    }
    return fail(inst, "fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder = 0)");
}

/* ---- co-simulation ----------------------------------------------------------------------------- */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    rps3_instance *inst = enter(c, RPS3_CALL_DO_STEP);
    rps3_result r;
    fmi2Status status;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (calls_logged(inst)) {
        char t[RPS3_F64_BUF], h[RPS3_F64_BUF];
        trace(inst, "fmi2DoStep(currentCommunicationPoint = %s, communicationStepSize = %s)",
              fmt_real(t, currentCommunicationPoint), fmt_real(h, communicationStepSize));
    }
    r = rps3_do_step(inst, currentCommunicationPoint, communicationStepSize, inst->msg,
                     sizeof inst->msg);
    if (r == RPS3_ERROR) {
        return fail_model(inst, "fmi2DoStep");
    }
    status = status_of(inst, r, "fmi2DoStep");
    if (status == fmi2Discard) {
        /* FMI 2.0, 4.2.4: a discarded step leads to slaveStepFailed. */
        inst->mode = RPS3_MODE_STEP_FAILED;
    }
    return status;
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    rps3_instance *inst = enter(c, RPS3_CALL_CANCEL_STEP);
    if (inst == NULL) {
        return fmi2Error;
    }
    return fail(inst, "fmi2CancelStep: no asynchronous step to cancel");
}

static const char *status_kind_name(char *buf, size_t size, int kind)
{
    switch (kind) {
    case RPS3_FMI2_DO_STEP_STATUS: return "fmi2DoStepStatus";
    case RPS3_FMI2_PENDING_STATUS: return "fmi2PendingStatus";
    case RPS3_FMI2_LAST_SUCCESSFUL_TIME: return "fmi2LastSuccessfulTime";
    case RPS3_FMI2_TERMINATED: return "fmi2Terminated";
    default: rps3_msg(buf, size, "unknown status kind %d", kind); return buf;
    }
}

fmi2Status fmi2GetStatus(fmi2Component c, const int s, fmi2Status *value)
{
    rps3_instance *inst = enter(c, RPS3_CALL_GET_STATUS);
    char name[64];
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!out_ok(inst, value, "fmi2GetStatus: value")) {
        return fmi2Error;
    }
    if (s == RPS3_FMI2_DO_STEP_STATUS) {
        /* Steps are synchronous: the last one is complete; it was discarded in StepFailed and
         * succeeded otherwise (after an error the instance is in the Error state, where this
         * call is illegal). */
        *value = inst->mode == RPS3_MODE_STEP_FAILED ? fmi2Discard : fmi2OK;
        return fmi2OK;
    }
    return fail(inst,
                "fmi2GetStatus: %s is not available (no asynchronous steps; see the standard's "
                "table of status kinds)",
                status_kind_name(name, sizeof name, s));
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const int s, fmi2Real *value)
{
    rps3_instance *inst = enter(c, RPS3_CALL_GET_REAL_STATUS);
    char name[64];
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!out_ok(inst, value, "fmi2GetRealStatus: value")) {
        return fmi2Error;
    }
    if (s == RPS3_FMI2_LAST_SUCCESSFUL_TIME) {
        *value = inst->data.time;
        return fmi2OK;
    }
    return fail(inst, "fmi2GetRealStatus: %s has no Real value (only fmi2LastSuccessfulTime)",
                status_kind_name(name, sizeof name, s));
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const int s, fmi2Integer *value)
{
    rps3_instance *inst = enter(c, RPS3_CALL_GET_INTEGER_STATUS);
    char name[64];
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!out_ok(inst, value, "fmi2GetIntegerStatus: value")) {
        return fmi2Error;
    }
    return fail(inst, "fmi2GetIntegerStatus: %s has no Integer value (FMI 2.0 defines none)",
                status_kind_name(name, sizeof name, s));
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const int s, fmi2Boolean *value)
{
    rps3_instance *inst = enter(c, RPS3_CALL_GET_BOOLEAN_STATUS);
    char name[64];
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!out_ok(inst, value, "fmi2GetBooleanStatus: value")) {
        return fmi2Error;
    }
    if (s == RPS3_FMI2_TERMINATED) {
        /* After a discarded step (StepFailed) the slave cannot go on from its state with its
         * inputs: it asks the master to end the simulation at fmi2LastSuccessfulTime (a
         * master that saved an FMU state may still roll back with fmi2SetFMUstate). */
        *value = inst->mode == RPS3_MODE_STEP_FAILED ? fmi2True : fmi2False;
        return fmi2OK;
    }
    return fail(inst, "fmi2GetBooleanStatus: %s has no Boolean value (only fmi2Terminated)",
                status_kind_name(name, sizeof name, s));
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const int s, fmi2String *value)
{
    rps3_instance *inst = enter(c, RPS3_CALL_GET_STRING_STATUS);
    char name[64];
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!out_ok(inst, value, "fmi2GetStringStatus: value")) {
        return fmi2Error;
    }
    return fail(inst, "fmi2GetStringStatus: %s is not available (no asynchronous steps)",
                status_kind_name(name, sizeof name, s));
}

/* ---- Model Exchange (FMI 2.0, section 3): no event indicators, no time events, no discrete
 * states, so the event iteration is trivial ------------------------------------------------- */

fmi2Status fmi2EnterEventMode(fmi2Component c)
{
    rps3_instance *inst = enter(c, RPS3_CALL_ENTER_EVENT_MODE);
    if (inst == NULL) {
        return fmi2Error;
    }
    trace(inst, "fmi2EnterEventMode");
    inst->mode = RPS3_MODE_EVENT;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *eventInfo)
{
    rps3_instance *inst = enter(c, RPS3_CALL_NEW_DISCRETE_STATES);
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!out_ok(inst, eventInfo, "fmi2NewDiscreteStates: fmi2eventInfo")) {
        return fmi2Error;
    }
    eventInfo->newDiscreteStatesNeeded = fmi2False;
    eventInfo->terminateSimulation = fmi2False;
    eventInfo->nominalsOfContinuousStatesChanged = fmi2False;
    eventInfo->valuesOfContinuousStatesChanged = fmi2False;
    eventInfo->nextEventTimeDefined = fmi2False;
    eventInfo->nextEventTime = 0.0;
    trace(inst, "fmi2NewDiscreteStates -> no discrete states, no time event");
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c)
{
    rps3_instance *inst = enter(c, RPS3_CALL_ENTER_CONTINUOUS_TIME_MODE);
    if (inst == NULL) {
        return fmi2Error;
    }
    trace(inst, "fmi2EnterContinuousTimeMode");
    inst->mode = RPS3_MODE_CONTINUOUS_TIME;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c,
                                       fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode,
                                       fmi2Boolean *terminateSimulation)
{
    static const char *const F = "fmi2CompletedIntegratorStep";
    rps3_instance *inst = enter(c, RPS3_CALL_COMPLETED_INTEGRATOR_STEP);
    int terminate = 0;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!out_ok(inst, enterEventMode, "fmi2CompletedIntegratorStep: enterEventMode") ||
        !out_ok(inst, terminateSimulation, "fmi2CompletedIntegratorStep: terminateSimulation")) {
        return fmi2Error;
    }
    if (rps3_completed_integrator_step(inst, &terminate, inst->msg, sizeof inst->msg) !=
        RPS3_OK) {
        return fail_model(inst, F);
    }
    *enterEventMode = fmi2False;
    *terminateSimulation = terminate ? fmi2True : fmi2False;
    trace(inst, "%s -> enterEventMode = false, terminateSimulation = %s", F,
          terminate ? "true" : "false");
    if (terminate) {
        /* The accepted state is outside the workspace: the run ends here, with the reason. */
        prefix_msg(inst, F);
        log_as(inst, fmi2Warning, RPS3_LOG_WARNING, inst->msg);
        return fmi2Warning;
    }
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time)
{
    rps3_instance *inst = enter(c, RPS3_CALL_SET_TIME);
    if (inst == NULL) {
        return fmi2Error;
    }
    if (calls_logged(inst)) {
        char t[RPS3_F64_BUF];
        trace(inst, "fmi2SetTime(%s)", fmt_real(t, time));
    }
    if (rps3_set_time(inst, time, inst->msg, sizeof inst->msg) != RPS3_OK) {
        return fail_model(inst, "fmi2SetTime");
    }
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx)
{
    rps3_instance *inst = enter(c, RPS3_CALL_SET_CONTINUOUS_STATES);
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!array_ok(inst, x, nx, "fmi2SetContinuousStates: x")) {
        return fmi2Error;
    }
    if (calls_logged(inst)) {
        char a[TRACE_MAX];
        trace(inst, "fmi2SetContinuousStates(%s)", fmt_reals(a, x, nx));
    }
    if (rps3_set_states(inst, x, nx, inst->msg, sizeof inst->msg) != RPS3_OK) {
        return fail_model(inst, "fmi2SetContinuousStates");
    }
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx)
{
    rps3_instance *inst = enter(c, RPS3_CALL_GET_DERIVATIVES);
    rps3_result r;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!array_ok(inst, derivatives, nx, "fmi2GetDerivatives: derivatives")) {
        return fmi2Error;
    }
    r = rps3_get_derivatives(inst, derivatives, nx, inst->msg, sizeof inst->msg);
    if (r == RPS3_ERROR) {
        return fail_model(inst, "fmi2GetDerivatives");
    }
    if (calls_logged(inst)) {
        char a[TRACE_MAX];
        trace(inst, "fmi2GetDerivatives -> %s", fmt_reals(a, derivatives, nx));
    }
    return status_of(inst, r, "fmi2GetDerivatives");
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni)
{
    rps3_instance *inst = enter(c, RPS3_CALL_GET_EVENT_INDICATORS);
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!array_ok(inst, eventIndicators, ni, "fmi2GetEventIndicators: eventIndicators")) {
        return fmi2Error;
    }
    if (rps3_get_event_indicators(inst, ni, inst->msg, sizeof inst->msg) != RPS3_OK) {
        return fail_model(inst, "fmi2GetEventIndicators");
    }
    return fmi2OK;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx)
{
    rps3_instance *inst = enter(c, RPS3_CALL_GET_CONTINUOUS_STATES);
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!array_ok(inst, x, nx, "fmi2GetContinuousStates: x")) {
        return fmi2Error;
    }
    if (rps3_get_states(inst, x, nx, inst->msg, sizeof inst->msg) != RPS3_OK) {
        return fail_model(inst, "fmi2GetContinuousStates");
    }
    if (calls_logged(inst)) {
        char a[TRACE_MAX];
        trace(inst, "fmi2GetContinuousStates -> %s", fmt_reals(a, x, nx));
    }
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx)
{
    rps3_instance *inst = enter(c, RPS3_CALL_GET_NOMINALS_OF_CONTINUOUS_STATES);
    if (inst == NULL) {
        return fmi2Error;
    }
    if (!array_ok(inst, x_nominal, nx, "fmi2GetNominalsOfContinuousStates: x_nominal")) {
        return fmi2Error;
    }
    if (rps3_get_nominals(inst, x_nominal, nx, inst->msg, sizeof inst->msg) != RPS3_OK) {
        return fail_model(inst, "fmi2GetNominalsOfContinuousStates");
    }
    return fmi2OK;
}
