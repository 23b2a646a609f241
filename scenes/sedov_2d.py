"""Sedov-Taylor blast in 2D planar geometry (a line charge: cylindrical blast wave).

The quadrant [0, L]^2 of the plane, with mirror-image reflecting planes on all four sides
(the two through the charge are symmetry planes; the outer two are never reached). Ideal
gas gamma 1.4, rho0 = 1 g/cc, a cold background (specific energy 1e-9 of the blast's), and
the blast energy E [Mbar cc per cm of charge length] deposited as specific energy in the
stress particles within ``--hot-radius`` spacings of the charge (the quadrant holds E/4).
Tensor viscosity C1 = 1, C2 = 2 (as the 1D Sedov), hourglass control, compatible momentum.

Reported: shock radius (peak of the azimuthally binned density) against the similarity
solution (:func:`wsph.analytic.sedov_solution`, cylindrical), peak density, total energy
drift, and the L1 density error over the blast.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from wsph.analytic import l1_error, peak_position, sedov_solution
from wsph.lattice import grid_lattice
from wsph.params import param
from wsph.scene import Body, HourglassControl, IdealGas, ReflectingPlane, Scene, TensorViscosity
from wsph.scenes._noh_multid import GasForm, add_closest_pairs, density_update_param
from wsph.scenes import _fields as fields

DESCRIPTION = "Sedov-Taylor blast, 2D planar (cylindrical blast wave in a quadrant), against the similarity solution"

#: what the headline error of ``wsph study`` is (the study plot's y axis)
ERROR_LABEL = 'L1 density error of the binned profile\non [0.05 r_s, 1.2 r_s] [g/cc]'


@dataclass
class Params(GasForm):
    """The 2D planar Sedov-Taylor blast in a quadrant."""

    T_END: ClassVar[float] = 1.0  # us
    resolution: int = param(100, min=4, help="cells per side")
    size: float = param(1.2, gt=0.0, unit="cm", help="quadrant side L")
    gamma: float = fields.gamma(1.4)
    energy: float = param(1.0, gt=0.0, unit="Mbar cc/cm", help="blast energy E, whole plane")
    hot_radius: float = param(2.5, gt=0.0, unit="spacings", help="deposit radius")
    jitter: float = fields.jitter(0.0)
    seed: int = fields.seed()
    c1: float = fields.c1(1.0)
    c2: float = fields.c2(2.0)
    hourglass: float = fields.hourglass()
    cfl: float = fields.cfl(0.3)
    # the lattice density is not the default here: in the hot, rarefied core stress particles
    # on the y = 0 plane bunch up (two of them 0.001 spacings apart at x = 0.45 cm, t = 0.79 us,
    # 100 cells) and their lattice density diverges; the gradient density does not see it
    density_update: str = density_update_param("gradient")


DIM = 2


def particle_counts(params) -> tuple[int, int]:
    return params.resolution ** 2, (params.resolution + 1) ** 2


def blast_energy_profile(lattice, params) -> np.ndarray:
    """Specific energy [Mbar cc/g] per stress particle: the quadrant's E/4 spread by mass over
    the particles within the hot radius, and a cold background (1e-9 of the blast's)."""
    h = lattice.spacing
    r = np.linalg.norm(lattice.stress_positions[:, :2], axis=1)
    hot = r <= params.hot_radius * h + 1e-12
    mass = lattice.stress_volume * 1.0
    e = np.full(lattice.n_stress, 1e-9 * params.energy / (params.size**2))
    e[hot] = 0.25 * params.energy / mass[hot].sum()
    return e


def build(params) -> Scene:
    h = params.size / params.resolution
    lattice = grid_lattice([0.0, 0.0], [params.size, params.size], h, jitter=params.jitter, seed=params.seed)
    gas = Body("gas", lattice, IdealGas(params.gamma), density=1.0, energy=blast_energy_profile(lattice, params))
    planes = [ReflectingPlane(0, 0.0), ReflectingPlane(1, 0.0), ReflectingPlane(0, params.size),
              ReflectingPlane(1, params.size)]
    return Scene(name="sedov_2d", geometry="planar", bodies=[gas],
                 t_end=params.end_time(), boundary_conditions=planes,
                 viscosity=TensorViscosity(params.c1, params.c2, transverse_factor=params.transverse_factor),
                 hourglass=HourglassControl(params.hourglass) if params.hourglass > 0 else None, cfl=params.cfl,
                 density_update=params.density_update)


def _binned(fields, params):
    s = fields["stress"]
    r = np.linalg.norm(s["positions"][:, :2], axis=1)
    h = params.size / params.resolution
    edges = np.arange(0.0, params.size + h, h)
    idx = np.digitize(r, edges) - 1
    counts = np.bincount(idx, minlength=len(edges))
    sums = np.bincount(idx, weights=s["density"], minlength=len(edges))
    keep = counts > 0
    centres = (0.5 * (edges[:-1] + edges[1:]))
    centres = np.append(centres, edges[-1] + 0.5 * h)[keep]
    return r, s["density"], centres, sums[keep] / counts[keep]


def analyse(sim, params) -> dict:
    t = sim.time_now()
    fields = sim.fields()
    r, rho, rb, rho_b = _binned(fields, params)
    exact = sedov_solution(rb, t, params.energy, rho0=1.0, gamma=params.gamma, geometry="cylindrical")
    rs = exact["shock_radius"]
    r_peak, rho_peak = peak_position(rb, rho_b)
    e0 = sim.initial_energy_total
    e1 = sim.energy_budget()["total"]
    out = {
        "error": l1_error(rb, rho_b, exact["rho"], 0.05 * rs, 1.2 * rs),
        "shock_radius": r_peak,
        "shock_radius_exact": rs,
        "shock_radius_rel_error": r_peak / rs - 1.0,
        "peak_density": rho_peak,
        "peak_density_exact": float((params.gamma + 1) / (params.gamma - 1)),
        "energy_drift": e1 / e0 - 1.0,
        "min_density": float(rho.min()),
    }
    add_closest_pairs(out, fields, params.size / params.resolution)
    return out


def checks(metrics, params):
    return [("shock radius within 2% of the similarity solution", abs(metrics["shock_radius_rel_error"]) <= 0.02,
             f"{100 * metrics['shock_radius_rel_error']:+.2f}%")]


def plot(sim, params, path):
    from wsph.io.plot import particles_and_rays_plot

    fields = sim.fields()
    s = fields["stress"]
    t = sim.time_now()
    r, rho, rb, rho_b = _binned(fields, params)
    rr = np.linspace(1e-6, params.size, 2000)
    solution = sedov_solution(rr, t, params.energy, rho0=1.0, gamma=params.gamma, geometry="cylindrical")
    particles_and_rays_plot(path, f"Sedov 2D planar, {sim.stress.count} stress particles, t = {t:.3g} us",
                            s["positions"], s["density"], [("stress particles", r, rho), ("binned mean", rb, rho_b)],
                            rr, solution["rho"], shock_radius=solution["shock_radius"],
                            density_post=float(np.max(solution["rho"])),
                            exact_label="exact (Sedov similarity solution, cylindrical)")


if __name__ == "__main__":
    from wsph.runner import main_script

    raise SystemExit(main_script())
