"""Shock tubes: the exact Riemann solver, a short Sod run against it, and the first steps of
the LeBlanc tube with default settings."""

import math

import numpy as np
import pytest

from helpers import scene_args
from wsph.analytic import riemann_solution, riemann_star
from wsph.scenes import shock_tube
from wsph.simulation import Simulation, SimulationFault

#: physics runs (simulations of many steps): `pytest -m "not slow"` leaves them out
pytestmark = pytest.mark.slow

# Toro, Riemann Solvers and Numerical Methods for Fluid Dynamics (3rd ed.), Table 4.3:
# (left, right, p*, u*, rho*_L, rho*_R), gamma = 1.4, as printed there (strings: the printed
# digits set the tolerance, one unit in the last one, since some entries are truncated, e.g.
# test 5's p* = 1691.647 is printed 1691.64; and at least 1e-5 relative, since test 5 starts
# from the star states of tests 3 and 4 rounded to six digits)
TORO = [
    ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), "0.30313", "0.92745", "0.42632", "0.26557"),
    ((1.0, -2.0, 0.4), (1.0, 2.0, 0.4), "0.00189", "0.00000", "0.02185", "0.02185"),
    ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01), "460.894", "19.5975", "0.57506", "5.99924"),
    ((1.0, 0.0, 0.01), (1.0, 0.0, 100.0), "46.0950", "-6.19633", "5.99242", "0.57511"),
    ((5.99924, 19.5975, 460.894), (5.99242, -6.19633, 46.0950), "1691.64", "8.68975", "14.2823", "31.0426"),
]


@pytest.mark.parametrize("left, right, p, u, rho_l, rho_r", TORO)
def test_riemann_star_matches_toro(left, right, p, u, rho_l, rho_r):
    star = riemann_star(left, right, 1.4)
    for got, printed in ((star.p, p), (star.u, u), (star.rho_left, rho_l), (star.rho_right, rho_r)):
        tol = max(10.0 ** -len(printed.split(".")[1]), 1e-5 * abs(float(printed)))
        assert abs(got - float(printed)) <= tol, (got, printed)


def _integrals(x, sol, gamma_of):
    dx = x[1] - x[0]
    rho, u, p = sol["rho"], np.nan_to_num(sol["u"]), sol["p"]
    energy = p / (gamma_of - 1.0) + 0.5 * rho * u * u
    return np.array([rho.sum(), (rho * u).sum(), energy.sum()]) * dx


@pytest.mark.parametrize("left, right, gamma, gamma_right", [
    ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), 1.4, None),                                   # Sod
    ((1.0, -2.0, 0.4), (1.0, 2.0, 0.4), 1.4, None),                                    # 123
    ((1.0, 0.0, (5.0 / 3.0 - 1.0) * 0.1), (1e-3, 0.0, (5.0 / 3.0 - 1.0) * 1e-10), 5.0 / 3.0, None),  # LeBlanc
    ((1.0, -4.0, 0.4), (1.0, 4.0, 0.4), 1.4, None),                                    # vacuum opens
    ((1.0, 0.5, 1.0), (0.2, -0.3, 0.3), 1.4, 5.0 / 3.0),                               # two gases
])
def test_riemann_solution_conserves(left, right, gamma, gamma_right):
    """The sampled solution holds the initial mass, momentum and energy (no wave reaches the
    ends of the window): an independent check of the shock and fan formulas."""
    n = 1_600_000
    x = -40.0 + 80.0 / n * (np.arange(n) + 0.5)  # cell centres: the diaphragm is a cell face
    g = np.where(x < 0.0, gamma, gamma if gamma_right is None else gamma_right)
    t = 1.0
    sol = riemann_solution(x, t, left, right, gamma, gamma_right=gamma_right)
    init = riemann_solution(x, 0.0, left, right, gamma, gamma_right=gamma_right)
    # the flux through the ends: the undisturbed states' (rho u, rho u^2 + p, u (E + p)) over t
    flux = np.zeros(3)
    for (rho, u, p), gk, sign in ((left, gamma, 1.0), (right, gamma_right or gamma, -1.0)):
        e_tot = p / (gk - 1.0) + 0.5 * rho * u * u
        flux += sign * t * np.array([rho * u, rho * u * u + p, u * (e_tot + p)])
    want = _integrals(x, init, g) + flux
    # the contact carries the gas's gamma with it: the sampler knows which side each point is on
    side = np.where(x < (sol["star"].contact if not sol["star"].vacuum else 0.0) * t, gamma,
                    gamma if gamma_right is None else gamma_right)
    got = _integrals(x, sol, side)
    scale = np.abs(_integrals(x, init, g)) + 1.0
    assert np.all(np.abs(got - want) <= 1e-5 * scale), (got, want)


