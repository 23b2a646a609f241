"""Two bodies in contact under a uniform pressure, at rest (issue 14, item 1, last arrangement).

Two blocks of the same ideal gas (p = 1, rho = 1, gamma 1.4) fill the unit box of four
reflecting planes (2D planar) and touch along y = 0.5 (``Contact``). A uniform pressure must
be an equilibrium: the contact face carries the interior's pressure from the start, and the
compatible force of the uniform stress vanishes at every motion particle, the face's rows
included, while the total momentum stays zero.

What is checked here (docs/contact.md, "Two bodies in contact at rest"): the equilibrium
itself (the forces of the first step, and round-off for the first 40 steps) with the
integration correction, at equal spacing and at 2:1 across the face; and that it lasts. With
the default face bound (``face_bound="cell"``, ``|e'| <= 2 / h`` with its kink at the rest
state) round-off grows by about 1.12-1.14 per step (4e-3 of the sound speed after 300 steps);
with ``face_bound="lattice"`` (smooth at the rest state) it stays at round-off, at equal
spacing and for a block on a ``RigidWall``. At 2:1 a slower growth (about 1.01 per step) is
left either way (docs/contact.md).
"""

import dataclasses

import numpy as np
import pytest
import warp as wp

from wsph.lattice import grid_lattice
from wsph.kernels import contact_face
from wsph.scene import Body, Contact, FreeSurface, IdealGas, ReflectingPlane, RigidWall, Scene
from wsph.simulation import Simulation

#: physics runs (simulations of many steps): `pytest -m "not slow"` leaves them out
pytestmark = pytest.mark.slow

GAMMA = 1.4
SOUND_SPEED = np.sqrt(GAMMA)  # p = 1, rho = 1


def blocks_at_rest(h_top: float, h_bottom: float, correction: int, face_bound: str = "cell") -> Scene:
    top = grid_lattice([0.0, 0.5], [1.0, 1.0], h_top)
    bottom = grid_lattice([0.0, 0.0], [1.0, 0.5], h_bottom)
    energy = 1.0 / (GAMMA - 1.0)
    bodies = [Body("top", top, IdealGas(GAMMA), density=1.0, energy=energy),
              Body("bottom", bottom, IdealGas(GAMMA), density=1.0, energy=energy)]
    planes = [ReflectingPlane(k, p) for k in range(2) for p in (0.0, 1.0)]
    # support 2.2 spacings: see tests/test_exactness.py (2.0 puts neighbours on the radius)
    return Scene(name="contact_rest", geometry="planar", bodies=bodies, t_end=1.0e9,
                 boundary_conditions=planes + [FreeSurface(0), FreeSurface(1),
                                               Contact(bodies=(0, 1), face_bound=face_bound)],
                 integration_correction=correction, support_scale=2.2, boundary_support_scale=3.2)


def block_on_wall_at_rest(face_bound: str) -> Scene:
    """The lower block of :func:`blocks_at_rest` alone, its top face on a ``RigidWall`` at y = 0.5."""
    scene = blocks_at_rest(0.125, 0.125, correction=20)
    body = scene.bodies[1]
    planes = [ReflectingPlane(0, 0.0), ReflectingPlane(0, 1.0), ReflectingPlane(1, 0.0)]
    return dataclasses.replace(scene, name="wall_rest", bodies=[body], boundary_conditions=planes + [
        FreeSurface(0), RigidWall(axis=1, position=0.5, bodies=(0,), face_bound=face_bound)])


def largest_speed(sim) -> float:
    return float(np.linalg.norm(sim.motion.velocity.numpy(), axis=1).max()) / SOUND_SPEED


def momentum(sim) -> np.ndarray:
    return np.sum(sim.motion.mass.numpy()[:, None] * sim.motion.velocity.numpy(), axis=0)


def face_particles(sim) -> np.ndarray:
    y = sim.stress.positions.numpy()[:, 1]
    return np.flatnonzero(np.abs(y - 0.5) < 1.0e-12)


def test_touching_faces_carry_the_contact_stress_from_the_start():
    """At t = 0 every face particle of both blocks is in contact with traction -p and its face
    vector set: the first momentum sweep must not take the face for a free surface (it did:
    the face's normal stress was 0 and the blocks reached 16% of the sound speed in one step)."""
    sim = Simulation(blocks_at_rest(0.125, 0.125, correction=0), device="cpu")
    face = face_particles(sim)
    assert len(face) == 18
    normal = sim.contact.normal.numpy()[face]
    assert np.all(np.abs(np.abs(normal[:, 1]) - 1.0) < 1.0e-14)
    assert np.allclose(sim.contact.traction.numpy()[face], -1.0, rtol=0.0, atol=1.0e-14)
    # the normal stress the first sweep uses is the pressure
    assert np.allclose(sim.stress.stress.numpy()[face, 1, 1], -1.0, rtol=0.0, atol=1.0e-14)
    assert np.all(np.linalg.norm(sim.contact.face_e.numpy()[face], axis=1) > 0.0)


