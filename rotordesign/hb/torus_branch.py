"""The quasi-periodic branch born at a Neimark–Sacker point, traced over speed.

At a Neimark–Sacker point (speed Ω₀, multiplier μ = e^{iθ}) of a periodic branch the torus has
zero size; next to it, it is the periodic orbit plus a small multiple of the critical Floquet
mode δu(t) = e^{iβt} p(t) (:func:`~rotordesign.stability.floquet_mode`). Its strongest line
fixes ω₂ = β + m*Ω, and each line β + mΩ = ω₂ + (m − m*)Ω is the torus pair (m − m*, 1)
(:mod:`rotordesign.hb.torus`). The start solves the torus HB with the amplitude r of the mode's
(0, 1) component fixed and Ω free (the torus branch is not a function of Ω at Ω₀: it grows like
√|Ω − Ω₀|), then the continuation follows it over Ω, away from Ω₀, with ω₂ an unknown.

For each point the envelope of the orbit radius (min and max of √(v² + w²) over the torus, i.e.
over all time of the quasi-periodic motion) is read off a 48 × 48 grid, with the max ε of each
element. The branch ends where a validity measure reaches its limit, where the torus shrinks
back onto the periodic orbit (a second Neimark–Sacker point), at the end of the range — or where
the continuation fails (e.g. phase locking: the motion on the torus is then periodic and the
two-frequency ansatz has no smooth solution); the message says which. Torus stability is not
computed: a Newmark run is the check (studies/sfd_support1_quasiperiodic).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rotordesign.continuation.arclength import Settings, trace
from rotordesign.hb.torus import TorusBalance
from rotordesign.stability import floquet_mode
from rotordesign.units import RPM

ENVELOPE_GRID = 48


# a torus traced from one Neimark–Sacker point that ends by shrinking onto the periodic orbit
# ends at another: the same family (hb_bifurcations.extend does not trace it again from there)
SHRANK = "the torus shrank back onto the periodic orbit"


@dataclass(frozen=True)
class TorusBranch:
    speeds: np.ndarray  # Ω [rad/s]
    secondary: np.ndarray  # ω₂ [rad/s]
    states: np.ndarray  # (points, n + 1): torus coefficients and ω₂
    locations: tuple[str, ...]
    radius_min: np.ndarray  # (points, locations) envelope of the orbit radius [m]
    radius_max: np.ndarray
    eps_names: tuple[str, ...]
    eps: np.ndarray  # (points, elements) max validity measure over the torus
    status: str
    message: str
    n_harmonics: int
    start_speed: float  # Ω₀ of the Neimark–Sacker point [rad/s]

    def ends_at(self, speed: float) -> bool:
        """Whether this torus shrank back onto the periodic orbit at ``speed`` [rad/s] (within
        two of its last steps): the Neimark–Sacker point there is this family's other end."""
        if not self.message.startswith(SHRANK) or len(self.speeds) < 2:
            return False
        return abs(speed - self.speeds[-1]) <= 2 * abs(self.speeds[-1] - self.speeds[-2])

    def as_dict(self) -> dict:
        """Plain JSON types: range, ω₂ and the envelope at the ends, status."""
        if not len(self.speeds):
            return {"n_points": 0, "status": self.status, "message": self.message}
        ends = [0, len(self.speeds) - 1]
        return {
            "n_points": int(len(self.speeds)),
            "status": self.status,
            "message": self.message,
            "start_rpm": self.start_speed * RPM,
            "speed_range_traced_rpm": [
                float(self.speeds.min() * RPM),
                float(self.speeds.max() * RPM),
            ],  # fmt: skip
            "secondary_hz": [float(self.secondary[i] / (2 * np.pi)) for i in ends],
            "radius_envelope_m": {
                name: [[float(self.radius_min[i, j]), float(self.radius_max[i, j])] for i in ends]
                for j, name in enumerate(self.locations)
            },  # fmt: skip
            "largest_radius": self.largest_radius(),
        }

    def largest_radius(self) -> dict:
        """{location: {"amplitude_m", "rpm"}}: the largest orbit radius the quasi-periodic motion
        reaches over the traced points, and where — the torus' counterpart of a peak (its
        envelope can rise above every stable periodic amplitude)."""
        if not len(self.speeds):
            return {}
        i = np.argmax(self.radius_max, axis=0)
        return {name: {"amplitude_m": float(self.radius_max[i[j], j]),
                       "rpm": float(self.speeds[i[j]] * RPM)}
                for j, name in enumerate(self.locations)}  # fmt: skip


