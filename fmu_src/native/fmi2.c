/* FMI 2.0 co-simulation and Model Exchange API over slave.c (the official FMI 2.0 headers). */
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "resources.h"
#include "slave.h"

typedef struct {
    fmi2CallbackFunctions callbacks;
} Host;

static void log_fmi2(Slave *slave, int status, const char *category, const char *message)
{
    Host *host = slave->host;
    if (host->callbacks.logger != NULL)
        host->callbacks.logger(host->callbacks.componentEnvironment, slave->name,
                               (fmi2Status)status, category, message);
}

/* The instance of ``c`` as ``slave``, in a state where ``function`` may be
 * called (its MASK_ in states.h: FMI 2.0's table). */
#define BEGIN(c, function)                                                                         \
    Slave *slave = (Slave *)(c);                                                                   \
    if (slave == NULL) return fmi2Error;                                                           \
    if (!slave_allowed(slave, MASK_##function, #function)) return fmi2Error

const char *fmi2GetTypesPlatform(void)
{
    return fmi2TypesPlatform;
}
const char *fmi2GetVersion(void)
{
    return fmi2Version;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn)
{
    Host *host = calloc(1, sizeof(Host));
    if (host == NULL) return NULL;
    if (functions != NULL) host->callbacks = *functions;
    Slave failed = {.name = (char *)(instanceName != NULL ? instanceName : ""),
                    .host = host,
                    .logger = log_fmi2};
    char resources[RESOURCE_PATH];
    if (fmuType != fmi2CoSimulation && fmuType != fmi2ModelExchange) {
        slave_log(&failed, STATUS_ERROR,
                  "uvwaves: fmuType %d is neither fmi2ModelExchange (0) "
                  "nor fmi2CoSimulation (1)",
                  (int)fmuType);
    } else if (resource_path(fmuResourceLocation, resources, sizeof(resources)) != STATUS_OK) {
        slave_log(&failed, STATUS_ERROR, "uvwaves: fmuResourceLocation '%s' is not a file URI",
                  fmuResourceLocation != NULL ? fmuResourceLocation : "(null)");
    } else {
        Slave *slave = slave_new(2, fmuType == fmi2ModelExchange, instanceName, resources, fmuGUID,
                                 visible, loggingOn, log_fmi2, host);
        if (slave != NULL) return slave;
    }
    free(host);
    return NULL;
}

void fmi2FreeInstance(fmi2Component c)
{
    Slave *slave = c;
    if (slave == NULL) return;
    void *host = slave->host;
    slave_free(slave);
    free(host);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    BEGIN(c, fmi2SetDebugLogging);
    (void)nCategories;
    (void)categories;
    slave->logging_on = loggingOn;
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    BEGIN(c, fmi2SetupExperiment);
    (void)toleranceDefined;
    (void)tolerance;
    return (fmi2Status)slave_setup_experiment(slave, startTime, stopTimeDefined, stopTime);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    BEGIN(c, fmi2EnterInitializationMode);
    return (fmi2Status)slave_enter_initialization(slave);
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    BEGIN(c, fmi2ExitInitializationMode);
    return (fmi2Status)slave_exit_initialization(slave);
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    BEGIN(c, fmi2Terminate);
    return (fmi2Status)slave_terminate(slave);
}

fmi2Status fmi2Reset(fmi2Component c)
{
    BEGIN(c, fmi2Reset);
    return (fmi2Status)slave_reset(slave);
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    BEGIN(c, fmi2GetReal);
    return (fmi2Status)slave_get(slave, UVWAVES_TYPE_REAL, vr, nvr, value);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[])
{
    BEGIN(c, fmi2GetInteger);
    return (fmi2Status)slave_get(slave, UVWAVES_TYPE_INTEGER, vr, nvr, value);
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[])
{
    BEGIN(c, fmi2SetReal);
    return (fmi2Status)slave_set(slave, UVWAVES_TYPE_REAL, vr, nvr, value);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[])
{
    BEGIN(c, fmi2SetInteger);
    return (fmi2Status)slave_set(slave, UVWAVES_TYPE_INTEGER, vr, nvr, value);
}

/* The interfaces have no Boolean or String variables. */
static fmi2Status no_variables(Slave *slave, size_t nvr, const char *kind)
{
    if (nvr == 0) return fmi2OK;
    slave_log(slave, STATUS_ERROR, "uvwaves: this FMU has no %s variables", kind);
    return fmi2Error;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[])
{
    BEGIN(c, fmi2GetBoolean);
    (void)vr;
    (void)value;
    return no_variables(slave, nvr, "Boolean");
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[])
{
    BEGIN(c, fmi2GetString);
    (void)vr;
    (void)value;
    return no_variables(slave, nvr, "String");
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[])
{
    BEGIN(c, fmi2SetBoolean);
    (void)vr;
    (void)value;
    return no_variables(slave, nvr, "Boolean");
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[])
{
    BEGIN(c, fmi2SetString);
    (void)vr;
    (void)value;
    return no_variables(slave, nvr, "String");
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    BEGIN(c, fmi2GetFMUstate);
    return (fmi2Status)slave_get_state(slave, FMUstate);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    BEGIN(c, fmi2SetFMUstate);
    return (fmi2Status)slave_set_state(slave, FMUstate);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    BEGIN(c, fmi2FreeFMUstate);
    return (fmi2Status)slave_free_state(slave, FMUstate);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    BEGIN(c, fmi2SerializedFMUstateSize);
    return (fmi2Status)slave_serialized_size(slave, FMUstate, size);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serialized[],
                                 size_t size)
{
    BEGIN(c, fmi2SerializeFMUstate);
    return (fmi2Status)slave_serialize(slave, FMUstate, serialized, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serialized[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    BEGIN(c, fmi2DeSerializeFMUstate);
    return (fmi2Status)slave_deserialize(slave, serialized, size, FMUstate);
}

static fmi2Status unsupported(Slave *slave, const char *function)
{
    slave_log(slave, STATUS_ERROR, "uvwaves: %s is not supported by this FMU", function);
    return fmi2Error;
}

/* A status this FMU does not have (FMI 2.0 section 4.2.3: Discard, not Error). */
static fmi2Status no_status(Slave *slave, const char *function)
{
    slave_log(slave, STATUS_DISCARD,
              "uvwaves: %s: this FMU has no status of that kind (its "
              "steps never run asynchronously)",
              function);
    return fmi2Discard;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[])
{
    BEGIN(c, fmi2GetDirectionalDerivative);
    return (fmi2Status)slave_directional_derivative(slave, vUnknown_ref, nUnknown, vKnown_ref,
                                                    nKnown, dvKnown, dvUnknown);
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    BEGIN(c, fmi2SetRealInputDerivatives);
    (void)vr, (void)nvr, (void)order, (void)value;
    return unsupported(slave, "fmi2SetRealInputDerivatives");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    BEGIN(c, fmi2GetRealOutputDerivatives);
    (void)vr, (void)nvr, (void)order, (void)value;
    return unsupported(slave, "fmi2GetRealOutputDerivatives");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    BEGIN(c, fmi2DoStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    return (fmi2Status)slave_do_step(slave, currentCommunicationPoint, communicationStepSize);
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    BEGIN(c, fmi2CancelStep);
    return unsupported(slave, "fmi2CancelStep (doStep never runs asynchronously)");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    BEGIN(c, fmi2GetStatus);
    (void)s, (void)value;
    return no_status(slave, "fmi2GetStatus");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    BEGIN(c, fmi2GetRealStatus);
    if (s != fmi2LastSuccessfulTime || value == NULL) return no_status(slave, "fmi2GetRealStatus");
    *value = slave->time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    BEGIN(c, fmi2GetIntegerStatus);
    (void)s, (void)value;
    return no_status(slave, "fmi2GetIntegerStatus");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    BEGIN(c, fmi2GetBooleanStatus);
    if (s != fmi2Terminated || value == NULL) return no_status(slave, "fmi2GetBooleanStatus");
    *value = slave_cannot_continue(slave) ? fmi2True : fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    BEGIN(c, fmi2GetStringStatus);
    (void)s, (void)value;
    return no_status(slave, "fmi2GetStringStatus");
}

/* ---- Model Exchange: the plant's 13 continuous states, no event indicators ---- */

fmi2Status fmi2EnterEventMode(fmi2Component c)
{
    BEGIN(c, fmi2EnterEventMode);
    return (fmi2Status)slave_enter_mode(slave, STATE_EVENT);
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *fmi2eventInfo)
{
    BEGIN(c, fmi2NewDiscreteStates);
    if (fmi2eventInfo == NULL) {
        slave_log(slave, STATUS_ERROR, "uvwaves: fmi2NewDiscreteStates: the event info is NULL");
        return fmi2Error;
    }
    /* no discrete states, no time events: the event iteration ends at once */
    *fmi2eventInfo = (fmi2EventInfo){.newDiscreteStatesNeeded = fmi2False,
                                     .terminateSimulation = fmi2False,
                                     .nominalsOfContinuousStatesChanged = fmi2False,
                                     .valuesOfContinuousStatesChanged = fmi2False,
                                     .nextEventTimeDefined = fmi2False,
                                     .nextEventTime = 0.0};
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c)
{
    BEGIN(c, fmi2EnterContinuousTimeMode);
    return (fmi2Status)slave_enter_mode(slave, STATE_CONTINUOUS);
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c,
                                       fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode,
                                       fmi2Boolean *terminateSimulation)
{
    BEGIN(c, fmi2CompletedIntegratorStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (enterEventMode == NULL || terminateSimulation == NULL) {
        slave_log(slave, STATUS_ERROR,
                  "uvwaves: fmi2CompletedIntegratorStep: enterEventMode or terminateSimulation is "
                  "NULL");
        return fmi2Error;
    }
    int stop = 0;
    fmi2Status status = (fmi2Status)slave_completed_integrator_step(slave, &stop);
    *enterEventMode = fmi2False;
    *terminateSimulation = stop ? fmi2True : fmi2False;
    return status;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time)
{
    BEGIN(c, fmi2SetTime);
    return (fmi2Status)slave_set_time(slave, time);
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx)
{
    BEGIN(c, fmi2SetContinuousStates);
    return (fmi2Status)slave_continuous_states(slave, (double *)x, nx, 1);
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx)
{
    BEGIN(c, fmi2GetDerivatives);
    return (fmi2Status)slave_derivatives(slave, derivatives, nx);
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni)
{
    BEGIN(c, fmi2GetEventIndicators);
    (void)eventIndicators;
    if (ni == 0) return fmi2OK;
    slave_log(slave, STATUS_ERROR,
              "uvwaves: fmi2GetEventIndicators: %zu indicators asked for; this FMU has none", ni);
    return fmi2Error;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx)
{
    BEGIN(c, fmi2GetContinuousStates);
    return (fmi2Status)slave_continuous_states(slave, x, nx, 0);
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx)
{
    BEGIN(c, fmi2GetNominalsOfContinuousStates);
    return (fmi2Status)slave_nominals(slave, x_nominal, nx);
}
