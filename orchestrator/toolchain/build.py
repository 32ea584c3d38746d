"""Building the uvwaves FMUs: FMI 2.0 co-simulation (pythonfmu), FMI 3.0 (pythonfmu3), and
the C controller FMU (no Python inside).

    uvwaves build [--dest DIR] [--fmi {2,3}]   # default build/fmus/, FMI 2.0
    python build_fmu.py ...                    # the same, from the checkout

``--fmi 3`` builds the FMI 3.0 versions as well, into ``DIR/fmi3/``. Both
come from the same scripts in ``fmu_src/``: only the adapter module the
bundled ``uvwaves_fmi`` selects (``target.FMI_VERSION``) differs.

Each Python FMU carries its Python code as one package named after its
build tag, ``uvwaves_bundle_<tag>`` (the tag is a hash of the sources, the
FMI version and the pythonfmu version; it is also the FMU's ``version`` and
makes its GUID): copies of ``uvwaves``, ``uvwaves_fmi``, pythonfmu's files and
the FMU's script, their text unchanged, under ``fmu_src/uvwaves_bundle.py``
as its ``__init__.py``. A pythonfmu FMU runs in the host's interpreter,
which may hold another ``uvwaves`` or ``pythonfmu`` (or another FMU's of
other sources): that loader maps the copies' imports of each other to the
bundle, and touches no other import. pythonfmu's loader imports the
FMU's script module, a few lines made from :data:`ENTRY` naming the FMU's
class (pythonfmu3's builder reads that class's line from the text).

pythonfmu's builder imports the script it packs and edits ``sys.path`` for
it, so it runs in a process of its own (:mod:`.build_worker`), which also
writes the model file from the bundled copies: the process asking for an FMU
(a test, a sweep, ``uvwaves run``) keeps its modules and path as they were.

Every compilation (the native FMI library, the precompiled kernel, a C FMU)
goes through :func:`compile_library`.
"""

import argparse
import dataclasses
import hashlib
import json
import math
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile
import zipfile
from importlib import metadata

from uvwaves.control import LAWS
from uvwaves.kernel.abi import KERNELS_LIBRARY, KERNELS_SUFFIXES, MODEL_FILE

from . import native as native_code
from .native import TARGETS, compile_library, compiler
from ..project import FMU_SOURCES, NATIVE, package_folder
#: The packages a Python FMU's bundle holds besides pythonfmu's own.
PACKAGES = ("uvwaves", "uvwaves_fmi")
#: The bundle's __init__.py: the loader that keeps its imports inside it.
BUNDLE_LOADER = "uvwaves_bundle.py"

#: The script of every controller FMU, one per law of uvwaves.control.LAWS: the
#: build appends the law's class (see _script).
CONTROLLER_SCRIPT = "controller.py"
#: FMU model identifier -> its script in fmu_src/: the plant, a controller per law, the
#: sensors, the actuators.
FMUS = {"UnderwaterVehicle": "underwater_vehicle.py",
        **{law.name: CONTROLLER_SCRIPT for law in LAWS}, "Sensors": "sensors.py",
        "Actuators": "actuators.py"}

#: FMUs written in C with no Python inside -> (their C source, the FMU whose interface they have).
C_FMUS = {"DepthHeadingPDC": ("c_fmus/depth_heading_pd.c", "DepthHeadingPD")}

#: Benchmark fixtures (``uvwaves bench``): the interfaces above, no model.
BENCHMARK_FMUS = {
    "EmptyPlant": "empty_plant.py",
    "EmptyController": "empty_controller.py",
}

#: FMI version -> (pythonfmu distribution, adapter module it needs, output subfolder).
VERSIONS = {2: ("pythonfmu", "fmi2.py", ""), 3: ("pythonfmu3", "fmi3.py", "fmi3")}

#: The default output folder, in the current folder.
DEFAULT_DEST = pathlib.Path("build") / "fmus"
#: Files the native library reads from the FMU's resources folder.
PYTHON_CONFIG, PYTHON_CONFIG_SCRIPT, BRIDGE = ("uvwaves_python.cfg", "uvwaves_python.py",
                                               "uvwaves_bridge.txt")
