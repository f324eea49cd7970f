"""Where the project's build products are: ``build/<robot>/lib<robot>_hkd.so`` (``make ROBOT=<robot>``)."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BUILD_DIR = ROOT / "build"
GENERATED_DIR = ROOT / "generated"
ABI_FILE = GENERATED_DIR / "hkd_abi.json"


def shared_library(robot: str, library: str | Path | None = None) -> Path:
    """The model + runtime library of ``robot``; FileNotFoundError naming the make command when it is missing."""
    path = Path(library) if library else BUILD_DIR / robot / f"lib{robot}_hkd.so"
    if not path.is_file():
        raise FileNotFoundError(f"{path} not found: build it with `make ROBOT={robot}`")
    return path
