"""The linear structure at each harmonic when bearings or seals are tabulated over speed.

With stiffness and damping K(Ω), C(Ω) that follow the spin speed (fluid-film bearings, seals:
:class:`~rotordesign.system.LinearElement` with a :class:`~rotordesign.speed_table.SpeedTable`),

    D_h(Ω)     = K(Ω) − (hΩ)² M + i hΩ (C(Ω) + Ω G),
    ∂D_h/∂Ω    = K'(Ω) − 2h²Ω M + i h (C(Ω) + 2Ω G) + i hΩ C'(Ω),

and D_0 = K(Ω) is no longer speed-free (∂D_0/∂Ω = K'(Ω)). K'(Ω), C'(Ω) are the exact derivatives
of the tables' interpolants. :class:`SpeedDependentStructure` has the interface of
:class:`~rotordesign.hb.receptance.LinearStructure` (``harmonic``, ``harmonics``, ``recover``,
``record_outputs``, ``transfer``) and factors each D_h(Ω) with one sparse LU (dense below
``DENSE_LIMIT`` DOFs). It is general: no plane split (a table's coefficients need not keep the
two planes alike) and none of the banded fast path's precomputed band storage — the isotropic
constant-coefficient structures keep that path untouched (:func:`linear_structure` chooses).
Each new factorisation of D_0 = K(Ω) is checked first (:func:`~rotordesign.hb.receptance.
require_held`): a K(Ω) singular to working precision leaves HB's 0th harmonic undetermined.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl

from rotordesign.hb.receptance import DENSE_LIMIT, LinearStructure, require_held
from rotordesign.system import SecondOrderSystem
from rotordesign.units import RPM


def linear_structure(system: SecondOrderSystem):
    """:class:`SpeedDependentStructure` if the system has speed-dependent linear elements, else
    the fast :class:`~rotordesign.hb.receptance.LinearStructure`."""
    return SpeedDependentStructure(system) if system.speed_dependent else LinearStructure(system)


class SpeedDependentStructure:
    """D_h(Ω) of a system with bearings or seals tabulated over speed (module docstring)."""

    path = "sparse LU per harmonic and speed (bearings or seals tabulated over speed)"
    split = None  # never the two-plane split
    band = None

    def __init__(self, system: SecondOrderSystem):
        self.system, self.n = system, system.n_dof
        self.dense = self.n <= DENSE_LIMIT
        self.M, self.G = (sp.csc_matrix(X, dtype=float) for X in (system.M, system.G))
        exc = system.excitation
        self.f = np.asarray(exc.f_cos, dtype=float) - 1j * np.asarray(exc.f_sin, dtype=float)
        self.power = exc.power
        self.f_static = None if exc.f_static is None else np.asarray(exc.f_static, dtype=float)
        self._last: dict[int, tuple[float, object]] = {}
        self._outputs: np.ndarray | None = None
        self._transfers: dict[tuple[int, float], tuple[np.ndarray, np.ndarray]] = {}

    def dyn(self, h: int, w: float):
        """D_h(Ω) (sparse)."""
        s = self.system
        D = sp.csc_matrix(s.stiffness(w), dtype=complex)
        if h:
            D = D - (h * w) ** 2 * self.M + 1j * h * w * sp.csc_matrix(s.damping(w))
        return D

    def ddyn(self, h: int, w: float):
        """∂D_h/∂Ω (sparse): the tables' slopes K'(Ω), C'(Ω) included."""
        s = self.system
        dD = sp.csc_matrix(s.stiffness_derivative(w), dtype=complex)
        if h:
            C = sp.csc_matrix(s.damping(w))  # C(Ω) + Ω G
            dC = sp.csc_matrix(s.damping_derivative(w))
            dD = dD - 2 * h * h * w * self.M + 1j * h * (C + w * self.G) + 1j * h * w * dC
        return dD

    def solver_h(self, h: int, w: float):
        """Solver of D_h(Ω), the last factorisation per harmonic kept (recovery reuses it)."""
        hit = self._last.get(h)
        if hit is not None and hit[0] == w:
            return hit[1]
        if h == 0:  # D_0 = K(Ω): held at this speed? (UnheldStructure otherwise)
            require_held(self.system, self.system.stiffness(w))
        D = self.dyn(h, w)
        if self.dense:
            Dd = D.toarray()
            solve = lambda rhs: np.linalg.solve(Dd, rhs)  # noqa: E731
        else:
            try:
                solve = spl.splu(D.tocsc()).solve
            except RuntimeError:
                raise np.linalg.LinAlgError(
                    f"harmonic h = {h}: D_{h}(Ω) at {w * RPM:.6g} rpm is singular (an undamped "
                    "mode at exactly this frequency, or an unsupported rotor)"
                ) from None
        self._last[h] = (w, solve)
        return solve

    load = LinearStructure.load  # F_h, from the same f, power, f_static and n

    def harmonic(self, h: int, w: float, B: np.ndarray, derivative: bool):
        """H_h = Bᵀ D_h⁻¹ B, U_h = Bᵀ D_h⁻¹ F_h and (with ``derivative``) their Ω-derivatives
        ∂(D⁻¹)/∂Ω = −D⁻¹ D' D⁻¹, ∂F_1/∂Ω = (p/Ω) F_1."""
        solve = self.solver_h(h, w)
        k = B.shape[1]
        Y = solve(np.column_stack([B.astype(complex), self.load(h, w)]))
        if self._outputs is not None:
            PY = self._outputs.T @ Y
            self._transfers[h, w] = (PY[:, :k], PY[:, k])
        Hh, Uh = B.T @ Y[:, :k], B.T @ Y[:, k]
        if not derivative:
            return Hh, Uh, None, None
        Z = solve(self.ddyn(h, w) @ Y)
        dF_ratio = self.power / w if h == 1 and w != 0 else 0.0
        return Hh, Uh, -B.T @ Z[:, :k], dF_ratio * Uh - B.T @ Z[:, k]

    def harmonics(self, n_harmonics: int, w: float, B: np.ndarray, derivative: bool):
        """:meth:`harmonic` for h = 1..H stacked, as LinearStructure.harmonics."""
        parts = [self.harmonic(h, w, B, derivative) for h in range(1, n_harmonics + 1)]
        out = [np.stack([p[i] for p in parts]) for i in range(2)]
        if not derivative:
            return (*out, None, None)
        return (*out, *(np.stack([p[i] for p in parts]) for i in (2, 3)))

    def record_outputs(self, P: np.ndarray | None) -> None:
        """As :meth:`LinearStructure.record_outputs`."""
        self._outputs = None if P is None else np.asarray(P, dtype=float)
        self._transfers = {}

    def transfer(self, h: int, w: float):
        return self._transfers.get((h, w))

    def recover(self, h: int, w: float, B: np.ndarray, Fnl_h: np.ndarray, P: np.ndarray):
        """Pᵀ q_h with q_h = D_h⁻¹ (F_h + B F_nl,h)."""
        hit = self.transfer(h, w)
        if hit is not None and P is self._outputs:
            return hit[0] @ Fnl_h + hit[1]
        return P.T @ self.solver_h(h, w)(self.load(h, w) + B @ Fnl_h)

    def design_derivative(self, *args, **kwargs):
        raise NotImplementedError(
            "design derivatives of a rotor with bearings or seals tabulated over speed are not "
            "available (the optimiser takes constant coefficients)"
        )
