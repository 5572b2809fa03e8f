"""HB figures as a reader opens them (issue 13 item 8): regression tests on the drawn artists.

References: the data drawn (axis limits against the nonlinear branches), the axes' own box
(labels must lie inside it), and the units a grid value is given in.
"""

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

from rotordesign.analyses.base import case_label
from rotordesign.hb.frc import FRC, FoldPoint
from rotordesign.plots.branches import (
    FORCE,
    draw_reference,
    finish,
    plot_frc,
    plot_frc_panels,
    plot_orbits,
    plot_overlay,
    with_values,
)
from rotordesign.units import RPM


def bistable_frc(fold_rpm=(2880.0, 2920.0), lo=2000.0, hi=3000.0) -> FRC:
    """A synthetic S-shaped branch: stable up to the upper fold, unstable back to the lower
    fold, stable on. Amplitudes ~40 µm; folds with their landings (jump arrows)."""
    a, b = fold_rpm
    s1 = np.linspace(lo, b, 40)
    s2 = np.linspace(b, a, 10)[1:]
    s3 = np.linspace(a, hi, 20)[1:]
    rpm = np.concatenate([s1, s2, s3])
    amp = np.concatenate([
        20e-6 + 20e-6 * (s1 - lo) / (b - lo),
        np.linspace(40e-6, 8e-6, 10)[1:],
        np.linspace(8e-6, 2e-6, 20)[1:],
    ])  # fmt: skip
    stable = np.r_[np.ones(40, bool), np.zeros(9, bool), np.ones(19, bool)]
    i_up, i_down = 39, 48
    folds = (
        FoldPoint(b / RPM, amp[i_up], "jump-down", "up", i_up, landing=3e-6),
        FoldPoint(a / RPM, amp[i_down], "jump-up", "down", i_down, landing=30e-6),
    )
    n = len(rpm)
    return FRC(rpm / RPM, np.zeros((n, 0)), ("support1",), amp[:, None], ("support1.sfd",),
               (amp / 50e-6)[:, None], stable, folds, 1, "COMPLETED", "")  # fmt: skip


def _inside(fig, ax, texts) -> bool:
    FigureCanvasAgg(fig).draw()
    renderer = fig.canvas.get_renderer()
    box = ax.get_window_extent(renderer)
    boxes = [t.get_window_extent(renderer) for t in texts]
    return all(box.x0 <= b.x0 and b.x1 <= box.x1 and box.y0 <= b.y0 and b.y1 <= box.y1
               for b in boxes)  # fmt: skip


def test_linear_reference_does_not_set_the_amplitude_axis():
    """A linear reference ten times the nonlinear peak (the paper rotor: 400 µm against
    40 µm) is clipped: the axis ends just above the nonlinear branches and the legend says
    where the reference peaks; with ``log`` it is shown whole."""
    r = bistable_frc()
    rpm = np.linspace(2000, 3000, 101)
    ref = 400.0 * np.exp(-(((rpm - 2500) / 60) ** 2)) + 20.0  # µm
    fig = plot_frc(r)
    ax = fig.axes[0]
    assert draw_reference(ax, rpm, ref, "linear") is True
    finish(ax)
    top = ax.get_ylim()[1]
    assert 40.0 < top < 1.4 * 40.0  # the nonlinear peak sets the scale, not the reference
    labels = ax.get_legend_handles_labels()[1]
    assert any("clipped" in t and "420 µm" in t and "2500 rpm" in t for t in labels)
    fig = plot_frc(r)
    draw_reference(fig.axes[0], rpm, ref, "linear", log=True)
    assert fig.axes[0].get_yscale() == "log" and fig.axes[0].get_ylim()[1] > 420.0


def test_reference_below_the_branches_is_drawn_whole():
    r = bistable_frc()
    fig = plot_frc(r)
    rpm = np.linspace(2000, 3000, 11)
    assert draw_reference(fig.axes[0], rpm, np.full(11, 30.0), "linear") is False
    assert fig.axes[0].get_ylim()[1] >= 40.0


