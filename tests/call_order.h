/* What the call-order hosts (call_order_host.c for FMI 2.0, call_order_host3.c
 * for FMI 3.0) share: the FMU's library and its functions by name, the messages
 * it logs, and the loop that calls every function from every state.
 *
 *   HOST FMU_DIR MODEL_IDENTIFIER TOKEN VR_INPUT VR_OUTPUT VR_PARAMETER BAD_VALUE
 *
 * For each state and function a fresh instance is driven into the state
 * (``reach``), the function is called once (``call``) and the instance freed,
 * and one line is printed:
 *
 *   call FUNCTION STATE STATUS VALUE N_MESSAGES LAST_MESSAGE
 *
 * VALUE is what a getter of one value gave (set by ``call``; else 0), the
 * messages are those the FMU logged during the call. A state that cannot be
 * reached prints "unreachable STATE WHY" and ends the run with status 1.
 */
#ifndef CALL_ORDER_H
#define CALL_ORDER_H

#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    const char *directory, *token;
    unsigned int input, output, parameter; /* set to NaN, read, set to bad_value */
    double bad_value;
} Fmu;

static void *library;
static int n_messages;
static char last_message[1024];
static double value;

static void record_message(const char *message)
{
    ++n_messages;
    snprintf(last_message, sizeof(last_message), "%s", message);
    for (char *c = last_message; *c; ++c)
        if (*c == '\n') *c = ' ';
}

static void *function(const char *name)
{
    void *address = dlsym(library, name);
    if (address == NULL) {
        printf("missing %s\n", name);
        exit(2);
    }
    return address;
}

#define F(type, name) ((type *)function(name))

typedef struct {
    const char *binaries;      /* the binaries folder of this platform */
    const char *const *states; /* names, in the order reach() takes them */
    int n_states;
    const char *const *functions; /* names call() takes */
    int n_functions;
    void *(*reach)(const Fmu *fmu, int state, double *time);
    int (*call)(const char *name, void *instance, const Fmu *fmu, double time);
    void (*release)(void *instance);
    void **donor; /* an instance in the third state, for the FMU state calls */
} Host;

static int run_calls(const Host *host, int argc, char **argv)
{
    if (argc != 8) {
        fprintf(stderr, "usage: see call_order.h\n");
        return 64;
    }
    Fmu fmu = {argv[1],
               argv[3],
               (unsigned int)atoi(argv[4]),
               (unsigned int)atoi(argv[5]),
               (unsigned int)atoi(argv[6]),
               atof(argv[7])};
    char path[4096];
    snprintf(path, sizeof(path), "%s/binaries/%s/%s.so", argv[1], host->binaries, argv[2]);
    library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (library == NULL) {
        printf("dlopen failed: %s\n", dlerror());
        return 1;
    }
    double time;
    *host->donor = host->reach(&fmu, 2, &time);
    if (*host->donor == NULL) return 1;
    for (int state = 0; state < host->n_states; ++state) {
        for (int i = 0; i < host->n_functions; ++i) {
            void *instance = host->reach(&fmu, state, &time);
            if (instance == NULL) return 1;
            n_messages = 0;
            last_message[0] = '\0';
            value = 0.0;
            int status = host->call(host->functions[i], instance, &fmu, time);
            printf("call %s %s %d %.17g %d %s\n", host->functions[i], host->states[state], status,
                   value, n_messages, n_messages > 0 ? last_message : "");
            fflush(stdout);
            host->release(instance);
        }
    }
    host->release(*host->donor);
    dlclose(library);
    return 0;
}

#endif
