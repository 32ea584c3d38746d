/* A native FMI 2.0 host that calls every function of an FMU from every state.
 *
 *   call_order_host FMU_DIR MODEL_IDENTIFIER GUID VR_INPUT VR_OUTPUT VR_PARAMETER BAD_VALUE
 *
 * FMU_DIR is an unzipped FMU; with CALL_ORDER_INTERFACE=me in the environment
 * it is instantiated for Model Exchange, else for co-simulation. For each
 * state of FMI 2.0's state machine of that interface (co-simulation:
 * Instantiated, InitializationMode, StepComplete, StepFailed, Terminated,
 * Error; Model Exchange: Instantiated, InitializationMode, EventMode,
 * ContinuousTimeMode, Terminated, Error) and each function taking an
 * instance, a fresh instance is driven into that state and the function is
 * called once with valid arguments; then the instance is freed (so
 * fmi2FreeInstance runs in every state too). The states are reached by:
 *
 *   StepComplete        exitInitializationMode, then one doStep of 0.01 s
 *   StepFailed          the input VR_INPUT set to NaN, then a doStep (Discard)
 *   EventMode           exitInitializationMode
 *   ContinuousTimeMode  from EventMode, newDiscreteStates and enterContinuousTimeMode
 *   Terminated          from StepComplete (ContinuousTimeMode), fmi2Terminate
 *   Error               the parameter VR_PARAMETER set to BAD_VALUE before
 *                       exitInitializationMode (Error)
 *
 * It prints a line per (function, state), as call_order.h says; VALUE is
 * fmi2GetReal's output, fmi2GetBooleanStatus's fmi2Terminated,
 * fmi2GetRealStatus's last successful time, or the third entry (z) of the
 * continuous states, derivatives or nominals got.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "call_order.h"
#include "fmi2Functions.h"

static const char *COSIMULATION_STATES[] = {"Instantiated", "InitializationMode", "StepComplete",
                                            "StepFailed",   "Terminated",         "Error"};
static const char *EXCHANGE_STATES[] = {"Instantiated",       "InitializationMode", "EventMode",
                                        "ContinuousTimeMode", "Terminated",         "Error"};
enum { N_STATES = 6 };
static const char **STATES = COSIMULATION_STATES;
static int model_exchange; /* CALL_ORDER_INTERFACE=me */

static const char *FUNCTIONS[] = {
    "fmi2SetDebugLogging", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset", "fmi2GetReal", "fmi2GetInteger",
    "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean",
    "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives",
    "fmi2DoStep", "fmi2CancelStep", "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus", "fmi2GetStringStatus",
    /* Model Exchange's (called where the library has them) */
    "fmi2EnterEventMode", "fmi2NewDiscreteStates", "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep", "fmi2SetTime", "fmi2SetContinuousStates",
    "fmi2GetEventIndicators", "fmi2GetContinuousStates", "fmi2GetDerivatives",
    "fmi2GetNominalsOfContinuousStates"};
enum { N_FUNCTIONS = sizeof(FUNCTIONS) / sizeof(FUNCTIONS[0]), N_EXCHANGE_FUNCTIONS = 10 };

static void logger(fmi2ComponentEnvironment environment, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    (void)environment, (void)name, (void)status, (void)category;
    record_message(message);
}

static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

static fmi2Component instantiate(const Fmu *fmu)
{
    char uri[4200];
    snprintf(uri, sizeof(uri), "file://%s/resources", fmu->directory);
    return F(fmi2InstantiateTYPE,
             "fmi2Instantiate")("instance", model_exchange ? fmi2ModelExchange : fmi2CoSimulation,
                                fmu->token, uri, &callbacks, fmi2False, fmi2False);
}

