"""World files from hypothesis — valid, near-valid, garbage — never raise but one-line errors.

``load_world`` is what ``vinenav run --world``, ``campaign``, ``world show`` and the
robot read a world file with; whatever the bytes in the file, it returns a
:class:`~vinenav.world.World` or raises a :class:`~vinenav.core.errors.VinenavError`
whose message is one line (the CLI prints it as ``vinenav: error: ...``, exit 2).

- *valid*: every section and key the schema has, values inside each field's
  documented range (small vineyards, so a world builds in milliseconds); the
  cross-field rules (corridor width, curvature, start pose) may still refuse one;
- *near-valid*: a valid world with one to three mutations — a value of the wrong
  type or out of range (NaN, ±inf, 10^400, a string, a list), a key misspelt, added
  or dropped, a section replaced by a scalar;
- *garbage*: raw bytes (invalid UTF-8 included), YAML token soup, deep nesting.
"""

from __future__ import annotations

import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from vinenav.core.errors import VinenavError
from vinenav.world import World, load_world

FUZZ = settings(
    max_examples=100,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)


def _floats(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


VINEYARD = {
    "rows": st.integers(1, 4),
    "extra_walls": st.integers(0, 3),
    "row_length_m": _floats(0.5, 25.0),
    "row_spacing_m": _floats(1.0, 4.0),
    "heading_deg": _floats(-360.0, 360.0),
    "plant_spacing_m": _floats(0.3, 3.0),
    "trunk_radius_m": _floats(0.01, 0.2),
    "canopy_thickness_m": _floats(0.0, 1.0),
    "canopy_density": _floats(0.0, 1.0),
    "post_spacing_m": _floats(0.0, 20.0),
    "missing_plant_prob": _floats(0.0, 1.0),
    "curvature_1pm": _floats(-0.1, 0.1),
    "lateral_jitter_m": _floats(0.0, 0.3),
    "headland_m": _floats(0.0, 10.0),
}
OBSTACLE = st.fixed_dictionaries(
    {"x_m": _floats(-60.0, 60.0), "y_m": _floats(-60.0, 60.0), "radius_m": _floats(0.01, 3.0)}
)
NEIGHBOUR = st.fixed_dictionaries(
    {"side": st.sampled_from(["end", "start", "left", "right"])},
    optional={
        "gap_m": _floats(0.5, 10.0),
        "rows": st.none() | st.integers(1, 3),
        "row_length_m": st.none() | _floats(0.5, 25.0),
        "aligned": st.booleans(),
    },
)
SECTIONS: dict[str, st.SearchStrategy[Any]] = {
    "name": st.text("abcxyz-_ 0123456789é", min_size=1, max_size=20),
    "seed": st.integers(0, 2**40),
    "origin": st.fixed_dictionaries(
        {},
        optional={
            "latitude": _floats(-89.0, 89.0),
            "longitude": _floats(-180.0, 180.0),
            "altitude": _floats(-100.0, 4000.0),
        },
    ),
    "vineyard": st.fixed_dictionaries({}, optional=VINEYARD),
    "obstacles": st.lists(OBSTACLE, max_size=3),
    "neighbours": st.lists(NEIGHBOUR, max_size=2),
    "start": st.fixed_dictionaries(
        {},
        optional={
            "row": st.integers(1, 4),
            "lateral_offset_m": _floats(-1.5, 1.5),
            "yaw_offset_deg": _floats(-180.0, 180.0),
            "distance_into_row_m": _floats(-5.0, 25.0),
        },
    ),
    "gnss": st.fixed_dictionaries(
        {},
        optional={
            "noise_std_m": _floats(0.0, 5.0),
            "rate_hz": _floats(0.1, 20.0),
            "canopy_noise_std_m": _floats(0.0, 5.0),
        },
    ),
    "lidar": st.fixed_dictionaries(
        {}, optional={"rate_hz": _floats(10.0, 40.0), "noise_std_m": _floats(0.0, 1.0)}
    ),
}
valid_worlds = st.fixed_dictionaries({}, optional=SECTIONS)

BAD_VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.sampled_from([float("nan"), float("inf"), -float("inf"), 10**400, -(10**400), 1e308]),
    st.integers(-(2**70), 2**70),
    st.floats(),
    st.text(max_size=8),
    st.lists(st.integers(), max_size=3),
    st.dictionaries(st.text(max_size=4), st.integers(), max_size=2),
)


def _paths(doc: Any, prefix: tuple[Any, ...] = ()) -> Iterator[tuple[Any, ...]]:
    """Every key path of a nested dict/list document (containers and leaves)."""
    if isinstance(doc, dict):
        for key, value in doc.items():
            yield (*prefix, key)
            yield from _paths(value, (*prefix, key))
    elif isinstance(doc, list):
        for i, value in enumerate(doc):
            yield (*prefix, i)
            yield from _paths(value, (*prefix, i))


