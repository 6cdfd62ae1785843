"""The ``vrpc`` command: parse arguments, call the library, print.

Each sub-command is one small handler that calls public functions of the library. A user's
mistake (a :class:`~vrpc.errors.VrpcError`) is printed as one line, ``vrpc: error: ...``, with exit
code 2; it never shows a traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from vrpc.errors import VrpcError


def _not_built(name: str) -> int:
    raise VrpcError(f"'vrpc {name}' is not available in this build")


# --------------------------------------------------------------------------- ltl
def _cmd_ltl_translate(args: argparse.Namespace) -> int:
    from vrpc.errors import SpecError
    from vrpc.ltl import parse, translate

    if (args.formula is None) == (args.file is None):
        raise SpecError("give one FORMULA or -F FILE")
    items: list[tuple[str, str]] = []  # (where, formula text)
    if args.file is not None:
        try:
            with open(args.file, encoding="utf-8") as fh:
                lines = fh.read().splitlines()
        except OSError as exc:
            raise SpecError(f"cannot read {args.file}: {exc.strerror}") from exc
        for no, line in enumerate(lines, 1):
            if line.strip() and not line.lstrip().startswith("#"):
                items.append((f"{args.file}:{no}: ", line))
    else:
        items.append(("", args.formula))
    for where, text in items:
        try:
            aut = translate(parse(text))
        except SpecError as exc:
            raise SpecError(where + exc.reason, exc.formula, exc.column) from exc
        if args.format == "hoa":
            sys.stdout.write(aut.to_hoa(text.strip()))
        elif args.format == "never":
            sys.stdout.write(aut.to_never(text.strip()))
        elif args.format == "dot":
            sys.stdout.write(aut.to_dot(text.strip()))
        else:
            st = aut.stats()
            line = (
                f"states={st['states']} edges={st['edges']} acceptance={st['acceptance']} "
                f"empty={'yes' if st['empty'] else 'no'}"
            )
            print(f"{text.strip()}\t{line}" if args.file is not None else line)
    return 0


# --------------------------------------------------------------------------- plan, map
def _cmd_plan(args: argparse.Namespace) -> int:
    import json

    from vrpc.plan import plan_scenario
    from vrpc.world import load_scenario

    scn = load_scenario(args.scenario)
    res = plan_scenario(scn, seed=args.seed, budget_s=args.budget_s, exact=args.exact)
    p = res.plan
    mode = "first solution" if args.budget_s is None else f"anytime {args.budget_s:g} s"
    print(f"{scn.name} (seed {args.seed}): {scn.task.formula}")
    print(f"TL-RRT* ({mode}): cost {p.cost:.3f} = {p.w_prefix:g}·{p.prefix_length:.3f} (prefix)"
          f" + {p.w_suffix:g}·{p.suffix_length:.3f} (suffix); planned in "
          f"{res.planning_time_s:.3f} s (first lasso after {res.first_solution_s:.3f} s)")
    if res.optimal is not None:
        o = res.optimal
        gap = 100.0 * (p.cost / o.cost - 1.0) if o.cost > 0 else 0.0
        print(f"exact roadmap optimum: cost {o.cost:.3f} (prefix {o.prefix_length:.3f}, "
              f"suffix {o.suffix_length:.3f}); TL-RRT* is {gap:+.1f}% above it")
    print("subtasks:")
    for i, st in enumerate(res.subtasks):
        where = "unknown (search)" if st.locate is None else f"({st.locate[0]:.2f}, " \
            f"{st.locate[1]:.2f})"
        bind = "|".join(st.bind) if st.bind else "anywhere"
        print(f"  {i + 1:2d}. [{st.part}] {st.prop:28s} at {where:18s} bind {bind:16s} "
              f"NBA {st.nba_edge[0]}->{st.nba_edge[1]}")
    if args.json_out:
        try:
            with open(args.json_out, "w") as fh:
                json.dump(res.to_json(), fh, indent=1)
        except OSError as exc:
            raise VrpcError(f"cannot write {args.json_out}: {exc.strerror}") from None
        print(f"wrote {args.json_out}")
    if args.png_out:
        from vrpc.world.draw import save_map_png

        goals = [(st.prop, st.locate) for st in res.subtasks if st.locate is not None]
        save_map_png(args.png_out, scn, args.seed, prefix=p.prefix_points,
                     suffix=p.suffix_points, goals=goals,
                     title=f"{scn.name}: cost {p.cost:.2f}")
        print(f"wrote {args.png_out}")
    return 0


def _cmd_map(args: argparse.Namespace) -> int:
    from vrpc.world import load_scenario
    from vrpc.world.draw import save_map_png

    scn = load_scenario(args.scenario)
    save_map_png(args.png_out, scn, args.seed)
    print(f"wrote {args.png_out}")
    return 0


# --------------------------------------------------------------------------- view
def _cmd_view(args: argparse.Namespace) -> int:
    from vrpc.sim.views import snapshot
    from vrpc.world import load_scenario

    scenario = load_scenario(args.scenario)
    try:
        snapshot(scenario, args.camera, t=args.t, seed=args.seed, png=args.png_out)
    except OSError as exc:
        raise VrpcError(f"cannot write {args.png_out}: {exc.strerror}") from None
    print(f"wrote {args.png_out}")
    return 0


# --------------------------------------------------------------------------- run, demo, bench
def _progress_bar(max_t: float) -> tuple[object, object]:
    """A tqdm bar over simulated seconds on a terminal, else nothing."""
    if not sys.stderr.isatty():
        return None, None
    from tqdm import tqdm

    bar = tqdm(total=round(max_t), unit="sim s", leave=False, file=sys.stderr)

    def update(t: float, _max_t: float) -> None:
        bar.update(max(0, round(t) - bar.n))

    return bar, update


def _print_run(result: object, out: str) -> None:
    summary = result.summary  # type: ignore[attr-defined]
    status = "success" if summary["success"] else "FAILED"
    print(f"{summary['scenario']} · {summary['robot']} · {summary['executive']} · seed "
          f"{summary['seed']}: {status} ({summary['reason']})")
    print(f"  simulated {summary['sim_time_s']:.1f} s in {summary['wall_time_s']:.1f} s wall; "
          f"path {summary['path_length_m']:.1f} m; collisions {summary['collisions']}; "
          f"decision median {summary['decision_ms']['median']:.3f} ms")
    for st in summary["subtasks"]:
        print(f"  {st['done_at_s']:7.1f} s  {st['prop']:<24} {st['object_id'] or ''}")
    kinds: dict[str, int] = {}
    for e in summary["events"]:
        kinds[e["kind"]] = kinds.get(e["kind"], 0) + 1
    if kinds:
        print("  events: " + ", ".join(f"{k} {n}" for k, n in sorted(kinds.items())))
    files = result.files  # type: ignore[attr-defined]
    if files:
        print(f"  outputs in {out}/: " + ", ".join(sorted(p.name for p in files.values())))


def _cmd_run(args: argparse.Namespace) -> int:
    from vrpc.mission.api import run_scenario
    from vrpc.world import load_scenario

    scn = load_scenario(args.scenario)
    if args.video:
        from vrpc.mission.report import require_video

        require_video()
    bar, update = _progress_bar(args.max_time or scn.limits.max_time_s)
    try:
        result = run_scenario(scn, seed=args.seed, robot=args.robot, executive=args.executive,
                              out_dir=args.out, video=args.video, max_time_s=args.max_time,
                              progress=update)  # type: ignore[arg-type]
    finally:
        if bar is not None:
            bar.close()  # type: ignore[attr-defined]
    _print_run(result, args.out)
    return 0 if result.summary["success"] else 1


def _cmd_demo(args: argparse.Namespace) -> int:
    from vrpc.mission.api import run_scenario

    print("vrpc demo: the paper's hospital (simulation 1) with the kinematic robot; the prior map "
          "puts the doctor in room B, but the doctor is in room C, and an unknown trash can "
          "stands closer to the route.")
    bar, update = _progress_bar(600.0)
    try:
        result = run_scenario("hospital", seed=args.seed, robot="kinematic", executive="vrpc",
                              out_dir=args.out, progress=update)  # type: ignore[arg-type]
    finally:
        if bar is not None:
            bar.close()  # type: ignore[attr-defined]
    _print_run(result, args.out)
    print(f"pictures: {args.out}/trajectory.png and {args.out}/nba_timeline.png; "
          f"run summary: {args.out}/summary.json; log for Foxglove: {args.out}/log.mcap")
    return 0 if result.summary["success"] else 1


def _cmd_bench(args: argparse.Namespace) -> int:
    import json

    from vrpc.bench import EpisodeSpec, aggregate, run_episodes
    from vrpc.world import load_scenario

    load_scenario(args.scenario)  # validate before starting workers
    if args.episodes < 1:
        raise VrpcError("--episodes must be at least 1")
    executives = args.executive or ["vrpc"]
    rows = []
    for ex in executives:
        specs = [EpisodeSpec(args.scenario, seed, ex, omniscient=True)
                 for seed in range(args.episodes)]
        summaries = run_episodes(specs, workers=args.workers, ray_address=args.ray_address)
        agg = aggregate(summaries)
        rows.append({"executive": ex, **agg})
        pr = agg["path_ratio"]["median"]
        print(f"{ex:>7}: success {agg['success_rate'] * 100:5.1f}% over {agg['episodes']} "
              f"episodes; path ratio median {pr if pr is None else round(pr, 3)}; decision "
              f"median {agg['decision_median_ms']['median']:.3f} ms, max "
              f"{agg['decision_max_ms']['max']:.1f} ms")
    if args.json_out:
        with open(args.json_out, "w") as f:
            json.dump({"rows": rows}, f, indent=2)
    return 0


# --------------------------------------------------------------------------- walk
def _cmd_walk(args: argparse.Namespace) -> int:
    from vrpc.sim.a1.walk import WalkConfig, run_walk, write_walk_outputs

    cfg = WalkConfig(
        gait=args.gait,
        command=(args.vx, args.vy, args.wz),
        duration_s=args.duration,
        terrain=args.terrain,
        switch_every_s=args.switch_every,
    )
    result = run_walk(cfg)
    for msg in result.warnings:
        print(f"vrpc: warning: {msg}", file=sys.stderr)
    paths = write_walk_outputs(result, args.out)
    s = result.summary()
    print(
        f"{s['gait']} {s['duration_s']:g} s: falls {s['falls']}, "
        f"velocity error {s['mean_velocity_error_mps']:.3f} m/s, "
        f"MPC median {s['mpc_solve_ms']['median']:.2f} ms, "
        f"real-time factor {s['real_time_factor']:.2f}"
    )
    for p in paths:
        print(p)
    return 0


class _Parser(argparse.ArgumentParser):
    """argparse that exits 2 with one ``vrpc: error:`` line (its default, kept explicit)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"vrpc: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``vrpc`` command."""
    p = _Parser(prog="vrpc", description="Vision-based reactive planning and control.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    ltl = sub.add_parser("ltl", help="LTL tools")
    ltl_sub = ltl.add_subparsers(dest="ltl_command", required=True, parser_class=_Parser)
    tr = ltl_sub.add_parser("translate", help="translate LTL to a Büchi automaton")
    tr.add_argument("formula", nargs="?", help="an LTL formula in Spot's syntax")
    tr.add_argument("-F", "--file", help="read one formula per line from FILE")
    tr.add_argument("--format", choices=["hoa", "never", "dot", "stats"], default="hoa")
    tr.set_defaults(func=_cmd_ltl_translate)

    pl = sub.add_parser("plan", help="plan offline with TL-RRT*")
    pl.add_argument("scenario", help="scenario YAML, or the name of a bundled scenario")
    pl.add_argument("--seed", type=int, default=0)
    pl.add_argument("--budget-s", type=float, default=None, help="anytime mode: refine for S s")
    pl.add_argument("--exact", action="store_true", help="also compute the exact roadmap optimum")
    pl.add_argument("--json", dest="json_out", help="write the plan as JSON")
    pl.add_argument("--png", dest="png_out", help="draw the map with the plan")
    pl.set_defaults(func=_cmd_plan)

    mp = sub.add_parser("map", help="draw a scenario's map")
    mp.add_argument("scenario")
    mp.add_argument("--seed", type=int, default=0)
    mp.add_argument("--png", dest="png_out", required=True)
    mp.set_defaults(func=_cmd_map)

    vw = sub.add_parser("view", help="render a view of a scenario")
    vw.add_argument("scenario")
    vw.add_argument("--camera", choices=["robot", "top", "third"], default="robot")
    vw.add_argument("--t", type=float, default=0.0, help="time [s]")
    vw.add_argument("--seed", type=int, default=0)
    vw.add_argument("--png", dest="png_out", required=True)
    vw.set_defaults(func=_cmd_view)

    rn = sub.add_parser("run", help="run a whole mission")
    rn.add_argument("scenario")
    rn.add_argument("--robot", choices=["kinematic", "a1"], default=None)
    rn.add_argument(
        "--executive", choices=["vrpc", "paper", "static", "replan"], default="vrpc"
    )
    rn.add_argument("--seed", type=int, default=0)
    rn.add_argument("--out", default="vrpc-run")
    rn.add_argument("--video", action="store_true")
    rn.add_argument("--max-time", type=float, default=None, help="simulated time limit [s]")
    rn.set_defaults(func=_cmd_run)

    dm = sub.add_parser("demo", help="the bundled hospital with the kinematic robot")
    dm.add_argument("--out", default="vrpc-demo")
    dm.add_argument("--seed", type=int, default=0)
    dm.set_defaults(func=_cmd_demo)

    bn = sub.add_parser("bench", help="Monte-Carlo episodes over seeds")
    bn.add_argument("scenario")
    bn.add_argument("--episodes", type=int, default=10)
    bn.add_argument(
        "--executive",
        action="append",
        choices=["vrpc", "paper", "static", "replan"],
        help="repeatable; default: vrpc",
    )
    bn.add_argument("--workers", type=int, default=1)
    bn.add_argument("--ray", dest="ray_address", default=None)
    bn.add_argument("--json", dest="json_out")
    bn.set_defaults(func=_cmd_bench)

    wk = sub.add_parser("walk", help="walk the legged A1 on its own")
    wk.add_argument("--gait", choices=["trot", "walk"], default="trot")
    wk.add_argument("--vx", type=float, default=0.0, help="[m/s]")
    wk.add_argument("--vy", type=float, default=0.0, help="[m/s]")
    wk.add_argument("--wz", type=float, default=0.0, help="[rad/s]")
    wk.add_argument("--duration", type=float, default=10.0, help="[s]")
    wk.add_argument("--terrain", choices=["flat", "stairs"], default="flat")
    wk.add_argument("--switch-every", type=float, default=None, help="[s]")
    wk.add_argument("--out", default="vrpc-walk")
    wk.set_defaults(func=_cmd_walk)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``vrpc`` console script; returns the exit code."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except VrpcError as exc:
        print(f"vrpc: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("vrpc: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into a program that stopped reading (head)
        import os

        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
