"""Sea-state sweeps: many co-simulations of one scenario, on dask.distributed.

A sweep file names a base scenario and the values to vary; the runs are the
product of those values::

    scenario = "../scenarios/natural_seaway.toml"    # relative to this file
    [experiment]                 # optional: overrides the scenario's start, stop, step
    stop = 60.0
    [vary]                       # "INSTANCE.PARAMETER" or "INSTANCE.fmu"
    "plant.wind_speed" = {start = 5.0, stop = 20.0, step = 2.5}   # stop included
    "plant.seed" = [0, 1, 2, 3]
    "controller.fmu" = ["DepthHeadingPD.fmu", "DepthHeadingFeedforward.fmu"]
    [metrics]                    # optional
    settling_time = 20.0         # s after start; metrics use t >= start + settling_time

Each run is one task: the FMUs travel to the workers as bytes (no shared file
system is needed), a worker co-simulates with the fmpy master and returns
one row of metrics, among them the fraction of the time the hull had broken
the surface (``time_broached``: the plant's ``wetted_fraction`` below 1). A
run that fails (an FMU's Discard: a hull on the sea bottom or thrown clear of
the water) is a row with its status and message; the others go on. Rows are
appended to ``runs.csv`` as they arrive, so an interrupted sweep keeps every
finished run and ``--resume`` runs only the missing ones; ``runs.parquet``
is written at the end where pyarrow is installed.
"""

import csv
import dataclasses
import hashlib
import itertools
import json
import math
import os
import pathlib
import sys
import time

import numpy as np

from ..cosim.scenario import ScenarioError, load_scenario, parse_scenario, read_toml
from ..project import scratch_folder

__all__ = ["operability_command", "sweep_command", "Sweep", "load_sweep", "run_sweep", "run_one", "METRICS", "read_runs"]

#: Metric columns of a run row, with units.
METRICS = {
    "rms_depth_error": "m", "max_depth_error": "m", "max_pitch": "rad",
    "rms_heading_error": "rad", "min_depth": "m", "time_broached": "1",
}
_TOP_KEYS = ("scenario", "experiment", "vary", "metrics")


@dataclasses.dataclass
class Sweep:
    """A checked sweep: the base scenario, the varied values and the runs."""

    source: str
    scenario: object
    names: list             # varied keys, in file order
    values: dict            # key -> list of values
    settling_time: float

    def check(self, fmu_directory=None):
        """Check every run against the FMUs (unknown parameters, wrong types)
        before anything runs; returns the FMU bytes the workers need."""
        from fmpy import read_model_description

        blobs, paths = _fmu_blobs(self, fmu_directory)
        descriptions = {spec: read_model_description(path) for spec, path in paths.items()}
        base = self.scenario.to_dict()
        for _, values in self.runs():
            scenario = _scenario_for(base, self.scenario.base_directory, values)
            try:
                scenario.bind({name: descriptions[(name, instance.fmu)]
                               for name, instance in scenario.instances.items()})
            except ScenarioError as error:
                raise ScenarioError(self.source, error.key, error.problem) from None
        return blobs

    def runs(self):
        """Every run as (run id, {key: value}), in product order."""
        for combination in itertools.product(*(self.values[name] for name in self.names)):
            values = dict(zip(self.names, combination))
            yield run_id(values), values


def run_id(values):
    """A stable identifier of a run's varied values."""
    text = json.dumps(values, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def _range(source, key, spec):
    allowed = ("start", "stop", "step")
    if set(spec) != set(allowed):
        raise ScenarioError(source, f"vary.{key}", f"a range needs exactly the keys "
                            f"{', '.join(allowed)}; got {', '.join(sorted(spec))}")
    start, stop, step = (spec[k] for k in allowed)
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (start, stop, step)):
        raise ScenarioError(source, f"vary.{key}", "start, stop and step must be numbers")
    if step <= 0 or stop < start:
        raise ScenarioError(source, f"vary.{key}", f"{spec!r} is not allowed: need step > 0 "
                            "and stop >= start")
    count = int(math.floor((stop - start) / step + 1e-9)) + 1
    values = [start + k * step for k in range(count)]
    if all(isinstance(v, int) for v in (start, stop, step)):
        values = [int(v) for v in values]
    return values


