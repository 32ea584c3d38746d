/* The compiled backend: an FMU run by its kernel library alone, with no
 * Python in the process (see slave.h).
 *
 * The FMU's resources hold the kernel library (uvwaves_kernels: the plant's
 * initialization and step, the controllers' laws, the devices (the sensors,
 * the actuators), for each x86-64 level)
 * and the model file (uvwaves_model.bin, records of uvwaves/kernel/abi.py
 * written by the build from the FMU's variables): the variables and their
 * start values, the parameters' checks, what the FMU is (the plant, a
 * law by number, or a device) and, for a plant built for a vehicle file,
 * that vehicle (abi.TABLE), which its parameters tune at initialization. The messages are abi's
 * templates, so a refusal reads as the Python slave words it.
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

#include "slave.h"

/* the kernel library's file name on this platform (abi.KERNELS_SUFFIXES) */
#if defined(_WIN32)
#define KERNELS_SUFFIX UVWAVES_KERNELS_SUFFIX_WINDOWS
#elif defined(__aarch64__)
#define KERNELS_SUFFIX UVWAVES_KERNELS_SUFFIX_LINUX_AARCH64
#else
#define KERNELS_SUFFIX UVWAVES_KERNELS_SUFFIX_LINUX
#endif

/* the longest state of a device (an FMU of the Sensors entries' shape) */
#define DEVICE_SIZE                                                                                \
    (UVWAVES_SENSORS_SIZE > UVWAVES_ACTUATORS_SIZE ? UVWAVES_SENSORS_SIZE : UVWAVES_ACTUATORS_SIZE)

typedef struct {
    void *library;
    InitializeEntry initialize;
    ComponentsEntry components;
    StepEntry step;
    ControlEntry control;
    /* a device's (the sensors' or the actuators': the same arguments) */
    Sensors_startEntry device_start;
    Sensors_updateEntry device_update;
    Sensors_stepEntry device_step;
    ModelRecord header;
    AllowedRecord *allowed;
    double *start_reals;
    int32_t *start_integers;
    int64_t references[UVWAVES_STEP_REFERENCES]; /* the plant's step's, or the inputs then the
                                                    outputs */
    int64_t n_inputs, n_gains;
    int64_t plant_references[UVWAVES_PLANT_SIZE]; /* each PLANT field's value reference */
    int max_step, water_depth;                    /* value references */
    double start_time;
    int initialized;
    /* the plant's arrays, for ``capacity`` wave components */
    int64_t capacity, n_waves;
    double *waves, *coefficients, *phases, *next_phases, *work, *initialize_work;
    double parameters[UVWAVES_PLANT_SIZE], report[UVWAVES_INITIALIZED_SIZE];
    double state[13], model[UVWAVES_MODEL_SIZE], flow[UVWAVES_FLOW_SIZE];
    double scratch[UVWAVES_SCRATCH_SIZE], clock;
    uint64_t generator[UVWAVES_GENERATOR_WORDS]; /* a device's: part of its state */
    double device[DEVICE_SIZE];                  /* a device's state */
    int64_t device_size;                         /* its length for this kind */
    double *gains; /* a law's or a device's: the parameters, in order */
    double *table; /* a vehicle file's plant's: its vehicle (header.n_table values) */
} Model;

/* Whether the model is a device: the sensors or the actuators. */
static int is_device(const Model *model)
{
    return model->header.kind == UVWAVES_MODEL_SENSORS ||
           model->header.kind == UVWAVES_MODEL_ACTUATORS;
}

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

/* ---- the model file ---- */

/* The model file's records into ``model`` and the slave's layout; 0, or -1
 * with ``why``. */
