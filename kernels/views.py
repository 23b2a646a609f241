"""Argument groups of the kernels: the arrays of a particle set, of the MLS fit, of the
integration correction, of a neighbour relation and of the contact faces, each one Warp struct.

A kernel that reads many arrays of one owner takes that owner's struct (``stress.density[s]``)
instead of one parameter per array, so a launch passes a handful of arguments and the
kernel's signature says whose arrays it reads. Arrays are held by reference: writing
``stress.velocity[s]`` writes the particle set's array. A field the owner does not have (a
gas has no ``deviatoric_stress``) is an empty array; a kernel reads it only where its flags
say the owner has it.

:func:`view` builds (once per owner object, then cached) the struct whose fields are the
owner's attributes of the same names; the arrays of most owners are allocated once and never
replaced, so the cached struct stays valid (``fresh=True`` checks for owners that do replace
them). :func:`group` does the same for a combination of
arrays that belong to no one object (a solver's search direction and its fit);
:func:`view_of_arrays` builds a new one from keyword arrays (tests, host tools).
"""

import weakref

import warp as wp


@wp.struct
class MotionSet:
    """The motion particles' arrays (:class:`wsph.state.MotionParticles`): positions [cm],
    velocity [cm/us], acceleration [cm/us^2], mass [g, geometry-weighted], spacing [cm],
    density [g/cc], body index, prescribed-velocity mask and value."""

    positions: wp.array(dtype=wp.vec3d)
    velocity: wp.array(dtype=wp.vec3d)
    acceleration: wp.array(dtype=wp.vec3d)
    mass: wp.array(dtype=wp.float64)
    spacing: wp.array(dtype=wp.float64)
    density: wp.array(dtype=wp.float64)
    body: wp.array(dtype=wp.int32)
    fixed_mask: wp.array(dtype=wp.int32)
    fixed_velocity: wp.array(dtype=wp.vec3d)


@wp.struct
class StressSet:
    """The stress particles' arrays (:class:`wsph.state.StressParticles`): positions [cm],
    velocity [cm/us] and its gradient [1/us], density and the previous step's [g/cc], specific
    energy [Mbar cc/g], carried volume [cc/g], pressure [Mbar], sound speed [cm/us], stress and
    viscous stress [Mbar], mass [g], spacing [cm], body, prescribed-velocity mask and value,
    reflecting-plane mask, free-surface flag, surface polyline neighbours, outward normal."""

    positions: wp.array(dtype=wp.vec3d)
    velocity: wp.array(dtype=wp.vec3d)
    velocity_gradient: wp.array(dtype=wp.mat33d)
    density: wp.array(dtype=wp.float64)
    density_old: wp.array(dtype=wp.float64)
    energy: wp.array(dtype=wp.float64)
    carried_volume: wp.array(dtype=wp.float64)
    pressure: wp.array(dtype=wp.float64)
    sound_speed: wp.array(dtype=wp.float64)
    stress: wp.array(dtype=wp.mat33d)
    viscous_stress: wp.array(dtype=wp.mat33d)
    mass: wp.array(dtype=wp.float64)
    spacing: wp.array(dtype=wp.float64)
    body: wp.array(dtype=wp.int32)
    fixed_mask: wp.array(dtype=wp.int32)
    fixed_velocity: wp.array(dtype=wp.vec3d)
    shear_free_mask: wp.array(dtype=wp.int32)
    free_surface: wp.array(dtype=wp.int32)
    surface_prev: wp.array(dtype=wp.int32)
    surface_next: wp.array(dtype=wp.int32)
    normal: wp.array(dtype=wp.vec3d)


@wp.struct
class Points:
    """What a neighbour search reads of a particle set (either one): positions [cm], spacing
    [cm], search radius in spacings, body index."""

    positions: wp.array(dtype=wp.vec3d)
    spacing: wp.array(dtype=wp.float64)
    radius_scale: wp.array(dtype=wp.float64)
    body: wp.array(dtype=wp.int32)


@wp.struct
class RunState:
    """The run's device-side record (:mod:`.timestep`, :mod:`.guards`): the clock (t, dt,
    dt_prev, t_end, dt_reference), the step counter, the fault record and its time, the
    neighbour-list overflow record."""

    clock: wp.array(dtype=wp.float64)
    steps: wp.array(dtype=wp.int32)
    fault: wp.array(dtype=wp.int32)
    fault_time: wp.array(dtype=wp.float64)
    overflow: wp.array(dtype=wp.int32)


@wp.struct
class MlsFit:
    """The position-only MLS fit of every stress particle (:class:`wsph.stages.FitGeometry`):
    the offset map of the weights, ``B`` and ``M^-1`` (mat33), the weighted mean offset
    ``dbar`` [cm], the weight sum ``wsum``, ``e`` [1/cm] and the smallest principal spacing [cm]."""

    weight_map: wp.array(dtype=wp.mat33d)
    b: wp.array(dtype=wp.mat33d)
    minv: wp.array(dtype=wp.mat33d)
    dbar: wp.array(dtype=wp.vec3d)
    wsum: wp.array(dtype=wp.float64)
    e: wp.array(dtype=wp.vec3d)
    min_spacing: wp.array(dtype=wp.float64)


