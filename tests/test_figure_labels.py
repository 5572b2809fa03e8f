"""Figures as a reader sees them (issue 13 item 8): every label readable, nothing unlabelled.

Reference: the rendered figure itself (Agg): text extents measured against the axes and the
figure, and the text objects on it.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg

from rotordesign.plots.modal_plots import plot_mode_shapes
from rotordesign.plots.optimise_plots import plot_history


def rendered(fig):
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return canvas.get_renderer()


def test_ipopt_history_y_labels_fit_their_panels():
    """The objective's y-label was longer than its panel and clipped at the figure's top."""
    history = [{"objective": 1.0 / (k + 1), "inf_pr": 10.0**-k} for k in range(6)]
    fig = plot_history([SimpleNamespace(history=history)] * 2)
    renderer = rendered(fig)
    page = fig.bbox
    for ax in fig.axes:
        label = ax.yaxis.label.get_window_extent(renderer)
        panel = ax.get_window_extent(renderer)
        assert label.height <= panel.height, ax.get_ylabel()
        assert page.y0 <= label.y0 and label.y1 <= page.y1, ax.get_ylabel()


def test_mode_shapes_name_every_mass():
    """The masses were grey lines without names (the supports had theirs)."""
    x = np.linspace(0.0, 2.0, 41)
    shapes = [("1: 2072 rpm (34.53 Hz)", np.cos(x)), ("2: 3935 rpm (65.59 Hz)", np.sin(x))]
    masses = [("c1", 0.12), ("c2", 0.40), ("t1", 1.80), ("t2", 1.85)]
    fig = plot_mode_shapes(x, shapes, supports=[("support1", 0.04)], masses=masses)
    rendered(fig)
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    texts += [t.get_text() for ax in fig.axes for t in ax.get_xticklabels()]
    secondary = [a for a in fig.axes[0].child_axes]
    texts += [t.get_text() for a in secondary for t in a.get_xticklabels()]
    assert {"c1", "c2", "t1", "t2", "support1"} <= set(texts)


def test_bifurcation_diagram_names_the_coordinate_it_plots():
    """The y label said "orbit radius at phase 0 …" whatever was plotted, while the default
    ``poincare_coordinate: v`` plots the signed displacement v (a new user's remark)."""
    from rotordesign.plots.bifurcation_plots import plot_bifurcation_diagram

    samples = {"up": (np.array([1000.0, 1100.0]), [np.array([-2e-5, 2e-5]), np.array([3e-5])])}
    for coordinate, words in (("v", "displacement v"), ("radius", "orbit radius")):
        fig = plot_bifurcation_diagram(samples, (), "brgA", coordinate=coordinate)
        label = fig.axes[0].get_ylabel()
        assert label == f"{words} at phase 0 of each revolution at brgA [µm]", label


def _fold_curve():
    from rotordesign.units import RPM

    turns = [(1.1038495074510828e-4, 3834.2205486561184 / RPM, "isola"),
             (1.272991857328157e-4, 4005.1757021064027 / RPM, "isola")]  # fmt: skip
    params = np.linspace(2e-4, 1e-4, 11)
    return SimpleNamespace(params=params, speeds=np.linspace(400.0, 420.0, 11), turns=turns)


def test_fold_map_shows_a_clearance_in_micrometres():
    """The fold map's C axis was in m (0.00010 …) and its turn labels too; the grid's combined
    map had µm already. Now both: the axis, the line's data, the check points and the turns."""
    from rotordesign.analyses.fold_map import _figure

    curve = _fold_curve()
    ctx = SimpleNamespace(model=SimpleNamespace(name="trial"))
    check = SimpleNamespace(folds=[SimpleNamespace(speed=410.0)])
    opts = SimpleNamespace(element="brgA.sfd", param="C")
    ax = _figure(ctx, curve, [(1.5e-4, check)], opts).axes[0]
    assert ax.get_xlabel() == "brgA.sfd C [µm]"
    assert np.allclose(ax.lines[0].get_xdata(), curve.params * 1e6)
    assert np.allclose(ax.lines[1].get_xdata(), [150.0])  # the check FRC's fold
    texts = [t.get_text() for t in ax.texts]
    assert texts == ["isola\n110.4 µm, 3834 rpm", "isola\n127.3 µm, 4005 rpm"]


def test_fold_map_progress_line_lists_the_turns_readably():
    """It printed a Python list of dicts: "turns [{'param': 0.000110384…, 'rpm': …, 'kind':
    'isola'}, …]"."""
    from rotordesign.analyses.fold_map import turns_text

    text = turns_text(_fold_curve(), "C")
    assert text == ("turns: isola at C = 110.38 µm (3834.2 rpm), "
                    "isola at C = 127.30 µm (4005.2 rpm)")  # fmt: skip
    assert turns_text(SimpleNamespace(turns=[]), "C") == "no turns"
    assert turns_text(SimpleNamespace(turns=[(0.5, 100.0, "cusp")]), "mu") == (
        "turns: cusp at mu = 0.5 (954.9 rpm)"
    )
