"""The same A1 mission in two processes gives the same run, bit for bit.

The two processes differ in their string hash seed, which moves where Python and the QP solver
place their buffers; proxsuite's last digits used to follow that, and the closed loop made two
different runs of it (the answers are now polished on their active set).
"""

from __future__ import annotations

import os
import subprocess
import sys

_RUN = """
import hashlib, numpy as np
import vrpc.mission.simulate as api
made = []
orig = api.make_body
def make(*a, **k):
    body = orig(*a, **k)
    made.append(body)
    return body
api.make_body = make
api.run_scenario("hospital", robot="a1", camera=(160, 120, 5.0), max_time_s=0.3)
print(hashlib.sha1(np.asarray(made[0].sim.data.qpos).tobytes()).hexdigest())
"""


_WBC_WALK = """
import hashlib, numpy as np
from vrpc.sim.a1.body import A1Body
from vrpc.sim.a1.stack import StackConfig
b = A1Body(stack=StackConfig(wbc=True))
b.step(0.5)
for cmd in [(0.5, 0.0, 0.0, "trot"), (0.2, 0.0, 0.0, "walk")]:
    b.controller.set_command(*cmd[:3], gait=cmd[3])
    b.step(1.5)
print(hashlib.sha1(np.asarray(b.data.qpos).tobytes()).hexdigest())
"""


def _run(hash_seed: str, script: str = _RUN) -> str:
    env = {**os.environ, "PYTHONHASHSEED": hash_seed, "OPENBLAS_NUM_THREADS": "1",
           "OMP_NUM_THREADS": "1"}
    env.setdefault("MUJOCO_GL", "egl")
    out = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True,
                         timeout=300, check=True)
    return out.stdout.strip().splitlines()[-1]


def test_an_a1_mission_is_the_same_in_two_processes() -> None:
    assert _run("0") == _run("1")


def test_a_walk_under_whole_body_control_is_the_same_in_two_processes() -> None:
    # the whole-body QP's warm start sometimes fails where a cold start solves (at a contact
    # switch), and proxsuite's status there followed its last digits: one process softened the
    # stance constraints, the other did not
    assert _run("0", _WBC_WALK) == _run("1", _WBC_WALK)
