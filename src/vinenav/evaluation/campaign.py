"""Campaigns: every algorithm × scenario × seed × world, resumable.

The thesis' experiment (§4.2.2–4.4) is many repeated runs per algorithm and
scenario; a campaign runs them all and reduces them to ``summary.json``,
``report.md`` and the figures (:mod:`~vinenav.evaluation.report`)::

    DIR/campaign.json                       what was asked (informative)
    DIR/worlds/<world>.yaml                 a copy of every world run
    DIR/<world>/<algorithm>-<scenario>[+<faults>]-<seed>/
        metrics.json  trajectory.csv  trajectory.png  [bag/]   as ``vinenav run`` writes
    DIR/summary.json  DIR/report.md  DIR/figures/*.png

Layouts: each seed runs its own layout of the world — the world file's random
parts (jitter, canopy clumps, missing plants) drawn from layout seed
``world seed + run seed``, its parameters unchanged — so ten seeds are ten
vineyards; ``fixed_layout`` keeps the world file's own layout for every run.

Resumption: a run directory with a complete ``metrics.json`` is done and is
skipped; anything else in it (a run interrupted before its ``metrics.json``, which
every run writes last and with write-then-rename) is deleted and the run redone.
Every file is written to a temporary name and renamed, so Ctrl-C, a kill or a
crashed worker loses no finished run and leaves no truncated file. A run that
raises is a failed row, not a dead campaign (:mod:`~vinenav.evaluation.campaign_runs`);
``retry_failed`` redoes failed rows. Runs execute on an engine
(:mod:`~vinenav.evaluation.engine`): inline (``jobs`` 1), in local worker processes
(default), or on Dask distributed (``engine="dask"``, a local cluster or ``address``).

The per-run function is injectable (:class:`CampaignConfig` ``run_fn``): by
default :func:`run_one_mission` (``vinenav.mission`` + ``evaluation.output``);
it must be a module-level function so worker processes can unpickle it.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from vinenav.core.errors import VinenavError
from vinenav.evaluation.atomic import atomic_write_json, atomic_write_text
from vinenav.evaluation.campaign_progress import LineProgress, ProgressSink, RichProgress
from vinenav.evaluation.campaign_runs import (
    BAG_DIR,
    ERROR_FILE,
    RunFunction,
    RunOutcome,
    RunSpec,
    execute_run,
    failed_row,
    outcome_of,
    read_complete_metrics,
    run_one_mission,
)
from vinenav.evaluation.engine import ENGINES, EngineError, check_engine, run_specs
from vinenav.mission.spec import ALGORITHMS as KNOWN_ALGORITHMS
from vinenav.mission.spec import SCENARIOS as KNOWN_SCENARIOS
from vinenav.sim.faults import faults_tag, parse_faults
from vinenav.world import World, load_world

__all__ = [
    "ALGORITHMS",
    "BAG_DIR",
    "CAMPAIGN_FILE",
    "ENGINES",
    "ERROR_FILE",
    "KNOWN_ALGORITHMS",
    "KNOWN_SCENARIOS",
    "SCENARIOS",
    "CampaignConfig",
    "CampaignError",
    "CampaignResult",
    "LineProgress",
    "ProgressSink",
    "RichProgress",
    "RunFunction",
    "RunOutcome",
    "RunSpec",
    "execute_run",
    "failed_row",
    "plan_runs",
    "read_complete_metrics",
    "run_campaign",
    "run_one_mission",
]

#: The thesis' pair and scenarios (§4.2): a campaign's defaults (any of
#: ``KNOWN_ALGORITHMS`` / ``KNOWN_SCENARIOS``, mission.spec, may be asked for).
ALGORITHMS = ("gnss", "lidar")
SCENARIOS = ("standard", "misaligned", "teleop")
CAMPAIGN_FILE = "campaign.json"


class CampaignError(VinenavError):
    """A campaign that cannot start: bad algorithm, scenario, world or run count."""


@dataclass(frozen=True, slots=True)
class CampaignConfig:
    """A campaign: the combinations to run and how."""

    out_dir: Path
    algorithms: tuple[str, ...] = ALGORITHMS
    scenarios: tuple[str, ...] = SCENARIOS
    runs: int = 10
    seed_base: int = 0
    world_files: tuple[Path | None, ...] = (None,)
    """World YAML files; None = the built-in thesis world."""
    jobs: int = field(default_factory=lambda: os.cpu_count() or 1)
    """Worker processes of the local pool, or of the local Dask cluster."""
    engine: str = "local"
    """``local`` (a process pool) or ``dask`` (:mod:`~vinenav.evaluation.engine`)."""
    address: str | None = None
    """A Dask scheduler to submit to; None = start a local cluster (``engine`` dask)."""
    record: bool = False
    rows: int | None = None
    speed_mps: float | None = None
    retry_failed: bool = False
    fixed_layout: bool = False
    """Every run in the world file's own layout (default: a layout per seed)."""
    tree_file: Path | None = None
    """One main BT XML for every run (e.g. a variant of a packaged tree)."""
    faults: tuple[str, ...] = ()
    """Faults injected in every run (docs/faults.md); their run directories read
    ``<algorithm>-<scenario>+<faults>-<seed>``."""
    run_fn: RunFunction | None = None
    """Per-run function; None = :func:`run_one_mission`."""

    def validate(self) -> None:
        """Raise :class:`CampaignError` on an impossible campaign."""
        if self.runs < 1:
            raise CampaignError(f"--runs must be >= 1, got {self.runs}")
        try:
            check_engine(self.engine, self.address, self.jobs)
        except EngineError as err:
            raise CampaignError(str(err)) from err
        if self.seed_base < 0:
            raise CampaignError(f"--seed-base must be >= 0, got {self.seed_base}")
        for name, given, known in (
            ("algorithm", self.algorithms, KNOWN_ALGORITHMS),
            ("scenario", self.scenarios, KNOWN_SCENARIOS),
        ):
            if not given:
                raise CampaignError(f"no {name} given")
            bad = sorted(set(given) - set(known))
            if bad:
                raise CampaignError(f"unknown {name} {bad[0]!r}; choose from {', '.join(known)}")
        if not self.world_files:
            raise CampaignError("no world given")
        try:
            parse_faults(self.faults)
        except ValueError as err:
            raise CampaignError(f"--faults: {err}") from err
        if self.tree_file is not None:
            from vinenav.bt.errors import TreeError
            from vinenav.bt.loader import load_tree
            from vinenav.mission.nodes import mission_registry

            try:
                load_tree(Path(self.tree_file), mission_registry())
            except TreeError as err:
                raise CampaignError(f"--tree: {err}") from err


