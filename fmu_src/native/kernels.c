/* The plant's and the controllers' compiled kernel, ahead of time: C entry
 * points over the object build_fmu.py has numba emit (uvwaves.fastpath.
 * native_object), so that an FMU runs its kernel without importing numba.
 *
 * The object's functions use numba's calling convention: a status (0 when
 * the function returned), a pointer for the result and one for exception
 * details, then the arguments. The kernels cannot raise (they allocate
 * nothing and run with numba's IEEE error model), so a non-zero status never
 * happens; were it to, the entry returns -1, which every caller takes as a
 * refused step or update. The signatures are those of FastPlant.native_step,
 * FastLaw.native and fastpath._outputs_entry (slave.h has the first two). */
#include <stdint.h>

typedef void *Exception;

int32_t uvwaves_step_kernel(int64_t *result, Exception *exception, double t, double t_end,
                            double step, int64_t substeps, double *state, double *values,
                            int64_t n_values, int64_t *references, double *scratch,
                            double *model, double *waves, int64_t n_waves, double *coefficients,
                            double *flow, double *phases, double *next_phases, double *work);
int32_t uvwaves_control_kernel(int64_t *result, Exception *exception, int64_t kernel,
                               double *gains, int64_t n_gains, double *values, int64_t n_values,
                               int64_t *references, int64_t n_inputs);
int32_t uvwaves_outputs_kernel(int64_t *result, Exception *exception, double t, double *state,
                               double *out, double *model, double *waves, int64_t n_waves,
                               double *coefficients, double *flow, double *phases);

int64_t uvwaves_step(double t, double t_end, double step, int64_t substeps, double *state,
                     double *values, int64_t n_values, int64_t *references, double *scratch,
                     double *model, double *waves, int64_t n_waves, double *coefficients,
                     double *flow, double *phases, double *next_phases, double *work) {
    int64_t result = 0;
    Exception exception = 0;
    int32_t status = uvwaves_step_kernel(&result, &exception, t, t_end, step, substeps, state,
                                         values, n_values, references, scratch, model, waves,
                                         n_waves, coefficients, flow, phases, next_phases, work);
    return status == 0 ? result : -1;
}

int64_t uvwaves_control(int64_t kernel, double *gains, int64_t n_gains, double *values,
                        int64_t n_values, int64_t *references, int64_t n_inputs) {
    int64_t result = 0;
    Exception exception = 0;
    int32_t status = uvwaves_control_kernel(&result, &exception, kernel, gains, n_gains, values,
                                            n_values, references, n_inputs);
    return status == 0 ? result : -1;
}

int64_t uvwaves_outputs(double t, double *state, double *out, double *model, double *waves,
                        int64_t n_waves, double *coefficients, double *flow, double *phases) {
    int64_t result = 0;
    Exception exception = 0;
    int32_t status = uvwaves_outputs_kernel(&result, &exception, t, state, out, model, waves,
                                            n_waves, coefficients, flow, phases);
    return status == 0 ? result : -1;
}

/* numba's inline reference counting names this for an array whose count
 * drops to zero. The kernels' arrays all wrap the caller's memory (no
 * reference count), so it is never called; it must exist for the library to
 * link without numba's runtime. */
__attribute__((visibility("hidden"))) void NRT_MemInfo_call_dtor(void *meminfo) {
    (void)meminfo;
}
