/* The compiled backend: an FMU run by its kernel library alone, with no
 * Python in the process (see slave.h, compiled.h).
 *
 * The FMU's resources hold the kernel library (uvwaves_kernels: the plant's
 * initialization and step, the controllers' laws, the devices' entries, for
 * each x86-64 level) and the model file (compiled_model.c). This file loads
 * the library, runs the backend's functions through the kind's operations
 * and keeps the FMU state. The messages are abi's templates, so a refusal
 * reads as the Python slave words it.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#endif

#include "backends.h"
#include "compiled.h"

/* the kernel library's file name on this platform (abi.KERNELS_SUFFIXES) */
#if defined(_WIN32)
#define KERNELS_SUFFIX UVWAVES_KERNELS_SUFFIX_WINDOWS
#elif defined(__aarch64__)
#define KERNELS_SUFFIX UVWAVES_KERNELS_SUFFIX_LINUX_AARCH64
#else
#define KERNELS_SUFFIX UVWAVES_KERNELS_SUFFIX_LINUX
#endif

/* ---- the kernel library ---- */

static void *library_open(const char *path, char *error, size_t size)
{
#ifdef _WIN32
    void *handle = (void *)LoadLibraryA(path);
    if (handle == NULL) snprintf(error, size, "LoadLibrary error %lu", GetLastError());
#else
    void *handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (handle == NULL) snprintf(error, size, "%s", dlerror());
#endif
    return handle;
}

static void *library_symbol(void *library, const char *name)
{
#ifdef _WIN32
    return (void *)GetProcAddress((HMODULE)library, name);
#else
    return dlsym(library, name);
#endif
}

static void library_close(void *library)
{
#ifdef _WIN32
    FreeLibrary((HMODULE)library);
#else
    dlclose(library);
#endif
}

/* ---- the backend ---- */

/* Checks the parameters and initializes the model from the values set. */
static int initialize(Slave *slave, char *message, size_t size)
{
    Model *model = slave->model;
    model->initialized = 0;
    fast_path_clear(&model->fast);
    int status = model_check_parameters(slave, model, message, size);
    if (status == STATUS_OK) status = model->ops->initialize(slave, model, message, size);
    model->initialized = status == STATUS_OK;
    return status;
}

static int setup_experiment(Slave *slave, double start, int stop_defined, double stop)
{
    (void)stop_defined, (void)stop;
    ((Model *)slave->model)->start_time = start;
    return STATUS_OK;
}

static int enter_initialization(Slave *slave)
{
    (void)slave;
    return STATUS_OK;
}

static int exit_initialization(Slave *slave)
{
    char message[SLAVE_MESSAGE], failure[SLAVE_MESSAGE + 32];
    if (initialize(slave, message, sizeof(message)) == STATUS_OK) return STATUS_OK;
    snprintf(failure, sizeof(failure), "initialization failed: %s", message);
    slave_log(slave, STATUS_ERROR, "%s", failure);
    slave_enter_state(slave, STATE_ERROR, failure);
    return STATUS_ERROR;
}

/* Outputs read in initialization mode follow the values set so far (a
 * refused parameter is reported at exitInitializationMode instead); once
 * stepping, the kind's own (a law's, a device's from its state and the
 * inputs just set). */
static int refresh_outputs(Slave *slave)
{
    Model *model = slave->model;
    if (model->initialized && slave->state != STATE_INITIALIZATION)
        return model->ops->refresh_outputs(slave, model);
    char message[SLAVE_MESSAGE];
    initialize(slave, message, sizeof(message));
    return STATUS_OK;
}

/* Tunable parameters (a law's) set while stepping: checked as at
 * initialization, then taken in. */
static int retune(Slave *slave)
{
    Model *model = slave->model;
    char message[SLAVE_MESSAGE];
    if (model->ops->retune == NULL) {
        slave_log(slave, STATUS_ERROR, "uvwaves: set: this FMU has no tunable parameters");
        return STATUS_ERROR;
    }
    if (model_check_parameters(slave, model, message, sizeof(message)) != STATUS_OK) {
        slave_log(slave, STATUS_ERROR, "uvwaves: set: %s", message);
        return STATUS_ERROR;
    }
    return model->ops->retune(slave, model);
}

