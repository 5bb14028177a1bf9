"""The hybrid algorithm (Chapter 5's fusion) and the gnss_degraded scenario, whole missions."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import vinenav.world
from vinenav.cli.main import main
from vinenav.evaluation.metrics import compute_metrics
from vinenav.evaluation.output import run_timed
from vinenav.mission.config import GnssDegradedConfig
from vinenav.mission.scenarios import degraded_gnss
from vinenav.mission.spec import MissionSpec
from vinenav.mission.stack import MissionStack, load_mission_world, sim_config
from vinenav.sim.config import GnssConfig
from vinenav.world import load_world


def test_hybrid_under_degraded_gnss_covers_the_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    argv = ["run", "--algorithm", "hybrid", "--scenario", "gnss_degraded", "--seed", "1"]
    assert main([*argv, "--out", str(out)]) == 0
    assert "hybrid-gnss_degraded-1: mission succeeded" in capsys.readouterr().out
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["rows_completed"] == 3
    assert metrics["collisions"] == 0
    assert metrics["endrow"]["precision_pct"] == 100.0
    assert metrics["endrow"]["accuracy_pct"] == 100.0
    assert metrics["center_deviation_m"]["mean"] <= 0.25


def test_degraded_gnss_ends_the_baselines_row_off_the_end_and_the_hybrids_on_time() -> None:
    # The biased, noisy fix reaches (or passes, GPSChecker's pass_radius_m) the end
    # waypoint away from the true end: the baseline ends the row early or late (which
    # one depends on when a fix with σ ≈ 1 m falls within the radius: seed 0 ended late
    # before the turns change, 0.5 m early after it, as the robot no longer stops at
    # each in-row goal update); the hybrid, whose fix is not trustworthy under the
    # canopy, ends it by the LiDAR's headland.
    errors = {}
    for algorithm in ("gnss", "hybrid"):
        spec = MissionSpec(
            algorithm=algorithm, scenario="gnss_degraded", seed=0, rows=1, timeout_s=120
        )
        result = run_timed(spec)
        endrow = compute_metrics(result.record, result.world)["endrow"]
        assert endrow["true_positives"] + endrow["false_positives"] == 1, endrow
        errors[algorithm] = endrow["signed_error_m"]["max"]
    assert abs(errors["gnss"]) > 0.4  # beyond the 0.3 m radius of the true end
    assert abs(errors["hybrid"]) < 0.3
    assert abs(errors["hybrid"]) < 0.5 * abs(errors["gnss"])


def test_hybrid_ends_rows_on_gnss_when_the_fix_is_rtk() -> None:
    # Standard: RTK everywhere, so the row end comes from the fix (0.1 m lead), closer
    # to the true end than the LiDAR x_max test's (about 0.2 m for seed 0): within the
    # lead, the fix's 0.02 m σ and one 10 Hz tick of travel at 0.5 m/s (0.05 m).
    result = run_timed(MissionSpec(algorithm="hybrid", scenario="standard", seed=0, rows=1))
    metrics = compute_metrics(result.record, result.world)
    assert metrics["success"] is True, metrics["failure_reason"]
    assert metrics["endrow"]["true_positives"] == 1
    assert metrics["endrow"]["distance_error_m"]["max"] <= 0.15


def test_gnss_degraded_receiver_is_seeded_and_documented_defaults() -> None:
    cfg = GnssDegradedConfig()
    a = degraded_gnss(GnssConfig(), 3, cfg)
    assert a == degraded_gnss(GnssConfig(), 3, cfg)
    assert a != degraded_gnss(GnssConfig(), 4, cfg)
    assert 0.6 <= a.canopy_noise_std_m <= 1.5
    assert (a.canopy_bias_std_m, a.canopy_outage_duration_s) == (0.5, 4.0)
    assert a.canopy_recovery_s == 10.0
    world = load_world(None)
    assert sim_config(MissionSpec(scenario="standard"), world).gnss == GnssConfig()
    degraded = sim_config(MissionSpec(scenario="gnss_degraded", seed=3), world)
    assert degraded.gnss == a


THESIS_YAML = str(Path(vinenav.world.__file__).parent / "worlds" / "thesis.yaml")


@pytest.mark.parametrize("world_file", [None, THESIS_YAML])
def test_gnss_degraded_wins_over_a_world_files_gnss_keys(world_file: str | None) -> None:
    # thesis.yaml spells out every default, canopy_noise_std_m: 0.0 included: the
    # simulator a mission builds must still carry the scenario's degraded receiver.
    spec = MissionSpec(scenario="gnss_degraded", seed=3, world_file=world_file)
    stack = MissionStack(spec, load_mission_world(spec), 3)
    expected = degraded_gnss(GnssConfig(), 3, GnssDegradedConfig())
    assert stack.sim.config.gnss == expected
    assert stack.sim.gnss.config.canopy_noise_std_m == expected.canopy_noise_std_m > 0.5
