"""
The observed forces as wrenches: which outputs one instant has, and their fields.

One function for the live ``tire_slip_estimator`` and the offline ``tire_force_estimate``
(each then makes its message: :func:`~tire_force_node.messages.conversion.build_wrench_stamped`
or its CDR bytes :func:`~tire_force_node.messages.conversion.wrench_stamped_cdr`):

* ``vehicle/observed_force`` (vehicle frame): force.x the total tyre Fx, force.y m f_y,
  torque.z I_z r' (0 when the yaw inertia is unknown);
* ``front_axle/observed_force``, ``rear_axle/observed_force`` (vehicle frame): force.y
  the axle's lateral force, force.x 0 (an axle's share of the total Fx is not observed);
* ``W/observed_force`` (wheel frame W): force.x the wheel's longitudinal force.

Only finite values make an output: a NaN (not observed there) is never published.
"""

from __future__ import annotations

import math
from typing import List, Sequence, Tuple

#: The last part of every observed-force topic.
KIND = 'observed_force'
#: The topic prefix of the whole car's balance.
VEHICLE = 'vehicle'
AXLES = ('front_axle', 'rear_axle')
#: (Fx, Fy, Fz, Mz) of one wrench, N and N m.
Values = Tuple[float, float, float, float]


def observed_wrenches(vehicle_frame: str, wheels: Sequence[str], longitudinal: float,
                      lateral: float, yaw_moment: float, front: float, rear: float,
                      wheel_fx: Sequence[float]) -> List[Tuple[str, str, Values]]:
    """
    Return (name, frame_id, values) of one instant's observed forces that are finite.

    ``name`` is the topic's first part (``vehicle``, an axle or a wheel: the topic is
    ``name/observed_force``); the arguments are the forces of
    :meth:`tire_force_node.estimation.observed_forces.ObservedForces.at`, N and N m.
    """
    out: List[Tuple[str, str, Values]] = []
    if math.isfinite(longitudinal) and math.isfinite(lateral):
        out.append((VEHICLE, vehicle_frame, (longitudinal, lateral, 0.0,
                                             yaw_moment if math.isfinite(yaw_moment) else 0.0)))
    for axle, value in zip(AXLES, (front, rear)):
        if math.isfinite(value):
            out.append((axle, vehicle_frame, (0.0, value, 0.0, 0.0)))
    for wheel, value in zip(wheels, wheel_fx):
        if math.isfinite(value):
            out.append((wheel, wheel, (value, 0.0, 0.0, 0.0)))
    return out
