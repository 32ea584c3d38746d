/* The compiled backend's model: an FMU run by its kernel library alone, with
 * no Python in the process (compiled.c), one table of operations per kind of
 * FMU (the plant: compiled_plant.c; a law, the devices, the sensors and
 * the actuators, and the empty FMU: compiled_devices.c) and the model file they are read from
 * (compiled_model.c).
 *
 * Every function returns an FMI status; where it writes a ``message``, the
 * caller logs it (once).
 */
#ifndef UVWAVES_COMPILED_H
#define UVWAVES_COMPILED_H

#include "fast_path.h"
#include "slave_shared.h"

/* the longest state of a device (an FMU of the Sensors entries' shape) */
#define DEVICE_SIZE                                                                                \
    (UVWAVES_SENSORS_SIZE > UVWAVES_ACTUATORS_SIZE ? UVWAVES_SENSORS_SIZE : UVWAVES_ACTUATORS_SIZE)

typedef struct Model Model;

/* What one kind of FMU does (the model file's header.kind). */
typedef struct {
    const char *device;  /* a device's entries' name ("sensors": uvwaves_sensors_*), or NULL */
    int64_t device_size; /* its state's length */
    int64_t n_inputs;    /* how many inputs and outputs it has (-1: any number) */
    int64_t n_outputs;
    int stateless;   /* a step only checks the inputs (a law) */
    int feedthrough; /* the outputs follow the inputs at once */
    /* the value references the kernel reads, from the variables' names */
    int (*find_references)(Slave *slave, Model *model);
    /* from the parameters checked: the kernel's arrays, the first outputs */
    int (*initialize)(Slave *slave, Model *model, char *message, size_t size);
    /* the outputs once stepping, after inputs were set */
    int (*refresh_outputs)(Slave *slave, Model *model);
    /* after tunable parameters were set while stepping, checked (NULL: it has none) */
    int (*retune)(Slave *slave, Model *model);
    int (*do_step)(Slave *slave, Model *model, double time, double step);
    /* the arrays its FMU state holds beyond the values (``n_waves`` the plant's), their number */
    size_t (*state_arrays)(Model *model, int64_t n_waves, double **arrays, size_t *lengths);
    /* after an FMU state was set: its arrays for ``n_waves`` (reserve) */
    int (*reserve)(Model *model, int64_t n_waves);
    /* the fast path over the arrays (after initialization or a state set) */
    void (*describe)(Slave *slave, Model *model);
    /* the local variables at the present state (NULL: it has none) */
    int (*refresh_locals)(Slave *slave, Model *model);
    /* Model Exchange (NULL: the kind has none; see Backend) */
    int (*continuous_states)(Slave *slave, Model *model, double *states, int set);
    int (*derivatives)(Slave *slave, Model *model, double *derivatives);
    int (*integrator_step)(Slave *slave, Model *model, int *stop);
} KindOps;

extern const KindOps PLANT_OPS, LAW_OPS, SENSORS_OPS, ACTUATORS_OPS, EMPTY_OPS;

struct Model {
    const KindOps *ops;
    void *library;
    InitializeEntry initialize;
    ComponentsEntry components;
    StepEntry step;
    ControlEntry control;
    DerivativeEntry derivative; /* the plant's, for Model Exchange */
    ObserveEntry observe;
    /* a device's (the sensors' or the actuators': the same arguments) */
    Sensors_startEntry device_start;
    Sensors_updateEntry device_update;
    Sensors_stepEntry device_step;
    ModelRecord header;
    AllowedRecord *allowed;
    double *start_reals;
    int32_t *start_integers;
    int64_t references[UVWAVES_MAX_REFERENCES]; /* the plant's step's, or the inputs then the
                                                   outputs */
    int64_t n_inputs, n_gains;
    int64_t plant_references[UVWAVES_PLANT_SIZE]; /* each PLANT field's value reference */
    /* the plant's states' and their derivatives' value references (abi.STATE_VARIABLES) */
    int64_t state_references[UVWAVES_STATE_SIZE], derivative_references[UVWAVES_STATE_SIZE];
    int max_step, water_depth; /* value references */
    double start_time;
    int initialized;
    FastPath fast;
    /* the plant's arrays, for ``capacity`` wave components */
    int64_t capacity, n_waves;
    double *waves, *coefficients, *phases, *next_phases, *work, *initialize_work;
    double parameters[UVWAVES_PLANT_SIZE], report[UVWAVES_INITIALIZED_SIZE];
    double state[UVWAVES_STATE_SIZE], model[UVWAVES_MODEL_SIZE], flow[UVWAVES_FLOW_SIZE];
    double scratch[UVWAVES_SCRATCH_SIZE], clock;
    uint64_t generator[UVWAVES_GENERATOR_WORDS]; /* a device's: part of its state */
    double device[DEVICE_SIZE];                  /* a device's state */
    double *gains; /* a law's or a device's: the parameters, in order */
    double *table; /* a vehicle file's plant's: its vehicle (header.n_table values) */
};

/* ---- the model file (compiled_model.c) ---- */

/* The model file's records into ``model`` and the slave's layout:
 * STATUS_OK, or STATUS_DISCARD with ``why`` (the FMU has none, or another
 * build's). */
int model_read(Slave *slave, Model *model, char *why, size_t size);

/* The value reference of the variable ``name``, or -1. */
int model_find_variable(const Slave *slave, const char *name);

/* A variable's value as a double, whatever its type. */
double model_value(const Slave *slave, int64_t vr);

/* The start values into the slave's buffers. */
void model_start_values(Slave *slave, const Model *model);

/* The parameters' checks (the model file's, in order): STATUS_OK when all
 * pass, else STATUS_ERROR with the first refusal's message. */
int model_check_parameters(Slave *slave, const Model *model, char *message, size_t size);

#endif
