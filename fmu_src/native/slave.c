/* One FMU instance over its backend: see slave.h. */
#include "slave.h"

#include "backends.h"
#include "slave_shared.h"

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char *copy_text(const char *text)
{
    size_t n = strlen(text) + 1;
    char *copy = malloc(n);
    if (copy != NULL) memcpy(copy, text, n);
    return copy;
}

int slave_allowed(Slave *slave, int allowed, const char *function)
{
    int exchange = slave->model_exchange;
    if ((allowed & (exchange ? ONLY_COSIMULATION : ONLY_EXCHANGE)) != 0) {
        slave_log(slave, STATUS_ERROR,
                  "uvwaves: %s is not allowed in state %s: it is a %s function and this is a %s "
                  "instance",
                  function, state_name(slave->state, slave->fmi),
                  exchange ? "co-simulation" : "Model Exchange",
                  exchange ? "Model Exchange" : "co-simulation");
        return 0;
    }
    if (slave->state & allowed) return 1;
    char where[160];
    state_names(allowed & (slave->model_exchange ? STATES_MODEL_EXCHANGE : STATES_COSIMULATION),
                slave->fmi, where, sizeof(where));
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

Slave *slave_new(int fmi, int model_exchange, const char *name, const char *resources,
                 const char *token, int visible, int logging_on, SlaveLogger logger, void *host)
{
    Slave *slave = calloc(1, sizeof(Slave));
    if (slave == NULL) return NULL;
    slave->fmi = fmi;
    slave->model_exchange = model_exchange;
    slave->name = copy_text(name != NULL ? name : "");
    slave->resources = copy_text(resources);
    slave->logger = logger;
    slave->host = host;
    slave->logging_on = logging_on;
    slave_enter_state(slave, STATE_INSTANTIATED, NULL);
    /* each backend in turn, told why those before could not run the slave */
    char why[SLAVE_MESSAGE] = "", before[SLAVE_MESSAGE] = "", first[SLAVE_MESSAGE] = "";
    OpenRequest request = {token, visible, before};
    int status = slave->name != NULL && slave->resources != NULL ? STATUS_DISCARD : STATUS_ERROR;
    size_t tried = 0;
    for (; status == STATUS_DISCARD && tried < N_SLAVE_BACKENDS; ++tried) {
        why[0] = '\0';
        status = SLAVE_BACKENDS[tried](slave, &request, why, sizeof(why));
        snprintf(before, sizeof(before), "%s", why);
        if (tried == 0) snprintf(first, sizeof(first), "%s", why); /* why not the compiled one */
    }
    if (status == STATUS_DISCARD) slave_log(slave, STATUS_ERROR, "uvwaves: %s", why);
    if (status == STATUS_OK && model_exchange && !slave->backend->has_model_exchange(slave)) {
        if (tried > 1) /* the compiled backend, the only one with it, could not run it */
            slave_log(slave, STATUS_ERROR,
                      "uvwaves: this FMU's Model Exchange interface needs its compiled kernel, "
                      "which cannot run here (%s); its co-simulation interface can",
                      first);
        else
            slave_log(slave, STATUS_ERROR, "uvwaves: this FMU has no Model Exchange interface");
        status = STATUS_ERROR;
    }
    if (status != STATUS_OK) {
        slave_free(slave);
        return NULL;
    }
    slave->dirty = 1;
    return slave;
}

void slave_free(Slave *slave)
{
    if (slave == NULL) return;
    if (slave->backend != NULL) slave->backend->free(slave);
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

int slave_setup_experiment(Slave *slave, double start, int stop_defined, double stop)
{
    slave->time = start;
    return slave->backend->setup_experiment(slave, start, stop_defined, stop);
}

int slave_enter_initialization(Slave *slave)
{
    int status = slave->backend->enter_initialization(slave);
    slave_enter_state(slave, STATE_INITIALIZATION, NULL);
    slave->dirty = 1;
    return status;
}

int slave_exit_initialization(Slave *slave)
{
    int status = slave->backend->exit_initialization(slave);
    if (status < STATUS_ERROR)
        slave_enter_state(slave, slave->model_exchange ? STATE_EVENT : STATE_STEP_COMPLETE, NULL);
    slave->dirty = 0;
    return status;
}

/* The step of a slave whose step only checks its inputs (a controller law). */
static int stateless_step(Slave *slave, double time, double step)
{
    int status = slave_refuse_step(slave, time, step);
    if (status == STATUS_OK) slave->time = time + step;
    return status;
}

int slave_do_step(Slave *slave, double time, double step)
{
    if (slave->stateless) return stateless_step(slave, time, step);
    int status = slave->backend->do_step(slave, time, step);
    if (status <= STATUS_WARNING) slave->time = time + step;
    return status;
}

int slave_terminate(Slave *slave)
{
    int status = slave->backend->terminate(slave);
    slave_enter_state(slave, STATE_TERMINATED, NULL);
    return status;
}

int slave_reset(Slave *slave)
{
    int status = slave->backend->reset(slave);
    if (status >= STATUS_ERROR)
        slave_enter_state(slave, STATE_ERROR, "a reset failed: see its Error message");
    else
        slave_enter_state(slave, STATE_INSTANTIATED, NULL);
    slave->dirty = 1;
    slave->time = 0.0;
    return status;
}

static const char *kind_name(char kind)
{
    return kind == UVWAVES_TYPE_REAL      ? "Real (Float64)"
           : kind == UVWAVES_TYPE_INTEGER ? "Integer (Int32)"
                                          : "?";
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
        if (type == kind || (kind == UVWAVES_TYPE_REAL && type == UVWAVES_TYPE_TIME)) continue;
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
                                   (slave->state == STATE_STEP_COMPLETE && slave->feedthrough) ||
                                   (slave->state & STATES_EXCHANGE) ||
                                   (slave->model_exchange && slave->state == STATE_TERMINATED));
    for (size_t i = 0; refresh && i < n; ++i) {
        if (slave->causalities[references[i]] == UVWAVES_CAUSALITY_OUTPUT) {
            status = slave->backend->refresh_outputs(slave);
            if (status > STATUS_WARNING) return status;
            slave->dirty = 0;
            break;
        }
    }
    /* the locals (the plant's derivatives) are made only when read */
    for (size_t i = 0; i < n; ++i) {
        if (slave->causalities[references[i]] == UVWAVES_CAUSALITY_LOCAL) {
            status = slave->backend->refresh_locals(slave);
            if (status > STATUS_WARNING) return status;
            break;
        }
    }
    for (size_t i = 0; i < n; ++i) {
        unsigned int vr = references[i];
        if (kind == UVWAVES_TYPE_REAL)
            ((double *)values)[i] =
                slave->types[vr] == UVWAVES_TYPE_TIME ? slave->time : slave->reals[vr];
        else
            ((int32_t *)values)[i] = slave->integers[vr];
    }
    return STATUS_OK;
}

int slave_set(Slave *slave, char kind, const unsigned int *references, size_t n, const void *values)
{
    int status = check_references(slave, kind, references, n, values, "set");
    if (status != STATUS_OK) return status;
    int initializing = slave->state == STATE_INSTANTIATED || slave->state == STATE_INITIALIZATION;
    int retuning = 0;
    for (size_t i = 0; i < n; ++i) {
        unsigned int vr = references[i];
        char causality = slave->causalities[vr];
        if (causality == UVWAVES_CAUSALITY_OUTPUT || causality == UVWAVES_CAUSALITY_INDEPENDENT ||
            causality == UVWAVES_CAUSALITY_LOCAL) {
            slave_log(slave, STATUS_ERROR, "uvwaves: set: variable '%s' is %s and cannot be set",
                      slave->names[vr],
                      causality == UVWAVES_CAUSALITY_OUTPUT  ? "an output"
                      : causality == UVWAVES_CAUSALITY_LOCAL ? "calculated (a local)"
                                                             : "the independent time");
            return STATUS_ERROR;
        }
        if (causality == UVWAVES_CAUSALITY_PARAMETER && !initializing) {
            slave_log(slave, STATUS_ERROR,
                      "uvwaves: set: parameter '%s' is fixed after "
                      "initialization (reset the FMU to change it)",
                      slave->names[vr]);
            return STATUS_ERROR;
        }
        retuning |= causality == UVWAVES_CAUSALITY_TUNABLE && !initializing;
    }
    /* the values before, to restore should a tunable parameter be refused */
    double *before = retuning ? malloc(n * sizeof(double)) : NULL;
    if (retuning && before == NULL) {
        slave_log(slave, STATUS_ERROR, "uvwaves: set: no memory for %zu values", n);
        return STATUS_ERROR;
    }
    for (size_t i = 0; i < n; ++i) {
        unsigned int vr = references[i];
        if (kind == UVWAVES_TYPE_REAL) {
            if (before != NULL) before[i] = slave->reals[vr];
            slave->reals[vr] = ((const double *)values)[i];
        } else {
            if (before != NULL) before[i] = (double)slave->integers[vr];
            slave->integers[vr] = ((const int32_t *)values)[i];
        }
    }
    if (n > 0) slave->dirty = 1;
    if (retuning) {
        status = slave->backend->retune(slave);
        if (status >= STATUS_ERROR)
            for (size_t i = n; i-- > 0;) { /* in reverse: a reference set twice gets its first */
                if (kind == UVWAVES_TYPE_REAL)
                    slave->reals[references[i]] = before[i];
                else
                    slave->integers[references[i]] = (int32_t)before[i];
            }
        free(before);
    }
    return status;
}

/* ---- Model Exchange ---- */

int slave_set_time(Slave *slave, double time)
{
    if (!isfinite(time)) {
        slave_log(slave, STATUS_ERROR, "uvwaves: setTime: time %g is not finite", time);
        return STATUS_ERROR;
    }
    slave->time = time;
    slave->dirty = 1;
    return STATUS_OK;
}

/* STATUS_OK when the host's array of ``n`` values is one of the 13 states. */
static int check_states(Slave *slave, const double *values, size_t n, const char *function)
{
    if (values == NULL) {
        slave_log(slave, STATUS_ERROR, "uvwaves: %s: the array is NULL", function);
        return STATUS_ERROR;
    }
    if (n != UVWAVES_STATE_SIZE) {
        slave_log(slave, STATUS_ERROR,
                  "uvwaves: %s: %zu values given; this FMU has %d continuous states", function, n,
                  UVWAVES_STATE_SIZE);
        return STATUS_ERROR;
    }
    return STATUS_OK;
}

int slave_continuous_states(Slave *slave, double *states, size_t n, int set)
{
    const char *function = set ? "setContinuousStates" : "getContinuousStates";
    if (check_states(slave, states, n, function) != STATUS_OK) return STATUS_ERROR;
    if (set) {
        for (size_t i = 0; i < n; ++i)
            if (!isfinite(states[i])) {
                slave_log(slave, STATUS_ERROR,
                          "uvwaves: setContinuousStates: state %zu (%s) = %g is not finite", i,
                          UVWAVES_STATE_NAMES[i], states[i]);
                return STATUS_ERROR;
            }
        slave->dirty = 1;
    }
    return slave->backend->continuous_states(slave, states, set);
}

int slave_derivatives(Slave *slave, double *derivatives, size_t n)
{
    if (check_states(slave, derivatives, n, "getDerivatives") != STATUS_OK) return STATUS_ERROR;
    return slave->backend->derivatives(slave, derivatives);
}

int slave_nominals(Slave *slave, double *nominals, size_t n)
{
    if (check_states(slave, nominals, n, "getNominalsOfContinuousStates") != STATUS_OK)
        return STATUS_ERROR;
    memcpy(nominals, UVWAVES_STATE_NOMINALS, sizeof(UVWAVES_STATE_NOMINALS));
    return STATUS_OK;
}

int slave_completed_integrator_step(Slave *slave, int *stop)
{
    *stop = 0;
    int status = slave->backend->integrator_step(slave, stop);
    if (status <= STATUS_WARNING) slave->dirty = 0; /* the outputs are those of this state */
    return status;
}

int slave_enter_mode(Slave *slave, int state)
{
    slave_enter_state(slave, state, NULL);
    return STATUS_OK;
}

/* The index of variable ``vr`` in ``names`` (the 13 states' or derivatives'), or -1. */
static int state_index(const Slave *slave, unsigned int vr, const char *const *names)
{
    for (int i = 0; i < UVWAVES_STATE_SIZE; ++i)
        if (strcmp(slave->names[vr], names[i]) == 0) return i;
    return -1;
}

/* The unknowns' values (a derivative's from ``rate``, an output's read) into ``values``. */
static int unknown_values(Slave *slave, const unsigned int *unknowns, size_t n, const double *rate,
                          double *values)
{
    for (size_t i = 0; i < n; ++i) {
        int k = state_index(slave, unknowns[i], UVWAVES_DERIVATIVE_NAMES);
        if (k >= 0)
            values[i] = rate[k];
        else if (slave_get(slave, UVWAVES_TYPE_REAL, &unknowns[i], 1, &values[i]) > STATUS_WARNING)
            return STATUS_ERROR;
    }
    return STATUS_OK;
}

/* A forward difference along the seed: the knowns moved by h times it, with
 * h = sqrt(DBL_EPSILON) max(1, |largest known|) / |largest seed entry|, the
 * unknowns' change over h (about 1e-8 of their scale: half of a double's
 * digits). The state and the inputs are set back afterwards. */
int slave_directional_derivative(Slave *slave, const unsigned int *unknowns, size_t n_unknowns,
                                 const unsigned int *knowns, size_t n_knowns, const double *seed,
                                 double *sensitivity)
{
    const char *function = "getDirectionalDerivative";
    if (!slave->model_exchange) {
        slave_log(slave, STATUS_ERROR,
                  "uvwaves: %s is not supported by this FMU in co-simulation (its Model Exchange "
                  "interface has it)",
                  function);
        return STATUS_ERROR;
    }
    if ((n_unknowns > 0 && (unknowns == NULL || sensitivity == NULL)) ||
        (n_knowns > 0 && (knowns == NULL || seed == NULL))) {
        slave_log(slave, STATUS_ERROR, "uvwaves: %s: an array is NULL", function);
        return STATUS_ERROR;
    }
    for (size_t i = 0; i < n_unknowns + n_knowns; ++i) {
        int unknown = i < n_unknowns;
        unsigned int vr = unknown ? unknowns[i] : knowns[i - n_unknowns];
        int fits = vr < (unsigned int)slave->n &&
                   (unknown ? state_index(slave, vr, UVWAVES_DERIVATIVE_NAMES) >= 0 ||
                                  slave->causalities[vr] == UVWAVES_CAUSALITY_OUTPUT
                            : state_index(slave, vr, UVWAVES_STATE_NAMES) >= 0 ||
                                  slave->causalities[vr] == UVWAVES_CAUSALITY_INPUT);
        if (!fits) {
            slave_log(slave, STATUS_ERROR, "uvwaves: %s: value reference %u is not %s of this FMU",
                      function, vr,
                      unknown ? "a state's derivative or an output"
                              : "a continuous state or an input");
            return STATUS_ERROR;
        }
    }
    double x[UVWAVES_STATE_SIZE], moved[UVWAVES_STATE_SIZE], rate[UVWAVES_STATE_SIZE];
    double *before = malloc((n_unknowns + 1) * sizeof(double));
    double *inputs = malloc((n_knowns + 1) * sizeof(double));
    int status = before == NULL || inputs == NULL ? STATUS_ERROR : STATUS_OK;
    if (status == STATUS_OK) status = slave->backend->continuous_states(slave, x, 0);
    if (status == STATUS_OK) status = slave->backend->derivatives(slave, rate);
    if (status == STATUS_OK) status = unknown_values(slave, unknowns, n_unknowns, rate, before);
    double scale = 1.0, largest = 0.0;
    for (size_t j = 0; status == STATUS_OK && j < n_knowns; ++j) {
        int k = state_index(slave, knowns[j], UVWAVES_STATE_NAMES);
        inputs[j] = slave->reals[knowns[j]];
        scale = fmax(scale, fabs(k >= 0 ? x[k] : inputs[j]));
        largest = fmax(largest, fabs(seed[j]));
    }
    if (status == STATUS_OK && !(largest > 0.0 && isfinite(largest))) {
        for (size_t i = 0; i < n_unknowns; ++i) sensitivity[i] = largest == 0.0 ? 0.0 : NAN;
    } else if (status == STATUS_OK) {
        double h = sqrt(DBL_EPSILON) * scale / largest;
        memcpy(moved, x, sizeof(x));
        for (size_t j = 0; j < n_knowns; ++j) {
            int k = state_index(slave, knowns[j], UVWAVES_STATE_NAMES);
            if (k >= 0)
                moved[k] += h * seed[j];
            else
                slave->reals[knowns[j]] += h * seed[j];
        }
        slave->dirty = 1;
        status = slave->backend->continuous_states(slave, moved, 1);
        if (status == STATUS_OK) status = slave->backend->derivatives(slave, rate);
        if (status == STATUS_OK)
            status = unknown_values(slave, unknowns, n_unknowns, rate, sensitivity);
        for (size_t i = 0; status == STATUS_OK && i < n_unknowns; ++i)
            sensitivity[i] = (sensitivity[i] - before[i]) / h;
        for (size_t j = n_knowns; j-- > 0;) /* in reverse: a known given twice gets its first */
            if (state_index(slave, knowns[j], UVWAVES_STATE_NAMES) < 0)
                slave->reals[knowns[j]] = inputs[j];
        slave->backend->continuous_states(slave, x, 1);
        slave->dirty = 1;
    }
    if (before == NULL || inputs == NULL)
        slave_log(slave, STATUS_ERROR, "uvwaves: %s: no memory", function);
    free(before);
    free(inputs);
    return status;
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
    void *taken = NULL;
    int status = slave->backend->get_state(slave, &taken);
    if (status > STATUS_WARNING) return status;
    if (*state != NULL) slave_free_state(slave, state);
    *state = taken;
    return status;
}

int slave_set_state(Slave *slave, void *state)
{
    if (require(slave, state, "setFMUState: the state") != STATUS_OK) return STATUS_ERROR;
    int status = slave->backend->set_state(slave, state);
    if (status > STATUS_WARNING)
        slave_enter_state(slave, STATE_ERROR, "setting an FMU state failed: see its Error message");
    slave->dirty = 1; /* the outputs follow the restored values where they must */
    return status;
}

int slave_free_state(Slave *slave, void **state)
{
    if (state != NULL && *state != NULL) {
        slave->backend->free_state(slave, *state);
        *state = NULL;
    }
    return STATUS_OK;
}

int slave_serialized_size(Slave *slave, void *state, size_t *size)
{
    if (require(slave, size, "serializedFMUStateSize: the pointer to the size") != STATUS_OK ||
        require(slave, state, "serialize: the state") != STATUS_OK)
        return STATUS_ERROR;
    return slave->backend->serialized_size(slave, state, size);
}

int slave_serialize(Slave *slave, void *state, char *buffer, size_t size)
{
    if (require(slave, buffer, "serializeFMUState: the buffer") != STATUS_OK ||
        require(slave, state, "serialize: the state") != STATUS_OK)
        return STATUS_ERROR;
    return slave->backend->serialize(slave, state, buffer, size);
}

int slave_deserialize(Slave *slave, const char *buffer, size_t size, void **state)
{
    if (require(slave, buffer, "deserializeFMUState: the buffer") != STATUS_OK ||
        require(slave, state, "deserializeFMUState: the pointer to the state") != STATUS_OK)
        return STATUS_ERROR;
    return slave->backend->deserialize(slave, buffer, size, state);
}
