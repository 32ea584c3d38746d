"""Result files: CSV time series with units in the header, run records, TOML files.

A results CSV has one header row of ``name [unit]`` cells and one row per
sample, so that any spreadsheet or ``numpy.genfromtxt`` reads it and a
reader still knows the units.
"""

import csv
import io
import json
import os
import platform
import re
from importlib import metadata

import numpy as np

__all__ = ["write_csv", "read_csv", "read_header", "read_columns", "CsvRecorder", "write_run_record",
           "package_versions", "write_toml"]

_HEADER = re.compile(r"^\s*(?P<name>[^\[\]]+?)\s*(\[(?P<unit>[^\]]*)\])?\s*$")


def write_toml(path, data, header=""):
    """Write ``data`` as TOML after the comment lines ``header``, atomically
    (a reader never sees half a file); floats round-trip exactly."""
    import pathlib

    import tomli_w
    path = pathlib.Path(path)
    partial = path.with_name(path.name + ".partial")
    partial.write_text(header + tomli_w.dumps(data))
    partial.replace(path)


def write_csv(path, columns):
    """Write ``columns`` (name -> (values, unit)) as a CSV file.

    Every column must have the same length. Values are written with
    ``repr`` precision, so reading the file back gives the same floats.
    """
    names = list(columns)
    arrays = [np.asarray(columns[name][0], dtype=float) for name in names]
    lengths = {array.shape[0] for array in arrays}
    if len(lengths) > 1:
        raise ValueError(f"columns have different lengths {sorted(lengths)}: all must agree")
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow([f"{name} [{columns[name][1]}]" for name in names])
        for row in zip(*arrays):
            writer.writerow([repr(float(value)) for value in row])


class CsvRecorder:
    """Write a results CSV row by row as a run produces it.

    Rows are flushed every ``flush_every`` rows and on :meth:`close`, so a
    run that fails or is interrupted keeps everything it computed. With
    ``keep_rows`` the file is continued after its first ``keep_rows`` rows
    (a run resumed from a checkpoint), the rest cut off.
    """

    def __init__(self, path, names, units, flush_every=200, keep_rows=None):
        header = ["time [s]"] + [f"{name} [{unit}]" for name, unit in zip(names, units)]
        if keep_rows is None:
            self._handle = open(path, "w", newline="")
            csv.writer(self._handle).writerow(header)
        else:
            with open(path, "rb") as existing:
                if next(csv.reader([existing.readline().decode()])) != header:
                    raise ValueError(f"{path}: its columns are not this run's; cannot continue it")
                for _ in range(keep_rows):
                    if not existing.readline():
                        raise ValueError(f"{path}: fewer than the {keep_rows} rows the "
                                         "checkpoint recorded; cannot continue it")
                end = existing.tell()
            os.truncate(path, end)
            self._handle = open(path, "a", newline="")
        self._flush_every = flush_every
        self._pending = []
        self.rows = keep_rows or 0

    def __call__(self, time, values):
        # the text csv.writer gives floats (no quoting, "\r\n"), joined here: a third faster
        self._pending.append(",".join(map(repr, map(float, (time, *values)))))
        self.rows += 1
        if self.rows % self._flush_every == 0:
            self.flush()

    def flush(self):
        if self._pending:
            self._handle.write("\r\n".join(self._pending) + "\r\n")
            self._pending.clear()
        self._handle.flush()

    def close(self):
        self.flush()
        self._handle.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _header(path, handle):
    try:
        header = next(csv.reader([handle.readline()]))
    except StopIteration:
        raise ValueError(f"{path}: empty file, expected a header row of 'name [unit]' cells")
    names, units = [], {}
    for cell in header:
        match = _HEADER.match(cell)
        if match is None:
            raise ValueError(f"{path}: header cell {cell!r} is not of the form 'name [unit]'")
        names.append(match["name"])
        units[match["name"]] = match["unit"] or ""
    return names, units


def read_header(path):
    """The column names and ``{name: unit}`` of a results CSV."""
    with open(path, newline="") as handle:
        return _header(path, handle)


def read_csv(path):
    """Read a results CSV: returns ``(columns, units)``, two dicts by name."""
    with open(path, newline="") as handle:
        names, units = _header(path, handle)
        rest = handle.read()
    data = (np.loadtxt(io.StringIO(rest), delimiter=",", ndmin=2) if rest.strip()
            else np.zeros((0, len(names)))).reshape(-1, len(names))
    return {name: data[:, i] for i, name in enumerate(names)}, units


def _count_rows(path):
    count, last = 0, b"\n"
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            count += block.count(b"\n")
            last = block[-1:]
    return count - 1 + (last != b"\n")   # less the header; a last row without newline


def read_columns(path, names, max_rows=20_000, chunk=50_000):
    """Some columns of a results CSV, thinned to at most about ``max_rows`` rows
    (every n-th row, the last one always kept), reading the file in chunks:
    memory stays the same however long the run was. Returns ``(columns, units)``.
    """
    rows = _count_rows(path)
    stride = max(1, -(-rows // max_rows))
    with open(path, newline="") as handle:
        all_names, units = _header(path, handle)
        missing = [name for name in names if name not in all_names]
        if missing:
            raise ValueError(f"{path}: no column {missing[0]!r} (it has {', '.join(all_names)})")
        wanted = [all_names.index(name) for name in names]
        pieces, offset = [], 0
        while offset < rows:
            block = np.loadtxt(handle, delimiter=",", ndmin=2, usecols=wanted,
                               max_rows=min(chunk, rows - offset)).reshape(-1, len(names))
            if block.shape[0] == 0:
                break
            keep = np.arange((-offset) % stride, block.shape[0], stride)
            if offset + block.shape[0] >= rows and (block.shape[0] - 1) not in keep:
                keep = np.append(keep, block.shape[0] - 1)
            pieces.append(block[keep])
            offset += block.shape[0]
    data = np.vstack(pieces) if pieces else np.zeros((0, len(names)))
    return {name: data[:, i] for i, name in enumerate(names)}, {n: units[n] for n in names}


def package_versions(names=("uvwaves", "numpy", "scipy", "fmpy", "pythonfmu", "matplotlib")):
    """Installed versions of the packages a run depends on (None if absent)."""
    versions = {"python": platform.python_version()}
    for name in names:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def write_run_record(path, record):
    """Write a run's record (scenario, versions, status, timing) as JSON."""
    with open(path, "w") as handle:
        json.dump(record, handle, indent=2, sort_keys=True, default=float)
        handle.write("\n")
