/* call_order_host.c for FMI 3.0: every function of an FMU that takes an
 * instance, called from every state.
 *
 *   call_order_host3 FMU_DIR MODEL_IDENTIFIER TOKEN VR_INPUT VR_OUTPUT VR_PARAMETER BAD_VALUE
 *
 * The states of co-simulation (Instantiated, InitializationMode, StepMode,
 * StepDiscarded, Terminated, Error), or with CALL_ORDER_INTERFACE=me in the
 * environment those of Model Exchange (Instantiated, InitializationMode,
 * EventMode, ContinuousTimeMode, Terminated, Error), are reached as in
 * call_order_host.c; the lines are those of call_order.h, VALUE the Float64
 * read (fmi3GetFloat64), doStep's terminateSimulation, the third continuous
 * state (z) or derivative, or the number of continuous states.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "call_order.h"
#include "fmi3Functions.h"

static const char *COSIMULATION_STATES[] = {"Instantiated",  "InitializationMode", "StepMode",
                                            "StepDiscarded", "Terminated",         "Error"};
static const char *EXCHANGE_STATES[] = {"Instantiated",       "InitializationMode", "EventMode",
                                        "ContinuousTimeMode", "Terminated",         "Error"};
enum { N_STATES = 6 };
static const char **STATES = COSIMULATION_STATES;
static int model_exchange; /* CALL_ORDER_INTERFACE=me */

static const char *FUNCTIONS[] = {"fmi3SetDebugLogging",
                                  "fmi3EnterInitializationMode",
                                  "fmi3ExitInitializationMode",
                                  "fmi3EnterStepMode",
                                  "fmi3Terminate",
                                  "fmi3Reset",
                                  "fmi3GetFloat64",
                                  "fmi3GetInt32",
                                  "fmi3GetBoolean",
                                  "fmi3SetFloat64",
                                  "fmi3SetInt32",
                                  "fmi3SetBoolean",
                                  "fmi3GetFMUState",
                                  "fmi3SetFMUState",
                                  "fmi3FreeFMUState",
                                  "fmi3SerializedFMUStateSize",
                                  "fmi3SerializeFMUState",
                                  "fmi3DeserializeFMUState",
                                  "fmi3DoStep",
                                  "fmi3EnterEventMode",
                                  "fmi3GetDirectionalDerivative",
                                  "fmi3UpdateDiscreteStates",
                                  "fmi3EnterContinuousTimeMode",
                                  "fmi3CompletedIntegratorStep",
                                  "fmi3SetTime",
                                  "fmi3SetContinuousStates",
                                  "fmi3GetContinuousStateDerivatives",
                                  "fmi3GetEventIndicators",
                                  "fmi3GetContinuousStates",
                                  "fmi3GetNominalsOfContinuousStates",
                                  "fmi3GetNumberOfEventIndicators",
                                  "fmi3GetNumberOfContinuousStates"};
enum { N_FUNCTIONS = sizeof(FUNCTIONS) / sizeof(FUNCTIONS[0]) };

static void logger(fmi3InstanceEnvironment environment, fmi3Status status, fmi3String category,
                   fmi3String message)
{
    (void)environment, (void)status, (void)category;
    record_message(message);
}

static fmi3Instance instantiate(const Fmu *fmu)
{
    char resources[4200];
    snprintf(resources, sizeof(resources), "%s/resources/", fmu->directory);
    if (model_exchange)
        return F(fmi3InstantiateModelExchangeTYPE, "fmi3InstantiateModelExchange")(
            "instance", fmu->token, resources, fmi3False, fmi3False, NULL, logger);
    return F(fmi3InstantiateCoSimulationTYPE,
             "fmi3InstantiateCoSimulation")("instance", fmu->token, resources, fmi3False, fmi3False,
                                            fmi3False, fmi3False, NULL, 0, NULL, logger, NULL);
}

static fmi3Status do_step(fmi3Instance c, double time, fmi3Boolean *terminate)
{
    fmi3Boolean event = fmi3False, early = fmi3False;
    fmi3Float64 last = 0.0;
    return F(fmi3DoStepTYPE, "fmi3DoStep")(c, time, 0.01, fmi3True, &event, terminate, &early,
                                           &last);
}

