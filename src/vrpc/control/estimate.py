"""The legged body's state estimator: an attitude filter and a linear Kalman filter on leg odometry.

The controller never reads simulator truth: it sees the IMU (gyro, accelerometer, and an
orientation reading used once to initialise), the joint encoders and the foot contact flags, and
this module turns them into a :class:`~vrpc.control.planner.RobotState`. The design follows
Bledt et al., "MIT Cheetah 3: Design and Control of a Robust, Dynamic Quadruped Robot" (IROS 2018)
and the linear filter of legged_control (Liao et al.), in two stages:

1. **Attitude** (a complementary / Mahony filter). The rotation ``R`` (world ← body) is
   integrated from the bias-corrected gyro, ``Ṙ = R [ω_b − b + k e]×``, where
   ``e = â × (Rᵀ e_z)`` is the tilt error seen by the accelerometer (``â`` its normalised
   reading), trusted only while ``|a|`` is close to ``g``. Roll and pitch are thus observable;
   yaw is not and drifts with the residual z-gyro bias. The gyro bias ``b`` is learnt while the
   body stands still on four feet (zero-velocity update: the gyro then reads only its bias).
2. **Position and velocity** (a linear Kalman filter, the Cheetah 3 one). State
   ``x = (p, v, p_f1 … p_f4) ∈ R¹⁸`` (trunk origin, its world velocity, the four feet) with

       p ← p + v Δt + ½ a Δt²,   v ← v + a Δt,   p_fi ← p_fi,   a = R a_imu + g,

   and per leg the measurements (all linear in ``x``)

       p_fi − p = R fk_i(q_i)                        (leg kinematics),
       v = −ω × (R fk_i(q_i)) − R J_i(q_i) q̇_i        (a stance foot does not move),
       p_fi,z = h(p_fi,x, p_fi,y) + r_foot − c f_i    (a stance foot is on the ground, sunk
                                                     into it by its pad force f_i).

   A foot in swing gets a large process noise (its state is released) and large measurement
   noises for the last two rows, so that only stance feet anchor the trunk: they are the "fixed
   points" of the odometry. ``h`` is the terrain the controller believes in (flat by default).
   Horizontal position and yaw are not observable: they drift; height, velocity, roll and
   pitch converge from any start.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vrpc.control.legs import RobotParams
from vrpc.control.planner import RobotState
from vrpc.control.rotation import skew
from vrpc.control.swing import HeightMap, flat_ground

FArray = NDArray[np.float64]
GRAVITY = 9.81
NS = 18
"""Kalman state size: trunk position, trunk velocity, four feet."""


@dataclass(frozen=True, eq=False)
class ImuSample:
    """One IMU reading in the IMU (= trunk) frame.

    Attributes:
        gyro: Angular velocity [rad/s] (with the sensor's noise and bias).
        accel: Specific force ``a − g`` [m/s²] (reads ``+9.81`` up when at rest).
        quat: Orientation reading ``(w, x, y, z)`` (world ← body), used to initialise.
    """

    gyro: FArray
    accel: FArray
    quat: FArray


@dataclass(frozen=True, eq=False)
class LegSample:
    """Joint encoders and foot contact switches.

    Attributes:
        q: Joint angles (12,) [rad], order ``LF, LH, RH, RF`` × (hip, thigh, calf).
        qd: Joint velocities (12,) [rad/s].
        contact: Whether each foot touches the ground (4,).
        force: The foot pads' normal force (4,) [N], if the feet measure it (``None``: not).
    """

    q: FArray
    qd: FArray
    contact: NDArray[np.bool_]
    force: FArray | None = None


@dataclass(frozen=True)
class EstimatorConfig:
    """Noise levels and gains of the estimator.

    Attributes:
        accel_noise: Process noise of the velocity from accelerometer noise [m/s²/√Hz].
        position_noise: Process noise of the trunk position [m/√s].
        foot_noise_stance: Process noise of a stance foot (slip) [m/√s].
        foot_noise_swing: Process noise of a swinging foot (released) [m/√s].
        kinematics_noise: Noise of the leg-kinematics foot position [m].
        velocity_noise: Noise of the stance-leg velocity measurement [m/s].
        height_noise: Noise of a stance foot's height on the believed terrain [m].
        swing_noise: Measurement noise used for the rows of a swinging foot.
        tilt_gain: Accelerometer tilt correction gain ``k`` [rad/s per unit error].
        tilt_gain_initial: The gain right after :meth:`StateEstimator.reset` (fast alignment),
            decaying linearly to ``tilt_gain`` over ``tilt_settle_s``.
        tilt_settle_s: Duration of the fast alignment [s].
        tilt_band: Relative deviation of ``|a|`` from ``g`` beyond which the tilt is not corrected.
        bias_window_s: The gyro bias is the running mean of the gyro over the still samples,
            at most this long a window [s].
        still_gyro_radps: Largest gyro magnitude at which the body may be standing still [rad/s].
        still_joint_radps: Largest RMS joint speed at which the body may be standing still [rad/s].
        slip_gate_mps: A stance foot whose odometry velocity differs from the predicted trunk
            velocity by more than this is taken to slip and ignored for that step [m/s].
        edge_margin_m: A stance foot's height is measured only where the believed terrain is
            level this far around it (near a step's edge a small error in x, y would put it on
            the wrong tread) [m].
        contact_settle_s: A foot counts as a fixed point only this long after touching down
            (its landing impact and the contact's give) [s].
        accel_filter_s: Time constant of the low-pass applied alike to the accelerometer's
            reading (world axes) and to the trunk's acceleration (the derivative of the
            estimated velocity) before the one is taken from the other to correct the tilt
            (the same filter on both, so that their lags cancel) [s].
        foot_compliance_m_per_n: How far a loaded foot sinks into the ground per newton of its
            pad's normal force [m/N] (a stance foot's centre is ``r_foot − c f`` above the
            terrain; without it the trunk reads that much too high and the swing feet land
            early). The default is the A1 foot on MuJoCo's default contact (solref 0.02, 1):
            1.6 mm at the standing 30 N, 2.9 mm at the trot's 60 N (measured in vrpc's world).
        foot_sink_max_m: Largest sink taken from the pad force [m].
    """

    accel_noise: float = 0.3
    position_noise: float = 0.002
    foot_noise_stance: float = 0.002
    foot_noise_swing: float = 10.0
    kinematics_noise: float = 0.005
    velocity_noise: float = 0.05
    height_noise: float = 0.01
    swing_noise: float = 100.0
    tilt_gain: float = 0.5
    tilt_gain_initial: float = 5.0
    tilt_settle_s: float = 1.0
    tilt_band: float = 0.3
    bias_window_s: float = 1.0
    still_gyro_radps: float = 0.05
    still_joint_radps: float = 0.05
    accel_filter_s: float = 0.02
    contact_settle_s: float = 0.015
    edge_margin_m: float = 0.04
    slip_gate_mps: float = 0.25
    foot_compliance_m_per_n: float = 4.2e-5
    foot_sink_max_m: float = 0.006


def quat_to_matrix(q: FArray) -> FArray:
    """Rotation matrix of a unit quaternion ``(w, x, y, z)``."""
    w, x, y, z = (float(v) for v in q / np.linalg.norm(q))
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def exp_so3(w: FArray) -> FArray:
    """Rotation ``exp([w]×)`` of a rotation vector ``w`` [rad] (Rodrigues)."""
    th = math.sqrt(float(w @ w))
    k = skew(w)
    if th < 1e-9:
        return np.eye(3) + k
    return np.eye(3) + (math.sin(th) / th) * k + ((1.0 - math.cos(th)) / (th * th)) * (k @ k)


def _orthonormal(r: FArray) -> FArray:
    u, _, vt = np.linalg.svd(r)
    return np.asarray(u @ vt)


def _measurement_matrix() -> FArray:
    """``H`` (28 × 18): four foot-relative positions, four trunk velocities, four foot heights."""
    h = np.zeros((28, NS))
    for i in range(4):
        h[3 * i : 3 * i + 3, 0:3] = -np.eye(3)
        h[3 * i : 3 * i + 3, 6 + 3 * i : 9 + 3 * i] = np.eye(3)
        h[12 + 3 * i : 15 + 3 * i, 3:6] = np.eye(3)
        h[24 + i, 6 + 3 * i + 2] = 1.0
    return h


class StateEstimator:
    """IMU + leg-odometry estimator of the trunk state (see the module docstring).

    Args:
        params: The robot's legs and geometry.
        config: Noise levels and gains.
        terrain: Ground height the robot believes in, for the stance feet's heights.
    """

    def __init__(
        self,
        params: RobotParams,
        config: EstimatorConfig | None = None,
        terrain: HeightMap | None = None,
    ) -> None:
        self.params = params
        self.config = config or EstimatorConfig()
        self.terrain: HeightMap = terrain or flat_ground
        self._h = _measurement_matrix()
        self._diag = np.diag_indices(NS)
        self.x = np.zeros(NS)
        self.p = np.eye(NS)
        self.rot = np.eye(3)
        self.gyro_bias = np.zeros(3)
        self.t: float | None = None
        self._omega = np.zeros(3)
        self._q = np.zeros(12)
        self._qd = np.zeros(12)
        self._contact = np.ones(4, dtype=bool)
        self._steps = 0
        self._acc_lin = np.zeros(3)
        self._f_lin = np.array([0.0, 0.0, GRAVITY])
        self._v_prev = np.zeros(3)
        self._t_reset = 0.0
        self._touchdown = np.full(4, -np.inf)
        self._still_n = 0

    # ------------------------------------------------------------------ set-up
    def reset(
        self,
        t: float,
        base_pos: FArray,
        imu: ImuSample,
        legs: LegSample,
        base_rot: FArray | None = None,
        base_vel: FArray | None = None,
    ) -> None:
        """Start from a believed pose.

        Args:
            t: Time [s].
            base_pos: Believed trunk position [m].
            imu: An IMU reading; its orientation is used unless ``base_rot`` is given.
            legs: Encoder and contact reading (places the feet).
            base_rot: Believed rotation world ← body (default: the IMU's orientation).
            base_vel: Believed trunk velocity [m/s] (default zero).
        """
        self.t = t
        self._t_reset = t
        self.rot = _orthonormal(quat_to_matrix(imu.quat) if base_rot is None else base_rot)
        self.x[:] = 0.0
        self.x[0:3] = base_pos
        if base_vel is not None:
            self.x[3:6] = base_vel
        for i in range(4):
            fk = self.params.legs.foot_in_body(legs.q[3 * i : 3 * i + 3], i)
            self.x[6 + 3 * i : 9 + 3 * i] = self.x[0:3] + self.rot @ fk
        self.p = np.diag([1e-2] * 3 + [1e-1] * 3 + [1e-2] * 12)
        self._q, self._qd, self._contact = legs.q.copy(), legs.qd.copy(), legs.contact.copy()
        self._touchdown = np.where(legs.contact, -np.inf, np.inf)
        self._omega = self.rot @ (imu.gyro - self.gyro_bias)
        self._acc_lin = np.zeros(3)
        self._f_lin = np.array([0.0, 0.0, GRAVITY])
        self._v_prev = self.x[3:6].copy()

    # ------------------------------------------------------------------ stages
    def _attitude(self, imu: ImuSample, legs: LegSample, dt: float) -> None:
        cfg = self.config
        w = imu.gyro - self.gyro_bias
        still = (
            bool(np.all(legs.contact))
            and float(np.linalg.norm(imu.gyro - self.gyro_bias)) < cfg.still_gyro_radps
            and float(np.sqrt(np.mean(legs.qd**2))) < cfg.still_joint_radps
        )
        if still:  # zero-velocity update: the gyro reads its bias (a running mean)
            self._still_n = min(self._still_n + 1, max(1, round(cfg.bias_window_s / dt)))
            self.gyro_bias += (imu.gyro - self.gyro_bias) / self._still_n
            w = imu.gyro - self.gyro_bias
        # gravity seen by the accelerometer: its reading less the trunk's own acceleration,
        # both low-passed alike (world axes), turned into the body frame
        grav = self.rot.T @ (self._f_lin - self._acc_lin)
        na = float(np.linalg.norm(grav))
        corr = np.zeros(3)
        if na > 1e-6 and abs(na - GRAVITY) < cfg.tilt_band * GRAVITY:
            up_body = self.rot.T[:, 2]
            since = (self.t or 0.0) - self._t_reset
            blend = min(1.0, max(0.0, since / max(cfg.tilt_settle_s, 1e-9)))
            gain = cfg.tilt_gain_initial + blend * (cfg.tilt_gain - cfg.tilt_gain_initial)
            a = grav / na
            corr = gain * np.array(
                [
                    a[1] * up_body[2] - a[2] * up_body[1],
                    a[2] * up_body[0] - a[0] * up_body[2],
                    a[0] * up_body[1] - a[1] * up_body[0],
                ]
            )
        self.rot = self.rot @ exp_so3((w + corr) * dt)
        self._steps += 1
        if self._steps % 200 == 0:
            self.rot = _orthonormal(self.rot)
        self._omega = self.rot @ w

    def _predict(
        self, fixed: NDArray[np.bool_], rolling: FArray, imu: ImuSample, dt: float
    ) -> None:
        cfg = self.config
        acc = self.rot @ imu.accel - np.array([0.0, 0.0, GRAVITY])
        x = self.x
        x[0:3] += x[3:6] * dt + 0.5 * acc * dt * dt
        x[3:6] += acc * dt
        # a stance foot's centre rolls with the calf; a swinging foot is released
        x[6:] += (rolling * fixed[:, None]).reshape(12) * dt
        # P ← F P Fᵀ + Q with F = I + [0 I dt; 0 0] on the trunk block
        p = self.p
        p[0:3, :] += dt * p[3:6, :]
        p[:, 0:3] += dt * p[:, 3:6]
        q = np.empty(NS)
        q[0:3] = cfg.position_noise**2 * dt
        q[3:6] = cfg.accel_noise**2 * dt
        foot = np.where(fixed, cfg.foot_noise_stance, cfg.foot_noise_swing) ** 2 * dt
        q[6:] = np.repeat(foot, 3)
        p[self._diag] += q

    def _legs(self, legs: LegSample) -> tuple[FArray, FArray, FArray]:
        """Feet relative to the trunk (world axes), their velocity, and the rolling velocity."""
        lg = self.params.legs
        r = self.rot
        pos, jac = lg.all_feet(legs.q)
        rel = pos @ r.T
        qd = legs.qd.reshape(4, 3)
        v_leg = np.einsum("lij,lj->li", jac, qd) @ r.T
        # rolling: ω_foot × (r_foot e_z), ω_foot = ω + R (e_x q̇₁ + Rx(q₁) e_y (q̇₂ + q̇₃))
        c, s = np.cos(legs.q[0::3]), np.sin(legs.q[0::3])
        pitch = qd[:, 1] + qd[:, 2]
        w_rel = np.stack([qd[:, 0], c * pitch, s * pitch], axis=1) @ r.T
        w = self._omega[None, :] + w_rel
        rad = lg.foot_radius_m
        roll = np.stack([w[:, 1] * rad, -w[:, 0] * rad, np.zeros(4)], axis=1)
        return rel, v_leg, roll

    def _correct(
        self, legs: LegSample, fixed: NDArray[np.bool_], rel: FArray, v_leg: FArray, roll: FArray
    ) -> None:
        cfg = self.config
        lg = self.params.legs
        z = np.empty(28)
        om = self._omega
        cross = np.stack(
            [
                om[1] * rel[:, 2] - om[2] * rel[:, 1],
                om[2] * rel[:, 0] - om[0] * rel[:, 2],
                om[0] * rel[:, 1] - om[1] * rel[:, 0],
            ],
            axis=1,
        )
        z[0:12] = rel.reshape(12)
        z[12:24] = (-cross - v_leg + roll).reshape(12)
        feet = self.x[6:].reshape(4, 3)
        level = np.ones(4, dtype=bool)  # the ground is level around the foot (not at an edge)
        m = cfg.edge_margin_m
        sink = np.zeros(4)
        if legs.force is not None:  # a loaded foot sinks into the ground
            sink = np.clip(cfg.foot_compliance_m_per_n * np.asarray(legs.force), 0.0,
                           cfg.foot_sink_max_m)
        for i in range(4):
            fx, fy = float(feet[i, 0]), float(feet[i, 1])
            h0 = self.terrain(fx, fy)
            z[24 + i] = h0 + lg.foot_radius_m - float(sink[i])
            if m > 0.0:
                around = (self.terrain(fx + m, fy), self.terrain(fx - m, fy),
                          self.terrain(fx, fy + m), self.terrain(fx, fy - m))
                level[i] = max(abs(h - h0) for h in around) < 0.01
        # a stance foot whose velocity disagrees with the prediction by more than the gate is
        # slipping (a shove, a slide): not a fixed point this step
        v_err = np.linalg.norm(z[12:24].reshape(4, 3) - self.x[3:6][None, :], axis=1)
        fixed = fixed & (v_err < cfg.slip_gate_mps)
        noise = np.empty(28)
        noise[0:12] = cfg.kinematics_noise
        noise[12:24] = np.repeat(np.where(fixed, cfg.velocity_noise, cfg.swing_noise), 3)
        noise[24:28] = np.where(fixed & level, cfg.height_noise, cfg.swing_noise)
        # rows with the "swing" noise carry no information: leave them out
        use = noise < cfg.swing_noise
        h = self._h[use]
        y = z[use] - h @ self.x
        hp = h @ self.p
        s = hp @ h.T
        s[np.diag_indices(len(y))] += noise[use] ** 2
        k = np.linalg.solve(s, hp).T
        self.x += k @ y
        self.p = self.p - k @ hp
        self.p = 0.5 * (self.p + self.p.T)

    # ------------------------------------------------------------------ public
    def _fixed(self, legs: LegSample) -> NDArray[np.bool_]:
        """Feet that are fixed points now: in contact for at least ``contact_settle_s``."""
        t = self.t if self.t is not None else 0.0
        for i in range(4):
            if not legs.contact[i]:
                self._touchdown[i] = np.inf
            elif self._touchdown[i] == np.inf:
                self._touchdown[i] = t
        return np.asarray(t - self._touchdown >= self.config.contact_settle_s - 1e-12)

    def update(self, t: float, imu: ImuSample, legs: LegSample) -> RobotState:
        """Fold in one reading taken at time ``t`` [s] and return the estimate.

        An estimator that was never :meth:`reset` starts at the origin with the IMU's orientation.
        """
        if self.t is None:
            self.reset(t, np.zeros(3), imu, legs)
        dt = max(0.0, t - (self.t if self.t is not None else t))
        self.t = t
        fixed = self._fixed(legs)
        if dt > 0.0:
            self._attitude(imu, legs, dt)
        else:
            self._omega = self.rot @ (imu.gyro - self.gyro_bias)
        rel, v_leg, roll = self._legs(legs)
        if dt > 0.0:
            self._predict(fixed, roll, imu, dt)
        self._correct(legs, fixed, rel, v_leg, roll)
        if dt > 0.0:  # the trunk's acceleration, from the corrected velocity (low-passed)
            a = min(1.0, dt / self.config.accel_filter_s)
            acc = (self.x[3:6] - self._v_prev) / dt
            self._acc_lin += a * (acc - self._acc_lin)
            self._f_lin += a * (self.rot @ imu.accel - self._f_lin)
        self._v_prev = self.x[3:6].copy()
        self._q, self._qd, self._contact = legs.q, legs.qd, legs.contact
        return self.state()

    def state(self) -> RobotState:
        """The current estimate as a :class:`RobotState`."""
        return RobotState(
            t=float(self.t if self.t is not None else 0.0),
            base_pos=self.x[0:3].copy(),
            base_rot=self.rot.copy(),
            base_vel=self.x[3:6].copy(),
            base_omega=self._omega.copy(),
            q=np.array(self._q, dtype=float),
            qd=np.array(self._qd, dtype=float),
            contact=np.array(self._contact, dtype=bool),
        )

    @property
    def feet(self) -> FArray:
        """Estimated foot positions (4, 3) [m]."""
        return self.x[6:].reshape(4, 3).copy()


__all__ = [
    "EstimatorConfig",
    "ImuSample",
    "LegSample",
    "StateEstimator",
    "exp_so3",
    "quat_to_matrix",
]
