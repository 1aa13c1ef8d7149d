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


def trains(code: str) -> bool:
    """Whether a block trains an agent (``.learn(`` or ``train(``): seconds to minutes, so its doc's test is slow."""
    return re.search(r"\.learn\(|\btrain\(", code) is not None


DOCS_WITH_PYTHON = [pytest.param(d, marks=[pytest.mark.slow] if any(map(trains, python_blocks(d))) else [], id=d.name)
                    for d in DOCS if d.name != "README.md" and python_blocks(d)]


@pytest.mark.parametrize("doc", DOCS_WITH_PYTHON)
def test_docs_python_blocks_run_as_written(doc, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # examples write their runs/ here
    for i, code in enumerate(python_blocks(doc)):
        exec(compile(code, f"{doc.name} block {i + 1}", "exec"), {})


def test_every_doc_with_python_is_checked():
    # the glob above is what keeps new examples honest: at least the three known ones are found
    assert sum(len(python_blocks(d)) for d in DOCS) >= 3
