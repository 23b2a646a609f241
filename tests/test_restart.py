"""Checkpoints and restarts: a restarted run is the uninterrupted run, bit for bit (CPU);
a restart file that does not fit gets an error naming what is wrong."""

import os

import h5py
import numpy as np
import pytest

from helpers import scene_args
from wsph.io.hdf5 import CheckpointWriter, RestartError
from wsph.runner import checkpoint_cadence, execute
from wsph.scenes import noh_1d, sedov_1d
from wsph.simulation import Simulation

#: physics runs (simulations of many steps): `pytest -m "not slow"` leaves them out
pytestmark = pytest.mark.slow


def noh_scene(n=60, *extra):
    return noh_1d.build(scene_args(noh_1d, "--resolution", str(n), "--quiet", *extra))


def every_array(sim) -> dict:
    """Every evolving array, the clock and the step count, as host copies."""
    out = {f"{g}/{k}": a.numpy() for g in ("motion", "stress") for k, a in sim.checkpoint_arrays()[g].items()}
    out.update({f"fields/{g}/{k}": v for g, d in sim.fields().items() for k, v in d.items()})
    out["clock"] = sim.clock.numpy()
    out["steps"] = sim.steps.numpy()
    return out


def assert_identical(a: Simulation, b: Simulation):
    fa, fb = every_array(a), every_array(b)
    assert fa.keys() == fb.keys()
    for key in fa:
        assert fa[key].shape == fb[key].shape, key
        assert (fa[key] == fb[key]).all(), f"{key} differs after restart"


@pytest.mark.parametrize("capture", [True, False])
def test_restart_from_mid_run_checkpoint_is_bit_for_bit(tmp_path, capture):
    """Run to t2 writing checkpoints on the way; a new Simulation from the first checkpoint,
    run to t2, equals the uninterrupted run in every array (==, not approx)."""
    scene = noh_scene(80)
    a = Simulation(scene, device="cpu", cadence=20, capture=capture)
    a.checkpoints = CheckpointWriter(str(tmp_path), "noh_1d", every_time=0.1, keep=5)
    a.run(until=0.35)
    files = a.checkpoints.existing()
    assert len(files) == 3  # t >= 0.1, 0.2, 0.3
    b = Simulation.from_checkpoint(files[0], noh_scene(80), device="cpu", cadence=20, capture=capture)
    assert 0.1 <= b.time_now() < 0.35 and b.step_count() > 0
    b.run(until=0.35)
    assert_identical(a, b)
    assert b.result().steps == a.result().steps


def test_restart_after_stop_is_bit_for_bit(tmp_path):
    """Run to t1 (the clock lands on t1), checkpoint, continue to t2; a new Simulation from
    the file run to t2 is identical. Sedov exercises dt growth limits and a hot core."""
    args = scene_args(sedov_1d, "--spacing", "2.0", "--quiet", "--t-end", "20")
    a = Simulation(sedov_1d.build(args), device="cpu", cadence=30)
    a.run(until=8.0)
    path = a.write_checkpoint(str(tmp_path / "t8.h5"))
    a.run(until=20.0)
    b = Simulation.from_checkpoint(path, sedov_1d.build(args), device="cpu", cadence=30)
    assert b.time_now() == 8.0
    b.run(until=20.0)
    assert_identical(a, b)
    assert b.initial_energy == a.initial_energy  # the drift is measured from the original start


def test_restart_restores_neighbour_capacity_and_regrows(tmp_path):
    scene = noh_scene(60)
    a = Simulation(scene, device="cpu", cadence=10)
    a.stress_lists.allocate(3)  # too small: the run regrows it
    a.transpose.resize()
    a.graph.capture()
    a.run(until=0.1)
    assert a.regrows >= 1
    path = a.write_checkpoint(str(tmp_path / "c.h5"))
    b = Simulation.from_checkpoint(path, noh_scene(60), device="cpu", cadence=10)
    assert b.stress_lists.capacity == a.stress_lists.capacity and b.regrows == a.regrows
    a.run(until=0.2)
    b.run(until=0.2)
    assert_identical(a, b)


