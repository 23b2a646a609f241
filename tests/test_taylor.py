"""Taylor impact in RZ at the seed resolution (Johnson-Cook Armco iron, 221 m/s, to 60 us):
rod on a rigid wall (165 motion / 204 stress particles, about 2 s on one CPU core) and the
symmetric rod-on-rod impact through contact (330 / 408, about 5 s)."""

import numpy as np
import pytest

from helpers import scene_args
from wsph.scenes import taylor_impact_rz
from wsph.simulation import Simulation

#: physics runs (simulations of many steps): `pytest -m "not slow"` leaves them out
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def wall_run():
    args = scene_args(taylor_impact_rz, "--wall")
    sim = Simulation(taylor_impact_rz.build(args), device="cpu")
    sim.run(until=50.0)
    args.plastic_work_50us = sim.energy_budget()["plastic_work"]
    sim.run()
    return sim, args, taylor_impact_rz.analyse(sim, args)


def test_taylor_wall_comes_to_rest_with_energy_accounted(wall_run):
    """The plastic flow has stopped (plastic work grows by < 0.2% over the last 10 us); what
    moves at 60 us is the elastic ringing of the rod held by the mirror wall (its fixed-free
    mode, about 3% of the impact speed in amplitude: docs/taylor.md)."""
    sim, args, m = wall_run
    assert m["finite"]
    assert m["energy_plastic_work"] / args.plastic_work_50us - 1.0 < 2e-3
    assert m["max_speed_over_impact"] < 0.05
    # kinetic energy is gone into internal energy, most of it as plastic work
    assert m["energy_kinetic"] < 1e-3 * m["energy_kinetic_initial"]
    assert abs(m["energy_total_rel_change"]) < 0.02
    assert m["energy_plastic_work"] > 0.6 * m["energy_kinetic_initial"]


def test_taylor_wall_shape(wall_run):
    """Shortened and mushroomed near the face, undeformed at the far end; the face stays on
    the wall. The seed-resolution length is within 5% of the experiment's 1.98 cm (the
    radius converges slowly with resolution, see docs/taylor.md)."""
    sim, args, m = wall_run
    assert abs(m["final_length"] / 1.98 - 1.0) < 0.05
    assert 0.5 < m["contact_radius"] < 0.75
    y = sim.stress.positions.numpy()
    eps = sim.stress.plastic_strain.numpy()
    assert np.abs(y[taylor_impact_rz._impact_faces(sim, args)[0], 1]).max() < 1e-12
    far = y[:, 1] > 0.9 * y[:, 1].max()
    assert eps[far].max() < 0.05 < eps[y[:, 1] < 0.1].min()
    assert y[far, 0].max() < 1.05 * args.radius


def test_taylor_face_edge_is_in_plane_stress(wall_run):
    """The edge particle of the impact face (free along r, held by the wall along z) ends with
    its stress inside the yield surface (J2 of sigma itself; the radial stress near zero) and its
    density within 1.5% of rho0 (the heated face expands: its inner particles are at 0.988 too).
    With the pressure from its continuity density instead (``plane_stress=False``) the density
    is 2% low within 3 us, the EOS puts the particle in tension and the projected stress sits
    far outside the yield surface: the defect that plane stress removes."""
    def edge_state(sim, args):
        face = taylor_impact_rz._impact_faces(sim, args)[0]
        y = sim.stress.positions.numpy()
        i = face[np.argmax(y[face, 0])]
        sigma = sim.stress.stress.numpy()[i]
        dev = sigma - np.trace(sigma) / 3.0 * np.eye(3)
        j2 = np.sqrt(1.5 * np.sum(dev * dev))
        y_flow = sim.scene.bodies[0].material.strength.flow_stress(
            sim.stress.plastic_strain.numpy()[i], 1.0e-1, 294.0)  # 1e5 /s, room temperature: an upper bound
        return sim.stress.density.numpy()[i] / 7.85, sigma[0, 0] / y_flow, j2 / y_flow

    sim, args, _ = wall_run
    rho, s_rr, ratio = edge_state(sim, args)
    # the edge's normal is that of the side segment (tilted 15 degrees by 60 us), and the wall's
    # shear-free condition acts after the free one: the radial stress is small, not zero
    assert abs(rho - 1.0) < 0.015 and abs(s_rr) < 0.1 and ratio < 1.0
    old_args = scene_args(taylor_impact_rz, "--wall", "--no-plane-stress", "--t-end", "3")
    old = Simulation(taylor_impact_rz.build(old_args), device="cpu")
    old.run()
    rho_old, _, ratio_old = edge_state(old, old_args)
    assert rho_old < 0.99 and ratio_old > 1.5


