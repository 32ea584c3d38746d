/* One FMU instance over its Python slave: see slave.h. */
#include "slave.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define BRIDGE_FILE "uvwaves_bridge.txt"
#define MESSAGE 2048

static char *copy_text(const char *text)
{
    size_t n = strlen(text) + 1;
    char *copy = malloc(n);
    if (copy != NULL) memcpy(copy, text, n);
    return copy;
}

void slave_log(Slave *slave, int status, const char *format, ...)
{
    char text[MESSAGE], escaped[2 * MESSAGE];
    va_list arguments;
    va_start(arguments, format);
    vsnprintf(text, sizeof(text), format, arguments);
    va_end(arguments);
    size_t n = 0;
    for (const char *c = text; *c != '\0' && n + 2 < sizeof(escaped); ++c) {
        if (*c == '%') escaped[n++] = '%'; /* hosts use the message as a format */
        escaped[n++] = *c;
    }
    escaped[n] = '\0';
    if (slave->logger != NULL && (status != STATUS_OK || slave->logging_on)) {
        static const char *categories[] = {"logAll", "logStatusWarning", "logStatusDiscard",
                                           "logStatusError", "logStatusFatal"};
        slave->logger(slave, status, categories[status < 5 ? status : 4], escaped);
    }
}

int slave_allowed(Slave *slave, int allowed, const char *function)
{
    if (slave->state & allowed) return 1;
    char where[160];
    state_names(allowed, slave->fmi, where, sizeof(where));
    slave_log(slave, STATUS_ERROR,
              "uvwaves: %s is not allowed in state %s%s%s%s; it is "
              "allowed in: %s",
              function, state_name(slave->state, slave->fmi), slave->cause[0] != '\0' ? " (" : "",
              slave->cause, slave->cause[0] != '\0' ? ")" : "", where);
    return 0;
}

int slave_cannot_continue(const Slave *slave)
{
    return (slave->state & (STATE_STEP_FAILED | STATE_ERROR)) != 0;
}

static void enter_state(Slave *slave, int state, const char *cause)
{
    slave->state = state;
    snprintf(slave->cause, sizeof(slave->cause), "%s", cause != NULL ? cause : "");
}

/* Called by the bridge through ctypes (its messages are escaped already). */
static void log_from_python(void *instance, int status, const char *category, const char *message)
{
    Slave *slave = instance;
    if (slave->logger != NULL && (status != STATUS_OK || slave->logging_on))
        slave->logger(slave, status, category, message);
}

/* ``target.method(*arguments)`` (a new reference), or NULL with the error logged. */
static PyObject *vcall(Slave *slave, PyObject *target, const char *method, const char *format,
                       va_list arguments)
{
    PyObject *tuple = format != NULL ? python.VaBuildValue(format, arguments) : NULL;
    PyObject *function = python.GetAttrString(target, method);
    PyObject *result = NULL;
    if (function != NULL && (format == NULL || tuple != NULL))
        result = python.CallObject(function, tuple);
    if (function != NULL) python.DecRef(function);
    if (tuple != NULL) python.DecRef(tuple);
    if (result == NULL) {
        char text[MESSAGE];
        python_error_text(text, sizeof(text));
        slave_log(slave, STATUS_ERROR, "uvwaves: %s failed: %s", method, text);
    }
    return result;
}

static PyObject *call_on(Slave *slave, PyObject *target, const char *method, const char *format,
                         ...)
{
    va_list arguments;
    va_start(arguments, format);
    PyObject *result = vcall(slave, target, method, format, arguments);
    va_end(arguments);
    return result;
}

/* A bridge method's result (a new reference), or NULL with the error logged. */
static PyObject *call_object(Slave *slave, const char *method, const char *format, ...)
{
    va_list arguments;
    va_start(arguments, format);
    PyObject *result = vcall(slave, slave->python, method, format, arguments);
    va_end(arguments);
    return result;
}

