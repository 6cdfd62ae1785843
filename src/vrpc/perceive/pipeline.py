"""The perception facade: one :class:`vrpc.robot.SensorFrame` in, updated knowledge out.

Stages (each timed): ``detect`` (the :class:`~vrpc.perceive.detect.Detector`), ``cluster`` (per
detection: points → DBSCAN → the object's cluster → position and size, people by the human
cylinder), ``track`` (association, motion state, confirmation, forgetting; writes beliefs),
``scene`` (stairs, people's postures and motion, :class:`~vrpc.perceive.scene.SceneFacts`) and
``coverage`` (floor points the camera saw, ``Knowledge.mark_seen``).

Bad input never raises: a frame without a usable depth image or camera pose, a detection with an
unknown class, a non-finite or outside box, a malformed mask, or too few valid points is dropped and
its reason counted in :attr:`PerceptionResult.dropped` (and cumulatively in
:attr:`Perception.dropped_total`). Reasons: ``no_depth``, ``bad_depth``, ``bad_camera_pose``,
``bad_detection``, ``unknown_class``, ``low_score``, ``bad_box``, ``box_outside``, ``bad_mask``,
``no_valid_points``, ``too_few_points``, ``no_cluster``, ``on_map`` (the points are mostly the
known map's walls or furniture: a false detection), ``bad_fit`` (a non-finite estimate),
``out_of_range``, ``detector_error``.

False detections are kept from acting: a detection must become a *confirmed* track (the tracker's
M-of-N rule over the frames its place is in view) before it is written to the knowledge (and so
blocks a path as a keep-out) and before it counts as a person in view in the scene facts (and so
switches a gait).
"""

from __future__ import annotations

import math
import time
from collections import Counter
from collections.abc import Collection, Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from vrpc.errors import DetectorError
from vrpc.perceive.camera import camera_to_map, depth_to_points
from vrpc.perceive.cluster import ClusterConfig, ClusterDrop, clip_box, cluster_detection
from vrpc.perceive.dbscan import load_backend
from vrpc.perceive.detect import Detection, Detector
from vrpc.perceive.emptiness import View
from vrpc.perceive.mapsurface import MapSurfaces
from vrpc.perceive.person import fit_person
from vrpc.perceive.scene import PersonObservation, SceneFacts, scene_facts
from vrpc.perceive.shapes import footprint_estimate
from vrpc.perceive.stairs import StairsConfig, stairs_from_depth
from vrpc.perceive.track import Tracker
from vrpc.perceive.track_types import KnowledgeStore, Observation, TrackerConfig, TrackState
from vrpc.robot import CameraIntrinsics, SensorFrame
from vrpc.world.classes import PERSON_CLASSES, STAIRS_CLASSES
from vrpc.world.worldmap import WorldMap

FloatArray = NDArray[np.float64]


def coverage_range(intr: CameraIntrinsics, target_m: tuple[float, float],
                   min_pixels: int) -> float:
    """Distance [m] at which a ``(width, height)`` [m] object still covers ``min_pixels``."""
    w, h = target_m
    return math.sqrt(max(intr.fx * intr.fy * w * h, 0.0) / max(min_pixels, 1))


@dataclass(frozen=True)
class PerceptionConfig:
    """Parameters of :class:`Perception`.

    Attributes:
        cluster: Point-cloud segmentation.
        tracker: Tracking and forgetting.
        stairs: Stairs from depth geometry.
        person_classes: Classes placed by the human cylinder and given a posture.
        stairs_classes: Classes whose detections mean stairs (not tracked as objects).
        min_score: Detections with a lower score are dropped.
        max_range_m: Objects farther (horizontally) than this are dropped [m].
        person_radius_m: Human-cylinder radius [m] (the paper: 0.2).
        person_height_m: Human-cylinder height [m] (the paper: 2).
        stairs_from_depth: Also look for stairs in the depth geometry.
        stairs_range_m: Stairs within this are "ahead" [m].
        stairs_max_bearing_deg: Stairs detections off the heading by more are ignored [deg].
        coverage_stride: Pixel stride of the floor points sent to ``Knowledge.mark_seen``
            (``0``: no coverage update).
        floor_band_m: Points within this of z = 0 count as floor for coverage [m].
        coverage_target_m: ``(width, height)`` of the smallest object a search must find [m]:
            floor is marked seen only as far as such an object still covers
            ``coverage_min_pixels`` in the image (``None``: as far as depth reaches).
        coverage_min_pixels: The detector's smallest reliable detection [px].
        map_margin_m: Points this close to the map's walls or furniture are the map's [m].
        map_fraction_max: A detection whose cluster has more than this fraction of map points
            is dropped (``on_map``); needs the map (``Perception(world_map=...)``).
        scene_confirmed_only: Only people of confirmed tracks are "in view" for the scene
            facts (a false detection never switches a gait).
    """

    cluster: ClusterConfig = field(default_factory=ClusterConfig)
    tracker: TrackerConfig = field(default_factory=TrackerConfig)
    stairs: StairsConfig = field(default_factory=StairsConfig)
    person_classes: frozenset[str] = PERSON_CLASSES
    stairs_classes: frozenset[str] = STAIRS_CLASSES
    min_score: float = 0.3
    max_range_m: float = 8.0
    person_radius_m: float = 0.2
    person_height_m: float = 2.0
    stairs_from_depth: bool = True
    stairs_range_m: float = 3.0
    stairs_max_bearing_deg: float = 35.0
    coverage_stride: int = 8
    floor_band_m: float = 0.08
    coverage_target_m: tuple[float, float] | None = None
    coverage_min_pixels: int = 20
    map_margin_m: float = 0.1
    map_fraction_max: float = 0.6
    scene_confirmed_only: bool = True