@pytest.fixture(scope="module")
def rod_on_rod_run():
    args = scene_args(taylor_impact_rz)
    sim = Simulation(taylor_impact_rz.build(args), device="cpu")
    sim.run()
    return sim, args, taylor_impact_rz.analyse(sim, args)


def test_taylor_rod_on_rod_reaches_the_end_and_matches_the_wall(rod_on_rod_run, wall_run):
    """Two rods joined by contact: to 60 us with no NaN, energy kept, the flow stopped (each
    rod moves off as a whole after the faces separate), mirror-symmetric, and the same final
    length as the rod on the mirror wall (the same problem by symmetry) within 2%."""
    sim, args, m = rod_on_rod_run
    assert m["finite"]
    assert abs(sim.time_now() - 60.0) < 1e-9
    assert abs(m["energy_total_rel_change"]) < 0.02
    # what moves is the rebound of each rod as a whole (about 4% of the impact speed) and its
    # elastic ringing (1-2.5%, depending on the phase at 60 us)
    assert m["energy_kinetic"] < 0.01 * m["energy_kinetic_initial"]
    assert m["max_relative_speed_over_impact"] < 0.05
    assert m["energy_plastic_work"] > 0.6 * m["energy_kinetic_initial"]
    assert abs(m["final_length_lower"] / m["final_length"] - 1.0) < 1e-3
    # the mirror wall holds the face on the plane (in tension too): 1.4% at h 0.076 and 0.038
    # with the switched viscosity (0.1% with the seed's); the rigid wall that lets go is the
    # like-for-like reference (test below), docs/taylor.md
    assert abs(m["final_length"] / wall_run[2]["final_length"] - 1.0) < 0.02
    # contact never pulled: the faces are apart or touching, never overlapping
    assert m["face_gap"] > -0.05 * args.spacing


@pytest.fixture(scope="module")
def rigid_wall_run():
    args = scene_args(taylor_impact_rz, "--rigid-wall")
    sim = Simulation(taylor_impact_rz.build(args), device="cpu")
    surface = sim.contact.walls[0][0].numpy() != 0
    sim.lowest_surface = np.inf  # lowest surface stress particle over the run [cm]
    for t in np.arange(2.5, 60.01, 2.5):
        sim.run(until=float(t))
        sim.lowest_surface = min(sim.lowest_surface, float(sim.stress.positions.numpy()[surface, 1].min()))
    return sim, args, taylor_impact_rz.analyse(sim, args)


def test_taylor_rod_on_rod_matches_the_rigid_wall(rod_on_rod_run, rigid_wall_run, wall_run):
    """The like-for-like reference of the two rods is one rod on a rigid wall that only pushes
    (``--rigid-wall``): by symmetry the same problem, and the same final length and face radius
    within 0.2% (measured -0.015% and +0.004% at h 0.076; the issue asks for 1%), where the mirror
    wall, which holds the face on the plane, is 1.44% off. The rod on the rigid wall bounces off
    it: energy kept, the flow stopped in the rod's frame, its surface never behind the wall."""
    rods, rigid, mirror = rod_on_rod_run[2], rigid_wall_run[2], wall_run[2]
    sim, args, _ = rigid_wall_run
    assert rigid["finite"] and abs(sim.time_now() - 60.0) < 1e-9
    assert abs(rigid["energy_total_rel_change"]) < 0.02
    assert abs(rods["final_length"] / rigid["final_length"] - 1.0) < 0.002
    assert abs(rods["contact_radius"] / rigid["contact_radius"] - 1.0) < 0.002
    # since the contact faces pass the face-area force (docs/contact.md) the rods are within
    # 0.5% of the mirror wall too (measured 0.21%; 1.44% before)
    assert abs(rods["final_length"] / mirror["final_length"] - 1.0) < 0.005
    v = sim.motion.velocity.numpy()
    m = sim.motion.mass.numpy()
    assert np.sum(m * v[:, 1]) > 0.0  # moving away from the wall
    assert rigid["max_relative_speed_over_impact"] < 0.02
    # the surface, which the wall acts on, is never behind it, sampled every 2.5 us (the
    # particles behind the surface are, by up to half a spacing: docs/taylor.md, "rod on rod against
    # the wall")
    assert sim.lowest_surface > -0.05 * args.spacing