/* A bridge method that returns a status. */
static int call_status(Slave *slave, const char *method, const char *format, ...)
{
    va_list arguments;
    va_start(arguments, format);
    PyObject *result = vcall(slave, slave->python, method, format, arguments);
    va_end(arguments);
    if (result == NULL) return STATUS_ERROR;
    long status = python.LongAsLong(result);
    python.DecRef(result);
    if (status < 0 || status > STATUS_FATAL) {
        python.ErrClear();
        return STATUS_ERROR;
    }
    return (int)status;
}

/* A copy of a bytes attribute of the bridge object; *size gets its length. */
static char *bytes_attribute(Slave *slave, const char *name, size_t *size)
{
    PyObject *value = python.GetAttrString(slave->python, name);
    if (value == NULL) return NULL;
    char *data = python.BytesAsString(value);
    Py_ssize_t n = data != NULL ? python.BytesSize(value) : -1;
    char *copy = NULL;
    if (n >= 0 && (copy = malloc((size_t)n + 1)) != NULL) {
        memcpy(copy, data, (size_t)n);
        copy[n] = '\0';
        *size = (size_t)n;
    }
    python.DecRef(value);
    return copy;
}

/* An int attribute of the bridge object, or -1. */
static long int_attribute(Slave *slave, const char *name)
{
    PyObject *value = python.GetAttrString(slave->python, name);
    if (value == NULL) return -1;
    long result = python.LongAsLong(value);
    python.DecRef(value);
    if (python.ErrOccurred() != NULL) {
        python.ErrClear();
        return -1;
    }
    return result;
}

/* Copy the bridge's bytes attribute ``name`` into ``target`` when it has
 * exactly ``size`` bytes; 0 when it does (an empty or other one: -1). Called
 * with the GIL after anything that may rebuild what it describes
 * (initialization, FMU state, reset). */
static int read_packed(Slave *slave, const char *name, void *target, size_t size)
{
    size_t length = 0;
    char *data = bytes_attribute(slave, name, &length);
    int found = data != NULL && length == size;
    if (found) memcpy(target, data, size);
    if (python.ErrOccurred() != NULL) python.ErrClear();
    free(data);
    return found ? 0 : -1;
}

/* The bridge's fast_outputs (uvwaves.kernel.abi's LawDescriptor, see FastLaw.native), or none. */
static void read_fast_outputs(Slave *slave)
{
    if (read_packed(slave, "fast_outputs", &slave->fast, sizeof(slave->fast)) != 0)
        memset(&slave->fast, 0, sizeof(slave->fast));
}

/* The bridge's fast_step (uvwaves.kernel.abi's StepDescriptor, see native_step), or none. */
static void read_fast_step(Slave *slave)
{
    if (read_packed(slave, "fast_step", &slave->fast_step, sizeof(slave->fast_step)) != 0)
        memset(&slave->fast_step, 0, sizeof(slave->fast_step));
}

/* A step by the compiled function alone; STATUS_OK, or -1 when Python must
 * take it (a refusal, whose message the Python step writes). The same
 * arithmetic as the plant's advance(). */
static int fast_step(Slave *slave, double time, double step)
{
    StepDescriptor *fast = &slave->fast_step;
    if (!(step > 0.0) || !isfinite(step)) return -1;
    double clock = *fast->clock;
    double start = fabs(time - clock) <= 1e-9 * fmax(1.0, fabs(time)) ? clock : time;
    double parts = ceil(step / fast->max_step - 1e-9);
    if (!(parts <= fast->max_substeps)) return -1;
    int64_t substeps = parts < 1.0 ? 1 : (int64_t)parts;
    double end = start + step;
    int64_t outcome = fast->function(start, end, step / (double)substeps, substeps, fast->state,
                                     slave->reals, slave->n, fast->references, fast->scratch,
                                     fast->model, fast->waves, fast->n_waves, fast->coefficients,
                                     fast->flow, fast->phases, fast->next_phases, fast->work);
    if (outcome != 0) return -1;
    *fast->clock = end;
    return STATUS_OK;
}

