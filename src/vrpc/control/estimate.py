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
from scipy.linalg.lapack import dposv as _dposv  # LAPACK's Cholesky solve, called directly

from vrpc.control.legs import RobotParams
from vrpc.control.planner import RobotState
from vrpc.control.rotation import exp_so3, exp_so3_xyz, orthonormal, quat_to_matrix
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
        self._ground: list[tuple[float, float, bool] | None] = [None] * 4
        """Per foot: (its touchdown time [s], the terrain under it [m], level around it)."""
        self._still_n = 0
        cfg = self.config
        # the process noise's diagonal per pattern of fixed feet (bit i: foot i)
        self._q_feet = np.zeros((16, NS))
        for k in range(16):
            self._q_feet[k, 0:3] = cfg.position_noise**2
            self._q_feet[k, 3:6] = cfg.accel_noise**2
            for i in range(4):
                n = cfg.foot_noise_stance if k >> i & 1 else cfg.foot_noise_swing
                self._q_feet[k, 6 + 3 * i : 9 + 3 * i] = n**2
        rad = params.legs.foot_radius_m
        self._roll = np.array([[0.0, -rad, 0.0], [rad, 0.0, 0.0], [0.0, 0.0, 0.0]])
        self._row_cache: dict[int, tuple[NDArray[np.intp], FArray, FArray]] = {}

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
        self.rot = orthonormal(quat_to_matrix(imu.quat) if base_rot is None else base_rot)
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
        self._ground = [None] * 4
        self._omega = self.rot @ (imu.gyro - self.gyro_bias)
        self._acc_lin = np.zeros(3)
        self._f_lin = np.array([0.0, 0.0, GRAVITY])
        self._v_prev = self.x[3:6].copy()

    # ------------------------------------------------------------------ stages
    def _attitude(self, imu: ImuSample, legs: LegSample, dt: float) -> None:
        cfg = self.config
        w = imu.gyro - self.gyro_bias
        wx, wy, wz = w.tolist()
        still = False
        if bool(legs.contact.all()) and math.sqrt(wx * wx + wy * wy + wz * wz) < (
            cfg.still_gyro_radps
        ):
            qd = legs.qd
            still = math.sqrt(float(qd @ qd) / qd.size) < cfg.still_joint_radps
        if still:  # zero-velocity update: the gyro reads its bias (a running mean)
            self._still_n = min(self._still_n + 1, max(1, round(cfg.bias_window_s / dt)))
            self.gyro_bias += (imu.gyro - self.gyro_bias) / self._still_n
            w = imu.gyro - self.gyro_bias
            wx, wy, wz = w.tolist()
        # gravity seen by the accelerometer: its reading less the trunk's own acceleration,
        # both low-passed alike (world axes), turned into the body frame
        rot = self.rot
        gx, gy, gz = ((self._f_lin - self._acc_lin) @ rot).tolist()
        na = math.sqrt(gx * gx + gy * gy + gz * gz)
        cx = cy = cz = 0.0
        if na > 1e-6 and abs(na - GRAVITY) < cfg.tilt_band * GRAVITY:
            ux, uy, uz = rot[2].tolist()  # the world's up in the body frame
            since = (self.t or 0.0) - self._t_reset
            blend = min(1.0, max(0.0, since / max(cfg.tilt_settle_s, 1e-9)))
            gain = cfg.tilt_gain_initial + blend * (cfg.tilt_gain - cfg.tilt_gain_initial)
            ax, ay, az = gx / na, gy / na, gz / na
            cx = gain * (ay * uz - az * uy)
            cy = gain * (az * ux - ax * uz)
            cz = gain * (ax * uy - ay * ux)
        self.rot = rot @ exp_so3_xyz((wx + cx) * dt, (wy + cy) * dt, (wz + cz) * dt)
        self._steps += 1
        if self._steps % 200 == 0:
            self.rot = orthonormal(self.rot)
        self._omega = self.rot @ w

    def _predict(self, fixed: list[bool], rolling: list[float], imu: ImuSample, dt: float) -> None:
        acc = self.rot @ imu.accel
        acc[2] -= GRAVITY
        x = self.x
        x[0:3] += x[3:6] * dt + 0.5 * acc * dt * dt
        x[3:6] += acc * dt
        # a stance foot's centre rolls with the calf; a swinging foot is released
        if any(fixed):
            x[6:] += np.array([rolling[j] * dt if fixed[j // 3] else 0.0 for j in range(12)])
        # P ← F P Fᵀ + Q with F = I + [0 I dt; 0 0] on the trunk block
        p = self.p
        p[0:3, :] += dt * p[3:6, :]
        p[:, 0:3] += dt * p[:, 3:6]
        q = self._q_feet[sum(1 << i for i in range(4) if fixed[i])]
        p.reshape(-1)[:: NS + 1] += q * dt  # the diagonal (a view: p is contiguous)

    def _legs(self, legs: LegSample) -> tuple[FArray, list[float], list[float]]:
        """The feet's odometry: positions, the trunk velocities they give, their rolling.

        Returns the feet relative to the trunk (world axes, (4, 3)), and per foot (12 numbers)
        the trunk velocity its odometry gives if it does not move and its centre's rolling.

        A stance foot does not move: ``v = −ω × (R fk) − R J q̇ + ω_foot × (r_foot e_z)``, where
        the foot rolls with the calf, ``ω_foot = ω + R (e_x q̇₁ + Rx(q₁) e_y (q̇₂ + q̇₃))``.
        """
        # with the Jacobians: the controller asks for them for the same reading (kept)
        pos, vel, _ = self.params.legs.feet_motion(legs.q, legs.qd, jacobians=True)
        q, qd = legs.q.tolist(), legs.qd.tolist()
        w_rel = []
        for i in range(4):
            pitch = qd[3 * i + 1] + qd[3 * i + 2]
            w_rel.append([qd[3 * i], math.cos(q[3 * i]) * pitch, math.sin(q[3 * i]) * pitch])
        world = np.concatenate([pos, vel, w_rel]) @ self.rot.T  # (12, 3): all in world axes
        rel = world[0:4]
        wl = world.tolist()
        ox, oy, oz = self._omega.tolist()
        rad = self.params.legs.foot_radius_m
        v_meas: list[float] = []
        roll: list[float] = []
        for i in range(4):
            rx, ry, rz = wl[i]
            lx, ly, lz = wl[4 + i]
            wx, wy = ox + wl[8 + i][0], oy + wl[8 + i][1]
            roll += [wy * rad, -wx * rad, 0.0]
            v_meas += [wy * rad - lx - (oy * rz - oz * ry), -wx * rad - ly - (oz * rx - ox * rz),
                       0.0 - lz - (ox * ry - oy * rx)]
        return rel, v_meas, roll

    def _correct(
        self, legs: LegSample, fixed: list[bool], rel: FArray, v_meas: list[float]
    ) -> None:
        cfg = self.config
        x = self.x
        # a stance foot whose velocity disagrees with the prediction by more than the gate is
        # slipping (a shove, a slide): not a fixed point this step
        vx, vy, vz = x[3:6].tolist()
        gate2 = cfg.slip_gate_mps**2
        heights = [0.0, 0.0, 0.0, 0.0]
        key = 0
        for i in range(4):
            if not fixed[i]:
                continue
            dx, dy, dz = v_meas[3 * i] - vx, v_meas[3 * i + 1] - vy, v_meas[3 * i + 2] - vz
            if dx * dx + dy * dy + dz * dz >= gate2:
                continue
            key |= 1 << i
            sink = 0.0
            if legs.force is not None:  # a loaded foot sinks into the ground
                f = float(legs.force[i])
                sink = min(max(cfg.foot_compliance_m_per_n * f, 0.0), cfg.foot_sink_max_m)
            h0, level = self._ground_under(i)
            heights[i] = h0 + self.params.legs.foot_radius_m - sink
            if level:
                key |= 16 << i
        rows, h, r_noise = self._rows(key)
        # the rows used: every foot's kinematics, a fixed foot's velocity, a fixed foot's
        # height where the ground around it is level (the others would carry no information)
        z = np.concatenate([rel.reshape(12), v_meas, heights])[rows]
        y = z - h @ x
        hp = h @ self.p
        s = hp @ h.T + r_noise
        _, kt, info = _dposv(s, hp)
        if info != 0:  # not positive definite (never seen): the general solver
            kt = np.linalg.solve(s, hp)
        x += y @ kt
        p = self.p - kt.T @ hp
        p += p.T
        p *= 0.5
        self.p = p

    def _ground_under(self, i: int) -> tuple[float, bool]:
        """The believed terrain under fixed foot ``i`` [m], and whether it is level around it.

        Level: within ``edge_margin_m`` the terrain differs by less than 1 cm (the foot is not
        at a step's edge, where a small error in x, y would put it on the wrong tread). A fixed
        foot does not move, so both are looked up once per stance, when it becomes fixed.
        """
        td = float(self._touchdown[i])
        got = self._ground[i]
        if got is not None and got[0] == td:
            return got[1], got[2]
        x, m = self.x, self.config.edge_margin_m
        fx, fy = float(x[6 + 3 * i]), float(x[7 + 3 * i])
        h0 = self.terrain(fx, fy)
        level = m <= 0.0 or max(
            abs(self.terrain(fx + m, fy) - h0), abs(self.terrain(fx - m, fy) - h0),
            abs(self.terrain(fx, fy + m) - h0), abs(self.terrain(fx, fy - m) - h0),
        ) < 0.01
        self._ground[i] = (td, h0, level)
        return h0, level

    def _rows(self, key: int) -> tuple[NDArray[np.intp], FArray, FArray]:
        """The measurement rows, their ``H`` and their noise covariance for a fixed/level key.

        Bit ``i`` of ``key``: foot ``i`` is a fixed point; bit ``4 + i``: its height is
        measured. Cached (16 × 16 patterns at most).
        """
        got = self._row_cache.get(key)
        if got is None:
            cfg = self.config
            use = np.zeros(28, dtype=bool)
            use[0:12] = True
            noise = np.full(28, cfg.kinematics_noise)
            noise[12:24] = cfg.velocity_noise
            noise[24:28] = cfg.height_noise
            for i in range(4):
                use[12 + 3 * i : 15 + 3 * i] = bool(key >> i & 1)
                use[24 + i] = bool(key >> (4 + i) & 1)
            rows = np.flatnonzero(use)
            got = (rows, np.ascontiguousarray(self._h[rows]), np.diag(noise[rows] ** 2))
            self._row_cache[key] = got
        return got

    # ------------------------------------------------------------------ public
    def _fixed(self, legs: LegSample) -> NDArray[np.bool_]:
        """Feet that are fixed points now: in contact for at least ``contact_settle_s``."""
        t = self.t if self.t is not None else 0.0
        td = self._touchdown
        td[~legs.contact] = np.inf
        td[legs.contact & (td == np.inf)] = t
        return np.asarray(t - td >= self.config.contact_settle_s - 1e-12)

    def update(self, t: float, imu: ImuSample, legs: LegSample) -> RobotState:
        """Fold in one reading taken at time ``t`` [s] and return the estimate.

        An estimator that was never :meth:`reset` starts at the origin with the IMU's orientation.
        """
        if self.t is None:
            self.reset(t, np.zeros(3), imu, legs)
        dt = max(0.0, t - (self.t if self.t is not None else t))
        self.t = t
        fixed = self._fixed(legs).tolist()
        if dt > 0.0:
            self._attitude(imu, legs, dt)
        else:
            self._omega = self.rot @ (imu.gyro - self.gyro_bias)
        rel, v_meas, roll = self._legs(legs)
        if dt > 0.0:
            self._predict(fixed, roll, imu, dt)
        self._correct(legs, fixed, rel, v_meas)
        v = self.x[3:6]
        if dt > 0.0:  # the trunk's acceleration, from the corrected velocity (low-passed)
            a = min(1.0, dt / self.config.accel_filter_s)
            self._acc_lin += a * ((v - self._v_prev) / dt - self._acc_lin)
            self._f_lin += a * (self.rot @ imu.accel - self._f_lin)
        self._v_prev = v.copy()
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
