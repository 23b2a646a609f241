"""Device arrays of the two particle sets, with units and shapes.

All bodies of a scene are packed into one motion set and one stress set; body ``b`` owns the
contiguous ranges ``motion_range[b]`` and ``stress_range[b]``. Vectors are ``wp.vec3d`` and
tensors ``wp.mat33d`` whatever the dimension (unused components stay 0); in 1D and RZ
component 0 is the radius, in RZ component 1 is z and the hoop direction is component 2.
"""

from __future__ import annotations

import numpy as np
import warp as wp

from .scene import Scene


class ParticleSet:
    """What both particle sets share: allocation from the field registry and subsets.

    Every array of the set is a field of :mod:`wsph.fields` (``"<set>.<attribute>"``): the set
    allocates those whose predicate holds for the scene, from the initial values its
    constructor computes (zeros for the others).
    """

    #: the registry's name of this set ("motion" / "stress")
    set_name = ""

    def _allocate(self, scene, initial: dict, device):
        from .fields import set_fields

        self.allocated = []
        for f in set_fields(self.set_name, scene):
            value = initial.get(f.attribute)
            arr = wp.zeros(self.count, dtype=f.dtype, device=device) if value is None else \
                wp.array(value, dtype=f.dtype, device=device)
            setattr(self, f.attribute, arr)
            self.allocated.append(f.attribute)

    def subset(self, indices, device) -> "ParticleSet":
        """A new set of the same class holding every allocated field at ``indices`` (global
        indices, kept in the given order) on ``device``. Index-valued fields into this set
        are renumbered to the subset (-1 where the partner is not in it); ``count``,
        ``ranges`` (bodies must stay contiguous) and the flags are recomputed."""
        from .fields import REGISTRY

        idx = np.asarray(indices, dtype=np.int64).ravel()
        out = type(self).__new__(type(self))
        out.count = len(idx)
        renumber = np.full(self.count, -1, dtype=np.int64)
        renumber[idx] = np.arange(len(idx))
        out.allocated = list(self.allocated)
        for name in self.allocated:
            f = REGISTRY[f"{self.set_name}.{name}"]
            values = getattr(self, name).numpy()[idx]
            if f.index == self.set_name:
                values = np.where(values >= 0, renumber[np.maximum(values, 0)], -1).astype(values.dtype)
            setattr(out, name, wp.array(values, dtype=f.dtype, device=device))
        body = out.body.numpy()
        n_bodies = len(self.ranges)
        out.ranges = []
        for b in range(n_bodies):
            where = np.flatnonzero(body == b)
            if len(where) and where[-1] - where[0] + 1 != len(where):
                raise ValueError(f"indices: body {b}'s particles are not contiguous in the subset")
            start = int(where[0]) if len(where) else (out.ranges[-1][1] if out.ranges else 0)
            out.ranges.append((start, start + len(where)))
        out._flags()
        return out

    def _flags(self):
        """Flags computed from the arrays (recomputed for a subset)."""


class MotionParticles(ParticleSet):
    """Particles that carry velocity.

    Attributes (N = number of motion particles):
        positions: (N,) vec3d [cm], at whole steps.
        velocity: (N,) vec3d [cm/us], at half steps.
        acceleration: (N,) vec3d [cm/us^2].
        mass: (N,) float64 [g] (geometry-weighted, see :mod:`wsph.lattice`): the inertia of the
            momentum equation and the kinetic energy; from the stress particles' densities by
            :func:`motion_masses`.
        spacing: (N,) float64 [cm], local particle spacing (sizes the neighbour search).
        density: (N,) float64 [g/cc], interpolated from the stress particles.
        radius_scale: (N,) float64, search radius in units of ``spacing``.
        body: (N,) int32, index of the owning body.
        fixed_mask: (N,) int32, bit k set: velocity component k is prescribed.
        fixed_velocity: (N,) vec3d [cm/us], the prescribed values.
    """

    set_name = "motion"

    def __init__(self, scene: Scene, device):
        bodies = scene.bodies
        pos = np.concatenate([b.lattice.motion_positions for b in bodies])
        self.count = len(pos)
        self.ranges = _ranges([b.lattice.n_motion for b in bodies])
        mask, value = _fixed(scene, "motion", self.count, self.ranges)
        self._allocate(scene, {
            "positions": pos,
            "velocity": np.concatenate([b.initial_velocity(f"bodies[{i}]") for i, b in enumerate(bodies)]),
            "mass": np.concatenate([motion_masses(b, f"bodies[{i}]") for i, b in enumerate(bodies)]),
            "spacing": np.concatenate([b.lattice.motion_spacing for b in bodies]),
            "radius_scale": np.full(self.count, scene.support_scale, dtype=np.float64),
            "body": np.concatenate([np.full(b.lattice.n_motion, i, dtype=np.int32) for i, b in enumerate(bodies)]),
            "fixed_mask": mask, "fixed_velocity": value}, device)


