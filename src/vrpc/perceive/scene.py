"""Scene understanding: where people are and how, stairs ahead, and the facts the gait policy needs.

* **Human cylinder** (the paper's occupancy fraction): a person's position is the placement
  ``(x, y)`` of a vertical cylinder of radius 0.2 m and height 2 m standing on the floor that
  maximises ``frac = n / N``, where ``N`` is the number of the person's points and ``n`` the number
  of them inside the cylinder. Many placements tie when the person is thinner than the cylinder
  (every placement that still holds the whole visible arc); among the tied placements the one
  nearest an anchor is taken: the centre of a least-squares circle fit of the footprint when the
  footprint is a clean arc (RMS < 1.5 cm) of body-sized radius (0.1–0.3 m), else the visible
  points' centroid moved 0.1 m (half a chest depth) away from the camera. Real (and simulated)
  people are wider than deep, so their footprint is a flat arc whose circle fit is too wide and
  too far back.
  Search: a 5 cm grid over ±0.3 m, then a 1 cm grid over ±6 cm around the coarse choice. A
  person wider than the cylinder gets a cylinder widened to the fitted body radius.
* **Posture**: ``lying`` when the person's points stay below ``lying_max_top_m`` (1.0 m) — no
  standing adult is that short — unless the box touches the image's top edge (a near person whose
  head is out of view), in which case the points must also be long and flat (longer than 1 m and
  1.3 × their height); else ``standing``.
  A lying person's position is the centre of the rectangle fitted to the footprint, completed to a
  body thickness of 0.4 m behind the visible side; a lying person seen end-on (visible length
  under 80 % of 1.7 m) is taken to lie along the line of sight, centred 0.85 m behind the near end.
* **Stairs ahead**: from detections of a stairs class within range, and from the depth image: the
  ground-height profile along the robot's heading in a corridor of ±0.4 m (median height per 5 cm
  bin) is scanned for at least two same-signed height steps between 0.04 m and 0.25 m, each
  followed by a level stretch (a larger jump, a wall or a box, ends the scan), or for a flight
  whose short treads do not show as level stretches: a monotone run of bins rising or falling at
  least 0.15 m over at least 0.25 m, bin after bin, no bin holding 60 % of it (a box face rises
  at once).
* **Motion state** of people comes from the tracker (:mod:`vrpc.perceive.track`).

Limitations: the ground is assumed at the map's z = 0 under the robot (the stairs profile is
relative to the first bins, so a robot standing on a landing still works); stairs closer than the
camera's lowest ray (about 0.5 m for a camera 0.33 m up, no pitch) are not seen; a lying person
seen end-on is placed from an assumed body length; with box-only detections a lying person seen
at a grazing angle may be only partly clustered (masks do better).
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from vrpc.perceive.camera import backproject, camera_to_map, valid_depth_mask
from vrpc.perceive.cluster import Rect, fit_circle, fit_rect
from vrpc.robot import CameraIntrinsics

FloatArray = NDArray[np.float64]
PostureName = Literal["standing", "lying"]

DEFAULT_PERSON_CLASSES: frozenset[str] = frozenset(
    {"person", "human", "people", "doctor", "nurse", "patient", "pedestrian", "visitor"}
)
"""Classes treated as people (cylinder placement, posture) unless the caller says otherwise."""

DEFAULT_STAIRS_CLASSES: frozenset[str] = frozenset({"stairs", "stair", "staircase", "steps"})
"""Classes whose detection means stairs."""


@dataclass(frozen=True)
class PersonFit:
    """A person's placement from the human cylinder.

    Attributes:
        position: Body axis (standing) or body centre (lying), map frame [m].
        frac: Fraction of the person's points inside the cylinder at ``position`` (``0..1``).
        posture: ``standing`` or ``lying``.
        height_m: Top of the person's points above the floor [m].
        point_count: Points used.
    """

    position: tuple[float, float]
    frac: float
    posture: PostureName
    height_m: float
    point_count: int


def cylinder_fraction(
    xy: FloatArray,
    z: FloatArray,
    centres: FloatArray,
    radius: float,
    height: float,
    floor_z: float = 0.0,
) -> FloatArray:
    """``frac = n / N`` for each candidate cylinder centre (vectorised).

    Args:
        xy: N×2 points [m].
        z: N heights [m].
        centres: K×2 candidate axis positions [m].
        radius: Cylinder radius [m].
        height: Cylinder height [m] (from ``floor_z``).
        floor_z: Height of the cylinder's base [m].

    Returns:
        K fractions in ``[0, 1]`` (``0`` when there are no points).
    """
    if len(xy) == 0:
        return np.zeros(len(centres))
    inz = (z >= floor_z - 0.05) & (z <= floor_z + height)
    d2 = ((xy[None, :, :] - centres[:, None, :]) ** 2).sum(axis=2)
    inside = (d2 <= radius * radius) & inz[None, :]
    return np.asarray(inside.sum(axis=1) / len(xy), dtype=np.float64)


def fit_person(
    points: FloatArray,
    camera_xy: tuple[float, float],
    radius: float = 0.2,
    height: float = 2.0,
    lying_max_top_m: float = 1.0,
    max_points: int = 200,
    tie_tolerance: float = 0.01,
    rect: Rect | None = None,
    truncated_top: bool = False,
    half_depth_m: float = 0.1,
    body_radius_range_m: tuple[float, float] = (0.1, 0.3),
    circle_rms_max_m: float = 0.015,
    lying_length_m: float = 1.7,
) -> PersonFit:
    """Place the human cylinder on a person's points and classify the posture.

    The cylinder is widened to the person's fitted body radius (+5 %) when the person is wider
    than ``radius``: a cylinder narrower than the body cannot hold the visible arc at the body
    axis, and the best placement would slide toward the camera.

    Args:
        points: N×3 map-frame points of the person (N ≥ 1) [m].
        camera_xy: The camera's position [m] (the visible side faces it).
        radius: Cylinder radius [m] (the paper: 0.2).
        height: Cylinder height [m] (the paper: 2).
        lying_max_top_m: A person whose points stay below this may be lying [m].
        max_points: Points used for the search (evenly sub-sampled).
        tie_tolerance: Placements within this of the best ``frac`` count as tied.
        rect: The footprint rectangle of ``points`` if already fitted (:func:`fit_rect`).
        truncated_top: The person's box touches the image's top edge (a near person whose head
            is out of view); such a person is only called lying when long and flat.
        half_depth_m: Assumed depth of the body axis behind the visible surface's centroid
            when the footprint is not a clean circular arc [m] (half a chest depth).
        body_radius_range_m: Circle fits with a radius in this range count as a body outline [m].
        circle_rms_max_m: ... and with an RMS residual below this [m].
        lying_length_m: Assumed body length of a lying person seen end-on [m].

    Returns:
        The fit.
    """
    pts = np.asarray(points, dtype=np.float64)
    if rect is None:
        rect = fit_rect(pts[:, :2])
    if len(pts) > max_points:
        pts = pts[:: math.ceil(len(pts) / max_points)]
    xy, z = pts[:, :2], pts[:, 2]
    top = float(z.max())
    length, width = rect.extents
    zext = top - float(z.min())
    cam = np.asarray(camera_xy, dtype=np.float64)
    long_flat = length > 1.0 and length > 1.3 * zext
    if top < lying_max_top_m and (long_flat or not truncated_top):
        centre = np.asarray(rect.center, dtype=np.float64)
        yaw = rect.yaw
        thickness = 2 * radius
        if length < 0.8 * lying_length_m:
            # seen (nearly) end-on: the body runs away from the camera, its far part hidden;
            # put the axis along the line of sight and the centre half a body behind the near end
            ray = centre - cam
            ray /= max(float(np.linalg.norm(ray)), 1e-9)
            side = np.array([-ray[1], ray[0]])
            s_near = float(((xy - cam) @ ray).min())
            lateral = float((centre - cam) @ side)
            centre = cam + ray * (s_near + 0.5 * lying_length_m) + side * lateral
            yaw = math.atan2(ray[1], ray[0])
            length = lying_length_m
        elif width < thickness:
            n = np.array([-math.sin(yaw), math.cos(yaw)])
            if float(n @ (centre - cam)) < 0:
                n = -n
            centre = centre + n * 0.5 * (thickness - width)
        frac_l = _lying_fraction(xy, z, centre, yaw, length, radius)
        return PersonFit((float(centre[0]), float(centre[1])), frac_l, "lying", top, len(pts))
    mean = xy.mean(axis=0)
    toward = mean - cam
    nrm = float(np.linalg.norm(toward))
    away = toward / nrm if nrm > 1e-9 else np.zeros(2)
    # the circle is fitted to the trunk and legs (the head is narrower than the body)
    band = (z >= 0.2 * top) & (z <= 0.75 * top)
    cx, cy, r, rms = fit_circle(xy[band] if np.count_nonzero(band) >= 10 else xy)
    # where the body axis probably is: behind the visible surface by a typical half body depth,
    # or, when the footprint is a clean arc of a body-sized circle, that circle's centre
    anchor = mean + away * half_depth_m
    r_cyl = radius
    lo, hi = body_radius_range_m
    clean = math.isfinite(rms) and lo <= r <= hi and rms < circle_rms_max_m
    if clean and not truncated_top:  # a cut-off person's band is not its trunk
        cand = np.array([cx, cy])
        if float((cand - mean) @ away) > 0.0:  # the convex side faces the camera
            anchor = cand
            r_cyl = max(radius, 1.05 * r)
    best = anchor
    best_frac = 0.0
    for half, step, c0 in ((0.3, 0.05, mean + away * 0.5 * radius), (0.06, 0.01, None)):
        centre0 = c0 if c0 is not None else best
        g = np.arange(-half, half + 1e-9, step)
        gx, gy = np.meshgrid(g, g)
        cands = np.column_stack([gx.ravel() + centre0[0], gy.ravel() + centre0[1]])
        frac = cylinder_fraction(xy, z, cands, r_cyl, height)
        tied = frac >= frac.max() - tie_tolerance
        d = np.linalg.norm(cands - anchor, axis=1)
        k = int(np.argmin(np.where(tied, d, np.inf)))
        best = cands[k]
        best_frac = float(frac[k])
    return PersonFit((float(best[0]), float(best[1])), best_frac, "standing", top, len(pts))


def _lying_fraction(
    xy: FloatArray, z: FloatArray, centre: FloatArray, yaw: float, length: float, radius: float
) -> float:
    """Fraction of points inside a horizontal cylinder along ``yaw`` through ``centre``."""
    ax = np.array([math.cos(yaw), math.sin(yaw)])
    d = xy - centre
    along = d @ ax
    across = d @ np.array([-ax[1], ax[0]])
    zc = float(np.median(z))
    ring = across**2 + (z - zc) ** 2 <= (2 * radius) ** 2
    inside = (np.abs(along) <= max(length, 2.0) / 2) & ring
    return float(np.mean(inside)) if len(xy) else 0.0


# ----------------------------------------------------------------------------------------- stairs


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


# ------------------------------------------------------------------------------------ scene facts


@dataclass(frozen=True)
class PersonObservation:
    """A person in view at this frame.

    Attributes:
        cls: Class name (``doctor``, ``patient``, ...).
        position: Map-frame position [m] (the tracker's smoothed estimate when tracked).
        posture: ``standing`` or ``lying``.
        moving: Whether the tracker classifies the person as moving.
        velocity: Estimated velocity [m/s].
        distance_m: Horizontal distance from the camera [m].
        frac: Occupancy fraction of the human cylinder.
        track_id: The tracker's id (``None`` before association).
        belief_id: The knowledge belief id, once confirmed.
    """

    cls: str
    position: tuple[float, float]
    posture: PostureName
    moving: bool
    velocity: tuple[float, float]
    distance_m: float
    frac: float
    track_id: int | None = None
    belief_id: str | None = None


@dataclass(frozen=True)
class SceneFacts:
    """What the gait policy needs to know about the scene at one frame.

    Attributes:
        stairs_ahead: Stairs are ahead within the stairs range.
        stairs_distance_m: Distance to them [m], or ``None``.
        stairs_source: ``detection``, ``depth`` or ``None``.
        lying_person_in_view: A lying person is in view.
        lying_static_person_positions: Positions of lying, static people in view [m].
        moving_people: Number of moving people in view.
        people: The people in view.
    """

    stairs_ahead: bool = False
    stairs_distance_m: float | None = None
    stairs_source: Literal["detection", "depth"] | None = None
    lying_person_in_view: bool = False
    lying_static_person_positions: tuple[tuple[float, float], ...] = ()
    moving_people: int = 0
    people: tuple[PersonObservation, ...] = ()


def scene_facts(
    people: Sequence[PersonObservation],
    stairs_detections: Collection[float] = (),
    stairs_depth_distance_m: float | None = None,
    stairs_range_m: float = 3.0,
) -> SceneFacts:
    """Summarise people and stairs evidence into :class:`SceneFacts`.

    Args:
        people: People in view.
        stairs_detections: Distances [m] of stairs detections ahead.
        stairs_depth_distance_m: Distance from :func:`stairs_from_depth`, or ``None``.
        stairs_range_m: Stairs farther than this are not "ahead" [m].
    """
    cands: list[tuple[float, Literal["detection", "depth"]]] = [
        (d, "detection") for d in stairs_detections if d <= stairs_range_m
    ]
    if stairs_depth_distance_m is not None and stairs_depth_distance_m <= stairs_range_m:
        cands.append((stairs_depth_distance_m, "depth"))
    dist, src = min(cands) if cands else (None, None)
    lying = [p for p in people if p.posture == "lying"]
    return SceneFacts(
        stairs_ahead=dist is not None,
        stairs_distance_m=dist,
        stairs_source=src,
        lying_person_in_view=bool(lying),
        lying_static_person_positions=tuple(p.position for p in lying if not p.moving),
        moving_people=sum(1 for p in people if p.moving),
        people=tuple(people),
    )
