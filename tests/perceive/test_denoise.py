"""Depth noise: estimated from the image alone, and what the median filters leave of it."""

from __future__ import annotations

import numpy as np
import pytest

from vrpc.perceive.denoise import FILTERS, DepthFilter, depth_noise_estimate, median_1d
from vrpc.robot import CameraIntrinsics, Pose2D, SensorFrame

H, W = 240, 320


def _plane() -> np.ndarray:
    """A tilted plane's depth with a step (a depth edge) in the middle [m]."""
    d = np.fromfunction(lambda i, j: 2.0 + 0.004 * j + 0.002 * i, (H, W))
    d[:, W // 2:] += 1.5
    return d.astype(np.float32)


def _noisy(sigma: float, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    d = _plane()
    return (d * (1.0 + sigma * rng.standard_normal(d.shape))).astype(np.float32)


@pytest.mark.parametrize("sigma", [0.005, 0.02, 0.05, 0.1])
def test_the_estimate_recovers_the_relative_noise(sigma: float):
    est = depth_noise_estimate(_noisy(sigma))
    assert est == pytest.approx(sigma, rel=0.08)


def test_a_clean_image_has_almost_no_noise_and_holes_are_skipped():
    d = _plane()
    d[::7, ::5] = np.nan
    est = depth_noise_estimate(d)
    assert est is not None and est < 1e-4
    assert depth_noise_estimate(np.full((10, 10), np.nan, np.float32)) is None


def test_median_networks_are_the_running_median():
    rng = np.random.default_rng(3)
    a = rng.standard_normal((6, 40)).astype(np.float32)
    for k in (3, 5):
        got = median_1d(a, k, 1)
        padded = np.pad(a, ((0, 0), (k // 2, k // 2)), mode="edge")
        want = np.median(np.lib.stride_tricks.sliding_window_view(padded, k, axis=1), axis=-1)
        assert np.allclose(got, want)
        assert np.allclose(median_1d(a.T.copy(), k, 0), want.T)


@pytest.mark.parametrize(("level", "sigma"), [(0, 0.015), (1, 0.03), (2, 0.06)])
def test_each_filter_leaves_the_documented_share_of_the_noise(level: int, sigma: float):
    f = DepthFilter()
    frame = SensorFrame(t=0.0, pose=Pose2D(0, 0, 0),
                        intrinsics=CameraIntrinsics.from_fov(W, H, 70.0, 10.0),
                        depth=_noisy(sigma, 1))
    out = f.apply(frame)
    name, factor = FILTERS[level]
    assert f.filter == name
    rel = (out.depth / _plane() - 1.0)[8:-8, 8:W // 2 - 8]
    assert rel.std() == pytest.approx(factor * sigma, rel=0.1)
    assert f.residual_rel == pytest.approx(factor * f.noise_rel)
    # the depth edge stays sharp: no pixel is pulled between the two sides
    edge = out.depth[8:-8, W // 2 - 3:W // 2 + 3] / _plane()[8:-8, W // 2 - 3:W // 2 + 3]
    assert np.abs(edge - 1.0).max() < 8 * sigma


def test_quiet_depth_is_left_alone():
    f = DepthFilter()
    frame = SensorFrame(t=0.0, pose=Pose2D(0, 0, 0),
                        intrinsics=CameraIntrinsics.from_fov(W, H, 70.0, 10.0),
                        depth=_noisy(0.002))
    assert f.apply(frame) is frame and f.filter is None
    empty = SensorFrame(t=0.1, pose=Pose2D(0, 0, 0), intrinsics=frame.intrinsics)
    assert f.apply(empty) is empty