def test_checkpoint_writer_keeps_last_n_and_step_cadence(tmp_path):
    sim = Simulation(noh_scene(40), device="cpu", cadence=10)
    sim.checkpoints = CheckpointWriter(str(tmp_path), "noh_1d", every_steps=50, keep=2)
    sim.run(until=0.3)
    files = sim.checkpoints.existing()
    assert len(sim.checkpoints.written) > 2 and len(files) == 2
    assert files == sim.checkpoints.written[-2:]
    steps = [int(os.path.basename(f)[len("noh_1d_step"):-3]) for f in files]
    assert all(s % 50 < 10 for s in steps)  # the first host check at or after each multiple of 50
    assert not [f for f in os.listdir(tmp_path) if f.endswith(".tmp")]


def test_runner_restart_reproduces_metrics(tmp_path):
    base = ["--resolution", "60", "--quiet", "--no-plot"]
    full = execute(noh_1d, scene_args(noh_1d, *base, "--output", str(tmp_path / "a"), "--checkpoint-every", "0.2"),
                   echo=False)
    first = full["checkpoints"][0]
    again = execute(noh_1d, scene_args(noh_1d, *base, "--output", str(tmp_path / "b"), "--restart", first), echo=False)
    assert again["metrics"] == full["metrics"] and again["steps"] == full["steps"]
    assert again["energy_final"] == full["energy_final"] and again["energy_initial"] == full["energy_initial"]


def test_failure_file_is_a_restart_file(tmp_path):
    """The last good state written on a fault restarts (here: the run before the fault)."""
    from wsph.simulation import SimulationFault

    path = str(tmp_path / "last_good.h5")
    sim = Simulation(noh_scene(60), device="cpu", failure_path=path, cadence=10)
    sim.run(until=0.1)
    ref = every_array(sim)
    rho = sim.stress.density.numpy()
    rho[5] = -1.0
    sim.stress.density.assign(rho)
    with pytest.raises(SimulationFault):
        sim.run()
    b = Simulation.from_checkpoint(path, noh_scene(60), device="cpu")
    got = every_array(b)
    for key in ("motion/velocity", "motion/positions", "stress/density", "stress/energy", "steps"):
        assert (got[key] == ref[key]).all(), key
    # the clock is the one at t = 0.1; only the end time differs (the failed run aimed at 0.6)
    keep = [i for i in range(len(ref["clock"])) if i != 3]
    assert (got["clock"][keep] == ref["clock"][keep]).all() and got["clock"][3] == 0.6


# ------------------------------------------------------------------------------ bad restart files
@pytest.fixture(scope="module")
def good_file(tmp_path_factory):
    path = str(tmp_path_factory.mktemp("ck") / "good.h5")
    sim = Simulation(noh_scene(40), device="cpu")
    sim.run(until=0.05)
    sim.write_checkpoint(path)
    return path


def mangled(good_file, tmp_path, edit):
    import shutil

    path = str(tmp_path / "bad.h5")
    shutil.copy(good_file, path)
    with h5py.File(path, "r+") as f:
        edit(f)
    return path


def set_nan(f):
    d = f["stress/energy"]
    data = d[...]
    data[3] = np.nan
    d[...] = data


@pytest.mark.parametrize("edit,message", [
    (lambda f: f.attrs.__setitem__("scene", "sedov_1d"), "scene is 'sedov_1d' in the file but 'noh_1d'"),
    (lambda f: f.attrs.__setitem__("geometry", "planar"), "geometry is 'planar' in the file"),
    (lambda f: f.attrs.__setitem__("n_stress", 41), "n_stress is 41 in the file but 40"),
    (lambda f: f.attrs.__delitem__("format"), "not a wsph state file"),
    (lambda f: f.attrs.__setitem__("format", "wsph-state-1"), "format 'wsph-state-1' is not"),
    (lambda f: f.attrs.__delitem__("step"), "missing attribute 'step'"),
    (lambda f: f["stress"].__delitem__("energy"), "missing dataset 'stress/energy'"),
    (lambda f: f["motion"].__delitem__("velocity"), "missing dataset 'motion/velocity'"),
    (lambda f: f.__delitem__("clock"), "missing dataset 'clock'"),
    (lambda f: (f["stress"].__delitem__("density"), f["stress"].create_dataset("density", data=np.ones(7))),
     "dataset 'stress/density' has shape (7,), this run needs (40,)"),
    (lambda f: (f["stress"].__delitem__("pressure"), f["stress"].create_dataset("pressure", data=np.ones(40, "f4"))),
     "dataset 'stress/pressure' has dtype float32"),
    (set_nan, "dataset 'stress/energy' holds a non-finite value at index (3,)"),
    (lambda f: f["neighbors"].attrs.__delitem__("neighbors[stress->motion]"),
     "missing neighbour-list capacity 'neighbors[stress->motion]'"),
    (lambda f: f.attrs.__delitem__("energy_initial_total"), "missing attribute 'energy_initial_total'"),
])
def test_bad_restart_file_names_the_problem(good_file, tmp_path, edit, message):
    path = mangled(good_file, tmp_path, edit)
    sim = Simulation(noh_scene(40), device="cpu")
    with pytest.raises(RestartError) as info:
        sim.restore(path)
    text = str(info.value)
    assert text.startswith(f"restart: {path}: ") and message in text, text


