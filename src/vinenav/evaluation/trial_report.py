"""A trial's files from its run directories: summary.json, runs.parquet, report.md, figures.

:func:`build_trial_report` reads the counted runs of a trial directory
(:func:`~vinenav.evaluation.trial.counted_runs`) and writes

- ``summary.json`` (:mod:`~vinenav.evaluation.trial_summary`);
- ``runs.parquet``: the counted runs, one row each (:mod:`~vinenav.evaluation.runs_table`,
  with the trial's ``profile`` and ``index``);
- ``figures/failure_map.png``: every run at its world's heading × curvature and at
  its canopy density × missing plants, a column per algorithm, failures coloured by
  reason (where the trees fail);
- ``report.md``: the table per algorithm, the table per condition, the map, every
  intervention (reason, place, figure), and the worst runs with their trajectories.

Everything is regenerated from the directories alone, so a resumed trial writes
the same files as an uninterrupted one.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from vinenav.evaluation.atomic import atomic_write_json, atomic_write_text
from vinenav.evaluation.campaign_runs import read_complete_metrics
from vinenav.evaluation.figures import algorithm_label, save_figure
from vinenav.evaluation.runs_table import RUNS_FILE, run_row, write_runs_table
from vinenav.evaluation.trial import counted_runs, read_manifest, run_dir, world_of
from vinenav.evaluation.trial import spec_from_manifest as _spec
from vinenav.evaluation.trial_config import TrialConfig
from vinenav.evaluation.trial_summary import TrialRun, failure_place, summarize_trial

SUMMARY_FILE = "summary.json"
REPORT_FILE = "report.md"
MAP_FILE = "figures/failure_map.png"
_REASON_COLOURS = {
    "collision": "#d62728",
    "left_field": "#ff7f0e",
    "wrong_row": "#9467bd",
    "timeout": "#1f77b4",
    "stalled": "#17becf",
    "blocked_row": "#bcbd22",
    "error": "#8c564b",
    "incomplete_coverage": "#e377c2",
}


@dataclass(frozen=True, slots=True)
class TrialFiles:
    """What :func:`build_trial_report` wrote, and the numbers a command prints."""

    summary: Path
    runs: Path
    report: Path
    figure: Path
    data: Mapping[str, Any]


def load_counted(root: Path) -> list[TrialRun]:
    """The counted runs of a trial directory, in algorithm then sequence order."""
    spec = _spec(root, read_manifest(root))
    out = []
    for algorithm, indices in counted_runs(root).items():
        for index in indices:
            world = world_of(spec, index)
            path = run_dir(root, world.name, algorithm)
            metrics = read_complete_metrics(path) or {}
            out.append(TrialRun(index, algorithm, world, metrics, path))
    return out


def worst_runs(runs: Sequence[TrialRun], n: int) -> list[TrialRun]:
    """Failed runs first (least of the mission done first), then by max centre deviation."""

    def key(r: TrialRun) -> tuple[bool, float, float, int, str]:
        target = r.metrics.get("rows_target") or 1
        done = float(r.metrics.get("rows_completed") or 0) / float(target)
        dev = (r.metrics.get("center_deviation_m") or {}).get("max") or 0.0
        return (r.success, done, -float(dev), r.index, r.algorithm)

    return sorted(runs, key=key)[:n]


#: The failure map's two views of a world: (x, y, x label, y label) of its parameters.
_MAP_AXES: tuple[tuple[str, str, str, str], ...] = (
    ("heading_deg", "curvature_1pm", "row heading (deg)", "curvature (1/m)"),
    ("canopy_density", "missing_plant_prob", "canopy density", "missing plants (share)"),
)


def _map_panel(ax: Any, mine: Sequence[TrialRun], x_key: str, y_key: str) -> None:
    """One algorithm's runs at (x_key, y_key) of their worlds, failures coloured by reason."""

    def xy(rs: Sequence[TrialRun]) -> tuple[list[float], list[float]]:
        return (
            [float(getattr(r.world.vineyard, x_key)) for r in rs],
            [float(getattr(r.world.vineyard, y_key)) for r in rs],
        )

    ok = [r for r in mine if r.success]
    ax.scatter(*xy(ok), s=14, c="#bbbbbb", label=f"success ({len(ok)})")
    reasons = sorted({str(r.metrics.get("failure_reason")) for r in mine if not r.success})
    for reason in reasons:
        bad = [r for r in mine if not r.success and r.metrics.get("failure_reason") == reason]
        colour = _REASON_COLOURS.get(reason, "#000000")
        ax.scatter(*xy(bad), s=34, marker="X", c=colour, label=f"{reason} ({len(bad)})")


