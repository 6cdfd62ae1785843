"""What a run leaves behind: its samples and record, and the ``summary.json`` object."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vrpc.events import EventLog
from vrpc.execute import Executive
from vrpc.robot import Pose2D
from vrpc.world.geometry import XY
from vrpc.world.knowledge import Knowledge


@dataclass
class Sample:
    """One tick of the record: time [s], estimated and true pose, gait, NBA state, mode."""

    t: float
    pose: Pose2D
    true_pose: Pose2D | None
    gait: str
    nba_state: int
    mode: str
    goal: XY | None


@dataclass
class RunRecord:
    """Everything a run produced, for reports and benchmarks."""

    samples: list[Sample]
    events: EventLog
    executive: Executive
    knowledge: Knowledge
    success: bool
    reason: str
    sim_time_s: float
    wall_time_s: float
    decision_ms: list[float]
    collisions: int
    falls: int
    min_person_distance_m: float | None
    gait_time_s: dict[str, float]
    stage_ms: dict[str, list[float]]
    detections: list[tuple[float, list[dict[str, Any]]]] = field(default_factory=list)

    def path_length_m(self, truth: bool = True) -> float:
        """Length of the path walked [m] (true poses when recorded)."""
        pts = [(s.true_pose if (truth and s.true_pose) else s.pose).xy for s in self.samples]
        return float(sum(math.dist(a, b) for a, b in itertools.pairwise(pts)))


def verdict(record: RunRecord) -> dict[str, Any] | None:
    """The failed run's ``failure`` object (``None`` after success).

    The executive's verdict, except that a run that failed after the robot fell is a
    ``fall``, and one that got stuck while bumping into something (three contacts in its last
    30 s) is a ``collision``.
    """
    ex = record.executive
    if record.success:
        return None
    f = ex.failure
    kind = f.kind if f is not None else "timeout"
    subtask = f.subtask if f is not None else None
    detail = f.detail if f is not None else record.reason
    if record.falls:
        kind, detail = "fall", f"the robot fell ({record.falls} time(s)); {detail}"
    elif kind == "stuck":
        t_end = record.sim_time_s
        bumps = [e for e in record.events.of("collision") if e.t >= t_end - 30.0]
        if len(bumps) >= 3:
            kind, detail = "collision", f"{len(bumps)} contacts in the last 30 s; {detail}"
    return {"kind": kind, "subtask": subtask, "detail": detail}


def accepted_word(record: RunRecord) -> dict[str, Any] | None:
    """A successful run's accepted word as automaton states with times.

    ``prefix``: the states from the start to the first entry into an accepting state (that
    entry included); ``loop``: the states walked from there to the last entry into an
    accepting state, the cycle the task repeats (just the accepting state when the run
    ended at its first accepting entry, ``cycles`` ≤ 1, or sat in an accepting sink).
    """
    if not record.success:
        return None
    ex = record.executive
    acc = ex.buchi.accepting
    trace = [{"t": round(t, 2), "state": str(q)} for t, q in ex.nba_trace]
    hits = [k for k, (_, q) in enumerate(ex.nba_trace) if q in acc]
    if not hits:
        return {"prefix": trace, "loop": []}
    first, last = hits[0], hits[-1]
    return {"prefix": trace[:first + 1], "loop": trace[first:last + 1]}


def pose_error(record: RunRecord) -> dict[str, float] | None:
    """How far the mind's pose was from the truth: largest and last distance [m].

    ``None`` without a referee's truth.
    """
    errs = [math.dist(s.pose.xy, s.true_pose.xy) for s in record.samples if s.true_pose]
    if not errs:
        return None
    return {"max": round(max(errs), 3), "final": round(errs[-1], 3)}


def summary_dict(record: RunRecord, scenario: str, seed: int, robot: str,
                 executive: str) -> dict[str, Any]:
    """The ``summary.json`` object of ``shared/DESIGN.md``."""
    ex = record.executive
    dm = np.asarray(record.decision_ms) if record.decision_ms else np.zeros(1)
    return {
        "scenario": scenario,
        "seed": int(seed),
        "robot": robot,
        "executive": executive,
        "success": bool(record.success),
        "reason": record.reason,
        "sim_time_s": round(record.sim_time_s, 2),
        "wall_time_s": round(record.wall_time_s, 2),
        "path_length_m": round(record.path_length_m(), 2),
        "collisions": int(record.collisions),
        "falls": int(record.falls),
        "min_person_distance_m": (None if record.min_person_distance_m is None
                                  else round(record.min_person_distance_m, 3)),
        "subtasks": [{"prop": r.prop, "object_id": r.object_id, "done_at_s": round(r.done_at_s, 2),
                      "position": [round(r.position[0], 2), round(r.position[1], 2)]}
                     for r in ex.records],
        "nba_trace": [{"t": round(t, 2), "state": str(q)} for t, q in ex.nba_trace],
        "events": [e.to_json() for e in record.events.events if e.kind != "camera_dropped"],
        "gait_time_s": {k: round(v, 2) for k, v in record.gait_time_s.items()},
        "decision_ms": {"median": round(float(np.median(dm)), 4),
                        "max": round(float(np.max(dm)), 3)},
        "longest_stuck_s": round(float(ex.monitor.longest_s), 1),
        "pose_error_m": pose_error(record),
        "failure": verdict(record),
        "accepted": accepted_word(record),
    }


__all__ = ["RunRecord", "Sample", "accepted_word", "pose_error", "summary_dict", "verdict"]
