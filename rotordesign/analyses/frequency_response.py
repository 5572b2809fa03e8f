"""Linear unbalance response in the frequency domain: one complex LU per speed.

The load is ``Ω² (f_cos cos Ωt + f_sin sin Ωt) = Re(F e^{iΩt})`` with ``F = Ω² (f_cos − i f_sin)``
(check: Re((a − ib)(cos Ωt + i sin Ωt)) = a cos Ωt + b sin Ωt). With q = Re(Q e^{iΩt}):

    (K − Ω² M + iΩ (C + Ω G)) Q = Ω² (f_cos − i f_sin)

Only the linear rotor enters: SFD and cubic support forces are left out (that is the paper's
"linear" case; the nonlinear responses come from Newmark and harmonic balance) unless a
linearised system is passed (``system=modal_system(rotor, linearise=True)``: each SFD its
tangent damper about the static state). Bearings and seals tabulated over speed are taken at each
speed: K(Ω), C(Ω).

Orbit of a point with v = Re(V e^{iθ}), w = Re(W e^{iθ}): r² = v² + w² =
½(|V|² + |W|²) + ½ Re((V² + W²) e^{2iθ}), so the semi-major axis (the project's
"amplitude": max radius over a period) is a = √(½(|V|² + |W|² + |V² + W²|)) and the
semi-minor b = √(½(|V|² + |W|² − |V² + W²|)). Equivalently a = |F| + |B|, b = ||F| − |B||
with the forward/backward circles F = (V + iW)/2, B = (V − iW)/2. Forward circular (W = −iV)
gives a = b = |V|.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from rotordesign.model.assembly import Rotor, assemble, rotor_system, unbalance_excitation
from rotordesign.model.config import RotorModel
from rotordesign.system import Excitation, SecondOrderSystem
from rotordesign.units import RPM


def orbit_axes(V, W) -> tuple[np.ndarray, np.ndarray]:
    """Semi-major and semi-minor axes [m] of the orbit (V, W complex amplitudes)."""
    V, W = np.asarray(V), np.asarray(W)
    mean = np.abs(V) ** 2 + np.abs(W) ** 2
    ecc = np.abs(V**2 + W**2)
    return np.sqrt(0.5 * (mean + ecc)), np.sqrt(np.clip(0.5 * (mean - ecc), 0.0, None))


def complex_load(excitation: Excitation, speed: float) -> np.ndarray:
    fc, fs = excitation.amplitude(speed)
    return fc - 1j * fs


class LinearSolves:
    """Q = D(Ω)⁻¹ F(Ω) at one speed after another, D(Ω) = K(Ω) − Ω² M + iΩ (C(Ω) + Ω G) of
    ``system`` (default: the rotor's linear matrices). Through the linear structure harmonic
    balance factors (its D_1): LAPACK's banded LU of an FE shaft, the two bending planes apart
    for an isotropic rotor, dense for small models, sparse LU for tabulated bearings. Measured on
    the paper rotor (176 DOFs): ~25 µs a speed, where assembling D(Ω) with scipy.sparse and
    factorising it with SuperLU cost ~0.5 ms."""

    def __init__(self, rotor: Rotor, excitation: Excitation, system: SecondOrderSystem | None):
        from rotordesign.hb.speed_receptance import linear_structure

        if system is None:
            system = SecondOrderSystem(rotor.M, rotor.C, rotor.G, rotor.K, excitation,
                                       dof_labels=rotor.dof_labels)  # fmt: skip
        self.n, self.excitation = rotor.n_dof, excitation
        self._lin = linear_structure(system)

    def __call__(self, speed: float) -> np.ndarray:
        """Complex response Q (n_dof,) at spin speed ``speed`` [rad/s]; q(t) = Re(Q e^{iΩt})."""
        F = complex_load(self.excitation, speed).astype(complex).reshape(-1, 1)
        try:
            Q = np.asarray(self._lin.solver_h(1, speed)(F)).reshape(-1)
        except (RuntimeError, np.linalg.LinAlgError):  # an exactly singular D(Ω)
            Q = np.full(self.n, np.nan)
        if not np.all(np.isfinite(Q)):
            raise RuntimeError(
                f"linear unbalance response at {speed * RPM:.1f} rpm is not finite: the undamped "
                "rotor is exactly at a natural frequency there (add damping or move the speed)"
            )
        return Q


def solve_at(
    rotor: Rotor, excitation: Excitation, speed: float, system: SecondOrderSystem | None = None
) -> np.ndarray:
    """Complex response Q (n_dof,) at one spin speed ``speed`` [rad/s] (:class:`LinearSolves`
    for many)."""
    return LinearSolves(rotor, excitation, system)(speed)


@dataclass(frozen=True)
class FrequencyResponse:
    """Complex response over a speed range; locations are axial positions or feature names."""

    rotor: Rotor
    speeds: np.ndarray  # [rad/s]
    Q: np.ndarray  # (n_speeds, n_dof) complex, q(t) = Re(Q e^{iΩt})
    system: SecondOrderSystem | None = None  # the linear system solved (None: rotor's K, C, G)

    @property
    def rpm(self) -> np.ndarray:
        return self.speeds * RPM

    def position(self, where: float | str) -> float:
        return self.rotor.location(where) if isinstance(where, str) else float(where)

    def vw(self, where: float | str) -> tuple[np.ndarray, np.ndarray]:
        """Complex V, W (n_speeds,) at a location (through the shape functions)."""
        b = self.rotor.placement(self.position(where))
        out = self.Q @ b
        return out[:, 0], out[:, 1]

    def amplitude(self, where: float | str) -> np.ndarray:
        """Max orbit radius [m] (semi-major axis) at each speed."""
        return orbit_axes(*self.vw(where))[0]

    def phase_deg(self, where: float | str) -> np.ndarray:
        """Phase of v: v(t) = |V| cos(Ωt + phase), relative to the load's cos Ωt [deg]."""
        return np.degrees(np.angle(self.vw(where)[0]))

    def orbit(self, where: float | str, index: int, n_points: int = 73):
        """One period of the orbit at ``speeds[index]``: (v, w) arrays [m]."""
        V, W = (c[index] for c in self.vw(where))
        theta = np.linspace(0, 2 * np.pi, n_points)
        e = np.exp(1j * theta)
        return np.real(V * e), np.real(W * e)


def unbalance_response(
    rotor_or_model: Rotor | RotorModel,
    speeds,
    excitation: Excitation | None = None,
    system: SecondOrderSystem | None = None,
) -> FrequencyResponse:
    """Linear response to the model's unbalances (or ``excitation``) at ``speeds`` [rad/s].

    ``system``: the linear system to solve (e.g. with the SFDs linearised); default the rotor's
    linear part, with bearings tabulated over speed taken at each speed."""
    rotor = assemble(rotor_or_model) if isinstance(rotor_or_model, RotorModel) else rotor_or_model
    excitation = excitation or unbalance_excitation(rotor)
    if system is None and (rotor.model.seals or any(s.tabulated for s in rotor.model.supports)):
        system = rotor_system(rotor.model, rotor, nonlinear=False)  # K(Ω), C(Ω)
    speeds = np.asarray(speeds, dtype=float)
    solve = LinearSolves(rotor, excitation, system)
    Q = np.array([solve(float(s)) for s in speeds])
    return FrequencyResponse(rotor, speeds, Q.reshape(len(speeds), rotor.n_dof), system)


@dataclass(frozen=True)
class Peak:
    rpm: float
    hz: float
    amplitude: float  # [m]


def peaks(response: FrequencyResponse, where: float | str, excitation: Excitation | None = None):
    """Local maxima of the amplitude at ``where``, each refined between its grid neighbours."""
    rotor = response.rotor
    excitation = excitation or unbalance_excitation(rotor)
    b = rotor.placement(response.position(where))
    amp = response.amplitude(where)
    speeds = response.speeds
    solve = LinearSolves(rotor, excitation, response.system)

    def neg_amp(speed: float) -> float:
        vw = solve(speed) @ b
        return -float(orbit_axes(vw[0], vw[1])[0])

    out = []
    for i in range(1, len(amp) - 1):
        if amp[i] >= amp[i - 1] and amp[i] > amp[i + 1]:
            res = minimize_scalar(
                neg_amp,
                bounds=(speeds[i - 1], speeds[i + 1]),
                method="bounded",
                options={"xatol": 1e-9 * speeds[i]},
            )
            speed, value = (res.x, -res.fun) if -res.fun >= amp[i] else (speeds[i], amp[i])
            out.append(Peak(float(speed * RPM), float(speed / (2 * np.pi)), float(value)))
    return out
