"""
Inputs the node never saw, counted from the gaps in the stamps it did (``node.stamp_gaps``).

Each case's count is worked out by hand: a stream of period P (here 10 ms) whose messages
``k`` (stamp ``k * P``) were received only at the listed ``k``; every ``k`` between the
first and the last received that is not listed is one message missed.
"""

import numpy as np
import pytest
from tire_force_node.node.stamp_gaps import missed_in, PERIOD_INTERVALS, StampGaps, WINDOW

MS = 1_000_000
T0 = 1_000 * 1_000 * MS
P = 10 * MS


def watch(stamps):
    gaps = StampGaps()
    jumped = [gaps.see(stamp) for stamp in stamps]
    return gaps, jumped


def received(ks, period=P, start=T0):
    return [start + k * period for k in ks]


def test_a_steady_stream_misses_nothing_and_single_gaps_are_counted():
    gaps, _ = watch(received(range(20)))
    assert (gaps.missed, gaps.jumps, gaps.period_ns()) == (0, 0, P)
    # 10 and 15, 16, 17 lost: 1 + 3.
    gaps, _ = watch(received([*range(10), *range(11, 15), *range(18, 25)]))
    assert gaps.missed == 4


def test_heavy_loss_a_third_received_every_one_never_seen_is_counted():
    # After five in a row, the stream loses two of three (as the 27-36 % received):
    # gaps of 3, 3, 2, 3, 3, 3, 2, 3, 3, 3 periods -> 2+2+1+2+2+2+1+2+2+2 = 18 missed
    # (= 33 stamps from 0 to 32, 15 received). Most intervals are gaps, so their median
    # reads 2 or 3 periods and counted 5 of the 18.
    ks = [0, 1, 2, 3, 4, 7, 10, 12, 15, 18, 21, 23, 26, 29, 32]
    gaps, _ = watch(received(ks))
    assert gaps.missed == 18 == (ks[-1] - ks[0] + 1) - len(ks)
    # Block after block of ten gaps and two one-period intervals: gaps of 2 and 3 periods
    # are all counted (2 * 7 + 1 * 3 per block).
    ks = list(range(5))
    for step in (3, 2, 3, 3, 2, 3, 3, 3, 2, 3, 1, 1) * 4:
        ks.append(ks[-1] + step)
    gaps, _ = watch(received(ks))
    assert gaps.missed == (ks[-1] - ks[0] + 1) - len(ks) == 4 * (2 * 7 + 1 * 3)


def test_a_long_run_of_gaps_without_one_single_period_interval_is_counted():
    # As measured live at 40 % received (bursty): after ten single periods, 40 gaps of
    # 2 to 7 periods in a row (5 + 1 + 2 + 3 + 4 + 5 + 6 missed each seven) and then
    # single periods again: 40 // 7 * 26 + (1 + 2 + 3 + 4 + 5) = 145 missed. A window of
    # 16 intervals lost the period within the run and stopped counting (the median sooner).
    ks = list(range(10))
    for i in range(40):
        ks.append(ks[-1] + (6, 2, 3, 4, 5, 6, 7)[i % 7])
    ks += [ks[-1] + 1 + i for i in range(10)]
    gaps, _ = watch(received(ks))
    assert gaps.missed == (ks[-1] - ks[0] + 1) - len(ks) == 40 // 7 * 26 + 15


def test_several_consecutive_losses_at_the_very_start_are_counted():
    # The period is not known before PERIOD_INTERVALS intervals: the gaps among the first
    # ones are counted once it is. 1, 2 lost (2); then 1 lost (1).
    assert PERIOD_INTERVALS == 8
    gaps, _ = watch(received([0, 3, *range(4, 12)]))
    assert gaps.missed == 2
    gaps, _ = watch(received([0, 1, 3, *range(4, 12)]))
    assert gaps.missed == 1
    # Before the period is known nothing is counted yet; at the eighth interval all are.
    gaps, _ = watch(received([0, 4, 5, 6, 7, 8, 9, 10]))
    assert gaps.missed == 0 and gaps.period_ns() == 0
    gaps.see(T0 + 11 * P)
    assert gaps.missed == 3 and gaps.period_ns() == P


