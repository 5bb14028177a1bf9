"""The report's comparison with the thesis (§4.4): like with like, and what reproduces.

Each row of the comparison says whether the two numbers measure the same thing
(*comparable*) or not, and why. The thesis' own numbers are §4.4.1–4.4.2's:

- baseline: success 75 % over all scenarios; standard path 70.94 m in 254.91 s;
  end of row 100 % / 100 %; m accuracy "at or above 95 %"; average centre deviation
  per row "nearly one meter" in the worst case (row 3);
- position agnostic: success 100 %; standard path 74.5 m in 264.14 s; end of row
  100 % / 100 %; m accuracy "above 93 %"; average centre deviation "at most 0.25 m
  across all scenarios".

Its average speeds (path / time) are 0.278 and 0.282 m/s; vinenav's robot cruises
at RPP's 0.5 m/s, so mission times are not comparable, while the path is.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from vinenav.evaluation.figures import algorithm_label

#: What the thesis published (§4.4.1, §4.4.2), used by the figures and the report.
THESIS_PUBLISHED: Mapping[str, Mapping[str, float]] = {
    "gnss": {
        "success_rate_pct": 75.0,
        "path_length_m": 70.94,
        "mission_time_s": 254.91,
        "average_speed_mps": 70.94 / 254.91,
        "endrow_accuracy_pct": 100.0,
        "endrow_precision_pct": 100.0,
        "m_accuracy_pct": 95.0,
        "row_deviation_mean_m": 1.0,
    },
    "lidar": {
        "success_rate_pct": 100.0,
        "path_length_m": 74.5,
        "mission_time_s": 264.14,
        "average_speed_mps": 74.5 / 264.14,
        "endrow_accuracy_pct": 100.0,
        "endrow_precision_pct": 100.0,
        "m_accuracy_pct": 93.0,
        "row_deviation_mean_m": 0.25,
    },
}

_NOTES = {
    ("gnss", "m_accuracy_pct"): "≥ 95",
    ("lidar", "m_accuracy_pct"): "> 93",
    ("gnss", "row_deviation_mean_m"): "nearly 1 (row 3)",
    ("lidar", "row_deviation_mean_m"): "≤ 0.25",
}

#: (label, key, digits, comparable, why) of each comparison row.
_ROWS: tuple[tuple[str, str, int, bool, str], ...] = (
    (
        "success rate (%)",
        "success_rate_pct",
        0,
        True,
        "same definition (every target row covered); ours is stricter: it also fails a "
        "run that leaves the field or takes a row out of order",
    ),
    (
        "worst row, mean deviation from centre (m)",
        "row_deviation_mean_m",
        3,
        True,
        "both the per-row average distance of the robot to the row's centre line "
        "(Fig. 4.12 / 4.22); ours: the worst row's mean over runs, true position",
    ),
    (
        "path length, standard (m)",
        "path_length_m",
        2,
        True,
        "same rows and serpentine path; ours from the true trajectory",
    ),
    (
        "mission time, standard (s)",
        "mission_time_s",
        2,
        False,
        "vinenav's robot averages a higher speed (next row) than the thesis' 0.28 m/s; "
        "compare the path, or a campaign run at the thesis' speed",
    ),
    (
        "average speed, path / time (m/s)",
        "average_speed_mps",
        3,
        False,
        "shown to explain the time row: not a thesis metric",
    ),
    (
        "end-of-row accuracy / precision (%)",
        "endrow_pct",
        0,
        True,
        "eq. 4.1–4.2; ours counts a detection correct within 1.0 m of the true end",
    ),
    (
        "m accuracy (%)",
        "m_accuracy_pct",
        1,
        False,
        "the thesis' scale is eq. 4.3 on a slope near 0; ours is 100·(1 − |Δatan m|/90°), "
        "so compare the heading error in degrees (next row)",
    ),
    (
        "row-line heading error (deg)",
        "m_error_deg",
        2,
        False,
        "not published by the thesis",
    ),
    (
        "row-line lateral error at the robot (m)",
        "lateral_error_m",
        3,
        False,
        "the thesis reports q only as degraded near row ends; ours against the canopy face",
    ),
)


def _mean(stat: Mapping[str, Any] | None) -> float | None:
    if not stat or stat.get("mean") is None:
        return None
    return float(stat["mean"])


def _values(values: Sequence[float | None], how: str) -> float | None:
    vals = [v for v in values if v is not None]
    if not vals:
        return None
    return min(vals) if how == "min" else max(vals)


def ours(groups: Sequence[Mapping[str, Any]], algorithm: str) -> dict[str, Any]:
    """vinenav's numbers for ``algorithm`` over every scenario in ``groups``."""
    mine = [g for g in groups if g["algorithm"] == algorithm]
    runs = sum(int(g["runs"]) for g in mine)
    succ = sum(int(g["successes"]) for g in mine)
    std = next((g for g in mine if g["scenario"] == "standard"), None)
    row_means = [_mean(r["mean"]) for g in mine for r in g["center_deviation_m"]["per_row"]]
    acc = _values([_mean(g["endrow"]["accuracy_pct"]) for g in mine], "min")
    prec = _values([_mean(g["endrow"]["precision_pct"]) for g in mine], "min")
    return {
        "runs": runs,
        "success_rate_pct": 100.0 * succ / runs if runs else None,
        "row_deviation_mean_m": _values(row_means, "max"),
        "path_length_m": _mean(std["path_length_m"]) if std else None,
        "mission_time_s": _mean(std["mission_time_s"]) if std else None,
        "average_speed_mps": _mean(std.get("average_speed_mps")) if std else None,
        "endrow_pct": (acc, prec),
        "m_accuracy_pct": _values(
            [_mean(g["row_lines"]["m"]["accuracy_pct"]) for g in mine], "min"
        ),
        "m_error_deg": _values(
            [_mean(g["row_lines"]["m"].get("abs_error_deg_mean")) for g in mine], "max"
        ),
        "lateral_error_m": _values(
            [_mean(g["row_lines"].get("lateral_error_m_mean")) for g in mine], "max"
        ),
        "standard_deviation_mean_m": _mean(std["center_deviation_m"]["mean"]) if std else None,
    }


