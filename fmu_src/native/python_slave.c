/* The Python backend: the FMU's Python slave (its bridge, uvwaves_fmi.bridge)
 * in the host's interpreter or one this library starts; see slave.h.
 *
 * The slave reads its inputs and parameters from the layer's buffers and
 * publishes its outputs into them; the compiled step and law it hands over
 * (descriptors) run without entering Python.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "backends.h"
#include "fast_path.h"
#include "python_api.h"
#include "slave_shared.h"

#define BRIDGE_FILE "uvwaves_bridge.txt"

/* The backend's data: the bridge object, and the compiled step or law it
 * handed over. */
typedef struct {
    PyObject *object;
    FastPath fast;
} Bridge;

static PyObject *bridge_of(Slave *slave)
{
    return ((Bridge *)slave->model)->object;
}

static FastPath *fast_of(Slave *slave)
{
    return &((Bridge *)slave->model)->fast;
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
        char text[SLAVE_MESSAGE];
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
    PyObject *result = vcall(slave, bridge_of(slave), method, format, arguments);
    va_end(arguments);
    return result;
}

/* A bridge method that returns a status. */
static int call_status(Slave *slave, const char *method, const char *format, ...)
{
    va_list arguments;
    va_start(arguments, format);
    PyObject *result = vcall(slave, bridge_of(slave), method, format, arguments);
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
    PyObject *value = python.GetAttrString(bridge_of(slave), name);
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
    PyObject *value = python.GetAttrString(bridge_of(slave), name);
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
 * exactly ``size`` bytes; else zero ``target`` (an empty or other one: no
 * descriptor). Called with the GIL after anything that may rebuild what it
 * describes (initialization, FMU state, reset). */
static void read_packed(Slave *slave, const char *name, void *target, size_t size)
{
    size_t length = 0;
    char *data = bytes_attribute(slave, name, &length);
    if (data != NULL && length == size)
        memcpy(target, data, size);
    else
        memset(target, 0, size);
    if (python.ErrOccurred() != NULL) python.ErrClear();
    free(data);
}

/* The bridge's fast_outputs and fast_step (uvwaves.kernel.abi's descriptors), or none. */
static void read_descriptors(Slave *slave)
{
    FastPath *fast = fast_of(slave);
    read_packed(slave, "fast_outputs", &fast->law, sizeof(fast->law));
    read_packed(slave, "fast_step", &fast->step, sizeof(fast->step));
}

static int read_layout(Slave *slave)
{
    size_t n_types = 0, n_causalities = 0, n_names = 0;
    char *types = bytes_attribute(slave, "types", &n_types);
    char *causalities = bytes_attribute(slave, "causalities", &n_causalities);
    slave->name_buffer = bytes_attribute(slave, "names", &n_names);
    long feedthrough = int_attribute(slave, "feedthrough");
    long stateless = int_attribute(slave, "stateless");
    int ok = types != NULL && causalities != NULL && slave->name_buffer != NULL &&
             feedthrough >= 0 && stateless >= 0 && n_types == n_causalities &&
             slave_allocate(slave, (int)n_types) == STATUS_OK;
    if (ok) {
        slave->feedthrough = (int)feedthrough;
        slave->stateless = (int)stateless;
        memcpy(slave->types, types, n_types);
        memcpy(slave->causalities, causalities, n_types);
        char *name = slave->name_buffer; /* names separated by NUL bytes */
        for (int i = 0; i < slave->n; ++i) {
            slave->names[i] = name;
            name += strlen(name) + (name < slave->name_buffer + n_names ? 1 : 0);
        }
    }
    free(types);
    free(causalities);
    if (!ok) {
        if (python.ErrOccurred() != NULL) python.ErrClear();
        slave_log(slave, STATUS_ERROR, "uvwaves: the FMU's Python slave gave no variable layout");
    }
    return ok ? STATUS_OK : STATUS_ERROR;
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
        char text[SLAVE_MESSAGE];
        python_error_text(text, sizeof(text));
        slave_log(slave, STATUS_ERROR,
                  "uvwaves: cannot import the FMU's Python code (%s); the "
                  "interpreter needs numpy: install it there or set UVWAVES_PYTHON to a Python 3 "
                  "interpreter that has it",
                  text);
    }
    return bridge;
}

#define WITH_GIL(expression)                                                                       \
    do {                                                                                           \
        PyGILState_STATE gil_ = python.GILStateEnsure();                                           \
        status = (expression);                                                                     \
        python.GILStateRelease(gil_);                                                              \
    } while (0)

static int setup_experiment(Slave *slave, double start, int stop_defined, double stop)
{
    int status;
    WITH_GIL(call_status(slave, "setup_experiment", "(did)", start, stop_defined, stop));
    return status;
}

