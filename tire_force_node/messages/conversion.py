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

The node reads and writes the serialized bytes (``*_from_cdr``, :func:`wrench_stamped_cdr`,
through :mod:`tire_force_node.messages.cdr`) with the same mapping and the same checks as the
message functions; the float64 fields after the header are, in order, vector (x, y, z),
wrench (force x, y, z, torque x, y, z) and twist (linear x, y, z, angular x, y, z).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any, Tuple

from tire_force_node.messages import cdr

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
    """
    Return a header's stamp in integer nanoseconds.

    Raises ``InputError`` for a negative stamp and for a frame_id longer than the node
    reads (``cdr.MAX_FRAME_ID_BYTES`` with its NUL), as the serialized readers do.
    """
    if len(header.frame_id.encode()) + 1 > cdr.MAX_FRAME_ID_BYTES:
        raise InputError(f'malformed message: a frame_id of {len(header.frame_id)} '
                         f'characters: longer than the {cdr.MAX_FRAME_ID_BYTES} bytes allowed')
    return stamp_from_fields(int(header.stamp.sec), int(header.stamp.nanosec))


def stamp_from_fields(sec: int, nanosec: int) -> int:
    """Return a stamp's (sec, nanosec) in integer nanoseconds; ``InputError`` if invalid."""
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


def _read_cdr(data: bytes, first: int, count: int) -> Tuple[int, Tuple[float, ...]]:
    """Return (stamp ns, floats) of serialized stamped bytes; ``InputError`` if malformed."""
    try:
        sec, nanosec, floats = cdr.read_stamped(data, first, count)
    except cdr.MalformedMessage as error:
        raise InputError(f'malformed message: {error}') from None
    return stamp_from_fields(sec, nanosec), floats


def slip_from_cdr(data: bytes) -> SlipInput:
    """
    Read serialized ``Vector3Stamped`` slip bytes as :func:`slip_from_msg` reads the message.

    Raises ``InputError`` as it does, and ``cdr.UnsupportedEncoding`` for bytes that are
    not plain CDR (deserialize those and use :func:`slip_from_msg`).
    """
    stamp, (x, y, z) = _read_cdr(data, 0, 3)
    return SlipInput(stamp, _finite('slip ratio (vector.x)', x),
                     _finite('slip angle (vector.y)', y), _finite('camber (vector.z)', z))


def load_from_cdr(data: bytes) -> Tuple[int, float]:
    """Read serialized ``WrenchStamped`` load bytes as :func:`load_from_msg` (see slip)."""
    stamp, (fz,) = _read_cdr(data, 2, 1)
    return stamp, _finite('normal load (wrench.force.z)', fz)


def speed_from_cdr(data: bytes) -> Tuple[int, float]:
    """Read serialized ``TwistStamped`` velocity bytes as :func:`speed_from_msg` (see slip)."""
    stamp, (u,) = _read_cdr(data, 0, 1)
    return stamp, _finite('speed (twist.linear.x)', u)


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


_WRENCH_STAMPED = cdr.StampedWriter(6)


def wrench_stamped_cdr(stamp: int, frame_id: str, fx: float, fy: float, fz: float,
                       mz: float) -> bytes:
    """Return the serialized bytes of the :func:`build_wrench_stamped` message (plain CDR)."""
    sec, nanosec = stamp_fields(stamp)
    return _WRENCH_STAMPED.write(sec, nanosec, frame_id, float(fx), float(fy), float(fz),
                                 0.0, 0.0, float(mz))


_VECTOR3_STAMPED = cdr.StampedWriter(3)


def load_cdr(stamp: int, frame_id: str, normal_load: float) -> bytes:
    """Return the serialized bytes of the :func:`build_load_msg` message (plain CDR)."""
    return wrench_stamped_cdr(stamp, frame_id, 0.0, 0.0, normal_load, 0.0)


def speed_cdr(stamp: int, frame_id: str, speed: float) -> bytes:
    """Return the serialized bytes of the :func:`build_speed_msg` message (plain CDR)."""
    sec, nanosec = stamp_fields(stamp)
    # A TwistStamped is a header and six float64, as a WrenchStamped.
    return _WRENCH_STAMPED.write(sec, nanosec, frame_id, float(speed), 0.0, 0.0, 0.0, 0.0, 0.0)


def slip_cdr(stamp: int, frame_id: str, slip_ratio: float, slip_angle: float,
             camber: float) -> bytes:
    """Return the serialized bytes of the :func:`build_slip_msg` message (plain CDR)."""
    sec, nanosec = stamp_fields(stamp)
    return _VECTOR3_STAMPED.write(sec, nanosec, frame_id, float(slip_ratio), float(slip_angle),
                                  float(camber))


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
