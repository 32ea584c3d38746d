/* FMI 3.0 co-simulation and Model Exchange API over slave.c (the official FMI 3.0 headers).
 *
 * The interfaces use Float64, Int32 and the independent time only; every
 * other function of the standard is exported, as hosts expect, and answers
 * with a logged Error (or OK for an empty request of an unused type).
 */
#include <stdlib.h>

#include "fmi3Functions.h"
#include "resources.h"
#include "slave.h"

typedef struct {
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback log_message;
} Host;

static void log_fmi3(Slave *slave, int status, const char *category, const char *message)
{
    Host *host = slave->host;
    if (host->log_message != NULL)
        host->log_message(host->environment, (fmi3Status)status, category, message);
}

/* The instance of ``c`` as ``slave``, in a state where ``function`` may be called. */
#define BEGIN(c, mask, function)                                                                   \
    Slave *slave = (Slave *)(c);                                                                   \
    if (slave == NULL) return fmi3Error;                                                           \
    if (!slave_allowed(slave, mask, function)) return fmi3Error

const char *fmi3GetVersion(void)
{
    return fmi3Version;
}

/* A new instance (Model Exchange or co-simulation), or NULL after one logged line. */
static fmi3Instance instantiate(fmi3String instanceName, fmi3String instantiationToken,
                                fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                int model_exchange, const char *refused,
                                fmi3InstanceEnvironment instanceEnvironment,
                                fmi3LogMessageCallback logMessage)
{
    Host *host = calloc(1, sizeof(Host));
    if (host == NULL) return NULL;
    host->environment = instanceEnvironment;
    host->log_message = logMessage;
    Slave failed = {.name = (char *)(instanceName != NULL ? instanceName : ""),
                    .host = host,
                    .logger = log_fmi3};
    char resources[RESOURCE_PATH];
    if (refused != NULL) {
        slave_log(&failed, STATUS_ERROR, "uvwaves: %s", refused);
    } else if (resource_path(resourcePath, resources, sizeof(resources)) != STATUS_OK) {
        slave_log(&failed, STATUS_ERROR, "uvwaves: resourcePath '%s' is not a folder",
                  resourcePath != NULL ? resourcePath : "(null)");
    } else {
        Slave *slave = slave_new(3, model_exchange, instanceName, resources, instantiationToken,
                                 visible, loggingOn, log_fmi3, host);
        if (slave != NULL) return slave;
    }
    free(host);
    return NULL;
}

fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate)
{
    (void)earlyReturnAllowed, (void)requiredIntermediateVariables,
        (void)nRequiredIntermediateVariables, (void)intermediateUpdate;
    return instantiate(instanceName, instantiationToken, resourcePath, visible, loggingOn, 0,
                       eventModeUsed ? "this FMU has no event mode in co-simulation" : NULL,
                       instanceEnvironment, logMessage);
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    return instantiate(instanceName, instantiationToken, resourcePath, visible, loggingOn, 1, NULL,
                       instanceEnvironment, logMessage);
}

fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)clockUpdate, (void)lockPreemption, (void)unlockPreemption;
    return instantiate(instanceName, instantiationToken, resourcePath, visible, loggingOn, 0,
                       "this FMU has no scheduled execution interface", instanceEnvironment,
                       logMessage);
}

void fmi3FreeInstance(fmi3Instance instance)
{
    Slave *slave = instance;
    if (slave == NULL) return;
    void *host = slave->host;
    slave_free(slave);
    free(host);
}

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[])
{
    BEGIN(instance, MASK_fmi3SetDebugLogging, "fmi3SetDebugLogging");
    (void)nCategories, (void)categories;
    slave->logging_on = loggingOn;
    return fmi3OK;
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    BEGIN(instance, MASK_fmi3EnterInitializationMode, "fmi3EnterInitializationMode");
    (void)toleranceDefined, (void)tolerance;
    int status = slave_setup_experiment(slave, startTime, stopTimeDefined, stopTime);
    if (status > STATUS_WARNING) return (fmi3Status)status;
    return (fmi3Status)slave_enter_initialization(slave);
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    BEGIN(instance, MASK_fmi3ExitInitializationMode, "fmi3ExitInitializationMode");
    return (fmi3Status)slave_exit_initialization(slave);
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance)
{
    BEGIN(instance, MASK_fmi3EnterStepMode, "fmi3EnterStepMode");
    return fmi3OK; /* exitInitializationMode enters Step Mode: no event mode */
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    BEGIN(instance, MASK_fmi3Terminate, "fmi3Terminate");
    return (fmi3Status)slave_terminate(slave);
}