static int read_model(Slave *slave, Model *model, char *why, size_t size)
{
    char path[4096];
    snprintf(path, sizeof(path), "%s/%s", slave->resources, UVWAVES_MODEL_FILE);
    FILE *stream = fopen(path, "rb");
    if (stream == NULL) {
        snprintf(why, size, "the FMU has no %s (its model has no compiled form)",
                 UVWAVES_MODEL_FILE);
        return -1;
    }
    ModelRecord *header = &model->header;
    int ok = fread(header, sizeof(*header), 1, stream) == 1 &&
             header->magic == (int64_t)UVWAVES_MODEL_MAGIC && header->n_variables > 0 &&
             header->n_variables < 100000 && header->n_allowed >= 0 && header->n_allowed < 100000 &&
             (header->n_table == 0 || header->n_table == UVWAVES_TABLE_SIZE) &&
             slave_allocate(slave, (int)header->n_variables) == 0;
    int n = ok ? slave->n : 0;
    VariableRecord *variables = ok ? calloc((size_t)n, sizeof(VariableRecord)) : NULL;
    model->allowed = ok ? calloc((size_t)header->n_allowed + 1, sizeof(AllowedRecord)) : NULL;
    model->start_reals = ok ? calloc((size_t)n, sizeof(double)) : NULL;
    model->start_integers = ok ? calloc((size_t)n, sizeof(int32_t)) : NULL;
    slave->name_buffer = ok ? calloc((size_t)n, sizeof(variables->name)) : NULL;
    model->table =
        ok && header->n_table > 0 ? calloc((size_t)header->n_table, sizeof(double)) : NULL;
    ok = ok && variables != NULL && model->allowed != NULL && model->start_reals != NULL &&
         model->start_integers != NULL && slave->name_buffer != NULL &&
         (header->n_table == 0 || model->table != NULL) &&
         fread(variables, sizeof(VariableRecord), (size_t)n, stream) == (size_t)n &&
         fread(model->allowed, sizeof(AllowedRecord), (size_t)header->n_allowed, stream) ==
             (size_t)header->n_allowed &&
         fread(model->table, sizeof(double), (size_t)header->n_table, stream) ==
             (size_t)header->n_table;
    fclose(stream);
    for (int vr = 0; ok && vr < n; ++vr) {
        VariableRecord *variable = &variables[vr];
        char *name = slave->name_buffer + (size_t)vr * sizeof(variable->name);
        memcpy(name, variable->name, sizeof(variable->name) - 1);
        slave->names[vr] = name;
        slave->types[vr] = (char)variable->type;
        slave->causalities[vr] = (char)variable->causality;
        if (variable->type == 'I')
            model->start_integers[vr] = isnan(variable->start) ? 0 : (int32_t)variable->start;
        else
            model->start_reals[vr] = variable->start;
    }
    for (int64_t i = 0; ok && i < header->n_allowed; ++i) {
        AllowedRecord *allowed = &model->allowed[i];
        ok = allowed->reference >= 0 && allowed->reference < n && allowed->when < n &&
             allowed->n_when <= 4 && allowed->n_choices <= 8;
        allowed->text[sizeof(allowed->text) - 1] = '\0';
    }
    header->guid[sizeof(header->guid) - 1] = '\0';
    free(variables);
    if (!ok) snprintf(why, size, "its %s is unreadable or of another build", UVWAVES_MODEL_FILE);
    return ok ? 0 : -1;
}

static int find_variable(Slave *slave, const char *name)
{
    for (int vr = 0; vr < slave->n; ++vr)
        if (strcmp(slave->names[vr], name) == 0) return vr;
    return -1;
}

/* The plant's value references from the names (a vehicle file's plant has
 * no ellipsoid dimensions: -1); a law's or a device's inputs then outputs. */