@pytest.mark.parametrize("folds_rpm", [(2880.0, 2920.0), (2950.0, 2995.0), (2003.0, 2040.0)])
def test_fold_labels_stay_inside_the_axes(folds_rpm):
    """Fold labels in the middle, at the right edge and at the left edge of the speed range,
    one of them landing near the bottom: every label's box lies inside the axes' box."""
    lo = 2000.0 if folds_rpm[0] > 2010 else 1995.0
    r = bistable_frc(folds_rpm, lo=lo, hi=3000.0)
    fig = plot_frc(r)
    ax = fig.axes[0]
    texts = ax._rotordesign_texts
    assert len(texts) == 2
    assert _inside(fig, ax, texts)
    # and in the panel figure with the force and ε panels
    forces = with_values(r, ("support1",), r.amplitudes[:, 0] * 1e7)
    fig = plot_frc_panels(r, forces, "case", 0.95, (np.linspace(lo, 3000, 50),
                          {"support1": np.full(50, 1e-3)}, "linear"))  # fmt: skip
    ax = fig.axes[0]
    assert _inside(fig, ax, ax._rotordesign_texts)
    assert fig.axes[1].get_ylabel() == FORCE.axis_label == "force on the casing, max |F| [N]"
    eps_ax = fig.axes[2]
    assert any(abs(line.get_ydata()[0] - 0.95) < 1e-12 for line in eps_ax.get_lines()
               if len(line.get_ydata()) == 2)  # the ε limit drawn  # fmt: skip


def test_overlay_legends_give_units():
    label = case_label({"supports.support1.sfd.C": 6e-5}, "C=6e-05")
    assert label == "C = 60 µm"
    assert case_label({"supports.support1.k_bnl": 1e8, "unbalance.u6.me": 2.39121e-4}, "x") == (
        "k_bnl = 1e+08 N/m³, me = 239.1 g mm"
    )
    fig = plot_overlay([(label, bistable_frc())], "support1")
    labels = fig.axes[0].get_legend_handles_labels()[1]
    assert labels[0] == "C = 60 µm: support1"
    assert labels.index("stable") > labels.index("C = 60 µm: support1")  # curves first


def test_hb_orbit_figure_draws_every_solution_and_the_clearance():
    th = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    circle = lambda r: np.column_stack([r * np.cos(th), r * np.sin(th)])  # noqa: E731
    sols = [("solution 1", True, {"support1": circle(40e-6)}),
            ("solution 2", False, {"support1": circle(25e-6)}),
            ("solution 3", True, {"support1": circle(8e-6)})]  # fmt: skip
    fig = plot_orbits(sols, {"support1": 50e-6}, "at 2900 rpm")
    ax = fig.axes[0]
    styles = [line.get_linestyle() for line in ax.get_lines()]
    assert styles == ["-", "--", "-", "-"]  # stable solid, unstable dashed, clearance circle
    assert ax.get_xlabel() == "v [µm]" and ax.get_ylabel() == "w [µm]"
    assert np.max(ax.get_lines()[3].get_xdata()) == pytest.approx(50.0)


def test_peak_labels_of_curves_peaking_together_do_not_overlap():
    """Two locations peaking at one speed (a new user's rotor: 12.7 and 68.3 µm at 4685 rpm,
    their labels drawn over each other). Reference: the labels' drawn boxes, pairwise; and on a
    log axis a response from rest (zero at 0 rpm) keeps the axis within four decades."""
    from types import SimpleNamespace

    from rotordesign.plots.frc_plots import plot_frc

    rpm = np.linspace(0.0, 8000.0, 401)
    peak = lambda a, w: a * (rpm / w) ** 2 / np.sqrt((1 - (rpm / w) ** 2) ** 2 + 0.01)  # noqa: E731
    amps = {"a": 1e-6 * peak(12.7, 4685.0), "b": 1e-6 * peak(68.3, 4686.0),
            "c": 1e-6 * peak(40.0, 4690.0)}  # fmt: skip
    peaks = {n: [SimpleNamespace(rpm=float(rpm[a.argmax()]), amplitude=float(a.max()))]
             for n, a in amps.items()}  # fmt: skip
    for log in (False, True):
        fig = plot_frc(rpm, amps, peaks, log=log)
        FigureCanvasAgg(fig).draw()
        renderer = fig.canvas.get_renderer()
        ax = fig.axes[0]
        boxes = [t.get_window_extent(renderer) for t in ax.texts]
        assert len(boxes) == 3
        for i in range(3):
            for j in range(i + 1, 3):
                assert not boxes[i].overlaps(boxes[j]), (log, i, j)
        if log:
            lo, hi = ax.get_ylim()
            assert lo >= 1e-4 * 1e6 * max(a.max() for a in amps.values()) * (1 - 1e-9)


