"""The common part of every scene script: parameters, the run, the printout and the outputs.

A scene module (``scenes/NAME.py``) provides:

* ``DESCRIPTION`` (one line) and ``Params``, a dataclass of :class:`wsph.params.Params` that
  declares the scene's parameters once (type, default, range or choices, unit, help; see
  :mod:`wsph.params`) with its end time ``T_END`` and, in ``Params.check``, the conditions
  between fields; the same declaration gives the flags of ``wsph run NAME`` and the Python
  API (``noh_1d.build(noh_1d.Params(resolution=100))``);
* ``particle_counts(params) -> (n_motion, n_stress)`` (optional): the counts without building,
  for the memory estimate;
* ``build(params) -> Scene``;
* ``analyse(sim, params) -> dict``: errors against the exact solution, as ``{name: value}``,
  with ``"error"`` the headline number used by ``wsph study``; a value that cannot be
  measured is NaN with its reason in ``metrics["notes"][name]``;
* ``plot(sim, params, path)``: a PNG of the result beside the exact solution;
* ``checks(metrics, params) -> list[(name, passed, text)]`` (optional): acceptance checks.

The options every run takes (device, output, end time, snapshots, ...) are
:class:`RunOptions`; :func:`arguments` gives one object holding both (``arguments(noh_1d,
resolution=100, t_end=0.2)``), which is what the analysis and the checks receive from a run.
:func:`execute` checks every flag (before anything is allocated), the memory estimate and
the output folder, runs the scene and writes ``OUT/NAME.h5`` (final state, written before
the analysis), ``OUT/NAME.json`` (everything printed) and ``OUT/NAME.png``.
``--checkpoint-every T`` (us) or ``Nsteps`` adds restart files under ``OUT/checkpoints/``
(the last ``--checkpoint-keep`` kept); ``--restart FILE`` continues from any state file wsph
wrote (checkpoint, snapshot, final, interrupted or last good state). SIGINT / SIGTERM stop
the run at the next host check and write ``OUT/NAME_interrupted.h5``; a second SIGINT
aborts at once. ``--dry-run`` prints counts, stages, memory and a run-time estimate.
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
import time
from dataclasses import dataclass

from .io.report import say_energy, write_report
from .options import RunOptions, add_common_arguments, checkpoint_cadence  # noqa: F401 (re-exported)
from .params import Params, Parser, UsageError

#: exit status of a run stopped by a signal (the shell's 128 + signal number)
EXIT_SIGNAL = {"SIGINT": 130, "SIGTERM": 143}


class RunStopped(RuntimeError):
    """The run was interrupted; its state was written (``path``) unless aborted."""

    def __init__(self, message: str, status: int):
        super().__init__(message)
        self.status = status


class AnalysisFailed(RuntimeError):
    """The run finished and its state was written, but the analysis (or plot) raised."""


def scene_module(name: str):
    """Import ``wsph.scenes.NAME`` with a clear error for an unknown name."""
    try:
        return importlib.import_module(f"wsph.scenes.{name}")
    except ModuleNotFoundError as exc:
        if exc.name != f"wsph.scenes.{name}":
            raise
        from . import scenes_available

        raise UsageError("scene", f"unknown scene {name!r}; available: {', '.join(scenes_available())}") from None


_ARGUMENT_CLASSES: dict = {}


def arguments_class(module) -> type:
    """The dataclass of a scene run: the scene's ``Params`` and the :class:`RunOptions` in one
    (an instance is a ``module.Params``, so ``module.build`` takes it)."""
    scene_params = module.Params
    if scene_params not in _ARGUMENT_CLASSES:
        def check(self):
            scene_params.check(self)
            RunOptions.check(self)

        name = module.__name__.rsplit(".", 1)[-1]
        cls = type(f"{name}_arguments", (scene_params, RunOptions), {"check": check, "__module__": module.__name__})
        _ARGUMENT_CLASSES[scene_params] = dataclass(cls)
    return _ARGUMENT_CLASSES[scene_params]


def make_parser(module) -> argparse.ArgumentParser:
    """The command line of a scene: its own flags, then the common ones; ``parse_args``
    returns the checked :func:`arguments_class` instance."""
    parser = Parser(prog=module.__name__.rsplit(".", 1)[-1], description=module.DESCRIPTION,
                    params_class=arguments_class(module))
    module.Params.add_arguments(parser)
    add_common_arguments(parser)
    return parser


def parse_flags(module, argv) -> Params:
    """A scene's arguments from command-line words (``["--resolution", "100"]``), for the tools
    that pass a command line through to a scene (ablate, device-check)."""
    return make_parser(module).parse_args(list(argv))


def arguments(module, **values) -> Params:
    """The Python API's way to a scene's arguments: the defaults with ``values`` (field names:
    ``arguments(noh_1d, resolution=100, t_end=0.2)``), scene parameters and run options in one
    object, checked against the same declarations as the command line
    (:class:`wsph.params.UsageError` on a bad one)."""
    return arguments_class(module).with_values(**values)


def validate(module, args) -> Params:
    """Check ``args`` again (after fields were changed in place): every field, then the
    conditions between them. Returns ``args``."""
    args.__post_init__()
    return args


def check_output(out: str):
    """The output folder must be a folder (or creatable) and writable: checked before the
    first step, so a finished run is never lost at the final write."""
    if os.path.exists(out) and not os.path.isdir(out):
        raise UsageError("--output", f"{out!r} is a file, not a folder")
    try:
        os.makedirs(out, exist_ok=True)
        probe = os.path.join(out, f".wsph_write_test_{os.getpid()}")
        with open(probe, "w") as f:
            f.write("")
        os.remove(probe)
    except OSError as exc:
        raise UsageError("--output", f"{out!r} is not a writable folder ({exc.strerror or exc})") from None


def uncached_modules(modules, device) -> list:
    """The Warp modules with no compiled binary for ``device`` in the kernel cache (all of
    them when the cache cannot be read: Warp's cache layout is not a public interface)."""
    import warp as wp

    missing = []
    for module in modules:
        try:
            found = False
            for block in {module.options["block_dim"], 1}:  # Warp builds CPU modules with block_dim 1
                folder = os.path.join(wp.config.kernel_cache_dir, module.get_module_identifier(block))
                found |= os.path.exists(os.path.join(folder, module._get_compile_output_name(device, block_dim=block)))
            if not found:
                missing.append(module)
        except Exception:  # noqa: BLE001 - any change in Warp's internals: assume a compile
            missing.append(module)
    return missing


def _compile_notice(say):
    def announce(modules, device):
        missing = uncached_modules(modules, device)
        if missing:
            per_module = 8 if device.is_cpu else 4  # seconds per module, measured cold on 2 CPU cores
            say(f"  compiling {len(missing)} kernel modules for {device.alias}, about {per_module * len(missing)} s "
                f"the first time; later runs load them from the kernel cache")
    return announce


class _Signals:
    """SIGINT/SIGTERM: ask ``sim`` to stop at its next host check; a second SIGINT aborts."""

    def __init__(self, sim):
        self.sim = sim
        self.previous = {}

    def handler(self, signum, frame):
        name = signal.Signals(signum).name
        if self.sim.stop_requested:
            raise KeyboardInterrupt  # the second one: abort now, nothing written
        self.sim.stop_requested = name
        print(f"\n  {name}: stopping at the end of the current batch of steps and writing the state "
              f"(again to abort at once)", file=sys.stderr, flush=True)

    def __enter__(self):
        for sig in (signal.SIGINT, signal.SIGTERM):
            try:
                self.previous[sig] = signal.signal(sig, self.handler)
            except ValueError:  # not the main thread: no handlers (the run is not interruptible)
                pass
        return self

    def __exit__(self, *exc):
        for sig, old in self.previous.items():
            signal.signal(sig, old)
        return False


def _format(value, key, notes) -> str:
    if isinstance(value, float):
        if value != value:
            return f"nan ({notes.get(key, 'not defined for this run')})"
        return f"{value:.6g}"
    return f"{value}"


def print_dry_run(module, args, device, say):
    from .memory import dry_run, human

    info = dry_run(module, args, device)
    name = module.__name__.rsplit(".", 1)[-1]
    say(f"{name} (dry run, nothing allocated on {device}): {info['n_motion']} motion + {info['n_stress']} stress "
        f"particles, end time {info['t_end']:g} us")
    say(f"  stages ({len(info['stages'])}, {info['modules']} kernel modules): {', '.join(info['stages'])}")
    free = "unknown" if info["free_bytes"] is None else f"{human(info['free_bytes'])} ({info['free_source']})"
    say(f"  memory: about {human(info['estimate_bytes'])} of device arrays; free: {free}")
    say(f"  run time: about {info['steps_estimate']:.3g} steps, {info['run_seconds_estimate']:.3g} s on the CPU "
        f"(from {info['probe_particles']} particles over 5 steps; dt and the cost per step change during a run)")
    return info


def with_method_flags(scene, args):
    """``scene`` with ``--method``, ``--energy-scheme``, ``--integration-correction`` applied, validated."""
    if getattr(args, "method", "default") != "default":
        from .methods import apply_method

        scene = apply_method(scene, args.method)
    if getattr(args, "energy_scheme", None) is not None:
        scene.energy_scheme = args.energy_scheme
    if getattr(args, "integration_correction", None) is not None:
        scene.integration_correction = int(args.integration_correction)
    scene.validate()
    return scene


def execute(module, args, write_outputs: bool = True, echo: bool = True) -> dict:
    """Check, build, run, write, analyse and report one scene; returns the report dict.

    Raises :class:`UsageError` for a bad flag, :class:`wsph.memory.OutOfMemory` when the run
    does not fit, :class:`RunStopped` after SIGINT/SIGTERM (the state written), and
    :class:`AnalysisFailed` (state written) when the analysis raises.
    """
    from .io.progress import Progress
    from .memory import check_fits
    from .simulation import Simulation, resolve_device

    if not isinstance(args, RunOptions):  # a scene's own Params: with the default run options
        args = arguments(module, **args.values())
    validate(module, args)
    say = print if echo else (lambda *a, **k: None)
    resolve_device(args.device)  # an absent device is one line before anything is built
    if getattr(args, "dry_run", False):
        return {"dry_run": print_dry_run(module, args, args.device, say)}
    check_fits(module, args, args.device)
    scene_name = module.__name__.rsplit(".", 1)[-1]
    out = args.output or os.path.join("runs", scene_name)
    if write_outputs:
        check_output(out)
    try:
        scene = module.build(args)
    except UsageError:
        raise
    except ValueError as exc:  # the scene's own checks (SceneError and lattice errors name the field)
        raise UsageError("scene", str(exc)) from None
    scene = with_method_flags(scene, args)
    name = scene.name
    if args.t_end is not None:
        scene.t_end = float(args.t_end)
        scene.validate()
    for t in args.snapshots:
        if not t < scene.t_end:
            raise UsageError("--snapshots", f"snapshot time {t:g} us is not before the end time {scene.t_end:g} us")
    from functools import partial

    from .parallel import DistributedRun, world

    comm = world()  # several ranks under mpiexec: the distributed run (docs/parallel.md)
    if comm is not None and comm.Get_rank() > 0:  # rank 0 alone prints and writes
        args.quiet, write_outputs, say = True, False, (lambda *a, **k: None)
    progress = Progress(name, enabled=not args.quiet)
    make = Simulation if comm is None else partial(DistributedRun, comm=comm)
    sim = make(scene, device=args.device, capture=not args.no_capture, cadence=args.cadence,
               progress=not args.quiet, neighbor_search=getattr(args, "neighbor_search", None),
               failure_path=os.path.join(out, f"{name}_last_good.h5"),
               on_compile=None if args.quiet else _compile_notice(lambda text: print(text, file=sys.stderr,
                                                                                     flush=True)))
    sim.on_progress = progress
    signals = _Signals(sim).__enter__()  # from here on a signal stops the run at a host check
    try:
        return _run(module, args, sim, scene, progress, out, scene_name, write_outputs, say)
    finally:
        signals.__exit__(None, None, None)


def _run(module, args, sim, scene, progress, out, scene_name, write_outputs, say) -> dict:
    from .io.hdf5 import write_state

    name = scene.name
    say(f"{name}: {sim.motion.count} motion + {sim.stress.count} stress particles, {scene.geometry} "
        f"{scene.dim}D, device {sim.device}, t_end = {scene.t_end:g} us", flush=True)
    say(f"  kernel compilation/load {sim.wall_compile:.2f} s ({len(sim.graph.modules())} modules), "
        f"setup {sim.wall_setup:.2f} s", flush=True)
    restart = _restart_and_checkpoints(args, sim, out, name, say)
    energy0 = sim.initial_energy
    result = _advance(args, sim, scene, progress, out, scene_name, write_outputs)
    if getattr(sim, "rank", 0) > 0:  # a distributed run: rank 0 alone holds the state, reports and writes
        return {"scene": name, "rank": sim.rank}
    say(f"  {result.steps} steps to t = {result.time:.6g} us in {result.wall_run:.2f} s "
        f"({result.particle_steps_per_second:.3g} particle-steps/s)")
    if getattr(result, "parallel", None):  # a distributed run: per-rank counts and exchange time
        say("  ranks: " + "; ".join(f"{r['rank']}: {r['owned']} owned + {r['ghosts']} ghosts, exchange "
                                    f"{r['seconds']['exchange']:.2f} s" for r in result.parallel["per_rank"]))
    say_energy(say, scene.energy_scheme, energy0, result.energy)
    final = os.path.join(out, f"{name}.h5")
    if write_outputs:  # the state first: a failing analysis or plot never loses the run
        write_state(final, sim)
    report = {
        "scene": name, "device": result.device, "n_motion": result.n_motion, "n_stress": result.n_stress,
        "steps": result.steps, "time_us": result.time, "wall_run_s": result.wall_run,
        "wall_compile_s": result.wall_compile, "wall_setup_s": result.wall_setup,
        "particle_steps_per_s": result.particle_steps_per_second, "neighbor_capacity": result.neighbor_capacity,
        "neighbor_regrows": result.regrows, "energy_initial": energy0, "energy_final": result.energy,
        "parameters": {k: v for k, v in vars(args).items() if not callable(v)},
    }
    if getattr(result, "parallel", None):
        report["parallel"] = result.parallel
    metrics, notes, checks, failure = _analyse(module, args, sim)
    report["metrics"] = metrics
    report["metric_notes"] = notes
    for key, value in metrics.items():
        say(f"  {key} = {_format(value, key, notes)}")
    report["checks"] = [{"name": n, "passed": bool(p), "detail": d} for n, p, d in checks]
    for n, p, d in checks:
        say(f"  [{'PASS' if p else 'FAIL'}] {n}: {d}")
    if sim.checkpoints is not None:
        report["checkpoints"] = sim.checkpoints.existing()
    if restart:
        report["restarted_from"] = restart
    if write_outputs:
        failure = _write_pictures(module, args, sim, out, name, failure, say)
        if failure is not None:
            report["failure"] = failure
        write_report(os.path.join(out, f"{name}.json"), report)
        wrote = [f"{name}.h5", f"{name}.json"] + ([] if args.no_plot or failure else [f"{name}.png"])
        say(f"  wrote {out}/{', '.join(wrote)}")
    if failure is not None:
        raise AnalysisFailed(f"{failure} (the final state is in {final})" if write_outputs else failure)
    return report


def _restart_and_checkpoints(args, sim, out, name, say) -> str | None:
    """``--restart``: continue from the file (and say which scene controls changed);
    ``--checkpoint-every``: attach the checkpoint writer. Returns the restart file or None."""
    from .io.hdf5 import CheckpointWriter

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
    return restart


def _advance(args, sim, scene, progress, out, scene_name, write_outputs):
    """Run to the end, writing the snapshots on the way; a signal writes the state and raises
    :class:`RunStopped`. Returns the run's result."""
    from .io.hdf5 import write_state
    from .simulation import RunInterrupted

    name = scene.name
    t_start = sim.time_now()
    try:
        for t_snap in sorted(t for t in args.snapshots if t_start < t < scene.t_end):
            sim.run(until=t_snap)
            if write_outputs:
                write_state(os.path.join(out, f"{name}_t{t_snap:g}.h5"), sim)
        result = sim.run()
    except RunInterrupted as exc:
        progress.close()
        path = os.path.join(out, f"{name}_interrupted.h5")
        if getattr(sim, "rank", 0) == 0:  # a distributed run: rank 0 holds the gathered state
            write_state(path, sim, extra={"interrupted": exc.reason})
        raise RunStopped(f"interrupted ({exc}); state written to {path}; continue with "
                         f"`wsph run {scene_name} --restart {path}` and the same flags",
                         EXIT_SIGNAL.get(exc.reason, 1)) from None
    except KeyboardInterrupt:
        progress.close()
        raise RunStopped("aborted (second interrupt); nothing written", 130) from None
    progress.close()
    return result


def _analyse(module, args, sim):
    """(metrics, notes, checks, failure): the scene's analysis and checks; a raising analysis
    is ``failure`` (one line) unless ``--debug``."""
    failure = None
    try:
        metrics = module.analyse(sim, args)
        checks = module.checks(metrics, args) if hasattr(module, "checks") else []
    except Exception as exc:  # noqa: BLE001 - reported in one line; the state is on disk
        if getattr(args, "debug", False):
            raise
        failure = f"analysis failed: {type(exc).__name__}: {exc}"
        metrics, checks = {}, []
    notes = metrics.pop("notes", {}) if isinstance(metrics.get("notes"), dict) else {}
    return metrics, notes, checks, failure


def _write_pictures(module, args, sim, out, name, failure, say):
    """The VTK point clouds (multi-D) and the PNG; returns ``failure`` (a failed plot's line)."""
    if sim.scene.dim > 1:
        try:
            from .io.vtk import write_vtk

            write_vtk(os.path.join(out, name), sim)
            say(f"  wrote VTK point clouds {out}/{name}_motion.vtp, {name}_stress.vtp")
        except ImportError as exc:  # pyvista is optional on headless GPU nodes
            say(f"  VTK skipped: {exc}")
    if not args.no_plot and failure is None:
        try:
            module.plot(sim, args, os.path.join(out, f"{name}.png"))
        except ImportError as exc:  # matplotlib is optional on headless GPU nodes
            say(f"  PNG skipped: {exc}")
            args.no_plot = True
        except Exception as exc:  # noqa: BLE001 - one line; the state is on disk
            if getattr(args, "debug", False):
                raise
            failure = f"plot failed: {type(exc).__name__}: {exc}"
    return failure


def error_exit(exc, debug: bool, prefix: str = "error") -> None:
    if debug:
        import traceback

        traceback.print_exception(exc)
    print(f"{prefix}: {exc}", file=sys.stderr)


def main(module, argv=None) -> int:
    """Run a scene from the command line.

    Exit status: 0 done; 1 a failed run, a failed analysis or (``--strict``) a failed
    check; 2 bad input (a flag, the output folder, the device, the restart file, memory);
    130 / 143 stopped by SIGINT / SIGTERM (the state written).
    """
    from .io.hdf5 import RestartError
    from .memory import OutOfMemory
    from .scene import SceneError
    from .simulation import DeviceError, SimulationFault

    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    t0 = time.perf_counter()
    try:
        args = make_parser(module).parse_args(argv)
        report = execute(module, args)
    except (UsageError, SceneError, DeviceError, RestartError, OutOfMemory) as exc:
        error_exit(exc, debug)
        return 2
    except SimulationFault as exc:
        error_exit(exc, debug, "failed")
        return 1
    except AnalysisFailed as exc:
        error_exit(exc, debug, "failed")
        return 1
    except RunStopped as exc:
        error_exit(exc, debug, "stopped")
        return exc.status
    except KeyboardInterrupt:  # before the run started, or a second interrupt while writing
        print("stopped: interrupted; no state written", file=sys.stderr)
        return 130
    if "dry_run" in report or report.get("rank", 0) > 0:  # a distributed run: rank 0 alone prints
        return 0
    print(f"  total wall time {time.perf_counter() - t0:.2f} s", file=sys.stderr)
    if args.strict and not all(c["passed"] for c in report["checks"]):
        return 1
    return 0


def main_script() -> int:
    """``python scenes/NAME.py [flags]``: :func:`main` on the scene imported by its package name
    (``wsph.scenes.NAME``), so the outputs and messages carry the scene's name, as with
    ``wsph run NAME``."""
    path = getattr(sys.modules["__main__"], "__file__", None) or "__main__"
    return main(scene_module(os.path.splitext(os.path.basename(path))[0]))
