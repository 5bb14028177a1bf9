"""The campaign figures of thesis §4.4 (Fig. 4.9–4.28), as PNG, matplotlib Agg.

Per world × algorithm × scenario (one summary group):

- ``trajectories``: the true trajectory of every run over the world drawing
  (Fig. 4.9, 4.19), failed runs dashed;
- ``m_metrics`` / ``q_metrics``: row-line slope / intercept accuracy (%) and
  precision (eq. 4.3–4.4) per row and wall, mean over runs ± std
  (Fig. 4.10/4.11, 4.13/4.14, …);
- ``center_deviation``: mean and max deviation from the row centre per row
  (Fig. 4.12, 4.15, …);

and per world one ``comparison`` of both algorithms across scenarios: success
rate, mission time and path length (mean with 95 % interval), mean centre
deviation, against the thesis' published numbers where it has them.

Figures are drawn on :class:`matplotlib.figure.Figure` objects with the Agg canvas
(no pyplot, no global state) and written with write-then-rename.
"""

from __future__ import annotations

import csv
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import patheffects
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from vinenav.evaluation.atomic import atomic_write
from vinenav.evaluation.summary import RunEntry, group_order
from vinenav.world import World
from vinenav.world.figure import draw_world

TRAJECTORY_FILE = "trajectory.csv"
ALGORITHM_LABELS = {
    "gnss": "Baseline (GNSS)",
    "lidar": "Position agnostic (LiDAR)",
    "hybrid": "Hybrid (LiDAR + GNSS end of row)",
}
_ALGO_COLOURS = {"gnss": "#1f77b4", "lidar": "#ff7f0e", "hybrid": "#2ca02c"}
#: Bars and legends: the thesis' two algorithms, then vinenav's hybrid, then others.
_ALGO_ORDER = ("gnss", "lidar", "hybrid")
_WALL_COLOURS = {"left": "#2ca02c", "right": "#d62728"}


def algorithm_label(algorithm: str) -> str:
    """The thesis' name of an algorithm id."""
    return ALGORITHM_LABELS.get(algorithm, algorithm)


def _algorithm_rank(algorithm: str) -> tuple[int, str]:
    rank = _ALGO_ORDER.index(algorithm) if algorithm in _ALGO_ORDER else len(_ALGO_ORDER)
    return rank, algorithm


def group_stem(world: str, algorithm: str, scenario: str) -> str:
    """File-name stem shared by a group's figures."""
    return f"{world}_{algorithm}_{scenario}"


@dataclass(frozen=True, slots=True)
class Trajectory:
    """The true and estimated positions (m, map) of one run, from ``trajectory.csv``."""

    true_xy: np.ndarray
    est_xy: np.ndarray | None


def _column(names: Sequence[str], *patterns: str) -> int | None:
    for pattern in patterns:
        rx = re.compile(pattern)
        for i, name in enumerate(names):
            if rx.fullmatch(name.strip().lower()):
                return i
    return None


