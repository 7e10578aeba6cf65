"""
Aligning a sensor stream (IMU, odometry) to the joint_states stamps: by stamp, not arrival.

The rule, for a query stamp t and a stream of samples sorted by header stamp, with the
stream's timeout T (integer nanoseconds throughout):

1. ``EXACT``: a sample stamped t exists: its values;
2. ``INTERPOLATED``: samples a < t < b around it, both within T of t: linear interpolation
   v_a + (v_b - v_a) (t - a) / (b - a);
3. ``HELD``: a sample a < t within T, but none after t within T (the stream's end, or a
   gap): a's values;
4. ``STALE`` otherwise (no sample at or before t within T): no output for t.

A causal stream (odometry with ``odom_alignment: latest``) skips rule 2: a sample after t
is never used, so the node never waits for one.

:func:`align` applies it to any number of query stamps at once. The offline tool calls it
with a whole stream; the node (:class:`LiveAligner`) with the one or two samples around the
stamp, after waiting (``max_wait``) for a sample at or after it: the same function on the
same samples, so the same numbers. Of samples with the same stamp the first one counts.
"""

from __future__ import annotations

import bisect
from typing import Any, Generic, List, NamedTuple, Optional, Tuple, TypeVar

import numpy as np

EXACT, INTERPOLATED, HELD, STALE = 0, 1, 2, 3
#: Name of each outcome, for counts and diagnostics.
OUTCOMES = ('exact', 'interpolated', 'held', 'stale')
#: How far back a live stream keeps samples, beyond its timeout, ns.
KEEP_NS = 1_000_000_000


def align(query_ns: np.ndarray, sample_ns: np.ndarray, values: np.ndarray,
          timeout_ns: int, causal: bool = False) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return (values at each query stamp, outcome of each) by the module's rule.

    :param query_ns: int64 stamps, shape (N,).
    :param sample_ns: int64 stamps of the stream, sorted ascending, no repeats, shape (M,).
    :param values: the stream's values, shape (M, K).
    :param timeout_ns: the stream's timeout T.
    :param causal: use no sample after a query stamp (EXACT, HELD or STALE only).
    :returns: (N, K) float array (NaN where STALE) and (N,) int array of outcomes.
    """
    query_ns = np.asarray(query_ns, dtype=np.int64)
    sample_ns = np.asarray(sample_ns, dtype=np.int64)
    values = np.asarray(values, dtype=float)
    values = values[:, None] if values.ndim == 1 else values
    count = len(sample_ns)
    if count == 0:
        return np.full((len(query_ns), values.shape[1]), np.nan), np.full(len(query_ns), STALE)
    after = np.searchsorted(sample_ns, query_ns, side='left')  # first sample >= t
    at = np.minimum(after, count - 1)
    before = np.maximum(after - 1, 0)
    exact = (after < count) & (sample_ns[at] == query_ns)
    has_before = (after > 0) & (query_ns - sample_ns[before] <= timeout_ns)
    has_after = (after < count) & (sample_ns[at] - query_ns <= timeout_ns)
    if causal:
        has_after &= exact
    outcome = np.full(len(query_ns), STALE)
    outcome[has_before] = HELD
    outcome[has_before & has_after] = INTERPOLATED
    outcome[exact] = EXACT
    span = (sample_ns[at] - sample_ns[before]).astype(float)
    weight = np.where(outcome == INTERPOLATED,
                      (query_ns - sample_ns[before]).astype(float) / np.where(
                          span > 0.0, span, 1.0), 0.0)
    low = values[before]
    result = low + weight[:, None] * (values[at] - low)
    result[exact] = values[at[exact]]
    result[outcome == STALE] = np.nan
    return result, outcome


def sorted_stream(stamp_ns: np.ndarray, values: np.ndarray
                  ) -> Tuple[np.ndarray, np.ndarray, int]:
    """
    Return (stamps, values, repeats) of a recorded stream sorted by stamp, for :func:`align`.

    Of samples with the same stamp the first (in recording order) is kept, as the node
    keeps the first that arrives; ``repeats`` counts the others.
    """
    stamp_ns = np.asarray(stamp_ns, dtype=np.int64)
    unique, first = np.unique(stamp_ns, return_index=True)
    return unique, np.asarray(values, dtype=float)[first], len(stamp_ns) - len(unique)


class SampleBuffer:
    """A live stream's recent samples, sorted by stamp (arrival order may differ)."""

    def __init__(self, timeout_ns: int, width: int, causal: bool = False) -> None:
        """Keep samples of ``width`` values for a stream with timeout ``timeout_ns``."""
        self.timeout_ns = timeout_ns
        self.width = width
        #: Use no sample after a query stamp (see :func:`align`): nothing to wait for.
        self.causal = causal
        self._stamps: List[int] = []
        self._rows: List[Tuple[float, ...]] = []

    @property
    def latest_ns(self) -> Optional[int]:
        """Return the newest stamp held, or None."""
        return self._stamps[-1] if self._stamps else None

    def add(self, stamp_ns: int, row: Tuple[float, ...]) -> bool:
        """
        Insert a sample in stamp order; return False (and drop it) for a repeated stamp.

        A sample older than the newest by more than the timeout is a backwards time jump
        (a looped bag, a simulator reset): the samples of the old time are forgotten.
        """
        if self._stamps and self._stamps[-1] - stamp_ns > self.timeout_ns:
            self.forget_after(stamp_ns)
        index = bisect.bisect_left(self._stamps, stamp_ns)
        if index < len(self._stamps) and self._stamps[index] == stamp_ns:
            return False
        self._stamps.insert(index, stamp_ns)
        self._rows.insert(index, row)
        # Drop what no query can use any more: older than the newest by far more than T.
        horizon = self._stamps[-1] - self.timeout_ns - KEEP_NS
        drop = bisect.bisect_left(self._stamps, horizon)
        if drop > 1:
            del self._stamps[:drop - 1]
            del self._rows[:drop - 1]
        return True

    def forget_after(self, stamp_ns: int) -> None:
        """Forget the samples stamped after ``stamp_ns`` (time jumped back to it)."""
        keep = bisect.bisect_right(self._stamps, stamp_ns)
        del self._stamps[keep:]
        del self._rows[keep:]

    def at(self, stamp_ns: int) -> Tuple[np.ndarray, int]:
        """
        Return (values, outcome) at ``stamp_ns`` by :func:`align`'s rule, on its neighbours.

        The rule written out for one stamp (numpy's per-call cost is most of a live cycle's
        alignment): the same operations in the same float64 order, so the same bits
        (asserted against :func:`align` in the tests).
        """
        stamps, rows, timeout = self._stamps, self._rows, self.timeout_ns
        index = bisect.bisect_left(stamps, stamp_ns)
        if index < len(stamps) and stamps[index] == stamp_ns:
            return np.array(rows[index], dtype=float), EXACT
        has_before = index > 0 and stamp_ns - stamps[index - 1] <= timeout
        if has_before and not self.causal and index < len(stamps) \
                and stamps[index] - stamp_ns <= timeout:
            before, after = stamps[index - 1], stamps[index]
            weight = float(stamp_ns - before) / float(after - before)
            return np.array([low + weight * (high - low) for low, high in
                             zip(rows[index - 1], rows[index])], dtype=float), INTERPOLATED
        if has_before:
            return np.array(rows[index - 1], dtype=float), HELD
        return np.full(self.width, np.nan), STALE


