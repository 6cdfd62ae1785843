"""``vrpc bench``: Monte-Carlo episodes over seeds, or the suite of generated worlds."""

from __future__ import annotations

import argparse
import dataclasses
import functools
import json
import sys
import time
from pathlib import Path
from typing import Any

from vrpc.cli import faults as fault_option
from vrpc.cli.common import examples, output_file
from vrpc.errors import VrpcError

EXECUTIVE_CHOICES = ["vrpc", "paper", "static", "replan"]


def _check_out_file(path: str, what: str) -> None:
    p = Path(path)
    if p.is_dir():
        raise VrpcError(f"{what} {path}: is a folder; give a file name")
    if not p.parent.is_dir():
        raise VrpcError(f"{what} {path}: the folder {p.parent} does not exist")


def _validate(args: argparse.Namespace) -> None:
    """Every mistake one line, before any episode runs."""
    if args.suite is None and args.scenario is None:
        raise VrpcError("give a SCENARIO, or --suite procedural")
    if args.suite is not None and args.scenario is not None:
        raise VrpcError("give a SCENARIO or --suite, not both")
    for name in ("episodes", "worlds", "workers"):
        v = getattr(args, name)
        if v is not None and v < 1:
            raise VrpcError(f"--{name} must be at least 1, got {v}")
    if args.seed_start < 0:
        raise VrpcError(f"--seed-start must be >= 0, got {args.seed_start}")
    if args.ray_address is not None and args.workers not in (None, 1):
        raise VrpcError("give --workers or --ray, not both")
    if args.max_time is not None and not (args.max_time > 0 and args.max_time < float("inf")):
        raise VrpcError(f"--max-time must be a finite number > 0, got {args.max_time}")
    if args.json_out:
        _check_out_file(args.json_out, "--json")
    if args.gallery:
        g = Path(args.gallery)
        if g.exists() and not g.is_dir():
            raise VrpcError(f"--gallery {args.gallery}: is a file; give a folder")
        if not g.parent.is_dir():
            raise VrpcError(f"--gallery {args.gallery}: the folder {g.parent} does not exist")
    if args.scenario is not None:
        from vrpc.world import load_scenario

        load_scenario(args.scenario)  # a bad file is one line before any worker starts


class _Progress:
    """Progress of a bench: bars on a terminal, one line per finished episode either way.

    The bars: episodes done, and the running episode's simulated time (one worker).
    """

    def __init__(self, total: int, label: str) -> None:
        self.total = total
        self.done = 0
        self.tty = sys.stderr.isatty()
        self.bar: Any = None
        self.ep: Any = None
        if self.tty:
            from tqdm import tqdm

            self.bar = tqdm(total=total, desc=label, unit="episode", file=sys.stderr,
                            position=0)

    def tick(self, t: float, max_t: float) -> None:
        """Simulated time of the episode running here."""
        if not self.tty:
            return
        if self.ep is None:
            from tqdm import tqdm

            self.ep = tqdm(total=round(max_t), desc="  episode", unit="sim s", leave=False,
                           file=sys.stderr, position=1)
        self.ep.update(max(0, round(t) - self.ep.n))

    def finished(self, s: dict[str, Any]) -> None:
        self.done += 1
        f = s.get("failure") or {}
        status = "success" if s.get("success") else f"FAILED {f.get('kind', '?')}" + (
            f" ({f['subtask']})" if f.get("subtask") else "")
        world = (f"world {s['world_seed']} ({s.get('family')}, {s.get('pattern')}"
                 f"{', infeasible' if s.get('infeasible') else ''})"
                 if s.get("world_seed") is not None else f"{s['scenario']} seed {s['seed']}")
        line = (f"[{self.done}/{self.total}] {s['executive']} {world}: {status}; "
                f"{s.get('sim_time_s', 0):.0f} s simulated in {s.get('wall_time_s', 0):.0f} s")
        if self.ep is not None:
            self.ep.close()
            self.ep = None
        if self.bar is not None:
            self.bar.write(line, file=sys.stderr)
            self.bar.update(1)
        else:
            print(line, flush=True)

    def close(self) -> None:
        if self.ep is not None:
            self.ep.close()
        if self.bar is not None:
            self.bar.close()


