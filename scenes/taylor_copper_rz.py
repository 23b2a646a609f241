"""The copper-bar Taylor benchmark in axisymmetric RZ: a copper rod onto a rigid wall at 227 m/s.

The classic large-strain benchmark (Kamoulakos 1990, NAFEMS "A simple benchmark for
impact", recomputed by many finite-element and meshfree codes): a copper bar of length
L = 3.24 cm and radius R = 0.32 cm hits a rigid frictionless wall at 227 m/s = 0.0227 cm/us;
80 us later it has stopped. Material (``wsph.materials.MATERIALS["copper_taylor_benchmark"]``,
entered as the benchmark gives it): rho0 8.93 g/cc, E 117 GPa, nu 0.35, a linear bulk
response (``p = K eta``, K = 130 GPa), von Mises plasticity with linear isotropic hardening,
yield stress 0.4 GPa and tangent modulus 0.1 GPa (plastic modulus H = E E_t/(E - E_t)),
no rate or thermal terms. Published results: final length about 2.14-2.17 cm, foot radius
about 0.70-0.71 cm, largest equivalent plastic strain about 2.9-3.0 at the axis of the face.

Variants:

* default: the rigid wall that only pushes (:class:`wsph.scene.RigidWall`);
* ``--wall``: a mirror plane (:class:`wsph.scene.ReflectingPlane`), the same problem while the
  face stays in compression;
* ``--rods``: two bars meeting head-on, each at 227 m/s (:class:`wsph.scene.Contact`).

``--resolution N`` sets the spacing to R / N (N cells across the radius; default 8) so that
``wsph study taylor_copper_rz --resolutions 4 8 16`` runs a ladder. The method flags
(viscosity, hourglass, CFL, plane stress) are those of ``taylor_impact_rz``
(``scenes/_taylor.py``); ``--support stretch`` selects the neighbour support that follows the
principal stretches (:mod:`wsph.kernels.support`), which carries the 16-cell bar past the
time-step collapse of the isotropic support at 20.6 us on the mirror wall (to 38.6 us, where
the particles at the stagnation point on the axis of the face stack up: docs/taylor_copper.md);
``--support metric`` also takes the MLS weights in the deformed metric and lets the free
surface follow, which carries the 16-cell bar on the rigid wall past the collapses of the
other supports (20.8-22.1 us) and lands the 8-cell bar at 2.158 cm / 0.722 cm.

Printed at the end: final length, face radius (largest radius of the particles that started
on the face), foot radius (outermost particle within one spacing of the impact end), the
largest equivalent plastic strain and the one on the axis at the face, and the energy
budget (kinetic, internal, plastic work; total against the initial kinetic energy).
"""

from __future__ import annotations

import numpy as np

from wsph.materials import MATERIALS, Solid
from wsph.params import Int, Real
from wsph.scene import Scene
from wsph.scenes._taylor import (add_method_arguments, check_cells, impact_faces, plot_rods, rest_checks,
                                 rod_metrics, rod_scene)

DESCRIPTION = ("copper-bar Taylor benchmark in RZ (227 m/s on a rigid wall; --wall mirror, --rods two bars): "
               "final length, foot radius, plastic strain")

RADIUS = 0.32  # cm
LENGTH = 3.24  # cm
SPEED = 0.0227  # cm/us (227 m/s)
T_END = 80.0  # us
DEFAULT_RESOLUTION = 8  # cells across the radius
#: the published finite-element and meshfree range (final length, foot radius [cm]; plastic strain)
PUBLISHED = {"length": (2.14, 2.17), "radius": (0.70, 0.71), "plastic_strain": (2.9, 3.0)}
#: the targets of the convergence study (centre of the published range)
REFERENCE = {"length": 2.15, "radius": 0.705}
STUDY_COLUMNS = ("final_length", "footprint_radius", "max_plastic_strain", "energy_total_rel_change")
#: what the headline error of ``wsph study`` is
ERROR_LABEL = "|final length / 2.15 cm - 1|"
#: the memory estimate's probe: cells across the radius (wsph.memory)
PROBE_RESOLUTION = 3


def add_arguments(parser):
    variant = parser.add_mutually_exclusive_group()
    variant.add_argument("--wall", action="store_true",
                         help="a mirror plane (reflecting plane) instead of the rigid wall that only pushes")
    variant.add_argument("--rods", action="store_true",
                         help="two bars meeting head-on, each at --speed, joined by contact")
    parser.add_argument("--resolution", type=Int(min=2), default=None,
                        help=f"cells across the radius (spacing = radius / N; default {DEFAULT_RESOLUTION})")
    parser.add_argument("--spacing", type=Real(gt=0.0), default=None,
                        help="lattice spacing h [cm] (overrides --resolution)")
    parser.add_argument("--radius", type=Real(gt=0.0), default=RADIUS, help="bar radius [cm]")
    parser.add_argument("--length", type=Real(gt=0.0), default=LENGTH, help="bar length [cm]")
    parser.add_argument("--speed", type=Real(gt=0.0, le=1.0), default=SPEED,
                        help="impact speed [cm/us] (each bar with --rods; default 0.0227 = 227 m/s)")
    add_method_arguments(parser)
    parser.set_defaults(scene_t_end=T_END)


