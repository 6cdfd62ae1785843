"""Walk the A1 on its own and measure it: what ``vrpc walk`` and the locomotion benchmark run.

:func:`run_walk` drives an :class:`~vrpc.sim.a1.body.A1Body` with a constant command (optionally
switching gait every few seconds, or holding a straight line on the stairs) and returns a
:class:`WalkResult` whose :meth:`~WalkResult.summary` is the ``summary.json`` of
``shared/DESIGN.md`` ("Walk"). :func:`follow_path` is a small pure-pursuit follower used to check
path tracking with the robot's own sensor frames.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vrpc.control.gait import get_gait
from vrpc.control.locomotion_types import LocomotionConfig
from vrpc.control.scheduler import GaitMeasurement, measure_gait
from vrpc.errors import ControlError
from vrpc.robot import GaitName, Twist
from vrpc.sim.a1.body import A1Body, TerrainName, WalkLog
from vrpc.sim.a1.stack import StackConfig

FArray = NDArray[np.float64]


@dataclass(frozen=True)
class WalkConfig:
    """A standalone walk.

    Attributes:
        gait: Starting gait.
        command: Body-frame ``(vx, vy, wz)`` [m/s, m/s, rad/s].
        duration_s: Simulated time [s].
        terrain: ``"flat"`` or ``"stairs"``.
        switch_every_s: Alternate trot and walk with this period [s], or ``None``.
        hold_line: Steer to keep ``y = 0`` and ``yaw = 0`` (on by default on the stairs).
        settle_s: Time excluded from the velocity and gait measurements at the start [s].
        backend: QP backend of the MPC.
        timestep_s: Physics step [s].
        locomotion: Controller settings (default :class:`LocomotionConfig`).
        stack: Planner, whole-body control and state source; on the estimate the robot first
            stands still for the estimator's calibration, which the walk's time excludes.
        start: Start ``(x, y, yaw)`` [m, m, rad].
    """

    gait: GaitName = "trot"
    command: tuple[float, float, float] = (0.0, 0.0, 0.0)
    duration_s: float = 10.0
    terrain: TerrainName = "flat"
    switch_every_s: float | None = None
    hold_line: bool | None = None
    settle_s: float = 1.5
    backend: str = "proxsuite"
    timestep_s: float = 0.002
    locomotion: LocomotionConfig | None = None
    stack: StackConfig = field(default_factory=StackConfig)
    start: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        get_gait(self.gait)
        if not self.duration_s > 0.0:
            raise ControlError(f"walk duration must be positive, got {self.duration_s}")
        if self.switch_every_s is not None and not self.switch_every_s > 0.0:
            raise ControlError(f"--switch-every must be positive, got {self.switch_every_s}")
        if self.terrain not in ("flat", "stairs"):
            raise ControlError(f"unknown terrain {self.terrain!r}; known: flat, stairs")


@dataclass
class WalkResult:
    """A finished walk: the robot, its log and the wall time.

    Attributes:
        config: What was run.
        sim: The robot after the walk.
        log: Per-physics-step records.
        wall_s: Wall time spent stepping [s].
        warnings: Warning messages raised during the walk (command clamping).
        t_walk_s: Simulation time at which the walk began (after the calibration) [s].
        cpu_s: CPU time of this process spent stepping [s] (what a loaded machine does not
            inflate, unlike ``wall_s``).
    """

    config: WalkConfig
    sim: A1Body
    log: WalkLog
    wall_s: float
    warnings: list[str] = field(default_factory=list)
    t_walk_s: float = 0.0
    cpu_s: float = 0.0

    def arrays(self) -> dict[str, Any]:
        """The log as numpy arrays."""
        lg = self.log
        return {
            "t": np.asarray(lg.t),
            "contact": np.asarray(lg.contact, dtype=bool),
            "planned": np.asarray(lg.planned, dtype=bool),
            "velocity": np.asarray(lg.velocity),
            "command": np.asarray(lg.command),
            "position": np.asarray(lg.position),
            "rpy": np.asarray(lg.rpy),
            "gait": np.asarray(lg.gait),
        }

    def falls(self) -> int:
        """Number of fall events."""
        return sum(1 for e in self.sim.events if e.kind == "fall")

    def velocity_error(self) -> tuple[float, float]:
        """Mean planar speed error [m/s] and mean yaw-rate error [rad/s] after settling.

        The measured velocity is averaged over one gait period (a moving window) so that the
        within-stride sway does not count as tracking error.
        """
        a = self.arrays()
        t, v, c = a["t"], a["velocity"], a["command"]
        if len(t) < 2:
            return math.nan, math.nan
        dt = float(np.median(np.diff(t)))
        w = max(1, round(get_gait(self.config.gait).period_s / dt))
        kern = np.ones(w) / w
        vs = np.stack([np.convolve(v[:, i], kern, mode="same") for i in range(3)], axis=1)
        keep = (t >= t[0] + self.config.settle_s) & (t <= t[-1] - w * dt / 2)
        if not keep.any():
            keep = np.ones_like(t, dtype=bool)
        e = vs[keep] - c[keep]
        return float(np.mean(np.hypot(e[:, 0], e[:, 1]))), float(np.mean(np.abs(e[:, 2])))

    def gait_measurement(self) -> GaitMeasurement:
        """Duty factors and phases over the longest settled stretch in the starting gait."""
        a = self.arrays()
        t, c, g = a["t"], a["contact"], a["gait"]
        ok = (g == self.config.gait) & (t >= (t[0] if len(t) else 0.0) + self.config.settle_s)
        best, cur, best_rng, start = 0, 0, (0, 0), 0
        for i, o in enumerate(ok):
            if o:
                if cur == 0:
                    start = i
                cur += 1
                if cur > best:
                    best, best_rng = cur, (start, i + 1)
            else:
                cur = 0
        i0, i1 = best_rng
        # trim the stretch's ends, where a switch blends two plans
        margin = int(0.3 * (i1 - i0)) if self.config.switch_every_s else 0
        i0, i1 = i0 + margin // 2, i1 - margin // 2
        period = get_gait(self.config.gait).period_s
        return measure_gait(t[i0:i1], c[i0:i1], period)

    def mpc_ms(self) -> tuple[float, float]:
        """Median and 99th percentile of the MPC time (build + solve) [ms]."""
        ms = np.asarray(self.sim.controller.mpc_times_ms)
        if not len(ms):
            return math.nan, math.nan
        return float(np.median(ms)), float(np.percentile(ms, 99))

    def wbc_ms(self) -> tuple[float, float] | None:
        """Median and 99th percentile of the whole-body QP time [ms], ``None`` without one."""
        ms = np.asarray(self.sim.wbc_times_ms)
        if not self.config.stack.wbc or not len(ms):
            return None
        return float(np.median(ms)), float(np.percentile(ms, 99))

    def drift(self) -> tuple[float, float, float]:
        """The estimator against the truth over the walk.

        Returns:
            ``(distance [m], drift [m per 10 m], yaw drift [deg/min])``, see
            :meth:`~vrpc.sim.a1.stack.Proprioception.drift`.
        """
        return self.sim.proprio.drift(since_s=self.t_walk_s)

    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` of ``vrpc walk`` (shared/DESIGN.md, "Walk")."""
        err, _ = self.velocity_error()
        duty, phase = self.gait_measurement().as_dicts()
        med, p99 = self.mpc_ms()
        cmd = self.config.command
        stack = self.config.stack
        wbc = self.wbc_ms()
        _, drift, _ = self.drift()
        return {
            "gait": self.config.gait,
            "command": [float(cmd[0]), float(cmd[1]), float(cmd[2])],
            "duration_s": float(self.config.duration_s),
            "falls": self.falls(),
            "mean_velocity_error_mps": round(err, 4),
            "duty_factor": duty,
            "phase_offsets": phase,
            "mpc_solve_ms": {"median": round(med, 3), "p99": round(p99, 3)},
            "real_time_factor": round(self.config.duration_s / max(self.wall_s, 1e-9), 3),
            "planner": stack.planner,
            "wbc": "on" if stack.wbc else "off",
            "state": stack.state,
            "wbc_solve_ms": None if wbc is None else {"median": round(wbc[0], 3),
                                                      "p99": round(wbc[1], 3)},
            "drift_m_per_10m": None if not math.isfinite(drift) else round(drift, 4),
        }

    def details(self) -> dict[str, Any]:
        """More than the summary: events, failures, distances, the yaw-rate error."""
        a = self.arrays()
        _, werr = self.velocity_error()
        pos = a["position"]
        return {
            "terrain": self.config.terrain,
            "switch_every_s": self.config.switch_every_s,
            "qp_failures": self.sim.controller.qp_failures,
            "mpc_solves": len(self.sim.controller.mpc_times_ms),
            "mean_yaw_rate_error_radps": round(werr, 4),
            "yaw_drift_deg_per_min": _finite(self.drift()[2]),
            "start": [round(float(v), 4) for v in pos[0]] if len(pos) else None,
            "end": [round(float(v), 4) for v in pos[-1]] if len(pos) else None,
            "min_height_m": round(float(pos[:, 2].min()), 4) if len(pos) else None,
            "max_abs_roll_rad": round(float(np.abs(a["rpy"][:, 0]).max()), 4) if len(pos) else None,
            "max_abs_pitch_rad": round(float(np.abs(a["rpy"][:, 1]).max()), 4)
            if len(pos)
            else None,
            "events": [
                {"t": round(e.t, 3), "kind": e.kind, "detail": e.detail} for e in self.sim.events
            ],
            "warnings": self.warnings,
        }