/* Drive a fresh instance into state ``state``; NULL (after printing why) if it fails. */
static void *reach(const Fmu *fmu, int state, double *time)
{
    fmi2Component c = instantiate(fmu);
    *time = 0.0;
    if (c == NULL) {
        printf("unreachable %s instantiate returned NULL: %s\n", STATES[state], last_message);
        return NULL;
    }
    const char *failed = NULL;
    fmi2Real nan = NAN, bad = fmu->bad_value;
    if (state >= 1) {
        if (F(fmi2SetupExperimentTYPE, "fmi2SetupExperiment")(c, fmi2False, 0.0, 0.0, fmi2False,
                                                              0.0) != fmi2OK ||
            F(fmi2EnterInitializationModeTYPE, "fmi2EnterInitializationMode")(c) != fmi2OK)
            failed = "initialization mode";
    }
    if (!failed && state == 5) {
        F(fmi2SetRealTYPE, "fmi2SetReal")(c, &fmu->parameter, 1, &bad);
        if (F(fmi2ExitInitializationModeTYPE, "fmi2ExitInitializationMode")(c) != fmi2Error)
            failed = "exitInitializationMode with the bad parameter did not return Error";
    } else if (!failed && state >= 2 && model_exchange) {
        fmi2EventInfo events;
        if (F(fmi2ExitInitializationModeTYPE, "fmi2ExitInitializationMode")(c) != fmi2OK)
            failed = "exitInitializationMode";
        else if (state >= 3 &&
                 (F(fmi2NewDiscreteStatesTYPE, "fmi2NewDiscreteStates")(c, &events) != fmi2OK ||
                  F(fmi2EnterContinuousTimeModeTYPE, "fmi2EnterContinuousTimeMode")(c) != fmi2OK))
            failed = "continuous-time mode";
        if (!failed && state == 4 && F(fmi2TerminateTYPE, "fmi2Terminate")(c) != fmi2OK)
            failed = "terminate";
    } else if (!failed && state >= 2) {
        if (F(fmi2ExitInitializationModeTYPE, "fmi2ExitInitializationMode")(c) != fmi2OK ||
            F(fmi2DoStepTYPE, "fmi2DoStep")(c, 0.0, 0.01, fmi2True) != fmi2OK)
            failed = "the first step";
        *time = 0.01;
        if (!failed && state == 3) {
            F(fmi2SetRealTYPE, "fmi2SetReal")(c, &fmu->input, 1, &nan);
            if (F(fmi2DoStepTYPE, "fmi2DoStep")(c, 0.01, 0.01, fmi2True) != fmi2Discard)
                failed = "a step with a NaN input did not return Discard";
        }
        if (!failed && state == 4 && F(fmi2TerminateTYPE, "fmi2Terminate")(c) != fmi2OK)
            failed = "terminate";
    }
    if (failed) {
        printf("unreachable %s %s: %s\n", STATES[state], failed, last_message);
        F(fmi2FreeInstanceTYPE, "fmi2FreeInstance")(c);
        return NULL;
    }
    return c;
}

/* A state of another instance in StepComplete, for the state functions (NULL
 * where the FMU has none), and its serialized form. */
static void *donor;
static fmi2FMUstate donor_state(void)
{
    fmi2FMUstate state = NULL;
    if (F(fmi2GetFMUstateTYPE, "fmi2GetFMUstate")(donor, &state) != fmi2OK) return NULL;
    return state;
}

