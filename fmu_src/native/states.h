/* FMI's statuses, and its co-simulation and Model Exchange states, a bit each, so that every
 * entry point states where it may be called as one mask, and the tables of those masks for FMI
 * 2.0 (co-simulation, section 4.2.4: fmi2.c and the C FMUs; Model Exchange, section 3.2.3) and
 * FMI 3.0 (co-simulation, section 4.3; Model Exchange, section 3.2: fmi3.c), side by side. These
 * FMUs never run a step asynchronously, so they have no StepInProgress or StepCanceled state;
 * Terminate is also taken in the Error state (it only ends the instance, and hosts call it whatever
 * happened). Header only: a C FMU includes it without the library.
 */
#ifndef UVWAVES_STATES_H
#define UVWAVES_STATES_H

#include <stddef.h>
#include <string.h>

/* FMI's statuses, which every function of the native library returns. */
enum { STATUS_OK = 0, STATUS_WARNING = 1, STATUS_DISCARD = 2, STATUS_ERROR = 3, STATUS_FATAL = 4 };

enum {
    STATE_INSTANTIATED = 1 << 0,
    STATE_INITIALIZATION = 1 << 1,
    STATE_STEP_COMPLETE = 1 << 2, /* FMI 3.0: Step Mode */
    STATE_STEP_FAILED = 1 << 3,   /* a doStep was refused and the instance cannot go on
                                     (FMI 3.0: Step Discarded) */
    STATE_TERMINATED = 1 << 4,
    STATE_ERROR = 1 << 5,      /* initialization failed or the model's state is lost */
    STATE_EVENT = 1 << 6,      /* Model Exchange: Event Mode */
    STATE_CONTINUOUS = 1 << 7, /* Model Exchange: Continuous-Time Mode */
};
#define STATES_ALL                                                                                 \
    (STATE_INSTANTIATED | STATE_INITIALIZATION | STATE_STEP_COMPLETE | STATE_STEP_FAILED |         \
     STATE_TERMINATED | STATE_ERROR | STATE_EVENT | STATE_CONTINUOUS)
/* where a Model Exchange instance has its model initialized */
#define STATES_EXCHANGE (STATE_EVENT | STATE_CONTINUOUS)
/* A function of one interface alone (a bit beyond the states): refused in an
 * instance of the other whatever its state. */
#define ONLY_COSIMULATION (1 << 16)
#define ONLY_EXCHANGE (1 << 17)
/* the states an instance of each interface can be in (the "allowed in" a message lists) */
#define STATES_COSIMULATION (STATES_ALL & ~STATES_EXCHANGE)
#define STATES_MODEL_EXCHANGE (STATES_ALL & ~(STATE_STEP_COMPLETE | STATE_STEP_FAILED))

#define FMI2_READABLE                                                                              \
    (STATE_INITIALIZATION | STATE_STEP_COMPLETE | STATE_STEP_FAILED | STATE_TERMINATED |           \
     STATE_ERROR | STATES_EXCHANGE)
#define FMI2_WRITABLE                                                                              \
    (STATE_INSTANTIATED | STATE_INITIALIZATION | STATE_STEP_COMPLETE | STATES_EXCHANGE)