def _line_hold(sim: A1Body, base: tuple[float, float, float]) -> Twist:
    fr = sim.sense()
    vx, vy, wz = base
    yaw_err = -math.atan2(math.sin(fr.pose.yaw), math.cos(fr.pose.yaw))
    return Twist(vx, vy - 0.8 * fr.pose.y, wz + 1.5 * yaw_err)


def run_walk(config: WalkConfig, control_period_s: float = 0.05) -> WalkResult:
    """Walk the A1 as ``config`` says and record it.

    The command is re-sent every ``control_period_s`` (as a navigator would); gait switches
    alternate between trot and walk every ``config.switch_every_s``.
    """
    sim = A1Body(
        terrain=config.terrain,
        gait=config.gait,
        start=config.start,
        backend=config.backend,
        timestep_s=config.timestep_s,
        config=config.locomotion,
        stack=config.stack,
    )
    if config.stack.calibration_s > 0.0:
        sim.begin_calibration(config.stack.calibration_s)
        sim.step(config.stack.calibration_s)
    t_walk = sim.time_s
    sim.recording = True
    hold = config.hold_line if config.hold_line is not None else config.terrain == "stairs"
    gait: GaitName = config.gait
    other: GaitName = "walk" if gait == "trot" else "trot"
    caught: list[str] = []
    n = max(1, round(config.duration_s / control_period_s))
    wall = cpu = 0.0
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        for k in range(n):
            t = k * control_period_s
            g: GaitName = gait
            if config.switch_every_s is not None and int(t / config.switch_every_s) % 2 == 1:
                g = other
            tw = _line_hold(sim, config.command) if hold else Twist(*config.command)
            sim.act(tw, g)
            t0, c0 = time.perf_counter(), time.process_time()
            sim.step(control_period_s)
            wall += time.perf_counter() - t0
            cpu += time.process_time() - c0
        caught = [str(w.message) for w in rec]
    seen: list[str] = []
    for msg in caught:
        if msg not in seen:
            seen.append(msg)
    return WalkResult(config, sim, sim.log, wall, seen, t_walk, cpu)


