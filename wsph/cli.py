"""Command line: ``wsph list``, ``wsph run SCENE [flags]``, ``wsph study SCENE --resolutions ...``,
``wsph stress-test [--quick] [--cases ...]``, ``wsph bench [--sizes ...] [--profile]``.

``wsph run noh_1d --help`` lists a scene's own flags.
"""

from __future__ import annotations

import argparse
import math
import os
import sys

from . import scenes_available
from .params import Int, Parser, Real, UsageError
from .runner import execute, parse_flags, scene_module


def study(name: str, resolutions: list[int], output: str, passthrough: list[str]) -> dict:
    """Run ``name`` at each resolution; print and save error against run time and the order."""
    from .io.plot import study_plot
    from .io.report import write_report

    module = scene_module(name)
    if "resolution" not in {f.name for f in module.Params.declared()}:
        raise UsageError("study", f"scene {name} has no --resolution flag to vary")
    ladder = []
    for n in resolutions:  # every rung checked before the first one runs
        ladder.append(parse_flags(module, ["--resolution", str(n), "--quiet", "--no-plot",
                                           "--output", os.path.join(output, f"n{n}")] + passthrough))
    rows = []
    print(f"study {name}: resolutions {resolutions}")
    columns = tuple(getattr(module, "STUDY_COLUMNS", ()))
    print(f"{'stress':>8} {'motion':>8} {'steps':>8} {'wall [s]':>10} {'error':>12} {'order':>7}"
          + "".join(f" {c:>16}" for c in columns))
    for n, args in zip(resolutions, ladder):
        report = execute(module, args, write_outputs=False, echo=False)
        row = {"resolution": n, "n_stress": report["n_stress"], "n_motion": report["n_motion"],
               "steps": report["steps"], "wall_run_s": report["wall_run_s"], "error": report["metrics"]["error"],
               "metrics": report["metrics"]}
        if rows:
            prev = rows[-1]
            row["order"] = math.log(prev["error"] / row["error"]) / math.log(row["resolution"] / prev["resolution"])
        rows.append(row)
        order = f"{row['order']:7.2f}" if "order" in row else f"{'':>7}"
        print(f"{row['n_stress']:8d} {row['n_motion']:8d} {row['steps']:8d} {row['wall_run_s']:10.3f} "
              f"{row['error']:12.5g} {order}" + "".join(f" {row['metrics'][c]:16.6g}" for c in columns), flush=True)
    overall = None
    if len(rows) > 1:
        overall = math.log(rows[0]["error"] / rows[-1]["error"]) / math.log(rows[-1]["resolution"] / rows[0]["resolution"])
        cost = math.log(rows[0]["error"] / rows[-1]["error"]) / math.log(rows[-1]["wall_run_s"] / rows[0]["wall_run_s"])
        print(f"observed order (first to last): {overall:.3f}; error ~ wall_time^{-cost:+.3f}")
    result = {"scene": name, "rows": rows, "observed_order": overall, "passthrough": passthrough}
    os.makedirs(output, exist_ok=True)
    write_report(os.path.join(output, f"study_{name}.json"), result)
    study_plot(os.path.join(output, f"study_{name}.png"), name, rows,
               getattr(module, "ERROR_LABEL", "error (the scene's headline metric)"), overall)
    print(f"wrote {output}/study_{name}.json and study_{name}.png")
    return result


