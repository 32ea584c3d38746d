/* A native FMI 3.0 co-simulation host, for Linux (x86-64, and aarch64
 * cross-compiled and run under qemu-aarch64) and Windows (cross-compiled with
 * mingw-w64 and run under Wine): the plant FMU at a constant thrust.
 *
 *   plant_host3 FMU_DIR MODEL_IDENTIFIER TOKEN STEPS VR_THRUST VR_Z [--model-exchange]
 *
 * FMU_DIR is an unzipped FMU; its binary for this platform (x86_64-linux,
 * aarch64-linux or x86_64-windows) is loaded, instantiated for co-simulation, initialized,
 * given 50 N of thrust and stepped STEPS times by 0.01 s (with --model-exchange:
 * instantiated for Model Exchange and integrated by explicit Euler over its
 * derivatives in STEPS steps of 0.01 s); printed: "log STATUS MESSAGE" per
 * logged message, then "z VALUE", or "failed CALL STATUS" for a failed call
 * (exit status 2).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
#define PLATFORM "x86_64-windows"
#define SUFFIX ".dll"
#else
#include <dlfcn.h>
#if defined(__aarch64__)
#define PLATFORM "aarch64-linux"
#else
#define PLATFORM "x86_64-linux"
#endif
#define SUFFIX ".so"
#endif

#include "fmi3Functions.h"

static void logger(fmi3InstanceEnvironment environment, fmi3Status status, fmi3String category,
                   fmi3String message)
{
    (void)environment, (void)category;
    printf("log %d %s\n", (int)status, message);
}

static void *symbol(void *library, const char *name)
{
#ifdef _WIN32
    return (void *)GetProcAddress((HMODULE)library, name);
#else
    return dlsym(library, name);
#endif
}

/* ``function`` of the FMU's ``library`` as the local ``name`` of its type (NULL if absent). */
#define LOAD(name, function)                                                                       \
    function##TYPE *name;                                                                          \
    *(void **)&name = symbol(library, #function)

static int failed(fmi3Status status, const char *what)
{
    if (status > fmi3Warning) printf("failed %s %d\n", what, (int)status);
    return status > fmi3Warning;
}

enum { STATES = 13 }; /* the plant's continuous states */

/* The Model Exchange run: event mode to continuous-time mode, then explicit
 * Euler in ``steps`` steps of 0.01 s; 1 on a failed call. */
static int euler_run(void *library, fmi3Instance instance, int steps)
{
    LOAD(update, fmi3UpdateDiscreteStates);
    LOAD(continuous, fmi3EnterContinuousTimeMode);
    LOAD(get_states, fmi3GetContinuousStates);
    LOAD(get_derivatives, fmi3GetContinuousStateDerivatives);
    LOAD(set_time, fmi3SetTime);
    LOAD(set_states, fmi3SetContinuousStates);
    LOAD(completed, fmi3CompletedIntegratorStep);
    fmi3Boolean flags[6];
    fmi3Float64 next = 0.0, x[STATES], dx[STATES];
    if (failed(update(instance, &flags[0], &flags[1], &flags[2], &flags[3], &flags[4], &next),
               "updateDiscreteStates") ||
        failed(continuous(instance), "enterContinuousTimeMode") ||
        failed(get_states(instance, x, STATES), "getContinuousStates"))
        return 1;
    for (int k = 0; k < steps; ++k) {
        if (failed(get_derivatives(instance, dx, STATES), "getContinuousStateDerivatives"))
            return 1;
        for (int i = 0; i < STATES; ++i) x[i] += 0.01 * dx[i];
        if (failed(set_time(instance, (k + 1) * 0.01), "setTime") ||
            failed(set_states(instance, x, STATES), "setContinuousStates") ||
            failed(completed(instance, fmi3True, &flags[4], &flags[5]), "completedIntegratorStep"))
            return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    setvbuf(stdout, NULL, _IONBF, 0);
    int model_exchange = argc == 8 && strcmp(argv[7], "--model-exchange") == 0;
    if (argc != 7 && !model_exchange) {
        fprintf(stderr, "usage: see plant_host3.c\n");
        return 64;
    }
    const char *directory = argv[1], *identifier = argv[2], *token = argv[3];
    int steps = atoi(argv[4]);
    fmi3ValueReference thrust = (fmi3ValueReference)atoi(argv[5]);
    fmi3ValueReference z = (fmi3ValueReference)atoi(argv[6]);
    char path[4096], resources[4096];
    snprintf(path, sizeof(path), "%s/binaries/%s/%s%s", directory, PLATFORM, identifier, SUFFIX);
    snprintf(resources, sizeof(resources), "%s/resources/", directory);
#ifdef _WIN32
    void *library = (void *)LoadLibraryA(path);
#else
    void *library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
#endif
    if (library == NULL) {
        printf("load failed: %s\n", path);
        return 2;
    }
    LOAD(instantiate, fmi3InstantiateCoSimulation);
    LOAD(instantiate_exchange, fmi3InstantiateModelExchange);
    LOAD(enter, fmi3EnterInitializationMode);
    LOAD(exit_initialization, fmi3ExitInitializationMode);
    LOAD(set_float64, fmi3SetFloat64);
    LOAD(get_float64, fmi3GetFloat64);
    LOAD(do_step, fmi3DoStep);
    LOAD(terminate, fmi3Terminate);
    LOAD(free_instance, fmi3FreeInstance);
    if (instantiate == NULL || enter == NULL || exit_initialization == NULL ||
        set_float64 == NULL || get_float64 == NULL || do_step == NULL || terminate == NULL ||
        free_instance == NULL) {
        printf("failed symbols 0\n");
        return 2;
    }
    fmi3Instance instance =
        model_exchange
            ? instantiate_exchange("plant", token, resources, fmi3False, fmi3True, NULL, logger)
            : instantiate("plant", token, resources, fmi3False, fmi3True, fmi3False, fmi3False,
                          NULL, 0, NULL, logger, NULL);
    if (instance == NULL) {
        printf("instantiate NULL\n");
        return 2;
    }
    double value = 50.0;
    int result = failed(enter(instance, fmi3False, 0.0, 0.0, fmi3False, 0.0), "enter") ||
                 failed(exit_initialization(instance), "exit") ||
                 failed(set_float64(instance, &thrust, 1, &value, 1), "set");
    if (!result && model_exchange) result = euler_run(library, instance, steps);
    for (int k = 0; !result && !model_exchange && k < steps; ++k) {
        fmi3Boolean event = fmi3False, terminated = fmi3False, early = fmi3False;
        fmi3Float64 reached = 0.0;
        result = failed(
            do_step(instance, k * 0.01, 0.01, fmi3True, &event, &terminated, &early, &reached),
            "doStep");
    }
    if (!result && !failed(get_float64(instance, &z, 1, &value, 1), "get"))
        printf("z %.17g\n", value);
    if (!result) terminate(instance);
    free_instance(instance);
#ifdef _WIN32
    FreeLibrary((HMODULE)library);
#else
    dlclose(library);
#endif
    return result ? 2 : 0;
}
