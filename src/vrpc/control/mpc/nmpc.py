"""The paper's nonlinear MPC (eq. 1) on the centroidal model, by SQP with real-time iteration.

Problem (V-RPC eq. 1a–1e) over ``N`` steps of ``Δt`` with the model of
:mod:`vrpc.control.mpc.centroidal` (``x ∈ R²⁴``, ``u = (f_c, v_j) ∈ R²⁴``):

    min  Σ_k ‖x_{k+1} − x_ref,k+1‖²_Q + ‖u_k − u_ref,k‖²_R         (1a, the last state × w_N)
    s.t. x_0 = x̂ (the estimator's state)                               (1b)
         x_{k+1} = F(x_k, u_k)  (symplectic Euler of the dynamics)     (1c)
         v_foot,i(x_k, u_k) = 0 for a stance foot,
         v_foot,i,z(x_k, u_k) = v_z,ref for a swing foot, f_i = 0      (1d)
         f_i in the friction pyramid, f_min ≤ f_z ≤ f_max (stance)     (1e)

**Real-time iteration** (Diehl et al., 2005): each call linearises once around the previous
solution shifted to the present (``(x̄, ū)``, the warm start), with the exact Jacobians CasADi
computes, and solves one QP in the deltas through a :class:`~vrpc.control.mpc.backends.QpBackend`;
the first call iterates a few times. The QP is made small before it is posed: at each node the
equalities (1d) are solved for the joint velocities, ``δv = −G_v⁺ (G_x δx + r) + Z w``
(``Z`` a basis of ``G_v``'s null space), swing forces are fixed at zero, so the free variables are
the stance forces and ``w`` (``n_stance + 8`` per node); the dynamics are then condensed,
``δx_k = Γ_k W + c_k``, leaving a dense QP in ``W`` with the friction rows only.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vrpc.control.gait import Gait
from vrpc.control.legs import RobotParams
from vrpc.control.mpc.backends import QpBackend, make_backend
from vrpc.control.mpc.centroidal import (
    NU,
    NX,
    CentroidalModel,
    CompileMode,
    ModelKind,
    RigidBodyTree,
)
from vrpc.control.mpc.rti import CondensedQp, FrictionBounds, RtiWeights, Trajectory, condense
from vrpc.control.planner import PlannerRequest
from vrpc.errors import ControlError

FArray = NDArray[np.float64]
GRAVITY = 9.81


@dataclass(frozen=True)
class NmpcConfig:
    """NMPC settings.

    Attributes:
        horizon: Number of steps N.
        dt_s: Step Δt [s].
        model: ``"centroidal"`` (full centroidal dynamics) or ``"srbd"``.
        mu: Friction coefficient.
        fz_min_n: Smallest normal force of a stance foot [N].
        fz_max_n: Largest normal force of a stance foot [N].
        w_com_vel: Weights of the CoM velocity error (x, y, z) [1/(m/s)²].
        w_ang_mom: Weights of the angular momentum per mass error [1/(m²/s)²].
        w_pos: Weights of the trunk position error [1/m²].
        w_rpy: Weights of the roll, pitch, yaw error [1/rad²].
        w_joint: Weight of the joint angles' distance from the standing pose [1/rad²].
        w_force: Weight of the forces' distance from an even share of the weight [1/N²].
        w_joint_vel: Weight of the joint velocities [1/(rad/s)²].
        w_swing_joint_vel: Weight of a swing leg's joint velocities about those that carry its
            foot to the foothold the request plans, by touchdown [1/(rad/s)²].
        w_terminal: Multiplier of the state weights at the last node.
        first_iterations: SQP iterations of the first solve (later ones do one).
        compile: How the derivative code runs (see :class:`CentroidalModel`).
    """

    horizon: int = 10
    dt_s: float = 0.03
    model: ModelKind = "centroidal"
    mu: float = 0.6
    fz_min_n: float = 2.0
    fz_max_n: float = 160.0
    w_com_vel: tuple[float, float, float] = (6.0, 6.0, 4.0)
    w_ang_mom: tuple[float, float, float] = (2000.0, 2000.0, 400.0)
    w_pos: tuple[float, float, float] = (2.0, 2.0, 80.0)
    w_rpy: tuple[float, float, float] = (60.0, 60.0, 10.0)
    w_joint: float = 0.05
    w_force: float = 1e-4
    w_joint_vel: float = 1e-3
    w_swing_joint_vel: float = 0.02
    w_terminal: float = 3.0
    first_iterations: int = 3
    compile: CompileMode = "auto"

    def __post_init__(self) -> None:
        if self.horizon < 1 or self.dt_s <= 0.0:
            raise ControlError("NMPC horizon and step must be positive")


@dataclass(frozen=True, eq=False)
class NmpcSolution:
    """One NMPC plan.

    Attributes:
        forces: Forces on the robot per step and leg, world frame, (N, 4, 3) [N].
        t0: Time of the first step [s].
        dt_s: Step length [s].
        states: Planned states x_0…x_N, (N + 1, 24).
        inputs: Planned inputs u_0…u_{N−1}, (N, 24).
        found: Every QP of this call was solved.
        fallback: The previous plan, reused because the solve failed.
        status: The last QP's status.
        iterations: SQP iterations of this call.
        build_ms: Linearisation, projection and condensing time [ms].
        solve_ms: QP solver time [ms].
        qp_size: Variables and constraint rows of the last QP.
    """

    forces: FArray
    t0: float
    dt_s: float
    states: FArray
    inputs: FArray
    found: bool
    fallback: bool
    status: str
    iterations: int
    build_ms: float
    solve_ms: float
    qp_size: tuple[int, int] = (0, 0)

    @property
    def total_ms(self) -> float:
        """Build plus solve time [ms]."""
        return self.build_ms + self.solve_ms

    @property
    def joint_velocities(self) -> FArray:
        """The first step's joint velocities (12,) [rad/s]."""
        return np.asarray(self.inputs[0, 12:24], dtype=float)