@dataclass(frozen=True)
class PerceptionResult:
    """What one :meth:`Perception.process` call produced.

    Attributes:
        t: Frame time [s].
        detections: The detector's output (all of it, dropped ones included).
        observations: The objects measured (one per surviving detection).
        tracks: Live tracks after the update.
        scene: Scene facts for the gait policy.
        dropped: Reason → number of detections dropped in this frame.
        timings_ms: Stage → wall time [ms] (``detect``, ``cluster``, ``track``, ``scene``,
            ``coverage``, ``total``).
        knowledge_version: ``knowledge.version`` after the update (``-1`` if it has none).
        fresh: The frame had a usable depth image and camera pose; when not (frames between
            camera ticks, dropped frames), ``scene`` repeats the last fresh scene facts.
    """

    t: float
    detections: tuple[Detection, ...]
    observations: tuple[Observation, ...]
    tracks: tuple[TrackState, ...]
    scene: SceneFacts
    dropped: Mapping[str, int]
    timings_ms: Mapping[str, float]
    knowledge_version: int = -1
    fresh: bool = True


def _check_depth(frame: SensorFrame) -> tuple[NDArray[np.float32] | None, str | None]:
    depth = frame.depth
    if depth is None or frame.dropped:
        return None, "no_depth"
    if not isinstance(depth, np.ndarray) or depth.ndim != 2 or depth.size == 0:
        return None, "bad_depth"
    intr = frame.intrinsics
    if depth.shape != (intr.height, intr.width):
        return None, "bad_depth"
    if depth.dtype != np.float32:
        if not np.issubdtype(depth.dtype, np.floating):
            return None, "bad_depth"
        depth = depth.astype(np.float32)
    return depth, None


def _check_pose(frame: SensorFrame) -> FloatArray | None:
    pose = frame.camera_pose
    if pose is None or not isinstance(pose, np.ndarray) or pose.shape != (4, 4):
        return None
    pose = pose.astype(np.float64, copy=False)
    if not np.all(np.isfinite(pose)):
        return None
    r = pose[:3, :3]
    if not np.allclose(r.T @ r, np.eye(3), atol=1e-3):
        return None
    return pose


