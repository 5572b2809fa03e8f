"""Branches of periodic solutions not connected to the traced one (isolas), and the peak over
every stable branch found.

Continuation from one start shows only the branch it is on. A second branch — an isola
(a closed curve detached from the main branch, typically a large-amplitude one inside a
resonance) or an open branch crossing the range elsewhere — is found only from another start.
:func:`find_isolated_branches` tries, at a few speeds:

* HB solves (damped Newton) from the known solutions there scaled up (default ×1.5, ×2, ×3, and
  up to ε = ``eps_start`` for validity-limited laws such as the SFD) and from the response with
  the nonlinear forces switched off (the linear resonance, often far above the nonlinear one);
* optionally, time runs (:func:`~rotordesign.integrate.steady_state.steady_state`) from those
  scaled orbits: a periodic steady state is turned into HB coefficients (its local coordinates
  over one period, by FFT) and corrected by Newton; a sub-harmonic one (period k ≤ 4) on the
  period-k HB; one that never repeats is reported (quasi-periodic or chaotic motion) without a
  branch;
* in :mod:`rotordesign.analyses.fold_map`, the fold states where the fold curve in a second
  parameter turns as an isola (:meth:`~rotordesign.continuation.folds.FoldProblem.turn_kind`).

A converged solution that is on no known branch at that speed (each known one corrected by
Newton at that speed and compared, relative 1e-5) is traced over the whole range, both ways (a
closed curve ends where it started). Not being on a known branch at that speed does not make it
isolated: if the traced branch stopped short of the range (at the ε limit, say) and the found
one has an end inside the range too, the two may be one branch joined beyond where they stopped
(a trial rotor: the main branch stopped at ε = 0.97; the "isola" found had the fold at
3432.2 rpm the main branch turns at with ε < 0.999). :func:`relation` says which
(:data:`ISOLA`, :data:`ISOLATED` or :data:`MAY_JOIN`).

What it cannot guarantee: a branch none of the starts is attracted to (a Newton basin or a time
run's basin of attraction that misses every start) stays unseen; more speeds and scales make
that less likely, never impossible. Only HB solutions are found: a quasi-periodic or chaotic
attractor has no branch here (the time runs report where they met one).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from rotordesign.units import RPM

# how a found branch relates to the traced ones (:func:`relation`)
ISOLA = "isola"  # a closed curve apart from the traced branches
ISOLATED = "isolated"  # open, not connected to the traced branches inside the range
MAY_JOIN = "may join"  # it and a traced branch both stop inside the range: maybe one branch


@dataclass(frozen=True)
class SearchReport:
    """What the search tried and found (plain types for a case summary)."""

    speeds_rpm: tuple[float, ...]
    scales: tuple[float, ...]
    starts: int  # HB solves and time runs started
    new_branches: int
    time_runs: tuple[dict, ...] = ()  # per time run: rpm, scale, period (0: not periodic)
    relations: tuple[str, ...] = ()  # per new branch: ISOLA, ISOLATED or MAY_JOIN
    stopped: str = ""  # how the traced branch stopped short of the range ("" if it did not)

    def as_dict(self) -> dict:
        out = {
            "speeds_rpm": list(self.speeds_rpm),
            "scales": list(self.scales),
            "starts": self.starts,
            "new_branches": self.new_branches,
            "time_runs": list(self.time_runs),
            "guarantee": "none: a branch no start is attracted to stays unseen",
        }
        if self.new_branches:  # (a search that found nothing has nothing to relate)
            out["relations"] = list(self.relations)
            out["traced_stopped"] = self.stopped
        return out


def traced_stop(result) -> str:
    """How the traced branch (or a branch crossing it) stopped short of the range: "the ε
    limit" (the validity check), another reason, or "" if every one is complete (reached the
    range's end or closed on itself)."""
    for c in (result, *result.crossing):
        if c.status == "STOPPED":
            return "the ε limit"
        if c.status not in ("COMPLETED", "CLOSED"):
            return f"where it stopped ({c.status})"
    return ""


def relation(result, found, speed_range) -> str:
    """How a found branch relates to the traced ``result``: :data:`ISOLA` if it is a closed
    curve; :data:`MAY_JOIN` if the traced branch (or one crossing it) stopped short of the range
    and the found one has an end inside the range too (each may go on beyond its stop into the
    other: one branch); else :data:`ISOLATED` (not connected to the traced one in the range)."""
    if found.status == "CLOSED":
        return ISOLA
    lo, hi = min(speed_range), max(speed_range)
    at_end = lambda w: min(abs(w - lo), abs(w - hi)) <= 1e-9 * (hi - lo)  # noqa: E731
    inner = len(found.speeds) == 0 or not (at_end(found.speeds[0]) and at_end(found.speeds[-1]))
    return MAY_JOIN if traced_stop(result) and inner else ISOLATED


