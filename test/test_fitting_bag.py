"""tire_force_fit --bag: parameters recovered from real bags of measured forces; bad bags."""

import csv

from bag_test_utils import load, NS, slip, T0, wheel_messages, write_messages
import pytest
from tire_force_node.bag import topics
from tire_force_node.bag.store import MESSAGES
from tire_force_node.common.param_file import model_from_params_file
from tire_force_node.comparison import compare
from tire_force_node.fitting import cli
from tire_force_node.fitting.bag_source import read_bags
from tire_force_node.messages import conversion
from tire_force_node.models import make_model
from tire_force_node.simulation import make_bag

DUGOFF_DEFAULTS = make_model('dugoff').parameters
START = ['--set', 'mu0=0.6', '--set', 'longitudinal_stiffness=50000', '--set',
         'cornering_stiffness=40000']


@pytest.fixture(scope='module')
def drive_bags(tmp_path_factory):
    """Two short drive bags (sqlite3, mcap) measured by the default Dugoff + 20 N noise."""
    folder = tmp_path_factory.mktemp('bags')
    bags = []
    for storage, seed in (('sqlite3', '1'), ('mcap', '2')):
        path = folder / storage
        assert make_bag.main(['--scenario', 'drive', '--duration', '4', '--rate', '50',
                              '--storage', storage, '--seed', seed, '--measured', 'dugoff',
                              '--noise', '20', str(path)]) == 0
        bags.append(str(path))
    return bags


def test_bag_fit_recovers_the_measuring_model(drive_bags, tmp_path, capsys):
    out = tmp_path / 'fit.yaml'
    args = ['--model', 'dugoff', '--bag', drive_bags[0], '--bag', drive_bags[1]]
    assert cli.main(args + START + ['-o', str(out), '--plot', str(tmp_path / 'p.png')]) == 0
    report = capsys.readouterr().out
    # 4 s at 50 Hz, 4 wheels, 2 bags: 1600 samples with Fx and Fy each.
    assert ': 1600 samples, 3200 measured force values.' in report
    _, fitted = model_from_params_file(out)
    # Tolerance: 2 % (the report's standard errors are 0.1 to 1 % of these values).
    for name, value in DUGOFF_DEFAULTS.items():
        assert fitted.parameters[name] == pytest.approx(value, rel=0.02), name
    assert (tmp_path / 'p.png').stat().st_size > 0


def test_bag_wheels_are_selected(drive_bags):
    data = read_bags(drive_bags[:1], wheels=['front_left', 'rear_right'])
    assert len(data) == 400
    assert 'wheels front_left, rear_right' in data.source


def test_bag_without_measured_forces_names_the_topic(tmp_path, capsys):
    bag = tmp_path / 'inputs_only'
    assert make_bag.main(['--scenario', 'paper', '--duration', '1', '--rate', '20',
                          '--wheels', 'front_left', str(bag)]) == 0
    out = tmp_path / 'fit.yaml'
    assert cli.main(['--model', 'dugoff', '--bag', str(bag), '-o', str(out)]) == 1
    err = capsys.readouterr().err
    assert str(bag) in err and '/front_left/measured_force' in err
    assert not out.exists()


def test_samples_without_measured_force_are_counted_not_fitted(tmp_path, capsys):
    # Three slips with loads; a measured force for the first two stamps only.
    def measured(stamp, fx, fy):
        return conversion.build_wrench_stamped(MESSAGES, stamp, 'front_left', fx, fy,
                                               4000.0, 0.0)
    messages = []
    for i, (kappa, fx) in enumerate(((-0.05, -2500.0), (-0.1, -3000.0), (-0.2, 0.0))):
        stamp = T0 + i * 10_000_000
        messages += [('/front_left/load', topics.WRENCH_STAMPED, stamp, load(stamp, 4000.0)),
                     ('/front_left/slip', topics.VECTOR3_STAMPED, stamp,
                      slip(stamp, kappa, 0.02))]
        if i < 2:
            messages.append(('/front_left/measured_force', topics.WRENCH_STAMPED, stamp,
                             measured(stamp, fx, -300.0)))
    bag = write_messages(tmp_path / 'partial', 'sqlite3', messages)
    data = read_bags([str(bag)])
    assert len(data) == 3 and data.measured_count() == 4
    assert any('1 sample(s) without a W/measured_force' in note for note in data.notes)
    # 4 measured values (Fx, Fy of two stamps) cannot determine the 4 Dugoff parameters.
    out = tmp_path / 'fit.yaml'
    assert cli.main(['--model', 'dugoff', '--bag', str(bag), '-o', str(out)]) == 1
    assert not out.exists()
    assert 'too few samples: 4 measured force value(s)' in capsys.readouterr().err


