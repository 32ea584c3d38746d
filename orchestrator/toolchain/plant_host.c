/* A native FMI 2.0 host with no Python of its own, for Linux and Windows
 * (cross-compiled with mingw-w64 and run under Wine): the plant FMU, a
 * controller in the loop, a bad parameter, the FMU state and the time to
 * start, the way a C tool drives an FMU.
 *
 *   plant_host PLANT_DIR PLANT_ID PLANT_GUID STEPS VR_THRUST VR_Z [options]
 *     --set VR VALUE   set the Real parameter VR before initialization (repeatable)
 *     --set-integer VR VALUE  the same for an Integer parameter of the plant
 *     --controller-set VR VALUE  the same for the controller
 *     --state          also: after STEPS/2 steps save, serialize and deserialize
 *                      the FMU state, run on, restore it, run again
 *     --controller DIR ID GUID N (PLANT_OUTPUT CONTROLLER_INPUT)*N M
 *                  (CONTROLLER_OUTPUT PLANT_INPUT)*M
 *                      a controller FMU in the loop (Gauss-Seidel: the plant's
 *                      outputs to it, its commands to the plant, then both step);
 *                      any FMU fed by the plant, such as the sensors (M = 0)
 *     --controller-output VR  also print "output VALUE" of the controller's
 *                      output VR where z is printed (and with --state)
 *     --model-exchange the plant as a Model Exchange FMU instead, integrated by
 *                      explicit Euler over fmi2GetDerivatives and
 *                      fmi2SetContinuousStates in STEPS steps of 0.01 s (no
 *                      controller, no --state); "stopped T" where the FMU said stop
 *
 * PLANT_DIR is an unzipped FMU. The plant runs STEPS steps of 0.01 s at 50 N
 * thrust (or the controller's commands) and prints "z VALUE"; then the
 * instances are freed, the libraries unloaded, loaded again, and a second
 * round does the same. Printed: "log STATUS MESSAGE" per logged message,
 * "startup_ms VALUE" (instantiate to the end of the first step) per round,
 * "state Z_AFTER Z_RESTORED" with --state (both FMUs' states saved and
 * restored; "state_output A B" likewise), "instantiate NULL" (and exit
 * status 0) when the plant is not made, "failed CALL STATUS" for a failed call.
 */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifdef _WIN32
#include <windows.h>
#define LIBRARY_FOLDER "win64"
#define LIBRARY_SUFFIX ".dll"
#else
#include <dlfcn.h>
#define LIBRARY_FOLDER "linux64"
#define LIBRARY_SUFFIX ".so"
#endif

#include "fmi2Functions.h"

typedef struct {
    void *library;
    fmi2Component instance;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_initialization;
    fmi2ExitInitializationModeTYPE *exit_initialization;
    fmi2TerminateTYPE *terminate;
    fmi2SetRealTYPE *set_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2GetRealTYPE *get_real;
    fmi2DoStepTYPE *do_step;
    fmi2GetFMUstateTYPE *get_state;
    fmi2SetFMUstateTYPE *set_state;
    fmi2FreeFMUstateTYPE *free_state;
    fmi2SerializedFMUstateSizeTYPE *serialized_size;
    fmi2SerializeFMUstateTYPE *serialize;
    fmi2DeSerializeFMUstateTYPE *deserialize;
    /* Model Exchange's (NULL in an FMU without it) */
    fmi2NewDiscreteStatesTYPE *new_discrete_states;
    fmi2EnterContinuousTimeModeTYPE *enter_continuous_time;
    fmi2GetContinuousStatesTYPE *get_states;
    fmi2SetContinuousStatesTYPE *set_states;
    fmi2GetDerivativesTYPE *get_derivatives;
    fmi2SetTimeTYPE *set_time;
    fmi2CompletedIntegratorStepTYPE *completed_step;
} Fmu;

