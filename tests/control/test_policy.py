"""Gait policy: stairs and sleeping patients make it walk, crowds trot, no chattering."""

from dataclasses import dataclass

from vrpc.control.policy import GaitPolicy, PolicyConfig
from vrpc.robot import Pose2D
from vrpc.world import Stairs, Wall, WorldMap
from vrpc.world.geometry import box_polygon


@dataclass(frozen=True)
class Facts:
    stairs_ahead: bool = False
    lying_static_person_positions: tuple = ()
    moving_people: int = 0


def world() -> WorldMap:
    stairs = Stairs(((4.0, 0.0), (6.0, 0.0), (6.0, 2.0), (4.0, 2.0)), 3, 0.08, (1.0, 0.0))
    return WorldMap((20.0, 10.0), (Wall(((0, 0), (20, 0), (20, 10), (0, 10), (0, 0))),),
                    {"Ward": box_polygon((15, 5), (10, 10)), "Hall": box_polygon((5, 5), (10, 10))},
                    (stairs,))


def test_stairs_under_and_ahead_walk():
    p = GaitPolicy(world())
    assert p.update(0.0, Pose2D(5.0, 1.0, 0.0), Facts()).gait == "walk"
    q = GaitPolicy(world())
    d = q.update(0.0, Pose2D(3.2, 1.0, 0.0), Facts())
    assert d.gait == "walk" and "stairs" in d.reason


def test_sleeping_patient_walk_then_back_to_trot_with_dwell():
    p = GaitPolicy(world(), PolicyConfig(confirm_s=0.3, min_dwell_s=2.0))
    pose = Pose2D(14.0, 5.0, 0.0)
    facts = Facts(lying_static_person_positions=((16.0, 5.0),))
    gaits = [p.update(0.1 * k, pose, facts).gait for k in range(10)]
    assert gaits[0] == "trot" and gaits[-1] == "walk"  # confirmed after 0.3 s
    # the patient disappears: back to trot only after the minimum dwell
    t_switch = next(0.1 * k for k, g in enumerate(gaits) if g == "walk")
    back = [(0.1 * k, p.update(0.1 * k, Pose2D(2.0, 8.0, 0.0), Facts()).gait)
            for k in range(10, 60)]
    first_trot = next(t for t, g in back if g == "trot")
    assert first_trot - t_switch >= 2.0 - 1e-9


def test_known_sleeping_patient_in_same_ward():
    p = GaitPolicy(world(), PolicyConfig(confirm_s=0.0, min_dwell_s=0.0))
    d = p.update(0.0, Pose2D(11.0, 9.0, 3.14), Facts(), lying_people_known=[(19.0, 1.0)])
    assert d.gait == "walk" and "ward" in d.reason


def test_crowd_trots_and_no_chattering():
    p = GaitPolicy(world(), PolicyConfig(confirm_s=0.3, min_dwell_s=2.0))
    pose = Pose2D(14.0, 5.0, 0.0)
    switches = 0
    for k in range(100):
        # a flickering sleeping-patient detection every other frame must not make it chatter
        facts = Facts(lying_static_person_positions=((16.0, 5.0),) if k % 2 else ())
        switches += p.update(0.1 * k, pose, facts).switched
    assert switches <= 1
    crowd = Facts(moving_people=3)
    assert p.wanted(Pose2D(2.0, 8.0, 0.0), crowd)[0] == "trot"


def test_uneven_ground_under_the_feet_caps_the_speed():
    from vrpc.control.gait import GAITS
    from vrpc.control.policy import GaitPolicy, PolicyConfig
    from vrpc.robot import Pose2D
    from vrpc.world import scenario_from_dict

    doc = {"name": "steps", "map": {"size": [10.0, 4.0],
                                    "walls": [[[0, 0], [10, 0], [10, 4], [0, 4], [0, 0]]],
                                    "terrain": [{"type": "stairs",
                                                 "polygon": [[4, 0], [6, 0], [6, 4], [4, 4]],
                                                 "steps": 4, "rise": 0.1,
                                                 "direction": [1, 0]}]},
           "objects": [{"id": "c", "class": "can", "shape": {"cylinder": [0.2, 0.5]},
                        "position": [8.0, 2.0]}],
           "robot": {"model": "kinematic", "start": [1.0, 2.0, 0.0]},
           "task": {"formula": "F can"}}
    world = scenario_from_dict(doc).map
    cfg = PolicyConfig()
    pol = GaitPolicy(world, cfg)
    far = pol.update(0.0, Pose2D(1.0, 2.0, 0.0), None)
    assert not far.uneven and far.limits == GAITS[far.gait].limits
    near = pol.update(1.0, Pose2D(3.7, 2.0, 0.0), None)  # the first tread 0.3-0.5 m ahead
    assert near.uneven and near.gait == "walk"
    assert near.speed_limit_mps == cfg.steps_speed_mps
    assert near.limits.vy_max == 0.5 * cfg.steps_speed_mps
    assert near.limits.vx_min == max(GAITS['walk'].limits.vx_min, -cfg.steps_speed_mps)
    # the ground heights may come from elsewhere (the depth camera's elevation map)
    flat = GaitPolicy(world, cfg, ground=lambda x, y: 0.0)
    assert not flat.update(1.0, Pose2D(3.7, 2.0, 0.0), None).uneven