def relation_text(kind: str, stopped: str) -> str:
    """The words for a :func:`relation` (``stopped``: :func:`traced_stop`)."""
    if kind == ISOLA:
        return "isola (a closed branch apart from the traced one)"
    if kind == MAY_JOIN:
        return f"another branch (may join the traced one beyond {stopped})"
    return "isolated branch (not connected to the traced one in the range)"


def solutions_at(hb, curve, speed: float, tol: float = 1e-10) -> list[np.ndarray]:
    """Every solution of an FRC branch at ``speed``: each crossing of that speed interpolated,
    then corrected by Newton (``hb`` the HB the branch was traced on)."""
    out = []
    s = curve.speeds
    for j in range(len(s) - 1):
        a, b = s[j], s[j + 1]
        if (a - speed) * (b - speed) > 0 or a == b:
            continue
        t = (speed - a) / (b - a)
        try:
            out.append(hb.solve(speed, (1 - t) * curve.states[j] + t * curve.states[j + 1], tol))
        except RuntimeError:
            continue
    return out


def is_known(x: np.ndarray, known: list[np.ndarray], rel: float = 1e-5) -> bool:
    """Whether solution x is one of ``known`` (same basis), to ``rel`` of its size."""
    scale = max(float(np.linalg.norm(x)), 1e-300)
    return any(np.linalg.norm(x - k) <= rel * scale for k in known if k.size == x.size)


def starting_states(hb, known: list[np.ndarray], speed: float, scales, eps_start: float):
    """HB starts at ``speed``: each known solution scaled by ``scales`` and up to ε =
    ``eps_start`` (validity-limited laws), and the response with the nonlinear forces off."""
    starts = [hb.linear_guess(speed)]
    for x in known:
        measures = hb.max_measures(x)
        top = max(measures.values(), default=0.0)
        factors = list(scales) + ([0.98 * eps_start / top] if top > 0 else [])
        for s in factors:
            if s > 1 and (not top or s * top < 0.999):  # inside the model's validity range
                starts.append(s * x)
    return starts


def find_isolated_branches(
    hb,
    result,
    speed_range: tuple[float, float],
    locations: dict[str, np.ndarray],
    settings=None,
    stability: str = "segments",
    eps_limit: float = 0.95,
    speeds: np.ndarray | None = None,
    scales: tuple[float, ...] = (1.5, 2.0, 3.0),
    eps_start: float = 0.9,
    time_runs: bool = False,
    integrator=None,
    extra_starts: tuple[tuple[np.ndarray, float], ...] = (),
):
    """(the new branches as FRCs, a :class:`SearchReport`). ``result`` is the FRC traced on
    ``hb`` (its crossing branches count as known); ``speeds`` [rad/s] default to five evenly
    inside the range; ``extra_starts`` are (state, speed) pairs to try too (e.g. fold states of
    an isola turn)."""
    from rotordesign.hb.frc import frc

    lo, hi = min(speed_range), max(speed_range)
    if speeds is None:
        speeds = lo + (hi - lo) * np.array([0.1, 0.3, 0.5, 0.7, 0.9])
    curves = [result, *result.crossing, *getattr(result, "isolas", ())]
    new: list = []
    tried, runs = 0, []

    def known_at(w):
        return [x for c in curves + new for x in solutions_at(hb, c, w)]

    def consider(x0, w):
        nonlocal tried
        tried += 1
        try:
            x = hb.solve(w, x0)
        except (RuntimeError, np.linalg.LinAlgError):
            return
        if max(hb.max_measures(x).values(), default=0.0) >= eps_limit or is_known(x, known_at(w)):
            return
        branch = _trace_both_ways(hb, x, w, speed_range, locations, settings, stability,
                                  eps_limit, result.x_scale, frc)  # fmt: skip
        if branch is not None:
            new.append(branch)

    for x0, w in extra_starts:
        consider(x0, w)
    for w in speeds:
        known = known_at(w)
        for x0 in starting_states(hb, known, w, scales, eps_start):
            consider(x0, w)
        for s in scales if time_runs and known else ():
            period, xt = _time_run(hb, s * known[0], w, integrator)
            runs.append({"rpm": float(w * RPM), "scale": s, "period": period})
            tried += 1
            if period == 1:
                consider(xt, w)
    report = SearchReport(tuple(float(w * RPM) for w in speeds), tuple(scales), tried, len(new),
                          tuple(runs), tuple(relation(result, c, speed_range) for c in new),
                          traced_stop(result))  # fmt: skip
    return tuple(new), report


