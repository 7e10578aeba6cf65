"""
Slip, slip angle, camber, wheel load and speed estimated from the topics real stacks publish.

Pure numpy, no ROS: the node ``tire_slip_estimator`` and the offline tool
``tire_force_estimate`` share every part. ``parameters`` (the specs and the validated
:class:`EstimatorConfig`), ``params_file`` (reading them from a ROS params YAML),
``joints`` (JointState fields to per-wheel inputs), ``alignment`` (IMU and odometry at a
joint_states stamp), ``body_motion`` (their values turned into the levelled specific force,
yaw rate, lateral velocity and attitude, with ``mounting``: the IMU's rotation and lever
arm, ``attitude``: levelling and the attitude filter, ``sideslip``: the lateral-velocity
observer), ``kinematics`` (wheel-centre velocities and slips), ``loads`` (normal loads),
``estimator`` (:func:`estimate`, the one call of both paths), ``observed_forces``
(the forces the car's motion shows: axle lateral forces, total and wheel Fx) and
``live_observer`` (their causal form, stepped by the node).

>>> from tire_force_node.estimation import build_config, estimate, Inputs
"""

from tire_force_node.estimation.estimator import estimate, Estimates, Inputs
from tire_force_node.estimation.parameters import (build_config, DEFAULT_WHEELS, EstimatorConfig,
                                                   specs_for)

__all__ = ['DEFAULT_WHEELS', 'EstimatorConfig', 'Estimates', 'Inputs', 'build_config',
           'estimate', 'specs_for']