def test_a_stream_that_speeds_up_is_followed_after_two_of_its_new_intervals():
    # 20 ms for ten messages, then 10 ms from 190 ms on. A loss in the first two new
    # intervals is one old period (not counted: docs/node.md); 220 ms lost (1), then 250
    # and 260 ms (2) are counted.
    stamps = [T0 + k * 20 * MS for k in range(10)]
    stamps += [T0 + t * MS for t in (190, 200, 210, 230, 240, 270, 280)]
    gaps, _ = watch(stamps)
    assert (gaps.missed, gaps.period_ns()) == (3, 10 * MS)


def test_a_loss_right_after_a_jump_back_in_time_is_counted():
    # 0..7 received; the bag loops back 5 s: 0, 1, 2, 3 received, 4 lost, 5, 6 (1 missed).
    stamps = received(range(8)) + received([0, 1, 2, 3, 5, 6], start=T0 - 5_000 * MS)
    gaps, jumped = watch(stamps)
    assert (gaps.missed, gaps.jumps) == (1, 1)
    assert jumped.count(True) == 1 and jumped[8]
    # Lost at the jump itself: the last before and the first after are not known to be
    # one period apart: not counted (the docs say so).
    stamps = received(range(8)) + received([2, 3, 4, 5], start=T0 - 5_000 * MS)
    assert watch(stamps)[0].missed == 0


def test_stamp_jitter_is_averaged_out_of_the_period():
    # 10 ms with up to 0.6 ms of jitter (shortest interval 8.8 ms); 20 and 40..47 lost:
    # 1 + 8. By the shortest interval alone the 9-period gap (90.1 ms) would be 10 periods.
    jitter = [0.0, 0.6, -0.6, 0.3, -0.3, 0.2, -0.2] * 10
    ks = [k for k in range(60) if k != 20 and not 40 <= k <= 47]
    stamps = [T0 + k * P + int(jitter[k % 7] * MS) for k in ks]
    gaps, _ = watch(stamps)
    assert gaps.missed == 9
    assert abs(gaps.period_ns() - P) < MS // 10
    shortest = min(b - a for a, b in zip(stamps, stamps[1:]))
    assert missed_in(stamps[ks.index(48)] - stamps[ks.index(39)], shortest) == 9


def test_a_stream_at_no_steady_rate_is_counted_nothing():
    # Intervals of 7 and 17 ms in turn: 17 ms is no whole number of 7 ms periods (the
    # median, 7 ms, counted every 17 ms interval as one lost).
    stamps = np.cumsum([T0] + [7 * MS, 17 * MS] * 50).tolist()
    gaps, _ = watch(stamps)
    assert (gaps.missed, gaps.period_ns()) == (0, 0)


def test_one_odd_stamp_is_no_period():
    # A stamp 1 ns after the one before (a driver's glitch) among 10 ms intervals: the
    # shortest interval alone would read each later 10 ms as ten million lost.
    stamps = received(range(20))
    stamps.insert(10, stamps[9] + 1)
    gaps, _ = watch(stamps + received(range(21, 30)))
    assert (gaps.missed, gaps.period_ns()) == (1, P)


def test_unstamped_and_repeated_stamps_are_left_out():
    stamps = received(range(6))
    stamps[3:3] = [0, stamps[2]]  # unstamped, then a repeat of the one before
    gaps, _ = watch(stamps)
    assert (gaps.missed, gaps.jumps) == (0, 0)


def test_a_stream_that_slows_down_reads_as_losing_until_the_window_has_its_new_rate():
    # What it cannot tell (docs/node.md): half the rate looks like every other one lost,
    # until the window holds one old interval only (no period alone): WINDOW - 2 counted.
    ks = list(range(10)) + [9 + 2 * i for i in range(1, 3 * WINDOW)]
    gaps, _ = watch(received(ks))
    assert gaps.missed == WINDOW - 2
    assert gaps.period_ns() == 2 * P


@pytest.mark.parametrize('interval, missed', [(P, 0), (3 * P // 2, 0), (3 * P // 2 + 1, 1),
                                              (2 * P, 1), (5 * P, 4), (5 * P + 4 * MS, 4)])
def test_missed_in_one_interval(interval, missed):
    assert missed_in(interval, P) == missed
