"""Pure-slip peaks on a grid: the interpolation error within its bound, the exact mask."""

from pathlib import Path

from bag_test_utils import make_drive_bag
import numpy as np
import pytest
from tire_force_node import paper
from tire_force_node.comparison import bag_comparison as comparison, metrics, peaks
from tire_force_node.models import make_model, MODEL_NAMES

RNG = np.random.default_rng(14)


def random_inputs(count, speed=(5.0, 35.0), camber=(0.0, 0.0)):
    """Return (Fz N, u m/s, gamma rad) drawn evenly from the ranges."""
    return (RNG.uniform(500.0, 9000.0, count), RNG.uniform(*speed, count),
            RNG.uniform(*camber, count))


@pytest.mark.parametrize('name', MODEL_NAMES)
def test_interpolated_peaks_err_less_than_the_bound(name):
    # 3000 samples the grid was not built on (only over their ranges): the interpolated
    # peaks differ from the per-sample search by less than the grid's bound, and the bound
    # is a useful one: at most 2.5 % of the largest peak (MF 5.2 clamps its load at FZMAX,
    # a kink the grid's linear pieces miss by ~50 N, 1.9 %; the other models stay < 1 %).
    model = make_model(name)
    inputs = random_inputs(3000, camber=(-0.05, 0.05) if name == 'mf61' else (0.0, 0.0))
    grid = peaks.PeakGrid(model, peaks.sample_grid(*inputs))
    exact = peaks.pure_slip_peaks(model, *inputs)
    for found, searched, bound in zip(grid.peaks(*inputs), exact, grid.bound):
        error = float(np.max(np.abs(found - searched)))
        assert error <= bound, (name, error, bound)
        assert bound < (0.025 if name == 'mf52' else 0.01) * float(np.max(searched))


def test_a_variable_with_few_values_is_taken_exactly():
    # Three loads and one speed: the grid holds exactly those values, so the peaks at the
    # samples are the searched ones to the last digit, with a zero bound.
    model = make_model('magic_formula')
    loads = np.repeat([3000.0, 4000.0, 6500.0], 4)
    speed = np.full(loads.size, 20.0)
    camber = np.zeros(loads.size)
    grid = peaks.PeakGrid(model, peaks.sample_grid(loads, speed, camber))
    assert [axis.size for axis in grid.axes] == [3, 1, 1]
    assert grid.bound == (0.0, 0.0)
    for found, searched in zip(grid.peaks(loads, speed, camber),
                               peaks.pure_slip_peaks(model, loads, speed, camber)):
        assert np.array_equal(found, searched)


def test_the_speed_is_dropped_only_where_the_peaks_ignore_it():
    inputs = random_inputs(500)
    sizes = {name: [a.size for a in peaks.PeakGrid(make_model(name),
                                                   peaks.sample_grid(*inputs)).axes]
             for name in ('magic_formula', 'modified_dugoff')}
    # The Magic Formula has no speed in it; the modified Dugoff's friction falls with it.
    assert sizes == {'magic_formula': [peaks.GRID_NODES, 1, 1],
                     'modified_dugoff': [peaks.GRID_NODES, peaks.GRID_NODES, 1]}


def brute_force_mask(model, forces, samples):
    """Return the linear-region mask from the peaks searched at every sample."""
    peak_fx, peak_fy = peaks.pure_slip_peaks(model, samples.normal_load, samples.speed,
                                             samples.camber)
    share = paper.LINEAR_SHARE
    return (np.abs(forces.fx) <= share * peak_fx) & (np.abs(forces.fy) <= share * peak_fy)


@pytest.mark.parametrize('name', MODEL_NAMES)
def test_linear_region_is_the_per_sample_search_on_a_drive(tmp_path, name):
    # A drive bag (braking in a turn past the peak): the grid path gives exactly the mask
    # of the per-sample search, samples on both sides of the 50 % line included.
    bag = comparison.load_bag(make_drive_bag(Path(tmp_path) / 'drive', rate=100.0,
                                             duration=6.0), 'magic_formula')
    model = make_model(name)
    for samples in bag.samples.values():
        forces = model.forces(samples.slip_ratio, samples.slip_angle, samples.normal_load,
                              samples.speed, samples.camber)
        mask = metrics.linear_region(model, forces, samples.normal_load, samples.speed,
                                     samples.camber)
        expected = brute_force_mask(model, forces, samples)
        assert np.array_equal(mask, expected)
        if name == 'linear':  # no peak inside the searched slips: all of it is linear
            assert np.count_nonzero(mask) == mask.size
        else:
            assert 0 < np.count_nonzero(mask) < mask.size


def test_samples_on_the_line_are_decided_by_the_searched_peak():
    # Forces set to exactly half the searched peak (inside) and a hair above (outside), at
    # loads between the grid's nodes, where the interpolated peak is off by up to its
    # bound: only the exact search gets every one right.
    model = make_model('magic_formula')
    loads = np.linspace(1000.0, 8000.0, 301)
    speed = np.full(loads.size, 15.0)
    camber = np.zeros(loads.size)
    peak_fx, _ = peaks.pure_slip_peaks(model, loads, speed, camber)
    half = paper.LINEAR_SHARE * peak_fx
    fx = np.concatenate([half, half * (1 + 1e-9)])
    forces = type(model.forces(0.0, 0.0, 1.0))(fx, np.zeros(fx.size), np.zeros(fx.size))
    twice = [np.concatenate([v, v]) for v in (loads, speed, camber)]
    # The grid alone misjudges some of them (else this test would prove nothing).
    grid = peaks.PeakGrid(model, peaks.sample_grid(*twice))
    assert grid.bound[0] > 0.0
    guess = np.abs(fx) <= paper.LINEAR_SHARE * grid.peaks(*twice)[0]
    expected = np.concatenate([np.ones(loads.size, bool), np.zeros(loads.size, bool)])
    assert not np.array_equal(guess, expected)
    assert np.array_equal(metrics.linear_region(model, forces, *twice), expected)