def load_sweep(path):
    """Read and check a sweep file (and its base scenario)."""
    path = pathlib.Path(path)
    data = read_toml(path)
    for key in data:
        if key not in _TOP_KEYS:
            raise ScenarioError(path, key, f"unknown key; allowed keys are {', '.join(_TOP_KEYS)}")
    if not isinstance(data.get("scenario"), str):
        raise ScenarioError(path, "scenario", "missing; the path of the base scenario file")
    scenario = load_scenario(path.parent / data["scenario"])
    if "experiment" in data:
        scenario = scenario.with_overrides(experiment=data["experiment"])
    vary = data.get("vary")
    if not isinstance(vary, dict) or not vary:
        raise ScenarioError(path, "vary", "missing; a table of \"INSTANCE.PARAMETER\" = values")
    values = {}
    for key, spec in vary.items():
        instance, _, name = key.partition(".")
        if instance not in scenario.instances or not name:
            raise ScenarioError(path, f"vary.{key}", f"must be \"INSTANCE.PARAMETER\" or "
                                f"\"INSTANCE.fmu\" with an instance of the scenario "
                                f"({', '.join(scenario.instances)})")
        if isinstance(spec, dict):
            values[key] = _range(path, key, spec)
        elif isinstance(spec, list) and spec:
            values[key] = list(spec)
        else:
            raise ScenarioError(path, f"vary.{key}", "must be a non-empty list or a "
                                "{start, stop, step} range")
    metrics = data.get("metrics", {})
    settling = metrics.get("settling_time", 20.0) if isinstance(metrics, dict) else None
    if not isinstance(settling, (int, float)) or isinstance(settling, bool) or settling < 0:
        raise ScenarioError(path, "metrics.settling_time", f"{settling!r} is not allowed: "
                            "must be a number of seconds >= 0")
    sweep = Sweep(str(path), scenario, list(values), values, float(settling))
    for _, run_values in itertools.islice(sweep.runs(), 1):
        _scenario_for(sweep.scenario.to_dict(), sweep.scenario.base_directory, run_values)
    return sweep


def _scenario_for(base, base_directory, values, fmu_files=None):
    """The base scenario (as a dict) with one run's values applied."""
    data = json.loads(json.dumps(base))
    for key, value in values.items():
        instance, _, name = key.partition(".")
        if name == "fmu":
            data["instances"][instance]["fmu"] = str(value)
        else:
            data["instances"][instance].setdefault("parameters", {})[name] = value
    for instance, path in (fmu_files or {}).items():
        data["instances"][instance]["fmu"] = str(path)
    return parse_scenario(data, "sweep run", base_directory)


# ----------------------------------------------------------------------
# what a worker does

_WORKER_FMUS = {}
_WORKER_DESCRIPTIONS = {}   # FMU file -> its model description, read once per worker


def _materialize(blob):
    """A local file for FMU bytes (kept per worker process, keyed by content)."""
    digest = hashlib.sha256(blob).hexdigest()[:16]
    path = _WORKER_FMUS.get(digest)
    if path is None or not os.path.exists(path):
        folder = scratch_folder("sweep")
        path = os.path.join(folder, f"{digest}.fmu")
        with open(path, "wb") as handle:
            handle.write(blob)
        _WORKER_FMUS[digest] = path
    return path


def _metrics(time, depth, pitch, heading, wetted, start, settling, depth_setpoint,
             heading_setpoint):
    window = time >= start + settling - 1e-9
    if not np.any(window):
        window = np.ones_like(time, dtype=bool)
    depth_error = depth[window] - depth_setpoint
    heading_error = np.angle(np.exp(1j * (heading[window] - heading_setpoint)))
    return {"rms_depth_error": float(np.sqrt(np.mean(depth_error ** 2))),
            "max_depth_error": float(np.max(np.abs(depth_error))),
            "max_pitch": float(np.max(np.abs(pitch))),
            "rms_heading_error": float(np.sqrt(np.mean(heading_error ** 2))),
            "min_depth": float(np.min(depth)),
            "time_broached": float(np.mean(wetted[window] < 1.0))}


