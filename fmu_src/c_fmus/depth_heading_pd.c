/*
 * DepthHeadingPDC: the paper's PD depth and heading controller (eq. 8) as an
 * FMI 2.0 co-simulation FMU written in C, with no Python inside: the kind of
 * controller FMU other toolchains (Simulink, Modelica tools) export.
 *
 * Its interface is DepthHeadingPD's (uvwaves_fmi.interfaces.CONTROLLER_VARIABLES):
 * orchestrator/toolchain/build.py writes the value references, start values and the
 * parameters' checks into variables.h and the modelDescription from the same
 * description, so the two FMUs cannot drift apart. The law is uvwaves.control.pd_law, operation for
 * operation (the tests hold the two to 1e-12 over the natural seaway).
 *
 * What it lacks, on purpose, as such FMUs often do: no FMU state (get, set,
 * serialize return fmi2Error) and no variable communication step size (a
 * doStep whose size differs from the first one's returns fmi2Error).
 * Messages never contain a percent sign: a host may use them as a format.
 */

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* states.h: FMI 2.0's states and where each call is allowed, as the project's native library
 * checks them; variables.h, written by orchestrator/toolchain/build.py: VR_<name>, N_VARIABLES,
 * START_VALUES, GUID, and the parameters' checks CHECKS (N_CHECKS, NOT_FINITE). */
#include "fmi2Functions.h"
#include "states.h"
#include "variables.h"

typedef struct {
    fmi2CallbackFunctions callbacks;
    char *name;
    int logging;
    int phase; /* one STATE_* */
    double values[N_VARIABLES];
    double step_size; /* of the first doStep; 0 before it */
    double time;      /* the last communication point reached */
    int bad_input;    /* an input was not finite at the last evaluation */
} Instance;

static void log_message(Instance *instance, fmi2Status status, const char *category,
                        const char *format, ...)
{
    char text[512];
    va_list arguments;
    va_start(arguments, format);
    vsnprintf(text, sizeof text, format, arguments);
    va_end(arguments);
    for (char *c = text; *c; ++c)
        if (*c == '%') *c = '_';
    if (instance->callbacks.logger && (instance->logging || status != fmi2OK))
        instance->callbacks.logger(instance->callbacks.componentEnvironment, instance->name, status,
                                   category, text);
}

/* 1 when the instance is in one of the ``allowed_states``; else 0 after one logged line. */
static int allowed(Instance *instance, int allowed_states, const char *call)
{
    if (instance->phase & allowed_states) return 1;
    char where[160];
    state_names(allowed_states & STATES_COSIMULATION, 2, where, sizeof where);
    log_message(instance, fmi2Error, "logStatusError",
                "%s is not allowed in state %s; it is "
                "allowed in: %s",
                call, state_name(instance->phase, 2), where);
    return 0;
}

