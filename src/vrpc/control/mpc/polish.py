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
    cx = c @ x
    low = cx - lo < active_tol
    up = hi - cx < active_tol
    up &= ~low
    nl, nu = int(np.count_nonzero(low)), int(np.count_nonzero(up))
    ea, eb = (a, b) if a is not None and b is not None and len(a) else (None, None)
    parts = ([ea] if ea is not None else []) + ([c[low]] if nl else []) + (
        [c[up]] if nu else [])
    k = np.concatenate(parts) if parts else np.zeros((0, n))
    na = len(k)
    if na > n:  # more active rows than unknowns: degenerate, the system would be singular
        return None
    if na:
        vals = ([eb] if eb is not None else []) + ([lo[low]] if nl else []) + (
            [hi[up]] if nu else [])
        d: FArray = np.concatenate(vals)
    else:
        d = np.zeros(0)
    sol = _kkt_solve(h, g, k, d)
    if sol is None:
        return None
    xp, lam = sol[:n], sol[n:]
    # a KKT point of the whole problem: each active side's multiplier signed (an equality
    # row's, lo == hi, has either sign), the system solved accurately (an ill-conditioned
    # active set), and every constraint held
    if na:
        ne = na - nl - nu
        tol = 1e-9 * (1.0 + float(np.abs(lam).max()))
        lam_l = lam[ne : ne + nl]
        if (nl and np.any(lam_l[lo[low] != hi[low]] > tol)) or (nu and lam[ne + nl :].min() < -tol):
            return None
    hx = h @ xp
    resid = hx + g
    if na:
        resid += k.T @ lam
    if not np.isfinite(resid).all() or np.abs(resid).max() > 1e-8 * (
            1.0 + np.abs(hx).max() + np.abs(g).max()):
        return None
    cxp = c @ xp  # (an infinite bound's tolerance is infinite: never violated)
    if (lo - cxp > feas_tol * (1.0 + np.abs(lo))).any() or (
            cxp - hi > feas_tol * (1.0 + np.abs(hi))).any():
        return None
    return xp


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


__all__ = ["polish"]
