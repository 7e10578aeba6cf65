"""
The raw-CDR endpoints both live nodes use: QoS profiles without event handlers, inputs read.

Inputs are taken as serialized bytes and read by :mod:`tire_force_node.messages.conversion`
(rclpy's message objects cost more than the rest of a message's handling); an input in
another encoding is deserialized by the middleware and read by the same checks.
"""

from __future__ import annotations

from typing import Any, Callable, Iterator, TypeVar

from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message

from tire_force_node.messages import cdr, conversion

#: Longest serialized input message taken, bytes: larger ones are rejected unread (the
#: node's inputs are a header and at most 13 float64; see cdr.MAX_FRAME_ID_BYTES).
MAX_INPUT_BYTES = 1024
#: ... for the estimator's Imu and Odometry (37 and 85 float64, up to two frame ids).
MAX_SENSOR_BYTES = 2048
#: No QoS event handlers: they cost on every executor wake-up; endpoint_check reports
#: incompatible peers instead.
NO_SUBSCRIPTION_EVENTS = SubscriptionEventCallbacks(use_default_callbacks=False)
NO_PUBLISHER_EVENTS = PublisherEventCallbacks(use_default_callbacks=False)
_RELIABILITY = {'reliable': ReliabilityPolicy.RELIABLE,
                'best_effort': ReliabilityPolicy.BEST_EFFORT}


def qos_profile(reliability: str, depth: int) -> QoSProfile:
    """Return a keep-last, volatile profile; best_effort with depth 5 is sensor data."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=_RELIABILITY[reliability],
                      durability=DurabilityPolicy.VOLATILE)


Value = TypeVar('Value')


def read_input(data: bytes, from_cdr: Callable[[bytes], Value], msg_type: Any,
               from_msg: Callable[[Any], Value], max_bytes: int = MAX_INPUT_BYTES) -> Value:
    """
    Return the model input of a serialized message; raise ``InputError`` if unusable.

    Plain CDR is read directly (``from_cdr``); another encoding is deserialized by the
    middleware as ``msg_type`` and read with ``from_msg``, by the same checks. Bytes
    longer than ``max_bytes`` are rejected unread.
    """
    if len(data) > max_bytes:
        raise conversion.InputError(f'{len(data)} bytes: longer than the {max_bytes} '
                                    'bytes an input message may have (an over-long frame_id?)')
    try:
        return from_cdr(data)
    except cdr.UnsupportedEncoding as error:
        try:
            msg = deserialize_message(data, msg_type)
        except Exception as failure:  # whatever the middleware raises: reject the message
            raise conversion.InputError(f'{error}, and not deserializable ({failure})') \
                from None
        return from_msg(msg)


def take_waiting(subscription: Any, limit: int = 100, info: bool = False) -> Iterator[Any]:
    """
    Yield the messages waiting in ``subscription``'s reader now (at most ``limit``).

    The executor takes one message per subscription per wait round, timers first: a
    callback that must decide on what has arrived (a deadline, an alignment) takes the
    rest itself, as the executor would (``Executor._take_subscription``). ``info``: yield
    (message, message info) pairs, as a callback with two arguments gets them.
    """
    for _ in range(limit):
        with subscription.handle:
            taken = subscription.handle.take_message(subscription.msg_type, subscription.raw)
        if taken is None:
            return
        yield taken if info else taken[0]
