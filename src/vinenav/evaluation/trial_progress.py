"""Trial progress: km done of km asked, interventions so far, ETA (wall time).

The trial calls :meth:`TrialProgress.run_done` for every finished run, those a
resume found on disk included. Distance counts towards each algorithm's target
up to that target (a run beyond an algorithm's prefix adds nothing); the
interventions are those of every finished run, so the final count may exceed the
summary's when a run beyond a prefix failed.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, TextIO


class TrialProgress:
    """Tracks km and interventions per algorithm; subclasses show them."""

    def __init__(self, algorithms: Sequence[str], km: float) -> None:
        self.km_target = km
        self.km_done = dict.fromkeys(algorithms, 0.0)
        self.interventions = 0
        self.runs = 0

    @property
    def total_km(self) -> float:
        """km asked for, over every algorithm."""
        return self.km_target * len(self.km_done)

    @property
    def done_km(self) -> float:
        """km driven towards the targets (each algorithm capped at its target)."""
        return sum(min(v, self.km_target) for v in self.km_done.values())

    def run_done(self, algorithm: str, index: int, metrics: Mapping[str, Any]) -> None:
        """One finished run (``metrics.json``)."""
        path = metrics.get("path_length_m")
        self.km_done[algorithm] += float(path) / 1000.0 if isinstance(path, int | float) else 0.0
        self.runs += 1
        failed = metrics.get("success") is not True
        self.interventions += int(failed)
        reason = metrics.get("failure_reason") if failed else "ok"
        self.show(f"{algorithm} run {index}: {reason}")

    def show(self, last: str) -> None:
        """Display the state after a run."""

    def start(self) -> None:
        """The trial starts (after a resume's scan)."""

    def stop(self) -> None:
        """The trial ended (or was interrupted)."""


class LineTrialProgress(TrialProgress):
    """One line per finished run (logs, CI, no terminal)."""

    def __init__(self, algorithms: Sequence[str], km: float, stream: TextIO) -> None:
        super().__init__(algorithms, km)
        self._stream = stream

    def show(self, last: str) -> None:
        print(
            f"[{self.done_km:.3f}/{self.total_km:.3f} km] {last} "
            f"(interventions so far: {self.interventions})",
            file=self._stream,
            flush=True,
        )


class RichTrialProgress(TrialProgress):
    """A rich progress bar over km: done/total, interventions, elapsed and ETA."""

    def __init__(self, algorithms: Sequence[str], km: float, console: Any = None) -> None:
        super().__init__(algorithms, km)
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self._progress = Progress(
            TextColumn("trial"),
            BarColumn(),
            TextColumn("{task.completed:.2f}/{task.total:.2f} km"),
            TextColumn("interventions: {task.fields[interventions]}"),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            TextColumn("{task.fields[last]}"),
            console=console if console is not None else Console(stderr=True),
        )
        self._task: Any = None

    def start(self) -> None:
        self._progress.start()
        self._task = self._progress.add_task(
            "trial", total=self.total_km, interventions=self.interventions, last=""
        )
        self._progress.update(self._task, completed=self.done_km)

    def show(self, last: str) -> None:
        if self._task is None:
            return  # a resume's scan, before the bar starts
        self._progress.update(
            self._task, completed=self.done_km, interventions=self.interventions, last=last
        )

    def stop(self) -> None:
        self._progress.stop()
