"""The comparison report's plots: load bands, readable tick labels, legends off the data."""

from pathlib import Path

import numpy as np
from tire_force_node.bag import report
from tire_force_node.bag.comparison import BagInputs, evaluate
from tire_force_node.bag.samples import WheelSamples
from tire_force_node.models import make_model

MODELS = ('dugoff', 'modified_dugoff', 'mf61')


def comparison_of(slip_ratio, slip_angle, loads, wheels=('front_left',)):
    """Return the comparison of MODELS against the Magic Formula on these samples per wheel."""
    count = len(loads)
    samples = {wheel: WheelSamples(wheel, np.arange(count) * 10_000_000,
                                   np.asarray(slip_ratio, float), np.asarray(slip_angle, float),
                                   np.zeros(count), np.asarray(loads, float),
                                   np.full(count, 15.0)) for wheel in wheels}
    bag = BagInputs(Path('bag'), list(wheels), samples)
    return evaluate([bag], {name: make_model(name) for name in MODELS}, 'magic_formula',
                    make_model('magic_formula'))


def figures_of(monkeypatch):
    """Make the plot functions hand their figures to the returned list instead of saving."""
    figures = []
    monkeypatch.setattr(report, 'save_figure', lambda figure, target: figures.append(figure))
    return figures


def test_load_bands_without_samples_are_left_out(monkeypatch):
    # Two loads: the tercile edges are 4000, 4333, 4667 and 5000 N; the middle band holds
    # no sample, so there is no panel (and no median of nothing) for it.
    comparison = comparison_of([-0.05, -0.2], [0.02, 0.1], [4000.0, 5000.0])
    bands = report.load_bands(list(comparison.series.values()))
    assert [list(band) for band in bands] == [[4000.0, 4000.0 + 1000.0 / 3],
                                              [4000.0 + 2000.0 / 3, 5000.0]]
    figures = figures_of(monkeypatch)
    report.plot_force_vs_slip(comparison, {'dugoff': make_model('dugoff')}, Path('f.png'))
    titles = [ax.get_title() for ax in figures[0].axes]
    assert titles == ['Fz 4000–4333 N (curves at 4000 N)', 'Fz 4667–5000 N (curves at 5000 N)'] * 2
    report.plt.close(figures[0])
