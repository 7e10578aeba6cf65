"""
Arrows of each wheel's tire force for RViz and Foxglove: ``visualization_msgs/MarkerArray``.

Foxglove's 3D panel does not draw ``WrenchStamped`` and RViz needs a TF frame per wheel, so
the estimator (which knows where the wheels are and how they are steered) draws the force
node's ``W/force`` as arrows in the vehicle frame: from each wheel's contact point
(x_i, y_i, 0) along its (Fx, Fy) turned from the wheel frame by the steering angle.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence, Tuple

from builtin_interfaces.msg import Duration
from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

NAMESPACE = 'tire_forces'
#: Shaft diameter, head diameter, head length of every arrow, m.
ARROW_SIZE = (0.04, 0.08, 0.1)
LIFETIME_S = 1.0


def arrow(index: int, frame: str, stamp: object, contact: Tuple[float, float],
          force: Tuple[float, float], steering: float, scale: float) -> Marker:
    """
    Return the arrow of wheel ``index`` in ``frame``, stamped ``stamp``.

    It starts at ``contact`` (x, y m) and points along ``force`` (Fx, Fy N in the wheel
    frame) turned by ``steering`` (rad) into the vehicle frame, ``scale`` m per N long.
    """
    cos, sin = math.cos(steering), math.sin(steering)
    fx, fy = force
    end = (contact[0] + scale * (cos * fx - sin * fy), contact[1] + scale * (sin * fx + cos * fy))
    marker = Marker(ns=NAMESPACE, id=index, type=Marker.ARROW, action=Marker.ADD,
                    frame_locked=True, lifetime=Duration(sec=int(LIFETIME_S)))
    marker.header.frame_id = frame
    marker.header.stamp = stamp
    marker.points = [Point(x=float(contact[0]), y=float(contact[1]), z=0.0),
                     Point(x=float(end[0]), y=float(end[1]), z=0.0)]
    marker.scale.x, marker.scale.y, marker.scale.z = ARROW_SIZE
    marker.color = ColorRGBA(r=1.0, g=0.35, b=0.0, a=1.0)
    marker.pose.orientation.w = 1.0
    return marker


def arrows(frame: str, stamp: object, contacts: Sequence[Tuple[float, float]],
           forces: Sequence[Optional[Tuple[float, float]]], steering: Sequence[float],
           scale: float) -> MarkerArray:
    """Return the arrows of the wheels that have a force (``None``: none yet)."""
    return MarkerArray(markers=[
        arrow(i, frame, stamp, contacts[i], force, steering[i], scale)
        for i, force in enumerate(forces) if force is not None])
