"""The A1's proprioceptive sensors as the controller sees them: IMU, encoders, foot switches.

:class:`A1Sensors` reads MuJoCo's sensors of the A1 MJCF (``imu_gyro``, ``imu_acc``,
``imu_quat``, the ``*_pos`` / ``*_vel`` joint encoders and the ``*_foot_touch`` pads) and adds
what a real sensor has, drawn from a seeded stream (MuJoCo's own ``noise`` attribute is metadata
only). The default numbers are of the order of a Bosch BMI088 (the kind of MEMS IMU on small
quadrupeds; datasheet: gyro noise density 0.014 °/s/√Hz, accelerometer 175 µg/√Hz), with a
turn-on gyro bias of 0.1 °/s and an accelerometer bias of 0.02 m/s² per axis, and 1e-4 rad /
0.02 rad/s of encoder noise.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from vrpc.control.estimate import ImuSample, LegSample
from vrpc.sim.a1.model import UNITREE_LEGS

FArray = NDArray[np.float64]


@dataclass(frozen=True)
class SensorNoise:
    """Noise of the simulated sensors.

    Attributes:
        gyro_density: Gyro white-noise density [rad/s/√Hz].
        gyro_bias: Standard deviation of the constant gyro bias per axis [rad/s].
        accel_density: Accelerometer white-noise density [m/s²/√Hz].
        accel_bias: Standard deviation of the constant accelerometer bias per axis [m/s²].
        quat_noise: Standard deviation of the orientation reading's error per axis [rad].
        encoder_noise: Joint angle noise [rad].
        encoder_velocity_noise: Joint velocity noise [rad/s].
        touch_threshold_n: Pad force above which a foot reads as in contact [N].
    """

    gyro_density: float = math.radians(0.014)
    gyro_bias: float = math.radians(0.1)
    accel_density: float = 175e-6 * 9.81
    accel_bias: float = 0.02
    quat_noise: float = 0.005
    encoder_noise: float = 1e-4
    encoder_velocity_noise: float = 0.02
    touch_threshold_n: float = 1.0


NO_NOISE = SensorNoise(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
"""Perfect sensors (for tests of the estimator's equations)."""


class A1Sensors:
    """Reads the A1's sensors from a MuJoCo world, with noise.

    Args:
        model: The compiled world holding the A1.
        prefix: The A1's name prefix in that world.
        noise: Noise levels.
        seed: Seed of the noise stream (bias draws included).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        prefix: str = "",
        noise: SensorNoise | None = None,
        seed: int = 0,
    ) -> None:
        self.model = model
        self.noise = noise or SensorNoise()
        self._rng = np.random.default_rng(seed)
        n = self.noise
        self.gyro_bias = self._rng.normal(0.0, 1.0, 3) * n.gyro_bias
        self.accel_bias = self._rng.normal(0.0, 1.0, 3) * n.accel_bias

        def adr(name: str) -> slice:
            s = model.sensor(prefix + name)
            a = int(s.adr[0])
            return slice(a, a + int(s.dim[0]))

        self._gyro = adr("imu_gyro")
        self._acc = adr("imu_acc")
        self._quat = adr("imu_quat")
        joints = [f"{leg}_{j}" for leg in UNITREE_LEGS for j in ("hip", "thigh", "calf")]
        self._pos = np.array([adr(f"{j}_pos").start for j in joints])
        self._vel = np.array([adr(f"{j}_vel").start for j in joints])
        self._touch = np.array([adr(f"{leg}_foot_touch").start for leg in UNITREE_LEGS])
        # one gather and one noise draw per reading: gyro, accelerometer, encoders (angles,
        # velocities), in the order the noise stream is drawn in (the quaternion's three
        # numbers come between the accelerometer's and the encoders')
        self._idx = np.concatenate([np.arange(self._gyro.start, self._gyro.stop),
                                    np.arange(self._acc.start, self._acc.stop),
                                    self._pos, self._vel])
        self._bias = np.concatenate([self.gyro_bias, self.accel_bias, np.zeros(24)])
        self._scale_dt = math.nan
        self._scale = np.zeros(30)

    def read(self, data: mujoco.MjData) -> tuple[ImuSample, LegSample]:
        """The IMU and leg readings in ``data`` (as of its last sensor evaluation)."""
        n, rng = self.noise, self._rng
        s = data.sensordata
        dt = float(self.model.opt.timestep)
        if dt != self._scale_dt:  # white noise of the sample rate's bandwidth
            fs = 1.0 / dt
            sg = n.gyro_density * math.sqrt(fs / 2.0)
            sa = n.accel_density * math.sqrt(fs / 2.0)
            self._scale = np.repeat([sg, sa, n.encoder_noise, n.encoder_velocity_noise],
                                    [3, 3, 12, 12])
            self._scale_dt = dt
        scale = self._scale
        quat_noise = n.quat_noise > 0.0
        z = rng.standard_normal(33 if quat_noise else 30)
        white = np.concatenate([z[0:6], z[9:33]]) if quat_noise else z
        v = s[self._idx] + self._bias + scale * white
        if quat_noise:
            h = 0.5 * n.quat_noise
            dx, dy, dz = z[6:9].tolist()
            w1, x1, y1, z1 = _quat_mul(s[self._quat].tolist(), (1.0, h * dx, h * dy, h * dz))
            norm = math.sqrt(w1 * w1 + x1 * x1 + y1 * y1 + z1 * z1)
            quat = np.array([w1 / norm, x1 / norm, y1 / norm, z1 / norm])
        else:
            quat = np.array(s[self._quat])
        force = s[self._touch]
        contact = force > n.touch_threshold_n
        return ImuSample(v[0:3], v[3:6], quat), LegSample(v[6:18], v[18:30], contact, force)


def _quat_mul(
    a: Sequence[float], b: Sequence[float]
) -> tuple[float, float, float, float]:
    """The Hamilton product ``a b`` of quaternions ``(w, x, y, z)``."""
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return (
        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
    )


__all__ = ["NO_NOISE", "A1Sensors", "SensorNoise"]
