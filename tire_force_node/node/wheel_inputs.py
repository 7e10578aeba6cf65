"""
Latest load and speed of one wheel, and the rule that decides whether they are fresh.

Pure Python (no ROS), so the stale rule is tested on its own. Times are integer
nanoseconds: header stamps as sent, arrival times on the node's clock.

Stale rule: a slip sample is answered with the wheel's latest load only when the two are
at most ``timeout_ns`` apart, measured between the header stamps, or between the arrival
times when either stamp is zero (an unstamped message). With no load yet it is stale. The
latest speed is used by the same rule with its own timeout; a stale or missing speed makes
the node fall back to its ``speed`` parameter (the slip is still answered).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional


@dataclass(frozen=True)
class Sample:
    """One received value: header stamp (ns, 0 = unstamped), arrival time (ns), value."""

    stamp_ns: int
    arrival_ns: int
    value: float


def age_ns(slip_stamp_ns: int, slip_arrival_ns: int, other: Sample) -> int:
    """Return how far apart a slip and another sample are, ns, by the stale rule."""
    if slip_stamp_ns and other.stamp_ns:
        return abs(slip_stamp_ns - other.stamp_ns)
    return abs(slip_arrival_ns - other.arrival_ns)


class WheelInputs:
    """The latest normal load (N) and wheel-plane speed (m/s) received for one wheel."""

    def __init__(self) -> None:
        """Start with no load and no speed received."""
        self.load: Optional[Sample] = None
        self.speed: Optional[Sample] = None

    def set_load(self, stamp_ns: int, arrival_ns: int, normal_load: float) -> None:
        """Keep a newly received normal load Fz, N."""
        self.load = Sample(stamp_ns, arrival_ns, normal_load)

    def set_speed(self, stamp_ns: int, arrival_ns: int, speed: float) -> None:
        """Keep a newly received wheel-plane speed u, m/s."""
        self.speed = Sample(stamp_ns, arrival_ns, speed)

    def fresh_load(self, slip_stamp_ns: int, slip_arrival_ns: int,
                   timeout_ns: int) -> Optional[float]:
        """Return the latest load (N) if it is fresh for this slip sample, else ``None``."""
        return _fresh(self.load, slip_stamp_ns, slip_arrival_ns, timeout_ns)

    def fresh_speed(self, slip_stamp_ns: int, slip_arrival_ns: int,
                    timeout_ns: int) -> Optional[float]:
        """Return the latest speed (m/s) if it is fresh for this slip sample, else ``None``."""
        return _fresh(self.speed, slip_stamp_ns, slip_arrival_ns, timeout_ns)


def _fresh(sample: Optional[Sample], slip_stamp_ns: int, slip_arrival_ns: int,
           timeout_ns: int) -> Optional[float]:
    """Return the value of ``sample`` if it is within ``timeout_ns`` of the slip, else None."""
    if sample is None or age_ns(slip_stamp_ns, slip_arrival_ns, sample) > timeout_ns:
        return None
    return sample.value