static int find_references(Slave *slave, Model *model)
{
    if (model->header.kind == UVWAVES_MODEL_PLANT) {
        for (int i = 0; i < UVWAVES_STEP_REFERENCES; ++i)
            if ((model->references[i] = find_variable(slave, UVWAVES_STEP_NAMES[i])) < 0) return -1;
        for (int i = 0; i < UVWAVES_PLANT_SIZE; ++i) {
            model->plant_references[i] = find_variable(slave, UVWAVES_PLANT_NAMES[i]);
            int absent = model->header.n_table > 0 && UVWAVES_PLANT_HULL[i];
            if (model->plant_references[i] < 0 && !absent) return -1;
        }
        model->max_step = find_variable(slave, "max_step");
        model->water_depth = find_variable(slave, "water_depth");
        return model->max_step >= 0 && model->water_depth >= 0 ? 0 : -1;
    }
    int k = 0;
    for (int pass = 0; pass < 2; ++pass) /* the inputs, then the outputs */
        for (int vr = 0; vr < slave->n; ++vr)
            if (slave->causalities[vr] == (pass == 0 ? 'i' : 'o')) {
                if (k == UVWAVES_STEP_REFERENCES) return -1;
                model->references[k++] = vr;
                if (pass == 0) model->n_inputs = k;
            }
    model->gains = calloc((size_t)slave->n, sizeof(double));
    int64_t n_inputs = model->n_inputs, n_outputs = 3; /* a law's outputs */
    if (model->header.kind == UVWAVES_MODEL_SENSORS)
        n_inputs = UVWAVES_SENSED, n_outputs = UVWAVES_MEASURED;
    else if (model->header.kind == UVWAVES_MODEL_ACTUATORS)
        n_inputs = UVWAVES_ACTUATED, n_outputs = UVWAVES_ACTUATOR_OUTPUTS;
    int inputs_known = model->n_inputs == n_inputs;
    return model->gains != NULL && inputs_known && k == model->n_inputs + n_outputs ? 0 : -1;
}

static void start_values(Slave *slave, Model *model)
{
    memcpy(slave->reals, model->start_reals, (size_t)slave->n * sizeof(double));
    memcpy(slave->integers, model->start_integers, (size_t)slave->n * sizeof(int32_t));
}

static double value_of(Slave *slave, int64_t vr)
{
    return slave->types[vr] == 'I' ? (double)slave->integers[vr] : slave->reals[vr];
}

/* ---- initialization ---- */

/* The parameters' checks (the model file's, in order): 1 when all pass, else
 * 0 with the first refusal's message. */
static int check_parameters(Slave *slave, Model *model, char *message, size_t size)
{
    for (int64_t i = 0; i < model->header.n_allowed; ++i) {
        AllowedRecord *allowed = &model->allowed[i];
        if (allowed->when >= 0) {
            double other = value_of(slave, allowed->when);
            int applies = 0;
            for (int64_t k = 0; k < allowed->n_when; ++k)
                applies |= other == allowed->when_values[k];
            if (!applies) continue;
        }
        double value = value_of(slave, allowed->reference);
        int ok = 0;
        if (allowed->kind == UVWAVES_ALLOWED_CHOICE) {
            for (int64_t k = 0; k < allowed->n_choices; ++k) ok |= value == allowed->choices[k];
        } else {
            ok = (allowed->kind != UVWAVES_ALLOWED_REAL || isfinite(value)) &&
                 (allowed->above ? value > allowed->low : value >= allowed->low) &&
                 value <= allowed->high;
        }
        if (ok) continue;
        int real = allowed->kind == UVWAVES_ALLOWED_REAL;
        Slot slots[] = {
            {"name", 0.0, slave->names[allowed->reference], 0},
            {"value", value, NULL, slave->types[allowed->reference] == 'I'},
            {"allowed", 0.0, real && !isfinite(value) ? UVWAVES_NOT_FINITE : allowed->text, 0}};
        slave_render(message, size, UVWAVES_FAILURE, slots, 3);
        return 0;
    }
    return 1;
}