#: A vehicle plant's vehicle file and hull coefficients in its bundle (JSON).
VEHICLE_RESOURCE = "vehicle.json"

#: The FMU's script module as pythonfmu loads it (``<script>_<tag>.py``).
ENTRY = '''"""{model_identifier}: this FMU's script module, written by uvwaves' build.

Its model is {script} in the package {bundle}, which
holds the FMU's own copies of the packages it imports.
"""

from {bundle}.{module} import {base} as Model
{slave_import}

class {model_identifier}(Model{slave_base}):
    BUILD_TAG = {tag!r}
{attributes}'''


def bundle_name(tag):
    """The package holding the Python code of the FMU of build tag ``tag``."""
    return f"uvwaves_bundle_{tag}"


@dataclasses.dataclass(frozen=True)
class Entry:
    """What makes a Python FMU of the project: its model identifier, its
    script in ``fmu_src/`` and the script's class its class derives from,
    class attributes (name -> a string) and files for its bundle (name -> text)."""

    model_identifier: str
    script: str
    base: str
    attributes: tuple = ()
    files: tuple = ()

    def key(self):
        """What of the entry goes into the FMU's tag besides its sources."""
        return json.dumps(dataclasses.asdict(self))

    def text(self, tag, fmi):
        """The script module (``ENTRY``) of the FMU of this tag and FMI version.
        For FMI 3.0 the class line also names Fmi3Slave, as pythonfmu3's builder
        wants to read (the adapter's base already has it)."""
        bundle = bundle_name(tag)
        return ENTRY.format(
            model_identifier=self.model_identifier, script=self.script, bundle=bundle,
            module=pathlib.Path(self.script).stem, base=self.base, tag=tag,
            slave_import=f"from {bundle}.uvwaves_fmi.fmi3 import Fmi3Slave" if fmi == 3 else "",
            slave_base=", Fmi3Slave" if fmi == 3 else "",
            attributes="".join(f"    {name} = {value!r}\n" for name, value in self.attributes))


def _package_files(package, fmi):
    """The package's modules an FMU of this FMI version bundles."""
    unused = {name for version, (_, name, _) in VERSIONS.items() if version != fmi}
    return sorted(path for path in package_folder(package).rglob("*.py")
                  if "__pycache__" not in path.parts
                  and (package != "uvwaves_fmi" or path.name not in unused))


def _bundled_name(package, path):
    """A bundled module's name in the FMU's sources (``uvwaves/kernel/abi.py``)."""
    return f"{package}/{path.relative_to(package_folder(package)).as_posix()}"


def source_tag(entry, fmi=2):
    """Hash of everything a Python FMU is made of: its :class:`Entry`, its
    script, the bundle's loader, both packages, the native library's
    sources, the FMI version and the version of the pythonfmu package that
    builds it."""
    script = entry.script
    digest = hashlib.sha256(f"FMI {fmi} {metadata.version(VERSIONS[fmi][0])}".encode())
    digest.update(entry.key().encode())
    native = sorted(NATIVE.glob("*.[ch]")) + [NATIVE / PYTHON_CONFIG_SCRIPT]
    named = ([(script, FMU_SOURCES / script), (BUNDLE_LOADER, FMU_SOURCES / BUNDLE_LOADER)]
             + [(_bundled_name(p, f), f) for p in PACKAGES for f in _package_files(p, fmi)]
             + [(path.relative_to(FMU_SOURCES).as_posix(), path) for path in native])
    for name, path in named:
        digest.update(name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:12]


def _entry(model_identifier):
    """The :class:`Entry` of a Python FMU of the project: a controller's class
    derives from the script's ``Controller`` and takes the law its name names."""
    script = {**FMUS, **BENCHMARK_FMUS}[model_identifier]
    return Entry(model_identifier, script,
                 "Controller" if script == CONTROLLER_SCRIPT else model_identifier)


def fmu_tag(model_identifier, fmi=2):
    """The source tag (:func:`source_tag`) of a project FMU by name, which its
    modelDescription's ``version`` holds."""
    if model_identifier in C_FMUS:
        return c_fmu_tag(model_identifier)
    entry = _entry(model_identifier)
    return source_tag(entry, fmi)