def failure_map(runs: Sequence[TrialRun], algorithms: Sequence[str]) -> Figure:
    """Every run where its world lies, failures coloured by reason; a column per algorithm.

    Top row: heading × curvature (the issue's map); bottom row: canopy density ×
    missing plants, where sparse rows show (their gaps in the walls).
    """
    cols = max(1, len(algorithms))
    fig = Figure(figsize=(4.2 * cols, 7.2), dpi=110)
    FigureCanvasAgg(fig)
    grid = fig.subplots(len(_MAP_AXES), cols, squeeze=False)
    kappa = max([abs(r.world.vineyard.curvature_1pm) for r in runs] + [0.005])
    gaps = max([r.world.vineyard.missing_plant_prob for r in runs] + [0.3])
    for col, algorithm in enumerate(algorithms):
        mine = [r for r in runs if r.algorithm == algorithm]
        for row, (x_key, y_key, x_label, y_label) in enumerate(_MAP_AXES):
            ax = grid[row][col]
            _map_panel(ax, mine, x_key, y_key)
            ax.set_xlabel(x_label)
            ax.set_ylabel(y_label)
            ax.legend(fontsize=7, loc="best")
        top, bottom = grid[0][col], grid[1][col]
        top.set_title(algorithm_label(algorithm), fontsize=9)
        top.set_xlim(0.0, 360.0)
        top.set_xticks([0, 90, 180, 270, 360])
        top.set_ylim(-1.15 * kappa, 1.15 * kappa)
        top.axhline(0.0, color="#dddddd", lw=0.8, zorder=0)
        bottom.set_xlim(0.0, 1.0)
        bottom.set_ylim(0.0, 1.15 * gaps)
    fig.suptitle("Where the runs fail, world by world", fontsize=10)
    fig.tight_layout()
    return fig


def _fmt(value: Any, digits: int = 2) -> str:
    if value is None:
        return "–"
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    return str(value)


def _mdbi(block: Mapping[str, Any]) -> str:
    m = block["mdbi_m"]
    est = "> " + _fmt(block["km_autonomous"] * 1000.0, 0) if m["estimate"] is None else None
    high = "∞" if m["ci_high"] is None else _fmt(m["ci_high"], 0)
    return f"{est or _fmt(m['estimate'], 0)} [{_fmt(m['ci_low'], 0)}, {high}]"


def _reasons(block: Mapping[str, Any]) -> str:
    by = block["interventions"]["by_reason"]
    return ", ".join(f"{k} {v}" for k, v in by.items()) or "–"


