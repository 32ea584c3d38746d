"""Builds one FMU's archive with pythonfmu, in a process of its own.

``python -m uvwaves_orchestrator.toolchain.build_worker JOB`` with ``JOB``
a JSON object: ``fmi`` (2 or 3), ``script`` (the FMU's script as the build
wrote it), ``model_identifier``, ``bundle`` (the package of its Python code, see
``uvwaves_bundle.py``), ``dest`` (the archive to write), ``project`` (the
bundle's folder) and ``model_file`` (where to
write the model file the native library runs, or null; none is written for
a model with no compiled form); its last line of
output is the archive's path, as JSON. The bundle is importable from
the worker's ``PYTHONPATH``, which ``build.build_one`` sets; pythonfmu's builder imports
the script and puts its folder on ``sys.path``, which is why this runs in
a process of its own: the process that asked for the FMU is left as it was.
"""

import importlib
import importlib.util
import json
import pathlib
import sys


def build(job):
    """Write the archive (pythonfmu's, before ``build._finish_archive``) and,
    where asked, the model file; returns the archive's path (pythonfmu's
    builder decides it from ``dest``)."""
    if job["fmi"] == 3:
        from pythonfmu3.builder import FmuBuilder
        options = dict(canGetAndSetFMUState=True, canSerializeFMUState=True)
    else:
        from pythonfmu.builder import FmuBuilder
        options = dict(canGetAndSetFMUstate=True, canSerializeFMUstate=True)
    if job["model_file"] is not None:
        # before the builder: it imports the packages from a copy it then removes
        spec = importlib.util.spec_from_file_location(f"_build_model_{job['bundle']}",
                                                      job["script"])
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        bridge = importlib.import_module(f"{job['bundle']}.uvwaves_fmi.bridge")
        data = bridge.model_file(getattr(module, job["model_identifier"]), job["fmi"])
        if data is not None:   # None: a model the native library runs through Python only
            pathlib.Path(job["model_file"]).write_bytes(data)
    return FmuBuilder.build_FMU(job["script"], dest=job["dest"], project_files=job["project"],
                                **options)

if __name__ == "__main__":
    print(json.dumps(str(build(json.loads(sys.argv[1])))))
