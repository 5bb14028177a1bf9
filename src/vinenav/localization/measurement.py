"""Measurement models of the planar EKF: predicted measurements ``h`` and Jacobians ``H``.

What :meth:`~vinenav.localization.ekf.PlanarEkf.update` fuses is described by the
measurement Jacobian ``H`` (m, 7) over :class:`~vinenav.localization.ekf.StateIndex`:
:func:`selection` picks state components (wheel twist, gyro rate, IMU yaw);
:func:`position_measurement` is the GNSS antenna at a lever arm from base_link.
"""

from __future__ import annotations

import math

import numpy as np

from vinenav.localization.ekf import STATE_SIZE, FloatArray, StateIndex


def selection(*indices: StateIndex) -> FloatArray:
    """Measurement Jacobian that picks the given state components."""
    H = np.zeros((len(indices), STATE_SIZE))
    for row, idx in enumerate(indices):
        H[row, int(idx)] = 1.0
    return H


def position_measurement(
    x: FloatArray, offset_xy_m: tuple[float, float]
) -> tuple[FloatArray, FloatArray]:
    """Predicted position of an antenna at ``offset_xy_m`` in base_link, and its Jacobian."""
    yaw = float(x[2])
    c, s = math.cos(yaw), math.sin(yaw)
    ox, oy = offset_xy_m
    h = np.array([x[0] + c * ox - s * oy, x[1] + s * ox + c * oy])
    H = np.zeros((2, STATE_SIZE))
    H[0, 0] = 1.0
    H[1, 1] = 1.0
    H[0, 2] = -s * ox - c * oy
    H[1, 2] = c * ox - s * oy
    return h, H
