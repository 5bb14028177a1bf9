"""The world generator: valid worlds from every profile, in range, seeded, hard leaning hard."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from vinenav.cli.main import main
from vinenav.io.config import ConfigError, parse_config
from vinenav.world import JACKAL_WIDTH_M, World, WorldConfig, load_world
from vinenav.world.generator import generate_world, world_yaml
from vinenav.world.generator_config import PROFILES, GeneratorConfig, ProfileConfig
from vinenav.world.layout import CircleKind

SEEDS = range(150)


@pytest.mark.parametrize("profile", PROFILES)
def test_every_drawn_world_loads_through_the_world_file_validation(profile: str) -> None:
    p = GeneratorConfig().profile(profile)
    for seed in SEEDS:
        text = world_yaml(generate_world(profile, seed))
        # the YAML text, validated as a user's file is (corridor rule, curvature, start ...)
        config = parse_config(WorldConfig, yaml.safe_load(text), source=f"{profile}-{seed}")
        v = config.vineyard
        assert p.rows[0] <= v.rows <= p.rows[1]
        assert p.row_length_m[0] <= v.row_length_m <= p.row_length_m[1]
        assert p.row_spacing_m[0] <= v.row_spacing_m <= p.row_spacing_m[1]
        assert 0.0 <= v.heading_deg < 360.0
        assert abs(v.curvature_1pm) <= p.curvature_1pm[1]
        assert p.missing_plant_prob[0] <= v.missing_plant_prob <= p.missing_plant_prob[1]
        assert p.canopy_density[0] <= v.canopy_density <= p.canopy_density[1]
        assert p.headland_m[0] <= v.headland_m <= p.headland_m[1]
        band = max(v.canopy_thickness_m, 2 * (v.trunk_radius_m + v.lateral_jitter_m))
        assert v.row_spacing_m - band > JACKAL_WIDTH_M
        for n in config.neighbours:
            if n.side in ("end", "start"):
                assert n.gap_m >= v.headland_m  # beyond the headland: the turn has its ground


@pytest.mark.parametrize("profile", PROFILES)
def test_drawn_worlds_build_and_obstacles_leave_the_passage(profile: str) -> None:
    for seed in range(12):
        config = generate_world(profile, seed, max_row_length_m=40.0)
        world = World.from_config(config)
        v = config.vineyard
        band = max(v.canopy_thickness_m, 2 * (v.trunk_radius_m + v.lateral_jitter_m))
        free = v.row_spacing_m - band
        obstacles = world.circles[world.circle_kinds == CircleKind.OBSTACLE]
        assert len(obstacles) == len(config.obstacles)
        for x, y, r in obstacles:
            s, off = world.frame.from_map(np.array([[x, y]]))
            row = round(float(off[0]) / v.row_spacing_m)
            assert 0 <= row < v.rows
            assert 0.0 < float(s[0]) < v.row_length_m
            # the obstacle touches a canopy face and leaves the documented passage
            lateral = abs(float(off[0]) - row * v.row_spacing_m)
            assert lateral + r == pytest.approx(free / 2, abs=2e-3)
            assert free - 2 * r >= GeneratorConfig().profile(profile).obstacle_min_passage_m - 2e-3


def test_same_seed_same_file_and_seeds_differ(tmp_path: Path) -> None:
    a, b, c = tmp_path / "a.yaml", tmp_path / "b.yaml", tmp_path / "c.yaml"
    assert main(["world", "generate", "--profile", "hard", "--seed", "5", "--out", str(a)]) == 0
    assert main(["world", "generate", "--profile", "hard", "--seed", "5", "--out", str(b)]) == 0
    assert main(["world", "generate", "--profile", "hard", "--seed", "6", "--out", str(c)]) == 0
    assert a.read_bytes() == b.read_bytes()
    assert a.read_bytes() != c.read_bytes()
    assert load_world(a).name == "hard-5"  # an ordinary world file
    small = tmp_path / "t.yaml"
    args = ["world", "generate", "--profile", "thesis", "--seed", "5", "--out", str(small)]
    assert main(args) == 0
    png = tmp_path / "a.png"
    assert main(["world", "show", str(small), "--out", str(png)]) == 0
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_generate_prints_to_stdout_and_refuses_bad_input(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["world", "generate", "--profile", "thesis", "--seed", "1"]) == 0
    doc = yaml.safe_load(capsys.readouterr().out)
    assert doc["name"] == "thesis-1"
    assert doc["vineyard"]["rows"] == 3
    assert main(["world", "generate", "--seed", "-1"]) == 2
    assert "--seed" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["world", "generate", "--profile", "easy"])
    assert exc.value.code == 2
    capsys.readouterr()
    blocked = tmp_path / "file"
    blocked.write_text("")
    assert main(["world", "generate", "--out", str(blocked / "w.yaml")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "cannot write" in err


def test_thesis_profile_is_the_thesis_worlds_class() -> None:
    thesis = WorldConfig().vineyard
    for seed in range(20):
        v = generate_world("thesis", seed).vineyard
        assert v.rows == thesis.rows
        assert v.heading_deg == 0.0
        assert v.curvature_1pm == 0.0
        assert abs(v.row_length_m - thesis.row_length_m) <= 1.0
        assert abs(v.row_spacing_m - thesis.row_spacing_m) <= 0.1
        assert abs(v.headland_m - thesis.headland_m) <= 0.5


def test_hard_leans_to_the_difficult_ends() -> None:
    seeds = range(300)
    typ = [generate_world("typical", s).vineyard for s in seeds]
    hard = [generate_world("hard", s).vineyard for s in seeds]
    p = GeneratorConfig().hard
    # hard's own intervals: more than half of the mass in the difficult half (lean 2: 3/4)
    mid_spacing = sum(p.row_spacing_m) / 2
    assert np.mean([v.row_spacing_m < mid_spacing for v in hard]) > 0.65
    mid_missing = sum(p.missing_plant_prob) / 2
    assert np.mean([v.missing_plant_prob > mid_missing for v in hard]) > 0.65
    mid_head = sum(p.headland_m) / 2
    assert np.mean([v.headland_m < mid_head for v in hard]) > 0.65
    # and harder than typical on every leaning parameter
    assert np.mean([v.row_spacing_m for v in hard]) < np.mean([v.row_spacing_m for v in typ])
    assert np.mean([v.headland_m for v in hard]) < np.mean([v.headland_m for v in typ])
    assert np.mean([abs(v.curvature_1pm) for v in hard]) > np.mean(
        [abs(v.curvature_1pm) for v in typ]
    )
    assert np.mean([v.rows * v.row_length_m for v in hard]) > np.mean(
        [v.rows * v.row_length_m for v in typ]
    )
    # either sign of curvature, any heading
    signs = {math.copysign(1.0, v.curvature_1pm) for v in hard if v.curvature_1pm}
    assert signs == {1.0, -1.0}
    assert max(v.heading_deg for v in hard) - min(v.heading_deg for v in hard) > 300.0


def test_profile_intervals_are_checked() -> None:
    with pytest.raises(ConfigError, match="row_spacing_m"):
        parse_config(ProfileConfig, {"row_spacing_m": [3.0, 2.0]})
    with pytest.raises(ConfigError, match="unknown profile"):
        GeneratorConfig().profile("easy")
