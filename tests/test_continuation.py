"""Pseudo-arclength continuation on algebraic problems with known folds (no HB involved)."""

import numpy as np
import pytest
from _crossing import CurvedCrossing, broken_branch

from rotordesign.continuation import Settings, Status, trace


class Cubic:
    """R(x, λ) = (x/a)³ − x/a − (λ − λ0)/b: folds at x/a = ±1/√3, λ = λ0 ∓ 2b/(3√3) (analytic)."""

    def __init__(self, a=1.0, lam0=0.0, b=1.0, nan_above=None):
        self.a, self.lam0, self.b, self.nan_above = a, lam0, b, nan_above
        self.calls = 0

    def residual(self, x, lam):
        self.calls += 1
        z = x[0] / self.a
        R = np.array([z**3 - z - (lam - self.lam0) / self.b])
        if self.nan_above is not None and z > self.nan_above:
            R = np.array([np.nan])
        return R, np.array([[(3 * z**2 - 1) / self.a]]), np.array([-1.0 / self.b])


def _root(p, lam):
    roots = np.roots([1, 0, -1, -(lam - p.lam0) / p.b])
    return p.a * roots[np.isreal(roots)].real.min()


def test_s_curve_folds_exact_and_range_end():
    """Both folds of the S-curve to 1e-10 against the analytic turning points."""
    p = Cubic()
    br = trace(p, np.array([_root(p, -1.0)]), (-1.0, 1.0), x_scale=1.0)
    assert br.status is Status.COMPLETED
    lam_f = 2 / (3 * np.sqrt(3))
    assert [f.kind for f in br.folds] == ["max", "min"]
    assert abs(br.folds[0].lam - lam_f) < 1e-10 and abs(br.folds[1].lam + lam_f) < 1e-10
    assert abs(br.folds[0].x[0] + 1 / np.sqrt(3)) < 1e-5  # x at a fold is O(√tol) sensitive
    assert br.lam[-1] == 1.0  # landed exactly on the bound
    R = [p.residual(x, lam)[0][0] for x, lam in zip(br.x, br.lam, strict=True)]
    assert np.max(np.abs(R)) < 1e-9


def test_scaling_handles_micrometres_next_to_hundreds_of_rad_per_s():
    """Same S-curve with x ~ 1e-5 m and λ ~ 500 rad/s: folds at λ0 ± 2b/(3√3) to 1e-9 relative."""
    p = Cubic(a=1e-5, lam0=500.0, b=20.0)
    br = trace(p, np.array([_root(p, 480.0)]), (480.0, 520.0), x_scale=1e-5)
    assert br.status is Status.COMPLETED and len(br.folds) == 2
    lam_f = 2 * 20.0 / (3 * np.sqrt(3))
    assert abs(br.folds[0].lam - (500 + lam_f)) < 1e-9 * 500
    assert abs(br.folds[1].lam - (500 - lam_f)) < 1e-9 * 500
    assert len(br.lam) < 400


def test_non_finite_residual_is_never_accepted():
    """A residual that turns NaN must stop the branch with a status, not leak NaN into it."""
    p = Cubic(nan_above=0.2)
    br = trace(p, np.array([_root(p, -1.0)]), (-1.0, 1.0), x_scale=1.0)
    assert br.status is Status.STEP_TOO_SMALL
    assert np.all(np.isfinite(br.x)) and np.all(br.x[:, 0] <= 0.2)


def test_check_callback_stops_with_its_reason():
    p = Cubic()
    stop = lambda x, lam: "λ beyond 0.1" if lam > 0.1 else None  # noqa: E731
    br = trace(p, np.array([_root(p, -1.0)]), (-1.0, 1.0), x_scale=1.0, check=stop)
    assert br.status is Status.STOPPED and br.message == "λ beyond 0.1"
    assert br.lam.max() <= 0.1


def test_step_control_grows_on_easy_branches():
    """A straight branch (R = x − λ) needs few steps: the step grows to step_max."""

    class Line:
        def residual(self, x, lam):
            return x - lam, np.eye(1), np.array([-1.0])

    s = Settings(step=1e-3, step_max=0.1)
    br = trace(Line(), np.zeros(1), (0.0, 1.0), x_scale=1.0, settings=s)
    assert br.status is Status.COMPLETED and len(br.lam) < 40


def test_max_dlam_limits_the_parameter_step():
    """Speed resolution: no step moves λ by more than max_dlam (scaled), even on a flat branch."""

    class Line:
        def residual(self, x, lam):
            return x - lam, np.eye(1), np.array([-1.0])

    s = Settings(step_max=0.5, max_dlam=0.02)
    br = trace(Line(), np.zeros(1), (0.0, 1.0), x_scale=1e3, settings=s)
    assert br.status is Status.COMPLETED
    assert np.max(np.diff(br.lam)) <= 0.02 + 1e-12 and len(br.lam) >= 51


