"""The live view (issue 15): pacing against the wall clock, and what clients cost.

1. ``--pace X`` takes sim/X of wall time (target: within 20 %): the tiny world
   (1 row of 8 m, 17 s of sim time) at pace 5 and 2, timed on the real clock. (A pace
   above the machine's own real-time factor cannot be met: pacing only waits.)
2. A client that subscribes to every channel and then stops reading must not slow
   the run by more than 10 % (target) against a live run whose client reads; both
   at ``--pace max`` on the thesis mission (lidar, seed 0), with a plain
   ``vinenav run`` and a live run without clients for scale. Best of ``REPEAT``,
   the variants taking turns (a slow spell of a shared machine hits all of them).
   The clients are threads of this process (the sync ``websockets`` client): a
   reading client costs GIL time a real Foxglove app in its own process would not.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect
from websockets.typing import Subprotocol

from benchmarks.timing import report
from vinenav.evaluation.output import run_timed
from vinenav.live.config import LiveConfig
from vinenav.live.session import LiveSession
from vinenav.mission.spec import MissionSpec

REPEAT = 3
TINY = Path(__file__).resolve().parents[1] / "tests" / "live" / "data" / "tiny.yaml"
SUBPROTOCOLS = [Subprotocol("foxglove.sdk.v1"), Subprotocol("foxglove.websocket.v1")]


def _client(url: str, *, read: bool) -> Callable[[], None]:
    """Connect, subscribe to every channel; read (and drop) or stall. Returns close()."""
    import json

    cm = connect(url, subprotocols=SUBPROTOCOLS, compression=None, max_size=None, max_queue=1)
    ws = cm.__enter__()
    channels: list[dict[str, Any]] = []
    while not channels:
        frame = ws.recv(timeout=10)
        if isinstance(frame, str) and json.loads(frame)["op"] == "advertise":
            channels = json.loads(frame)["channels"]
    subs = [{"id": i, "channelId": c["id"]} for i, c in enumerate(channels)]
    ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    def drain() -> None:
        try:
            while True:
                ws.recv()
        except ConnectionClosed:
            return

    if read:
        threading.Thread(target=drain, daemon=True).start()
    return lambda: cm.__exit__(None, None, None)


def _live_run(spec: MissionSpec, config: LiveConfig, client: str | None) -> float:
    """Wall time (s) of one live run (the mission only, not the linger)."""
    with LiveSession(spec, config) as session:
        close = None
        if client is not None:
            close = _client(session.server.url, read=client == "reading")
            deadline = time.monotonic() + 10
            while session.server.subscriptions < 10 and time.monotonic() < deadline:
                time.sleep(0.01)
        t0 = time.perf_counter()
        session.run()
        wall_s = time.perf_counter() - t0
        if close is not None:
            close()
    return wall_s


def main() -> None:
    """Print the pacing accuracy and the client costs."""
    print(f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)")
    tiny = MissionSpec(world_file=str(TINY))
    tiny_sim_s = run_timed(tiny).record.mission_time_s
    for pace in (5.0, 2.0):
        wall_s = _live_run(tiny, LiveConfig(port=0, pace=pace, linger_s=0.0), None)
        name, sim_s = f"live tiny --pace {pace:g}", tiny_sim_s
        report(f"{name}: sim time", sim_s, "s", "n/a")
        report(f"{name}: wall time / (sim time / pace)", wall_s / (sim_s / pace), "", "0.8-1.2")
    spec = MissionSpec()
    fast = LiveConfig(port=0, pace=None, linger_s=0.0)
    variants: dict[str, Callable[[], float]] = {
        "plain vinenav run": lambda: run_timed(spec).record.wall_time_s,
        "live, no client": lambda: _live_run(spec, fast, None),
        "live, reading client": lambda: _live_run(spec, fast, "reading"),
        "live, stalled client": lambda: _live_run(spec, fast, "stalled"),
    }
    best = dict.fromkeys(variants, float("inf"))
    for _ in range(REPEAT):
        for name, run in variants.items():
            best[name] = min(best[name], run())
    sim_s = run_timed(spec).record.mission_time_s
    for name, wall_s in best.items():
        report(f"thesis mission --pace max, {name}: real-time factor", sim_s / wall_s, "x", "n/a")
    slowdown = best["live, stalled client"] / best["live, reading client"] - 1.0
    report("stalled vs reading client: slowdown", 100.0 * slowdown, "%", "<= 10")
    print(f"(load average {os.getloadavg()[0]:.1f} at the end)")


if __name__ == "__main__":
    main()
