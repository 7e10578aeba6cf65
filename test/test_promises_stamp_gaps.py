"""
Promises of the nodes' counter reading that a slip would break (issue 25).

counter_delta.py: the growth of the counters that grew, and a rate per second. Expected
values are counted here by hand. (StampGaps' own rules, the period from the shortest
confirmed interval since issue 23, are pinned in test/test_stamp_gaps.py.)
"""

from tire_force_node.node.counter_delta import growth_text, rate_text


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
