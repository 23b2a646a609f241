"""Two bodies in contact under a uniform pressure, at rest (issue 14, item 1, last arrangement).

Two blocks of the same ideal gas (p = 1, rho = 1, gamma 1.4) fill the unit box of four
reflecting planes (2D planar) and touch along y = 0.5 (``Contact``). A uniform pressure must
be an equilibrium: the contact face carries the interior's pressure from the start, and the
compatible force of the uniform stress vanishes at every motion particle, the face's rows
included, while the total momentum stays zero.

What is checked here, and what is not (docs/contact.md, "Two bodies in contact at rest"):
the equilibrium itself (the forces of the first step, and round-off for the first 40 steps)
with the integration correction, at equal spacing and at 2:1 across the face; its stability
over 1000 steps at equal spacing and for a single block on a ``RigidWall``. Round-off had
grown by 1.12-1.14 per step there: the face vector's bound sat at the undeformed state, so the
constraint's null-space condition failed as soon as a face particle was compressed. At 2:1 a
slower growth (about 1.01 per step, 2e-9 of the sound speed after 1000 steps) is left and not
checked over 1000 steps.
"""

import numpy as np
import pytest

from wsph.lattice import grid_lattice
from wsph.scene import Body, Contact, FreeSurface, IdealGas, ReflectingPlane, RigidWall, Scene
from wsph.simulation import Simulation

#: physics runs (simulations of many steps): `pytest -m "not slow"` leaves them out
pytestmark = pytest.mark.slow

GAMMA = 1.4
SOUND_SPEED = np.sqrt(GAMMA)  # p = 1, rho = 1


def blocks_at_rest(h_top: float, h_bottom: float, correction: int) -> Scene:
    top = grid_lattice([0.0, 0.5], [1.0, 1.0], h_top)
    bottom = grid_lattice([0.0, 0.0], [1.0, 0.5], h_bottom)
    energy = 1.0 / (GAMMA - 1.0)
    bodies = [Body("top", top, IdealGas(GAMMA), density=1.0, energy=energy),
              Body("bottom", bottom, IdealGas(GAMMA), density=1.0, energy=energy)]
    planes = [ReflectingPlane(k, p) for k in range(2) for p in (0.0, 1.0)]
    # support 2.2 spacings: see tests/test_exactness.py (2.0 puts neighbours on the radius)
    return Scene(name="contact_rest", geometry="planar", bodies=bodies, t_end=1.0e9,
                 boundary_conditions=planes + [FreeSurface(0), FreeSurface(1), Contact(bodies=(0, 1))],
                 integration_correction=correction, support_scale=2.2, boundary_support_scale=3.2)


def block_on_wall(h: float, correction: int) -> Scene:
    """The lower block of :func:`blocks_at_rest` alone, its face on a rigid wall at y = 0.5."""
    bottom = grid_lattice([0.0, 0.0], [1.0, 0.5], h)
    body = Body("bottom", bottom, IdealGas(GAMMA), density=1.0, energy=1.0 / (GAMMA - 1.0))
    planes = [ReflectingPlane(0, 0.0), ReflectingPlane(0, 1.0), ReflectingPlane(1, 0.0)]
    return Scene(name="wall_rest", geometry="planar", bodies=[body], t_end=1.0e9,
                 boundary_conditions=planes + [FreeSurface(0), RigidWall(axis=1, position=0.5, bodies=(0,))],
                 integration_correction=correction, support_scale=2.2, boundary_support_scale=3.2)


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


def test_face_vector_follows_the_face_particle_volume_near_the_undeformed_state():
    """``|e'| = A / V`` must stay a smooth function of the face particle's volume at rest: a
    bound reached at the undeformed state (it was exactly ``2 / h``) keeps ``e' V = 2 V / h``
    for a compressed face particle instead of its area ``A``. Then the body's volume and its face
    (``sum_s V_s = sum_face (y_s - y_0) |e'_s| V_s`` for the vertical stretch ``xi = (0, y - y_0)``,
    which the correction cannot see) disagree, the integration constraint has no solution, and
    the uniform pressure's residual force grows with the compression: 1.12 per step."""
    sim = Simulation(block_on_wall(0.125, correction=20), device="cpu")
    face = face_particles(sim)
    assert len(face) == 9
    h = sim.stress.spacing.numpy()[face]
    before = np.linalg.norm(sim.contact.face_e.numpy()[face], axis=1)
    assert np.allclose(before * h, 2.0, rtol=1.0e-13, atol=0.0)  # A / V of the undeformed half cell
    rho = sim.stress.density.numpy()
    rho[face] *= 1.01  # compress the face particles by 1%
    sim.stress.density.assign(rho)
    sim.contact.launch(detect_only=True)
    after = np.linalg.norm(sim.contact.face_e.numpy()[face], axis=1)
    assert np.allclose(after / before, 1.01, rtol=1.0e-12, atol=0.0)


@pytest.mark.parametrize("case", ["pair", "wall"])
def test_contact_face_at_rest_stays_at_rest_for_1000_steps(case):
    """Two blocks at equal spacing touching along y = 0.5, and the lower one alone on a rigid
    wall, with the integration correction: 1000 steps at rest, largest speed below 1e-10 of the
    sound speed (measured 4.4e-12 / 5.6e-12 over the run; 1.5e-8 / 9.7e-9 after 200 steps and
    blown up before 1000 with the bound at the undeformed state)."""
    scene = blocks_at_rest(0.125, 0.125, correction=20) if case == "pair" else block_on_wall(0.125, correction=20)
    sim = Simulation(scene, device="cpu")
    worst = 0.0
    for _ in range(10):
        sim.advance(100)
        worst = max(worst, largest_speed(sim))
    assert worst < 1.0e-10
    if case == "pair":
        # the reflecting planes take momentum too; at rest every part of it stays round-off
        assert np.abs(momentum(sim)).max() < 1.0e-12  # measured 1.0e-13 (M c = 1.18 g cm/us)
