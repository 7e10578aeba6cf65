"""
The paper reproduced: Dugoff and modified Dugoff against the Magic Formula (ICNTE 2017).

``study`` holds the paper's sweeps, loads and comparison rows (imported here, so
``from tire_force_node import paper`` gives them); ``report`` is the ``tire_force_paper``
console script (figures, table, claims). Imports the models only, no ROS.
"""

from tire_force_node.paper.study import (BRAKING_SLIP_ANGLE, COLUMNS, compare, COMPARED,
                                         linear_region, LINEAR_SHARE, LOADS, MAX_SLIP_ANGLE_DEG,
                                         plotted_force, REFERENCE, Row, row_values, SPEED, Sweep,
                                         sweeps)

__all__ = ['BRAKING_SLIP_ANGLE', 'COLUMNS', 'COMPARED', 'LINEAR_SHARE', 'LOADS',
           'MAX_SLIP_ANGLE_DEG', 'REFERENCE', 'Row', 'SPEED', 'Sweep', 'compare',
           'linear_region', 'plotted_force', 'row_values', 'sweeps']
