"""The same A1 mission in two processes gives the same run.

The two processes differ in their string hash seed, which moves where Python and the QP solver
place their buffers; proxsuite's last digits used to follow that, and the closed loop made two
different runs of it (the answers are now polished on their active set), millimetres apart.

The runs agree to 1e-9 (joint angles [rad], base position [m]), not bit for bit: OpenBLAS
picks its kernels at run time, and on some CPUs their last digits depend on the alignment of
the buffers (two processes of the same walk ended 3e-15 m apart without a pinned
``OPENBLAS_CORETYPE``).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np

TOL = 1e-9
"""Largest difference between the two processes' final joint positions [rad, m]."""

_RUN = """
import json, numpy as np
import vrpc.mission.simulate as api
made = []
orig = api.make_body
def make(*a, **k):
    body = orig(*a, **k)
    made.append(body)
    return body
api.make_body = make
api.run_scenario("hospital", robot="a1", camera=(160, 120, 5.0), max_time_s=0.3)
print(json.dumps(np.asarray(made[0].sim.data.qpos).tolist()))
"""


_WBC_WALK = """
import json, numpy as np
from vrpc.sim.a1.body import A1Body
from vrpc.sim.a1.stack import StackConfig
b = A1Body(stack=StackConfig(wbc=True))
b.step(0.5)
for cmd in [(0.5, 0.0, 0.0, "trot"), (0.2, 0.0, 0.0, "walk")]:
    b.controller.set_command(*cmd[:3], gait=cmd[3])
    b.step(1.5)
print(json.dumps(np.asarray(b.data.qpos).tolist()))
"""


def _run(hash_seed: str, script: str = _RUN) -> np.ndarray:
    env = {**os.environ, "PYTHONHASHSEED": hash_seed, "OPENBLAS_NUM_THREADS": "1",
           "OMP_NUM_THREADS": "1"}
    env.setdefault("MUJOCO_GL", "egl")
    out = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True,
                         timeout=300, check=True)
    return np.asarray(json.loads(out.stdout.strip().splitlines()[-1]), dtype=float)


def test_an_a1_mission_is_the_same_in_two_processes() -> None:
    a, b = _run("0"), _run("1")
    assert float(np.max(np.abs(a - b))) < TOL


def test_a_walk_under_whole_body_control_is_the_same_in_two_processes() -> None:
    # the whole-body QP's warm start sometimes fails where a cold start solves (at a contact
    # switch), and proxsuite's status there followed its last digits: one process softened the
    # stance constraints, the other did not
    a, b = _run("0", _WBC_WALK), _run("1", _WBC_WALK)
    assert float(np.max(np.abs(a - b))) < TOL
