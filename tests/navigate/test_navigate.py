"""Navigation: paths stay free, distances are path lengths, obstacles force detours."""

import itertools
import math

import numpy as np
import pytest

from vrpc.navigate import DynamicObstacle, Navigator
from vrpc.robot import Pose2D
from vrpc.world import Wall, WorldMap
from vrpc.world.geometry import box_polygon


def corridor_map() -> WorldMap:
    # a 10 x 6 room split by a wall at x = 5 with a 1.2 m doorway at y in [4.4, 5.6]
    walls = (
        Wall(((0, 0), (10, 0), (10, 6), (0, 6), (0, 0))),
        Wall(((5, 0), (5, 4.4))),
        Wall(((5, 5.6), (5, 6))),
    )
    return WorldMap((10.0, 6.0), walls, {"West": box_polygon((2.5, 3), (5, 6)),
                                         "East": box_polygon((7.5, 3), (5, 6))})


def test_path_is_collision_free_and_goes_through_the_door():
    m = corridor_map()
    nav = Navigator(m, 0.3)
    path = nav.plan((2.0, 1.0), (8.0, 1.0))
    assert path is not None
    checker = m.checker(0.3)
    for a, b in itertools.pairwise(path):
        assert checker.segment_free(a, b), (a, b)
    assert any(4.4 < p[1] < 5.6 and 4.0 < p[0] < 6.0 for p in path) or max(
        p[1] for p in path) > 4.4
    length = sum(math.dist(a, b) for a, b in itertools.pairwise(path))
    # the straight line is 6 m; through the door it is at least 2 * hypot(3, 3.4)
    assert length >= 2 * math.hypot(3.0, 3.4) - 0.3


def test_distance_field_matches_path_length_roughly():
    nav = Navigator(corridor_map(), 0.3)
    field = nav.distances_from(2.0, 1.0)
    d = nav.distance_at(field, 8.0, 1.0)
    path = nav.plan((2.0, 1.0), (8.0, 1.0))
    assert path is not None
    length = sum(math.dist(a, b) for a, b in itertools.pairwise(path))
    assert length <= d + 1e-6  # the field includes the clearance penalty (>= 1 per metre)
    assert d < 2.0 * length


def test_dynamic_obstacle_blocks_the_door():
    nav = Navigator(corridor_map(), 0.3)
    assert nav.plan((2.0, 1.0), (8.0, 1.0)) is not None
    blocked = nav.set_obstacles([DynamicObstacle((5.0, 5.0), 0.5, 100.0)], 0.0)
    assert not blocked  # no path yet
    assert nav.plan((2.0, 1.0), (8.0, 1.0)) is None
    # the obstacle expires
    nav.set_obstacles([DynamicObstacle((5.0, 5.0), 0.5, 1.0)], 2.0)
    assert nav.plan((2.0, 1.0), (8.0, 1.0)) is not None


def test_following_reaches_goal_without_collision():
    m = corridor_map()
    nav = Navigator(m, 0.3)
    pose = Pose2D(2.0, 1.0, math.pi / 2)
    dt = 0.1
    checker = m.checker(0.3)
    for _ in range(600):
        st = nav.command(pose, (8.0, 1.0), 0.0, 0.8)
        if st.reached:
            break
        assert not st.unreachable
        tw = st.twist
        assert tw.vx <= 0.8 + 1e-9
        yaw = pose.yaw + tw.wz * dt
        pose = Pose2D(pose.x + tw.vx * math.cos(yaw) * dt, pose.y + tw.vx * math.sin(yaw) * dt, yaw)
        assert checker.point_free(pose.x, pose.y)
    assert math.dist(pose.xy, (8.0, 1.0)) < 0.3


def test_following_with_drift_still_arrives():
    # a body that drifts sideways and under-turns (like a legged robot) still gets there
    m = corridor_map()
    nav = Navigator(m, 0.3)
    pose = Pose2D(2.0, 1.0, 0.0)
    rng = np.random.default_rng(3)
    dt = 0.1
    for _ in range(900):
        st = nav.command(pose, (8.0, 1.5), 0.0, 0.6)
        if st.reached:
            break
        tw = st.twist
        yaw = pose.yaw + 0.7 * tw.wz * dt + rng.normal(0, 0.01)
        drift = rng.normal(0.0, 0.03)
        pose = Pose2D(pose.x + tw.vx * math.cos(yaw) * dt - drift * math.sin(yaw),
                      pose.y + tw.vx * math.sin(yaw) * dt + drift * math.cos(yaw), yaw)
    assert math.dist(pose.xy, (8.0, 1.5)) < 0.35


def test_unreachable_goal_is_reported():
    m = corridor_map()
    nav = Navigator(m, 0.3)
    nav.set_obstacles([DynamicObstacle((5.0, 5.0), 0.6, 100.0)], 0.0)
    st = nav.command(Pose2D(2.0, 1.0, 0.0), (8.0, 1.0), 0.0, 1.0)
    assert st.unreachable and st.twist.vx == 0.0


