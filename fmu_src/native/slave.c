/* One FMU instance over its backend: see slave.h. */
#include "slave.h"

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

void slave_log(Slave *slave, int status, const char *format, ...)
{
    char text[SLAVE_MESSAGE], escaped[2 * SLAVE_MESSAGE];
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

void slave_enter_state(Slave *slave, int state, const char *cause)
{
    slave->state = state;
    snprintf(slave->cause, sizeof(slave->cause), "%s", cause != NULL ? cause : "");
}

int slave_allocate(Slave *slave, int n)
{
    slave->n = n;
    slave->names = calloc((size_t)n + 1, sizeof(char *));
    slave->reals = calloc((size_t)n + 1, sizeof(double));
    slave->integers = calloc((size_t)n + 1, sizeof(int32_t));
    slave->types = calloc((size_t)n + 1, 1);
    slave->causalities = calloc((size_t)n + 1, 1);
    return slave->names && slave->reals && slave->integers && slave->types && slave->causalities
               ? 0
               : -1;
}

void slave_format_float(char *text, size_t size, double value)
{
    if (isnan(value) || isinf(value)) {
        snprintf(text, size, "%s", isnan(value) ? "nan" : value > 0 ? "inf" : "-inf");
        return;
    }
    /* the fewest significant digits that read back, then repr's layout:
       positional for exponents -4 to 15, else d.ddde+XX */
    char scientific[40];
    for (int precision = 0; precision <= 16; ++precision) {
        snprintf(scientific, sizeof(scientific), "%.*e", precision, value);
        if (strtod(scientific, NULL) == value) break;
    }
    char digits[24];
    size_t n = 0;
    const char *c = scientific + (scientific[0] == '-');
    for (; *c != 'e' && n + 1 < sizeof(digits); ++c)
        if (*c != '.') digits[n++] = *c;
    digits[n] = '\0';
    int exponent = atoi(c + 1);
    char layout[64];
    size_t k = 0;
    if (scientific[0] == '-') layout[k++] = '-';
    if (exponent < -4 || exponent >= 16) { /* d.ddd e+XX */
        layout[k++] = digits[0];
        if (n > 1) layout[k++] = '.';
        for (size_t i = 1; i < n; ++i) layout[k++] = digits[i];
        snprintf(layout + k, sizeof(layout) - k, "e%c%02d", exponent < 0 ? '-' : '+',
                 exponent < 0 ? -exponent : exponent);
    } else if (exponent < 0) { /* 0.000ddd */
        layout[k++] = '0', layout[k++] = '.';
        for (int i = 0; i < -exponent - 1; ++i) layout[k++] = '0';
        for (size_t i = 0; i < n; ++i) layout[k++] = digits[i];
        layout[k] = '\0';
    } else { /* ddd.ddd, at least one digit after the point */
        for (int i = 0; i <= exponent; ++i) layout[k++] = (size_t)i < n ? digits[i] : '0';
        layout[k++] = '.';
        if (n <= (size_t)exponent + 1) layout[k++] = '0';
        for (size_t i = (size_t)exponent + 1; i < n; ++i) layout[k++] = digits[i];
        layout[k] = '\0';
    }
    snprintf(text, size, "%s", layout);
}

static void render_slot(char *piece, size_t size, const Slot *slot, char conversion,
                        const char *spec)
{
    if (conversion == 'r') {
        if (slot->whole)
            snprintf(piece, size, "%.0f", slot->value);
        else
            slave_format_float(piece, size, slot->value);
    } else if (spec != NULL) {
        char format[16];
        snprintf(format, sizeof(format), "%%%s", spec);
        snprintf(piece, size, format, slot->value);
    } else if (slot->text != NULL) {
        snprintf(piece, size, "%s", slot->text);
    } else {
        snprintf(piece, size, "%.0f", slot->value);
    }
}

void slave_render(char *text, size_t size, const char *template, const Slot *slots, size_t n)
{
    size_t k = 0;
    const char *c = template;
    while (*c != '\0' && k + 1 < size) {
        const char *end = *c == '{' ? strchr(c, '}') : NULL;
        if (end == NULL) {
            text[k++] = *c++;
            continue;
        }
        char field[64] = "";
        size_t length = (size_t)(end - c - 1) < sizeof(field) ? (size_t)(end - c - 1) : 0;
        memcpy(field, c + 1, length);
        field[length] = '\0';
        char conversion = 0;
        char *spec = strchr(field, ':');
        char *bang = strchr(field, '!');
        if (spec != NULL) *spec++ = '\0';
        if (bang != NULL) {
            conversion = bang[1];
            *bang = '\0';
        }
        char piece[256] = "?";
        for (size_t i = 0; i < n; ++i)
            if (strcmp(slots[i].name, field) == 0) {
                render_slot(piece, sizeof(piece), &slots[i], conversion, spec);
                break;
            }
        for (const char *p = piece; *p != '\0' && k + 1 < size; ++p) text[k++] = *p;
        c = end + 1;
    }
    text[k] = '\0';
}

int slave_bad_inputs(Slave *slave, char *text, size_t size)
{
    int found = 0;
    size_t k = 0;
    text[0] = '\0';
    for (int vr = 0; vr < slave->n; ++vr) {
        if (slave->causalities[vr] != 'i' || slave->types[vr] != 'R' || isfinite(slave->reals[vr]))
            continue;
        char value[32];
        slave_format_float(value, sizeof(value), slave->reals[vr]);
        int written =
            snprintf(text + k, size - k, "%s'%s' = %s", found ? ", " : "", slave->names[vr], value);
        if (written > 0 && k + (size_t)written < size) k += (size_t)written;
        ++found;
    }
    return found;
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
    slave_enter_state(slave, STATE_INSTANTIATED, NULL);
    char why[SLAVE_MESSAGE] = "";
    int opened = slave->name != NULL && slave->resources != NULL
                     ? compiled_open(slave, token, why, sizeof(why))
                     : -1;
    if (opened == 0) opened = python_open(slave, token, visible, why);
    if (opened != 1) {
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
    if (status < STATUS_ERROR) slave_enter_state(slave, STATE_STEP_COMPLETE, NULL);
    slave->dirty = 0;
    return status;
}

int slave_kernel_step(Slave *slave, double time, double step)
{
    StepDescriptor *fast = &slave->fast_step;
    slave->outcome = -1;
    if (!(step > 0.0) || !isfinite(step)) return -1;
    double clock = *fast->clock;
    double start = fabs(time - clock) <= 1e-9 * fmax(1.0, fabs(time)) ? clock : time;
    double parts = ceil(step / fast->max_step - 1e-9);
    if (!(parts <= fast->max_substeps)) return -1;
    int64_t substeps = parts < 1.0 ? 1 : (int64_t)parts;
    double end = start + step;
    slave->outcome = fast->function(start, end, step / (double)substeps, substeps, fast->state,
                                    slave->reals, slave->n, fast->references, fast->scratch,
                                    fast->model, fast->waves, fast->n_waves, fast->coefficients,
                                    fast->flow, fast->phases, fast->next_phases, fast->work);
    if (slave->outcome != UVWAVES_STEP_OK) return -1;
    *fast->clock = end;
    return STATUS_OK;
}

int slave_refuse_step(Slave *slave, double time, double step)
{
    char listing[SLAVE_MESSAGE], text[SLAVE_MESSAGE];
    Slot slots[] = {{"t", time, NULL, 0}, {"step", step, NULL, 0}, {"listing", 0, listing, 0}};
    if (slave_bad_inputs(slave, listing, sizeof(listing))) {
        slave_render(text, sizeof(text), UVWAVES_STEP_MESSAGES[UVWAVES_STEP_BAD_INPUT], slots, 3);
        slave_log(slave, STATUS_DISCARD, "%s", text);
        slave_enter_state(slave, STATE_STEP_FAILED, "a step was refused: its input was not finite");
        return STATUS_DISCARD;
    }
    if (!(step > 0.0) || !isfinite(step)) { /* another step size may do: not for good */
        slave_render(text, sizeof(text), UVWAVES_STEP_SIZE_MESSAGE, slots, 3);
        slave_log(slave, STATUS_DISCARD, "%s", text);
        return STATUS_DISCARD;
    }
    return STATUS_OK;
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
    if (slave->fast_step.function != NULL && slave_kernel_step(slave, time, step) == STATUS_OK) {
        slave->time = time + step;
        return STATUS_OK;
    }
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
    memset(&slave->fast, 0, sizeof(slave->fast));
    memset(&slave->fast_step, 0, sizeof(slave->fast_step));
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
                /* a compiled law (non-finite inputs leave the last outputs,
                   as the Python path does) */
                fast->function(fast->law, fast->gains, fast->n_gains, slave->reals, slave->n,
                               fast->references, fast->n_inputs);
            } else {
                status = slave->backend->refresh_outputs(slave);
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
