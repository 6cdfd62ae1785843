"""Rendering: bundled scenarios from all views, depth geometry, segmentation, channels, seeds."""

from __future__ import annotations

import math
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import mujoco
import numpy as np
import pytest
from shapely.geometry import LineString, Point
from shapely.ops import unary_union

from tests.sim_scenes import room
from vrpc.cli import main
from vrpc.robot import NO_OBJECT, CameraIntrinsics, Pose2D
from vrpc.sim import (
    CameraMount,
    Renderer,
    SimWorld,
    camera_pose,
    compile_world,
    project,
    render_view,
    top_view,
)
from vrpc.world import bundled_scenarios, load_scenario


def _ray_distance(obstacles, x: float, y: float, heading: float, far: float = 100.0) -> float:
    ray = LineString([(x, y), (x + far * math.cos(heading), y + far * math.sin(heading))])
    hit = ray.intersection(obstacles)
    if hit.is_empty:
        return math.inf
    return float(Point(x, y).distance(hit))


@pytest.mark.parametrize("name", bundled_scenarios())
def test_bundled_scenario_renders_from_all_views(name: str) -> None:
    scn = load_scenario(name)
    world = SimWorld(compile_world(scn, scn.episode(0)))
    cam = scn.robot.camera
    start = Pose2D(*scn.robot.start)
    # Top view fine enough that the thinnest wall is 1.5 pixels wide.
    thinnest = min((w.thickness for w in scn.map.walls), default=1.0)
    top_h = min(480, max(160, math.ceil(1.5 * (scn.map.size[1] + 1.0) / thinnest)))
    with Renderer(world, max(cam.width, 2 * top_h, 320), max(cam.height, top_h, 240)) as r:
        # Robot view: not blank, and the centre column's depth is the distance along the optical
        # axis to the first wall or furniture that the 2-D ray from the camera meets.
        robot = render_view(r, "robot", start, channels=("rgb", "depth", "segmentation"))
        assert robot.rgb is not None and robot.depth is not None and robot.segmentation is not None
        assert robot.rgb.shape == (cam.height, cam.width, 3) and robot.rgb.std() > 5.0
        mount = CameraMount()
        pose = camera_pose(start.x, start.y, scn.map.height_at(start.x, start.y), start.yaw, mount)
        intr = CameraIntrinsics.from_fov(cam.width, cam.height, cam.fov_deg, cam.range_m)
        row, col = cam.height // 2, cam.width // 2
        off = math.atan2(col + 0.5 - intr.cx, intr.fx)  # pixel centre's angle right of the axis
        # What the level centre ray meets: walls and furniture taller than the camera; lower
        # furniture and stairs may be seen over (or hit), so they only bound the depth.
        cam_z = pose[2, 3]
        tall = [w.polygon() for w in scn.map.walls if w.height > cam_z + 0.05]
        tall += [f.polygon() for f in scn.map.furniture if f.height > cam_z + 0.05]
        low = [f.polygon() for f in scn.map.furniture if f.height <= cam_z + 0.05]
        low += [st.shape for st in scn.map.terrain]
        heading = start.yaw - off
        dist = _ray_distance(unary_union(tall), pose[0, 3], pose[1, 3], heading)
        blocked = _ray_distance(unary_union(low), pose[0, 3], pose[1, 3], heading) < dist
        expected = dist * math.cos(off)
        d = robot.depth[row, col]
        if robot.segmentation[row, col] == NO_OBJECT and expected < cam.range_m - 0.05:
            if blocked:
                assert d <= expected + 0.01
            else:
                assert d == pytest.approx(expected, abs=0.01)
        elif expected > cam.range_m + 0.05 and not blocked:
            assert np.isnan(d) or robot.segmentation[row, col] != NO_OBJECT

        # Top view: walls where the map has them (their tops at wall height), floor elsewhere.
        top = render_view(r, "top", start, height_px=top_h, channels=("rgb", "depth"))
        assert top.rgb is not None and top.depth is not None and top.rgb.std() > 5.0
        tv = top_view(scn.map, top_h)
        assert top.depth.shape == (tv.height, tv.width)
        altitude = tv.pose[2, 3]
        checked = 0
        for wall in scn.map.walls:
            for (ax, ay), (bx, by) in wall.segments():
                mx, my = (ax + bx) / 2.0, (ay + by) / 2.0
                i, j = tv.pixel_of(mx, my)
                # the wall's top is in the 3×3 pixels around the midpoint (a taller wall
                # crossing there would show instead)
                patch = top.depth[max(i - 1, 0):i + 2, max(j - 1, 0):j + 2]
                assert np.nanmin(patch) <= altitude - wall.height + 0.02
                if wall.height >= max(w.height for w in scn.map.walls):
                    assert np.nanmin(patch) == pytest.approx(altitude - wall.height, abs=0.02)
                checked += 1
        assert checked == sum(len(w.points) - 1 for w in scn.map.walls)
        free = scn.map.checker(0.5)
        rng = np.random.default_rng(0)
        for _ in range(20):
            x, y = rng.uniform(0.0, scn.map.size[0]), rng.uniform(0.0, scn.map.size[1])
            near_obj = any(math.dist((x, y), o.start) < 1.5 for o in scn.episode(0).objects)
            near_robot = math.dist((x, y), start.xy) < 1.0
            if free.point_free(x, y) and not near_obj and not near_robot:
                i, j = tv.pixel_of(x, y)
                assert top.depth[i, j] == pytest.approx(altitude - scn.map.height_at(x, y),
                                                        abs=0.02)

        third = render_view(r, "third", start, height_px=120, channels=("rgb",))
        assert third.rgb is not None and third.rgb.shape == (120, 160, 3)
        assert third.rgb.std() > 5.0


