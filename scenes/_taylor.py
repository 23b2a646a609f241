"""What the Taylor-impact scenes share: the RZ cylinder, the flags, the set-up of rod on rod,
mirror wall or rigid wall, the measurements at the end, the checks of rest and the plot.

Used by ``scenes/taylor_impact_rz.py`` (Armco iron, the seed's problem) and
``scenes/taylor_copper_rz.py`` (the copper-bar benchmark). Units: cm, g, us.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np

from wsph.lattice import grid_lattice
from wsph.materials import MATERIALS, ElasticPerfectlyPlastic, Solid
from wsph.params import Params as BaseParams
from wsph.params import UsageError, param
from wsph.scene import (Body, FreeSurface, HourglassControl, ReflectingPlane, RigidWall, Scene,
                        SwitchedTensorViscosity, SymmetryAxis, TensorViscosity)
from wsph.scenes import _fields as fields


@dataclass
class TaylorMethod(BaseParams):
    """The parameters of the method that both Taylor scenes take (viscosity, hourglass, CFL,
    support, surfaces); each scene's ``Params`` adds its rod and wall."""

    c1: float = fields.c1(0.3)
    c2: float = fields.c2(0.25)
    viscosity: str = param("switched", choices=("tensor", "switched", "switched-linear"),
                           help="switched (default): the tensor viscosity with both terms scaled by the compression "
                                "switch (the fraction of the compression that changes the volume: 1 in a shock, 0 "
                                "in isochoric plastic flow); tensor: the seed's tensor viscosity on every compressed "
                                "principal direction; switched-linear: the linear term only switched")
    switch_floor: float = param(0.0, ge=0.0, le=1.0,
                                help="switched viscosity: the fraction kept in isochoric flow (0: none, 1: the "
                                     "tensor viscosity)")
    surface_floor: float | None = param(None, ge=0.0, le=1.0,
                                        help="switched viscosity: the floor on free-surface particles "
                                             "(default: --switch-floor)")
    hourglass: float = fields.hourglass()
    cfl: float = fields.cfl(0.5)
    support: str = param("isotropic", choices=("isotropic", "stretch", "metric"),
                         help="stress particles' neighbour support: isotropic (a circle of 2 spacings), stretch "
                              "(also the deformed reference circle, which follows the principal stretches) or "
                              "metric (that support, with the MLS weights taken in the deformed metric)")
    stretch_limit: float = param(4.0, ge=1.0, help="--support stretch: the longest semi-axis of the ellipse, in "
                                                   "support radii")
    no_plane_stress: bool = param(False, help="surface particles take their pressure from the continuity density "
                                              "(the projection alone removes the normal stress) instead of being "
                                              "in plane stress")

    def method_values(self) -> dict:
        """``{field: value}`` of the method fields alone (to give another Taylor scene the same method)."""
        return {f.name: getattr(self, f.name) for f in TaylorMethod.declared()}


#: the Armco iron rod of the seed's Taylor test: impact speed [cm/us] (221 m/s)
ARMCO_SPEED = 0.0221


@dataclass
class ArmcoRod(TaylorMethod):
    """The Armco iron rod (RZ and 3D scenes): its strength model and impact speed."""

    strength: str = param("johnson-cook", choices=("johnson-cook", "perfect"),
                          help="strength model (default johnson-cook, published Armco constants)")
    yield_stress: float = param(0.0075, gt=0.0, unit="Mbar", help="von Mises yield stress for --strength perfect")
    speed: float = param(ARMCO_SPEED, gt=0.0, le=1.0, unit="cm/us",
                         help="impact speed of each rod (default 0.0221 = 221 m/s)")