def torus_start(tb: TorusBalance, hb, model, x, speed: float, mu: complex, rel: float = 0.03):
    """(x₀, Ω₀, direction) on the torus branch next to the Neimark–Sacker point (x, speed, μ) of
    the periodic branch of ``hb`` (Floquet ``model``): the torus with its (0, 1) amplitude fixed
    at ``rel`` × the orbit's largest coefficient, solved with Ω free."""
    k, bs, n = tb.k, tb.basis, tb.n_coef_unknowns
    beta, P = floquet_mode(model, x, speed, mu, 64)
    M = P.shape[0] // 2
    strongest = int(np.argmax(np.linalg.norm(P, axis=1)))
    omega2 = beta.imag + (strongest - M) * speed
    sign = 1 if omega2 > 0 else -1
    X = np.zeros(n)
    periodic = np.asarray(x).reshape(-1, k)
    X[:k] = periodic[0]
    for h in range(1, min(hb.n_harmonics, bs.n_harmonics) + 1):
        a, b = bs.rows((h, 0), k)
        X[a], X[b] = periodic[2 * h - 1], periodic[2 * h]
    c = int(np.argmax(np.abs(P[strongest])))  # the coordinate of the phase condition
    ref = P[strongest, c] if sign > 0 else np.conj(P[strongest, c])
    scale = float(np.abs(periodic).max())
    r, tol = rel * scale, 1e-10 * scale
    for m in range(P.shape[0]):
        j = sign * (m - strongest)
        if (j, 1) not in bs.pairs:
            continue
        V = (P[m] if sign > 0 else np.conj(P[m])) / ref * r
        a, b = bs.rows((j, 1), k)
        X[a], X[b] = V.real, -V.imag
    tb.phase = bs.rows((0, 1), k)[1].start + c
    amp = bs.rows((0, 1), k)[0].start + c
    z = np.append(np.append(X, abs(omega2)), speed)
    best = float("inf")
    try:
        for _ in range(30):  # Newton on (R, a_amp − r) in (X, ω₂, Ω)
            R, Jx, Jl = tb.residual(z[:-1], z[-1])
            G = np.append(R, z[amp] - r)
            best = min(best, float(np.abs(G).max()))
            if np.abs(G).max() < tol:
                break
            A = np.zeros((n + 2, n + 2))
            A[: n + 1, : n + 1], A[: n + 1, n + 1], A[n + 1, amp] = Jx, Jl, 1.0
            z = z - np.linalg.solve(A, G)
            if not np.all(np.isfinite(z)):  # diverged: D(ω) of nan would read "singular"
                raise FloatingPointError("the Newton iterate is not finite")
        else:
            raise FloatingPointError(f"best residual {best:.3g} m against {tol:.3g} m")
    except (FloatingPointError, np.linalg.LinAlgError) as err:
        raise RuntimeError(
            f"no torus found next to the Neimark–Sacker point at {speed * RPM:.1f} rpm (Newton "
            f"diverged: {err}){_truncation_note(tb, hb, X, periodic, speed, omega2, scale)}"
        ) from err
    _, Jx, Jl = tb.residual(z[:-1], z[-1])
    null = np.linalg.svd(np.column_stack([Jx, Jl]))[2][-1]  # the branch's tangent in (x, Ω)
    return z[:-1], float(z[-1]), null * np.sign(null[amp])  # growing away from the point


