/* The compiled backend's plant: its initialization by the kernel (the
 * paper's ellipsoid from its parameters, or a vehicle file's vehicle, its
 * table, tuned by them), its step by the fast path and the words of a refused
 * step, abi's templates filled as the Python slave fills them. See compiled.h. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "compiled.h"

/* The step's and every PLANT field's value references, from the names (a
 * vehicle file's plant has no ellipsoid dimensions: -1). */
static int find_references(Slave *slave, Model *model)
{
    for (int i = 0; i < UVWAVES_STEP_REFERENCES; ++i)
        if ((model->references[i] = model_find_variable(slave, UVWAVES_STEP_NAMES[i])) < 0)
            return STATUS_ERROR;
    for (int i = 0; i < UVWAVES_PLANT_SIZE; ++i) {
        model->plant_references[i] = model_find_variable(slave, UVWAVES_PLANT_NAMES[i]);
        int absent = model->header.n_table > 0 && UVWAVES_PLANT_HULL[i];
        if (model->plant_references[i] < 0 && !absent) return STATUS_ERROR;
    }
    for (int i = 0; i < UVWAVES_STATE_SIZE; ++i)
        if ((model->state_references[i] = model_find_variable(slave, UVWAVES_STATE_NAMES[i])) < 0 ||
            (model->derivative_references[i] =
                 model_find_variable(slave, UVWAVES_DERIVATIVE_NAMES[i])) < 0)
            return STATUS_ERROR;
    model->max_step = model_find_variable(slave, "max_step");
    model->water_depth = model_find_variable(slave, "water_depth");
    return model->max_step >= 0 && model->water_depth >= 0 ? STATUS_OK : STATUS_ERROR;
}

/* The plant's arrays for ``capacity`` components, at least one (kept when large enough). */
static int reserve(Model *model, int64_t capacity)
{
    if (capacity < 1) capacity = 1;
    if (capacity <= model->capacity && model->waves != NULL) return STATUS_OK;
    double **arrays[] = {&model->waves,       &model->coefficients, &model->phases,
                         &model->next_phases, &model->work,         &model->initialize_work};
    size_t sizes[] = {UVWAVES_WAVE_ROWS, UVWAVES_WEIGHT_ROWS, 4, 4, 4, 0};
    for (size_t i = 0; i < sizeof(sizes) / sizeof(*sizes); ++i) {
        free(*arrays[i]);
        size_t n = i == 5 ? (size_t)UVWAVES_INITIALIZE_WORK(capacity) : sizes[i] * capacity;
        *arrays[i] = calloc(n, sizeof(double));
        if (*arrays[i] == NULL) {
            model->capacity = 0;
            return STATUS_ERROR;
        }
    }
    model->capacity = capacity;
    return STATUS_OK;
}