static int enter_initialization(Slave *slave)
{
    int status;
    WITH_GIL(call_status(slave, "enter_initialization", NULL));
    return status;
}

static int exit_initialization(Slave *slave)
{
    PyGILState_STATE gil = python.GILStateEnsure();
    int status = call_status(slave, "exit_initialization", NULL);
    read_descriptors(slave);
    if (status >= STATUS_ERROR) {
        size_t size = 0;
        char *failure = bytes_attribute(slave, "failure", &size); /* the Python slave's reason */
        if (python.ErrOccurred() != NULL) python.ErrClear();
        slave_enter_state(
            slave, STATE_ERROR,
            failure != NULL && size > 0
                ? failure
                : "its initialization failed: see the Error message of exitInitializationMode");
        free(failure);
    }
    python.GILStateRelease(gil);
    return status;
}

/* A compiled law refreshes its outputs itself once stepping. */
static int refresh_outputs(Slave *slave)
{
    if (slave->state == STATE_STEP_COMPLETE &&
        fast_path_outputs(fast_of(slave), slave) == STATUS_OK)
        return STATUS_OK;
    int status;
    WITH_GIL(call_status(slave, "refresh_outputs", NULL));
    return status;
}

/* Tunable parameters set while stepping: the Python slave checks them and
 * makes its law anew, whose compiled outputs the library then reads. */
static int retune(Slave *slave)
{
    PyGILState_STATE gil = python.GILStateEnsure();
    int status = call_status(slave, "retune", NULL);
    read_descriptors(slave);
    python.GILStateRelease(gil);
    return status;
}

/* The compiled step where there is one; a step it refused is taken again by
 * the Python slave, which words the refusal. */
static int do_step(Slave *slave, double time, double step)
{
    if (fast_path_step(fast_of(slave), slave, time, step) == STATUS_OK) return STATUS_OK;
    PyGILState_STATE gil = python.GILStateEnsure();
    int status = call_status(slave, "do_step", "(dd)", time, step);
    if (status == STATUS_DISCARD && int_attribute(slave, "terminated") == 1)
        slave_enter_state(slave, STATE_STEP_FAILED,
                          "a step was refused and the instance cannot go "
                          "on: see that step's Discard message");
    else if (status >= STATUS_ERROR)
        slave_enter_state(slave, STATE_ERROR, "a step failed: see its Error message");
    python.GILStateRelease(gil);
    return status;
}

static int terminate(Slave *slave)
{
    int status;
    WITH_GIL(call_status(slave, "terminate", NULL));
    return status;
}

static int reset(Slave *slave)
{
    fast_path_clear(fast_of(slave));
    int status;
    WITH_GIL(call_status(slave, "reset", NULL));
    return status;
}

static void release(Slave *slave)
{
    PyGILState_STATE gil = python.GILStateEnsure();
    PyObject *result = call_object(slave, "free", NULL);
    if (result != NULL) python.DecRef(result);
    python.DecRef(bridge_of(slave));
    python.GILStateRelease(gil);
    free(slave->model);
    slave->model = NULL;
}

static double read_time(Slave *slave)
{
    PyObject *value = python.GetAttrString(bridge_of(slave), "time");
    double time = value != NULL ? python.FloatAsDouble(value) : 0.0;
    if (value != NULL) python.DecRef(value);
    if (python.ErrOccurred() != NULL) python.ErrClear();
    return time;
}

static int get_state(Slave *slave, void **state)
{
    PyGILState_STATE gil = python.GILStateEnsure();
    PyObject *result = call_object(slave, "get_state", "(d)", slave->time);
    python.GILStateRelease(gil);
    *state = result;
    return result != NULL ? STATUS_OK : STATUS_ERROR;
}

static int set_state(Slave *slave, void *state)
{
    PyGILState_STATE gil = python.GILStateEnsure();
    int status = call_status(slave, "set_state", "(O)", (PyObject *)state);
    if (status <= STATUS_WARNING) {
        slave->time = read_time(slave);
        read_descriptors(slave);
        /* a state of an initialized instance takes it back to stepping */
        if (int_attribute(slave, "failed") == 1)
            slave_enter_state(slave, STATE_ERROR, "the FMU state set is that of a failed instance");
        else if (int_attribute(slave, "initialized") == 1)
            slave_enter_state(slave, STATE_STEP_COMPLETE, NULL);
    }
    python.GILStateRelease(gil);
    return status;
}

static void free_state(Slave *slave, void *state)
{
    (void)slave;
    PyGILState_STATE gil = python.GILStateEnsure();
    python.DecRef((PyObject *)state);
    python.GILStateRelease(gil);
}

