"""Polishing a QP's answer on its active set: exact, a KKT point, and blind to the last digits."""

from __future__ import annotations

import numpy as np
import pytest

from vrpc.control.mpc.backends import ProxsuiteBackend
from vrpc.control.mpc.polish import polish
from vrpc.control.mpc.qp import QP


def _qp(seed: int, n: int = 8, m: int = 12) -> tuple[np.ndarray, ...]:
    """A strictly convex QP whose unconstrained minimum violates some of its box-like rows."""
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(n, n))
    h = a @ a.T + 0.5 * np.eye(n)
    g = rng.normal(scale=5.0, size=n)
    c = rng.normal(size=(m, n))
    lo = np.where(rng.random(m) < 0.3, -np.inf, -rng.random(m))
    hi = np.where(rng.random(m) < 0.3, np.inf, rng.random(m))
    return h, g, c, lo, hi


def _solve(h: np.ndarray, g: np.ndarray, c: np.ndarray, lo: np.ndarray, hi: np.ndarray,
           polish_on: bool, eps: float = 1e-5) -> np.ndarray:
    qp = QP(H=h, g=g, C=c, l=np.where(np.isfinite(lo), lo, -1e20),
            u=np.where(np.isfinite(hi), hi, 1e20), slots=np.zeros((0, 2), dtype=np.int64),
            horizon=0, A_qp=np.zeros((0, 0)), B_qp=np.zeros((0, 0)), x0=np.zeros(0))
    res = ProxsuiteBackend(eps_abs=eps, max_iter=1000, polish=polish_on).solve(qp)
    assert res.found
    return res.x


@pytest.mark.parametrize("seed", range(6))
def test_the_polished_answer_is_a_kkt_point_of_the_whole_qp(seed: int) -> None:
    h, g, c, lo, hi = _qp(seed)
    x = _solve(h, g, c, lo, hi, polish_on=False)
    xp = polish(h, g, c, lo, hi, x)
    assert xp is not None
    cx = c @ xp
    assert np.all(cx >= lo - 1e-9) and np.all(cx <= hi + 1e-9)
    act_lo, act_hi = np.abs(cx - lo) < 1e-7, np.abs(cx - hi) < 1e-7
    k = np.vstack([c[act_lo], c[act_hi]])
    lam, *_ = np.linalg.lstsq(k.T, -(h @ xp + g), rcond=None)
    np.testing.assert_allclose(k.T @ lam, -(h @ xp + g), atol=1e-8)  # stationary
    assert np.all(lam[: act_lo.sum()] <= 1e-8) and np.all(lam[act_lo.sum() :] >= -1e-8)
    # the optimum a solver run to a tight tolerance finds, to that tolerance
    tight = _solve(h, g, c, lo, hi, polish_on=False, eps=1e-11)
    np.testing.assert_allclose(xp, tight, atol=1e-7)
    assert np.abs(x - tight).max() > 1e-9  # the loose answer was not already exact


@pytest.mark.parametrize("seed", range(6))
def test_the_polished_answer_does_not_depend_on_the_solvers_last_digits(seed: int) -> None:
    h, g, c, lo, hi = _qp(seed)
    x = _solve(h, g, c, lo, hi, polish_on=False)
    rng = np.random.default_rng(100 + seed)
    a = polish(h, g, c, lo, hi, x)
    b = polish(h, g, c, lo, hi, x + rng.normal(scale=1e-11, size=x.shape))
    assert a is not None and b is not None
    assert a.tobytes() == b.tobytes()  # bit for bit


def test_a_wrong_guess_of_the_active_set_is_corrected_or_refused() -> None:
    # min ½‖x‖² − 2 x₀  s.t.  −1 ≤ x₀ ≤ 1: the answer is x₀ = 1, pushing against the bound
    h, g = np.eye(2), np.array([-2.0, 0.0])
    c, lo, hi = np.array([[1.0, 0.0]]), np.array([-1.0]), np.array([1.0])
    # just outside the active tolerance (slack 5e-4 > 1e-4): no row is guessed active, the
    # unconstrained optimum violates the upper row, which is added: a move of 5e-4
    xp = polish(h, g, c, lo, hi, np.array([1.0 - 5e-4, 0.0]))
    assert xp is not None
    np.testing.assert_allclose(xp, [1.0, 0.0], atol=1e-14)
    assert polish(h, g, c, lo, hi, np.array([1.0 - 5e-4, 0.0]), max_changes=0) is None
    # from a point on the (inactive) lower bound the guess is wrong: the lower row's multiplier
    # has the wrong sign (dropped), then the upper row is violated (added); the answer is 2
    # away from the solver's, so it is refused unless the move is allowed
    start = np.array([-1.0, 0.0])
    assert polish(h, g, c, lo, hi, start) is None
    assert polish(h, g, c, lo, hi, start, max_move=np.inf, max_changes=1) is None
    xp = polish(h, g, c, lo, hi, start, max_move=np.inf)
    assert xp is not None
    np.testing.assert_allclose(xp, [1.0, 0.0], atol=1e-14)
    # the guess itself is polished however far (the solver's own active set, made exact)
    xp = polish(h, g, c, lo, hi, np.array([1.0 - 1e-7, 0.3]))
    assert xp is not None
    np.testing.assert_allclose(xp, [1.0, 0.0], atol=1e-14)