class CentroidalNmpc:
    """The centroidal NMPC as a :class:`~vrpc.control.planner.ContactForcePlanner`.

    Args:
        params: Robot numbers (mass, CoM offset, standing pose).
        tree: The body's rigid-body tree (:func:`~vrpc.control.mpc.centroidal.tree_from_mujoco`).
        config: Horizon, model, weights.
        backend: A QP backend name or object.
    """

    def __init__(
        self,
        params: RobotParams,
        tree: RigidBodyTree,
        config: NmpcConfig | None = None,
        backend: str | QpBackend = "proxsuite",
    ) -> None:
        self.params = params
        self.config = cfg = config or NmpcConfig()
        self.backend: QpBackend = make_backend(backend) if isinstance(backend, str) else backend
        self.q_nominal = np.tile(np.asarray(params.q_stand, dtype=float), 4)
        self.model = CentroidalModel(
            tree, cfg.dt_s, cfg.horizon, cfg.model, self.q_nominal, compile=cfg.compile
        )
        self.mass = tree.mass
        q = np.concatenate([cfg.w_com_vel, cfg.w_ang_mom, cfg.w_pos, cfg.w_rpy, [cfg.w_joint] * 12])
        self._q = np.tile(q, cfg.horizon)
        self._q[-NX:] *= cfg.w_terminal
        r = np.concatenate([[cfg.w_force] * 12, [cfg.w_joint_vel] * 12])
        self._r = np.tile(r, cfg.horizon)
        self._traj: Trajectory | None = None
        self._last: NmpcSolution | None = None
        self._t_touchdown = np.zeros((cfg.horizon, 4))
        self._footholds = np.zeros((cfg.horizon, 4, 3))
        self.failures = 0
        self.solves = 0
        x_nom = np.zeros(NX)
        x_nom[12:] = self.q_nominal
        _, ic = self.model.com_fn(x_nom)
        self._izz = float(np.asarray(ic)[2, 2])

    @property
    def horizon(self) -> int:
        """Number of steps N."""
        return self.config.horizon

    @property
    def step_s(self) -> float:
        """Step Δt [s]."""
        return self.config.dt_s

    @property
    def last(self) -> NmpcSolution | None:
        """The latest plan."""
        return self._last

    # ------------------------------------------------------------------ problem data
    def initial_state(self, req: PlannerRequest, yaw_near: float | None = None) -> FArray:
        """The model state of the request's measured state (1b); yaw unwrapped near ``yaw_near``."""
        st = req.state
        x = np.zeros(NX)
        rpy = st.rpy()
        if yaw_near is not None:
            rpy[2] = yaw_near + math.remainder(float(rpy[2]) - yaw_near, 2.0 * math.pi)
        x[6:9] = st.base_pos
        x[9:12] = rpy
        x[12:24] = st.q
        x[0:6] = self.model.momentum(x, st.qd, st.base_vel, st.base_omega)
        return x

    def _schedule(self, req: PlannerRequest) -> NDArray[np.bool_]:
        n, dt = self.config.horizon, self.config.dt_s
        out = np.zeros((n, 4), dtype=bool)
        for k in range(n):
            j = min(int((k + 0.5) * dt / req.dt_s), req.contacts.shape[0] - 1)
            out[k] = req.contacts[j]
        return out

    def references(
        self, req: PlannerRequest, x0: FArray, contacts: NDArray[np.bool_]
    ) -> tuple[FArray, FArray, FArray]:
        """``(x_ref (N, 24) for x_1…x_N, u_ref (N, 24), v_z,ref of swing feet (N, 4))``."""
        cfg = self.config
        n, dt = cfg.horizon, cfg.dt_s
        vx, vy, wz = req.command
        x_ref = np.zeros((n, NX))
        yaw = float(x0[11])
        pos = x0[6:9].copy()
        z_trunk = req.com_height_m - float(self.params.com_offset_m[2])
        for k in range(n):
            c, s = math.cos(yaw), math.sin(yaw)
            v_w = np.array([c * vx - s * vy, s * vx + c * vy, 0.0])
            pos = pos + v_w * dt
            yaw += wz * dt
            x_ref[k, 0:3] = v_w
            x_ref[k, 5] = self._izz * wz / self.mass
            x_ref[k, 6:9] = (pos[0], pos[1], z_trunk)
            x_ref[k, 9:12] = (0.0, req.pitch_ref, yaw)
            x_ref[k, 12:24] = self.q_nominal
        u_ref = np.zeros((n, NU))
        for k in range(n):
            ns = int(contacts[k].sum())
            for i in range(4):
                if contacts[k, i] and ns:
                    u_ref[k, 3 * i + 2] = self.mass * GRAVITY / ns
        vz = self._swing_vz(req, contacts)
        return x_ref, u_ref, vz

    def _swing_velocity(
        self, feet: FArray, vz_ref: FArray, contacts: NDArray[np.bool_]
    ) -> FArray:
        """Velocity targets (N, 4, 3) of swinging feet: toward the foothold, the apex profile in z.

        A swinging foot at node ``k`` heads for its foothold at the speed that reaches it at
        touchdown, ``(p_td − p_k) / (t_td − t_k)``, from where the linearisation point has it.
        """
        n, dt = contacts.shape[0], self.config.dt_s
        out = np.zeros((n, 4, 3))
        for i in range(4):
            for k in range(n):
                if contacts[k, i]:
                    continue
                left = max(float(self._t_touchdown[k, i]), dt)
                out[k, i, 0:2] = (self._footholds[k, i, 0:2] - feet[k, i, 0:2]) / left
                out[k, i, 2] = vz_ref[k, i]
        return out

    def _swing_vz(self, req: PlannerRequest, contacts: NDArray[np.bool_]) -> FArray:
        """Vertical foot speed of swinging feet: a parabola of the gait's apex, plus the step."""
        n, dt = contacts.shape[0], self.config.dt_s
        gait: Gait = req.gait
        t_sw = gait.swing_s
        h = gait.swing_height_m
        out = np.zeros((n, 4))
        self._t_touchdown = np.zeros((n, 4))
        self._footholds = np.zeros((n, 4, 3))
        for i in range(4):
            col = contacts[:, i]
            for k in range(n):
                if col[k]:
                    continue
                t = (k + 0.5) * dt
                lo = k
                while lo >= 0 and not col[lo]:
                    lo -= 1
                td = k
                while td < n and not col[td]:
                    td += 1
                if lo >= 0:
                    s = (t - (lo + 1) * dt) / t_sw
                elif td < n:
                    s = 1.0 - (td * dt - t) / t_sw
                else:
                    s = 0.5
                s = min(max(s, 0.0), 1.0)
                dz = float(req.feet[-1, i, 2] - req.feet[0, i, 2]) if lo >= 0 else 0.0
                out[k, i] = (dz + 4.0 * h * (1.0 - 2.0 * s)) / t_sw
                self._t_touchdown[k, i] = (td * dt - t) if td < n else (1.0 - s) * t_sw
                j = min(int((k + 0.5) * dt / req.dt_s), req.feet.shape[0] - 1)
                self._footholds[k, i] = req.feet[-1 if td >= n else j, i]
        return out

    # ------------------------------------------------------------------ warm start
    def _initial_guess(
        self, x0: FArray, u_ref: FArray, contacts: NDArray[np.bool_]
    ) -> Trajectory:
        n = self.config.horizon
        x = np.tile(x0, (n + 1, 1))
        return Trajectory(0.0, x, u_ref.copy(), contacts.copy())

    def _shifted(
        self, t: float, x0: FArray, u_ref: FArray, contacts: NDArray[np.bool_]
    ) -> Trajectory:
        prev = self._traj
        n, dt = self.config.horizon, self.config.dt_s
        if prev is None:
            return self._initial_guess(x0, u_ref, contacts)
        s = (t - prev.t0) / dt
        idx = np.clip(np.arange(n + 1) + s, 0.0, n)
        lo = np.floor(idx).astype(int)
        hi = np.minimum(lo + 1, n)
        a = (idx - lo)[:, None]
        x = (1.0 - a) * prev.x[lo] + a * prev.x[hi]
        iu = np.clip(np.arange(n) + s, 0.0, n - 1)
        ul = np.floor(iu).astype(int)
        uh = np.minimum(ul + 1, n - 1)
        b = (iu - ul)[:, None]
        u = (1.0 - b) * prev.u[ul] + b * prev.u[uh]
        # forces follow the new schedule: none in swing, a share of the weight at a new touchdown
        for k in range(n):
            for i in range(4):
                f = slice(3 * i, 3 * i + 3)
                if not contacts[k, i]:
                    u[k, f] = 0.0
                elif u[k, 3 * i + 2] < self.config.fz_min_n:
                    u[k, f] = u_ref[k, f]
        # keep the yaw continuous with the measured one
        x[:, 11] += x0[11] - x[0, 11]
        return Trajectory(t, x, u, contacts.copy())

    # ------------------------------------------------------------------ one SQP iteration
    def condense(
        self, traj: Trajectory, x_ref: FArray, u_ref: FArray, vz_ref: FArray
    ) -> CondensedQp:
        """Linearise at ``traj`` and build the projected, condensed QP (:mod:`.rti`)."""
        cfg = self.config
        n = cfg.horizon
        lin = self.model.linearise(traj.x[:n], traj.u)
        feet = self.model.last_feet.reshape(n, 4, 3)
        swing_v = self._swing_velocity(feet, vz_ref, traj.contacts)
        weights = RtiWeights(self._q, self._r, cfg.w_swing_joint_vel)
        bounds = FrictionBounds(cfg.mu, cfg.fz_min_n, cfg.fz_max_n)
        return condense(traj, lin, x_ref, u_ref, vz_ref, swing_v, weights, bounds)

    # ------------------------------------------------------------------ planner interface
    def plan(self, request: PlannerRequest) -> NmpcSolution:
        """One real-time iteration (several on the first call); falls back on a failed QP."""
        cfg = self.config
        n = cfg.horizon
        t_start = time.perf_counter()
        t = request.state.t
        contacts = self._schedule(request)
        prev_yaw = float(self._traj.x[0, 11]) if self._traj is not None else None
        x0 = self.initial_state(request, prev_yaw)
        x_ref, u_ref, vz = self.references(request, x0, contacts)
        first = self._traj is None
        traj = self._shifted(t, x0, u_ref, contacts)
        traj.x[0] = x0
        iters = cfg.first_iterations if first else 1
        solve_ms = 0.0
        found, status, size = True, "", (0, 0)
        done = 0
        while done < iters:
            qp = self.condense(traj, x_ref, u_ref, vz)
            res = self.backend.solve(qp, np.zeros(qp.n))
            solve_ms += res.solve_ms
            status, size = res.status, (qp.n, qp.m)
            done += 1
            if not res.found or not np.all(np.isfinite(res.x)):
                if not first:  # a stale linearisation point: start again from the measured state
                    first = True
                    traj = self._initial_guess(x0, u_ref, contacts)
                    iters = done + cfg.first_iterations
                    continue
                found = False
                break
            traj.x[1:] += (qp.gamma @ res.x + qp.c).reshape(n, NX)
            traj.u += (qp.psi @ res.x + qp.psi0).reshape(n, NU)
        self.solves += 1
        build_ms = 1e3 * (time.perf_counter() - t_start) - solve_ms
        if not found:
            self.failures += 1
            sol = self._fallback(t, contacts, status, build_ms, solve_ms, done)
        else:
            self._traj = traj
            forces = traj.u[:, :12].reshape(n, 4, 3).copy()
            sol = NmpcSolution(
                forces, t, cfg.dt_s, traj.x.copy(), traj.u.copy(), True, False, status, done,
                build_ms, solve_ms, size,
            )
        self._last = sol
        return sol

    def _fallback(
        self, t: float, contacts: NDArray[np.bool_], status: str, build_ms: float,
        solve_ms: float, iters: int,
    ) -> NmpcSolution:
        n = self.config.horizon
        forces = np.zeros((n, 4, 3))
        weight = self.mass * GRAVITY
        for k in range(n):
            ns = int(contacts[k].sum())
            for i in range(4):
                if contacts[k, i] and ns:
                    forces[k, i, 2] = weight / ns
        self._traj = None  # start afresh next time
        u = np.zeros((n, NU))
        u[:, :12] = forces.reshape(n, 12)
        x = np.zeros((n + 1, NX))
        return NmpcSolution(
            forces, t, self.config.dt_s, x, u, False, True, status, iters, build_ms, solve_ms
        )


__all__ = ["CentroidalNmpc", "NmpcConfig", "NmpcSolution"]