static int serialized_size(Slave *slave, void *state, size_t *size)
{
    PyGILState_STATE gil = python.GILStateEnsure();
    PyObject *bytes = call_object(slave, "serialize", "(O)", (PyObject *)state);
    if (bytes != NULL) {
        *size = (size_t)python.BytesSize(bytes);
        python.DecRef(bytes);
    }
    python.GILStateRelease(gil);
    return bytes != NULL ? STATUS_OK : STATUS_ERROR;
}

static int serialize(Slave *slave, void *state, char *buffer, size_t size)
{
    int status = STATUS_ERROR;
    PyGILState_STATE gil = python.GILStateEnsure();
    PyObject *bytes = call_object(slave, "serialize", "(O)", (PyObject *)state);
    if (bytes != NULL) {
        size_t n = (size_t)python.BytesSize(bytes);
        if (n <= size) {
            memcpy(buffer, python.BytesAsString(bytes), n);
            status = STATUS_OK;
        } else {
            slave_log(slave, STATUS_ERROR,
                      "uvwaves: serialize: buffer of %zu bytes for a state of %zu bytes", size, n);
        }
        python.DecRef(bytes);
    }
    python.GILStateRelease(gil);
    return status;
}

static int deserialize(Slave *slave, const char *buffer, size_t size, void **state)
{
    PyGILState_STATE gil = python.GILStateEnsure();
    PyObject *bytes = python.BytesFromStringAndSize(buffer, (Py_ssize_t)size);
    PyObject *result = bytes != NULL ? call_object(slave, "deserialize", "(O)", bytes) : NULL;
    if (bytes != NULL) python.DecRef(bytes);
    python.GILStateRelease(gil);
    *state = result;
    return result != NULL ? STATUS_OK : STATUS_ERROR;
}

/* The Python slave fills its locals (the plant's quaternion and derivatives). */
static int refresh_locals(Slave *slave)
{
    int status;
    WITH_GIL(call_status(slave, "refresh_locals", NULL));
    return status;
}

/* Model Exchange runs on the compiled backend alone: an instance asking for
 * it is refused at instantiation (slave_new), so these are never reached. */
static int has_model_exchange(Slave *slave)
{
    (void)slave;
    return 0;
}

static int continuous_states(Slave *slave, double *states, int set)
{
    (void)states, (void)set;
    slave_log(slave, STATUS_ERROR, "uvwaves: no Model Exchange through Python");
    return STATUS_ERROR;
}

static int derivatives(Slave *slave, double *derivatives)
{
    return continuous_states(slave, derivatives, 0);
}

static int integrator_step(Slave *slave, int *stop)
{
    (void)stop;
    return continuous_states(slave, NULL, 0);
}

static const Backend PYTHON_BACKEND = SLAVE_BACKEND("python");

int python_open(Slave *slave, const OpenRequest *request, char *why, size_t size)
{
    (void)why, (void)size;
    const char *before = request->why_not_before;
    char error[SLAVE_MESSAGE];
    int started = python_start(slave->resources, error, sizeof(error));
    if (started == STATUS_ERROR) {
        slave_log(slave, STATUS_ERROR, "uvwaves: cannot start Python: %s%s%s", error,
                  before[0] != '\0' ? "; it is needed here because " : "", before);
        return STATUS_ERROR;
    }
    if (started == STATUS_WARNING) slave_log(slave, STATUS_WARNING, "uvwaves: Python: %s", error);
    Bridge *data = calloc(1, sizeof(Bridge));
    if (data == NULL) {
        slave_log(slave, STATUS_ERROR, "uvwaves: no memory for the Python slave");
        return STATUS_ERROR;
    }
    PyGILState_STATE gil = python.GILStateEnsure();
    PyObject *bridge = import_bridge(slave);
    if (bridge != NULL) {
        /* each failure below logs its own line */
        data->object = call_on(slave, bridge, "instantiate", "(sssiKK)", slave->resources,
                               slave->name, request->token != NULL ? request->token : "",
                               request->visible, (unsigned long long)(uintptr_t)log_from_python,
                               (unsigned long long)(uintptr_t)slave);
        python.DecRef(bridge);
    }
    slave->model = data;
    int ok = data->object != NULL && read_layout(slave) == STATUS_OK &&
             call_status(slave, "bind", "(KK)", (unsigned long long)(uintptr_t)slave->reals,
                         (unsigned long long)(uintptr_t)slave->integers) <= STATUS_WARNING;
    if (ok) {
        slave->backend = &PYTHON_BACKEND;
        if (before[0] != '\0')
            slave_log(slave, STATUS_OK, "uvwaves: the Python slave runs this FMU: %s", before);
    } else {
        if (python.ErrOccurred() != NULL) python.ErrClear();
        if (data->object != NULL) python.DecRef(data->object);
        free(data);
        slave->model = NULL;
    }
    python.GILStateRelease(gil);
    return ok ? STATUS_OK : STATUS_ERROR;
}
