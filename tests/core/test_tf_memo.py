"""TF lookups are memoised between updates: always the value of the current tree."""

import numpy as np
import pytest

from vinenav.core import Pose2D, TfBuffer, TfError

FRAMES = {"odom": "map", "base_link": "odom", "laser": "base_link", "local": "map"}


def fresh_lookup(tf: TfBuffer, poses: dict[str, Pose2D], target: str, source: str) -> Pose2D:
    """The same lookup on a buffer built from scratch (nothing memoised)."""
    ref = TfBuffer()
    for child, parent in FRAMES.items():
        if child in poses:
            ref.set_transform(parent, child, poses[child], 0.0)
    return ref.lookup(target, source)


def test_memoised_lookups_follow_every_update() -> None:
    rng = np.random.default_rng(3)
    tf = TfBuffer()
    poses: dict[str, Pose2D] = {}
    names = list(FRAMES)
    for child in names:
        poses[child] = Pose2D(*rng.normal(size=3))
        tf.set_transform(FRAMES[child], child, poses[child], 0.0)
    for step in range(300):
        if step % 3 == 0:
            child = names[int(rng.integers(len(names)))]
            poses[child] = Pose2D(*rng.normal(size=3))
            tf.set_transform(FRAMES[child], child, poses[child], float(step))
        target, source = (str(f) for f in rng.choice(["map", *names], size=2))
        got = tf.lookup(target, source)
        assert got == fresh_lookup(tf, poses, target, source)  # bit-identical
        assert tf.lookup(target, source) == got


def test_a_rejected_update_keeps_the_memoised_tree() -> None:
    tf = TfBuffer()
    tf.set_transform("map", "odom", Pose2D(1.0, 2.0, 0.5), 0.0)
    before = tf.lookup("odom", "map")
    with pytest.raises(TfError, match="not finite"):
        tf.set_transform("map", "odom", Pose2D(float("nan"), 0.0, 0.0), 1.0)
    assert tf.lookup("odom", "map") == before
    tf.set_transform("map", "odom", Pose2D(0.0, 0.0, 0.0), 2.0)
    assert tf.lookup("odom", "map") == Pose2D(0.0, 0.0, 0.0)