class StressParticles(ParticleSet):
    """Particles that carry stress, density and energy.

    Attributes (N = number of stress particles):
        positions: (N,) vec3d [cm].
        velocity: (N,) vec3d [cm/us], interpolated from motion particles (half steps).
        velocity_gradient: (N,) mat33d [1/us], ``L = grad v`` (hoop rates on the diagonal).
        density, density_old: (N,) float64 [g/cc], at t^{n+1} and t^n.
        energy: (N,) float64 [Mbar cc/g], specific internal energy.
        pressure: (N,) float64 [Mbar].
        sound_speed: (N,) float64 [cm/us].
        stress: (N,) mat33d [Mbar], Cauchy stress, tension positive (``-p I + S``).
        viscous_stress: (N,) mat33d [Mbar], artificial viscous stress ``Q`` (compressive < 0).
        mass: (N,) float64 [g], geometry-weighted (see :mod:`wsph.lattice`).
        spacing: (N,) float64 [cm].
        boundary: (N,) int32, 1 on surface particles.
        radius_scale: (N,) float64, search radius in units of ``spacing`` (larger on the
            boundary: one more layer of motion particles).
        body: (N,) int32.
        fixed_mask / fixed_velocity: prescribed velocity components, as for motion particles.
        shear_free_mask: (N,) int32, bit k set: the particle lies on a reflecting plane with
            normal axis k (sigma[k, t] = 0 for t != k).
        free_surface: (N,) int32, 1 on traction-free surface particles.
        surface_prev / surface_next: (N,) int32, 2D: neighbours along the surface polyline
            whose segments are free (-1: none).
        normal: (N,) vec3d, outward unit normal of free-surface particles (0 elsewhere).

    Only when some body's material has strength (:class:`wsph.materials.Solid` with a
    strength model; ``has_strength`` is then True):
        deviatoric_stress: (N,) mat33d [Mbar], ``S`` (hoop component in entry [k, k] after the
            used directions); ``stress = -p I + S``.
        plastic_strain: (N,) float64 [-], equivalent plastic strain.
        plastic_work: (N,) float64 [Mbar cc/g], plastic work per unit mass (part of ``energy``).
        deviatoric_work: (N,) float64 [Mbar cc/g], scratch: deviatoric work of the current step.

    Only with the compatible energy scheme and the gradient density (:func:`carries_volume`;
    the registry allocates it then):
        carried_volume: (N,) float64 [cc/g], specific volume at half steps, ``nu^{n+1/2}``,
            updated with the same velocity gradients as the carried energy
            (:func:`wsph.kernels.continuity.carried_volume_increment`); ``density`` is the
            whole-step density predicted from it.
    """

    set_name = "stress"

    def __init__(self, scene: Scene, device):
        bodies = scene.bodies
        pos = np.concatenate([b.lattice.stress_positions for b in bodies])
        rho = np.concatenate([b.stress_field(b.density, "density", f"bodies[{i}]", False) for i, b in enumerate(bodies)])
        e = np.concatenate([b.stress_field(b.energy, "energy", f"bodies[{i}]", True) for i, b in enumerate(bodies)])
        vol = np.concatenate([b.lattice.stress_volume for b in bodies])
        boundary = np.concatenate([b.lattice.stress_boundary for b in bodies]).astype(np.int32)
        self.count = n = len(pos)
        self.ranges = _ranges([b.lattice.n_stress for b in bodies])
        mask, value = _fixed(scene, "stress", n, self.ranges)
        shear, free, prev, nxt = surface_constraints(scene, n, self.ranges)
        self._allocate(scene, {
            "positions": pos, "density": rho, "density_old": rho,
            "energy": e, "carried_volume": 1.0 / rho, "mass": vol * rho,
            "spacing": np.concatenate([b.lattice.stress_spacing for b in bodies]), "boundary": boundary,
            "radius_scale": np.where(_needs_extra_layer(scene, boundary), scene.boundary_support_scale,
                                     scene.support_scale),
            "body": np.concatenate([np.full(b.lattice.n_stress, i, dtype=np.int32) for i, b in enumerate(bodies)]),
            "fixed_mask": mask, "fixed_velocity": value, "shear_free_mask": shear, "free_surface": free,
            "surface_prev": prev, "surface_next": nxt}, device)
        self._flags()

    def _flags(self):
        #: any surface constraint on the stress itself (then a boundary-stress stage exists)
        self.has_surface_constraints = bool(self.shear_free_mask.numpy().any() or self.free_surface.numpy().any())
        self.has_strength = "deviatoric_stress" in self.allocated


