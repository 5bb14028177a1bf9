"""World file validation: every bad file is one ConfigError line naming file and key."""

from __future__ import annotations

from pathlib import Path

import pytest

from vinenav.io.config import ConfigError
from vinenav.world import load_world


@pytest.mark.parametrize(
    ("text", "key", "what"),
    [
        ("vineyard: {rows: 0}\n", "vineyard.rows", "greater than or equal to 1"),
        ("vineyard: {rowz: 3}\n", "vineyard.rowz", "unknown key"),
        ("colour: red\n", "colour", "unknown key"),
        ("vineyard: {rows: three}\n", "vineyard.rows", "integer"),
        ("vineyard: {row_length_m: .nan}\n", "vineyard.row_length_m", "finite"),
        ("vineyard: {heading_deg: .inf}\n", "vineyard.heading_deg", "finite"),
        ("vineyard: {row_spacing_m: 0.8}\n", "row_spacing_m", "Jackal width"),
        ("start: {row: 4}\n", "start.row", "beyond vineyard.rows"),
        ("start: {lateral_offset_m: 1.5}\n", "start.lateral_offset_m", "outside"),
        ("obstacles: [{x_m: 1.0, y_m: 1.0}]\n", "obstacles.0.radius_m", "required"),
        ("lidar: {rate_hz: 80}\n", "lidar.rate_hz", "40"),
        ("vineyard: {curvature_1pm: 0.2}\n", "curvature_1pm", "radius"),
        ("- 1\n- 2\n", "", "mapping"),
        ("vineyard: [\n", "", "invalid YAML"),
    ],
)
def test_bad_world_file(tmp_path: Path, text: str, key: str, what: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as info:
        load_world(path)
    msg = str(info.value)
    assert "\n" not in msg
    assert msg.startswith(str(path))
    assert key in msg
    assert what in msg


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="cannot read"):
        load_world(tmp_path / "nope.yaml")


def test_empty_file_is_thesis_world(tmp_path: Path) -> None:
    path = tmp_path / "empty.yaml"
    path.write_text("")
    assert load_world(path).config == load_world(None).config
