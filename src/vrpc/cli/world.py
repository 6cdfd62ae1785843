"""``vrpc plan``, ``vrpc map`` and ``vrpc view``: a scenario's plan, map and views."""

from __future__ import annotations

import argparse

from vrpc.cli.common import (
    bounded_float,
    examples,
    nonnegative_float,
    output_file,
    png_file,
    seed,
)
from vrpc.cli.info import bundled_epilog
from vrpc.errors import VrpcError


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


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``vrpc plan``, ``vrpc map`` and ``vrpc view``."""
    scn_help = "scenario YAML file, or the name of a bundled scenario (vrpc scenarios)"
    pl = sub.add_parser(
        "plan", help="plan offline with TL-RRT* on the prior map",
        description="Translate the scenario's task to a Büchi automaton, plan a lasso path on the "
                    "prior map with TL-RRT* and print its subtasks, cost and planning time.",
        epilog=examples("vrpc plan hospital", "vrpc plan office --exact --png office-plan.png",
                        "vrpc plan hospital --budget-s 2 --json plan.json")
        + "\n\n" + bundled_epilog())
    pl.add_argument("scenario", help=scn_help)
    pl.add_argument("--seed", type=seed, default=0, help="seed of the planner's samples")
    pl.add_argument("--budget-s", type=bounded_float(0.0, 3600.0), default=None, metavar="S",
                    help="anytime mode: refine for S seconds of wall time, at most 3600 "
                         "(default: stop at the first solution)")
    pl.add_argument("--exact", action="store_true",
                    help="also compute the exact optimum on the product roadmap")
    pl.add_argument("--json", dest="json_out", metavar="FILE", type=output_file,
                    help="write the plan as JSON")
    pl.add_argument("--png", dest="png_out", type=png_file, metavar="FILE.png",
                    help="draw the map with the plan")
    pl.set_defaults(func=_cmd_plan)

    mp = sub.add_parser(
        "map", help="draw a scenario's map",
        description="Draw walls, regions, stairs, furniture and objects (truth: filled; the "
                    "prior map's belief: hollow) of one episode.",
        epilog=examples("vrpc map hospital --png hospital.png",
                        "vrpc map office --seed 1 --png office-1.png"))
    mp.add_argument("scenario", help=scn_help)
    mp.add_argument("--seed", type=seed, default=0, help="episode seed (object placements)")
    mp.add_argument("--png", dest="png_out", type=png_file, required=True, metavar="FILE.png",
                    help="the picture to write")
    mp.set_defaults(func=_cmd_map)

    vw = sub.add_parser(
        "view", help="render a view of a scenario",
        description="Render the robot's camera, a top view or a chase view of one episode at "
                    "time T (people where their motion puts them then).",
        epilog=examples("vrpc view hospital --png cam.png",
                        "vrpc view hospital_large --camera top --t 30 --png top.png"))
    vw.add_argument("scenario", help=scn_help)
    vw.add_argument("--camera", choices=["robot", "top", "third"], default="robot",
                    help="robot: the scenario's camera at the start pose; top: the whole map "
                         "from above; third: a chase view behind the robot")
    vw.add_argument("--t", type=nonnegative_float, default=0.0, metavar="S",
                    help="simulation time of the view [s]")
    vw.add_argument("--seed", type=seed, default=0, help="episode seed (object placements)")
    vw.add_argument("--png", dest="png_out", type=png_file, required=True, metavar="FILE.png",
                    help="the picture to write")
    vw.set_defaults(func=_cmd_view)
