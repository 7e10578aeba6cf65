"""
A slip meets the load of its own stamp: the pairing rule, the node's wait, the replay.

The rule is pure Python (``messages.pairing``); the offline pairing (``bag.samples``) must
give the same sample for every slip; the node holds a slip whose own load is due and was
taken after it; ``tire_force_replay`` counts the slips that met a load of another stamp.
"""

import re
import time

from bag_test_utils import make_drive_bag, NS
from node_test_utils import (load_msg, node_and_probe, slip_msg, spin_for, spin_until,
                             start_node, stop_process)
import numpy as np
import pytest
from tire_force_node.bag.decode import TopicData
from tire_force_node.bag.samples import pair_inputs
from tire_force_node.messages.pairing import HISTORY, PERIOD_INTERVALS, WheelInputs
from tire_force_node.replay import replay

MS = 1_000_000
T0 = 100 * NS
#: The node's default load_timeout and velocity_timeout, ns.
TIMEOUTS = (NS // 10, NS // 2)


# The rule --------------------------------------------------------------------------------

def test_own_stamp_wins_over_a_later_load():
    inputs = WheelInputs()
    inputs.set_load(T0, 0, 4000.0)
    inputs.set_load(T0 + 10 * MS, 0, 5000.0)
    assert inputs.fresh_load(T0, 0, NS // 10) == 4000.0  # its own, not the latest
    assert inputs.fresh_load(T0 + 5 * MS, 0, NS // 10) == 4000.0  # latest not newer
    assert inputs.fresh_load(T0 - 1, 0, NS // 10) is None  # every load is newer: stale
    assert inputs.fresh_load(T0 + 110 * MS + 1, 0, NS // 10) is None  # too old


def test_history_holds_the_last_loads_only():
    inputs = WheelInputs()
    for k in range(HISTORY + 1):
        inputs.set_load(T0 + k * MS, 0, 1000.0 + k)
    assert inputs.fresh_load(T0 + MS, 0, NS) == 1001.0
    assert inputs.fresh_load(T0, 0, NS) is None  # pushed out: only newer loads are left


def test_a_load_is_due_only_at_the_slips_of_the_loads_stamps():
    # Loads and slips at 100 Hz, same stamps: the next slip's own load is due.
    inputs = WheelInputs()
    for k in range(-PERIOD_INTERVALS, 2):  # the period is known after a few loads
        inputs.set_load(T0 + k * 10 * MS, 0, 4000.0)
    assert inputs.due(T0 + 20 * MS, T0 + 10 * MS, *TIMEOUTS)
    assert not inputs.due(T0 + 10 * MS, T0, *TIMEOUTS)  # here already
    assert not inputs.due(T0 + 5 * MS, T0, *TIMEOUTS)  # a newer load is here: none will come
    assert not inputs.due(0, 0, *TIMEOUTS)  # unstamped: by arrival, nothing to wait for
    # Before the period is known every slip without a newer load waits.
    start = WheelInputs()
    start.set_load(T0, 0, 4000.0)
    assert start.due(T0 + 20 * MS, T0 + 10 * MS, *TIMEOUTS)
    # Loads at 10 Hz, slips at 100 Hz: only the slip of the next load's stamp waits.
    slow = WheelInputs()
    for k in range(-PERIOD_INTERVALS, 2):
        slow.set_load(T0 + k * 100 * MS, 0, 4000.0)
    # While none comes: the slip of the one after (a dropped load), then none (stopped).
    # While none comes: the slips of the next two loads' stamps, and of any later one due
    # within load_timeout, however many in a row were lost on the way (0.35 s: three),
    # then none (the latest is too old: stale).
    waits = [k for k in range(11, 60)
             if slow.due(T0 + k * 10 * MS, T0 + (k - 1) * 10 * MS, 350 * MS, NS // 2)]
    assert waits == [20, 30, 40]
    assert [k for k in range(11, 60)
            if slow.due(T0 + k * 10 * MS, T0 + (k - 1) * 10 * MS, *TIMEOUTS)] == [20, 30]
    # With 1 ms of jitter on the load stamps the due slip still waits, its neighbours not.
    jitter = WheelInputs()
    for k in range(-PERIOD_INTERVALS, 1):
        jitter.set_load(T0 + k * 100 * MS, 0, 4000.0)
    jitter.set_load(T0 + 101 * MS, 0, 4000.0)
    assert [k for k in range(12, 25)
            if jitter.due(T0 + k * 10 * MS, T0 + (k - 1) * 10 * MS, *TIMEOUTS)] == [20]
    # No speed received: none is awaited (W/velocity is optional); speeds at 100 Hz are.
    own = WheelInputs()
    own.set_load(T0, 0, 4000.0)
    own.set_load(T0 + 10 * MS, 0, 4000.0)
    assert not own.due(T0 + 10 * MS, T0, *TIMEOUTS)
    for k in range(-PERIOD_INTERVALS, 2):
        inputs.set_speed(T0 + k * 10 * MS, 0, 10.0)
    inputs.set_load(T0 + 20 * MS, 0, 4000.0)
    assert inputs.due(T0 + 20 * MS, T0 + 10 * MS, *TIMEOUTS)  # its load is here, its speed is due


def _topic(stamps, **columns):
    return TopicData('t', np.array(stamps, dtype=np.int64),
                     {k: np.array(v, dtype=float) for k, v in columns.items()}, len(stamps))


@pytest.mark.parametrize('load_every', [1, 3, 10])
def test_offline_pairing_is_the_nodes_with_slips_taken_before_their_loads(load_every):
    """
    Sample by sample: bag.samples against the node's rule, slips before their own loads.

    Slips at 100 Hz with 2 ms of stamp jitter, loads at every ``load_every``-th slip stamp
    (a few dropped), speeds at every other. Each slip reaches the node before its load and
    speed, as a race of the two topics can deliver them: a slip whose load is due is held
    until that load comes (the node's bounded wait), the others are answered at once; a held
    slip whose own load never came is dropped (unpaired), as the node drops it.
    """
    rng = np.random.default_rng(load_every)
    count = 300
    stamps = T0 + np.arange(count) * 10 * MS + rng.integers(0, 2 * MS, count)
    with_load = [k for k in range(0, count, load_every) if rng.uniform() > 0.05]
    with_speed = list(range(0, count, 2))
    fz = rng.uniform(1000.0, 6000.0, count)
    u = rng.uniform(5.0, 30.0, count)
    samples = pair_inputs('w', _topic(stamps, slip_ratio=np.zeros(count),
                                      slip_angle=np.zeros(count), camber=np.zeros(count)),
                          _topic(stamps[with_load], normal_load=fz[with_load]),
                          _topic(stamps[with_speed], speed=u[with_speed]),
                          load_timeout_s=0.1, default_speed=15.0, velocity_timeout_s=0.05)
    inputs, answers, held, held_previous, waits = WheelInputs(), [], None, 0, 0
    unpaired = []
    timeouts = (NS // 10, 50 * MS)
    loads, speeds = set(with_load), set(with_speed)

    def answer(stamp, held_previous=None):
        if held_previous is not None and inputs.lost(stamp, held_previous, *timeouts):
            unpaired.append(stamp)  # the node's release of a held slip
            return
        load = inputs.fresh_load(stamp, 0, NS // 10)
        if load is not None:
            speed = inputs.fresh_speed(stamp, 0, 50 * MS)
            answers.append((stamp, load, 15.0 if speed is None else speed))

    previous = 0
    for k in range(count):
        stamp = int(stamps[k])
        if held is not None:  # its load did not come: decided at the next slip
            answer(held, held_previous)
            held = None
        if inputs.due(stamp, previous, *timeouts):
            held, held_previous, waits = stamp, previous, waits + 1
        else:
            answer(stamp)
        previous = stamp
        if k in speeds:
            inputs.set_speed(stamp, 0, u[k])
            if held is not None and not inputs.due(held, held_previous, *timeouts):
                answer(held, held_previous)
                held = None
        if k in loads:
            inputs.set_load(stamp, 0, fz[k])
            if held is not None and not inputs.due(held, held_previous, *timeouts):
                answer(held, held_previous)
                held = None
    if held is not None:
        answer(held, held_previous)
    assert waits > 0  # slips were held for their loads
    assert samples.unpaired == len(unpaired) > 0  # the dropped loads' slips
    assert np.array_equal(samples.stamp, [a[0] for a in answers])
    assert np.array_equal(samples.normal_load, [a[1] for a in answers])
    assert np.array_equal(samples.speed, [a[2] for a in answers])


# The node --------------------------------------------------------------------------------

@pytest.fixture(scope='module')
def system():
    with node_and_probe('/pairing') as pair:
        yield pair


def test_a_slip_taken_before_its_own_load_waits_for_it(system):
    node, probe = system
    wheel, topic = 'rear_left', 'rear_left/force'
    base = 500 * NS
    for k in range(3):  # loads and slips of one stamp every 10 ms: a load is due next
        probe.send(wheel, base + k * 10 * MS, 0.05, 0.02, 4000.0 + k)
    assert len(probe.wait_outputs(topic, 3)) == 3
    # The next slip is taken first; its own load follows 1 ms later.
    stamp = base + 30 * MS
    slips = node.counters(wheel).slip
    probe.slip[wheel].publish(slip_msg(stamp, 0.05, 0.02))
    assert spin_until(probe.executor, lambda: node.counters(wheel).slip == slips + 1)
    probe.load[wheel].publish(load_msg(stamp, 6000.0))
    (*_, last) = probe.wait_outputs(topic, 4)
    assert (last.header.stamp.sec * NS + last.header.stamp.nanosec, last.wrench.force.z) \
        == (stamp, 6000.0)
    # A load that comes long after its slip (a loaded machine): still its own, not the
    # previous stamp's (the wait is load_timeout, 0.1 s, not a few ms).
    stamp += 10 * MS
    probe.slip[wheel].publish(slip_msg(stamp, 0.05, 0.02))
    assert spin_until(probe.executor, lambda: node.counters(wheel).slip == slips + 2)
    spin_for(probe.executor, 0.04)
    assert len(probe.forces[topic]) == 4
    probe.load[wheel].publish(load_msg(stamp, 6100.0))
    (*_, slow) = probe.wait_outputs(topic, 5)
    assert (slow.header.stamp.sec * NS + slow.header.stamp.nanosec, slow.wrench.force.z) \
        == (stamp, 6100.0)
    # A load that never comes: after load_timeout the slip is dropped and counted, never
    # answered with the load of the stamp before it.
    unpaired = node.counters(wheel).unpaired
    probe.slip[wheel].publish(slip_msg(stamp + 10 * MS, 0.05, 0.02))
    assert spin_until(probe.executor, lambda: node.counters(wheel).unpaired == unpaired + 1,
                      timeout_s=2.0)
    assert len(probe.forces[topic]) == 5


def send_answered(probe, wheel, stamp_ns, fz):
    """Send a wheel's load and slip of one stamp and wait for its force."""
    topic = f'{wheel}/force'
    count = len(probe.forces[topic])
    probe.send(wheel, stamp_ns, 0.05, 0.02, fz)
    probe.wait_outputs(topic, count + 1)


def test_a_slip_whose_own_load_was_lost_is_dropped_not_answered_with_the_next(system):
    node, probe = system
    wheel, topic = 'front_left', 'front_left/force'
    base = 600 * NS
    answered = PERIOD_INTERVALS + 2
    for k in range(answered):  # a load and a slip every 10 ms: their period is known
        send_answered(probe, wheel, base + k * 10 * MS, 4000.0 + k)
    slips, unpaired = node.counters(wheel).slip, node.counters(wheel).unpaired
    lost = base + answered * 10 * MS  # its load is lost on the way (best effort)
    probe.slip[wheel].publish(slip_msg(lost, 0.05, 0.02))
    assert spin_until(probe.executor, lambda: node.counters(wheel).slip == slips + 1)
    probe.send(wheel, lost + 10 * MS, 0.05, 0.02, 5000.0)  # the next cycle, complete
    (*_, last) = probe.wait_outputs(topic, answered + 1)
    assert spin_until(probe.executor, lambda: node.counters(wheel).unpaired == unpaired + 1)
    spin_for(probe.executor, 0.05)
    stamps = [m.header.stamp.sec * NS + m.header.stamp.nanosec for m in probe.forces[topic]]
    assert lost not in stamps and stamps[-1] == lost + 10 * MS
    assert last.wrench.force.z == 5000.0


def test_slips_lost_on_the_way_are_counted_and_jumps_back_too(system):
    node, probe = system
    wheel, topic = 'rear_right', 'rear_right/force'
    base = 900 * NS
    before = node.counters(wheel)
    # A gap in the stamps that the writer never filled (its numbers consecutive): nothing
    # was lost on the way, nothing missed.
    stamps = [base + k * 10 * MS for k in range(8)] + [base + 100 * MS]
    for stamp in stamps:
        send_answered(probe, wheel, stamp, 4000.0)
    assert node.counters(wheel).missed_slips == before.missed_slips
    # 12 slips while the node does not run (a stalled process): its best-effort input queue
    # keeps the last input_depth (5); the 7 it never saw are counted, exactly, though
    # their stamps come at no steady rate (send-time stamps of a busy stack), from which
    # no count could tell a lost slip from a late one.
    taken = node.counters(wheel).slip
    stamp = base + 100 * MS
    for interval in (3, 27, 14, 5, 22, 9, 30, 2, 17, 11, 25, 6):
        stamp += interval * MS
        probe.slip[wheel].publish(slip_msg(stamp, 0.05, 0.02))
    time.sleep(0.3)  # in the node's reader queue, none taken
    assert spin_until(probe.executor, lambda: node.counters(wheel).slip == taken + 5)
    spin_for(probe.executor, 0.2)
    after = node.counters(wheel)
    assert (after.slip - taken, after.missed_slips - before.missed_slips) == (5, 7)
    # A looped bag: its slips 5 s back are a time jump, answered.
    looped = [base - 5 * NS + k * 10 * MS for k in range(3)]
    for stamp in looped:
        send_answered(probe, wheel, stamp, 4000.0)
    after = node.counters(wheel)
    assert (after.missed_slips - before.missed_slips,
            after.time_jumps - before.time_jumps) == (7, 1)
    forces = probe.forces[topic][-3:]
    assert [m.header.stamp.sec * NS + m.header.stamp.nanosec for m in forces] == looped


def test_slips_between_lower_rate_loads_are_not_held(system):
    node, probe = system
    wheel, topic = 'front_right', 'front_right/force'
    base = 700 * NS
    loads = node.counters(wheel).load
    for k in range(PERIOD_INTERVALS + 2):  # loads at 10 Hz: their period is known
        probe.load[wheel].publish(load_msg(base + k * 100 * MS, 3000.0 + k))
        # One at a time: the node's input queues keep the last 5.
        assert spin_until(probe.executor, lambda: node.counters(wheel).load == loads + k + 1)
    last = base + (PERIOD_INTERVALS + 1) * 100 * MS
    for k in range(1, 9):  # slips every 10 ms after the last load: no load is due
        slips = node.counters(wheel).slip
        probe.slip[wheel].publish(slip_msg(last + k * 10 * MS, 0.0, 0.01))
        assert spin_until(probe.executor, lambda: node.counters(wheel).slip == slips + 1)
        assert all(not w.held for w in node._wheels)
    outputs = probe.wait_outputs(topic, 8)
    assert [m.wrench.force.z for m in outputs] == [3000.0 + PERIOD_INTERVALS + 1] * 8


# The replay ------------------------------------------------------------------------------

#: Replays of the pairing test: 20 of a 2 s drive at 50 Hz, 400 slips each, 8,000 in all
#: (as many slips as one replay of the demo's drive).
REPLAYS = 20


def test_twenty_replays_meet_no_load_of_another_stamp(tmp_path, capsys):
    bag = make_drive_bag(tmp_path / 'drive', rate=50.0, duration=2.0)
    node = start_node(tmp_path / 'node.log')
    try:
        for run in range(REPLAYS):
            out = tmp_path / f'out{run}'
            code = replay.main([str(bag), str(out), '--attach'])
            printed = capsys.readouterr()
            assert code == 0, printed.err
            match = re.search(r'slips answered (\d+) of (\d+) expected.*lost (\d+);.*; '
                              r'(\d+) slips met a load of another stamp', printed.out)
            assert match, printed.out
            assert match.groups() == ('400', '400', '0', '0'), printed.out
    finally:
        stop_process(node)
