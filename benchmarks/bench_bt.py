"""Behavior-tree engine speed (issue 3): µs per tick of a 40-node tree, and of the NavBT.

* steady RUNNING: a 40-node NavBT-like tree whose active branch is RUNNING; each
  tick re-enters the pipeline, the rate-limited planner branch waits, the follower
  runs (the per-tick cost of a mission BT). Target ≤ 100 µs.
* all nodes ticked: a 40-node Parallel of reactive sequences, every node ticked and
  the conditions reset on every tick (the worst case).
* NavBT: the navigation package's ``nav_through_poses.xml`` with its real ports and
  bindings, its leaves replaced by stand-ins that return at once (engine cost only;
  ``bench_navigation`` times the real tick with the controller).
"""

from __future__ import annotations

from benchmarks.timing import median_s, report
from vinenav.bt import (
    BtContext,
    BtNode,
    BtTree,
    NodeKind,
    NodeRegistry,
    Status,
    default_registry,
    load_tree,
)
from vinenav.core.clock import Clock
from vinenav.mission.nodes import mission_registry, packaged_trees

TARGET_US = 100.0


class KeepRunning(BtNode):
    """A leaf that is always RUNNING."""

    def update(self) -> Status:
        return Status.RUNNING


def _document(body: str) -> str:
    return f'<root BTCPP_format="4"><BehaviorTree ID="Bench">{body}</BehaviorTree></root>'


STEADY = _document(
    '<RecoveryNode number_of_retries="6">'
    "<PipelineSequence>"
    + "<AlwaysSuccess/>"
    * 2
    + '<RateController hz="0.01"><RecoveryNode number_of_retries="1">'
    "<ReactiveSequence>" + "<AlwaysSuccess/>" * 7 + "</ReactiveSequence>"
    "<AlwaysSuccess/></RecoveryNode></RateController>"
    '<RecoveryNode number_of_retries="1">'
    "<ReactiveSequence>" + "<Inverter><AlwaysFailure/></Inverter>" * 3 + "<KeepRunning/>"
    "</ReactiveSequence><AlwaysSuccess/></RecoveryNode>"
    "</PipelineSequence>"
    "<ReactiveFallback><AlwaysFailure/><RoundRobin>"
    + "<Sequence><AlwaysSuccess/><AlwaysSuccess/></Sequence>" * 3
    + "<AlwaysSuccess/>" * 3
    + "</RoundRobin></ReactiveFallback>"
    "</RecoveryNode>"
)

ALL_TICKED = _document(
    "<Parallel>"
    + "<ReactiveSequence><AlwaysSuccess/><KeepRunning/></ReactiveSequence>" * 13
    + "</Parallel>"
)


def _registry() -> NodeRegistry:
    registry = default_registry()
    registry.register(KeepRunning)
    return registry


def _per_tick_us(tree: BtTree) -> float:
    clock = Clock()
    tree.setup(BtContext(clock=clock))

    def tick() -> None:
        clock.advance(0.05)
        if tree.tick() is not Status.RUNNING:
            raise RuntimeError("benchmark tree left RUNNING")

    return median_s(tick, repeat=2000, warmup=50) * 1e6


def _standin(real: type[BtNode], node_id: str, status: Status) -> type[BtNode]:
    """A class with ``real``'s ports and kind whose update returns ``status``."""

    def update(self: BtNode) -> Status:
        return status

    attrs: dict[str, object] = {
        "PORTS": real.PORTS,
        "KIND": real.KIND,
        "NODE_ID": node_id,
        "update": update,
        "__doc__": f"Stand-in for {node_id}.",
    }
    return type(f"Bench{node_id}", (BtNode,), attrs)


def _navbt_us() -> float | None:
    path = packaged_trees().get("nav_through_poses")
    if path is None:
        return None
    real = mission_registry()
    builtin = set(default_registry().ids())
    registry: NodeRegistry = default_registry()
    running = {"FollowPath"}
    failing = {"GoalUpdated", "IsStuck"}
    for node_id in real.ids():
        if node_id in builtin:
            continue
        cls = real.get(node_id)
        assert cls is not None
        if cls.KIND in (NodeKind.CONTROL, NodeKind.DECORATOR):
            registry.register(cls)
            continue
        status = Status.RUNNING if node_id in running else Status.SUCCESS
        if node_id in failing:
            status = Status.FAILURE
        registry.register(_standin(cls, node_id, status))
    for value_type, convert in real.converters.items():
        registry.register_converter(value_type, convert)
    tree = load_tree(path, registry)
    return _per_tick_us(tree)


def main() -> None:
    """Print the BT timings with their targets."""
    registry = _registry()
    steady = load_tree(STEADY, registry)
    ticked = load_tree(ALL_TICKED, registry)
    for tree in (steady, ticked):
        if len(tree.nodes) != 40:
            raise RuntimeError(f"benchmark tree has {len(tree.nodes)} nodes, not 40")
    report(
        "BT: 40 nodes, steady RUNNING (median per tick)", _per_tick_us(steady), "µs", "<= 100 µs"
    )
    report(
        "BT: 40 nodes, all ticked every tick (median per tick)", _per_tick_us(ticked), "µs", "info"
    )
    navbt = _navbt_us()
    if navbt is None:
        print("BT: NavBT not packaged yet; skipped")
    else:
        report("BT: NavBT engine, FollowPath RUNNING (median per tick)", navbt, "µs", "info")


if __name__ == "__main__":
    main()
