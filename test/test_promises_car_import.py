"""
Promises of tire_force_import that a plausible slip would break unnoticed (issue 25).

Each unit of the map's table against its definition (1 mph = 1609.344 m per hour, 1 rpm =
2 pi / 60 rad/s); a wheel logged as an angular velocity is its joint velocity (no division
by wheel_radius); an ISO epoch without a zone is UTC; the header of a CSV written as the
last of several ``#`` lines; a NaN run to the end of the file; an arrays log's epoch, time
checks and steering at other stamps (interpolated); the joint positions (the trapezoid
integral of the velocities); the odometry's pose and twist, field by field; and the map's
checks (a sign other than +-1, a wheel missing, a time before 1970, wheels on different
time bases). Expected values are computed here by hand.
"""

import math
import time

import numpy as np
import pytest
from tire_force_node.bag.store import BagReader, deserialize
from tire_force_node.car_logs import importer

NS = 1_000_000_000
EPOCH = 1_700_000_000.0


def read(bag):
    """Return {topic: [messages]} of ``bag``, in log order."""
    out = {}
    with BagReader(bag) as reader:
        for topic, _, raw in reader.messages(list(reader.topics)):
            out.setdefault(topic, []).append(deserialize(raw, reader.topics[topic]))
    return out


def stamp(msg):
    return msg.header.stamp.sec * NS + msg.header.stamp.nanosec


def import_csv(tmp_path, map_text, lines):
    """Write the CSV ``lines`` and the map; import them; return (exit code, bag path)."""
    (tmp_path / 'log.csv').write_text('\n'.join(lines) + '\n')
    (tmp_path / 'map.yaml').write_text(map_text)
    bag = tmp_path / 'bag'
    code = importer.main([str(tmp_path / 'log.csv'), str(bag), '--map',
                          str(tmp_path / 'map.yaml')])
    return code, bag


UNITS_MAP = """format: csv
time: {column: t, unit: s, epoch: %s}
wheel_radius: 0.4
signals:
  wheel.front_left: {column: a, unit: mph}
  wheel.front_right: {column: b, unit: rpm}
  wheel.rear_left: {column: c, unit: rad/s}
  wheel.rear_right: {column: d, unit: km/h}
  imu.accel_x: {column: g, unit: g}
  odom.vx: {column: v, unit: mph}
  odom.vy: {column: vy, unit: km/h}
  odom.yaw_rate: {column: r, unit: deg/s}
  odom.x: {column: x, unit: km}
  odom.y: {column: y, unit: m}
  odom.yaw: {column: yaw, unit: deg}
"""
UNITS_ROWS = ['t,a,b,c,d,g,v,vy,r,x,y,yaw',
              '0.0,10.0,60.0,5.0,36.0,0.5,10.0,3.6,-90.0,1.5,-2.0,30.0',
              '0.5,20.0,120.0,7.0,72.0,0.5,10.0,3.6,-90.0,1.5,-2.0,30.0']


