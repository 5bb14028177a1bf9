"""Small timing helper shared by the benchmarks (wall clock is fine here, not in the stack)."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable


def median_s(func: Callable[[], object], *, repeat: int = 200, warmup: int = 10) -> float:
    """Median wall time (s) of ``func()`` over ``repeat`` calls after ``warmup`` calls."""
    for _ in range(warmup):
        func()
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        func()
        samples.append(time.perf_counter() - t0)
    return statistics.median(samples)


def report(name: str, value: float, unit: str, target: str) -> None:
    """Print one benchmark line: name, value, unit and the target it is held to."""
    print(f"{name:<55} {value:>10.3f} {unit:<6} (target {target})")
