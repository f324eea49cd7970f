"""generated/hkd_abi.json (read by the Python binding) against the C definitions it describes: a program compiled
against runtime_c/include/hkd_controller.h (with hkd_mpc.h) and generated/hkd_model.h prints every struct size and field offset, every
status value and every layout offset, and they must equal what hkd.abi built from the file."""

from __future__ import annotations

import ctypes as C
import json
import subprocess

import pytest

from codegen import abi as source
from codegen.layout import LAYOUTS
from hkd import abi

from conftest import REPO

_LAYOUTS = {"x": abi.X, "u": abi.U, "ref": abi.REF, "w": abi.W, "w_terminal": abi.WT}  # as the binding read them


def _program() -> str:
    lines = ["#include <stddef.h>", "#include <stdio.h>", '#include "hkd_controller.h"', "int main(void) {"]
    for name, fields in abi._ABI["structs"].items():
        c_name = abi.STRUCT_PREFIX_OF.get(name, name)
        if name not in abi.STRUCT_PREFIX_OF:
            lines.append(f'  printf("size {name} %zu\\n", sizeof({c_name}));')
        for field, _ in fields:
            lines.append(f'  printf("offset {name}.{field} %zu\\n", offsetof({c_name}, {field}));')
            lines.append(f'  printf("fieldsize {name}.{field} %zu\\n", sizeof((({c_name}*)0)->{field}));')
    for i, status in enumerate(abi.STATUS_NAMES):
        lines.append(f'  printf("status {status} %d\\n", (int)HKD_{status});')
    lines.append('  printf("status COUNT %d\\n", (int)HKD_STATUS_COUNT);')
    for key, size in abi.SIZES.items():
        lines.append(f'  printf("sizes {key} %d\\n", (int)HKD_{key});')
    for key, layout in _LAYOUTS.items():
        for seg in layout.segments:
            lines.append(f'  printf("layout {key}.{seg.name} %d\\n", (int)HKD_{layout.name}_{seg.name.upper()});')
    lines.append('  printf("function_count %d\\n", (int)HKD_FN_COUNT);')
    for i, fn in enumerate(abi.FUNCTIONS):
        lines.append(f'  printf("function {fn} %d\\n", (int)HKD_FN_{fn.upper()});')
    lines += ["  return 0;", "}"]
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module")
def c_facts(tmp_path_factory) -> dict[str, int]:
    d = tmp_path_factory.mktemp("abi")
    (d / "abi.c").write_text(_program())
    subprocess.run(["cc", "-std=c99", "-Wall", "-Werror", f"-I{REPO / 'runtime_c/include'}",
                    f"-I{REPO / 'generated'}", str(d / "abi.c"), "-o", str(d / "abi")], check=True)
    out = subprocess.run([str(d / "abi")], check=True, capture_output=True, text=True).stdout
    return {k: int(v) for k, v in (line.rsplit(" ", 1) for line in out.splitlines())}


def test_struct_layouts_match_the_c_headers(c_facts):
    for name, struct in abi.STRUCTS.items():
        if name not in abi.STRUCT_PREFIX_OF:
            assert c_facts[f"size {name}"] == C.sizeof(struct), name
        for field, ctype in struct._fields_:
            assert c_facts[f"offset {name}.{field}"] == getattr(struct, field).offset, f"{name}.{field}"
            assert c_facts[f"fieldsize {name}.{field}"] == C.sizeof(ctype), f"{name}.{field}"


def test_statuses_match_the_c_enum(c_facts):
    for i, status in enumerate(abi.STATUS_NAMES):
        assert c_facts[f"status {status}"] == i
    assert c_facts["status COUNT"] == len(abi.STATUS_NAMES)


def test_sizes_layouts_and_function_table_match_the_c_header(c_facts):
    for key, size in abi.SIZES.items():
        assert c_facts[f"sizes {key}"] == size, key
    for key, layout in _LAYOUTS.items():
        assert layout.size == c_facts[f"sizes N{layout.name}"], key
        for seg in layout.segments:
            assert c_facts[f"layout {key}.{seg.name}"] == seg.offset, f"{key}.{seg.name}"
    assert c_facts["function_count"] == len(abi.FUNCTIONS)
    for i, fn in enumerate(abi.FUNCTIONS):
        assert c_facts[f"function {fn}"] == i, fn


def test_the_committed_file_is_what_codegen_describes():
    """The JSON the binding reads is codegen/abi.py's description (make check-generated compares the rest)."""
    committed = json.loads((REPO / "generated" / "hkd_abi.json").read_text())
    fresh = json.loads(source.render_abi(list(committed["functions"])))
    assert committed == fresh
    assert {k: v.size for k, v in LAYOUTS.items()} == {k: v["size"] for k, v in committed["layouts"].items()}
