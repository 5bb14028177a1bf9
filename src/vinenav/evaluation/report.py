"""The campaign report: ``summary.json``, ``report.md`` and the §4.4 figures of a directory.

:func:`build_report` reads every finished run under a campaign directory, writes
``summary.json`` (:mod:`~vinenav.evaluation.summary`), the figures
(:mod:`~vinenav.evaluation.figures`) under ``figures/``, ``runs.parquet`` (one row
per run, :mod:`~vinenav.evaluation.runs_table`), and ``report.md``: the
thesis' result tables (§4.4) per world × algorithm × scenario, side by side with
the numbers the thesis published, with the figures embedded. Everything is
regenerated from the run directories alone, so ``vinenav report DIR`` after a
partial or resumed campaign gives the same files as the campaign itself.

Worlds for the trajectory drawings come from ``DIR/worlds/<name>.yaml`` (the
campaign stores a copy of every world it ran), then the built-in worlds; a world
that cannot be found is drawn as bare trajectories.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vinenav.core.errors import VinenavError
from vinenav.evaluation.atomic import atomic_write_json, atomic_write_text
from vinenav.evaluation.figures import (
    algorithm_label,
    comparison_figure,
    save_figure,
    write_group_figures,
)
from vinenav.evaluation.runs_table import campaign_runs_table
from vinenav.evaluation.summary import RunEntry, load_runs, summarize
from vinenav.evaluation.thesis_comparison import (
    THESIS_PUBLISHED,
    comparison_table,
    reproduction,
)
from vinenav.world import World, load_world

SUMMARY_FILE = "summary.json"
REPORT_FILE = "report.md"
FIGURES_DIR = "figures"
WORLDS_DIR = "worlds"


class ReportError(VinenavError):
    """A report that cannot be built (no runs, unreadable world)."""


@dataclass(frozen=True, slots=True)
class ReportFiles:
    """What :func:`build_report` wrote."""

    summary: Path
    report: Path
    figures: tuple[Path, ...]
    runs: Path
    """``runs.parquet``: one row per run (:mod:`~vinenav.evaluation.runs_table`)."""


def resolve_world(campaign_dir: Path, name: str, overrides: Mapping[str, World]) -> World | None:
    """The world called ``name``: an override, the campaign's copy, or a built-in."""
    if name in overrides:
        return overrides[name]
    copy = campaign_dir / WORLDS_DIR / f"{name}.yaml"
    try:
        if copy.is_file():
            return load_world(copy)
        if name == "thesis":
            return load_world(None)
    except VinenavError as err:
        raise ReportError(f"world {name!r}: {err}") from err
    return None


def write_summary(
    campaign_dir: Path | str, entries: Sequence[RunEntry] | None = None
) -> tuple[Path, dict[str, Any]]:
    """Write ``summary.json`` of the runs under ``campaign_dir`` (``entries`` if read
    already); returns its path and content.

    The same runs give the same bytes on every engine, but for each group's
    ``wall_time_s`` statistics (the machine's time, not the run's).
    """
    root = Path(campaign_dir)
    summary = summarize(load_runs(root) if entries is None else entries)
    return atomic_write_json(root / SUMMARY_FILE, summary), summary


def build_report(
    campaign_dir: Path | str, *, worlds: Sequence[World] = (), title: str | None = None
) -> ReportFiles:
    """Regenerate ``summary.json``, the figures and ``report.md`` in ``campaign_dir``."""
    root = Path(campaign_dir)
    entries = load_runs(root)
    summary_path, summary = write_summary(root, entries)
    runs_path = campaign_runs_table(root, entries)
    overrides = {w.name: w for w in worlds}
    fig_dir = root / FIGURES_DIR
    written: list[Path] = []
    group_figs: list[dict[str, Path]] = []
    world_cache: dict[str, World | None] = {}
    for group in summary["groups"]:
        name = str(group["world"])
        if name not in world_cache:
            world_cache[name] = resolve_world(root, name, overrides)
        members = [e for e in entries if e.key == (name, group["algorithm"], group["scenario"])]
        figs = write_group_figures(fig_dir, group, members, world_cache[name])
        group_figs.append(figs)
        written.extend(figs.values())
    comparisons: dict[str, Path] = {}
    for name in sorted({str(g["world"]) for g in summary["groups"]}):
        groups = [g for g in summary["groups"] if g["world"] == name]
        algos = " vs ".join(
            algorithm_label(a)
            for a in ("gnss", "lidar", "hybrid")
            if any(g["algorithm"] == a for g in groups)
        )
        fig = comparison_figure(groups, THESIS_PUBLISHED, f"{algos} — {name} world")
        comparisons[name] = save_figure(fig, fig_dir / f"{name}_comparison.png")
        written.append(comparisons[name])
    text = render_markdown(summary, entries, group_figs, comparisons, root, title=title)
    report_path = atomic_write_text(root / REPORT_FILE, text)
    return ReportFiles(summary_path, report_path, tuple(written), runs_path)


