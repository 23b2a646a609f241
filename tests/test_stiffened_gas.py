"""Stiffened gas (water): its EOS kernels against the reference formulas, the exact Riemann
solver against the ideal-gas one in shifted pressures, and a water shock tube against it.

The tube is the water-water problem of Saurel & Abgrall (J. Comput. Phys. 150, 1999):
``gamma = 4.4``, ``p_inf = 6e8 Pa = 6e-3 Mbar``, both sides at 1 g/cc and rest, 1e9 Pa (1e-2 Mbar)
on the left of x0 = 0.5 cm and 1e5 Pa (1e-6 Mbar) on the right: a rarefaction runs left into the
high-pressure water and a shock (density 1 -> 1.133) runs right at 0.1967 cm/us; p* = 4.558e-3
Mbar, u* = 0.02316 cm/us. At t = 1 us on [0, 1] cm no wave reaches the ends.
"""

import numpy as np
import pytest
import warp as wp

from helpers import assert_captured_equals_eager
from wsph.analytic import l1_error, riemann_solution, riemann_star, shock_position
from wsph.lattice import line_lattice
from wsph.kernels.views import MaterialState, view_of_arrays
from wsph.materials import StiffenedGas
from wsph.materials.stiffened_gas import stiffened_gas_state
from wsph.scene import Body, ReflectingPlane, ScalarViscosity, Scene, SceneError
from wsph.simulation import Simulation

WATER = dict(gamma=4.4, p_inf=6.0e-3)
LEFT, RIGHT, X0, T_END = (1.0, 0.0, 1.0e-2), (1.0, 0.0, 1.0e-6), 0.5, 1.0


def test_state_kernel_matches_formulas():
    water = StiffenedGas.water()
    rho = np.array([0.9, 1.0, 1.1, 1.3])
    e = np.array([0.008, 0.0107, 0.009, 0.02])
    n = len(rho)
    p, c, sig = (wp.zeros(n, dtype=wp.float64, device="cpu"), wp.zeros(n, dtype=wp.float64, device="cpu"),
                 wp.zeros(n, dtype=wp.mat33d, device="cpu"))
    body = view_of_arrays(MaterialState, density=wp.array(rho, dtype=wp.float64, device="cpu"),
                          energy=wp.array(e, dtype=wp.float64, device="cpu"), pressure=p, sound_speed=c, stress=sig)
    wp.launch(stiffened_gas_state, dim=n, device="cpu", inputs=[body, water.gamma, water.p_inf, 1e-12])
    np.testing.assert_allclose(p.numpy(), water.pressure(rho, e), rtol=1e-14)
    np.testing.assert_allclose(c.numpy() ** 2, water.sound_speed_squared(rho, e), rtol=1e-13)
    np.testing.assert_allclose(sig.numpy()[:, 0, 0], -p.numpy(), rtol=0)
    # e(rho, p) inverts p(rho, e); p_inf = 0 is the ideal gas
    np.testing.assert_allclose(water.energy(rho, water.pressure(rho, e)), e, rtol=1e-13)
    assert StiffenedGas(1.4, 0.0).pressure(2.0, 3.0) == pytest.approx(0.4 * 2.0 * 3.0)


def test_validation_names_the_field():
    lat = line_lattice(1.0, 5, "planar")
    with pytest.raises(SceneError, match=r"bodies\[0\]\.material\.p_inf"):
        Scene("x", "planar", [Body("w", lat, StiffenedGas(4.4, -1.0))], t_end=1.0)
    with pytest.raises(SceneError, match=r"bodies\[0\]\.material\.gamma"):
        Scene("x", "planar", [Body("w", lat, StiffenedGas(1.0, 0.0))], t_end=1.0)


