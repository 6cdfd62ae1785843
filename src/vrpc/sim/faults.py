"""Sensor faults of the simulated bodies: lost camera frames, depth noise, pose noise.

A :class:`FaultConfig` is what a body injects; :class:`SensorFaults` is its seeded stream, one per
body, drawn in a fixed order per camera tick (drop, then depth noise) and per frame (pose noise),
so the same seed gives the same faults. The mind sees the faults only in its frames:
``dropped=True`` and no images for a lost frame, noisy depth, and a noisy pose estimate with the
camera pose that the estimate implies (the images are rendered from the true camera).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vrpc.robot import Pose2D


@dataclass(frozen=True)
class FaultConfig:
    """Fault injection for robustness tests.

    Attributes:
        drop_probability: Probability that a due camera frame is dropped.
        pose_noise_m: Standard deviation of the Gaussian noise on the reported position [m]
            (each frame independently; the reported camera pose moves with it).
        yaw_noise_rad: Standard deviation of the noise on the reported yaw [rad].
        depth_noise_rel: Standard deviation of the Gaussian depth noise relative to the depth
            (a stereo camera's error grows with range; 0.01 is 1 cm at 1 m, 5 cm at 5 m).
        seed: Seed of the fault stream (independent of the episode's seed).
    """

    drop_probability: float = 0.0
    pose_noise_m: float = 0.0
    yaw_noise_rad: float = 0.0
    depth_noise_rel: float = 0.0
    seed: int = 0


class SensorFaults:
    """The seeded fault stream of one body.

    Args:
        config: What to inject.
    """

    def __init__(self, config: FaultConfig) -> None:
        self.config = config
        self._rng = np.random.default_rng(config.seed)

    def drop(self) -> bool:
        """Whether the camera frame due now is lost (draws only when drops are configured)."""
        p = self.config.drop_probability
        return p > 0 and bool(self._rng.random() < p)

    def depth(self, depth: NDArray[np.float32] | None) -> NDArray[np.float32] | None:
        """``depth`` with multiplicative Gaussian noise ``z (1 + σ n)`` (``None`` stays)."""
        rel = self.config.depth_noise_rel
        if depth is None or rel <= 0:
            return depth
        noise = self._rng.standard_normal(depth.shape).astype(np.float32)
        return np.asarray(depth * (1.0 + np.float32(rel) * noise), dtype=np.float32)

    def pose(self, pose: Pose2D) -> Pose2D:
        """The reported pose: ``pose`` plus Gaussian noise (unchanged without pose faults)."""
        cfg = self.config
        if cfg.pose_noise_m <= 0 and cfg.yaw_noise_rad <= 0:
            return pose
        nx, ny = self._rng.normal(0.0, cfg.pose_noise_m, 2)
        nyaw = self._rng.normal(0.0, cfg.yaw_noise_rad)
        return Pose2D(pose.x + float(nx), pose.y + float(ny), wrap(pose.yaw + float(nyaw)))


def moved_camera(camera: NDArray[np.float64] | None, true: Pose2D,
                 reported: Pose2D) -> NDArray[np.float64] | None:
    """The camera pose that the ``reported`` base pose implies, given the ``true`` one.

    The camera keeps its place on the body: map ← camera is pre-multiplied by the planar motion
    that takes the true base pose to the reported one.
    """
    if camera is None or reported == true:
        return camera
    d = reported.yaw - true.yaw
    c, s = math.cos(d), math.sin(d)
    delta = np.eye(4)
    delta[:2, :2] = ((c, -s), (s, c))
    delta[:2, 3] = (reported.x - (c * true.x - s * true.y), reported.y - (s * true.x + c * true.y))
    return delta @ camera


def wrap(a: float) -> float:
    """``a`` wrapped into ``[-π, π)`` [rad]."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


__all__ = ["FaultConfig", "SensorFaults", "moved_camera", "wrap"]