def read_trajectory(path: Path) -> Trajectory | None:
    """The positions in a run's ``trajectory.csv``, or None if it has none.

    Columns are found by name: true ``x``/``y`` (``true_x_m``, ``x_true``, …) and
    estimated ones (``est_x_m``, ``x_est``, ``estimated_x`` …).
    """
    if not path.is_file():
        return None
    with path.open(newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    if len(rows) < 2:
        return None
    head = rows[0]
    tx = _column(head, r"true_x(_m)?", r"x_true(_m)?", r"gt_x(_m)?", r"x(_m)?")
    ty = _column(head, r"true_y(_m)?", r"y_true(_m)?", r"gt_y(_m)?", r"y(_m)?")
    ex = _column(head, r"est(imated)?_x(_m)?", r"x_est(imated)?(_m)?")
    ey = _column(head, r"est(imated)?_y(_m)?", r"y_est(imated)?(_m)?")
    if tx is None or ty is None:
        return None
    try:
        data = np.array([[float(r[tx]), float(r[ty])] for r in rows[1:] if r], dtype=np.float64)
        est = (
            np.array([[float(r[ex]), float(r[ey])] for r in rows[1:] if r], dtype=np.float64)
            if ex is not None and ey is not None
            else None
        )
    except (ValueError, IndexError):
        return None
    return Trajectory(data, est)


def _new_figure(width_in: float, height_in: float) -> Figure:
    fig = Figure(figsize=(width_in, height_in), dpi=110, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig: Figure, path: Path) -> Path:
    """Write ``fig`` as PNG to ``path`` (write-then-rename)."""
    return atomic_write(path, lambda tmp: fig.savefig(tmp, format="png"))


# ---------------------------------------------------------------------- per group


def trajectories_figure(world: World | None, entries: Sequence[RunEntry], title: str) -> Figure:
    """True trajectories of all runs of a group over the world (Fig. 4.9, 4.19)."""
    fig = _new_figure(8.0, 6.0)
    ax = fig.add_subplot()
    algorithm = str(entries[0].metrics.get("algorithm", "")) if entries else ""
    if world is not None:
        draw_world(ax, world, start=True, waypoints=algorithm in ("gnss", "hybrid"))
    cmap = _colour_cycle(len(entries))
    drawn = 0
    for colour, entry in zip(cmap, sorted(entries, key=_seed), strict=True):
        traj = read_trajectory(entry.run_dir / TRAJECTORY_FILE)
        if traj is None or len(traj.true_xy) == 0:
            continue
        ok = entry.metrics.get("success") is True
        ax.plot(
            traj.true_xy[:, 0],
            traj.true_xy[:, 1],
            color=colour if ok else "#b00000",
            lw=1.0,
            ls="-" if ok else "--",
            label=f"seed {_seed(entry)}" + ("" if ok else " (failed)"),
        )
        drawn += 1
    if world is None:
        ax.set_aspect("equal")
        ax.set_xlabel("x (m, map / east)")
        ax.set_ylabel("y (m, map / north)")
    if drawn == 0:
        ax.text(0.5, 0.5, "no trajectory.csv in the runs", transform=ax.transAxes, ha="center")
    ax.set_title(title, fontsize=10)
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    return fig


def _colour_cycle(n: int) -> list[Any]:
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    return [cmap(v) for v in np.linspace(0.05, 0.9, max(n, 1))][:n]


def _seed(entry: RunEntry) -> int:
    seed = entry.metrics.get("seed")
    return int(seed) if isinstance(seed, int) else -1


def _mean_std(stat: Mapping[str, Any] | None) -> tuple[float, float]:
    if not stat or stat.get("mean") is None:
        return float("nan"), 0.0
    std = stat.get("std")
    return float(stat["mean"]), float(std) if std is not None else 0.0


def row_line_figure(group: Mapping[str, Any], param: str, title: str) -> Figure:
    """Accuracy (%) and precision of row-line parameter ``m`` or ``q`` per row and wall."""
    cells = group["row_lines"]["per_row"]
    rows = sorted({int(c["row"]) for c in cells})
    fig = _new_figure(8.0, 5.5)
    ax_acc, ax_prec = fig.subplots(2, 1, sharex=True)
    width = 0.38
    x = np.arange(len(rows), dtype=np.float64)
    for k, wall in enumerate(("left", "right")):
        acc = [_mean_std(_cell(cells, r, wall, param, "accuracy_pct")) for r in rows]
        prec = [_mean_std(_cell(cells, r, wall, param, "precision")) for r in rows]
        offset = (k - 0.5) * width
        for ax, vals in ((ax_acc, acc), (ax_prec, prec)):
            ax.bar(
                x + offset,
                [v[0] for v in vals],
                width,
                yerr=[v[1] for v in vals],
                capsize=3,
                color=_WALL_COLOURS[wall],
                label=f"{wall} wall",
            )
    unit = "" if param == "m" else " (m)"
    ax_acc.set_ylabel(f"accuracy of {param} (%)")
    ax_acc.set_ylim(0.0, 105.0)
    ax_prec.set_ylabel(f"precision of {param}{unit}\n(std of samples, eq. 4.4)")
    ax_prec.set_xticks(x, [f"row {r}" for r in rows])
    ax_prec.set_xlabel("row (mean over runs ± std)")
    ax_acc.legend(loc="lower right")
    if not rows:
        ax_acc.text(0.5, 0.5, "no row-line samples", transform=ax_acc.transAxes, ha="center")
    ax_acc.set_title(title, fontsize=10)
    return fig


def _cell(
    cells: Sequence[Mapping[str, Any]], row: int, wall: str, param: str, stat: str
) -> Mapping[str, Any] | None:
    for c in cells:
        if int(c["row"]) == row and c["wall"] == wall:
            value: Mapping[str, Any] = c[param][stat]
            return value
    return None


def deviation_figure(group: Mapping[str, Any], title: str) -> Figure:
    """Mean (± std over runs) and max deviation from the row centre per row (Fig. 4.12)."""
    per_row = group["center_deviation_m"]["per_row"]
    rows = [int(r["row"]) for r in per_row]
    means = [_mean_std(r["mean"]) for r in per_row]
    maxes = [r["max"]["max"] for r in per_row]
    fig = _new_figure(8.0, 4.5)
    ax = fig.add_subplot()
    x = np.arange(len(rows), dtype=np.float64)
    ax.bar(
        x,
        [m[0] for m in means],
        0.5,
        yerr=[m[1] for m in means],
        capsize=4,
        color="#4c72b0",
        label="mean deviation (± std over runs)",
    )
    ax.scatter(
        x,
        [np.nan if v is None else v for v in maxes],
        marker="v",
        color="#c44e52",
        zorder=3,
        label="max deviation (all runs)",
    )
    if group.get("algorithm") == "lidar":
        ax.axhline(0.25, color="grey", ls=":", lw=1, label="thesis: at most 0.25 m (§4.4.2)")
    ax.set_xticks(x, [f"row {r}" for r in rows])
    ax.set_ylabel("deviation from row centre (m)")
    ax.set_xlabel("row")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    return fig


# ---------------------------------------------------------------------- comparison


def comparison_figure(
    groups: Sequence[Mapping[str, Any]],
    published: Mapping[str, Mapping[str, float]],
    title: str,
) -> Figure:
    """Every algorithm across scenarios: success, time, path, deviation (§4.4.3)."""
    scenarios = sorted({str(g["scenario"]) for g in groups}, key=lambda sc: group_order("", "", sc))
    algorithms = sorted({str(g["algorithm"]) for g in groups}, key=_algorithm_rank)
    fig = _new_figure(11.0, 7.0)
    axes = fig.subplots(2, 2)
    # Mission time is not comparable with the thesis' (other speeds): the average
    # speed panel explains it; the thesis' deviation figures are per-row bounds, so
    # the deviation panel carries no thesis line.
    panels: tuple[tuple[str, str, str | None], ...] = (
        ("success_rate_pct", "success rate (%)", "success_rate_pct"),
        ("average_speed_mps", "average speed, path / time (m/s)", "average_speed_mps"),
        ("path_length_m", "path length (m)", "path_length_m"),
        ("center_deviation_m", "mean deviation from centre (m)", None),
    )
    x = np.arange(len(scenarios), dtype=np.float64)
    width = min(0.3, 0.8 / max(len(algorithms), 1))
    for ax, (key, label, pub_key) in zip(axes.flat, panels, strict=True):
        for k, algo in enumerate(algorithms):
            vals, lo, hi = [], [], []
            for sc in scenarios:
                g = next(
                    (g for g in groups if g["algorithm"] == algo and g["scenario"] == sc), None
                )
                v, e_lo, e_hi = _panel_value(g, key)
                vals.append(v)
                lo.append(e_lo)
                hi.append(e_hi)
            offset = (k - (len(algorithms) - 1) / 2) * width
            ax.bar(
                x + offset,
                vals,
                width,
                yerr=[lo, hi],
                capsize=3,
                color=_ALGO_COLOURS.get(algo),
                label=algorithm_label(algo),
            )
            pub = published.get(algo, {}).get(pub_key) if pub_key is not None else None
            if pub is None:
                continue
            colour = _ALGO_COLOURS.get(algo, "black")
            halo = [patheffects.withStroke(linewidth=4, foreground="white")]
            if key == "success_rate_pct":  # the thesis' rate is over all its scenarios
                ax.axhline(
                    pub,
                    color=colour,
                    ls="--",
                    lw=1.5,
                    zorder=4,
                    path_effects=halo,
                    label=f"thesis {algorithm_label(algo)}",
                )
            elif "standard" in scenarios:  # time and path: standard conditions only
                x0 = x[scenarios.index("standard")] + offset
                ax.hlines(
                    pub,
                    x0 - width / 2,
                    x0 + width / 2,
                    colors=colour,
                    linestyles="--",
                    lw=2,
                    zorder=4,
                    path_effects=halo,
                    label=f"thesis {algorithm_label(algo)}",
                )
        ax.set_xticks(x, scenarios)
        ax.set_ylabel(label)
        ax.set_xlabel("scenario")
    axes.flat[0].set_ylim(0.0, 110.0)
    legend: dict[str, Any] = {}
    for ax in axes.flat:
        for handle, text in zip(*ax.get_legend_handles_labels(), strict=True):
            legend.setdefault(text, handle)
    fig.legend(list(legend.values()), list(legend), loc="outside lower center", ncol=3, fontsize=8)
    fig.suptitle(title)
    return fig


def _panel_value(g: Mapping[str, Any] | None, key: str) -> tuple[float, float, float]:
    """(value, lower error, upper error) of one bar: 95 % interval where there is one."""
    if g is None:
        return float("nan"), 0.0, 0.0
    if key == "success_rate_pct":
        v = g.get(key)
        return (float("nan") if v is None else float(v)), 0.0, 0.0
    stat = g[key]["mean"] if key == "center_deviation_m" else g.get(key)
    if not stat:
        return float("nan"), 0.0, 0.0
    mean = stat.get("mean")
    if mean is None:
        return float("nan"), 0.0, 0.0
    lo, hi = stat.get("ci95_low"), stat.get("ci95_high")
    if lo is None or hi is None:
        return float(mean), 0.0, 0.0
    return float(mean), float(mean - lo), float(hi - mean)


# ---------------------------------------------------------------------- all at once


def write_group_figures(
    out_dir: Path,
    group: Mapping[str, Any],
    entries: Sequence[RunEntry],
    world: World | None,
) -> dict[str, Path]:
    """Write the four figures of one group; returns {kind: path}."""
    w, a, s = str(group["world"]), str(group["algorithm"]), str(group["scenario"])
    stem = group_stem(w, a, s)
    name = f"{algorithm_label(a)}, {s} ({w} world, {group['runs']} runs)"
    out: dict[str, Path] = {}
    figures = {
        "trajectories": trajectories_figure(world, entries, f"Trajectories — {name}"),
        "m_metrics": row_line_figure(group, "m", f"Row-line slope m — {name}"),
        "q_metrics": row_line_figure(group, "q", f"Row-line intercept q — {name}"),
        "center_deviation": deviation_figure(group, f"Deviation from row centre — {name}"),
    }
    for kind, fig in figures.items():
        out[kind] = save_figure(fig, out_dir / f"{stem}_{kind}.png")
    return out