@dataclass(frozen=True, slots=True)
class CampaignResult:
    """Counts of a finished (or interrupted) campaign."""

    total: int
    skipped: int
    done: int
    failed: int
    outcomes: tuple[RunOutcome, ...]


# ---------------------------------------------------------------------- planning


def _world_entries(cfg: CampaignConfig) -> list[tuple[str, str | None, World]]:
    seen: dict[str, str | None] = {}
    out = []
    for path in cfg.world_files:
        world = load_world(path)
        file = None if path is None else str(Path(path).resolve())
        if world.name in seen and seen[world.name] != file:
            raise CampaignError(f"two worlds are named {world.name!r}; rename one (its 'name' key)")
        if world.name not in seen:
            seen[world.name] = file
            out.append((world.name, file, world))
    return out


def plan_runs(cfg: CampaignConfig) -> list[RunSpec]:
    """Every run of the campaign, in a stable order (world, algorithm, scenario, seed)."""
    specs = []
    for name, file, world in _world_entries(cfg):
        for algorithm in cfg.algorithms:
            for scenario in cfg.scenarios:
                for seed in range(cfg.seed_base, cfg.seed_base + cfg.runs):
                    tag = faults_tag(parse_faults(cfg.faults))
                    label = f"{scenario}+{tag}" if tag else scenario
                    run_dir = cfg.out_dir / name / f"{algorithm}-{label}-{seed}"
                    layout = None if cfg.fixed_layout else world.config.seed + seed
                    specs.append(
                        RunSpec(
                            algorithm,
                            scenario,
                            seed,
                            name,
                            file,
                            str(run_dir),
                            cfg.record,
                            cfg.rows,
                            cfg.speed_mps,
                            layout,
                            None if cfg.tree_file is None else str(Path(cfg.tree_file).resolve()),
                            parse_faults(cfg.faults),
                        )
                    )
    return specs


def _write_manifest(cfg: CampaignConfig, worlds: Sequence[tuple[str, str | None, World]]) -> None:
    for name, _file, world in worlds:
        text = yaml.safe_dump(world.config.model_dump(mode="json"), sort_keys=False)
        atomic_write_text(cfg.out_dir / "worlds" / f"{name}.yaml", text)
    atomic_write_json(
        cfg.out_dir / CAMPAIGN_FILE,
        {
            "algorithms": list(cfg.algorithms),
            "scenarios": list(cfg.scenarios),
            "runs": cfg.runs,
            "seed_base": cfg.seed_base,
            "worlds": {name: file for name, file, _w in worlds},
            "record": cfg.record,
            "rows": cfg.rows,
            "speed_mps": cfg.speed_mps,
            "fixed_layout": cfg.fixed_layout,
            "tree": None if cfg.tree_file is None else str(cfg.tree_file),
            "faults": list(parse_faults(cfg.faults)),
        },
    )


# ---------------------------------------------------------------------- running


@dataclass(slots=True)
class _Tally:
    outcomes: list[RunOutcome] = field(default_factory=list)
    failed: int = 0

    def add(self, outcome: RunOutcome, sink: ProgressSink) -> None:
        self.outcomes.append(outcome)
        if not outcome.success:
            self.failed += 1
        sink.advance(outcome, self.failed)


def _pending(
    cfg: CampaignConfig, specs: Sequence[RunSpec]
) -> tuple[list[RunSpec], list[RunOutcome]]:
    todo: list[RunSpec] = []
    done: list[RunOutcome] = []
    for spec in specs:
        metrics = read_complete_metrics(Path(spec.run_dir))
        if metrics is None or (cfg.retry_failed and metrics.get("success") is not True):
            todo.append(spec)
            continue
        done.append(outcome_of(spec.label, metrics, skipped=True))
    return todo, done


def run_campaign(cfg: CampaignConfig, *, progress: ProgressSink | None = None) -> CampaignResult:
    """Run every unfinished run of ``cfg``; returns the counts (the report is separate)."""
    cfg.validate()
    worlds = _world_entries(cfg)
    cfg.out_dir.mkdir(parents=True, exist_ok=True)
    _write_manifest(cfg, worlds)
    specs = plan_runs(cfg)
    todo, skipped = _pending(cfg, specs)
    sink = progress or ProgressSink()
    tally = _Tally()
    run_fn = cfg.run_fn or run_one_mission
    sink.start(len(specs), len(skipped))
    try:
        for done in run_specs(
            todo, engine=cfg.engine, address=cfg.address, jobs=cfg.jobs, run_fn=run_fn
        ):
            tally.add(done.outcome, sink)
    finally:
        sink.stop()
    outcomes = tuple(skipped) + tuple(tally.outcomes)
    return CampaignResult(
        total=len(specs),
        skipped=len(skipped),
        done=len(tally.outcomes),
        failed=sum(1 for o in outcomes if not o.success),
        outcomes=outcomes,
    )
