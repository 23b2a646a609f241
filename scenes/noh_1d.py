"""Noh implosion in 1D (spherical by default): cold gas converging on the centre at unit speed.

Seed set-up (docs/method.md section 9): gamma 5/3, rho0 = 1 g/cc, inflow -1 cm/us, r in [0, 1] cm,
400 stress particles on the nodes and 399 motion particles at the cell centres (the seed
quotes 398 motion particles; its exact count of boundary motion particles is not given),
scalar von Neumann-Richtmyer viscosity C1 = C2 = 1 (with a small hoop tension in the viscous
stress, ``ScalarViscosity.hoop_factor``), the centre held at rest and the outer
surface moving inward at -1 cm/us, run to t = 0.6 us. Exact solution: rho = 64 inside
r = t/3, (1 + t/r)^2 outside.

Errors reported: L1 density error on r in [0.05, 0.35] (weights = particle spacing,
normalised by the window: a mean absolute error in g/cc), mean post-shock density on
[0.05, 0.15], shock position (density = half the post-shock value) against the exact
radius, in initial particle spacings.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from wsph.analytic import (l1_error, mean_in_window, noh_post_shock_density, noh_solution, shock_position,
                           sorted_radial_profile)
from wsph.lattice import line_lattice
from wsph.params import Params as BaseParams
from wsph.params import param
from wsph.scene import Body, FixedVelocity, IdealGas, ScalarViscosity, Scene
from wsph.scenes import _fields as fields

DESCRIPTION = "Noh implosion, 1D (planar, cylindrical or spherical), against the exact solution"

#: what the headline error of ``wsph study`` is (the study plot's y axis)
ERROR_LABEL = 'L1 density error on [r_s/4, 7 r_s/4] [g/cc]\n(spacing-weighted mean |rho - exact|)'


@dataclass
class Params(BaseParams):
    """The parameters of the 1D Noh problem (the seed's set-up by default)."""

    T_END: ClassVar[float] = 0.6  # us
    resolution: int = param(400, min=3, help="stress particles on [0, R]")
    geometry: str = fields.geometry_1d("spherical")
    gamma: float = fields.gamma(5.0 / 3.0)
    radius: float = param(1.0, gt=0.0, unit="cm", help="outer radius R")
    c1: float = fields.c1(1.0)
    c2: float = fields.c2(1.0)
    cfl: float = fields.cfl(0.5)
    hoop_factor: float = param(ScalarViscosity.hoop_factor, ge=-0.4, le=1.0,
                               help="viscous stress on the hoop directions, Q = -q diag(1, f, f) "
                                    f"(default {ScalarViscosity.hoop_factor:g}; 1 is the seed's isotropic Q = -q I)")
    support: float = fields.support()


def particle_counts(params) -> tuple[int, int]:
    """(motion, stress) particle counts: N - 1 cell centres and N nodes."""
    return params.resolution - 1, params.resolution


def build(params) -> Scene:
    lattice = line_lattice(params.radius, params.resolution, params.geometry)
    gas = Body("gas", lattice, IdealGas(params.gamma), density=1.0, energy=0.0, velocity=(-1.0, 0.0, 0.0))
    return Scene(
        name="noh_1d",
        geometry=params.geometry,
        bodies=[gas],
        t_end=params.end_time(),
        boundary_conditions=[
            FixedVelocity(0, "stress", [0], (0.0, 0.0, 0.0), "x"),
            FixedVelocity(0, "stress", [-1], (-1.0, 0.0, 0.0), "x"),
        ],
        viscosity=ScalarViscosity(params.c1, params.c2, hoop_factor=params.hoop_factor),
        cfl=params.cfl,
        support_scale=params.support,
        boundary_support_scale=params.support + 1.0,
    )


def _profile(sim):
    return sorted_radial_profile(sim.fields()["stress"])


def analyse(sim, params) -> dict:
    r, rho, _ = _profile(sim)
    t = sim.time_now()
    exact = noh_solution(r, t, gamma=params.gamma, geometry=params.geometry)
    rho_post = noh_post_shock_density(params.gamma, params.geometry)
    h0 = params.radius / (params.resolution - 1)
    # the windows scale with the exact shock radius (0.2 cm for the seed's set-up)
    rs = exact["shock_radius"]
    r_shock = shock_position(r, rho, 0.5 * rho_post)
    notes = {}
    if not np.isfinite(r_shock):
        reason = "the density never falls through half the post-shock value: no shock found"
        notes = {"shock_radius": reason, "shock_offset_spacings": reason}
    return {
        "notes": notes,
        "error": l1_error(r, rho, exact["rho"], 0.25 * rs, 1.75 * rs),
        "l1_density": l1_error(r, rho, exact["rho"], 0.25 * rs, 1.75 * rs),
        "post_shock_density_mean": mean_in_window(r, rho, 0.25 * rs, 0.75 * rs),
        "post_shock_density_exact": rho_post,
        "shock_radius": r_shock,
        "shock_radius_exact": rs,
        "shock_offset_spacings": (r_shock - rs) / h0,
        "spacing": h0,
    }


def checks(metrics, params):
    if params.geometry != "spherical" or abs(params.gamma - 5.0 / 3.0) > 1e-12 or params.radius != 1.0:
        return []
    out = []
    if params.resolution >= 400:  # the seed resolution's targets; at 100 only the L1 one applies
        rel = metrics["post_shock_density_mean"] / metrics["post_shock_density_exact"] - 1.0
        out.append(("post-shock density within 3% of 64 on [0.05, 0.15]", abs(rel) <= 0.03, f"{100 * rel:+.2f}%"))
        out.append(("shock within 2 spacings of r = t/3", abs(metrics["shock_offset_spacings"]) <= 2.0,
                    f"{metrics['shock_offset_spacings']:+.2f} spacings"))
        out.append(("L1 density error on [0.05, 0.35] <= 1.0", metrics["l1_density"] <= 1.0,
                    f"{metrics['l1_density']:.4f}"))
    elif params.resolution == 100:
        out.append(("L1 density error at 100 particles <= 2.7", metrics["l1_density"] <= 2.7,
                    f"{metrics['l1_density']:.4f}"))
    return out


def plot(sim, params, path):
    from wsph.io.plot import radial_profiles_plot

    r, rho, p = _profile(sim)
    t = sim.time_now()
    rr = np.linspace(0.0, params.radius, 2000)
    exact = noh_solution(rr, t, gamma=params.gamma, geometry=params.geometry)
    rs = exact["shock_radius"]
    radial_profiles_plot(path, f"Noh implosion, 1D {params.geometry}, gamma {params.gamma:.3g}, {len(r)} stress "
                               f"particles, t = {t:.3g} us", r, rho, p, rr, exact, "exact (Noh 1987)",
                         f"exact shock r = {rs:.3g} cm", min(params.radius, 3.0 * rs))

if __name__ == "__main__":
    from wsph.runner import main_script

    raise SystemExit(main_script())
