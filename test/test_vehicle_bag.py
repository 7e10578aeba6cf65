"""``tire_force_make_bag --scenario vehicle``: topics, types, rates, content, noise, seeds."""

from bag_test_utils import T0
import numpy as np
import pytest
from tire_force_node.bag.store import BagReader, deserialize
from tire_force_node.messages.conversion import stamp_ns
from tire_force_node.simulation import make_bag, vehicle_bag
from tire_force_node.simulation.vehicle_sim import Car, Controls, GRAVITY, simulate

WHEELS = ('front_left', 'front_right', 'rear_left', 'rear_right')
MS = 1_000_000


def read_all(path):
    """Return {topic: [(log time, message)]} and {topic: type} of a bag."""
    found = {}
    with BagReader(path) as bag:
        kinds = dict(bag.topics)
        for topic, log_time, raw in bag.messages(list(bag.topics)):
            found.setdefault(topic, []).append((log_time, deserialize(raw, kinds[topic])))
    return found, kinds


@pytest.fixture(scope='module')
def turning(tmp_path_factory):
    """Return the drive of a short left turn at speed and its noise-free bag's messages."""
    drive = simulate(Car(), lambda t, vx: Controls(0.03, np.zeros(4), np.zeros(4)), 81,
                     initial_speed=15.0)
    out = tmp_path_factory.mktemp('vehicle') / 'turn'
    vehicle_bag.write_vehicle_bag(out, drive, 'sqlite3', T0, noise=0.0)
    return drive, read_all(out)[0]


def test_topics_types_and_rates(tmp_path, capsys):
    out = tmp_path / 'vehicle'
    assert make_bag.main([str(out), '--scenario', 'vehicle', '--duration', '1',
                          '--storage', 'mcap']) == 0
    assert 'scenario vehicle' in capsys.readouterr().out
    messages, kinds = read_all(out)
    expected = {'/joint_states': 'sensor_msgs/msg/JointState', '/imu': 'sensor_msgs/msg/Imu',
                '/odom': 'nav_msgs/msg/Odometry'}
    for wheel in WHEELS:
        expected.update({f'/{wheel}/true_slip': 'geometry_msgs/msg/Vector3Stamped',
                         f'/{wheel}/true_load': 'geometry_msgs/msg/WrenchStamped',
                         f'/{wheel}/measured_force': 'geometry_msgs/msg/WrenchStamped'})
    assert kinds == expected
    stamps = {topic: np.array([stamp_ns(m.header) for _, m in items])
              for topic, items in messages.items()}
    # 0 to 1 s inclusive: 200, 100 and 50 Hz from the same first stamp.
    for topic, period, count in (('/imu', 5, 201), ('/joint_states', 10, 101), ('/odom', 20, 51)):
        assert stamps[topic].tolist() == (T0 + period * MS * np.arange(count)).tolist(), topic
        assert [t for t, _ in messages[topic]] == stamps[topic].tolist()  # log time = stamp
    for wheel in WHEELS:
        for kind in ('true_slip', 'true_load', 'measured_force'):
            assert np.array_equal(stamps[f'/{wheel}/{kind}'], stamps['/joint_states'])
            assert {m.header.frame_id for _, m in messages[f'/{wheel}/{kind}']} == {wheel}
    imu = messages['/imu'][0][1]
    # REP 145: the orientation is provided (covariance[0] not -1), of the body-mounted IMU.
    assert imu.header.frame_id == 'imu_link' and imu.orientation_covariance[0] == 1e-6
    odom = messages['/odom'][0][1]
    assert (odom.header.frame_id, odom.child_frame_id) == ('odom', 'base_link')
    names = messages['/joint_states'][0][1].name
    assert names == [f'{w}_wheel_joint' for w in WHEELS] + [
        'front_left_steering_joint', 'front_right_steering_joint']


