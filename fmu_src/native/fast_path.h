/* The compiled fast path: a plant's step and a controller's law by the
 * kernel's entries alone, over the arrays their descriptors (abi.DESCRIPTORS)
 * name. The compiled backend fills the descriptors from its own arrays, the
 * Python backend from what the Python slave hands over; either runs them
 * without entering Python. */
#ifndef UVWAVES_FAST_PATH_H
#define UVWAVES_FAST_PATH_H

#include "slave.h"

typedef struct {
    LawDescriptor law;   /* a controller's compiled law (function NULL: none) */
    StepDescriptor step; /* the plant's compiled step (function NULL: none) */
    int64_t outcome;     /* the last step's STEP_ outcome (-1: a size the step refuses) */
} FastPath;

/* No law and no step (before an initialization, after a reset). */
void fast_path_clear(FastPath *fast);

/* A step by the compiled plant step: STATUS_OK, or STATUS_DISCARD when it
 * was refused (fast->outcome says why; nothing logged, the state unchanged). */
int fast_path_step(FastPath *fast, Slave *slave, double time, double step);

/* The law's outputs from the inputs set (non-finite inputs leave the last
 * outputs, as the Python slave does): STATUS_OK, or STATUS_DISCARD when there
 * is no compiled law. */
int fast_path_outputs(FastPath *fast, Slave *slave);

#endif
