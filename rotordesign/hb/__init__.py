"""Harmonic balance: Fourier/AFT operators, the condensed residual, and FRCs by continuation.

Knows :class:`rotordesign.system.SecondOrderSystem` only, never the rotor.
"""

from rotordesign.hb.fourier import FourierBasis, basis_matrix, from_phasors
from rotordesign.hb.frc import FRC, FoldPoint, frc, write_csv
from rotordesign.hb.residual import HarmonicBalance, ParameterView, orbit_amplitude

__all__ = [
    "FRC",
    "FoldPoint",
    "FourierBasis",
    "HarmonicBalance",
    "ParameterView",
    "basis_matrix",
    "frc",
    "from_phasors",
    "orbit_amplitude",
    "write_csv",
]