def test_the_messages_carry_the_drive(turning):
    drive, messages = turning
    imu = [m for _, m in messages['/imu']]
    # The body-mounted IMU's readings, in its own frame, and its orientation.
    for axis, name in enumerate('xyz'):
        assert [getattr(m.linear_acceleration, name) for m in imu] == \
            drive.body['imu_force'][:, axis].tolist()
        assert [getattr(m.angular_velocity, name) for m in imu] == \
            drive.body['imu_rates'][:, axis].tolist()
    assert [[getattr(m.orientation, name) for name in 'xyzw'] for m in imu] == \
        drive.body['imu_orientation'].tolist()
    # Tilted, off the CG and turned: not the CG's specific force.
    assert np.abs(drive.body['imu_force'] - drive.body['specific_force']).max() > 0.25
    odom = [m for _, m in messages['/odom']]
    every = slice(None, None, 4)
    assert [m.twist.twist.linear.x for m in odom] == drive.body['vx'][every].tolist()
    assert [m.twist.twist.linear.y for m in odom] == drive.body['vy'][every].tolist()
    assert [m.twist.twist.angular.z for m in odom] == drive.body['yaw_rate'][every].tolist()
    yaw = 2 * np.arctan2([m.pose.pose.orientation.z for m in odom],
                         [m.pose.pose.orientation.w for m in odom])
    assert yaw == pytest.approx(drive.body['yaw'][every])
    joints = [m for _, m in messages['/joint_states']]
    half = slice(None, None, 2)
    assert np.array([m.velocity[:4] for m in joints]).tolist() == \
        drive.wheels['omega'][half].tolist()
    steer = np.array([m.position[4:] for m in joints])
    assert steer.tolist() == drive.wheels['steer'][half, :2].tolist()
    assert np.all(steer[:, 0] > steer[:, 1]) and np.all(steer > 0)  # left turn, Ackermann
    for number, wheel in enumerate(WHEELS):
        slip = [m.vector for _, m in messages[f'/{wheel}/true_slip']]
        assert [v.x for v in slip] == drive.wheels['kappa'][half, number].tolist()
        assert [v.y for v in slip] == drive.wheels['alpha'][half, number].tolist()
        load = [m.wrench.force.z for _, m in messages[f'/{wheel}/true_load']]
        assert load == drive.wheels['load'][half, number].tolist()
        force = [m.wrench for _, m in messages[f'/{wheel}/measured_force']]
        for axis, name in (('x', 'fx'), ('y', 'fy'), ('z', 'load')):
            assert [getattr(f.force, axis) for f in force] == \
                drive.wheels[name][half, number].tolist()
        assert [f.torque.z for f in force] == drive.wheels['mz'][half, number].tolist()


def sensor_values(path):
    messages, _ = read_all(path)
    return {
        'accel_z': np.array([m.linear_acceleration.z for _, m in messages['/imu']]),
        'gyro_x': np.array([m.angular_velocity.x for _, m in messages['/imu']]),
        'omega': np.array([m.velocity[:4] for _, m in messages['/joint_states']]),
        'vy': np.array([m.twist.twist.linear.y for _, m in messages['/odom']]),
        'fx': np.array([m.wrench.force.x for _, m in messages['/rear_left/measured_force']]),
        'true_load': np.array([m.wrench.force.z for _, m in messages['/rear_left/true_load']]),
        'imu_cov': messages['/imu'][0][1].linear_acceleration_covariance,
    }


@pytest.fixture(scope='module')
def noise_bags(tmp_path_factory):
    """Return the sensor values of 2 s bags (rest, pulling away), noise 0, 1 (seeds 4, 4, 5), 2."""
    folder = tmp_path_factory.mktemp('noise')
    bags = {}
    for label, args in (('quiet', ['--noise', '0']), ('default', ['--seed', '4']),
                        ('again', ['--seed', '4']), ('other', ['--seed', '5']),
                        ('double', ['--noise', '2', '--seed', '4'])):
        assert make_bag.main([str(folder / label), '--scenario', 'vehicle', '--duration', '2',
                              *args]) == 0
        bags[label] = sensor_values(folder / label)
    return bags


