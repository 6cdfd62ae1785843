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
