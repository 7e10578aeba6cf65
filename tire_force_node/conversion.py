"""
Conversion between ROS messages and the models' inputs and outputs.

The node and the offline bag tools share this module, so a force computed live and one
computed from a bag come from the same field mapping and the same input checks. It reads
and builds messages by field name only, so it works with rclpy's message classes and with
rosbags' typed messages alike (see ``MessageClasses``); it imports neither.

Field mapping (all SI, ISO 8855 / REP 103 wheel frame):

* ``W/slip`` geometry_msgs/Vector3Stamped: vector.x = slip ratio, vector.y = slip angle
  (rad), vector.z = camber (rad);
* ``W/load`` geometry_msgs/WrenchStamped: wrench.force.z = normal load Fz (N);
* ``W/velocity`` geometry_msgs/TwistStamped: twist.linear.x = wheel-plane speed u (m/s);
* ``W/force`` geometry_msgs/WrenchStamped: force = (Fx, Fy, Fz), torque = (0, 0, Mz).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any, Tuple

NS_PER_S = 1_000_000_000


class InputError(ValueError):
    """A message that cannot be used as model input; the text says which field and why."""


@dataclass(frozen=True)
class MessageClasses:
    """The message classes to build outputs with: rclpy's or a rosbags typestore's."""

    time: Any
    header: Any
    vector3: Any
    wrench: Any
    wrench_stamped: Any
    #: Needed only to build inputs (the bag tools' synthetic bags); None elsewhere.
    vector3_stamped: Any = None
    twist: Any = None
    twist_stamped: Any = None


@dataclass(frozen=True)
class SlipInput:
    """One slip sample: header stamp in ns, slip ratio, slip angle (rad), camber (rad)."""

    stamp_ns: int
    slip_ratio: float
    slip_angle: float
    camber: float


def stamp_ns(header: Any) -> int:
    """Return a header's stamp in integer nanoseconds; raise ``InputError`` if negative."""
    sec, nanosec = int(header.stamp.sec), int(header.stamp.nanosec)
    if sec < 0 or not 0 <= nanosec < NS_PER_S:
        raise InputError(f'invalid header stamp {sec}.{nanosec:09d} (negative or out of range)')
    return sec * NS_PER_S + nanosec


def stamp_fields(ns: int) -> Tuple[int, int]:
    """Return (sec, nanosec) of a stamp given in integer nanoseconds."""
    return divmod(int(ns), NS_PER_S)


def _finite(name: str, value: Any) -> float:
    number = float(value)
    if not math.isfinite(number):
        raise InputError(f'{name} is {number} (not finite)')
    return number


def slip_from_msg(msg: Any) -> SlipInput:
    """Read a ``geometry_msgs/Vector3Stamped`` slip message; raise ``InputError`` if bad."""
    v = msg.vector
    return SlipInput(stamp_ns(msg.header), _finite('slip ratio (vector.x)', v.x),
                     _finite('slip angle (vector.y)', v.y), _finite('camber (vector.z)', v.z))


def load_from_msg(msg: Any) -> Tuple[int, float]:
    """Read (stamp ns, Fz in N) from a ``WrenchStamped`` load message; Fz < 0 is kept."""
    return stamp_ns(msg.header), _finite('normal load (wrench.force.z)', msg.wrench.force.z)


def speed_from_msg(msg: Any) -> Tuple[int, float]:
    """Read (stamp ns, u in m/s) from a ``TwistStamped`` velocity message."""
    return stamp_ns(msg.header), _finite('speed (twist.linear.x)', msg.twist.linear.x)


def wrench_from_msg(msg: Any) -> Tuple[int, float, float, float, float]:
    """Read (stamp ns, Fx, Fy, Fz, Mz) from a force ``WrenchStamped`` (output or measured)."""
    f, t = msg.wrench.force, msg.wrench.torque
    return (stamp_ns(msg.header), _finite('force.x', f.x), _finite('force.y', f.y),
            _finite('force.z', f.z), _finite('torque.z', t.z))


def published_load(normal_load: float) -> float:
    """Return the Fz to publish: the load, or 0 N for an airborne wheel (Fz < 0)."""
    return max(float(normal_load), 0.0)


def build_wrench_stamped(classes: MessageClasses, stamp: int, frame_id: str, fx: float,
                         fy: float, fz: float, mz: float) -> Any:
    """Build a ``WrenchStamped`` output: force (Fx, Fy, Fz) N, torque (0, 0, Mz) N*m."""
    sec, nanosec = stamp_fields(stamp)
    return classes.wrench_stamped(
        header=classes.header(stamp=classes.time(sec=sec, nanosec=nanosec), frame_id=frame_id),
        wrench=classes.wrench(force=classes.vector3(x=float(fx), y=float(fy), z=float(fz)),
                              torque=classes.vector3(x=0.0, y=0.0, z=float(mz))))


def fill_wrench_stamped(msg: Any, stamp: int, frame_id: str, fx: float, fy: float,
                        fz: float, mz: float) -> Any:
    """
    Write a force output into an existing ``WrenchStamped`` and return it.

    The same fields as :func:`build_wrench_stamped` (torque x and y are set to 0). The node
    reuses one message per topic: publishing copies it, and building the six nested
    messages anew costs more than the rest of a publish.
    """
    header, force, torque = msg.header, msg.wrench.force, msg.wrench.torque
    header.stamp.sec, header.stamp.nanosec = stamp_fields(stamp)
    header.frame_id = frame_id
    force.x, force.y, force.z = float(fx), float(fy), float(fz)
    torque.x, torque.y, torque.z = 0.0, 0.0, float(mz)
    return msg


def _header(classes: MessageClasses, stamp: int, frame_id: str) -> Any:
    sec, nanosec = stamp_fields(stamp)
    return classes.header(stamp=classes.time(sec=sec, nanosec=nanosec), frame_id=frame_id)


def build_slip_msg(classes: MessageClasses, stamp: int, frame_id: str, slip_ratio: float,
                   slip_angle: float, camber: float) -> Any:
    """Build a ``Vector3Stamped`` slip input: (slip ratio, slip angle rad, camber rad)."""
    return classes.vector3_stamped(
        header=_header(classes, stamp, frame_id),
        vector=classes.vector3(x=float(slip_ratio), y=float(slip_angle), z=float(camber)))


def build_load_msg(classes: MessageClasses, stamp: int, frame_id: str,
                   normal_load: float) -> Any:
    """Build a ``WrenchStamped`` load input: wrench.force.z = normal load Fz in N."""
    return build_wrench_stamped(classes, stamp, frame_id, 0.0, 0.0, normal_load, 0.0)


def build_speed_msg(classes: MessageClasses, stamp: int, frame_id: str, speed: float) -> Any:
    """Build a ``TwistStamped`` velocity input: twist.linear.x = wheel-plane speed in m/s."""
    zero = classes.vector3(x=0.0, y=0.0, z=0.0)
    return classes.twist_stamped(
        header=_header(classes, stamp, frame_id),
        twist=classes.twist(linear=classes.vector3(x=float(speed), y=0.0, z=0.0),
                            angular=zero))
