"""
Wheel kinematics: each wheel centre's velocity in its wheel frame, and its slips.

The body is rigid: the velocity of wheel centre i at (x_i, y_i) from the reference point is
v_i = v_ref + r x p_i = (vx - r*y_i, vy + r*x_i), with r the yaw rate (rad/s, about +z). It is
rotated into the wheel frame by the wheel's steering angle delta_i (rad, positive steering
left): v_x,i = cos(delta)*v_i,x + sin(delta)*v_i,y, v_y,i = -sin(delta)*v_i,x +
cos(delta)*v_i,y. Then, with the circumferential speed omega_i*R_i,

* slip ratio kappa = (omega*R - v_x) / max(|v_x|, min_speed): -1 for a locked wheel at
  speed, 0 free rolling, also in reverse (|v_x| in the denominator);
* slip angle alpha = atan2(v_y, |v_x|): a wheel centre moving to the left of its plane
  has alpha > 0, which gives Fy < 0 (the README's sign table);
* both multiplied by :func:`fade`, which brings them smoothly to 0 below ``min_speed`` of
  the wheel-centre speed |v_i| (no division blow-up, no spurious slip at standstill).

Every function broadcasts: arrays of shape (N, wheels) for a whole bag, (1, wheels) live.
"""

from __future__ import annotations

from typing import Tuple

import numpy as np


def wheel_frame_velocity(x: np.ndarray, y: np.ndarray, vx: np.ndarray, vy: np.ndarray,
                         yaw_rate: np.ndarray, steering: np.ndarray
                         ) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return (v_x, v_y) of every wheel centre in its wheel frame, m/s, shape (N, wheels).

    :param x, y: wheel-centre positions from the reference point, m, shape (wheels,).
    :param vx, vy: reference-point velocity in the body frame, m/s, shape (N,).
    :param yaw_rate: rad/s, shape (N,).
    :param steering: steering angle of each wheel, rad, shape (N, wheels).
    """
    r = yaw_rate[:, None]
    body_x = vx[:, None] - r * y
    body_y = vy[:, None] + r * x
    cos, sin = np.cos(steering), np.sin(steering)
    return cos * body_x + sin * body_y, cos * body_y - sin * body_x


def fade(speed: np.ndarray, min_speed: float) -> np.ndarray:
    """
    Return the factor bringing the slips to 0 below ``min_speed``: 1 above it.

    A smoothstep of s = speed / min_speed: 3s^2 - 2s^3 on [0, 1], so it and its slope are
    continuous at both ends (0 at standstill, 1 from min_speed on).
    """
    s = np.clip(speed / min_speed, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def slips(v_x: np.ndarray, v_y: np.ndarray, circumferential: np.ndarray,
          min_speed: float) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return (slip ratio, slip angle rad) of wheels with wheel-frame velocity (v_x, v_y).

    :param circumferential: omega * R of each wheel, m/s (positive rolling forward).
    :param min_speed: m/s, > 0.
    """
    forward = np.abs(v_x)
    kappa = (circumferential - v_x) / np.maximum(forward, min_speed)
    alpha = np.arctan2(v_y, forward)
    factor = fade(np.hypot(v_x, v_y), min_speed)
    return kappa * factor, alpha * factor
