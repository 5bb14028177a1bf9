"""Row-line pipeline per scan (§3.2.2): box filters → projection → EM → fit → EMA.

Scans are simulated in the thesis world (1081 beams, canopy density 0.6) along row 1;
the pipeline runs on consecutive scans so the EM warm start is exercised as in a run.
scikit-learn's GaussianMixture on the same points is printed for comparison.
"""

from __future__ import annotations

import itertools

import numpy as np

from benchmarks.timing import median_s, report
from vinenav.core import Bus, Clock, Executor, Pose2D, TfBuffer
from vinenav.core.messages import LaserScan
from vinenav.perception import (
    EmResult,
    RowLineDetector,
    RowLinesFilter,
    box_filter_chain,
    em_two_gaussians,
    scan_to_points,
)
from vinenav.sim.simulator import Simulator
from vinenav.world.model import World, load_world


def _scans(n: int, curvature_1pm: float = 0.0) -> list[tuple[LaserScan, Pose2D, Pose2D]]:
    """n consecutive scans along row 1 of the thesis world (bent to ``curvature_1pm``),
    on its centre line 0.1 m to the left, with (scan, T_map_laser, robot pose)."""
    world = load_world()
    if curvature_1pm:
        vineyard = world.config.vineyard.model_copy(update={"curvature_1pm": curvature_1pm})
        world = World.from_config(world.config.model_copy(update={"vineyard": vineyard}))
    bus, tf, clock = Bus(), TfBuffer(), Clock()
    ex = Executor(clock)
    sim = Simulator(world, bus, tf, clock, seed=0, tf_mode="ground_truth")
    sim.attach(ex)
    row_v_m = world.row(1).v_m
    out: list[tuple[LaserScan, Pose2D, Pose2D]] = []
    for k in range(n):
        s_m = 3.0 + 0.05 * k
        xy = world.frame.to_map(s_m, row_v_m + 0.1)[0]
        yaw = float(world.frame.heading_at(s_m))
        sim.ground_truth = Pose2D(float(xy[0]), float(xy[1]), yaw)
        sim.publish_scan(clock.now_s)
        scan = bus.latest("/scan", LaserScan)
        assert scan is not None
        out.append((scan, sim.ground_truth @ sim.laser_mount, sim.ground_truth))
    return out


def _pipeline_ms(scans: list[tuple[LaserScan, Pose2D, Pose2D]]) -> float:
    """Median ms of detect + filter per scan, over consecutive scans (EM warm starts)."""
    detector = RowLineDetector()
    filt = RowLinesFilter(detector.config.filter)
    cycle = itertools.cycle(scans)

    def pipeline() -> None:
        scan, T_map_laser, pose = next(cycle)
        lines = detector.detect(scan, T_map_laser, pose)
        filt.update(lines, pose)

    return median_s(pipeline, repeat=500) * 1e3


def main() -> None:
    """Print the per-scan timings against the issue's targets."""
    scans = _scans(100)
    report("perception: whole pipeline per scan (median)", _pipeline_ms(scans), "ms", "≤ 1 ms")
    report(
        "perception: whole pipeline per scan, rows curved 0.05 1/m (R = 20 m)",
        _pipeline_ms(_scans(100, curvature_1pm=0.05)),
        "ms",
        "≤ 1 ms",
    )
    detector = RowLineDetector()

    scan, T_map_laser, pose = scans[50]
    boxes = detector.config.boxes
    T_base_laser = pose.inverse() @ T_map_laser
    report(
        "perception: box filter chain (4 boxes, 1081 beams)",
        median_s(lambda: box_filter_chain(scan, T_base_laser, boxes)) * 1e6,
        "µs",
        "—",
    )
    filtered = box_filter_chain(scan, T_base_laser, boxes)
    points = scan_to_points(filtered, T_map_laser)
    report(
        "perception: projection",
        median_s(lambda: scan_to_points(filtered, T_map_laser)) * 1e6,
        "µs",
        "—",
    )
    cold = em_two_gaussians(points)
    if not isinstance(cold, EmResult):
        raise SystemExit(f"perception benchmark: the reference scan does not split ({cold})")
    report(
        f"perception: EM cold start ({len(points)} points)",
        median_s(lambda: em_two_gaussians(points)) * 1e3,
        "ms",
        "—",
    )
    report(
        "perception: EM warm start",
        median_s(lambda: em_two_gaussians(points, cold)) * 1e3,
        "ms",
        "—",
    )
    try:
        from sklearn.mixture import GaussianMixture
    except ImportError:  # scikit-learn is a dependency; keep the benchmark usable anyway
        return

    from threadpoolctl import threadpool_limits  # type: ignore[import-untyped]

    def sklearn_fit() -> None:
        with threadpool_limits(1):  # its k-means threads only slow such small fits
            GaussianMixture(2, covariance_type="full", random_state=0).fit(np.asarray(points))

    report(
        "perception: sklearn GaussianMixture, same points (reference)",
        median_s(sklearn_fit, repeat=30, warmup=3) * 1e3,
        "ms",
        "10–25 ms here",
    )


if __name__ == "__main__":
    main()
