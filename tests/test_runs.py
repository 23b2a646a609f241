"""Whole runs at reduced size: exact solutions, convergence, conservation, guards, regrowth."""

import os

import numpy as np
import pytest

from helpers import scene_args
from wsph.io.hdf5 import read_state
from wsph.runner import execute
from wsph.scenes import noh_1d, sedov_1d
from wsph.simulation import Simulation, SimulationFault

#: physics runs (simulations of many steps): `pytest -m "not slow"` leaves them out
pytestmark = pytest.mark.slow


def noh(n, *extra):
    args = scene_args(noh_1d, "--resolution", str(n), "--quiet", *extra)
    sim = Simulation(noh_1d.build(args), device="cpu")
    sim.run()
    return sim, noh_1d.analyse(sim, args)


def test_noh_planar_jump_conditions():
    _, m = noh(200, "--geometry", "planar")
    assert abs(m["post_shock_density_mean"] / 4.0 - 1) < 0.03
    assert abs(m["shock_offset_spacings"]) < 2.0


def test_noh_spherical_converges_with_resolution():
    errors = [noh(n)[1]["l1_density"] for n in (50, 100, 200)]
    assert errors[0] > errors[1] > errors[2]
    order = np.log(errors[0] / errors[2]) / np.log(4.0)
    assert order > 0.6, f"observed L1 order {order:.2f}"


def test_noh_shock_speed_is_right_in_every_geometry():
    """Conservation puts the shock at r = t/3 whatever the geometry."""
    for geometry in ("planar", "cylindrical", "spherical"):
        _, m = noh(200, "--geometry", geometry)
        assert abs(m["shock_offset_spacings"]) < 2.5, geometry


def test_sedov_shock_and_energy_coarse():
    args = scene_args(sedov_1d, "--spacing", "1.0", "--quiet")
    sim = Simulation(sedov_1d.build(args), device="cpu")
    sim.run()
    m = sedov_1d.analyse(sim, args)
    assert abs(m["shock_radius_relative_error"]) < 0.02
    assert abs(m["energy_drift_relative"]) < 0.02
    assert m["peak_pressure"] > 0.4


def test_planar_momentum_is_conserved_without_walls():
    """A free gas slab with a pressure jump: total momentum stays zero to round-off."""
    args = scene_args(sedov_1d, "--spacing", "2.0", "--geometry", "planar", "--quiet", "--t-end", "20",
                      "--hot-energy", "0.1", "--hot-radius", "75")
    scene = sedov_1d.build(args)
    scene.boundary_conditions = []  # both ends free: no external force at all
    sim = Simulation(scene, device="cpu")
    sim.run()
    p = (sim.motion.mass.numpy()[:, None] * sim.motion.velocity.numpy()).sum(axis=0)
    scale = np.sum(sim.motion.mass.numpy() * np.abs(sim.motion.velocity.numpy()[:, 0]))
    assert abs(p[0]) < 1e-10 * scale


def test_non_finite_value_stops_with_last_good_state(tmp_path):
    args = scene_args(noh_1d, "--resolution", "80", "--quiet")
    path = str(tmp_path / "last_good.h5")
    sim = Simulation(noh_1d.build(args), device="cpu", failure_path=path, cadence=10)
    sim.run(until=0.1)
    rho = sim.stress.density.numpy()
    rho[7] = np.nan
    sim.stress.density.assign(rho)
    with pytest.raises(SimulationFault) as info:
        sim.run()
    msg = str(info.value)
    assert "non-finite value" in msg and "stress particle" in msg and "step" in msg and "t = " in msg
    # within one step the NaN reaches the neighbours of particle 7; the lowest index is named
    assert info.value.info["particle_set"] == "stress" and 3 <= info.value.info["particle"] <= 7
    assert os.path.exists(path)
    state = read_state(path)
    assert np.isfinite(state["stress"]["density"]).all()
    assert state["attrs"]["time"] == pytest.approx(0.1)
    assert state["stress"]["density"].shape == (80,)


def test_time_step_collapse_is_a_clear_error(tmp_path):
    args = scene_args(noh_1d, "--resolution", "80", "--quiet")
    scene = noh_1d.build(args)
    scene.max_volume_change = 0.99  # let the CFL limit set the first step
    scene.dt_collapse = 0.9  # the Noh step shrinks as the shock forms: treat that as a collapse
    sim = Simulation(scene, device="cpu", failure_path=str(tmp_path / "f.h5"))
    with pytest.raises(SimulationFault, match="time-step collapse") as failure:
        sim.run()
    info = failure.value.info
    # the step and time of the collapse are named, as for the particle guards
    assert info["step"] is not None and info["step"] > 0
    assert info["time"] > 0.0 and info["time"] >= info["last_good_time"]  # after the state it falls back to
    assert f"at step {info['step']}, t = " in str(failure.value)


def test_neighbor_overflow_regrows_and_matches(tmp_path):
    args = scene_args(noh_1d, "--resolution", "100", "--quiet")
    ref = Simulation(noh_1d.build(args), device="cpu")
    ref.run(until=0.2)
    sim = Simulation(noh_1d.build(args), device="cpu")
    sim.stress_lists.allocate(3)  # deliberately too small
    sim.transpose.resize()
    sim.graph.capture()
    sim.run(until=0.2)
    assert sim.regrows >= 1 and sim.stress_lists.capacity > 3
    np.testing.assert_array_equal(sim.stress.density.numpy(), ref.stress.density.numpy())


def test_scene_writes_outputs(tmp_path):
    pytest.importorskip("matplotlib")
    args = scene_args(noh_1d, "--resolution", "60", "--quiet", "--output", str(tmp_path), "--snapshots", "0.3")
    report = execute(noh_1d, args, echo=False)
    for f in ("noh_1d.h5", "noh_1d.json", "noh_1d.png", "noh_1d_t0.3.h5"):
        assert (tmp_path / f).exists(), f
    state = read_state(str(tmp_path / "noh_1d.h5"))
    assert state["attrs"]["time"] == pytest.approx(0.6)
    assert read_state(str(tmp_path / "noh_1d_t0.3.h5"))["attrs"]["time"] == pytest.approx(0.3)
    assert report["metrics"]["l1_density"] > 0 and report["steps"] > 0