# ---------------------------------------------------------------------- markdown


def _fmt(value: Any, digits: int = 2) -> str:
    if value is None:
        return "–"
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    return str(value)


def _mean_pm(stat: Mapping[str, Any] | None, digits: int = 2) -> str:
    if not stat or stat.get("mean") is None:
        return "–"
    text = _fmt(stat["mean"], digits)
    if stat.get("std") is not None:
        text += f" ± {_fmt(stat['std'], digits)}"
    return text


def _ci(stat: Mapping[str, Any] | None, digits: int = 1) -> str:
    if not stat or stat.get("ci95_low") is None:
        return "–"
    return f"[{_fmt(stat['ci95_low'], digits)}, {_fmt(stat['ci95_high'], digits)}]"


def _row(cells: Sequence[str]) -> str:
    return "| " + " | ".join(cells) + " |"


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    return [_row(header), _row(["---"] * len(header)), *(_row(r) for r in rows)]


def _overview(groups: Sequence[Mapping[str, Any]]) -> list[str]:
    header = [
        "world",
        "algorithm",
        "scenario",
        "runs",
        "success (%)",
        "time (s)",
        "time 95 % CI",
        "path (m)",
        "path 95 % CI",
        "deviation mean / max (m)",
        "end-row acc. / prec. (%)",
        "m acc. (%) / error (°)",
        "q error, face / lateral (m)",
        "turns: outside headland / loops",
    ]
    rows = []
    for g in groups:
        dev = g["center_deviation_m"]
        rows.append(
            [
                str(g["world"]),
                algorithm_label(str(g["algorithm"])),
                str(g["scenario"]),
                str(g["runs"]),
                _fmt(g["success_rate_pct"], 0),
                _mean_pm(g["mission_time_s"], 1),
                _ci(g["mission_time_s"]),
                _mean_pm(g["path_length_m"], 1),
                _ci(g["path_length_m"]),
                f"{_fmt(dev['mean']['mean'], 3)} / {_fmt(dev['max']['max'], 3)}",
                f"{_fmt(g['endrow']['accuracy_pct']['mean'], 0)} / "
                f"{_fmt(g['endrow']['precision_pct']['mean'], 0)}",
                f"{_fmt(g['row_lines']['m']['accuracy_pct']['mean'], 1)} / "
                f"{_fmt(g['row_lines']['m'].get('abs_error_deg_mean', {}).get('mean'), 2)}",
                f"{_fmt(g['row_lines']['q'].get('abs_error_m_mean', {}).get('mean'), 3)} / "
                f"{_fmt(g['row_lines'].get('lateral_error_m_mean', {}).get('mean'), 3)}",
                _turn_cell(g.get("turns")),
            ]
        )
    return _table(header, rows)


def _turn_cell(turns: Mapping[str, Any] | None) -> str:
    if not turns:
        return "–"
    return f"{turns['outside_headland']} / {turns['with_loops']} of {turns['count']}"


def _side_by_side(groups: Sequence[Mapping[str, Any]], world: str) -> list[str]:
    lines = [
        f"Thesis (Gazebo, §4.4) against vinenav on the `{world}` world. Path, time and "
        "speed: standard conditions, mean of successful runs; success rate over all "
        "scenarios run; end-of-row and m: worst scenario mean; deviation: the worst row's "
        "mean over runs, all scenarios. Each row says whether the two numbers measure the "
        "same thing.",
        "",
    ]
    return lines + comparison_table(groups) + ["", *reproduction(groups)]


def _rel(path: Path, root: Path) -> str:
    try:
        return path.relative_to(root).as_posix()
    except ValueError:
        return path.as_posix()


