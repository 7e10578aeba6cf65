"""
Topic names and message types of the node's interface, as they appear in a bag.

For each wheel ``W`` under the namespace ``NS`` (``''`` for the root):
``/NS/W/slip`` (Vector3Stamped), ``/NS/W/load`` (WrenchStamped), optional
``/NS/W/velocity`` (TwistStamped), the node's output ``/NS/W/force`` (WrenchStamped) and the
synthetic ground truth ``/NS/W/measured_force`` (WrenchStamped).
"""

from __future__ import annotations

from typing import Dict, Mapping, Sequence

DEFAULT_WHEELS = ('front_left', 'front_right', 'rear_left', 'rear_right')

VECTOR3_STAMPED = 'geometry_msgs/msg/Vector3Stamped'
WRENCH_STAMPED = 'geometry_msgs/msg/WrenchStamped'
TWIST_STAMPED = 'geometry_msgs/msg/TwistStamped'
STRING = 'std_msgs/msg/String'

#: Message type of each per-wheel topic, by the topic's last name component.
TOPIC_TYPES: Mapping[str, str] = {
    'slip': VECTOR3_STAMPED,
    'load': WRENCH_STAMPED,
    'velocity': TWIST_STAMPED,
    'force': WRENCH_STAMPED,
    'measured_force': WRENCH_STAMPED,
}
INPUTS = ('slip', 'load', 'velocity')

#: The replay tool's record of the node's active model (std_msgs/String holding JSON).
MODEL_RECORD_TOPIC = '/tire_force_replay/active_model'


def normalize_namespace(namespace: str) -> str:
    """Return ``namespace`` as ``''`` or ``'/a/b'`` (leading slash, no trailing one)."""
    parts = [part for part in namespace.strip().split('/') if part]
    return ''.join('/' + part for part in parts)


def wheel_topic(namespace: str, wheel: str, kind: str) -> str:
    """Return the absolute topic of ``kind`` (``slip``, ``load``, ...) for ``wheel``."""
    return f'{normalize_namespace(namespace)}/{wheel}/{kind}'


def wheels_in(topics: Sequence[str], namespace: str) -> list:
    """Return the wheels that have a ``slip`` topic under ``namespace``, in bag order."""
    prefix = normalize_namespace(namespace) + '/'
    wheels = []
    for topic in topics:
        if topic.startswith(prefix) and topic.endswith('/slip'):
            wheel = topic[len(prefix):-len('/slip')]
            if wheel and '/' not in wheel and wheel not in wheels:
                wheels.append(wheel)
    return wheels


def expected_topics(namespace: str, wheels: Sequence[str],
                    kinds: Sequence[str]) -> Dict[str, str]:
    """Return {topic: message type} of ``kinds`` for every wheel."""
    return {wheel_topic(namespace, wheel, kind): TOPIC_TYPES[kind]
            for wheel in wheels for kind in kinds}
