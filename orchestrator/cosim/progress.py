"""Progress bars (tqdm) for the long commands: fed by the callbacks of the
master, the monolithic run and the sweep."""

from tqdm import tqdm

__all__ = ["StepProgress", "SweepProgress"]


class StepProgress:
    """A bar of simulation steps, fed by a ``progress(done, total)`` callback
    (the master's, ``uvwaves.simulate``'s); made on the first call, updated
    100 steps or more on (the compiled loop reports once a chunk of steps).
    ``keep`` leaves it on screen when closed. Given the communication
    ``step`` [s] it shows the real-time factor the run goes at."""

    def __init__(self, label, quiet=False, keep=False, step=None):
        self.label, self.quiet, self.keep, self.step, self.bar = label, quiet, keep, step, None

    def __call__(self, done, total):
        if self.bar is None:
            self.bar = tqdm(total=total, unit="step", desc=self.label, disable=self.quiet,
                            mininterval=0.5, leave=self.keep)
        if done - self.bar.n >= 100 or done == total:
            self.bar.update(done - self.bar.n)
            rate = self.bar.format_dict.get("rate")
            if self.step is not None and rate:
                self.bar.set_postfix_str(f"{rate * self.step:.3g}x real time", refresh=False)

    def close(self):
        if self.bar is not None:
            self.bar.close()

    def __enter__(self):
        return self

    def __exit__(self, *exception):
        self.close()


class SweepProgress:
    """A bar of a sweep's runs, fed by ``run_sweep``'s ``progress(row, summary)``:
    the runs already done count at once, then one per finished run."""

    def __init__(self, label, total, quiet=False):
        self.bar = tqdm(total=total, unit="run", desc=label, disable=quiet)

    def __call__(self, row, summary):
        if self.bar.n == 0 and summary["skipped"]:
            self.bar.update(summary["skipped"])
        self.bar.update(1)
        self.bar.set_postfix(done=summary["ran"] + summary["skipped"], failed=summary["failed"],
                             remaining=summary["runs"] - summary["ran"] - summary["skipped"])

    def close(self):
        self.bar.close()