static int do_step(Slave *slave, double time, double step)
{
    Model *model = slave->model;
    return model->ops->do_step(slave, model, time, step);
}

static int terminate(Slave *slave)
{
    (void)slave;
    return STATUS_OK;
}

/* The locals follow the values set so far in initialization mode, as the outputs do. */
static int refresh_locals(Slave *slave)
{
    Model *model = slave->model;
    if (model->ops->refresh_locals == NULL) return STATUS_OK;
    if (!model->initialized || (slave->state == STATE_INITIALIZATION && slave->dirty)) {
        char message[SLAVE_MESSAGE];
        if (initialize(slave, message, sizeof(message)) != STATUS_OK) return STATUS_OK;
    }
    return model->ops->refresh_locals(slave, model);
}

static int has_model_exchange(Slave *slave)
{
    return ((Model *)slave->model)->ops->continuous_states != NULL;
}

/* STATUS_OK when the model is there for a Model Exchange call (in
 * initialization mode, that of the values set so far); else an Error naming
 * ``function``. */
static int exchange_model(Slave *slave, const char *function)
{
    Model *model = slave->model;
    char message[SLAVE_MESSAGE];
    if (slave->state == STATE_INITIALIZATION &&
        initialize(slave, message, sizeof(message)) != STATUS_OK) {
        slave_log(slave, STATUS_ERROR, "uvwaves: %s: %s", function, message);
        return STATUS_ERROR;
    }
    if (!model->initialized) {
        slave_log(slave, STATUS_ERROR, "uvwaves: %s: the model is not initialized (%s)", function,
                  slave->cause[0] != '\0' ? slave->cause : "no initialization succeeded");
        return STATUS_ERROR;
    }
    return STATUS_OK;
}

static int continuous_states(Slave *slave, double *states, int set)
{
    Model *model = slave->model;
    if (exchange_model(slave, set ? "setContinuousStates" : "getContinuousStates") != STATUS_OK)
        return STATUS_ERROR;
    return model->ops->continuous_states(slave, model, states, set);
}

static int derivatives(Slave *slave, double *derivatives)
{
    Model *model = slave->model;
    if (exchange_model(slave, "getDerivatives") != STATUS_OK) return STATUS_ERROR;
    return model->ops->derivatives(slave, model, derivatives);
}

static int integrator_step(Slave *slave, int *stop)
{
    Model *model = slave->model;
    return model->ops->integrator_step(slave, model, stop);
}

static int reset(Slave *slave)
{
    Model *model = slave->model;
    model_start_values(slave, model);
    fast_path_clear(&model->fast);
    model->initialized = 0;
    model->start_time = 0.0;
    return STATUS_OK;
}

static void release(Slave *slave)
{
    Model *model = slave->model;
    if (model == NULL) return;
    if (model->library != NULL) library_close(model->library);
    double *arrays[] = {model->waves,       model->coefficients, model->phases,
                        model->next_phases, model->work,         model->initialize_work,
                        model->start_reals, model->gains,        model->table};
    for (size_t i = 0; i < sizeof(arrays) / sizeof(*arrays); ++i) free(arrays[i]);
    free(model->start_integers);
    free(model->allowed);
    free(model);
    slave->model = NULL;
}

/* ---- the FMU state: one block of bytes, its own serialization ---- */

typedef struct {
    int64_t magic;
    char guid[64];
    int64_t size, n, n_waves, state, initialized;
    double time, clock, start_time;
    char cause[512];
} StateHeader;

/* The most arrays a kind's state holds (KindOps.state_arrays). */
#define STATE_ARRAYS 6