def test_restart_file_of_another_resolution(good_file):
    sim = Simulation(noh_scene(50), device="cpu")
    with pytest.raises(RestartError, match=r"n_motion is 39 in the file but 49 in this run"):
        sim.restore(good_file)


def test_restart_file_of_another_set_up(good_file):
    """Same counts, other radius: the masses tell."""
    sim = Simulation(noh_scene(40, "--radius", "2.0"), device="cpu")
    with pytest.raises(RestartError, match=r"motion/mass differs from this run's at particle 0"):
        sim.restore(good_file)


def test_restart_file_not_hdf5_or_missing(tmp_path):
    sim = Simulation(noh_scene(40), device="cpu")
    text = tmp_path / "notes.h5"
    text.write_text("not an hdf5 file\n")
    with pytest.raises(RestartError, match=r"^restart: .*notes\.h5: not an HDF5 file$"):
        sim.restore(str(text))
    with pytest.raises(RestartError, match=r"^restart: .*absent\.h5: no such file$"):
        sim.restore(str(tmp_path / "absent.h5"))


def test_changed_controls_are_reported(good_file):
    sim = Simulation(noh_scene(40, "--cfl", "0.25"), device="cpu")
    changed = sim.restore(good_file)
    assert changed == ["cfl: 0.5 -> 0.25"]


def test_changed_boundary_condition_is_reported(good_file):
    """The file records every condition with its parameters (``describe()``): a restart under a
    different inflow speed at the outer boundary is a different run and says so."""
    import dataclasses

    scene = noh_scene(40)
    outer = scene.boundary_conditions[-1]
    scene.boundary_conditions[-1] = dataclasses.replace(outer, velocity=(-2.0, 0.0, 0.0))
    changed = Simulation(scene, device="cpu").restore(good_file)
    assert len(changed) == 1 and changed[0].startswith("conditions: ")
    assert "-1.0" in changed[0] and "-2.0" in changed[0]
    assert Simulation(noh_scene(40), device="cpu").restore(good_file) == []


@pytest.mark.parametrize("text,expect", [("0.5", ("time", 0.5)), ("200steps", ("steps", 200))])
def test_checkpoint_cadence_flag(text, expect):
    assert checkpoint_cadence(text) == expect


@pytest.mark.parametrize("text", ["-1", "0", "steps", "0steps", "abc", "inf"])
def test_bad_checkpoint_cadence_flag(text):
    import argparse

    with pytest.raises(argparse.ArgumentTypeError, match=r"^checkpoint-every: "):
        checkpoint_cadence(text)


@pytest.mark.parametrize("kwargs,field", [
    (dict(every_time=-1.0), "checkpoint_every"), (dict(every_steps=0), "checkpoint_every"),
    (dict(), "checkpoint_every"), (dict(every_time=1.0, keep=0), "checkpoint_keep"),
])
def test_bad_checkpoint_writer(tmp_path, kwargs, field):
    with pytest.raises(ValueError, match=rf"^{field}: "):
        CheckpointWriter(str(tmp_path), "x", **kwargs)


def test_cli_bad_restart_is_one_line_exit_2(tmp_path, capsys):
    from wsph.cli import main

    bad = tmp_path / "x.h5"
    bad.write_text("nope")
    rc = main(["run", "noh_1d", "--resolution", "30", "--quiet", "--no-plot", "--output", str(tmp_path),
               "--restart", str(bad)])
    err = capsys.readouterr().err
    assert rc == 2 and f"error: restart: {bad}: not an HDF5 file" in err and "Traceback" not in err
