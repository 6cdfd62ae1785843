"""``vrpc plan``, ``vrpc map`` and ``vrpc view``: a scenario's plan, map and views."""

from __future__ import annotations

import argparse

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