def test_each_unit_is_its_definition_and_an_angular_wheel_speed_is_the_joint_velocity(
        tmp_path):
    code, bag = import_csv(tmp_path, UNITS_MAP % EPOCH, UNITS_ROWS)
    assert code == 0
    msgs = read(bag)
    first, second = msgs['/joint_states']
    mph = 1609.344 / 3600.0  # m/s
    # Linear speeds are divided by wheel_radius; rpm and rad/s are the joint's own.
    assert list(first.velocity) == pytest.approx([10 * mph / 0.4, 2 * math.pi, 5.0, 10.0 / 0.4],
                                                 rel=1e-12)
    assert list(second.velocity) == pytest.approx([20 * mph / 0.4, 4 * math.pi, 7.0, 20.0 / 0.4],
                                                  rel=1e-12)
    # Positions: the trapezoid integral of the velocities over the 0.5 s between the rows.
    assert list(first.position) == [0.0] * 4
    assert list(second.position) == pytest.approx(
        0.25 * (np.array(first.velocity) + np.array(second.velocity)), rel=1e-12)
    assert msgs['/imu'][0].linear_acceleration.x == pytest.approx(0.5 * 9.80665, rel=1e-12)
    odom = msgs['/odom'][0]
    twist, pose = odom.twist.twist, odom.pose.pose
    assert twist.linear.x == pytest.approx(10 * mph, rel=1e-12)
    assert twist.linear.y == pytest.approx(1.0, rel=1e-12)
    assert twist.angular.z == pytest.approx(-math.pi / 2, rel=1e-12)
    assert (pose.position.x, pose.position.y) == pytest.approx((1500.0, -2.0), rel=1e-12)
    q = pose.orientation  # yaw 30 deg about z
    assert (q.z, q.w) == pytest.approx((math.sin(math.pi / 12), math.cos(math.pi / 12)),
                                       rel=1e-12)
    start = int(EPOCH) * NS
    assert [stamp(m) for m in msgs['/joint_states']] == [start, start + NS // 2]


@pytest.fixture
def new_york(monkeypatch):
    """Run under a local time zone 5 h west of UTC."""
    monkeypatch.setenv('TZ', 'EST+05')
    time.tzset()
    yield
    monkeypatch.undo()
    time.tzset()


@pytest.mark.parametrize('epoch, seconds', [
    ("'2023-01-04T12:00:00'", 1672833600),  # no zone: UTC, whatever the machine's zone
    ("'2023-01-04T12:00:00+01:00'", 1672833600 - 3600),
    ('2023-01-04 12:00:00', 1672833600),  # YAML's own timestamp, no zone: UTC
    ('100.5', 100.5)])
def test_an_epoch_without_a_zone_is_utc(tmp_path, new_york, epoch, seconds):
    code, bag = import_csv(tmp_path, UNITS_MAP % epoch, UNITS_ROWS)
    assert code == 0
    stamps = [stamp(m) for m in read(bag)['/joint_states']]
    assert stamps == [round(seconds * NS), round(seconds * NS) + NS // 2]


MAP = """format: csv
time: {column: t, unit: ms, epoch: 1700000000.0}
signals:
  wheel.front_left: {column: fl, unit: m/s}
  wheel.front_right: {column: fr, unit: m/s}
  wheel.rear_left: {column: rl, unit: m/s}
  wheel.rear_right: {column: rr, unit: m/s, sign: 1}
  imu.gyro_z: {column: r, unit: rad/s}
  odom.vx: {column: v, unit: m/s}
"""


def rows(count, nan_from=None):
    return [f'{100 * i},{"nan" if nan_from is not None and i >= nan_from else 3.0},3.0,3.0,'
            f'3.0,0.1,3.0' for i in range(count)]


def test_the_header_is_the_last_comment_line_before_the_numbers(tmp_path):
    lines = ['# logger 1.2, run 7', '# fl,fr,rl,rr,r,v,t', '# t,fl,fr,rl,rr,r,v', *rows(3)]
    code, bag = import_csv(tmp_path, MAP, lines)
    assert code == 0
    msgs = read(bag)
    assert [stamp(m) for m in msgs['/joint_states']] == [
        1_700_000_000 * NS + k * 100_000_000 for k in range(3)]
    assert msgs['/imu'][0].angular_velocity.z == 0.1


@pytest.mark.parametrize('change, words', [
    (('sign: 1}', 'sign: 2}'), 'signals.wheel.rear_right: sign must be 1 or -1, got 2'),
    (('  wheel.rear_right: {column: rr, unit: m/s, sign: 1}\n', ''),
     'signals.wheel.rear_right: missing (the estimator needs it)'),
    (('epoch: 1700000000.0', 'epoch: unix'),
     "column 'fl' row 2: time 0 s is not after 1970"),
])
def test_a_map_that_cannot_work_is_one_line_and_writes_nothing(tmp_path, capsys, change,
                                                               words):
    code, bag = import_csv(tmp_path, MAP.replace(*change), ['t,fl,fr,rl,rr,r,v', *rows(3)])
    err = capsys.readouterr().err.strip()
    assert code == 1 and words in err and '\n' not in err, err
    assert not bag.exists()


def test_a_nan_run_to_the_end_of_the_log_names_its_rows(tmp_path, capsys):
    code, bag = import_csv(tmp_path, MAP, ['t,fl,fr,rl,rr,r,v', *rows(6, nan_from=4)])
    err = capsys.readouterr().err.strip()
    assert code == 1 and not bag.exists()
    assert "column 'fl' rows 6-7: 2 value(s) not a number" in err, err


ARRAYS_MAP = """format: arrays
time: {unit: ms, epoch: 1600000000.0}
wheel_radius: 0.5
signals:
  wheel.front_left: {path: wheels, index: 0, unit: m/s}
  wheel.front_right: {path: wheels, index: 1, unit: m/s}
  wheel.rear_left: {path: wheels, index: 2, unit: m/s}
  wheel.rear_right: {path: %s, index: 3, unit: m/s}
  steering: {path: steer, unit: deg}
  imu.gyro_z: {values: gyro.npy, times: gyro_t.npy, unit: rad/s}
  odom.vx: {path: speed, unit: m/s}
"""


def save(path, values):
    """Write ``values`` as a numpy array file at ``path`` (no suffix, as comma2k19's)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, 'wb') as out:
        np.save(out, np.asarray(values, float))


def write_arrays(folder, wheel_t=(0.0, 100.0, 200.0)):
    """Write an arrays log: wheels at ``wheel_t`` ms, the steering at its own stamps."""
    for name, t, value in (('wheels', wheel_t, np.tile([1.0, 2.0, 3.0, 4.0], (len(wheel_t), 1))),
                           ('rear', (0.0, 100.0, 210.0), np.ones((3, 4))),
                           ('steer', (50.0, 250.0), (0.0, 4.0)),
                           ('speed', wheel_t, np.ones(len(wheel_t)))):
        save(folder / name / 't', t)
        save(folder / name / 'value', value)
    save(folder / 'gyro.npy', [0.1, 0.2])
    save(folder / 'gyro_t.npy', [0.0, 100.0])
    return folder


def import_arrays(tmp_path, log, rear='wheels'):
    (tmp_path / 'map.yaml').write_text(ARRAYS_MAP % rear)
    bag = tmp_path / 'bag'
    return importer.main([str(log), str(bag), '--map', str(tmp_path / 'map.yaml')]), bag


def test_an_arrays_log_takes_its_epoch_and_interpolates_the_steering_to_the_wheels(tmp_path):
    code, bag = import_arrays(tmp_path, write_arrays(tmp_path / 'log'))
    assert code == 0
    msgs = read(bag)
    joints = msgs['/joint_states']
    base = 1_600_000_000 * NS
    assert [stamp(m) for m in joints] == [base, base + 100_000_000, base + 200_000_000]
    assert [stamp(m) for m in msgs['/imu']] == [base, base + 100_000_000]
    assert list(joints[0].velocity[:4]) == pytest.approx([2.0, 4.0, 6.0, 8.0])
    # Steering 0 deg at 50 ms, 4 deg at 250 ms: at the wheels' 0, 100, 200 ms
    # (held before its first sample) 0, 1, 3 deg, both front steering joints.
    for msg, degrees in zip(joints, (0.0, 1.0, 3.0)):
        assert list(msg.name[4:]) == ['front_left_steering_joint', 'front_right_steering_joint']
        # (times are float seconds since 1970 here: resolution 0.24 us of the 200 ms)
        assert list(msg.position[4:]) == pytest.approx([math.radians(degrees)] * 2, rel=1e-5,
                                                       abs=1e-12)


def test_an_arrays_time_going_back_is_one_line(tmp_path, capsys):
    code, bag = import_arrays(tmp_path, write_arrays(tmp_path / 'log', wheel_t=(0.0, 100.0, 90.0)))
    err = capsys.readouterr().err.strip()
    assert code == 1 and not bag.exists()
    assert "column 'wheels/value[0]' row 2: time goes backwards" in err, err


def test_wheels_on_different_time_bases_are_one_line(tmp_path, capsys):
    code, bag = import_arrays(tmp_path, write_arrays(tmp_path / 'log'), rear='rear')
    err = capsys.readouterr().err.strip()
    assert code == 1 and not bag.exists()
    assert 'are on different time bases' in err and "'rear/value[3]'" in err, err
