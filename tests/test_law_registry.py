"""A control law added in three places (uvwaves.control) runs everywhere.

The worked example of the registry: a copy of the source tree gets a new
law - a dataclass, a jitable function and an entry in ``LAWS``, nothing
else - and a fresh process checks that its number, the compiled kernel's
dispatch (the controller FMU's path), the law in ``uvwaves.simulate``, its FMU's
variables, its script and the build's FMU list all have it.
"""

import os
import pathlib
import shutil
import subprocess
import sys

import pytest

from uvwaves.fastpath import NUMBA

ROOT = pathlib.Path(__file__).resolve().parents[1]

#: The three places: the law's parameters and its function, then its entry.
NEW_LAW = '''
@jitable
def p_law(gains, inputs):
    """Proportional depth and heading control (a test law)."""
    return (gains[2], saturate(gains[3] * (gains[0] - inputs[0]), gains[4]),
            saturate(gains[3] * wrap_angle(gains[1] - inputs[1]), gains[4]))


@dataclasses.dataclass(frozen=True)
class DepthHeadingP(ControlLaw):
    """Proportional control (a test law)."""

    depth_setpoint: float = parameter(10.0, "m", "Desired depth z_d", DEPTHS)
    heading_setpoint: float = parameter(0.2, "rad", "Desired heading psi_d", ANGLES)
    thrust_command: float = parameter(50.0, "N", "Constant thrust f_u", THRUSTS)
    gain: float = parameter(-40.0, "N.m/m", "Proportional gain", within(-1e6, 0.0, "N.m/m"))
    moment_limit: float = parameter(69.6, "N.m", "Saturation of the commanded moments",
                                    within(0.0, 1e5, "N.m"))

    inputs: ClassVar[tuple] = ("z", "psi")


'''
ENTRY = '''    Law("DepthHeadingP", DepthHeadingP, p_law, "Proportional depth and heading (a test law)"),
)
'''

CHECK = r'''
import importlib
import pathlib
import sys

import numpy as np
import uvwaves
from uvwaves.control import LAWS, LawNumber, DepthHeadingP
from uvwaves.fastpath import FastLaw
from uvwaves_fmi.interfaces import CONTROLLER_VARIABLES
from uvwaves_orchestrator.toolchain import build

law = DepthHeadingP()
assert LawNumber.DepthHeadingP == len(LAWS) - 1 == 3
# the kernel's dispatch, as a controller FMU calls it
values = np.array([10.7, 0.05, 0.0, 0.0, 0.0])
assert FastLaw.supports(law)
assert FastLaw(law, np.arange(5)).update(values)
assert tuple(values[2:]) == law(10.7, 0.05), (values, law(10.7, 0.05))
# the law in the loop of a monolithic run (uvwaves.simulate takes the kernel's
# path for a law FastLaw supports; the reference's is cheaper to start here)
run = uvwaves.simulate(controller=law, duration=5.0, reference=True)
assert abs(run.state[-1][2] - 12.0) > 1e-3      # the law did act
# its FMU: variables, script, the build's list
names = [variable.name for variable in CONTROLLER_VARIABLES["DepthHeadingP"]]
assert names == ["z", "psi", "thrust", "fin_pitch_moment", "fin_yaw_moment", "depth_setpoint",
                 "heading_setpoint", "thrust_command", "gain", "moment_limit"], names
assert build.FMUS["DepthHeadingP"] == "controller.py"
assert str(build.FMU_SOURCES).startswith(str(pathlib.Path.cwd())), build.FMU_SOURCES   # the copy
# the FMU's Python code as the build bundles it, its script module the build's
entry = build._entry("DepthHeadingP")
build._write_bundle(pathlib.Path("bundled") / build.bundle_name("probe"), entry, 2)
pathlib.Path("bundled", "controller_probe.py").write_text(entry.text("probe", 2))
sys.path.insert(0, "bundled")
slave = importlib.import_module("controller_probe").DepthHeadingP(instance_name="probe",
                                                                  resources=".")
xml = slave.to_xml()
declared = [v.get("name") for v in xml.iter("ScalarVariable")] or \
    [v.get("name") for v in xml.find("ModelVariables")]
assert declared == names, declared
print("ok", run.state[-1][2])
'''


@pytest.mark.skipif(not NUMBA, reason="numba is not installed")
def test_a_law_added_in_three_places_runs_in_the_kernel_the_fmu_and_simulate(tmp_path):
    # the checkout's folders, orchestrator/ under its installed name
    for part, name in (("fmu_src", "fmu_src"), ("orchestrator", "uvwaves_orchestrator")):
        shutil.copytree(ROOT / part, tmp_path / name,
                        ignore=shutil.ignore_patterns("__pycache__"))
    control = tmp_path / "fmu_src" / "uvwaves" / "control.py"
    text = control.read_text()
    anchor, end_of_table = "class Law(NamedTuple):", "\n)\n\n#: A law's number"
    assert text.count(anchor) == 1 and text.count(end_of_table) == 1
    text = text.replace(anchor, NEW_LAW.lstrip() + anchor)
    text = text.replace(end_of_table, "\n" + ENTRY + "\n#: A law's number")
    control.write_text(text)
    run = subprocess.run(
        [sys.executable, "-c", CHECK], capture_output=True, text=True, timeout=600, cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": f"{tmp_path / 'fmu_src'}{os.pathsep}{tmp_path}",
             "UVWAVES_CACHE_DIR": str(tmp_path / "cache")})
    assert run.returncode == 0, run.stderr[-3000:]
    assert run.stdout.startswith("ok")
