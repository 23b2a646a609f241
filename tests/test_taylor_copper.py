"""The copper-bar Taylor benchmark scene (scenes/taylor_copper_rz.py), at a coarse resolution.

The full ladder (8, 16, 32 cells across the radius) is a command
(``wsph study taylor_copper_rz --resolutions 8 16 32``, docs/taylor_copper.md); here the bar
on the mirror wall at 4 cells runs to 80 us and must land in the published range.
"""

import numpy as np
import pytest

from helpers import scene_args
from wsph.materials import LinearEOS, LinearHardening
from wsph.scene import Contact, ReflectingPlane, RigidWall
from wsph.scenes import taylor_copper_rz as cu
from wsph.simulation import Simulation

#: physics runs (simulations of many steps): `pytest -m "not slow"` leaves them out
pytestmark = pytest.mark.slow


def test_copper_bar_variants_and_resolution():
    args = scene_args(cu)
    scene = cu.build(args)
    assert args.spacing == pytest.approx(cu.RADIUS / cu.DEFAULT_RESOLUTION)
    assert any(isinstance(c, RigidWall) for c in scene.boundary_conditions)  # the default
    assert scene.t_end == 80.0 and len(scene.bodies) == 1
    solid = scene.bodies[0].material
    assert isinstance(solid.eos, LinearEOS) and isinstance(solid.strength, LinearHardening)
    assert solid.eos.rho0 == 8.93 and scene.bodies[0].velocity[1] == -0.0227
    wall = cu.build(scene_args(cu, "--wall", "--resolution", "5"))
    assert any(isinstance(c, ReflectingPlane) for c in wall.boundary_conditions)
    assert not any(isinstance(c, RigidWall) for c in wall.boundary_conditions)
    rods = cu.build(scene_args(cu, "--rods", "--resolution", "4"))
    assert len(rods.bodies) == 2 and any(isinstance(c, Contact) for c in rods.boundary_conditions)
    # the lattice: N cells across the radius, the length exact
    z = rods.bodies[0].lattice.stress_positions[:, 1]
    assert z.max() - z.min() == pytest.approx(cu.LENGTH, rel=1e-12)
    assert np.unique(np.round(rods.bodies[0].lattice.stress_positions[:, 0], 9)).size == 5
    assert scene.support == "isotropic"
    assert cu.build(scene_args(cu, "--support", "stretch", "--stretch-limit", "3")).support_stretch_limit == 3.0
    # exclusive variants and too coarse a lattice are rejected by the flag declarations
    with pytest.raises(SystemExit):
        scene_args(cu, "--wall", "--rods")
    with pytest.raises(SystemExit):
        scene_args(cu, "--resolution", "1")


def test_copper_bar_on_the_mirror_wall_at_4_cells_lands_in_the_published_range():
    """80 us at 4 cells across the radius (160 motion / 205 stress particles): length within
    1.5% of 2.15 cm, foot radius within 3% of 0.705 cm, energy budget closed to 0.5% of the
    impact energy, nearly all of it plastic work; the largest plastic strain at the face."""
    args = scene_args(cu, "--wall", "--resolution", "4", "--quiet")
    sim = Simulation(cu.build(args), device="cpu")
    sim.run()
    m = cu.analyse(sim, args)
    assert m["t_reached"] == pytest.approx(80.0)
    assert abs(m["final_length_rel_error"]) < 0.015, m
    assert abs(m["footprint_radius_rel_error"]) < 0.03, m
    assert abs(m["energy_total_rel_change"]) < 0.005, m
    assert m["energy_plastic_work"] > 0.9 * m["energy_kinetic_initial"]
    assert m["energy_kinetic"] < 1e-3 * m["energy_kinetic_initial"]
    assert m["max_plastic_strain"] > 2.0  # coarse: 2.4 here, 2.9-3.0 published
    assert m["max_plastic_strain_at"][1] < args.spacing  # at the face
    names = {name for name, _, _ in cu.checks(m, args)}
    assert {"final length", "foot radius", "energy", "reached the end"} <= names
