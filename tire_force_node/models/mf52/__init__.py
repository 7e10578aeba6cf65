"""
Magic Formula 5.2 from ``.tir`` property files: FITTYP 6 and 21, Adams / Chrono PAC2002.

* :mod:`.coefficients`: the MF 5.2 keys (no pressure terms, the camber shift PHY3);
* :mod:`.model`: the ``mf52`` :class:`~tire_force_node.models.base.TireModel`.

The reader, equations, limits and outputs are those of ``mf61``
(:mod:`tire_force_node.models.tir_equations` switches to the MF 5.2 forms of SHy, Mz
and My as MFeval does for FITTYP 6).
"""

from tire_force_node.models.mf52.model import MF52

__all__ = ['MF52']
