"""Loading scenarios: the YAML file of ``shared/DESIGN.md`` validated into a :class:`Scenario`.

Every unknown key and bad value raises :class:`~vrpc.errors.ScenarioError` naming its key path
(``objects[3].motion.speed``) and the file (the typed readers and the strict file reader are
:mod:`vrpc.world.yamlread`). Everything a run needs is checked here, at load time: numbers finite
and within the ranges a run can use, shapes and sizes, static objects, patrol waypoints and script
keyframes clear of walls and furniture (and walks between them too), regions with room for the
objects drawn in them, names that a task can write (no LTL operator or constant as a region or
class name), and every word of the task naming a region or a class. The ``faults:`` block is read
into :class:`~vrpc.world.faults.Faults`. Scenarios are given by path or by the name of one bundled
with vrpc (``hospital``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import Any, cast

from shapely.geometry import LineString, Polygon

from vrpc.errors import ScenarioError, SpecError
from vrpc.ltl.lexer import is_reserved_word
from vrpc.world.faults import FAULT_KEYS, FaultKey, Faults, read_faults
from vrpc.world.geometry import XY, Furniture, Wall
from vrpc.world.objects import (
    BoxShape,
    CylinderShape,
    Motion,
    ObjectSpec,
    PatrolMotion,
    PersonShape,
    PositionSpec,
    Posture,
    ScriptMotion,
    Shape,
    StaticMotion,
)
from vrpc.world.placement import check_motion, check_placement
from vrpc.world.scenario import (
    DEFAULT_RADIUS_M,
    CameraSpec,
    Limits,
    RobotModel,
    RobotSpec,
    Scenario,
    TaskSpec,
)
from vrpc.world.terrain import Stairs
from vrpc.world.worldmap import WorldMap
from vrpc.world.yamlread import YamlReader, is_identifier, read_yaml, value_kind

MAX_MAP_SIDE_M = 500.0
"""The largest map side [m] (the navigator's grid is 0.15 m: 11 million cells)."""
MAX_CAMERA_PX = 4096
"""The largest camera image side [px]."""
MAX_TIME_S = 86_400.0
"""The longest simulated time limit [s] (a day)."""
MAX_SPEED_MPS = 3.0
"""The fastest a moving object may walk [m/s] (a running person)."""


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
    return scenario_from_dict(read_yaml(path), source=str(path))


def scenario_from_dict(data: Any, source: str | None = None) -> Scenario:
    """Validate a parsed scenario document (see ``shared/DESIGN.md``).

    Raises:
        ScenarioError: naming the key path of the first bad value.
    """
    return _Loader(source).scenario(data)


class _Loader(YamlReader):
    """The sections of a scenario document, each read with the typed readers of its base."""

    def scenario(self, d: Any) -> Scenario:
        d = self.mapping(d, "", ["name", "map", "objects", "robot", "task", "limits", "faults",
                                 "infeasible"], ["name", "map", "task"])
        name = self.string(d["name"], "name")
        world = self.world_map(d["map"], "map")
        raw_objects = d.get("objects", []) or []
        if not isinstance(raw_objects, Sequence) or isinstance(raw_objects, str):
            raise self.fail("objects", f"expected a list, got {value_kind(raw_objects)}")
        objects = tuple(self.obj(o, f"objects[{i}]", world) for i, o in enumerate(raw_objects))
        seen: dict[str, int] = {}
        for i, o in enumerate(objects):
            if o.id in seen:
                raise self.fail(f"objects[{i}].id",
                                f"duplicate id {o.id!r} (also objects[{seen[o.id]}])")
            seen[o.id] = i
        robot = self.robot(d.get("robot", {}) or {}, "robot", world)
        task = self.task(d["task"], "task", world, frozenset(o.cls for o in objects))
        limits = self.limits(d.get("limits", {}) or {}, "limits")
        faults = self.faults(d.get("faults", {}) or {}, "faults")
        infeasible = (self.string(d["infeasible"], "infeasible")
                      if d.get("infeasible") is not None else None)
        return Scenario(name, world, objects, robot, task, limits, self.source, faults,
                        infeasible)

    def faults(self, d: Any, path: str) -> Faults:
        d = self.mapping(d, path, list(FAULT_KEYS))

        def number(v: object, where: str, key: FaultKey) -> float:
            x = self.number(v, where, lo=key.lo, hi=key.hi)
            if key.hi_open and x >= key.hi:
                raise self.fail(where, f"must be < {key.hi:g}, got {x:g}")
            return x

        return read_faults(d, number, path)

    def world_map(self, d: Any, path: str) -> WorldMap:
        d = self.mapping(d, path, ["size", "walls", "regions", "terrain", "furniture"], ["size"])
        w, h = self.point(d["size"], f"{path}.size", 2)
        if not (0 < w <= MAX_MAP_SIDE_M and 0 < h <= MAX_MAP_SIDE_M):
            raise self.fail(f"{path}.size", f"width and height must be > 0 and <= "
                                            f"{MAX_MAP_SIDE_M:g} m, got [{w:g}, {h:g}]")
        size = (w, h)
        walls = []
        for i, wd in enumerate(self.sequence(d.get("walls"), f"{path}.walls")):
            wp = f"{path}.walls[{i}]"
            if isinstance(wd, Mapping):
                wd = self.mapping(wd, wp, ["points", "thickness", "height"], ["points"])
                pp = f"{wp}.points"
                pts = self.points(wd["points"], pp, 2)
                th = self.number(wd.get("thickness", 0.15), f"{wp}.thickness", lo=0, lo_open=True,
                                 hi=min(w, h))
                ht = self.number(wd.get("height", 2.5), f"{wp}.height", lo=0, lo_open=True,
                                 hi=50.0)
            else:
                pp = wp
                pts, th, ht = self.points(wd, wp, 2), 0.15, 2.5
            for k, p in enumerate(pts):
                self.on_map(p, f"{pp}[{k}]", size)
            if LineString(pts).length <= 0:
                raise self.fail(pp, "the wall has no length (all points are the same)")
            walls.append(Wall(pts, th, ht))
        regions: dict[str, Polygon] = {}
        raw_regions = d.get("regions", {}) or {}
        if not isinstance(raw_regions, Mapping):
            raise self.fail(f"{path}.regions", "expected a mapping of name to polygon")
        for rn, rv in raw_regions.items():
            rp = f"{path}.regions.{rn}"
            if not isinstance(rn, str) or not is_identifier(rn):
                raise self.fail(rp, "region names must be identifiers ([A-Za-z_][A-Za-z0-9_]*)")
            if is_reserved_word(rn):
                raise self.fail(rp, f"{rn!r} is an LTL operator or constant; rename the region")
            regions[rn] = self.polygon(rv, rp)
            self.within_map(regions[rn], rp, size)
        terrain = tuple(self.stairs(t, f"{path}.terrain[{i}]", size)
                        for i, t in enumerate(self.sequence(d.get("terrain"), f"{path}.terrain")))
        furniture = []
        for i, fd in enumerate(self.sequence(d.get("furniture"), f"{path}.furniture")):
            fp = f"{path}.furniture[{i}]"
            fd = self.mapping(fd, fp, ["box", "height", "yaw"], ["box"])
            b = self.point(fd["box"], f"{fp}.box", 4)
            if not (0 < b[2] <= w and 0 < b[3] <= h):
                raise self.fail(f"{fp}.box", "sizes must be > 0 and fit the map")
            self.on_map((b[0], b[1]), f"{fp}.box", size)
            furniture.append(Furniture((b[0], b[1]), (b[2], b[3]),
                                       self.number(fd.get("height", 0.8), f"{fp}.height", lo=0,
                                                   lo_open=True, hi=50.0),
                                       self.number(fd.get("yaw", 0.0), f"{fp}.yaw")))
        return WorldMap((w, h), tuple(walls), regions, terrain, tuple(furniture))

    def stairs(self, d: Any, path: str, size: XY) -> Stairs:
        d = self.mapping(d, path, ["type", "polygon", "steps", "rise", "direction", "profile"],
                         ["type", "polygon", "steps", "rise", "direction"])
        if d["type"] != "stairs":
            raise self.fail(f"{path}.type", f"unknown terrain type {d['type']!r}; known: stairs")
        poly = self.polygon(d["polygon"], f"{path}.polygon")
        self.within_map(poly, f"{path}.polygon", size)
        steps = self.integer(d["steps"], f"{path}.steps", lo=1, hi=200)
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
                if not (0 < r <= 10 and 0 < h <= 10):
                    raise self.fail(f"{path}.cylinder", "radius and height must be > 0 and <= 10 "
                                                        "m")
                return CylinderShape(r, h)
            if kind == "box":
                sx, sy, sz = self.point(val, f"{path}.box", 3)
                if min(sx, sy, sz) <= 0 or max(sx, sy, sz) > 20:
                    raise self.fail(f"{path}.box", "sizes must be > 0 and <= 20 m")
                return BoxShape((sx, sy, sz))
            if kind == "person":
                h, r = self.point(val, f"{path}.person", 2)
                if not (0.3 <= h <= 2.5 and 0.05 <= r <= 0.6 and 2 * r < h):
                    raise self.fail(f"{path}.person", f"expected [height, radius] with height in "
                                    f"[0.3, 2.5] m, radius in [0.05, 0.6] m and radius < height / "
                                    f"2, got [{h:g}, {r:g}]")
                return PersonShape(h, r)
        raise self.fail(path, f"unknown shape {_short(v)}; known: person, {{person: [height, "
                              "radius]}, {cylinder: [radius, height]}, {box: [sx, sy, sz]}")

    def motion(self, v: Any, path: str, world: WorldMap) -> Motion:
        if v is None:
            return StaticMotion()
        d = self.mapping(v, path, ["type", "waypoints", "speed", "pause", "keyframes", "yields"],
                         ["type"])
        kind = d["type"]
        if kind == "static":
            return StaticMotion()
        if kind == "patrol":
            self.mapping(d, path, ["type", "waypoints", "speed", "pause", "yields"],
                         ["waypoints", "speed"])
            wps = self.points(d["waypoints"], f"{path}.waypoints", 2)
            for i, p in enumerate(wps):
                if not (0 <= p[0] <= world.size[0] and 0 <= p[1] <= world.size[1]):
                    raise self.fail(f"{path}.waypoints[{i}]", "outside the map")
            speed = self.number(d["speed"], f"{path}.speed", lo=0, lo_open=True,
                                hi=MAX_SPEED_MPS)
            pause = self.number(d.get("pause", 0.0), f"{path}.pause", lo=0, hi=MAX_TIME_S)
            return PatrolMotion(wps, speed, pause, self.flag(d, "yields", path))
        if kind == "script":
            self.mapping(d, path, ["type", "keyframes", "yields"], ["keyframes"])
            raw = d["keyframes"]
            if not isinstance(raw, Sequence) or isinstance(raw, str) or not raw:
                raise self.fail(f"{path}.keyframes", "expected a non-empty list of [t, x, y]")
            keys = tuple(self.point(k, f"{path}.keyframes[{i}]", 3) for i, k in enumerate(raw))
            for i, k in enumerate(keys):
                self.on_map((k[1], k[2]), f"{path}.keyframes[{i}]", world.size)
                if k[0] < 0:
                    raise self.fail(f"{path}.keyframes[{i}]", f"time must be >= 0, got {k[0]:g}")
            for i in range(1, len(keys)):
                if keys[i][0] <= keys[i - 1][0]:
                    raise self.fail(f"{path}.keyframes[{i}]", "times must increase")
                v = math.dist(keys[i][1:], keys[i - 1][1:]) / (keys[i][0] - keys[i - 1][0])
                if v > MAX_SPEED_MPS:
                    raise self.fail(f"{path}.keyframes[{i}]", f"reached at {v:.3g} m/s; objects "
                                    f"move at most {MAX_SPEED_MPS:g} m/s")
            return ScriptMotion(tuple((k[0], k[1], k[2]) for k in keys),
                                self.flag(d, "yields", path))
        raise self.fail(f"{path}.type", f"unknown motion {_short(kind)}; known: static, patrol, "
                                        "script")

    def position(self, v: Any, path: str, world: WorldMap) -> PositionSpec:
        if isinstance(v, Mapping):
            d = self.mapping(v, path, ["one_of", "in_region"])
            if len(d) != 1:
                raise self.fail(path, "give exactly one of one_of, in_region")
            if "one_of" in d:
                return PositionSpec(one_of=self.points(d["one_of"], f"{path}.one_of", 1))
            if not isinstance(d["in_region"], str):
                raise self.fail(f"{path}.in_region", f"expected a region name, got "
                                                     f"{value_kind(d['in_region'])}")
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
        if not is_identifier(cls) or (not cls[0].islower() and cls[0] != "_"):
            raise self.fail(f"{path}.class", "class names must match [a-z_][a-zA-Z0-9_]*")
        if is_reserved_word(cls):
            raise self.fail(f"{path}.class", f"{cls!r} is an LTL operator or constant; rename "
                                             "the class")
        if cls in world.regions:
            raise self.fail(f"{path}.class", f"class {cls!r} has the name of a region")
        shape = self.shape(d.get("shape", "person"), f"{path}.shape")
        posture = d.get("posture", "standing")
        if not isinstance(posture, str) or posture not in ("standing", "lying"):
            raise self.fail(f"{path}.posture", f"unknown posture {_short(posture)}; known: "
                                               "standing, lying")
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
            self.on_map(prior, f"{path}.prior.position", world.size)
        post = cast(Posture, posture)
        spec = ObjectSpec(oid, cls, shape, post, position, present, motion, prior)
        check_placement(self, spec, path, world)
        check_motion(self, spec, path, world)
        return spec

    def robot(self, d: Any, path: str, world: WorldMap) -> RobotSpec:
        d = self.mapping(d, path, ["model", "start", "radius_m", "camera"])
        model = d.get("model", "kinematic")
        if not isinstance(model, str) or model not in ("kinematic", "a1"):
            raise self.fail(f"{path}.model", f"unknown model {_short(model)}; known: kinematic, "
                                             "a1")
        x, y, yaw = self.point(d.get("start", [1.0, 1.0, 0.0]), f"{path}.start", 3)
        radius = self.number(d.get("radius_m", DEFAULT_RADIUS_M[model]), f"{path}.radius_m",
                             lo=0.0, hi=2.0)
        if not world.checker(radius).point_free(x, y):
            raise self.fail(f"{path}.start", f"({x:g}, {y:g}) is inside an obstacle (or closer "
                                             f"than radius_m={radius:g} to one)")
        cd = self.mapping(d.get("camera", {}) or {}, f"{path}.camera",
                          ["width", "height", "fov_deg", "hz", "range_m"])
        cam = CameraSpec(
            self.integer(cd.get("width", 320), f"{path}.camera.width", lo=8, hi=MAX_CAMERA_PX),
            self.integer(cd.get("height", 240), f"{path}.camera.height", lo=8, hi=MAX_CAMERA_PX),
            self.number(cd.get("fov_deg", 70.0), f"{path}.camera.fov_deg", lo=1.0, hi=170.0),
            self.number(cd.get("hz", 10.0), f"{path}.camera.hz", lo=0.1, hi=120.0),
            self.number(cd.get("range_m", 8.0), f"{path}.camera.range_m", lo=0.1, hi=100.0),
        )
        m = cast(RobotModel, model)
        return RobotSpec(m, (x, y, yaw), radius, cam)

    def task(self, d: Any, path: str, world: WorldMap, classes: frozenset[str]) -> TaskSpec:
        d = self.mapping(d, path, ["formula", "reach_m", "cycles", "weights"], ["formula"])
        formula = self.string(d["formula"], f"{path}.formula")
        from vrpc.ltl import ConstrainedTask, atoms, unsplit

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
        for prop in sorted(atoms(ct.formula)):
            if prop not in ct.bindings and prop not in world.regions and prop not in classes:
                word = unsplit(formula, prop)
                hint = f'; did you mean "{word}" (quoted)?' if word else ""
                raise self.fail(f"{path}.formula",
                                f"proposition {prop!r} is neither a region of the map "
                                f"({', '.join(sorted(world.regions)) or 'none'}) nor an object "
                                f"class ({', '.join(sorted(classes)) or 'none'}){hint}")
        reach = self.number(d.get("reach_m", 1.0), f"{path}.reach_m", lo=0, lo_open=True,
                            hi=math.hypot(*world.size))
        cycles = self.integer(d.get("cycles", 1), f"{path}.cycles", lo=0, hi=1000)
        wd = self.mapping(d.get("weights", {}) or {}, f"{path}.weights", ["prefix", "suffix"])
        wp = self.number(wd.get("prefix", 1.0), f"{path}.weights.prefix", lo=0.0, hi=1e6)
        ws = self.number(wd.get("suffix", 1.0), f"{path}.weights.suffix", lo=0.0, hi=1e6)
        if wp == 0 and ws == 0:
            raise self.fail(f"{path}.weights", "at least one weight must be > 0")
        return TaskSpec(formula, reach, cycles, wp, ws)

    def limits(self, d: Any, path: str) -> Limits:
        d = self.mapping(d, path, ["max_time_s"])
        return Limits(self.number(d.get("max_time_s", 600.0), f"{path}.max_time_s", lo=0,
                                  lo_open=True, hi=MAX_TIME_S))


def _short(v: Any) -> str:
    """``v`` for an error message, cut to one short line."""
    text = repr(v)
    return text if len(text) <= 60 else text[:57] + "..."
