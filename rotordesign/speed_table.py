"""Coefficients tabulated over spin speed: a bearing's or seal's 2×2 stiffness and damping.

Fluid-film bearings and seals come as tables of coefficients over the rotor speed. A
:class:`SpeedTable` holds such a table, ``values[i]`` at ``speeds[i]`` [rad/s], and interpolates it
the way ROSS 3.x does (``ross/bearing_seal_element.py``, ``_AxisInterpolator``), so that a rotor
imported from ROSS sees the same coefficients at every speed:

* inside the table: PCHIP, the shape-preserving piecewise cubic Hermite interpolant (passes
  through every tabulated value, no overshoot, C¹ in the speed), one interpolant per entry;
* two points: the straight line through them; one point, or rows that are all equal: a
  constant (:func:`rows_equal`, the one test of "constant" the model's assembly uses too);
* outside the table: linear extrapolation from the end slope of the interpolant.

``interpolation="linear"`` selects piecewise-linear interpolation (and extrapolation) instead.
The Ω-derivative :meth:`SpeedTable.derivative` is exact for the interpolant (the harmonic
balance continuation needs ∂K/∂Ω and ∂C/∂Ω).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import PchipInterpolator

INTERPOLATIONS = ("pchip", "linear")


def rows_equal(values) -> bool:
    """True if every row of a table (values[i] at speeds[i]) is the first: one row, or rows
    that are all equal. Such a table is a constant, the same at every speed (in and outside it,
    whatever the interpolation). The one definition of "constant": :attr:`SpeedTable.constant`
    and :attr:`rotordesign.model.config.LinearCoefficients.tabulated` (which decides whether a
    bearing goes into K and C or is added per speed) both use it, so that no table is in
    neither place."""
    values = np.asarray(values, dtype=float)
    return bool(np.all(values == values[:1]))


@dataclass(frozen=True)
class SpeedTable:
    """``values`` (n_speeds, ...) at strictly increasing ``speeds`` (n_speeds,) [rad/s]."""

    speeds: np.ndarray
    values: np.ndarray
    interpolation: str = "pchip"
    _pieces: tuple = field(init=False, repr=False, compare=False)
    _constant: bool = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        speeds = np.asarray(self.speeds, dtype=float).ravel()
        values = np.asarray(self.values, dtype=float)
        if self.interpolation not in INTERPOLATIONS:
            raise ValueError(
                f"interpolation must be one of {INTERPOLATIONS}, got {self.interpolation!r}"
            )
        if speeds.size < 1 or values.shape[:1] != speeds.shape:
            raise ValueError(
                f"a speed table needs one value per speed: {speeds.size} speeds, values of "
                f"shape {values.shape}"
            )
        if np.any(np.diff(speeds) <= 0):
            raise ValueError("the speeds of a table must be strictly increasing")
        object.__setattr__(self, "speeds", speeds)
        object.__setattr__(self, "values", values)
        constant = rows_equal(values)
        object.__setattr__(self, "_constant", constant)
        pieces = None
        if not constant and speeds.size >= 3 and self.interpolation == "pchip":
            curve = PchipInterpolator(speeds, values, axis=0, extrapolate=False)
            slope = curve.derivative()
            pieces = (curve, slope, slope(speeds[0]), slope(speeds[-1]))
        object.__setattr__(self, "_pieces", pieces)

    @property
    def constant(self) -> bool:
        """True if the value is the same at every speed (:func:`rows_equal`)."""
        return self._constant

    def __call__(self, speed: float) -> np.ndarray:
        """The interpolated value at spin speed ``speed`` [rad/s]."""
        s, v = self.speeds, self.values
        if self._constant:
            return v[0].copy()
        if self._pieces is None:  # piecewise linear, the end segments extended
            i = int(np.clip(np.searchsorted(s, speed, side="right") - 1, 0, s.size - 2))
            t = (speed - s[i]) / (s[i + 1] - s[i])
            return (1 - t) * v[i] + t * v[i + 1]
        curve, _, lo_slope, hi_slope = self._pieces
        if speed < s[0]:
            return v[0] + (speed - s[0]) * lo_slope
        if speed > s[-1]:
            return v[-1] + (speed - s[-1]) * hi_slope
        return curve(speed)

    def derivative(self, speed: float) -> np.ndarray:
        """d(value)/dΩ at ``speed`` [per rad/s] (one-sided at the table's knots where linear)."""
        s, v = self.speeds, self.values
        if self._constant:
            return np.zeros_like(v[0])
        if self._pieces is None:
            i = int(np.clip(np.searchsorted(s, speed, side="right") - 1, 0, s.size - 2))
            return (v[i + 1] - v[i]) / (s[i + 1] - s[i])
        _, slope, lo_slope, hi_slope = self._pieces
        if speed < s[0]:
            return lo_slope.copy()
        if speed > s[-1]:
            return hi_slope.copy()
        return slope(speed)

    @classmethod
    def const(cls, value) -> SpeedTable:
        """A table with one entry: the same value at every speed."""
        return cls(np.zeros(1), np.asarray(value, dtype=float)[None])