fmi3Status fmi3Reset(fmi3Instance instance)
{
    BEGIN(instance, MASK_fmi3Reset, "fmi3Reset");
    return (fmi3Status)slave_reset(slave);
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues)
{
    BEGIN(instance, MASK_fmi3GetFloat64, "fmi3GetFloat64");
    (void)nValues;
    return (fmi3Status)slave_get(slave, UVWAVES_TYPE_REAL, valueReferences, nValueReferences,
                                 values);
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Int32 values[], size_t nValues)
{
    BEGIN(instance, MASK_fmi3GetInt32, "fmi3GetInt32");
    (void)nValues;
    return (fmi3Status)slave_get(slave, UVWAVES_TYPE_INTEGER, valueReferences, nValueReferences,
                                 values);
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues)
{
    BEGIN(instance, MASK_fmi3SetFloat64, "fmi3SetFloat64");
    (void)nValues;
    return (fmi3Status)slave_set(slave, UVWAVES_TYPE_REAL, valueReferences, nValueReferences,
                                 values);
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Int32 values[], size_t nValues)
{
    BEGIN(instance, MASK_fmi3SetInt32, "fmi3SetInt32");
    (void)nValues;
    return (fmi3Status)slave_set(slave, UVWAVES_TYPE_INTEGER, valueReferences, nValueReferences,
                                 values);
}

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    BEGIN(instance, MASK_fmi3GetFMUState, "fmi3GetFMUState");
    return (fmi3Status)slave_get_state(slave, FMUState);
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{
    BEGIN(instance, MASK_fmi3SetFMUState, "fmi3SetFMUState");
    return (fmi3Status)slave_set_state(slave, FMUState);
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    BEGIN(instance, MASK_fmi3FreeFMUState, "fmi3FreeFMUState");
    return (fmi3Status)slave_free_state(slave, FMUState);
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size)
{
    BEGIN(instance, MASK_fmi3SerializedFMUStateSize, "fmi3SerializedFMUStateSize");
    return (fmi3Status)slave_serialized_size(slave, FMUState, size);
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState,
                                 fmi3Byte serializedState[], size_t size)
{
    BEGIN(instance, MASK_fmi3SerializeFMUState, "fmi3SerializeFMUState");
    return (fmi3Status)slave_serialize(slave, FMUState, (char *)serializedState, size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[],
                                   size_t size, fmi3FMUState *FMUState)
{
    BEGIN(instance, MASK_fmi3DeserializeFMUState, "fmi3DeserializeFMUState");
    return (fmi3Status)slave_deserialize(slave, (const char *)serializedState, size, FMUState);
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    BEGIN(instance, MASK_fmi3DoStep, "fmi3DoStep");
    (void)noSetFMUStatePriorToCurrentPoint;
    int status = slave_do_step(slave, currentCommunicationPoint, communicationStepSize);
    if (eventHandlingNeeded != NULL) *eventHandlingNeeded = fmi3False;
    if (terminateSimulation != NULL)
        *terminateSimulation = slave_cannot_continue(slave) ? fmi3True : fmi3False;
    if (earlyReturn != NULL) *earlyReturn = fmi3False;
    if (lastSuccessfulTime != NULL) *lastSuccessfulTime = slave->time;
    return (fmi3Status)status;
}

/* ---- what these FMUs do not have ---------------------------------------- */

static fmi3Status unsupported(fmi3Instance instance, const char *function)
{
    if (instance == NULL) return fmi3Error;
    slave_log(instance, STATUS_ERROR, "uvwaves: %s is not supported by this FMU", function);
    return fmi3Error;
}

static fmi3Status no_variables(fmi3Instance instance, int mask, const char *function, size_t n,
                               const char *type)
{
    BEGIN(instance, mask, function);
    if (n == 0) return fmi3OK;
    slave_log(slave, STATUS_ERROR, "uvwaves: this FMU has no %s variables", type);
    return fmi3Error;
}

#define UNSUPPORTED(name, parameters)                                                              \
    fmi3Status name parameters                                                                     \
    {                                                                                              \
        return unsupported(instance, #name);                                                       \
    }

#define NO_GETTER(name, type, ctype)                                                               \
    fmi3Status name(fmi3Instance instance, const fmi3ValueReference valueReferences[],             \
                    size_t nValueReferences, ctype values[], size_t nValues)                       \
    {                                                                                              \
        return no_variables(instance, MASK_NO_GETTER, #name, nValueReferences, type);              \
    }

#define NO_SETTER(name, type, ctype)                                                               \
    fmi3Status name(fmi3Instance instance, const fmi3ValueReference valueReferences[],             \
                    size_t nValueReferences, const ctype values[], size_t nValues)                 \
    {                                                                                              \
        return no_variables(instance, MASK_NO_SETTER, #name, nValueReferences, type);              \
    }

NO_GETTER(fmi3GetFloat32, "Float32", fmi3Float32)
NO_GETTER(fmi3GetInt8, "Int8", fmi3Int8)
NO_GETTER(fmi3GetUInt8, "UInt8", fmi3UInt8)
NO_GETTER(fmi3GetInt16, "Int16", fmi3Int16)
NO_GETTER(fmi3GetUInt16, "UInt16", fmi3UInt16)
NO_GETTER(fmi3GetUInt32, "UInt32", fmi3UInt32)
NO_GETTER(fmi3GetInt64, "Int64", fmi3Int64)
NO_GETTER(fmi3GetUInt64, "UInt64", fmi3UInt64)
NO_GETTER(fmi3GetBoolean, "Boolean", fmi3Boolean)
NO_GETTER(fmi3GetString, "String", fmi3String)
NO_SETTER(fmi3SetFloat32, "Float32", fmi3Float32)
NO_SETTER(fmi3SetInt8, "Int8", fmi3Int8)
NO_SETTER(fmi3SetUInt8, "UInt8", fmi3UInt8)
NO_SETTER(fmi3SetInt16, "Int16", fmi3Int16)
NO_SETTER(fmi3SetUInt16, "UInt16", fmi3UInt16)
NO_SETTER(fmi3SetUInt32, "UInt32", fmi3UInt32)
NO_SETTER(fmi3SetInt64, "Int64", fmi3Int64)
NO_SETTER(fmi3SetUInt64, "UInt64", fmi3UInt64)
NO_SETTER(fmi3SetBoolean, "Boolean", fmi3Boolean)
NO_SETTER(fmi3SetString, "String", fmi3String)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, size_t valueSizes[], fmi3Binary values[],
                         size_t nValues)
{
    return no_variables(instance, MASK_NO_GETTER, "fmi3GetBinary", nValueReferences, "Binary");
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues)
{
    return no_variables(instance, MASK_NO_SETTER, "fmi3SetBinary", nValueReferences, "Binary");
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Clock values[])
{
    return no_variables(instance, MASK_NO_GETTER, "fmi3GetClock", nValueReferences, "Clock");
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Clock values[])
{
    return no_variables(instance, MASK_NO_SETTER, "fmi3SetClock", nValueReferences, "Clock");
}

UNSUPPORTED(fmi3EnterConfigurationMode, (fmi3Instance instance))
UNSUPPORTED(fmi3ExitConfigurationMode, (fmi3Instance instance))
UNSUPPORTED(fmi3EvaluateDiscreteStates, (fmi3Instance instance))
UNSUPPORTED(fmi3GetNumberOfVariableDependencies,
            (fmi3Instance instance, fmi3ValueReference valueReference, size_t *nDependencies))
UNSUPPORTED(fmi3GetVariableDependencies,
            (fmi3Instance instance, fmi3ValueReference dependent,
             size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
             size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[],
             size_t nDependencies))
UNSUPPORTED(fmi3GetAdjointDerivative,
            (fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
             const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
             size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity))
UNSUPPORTED(fmi3GetIntervalDecimal,
            (fmi3Instance instance, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[]))
UNSUPPORTED(fmi3GetIntervalFraction,
            (fmi3Instance instance, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
             fmi3IntervalQualifier qualifiers[]))
UNSUPPORTED(fmi3GetShiftDecimal, (fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, fmi3Float64 shifts[]))
UNSUPPORTED(fmi3GetShiftFraction,
            (fmi3Instance instance, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[]))
UNSUPPORTED(fmi3SetIntervalDecimal,
            (fmi3Instance instance, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, const fmi3Float64 intervals[]))
UNSUPPORTED(fmi3SetIntervalFraction,
            (fmi3Instance instance, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]))
UNSUPPORTED(fmi3SetShiftDecimal, (fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, const fmi3Float64 shifts[]))
UNSUPPORTED(fmi3SetShiftFraction,
            (fmi3Instance instance, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]))
UNSUPPORTED(fmi3GetOutputDerivatives,
            (fmi3Instance instance, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[],
             size_t nValues))
UNSUPPORTED(fmi3ActivateModelPartition,
            (fmi3Instance instance, fmi3ValueReference clockReference, fmi3Float64 activationTime))

/* ---- Model Exchange: the plant's 13 continuous states, no event indicators ---- */

fmi3Status fmi3EnterEventMode(fmi3Instance instance)
{
    BEGIN(instance, MASK_fmi3EnterEventMode, "fmi3EnterEventMode");
    return (fmi3Status)slave_enter_mode(slave, STATE_EVENT);
}

/* No discrete states, no time events: the event iteration ends at once. */
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime)
{
    BEGIN(instance, MASK_fmi3UpdateDiscreteStates, "fmi3UpdateDiscreteStates");
    fmi3Boolean *flags[] = {discreteStatesNeedUpdate, terminateSimulation,
                            nominalsOfContinuousStatesChanged, valuesOfContinuousStatesChanged,
                            nextEventTimeDefined};
    for (size_t i = 0; i < sizeof(flags) / sizeof(*flags); ++i)
        if (flags[i] != NULL) *flags[i] = fmi3False;
    if (nextEventTime != NULL) *nextEventTime = 0.0;
    return fmi3OK;
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance)
{
    BEGIN(instance, MASK_fmi3EnterContinuousTimeMode, "fmi3EnterContinuousTimeMode");
    return (fmi3Status)slave_enter_mode(slave, STATE_CONTINUOUS);
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                       fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode,
                                       fmi3Boolean *terminateSimulation)
{
    BEGIN(instance, MASK_fmi3CompletedIntegratorStep, "fmi3CompletedIntegratorStep");
    (void)noSetFMUStatePriorToCurrentPoint;
    int stop = 0;
    fmi3Status status = (fmi3Status)slave_completed_integrator_step(slave, &stop);
    if (enterEventMode != NULL) *enterEventMode = fmi3False;
    if (terminateSimulation != NULL) *terminateSimulation = stop ? fmi3True : fmi3False;
    return status;
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time)
{
    BEGIN(instance, MASK_fmi3SetTime, "fmi3SetTime");
    return (fmi3Status)slave_set_time(slave, time);
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates)
{
    BEGIN(instance, MASK_fmi3SetContinuousStates, "fmi3SetContinuousStates");
    return (fmi3Status)slave_continuous_states(slave, (double *)continuousStates, nContinuousStates,
                                               1);
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates)
{
    BEGIN(instance, MASK_fmi3GetContinuousStateDerivatives, "fmi3GetContinuousStateDerivatives");
    return (fmi3Status)slave_derivatives(slave, derivatives, nContinuousStates);
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[],
                                  size_t nEventIndicators)
{
    BEGIN(instance, MASK_fmi3GetEventIndicators, "fmi3GetEventIndicators");
    (void)eventIndicators;
    if (nEventIndicators == 0) return fmi3OK;
    slave_log(slave, STATUS_ERROR,
              "uvwaves: fmi3GetEventIndicators: %zu indicators asked for; this FMU has none",
              nEventIndicators);
    return fmi3Error;
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[],
                                   size_t nContinuousStates)
{
    BEGIN(instance, MASK_fmi3GetContinuousStates, "fmi3GetContinuousStates");
    return (fmi3Status)slave_continuous_states(slave, continuousStates, nContinuousStates, 0);
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                             size_t nContinuousStates)
{
    BEGIN(instance, MASK_fmi3GetNominalsOfContinuousStates, "fmi3GetNominalsOfContinuousStates");
    return (fmi3Status)slave_nominals(slave, nominals, nContinuousStates);
}

