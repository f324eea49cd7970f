"""The documents against the repository: every Makefile target that the Markdown files, the Makefile's comments, the CI
script and the comments and strings of the Python and C sources name is defined in the Makefile, and every relative
link of the Markdown files points to an existing file. Needs nothing built."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from conftest import REPO

# "make", an optional "-j N", then a word that starts like a target. Written with \s so that this file itself does
# not name a target.
MAKE_TARGET = re.compile(r"`?\bmake\s+(-j\s*\d+\s+)?([a-z][a-z0-9_-]*)")
# Words that follow "make" in prose without being targets. Keep this short: reword the prose where possible.
NOT_TARGETS = frozenset({"it", "command", "semantics"})
RULE = re.compile(r"^([a-zA-Z0-9_.-]+)\s*:(?!=)")
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")

MARKDOWN = ["README.md", "CONTRIBUTING.md", "docs/*.md"]
SOURCES = ["codegen/**/*.py", "hkd/**/*.py", "sim/**/*.py", "bench/**/*.py", "tests/**/*.py",
           "bench/**/*.c", "bench/**/*.h", "bench/**/*.mako", "templates/**/*.mako",
           "runtime_c/**/*.c", "runtime_c/**/*.h", "examples/**/*.c", ".ci/run"]


def _files(patterns: list[str]) -> list[Path]:
    out: set[Path] = set()
    for pattern in patterns:
        out.update(p for p in REPO.glob(pattern) if p.is_file() and "__pycache__" not in p.parts)
    return sorted(out)


def makefile_targets(text: str) -> set[str]:
    """Rule names (``name:`` at the start of a line, not ``:=``) and everything declared .PHONY."""
    targets: set[str] = set()
    lines = text.replace("\\\n", " ").splitlines()  # join continuation lines
    for line in lines:
        m = RULE.match(line)
        if m:
            targets.add(m.group(1))
        if line.startswith(".PHONY:"):
            targets.update(line.split(":", 1)[1].split())
    targets.discard(".PHONY")
    return targets


def named_targets(lines: list[str]) -> list[tuple[int, str]]:
    """(line number, target) for every target the lines name after the word make."""
    out = []
    for n, line in enumerate(lines, 1):
        for m in MAKE_TARGET.finditer(line):
            if m.group(2) not in NOT_TARGETS:
                out.append((n, m.group(2)))
    return out


def _mentions() -> list[tuple[str, int, str]]:
    found = []
    for path in _files(MARKDOWN) + _files(SOURCES):
        for n, target in named_targets(path.read_text(encoding="utf-8").splitlines()):
            found.append((str(path.relative_to(REPO)), n, target))
    comments = [line if line.lstrip().startswith("#") else "" for line in (REPO / "Makefile").read_text().splitlines()]
    found += [("Makefile", n, target) for n, target in named_targets(comments)]
    return found


def test_makefile_parser_sees_the_documented_targets():
    targets = makefile_targets((REPO / "Makefile").read_text())
    assert {"all", "generate", "check-generated", "test", "demo", "clean"} <= targets
    assert not {"VENV", "PYTHON", ".DEFAULT_GOAL", ".PHONY"} & targets


def test_the_checker_can_fail():
    """A made-up target in a document is reported (the word is split so this file names no target)."""
    fake = ["Run `ma" + "ke nonexistent` first.", "ma" + "ke -j2 all", "ma" + "ke ROBOT=a1"]
    assert named_targets(fake) == [(1, "nonexistent"), (2, "all")]
    assert "nonexistent" not in makefile_targets((REPO / "Makefile").read_text())


def test_every_named_make_target_exists():
    targets = makefile_targets((REPO / "Makefile").read_text())
    mentions = _mentions()
    assert any(path == "README.md" and target == "test" for path, _, target in mentions), \
        "README.md must state the test command as `make test`"
    missing = [f"{path}:{n}: make {target}" for path, n, target in mentions if target not in targets]
    assert not missing, "targets named in the documents or sources but not defined in the Makefile:\n  " + "\n  ".join(missing)


@pytest.mark.parametrize("doc", [str(p.relative_to(REPO)) for p in _files(MARKDOWN)])
def test_relative_links_resolve(doc):
    path = REPO / doc
    text = re.sub(r"```.*?```", "", path.read_text(encoding="utf-8"), flags=re.S)  # links inside code are not links
    text = re.sub(r"`[^`\n]*`", "", text)
    broken = []
    for target in LINK.findall(text):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("#"):  # URLs, mailto:, in-page anchors
            continue
        file_part = target.split("#", 1)[0]
        if not (path.parent / file_part).exists():
            broken.append(target)
    assert not broken, f"{doc}: links to missing files: {broken}"
