"""
Inputs lost on the way, counted from their writers' publication sequence numbers.

``node.sequence_gaps`` alone (hand-counted cases), then through ``node.stamp_gaps``: once
numbers come, they count what is missed whatever the stamps; the stamps still say when
time jumped back.
"""

import random

from tire_force_node.node.sequence_gaps import SequenceGaps, WRITERS
from tire_force_node.node.stamp_gaps import StampGaps

MS = 1_000_000
T0 = 1_000 * 1_000 * MS
P = 10 * MS


def counted(numbers):
    gaps = SequenceGaps()
    for number in numbers:
        gaps.see(number)
    return gaps.missed


def test_one_writer_each_number_not_received_is_one_missed():
    assert counted(range(1, 101)) == 0
    # 5 lost, then 20..29 lost (a queue overflowing under load), then 99.
    received = [n for n in range(1, 101) if n != 5 and not 20 <= n < 30 and n != 99]
    assert counted(received) == 12
    # Counted from the first number received: a node started late misses nothing.
    assert counted(range(500, 510)) == 0


def test_two_interleaved_writers_are_followed_apart():
    # Writer A from 1000, writer B (started later) from 1; A loses 1003, B loses 3 and 4.
    a = [1000, 1001, 1002, 1004, 1005]
    b = [1, 2, 5, 6, 7]
    interleaved = [x for pair in zip(a, b) for x in pair]
    assert counted(interleaved) == 1 + 2


def test_a_bag_played_again_is_a_new_writer_not_a_loss():
    # The first play's writer numbered 1..300, the second play's starts at 1 again.
    assert counted([*range(1, 301), *range(1, 301)]) == 0
    # And losses in the second play count: 10 and 11.
    assert counted([*range(1, 301), *range(1, 10), *range(12, 50)]) == 2


def test_up_to_writers_writers_are_followed_the_least_recent_beyond_is_forgotten():
    # WRITERS writers started in turn, each below all the others (a new writer each), then
    # each's next number: nothing missed.
    starts = [100 * (WRITERS - k) for k in range(WRITERS)]
    assert counted([*starts, *(n + 1 for n in starts)]) == 0
    # One writer more: the first (the highest numbers) is forgotten, its next number then
    # continues the highest below it, the second writer's: the gap between counted (the
    # documented miscount of more writers than followed).
    extra = [*starts, 50, starts[0] + 1]
    assert counted(extra) == starts[0] + 1 - starts[1] - 1


def test_numbers_count_losses_whatever_the_stamps():
    # Stamps at random times (send-time stamps on a busy machine): the stamps alone cannot
    # tell a late message from a lost one; the numbers can. 300 messages, 62 lost.
    rng = random.Random(4)
    stamps = [T0]
    for _ in range(299):
        stamps.append(stamps[-1] + int(P * rng.uniform(0.2, 2.4)))
    lost = set(rng.sample(range(1, 299), 62))
    gaps = StampGaps()
    for number, stamp in enumerate(stamps, start=1):
        if number - 1 not in lost:
            assert not gaps.see(stamp, number)
    assert (gaps.missed, gaps.jumps) == (62, 0)
    # Nothing lost, stamps jittered by up to 0.6 of a period: none missed.
    gaps = StampGaps()
    for number in range(1, 301):
        gaps.see(T0 + number * P + int(P * rng.uniform(-0.6, 0.6)) // 2, number)
    assert gaps.missed == 0


def test_with_numbers_a_gap_in_the_stamps_is_no_loss_and_jumps_are_still_seen():
    gaps = StampGaps()
    # Stamps 0..9 then 20..29: the writer published no message between (its numbers are
    # consecutive), so nothing was lost on the way.
    stamps = [T0 + k * P for k in [*range(10), *range(20, 30)]]
    jumped = [gaps.see(stamp, number) for number, stamp in enumerate(stamps, start=1)]
    assert (gaps.missed, any(jumped)) == (0, False)
    # A stamp 5 s back from the same writer: a time jump, one number skipped: one missed.
    assert gaps.see(T0 - 5_000 * MS, len(stamps) + 2)
    assert (gaps.missed, gaps.jumps) == (1, 1)
    # Without numbers (sequence 0) the stamps count the same gap.
    unnumbered = StampGaps()
    for stamp in stamps:
        unnumbered.see(stamp)
    assert unnumbered.missed == 10


def test_a_rejected_message_is_received_no_gap_in_the_numbers():
    gaps = StampGaps()
    for number in range(1, 6):
        gaps.see(T0 + number * P, number)
    gaps.see(0, 6)  # unstamped: rejected by the node, but it came
    gaps.see(T0 + 7 * P, 7)
    assert gaps.missed == 0