/* The counts a Model Exchange host sizes its arrays with. */
static fmi3Status count(fmi3Instance instance, int mask, const char *function, size_t *n,
                        size_t value)
{
    BEGIN(instance, mask, function);
    if (n == NULL) {
        slave_log(slave, STATUS_ERROR, "uvwaves: %s: the count's pointer is NULL", function);
        return fmi3Error;
    }
    *n = value;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators)
{
    return count(instance, MASK_fmi3GetNumberOfEventIndicators, "fmi3GetNumberOfEventIndicators",
                 nEventIndicators, 0);
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates)
{
    return count(instance, MASK_fmi3GetNumberOfContinuousStates, "fmi3GetNumberOfContinuousStates",
                 nContinuousStates, UVWAVES_STATE_SIZE);
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                        size_t nUnknowns, const fmi3ValueReference knowns[],
                                        size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                        fmi3Float64 sensitivity[], size_t nSensitivity)
{
    BEGIN(instance, MASK_fmi3GetDirectionalDerivative, "fmi3GetDirectionalDerivative");
    if (nSeed != nKnowns || nSensitivity != nUnknowns) {
        slave_log(slave, STATUS_ERROR,
                  "uvwaves: fmi3GetDirectionalDerivative: %zu seeds for %zu knowns, %zu "
                  "sensitivities for %zu unknowns (this FMU's variables are scalars)",
                  nSeed, nKnowns, nSensitivity, nUnknowns);
        return fmi3Error;
    }
    return (fmi3Status)slave_directional_derivative(slave, unknowns, nUnknowns, knowns, nKnowns,
                                                    seed, sensitivity);
}
