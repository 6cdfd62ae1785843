"""Stairs ahead in depth: the ground-height profile along the heading.

* **Stairs ahead**: from detections of a stairs class within range, and from the depth image: the
  ground-height profile along the robot's heading in a corridor of ±0.4 m (median height per 5 cm
  bin) is scanned for at least two same-signed height steps between 0.04 m and 0.25 m, each
  followed by a level stretch (a larger jump, a wall or a box, ends the scan), or for a flight
  whose short treads do not show as level stretches: a monotone run of bins rising or falling at
  least 0.15 m over at least 0.25 m, bin after bin, no bin holding 60 % of it (a box face rises
  at once).

Limitations: the profile is relative to the first bins, so a robot standing on a landing still
works; stairs closer than the camera's lowest ray (about 0.5 m for a camera 0.33 m up, no pitch)
are not seen.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vrpc.perceive.camera import backproject, camera_to_map, valid_depth_mask
from vrpc.robot import CameraIntrinsics

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class StairsConfig:
    """Parameters of :func:`stairs_from_depth`.

    Attributes:
        corridor_half_width_m: Half width of the strip ahead that is examined [m].
        min_distance_m: Nearest forward distance examined [m].
        max_distance_m: Farthest forward distance examined [m].
        bin_m: Length of one profile bin [m].
        min_rise_m: Smallest height step that counts as a stair [m].
        max_rise_m: Largest height step that counts as a stair (larger: an obstacle) [m].
        min_steps: Steps needed to call it stairs.
        min_bin_points: Bins with fewer points are skipped.
        column_stride: Pixel column stride of the depth sampling at 320 px width (rows: all of
            240); larger images are sampled proportionally sparser.
        min_flight_rise_m: A flight whose treads do not show as level stretches (short treads
            seen from low down) must rise or fall at least this much in all [m] ...
        min_flight_span_m: ... over at least this horizontal distance [m] ...
        max_flight_slope: ... no steeper than this on average (rise / run) ...
        max_flight_gap_m: ... with no gap longer than this between usable bins [m].
    """

    corridor_half_width_m: float = 0.4
    min_distance_m: float = 0.2
    max_distance_m: float = 3.0
    bin_m: float = 0.05
    min_rise_m: float = 0.04
    max_rise_m: float = 0.25
    min_steps: int = 2
    min_bin_points: int = 3
    column_stride: int = 4
    min_flight_rise_m: float = 0.15
    min_flight_span_m: float = 0.25
    max_flight_slope: float = 1.2
    max_flight_gap_m: float = 0.5


def stairs_from_depth(
    depth: NDArray[np.float32],
    intrinsics: CameraIntrinsics,
    camera_pose: FloatArray,
    config: StairsConfig | None = None,
) -> float | None:
    """Distance to stairs ahead seen in the depth image, or ``None``.

    Args:
        depth: H×W depth [m].
        intrinsics: The camera.
        camera_pose: 4×4 map ← camera.
        config: Parameters.

    Returns:
        Horizontal distance from the camera to the first stair edge along the heading [m], or
        ``None`` when the profile shows no stairs.
    """
    cfg = config or StairsConfig()
    h = intrinsics.height
    # every row: the rows above the horizon see the upper parts of walls and furniture, which
    # make their bins unclean (a wall's lower part alone could pass for a rising floor)
    r = camera_pose[:3, :3]
    v0 = 0
    # keep the sample size of a 320×240 image at any resolution
    cs = max(cfg.column_stride, round(cfg.column_stride * intrinsics.width / 320))
    rs = max(1, round(h / 240))
    sub = depth[v0::rs, ::cs]
    ok = valid_depth_mask(sub, intrinsics)
    rr, cc = np.nonzero(ok)
    pc = backproject(cc * cs, rr * rs + v0, sub[rr, cc], intrinsics)
    if len(pc) == 0:
        return None
    pm = camera_to_map(pc, camera_pose)
    fwd = r[:2, 2]
    nf = float(np.linalg.norm(fwd))
    if nf < 1e-6:
        return None
    fwd = fwd / nf
    left = np.array([-fwd[1], fwd[0]])
    rel = pm[:, :2] - camera_pose[:2, 3]
    f = rel @ fwd
    lat = rel @ left
    sel = (np.abs(lat) <= cfg.corridor_half_width_m) & (f >= cfg.min_distance_m)
    sel &= (f <= cfg.max_distance_m) & (pm[:, 2] < 1.0)
    if np.count_nonzero(sel) < 3 * cfg.min_bin_points:
        return None
    return _scan_profile(f[sel], pm[sel, 2], lat[sel], cfg)


def _bin_profile(
    f: FloatArray, z: FloatArray, lat: FloatArray, cfg: StairsConfig
) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """Per usable bin along the heading: start distance, median height, and whether it is clean.

    A bin is *clean* when its heights are tight (interquartile range at most ``max_rise_m``: a
    tread, maybe with part of one riser) and its left and right halves agree within
    ``max_rise_m``; a bin mixing floor and a wall or a piece of furniture seen obliquely is not.
    """
    idx = np.floor((f - cfg.min_distance_m) / cfg.bin_m).astype(np.intp)
    nb = int(idx.max()) + 1

    def quantiles(key: NDArray[np.intp], n: int, qs: tuple[float, ...]) -> list[FloatArray]:
        order = np.lexsort((z, key))
        zs = z[order]
        cnt = np.bincount(key, minlength=n)
        start = np.cumsum(cnt) - cnt
        out = []
        for q in qs:
            pos = start + np.floor(q * np.maximum(cnt - 1, 0)).astype(np.intp)
            out.append(np.where(cnt > 0, zs[np.minimum(pos, len(zs) - 1)], np.nan))
        return [*out, cnt.astype(np.float64)]

    q25, med, q75, cnt = quantiles(idx, nb, (0.25, 0.5, 0.75))
    side = idx * 2 + (lat >= 0).astype(np.intp)
    med2, cnt2 = quantiles(side, 2 * nb, (0.5,))
    half_ok = (cnt2[0::2] >= 2) & (cnt2[1::2] >= 2)
    lateral = np.where(half_ok, np.abs(med2[0::2] - med2[1::2]), 0.0)
    usable = cnt >= cfg.min_bin_points
    clean = (q75 - q25 <= cfg.max_rise_m) & (lateral <= cfg.max_rise_m)
    dist = np.asarray(cfg.min_distance_m + np.arange(nb) * cfg.bin_m, dtype=np.float64)
    return dist[usable], med[usable], clean[usable]


def _scan_profile(f: FloatArray, z: FloatArray, lat: FloatArray, cfg: StairsConfig) -> float | None:
    d, h, clean = _bin_profile(f, z, lat, cfg)
    level: float | None = None
    edge = cfg.min_distance_m
    steps: list[tuple[float, float]] = []  # (distance of the step, signed rise)
    pending: tuple[float, float] | None = None
    for dist, hb, ok in zip(d.tolist(), h.tolist(), clean.tolist(), strict=True):
        if not ok:
            break  # a wall or an obstacle: nothing beyond it counts
        if level is None:
            level = hb
            edge = dist + cfg.bin_m
            continue
        diff = hb - level
        if pending is not None:
            # a step is accepted when the next usable bin agrees with the new level
            p_dist, p_level = pending
            if abs(hb - p_level) <= cfg.min_rise_m / 2:
                rise = p_level - level
                if abs(rise) > cfg.max_rise_m:
                    break
                if steps and math.copysign(1.0, rise) != math.copysign(1.0, steps[0][1]):
                    break
                # the edge: where the old level was last seen (a descending edge hides the
                # start of the lower tread, an ascending riser stands right after it)
                steps.append((min(edge, p_dist), rise))
                level = p_level
                edge = dist + cfg.bin_m
                pending = None
                continue
            pending = None
        if abs(diff) >= cfg.min_rise_m:
            pending = (dist, hb)
        else:
            edge = dist + cfg.bin_m
    found = [float(steps[0][0])] if len(steps) >= cfg.min_steps else []
    ramp = _scan_flight(d, h, clean, cfg)
    if ramp is not None:
        found.append(ramp)
    return min(found) if found else None


def _scan_flight(
    d: FloatArray, h: FloatArray, clean: NDArray[np.bool_], cfg: StairsConfig
) -> float | None:
    """Stairs whose treads are too short to show as level stretches.

    A run of clean bins whose height changes monotonically, by at most ``max_rise_m`` between
    neighbours, by at least ``min_flight_rise_m`` in all, over at least ``min_flight_span_m`` and
    no steeper than ``max_flight_slope``, no single bin holding more than 60 % of the rise (a box
    or a wall rises at once; a flight bin after bin).
    """
    if len(d) < 3:
        return None
    tol = cfg.min_rise_m / 4
    for sign in (1.0, -1.0):
        start = 0
        for j in range(1, len(d) + 1):
            ok = (
                j < len(d)
                and bool(clean[j])
                and d[j] - d[j - 1] <= cfg.max_flight_gap_m
                and -tol <= sign * (h[j] - h[j - 1]) <= cfg.max_rise_m
            )
            if ok:
                continue
            end = j - 1
            # the rising part starts where the run leaves the robot's level
            k = start
            while k < end and abs(h[k + 1] - h[start]) < cfg.min_rise_m / 2:
                k += 1
            rise = sign * (h[end] - h[k])
            span = d[end] - d[k]
            biggest = float(np.max(sign * np.diff(h[k : end + 1]))) if end > k else 0.0
            if (
                bool(clean[start])
                and rise >= cfg.min_flight_rise_m
                and span >= cfg.min_flight_span_m
                and rise <= cfg.max_flight_slope * span
                and biggest <= 0.6 * rise  # spread over several steps, not one jump
            ):
                return float(d[k] + cfg.bin_m)
            if j < len(d) and not clean[j]:
                break  # a wall or an obstacle ends the view ahead
            start = j
    return None
