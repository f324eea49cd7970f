"""The one error the URDF importer raises: what cannot be imported, and the file it is about."""

from __future__ import annotations

from pathlib import Path


class URDFImportError(ValueError):
    """The URDF is not a 12-joint quadruped this toolchain can map, or the import cannot be written. The message names
    the file (``path``; None when ``problem`` names it itself) and what is wrong."""

    def __init__(self, path: Path | str | None, problem: str):
        super().__init__(problem if path is None else f"{path}: {problem}")
