"""The compiled kernel's cache across processes (uvwaves.kernel_cache)."""

import json
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

from uvwaves.fastpath import NUMBA

pytestmark = pytest.mark.skipif(not NUMBA, reason="numba is not installed")

# Compile (or load) the controller FMUs' kernel in a fresh process (the
# smallest kernel: the cache's workings are the same for all) and report
# numba's cache statistics and the commands computed with it.
_PROBE = """
import json, warnings
warnings.simplefilter("default")
import numpy as np
import uvwaves
from uvwaves import fastpath
from uvwaves.kernel import laws
fastpath.ensure_compiled("laws")
kernels = [laws.control]
hits = sum(sum(k.stats.cache_hits.values()) for k in kernels)
misses = sum(sum(k.stats.cache_misses.values()) for k in kernels)
commands = []
for law in (uvwaves.DepthHeadingPD(), uvwaves.DepthHeadingFeedforward(), uvwaves.DepthHeadingLQR()):
    n = len(law.inputs)
    values = np.linspace(0.1, 1.1, n + 3)
    assert fastpath.FastLaw(law, np.arange(n + 3)).update(values)
    commands += values[n:].tolist()
print(json.dumps({"hits": hits, "misses": misses, "commands": commands}))
"""


def probe(cache):
    run = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True,
                         env={**os.environ, "UVWAVES_CACHE_DIR": str(cache)}, timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    return json.loads(run.stdout.strip().splitlines()[-1]), run.stderr


def cache_files(cache, suffix):
    return sorted(pathlib.Path(cache).glob(f"kernels/uvwaves.*-*/*{suffix}"))


@pytest.fixture(scope="module")
def filled(tmp_path_factory):
    """A cache the first process filled (compiling costs ~15 s: done once), and
    what that process computed; tests work on copies."""
    cache = tmp_path_factory.mktemp("filled")
    first, _ = probe(cache)
    return cache, first


def copy_of(filled, tmp_path):
    shutil.copytree(filled[0], tmp_path, dirs_exist_ok=True)
    return tmp_path


def test_second_process_loads_the_kernels(filled, tmp_path):
    cache, first = copy_of(filled, tmp_path), filled[1]
    second, _ = probe(cache)
    assert first["misses"] > 0 and first["hits"] == 0
    assert second["hits"] >= 1 and second["misses"] == 0
    assert second["commands"] == first["commands"]
    assert cache_files(cache, "manifest.sha256")


def test_processes_started_at_once_compile_a_kernel_once(tmp_path):
    """Two processes started together on an empty cache: one compiles the
    controllers' kernel while the other waits on the cache's compile lock and
    then loads what the first wrote (without the lock both compile it, each
    for about 8 s); both compute the same commands."""
    env = {**os.environ, "UVWAVES_CACHE_DIR": str(tmp_path)}
    runs = [subprocess.Popen([sys.executable, "-c", _PROBE], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=env) for _ in range(2)]
    results = []
    for run in runs:
        out, err = run.communicate(timeout=300)
        assert run.returncode == 0, err[-3000:]
        results.append(json.loads(out.strip().splitlines()[-1]))
    compiled, loaded = sorted(results, key=lambda result: result["misses"], reverse=True)
    assert compiled["misses"] > 0 and loaded["misses"] == 0 and loaded["hits"] >= 1
    assert compiled["commands"] == loaded["commands"]


def test_a_kernel_compiles_once_for_its_integer_arguments_types():
    """A kernel called from compiled code with constant integers (the packed
    arrays' field offsets, row indices) is compiled for their type, not once
    per constant value as numba's own dispatcher does
    (uvwaves.jit.KernelDispatcher): the plant's matrix-row helper called
    with three constant (offset, row) pairs has no specialization on a
    literal, and gives the rows of the packed matrices; pickled (as Dask may
    send it) it comes back as itself."""
    import pickle
    import numpy as np
    from uvwaves import jit
    numba = jit.load()
    from uvwaves.kernel import body

    @numba.njit
    def rows(model, vector):
        return (body.row(model, 0, 0, vector, 6, 0.0), body.row(model, 36, 1, vector, 6, 0.0),
                body.row(model, 72, 2, vector, 6, 1.0))

    model, vector = np.arange(120.0), (1.0, 2.0, 3.0, 4.0, 5.0, 6.0)
    assert rows(model, vector) == (model[0:6] @ vector, model[42:48] @ vector,
                                   1.0 + model[84:90] @ vector)
    assert body.row.overloads and not any(isinstance(argument, numba.types.Literal)
                                          for signature in body.row.overloads
                                          for argument in signature)
    assert pickle.loads(pickle.dumps(body.row)) is body.row


def test_corrupted_entry_is_rebuilt_not_loaded(filled, tmp_path):
    tmp_path, reference = copy_of(filled, tmp_path), filled[1]
    victim = next(path for path in cache_files(tmp_path, ".nbc")
                  if path.name.startswith("laws.control-"))
    victim.write_bytes(b"\x80\x04garbage" + victim.read_bytes()[10:])   # same size, other bytes
    after, _ = probe(tmp_path)
    assert after["misses"] >= 1 and after["commands"] == reference["commands"]
    # a file the manifest does not know (written later by another process) that
    # does not load: the whole cache is rebuilt
    for manifest in cache_files(tmp_path, "manifest.sha256"):
        manifest.unlink()
    for path in cache_files(tmp_path, ".nbc"):
        path.write_bytes(path.read_bytes()[: len(path.read_bytes()) // 2])   # truncated
    rebuilt, _ = probe(tmp_path)
    assert rebuilt["misses"] >= 1 and rebuilt["commands"] == reference["commands"]
    final, _ = probe(tmp_path)
    assert final["misses"] == 0


def test_unusable_cache_folder_warns_once_and_compiles(filled, tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    result, stderr = probe(blocker / "cache")
    warnings = [line for line in stderr.splitlines() if "kernel cache folder" in line]
    assert len(warnings) == 1 and "UVWAVES_CACHE_DIR" in warnings[0]
    assert result["commands"] == filled[1]["commands"]


def test_the_key_covers_the_modules_the_kernels_inline(tmp_path, monkeypatch):
    """A change to another module of the package (the control laws the kernels
    inline, one folder up from the kernels' subpackage) gives another cache
    folder: no stale kernel is loaded."""
    from uvwaves import kernel_cache
    package = tmp_path / "package"
    (package / "kernel").mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "kernel" / "__init__.py").write_text("")
    (package / "kernel" / "body.py").write_text("# kernels\n")
    (package / "control.py").write_text("def law(): return 1\n")
    monkeypatch.setenv("UVWAVES_CACHE_DIR", str(tmp_path / "cache"))
    folders = []
    for law in ("def law(): return 1\n", "def law(): return 2\n"):
        (package / "control.py").write_text(law)
        monkeypatch.setattr(kernel_cache, "_sources", {})
        folders.append(kernel_cache._folder_for(str(package / "kernel" / "body.py"),
                                                "package.kernel.body"))
    assert folders[0] != folders[1] and os.path.isdir(folders[1])
