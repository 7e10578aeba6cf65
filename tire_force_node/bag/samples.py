"""
Model inputs from a bag, paired the way the node pairs them.

The node answers each slip message with its wheel's load and speed of its own stamp, else
the latest older ones; it stays silent when that load is more than ``load_timeout`` from the
slip by header stamps, and uses its ``speed`` parameter when that speed is more than
``velocity_timeout`` from it; and it drops a slip whose own load or speed was due and never
came, never answering it with another cycle's (``tire_force_node.messages.pairing``, the one
rule). Replayed in stamp order, the latest load and speed received before a slip are the
last ones stamped at or before it, so offline:

* lost: a slip whose own ``W/load`` or ``W/velocity`` was due and is missing from the bag
  (:func:`~tire_force_node.messages.pairing.lost_in_order`, the node's rule) is unpaired
  (counted, no sample);
* load: else the last ``W/load`` stamped at or before the slip; none, or one more than
  ``load_timeout`` older, makes the slip stale (counted, no sample);
* speed: the last ``W/velocity`` stamped at or before the slip and at most
  ``velocity_timeout`` older, else the node's ``speed`` parameter.

Both timeouts are rounded to whole ns as the node rounds them.

(The node falls back to arrival times for zero stamps; a bag of zero stamps is paired by
stamp here all the same.)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
from tire_force_node.bag.decode import TopicData
from tire_force_node.messages.conversion import NS_PER_S
from tire_force_node.messages.pairing import lost_in_order


@dataclass
class WheelSamples:
    """One wheel's model inputs (SI units), one per answered slip message, by stamp."""

    wheel: str
    stamp: np.ndarray
    slip_ratio: np.ndarray
    slip_angle: np.ndarray
    camber: np.ndarray
    normal_load: np.ndarray
    speed: np.ndarray
    #: Slip messages without a fresh load (no sample).
    stale: int = 0
    #: Slip messages whose own load or speed was due and is not in the bag (no sample).
    unpaired: int = 0

    def __len__(self) -> int:
        """Return the number of samples."""
        return int(self.stamp.size)

    def select(self, mask: np.ndarray) -> 'WheelSamples':
        """Return the samples where ``mask`` is true."""
        return WheelSamples(self.wheel, self.stamp[mask], self.slip_ratio[mask],
                            self.slip_angle[mask], self.camber[mask],
                            self.normal_load[mask], self.speed[mask], self.stale,
                            self.unpaired)


def latest_at_or_before(stamps: np.ndarray, when: np.ndarray) -> np.ndarray:
    """Return the index of the last ``stamps`` (sorted) entry at or before each ``when``, or -1."""
    return np.searchsorted(stamps, when, side='right') - 1


def pair_inputs(wheel: str, slip: TopicData, load: TopicData,
                velocity: Optional[TopicData], load_timeout_s: float,
                default_speed: float, velocity_timeout_s: float) -> WheelSamples:
    """
    Return the samples of ``wheel``: each slip with its load and speed (see module).

    ``load_timeout_s`` and ``velocity_timeout_s`` (s) and ``default_speed`` (m/s) are the
    node's parameters ``load_timeout``, ``velocity_timeout`` and ``speed``.
    """
    which = latest_at_or_before(load.stamp, slip.stamp)
    fresh = which >= 0
    fresh[fresh] = slip.stamp[fresh] - load.stamp[which[fresh]] <= _ns(load_timeout_s)
    speeds = velocity.stamp if velocity is not None else np.zeros(0, dtype=np.int64)
    # Decided first, as the node does: a lost one is unpaired, not stale.
    lost = unpaired_slips(slip.stamp, load.stamp, speeds, _ns(load_timeout_s),
                          _ns(velocity_timeout_s))
    stale = int(np.count_nonzero(~fresh & ~lost))
    answered = fresh & ~lost
    stamp = slip.stamp[answered]
    speed = np.full(stamp.size, float(default_speed))
    if velocity is not None and len(velocity):
        latest = latest_at_or_before(velocity.stamp, stamp)
        known = latest >= 0
        known[known] = (stamp[known] - velocity.stamp[latest[known]]
                        <= _ns(velocity_timeout_s))
        speed[known] = velocity.values['speed'][latest[known]]
    return WheelSamples(
        wheel, stamp, slip.values['slip_ratio'][answered],
        slip.values['slip_angle'][answered], slip.values['camber'][answered],
        load.values['normal_load'][which[answered]], speed,
        stale=stale, unpaired=int(np.count_nonzero(lost)))


def unpaired_slips(slip_stamps: np.ndarray, load_stamps: np.ndarray,
                   speed_stamps: np.ndarray, load_timeout_ns: int,
                   velocity_timeout_ns: int) -> np.ndarray:
    """
    Return which slips (sorted stamps, ns) the node drops as unpaired, by the node's rule.

    The wheel's load and speed stamps (sorted; no speeds: empty) and the node's timeouts
    (ns): :func:`~tire_force_node.messages.pairing.lost_in_order`.
    """
    if np.isin(slip_stamps, load_stamps).all() and np.isin(slip_stamps, speed_stamps).all():
        # Every slip with a load and a speed of its own stamp: the rule holds none of them
        # and loses none (no stream is open for it), whatever came before.
        return np.zeros(slip_stamps.size, dtype=bool)
    return np.array(lost_in_order(slip_stamps.tolist(), load_stamps.tolist(),
                                  speed_stamps.tolist(), load_timeout_ns,
                                  velocity_timeout_ns), dtype=bool).reshape(-1)


def _ns(timeout_s: float) -> int:
    """Return a timeout in s as whole ns, rounded as the node rounds it."""
    return int(round(timeout_s * NS_PER_S))


def match_stamps(samples: WheelSamples, other: TopicData) -> np.ndarray:
    """Return for each sample the index of ``other``'s message with the same stamp, or -1."""
    position = np.searchsorted(other.stamp, samples.stamp, side='left')
    inside = position < other.stamp.size
    found = np.full(samples.stamp.size, -1, dtype=np.int64)
    hit = inside.copy()
    hit[inside] = other.stamp[position[inside]] == samples.stamp[inside]
    found[hit] = position[hit]
    return found
