"""
Normal loads: the static split plus quasi-static load transfer from the specific force.

The accelerometer gives the specific force f = a - g in the body frame (REP 145: at rest on
level ground f = (0, 0, +9.81) m/s^2). With mass m, wheelbase L, CG a behind the front axle
and b = L - a ahead of the rear one, CG height h, tracks t_f, t_r and front roll share rho:

* axle loads (static split and longitudinal transfer, which on a slope also carries the
  gravity component along it): F_front = m (f_z b - f_x h) / L, F_rear = m (f_z a + f_x h) / L;
* lateral transfer, split by rho: dF_front = rho m f_y h / t_f, dF_rear = (1 - rho) m f_y h / t_r;
  in a left turn f_y > 0 and the right (outer) wheels gain it: left = F_axle/2 - dF,
  right = F_axle/2 + dF.

The four loads sum to m f_z (m g on level ground). A wheel whose estimate is <= 0 is
airborne: its load is reported as 0 N.
"""

from __future__ import annotations

from typing import Mapping, Tuple

import numpy as np


def normal_loads(values: Mapping[str, float], specific_force: np.ndarray
                 ) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return (loads N, airborne) of the four wheels (FL, FR, RL, RR), shape (N, 4).

    :param values: the estimator's parameters by ROS name (``vehicle.*``).
    :param specific_force: (f_x, f_y, f_z) in the body frame, m/s^2, shape (N, 3).
    """
    m = values['vehicle.mass']
    length = values['vehicle.wheelbase']
    a = values['vehicle.cg_to_front_axle']
    h = values['vehicle.cg_height']
    share = values['vehicle.front_roll_share']
    fx, fy, fz = specific_force[:, 0], specific_force[:, 1], specific_force[:, 2]
    front = m * (fz * (length - a) - fx * h) / length
    rear = m * (fz * a + fx * h) / length
    roll = m * fy * h
    front_shift = share * roll / values['vehicle.track_front']
    rear_shift = (1.0 - share) * roll / values['vehicle.track_rear']
    raw = np.column_stack([front / 2.0 - front_shift, front / 2.0 + front_shift,
                           rear / 2.0 - rear_shift, rear / 2.0 + rear_shift])
    airborne = raw <= 0.0
    return np.where(airborne, 0.0, raw), airborne
