"""Scenarios: the YAML file of ``shared/DESIGN.md``, validated into frozen dataclasses.

Every unknown key and bad value raises :class:`~vrpc.errors.ScenarioError` naming its key path
(``objects[3].motion.speed``) and the file. :meth:`Scenario.episode` draws what the file leaves
to chance (``one_of``, ``in_region``, ``present``) from a seed, one independent stream per object,
so the same seed gives the same world.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml
from shapely.geometry import Point, Polygon

from vrpc.errors import ScenarioError, SpecError
from vrpc.ltl.lexer import is_reserved_word
from vrpc.world.geometry import XY, Furniture, Wall
from vrpc.world.objects import (
    BoxShape,
    CylinderShape,
    Motion,
    ObjectInstance,
    ObjectSpec,
    PatrolMotion,
    PersonShape,
    PositionSpec,
    Posture,
    ScriptMotion,
    Shape,
    StaticMotion,
    footprint_radius,
)
from vrpc.world.terrain import Stairs
from vrpc.world.worldmap import WorldMap

RobotModel = Literal["kinematic", "a1"]

DEFAULT_RADIUS_M: dict[str, float] = {"kinematic": 0.3, "a1": 0.3}
"""Footprint radius per robot model [m] (A1: trunk 0.366 m × 0.094 m plus legs; Unitree spec)."""


@dataclass(frozen=True)
class CameraSpec:
    """The robot's RGB-D camera.

    Attributes:
        width: Image width [px].
        height: Image height [px].
        fov_deg: Vertical field of view [deg].
        hz: Frame rate [1/s].
        range_m: Largest valid depth [m].
    """

    width: int = 320
    height: int = 240
    fov_deg: float = 70.0
    hz: float = 10.0
    range_m: float = 8.0


@dataclass(frozen=True)
class RobotSpec:
    """The robot: model, start pose, footprint and camera.

    Attributes:
        model: ``kinematic`` or ``a1``.
        start: ``(x [m], y [m], yaw [rad])``.
        radius_m: Footprint radius for planning and collision checks [m].
        camera: Camera block.
    """

    model: RobotModel = "kinematic"
    start: tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius_m: float = 0.3
    camera: CameraSpec = field(default_factory=CameraSpec)


@dataclass(frozen=True)
class TaskSpec:
    """The task: a constrained LTL formula and how success and cost are measured.

    Attributes:
        formula: Spot-syntax LTL with ``class@Region`` constraints.
        reach_m: A target counts as visited within this distance of the robot's centre [m].
        cycles: Suffix loops to complete for success (0: the prefix alone).
        w_prefix: Weight of the prefix length in the plan cost.
        w_suffix: Weight of the suffix length in the plan cost.
    """

    formula: str
    reach_m: float = 1.0
    cycles: int = 1
    w_prefix: float = 1.0
    w_suffix: float = 1.0


@dataclass(frozen=True)
class Limits:
    """Run limits: ``max_time_s`` of simulated time [s]."""

    max_time_s: float = 600.0


@dataclass(frozen=True)
class PriorObject:
    """What the prior map M says about one object: its id, class and believed position [m]."""

    id: str
    cls: str
    position: XY


@dataclass(frozen=True)
class Episode:
    """One drawn world: the truth the simulator shows and the prior map the robot starts with.

    Attributes:
        seed: The seed it was drawn from.
        objects: Objects present in this episode, with their start positions.
        prior: The prior map's objects (independent of whether they are really there).
    """

    seed: int
    objects: tuple[ObjectInstance, ...]
    prior: tuple[PriorObject, ...]


@dataclass(frozen=True, eq=False)
class Scenario:
    """A validated scenario.

    Attributes:
        name: Scenario name.
        map: The static map.
        objects: Object entries.
        robot: Robot block.
        task: Task block.
        limits: Limits block.
        source: The file it was read from, if any.
    """

    name: str
    map: WorldMap
    objects: tuple[ObjectSpec, ...]
    robot: RobotSpec
    task: TaskSpec
    limits: Limits = field(default_factory=Limits)
    source: str | None = None

    @property
    def classes(self) -> frozenset[str]:
        """All object classes in the scenario."""
        return frozenset(o.cls for o in self.objects)

    def episode(self, seed: int) -> Episode:
        """Draw one episode (positions, presence) from ``seed``; the same seed, the same world."""
        instances: list[ObjectInstance] = []
        for index, spec in enumerate(self.objects):
            rng = np.random.default_rng(np.random.SeedSequence([int(seed), index]))
            present = rng.random() < spec.present if spec.present < 1.0 else True
            start = _draw_position(self, spec, rng, f"objects[{index}].position")
            if present:
                instances.append(
                    ObjectInstance(spec.id, spec.cls, spec.shape, spec.posture, start, spec.motion)
                )
        prior = tuple(
            PriorObject(o.id, o.cls, o.prior) for o in self.objects if o.prior is not None
        )
        return Episode(int(seed), tuple(instances), prior)

    def with_robot(self, model: RobotModel) -> Scenario:
        """The same scenario with another robot model (radius kept when it was given)."""
        robot = RobotSpec(model, self.robot.start, self.robot.radius_m, self.robot.camera)
        return Scenario(self.name, self.map, self.objects, robot, self.task, self.limits,
                        self.source)


def _draw_position(scn: Scenario, spec: ObjectSpec, rng: np.random.Generator, path: str) -> XY:
    pos = spec.position
    if isinstance(spec.motion, PatrolMotion):
        return spec.motion.waypoints[0]
    if isinstance(spec.motion, ScriptMotion):
        k = spec.motion.keyframes[0]
        return (k[1], k[2])
    if pos.fixed is not None:
        return pos.fixed
    if pos.one_of is not None:
        return pos.one_of[int(rng.integers(len(pos.one_of)))]
    assert pos.in_region is not None
    radius = footprint_radius(spec.shape, spec.posture)
    drawn = scn.map.sample_free_in(rng, scn.map.regions[pos.in_region], radius + 0.05)
    if drawn is None:
        raise ScenarioError(path, f"region {pos.in_region!r} has no free place", scn.source)
    return drawn


# ----------------------------------------------------------------------------- loading


def bundled_scenarios() -> list[str]:
    """Names of the scenarios shipped with vrpc."""
    root = resources.files("vrpc") / "scenarios"
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".yaml"))


def scenario_path(name_or_path: str | Path) -> Path:
    """The file of a scenario given by path or by bundled name (``hospital``).

    Raises:
        ScenarioError: when neither a file nor a bundled scenario has that name.
    """
    p = Path(name_or_path)
    if p.is_file():
        return p
    root = resources.files("vrpc") / "scenarios"
    candidate = root / f"{name_or_path}.yaml"
    if candidate.is_file():
        return Path(str(candidate))
    names = ", ".join(bundled_scenarios())
    raise ScenarioError("", f"no such scenario file or bundled name (bundled: {names})",
                        str(name_or_path))


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Read and validate a scenario YAML file, or a bundled scenario by name.

    Raises:
        ScenarioError: naming the key path and file of the first bad value.
    """
    path = scenario_path(name_or_path)
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ScenarioError(where, f"not valid YAML: {getattr(exc, 'problem', exc)}",
                            str(path)) from None
    except OSError as exc:
        raise ScenarioError("", f"cannot read: {exc.strerror}", str(path)) from None
    return scenario_from_dict(data, source=str(path))


