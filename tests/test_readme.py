"""The README is a contract: its two commands exist, its parameter tables match the code."""

from __future__ import annotations

import re
from pathlib import Path

from tools import readme_params

ROOT = Path(__file__).resolve().parents[1]


def test_parameter_tables_are_generated_from_the_configs() -> None:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert readme_params.updated(text) == text, (
        "README parameter tables are stale: run python -m tools.readme_params"
    )


def test_readme_gives_the_two_commands_and_the_makefile_has_them() -> None:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert "make demo" in text
    assert "make test" in text
    makefile = (ROOT / "Makefile").read_text(encoding="utf-8")
    targets = set(re.findall(r"^([a-z]+):", makefile, flags=re.MULTILINE))
    assert {"demo", "test", "lint", "bench"} <= targets
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert "make test" in ci
