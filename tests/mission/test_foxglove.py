"""The Foxglove log: well-known schemas, frames, pictures, metadata, the layout, interruptions."""

import io
import json
import math

import numpy as np
import pytest
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from mcap.reader import make_reader

from vrpc.mission import foxglove_msgs as fm
from vrpc.mission import run_scenario
from vrpc.mission.layout import build_layout, shipped_layout, write_layout
from vrpc.mission.mcaplog import TOPICS
from vrpc.world import load_scenario

WELL_KNOWN = {"foxglove.FrameTransforms", "foxglove.PoseInFrame", "foxglove.SceneUpdate",
              "foxglove.CompressedImage", "foxglove.CameraCalibration",
              "foxglove.ImageAnnotations", "foxglove.Log"}


def _decoder(schema):
    """A protobuf message class from an MCAP schema record (a FileDescriptorSet)."""
    fds = descriptor_pb2.FileDescriptorSet.FromString(schema.data)
    pool = descriptor_pool.DescriptorPool()
    for f in fds.file:
        pool.Add(f)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.name))


def _decode(msg):
    """A foxglove message object as its protobuf message (the SDK's objects are write-only)."""
    return _decoder(type(msg).get_schema()).FromString(msg.encode())


def _rotation(q):
    x, y, z, w = q.x, q.y, q.z, q.w
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _messages(path, topic):
    with open(path, "rb") as f:
        reader = make_reader(f)
        out = []
        for schema, _channel, message in reader.iter_messages(topics=[topic]):
            if schema.encoding == "protobuf":
                out.append((message.log_time, _decoder(schema).FromString(message.data)))
            else:
                out.append((message.log_time, json.loads(message.data)))
        return out


@pytest.fixture(scope="module")
def demo_log(tmp_path_factory):
    """The demo's scenario and settings, stopped after the gate at room B (25 s)."""
    out = tmp_path_factory.mktemp("demo")
    result = run_scenario("hospital", seed=0, robot="kinematic", executive="vrpc", out_dir=out,
                          max_time_s=25.0)
    return result, out / "log.mcap"


def test_demo_log_speaks_foxglove(demo_log):
    result, path = demo_log
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
        metadata = {m.name: m.metadata for m in make_reader(f).iter_metadata()}
    schemas = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
    counts = {c.topic: summary.statistics.channel_message_counts.get(cid, 0)
              for cid, c in summary.channels.items()}
    assert set(schemas.values()) >= WELL_KNOWN
    assert schemas == {t: n for t, n in TOPICS.items() if t != "/robot/joints"}  # kinematic
    for topic in ("/tf", "/robot/pose", "/map/scene", "/belief/objects", "/plan/route",
                  "/camera/image", "/camera/calibration", "/camera/detections", "/mission/log"):
        assert counts[topic] > 0, topic
    run = metadata["run"]
    assert run["scenario"] == "hospital" and run["seed"] == "0" and run["executive"] == "vrpc"
    assert run["robot"] == "kinematic" and run["vrpc_version"]
    assert "2000-01-01" in run["time_base"]
    # time stamps: simulation time from 2000-01-01, never 1970
    start = summary.statistics.message_start_time
    assert start == fm.EPOCH_S * 10**9
    end = summary.statistics.message_end_time
    assert abs((end - start) / 1e9 - result.summary["sim_time_s"]) < 0.2
    # the 2 Hz pictures of a 25 s run, and one calibration with each
    assert 45 <= counts["/camera/image"] <= 52
    assert counts["/camera/calibration"] == counts["/camera/image"]
    # every event of the run is a Log line
    assert counts["/mission/log"] == len(result.record.events.events)


def test_frames_images_and_scene_decode(demo_log):
    result, path = demo_log
    from PIL import Image

    scn = load_scenario("hospital")
    _, tfs = _messages(path, "/tf")[-1]
    pairs = {(t.parent_frame_id, t.child_frame_id): t for t in tfs.transforms}
    last = result.record.samples[-1].pose
    base = pairs[("map", "base_link")]
    assert math.isclose(base.translation.x, last.x, abs_tol=0.1)
    assert math.isclose(base.translation.y, last.y, abs_tol=0.1)
    tfs_with_camera = [m for _, m in _messages(path, "/tf") if len(m.transforms) == 2]
    cam = tfs_with_camera[-1].transforms[1]
    assert (cam.parent_frame_id, cam.child_frame_id) == ("base_link", "camera")
    assert math.hypot(cam.translation.x, cam.translation.y, cam.translation.z) < 0.6
    optical_axis = _rotation(cam.rotation) @ np.array([0.0, 0.0, 1.0])
    assert optical_axis[0] > 0.9  # the camera looks forward, along the base's x
    _, image = _messages(path, "/camera/image")[-1]
    assert image.format == "jpeg" and image.frame_id == "camera"
    picture = Image.open(io.BytesIO(image.data))
    assert picture.size == (scn.robot.camera.width, scn.robot.camera.height)
    assert np.asarray(picture).std() > 5  # a real rendered picture, not a blank
    _, calib = _messages(path, "/camera/calibration")[-1]
    assert calib.width == scn.robot.camera.width and calib.K[0] > 0
    (_, scene), = _messages(path, "/map/scene")
    entities = {e.id: e for e in scene.entities}
    segments = sum(len(w.points) - 1 for w in scn.map.walls)
    assert len(entities["walls"].cubes) == segments
    assert {t.text for t in entities["regions"].texts} == set(scn.map.regions)
    assert len(entities["furniture"].cubes) == len(scn.map.furniture)
    _, beliefs = _messages(path, "/belief/objects")[-1]
    ids = {e.id for e in beliefs.entities}
    assert "belief/nurse_1" in ids
    logs = [m.message for _, m in _messages(path, "/mission/log")]
    assert any(text.startswith("gate:") for text in logs)