def _parent(doc: Any, path: tuple[Any, ...]) -> Any:
    for key in path[:-1]:
        doc = doc[key]
    return doc


@st.composite
def near_valid_worlds(draw: st.DrawFn) -> Any:
    doc: Any = draw(valid_worlds)
    for _ in range(draw(st.integers(1, 3))):
        paths = list(_paths(doc))
        op = draw(st.sampled_from(["value", "typo", "extra", "drop", "top"]))
        if op == "top" or not paths:
            doc = draw(BAD_VALUES | st.just(doc))
            if not isinstance(doc, dict):
                return doc
            continue
        path = draw(st.sampled_from(paths))
        parent = _parent(doc, path)
        key = path[-1]
        if op == "value":
            parent[key] = draw(BAD_VALUES)
        elif op == "typo" and isinstance(key, str):
            parent[key + draw(st.sampled_from(["_", "s", "X"]))] = parent.pop(key)
        elif op == "extra" and isinstance(parent, dict):
            parent[draw(st.text(min_size=1, max_size=6))] = draw(BAD_VALUES)
        elif op == "drop":
            del parent[key]
    return doc


def _dump(doc: Any) -> bytes:
    return yaml.safe_dump(doc, allow_unicode=True).encode("utf-8")


YAML_TOKENS = [
    ":", " ", "\n", "  ", "- ", "[", "]", "{", "}", ",", "'", '"', "&a ", "*a", "!!str ",
    "!!python/object:os.system ", "? ", "|", ">", "#", "---", "...", "%YAML 1.1", "vineyard",
    "rows", "row_length_m", "start", "obstacles", "1", "-1", "1e999", ".nan", ".inf", "~",
    "true", "0x1F", "0o7", "1_000", "2001-12-14", "\t", "\x00", "é", "\ufeff",
]  # fmt: skip
garbage = st.one_of(
    st.binary(max_size=300),
    st.lists(st.sampled_from(YAML_TOKENS), max_size=40).map(lambda t: "".join(t).encode()),
    st.tuples(
        st.sampled_from(["[", "{a: ", "- ", "!!seq [", "a:\n" + " "]), st.integers(1, 1000)
    ).map(lambda p: (p[0] * p[1]).encode()),
)


@pytest.fixture(scope="module")
def world_file() -> Iterator[Path]:
    with tempfile.TemporaryDirectory() as tmp:
        yield Path(tmp) / "fuzz.yaml"


def _load(path: Path, data: bytes) -> World | None:
    """``load_world`` of ``data``: the world, or None after a one-line VinenavError."""
    path.write_bytes(data)
    try:
        return load_world(path)
    except VinenavError as err:
        message = str(err)
        assert message.strip(), "an empty error message"
        assert "\n" not in message, message
        return None


@FUZZ
@given(valid_worlds)
@example({"vineyard": {"post_spacing_m": 4.9e-47}})  # found: 10^47 posts per wall
@example({"vineyard": {"canopy_thickness_m": 1e-300}})  # found: infinite canopy slots
def test_valid_world_files_load_or_are_refused_on_one_line(world_file: Path, doc: Any) -> None:
    world = _load(world_file, _dump(doc))
    if world is not None:
        assert len(world.rows) == doc.get("vineyard", {}).get("rows", 3)


@FUZZ
@given(near_valid_worlds())
@example({"vineyard": {"rows\nX": 2}})  # found: the unknown key broke the message's line
def test_near_valid_world_files_are_refused_on_one_line(world_file: Path, doc: Any) -> None:
    _load(world_file, _dump(doc))


@FUZZ
@given(garbage)
@example(b"\xb1")  # found: not UTF-8, a UnicodeDecodeError
@example(b"!!seq [" * 700)  # found: PyYAML's RecursionError
def test_garbage_world_files_are_refused_on_one_line(world_file: Path, data: bytes) -> None:
    _load(world_file, data)


@pytest.mark.parametrize(
    ("data", "expected"),
    [
        (b"\xb1rows: 2", "not UTF-8 text (byte 0xb1 at offset 0)"),
        (b"[" * 700, "invalid YAML: collections nested too deep"),
        (b"vineyard: {post_spacing_m: 1.0e-9}", "post_spacing_m 1e-09 must be 0 (none) or at"),
        (b"vineyard: {canopy_thickness_m: 0.01}", "canopy_thickness_m 0.01 must be 0 (none)"),
        (b'vineyard: {"rows\\nX": 2}', "vineyard.rows\\nX: unknown key"),
    ],
)
def test_what_the_fuzzing_found_is_refused_with_its_reason(
    world_file: Path, data: bytes, expected: str
) -> None:
    world_file.write_bytes(data)
    with pytest.raises(VinenavError) as info:
        load_world(world_file)
    assert expected in str(info.value)
    assert "\n" not in str(info.value)