/* The plant's arrays for ``capacity`` components (kept when large enough). */
static int reserve(Model *model, int64_t capacity)
{
    if (capacity <= model->capacity && model->waves != NULL) return 0;
    double **arrays[] = {&model->waves,       &model->coefficients, &model->phases,
                         &model->next_phases, &model->work,         &model->initialize_work};
    size_t sizes[] = {UVWAVES_WAVE_ROWS, UVWAVES_WEIGHT_ROWS, 4, 4, 4, 0};
    for (size_t i = 0; i < sizeof(sizes) / sizeof(*sizes); ++i) {
        free(*arrays[i]);
        size_t n = i == 5 ? (size_t)UVWAVES_INITIALIZE_WORK(capacity) : sizes[i] * capacity;
        *arrays[i] = calloc(n, sizeof(double));
        if (*arrays[i] == NULL) {
            model->capacity = 0;
            return -1;
        }
    }
    model->capacity = capacity;
    return 0;
}

/* The plant's compiled step over this model's arrays. */
static void describe_step(Slave *slave, Model *model)
{
    slave->fast_step = (StepDescriptor){
        .function = model->step,
        .state = model->state,
        .references = model->references,
        .scratch = model->scratch,
        .model = model->model,
        .waves = model->waves,
        .n_waves = model->n_waves,
        .coefficients = model->coefficients,
        .flow = model->flow,
        .phases = model->phases,
        .next_phases = model->next_phases,
        .work = model->work,
        .clock = &model->clock,
        .max_step = slave->reals[model->max_step],
        .max_substeps = (double)UVWAVES_MAX_SUBSTEPS,
    };
}

/* A law's or a device's gains (the parameters, in order); for a law, its
 * compiled law too. */
static void describe_parameters(Slave *slave, Model *model)
{
    model->n_gains = 0;
    for (int vr = 0; vr < slave->n; ++vr)
        if (slave->causalities[vr] == 'p') model->gains[model->n_gains++] = value_of(slave, vr);
    if (model->header.kind != UVWAVES_MODEL_LAW) return;
    slave->fast = (LawDescriptor){.function = model->control,
                                  .law = model->header.law,
                                  .gains = model->gains,
                                  .n_gains = model->n_gains,
                                  .references = model->references,
                                  .n_inputs = model->n_inputs};
}

/* The plant's initialization by the kernel: 1, or 0 with the message. */
static int initialize_plant(Slave *slave, Model *model, char *message, size_t size)
{
    for (int i = 0; i < UVWAVES_PLANT_SIZE; ++i)
        model->parameters[i] =
            model->plant_references[i] < 0 ? NAN : value_of(slave, model->plant_references[i]);
    /* the step reads the fin inputs the fin_input parameter names (checked: 0 or 1) */
    const char *const *fins =
        UVWAVES_FIN_INPUT_NAMES[(int)model->parameters[UVWAVES_PLANT_FIN_INPUT]];
    for (int i = 0; i < 2; ++i)
        if ((model->references[1 + i] = find_variable(slave, fins[i])) < 0) {
            snprintf(message, size, "the plant has no input '%s'", fins[i]);
            return 0;
        }
    int64_t n = model->components(model->parameters);
    if (n < 0 || reserve(model, n < 1 ? 1 : n) != 0) {
        snprintf(message, size, "no memory for %lld wave components", (long long)n);
        return 0;
    }
    int64_t outcome =
        model->initialize(model->start_time, model->parameters, model->table, model->header.n_table,
                          model->state, slave->reals, slave->n, model->references, model->model,
                          model->waves, model->capacity, model->coefficients, model->flow,
                          model->phases, model->initialize_work, model->generator, model->report);
    if (outcome == UVWAVES_INIT_OK) {
        model->n_waves = (int64_t)model->report[UVWAVES_INITIALIZED_N_WAVES];
        model->clock = model->start_time;
        describe_step(slave, model);
        return 1;
    }
    if (outcome < 0 || outcome >= (int64_t)(sizeof(UVWAVES_INIT_MESSAGES) / sizeof(char *))) {
        snprintf(message, size, "the kernel's initialization failed (outcome %lld)",
                 (long long)outcome);
        return 0;
    }
    /* the message names parameters and what the kernel reported */
    Slot *slots = calloc((size_t)slave->n + UVWAVES_INITIALIZED_SIZE, sizeof(Slot));
    if (slots == NULL) {
        snprintf(message, size, "no memory");
        return 0;
    }
    size_t k = 0;
    for (int vr = 0; vr < slave->n; ++vr)
        if (slave->causalities[vr] == 'p')
            slots[k++] =
                (Slot){slave->names[vr], value_of(slave, vr), NULL, slave->types[vr] == 'I'};
    for (int i = 0; i < UVWAVES_INITIALIZED_SIZE; ++i)
        slots[k++] = (Slot){UVWAVES_INITIALIZED_NAMES[i], model->report[i], NULL, 0};
    slave_render(message, size, UVWAVES_INIT_MESSAGES[outcome], slots, k);
    free(slots);
    return 0;
}

