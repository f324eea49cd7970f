"""Writing the robot folder atomically: nothing is written unless all of it is."""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path

from .urdf_errors import URDFImportError
from .urdf_text import _shown


def _write_folder(dest: Path, files: dict[str, str]) -> None:
    """Create or replace the folder ``dest`` holding ``files`` (other files already in it are kept), atomically: the
    new folder is built as a hidden sibling and renamed into place; on failure it, and any parent folders created
    for it, are removed and ``dest`` is as before."""
    created = []  # parent folders this call creates, deepest first
    p = dest.parent
    while not p.exists():
        created.append(p)
        p = p.parent
    tmp: Path | None = None
    try:
        dest.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{dest.name}-import-", dir=dest.parent))
        _fill(tmp, dest, files)
        _swap_in(tmp, dest)
        tmp = None
    except OSError as e:
        raise URDFImportError(None, f"{_shown(dest)}: cannot write the robot folder: {e.strerror or e}; "
                              "nothing was written") from None
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
            for d in created:
                try:
                    d.rmdir()
                except OSError:
                    break


def _fill(tmp: Path, dest: Path, files: dict[str, str]) -> None:
    """The new folder's content: ``dest``'s mode and other files (if it exists), then ``files``."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, (dest.stat().st_mode if dest.is_dir() else 0o777 & ~umask) & 0o7777)
    if dest.is_dir():
        for f in dest.iterdir():
            if f.name in files:
                continue
            if f.is_dir() and not f.is_symlink():
                shutil.copytree(f, tmp / f.name, symlinks=True)
            else:
                shutil.copy2(f, tmp / f.name, follow_symlinks=False)
    for fname, content in files.items():
        (tmp / fname).write_text(content, encoding="utf-8")


def _swap_in(tmp: Path, dest: Path) -> None:
    """Rename ``tmp`` to ``dest``; an existing ``dest`` is put aside first and put back if that fails."""
    if not dest.is_dir():
        os.rename(tmp, dest)
        return
    old = Path(tempfile.mkdtemp(prefix=f".{dest.name}-old-", dir=dest.parent))
    try:
        os.rename(dest, old)  # onto the empty placeholder folder: POSIX rename replaces it
        try:
            os.rename(tmp, dest)
        except BaseException:
            os.rename(old, dest)
            raise
        shutil.rmtree(old, ignore_errors=True)
    finally:  # the placeholder, if still empty; never the old folder itself
        with contextlib.suppress(OSError):
            old.rmdir()
