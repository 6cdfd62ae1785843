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
pushes up: ``λ ≤ 0`` with ``Hx + g + Kᵀλ = 0``; an upper-active one ``λ ≥ 0``). Otherwise the
caller keeps the solver's answer. A constraint is taken as active when its slack is below
``active_tol`` (about ten times the solver's tolerance: far above the 1e-13 differences, below a
meaningful slack), so the guess, and hence the polished answer, is the same in every process.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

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

    Returns:
        The polished ``x``, or ``None`` where the guessed active set gives no KKT point of the
        whole problem (a singular system, a violated constraint or a multiplier of the wrong
        sign): the caller then keeps ``x``.
    """
    n = len(g)
    cx = c @ x if len(c) else np.zeros(0)
    low = cx - lo < active_tol
    up = (hi - cx < active_tol) & ~low
    rows_l, rows_u = np.flatnonzero(low), np.flatnonzero(up)
    blocks = [c[rows_l], c[rows_u]]
    rhs = [lo[rows_l], hi[rows_u]]
    if a is not None and b is not None and len(a):
        blocks.insert(0, a)
        rhs.insert(0, b)
    k = np.vstack(blocks) if blocks else np.zeros((0, n))
    d = np.concatenate(rhs) if rhs else np.zeros(0)
    na = len(k)
    if na > n:  # more active rows than unknowns: degenerate, the system would be singular
        return None
    kkt = np.zeros((n + na, n + na))
    kkt[:n, :n] = h
    kkt[:n, n:] = k.T
    kkt[n:, :n] = k
    try:
        sol = np.linalg.solve(kkt, np.concatenate([-g, d]))
    except np.linalg.LinAlgError:
        return None
    if not np.all(np.isfinite(sol)):
        return None
    xp, lam = sol[:n], sol[n:]
    # a KKT point of the whole problem: feasible, and each active side's multiplier signed
    ne = na - len(rows_l) - len(rows_u)
    lam_l, lam_u = lam[ne : ne + len(rows_l)], lam[ne + len(rows_l) :]
    scale = 1e-9 * (1.0 + float(np.max(np.abs(lam)))) if na else 0.0
    eq_rows = lo[rows_l] == hi[rows_l]  # an equality row's multiplier has either sign
    if np.any(lam_l[~eq_rows] > scale) or np.any(lam_u < -scale):
        return None
    # the system was solved accurately (guards an ill-conditioned active set)
    hx = h @ xp
    resid = hx + g + (k.T @ lam if na else 0.0)
    if float(np.max(np.abs(resid))) > 1e-8 * (1.0 + float(np.max(np.abs(hx))) + float(
            np.max(np.abs(g)))):
        return None
    cxp = c @ xp if len(c) else np.zeros(0)
    with np.errstate(invalid="ignore"):
        bad_lo = np.isfinite(lo) & (cxp < lo - feas_tol * (1.0 + np.abs(lo)))
        bad_hi = np.isfinite(hi) & (cxp > hi + feas_tol * (1.0 + np.abs(hi)))
    if np.any(bad_lo) or np.any(bad_hi):
        return None
    return np.asarray(xp, dtype=float)


__all__ = ["polish"]
