"""The last row is driven to its end before the mission ends (issue 12, "every vineyard").

Position agnostic and the hybrid end the mission on the last row end the robot
detects. The LiDAR headland test fires with free ground up to 0.6 m ahead, and with
plants missing at the row's end the robot stood up to 0.6 m short of it: the row was
not covered. Now the last row is left as the others are, by the turn's first leg
(just past the end of the walls the robot sees), and then the mission ends.

One-row worlds of 10 m (about 1.5 s each), 30 % of the plants missing. Curved rows
(κ = 0.04 1/m, heading 90°, as the sweep's failing world): a wall's plant line is
longer or shorter than the centre line, so its last plant stands up to a plant
spacing before the row's end, and in layouts 2 and 6 the last plants of the other
wall are missing too (1 m and more): before, the robot stopped 0.73 / 0.58 m short
of the end. A straight row (layout 1) and the hybrid are guards: the drive out never
takes the robot more than 1 m past the row's end (the headland is 5 m deep).

The oracle is the row's geometry computed by hand from the world file, not the
package's: row 1 starts at the map origin with heading h; straight (κ = 0) it ends
at 10·(cos h, sin h); curved, it is an arc of radius R = 1/κ about
c = R·(−sin h, cos h), and the robot's metres along it are R·(angle swept from the
origin about c).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from vinenav.evaluation.metrics import compute_metrics
from vinenav.evaluation.output import run_timed
from vinenav.mission.spec import MissionSpec

ROW_LENGTH_M = 10.0
#: Coverage asks the true path to reach this close to the row's end (MetricsConfig).
END_TOLERANCE_M = 0.5
#: The exit goal lies at most exit_distance_m (1 m) beyond where the end was detected.
MAX_BEYOND_END_M = 1.0


def _along_row_m(x: float, y: float, heading_deg: float, curvature_1pm: float) -> float:
    """Metres along row 1's centre line from its start, of map point (x, y)."""
    h = math.radians(heading_deg)
    if curvature_1pm == 0.0:
        return x * math.cos(h) + y * math.sin(h)
    r = 1.0 / curvature_1pm
    cx, cy = -r * math.sin(h), r * math.cos(h)
    start = math.atan2(-cy, -cx)
    swept = math.atan2(y - cy, x - cx) - start
    swept = (swept + math.pi) % (2.0 * math.pi) - math.pi
    return r * swept


@pytest.mark.parametrize(
    ("algorithm", "heading_deg", "curvature_1pm", "layout_seed"),
    [
        ("lidar", 90.0, 0.04, 2),  # right wall's canopy ends 1.1 m before the row's end
        ("lidar", 90.0, 0.04, 6),  # right wall's canopy ends 2.2 m before the row's end
        ("hybrid", 90.0, 0.04, 2),
        ("lidar", 0.0, 0.0, 1),  # left wall's last four plants missing
    ],
)
def test_the_last_row_is_driven_to_its_end(
    tmp_path: Path, algorithm: str, heading_deg: float, curvature_1pm: float, layout_seed: int
) -> None:
    world = {
        "name": "last-row",
        "seed": layout_seed,
        "vineyard": {
            "rows": 1,
            "row_length_m": ROW_LENGTH_M,
            "heading_deg": heading_deg,
            "curvature_1pm": curvature_1pm,
            "missing_plant_prob": 0.3,
        },
    }
    path = tmp_path / "world.yaml"
    path.write_text(json.dumps(world))  # JSON is YAML
    result = run_timed(MissionSpec(algorithm=algorithm, world_file=str(path), seed=0))
    m = compute_metrics(result.record, result.world)
    x, y = (float(v) for v in result.record.true_pose[-1, :2])
    along = _along_row_m(x, y, heading_deg, curvature_1pm)
    assert m["ended_by"] == "mission_complete", (m["failure_reason"], m["error"])
    assert ROW_LENGTH_M - END_TOLERANCE_M <= along <= ROW_LENGTH_M + MAX_BEYOND_END_M, along
    assert m["success"], (m["failure_reason"], m["rows"])
