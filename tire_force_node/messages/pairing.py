"""
Recent loads and speeds of one wheel, and the rule that pairs a slip with them.

Pure Python (no ROS), so the pairing rule is tested on its own. Times are integer
nanoseconds: header stamps as sent, arrival times on the node's clock.

Pairing rule (the same for loads and speeds, each with its own timeout): a slip is answered
with the received sample of its own header stamp when there is one among the last
``HISTORY`` received; otherwise with the one of the latest stamp not newer than the slip,
if it is at most ``timeout_ns`` older; otherwise it has none (a slip without a load is
stale; without a speed the node uses its ``speed`` parameter). When the slip or the latest
sample is unstamped (stamp zero), the latest sample is used if their arrival times are at
most ``timeout_ns`` apart.

Slip and load come on two topics, so a slip can be taken before the load of its own stamp
that was sent with it. :meth:`WheelInputs.due` says when that load (or speed) may still
come, so the node holds the slip until it comes (or a newer one, or ``load_timeout``
passes): when one is due by the slip's stamp, i.e. the slip's stamp is a whole number of the
loads' periods after the latest load, and at most the timeout after it (else the latest is
too old for it anyway). A stack whose loads come at a lower rate than its slips has a load
due only at the slips of the loads' stamps, so its other slips never wait. A held slip whose
own load never came (:meth:`WheelInputs.lost`: a gap in the loads' stamps where it was due)
is dropped, never answered with a load of another cycle, however many in a row were lost.

Stamps of one stream come in order; one older than the latest received is a backwards
time jump (a looped bag, a simulator reset): the samples newer than it are forgotten.

Offline (a bag, each stream known whole) :func:`lost_in_order` asks :func:`sample_lost`
the node's question with the histories the node has when it decides a held slip; the offline
pairing (``tire_force_node.bag.samples``) and the replay's expected answers call it, so a
bag is paired as the node pairs it, lost loads included.
"""

from __future__ import annotations

import bisect
from collections import deque
from dataclasses import dataclass
from typing import Deque, List, Optional, Sequence

#: Loads and speeds kept per wheel to find a slip's own stamp among.
HISTORY = 16
#: Intervals received before a stream's period is known (:func:`stream_period`).
PERIOD_INTERVALS = 4


@dataclass(frozen=True)
class Sample:
    """One received value: header stamp (ns, 0 = unstamped), arrival time (ns), value."""

    stamp_ns: int
    arrival_ns: int
    value: float


def pick(history: Deque[Sample], slip_stamp_ns: int, slip_arrival_ns: int,
         timeout_ns: int) -> Optional[Sample]:
    """Return the sample of ``history`` the pairing rule gives a slip, or ``None``."""
    if not history:
        return None
    latest = history[-1]
    if not slip_stamp_ns or not latest.stamp_ns:
        return latest if abs(slip_arrival_ns - latest.arrival_ns) <= timeout_ns else None
    best: Optional[Sample] = None
    for sample in reversed(history):
        if sample.stamp_ns == slip_stamp_ns:
            return sample
        if sample.stamp_ns < slip_stamp_ns and (best is None
                                                or sample.stamp_ns > best.stamp_ns):
            best = sample
    if best is None or slip_stamp_ns - best.stamp_ns > timeout_ns:
        return None
    return best


