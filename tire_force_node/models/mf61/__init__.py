"""
Magic Formula 6.1/6.2 from TYDEX ``.tir`` property files.

* :mod:`.coefficients`: the MF 6.1 keys, their defaults and checks;
* :mod:`.model`: the ``mf61`` :class:`~tire_force_node.models.base.TireModel`.

Shared with ``mf52``: the ``.tir`` reader (:mod:`tire_force_node.models.tir_file`), the
family decision (``.tir_family``), the coefficient loading (``.tir_coefficients``), the
equations (``.tir_equations``) and the model base (``.tir_model``).
"""

from tire_force_node.models.mf61.model import MF61
from tire_force_node.models.tir_file import TirFileError
from tire_force_node.models.tir_model import FullResult

__all__ = ['FullResult', 'MF61', 'TirFileError']