def test_check_sees_the_start_point():
    """Review defect 2: the start point never went through ``check`` (the branch COMPLETED from a
    start beyond the limit). A failing start gives a one-point STOPPED branch with the reason."""
    p = Cubic()
    stop = lambda x, lam: "start beyond limit" if lam <= -1.0 else None  # noqa: E731
    br = trace(p, np.array([_root(p, -1.0)]), (-1.0, 1.0), x_scale=1.0, check=stop)
    assert br.status is Status.STOPPED and br.message == "start beyond limit"
    assert br.lam.tolist() == [-1.0]


def test_check_sees_the_point_landed_on_the_bound():
    """Review defect 2: the point landed on the range bound skipped ``check`` (COMPLETED with a
    last point beyond the limit, e.g. ε = 0.512 > 0.5). Now it stops before it."""
    p = Cubic()
    stop = lambda x, lam: "at the bound" if lam >= 1.0 else None  # noqa: E731
    br = trace(p, np.array([_root(p, -1.0)]), (-1.0, 1.0), x_scale=1.0, check=stop)
    assert br.status is Status.STOPPED and br.message == "at the bound"
    assert br.lam.max() < 1.0


def test_check_sees_refined_fold_points():
    """Review defect 2: refined fold points skipped ``check``. The first fold of the S-curve is at
    λ_f = 2/(3√3) (analytic), where λ peaks along the branch; a limit just below λ_f is crossed
    only at the fold, which must end the branch there with the check's message."""
    p = Cubic()
    lam_f = 2 / (3 * np.sqrt(3))
    stop = lambda x, lam: "fold beyond limit" if lam >= lam_f - 1e-9 else None  # noqa: E731
    br = trace(p, np.array([_root(p, -1.0)]), (-1.0, 1.0), x_scale=1.0, check=stop)
    assert br.status is Status.STOPPED and br.message == "fold beyond limit"
    assert not br.folds and br.lam.max() < lam_f - 1e-9


class CountingLam(Cubic):
    """The S-curve, counting the distinct λ values it is evaluated at (what HB pays for)."""

    def __init__(self, **kw):
        super().__init__(**kw)
        self.lams = set()

    def residual(self, x, lam):
        self.lams.add(float(lam))
        return super().residual(x, lam)


def test_constant_lambda_corrector_gives_the_same_branch_with_fewer_lambda_values():
    """Against Keller's corrector alone (fix_lam_above > 1): the same folds (both at the
    the analytic turning points), every point on the curve (residual < 1e-9), and fewer
    distinct λ evaluations, since steps away from the folds hold λ fixed."""
    runs = {}
    for name, above in (("mixed", Settings().fix_lam_above), ("keller", 2.0)):
        p = CountingLam()
        br = trace(
            p, np.array([_root(p, -1.0)]), (-1.0, 1.0), 1.0, settings=Settings(fix_lam_above=above)
        )
        runs[name] = (br, len(p.lams))
        lam_f = 2 / (3 * np.sqrt(3))
        assert [round(f.lam / lam_f, 9) for f in br.folds] == [1.0, -1.0]
        R = [p.residual(x, lam)[0][0] for x, lam in zip(br.x, br.lam, strict=True)]
        assert np.max(np.abs(R)) < 1e-9
    assert runs["mixed"][1] < 0.8 * runs["keller"][1]


def test_constant_lambda_corrector_does_not_jump_to_another_branch():
    """Oversized steps (0.51 and 0.83 of the λ range) on the S-curve: a constant-λ Newton from a
    predictor beyond a fold converges to another branch at that λ, skipping the fold (measured:
    without the reach guard both runs lose a fold). With the guard such a step is redone on
    Keller's plane: both folds (analytic kinds max, min) and the range end are reached."""
    for step in (0.513, 0.829):
        runs = {}
        for reach in (Settings().fix_lam_reach, 1e9):
            p = Cubic()
            st = Settings(step=step, step_max=step, fix_lam_reach=reach)
            br = trace(p, np.array([_root(p, -1.0)]), (-1.0, 1.0), 1.0, settings=st)
            runs[reach] = [f.kind for f in br.folds] == ["max", "min"] and br.lam[-1] == 1.0
        assert runs == {Settings().fix_lam_reach: True, 1e9: False}, step


class Pitchfork:
    """R = x³ − λx (analytic): the trivial branch x = 0 is crossed at λ = 0 by x = ±√λ."""

    def residual(self, x, lam):
        z = x[0]
        return np.array([z**3 - lam * z]), np.array([[3 * z * z - lam]]), np.array([-z])