@pytest.fixture(scope="module")
def room_renderer():
    scn = room([{"id": "can_1", "class": "can", "shape": {"cylinder": [0.3, 0.9]},
                 "position": [6.0, 3.0]},
                {"id": "box_1", "class": "crate", "shape": {"box": [0.6, 0.6, 0.6]},
                 "position": [4.0, 1.2]},
                {"id": "nurse_1", "class": "nurse", "shape": "person", "position": [7.0, 4.6]},
                {"id": "patient_1", "class": "patient", "shape": "person", "posture": "lying",
                 "position": [3.0, 4.8]}])
    world = SimWorld(compile_world(scn, scn.episode(0)))
    with Renderer(world, 160, 120) as r:
        yield scn, world, r


def _robot_images(scn, r, pose2d: Pose2D, channels=("rgb", "depth", "segmentation"),
                  mount: CameraMount | None = None):
    cam = scn.robot.camera
    mount = mount or CameraMount()
    pose = camera_pose(pose2d.x, pose2d.y, 0.0, pose2d.yaw, mount)
    im = r.render(pose, cam.width, cam.height, fovy_deg=cam.fov_deg, channels=channels,
                  range_m=cam.range_m)
    return pose, im


@pytest.mark.parametrize("yaw", [0.0, math.pi / 2, math.pi, -math.pi / 2])
def test_wall_depth_along_optical_axis_within_1cm(room_renderer, yaw: float) -> None:
    scn, _world, r = room_renderer
    x, y = 5.0, 3.0  # the room's centre, looking at one of the four walls head-on
    pose, im = _robot_images(scn, r, Pose2D(x, y, yaw), channels=("depth",),
                             mount=CameraMount(0.2, 0.0, 1.6, 0.0))
    assert im.rgb is None and im.segmentation is None and im.depth is not None
    cx, cy = pose[0, 3], pose[1, 3]
    inner = {0.0: 10.0 - 0.1 - cx, math.pi / 2: 6.0 - 0.1 - cy, math.pi: cx - 0.1,
             -math.pi / 2: cy - 0.1}[yaw]
    # The camera at 1.6 m sees only the wall (nothing stands that high on the way) in a window
    # around the centre; depth is along the optical axis, so it is constant over the flat wall.
    h, w = im.depth.shape
    window = im.depth[h // 2 - 5:h // 2 + 5, w // 2 - 10:w // 2 + 10]
    assert np.all(np.isfinite(window))
    np.testing.assert_allclose(window, inner, atol=0.01)


def test_beyond_range_and_sky_are_nan(room_renderer) -> None:
    scn, _world, r = room_renderer
    pose = camera_pose(1.0, 3.0, 0.0, 0.0, CameraMount(0.2, 0.0, 0.33, -30.0))  # looking up
    cam = scn.robot.camera
    im = r.render(pose, cam.width, cam.height, fovy_deg=cam.fov_deg, channels=("depth",),
                  range_m=3.0)
    assert im.depth is not None
    assert np.isnan(im.depth[0]).all()  # sky above the walls
    assert np.nanmax(im.depth) <= 3.0


def test_object_centres_project_to_their_segmentation(room_renderer) -> None:
    scn, world, r = room_renderer
    cam = scn.robot.camera
    intr = CameraIntrinsics.from_fov(cam.width, cam.height, cam.fov_deg, cam.range_m)
    centres = world.object_centers()
    classes = world.compiled.classes
    for i, obj in enumerate(world.objects):
        # Stand 2.5 m away, looking at the object, camera at its centre's height.
        ox, oy, oz = centres[i]
        seen = 0
        for heading in (0.0, 0.7, -0.9, 2.4):
            bx, by = ox - 2.5 * math.cos(heading), oy - 2.5 * math.sin(heading)
            if not scn.map.checker(0.3).point_free(bx, by):
                continue
            seen += 1
            mount = CameraMount(0.0, 0.0, oz, 0.0)
            pose, im = _robot_images(scn, r, Pose2D(bx, by, heading), mount=mount)
            uv, z = project(intr, pose, centres[i:i + 1])
            u, v = math.floor(uv[0, 0]), math.floor(uv[0, 1])
            assert 0 <= u < cam.width and 0 <= v < cam.height and z[0] > 0
            assert im.segmentation is not None and im.depth is not None
            assert im.segmentation[v, u] == i
            assert classes[i] == obj.cls
            assert im.depth[v, u] < z[0]  # the surface in front of the centre
        assert seen >= 2
    # Everything that is not an object is NO_OBJECT; no other values appear.
    assert set(np.unique(im.segmentation)) <= {NO_OBJECT, *range(len(world.objects))}


def test_only_requested_channels_are_rendered(room_renderer) -> None:
    scn, _world, r = room_renderer
    p = Pose2D(2.0, 3.0, 0.0)
    cases = {("rgb",): 1, ("depth",): 1, ("segmentation",): 1, ("depth", "segmentation"): 1,
             ("rgb", "depth"): 1, ("rgb", "depth", "segmentation"): 2, (): 0}
    full = _robot_images(scn, r, p)[1]
    for channels, passes in cases.items():
        before = r.passes
        _, im = _robot_images(scn, r, p, channels=channels)
        assert im.passes == passes and r.passes - before == passes
        for name in ("rgb", "depth", "segmentation"):
            got = getattr(im, name)
            if name in channels:
                np.testing.assert_array_equal(got, getattr(full, name))
            else:
                assert got is None
    with pytest.raises(ValueError, match="unknown channel"):
        r.render(np.eye(4), 8, 8, channels=("infrared",))  # type: ignore[arg-type]


def test_people_follow_their_scripts_within_1cm() -> None:
    scn = room([{"id": "walker", "class": "nurse", "shape": "person",
                 "motion": {"type": "patrol", "waypoints": [[2, 1.5], [8, 1.5], [8, 4.5]],
                            "speed": 0.7, "pause": 1.5}},
                {"id": "scripted", "class": "patient", "shape": "person", "posture": "lying",
                 "motion": {"type": "script", "keyframes": [[0, 6, 4], [5, 3, 4.5], [9, 3, 2]]}}],
               stairs=True)
    world = SimWorld(compile_world(scn, scn.episode(0)))
    for t in np.linspace(0.0, 40.0, 37):
        world.set_time(float(t))
        world.forward()
        for i, obj in enumerate(world.objects):
            x, y = obj.position_at(float(t))
            body = world.compiled.object_body[i]
            got = world.data.xpos[body]
            assert math.dist(got[:2], (x, y)) < 0.01
            assert got[2] == pytest.approx(scn.map.height_at(x, y), abs=1e-9)
        assert world.truth_positions()["walker"] == world.objects[0].position_at(float(t))


def test_top_view_shows_a_walking_person_where_the_script_puts_them() -> None:
    scn = room([{"id": "walker", "class": "nurse", "shape": "person",
                 "motion": {"type": "patrol", "waypoints": [[2, 1.5], [8, 1.5]], "speed": 1.0}}])
    world = SimWorld(compile_world(scn, scn.episode(0)))
    with Renderer(world, 200, 160) as r:
        tv = top_view(scn.map, 120)
        for t in (0.0, 2.5, 4.0, 9.0):
            world.set_time(t)
            im = r.render(tv.pose, tv.width, tv.height, channels=("segmentation",), camera="top",
                          ortho_extent_m=tv.extent_m)
            assert im.segmentation is not None
            i, j = tv.pixel_of(*world.objects[0].position_at(t))
            assert (im.segmentation[i - 1:i + 2, j - 1:j + 2] == 0).any()


def test_same_seed_same_frames() -> None:
    scn = load_scenario("hospital")

    def frames(seed: int) -> list[np.ndarray]:
        world = SimWorld(compile_world(scn, scn.episode(seed)))
        out = []
        with Renderer(world, 320, 240) as r:
            for t in (0.0, 1.0):
                world.set_time(t)
                im = render_view(r, "top", Pose2D(*scn.robot.start), height_px=96,
                                 channels=("rgb", "depth", "segmentation"))
                out += [im.rgb, im.depth, im.segmentation]
        return out

    a, b = frames(3), frames(3)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)