static double now_ms(void)
{
#ifdef _WIN32
    LARGE_INTEGER count, frequency;
    QueryPerformanceCounter(&count);
    QueryPerformanceFrequency(&frequency);
    return 1e3 * (double)count.QuadPart / (double)frequency.QuadPart;
#else
    struct timespec time;
    clock_gettime(CLOCK_MONOTONIC, &time);
    return 1e3 * (double)time.tv_sec + 1e-6 * (double)time.tv_nsec;
#endif
}

static void logger(fmi2ComponentEnvironment environment, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    (void)environment, (void)name, (void)category;
    printf("log %d %s\n", (int)status, message);
    fflush(stdout);
}

static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

static void *symbol(void *library, const char *name)
{
#ifdef _WIN32
    return (void *)GetProcAddress((HMODULE)library, name);
#else
    return dlsym(library, name);
#endif
}

static int open_fmu(Fmu *fmu, const char *directory, const char *identifier)
{
    char path[4096];
    snprintf(path, sizeof(path), "%s/binaries/%s/%s%s", directory, LIBRARY_FOLDER, identifier,
             LIBRARY_SUFFIX);
#ifdef _WIN32
    fmu->library = (void *)LoadLibraryA(path);
    if (fmu->library == NULL) printf("load failed: error %lu\n", GetLastError());
#else
    fmu->library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (fmu->library == NULL) printf("load failed: %s\n", dlerror());
#endif
    if (fmu->library == NULL) return -1;
#define LOAD(field, name) *(void **)(&fmu->field) = symbol(fmu->library, name)
    LOAD(instantiate, "fmi2Instantiate");
    LOAD(free_instance, "fmi2FreeInstance");
    LOAD(setup_experiment, "fmi2SetupExperiment");
    LOAD(enter_initialization, "fmi2EnterInitializationMode");
    LOAD(exit_initialization, "fmi2ExitInitializationMode");
    LOAD(terminate, "fmi2Terminate");
    LOAD(set_real, "fmi2SetReal");
    LOAD(set_integer, "fmi2SetInteger");
    LOAD(get_real, "fmi2GetReal");
    LOAD(do_step, "fmi2DoStep");
    LOAD(get_state, "fmi2GetFMUstate");
    LOAD(set_state, "fmi2SetFMUstate");
    LOAD(free_state, "fmi2FreeFMUstate");
    LOAD(serialized_size, "fmi2SerializedFMUstateSize");
    LOAD(serialize, "fmi2SerializeFMUstate");
    LOAD(deserialize, "fmi2DeSerializeFMUstate");
    LOAD(new_discrete_states, "fmi2NewDiscreteStates");
    LOAD(enter_continuous_time, "fmi2EnterContinuousTimeMode");
    LOAD(get_states, "fmi2GetContinuousStates");
    LOAD(set_states, "fmi2SetContinuousStates");
    LOAD(get_derivatives, "fmi2GetDerivatives");
    LOAD(set_time, "fmi2SetTime");
    LOAD(completed_step, "fmi2CompletedIntegratorStep");
#undef LOAD
    return fmu->instantiate != NULL && fmu->deserialize != NULL ? 0 : -1;
}

static void close_fmu(Fmu *fmu)
{
#ifdef _WIN32
    if (!FreeLibrary((HMODULE)fmu->library)) printf("unload failed\n");
#else
    if (dlclose(fmu->library) != 0) printf("unload failed: %s\n", dlerror());
#endif
}

static fmi2Component instantiate(Fmu *fmu, const char *directory, const char *guid,
                                 const char *name, fmi2Type type)
{
    char uri[4200];
    /* a file URI: file:///dir on Linux, file:///C:/dir on Windows */
    snprintf(uri, sizeof(uri), "file://%s%s/resources", directory[0] == '/' ? "" : "/", directory);
    for (char *c = uri; *c != '\0'; ++c)
        if (*c == '\\') *c = '/';
    return fmu->instantiate(name, type, guid, uri, &callbacks, fmi2False, fmi2False);
}

static int failed(fmi2Status status, const char *what)
{
    if (status > fmi2Warning) printf("failed %s %d\n", what, (int)status);
    return status > fmi2Warning;
}

