"""The prescribed-traction condition (wsph/conditions/traction.py) on a 1D elastic bar.

A bar at rest (uniaxial strain, 1D planar lattice: K = 1.64 Mbar, G = 0.80 Mbar, rho0 = 7.85
g/cc, c_L = sqrt((K + 4G/3)/rho0) = 0.5875 cm/us, elastic) is pulled at its right end by
``sigma n = T = 1e-3 Mbar`` from t = 0. Linear elasticity: a tension front ``sigma_xx = T`` runs
in at c_L, the material behind it moving at ``u = T / (rho0 c_L)``; the work done is
``T u t`` per unit area, half kinetic, half internal. With T = 0 the end is free and nothing moves.
"""

import math

import numpy as np
import pytest

from helpers import assert_captured_equals_eager
from wsph.conditions import Traction
from wsph.lattice import grid_lattice, line_lattice
from wsph.materials import ElasticPerfectlyPlastic, LinearEOS, Solid
from wsph.scene import (Body, FreeSurface, HourglassControl, ReflectingPlane, ScalarViscosity, Scene, SceneError,
                        TensorViscosity)
from wsph.simulation import Simulation

RHO0, K, G, T = 7.85, 1.64, 0.80, 1.0e-3
C_L = math.sqrt((K + 4.0 * G / 3.0) / RHO0)
LENGTH, NODES = 1.0, 101


def bar(traction: float, conditions=None) -> Scene:
    solid = Solid(LinearEOS(RHO0, K), ElasticPerfectlyPlastic(G, 0.1), name="bar")
    body = Body("bar", line_lattice(LENGTH, NODES, "planar"), solid, density=RHO0)
    if conditions is None:
        conditions = [FreeSurface(0), Traction(0, [-1], (traction, 0.0, 0.0))]
    return Scene("pulled_bar", "planar", [body], t_end=0.6 * LENGTH / C_L, boundary_conditions=conditions,
                 viscosity=ScalarViscosity(0.3, 0.25), cfl=0.5)


def profile(sim):
    s = sim.fields()["stress"]
    order = np.argsort(s["positions"][:, 0])
    return s["positions"][order, 0], s["stress"][order, 0, 0]


def front(x, sigma, level):
    """Leftmost-from-the-end crossing of ``level`` (the front runs towards -x)."""
    i = np.flatnonzero((sigma[:-1] < level) & (sigma[1:] >= level))[-1]
    return x[i] + (level - sigma[i]) * (x[i + 1] - x[i]) / (sigma[i + 1] - sigma[i])


def test_pulled_bar_reaches_the_traction_at_the_longitudinal_speed():
    sim = Simulation(bar(T), device="cpu")
    sim.run(until=0.3 * LENGTH / C_L)
    t1, x1 = sim.time_now(), front(*profile(sim), 0.5 * T)
    sim.run()
    t2 = sim.time_now()
    x, sigma = profile(sim)
    x2 = front(x, sigma, 0.5 * T)
    speed = (x1 - x2) / (t2 - t1)
    behind = (x > LENGTH - C_L * t2 + 0.1) & (x < LENGTH - 0.05)
    m = sim.fields()["motion"]
    mx, mu = m["positions"][:, 0], m["velocity"][:, 0]
    moving = (mx > LENGTH - C_L * t2 + 0.1) & (mx < LENGTH - 0.05)
    u0 = T / (RHO0 * C_L)
    budget = sim.energy_budget()
    print(f"pulled bar ({NODES} stress particles): front speed {speed:.5f} cm/us = {speed / C_L:.4f} c_L; "
          f"sigma behind / T = {sigma[behind].mean() / T:.4f} (spread {np.ptp(sigma[behind]) / T:.2e}); "
          f"u / (T/(rho0 c_L)) = {mu[moving].mean() / u0:.4f}; energy / (T u0 t) = "
          f"{budget['total'] / (T * u0 * t2):.4f}")
    assert speed == pytest.approx(C_L, rel=0.02)
    assert sigma[behind].mean() == pytest.approx(T, rel=0.005)
    assert np.ptp(sigma[behind]) < 0.08 * T  # 0.057 T measured: the step load rings behind the front
    assert mu[moving].mean() == pytest.approx(u0, rel=0.005)
    # nothing ahead of the front; the end particle carries the traction exactly
    assert np.abs(sigma[x < LENGTH - C_L * t2 - 0.1]).max() < 1e-3 * T
    assert sigma[-1] == pytest.approx(T, rel=1e-12)
    # the work of the traction: kinetic + internal, booked so that the budget closes
    assert budget["total"] == pytest.approx(T * u0 * t2, rel=0.02)
    assert abs(budget["residual"]) < 1e-12 * budget["total"]


def test_zero_traction_is_a_free_end():
    sim = Simulation(bar(0.0), device="cpu")
    sim.run()
    f = sim.fields()
    assert np.abs(f["stress"]["stress"]).max() == 0.0
    assert np.abs(f["motion"]["velocity"]).max() == 0.0