def run_one(identifier, values, base, base_directory, fmu_blobs, settling_time,
            step_loop="auto"):
    """One run of a sweep (its steps by ``step_loop``, see ``cosimulate``);
    returns its row (never raises).

    ``fmu_blobs`` maps instance name -> the bytes of its FMU, or, for a
    varied ``INSTANCE.fmu``, a dict from FMU name to bytes.
    """
    from fmpy import read_model_description

    from ..cosim.master import cosimulate
    from ..cosim.run import controller_setpoints

    started = time.perf_counter()
    row = {"run": identifier, **values, "status": "error", "message": "", "wall_time": 0.0}
    try:
        files = {}
        for instance, blob in fmu_blobs.items():
            if isinstance(blob, dict):
                blob = blob[values[f"{instance}.fmu"]]
            files[instance] = _materialize(blob)
        scenario = _scenario_for(base, base_directory, values, files)
        descriptions = {}
        for name, path in files.items():
            if path not in _WORKER_DESCRIPTIONS:
                _WORKER_DESCRIPTIONS[path] = read_model_description(path)
            descriptions[name] = _WORKER_DESCRIPTIONS[path]
        connections, _ = scenario.bind(descriptions)
        record = ["plant.z", "plant.theta", "plant.psi", "plant.wetted_fraction"]
        samples = []
        result = cosimulate(scenario, files, connections, record,
                            lambda t, v: samples.append((t, *v)), descriptions=descriptions,
                            step_loop=step_loop)
        setpoints = controller_setpoints(scenario, descriptions)
        series = np.array(samples, dtype=float).reshape(-1, 1 + len(record))
        if len(series):
            row.update(_metrics(*series.T, scenario.start, settling_time,
                                setpoints["depth_setpoint"], setpoints["heading_setpoint"]))
        row["status"], row["message"] = result.status, result.message
    except Exception as error:  # a run that cannot even start is a row too
        row["message"] = f"{type(error).__name__}: {error}"
    row["wall_time"] = time.perf_counter() - started
    return row


# ----------------------------------------------------------------------
# the client side

#: The columns of runs.csv that are always text.
_TEXT_COLUMNS = ("run", "status", "message")


def read_runs(path):
    """Rows of a runs.csv (or runs.parquet) as a list of dicts."""
    path = pathlib.Path(path)
    if path.suffix == ".parquet":
        import pyarrow.parquet as pq
        return pq.read_table(path).to_pylist()
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    for row in rows:
        for key, value in row.items():
            if key in _TEXT_COLUMNS:   # a run id such as "27e4..." is no number
                continue
            try:
                row[key] = json.loads(value)
            except (TypeError, ValueError):
                pass
    return rows


def _fmu_blobs(sweep, fmu_directory):
    """The FMU bytes per instance (per FMU name for a varied ``INSTANCE.fmu``),
    and the resolved files by (instance, FMU name)."""
    from ..toolchain.fmus import resolve_fmu

    blobs, paths = {}, {}
    for name, instance in sweep.scenario.instances.items():
        key = f"{name}.fmu"
        specs = sweep.values[key] if key in sweep.values else [instance.fmu]
        loaded = {}
        for spec in specs:
            try:
                path = resolve_fmu(spec, sweep.scenario.base_directory, fmu_directory)
            except FileNotFoundError as error:
                raise ScenarioError(sweep.source, f"vary.{key}" if key in sweep.values
                                    else f"instances.{name}.fmu", str(error)) from None
            paths[(name, spec)] = path
            loaded[spec] = pathlib.Path(path).read_bytes()
        blobs[name] = loaded if key in sweep.values else loaded[specs[0]]
    return blobs, paths