/* The instance of ``c``, in a phase where ``call`` may be made. */
#define BEGIN(c, call)                                                                             \
    Instance *instance = (Instance *)(c);                                                          \
    if (!instance) return fmi2Error;                                                               \
    if (!allowed(instance, MASK_##call, #call)) return fmi2Error

/* --- the law: uvwaves.control.pd_law with its helpers -------------------- */

static double saturate(double value, double limit)
{
    return fmin(limit, fmax(-limit, value));
}

static double wrap_angle(double angle)
{
    const double two_pi = 2.0 * M_PI;
    /* Python's round() rounds half to even, as nearbyint does by default */
    double wrapped = angle - two_pi * nearbyint(angle / two_pi);
    if (wrapped <= -M_PI) return wrapped + two_pi;
    return wrapped > M_PI ? wrapped - two_pi : wrapped;
}

static void update_outputs(Instance *instance)
{
    double *v = instance->values;
    static const int inputs[] = {VR_z, VR_phi, VR_theta, VR_psi, VR_q, VR_r};
    for (size_t i = 0; i < sizeof inputs / sizeof inputs[0]; ++i) {
        if (!isfinite(v[inputs[i]])) { /* keep the last good commands */
            instance->bad_input = 1;
            return;
        }
    }
    instance->bad_input = 0;
    double phi = v[VR_phi], theta = v[VR_theta], q = v[VR_q], r = v[VR_r];
    double lateral = q * sin(phi) + r * cos(phi);
    double theta_rate = q * cos(phi) - r * sin(phi);
    double psi_rate = lateral / cos(theta);
    double theta_target =
        atan((v[VR_z] - v[VR_depth_setpoint]) / (v[VR_look_ahead] * v[VR_vehicle_length]));
    double tau_theta = v[VR_kp_pitch] * (theta_target - theta) - v[VR_kd_pitch] * theta_rate;
    double tau_psi =
        v[VR_kp_yaw] * wrap_angle(v[VR_heading_setpoint] - v[VR_psi]) - v[VR_kd_yaw] * psi_rate;
    v[VR_thrust] = v[VR_thrust_command];
    v[VR_fin_pitch_moment] = saturate(tau_theta, v[VR_moment_limit]);
    v[VR_fin_yaw_moment] = saturate(tau_psi, v[VR_moment_limit]);
}

/* The parameter checks of uvwaves.DepthHeadingPD (CHECKS, from its fields'
 * ranges): 1 and a logged reason when one fails. */
static int invalid_parameters(Instance *instance)
{
    for (size_t i = 0; i < N_CHECKS; ++i) {
        const Check *check = &CHECKS[i];
        double value = instance->values[check->vr];
        int bad = !isfinite(value) || (check->above ? value <= check->low : value < check->low) ||
                  value > check->high;
        if (bad) {
            log_message(instance, fmi2Error, "logStatusError",
                        "parameter '%s' = %.17g is not allowed: %s", check->name, value,
                        isfinite(value) ? check->allowed : NOT_FINITE);
            return 1;
        }
    }
    return 0;
}

static int is_parameter(fmi2ValueReference vr)
{
    return vr >= VR_depth_setpoint;
}
static int is_output(fmi2ValueReference vr)
{
    return vr == VR_thrust || vr == VR_fin_pitch_moment || vr == VR_fin_yaw_moment;
}

/* --- FMI 2.0 ---------------------------------------------------------------- */

const char *fmi2GetTypesPlatform(void)
{
    return fmi2TypesPlatform;
}
const char *fmi2GetVersion(void)
{
    return fmi2Version;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *callbacks, fmi2Boolean visible,
                              fmi2Boolean logging)
{
    Instance probe = {.name = (char *)name, .logging = 1};
    if (callbacks) probe.callbacks = *callbacks;
    if (type != fmi2CoSimulation) {
        log_message(&probe, fmi2Error, "logStatusError",
                    "instantiate: only co-simulation is supported");
        return NULL;
    }
    if (!guid || strcmp(guid, GUID) != 0) {
        log_message(&probe, fmi2Error, "logStatusError",
                    "instantiate: GUID '%s' is not this FMU's '%s'", guid ? guid : "", GUID);
        return NULL;
    }
    Instance *instance = calloc(1, sizeof *instance);
    if (!instance) return NULL;
    instance->callbacks = probe.callbacks;
    instance->name = strdup(name ? name : "");
    instance->logging = logging;
    memcpy(instance->values, START_VALUES, sizeof instance->values);
    instance->phase = STATE_INSTANTIATED;
    return instance;
}

void fmi2FreeInstance(fmi2Component c)
{
    Instance *instance = c;
    if (!instance) return;
    free(instance->name);
    free(instance);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[])
{
    BEGIN(c, fmi2SetDebugLogging);
    instance->logging = on;
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolerance_defined, fmi2Real tolerance,
                               fmi2Real start, fmi2Boolean stop_defined, fmi2Real stop)
{
    BEGIN(c, fmi2SetupExperiment);
    instance->time = start;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    BEGIN(c, fmi2EnterInitializationMode);
    instance->phase = STATE_INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    BEGIN(c, fmi2ExitInitializationMode);
    if (invalid_parameters(instance)) {
        instance->phase = STATE_ERROR;
        return fmi2Error;
    }
    update_outputs(instance);
    instance->phase = STATE_STEP_COMPLETE;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    BEGIN(c, fmi2Terminate);
    instance->phase = STATE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    BEGIN(c, fmi2Reset);
    memcpy(instance->values, START_VALUES, sizeof instance->values);
    instance->phase = STATE_INSTANTIATED;
    instance->step_size = 0.0;
    instance->time = 0.0;
    instance->bad_input = 0;
    return fmi2OK;
}

static int check_references(Instance *instance, const fmi2ValueReference vr[], size_t n,
                            const void *values, const char *call)
{
    if (n > 0 && (!vr || !values)) {
        log_message(instance, fmi2Error, "logStatusError", "%s: NULL arrays for %u values", call,
                    (unsigned)n);
        return 1;
    }
    for (size_t i = 0; i < n; ++i) {
        if (vr[i] >= N_VARIABLES) {
            log_message(instance, fmi2Error, "logStatusError",
                        "%s: no variable has value reference %u", call, (unsigned)vr[i]);
            return 1;
        }
    }
    return 0;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[])
{
    BEGIN(c, fmi2GetReal);
    if (check_references(instance, vr, n, value, "fmi2GetReal")) return fmi2Error;
    for (size_t i = 0; i < n; ++i) value[i] = instance->values[vr[i]];
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       const fmi2Real value[])
{
    BEGIN(c, fmi2SetReal);
    if (check_references(instance, vr, n, value, "fmi2SetReal")) return fmi2Error;
    for (size_t i = 0; i < n; ++i) {
        if (is_output(vr[i]) || (is_parameter(vr[i]) && instance->phase == STATE_STEP_COMPLETE)) {
            log_message(instance, fmi2Error, "logStatusError",
                        "fmi2SetReal: value reference %u is %s", (unsigned)vr[i],
                        is_output(vr[i]) ? "an output"
                                         : "a fixed parameter, set after "
                                           "initialization");
            return fmi2Error;
        }
    }
    for (size_t i = 0; i < n; ++i) instance->values[vr[i]] = value[i];
    if (instance->phase == STATE_STEP_COMPLETE) update_outputs(instance); /* direct feedthrough */
    return fmi2OK;
}

static fmi2Status no_such_variables(fmi2Component c, int mask, size_t n, const char *call)
{
    Instance *instance = c;
    if (!instance) return fmi2Error;
    if (!allowed(instance, mask, call)) return fmi2Error;
    if (n == 0) return fmi2OK;
    log_message(c, fmi2Error, "logStatusError", "%s: this FMU has only Real variables", call);
    return fmi2Error;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Integer value[])
{
    return no_such_variables(c, MASK_fmi2GetInteger, n, "fmi2GetInteger");
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Boolean value[])
{
    return no_such_variables(c, MASK_fmi2GetBoolean, n, "fmi2GetBoolean");
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                         fmi2String value[])
{
    return no_such_variables(c, MASK_fmi2GetString, n, "fmi2GetString");
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Integer value[])
{
    return no_such_variables(c, MASK_fmi2SetInteger, n, "fmi2SetInteger");
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Boolean value[])
{
    return no_such_variables(c, MASK_fmi2SetBoolean, n, "fmi2SetBoolean");
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                         const fmi2String value[])
{
    return no_such_variables(c, MASK_fmi2SetString, n, "fmi2SetString");
}

static fmi2Status unsupported(fmi2Component c, int mask, const char *call)
{
    if (!c) return fmi2Error;
    if (!allowed(c, mask, call)) return fmi2Error;
    log_message(c, fmi2Error, "logStatusError",
                "%s: not supported by this FMU (see its modelDescription's capabilities)", call);
    return fmi2Error;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    return unsupported(c, MASK_fmi2GetFMUstate, "fmi2GetFMUstate");
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    return unsupported(c, MASK_fmi2SetFMUstate, "fmi2SetFMUstate");
}
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    return unsupported(c, MASK_fmi2FreeFMUstate, "fmi2FreeFMUstate");
}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size)
{
    return unsupported(c, MASK_fmi2SerializedFMUstateSize, "fmi2SerializedFMUstateSize");
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size)
{
    return unsupported(c, MASK_fmi2SerializeFMUstate, "fmi2SerializeFMUstate");
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size,
                                   fmi2FMUstate *state)
{
    return unsupported(c, MASK_fmi2DeSerializeFMUstate, "fmi2DeSerializeFMUstate");
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference unknowns[],
                                        size_t n_unknowns, const fmi2ValueReference knowns[],
                                        size_t n_knowns, const fmi2Real seed[],
                                        fmi2Real derivative[])
{
    return unsupported(c, MASK_fmi2GetDirectionalDerivative, "fmi2GetDirectionalDerivative");
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    return unsupported(c, MASK_fmi2SetRealInputDerivatives, "fmi2SetRealInputDerivatives");
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real value[])
{
    return unsupported(c, MASK_fmi2GetRealOutputDerivatives, "fmi2GetRealOutputDerivatives");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real time, fmi2Real step, fmi2Boolean no_prior)
{
    BEGIN(c, fmi2DoStep);
    if (!(step > 0.0) || !isfinite(step)) {
        log_message(instance, fmi2Error, "logStatusError",
                    "doStep at t = %.17g s refused: step size %.17g must be > 0", time, step);
        return fmi2Error;
    }
    if (instance->step_size == 0.0) {
        instance->step_size = step;
    } else if (fabs(step - instance->step_size) > 1e-12 * instance->step_size) {
        log_message(instance, fmi2Error, "logStatusError",
                    "doStep at t = %.17g s refused: step size %.17g s differs from the first, "
                    "%.17g s, and this FMU cannot handle a variable communication step size",
                    time, step, instance->step_size);
        return fmi2Error;
    }
    if (instance->bad_input) {
        log_message(instance, fmi2Discard, "logStatusDiscard",
                    "doStep at t = %.17g s refused: an input is not finite", time);
        instance->phase = STATE_STEP_FAILED;
        return fmi2Discard;
    }
    instance->time = time + step;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    return unsupported(c, MASK_fmi2CancelStep, "fmi2CancelStep");
}

