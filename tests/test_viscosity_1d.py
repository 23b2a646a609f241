"""1D scalar viscosity and the continuity update: exact kinematics and the Noh entropy error."""

import numpy as np
import pytest

from helpers import scene_args
from wsph.lattice import line_lattice
from wsph.scene import Body, FixedVelocity, IdealGas, ScalarViscosity, Scene, SceneError
from wsph.scenes import noh_1d
from wsph.simulation import Simulation

#: physics runs (simulations of many steps): `pytest -m "not slow"` leaves them out
pytestmark = pytest.mark.slow


def homologous_compression(geometry: str, n: int = 41, t_end: float = 0.5) -> Simulation:
    """Cold gas with v = -x on [0, 1]: no pressure, so every particle coasts, x(t) = x0 (1 - t)."""
    lattice = line_lattice(1.0, n, geometry)
    gas = Body("gas", lattice, IdealGas(5.0 / 3.0), density=1.0, energy=0.0, velocity=lambda x: -x)
    scene = Scene(name="homologous", geometry=geometry, bodies=[gas], t_end=t_end,
                  boundary_conditions=[FixedVelocity(0, "stress", [0], (0.0, 0.0, 0.0), "x"),
                                       FixedVelocity(0, "stress", [-1], (-1.0, 0.0, 0.0), "x")],
                  viscosity=None, cfl=0.5)
    sim = Simulation(scene, device="cpu")
    sim.run()
    return sim


@pytest.mark.parametrize("geometry,power", [("planar", 1), ("cylindrical", 2), ("spherical", 3)])
def test_continuity_is_exact_for_homologous_compression(geometry, power):
    """rho = rho0 / (1 - t)^dim_eff at every stress particle, to round-off.

    L is evaluated on start-of-step positions and the drift is x += dt v, so the volume ratio
    of a step is det(I + dt L) = (1 - dt)^power exactly; a time-centred update
    (1 - dt tr/2)/(1 + dt tr/2) misses it by 0.4% (planar) to 1.3% (spherical) here.
    """
    sim = homologous_compression(geometry)
    t = sim.time_now()
    s = sim.fields()["stress"]
    x0 = np.linspace(0.0, 1.0, len(s["density"]))
    assert np.allclose(s["positions"][:, 0], x0 * (1.0 - t), rtol=0, atol=1e-12)
    expected = (1.0 - t) ** (-power)
    assert np.max(np.abs(s["density"] / expected - 1.0)) < 1e-10
    # the spacing follows the radial stretch only (hoop rates do not separate neighbours)
    assert np.max(np.abs(s["spacing"] / (x0[1] * (1.0 - t)) - 1.0)) < 1e-10


def noh(*argv):
    args = scene_args(noh_1d, "--resolution", "100", "--quiet", *argv)
    sim = Simulation(noh_1d.build(args), device="cpu")
    e0 = sim.energy_budget()["total"]
    sim.run()
    return noh_1d.analyse(sim, args), sim.energy_budget()["total"] / e0 - 1.0


def test_noh_spherical_100_meets_the_reference_and_the_hoop_term_matters():
    """At 100 particles L1 <= 2.7 (Spheral's standard SPH: 2.69); the isotropic Q is worse.

    The isotropic viscous stress heats the converging shock through its hoop compression
    too, so it leaves a lower plateau and a larger error: this is the mechanism, not a tune.
    """
    default, drift = noh()
    isotropic, _ = noh("--hoop-factor", "1")
    assert default["l1_density"] <= 2.7
    assert abs(default["post_shock_density_mean"] / 64.0 - 1.0) < 0.05
    assert abs(default["shock_offset_spacings"]) < 2.0
    assert abs(drift) < 0.005, f"total energy drift {drift:.2%}"
    assert isotropic["l1_density"] > 1.5 * default["l1_density"]
    assert isotropic["post_shock_density_mean"] < default["post_shock_density_mean"] - 2.0


@pytest.mark.parametrize("value", [-0.5, 1.5, float("nan"), "x"])
def test_hoop_factor_is_validated(value):
    with pytest.raises(SceneError) as info:
        ScalarViscosity(hoop_factor=value).validate("viscosity")
    assert str(info.value).startswith("viscosity.hoop_factor")
