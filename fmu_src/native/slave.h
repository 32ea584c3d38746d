/* One FMU instance, whatever the FMI version, over one of two backends.
 *
 * The values of all variables live in two buffers this layer owns (Real and
 * Integer, indexed by value reference); getting and setting values never
 * leaves C, except where the outputs must follow what was just set: in
 * initialization mode, and for a direct-feedthrough slave (a controller)
 * after an input changed.
 *
 * The backend does what needs the model: initialization, the outputs, a
 * step, reset and the FMU state, each a function of its Backend table. The
 * backends are tried in the order of backends.c's table: the compiled one
 * (compiled.c) runs the FMU's kernel library alone, with no Python in the
 * process; the Python one (python_slave.c) runs the FMU's Python slave, for
 * an FMU the kernel does not cover or where the kernel has no level for this
 * CPU. This layer calls none of them by name (slave_shared.h is what they
 * share with it).
 *
 * Every function returns an FMI status: 0 OK, 1 Warning, 2 Discard, 3
 * Error, 4 Fatal; a failure logs one line, its own message.
 */
#ifndef UVWAVES_SLAVE_H
#define UVWAVES_SLAVE_H

#include <stddef.h>
#include <stdint.h>

#include "kernel_abi.h" /* written by uvwaves/kernel/abi_c.py from uvwaves/kernel/abi.py */
#include "states.h" /* the instance's place in FMI's state machine, checked by slave_allowed() */

#define SLAVE_MESSAGE 2048

typedef struct Slave Slave;

/* The FMI adapter's logger: the message is already safe as a printf format. */
typedef void (*SlaveLogger)(Slave *slave, int status, const char *category, const char *message);

/* What a backend does; every function returns an FMI status (the state
 * functions' ``state`` is the backend's own object). */
typedef struct {
    const char *name;
    int (*setup_experiment)(Slave *slave, double start, int stop_defined, double stop);
    int (*enter_initialization)(Slave *slave);
    int (*exit_initialization)(Slave *slave);
    int (*refresh_outputs)(Slave *slave); /* the outputs after values were set */
    /* tunable parameters set while stepping: checked (an Error, logged, refuses
     * them: the caller restores their values) and taken in */
    int (*retune)(Slave *slave);
    int (*do_step)(Slave *slave, double time, double step);
    int (*terminate)(Slave *slave);
    int (*reset)(Slave *slave);
    void (*free)(Slave *slave);
    int (*get_state)(Slave *slave, void **state);
    int (*set_state)(Slave *slave, void *state);
    void (*free_state)(Slave *slave, void *state);
    int (*serialized_size)(Slave *slave, void *state, size_t *size);
    int (*serialize)(Slave *slave, void *state, char *buffer, size_t size);
    int (*deserialize)(Slave *slave, const char *buffer, size_t size, void **state);
    /* the local variables (the plant's quaternion and derivatives) at the present state */
    int (*refresh_locals)(Slave *slave);
    /* Model Exchange: 1 when the backend runs it for this slave; the continuous
     * states out of (``set`` 0) or into the model; their derivatives; the check
     * of a completed integrator step (1 into ``stop`` when the host must stop) */
    int (*has_model_exchange)(Slave *slave);
    int (*continuous_states)(Slave *slave, double *states, int set);
    int (*derivatives)(Slave *slave, double *derivatives);
    int (*integrator_step)(Slave *slave, int *stop);
} Backend;

/* A backend's table, from its static functions of the Backend's names (the
 * free function is its ``release``). */
#define SLAVE_BACKEND(label)                                                                       \
    {                                                                                              \
        label, setup_experiment, enter_initialization, exit_initialization, refresh_outputs,       \
            retune, do_step, terminate, reset, release, get_state, set_state, free_state,          \
            serialized_size, serialize, deserialize, refresh_locals, has_model_exchange,           \
            continuous_states, derivatives, integrator_step                                        \
    }

struct Slave {
    char *name;
    char *resources;
    void *host; /* the adapter's data (callbacks, environment) */
    SlaveLogger logger;
    int logging_on;
    const Backend *backend;
    void *model; /* the backend's data */
    int n;       /* number of value references */
    double *reals;
    int32_t *integers;
    char *types;       /* per value reference: a UVWAVES_TYPE_ code (abi.VARIABLE_TYPES) */
    char *causalities; /* a UVWAVES_CAUSALITY_ code (abi.CAUSALITIES) */
    char **names;
    char *name_buffer;
    int feedthrough;
    int stateless;      /* a step only checks the inputs: done here, not in the backend */
    int dirty;          /* values set since the outputs were last brought up to date */
    int fmi;            /* the FMI version, 2 or 3 */
    int model_exchange; /* 1: a Model Exchange instance (FMI 2.0), 0: co-simulation */
    int state;          /* one STATE_* */
    char cause[512];    /* why the instance is in STATE_STEP_FAILED or STATE_ERROR */
    double time;        /* the last communication point reached (Model Exchange: the time set) */
};

/* NULL (after logging one line saying why) when the slave cannot be made;
 * ``fmi`` is the FMI version (2 or 3: the states' names in messages), ``token``
 * the GUID (FMI 2.0) or instantiation token (FMI 3.0) the host read from the
 * modelDescription, checked against the slave's; ``model_exchange`` 1 for a
 * Model Exchange instance. */
Slave *slave_new(int fmi, int model_exchange, const char *name, const char *resources,
                 const char *token, int visible, int logging_on, SlaveLogger logger, void *host);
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

/* kind: UVWAVES_TYPE_REAL or UVWAVES_TYPE_INTEGER; values are double or int32_t. */
int slave_get(Slave *slave, char kind, const unsigned int *references, size_t n, void *values);
int slave_set(Slave *slave, char kind, const unsigned int *references, size_t n,
              const void *values);

/* Model Exchange: the time, the continuous states (``n`` of them: the host's
 * count, checked), their derivatives and nominals, the check of a completed
 * integrator step (``stop`` 1: the host must stop), and the modes. */
int slave_set_time(Slave *slave, double time);
int slave_continuous_states(Slave *slave, double *states, size_t n, int set);
int slave_derivatives(Slave *slave, double *derivatives, size_t n);
int slave_nominals(Slave *slave, double *nominals, size_t n);
int slave_completed_integrator_step(Slave *slave, int *stop);
int slave_enter_mode(Slave *slave, int state);
/* Model Exchange's directional derivative: the change of the ``unknowns``
 * (derivatives' variables or outputs) along ``seed`` over the ``knowns``
 * (states or inputs), by a forward difference (see slave.c). */
int slave_directional_derivative(Slave *slave, const unsigned int *unknowns, size_t n_unknowns,
                                 const unsigned int *knowns, size_t n_knowns, const double *seed,
                                 double *sensitivity);

/* The FMU state is the backend's object, held by the layer. */
int slave_get_state(Slave *slave, void **state);
int slave_set_state(Slave *slave, void *state);
int slave_free_state(Slave *slave, void **state);
int slave_serialized_size(Slave *slave, void *state, size_t *size);
int slave_serialize(Slave *slave, void *state, char *buffer, size_t size);
int slave_deserialize(Slave *slave, const char *buffer, size_t size, void **state);

#endif
