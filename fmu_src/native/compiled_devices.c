/* The compiled backend's law (a controller, stateless, its outputs following
 * its inputs at once), devices (the sensors, the actuators: a state and a
 * generator stepped by the kernel's entries of the Sensors' shape) and the
 * empty FMU (no model: the benchmarks' floor). See compiled.h. */
#include <stdlib.h>

#include "compiled.h"

/* The inputs, then the outputs, as the kernel reads and writes them; the
 * parameters' buffer. */
static int find_references(Slave *slave, Model *model)
{
    int k = 0;
    for (int pass = 0; pass < 2; ++pass) /* the inputs, then the outputs */
        for (int vr = 0; vr < slave->n; ++vr)
            if (slave->causalities[vr] ==
                (pass == 0 ? UVWAVES_CAUSALITY_INPUT : UVWAVES_CAUSALITY_OUTPUT)) {
                if (k == UVWAVES_MAX_REFERENCES) return STATUS_ERROR;
                model->references[k++] = vr;
                if (pass == 0) model->n_inputs = k;
            }
    model->gains = calloc((size_t)slave->n, sizeof(double));
    const KindOps *ops = model->ops;
    int inputs_known = ops->n_inputs < 0 || model->n_inputs == ops->n_inputs;
    return model->gains != NULL && inputs_known && k == model->n_inputs + ops->n_outputs
               ? STATUS_OK
               : STATUS_ERROR;
}

/* The gains: the parameters, in order. */
static void read_gains(Slave *slave, Model *model)
{
    model->n_gains = 0;
    for (int vr = 0; vr < slave->n; ++vr)
        if (slave->causalities[vr] == UVWAVES_CAUSALITY_PARAMETER ||
            slave->causalities[vr] == UVWAVES_CAUSALITY_TUNABLE)
            model->gains[model->n_gains++] = model_value(slave, vr);
}

/* A law's compiled law over its gains. */
static void describe_law(Slave *slave, Model *model)
{
    read_gains(slave, model);
    model->fast.law = (LawDescriptor){.function = model->control,
                                      .law = model->header.law,
                                      .gains = model->gains,
                                      .n_gains = model->n_gains,
                                      .references = model->references,
                                      .n_inputs = model->n_inputs};
}

static int initialize_law(Slave *slave, Model *model, char *message, size_t size)
{
    (void)message, (void)size;
    describe_law(slave, model);
    return fast_path_outputs(&model->fast, slave);
}

static int retune_law(Slave *slave, Model *model)
{
    read_gains(slave, model);
    return fast_path_outputs(&model->fast, slave);
}

static int refresh_law(Slave *slave, Model *model)
{
    return fast_path_outputs(&model->fast, slave);
}

/* A law's step only checks its inputs (slave.c, for a stateless slave). */
static int step_law(Slave *slave, Model *model, double time, double step)
{
    (void)model;
    return slave_refuse_step(slave, time, step);
}

static size_t no_arrays(Model *model, int64_t n_waves, double **arrays, size_t *lengths)
{
    (void)model, (void)n_waves, (void)arrays, (void)lengths;
    return 0;
}

static int no_reserve(Model *model, int64_t n_waves)
{
    (void)model, (void)n_waves;
    return STATUS_OK;
}

const KindOps LAW_OPS = {
    .device = NULL,
    .device_size = 0,
    .n_inputs = -1,
    .n_outputs = 3,
    .stateless = 1,
    .feedthrough = 1,
    .find_references = find_references,
    .initialize = initialize_law,
    .refresh_outputs = refresh_law,
    .retune = retune_law,
    .do_step = step_law,
    .state_arrays = no_arrays,
    .reserve = no_reserve,
    .describe = describe_law,
};

/* ---- the devices ---- */

static void describe_device(Slave *slave, Model *model)
{
    read_gains(slave, model);
}

static int initialize_device(Slave *slave, Model *model, char *message, size_t size)
{
    (void)message, (void)size;
    read_gains(slave, model);
    model->device_start(model->start_time, model->gains, model->n_gains, model->device,
                        model->generator, slave->reals, slave->n, model->references);
    return STATUS_OK;
}

/* The outputs of the device's state and the inputs just set. */
static int refresh_device(Slave *slave, Model *model)
{
    model->device_update(model->gains, model->n_gains, model->device, model->generator,
                         slave->reals, slave->n, model->references);
    return STATUS_OK;
}

/* A device's step: a step size or an input it refuses is a Discard. */
static int step_device(Slave *slave, Model *model, double time, double step)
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

/* Its state and its generator (whose words travel as bytes, like the doubles). */
static size_t device_arrays(Model *model, int64_t n_waves, double **arrays, size_t *lengths)
{
    (void)n_waves;
    arrays[0] = model->device, lengths[0] = (size_t)model->ops->device_size;
    arrays[1] = (double *)model->generator, lengths[1] = UVWAVES_GENERATOR_WORDS;
    return 2;
}

#define DEVICE_OPS(entries, size, inputs, outputs, follows)                                        \
    {                                                                                              \
        .device = entries, .device_size = size, .n_inputs = inputs, .n_outputs = outputs,          \
        .stateless = 0, .feedthrough = follows, .find_references = find_references,                \
        .initialize = initialize_device, .refresh_outputs = refresh_device,                        \
        .do_step = step_device, .state_arrays = device_arrays, .reserve = no_reserve,              \
        .describe = describe_device,                                                               \
    }

/* The sensors' measurements follow their inputs at once; the actuators'
 * outputs are their state's. */
const KindOps SENSORS_OPS =
    DEVICE_OPS("sensors", UVWAVES_SENSORS_SIZE, UVWAVES_SENSED, UVWAVES_MEASURED, 1);
const KindOps ACTUATORS_OPS =
    DEVICE_OPS("actuators", UVWAVES_ACTUATORS_SIZE, UVWAVES_ACTUATED, UVWAVES_ACTUATOR_OUTPUTS, 0);

/* ---- the empty FMU (the benchmarks' floor) ---- */

static int find_no_references(Slave *slave, Model *model)
{
    (void)slave, (void)model;
    return STATUS_OK;
}

/* Its outputs are 0 from initialization on. */
static int initialize_empty(Slave *slave, Model *model, char *message, size_t size)
{
    (void)model, (void)message, (void)size;
    for (int vr = 0; vr < slave->n; ++vr)
        if (slave->causalities[vr] == UVWAVES_CAUSALITY_OUTPUT) slave->reals[vr] = 0.0;
    return STATUS_OK;
}

static int keep_outputs(Slave *slave, Model *model)
{
    (void)slave, (void)model;
    return STATUS_OK;
}

static void describe_nothing(Slave *slave, Model *model)
{
    (void)slave, (void)model;
}

/* Stateless: its step only checks the inputs (slave.c), as a law's. */
const KindOps EMPTY_OPS = {
    .device = NULL,
    .device_size = 0,
    .n_inputs = -1,
    .n_outputs = -1,
    .stateless = 1,
    .feedthrough = 0,
    .find_references = find_no_references,
    .initialize = initialize_empty,
    .refresh_outputs = keep_outputs,
    .retune = keep_outputs,
    .do_step = step_law,
    .state_arrays = no_arrays,
    .reserve = no_reserve,
    .describe = describe_nothing,
};