def test_riemann_star_is_the_ideal_one_in_shifted_pressure():
    """Equal p_inf on both sides: the solution is the ideal-gas one with p -> p + p_inf."""
    q = WATER["p_inf"]
    star = riemann_star(LEFT, RIGHT, WATER["gamma"], p_inf=q)
    ideal = riemann_star((1.0, 0.0, LEFT[2] + q), (1.0, 0.0, RIGHT[2] + q), WATER["gamma"])
    assert star.p == pytest.approx(ideal.p - q, rel=1e-13)
    for name in ("u", "rho_left", "rho_right", "left_head", "left_tail", "right_head"):
        assert getattr(star, name) == pytest.approx(getattr(ideal, name), rel=1e-13), name
    assert not star.left_shock and star.right_shock
    # the shock satisfies Rankine-Hugoniot with the stiffened-gas energy
    g = WATER["gamma"]
    e = lambda rho, p: (p + g * q) / ((g - 1.0) * rho)  # noqa: E731
    rho1, p1, u1, s = star.rho_right, star.p, star.u, star.right_head
    assert rho1 * (u1 - s) == pytest.approx(-s * RIGHT[0], rel=1e-12)  # mass
    assert p1 - RIGHT[2] == pytest.approx(RIGHT[0] * s * u1, rel=1e-12)  # momentum
    assert e(rho1, p1) - e(RIGHT[0], RIGHT[2]) == pytest.approx(0.5 * (p1 + RIGHT[2]) * (1 / RIGHT[0] - 1 / rho1),
                                                             rel=1e-11)  # Hugoniot energy
    # a different p_inf on the right moves the root; with the same value passed twice nothing changes
    assert riemann_star(LEFT, RIGHT, g, p_inf=q, p_inf_right=q).p == star.p
    assert riemann_star(LEFT, RIGHT, g, p_inf=q, p_inf_right=0.0).p != star.p


@pytest.mark.parametrize("left, right, gamma, gamma_right, p_inf, p_inf_right", [
    (LEFT, RIGHT, 4.4, None, 6.0e-3, None),                                  # the water tube
    ((1.0, 0.0, 1.0e-6), (1.0, 0.0, 1.0e-2), 4.4, None, 6.0e-3, None),       # mirrored
    ((1.0, 0.0, 1.0e-2), (1.0e-3, 0.0, 1.0e-6), 4.4, 1.4, 6.0e-3, 0.0),      # water | air
    ((1.0, 0.05, 2.0e-3), (1.2, -0.05, 1.0e-3), 4.4, 2.8, 6.0e-3, 1.0e-3),   # two stiffened gases
])
def test_riemann_solution_conserves(left, right, gamma, gamma_right, p_inf, p_inf_right):
    """The sampled solution holds the initial mass, momentum and total energy (stiffened-gas
    internal energy ``rho e = (p + gamma p_inf)/(gamma - 1)``), up to the fluxes of the end states
    through the window: checks the shock and fan formulas in the shifted pressure, and a
    different ``p_inf`` on each side, independently of the solver."""
    n = 400_000
    x = -4.0 + 8.0 / n * (np.arange(n) + 0.5)
    gr = gamma if gamma_right is None else gamma_right
    qr = p_inf if p_inf_right is None else p_inf_right

    def densities(sol):
        # e of the gas at each point (the contact has moved: left of it is the left gas)
        rho, u, e = sol["rho"], sol["u"], sol["e"]
        return np.array([rho, rho * u, rho * e + 0.5 * rho * u * u])

    def integrals(sol):
        return densities(sol).sum(axis=1) * (8.0 / n)

    def flux(state, g, q):
        rho, u, p = state
        energy = (p + g * q) / (g - 1.0) + 0.5 * rho * u * u
        return np.array([rho * u, rho * u * u + p, u * (energy + p)])

    t = 1.0
    sol = riemann_solution(x, t, left, right, gamma, gamma_right=gamma_right, p_inf=p_inf, p_inf_right=p_inf_right)
    star = sol["star"]
    assert max(abs(star.left_head), abs(star.right_head)) * t < 4.0  # the waves stay in the window
    start = integrals(riemann_solution(x, 0.0, left, right, gamma, gamma_right=gamma_right, p_inf=p_inf,
                                       p_inf_right=p_inf_right))
    # what the window holds changes only by the fluxes of the undisturbed states through its ends
    expected = start + t * (flux(left, gamma, p_inf) - flux(right, gr, qr))
    # sampling: each of the (at most 4) jumps is placed to within one cell
    bound = 4.0 * (8.0 / n) * np.abs(densities(sol)).max(axis=1) + 1e-12 * np.abs(expected)
    assert np.all(np.abs(integrals(sol) - expected) <= bound), (integrals(sol), expected)