@wp.struct
class Correction:
    """The integration correction of the compatible gradient (:mod:`.quadrature`): ``xi``
    [cm^2 per motion particle] and its moment ``xi_m``, their fit at the stress particles
    (``mean``, ``slope``), and ``on`` (0: no correction, nothing else is read)."""

    xi: wp.array(dtype=wp.vec3d)
    xi_m: wp.array(dtype=wp.mat33d)
    mean: wp.array(dtype=wp.vec3d)
    slope: wp.array(dtype=wp.mat33d)
    on: int


@wp.struct
class CgState:
    """The conjugate-gradient solve of the integration correction
    (:class:`wsph.stages.IntegrationCorrection`), per motion particle: the solution ``xi`` and
    ``xi_m``, the residual, the preconditioned residual, the search direction and the operator
    applied to it (each a vector and a matrix part), the inverse Jacobi diagonal of both parts,
    the interior flag, and the scalars ``cg`` (r.z, p.Kp, r.z new)."""

    xi: wp.array(dtype=wp.vec3d)
    xi_m: wp.array(dtype=wp.mat33d)
    residual: wp.array(dtype=wp.vec3d)
    residual_m: wp.array(dtype=wp.mat33d)
    preconditioned: wp.array(dtype=wp.vec3d)
    preconditioned_m: wp.array(dtype=wp.mat33d)
    direction: wp.array(dtype=wp.vec3d)
    direction_m: wp.array(dtype=wp.mat33d)
    applied: wp.array(dtype=wp.vec3d)
    applied_m: wp.array(dtype=wp.mat33d)
    inverse_diagonal: wp.array(dtype=wp.vec3d)
    inverse_diagonal_m: wp.array(dtype=wp.vec3d)
    interior: wp.array(dtype=wp.int32)
    cg: wp.array(dtype=wp.float64)


@wp.struct
class HourglassState:
    """The hourglass stage's arrays per motion particle (:mod:`.hourglass`): the velocity
    gradient [1/us] and sound speed [cm/us] gathered from the stress particles, the weight of
    the owners, the kinetic energy removed [Mbar cm^3] and the acceleration before the
    hourglass force (compatible energy scheme)."""

    velocity_gradient: wp.array(dtype=wp.mat33d)
    sound_speed: wp.array(dtype=wp.float64)
    owner_weight: wp.array(dtype=wp.float64)
    dissipation: wp.array(dtype=wp.float64)
    acceleration_before: wp.array(dtype=wp.vec3d)


@wp.struct
class Rows:
    """Fixed-capacity neighbour rows: ``neighbors[i, k]`` (mirror-coded entries) for
    ``k < count[i]``."""

    neighbors: wp.array2d(dtype=wp.int32)
    count: wp.array(dtype=wp.int32)


@wp.struct
class Csr:
    """A neighbour relation in compressed rows: row ``a`` is ``values[offsets[a]:offsets[a + 1]]``."""

    offsets: wp.array(dtype=wp.int32)
    values: wp.array(dtype=wp.int32)


@wp.struct
class ContactState:
    """The contact stage's arrays (:class:`wsph.stages.ContactStage`, :mod:`.contact`): which
    stress particles are contact surface and their polyline neighbours (2D), and this step's
    condition: unit ``normal`` (zero: not in contact), imposed normal ``speed`` [cm/us], a
    corner's free-side ``tangent``, the ``partner`` segment and its parameter ``partner_t``, the
    normal velocities ``(u_A, u_B)`` [cm/us], the ``gap`` [cm], the face vector ``face_e``
    [1/cm] and the imposed ``traction`` [Mbar]."""

    contact_surface: wp.array(dtype=wp.int32)
    loop_prev: wp.array(dtype=wp.int32)
    loop_next: wp.array(dtype=wp.int32)
    normal: wp.array(dtype=wp.vec3d)
    speed: wp.array(dtype=wp.float64)
    tangent: wp.array(dtype=wp.vec3d)
    partner: wp.array(dtype=wp.vec2i)
    partner_t: wp.array(dtype=wp.float64)
    normal_velocities: wp.array(dtype=wp.vec2d)
    gap: wp.array(dtype=wp.float64)
    face_e: wp.array(dtype=wp.vec3d)
    traction: wp.array(dtype=wp.float64)


@wp.struct
class UnprojectedStress:
    """The stress and viscous stress [Mbar] of the step before the surface conditions projected
    them (:class:`wsph.stages.SurfaceStress`): what the contact's Riemann state reads."""

    raw_stress: wp.array(dtype=wp.mat33d)
    raw_viscous_stress: wp.array(dtype=wp.mat33d)


