"""Tyres sliding past their peak in a lap solution: the peak search, the spans, and the solve's retry."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from racesim.chassis import CORNERS
from racesim.lap import sliding
from racesim.scenario import load_scenario
from racesim.tyres.peaks import peak_slip_angles

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "darlington.yaml"


@pytest.fixture(scope="module")
def car():
    return load_scenario(SCENARIO).car()


@pytest.mark.parametrize("corner", CORNERS)
def test_peak_slip_angle_is_the_table_a3_alpha_max_linear_in_load(car, corner):
    # the Perantoni tyre peaks at rho = 1, i.e. at alpha_max(Fz), linear through (Fz1, alpha1), (Fz2, alpha2)
    p = car.tyres[corner].params
    fz = np.array([p.fz1, 0.5 * (p.fz1 + p.fz2), p.fz2, 1.3 * p.fz2])
    expected = p.alpha1 + (fz - p.fz1) * (p.alpha2 - p.alpha1) / (p.fz2 - p.fz1)
    positive, negative = peak_slip_angles(car.tyres[corner], fz)
    # the grid step is 0.002 rad; the loads between the 33 sampled ones are interpolated
    np.testing.assert_allclose(positive, expected, atol=0.0011)
    np.testing.assert_allclose(negative, expected, atol=0.0011)


class _Solution:
    """What sliding_spans reads of an OCPSolution: the collocation points and a sample() of outputs."""

    def __init__(self, s, alpha, fz):
        self.s_collocation = s
        self.x = np.zeros((3, s.size))
        self._table = {f"alpha_{c}": alpha.get(c, np.zeros_like(s)) for c in CORNERS}
        self._table.update({f"fz_{c}": np.full_like(s, fz) for c in CORNERS})

    def sample(self, s):
        assert np.array_equal(s, self.s_collocation)
        return self._table


class _Model:
    def __init__(self, car):
        self.car = car


def test_spans_are_the_runs_of_points_beyond_the_limit(car):
    s = np.arange(0.0, 1000.0, 5.0)
    fz = car.tyres["fr"].params.fz1  # alpha* = alpha1 there
    peak_fr, peak_fl = car.tyres["fr"].params.alpha1, car.tyres["fl"].params.alpha1
    fz_fl = car.tyres["fl"].params.fz1
    alpha_fr = np.where((s >= 100) & (s <= 200), 2.5 * peak_fr, 0.9 * peak_fr)
    alpha_fr[s == 150] = 1.9 * peak_fr  # splits the run in two
    alpha_fr[s == 700] = -3.0 * peak_fr  # the negative side counts too
    sol = _Solution(s, {"fr": alpha_fr}, fz)
    spans = sliding.sliding_spans(_Model(car), sol, 2.0)
    assert [(x.corner, x.s_start, x.s_end) for x in spans] == [("fr", 100, 145), ("fr", 155, 200), ("fr", 700, 700)]
    assert spans[0].worst_ratio == pytest.approx(2.5, rel=0.03)
    assert spans[2].worst_ratio == pytest.approx(3.0, rel=0.03)
    assert sliding.sliding_spans(_Model(car), sol, 3.2) == []
    # each tyre is measured against its own peak: 2.1x the fl peak would be under 2x the fr one
    assert 2.1 * peak_fl < 2.0 * peak_fr
    sol = _Solution(s, {"fl": np.full_like(s, 2.1 * peak_fl)}, fz_fl)
    (span,) = sliding.sliding_spans(_Model(car), sol, 2.0)
    assert (span.corner, span.s_start, span.s_end) == ("fl", 0, 995)


def test_description_lists_the_first_spans_and_counts_the_rest():
    spans = [sliding.SlideSpan("fr", 10.0 * k, 10.0 * k + 5, 2.5) for k in range(6)]
    text = sliding.describe(spans, 2.0, most=4)
    assert text.startswith("tyres slide beyond 2x their peak slip angle: fr at s = 0-5 m (up to 2.5x)")
    assert text.endswith("; and 2 more")


@pytest.fixture(scope="module")
def retried(tmp_path_factory):
    """A small cold solve whose first solution is reported as sliding (the check is replaced), once."""
    from racesim.lap import solve

    calls = []

    def fake_spans(model, sol, limit):
        calls.append(sol.J)
        return [sliding.SlideSpan("fr", 100.0, 200.0, 2.7)] if len(calls) == 1 else []

    real_guess = solve.guess_from_qss
    steps = []

    def quick_guess(model, step, line):  # keeps the test quick: the second guess at 50 m instead of 10 m
        steps.append(step)
        return real_guess(model, max(step, 50.0), line)

    out = tmp_path_factory.mktemp("retry")
    lines: list[str] = []
    mp = pytest.MonkeyPatch()
    mp.setattr(solve, "sliding_spans", fake_spans)
    mp.setattr(solve, "saws", lambda sol, span: True)  # the reported slides carry the spurious optimum's mark
    mp.setattr(solve, "guess_from_qss", quick_guess)
    try:
        opts = solve.SolverOptions(intervals=20, qss_step=60.0, coarse_intervals=0, output_step=5.0)
        res = solve.solve_scenario(load_scenario(SCENARIO), "flat", out, opts=opts, progress=lines.append)
    finally:
        mp.undo()
    return res, lines, calls, steps


def test_a_sliding_cold_solution_is_solved_again_from_a_finer_guess(retried):
    res, lines, calls, steps = retried
    record = res.summary["slide_retry"]
    assert steps == [60.0, 10.0] and record["qss_step"] == 10.0  # half of 60 m, at most 10 m
    assert any("solving again from a guess at 10 m stations" in line for line in lines)
    assert record["first_J"] == calls[0] and record["second_converged"]
    assert record["kept"] == ("second" if record["second_J"] < record["first_J"] else "first")
    assert res.summary["J"] == pytest.approx(min(record["first_J"], record["second_J"]))
    assert len(calls) == (2 if record["kept"] == "second" else 1)  # a kept second solution is checked too
    # the second solution is reported clean by the replaced check, the first one sliding
    assert len(res.summary["warnings"]) == (0 if record["kept"] == "second" else 1)


def _written(res, folder: Path) -> Path:
    from racesim.lap.output import write_table

    folder.mkdir()
    write_table(folder / "solution.csv", res.table, [])
    return folder


@pytest.mark.parametrize("how", ["warm start", "retry off"])
def test_no_retry_when_warm_started_or_turned_off(tmp_path, monkeypatch, retried, how):
    from racesim.lap import solve

    first = retried[0]
    monkeypatch.setattr(solve, "sliding_spans", lambda model, sol, limit: [sliding.SlideSpan("fl", 5.0, 9.0, 4.0)])
    monkeypatch.setattr(solve, "saws", lambda sol, span: True)
    opts = solve.SolverOptions(intervals=20, qss_step=60.0, coarse_intervals=0, output_step=5.0,
                               slide_retry=how != "retry off")  # fmt: skip
    warm = _written(first, tmp_path / "warm") if how == "warm start" else None
    lines: list[str] = []
    out = tmp_path / "out"
    out.mkdir()
    res = solve.solve_scenario(load_scenario(SCENARIO), "flat", out, opts=opts, progress=lines.append,
                               warm_start=warm)  # fmt: skip
    assert res.summary["slide_retry"] is None
    (warning,) = res.summary["warnings"]
    assert "fl at s = 5-9 m (up to 4.0x)" in warning and "spurious local optimum" in warning
    assert any(line.startswith("warning: tyres slide") for line in lines)
    assert res.summary["sliding"] == [{"corner": "fl", "s_start": 5.0, "s_end": 9.0, "worst_ratio": 4.0}]


def test_an_interrupted_retry_keeps_the_first_solution_and_says_so(tmp_path, monkeypatch):
    from racesim.lap import solve

    real_guess = solve.guess_from_qss
    steps = []

    def guess_then_interrupt(model, step, line):
        steps.append(step)
        if len(steps) > 1:
            raise KeyboardInterrupt  # SIGINT while the second guess is computed
        return real_guess(model, step, line)

    monkeypatch.setattr(solve, "sliding_spans", lambda model, sol, limit: [sliding.SlideSpan("fr", 1.0, 2.0, 3.0)])
    monkeypatch.setattr(solve, "saws", lambda sol, span: True)
    monkeypatch.setattr(solve, "guess_from_qss", guess_then_interrupt)
    lines: list[str] = []
    opts = solve.SolverOptions(intervals=20, qss_step=60.0, coarse_intervals=0, output_step=5.0)
    res = solve.solve_scenario(load_scenario(SCENARIO), "flat", tmp_path, opts=opts, progress=lines.append)
    assert steps == [60.0, 10.0]
    assert res.summary["incomplete"] and res.summary["converged"]  # the run stopped; its solution had converged
    assert res.summary["slide_retry"] == {"qss_step": 10.0, "first_J": res.summary["J"], "interrupted": True,
                                          "kept": "first"}  # fmt: skip
    assert "second solve interrupted: the first solution is kept" in lines
    assert (tmp_path / "solution.csv").is_file() and (tmp_path / "summary.json").is_file()


class _Steer:
    """A solution stand-in whose steer angle along s is a given function."""

    def __init__(self, delta):
        self.s_collocation = np.arange(0.0, 1000.0, 2.0)
        self.delta = delta

    def sample(self, s, outputs=True):
        return {"delta": self.delta(np.asarray(s))}


def test_sawing_steering_is_told_from_a_smooth_corner():
    span = sliding.SlideSpan("fl", 400.0, 460.0, 2.7)
    sawing = _Steer(lambda s: 0.2 * np.sin(2 * np.pi * s / 20.0))  # +-0.2 rad every 20 m (sliding's docstring)
    corner = _Steer(lambda s: 0.08 * np.exp(-(((s - 430.0) / 25.0) ** 2)))  # one steer peak through the corner
    chicane = _Steer(lambda s: 0.08 * np.sin(2 * np.pi * (s - 400.0) / 120.0))  # left, right: one reversal
    assert sliding.saws(sawing, span)
    assert not sliding.saws(corner, span) and not sliding.saws(chicane, span)
    tiny = _Steer(lambda s: 0.01 * np.sin(2 * np.pi * s / 20.0))  # below the swing that counts
    assert not sliding.saws(tiny, span)
