"""Particles on a contact face carry the stress of the material next to them.

A contact particle's normal velocity is prescribed. In the one-sided MLS fit that velocity
enters as ``L = sum w v_a (B d)^T - v_s e^T``, so the force the particle passes to its body is
``-V sigma e``; with the fit's own ``e`` that is about half of the face-area force ``A sigma n``
on a 2D face, and the face particle's stress rose until the smaller force balanced the body
(normal stress 1.97 times the interior's in the uniform flow below, yield at about 60% of the
yield speed). The contact kernels now put ``e' = -(A/V) n`` in its place
(:func:`wsph.kernels.contact.face_gradient_vector`).

Set-up: a 2D planar block (1.0 x 0.5 cm, 16 x 8 cells) of an iron-like solid (linear EOS,
G 0.80 Mbar) standing on a rigid wall (or on a block of its own kind, through ``Contact``).
"""

import numpy as np
import pytest

from wsph.lattice import grid_lattice
from wsph.materials import ElasticPerfectlyPlastic, MieGruneisen, Solid
from wsph.scene import (Body, Contact, FixedVelocity, FreeSurface, HourglassControl, ReflectingPlane, RigidWall,
                        Scene, TensorViscosity)
from wsph.simulation import Simulation

#: physics runs (simulations of many steps): `pytest -m "not slow"` leaves them out
pytestmark = pytest.mark.slow

H = 0.0625
WIDTH, HEIGHT = 1.0, 0.5
RHO0, C0, G = 7.85, 0.4569, 0.80
RATE = 0.001  # 1/us


def solid(yield_stress):
    return Solid(MieGruneisen(rho0=RHO0, c0=C0, s=0.0, gamma0=0.0), ElasticPerfectlyPlastic(G, yield_stress))


def von_mises(sig):
    dev = sig - np.trace(sig, axis1=1, axis2=2)[:, None, None] / 3.0 * np.eye(3)
    return np.sqrt(1.5 * np.einsum("kij,kij->k", dev, dev))


def squeezed_block(on, yield_stress=0.005, t_end=20.0):
    """The block in plane-strain compression at ``RATE``: the top row of motion particles is
    driven down at ``-RATE y``, the rest starts in the same homogeneous isochoric flow; it
    stands on a rigid wall (``on="wall"``) or on a second block (``on="block"``, itself on a
    mirror plane), so the flow is uniform and plastic (2% strain, yield strain 0.3%)."""
    top = grid_lattice([0.0, 0.0], [WIDTH, HEIGHT], H)
    y_top = top.motion_positions[:, 1].max()
    flow = lambda x: np.stack([RATE * (x[:, 0] - 0.5 * WIDTH), -RATE * x[:, 1], 0.0 * x[:, 0]], axis=1)
    driven = np.flatnonzero(np.abs(top.motion_positions[:, 1] - y_top) < 1e-9)
    bodies = [Body("block", top, solid(yield_stress), density=RHO0, velocity=flow)]
    conditions = [FreeSurface(0), FixedVelocity(0, "motion", driven, (0.0, -RATE * y_top, 0.0), "y")]
    if on == "wall":
        conditions.append(RigidWall(axis=1, position=0.0, bodies=(0,)))
    else:
        below = grid_lattice([0.0, -HEIGHT], [WIDTH, 0.0], H)
        # the base: the same solid, ten times the yield stress (it stays elastic and at rest, so
        # the plastic flow is the upper block's alone, as on the wall; two blocks at yield in
        # series would split the flow between them in any proportion)
        bodies.append(Body("base", below, solid(10.0 * yield_stress), density=RHO0, velocity=(0.0, 0.0, 0.0)))
        conditions += [FreeSurface(1), Contact(bodies=(0, 1)), ReflectingPlane(axis=1, position=-HEIGHT)]
    return Scene(name="squeezed_block", geometry="planar", bodies=bodies, boundary_conditions=conditions,
                 t_end=t_end, viscosity=TensorViscosity(0.3, 0.25), hourglass=HourglassControl(0.1), cfl=0.5,
                 domain=((-1.0, -1.5, -1.0), (2.0, 1.5, 1.0)))


