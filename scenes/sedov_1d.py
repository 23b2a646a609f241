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

import numpy as np

from wsph.analytic import peak_position, sedov_solution, sorted_radial_profile
from wsph.lattice import line_lattice
from wsph.params import Int, Real, UsageError
from wsph.scene import Body, FixedVelocity, IdealGas, ScalarViscosity, Scene

DESCRIPTION = "Sedov-Taylor blast wave, 1D (planar, cylindrical or spherical), against the similarity solution"

#: what the headline error of ``wsph study`` is (the study plot's y axis)
ERROR_LABEL = '|shock radius / exact - 1|\n(peak pressure position)'

def add_arguments(parser):
    parser.add_argument("--spacing", type=Real(gt=0.0), default=0.2, help="particle spacing [cm] (default 0.2)")
    parser.add_argument("--radius", type=Real(gt=0.0), default=150.0, help="outer radius [cm]")
    parser.add_argument("--geometry", default="spherical", choices=("planar", "cylindrical", "spherical"),
                        help="planar | cylindrical | spherical (default spherical)")
    parser.add_argument("--gamma", type=Real(gt=1.0), default=1.4, help="ratio of specific heats")
    parser.add_argument("--hot-radius", type=Real(gt=0.0), default=5.0, help="radius of the energetic core [cm]")
    parser.add_argument("--hot-energy", type=Real(gt=0.0), default=1.0e4, help="core specific energy [Mbar cc/g]")
    parser.add_argument("--background-energy", type=Real(ge=0.0), default=0.01, help="[Mbar cc/g]")
    parser.add_argument("--c1", type=Real(ge=0.0), default=1.0, help="linear viscosity coefficient")
    parser.add_argument("--c2", type=Real(ge=0.0), default=2.0, help="quadratic viscosity coefficient")
    # the total-energy drift is first order in dt (about -1.7% at 0.5, -0.9% at 0.25)
    parser.add_argument("--cfl", type=Real(gt=0.0, le=1.0), default=0.25, help="Courant number")
    parser.add_argument("--resolution", type=Int(min=3), default=None,
                        help="number of stress particles (overrides --spacing; used by 'wsph study')")
    parser.set_defaults(scene_t_end=50.0)


def check(args):
    """Conditions between flags: at least 3 particles, the hot core inside the sphere."""
    if n_stress(args) < 3:
        raise UsageError("--spacing", f"{args.spacing:g} cm leaves {n_stress(args)} particles on "
                                      f"[0, {args.radius:g}] cm (need >= 3: spacing <= radius / 2)")
    if not args.hot_radius < args.radius:
        raise UsageError("--hot-radius", f"{args.hot_radius:g} cm is not inside the radius {args.radius:g} cm")


def particle_counts(args) -> tuple[int, int]:
    return n_stress(args) - 1, n_stress(args)


def n_stress(args) -> int:
    if args.resolution is not None:
        return int(args.resolution)
    return int(round(args.radius / args.spacing)) + 1


def hot_energy_profile(lattice, args) -> np.ndarray:
    """Specific energy per stress particle: ``hot_energy`` inside ``hot_radius``, background outside.

    The particle whose dual cell straddles the hot radius gets the volume-weighted mix, so
    the deposited energy is exactly ``hot_energy * rho0 * V(hot_radius)``.
    """
    from wsph.lattice import radial_volume

    r = lattice.stress_positions[:, 0]
    h = lattice.spacing
    lo = np.maximum(r - 0.5 * h, 0.0)
    hi = np.minimum(r + 0.5 * h, args.radius)
    inside = np.clip(np.minimum(hi, args.hot_radius) - lo, 0.0, None)
    frac = radial_volume(lo, lo + inside, args.geometry) / radial_volume(lo, hi, args.geometry)
    return args.background_energy + frac * (args.hot_energy - args.background_energy)


def build(args) -> Scene:
    lattice = line_lattice(args.radius, n_stress(args), args.geometry)
    energy = hot_energy_profile(lattice, args)
    gas = Body("gas", lattice, IdealGas(args.gamma), density=1.0, energy=energy)
    return Scene(
        name="sedov_1d", geometry=args.geometry, bodies=[gas],
        t_end=args.t_end if args.t_end is not None else args.scene_t_end,
        boundary_conditions=[FixedVelocity(0, "stress", [0, -1], (0.0, 0.0, 0.0), "x")],
        viscosity=ScalarViscosity(args.c1, args.c2), cfl=args.cfl,
    )


def blast_energy(sim, args) -> float:
    s = sim.stress
    mass = s.mass.numpy()
    # the initial specific energies are recomputed from the scene (the run has changed them)
    e0 = sim.scene.bodies[0].energy
    return float(np.sum(mass * (np.asarray(e0) - args.background_energy)))


def _profile(sim):
    return sorted_radial_profile(sim.fields()["stress"])


def analyse(sim, args) -> dict:
    r, rho, p = _profile(sim)
    t = sim.time_now()
    energy = blast_energy(sim, args)
    exact = sedov_solution(r, t, energy, rho0=1.0, gamma=args.gamma, geometry=args.geometry)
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


def checks(metrics, args):
    if args.geometry != "spherical" or args.gamma != 1.4:
        return []
    return [
        ("shock (peak pressure) within 1% of the exact radius", abs(metrics["shock_radius_relative_error"]) <= 0.01,
         f"{metrics['shock_radius']:.2f} cm vs {metrics['shock_radius_exact']:.2f} cm "
         f"({100 * metrics['shock_radius_relative_error']:+.2f}%)"),
        ("peak pressure >= 0.50 Mbar", metrics["peak_pressure"] >= 0.5, f"{metrics['peak_pressure']:.4f} Mbar"),
        ("total energy conserved within 1%", abs(metrics["energy_drift_relative"]) <= 0.01,
         f"{100 * metrics['energy_drift_relative']:+.3f}%"),
    ]


def plot(sim, args, path):
    from wsph.io.plot import radial_profiles_plot

    r, rho, p = _profile(sim)
    t = sim.time_now()
    rr = np.linspace(0.0, args.radius, 3000)
    exact = sedov_solution(rr, t, blast_energy(sim, args), gamma=args.gamma, geometry=args.geometry)
    rs = exact["shock_radius"]
    radial_profiles_plot(path, f"Sedov-Taylor blast, 1D {args.geometry}, gamma {args.gamma:.3g}, {len(r)} stress "
                               f"particles, t = {t:.3g} us", r, rho, p, rr, exact,
                         "exact (Sedov similarity solution)", f"exact shock {rs:.3g} cm", min(args.radius, 1.4 * rs),
                         pressure_first=True)

if __name__ == "__main__":
    import sys

    from wsph.runner import main

    sys.exit(main(sys.modules[__name__]))