def run_sweep(sweep, out, scheduler=None, workers=None, resume=False, progress=None,
              fmu_directory=None, step_loop="auto"):
    """Run every (missing) run of ``sweep`` into ``out``; returns a summary dict.
    ``step_loop`` chooses who runs each run's steps (``cosimulate``).

    Without ``scheduler`` an embedded ``LocalCluster`` with ``workers``
    processes (default: one per core) is started and stopped; with it the
    sweep connects to that running Dask scheduler.
    """
    from dask.distributed import Client, LocalCluster, as_completed

    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    csv_path = out / "runs.csv"
    done = set()
    if resume and csv_path.exists():
        done = {str(row["run"]) for row in read_runs(csv_path)}
    elif csv_path.exists():
        csv_path.unlink()
    blobs = sweep.check(fmu_directory)
    todo = [(identifier, values) for identifier, values in sweep.runs() if identifier not in done]
    columns = ["run", *sweep.names, "status", "message", "wall_time", *METRICS]
    started = time.perf_counter()
    cluster = None
    summary = {"runs": len(done) + len(todo), "skipped": len(done), "ran": 0, "failed": 0}
    try:
        if scheduler is None:
            cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1,
                                   threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            client = Client(cluster)
        else:
            client = Client(scheduler)
        with client:
            shared = client.scatter(blobs, broadcast=True)
            base = sweep.scenario.to_dict()
            futures = [client.submit(run_one, identifier, values, base,
                                     sweep.scenario.base_directory, shared,
                                     sweep.settling_time, step_loop, key=f"run-{identifier}",
                                     pure=False)
                       for identifier, values in todo]
            new_file = not csv_path.exists()
            with open(csv_path, "a", newline="") as handle:
                writer = csv.DictWriter(handle, fieldnames=columns, extrasaction="ignore")
                if new_file:
                    writer.writeheader()
                for future in as_completed(futures):
                    row = future.result()
                    writer.writerow({key: json.dumps(row.get(key)) if not isinstance(
                        row.get(key), str) else row.get(key) for key in columns})
                    handle.flush()
                    summary["ran"] += 1
                    summary["failed"] += row["status"] != "ok"
                    if progress is not None:
                        progress(row, summary)
    finally:
        if cluster is not None:
            cluster.close()
    summary["wall_time"] = time.perf_counter() - started
    _write_parquet(csv_path, out / "runs.parquet")
    return summary


def _write_parquet(csv_path, parquet_path):
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return None
    rows = read_runs(csv_path)
    pq.write_table(pa.Table.from_pylist(rows), parquet_path)
    return parquet_path


def sweep_command(sweep, out=None, scheduler=None, workers=None, resume=False, fmu_dir=None,
                  quiet=False):
    """``uvwaves sweep``: :func:`run_sweep` with a progress bar; an
    interruption keeps the finished runs (exit status 130)."""
    from ..cosim.progress import SweepProgress
    name = pathlib.Path(sweep).stem
    sweep = load_sweep(sweep)
    out = pathlib.Path(out or pathlib.Path("results") / name)
    progress = SweepProgress(name, sum(1 for _ in sweep.runs()), quiet)
    try:
        summary = run_sweep(sweep, out, scheduler, workers, resume, progress, fmu_dir)
    except KeyboardInterrupt:
        progress.close()
        print(f"uvwaves: sweep interrupted; finished runs are in {out / 'runs.csv'} "
              "(uvwaves sweep --resume runs the rest)", file=sys.stderr)
        return 130
    progress.close()
    print(f"{summary['runs']} runs ({summary['skipped']} already done, {summary['ran']} run, "
          f"{summary['failed']} not ok) in {summary['wall_time']:.1f} s; results in {out}/")
    return 0


def operability_command(runs, out=None, json_output=False):
    """``uvwaves operability``: plot a sweep's runs and print the figures."""
    from ..cosim.plots import format_operability, operability_record, plot_operability
    runs = pathlib.Path(runs)
    if not runs.is_file():
        raise ScenarioError(runs, "file", "not found")
    out = pathlib.Path(out or runs.with_name("operability.png"))
    against, summary = plot_operability(read_runs(runs), out)
    print(json.dumps(operability_record(summary)) if json_output
          else f"{format_operability(summary, against)}\n{out}")
    return 0