def test_peak_labels_of_five_curves_at_one_speed_stay_inside_the_axes():
    """Five locations peaking near one speed above a force panel (a new user's linear
    unbalance figure: the labels stacked below the amplitude axes, one between the panels, and
    the highest above them). Reference: the labels' drawn boxes against the axes' box and
    pairwise."""
    from types import SimpleNamespace

    from rotordesign.plots.frc_plots import plot_frc

    rpm = np.linspace(500.0, 12000.0, 601)
    peak = lambda a, w: a * (rpm / w) ** 2 / np.sqrt((1 - (rpm / w) ** 2) ** 2 + 0.02)  # noqa: E731
    tops = {"brgA": (29.9, 3203), "brgB": (0.465, 2998), "disk1": (39.7, 3193),
            "disk2": (27.1, 3183), "disk3": (26.5, 3185)}  # fmt: skip
    amps = {n: 1e-6 * peak(a, w) for n, (a, w) in tops.items()}
    amps["disk3"] = amps["disk3"] + 1e-6 * peak(124.0, 9137.0)
    peaks = {n: [SimpleNamespace(rpm=float(rpm[i]), amplitude=float(a[i]))
                 for i in np.flatnonzero((a[1:-1] > a[:-2]) & (a[1:-1] > a[2:])) + 1]
             for n, a in amps.items()}  # fmt: skip
    forces = {"brgA": peak(60.0, 3200.0), "brgB": peak(1500.0, 10800.0)}
    fig = plot_frc(rpm, amps, peaks, forces=forces)
    FigureCanvasAgg(fig).draw()
    renderer = fig.canvas.get_renderer()
    ax = fig.axes[0]
    frame = ax.get_window_extent(renderer)
    boxes = [t.get_window_extent(renderer) for t in ax.texts]
    assert len(boxes) == sum(len(v) for v in peaks.values()) >= 6
    for i, b in enumerate(boxes):
        assert frame.x0 - 1 <= b.x0 and b.x1 <= frame.x1 + 1, i
        assert frame.y0 - 1 <= b.y0 and b.y1 <= frame.y1 + 1, i
        for j in range(i + 1, len(boxes)):
            assert not b.overlaps(boxes[j]), (i, j)


def test_campbell_fades_heavily_damped_branches():
    """A branch near its overdamped pair (ζ 0.97–0.999 on a new user's compressor) crossing the
    1× line was drawn like a resonant one. Reference: the drawn lines' alpha and style per
    branch of a Campbell result written by hand."""
    from types import SimpleNamespace

    from rotordesign.plots.modal_plots import plot_campbell

    rpm = np.linspace(0, 6000, 7)
    zeta = np.column_stack(
        [np.full(7, 0.02), np.full(7, 0.98), np.r_[np.full(4, 0.01), -np.full(3, 0.01)]]
    )
    res = SimpleNamespace(rpm=rpm, hz=np.column_stack([np.full(7, 40.0), np.linspace(120, 10, 7),
                                                       np.full(7, 80.0)]),  # fmt: skip
                          damping_ratio=zeta, log_dec=2 * np.pi * zeta / np.sqrt(1 - zeta**2),
                          branch_whirl=("forward", "forward", "backward"))  # fmt: skip
    ax = plot_campbell(res).axes[0]
    lines = {
        round(float(np.mean(ln.get_ydata())), 3): ln for ln in ax.lines if len(ln.get_ydata()) > 1
    }
    assert lines[40.0].get_alpha() == 1.0 and lines[40.0].get_linestyle() == "-"
    assert lines[65.0].get_alpha() == 0.35  # the heavily damped one, mean of 120 … 10 Hz
    assert any(ln.get_linestyle() == "--" for ln in ax.lines)  # the unstable stretch
    assert "heavily damped (ζ ≥ 0.5)" in [t.get_text() for t in ax.get_legend().get_texts()]


