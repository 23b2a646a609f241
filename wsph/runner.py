"""The common part of every scene script: flags, the run, the printout and the outputs.

A scene module (``scenes/NAME.py``) provides:

* ``DESCRIPTION`` (one line) and ``add_arguments(parser)`` for its own flags;
* ``build(args) -> Scene``;
* ``analyse(sim, args) -> dict``: errors against the exact solution, as ``{name: value}``,
  with ``"error"`` the headline number used by ``wsph study``;
* ``plot(sim, args, path)``: a PNG of the result beside the exact solution;
* ``checks(metrics, args) -> list[(name, passed, text)]`` (optional): acceptance checks.

:func:`execute` runs it and writes ``OUT/NAME.h5`` (final state), ``OUT/NAME.json``
(everything printed) and ``OUT/NAME.png``. ``--checkpoint-every T`` (us) or ``Nsteps`` adds
restart files under ``OUT/checkpoints/`` (the last ``--checkpoint-keep`` kept);
``--restart FILE`` continues from any state file wsph wrote (checkpoint, snapshot, final
or last good state).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import time

from .io.report import write_report


def scene_module(name: str):
    """Import ``wsph.scenes.NAME`` with a clear error for an unknown name."""
    try:
        return importlib.import_module(f"wsph.scenes.{name}")
    except ModuleNotFoundError as exc:
        if exc.name != f"wsph.scenes.{name}":
            raise
        from . import scenes_available

        raise SystemExit(f"scene: unknown scene {name!r}; available: {', '.join(scenes_available())}") from None


def checkpoint_cadence(text: str) -> tuple[str, float]:
    """``"0.5"`` -> ("time", 0.5) [us]; ``"200steps"`` -> ("steps", 200)."""
    value = str(text).strip()
    try:
        if value.endswith("steps"):
            n = int(value[:-5])
            if n < 1:
                raise ValueError
            return ("steps", n)
        t = float(value)
        if not (t > 0 and t < float("inf")):
            raise ValueError
        return ("time", t)
    except ValueError:
        raise argparse.ArgumentTypeError(f"checkpoint-every: expected a time > 0 in us (0.5) or a step count "
                                         f"(200steps), got {text!r}") from None


def add_common_arguments(parser: argparse.ArgumentParser):
    parser.add_argument("--device", default="cpu", help="Warp device: cpu (default), cuda, cuda:0, ...")
    parser.add_argument("--output", default=None, help="output folder (default: runs/<scene>)")
    parser.add_argument("--t-end", type=float, default=None, help="end time [us] (default: the scene's)")
    parser.add_argument("--snapshots", type=float, nargs="*", default=(), help="extra HDF5 snapshot times [us]")
    parser.add_argument("--no-capture", action="store_true", help="launch stages eagerly instead of a graph")
    parser.add_argument("--cadence", type=int, default=50, help="steps between host checks")
    parser.add_argument("--no-plot", action="store_true", help="skip the PNG")
    parser.add_argument("--quiet", action="store_true", help="no progress lines")
    parser.add_argument("--strict", action="store_true", help="exit with status 1 when an acceptance check fails")
    parser.add_argument("--checkpoint-every", type=checkpoint_cadence, default=None, metavar="T|Nsteps",
                        help="write a restart file every T us (e.g. 0.1) or every N steps (e.g. 500steps)")
    parser.add_argument("--checkpoint-keep", type=int, default=3, help="checkpoints kept (the last N; default 3)")
    parser.add_argument("--restart", default=None, metavar="FILE", help="continue from this state file")


def make_parser(module) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=module.__name__.rsplit(".", 1)[-1], description=module.DESCRIPTION)
    module.add_arguments(parser)
    add_common_arguments(parser)
    return parser


def execute(module, args, write_outputs: bool = True, echo: bool = True) -> dict:
    """Build, run, analyse and report one scene; returns the report dict."""
    from .io.hdf5 import CheckpointWriter, write_state
    from .simulation import Simulation

    scene = module.build(args)
    name = scene.name
    out = args.output or os.path.join("runs", name)
    if args.t_end is not None:
        scene.t_end = float(args.t_end)
        scene.validate()
    say = print if echo else (lambda *a, **k: None)
    sim = Simulation(scene, device=args.device, capture=not args.no_capture, cadence=args.cadence,
                     progress=not args.quiet, failure_path=os.path.join(out, f"{name}_last_good.h5"))
    say(f"{name}: {sim.motion.count} motion + {sim.stress.count} stress particles, {scene.geometry} "
        f"{scene.dim}D, device {sim.device}, t_end = {scene.t_end:g} us")
    say(f"  kernel compilation/load {sim.wall_compile:.2f} s ({len(sim.graph.modules())} modules), "
        f"setup {sim.wall_setup:.2f} s")
    restart = getattr(args, "restart", None)
    if restart:
        changed = sim.restore(restart)
        say(f"  restarted from {restart} at t = {sim.time_now():.6g} us, step {sim.step_count()}")
        for line in changed:
            say(f"  note: scene control changed since the file was written ({line}); "
                f"the continuation is not the original run")
    every = getattr(args, "checkpoint_every", None)
    if every is not None:
        kind, value = every
        sim.checkpoints = CheckpointWriter(os.path.join(out, "checkpoints"), name,
                                           every_time=value if kind == "time" else None,
                                           every_steps=value if kind == "steps" else None,
                                           keep=getattr(args, "checkpoint_keep", 3))
    energy0 = sim.initial_energy
    t_start = sim.time_now()
    for t_snap in sorted(t for t in args.snapshots if t_start < t < scene.t_end):
        sim.run(until=t_snap)
        if write_outputs:
            write_state(os.path.join(out, f"{name}_t{t_snap:g}.h5"), sim)
    result = sim.run()
    say(f"  {result.steps} steps to t = {result.time:.6g} us in {result.wall_run:.2f} s "
        f"({result.particle_steps_per_second:.3g} particle-steps/s)")
    budget = result.energy
    if "residual" in budget:
        say(f"  energy budget [Mbar cc]: total {energy0['total']:.10g} -> {budget['total']:.10g}; "
            f"prescribed velocities (motion) {budget['work_prescribed_motion']:.4g}, "
            f"stress work - force work (prescribed stress velocities, contact, hourglass) "
            f"{budget['work_prescribed_stress']:.4g}, other internal-energy sources "
            f"{'(with the centred update: + its time-centring error) ' if scene.energy_scheme == 'centred' else ''}"
            f"{budget['other_internal']:.4g}, "
            f"residual {budget['residual']:.3g} ({budget['relative_residual']:.2g} of the total)")
    metrics = module.analyse(sim, args)
    report = {
        "scene": name, "device": result.device, "n_motion": result.n_motion, "n_stress": result.n_stress,
        "steps": result.steps, "time_us": result.time, "wall_run_s": result.wall_run,
        "wall_compile_s": result.wall_compile, "wall_setup_s": result.wall_setup,
        "particle_steps_per_s": result.particle_steps_per_second, "neighbor_capacity": result.neighbor_capacity,
        "neighbor_regrows": result.regrows, "energy_initial": energy0, "energy_final": result.energy,
        "parameters": {k: v for k, v in vars(args).items() if not callable(v)}, "metrics": metrics,
    }
    for key, value in metrics.items():
        say(f"  {key} = {value:.6g}" if isinstance(value, float) else f"  {key} = {value}")
    checks = module.checks(metrics, args) if hasattr(module, "checks") else []
    report["checks"] = [{"name": n, "passed": bool(p), "detail": d} for n, p, d in checks]
    for n, p, d in checks:
        say(f"  [{'PASS' if p else 'FAIL'}] {n}: {d}")
    if sim.checkpoints is not None:
        report["checkpoints"] = sim.checkpoints.existing()
    if restart:
        report["restarted_from"] = restart
    if write_outputs:
        write_state(os.path.join(out, f"{name}.h5"), sim)
        if scene.dim > 1:
            try:
                from .io.vtk import write_vtk

                write_vtk(os.path.join(out, name), sim)
                say(f"  wrote VTK point clouds {out}/{name}_motion.vtp, {name}_stress.vtp")
            except ImportError as exc:  # pyvista is optional on headless GPU nodes
                say(f"  VTK skipped: {exc}")
        if not args.no_plot:
            try:
                module.plot(sim, args, os.path.join(out, f"{name}.png"))
            except ImportError as exc:  # matplotlib is optional on headless GPU nodes
                say(f"  PNG skipped: {exc}")
                args.no_plot = True
        write_report(os.path.join(out, f"{name}.json"), report)
        say(f"  wrote {out}/{name}.h5, {name}.json" + ("" if args.no_plot else f", {name}.png"))
    return report


def main(module, argv=None) -> int:
    """Run a scene from the command line. Bad input (scene fields, device, restart file)
    and guarded failures print one clear line and exit with status 2 (1 for a failed run)."""
    from .io.hdf5 import RestartError
    from .scene import SceneError
    from .simulation import DeviceError, SimulationFault

    args = make_parser(module).parse_args(argv)
    t0 = time.perf_counter()
    try:
        report = execute(module, args)
    except (SceneError, DeviceError, RestartError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except SimulationFault as exc:
        print(f"failed: {exc}", file=sys.stderr)
        return 1
    print(f"  total wall time {time.perf_counter() - t0:.2f} s", file=sys.stderr)
    if args.strict and not all(c["passed"] for c in report["checks"]):
        return 1
    return 0