def water_tube(cells: int) -> Scene:
    """The water tube on ``cells`` uniform cells (the diaphragm on a node, whose dual cell is half
    left, half right: it takes the mean internal energy)."""
    water = StiffenedGas.water()
    lattice = line_lattice(1.0, cells + 1, "planar")
    x = lattice.stress_positions[:, 0]
    e_left, e_right = water.energy(LEFT[0], LEFT[2]), water.energy(RIGHT[0], RIGHT[2])
    energy = np.where(x < X0, e_left, e_right)
    energy[np.abs(x - X0) < 1e-9] = 0.5 * (e_left + e_right)
    body = Body("water", lattice, water, density=1.0, energy=energy)
    return Scene("water_tube", "planar", [body], t_end=T_END,
                 boundary_conditions=[ReflectingPlane(0, 0.0), ReflectingPlane(0, 1.0)],
                 viscosity=ScalarViscosity(1.0, 1.0), cfl=0.5, support_scale=2.0, boundary_support_scale=3.0)


def run_tube(cells: int) -> dict:
    sim = Simulation(water_tube(cells), device="cpu")
    sim.run()
    f = sim.fields()["stress"]
    order = np.argsort(f["positions"][:, 0])
    x, rho, p = f["positions"][order, 0], f["density"][order], f["pressure"][order]
    t = sim.time_now()
    exact = riemann_solution(x, t, LEFT, RIGHT, WATER["gamma"], x0=X0, p_inf=WATER["p_inf"])
    star = exact["star"]
    shock_exact = X0 + star.right_head * t
    window = (x > X0 + star.contact * t + 0.05) & (x < shock_exact - 0.05)  # the star state
    return {"t": t, "l1": l1_error(x, rho, exact["rho"], 0.0, 1.0),
            "shock": shock_position(x, rho, 0.5 * (star.rho_right + RIGHT[0])), "shock_exact": shock_exact,
            "p_star": float(np.mean(p[window])), "p_star_exact": star.p}


def test_water_shock_tube_against_exact_solution():
    """200 cells: L1 density error 3.6e-3 g/cc (the jumps are 0.09 g/cc across the fan and 0.133
    across the shock), shock +0.35 spacings from the exact 0.6967 cm, star pressure +0.1%; at 100
    cells the L1 error is 6.1e-3 (measured, CPU)."""
    coarse, fine = run_tube(100), run_tube(200)
    h = 1.0 / 200
    print(f"water tube: L1 density {coarse['l1']:.3e} (100 cells), {fine['l1']:.3e} g/cc (200 cells); shock "
          f"{fine['shock']:.4f} cm (exact {fine['shock_exact']:.4f}, {(fine['shock'] - fine['shock_exact']) / h:+.2f} "
          f"spacings); p* {fine['p_star']:.5e} (exact {fine['p_star_exact']:.5e}) Mbar")
    assert fine["t"] == pytest.approx(T_END, rel=1e-12)
    assert fine["l1"] < 4.0e-3
    assert fine["l1"] < 0.75 * coarse["l1"]  # converging
    assert abs(fine["shock"] - fine["shock_exact"]) < 1.0 * h
    assert fine["p_star"] == pytest.approx(fine["p_star_exact"], rel=0.01)


def test_captured_step_equals_eager_bit_for_bit():
    assert_captured_equals_eager(lambda: water_tube(100), 60)
