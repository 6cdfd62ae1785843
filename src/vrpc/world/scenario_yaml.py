"""Loading scenarios: the YAML file of ``shared/DESIGN.md`` validated into a :class:`Scenario`.

Every unknown key and bad value raises :class:`~vrpc.errors.ScenarioError` naming its key path
(``objects[3].motion.speed``) and the file (the typed readers are :mod:`vrpc.world.yamlread`).
Scenarios are given by path or by the name of one bundled with vrpc (``hospital``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import Any

import yaml
from shapely.geometry import Point, Polygon

from vrpc.errors import ScenarioError, SpecError
from vrpc.ltl.lexer import is_reserved_word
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
    footprint_radius,
)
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
from vrpc.world.yamlread import YamlReader, is_identifier, value_kind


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
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ScenarioError(where, f"not valid YAML: {getattr(exc, 'problem', exc)}",
                            str(path)) from None
    except OSError as exc:
        raise ScenarioError("", f"cannot read: {exc.strerror}", str(path)) from None
    except UnicodeDecodeError as exc:
        raise ScenarioError("", f"not UTF-8 text (byte 0x{exc.object[exc.start]:02x} at offset "
                                f"{exc.start})", str(path)) from None
    return scenario_from_dict(data, source=str(path))


def scenario_from_dict(data: Any, source: str | None = None) -> Scenario:
    """Validate a parsed scenario document (see ``shared/DESIGN.md``).

    Raises:
        ScenarioError: naming the key path of the first bad value.
    """
    return _Loader(source).scenario(data)


class _Loader(YamlReader):
    """The sections of a scenario document, each read with the typed readers of its base."""

    def scenario(self, d: Any) -> Scenario:
        d = self.mapping(d, "", ["name", "map", "objects", "robot", "task", "limits",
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
        task = self.task(d["task"], "task", world)
        limits = self.limits(d.get("limits", {}) or {}, "limits")
        infeasible = (self.string(d["infeasible"], "infeasible")
                      if d.get("infeasible") is not None else None)
        return Scenario(name, world, objects, robot, task, limits, self.source, infeasible)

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
            if not isinstance(rn, str) or not is_identifier(rn):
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
        if not is_identifier(cls) or (not cls[0].islower() and cls[0] != "_"):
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
