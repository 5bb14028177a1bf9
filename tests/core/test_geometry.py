"""SE(2) algebra: compose, inverse, vectorised transforms, angle wrap."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from vinenav.core.geometry import Pose2D, wrap_angle

finite = st.floats(-100.0, 100.0)
angles = st.floats(-10.0, 10.0)
poses = st.builds(Pose2D, finite, finite, angles)


@pytest.mark.parametrize(
    ("angle", "wrapped"),
    [(0.0, 0.0), (math.pi, -math.pi), (-math.pi, -math.pi), (3 * math.pi / 2, -math.pi / 2)],
)
def test_wrap_angle_table(angle: float, wrapped: float) -> None:
    assert wrap_angle(angle) == pytest.approx(wrapped)
    assert wrap_angle(np.array([angle]))[0] == pytest.approx(wrapped)


@given(poses)
def test_inverse_composes_to_identity(pose: Pose2D) -> None:
    ident = pose.compose(pose.inverse())
    assert ident.x_m == pytest.approx(0.0, abs=1e-9)
    assert ident.y_m == pytest.approx(0.0, abs=1e-9)
    assert math.sin(ident.yaw_rad) == pytest.approx(0.0, abs=1e-9)


@given(poses, poses)
def test_compose_matches_matrix_product(a: Pose2D, b: Pose2D) -> None:
    np.testing.assert_allclose(a.compose(b).as_matrix(), a.as_matrix() @ b.as_matrix(), atol=1e-9)


def test_transform_points_is_vectorised_and_keeps_z() -> None:
    pose = Pose2D(1.0, 2.0, math.pi / 2)
    pts = np.array([[1.0, 0.0, 5.0], [0.0, 1.0, -1.0]])
    out = pose.transform_points(pts)
    np.testing.assert_allclose(out, [[1.0, 3.0, 5.0], [0.0, 2.0, -1.0]], atol=1e-12)
    assert pose.transform_point(1.0, 0.0) == pytest.approx((1.0, 3.0))
