"""TF age between two frames, and the navigator's robot pose under Nav2's transform_tolerance."""

from __future__ import annotations

import math

import pytest

from vinenav.core.bus import Bus
from vinenav.core.clock import Clock, seconds_to_ns
from vinenav.core.geometry import Pose2D
from vinenav.core.tf import TfBuffer, TfError
from vinenav.navigation import NavigatorConfig
from vinenav.navigation.services import NavigationCore


def _tree() -> TfBuffer:
    tf = TfBuffer()
    tf.set_transform("base_link", "laser", Pose2D(0.12, 0.0, 0.0), 0.0, static=True)
    tf.set_transform("map", "odom", Pose2D(1.0, 0.0, 0.0), 2.0)
    tf.set_transform("odom", "base_link", Pose2D(0.5, 0.0, 0.0), 3.0)
    tf.set_transform("map", "local", Pose2D(), 1.0)
    return tf


def test_oldest_stamp_is_the_stalest_non_static_edge_on_the_path() -> None:
    tf = _tree()
    assert tf.oldest_stamp_s("map", "base_link") == 2.0
    assert tf.oldest_stamp_s("odom", "base_link") == 3.0
    assert tf.oldest_stamp_s("base_link", "laser") == math.inf  # static only
    assert tf.oldest_stamp_s("local", "laser") == 1.0  # local → map → odom → base_link
    assert tf.oldest_stamp_s("odom", "laser") == 3.0
    with pytest.raises(TfError):
        tf.oldest_stamp_s("map", "nowhere")


def test_shifted_stamps_move_every_non_static_edge_and_its_age() -> None:
    tf = _tree()
    assert tf.oldest_stamp_s("map", "base_link") == 2.0  # cached, then shifted
    tf.shift_stamps(-1.5)
    assert tf.oldest_stamp_s("map", "base_link") == 0.5
    assert tf.stamp_s("odom", "base_link") == 1.5
    assert tf.oldest_stamp_s("local", "laser") == -0.5
    assert tf.oldest_stamp_s("base_link", "laser") == math.inf  # the static edge stays
    assert tf.lookup("map", "base_link") == Pose2D(1.5, 0.0, 0.0)


def test_robot_pose_is_lost_when_tf_is_older_than_the_tolerance() -> None:
    tf = _tree()
    clock = Clock()
    core = NavigationCore(Bus(), tf, clock, NavigatorConfig(), global_frame="map")
    clock.advance_to(seconds_to_ns(2.05))  # map → odom is 0.05 s old: within 0.1 s
    assert core.robot_pose("map") == Pose2D(1.5, 0.0, 0.0)
    clock.advance_to(seconds_to_ns(2.2))  # 0.2 s old: Nav2 cannot get the current pose
    assert core.robot_pose("map") is None
    assert core.robot_pose("odom") is not None  # odom → base_link is fresh (3.0)