def stress_test(args, rest, parser) -> int:
    """``wsph stress-test``: exit 0 when every case passes its check, 1 otherwise, 2 on bad input."""
    from .simulation import DeviceError
    from .stress_test import CASES, run_cases

    if rest:
        parser.error(f"unrecognized arguments: {' '.join(rest)}")
    if args.cases:
        from .stress_test import case_named

        for name in args.cases:
            try:
                case_named(name)
            except (KeyError, ValueError) as exc:
                print(f"error: wsph stress-test --cases: {str(exc).strip(chr(39))}", file=sys.stderr)
                return 2
    if args.list:
        for case in CASES:
            print(f"{case.name:18s} {case.description}")
        return 0
    try:
        results = run_cases(args.cases, quick=args.quick, device=args.device, output=args.output)
    except (DeviceError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {os.path.join(args.output, 'stress_test.json')}")
    return 0 if all(r.passed for r in results) else 1


def bench(args, rest, parser) -> int:
    """``wsph bench``: exit 0 when every size ran, 2 on bad input."""
    from .bench import run_bench
    from .simulation import DeviceError

    if rest:
        parser.error(f"unrecognized arguments: {' '.join(rest)}")
    if args.ranks:
        from .bench import run_rank_bench

        try:
            run_rank_bench(ranks=args.ranks, scene=args.scene, sizes=args.sizes, scaling=args.scaling,
                           steps=args.steps or 20, warmup=args.warmup if args.warmup is not None else 5,
                           timeout=args.timeout, depth=args.depth, captured=args.captured,
                           model_step_ms=args.model_step_ms, output=args.output)
        except (ValueError, RuntimeError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        return 0
    try:
        run_bench(sizes=args.sizes, device=args.device, steps=args.steps, warmup=3 if args.warmup is None else args.warmup,
                  neighbor_search=args.neighbor_search, profile=args.profile, profile_steps=args.profile_steps,
                  compare=not args.no_compare, hop_reach=args.hop_reach, output=args.output)
    except (DeviceError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


def device_check(args, rest) -> int:
    """``wsph device-check``: 0 when the devices agree stage by stage, 1 when they part, 2 on bad input."""
    from .device_check import check
    from .simulation import DeviceError

    try:
        module = scene_module(args.scene)
        result = check(module, parse_flags(module, rest), devices=args.devices, steps=args.steps,
                       agree_steps=args.agree_steps, tolerance=args.tolerance, reference=args.reference,
                       write_reference=args.write_reference)
    except (DeviceError, ValueError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 1 if result["first_difference"] is not None else 0


def run_help(scene: str | None) -> str:
    """``wsph run --help``: the scenes and the flags every scene takes."""
    from .runner import add_common_arguments

    common = Parser(prog="wsph run SCENE", add_help=False,
                    description="Run one scene. Scenes (wsph run SCENE --help for a scene's own flags):\n"
                                + "\n".join(f"  {n:18s} {scene_module(n).DESCRIPTION}" for n in scenes_available()),
                    formatter_class=argparse.RawDescriptionHelpFormatter)
    add_common_arguments(common)
    return common.format_help()


def _add_bench_arguments(bn):
    """The flags of ``wsph bench`` (the throughput ladder, and ``--ranks`` scaling over MPI)."""
    # bench checks its numbers itself (run_bench: "error: sizes: ..."), before any kernel loads
    bn.add_argument("--sizes", type=float, nargs="+", default=None,
                    help="approximate total particle counts, each >= 16 (default: 1e4 3e4 1e5 on the CPU, "
                         "1e5 3e5 1e6 4e6 8e6 on CUDA)")
    bn.add_argument("--device", default="cpu")
    bn.add_argument("--steps", type=int, default=None, help="timed steps per size (default 10 CPU, 100 CUDA)")
    bn.add_argument("--warmup", type=int, default=None, help="untimed steps after set-up (default 3; --ranks 5)")
    bn.add_argument("--neighbor-search", default="hash_grid", choices=["hash_grid", "refresh"],
                    help="how the timed steps build their lists (default hash_grid)")
    bn.add_argument("--profile", action="store_true", help="per-stage times (eager, synchronised)")
    bn.add_argument("--profile-steps", type=int, default=3)
    bn.add_argument("--no-compare", action="store_true", help="skip the hash grid / refresh list comparison")
    bn.add_argument("--hop-reach", type=Real(), default=None,
                    help="refresh: first two hops within this many spacings (<= 0: the full three hops)")
    bn.add_argument("--output", default=os.path.join("runs", "bench"))
    bn.add_argument("--ranks", type=int, nargs="+", default=None,
                    help="scaling over MPI ranks instead: run --scene under mpiexec -n N for each N (CPU)")
    bn.add_argument("--scene", default="noh_3d", help="--ranks: the scene (default noh_3d)")
    bn.add_argument("--scaling", default="weak", choices=["weak", "strong"],
                    help="--ranks: --sizes are particles per rank (weak) or in all (strong)")
    bn.add_argument("--timeout", type=float, default=600.0, help="--ranks: seconds per mpiexec run")
    bn.add_argument("--depth", type=float, default=3.0, help="--ranks: halo depth in search radii")
    bn.add_argument("--captured", action="store_true", help="--ranks: also time one rank with the captured graph")
    bn.add_argument("--model-step-ms", type=float, default=45.88,
                    help="--ranks: one-GPU step [ms] at 4e6 particles for the model (default: docs/benchmarks.md, H200)")


def command_parser():
    """The ``wsph`` parser with every subcommand; returns ``(parser, subparsers by name)``."""
    parser = Parser(prog="wsph", description="staggered meshless particle hydrocode (Warp)")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    sub.add_parser("list", help="list the bundled scenes")
    run = sub.add_parser("run", help="run a scene (flags after the name go to the scene)", add_help=False)
    run.add_argument("scene", nargs="?")
    st = sub.add_parser("study", help="resolution ladder: error against run time")
    st.add_argument("scene")
    st.add_argument("--resolutions", type=Int(min=1), nargs="+", required=True,
                    help="the --resolution of each run (checked against the scene's own range)")
    st.add_argument("--output", default=None)
    stress = sub.add_parser("stress-test", help="stiff, extreme and near-vacuum cases: stable or a clear error")
    stress.add_argument("--quick", action="store_true", help="reduced sizes (the ones the test suite runs)")
    stress.add_argument("--cases", nargs="+", default=None, help="run only these cases (default: all)")
    stress.add_argument("--device", default="cpu")
    stress.add_argument("--output", default=os.path.join("runs", "stress_test"))
    stress.add_argument("--list", action="store_true", help="list the cases and exit")
    bn = sub.add_parser("bench", help="3D Noh throughput ladder: step time, particle-steps/s, memory, floor")
    _add_bench_arguments(bn)
    dc = sub.add_parser("device-check", help="run a scene stage by stage on two devices: where do they part?")
    dc.add_argument("scene")
    dc.add_argument("--devices", nargs="+", default=["cpu", "cuda:0"],
                    help="reference device, then the device to check (default cpu cuda:0)")
    dc.add_argument("--steps", type=Int(min=1), default=3, help="eager steps compared after every stage (default 3)")
    dc.add_argument("--agree-steps", type=Int(min=0), default=100,
                    help="captured steps for the final density comparison (default 100; 0: skip)")
    dc.add_argument("--tolerance", type=Real(ge=0.0), default=1e-9, help="relative tolerance for float arrays")
    dc.add_argument("--reference", default=None, help="compare the last device with this file instead")
    dc.add_argument("--write-reference", default=None, help="write the first device's snapshots to this .npz")
    vf = sub.add_parser("verify", help="run the verification problems and regenerate docs/verification.md")
    vf.add_argument("--quick", action="store_true", help="the fast cases only (1D problems and the Taylor rods)")
    vf.add_argument("--cases", nargs="+", default=None, help="run only these cases (wsph verify --list)")
    vf.add_argument("--list", action="store_true", help="list the cases and exit")
    vf.add_argument("--device", default="cpu")
    vf.add_argument("--output", default=os.path.join("runs", "verify"), help="folder of the runs' reports")
    vf.add_argument("--from-reports", action="store_true",
                    help="rebuild the table from the reports already in --output; run nothing")
    vf.add_argument("--markdown", default=None, help="write the table here (e.g. docs/verification.md)")
    ab = sub.add_parser("ablate", help="the seed preset, each of this project's replacements one at a time, the "
                                       "default: error and run time (flags after the name go to the scene)")
    ab.add_argument("scene")
    ab.add_argument("--device", default="cpu")
    ab.add_argument("--output", default=None, help="folder for ablation_SCENE.json/.md (default runs/ablation_SCENE)")
    ab.add_argument("--markdown", default=None, help="also write the markdown table to this file")
    ab.add_argument("--append", action="store_true", help="append to --markdown instead of overwriting it")
    ab.add_argument("--base-search", default="refresh", choices=["refresh", "hash_grid"],
                    help="search of the seed-based rows: refresh (the seed's, default) or hash_grid (the same "
                         "lists, cheaper in 2D; the search row is then left out)")
    ab.add_argument("--max-wall", type=float, default=None,
                    help="wall-clock allowance per row [s]: a row that uses it stops and says where (default: none)")
    ab.add_argument("--skip", nargs="+", default=None, metavar="TEXT",
                    help="leave out the rows whose label contains TEXT (they are listed as not run)")
    gr = sub.add_parser("graph", help="print a scene's step: stages in order, kernels, reads and writes "
                                      "(flags after the name go to the scene)")
    gr.add_argument("scene")
    pc = sub.add_parser("precompile", help="compile every kernel module for CUDA ahead of time (no GPU needed)")
    pc.add_argument("--arch", type=int, nargs="+", default=[90], help="CUDA architectures (default 90: H100/H200)")
    pc.add_argument("--cache", default=None, help="kernel-cache folder to fill (default: Warp's current one)")
    return parser, sub.choices


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser, commands = command_parser()
    args, rest = parser.parse_known_args(argv)
    if args.command == "graph":
        from .step import graph_main

        return graph_main(args.scene, rest)
    if args.command == "precompile":
        from .precompile import precompile

        precompile(args.arch, args.cache)
        return 0
    if args.command == "ablate":
        from .ablate import main as ablate_main

        return ablate_main(args, rest)
    if args.command == "device-check":
        return device_check(args, rest)
    if args.command == "verify":
        from .verify import main as verify_main

        try:
            return verify_main(args)
        except UsageError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
    if args.command == "bench":
        return bench(args, rest, commands["bench"])
    if args.command == "stress-test":
        return stress_test(args, rest, parser)
    if args.command == "list":
        for name in scenes_available():
            print(f"{name:16s} {scene_module(name).DESCRIPTION}")
        return 0
    if args.command == "run":
        from .runner import main as run_main

        if args.scene is None or args.scene.startswith("-"):
            if args.scene in ("-h", "--help") or any(a in ("-h", "--help") for a in rest):
                print(run_help(None))
                return 0
            print("error: wsph run: name a scene (wsph run --help lists them)", file=sys.stderr)
            return 2
        try:
            module = scene_module(args.scene)
        except UsageError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        return run_main(module, rest)
    if args.command == "study":
        from .memory import OutOfMemory
        from .runner import AnalysisFailed, RunStopped
        from .simulation import DeviceError, SimulationFault

        try:
            study(args.scene, args.resolutions, args.output or os.path.join("runs", f"study_{args.scene}"), rest)
        except (UsageError, OutOfMemory, DeviceError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        except (AnalysisFailed, SimulationFault) as exc:
            print(f"failed: {exc}", file=sys.stderr)
            return 1
        except RunStopped as exc:
            print(f"stopped: {exc}", file=sys.stderr)
            return exc.status
        return 0
    return 2


if __name__ == "__main__":
    sys.exit(main())
