"""
The force node's state of one wheel: its inputs, held and queued slips, publishers, counters.

:class:`Wheel` is what the node keeps per wheel; :class:`HeldSlip` a slip waiting for the
load and speed of its own stamp; :class:`QueuedSlip` an accepted slip waiting for its batch.
"""

from __future__ import annotations

from typing import Any, Dict, List, NamedTuple, Optional, Tuple

from rclpy.publisher import Publisher
from rclpy.subscription import Subscription

from tire_force_node.messages import conversion
from tire_force_node.messages.pairing import WheelInputs
from tire_force_node.node import batch, endpoint_check
from tire_force_node.node.diagnostics import WheelCounters
from tire_force_node.node.parameters import NodeState
from tire_force_node.node.stamp_gaps import StampGaps

#: Diagnostics ``speed_source`` of a wheel that has had no fresh ``W/velocity``.
PARAMETER_SPEED = 'parameter speed'


class Wheel:
    """One wheel's topics, latest inputs and counters."""

    def __init__(self, name: str) -> None:
        """Make the state of wheel ``name``; the node attaches its publishers."""
        self.name = name
        self.inputs = WheelInputs()
        self.counters = WheelCounters()
        self.reported = WheelCounters()
        self.force: Optional[Publisher] = None
        self.per_model: Dict[str, Publisher] = {}
        self.subscriptions: List[Subscription] = []
        # Lines of endpoint_check.mismatches for this wheel's topics at its last check.
        self.mismatches: Tuple[str, ...] = ()
        # Each of its publishers' and subscriptions' own endpoint, once the graph shows it.
        self.endpoints: Dict[Any, endpoint_check.OwnEndpoint] = {}
        # Where the speed of the latest answered slip came from, for diagnostics.
        self.velocity_topic = f'{name}/velocity'
        self.velocity_stale = f'parameter speed ({name}/velocity stale)'
        self.speed_source = PARAMETER_SPEED
        # Slips waiting for their own stamp's load or speed (stamp order), the previous
        # slip's stamp, and the gaps in the slip stamps.
        self.held: List[HeldSlip] = []
        self.previous_slip_ns = 0
        self.slip_stamps = StampGaps()


class HeldSlip(NamedTuple):
    """A slip waiting (at most load_timeout) for the load and speed of its own stamp."""

    slip: conversion.SlipInput
    arrival_ns: int
    state: NodeState
    #: Stamp of the wheel's slip before it (for the due rule), 0 if none.
    previous_ns: int
    #: time.monotonic() after which it is answered with the load it can have.
    deadline_s: float


class QueuedSlip(NamedTuple):
    """An accepted slip message with a fresh load, waiting for its batch."""

    wheel: Wheel
    state: NodeState
    stamp_ns: int
    sample: batch.Sample
