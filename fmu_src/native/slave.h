/* One FMU instance over its Python slave, whatever the FMI version.
 *
 * The values of all variables live in two buffers this layer owns (Real and
 * Integer, indexed by value reference); the Python slave reads its inputs and
 * parameters from them and publishes its outputs into them. Getting and
 * setting values therefore never enters Python, except where the outputs
 * must follow what was just set: in initialization mode, and for a
 * direct-feedthrough slave (a controller) after an input changed. Only
 * initialization, doStep, reset and the FMU state call into Python.
 *
 * Statuses are FMI's: 0 OK, 1 Warning, 2 Discard, 3 Error, 4 Fatal.
 */
#ifndef UVWAVES_SLAVE_H
#define UVWAVES_SLAVE_H

#include <stddef.h>
#include <stdint.h>

#include "kernel_abi.h" /* written by orchestrator/build.py from uvwaves/kernel/abi.py */
#include "python_api.h"
#include "states.h" /* the instance's place in FMI's state machine, checked by slave_allowed() */

enum { STATUS_OK = 0, STATUS_WARNING = 1, STATUS_DISCARD = 2, STATUS_ERROR = 3, STATUS_FATAL = 4 };

typedef struct Slave Slave;

/* The FMI adapter's logger: the message is already safe as a printf format. */
typedef void (*SlaveLogger)(Slave *slave, int status, const char *category, const char *message);

struct Slave {
    char *name;
    char *resources;
    void *host; /* the adapter's data (callbacks, environment) */
    SlaveLogger logger;
    int logging_on;
    PyObject *python; /* the bridge's NativeSlave */
    int n;            /* number of value references */
    double *reals;
    int32_t *integers;
    char *types;       /* per value reference: 'R' Real, 'I' Integer, 'T' time */
    char *causalities; /* 'p' parameter, 'i' input, 'o' output, 'x' independent */
    char **names;
    char *name_buffer;
    int feedthrough;
    int stateless;            /* a step only checks the inputs: done here, not in Python */
    int dirty;                /* values set since the outputs were last brought up to date */
    LawDescriptor fast;       /* a controller's compiled law (function NULL: Python's) */
    StepDescriptor fast_step; /* the plant's compiled step (function NULL: Python's) */
    int fmi;                  /* the FMI version, 2 or 3 */
    int state;                /* one STATE_* */
    char cause[512];          /* why the instance is in STATE_STEP_FAILED or STATE_ERROR */
    double time;              /* the last communication point reached */
};

/* NULL (after logging one line saying why) when the slave cannot be made;
 * ``fmi`` is the FMI version (2 or 3: the states' names in messages), ``token``
 * the GUID (FMI 2.0) or instantiation token (FMI 3.0) the host read from the
 * modelDescription, checked against the slave's. */
Slave *slave_new(int fmi, const char *name, const char *resources, const char *token, int visible,
                 int logging_on, SlaveLogger logger, void *host);
void slave_free(Slave *slave);

/* printf-like, through the logger; '%' in the text is escaped for the host. */
void slave_log(Slave *slave, int status, const char *format, ...);

/* 1 when the slave's state is one of ``allowed``; otherwise 0, after logging
 * one Error line naming ``function``, the state and where it may be called. */
int slave_allowed(Slave *slave, int allowed, const char *function);

/* fmi2Terminated / FMI 3.0's terminateSimulation: 1 when no further step can
 * succeed (a refused step that a retry cannot mend, or a failed instance). */
int slave_cannot_continue(const Slave *slave);

int slave_setup_experiment(Slave *slave, double start, int stop_defined, double stop);
int slave_enter_initialization(Slave *slave);
int slave_exit_initialization(Slave *slave);
int slave_do_step(Slave *slave, double time, double step);
int slave_terminate(Slave *slave);
int slave_reset(Slave *slave);

/* kind: 'R' or 'I'; values are double or int32_t. */
int slave_get(Slave *slave, char kind, const unsigned int *references, size_t n, void *values);
int slave_set(Slave *slave, char kind, const unsigned int *references, size_t n,
              const void *values);

/* The FMU state is a Python object held by the layer. */
int slave_get_state(Slave *slave, void **state);
int slave_set_state(Slave *slave, void *state);
int slave_free_state(Slave *slave, void **state);
int slave_serialized_size(Slave *slave, void *state, size_t *size);
int slave_serialize(Slave *slave, void *state, char *buffer, size_t size);
int slave_deserialize(Slave *slave, const char *buffer, size_t size, void **state);

#endif
