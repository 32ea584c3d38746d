/* What the generic layer (slave.c) and the backends share: the log, the
 * state entered, the values' layout, the messages (abi's templates, Python's
 * float repr) and a step's checks. It calls no backend. See slave_shared.h. */
#include "slave_shared.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
               ? STATUS_OK
               : STATUS_ERROR;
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
        if (slave->causalities[vr] != UVWAVES_CAUSALITY_INPUT ||
            slave->types[vr] != UVWAVES_TYPE_REAL || isfinite(slave->reals[vr]))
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
