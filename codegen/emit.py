"""Emission: CasADi's CodeGenerator writes the math, Mako templates write the glue around it.

Output for robot NAME, all symbols prefixed ``NAME_``:
  generated/hkd_model.h          robot-independent interface (dimensions, layout offsets, dispatch-table type)
  generated/hkd_abi.json         the same facts and the runtime's structs and statuses, for the Python binding
  generated/NAME/NAME_<fn>.c/.h  one CasADi translation unit per function (small files compile fast)
  generated/NAME/NAME_model.h/.c robot constants and the dispatch table
  generated/NAME/build.mk        source lists for the Makefile

Generation is all-or-nothing: files are written to a temporary folder and swapped in only when everything
succeeded, so a bad robot file leaves ``generated/`` as it was. Output is byte-identical on rerun (no timestamps,
floats printed with repr)."""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path
from typing import Callable

import casadi as ca
from mako.lookup import TemplateLookup

from . import model as hkd
from . import q_kernel
from .abi import render_abi
from .layout import LAYOUTS
from .robot import RobotDescription, load_robot

ROOT = Path(__file__).resolve().parent.parent
TEMPLATES_DIR = ROOT / "templates"
GENERATED_DIR = ROOT / "generated"
CODEGEN_OPTS = dict(with_header=True, casadi_real="double", casadi_int="int")


def c_float(v: float) -> str:
    """Shortest round-trip decimal; valid C99 double literal."""
    s = repr(float(v))
    return s if any(ch in s for ch in ".en") else s + ".0"


def _lookup() -> TemplateLookup:
    return TemplateLookup(directories=[str(TEMPLATES_DIR)], strict_undefined=True, output_encoding=None)


def _size(sp: ca.Sparsity) -> str:
    return str(sp.nnz()) if sp.is_dense() else f"{sp.size1()}x{sp.size2()}: {sp.nnz()}, sparse"


def _signature(f: ca.Function) -> tuple[list[tuple[str, str]], list[tuple[str, str]]]:
    return ([(f.name_in(i), _size(f.sparsity_in(i))) for i in range(f.n_in())],
            [(f.name_out(i), _size(f.sparsity_out(i))) for i in range(f.n_out())])


def render_interface(functions: dict[str, ca.Function]) -> str:
    return _lookup().get_template("hkd_model.h.mako").render(
        nx=hkd.NX, nu=hkd.NU, nb=hkd.NB, nleg=hkd.NLEG, nref=hkd.NREF, nw=hkd.NW, nwt=hkd.NWT, ngrf=hkd.NGRF,
        nmode=hkd.NMODE, nkept=hkd.NKEPT, qrow=hkd.QROW, gravity=repr(hkd.GRAVITY), layouts=LAYOUTS,
        functions=list(functions), signatures={k: _signature(f) for k, f in functions.items()})


def _work(f: ca.Function) -> tuple[int, int, int, int]:
    return f.sz_arg(), f.sz_res(), f.sz_iw(), f.sz_w()


def render_robot(desc: RobotDescription, functions: dict[str, ca.Function],
                 kernels: dict[int, q_kernel.QKernel]) -> dict[str, str]:
    name, names = desc.name, list(functions)
    sizes = [_work(f) for f in functions.values()] + [k.work() for k in kernels.values()]
    work = [max(s[i] for s in sizes) for i in range(4)]
    ctx = dict(
        name=name, NAME=name.upper(), source=desc.source, robot_file=f"robots/{name}/{desc.path.name}", c=c_float,
        functions=names, mass=desc.mass, foot_radius=desc.foot_radius, mu=desc.mu,
        standing_height=desc.standing_height, inertia=desc.inertia.flatten(order="F").tolist(),
        com=list(desc.com_in_trunk), hips=desc.hip_positions.flatten().tolist(),
        q_default=desc.q_default.flatten().tolist(), q_lower=desc.q_lower.flatten().tolist(),
        q_upper=desc.q_upper.flatten().tolist(), dq_max=desc.dq_max.flatten().tolist(),
        tau_max=desc.tau_max.flatten().tolist(), armature=[a for leg in desc.legs for a in leg.armature],
        work=work,
        q_flops=[kernels[m].flops() for m in range(hkd.NMODE)],
        n_in={k: f.n_in() for k, f in functions.items()}, n_out={k: f.n_out() for k, f in functions.items()},
        gen_srcs=" ".join(f"$({name.upper()}_GEN_DIR)/{name}_{k}.c"
                          for k in names + [k.derivatives.name() for k in kernels.values()]),
    )
    lk = _lookup()
    return {
        f"{name}_model.h": lk.get_template("robot_model.h.mako").render(**ctx),
        f"{name}_model.c": lk.get_template("robot_model.c.mako").render(**ctx),
        "build.mk": lk.get_template("build.mk.mako").render(**ctx),
    }


def _write_function(f: ca.Function, prefixed: str, folder: Path) -> None:
    cg = ca.CodeGenerator(f"{prefixed}.c", CODEGEN_OPTS)
    cg.add(renamed(f, prefixed))
    cg.generate(str(folder) + os.sep)


def renamed(f: ca.Function, new_name: str) -> ca.Function:
    """The same function under the robot-prefixed C name."""
    sx_in = f.sx_in()
    return ca.Function(new_name, sx_in, f.call(sx_in), f.name_in(), f.name_out(), dict(cse=True))


def generate(robot: str | Path, out_root: Path = GENERATED_DIR,
             progress: Callable[[str], None] | None = None) -> Path:
    """Validate the robot file, then (re)write ``out_root/<name>/`` and ``out_root/hkd_model.h`` atomically."""
    desc = load_robot(robot)  # raises RobotFileError before anything is written
    functions = hkd.build_functions(desc)
    kernels = q_kernel.build_kernels(desc)
    kernel_of = {hkd.q_function_name(m): k for m, k in kernels.items()}
    lookup = _lookup()
    out_root = Path(out_root)
    out_root.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{desc.name}-", dir=out_root))
    try:
        for key, f in functions.items():
            if progress:
                progress(key)
            k = kernel_of.get(key)
            if k:  # derivatives from CasADi, products from the template
                _write_function(k.derivatives, f"{desc.name}_{k.derivatives.name()}", tmp)
                for fname, text in q_kernel.render(desc.name, k, lookup).items():
                    (tmp / fname).write_text(text)
            else:
                _write_function(f, f"{desc.name}_{key}", tmp)
        for fname, text in render_robot(desc, functions, kernels).items():
            (tmp / fname).write_text(text)
        (tmp / "hkd_model.h.new").write_text(render_interface(functions))
        (tmp / "hkd_abi.json.new").write_text(render_abi(list(functions)))
        final, backup = out_root / desc.name, out_root / f".{desc.name}.old"
        shutil.rmtree(backup, ignore_errors=True)
        os.replace(tmp / "hkd_model.h.new", out_root / "hkd_model.h")
        os.replace(tmp / "hkd_abi.json.new", out_root / "hkd_abi.json")
        if final.exists():
            os.replace(final, backup)
        os.replace(tmp, final)
        shutil.rmtree(backup, ignore_errors=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return out_root / desc.name
