"""Field trials: random vineyards until every algorithm has driven K km (``vinenav trial``).

Field robots are judged by the distance they drive between interventions. A trial
draws worlds with the generator (:mod:`vinenav.world.generator`) and runs the
mission in them until each algorithm has driven the asked distance; every failed
run is one intervention (:mod:`~vinenav.evaluation.trial_summary`)::

    DIR/trial.json                          what was asked (a resume checks it)
    DIR/worlds/<profile>-<seed>.yaml        the drawn worlds (ordinary world files)
    DIR/runs/<profile>-<seed>/<algorithm>/  metrics.json, trajectory.csv, trajectory.png
    DIR/summary.json  DIR/runs.parquet  DIR/report.md  DIR/figures/

**The runs counted do not depend on timing.** Run ``i`` of every algorithm drives
world ``i`` (generator seed ``seed + i``, run seed ``seed + i``: the algorithms
meet the same vineyards). An algorithm's trial is the shortest prefix
``0 … n−1`` of its sequence whose true path adds up to K km (:func:`select_prefix`).
Each run is a pure function of its spec, so however many workers ran, in whatever
order they finished, however often the trial was killed and resumed, the prefix
and therefore ``summary.json`` are the same. Workers are fed the lowest missing
index of the algorithm furthest behind while the finished runs plus the nominal
length of the runs in flight fall short of K; a run beyond the prefix may have
been started, and is simply not counted.

**Faults** (``--faults``): every run of the trial gets the same fault kinds; where
and how strong each event is, row by row, is drawn from the run's seed
(docs/faults.md), so the algorithms meet the same events in the same world.

**Resuming**: a run directory with a complete ``metrics.json`` is done (every file
is written then renamed, ``metrics.json`` last); anything else is redone. A
trial directory remembers its profile, seed, algorithms, faults and world limits
and refuses another; the distance may grow (the sequence goes on).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vinenav.core.errors import VinenavError
from vinenav.evaluation.atomic import atomic_write_json, atomic_write_text
from vinenav.evaluation.campaign_runs import (
    RunOutcome,
    RunSpec,
    mission_spec,
    read_complete_metrics,
)
from vinenav.evaluation.engine import EngineError, check_engine
from vinenav.evaluation.trial_config import TrialConfig
from vinenav.evaluation.trial_engine import stream_on
from vinenav.io.config import load_yaml
from vinenav.mission.spec import ALGORITHMS as KNOWN_ALGORITHMS
from vinenav.sim.faults import parse_faults
from vinenav.world.config import WorldConfig
from vinenav.world.generator import generate_world, world_yaml
from vinenav.world.generator_config import PROFILES

TRIAL_FILE = "trial.json"
RUNS_DIR = "runs"
WORLDS_DIR = "worlds"
#: trial.json keys that identify a trial (a resume must match them; km may grow).
IDENTITY = ("profile", "seed", "algorithms", "scenario", "max_rows", "max_row_length_m", "faults")
#: Keys a trial.json written before they existed lacks, and what that meant.
_IDENTITY_DEFAULTS: dict[str, Any] = {"faults": []}


class TrialError(VinenavError):
    """A trial that cannot start: bad profile, algorithm, distance, or another trial's DIR."""


@dataclass(frozen=True, slots=True)
class TrialRunSpec(RunSpec):
    """A campaign run with the trial's sim-time budget and its place in the sequence."""

    timeout_s: float | None = None
    index: int = 0


def run_trial_mission(spec: RunSpec) -> Mapping[str, Any]:
    """The trial's per-run function: the mission under the trial's budget, as a run writes it."""
    from vinenav.evaluation.output import run_timed, write_run

    mission = mission_spec(spec)
    if isinstance(spec, TrialRunSpec) and spec.timeout_s is not None:
        mission = mission.model_copy(update={"timeout_s": spec.timeout_s})
    return write_run(run_timed(mission), Path(spec.run_dir))


