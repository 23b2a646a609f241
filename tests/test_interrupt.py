"""Nothing lost: an interrupted run leaves a restartable state that continues bit for bit, a run
whose analysis fails keeps its state, and the memory estimate is within 20% before allocation."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import types

import h5py
import numpy as np
import pytest

from wsph import runner
from wsph.runner import arguments

#: physics runs (simulations of many steps): `pytest -m "not slow"` leaves them out
pytestmark = pytest.mark.slow

NOH = ["run", "noh_1d", "--resolution", "100", "--cadence", "10", "--quiet", "--no-plot"]


def _wsph(argv, **kwargs):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.Popen([sys.executable, "-m", "wsph.cli"] + argv, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env, **kwargs)


def _arrays(path):
    """Every dataset of a state file (clock, steps, motion/, stress/), as numpy arrays."""
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[...]) if isinstance(obj, h5py.Dataset) else None)
    return out


def _interrupted(folder, signals=(signal.SIGINT,)):
    """A run sent ``signals`` once its simulation is built (the handlers are in place then:
    the run stops at its first host check, step 10)."""
    run = _wsph(NOH + ["--output", str(folder)])
    line = run.stdout.readline()  # printed once the simulation is built, before the first step
    assert line.startswith("noh_1d:"), line
    for sig in signals:
        run.send_signal(sig)
    _, err = run.communicate(timeout=120)
    return run.returncode, err


def test_sigint_writes_a_state_that_restarts_to_the_same_end_bit_for_bit(tmp_path):
    full, cut, resumed = tmp_path / "full", tmp_path / "cut", tmp_path / "resumed"
    uninterrupted = _wsph(NOH + ["--output", str(full)])
    code, err = _interrupted(cut)
    assert uninterrupted.wait(timeout=300) == 0
    assert code == 130, err
    lines = [l for l in err.splitlines() if l.startswith(("stopped", "error", "failed"))]
    assert len(lines) == 1 and "state written to" in lines[0] and "--restart" in lines[0], err
    state = cut / "noh_1d_interrupted.h5"
    assert state.exists() and not (cut / "noh_1d.h5").exists()
    with h5py.File(state, "r") as f:
        t_cut, step_cut = float(f.attrs["time"]), int(f.attrs["step"])
    assert 0.0 < t_cut < 0.6 and step_cut > 0 and step_cut % 10 == 0  # mid-run, at a host check
    restart = _wsph(NOH + ["--output", str(resumed), "--restart", str(state)])
    _, err = restart.communicate(timeout=300)
    assert restart.returncode == 0, err
    a, b = _arrays(full / "noh_1d.h5"), _arrays(resumed / "noh_1d.h5")
    assert a.keys() == b.keys()
    for name in a:
        assert np.array_equal(a[name], b[name]), name  # bit for bit on the CPU


def test_sigterm_writes_the_state_and_exits_143(tmp_path):
    code, err = _interrupted(tmp_path / "cut", (signal.SIGTERM,))
    assert code == 143 and "SIGTERM" in err, err
    assert (tmp_path / "cut" / "noh_1d_interrupted.h5").exists()


def test_a_second_sigint_aborts_at_once(tmp_path):
    code, err = _interrupted(tmp_path / "cut", (signal.SIGINT, signal.SIGINT))
    assert code == 130 and "Traceback" not in err, err
    assert not (tmp_path / "cut" / "noh_1d.h5").exists()


def _failing(module, error):
    """``module`` with an analysis that raises ``error``."""
    fake = types.ModuleType(module.__name__)
    fake.__dict__.update({k: v for k, v in vars(module).items() if not k.startswith("__")})
    fake.__name__ = module.__name__

    def analyse(sim, args):
        raise error

    fake.analyse = analyse
    return fake


def test_a_failing_analysis_keeps_the_state(tmp_path, capsys):
    from wsph.io.hdf5 import read_state
    from wsph.scenes import noh_1d

    out = tmp_path / "out"
    code = runner.main(_failing(noh_1d, RuntimeError("no window")),
                       ["--resolution", "30", "--t-end", "0.05", "--quiet", "--output", str(out)])
    err = capsys.readouterr().err
    assert code == 1
    lines = [l for l in err.splitlines() if l.startswith("failed")]
    assert lines == [f"failed: analysis failed: RuntimeError: no window (the final state is in {out}/noh_1d.h5)"]
    state = read_state(str(out / "noh_1d.h5"))
    assert state["attrs"]["time"] == pytest.approx(0.05)
    assert (out / "noh_1d.json").exists() and not (out / "noh_1d.png").exists()


def test_the_real_empty_window_case_keeps_its_state(tmp_path, capsys):
    """``noh_1d --resolution 100 --t-end 0.01``: the analysis window holds no particle."""
    from wsph.scenes import noh_1d

    out = tmp_path / "out"
    assert runner.main(noh_1d, ["--resolution", "100", "--t-end", "0.01", "--quiet", "--output", str(out)]) == 1
    err = capsys.readouterr().err
    assert "analysis failed: ValueError" in err and (out / "noh_1d.h5").exists()


# ----------------------------------------------------------------------------- memory
ESTIMATES = [("noh_1d", {"resolution": 6000}), ("noh_rz", {"resolution": 60}), ("noh_3d", {"resolution": 14}),
             ("taylor_impact_rz", {"resolution": 20})]


@pytest.mark.parametrize("name,values", ESTIMATES, ids=[n for n, _ in ESTIMATES])
def test_memory_estimate_within_20_percent_of_the_device_arrays(name, values):
    import importlib

    from wsph.memory import Probe, device_array_bytes, particle_counts
    from wsph.simulation import Simulation

    module = importlib.import_module(f"wsph.scenes.{name}")
    args = arguments(module, **values)
    counts = particle_counts(module, args)
    assert sum(counts) > 5000  # bigger than the probe: the estimate extrapolates
    probe = Probe(module, args)
    assert probe.n_motion + probe.n_stress < sum(counts) / 4
    estimate = probe.bytes_for(*counts)
    sim = Simulation(module.build(args), device="cpu", capture=False)
    assert (sim.motion.count, sim.stress.count) == counts
    measured = device_array_bytes(sim)
    assert abs(estimate / measured - 1.0) < 0.20, (estimate, measured)


def test_dry_run_prints_counts_stages_memory_and_time(tmp_path):
    done = subprocess.run([sys.executable, "-m", "wsph.cli", "run", "noh_rz", "--resolution", "30", "--dry-run",
                           "--output", str(tmp_path / "out")], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    out = done.stdout
    assert "900 motion + 961 stress particles" in out and "stages (" in out and "memory: about" in out
    assert "run time: about" in out and not (tmp_path / "out").exists()


@pytest.mark.parametrize("argv", [["run", "noh_1d", "--resolution", "2000000000"]])
def test_out_of_memory_is_one_line_with_the_estimate_and_what_fits(argv, tmp_path):
    done = subprocess.run([sys.executable, "-m", "wsph.cli"] + argv + ["--output", str(tmp_path / "out")],
                          capture_output=True, text=True, timeout=120)
    lines = [l for l in done.stderr.splitlines() if l.strip() and not l.startswith("Warp CUDA warning")]
    assert done.returncode == 2 and len(lines) == 1, done.stderr
    assert lines[0].startswith("error: memory: ") and "need about" in lines[0]
    assert "the largest --resolution that fits is" in lines[0] and not (tmp_path / "out").exists()


def test_out_of_memory_under_a_process_limit(tmp_path):
    """``noh_rz --resolution 20000`` under a 6 GB address-space limit (``ulimit -v``)."""
    import resource

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (6 * 1024**3, resource.RLIM_INFINITY))

    done = subprocess.run([sys.executable, "-m", "wsph.cli", "run", "noh_rz", "--resolution", "20000", "--output",
                           str(tmp_path / "out")], capture_output=True, text=True, timeout=120, preexec_fn=limit)
    lines = [l for l in done.stderr.splitlines() if l.strip() and not l.startswith("Warp CUDA warning")]
    assert done.returncode == 2 and len(lines) == 1 and "ulimit -v" in lines[0], done.stderr


def test_compile_notice_names_the_modules_to_compile(capsys):
    """A module missing from the kernel cache is announced; a loaded one is not."""
    from wsph.scenes import noh_1d
    from wsph.simulation import Simulation

    said = []
    sim = Simulation(noh_1d.build(arguments(noh_1d, resolution=10)), device="cpu",
                     on_compile=runner._compile_notice(said.append))
    assert said == [] or said[0].startswith("  compiling ")  # a cold cache announces, a warm one not
    assert runner.uncached_modules(sim.graph.modules(), sim.device) == []

    class NotInCache:
        options = {"block_dim": 1}

        def get_module_identifier(self, block):
            return "wp_not_a_module_0000000"

        def _get_compile_output_name(self, device, block_dim):
            return "nothing.o"

    said.clear()
    runner._compile_notice(said.append)([NotInCache()], sim.device)
    assert len(said) == 1 and said[0].startswith("  compiling 1 kernel modules for cpu, about ")