def _truncation_note(tb: TorusBalance, hb, X, periodic, speed, omega2, scale) -> str:
    """Why the start may fail: the torus basis |j| + |l| ≤ H_T holds the periodic orbit's
    harmonics up to H_T only; a periodic branch traced with more (H) that carry a part of the
    orbit is no solution of the torus HB, and Newton from it can diverge (the pd_window rotor,
    H = 7, torus H_T = 3: the orbit's residual in the torus basis is 80 % of its size)."""
    H, HT = hb.n_harmonics // getattr(hb, "divisor", 1), tb.basis.n_harmonics
    if HT >= H:
        return ""
    Xp = X.copy()
    for m in range(1, len(tb.basis.pairs)):
        if tb.basis.pairs[m][1]:  # the mode's (j, l ≥ 1) part off: the periodic orbit alone
            a, b = tb.basis.rows(tb.basis.pairs[m], tb.k)
            Xp[a], Xp[b] = 0.0, 0.0
    try:
        res = float(np.abs(tb.residual(np.append(Xp, abs(omega2)), speed)[0]).max())
    except np.linalg.LinAlgError:
        res = float("nan")
    cut = float(np.abs(periodic[2 * HT + 1 :]).max()) if periodic.shape[0] > 2 * HT + 1 else 0.0
    return (f"; the torus basis |j| + |l| ≤ {HT} (torus_harmonics) leaves out harmonics "
            f"{HT + 1}–{H} of the periodic orbit (H = {H}; their largest coefficient is "
            f"{100 * cut / scale:.2g} % of the orbit's), whose residual in the torus basis is "
            f"{100 * res / scale:.2g} % of its largest coefficient: set torus_harmonics ≥ "
            f"{H}")  # fmt: skip


def trace_torus(
    system,
    hb,
    model,
    bifurcation,
    speed_range: tuple[float, float],
    locations: dict[str, np.ndarray],
    n_harmonics: int = 3,
    settings: Settings | None = None,
    eps_limit: float = 0.95,
    n_grid: int | None = None,
) -> TorusBranch:
    """The torus branch from a Neimark–Sacker :class:`~rotordesign.bifurcations.Bifurcation`
    of a periodic branch of ``hb`` (Floquet ``model``), over ``speed_range`` [rad/s]."""
    tb = TorusBalance(system, n_harmonics, n_grid)
    settings = settings or Settings()
    names = tuple(locations)
    placements = [np.asarray(locations[m], dtype=float).reshape(system.n_dof, -1) for m in names]
    try:
        x0, w0, direction = torus_start(tb, hb, model, bifurcation.state, bifurcation.speed,
                                        bifurcation.multiplier)  # fmt: skip
    except (RuntimeError, np.linalg.LinAlgError) as err:
        return _empty(names, n_harmonics, bifurcation.speed, str(err))
    n = tb.n_coef_unknowns
    xs = float(np.abs(x0[:n]).max()) or 1.0
    x_scale = np.append(np.full(n, xs), abs(x0[n]))
    grid = _grid(tb)
    size0 = _torus_size(tb, x0)

    def check(x, w):
        eps = _eps(tb, x, grid)
        for name, value in eps.items():
            if value >= eps_limit:
                return f"{name}: ε = {value:.4f} ≥ limit {eps_limit:g} at {w * RPM:.1f} rpm"
        if _torus_size(tb, x) < 0.1 * size0:
            return f"{SHRANK} at {w * RPM:.1f} rpm (a second Neimark–Sacker point)"
        return None

    span = abs(speed_range[1] - speed_range[0])
    branch = trace(tb, x0, speed_range, x_scale=x_scale, lam_scale=span, r_scale=xs,
                   settings=settings, check=check, lam_start=w0, direction=direction)  # fmt: skip
    rmin = np.zeros((len(branch.lam), len(names)))
    rmax = np.zeros_like(rmin)
    for i, (x, w) in enumerate(zip(branch.x, branch.lam, strict=True)):
        for j, P in enumerate(placements):
            rmin[i, j], rmax[i, j] = radius_envelope(tb, x, w, P)
    eps_all = [_eps(tb, x, grid) for x in branch.x]
    eps_names = tuple(eps_all[0]) if eps_all else ()
    eps = np.array([[e[m] for m in eps_names] for e in eps_all]).reshape(len(eps_all), -1)
    message = branch.message
    if branch.status.name in ("STEP_TOO_SMALL", "MAX_STEPS"):
        message = (f"the torus could not be continued beyond {branch.lam[-1] * RPM:.1f} rpm "
                   f"({branch.message}; e.g. phase locking)")  # fmt: skip
    return TorusBranch(branch.lam, branch.x[:, n], branch.x, names, rmin, rmax, eps_names, eps,
                       branch.status.name, message, n_harmonics, bifurcation.speed)  # fmt: skip