def fmu_path(model_identifier, dest=DEFAULT_DEST, fmi=2):
    """Where ``build_one`` writes an FMU."""
    return pathlib.Path(dest) / VERSIONS[fmi][2] / f"{model_identifier}.fmu"


def _run_builder(job, packages):
    """pythonfmu's build of ``job`` (see build_worker) in a process of its own,
    the bundled ``packages`` folder on its path; the archive's path."""
    path = os.pathsep.join(filter(None, (str(packages), os.environ.get("PYTHONPATH"))))
    run = subprocess.run([sys.executable, "-m", _BUILD_WORKER, json.dumps(job)],
                         capture_output=True, text=True, env={**os.environ, "PYTHONPATH": path})
    if run.returncode != 0:
        lines = run.stderr.strip().splitlines()
        raise RuntimeError(f"building {job['model_identifier']} failed: "
                           f"{lines[-1] if lines else 'no message'}\n{run.stderr[-4000:]}")
    return pathlib.Path(json.loads(run.stdout.strip().splitlines()[-1]))


#: The module that runs pythonfmu's builder for one FMU.
_BUILD_WORKER = "uvwaves_orchestrator.toolchain.build_worker"


def python_description():
    """``resources/uvwaves_python.cfg``: this interpreter, for native hosts."""
    return subprocess.run([sys.executable, str(NATIVE / PYTHON_CONFIG_SCRIPT)], check=True,
                          capture_output=True, text=True).stdout


def _finish_archive(built, final, package, bundle, binaries, extra):
    """Copy the FMU, moving pythonfmu's copy of itself (``resources/<package>/``)
    into the FMU's bundle, putting ``binaries`` ({folder: native library}) in
    place of pythonfmu's (its Linux binary stays where no native Linux library
    is given; its Windows binary, which needs a Windows Python, never does)
    and adding ``extra`` ({archive name: bytes}).

    The build itself needs the installed package (its builder checks the
    slave's base class), so this happens on the finished archive.
    """
    prefix = f"resources/{package}/"
    ours = TARGETS["linux"].binaries.values()
    with zipfile.ZipFile(built) as source, \
            zipfile.ZipFile(final, "w", zipfile.ZIP_DEFLATED) as target:
        for entry in source.infolist():
            name = entry.filename
            if name.startswith("sources/"):
                continue   # pythonfmu's C++ sources describe binaries that are not there
            if name.startswith("binaries/") and (
                    binaries or not any(name.startswith(f"{folder}/") for folder in ours)):
                continue
            if name.startswith(prefix):
                name = f"resources/{bundle}/{package}/" + name[len(prefix):]
            target.writestr(name, source.read(entry))
        for folder, library in binaries.items():
            target.write(library, f"{folder}/{_model_identifier(source)}"
                                  f"{pathlib.Path(library).suffix}")
        for name, data in extra.items():
            target.writestr(name, data)
        kept = [n for n in target.namelist() if n.startswith("binaries/")]
    if not kept:
        raise RuntimeError(f"{final}: {package} wrote no binaries; is the {package} in use an "
                           "FMU's bundled copy instead of the installed package?")


def _model_identifier(archive):
    """The model identifier an FMU archive's binaries are named after."""
    text = archive.read("modelDescription.xml").decode()
    return re.search(r'modelIdentifier="([^"]+)"', text).group(1)


def vehicle_entry(vehicle_file):
    """The :class:`Entry` of the plant for a vehicle file: a subclass of
    UnderwaterVehicle named after the vehicle, reading the file's tables and
    its hull coefficients' from its bundle (``VEHICLE_RESOURCE``)."""
    from uvwaves.vehicle_file import (VehicleFileError, coefficients_path, load_vehicle,
                                      read_vehicle_file)
    vehicle = load_vehicle(vehicle_file)   # checks the file (and its coefficients)
    if vehicle.name in FMUS or vehicle.name in BENCHMARK_FMUS:
        raise VehicleFileError(f"{vehicle_file}: key 'name' = {vehicle.name!r} is not allowed: it is "
                         "the name of one of the project's FMUs")
    data = read_vehicle_file(vehicle_file)
    sidecar = coefficients_path(vehicle_file, data)
    coefficients = read_vehicle_file(sidecar) if sidecar is not None and sidecar.exists() else None
    stored = json.dumps({"vehicle": data, "coefficients": coefficients}, indent=1)
    return Entry(vehicle.name, FMUS["UnderwaterVehicle"], "UnderwaterVehicle",
                 (("VEHICLE_RESOURCE", VEHICLE_RESOURCE),), ((VEHICLE_RESOURCE, stored),))


