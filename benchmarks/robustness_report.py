"""The any-vineyard sweep's results page: tables per condition, a success map, worst runs.

Called by ``python -m benchmarks.bench_robustness --report FILE``; the figures go to
``FILE``'s directory under ``img/``.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from vinenav.evaluation.sweep import FACTORS

ALGORITHMS = ("gnss", "lidar", "hybrid")
FACTOR_KEYS = {
    "heading_deg": "heading_deg",
    "curvature_1pm": "curvature_1pm",
    "row_spacing_m": "spacing_m",
    "headland_m": "headland_m",
    "missing_plant_prob": "missing",
    "neighbour": "neighbour",
}


def _mean(values: list[float | None]) -> float | None:
    vals = [v for v in values if v is not None]
    return float(np.mean(vals)) if vals else None


def _max(values: list[float | None]) -> float | None:
    vals = [v for v in values if v is not None]
    return float(np.max(vals)) if vals else None


def _f(value: float | None, fmt: str = "{:.3f}") -> str:
    return "–" if value is None else fmt.format(value)


def condition_table(rows: list[dict[str, Any]]) -> list[str]:
    """Per factor level and algorithm: success, deviation, end-of-row error, excursion."""
    out = [
        "| factor | level | algorithm | runs | success | centre dev. mean (m) | "
        "end-of-row error max (m) | turn excursion − headland, max (m) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for factor, key in FACTOR_KEYS.items():
        for level in FACTORS[factor]:
            for algorithm in ALGORITHMS:
                sel = [r for r in rows if r[key] == level and r["algorithm"] == algorithm]
                if not sel:
                    continue
                ok = sum(r["success"] for r in sel)
                margin = _max(
                    [
                        r["excursion_m"] - r["headland_m"] if r["excursion_m"] is not None else None
                        for r in sel
                    ]
                )
                out.append(
                    f"| {factor} | {level} | {algorithm} | {len(sel)} | {ok}/{len(sel)} | "
                    f"{_f(_mean([r['dev_mean_m'] for r in sel]))} | "
                    f"{_f(_max([r['endrow_err_m'] for r in sel]))} | {_f(margin, '{:+.2f}')} |"
                )
    return out


def success_map(rows: list[dict[str, Any]], path: Path) -> None:
    """Heading × curvature grid of the share of successful runs, one panel per algorithm."""
    headings = FACTORS["heading_deg"]
    curvatures = sorted(float(c) for c in FACTORS["curvature_1pm"])
    fig, axes = plt.subplots(1, len(ALGORITHMS), figsize=(4.2 * len(ALGORITHMS), 3.6))
    for ax, algorithm in zip(np.atleast_1d(axes), ALGORITHMS, strict=True):
        grid = np.full((len(curvatures), len(headings)), np.nan)
        for i, c in enumerate(curvatures):
            for j, h in enumerate(headings):
                sel = [
                    r
                    for r in rows
                    if r["algorithm"] == algorithm
                    and r["heading_deg"] == h
                    and r["curvature_1pm"] == c
                ]
                if sel:
                    grid[i, j] = sum(r["success"] for r in sel) / len(sel)
        ax.imshow(grid, vmin=0.0, vmax=1.0, cmap="RdYlGn", origin="lower", aspect="auto")
        for i in range(len(curvatures)):
            for j in range(len(headings)):
                if np.isfinite(grid[i, j]):
                    ax.text(j, i, f"{grid[i, j]:.0%}", ha="center", va="center", fontsize=8)
        ax.set_xticks(range(len(headings)), [f"{h:g}°" for h in headings])
        ax.set_yticks(range(len(curvatures)), [f"{c:+.2f}" for c in curvatures])
        ax.set_xlabel("row heading")
        ax.set_ylabel("curvature (1/m)")
        ax.set_title(algorithm)
    fig.suptitle("Share of successful runs, heading × curvature")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def worst_runs(rows: list[dict[str, Any]], n: int = 6) -> list[dict[str, Any]]:
    """The failed runs first, then the largest centre deviations."""
    return sorted(
        rows, key=lambda r: (r["success"], -(r["dev_mean_m"] or 0.0), r["world"], r["algorithm"])
    )[:n]


def write_report(
    rows: list[dict[str, Any]],
    path: Path,
    *,
    rows_per_world: int,
    length_m: float,
    long_rows: bool = False,
) -> None:
    """Write the results page to ``path`` and its figures to ``path.parent / img``.

    ``long_rows``: the rows come from the bench's long-row set (``--long``)."""
    img = path.parent / "img"
    img.mkdir(parents=True, exist_ok=True)
    stem = path.stem
    for stale in img.glob(f"{stem}_*.png"):  # an earlier page's figures of other runs
        stale.unlink()
    success_map(rows, img / f"{stem}_map.png")
    lines = [
        "# Robustness: every algorithm on the any-vineyard sweep",
        "",
        "Generated by `python -m benchmarks.bench_robustness "
        f"{'--long ' if long_rows else ''}--rows "
        f"{rows_per_world} --length {length_m:g} --report docs/results/{path.name}` "
        f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs at the end).",
        "",
        f"The worlds: {len({r['world'] for r in rows})} conditions ("
        + (
            "the bench's long-row set, `LONG_CONDITIONS`: realistic bends for field-length rows"
            if long_rows
            else "`vinenav.evaluation.sweep`'s pairwise covering design: every pair of levels "
            "of heading, curvature, spacing, headland, missing plants and an aligned "
            "neighbouring block in some world"
        )
        + f"), {rows_per_world} rows of "
        f"{length_m:g} m each, canopy 0.5 m thick (1.9 m spacing leaves 1.4 m free), "
        "standard scenario, seed 0, the world file's own layout. Success is the metrics' "
        "(README: every target row covered, no collision, never out of the field).",
        "",
        "## Totals",
        "",
    ]
    for algorithm in ALGORITHMS:
        mine = [r for r in rows if r["algorithm"] == algorithm]
        ok = sum(r["success"] for r in mine)
        lines.append(
            f"- **{algorithm}**: {ok}/{len(mine)} succeeded, "
            f"{sum(r['collisions'] > 0 for r in mine)} with collisions, "
            f"{sum(r['failure'] == 'left_field' for r in mine)} `left_field`."
        )
    lines += ["", f"![success map](img/{stem}_map.png)", "", "## Failures", ""]
    failed = [r for r in rows if not r["success"]]
    if not failed:
        lines.append("None.")
    for r in failed:
        lines.append(f"- `{r['world']}` {r['algorithm']}: `{r['failure']}`")
    if failed:
        lines += [
            "",
            "What each failure is, read from its figure and its run: docs/decisions.md,"
            ' "The any-vineyard sweep: what fails".',
        ]
    lines += ["", "## Per condition", "", *condition_table(rows), "", "## Worst runs", ""]
    for r in worst_runs(rows):
        name = f"{stem}_{r['world']}_{r['algorithm']}.png"
        shutil.copyfile(r["figure"], img / name)
        verdict = "succeeded" if r["success"] else f"failed: `{r['failure']}`"
        lines += [
            f"### `{r['world']}` · {r['algorithm']} — {verdict}",
            "",
            f"Centre deviation mean {_f(r['dev_mean_m'])} m, end-of-row error max "
            f"{_f(r['endrow_err_m'])} m, worst turn excursion {_f(r['excursion_m'], '{:.2f}')} m "
            f"(headland {r['headland_m']:g} m), loops {r['loops']}.",
            "",
            f"![{r['world']} {r['algorithm']}](img/{name})",
            "",
        ]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
