"""Pose correction against the prior map, on frames the simulator renders in small worlds."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import pytest

from vrpc.errors import RenderError
from vrpc.perceive.localize import Correction, MapLocalizer
from vrpc.robot import Twist
from vrpc.world import Scenario, scenario_from_dict

sim = pytest.importorskip("vrpc.sim")

CAMERA = {"width": 128, "height": 96, "fov_deg": 70, "hz": 10, "range_m": 8.0}


def _world(walls: list[Any], size: tuple[float, float], start: tuple[float, float, float],
           furniture: list[dict[str, Any]] | None = None) -> Scenario:
    return scenario_from_dict({
        "name": "test_localize",
        "map": {"size": list(size), "walls": walls,
                "regions": {"All": [[0, 0], [size[0], 0], [size[0], size[1]], [0, size[1]]]},
                "furniture": furniture or []},
        "objects": [],
        "robot": {"model": "kinematic", "start": list(start), "radius_m": 0.3, "camera": CAMERA},
        "task": {"formula": "F All"},
    })


def _body(scn: Scenario, odometry: Any) -> Any:
    cfg = sim.KinematicConfig(channels=("depth",), odometry=odometry)
    try:
        return sim.KinematicBase(scn, config=cfg)
    except RenderError as exc:  # pragma: no cover - machines without headless GL
        pytest.skip(f"no headless rendering: {exc}")


def _drive(body: Any, loc: MapLocalizer, legs: list[tuple[Twist, float]]) -> tuple[float, float]:
    """Drive the legs; the largest position error of the raw and of the corrected pose [m]."""
    raw_err = fixed_err = 0.0
    for twist, duration in legs:
        for _ in range(round(duration / 0.1)):
            body.act(twist, "trot")
            body.step(0.1)
            frame = body.sense()
            fixed = loc.apply(frame)
            truth = body.pose.xy
            raw_err = max(raw_err, math.dist(frame.pose.xy, truth))
            fixed_err = max(fixed_err, math.dist(fixed.pose.xy, truth))
    return raw_err, fixed_err


def test_a_drifting_odometry_is_held_to_the_map_by_its_walls() -> None:
    # two rooms joined by a 1 m door; the robot walks a loop through it with a bad odometry
    walls = [{"points": [[0, 0], [12, 0], [12, 7], [0, 7], [0, 0]]},
             {"points": [[6, 0], [6, 3]]}, {"points": [[6, 4], [6, 7]]}]
    scn = _world(walls, (12.0, 7.0), (2.0, 3.5, 0.0))
    odo = sim.OdometryConfig(drift=0.04, yaw_scale=0.04, seed=1)
    body = _body(scn, odo)
    with body:
        loc = MapLocalizer(scn.map)
        legs = [(Twist(0.6, 0.0, 0.0), 12.0), (Twist(0.0, 0.0, 0.8), 3.9),
                (Twist(0.6, 0.0, 0.0), 10.0), (Twist(0.0, 0.0, -0.8), 2.0)]
        raw, fixed = _drive(body, loc, legs)
        assert raw > 0.25  # the odometry alone drifted off by a door frame's clearance
        assert fixed < 0.06
        assert loc.accepted > 50


def test_a_featureless_corridor_corrects_only_across_it() -> None:
    # a corridor 40 m long seen from its middle: the walls fix y and the heading, never x
    walls = [{"points": [[0, 0], [40, 0]]}, {"points": [[0, 2], [40, 2]]}]
    scn = _world(walls, (40.0, 2.0), (20.0, 1.0, 0.0))
    body = _body(scn, sim.OdometryConfig.exact())
    with body:
        loc = MapLocalizer(scn.map)
        loc.correction = Correction(0.3, 0.15, 0.0)  # believed 0.3 m along, 0.15 m across
        for _ in range(30):
            body.step(0.1)
            loc.apply(body.sense())
        assert loc.last is not None and loc.last.constrained == 2
        assert abs(loc.correction.dy) < 0.02
        assert loc.correction.dx == pytest.approx(0.3, abs=0.02)


def test_a_box_the_map_does_not_know_does_not_pull_the_pose() -> None:
    # the world has a box in front of the robot that the mind's map lacks; exact odometry
    walls = [{"points": [[0, 0], [10, 0], [10, 6], [0, 6], [0, 0]]}]
    box = {"box": [4.0, 3.0, 0.8, 1.6], "height": 1.0}
    world = _world(walls, (10.0, 6.0), (1.5, 3.0, 0.0), furniture=[box])
    prior = dataclasses.replace(world.map, furniture=())
    body = _body(world, sim.OdometryConfig.exact())
    with body:
        loc = MapLocalizer(prior)
        _, fixed = _drive(body, loc, [(Twist(0.0, 0.0, 0.4), 6.0)])
        assert fixed < 0.03
