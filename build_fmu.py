"""Build the uvwaves FMUs (FMI 2.0 co-simulation) with pythonfmu.

    python build_fmu.py [--dest DIR]        # default build/fmus/

Each FMU bundles its script from ``fmu_src/``, the physics package
``uvwaves``, the adapter package ``uvwaves_fmi`` and pythonfmu's Python
files. All four are stored under names that carry a hash of their sources
(``uvwaves_<tag>``, ``pythonfmu_<tag>``, ...), because a pythonfmu FMU
imports its modules into the host's interpreter: with plain names, a host
that has ``uvwaves`` or ``pythonfmu`` imported, or two FMUs built from
different sources, would share (or silently swap) code, and a host that
imports pythonfmu after loading an FMU would get the FMU's copy. The same
tag is the FMU's ``version`` and makes its GUID.
"""

import argparse
import hashlib
from importlib import metadata
import pathlib
import re
import sys
import tempfile
import zipfile

HERE = pathlib.Path(__file__).resolve().parent
SOURCE = HERE / "fmu_src"
PACKAGES = ("uvwaves", "uvwaves_fmi")

#: FMU model identifier -> its script in fmu_src/.
FMUS = {
    "UnderwaterVehicle": "underwater_vehicle.py",
    "DepthHeadingPD": "depth_heading_pd.py",
    "DepthHeadingFeedforward": "depth_heading_feedforward.py",
}

DEFAULT_DEST = HERE / "build" / "fmus"
_IMPORT = re.compile(r"^(\s*(?:from|import)\s+)(uvwaves_fmi|uvwaves)\b", re.MULTILINE)
_PYTHONFMU_IMPORT = re.compile(r"^(\s*(?:from|import)\s+)pythonfmu\b", re.MULTILINE)


def _package_files(package):
    return sorted((SOURCE / package).glob("*.py"))


def source_tag(script):
    """Hash of everything an FMU bundles: its script, both packages and the
    pythonfmu version."""
    digest = hashlib.sha256(metadata.version("pythonfmu").encode())
    for path in [SOURCE / script] + [f for p in PACKAGES for f in _package_files(p)]:
        digest.update(path.relative_to(SOURCE).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:12]


def _rename_imports(text, tag):
    return _IMPORT.sub(lambda m: f"{m.group(1)}{m.group(2)}_{tag}", text)


def _rename_pythonfmu(built, final, tag):
    """Copy the FMU, moving resources/pythonfmu/ to resources/pythonfmu_<tag>/.

    The build itself needs the installed pythonfmu (its builder checks the
    slave's base class), so the rename happens on the finished archive.
    """
    prefix = "resources/pythonfmu/"
    with zipfile.ZipFile(built) as source, zipfile.ZipFile(final, "w", zipfile.ZIP_DEFLATED) as target:
        for entry in source.infolist():
            data = source.read(entry)
            name = entry.filename
            if name.startswith(prefix):
                name = f"resources/pythonfmu_{tag}/" + name[len(prefix):]
            if name.startswith("resources/") and name.endswith(".py"):
                data = _PYTHONFMU_IMPORT.sub(lambda m: f"{m.group(1)}pythonfmu_{tag}",
                                             data.decode("utf-8")).encode("utf-8")
            target.writestr(name, data)
        binaries = [n for n in source.namelist() if n.startswith("binaries/")]
    if not binaries:
        raise RuntimeError(f"{final}: pythonfmu wrote no binaries; is the pythonfmu in use an "
                           "FMU's bundled copy instead of the installed package?")


def build_one(model_identifier, dest):
    """Build one FMU into ``dest``; returns its path."""
    from pythonfmu.builder import FmuBuilder

    script = FMUS[model_identifier]
    tag = source_tag(script)
    dest = pathlib.Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="uvwaves_fmu_") as temp:
        temp = pathlib.Path(temp)
        project = []
        for package in PACKAGES:
            target = temp / "src" / f"{package}_{tag}"
            target.mkdir(parents=True)
            for path in _package_files(package):
                (target / path.name).write_text(_rename_imports(path.read_text(), tag))
            project.append(target)
        text = _rename_imports((SOURCE / script).read_text(), tag)
        # The tag becomes a class attribute of the slave: its GUID and version.
        text, count = re.subn(rf"^(class {model_identifier}\(\w+\):\n)",
                              rf"\1    BUILD_TAG = {tag!r}\n", text, count=1, flags=re.MULTILINE)
        if count != 1:
            raise RuntimeError(f"{script}: no 'class {model_identifier}(...):' line to tag")
        module = f"{pathlib.Path(script).stem}_{tag}"
        script_copy = temp / f"{module}.py"
        script_copy.write_text(text)
        added_path = str(temp / "src")
        sys.path.insert(0, added_path)
        before = set(sys.modules)
        try:
            built = FmuBuilder.build_FMU(script_copy, dest=temp / f"{model_identifier}.fmu",
                                         project_files=project, canGetAndSetFMUstate=True,
                                         canSerializeFMUstate=True)
            final = dest / f"{model_identifier}.fmu"
            _rename_pythonfmu(built, final, tag)
        finally:
            # The builder imports the script; leave this process as it was.
            for name in set(sys.modules) - before:
                if tag in name:
                    del sys.modules[name]
            for entry in (added_path, str(temp)):
                while entry in sys.path:
                    sys.path.remove(entry)
    return final


def build_all(dest=DEFAULT_DEST):
    """Build every FMU into ``dest``; returns {model identifier: path}."""
    return {name: build_one(name, dest) for name in FMUS}


def main(argv=None):
    parser = argparse.ArgumentParser(description="Build the uvwaves FMUs (FMI 2.0 co-simulation).")
    parser.add_argument("--dest", default=str(DEFAULT_DEST),
                        help=f"output folder (default {DEFAULT_DEST.relative_to(HERE)})")
    arguments = parser.parse_args(argv)
    for name, path in build_all(arguments.dest).items():
        print(f"{name}: {path} ({path.stat().st_size / 1024:.0f} kB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