def vehicle_tag(vehicle_file, fmi=2):
    """The source tag of the plant FMU for a vehicle file (see source_tag)."""
    entry = vehicle_entry(vehicle_file)
    return source_tag(entry, fmi)


def _write_bundle(folder, entry, fmi):
    """An FMU's bundle (see uvwaves_bundle.py): the loader as its __init__.py,
    the packages and the script as they are, the FMI version the adapter
    takes (``uvwaves_fmi/target.py``) and the entry's files."""
    folder.mkdir(parents=True)
    shutil.copyfile(FMU_SOURCES / BUNDLE_LOADER, folder / "__init__.py")
    for package in PACKAGES:
        for path in _package_files(package, fmi):
            copy = folder / package / path.relative_to(package_folder(package))
            copy.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(path, copy)
    (folder / "uvwaves_fmi" / "target.py").write_text(
        f'"""Written by orchestrator/toolchain/build.py."""\n\nFMI_VERSION = {fmi}\n')
    shutil.copyfile(FMU_SOURCES / entry.script, folder / entry.script)
    for name, text in entry.files:
        (folder / name).write_text(text)


#: Notes this process has printed (said once, however many FMUs it builds).
_NOTED = []


def build_one(model_identifier, dest=DEFAULT_DEST, fmi=2, native=True, vehicle=None):
    """Build one FMU (FMI version ``fmi``) under ``dest``; returns its path.

    ``native=False`` keeps pythonfmu's Linux binary (as happens, with a
    one-line note, where no C compiler is found). With ``vehicle`` (a vehicle
    file) the plant is built for that vehicle, named after it; then
    ``model_identifier`` is ignored.
    """
    entry = vehicle_entry(vehicle) if vehicle is not None else _entry(model_identifier)
    model_identifier = entry.model_identifier
    tag = source_tag(entry, fmi)
    bundle = bundle_name(tag)
    final = fmu_path(model_identifier, dest, fmi)
    final.parent.mkdir(parents=True, exist_ok=True)
    work = pathlib.Path(dest) / ".native"
    libraries, kernels = {}, {}
    if native:
        try:   # kept with the kernels, for every build (its name carries its sources' digest)
            shared = native_code.precompiled_folder()
            libraries = {name: native_code.compile_native(fmi, shared, name) for name in TARGETS}
        except OSError:   # no usable cache folder: keep the library with the build
            libraries = {name: native_code.compile_native(fmi, work, name) for name in TARGETS}
        libraries = {name: path for name, path in libraries.items() if path is not None}
        if "linux" not in libraries:
            print(f"{model_identifier}: no C compiler found (set CC); using pythonfmu's Linux "
                  "binary, which native hosts cannot load", file=sys.stderr)
        if "windows" not in libraries and not _NOTED:
            _NOTED.append("windows")   # once per process, not per FMU
            print("uvwaves: no mingw-w64 cross-compiler (Debian: gcc-mingw-w64-x86-64): the FMUs "
                  "get no Windows binaries", file=sys.stderr)
        try:
            kernels = native_code.compile_kernels()
        except OSError:   # no usable cache folder: keep the library with the build
            kernels = native_code.compile_kernels(work)
    resources = {f"resources/{KERNELS_LIBRARY}{KERNELS_SUFFIXES[name]}": path.read_bytes()
                 for name, path in kernels.items() if name in libraries}
    if "linux" in libraries:
        resources |= {f"resources/{PYTHON_CONFIG}": python_description(),
                 f"resources/{PYTHON_CONFIG_SCRIPT}": (NATIVE / PYTHON_CONFIG_SCRIPT).read_bytes(),
                 f"resources/{BRIDGE}": f"{bundle}.uvwaves_fmi.bridge\n"}
    with tempfile.TemporaryDirectory(prefix="uvwaves_fmu_") as temp:
        temp = pathlib.Path(temp)
        _write_bundle(temp / "src" / bundle, entry, fmi)
        script_copy = temp / f"{pathlib.Path(entry.script).stem}_{tag}.py"
        script_copy.write_text(entry.text(tag, fmi))
        model_path = temp / MODEL_FILE if kernels else None
        built = _run_builder({"fmi": fmi, "script": str(script_copy),
                              "model_identifier": model_identifier, "bundle": bundle,
                              "dest": str(temp / f"{model_identifier}.fmu"),
                              "project": [str(temp / "src" / bundle)],
                              "model_file": None if model_path is None else str(model_path)},
                             temp / "src")
        model = model_path.read_bytes() if model_path is not None and model_path.exists() \
            else None
        if model is not None:
            resources[f"resources/{MODEL_FILE}"] = model
        # a target with no Python backend (Windows) runs only a compiled model
        binaries = {TARGETS[name].binaries[fmi]: path for name, path in libraries.items()
                    if name == "linux" or (model is not None and name in kernels)}
        partial = final.with_suffix(f".{os.getpid()}.tmp")
        _finish_archive(built, partial, VERSIONS[fmi][0], bundle, binaries, resources)
        os.replace(partial, final)   # atomic: a process building the same FMU never
        # sees, or leaves, half an archive
    return final