Payload = TypeVar('Payload')


class Released(NamedTuple):
    """A joint_states message whose IMU and odometry values are decided."""

    stamp_ns: int
    payload: Any
    imu: np.ndarray
    imu_outcome: int
    odom: np.ndarray
    odom_outcome: int
    waited_out: bool  # released by max_wait, not by samples at or after its stamp


class LiveAligner(Generic[Payload]):
    """
    The node's alignment: joint_states messages wait until IMU and odometry cover them.

    A message is decided once both streams hold a sample at or after its stamp (so the
    sample of the same stamp, or the one after it for interpolation, is there; a causal
    stream is not waited for), or
    ``max_wait_s`` after its arrival, whichever is first; messages are released in stamp
    order. Each message keeps the ``max_wait_s`` of its arrival (a message uses the
    parameters of its arrival: a change applies to the messages after it).
    """

    def __init__(self, imu: SampleBuffer, odom: SampleBuffer, max_wait_s: float,
                 max_pending: int = 1000) -> None:
        """Wait for ``imu`` and ``odom``; ``max_pending`` bounds the waiting messages."""
        self.imu = imu
        self.odom = odom
        self.max_wait_s = max_wait_s
        self.max_pending = max_pending
        # (stamp ns, deadline s, payload) in stamp order.
        self._pending: List[Tuple[int, float, Any]] = []

    def push(self, stamp_ns: int, arrival_s: float, payload: Payload) -> None:
        """Queue a joint_states message (stamp ns, arrival s on a steady clock)."""
        keys = [item[0] for item in self._pending]
        self._pending.insert(bisect.bisect_right(keys, stamp_ns),
                             (stamp_ns, arrival_s + self.max_wait_s, payload))

    @property
    def pending(self) -> int:
        """Return the number of messages waiting."""
        return len(self._pending)

    def release(self, now_s: float) -> List[Released]:
        """Return the messages that can be decided at ``now_s``, oldest stamp first."""
        released = []
        while self._pending:
            stamp, deadline, payload = self._pending[0]
            covered = all(s.causal or (s.latest_ns is not None and s.latest_ns >= stamp)
                          for s in (self.imu, self.odom))
            waited_out = now_s >= deadline
            if not (covered or waited_out or len(self._pending) > self.max_pending):
                break
            self._pending.pop(0)
            imu, imu_outcome = self.imu.at(stamp)
            odom, odom_outcome = self.odom.at(stamp)
            released.append(Released(stamp, payload, imu, imu_outcome, odom, odom_outcome,
                                     not covered))
        return released

    def forget_after(self, stamp_ns: int) -> int:
        """
        Drop what came before time jumped back to ``stamp_ns``; return the messages dropped.

        The waiting messages stamped after it, and the streams' samples after it by more
        than their timeout.
        """
        keep = [item for item in self._pending if item[0] <= stamp_ns]
        dropped = len(self._pending) - len(keep)
        self._pending = keep
        for stream in (self.imu, self.odom):
            stream.forget_after(stamp_ns + stream.timeout_ns)
        return dropped

    def next_deadline(self) -> Optional[float]:
        """Return when the oldest waiting message times out (steady s), or None."""
        return self._pending[0][1] if self._pending else None
