"""Convex MPC of the stance forces (Di Carlo et al., IROS 2018) as a :class:`ContactForcePlanner`.

:meth:`ConvexMpc.problem` turns a :class:`~vrpc.control.planner.PlannerRequest` into an
:class:`~vrpc.control.mpc.qp.MpcProblem` (reference trajectory from the command, foot positions
from the schedule); :func:`~vrpc.control.mpc.qp.build_qp` poses the QP; :func:`solve` solves it
with a backend. :class:`ConvexMpc` chains them, warm-starts each solve with the previous solution
shifted in time, and on a solver failure falls back to the previous plan and counts it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vrpc.control.legs import RobotParams
from vrpc.control.mpc.backends import QpBackend, make_backend
from vrpc.control.mpc.qp import QP, MpcConfig, MpcProblem, build_qp
from vrpc.control.mpc.srb import NX
from vrpc.control.planner import PlannerRequest

FArray = NDArray[np.float64]
GRAVITY = 9.81


@dataclass(frozen=True, eq=False)
class MpcSolution:
    """One MPC plan.

    Attributes:
        forces: Forces on the robot per step and leg, world frame, shape (N, 4, 3) [N].
        t0: Time the plan starts [s].
        dt_s: Step length [s].
        found: The QP solver reported a solution.
        fallback: This plan is the previous one, reused because the solve failed.
        status: Solver status text.
        iterations: Solver iterations.
        build_ms: Time to build the QP [ms].
        solve_ms: Time of the QP solver [ms].
        predicted: Predicted states for steps 1…N, shape (N, 13), or ``None`` for a fallback.
        backend: Backend name.
    """

    forces: FArray
    t0: float
    dt_s: float
    found: bool
    fallback: bool
    status: str
    iterations: int
    build_ms: float
    solve_ms: float
    predicted: FArray | None
    backend: str

    @property
    def joint_velocities(self) -> FArray | None:
        """The convex MPC plans no joint velocities: ``None``."""
        return None

    @property
    def total_ms(self) -> float:
        """Build plus solve time [ms]."""
        return self.build_ms + self.solve_ms


def solve(
    qp: QP, backend: QpBackend, warm_start: FArray | None = None
) -> tuple[FArray, bool, str, int, float]:
    """Solve ``qp`` with ``backend``.

    Returns:
        ``(forces (N, 4, 3) [N], found, status, iterations, solve time [ms])``.
    """
    res = backend.solve(qp, warm_start)
    return qp.forces(res.x), res.found, res.status, res.iterations, res.solve_ms


class ConvexMpc:
    """The convex MPC planner.

    Args:
        params: Robot mass, inertia, CoM offset.
        config: Horizon, step, friction, force limits, weights.
        backend: A backend name (``"proxsuite"``, ``"osqp"``) or a :class:`QpBackend`.
    """

    def __init__(
        self,
        params: RobotParams,
        config: MpcConfig | None = None,
        backend: str | QpBackend = "proxsuite",
    ) -> None:
        self.params = params
        self.config = config or MpcConfig()
        self.backend: QpBackend = make_backend(backend) if isinstance(backend, str) else backend
        self._com = np.asarray(params.com_offset_m, dtype=float)
        self._last: MpcSolution | None = None
        self.failures = 0
        self.solves = 0

    @property
    def horizon(self) -> int:
        """Number of MPC steps N."""
        return self.config.horizon

    @property
    def step_s(self) -> float:
        """MPC step Δt [s]."""
        return self.config.dt_s

    @property
    def last(self) -> MpcSolution | None:
        """The latest plan."""
        return self._last

    def problem(self, req: PlannerRequest) -> MpcProblem:
        """The MPC problem for a request: reference from the command, feet from the schedule."""
        cfg = self.config
        n, dt = cfg.horizon, cfg.dt_s
        st = req.state
        rpy = st.rpy()
        com = st.com(self._com)
        x0 = np.concatenate([rpy, com, st.base_omega, st.com_vel(self._com), [GRAVITY]])
        vx, vy, wz = req.command
        x_ref = np.zeros((n, NX))
        yaw = np.zeros(n)
        p = com.copy()
        yaw_k = float(rpy[2])
        feet_rel = np.zeros((n, 4, 3))
        # schedule steps may have another length than the MPC's: resample by time
        for k in range(n):
            yaw[k] = yaw_k
            c, s = math.cos(yaw_k), math.sin(yaw_k)
            v_w = np.array([c * vx - s * vy, s * vx + c * vy, 0.0])
            j = min(int((k + 0.5) * dt / req.dt_s), req.feet.shape[0] - 1)
            feet_rel[k] = req.feet[j] - p[None, :]
            p = p + v_w * dt
            yaw_k += wz * dt
            x_ref[k, 0:3] = (0.0, req.pitch_ref, yaw_k)
            x_ref[k, 3:6] = (p[0], p[1], req.com_height_m)
            x_ref[k, 6:9] = (0.0, 0.0, wz)
            x_ref[k, 9:12] = v_w
            x_ref[k, 12] = GRAVITY
        contacts = np.zeros((n, 4), dtype=bool)
        for k in range(n):
            j = min(int((k + 0.5) * dt / req.dt_s), req.contacts.shape[0] - 1)
            contacts[k] = req.contacts[j]
        return MpcProblem(x0=x0, x_ref=x_ref, contacts=contacts, feet=feet_rel, yaw=yaw)

    def _warm(self, qp: QP, t: float) -> FArray | None:
        last = self._last
        if last is None:
            return None
        shift = round((t - last.t0) / last.dt_s)
        f = last.forces
        if shift > 0:
            f = np.concatenate([f[shift:], np.repeat(f[-1:], min(shift, len(f)), axis=0)])[: len(f)]
        if f.shape[0] != qp.horizon:
            return None
        return qp.gather(f)

    def _fallback(
        self,
        t: float,
        contacts: NDArray[np.bool_],
        status: str,
        build_ms: float,
        solve_ms: float,
        iterations: int,
    ) -> MpcSolution:
        n = self.config.horizon
        last = self._last
        forces = np.zeros((n, 4, 3))
        if last is not None:
            shift = max(0, round((t - last.t0) / last.dt_s))
            for k in range(n):
                forces[k] = last.forces[min(k + shift, len(last.forces) - 1)]
        weight = self.params.mass_kg * GRAVITY
        for k in range(n):  # legs the old plan has no force for: share the weight
            stance = contacts[k]
            ns = int(stance.sum())
            for leg in range(4):
                if not stance[leg]:
                    forces[k, leg] = 0.0
                elif forces[k, leg, 2] <= 0.0 and ns:
                    forces[k, leg] = (0.0, 0.0, weight / ns)
        return MpcSolution(
            forces,
            t,
            self.config.dt_s,
            False,
            True,
            status,
            iterations,
            build_ms,
            solve_ms,
            None,
            self.backend.name,
        )

    def plan(self, request: PlannerRequest) -> MpcSolution:
        """Build and solve the MPC for ``request``; on failure reuse the previous plan."""
        t0 = time.perf_counter()
        prob = self.problem(request)
        qp = build_qp(prob, self.config, self.params)
        build_ms = 1e3 * (time.perf_counter() - t0)
        t = request.state.t
        warm = self._warm(qp, t)
        forces, found, status, iters, solve_ms = solve(qp, self.backend, warm)
        if not found and warm is not None:  # a poor warm start can mislead: retry cold once
            forces, found, status, it2, ms2 = solve(qp, self.backend, None)
            iters += it2
            solve_ms += ms2
        self.solves += 1
        if not found or not np.all(np.isfinite(forces)):
            self.failures += 1
            sol = self._fallback(t, prob.contacts, status, build_ms, solve_ms, iters)
        else:
            x = qp.gather(forces)
            sol = MpcSolution(
                forces,
                t,
                self.config.dt_s,
                True,
                False,
                status,
                iters,
                build_ms,
                solve_ms,
                qp.predict(x),
                self.backend.name,
            )
        self._last = sol
        return sol


__all__ = ["ConvexMpc", "MpcSolution", "solve"]
