"""The kernel's contract (uvwaves.kernel.abi) as C and Python each see it.

Nothing is written by hand on either side: the header is generated, C
prints what it makes of it, and every size and offset must be Python's.
"""

import ctypes
import subprocess

import numpy as np
import pytest

from uvwaves import fastpath
from uvwaves.kernel import abi as kernel_abi
from uvwaves.kernel import abi_c
from test_native import compiler


def c_view(tmp_path):
    """What a C compiler makes of kernel_abi.h: {name: number}."""
    cc = compiler()
    if cc is None:
        pytest.skip("no C compiler (cc or gcc)")
    (tmp_path / "kernel_abi.h").write_text(abi_c.c_header())
    lines = ['#include <stddef.h>', '#include <stdio.h>', '#include "kernel_abi.h"',
             "int main(void) {"]
    for type_name, fields in kernel_abi.DESCRIPTORS.values():
        lines.append(f'printf("sizeof {type_name} %zu\\n", sizeof({type_name}));')
        for field, _, _ in fields:
            lines.append(f'printf("offsetof {type_name}.{field} %zu\\n", '
                         f'offsetof({type_name}, {field}));')
    for layout in kernel_abi.LAYOUTS:
        for field, _, _ in layout.fields:
            macro = f"UVWAVES_{layout.name.upper()}_{field.upper()}"
            lines.append(f'printf("{macro} %d\\n", (int){macro});')
        lines.append(f'printf("UVWAVES_{layout.name.upper()}_SIZE %d\\n", '
                     f'(int)UVWAVES_{layout.name.upper()}_SIZE);')
    for name in abi_c.c_numbers():
        lines.append(f'printf("UVWAVES_{name} %lld\\n", (long long)UVWAVES_{name});')
    for prefix, codes in (("TYPE", kernel_abi.VARIABLE_TYPES),
                          ("CAUSALITY", kernel_abi.CAUSALITIES)):
        for name in codes:
            macro = f"UVWAVES_{prefix}_{name.upper()}"
            lines.append(f'printf("{macro} %d\\n", (int){macro});')
    for entry in kernel_abi.ENTRIES.values():   # the prototypes compile against the types
        lines.append(f"{entry.name.capitalize()}Entry {entry.name}_pointer = "
                     f"uvwaves_{entry.name}; (void){entry.name}_pointer;")
    lines += ["return 0;", "}"]
    (tmp_path / "view.c").write_text("\n".join(lines) + "\n")
    # the prototypes' functions are not linked: only their types are checked
    subprocess.run([cc, "-std=c11", "-Wall", "-Wextra", "-Werror", "-c", "view.c", "-o",
                    "view.o"], cwd=tmp_path, check=True)
    (tmp_path / "stubs.c").write_text('#include "kernel_abi.h"\n' + "".join(
        f"int64_t uvwaves_{e.name}({e.c_parameters()}) {{ return 0; }}\n"
        for e in kernel_abi.ENTRIES.values()))
    subprocess.run([cc, "-std=c11", "-Wall", "-Wextra", "-Wno-unused-parameter", "view.o",
                    "stubs.c", "-o", "view"], cwd=tmp_path, check=True)
    output = subprocess.run([str(tmp_path / "view")], capture_output=True, text=True,
                            check=True).stdout
    return {line.rsplit(" ", 1)[0]: int(line.rsplit(" ", 1)[1]) for line in output.splitlines()}


def test_c_and_python_see_the_same_layouts(tmp_path):
    seen = c_view(tmp_path)
    for name, (type_name, fields) in kernel_abi.DESCRIPTORS.items():
        structure = kernel_abi.descriptor_type(name)
        assert seen[f"sizeof {type_name}"] == ctypes.sizeof(structure)
        for field, _, _ in fields:
            assert seen[f"offsetof {type_name}.{field}"] == getattr(structure, field).offset
    for layout in kernel_abi.LAYOUTS:
        prefix = f"UVWAVES_{layout.name.upper()}"
        assert seen[f"{prefix}_SIZE"] == layout.size
        for field, _, _ in layout.fields:
            assert seen[f"{prefix}_{field.upper()}"] == getattr(layout, field)
    for name, value in abi_c.c_numbers().items():
        assert seen[f"UVWAVES_{name}"] == value, name
    for prefix, codes in (("TYPE", kernel_abi.VARIABLE_TYPES),
                          ("CAUSALITY", kernel_abi.CAUSALITIES)):
        for name, code in codes.items():
            assert seen[f"UVWAVES_{prefix}_{name.upper()}"] == ord(code), name


def test_every_layout_of_the_contract_is_in_the_header():
    """LAYOUTS holds every Layout abi defines (the header and the test above
    go through it)."""
    defined = {id(value) for value in vars(kernel_abi).values()
               if isinstance(value, kernel_abi.Layout)}
    assert defined == {id(layout) for layout in kernel_abi.LAYOUTS}


def test_layouts_tile_their_arrays():
    """Each field starts where the one before ends: no overlap, no hole."""
    for layout in kernel_abi.LAYOUTS:
        end = 0
        for field, size, _ in layout.fields:
            assert layout[field] == slice(end, end + size)
            end += size
        assert end == layout.size
    with pytest.raises(ValueError, match="repeated"):
        kernel_abi.Layout("bad", "", (("a", 1, ""), ("a", 2, "")))


def test_the_kernel_and_the_plant_use_the_described_arrays():
    """The arrays FastPlant gives the kernel have the described sizes, and the
    packed model puts each quantity at its field."""
    import uvwaves
    model = uvwaves.VehicleModel.from_parameters(uvwaves.VehicleParameters())
    plant = fastpath.FastPlant(model, uvwaves.Seaway.pierson_moskowitz(10.0, seed=1))
    assert plant.model.size == kernel_abi.MODEL.size
    assert plant.scratch.size == kernel_abi.STEP_SCRATCH.size
    assert plant._flow.size == kernel_abi.FLOW.size
    np.testing.assert_array_equal(plant.model[kernel_abi.MODEL["fluid"]],
                                  model.fluid_mass.ravel())
    np.testing.assert_array_equal(plant.model[kernel_abi.MODEL["inverse"]],
                                  model.inverse_mass.ravel())
    assert plant.model[kernel_abi.MODEL.hull_reach] == model.hull_reach
    # a descriptor built from what the plant gives has every field set
    native = plant.native_step(uvwaves.initial_state(),
                               np.arange(kernel_abi.STEP_REFERENCES, dtype=np.int64))
    if native is not None:
        fields = {**native, "clock": 1, "max_step": 0.01, "max_substeps": 1e6}
        descriptor = kernel_abi.descriptor_type("step")(**fields)
        assert all(getattr(descriptor, name) for name in fields)
        assert set(fields) == {field for field, _, _ in kernel_abi.DESCRIPTORS["step"][1]}


def test_every_entry_takes_the_arguments_abi_states():
    """Each C entry's implementation (kernel.entries) takes abi.ENTRIES' arguments,
    by name and in order (numba compiles it to that signature; a reordered
    argument of the same kind would compile and be wrong)."""
    import inspect
    from uvwaves.kernel import entries
    assert set(entries._ENTRY_FUNCTIONS) == set(kernel_abi.ENTRIES)
    for name, function in entries._ENTRY_FUNCTIONS.items():
        stated = [argument for argument, _ in kernel_abi.ENTRIES[name].arguments]
        assert list(inspect.signature(function).parameters) == stated, name
