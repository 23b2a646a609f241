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
other supports (20.8-22.1 us, and to 38 us), lands the 8-cell bar at 2.158 cm / 0.718 cm,
and carries the 16-cell bar on the mirror wall (``--wall``) to 80 us (2.152 cm / 0.717 cm).

Printed at the end: final length, face radius (largest radius of the particles that started
on the face), foot radius (outermost particle within one spacing of the impact end), the
largest equivalent plastic strain and the one on the axis at the face, and the energy
budget (kinetic, internal, plastic work; total against the initial kinetic energy).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from wsph.materials import MATERIALS, Solid
from wsph.params import param
from wsph.scene import Scene
from wsph.scenes._taylor import (TaylorMethod, check_cells, impact_faces, plot_rods, rest_checks,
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


@dataclass
class Params(TaylorMethod):
    """The copper-bar Taylor benchmark in RZ (rigid wall, 8 cells across the radius by default)."""

    T_END: ClassVar[float] = T_END
    wall: bool = param(False, exclusive="variant",
                       help="a mirror plane (reflecting plane) instead of the rigid wall that only pushes")
    rods: bool = param(False, exclusive="variant", help="two bars meeting head-on, each at --speed, joined by contact")
    resolution: int | None = param(None, min=2, help=f"cells across the radius (spacing = radius / N; default "
                                                     f"{DEFAULT_RESOLUTION})")
    spacing: float | None = param(None, gt=0.0, unit="cm", help="lattice spacing h (overrides --resolution)")
    radius: float = param(RADIUS, gt=0.0, unit="cm", help="bar radius")
    length: float = param(LENGTH, gt=0.0, unit="cm", help="bar length")
    speed: float = param(SPEED, gt=0.0, le=1.0, unit="cm/us",
                         help="impact speed (each bar with --rods; default 0.0227 = 227 m/s)")

    def check(self):
        """The lattice: at least 2 cells each way, the radius a whole number of spacings."""
        check_cells(self.radius, self.length, _spacing(self))


def _spacing(params) -> float:
    """The spacing [cm] of ``params``: ``--spacing``, else radius / ``--resolution``."""
    if params.spacing is not None:
        return float(params.spacing)
    return params.radius / (DEFAULT_RESOLUTION if params.resolution is None else int(params.resolution))


def particle_counts(params) -> tuple[int, int]:
    """(motion, stress): n_r n_z cells and (n_r + 1)(n_z + 1) nodes per bar."""
    n_r, n_z = check_cells(params.radius, params.length, _spacing(params))
    bars = 2 if params.rods else 1
    return bars * n_r * n_z, bars * (n_r + 1) * (n_z + 1)


def material(params) -> Solid:
    return MATERIALS["copper_taylor_benchmark"]()


def build(params) -> Scene:
    if params.spacing is None:
        n = DEFAULT_RESOLUTION if params.resolution is None else int(params.resolution)
        if n < 2:
            raise ValueError(f"resolution: {n} leaves fewer than 2 cells across the radius")
        params.spacing = params.radius / n
    if params.wall and params.rods:
        raise ValueError("wall: --wall (mirror plane) and --rods (two bars) exclude each other")
    rigid = not (params.wall or params.rods)
    name = "taylor_copper_rz" + ("_wall" if params.wall else ("_rods" if params.rods else ""))
    return rod_scene(params, material, name, mirror=params.wall, rigid=rigid, rod_names=("bar", "bar (lower)"))


def analyse(sim, params) -> dict:
    out = rod_metrics(sim, params.spacing, params.speed)
    s = sim.fields()["stress"]
    y, eps = s["positions"], s["plastic_strain"]
    face = impact_faces(sim, params.spacing)[0]
    on_axis = face[np.argmin(y[face, 0])]
    out["plastic_strain_face_axis"] = float(eps[on_axis])
    out["max_plastic_strain_at"] = [float(v) for v in y[int(np.argmax(eps)), :2]]
    out["final_length_rel_error"] = out["final_length"] / REFERENCE["length"] - 1.0
    out["footprint_radius_rel_error"] = out["footprint_radius"] / REFERENCE["radius"] - 1.0
    out["error"] = abs(out["final_length_rel_error"])
    out["t_reached"] = float(sim.time_now())
    return out


def checks(metrics, params) -> list:
    out = rest_checks(metrics, not params.wall, energy_tolerance=0.005)
    out += [
        ("reached the end", metrics["t_reached"] >= sim_end(params) * (1 - 1e-9),
         f"t = {metrics['t_reached']:.4g} us of {sim_end(params):.4g}"),
        ("final length", abs(metrics["final_length_rel_error"]) < 0.015,
         f"{metrics['final_length']:.4f} cm vs {REFERENCE['length']} "
         f"({100 * metrics['final_length_rel_error']:+.2f}%, 1.5% allowed; published {PUBLISHED['length']})"),
        ("foot radius", abs(metrics["footprint_radius_rel_error"]) < 0.03,
         f"{metrics['footprint_radius']:.4f} cm vs {REFERENCE['radius']} "
         f"({100 * metrics['footprint_radius_rel_error']:+.2f}%, 3% allowed; published {PUBLISHED['radius']})"),
    ]
    return out


def sim_end(params) -> float:
    return float(params.end_time())


def plot(sim, params, path):
    kind = "mirror wall" if params.wall else ("two bars" if params.rods else "rigid wall")
    m = analyse(sim, params)
    return plot_rods(sim, path, f"copper Taylor bar RZ ({kind}, {params.speed * 1e4:.0f} m/s, h = {params.spacing:.4g} cm, "
                                f"{sim.stress.count} stress particles), t = {sim.time_now():.3g} us; final length "
                                f"{m['final_length']:.3f} cm, foot radius {m['footprint_radius']:.3f} cm, largest "
                                f"plastic strain {m['max_plastic_strain']:.2f}",
                     radius=params.radius, reference=REFERENCE, reference_name="published FE/meshfree")


if __name__ == "__main__":
    from wsph.runner import main_script

    raise SystemExit(main_script())