static int get_state(Slave *slave, void **state)
{
    Model *model = slave->model;
    int64_t n_waves = model->initialized ? model->n_waves : 0;
    double *arrays[STATE_ARRAYS];
    size_t lengths[STATE_ARRAYS],
        count = model->initialized ? model->ops->state_arrays(model, n_waves, arrays, lengths) : 0;
    size_t size = sizeof(StateHeader) + (size_t)slave->n * (sizeof(double) + sizeof(int32_t));
    for (size_t i = 0; i < count; ++i) size += lengths[i] * sizeof(double);
    char *block = malloc(size);
    if (block == NULL) {
        slave_log(slave, STATUS_ERROR, "uvwaves: getFMUState: no memory for %zu bytes", size);
        return STATUS_ERROR;
    }
    StateHeader header = {.magic = (int64_t)UVWAVES_MODEL_MAGIC,
                          .size = (int64_t)size,
                          .n = slave->n,
                          .n_waves = n_waves,
                          .state = slave->state,
                          .initialized = model->initialized,
                          .time = slave->time,
                          .clock = model->clock,
                          .start_time = model->start_time};
    memcpy(header.guid, model->header.guid, sizeof(header.guid));
    memcpy(header.cause, slave->cause, sizeof(header.cause));
    char *at = block;
    memcpy(at, &header, sizeof(header)), at += sizeof(header);
    memcpy(at, slave->reals, (size_t)slave->n * sizeof(double)), at += slave->n * sizeof(double);
    memcpy(at, slave->integers, (size_t)slave->n * sizeof(int32_t)),
        at += slave->n * sizeof(int32_t);
    for (size_t i = 0; i < count; ++i)
        memcpy(at, arrays[i], lengths[i] * sizeof(double)), at += lengths[i] * sizeof(double);
    *state = block;
    return STATUS_OK;
}

/* The header of a state block, checked against this FMU: STATUS_OK, or STATUS_ERROR (logged). */
static int state_header(Slave *slave, const char *block, size_t size, StateHeader *header)
{
    Model *model = slave->model;
    if (size >= sizeof(*header)) memcpy(header, block, sizeof(*header));
    if (size < sizeof(*header) || header->magic != (int64_t)UVWAVES_MODEL_MAGIC ||
        header->size != (int64_t)size) {
        slave_log(slave, STATUS_ERROR,
                  "uvwaves: the FMU state (%zu bytes) is not one of this "
                  "FMU's native library",
                  size);
        return STATUS_ERROR;
    }
    header->guid[sizeof(header->guid) - 1] = '\0';
    if (strcmp(header->guid, model->header.guid) != 0 || header->n != slave->n) {
        slave_log(slave, STATUS_ERROR,
                  "uvwaves: the FMU state is of the FMU with GUID '%s', not this one ('%s')",
                  header->guid, model->header.guid);
        return STATUS_ERROR;
    }
    return STATUS_OK;
}

static int set_state(Slave *slave, void *state)
{
    Model *model = slave->model;
    StateHeader header;
    size_t size;
    memcpy(&size, (char *)state + offsetof(StateHeader, size), sizeof(int64_t));
    if (state_header(slave, state, size, &header) != STATUS_OK) return STATUS_ERROR;
    if (header.initialized && model->ops->reserve(model, header.n_waves) != STATUS_OK) {
        slave_log(slave, STATUS_ERROR, "uvwaves: setFMUState: no memory");
        return STATUS_ERROR;
    }
    const char *at = (const char *)state + sizeof(header);
    memcpy(slave->reals, at, (size_t)slave->n * sizeof(double)), at += slave->n * sizeof(double);
    memcpy(slave->integers, at, (size_t)slave->n * sizeof(int32_t)),
        at += slave->n * sizeof(int32_t);
    double *arrays[STATE_ARRAYS];
    size_t lengths[STATE_ARRAYS],
        count = header.initialized
                    ? model->ops->state_arrays(model, header.n_waves, arrays, lengths)
                    : 0;
    for (size_t i = 0; i < count; ++i)
        memcpy(arrays[i], at, lengths[i] * sizeof(double)), at += lengths[i] * sizeof(double);
    model->initialized = (int)header.initialized;
    model->n_waves = header.n_waves;
    model->clock = header.clock;
    model->start_time = header.start_time;
    slave->time = header.time;
    fast_path_clear(&model->fast);
    if (model->initialized) {
        model->ops->describe(slave, model);
        /* a state of an initialized instance takes it back to stepping (Model
         * Exchange: to the mode it was saved in, or Event Mode) */
        int stepping = STATE_STEP_COMPLETE;
        if (slave->model_exchange)
            stepping = header.state & STATES_EXCHANGE ? (int)header.state : STATE_EVENT;
        slave_enter_state(slave, stepping, NULL);
    } else {
        header.cause[sizeof(header.cause) - 1] = '\0';
        slave_enter_state(slave, (int)header.state, header.cause);
    }
    return STATUS_OK;
}