def render_markdown(summary: Mapping[str, Any], worst: Sequence[TrialRun], root: Path) -> str:
    """The text of ``report.md``."""
    s = summary
    limits = ""
    if s["max_rows"] is not None or s["max_row_length_m"] is not None:
        limits = f" (worlds limited to {s['max_rows']} rows, {s['max_row_length_m']} m rows)"
    faults = s.get("faults") or []
    injected = (
        f" Faults in every run (docs/faults.md): {', '.join(f'`{f}`' for f in faults)}."
        if faults
        else " No fault was injected."
    )
    lines = [
        f"# Field trial: profile `{s['profile']}`, seed {s['seed']}",
        "",
        f"Each algorithm drove at least {s['km_target']:g} km in worlds drawn by"
        f" `vinenav world generate --profile {s['profile']}` from seed {s['seed']} on{limits},"
        f" scenario `{s['scenario']}`. Every failed run is one intervention. MDBI is the mean"
        " distance between interventions in metres, with its 95 % exact Poisson (Garwood)"
        " interval; with no intervention it is at least the distance driven." + injected,
        "",
        "| algorithm | runs | km | success | interventions | MDBI (m) [95 %] | by reason |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for a in s["algorithms"]:
        lines.append(
            f"| {algorithm_label(a['algorithm'])} | {a['runs']} | {_fmt(a['km_autonomous'], 3)}"
            f" | {_fmt(100.0 * (a['success_rate'] or 0.0), 0)} % | {a['interventions']['total']}"
            f" | {_mdbi(a)} | {_reasons(a)} |"
        )
    lines += ["", "## By condition", ""]
    lines.append(
        "| algorithm | heading | curvature | faults | runs | km | interventions | MDBI (m) |"
    )
    lines.append("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for a in s["algorithms"]:
        for c in a["by_condition"]:
            lines.append(
                f"| {a['algorithm']} | {c['heading_bin']} | {c['curvature_bin']} | {c['faults']}"
                f" | {c['runs']} | {_fmt(c['km_autonomous'], 3)} | {c['interventions']['total']}"
                f" | {_mdbi(c)} |"
            )
    lines += ["", "## Where failures happen", "", f"![failure map]({MAP_FILE})", ""]
    lines += ["## Interventions", ""]
    lines.append("| algorithm | run | world | reason | place (x, y m; t s) | rows | figure |")
    lines.append("| --- | --- | --- | --- | --- | --- | --- |")
    for a in s["algorithms"]:
        for i in a["intervention_list"]:
            p = i["place"]
            place = "–" if p is None else f"{_fmt(p['x_m'], 1)}, {_fmt(p['y_m'], 1)}; "
            place += "" if p is None else _fmt(p["t_s"], 1)
            fig = f"[png]({i['figure']})" if i["figure"] else "–"
            lines.append(
                f"| {a['algorithm']} | {i['index']} | {i['world']} | {i['reason']} | {place}"
                f" | {i['rows_completed']}/{i['rows_target']} | {fig} |"
            )
    if not any(a["intervention_list"] for a in s["algorithms"]):
        lines.append("| – | – | – | none | – | – | – |")
    lines += ["", f"## The {len(worst)} worst runs", ""]
    for r in worst:
        m = r.metrics
        dev = (m.get("center_deviation_m") or {}).get("max")
        v = r.world.vineyard
        at = failure_place(r)
        where = "" if at is None else f" at ({_fmt(at['x_m'], 1)}, {_fmt(at['y_m'], 1)})"
        lines += [
            f"### {r.algorithm}, run {r.index} ({r.world.name}):"
            f" {'success' if r.success else m.get('failure_reason')}{where}",
            "",
            f"{v.rows} rows × {v.row_length_m} m, {v.row_spacing_m} m apart, heading"
            f" {v.heading_deg}°, curvature {v.curvature_1pm} 1/m, headland {v.headland_m} m,"
            f" missing plants {v.missing_plant_prob}, density {v.canopy_density},"
            f" {len(r.world.neighbours)} neighbours, {len(r.world.obstacles)} obstacles;"
            f" rows {m.get('rows_completed')}/{m.get('rows_target')}, {_fmt(r.km, 3)} km,"
            f" max centre deviation {_fmt(dev)} m.",
            "",
        ]
        png = r.run_dir / "trajectory.png"
        if png.is_file():
            lines += [f"![{r.algorithm} run {r.index}]({png.relative_to(root).as_posix()})", ""]
    return "\n".join(lines)


def build_trial_report(root: Path, *, config: TrialConfig | None = None) -> TrialFiles:
    """Regenerate a trial directory's summary, table, figure and report."""
    cfg = config or TrialConfig()
    manifest = read_manifest(root)
    runs = load_counted(root)
    summary = summarize_trial(runs, manifest, root, cfg)
    summary_path = atomic_write_json(root / SUMMARY_FILE, summary)
    rows = [
        run_row(
            r.metrics,
            r.world,
            r.run_dir.relative_to(root).as_posix(),
            profile=str(manifest["profile"]),
            index=r.index,
        )
        for r in runs
    ]
    runs_path = write_runs_table(root / RUNS_FILE, rows)
    figure = save_figure(failure_map(runs, list(manifest["algorithms"])), root / MAP_FILE)
    worst = worst_runs(runs, cfg.worst_runs)
    report = atomic_write_text(root / REPORT_FILE, render_markdown(summary, worst, root) + "\n")
    return TrialFiles(summary_path, runs_path, report, figure, summary)