def _trace_both_ways(hb, x, w, speed_range, locations, settings, stability, eps_limit, xs, frc):
    """The whole branch through (x, w): traced towards lower speed first; unless it closed on
    itself, traced again from where it ended, across the range (its message then says how
    both ends ended, if the first one did not at the range's end)."""
    n = x.size
    down = np.append(np.zeros(n), -1.0)
    first = frc(hb.system, speed_range, locations, None, None, settings, stability, eps_limit,
                x_scale=xs, hb=hb, start=(x, w, down))  # fmt: skip
    if first.status == "CLOSED" or len(first.speeds) < 2:
        return first
    end_x, end_w = first.states[-1], first.speeds[-1]
    back = np.append(first.states[-2] - end_x, first.speeds[-2] - end_w)  # back along it
    whole = frc(hb.system, speed_range, locations, None, None, settings, stability, eps_limit,
                x_scale=xs, hb=hb, start=(end_x, end_w, back))  # fmt: skip
    if first.status == "COMPLETED":
        return whole
    return replace(whole, message=f"{whole.message}; its other end (its first point): "
                                  f"{first.message}")  # fmt: skip


def _time_run(hb, x0, speed, integrator=None):
    """(detected period — 0 if the run never repeated, −1 if it left the model —, the HB
    coefficients of a period-1 steady state or None) of a time run started on the orbit of the
    HB state ``x0``."""
    from rotordesign.integrate.steady_state import SteadyStateOptions, steady_state

    system = hb.system
    q0, v0 = hb.initial_state(x0, speed)
    B = system.placement
    outputs = B if B.shape[1] % 2 == 0 else np.hstack([B, np.zeros((system.n_dof, 1))])
    try:
        ss = steady_state(system, speed, outputs, integrator, SteadyStateOptions(), q0, v0)
    except Exception:  # a run that leaves the model (ε ≥ 1) or diverges finds nothing
        return -1, None
    if not ss.converged:
        return 0, None
    if ss.period != 1:
        return ss.period, None
    n = ss.y.shape[0]
    u = ss.y[:, : B.shape[1]]  # local coordinates over one period, phase 0 first
    spec = np.fft.rfft(u, axis=0) / n
    H, k = hb.n_harmonics, hb.k
    coef = np.zeros((2 * H + 1, k))
    coef[0] = spec[0].real
    for h in range(1, min(H, n // 2 - 1) + 1):
        coef[2 * h - 1], coef[2 * h] = 2 * spec[h].real, -2 * spec[h].imag
    return 1, coef.ravel()


def stable_peaks(result) -> dict:
    """The largest amplitude over the stable points of every branch of an FRC — main, crossing,
    sub-harmonic and isolated ones — per location: {location: {rpm, hz, amplitude_m, branch}}
    or None where no branch has a stable point (plain JSON types). This is the "true peak" a
    slow run-up or run-down can meet, as far as the branches found go."""
    out = {}
    for name in result.locations:
        best = None
        for label, c in result.branches():
            if not len(c.speeds) or name not in c.locations:
                continue
            stable = c.stable if c.stability_evaluated else np.ones(len(c.speeds), bool)
            if not stable.any():
                continue
            amp = np.where(stable, c.amplitudes[:, c.locations.index(name)], -np.inf)
            i = int(np.argmax(amp))
            if best is None or amp[i] > best["amplitude_m"]:
                w = float(c.speeds[i])
                best = {"rpm": w * RPM, "hz": w / (2 * np.pi), "amplitude_m": float(amp[i]),
                        "branch": label}  # fmt: skip
        out[name] = best
    return out


def true_peaks(hb, result, speed_range, locations, settings=None, stability="segments",
               eps_limit=0.95, **search):  # fmt: skip
    """(the peak over every stable branch per location — :func:`stable_peaks` —, ``result``
    with the isolated branches the search found): one call for a design loop that wants the
    largest amplitude a run-up or run-down can meet, not only the one on the traced branch
    (the optimiser's "true peak"). ``search``: options of :func:`find_isolated_branches`."""
    from rotordesign.hb.frc import with_isolas

    found, _ = find_isolated_branches(hb, result, speed_range, locations, settings, stability,
                                      eps_limit, **search)  # fmt: skip
    result = with_isolas(result, found) if found else result
    return stable_peaks(result), result
