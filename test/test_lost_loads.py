"""
A bag with loads (and speeds) lost on the way: the live node and the offline pairing agree.

Both decide by the one rule (``messages.pairing``): a slip whose own W/load or W/velocity
was due and is missing is dropped (unpaired), never answered with another stamp's.
"""

from bag_test_utils import read_topic, run_tool, wheel_messages, write_messages
import numpy as np
import pytest
from test_bag_replay import outputs_and_records
from tire_force_node.bag import decode, topics
from tire_force_node.bag.samples import pair_inputs
from tire_force_node.bag.store import BagReader
from tire_force_node.models import make_model
from tire_force_node.simulation import scenarios

#: k (of 100 per wheel, 50 Hz) whose W/load is not in the bag: single ones, three and
#: five in a row (five periods are the whole load_timeout, 0.1 s), all after the first
#: five loads (before, the loads' period is not known: see docs/node.md).
LOST_LOADS = {'front_left': {20, 60}, 'front_right': {30, 31, 32},
              'rear_left': {80}, 'rear_right': {10, 11, 12, 13, 14}}
#: k whose W/velocity is not in the bag.
LOST_SPEEDS = {'rear_left': {40, 70}}


def _gapped_bag(path):
    """Write the drive with the planted gaps; return (path, {wheel: drive series})."""
    series = {s.wheel: s for s in scenarios.drive(topics.DEFAULT_WHEELS, 50.0, 2.0, seed=3)}
    messages = []
    for wheel, s in series.items():
        lost = {('load', int(s.stamp[k])) for k in LOST_LOADS.get(wheel, ())} | \
            {('velocity', int(s.stamp[k])) for k in LOST_SPEEDS.get(wheel, ())}
        rows = wheel_messages(wheel, zip(s.stamp.tolist(), s.slip_ratio, s.slip_angle,
                                         s.normal_load, s.speed))
        messages += [row for row in rows if (row[0].rsplit('/', 1)[1], row[2]) not in lost]
    return write_messages(path, 'sqlite3', messages), series


def _offline(bag):
    """Return {wheel: WheelSamples} of the bag, paired offline with the node's defaults."""
    with BagReader(bag) as reader:
        data = {(w, kind): read_topic(reader, topics.wheel_topic('', w, kind),
                                      decode.KINDS[decode.TOPIC_KINDS[kind]])
                for w in topics.DEFAULT_WHEELS for kind in ('slip', 'load', 'velocity')}
    return {w: pair_inputs(w, data[w, 'slip'], data[w, 'load'], data[w, 'velocity'],
                           0.1, 15.0, 0.5) for w in topics.DEFAULT_WHEELS}


def test_offline_drops_the_slips_whose_own_load_or_speed_is_missing(tmp_path):
    bag, series = _gapped_bag(tmp_path / 'gapped')
    offline = _offline(bag)
    for wheel, s in series.items():
        dropped = LOST_LOADS.get(wheel, set()) | LOST_SPEEDS.get(wheel, set())
        kept = [k for k in range(s.stamp.size) if k not in dropped]
        samples = offline[wheel]
        assert (samples.unpaired, samples.stale) == (len(dropped), 0), wheel
        assert samples.stamp.tolist() == s.stamp[kept].tolist(), wheel
        assert samples.normal_load.tolist() == s.normal_load[kept].tolist(), wheel
        assert samples.speed.tolist() == s.speed[kept].tolist(), wheel


@pytest.mark.ros
def test_the_node_answers_the_stamps_offline_answers_each_with_its_own_load(tmp_path):
    bag, series = _gapped_bag(tmp_path / 'gapped')
    offline = _offline(bag)
    expected = sum(len(samples) for samples in offline.values())
    out = tmp_path / 'replayed'
    done = run_tool('tire_force_replay', bag, out)
    assert done.returncode == 0, done.stderr
    assert f'slips answered {expected} of {expected} expected' in done.stdout, done.stdout
    assert '; 0 slips met a load of another stamp' in done.stdout, done.stdout
    outputs, _ = outputs_and_records(out)
    model = make_model('magic_formula')
    for wheel, samples in offline.items():
        got = outputs[wheel]
        # The same stamps, each with the load and speed of its own stamp.
        assert got.stamp.tolist() == samples.stamp.tolist(), wheel
        own = {int(t): fz for t, fz in zip(series[wheel].stamp, series[wheel].normal_load)}
        assert got.values['fz'].tolist() == [max(own[int(t)], 0.0) for t in got.stamp]
        fx, fy, mz = model.forces(samples.slip_ratio, samples.slip_angle,
                                  samples.normal_load, samples.speed)
        for name, value in (('fx', fx), ('fy', fy), ('mz', mz)):
            assert got.values[name] == pytest.approx(np.asarray(value), rel=1e-12,
                                                     abs=1e-9), (wheel, name)