def radius_envelope(tb: TorusBalance, x, speed: float, placement) -> tuple[float, float]:
    """(min, max) over the torus of the radius √(Σ directions²) at ``placement`` (n × 1|2)."""
    ph = tb.response(x, speed, placement)  # (pairs, m)
    pairs = np.stack([ph[1:].real, -ph[1:].imag], axis=1).reshape(-1, ph.shape[1])  # a, b rows
    coef = np.concatenate([ph[:1].real, pairs])
    r = np.sqrt((tb.samples(coef, ph.shape[1], ENVELOPE_GRID) ** 2).sum(axis=1))
    return float(r.min()), float(r.max())


def _grid(tb: TorusBalance) -> np.ndarray:
    t = 2 * np.pi * np.arange(ENVELOPE_GRID) / ENVELOPE_GRID
    a, b = np.meshgrid(t, t, indexing="ij")
    return tb.basis.matrix(a.ravel(), b.ravel())


def _eps(tb: TorusBalance, x, E: np.ndarray) -> dict[str, float]:
    """Max validity measure (ε) of each element over the torus grid."""
    u = E @ x[: tb.n_coef_unknowns].reshape(-1, tb.k)
    out = {}
    for e, sl in zip(tb.system.nonlinear, tb.system.local_slices(), strict=True):
        if e.law.measure is not None:
            vals = e.law.measure.map(u.shape[0])(u[:, sl].T, e.params)
            out[e.name] = float(np.max(np.asarray(vals)))
    return out


def _torus_size(tb: TorusBalance, x) -> float:
    """Norm of the coefficients with l ≠ 0: the torus's extent beyond the periodic orbit."""
    k, c = tb.k, np.asarray(x[: tb.n_coef_unknowns]).reshape(-1, tb.k)
    rows = [r for s, (_, l) in enumerate(tb.basis.pairs[1:]) if l for r in (2 * s + 1, 2 * s + 2)]
    return float(np.linalg.norm(c[rows])) if k else 0.0


def _empty(names, n_harmonics, speed, message) -> TorusBranch:
    z = np.zeros((0, len(names)))
    return TorusBranch(np.zeros(0), np.zeros(0), np.zeros((0, 0)), names, z, z, (),
                       np.zeros((0, 0)), "FAILED", message, n_harmonics, speed)  # fmt: skip


def write_csv(branch: TorusBranch, path: Path) -> Path:
    """One row per torus point: speed [rpm, Hz], ω₂ [Hz], radius envelope per location [m],
    max ε per element."""
    path = Path(path)
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["speed_rpm", "speed_hz", "secondary_hz"]
                   + [f"radius_{s}_{m}_m" for m in branch.locations for s in ("min", "max")]
                   + [f"eps_{e}" for e in branch.eps_names])  # fmt: skip
        for i, speed in enumerate(branch.speeds):
            w.writerow(
                [f"{speed * RPM:.6f}", f"{speed / (2 * np.pi):.6f}",
                 f"{branch.secondary[i] / (2 * np.pi):.6f}"]
                + [f"{v:.9e}" for j in range(len(branch.locations))
                   for v in (branch.radius_min[i, j], branch.radius_max[i, j])]
                + [f"{e:.6f}" for e in branch.eps[i]]
            )  # fmt: skip
    return path
