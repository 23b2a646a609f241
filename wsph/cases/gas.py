"""Gas cases at extreme parameters: the seed's Sedov blast at hot/background energy ratios 1e6
and 1e9, spherical Noh at gamma 1.1, and two halves receding until a vacuum opens. Units cm, g,
us; Mbar."""

from __future__ import annotations

import numpy as np

from ..lattice import line_lattice
from ..scene import Body, FixedVelocity, IdealGas, ScalarViscosity, Scene
from . import all_finite, run_scene


# ------------------------------------------------------------------------------- scenes
def run_sedov(params: dict, device: str) -> dict:
    from ..scenes import sedov_1d

    args = sedov_1d.Params(spacing=params["spacing"], background_energy=params["background_energy"],
                           hot_energy=params["hot_energy"])
    sim = run_scene(sedov_1d.build(args), device)
    sim.run()
    m = sedov_1d.analyse(sim, args)
    s = sim.fields()["stress"]
    ok = (abs(m["shock_radius_relative_error"]) < params["shock_tolerance"] and all_finite(sim)
          and s["density"].min() > 0 and s["energy"].min() >= sim.scene.energy_floor)
    return {"quantity": "shock radius rel. error", "value": m["shock_radius_relative_error"], "passed": ok,
            "steps": sim.step_count(), "particles": sim.motion.count + sim.stress.count,
            "detail": f"shock {m['shock_radius']:.2f} cm vs {m['shock_radius_exact']:.2f} cm, peak p "
                      f"{m['peak_pressure']:.3g} Mbar, energy drift {100 * m['energy_drift_relative']:+.2f}%, "
                      f"ratio {params['hot_energy'] / params['background_energy']:.0e}",
            "metrics": m}


def run_noh(params: dict, device: str) -> dict:
    from ..analytic import noh_post_shock_density
    from ..scenes import noh_1d

    args = noh_1d.Params(resolution=params["resolution"], gamma=params["gamma"])
    sim = run_scene(noh_1d.build(args), device)
    sim.run()
    m = noh_1d.analyse(sim, args)
    s = sim.fields()["stress"]
    exact = noh_post_shock_density(params["gamma"], "spherical")
    rel = m["post_shock_density_mean"] / exact - 1.0
    ok = abs(rel) < params["density_tolerance"] and all_finite(sim) and s["density"].min() > 0
    return {"quantity": "post-shock rho / exact - 1", "value": rel, "passed": ok, "steps": sim.step_count(),
            "particles": sim.motion.count + sim.stress.count,
            "detail": f"mean rho on [0.25, 0.75] r_shock = {m['post_shock_density_mean']:.1f} (exact {exact:.1f}), "
                      f"peak rho {s['density'].max():.1f}, shock {m['shock_offset_spacings']:+.2f} spacings",
            "metrics": m}


def symmetric_rarefaction_density(x: np.ndarray, t: float, rho: float, p: float, u: float,
                                  gamma: float) -> np.ndarray:
    """Exact density [g/cc] of two rarefactions: gas at ``rho``, ``p`` with velocity
    ``-u`` for x < 0 and ``+u`` for x > 0 [cm/us] (centre at x = 0, time t [us]): the Riemann
    problem solved by :func:`wsph.analytic.riemann_solution` (a vacuum opens between the fans
    when ``u >= 2c/(gamma-1)``)."""
    from ..analytic.riemann import riemann_solution

    return riemann_solution(np.abs(np.asarray(x, dtype=np.float64)), max(t, 1e-300), (rho, -u, p), (rho, u, p),
                            gamma)["rho"]


def receding_halves(n_stress: int, u: float, t_end: float, rho: float = 1.0, p: float = 0.4,
                    gamma: float = 1.4, half_length: float = 1.0) -> Scene:
    """1D planar gas on [-L, L] whose halves recede at -u and +u [cm/us]; the end particles
    move with the gas (pistons receding at the gas speed emit no wave)."""
    n = int(n_stress) | 1  # odd: a stress particle sits on the centre
    lattice = line_lattice(2.0 * half_length, n, "planar", origin=-half_length)
    x = lattice.motion_positions[:, 0]
    velocity = np.zeros((len(x), 3))
    velocity[:, 0] = np.sign(x) * u
    gas = Body("gas", lattice, IdealGas(gamma), density=rho, energy=p / ((gamma - 1.0) * rho), velocity=velocity)
    reach = half_length + u * t_end + 0.5 * half_length
    return Scene(name=f"rarefaction_u{u:g}", geometry="planar", bodies=[gas], t_end=t_end,
                 boundary_conditions=[FixedVelocity(0, "stress", [0], (-u, 0.0, 0.0), "x"),
                                      FixedVelocity(0, "stress", [-1], (u, 0.0, 0.0), "x")],
                 viscosity=ScalarViscosity(1.0, 1.0), domain=((-reach, -1.0, -1.0), (reach, 1.0, 1.0)))


def run_rarefaction(params: dict, device: str) -> dict:
    u, t_end = params["u"], params["t_end"]
    sim = run_scene(receding_halves(params["n_stress"], u, t_end), device)
    sim.run()
    s = sim.fields()["stress"]
    x, rho, e = s["positions"][:, 0], s["density"], s["energy"]
    exact = symmetric_rarefaction_density(x, sim.time_now(), 1.0, 0.4, u, 1.4)
    centre = int(np.argmin(np.abs(x)))
    inner = np.abs(x) < 0.5
    l1 = float(np.mean(np.abs(rho[inner] - exact[inner])))
    positive = bool(rho.min() > 0 and e.min() >= sim.scene.energy_floor and all_finite(sim))
    ok = positive and l1 < params["l1_tolerance"]
    return {"quantity": "min density (positivity)", "value": float(rho.min()), "passed": ok,
            "steps": sim.step_count(), "particles": sim.motion.count + sim.stress.count,
            "detail": f"min rho {rho.min():.3e}, min e {e.min():.3e}, centre rho {rho[centre]:.4g} "
                      f"(exact {exact[centre]:.4g}), L1(rho) on |x|<0.5 = {l1:.3g}",
            "l1_density": l1, "centre_density": float(rho[centre]), "centre_density_exact": float(exact[centre])}


