"""Depth evidence fused over frames: noisy outliers never close a corridor, real boxes do."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from vrpc.navigate import Navigator
from vrpc.navigate.occupancy import OccupancyGrid
from vrpc.perceive.camera import intrinsics_from_fov, look_at_pose
from vrpc.perceive.obstacles import DepthObstacles
from vrpc.perceive.synthetic import Box, SyntheticScene, render_frame
from vrpc.world.geometry import Wall
from vrpc.world.worldmap import WorldMap

K = intrinsics_from_fov(320, 240, 70)
WORLD = WorldMap((10.0, 4.0), (Wall(((0.0, 1.0), (10.0, 1.0))), Wall(((0.0, 3.0), (10.0, 3.0))),
                               Wall(((4.6, 1.0), (4.6, 3.0)))))
"""A corridor 2 m wide (walls at y = 1 and y = 3) that ends in a wall at x = 4.6."""


def _frames(box: Box | None, noise: float, n: int):
    scene = SyntheticScene()
    scene.add_wall((0.0, 1.0), (10.0, 1.0)).add_wall((0.0, 3.0), (10.0, 3.0))
    scene.add_wall((4.6, 1.0), (4.6, 3.0))
    if box is not None:
        scene.add(box)
    pose = look_at_pose((0.8, 2.0, 0.33), (6.0, 2.0, 0.33))
    rng = np.random.default_rng(7)
    for k in range(n):
        fr = render_frame(scene, K, pose, t=0.1 * k)
        d = fr.depth * (1.0 + noise * rng.standard_normal(fr.depth.shape)).astype(np.float32)
        yield fr.__class__(**{**fr.__dict__, "depth": d.astype(np.float32)})


def _corridor_open(nav: Navigator) -> bool:
    return nav.plan((0.8, 2.0), (3.9, 2.0)) is not None


def test_noisy_depth_outliers_never_close_the_corridor():
    obstacles, nav = DepthObstacles(WORLD), Navigator(WORLD, 0.3)
    outliers = 0
    for k, fr in enumerate(_frames(None, 0.05, 12)):
        raw = obstacles.evidence(fr, 0.0)  # ignoring the noise: outliers in the corridor
        assert raw is not None
        inside = (raw.hit_xy[:, 1] > 1.3) & (raw.hit_xy[:, 1] < 2.7) & (raw.hit_xy[:, 0] < 4.2)
        outliers += int(inside.sum())
        nav.set_depth_evidence(obstacles.evidence(fr, 0.05), 0.1 * k)
        assert _corridor_open(nav), k
        assert not nav.occupancy.occupied(0.1 * k)[9:18, 8:28].any()  # y 1.35-2.7, x 1.2-4.2
    assert outliers > 20  # the test has teeth: each frame shows outliers off the walls


def test_in_clean_depth_any_hit_is_an_obstacle_at_once():
    grid = OccupancyGrid((10, 10), 0.1)
    ev = SimpleNamespace(hit_xy=np.array([[0.55, 0.55]]), hit_z=np.full(1, 0.5),
                         free_xy=np.array([[0.55, 0.55]] * 20), free_z=np.full(20, 0.5),
                         noise_rel=0.0)
    grid.update(ev, 0.0)
    assert grid.occupied(0.0)[5, 5]  # a surface at a cell's edge beside rays passing the cell


def test_a_box_is_an_obstacle_from_its_second_frame():
    box = Box((3.0, 2.0, 0.25), (0.5, 0.5, 0.5))
    obstacles, nav = DepthObstacles(WORLD), Navigator(WORLD, 0.3)
    frames = list(_frames(box, 0.02, 3))
    cell = (int(2.0 / nav.grid.res), int(2.76 / nav.grid.res))  # the box's face, x = 2.75
    nav.set_depth_evidence(obstacles.evidence(frames[0], 0.02), 0.0)
    assert not nav.occupancy.occupied(0.0)[cell]  # one frame never decides
    nav.set_depth_evidence(obstacles.evidence(frames[1], 0.02), 0.1)
    assert nav.occupancy.occupied(0.1)[cell]
    assert not nav.is_free(2.8, 2.0)


def test_rays_over_a_low_box_do_not_clear_it():
    # a 0.3 m box: the rays above it reach the far wall, at other heights than the rays it stops
    box = Box((3.0, 2.0, 0.15), (0.4, 1.0, 0.3))
    obstacles, nav = DepthObstacles(WORLD), Navigator(WORLD, 0.3)
    for k, fr in enumerate(_frames(box, 0.0, 3)):
        nav.set_depth_evidence(obstacles.evidence(fr, 0.0), 0.1 * k)
    occ = nav.occupancy.occupied(0.2)
    row = int(2.0 / nav.grid.res)
    assert occ[row, int(2.7 / nav.grid.res):int(3.0 / nav.grid.res)].any()
    assert not nav.is_free(2.6, 2.0)


def test_an_obstacle_not_seen_again_is_dropped_after_the_memory():
    grid = OccupancyGrid((10, 10), 0.1)
    hit = SimpleNamespace(hit_xy=np.array([[0.55, 0.55]] * 3), hit_z=np.full(3, 0.5),
                          free_xy=np.zeros((0, 2)), free_z=np.zeros(0))
    grid.update(hit, 0.0)
    grid.update(hit, 0.1)
    assert grid.occupied(0.1)[5, 5]
    assert grid.occupied(1.5)[5, 5] and not grid.occupied(1.7)[5, 5]
    # seen through afterwards: free again without waiting for the memory
    grid.update(hit, 2.0)
    grid.update(hit, 2.1)
    free = SimpleNamespace(hit_xy=np.zeros((0, 2)), hit_z=np.zeros(0),
                           free_xy=np.array([[0.55, 0.55]] * 5), free_z=np.full(5, 0.5))
    for k in range(4):
        grid.update(free, 2.2 + 0.1 * k)
    assert not grid.occupied(2.5)[5, 5]


@pytest.mark.parametrize("hits", [1, 2])
def test_few_hits_among_many_passes_vote_free(hits: int):
    grid = OccupancyGrid((10, 10), 0.1)
    ev = SimpleNamespace(hit_xy=np.array([[0.55, 0.55]] * hits), hit_z=np.full(hits, 0.5),
                         free_xy=np.array([[0.55, 0.55]] * 20), free_z=np.full(20, 0.5),
                         noise_rel=0.02)
    for k in range(5):
        grid.update(ev, 0.1 * k)
    assert not grid.occupied(0.4).any() and grid.log_odds[5, 5] < 0


def test_depth_points_on_a_tracked_person_are_the_person_not_an_obstacle():
    # a person's body (a box 0.5 m wide) stands in the corridor; once the person is tracked,
    # the depth points inside the body's disc are left out and the cells under it forget
    # earlier hits, so the corridor behind a walker does not stay shut
    from vrpc.navigate.occupancy import BODY_RADIUS_M, standing_bodies
    from vrpc.world.knowledge import ObjectBelief

    body = Box((3.0, 2.0, 0.85), (0.5, 0.5, 1.7))
    frames = list(_frames(body, 0.0, 3))
    obstacles = DepthObstacles(WORLD)
    nav = Navigator(WORLD, 0.3)
    nav.set_depth_evidence(obstacles.evidence(frames[0], 0.0), 0.0)
    assert nav.depth_mask[nav.grid.cell(3.0, 2.0)]  # untracked: an obstacle like any other
    person = ObjectBelief("seen:person:1", "person", (3.05, 2.0), "seen", True, last_seen_s=0.1)
    lying = ObjectBelief("seen:person:2", "person", (1.5, 2.0), "seen", True, last_seen_s=0.1,
                         posture="lying")
    old = ObjectBelief("seen:person:3", "person", (2.0, 2.0), "seen", True, last_seen_s=-5.0)
    bodies = standing_bodies([person, lying, old], 0.1)
    assert bodies == [((3.05, 2.0), BODY_RADIUS_M)]  # not the lying one, not one long unseen
    nav.set_depth_evidence(obstacles.evidence(frames[1], 0.0), 0.1, bodies)
    assert not nav.depth_mask[nav.grid.cell(3.0, 2.0)]
    assert _corridor_open(nav)
    grid = OccupancyGrid(nav.grid.shape, nav.grid.res)
    ev = obstacles.evidence(frames[2], 0.0)
    grid.update(ev, 0.2, bodies)
    assert not grid.occupied(0.2).any()  # every hit was on the body
    grid.update(ev, 0.3)
    assert grid.occupied(0.3).any()  # the same frame without the track: the body is seen


def _at(x: float, y: float, n: int = 3, hit: bool = True) -> SimpleNamespace:
    pts, z = np.array([[x, y]] * n), np.full(n, 0.5)
    empty = (np.zeros((0, 2)), np.zeros(0))
    return SimpleNamespace(hit_xy=pts if hit else empty[0], hit_z=z if hit else empty[1],
                           free_xy=empty[0] if hit else pts, free_z=empty[1] if hit else z)


def test_a_thing_seen_on_two_looks_stays_while_the_camera_looks_away():
    grid = OccupancyGrid((10, 10), 0.1)
    memory = grid.config.steady_memory_s
    grid.update(_at(0.55, 0.55), 0.0)  # a glimpse: an obstacle, not yet a thing that stays
    assert grid.occupied(0.0)[5, 5] and not grid.steady(0.0)[5, 5]
    assert not grid.occupied(1.7)[5, 5]  # looked away: forgotten after the memory
    grid.update(_at(0.55, 0.55), 5.0)  # looked back: still there, never seen through
    assert grid.steady(5.0)[5, 5]
    assert grid.occupied(5.0 + memory - 1.0)[5, 5]  # kept while the camera looks away
    assert not grid.occupied(5.0 + memory + 1.0)[5, 5]
    # seen through between the looks: whatever stood there had gone; a new thing, a new run
    other = OccupancyGrid((10, 10), 0.1)
    other.update(_at(0.55, 0.55), 0.0)
    other.update(_at(0.55, 0.55, n=5, hit=False), 1.0)
    other.update(_at(0.55, 0.55), 5.0)
    assert other.occupied(5.0)[5, 5] and not other.steady(5.0)[5, 5]
    assert not other.occupied(6.7)[5, 5]
    # looks further apart than the steady memory are unrelated
    late = OccupancyGrid((10, 10), 0.1)
    late.update(_at(0.55, 0.55), 0.0)
    late.update(_at(0.55, 0.55), memory + 5.0)
    assert not late.steady(memory + 5.0)[5, 5]
