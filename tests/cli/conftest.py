"""A tiny world for the command line's tests: a two-room map with one can, quick to plan and run."""

import pytest
import yaml

TINY = {
    "name": "tiny",
    "map": {
        "size": [6.0, 4.0],
        "walls": [[[0, 0], [6, 0], [6, 4], [0, 4], [0, 0]], [[3, 0], [3, 1.5]],
                  [[3, 2.7], [3, 4]]],
        "regions": {"Left": [[0, 0], [3, 0], [3, 4], [0, 4]],
                    "Right": [[3, 0], [6, 0], [6, 4], [3, 4]]},
    },
    "objects": [{"id": "can_1", "class": "can", "shape": {"cylinder": [0.2, 0.6]},
                 "position": [5.0, 2.0], "prior": {"position": [5.0, 2.0]}}],
    "robot": {"model": "kinematic", "start": [1.0, 2.0, 0.0], "radius_m": 0.3,
              "camera": {"width": 80, "height": 60, "fov_deg": 70, "hz": 5, "range_m": 6.0}},
    "task": {"formula": "F can@Right", "reach_m": 1.0, "cycles": 0},
    "limits": {"max_time_s": 20},
}


@pytest.fixture
def tiny(tmp_path):
    """The tiny scenario's file."""
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump(TINY))
    return path