static int read_layout(Slave *slave)
{
    size_t n_types = 0, n_causalities = 0, n_names = 0;
    slave->types = bytes_attribute(slave, "types", &n_types);
    slave->causalities = bytes_attribute(slave, "causalities", &n_causalities);
    slave->name_buffer = bytes_attribute(slave, "names", &n_names);
    long feedthrough = int_attribute(slave, "feedthrough");
    long stateless = int_attribute(slave, "stateless");
    if (slave->types == NULL || slave->causalities == NULL || slave->name_buffer == NULL ||
        feedthrough < 0 || stateless < 0 || n_types != n_causalities)
        return -1;
    slave->feedthrough = (int)feedthrough;
    slave->stateless = (int)stateless;
    slave->n = (int)n_types;
    slave->names = calloc((size_t)slave->n + 1, sizeof(char *));
    slave->reals = calloc((size_t)slave->n + 1, sizeof(double));
    slave->integers = calloc((size_t)slave->n + 1, sizeof(int32_t));
    if (slave->names == NULL || slave->reals == NULL || slave->integers == NULL) return -1;
    char *name = slave->name_buffer; /* names separated by NUL bytes */
    for (int i = 0; i < slave->n; ++i) {
        slave->names[i] = name;
        name += strlen(name) + (name < slave->name_buffer + n_names ? 1 : 0);
    }
    return 0;
}

static void release(Slave *slave)
{
    free(slave->reals);
    free(slave->integers);
    free(slave->types);
    free(slave->causalities);
    free(slave->names);
    free(slave->name_buffer);
    free(slave->name);
    free(slave->resources);
    free(slave);
}

static PyObject *import_bridge(Slave *slave)
{
    char path[4096], module[512] = "";
    snprintf(path, sizeof(path), "%s/%s", slave->resources, BRIDGE_FILE);
    FILE *stream = fopen(path, "r");
    if (stream == NULL || fgets(module, sizeof(module), stream) == NULL) {
        if (stream != NULL) fclose(stream);
        slave_log(slave, STATUS_ERROR, "uvwaves: the FMU has no readable %s in '%s'; rebuild it",
                  BRIDGE_FILE, slave->resources);
        return NULL;
    }
    fclose(stream);
    module[strcspn(module, "\r\n")] = '\0';
    /* The FMU's modules carry a build tag in their names, so putting its
       resources on sys.path (once) cannot shadow the host's modules. */
    PyObject *sys_path = python.SysGetObject("path");
    PyObject *entry = python.UnicodeFromString(slave->resources);
    if (sys_path != NULL && entry != NULL && python.SequenceContains(sys_path, entry) == 0)
        python.ListInsert(sys_path, 0, entry);
    if (entry != NULL) python.DecRef(entry);
    PyObject *bridge = python.ImportModule(module);
    if (bridge == NULL) {
        char text[MESSAGE];
        python_error_text(text, sizeof(text));
        slave_log(slave, STATUS_ERROR,
                  "uvwaves: cannot import the FMU's Python code (%s); the "
                  "interpreter needs numpy: install it there or set UVWAVES_PYTHON to a Python 3 "
                  "interpreter that has it",
                  text);
    }
    return bridge;
}

