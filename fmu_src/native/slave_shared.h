/* What the generic layer (slave.c) and the backends share: the state entered,
 * the values' layout, the messages and a step's checks (slave_shared.c).
 * Nothing here calls a backend. */
#ifndef UVWAVES_SLAVE_SHARED_H
#define UVWAVES_SLAVE_SHARED_H

#include "slave.h"

void slave_enter_state(Slave *slave, int state, const char *cause);

/* The value buffers and layout for ``n`` value references (zeroed);
 * STATUS_ERROR when out of memory. */
int slave_allocate(Slave *slave, int n);

/* ``value`` as Python's repr() writes a float (the shortest text that reads back). */
void slave_format_float(char *text, size_t size, double value);

/* A step of a non-finite input (Discard, for good: STATE_STEP_FAILED) or of a
 * size not > 0 (Discard, another size may do), its message logged; else
 * STATUS_OK. */
int slave_refuse_step(Slave *slave, double time, double step);

/* The non-finite inputs as Python lists them ("'thrust' = nan, ..."); 0 when none. */
int slave_bad_inputs(Slave *slave, char *text, size_t size);

/* A named number or text a message template (abi's) refers to. */
typedef struct {
    const char *name;
    double value;
    const char *text; /* a text instead of a number, or NULL */
    int whole;        /* the number is an integer (written without a point) */
} Slot;

/* ``template`` (abi's: {name!r}, {name:spec}, {name}) filled from ``slots``. */
void slave_render(char *text, size_t size, const char *template, const Slot *slots, size_t n);

#endif
