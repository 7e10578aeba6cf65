"""
Magic Formula 6.1/6.2 from TYDEX ``.tir`` property files.

* :mod:`.tir_file`: the ``.tir`` reader (sections, comments, quoted strings, UNITS);
* :mod:`.coefficients`: the MF 6.1 keys, their defaults and checks;
* :mod:`.equations`: the steady-state equations, vectorized or per sample;
* :mod:`.model`: the ``mf61`` :class:`~tire_force_node.models.base.TireModel`.
"""

from tire_force_node.models.mf61.model import FullResult, MF61
from tire_force_node.models.mf61.tir_file import TirFileError

__all__ = ['FullResult', 'MF61', 'TirFileError']