def _read_png(path: Path) -> tuple[int, int, bytes]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    w, h = struct.unpack(">II", data[16:24])
    idat = data.index(b"IDAT")
    n = struct.unpack(">I", data[idat - 4:idat])[0]
    return w, h, zlib.decompress(data[idat + 4:idat + 4 + n])


@pytest.mark.parametrize("view", ["robot", "top", "third"])
def test_cli_view_writes_a_png(tmp_path: Path, view: str, capsys) -> None:
    out = tmp_path / f"{view}.png"
    assert main(["view", "hospital", "--camera", view, "--t", "2", "--seed", "1",
                 "--png", str(out)]) == 0
    w, h, raw = _read_png(out)
    img = np.frombuffer(raw, dtype=np.uint8).reshape(h, 1 + 3 * w)[:, 1:].reshape(h, w, 3)
    assert img.std() > 5.0
    assert "wrote" in capsys.readouterr().out


def test_cli_view_bad_input_exits_2(tmp_path: Path, capsys) -> None:
    assert main(["view", "no_such_scenario", "--png", str(tmp_path / "x.png")]) == 2
    assert "vrpc: error:" in capsys.readouterr().err
    assert main(["view", "hospital", "--png", str(tmp_path / "missing" / "x.png")]) == 2
    assert "does not exist" in capsys.readouterr().err