Slave *slave_new(int fmi, const char *name, const char *resources, const char *token, int visible,
                 int logging_on, SlaveLogger logger, void *host)
{
    Slave *slave = calloc(1, sizeof(Slave));
    if (slave == NULL) return NULL;
    slave->fmi = fmi;
    slave->name = copy_text(name != NULL ? name : "");
    slave->resources = copy_text(resources);
    slave->logger = logger;
    slave->host = host;
    slave->logging_on = logging_on;
    enter_state(slave, STATE_INSTANTIATED, NULL);
    char error[MESSAGE];
    if (slave->name == NULL || slave->resources == NULL) {
        release(slave);
        return NULL;
    }
    int started = python_start(resources, error, sizeof(error));
    if (started < 0) {
        slave_log(slave, STATUS_ERROR, "uvwaves: cannot start Python: %s", error);
        release(slave);
        return NULL;
    }
    if (started > 0) slave_log(slave, STATUS_WARNING, "uvwaves: Python: %s", error);
    PyGILState_STATE gil = python.GILStateEnsure();
    PyObject *bridge = import_bridge(slave);
    if (bridge != NULL) {
        slave->python = call_on(slave, bridge, "instantiate", "(sssiKK)", resources, slave->name,
                                token != NULL ? token : "", visible,
                                (unsigned long long)(uintptr_t)log_from_python,
                                (unsigned long long)(uintptr_t)slave);
        python.DecRef(bridge);
    }
    int ok = slave->python != NULL && read_layout(slave) == 0 &&
             call_status(slave, "bind", "(KK)", (unsigned long long)(uintptr_t)slave->reals,
                         (unsigned long long)(uintptr_t)slave->integers) <= STATUS_WARNING;
    if (!ok && slave->python != NULL) {
        if (python.ErrOccurred() != NULL) python.ErrClear();
        slave_log(slave, STATUS_ERROR, "uvwaves: the FMU's Python slave could not be set up");
        python.DecRef(slave->python);
    }
    python.GILStateRelease(gil);
    if (!ok) {
        release(slave);
        return NULL;
    }
    slave->dirty = 1;
    return slave;
}

void slave_free(Slave *slave)
{
    if (slave == NULL) return;
    PyGILState_STATE gil = python.GILStateEnsure();
    PyObject *result = call_object(slave, "free", NULL);
    if (result != NULL) python.DecRef(result);
    python.DecRef(slave->python);
    python.GILStateRelease(gil);
    release(slave);
}

#define WITH_GIL(expression)                                                                       \
    do {                                                                                           \
        PyGILState_STATE gil_ = python.GILStateEnsure();                                           \
        status = (expression);                                                                     \
        python.GILStateRelease(gil_);                                                              \
    } while (0)

static double read_time(Slave *slave)
{
    PyObject *value = python.GetAttrString(slave->python, "time");
    double time = value != NULL ? python.FloatAsDouble(value) : NAN;
    if (value != NULL) python.DecRef(value);
    if (python.ErrOccurred() != NULL) python.ErrClear();
    return time;
}

int slave_setup_experiment(Slave *slave, double start, int stop_defined, double stop)
{
    int status;
    WITH_GIL(call_status(slave, "setup_experiment", "(did)", start, stop_defined, stop));
    slave->time = start;
    return status;
}

int slave_enter_initialization(Slave *slave)
{
    int status;
    WITH_GIL(call_status(slave, "enter_initialization", NULL));
    enter_state(slave, STATE_INITIALIZATION, NULL);
    slave->dirty = 1;
    return status;
}

int slave_exit_initialization(Slave *slave)
{
    int status;
    PyGILState_STATE gil = python.GILStateEnsure();
    status = call_status(slave, "exit_initialization", NULL);
    read_fast_outputs(slave);
    read_fast_step(slave);
    if (status >= STATUS_ERROR) {
        size_t size = 0;
        char *failure = bytes_attribute(slave, "failure", &size); /* the Python slave's reason */
        if (python.ErrOccurred() != NULL) python.ErrClear();
        enter_state(
            slave, STATE_ERROR,
            failure != NULL && size > 0
                ? failure
                : "its initialization failed: see the Error message of exitInitializationMode");
        free(failure);
    } else {
        enter_state(slave, STATE_STEP_COMPLETE, NULL);
    }
    python.GILStateRelease(gil);
    slave->dirty = 0;
    return status;
}

/* ``value`` as Python's repr() writes a float (the shortest text that reads back). */
static void format_float(char *text, size_t size, double value)
{
    if (isnan(value)) {
        snprintf(text, size, "nan");
        return;
    }
    if (isinf(value)) {
        snprintf(text, size, value > 0 ? "inf" : "-inf");
        return;
    }
    for (int precision = 1; precision <= 17; ++precision) {
        snprintf(text, size, "%.*g", precision, value);
        if (strtod(text, NULL) == value) break;
    }
    if (strpbrk(text, ".e") == NULL && strlen(text) + 2 < size) strcat(text, ".0");
}

