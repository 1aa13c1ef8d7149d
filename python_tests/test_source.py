"""The code speaks of the present: no dates and no issue numbers in the crates' and the package's source (comments,
docstrings and help included). When a thing changed, and why then, is CHANGELOG.md's and git history's."""

from __future__ import annotations

import pathlib
import re

ROOT = pathlib.Path(__file__).parent.parent
SOURCES = ["env/src", "agents/src", "bindings/src", "bindings/python", "bindings/build.rs"]
HISTORY = re.compile(r"\b20\d\d-[01]\d-[0-3]\d\b|\bissues? #?\d+\b", re.IGNORECASE)


def source_files():
    for entry in SOURCES:
        path = ROOT / entry
        files = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
        yield from (p for p in files if p.suffix in (".rs", ".py", ".pyi", ".j2") and "__pycache__" not in p.parts)


def test_the_source_names_no_dates_and_no_issue_numbers():
    found = [f"{p.relative_to(ROOT)}:{n}: {m.group(0)}" for p in source_files()
             for n, line in enumerate(p.read_text().splitlines(), 1) for m in HISTORY.finditer(line)]
    assert sum(1 for _ in source_files()) > 50  # the walk finds the sources
    assert found == [], "\n".join(found)


def test_the_packages_run_file_names_come_from_the_agents_crate():
    # one place for a run's file names (agents/src/run/files.rs, read through _native.RUN_FILES): a quoted copy in
    # the package would drift from what the Rust runs write
    import rapierworld._native as native

    names = [n for n in native.RUN_FILES.values() if "." in n]  # file names; "hasac", a directory, is a common word
    assert len(names) >= 6
    copies = [f"{p.relative_to(ROOT)}:{n}: {name}" for p in source_files() if p.suffix == ".py"
              for n, line in enumerate(p.read_text().splitlines(), 1) for name in names
              if f'"{name}"' in line or f"'{name}'" in line]
    assert copies == [], "\n".join(copies)
