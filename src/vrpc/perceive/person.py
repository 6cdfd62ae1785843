"""People in depth: the human cylinder (the paper's occupancy fraction), and posture.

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
  under 80 % of 1.7 m) is taken to lie along the line of sight, centred 0.85 m behind the near end,
  unless the view is cut by the image's side or bottom edge: a visible part that runs out of the
  image is short because it is cut, not because the body runs away from the camera.

Motion state of people comes from the tracker (:mod:`vrpc.perceive.track`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from vrpc.perceive.shapes import Rect, fit_circle, fit_rect

FloatArray = NDArray[np.float64]

PostureName = Literal["standing", "lying"]
"""A person's posture."""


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
    truncated_side: bool = False,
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
        truncated_side: The box touches the image's left, right or bottom edge: a lying
            person's visible length is then only a lower bound, so it is not taken as seen
            end-on (the visible part keeps its own axis).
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
        if length < 0.8 * lying_length_m and not truncated_side:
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