@dataclass(frozen=True, slots=True)
class TrialSpec:
    """What a trial is asked to do (``vinenav trial`` options)."""

    out_dir: Path
    profile: str = "typical"
    km: float = 5.0
    algorithms: tuple[str, ...] = ("gnss", "lidar", "hybrid")
    seed: int = 0
    jobs: int = 1
    max_rows: int | None = None
    max_row_length_m: float | None = None
    faults: tuple[str, ...] = ()
    """Fault kinds injected in every run (``MissionSpec.faults``, docs/faults.md)."""
    config: TrialConfig = field(default_factory=TrialConfig)
    engine: str = "local"
    """``local`` (process pool) or ``dask`` (:mod:`~vinenav.evaluation.trial_dask`)."""
    address: str | None = None
    """A Dask scheduler (``tcp://host:8786``); None with ``dask``: a local cluster."""
    run_fn: Callable[[RunSpec], Mapping[str, Any]] | None = None
    """Per-run function (module level); None = :func:`run_trial_mission`."""

    def __post_init__(self) -> None:
        # One spelling of a fault set (``all`` expanded, the catalogue's order), so that
        # trial.json, the report and the runs name the same faults.
        try:
            object.__setattr__(self, "faults", parse_faults(self.faults))
        except ValueError as err:
            raise TrialError(f"--faults: {err}") from err

    def identity(self) -> dict[str, Any]:
        """The trial.json entries a resume must match."""
        return {
            "profile": self.profile,
            "seed": self.seed,
            "algorithms": list(self.algorithms),
            "scenario": self.config.scenario,
            "max_rows": self.max_rows,
            "max_row_length_m": self.max_row_length_m,
            "faults": list(self.faults),
        }

    def validate(self) -> None:
        """Raise :class:`TrialError` on an impossible trial."""
        if self.profile not in PROFILES:
            raise TrialError(f"unknown profile {self.profile!r}; choose from {', '.join(PROFILES)}")
        if not self.km > 0.0 or not math.isfinite(self.km):
            raise TrialError(f"--km must be > 0, got {self.km}")
        if self.jobs < 1:
            raise TrialError(f"--jobs must be >= 1, got {self.jobs}")
        try:
            check_engine(self.engine, self.address, self.jobs)
        except EngineError as err:
            raise TrialError(str(err)) from err
        if self.seed < 0:
            raise TrialError(f"--seed must be >= 0, got {self.seed}")
        if not self.algorithms:
            raise TrialError("no algorithm given")
        bad = sorted(set(self.algorithms) - set(KNOWN_ALGORITHMS))
        if bad:
            raise TrialError(
                f"unknown algorithm {bad[0]!r}; choose from {', '.join(KNOWN_ALGORITHMS)}"
            )
        if len(set(self.algorithms)) != len(self.algorithms):
            raise TrialError("an algorithm is given twice")
        if self.max_rows is not None and self.max_rows < 1:
            raise TrialError(f"--max-rows must be >= 1, got {self.max_rows}")
        if self.max_row_length_m is not None and not 1.0 <= self.max_row_length_m <= 2000.0:
            raise TrialError(
                f"--max-row-length must be in [1, 2000] m, got {self.max_row_length_m}"
            )


def world_of(spec: TrialSpec, index: int) -> WorldConfig:
    """World ``index`` of the trial's sequence (generator seed ``seed + index``)."""
    return generate_world(
        spec.profile,
        spec.seed + index,
        max_rows=spec.max_rows,
        max_row_length_m=spec.max_row_length_m,
    )


def nominal_path_m(world: WorldConfig) -> float:
    """Length (m) of the world's mission driven perfectly: every row and a U-turn between."""
    v = world.vineyard
    rows_m = sum(
        v.row_length_m * (1.0 - v.curvature_1pm * k * v.row_spacing_m) for k in range(v.rows)
    )
    return rows_m + (v.rows - 1) * (math.pi * v.row_spacing_m / 2.0 + 2.0)


def run_dir(root: Path, world_name: str, algorithm: str) -> Path:
    """Where run (world, algorithm) of a trial lives."""
    return root / RUNS_DIR / world_name / algorithm


def select_prefix(km_of: Sequence[float | None], km: float, max_runs: int) -> int | None:
    """Length n of the shortest complete prefix driving ≥ ``km``; None while undecided.

    ``km_of[i]`` is run i's distance (None: not finished). A prefix of ``max_runs``
    runs ends the sequence whatever it drove.
    """
    total = 0.0
    for i, value in enumerate(km_of[:max_runs]):
        if value is None:
            return None
        total += value
        if total >= km:
            return i + 1
    return max_runs if len(km_of) >= max_runs else None


