"""The plant's parameters are described once (uvwaves.plant): the FMU
variables, the kernel's layouts, the Python and C checks and the reference
table are all made from the descriptions, and each has a physical range."""

import ctypes
import dataclasses
import math
import pathlib
import sys

import numpy as np
import pytest

import uvwaves
from uvwaves.kernel import abi
from uvwaves.plant import PLANT_PARAMETERS, InitialConditions, PlantOptions, plant_fields
from uvwaves.validation import parameter, parameter_fields, within
from uvwaves.vehicle import HULL_PARAMETERS, PLANT_VEHICLE_FIELDS, VehicleParameters
from uvwaves.vehicle_file import load_vehicle
from uvwaves.waves import SeawayParameters

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "fmu_src"))
sys.path.insert(0, str(ROOT / "docs" / "_ext"))
try:   # the FMUs' adapter package is bundled into them, not installed; the docs' extension
    from uvwaves_fmi import bridge
    from uvwaves_fmi.interfaces import PLANT_VARIABLES, parameter_variables, plant_variables
    import uvwaves_reference
finally:
    del sys.path[:2]


@dataclasses.dataclass(frozen=True)
class DragScaled(VehicleParameters):
    """The paper's vehicle with one parameter more, as a maintainer adds one."""

    drag_scale: float = parameter(1.0, "1", "Scale of the drag coefficients",
                                  within(0.0, 10.0, ""))


@pytest.fixture
def added():
    """The plant's parameter sets with DragScaled for the vehicle's."""
    return (SeawayParameters, DragScaled, InitialConditions, PlantOptions)


def _allowed_records(cls):
    """The (value reference, AllowedRecord) pairs of a slave class's model file."""
    data = bridge.model_file(cls, 2)
    header = abi.descriptor_type("model").from_buffer_copy(data)
    variable = ctypes.sizeof(abi.descriptor_type("variable"))
    allowed = abi.descriptor_type("allowed")
    start = ctypes.sizeof(header) + header.n_variables * variable
    records = [allowed.from_buffer_copy(data, start + i * ctypes.sizeof(allowed))
               for i in range(header.n_allowed)]
    return [(record.reference, record) for record in records]


def test_a_parameter_added_to_its_description_reaches_every_place(added):
    """One field added to the vehicle's description: the FMU variable (unit,
    start, range), its place in the kernel's VEHICLE and PLANT layouts, the
    Python check and the C check (the model file's record the native library
    checks by), the reference table's row and a vehicle file's plant all carry
    it, and nothing of the existing parameters moves but by name."""
    fields = plant_fields(added)
    variables = parameter_variables(fields)
    new = next(v for v in variables if v.name == "drag_scale")
    assert (new.causality, new.unit, new.start, new.kind) == ("parameter", "1", 1.0, "Real")
    assert new.allowed[0].high == 10.0

    vehicle = abi.parameter_layout("vehicle", "", plant_fields((DragScaled,)))
    plant = abi.parameter_layout("plant", "", fields)
    assert vehicle.size == abi.VEHICLE.size + 1 and plant.size == abi.PLANT.size + 1
    assert plant["drag_scale"] == slice(plant.drag_scale, plant.drag_scale + 1)
    assert {name for name, _, _ in plant.fields} - {name for name, _, _ in abi.PLANT.fields} \
        == {"drag_scale"}

    with pytest.raises(ValueError, match=r"parameter 'drag_scale' = -1\.0 is not allowed: "
                                         r"must be from 0 to 10"):
        DragScaled(drag_scale=-1.0)
    assert DragScaled(drag_scale=2.0).drag_scale == 2.0

    class Slave:   # what the model file needs of a slave class
        VARIABLES = variables
        MODEL_KIND = abi.MODEL_PLANT

        @staticmethod
        def model_table():
            return None

        @staticmethod
        def build_guid():
            return "{00000000-0000-0000-0000-000000000000}"

    records = dict(_allowed_records(Slave))
    record = records[[v.name for v in variables].index("drag_scale")]
    assert (record.kind, record.low, record.high, record.text.decode()) == (
        abi.ALLOWED_KINDS["real"], 0.0, 10.0, "must be from 0 to 10")

    table = "\n".join(uvwaves_reference.variables_table(variables))
    assert "``drag_scale``" in table and "Scale of the drag coefficients" in table