/* The step of a slave whose step only checks its inputs (a controller law). */
static int stateless_step(Slave *slave, double time, double step)
{
    char when[32], value[32];
    format_float(when, sizeof(when), time);
    for (int vr = 0; vr < slave->n; ++vr) {
        if (slave->causalities[vr] == 'i' && slave->types[vr] == 'R' &&
            !isfinite(slave->reals[vr])) {
            format_float(value, sizeof(value), slave->reals[vr]);
            slave_log(slave, STATUS_DISCARD,
                      "doStep at t = %s s refused: input '%s' = %s is "
                      "not finite",
                      when, slave->names[vr], value);
            enter_state(slave, STATE_STEP_FAILED, "a step was refused: its input was not finite");
            return STATUS_DISCARD;
        }
    }
    if (!(step > 0.0) || !isfinite(step)) {
        format_float(value, sizeof(value), step);
        slave_log(slave, STATUS_DISCARD, "doStep at t = %s s refused: step size %s must be > 0",
                  when, value);
        return STATUS_DISCARD;
    }
    slave->time = time + step;
    return STATUS_OK;
}

int slave_do_step(Slave *slave, double time, double step)
{
    int status;
    if (slave->stateless) return stateless_step(slave, time, step);
    if (slave->fast_step.function != NULL && fast_step(slave, time, step) == STATUS_OK) {
        slave->time = time + step;
        return STATUS_OK;
    }
    PyGILState_STATE gil = python.GILStateEnsure();
    status = call_status(slave, "do_step", "(dd)", time, step);
    if (status == STATUS_DISCARD && int_attribute(slave, "terminated") == 1)
        enter_state(slave, STATE_STEP_FAILED,
                    "a step was refused and the instance cannot go "
                    "on: see that step's Discard message");
    else if (status >= STATUS_ERROR)
        enter_state(slave, STATE_ERROR, "a step failed: see its Error message");
    python.GILStateRelease(gil);
    if (status <= STATUS_WARNING) slave->time = time + step;
    return status;
}

int slave_terminate(Slave *slave)
{
    int status;
    WITH_GIL(call_status(slave, "terminate", NULL));
    enter_state(slave, STATE_TERMINATED, NULL);
    return status;
}

int slave_reset(Slave *slave)
{
    int status;
    WITH_GIL(call_status(slave, "reset", NULL));
    memset(&slave->fast, 0, sizeof(slave->fast));
    memset(&slave->fast_step, 0, sizeof(slave->fast_step));
    if (status >= STATUS_ERROR)
        enter_state(slave, STATE_ERROR, "a reset failed: see its Error message");
    else
        enter_state(slave, STATE_INSTANTIATED, NULL);
    slave->dirty = 1;
    slave->time = 0.0;
    return status;
}

static const char *kind_name(char kind)
{
    return kind == 'R' ? "Real (Float64)" : kind == 'I' ? "Integer (Int32)" : "?";
}

/* STATUS_OK when every reference names a variable of that kind. */
static int check_references(Slave *slave, char kind, const unsigned int *references, size_t n,
                            const void *values, const char *action)
{
    if (n > 0 && (references == NULL || values == NULL)) {
        slave_log(slave, STATUS_ERROR, "uvwaves: %s: %zu values asked for with a NULL %s", action,
                  n, references == NULL ? "array of value references" : "value array");
        return STATUS_ERROR;
    }
    for (size_t i = 0; i < n; ++i) {
        unsigned int vr = references[i];
        char type = vr < (unsigned int)slave->n ? slave->types[vr] : '\0';
        if (type == kind || (kind == 'R' && type == 'T')) continue;
        if (type == '\0')
            slave_log(slave, STATUS_ERROR,
                      "uvwaves: %s: value reference %u is not a variable of "
                      "this FMU (it has %d)",
                      action, vr, slave->n);
        else
            slave_log(slave, STATUS_ERROR,
                      "uvwaves: %s: variable '%s' (value reference %u) is "
                      "not a %s variable",
                      action, slave->names[vr], vr, kind_name(kind));
        return STATUS_ERROR;
    }
    return STATUS_OK;
}

