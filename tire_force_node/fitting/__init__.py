"""
Fitting tire-model parameters to data: data sources, the least-squares problem, reports.

* :mod:`tire_force_node.fitting.data`: the samples to fit (CSV, a reference model's sweep,
  a bag) as :class:`~tire_force_node.fitting.data.FitData`;
* :mod:`tire_force_node.fitting.problem`: free parameters, bounds and the bounded
  least-squares fit with its uncertainty;
* :mod:`tire_force_node.fitting.prior`: the fit with a prior toward the start values that
  holds weakly determined parameters and names them (the observed-force fit's);
* :mod:`tire_force_node.fitting.report`: errors per load band and the report tables;
* :mod:`tire_force_node.fitting.cli`: the ``tire_force_fit`` console script.

The fit evaluates the models of :mod:`tire_force_node.models` only; it has no equations.
May import the models, ``common``, the paper's sweeps and the bag tools' reader; no ROS.
"""

from tire_force_node.fitting.data import FitData, FitDataError
from tire_force_node.fitting.problem import fit, FitError, FitResult, FitSettings

__all__ = ['FitData', 'FitDataError', 'FitError', 'FitResult', 'FitSettings', 'fit']