class WheelInputs:
    """The normal loads (N) and wheel-plane speeds (m/s) received lately for one wheel."""

    def __init__(self) -> None:
        """Start with no load and no speed received."""
        self.loads: Deque[Sample] = deque(maxlen=HISTORY)
        self.speeds: Deque[Sample] = deque(maxlen=HISTORY)

    @property
    def load(self) -> Optional[Sample]:
        """Return the latest load received, or ``None``."""
        return self.loads[-1] if self.loads else None

    @property
    def speed(self) -> Optional[Sample]:
        """Return the latest speed received, or ``None``."""
        return self.speeds[-1] if self.speeds else None

    def set_load(self, stamp_ns: int, arrival_ns: int, normal_load: float) -> bool:
        """Keep a newly received normal load Fz, N; return True after a time jump back."""
        return _append(self.loads, Sample(stamp_ns, arrival_ns, normal_load))

    def set_speed(self, stamp_ns: int, arrival_ns: int, speed: float) -> bool:
        """Keep a newly received wheel-plane speed u, m/s; return True after a jump back."""
        return _append(self.speeds, Sample(stamp_ns, arrival_ns, speed))

    def forget_after(self, stamp_ns: int) -> None:
        """Forget the loads and speeds stamped after ``stamp_ns`` (a time jump back)."""
        for history in (self.loads, self.speeds):
            _forget_after(history, stamp_ns)

    def lost(self, slip_stamp_ns: int, previous_slip_ns: int, load_timeout_ns: int,
             velocity_timeout_ns: int) -> bool:
        """
        Say whether the slip's own load or speed was lost on the way (a held slip's).

        Arguments as for :meth:`due`; see :func:`sample_lost`.
        """
        return (sample_lost(self.loads, slip_stamp_ns, previous_slip_ns, load_timeout_ns)
                or sample_lost(self.speeds, slip_stamp_ns, previous_slip_ns,
                               velocity_timeout_ns))

    def fresh_load(self, slip_stamp_ns: int, slip_arrival_ns: int,
                   timeout_ns: int) -> Optional[float]:
        """Return the load (N) the pairing rule gives this slip, or ``None`` (stale)."""
        return _value(pick(self.loads, slip_stamp_ns, slip_arrival_ns, timeout_ns))

    def fresh_speed(self, slip_stamp_ns: int, slip_arrival_ns: int,
                    timeout_ns: int) -> Optional[float]:
        """Return the speed (m/s) the pairing rule gives this slip, or ``None``."""
        return _value(pick(self.speeds, slip_stamp_ns, slip_arrival_ns, timeout_ns))

    def due(self, slip_stamp_ns: int, previous_slip_ns: int, load_timeout_ns: int,
            velocity_timeout_ns: int) -> bool:
        """
        Say whether a load or a speed of the slip's own stamp may still come (so wait).

        ``previous_slip_ns``: stamp of the wheel's previous slip, 0 if none; the timeouts
        (ns) are the node's ``load_timeout`` and ``velocity_timeout``. See
        :func:`sample_due`; with no speed received yet none is awaited (the velocity topic
        is optional), with no load yet one is.
        """
        return (sample_due(self.loads, slip_stamp_ns, previous_slip_ns, True,
                           load_timeout_ns)
                or sample_due(self.speeds, slip_stamp_ns, previous_slip_ns, False,
                              velocity_timeout_ns))


def sample_due(history: Deque[Sample], slip_stamp_ns: int, previous_slip_ns: int,
               when_empty: bool, timeout_ns: int) -> bool:
    """
    Say whether a sample of the slip's own stamp may still come into ``history``.

    No for an unstamped slip, when that sample is here, or when a newer one is (samples
    come in stamp order). Else yes when one is due at the slip's stamp: the latest
    sample's stamp plus a whole number of periods (the next sample, or one after samples
    lost on the way), within half the shorter of the samples' and the slips' periods for
    jitter: one slip per due sample; one or two periods always, more only while at most
    ``timeout_ns`` after the latest (later the latest is too old to answer the slip: it is
    stale, or gets the ``speed`` parameter). The period is :func:`stream_period`'s. So the
    slips between the samples of a slower stream never wait, nor, after two periods and
    ``timeout_ns``, those of a stream that stopped. While
    the period is not known (``PERIOD_INTERVALS`` intervals or fewer): yes;
    ``when_empty`` with no sample at all.
    """
    if not slip_stamp_ns:
        return False
    if not history:
        return when_empty
    latest = history[-1]
    if not latest.stamp_ns or latest.stamp_ns >= slip_stamp_ns:
        return False
    if any(sample.stamp_ns == slip_stamp_ns for sample in history):
        return False
    period = stream_period(history)
    if period <= 0:
        return True  # the period is not known yet
    return _on_grid(slip_stamp_ns - latest.stamp_ns, period, slip_stamp_ns, previous_slip_ns,
                    timeout_ns)


def _on_grid(offset_ns: int, period_ns: int, slip_stamp_ns: int, previous_slip_ns: int,
             timeout_ns: int) -> bool:
    """Say whether a slip ``offset_ns`` after the latest sample is at a due one's stamp."""
    slip_period = slip_stamp_ns - previous_slip_ns if previous_slip_ns else period_ns
    if slip_period <= 0:
        slip_period = period_ns
    tolerance = min(period_ns, slip_period) // 2
    periods = max(1, int(round(offset_ns / period_ns)))
    # The next two always (the next one, or the one after, may be on its way whatever the
    # timeout); more only within the timeout: after it the latest is too old anyway.
    return (periods <= 2 or offset_ns <= timeout_ns) and \
        abs(offset_ns - periods * period_ns) <= tolerance