def _km(metrics: Mapping[str, Any]) -> float:
    path = metrics.get("path_length_m")
    return float(path) / 1000.0 if isinstance(path, int | float) else 0.0


class _Scheduler:
    """The trial's :class:`~vinenav.evaluation.trial_engine.RunSource` (module docstring)."""

    def __init__(self, spec: TrialSpec, on_done: Callable[[str, int, Mapping[str, Any]], None]):
        self.spec = spec
        self.root = spec.out_dir
        self.done: dict[str, dict[int, float]] = {a: {} for a in spec.algorithms}
        self.flying: dict[str, dict[int, float]] = {a: {} for a in spec.algorithms}
        self._worlds: dict[int, tuple[WorldConfig, Path]] = {}
        self._on_done = on_done

    def world(self, index: int) -> tuple[WorldConfig, Path]:
        """World ``index`` and its file (written on first use)."""
        if index not in self._worlds:
            config = world_of(self.spec, index)
            path = self.root / WORLDS_DIR / f"{config.name}.yaml"
            text = world_yaml(config, header=f"trial world {index}: profile {self.spec.profile}")
            if not path.is_file() or path.read_text(encoding="utf-8") != text:
                atomic_write_text(path, text)
            self._worlds[index] = (config, path)
        return self._worlds[index]

    def spec_of(self, algorithm: str, index: int) -> TrialRunSpec:
        """The run (algorithm, index) of the trial."""
        config, path = self.world(index)
        budget = self.spec.config.timeout_base_s + self.spec.config.timeout_s_per_m * (
            nominal_path_m(config)
        )
        return TrialRunSpec(
            algorithm=algorithm,
            scenario=self.spec.config.scenario,
            seed=self.spec.seed + index,
            world_name=config.name,
            world_file=str(path.resolve()),
            run_dir=str(run_dir(self.root, config.name, algorithm)),
            timeout_s=round(budget, 1),
            index=index,
            faults=self.spec.faults,
        )

    def scan(self) -> None:
        """Pick up the runs a killed trial finished (resume), whatever their order."""
        runs = self.root / RUNS_DIR
        prefix = f"{self.spec.profile}-"
        names = sorted(p.name for p in runs.iterdir()) if runs.is_dir() else []
        for name in names:
            tail = name.removeprefix(prefix)
            if not name.startswith(prefix) or not tail.isdigit():
                continue
            index = int(tail) - self.spec.seed
            if not 0 <= index < self.spec.config.max_runs:
                continue
            for algorithm in self.spec.algorithms:
                metrics = read_complete_metrics(run_dir(self.root, name, algorithm))
                if metrics is not None:
                    self.done[algorithm][index] = _km(metrics)
                    self._on_done(algorithm, index, metrics)

    def _walk(self, algorithm: str) -> tuple[int | None, bool]:
        """(next index to start or None, decided) for ``algorithm``."""
        done, flying = self.done[algorithm], self.flying[algorithm]
        total, decided = 0.0, True
        for index in range(self.spec.config.max_runs):
            if index in done:
                total += done[index]
            elif index in flying:
                total += flying[index]
                decided = False
            else:
                return index, False
            if total >= self.spec.km:
                return None, decided
        return None, decided

    def next_spec(self) -> RunSpec | None:
        best: tuple[int, int, str] | None = None
        for rank, algorithm in enumerate(self.spec.algorithms):
            index, _decided = self._walk(algorithm)
            if index is not None and (best is None or (index, rank) < best[:2]):
                best = (index, rank, algorithm)
        if best is None:
            return None
        index, _rank, algorithm = best
        config, _path = self.world(index)
        self.flying[algorithm][index] = nominal_path_m(config) / 1000.0
        return self.spec_of(algorithm, index)

    def finished(self) -> bool:
        return all(self._walk(a) == (None, True) for a in self.spec.algorithms)

    def add(self, run: RunSpec, outcome: RunOutcome) -> None:
        """A run finished (its ``metrics.json`` is complete)."""
        assert isinstance(run, TrialRunSpec)
        self.flying[run.algorithm].pop(run.index, None)
        metrics = read_complete_metrics(Path(run.run_dir)) or {}
        self.done[run.algorithm][run.index] = _km(metrics)
        self._on_done(run.algorithm, run.index, metrics)


