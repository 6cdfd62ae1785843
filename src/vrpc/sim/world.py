"""The simulated world's state: the compiled model, its data, and the simulation clock.

:class:`SimWorld` places every moving object where its motion script puts it at the clock's time
(mocap bodies, on the terrain under them, facing their heading) and the kinematic base where its
owner says. The scripts run on each walker's own clock (:mod:`vrpc.sim.people`), which the robot's
body advances with :meth:`SimWorld.advance_people`, telling it where the robot stands. It is the
only place that knows the truth; the robot's mind sees only :class:`~vrpc.robot.SensorFrame`
values built by the robots in :mod:`vrpc.sim`.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from numpy.typing import NDArray

from vrpc.sim.compile import CompiledWorld, PersonFigure
from vrpc.sim.people import GiveWay, WalkerClocks
from vrpc.world.geometry import XY
from vrpc.world.objects import BoxShape, CylinderShape, ObjectInstance, PersonShape


class SimWorld:
    """A compiled world with its :class:`mujoco.MjData` and clock.

    Args:
        compiled: The compiled model (from :func:`~vrpc.sim.compile.compile_world`).
        give_way: When a walker stops for the robot (default :class:`~vrpc.sim.people.GiveWay`).
    """

    def __init__(self, compiled: CompiledWorld, give_way: GiveWay | None = None) -> None:
        self.compiled = compiled
        self.model = compiled.model
        self.data = mujoco.MjData(self.model)
        self._time = 0.0
        self._dirty = True
        self._moving = [i for i, m in enumerate(compiled.object_mocap) if m >= 0]
        world_map = compiled.scenario.map
        self.walkers = WalkerClocks(
            compiled.objects, give_way,
            lambda x, y, r: world_map.checker(r).point_free(x, y))
        self.set_time(0.0)

    @property
    def time_s(self) -> float:
        """The simulation clock [s]."""
        return self._time

    @property
    def objects(self) -> tuple[ObjectInstance, ...]:
        """The episode's objects (index = segmentation id)."""
        return self.compiled.objects

    def set_time(self, t: float) -> None:
        """Set the clock to ``t`` [s] and move every moving object to its script's pose at ``t``."""
        self._time = float(t)
        world = self.compiled.scenario.map
        for i in self._moving:
            m = self.compiled.object_mocap[i]
            x, y = self.object_xy(i, self._time)
            yaw = self.object_heading(i, self._time)
            self.data.mocap_pos[m] = (x, y, world.height_at(x, y))
            self.data.mocap_quat[m] = (math.cos(yaw / 2.0), 0.0, 0.0, math.sin(yaw / 2.0))
        self._dirty = True

    def advance_people(self, t: float, robot_xy: XY, robot_radius_m: float) -> None:
        """Run the walkers' clocks to ``t`` [s], then set the clock to ``t``.

        ``robot_xy`` [m] and ``robot_radius_m`` [m]: the robot's footprint now.
        """
        self.walkers.advance(t, robot_xy, robot_radius_m)
        self.set_time(t)

    def object_xy(self, i: int, t: float) -> XY:
        """Object ``i``'s true position at simulation time ``t`` [s] [m] (its own clock's)."""
        x, y = self.compiled.objects[i].position_at(self.walkers.local(i, t))
        ox, oy = self.walkers.offset(i, t)
        return (x + ox, y + oy)

    def object_heading(self, i: int, t: float) -> float:
        """Object ``i``'s true heading at simulation time ``t`` [s] [rad].

        Turned round while it walks its script backwards.
        """
        yaw = self.compiled.objects[i].heading_at(self.walkers.local(i, t))
        return yaw + math.pi if self.walkers.reversed(i, t) else yaw

    def set_robot_pose(self, x: float, y: float, z: float, yaw: float) -> None:
        """Place the kinematic base's body: feet at height ``z`` [m], heading ``yaw`` [rad]."""
        m = self.compiled.robot_mocap
        if m < 0:
            return
        self.data.mocap_pos[m] = (x, y, z)
        self.data.mocap_quat[m] = (math.cos(yaw / 2.0), 0.0, 0.0, math.sin(yaw / 2.0))
        self._dirty = True

    def mark_dirty(self) -> None:
        """Say that ``data`` changed elsewhere (a physics step): recompute poses."""
        self._dirty = True

    def forward(self) -> None:
        """Recompute body and geom poses (``mj_kinematics``) when something moved."""
        if self._dirty:
            mujoco.mj_kinematics(self.model, self.data)
            self._dirty = False

    def truth_positions(self, t: float | None = None) -> dict[str, XY]:
        """Object id → true position [m] at time ``t`` [s] (default: the clock).

        Truth: for reports and tests only, never for the robot's mind.
        """
        t = self._time if t is None else float(t)
        return {o.id: self.object_xy(i, t) for i, o in enumerate(self.compiled.objects)}

    def object_centers(self, t: float | None = None) -> NDArray[np.float64]:
        """N×3 centres of the objects' bounding boxes at time ``t`` [m] (truth)."""
        t = self._time if t is None else float(t)
        out = np.zeros((len(self.compiled.objects), 3))
        for i, o in enumerate(self.compiled.objects):
            x, y = self.object_xy(i, t)
            z0 = self.compiled.scenario.map.height_at(x, y)
            out[i] = (x, y, z0 + _half_height(o))
        return out


def _half_height(obj: ObjectInstance) -> float:
    s = obj.shape
    if isinstance(s, PersonShape):
        if obj.posture == "lying":
            return max(r for _, _, r in PersonFigure(s.height, s.radius).parts())
        return s.height / 2.0
    if isinstance(s, CylinderShape):
        return s.height / 2.0
    if isinstance(s, BoxShape):
        return s.size[2] / 2.0
    return 0.0
