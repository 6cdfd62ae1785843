"""QP solvers behind one interface: proxsuite (dense, default) and OSQP.

A backend takes a :class:`DenseQp` (such as :class:`~vrpc.control.mpc.qp.QP`) and an optional
primal warm start and returns a :class:`QpResult`. :func:`make_backend` builds one by name;
:func:`available_backends` lists those whose package imports.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Literal, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from vrpc.control.mpc.polish import polish_proxsuite
from vrpc.errors import ControlError, DependencyNotInstalled

BackendName = Literal["proxsuite", "osqp"]
FArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class QpResult:
    """The outcome of one QP solve.

    Attributes:
        x: The primal solution (n,), or the best iterate when ``found`` is false.
        found: Whether the solver reports a solution within its tolerances.
        status: The solver's status text.
        iterations: Iterations taken.
        solve_ms: Wall time of the solver call [ms].
    """

    x: FArray
    found: bool
    status: str
    iterations: int
    solve_ms: float


class DenseQp(Protocol):
    """A dense QP ``min ½xᵀHx + gᵀx  s.t.  l ≤ Cx ≤ u`` (the convex MPC's :class:`QP` is one)."""

    @property
    def H(self) -> FArray:
        """Hessian (n, n)."""
        ...

    @property
    def g(self) -> FArray:
        """Linear term (n,)."""
        ...

    @property
    def C(self) -> FArray:
        """Constraint matrix (m, n)."""
        ...

    @property
    def l(self) -> FArray:  # noqa: E743 - the bounds' usual name
        """Lower bounds (m,)."""
        ...

    @property
    def u(self) -> FArray:
        """Upper bounds (m,)."""
        ...

    @property
    def n(self) -> int:
        """Number of variables."""
        ...

    @property
    def m(self) -> int:
        """Number of constraint rows."""
        ...


@dataclass(frozen=True, eq=False)
class DenseProblem:
    """A :class:`DenseQp` held as arrays: ``min ½xᵀHx + gᵀx  s.t.  l ≤ Cx ≤ u``."""

    H: FArray
    g: FArray
    C: FArray
    l: FArray
    u: FArray

    @property
    def n(self) -> int:
        """Number of variables."""
        return len(self.g)

    @property
    def m(self) -> int:
        """Number of constraint rows."""
        return len(self.l)

    @classmethod
    def with_equalities(cls, h: FArray, g: FArray, a: FArray, b: FArray, c: FArray,
                        lo: FArray, hi: FArray) -> DenseProblem:
        """``Ax = b, lo ≤ Cx ≤ hi`` as one block of rows (an equality: ``l = u``)."""
        return cls(h, g, np.vstack([a, c]), np.concatenate([b, lo]), np.concatenate([b, hi]))


@runtime_checkable
class QpBackend(Protocol):
    """A QP solver for ``min ½xᵀHx + gᵀx  s.t.  l ≤ Cx ≤ u``."""

    name: str

    def solve(self, qp: DenseQp, warm_start: FArray | None = None) -> QpResult:
        """Solve ``qp``, starting from ``warm_start`` when given."""
        ...


class ProxsuiteBackend:
    """proxsuite's dense ProxQP, with primal warm starts.

    Args:
        eps_abs: Absolute tolerance.
        max_iter: Outer iteration limit.
        max_iter_in: Inner iteration limit (bounds the time an infeasible problem takes).
        polish: Polish a solved QP's answer on its active set (:func:`~vrpc.control.mpc.
            polish.polish`): exact, and the same in every process (proxsuite's own last digits
            depend on where its buffers lie in memory).
        fallback: With ``polish``, the solver whose answer stands where proxsuite solved the
            QP but polishing is refused (about 1 % of a walking A1's MPC solves: an optimum
            that is not unique, an active set the few exact corrections do not settle).
            proxsuite's own answer there differs from process to process, and a legged
            robot's closed loop amplifies that into two different runs of one seed; the
            fallback (OSQP, whose ADMM iterations and sparse LDLᵀ are sequential C loops) is
            started from the caller's warm start, never from proxsuite's answer, so the answer
            is the same in every process. An answer proxsuite did not call solved and that
            does not polish is not found (no digits of it are used). ``None``: keep
            proxsuite's answer.
    """

    name = "proxsuite"

    def __init__(self, eps_abs: float = 1e-5, max_iter: int = 100, max_iter_in: int = 30,
                 polish: bool = True, fallback: QpBackend | None = None) -> None:
        try:
            import proxsuite
        except ImportError as exc:  # pragma: no cover - proxsuite is a core dependency
            raise DependencyNotInstalled("the proxsuite QP backend", "proxsuite") from exc
        self._px: Any = proxsuite
        self.eps_abs = eps_abs
        self.max_iter = max_iter
        self.max_iter_in = max_iter_in
        self.polish = polish
        self.polished = 0
        """Solves whose answer was polished (:mod:`~vrpc.control.mpc.polish`)."""
        self.unpolished = 0
        """Solved QPs whose polishing was refused (their answer is the fallback's, or without
        one proxsuite's own)."""
        self.fallback = fallback if fallback is not None or not polish else OsqpBackend(
            eps=eps_abs, max_iter=4000)
        self.fallbacks = 0
        """Solves whose answer is the fallback's (polishing refused)."""
        self._cache: dict[tuple[int, int], Any] = {}

    def _qp(self, n: int, m: int) -> Any:
        dense = self._px.proxqp.dense
        qp = self._cache.get((n, m))
        if qp is None:
            qp = dense.QP(n, 0, m)
            qp.settings.eps_abs = self.eps_abs
            qp.settings.eps_rel = 0.0
            qp.settings.max_iter = self.max_iter
            qp.settings.max_iter_in = self.max_iter_in
            qp.settings.verbose = False
            if len(self._cache) > 64:
                self._cache.clear()
            self._cache[(n, m)] = qp
        return qp

    def solve(self, qp: DenseQp, warm_start: FArray | None = None) -> QpResult:
        """Solve with proxsuite dense (see :class:`QpBackend`)."""
        if qp.n == 0:
            return QpResult(np.zeros(0), True, "empty", 0, 0.0)
        px = self._px.proxqp
        t0 = time.perf_counter()
        solver = self._qp(qp.n, qp.m)
        solver.settings.initial_guess = (
            px.InitialGuess.WARM_START
            if warm_start is not None
            else px.InitialGuess.NO_INITIAL_GUESS
        )
        solver.init(qp.H, qp.g, None, None, qp.C, qp.l, qp.u)
        if warm_start is not None:
            solver.solve(np.asarray(warm_start, dtype=float), None, None)
        else:
            solver.solve()
        if self.polish:  # exact, and the same in every process
            x, found, polished = polish_proxsuite(solver, px, qp.H, qp.g, qp.C, qp.l, qp.u, None,
                                                  None, 10.0 * self.eps_abs)
            self.polished += polished
            self.unpolished += found and not polished
            if not polished and self.fallback is not None:  # proxsuite's digits: not reproducible
                if not found:  # (a warm start's bogus infeasibility): the caller retries cold
                    return QpResult(np.zeros(qp.n), False, str(solver.results.info.status),
                                    int(solver.results.info.iter),
                                    1e3 * (time.perf_counter() - t0))
                self.fallbacks += 1
                res = self.fallback.solve(qp, warm_start)
                ms = 1e3 * (time.perf_counter() - t0)
                return QpResult(res.x, res.found, f"{res.status} ({self.fallback.name}, "
                                "proxsuite's answer not polished)", res.iterations, ms)
        else:
            x = np.array(solver.results.x, dtype=float)
            found = solver.results.info.status == px.QPSolverOutput.PROXQP_SOLVED
        info = solver.results.info
        ms = 1e3 * (time.perf_counter() - t0)
        return QpResult(x, bool(found), str(info.status), int(info.iter), ms)


class OsqpBackend:
    """OSQP (ADMM, sparse), with primal warm starts.

    Args:
        eps: Absolute and relative tolerance.
        max_iter: Iteration limit.
    """

    name = "osqp"

    def __init__(self, eps: float = 1e-6, max_iter: int = 20000) -> None:
        try:
            import osqp
            import scipy.sparse as sp
        except ImportError as exc:  # pragma: no cover - osqp is a core dependency
            raise DependencyNotInstalled("the OSQP QP backend", "osqp") from exc
        self._osqp: Any = osqp
        self._sp: Any = sp
        self.eps = eps
        self.max_iter = max_iter

    def solve(self, qp: DenseQp, warm_start: FArray | None = None) -> QpResult:
        """Solve with OSQP (see :class:`QpBackend`)."""
        if qp.n == 0:
            return QpResult(np.zeros(0), True, "empty", 0, 0.0)
        sp = self._sp
        t0 = time.perf_counter()
        if np.any(np.asarray(qp.l) > np.asarray(qp.u)):  # OSQP would refuse the data (stderr)
            return QpResult(np.zeros(qp.n), False, "primal infeasible (l > u)", 0,
                            1e3 * (time.perf_counter() - t0))
        prob = self._osqp.OSQP()
        prob.setup(
            sp.triu(sp.csc_matrix(qp.H), format="csc"),
            qp.g,
            sp.csc_matrix(qp.C),
            qp.l,
            qp.u,
            verbose=False,
            eps_abs=self.eps,
            eps_rel=self.eps,
            max_iter=self.max_iter,
            polishing=False,
            warm_starting=True,
        )
        if warm_start is not None:
            prob.warm_start(x=np.asarray(warm_start, dtype=float))
        res = prob.solve(raise_error=False)
        ms = 1e3 * (time.perf_counter() - t0)
        status = str(res.info.status)
        found = status.lower() in ("solved", "solved inaccurate") and res.x is not None
        x = np.zeros(qp.n) if res.x is None else np.array(res.x, dtype=float)
        return QpResult(x, bool(found), status, int(res.info.iter), ms)


def available_backends() -> list[str]:
    """Names of the backends whose packages import."""
    out = []
    for name, mod in (("proxsuite", "proxsuite"), ("osqp", "osqp")):
        try:
            __import__(mod)
        except ImportError:
            continue
        out.append(name)
    return out


def make_backend(name: str) -> QpBackend:
    """The backend called ``name`` (``"proxsuite"`` or ``"osqp"``).

    Raises:
        ControlError: Unknown name.
        DependencyNotInstalled: Its package is missing.
    """
    if name == "proxsuite":
        return ProxsuiteBackend()
    if name == "osqp":
        return OsqpBackend()
    raise ControlError(f"unknown QP backend {name!r}; known: osqp, proxsuite")


__all__ = [
    "BackendName",
    "DenseProblem",
    "DenseQp",
    "OsqpBackend",
    "ProxsuiteBackend",
    "QpBackend",
    "QpResult",
    "available_backends",
    "make_backend",
]