def test_taylor_mirror_wall_holds_the_face_in_tension_where_the_contact_lets_go():
    """Why the rod on the wall and the two rods differ (docs/taylor.md, "rod on rod against the
    wall"): about 1.3 us after impact the release from the free sides reaches the middle of
    the face. The mirror wall is a symmetry condition, so it holds the face particle on the
    axis in the plane under axial tension; compressive-only contact lets the two faces open
    there instead (no traction, a gap)."""
    out = {}
    for flags in (("--wall",), ()):
        args = scene_args(taylor_impact_rz, *flags, "--t-end", "1.5")
        sim = Simulation(taylor_impact_rz.build(args), device="cpu")
        sim.run()
        faces = taylor_impact_rz._impact_faces(sim, args)
        y, sigma = sim.stress.positions.numpy(), sim.stress.stress.numpy()
        axis = [f[np.argmin(y[f, 0])] for f in faces]
        out[flags] = (y, sigma, axis, args)
    y, sigma, (axis,), args = out[("--wall",)]
    assert abs(y[axis, 1]) < 1e-9 * args.spacing  # on the plane
    assert sigma[axis, 1, 1] > 0.01  # Mbar, tension held by the mirror images
    y, sigma, (top, bottom), args = out[()]
    assert y[top, 1] - y[bottom, 1] > 0.002 * args.spacing  # the faces have opened on the axis
    assert abs(sigma[top, 1, 1]) < 1e-3 and abs(sigma[bottom, 1, 1]) < 1e-3  # and carry no traction


def test_taylor_seed_tensor_viscosity_resists_the_plastic_flow(wall_run):
    """The seed's tensor viscosity (on every compressed principal direction, also the isochoric
    plastic flow) reaches 60 us with energy kept, but the rod ends longer and its face
    narrower than with the default compression-switched viscosity (docs/taylor.md: 2.037 / 0.571 cm
    against 1.936 / 0.675 at h 0.076): the viscosity's shear part acts as extra flow stress."""
    args = scene_args(taylor_impact_rz, "--wall", "--viscosity", "tensor")
    sim = Simulation(taylor_impact_rz.build(args), device="cpu")
    sim.run()
    m = taylor_impact_rz.analyse(sim, args)
    base = wall_run[2]
    assert m["finite"]
    assert abs(sim.time_now() - 60.0) < 1e-9
    assert abs(m["energy_total_rel_change"]) < 0.02
    assert m["energy_kinetic"] < 0.01 * m["energy_kinetic_initial"]
    assert m["final_length"] > base["final_length"] + 0.05
    assert m["contact_radius"] < base["contact_radius"] - 0.05


def test_taylor_seed_problem_meets_the_experiment(wall_run, rod_on_rod_run):
    """Johnson-Cook with the published Armco constants at the seed's spacing: final length
    within 3% of the experiment's 1.98 cm and contact-face radius within 6% of 0.685 cm, for
    the rod on the wall and for the two rods."""
    for m in (wall_run[2], rod_on_rod_run[2]):
        assert abs(m["final_length"] / 1.98 - 1.0) < 0.03
        assert abs(m["contact_radius"] / 0.685 - 1.0) < 0.06


def test_taylor_resolution_ladder_through_wsph_study(tmp_path, capsys):
    """``wsph study taylor_impact_rz --resolutions N ...`` varies the cells across the radius
    (h = R / N) and prints the final length and face radius beside the error."""
    from wsph.cli import study

    result = study("taylor_impact_rz", [3, 4], str(tmp_path), ["--wall", "--t-end", "3"])
    rows = result["rows"]
    assert [r["metrics"]["spacing"] for r in rows] == pytest.approx([0.38 / 3, 0.38 / 4])
    assert rows[1]["n_stress"] > rows[0]["n_stress"]
    printed = capsys.readouterr().out
    assert "final_length" in printed and "contact_radius" in printed
    for r in rows:  # 3 us in: shorter than 2.54 cm, face already wider than 0.38 cm
        assert r["metrics"]["final_length"] < 2.54 and r["metrics"]["contact_radius"] > 0.38
    assert (tmp_path / "study_taylor_impact_rz.json").exists()