@pytest.mark.parametrize("h_top", [0.125, 0.0625], ids=["equal", "2to1"])
def test_contact_faces_close_the_integration_constraint(h_top):
    """With the integration correction, a contact face (its face vector e' carrying the face's
    area) closes the discrete divergence theorem like a reflecting plane does: the uniform
    pressure is an equilibrium at equal spacing and at 2:1 across the face."""
    sim = Simulation(blocks_at_rest(h_top, 0.125, correction=20), device="cpu")
    solve = sim.correction_solve
    assert solve["residual"] <= 1.0e-12 * solve["scale"]
    # every motion particle is in the constraint's set (no open face is left)
    assert int(sim.correction.interior.numpy().min()) == 1
    dt = float(sim.clock.numpy()[1]) if float(sim.clock.numpy()[1]) > 0.0 else 0.05
    first = float(np.abs(sim.motion.acceleration.numpy()).max()) * dt / SOUND_SPEED
    assert first < 1.0e-13
    sim.advance(40)
    assert largest_speed(sim) < 1.0e-12  # measured 1.1e-15 / 2.7e-15 (equal / 2:1) after 10 steps
    assert np.abs(momentum(sim)).max() < 1.0e-14  # sum(m) = 1

    # the defect the closure removes: the face's rows are left out of the constraint without it
    plain = Simulation(blocks_at_rest(h_top, 0.125, correction=0), device="cpu")
    plain.advance(1)
    assert largest_speed(plain) > 1.0e-3


@wp.kernel
def _counted_lengths(lengths: wp.array(dtype=wp.float64), rest: wp.float64, out: wp.array(dtype=wp.float64)):
    i = wp.tid()
    out[i] = contact_face.counted_length(lengths[i], rest)


def counted(lengths, rest):
    out = wp.zeros(len(lengths), dtype=wp.float64, device="cpu")
    wp.launch(_counted_lengths, dim=len(lengths), inputs=[wp.array(lengths, dtype=wp.float64, device="cpu"), rest, out],
              device="cpu")
    return out.numpy()


def test_a_face_segment_counts_its_length_smoothly_past_its_lattice_length():
    """``face_bound="lattice"``: a segment counts its own length up to its lattice length l0 (a
    compressed face is not bounded), beyond it a value and slope that join those of l at l0,
    and never 2 l0; without a lattice length (the default) its own length."""
    l0 = 0.125
    short = np.array([0.0, 0.3, 0.9, 1.0]) * l0
    assert np.array_equal(counted(short, l0), short)
    long = np.array([1.5, 3.0, 1.0e6]) * l0
    assert np.array_equal(counted(long, 0.0), long)
    value = counted(long, l0)
    assert np.all(value < 2.0 * l0) and np.all(np.diff(value) > 0.0) and value[-1] > 1.99 * l0
    for d in (1.0e-3, 1.0e-5):  # slope 1 at l0: the difference quotient is 1 - d / l0
        slope = (counted(np.array([l0 + d]), l0)[0] - l0) / d
        assert abs(slope - 1.0) < 2.0 * d / l0


def test_bodies_in_contact_stay_at_rest_with_the_lattice_face_bound():
    """300 steps at rest, correction 20: with ``face_bound="lattice"`` the largest speed stays
    below 1e-10 of the sound speed at equal spacing (measured 2.2e-13) and for the block on a
    ``RigidWall`` (8.6e-14); with the default bound, whose kink sits at the rest state, the same
    two blocks reach 4e-3 of the sound speed (the defect, so that this test can fail)."""
    sim = Simulation(blocks_at_rest(0.125, 0.125, correction=20, face_bound="lattice"), device="cpu")
    sim.advance(300)
    assert largest_speed(sim) < 1.0e-10
    assert np.abs(momentum(sim)).max() < 1.0e-12  # sum(m) = 1
    wall = Simulation(block_on_wall_at_rest("lattice"), device="cpu")
    wall.advance(300)
    assert largest_speed(wall) < 1.0e-10
    plain = Simulation(blocks_at_rest(0.125, 0.125, correction=20), device="cpu")
    plain.advance(300)
    assert largest_speed(plain) > 1.0e-6
