/* A native FMI 3.0 co-simulation host, for Linux (x86-64, and aarch64
 * cross-compiled and run under qemu-aarch64) and Windows (cross-compiled with
 * mingw-w64 and run under Wine): the plant FMU at a constant thrust.
 *
 *   plant_host3 FMU_DIR MODEL_IDENTIFIER TOKEN STEPS VR_THRUST VR_Z
 *
 * FMU_DIR is an unzipped FMU; its binary for this platform (x86_64-linux,
 * aarch64-linux or x86_64-windows) is loaded, instantiated for co-simulation, initialized,
 * given 50 N of thrust and stepped STEPS times by 0.01 s; printed: "log
 * STATUS MESSAGE" per logged message, then "z VALUE", or "failed CALL STATUS"
 * for a failed call (exit status 2).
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

static int failed(fmi3Status status, const char *what)
{
    if (status > fmi3Warning) printf("failed %s %d\n", what, (int)status);
    return status > fmi3Warning;
}

int main(int argc, char **argv)
{
    setvbuf(stdout, NULL, _IONBF, 0);
    if (argc != 7) {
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
    fmi3InstantiateCoSimulationTYPE *instantiate = NULL;
    fmi3EnterInitializationModeTYPE *enter = NULL;
    fmi3ExitInitializationModeTYPE *exit_initialization = NULL;
    fmi3SetFloat64TYPE *set_float64 = NULL;
    fmi3GetFloat64TYPE *get_float64 = NULL;
    fmi3DoStepTYPE *do_step = NULL;
    fmi3TerminateTYPE *terminate = NULL;
    fmi3FreeInstanceTYPE *free_instance = NULL;
    *(void **)&instantiate = symbol(library, "fmi3InstantiateCoSimulation");
    *(void **)&enter = symbol(library, "fmi3EnterInitializationMode");
    *(void **)&exit_initialization = symbol(library, "fmi3ExitInitializationMode");
    *(void **)&set_float64 = symbol(library, "fmi3SetFloat64");
    *(void **)&get_float64 = symbol(library, "fmi3GetFloat64");
    *(void **)&do_step = symbol(library, "fmi3DoStep");
    *(void **)&terminate = symbol(library, "fmi3Terminate");
    *(void **)&free_instance = symbol(library, "fmi3FreeInstance");
    if (instantiate == NULL || enter == NULL || exit_initialization == NULL ||
        set_float64 == NULL || get_float64 == NULL || do_step == NULL || terminate == NULL ||
        free_instance == NULL) {
        printf("failed symbols 0\n");
        return 2;
    }
    fmi3Instance instance = instantiate("plant", token, resources, fmi3False, fmi3True, fmi3False,
                                        fmi3False, NULL, 0, NULL, logger, NULL);
    if (instance == NULL) {
        printf("instantiate NULL\n");
        return 2;
    }
    double value = 50.0;
    int result = failed(enter(instance, fmi3False, 0.0, 0.0, fmi3False, 0.0), "enter") ||
                 failed(exit_initialization(instance), "exit") ||
                 failed(set_float64(instance, &thrust, 1, &value, 1), "set");
    for (int k = 0; !result && k < steps; ++k) {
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