def test_noise_scales_the_sensor_noise_and_spares_the_truth(noise_bags):
    quiet, default, double = noise_bags['quiet'], noise_bags['default'], noise_bags['double']
    # At rest (the first 0.75 s) the turned IMU reads gravity alone (the body settling on its
    # springs by well under a mrad), the gyro next to nothing.
    assert quiet['accel_z'][:150] == pytest.approx(GRAVITY * np.cos(0.02) * np.cos(-0.03),
                                                   abs=2e-3)
    assert np.abs(quiet['gyro_x'][:150]).max() < 1e-3
    assert np.all(quiet['imu_cov'] == 0.0)
    for name, key in (('accel_z', 'acceleration'), ('gyro_x', 'angular_velocity')):
        sigma = vehicle_bag.NOISE[key]
        assert np.std(default[name] - quiet[name]) == pytest.approx(sigma, rel=0.2)
        assert np.std(double[name] - quiet[name]) == pytest.approx(2 * sigma, rel=0.2)
    assert np.std(default['omega'] - quiet['omega']) == pytest.approx(
        vehicle_bag.NOISE['wheel_speed'], rel=0.2)
    assert np.std(default['vy'] - quiet['vy']) == pytest.approx(
        vehicle_bag.NOISE['velocity'], rel=0.3)
    assert np.std(default['fx'] - quiet['fx']) == pytest.approx(
        vehicle_bag.NOISE['force'], rel=0.3)
    assert default['imu_cov'][[0, 4, 8]].tolist() == [vehicle_bag.NOISE['acceleration'] ** 2] * 3
    # The truth is the same drive, whatever the noise.
    assert np.array_equal(default['true_load'], quiet['true_load'])
    assert np.array_equal(double['true_load'], quiet['true_load'])


def test_the_seed_repeats_the_noise(noise_bags):
    default, again, other = noise_bags['default'], noise_bags['again'], noise_bags['other']
    for name in ('accel_z', 'omega', 'vy', 'fx'):
        assert np.array_equal(default[name], again[name]), name
        assert not np.array_equal(default[name], other[name]), name


@pytest.mark.parametrize('args, needle', [
    (['--measured', 'mf61'], '--measured does not apply to --scenario vehicle'),
    (['--rate', '50'], '--rate does not apply'),
    (['--no-velocity'], '--no-velocity does not apply'),
    (['--wheels', 'a,b,c'], 'has 4 wheels'),
    (['--duration', '0.02'], 'too short for --scenario vehicle'),
    (['--tir-file', 'missing.tir'], 'missing.tir'),
])
def test_bad_vehicle_options(tmp_path, capsys, args, needle):
    assert make_bag.main([str(tmp_path / 'out'), '--scenario', 'vehicle', *args]) == 1
    err = capsys.readouterr().err
    assert err.startswith('tire_force_make_bag: error: ') and needle in err, err
    assert not (tmp_path / 'out').exists()


@pytest.mark.parametrize('option', ['--tir-file', '--rear-tir-file'])
def test_tir_file_is_only_for_the_vehicle(tmp_path, capsys, option):
    assert make_bag.main([str(tmp_path / 'out'), option, 'car_205_60R15.tir']) == 1
    assert "--tir-file and --rear-tir-file are the vehicle scenario's tyres" in \
        capsys.readouterr().err


def test_wheel_odometry_has_no_lateral_velocity_and_the_imu_may_have_no_orientation(tmp_path):
    out = tmp_path / 'wheel'
    assert make_bag.main([str(out), '--scenario', 'vehicle', '--duration', '1',
                          '--odometry', 'wheel', '--no-imu-orientation']) == 0
    messages, _ = read_all(out)
    odom = [m for _, m in messages['/odom']]
    assert all(m.twist.twist.linear.y == 0.0 for m in odom)
    assert len({m.twist.twist.linear.x for m in odom}) > 10  # vx keeps its noise
    assert all(m.orientation_covariance[0] == -1.0 for _, m in messages['/imu'])


def test_odometry_options_are_the_vehicle_scenario_s(tmp_path, capsys):
    assert make_bag.main([str(tmp_path / 'x'), '--scenario', 'drive', '--odometry',
                          'wheel']) == 1
    assert '--odometry and --no-imu-orientation apply to --scenario vehicle only' in \
        capsys.readouterr().err
