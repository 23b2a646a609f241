"""The field registry: every array the step reads or writes, by name, once.

A field is named ``"<set>.<attribute>"``: ``set`` is a particle set (``motion``, ``stress``),
``run`` (the clock and fault records), ``budget`` (the energy-budget arrays) or the stage that
owns the array (``lists``, ``fit``, ``contact``, ...); ``attribute`` is the Python attribute
that holds it. From this table come the particle sets' allocation (:mod:`wsph.state`), the
units of state files (:mod:`wsph.io.hdf5`), :meth:`wsph.simulation.Simulation.fields`, the
subsets of a distributed run (index-valued fields remapped) and the memory accounting of
``wsph bench`` / ``wsph device-check``; the step (:mod:`wsph.step`) checks the stages' declared
``reads`` / ``writes`` against it and derives from them which fields are carried.

Kinds:
    ``state``: evolves in the step and may be read before it is written (then it is carried
        from one step to the next: backed up, checkpointed);
    ``constant``: set when the run is built, never written by a stage;
    ``scratch``: meaningful only after a stage of the same step wrote it (a read with no
        earlier writer is an error);
    ``record``: host-side records the step sets and the host resets (fault, overflow).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import warp as wp


def _always(scene) -> bool:
    return True


def has_strength(scene) -> bool:
    """Some body's material has a strength model (the deviatoric fields exist)."""
    return any(getattr(b.material, "strength", None) is not None for b in scene.bodies)


def carries_volume(scene) -> bool:
    """The compatible energy scheme with the gradient density (:func:`wsph.state.carries_volume`)."""
    from .state import carries_volume as carried

    return carried(scene)


@dataclass(frozen=True)
class Field:
    """One registered array.

    Attributes:
        name: ``"<set>.<attribute>"``.
        dtype: the Warp dtype of an element.
        unit: physical unit of an element ("1" when dimensionless; "index" for indices).
        doc: what it holds.
        kind: ``state`` / ``constant`` / ``scratch`` / ``record`` (module docstring).
        shape: the array's shape in words: ``(N,)`` one element per particle of the set.
        index: for index-valued fields, the particle set the indices point into (a subset
            remaps them); None otherwise.
        when: predicate on the scene: the particle sets allocate the field only where it holds.
        output: part of :meth:`Simulation.fields` (the state a user reads in a state file).
        rebuilt: rebuilt by the host from the positions after a restore (neighbour lists), so
            neither backed up nor checkpointed although carried.
    """

    name: str
    dtype: object
    unit: str
    doc: str
    kind: str = "state"
    shape: str = "(N,)"
    index: str | None = None
    when: Callable = _always
    output: bool = False
    rebuilt: bool = False

    @property
    def set(self) -> str:
        return self.name.partition(".")[0]

    @property
    def attribute(self) -> str:
        return self.name.partition(".")[2]


def _f(name, dtype, unit, doc, **kw) -> Field:
    return Field(name, dtype, unit, doc, **kw)


V, M, F, I = wp.vec3d, wp.mat33d, wp.float64, wp.int32
STATE, CONSTANT, SCRATCH, RECORD = "state", "constant", "scratch", "record"

