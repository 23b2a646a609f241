"""Exactness of the discretisation (docs/exactness.md).

* A uniform pressure at rest stays at rest on non-uniform particle arrangements once the
  integration-constraint correction of the compatible gradient is on
  (``Scene.integration_correction``): a 1D spacing jump, jittered 2D and 3D lattices. Without
  the correction the same arrangements start moving (the tests check that too, so they can fail).
* The correction keeps the velocity gradient exact for linear fields and the force its adjoint.
* The compatible energy scheme conserves kinetic plus internal energy to round-off at any CFL
  (planar Noh, short), and the budget names the work of prescribed velocities; its density,
  predicted from a volume carried with the energy's gradients, gives the post-shock density
  of the Hugoniot at any CFL.
"""

from __future__ import annotations

import numpy as np
import pytest

from wsph.lattice import Lattice, grid_lattice, line_lattice_from_nodes
from wsph.scene import Body, FixedVelocity, IdealGas, ReflectingPlane, ScalarViscosity, Scene
from wsph.simulation import Simulation

#: physics runs (simulations of many steps): `pytest -m "not slow"` leaves them out
pytestmark = pytest.mark.slow

GAMMA = 1.4
SOUND_SPEED = np.sqrt(GAMMA)  # p = 1, rho = 1


def jump_nodes(n_left: int, ratio: int) -> np.ndarray:
    """Nodes on [0, 1] with spacing 0.5/n_left below x = 0.5 and ``ratio`` times finer above."""
    right = np.linspace(0.5, 1.0, n_left * ratio + 1)
    return np.concatenate([np.linspace(0.0, 0.5, n_left + 1), right[1:]])


def gas_at_rest(lattice: Lattice, geometry: str, planes, correction: int) -> Scene:
    # support 2.2 spacings: on these commensurate lattices 2.0 puts neighbours exactly on the
    # search radius, where round-off flips them in and out of the lists (docs/exactness.md)
    gas = Body("gas", lattice, IdealGas(GAMMA), density=1.0, energy=1.0 / ((GAMMA - 1.0) * 1.0))
    return Scene(name="rest", geometry=geometry, bodies=[gas], t_end=1.0e9, boundary_conditions=planes,
                 integration_correction=correction, support_scale=2.2, boundary_support_scale=3.2)


def largest_speed(sim) -> float:
    return float(np.abs(sim.motion.velocity.numpy()).max()) / SOUND_SPEED


@pytest.mark.parametrize("geometry", ["planar", "spherical"])
def test_spacing_jump_1d_stays_at_rest(geometry):
    planes = [ReflectingPlane(0, 0.0), ReflectingPlane(0, 1.0)]
    lattice = line_lattice_from_nodes(jump_nodes(20, 2), geometry)
    sim = Simulation(gas_at_rest(lattice, geometry, planes, correction=20), device="cpu")
    assert sim.correction_solve["residual"] <= 1.0e-12 * sim.correction_solve["scale"]
    sim.advance(300)
    assert largest_speed(sim) < 1.0e-10
    # the defect the correction removes
    plain = Simulation(gas_at_rest(lattice, geometry, planes, correction=0), device="cpu")
    plain.advance(300)
    assert largest_speed(plain) > 1.0e-3


def test_spherical_jump_stays_at_rest_for_1000_steps():
    """Spherical 2:1 jump (120 motion particles): below 1e-10 c for 1000 steps. The rows of the
    integration constraint near the centre are 1e4 times smaller than the outer ones; with CG
    iterations alone (no relaxation sweeps) their residual stayed 100 times above the rest and
    the centre particle reached 4e-10 c by step 1000 (docs/exactness.md)."""
    planes = [ReflectingPlane(0, 0.0), ReflectingPlane(0, 1.0)]
    lattice = line_lattice_from_nodes(jump_nodes(40, 2), "spherical")
    sim = Simulation(gas_at_rest(lattice, "spherical", planes, correction=20), device="cpu")
    assert sim.correction.sweeps > 0
    worst = 0.0
    for _ in range(10):
        sim.advance(100)
        worst = max(worst, largest_speed(sim))
    assert worst < 1.0e-10