/* Checks and initializes the model from the values set: 1, or 0 with why. */
static int initialize(Slave *slave, char *message, size_t size)
{
    Model *model = slave->model;
    model->initialized = 0;
    memset(&slave->fast, 0, sizeof(slave->fast));
    memset(&slave->fast_step, 0, sizeof(slave->fast_step));
    if (!check_parameters(slave, model, message, size)) return 0;
    if (model->header.kind == UVWAVES_MODEL_PLANT) {
        if (!initialize_plant(slave, model, message, size)) return 0;
    } else if (is_device(model)) {
        describe_parameters(slave, model);
        model->device_start(model->start_time, model->gains, model->n_gains, model->device,
                            model->generator, slave->reals, slave->n, model->references);
    } else {
        describe_parameters(slave, model);
        slave->fast.function(slave->fast.law, slave->fast.gains, slave->fast.n_gains, slave->reals,
                             slave->n, slave->fast.references, slave->fast.n_inputs);
    }
    model->initialized = 1;
    return 1;
}

/* ---- the backend ---- */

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
    if (initialize(slave, message, sizeof(message))) return STATUS_OK;
    snprintf(failure, sizeof(failure), "initialization failed: %s", message);
    slave_log(slave, STATUS_ERROR, "%s", failure);
    slave_enter_state(slave, STATE_ERROR, failure);
    return STATUS_ERROR;
}

/* Outputs read in initialization mode follow the values set so far (a
 * refused parameter is reported at exitInitializationMode instead); a
 * device's outputs, once stepping, its state and the inputs just set. */
static int refresh_outputs(Slave *slave)
{
    Model *model = slave->model;
    if (is_device(model) && model->initialized && slave->state != STATE_INITIALIZATION) {
        model->device_update(model->gains, model->n_gains, model->device, model->generator,
                             slave->reals, slave->n, model->references);
        return STATUS_OK;
    }
    char message[SLAVE_MESSAGE];
    initialize(slave, message, sizeof(message));
    return STATUS_OK;
}

/* A device's step: a step size or an input it refuses is a Discard. */
static int device_step(Slave *slave, Model *model, double time, double step)
{
    int status = slave_refuse_step(slave, time, step);
    if (status != STATUS_OK || model->device_step(time, step, model->gains, model->n_gains,
                                                  model->device, model->generator, slave->reals,
                                                  slave->n, model->references) == UVWAVES_STEP_OK)
        return status;
    /* the inputs were checked: only a kernel that raised gets here */
    slave_log(slave, STATUS_ERROR, "uvwaves: doStep at t = %g s failed in the device's kernel",
              time);
    slave_enter_state(slave, STATE_ERROR, "the device's kernel failed: see its Error message");
    return STATUS_ERROR;
}

/* A step the compiled step refused (or could not take): its message; a
 * device's step. */
