"""No particle passes a rigid wall.

The contact condition acts on surface stress particles only, so in the copper Taylor bar on a
``RigidWall`` (8 cells across the radius) motion particles behind the face ended up to 0.12 cm
behind the wall (3 spacings). Now every particle of a wall's bodies that reaches the wall at
the end of a step is put back on it and loses its velocity into the wall
(:func:`wsph.kernels.contact.wall_keep_out`); the kinetic energy it loses is the energy
budget's ``wall_absorbed``.
"""

import numpy as np
import pytest

from wsph.lattice import grid_lattice
from wsph.materials import ElasticPerfectlyPlastic, MieGruneisen, Solid
from wsph.scene import Body, FreeSurface, HourglassControl, RigidWall, Scene, TensorViscosity
from wsph.simulation import Simulation

H = 0.1  # cm


def block_on_wall(speed, t_end):
    """A 2D planar iron-like block (0.6 x 0.6 cm, 6 x 6 cells, Johnson-Cook-free perfect
    plasticity, yield 0.01 Mbar) striking a rigid wall y = 0 at ``speed`` [cm/us]."""
    lat = grid_lattice([0.0, 0.0], [0.6, 0.6], H)
    iron = Solid(MieGruneisen(rho0=7.85, c0=0.4569, s=1.49, gamma0=2.17), ElasticPerfectlyPlastic(0.80, 0.01))
    return Scene(name="block_on_wall", geometry="planar",
                 bodies=[Body("block", lat, iron, density=7.85, velocity=(0.0, -speed, 0.0))],
                 boundary_conditions=[FreeSurface(0), RigidWall(axis=1, position=0.0, bodies=(0,))],
                 t_end=t_end, viscosity=TensorViscosity(0.3, 0.25), hourglass=HourglassControl(0.1), cfl=0.5,
                 domain=((-2.0, -2.0, -1.0), (3.0, 3.0, 1.0)))


def test_block_driven_into_a_rigid_wall_at_1_km_s_never_leaks():
    """1 km/s (0.1 cm/us): sampled every step, no motion or stress particle is behind the
    wall by more than 1e-3 spacings; the energy that left the particles on the wall is
    accounted (total + wall_absorbed within 2% of the initial total)."""
    sim = Simulation(block_on_wall(0.1, 1.5), device="cpu", cadence=1)
    e0 = sim.energy_budget()["total"]
    deepest = 0.0
    while sim.time_now() < 1.5 - 1e-12:
        sim.advance(1)
        assert sim.fault.numpy()[0] == 0, "the run stopped on a guard"
        deepest = max(deepest, -sim.motion.positions.numpy()[:, 1].min(), -sim.stress.positions.numpy()[:, 1].min())
    assert sim.step_count() > 50
    assert deepest <= 1e-3 * H
    e = sim.energy_budget()
    assert "wall_absorbed" in e and e["wall_absorbed"] >= 0.0
    assert abs(e["total"] + e["wall_absorbed"] - e0) < 0.02 * e0
