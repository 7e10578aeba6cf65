"""
Topic names and message types of the node's interface, as they appear in a bag.

For each wheel ``W`` under the namespace ``NS`` (``''`` for the root):
``/NS/W/slip`` (Vector3Stamped), ``/NS/W/load`` (WrenchStamped), optional
``/NS/W/velocity`` (TwistStamped), the node's output ``/NS/W/force`` (WrenchStamped), the
synthetic ground truth ``/NS/W/measured_force`` (WrenchStamped) and, in a simulated drive,
the true inputs ``/NS/W/true_slip`` (Vector3Stamped) and ``/NS/W/true_load``
(WrenchStamped).
"""

from __future__ import annotations

import re
from typing import Dict, Mapping, Sequence

from tire_force_node.messages import observed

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
    'observed_force': WRENCH_STAMPED,
    'true_slip': VECTOR3_STAMPED,
    'true_load': WRENCH_STAMPED,
}
INPUTS = ('slip', 'load', 'velocity')
#: The axles whose lateral force is observed from the car's motion (``AXLE/observed_force``).
AXLES = observed.AXLES

#: The replay tool's record of the node's active model (std_msgs/String holding JSON).
MODEL_RECORD_TOPIC = '/tire_force_replay/active_model'


#: A name token of a ROS 2 topic (rcl's rules): ASCII letters, digits and underscores, not
#: starting with a digit.
NAME_TOKEN = re.compile(r'[A-Za-z_][A-Za-z0-9_]*')
#: A wheel name: one token starting with a letter, as the node's ``wheels`` parameter
#: requires (it also names the wheel's parameters).
WHEEL_NAME = re.compile(r'[A-Za-z][A-Za-z0-9_]*')


def _token_error(token: str) -> str:
    """Return what is wrong with a non-empty name token, or ``''``."""
    if not re.fullmatch(r'[A-Za-z0-9_]+', token):
        return "must hold only ASCII letters, digits, '_' and '/'"
    return '' if NAME_TOKEN.fullmatch(token) else f'token {token!r} starts with a digit'


def check_namespace(namespace: str) -> str:
    """
    Return a namespace as ``''`` (the root) or ``'/a/b'``; raise ``ValueError`` if invalid.

    The rules of a ROS 2 namespace (rcl's), except that the leading ``/`` may be left out
    (``a/b`` is ``/a/b``, as for a node's namespace): tokens of letters, digits and
    underscores not starting with a digit, no repeated or trailing ``/``.
    """
    body = namespace[1:] if namespace.startswith('/') else namespace
    if not body:
        return ''
    if body.endswith('/'):
        raise ValueError("must not end with '/'")
    tokens = body.split('/')
    if '' in tokens:
        raise ValueError("must not contain repeated '/'")
    for token in tokens:
        problem = _token_error(token)
        if problem:
            raise ValueError(problem)
    return '/' + body


def check_wheel(wheel: str) -> str:
    """Return ``wheel`` if it is a valid wheel name (``WHEEL_NAME``); raise ``ValueError``."""
    if not WHEEL_NAME.fullmatch(wheel):
        raise ValueError(f'wheel name {wheel!r} must be ASCII letters, digits and '
                         "'_', starting with a letter")
    return wheel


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