def test_quaternions_agree_with_rotation_matrices():
    rng = np.random.default_rng(3)
    for _ in range(50):
        roll, pitch, yaw = rng.uniform(-math.pi, math.pi, 3) * np.array([0.5, 0.5, 1.0])
        m = fm.base_matrix(0.0, 0.0, 0.0, roll, pitch, yaw)[:3, :3]
        q = _decode(fm.quaternion(roll, pitch, yaw))
        p = _decode(fm.matrix_quaternion(m))
        assert np.allclose(_rotation(q), m, atol=1e-9)
        assert np.allclose(_rotation(p), m, atol=1e-9)
        assert math.isclose(math.hypot(q.x, q.y, q.z, q.w), 1.0, abs_tol=1e-12)


def test_camera_transform_composes_to_the_camera_pose():
    base = fm.base_matrix(3.0, 4.0, 0.3, 0.05, -0.1, 1.2)
    camera = base @ fm.base_matrix(0.25, 0.0, 0.2, -math.pi / 2, 0.0, -math.pi / 2)
    tf = _decode(fm.camera_transform(0.0, base, camera))
    assert (tf.parent_frame_id, tf.child_frame_id) == ("base_link", "camera")
    rel = np.eye(4)
    rel[:3, :3] = _rotation(tf.rotation)
    rel[:3, 3] = (tf.translation.x, tf.translation.y, tf.translation.z)
    assert np.allclose(base @ rel, camera, atol=1e-9)


def test_shipped_layout_is_the_built_one_and_names_only_logged_topics(tmp_path):
    assert shipped_layout() == build_layout()
    layout = json.loads(shipped_layout())
    named = set()

    def walk(v):
        if isinstance(v, dict):
            for k, x in v.items():
                if k.startswith("/"):
                    named.add(k)
                walk(x)
        elif isinstance(v, list):
            for x in v:
                walk(x)
        elif isinstance(v, str) and v.startswith("/"):
            named.add(v.split(".")[0])

    walk(layout)
    assert named and named <= set(TOPICS)
    panels = set()

    def kinds(v):
        if isinstance(v, dict):
            if v.get("type") == "panel":
                panels.add(v["panelType"])
            for x in v.values():
                kinds(x)
        elif isinstance(v, list):
            for x in v:
                kinds(x)

    kinds(layout)
    assert {"ThreeDee", "Image", "Log", "Plot"} <= panels
    out = write_layout(tmp_path / "layout.json")
    assert out.read_text() == shipped_layout()


def test_interrupted_run_leaves_a_partial_summary_and_a_finished_log(tmp_path):
    def stop(t, _max_t):
        if t >= 12.0:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_scenario("hospital", seed=0, out_dir=tmp_path, progress=stop)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["interrupted"] is True and summary["signal"] == "SIGINT"
    assert summary["success"] is False and 11.0 <= summary["sim_time_s"] <= 13.5
    assert [e["kind"] for e in summary["events"]][:1] == ["subtask_done"]  # the nurse, at 9 s
    lines = (tmp_path / "events.jsonl").read_text().splitlines()
    assert len(lines) == len(summary["events"])
    with open(tmp_path / "log.mcap", "rb") as f:
        reader = make_reader(f)
        stats = reader.get_summary().statistics  # the summary section exists: file finished
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    assert stats.message_count > 100
    assert metadata["run"]["interrupted"] == "SIGINT"


def test_the_legged_robot_logs_its_joints_and_trunk_attitude(tmp_path):
    run_scenario("hospital", seed=0, robot="a1", out_dir=tmp_path, max_time_s=2.0,
                 log_config=None)
    path = tmp_path / "log.mcap"
    joints = _messages(path, "/robot/joints")
    assert len(joints) >= 15
    _, last = joints[-1]
    from vrpc.sim.a1.model import JOINT_NAMES

    assert [j.name for j in last.joints] == list(JOINT_NAMES)
    assert all(math.isfinite(j.position) and math.isfinite(j.velocity) for j in last.joints)
    trunk = [m for _, m in _messages(path, "/robot/trunk")]
    assert all(0.15 < m["height_m"] < 0.45 for m in trunk[5:])  # the A1 standing, not a floor
    assert any(abs(m["roll_rad"]) > 1e-4 or abs(m["pitch_rad"]) > 1e-4 for m in trunk)
    schemas = {}
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
        schemas = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
    assert schemas["/robot/joints"] == "foxglove.JointStates"