int slave_get(Slave *slave, char kind, const unsigned int *references, size_t n, void *values)
{
    int status = check_references(slave, kind, references, n, values, "get");
    if (status != STATUS_OK) return status;
    int refresh = slave->dirty && (slave->state == STATE_INITIALIZATION ||
                                   (slave->state == STATE_STEP_COMPLETE && slave->feedthrough));
    for (size_t i = 0; refresh && i < n; ++i) {
        if (slave->causalities[references[i]] == 'o') {
            LawDescriptor *fast = &slave->fast;
            if (slave->state == STATE_STEP_COMPLETE && fast->function != NULL) {
                /* a compiled law: no Python, no GIL (non-finite inputs leave
                   the last outputs, as the Python path does) */
                fast->function(fast->law, fast->gains, fast->n_gains, slave->reals, slave->n,
                               fast->references, fast->n_inputs);
            } else {
                WITH_GIL(call_status(slave, "refresh_outputs", NULL));
                if (status > STATUS_WARNING) return status;
            }
            slave->dirty = 0;
            break;
        }
    }
    for (size_t i = 0; i < n; ++i) {
        unsigned int vr = references[i];
        if (kind == 'R')
            ((double *)values)[i] = slave->types[vr] == 'T' ? slave->time : slave->reals[vr];
        else
            ((int32_t *)values)[i] = slave->integers[vr];
    }
    return STATUS_OK;
}

int slave_set(Slave *slave, char kind, const unsigned int *references, size_t n, const void *values)
{
    int status = check_references(slave, kind, references, n, values, "set");
    if (status != STATUS_OK) return status;
    for (size_t i = 0; i < n; ++i) {
        unsigned int vr = references[i];
        char causality = slave->causalities[vr];
        if (causality == 'o' || causality == 'x') {
            slave_log(slave, STATUS_ERROR, "uvwaves: set: variable '%s' is %s and cannot be set",
                      slave->names[vr], causality == 'o' ? "an output" : "the independent time");
            return STATUS_ERROR;
        }
        if (causality == 'p' && slave->state != STATE_INSTANTIATED &&
            slave->state != STATE_INITIALIZATION) {
            slave_log(slave, STATUS_ERROR,
                      "uvwaves: set: parameter '%s' is fixed after "
                      "initialization (reset the FMU to change it)",
                      slave->names[vr]);
            return STATUS_ERROR;
        }
    }
    for (size_t i = 0; i < n; ++i) {
        if (kind == 'R')
            slave->reals[references[i]] = ((const double *)values)[i];
        else
            slave->integers[references[i]] = ((const int32_t *)values)[i];
    }
    if (n > 0) slave->dirty = 1;
    return STATUS_OK;
}

/* STATUS_OK when ``pointer`` is not NULL; else an Error naming ``what``. */
static int require(Slave *slave, const void *pointer, const char *what)
{
    if (pointer != NULL) return STATUS_OK;
    slave_log(slave, STATUS_ERROR, "uvwaves: %s is NULL", what);
    return STATUS_ERROR;
}

int slave_get_state(Slave *slave, void **state)
{
    if (require(slave, state, "getFMUState: the pointer to the state") != STATUS_OK)
        return STATUS_ERROR;
    PyGILState_STATE gil = python.GILStateEnsure();
    PyObject *result = call_object(slave, "get_state", "(d)", slave->time);
    python.GILStateRelease(gil);
    if (result == NULL) return STATUS_ERROR;
    if (*state != NULL) slave_free_state(slave, state);
    *state = result;
    return STATUS_OK;
}