@wp.struct
class KeepOutState:
    """The body keep-out's arrays (:class:`wsph.stages.BodyKeepOut`, :mod:`.keep_out`): the
    flags of the particles it holds (motion, stress), the stress positions after the surface
    closure [cm], and per motion particle the push [cm], the impulse [g cm/us], the partner
    and the kinetic energy taken [Mbar cm^3]."""

    motion_flag: wp.array(dtype=wp.int32)
    stress_flag: wp.array(dtype=wp.int32)
    closed: wp.array(dtype=wp.vec3d)
    push: wp.array(dtype=wp.vec3d)
    impulse: wp.array(dtype=wp.vec3d)
    partner: wp.array(dtype=wp.int32)
    absorbed: wp.array(dtype=wp.float64)


@wp.struct
class MaterialState:
    """One body's slice of the stress particles' arrays that its material stages (equation of
    state, strength) read and write: velocity gradient [1/us], viscous stress [Mbar], density and
    the previous step's [g/cc], specific energy [Mbar cc/g], pressure [Mbar], sound speed [cm/us],
    stress [Mbar]; for a solid with strength also the deviatoric stress [Mbar], the equivalent
    plastic strain [-], the plastic work and this step's deviatoric work [Mbar cc/g] (empty
    otherwise). Built by :func:`material_view`."""

    velocity_gradient: wp.array(dtype=wp.mat33d)
    viscous_stress: wp.array(dtype=wp.mat33d)
    density: wp.array(dtype=wp.float64)
    density_old: wp.array(dtype=wp.float64)
    energy: wp.array(dtype=wp.float64)
    pressure: wp.array(dtype=wp.float64)
    sound_speed: wp.array(dtype=wp.float64)
    stress: wp.array(dtype=wp.mat33d)
    deviatoric_stress: wp.array(dtype=wp.mat33d)
    deviatoric_work: wp.array(dtype=wp.float64)
    plastic_strain: wp.array(dtype=wp.float64)
    plastic_work: wp.array(dtype=wp.float64)


_views = weakref.WeakKeyDictionary()


def view(owner, struct, fresh: bool = False):
    """The ``struct`` instance whose fields are ``owner``'s attributes of the same names (an
    attribute the owner lacks, or holds as None, stays empty). Built on the first call for
    that owner, then returned from the cache; ``fresh``: the owner may replace its arrays
    (neighbour lists that grow), so the cached struct is rebuilt when one of them changed."""
    kept = _views.setdefault(owner, {})
    found = kept.get(struct)
    if found is not None and fresh and any(getattr(owner, name, None) is not value
                                           for name, value in found[1].items()):
        found = None
    if found is None:
        fields = {name: getattr(owner, name, None) for name in struct.vars}
        found = kept[struct] = (view_of_arrays(struct, **fields), fields if fresh else {})
    return found[0]


def rows_view(lists) -> Rows:
    """:class:`Rows` of a neighbour search (its arrays grow when a row overflows)."""
    return view(lists, Rows, fresh=True)


def csr_view(transpose) -> Csr:
    """:class:`Csr` of a transposed relation (its arrays grow with the lists)."""
    return view(transpose, Csr, fresh=True)


def group(owner, struct, **fields):
    """The ``struct`` instance of these fields (arrays, or values of its scalar fields) that
    ``owner`` passes (a solver's search direction and its fit, the run record of a context):
    built on the first call for that combination, then returned from ``owner``'s cache, which
    holds the arrays, so a combination's identity stays valid while the owner lives."""
    key = (struct,) + tuple((name, id(value)) if hasattr(value, "ptr") else (name, value)
                            for name, value in sorted(fields.items()))
    kept = _views.setdefault(owner, {})
    found = kept.get(key)
    if found is None:
        found = kept[key] = (view_of_arrays(struct, **fields), fields)
    return found[0]


def run_view(owner, ctx) -> RunState:
    """:class:`RunState` of a step context's clock, counter and records, cached on ``owner``
    (a stage: the context itself holds no cache)."""
    return group(owner, RunState, clock=ctx.clock, steps=ctx.steps, fault=ctx.fault, fault_time=ctx.fault_time,
                 overflow=ctx.overflow)


def view_of_arrays(struct, **fields):
    """A new ``struct`` instance with the given fields (None: left empty)."""
    out = struct()
    for name, value in fields.items():
        if name not in struct.vars:
            raise ValueError(f"{name}: not a field of {struct.key} (fields: {', '.join(struct.vars)})")
        if value is not None:
            setattr(out, name, value)
    return out


def material_view(stress, body: int) -> MaterialState:
    """:class:`MaterialState` of body ``body``'s slice of the stress particles ``stress`` (each
    body may have its own material); arrays the particles do not have stay empty. The slices
    share the particles' memory; the stage that builds it keeps it (the arrays are never replaced)."""
    a, b = stress.ranges[body]
    fields = {}
    for name in MaterialState.vars:
        array = getattr(stress, name, None)
        fields[name] = None if array is None else array[a:b]
    return view_of_arrays(MaterialState, **fields)
