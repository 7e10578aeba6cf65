"""
The bag tools' documented promises (README *Offline tools*, docs/offline.md), each pinned.

The replay through a real node with two wheels and bag log times that differ from the
stamps (the outputs must be logged at their slip's log time, the inputs at their own); the
replay's interrupt handling, which must never cut an rclpy executor step (a cut there left
``coroutine 'await_or_execute' was never awaited`` in the SIGTERM test's stderr); the
compare tool's pairing, error metrics and linear-region rule, with samples on both sides
of each threshold.
"""

import contextlib
import json
import signal

from bag_test_utils import (load, NS, read_topic, run_tool, slip, speed, T0,
                            write_messages)
import numpy as np
import pytest
import rclpy
from rclpy.signals import SignalHandlerOptions
from tire_force_node import paper
from tire_force_node.bag import decode, topics
from tire_force_node.bag.decode import TopicData
from tire_force_node.bag.errors import interrupts_held, sigterm_as_interrupt
from tire_force_node.bag.samples import pair_inputs
from tire_force_node.bag.store import BagReader, deserialize
from tire_force_node.comparison.metrics import error_stats, linear_region, pure_slip_peaks
from tire_force_node.models import make_model
from tire_force_node.replay import replay
from tire_force_node.simulation import make_bag, scenarios

MS = NS // 1000
#: The two wheels of the replay test, and their samples (kappa, alpha, Fz per step).
WHEELS = ('front_left', 'rear_right')


def _sample(wheel, k):
    sign = 1.0 if wheel == 'front_left' else -1.0
    return -0.03 * (k + 1), sign * 0.01 * (k + 1), (3000.0 if sign > 0 else 6000.0) + 50.0 * k


def test_replay_logs_outputs_at_their_slips_log_time_not_their_stamp(tmp_path):
    # Log times run backwards from 100 s after the stamps, a different offset per message:
    # no log time equals a stamp or follows the stamp order.
    messages, slip_log = [], {}
    log = iter(range(T0 + 100 * NS, 0, -7 * MS))
    for k in range(6):
        stamp = T0 + k * 20 * MS
        for wheel in WHEELS:
            kappa, alpha, fz = _sample(wheel, k)
            messages.append((f'/{wheel}/load', topics.WRENCH_STAMPED, next(log),
                             load(stamp, fz, wheel)))
            messages.append((f'/{wheel}/velocity', topics.TWIST_STAMPED, next(log),
                             speed(stamp, 22.0, wheel)))
            slip_log[(wheel, stamp)] = next(log)
            messages.append((f'/{wheel}/slip', topics.VECTOR3_STAMPED,
                             slip_log[(wheel, stamp)], slip(stamp, kappa, alpha, 0.0, wheel)))
    bag = write_messages(tmp_path / 'in', 'sqlite3', messages)
    params = tmp_path / 'node.yaml'
    params.write_text('/**:\n  ros__parameters:\n    wheels: [front_left, rear_right]\n'
                      '    model: dugoff\n')
    out = tmp_path / 'out'
    done = run_tool('tire_force_replay', bag, out, '--params-file', params)
    assert done.returncode == 0, done.stderr
    assert 'sent 12 load, 12 velocity, 12 slip; slips answered 12 of 12 expected' in \
        done.stdout
    model = make_model('dugoff')
    with BagReader(out) as replayed, BagReader(bag) as original:
        for wheel in WHEELS:
            outputs = list(replayed.messages([f'/{wheel}/force']))
            assert len(outputs) == 6
            for log_time, (_, got_log, raw) in zip(sorted(slip_log[(wheel, T0 + k * 20 * MS)]
                                                          for k in range(6)),
                                                   sorted(outputs, key=lambda m: m[1])):
                msg = deserialize(raw, topics.WRENCH_STAMPED)
                stamp = msg.header.stamp.sec * NS + msg.header.stamp.nanosec
                assert got_log == slip_log[(wheel, stamp)] != stamp
                k = (stamp - T0) // (20 * MS)
                kappa, alpha, fz = _sample(wheel, k)
                fx, fy, _ = (float(v) for v in model.forces(kappa, alpha, fz, 22.0))
                assert (msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z) == \
                    pytest.approx((fx, fy, fz), rel=1e-12)
                assert msg.header.frame_id == wheel
            for kind in ('load', 'velocity', 'slip'):  # the inputs at their own log times
                topic = f'/{wheel}/{kind}'
                assert sorted(replayed.messages([topic])) == sorted(original.messages([topic]))
        (record,) = list(replayed.messages([topics.MODEL_RECORD_TOPIC]))
        first_log = messages[0][2]  # the first input sent (stamp order) is logged there
        assert record[1] == first_log
        assert json.loads(deserialize(record[2], topics.STRING).data)['model'] == 'dugoff'