typedef struct {
    const char *directory, *identifier, *guid;
    int n_in, n_out, n_set;
    unsigned in_from[32], in_to[32], out_from[32], out_to[32], set[32];
    double set_value[32];
} Controller;

typedef struct {
    const char *directory, *identifier, *guid;
    int steps, n_set, n_set_integer, state, print_output, model_exchange;
    unsigned thrust, z, output, set[32], set_integer[32];
    double set_value[32];
    int set_integer_value[32];
    Controller controller;
    int with_controller;
} Run;

/* One step of the loop at time t: the controller's commands first. */
static int loop_step(Run *run, Fmu *plant, Fmu *controller, double t)
{
    if (run->with_controller) {
        Controller *c = &run->controller;
        for (int i = 0; i < c->n_in; ++i) {
            double value;
            if (failed(plant->get_real(plant->instance, &c->in_from[i], 1, &value), "get") ||
                failed(controller->set_real(controller->instance, &c->in_to[i], 1, &value), "set"))
                return -1;
        }
        for (int i = 0; i < c->n_out; ++i) {
            double value;
            if (failed(controller->get_real(controller->instance, &c->out_from[i], 1, &value),
                       "get") ||
                failed(plant->set_real(plant->instance, &c->out_to[i], 1, &value), "set"))
                return -1;
        }
        if (failed(controller->do_step(controller->instance, t, 0.01, fmi2True), "doStep"))
            return -1;
    }
    return failed(plant->do_step(plant->instance, t, 0.01, fmi2True), "doStep") ? -1 : 0;
}

enum { STATES = 13 }; /* the plant's continuous states */

/* The plant's Model Exchange run: event mode to continuous-time mode, then
 * explicit Euler in ``steps`` steps of 0.01 s; -1 on a failed call, 1 where
 * the FMU said stop (after printing "stopped T"). */
static int euler_run(Fmu *plant, int steps)
{
    fmi2EventInfo events;
    fmi2Boolean event = fmi2False, stop = fmi2False;
    double x[STATES], dx[STATES];
    if (plant->get_derivatives == NULL) {
        printf("failed no Model Exchange functions 0\n");
        return -1;
    }
    if (failed(plant->new_discrete_states(plant->instance, &events), "newDiscreteStates") ||
        failed(plant->enter_continuous_time(plant->instance), "enterContinuousTimeMode") ||
        failed(plant->get_states(plant->instance, x, STATES), "getContinuousStates"))
        return -1;
    for (int k = 0; k < steps; ++k) {
        if (failed(plant->get_derivatives(plant->instance, dx, STATES), "getDerivatives"))
            return -1;
        for (int i = 0; i < STATES; ++i) x[i] += 0.01 * dx[i];
        if (failed(plant->set_time(plant->instance, (k + 1) * 0.01), "setTime") ||
            failed(plant->set_states(plant->instance, x, STATES), "setContinuousStates") ||
            failed(plant->completed_step(plant->instance, fmi2True, &event, &stop),
                   "completedIntegratorStep"))
            return -1;
        if (stop) {
            printf("stopped %.17g\n", (k + 1) * 0.01);
            return 1;
        }
    }
    return 0;
}

/* Set up and initialize with ``n_set`` Real and ``n_integers`` Integer values set. */
static int initialize(Fmu *fmu, int n_set, const unsigned *set, const double *values,
                      int n_integers, const unsigned *integers, const int *integer_values)
{
    if (failed(fmu->setup_experiment(fmu->instance, fmi2False, 0.0, 0.0, fmi2False, 0.0),
               "setup") ||
        failed(fmu->enter_initialization(fmu->instance), "enter"))
        return -1;
    for (int i = 0; i < n_set; ++i)
        if (failed(fmu->set_real(fmu->instance, &set[i], 1, &values[i]), "set")) return -1;
    for (int i = 0; i < n_integers; ++i)
        if (failed(fmu->set_integer(fmu->instance, &integers[i], 1, &integer_values[i]), "set"))
            return -1;
    return failed(fmu->exit_initialization(fmu->instance), "exit") ? -1 : 0;
}

/* An FMU's state, saved, serialized and deserialized: the deserialized one
 * in ``restored`` (NULL on a failed call). */