def face_and_interior(sim):
    """Stress particles of the upper block on its contact face (corners left out) and in its
    interior (two spacings from every side)."""
    start, end = sim.stress.ranges[0]
    x0 = sim.scene.bodies[0].lattice.stress_positions
    inner_x = (x0[:, 0] > 0.01) & (x0[:, 0] < WIDTH - 0.01)
    face = start + np.flatnonzero((np.abs(x0[:, 1]) < 1e-9) & inner_x)
    inside = start + np.flatnonzero((x0[:, 1] > 2.5 * H) & (x0[:, 1] < HEIGHT - 2.5 * H)
                                    & (x0[:, 0] > 2.5 * H) & (x0[:, 0] < WIDTH - 2.5 * H))
    return face, inside


@pytest.mark.parametrize("on,vm_tolerance", [("wall", 0.05), ("block", 0.05)])
def test_contact_face_carries_the_interior_stress_in_uniform_plastic_flow(on, vm_tolerance):
    """Normal stress of the face particles within 5% of the interior's, von Mises stress within
    ``vm_tolerance``. Measured on the wall: vM 0.996, sigma_yy 1.009 (before the face vector:
    1.008, 1.97); on the elastic base: vM 1.043, sigma_yy 0.990 (without the relaxed acoustic
    term of the imposed velocity: vM 2.88, the face particles' own normal stresses drifting
    apart, one into tension, the other's to three times the interior's)."""
    sim = Simulation(squeezed_block(on), device="cpu")
    sim.run()
    sig = sim.stress.stress.numpy()
    face, inside = face_and_interior(sim)
    vm = von_mises(sig)
    assert vm[inside].mean() == pytest.approx(0.005, rel=0.02), "the interior is not at yield"
    assert vm[face].mean() / vm[inside].mean() == pytest.approx(1.0, abs=vm_tolerance)
    assert sig[face, 1, 1].mean() / sig[inside, 1, 1].mean() == pytest.approx(1.0, abs=0.05)
    # the face particles stay on the wall / on the other block and carry compression
    assert sim.contact.traction.numpy()[face].max() < 0.0


def elastic_impact(speed_fraction):
    """The block (yield 0.01 Mbar) between two mirror planes x = 0 and x = 1 cm (so the state
    is uniaxial strain, no free edge) striking a rigid wall at ``speed_fraction`` of the speed
    at which the uniaxial-strain wave reaches yield, ``Y c_L / (2 G)``, until the wave has
    come back from the top (the rebound)."""
    c_l = np.sqrt((RHO0 * C0 ** 2 + 4.0 * G / 3.0) / RHO0)
    speed = speed_fraction * 0.01 * c_l / (2.0 * G)
    lat = grid_lattice([0.0, 0.0], [WIDTH, HEIGHT], H)
    return Scene(name="elastic_impact", geometry="planar",
                 bodies=[Body("block", lat, solid(0.01), density=RHO0, velocity=(0.0, -speed, 0.0))],
                 boundary_conditions=[FreeSurface(0), RigidWall(axis=1, position=0.0, bodies=(0,)),
                                      ReflectingPlane(axis=0, position=0.0), ReflectingPlane(axis=0, position=WIDTH)],
                 t_end=2.0 * HEIGHT / c_l, viscosity=TensorViscosity(0.3, 0.25), hourglass=HourglassControl(0.1),
                 cfl=0.5, domain=((-1.0, -1.0, -1.0), (2.0, 1.5, 1.0)))


def test_elastic_impact_stays_elastic_at_the_face():
    """At 80% of the yield speed nothing yields, the face included (before, the 17 face
    particles yielded from 60% of it on; now the first plastic strain, 9e-5, appears at 90%,
    the overshoot of the front)."""
    sim = Simulation(elastic_impact(0.8), device="cpu")
    sim.run()
    assert sim.stress.plastic_strain.numpy().max() == 0.0
