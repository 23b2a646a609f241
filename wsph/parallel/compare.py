"""Run a scene for a number of steps on the ranks of ``mpiexec`` (or on one rank without it)
and write the gathered state to an .npz file; with ``--reference`` compare it with a file
written by one rank and print the largest relative difference per field.

    mpiexec -n 2 python -m wsph.parallel.compare noh_1d --steps 100 --out two.npz -- --resolution 60
    python -m wsph.parallel.compare noh_1d --steps 100 --out one.npz -- --resolution 60
    python -m wsph.parallel.compare --diff one.npz two.npz
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np


def state_arrays(sim) -> dict:
    """Host copies of every state array, named "motion.X" / "stress.X" (the fields() view)."""
    out = {}
    for group, fields in sim.fields().items():
        for name, value in fields.items():
            out[f"{group}.{name}"] = np.asarray(value)
    out["run.clock"] = sim.clock.numpy()
    return out


def relative_differences(a: dict, b: dict) -> dict:
    """Per field: max |a - b| / max |b| (0 where both are all zero)."""
    out = {}
    for key in sorted(set(a) & set(b)):
        x, y = np.asarray(a[key], dtype=np.float64), np.asarray(b[key], dtype=np.float64)
        if x.shape != y.shape:
            out[key] = float("inf")
            continue
        scale = float(np.max(np.abs(y))) if y.size else 0.0
        diff = float(np.max(np.abs(x - y))) if y.size else 0.0
        out[key] = diff / scale if scale > 0 else diff
    return out


def _poison(sim, index: int):
    velocity = sim.motion.velocity.numpy().copy()
    velocity[index] = np.nan
    sim.motion.velocity.assign(velocity)


def _shrink_lists(sim):
    """Every neighbour list of ``sim`` cut to a third of its capacity (it overflows)."""
    for lists in sim._all_lists():
        lists.allocate(max(1, lists.capacity // 3))
    if sim.transpose is not None:
        sim.transpose.resize()


def _skew(node):
    """Every cut of an RCB tree moved to +inf: all particles fall to the lowest rank."""
    if isinstance(node, int):
        return
    node.value = float("inf")
    _skew(node.lower)
    _skew(node.upper)


def single_steps(sim, steps: int):
    """One rank: ``steps`` steps with a fault check every ``cadence`` (as Simulation.run does)."""
    done = 0
    while done < steps:
        n = min(sim.cadence, steps - done)
        sim.advance(n)
        done += n
        fault = sim.fault.numpy()
        if fault[0]:
            sim._fail(fault)
        if sim.overflow.numpy().any():
            raise RuntimeError("a neighbour list overflowed: give the reference run a larger capacity")
        sim._keep_good_state()


def _parser() -> argparse.ArgumentParser:
    """The flags of ``python -m wsph.parallel.compare`` (scene flags follow ``--``)."""
    parser = argparse.ArgumentParser(prog="python -m wsph.parallel.compare")
    parser.add_argument("scene", nargs="?")
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--cadence", type=int, default=50)
    parser.add_argument("--depth", type=float, default=3.0)
    parser.add_argument("--out", default=None)
    parser.add_argument("--restart", default=None, help="continue from this state file")
    parser.add_argument("--checkpoint", default=None, help="write a state file here at the end")
    parser.add_argument("--eager", action="store_true", help="one rank: launch the stages eagerly (no graph)")
    parser.add_argument("--poison", type=int, default=None, metavar="I",
                        help="set motion particle I's velocity to NaN first (a fault on one rank)")
    parser.add_argument("--fail-rank", type=int, default=None, metavar="R",
                        help="rank R raises at its first host check (an error on one rank)")
    parser.add_argument("--skew-cuts", action="store_true",
                        help="after the start, move every cut past all particles: at the first host check the "
                             "present cuts leave ranks without particles (the run must re-cut)")
    parser.add_argument("--shrink-lists", action="store_true",
                        help="several ranks: rank 0's neighbour lists cut to a third of their capacity after the "
                             "start, so they overflow and every rank redoes the interval with larger ones")
    parser.add_argument("--diff", nargs=2, default=None, metavar=("REFERENCE", "OTHER"))
    return parser


def split_scene_flags(argv=None) -> tuple[list, list]:
    """The command line (``sys.argv[1:]`` by default) split at ``--``: (the tool's own flags,
    the scene's flags)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--" not in argv:
        return argv, []
    cut = argv.index("--")
    return argv[:cut], argv[cut + 1:]


def main(argv=None) -> int:
    argv, scene_argv = split_scene_flags(argv)
    args = _parser().parse_args(argv)
    if args.diff:
        a, b = (dict(np.load(p)) for p in args.diff)
        diffs = relative_differences(b, a)
        for key, value in diffs.items():
            equal = np.array_equal(a[key], b[key])
            print(f"  {key:32s} {'EQUAL' if equal else f'{value:.3e}'}")
        return 0
    from ..runner import make_parser, scene_module
    from ..simulation import Simulation, SimulationFault
    from .run import DistributedRun, RankError, world

    module = scene_module(args.scene)
    scene = module.build(make_parser(module).parse_args(scene_argv))
    scene.validate()
    comm = world()
    start = time.perf_counter()
    rank = 0 if comm is None else comm.Get_rank()
    try:
        if comm is None:
            sim = Simulation(scene, device="cpu", cadence=args.cadence, capture=not args.eager)
            if args.restart:
                sim.restore(args.restart)
            if args.poison is not None:
                _poison(sim, args.poison)
            stepping = time.perf_counter()
            single_steps(sim, args.steps)
            stepping = time.perf_counter() - stepping
        else:
            sim = DistributedRun(scene, comm, device="cpu", depth=args.depth, cadence=args.cadence)
            if args.restart:
                sim.restore(args.restart)
            if args.poison is not None:
                if rank == 0:  # rank 0's template is the state it distributes
                    _poison(sim.template, args.poison)
                sim.reload_from_template()
            if args.shrink_lists and rank == 0:
                _shrink_lists(sim.local)
            if args.skew_cuts:
                _skew(sim.decomposition.tree)
            if args.fail_rank is not None and rank == args.fail_rank:
                def fail(run):
                    raise RuntimeError(f"injected failure on rank {run.rank}")
                sim.check_hook = fail
            stepping = time.perf_counter()
            sim.run_steps(args.steps)
            stepping = time.perf_counter() - stepping
    except (SimulationFault, RankError) as exc:
        print(f"rank {rank} stopped: {type(exc).__name__}: {exc}", flush=True)
        return 3
    wall = time.perf_counter() - start
    rep = sim.report() if comm is not None else None  # collective: every rank
    if rank == 0:
        if args.out:
            np.savez(args.out, **state_arrays(sim))
        if args.checkpoint:
            sim.write_checkpoint(args.checkpoint)
        extra = ""
        if comm is not None:
            extra = (f", ranks {rep['ranks']}, rebuilds {rep['rebuilds']}, rebalances {rep['rebalances']}, "
                     f"regrows {rep['regrows']}, "
                     f"migrated {rep['migrated']}, ") + ", ".join(
                f"r{e['rank']}: {e['owned']}+{e['ghosts']} ghosts, sent {e['bytes_sent'] / 1e6:.2f} MB, "
                f"memory local {e['memory']['local_run'] / 1e6:.1f} MB template {e['memory']['template'] / 1e6:.1f} MB "
                f"peak rss {e['memory']['peak_rss'] / 1e6:.0f} MB, " + " ".join(f"{k} {v:.2f}" for k, v in e['seconds'].items())
                for e in rep["per_rank"])
        print(f"{args.scene}: {sim.step_count()} steps, t = {sim.time_now():.6g} us, wall {wall:.1f} s, steps {stepping:.2f} s, "
              f"particles {sim.motion.count + sim.stress.count}{extra}",
              flush=True)
    elif args.checkpoint:
        sim.write_checkpoint(args.checkpoint)
    return 0


if __name__ == "__main__":
    sys.exit(main())
