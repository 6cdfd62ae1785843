"""The streaming outputs of a run: the Foxglove log (``log.mcap``, a live view) and the video.

:class:`Recorder` is called after every tick of the loop; it turns the frame, the decision, the
perception result and the runner's belief into Foxglove's well-known messages
(:mod:`vrpc.mission.foxglove_msgs`) on the channels of :mod:`vrpc.mission.mcaplog`. It is a
report: it may read the simulated body (its renderer for camera pictures when the frame carries
none, a legged body's joint states), never hand anything to the robot's mind.
"""

from __future__ import annotations

import io
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vrpc._version import __version__
from vrpc.mission import foxglove_msgs as fm
from vrpc.mission.mcaplog import FoxgloveLog
from vrpc.robot import SensorFrame
from vrpc.world.geometry import XY
from vrpc.world.scenario import Scenario


@dataclass(frozen=True)
class LogConfig:
    """What the Foxglove log records.

    Attributes:
        image_hz: Camera pictures per simulated second in the log (0: none).
        scene_hz: Updates per simulated second of the belief and route scenes.
        jpeg_quality: JPEG quality of the pictures (1-95).
        live_port: Serve the log live on this port (0: any free one), or ``None``.
        live_speed: With a live view, pace the run at this multiple of real time (0: as fast
            as it goes).
    """

    image_hz: float = 2.0
    scene_hz: float = 2.0
    jpeg_quality: int = 80
    live_port: int | None = None
    live_speed: float = 1.0