FIELDS = (
    # --- motion particles (velocity carriers)
    _f("motion.positions", V, "cm", "positions, at whole steps", output=True),
    _f("motion.velocity", V, "cm/us", "velocity, at half steps", output=True),
    _f("motion.acceleration", V, "cm/us^2", "acceleration of the last force evaluation", output=True),
    _f("motion.mass", F, "g (geometry-weighted)", "mass (inertia and kinetic energy)", kind=CONSTANT, output=True),
    _f("motion.spacing", F, "cm", "local particle spacing (sizes the neighbour search)", output=True),
    _f("motion.density", F, "g/cm^3", "density interpolated from the stress particles", output=True),
    _f("motion.radius_scale", F, "1", "search radius in units of the spacing", kind=CONSTANT),
    _f("motion.body", I, "index (body)", "owning body", kind=CONSTANT),
    _f("motion.fixed_mask", I, "bits", "bit k set: velocity component k is prescribed", kind=CONSTANT),
    _f("motion.fixed_velocity", V, "cm/us", "the prescribed velocity components", kind=CONSTANT),
    # --- stress particles (stress, density, energy carriers)
    _f("stress.positions", V, "cm", "positions", output=True),
    _f("stress.velocity", V, "cm/us", "velocity interpolated from the motion particles (half steps)", output=True),
    _f("stress.velocity_gradient", M, "1/us", "L = grad v (hoop rates on the diagonal)", output=True),
    _f("stress.density", F, "g/cm^3", "density at t^{n+1}", output=True),
    _f("stress.density_old", F, "g/cm^3", "density at t^n"),
    _f("stress.energy", F, "Mbar*cm^3/g", "specific internal energy", output=True),
    _f("stress.pressure", F, "Mbar", "pressure", output=True),
    _f("stress.sound_speed", F, "cm/us", "signal speed", output=True),
    _f("stress.stress", M, "Mbar (tension positive)", "Cauchy stress -p I + S", output=True),
    _f("stress.viscous_stress", M, "Mbar", "artificial viscous stress Q (compressive < 0)", output=True),
    _f("stress.mass", F, "g (geometry-weighted)", "mass", kind=CONSTANT, output=True),
    _f("stress.spacing", F, "cm", "local particle spacing", output=True),
    _f("stress.boundary", I, "1 = surface particle", "1 on surface particles", kind=CONSTANT, output=True),
    _f("stress.radius_scale", F, "1", "search radius in units of the spacing (larger on the boundary)",
       kind=CONSTANT),
    _f("stress.body", I, "index (body)", "owning body", kind=CONSTANT),
    _f("stress.fixed_mask", I, "bits", "bit k set: velocity component k is prescribed", kind=CONSTANT),
    _f("stress.fixed_velocity", V, "cm/us", "the prescribed velocity components", kind=CONSTANT),
    _f("stress.shear_free_mask", I, "bits", "bit k set: on a reflecting plane of normal axis k", kind=CONSTANT),
    _f("stress.free_surface", I, "1 = free surface", "1 on traction-free surface particles", kind=CONSTANT),
    _f("stress.surface_prev", I, "index", "previous particle along the free surface polyline (-1: none)",
       kind=CONSTANT, index="stress"),
    _f("stress.surface_next", I, "index", "next particle along the free surface polyline (-1: none)",
       kind=CONSTANT, index="stress"),
    _f("stress.normal", V, "1", "outward unit normal of free-surface particles", kind=SCRATCH),
    _f("stress.deviatoric_stress", M, "Mbar (tension positive, stress = -p I + S)", "deviatoric stress S",
       when=has_strength, output=True),
    _f("stress.plastic_strain", F, "1 (equivalent plastic strain)", "equivalent plastic strain", when=has_strength,
       output=True),
    _f("stress.plastic_work", F, "Mbar*cm^3/g (plastic work per unit mass, part of energy)",
       "plastic work per unit mass", when=has_strength, output=True),
    _f("stress.deviatoric_work", F, "Mbar*cm^3/g", "deviatoric work of the current step", kind=SCRATCH,
       when=has_strength),
    _f("stress.carried_volume", F, "cm^3/g (specific volume at half steps, compatible energy scheme)",
       "specific volume at half steps, nu^{n+1/2}", when=carries_volume),
    # --- the run's records
    _f("run.clock", F, "us", "t, dt, dt_previous, t_end, dt_reference", shape="(CLOCK_SIZE,)"),
    _f("run.steps", I, "1", "steps taken", shape="(1,)"),
    _f("run.fault", I, "1", "the guards' fault record", kind=RECORD, shape="(8,)"),
    _f("run.fault_time", F, "us", "time of the first fault", kind=RECORD, shape="(1,)"),
    _f("run.overflow", I, "1", "per relation, the largest neighbour count that did not fit", kind=RECORD,
       shape="(4,)"),
    _f("run.planes", None, "cm", "the reflecting planes (MirrorPlanes struct)", kind=CONSTANT, shape="struct"),
    # --- energy budget (cumulative)
    _f("budget.force_work", F, "Mbar*cm^3", "work of all forces, per motion particle", shape="(N motion,)"),
    _f("budget.constraint_work", F, "Mbar*cm^3", "work of prescribed velocities, per motion particle",
       shape="(N motion,)"),
    _f("budget.stress_heat", F, "Mbar*cm^3", "stress work put into the internal energy, per stress particle",
       shape="(N stress,)"),
    # --- neighbour lists (rows of source indices and their counts; rebuilt after a restore)
    _f("lists.stress_motion", I, "index", "motion neighbours of each stress particle, and their count",
       shape="(N stress, capacity) + (N stress,)", index="motion", rebuilt=True),
    _f("lists.motion_motion", I, "index", "motion neighbours of each motion particle (hourglass pairs)",
       shape="(N motion, capacity) + (N motion,)", index="motion", rebuilt=True),
    _f("lists.stress_stress", I, "index", "stress neighbours of each stress particle (lattice density)",
       shape="(N stress, capacity) + (N stress,)", index="stress", rebuilt=True),
    _f("lists.transpose", I, "index", "the stress->motion lists transposed: row offsets, owning stress particles",
       shape="(N motion + 1,) + (2 N stress capacity,)", index="stress", rebuilt=True),
    # --- the MLS fit of the stress particles
    _f("fit.b", M, "cm^2", "first moment matrix of the fit", kind=SCRATCH, shape="(N stress,)"),
    _f("fit.minv", M, "1/cm^2", "inverse moment matrix", kind=SCRATCH, shape="(N stress,)"),
    _f("fit.dbar", V, "cm", "weighted mean offset", kind=SCRATCH, shape="(N stress,)"),
    _f("fit.wsum", F, "1/cm^3", "sum of the weights", kind=SCRATCH, shape="(N stress,)"),
    _f("fit.e", V, "1/cm", "the fit's gradient vector of a constant field", kind=SCRATCH, shape="(N stress,)"),
    _f("fit.min_spacing", F, "cm", "smallest principal spacing of the neighbourhood (the time step's length)",
       shape="(N stress,)"),
    _f("fit.weight_map", M, "1", "the identity map of the MLS weight (no deformed support)", kind=CONSTANT,
       shape="(N stress,)"),
    # --- the support that follows the deformation (support="stretch" / "metric")
    _f("support.left_stretch", M, "1", "in-plane left Cauchy-Green tensor B = F F^T", shape="(N stress,)"),
    _f("support.unit_metric", M, "1", "unit-determinant search metric Bhat^-1", shape="(N stress,)"),
    _f("support.reach", F, "1", "long semi-axis of the search ellipse in units of radius_scale h",
       shape="(N stress,)"),
    _f("support.weight_map", M, "1", "map of an offset before its MLS weight (Bhat^-1/2 with 'metric')",
       shape="(N stress,)"),
    _f("support.follows", I, "1", "1 where the support follows the stretch", kind=CONSTANT, shape="(N stress,)"),
    # --- the integration correction of the compatible gradient
    _f("correction.xi", V, "cm^2", "correction xi per motion particle", shape="(N motion,)"),
    _f("correction.xi_moment", M, "cm^3", "correction Xi per motion particle", shape="(N motion,)"),
    _f("correction.mean", V, "cm^2", "fit of xi at the stress particles", kind=SCRATCH, shape="(N stress,)"),
    _f("correction.slope", M, "cm", "fit of Xi at the stress particles", kind=SCRATCH, shape="(N stress,)"),
    # --- contact between bodies and with walls
    _f("contact.normal", V, "1", "contact normal (zero: no contact), read by the next momentum sweep",
       shape="(N stress,)"),
    _f("contact.face_e", V, "1/cm", "face vector e' = -(A/V) n of a particle in contact", shape="(N stress,)"),
    _f("contact.tangent", V, "1", "in-plane direction of a corner's free-surface condition", shape="(N stress,)"),
    _f("contact.speed", F, "cm/us", "contact normal velocity", kind=SCRATCH, shape="(N stress,)"),
    _f("contact.partner", wp.vec2i, "index", "the two partner particles on the other surface", kind=SCRATCH,
       shape="(N stress,)", index="stress"),
    _f("contact.partner_t", F, "1", "position between the two partners", kind=SCRATCH, shape="(N stress,)"),
    _f("contact.normal_velocities", wp.vec2d, "cm/us", "normal velocities of the two faces", kind=SCRATCH,
       shape="(N stress,)"),
    _f("contact.gap", F, "cm", "gap to the other surface", kind=SCRATCH, shape="(N stress,)"),
    _f("contact.traction", F, "Mbar", "contact normal traction", kind=SCRATCH, shape="(N stress,)"),
    _f("contact.contact_surface", I, "1", "1 on the surface particles of bodies in contact", kind=CONSTANT,
       shape="(N stress,)"),
    # --- surface stress
    _f("surface.raw_stress", M, "Mbar", "stress before the surface projection (feeds the next contact search)",
       shape="(N stress,)"),
    _f("surface.raw_viscous_stress", M, "Mbar", "viscous stress before the surface projection",
       shape="(N stress,)"),
    _f("surface.stress_change", M, "Mbar", "projected minus unprojected stress of the last step",
       shape="(N stress,)"),
    # --- hourglass control
    _f("hourglass.velocity_gradient", M, "1/us", "velocity gradient at motion particles", kind=SCRATCH,
       shape="(N motion,)"),
    _f("hourglass.sound_speed", F, "cm/us", "sound speed at motion particles", kind=SCRATCH, shape="(N motion,)"),
    _f("hourglass.owner_weight", F, "1", "sum of the weights of the owning stress particles", kind=SCRATCH,
       shape="(N motion,)"),
    _f("hourglass.dissipation", F, "Mbar*cm^3/us", "power removed by the hourglass force", kind=SCRATCH,
       shape="(N motion,)"),
    _f("hourglass.acceleration_before", V, "cm/us^2", "acceleration before the hourglass force", kind=SCRATCH,
       shape="(N motion,)"),
    # --- keep-outs
    _f("wall_keep_out.absorbed", F, "Mbar*cm^3", "kinetic energy given to rigid walls", shape="(N motion,)"),
    _f("body_keep_out.absorbed", F, "Mbar*cm^3", "kinetic energy taken by the keep-out impulses",
       shape="(N motion,)"),
)

REGISTRY = {f.name: f for f in FIELDS}


def field(name: str) -> Field:
    """The registered field ``name``; a KeyError naming it and the sets there are otherwise."""
    try:
        return REGISTRY[name]
    except KeyError:
        sets = sorted({f.set for f in FIELDS})
        raise KeyError(f"field {name!r} is not in the registry (wsph/fields.py; sets: {', '.join(sets)})") from None


def set_fields(set_name: str, scene=None) -> list[Field]:
    """The fields of one set (``"motion"``, ``"stress"``, ...), in registry order; with ``scene``,
    only those the scene allocates."""
    return [f for f in FIELDS if f.set == set_name and (scene is None or f.when(scene))]


def units() -> dict:
    """``{"motion": {attribute: unit}, "stress": {...}}`` of the particle-set fields (state files)."""
    return {s: {f.attribute: f.unit for f in set_fields(s)} for s in ("motion", "stress")}