#define FMI2_STEPPED (STATE_STEP_COMPLETE | STATE_STEP_FAILED | STATE_TERMINATED)
#define MASK_fmi2SetDebugLogging STATES_ALL
#define MASK_fmi2SetupExperiment STATE_INSTANTIATED
#define MASK_fmi2EnterInitializationMode STATE_INSTANTIATED
#define MASK_fmi2ExitInitializationMode STATE_INITIALIZATION
#define MASK_fmi2Terminate (STATE_STEP_COMPLETE | STATE_STEP_FAILED | STATE_ERROR | STATES_EXCHANGE)
#define MASK_fmi2Reset STATES_ALL
#define MASK_fmi2GetReal FMI2_READABLE
#define MASK_fmi2GetInteger FMI2_READABLE
#define MASK_fmi2GetBoolean FMI2_READABLE
#define MASK_fmi2GetString FMI2_READABLE
#define MASK_fmi2SetReal FMI2_WRITABLE
#define MASK_fmi2SetInteger FMI2_WRITABLE
#define MASK_fmi2SetBoolean FMI2_WRITABLE
#define MASK_fmi2SetString FMI2_WRITABLE
#define MASK_fmi2GetFMUstate STATES_ALL
#define MASK_fmi2SetFMUstate STATES_ALL
#define MASK_fmi2FreeFMUstate STATES_ALL
#define MASK_fmi2SerializedFMUstateSize STATES_ALL
#define MASK_fmi2SerializeFMUstate STATES_ALL
#define MASK_fmi2DeSerializeFMUstate STATES_ALL
#define MASK_fmi2GetDirectionalDerivative FMI2_READABLE
#define MASK_fmi2SetRealInputDerivatives (FMI2_WRITABLE | ONLY_COSIMULATION)
#define MASK_fmi2GetRealOutputDerivatives (FMI2_STEPPED | STATE_ERROR | ONLY_COSIMULATION)
#define MASK_fmi2DoStep (STATE_STEP_COMPLETE | ONLY_COSIMULATION)
#define MASK_fmi2CancelStep ONLY_COSIMULATION
#define MASK_fmi2GetStatus (FMI2_STEPPED | ONLY_COSIMULATION)
#define MASK_fmi2GetRealStatus (FMI2_STEPPED | ONLY_COSIMULATION)
#define MASK_fmi2GetIntegerStatus (FMI2_STEPPED | ONLY_COSIMULATION)
#define MASK_fmi2GetBooleanStatus (FMI2_STEPPED | ONLY_COSIMULATION)
#define MASK_fmi2GetStringStatus (FMI2_STEPPED | ONLY_COSIMULATION)
/* Model Exchange (section 3.2.3's table) */
#define MASK_fmi2EnterEventMode (STATES_EXCHANGE | ONLY_EXCHANGE)
#define MASK_fmi2NewDiscreteStates (STATE_EVENT | ONLY_EXCHANGE)
#define MASK_fmi2EnterContinuousTimeMode (STATE_EVENT | ONLY_EXCHANGE)
#define MASK_fmi2CompletedIntegratorStep (STATE_CONTINUOUS | ONLY_EXCHANGE)
#define MASK_fmi2SetTime (STATES_EXCHANGE | ONLY_EXCHANGE)
#define MASK_fmi2SetContinuousStates (STATE_CONTINUOUS | ONLY_EXCHANGE)
#define MASK_fmi2GetEventIndicators                                                                \
    (STATE_INITIALIZATION | STATES_EXCHANGE | STATE_TERMINATED | STATE_ERROR | ONLY_EXCHANGE)
#define MASK_fmi2GetContinuousStates MASK_fmi2GetEventIndicators
#define MASK_fmi2GetDerivatives (STATES_EXCHANGE | STATE_TERMINATED | STATE_ERROR | ONLY_EXCHANGE)
#define MASK_fmi2GetNominalsOfContinuousStates                                                     \
    (STATE_INSTANTIATED | STATES_EXCHANGE | STATE_TERMINATED | STATE_ERROR | ONLY_EXCHANGE)

/* Where each entry may be called: FMI 3.0's co-simulation state machine
 * (section 4.3) for an FMU without event mode or clocks (StepComplete is Step
 * Mode, StepFailed Step Discarded), with Terminate also taken after an Error
 * (it only ends the instance, and hosts call it whatever happened). */
#define FMI3_READABLE STATES_ALL
#define FMI3_WRITABLE                                                                              \
    (STATE_INSTANTIATED | STATE_INITIALIZATION | STATE_STEP_COMPLETE | STATES_EXCHANGE)
