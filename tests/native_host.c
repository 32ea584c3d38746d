/* A native FMI 2.0 host for the tests: no Python of its own.
 *
 *   native_host PLANT_DIR PLANT_GUID VR_THRUST VR_Z STEPS [CONTROLLER_DIR CONTROLLER_GUID VR_Z
 *               VR_PITCH_MOMENT]
 *
 * PLANT_DIR is an unzipped UnderwaterVehicle FMU. The plant runs STEPS steps
 * of 0.01 s at 50 N thrust and prints "z VALUE"; then the instance is freed,
 * the library closed, opened again, and a second instance does the same.
 * With a controller, its library is loaded beside (same interpreter), z is
 * set to 11 m and it prints "pitch_moment VALUE". Every logged message is
 * printed as "log STATUS MESSAGE"; a NULL instance prints "instantiate NULL"
 * and ends the run with exit status 0.
 */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

typedef struct {
    void *library;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_initialization;
    fmi2ExitInitializationModeTYPE *exit_initialization;
    fmi2TerminateTYPE *terminate;
    fmi2SetRealTYPE *set_real;
    fmi2GetRealTYPE *get_real;
    fmi2DoStepTYPE *do_step;
} Fmu;

static void logger(fmi2ComponentEnvironment environment, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    (void)environment, (void)name, (void)category;
    printf("log %d %s\n", (int)status, message);
    fflush(stdout);
}

static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

static int open_fmu(Fmu *fmu, const char *directory, const char *identifier)
{
    char path[4096];
    snprintf(path, sizeof(path), "%s/binaries/linux64/%s.so", directory, identifier);
    fmu->library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (fmu->library == NULL) {
        printf("dlopen failed: %s\n", dlerror());
        return -1;
    }
#define LOAD(field, name) *(void **)(&fmu->field) = dlsym(fmu->library, name)
    LOAD(instantiate, "fmi2Instantiate");
    LOAD(free_instance, "fmi2FreeInstance");
    LOAD(setup_experiment, "fmi2SetupExperiment");
    LOAD(enter_initialization, "fmi2EnterInitializationMode");
    LOAD(exit_initialization, "fmi2ExitInitializationMode");
    LOAD(terminate, "fmi2Terminate");
    LOAD(set_real, "fmi2SetReal");
    LOAD(get_real, "fmi2GetReal");
    LOAD(do_step, "fmi2DoStep");
#undef LOAD
    return 0;
}

static fmi2Component instantiate(Fmu *fmu, const char *directory, const char *guid,
                                 const char *name)
{
    char uri[4200];
    snprintf(uri, sizeof(uri), "file://%s/resources", directory);
    return fmu->instantiate(name, fmi2CoSimulation, guid, uri, &callbacks, fmi2False, fmi2False);
}

static int check(fmi2Status status, const char *what)
{
    if (status > fmi2Warning) printf("%s returned %d\n", what, (int)status);
    return status > fmi2Warning;
}

/* 0 on success; 1 for a NULL instance; 2 on a failed call. */
static int run_plant(const char *directory, const char *guid, unsigned thrust, unsigned z,
                     int steps, const char *name)
{
    Fmu fmu;
    if (open_fmu(&fmu, directory, "UnderwaterVehicle") != 0) return 2;
    fmi2Component c = instantiate(&fmu, directory, guid, name);
    if (c == NULL) {
        printf("instantiate NULL\n");
        dlclose(fmu.library);
        return 1;
    }
    fmi2Real value = 50.0;
    int failed = check(fmu.setup_experiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "setup") ||
                 check(fmu.enter_initialization(c), "enter") ||
                 check(fmu.set_real(c, &thrust, 1, &value), "set") ||
                 check(fmu.exit_initialization(c), "exit");
    for (int k = 0; !failed && k < steps; ++k)
        failed = check(fmu.do_step(c, k * 0.01, 0.01, fmi2True), "doStep");
    if (!failed && !check(fmu.get_real(c, &z, 1, &value), "get")) printf("z %.17g\n", value);
    if (!failed) fmu.terminate(c);
    fmu.free_instance(c);
    if (dlclose(fmu.library) != 0) printf("dlclose failed: %s\n", dlerror());
    return failed ? 2 : 0;
}

int main(int argc, char **argv)
{
    if (argc != 6 && argc != 10) {
        fprintf(stderr, "usage: see native_host.c\n");
        return 64;
    }
    unsigned thrust = (unsigned)atoi(argv[3]), z = (unsigned)atoi(argv[4]);
    int steps = atoi(argv[5]);
    for (int round = 0; round < 2; ++round) { /* the second after dlclose and dlopen */
        int result = run_plant(argv[1], argv[2], thrust, z, steps, round ? "second" : "first");
        if (result == 1) return 0;
        if (result != 0) return 1;
    }
    if (argc == 10) {
        Fmu fmu;
        if (open_fmu(&fmu, argv[6], "DepthHeadingPD") != 0) return 1;
        fmi2Component c = instantiate(&fmu, argv[6], argv[7], "controller");
        if (c == NULL) {
            printf("instantiate NULL\n");
            return 1;
        }
        unsigned input = (unsigned)atoi(argv[8]), output = (unsigned)atoi(argv[9]);
        fmi2Real depth = 11.0, moment = 0.0;
        if (check(fmu.setup_experiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "setup") ||
            check(fmu.enter_initialization(c), "enter") ||
            check(fmu.exit_initialization(c), "exit") ||
            check(fmu.set_real(c, &input, 1, &depth), "set") ||
            check(fmu.get_real(c, &output, 1, &moment), "get"))
            return 1;
        printf("pitch_moment %.17g\n", moment);
        fmu.terminate(c);
        fmu.free_instance(c);
        dlclose(fmu.library);
    }
    return 0;
}