def _spacing(args) -> float:
    """The spacing [cm] of ``args``: ``--spacing``, else radius / ``--resolution``."""
    if args.spacing is not None:
        return float(args.spacing)
    return args.radius / (DEFAULT_RESOLUTION if args.resolution is None else int(args.resolution))


def check(args):
    """The lattice: at least 2 cells each way, the radius a whole number of spacings."""
    check_cells(args.radius, args.length, _spacing(args))


def particle_counts(args) -> tuple[int, int]:
    """(motion, stress): n_r n_z cells and (n_r + 1)(n_z + 1) nodes per bar."""
    n_r, n_z = check_cells(args.radius, args.length, _spacing(args))
    bars = 2 if args.rods else 1
    return bars * n_r * n_z, bars * (n_r + 1) * (n_z + 1)


def material(args) -> Solid:
    return MATERIALS["copper_taylor_benchmark"]()


def build(args) -> Scene:
    if args.spacing is None:
        n = DEFAULT_RESOLUTION if args.resolution is None else int(args.resolution)
        if n < 2:
            raise ValueError(f"resolution: {n} leaves fewer than 2 cells across the radius")
        args.spacing = args.radius / n
    if args.wall and args.rods:
        raise ValueError("wall: --wall (mirror plane) and --rods (two bars) exclude each other")
    rigid = not (args.wall or args.rods)
    name = "taylor_copper_rz" + ("_wall" if args.wall else ("_rods" if args.rods else ""))
    return rod_scene(args, material, name, mirror=args.wall, rigid=rigid, rod_names=("bar", "bar (lower)"))


def analyse(sim, args) -> dict:
    out = rod_metrics(sim, args.spacing, args.speed)
    s = sim.fields()["stress"]
    y, eps = s["positions"], s["plastic_strain"]
    face = impact_faces(sim, args.spacing)[0]
    on_axis = face[np.argmin(y[face, 0])]
    out["plastic_strain_face_axis"] = float(eps[on_axis])
    out["max_plastic_strain_at"] = [float(v) for v in y[int(np.argmax(eps)), :2]]
    out["final_length_rel_error"] = out["final_length"] / REFERENCE["length"] - 1.0
    out["footprint_radius_rel_error"] = out["footprint_radius"] / REFERENCE["radius"] - 1.0
    out["error"] = abs(out["final_length_rel_error"])
    out["t_reached"] = float(sim.time_now())
    return out


def checks(metrics, args) -> list:
    out = rest_checks(metrics, not args.wall, energy_tolerance=0.005)
    out += [
        ("reached the end", metrics["t_reached"] >= sim_end(args) * (1 - 1e-9),
         f"t = {metrics['t_reached']:.4g} us of {sim_end(args):.4g}"),
        ("final length", abs(metrics["final_length_rel_error"]) < 0.015,
         f"{metrics['final_length']:.4f} cm vs {REFERENCE['length']} "
         f"({100 * metrics['final_length_rel_error']:+.2f}%, 1.5% allowed; published {PUBLISHED['length']})"),
        ("foot radius", abs(metrics["footprint_radius_rel_error"]) < 0.03,
         f"{metrics['footprint_radius']:.4f} cm vs {REFERENCE['radius']} "
         f"({100 * metrics['footprint_radius_rel_error']:+.2f}%, 3% allowed; published {PUBLISHED['radius']})"),
    ]
    return out


def sim_end(args) -> float:
    return float(args.t_end if args.t_end is not None else args.scene_t_end)


def plot(sim, args, path):
    kind = "mirror wall" if args.wall else ("two bars" if args.rods else "rigid wall")
    m = analyse(sim, args)
    return plot_rods(sim, path, f"copper Taylor bar RZ ({kind}, {args.speed * 1e4:.0f} m/s, h = {args.spacing:.4g} cm, "
                                f"{sim.stress.count} stress particles), t = {sim.time_now():.3g} us; final length "
                                f"{m['final_length']:.3f} cm, foot radius {m['footprint_radius']:.3f} cm, largest "
                                f"plastic strain {m['max_plastic_strain']:.2f}",
                     radius=args.radius, reference=REFERENCE, reference_name="published FE/meshfree")


if __name__ == "__main__":
    import sys

    from wsph.runner import main

    sys.exit(main(sys.modules[__name__]))
