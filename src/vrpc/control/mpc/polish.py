"""Solution polishing: the exact solution of a QP on the active set an iterative solver found.

An interior-point or augmented-Lagrangian solver (proxsuite) stops at a tolerance (1e-5 here)
and its last digits depend on how its vectorised kernels happen to split the work, which in
turn depends on where its buffers lie in memory: the same QP can give answers that differ at
1e-13 in two processes, and a legged robot's closed loop amplifies that into two different
runs. Polishing (as OSQP does) guesses the active constraints from the solver's answer, then
solves the equality-constrained QP on them exactly, with LAPACK:

    min ½xᵀHx + gᵀx   s.t.   A x = b,   C_i x = l_i (lower-active),   C_i x = u_i (upper-active)

    [H  Kᵀ] [x]   [−g]
    [K  0 ] [λ] = [ d]        K: the rows of A and the active rows of C, d: their values.

The answer is kept only if it is a KKT point of the whole QP: every constraint holds to
``feas_tol`` and every active row's multiplier has the sign of its side (a lower-active row
pushes up: ``λ ≤ 0`` with ``Hx + g + Kᵀλ = 0``; an upper-active one ``λ ≥ 0``). Where the
guess is wrong (a weakly active row, a row just outside the tolerance), a few exact active-set
corrections follow (add a violated row, or drop the most wrongly signed one); if they do not
reach a KKT point near the solver's answer, the caller keeps the solver's answer. Active rows
that depend on others (a foot's whole friction cone at zero force) are solved on an
independent subset, chosen by a rank-revealing QR. A constraint is
taken as active when its slack is below ``active_tol`` (about ten times the solver's
tolerance: far above the 1e-13 differences, below a meaningful slack), so the guess, and hence
the polished answer, is the same in every process.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import qr as _qr
from scipy.linalg.lapack import dposv as _dposv  # LAPACK, called directly (small systems)
from scipy.linalg.lapack import dpotrf as _dpotrf
from scipy.linalg.lapack import dpotrs as _dpotrs

FArray = NDArray[np.float64]

def polish(
    h: FArray,
    g: FArray,
    c: FArray,
    lo: FArray,
    hi: FArray,
    x: FArray,
    a: FArray | None = None,
    b: FArray | None = None,
    active_tol: float = 1e-4,
    feas_tol: float = 1e-8,
    max_changes: int = 8,
    max_move: float | None = None,
) -> FArray | None:
    """The polished solution of ``min ½xᵀHx + gᵀx  s.t.  Ax = b, lo ≤ Cx ≤ hi``, or ``None``.

    Args:
        h: Hessian (n, n), positive semidefinite (definite on the active set's null space).
        g: Linear term (n,).
        c: Inequality rows (m, n).
        lo: Their lower bounds (m,); ``−inf`` for none.
        hi: Their upper bounds (m,); ``+inf`` for none. Rows with ``lo == hi`` are equalities.
        x: The iterative solver's answer (n,), from which the active rows are guessed.
        a: Equality rows (p, n), or ``None``.
        b: Their right-hand side (p,).
        active_tol: Slack below which a row is taken as active [the constraint's units]; about
            ten times the solver's tolerance (its active rows' slacks are within it).
        feas_tol: Largest violation of any constraint the polished answer may have, relative to
            ``1 + |bound|``.
        max_changes: Corrections of the guessed active set allowed. A guess can be wrong
            where the solver's answer sits within ``active_tol`` of a weakly active row (its
            multiplier then has the wrong sign) or just outside it (the row is then
            violated): each correction adds, of the rows the polished answer violates, the
            one the solver's answer was nearest to or, when none is violated, drops the row
            whose multiplier is most wrongly signed, and solves again (steps of an active-set
            method from the guess, all exact, so the answer is still the same in every
            process). ``0``: the guess only.
        max_move: A corrected answer is kept only if no coordinate moved farther than this
            from ``x`` (default ``100 × active_tol``). Where the cost is nearly flat in some
            direction, the solver's answer may lie far from the exact optimum along it, within
            its own tolerance; a correction that jumps there replaces the solver's answer by a
            different one (a joint velocity from one bound to the other), which a closed loop
            warm-started on the solver's answers need not follow. The guess itself is polished
            without this bound: its answer is the solver's own, made exact.

    Returns:
        The polished ``x``, or ``None`` where no KKT point of the whole problem was reached
        (a singular system, or the corrections ran out or cycled): the caller then keeps ``x``.
    """
    cx = c @ x
    slack_lo, slack_up = cx - lo, hi - cx
    low = slack_lo < active_tol
    up = slack_up < active_tol
    up &= ~low
    ea, eb = (a, b) if a is not None and b is not None and len(a) else (None, None)
    ne = 0 if ea is None else len(ea)
    move = 100.0 * active_tol if max_move is None else max_move
    seen: set[bytes] = set()
    for changes in range(max(0, max_changes) + 1):
        key = np.packbits(np.concatenate([low, up])).tobytes()
        if key in seen:  # the corrections cycle
            return None
        seen.add(key)
        got = _solve_on(h, g, c, lo, hi, low, up, ea, eb)
        if got is None:
            return None
        xp, lam = got
        nl = int(np.count_nonzero(low))
        # a KKT point of the whole problem: each active side's multiplier signed (an equality
        # row's, lo == hi, has either sign) and every constraint held
        tol = 1e-9 * (1.0 + (float(np.abs(lam).max()) if len(lam) else 0.0))
        # how wrong each active row's sign is (> 0: wrong), lower rows then upper rows
        sign = np.concatenate([np.where(lo[low] != hi[low], lam[ne : ne + nl], 0.0),
                               -lam[ne + nl :]])
        cxp = c @ xp  # (an infinite bound's tolerance is infinite: never violated)
        below, above = _violation(lo - cxp, lo, low), _violation(cxp - hi, hi, up)
        bad_lo, bad_up = below > feas_tol, above > feas_tol
        if bad_lo.any() or bad_up.any():  # add the violated row the solver's answer was nearest
            near_lo = np.where(bad_lo, slack_lo, np.inf)
            near_up = np.where(bad_up, slack_up, np.inf)
            if near_lo.min() <= near_up.min():
                low[int(np.argmin(near_lo))] = True
            else:
                up[int(np.argmin(near_up))] = True
        elif len(sign) and sign.max() > tol:  # drop the row whose multiplier is most wrong
            worst = int(np.argmax(sign))
            rows = np.flatnonzero(low) if worst < nl else np.flatnonzero(up)
            (low if worst < nl else up)[rows[worst if worst < nl else worst - nl]] = False
        elif changes and np.abs(xp - x).max() > move:
            return None
        else:
            return xp
        up &= ~low
    return None


def polish_proxsuite(solver: Any, px: Any, h: FArray, g: FArray, c: FArray, lo: FArray,
                     hi: FArray, a: FArray | None, b: FArray | None,
                     active_tol: float) -> tuple[FArray, bool, bool]:
    """A proxsuite dense solver's last answer, polished; whether it is a solution, polished.

    An answer proxsuite did not call solved (its iteration limit, at the edge of feasibility)
    is still a solution when polishing it gives a KKT point of the whole problem: that test,
    unlike proxsuite's status, does not depend on the solver's last digits. Unpolished, the
    answer is proxsuite's own.

    Args:
        solver: A ``proxsuite.proxqp.dense.QP`` that has just solved the problem.
        px: The ``proxsuite.proxqp`` module.
        h: Hessian, as :func:`polish` takes it (and so are the next six).
        g: Linear term.
        c: Inequality rows.
        lo: Their lower bounds.
        hi: Their upper bounds.
        a: Equality rows, or ``None``.
        b: Their right-hand side, or ``None``.
        active_tol: Slack below which a row is taken as active (about ten times the solver's
            tolerance).

    Returns:
        ``(x, solution, polished)``: ``solution`` is proxsuite's status, or ``True`` once
        polished.
    """
    x = np.array(solver.results.x, dtype=float)
    solved = solver.results.info.status == px.QPSolverOutput.PROXQP_SOLVED
    xp = polish(h, g, c, lo, hi, x, a=a, b=b, active_tol=active_tol)
    return (x, solved, False) if xp is None else (xp, True, True)


def _violation(excess: FArray, bound: FArray, active: NDArray[np.bool_]) -> FArray:
    """Each row's violation relative to ``1 + |bound|``; 0 on active rows and infinite bounds."""
    out = np.zeros(len(bound))
    rows = np.isfinite(bound) & ~active
    out[rows] = excess[rows] / (1.0 + np.abs(bound[rows]))
    return out