def armco_iron(params) -> Solid:
    """A fresh Armco iron of ``params.strength`` (Johnson-Cook with the published constants, or
    perfect plasticity at ``params.yield_stress``); ``rate_coefficient`` / ``taylor_quinney``,
    where ``params`` has them and they are set, replace the Johnson-Cook C and heating fraction."""
    iron = MATERIALS["armco_iron"]()
    if getattr(params, "rate_coefficient", None) is not None:
        iron.strength.C = float(params.rate_coefficient)
    if getattr(params, "taylor_quinney", None) is not None:
        iron.strength.taylor_quinney = float(params.taylor_quinney)
    if params.strength == "perfect":
        iron = Solid(copy.deepcopy(iron.eos), ElasticPerfectlyPlastic(iron.shear_modulus, params.yield_stress),
                     name="Armco iron (perfect plasticity)", source=iron.source)
    return iron


def check_cells(radius: float, length: float, h: float) -> tuple[int, int]:
    """Cells (across the radius, along the length) of a rod of ``radius`` x ``length`` [cm] at
    spacing ``h`` [cm]; a :class:`UsageError` naming ``--spacing`` unless there are at least 2
    each way and the radius is a whole number of spacings."""
    n_r, n_z = int(round(radius / h)), int(round(length / h))
    if n_r < 2 or n_z < 2:
        raise UsageError("--spacing", f"{h:g} cm leaves fewer than 2 cells across the radius {radius:g} cm "
                                      f"or the length {length:g} cm")
    if abs(n_r * h - radius) > 1e-6 * radius:
        raise UsageError("--spacing", f"the radius {radius:g} cm is not a whole number of spacings {h:g} cm "
                                      f"(use --resolution N for h = radius / N)")
    return n_r, n_z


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


def viscosity(params):
    """The artificial viscosity of ``--viscosity`` with ``--c1``, ``--c2``."""
    kind = getattr(params, "viscosity", "tensor")
    if kind == "tensor":
        return TensorViscosity(params.c1, params.c2)
    return SwitchedTensorViscosity(params.c1, params.c2, switch_linear=True, switch_quadratic=(kind == "switched"),
                                   floor=float(getattr(params, "switch_floor", 0.0)),
                                   surface_floor=getattr(params, "surface_floor", None))


def rod_scene(params, make_material, name: str, *, mirror: bool, rigid: bool, rod_names=("cylinder", "cylinder (lower)"),
              gap: float = 0.0) -> Scene:
    """One rod (``params.radius``, ``params.length``, spacing ``params.spacing``) moving down at
    ``params.speed`` onto z = 0: a mirror plane (``mirror``), a rigid wall that only pushes
    (``rigid``), or (neither) a second rod moving up at the same speed, joined by contact.
    ``make_material(params)`` gives a fresh material per rod."""
    if mirror and rigid:
        raise ValueError("wall: the mirror plane and the rigid wall exclude each other")
    h = float(params.spacing)
    solid = make_material(params)
    rho0 = solid.eos.rho0
    bodies, conditions = [], [SymmetryAxis()]
    top, _ = cylinder_lattice(params.radius, params.length, h, 0.5 * gap, +1)
    bodies.append(Body(rod_names[0], top, solid, density=rho0, velocity=(0.0, -params.speed, 0.0)))
    single = mirror or rigid
    if mirror:
        conditions.append(ReflectingPlane(axis=1, position=0.0))
    elif rigid:
        conditions.append(RigidWall(axis=1, position=0.0, bodies=(0,)))
    else:
        bottom, _ = cylinder_lattice(params.radius, params.length, h, -0.5 * gap, -1)
        bodies.append(Body(rod_names[1], bottom, make_material(params), density=rho0, velocity=(0.0, params.speed, 0.0)))
    plane_stress = not getattr(params, "no_plane_stress", False)
    conditions += [FreeSurface(b, plane_stress=plane_stress) for b in range(len(bodies))]
    if not single:
        from wsph.scene import Contact

        conditions.append(Contact(bodies=(0, 1)))
    # room for the mushroomed face (about twice the radius) and a rebound
    z_lo = 0.0 if single else -params.length - 0.5 * gap
    domain = ((-0.5 * params.radius, z_lo - 0.5 * params.length, -1.0),
              (4.0 * params.radius, params.length + 0.5 * gap + 0.5 * params.length, 1.0))
    return Scene(
        name=name, geometry="rz", bodies=bodies, boundary_conditions=conditions,
        t_end=params.end_time(),
        viscosity=viscosity(params),
        hourglass=HourglassControl(params.hourglass) if params.hourglass > 0 else None,
        cfl=params.cfl, domain=domain,
        support=getattr(params, "support", "isotropic"), support_stretch_limit=getattr(params, "stretch_limit", 4.0),
    )


