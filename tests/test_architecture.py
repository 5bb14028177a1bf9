"""The layering of DESIGN.md §1 and the no-wall-clock rule, checked on the source tree.

Imports point downward only; the stack (perception, localization, navigation,
behaviors) never sees the simulator or the world; nothing in the stack reads the
wall clock or sleeps.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "vinenav"

#: What each layer may import from vinenav (besides itself).
ALLOWED: dict[str, set[str]] = {
    "core": set(),
    "io": {"core"},
    "world": {"core", "io"},
    "sim": {"core", "io", "world"},
    "bt": {"core", "io"},
    "perception": {"core", "io", "bt"},
    "localization": {"core", "io", "bt"},
    "navigation": {"core", "io", "bt", "perception", "localization"},
    "behaviors": {"core", "io", "bt", "perception", "localization", "navigation"},
    "mission": {
        "core",
        "io",
        "bt",
        "perception",
        "localization",
        "navigation",
        "behaviors",
        "world",
        "sim",
    },
    "evaluation": {
        "core",
        "io",
        "bt",
        "perception",
        "localization",
        "navigation",
        "behaviors",
        "world",
        "sim",
        "mission",
    },
    # transports above the mission (DESIGN.md §1): the live view
    "live": {
        "core",
        "io",
        "bt",
        "perception",
        "localization",
        "navigation",
        "behaviors",
        "world",
        "sim",
        "mission",
        "evaluation",
    },
}
# The DDS transport runs the mission's stack against a robot (DESIGN.md §1).
ALLOWED["bridge"] = ALLOWED["mission"] | {"mission"}
STACK = ("perception", "localization", "navigation", "behaviors", "bt")
WALL_CLOCK = {("time", "time"), ("time", "monotonic"), ("time", "sleep"), ("time", "perf_counter")}


def _modules() -> list[Path]:
    return sorted(p for p in SRC.rglob("*.py") if "__pycache__" not in p.parts)


def _layer(path: Path) -> str | None:
    rel = path.relative_to(SRC).parts
    return rel[0] if len(rel) > 1 else None


def _imported_layers(tree: ast.AST) -> set[str]:
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module]
        else:
            continue
        for name in names:
            parts = name.split(".")
            if parts[0] == "vinenav" and len(parts) > 1:
                found.add(parts[1])
    return found


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(SRC)))
def test_imports_point_downward(path: Path) -> None:
    layer = _layer(path)
    if layer is None or layer not in ALLOWED:
        return
    tree = ast.parse(path.read_text(encoding="utf-8"))
    upward = _imported_layers(tree) - ALLOWED[layer] - {layer, "__init__"}
    upward.discard("py")
    assert not upward, f"{path.relative_to(SRC)} ({layer}) imports {sorted(upward)}"


@pytest.mark.parametrize(
    "path",
    [p for p in _modules() if _layer(p) in (*STACK, "core", "world", "sim")],
    ids=lambda p: str(p.relative_to(SRC)),
)
def test_stack_never_reads_the_wall_clock(path: Path) -> None:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
            assert (node.value.id, node.attr) not in WALL_CLOCK, (
                f"{path.relative_to(SRC)}:{node.lineno} uses {node.value.id}.{node.attr}"
            )
        if isinstance(node, ast.ImportFrom) and node.module == "time":
            bad = {a.name for a in node.names} & {n for _, n in WALL_CLOCK}
            assert not bad, f"{path.relative_to(SRC)}:{node.lineno} imports time.{bad}"
