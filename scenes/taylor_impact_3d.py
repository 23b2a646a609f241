"""Taylor impact in 3D: the seed's Armco iron rod as a quarter cylinder on a rigid wall or a mirror.

Set-up: the rod of ``scenes/taylor_impact_rz.py`` (radius 0.38 cm, length 2.54 cm, Armco iron:
Mie-Grueneisen EOS, Johnson-Cook strength with the published constants, 221 m/s, viscosity C1
0.3, C2 0.25 compression-switched, hourglass control, to 60 us), in 3D planar geometry: the
quarter ``x, y >= 0`` of the cylinder between the mirror planes x = 0 and y = 0
(:class:`wsph.scene.ReflectingPlane`), its impact face on z = 0 and its axis along z. The
lattice conforms to the curved surface (:func:`wsph.lattice.quarter_cylinder_lattice`:
``--resolution N`` cells across the radius, h = 0.38 / N cm, the axial cells stretched so the
length is exact). Its free surface is stress-free with the meshless normals of 3D
(:class:`wsph.scene.FreeSurface`, plane stress).

* default: the rod on a rigid frictionless wall that only pushes (:class:`wsph.scene.RigidWall`,
  the Hugoniot contact against a body at rest with infinite impedance, with the keep-out that
  puts back any particle that reaches the wall);
* ``--wall``: on a frictionless mirror wall, the reflecting plane z = 0;
* ``--rods``: the seed's symmetric problem, two quarter rods meeting head-on at z = 0 (each at
  221 m/s), joined by the 3D contact condition (:class:`wsph.scene.Contact`,
  :func:`wsph.kernels.contact.contact_detect_3d`).

Measured at the end, as in the RZ scene: the final length (axial extent of the stress
particles), the contact-face radius (largest distance from the axis of the stress particles
that started on the impact face), the footprint radius (outermost stress particle within one
spacing of the wall, whatever it started as), the energy budget (kinetic, internal, plastic
work and, on the rigid wall, the energy the keep-out took, ``wall_absorbed``; the total change
is relative to the initial kinetic energy), the largest plastic strain, and how far behind the
wall any particle got. Against the experiment (1.98 / 0.685 cm) and against the RZ run at the
same spacing (``taylor_impact_rz --resolution N``, with ``--rigid-wall``, ``--wall`` or, for
``--rods``, neither; the same method flags), which the analysis runs unless
``--no-rz-reference``. With two rods the lengths and radii are the means over the rods.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from wsph.lattice import quarter_cylinder_lattice
from wsph.params import param
from wsph.scene import Body, Contact, FreeSurface, HourglassControl, ReflectingPlane, RigidWall, Scene
from wsph.scenes._taylor import ArmcoRod, armco_iron, viscosity
# the rod, the experiment, the study's columns and error: the RZ scene's
from wsph.scenes.taylor_impact_rz import (ERROR_LABEL, EXPERIMENT, LENGTH, RADIUS, SPEED,  # noqa: F401
                                          STUDY_COLUMNS)

DESCRIPTION = ("Taylor impact of an Armco iron rod in 3D (a quarter cylinder; rigid wall, --wall mirror, --rods): "
               "final length and face radius against the experiment and the RZ run")

#: acceptance against the RZ run at the same spacing (issue 18): length, face radius
RZ_TOLERANCE = {"length": 0.03, "radius": 0.06}
#: the largest speed left at the end (the elastic ringing; in the rod's frame on the rigid wall),
#: relative to the impact speed: the RZ run at 4 cells leaves 2.8% on the mirror, 2.0% on the wall
REST_TOLERANCE = 0.05
#: the memory estimate's probe: cells across the radius (wsph.memory)
PROBE_RESOLUTION = 2


@dataclass
class Params(ArmcoRod):
    """The Taylor impact of an Armco iron quarter rod in 3D (rigid wall, 4 cells across the radius)."""

    T_END: ClassVar[float] = 60.0  # us
    wall: bool = param(False, exclusive="wall",
                       help="the rod on a frictionless mirror wall (reflecting plane z = 0) instead of the rigid "
                            "wall that only pushes")
    rods: bool = param(False, exclusive="wall",
                       help="two quarter rods meeting head-on at z = 0 (each at --speed), joined by the 3D contact "
                            "condition, instead of one rod on the rigid wall")
    resolution: int = param(4, min=2, help="cells across the radius (default 4: h = 0.095 cm; 432 motion and 700 "
                                           "stress particles)")
    no_rz_reference: bool = param(False, help="skip the RZ run at the same spacing that the analysis compares with")


def _spacing(params) -> float:
    return RADIUS / params.resolution


def particle_counts(params) -> tuple[int, int]:
    """(motion, stress): N^2 n_z cells and (N + 1)^2 (n_z + 1) nodes per rod, n_z = round(L / h)."""
    n, n_z = params.resolution, max(int(round(LENGTH / _spacing(params))), 1)
    rods = 2 if params.rods else 1
    return rods * n * n * n_z, rods * (n + 1) ** 2 * (n_z + 1)


material = armco_iron


def build(params) -> Scene:
    solid = material(params)
    bodies = [Body("rod", quarter_cylinder_lattice(RADIUS, LENGTH, params.resolution), solid, density=solid.eos.rho0,
                   velocity=(0.0, 0.0, -params.speed))]
    conditions = [ReflectingPlane(axis=0, position=0.0), ReflectingPlane(axis=1, position=0.0)]
    if params.rods:
        lower = material(params)
        bodies.append(Body("rod (lower)", quarter_cylinder_lattice(RADIUS, LENGTH, params.resolution, direction=-1),
                           lower, density=lower.eos.rho0, velocity=(0.0, 0.0, params.speed)))
        conditions.append(Contact(bodies=(0, 1)))
    elif params.wall:
        conditions.append(ReflectingPlane(axis=2, position=0.0))
    else:
        conditions.append(RigidWall(axis=2, position=0.0, bodies=(0,)))
    conditions += [FreeSurface(b, plane_stress=not params.no_plane_stress) for b in range(len(bodies))]
    # room for the mushroomed face (about twice the radius) and a rebound
    z_lo = -1.5 * LENGTH if params.rods else -0.5 * LENGTH
    domain = ((-0.5 * RADIUS, -0.5 * RADIUS, z_lo), (4.0 * RADIUS, 4.0 * RADIUS, 1.5 * LENGTH))
    name = "taylor_impact_3d" + ("_wall" if params.wall else "_rods" if params.rods else "")
    return Scene(
        name=name, geometry="planar", bodies=bodies,
        boundary_conditions=conditions, t_end=params.end_time(),
        viscosity=viscosity(params), hourglass=HourglassControl(params.hourglass) if params.hourglass > 0 else None,
        cfl=params.cfl, domain=domain, support=params.support, support_stretch_limit=params.stretch_limit,
    )


def rod_shape(positions: np.ndarray, face: np.ndarray, spacing: float, up: bool = True) -> dict:
    """Length, face and footprint radius [cm] of a rod whose impact face started on z = 0 (3D
    positions (N, 3) of its stress particles; ``up``: the rod lies above its face); ``face``:
    indices of the stress particles that started on the impact face."""
    z = positions[:, 2]
    r = np.hypot(positions[:, 0], positions[:, 1])
    near = (z - z.min() <= spacing) if up else (z.max() - z <= spacing)
    return {"final_length": float(z.max() - z.min()), "contact_radius": float(r[face].max()),
            "footprint_radius": float(r[near].max())}


def rz_reference(params) -> dict:
    """The RZ run of the same rod at the same spacing, wall and method flags (final length,
    face radius, wall time)."""
    from wsph.runner import arguments
    from wsph.scenes import taylor_impact_rz as rz
    from wsph.simulation import Simulation

    wall = {"wall": True} if params.wall else {} if params.rods else {"rigid_wall": True}
    rz_args = arguments(rz, **params.method_values(), **wall, resolution=params.resolution, strength=params.strength,
                        yield_stress=params.yield_stress, speed=params.speed, t_end=getattr(params, "t_end", None))
    t0 = time.perf_counter()
    sim = Simulation(rz.build(rz_args), device=getattr(params, "device", None) or "cpu", cadence=50)
    sim.run()
    m = rz.analyse(sim, rz_args)
    rest = m["max_speed_over_impact"] if params.wall else m["max_relative_speed_over_impact"]
    return {"final_length": m["final_length"], "contact_radius": m["contact_radius"],
            "footprint_radius": m["footprint_radius"], "max_relative_speed_over_impact": rest,
            "steps": sim.step_count(),
            "wall_seconds": time.perf_counter() - t0}


def analyse(sim, params) -> dict:
    h = _spacing(params)
    f = sim.fields()
    y = f["stress"]["positions"]
    v = f["motion"]["velocity"]
    out = {"spacing": h, "resolution": params.resolution, "steps": sim.step_count(),
           "n_motion": sim.motion.count, "n_stress": sim.stress.count}
    shapes = []
    for b, body in enumerate(sim.scene.bodies):
        a, e = sim.stress.ranges[b]
        face = np.flatnonzero(np.abs(body.lattice.stress_positions[:, 2]) <= 1e-9 * h)
        shapes.append(rod_shape(y[a:e], face, h, up=(b == 0)))
    for key in shapes[0]:  # the mean over the rods
        out[key] = float(np.mean([shape[key] for shape in shapes]))
    out["final_length_rel_error"] = out["final_length"] / EXPERIMENT["length"] - 1.0
    out["contact_radius_rel_error"] = out["contact_radius"] / EXPERIMENT["radius"] - 1.0
    out["error"] = abs(out["final_length_rel_error"])
    e0, e = sim.initial_energy, sim.energy_budget()
    out["energy_kinetic_initial"] = e0["kinetic"]
    out["energy_kinetic"] = e["kinetic"]
    out["energy_internal"] = e["internal"]
    out["energy_plastic_work"] = e.get("plastic_work", 0.0)
    out["energy_wall_absorbed"] = e.get("wall_absorbed", 0.0)
    # what the run conserves: the particles' total plus what the keep-out took from them
    out["energy_total_rel_change"] = (e["total"] + out["energy_wall_absorbed"] - e0["total"]) / e0["kinetic"]
    out["max_plastic_strain"] = float(f["stress"]["plastic_strain"].max())
    # deepest behind the wall (z = 0) of any particle at the end [spacings] (0: none behind);
    # two rods: the deepest of either rod's particles past the other's impact end
    deepest = 0.0
    for b in range(len(sim.scene.bodies)):
        side = 1.0 if b == 0 else -1.0
        plane = 0.0
        if len(sim.scene.bodies) > 1:  # the other rod's face end
            a, e = sim.stress.ranges[1 - b]
            plane = y[a:e, 2].max() if b == 0 else y[a:e, 2].min()
        for group in ("stress", "motion"):
            a, e = (sim.stress if group == "stress" else sim.motion).ranges[b]
            deepest = max(deepest, float((side * (plane - f[group]["positions"][a:e, 2])).max()))
    out["behind_wall_spacings"] = float(deepest / h) + 0.0  # no -0
    mass = f["motion"]["mass"]
    rebound, relative = [], []
    for a, e in sim.motion.ranges:
        v_cm = np.sum(mass[a:e, None] * v[a:e], axis=0) / mass[a:e].sum()
        frame = v[a:e] - v_cm if not params.wall else v[a:e]  # a rod on a mirror cannot leave: at rest in the lab
        rebound.append(float(np.linalg.norm(v_cm) / params.speed))
        relative.append(float(np.linalg.norm(frame, axis=1).max() / params.speed))
    out["rebound_speed_over_impact"] = max(rebound)
    out["max_relative_speed_over_impact"] = max(relative)
    out["finite"] = bool(np.isfinite(y).all() and np.isfinite(v).all())
    if not params.no_rz_reference:
        ref = rz_reference(params)
        for key in ("final_length", "contact_radius", "footprint_radius", "max_relative_speed_over_impact", "steps",
                    "wall_seconds"):
            out[f"rz_{key}"] = ref[key]
        out["final_length_vs_rz"] = out["final_length"] / ref["final_length"] - 1.0
        out["contact_radius_vs_rz"] = out["contact_radius"] / ref["contact_radius"] - 1.0
    return out


def checks(metrics, params) -> list:
    out = [("finite", metrics["finite"], "no NaN or Inf"),
           ("energy", abs(metrics["energy_total_rel_change"]) < 0.02,
            f"total energy (+ wall_absorbed) change {100 * metrics['energy_total_rel_change']:+.2f}% of the initial "
            f"kinetic (< 2%)"),
           ("on the wall's side" if not params.rods else "no interpenetration", metrics["behind_wall_spacings"] <= 1e-3,
            f"deepest particle {metrics['behind_wall_spacings']:.2e} spacings behind the "
            f"{'other rod' if params.rods else 'wall'} (<= 1e-3)")]
    if getattr(params, "t_end", None) is None:  # the full run: the flow has stopped, what is left rings elastically
        rz_rest = metrics.get("rz_max_relative_speed_over_impact")
        out.append(("at rest" + ("" if params.wall else " in the rod's frame"),
                    metrics["max_relative_speed_over_impact"] < REST_TOLERANCE,
                    f"largest speed {100 * metrics['max_relative_speed_over_impact']:.2f}% of the impact speed "
                    f"(< {100 * REST_TOLERANCE:g}%" + (f"; RZ {100 * rz_rest:.2f}%)" if rz_rest is not None else ")")
                    + ("" if params.wall else f"; the rod moves off at "
                                            f"{100 * metrics['rebound_speed_over_impact']:.2f}%")))
    if "final_length_vs_rz" in metrics and getattr(params, "t_end", None) is None:
        out += [
            ("length vs RZ", abs(metrics["final_length_vs_rz"]) < RZ_TOLERANCE["length"],
             f"{metrics['final_length']:.4f} cm vs {metrics['rz_final_length']:.4f} "
             f"({100 * metrics['final_length_vs_rz']:+.2f}%, {100 * RZ_TOLERANCE['length']:g}% allowed)"),
            ("face radius vs RZ", abs(metrics["contact_radius_vs_rz"]) < RZ_TOLERANCE["radius"],
             f"{metrics['contact_radius']:.4f} cm vs {metrics['rz_contact_radius']:.4f} "
             f"({100 * metrics['contact_radius_vs_rz']:+.2f}%, {100 * RZ_TOLERANCE['radius']:g}% allowed)"),
        ]
    return out


def plot(sim, params, path):
    """The rod at the end in the r-z plane (every stress particle at its distance from the axis),
    coloured by plastic strain, with the experiment's length and face radius marked."""
    from wsph.io.plot import _pyplot

    plt = _pyplot()
    s = sim.fields()["stress"]
    y = s["positions"]
    r = np.hypot(y[:, 0], y[:, 1])
    a, e = sim.stress.ranges[0]
    m = rod_shape(y[a:e], np.flatnonzero(np.abs(sim.scene.bodies[0].lattice.stress_positions[:, 2]) <= 1e-9), 1.0)
    fig, ax = plt.subplots(figsize=(5.5, 7.0))
    sc = ax.scatter(r, y[:, 2], c=s["plastic_strain"], s=8, cmap="magma_r", edgecolors="none")
    ax.plot([0, RADIUS, RADIUS, 0], [0, 0, LENGTH, LENGTH], color="0.6", lw=0.8, label="initial rod")
    ax.axhline(EXPERIMENT["length"], color="tab:blue", ls="--", lw=1.0,
               label=f"experiment: length {EXPERIMENT['length']} cm")
    ax.plot([EXPERIMENT["radius"]] * 2, [0, 0.35], color="tab:green", lw=1.6,
            label=f"experiment: face radius {EXPERIMENT['radius']} cm")
    ax.axhline(0.0, color="k", lw=1.4, label="wall")
    ax.set_aspect("equal")
    ax.set_xlim(-0.05, 1.3 * max(float(r.max()), EXPERIMENT["radius"]))
    ax.set_xlabel("distance from the axis [cm]")
    ax.set_ylabel("z [cm]")
    ax.legend(fontsize=7, loc="center right")
    fig.colorbar(sc, ax=ax, label="equivalent plastic strain", shrink=0.7)
    kind = "mirror wall" if params.wall else "two rods" if params.rods else "rigid wall"
    ax.set_title(f"Taylor impact 3D ({kind}), {params.resolution} cells across the "
                 f"radius,\n{sim.stress.count} stress particles, t = {sim.time_now():.3g} us; length "
                 f"{m['final_length']:.3f} cm, face radius {m['contact_radius']:.3f} cm", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


if __name__ == "__main__":
    from wsph.runner import main_script

    raise SystemExit(main_script())
