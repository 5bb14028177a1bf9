"""Navigator requests and configuration, without a simulator."""

from __future__ import annotations

import math

import pytest

from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, PoseStamped
from vinenav.core.tf import TfBuffer
from vinenav.io.config import ConfigError, ConfigModel, params_table, parse_config
from vinenav.navigation import GoalStatus, Navigator, NavigatorConfig
from vinenav.navigation.errors import NavigatorRequestError


def navigator() -> Navigator:
    tf = TfBuffer()
    tf.set_transform("map", "odom", Pose2D(), 0.0, static=True)
    tf.set_transform("odom", "base_link", Pose2D(), 0.0)
    tf.set_transform("map", "local", Pose2D(2.0, 1.0, math.pi / 2), 0.0, static=True)
    return Navigator(Bus(), tf, Clock(), NavigatorConfig())


def test_goals_in_another_frame_are_transformed_into_map() -> None:
    nav = navigator()
    handle = nav.navigate_through_poses([PoseStamped(Header(0.0, "local"), Pose2D(1.0, 0.0))])
    assert handle.status is GoalStatus.ACTIVE
    goal = handle.goals[0]
    assert goal.header.frame_id == "map"
    assert (goal.pose.x_m, goal.pose.y_m) == pytest.approx((2.0, 2.0))
    assert goal.pose.yaw_rad == pytest.approx(math.pi / 2)
    assert nav.tree is not None
    assert nav.tree.blackboard.get("goals") == handle.goals


@pytest.mark.parametrize(
    ("poses", "tree", "message"),
    [
        ([], None, "at least one pose"),
        ([PoseStamped(Header(0.0, "nowhere"), Pose2D())], None, "cannot transform"),
        ([PoseStamped(Header(0.0, "map"), Pose2D())], "<root><Nope/></root>", "does not load"),
    ],
)
def test_bad_requests_are_one_line_errors(
    poses: list[PoseStamped], tree: str | None, message: str
) -> None:
    with pytest.raises(NavigatorRequestError, match=message) as err:
        navigator().navigate_through_poses(poses, tree)
    assert "\n" not in str(err.value)


def test_another_tree_preempts_and_replaces_the_running_one() -> None:
    nav = navigator()
    first = nav.navigate_through_poses([PoseStamped(Header(0.0, "map"), Pose2D(3.0, 0.0))])
    tree_a = nav.tree
    xml = (
        '<root BTCPP_format="4"><BehaviorTree ID="T">'
        '<Wait wait_duration="1"/></BehaviorTree></root>'
    )
    second = nav.navigate_through_poses([PoseStamped(Header(0.0, "map"), Pose2D(1.0, 0.0))], xml)
    assert first.status is GoalStatus.CANCELED
    assert nav.tree is not tree_a
    assert second.status is GoalStatus.ACTIVE


def test_bad_parameters_raise() -> None:
    with pytest.raises(ConfigError, match="min_lookahead_dist"):
        parse_config(
            NavigatorConfig,
            {"controller": {"min_lookahead_dist": 1.0, "max_lookahead_dist": 0.5}},
        )
    with pytest.raises(ConfigError, match="unknown key"):
        parse_config(NavigatorConfig, {"planner": {"tolerance": 0.1}})
    with pytest.raises(ConfigError):
        parse_config(NavigatorConfig, {"local_costmap": {"resolution_m": -0.05}})


def _models(model: type[ConfigModel]) -> list[type[ConfigModel]]:
    out = [model]
    for field in model.model_fields.values():
        if isinstance(field.annotation, type) and issubclass(field.annotation, ConfigModel):
            out.extend(_models(field.annotation))
    return out


def test_every_parameter_is_documented() -> None:
    for model in _models(NavigatorConfig):
        for name, field in model.model_fields.items():
            annotation = field.annotation
            if isinstance(annotation, type) and issubclass(annotation, ConfigModel):
                continue
            assert field.description, f"{model.__name__}.{name} has no description"
    table = params_table(NavigatorConfig)
    assert "`controller.desired_linear_vel` | `0.5`" in table
    assert "`local_costmap.inflation_layer.inflation_radius_m` | `0.8`" in table


def test_global_costmap_sized_to_world_bounds() -> None:
    cfg = NavigatorConfig().with_global_bounds((-5.0, -7.0, 25.0, 13.0), margin_m=5.0)
    g = cfg.global_costmap
    assert (g.origin_x_m, g.origin_y_m) == pytest.approx((-10.0, -12.0))
    assert g.origin_x_m + g.width_m >= 30.0
    assert g.origin_y_m + g.height_m >= 18.0
    with pytest.raises(ConfigError, match="bad bounds"):
        NavigatorConfig().with_global_bounds((1.0, 0.0, 0.0, 1.0))