def impact_faces(sim, spacing: float):
    """Per body: indices (into the packed stress set) of the stress particles that started on
    the impact face (body 0 faces down, body 1 up)."""
    out = []
    for b, body in enumerate(sim.scene.bodies):
        start, _ = sim.stress.ranges[b]
        z = body.lattice.stress_positions[:, 1]
        face_z = z.min() if (b == 0) else z.max()
        out.append(start + np.flatnonzero(np.abs(z - face_z) <= 1e-6 * spacing))
    return out


def rod_metrics(sim, spacing: float, speed: float) -> dict:
    """Shape, energy budget and rest of the rods at the end of a run.

    ``final_length``: axial extent of each rod's stress particles (mean over rods);
    ``contact_radius``: largest radius of the stress particles that started on the impact face;
    ``footprint_radius``: outermost stress particle within one spacing of the impact end
    (whatever it started as); energies [Mbar cc per radian]; speeds over the impact speed."""
    s = sim.fields()
    y = s["stress"]["positions"]
    v = s["motion"]["velocity"]
    out = {"spacing": float(spacing), "n_bodies": len(sim.scene.bodies)}
    lengths, radii, footprints = [], [], []
    faces = impact_faces(sim, spacing)
    for b, face in enumerate(faces):
        a, e = sim.stress.ranges[b]
        z = y[a:e, 1]
        lengths.append(float(z.max() - z.min()))
        radii.append(float(y[face, 0].max()))
        # the footprint: outermost stress particle within one spacing of the body's impact end
        # (whatever particle it started as: side material that rolls onto the face counts)
        z_face = z.min() if b == 0 else z.max()
        near = np.abs(z - z_face) <= spacing
        footprints.append(float(y[a:e, 0][near].max()))
    out["final_length"] = float(np.mean(lengths))
    out["contact_radius"] = float(np.mean(radii))
    out["footprint_radius"] = float(np.mean(footprints))
    if len(lengths) > 1:
        out["final_length_lower"] = lengths[1]
        out["contact_radius_lower"] = radii[1]
        # the two faces: closest approach of the face particles (> 0: separated)
        out["face_gap"] = float(y[faces[0], 1].min() - y[faces[1], 1].max())
    energy0 = sim.initial_energy
    energy = sim.energy_budget()
    out["energy_kinetic_initial"] = energy0["kinetic"]
    out["energy_kinetic"] = energy["kinetic"]
    out["energy_internal"] = energy["internal"]
    out["energy_plastic_work"] = energy.get("plastic_work", 0.0)
    out["energy_total_rel_change"] = (energy["total"] - energy0["total"]) / energy0["kinetic"]
    speed_now = np.linalg.norm(v, axis=1)
    out["max_speed_over_impact"] = float(speed_now.max() / speed)
    # a rod that has separated from the other one moves off as a whole (the rebound): the
    # flow has stopped when the speed relative to the body's centre of mass is small
    mass = s["motion"]["mass"]
    rebound, relative = [], []
    for a, e in sim.motion.ranges:
        v_cm = np.sum(mass[a:e, None] * v[a:e], axis=0) / mass[a:e].sum()
        rebound.append(float(np.linalg.norm(v_cm)))
        relative.append(float(np.linalg.norm(v[a:e] - v_cm, axis=1).max()))
    out["rebound_speed_over_impact"] = max(rebound) / speed
    out["max_relative_speed_over_impact"] = max(relative) / speed
    out["max_plastic_strain"] = float(s["stress"]["plastic_strain"].max())
    out["finite"] = bool(np.isfinite(y).all() and np.isfinite(v).all())
    return out


