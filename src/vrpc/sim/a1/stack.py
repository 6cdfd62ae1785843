"""The A1 with the paper's control stack: state estimator → MPC (convex or NMPC) → WBC → joints.

:class:`StackConfig` names the three choices (``planner``, ``wbc``, ``state``);
:class:`A1StackSim` is an :class:`~vrpc.sim.a1.robot.A1Sim` whose controller reads the
estimator's state (IMU, encoders, contact pads, with noise: :mod:`vrpc.sim.a1.sensors`) instead
of MuJoCo's, and whose torques come from the whole-body QP when it is on. The true state stays
with the referee: :meth:`A1StackSim.state` is still the truth (logs, referee), and
:meth:`A1StackSim.drift` compares the estimate with it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Literal

import mujoco
import numpy as np

from vrpc.control.estimate import EstimatorConfig, StateEstimator
from vrpc.control.legs import RobotParams
from vrpc.control.planner import ContactForcePlanner, RobotState
from vrpc.control.rotation import matrix_to_euler_zyx
from vrpc.control.wbc import WbcConfig, WholeBodyController
from vrpc.errors import ControlError
from vrpc.sim.a1.model import JOINT_NAMES, TRUNK, UNITREE_LEGS, a1_spec
from vrpc.sim.a1.robot import A1Sim
from vrpc.sim.a1.sensors import A1Sensors, SensorNoise

PlannerName = Literal["convex", "nmpc"]
StateSource = Literal["true", "estimated"]


@dataclass(frozen=True)
class StackConfig:
    """Which controller parts the A1 runs.

    Attributes:
        planner: ``"convex"`` (single-rigid-body convex MPC) or ``"nmpc"`` (the paper's centroidal
            nonlinear MPC).
        wbc: Torques from the whole-body QP (``True``) or from ``τ = −Jᵀ Rᵀ f`` and swing PD.
        state: ``"estimated"`` (IMU + leg odometry) or ``"true"`` (MuJoCo's state).
        noise: Sensor noise of the estimated state.
        estimator: Estimator settings.
        wbc_config: Whole-body QP settings.
        seed: Seed of the sensor noise.
        calibrate_s: Time the robot stands still at the start so that the estimator learns its
            gyro bias [s] (a real robot does this at boot).
    """

    planner: PlannerName = "convex"
    wbc: bool = False
    state: StateSource = "true"
    noise: SensorNoise = field(default_factory=SensorNoise)
    estimator: EstimatorConfig = field(default_factory=EstimatorConfig)
    wbc_config: WbcConfig = field(default_factory=WbcConfig)
    seed: int = 0
    calibrate_s: float = 1.5

    def __post_init__(self) -> None:
        if self.planner not in ("convex", "nmpc"):
            raise ControlError(f"unknown planner {self.planner!r}; known: convex, nmpc")
        if self.state not in ("true", "estimated"):
            raise ControlError(f"unknown state source {self.state!r}; known: estimated, true")


def make_planner(name: PlannerName, params: RobotParams, backend: str = "proxsuite") -> Any:
    """The contact-force planner called ``name`` for a robot with ``params``."""
    from vrpc.control.mpc.convex import ConvexMpc

    if name == "convex":
        return ConvexMpc(params, backend=backend)
    from vrpc.control.mpc.centroidal import tree_from_mujoco
    from vrpc.control.mpc.nmpc import CentroidalNmpc

    model = a1_spec().compile()
    feet = [f"{leg}_foot" for leg in UNITREE_LEGS]
    tree = tree_from_mujoco(model, TRUNK, JOINT_NAMES, feet)
    return CentroidalNmpc(params, tree, backend=backend)


def make_wbc(params: RobotParams, config: WbcConfig | None = None, mjcf: Any = None) -> Any:
    """A whole-body controller on the robot's own MJCF (compiled alone, without the world)."""
    model = a1_spec(mjcf).compile()
    return WholeBodyController(
        model, params, JOINT_NAMES, [f"{leg}_foot" for leg in UNITREE_LEGS], config
    )


class A1StackSim(A1Sim):
    """An :class:`A1Sim` with the stack of :class:`StackConfig` (see the module docstring).

    Args:
        stack: The controller parts.
        **kwargs: As for :class:`A1Sim` (``terrain``, ``gait``, ``start`` ...). A ``planner``
            given here overrides ``stack.planner``.
    """

    def __init__(self, stack: StackConfig | None = None, **kwargs: Any) -> None:
        self.stack = stack or StackConfig()
        planner: ContactForcePlanner | None = kwargs.pop("planner", None)
        super().__init__(**kwargs)
        self._equip(planner, kwargs.get("backend", "proxsuite"))

    def _equip(self, planner: ContactForcePlanner | None, backend: str) -> None:
        cfg = self.stack
        ctrl = self.controller
        if planner is not None:
            ctrl.planner = planner
        elif cfg.planner != "convex":
            ctrl.planner = make_planner(cfg.planner, self.params, backend)
        ctrl.wbc = make_wbc(self.params, cfg.wbc_config) if cfg.wbc else None
        self.sensors = A1Sensors(self.model, self.prefix, cfg.noise, seed=cfg.seed)
        self.estimator = StateEstimator(self.params, cfg.estimator, terrain=ctrl.terrain)
        mujoco.mj_forward(self.model, self.data)
        imu, legs = self.sensors.read(self.data)
        st = super().state()
        self.estimator.reset(self.time_s, st.base_pos, imu, legs)
        self._estimate: RobotState = self.estimator.state()
        self.estimate_log: list[tuple[float, float, float, float, float, float, float]] = []
        self._still_until = self.time_s + cfg.calibrate_s

    def controller_state(self) -> RobotState:
        """The state the controller acts on: the estimate, or the truth with ``state="true"``."""
        return self._estimate if self.stack.state == "estimated" else super().state()

    def _tick(self) -> None:
        true_st = super().state()
        st = self.controller_state()
        if self.time_s < self._still_until:  # calibrating: stand (joint PD on the stance pose)
            cfg = self.controller.config
            q_des = np.tile(np.asarray(self.params.q_stand), 4)
            tau = cfg.joint_kp * (q_des - st.q) - cfg.joint_kd * st.qd
            tau = tau + self.controller._stand_feedforward(st)
        else:
            tau = self.controller.compute(st).tau
        d = self.data
        for i in range(12):
            a = self._act[i]
            if a >= 0:
                d.ctrl[a] = tau[i]
            else:
                d.qfrc_applied[self._jv[i]] = tau[i]
        self._sync_events()
        if self.controller.needs_righting:
            self._right(true_st)
        if self.recording:
            self._record(true_st)
        t0 = time.perf_counter()
        mujoco.mj_step(self.model, d)
        self.physics_s += time.perf_counter() - t0
        self.steps_taken += 1
        imu, legs = self.sensors.read(d)
        self._estimate = self.estimator.update(self.time_s, imu, legs)
        est = self._estimate
        tr = super().state()
        self.estimate_log.append(
            (
                self.time_s,
                float(est.base_pos[0] - tr.base_pos[0]),
                float(est.base_pos[1] - tr.base_pos[1]),
                float(est.base_pos[2] - tr.base_pos[2]),
                _yaw(est.base_rot) - _yaw(tr.base_rot),
                float(tr.base_pos[0]),
                float(tr.base_pos[1]),
            )
        )

    def _record(self, st: RobotState) -> None:
        lg = self.log
        lg.t.append(st.t)
        lg.contact.append(st.contact)
        lg.planned.append(self.controller.scheduler.contacts())
        vb = st.base_rot.T @ st.base_vel
        lg.velocity.append(np.array([vb[0], vb[1], st.base_omega[2]]))
        lg.command.append(self.controller.command)
        lg.position.append(st.base_pos)
        lg.rpy.append(matrix_to_euler_zyx(st.base_rot))
        lg.gait.append(self.controller.gait.name)

    def drift(self) -> tuple[float, float, float]:
        """``(distance walked [m], horizontal drift per 10 m [m], yaw drift [deg/min])``.

        Drift is the estimate's final horizontal / yaw error against the truth; the distance is
        the true horizontal path length over the log.
        """
        if len(self.estimate_log) < 2:
            return 0.0, math.nan, math.nan
        e = np.asarray(self.estimate_log)
        dist = float(np.sum(np.hypot(np.diff(e[:, 5]), np.diff(e[:, 6]))))
        horiz = float(math.hypot(e[-1, 1] - e[0, 1], e[-1, 2] - e[0, 2]))
        dyaw = math.atan2(math.sin(e[-1, 4] - e[0, 4]), math.cos(e[-1, 4] - e[0, 4]))
        minutes = max((e[-1, 0] - e[0, 0]) / 60.0, 1e-9)
        per10 = 10.0 * horiz / dist if dist > 1e-6 else math.nan
        return dist, per10, math.degrees(abs(dyaw)) / minutes


def _yaw(r: np.ndarray) -> float:
    return math.atan2(float(r[1, 0]), float(r[0, 0]))


__all__ = ["A1StackSim", "PlannerName", "StackConfig", "StateSource", "make_planner", "make_wbc"]