def test_the_plant_variables_layouts_and_file_plants_follow_the_descriptions():
    """The plant FMU's parameters are the four sets' fields in order, with their
    units, starts and ranges; the kernel's PLANT layout holds the same names;
    VEHICLE and SEAWAY their sets'; a vehicle file's plant has them all but
    the ellipsoid's dimensions, started at the file's values."""
    fields = plant_fields()
    parameters = [v for v in PLANT_VARIABLES if v.causality == "parameter"]
    assert [v.name for v in parameters] == [field.name for field in fields]
    for variable, field in zip(parameters, fields):
        assert (variable.unit, variable.start, variable.allowed) == (
            field.metadata["unit"], field.default, (field.metadata["allowed"],))
    assert [name for name, _, _ in abi.PLANT.fields] == [field.name for field in fields]
    assert [name for name, _, _ in abi.VEHICLE.fields] == [
        field.name for field in parameter_fields(VehicleParameters)]
    assert [name for name, _, _ in abi.SEAWAY.fields] == [
        field.name for field in parameter_fields(SeawayParameters)] + ["g"]

    remus = load_vehicle(ROOT / "vehicles" / "remus100.toml")
    file_plant = {v.name: v for v in plant_variables(remus)}
    assert not set(HULL_PARAMETERS) & set(file_plant)
    assert set(PLANT_VEHICLE_FIELDS) <= set(file_plant)
    assert file_plant["mass"].start == remus.mass
    assert file_plant["r_cm"].start == remus.center_of_mass[2]
    assert remus.plant_tuned(remus.plant_values()).plant_values() == remus.plant_values()


@pytest.mark.parametrize("field", plant_fields(), ids=lambda field: field.name)
def test_every_plant_parameter_has_a_physical_range(field):
    """Each plant parameter's range is bounded (the values a real vehicle,
    seaway or run can have) and holds its default; a value just outside is
    refused with a message naming it."""
    allowed = field.metadata["allowed"]
    assert allowed.admits(field.default)
    if allowed.kind == "choice":
        assert allowed.choices
        return
    assert math.isfinite(allowed.low) and math.isfinite(allowed.high)
    outside = allowed.high * (1.0 + 1e-6) + 1.0
    assert not allowed.admits(outside)
    settings = next(s for s in PLANT_PARAMETERS if field in parameter_fields(s))
    when = {} if allowed.when is None else {allowed.when[0]: allowed.when[1][0]}
    with pytest.raises(ValueError, match=rf"parameter '{field.name}' = "):
        settings(**when, **{field.name: outside})


@pytest.mark.parametrize("name, value", [("mass", 1e300), ("rho", 100.0), ("g", 30.0),
                                         ("fin_stall_angle", 2.0), ("cd0", -1.0)])
def test_a_vehicle_is_held_to_the_plant_parameters_ranges(name, value):
    """A Vehicle (of a file, of BEM) refuses what the plant's parameter of the
    same name refuses, with the same message."""
    vehicle = VehicleParameters().vehicle()
    with pytest.raises(ValueError) as plant_error:
        VehicleParameters(**{name: value})
    with pytest.raises(ValueError) as vehicle_error:
        dataclasses.replace(vehicle, **{name: value})
    assert str(vehicle_error.value) == str(plant_error.value)


def test_the_seaway_of_the_parameters_is_the_constructors():
    """SeawayParameters.seaway gives the seaway the Seaway constructors give
    for the same numbers, bit for bit."""
    jonswap = SeawayParameters(wave_model=3, n_waves=40, seed=7, water_depth=50.0,
                               current_speed=0.5, current_direction=1.0).seaway(9.80)
    direct = uvwaves.Seaway.jonswap(
        SeawayParameters.significant_wave_height, SeawayParameters.peak_period, 3.3,
        n_waves=40, seed=7, water_depth=50.0, gravity=9.80).with_current(0.5, 1.0)
    for name in ("amplitude", "frequency", "phase", "heading"):
        np.testing.assert_array_equal(getattr(jonswap, name), getattr(direct, name))
    assert SeawayParameters(wave_model=0, wave_amplitude=1e300).seaway().n_waves == 0