int slave_set_state(Slave *slave, void *state)
{
    int status;
    if (state == NULL) {
        slave_log(slave, STATUS_ERROR, "uvwaves: setFMUState: the state is NULL");
        return STATUS_ERROR;
    }
    PyGILState_STATE gil = python.GILStateEnsure();
    status = call_status(slave, "set_state", "(O)", (PyObject *)state);
    if (status <= STATUS_WARNING) {
        slave->time = read_time(slave);
        read_fast_outputs(slave);
        read_fast_step(slave);
        /* a state of an initialized instance takes it back to stepping */
        if (int_attribute(slave, "failed") == 1)
            enter_state(slave, STATE_ERROR, "the FMU state set is that of a failed instance");
        else if (int_attribute(slave, "initialized") == 1)
            enter_state(slave, STATE_STEP_COMPLETE, NULL);
    } else {
        enter_state(slave, STATE_ERROR, "setting an FMU state failed: see its Error message");
    }
    python.GILStateRelease(gil);
    if (slave->state == STATE_INITIALIZATION || slave->state == STATE_INSTANTIATED)
        slave->dirty = 1;
    return status;
}

int slave_free_state(Slave *slave, void **state)
{
    (void)slave;
    if (state != NULL && *state != NULL) {
        PyGILState_STATE gil = python.GILStateEnsure();
        python.DecRef((PyObject *)*state);
        python.GILStateRelease(gil);
        *state = NULL;
    }
    return STATUS_OK;
}

/* The serialized state (a new bytes object), or NULL. */
static PyObject *serialized(Slave *slave, void *state)
{
    if (state == NULL) {
        slave_log(slave, STATUS_ERROR, "uvwaves: serialize: the state is NULL");
        return NULL;
    }
    return call_object(slave, "serialize", "(O)", (PyObject *)state);
}

int slave_serialized_size(Slave *slave, void *state, size_t *size)
{
    if (require(slave, size, "serializedFMUStateSize: the pointer to the size") != STATUS_OK)
        return STATUS_ERROR;
    PyGILState_STATE gil = python.GILStateEnsure();
    PyObject *bytes = serialized(slave, state);
    if (bytes != NULL) {
        *size = (size_t)python.BytesSize(bytes);
        python.DecRef(bytes);
    }
    python.GILStateRelease(gil);
    return bytes != NULL ? STATUS_OK : STATUS_ERROR;
}

int slave_serialize(Slave *slave, void *state, char *buffer, size_t size)
{
    int status = STATUS_ERROR;
    if (require(slave, buffer, "serializeFMUState: the buffer") != STATUS_OK) return status;
    PyGILState_STATE gil = python.GILStateEnsure();
    PyObject *bytes = serialized(slave, state);
    if (bytes != NULL) {
        size_t n = (size_t)python.BytesSize(bytes);
        if (n <= size) {
            memcpy(buffer, python.BytesAsString(bytes), n);
            status = STATUS_OK;
        } else {
            slave_log(slave, STATUS_ERROR,
                      "uvwaves: serialize: buffer of %zu bytes for a state "
                      "of %zu bytes",
                      size, n);
        }
        python.DecRef(bytes);
    }
    python.GILStateRelease(gil);
    return status;
}

int slave_deserialize(Slave *slave, const char *buffer, size_t size, void **state)
{
    if (require(slave, buffer, "deserializeFMUState: the buffer") != STATUS_OK ||
        require(slave, state, "deserializeFMUState: the pointer to the state") != STATUS_OK)
        return STATUS_ERROR;
    PyGILState_STATE gil = python.GILStateEnsure();
    PyObject *bytes = python.BytesFromStringAndSize(buffer, (Py_ssize_t)size);
    PyObject *result = bytes != NULL ? call_object(slave, "deserialize", "(O)", bytes) : NULL;
    if (bytes != NULL) python.DecRef(bytes);
    python.GILStateRelease(gil);
    if (result == NULL) return STATUS_ERROR;
    *state = result;
    return STATUS_OK;
}
