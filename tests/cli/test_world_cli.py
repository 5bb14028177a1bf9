"""``vinenav world``: show, waypoints, check, and exit 2 with one line on bad files."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from vinenav.cli.main import main
from vinenav.core.geodesy import GeodeticPoint, geodetic_to_enu
from vinenav.world import load_world


def test_waypoints_yaml_in_mission_order(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["world", "waypoints"]) == 0
    doc = yaml.safe_load(capsys.readouterr().out)
    assert doc["world"] == "thesis"
    origin = GeodeticPoint(**{f"{k}_deg" if k != "altitude" else "altitude_m": v
                              for k, v in doc["origin"].items()})  # fmt: skip
    world = load_world(None)
    assert [(w["row"], w["kind"]) for w in doc["waypoints"]] == [
        (w.row, w.kind) for w in world.mission_waypoints()
    ]
    for w, truth in zip(doc["waypoints"], world.mission_waypoints(), strict=True):
        e, n = geodetic_to_enu(origin, GeodeticPoint(w["latitude"], w["longitude"], 240.0))
        assert math.hypot(e - truth.x_m, n - truth.y_m) < 1e-3


def test_show_writes_png(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "w.png"
    assert main(["world", "show", "--out", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert str(out) in capsys.readouterr().out


def test_check_ok(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "ok.yaml"
    path.write_text("vineyard: {rows: 5}\n")
    assert main(["world", "check", str(path)]) == 0
    assert "ok" in capsys.readouterr().out


@pytest.mark.parametrize("command", ["show", "waypoints", "check"])
@pytest.mark.parametrize(
    "text",
    ["vineyard: {rows: 0}\n", "vineyard: {spacing: 2}\n", "vineyard: {row_spacing_m: 0.5}\n"],
)
def test_bad_file_exit_2_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], command: str, text: str
) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    assert main(["world", command, str(path)]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1
    assert str(path) in lines[0]
    assert "Traceback" not in captured.err
    assert captured.out == ""


def test_show_to_unwritable_path_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["world", "show", "--out", str(tmp_path / "no" / "such" / "dir.png")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert "cannot write figure" in err