def _clean_gl_env() -> dict[str, str]:
    """This process's environment without the GL choices its own renderers made."""
    import os

    return {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}


def test_importing_vrpc_sim_chooses_no_backend() -> None:
    code = ("import os\nimport vrpc.sim\n"
            "print(os.environ.get('MUJOCO_GL'), os.environ.get('PYOPENGL_PLATFORM'))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
                         env=_clean_gl_env())
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["None", "None"]


def test_osmesa_renders_or_says_why() -> None:
    code = ("import os; os.environ['MUJOCO_GL']='osmesa'\n"
            "from vrpc.errors import RenderError\n"
            "from vrpc.sim import Renderer, SimWorld, camera_pose, compile_world\n"
            "from vrpc.world import load_scenario\n"
            "w = SimWorld(compile_world(load_scenario('hospital')))\n"
            "try:\n    r = Renderer(w, 64, 48)\nexcept RenderError as e:\n    print('NO', e)\n"
            "else:\n    im = r.render(camera_pose(2, 8, 0, 0), 64, 48, fovy_deg=60,"
            " channels=('depth',))\n    print('OK', float(im.depth[24, 32]))\n    r.close()\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
                         env=_clean_gl_env())
    assert out.returncode == 0, out.stderr
    if out.stdout.startswith("OK"):
        assert float(out.stdout.split()[1]) == pytest.approx(24 - 0.075 - 2.22, abs=0.01)
    else:
        assert out.stdout.startswith("NO") and "osmesa" in out.stdout.lower()


def test_no_headless_backend_is_a_render_error() -> None:
    code = ("import os; os.environ['MUJOCO_GL']='glfw'\n"
            "from vrpc.errors import RenderError\n"
            "from vrpc.sim import gl\n"
            "try:\n    gl.create_context(8, 8)\nexcept RenderError as e:\n    print('OK', e)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
                         env=_clean_gl_env())
    assert out.stdout.startswith("OK") and "EGL or OSMesa" in out.stdout


def test_extra_hook_adds_bodies_without_the_kinematic_robot() -> None:
    scn = room([{"id": "can_1", "class": "can", "shape": {"cylinder": [0.3, 0.9]},
                 "position": [6.0, 3.0]}])

    def add_block(spec) -> None:  # an "other robot" in front of the camera
        body = spec.worldbody.add_body()
        body.name = "other_robot"
        body.pos = [3.0, 3.0, 0.0]
        g = body.add_geom()
        g.name = "other_robot_box"
        g.type = mujoco.mjtGeom.mjGEOM_BOX
        g.size = [0.2, 0.2, 0.5]
        g.pos = [0.0, 0.0, 0.5]

    cw = compile_world(scn, scn.episode(0), robot=None, extra=add_block)
    assert cw.robot_mocap == -1
    assert cw.geom_object[cw.model.geom("other_robot_box").id] == NO_OBJECT
    world = SimWorld(cw)
    with Renderer(world, 96, 72) as r:
        pose = camera_pose(2.0, 3.0, 0.0, 0.0, CameraMount(0.0, 0.0, 0.5, 0.0))
        im = r.render(pose, 96, 72, fovy_deg=60.0, channels=("depth", "segmentation"))
        assert im.depth is not None and im.segmentation is not None
        assert im.depth[36, 48] == pytest.approx(3.0 - 0.2 - 2.0, abs=0.01)
        assert im.segmentation[36, 48] == NO_OBJECT