class Recorder:
    """Streams the Foxglove log (and the video frames) while the mission runs.

    Args:
        out: Output folder, or ``None`` for a live view alone.
        scenario: The scenario (the map for the scene, the camera, the video's top view).
        robot: The simulated body (renderer, joint states), or ``None``.
        video: Also record ``video.mp4`` (needs ``vrpc[video]``).
        config: What to log.
        metadata: The ``run`` metadata record (scenario, seed, executive, robot, ...).
    """

    def __init__(self, out: Path | None, scenario: Scenario, robot: Any, video: bool = False,
                 config: LogConfig | None = None,
                 metadata: dict[str, object] | None = None) -> None:
        self.out = out
        self.config = cfg = config or LogConfig()
        self.scenario = scenario
        self.robot = robot
        self.files: dict[str, Path] = {}
        self._state_fn = getattr(getattr(robot, "sim", None), "state", None)
        if out is not None:
            self.files["log"] = out / "log.mcap"
        self.log = FoxgloveLog(self.files.get("log"), live_port=cfg.live_port,
                               joints=self._state_fn is not None)
        self.log.metadata(scenario=scenario.name, robot=scenario.robot.model,
                          vrpc_version=__version__,
                          time_base="simulation time since 2000-01-01T00:00:00Z",
                          **(metadata or {}))
        self._n_events = 0
        self._next_image = 0.0
        self._next_scene = 0.0
        self._trail: list[XY] = []
        self._route_key: Any = None
        self._wall0: float | None = None
        self._t0 = 0.0
        self.video = None
        self.log.log("/map/scene", fm.map_scene(scenario.map), 0.0, static=True)
        self.log.log("/robot/body", fm.robot_scene(scenario.robot.radius_m, 0.25), 0.0,
                     static=True)
        if video:
            from vrpc.mission.video import VideoWriter

            self.files["video"] = out / "video.mp4" if out is not None else Path("video.mp4")
            self.video = VideoWriter(self.files["video"], scenario, robot)

    @property
    def live_port(self) -> int | None:
        """The port of the live view, or ``None``."""
        return self.log.live_port

    def on_plan(self, prefix: Sequence[XY], suffix: Sequence[XY], cost: float) -> None:
        """Log the offline pre-plan (called once, before the first tick)."""
        self.log.log("/plan/preplan", fm.plan_scene(prefix, suffix), 0.0, static=True)
        self.log.metadata(planned_cost=round(cost, 3))
        if self.video is not None:
            self.video.set_plan(prefix, suffix)

    def on_tick(self, runner: Any, frame: SensorFrame, decision: Any, perception: Any) -> None:
        """Log one tick."""
        t = frame.t
        self._pace(t)
        self._log_body(frame)
        goal = list(decision.goal) if decision.goal else None
        self.log.log("/mission/state", {
            "nba_state": int(decision.nba_state), "mode": decision.mode, "prop": decision.prop,
            "subtask": len(runner.executive.records), "goal": goal, "gait": frame.gait}, t)
        if perception is not None:
            self.log.log("/camera/detections",
                         fm.detections_annotations(perception.detections, t), t)
            tracks = [_track_json(tr) for tr in getattr(perception, "tracks", ())]
            self.log.log("/perception/tracks", {"tracks": tracks}, t)
        self._log_image(frame)
        if not self._trail or math.dist(self._trail[-1], frame.pose.xy) > 0.1:
            self._trail.append(frame.pose.xy)
        path = tuple(getattr(runner.nav, "path", ()) or ())
        key = (decision.goal, len(path), path[-1] if path else None)
        if t >= self._next_scene - 1e-9 or key != self._route_key:
            self._route_key = key
            self.log.log("/plan/route", fm.route_scene(path, decision.goal, self._trail, t), t)
        if t >= self._next_scene - 1e-9:
            self._next_scene = t + 1.0 / max(self.config.scene_hz, 1e-6)
            self.log.log("/belief/objects", fm.belief_scene(runner.knowledge.beliefs(), t), t)
        events = runner.events.events
        for e in events[self._n_events:]:
            self.log.log("/mission/log", fm.event_log(e.t, e.kind, e.to_json()["detail"]), e.t)
        self._n_events = len(events)
        if self.video is not None and frame.rgb is not None:
            self.video.add(frame, decision, perception, trail=self._trail, path=path)

    def _pace(self, t: float) -> None:
        """With a live view, keep the run at ``live_speed`` × real time."""
        speed = self.config.live_speed
        if self.config.live_port is None or speed <= 0:
            return
        now = time.perf_counter()
        if self._wall0 is None:
            self._wall0, self._t0 = now, t
            return
        ahead = (t - self._t0) / speed - (now - self._wall0)
        if ahead > 0:
            time.sleep(min(ahead, 1.0))

    def _log_body(self, frame: SensorFrame) -> None:
        t, p = frame.t, frame.pose
        roll = pitch = 0.0
        z = frame.base_height_m
        st = self._state_fn() if self._state_fn is not None else None
        if st is not None:
            roll, pitch, _ = (float(a) for a in st.rpy())
        base = fm.base_matrix(p.x, p.y, z, roll, pitch, p.yaw)
        tfs = [fm.base_transform(t, p.x, p.y, z, roll, pitch, p.yaw)]
        if frame.camera_pose is not None:
            tfs.append(fm.camera_transform(t, base, np.asarray(frame.camera_pose)))
        from foxglove.messages import FrameTransforms

        self.log.log("/tf", FrameTransforms(transforms=tfs), t)
        self.log.log("/robot/pose", fm.pose_in_map(t, p.x, p.y, z, p.yaw), t)
        v = frame.velocity
        self.log.log("/robot/trunk", {"height_m": z, "roll_rad": roll, "pitch_rad": pitch,
                                      "yaw_rad": p.yaw, "vx_mps": v.vx, "vy_mps": v.vy,
                                      "wz_radps": v.wz}, t)
        if st is not None:
            from vrpc.sim.a1.model import JOINT_NAMES

            self.log.log("/robot/joints", fm.joint_states(t, JOINT_NAMES, st.q, st.qd), t)

    def _log_image(self, frame: SensorFrame) -> None:
        hz = self.config.image_hz
        if hz <= 0 or frame.camera_pose is None or frame.t < self._next_image - 1e-9:
            return
        rgb = frame.rgb if frame.rgb is not None else self._render(frame)
        if rgb is None:
            return
        self._next_image = frame.t + 1.0 / hz
        from foxglove.messages import CompressedImage
        from PIL import Image

        buf = io.BytesIO()
        Image.fromarray(np.ascontiguousarray(rgb)).save(buf, format="JPEG",
                                                         quality=self.config.jpeg_quality)
        ts = fm.stamp(frame.t)
        self.log.log("/camera/image", CompressedImage(timestamp=ts, frame_id=fm.CAMERA,
                                                      data=buf.getvalue(), format="jpeg"),
                     frame.t)
        self.log.log("/camera/calibration", fm.calibration(frame.intrinsics, frame.t), frame.t)

    def _render(self, frame: SensorFrame) -> np.ndarray | None:
        """The camera picture of a frame that carries none (the body's own renderer)."""
        r = getattr(self.robot, "renderer", None)
        if r is None or frame.camera_pose is None:
            return None
        cam = self.scenario.robot.camera
        im = r.render(np.asarray(frame.camera_pose), cam.width, cam.height, fovy_deg=cam.fov_deg,
                      channels=("rgb",), range_m=cam.range_m, camera="robot")
        return im.rgb

    def interrupted(self, t: float, why: str) -> None:
        """Log that the run was stopped from outside (a signal)."""
        self.log.log("/mission/log", fm.event_log(t, "interrupted", {"by": why}), t)
        self.log.metadata(interrupted=why)

    def close(self) -> None:
        """Finish the log and the video; idempotent."""
        self.log.close()
        if self.video is not None:
            self.video.close()
            self.video = None


def _track_json(tr: Any) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name in ("id", "cls", "position", "velocity", "moving", "confirmed", "hits"):
        if hasattr(tr, name):
            v = getattr(tr, name)
            if isinstance(v, tuple | list | np.ndarray):
                v = [float(x) for x in v]
            elif isinstance(v, np.generic):
                v = v.item()
            out[name] = v
    return out


__all__ = ["LogConfig", "Recorder"]