def test_fitted_yaml_is_a_compare_variant(drive_bags, tmp_path):
    # Fit the modified Dugoff to the bag (measured by the default Dugoff), then compare it
    # as a variant against the measured forces: it must beat the unfitted model.
    fitted = tmp_path / 'modified_fit.yaml'
    assert cli.main(['--model', 'modified_dugoff', '--bag', drive_bags[0], '--fix',
                     'mu0,friction_reduction', '-o', str(fitted)]) == 0
    out = tmp_path / 'compare'
    assert compare.main(['--out', str(out), '--reference', 'measured', '--models',
                         'modified_dugoff', '--variant', f'fitted={fitted}',
                         drive_bags[0]]) == 0
    with open(out / 'metrics.csv', newline='') as stream:
        rmse = {(row['model'], row['component']): float(row['rmse'])
                for row in csv.DictReader(stream) if row['scope'] == 'all'}
    for component in ('fx', 'fy'):
        assert rmse[('fitted', component)] < 0.5 * rmse[('modified_dugoff', component)]


def velocity_gap_bag(path):
    """front_left slips 0.1 s apart for 1 s, a W/velocity of 20 m/s with the first only."""
    messages = wheel_messages('front_left', [(T0 + k * NS // 10, -0.05, 0.02, 4000.0,
                                              20.0 if k == 0 else None) for k in range(10)])
    messages += [('/front_left/measured_force', topics.WRENCH_STAMPED, T0 + k * NS // 10,
                  conversion.build_wrench_stamped(MESSAGES, T0 + k * NS // 10, 'front_left',
                                                  -1500.0, -700.0, 4000.0, 0.0))
                 for k in range(10)]
    return str(write_messages(path, 'sqlite3', messages))


def test_bag_velocity_timeout_decides_which_slips_take_the_speed_option(tmp_path):
    bag = velocity_gap_bag(tmp_path / 'gap')
    # The node's default 0.5 s: the velocity serves the slips up to 0.5 s after it.
    assert read_bags([bag]).speed.tolist() == [20.0] * 6 + [15.0] * 4
    args = cli.build_parser().parse_args(['--model', 'dugoff', '--bag', bag, '-o', 'x.yaml',
                                          '--velocity-timeout', '0.25', '--speed', '12'])
    assert cli.load_data(args).speed.tolist() == [20.0] * 3 + [12.0] * 7


@pytest.mark.parametrize('option', ['--velocity-timeout', '--load-timeout'])
@pytest.mark.parametrize('value', ['-0.1', 'nan', 'inf'])
def test_bag_timeouts_out_of_range_are_usage_errors(tmp_path, capsys, option, value):
    with pytest.raises(SystemExit) as stop:
        cli.main(['--model', 'dugoff', '--bag', 'b', '-o', str(tmp_path / 'x.yaml'), option,
                  value])
    assert stop.value.code == 2
    assert f"argument {option}: must be a finite number >= 0 s, got '{value}'" \
        in capsys.readouterr().err


def test_score_from_reports_the_unseen_window_of_the_same_bags(drive_bags, tmp_path, capsys):
    # Fitted on 0-2.5 s, scored on 2.5-4 s: the fitted Dugoff's errors there are the 20 N
    # noise (its own model measured the bag), its start's far more; the numbers are those
    # of fitting.holdout.scores on the window read as the fit reads its data.
    from tire_force_node.fitting.holdout import scores
    out = tmp_path / 'fit.yaml'
    argv = ['--model', 'dugoff', '--bag', drive_bags[0], '--until', '2.5', '--score-from',
            '2.5', '--set', 'cornering_stiffness=20000', '-o', str(out)]
    assert cli.main(argv) == 0
    report = capsys.readouterr().out
    held_out = report.split('## Held out: ', 1)[1]
    assert held_out.startswith(f'bag {drive_bags[0]}') and '2.5 s to the end' in held_out
    args = cli.build_parser().parse_args(argv)
    data = cli.held_out_data(args)
    assert data.speed.size == 4 * 75   # 1.5 s at 50 Hz, four wheels
    _, fitted = model_from_params_file(out)
    errors = scores(data, [('fitted', fitted), ('start', make_model(
        'dugoff', cornering_stiffness=20000.0))])
    assert 15.0 < errors['fitted']['Fy'][1] < 25.0
    assert errors['start']['Fy'][1] > 5.0 * errors['fitted']['Fy'][1]
    # The report's RMSE table: per load band, start and fitted side by side.
    worst = held_out.split('RMSE per load band')[1].split('| **worst band** | ')[1]
    fx_start, fx_fitted, fy_start, fy_fitted = map(float, worst.split(' |')[:4])
    assert 15.0 < fy_fitted < 25.0 and fy_start > 5.0 * fy_fitted
    assert cli.main(['--model', 'dugoff', '--reference', 'dugoff', '--score-from', '1',
                     '-o', str(out)]) == 1
    assert 'give --bag' in capsys.readouterr().err
