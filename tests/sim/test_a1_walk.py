"""Closed-loop walking of the simulated A1 (shorter runs than the issue's 30 s / 60 s;
benchmarks/locomotion.py runs those)."""

import math
import warnings

import numpy as np
import pytest

from vrpc.control.gait import TROT, WALK, phase_distance
from vrpc.control.locomotion_types import CommandClampedWarning
from vrpc.mission.walk import WalkConfig, follow_path, run_walk
from vrpc.robot import Robot, SensorFrame, Twist
from vrpc.sim.a1 import A1Body, StairsGround
from vrpc.sim.a1.stack import StackConfig


def _no_fall(res):
    a = res.arrays()
    assert res.falls() == 0
    assert a["position"][:, 2].min() > 0.18
    assert np.abs(a["rpy"][:, :2]).max() < 0.5


@pytest.mark.parametrize(("gait", "vx", "duration"), [("trot", 0.5, 8.0), ("walk", 0.2, 8.0)])
def test_walks_straight_with_its_gait(gait, vx, duration):
    res = run_walk(WalkConfig(gait=gait, command=(vx, 0.0, 0.0), duration_s=duration))
    _no_fall(res)
    s = res.summary()
    assert s["mean_velocity_error_mps"] < 0.1
    g = TROT if gait == "trot" else WALK
    m = res.gait_measurement()
    assert np.all(np.abs(np.asarray(m.duty_factor) - g.duty_factor) < 0.05)
    for got, want in zip(m.phase_offsets, g.phase_offsets, strict=True):
        assert phase_distance(got, want) < 0.05
    assert set(s) == {
        "gait",
        "command",
        "duration_s",
        "falls",
        "mean_velocity_error_mps",
        "duty_factor",
        "phase_offsets",
        "mpc_solve_ms",
        "real_time_factor",
        "planner",
        "wbc",
        "state",
        "wbc_solve_ms",
        "drift_m_per_10m",
    }
    assert res.sim.controller.qp_failures == 0
    dist = res.arrays()["position"][-1, 0]
    assert dist > 0.8 * vx * (duration - 1.0)


def test_switching_gait_while_walking():
    res = run_walk(
        WalkConfig(gait="trot", command=(0.3, 0.0, 0.0), duration_s=13.0, switch_every_s=3.0)
    )
    _no_fall(res)
    switches = [e for e in res.sim.events if e.kind == "gait_switch"]
    assert [e.detail["to"] for e in switches] == ["walk", "trot", "walk", "trot"]
    assert all(e.detail["mismatch"] <= 0.3 for e in switches)
    assert res.velocity_error()[0] < 0.1


def test_turns_in_place():
    res = run_walk(WalkConfig(gait="trot", command=(0.0, 0.0, 0.6), duration_s=6.0))
    _no_fall(res)
    a = res.arrays()
    yaw = np.unwrap(a["rpy"][:, 2])
    turned = yaw[-1] - yaw[a["t"] >= 1.0][0]
    assert turned == pytest.approx(0.6 * (a["t"][-1] - 1.0), rel=0.15)
    drift = np.linalg.norm(a["position"][-1, :2] - a["position"][0, :2])
    assert drift < 0.3


def test_follows_a_curved_path():
    sim = A1Body()
    r = 1.2
    ang = np.linspace(-math.pi / 2, 0.4 * math.pi, 40)
    path = [(r * math.cos(t), r + r * math.sin(t)) for t in ang]
    worst, _ = follow_path(sim, path, 0.35, max_time_s=25.0)
    assert worst < 0.3
    end = sim.sense().pose
    assert math.hypot(end.x - path[-1][0], end.y - path[-1][1]) < 0.3


@pytest.mark.parametrize("start_x", [0.4, 3.3])
def test_walk_gait_climbs_and_descends_the_stairs(start_x):
    g = StairsGround()
    sim = A1Body(terrain=g, gait="walk", start=(start_x, 0.0, 0.0))
    z0 = g.height(start_x, 0.0)
    for _ in range(int(12.0 / 0.05)):
        fr = sim.sense()
        sim.act(Twist(0.3, -0.8 * fr.pose.y, -1.5 * fr.pose.yaw), "walk")
        sim.step(0.05)
        st = sim.state()
        assert st.base_pos[2] - sim.controller.ground_under_hips(st) > 0.18
        assert np.abs(st.rpy()[:2]).max() < 0.5
    x = sim.state().base_pos[0]
    z1 = g.height(x, 0.0)
    if start_x < g.start_x:
        assert x > g.top_start_x and z1 == pytest.approx(g.rise_m * g.steps)
    else:
        assert x > g.end_x and z1 == 0.0 and z0 == pytest.approx(g.rise_m * g.steps)
    assert not any(e.kind == "fall" for e in sim.events)