/* A status this FMU does not have: Discard (FMI 2.0 section 4.2.3), not Error. */
static fmi2Status no_status(Instance *instance, const char *call)
{
    log_message(instance, fmi2Discard, "logStatusDiscard",
                "%s: this FMU has no status of that kind (its steps never run asynchronously)",
                call);
    return fmi2Discard;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Status *value)
{
    BEGIN(c, fmi2GetStatus);
    return no_status(instance, "fmi2GetStatus");
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Real *value)
{
    BEGIN(c, fmi2GetRealStatus);
    if (kind != fmi2LastSuccessfulTime || !value) return no_status(instance, "fmi2GetRealStatus");
    *value = instance->time;
    return fmi2OK;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Integer *value)
{
    BEGIN(c, fmi2GetIntegerStatus);
    return no_status(instance, "fmi2GetIntegerStatus");
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Boolean *value)
{
    BEGIN(c, fmi2GetBooleanStatus);
    if (kind != fmi2Terminated || !value) return no_status(instance, "fmi2GetBooleanStatus");
    *value = instance->phase & (STATE_STEP_FAILED | STATE_ERROR) ? fmi2True : fmi2False;
    return fmi2OK;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind kind, fmi2String *value)
{
    BEGIN(c, fmi2GetStringStatus);
    return no_status(instance, "fmi2GetStringStatus");
}