static void *reach(const Fmu *fmu, int state, double *time)
{
    fmi3Instance c = instantiate(fmu);
    fmi3Boolean terminate = fmi3False;
    *time = 0.0;
    if (c == NULL) {
        printf("unreachable %s instantiate returned NULL: %s\n", STATES[state], last_message);
        return NULL;
    }
    const char *failed = NULL;
    fmi3Float64 nan = NAN, bad = fmu->bad_value;
    if (state >= 1 && F(fmi3EnterInitializationModeTYPE, "fmi3EnterInitializationMode")(
                          c, fmi3False, 0.0, 0.0, fmi3False, 0.0) != fmi3OK)
        failed = "initialization mode";
    if (!failed && state == 5) {
        F(fmi3SetFloat64TYPE, "fmi3SetFloat64")(c, &fmu->parameter, 1, &bad, 1);
        if (F(fmi3ExitInitializationModeTYPE, "fmi3ExitInitializationMode")(c) != fmi3Error)
            failed = "exitInitializationMode with the bad parameter did not return Error";
    } else if (!failed && state >= 2 && model_exchange) {
        fmi3Boolean flags[5];
        fmi3Float64 next;
        if (F(fmi3ExitInitializationModeTYPE, "fmi3ExitInitializationMode")(c) != fmi3OK)
            failed = "exitInitializationMode";
        else if (state >= 3 &&
                 (F(fmi3UpdateDiscreteStatesTYPE, "fmi3UpdateDiscreteStates")(
                      c, &flags[0], &flags[1], &flags[2], &flags[3], &flags[4], &next) != fmi3OK ||
                  F(fmi3EnterContinuousTimeModeTYPE, "fmi3EnterContinuousTimeMode")(c) != fmi3OK))
            failed = "continuous-time mode";
        if (!failed && state == 4 && F(fmi3TerminateTYPE, "fmi3Terminate")(c) != fmi3OK)
            failed = "terminate";
    } else if (!failed && state >= 2) {
        if (F(fmi3ExitInitializationModeTYPE, "fmi3ExitInitializationMode")(c) != fmi3OK ||
            do_step(c, 0.0, &terminate) != fmi3OK)
            failed = "the first step";
        *time = 0.01;
        if (!failed && state == 3) {
            F(fmi3SetFloat64TYPE, "fmi3SetFloat64")(c, &fmu->input, 1, &nan, 1);
            if (do_step(c, 0.01, &terminate) != fmi3Discard)
                failed = "a step with a NaN input did not return Discard";
        }
        if (!failed && state == 4 && F(fmi3TerminateTYPE, "fmi3Terminate")(c) != fmi3OK)
            failed = "terminate";
    }
    if (failed) {
        printf("unreachable %s %s: %s\n", STATES[state], failed, last_message);
        F(fmi3FreeInstanceTYPE, "fmi3FreeInstance")(c);
        return NULL;
    }
    return c;
}

static void *donor;