def scenario_from_dict(data: Any, source: str | None = None) -> Scenario:
    """Validate a parsed scenario document (see ``shared/DESIGN.md``).

    Raises:
        ScenarioError: naming the key path of the first bad value.
    """
    return _Loader(source).scenario(data)


class _Loader:
    """Walks the document keeping the key path for error messages."""

    def __init__(self, source: str | None) -> None:
        self.source = source

    # -- primitives
    def fail(self, path: str, reason: str) -> ScenarioError:
        return ScenarioError(path, reason, self.source)

    def mapping(self, v: Any, path: str, allowed: Sequence[str],
                required: Sequence[str] = ()) -> Mapping[str, Any]:
        if not isinstance(v, Mapping):
            raise self.fail(path, f"expected a mapping, got {_kind(v)}")
        for k in v:
            if k not in allowed:
                hint = _closest(str(k), allowed)
                raise self.fail(_join(path, str(k)),
                                f"unknown key{f' (did you mean {hint!r}?)' if hint else ''}; "
                                f"allowed: {', '.join(allowed)}")
        for k in required:
            if k not in v:
                raise self.fail(_join(path, k), "missing required key")
        return v

    def number(self, v: Any, path: str, *, lo: float | None = None, hi: float | None = None,
               lo_open: bool = False) -> float:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise self.fail(path, f"expected a number, got {_kind(v)}")
        x = float(v)
        if not math.isfinite(x):
            raise self.fail(path, "must be finite")
        if lo is not None and (x < lo or (lo_open and x <= lo)):
            raise self.fail(path, f"must be {'>' if lo_open else '>='} {lo:g}, got {x:g}")
        if hi is not None and x > hi:
            raise self.fail(path, f"must be <= {hi:g}, got {x:g}")
        return x

    def integer(self, v: Any, path: str, *, lo: int | None = None) -> int:
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.fail(path, f"expected an integer, got {_kind(v)}")
        if lo is not None and v < lo:
            raise self.fail(path, f"must be >= {lo}, got {v}")
        return int(v)

    def string(self, v: Any, path: str) -> str:
        if not isinstance(v, str) or not v:
            raise self.fail(path, f"expected a non-empty string, got {_kind(v)}")
        return v

    def point(self, v: Any, path: str, n: int = 2) -> tuple[float, ...]:
        if not isinstance(v, Sequence) or isinstance(v, str) or len(v) != n:
            raise self.fail(path, f"expected a list of {n} numbers, got {_kind(v)}")
        return tuple(self.number(x, f"{path}[{i}]") for i, x in enumerate(v))

    def xy(self, v: Any, path: str) -> XY:
        x, y = self.point(v, path, 2)
        return (x, y)

    def points(self, v: Any, path: str, least: int) -> tuple[XY, ...]:
        if not isinstance(v, Sequence) or isinstance(v, str):
            raise self.fail(path, f"expected a list of points, got {_kind(v)}")
        if len(v) < least:
            raise self.fail(path, f"needs at least {least} points, got {len(v)}")
        return tuple(self.xy(p, f"{path}[{i}]") for i, p in enumerate(v))

    def polygon(self, v: Any, path: str) -> Polygon:
        pts = self.points(v, path, 3)
        poly = Polygon(pts)
        if not poly.is_valid or poly.area <= 0:
            raise self.fail(path, "polygon is self-intersecting or has no area")
        return poly

    # -- sections
    def scenario(self, d: Any) -> Scenario:
        d = self.mapping(d, "", ["name", "map", "objects", "robot", "task", "limits"],
                         ["name", "map", "task"])
        name = self.string(d["name"], "name")
        world = self.world_map(d["map"], "map")
        raw_objects = d.get("objects", []) or []
        if not isinstance(raw_objects, Sequence) or isinstance(raw_objects, str):
            raise self.fail("objects", f"expected a list, got {_kind(raw_objects)}")
        objects = tuple(self.obj(o, f"objects[{i}]", world) for i, o in enumerate(raw_objects))
        seen: dict[str, int] = {}
        for i, o in enumerate(objects):
            if o.id in seen:
                raise self.fail(f"objects[{i}].id",
                                f"duplicate id {o.id!r} (also objects[{seen[o.id]}])")
            seen[o.id] = i
        robot = self.robot(d.get("robot", {}) or {}, "robot", world)
        task = self.task(d["task"], "task", world)
        limits = self.limits(d.get("limits", {}) or {}, "limits")
        return Scenario(name, world, objects, robot, task, limits, self.source)

    def world_map(self, d: Any, path: str) -> WorldMap:
        d = self.mapping(d, path, ["size", "walls", "regions", "terrain", "furniture"], ["size"])
        w, h = self.point(d["size"], f"{path}.size", 2)
        if w <= 0 or h <= 0:
            raise self.fail(f"{path}.size", "width and height must be > 0")
        walls = []
        for i, wd in enumerate(d.get("walls", []) or []):
            wp = f"{path}.walls[{i}]"
            if isinstance(wd, Mapping):
                wd = self.mapping(wd, wp, ["points", "thickness", "height"], ["points"])
                pts = self.points(wd["points"], f"{wp}.points", 2)
                th = self.number(wd.get("thickness", 0.15), f"{wp}.thickness", lo=0, lo_open=True)
                ht = self.number(wd.get("height", 2.5), f"{wp}.height", lo=0, lo_open=True)
            else:
                pts, th, ht = self.points(wd, wp, 2), 0.15, 2.5
            walls.append(Wall(pts, th, ht))
        regions: dict[str, Polygon] = {}
        raw_regions = d.get("regions", {}) or {}
        if not isinstance(raw_regions, Mapping):
            raise self.fail(f"{path}.regions", "expected a mapping of name to polygon")
        for rn, rv in raw_regions.items():
            rp = f"{path}.regions.{rn}"
            if not isinstance(rn, str) or not _is_identifier(rn):
                raise self.fail(rp, "region names must be identifiers ([A-Za-z_][A-Za-z0-9_]*)")
            if is_reserved_word(rn):
                raise self.fail(rp, f"{rn!r} is an LTL operator or constant; rename the region")
            regions[rn] = self.polygon(rv, rp)
        terrain = tuple(self.stairs(t, f"{path}.terrain[{i}]")
                        for i, t in enumerate(d.get("terrain", []) or []))
        furniture = []
        for i, fd in enumerate(d.get("furniture", []) or []):
            fp = f"{path}.furniture[{i}]"
            fd = self.mapping(fd, fp, ["box", "height", "yaw"], ["box"])
            b = self.point(fd["box"], f"{fp}.box", 4)
            if b[2] <= 0 or b[3] <= 0:
                raise self.fail(f"{fp}.box", "sizes must be > 0")
            furniture.append(Furniture((b[0], b[1]), (b[2], b[3]),
                                       self.number(fd.get("height", 0.8), f"{fp}.height", lo=0,
                                                   lo_open=True),
                                       self.number(fd.get("yaw", 0.0), f"{fp}.yaw")))
        return WorldMap((w, h), tuple(walls), regions, terrain, tuple(furniture))

    def stairs(self, d: Any, path: str) -> Stairs:
        d = self.mapping(d, path, ["type", "polygon", "steps", "rise", "direction", "profile"],
                         ["type", "polygon", "steps", "rise", "direction"])
        if d["type"] != "stairs":
            raise self.fail(f"{path}.type", f"unknown terrain type {d['type']!r}; known: stairs")
        poly = self.polygon(d["polygon"], f"{path}.polygon")
        steps = self.integer(d["steps"], f"{path}.steps", lo=1)
        rise = self.number(d["rise"], f"{path}.rise", lo=0, lo_open=True, hi=0.3)
        dx, dy = self.xy(d["direction"], f"{path}.direction")
        norm = math.hypot(dx, dy)
        if norm < 1e-9:
            raise self.fail(f"{path}.direction", "must be a non-zero vector")
        dx, dy = dx / norm, dy / norm
        profile = d.get("profile", "up_down")
        if profile not in ("up_down", "up"):
            raise self.fail(f"{path}.profile", f"unknown profile {profile!r}; known: up_down, up")
        coords = list(poly.exterior.coords)[:-1]
        if len(coords) != 4 or abs(poly.minimum_rotated_rectangle.area - poly.area) > 1e-6:
            raise self.fail(f"{path}.polygon", "stairs must be a rectangle")
        parallel = False
        for a, b in zip(coords, coords[1:] + coords[:1], strict=True):
            ex, ey = b[0] - a[0], b[1] - a[1]
            el = math.hypot(ex, ey)
            if abs(abs(ex * dx + ey * dy) / el - 1.0) < 1e-3:
                parallel = True
        if not parallel:
            raise self.fail(f"{path}.direction",
                            "does not match the polygon: it must run along one of its edges")
        return Stairs(tuple((float(x), float(y)) for x, y in coords), steps, rise, (dx, dy),
                      profile)

    def shape(self, v: Any, path: str) -> Shape:
        if v == "person":
            return PersonShape()
        if isinstance(v, Mapping) and len(v) == 1:
            (kind, val), = v.items()
            if kind == "cylinder":
                r, h = self.point(val, f"{path}.cylinder", 2)
                if r <= 0 or h <= 0:
                    raise self.fail(f"{path}.cylinder", "radius and height must be > 0")
                return CylinderShape(r, h)
            if kind == "box":
                sx, sy, sz = self.point(val, f"{path}.box", 3)
                if min(sx, sy, sz) <= 0:
                    raise self.fail(f"{path}.box", "sizes must be > 0")
                return BoxShape((sx, sy, sz))
            if kind == "person":
                h, r = self.point(val, f"{path}.person", 2)
                return PersonShape(h, r)
        raise self.fail(path, f"unknown shape {v!r}; known: person, {{cylinder: [radius, height]}},"
                              " {box: [sx, sy, sz]}")

    def motion(self, v: Any, path: str, world: WorldMap) -> Motion:
        if v is None:
            return StaticMotion()
        d = self.mapping(v, path, ["type", "waypoints", "speed", "pause", "keyframes"], ["type"])
        kind = d["type"]
        if kind == "static":
            return StaticMotion()
        if kind == "patrol":
            self.mapping(d, path, ["type", "waypoints", "speed", "pause"],
                         ["waypoints", "speed"])
            wps = self.points(d["waypoints"], f"{path}.waypoints", 2)
            for i, p in enumerate(wps):
                if not (0 <= p[0] <= world.size[0] and 0 <= p[1] <= world.size[1]):
                    raise self.fail(f"{path}.waypoints[{i}]", "outside the map")
            speed = self.number(d["speed"], f"{path}.speed", lo=0, lo_open=True, hi=3.0)
            pause = self.number(d.get("pause", 0.0), f"{path}.pause", lo=0)
            return PatrolMotion(wps, speed, pause)
        if kind == "script":
            self.mapping(d, path, ["type", "keyframes"], ["keyframes"])
            raw = d["keyframes"]
            if not isinstance(raw, Sequence) or isinstance(raw, str) or not raw:
                raise self.fail(f"{path}.keyframes", "expected a non-empty list of [t, x, y]")
            keys = tuple(self.point(k, f"{path}.keyframes[{i}]", 3) for i, k in enumerate(raw))
            for i in range(1, len(keys)):
                if keys[i][0] <= keys[i - 1][0]:
                    raise self.fail(f"{path}.keyframes[{i}]", "times must increase")
            return ScriptMotion(tuple((k[0], k[1], k[2]) for k in keys))
        raise self.fail(f"{path}.type", f"unknown motion {kind!r}; known: static, patrol, script")

    def position(self, v: Any, path: str, world: WorldMap) -> PositionSpec:
        if isinstance(v, Mapping):
            d = self.mapping(v, path, ["one_of", "in_region"])
            if len(d) != 1:
                raise self.fail(path, "give exactly one of one_of, in_region")
            if "one_of" in d:
                return PositionSpec(one_of=self.points(d["one_of"], f"{path}.one_of", 1))
            reg = self.string(d["in_region"], f"{path}.in_region")
            if reg not in world.regions:
                raise self.fail(f"{path}.in_region",
                                f"no region {reg!r} in map.regions ({', '.join(world.regions)})")
            return PositionSpec(in_region=reg)
        return PositionSpec(fixed=self.xy(v, path))

    def obj(self, d: Any, path: str, world: WorldMap) -> ObjectSpec:
        d = self.mapping(d, path, ["id", "class", "shape", "posture", "position", "present",
                                   "motion", "prior"], ["id", "class"])
        oid = self.string(d["id"], f"{path}.id")
        cls = self.string(d["class"], f"{path}.class")
        if not _is_identifier(cls) or (not cls[0].islower() and cls[0] != "_"):
            raise self.fail(f"{path}.class", "class names must match [a-z_][a-zA-Z0-9_]*")
        if is_reserved_word(cls):
            raise self.fail(f"{path}.class", f"{cls!r} is an LTL operator or constant; rename "
                                             "the class")
        if cls in world.regions:
            raise self.fail(f"{path}.class", f"class {cls!r} has the name of a region")
        shape = self.shape(d.get("shape", "person"), f"{path}.shape")
        posture = d.get("posture", "standing")
        if posture not in ("standing", "lying"):
            raise self.fail(f"{path}.posture", f"unknown posture {posture!r}; known: standing, "
                                               "lying")
        motion = self.motion(d.get("motion"), f"{path}.motion", world)
        if "position" not in d and isinstance(motion, StaticMotion):
            raise self.fail(f"{path}.position", "missing required key (static objects)")
        position = (self.position(d["position"], f"{path}.position", world) if "position" in d
                    else PositionSpec(fixed=(0.0, 0.0)))
        present = self.number(d.get("present", 1.0), f"{path}.present", lo=0.0, hi=1.0)
        prior = None
        if d.get("prior") is not None:
            pd = self.mapping(d["prior"], f"{path}.prior", ["position"], ["position"])
            prior = self.xy(pd["position"], f"{path}.prior.position")
        post: Posture = posture
        spec = ObjectSpec(oid, cls, shape, post, position, present, motion, prior)
        self.check_placement(spec, path, world)
        return spec

    def check_placement(self, spec: ObjectSpec, path: str, world: WorldMap) -> None:
        """Static candidate positions must be inside the map and clear of walls and furniture."""
        if not isinstance(spec.motion, StaticMotion):
            return
        pts: list[tuple[str, XY]] = []
        if spec.position.fixed is not None:
            pts.append((f"{path}.position", spec.position.fixed))
        for i, p in enumerate(spec.position.one_of or ()):
            pts.append((f"{path}.position.one_of[{i}]", p))
        r = footprint_radius(spec.shape, spec.posture) * 0.5
        checker = world.checker(0.0)
        for where, (x, y) in pts:
            if not (0 <= x <= world.size[0] and 0 <= y <= world.size[1]):
                raise self.fail(where, f"({x:g}, {y:g}) is outside the map")
            if checker.inflated.distance(Point(x, y)) < r:
                raise self.fail(where, f"({x:g}, {y:g}) is inside a wall or furniture")

    def robot(self, d: Any, path: str, world: WorldMap) -> RobotSpec:
        d = self.mapping(d, path, ["model", "start", "radius_m", "camera"])
        model = d.get("model", "kinematic")
        if model not in ("kinematic", "a1"):
            raise self.fail(f"{path}.model", f"unknown model {model!r}; known: kinematic, a1")
        x, y, yaw = self.point(d.get("start", [1.0, 1.0, 0.0]), f"{path}.start", 3)
        radius = self.number(d.get("radius_m", DEFAULT_RADIUS_M[model]), f"{path}.radius_m",
                             lo=0.0)
        if not world.checker(radius).point_free(x, y):
            raise self.fail(f"{path}.start", f"({x:g}, {y:g}) is inside an obstacle (or closer "
                                             f"than radius_m={radius:g} to one)")
        cd = self.mapping(d.get("camera", {}) or {}, f"{path}.camera",
                          ["width", "height", "fov_deg", "hz", "range_m"])
        cam = CameraSpec(
            self.integer(cd.get("width", 320), f"{path}.camera.width", lo=8),
            self.integer(cd.get("height", 240), f"{path}.camera.height", lo=8),
            self.number(cd.get("fov_deg", 70.0), f"{path}.camera.fov_deg", lo=1.0, hi=170.0),
            self.number(cd.get("hz", 10.0), f"{path}.camera.hz", lo=0, lo_open=True, hi=120.0),
            self.number(cd.get("range_m", 8.0), f"{path}.camera.range_m", lo=0, lo_open=True),
        )
        m: RobotModel = model
        return RobotSpec(m, (x, y, yaw), radius, cam)

    def task(self, d: Any, path: str, world: WorldMap) -> TaskSpec:
        d = self.mapping(d, path, ["formula", "reach_m", "cycles", "weights"], ["formula"])
        formula = self.string(d["formula"], f"{path}.formula")
        from vrpc.ltl import ConstrainedTask

        try:
            ct = ConstrainedTask.parse(formula)
        except SpecError as exc:
            raise self.fail(f"{path}.formula", str(exc)) from None
        for b in ct.bindings.values():
            for r in b.regions:
                if r not in world.regions:
                    raise self.fail(f"{path}.formula",
                                    f"{b.text}: the map has no region {r!r} "
                                    f"(regions: {', '.join(sorted(world.regions)) or 'none'})")
        reach = self.number(d.get("reach_m", 1.0), f"{path}.reach_m", lo=0, lo_open=True)
        cycles = self.integer(d.get("cycles", 1), f"{path}.cycles", lo=0)
        wd = self.mapping(d.get("weights", {}) or {}, f"{path}.weights", ["prefix", "suffix"])
        wp = self.number(wd.get("prefix", 1.0), f"{path}.weights.prefix", lo=0.0)
        ws = self.number(wd.get("suffix", 1.0), f"{path}.weights.suffix", lo=0.0)
        return TaskSpec(formula, reach, cycles, wp, ws)

    def limits(self, d: Any, path: str) -> Limits:
        d = self.mapping(d, path, ["max_time_s"])
        return Limits(self.number(d.get("max_time_s", 600.0), f"{path}.max_time_s", lo=0,
                                  lo_open=True))


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _kind(v: Any) -> str:
    if v is None:
        return "nothing"
    if isinstance(v, Mapping):
        return "a mapping"
    if isinstance(v, str):
        return f"the string {v!r}"
    if isinstance(v, Sequence):
        return f"a list of {len(v)}"
    return f"{type(v).__name__} {v!r}"


def _is_identifier(s: str) -> bool:
    return bool(s) and (s[0].isalpha() or s[0] == "_") and all(c.isalnum() or c == "_" for c in s)


def _closest(key: str, allowed: Sequence[str]) -> str | None:
    import difflib

    m = difflib.get_close_matches(key, list(allowed), n=1, cutoff=0.6)
    return m[0] if m else None