def _cmd_bench(args: argparse.Namespace) -> int:
    from vrpc.bench import EpisodeSpec, aggregate, run_episodes
    from vrpc.bench.sweep import ray_connect

    _validate(args)
    if args.ray_address is not None:
        ray_connect(args.ray_address)  # one line now if it does not answer
    faults = _faults(args)
    executives = args.executive or ["vrpc"]
    workers = args.workers or 1
    rows: list[dict[str, Any]] = []
    everything: list[dict[str, Any]] = []
    for ex in executives:
        if args.suite is not None:
            from vrpc.bench.suite import suite_specs

            specs = suite_specs(args.worlds or 10, ex, family=args.family,
                                seed_start=args.seed_start, robot=args.robot,
                                max_time_s=args.max_time)
            if args.gallery:
                specs = [_keep(s) for s in specs]
        else:
            n = args.episodes or 10
            specs = [EpisodeSpec(args.scenario, seed, ex, args.robot, args.max_time,
                                 omniscient=True, keep_path=bool(args.gallery))
                     for seed in range(args.seed_start, args.seed_start + n)]
        if args.faults is not None:
            specs = [dataclasses.replace(s, faults=faults) for s in specs]
        bar = _Progress(len(specs), ex)
        t0 = time.perf_counter()

        done = functools.partial(_episode_done, bar, args.json_out, rows, list(everything), [],
                                 ex)
        try:
            summaries = run_episodes(specs, workers=workers, ray_address=args.ray_address,
                                     on_done=done,
                                     progress=bar.tick if workers == 1 else None)
        finally:
            bar.close()
        everything += summaries
        if args.suite is not None:
            from vrpc.bench.suite import suite_row, taxonomy

            row = suite_row(ex, summaries)
            row["bench_wall_s"] = round(time.perf_counter() - t0, 1)
            row["taxonomy"] = taxonomy(summaries)
            row["faults"] = faults.to_json()
            rows.append(row)
        else:
            agg = aggregate(summaries)
            rows.append({"executive": ex, **agg, "faults": faults.to_json()})
            pr = agg["path_ratio"]["median"]
            print(f"{ex:>7}: success {agg['success_rate'] * 100:5.1f}% over {agg['episodes']} "
                  f"episodes; path ratio median {pr if pr is None else round(pr, 3)}; decision "
                  f"median {agg['decision_median_ms']['median']:.3f} ms, max "
                  f"{agg['decision_max_ms']['max']:.1f} ms")
    if args.suite is not None:
        from vrpc.bench.suite import format_table

        print(f"suite {args.suite}: worlds {args.seed_start}..{args.seed_start + args.worlds - 1}"
              f", {args.family or 'all families'}, robot {args.robot}, each world's camera")
        print(format_table(rows))
        print("failures by kind:")
        for r in rows:
            print(f"  {r['executive']}: " + (", ".join(f"{k} {v}" for k, v in
                                                     r["taxonomy"].items()) or "none"))
    if args.gallery:
        from vrpc.bench.gallery import save_gallery

        files = save_gallery(args.gallery, everything)
        print(f"gallery: {len(files)} file(s) in {args.gallery}")
    if args.json_out:
        _write_json(args.json_out, rows, everything)
    return 0


def _episode_done(bar: _Progress, json_out: str | None, rows: list[dict[str, Any]],
                  before: list[dict[str, Any]], partial: list[dict[str, Any]], executive: str,
                  summary: dict[str, Any]) -> None:
    """One episode finished: tell it, and rewrite ``--json`` (so an interruption keeps it)."""
    bar.finished(summary)
    partial.append(summary)
    if json_out:
        _write_json(json_out, rows, before + partial, running=executive)


def _write_json(path: str, rows: list[dict[str, Any]], episodes: list[dict[str, Any]],
                running: str | None = None) -> None:
    """Write ``{"rows", "episodes"}``: each episode's summary without its events and path.

    While an executive's episodes are still running, ``"running": EXECUTIVE`` too.
    """
    slim = [{k: v for k, v in e.items() if k not in ("events", "trajectory")}
            for e in episodes]
    doc: dict[str, Any] = {"rows": rows, "episodes": slim}
    if running is not None:
        doc["running"] = running
    try:
        with open(path, "w") as f:
            json.dump(doc, f, indent=2)
    except OSError as exc:
        raise VrpcError(f"cannot write {path}: {exc.strerror}") from None


def _faults(args: argparse.Namespace) -> Any:
    """The episodes' faults: the scenario's (none for generated worlds) with ``--faults`` on top."""
    from vrpc.world.faults import Faults

    base = Faults()
    if args.scenario is not None:
        from vrpc.world import load_scenario

        base = load_scenario(args.scenario).faults
    return fault_option.resolve(args.faults, base)


def _keep(spec: Any) -> Any:
    return dataclasses.replace(spec, keep_path=True)


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``vrpc bench``."""
    from vrpc.world.procedural import FAMILIES

    bn = sub.add_parser(
        "bench", help="Monte-Carlo episodes over seeds, or the suite of generated worlds",
        description="Run missions over seeds of a scenario, or over generated worlds "
                    "(--suite procedural), and print a table per executive.",
        epilog=examples("vrpc bench hospital --episodes 20 --workers 2",
                        "vrpc bench office --episodes 50 --executive vrpc --executive paper "
                        "--workers 2 --json office.json",
                        "vrpc bench --suite procedural --worlds 200 --executive vrpc "
                        "--executive paper --workers 2 --json suite.json --gallery failures/"))
    bn.add_argument("scenario", nargs="?", default=None,
                    help="scenario YAML or bundled name (omit with --suite)")
    bn.add_argument("--suite", choices=["procedural"], default=None,
                    help="run the suite of generated worlds instead of a scenario")
    bn.add_argument("--worlds", type=int, default=None,
                    help="number of generated worlds, seeds from --seed-start (default: 10)")
    bn.add_argument("--family", choices=FAMILIES, default=None,
                    help="only this family of generated worlds (default: by seed)")
    bn.add_argument("--episodes", type=int, default=None,
                    help="episodes of a scenario, seeds from --seed-start (default: 10)")
    bn.add_argument("--seed-start", type=int, default=0, help="first seed (default: 0)")
    bn.add_argument("--robot", choices=["kinematic", "a1"], default="kinematic",
                    help="robot model (default: kinematic)")
    bn.add_argument("--executive", action="append", choices=EXECUTIVE_CHOICES,
                    help="repeatable; default: vrpc")
    bn.add_argument("--max-time", type=float, default=None,
                    help="simulated time limit per episode [s] (default: each scenario's)")
    bn.add_argument("--workers", type=int, default=None,
                    help="local worker processes, >= 1 (default: 1)")
    bn.add_argument("--ray", dest="ray_address", default=None, metavar="ADDRESS",
                    help="run on the Ray cluster at ADDRESS ('auto': the one 'ray start "
                         "--head' runs here); needs vrpc[ray]")
    bn.add_argument("--json", dest="json_out", metavar="FILE", type=output_file,
                    help='write {"rows": [...]} with one row per executive')
    bn.add_argument("--gallery", default=None,
                    help="draw every failure's path, and a sheet of them all, in this folder")
    fault_option.add_option(bn)
    bn.set_defaults(func=_cmd_bench)