static int do_step(Slave *slave, double time, double step)
{
    Model *model = slave->model;
    if (is_device(model)) return device_step(slave, model, time, step);
    char listing[SLAVE_MESSAGE] = "", text[SLAVE_MESSAGE];
    double *refused = model->scratch + UVWAVES_SCRATCH_STATE;
    double substeps = ceil(step / slave->reals[model->max_step] - 1e-9);
    slave_bad_inputs(slave, listing, sizeof(listing));
    Slot slots[] = {
        {"t", time, NULL, 0},
        {"t_end", time + step, NULL, 0},
        {"step", step, NULL, 0},
        {"substeps", substeps < 1.0 ? 1.0 : substeps, NULL, 1},
        {"max_step", slave->reals[model->max_step], NULL, 0},
        {"max_substeps", (double)UVWAVES_MAX_SUBSTEPS, NULL, 1},
        {"x", refused[0], NULL, 0},
        {"y", refused[1], NULL, 0},
        {"listing", 0.0, listing, 0},
        {"height", -model->scratch[UVWAVES_SCRATCH_OUTPUTS + UVWAVES_CLEARANCE], NULL, 0},
        {"bottom", model->scratch[UVWAVES_SCRATCH_BOTTOM], NULL, 0},
        {"water_depth", slave->reals[model->water_depth], NULL, 0},
        {"range", UVWAVES_POSITION_RANGE, NULL, 0},
    };
    size_t n = sizeof(slots) / sizeof(*slots);
    if (!(step > 0.0) || !isfinite(step)) { /* another step size may do: not for good */
        slave_render(text, sizeof(text), UVWAVES_STEP_SIZE_MESSAGE, slots, n);
        slave_log(slave, STATUS_DISCARD, "%s", text);
        return STATUS_DISCARD;
    }
    int64_t outcome = slave->outcome;
    if (!(substeps <= (double)UVWAVES_MAX_SUBSTEPS))
        slave_render(text, sizeof(text), UVWAVES_SUBSTEPS_MESSAGE, slots, n);
    else if (outcome > 0 && outcome < (int64_t)(sizeof(UVWAVES_STEP_MESSAGES) / sizeof(char *)))
        slave_render(text, sizeof(text), UVWAVES_STEP_MESSAGES[outcome], slots, n);
    else
        snprintf(text, sizeof(text), "doStep at t = %g s failed in the kernel (outcome %lld)", time,
                 (long long)outcome);
    slave_log(slave, STATUS_DISCARD, "%s", text);
    slave_enter_state(slave, STATE_STEP_FAILED,
                      "a step was refused and the instance cannot go on: see that step's "
                      "Discard message");
    return STATUS_DISCARD;
}

static int terminate(Slave *slave)
{
    (void)slave;
    return STATUS_OK;
}

static int reset(Slave *slave)
{
    Model *model = slave->model;
    start_values(slave, model);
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

/* The arrays a state holds (the plant's, for ``n_waves``; a device's; none
 * for a law), and their lengths. */
static size_t state_arrays(Model *model, int64_t n_waves, double **arrays, size_t *lengths)
{
    if (is_device(model)) {
        /* the generator's words travel as bytes, like the doubles */
        arrays[0] = model->device, lengths[0] = (size_t)model->device_size;
        arrays[1] = (double *)model->generator, lengths[1] = UVWAVES_GENERATOR_WORDS;
        return 2;
    }
    double *all[] = {model->state, model->model,        model->flow,
                     model->waves, model->coefficients, model->phases};
    size_t sizes[] = {13,
                      UVWAVES_MODEL_SIZE,
                      UVWAVES_FLOW_SIZE,
                      (size_t)(UVWAVES_WAVE_ROWS * n_waves),
                      (size_t)(UVWAVES_WEIGHT_ROWS * n_waves),
                      (size_t)(4 * n_waves)};
    size_t count = model->header.kind == UVWAVES_MODEL_PLANT ? 6 : 0;
    for (size_t i = 0; i < count; ++i) arrays[i] = all[i], lengths[i] = sizes[i];
    return count;
}

static int get_state(Slave *slave, void **state)
{
    Model *model = slave->model;
    int64_t n_waves = model->initialized ? model->n_waves : 0;
    double *arrays[6];
    size_t lengths[6],
        count = model->initialized ? state_arrays(model, n_waves, arrays, lengths) : 0;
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

/* The header of a state block, checked against this FMU: 0, or -1 (logged). */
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
        return -1;
    }
    header->guid[sizeof(header->guid) - 1] = '\0';
    if (strcmp(header->guid, model->header.guid) != 0 || header->n != slave->n) {
        slave_log(slave, STATUS_ERROR,
                  "uvwaves: the FMU state is of the FMU with GUID '%s', not this one ('%s')",
                  header->guid, model->header.guid);
        return -1;
    }
    return 0;
}