def _finite(v: float) -> float | None:
    return round(v, 4) if math.isfinite(v) else None


def follow_path(
    sim: A1Body,
    path: Sequence[tuple[float, float]],
    speed_mps: float,
    gait: GaitName = "trot",
    lookahead_m: float = 0.4,
    control_period_s: float = 0.05,
    max_time_s: float = 60.0,
) -> tuple[float, float]:
    """Follow a polyline with pure pursuit from the robot's sensor frames.

    Returns:
        ``(largest distance from the path [m], time taken [s])``.
    """
    pts = np.asarray(path, dtype=float)
    worst = 0.0
    t0 = sim.time_s
    seg_i = 0
    while sim.time_s - t0 < max_time_s:
        fr = sim.sense()
        p = np.array(fr.pose.xy)
        d_best, i_best, proj_best = math.inf, seg_i, p
        for i in range(seg_i, min(seg_i + 20, len(pts) - 1)):
            a, b = pts[i], pts[i + 1]
            ab = b - a
            s = float(np.clip(np.dot(p - a, ab) / max(float(ab @ ab), 1e-12), 0.0, 1.0))
            q = a + s * ab
            d = float(np.linalg.norm(p - q))
            if d < d_best:
                d_best, i_best, proj_best = d, i, q
        seg_i = i_best
        worst = max(worst, d_best)
        if np.linalg.norm(p - pts[-1]) < 0.15:
            break
        # look ahead along the path
        remaining = lookahead_m
        target = pts[-1]
        q = proj_best
        for i in range(seg_i, len(pts) - 1):
            b = pts[i + 1]
            seg = float(np.linalg.norm(b - q))
            if seg >= remaining:
                target = q + (b - q) * (remaining / max(seg, 1e-12))
                break
            remaining -= seg
            q = b
        bx, by = fr.pose.to_body(float(target[0]), float(target[1]))
        curv = 2.0 * by / max(bx * bx + by * by, 1e-6)
        v = speed_mps * min(1.0, max(0.3, bx / lookahead_m))
        sim.act(Twist(v, 0.0, float(np.clip(v * curv, -1.0, 1.0))), gait)
        sim.step(control_period_s)
    return worst, sim.time_s - t0


__all__ = ["WalkConfig", "WalkResult", "follow_path", "run_walk"]
