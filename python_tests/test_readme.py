"""Every Python block in README.md and docs/ (reference, design, studies) runs as written (the README's Rust example
is a doctest of the env crate: env/src/lib.rs), so a doc change that breaks an example fails CI."""

from __future__ import annotations

import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).parent.parent
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")),
        *sorted(p for part in ("reference", "design", "studies") for p in (ROOT / "docs" / part).glob("*.md"))]


def python_blocks(path: pathlib.Path) -> list[str]:
    return re.findall(r"^```python\n(.*?)^```", path.read_text(), flags=re.S | re.M)


def test_readme_python_example_runs(capsys):
    blocks = python_blocks(ROOT / "README.md")
    assert blocks, "README has no Python example"
    for code in blocks:
        exec(compile(code, "README.md", "exec"), {})
    assert capsys.readouterr().out.startswith("1.0 (480, 480, 3)")


def sh_blocks(path: pathlib.Path) -> list[str]:
    return re.findall(r"^```(?:sh|bash|console)\n(.*?)^```", path.read_text(), flags=re.S | re.M)


def run_dirs_written(path: pathlib.Path) -> list[str]:
    """The run directories a doc's examples train into, in reading order: ``rapierworld train ... --out DIR`` in its
    shell blocks, ``out="DIR"`` and ``agents.train``'s fifth positional argument in its Python blocks."""
    dirs = [m for block in sh_blocks(path) for line in block.splitlines() if "rapierworld train" in line
            for m in re.findall(r"--out (\S+)", line)]
    for block in python_blocks(path):
        dirs += re.findall(r"\bout=\"([^\"]+)\"", block)
        dirs += re.findall(r"\btrain\(\"[^\"]+\", \"[^\"]+\", [\d_]+, \d+, \"([^\"]+)\"", block)
    return dirs


def test_no_two_examples_of_the_docs_train_into_the_same_directory():
    # a reader who copies the docs' commands in order meets no "already holds a run": every example trains into a
    # directory of its own (the shell commands are too long to run here; the Python blocks run in order below)
    named = [(d, doc.name) for doc in DOCS for d in run_dirs_written(doc)]
    assert len(named) >= 8, named  # the regular expressions still find the examples
    seen: dict[str, str] = {}
    for d, doc in named:
        assert d not in seen, f"{d} is trained into by {seen[d]} and again by {doc}"
        seen[d] = doc


@pytest.mark.slow
def test_the_docs_python_blocks_run_in_reading_order_in_one_directory(tmp_path, monkeypatch):
    # as a reader copies them: README.md, then every doc, block by block, in one working directory
    monkeypatch.chdir(tmp_path)  # examples write their runs/ here
    for doc in DOCS:
        for i, code in enumerate(python_blocks(doc)):
            exec(compile(code, f"{doc.name} block {i + 1}", "exec"), {})


def test_every_doc_with_python_is_checked():
    # the glob above is what keeps new examples honest: at least the three known ones are found
    assert sum(len(python_blocks(d)) for d in DOCS) >= 3