def test_riemann_leblanc_and_vacuum():
    g = 5.0 / 3.0
    star = riemann_star((1.0, 0.0, (g - 1.0) * 0.1), (1e-3, 0.0, (g - 1.0) * 1e-10), g)
    assert star.right_shock and not star.left_shock
    # strong shock: compression close to (g + 1)/(g - 1) = 4
    assert 3.99 < star.rho_right / 1e-3 <= 4.0
    # Riemann invariant across the left fan
    c_l, c_star = math.sqrt(g * (g - 1.0) * 0.1), math.sqrt(g * star.p / star.rho_left)
    assert star.u + 2.0 * c_star / (g - 1.0) == pytest.approx(2.0 * c_l / (g - 1.0), rel=1e-13)
    # Rankine-Hugoniot across the right shock, in its frame
    s, rho1, rho2 = star.right_head, 1e-3, star.rho_right
    assert rho1 * s == pytest.approx(rho2 * (s - star.u), rel=1e-12)
    assert rho1 * s * s + (g - 1.0) * 1e-10 == pytest.approx(rho2 * (s - star.u) ** 2 + star.p, rel=1e-12)
    vac = riemann_star((1.0, -4.0, 0.4), (1.0, 4.0, 0.4), 1.4)
    assert vac.vacuum and vac.p == 0.0
    # the fans end at -+(2 c / (gamma - 1) - 4) t = -+0.258 t
    sol = riemann_solution(np.array([-0.25, 0.0, 0.25]), 1.0, (1.0, -4.0, 0.4), (1.0, 4.0, 0.4), 1.4)
    assert np.all(sol["rho"] == 0.0)
    with pytest.raises(ValueError, match="right: pressure"):
        riemann_star((1.0, 0.0, 1.0), (1.0, 0.0, 0.0))


def _run(problem, n, failure_path=None, **over):
    args = scene_args(shock_tube, "--problem", problem, "--resolution", str(n))
    scene = shock_tube.build(args)
    for k, v in over.items():
        setattr(scene, k, v)
    scene.validate()
    return args, Simulation(scene, device="cpu", cadence=10, failure_path=failure_path)


def test_sod_with_density_array_matches_exact():
    """Sod built as one body with a density array: masses from the per-particle densities put
    the shock where the exact solution has it (with the body's mean density as the motion
    mass it ran at 0.715 instead of 0.850)."""
    args, sim = _run("sod", 100)
    m, s = sim.motion, sim.stress
    assert m.mass.numpy().sum() == pytest.approx(s.mass.numpy().sum(), rel=1e-13)
    assert s.mass.numpy().sum() == pytest.approx(0.5625, rel=1e-13)
    sim.run()
    out = shock_tube.analyse(sim, args)
    assert abs(out["shock_position"] - 0.85043) <= 0.5 * out["spacing"]
    assert out["l1_density"] < 0.010  # 0.0082 at 100 cells
    assert abs(out["energy_change_relative"]) < 1e-3


def test_leblanc_first_steps_finite_with_default_settings(tmp_path):
    args, sim = _run("leblanc", 450, t_end=0.05)
    dt_cfl = 0.5 * (9.0 / 450) / math.sqrt(5.0 / 3.0 * (2.0 / 3.0) * 0.1)
    a0 = np.abs(sim.motion.acceleration.numpy()[:, 0])
    moving = a0 > 0
    dt_a = 0.5 * np.sqrt(sim.motion.spacing.numpy()[moving] / a0[moving]).min()
    assert dt_a < 0.5 * dt_cfl
    sim.run()
    f = sim.fields()
    for group in ("motion", "stress"):
        for name, arr in f[group].items():
            assert np.isfinite(arr).all(), (group, name)
    assert (f["stress"]["density"] > 0).all() and (f["stress"]["pressure"] > 0).all()
    # the first step was limited by the initial state's acceleration
    assert sim.clock.numpy()[4] == pytest.approx(dt_a, rel=1e-12)
    # without the acceleration limit the first step throws the light gas across the tube
    _, bare = _run("leblanc", 450, failure_path=str(tmp_path / "leblanc_failure.h5"), t_end=0.05,
                   acceleration_cfl=0.0)
    with pytest.raises(SimulationFault, match="non-finite value"):
        bare.run()


def test_123_runs_positive():
    args, sim = _run("123", 100)
    sim.run()
    out = shock_tube.analyse(sim, args)
    assert out["min_density"] > 0 and out["min_pressure"] > 0
    assert out["l1_density"] < 0.02


def test_sod_with_the_integration_correction():
    """Sod with ``integration_correction`` (4 CG iterations per step): the contact's pressure
    blip (22% / 42% without it, at every resolution) is below 5% and falls with resolution,
    and L1(rho) falls at first order. Measured (docs/shock_tube.md): blip 6.1% / 0.30%, L1
    0.0105 / 0.0054 at 100 / 200 cells; without the correction L1 is 0.0082 / 0.0043."""
    blips, errors = [], []
    for n in (100, 200):
        args, sim = _run("sod", n, integration_correction=4)
        sim.run()
        out = shock_tube.analyse(sim, args)
        blips.append(out["contact_blip"])
        errors.append(out["l1_density"])
    assert blips[1] < 0.05 and blips[1] < 0.5 * blips[0]
    assert errors[1] < 0.006 and errors[1] < 0.6 * errors[0]
