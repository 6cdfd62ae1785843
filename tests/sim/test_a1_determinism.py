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


def _run(hash_seed: str) -> str:
    env = {**os.environ, "PYTHONHASHSEED": hash_seed, "OPENBLAS_NUM_THREADS": "1",
           "OMP_NUM_THREADS": "1"}
    env.setdefault("MUJOCO_GL", "egl")
    out = subprocess.run([sys.executable, "-c", _RUN], env=env, capture_output=True, text=True,
                         timeout=300, check=True)
    return out.stdout.strip().splitlines()[-1]


def test_an_a1_mission_is_the_same_in_two_processes() -> None:
    assert _run("0") == _run("1")