static void free_state(Slave *slave, void *state)
{
    (void)slave;
    free(state);
}

static int serialized_size(Slave *slave, void *state, size_t *size)
{
    (void)slave;
    int64_t bytes;
    memcpy(&bytes, (char *)state + offsetof(StateHeader, size), sizeof(bytes));
    *size = (size_t)bytes;
    return STATUS_OK;
}

static int serialize(Slave *slave, void *state, char *buffer, size_t size)
{
    size_t bytes;
    serialized_size(slave, state, &bytes);
    if (bytes > size) {
        slave_log(slave, STATUS_ERROR,
                  "uvwaves: serialize: buffer of %zu bytes for a state of %zu bytes", size, bytes);
        return STATUS_ERROR;
    }
    memcpy(buffer, state, bytes);
    return STATUS_OK;
}

static int deserialize(Slave *slave, const char *buffer, size_t size, void **state)
{
    StateHeader header;
    if (state_header(slave, buffer, size, &header) != STATUS_OK) return STATUS_ERROR;
    char *block = malloc(size);
    if (block == NULL) {
        slave_log(slave, STATUS_ERROR, "uvwaves: deserialize: no memory for %zu bytes", size);
        return STATUS_ERROR;
    }
    memcpy(block, buffer, size);
    *state = block;
    return STATUS_OK;
}

static const Backend COMPILED_BACKEND = SLAVE_BACKEND("compiled");

/* The kernel library at the level for this CPU: STATUS_OK, STATUS_DISCARD
 * (why), STATUS_ERROR (logged). */
static int open_library(Slave *slave, Model *model, char *why, size_t size)
{
    char path[4096], error[1024] = "";
    snprintf(path, sizeof(path), "%s/%s%s", slave->resources, UVWAVES_KERNELS_LIBRARY,
             KERNELS_SUFFIX);
    model->library = library_open(path, error, sizeof(error));
    if (model->library == NULL) {
        snprintf(why, size, "its kernel library %s%s does not load here (%s)",
                 UVWAVES_KERNELS_LIBRARY, KERNELS_SUFFIX, error);
        return STATUS_DISCARD;
    }
    int (*select)(const char *, char *, int64_t) = NULL;
    const char *(*level)(void) = NULL;
    *(void **)&select = library_symbol(model->library, "uvwaves_select");
    *(void **)&level = library_symbol(model->library, "uvwaves_level");
    *(void **)&model->initialize = library_symbol(model->library, "uvwaves_initialize");
    *(void **)&model->components = library_symbol(model->library, "uvwaves_components");
    *(void **)&model->step = library_symbol(model->library, "uvwaves_step");
    *(void **)&model->control = library_symbol(model->library, "uvwaves_control");
    *(void **)&model->derivative = library_symbol(model->library, "uvwaves_derivative");
    *(void **)&model->observe = library_symbol(model->library, "uvwaves_observe");
    /* every build's library has every entry (a device's by the kind's name) */
    const char *device = model->ops->device != NULL ? model->ops->device : "sensors";
    char name[64];
    snprintf(name, sizeof(name), "uvwaves_%s_start", device);
    *(void **)&model->device_start = library_symbol(model->library, name);
    snprintf(name, sizeof(name), "uvwaves_%s_update", device);
    *(void **)&model->device_update = library_symbol(model->library, name);
    snprintf(name, sizeof(name), "uvwaves_%s_step", device);
    *(void **)&model->device_step = library_symbol(model->library, name);
    if (select == NULL || level == NULL || model->initialize == NULL || model->components == NULL ||
        model->step == NULL || model->control == NULL || model->derivative == NULL ||
        model->observe == NULL || model->device_start == NULL || model->device_update == NULL ||
        model->device_step == NULL) {
        snprintf(why, size, "its kernel library is of another build");
        return STATUS_DISCARD;
    }
    const char *requested = getenv(UVWAVES_CPU_VARIABLE);
    char message[512] = "";
    int chosen = select(requested != NULL ? requested : "", message, sizeof(message));
    if (chosen < 0) {
        slave_log(slave, STATUS_ERROR, "uvwaves: %s", message);
        return STATUS_ERROR;
    }
    if (chosen > 0) {
        snprintf(why, size, "no level of its kernel runs on this CPU");
        return STATUS_DISCARD;
    }
    Slot slots[] = {
        {"level", 0.0, level(), 0},
        {"how", 0.0,
         requested != NULL && requested[0] != '\0' ? UVWAVES_KERNEL_FORCED : UVWAVES_KERNEL_BEST,
         0},
        {"runner", 0.0, ", without Python", 0}};
    slave_render(message, sizeof(message), UVWAVES_KERNEL_CHOICE, slots, 3);
    slave_log(slave, STATUS_OK, "%s", message);
    return STATUS_OK;
}