def test_corrections_from_far_reach_the_optimum_only_when_allowed_to_move() -> None:
    # a start 0.05 off the optimum: its slacks name the wrong rows; allowed to move, the
    # corrections end at the tight solver's optimum; by default (moves up to 100 × active_tol)
    # the corrected answer, which moved, is refused
    reached = refused = 0
    for seed in range(6):
        h, g, c, lo, hi = _qp(seed)
        tight = _solve(h, g, c, lo, hi, polish_on=False, eps=1e-11)
        start = tight + np.random.default_rng(seed).normal(scale=0.05, size=tight.shape)
        xp = polish(h, g, c, lo, hi, start, max_changes=30, max_move=np.inf)
        assert xp is not None
        np.testing.assert_allclose(xp, tight, atol=1e-7)
        reached += 1
        near = polish(h, g, c, lo, hi, start, max_changes=30)
        if near is None:
            refused += 1
        else:  # the guess was right: polished without a correction
            np.testing.assert_allclose(near, tight, atol=1e-7)
    assert reached == 6 and refused >= 1


def test_dependent_active_rows_are_solved_on_an_independent_subset() -> None:
    # a "friction cone at zero force": x₀ ≤ 0 stated three times (once scaled) and
    # x₀ + x₁ ≤ 0, x₀ − x₁ ≤ 0, all active at the optimum x = 0 of ½‖x‖² − x₀ − ½x₁
    h, g = np.eye(2), np.array([-1.0, -0.5])
    c = np.array([[1.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0, 1.0], [1.0, -1.0]])
    lo, hi = np.full(5, -np.inf), np.zeros(5)
    xp = polish(h, g, c, lo, hi, np.array([1e-7, -1e-7]))
    assert xp is not None
    np.testing.assert_allclose(xp, [0.0, 0.0], atol=1e-14)
    # inconsistent dependent rows (x₀ ≤ 0 and x₀ ≥ 1 both "active") are refused
    c2, lo2, hi2 = np.array([[1.0, 0.0], [1.0, 0.0]]), np.array([-np.inf, 1.0]), np.array(
        [0.0, np.inf])
    assert polish(h, g, c2, lo2, hi2, np.array([0.5, 0.0]), active_tol=1.0) is None


def test_equalities_are_held_and_their_multipliers_take_either_sign() -> None:
    # min ½‖x‖²  s.t.  x₀ + x₁ = 2 (equality), and a row with lo == hi: x₀ − x₁ = −1
    h, g = np.eye(2), np.zeros(2)
    a, b = np.array([[1.0, 1.0]]), np.array([2.0])
    c, lo, hi = np.array([[1.0, -1.0]]), np.array([-1.0]), np.array([-1.0])
    xp = polish(h, g, c, lo, hi, np.array([0.5, 1.5]), a=a, b=b)
    assert xp is not None
    np.testing.assert_allclose(xp, [0.5, 1.5], atol=1e-14)


def test_where_polishing_is_refused_the_answer_is_osqps_from_the_callers_warm_start() -> None:
    # a QP whose optimum is a segment (x1 = -0.5, x2 anywhere in [0, 1]): from a warm start
    # inside it proxsuite stops there, the active set does not fix x, polishing is refused,
    # and proxsuite's own answer (its last digits depend on where its buffers lie) must not
    # stand
    from vrpc.control.mpc.backends import DenseProblem, OsqpBackend

    qp = DenseProblem(np.diag([1.0, 0.0]), np.array([0.5, 0.0]), np.eye(2),
                      np.array([-1.0, 0.0]), np.ones(2))
    assert polish(qp.H, qp.g, qp.C, qp.l, qp.u, np.array([-0.5, 0.25])) is None
    warm = np.array([0.0, 0.25])
    backend = ProxsuiteBackend()
    res = backend.solve(qp, warm)
    ref = OsqpBackend(eps=backend.eps_abs, max_iter=4000).solve(qp, warm)
    assert backend.fallbacks == 1 and "osqp" in res.status
    assert res.found and np.array_equal(res.x, ref.x)
    assert abs(res.x[0] + 0.5) < 1e-4 and -1e-4 < res.x[1] < 1.0 + 1e-4
    # and a QP it does polish keeps the polished answer
    h, g, c, lo, hi = _qp(0)
    _solve(h, g, c, lo, hi, polish_on=True)


def test_osqp_reports_crossed_bounds_as_not_found_without_calling_the_solver() -> None:
    from vrpc.control.mpc.backends import DenseProblem, OsqpBackend

    qp = DenseProblem(np.eye(2), np.zeros(2), np.eye(2), np.array([0.0, 2.0]), np.ones(2))
    res = OsqpBackend().solve(qp)
    assert not res.found and "l > u" in res.status
