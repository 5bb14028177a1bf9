"""Campaign progress: a line per run for logs, a rich progress bar on a terminal."""

from __future__ import annotations

from typing import Any, TextIO

from vinenav.evaluation.campaign_runs import RunOutcome


class ProgressSink:
    """Where a campaign reports progress; the default reports nothing."""

    def start(self, total: int, skipped: int) -> None:
        """The campaign has ``total`` runs, of which ``skipped`` were already finished."""

    def advance(self, outcome: RunOutcome, failed_so_far: int) -> None:
        """One more run finished."""

    def stop(self) -> None:
        """The campaign ended (or was interrupted)."""


class LineProgress(ProgressSink):
    """One line per finished run on a text stream (logs, CI, no terminal)."""

    def __init__(self, stream: TextIO) -> None:
        self._stream = stream
        self._total = 0
        self._count = 0

    def start(self, total: int, skipped: int) -> None:
        self._total, self._count = total, skipped
        if skipped:
            print(f"campaign: {skipped} of {total} runs already finished", file=self._stream)

    def advance(self, outcome: RunOutcome, failed_so_far: int) -> None:
        self._count += 1
        mark = "ok" if outcome.success else f"FAILED ({outcome.failure_reason})"
        print(
            f"[{self._count}/{self._total}] {outcome.label} {mark} "
            f"(failed so far: {failed_so_far})",
            file=self._stream,
            flush=True,
        )


class RichProgress(ProgressSink):
    """A rich progress bar: done/total, failures so far, elapsed and ETA (wall time)."""

    def __init__(self, console: Any = None) -> None:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self._progress = Progress(
            TextColumn("campaign"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("failed: {task.fields[failed]}"),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            TextColumn("{task.fields[last]}"),
            console=console if console is not None else Console(stderr=True),
        )
        self._task: Any = None

    def start(self, total: int, skipped: int) -> None:
        self._progress.start()
        self._task = self._progress.add_task(
            "campaign", total=total, completed=skipped, failed=0, last=""
        )

    def advance(self, outcome: RunOutcome, failed_so_far: int) -> None:
        mark = "ok" if outcome.success else f"FAILED ({outcome.failure_reason})"
        self._progress.update(
            self._task, advance=1, failed=failed_so_far, last=f"{outcome.label} {mark}"
        )

    def stop(self) -> None:
        self._progress.stop()
