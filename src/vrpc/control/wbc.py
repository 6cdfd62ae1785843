"""Whole-body control: one QP per control step over joint accelerations, contact forces, torques.

From the body's own rigid-body model (a MuJoCo ``MjModel`` of the robot alone: mass matrix
``M(q)``, bias forces ``h(q, q̇)`` = Coriolis, centrifugal and gravity less the passive joint
forces, foot-point Jacobians ``J_i`` and their time derivatives ``J̇_i``),
:class:`WholeBodyController` solves, with ``z = (q̈ ∈ R¹⁸, f ∈ R¹², τ ∈ R¹²)``,

    minimise   Σ_tasks w_t ‖A_t z − b_t‖² + w_q ‖q̈‖² + w_τ ‖τ‖²
    subject to M q̈ + h = Sᵀ τ + Σ_i J_iᵀ f_i        (floating-base dynamics, 18 rows)
               J_i q̈ + J̇_i q̇ = −k_c J_i q̇          (stance foot i stays put)
               f_i = 0                              (swing foot i)
               |f_x|, |f_y| ≤ μ f_z,  f_min ≤ f_z ≤ f_max   (stance friction pyramid)
               |τ| ≤ τ_max                          (motor limits)

with the tasks (weights in :class:`WbcConfig`, all accelerations in the world frame):

* trunk linear acceleration ``q̈_{0:3} = Σf_mpc/m + g + k_p (z_ref − z) e_z − k_d v_z e_z``
  (the MPC's acceleration, plus height feedback);
* trunk angular acceleration ``R q̈_{3:6} = I_w⁻¹ Σ r_i × f_mpc,i + k_p e_R + k_d (ω_ref − ω)``
  (the MPC's, plus roll/pitch feedback and yaw-rate feedback);
* swing foot ``J_i q̈ + J̇_i q̇ = a_des + k_p (p_des − p) + k_d (v_des − v)``;
* contact forces ``f_i ≈ f_mpc,i``.

The output is the QP's torque as feed-forward plus a joint PD, as the V-RPC paper does:
``τ = τ* + K_p (q_des − q) + K_d (q̇_des − q̇)`` with ``q̇_des = q̇ + q̈* Δt``,
``q_des = q + q̇ Δt + ½ q̈* Δt²`` on stance legs and the swing target's inverse kinematics on swing
legs. MuJoCo's free joint is ``qpos = (p, quat)``, ``qvel = (v_world, ω_body)``; ``q̈_{0:3}`` is
the trunk origin's world acceleration and ``R q̈_{3:6}`` its world angular acceleration.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from vrpc.control.legs import RobotParams
from vrpc.control.mpc.backends import DenseProblem, OsqpBackend
from vrpc.control.mpc.polish import polish_proxsuite
from vrpc.control.planner import RobotState
from vrpc.errors import ControlError, DependencyNotInstalled

FArray = NDArray[np.float64]
GRAVITY = 9.81
NV = 18
NZ = NV + 12 + 12


@dataclass(frozen=True)
class WbcConfig:
    """Weights, gains and limits of the whole-body QP.

    Attributes:
        w_trunk_lin: Weight of the trunk linear-acceleration task [1/(m/s²)²].
        w_trunk_ang: Weight of the trunk angular-acceleration task [1/(rad/s²)²].
        w_swing: Weight of each swing foot's acceleration task [1/(m/s²)²].
        w_force: Weight of the force-tracking task [1/N²].
        w_qdd: Regularisation of the joint accelerations.
        w_tau: Regularisation of the torques [1/(N·m)²].
        kp_height: Trunk height feedback [1/s²].
        kd_height: Trunk vertical velocity feedback [1/s].
        kp_tilt: Roll and pitch feedback [1/s²].
        kd_rate: Angular-rate feedback [1/s].
        kp_swing: Swing-foot position feedback [1/s²].
        kd_swing: Swing-foot velocity feedback [1/s].
        k_contact: Damping of a stance foot's residual velocity [1/s].
        w_contact_soft: Weight of the stance feet's acceleration when the problem with them as
            equalities is infeasible (then solved again with them as a task) [1/(m/s²)²].
        mu: Friction coefficient of the pyramid.
        fz_min_n: Smallest normal force of a stance foot [N].
        fz_max_n: Largest normal force of a stance foot [N].
        kp_stance: Joint stiffness of stance legs about the integrated target [N·m/rad].
        kd_stance: Joint damping of stance legs [N·m·s/rad].
        kp_swing_joint: Joint stiffness of swing legs about the target's inverse kinematics.
        kd_swing_joint: Joint damping of swing legs [N·m·s/rad].
        early_contact_progress: Swing progress after which a swing foot that touches is held
            as a stance foot (:func:`consistent_contacts`).
        polish: Polish the QP's answer on its active set (:func:`~vrpc.control.mpc.polish.
            polish`): exact, and the same in every process.
    """

    w_trunk_lin: float = 20.0
    w_trunk_ang: float = 20.0
    w_swing: float = 20.0
    w_force: float = 1e-3
    w_qdd: float = 1e-4
    w_tau: float = 1e-5
    kp_height: float = 60.0
    kd_height: float = 8.0
    kp_tilt: float = 80.0
    kd_rate: float = 8.0
    kp_swing: float = 500.0
    kd_swing: float = 30.0
    k_contact: float = 10.0
    w_contact_soft: float = 1e3
    mu: float = 0.6
    fz_min_n: float = 2.0
    fz_max_n: float = 160.0
    kp_stance: float = 0.0
    kd_stance: float = 1.0
    kp_swing_joint: float = 30.0
    kd_swing_joint: float = 1.0
    early_contact_progress: float = 0.5
    polish: bool = True


def consistent_contacts(
    planned: NDArray[np.bool_],
    measured: NDArray[np.bool_],
    progress: FArray,
    early_progress: float = 0.5,
) -> NDArray[np.bool_]:
    """The feet the whole-body QP holds in stance: the planned ones and the early touchdowns.

    A swing foot that touches after ``early_progress`` of its swing (a step higher than
    planned, a riser's edge) is held as a stance foot, so that the swing task does not drag it
    on and bounce it off (pulling it up is what unloaded the hind feet on the stairs). A foot
    planned in stance that does not touch yet stays held: its stance torques push it toward the
    ground faster than a swing task moving it down (measured on the stairs: moving it down at
    0.2 or 0.5 m/s, with no force planned there, fell more often).

    Args:
        planned: Scheduled stance of each leg (4,).
        measured: Measured foot contact (4,).
        progress: Each leg's progress through its current segment, in [0, 1] (4,).
        early_progress: Swing progress after which a touching swing foot counts as stance.
    """
    planned = np.asarray(planned, dtype=bool)
    measured = np.asarray(measured, dtype=bool)
    early = ~planned & measured & (np.asarray(progress, dtype=float) >= early_progress)
    return planned | early


@dataclass(frozen=True, eq=False)
class WbcReference:
    """What the whole-body QP tracks at one instant.

    Attributes:
        contact: Stance legs the QP holds and pushes with (4,): the scheduled ones, or those of
            :func:`consistent_contacts`.
        forces: The planner's forces on the robot at each foot, world (4, 3) [N]; the trunk
            tasks track their sum and moment, also where a foot is not held in stance.
        foot_pos: Desired foot-centre positions, world (4, 3) [m] (used for swing legs).
        foot_vel: Desired foot-centre velocities (4, 3) [m/s].
        foot_acc: Desired foot-centre accelerations (4, 3) [m/s²].
        height_m: Desired trunk-origin height in the world [m].
        roll: Desired roll [rad].
        pitch: Desired pitch [rad].
        omega: Desired angular velocity, world (3,) [rad/s].
    """

    contact: NDArray[np.bool_]
    forces: FArray
    foot_pos: FArray
    foot_vel: FArray
    foot_acc: FArray
    height_m: float
    roll: float
    pitch: float
    omega: FArray


@dataclass(frozen=True, eq=False)
class WbcSolution:
    """One whole-body QP solution.

    Attributes:
        qdd: Generalised accelerations (18,) (MuJoCo's ``qacc`` layout).
        forces: Contact forces on the robot, world (4, 3) [N].
        tau_ff: Feed-forward joint torques (12,) [N·m], controller order.
        tau: Feed-forward plus joint PD, clipped to the limits (12,) [N·m].
        found: The QP solver reported a solution.
        solve_ms: Model evaluation, QP set-up and solve [ms].
    """

    qdd: FArray
    forces: FArray
    tau_ff: FArray
    tau: FArray
    found: bool
    solve_ms: float


def _cross(a: FArray, b: FArray) -> FArray:
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def _rot_to_quat(r: FArray) -> FArray:
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(r).reshape(9))
    return q


class WholeBodyController:
    """The weighted whole-body QP (see the module docstring), solved with proxsuite.

    Args:
        model: A MuJoCo model of the robot alone (free-jointed trunk, no world geometry needed).
        params: The controller's robot numbers (legs, torque limits).
        joint_names: The 12 actuated joints in controller order.
        foot_bodies: The four foot bodies in controller order (``LF, LH, RH, RF``).
        config: Weights, gains and limits.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        params: RobotParams,
        joint_names: Sequence[str],
        foot_bodies: Sequence[str],
        config: WbcConfig | None = None,
    ) -> None:
        try:
            import proxsuite
        except ImportError as exc:  # pragma: no cover - proxsuite is a core dependency
            raise DependencyNotInstalled("the whole-body controller", "proxsuite") from exc
        if model.nv != NV:
            raise ControlError(
                f"whole-body model must have {NV} DoF (free base + 12), not {model.nv}"
            )
        self._px: Any = proxsuite.proxqp
        self.model = model
        self.data = mujoco.MjData(model)
        self.params = params
        self.config = config or WbcConfig()
        joints = [model.joint(n) for n in joint_names]
        self._jq = np.array([int(j.qposadr[0]) for j in joints])
        self._jv = np.array([int(j.dofadr[0]) for j in joints])
        self._feet = [int(model.body(n).id) for n in foot_bodies]
        self._radius = params.legs.foot_radius_m
        self._tau_max = np.tile(np.asarray(params.legs.torque_limit, dtype=float), 4)
        self._mass = float(params.mass_kg)
        self._inertia = params.inertia_matrix()
        self._sel = np.zeros((12, NV))  # S: τ enters the joint rows
        self._sel[np.arange(12), self._jv] = 1.0
        self._qp: Any = None
        self._warm: FArray | None = None
        self.solve_times_ms: list[float] = []
        self.failures = 0
        self.softened = 0
        self.polished = 0
        """Solves whose answer was polished (:mod:`vrpc.control.mpc.polish`)."""
        self.fallbacks = 0  # solves whose answer is OSQP's: solved, polishing refused
        self._fallback = OsqpBackend(eps=1e-6, max_iter=4000)
        mu = self.config.mu
        self._cone = np.array(
            [[1.0, 0.0, -mu], [-1.0, 0.0, -mu], [0.0, 1.0, -mu], [0.0, -1.0, -mu], [0.0, 0.0, 1.0]]
        )
        self._jacp = np.zeros((3, NV))
        self._jacd = np.zeros((3, NV))
        self._m = np.zeros((NV, NV))
        self._c_in = np.zeros((20 + 12, NZ))
        for i in range(4):
            self._c_in[5 * i : 5 * i + 5, NV + 3 * i : NV + 3 * i + 3] = self._cone
        self._c_in[20:, NV + 12 :] = np.eye(12)
        self._lo = np.zeros(32)
        self._hi = np.zeros(32)
        self._lo[20:] = -self._tau_max
        self._hi[20:] = self._tau_max
        self._lo_stance = np.array([-1e9] * 4 + [self.config.fz_min_n])
        self._hi_stance = np.array([0.0] * 4 + [self.config.fz_max_n])
        self._dq = np.arange(NV)
        self._dt = np.arange(NV + 12, NZ)

    def held(
        self, planned: NDArray[np.bool_], measured: NDArray[np.bool_], progress: FArray
    ) -> NDArray[np.bool_]:
        """The stance feet to hold: :func:`consistent_contacts` with this config's threshold."""
        return consistent_contacts(planned, measured, progress, self.config.early_contact_progress)

    # ------------------------------------------------------------------ model
    def load_state(self, st: RobotState) -> None:
        """Put ``st`` into the controller's own model and evaluate positions and velocities."""
        d = self.data
        d.qpos[0:3] = st.base_pos
        d.qpos[3:7] = _rot_to_quat(st.base_rot)
        d.qpos[self._jq] = st.q
        d.qvel[0:3] = st.base_vel
        d.qvel[3:6] = st.base_rot.T @ st.base_omega
        d.qvel[self._jv] = st.qd
        mujoco.mj_fwdPosition(self.model, d)
        mujoco.mj_fwdVelocity(self.model, d)

    def foot_point(self, leg: int, contact_point: bool) -> FArray:
        """World position of a foot's centre, or of its lowest point when ``contact_point``."""
        p = np.array(self.data.xpos[self._feet[leg]])
        if contact_point:
            p[2] -= self._radius
        return p

    def foot_jacobians(self, leg: int, contact_point: bool) -> tuple[FArray, FArray]:
        """``(J, J̇)`` (3 × 18 each) of a foot point fixed to the foot body."""
        pt = self.foot_point(leg, contact_point)
        body = self._feet[leg]
        mujoco.mj_jac(self.model, self.data, self._jacp, None, pt, body)
        mujoco.mj_jacDot(self.model, self.data, self._jacd, None, pt, body)
        return self._jacp.copy(), self._jacd.copy()

    def dynamics(self) -> tuple[FArray, FArray]:
        """``(M, h)`` of the loaded state: mass matrix and bias less passive forces."""
        mujoco.mj_fullM(self.model, self._m, self.data.qM)
        h = np.array(self.data.qfrc_bias) - np.array(self.data.qfrc_passive)
        return self._m.copy(), h

    # ------------------------------------------------------------------ QP
    def build(
        self, st: RobotState, ref: WbcReference, soft_contacts: bool = False
    ) -> tuple[FArray, FArray, FArray, FArray, FArray, FArray, FArray]:
        """The QP ``(H, g, A, b, C, l, u)`` for state ``st`` and reference ``ref``.

        Each task ``‖A_t z − b_t‖²`` adds ``2 w A_tᵀ A_t`` to ``H`` and ``−2 w A_tᵀ b_t`` to ``g``.
        With ``soft_contacts`` the stance feet's acceleration rows become a task of weight
        ``w_contact_soft`` instead of equalities (used when the hard problem is infeasible).
        """
        cfg = self.config
        self.load_state(st)
        m_mat, h = self.dynamics()
        qv = np.array(self.data.qvel)
        r = st.base_rot
        hess = np.zeros((NZ, NZ))
        grad = np.zeros(NZ)
        # equality: dynamics, stance feet fixed, swing forces zero
        a_eq = np.zeros((NV + 12, NZ))
        b_eq = np.zeros(NV + 12)
        a_eq[:NV, :NV] = m_mat
        a_eq[:NV, NV + 12 :] = -self._sel.T
        b_eq[:NV] = -h
        c_in = self._c_in
        lo, hi = self._lo, self._hi
        com = st.com(np.asarray(self.params.com_offset_m, dtype=float))
        torque = np.zeros(3)
        f_sum = np.zeros(3)
        for i in range(4):
            fcols = slice(NV + 3 * i, NV + 3 * i + 3)
            rows = slice(NV + 3 * i, NV + 3 * i + 3)
            cone = slice(5 * i, 5 * i + 5)
            if ref.contact[i]:
                jc, jcd = self.foot_jacobians(i, contact_point=True)
                a_eq[:NV, fcols] = -jc.T
                acc_c = -jcd @ qv - cfg.k_contact * (jc @ qv)
                if soft_contacts:
                    hess[:NV, :NV] += 2.0 * cfg.w_contact_soft * (jc.T @ jc)
                    grad[:NV] -= 2.0 * cfg.w_contact_soft * (jc.T @ acc_c)
                else:
                    a_eq[rows, :NV] = jc
                    b_eq[rows] = acc_c
                lo[cone] = self._lo_stance
                hi[cone] = self._hi_stance
                hess[fcols, fcols] += 2.0 * cfg.w_force * np.eye(3)
                grad[fcols] -= 2.0 * cfg.w_force * ref.forces[i]
            else:
                a_eq[rows, fcols] = np.eye(3)
                lo[cone] = -1e9
                hi[cone] = 1e9
                js, jsd = self.foot_jacobians(i, contact_point=False)
                p = self.foot_point(i, contact_point=False)
                acc = (
                    ref.foot_acc[i]
                    + cfg.kp_swing * (ref.foot_pos[i] - p)
                    + cfg.kd_swing * (ref.foot_vel[i] - js @ qv)
                )
                hess[:NV, :NV] += 2.0 * cfg.w_swing * (js.T @ js)
                grad[:NV] -= 2.0 * cfg.w_swing * (js.T @ (acc - jsd @ qv))
        # the plan's net force and moment, over every foot it gave a force to: a foot the
        # caller does not hold in stance leaves its planned share to the feet that are held
        for i in range(4):
            f = ref.forces[i]
            if np.any(f != 0.0):
                f_sum += f
                torque += _cross(self.foot_point(i, True) - com, f)
        # trunk linear acceleration: the plan's, plus height feedback
        a_lin = f_sum / self._mass
        a_lin[2] += (
            -GRAVITY
            + cfg.kp_height * (ref.height_m - float(st.base_pos[2]))
            - cfg.kd_height * float(st.base_vel[2])
        )
        hess[0:3, 0:3] += 2.0 * cfg.w_trunk_lin * np.eye(3)
        grad[0:3] -= 2.0 * cfg.w_trunk_lin * a_lin
        # trunk angular acceleration: the plan's, plus roll/pitch and rate feedback
        iw = r @ self._inertia @ r.T
        alpha = np.linalg.solve(iw, torque)
        rpy = st.rpy()
        cy, sy = math.cos(float(rpy[2])), math.sin(float(rpy[2]))
        e_roll, e_pitch = ref.roll - float(rpy[0]), ref.pitch - float(rpy[1])
        e_rot = np.array([cy * e_roll - sy * e_pitch, sy * e_roll + cy * e_pitch, 0.0])
        alpha = alpha + cfg.kp_tilt * e_rot + cfg.kd_rate * (ref.omega - st.base_omega)
        # R q̈_{3:6} = α, and RᵀR = I
        hess[3:6, 3:6] += 2.0 * cfg.w_trunk_ang * np.eye(3)
        grad[3:6] -= 2.0 * cfg.w_trunk_ang * (r.T @ alpha)
        hess[self._dq, self._dq] += 2.0 * cfg.w_qdd
        hess[self._dt, self._dt] += 2.0 * cfg.w_tau
        return hess, grad, a_eq, b_eq, c_in, lo.copy(), hi.copy()

    def solve(self, st: RobotState, ref: WbcReference, dt_s: float = 0.002) -> WbcSolution:
        """Solve the QP for ``st`` and ``ref`` and form the joint torques (module docstring)."""
        t0 = time.perf_counter()
        hess, grad, a_eq, b_eq, c_in, lo, hi = self.build(st, ref)
        px = self._px
        qp = self._qp
        if qp is None:
            qp = px.dense.QP(NZ, a_eq.shape[0], c_in.shape[0])
            qp.settings.eps_abs = 1e-6
            qp.settings.eps_rel = 0.0
            qp.settings.max_iter = 200
            qp.settings.verbose = False
            self._qp = qp
        if self._warm is None:  # (re)start: a fresh set-up and preconditioner
            qp.settings.initial_guess = px.InitialGuess.NO_INITIAL_GUESS
            qp.init(hess, grad, a_eq, b_eq, c_in, lo, hi)
        else:  # warm start from the previous step's primal and dual solution
            qp.settings.initial_guess = px.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
            qp.update(hess, grad, a_eq, b_eq, c_in, lo, hi)
        qp.solve()
        problem = (hess, grad, a_eq, b_eq, c_in, lo, hi)
        z, found = self._answer(problem)
        if not found and self._warm is not None:  # a warm start can fail where a cold one
            qp.settings.initial_guess = px.InitialGuess.NO_INITIAL_GUESS  # does (a contact
            qp.init(*problem)  # switch): the same problem once more from scratch
            qp.solve()
            z, found = self._answer(problem)
        if not found:  # infeasible with the stance feet held exactly: hold them as a task
            problem = self.build(st, ref, soft_contacts=True)
            qp.settings.initial_guess = px.InitialGuess.NO_INITIAL_GUESS
            qp.init(*problem)
            qp.solve()
            z, found = self._answer(problem)
            self.softened += 1
        if not found or not np.all(np.isfinite(z)):
            self.failures += 1
            self._warm = None
            z = np.zeros(NZ)
        else:
            self._warm = z
        qdd = z[:NV]
        forces = z[NV : NV + 12].reshape(4, 3)
        tau_ff = z[NV + 12 :] if found else np.zeros(12)
        tau = tau_ff + self._joint_pd(st, ref, qdd, dt_s)
        tau = np.clip(tau, -self._tau_max, self._tau_max)
        ms = 1e3 * (time.perf_counter() - t0)
        self.solve_times_ms.append(ms)
        return WbcSolution(qdd, forces, tau_ff, tau, bool(found), ms)

    def _answer(self, problem: tuple[FArray, ...]) -> tuple[FArray, bool]:
        """The solved QP's answer, polished (exact, the same in every process); solved or not."""
        if not self.config.polish:
            x = np.array(self._qp.results.x, dtype=float)
            return x, self._qp.results.info.status == self._px.QPSolverOutput.PROXQP_SOLVED
        hess, grad, a_eq, b_eq, c_in, lo, hi = problem
        z, solved, polished = polish_proxsuite(self._qp, self._px, hess, grad, c_in, lo, hi,
                                               a_eq, b_eq, 1e-5)
        self.polished += polished
        if solved and not polished:  # proxsuite's last digits differ from process to process:
            self.fallbacks += 1  # OSQP's answer, from the last step's (reproducible) one
            res = self._fallback.solve(DenseProblem.with_equalities(*problem), self._warm)
            return res.x, res.found
        return z, solved

    def _joint_pd(self, st: RobotState, ref: WbcReference, qdd: FArray, dt: float) -> FArray:
        cfg = self.config
        lg = self.params.legs
        tau = np.zeros(12)
        qdd_j = qdd[self._jv]
        for i in range(4):
            sl = slice(3 * i, 3 * i + 3)
            q, qd = st.q[sl], st.qd[sl]
            if ref.contact[i]:
                qd_des = qd + qdd_j[sl] * dt
                q_des = q + qd * dt + 0.5 * qdd_j[sl] * dt * dt
                tau[sl] = cfg.kp_stance * (q_des - q) + cfg.kd_stance * (qd_des - qd)
                continue
            r = st.base_rot
            p_body = r.T @ (ref.foot_pos[i] - st.base_pos)
            try:
                q_des = lg.inverse_kinematics(p_body, i)
            except ControlError:
                q_des = q
            rel = ref.foot_pos[i] - st.base_pos
            v_rel = r.T @ (ref.foot_vel[i] - st.base_vel - _cross(st.base_omega, rel))
            jj = lg.jacobian(q, i)
            qd_des = np.linalg.solve(jj.T @ jj + 1e-4 * np.eye(3), jj.T @ v_rel)
            tau[sl] = cfg.kp_swing_joint * (q_des - q) + cfg.kd_swing_joint * (qd_des - qd)
        return tau


__all__ = [
    "WbcConfig",
    "WbcReference",
    "WbcSolution",
    "WholeBodyController",
    "consistent_contacts",
]