def _crosses(g: StairsGround, y0: float = 0.0, yaw0: float = 0.0) -> None:
    """The walk gait crosses ``g`` at the stairs speed (0.22 m/s), its heading held at ``yaw0``
    by a yaw-rate command at 20 Hz, without a fall."""
    sim = A1Body(terrain=g, gait="walk", start=(0.3, y0, yaw0))
    for _ in range(int(24.0 / 0.05)):
        fr = sim.sense()
        sim.act(Twist(0.22, 0.0, -(fr.pose.yaw - yaw0)), "walk")
        sim.step(0.05)
        assert not any(e.kind == "fall" for e in sim.events), sim.state().base_pos
    assert sim.state().base_pos[0] > g.end_x + 0.3


def test_walk_gait_crosses_the_steepest_generated_flight():
    """Six 0.10 m steps on 0.22 m treads (the procedural generator's steepest draw), up, over
    the landing and down, at the speed the gait policy allows on steps (0.22 m/s), commanded at
    20 Hz. With footholds 0.045 m from a tread's edge the robot fell climbing (at x = 2.26 m);
    the feet now keep 0.07 m from it."""
    _crosses(StairsGround(start_x=1.0, steps=6, rise_m=0.10, run_m=0.22, landing_m=0.22,
                          width_m=2.75))


@pytest.mark.parametrize(("yaw0", "y0"),
                         [(0.2, -0.2), pytest.param(-0.2, 0.2, marks=pytest.mark.slow)])
def test_walk_gait_crosses_a_steep_flight_at_an_angle(yaw0, y0):
    """0.10 m rises on 0.24 m treads, crossed 0.2 rad off the flight's axis at the stairs speed.
    With the trunk's pitch reference at half the hips' slope the robot fell on the first treads
    (x = 1.28 m and 1.33 m): the legs at the low end of the trunk reached 4 cm further down than
    on the flat. It now follows 0.8 of the slope."""
    _crosses(StairsGround(start_x=1.0, steps=6, rise_m=0.10, run_m=0.24, landing_m=0.24,
                          width_m=2.75), y0, yaw0)


def test_sim_is_a_robot_and_clamps_commands():
    sim = A1Body(gait="walk")
    assert isinstance(sim, Robot)
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        sim.act(Twist(2.0, 0.0, 0.0), "walk")
    assert any(issubclass(w.category, CommandClampedWarning) for w in rec)
    assert sim.controller.command[0] == WALK.limits.vx_max
    assert any(e.kind == "command_clamped" for e in sim.controller.events)
    sim.step(2.0)
    fr = sim.sense()
    assert isinstance(fr, SensorFrame) and fr.gait == "walk" and not fr.fallen
    assert fr.rgb is None and fr.camera_pose is not None
    # the camera looks forward (OpenCV z axis along the trunk's x axis)
    assert fr.camera_pose[:3, 2] @ sim.state().base_rot[:, 0] > 0.95
    assert fr.velocity.vx > 0.05


def test_lie_down_and_stand_up():
    sim = A1Body(start_lying=True)
    sim.step(1.8)
    assert sim.controller.mode == "locomotion" and sim.state().base_pos[2] > 0.24
    sim.lie_down()
    sim.step(1.5)
    assert sim.controller.mode == "lying" and sim.state().base_pos[2] < 0.15
    sim.stand_up()
    sim.step(1.8)
    assert sim.controller.mode == "locomotion" and sim.state().base_pos[2] > 0.24


@pytest.mark.parametrize("stop_m", [pytest.param(0.2, marks=pytest.mark.slow), 0.5,
                                    pytest.param(0.4, marks=pytest.mark.slow)])
def test_stops_and_steps_in_place_on_a_flight(stop_m):
    # a 0.094 m flight with the robot stopping on it (the navigator waits there), on the
    # estimate: stepping in place with a hip above an edge, each centimetre of drift moved that
    # foot's foothold to the other tread and back, late in its swing, into the riser; walking
    # on from 0.4 m, the ramping command moved a swinging foot's foothold a tread on (0.11 m)
    g = StairsGround(start_x=1.0, steps=3, rise_m=0.094, run_m=0.295, landing_m=0.295)
    stack = StackConfig(state="estimated", seed=0)
    sim = A1Body(terrain=g, gait="walk", start=(0.3, 0.0, 0.0), stack=stack)
    sim.begin_calibration(stack.calibration_s)
    sim.step(stack.calibration_s)
    stopped_k = None
    for k in range(int(20.0 / 0.05)):
        fr = sim.sense()
        if stopped_k is None and sim.state().base_pos[0] >= g.start_x + stop_m:
            stopped_k = k
        still = stopped_k is not None and k < stopped_k + 80  # 4 s in place
        sim.act(Twist(0.0 if still else 0.22, -0.8 * fr.pose.y, -1.5 * fr.pose.yaw), "walk")
        sim.step(0.05)
    assert stopped_k is not None
    assert not any(e.kind == "fall" for e in sim.events)
    assert sim.state().base_pos[0] > g.end_x


