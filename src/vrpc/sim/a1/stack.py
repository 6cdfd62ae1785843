"""The A1's control stack: which planner, whole-body control or not, estimated or true state.

:class:`StackConfig` names the three choices of issue 16 (``planner``: the convex MPC or the
paper's centroidal NMPC; ``wbc``: the whole-body QP or ``τ = −Jᵀ Rᵀ f``; ``state``: the
estimator's or MuJoCo's); :func:`make_planner` and :func:`make_wbc` build the parts from the
robot's own MJCF (compiled alone, without the world); :class:`Proprioception` is what the body
senses of itself (IMU, encoders and contact pads with noise, :mod:`vrpc.sim.a1.sensors`) folded
into the :class:`~vrpc.control.estimate.StateEstimator`, and the estimate's drift against the
truth, which only the referee reads.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import mujoco
import numpy as np

from vrpc.control.estimate import EstimatorConfig, StateEstimator, quat_to_matrix
from vrpc.control.legs import RobotParams
from vrpc.control.mpc.qp import MpcConfig
from vrpc.control.planner import ContactForcePlanner, RobotState
from vrpc.control.swing import HeightMap
from vrpc.control.wbc import WbcConfig, WholeBodyController
from vrpc.errors import ControlError
from vrpc.sim.a1.model import JOINT_NAMES, TRUNK, UNITREE_LEGS, a1_spec
from vrpc.sim.a1.sensors import A1Sensors, SensorNoise

PlannerName = Literal["convex", "nmpc"]
StateSource = Literal["true", "estimated"]


@dataclass(frozen=True)
class StackConfig:
    """Which controller parts the A1 runs.

    The defaults are the best combination measured (``benchmarks/locomotion.py``, issue 16)
    that passes every A1 behaviour test: the controller and the sensor frames read only the
    estimate; the convex MPC with the direct torque mapping tracks the walks as well on the
    estimate as on the truth (trot error 0.002 m/s, drift 0.06 m per 10 m), walks the stairs,
    recovers the hospital's shove and keeps the legged loop fastest. With the whole-body QP the
    trot's feet touch down a little early (duty up to 0.55 against 0.5: it tracks the swing path
    a millimetre or two low, and the path lands with zero speed); NMPC + WBC recovers the
    largest pushes but its solves take about ten times the convex MPC's. Each part is chosen
    per run (``--planner``, ``--wbc``, ``--state``).

    Attributes:
        planner: ``"convex"`` (single-rigid-body convex MPC) or ``"nmpc"`` (the paper's centroidal
            nonlinear MPC).
        wbc: Torques from the whole-body QP (``True``) or from ``τ = −Jᵀ Rᵀ f`` and swing PD.
        state: ``"estimated"`` (IMU + leg odometry) or ``"true"`` (MuJoCo's state).
        noise: Sensor noise of the estimated state.
        estimator: Estimator settings.
        wbc_config: Whole-body QP settings.
        seed: Seed of the sensor noise.
        calibrate_s: Time the robot stands still before a walk or a mission, on the estimated
            state, so that the estimator learns its gyro bias [s] (a real robot does this at
            boot; :meth:`~vrpc.sim.a1.body.A1Body.begin_calibration`).
    """

    planner: PlannerName = "convex"
    wbc: bool = False
    state: StateSource = "estimated"
    noise: SensorNoise = field(default_factory=SensorNoise)
    estimator: EstimatorConfig = field(default_factory=EstimatorConfig)
    wbc_config: WbcConfig = field(default_factory=WbcConfig)
    seed: int = 0
    calibrate_s: float = 1.5

    @property
    def calibration_s(self) -> float:
        """The standing calibration at the start [s]: ``calibrate_s`` on the estimate, else 0."""
        return self.calibrate_s if self.state == "estimated" else 0.0

    def __post_init__(self) -> None:
        if self.planner not in ("convex", "nmpc"):
            raise ControlError(f"unknown planner {self.planner!r}; known: convex, nmpc")
        if self.state not in ("true", "estimated"):
            raise ControlError(f"unknown state source {self.state!r}; known: estimated, true")


def make_planner(
    name: PlannerName,
    params: RobotParams,
    backend: str = "proxsuite",
    mpc: MpcConfig | None = None,
    mjcf: str | Path | None = None,
) -> ContactForcePlanner:
    """The contact-force planner called ``name`` for the robot of ``params`` (and ``mjcf``).

    Raises:
        DependencyNotInstalled: ``"nmpc"`` without CasADi (the ``nmpc`` extra).
    """
    from vrpc.control.mpc.convex import ConvexMpc

    if name == "convex":
        return ConvexMpc(params, mpc, backend=backend)
    from vrpc.control.mpc.centroidal import tree_from_mujoco
    from vrpc.control.mpc.nmpc import CentroidalNmpc

    model = a1_spec(mjcf).compile()
    feet = [f"{leg}_foot" for leg in UNITREE_LEGS]
    tree = tree_from_mujoco(model, TRUNK, JOINT_NAMES, feet)
    return CentroidalNmpc(params, tree, backend=backend)


def make_wbc(
    params: RobotParams, config: WbcConfig | None = None, mjcf: str | Path | None = None
) -> WholeBodyController:
    """A whole-body controller on the robot's own MJCF (compiled alone, without the world)."""
    model = a1_spec(mjcf).compile()
    return WholeBodyController(
        model, params, JOINT_NAMES, [f"{leg}_foot" for leg in UNITREE_LEGS], config
    )


class Proprioception:
    """The body's own sensing: noisy sensors read into the state estimator, and its drift.

    Args:
        model: The world holding the A1.
        prefix: The A1's name prefix.
        params: The controller's robot numbers.
        stack: Sensor noise, estimator settings and seed.
        terrain: The ground the robot believes in.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        prefix: str,
        params: RobotParams,
        stack: StackConfig,
        terrain: HeightMap,
    ) -> None:
        self.sensors = A1Sensors(model, prefix, stack.noise, seed=stack.seed)
        self.estimator = StateEstimator(params, stack.estimator, terrain=terrain)
        self.estimate: RobotState | None = None
        self.log: list[tuple[float, float, float, float, float, float]] = []
        self.wall_s = 0.0

    def reset(self, data: mujoco.MjData, t: float, start: RobotState) -> None:
        """Start the estimate at the known start pose: its position and heading, the IMU's tilt.

        The robot is told where it starts (a mission's start pose); roll and pitch come from
        the IMU's orientation reading, the heading from the start pose (a real IMU's yaw is
        not absolute).
        """
        imu, legs = self.sensors.read(data)
        r_imu = quat_to_matrix(imu.quat)
        dyaw = _yaw(start.base_rot) - _yaw(r_imu)
        c, s = math.cos(dyaw), math.sin(dyaw)
        rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        self.estimator.reset(t, start.base_pos, imu, legs, base_rot=rz @ r_imu)
        self.estimate = self.estimator.state()
        self.log.clear()

    def update(self, data: mujoco.MjData, t: float) -> RobotState:
        """Read the sensors at time ``t`` [s] and fold them into the estimate."""
        t0 = time.perf_counter()
        imu, legs = self.sensors.read(data)
        self.estimate = self.estimator.update(t, imu, legs)
        self.wall_s += time.perf_counter() - t0
        return self.estimate

    def record(self, truth: RobotState) -> None:
        """Note the estimate's error against the truth (the referee's measure of drift)."""
        est = self.estimate
        if est is None:
            return
        e = est.base_pos - truth.base_pos
        dyaw = _yaw(est.base_rot) - _yaw(truth.base_rot)
        self.log.append(
            (truth.t, float(e[0]), float(e[1]), dyaw, float(truth.base_pos[0]),
             float(truth.base_pos[1]))
        )

    def drift(self, since_s: float = -math.inf) -> tuple[float, float, float]:
        """``(distance walked [m], horizontal drift per 10 m [m], yaw drift [deg/min])``.

        Drift is the change of the estimate's horizontal and yaw error against the truth over
        the records from ``since_s`` on; the distance is the true horizontal path length.
        """
        e = np.asarray([r for r in self.log if r[0] >= since_s])
        if len(e) < 2:
            return 0.0, math.nan, math.nan
        dist = float(np.sum(np.hypot(np.diff(e[:, 4]), np.diff(e[:, 5]))))
        horiz = float(math.hypot(e[-1, 1] - e[0, 1], e[-1, 2] - e[0, 2]))
        dyaw = math.remainder(float(e[-1, 3] - e[0, 3]), 2.0 * math.pi)
        minutes = max((e[-1, 0] - e[0, 0]) / 60.0, 1e-9)
        per10 = 10.0 * horiz / dist if dist > 1e-6 else math.nan
        return dist, per10, math.degrees(abs(dyaw)) / minutes


def _yaw(r: np.ndarray) -> float:
    return math.atan2(float(r[1, 0]), float(r[0, 0]))


__all__ = [
    "PlannerName",
    "Proprioception",
    "StackConfig",
    "StateSource",
    "make_planner",
    "make_wbc",
]