def _check_manifest(spec: TrialSpec) -> None:
    path = spec.out_dir / TRIAL_FILE
    if path.is_file():
        old = load_yaml(path)
        if isinstance(old, dict):
            for key in IDENTITY:
                have = old.get(key, _IDENTITY_DEFAULTS.get(key))
                if have != spec.identity()[key]:
                    raise TrialError(
                        f"{spec.out_dir} holds a trial with {key} = {have!r}, not"
                        f" {spec.identity()[key]!r}: use another --out, or --resume"
                    )
    atomic_write_json(path, {**spec.identity(), "km": spec.km})


def read_manifest(out_dir: Path) -> dict[str, Any]:
    """The trial.json of a trial directory (``--resume``)."""
    path = out_dir / TRIAL_FILE
    if not path.is_file():
        raise TrialError(f"{out_dir}: no {TRIAL_FILE}, not a trial directory")
    data = load_yaml(path)
    if not isinstance(data, dict):
        raise TrialError(f"{path}: not a trial manifest")
    data = {**_IDENTITY_DEFAULTS, **data}
    if any(k not in data for k in (*IDENTITY, "km")):
        raise TrialError(f"{path}: not a trial manifest")
    return data


ProgressHook = Callable[[str, int, Mapping[str, Any]], None]


def run_trial(
    spec: TrialSpec,
    *,
    on_run: ProgressHook | None = None,
    on_start: Callable[[], None] | None = None,
) -> dict[str, list[int]]:
    """Run the trial (resuming a killed one); returns each algorithm's counted indices.

    ``on_run`` hears of every finished run (a resume's found ones first), ``on_start``
    when the runs start.
    """
    spec.validate()
    spec.out_dir.mkdir(parents=True, exist_ok=True)
    _check_manifest(spec)
    scheduler = _Scheduler(spec, on_run or (lambda _a, _i, _m: None))
    scheduler.scan()
    if on_start is not None:
        on_start()
    run_fn = spec.run_fn or run_trial_mission
    stream_on(spec.engine, spec.address, run_fn, scheduler, spec.jobs, scheduler.add)
    if not scheduler.finished():
        raise TrialError("the engine stopped before the trial was complete")
    return counted_runs(spec.out_dir)


def counted_runs(out_dir: Path, *, km: float | None = None) -> dict[str, list[int]]:
    """Each algorithm's counted prefix of a trial directory (from its run directories)."""
    manifest = read_manifest(out_dir)
    spec = spec_from_manifest(out_dir, manifest)
    target = float(manifest["km"]) if km is None else km
    out: dict[str, list[int]] = {}
    for algorithm in spec.algorithms:
        km_of: list[float | None] = []
        n: int | None = None
        while n is None:
            config = world_of(spec, len(km_of))
            metrics = read_complete_metrics(run_dir(out_dir, config.name, algorithm))
            km_of.append(None if metrics is None else _km(metrics))
            n = select_prefix(km_of, target, spec.config.max_runs)
            if metrics is None:
                raise TrialError(f"{out_dir}: {algorithm} run {len(km_of) - 1} is not finished")
        out[algorithm] = list(range(n))
    return out


def spec_from_manifest(out_dir: Path, manifest: Mapping[str, Any], **kw: Any) -> TrialSpec:
    """The :class:`TrialSpec` a trial.json describes (``kw`` overrides, e.g. jobs)."""
    base: dict[str, Any] = {
        "out_dir": out_dir,
        "profile": str(manifest["profile"]),
        "km": float(manifest["km"]),
        "algorithms": tuple(manifest["algorithms"]),
        "seed": int(manifest["seed"]),
        "max_rows": manifest["max_rows"],
        "max_row_length_m": manifest["max_row_length_m"],
        "faults": tuple(str(f) for f in manifest.get("faults", ())),
        "config": TrialConfig.model_validate({"scenario": manifest["scenario"]}),
    }
    base.update(kw)
    return TrialSpec(**base)