def test_mean_position_figure_dashes_only_the_unstable_stretch():
    """The mean-position figure drew the ε over the orbit dashed, which a new user read as
    unstable; now dashes mean unstable there as in every branch figure. Reference: the drawn
    lines' styles against the result's stable flags (a result written by hand)."""
    from types import SimpleNamespace

    from rotordesign.plots.static_plots import plot_mean_position

    n = 9
    stable = np.array([True] * 4 + [False] * 3 + [True] * 2)
    res = SimpleNamespace(speeds=np.linspace(200.0, 500.0, n), eps_names=("s1.sfd",),
                          eps_mean=np.full((n, 1), 0.4), eps=np.full((n, 1), 0.7),
                          locations=("s1",), means=np.zeros((n, 1, 2)), stable=stable)  # fmt: skip
    ax = plot_mean_position(res, {"s1.sfd": 0.5}, {}).axes[0]
    drawn = [
        (ln.get_linestyle(), len(ln.get_xdata()))
        for ln in ax.lines
        if len(ln.get_xdata()) and min(ln.get_xdata()) > 100.0
    ]  # not the ε-at-rest line
    assert sorted(drawn) == sorted([("-", 5), ("--", 4), ("-", 2)] * 2)  # runs share ends


def test_overlays_of_more_than_ten_cases_have_distinct_colours():
    """A study of 12 clearances drew its 1st and 11th cases in one colour (the ten-colour cycle
    repeated). Reference: the drawn lines' colours, pairwise distinct."""
    from matplotlib.colors import to_rgba

    from rotordesign.plots.frc_plots import plot_overlay

    rpm = np.linspace(1000.0, 5000.0, 11)
    curves = [(f"C = {c} µm", rpm, 1e-6 * (1 + 0.1 * c) * np.ones(11)) for c in range(12)]
    ax = plot_overlay(curves, "s1").axes[0]
    colours = {to_rgba(ln.get_color()) for ln in ax.lines}
    assert len(colours) == 12


def test_waterfall_order_labels_apart_and_a_height_scale():
    """The waterfall's "0.5×" and "1×" labels were drawn over each other and its curves had no
    amplitude scale (a new user's remarks). Reference: the labels' drawn boxes, pairwise; the
    scale text names the largest line in µm."""
    from rotordesign.plots.bifurcation_plots import plot_waterfall

    rpm = np.linspace(3000.0, 6000.0, 7)
    freq = np.linspace(-3000.0, 3000.0, 6001)  # wide: 0.5× and 1× 50 Hz apart
    spectra = [(freq, 1e-5 * np.exp(-(((freq - s / 60) / 2.0) ** 2))[:, None]) for s in rpm]
    fig = plot_waterfall(rpm, spectra, name="s1")
    FigureCanvasAgg(fig).draw()
    renderer = fig.canvas.get_renderer()
    ax = fig.axes[0]
    orders = [t for t in ax.texts if t.get_text().endswith("×")]
    assert sorted(t.get_text() for t in orders) == ["-1×", "0.5×", "1×", "2×"]
    boxes = [t.get_window_extent(renderer) for t in orders]
    for i in range(len(boxes)):
        for j in range(i + 1, len(boxes)):
            assert not boxes[i].overlaps(boxes[j]), (orders[i].get_text(), orders[j].get_text())
    assert any("10 µm (the largest line)" in t.get_text() for t in ax.texts)


def test_unbalance_figure_has_the_phase_panel_of_a_bode_plot():
    """An engineer reads an unbalance response as a Bode plot: amplitude and phase. Reference:
    a single-DOF resonance, phase −atan2(cω, k − mω²) from 0° through −90° at ω_n to −180°;
    given wrapped to (−180°, 180°], the panel draws it continuous (unwrapped)."""
    from rotordesign.plots.frc_plots import plot_frc

    rpm = np.linspace(1000.0, 9000.0, 401)
    w, wn, zeta = rpm * np.pi / 30, 5000 * np.pi / 30, 0.05
    h = 1 / (wn**2 - w**2 + 2j * zeta * wn * w)
    wrapped = np.degrees(np.angle(h * np.exp(-0.9j * np.pi)))  # a −162° offset: it wraps
    fig = plot_frc(rpm, {"x": np.abs(h)}, phases={"x": wrapped}, forces={"s": np.abs(h)})
    amp, phase, force = fig.axes
    assert phase.get_ylabel() == "phase of v [deg]" and force.get_xlabel() == "spin speed [rpm]"
    (line,) = phase.get_lines()
    y = line.get_ydata()
    assert np.max(np.abs(np.diff(y))) < 10  # no 360° jump
    exact = -np.degrees(np.arctan2(2 * zeta * wn * w, wn**2 - w**2)) - 162.0
    assert np.allclose(y - y[0], exact - exact[0], atol=1e-9)