def _group_section(g: Mapping[str, Any], figs: Mapping[str, Path], root: Path) -> list[str]:
    label = algorithm_label(str(g["algorithm"]))
    out = [f"### {label} — {g['scenario']} ({g['world']} world)", ""]
    layouts = g.get("layouts") or []
    layout_text = f" in {len(layouts)} layouts" if layouts else ""
    out.append(
        f"{g['successes']} of {g['runs']} runs succeeded{layout_text}; end-of-row detections "
        f"{g['endrow']['true_positives']} true, {g['endrow']['false_positives']} false, "
        f"{g['endrow']['missed']} missed; {g['collisions']} collisions."
    )
    turns = g.get("turns")
    if turns and turns["count"]:
        out.append(
            f"Headland turns: {turns['count']} completed, time {_mean_pm(turns['time_s'], 1)} s, "
            f"excursion beyond the row end {_mean_pm(turns['max_excursion_m'], 2)} m "
            f"(max {_fmt(turns['max_excursion_m']['max'], 2)}), least footprint clearance "
            f"{_fmt(turns['min_clearance_m']['min'], 2)} m; {turns['outside_headland']} left "
            f"the headland, {turns['with_reversals']} reversed their heading, "
            f"{turns['with_loops']} looped."
        )
    out.append("")
    out += _table(
        ["row", "deviation mean (m)", "deviation max (m)"],
        [
            [str(r["row"]), _mean_pm(r["mean"], 3), _fmt(r["max"]["max"], 3)]
            for r in g["center_deviation_m"]["per_row"]
        ],
    )
    out.append("")
    out += _table(
        [
            "row",
            "wall",
            "m accuracy (%)",
            "m precision",
            "q accuracy (%)",
            "q precision (m)",
        ],
        [
            [
                str(c["row"]),
                str(c["wall"]),
                _mean_pm(c["m"]["accuracy_pct"], 1),
                _mean_pm(c["m"]["precision"], 4),
                _mean_pm(c["q"]["accuracy_pct"], 1),
                _mean_pm(c["q"]["precision"], 3),
            ]
            for c in g["row_lines"]["per_row"]
        ],
    )
    out.append("")
    captions = {
        "trajectories": "True trajectories of all runs (cf. Fig. 4.9 / 4.19)",
        "m_metrics": "Row-line slope m per row (cf. Fig. 4.10 / 4.20)",
        "q_metrics": "Row-line intercept q per row (cf. Fig. 4.11 / 4.21)",
        "center_deviation": "Deviation from the row centre per row (cf. Fig. 4.12 / 4.22)",
    }
    for kind, caption in captions.items():
        if kind in figs:
            out += [f"![{caption}]({_rel(figs[kind], root)})", "", f"*{caption}.*", ""]
    failed = g["failed_runs"]
    if failed:
        out += ["Failed runs:", ""]
        out += _table(
            ["seed", "reason", "error"],
            [
                [_fmt(f["seed"]), _fmt(f["failure_reason"]), _fmt(f["error"]).replace("|", "\\|")]
                for f in failed
            ],
        )
        out.append("")
    return out


def render_markdown(
    summary: Mapping[str, Any],
    entries: Sequence[RunEntry],
    group_figs: Sequence[Mapping[str, Path]],
    comparisons: Mapping[str, Path],
    root: Path,
    *,
    title: str | None = None,
) -> str:
    """The text of ``report.md``."""
    groups = summary["groups"]
    seeds = sorted(
        {int(e.metrics["seed"]) for e in entries if isinstance(e.metrics.get("seed"), int)}
    )
    seed_text = f"{seeds[0]}–{seeds[-1]}" if seeds else "–"
    layouts = sorted({int(v) for g in groups for v in (g.get("layouts") or [])})
    layout_text = f", {len(layouts)} layouts" if len(layouts) > 1 else ""
    if len(layouts) == 1:
        layout_text = f", one layout (layout seed {layouts[0]})"
    out = [
        f"# {title or 'vinenav campaign report'}",
        "",
        f"{summary['runs']} runs ({len(groups)} world × algorithm × scenario groups, "
        f"seeds {seed_text}{layout_text}), regenerated from the run directories by "
        "`vinenav report`. "
        "Metrics as defined in thesis §4.3 (see `metrics.json` of each run); statistics "
        "in `summary.json` (mean ± sample std, 95 % t-interval of the mean; mission time "
        "and path length over successful runs).",
        "",
        "## Results per algorithm and scenario (§4.4)",
        "",
        *_overview(groups),
        "",
    ]
    for name in sorted(comparisons):
        wgroups = [g for g in groups if g["world"] == name]
        out += [f"## Against the thesis' published numbers — `{name}` world", ""]
        out += _side_by_side(wgroups, name)
        out += [
            "",
            f"![Comparison of the algorithms]({_rel(comparisons[name], root)})",
            "",
            "*Both algorithms across scenarios (bars: mean, whiskers: 95 % interval; "
            "dashed: the thesis' numbers, standard conditions).*",
            "",
        ]
    out += ["## Per algorithm and scenario", ""]
    for g, figs in zip(groups, group_figs, strict=True):
        out += _group_section(g, figs, root)
    return "\n".join(out).rstrip() + "\n"
