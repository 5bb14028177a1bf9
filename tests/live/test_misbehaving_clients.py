"""Clients that stop reading or vanish never change the run (issue 15, item 4).

One client subscribes to every channel and never reads again (its socket fills,
the server drops its oldest messages); another subscribes and disconnects during
the run. The mission, run as fast as possible and recorded, still gives the plain
run's metrics.json; the bag it leaves is the replay tests' input.
"""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

import pytest

from tests.live.client import FoxgloveClient
from tests.live.conftest import run_metrics, tiny_spec, wait_for
from vinenav.live.config import LiveConfig
from vinenav.live.session import LiveSession


@pytest.fixture(scope="module")
def misbehaved(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    out = tmp_path_factory.mktemp("misbehaved")
    spec = tiny_spec(record_dir=str(out / "bag"))
    config = LiveConfig(port=0, pace=None, client_backlog_messages=16, linger_s=0.0)
    with LiveSession(spec, config) as session:
        stalled = FoxgloveClient(session.server.url)
        stalled.open(max_queue=1)
        stalled.subscribe()  # every channel, then never reads again
        vanishing = FoxgloveClient(session.server.url)
        vanishing.open()
        vanishing.subscribe()
        n = len(stalled.channels)
        wait_for(lambda: session.server.subscriptions >= 2 * n)
        timer = threading.Timer(0.5, vanishing.close)  # goes away mid-run
        timer.start()
        result = session.run()
        session.finish()
        timer.join()
    stalled.close()
    return {"result": result, "metrics": run_metrics(result, out / "run"), "out": out}


def test_a_stalled_and_a_vanished_client_leave_metrics_unchanged(
    misbehaved: dict[str, Any], reference_metrics: dict[str, Any]
) -> None:
    assert misbehaved["result"].record.error is None
    assert misbehaved["metrics"] == reference_metrics


def test_the_recorded_bag_is_complete(misbehaved: dict[str, Any]) -> None:
    assert (Path(misbehaved["out"]) / "bag" / "metadata.yaml").is_file()
