/* The master's inner loop in C (orchestrator/cosim/compiled_loop.py).
 *
 * It runs communication steps over FMUs that fmpy loaded: the FMI function
 * pointers and instance handles come from fmpy's ctypes objects, the value
 * buffers from the master's preallocated ctypes arrays. Per step and stage it
 * makes the Python loop's calls (master._StepLoop) in the Python loop's order:
 * copy the connected outputs into the stage's inputs and set them, read the
 * outputs before the step for a direct-feedthrough stage, doStep, read the
 * outputs after it otherwise (Gauss-Seidel); or set every stage's inputs,
 * step every stage, read every stage (Jacobi). So the FMUs see the same calls
 * with the same values and the results are the Python loop's bit for bit.
 *
 * It returns to Python at the chunk's end, at a failure, or when the record
 * buffer is full: events, checkpoints, progress and Ctrl-C stay in Python.
 *
 * Every sample_every-th step (counted from the run's start) each stage's
 * doStep is timed on the monotonic clock into its step_times, which hold a
 * chunk's samples (a chunk is at most capacity rows long, and the master
 * makes chunks of at most that many steps).
 *
 * Paced (pace > 0: wall seconds per simulated second), each step ends at an
 * absolute deadline from the pacing origin, origin + (t_k+1 - origin_time) *
 * pace on CLOCK_MONOTONIC (Python's time.monotonic), so no drift builds up:
 * the loop sleeps to it, and a step whose end (or wake-up) is more than
 * late_after behind it counts as late.
 */

#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stddef.h>
#include <stdbool.h>
#include <time.h>

typedef int (*real_call2)(void *, const unsigned int *, size_t, double *);
typedef int (*real_call3)(void *, const unsigned int *, size_t, double *, size_t);
typedef int (*do_step2)(void *, double, double, int);
typedef int (*do_step3)(void *, double, double, bool, bool *, bool *, bool *, double *);

/* One FMU in the loop: the layout compiled_loop.STAGE states in ctypes. */
typedef struct {
    int fmi3, feedthrough;
    void *component, *get, *set, *do_step;
    const unsigned int *get_references;
    size_t n_get;
    double *outputs;
    const unsigned int *set_references;
    size_t n_set;
    double *inputs;
    size_t n_copies;
    double **copy_to, **copy_from;
    const size_t *copy_count;
    double *step_times; /* the sampled doSteps' wall times [s], n_step_times of them */
    size_t n_step_times;
} uvw_stage;

/* Where a run of steps ended: compiled_loop.OUTCOME. */
typedef struct {
    long steps_done, rows;
    int stage, status, call; /* the failing stage, its status, UVW_CALL_* */
    double time;
    long late; /* paced: the late steps so far, the worst lateness [s], the time slept [s] */
    double worst_late, waited;
} uvw_outcome;

/* Real-time pacing: compiled_loop.PACING. */
typedef struct {
    double pace, origin, origin_time, late_after;
} uvw_pacing;

static double monotonic(void)
{
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    return (double)now.tv_sec + 1e-9 * (double)now.tv_nsec;
}

/* Sleep to the deadline of the step that ended at simulated time t. */
static void pace_to(const uvw_pacing *pacing, double t, uvw_outcome *outcome)
{
    double deadline = pacing->origin + (t - pacing->origin_time) * pacing->pace;
    double now = monotonic();
    if (now < deadline) {
        struct timespec until;
        until.tv_sec = (time_t)deadline;
        until.tv_nsec = (long)((deadline - (double)until.tv_sec) * 1e9);
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &until, NULL) == EINTR)
            ;
        double woken = monotonic();
        outcome->waited += woken - now;
        now = woken;
    }
    double late = now - deadline;
    if (late > outcome->worst_late) outcome->worst_late = late;
    if (late > pacing->late_after) outcome->late++;
}

enum {
    UVW_CALL_NONE = 0,
    UVW_CALL_SET = 1,
    UVW_CALL_GET = 2,
    UVW_CALL_STEP = 3,
    UVW_CALL_TERMINATE = 4
};

static int get_values(const uvw_stage *stage)
{
    if (stage->fmi3)
        return ((real_call3)stage->get)(stage->component, stage->get_references, stage->n_get,
                                        stage->outputs, stage->n_get);
    return ((real_call2)stage->get)(stage->component, stage->get_references, stage->n_get,
                                    stage->outputs);
}