static int save_state(Fmu *fmu, fmi2FMUstate *restored)
{
    fmi2FMUstate saved = NULL;
    size_t size = 0;
    *restored = NULL;
    if (failed(fmu->get_state(fmu->instance, &saved), "getFMUstate") ||
        failed(fmu->serialized_size(fmu->instance, saved, &size), "serializedSize"))
        return -1;
    fmi2Byte *bytes = malloc(size);
    int result = bytes == NULL ||
                 failed(fmu->serialize(fmu->instance, saved, bytes, size), "serialize") ||
                 failed(fmu->deserialize(fmu->instance, bytes, size, restored), "deserialize");
    free(bytes);
    fmu->free_state(fmu->instance, &saved);
    return result ? -1 : 0;
}

/* The FMU state test: from step k, save, serialize, deserialize (the plant's
 * and the controller's); run on to the end; restore the deserialized states;
 * run again. */
static int state_round(Run *run, Fmu *plant, Fmu *controller, int k)
{
    fmi2FMUstate restored = NULL, controller_restored = NULL;
    if (save_state(plant, &restored) != 0 ||
        (run->with_controller && save_state(controller, &controller_restored) != 0))
        return -1;
    double z[2], output[2];
    for (int pass = 0; pass < 2; ++pass) {
        if (pass == 1 && (failed(plant->set_state(plant->instance, restored), "setFMUstate") ||
                          (run->with_controller &&
                           failed(controller->set_state(controller->instance, controller_restored),
                                  "setFMUstate"))))
            return -1;
        for (int j = k; j < run->steps; ++j)
            if (loop_step(run, plant, controller, j * 0.01) != 0) return -1;
        if (failed(plant->get_real(plant->instance, &run->z, 1, &z[pass]), "get") ||
            (run->print_output &&
             failed(controller->get_real(controller->instance, &run->output, 1, &output[pass]),
                    "get")))
            return -1;
    }
    plant->free_state(plant->instance, &restored);
    if (run->with_controller) controller->free_state(controller->instance, &controller_restored);
    printf("state %.17g %.17g\n", z[0], z[1]);
    if (run->print_output) printf("state_output %.17g %.17g\n", output[0], output[1]);
    return 0;
}

/* 0 on success; 1 for a NULL instance; 2 on a failed call. */
static int run_round(Run *run, const char *name)
{
    Fmu plant = {0}, controller = {0};
    if (open_fmu(&plant, run->directory, run->identifier) != 0) return 2;
    if (run->with_controller &&
        open_fmu(&controller, run->controller.directory, run->controller.identifier) != 0)
        return 2;
    double start = now_ms();
    plant.instance = instantiate(&plant, run->directory, run->guid, name,
                                 run->model_exchange ? fmi2ModelExchange : fmi2CoSimulation);
    if (plant.instance == NULL) {
        printf("instantiate NULL\n");
        close_fmu(&plant);
        return 1;
    }
    double thrust = 50.0;
    int result = initialize(&plant, run->n_set, run->set, run->set_value, run->n_set_integer,
                            run->set_integer, run->set_integer_value) ||
                 failed(plant.set_real(plant.instance, &run->thrust, 1, &thrust), "set");
    if (!result && run->with_controller) {
        controller.instance = instantiate(&controller, run->controller.directory,
                                          run->controller.guid, "control", fmi2CoSimulation);
        result = controller.instance == NULL ||
                 initialize(&controller, run->controller.n_set, run->controller.set,
                            run->controller.set_value, 0, NULL, NULL);
    }
    int half = run->state ? run->steps / 2 : run->steps;
    if (!result && run->model_exchange) {
        result = euler_run(&plant, run->steps) < 0;
        half = 0;
    }
    for (int k = 0; !result && k < half; ++k) {
        result = loop_step(run, &plant, &controller, k * 0.01);
        if (k == 0) printf("startup_ms %.4f\n", now_ms() - start);
    }
    if (!result && run->state) result = state_round(run, &plant, &controller, half);
    double z, output;
    if (!result && !failed(plant.get_real(plant.instance, &run->z, 1, &z), "get"))
        printf("z %.17g\n", z);
    if (!result && run->print_output &&
        !failed(controller.get_real(controller.instance, &run->output, 1, &output), "get"))
        printf("output %.17g\n", output);
    if (!result) plant.terminate(plant.instance);
    plant.free_instance(plant.instance);
    close_fmu(&plant);
    if (run->with_controller) {
        if (controller.instance != NULL) {
            if (!result) controller.terminate(controller.instance);
            controller.free_instance(controller.instance);
        }
        close_fmu(&controller);
    }
    return result ? 2 : 0;
}

