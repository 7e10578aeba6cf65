"""
Promises of the nodes' stamp watching and counter reading that a slip would break (issue 25).

tire_force_node/node/stamp_gaps.py: an interval over 1.5 periods means
``round(interval / period) - 1`` messages missed, the period the lower median of the last 4
intervals; repeats and unstamped messages are left out; a stamp older than the one before
is a jump back, after which the period is learnt afresh. counter_delta.py: the growth of
the counters that grew, and a rate per second. Expected values are counted here by hand.
"""

import pytest
from tire_force_node.node.counter_delta import growth_text, rate_text
from tire_force_node.node.stamp_gaps import StampGaps

MS = 1_000_000


def watch(intervals_ms, start_ms=1000):
    """Return a StampGaps that saw stamps ``start_ms`` then after each of ``intervals_ms``."""
    gaps = StampGaps()
    stamp = start_ms * MS
    assert not gaps.see(stamp)
    for interval in intervals_ms:
        stamp += interval * MS
        assert not gaps.see(stamp)
    return gaps


def test_no_period_before_four_intervals_and_the_lower_median_after():
    assert watch([10, 10, 10]).period_ns() == 0
    assert watch([10, 10, 10, 10]).period_ns() == 10 * MS
    # Intervals 10, 20, 10, 20: the lower median is 10 (the upper would be 20).
    assert watch([10, 20, 10, 20]).period_ns() == 10 * MS
    # The last 4 only: the early 50s are forgotten.
    assert watch([50, 50, 10, 10, 10, 10]).period_ns() == 10 * MS


@pytest.mark.parametrize('interval, missed', [
    (10, 0), (14, 0),  # under 1.5 periods: jitter, nothing lost
    (16, 1), (20, 1),  # one lost (round(1.6) - 1)
    (29, 2), (31, 2), (50, 4)])
def test_an_interval_over_one_and_a_half_periods_counts_the_messages_between(interval, missed):
    gaps = watch([10, 10, 10, 10, interval])
    assert gaps.missed == missed and gaps.jumps == 0


def test_a_repeated_or_unstamped_message_is_no_interval():
    gaps = watch([10, 10, 10, 10])
    last = gaps.previous_ns
    # Repeated twice (a publisher re-sending, a clock that stalls) and one unstamped.
    assert not gaps.see(last) and not gaps.see(last) and not gaps.see(0)
    assert gaps.period_ns() == 10 * MS and gaps.missed == 0
    assert not gaps.see(last + 20 * MS) and gaps.missed == 1


def test_a_jump_back_is_counted_and_the_period_is_learnt_afresh():
    gaps = watch([10, 10, 10, 10])
    assert gaps.see(500 * MS) and gaps.jumps == 1 and gaps.period_ns() == 0
    # The new time runs at 40 ms: no loss read against the old 10 ms period.
    for k in range(1, 4):
        assert not gaps.see((500 + 40 * k) * MS)
    assert gaps.missed == 0 and gaps.period_ns() == 0
    assert not gaps.see((500 + 160) * MS)
    assert gaps.period_ns() == 40 * MS and gaps.missed == 0


class Counters:
    def __init__(self, **values):
        self.__dict__.update(values)


def test_the_growth_names_only_the_counters_that_grew_and_the_rate_is_per_second():
    before = Counters(stale_imu=3, rejected=1, time_jumps=0, slip=100)
    now = Counters(stale_imu=5, rejected=1, time_jumps=1, slip=150)
    assert growth_text(now, before, ('stale_imu', 'rejected', 'time_jumps')) == \
        '2 stale imu, 1 time jumps'
    assert growth_text(before, before, ('stale_imu', 'rejected')) == ''
    assert rate_text(now, before, 'slip', 2.0) == '25.0'
    assert rate_text(now, before, 'slip', 0.0) == 'nan'