@pytest.mark.parametrize("target", [(7.5, 3.0), (5.8, 5.0)])
def test_approach_point_within_reach_and_free(target):
    nav = Navigator(corridor_map(), 0.3)
    p = nav.approach_point(target, 1.0, (2.0, 1.0))
    assert p is not None
    assert math.dist(p, target) <= 1.0
    assert nav.is_free(*p)


def test_an_obstacle_between_two_waypoints_blocks_the_path():
    nav = Navigator(corridor_map(), 0.3)
    nav.command(Pose2D(1.0, 1.0, 0.0), (4.2, 3.8), 0.0, 0.5)
    assert len(nav.path) >= 2
    # the middle of the longest straight stretch, well away from both of its waypoints
    a, b = max(itertools.pairwise(nav.path), key=lambda ab: math.dist(*ab))
    assert math.dist(a, b) > 1.5
    mid = (0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]))
    assert all(math.dist(mid, p) > 0.6 for p in nav.path)
    assert nav.set_obstacles([DynamicObstacle(mid, 0.1, 100.0)], 0.0)
    # elsewhere in the room, it does not
    nav2 = Navigator(corridor_map(), 0.3)
    nav2.command(Pose2D(1.0, 1.0, 0.0), (4.2, 3.8), 0.0, 0.5)
    assert not nav2.set_obstacles([DynamicObstacle((1.0, 5.2), 0.1, 100.0)], 0.0)


def test_a_robot_shut_in_on_its_side_never_starts_beyond_the_wall() -> None:
    # the robot stands 0.75 m west of the wall at x = 5 (door at y in [4.4, 5.6]); every free
    # cell on its side within 1.6 m is shut (here by the task's forbidden cells; in generated
    # world 0 by a walker's predicted discs), while free cells 1.1 m away lie beyond the wall:
    # the start must not jump there (the "path" was a straight line through the wall)
    m = corridor_map()
    nav = Navigator(m, 0.3)
    here, goal = (4.25, 1.5), (5.9, 1.5)
    xs, ys = np.meshgrid(nav.grid.xs, nav.grid.ys)
    nav.set_forbidden((xs < 5.0) & (np.hypot(xs - here[0], ys - here[1]) < 1.6))
    i, j = nav.grid.nearest_free(nav.free_now(), *here)
    assert nav.grid.center(i, j)[0] > 5.0  # the plain nearest free cell is beyond the wall
    assert nav.plan(here, goal) is None  # no way from its own side
    assert nav.distance_at(nav.distances_from(*here), *goal) == math.inf
    nav.set_forbidden(np.zeros(nav.grid.shape, dtype=bool))
    path = nav.plan(here, goal)
    assert path is not None and max(p[1] for p in path) > 4.4  # by the door


def test_the_speed_near_a_sleeping_patient_is_cut_inside_its_keep_out_only():
    from vrpc.navigate.follow import pursuit_twist
    from vrpc.navigate.types import NavConfig

    cfg = NavConfig()
    pose = Pose2D(0.0, 0.0, 0.0)

    def speed(person: DynamicObstacle) -> float:
        return pursuit_twist(pose, (1.0, 0.0), 10.0, False, 0.3, [person], cfg).vx

    def disc(x: float, kind: str, moving: bool = False) -> DynamicObstacle:
        return DynamicObstacle((0.0, x), 0.5, 100.0, kind, keep_m=1.0, moving=moving)

    # 0.75 m outside the keep-out: a standing person (who may step closer) halves the speed;
    # a sleeping one leaves the walk's speed (the gait is the quiet one already)
    assert speed(disc(1.75, "person")) == pytest.approx(0.15)
    assert speed(disc(1.75, "lying_person")) == pytest.approx(0.3)
    assert speed(disc(1.75, "lying_person", moving=True)) == pytest.approx(0.15)
    # inside the keep-out (a target's, given way to reach) it is cut: 0.75 m in, to half
    assert speed(disc(0.25, "lying_person")) == pytest.approx(0.15)
    assert speed(disc(0.25, "person")) == pytest.approx(0.075)
    assert speed(disc(5.0, "person")) == pytest.approx(0.3)


def test_densify_cuts_each_segment_evenly_and_keeps_its_ends():
    """The path check samples what the robot will cross: every segment, ends included."""
    from vrpc.navigate.follow import densify

    rng = np.random.default_rng(2)
    for _ in range(200):
        pts = rng.random((int(rng.integers(2, 8)), 2)) * rng.choice([0.05, 1.0, 10.0])
        pts[1] = pts[0] if rng.random() < 0.2 else pts[1]  # a zero-length segment too
        step = 0.075
        want = [pts[:1]]
        for a, b in itertools.pairwise(pts):
            n = max(2, int(math.dist(a, b) / step) + 1)
            want.append(a + np.linspace(0.0, 1.0, n)[1:, None] * (b - a))
        got = densify(pts, step)
        assert np.array_equal(got, np.concatenate(want))
        gaps = np.hypot(*np.diff(got, axis=0).T)
        assert gaps.max() < 2 * step
    assert np.array_equal(densify(pts[:1], step), pts[:1])