#define MASK_fmi3SetDebugLogging STATES_ALL
#define MASK_fmi3EnterInitializationMode STATE_INSTANTIATED
#define MASK_fmi3ExitInitializationMode STATE_INITIALIZATION
#define MASK_fmi3EnterStepMode (STATE_STEP_COMPLETE | ONLY_COSIMULATION)
#define MASK_fmi3Terminate (STATE_STEP_COMPLETE | STATE_STEP_FAILED | STATE_ERROR | STATES_EXCHANGE)
#define MASK_fmi3Reset STATES_ALL
#define MASK_fmi3GetFloat64 FMI3_READABLE
#define MASK_fmi3GetInt32 FMI3_READABLE
#define MASK_fmi3SetFloat64 FMI3_WRITABLE
#define MASK_fmi3SetInt32 FMI3_WRITABLE
#define MASK_fmi3GetFMUState STATES_ALL
#define MASK_fmi3SetFMUState STATES_ALL
#define MASK_fmi3FreeFMUState STATES_ALL
#define MASK_fmi3SerializedFMUStateSize STATES_ALL
#define MASK_fmi3SerializeFMUState STATES_ALL
#define MASK_fmi3DeserializeFMUState STATES_ALL
#define MASK_fmi3DoStep (STATE_STEP_COMPLETE | ONLY_COSIMULATION)
/* Model Exchange (section 3.2's state machine, no event indicators) */
#define FMI3_EVALUATED (STATE_INITIALIZATION | STATES_EXCHANGE | STATE_TERMINATED | ONLY_EXCHANGE)
#define MASK_fmi3EnterEventMode (STATE_CONTINUOUS | ONLY_EXCHANGE)
#define MASK_fmi3UpdateDiscreteStates (STATE_EVENT | ONLY_EXCHANGE)
#define MASK_fmi3EnterContinuousTimeMode (STATE_EVENT | ONLY_EXCHANGE)
#define MASK_fmi3CompletedIntegratorStep (STATE_CONTINUOUS | ONLY_EXCHANGE)
#define MASK_fmi3SetTime (STATES_EXCHANGE | ONLY_EXCHANGE)
#define MASK_fmi3SetContinuousStates (STATE_CONTINUOUS | ONLY_EXCHANGE)
#define MASK_fmi3GetContinuousStateDerivatives FMI3_EVALUATED
#define MASK_fmi3GetEventIndicators FMI3_EVALUATED
#define MASK_fmi3GetContinuousStates FMI3_EVALUATED
#define MASK_fmi3GetNominalsOfContinuousStates FMI3_EVALUATED
#define MASK_fmi3GetDirectionalDerivative                                                          \
    (STATE_INITIALIZATION | STATE_STEP_COMPLETE | STATES_EXCHANGE | STATE_TERMINATED)
#define MASK_fmi3GetNumberOfEventIndicators (STATES_ALL | ONLY_EXCHANGE)
#define MASK_fmi3GetNumberOfContinuousStates (STATES_ALL | ONLY_EXCHANGE)
/* the getters and setters of types these FMUs have no variables of */
#define MASK_NO_GETTER FMI3_READABLE
#define MASK_NO_SETTER FMI3_WRITABLE

/* A state's name in FMI ``fmi`` (2 or 3: Step Mode and Step Discarded). */
static inline const char *state_name(int state, int fmi)
{
    switch (state) {
    case STATE_INSTANTIATED: return "Instantiated";
    case STATE_INITIALIZATION: return "InitializationMode";
    case STATE_STEP_COMPLETE: return fmi == 3 ? "StepMode" : "StepComplete";
    case STATE_STEP_FAILED: return fmi == 3 ? "StepDiscarded" : "StepFailed";
    case STATE_TERMINATED: return "Terminated";
    case STATE_ERROR: return "Error";
    case STATE_EVENT: return "EventMode";
    case STATE_CONTINUOUS: return "ContinuousTimeMode";
    default: return "?";
    }
}

/* The names of the states of ``mask``, comma separated, into ``text`` ("no
 * state" for none): the "allowed in" of a refused call's message. */
static inline void state_names(int mask, int fmi, char *text, size_t size)
{
    text[0] = '\0';
    for (int state = STATE_INSTANTIATED; state & STATES_ALL; state <<= 1) {
        if (!(state & mask)) continue;
        if (text[0] != '\0') strncat(text, ", ", size - strlen(text) - 1);
        strncat(text, state_name(state, fmi), size - strlen(text) - 1);
    }
    if (text[0] == '\0') strncat(text, "no state", size - 1);
}

#endif