def rest_checks(metrics, separated: bool, energy_tolerance: float = 0.02) -> list:
    """Finite, at rest, energy accounted. Rods that may have separated (two rods, or a rod on a
    wall that lets go) move off as wholes after the impact (the elastic rebound, physics): the
    flow has stopped when each rod is at rest in its own centre-of-mass frame. A rod held by a
    mirror wall cannot leave and must come to rest in the lab frame."""
    out = [("finite", metrics["finite"], "no NaN or Inf")]
    if separated:
        out.append(("at rest in each rod's own frame", metrics["max_relative_speed_over_impact"] < 0.02,
                    f"largest speed relative to its rod's centre of mass "
                    f"{100 * metrics['max_relative_speed_over_impact']:.2f}% of the impact speed (< 2%); each rod "
                    f"moves off as a whole at {100 * metrics['rebound_speed_over_impact']:.2f}%"))
    else:
        out.append(("near rest", metrics["max_speed_over_impact"] < 0.02,
                    f"largest speed {100 * metrics['max_speed_over_impact']:.2f}% of the impact speed (< 2%)"))
    out.append(("energy", abs(metrics["energy_total_rel_change"]) < energy_tolerance,
                f"total energy change {100 * metrics['energy_total_rel_change']:+.2f}% of the initial kinetic "
                f"(< {100 * energy_tolerance:g}%)"))
    return out


def plot_rods(sim, path, title: str, radius: float, reference: dict | None = None,
              reference_name: str = "experiment"):
    """The rods at the end, mirrored about the axis (r < 0 drawn too, as the rods look), coloured
    by equivalent plastic strain, over their initial outlines; the reference final length and
    face radius (``reference = {"length": cm, "radius": cm}``) marked from each rod's face;
    beside it, a zoom on the impact faces."""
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
        if reference is not None:
            for z_face, direction in faces:  # the reference, measured from each rod's face
                z_end = z_face + direction * reference["length"]
                ax.plot([-1.3 * radius, 1.3 * radius], [z_end, z_end], color="tab:blue", lw=1.2, ls="--",
                        label=f"{reference_name}: final length {reference['length']:g} cm" if direction > 0 else None)
                zr = [z_face, z_face + direction * 0.35]
                for sign in (1.0, -1.0):
                    ax.plot([sign * reference["radius"]] * 2, zr, color="tab:green", lw=1.6,
                            label=(f"{reference_name}: face radius {reference['radius']:g} cm"
                                   if (direction > 0 and sign > 0) else None))
        ax.axvline(0.0, color="0.75", lw=0.6, ls=":")
        ax.set_aspect("equal")
        ax.set_xlabel("r [cm] (mirrored about the axis r = 0)")
        ax.set_ylabel("z [cm]")
        ax.grid(alpha=0.25)
    zs = [f for f, _ in faces]
    z_mid = 0.5 * (min(zs) + max(zs))
    r_ref = reference["radius"] if reference is not None else 0.0
    half = 1.15 * max(r_ref, y[:, 0].max())
    axes[1].set_xlim(-half, half)
    if len(faces) > 1:  # two rods: the zoom centred on the faces
        axes[1].set_ylim(z_mid - 0.75, z_mid + 0.75)
    else:  # one rod on a wall: the wall drawn, the zoom above it
        for ax in axes:
            ax.axhline(0.0, color="k", lw=1.4, label="wall" if ax is axes[0] else None)
        axes[1].set_ylim(zs[0] - 0.15, zs[0] + 1.05)
    axes[0].set_xlim(-2.2 * radius, 2.2 * radius)
    axes[0].set_title("whole rods", fontsize=10)
    axes[1].set_title("the impact face", fontsize=10)
    fig.colorbar(sc, ax=axes[1], label="equivalent plastic strain", shrink=0.85)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
