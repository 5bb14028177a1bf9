"""The README is a contract: its two commands exist, its parameter tables match the code."""

from __future__ import annotations

import re
from pathlib import Path

from pydantic import BaseModel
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


def _leaves(value: object, prefix: str) -> dict[str, object]:
    """Every leaf of an instantiated config, by dotted name (independent of the generator)."""
    if isinstance(value, BaseModel):
        out: dict[str, object] = {}
        for name in type(value).model_fields:
            out.update(_leaves(getattr(value, name), f"{prefix}{name}."))
        return out
    return {prefix[:-1]: value}


def test_parameter_tables_equal_the_instantiated_defaults() -> None:
    # Read the README's rows and compare each default with the value a user gets from
    # the config object itself, nested configs included (the navigator's global costmap
    # is a fixed 60 m grid in map, not the local costmap's rolling 6 m in odom).
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    for title, ref, _what in readme_params.SECTIONS:
        section = text.split(f"### {title} — ", 1)[1].split("\n### ", 1)[0]
        rows = dict(re.findall(r"^\| `([\w.]+)` \| `(.*?)` \|", section, flags=re.MULTILINE))
        leaves = _leaves(readme_params._load(ref)(), "")
        assert set(rows) == set(leaves), f"{ref}: README rows differ from the config's fields"
        for name, value in leaves.items():
            assert name in rows, f"{ref}: {name} missing from the README"
            shown = rows[name]
            assert shown == repr(value), (
                f"{ref}: README says {name} = {shown}, the config gives {value!r}"
            )
        if title == "Navigation":
            assert rows["global_costmap.global_frame"] == "'map'"
            assert rows["global_costmap.rolling_window"] == "False"


def test_the_failure_reason_table_lists_every_reason_a_run_can_end_with() -> None:
    from vinenav.evaluation.metrics import FAILURE_REASONS
    from vinenav.mission.record import EndedBy

    text = (ROOT / "README.md").read_text(encoding="utf-8")
    table = text.split("| `failure_reason` |", 1)[1].split("\n\n", 1)[0]
    listed = re.findall(r"^\| `([a-z_]+)`(?:, `([a-z_]+)`)? \|", table, flags=re.MULTILINE)
    names = {name for row in listed for name in row if name}
    assert names == set(FAILURE_REASONS)
    # Every way a mission ends, but completing it, is a reason of its own.
    assert {e.value for e in EndedBy} - {"mission_complete"} <= set(FAILURE_REASONS)
