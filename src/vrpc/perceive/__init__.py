"""vrpc.perceive: what the camera shows, turned into object knowledge.

The pipeline (:class:`Perception`) runs, per :class:`vrpc.robot.SensorFrame`: a 2D
:class:`Detector` → per detection, the depth points in its box or mask, DBSCAN
(:mod:`~vrpc.perceive.dbscan`), the object's cluster, centroid and size
(:mod:`~vrpc.perceive.cluster`, :mod:`~vrpc.perceive.shapes`) → people placed by the human
cylinder (:mod:`~vrpc.perceive.person`), stairs found in depth (:mod:`~vrpc.perceive.stairs`)
→ map-frame tracks with moving-vs-jitter classification, confirmation and forgetting
(:mod:`~vrpc.perceive.track`), which update :class:`vrpc.world.knowledge.Knowledge` →
:class:`SceneFacts` for the gait policy. Beside it: obstacle points from depth
(:mod:`~vrpc.perceive.obstacles`) and the elevation map (:mod:`~vrpc.perceive.elevation`).

It reads only sensor frames, never simulator truth.
"""

from vrpc.perceive.camera import (
    backproject,
    camera_to_map,
    depth_to_points,
    intrinsics_from_fov,
    look_at_pose,
    map_to_camera,
    project_points,
)
from vrpc.perceive.cluster import Cluster, ClusterConfig, cluster_detection
from vrpc.perceive.dbscan import available_backends, dbscan
from vrpc.perceive.detect import Detection, Detector, SimDetector, SimNoise, nms
from vrpc.perceive.emptiness import View
from vrpc.perceive.learned import HogPersonDetector, OnnxYoloDetector
from vrpc.perceive.obstacles import DepthObstacles, ObstacleConfig
from vrpc.perceive.person import PersonFit, fit_person
from vrpc.perceive.pipeline import Perception, PerceptionConfig, PerceptionResult
from vrpc.perceive.scene import PersonObservation, SceneFacts
from vrpc.perceive.shapes import Footprint, footprint_estimate
from vrpc.perceive.stairs import StairsConfig, stairs_from_depth
from vrpc.perceive.track import Tracker
from vrpc.perceive.track_types import Observation, TrackerConfig, TrackState

__all__ = [
    "Cluster",
    "ClusterConfig",
    "DepthObstacles",
    "Detection",
    "Detector",
    "Footprint",
    "HogPersonDetector",
    "Observation",
    "ObstacleConfig",
    "OnnxYoloDetector",
    "Perception",
    "PerceptionConfig",
    "PerceptionResult",
    "PersonFit",
    "PersonObservation",
    "SceneFacts",
    "SimDetector",
    "SimNoise",
    "StairsConfig",
    "TrackState",
    "Tracker",
    "TrackerConfig",
    "View",
    "available_backends",
    "backproject",
    "camera_to_map",
    "cluster_detection",
    "dbscan",
    "depth_to_points",
    "fit_person",
    "footprint_estimate",
    "intrinsics_from_fov",
    "look_at_pose",
    "map_to_camera",
    "nms",
    "project_points",
    "stairs_from_depth",
]