def _solve_on(h: FArray, g: FArray, c: FArray, lo: FArray, hi: FArray,
              low: NDArray[np.bool_], up: NDArray[np.bool_], ea: FArray | None,
              eb: FArray | None) -> tuple[FArray, FArray] | None:
    """The equality-constrained QP on an active set: ``(x, λ)``, or ``None`` where singular.

    ``λ`` is ordered as the equality rows, then the lower-active rows, then the upper-active
    ones; an answer whose stationarity residual is not tiny (an ill-conditioned active set)
    is ``None``.
    """
    n = len(g)
    nl, nu = int(np.count_nonzero(low)), int(np.count_nonzero(up))
    parts = ([ea] if ea is not None else []) + ([c[low]] if nl else []) + (
        [c[up]] if nu else [])
    k = np.concatenate(parts) if parts else np.zeros((0, n))
    na = len(k)
    if na:
        vals = ([eb] if eb is not None else []) + ([lo[low]] if nl else []) + (
            [hi[up]] if nu else [])
        d: FArray = np.concatenate(vals)
    else:
        d = np.zeros(0)
    sol = _kkt_solve(h, g, k, d) if na <= n else None
    if sol is not None:
        xp, lam = sol[:n], sol[n:]
    elif na:  # degenerate: active rows that depend on others (a foot's whole friction cone)
        got = _solve_independent(h, g, k, d)
        if got is None:
            return None
        xp, lam = got
    else:
        return None
    hx = h @ xp
    resid = hx + g
    if na:
        resid += k.T @ lam
    if not np.isfinite(resid).all() or np.abs(resid).max() > 1e-8 * (
            1.0 + np.abs(hx).max() + np.abs(g).max()):
        return None
    return xp, lam