static int set_state(Slave *slave, void *state)
{
    Model *model = slave->model;
    StateHeader header;
    size_t size;
    memcpy(&size, (char *)state + offsetof(StateHeader, size), sizeof(int64_t));
    if (state_header(slave, state, size, &header) != 0) return STATUS_ERROR;
    if (header.initialized && model->header.kind == UVWAVES_MODEL_PLANT &&
        reserve(model, header.n_waves < 1 ? 1 : header.n_waves) != 0) {
        slave_log(slave, STATUS_ERROR, "uvwaves: setFMUState: no memory");
        return STATUS_ERROR;
    }
    const char *at = (const char *)state + sizeof(header);
    memcpy(slave->reals, at, (size_t)slave->n * sizeof(double)), at += slave->n * sizeof(double);
    memcpy(slave->integers, at, (size_t)slave->n * sizeof(int32_t)),
        at += slave->n * sizeof(int32_t);
    double *arrays[6];
    size_t lengths[6],
        count = header.initialized ? state_arrays(model, header.n_waves, arrays, lengths) : 0;
    for (size_t i = 0; i < count; ++i)
        memcpy(arrays[i], at, lengths[i] * sizeof(double)), at += lengths[i] * sizeof(double);
    model->initialized = (int)header.initialized;
    model->n_waves = header.n_waves;
    model->clock = header.clock;
    model->start_time = header.start_time;
    slave->time = header.time;
    memset(&slave->fast, 0, sizeof(slave->fast));
    memset(&slave->fast_step, 0, sizeof(slave->fast_step));
    if (model->initialized) {
        if (model->header.kind == UVWAVES_MODEL_PLANT)
            describe_step(slave, model);
        else
            describe_parameters(slave, model);
        /* a state of an initialized instance takes it back to stepping */
        slave_enter_state(slave, STATE_STEP_COMPLETE, NULL);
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
    if (state_header(slave, buffer, size, &header) != 0) return STATUS_ERROR;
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

/* The kernel library at the level for this CPU: 1, 0 (why), -1 (logged). */
static int open_library(Slave *slave, Model *model, char *why, size_t size)
{
    char path[4096], error[1024] = "";
    snprintf(path, sizeof(path), "%s/%s%s", slave->resources, UVWAVES_KERNELS_LIBRARY,
             KERNELS_SUFFIX);
    model->library = library_open(path, error, sizeof(error));
    if (model->library == NULL) {
        snprintf(why, size, "its kernel library %s%s does not load here (%s)",
                 UVWAVES_KERNELS_LIBRARY, KERNELS_SUFFIX, error);
        return 0;
    }
    int (*select)(const char *, char *, int64_t) = NULL;
    const char *(*level)(void) = NULL;
    *(void **)&select = library_symbol(model->library, "uvwaves_select");
    *(void **)&level = library_symbol(model->library, "uvwaves_level");
    *(void **)&model->initialize = library_symbol(model->library, "uvwaves_initialize");
    *(void **)&model->components = library_symbol(model->library, "uvwaves_components");
    *(void **)&model->step = library_symbol(model->library, "uvwaves_step");
    *(void **)&model->control = library_symbol(model->library, "uvwaves_control");
    const char *device = model->header.kind == UVWAVES_MODEL_ACTUATORS ? "actuators" : "sensors";
    char name[64];
    snprintf(name, sizeof(name), "uvwaves_%s_start", device);
    *(void **)&model->device_start = library_symbol(model->library, name);
    snprintf(name, sizeof(name), "uvwaves_%s_update", device);
    *(void **)&model->device_update = library_symbol(model->library, name);
    snprintf(name, sizeof(name), "uvwaves_%s_step", device);
    *(void **)&model->device_step = library_symbol(model->library, name);
    model->device_size = model->header.kind == UVWAVES_MODEL_ACTUATORS ? UVWAVES_ACTUATORS_SIZE
                                                                       : UVWAVES_SENSORS_SIZE;
    if (select == NULL || level == NULL || model->initialize == NULL || model->components == NULL ||
        model->step == NULL || model->control == NULL || model->device_start == NULL ||
        model->device_update == NULL || model->device_step == NULL) {
        snprintf(why, size, "its kernel library is of another build");
        return 0;
    }
    const char *requested = getenv(UVWAVES_CPU_VARIABLE);
    char message[512] = "";
    int chosen = select(requested != NULL ? requested : "", message, sizeof(message));
    if (chosen < 0) {
        slave_log(slave, STATUS_ERROR, "uvwaves: %s", message);
        return -1;
    }
    if (chosen > 0) {
        snprintf(why, size, "no level of its kernel runs on this CPU");
        return 0;
    }
    Slot slots[] = {
        {"level", 0.0, level(), 0},
        {"how", 0.0,
         requested != NULL && requested[0] != '\0' ? UVWAVES_KERNEL_FORCED : UVWAVES_KERNEL_BEST,
         0},
        {"runner", 0.0, ", without Python", 0}};
    slave_render(message, sizeof(message), UVWAVES_KERNEL_CHOICE, slots, 3);
    slave_log(slave, STATUS_OK, "%s", message);
    return 1;
}

int compiled_open(Slave *slave, const char *token, char *why, size_t size)
{
    const char *python = getenv(UVWAVES_PYTHON_SLAVE_VARIABLE);
    const char *precompiled = getenv(UVWAVES_PRECOMPILED_VARIABLE);
    if (python != NULL && strcmp(python, "1") == 0) {
        snprintf(why, size, "%s=1 asks for it", UVWAVES_PYTHON_SLAVE_VARIABLE);
        return 0;
    }
    if (precompiled != NULL && strcmp(precompiled, "0") == 0) {
        snprintf(why, size, "%s=0 switches the precompiled kernel off",
                 UVWAVES_PRECOMPILED_VARIABLE);
        return 0;
    }
    Model *model = calloc(1, sizeof(Model));
    if (model == NULL) return -1;
    slave->model = model;
    int opened = read_model(slave, model, why, size) == 0 ? 1 : 0;
    if (opened && find_references(slave, model) != 0) {
        snprintf(why, size, "its variables are not those its kernel knows");
        opened = 0;
    }
    if (opened && token != NULL && token[0] != '\0' && strcmp(token, model->header.guid) != 0) {
        slave_log(slave, STATUS_ERROR,
                  "uvwaves: the host's GUID '%s' is not this FMU's ('%s'): its modelDescription "
                  "and its code come from different builds",
                  token, model->header.guid);
        opened = -1;
    }
    if (opened == 1) opened = open_library(slave, model, why, size);
    if (opened != 1) {
        release(slave);
        /* the Python backend lays the variables out again */
        free(slave->reals), free(slave->integers), free(slave->types);
        free(slave->causalities), free(slave->names), free(slave->name_buffer);
        slave->reals = NULL, slave->integers = NULL, slave->types = NULL;
        slave->causalities = NULL, slave->names = NULL, slave->name_buffer = NULL;
        return opened;
    }
    start_values(slave, model);
    slave->stateless = model->header.kind == UVWAVES_MODEL_LAW;
    slave->feedthrough = slave->stateless || model->header.kind == UVWAVES_MODEL_SENSORS;
    slave->backend = &COMPILED_BACKEND;
    return 1;
}