def carries_volume(scene: Scene) -> bool:
    """Whether the density is predicted from a carried half-step volume: the compatible energy
    scheme (which needs the compatible force) with the gradient density update."""
    return scene.energy_scheme == "compatible" and scene.momentum == "compatible" \
        and scene.density_update == "gradient"


def motion_masses(body, where: str) -> np.ndarray:
    """(Nm,) masses [g, geometry-weighted] of ``body``'s motion particles.

    A uniform density gives ``motion_volume * rho``. A per-particle density (Ns,) gives each
    motion particle the mass of its cell, the density of each corner stress particle over the
    part of the cell in that particle's dual cell (:meth:`wsph.lattice.Lattice.motion_masses`),
    so both particle sets carry the same mass and a density jump moves the right inertia.
    """
    rho = body.stress_field(body.density, "density", where, False)
    if np.all(rho == rho[0]):
        # the same arithmetic as a scalar density always had (bit for bit)
        return body.lattice.motion_volume * np.atleast_1d(rho).mean()
    try:
        return body.lattice.motion_masses(rho)
    except ValueError as exc:
        from .scene import SceneError

        raise SceneError(f"{where}.density", f"a per-particle density needs the lattice's motion_corners: {exc}") \
            from None


def _needs_extra_layer(scene: Scene, boundary: np.ndarray) -> np.ndarray:
    """Surface stress particles whose neighbourhood stays one-sided once the mirror images in
    reflecting planes are counted (a particle on a symmetry plane sees a full neighbourhood;
    :meth:`wsph.conditions.Condition.mirrored_particles`)."""
    out = []
    for body in scene.bodies:
        lat = body.lattice
        on = np.zeros(lat.n_stress, dtype=np.int64)
        for bc in scene.boundary_conditions:
            on[bc.mirrored_particles(body)] += 1
        if lat.stress_cell_share is not None:
            out.append(lat.stress_cell_share * 2**on < 2**lat.dim)
        else:
            out.append((lat.stress_boundary == 1) & (on == 0))
    return np.concatenate(out)


def _ranges(sizes):
    starts = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
    return [(int(a), int(b)) for a, b in zip(starts[:-1], starts[1:])]


def _fixed(scene: Scene, particles: str, n: int, ranges):
    """Prescribed-velocity bits and values of the ``particles`` set, from every condition in order
    (:meth:`wsph.conditions.Condition.prescribe_velocity`: fixed velocities, and the zero normal
    velocity of reflecting planes)."""
    mask = np.zeros(n, dtype=np.int32)
    value = np.zeros((n, 3))
    for bc in scene.boundary_conditions:
        bc.prescribe_velocity(scene, particles, ranges, mask, value)
    return mask, value


def surface_constraints(scene: Scene, n: int, ranges):
    """Per stress particle: reflecting-plane shear bits, free-surface flag and, in 2D, the
    previous/next particle along the body's surface polyline (-1 where that segment is not
    free). Returns ``(shear_mask, free, prev, next)`` as int32 arrays of length ``n``. The planes
    mark theirs first (:meth:`wsph.conditions.Condition.mark_planes`), then the surfaces
    (:meth:`~wsph.conditions.Condition.mark_surface`), which leave out segments in a plane."""
    shear = np.zeros(n, dtype=np.int32)
    free = np.zeros(n, dtype=np.int32)
    prev = -np.ones(n, dtype=np.int32)
    nxt = -np.ones(n, dtype=np.int32)
    on_planes = [on for on in (bc.mark_planes(scene, ranges, shear) for bc in scene.boundary_conditions)
                 if on is not None]
    for bc in scene.boundary_conditions:
        bc.mark_surface(scene, ranges, on_planes, free, prev, nxt)
    return shear, free, prev, nxt
