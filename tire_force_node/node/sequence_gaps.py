"""
Messages a subscription never saw, counted from their writers' publication sequence numbers.

Pure Python (no ROS). Every DDS writer numbers its messages 1, 2, 3, ...; rclpy hands the
number to a callback that takes the message info (``publication_sequence_number``). A
message lost anywhere on the way (on the wire, or dropped from a best-effort queue that
the node did not empty in time under load) leaves a gap in those numbers: an exact count,
whatever the stamps (jittered, irregular, unstamped) and from the first message on.

The info does not name the writer, so several writers on one topic (two joint_states
publishers, a bag played again: a new writer from 1) are told apart by their numbers: a
number continues the writer whose last number is the highest below it; one below every
writer's last is a new writer. What it miscounts: two writers whose numbers cross (a younger
writer overtaking an older one that still publishes) may count a gap that is the other
writer's; a writer idle for ``WRITERS`` others' arrivals is forgotten.
"""

from __future__ import annotations

from typing import List

#: Writers followed at once on one topic (the least recently heard is forgotten first).
WRITERS = 8


class SequenceGaps:
    """Count the messages missed between the publication sequence numbers received."""

    def __init__(self) -> None:
        """Start with no writer heard."""
        self.missed = 0
        # Each writer's last number, the most recently heard last.
        self._last: List[int] = []

    @property
    def heard(self) -> bool:
        """Say whether any numbered message was received."""
        return bool(self._last)

    def see(self, sequence: int) -> None:
        """Take the publication sequence number (>= 1) of a message received."""
        last = self._last
        if len(last) == 1 and last[0] < sequence:  # the usual case: one writer
            self.missed += sequence - last[0] - 1
            last[0] = sequence
            return
        below = [number for number in last if number < sequence]
        if below:
            previous = max(below)
            self.missed += sequence - previous - 1
            last.remove(previous)
        elif len(last) >= WRITERS:
            del last[0]
        last.append(sequence)