class Perception:
    """Detections → clusters → tracks → scene facts, updating a knowledge object each frame.

    Args:
        detector: The 2D detector.
        classes: Task-relevant classes; detections of other classes are dropped as
            ``unknown_class``, except people and stairs classes, which the scene always needs.
            ``None``: every class is kept.
        config: Parameters.
        world_map: The map the robot knows; with it, detections of the map's own walls and
            furniture are dropped (``on_map``).

    Example:
        >>> p = Perception(SimDetector(), classes={"doctor", "can"})   # doctest: +SKIP
        >>> result = p.process(robot.sense(), knowledge)                # doctest: +SKIP
        >>> result.scene.stairs_ahead, result.timings_ms["total"]      # doctest: +SKIP
    """

    def __init__(
        self,
        detector: Detector,
        classes: Collection[str] | None = None,
        config: PerceptionConfig | None = None,
        world_map: WorldMap | None = None,
    ) -> None:
        self.detector = detector
        self.config = config or PerceptionConfig()
        cfg = self.config
        self.world_map = world_map
        self.surfaces = (MapSurfaces(world_map, cfg.map_margin_m) if world_map is not None
                         else None)
        self.classes: frozenset[str] | None = (
            None
            if classes is None
            else frozenset(classes) | cfg.person_classes | cfg.stairs_classes
        )
        self.tracker = Tracker(cfg.tracker, cfg.person_classes)
        load_backend(cfg.cluster.backend)  # its import is a start-up cost, not the first frame's
        self.dropped_total: Counter[str] = Counter()
        self.last_scene = SceneFacts()
        """The scene facts of the last frame that had an image."""

    def process(self, frame: SensorFrame, knowledge: KnowledgeStore) -> PerceptionResult:
        """Run the whole pipeline on one frame and update ``knowledge``.

        Args:
            frame: The sensor frame.
            knowledge: The belief to update (:class:`vrpc.world.knowledge.Knowledge`).

        Returns:
            The frame's result.
        """
        cfg = self.config
        timings: dict[str, float] = {}
        dropped: Counter[str] = Counter()
        t_start = time.perf_counter()

        # -- detect
        dets: list[Detection] = []
        try:
            raw = self.detector.detect(frame)
            dets = list(raw) if raw is not None else []
        except DetectorError:
            dropped["detector_error"] += 1
        t1 = time.perf_counter()
        timings["detect"] = (t1 - t_start) * 1e3

        # -- cluster
        depth, depth_err = _check_depth(frame)
        pose = _check_pose(frame)
        intr = frame.intrinsics
        observations: list[Observation] = []
        stairs_dists: list[float] = []
        for i, det in enumerate(dets):
            reason = self._check_detection(det, depth_err, pose)
            if reason is not None:
                dropped[reason] += 1
                continue
            assert depth is not None and pose is not None
            box = clip_box(det.box_xyxy, intr.width, intr.height)
            if box is None:
                dropped["box_outside"] += 1
                continue
            mask = det.mask
            if mask is not None and (not isinstance(mask, np.ndarray) or mask.shape != depth.shape):
                dropped["bad_mask"] += 1
                continue
            if mask is not None and mask.dtype != np.bool_:
                mask = mask.astype(bool)
            is_person = det.cls in cfg.person_classes
            low_merge = cfg.person_height_m if is_person else 0.0
            try:
                cl = cluster_detection(depth, intr, pose, box, mask, cfg.cluster, low_merge / 2)
            except ClusterDrop as drop:
                dropped[drop.reason] += 1
                continue
            cam_xy = (float(pose[0, 3]), float(pose[1, 3]))
            pts = cl.points
            if (self.surfaces is not None and det.cls not in cfg.stairs_classes
                    and self.surfaces.fraction(pts) > cfg.map_fraction_max):
                dropped["on_map"] += 1
                continue
            if det.cls in cfg.stairs_classes:
                d = self._stairs_distance(pts, pose)
                if d is not None:
                    stairs_dists.append(d)
                continue
            cut = box[0] <= 1 or box[2] >= intr.width - 1 or box[3] >= intr.height - 1
            if is_person:
                pf = fit_person(
                    pts,
                    cam_xy,
                    cfg.person_radius_m,
                    cfg.person_height_m,
                    rect=cl.rect,
                    truncated_top=box[1] <= 1,
                    truncated_side=cut,
                )
                position = pf.position
                posture: str | None = pf.posture
                frac: float | None = pf.frac
                size = cl.hull_size
            else:
                fp = footprint_estimate(pts[:, :2], cam_xy, rect=cl.rect)
                position = fp.center
                posture, frac = None, None
                size = (fp.size[0], fp.size[1], cl.hull_size[2])
            rng = math.hypot(position[0] - cam_xy[0], position[1] - cam_xy[1])
            if not (math.isfinite(rng) and all(math.isfinite(v) for v in size)):
                dropped["bad_fit"] += 1
                continue
            if rng > cfg.max_range_m:
                dropped["out_of_range"] += 1
                continue
            observations.append(
                Observation(
                    cls=det.cls,
                    position=position,
                    t=frame.t,
                    score=float(det.score),
                    size=size,
                    posture=posture,
                    centroid=cl.centroid,
                    point_count=cl.point_count,
                    range_m=rng,
                    frac=frac,
                    detection_index=i,
                    partial=cut and (posture == "lying" or not is_person),
                )
            )
        t2 = time.perf_counter()
        timings["cluster"] = (t2 - t1) * 1e3

        # -- track (writes the knowledge)
        view = View(depth, intr, pose) if depth is not None and pose is not None else None
        tracks = self.tracker.update(observations, frame.t, knowledge, view)
        t3 = time.perf_counter()
        timings["track"] = (t3 - t2) * 1e3

        # -- scene
        by_id = {tr.id: tr for tr in tracks}
        people: list[PersonObservation] = []
        for oi, o in enumerate(observations):
            if o.cls not in cfg.person_classes:
                continue
            tr = by_id.get(self.tracker.last_assignment.get(oi, -1))
            if cfg.scene_confirmed_only and (tr is None or not tr.confirmed):
                continue
            people.append(
                PersonObservation(
                    cls=o.cls,
                    position=tr.position if tr is not None else o.position,
                    posture="lying" if o.posture == "lying" else "standing",
                    moving=bool(tr.moving) if tr is not None else False,
                    velocity=tr.velocity if tr is not None else (0.0, 0.0),
                    distance_m=o.range_m,
                    frac=o.frac if o.frac is not None else 0.0,
                    track_id=tr.id if tr is not None else None,
                    belief_id=tr.belief_id if tr is not None and tr.confirmed else None,
                )
            )
        depth_stairs = None
        if cfg.stairs_from_depth and view is not None:
            depth_stairs = stairs_from_depth(view.depth, intr, view.camera_pose, cfg.stairs)
        fresh = view is not None
        if fresh:
            facts = scene_facts(people, stairs_dists, depth_stairs, cfg.stairs_range_m)
            self.last_scene = facts
        else:  # no image this tick: the scene is what the camera showed last
            facts = self.last_scene
        t4 = time.perf_counter()
        timings["scene"] = (t4 - t3) * 1e3

        # -- coverage
        if cfg.coverage_stride > 0 and view is not None:
            pc, _, _ = depth_to_points(view.depth, intr, None, cfg.coverage_stride)
            if len(pc):
                pm = camera_to_map(pc, view.camera_pose)
                # the floor is where the map says it is: a flight's treads are floor too
                ground = self.world_map.heights_at(pm[:, :2]) if self.world_map is not None \
                    else 0.0
                floor = np.abs(pm[:, 2] - ground) <= cfg.floor_band_m
                if cfg.coverage_target_m is not None:
                    reach = coverage_range(intr, cfg.coverage_target_m, cfg.coverage_min_pixels)
                    cam = view.camera_pose[:2, 3]
                    floor &= np.hypot(pm[:, 0] - cam[0], pm[:, 1] - cam[1]) <= reach
                mark = getattr(knowledge, "mark_seen", None)
                if mark is not None and np.any(floor):
                    mark(pm[floor, :2], frame.t)
        t5 = time.perf_counter()
        timings["coverage"] = (t5 - t4) * 1e3
        timings["total"] = (t5 - t_start) * 1e3

        self.dropped_total.update(dropped)
        return PerceptionResult(
            t=frame.t,
            detections=tuple(dets),
            observations=tuple(observations),
            tracks=tracks,
            scene=facts,
            dropped=dict(dropped),
            timings_ms=timings,
            knowledge_version=int(getattr(knowledge, "version", -1)),
            fresh=fresh,
        )

    def _check_detection(
        self, det: object, depth_err: str | None, pose: FloatArray | None
    ) -> str | None:
        if not isinstance(det, Detection) or not isinstance(det.cls, str):
            return "bad_detection"
        if self.classes is not None and det.cls not in self.classes:
            return "unknown_class"
        try:
            score = float(det.score)
            box = tuple(float(v) for v in det.box_xyxy)
        except (TypeError, ValueError):
            return "bad_detection"
        if not math.isfinite(score) or score < self.config.min_score:
            return "low_score"
        if len(box) != 4 or not all(math.isfinite(v) for v in box):
            return "bad_box"
        if box[2] <= box[0] or box[3] <= box[1]:
            return "bad_box"
        if depth_err is not None:
            return depth_err
        if pose is None:
            return "bad_camera_pose"
        return None

    def _stairs_distance(self, pts: FloatArray, pose: FloatArray) -> float | None:
        cam = pose[:3, 3]
        fwd = pose[:2, 2]
        nf = float(np.linalg.norm(fwd))
        if nf < 1e-6 or len(pts) == 0:
            return None
        rel = pts[:, :2] - cam[:2]
        dist = np.linalg.norm(rel, axis=1)
        k = int(np.argmin(dist))
        bearing = math.degrees(
            abs(math.atan2(fwd[0] * rel[k, 1] - fwd[1] * rel[k, 0], float(rel[k] @ fwd)))
        )
        if bearing > self.config.stairs_max_bearing_deg:
            return None
        return float(dist[k])
