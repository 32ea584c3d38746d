/* The compiled fast path: see fast_path.h. */
#include "fast_path.h"

#include <math.h>
#include <string.h>

void fast_path_clear(FastPath *fast)
{
    memset(fast, 0, sizeof(*fast));
}

int fast_path_step(FastPath *fast, Slave *slave, double time, double step)
{
    StepDescriptor *plant = &fast->step;
    fast->outcome = -1;
    if (plant->function == NULL || !(step > 0.0) || !isfinite(step)) return STATUS_DISCARD;
    /* the host's t_k and the plant's own clock agree up to rounding: continuing
       from the clock reuses the flow already evaluated there for the outputs */
    double clock = *plant->clock;
    double start = fabs(time - clock) <= 1e-9 * fmax(1.0, fabs(time)) ? clock : time;
    double parts = ceil(step / plant->max_step - 1e-9);
    if (!(parts <= plant->max_substeps)) return STATUS_DISCARD;
    int64_t substeps = parts < 1.0 ? 1 : (int64_t)parts;
    double end = start + step;
    fast->outcome = plant->function(start, end, step / (double)substeps, substeps, plant->state,
                                    slave->reals, slave->n, plant->references, plant->scratch,
                                    plant->model, plant->waves, plant->n_waves, plant->coefficients,
                                    plant->flow, plant->phases, plant->next_phases, plant->work);
    if (fast->outcome != UVWAVES_STEP_OK) return STATUS_DISCARD;
    *plant->clock = end;
    return STATUS_OK;
}

int fast_path_outputs(FastPath *fast, Slave *slave)
{
    LawDescriptor *law = &fast->law;
    if (law->function == NULL) return STATUS_DISCARD;
    law->function(law->law, law->gains, law->n_gains, slave->reals, slave->n, law->references,
                  law->n_inputs);
    return STATUS_OK;
}