@pytest.mark.parametrize("x", [pytest.param(1.2, marks=pytest.mark.slow), 1.5])
def test_stands_up_over_its_feet_on_a_flight_and_walks_on(x):
    # a short flight (treads 0.29 m, rises 0.09 m, a one-tread landing) with the robot lying
    # across two treads: the joints' standing pose leaves the trunk pitched with the flight and
    # its CoM behind the feet's centre; the stand-up must end over the feet, or the first swing
    # of the walk tips it over backwards
    g = StairsGround(start_x=1.0, steps=3, rise_m=0.09, run_m=0.29, landing_m=0.29)
    sim = A1Body(terrain=g, gait="walk", start=(x, 0.0, 0.0), start_lying=True)
    for k in range(int(6.0 / 0.05)):
        sim.act(Twist(0.0 if k < 60 else 0.2, 0.0, 0.0), "walk")
        sim.step(0.05)
    kinds = [e.kind for e in sim.events]
    assert "stand_up" in kinds and "fall" not in kinds
    st = sim.state()
    assert sim.controller.mode == "locomotion"
    assert st.base_pos[2] - sim.controller.ground_under_hips(st) > 0.2


def test_fall_is_detected_reported_and_the_robot_stands_up():
    sim = A1Body()
    sim.step(0.5)
    sim.push((0.0, 450.0, 0.0), 0.1)  # a hard shove sideways
    sim.step(1.0)
    kinds = [e.kind for e in sim.events]
    assert "fall" in kinds
    assert sim.sense().fallen or sim.controller.mode != "locomotion"
    sim.step(6.0)
    kinds = [e.kind for e in sim.events]
    assert kinds.index("fall") < kinds.index("stand_up")
    assert sim.controller.mode == "locomotion"
    st = sim.state()
    assert st.base_pos[2] > 0.22 and np.abs(st.rpy()[:2]).max() < 0.3


def test_cli_walk_writes_summary_and_plots(tmp_path, capsys):
    import json

    from vrpc.cli import main

    out = tmp_path / "walk"
    rc = main(["walk", "--gait", "walk", "--vx", "0.5", "--duration", "2", "--out", str(out)])
    assert rc == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["gait"] == "walk" and s["command"] == [0.5, 0.0, 0.0] and s["falls"] == 0
    assert set(s["duty_factor"]) == {"LF", "LH", "RH", "RF"}
    assert (out / "velocity.png").stat().st_size > 1000
    assert (out / "contacts.png").stat().st_size > 1000
    err = capsys.readouterr().err
    assert "clamped" in err  # 0.5 m/s is beyond the walk's limit
    assert main(["walk", "--duration", "-1", "--out", str(out)]) == 2
    assert "vrpc: error:" in capsys.readouterr().err


def test_failed_solves_fall_back_and_are_counted_in_the_loop():
    from vrpc.control.locomotion_types import LocomotionConfig
    from vrpc.control.mpc import MpcConfig

    bad = LocomotionConfig(mpc=MpcConfig(fz_min_n=200.0, fz_max_n=100.0))
    sim = A1Body(config=bad)
    sim.step(0.3)
    c = sim.controller
    assert c.qp_failures == len(c.mpc_times_ms) > 5
    assert sum(e.kind == "qp_failure" for e in sim.events) == c.qp_failures
    # the fallback keeps pushing with the weight shared among the stance feet
    assert sim.state().base_pos[2] > 0.2


def test_another_contact_force_planner_can_drive_the_robot():
    from vrpc.control.legs import A1_PARAMS
    from vrpc.control.mpc import ConvexMpc, MpcConfig
    from vrpc.control.planner import ContactForcePlanner

    class Recording:
        """A planner wrapper (as a centroidal NMPC would sit) that sees every request."""

        def __init__(self) -> None:
            self.inner = ConvexMpc(A1_PARAMS, MpcConfig(horizon=8, dt_s=0.04))
            self.requests = []

        @property
        def failures(self) -> int:
            return self.inner.failures

        @property
        def horizon(self) -> int:
            return self.inner.horizon

        @property
        def step_s(self) -> float:
            return self.inner.step_s

        def plan(self, request):
            self.requests.append(request)
            return self.inner.plan(request)

    planner = Recording()
    assert isinstance(planner, ContactForcePlanner)
    sim = A1Body(planner=planner)
    sim.act(Twist(0.3, 0.0, 0.0), "trot")
    sim.step(2.0)
    req = planner.requests[-1]
    assert req.contacts.shape == (8, 4) and req.dt_s == 0.04
    assert req.state.q.shape == (12,) and req.feet.shape == (8, 4, 3)
    assert sim.state().base_pos[0] > 0.3 and not sim.sense().fallen
