"""No particle passes a rigid wall or enters another body.

The contact condition acts on surface stress particles only, so in the copper Taylor bar on a
``RigidWall`` (8 cells across the radius) motion particles behind the face ended up to 0.12 cm
behind the wall (3 spacings). Now every particle of a wall's bodies that reaches the wall at
the end of a step is put back on it and loses its velocity into the wall
(:func:`wsph.kernels.contact.wall_keep_out`); the kinetic energy it loses is the energy
budget's ``wall_absorbed``. Between bodies joined by ``Contact`` the keep-out of
:class:`wsph.stages.BodyKeepOut` does the same against the other body's surface, with a
momentum-conserving impulse between pairs of motion particles (budget term ``contact_absorbed``).
"""

import numpy as np
import pytest

from wsph.lattice import grid_lattice
from wsph.materials import ElasticPerfectlyPlastic, MieGruneisen, Solid
from wsph.scene import Body, Contact, FreeSurface, HourglassControl, RigidWall, Scene, TensorViscosity
from wsph.simulation import Simulation
from wsph.stages import body_overlap

#: physics runs (simulations of many steps): `pytest -m "not slow"` leaves them out
pytestmark = pytest.mark.slow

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
    # every term named: the budget closes to round-off with the wall's share counted
    assert abs(e["relative_residual"]) < 1e-10, e


def blocks_head_on(speed, t_end, shift=0.0):
    """Two such blocks (0.6 x 0.6 cm and 0.4 x 0.4 cm, 6 x 6 and 4 x 4 cells, the smaller one
    shifted by ``shift`` cm along x) meeting head-on along y = 0, each at ``speed`` [cm/us]."""
    iron = lambda: Solid(MieGruneisen(rho0=7.85, c0=0.4569, s=1.49, gamma0=2.17), ElasticPerfectlyPlastic(0.80, 0.01))
    top = grid_lattice([0.0, 0.0], [0.6, 0.6], H)
    bottom = grid_lattice([0.1 + shift, -0.4], [0.5 + shift, 0.0], H)
    return Scene(name="blocks_head_on", geometry="planar",
                 bodies=[Body("top", top, iron(), density=7.85, velocity=(0.0, -speed, 0.0)),
                         Body("bottom", bottom, iron(), density=7.85, velocity=(0.0, speed, 0.0))],
                 boundary_conditions=[FreeSurface(0), FreeSurface(1), Contact(bodies=(0, 1))],
                 t_end=t_end, viscosity=TensorViscosity(0.3, 0.25), hourglass=HourglassControl(0.1), cfl=0.5,
                 domain=((-2.0, -2.0, -1.0), (3.0, 3.0, 1.0)))


def momentum(sim):
    v = sim.motion.velocity.numpy()
    return np.sum(sim.motion.mass.numpy()[:, None] * v, axis=0)


@pytest.mark.parametrize("shift", [0.0, 0.03])
def test_two_blocks_driven_into_each_other_at_1_km_s_each_never_leak(shift):
    """1 km/s each (0.1 cm/us), the smaller block centred under the larger one or shifted by
    0.3 spacings: sampled every step, no motion or stress particle of either block lies inside
    the other block's surface polygon by more than 1e-3 spacings
    (:func:`wsph.stages.body_overlap`); the keep-out's own momentum change (measured around
    its launch, every step) is round-off, it acts, and the kinetic energy its impulses take is
    the budget term ``contact_absorbed``. Without the keep-out the smaller block's corners dig
    into the larger one: 0.028 spacings centred, 0.16 shifted (measured)."""
    sim = Simulation(blocks_head_on(0.1, 1.5, shift), device="cpu", cadence=1, capture=False)
    stage = sim.body_keep_out
    scale = float(np.sum(sim.motion.mass.numpy())) * 0.1
    record = {"change": 0.0, "moved": 0.0}
    launch = stage.launch

    def measured_launch():
        p, ym, ys = momentum(sim), sim.motion.positions.numpy().copy(), sim.stress.positions.numpy().copy()
        launch()
        record["change"] = max(record["change"], float(np.abs(momentum(sim) - p).max()))
        record["moved"] = max(record["moved"], float(np.abs(sim.motion.positions.numpy() - ym).max()),
                              float(np.abs(sim.stress.positions.numpy() - ys).max()))

    stage.launch = measured_launch
    deepest = 0.0
    while sim.time_now() < 1.5 - 1e-12:
        sim.advance(1)
        assert sim.fault.numpy()[0] == 0, "the run stopped on a guard"
        deepest = max(deepest, body_overlap(sim))
    e = sim.energy_budget()
    print(f"shift {shift}: steps {sim.step_count()}, deepest {deepest / H:.2e} spacings, keep-out moved a particle "
          f"by up to {record['moved'] / H:.2e} spacings, its momentum change {record['change'] / scale:.1e} "
          f"of sum(m) v, contact_absorbed {e['contact_absorbed']:.4e} (total {e['total']:.4e})")
    assert sim.step_count() > 50
    assert deepest <= 1e-3 * H
    assert record["moved"] > 1e-3 * H, "the keep-out never acted: the test shows nothing"
    assert record["change"] < 1e-14 * scale
    assert e["contact_absorbed"] >= 0.0
    # with the keep-out's term the budget closes: the named terms account for the whole change
    assert abs(e["residual"]) < 1e-12 * e["kinetic"]


def test_keep_out_step_captured_equals_eager():
    """The keep-out is gather-only: a captured step replays it bit for bit (50 steps of the
    shifted blocks, by which the keep-out's pushes and impulses have acted)."""
    runs = []
    for capture in (True, False):
        sim = Simulation(blocks_head_on(0.1, 1.5, 0.03), device="cpu", cadence=10, capture=capture)
        sim.advance(50)
        runs.append((sim.motion.positions.numpy().copy(), sim.motion.velocity.numpy().copy(),
                     sim.stress.positions.numpy().copy(), sim.energy_budget()["contact_absorbed"]))
    assert runs[0][3] > 0.0
    for a, b in zip(runs[0][:3], runs[1][:3]):
        assert np.array_equal(a, b)
    assert runs[0][3] == runs[1][3]


def test_energy_given_to_a_rigid_wall_is_a_named_term_of_the_budget():
    """The copper bar (3 cells) on its rigid wall to 20 us: particles that reach the wall give
    it kinetic energy (``wall_absorbed`` > 0); with that term named the budget closes to
    round-off (before it was counted, the residual was minus that energy)."""
    from helpers import scene_args
    from wsph.scenes import taylor_copper_rz as cu

    sim = Simulation(cu.build(scene_args(cu, "--resolution", "3", "--t-end", "20")), device="cpu")
    sim.run()
    e = sim.energy_budget()
    assert e["wall_absorbed"] > 1e-6 * e["total"]
    assert abs(e["relative_residual"]) < 1e-12, e
