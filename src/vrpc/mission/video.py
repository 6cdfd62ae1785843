"""The run's video (``--video``): camera with detections, third-person view, top map.

Each frame also shows the time, gait, NBA state and what the robot is doing.

Needs the ``video`` extra (imageio with its bundled ffmpeg). Frames are composed with matplotlib's
Agg canvas, one persistent figure whose images are updated in place.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from vrpc.errors import DependencyNotInstalled
from vrpc.robot import SensorFrame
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

    def _views(self, frame: SensorFrame) -> tuple[np.ndarray, np.ndarray]:
        from vrpc.sim.views import render_view

        r = getattr(self.robot, "renderer", None)
        if r is None:
            blank = np.zeros((240, 320, 3), dtype=np.uint8)
            return blank, blank
        pose = getattr(self.robot, "pose", frame.pose)
        third = render_view(r, "third", pose, height_px=r.max_height).rgb
        top = render_view(r, "top", pose, height_px=r.max_height).rgb
        assert third is not None and top is not None
        return third, top

    def add(self, frame: SensorFrame, decision: Any, perception: Any) -> None:
        """Add one frame (the camera image must be rendered)."""
        assert frame.rgb is not None
        third, top = self._views(frame)
        for k, img in enumerate((frame.rgb, third, top)):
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
