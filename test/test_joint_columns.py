"""
The joint_states read in bulk: the same steering angles, stamps and rejections as by message.

``bag.joint_columns`` reads a JointState topic as numpy columns when every record has the
first one's bytes but in its stamp and values; the observed compare and fit then take
the steering angles of all messages at once (``JointReader.read_columns``). Checked
here against the message-by-message path (rosbags' deserializer and ``JointReader.read``
per message) bit for bit: on a regular log with NaN values, zero and invalid stamps,
equal and unsorted stamps, in both storages; and on logs the bulk path must refuse
(names reordered, a joint more), which then fall back to the same numbers.
"""

import math
from pathlib import Path

from bag_test_utils import write_messages
import numpy as np
import pytest
from tire_force_node.bag.joint_columns import joint_columns
from tire_force_node.bag.samples import unpaired_slips
from tire_force_node.bag.store import BagReader, TYPESTORE
from tire_force_node.comparison.observed_bag import _steering
from tire_force_node.estimation.joints import JointReader
from tire_force_node.estimation.params_file import config_from_params_file
from tire_force_node.messages.pairing import lost_in_order

PARAMS = Path(__file__).resolve().parents[1] / 'config' / 'vehicle_pair.yaml'
JOINT_STATE = 'sensor_msgs/msg/JointState'
NAMES = ['front_left_wheel_joint', 'front_right_wheel_joint', 'rear_left_wheel_joint',
         'rear_right_wheel_joint', 'front_left_steering_joint', 'front_right_steering_joint']
T0 = 1_700_000_000


@pytest.fixture(scope='module')
def config():
    """Give the demo car's estimator settings: its joint names and steering calibration."""
    found, _ = config_from_params_file(str(PARAMS))
    return found


def _message(sec, nanosec, names, position, velocity, effort, frame='base'):
    types = TYPESTORE.types
    header = types['std_msgs/msg/Header'](
        stamp=types['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec), frame_id=frame)
    return types[JOINT_STATE](header=header, name=list(names),
                              position=np.asarray(position, float),
                              velocity=np.asarray(velocity, float),
                              effort=np.asarray(effort, float))


def _regular(count=60, seed=1):
    """Return [(sec, nanosec, names, position, velocity, effort)] of a car's joint_states."""
    rng = np.random.default_rng(seed)
    rows = []
    for i in range(count):
        position = np.concatenate([np.zeros(4), rng.normal(0.0, 0.1, 2)])
        velocity = np.concatenate([rng.normal(60.0, 5.0, 4), np.zeros(2)])
        rows.append([T0, i * 10_000_000, NAMES, position, velocity, rng.normal(0, 50, 6)])
    rows[5][4][1] = math.nan  # a wheel speed unknown: the instant is not usable
    rows[7][3][5] = math.inf  # a steering angle unknown
    rows[9][:2] = [0, 0]  # a zero stamp: rejected
    rows[11][1] = 2_000_000_000  # nanosec out of range: rejected
    rows[13][:2] = [-1, 5]  # a negative stamp: rejected
    rows[20][:2] = rows[19][:2]  # a stamp twice: the first kept
    rows[30][1], rows[31][1] = rows[31][1], rows[30][1]  # logged out of stamp order
    return rows


def _bag(tmp_path, rows, storage='sqlite3', name='joints'):
    messages = [('/joint_states', JOINT_STATE, 1000 + i, _message(*row))
                for i, row in enumerate(rows)]
    return write_messages(tmp_path / name, storage, messages)


def _both(path, config):
    with BagReader(path) as bag:
        bulk = joint_columns(bag, '/joint_states')
        fast = _steering(bag, '/joint_states', config, fast=True)
        slow = _steering(bag, '/joint_states', config, fast=False)
    return bulk, fast, slow


@pytest.mark.parametrize('storage', ('sqlite3', 'mcap'))
def test_a_regular_log_is_read_in_bulk_with_the_same_numbers(tmp_path, config, storage):
    rows = _regular()
    path = _bag(tmp_path, rows, storage)
    bulk, (stamps, angles), (slow_stamps, slow_angles) = _both(path, config)
    assert bulk is not None and bulk.names == tuple(NAMES)
    assert bulk.stamp.size == len(rows) - 3  # the three bad stamps rejected
    assert np.array_equal(bulk.effort[0], rows[0][5])
    assert np.array_equal(stamps, slow_stamps) and np.array_equal(angles, slow_angles)
    # By hand: NaN and inf rows and the rejected stamps gone, a stamp twice once, sorted.
    assert stamps.size == len(rows) - 3 - 2 - 1
    assert np.all(np.diff(stamps) > 0)
    at = np.searchsorted(stamps, T0 * 10 ** 9 + 40_000_000)
    scale, offset = config.steering_scale, config.steering_offset
    assert angles[at, 0] == scale[0] * rows[4][3][4] + offset[0]
    assert angles[at, 1] == scale[1] * rows[4][3][5] + offset[1]
    assert np.all(angles[:, 2:] == 0.0)


@pytest.mark.parametrize('change', ['reordered', 'a joint more', 'another frame'])
def test_a_log_whose_messages_differ_falls_back_to_the_same_numbers(tmp_path, config,
                                                                    change):
    rows = _regular()
    if change == 'reordered':  # the same bytes' length, another order: never in bulk
        order = [1, 0, 2, 3, 4, 5]
        rows[17][2:5] = [[NAMES[i] for i in order], rows[17][3][order], rows[17][4][order]]
    elif change == 'a joint more':
        rows[17][2:6] = [NAMES + ['hood_joint'], np.append(rows[17][3], 1.0),
                         np.append(rows[17][4], 2.0), np.append(rows[17][5], 3.0)]
    else:
        rows[17].append('odom')
    bulk, (stamps, angles), (slow_stamps, slow_angles) = _both(_bag(tmp_path, rows), config)
    assert bulk is None
    assert np.array_equal(stamps, slow_stamps) and np.array_equal(angles, slow_angles)
    assert stamps.size == len(rows) - 6


def test_read_columns_is_read_per_message(config):
    rng = np.random.default_rng(4)
    names = NAMES[::-1] + ['hood_joint']  # another order than the config's
    velocity = rng.normal(0.0, 10.0, (200, 7))
    position = rng.normal(0.0, 0.2, (200, 5))  # shorter than the names: the last missing
    velocity[rng.random(velocity.shape) < 0.05] = math.nan
    position[rng.random(position.shape) < 0.05] = -math.inf
    reader = JointReader(config)
    columns = reader.read_columns(names, velocity, position)
    for i in range(200):
        one = reader.read(names, velocity[i], position[i])
        assert np.array_equal(columns.velocity[i], one.velocity)
        assert np.array_equal(columns.steering[i], one.steering)
        assert np.array_equal(columns.usable[i], one.usable)
    assert 0 < columns.usable.all(axis=1).sum() < 200


def test_unpaired_slips_of_complete_streams_and_of_gaps_follow_the_nodes_rule():
    stamps = np.arange(1, 200) * 10_000_000
    timeout = 50_000_000
    assert not unpaired_slips(stamps, stamps, stamps, timeout, timeout).any()
    loads = np.delete(stamps, [40, 41, 42, 120])
    expected = lost_in_order(stamps.tolist(), loads.tolist(), stamps.tolist(), timeout,
                             timeout)
    got = unpaired_slips(stamps, loads, stamps, timeout, timeout)
    assert got.tolist() == expected and any(expected)