def stream_period(history: Deque[Sample]) -> int:
    """
    Return a stream's period (ns), 0 while not known.

    The lower median of its last ``PERIOD_INTERVALS`` positive intervals (neither a dropped
    sample nor a late one moves it much); not known with ``PERIOD_INTERVALS`` intervals or
    fewer.
    """
    if len(history) <= PERIOD_INTERVALS:
        return 0
    recent = [history[i].stamp_ns - history[i - 1].stamp_ns
              for i in range(len(history) - PERIOD_INTERVALS, len(history))]
    positive = sorted(d for d in recent if d > 0)
    return positive[(len(positive) - 1) // 2] if positive else 0


def sample_lost(history: Deque[Sample], slip_stamp_ns: int, previous_slip_ns: int,
                timeout_ns: int) -> bool:
    """
    Say whether the sample a held slip was waiting for was lost on the way.

    Of the samples before the slip's stamp the latest, ``before``, is the pairing rule's
    answer unless the one after it was due at the slip's stamp (:func:`sample_due` on the
    samples up to ``before``, their period) and did not come: none came after ``before``,
    or the first that did is more than 1.5 of those periods after it (a gap in the stamps).
    ``timeout_ns`` as for :func:`sample_due`. Then the slip has no sample of its own cycle
    and must not be answered with ``before``. Never for a slip with a sample of its own
    stamp, nor while the stream's period is not known.
    """
    if not slip_stamp_ns or any(sample.stamp_ns == slip_stamp_ns for sample in history):
        return False
    earlier = deque(sample for sample in history if sample.stamp_ns < slip_stamp_ns)
    period = stream_period(earlier)
    if period <= 0 or not earlier[-1].stamp_ns or not _on_grid(
            slip_stamp_ns - earlier[-1].stamp_ns, period, slip_stamp_ns, previous_slip_ns,
            timeout_ns):
        return False  # period not known, or no sample due at the slip's stamp
    before = earlier[-1]
    after = min((s.stamp_ns for s in history if s.stamp_ns > slip_stamp_ns), default=None)
    return after is None or 2 * (after - before.stamp_ns) > 3 * period


def lost_in_order(slip_stamps: Sequence[int], load_stamps: Sequence[int],
                  speed_stamps: Sequence[int], load_timeout_ns: int,
                  velocity_timeout_ns: int) -> List[bool]:
    """
    Say for each slip whether the node drops it as unpaired: a wheel's streams known whole.

    All stamps in ns, sorted (a bag's wheel: its slips, loads and speeds). Sent in stamp
    order (loads and speeds before the slips of a stamp), the node holds a slip while a
    load or speed of its stamp is due (:meth:`WheelInputs.due`), and behind the wheel's
    slips held before it; it decides it when none is (the first sample after it of each
    stream it waits for has come, or ``load_timeout`` passed when none does), with the last
    ``HISTORY`` samples of each stream received by then: :meth:`WheelInputs.lost` is asked
    with those, as the node asks it.
    """
    streams = [(list(load_stamps), set(load_stamps), True, load_timeout_ns),
               (list(speed_stamps), set(speed_stamps), False, velocity_timeout_ns)]
    lost: List[bool] = []
    previous, decided = 0, 0
    for slip in slip_stamps:
        decide = slip if decided <= slip else decided  # behind a held one
        # A stream with the slip's own sample neither holds it nor lost it (checked fast).
        open_streams = [s for s in streams if slip not in s[1]]
        for stamps, _, when_empty, timeout_ns in open_streams:
            after = bisect.bisect_right(stamps, slip)
            if sample_due(_window(stamps, after), slip, previous, when_empty, timeout_ns):
                decide = max(decide, stamps[after] if after < len(stamps) else _NEVER)
        lost.append(any(
            sample_lost(_window(stamps, bisect.bisect_right(stamps, decide)), slip, previous,
                        timeout_ns) for stamps, _, _, timeout_ns in open_streams))
        previous, decided = slip, decide
    return lost


#: A decision time after every stamp: no sample came to decide it (load_timeout did).
_NEVER = 2 ** 63


def _window(stamps: Sequence[int], end: int) -> Deque[Sample]:
    """Return the last ``HISTORY`` of ``stamps[:end]`` as samples (the node's history)."""
    return deque(Sample(int(stamp), 0, 0.0) for stamp in stamps[max(0, end - HISTORY):end])


def _append(history: Deque[Sample], sample: Sample) -> bool:
    jumped = bool(history) and 0 < sample.stamp_ns < history[-1].stamp_ns
    if jumped:
        _forget_after(history, sample.stamp_ns)
    history.append(sample)
    return jumped


def _forget_after(history: Deque[Sample], stamp_ns: int) -> None:
    kept = [sample for sample in history if sample.stamp_ns <= stamp_ns]
    history.clear()
    history.extend(kept)


def _value(sample: Optional[Sample]) -> Optional[float]:
    return None if sample is None else sample.value