/* The operations of a kind of FMU (the model file's), or NULL. */
static const KindOps *kind_ops(int64_t kind)
{
    switch (kind) {
    case UVWAVES_MODEL_PLANT: return &PLANT_OPS;
    case UVWAVES_MODEL_LAW: return &LAW_OPS;
    case UVWAVES_MODEL_SENSORS: return &SENSORS_OPS;
    case UVWAVES_MODEL_ACTUATORS: return &ACTUATORS_OPS;
    case UVWAVES_MODEL_EMPTY: return &EMPTY_OPS;
    default: return NULL;
    }
}

int compiled_open(Slave *slave, const OpenRequest *request, char *why, size_t size)
{
    const char *python = getenv(UVWAVES_PYTHON_SLAVE_VARIABLE);
    const char *precompiled = getenv(UVWAVES_PRECOMPILED_VARIABLE);
    if (python != NULL && strcmp(python, "1") == 0) {
        snprintf(why, size, "%s=1 asks for it", UVWAVES_PYTHON_SLAVE_VARIABLE);
        return STATUS_DISCARD;
    }
    if (precompiled != NULL && strcmp(precompiled, "0") == 0) {
        snprintf(why, size, "%s=0 switches the precompiled kernel off",
                 UVWAVES_PRECOMPILED_VARIABLE);
        return STATUS_DISCARD;
    }
    Model *model = calloc(1, sizeof(Model));
    if (model == NULL) {
        slave_log(slave, STATUS_ERROR, "uvwaves: no memory for the compiled model");
        return STATUS_ERROR;
    }
    slave->model = model;
    int status = model_read(slave, model, why, size);
    if (status == STATUS_OK && (model->ops = kind_ops(model->header.kind)) == NULL) {
        snprintf(why, size, "its %s is of another build", UVWAVES_MODEL_FILE);
        status = STATUS_DISCARD;
    }
    if (status == STATUS_OK && model->ops->find_references(slave, model) != STATUS_OK) {
        snprintf(why, size, "its variables are not those its kernel knows");
        status = STATUS_DISCARD;
    }
    const char *token = request->token;
    if (status == STATUS_OK && token != NULL && token[0] != '\0' &&
        strcmp(token, model->header.guid) != 0) {
        slave_log(slave, STATUS_ERROR,
                  "uvwaves: the host's GUID '%s' is not this FMU's ('%s'): its modelDescription "
                  "and its code come from different builds",
                  token, model->header.guid);
        status = STATUS_ERROR;
    }
    if (status == STATUS_OK) status = open_library(slave, model, why, size);
    if (status != STATUS_OK) {
        release(slave);
        /* the next backend lays the variables out again */
        free(slave->reals), free(slave->integers), free(slave->types);
        free(slave->causalities), free(slave->names), free(slave->name_buffer);
        slave->reals = NULL, slave->integers = NULL, slave->types = NULL;
        slave->causalities = NULL, slave->names = NULL, slave->name_buffer = NULL;
        return status;
    }
    model_start_values(slave, model);
    slave->stateless = model->ops->stateless;
    slave->feedthrough = model->ops->feedthrough;
    slave->backend = &COMPILED_BACKEND;
    return STATUS_OK;
}