def c_fmu_tag(model_identifier):
    """Hash of a C FMU's source and of its twin's interface (see source_tag)."""
    source, twin = C_FMUS[model_identifier]
    digest = hashlib.sha256((FMU_SOURCES / source).read_bytes())
    digest.update(fmu_tag(twin, 2).encode())
    return digest.hexdigest()[:12]


def build_c_fmu(model_identifier, dest=DEFAULT_DEST):
    """Build a C FMU (FMI 2.0; no Python inside) under ``dest``; returns its path,
    or None without a C compiler.

    Its modelDescription is its twin's (the same variables, value references,
    units and start values) with its own name and capabilities: no FMU state,
    no variable communication step size, no execution tool; the value
    references and start values reach the C code as ``variables.h``.
    """
    import uuid
    import xml.etree.ElementTree as ElementTree
    if compiler() is None:
        print(f"{model_identifier}: no C compiler found (set CC); not built", file=sys.stderr)
        return None
    import fmpy
    source, twin = C_FMUS[model_identifier]
    tag = c_fmu_tag(model_identifier)
    final = fmu_path(model_identifier, dest)
    final.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="uvwaves_c_fmu_") as temp:
        temp = pathlib.Path(temp)
        with zipfile.ZipFile(build_one(twin, temp, 2, native=False)) as archive:
            root = ElementTree.fromstring(archive.read("modelDescription.xml"))
        guid = str(uuid.uuid5(uuid.NAMESPACE_URL, f"uvwaves/{model_identifier}/{tag}"))
        root.set("modelName", model_identifier)
        root.set("guid", guid)
        root.set("version", tag)
        root.set("generationTool", "uvwaves orchestrator/toolchain/build.py (C, no Python)")
        root.set("description", root.get("description", "").replace("uvwaves", "uvwaves, in C"))
        cosimulation = root.find("CoSimulation")
        cosimulation.attrib.clear()
        cosimulation.attrib.update({
            "modelIdentifier": model_identifier, "needsExecutionTool": "false",
            "canHandleVariableCommunicationStepSize": "false", "canInterpolateInputs": "false",
            "canBeInstantiatedOnlyOncePerProcess": "false", "canGetAndSetFMUstate": "false",
            "canSerializeFMUstate": "false", "canNotUseMemoryManagementFunctions": "true"})
        variables = root.find("ModelVariables").findall("ScalarVariable")
        header = [f'#define GUID "{guid}"', f"#define N_VARIABLES {len(variables)}"]
        starts = []
        for variable in variables:
            if variable.find("Real") is None:
                raise RuntimeError(f"{model_identifier}: variable {variable.get('name')} is not "
                                   "Real; the C FMU has Real variables only")
            header.append(f"#define VR_{variable.get('name')} {variable.get('valueReference')}")
            start = variable.find("Real").get("start")
            starts.append(repr(float(start)) if start is not None else "NAN")
        header.append(f"static const double START_VALUES[N_VARIABLES] = {{{', '.join(starts)}}};")
        header += _c_checks(twin)
        (temp / "variables.h").write_text("\n".join(header) + "\n")
        library = temp / f"{model_identifier}.so"
        headers = pathlib.Path(fmpy.__file__).parent / "c-code"
        compile_library((FMU_SOURCES / source,), library, (headers, temp, NATIVE), ("-D_GNU_SOURCE",),
                        ("-lm",), model_identifier)
        partial = final.with_suffix(f".{os.getpid()}.tmp")
        with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as archive:
            archive.writestr("modelDescription.xml", ElementTree.tostring(
                root, encoding="UTF-8", xml_declaration=True))
            archive.write(library, f"binaries/linux64/{model_identifier}.so")
        os.replace(partial, final)
    return final