def test_read_inputs_sends_loads_and_speeds_before_the_slips_of_a_stamp(tmp_path):
    # Logged slip first, and the wheels in reverse: the order sent is by stamp, then kind,
    # then the node's wheel order.
    messages = []
    for stamp in (T0 + 10 * MS, T0):
        for wheel in reversed(WHEELS):
            messages += [(f'/{wheel}/slip', topics.VECTOR3_STAMPED, stamp,
                          slip(stamp, -0.1, 0.0, 0.0, wheel)),
                         (f'/{wheel}/velocity', topics.TWIST_STAMPED, stamp,
                          speed(stamp, 10.0, wheel)),
                         (f'/{wheel}/load', topics.WRENCH_STAMPED, stamp,
                          load(stamp, 4000.0, wheel))]
    bag = write_messages(tmp_path / 'in', 'sqlite3', messages)
    with BagReader(bag) as reader:
        groups = replay.read_inputs(reader, '', list(WHEELS))
    assert [g.stamp for g in groups] == [T0, T0 + 10 * MS]
    for group in groups:
        assert [(i.kind, i.wheel) for i in group.inputs] == [
            (kind, wheel) for kind in ('load', 'velocity', 'slip') for wheel in WHEELS]


def test_the_replay_predicts_stale_slips_with_the_nodes_inclusive_timeout():
    def item(kind, stamp, value):
        return replay.Input(f'/w/{kind}', 'w', kind, stamp, stamp, b'', value)

    slips = [item('slip', T0 + dt, object()) for dt in (100 * MS, 100 * MS + 1)]
    bad_load = item('load', T0 + 50 * MS, None)  # rejected by the node: not a newer load
    groups = [replay.Group(T0, [item('load', T0, (T0, 4000.0))]),
              replay.Group(T0 + 50 * MS, [bad_load]),
              replay.Group(T0 + 100 * MS, [slips[0]]),
              replay.Group(T0 + 100 * MS + 1, [slips[1]])]
    replay.expected_answers(groups, 0.1, 0.5)
    assert [(s.value is not None, s.stale) for s in slips] == [(True, False), (False, True)]


def test_make_bag_noise_follows_its_seed(tmp_path):
    series = scenarios.drive(topics.DEFAULT_WHEELS, 20.0, 1.0, seed=3)

    def measured(name, seed, noise=40.0):
        make_bag.write_bag(tmp_path / name, series, 'sqlite3', measured='dugoff', noise=noise,
                           seed=seed)
        with BagReader(tmp_path / name) as bag:
            return read_topic(bag, '/front_left/measured_force', decode.KINDS['force'])

    exact = measured('exact', 0, noise=0.0)
    runs = {name: measured(name, seed) for name, seed in (('a', 1), ('b', 1), ('c', 2))}
    for component in ('fx', 'fy'):
        noise = {k: v.values[component] - exact.values[component] for k, v in runs.items()}
        np.testing.assert_array_equal(noise['a'], noise['b'])  # same seed, same noise
        assert not np.allclose(noise['a'], noise['c'])  # another seed, other noise
        assert 20.0 < float(np.std(noise['c'])) < 60.0  # --noise 40 N


# --- interrupts never cut an rclpy executor step ------------------------------------------

def test_a_signal_inside_a_held_block_interrupts_when_it_is_left():
    steps = []
    with sigterm_as_interrupt():
        for sig in (signal.SIGTERM, signal.SIGINT):
            with pytest.raises(KeyboardInterrupt):
                with interrupts_held():
                    signal.raise_signal(sig)
                    steps.append('after the signal')
                    with interrupts_held():  # nested: still held
                        steps.append('nested')
                    steps.append('end of block')
                steps.append('never')
        with pytest.raises(KeyboardInterrupt):  # outside a held block: at once
            signal.raise_signal(signal.SIGTERM)
            steps.append('never')
        with interrupts_held():  # nothing left pending
            steps.append('quiet')
    assert steps == ['after the signal', 'nested', 'end of block'] * 2 + ['quiet']
    assert signal.getsignal(signal.SIGTERM) == signal.SIG_DFL


def test_the_replays_spin_finishes_its_callbacks_before_a_sigterm_interrupts():
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    player = replay.Player(context, 'nobody', '')
    ran = []

    def callback():
        signal.raise_signal(signal.SIGTERM)  # lands inside the executor's step
        ran.append('callback finished')

    timer = player.node.create_timer(0.001, callback)
    try:
        with sigterm_as_interrupt(), contextlib.ExitStack():
            with pytest.raises(KeyboardInterrupt):
                for _ in range(200):
                    player.spin(0.05)
        assert ran == ['callback finished']
    finally:
        player.node.destroy_timer(timer)
        player.destroy()
        rclpy.try_shutdown(context=context)


