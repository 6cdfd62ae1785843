"""Outputs of a run written when it is over: summary, events, trajectory and timeline pictures.

The files are ``summary.json``, ``events.jsonl``, ``trajectory.png`` and ``nba_timeline.png``;
the streaming outputs (``log.mcap``, ``video.mp4``) are :mod:`vrpc.mission.recorder`'s. Pictures
use matplotlib's Agg backend (no screen needed).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from vrpc.errors import DependencyNotInstalled
from vrpc.mission.record import RunRecord
from vrpc.world.draw import place_labels
from vrpc.world.scenario import Episode, Scenario

GAIT_COLOURS = {"trot": "#1f77b4", "walk": "#ff7f0e"}
EVENT_MARKERS = {"gate": ("X", "#d62728"), "greedy": ("*", "#2ca02c"),
                 "subtask_done": ("o", "#9467bd"), "explore": ("D", "#8c564b"),
                 "search": ("d", "#8c564b"), "replan": ("P", "#e377c2"),
                 "gait_switch": ("^", "#7f7f7f"), "collision": ("x", "#000000"),
                 "unreachable": ("s", "#bcbd22")}


def write_reports(out: Path, scenario: Scenario, episode: Episode, planned: Any,
                  record: RunRecord, summary: dict[str, Any]) -> dict[str, Path]:
    """Write ``summary.json``, ``events.jsonl``, ``trajectory.png`` and ``nba_timeline.png``."""
    files = {"summary": out / "summary.json", "events": out / "events.jsonl",
             "trajectory": out / "trajectory.png", "nba_timeline": out / "nba_timeline.png"}
    files["summary"].write_text(json.dumps(summary, indent=2) + "\n")
    record.events.write_jsonl(files["events"])
    draw_trajectory(files["trajectory"], scenario, episode, planned, record, summary)
    draw_timeline(files["nba_timeline"], record, summary)
    return files


def write_interrupted(out: Path, runner: Any, header: dict[str, Any], why: str) -> Path:
    """Write the partial ``summary.json`` (and ``events.jsonl``) of a run stopped by a signal.

    The summary has ``"interrupted": true``, ``"signal"``, the time reached, the subtasks done
    and every event so far; ``success`` is false.

    Args:
        out: The output folder.
        runner: The :class:`~vrpc.mission.MissionRunner` that was running, or ``None`` when
            the signal came before the loop started (while planning).
        header: ``scenario``, ``seed``, ``robot`` and ``executive`` of the run.
        why: The signal's name (``SIGINT``, ``SIGTERM``).
    """
    t = 0.0 if runner is None else float(runner.robot.time_s)
    summary: dict[str, Any] = {**header, "interrupted": True, "signal": why, "success": False,
                               "reason": f"interrupted by {why} at {t:.1f} s"
                               + (" (while planning)" if runner is None else ""),
                               "sim_time_s": round(t, 2), "subtasks": [], "nba_trace": [],
                               "events": []}
    if runner is not None:
        ex = runner.executive
        summary["subtasks"] = [{"prop": r.prop, "object_id": r.object_id,
                                "done_at_s": round(r.done_at_s, 2),
                                "position": [round(r.position[0], 2), round(r.position[1], 2)]}
                               for r in ex.records]
        summary["nba_trace"] = [{"t": round(tt, 2), "state": str(q)} for tt, q in ex.nba_trace]
        summary["events"] = [e.to_json() for e in runner.events.events
                             if e.kind != "camera_dropped"]
        runner.events.write_jsonl(out / "events.jsonl")
    path = out / "summary.json"
    path.write_text(json.dumps(summary, indent=2) + "\n")
    return path


def draw_trajectory(path: Path, scenario: Scenario, episode: Episode, planned: Any,
                    record: RunRecord, summary: dict[str, Any]) -> None:
    """Map, regions, true and believed objects, the path coloured by gait, event markers."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    w, h = scenario.map.size
    fig, ax = plt.subplots(figsize=(min(14.0, 2.0 + 0.5 * w), min(10.0, 1.5 + 0.5 * h)), dpi=110)
    labels = _draw_map(ax, scenario, episode)
    if planned is not None:
        pre = np.asarray(planned.plan.prefix_points)
        suf = np.asarray(planned.plan.suffix_points)
        ax.plot(pre[:, 0], pre[:, 1], ":", color="#555555", lw=1.0, label="pre-plan")
        ax.plot(suf[:, 0], suf[:, 1], ":", color="#555555", lw=1.0)
    pts = np.array([(s.true_pose or s.pose).xy for s in record.samples])
    gaits = [s.gait for s in record.samples]
    if len(pts) > 1:
        start = 0
        for k in range(1, len(pts) + 1):
            if k == len(pts) or gaits[k] != gaits[start]:
                seg = pts[start:min(k + 1, len(pts))]
                ax.plot(seg[:, 0], seg[:, 1], "-", color=GAIT_COLOURS.get(gaits[start], "k"),
                        lw=2.0)
                start = k
    for b in record.knowledge.beliefs():
        ax.plot(*b.position, marker="+", ms=12, mew=2,
                color="#2ca02c" if b.confirmed else "#aaaaaa")
    moving = _draw_moving_truth(ax, episode, record.samples[-1].t if record.samples else 0.0)
    seen_kinds = _draw_events(ax, fig, record, pts)
    handles = [Line2D([], [], color=c, lw=2, label=g) for g, c in GAIT_COLOURS.items()]
    handles += [Line2D([], [], marker=EVENT_MARKERS[k][0], color=EVENT_MARKERS[k][1], ls="none",
                       mec="k", mew=0.5, label=k) for k in sorted(seen_kinds)]
    handles.append(Line2D([], [], marker="+", color="#2ca02c", ls="none", ms=10, mew=2,
                          label="believed (confirmed)"))
    if moving:
        handles.append(Line2D([], [], ls="--", color="#555555", lw=0.8,
                              label="walking people (truth)"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    status = "success" if summary["success"] else "failed"
    ax.set_title(f"{scenario.name} · {summary['executive']} · seed {summary['seed']} · {status}"
                 f" · {summary['sim_time_s']:.0f} s · {summary['path_length_m']:.1f} m",
                 fontsize=10)
    fig.tight_layout()
    place_labels(ax, *labels)
    fig.savefig(path)
    plt.close(fig)


MARKER_ORDER = ("unreachable", "explore", "search", "replan", "gait_switch", "collision", "gate",
                "greedy", "subtask_done")
"""Event markers from the bottom up: a subtask done is never hidden under another marker."""


def _draw_events(ax: Any, fig: Any, record: RunRecord, pts: np.ndarray) -> set[str]:
    """One marker per event kind and place; markers that share a place sit side by side."""
    from matplotlib.transforms import offset_copy

    if len(pts) == 0:
        return set()
    times = [s.t for s in record.samples]
    spots: dict[tuple[str, int, int], tuple[float, float]] = {}
    for e in record.events.events:
        if e.kind not in EVENT_MARKERS:
            continue
        k = min(int(np.searchsorted(times, e.t)), len(pts) - 1)
        x, y = float(pts[k, 0]), float(pts[k, 1])
        spots.setdefault((e.kind, round(x / 0.3), round(y / 0.3)), (x, y))
    placed: list[tuple[float, float]] = []
    kinds = set()
    for kind in MARKER_ORDER:
        for (kk, _, _), (x, y) in spots.items():
            if kk != kind:
                continue
            n = sum(1 for px, py in placed if abs(px - x) < 0.3 and abs(py - y) < 0.3)
            placed.append((x, y))
            m, c = EVENT_MARKERS[kind]
            tr = offset_copy(ax.transData, fig=fig, x=9.0 * n, y=0.0, units="points")
            ax.plot(x, y, marker=m, color=c, ms=10 if kind != "unreachable" else 7, mec="k",
                    mew=0.5, ls="none", transform=tr, zorder=30 + MARKER_ORDER.index(kind))
            kinds.add(kind)
    return kinds


def _draw_moving_truth(ax: Any, episode: Episode, t_end: float) -> int:
    """The true paths of moving objects (people walking) over the run, thin and dashed.

    Returns:
        How many objects moved.
    """
    from vrpc.world.objects import StaticMotion

    ts = np.linspace(0.0, max(t_end, 0.0), max(2, int(t_end * 2) + 1))
    n = 0
    for o in episode.objects:
        if isinstance(o.motion, StaticMotion):
            continue
        xy = np.array([o.position_at(float(t)) for t in ts])
        ax.plot(xy[:, 0], xy[:, 1], "--", color="#555555", lw=0.8, alpha=0.8, zorder=9)
        n += 1
    return n


def draw_timeline(path: Path, record: RunRecord, summary: dict[str, Any]) -> None:
    """The automaton state over time, with subtask completions and gait."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ts = np.array([s.t for s in record.samples])
    qs = np.array([s.nba_state for s in record.samples])
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 4.6), dpi=100, sharex=True,
                                 gridspec_kw={"height_ratios": [3, 1]})
    a1.step(ts, qs, where="post", color="#1f77b4")
    acc = set(record.executive.buchi.accepting)
    for q in sorted(set(qs.tolist())):
        if q in acc:
            a1.axhline(q, color="#2ca02c", lw=0.5, ls="--")
    for r in record.executive.records:  # labels inside the axes, clear of the title
        a1.axvline(r.done_at_s, color="#9467bd", lw=0.8)
        a1.text(r.done_at_s, 0.97, f" {r.prop}", rotation=90, fontsize=7, va="top", ha="right",
                transform=a1.get_xaxis_transform(),
                bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.7, "pad": 0.5})
    for e in record.events.of("gate"):
        a1.axvline(e.t, color="#d62728", lw=0.8, ls=":")
    a1.set_ylabel("NBA state")
    a1.set_title("automaton state (green dashed: accepting; purple: subtask done; red: gate)",
                 fontsize=9)
    if len(qs):
        a1.set_ylim(float(qs.min()) - 0.3, float(qs.max()) + 0.3 + 0.45 * max(1, int(qs.max())))
    walk = np.array([s.gait == "walk" for s in record.samples], dtype=float)
    a2.fill_between(ts, 0, walk, step="post", color="#ff7f0e", alpha=0.6)
    a2.set_yticks([0, 1], ["trot", "walk"])
    a2.set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def require_video() -> None:
    """Raise :class:`DependencyNotInstalled` unless the video extra is installed."""
    try:
        import imageio  # noqa: F401
        import imageio_ffmpeg  # noqa: F401
    except ImportError as exc:
        raise DependencyNotInstalled("--video", "video") from exc


def _draw_map(ax: Any, scenario: Scenario, episode: Episode) -> tuple[list[Any], list[Any]]:
    from vrpc.world.draw import draw_map

    return draw_map(ax, scenario.map, objects=episode.objects, prior=episode.prior,
             start=scenario.robot.start, reach_m=scenario.task.reach_m)