int main(int argc, char **argv)
{
    setvbuf(stdout, NULL, _IONBF, 0);
    if (argc < 7) {
        fprintf(stderr, "usage: see plant_host.c\n");
        return 64;
    }
    Run run = {.directory = argv[1],
               .identifier = argv[2],
               .guid = argv[3],
               .steps = atoi(argv[4]),
               .thrust = (unsigned)atoi(argv[5]),
               .z = (unsigned)atoi(argv[6])};
    for (int i = 7; i < argc; ++i) {
        if (strcmp(argv[i], "--set") == 0 && i + 2 < argc && run.n_set < 32) {
            run.set[run.n_set] = (unsigned)atoi(argv[i + 1]);
            run.set_value[run.n_set++] = strtod(argv[i + 2], NULL);
            i += 2;
        } else if (strcmp(argv[i], "--set-integer") == 0 && i + 2 < argc &&
                   run.n_set_integer < 32) {
            run.set_integer[run.n_set_integer] = (unsigned)atoi(argv[i + 1]);
            run.set_integer_value[run.n_set_integer++] = atoi(argv[i + 2]);
            i += 2;
        } else if (strcmp(argv[i], "--controller-set") == 0 && i + 2 < argc &&
                   run.controller.n_set < 32) {
            run.controller.set[run.controller.n_set] = (unsigned)atoi(argv[i + 1]);
            run.controller.set_value[run.controller.n_set++] = strtod(argv[i + 2], NULL);
            i += 2;
        } else if (strcmp(argv[i], "--controller-output") == 0 && i + 1 < argc) {
            run.output = (unsigned)atoi(argv[++i]);
            run.print_output = 1;
        } else if (strcmp(argv[i], "--state") == 0) {
            run.state = 1;
        } else if (strcmp(argv[i], "--model-exchange") == 0) {
            run.model_exchange = 1;
        } else if (strcmp(argv[i], "--controller") == 0 && i + 4 < argc) {
            Controller *c = &run.controller;
            c->directory = argv[i + 1], c->identifier = argv[i + 2], c->guid = argv[i + 3];
            c->n_in = atoi(argv[i + 4]);
            i += 4;
            for (int k = 0; k < c->n_in && i + 2 < argc; ++k, i += 2)
                c->in_from[k] = (unsigned)atoi(argv[i + 1]),
                c->in_to[k] = (unsigned)atoi(argv[i + 2]);
            c->n_out = i + 1 < argc ? atoi(argv[++i]) : 0;
            for (int k = 0; k < c->n_out && i + 2 < argc; ++k, i += 2)
                c->out_from[k] = (unsigned)atoi(argv[i + 1]),
                c->out_to[k] = (unsigned)atoi(argv[i + 2]);
            run.with_controller = 1;
        } else {
            fprintf(stderr, "plant_host: unknown argument '%s'\n", argv[i]);
            return 64;
        }
    }
    if (run.print_output && !run.with_controller) {
        fprintf(stderr, "plant_host: --controller-output needs --controller\n");
        return 64;
    }
    if (run.model_exchange && (run.with_controller || run.state)) {
        fprintf(stderr, "plant_host: --model-exchange takes neither --controller nor --state\n");
        return 64;
    }
    for (int round = 0; round < 2; ++round) { /* the second after unloading and loading again */
        int result = run_round(&run, round ? "second" : "first");
        if (result == 1) return 0;
        if (result != 0) return 1;
    }
    return 0;
}