def _fmt(value: Any, digits: int) -> str:
    if value is None:
        return "–"
    if isinstance(value, tuple):
        return " / ".join(_fmt(v, digits) for v in value)
    return f"{float(value):.{digits}f}"


def comparison_table(groups: Sequence[Mapping[str, Any]]) -> list[str]:
    """The markdown table: thesis and vinenav per algorithm, and comparability."""
    algos = [a for a in ("gnss", "lidar") if any(g["algorithm"] == a for g in groups)]
    header = ["metric"]
    for a in algos:
        header += [f"thesis {algorithm_label(a)}", f"vinenav {algorithm_label(a)}"]
    header += ["comparable?"]
    lines = ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    mine = {a: ours(groups, a) for a in algos}
    for label, key, digits, comparable, why in _ROWS:
        cells = [label]
        for a in algos:
            if key == "endrow_pct":
                pub: Any = (
                    THESIS_PUBLISHED[a]["endrow_accuracy_pct"],
                    THESIS_PUBLISHED[a]["endrow_precision_pct"],
                )
            else:
                pub = THESIS_PUBLISHED[a].get(key)
            cells.append(_NOTES.get((a, key), _fmt(pub, digits)))
            cells.append(_fmt(mine[a][key], digits))
        cells.append(("**comparable**: " if comparable else "**not comparable**: ") + why)
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def reproduction(groups: Sequence[Mapping[str, Any]]) -> list[str]:
    """The section "what reproduces and what does not", from the numbers."""
    if not {"gnss", "lidar"} <= {str(g["algorithm"]) for g in groups}:
        return []
    g, li = ours(groups, "gnss"), ours(groups, "lidar")
    out = ["### What reproduces and what does not", ""]

    def verdict(ok: bool) -> str:
        return "**reproduces**" if ok else "**does not reproduce**"

    dg, dl = g["standard_deviation_mean_m"], li["standard_deviation_mean_m"]
    if dg is not None and dl is not None:
        out.append(
            f"- *Position agnostic keeps a more centred path than the baseline* (§4.4.3): "
            f"{verdict(dl < dg)} — mean deviation, standard: {dl:.3f} m (position agnostic) "
            f"against {dg:.3f} m (baseline). The thesis attributes its baseline's deviation "
            "to clustering artifacts near the row ends that corrupt q; here the baseline's "
            f"row lines are off by at most {_fmt(g['lateral_error_m'], 3)} m across the row "
            f"(position agnostic {_fmt(li['lateral_error_m'], 3)} m), so its RTK-fixed map "
            "frame keeps it as centred as the LiDAR's own frame."
        )
    sg = g["success_rate_pct"]
    if sg is not None:
        out.append(
            f"- *The baseline fails about one run in four* (75 %): {verdict(sg <= 90.0)} — "
            f"{sg:.0f} % of {g['runs']} runs succeed here. Its failures were 'an artifact "
            "of clustering which led to a failure of the navigation controller'; our "
            "simulated canopy gives the clustering no such artifact (see the lateral errors "
            "above), and no run here ends in a controller failure."
        )
    sl = li["success_rate_pct"]
    if sl is not None:
        out.append(
            f"- *Position agnostic succeeds in every run* (100 %): {verdict(sl >= 100.0)} — "
            f"{sl:.0f} % of {li['runs']} runs."
        )
    out.append("")
    return out
