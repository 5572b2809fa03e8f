"""The calibrated paper rotor (studies/paper_rotor.yaml) against the paper's published numbers.

References: Dong et al., Appl. Sci. 2025, 15, 3032 — Table 1 (first three critical speeds, the
paper's code and ANSYS), §5.1 (relative heights of the linear peaks at each support) and §5.2
(oil-film gaps set just above the linear peak displacement: C1 ≥ 5.45e-5, C2 ≈ 1.6e-5,
C3 ≥ 9.5e-6 m), restated in SPEC §5.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from rotordesign import calibrate as cal
from rotordesign.analyses.frequency_response import peaks, unbalance_response
from rotordesign.analyses.modal import critical_speeds
from rotordesign.model.yaml_io import load_model, read_yaml

MODEL = Path(__file__).resolve().parents[1] / "studies" / "paper_rotor.yaml"


@pytest.fixture(scope="module")
def model():
    return load_model(MODEL)


@pytest.fixture(scope="module")
def ev(model):
    return cal.evaluate(model)


def test_layout_is_the_papers(model):
    """Given data (paper §5): shaft 2 m × r 0.025 m, supports and stiffnesses, 8 masses, c6."""
    assert model.length == pytest.approx(2.0)
    assert all(s.outer_radius == 0.025 and s.inner_radius == 0.0 for s in model.sections)
    sup = {s.name: (s.position, s.k_b) for s in model.supports}
    assert sup == {"support1": (0.04, 1e6), "support2": (1.10, 1e7), "support3": (1.65, 1e7)}
    assert len(model.masses) == 8
    xs = [m.position for m in model.masses]
    assert all(0.04 < x < 1.10 for x in xs[:6]) and all(x > 1.65 for x in xs[6:])
    (u,) = model.unbalances
    assert u.position == model.mass("c6").position


def test_critical_speeds_match_table1_within_1_percent(ev, model):
    """Table 1, paper code: forward 1× crossings 2071.14, 3929.41, 4587.68 rpm (undamped, as a
    Campbell diagram reads them, and also the damped crossings of the modal module)."""
    assert np.allclose(ev.critical_rpm, cal.PAPER_RPM, rtol=0.01)
    damped = critical_speeds(model, (1000, 6000), n=3)
    assert [c.whirl for c in damped] == ["forward"] * 3
    assert np.allclose([c.rpm for c in damped], cal.PAPER_RPM, rtol=0.01)
    # and within the paper's own code-vs-ANSYS agreement (< 2 %) of ANSYS
    assert np.allclose(ev.critical_rpm, cal.ANSYS_RPM, rtol=0.02)


def test_peak_levels_sit_just_below_the_papers_gaps(ev):
    """§5.2: each gap C was set just above the linear peak at that support."""
    top = {s: max(ev.peak[s]) for s in cal.SUPPORTS}
    assert 5.2e-5 < top["support1"] < 5.45e-5
    assert 1.5e-5 < top["support2"] < 1.7e-5  # "about 1.6e-5" (C2 = 1.6e-5 … 1.8e-5)
    assert 9.0e-6 < top["support3"] < 9.5e-6


def test_peak_order_at_each_support_follows_section_5_1(ev):
    """§5.1: support 1: P3 > P1 > P2, P1 slightly below P3; support 2: P3 > P2 > P1, P2 ≈ P1;
    support 3: P2 > P3 > P1, P3 slightly below P2. ("Slightly" read as within 20 %.)"""
    p1, p2, p3 = ev.peak["support1"]
    assert p3 > p1 > p2 and p1 / p3 > 0.8
    p1, p2, p3 = ev.peak["support2"]
    assert p3 > p2 > p1 and p2 / p1 < 1.2
    p1, p2, p3 = ev.peak["support3"]
    assert p2 > p3 > p1 and p3 / p2 > 0.8


def test_the_peaks_are_the_local_maxima_of_the_full_frc(model, ev):
    """Independent of the windowed search used by the fit: on a plain 2000–5000 rpm grid each
    support shows exactly three resonance peaks, at the calibrated speeds and heights (1 %)."""
    response = unbalance_response(model, np.linspace(2000, 5000, 301) * np.pi / 30)
    for s in cal.SUPPORTS:
        found = peaks(response, s)
        assert len(found) == 3, (s, found)
        assert np.allclose([p.amplitude for p in found], ev.peak[s], rtol=0.01)
        assert np.allclose([p.rpm for p in found], ev.peak_rpm[s], rtol=0.01)


def test_fit_recovers_a_perturbed_unbalance(tmp_path):
    """The calibration loop itself: with the file's me doubled and me the only unknown, least
    squares returns the file's value (the levels scale linearly with me)."""
    path = tmp_path / "rotor.yaml"
    shutil.copy(MODEL, path)
    me = read_yaml(MODEL)["unbalance"]["u6"]["me"]
    cal.write_values(path, {"unbalance.u6.me": 2 * me})
    assert read_yaml(path)["unbalance"]["u6"]["me"] == pytest.approx(2 * me)
    free = (cal.Free("unbalance.u6.me", 1e-6, 1e-2, log=True),)
    result = cal.calibrate(path, free=free, max_nfev=20, prior_weight=0.0)
    assert result.values["unbalance.u6.me"] == pytest.approx(me, rel=1e-3)


def test_inertias_follow_the_thin_disk_relation():
    """J_p = m R²/2 and J_d = J_p/2 (thin disk), one R per stage group, as the file states."""
    values = {"masses.c1.m": 4.0, "masses.c2.m": 2.0, "radius.compressor": 0.1}
    values |= {f"masses.{n}.m": 1.0 for n in cal.COMPRESSOR[2:]}
    out = cal.to_overrides(values)
    assert out["masses.c1.J_p"] == pytest.approx(0.02)
    assert out["masses.c2.J_d"] == pytest.approx(0.005)
