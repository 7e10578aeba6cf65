"""
One input stream watched for what the node never saw (messages lost) and for jumps back in time.

Pure Python (no ROS). Under load a best-effort input loses messages on the way, which no
callback sees. Where the middleware numbers its messages (rclpy's message info: the
writer's publication sequence number), the gaps in those numbers count them exactly
(:mod:`tire_force_node.node.sequence_gaps`). Without numbers, the stamps count them: a
stream from one publisher comes in stamp order at a steady rate, and lost messages
show as gaps: an interval of more than 1.5 periods between two stamps received means
``round(interval / period) - 1`` messages missed.

The period is read from the last ``WINDOW`` (64) intervals received, which under heavy loss are
mostly gaps themselves (at a third received, most are 2, 3 or more periods): so not their
median, which then reads a gap as the period and counts little, but their shortest
(:func:`period_of`: the mean of those up to 1.5 times the shortest, so stamp jitter up to a
tenth of the period cancels).
It is known after ``PERIOD_INTERVALS`` (8) intervals; the gaps among those first intervals
are counted once it is. A stream that speeds up is followed after two shorter intervals;
one that slows down reads as losing messages until ``WINDOW`` intervals of its new rate
have come (a slower rate and a regular loss look alike). A stamp older than the previous
one is a backwards time jump (a looped bag, a simulator reset, ``/clock`` restarting):
counted, the node resets what it holds from the old time; the period is kept (the same
stream, the same rate).

What it cannot count: messages of a stream stamped at no steady rate (over a quarter of the
intervals no whole number of periods within a quarter of one: nothing counted); messages
lost before the first stamp received or after the last one; a stream that speeds up and
loses one of its first two messages at the new rate (the gap is one period of the old
rate); a message lost at a time jump (the intervals across it are not known).
"""

from __future__ import annotations

from collections import deque
from typing import Deque, List, Sequence

from tire_force_node.node.sequence_gaps import SequenceGaps

#: Intervals received before the period is known (their gaps counted then): enough to
#: tell a steady rate from none.
PERIOD_INTERVALS = 8
#: Latest intervals the period is read from: long, since at 40 % received a bursty loss
#: can leave 16 intervals in a row without one of a single period.
WINDOW = 64


class StampGaps:
    """Count the messages missed (by sequence numbers, else stamps), and the jumps back."""

    def __init__(self) -> None:
        """Start with no stamp seen."""
        self.previous_ns = 0
        self._stamp_missed = 0
        self._sequences = SequenceGaps()
        self.jumps = 0
        self._intervals: Deque[int] = deque(maxlen=WINDOW)
        # Intervals received before the period was known: counted when it is.
        self._uncounted: List[int] = []
        # period_of the window, read again only when an interval is no single period of
        # it (a gap, a faster stream) or every WINDOW intervals (a slower one): cheap
        # while nothing is lost.
        self._period = 0
        self._since_read = 0

    def period_ns(self) -> int:
        """Return the stream's period (ns); 0 before PERIOD_INTERVALS intervals, or none."""
        if len(self._intervals) < PERIOD_INTERVALS:
            return 0
        period = period_of(self._intervals)
        return period if steady(self._intervals, period) else 0

    @property
    def missed(self) -> int:
        """Return the messages missed: by their sequence numbers once any came with one."""
        return self._sequences.missed if self._sequences.heard else self._stamp_missed

    def see(self, stamp_ns: int, sequence: int = 0) -> bool:
        """
        Take a received stamp and its publication sequence number; True: time jumped back.

        ``sequence`` 0: none known (the stamps then count what is missed). Unstamped
        messages (0) and repeats of the previous stamp count no gap and no jump.
        """
        if sequence > 0:
            self._sequences.see(sequence)
        if not stamp_ns or stamp_ns == self.previous_ns:
            return False
        previous, self.previous_ns = self.previous_ns, stamp_ns
        if not previous:
            return False
        if stamp_ns < previous:
            self.jumps += 1
            return True
        if self._sequences.heard:  # counted exactly by the numbers
            return False
        interval = stamp_ns - previous
        self._intervals.append(interval)
        if len(self._intervals) < PERIOD_INTERVALS:
            self._uncounted.append(interval)  # counted once the period is known
            return False
        self._since_read += 1
        period = self._period
        if period <= 0 or self._since_read >= WINDOW or 2 * interval > 3 * period or \
                3 * interval < 2 * period:
            period = self._period = self.period_ns()
            self._since_read = 0
        if period:  # else stamped at no steady rate: nothing known to be missed
            self._stamp_missed += sum(missed_in(d, period) for d in [*self._uncounted, interval])
        self._uncounted.clear()
        return False


def period_of(intervals: Sequence[int]) -> int:
    """
    Return the period (ns) of a stream from intervals (ns) between samples received, or 0.

    Under loss the intervals are whole numbers of periods, most of them more than one when
    few come (at a third received, mostly 2 or 3): the period is the shortest, not the
    median (which would read a gap as the period): the shortest that another interval
    confirms (one up to 1.5 times it, the bound of a gap), so a single odd stamp (1 ns
    after the one before, say) is no period. Those up to 1.5 times it are averaged, so
    stamp jitter up to a tenth of the period cancels. Non-positive intervals are left out.
    """
    ordered = sorted(d for d in intervals if d > 0)
    for index, shortest in enumerate(ordered[:-1]):
        if 2 * ordered[index + 1] <= 3 * shortest:
            near = [d for d in ordered[index:] if 2 * d <= 3 * shortest]
            return int(round(sum(near) / len(near)))
    return 0


def steady(intervals: Sequence[int], period_ns: int) -> bool:
    """
    Say whether a stream has a steady rate: 3/4 of its intervals whole numbers of periods.

    Within a quarter period (stamp jitter up to an eighth of it); a stream stamped at no
    steady rate gets no count (its shortest interval is no period of the others).
    """
    if period_ns <= 0:
        return False
    whole = sum(1 for d in intervals if 4 * abs(d - round(d / period_ns) * period_ns)
                <= period_ns)
    return 4 * whole >= 3 * len(intervals)


def missed_in(interval_ns: int, period_ns: int) -> int:
    """Return the messages missed in an interval between two received: 0 up to 1.5 periods."""
    if 2 * interval_ns <= 3 * period_ns:
        return 0
    return int(round(interval_ns / period_ns)) - 1