static int set_values(const uvw_stage *stage)
{
    for (size_t i = 0; i < stage->n_copies; i++)
        for (size_t j = 0; j < stage->copy_count[i]; j++)
            stage->copy_to[i][j] = stage->copy_from[i][j];
    if (stage->fmi3)
        return ((real_call3)stage->set)(stage->component, stage->set_references, stage->n_set,
                                        stage->inputs, stage->n_set);
    return ((real_call2)stage->set)(stage->component, stage->set_references, stage->n_set,
                                    stage->inputs);
}

/* doStep; an FMI 3.0 FMU asking to terminate is UVW_CALL_TERMINATE. */
static int do_step(const uvw_stage *stage, double time, double step, int *call)
{
    if (!stage->fmi3) return ((do_step2)stage->do_step)(stage->component, time, step, 1);
    bool event = false, terminate = false, early = false;
    double last = 0.0;
    int status = ((do_step3)stage->do_step)(stage->component, time, step, true, &event, &terminate,
                                            &early, &last);
    if (terminate && status < 2) {
        *call = UVW_CALL_TERMINATE;
        return 3;
    }
    return status;
}

static int failed(uvw_outcome *outcome, int stage, int status, int call, double time)
{
    outcome->stage = stage;
    outcome->status = status;
    outcome->call = call;
    outcome->time = time;
    return 1;
}

/* Steps first ... end - 1 of a run of n_steps from start by step (the last
 * one last_step long, ending at stop). Every record_every steps (and at the
 * run's end) a row of time and the n_record values record[i] points at goes
 * into rows (capacity rows of 1 + n_record); the loop stops when it is full.
 * Paced as pacing says (pace 0: not paced). Returns 0 when it reached end or
 * filled the rows, 1 at a failure (outcome says which stage, call and
 * status). */
int uvw_run_steps(uvw_stage *stages, int n_stages, int jacobi, double start, double step,
                  double last_step, double stop, long first, long end, long n_steps,
                  long record_every, const double *const *record, int n_record, double *rows,
                  long capacity, const uvw_pacing *pacing, long sample_every, uvw_outcome *outcome)
{
    outcome->rows = 0;
    outcome->call = UVW_CALL_NONE;
    /* paced, a chunk's last step leaves its deadline to the next chunk's
     * start, so that the master's work between chunks (recording, events,
     * checkpoints) takes the slack before it rather than making steps late */
    if (pacing->pace > 0.0 && start + (double)first * step > pacing->origin_time)
        pace_to(pacing, start + (double)first * step, outcome);
    for (long k = first; k < end; k++) {
        double time = start + (double)k * step;
        double length = k == n_steps - 1 ? last_step : step;
        bool timed = sample_every > 0 && k % sample_every == 0;
        outcome->steps_done = k;
        outcome->time = time;
        if (jacobi)
            for (int s = 0; s < n_stages; s++) {
                if (stages[s].n_set == 0) continue;
                int status = set_values(&stages[s]);
                if (status > 1) return failed(outcome, s, status, UVW_CALL_SET, time);
            }
        for (int s = 0; s < n_stages; s++) {
            uvw_stage *stage = &stages[s];
            int status, call = UVW_CALL_STEP;
            if (!jacobi && stage->n_copies > 0 && (status = set_values(stage)) > 1)
                return failed(outcome, s, status, UVW_CALL_SET, time);
            if (!jacobi && stage->feedthrough && (status = get_values(stage)) > 1)
                return failed(outcome, s, status, UVW_CALL_GET, time);
            double began = timed ? monotonic() : 0.0;
            status = do_step(stage, time, length, &call);
            if (timed) stage->step_times[stage->n_step_times++] = monotonic() - began;
            if (status > 1) return failed(outcome, s, status, call, time);
            if (!jacobi && !stage->feedthrough && (status = get_values(stage)) > 1)
                return failed(outcome, s, status, UVW_CALL_GET, time);
        }
        if (jacobi)
            for (int s = 0; s < n_stages; s++) {
                int status = get_values(&stages[s]);
                if (status > 1) return failed(outcome, s, status, UVW_CALL_GET, time);
            }
        long done = k + 1;
        outcome->steps_done = done;
        outcome->time = k == n_steps - 1 ? stop : start + (double)done * step;
        if (pacing->pace > 0.0 && (k < end - 1 || done == n_steps))
            pace_to(pacing, outcome->time, outcome);
        if (done % record_every == 0 || done == n_steps) {
            double *row = rows + outcome->rows * (1 + n_record);
            row[0] = outcome->time;
            for (int i = 0; i < n_record; i++) row[1 + i] = *record[i];
            if (++outcome->rows == capacity) return 0;
        }
    }
    return 0;
}