static int call(const char *name, void *c, const Fmu *fmu, double time)
{
    fmi3Float64 real = 0.0, one = 1.0;
    fmi3Int32 integer = 0;
    fmi3Boolean boolean = fmi3False;
    fmi3Status status = fmi3OK;
    fmi3ValueReference none = 0;
#define IS(x) (strcmp(name, x) == 0)
    if (IS("fmi3SetDebugLogging")) return F(fmi3SetDebugLoggingTYPE, name)(c, fmi3False, 0, NULL);
    if (IS("fmi3EnterInitializationMode"))
        return F(fmi3EnterInitializationModeTYPE, name)(c, fmi3False, 0.0, 0.0, fmi3False, 0.0);
    if (IS("fmi3ExitInitializationMode")) return F(fmi3ExitInitializationModeTYPE, name)(c);
    if (IS("fmi3EnterStepMode")) return F(fmi3EnterStepModeTYPE, name)(c);
    if (IS("fmi3Terminate")) return F(fmi3TerminateTYPE, name)(c);
    if (IS("fmi3Reset")) return F(fmi3ResetTYPE, name)(c);
    if (IS("fmi3GetFloat64")) {
        status = F(fmi3GetFloat64TYPE, name)(c, &fmu->output, 1, &real, 1);
        value = real;
        return status;
    }
    if (IS("fmi3GetInt32")) return F(fmi3GetInt32TYPE, name)(c, &none, 0, &integer, 0);
    if (IS("fmi3GetBoolean")) return F(fmi3GetBooleanTYPE, name)(c, &none, 0, &boolean, 0);
    if (IS("fmi3SetFloat64")) return F(fmi3SetFloat64TYPE, name)(c, &fmu->input, 1, &one, 1);
    if (IS("fmi3SetInt32")) return F(fmi3SetInt32TYPE, name)(c, &none, 0, &integer, 0);
    if (IS("fmi3SetBoolean")) return F(fmi3SetBooleanTYPE, name)(c, &none, 0, &boolean, 0);
    if (IS("fmi3DoStep")) {
        fmi3Boolean terminate = fmi3False;
        status = do_step(c, time, &terminate);
        value = terminate;
        return status;
    }
    if (IS("fmi3EnterEventMode")) return F(fmi3EnterEventModeTYPE, name)(c);
    if (IS("fmi3UpdateDiscreteStates")) {
        fmi3Boolean flags[5];
        fmi3Float64 next;
        return F(fmi3UpdateDiscreteStatesTYPE, name)(c, &flags[0], &flags[1], &flags[2], &flags[3],
                                                     &flags[4], &next);
    }
    if (IS("fmi3EnterContinuousTimeMode")) return F(fmi3EnterContinuousTimeModeTYPE, name)(c);
    if (IS("fmi3CompletedIntegratorStep")) {
        fmi3Boolean event = fmi3False, terminate = fmi3False;
        status = F(fmi3CompletedIntegratorStepTYPE, name)(c, fmi3True, &event, &terminate);
        value = terminate;
        return status;
    }
    if (IS("fmi3SetTime")) return F(fmi3SetTimeTYPE, name)(c, 0.01);
    if (IS("fmi3GetEventIndicators")) return F(fmi3GetEventIndicatorsTYPE, name)(c, &real, 0);
    if (IS("fmi3GetNumberOfEventIndicators") || IS("fmi3GetNumberOfContinuousStates")) {
        size_t n = 0;
        status = IS("fmi3GetNumberOfEventIndicators")
                     ? F(fmi3GetNumberOfEventIndicatorsTYPE, name)(c, &n)
                     : F(fmi3GetNumberOfContinuousStatesTYPE, name)(c, &n);
        value = (double)n;
        return status;
    }
    if (IS("fmi3SetContinuousStates") || IS("fmi3GetContinuousStates") ||
        IS("fmi3GetContinuousStateDerivatives") || IS("fmi3GetNominalsOfContinuousStates")) {
        /* the plant's 13: those at rest (12 m deep, level) set, or its own got */
        fmi3Float64 x[13] = {0, 0, 12, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0};
        if (IS("fmi3SetContinuousStates"))
            status = F(fmi3SetContinuousStatesTYPE, name)(c, x, 13);
        else if (IS("fmi3GetContinuousStates"))
            status = F(fmi3GetContinuousStatesTYPE, name)(c, x, 13);
        else if (IS("fmi3GetContinuousStateDerivatives"))
            status = F(fmi3GetContinuousStateDerivativesTYPE, name)(c, x, 13);
        else
            status = F(fmi3GetNominalsOfContinuousStatesTYPE, name)(c, x, 13);
        value = x[2];
        return status;
    }
    if (IS("fmi3GetDirectionalDerivative")) {
        status = F(fmi3GetDirectionalDerivativeTYPE, name)(c, &fmu->output, 1, &fmu->input, 1, &one,
                                                           1, &real, 1);
        value = real;
        return status;
    }
    if (IS("fmi3GetFMUState")) {
        fmi3FMUState state = NULL;
        status = F(fmi3GetFMUStateTYPE, name)(c, &state);
        if (status == fmi3OK) F(fmi3FreeFMUStateTYPE, "fmi3FreeFMUState")(c, &state);
        return status;
    }
    fmi3FMUState state = NULL;
    size_t size = 0;
    char *bytes = NULL;
    if (F(fmi3GetFMUStateTYPE, "fmi3GetFMUState")(donor, &state) == fmi3OK &&
        F(fmi3SerializedFMUStateSizeTYPE, "fmi3SerializedFMUStateSize")(donor, state, &size) ==
            fmi3OK) {
        bytes = malloc(size);
        F(fmi3SerializeFMUStateTYPE, "fmi3SerializeFMUState")
        (donor, state, (fmi3Byte *)bytes, size);
    }
    n_messages = 0;
    if (IS("fmi3SetFMUState")) {
        status = F(fmi3SetFMUStateTYPE, name)(c, state);
    } else if (IS("fmi3FreeFMUState")) {
        status = F(fmi3FreeFMUStateTYPE, name)(c, &state);
    } else if (IS("fmi3SerializedFMUStateSize")) {
        status = F(fmi3SerializedFMUStateSizeTYPE, name)(c, state, &size);
    } else if (IS("fmi3SerializeFMUState")) {
        char *buffer = malloc(size + 1);
        status = F(fmi3SerializeFMUStateTYPE, name)(c, state, (fmi3Byte *)buffer, size);
        free(buffer);
    } else if (IS("fmi3DeserializeFMUState")) {
        fmi3FMUState restored = NULL;
        status = F(fmi3DeserializeFMUStateTYPE, name)(c, (fmi3Byte *)bytes, size, &restored);
        if (status == fmi3OK) F(fmi3FreeFMUStateTYPE, "fmi3FreeFMUState")(donor, &restored);
    } else {
        printf("unknown function %s\n", name);
        exit(2);
    }
    if (state != NULL) F(fmi3FreeFMUStateTYPE, "fmi3FreeFMUState")(donor, &state);
    free(bytes);
    return status;
#undef IS
}

static void release(void *c)
{
    F(fmi3FreeInstanceTYPE, "fmi3FreeInstance")(c);
}

int main(int argc, char **argv)
{
    const char *interface = getenv("CALL_ORDER_INTERFACE");
    model_exchange = interface != NULL && strcmp(interface, "me") == 0;
    if (model_exchange) STATES = EXCHANGE_STATES;
    const Host host = {"x86_64-linux", STATES, N_STATES, FUNCTIONS, N_FUNCTIONS,
                       reach,          call,   release,  &donor};
    return run_calls(&host, argc, argv);
}
