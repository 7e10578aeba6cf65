"""
Find the publishers and subscribers that cannot talk to one of the node's topics.

A peer on the same topic name with another message type, or with QoS that the middleware
will not match (a reliable subscriber of a best-effort publisher, a transient-local
subscriber of a volatile one, ...), exchanges no message with the node, silently. rclpy
reports these through one QoS event handler per policy and endpoint, but every handler is
walked on every executor wake-up: the node's 36 default handlers cost more per wake-up
than the rest of its wait set (``bench/bench_node.py``). So the node creates its endpoints
without them, and at each diagnostics period checks the peers of one wheel's topics in
the ROS graph with :func:`mismatches`, the wheels in turn; what it finds goes to
``/diagnostics`` and, once, to the log.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable, List, Optional, Union

from rclpy.publisher import Publisher
from rclpy.qos import qos_check_compatible, QoSCompatibility, QoSProfile
from rclpy.subscription import Subscription
from rclpy.topic_endpoint_info import TopicEndpointInfo


def type_name(msg_class: Any) -> str:
    """Return the ROS type name of a generated message class: ``pkg/msg/Name``."""
    return f'{msg_class.__module__.split(".")[0]}/msg/{msg_class.__name__}'


@dataclass(frozen=True)
class OwnEndpoint:
    """One of the node's publishers or subscriptions: what a peer must match."""

    #: Fully qualified topic name.
    topic: str
    #: ROS type name, ``pkg/msg/Name``.
    type_name: str
    qos: QoSProfile
    #: True: the node publishes the topic, its peers are subscriptions.
    publisher: bool


def own_endpoint(node: Any, entity: Union[Publisher, Subscription]) -> Optional[OwnEndpoint]:
    """
    Return the endpoint of ``node``'s rclpy ``Publisher`` or ``Subscription`` ``entity``.

    Its QoS is taken from the ROS graph, as the peers' is: rclpy's own profile says 0 for
    "default" where the graph says infinite, which the compatibility check would take for
    a deadline. None while the graph does not show the endpoint yet.
    """
    publisher = isinstance(entity, Publisher)
    expected = type_name(entity.msg_type)
    same_side = (node.get_publishers_info_by_topic if publisher
                 else node.get_subscriptions_info_by_topic)
    for info in same_side(entity.topic_name):
        if (info.node_name, info.node_namespace, info.topic_type) == (
                node.get_name(), node.get_namespace(), expected):
            return OwnEndpoint(entity.topic_name, expected, info.qos_profile, publisher)
    return None


def peers(node: Any, endpoint: OwnEndpoint) -> List[TopicEndpointInfo]:
    """Return the ROS graph's endpoints of the other side of ``endpoint``'s topic."""
    if endpoint.publisher:
        return node.get_subscriptions_info_by_topic(endpoint.topic)
    return node.get_publishers_info_by_topic(endpoint.topic)


def mismatches(endpoint: OwnEndpoint, others: Iterable[TopicEndpointInfo]) -> List[str]:
    """
    Return one line per peer in ``others`` that cannot exchange messages with ``endpoint``.

    A peer mismatches when its type differs or when ``qos_check_compatible`` says ERROR
    (its WARNING, a policy left to the system default, is not a mismatch).
    """
    role = 'subscription' if endpoint.publisher else 'publisher'
    lines = []
    for info in others:
        peer = f'{role} {info.node_namespace.rstrip("/")}/{info.node_name}'
        if info.topic_type != endpoint.type_name:
            lines.append(f'{endpoint.topic}: {peer} has type {info.topic_type}, not '
                         f'{endpoint.type_name}: no messages pass')
            continue
        pub_qos, sub_qos = ((endpoint.qos, info.qos_profile) if endpoint.publisher
                            else (info.qos_profile, endpoint.qos))
        compatibility, reason = qos_check_compatible(pub_qos, sub_qos)
        if compatibility == QoSCompatibility.ERROR:
            parts = [part.strip() for part in reason.split(';')]
            why = '; '.join(part.removeprefix('ERROR: ') for part in parts
                            if part.startswith('ERROR'))
            lines.append(f'{endpoint.topic}: {peer} has incompatible QoS ({why}): '
                         'no messages pass')
    return lines
