"""The run's video (``--video``): camera with detections, third-person view, top map.

Each frame also shows the time, gait, NBA state and what the robot is doing. The top map is drawn
with matplotlib (the map of ``trajectory.png``) and shows the robot to scale (its footprint
radius and heading), the trail walked so far, the pre-plan, the navigator's current path and
its goal.

Needs the ``video`` extra (imageio with its bundled ffmpeg). Frames are composed with matplotlib's
Agg canvas, one persistent figure whose images are updated in place.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vrpc.errors import DependencyNotInstalled
from vrpc.robot import Pose2D, SensorFrame
from vrpc.world.geometry import XY
from vrpc.world.scenario import Scenario


class VideoWriter:
    """Writes ``video.mp4`` from the mission's frames.

    Args:
        path: Output file.
        scenario: The scenario.
        robot: The simulated body (its renderer draws the third-person and top views).
        fps: Frames per second of the video (one frame per camera image, at most).
    """

    def __init__(self, path: Path, scenario: Scenario, robot: Any, fps: float = 10.0) -> None:
        try:
            import imageio.v2 as imageio
        except ImportError as exc:
            raise DependencyNotInstalled("--video", "video") from exc
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        self._plt = plt
        self.robot = robot
        self.scenario = scenario
        self.writer = imageio.get_writer(str(path), fps=fps, codec="libx264", quality=7,
                                         macro_block_size=8)
        self.fig, self.axes = plt.subplots(1, 3, figsize=(12.8, 3.6), dpi=100)
        for a in self.axes:
            a.set_axis_off()
        self.fig.subplots_adjust(left=0.005, right=0.995, top=0.88, bottom=0.01, wspace=0.02)
        self._images: list[Any] = [None, None, None]
        self._boxes: list[Any] = []
        self.title = self.fig.suptitle("", fontsize=11, family="monospace")
        self.frames = 0
        self._top = _TopMap(self.axes[2], scenario)

    def set_plan(self, prefix: Sequence[XY], suffix: Sequence[XY]) -> None:
        """Draw the offline pre-plan on the top map."""
        self._top.set_plan(prefix, suffix)

    def _third(self, frame: SensorFrame) -> np.ndarray:
        from vrpc.sim.views import render_view

        r = getattr(self.robot, "renderer", None)
        if r is None:
            return np.zeros((240, 320, 3), dtype=np.uint8)
        pose = getattr(self.robot, "pose", frame.pose)
        third = render_view(r, "third", pose, height_px=r.max_height).rgb
        assert third is not None
        return third

    def add(self, frame: SensorFrame, decision: Any, perception: Any, *,
            trail: Sequence[XY] = (), path: Sequence[XY] = ()) -> None:
        """Add one frame (the camera image must be rendered).

        Args:
            frame: The tick's sensor frame.
            decision: The executive's decision (goal, mode, subtask).
            perception: The perception result (detections), or ``None``.
            trail: The positions walked so far [m].
            path: The navigator's current path [m].
        """
        assert frame.rgb is not None
        third = self._third(frame)
        self._top.update(frame.pose, trail, path, decision.goal)
        for k, img in enumerate((frame.rgb, third)):
            if self._images[k] is None:
                self._images[k] = self.axes[k].imshow(img)
            else:
                self._images[k].set_data(img)
        for b in self._boxes:
            b.remove()
        self._boxes = []
        if perception is not None:
            for d in perception.detections:
                x0, y0, x1, y1 = (float(v) for v in d.box_xyxy)
                rect = self._plt.Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, lw=1.2,
                                           color="#00ff00")
                self.axes[0].add_patch(rect)
                self._boxes.append(rect)
                self._boxes.append(self.axes[0].text(x0, y0 - 2, d.cls, color="#00ff00",
                                                     fontsize=7))
        what = decision.prop or ""
        self.title.set_text(f"t={frame.t:6.1f}s  gait={frame.gait:<4}  NBA={decision.nba_state}"
                            f"  {decision.mode} {what}")
        self.fig.canvas.draw()
        buf = np.asarray(self.fig.canvas.buffer_rgba())[..., :3]  # type: ignore[attr-defined]
        self.writer.append_data(np.ascontiguousarray(buf))
        self.frames += 1

    def close(self) -> None:
        """Finish the file."""
        self.writer.close()
        self._plt.close(self.fig)


class _TopMap:
    """The video's top map: the static map once, then the robot, trail, path and goal."""

    def __init__(self, ax: Any, scenario: Scenario) -> None:
        from matplotlib.patches import Circle

        from vrpc.world.draw import draw_map

        self.ax = ax
        self.radius = scenario.robot.radius_m
        draw_map(ax, scenario.map)
        ax.set_axis_off()
        ax.set_title("top map: trail (orange), path (blue), goal (red)", fontsize=8)
        self.trail = ax.plot([], [], "-", color="#ff7f0e", lw=1.4, zorder=20)[0]
        self.path = ax.plot([], [], "-", color="#1f77b4", lw=1.6, zorder=21)[0]
        self.goal = ax.plot([], [], marker="*", color="#d62728", mec="k", ms=13, ls="none",
                            zorder=23)[0]
        self.body = Circle((0.0, 0.0), self.radius, facecolor="#ff7f0e", edgecolor="k",
                           lw=0.8, zorder=24)
        ax.add_patch(self.body)
        self.heading = ax.plot([], [], "-", color="k", lw=1.4, zorder=25)[0]

    def set_plan(self, prefix: Sequence[XY], suffix: Sequence[XY]) -> None:
        for pts, style in ((prefix, ":"), (suffix, "--")):
            if len(pts) >= 2:
                self.ax.plot([p[0] for p in pts], [p[1] for p in pts], style, color="#555555",
                             lw=0.9, zorder=15)

    def update(self, pose: Pose2D, trail: Sequence[XY], path: Sequence[XY],
               goal: XY | None) -> None:
        self.trail.set_data([p[0] for p in trail], [p[1] for p in trail])
        self.path.set_data([p[0] for p in path], [p[1] for p in path])
        self.goal.set_data([goal[0]] if goal else [], [goal[1]] if goal else [])
        self.body.center = pose.xy
        nose = (pose.x + 1.6 * self.radius * math.cos(pose.yaw),
                pose.y + 1.6 * self.radius * math.sin(pose.yaw))
        self.heading.set_data([pose.x, nose[0]], [pose.y, nose[1]])