class Transcritical:
    """R = x (x − λ) (analytic): the branches x = 0 and x = λ cross at λ = 0."""

    def residual(self, x, lam):
        z = x[0]
        return np.array([z * (z - lam)]), np.array([[2 * z - lam]]), np.array([-z])


def test_branch_points_are_bracketed_and_folds_are_not_taken_for_them():
    """det [J; tᵀ] flips sign at a simple branch point and not at a fold: the pitchfork and the
    transcritical crossing (both at λ = 0, analytic) are bracketed by one pair of points each;
    the S-curve's two folds give no branch point."""
    for problem in (Pitchfork(), Transcritical()):
        br = trace(problem, np.array([0.0]), (-1.0, 1.0), 1.0)
        assert len(br.branch_points) == 1
        j = br.branch_points[0]
        assert br.lam[j - 1] < 0.0 < br.lam[j]
    p = Cubic()
    br = trace(p, np.array([_root(p, -1.0)]), (-1.0, 1.0), 1.0)
    assert len(br.folds) == 2 and br.branch_points == ()


def test_crossing_branches_are_traced_from_the_branch_point():
    """Analytic references: from the trivial branch of the pitchfork x³ − λx the two starts lead
    onto x = +√λ and x = −√λ; from x = 0 of the transcritical x(x − λ) both lead onto x = λ, one
    to each end. Every point of the traced branches satisfies its closed form to 1e-9."""
    from rotordesign.continuation.branch_points import crossing_starts

    for problem, exact in ((Pitchfork(), lambda lam: np.sqrt(lam)), (Transcritical(), None)):
        br = trace(problem, np.array([0.0]), (-1.0, 1.0), 1.0)
        starts = crossing_starts(problem, br, br.branch_points[0], 1.0, 2.0)
        assert len(starts) == 2
        assert abs(starts[0].branch_point[1]) < 1e-9 and starts[0].singular_ratio < 1e-9
        ends = []
        for s in starts:
            other = trace(problem, s.x, (-1.0, 1.0), 1.0, lam_start=s.lam, direction=s.direction)
            x, lam = other.x[:, 0], other.lam
            ref = np.sign(x) * exact(lam) if exact else lam  # the crossing branch's closed form
            assert np.abs(x - ref).max() < 1e-9
            ends.append((round(float(lam[-1]), 9), round(float(x[-1]), 9)))
        assert sorted(ends) == ([(1.0, -1.0), (1.0, 1.0)] if exact else [(-1.0, -1.0), (1.0, 1.0)])


def test_branch_point_next_to_a_fold_of_the_crossing_branch_is_located():
    """Regression (both_support1_hb, k_bnl = 1e14, μ/1000: "corrector failed while locating a
    branch point" on the crossing branch, whose fold sits at the pitchfork): traced along the
    pitchfork's crossing branch λ = x² (x from +1 to −1), the fold at λ = 0 is the branch point
    (0, 0) (analytic). With the chord between its two neighbours as the reference direction,
    det [J; t₀ᵀ] has the same sign at both ends for these steps, and regula falsi used to leave
    the bracket. Now the point is where J is nearest to losing rank in the bracket: within a
    tenth of the step of the exact branch point, on the branch (to the corrector's tolerance)."""
    from rotordesign.continuation.arclength import Scaled
    from rotordesign.continuation.branch_points import locate

    p = Pitchfork()
    for step in (0.2, 0.31):
        st = Settings(step=step, step_max=step)
        br = trace(p, np.array([1.0]), (-1.0, 1.0), 1.0, lam_start=1.0,
                   direction=np.array([-1.0, -2.0]) / np.sqrt(5), settings=st)  # fmt: skip
        assert br.lam[-1] == 1.0 and abs(br.x[-1, 0] + 1.0) < 1e-9 and br.branch_points
        S = Scaled(p, 1.0, 2.0, 1.0)
        for j in br.branch_points:
            ya, yb = S.join(br.x[j - 1], br.lam[j - 1]), S.join(br.x[j], br.lam[j])
            x, lam = S.split(locate(S, ya, yb, Settings()))
            assert np.hypot(x[0], lam) < 0.1 * np.linalg.norm(yb - ya), step
            assert abs(p.residual(x, lam)[0][0]) < Settings().tol  # the corrector's tolerance