def _c_checks(law_name):
    """``variables.h``'s checks of a C FMU's parameters, from its twin law's
    fields (their ``validation.Allowed``): CHECKS, N_CHECKS and the message
    for a value that is not finite."""
    from uvwaves.validation import NOT_FINITE
    law = next(law for law in LAWS if law.name == law_name)
    rows = []
    for field in dataclasses.fields(law.settings):
        allowed = field.metadata["allowed"]
        if allowed.kind != "real" or allowed.when is not None:
            raise RuntimeError(f"{law_name}.{field.name}: a C FMU checks real ranges only")
        rows.append(f'    {{VR_{field.name}, "{field.name}", {_c_double(allowed.low)}, '
                    f'{_c_double(allowed.high)}, {int(allowed.above)}, {json.dumps(allowed.text)}}},')
    return ["typedef struct {", "    int vr;", "    const char *name;", "    double low, high;",
            "    int above; /* 1: strictly above low */", "    const char *allowed;", "} Check;",
            f"#define N_CHECKS {len(rows)}", f"#define NOT_FINITE {json.dumps(NOT_FINITE)}",
            "static const Check CHECKS[N_CHECKS] = {", *rows, "};"]


def _c_double(value):
    """A double as C reads it back exactly (infinities by name)."""
    return "INFINITY" if value == math.inf else "-INFINITY" if value == -math.inf else repr(value)


def build_all(dest=DEFAULT_DEST, fmi=2):
    """Build every FMU under ``dest``: FMI 2.0, and with ``fmi=3`` FMI 3.0 too;
    the C FMUs (FMI 2.0) where a C compiler is found.

    Returns {(model identifier, FMI version): path}.
    """
    versions = (2, 3) if fmi == 3 else (2,)
    built = {(name, version): build_one(name, dest, version)
             for version in versions for name in FMUS}
    for name in C_FMUS:
        path = build_c_fmu(name, dest)
        if path is not None:
            built[(name, 2)] = path
    return built


def build(dest=DEFAULT_DEST, fmi=2, vehicle=None):
    """Every FMU under ``dest`` (:func:`build_all`), or with ``vehicle`` (a
    vehicle file) only the plant for it, FMI 2.0 and with ``fmi=3`` 3.0 too.
    Returns {(model identifier, FMI version): path}."""
    if vehicle is None:
        return build_all(dest, fmi)
    paths = [build_one(None, dest, version, vehicle=vehicle)
             for version in ((2, 3) if fmi == 3 else (2,))]
    return {(path.stem, 3 if path.parent.name == "fmi3" else 2): path for path in paths}


def main(argv=None):
    """``python build_fmu.py``: the same as ``uvwaves build``."""
    parser = argparse.ArgumentParser(description="Build the uvwaves FMUs (FMI co-simulation).")
    parser.add_argument("--dest", default=str(DEFAULT_DEST),
                        help=f"output folder (default {DEFAULT_DEST}, in the current folder)")
    parser.add_argument("--fmi", type=int, choices=(2, 3), default=2,
                        help="2: FMI 2.0 only (default); 3: FMI 3.0 as well, into DEST/fmi3/")
    parser.add_argument("--vehicle", default=None,
                        help="build only the plant, for this vehicle file (named after it)")
    arguments = parser.parse_args(argv)
    for (name, version), path in build(arguments.dest, arguments.fmi, arguments.vehicle).items():
        print(f"{name} (FMI {version}.0): {path} ({path.stat().st_size / 1024:.0f} kB)")
    return 0