def test_jacobi_diagonal_is_the_diagonal_of_the_constraint_operator():
    """The preconditioner is K's own diagonal, also next to the mirror planes (a particle
    coupled with its own image) and at the spherical centre (the hoop rates on the axis)."""
    import warp as wp

    planes = [ReflectingPlane(0, 0.0), ReflectingPlane(0, 1.0)]
    lattice = line_lattice_from_nodes(jump_nodes(10, 2), "spherical")
    sim = Simulation(gas_at_rest(lattice, "spherical", planes, correction=1), device="cpu", capture=False)
    c = sim.correction
    inverse = c.inverse_diagonal.numpy()[:, 0]
    n = sim.motion.count
    for a in (0, 1, n // 3, n - 2, n - 1):
        unit = np.zeros((n, 3))
        unit[a, 0] = 1.0
        c.direction.assign(wp.array(unit, dtype=wp.vec3d))
        c._fit(c.direction, c.direction_m, c.direction_mean, c.direction_slope)
        c._moments(c.direction, c.direction_m, c.direction_mean, c.direction_slope, 0.0)
        assert c.applied.numpy()[a, 0] * inverse[a] == pytest.approx(1.0, rel=1e-12), a


def test_jittered_2d_lattice_stays_at_rest():
    lattice = grid_lattice([0.0, 0.0], [1.0, 1.0], 1.0 / 8, jitter=0.2, seed=1)
    planes = [ReflectingPlane(k, p) for k in range(2) for p in (0.0, 1.0)]
    sim = Simulation(gas_at_rest(lattice, "planar", planes, correction=20), device="cpu")
    sim.advance(300)
    assert largest_speed(sim) < 1.0e-10
    plain = Simulation(gas_at_rest(lattice, "planar", planes, correction=0), device="cpu")
    plain.advance(40)
    assert largest_speed(plain) > 1.0e-3


def test_correction_keeps_linear_exactness_and_adjoint():
    """With the correction converged on a jittered lattice: L of a linear velocity field is
    exact, sum_a F_a = 0 and sum_a F_a . v_a = -sum_s V_s sigma_s : L_s (one step's fields)."""
    lattice = grid_lattice([0.0, 0.0], [1.0, 1.0], 1.0 / 8, jitter=0.2, seed=2)
    grad = np.array([[0.3, -0.2, 0.0], [0.1, 0.25, 0.0], [0.0, 0.0, 0.0]])
    gas = Body("gas", lattice, IdealGas(GAMMA), density=1.0, energy=2.5,
               velocity=lambda x: (x - 0.5) @ grad.T)
    scene = Scene(name="linear", geometry="planar", bodies=[gas], t_end=1.0, integration_correction=5,
                  support_scale=2.2, boundary_support_scale=3.2)
    sim = Simulation(scene, device="cpu", capture=False)
    assert np.abs(sim.correction.xi.numpy()).max() > 0.0  # the correction is not trivially zero
    lg = sim.stress.velocity_gradient.numpy()
    np.testing.assert_allclose(lg, np.broadcast_to(grad, lg.shape), atol=1e-11)
    # adjoint and momentum with a random stress field
    import warp as wp

    rng = np.random.default_rng(3)
    sig = rng.normal(size=(sim.stress.count, 3, 3))
    sig = 0.5 * (sig + np.transpose(sig, (0, 2, 1)))
    sig[:, 2, :] = sig[:, :, 2] = 0.0
    sim.stress.stress.assign(wp.array(sig, dtype=wp.mat33d))
    for stage in sim.graph.stages:
        if type(stage).__name__ == "CompatibleMomentum":
            stage.launch()
    force = sim.motion.acceleration.numpy() * sim.motion.mass.numpy()[:, None]
    volume = sim.stress.mass.numpy() / sim.stress.density.numpy()
    power = float(np.sum(volume * np.einsum("sij,sij->s", sig, lg)))
    v = sim.motion.velocity.numpy()
    assert float(np.sum(force * v)) == pytest.approx(-power, rel=1e-10)
    np.testing.assert_allclose(force.sum(axis=0), 0.0, atol=1e-11 * np.abs(force).max())


def noh_planar(cfl: float, scheme: str) -> Scene:
    nodes = np.linspace(0.0, 1.0, 60)
    lattice = line_lattice_from_nodes(nodes, "planar")
    gas = Body("gas", lattice, IdealGas(5.0 / 3.0), density=1.0, energy=0.0, velocity=(-1.0, 0.0, 0.0))
    return Scene(name="noh", geometry="planar", bodies=[gas], t_end=0.3, cfl=cfl, energy_scheme=scheme,
                 boundary_conditions=[FixedVelocity(0, "stress", [0], (0.0, 0.0, 0.0), "x"),
                                      FixedVelocity(0, "stress", [-1], (-1.0, 0.0, 0.0), "x")],
                 viscosity=ScalarViscosity(1.0, 1.0))


@pytest.mark.parametrize("cfl", [0.5, 0.125])
def test_noh_conserves_total_energy_to_round_off(cfl):
    sim = Simulation(noh_planar(cfl, "compatible"), device="cpu")
    sim.run()
    budget = sim.energy_budget()
    start = sim.initial_energy["total"]
    assert abs(budget["relative_residual"]) < 1.0e-12
    # cold gas: the prescribed boundary velocities do no work, so the total itself is constant
    assert abs(budget["total"] - start) < 1.0e-10 * start
    assert abs(budget["work_prescribed_stress"]) < 1.0e-12 * start
    # the earlier scheme loses energy in proportion to dt (the defect removed)
    old = Simulation(noh_planar(cfl, "centred"), device="cpu")
    old.run()
    assert abs(old.energy_budget()["total"] - start) > 1.0e-5 * start


def noh_plateau_density(cfl: float, scheme: str) -> float:
    """Planar Noh, 100 nodes to t = 0.6 (shock at 0.2): mean density on [0.06, 0.17] (exact 4)."""
    lattice = line_lattice_from_nodes(np.linspace(0.0, 1.0, 100), "planar")
    gas = Body("gas", lattice, IdealGas(5.0 / 3.0), density=1.0, energy=0.0, velocity=(-1.0, 0.0, 0.0))
    scene = Scene(name="noh", geometry="planar", bodies=[gas], t_end=0.6, cfl=cfl, energy_scheme=scheme,
                  boundary_conditions=[FixedVelocity(0, "stress", [0], (0.0, 0.0, 0.0), "x"),
                                       FixedVelocity(0, "stress", [-1], (-1.0, 0.0, 0.0), "x")],
                  viscosity=ScalarViscosity(1.0, 1.0))
    sim = Simulation(scene, device="cpu")
    sim.run()
    s = sim.fields()["stress"]
    x = s["positions"][:, 0]
    window = (x > 0.06) & (x < 0.17)
    return float(s["density"][window].mean())


def test_noh_post_shock_density_does_not_depend_on_the_time_step():
    """With the compatible scheme the density is predicted from a volume carried at half steps with
    the energy's own gradients, so the post-shock state lies on the Hugoniot at any CFL: 4.0005 at
    CFL 0.5 and 3.9988 at 0.125 (a density integrated with the half-step velocity alone was low by
    1.06% at CFL 0.5, in proportion to dt, docs/exactness.md). The centred scheme, whose energy
    follows its density, still loses in proportion to dt (3.979 at CFL 0.5)."""
    for cfl in (0.5, 0.125):
        assert noh_plateau_density(cfl, "compatible") == pytest.approx(4.0, rel=1.0e-3)
    assert noh_plateau_density(0.5, "centred") < 4.0 * (1.0 - 3.0e-3)


def test_captured_step_equals_eager_with_correction_and_compatible_energy():
    """Moving gas on a 2:1 jump with both options: graph replay equals eager launches bit for
    bit, and the energy budget closes."""

    def scene():
        lattice = line_lattice_from_nodes(jump_nodes(10, 2), "planar")
        gas = Body("gas", lattice, IdealGas(GAMMA), density=1.0, energy=2.5,
                   velocity=lambda x: 0.1 * np.sin(6.0 * x))
        return Scene(name="moving", geometry="planar", bodies=[gas], t_end=1.0,
                     boundary_conditions=[ReflectingPlane(0, 0.0), ReflectingPlane(0, 1.0)],
                     viscosity=ScalarViscosity(1.0, 1.0), integration_correction=4, energy_scheme="compatible",
                     support_scale=2.2, boundary_support_scale=3.2)

    captured = Simulation(scene(), device="cpu", capture=True)
    eager = Simulation(scene(), device="cpu", capture=False)
    captured.advance(50)
    eager.advance(50)
    for field in ("velocity", "positions"):
        assert np.array_equal(getattr(captured.motion, field).numpy(), getattr(eager.motion, field).numpy())
    for field in ("energy", "density", "carried_volume"):
        assert np.array_equal(getattr(captured.stress, field).numpy(), getattr(eager.stress, field).numpy())
    budget = captured.energy_budget()
    assert abs(budget["total"] - captured.initial_energy["total"]) < 1.0e-12 * captured.initial_energy["total"]


def sod(correction: int, n_right: int = 12) -> Simulation:
    """Sod (rho 1 / 0.125, p 1 / 0.1, gamma 1.4) on equal-mass particles: 8:1 spacing jump at the
    diaphragm x = 0.5; the body's per-particle densities give the motion particles their cells' masses."""
    n_left = 8 * n_right
    nodes = np.concatenate([np.linspace(0.0, 0.5, n_left + 1), np.linspace(0.5, 1.0, n_right + 1)[1:]])
    lattice = line_lattice_from_nodes(nodes, "planar")
    y = lattice.stress_positions[:, 0]
    rho = np.where(y < 0.5, 1.0, 0.125)
    e = np.where(y < 0.5, 2.5, 2.0)
    half_left, half_right = 0.25 / n_left, 0.25 / n_right  # the diaphragm node's half cells
    mass = half_left * 1.0 + half_right * 0.125
    rho[n_left] = mass / lattice.stress_volume[n_left]
    e[n_left] = (half_left * 2.5 + half_right * 0.125 * 2.0) / mass
    gas = Body("gas", lattice, IdealGas(GAMMA), density=rho, energy=e)
    scene = Scene(name="sod", geometry="planar", bodies=[gas], t_end=0.2, viscosity=ScalarViscosity(1.0, 1.0),
                  boundary_conditions=[ReflectingPlane(0, 0.0), ReflectingPlane(0, 1.0)],
                  integration_correction=correction)
    sim = Simulation(scene, device="cpu")  # motion masses: their cells' masses, from the densities
    sim.run()
    return sim


def contact_blip(sim) -> float:
    """Largest |p / p* - 1| within 0.1 cm of the exact contact (p* = 0.30313, contact at 0.6855)."""
    s = sim.fields()["stress"]
    x, p = s["positions"][:, 0], s["pressure"]
    near = np.abs(x - 0.6855) < 0.1
    return float(np.abs(p[near] / 0.30313 - 1.0).max())


def test_sod_contact_has_no_pressure_blip_with_the_correction():
    assert contact_blip(sod(4)) < 0.05
    assert contact_blip(sod(0)) > 0.2


def test_compatible_energy_restart_is_bit_for_bit(tmp_path):
    """The carried half-step volume and energy are part of the state: a run restarted from a
    checkpoint of the compatible scheme equals the uninterrupted run in every array."""
    from wsph.io.hdf5 import CheckpointWriter

    def scene():
        sc = noh_planar(0.5, "compatible")
        sc.t_end = 0.2
        return sc

    a = Simulation(scene(), device="cpu", cadence=20)
    a.checkpoints = CheckpointWriter(str(tmp_path), "noh", every_time=0.1, keep=3)
    a.run()
    first = a.checkpoints.existing()[0]
    b = Simulation.from_checkpoint(first, scene(), device="cpu", cadence=20)
    assert 0.0 < b.time_now() < 0.2
    b.run()
    assert "carried_volume" in a.checkpoint_arrays()["stress"]
    for group in ("motion", "stress"):
        for name, arr in a.checkpoint_arrays()[group].items():
            assert np.array_equal(arr.numpy(), b.checkpoint_arrays()[group][name].numpy()), f"{group}/{name}"