/* The plant's compiled step over this model's arrays. */
static void describe(Slave *slave, Model *model)
{
    model->fast.step = (StepDescriptor){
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

/* The plant's initialization by the kernel, from its parameters (checked). */
static int initialize(Slave *slave, Model *model, char *message, size_t size)
{
    for (int i = 0; i < UVWAVES_PLANT_SIZE; ++i)
        model->parameters[i] =
            model->plant_references[i] < 0 ? NAN : model_value(slave, model->plant_references[i]);
    /* the step reads the fin inputs the fin_input parameter names (checked: 0 or 1) */
    const char *const *fins =
        UVWAVES_FIN_INPUT_NAMES[(int)model->parameters[UVWAVES_PLANT_FIN_INPUT]];
    for (int i = 0; i < 2; ++i)
        if ((model->references[1 + i] = model_find_variable(slave, fins[i])) < 0) {
            snprintf(message, size, "the plant has no input '%s'", fins[i]);
            return STATUS_ERROR;
        }
    int64_t n = model->components(model->parameters);
    if (n < 0 || reserve(model, n) != STATUS_OK) {
        snprintf(message, size, "no memory for %lld wave components", (long long)n);
        return STATUS_ERROR;
    }
    int64_t outcome =
        model->initialize(model->start_time, model->parameters, model->table, model->header.n_table,
                          model->state, slave->reals, slave->n, model->references, model->model,
                          model->waves, model->capacity, model->coefficients, model->flow,
                          model->phases, model->initialize_work, model->generator, model->report);
    if (outcome == UVWAVES_INIT_OK) {
        model->n_waves = (int64_t)model->report[UVWAVES_INITIALIZED_N_WAVES];
        model->clock = model->start_time;
        describe(slave, model);
        return STATUS_OK;
    }
    if (outcome < 0 || outcome >= (int64_t)(sizeof(UVWAVES_INIT_MESSAGES) / sizeof(char *))) {
        snprintf(message, size, "the kernel's initialization failed (outcome %lld)",
                 (long long)outcome);
        return STATUS_ERROR;
    }
    /* the message names parameters and what the kernel reported */
    Slot *slots = calloc((size_t)slave->n + UVWAVES_INITIALIZED_SIZE, sizeof(Slot));
    if (slots == NULL) {
        snprintf(message, size, "no memory");
        return STATUS_ERROR;
    }
    size_t k = 0;
    for (int vr = 0; vr < slave->n; ++vr)
        if (slave->causalities[vr] == UVWAVES_CAUSALITY_PARAMETER)
            slots[k++] = (Slot){slave->names[vr], model_value(slave, vr), NULL,
                                slave->types[vr] == UVWAVES_TYPE_INTEGER};
    for (int i = 0; i < UVWAVES_INITIALIZED_SIZE; ++i)
        slots[k++] = (Slot){UVWAVES_INITIALIZED_NAMES[i], model->report[i], NULL, 0};
    slave_render(message, size, UVWAVES_INIT_MESSAGES[outcome], slots, k);
    free(slots);
    return STATUS_ERROR;
}

/* The slots of a refused state's words (abi's _REFUSALS) after ``count``
 * of the caller's, from the scratch the kernel left (the refused state,
 * outputs and immersion); ``listing`` the inputs not finite. Returns the
 * number of slots. */
static size_t refusal_slots(Slave *slave, Model *model, Slot *slots, size_t count, char *listing,
                            size_t size)
{
    const double *refused = model->scratch + UVWAVES_SCRATCH_STATE;
    listing[0] = '\0';
    slave_bad_inputs(slave, listing, size);
    Slot shared[] = {
        {"x", refused[0], NULL, 0},
        {"y", refused[1], NULL, 0},
        {"listing", 0.0, listing, 0},
        {"height", -model->scratch[UVWAVES_SCRATCH_OUTPUTS + UVWAVES_IMMERSION], NULL, 0},
        {"bottom", model->scratch[UVWAVES_SCRATCH_BOTTOM], NULL, 0},
        {"water_depth", slave->reals[model->water_depth], NULL, 0},
        {"range", UVWAVES_POSITION_RANGE, NULL, 0},
    };
    memcpy(slots + count, shared, sizeof(shared));
    return count + sizeof(shared) / sizeof(*shared);
}

/* A step by the compiled step; one it refused (or could not take) is a
 * Discard with its message, for good but for a step size not > 0. */
static int do_step(Slave *slave, Model *model, double time, double step)
{
    if (fast_path_step(&model->fast, slave, time, step) == STATUS_OK) return STATUS_OK;
    char listing[SLAVE_MESSAGE], text[SLAVE_MESSAGE];
    double substeps = ceil(step / slave->reals[model->max_step] - 1e-9);
    Slot slots[16] = {
        {"t", time, NULL, 0},
        {"t_end", time + step, NULL, 0},
        {"step", step, NULL, 0},
        {"substeps", substeps < 1.0 ? 1.0 : substeps, NULL, 1},
        {"max_step", slave->reals[model->max_step], NULL, 0},
        {"max_substeps", (double)UVWAVES_MAX_SUBSTEPS, NULL, 1},
    };
    size_t n = refusal_slots(slave, model, slots, 6, listing, sizeof(listing));
    if (!(step > 0.0) || !isfinite(step)) { /* another step size may do: not for good */
        slave_render(text, sizeof(text), UVWAVES_STEP_SIZE_MESSAGE, slots, n);
        slave_log(slave, STATUS_DISCARD, "%s", text);
        return STATUS_DISCARD;
    }
    int64_t outcome = model->fast.outcome;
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

/* The arrays an FMU state holds: the state, the packed vehicle, the flow, the
 * wave components for ``n_waves``, their weights and phases. */
static size_t state_arrays(Model *model, int64_t n_waves, double **arrays, size_t *lengths)
{
    double *all[] = {model->state, model->model,        model->flow,
                     model->waves, model->coefficients, model->phases};
    size_t sizes[] = {UVWAVES_STATE_SIZE,
                      UVWAVES_MODEL_SIZE,
                      UVWAVES_FLOW_SIZE,
                      (size_t)(UVWAVES_WAVE_ROWS * n_waves),
                      (size_t)(UVWAVES_WEIGHT_ROWS * n_waves),
                      (size_t)(4 * n_waves)};
    for (size_t i = 0; i < 6; ++i) arrays[i] = all[i], lengths[i] = sizes[i];
    return 6;
}

/* The words of a state a step could not end at (CONTINUOUS_MESSAGES), from
 * the scratch the kernel left: the normalized state, outputs and immersion. */
static void render_refusal(Slave *slave, Model *model, int64_t outcome, char *text, size_t size)
{
    char listing[SLAVE_MESSAGE];
    Slot slots[8] = {{"t", slave->time, NULL, 0}};
    size_t n = refusal_slots(slave, model, slots, 1, listing, sizeof(listing));
    if (outcome > 0 && outcome < (int64_t)(sizeof(UVWAVES_CONTINUOUS_MESSAGES) / sizeof(char *)))
        slave_render(text, size, UVWAVES_CONTINUOUS_MESSAGES[outcome], slots, n);
    else
        snprintf(text, size, "at t = %g s the kernel failed (outcome %lld)", slave->time,
                 (long long)outcome);
}

/* The outputs at the Model Exchange host's time and state (the kernel's
 * "observe"), and the outcome a step ending there would have. */
static int64_t observe(Slave *slave, Model *model)
{
    return model->observe(slave->time, model->state, slave->reals, slave->n, model->references,
                          model->scratch, model->model, model->waves, model->n_waves,
                          model->coefficients, model->flow, model->phases, model->work);
}

/* Once stepping a plant's outputs follow its state alone: nothing to do in
 * co-simulation; under Model Exchange they follow the time and states set. */
static int refresh_outputs(Slave *slave, Model *model)
{
    if (!(slave->state & STATES_EXCHANGE)) return STATUS_OK;
    int64_t outcome = observe(slave, model);
    if (outcome != UVWAVES_STEP_NOT_FINITE) return STATUS_OK; /* a refusal waits for the step */
    char text[SLAVE_MESSAGE];
    render_refusal(slave, model, outcome, text, sizeof(text));
    slave_log(slave, STATUS_DISCARD, "uvwaves: getReal: %s", text);
    return STATUS_DISCARD;
}

/* The state derivative at the present time and state into ``out`` (the
 * kernel's "derivative": the quaternion's pulled to the unit sphere); its outcome. */
static int64_t derivative(Slave *slave, Model *model, double *out)
{
    double unit[UVWAVES_STATE_SIZE];
    return model->derivative(slave->time, model->state, slave->reals, slave->n, model->references,
                             unit, out, model->model, model->waves, model->n_waves,
                             model->coefficients, model->flow, model->phases, model->work);
}

/* A Model Exchange host's derivatives: refused with why where there are none. */
static int derivatives(Slave *slave, Model *model, double *out)
{
    int64_t outcome = derivative(slave, model, out);
    if (outcome == UVWAVES_STEP_OK) return STATUS_OK;
    char text[SLAVE_MESSAGE];
    memcpy(model->scratch + UVWAVES_SCRATCH_STATE, model->state, sizeof(model->state));
    render_refusal(slave, model, outcome, text, sizeof(text));
    /* a non-finite input is the host's error; a state with no derivative one
     * the integrator may step back from */
    int status = outcome == UVWAVES_STEP_BAD_INPUT ? STATUS_ERROR : STATUS_DISCARD;
    slave_log(slave, status, "uvwaves: getDerivatives: %s", text);
    return status;
}

/* The quaternion and the derivatives' variables at the present state: NaN
 * derivatives where there are none (a co-simulation host may read them before
 * it sets the inputs; a step refuses a NaN input, a read does not). */
static int refresh_locals(Slave *slave, Model *model)
{
    double rate[UVWAVES_STATE_SIZE];
    int defined = derivative(slave, model, rate) == UVWAVES_STEP_OK;
    for (int i = 0; i < UVWAVES_STATE_SIZE; ++i) {
        slave->reals[model->state_references[i]] = model->state[i];
        slave->reals[model->derivative_references[i]] = defined ? rate[i] : NAN;
    }
    return STATUS_OK;
}

static int continuous_states(Slave *slave, Model *model, double *states, int set)
{
    (void)slave;
    if (set)
        memcpy(model->state, states, sizeof(model->state));
    else
        memcpy(states, model->state, sizeof(model->state));
    return STATUS_OK;
}

/* A completed integrator step at a state a co-simulation step could not end
 * at (out of the water, on the bottom, out of range, not finite) tells the
 * host to stop, with the co-simulation's reason, as a Warning. */
static int integrator_step(Slave *slave, Model *model, int *stop)
{
    int64_t outcome = observe(slave, model);
    if (outcome == UVWAVES_STEP_OK) return STATUS_OK;
    char text[SLAVE_MESSAGE];
    render_refusal(slave, model, outcome, text, sizeof(text));
    slave_log(slave, STATUS_WARNING, "uvwaves: completedIntegratorStep: %s", text);
    *stop = 1;
    return STATUS_WARNING;
}

const KindOps PLANT_OPS = {
    .device = NULL,
    .device_size = 0,
    .n_inputs = -1,
    .n_outputs = -1,
    .stateless = 0,
    .feedthrough = 0,
    .find_references = find_references,
    .initialize = initialize,
    .refresh_outputs = refresh_outputs,
    .do_step = do_step,
    .state_arrays = state_arrays,
    .reserve = reserve,
    .describe = describe,
    .refresh_locals = refresh_locals,
    .continuous_states = continuous_states,
    .derivatives = derivatives,
    .integrator_step = integrator_step,
};