def _solve_independent(h: FArray, g: FArray, k: FArray,
                       d: FArray) -> tuple[FArray, FArray] | None:
    """The active-set QP whose rows ``K`` are linearly dependent: on an independent subset.

    The subset is chosen by a rank-revealing QR of ``Kᵀ`` (column pivoting, LAPACK's
    ``geqp3``: the same choice in every process); the other rows must then hold on the
    answer (consistent bounds), and their multipliers are zero. ``None`` when they do not.
    """
    n = len(g)
    _, r, piv = _qr(k.T, mode="economic", pivoting=True)
    diag = np.abs(np.diag(r))
    if not len(diag) or diag[0] == 0.0:
        return None
    rank = int(np.count_nonzero(diag > 1e-9 * diag[0]))
    keep = np.sort(piv[:rank])
    sol = _kkt_solve(h, g, k[keep], d[keep])
    if sol is None:
        return None
    xp = sol[:n]
    if np.abs(k @ xp - d).max() > 1e-9 * (1.0 + np.abs(d).max()):
        return None
    lam = np.zeros(len(k))
    lam[keep] = sol[n:]
    return xp, lam


def _kkt_solve(h: FArray, g: FArray, k: FArray, d: FArray) -> FArray | None:
    """``(x, λ)`` with ``H x + Kᵀλ = −g``, ``K x = d``; ``None`` for a singular system.

    By the Schur complement when ``H`` is positive definite (two Cholesky factorisations,
    ``x = −H⁻¹(g + Kᵀλ)`` and ``(K H⁻¹ Kᵀ) λ = −d − K H⁻¹ g``), else the whole KKT matrix by LU.
    """
    n, na = len(g), len(k)
    fac, info = _dpotrf(h, lower=1, clean=0)
    if info == 0:
        rhs = np.empty((n, 1 + na))
        rhs[:, 0] = g
        rhs[:, 1:] = k.T
        y, info = _dpotrs(fac, rhs, lower=1)
        if info != 0:
            return None
        hg, hk = y[:, 0], y[:, 1:]
        if na == 0:
            return np.asarray(-hg)
        _, lam, info = _dposv(k @ hk, -d - k @ hg)
        if info != 0:
            return None
        return np.concatenate([-(hg + hk @ lam), lam])
    kkt = np.zeros((n + na, n + na))
    kkt[:n, :n] = h
    kkt[:n, n:] = k.T
    kkt[n:, :n] = k
    try:
        return np.asarray(np.linalg.solve(kkt, np.concatenate([-g, d])))
    except np.linalg.LinAlgError:
        return None


__all__ = ["polish", "polish_proxsuite"]
