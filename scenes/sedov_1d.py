"""Sedov-Taylor blast wave in 1D (spherical by default).

Seed set-up (docs/method.md section 9): ideal gas gamma 1.4, rho0 = 1 g/cc, uniform spacing
0.2 cm out to 150 cm (751 stress particles on the nodes, 750 motion particles at the cell
centres; the seed quotes 752/750), specific energy 1e4 Mbar cc/g for r < 5 cm and 0.01
outside, scalar viscosity C1 = 1, C2 = 2, centre and outer surface held at rest, run to
50 us. The exact solution is the similarity solution carrying the blast energy
``E = sum m_s (e_s - e_background)`` (the warm background lowers the density jump below
the strong-shock value 6).

Reported: shock radius (peak pressure, parabola-refined) against the exact radius, peak
pressure, total energy drift over the run.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from wsph.analytic import peak_position, sedov_solution, sorted_radial_profile
from wsph.lattice import line_lattice
from wsph.params import Params as BaseParams
from wsph.params import UsageError, param
from wsph.scene import Body, FixedVelocity, IdealGas, ScalarViscosity, Scene
from wsph.scenes import _fields as fields

DESCRIPTION = "Sedov-Taylor blast wave, 1D (planar, cylindrical or spherical), against the similarity solution"

#: what the headline error of ``wsph study`` is (the study plot's y axis)
ERROR_LABEL = '|shock radius / exact - 1|\n(peak pressure position)'


@dataclass
class Params(BaseParams):
    """The seed's 1D Sedov blast (spherical, hot/background energy 1e4/1e-2 by default)."""

    T_END: ClassVar[float] = 50.0  # us
    spacing: float = param(0.2, gt=0.0, unit="cm", help="particle spacing")
    radius: float = param(150.0, gt=0.0, unit="cm", help="outer radius")
    geometry: str = fields.geometry_1d("spherical")
    gamma: float = fields.gamma(1.4)
    hot_radius: float = param(5.0, gt=0.0, unit="cm", help="radius of the energetic core")
    hot_energy: float = param(1.0e4, gt=0.0, unit="Mbar cc/g", help="core specific energy")
    background_energy: float = param(0.01, ge=0.0, unit="Mbar cc/g", help="background specific energy")
    c1: float = fields.c1(1.0)
    c2: float = fields.c2(2.0)
    # the total-energy drift is first order in dt (about -1.7% at 0.5, -0.9% at 0.25)
    cfl: float = fields.cfl(0.25)
    resolution: int | None = param(None, min=3,
                                   help="number of stress particles (overrides --spacing; used by 'wsph study')")

    def check(self):
        """Conditions between fields: at least 3 particles, the hot core inside the sphere."""
        if n_stress(self) < 3:
            raise UsageError("--spacing", f"{self.spacing:g} cm leaves {n_stress(self)} particles on "
                                          f"[0, {self.radius:g}] cm (need >= 3: spacing <= radius / 2)")
        if not self.hot_radius < self.radius:
            raise UsageError("--hot-radius", f"{self.hot_radius:g} cm is not inside the radius {self.radius:g} cm")


def particle_counts(params) -> tuple[int, int]:
    return n_stress(params) - 1, n_stress(params)


def n_stress(params) -> int:
    if params.resolution is not None:
        return int(params.resolution)
    return int(round(params.radius / params.spacing)) + 1


def hot_energy_profile(lattice, params) -> np.ndarray:
    """Specific energy per stress particle: ``hot_energy`` inside ``hot_radius``, background outside.

    The particle whose dual cell straddles the hot radius gets the volume-weighted mix, so
    the deposited energy is exactly ``hot_energy * rho0 * V(hot_radius)``.
    """
    from wsph.lattice import radial_volume

    r = lattice.stress_positions[:, 0]
    h = lattice.spacing
    lo = np.maximum(r - 0.5 * h, 0.0)
    hi = np.minimum(r + 0.5 * h, params.radius)
    inside = np.clip(np.minimum(hi, params.hot_radius) - lo, 0.0, None)
    frac = radial_volume(lo, lo + inside, params.geometry) / radial_volume(lo, hi, params.geometry)
    return params.background_energy + frac * (params.hot_energy - params.background_energy)


def build(params) -> Scene:
    lattice = line_lattice(params.radius, n_stress(params), params.geometry)
    energy = hot_energy_profile(lattice, params)
    gas = Body("gas", lattice, IdealGas(params.gamma), density=1.0, energy=energy)
    return Scene(
        name="sedov_1d", geometry=params.geometry, bodies=[gas],
        t_end=params.end_time(),
        boundary_conditions=[FixedVelocity(0, "stress", [0, -1], (0.0, 0.0, 0.0), "x")],
        viscosity=ScalarViscosity(params.c1, params.c2), cfl=params.cfl,
    )


def blast_energy(sim, params) -> float:
    s = sim.stress
    mass = s.mass.numpy()
    # the initial specific energies are recomputed from the scene (the run has changed them)
    e0 = sim.scene.bodies[0].energy
    return float(np.sum(mass * (np.asarray(e0) - params.background_energy)))


def _profile(sim):
    return sorted_radial_profile(sim.fields()["stress"])


def analyse(sim, params) -> dict:
    r, rho, p = _profile(sim)
    t = sim.time_now()
    energy = blast_energy(sim, params)
    exact = sedov_solution(r, t, energy, rho0=1.0, gamma=params.gamma, geometry=params.geometry)
    r_peak, p_peak = peak_position(r, p)
    e_final = sim.energy_budget()["total"]
    e_initial = sim.initial_energy_total
    return {
        "error": abs(r_peak / exact["shock_radius"] - 1.0),
        "shock_radius": r_peak,
        "shock_radius_exact": exact["shock_radius"],
        "shock_radius_relative_error": r_peak / exact["shock_radius"] - 1.0,
        "peak_pressure": p_peak,
        "peak_density": float(rho.max()),
        "blast_energy": energy,
        "energy_drift_relative": (e_final - e_initial) / e_initial,
    }


def checks(metrics, params):
    if params.geometry != "spherical" or params.gamma != 1.4:
        return []
    return [
        ("shock (peak pressure) within 1% of the exact radius", abs(metrics["shock_radius_relative_error"]) <= 0.01,
         f"{metrics['shock_radius']:.2f} cm vs {metrics['shock_radius_exact']:.2f} cm "
         f"({100 * metrics['shock_radius_relative_error']:+.2f}%)"),
        ("peak pressure >= 0.50 Mbar", metrics["peak_pressure"] >= 0.5, f"{metrics['peak_pressure']:.4f} Mbar"),
        ("total energy conserved within 1%", abs(metrics["energy_drift_relative"]) <= 0.01,
         f"{100 * metrics['energy_drift_relative']:+.3f}%"),
    ]


def plot(sim, params, path):
    from wsph.io.plot import radial_profiles_plot

    r, rho, p = _profile(sim)
    t = sim.time_now()
    rr = np.linspace(0.0, params.radius, 3000)
    exact = sedov_solution(rr, t, blast_energy(sim, params), gamma=params.gamma, geometry=params.geometry)
    rs = exact["shock_radius"]
    radial_profiles_plot(path, f"Sedov-Taylor blast, 1D {params.geometry}, gamma {params.gamma:.3g}, {len(r)} stress "
                               f"particles, t = {t:.3g} us", r, rho, p, rr, exact,
                         "exact (Sedov similarity solution)", f"exact shock {rs:.3g} cm", min(params.radius, 1.4 * rs),
                         pressure_first=True)

if __name__ == "__main__":
    from wsph.runner import main_script

    raise SystemExit(main_script())
