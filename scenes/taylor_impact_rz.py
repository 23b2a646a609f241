"""Taylor impact in axisymmetric RZ: Armco iron cylinders, symmetric rod-on-rod or rod on a wall.

Set-up (the seed's, docs/method.md section 9): cylinders of radius R = 0.38 cm and length
L = 2.54 cm of Armco iron (``wsph.materials.MATERIALS["armco_iron"]``: Mie-Grueneisen EOS,
Johnson-Cook strength with the published constants), 221 m/s = 0.0221 cm/us each, lattice
spacing h = 0.076 cm (5 cells across the radius, 33 along the length: 165 motion and 204
stress particles per cylinder), viscosity C1 0.3, C2 0.25 (compression-switched, below),
hourglass control, to 60 us. Symmetry axis r = 0, free surfaces elsewhere.

* default: two cylinders meeting head-on at z = 0 (each at 221 m/s towards the other),
  joined by the Hugoniot contact condition (:class:`wsph.scene.Contact`);
* ``--wall``: one cylinder against a rigid frictionless wall at z = 0, a reflecting plane
  (mirror images): by symmetry the same problem while the face stays in compression. The
  mirror is a symmetry condition: it holds the face on the plane in tension too, where the
  contact lets the faces open (docs/taylor.md, "rod on rod against the wall");
* ``--rigid-wall``: the same cylinder against a rigid frictionless wall that only pushes
  (:class:`wsph.scene.RigidWall`, the Hugoniot contact against a body at rest with infinite
  impedance), an anvil: the like-for-like reference for the two rods.

The axial spacing is stretched slightly so the length is exactly L: the number of axial
cells is ``round(L / h)`` and the z coordinates and volumes are scaled by
``L / (round(L / h) h)`` (1.3% at the seed resolution, where L/h = 33.4).

Strength (``--strength``): ``johnson-cook`` (default; A 175 MPa, B 380 MPa, n 0.32, C 0.060,
m 0.55, T_melt 1811 K: Johnson & Cook 1983, Table 1) or ``perfect``: von Mises perfect
plasticity with ``--yield-stress`` (default 0.0075 Mbar = 750 MPa, within the 0.007-0.01 Mbar
range quoted in docs/method.md section 9; it is about the Johnson-Cook flow stress at the strains of 0.3-0.5 and
the strain rates of 1e4-1e5 /s that the impact face sees).

Viscosity (``--viscosity``): ``switched`` (default): the seed's tensor viscosity (C1, C2 as
above) scaled by the fraction of the compression that changes the volume
(:class:`wsph.scene.SwitchedTensorViscosity`): the full viscosity in a shock, none on the
nearly isochoric plastic flow of the mushroom, where the seed's form adds ``rho h C1 c_L |eps|``
to the flow stress (an O(h) error that held the face radius at 0.57 cm; docs/taylor.md, "Contact and
the Taylor impact"); ``--switch-floor``, ``--surface-floor`` keep a fraction of it inside and
on free-surface particles. ``tensor``: the seed's form.

Free surfaces are in plane stress (:attr:`wsph.scene.FreeSurface.plane_stress`;
``--no-plane-stress`` for the projection alone).

Measured at the end: the final length of each cylinder (axial extent of its stress
particles), the contact-face radius (largest radius of the stress particles that started on
the impact face), the footprint radius (outermost stress particle within one spacing of the
impact end, whatever it started as), the energy budget (kinetic, internal, plastic work;
total against the initial kinetic energy), the largest remaining speed, and each rod's
rebound (centre-of-mass) speed with the largest speed relative to it. Reference: experiment (as quoted by
the seed paper) final length about 1.98 cm, contact radius about 0.685 cm; the seed got 1.88
and 0.60.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from wsph.params import UsageError, param
from wsph.scene import Scene
from wsph.scenes._taylor import (ARMCO_SPEED, ArmcoRod, armco_iron, check_cells, cylinder_lattice, impact_faces,
                                 plot_rods, rest_checks, rod_metrics, rod_scene, viscosity)

__all__ = ["cylinder_lattice", "viscosity"]  # shared with scenes/taylor_copper_rz.py (wsph.scenes._taylor)

DESCRIPTION = ("Taylor impact of Armco iron cylinders in RZ (rod on rod, --wall mirror, --rigid-wall anvil): "
               "final length and face radius")

RADIUS = 0.38  # cm
LENGTH = 2.54  # cm
SPEED = ARMCO_SPEED  # cm/us (221 m/s)
EXPERIMENT = {"length": 1.98, "radius": 0.685}  # cm, as quoted by the seed paper
SEED_RESULT = {"length": 1.88, "radius": 0.60}
#: metrics that ``wsph study`` prints beside the error (the error is the length's, against the
#: experiment: it measures the model and the discretisation together, so its "order" is not a
#: convergence order; the columns show how the rod itself converges)
STUDY_COLUMNS = ("final_length", "contact_radius")
#: what the headline error of ``wsph study`` is
ERROR_LABEL = "|final length / experiment - 1|"
#: the memory estimate's probe: cells across the radius (wsph.memory)
PROBE_RESOLUTION = 3


@dataclass
class Params(ArmcoRod):
    """The Taylor impact of Armco iron rods in RZ (the seed's problem by default)."""

    T_END: ClassVar[float] = 60.0  # us
    wall: bool = param(False, exclusive="wall",
                       help="one cylinder on a rigid frictionless wall (reflecting plane) instead of two cylinders")
    rigid_wall: bool = param(False, exclusive="wall",
                             help="one cylinder on a rigid frictionless wall that only pushes (compressive-only "
                                  "contact with a body at rest), instead of two cylinders")
    spacing: float = param(0.076, gt=0.0, unit="cm", help="lattice spacing h")
    resolution: int | None = param(None, min=2,
                                   help="cells across the radius (sets --spacing to radius / N; the seed's is 5): "
                                        "what `wsph study taylor_impact_rz --resolutions 5 10 20` varies")
    radius: float = param(RADIUS, gt=0.0, unit="cm", help="cylinder radius")
    length: float = param(LENGTH, gt=0.0, unit="cm", help="cylinder length")
    rate_coefficient: float | None = param(None, ge=0.0, help="Johnson-Cook C (default: the published 0.060; 0 "
                                                              "switches the rate term off, for studies)")
    taylor_quinney: float | None = param(None, ge=0.0, le=1.0,
                                         help="fraction of plastic work that heats (default 0.9; 0 switches "
                                              "thermal softening off)")
    gap: float = param(0.0, ge=0.0, unit="cm", help="initial gap between the two cylinders (two-body version only)")

    def check(self):
        """Conditions between fields: the lattice (check_cells), a gap only between two rods."""
        check_cells(self.radius, self.length, _spacing(self))
        if self.gap > 0 and (self.wall or self.rigid_wall):
            raise UsageError("--gap", "a gap needs two rods (not with --wall or --rigid-wall)")


def _spacing(params) -> float:
    """The spacing [cm] of ``params`` (``--resolution N`` sets it to radius / N)."""
    if getattr(params, "resolution", None) is not None:
        return params.radius / params.resolution
    return float(params.spacing)


def particle_counts(params) -> tuple[int, int]:
    """(motion, stress): n_r n_z cells and (n_r + 1)(n_z + 1) nodes per rod."""
    n_r, n_z = check_cells(params.radius, params.length, _spacing(params))
    rods = 1 if (params.wall or params.rigid_wall) else 2
    return rods * n_r * n_z, rods * (n_r + 1) * (n_z + 1)


material = armco_iron


def build(params) -> Scene:
    if getattr(params, "resolution", None) is not None:
        if params.resolution < 2:
            raise ValueError(f"resolution: {params.resolution} leaves fewer than 2 cells across the radius")
        params.spacing = params.radius / params.resolution
    rigid = bool(getattr(params, "rigid_wall", False))
    if params.wall and rigid:
        raise ValueError("wall: --wall (mirror plane) and --rigid-wall exclude each other")
    name = "taylor_impact_rz_wall" if params.wall else ("taylor_impact_rz_rigid_wall" if rigid else "taylor_impact_rz")
    return rod_scene(params, material, name, mirror=params.wall, rigid=rigid, gap=params.gap)


def _impact_faces(sim, params):
    """Per body: indices (into the packed stress set) of the stress particles that started on
    the impact face."""
    return impact_faces(sim, params.spacing)


def analyse(sim, params) -> dict:
    out = rod_metrics(sim, params.spacing, params.speed)
    out["final_length_rel_error"] = out["final_length"] / EXPERIMENT["length"] - 1.0
    out["contact_radius_rel_error"] = out["contact_radius"] / EXPERIMENT["radius"] - 1.0
    out["error"] = abs(out["final_length_rel_error"])
    return out


def checks(metrics, params) -> list:
    out = rest_checks(metrics, metrics["n_bodies"] > 1 or getattr(params, "rigid_wall", False))
    if params.strength == "johnson-cook" and abs(params.spacing - 0.076) < 1e-9 and abs(params.speed - SPEED) < 1e-12:
        out += [
            ("final length", abs(metrics["final_length_rel_error"]) < 0.03,
             f"{metrics['final_length']:.4f} cm vs {EXPERIMENT['length']} ({100 * metrics['final_length_rel_error']:+.1f}%, "
             f"3% allowed)"),
            ("contact radius", abs(metrics["contact_radius_rel_error"]) < 0.06,
             f"{metrics['contact_radius']:.4f} cm vs {EXPERIMENT['radius']} "
             f"({100 * metrics['contact_radius_rel_error']:+.1f}%, 6% allowed)"),
        ]
    return out


def plot(sim, params, path):
    kind = ("rod on a mirror wall" if params.wall else "rod on a rigid wall" if getattr(params, "rigid_wall", False)
            else "rod on rod")
    m = analyse(sim, params)
    return plot_rods(sim, path, f"Taylor impact, Armco iron, RZ ({kind}, {params.strength}, {params.speed * 1e4:.0f} m/s, "
                                f"h = {params.spacing:.3g} cm, {sim.stress.count} stress particles), "
                                f"t = {sim.time_now():.3g} us; final length {m['final_length']:.3f} cm, "
                                f"face radius {m['contact_radius']:.3f} cm",
                     radius=params.radius, reference=EXPERIMENT, reference_name="experiment")


if __name__ == "__main__":
    from wsph.runner import main_script

    raise SystemExit(main_script())