# --- the compare tool's pairing and metrics -----------------------------------------------

def _topic(stamps, **values):
    return TopicData('/t', np.array(stamps, dtype=np.int64),
                     {k: np.array(v, dtype=float) for k, v in values.items()}, len(stamps))


def test_pairing_takes_the_latest_load_at_or_before_within_the_timeout_inclusive():
    t = T0 + NS
    slips = _topic([t, t + 10 * MS, t + 200 * MS, t + 300 * MS + 2],
                   slip_ratio=[-0.1, -0.2, -0.3, -0.4], slip_angle=[0.1, 0.2, 0.3, 0.4],
                   camber=[0.0, 0.01, 0.02, 0.03])
    # A load 100 ms before the third slip (fresh: the limit is inclusive), one 5 ms after
    # the first slip (not used for it: not at or before), none fresh for the last.
    loads = _topic([t - 50 * MS, t + 5 * MS, t + 100 * MS, t + 200 * MS + 1],
                   normal_load=[1000.0, 2000.0, 3000.0, 4000.0])
    velocity = _topic([t - 500 * MS, t + 10 * MS], speed=[11.0, 12.0])
    samples = pair_inputs('w', slips, loads, velocity, 0.1, 15.0, 0.5)
    assert samples.stale == 1
    np.testing.assert_array_equal(samples.stamp, [t, t + 10 * MS, t + 200 * MS])
    np.testing.assert_array_equal(samples.normal_load, [1000.0, 2000.0, 3000.0])
    np.testing.assert_array_equal(samples.slip_ratio, [-0.1, -0.2, -0.3])
    np.testing.assert_array_equal(samples.camber, [0.0, 0.01, 0.02])
    # Speed: the velocity 500 ms before (inclusive), 12 m/s from t + 10 ms on; 190 ms later
    # it is still fresh.
    np.testing.assert_array_equal(samples.speed, [11.0, 12.0, 12.0])
    later = pair_inputs('w', slips, loads, velocity, 0.1, 15.0, 0.189999999)
    np.testing.assert_array_equal(later.speed, [15.0, 12.0, 15.0])


def test_error_stats_are_rms_max_and_the_error_at_the_references_largest_magnitude():
    stats = error_stats(np.array([1.0, 9.0, -7.0]), np.array([0.0, 4.0, -10.0]))
    assert stats.count == 3
    assert stats.rmse == pytest.approx(np.sqrt((1 + 25 + 9) / 3), rel=1e-12)
    assert stats.max_error == 5.0
    assert (stats.error_at_peak, stats.reference_peak) == (3.0, -10.0)


def _slip_at_share(model, fz, share, which):
    """Return the slip (kappa or alpha, below the peak) where |F| = share * its peak."""
    grid = np.linspace(0.0, 0.3, 30001)
    force = np.abs(model.forces(grid, 0.0, fz).fx if which == 'x' else
                   model.forces(0.0, grid, fz).fy)
    peak_fx, peak_fy = pure_slip_peaks(model, np.array([fz]), np.array([15.0]),
                                       np.array([0.0]))
    peak = (peak_fx if which == 'x' else peak_fy)[0]
    return float(grid[np.argmax(force >= share * peak)])


def test_linear_region_is_both_forces_within_half_their_own_peaks_at_each_load():
    model = make_model('magic_formula')
    assert paper.LINEAR_SHARE == 0.5
    rows = []  # (kappa, alpha, Fz, in the linear region?)
    for fz in (3000.0, 7000.0):
        below_x, above_x = (_slip_at_share(model, fz, s, 'x') for s in (0.45, 0.55))
        below_y, above_y = (_slip_at_share(model, fz, s, 'y') for s in (0.45, 0.55))
        rows += [(below_x, 0.0, fz, True), (above_x, 0.0, fz, False),
                 (0.0, below_y, fz, True), (0.0, above_y, fz, False),
                 (-below_x, -below_y * 0.3, fz, True)]
    kappa, alpha, fz, inside = (np.array(c) for c in zip(*rows))
    forces = model.forces(kappa, alpha, fz)
    mask = linear_region(model, forces, fz, np.full(fz.size, 15.0), np.zeros(fz.size))
    np.testing.assert_array_equal(mask, inside.astype(bool))
    # Judged at the sample's own load: the 3 kN samples above half the 3 kN peak are well
    # below half the 7 kN peak.
    light = fz == 3000.0
    at_heavy = linear_region(model, model.forces(kappa[light], alpha[light], 7000.0),
                             np.full(light.sum(), 7000.0), np.full(light.sum(), 15.0),
                             np.zeros(light.sum()))
    assert not np.array_equal(at_heavy, inside[light])