static int call(const char *name, void *c, const Fmu *fmu, double time)
{
    fmi2Real real = 0.0, one = 1.0;
    fmi2Integer integer = 0, order = 1;
    fmi2Boolean boolean = fmi2False;
    fmi2String string = NULL;
    fmi2Status status = fmi2OK;
    fmi2ValueReference none = 0;
#define IS(x) (strcmp(name, x) == 0)
    if (IS("fmi2SetDebugLogging")) return F(fmi2SetDebugLoggingTYPE, name)(c, fmi2False, 0, NULL);
    if (IS("fmi2SetupExperiment"))
        return F(fmi2SetupExperimentTYPE, name)(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
    if (IS("fmi2EnterInitializationMode")) return F(fmi2EnterInitializationModeTYPE, name)(c);
    if (IS("fmi2ExitInitializationMode")) return F(fmi2ExitInitializationModeTYPE, name)(c);
    if (IS("fmi2Terminate")) return F(fmi2TerminateTYPE, name)(c);
    if (IS("fmi2Reset")) return F(fmi2ResetTYPE, name)(c);
    if (IS("fmi2GetReal")) {
        status = F(fmi2GetRealTYPE, name)(c, &fmu->output, 1, &real);
        value = real;
        return status;
    }
    if (IS("fmi2GetInteger")) return F(fmi2GetIntegerTYPE, name)(c, &none, 0, &integer);
    if (IS("fmi2GetBoolean")) return F(fmi2GetBooleanTYPE, name)(c, &none, 0, &boolean);
    if (IS("fmi2GetString")) return F(fmi2GetStringTYPE, name)(c, &none, 0, &string);
    if (IS("fmi2SetReal")) return F(fmi2SetRealTYPE, name)(c, &fmu->input, 1, &one);
    if (IS("fmi2SetInteger")) return F(fmi2SetIntegerTYPE, name)(c, &none, 0, &integer);
    if (IS("fmi2SetBoolean")) return F(fmi2SetBooleanTYPE, name)(c, &none, 0, &boolean);
    if (IS("fmi2SetString")) return F(fmi2SetStringTYPE, name)(c, &none, 0, &string);
    if (IS("fmi2GetFMUstate")) {
        fmi2FMUstate state = NULL;
        status = F(fmi2GetFMUstateTYPE, name)(c, &state);
        if (status == fmi2OK) F(fmi2FreeFMUstateTYPE, "fmi2FreeFMUstate")(c, &state);
        return status;
    }
    fmi2FMUstate state = donor != NULL ? donor_state() : NULL;
    size_t size = 0;
    char *bytes = NULL;
    if (state != NULL && F(fmi2SerializedFMUstateSizeTYPE,
                           "fmi2SerializedFMUstateSize")(donor, state, &size) == fmi2OK) {
        bytes = malloc(size);
        F(fmi2SerializeFMUstateTYPE, "fmi2SerializeFMUstate")
        (donor, state, (fmi2Byte *)bytes, size);
    }
    n_messages = 0; /* what the donor logged is not the call's */
    if (IS("fmi2SetFMUstate")) {
        status = F(fmi2SetFMUstateTYPE, name)(c, state);
    } else if (IS("fmi2FreeFMUstate")) {
        status = F(fmi2FreeFMUstateTYPE, name)(c, &state);
    } else if (IS("fmi2SerializedFMUstateSize")) {
        status = F(fmi2SerializedFMUstateSizeTYPE, name)(c, state, &size);
    } else if (IS("fmi2SerializeFMUstate")) {
        char *buffer = malloc(size + 1);
        status = F(fmi2SerializeFMUstateTYPE, name)(c, state, (fmi2Byte *)buffer, size);
        free(buffer);
    } else if (IS("fmi2DeSerializeFMUstate")) {
        fmi2FMUstate restored = NULL;
        status = F(fmi2DeSerializeFMUstateTYPE, name)(c, (fmi2Byte *)bytes, size, &restored);
        if (status == fmi2OK) F(fmi2FreeFMUstateTYPE, "fmi2FreeFMUstate")(donor, &restored);
    } else if (IS("fmi2GetDirectionalDerivative")) {
        status = F(fmi2GetDirectionalDerivativeTYPE, name)(c, &fmu->output, 1, &fmu->input, 1, &one,
                                                           &real);
        value = real;
    } else if (IS("fmi2SetRealInputDerivatives")) {
        status = F(fmi2SetRealInputDerivativesTYPE, name)(c, &fmu->input, 1, &order, &one);
    } else if (IS("fmi2GetRealOutputDerivatives")) {
        status = F(fmi2GetRealOutputDerivativesTYPE, name)(c, &fmu->output, 1, &order, &real);
    } else if (IS("fmi2DoStep")) {
        status = F(fmi2DoStepTYPE, name)(c, time, 0.01, fmi2True);
    } else if (IS("fmi2CancelStep")) {
        status = F(fmi2CancelStepTYPE, name)(c);
    } else if (IS("fmi2GetStatus")) {
        fmi2Status value;
        status = F(fmi2GetStatusTYPE, name)(c, fmi2DoStepStatus, &value);
    } else if (IS("fmi2GetRealStatus")) {
        status = F(fmi2GetRealStatusTYPE, name)(c, fmi2LastSuccessfulTime, &real);
        value = real;
    } else if (IS("fmi2GetIntegerStatus")) {
        status = F(fmi2GetIntegerStatusTYPE, name)(c, fmi2LastSuccessfulTime, &integer);
    } else if (IS("fmi2GetBooleanStatus")) {
        status = F(fmi2GetBooleanStatusTYPE, name)(c, fmi2Terminated, &boolean);
        value = boolean;
    } else if (IS("fmi2GetStringStatus")) {
        status = F(fmi2GetStringStatusTYPE, name)(c, fmi2PendingStatus, &string);
    } else if (IS("fmi2EnterEventMode")) {
        status = F(fmi2EnterEventModeTYPE, name)(c);
    } else if (IS("fmi2NewDiscreteStates")) {
        fmi2EventInfo events;
        status = F(fmi2NewDiscreteStatesTYPE, name)(c, &events);
    } else if (IS("fmi2EnterContinuousTimeMode")) {
        status = F(fmi2EnterContinuousTimeModeTYPE, name)(c);
    } else if (IS("fmi2CompletedIntegratorStep")) {
        fmi2Boolean event = fmi2False, terminate = fmi2False;
        status = F(fmi2CompletedIntegratorStepTYPE, name)(c, fmi2True, &event, &terminate);
        value = terminate;
    } else if (IS("fmi2SetTime")) {
        status = F(fmi2SetTimeTYPE, name)(c, 0.01);
    } else if (IS("fmi2GetEventIndicators")) {
        status = F(fmi2GetEventIndicatorsTYPE, name)(c, &real, 0);
    } else if (IS("fmi2SetContinuousStates") || IS("fmi2GetContinuousStates") ||
               IS("fmi2GetDerivatives") || IS("fmi2GetNominalsOfContinuousStates")) {
        /* the plant's 13: its own states set back (or those at rest: 12 m deep, level) */
        fmi2Real x[13] = {0, 0, 12, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0};
        if (IS("fmi2SetContinuousStates"))
            status = F(fmi2SetContinuousStatesTYPE, name)(c, x, 13);
        else if (IS("fmi2GetContinuousStates"))
            status = F(fmi2GetContinuousStatesTYPE, name)(c, x, 13);
        else if (IS("fmi2GetDerivatives"))
            status = F(fmi2GetDerivativesTYPE, name)(c, x, 13);
        else
            status = F(fmi2GetNominalsOfContinuousStatesTYPE, name)(c, x, 13);
        value = x[2];
    } else {
        printf("unknown function %s\n", name);
        exit(2);
    }
    if (state != NULL) F(fmi2FreeFMUstateTYPE, "fmi2FreeFMUstate")(donor, &state);
    free(bytes);
    return status;
#undef IS
}

static void release(void *c)
{
    F(fmi2FreeInstanceTYPE, "fmi2FreeInstance")(c);
}

int main(int argc, char **argv)
{
    const char *interface = getenv("CALL_ORDER_INTERFACE");
    model_exchange = interface != NULL && strcmp(interface, "me") == 0;
    if (model_exchange) STATES = EXCHANGE_STATES;
    /* a co-simulation FMU's library may have no Model Exchange functions */
    int n_functions = N_FUNCTIONS;
    if (argc == 8) {
        char path[4096];
        snprintf(path, sizeof(path), "%s/binaries/linux64/%s.so", argv[1], argv[2]);
        void *probe = dlopen(path, RTLD_NOW | RTLD_LOCAL);
        if (probe != NULL && dlsym(probe, "fmi2GetDerivatives") == NULL)
            n_functions -= N_EXCHANGE_FUNCTIONS;
        if (probe != NULL) dlclose(probe);
    }
    const Host host = {"linux64", STATES, N_STATES, FUNCTIONS, n_functions,
                       reach,     call,   release,  &donor};
    return run_calls(&host, argc, argv);
}
