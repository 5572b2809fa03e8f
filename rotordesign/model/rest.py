"""The rotor at rest under its constant load, checked as input: is it held, and where does each
SFD's journal sit in its housing?

Two mistakes give a model that loads but whose every analysis fails (or, worse, returns
nonsense), and both are the designer's input, not a solver's failure:

* **supports that hold nothing** — a rotor under gravity (or a static load) whose supports
  have no stiffness, or stiffness at a single axial position only (a pivot), has a singular
  static stiffness: the static deflection is a rigid-body drift (1e10 m, say) or no answer.
  The check is on the supports alone: the shaft's own stiffness annihilates rigid-body motion,
  so the rotor is held iff the supports' (and seals') stiffness on the rigid motions
  (translation and tilt in v and in w), Σ Tᵀ k T with T = [[1, x, 0, 0], [0, 0, 1, x]], is
  non-singular — for diagonal non-negative bearings: iff stiffness sits at two axial positions
  at least in each direction.
* **a journal resting on its housing** — with ``sfd.rest: axis`` (or an ``offset``) the
  journal rests where the load deflects it; if that is a clearance or more from the housing
  centre (ε at rest ≥ 1) the film law is invalid before the rotor turns. (``centred`` and
  ``{eccentricity: ε0 < 1}`` place the housing so that this cannot happen.)

Harmonic balance needs the rotor held even without a load: its 0th harmonic (the orbit's mean
position) is K⁻¹ times the mean force, so an SFD with ``k_b: 0`` beside a single stiff bearing
(a free pivot: the film has no static stiffness) leaves it undetermined.
:func:`check_held_statically` says so for the analyses that need it (their ``check`` hooks: hb,
fold_map, optimise, api684); modal, Campbell, unbalance and time analyses of such a rotor run.

ε at rest is computed here once, from the static equilibrium of
:mod:`rotordesign.statics` and the film law's own ε (``SecondOrderSystem.measures``), for
``rotordesign check`` (which prints it), ``modal --linearise`` and studies (which report a
journal on its housing as an input error at ``supports.<name>.sfd``, exit code 2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rotordesign.errors import InputError, join
from rotordesign.model.config import RotorModel, SFDRest


class RestError(InputError):
    """The rotor at rest is not a valid state (not held, or a journal on its housing): caused by
    the numbers together (load, stiffness, clearance), so a study names its settings if they
    made a valid model file invalid."""


@dataclass(frozen=True)
class RestState:
    """One SFD at rest: ε of the journal in its housing, the journal's static displacement
    from the undeflected axis [m] (v, w) and the housing centre [m] (v0, w0)."""

    support: str
    eps: float
    journal: tuple[float, float]
    housing: tuple[float, float]


def has_static_load(model: RotorModel) -> bool:
    gravity = model.gravity is not None and model.gravity.g > 0
    return gravity or any(s.F_v or s.F_w for s in model.static_loads)


def check_held(model: RotorModel) -> None:
    """InputError at ``supports`` if the model carries a static load its supports cannot hold
    (the rigid-body stiffness of the supports and seals at rest is singular)."""
    if not has_static_load(model) or supports_hold(model):
        return
    load = "gravity" if model.gravity is not None and model.gravity.g > 0 else "static_loads"
    raise RestError(
        model.source or model.name,
        "supports",
        f"the rotor is not held against its {load}: {why_not_held(model)}; give k_b > 0 at two "
        "supports at least (k_b is the support's stiffness [N/m]; an SFD carries no static load)",
    )


def check_held_statically(model: RotorModel, analysis: str) -> None:
    """InputError at ``supports.<name>`` (the support without stiffness, if one) or ``supports``
    if the supports leave a rigid-body motion free, whatever the load: for the analyses that
    solve with the static stiffness K (harmonic balance: its 0th harmonic, the orbit's mean
    position, is K⁻¹ times the mean force). A rotor on one stiff bearing and an SFD with
    k_b = 0 pivots freely about the bearing: the film has no static stiffness. Modal, Campbell
    and the linear unbalance response do not need K⁻¹ and still accept such a rotor."""
    if supports_hold(model):
        return
    free = [s.name for s in model.supports if not np.any(s.matrices()[0][0] != 0)]
    film = [n for n in free if model.support(n).sfd is not None]
    path = join("supports", free[0]) if len(free) == 1 else "supports"
    who = " and ".join(free) if free else "the supports"
    fix = f"give {who} a centring spring (k_b > 0 [N/m]"
    fix += "; an SFD carries no static load, with or without gravity)" if film else ")"
    raise RestError(
        model.source or model.name,
        path,
        f"{analysis} needs the rotor held by its linear supports, but {why_not_held(model)}: "
        "the static stiffness K is singular and the orbit's mean position (HB's 0th harmonic) "
        f"is undetermined; {fix}",
    )


def supports_hold(model: RotorModel) -> bool:
    """Whether the supports' and seals' stiffness at rest holds the rotor against every
    rigid-body motion (translation and tilt in v and in w; module docstring)."""
    items = model.supports + model.seals
    ks = [item.matrices()[0][0] for item in items]  # the coefficients at rest (a table's 1st)
    if all(k[0, 1] == 0 and k[1, 0] == 0 and k[0, 0] >= 0 and k[1, 1] >= 0 for k in ks):
        # diagonal, non-negative: held iff stiffness at two axial positions in v and in w
        # (exact, whatever the contrast: 2e4 N/m beside a 1e14 N/m pin still holds the rotor)
        return all(
            len({item.position for item, k in zip(items, ks, strict=True) if k[j, j] > 0}) >= 2
            for j in (0, 1)
        )
    K = np.zeros((4, 4))  # cross-coupled or negative: the rank of the rigid-body stiffness
    for item, k in zip(items, ks, strict=True):  # rigid motions (v, θ_v, w, θ_w): v = a + b x
        T = np.array([[1.0, item.position, 0.0, 0.0], [0.0, 0.0, 1.0, item.position]])
        K += T.T @ k @ T
    scale = max(float(np.abs(K).max()), 1e-300)
    return bool(np.linalg.svd(K / scale, compute_uv=False).min() > 1e-14)


def why_not_held(model: RotorModel) -> str:
    """Why the supports do not hold the rotor, in words (after :func:`supports_hold` said so)."""
    stiff = [s.name for s in model.supports if np.any(s.matrices()[0][0] != 0)]
    if not stiff:
        return "no support has stiffness (every k_b is 0)"
    if len({model.support(n).position for n in stiff}) == 1:
        who = stiff[0] + " has" if len(stiff) == 1 else " and ".join(stiff) + " have"
        return f"only {who} stiffness, at one axial position (a pivot)"
    return "the support stiffness leaves a rigid-body motion free"


def rest_states(model: RotorModel, rotor=None) -> list[RestState]:
    """ε at rest of every SFD (weightless rotor: ε = |housing offset| / C, 0 on the axis)."""
    from rotordesign.model.assembly import assemble, rotor_system
    from rotordesign.model.loads import housing_centres
    from rotordesign.statics import StaticDivergence, static_equilibrium

    sfds = [s for s in model.supports if s.sfd is not None]
    if not sfds:
        return []
    check_held(model)
    rotor = rotor or assemble(model)
    try:
        system = rotor_system(model, rotor)
        q0 = static_equilibrium(system, check=False)
    except (StaticDivergence, np.linalg.LinAlgError) as e:  # e.g. a load past what k_bnl holds
        why = f"no static equilibrium: {e}"
        raise RestError(model.source or model.name, "supports", why) from None
    if not np.all(np.isfinite(q0)):
        why = "no static equilibrium (the static deflection is not finite)"
        raise RestError(model.source or model.name, "supports", why)
    eps = system.measures(q0)
    centres = housing_centres(system)  # a law without v0/w0 (the paper's π-film): the axis
    out = []
    for s in sfds:
        housing = tuple(float(c) for c in centres.get(s.name, (0.0, 0.0)))
        journal = tuple(float(x) for x in rotor.placement(s.position).T @ q0)
        out.append(RestState(s.name, float(eps[f"{s.name}.sfd"][0]), journal, housing))  # type: ignore[arg-type]
    return out


def can_rest_on_housing(model: RotorModel) -> bool:
    """Whether some SFD's journal position at rest follows from the statics (``axis`` or an
    ``offset``) rather than being placed by the designer (``centred``, ``eccentricity``)."""
    for s in model.supports:
        if s.sfd is None:
            continue
        rest = s.sfd.rest
        if rest == "axis" and has_static_load(model):
            return True
        if isinstance(rest, SFDRest) and rest.offset is not None:
            return True
    return False


def check_rest(model: RotorModel, rotor=None, note: str = "") -> list[RestState]:
    """:func:`rest_states`, raising InputError at ``supports.<name>.sfd`` for a journal that
    rests on (or through) its housing; ``note`` is appended to the reason (who set it)."""
    states = rest_states(model, rotor) if model.supports else []
    for r in states:
        if r.eps < 1.0 and np.isfinite(r.eps):
            continue
        s = model.support(r.support)
        C = s.sfd.C
        d = np.subtract(r.journal, r.housing)
        where = (
            f"the journal rests {np.hypot(*d) * 1e6:.4g} µm from its housing centre "
            f"(static deflection {np.hypot(*r.journal) * 1e6:.4g} µm at the support), "
            f"more than the clearance C = {C * 1e6:.4g} µm"
        )
        if s.sfd.rest == "axis":
            fix = (
                "write rest: centred (a preloaded retainer spring) or rest: {eccentricity: ε0}, "
                "or stiffen the support (k_b) or raise C"
            )
        else:
            fix = "move the housing (rest.offset [m]) towards the journal, or raise C"
        raise RestError(
            model.source or model.name,
            join(join("supports", s.name), "sfd"),
            f"ε at rest = {r.eps:.3g} ≥ 1: {where}; {fix}{note}",
        )
    return states
