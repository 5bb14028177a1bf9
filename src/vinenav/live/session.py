"""``vinenav run --live``: one mission, served live while it runs.

:func:`run_live` starts the :class:`~vinenav.live.server.LiveServer`, then runs the
mission with an observer (:data:`vinenav.mission.runner.StackObserver`) that, once
the stack is wired,

- taps the bus (every published message, as :mod:`vinenav.io.recorder` does) and
  listens to TF, sending both to the server;
- adds two executor tasks after every other task of their instant: the true pose
  at ``ground_truth_rate_hz`` (``/ground_truth/odom``), and the pacer at
  ``pace_rate_hz``, which waits for the wall clock (:class:`~vinenav.live.pacing.Pacer`),
  sends the server time and re-sends the latched state to new subscribers.

Both tasks only read, and the stack never sees the wall clock: the run — every
tick, every message, ``metrics.json`` — is the one ``vinenav run`` gives, at any
pace and whatever the clients do (tests/live). After the end the server stays up
``linger_s``, or with ``hold`` until Ctrl-C (KeyboardInterrupt), still answering
new clients with the final state.
"""

from __future__ import annotations

import time

from foxglove.messages import LogLevel

from vinenav.core.clock import seconds_to_ns
from vinenav.live.config import LiveConfig
from vinenav.live.pacing import Pacer, Sleep, WallClock
from vinenav.live.server import LiveServer
from vinenav.mission.runner import MissionResult, ProgressCallback
from vinenav.mission.spec import MissionSpec
from vinenav.mission.stack import MissionStack

#: Wall seconds between two looks at new subscribers while holding after the end.
HOLD_POLL_S = 0.1
#: Executor priority of the live tasks: after the stack and the mission's probe (90).
LIVE_PRIORITY = 95


class _Observer:
    """Wires a :class:`LiveServer` to a mission's stack (see the module docstring)."""

    def __init__(self, server: LiveServer, pacer: Pacer, config: LiveConfig) -> None:
        self.server = server
        self.pacer = pacer
        self.config = config
        self.stack: MissionStack | None = None

    def __call__(self, stack: MissionStack) -> None:
        self.stack = stack
        server, clock, tf = self.server, stack.clock, stack.tf
        server.show_world(stack.world)
        server.know_tree(node.node_path for node in stack.tree.nodes)
        for transform in tf.transforms():  # set before the run (static ones)
            server.publish_tf(transform, tf.is_static(transform.child_frame_id))
        stack.bus.tap(lambda topic, msg: server.publish(topic, msg, clock.now_ns))
        tf.listen(server.publish_tf)
        sim = stack.sim
        stack.executor.add_task(
            "live.ground_truth",
            self.config.ground_truth_rate_hz,
            lambda now_s: server.publish_ground_truth(now_s, sim.ground_truth),
            priority=LIVE_PRIORITY,
        )
        stack.executor.add_task(
            "live.pace", self.config.pace_rate_hz, self._pace, priority=LIVE_PRIORITY
        )
        server.log(f"{stack.spec.label}: started", t_s=clock.now_s)

    def _pace(self, now_s: float) -> None:
        self.pacer.wait_until(now_s)
        self.server.broadcast_time(seconds_to_ns(now_s))
        self.server.service()


class LiveSession:
    """A live server around one mission: start, :meth:`run`, :meth:`finish`, close.

    Usage (``vinenav run --live``)::

        with LiveSession(spec, config) as live:      # serving from here (LiveError if not)
            result = live.run(progress=line)         # the mission, paced
            write_run(result, out_dir)               # files first
            live.finish(hold=True)                   # until Ctrl-C (else linger_s)

    Raises :class:`~vinenav.live.server.LiveError` when the address cannot be served,
    before the mission starts. The wall clock and sleep are injected (tests).
    """

    def __init__(
        self,
        spec: MissionSpec,
        config: LiveConfig,
        *,
        wall_clock: WallClock = time.monotonic,
        sleep: Sleep = time.sleep,
    ) -> None:
        self.spec = spec
        self.config = config
        self._sleep = sleep
        self.server = LiveServer(config, name=f"vinenav {spec.label}")
        self.pacer = Pacer(
            config.pace, wall_clock=wall_clock, sleep=sleep, max_lag_s=config.max_lag_s
        )

    def run(
        self, *, progress: ProgressCallback | None = None, profile: bool = False
    ) -> MissionResult:
        """Run the mission served live; the result is the one ``vinenav run`` gives."""
        from vinenav.evaluation.output import run_timed

        observer = _Observer(self.server, self.pacer, self.config)
        result = run_timed(self.spec, progress=progress, profile=profile, observer=observer)
        record = result.record
        self.server.log(
            f"{self.spec.label}: ended by {record.ended_by.value}"
            + (f": {record.error}" if record.error else ""),
            t_s=record.mission_time_s,
            level=LogLevel.Info if record.error is None else LogLevel.Error,
        )
        self.server.service()
        return result

    def finish(self, *, hold: bool = False) -> None:
        """Keep serving ``linger_s``, or with ``hold`` until Ctrl-C (new clients included)."""
        if not hold:
            self._sleep(self.config.linger_s)
            self.server.service()
            return
        try:
            while True:
                self.server.service()
                self._sleep(HOLD_POLL_S)
        except KeyboardInterrupt:
            return

    def close(self) -> None:
        """Stop the server."""
        self.server.close()

    def __enter__(self) -> LiveSession:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