def test_branch_point_on_a_curved_branch_is_located_without_jumping_to_the_crossing_one():
    """Regression (a trial rotor's period-2 branch: "corrector failed while locating a branch
    point"): along the parabola the chord between the two points either side of the branch
    point lies the parabola's sagitta off it; as regula falsi closes in, the crossing line
    comes nearer the chord's point than the parabola, Newton from there lands on the line
    (whose det [J; t₀ᵀ] has the other sign) and the search closed on the edge of the two basins,
    where Newton fails: all four step sizes raised before. Now located at the branch point
    (0, 0) to 1e-4 (near it R is quadratic: the corrector's tolerance 1e-10 fixes the point to
    only √1e-10 = 1e-5; measured ≤ 1.2e-5), on the branch to that tolerance."""
    from rotordesign.continuation.arclength import Scaled
    from rotordesign.continuation.branch_points import locate_point

    p = CurvedCrossing()
    for step in (0.05, 0.1, 0.2, 0.3):
        st = Settings(step=step, step_max=step)
        br = trace(p, np.array([1.0]), (-1.0, 1.0), 1.0, settings=st)
        assert len(br.branch_points) == 1 and br.lam[-1] == 1.0
        j = br.branch_points[0]
        S = Scaled(p, 1.0, 2.0, 1.0)
        ya, yb = S.join(br.x[j - 1], br.lam[j - 1]), S.join(br.x[j], br.lam[j])
        found = locate_point(S, ya, yb, Settings())
        x, lam = S.split(found.y)
        assert found.exact and np.hypot(x[0], lam) < 1e-4, step
        assert abs(p.residual(x, lam)[0][0]) < Settings().tol


def test_a_branch_point_search_that_fails_says_so_and_keeps_its_best_point():
    """A residual that cannot be evaluated strictly inside the bracket (a ValueError, as a
    failed HB evaluation): ``locate_point`` stops, not exact, with the reason, the speed where it
    failed and the bracket left, and returns a point of the branch it had (here an end);
    ``locate`` (what switching needs) raises."""
    from rotordesign.continuation.arclength import Scaled
    from rotordesign.continuation.branch_points import locate, locate_point

    broken, br, j = broken_branch()
    lo, hi = br.lam[j - 1], br.lam[j]
    S = Scaled(broken, 1.0, 2.0, 1.0)
    ya, yb = S.join(br.x[j - 1], lo), S.join(br.x[j], hi)
    found = locate_point(S, ya, yb, Settings())
    assert not found.exact and found.reason == "corrector failed"
    assert lo < found.failed_at < hi and found.lam_range == (lo, hi)
    assert any(np.array_equal(found.y, e) for e in (ya, yb))
    with pytest.raises(RuntimeError, match="corrector failed while locating a branch point"):
        locate(S, ya, yb, Settings())


class Circle:
    """R = x² + λ² − 1 (analytic): a closed curve with two folds, λ = ±1."""

    def residual(self, x, lam):
        z = x[0]
        return np.array([z * z + lam * lam - 1.0]), np.array([[2 * z]]), np.array([2 * lam])


def test_a_closed_branch_ends_where_it_started():
    """Started at λ = 0 inside a wider range, the circle is traced once round and the branch
    ends at its start (status CLOSED), every point on the circle."""
    br = trace(Circle(), np.array([1.0]), (-2.0, 2.0), 1.0, lam_start=0.0)
    assert br.status == Status.CLOSED and [f.kind for f in br.folds] == ["max", "min"]
    assert np.allclose(br.x[:, 0] ** 2 + br.lam**2, 1.0, atol=1e-9)
    assert (br.x[-1, 0], br.lam[-1]) == (br.x[0, 0], br.lam[0])


def test_chord_tolerance_sets_the_step_from_the_curvature():
    """On the unit circle (curvature 1 in these scales) a chord of length h lies h²/8 from the
    arc at its middle (elementary geometry): with ``chord_tol`` δ every chord's sagitta stays at
    δ, and the steps are the √(8δ) that gives, not smaller ones."""
    delta = 1e-3
    settings = Settings(step=0.01, step_max=0.5, chord_tol=delta)
    br = trace(Circle(), np.array([1.0]), (-2.0, 2.0), 1.0, lam_scale=1.0, settings=settings,
               lam_start=0.0)  # fmt: skip
    assert br.status == Status.CLOSED
    y = np.column_stack([br.x[:, 0], br.lam])[:-1]  # the last point: the start, closing the loop
    mid = 0.5 * (y[1:] + y[:-1])
    sagitta = 1.0 - np.linalg.norm(mid, axis=1)
    chords = np.linalg.norm(np.diff(y, axis=0), axis=1)
    assert sagitta.max() < 1.1 * delta
    assert np.median(chords) > 0.95 * np.sqrt(8 * delta)
    # without it the same settings take step_max-limited steps of 0.5: sagitta ≈ 0.03
    coarse = trace(Circle(), np.array([1.0]), (-2.0, 2.0), 1.0, lam_scale=1.0,
                   settings=Settings(step=0.01, step_max=0.5), lam_start=0.0)  # fmt: skip
    yc = np.column_stack([coarse.x[:, 0], coarse.lam])
    assert (1.0 - np.linalg.norm(0.5 * (yc[1:] + yc[:-1]), axis=1)).max() > 10 * delta
