"""Taylor impact in axisymmetric RZ: Armco iron cylinders, symmetric rod-on-rod or rod on a wall.

Set-up (the seed's, METHOD.md section 9): cylinders of radius R = 0.38 cm and length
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
  contact lets the faces open (README, "rod on rod against the wall");
* ``--rigid-wall``: the same cylinder against a rigid frictionless wall that only pushes
  (:class:`wsph.scene.RigidWall`, the Hugoniot contact against a body at rest with infinite
  impedance), an anvil: the like-for-like reference for the two rods.

The axial spacing is stretched slightly so the length is exactly L: the number of axial
cells is ``round(L / h)`` and the z coordinates and volumes are scaled by
``L / (round(L / h) h)`` (1.3% at the seed resolution, where L/h = 33.4).

Strength (``--strength``): ``johnson-cook`` (default; A 175 MPa, B 380 MPa, n 0.32, C 0.060,
m 0.55, T_melt 1811 K: Johnson & Cook 1983, Table 1) or ``perfect``: von Mises perfect
plasticity with ``--yield-stress`` (default 0.0075 Mbar = 750 MPa, within the 0.007-0.01 Mbar
range METHOD.md quotes; it is about the Johnson-Cook flow stress at the strains of 0.3-0.5 and
the strain rates of 1e4-1e5 /s that the impact face sees).

Viscosity (``--viscosity``): ``switched`` (default): the seed's tensor viscosity (C1, C2 as
above) scaled by the fraction of the compression that changes the volume
(:class:`wsph.scene.SwitchedTensorViscosity`): the full viscosity in a shock, none on the
nearly isochoric plastic flow of the mushroom, where the seed's form adds ``rho h C1 c_L |eps|``
to the flow stress (an O(h) error that held the face radius at 0.57 cm; README, "Contact and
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

import copy

import numpy as np

from wsph.lattice import grid_lattice
from wsph.materials import MATERIALS, ElasticPerfectlyPlastic, Solid
from wsph.params import Int, Real, UsageError
from wsph.scene import (Body, FreeSurface, HourglassControl, ReflectingPlane, RigidWall, Scene,
                        SwitchedTensorViscosity, SymmetryAxis, TensorViscosity)

DESCRIPTION = ("Taylor impact of Armco iron cylinders in RZ (rod on rod, --wall mirror, --rigid-wall anvil): "
               "final length and face radius")

RADIUS = 0.38  # cm
LENGTH = 2.54  # cm
SPEED = 0.0221  # cm/us (221 m/s)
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


def add_arguments(parser):
    wall = parser.add_mutually_exclusive_group()
    wall.add_argument("--wall", action="store_true",
                      help="one cylinder on a rigid frictionless wall (reflecting plane) instead of two cylinders")
    wall.add_argument("--rigid-wall", action="store_true",
                        help="one cylinder on a rigid frictionless wall that only pushes (compressive-only contact "
                             "with a body at rest), instead of two cylinders")
    parser.add_argument("--strength", choices=("johnson-cook", "perfect"), default="johnson-cook",
                        help="strength model (default johnson-cook, published Armco constants)")
    parser.add_argument("--yield-stress", type=Real(gt=0.0), default=0.0075,
                        help="von Mises yield stress [Mbar] for --strength perfect (default 0.0075)")
    parser.add_argument("--spacing", type=Real(gt=0.0), default=0.076, help="lattice spacing h [cm] (default 0.076)")
    parser.add_argument("--resolution", type=Int(min=2), default=None,
                        help="cells across the radius (sets --spacing to radius / N; the seed's is 5): "
                             "what `wsph study taylor_impact_rz --resolutions 5 10 20` varies")
    parser.add_argument("--radius", type=Real(gt=0.0), default=RADIUS, help="cylinder radius [cm]")
    parser.add_argument("--length", type=Real(gt=0.0), default=LENGTH, help="cylinder length [cm]")
    parser.add_argument("--speed", type=Real(gt=0.0, le=1.0), default=SPEED,
                        help="impact speed of each cylinder [cm/us] (default 0.0221 = 221 m/s)")
    parser.add_argument("--c1", type=Real(ge=0.0), default=0.3, help="linear viscosity coefficient")
    parser.add_argument("--c2", type=Real(ge=0.0), default=0.25, help="quadratic viscosity coefficient")
    parser.add_argument("--viscosity", choices=("tensor", "switched", "switched-linear"), default="switched",
                        help="switched (default): the tensor viscosity with both terms scaled by the compression "
                             "switch (the fraction of the compression that changes the volume: 1 in a shock, 0 in "
                             "isochoric plastic flow); tensor: the seed's tensor viscosity on every compressed "
                             "principal direction; switched-linear: the linear term only switched")
    parser.add_argument("--switch-floor", type=Real(ge=0.0, le=1.0), default=0.0,
                        help="switched viscosity: the fraction kept in isochoric flow (0: none, 1: the tensor viscosity)")
    parser.add_argument("--surface-floor", type=Real(ge=0.0, le=1.0), default=None,
                        help="switched viscosity: the floor on free-surface particles (default: --switch-floor)")
    parser.add_argument("--hourglass", type=Real(ge=0.0), default=0.1, help="hourglass coefficient (0: off)")
    parser.add_argument("--cfl", type=Real(gt=0.0, le=1.0), default=0.5, help="Courant number")
    parser.add_argument("--rate-coefficient", type=Real(ge=0.0), default=None,
                        help="Johnson-Cook C (default: the published 0.060; 0 switches the rate term off, for studies)")
    parser.add_argument("--taylor-quinney", type=Real(ge=0.0, le=1.0), default=None,
                        help="fraction of plastic work that heats (default 0.9; 0 switches thermal softening off)")
    parser.add_argument("--no-plane-stress", action="store_true",
                        help="surface particles take their pressure from the continuity density (the projection "
                             "alone removes the normal stress) instead of being in plane stress")
    parser.add_argument("--gap", type=Real(ge=0.0), default=0.0,
                        help="initial gap between the two cylinders [cm] (two-body version only)")
    parser.set_defaults(scene_t_end=60.0)


def _cells(args) -> tuple[int, int, float]:
    """(cells across the radius, cells along the length, spacing [cm]) of ``args``."""
    h = args.radius / args.resolution if getattr(args, "resolution", None) is not None else float(args.spacing)
    return int(round(args.radius / h)), int(round(args.length / h)), h


def check(args):
    """Conditions between flags: at least 2 cells each way, the radius a whole number of
    spacings, a gap only between two rods."""
    n_r, n_z, h = _cells(args)
    if n_r < 2 or n_z < 2:
        raise UsageError("--spacing", f"{h:g} cm leaves fewer than 2 cells across the radius {args.radius:g} cm "
                                      f"or the length {args.length:g} cm")
    if abs(n_r * h - args.radius) > 1e-6 * args.radius:
        raise UsageError("--spacing", f"the radius {args.radius:g} cm is not a whole number of spacings {h:g} cm "
                                      f"(use --resolution N for h = radius / N)")
    if args.gap > 0 and (args.wall or args.rigid_wall):
        raise UsageError("--gap", "a gap needs two rods (not with --wall or --rigid-wall)")


def particle_counts(args) -> tuple[int, int]:
    """(motion, stress): n_r n_z cells and (n_r + 1)(n_z + 1) nodes per rod."""
    n_r, n_z, _ = _cells(args)
    rods = 1 if (args.wall or args.rigid_wall) else 2
    return rods * n_r * n_z, rods * (n_r + 1) * (n_z + 1)


def material(args) -> Solid:
    iron = MATERIALS["armco_iron"]()
    if getattr(args, "rate_coefficient", None) is not None:
        iron.strength.C = float(args.rate_coefficient)
    if getattr(args, "taylor_quinney", None) is not None:
        iron.strength.taylor_quinney = float(args.taylor_quinney)
    if args.strength == "perfect":
        iron = Solid(copy.deepcopy(iron.eos), ElasticPerfectlyPlastic(iron.shear_modulus, args.yield_stress),
                     name="Armco iron (perfect plasticity)", source=iron.source)
    return iron


def cylinder_lattice(radius: float, length: float, spacing: float, z0: float, direction: int):
    """RZ lattice of a cylinder ``r <= radius``, ``z`` from ``z0`` to ``z0 + direction * length``.

    Returns ``(lattice, face)``: ``face`` indexes the stress particles on the impact face
    ``z = z0``. The lattice is built on the cell grid ``round(radius/h) x round(length/h)``
    and stretched along z so the length is exact (volumes scale with it in RZ).
    """
    n_r = int(round(radius / spacing))
    n_z = int(round(length / spacing))
    if n_r < 2 or n_z < 2:
        raise ValueError(f"spacing: {spacing} cm leaves fewer than 2 cells across the radius or length")
    if abs(n_r * spacing - radius) > 1e-6 * radius:
        raise ValueError(f"spacing: the radius {radius} cm is not a whole number of spacings {spacing} cm")
    lat = grid_lattice([0.0, 0.0], [n_r * spacing, n_z * spacing], spacing, "rz")
    stretch = length / (n_z * spacing)
    for pos in (lat.stress_positions, lat.motion_positions):
        pos[:, 1] *= stretch
    lat.stress_volume = lat.stress_volume * stretch
    lat.motion_volume = lat.motion_volume * stretch
    face = np.flatnonzero(np.abs(lat.stress_positions[:, 1]) <= 1e-9 * spacing)
    if direction < 0:  # mirror the cylinder below z0; loops must stay counter-clockwise
        for pos in (lat.stress_positions, lat.motion_positions):
            pos[:, 1] *= -1.0
        lat.boundary_loops = [loop[::-1].copy() for loop in lat.boundary_loops]
    for pos in (lat.stress_positions, lat.motion_positions):
        pos[:, 1] += z0
    return lat, face


def viscosity(args):
    """The artificial viscosity of ``--viscosity`` with ``--c1``, ``--c2``."""
    kind = getattr(args, "viscosity", "tensor")
    if kind == "tensor":
        return TensorViscosity(args.c1, args.c2)
    return SwitchedTensorViscosity(args.c1, args.c2, switch_linear=True, switch_quadratic=(kind == "switched"),
                                   floor=float(getattr(args, "switch_floor", 0.0)),
                                   surface_floor=getattr(args, "surface_floor", None))


def build(args) -> Scene:
    if getattr(args, "resolution", None) is not None:
        if args.resolution < 2:
            raise ValueError(f"resolution: {args.resolution} leaves fewer than 2 cells across the radius")
        args.spacing = args.radius / args.resolution
    h = float(args.spacing)
    iron = material(args)
    rho0 = iron.eos.rho0
    bodies, conditions = [], [SymmetryAxis()]
    top, face_top = cylinder_lattice(args.radius, args.length, h, 0.5 * args.gap, +1)
    bodies.append(Body("cylinder", top, iron, density=rho0, velocity=(0.0, -args.speed, 0.0)))
    rigid = bool(getattr(args, "rigid_wall", False))
    if args.wall and rigid:
        raise ValueError("wall: --wall (mirror plane) and --rigid-wall exclude each other")
    single = args.wall or rigid
    if args.wall:
        conditions.append(ReflectingPlane(axis=1, position=0.0))
    elif rigid:
        conditions.append(RigidWall(axis=1, position=0.0, bodies=(0,)))
    else:
        bottom, _ = cylinder_lattice(args.radius, args.length, h, -0.5 * args.gap, -1)
        bodies.append(Body("cylinder (lower)", bottom, material(args), density=rho0,
                           velocity=(0.0, args.speed, 0.0)))
    plane_stress = not getattr(args, "no_plane_stress", False)
    conditions += [FreeSurface(b, plane_stress=plane_stress) for b in range(len(bodies))]
    if not single:
        from wsph.scene import Contact

        conditions.append(Contact(bodies=(0, 1)))
    # room for the mushroomed face (about twice the radius) and a rebound
    z_lo = 0.0 if single else -args.length - 0.5 * args.gap
    domain = ((-0.5 * args.radius, z_lo - 0.5 * args.length, -1.0),
              (4.0 * args.radius, args.length + 0.5 * args.gap + 0.5 * args.length, 1.0))
    return Scene(
        name="taylor_impact_rz_wall" if args.wall else ("taylor_impact_rz_rigid_wall" if rigid else "taylor_impact_rz"),
        geometry="rz", bodies=bodies, boundary_conditions=conditions,
        t_end=args.t_end if args.t_end is not None else args.scene_t_end,
        viscosity=viscosity(args),
        hourglass=HourglassControl(args.hourglass) if args.hourglass > 0 else None,
        cfl=args.cfl, domain=domain,
    )


def _impact_faces(sim, args):
    """Per body: indices (into the packed stress set) of the stress particles that started on
    the impact face."""
    out = []
    for b, body in enumerate(sim.scene.bodies):
        start, _ = sim.stress.ranges[b]
        z = body.lattice.stress_positions[:, 1]
        face_z = z.min() if (b == 0) else z.max()
        out.append(start + np.flatnonzero(np.abs(z - face_z) <= 1e-6 * args.spacing))
    return out


def analyse(sim, args) -> dict:
    s = sim.fields()
    y = s["stress"]["positions"]
    v = s["motion"]["velocity"]
    out = {"spacing": float(args.spacing), "n_bodies": len(sim.scene.bodies)}
    lengths, radii, footprints = [], [], []
    for b, face in enumerate(_impact_faces(sim, args)):
        a, e = sim.stress.ranges[b]
        z = y[a:e, 1]
        lengths.append(float(z.max() - z.min()))
        radii.append(float(y[face, 0].max()))
        # the footprint: outermost stress particle within one spacing of the body's impact end
        # (whatever particle it started as: side material that rolls onto the face counts)
        z_face = z.min() if b == 0 else z.max()
        near = np.abs(z - z_face) <= args.spacing
        footprints.append(float(y[a:e, 0][near].max()))
    out["final_length"] = float(np.mean(lengths))
    out["contact_radius"] = float(np.mean(radii))
    out["footprint_radius"] = float(np.mean(footprints))
    if len(lengths) > 1:
        out["final_length_lower"] = lengths[1]
        out["contact_radius_lower"] = radii[1]
        # the two faces: closest approach of the face particles (> 0: separated)
        out["face_gap"] = float(y[_impact_faces(sim, args)[0], 1].min() - y[_impact_faces(sim, args)[1], 1].max())
    out["final_length_rel_error"] = out["final_length"] / EXPERIMENT["length"] - 1.0
    out["contact_radius_rel_error"] = out["contact_radius"] / EXPERIMENT["radius"] - 1.0
    energy0 = sim.initial_energy
    energy = sim.energy_budget()
    out["energy_kinetic_initial"] = energy0["kinetic"]
    out["energy_kinetic"] = energy["kinetic"]
    out["energy_internal"] = energy["internal"]
    out["energy_plastic_work"] = energy.get("plastic_work", 0.0)
    out["energy_total_rel_change"] = (energy["total"] - energy0["total"]) / energy0["kinetic"]
    speed = np.linalg.norm(v, axis=1)
    out["max_speed_over_impact"] = float(speed.max() / args.speed)
    # a rod that has separated from the other one moves off as a whole (the rebound): the
    # flow has stopped when the speed relative to the body's centre of mass is small
    mass = s["motion"]["mass"]
    rebound, relative = [], []
    for a, e in sim.motion.ranges:
        v_cm = np.sum(mass[a:e, None] * v[a:e], axis=0) / mass[a:e].sum()
        rebound.append(float(np.linalg.norm(v_cm)))
        relative.append(float(np.linalg.norm(v[a:e] - v_cm, axis=1).max()))
    out["rebound_speed_over_impact"] = max(rebound) / args.speed
    out["max_relative_speed_over_impact"] = max(relative) / args.speed
    out["max_plastic_strain"] = float(s["stress"]["plastic_strain"].max())
    out["finite"] = bool(np.isfinite(y).all() and np.isfinite(v).all())
    out["error"] = abs(out["final_length_rel_error"])
    return out


def checks(metrics, args) -> list:
    out = [("finite", metrics["finite"], "no NaN or Inf")]
    if metrics["n_bodies"] > 1 or getattr(args, "rigid_wall", False):
        # rods that have separated move off as wholes (the elastic rebound, physics): the flow
        # has stopped when each rod is at rest in its own centre-of-mass frame
        out.append(("at rest in each rod's own frame", metrics["max_relative_speed_over_impact"] < 0.02,
                    f"largest speed relative to its rod's centre of mass "
                    f"{100 * metrics['max_relative_speed_over_impact']:.2f}% of the impact speed (< 2%); each rod "
                    f"moves off as a whole at {100 * metrics['rebound_speed_over_impact']:.2f}%"))
    else:  # --wall: the mirror plane holds the face, the rod comes to rest in the lab frame
        out.append(("near rest", metrics["max_speed_over_impact"] < 0.02,
                    f"largest speed {100 * metrics['max_speed_over_impact']:.2f}% of the impact speed (< 2%)"))
    out.append(("energy", abs(metrics["energy_total_rel_change"]) < 0.02,
                f"total energy change {100 * metrics['energy_total_rel_change']:+.2f}% of the initial kinetic (< 2%)"))
    if args.strength == "johnson-cook" and abs(args.spacing - 0.076) < 1e-9 and abs(args.speed - SPEED) < 1e-12:
        out += [
            ("final length", abs(metrics["final_length_rel_error"]) < 0.03,
             f"{metrics['final_length']:.4f} cm vs {EXPERIMENT['length']} ({100 * metrics['final_length_rel_error']:+.1f}%, "
             f"3% allowed)"),
            ("contact radius", abs(metrics["contact_radius_rel_error"]) < 0.06,
             f"{metrics['contact_radius']:.4f} cm vs {EXPERIMENT['radius']} "
             f"({100 * metrics['contact_radius_rel_error']:+.1f}%, 6% allowed)"),
        ]
    return out


def plot(sim, args, path):
    """The rods at the end, mirrored about the axis (r < 0 drawn too, as the rods look), coloured
    by plastic strain, over their initial outlines; the experimental final length and face
    radius marked on each rod; beside it, a zoom on the impact faces."""
    from wsph.io.plot import _pyplot

    plt = _pyplot()
    s = sim.fields()["stress"]
    y, strain = s["positions"], s["plastic_strain"]
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 6.2), gridspec_kw={"width_ratios": [1.0, 1.45]})
    faces = []
    for b, body in enumerate(sim.scene.bodies):
        a, e = sim.stress.ranges[b]
        z = y[a:e, 1]
        up = b == 0  # the upper rod's face is its lowest z, the lower rod's its highest
        faces.append((z.min() if up else z.max(), +1.0 if up else -1.0))
    vmax = max(float(strain.max()), 1e-6)
    for ax in axes:
        for b, body in enumerate(sim.scene.bodies):  # the initial outline
            y0 = body.lattice.stress_positions
            r0, z0, z1 = y0[:, 0].max(), y0[:, 1].min(), y0[:, 1].max()
            ax.plot([-r0, r0, r0, -r0, -r0], [z0, z0, z1, z1, z0], color="0.6", lw=0.8, ls="-",
                    label="initial rod" if b == 0 else None)
        for sign in (1.0, -1.0):
            sc = ax.scatter(sign * y[:, 0], y[:, 1], c=strain, s=7 if ax is axes[0] else 16, cmap="magma_r",
                            vmin=0.0, vmax=vmax, edgecolors="none", label="wsph stress particles" if sign > 0 else None)
        for z_face, direction in faces:  # the experiment, measured from each rod's face
            z_end = z_face + direction * EXPERIMENT["length"]
            ax.plot([-1.3 * args.radius, 1.3 * args.radius], [z_end, z_end], color="tab:blue", lw=1.2, ls="--",
                    label="experiment: final length 1.98 cm" if direction > 0 else None)
            zr = [z_face, z_face + direction * 0.35]
            for sign in (1.0, -1.0):
                ax.plot([sign * EXPERIMENT["radius"]] * 2, zr, color="tab:green", lw=1.6,
                        label="experiment: face radius 0.685 cm" if (direction > 0 and sign > 0) else None)
        ax.axvline(0.0, color="0.75", lw=0.6, ls=":")
        ax.set_aspect("equal")
        ax.set_xlabel("r [cm] (mirrored about the axis r = 0)")
        ax.set_ylabel("z [cm]")
        ax.grid(alpha=0.25)
    zs = [f for f, _ in faces]
    z_mid = 0.5 * (min(zs) + max(zs))
    axes[1].set_xlim(-1.15 * max(EXPERIMENT["radius"], y[:, 0].max()), 1.15 * max(EXPERIMENT["radius"], y[:, 0].max()))
    axes[1].set_ylim(z_mid - 0.75, z_mid + 0.75)
    axes[0].set_xlim(-2.2 * args.radius, 2.2 * args.radius)
    axes[0].set_title("whole rods", fontsize=10)
    axes[1].set_title("the impact face", fontsize=10)
    fig.colorbar(sc, ax=axes[1], label="equivalent plastic strain", shrink=0.85)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8, frameon=False)
    kind = ("rod on a mirror wall" if args.wall else "rod on a rigid wall" if getattr(args, "rigid_wall", False)
            else "rod on rod")
    metrics_text = ""
    try:
        m = analyse(sim, args)
        metrics_text = (f"; final length {m['final_length']:.3f} cm, face radius {m['contact_radius']:.3f} cm")
    except Exception:  # noqa: BLE001 - the picture without its numbers
        pass
    fig.suptitle(f"Taylor impact, Armco iron, RZ ({kind}, {args.strength}, {args.speed * 1e4:.0f} m/s, "
                 f"h = {args.spacing:.3g} cm, {sim.stress.count} stress particles), t = {sim.time_now():.3g} us"
                 f"{metrics_text}", fontsize=9)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


if __name__ == "__main__":
    import sys

    from wsph.runner import main

    sys.exit(main(sys.modules[__name__]))