def test_traction_validation_and_description():
    with pytest.raises(SceneError, match=r"boundary_conditions\[0\]\.body: body 0 needs a FreeSurface"):
        bar(T, [Traction(0, [-1], (T, 0.0, 0.0))])
    with pytest.raises(SceneError, match=r"boundary_conditions\[1\]\.indices: must be surface stress particles"):
        bar(T, [FreeSurface(0), Traction(0, [50], (T, 0.0, 0.0))])
    with pytest.raises(SceneError, match=r"boundary_conditions\[1\]\.traction: must be finite"):
        bar(T, [FreeSurface(0), Traction(0, [-1], (math.nan, 0.0, 0.0))])
    with pytest.raises(SceneError, match=r"boundary_conditions\[1\]\.rise_time"):
        bar(T, [FreeSurface(0), Traction(0, [-1], (T, 0.0, 0.0), rise_time=-1.0)])
    lat = grid_lattice((0.0, 0.0, 0.0), (1.0, 1.0, 1.0), 0.25)
    with pytest.raises(SceneError, match=r"boundary_conditions\[1\]\.body: a traction is implemented on 1D and 2D"):
        Scene("x", "planar", [Body("b", lat, Solid(LinearEOS(RHO0, K)), density=RHO0)], t_end=1.0,
              boundary_conditions=[FreeSurface(0), Traction(0, [0], (T, 0.0, 0.0))])
    scene = bar(T)
    assert scene.conditions("traction")[0].describe() == {"kind": "traction", "body": 0, "indices": [-1],
                                                          "traction": [T, 0.0, 0.0], "rise_time": 0.0}
    assert [c.kind for c in scene.boundary_conditions] == ["free_surface", "traction"]


def test_captured_step_equals_eager_bit_for_bit():
    assert_captured_equals_eager(lambda: bar(T), 60)


def test_pulled_plate_2d():
    """2D planar: a plate 2 cm x 0.25 cm (spacing 0.025 cm, 891 stress particles) between
    reflecting planes y = 0 and y = 0.25 (uniaxial strain again), pulled at x = 2 along its edge's
    normal; tensor viscosity and hourglass control as in the solid scenes. Each edge particle
    carries half of each loaded segment next to it."""
    length, width, h = 2.0, 0.25, 0.025
    lattice = grid_lattice((0.0, 0.0), (length, width), h)
    edge = np.flatnonzero(np.abs(lattice.stress_positions[:, 0] - length) < 1e-9)
    solid = Solid(LinearEOS(RHO0, K), ElasticPerfectlyPlastic(G, 0.1))
    scene = Scene("pulled_plate", "planar", [Body("plate", lattice, solid, density=RHO0)], t_end=0.6 * length / C_L,
                  boundary_conditions=[FreeSurface(0), ReflectingPlane(1, 0.0), ReflectingPlane(1, width),
                                       Traction(0, edge, (T, 0.0, 0.0))],
                  viscosity=TensorViscosity(0.3, 0.25), hourglass=HourglassControl(0.1), cfl=0.5)
    sim = Simulation(scene, device="cpu")

    def mean_front():
        s = sim.fields()["stress"]
        rows = []
        for y in np.unique(np.round(s["positions"][:, 1], 9)):
            row = np.abs(s["positions"][:, 1] - y) < 1e-9
            order = np.argsort(s["positions"][row, 0])
            rows.append(front(s["positions"][row, 0][order], s["stress"][row, 0, 0][order], 0.5 * T))
        return float(np.mean(rows))

    sim.run(until=0.3 * length / C_L)
    t1, x1 = sim.time_now(), mean_front()
    sim.run()
    t2, x2 = sim.time_now(), mean_front()
    f = sim.fields()
    x, sigma = f["stress"]["positions"][:, 0], f["stress"]["stress"][:, 0, 0]
    behind = (x > length - C_L * t2 + 0.2) & (x < length - 0.1)
    mx, mu = f["motion"]["positions"][:, 0], f["motion"]["velocity"][:, 0]
    moving = (mx > length - C_L * t2 + 0.2) & (mx < length - 0.1)
    u0 = T / (RHO0 * C_L)
    budget = sim.energy_budget()
    speed = (x1 - x2) / (t2 - t1)
    print(f"pulled plate: front speed {speed / C_L:.4f} c_L; sigma behind / T {sigma[behind].mean() / T:.4f}; "
          f"u / u0 {mu[moving].mean() / u0:.4f}; energy / (T u0 t W) {budget['total'] / (T * u0 * t2 * width):.4f}")
    assert speed == pytest.approx(C_L, rel=0.03)  # 0.988 measured
    assert sigma[behind].mean() == pytest.approx(T, rel=0.02)  # 1.008
    assert mu[moving].mean() == pytest.approx(u0, rel=0.02)  # 1.005
    assert budget["total"] == pytest.approx(T * u0 * t2 * width, rel=0.01)  # 1.002: the edge's area shares
    np.testing.assert_allclose(f["stress"]["stress"][edge, 0, 0], T, rtol=1e-12)
    assert abs(budget["residual"]) < 1e-12 * budget["total"]
