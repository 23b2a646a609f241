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


class MotionParticles:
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

    #: arrays that evolve and make up a restartable state (the acceleration too: the next
    #: step's time step reads it)
    state_fields = ("positions", "velocity", "spacing", "acceleration")

    def __init__(self, scene: Scene, device):
        bodies = scene.bodies
        pos = np.concatenate([b.lattice.motion_positions for b in bodies])
        vel = np.concatenate([b.initial_velocity(f"bodies[{i}]") for i, b in enumerate(bodies)])
        mass = np.concatenate([motion_masses(b, f"bodies[{i}]") for i, b in enumerate(bodies)])
        spacing = np.concatenate([b.lattice.motion_spacing for b in bodies])
        body = np.concatenate([np.full(b.lattice.n_motion, i, dtype=np.int32) for i, b in enumerate(bodies)])
        self.count = len(pos)
        self.ranges = _ranges([b.lattice.n_motion for b in bodies])
        self.positions = wp.array(pos, dtype=wp.vec3d, device=device)
        self.velocity = wp.array(vel, dtype=wp.vec3d, device=device)
        self.acceleration = wp.zeros(self.count, dtype=wp.vec3d, device=device)
        self.mass = wp.array(mass, dtype=wp.float64, device=device)
        self.spacing = wp.array(spacing, dtype=wp.float64, device=device)
        self.density = wp.zeros(self.count, dtype=wp.float64, device=device)
        self.radius_scale = wp.full(self.count, scene.support_scale, dtype=wp.float64, device=device)
        self.body = wp.array(body, dtype=wp.int32, device=device)
        mask, value = _fixed(scene, "motion", self.count, self.ranges)
        self.fixed_mask = wp.array(mask, dtype=wp.int32, device=device)
        self.fixed_velocity = wp.array(value, dtype=wp.vec3d, device=device)


class StressParticles:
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
    ``carried_fields`` is then in ``state_fields``):
        carried_volume: (N,) float64 [cc/g], specific volume at half steps, ``nu^{n+1/2}``,
            updated with the same velocity gradients as the carried energy
            (:func:`wsph.kernels.continuity.carried_volume_increment`); ``density`` is the
            whole-step density predicted from it.
    """

    #: the fields of the compatible energy scheme
    carried_fields = ("carried_volume",)

    #: the strength fields (allocated only for scenes with strength)
    solid_fields = ("deviatoric_stress", "plastic_strain", "plastic_work")

    state_fields = ("positions", "velocity", "velocity_gradient", "density", "energy", "pressure",
                    "sound_speed", "stress", "viscous_stress", "spacing")

    def __init__(self, scene: Scene, device):
        bodies = scene.bodies
        pos = np.concatenate([b.lattice.stress_positions for b in bodies])
        rho = np.concatenate([b.stress_field(b.density, "density", f"bodies[{i}]", False) for i, b in enumerate(bodies)])
        e = np.concatenate([b.stress_field(b.energy, "energy", f"bodies[{i}]", True) for i, b in enumerate(bodies)])
        vol = np.concatenate([b.lattice.stress_volume for b in bodies])
        boundary = np.concatenate([b.lattice.stress_boundary for b in bodies]).astype(np.int32)
        spacing = np.concatenate([b.lattice.stress_spacing for b in bodies])
        body = np.concatenate([np.full(b.lattice.n_stress, i, dtype=np.int32) for i, b in enumerate(bodies)])
        self.count = len(pos)
        self.ranges = _ranges([b.lattice.n_stress for b in bodies])
        n = self.count
        self.positions = wp.array(pos, dtype=wp.vec3d, device=device)
        self.velocity = wp.zeros(n, dtype=wp.vec3d, device=device)
        self.velocity_gradient = wp.zeros(n, dtype=wp.mat33d, device=device)
        self.density = wp.array(rho, dtype=wp.float64, device=device)
        self.density_old = wp.array(rho, dtype=wp.float64, device=device)
        self.energy = wp.array(e, dtype=wp.float64, device=device)
        if carries_volume(scene):
            self.carried_volume = wp.array(1.0 / rho, dtype=wp.float64, device=device)
            self.state_fields = self.state_fields + StressParticles.carried_fields
        self.pressure = wp.zeros(n, dtype=wp.float64, device=device)
        self.sound_speed = wp.zeros(n, dtype=wp.float64, device=device)
        self.stress = wp.zeros(n, dtype=wp.mat33d, device=device)
        self.viscous_stress = wp.zeros(n, dtype=wp.mat33d, device=device)
        self.mass = wp.array(vol * rho, dtype=wp.float64, device=device)
        self.spacing = wp.array(spacing, dtype=wp.float64, device=device)
        self.boundary = wp.array(boundary, dtype=wp.int32, device=device)
        scale = np.where(_needs_extra_layer(scene, boundary), scene.boundary_support_scale, scene.support_scale)
        self.radius_scale = wp.array(scale, dtype=wp.float64, device=device)
        self.body = wp.array(body, dtype=wp.int32, device=device)
        mask, value = _fixed(scene, "stress", n, self.ranges)
        self.fixed_mask = wp.array(mask, dtype=wp.int32, device=device)
        self.fixed_velocity = wp.array(value, dtype=wp.vec3d, device=device)
        shear, free, prev, nxt = surface_constraints(scene, n, self.ranges)
        #: any surface constraint on the stress itself (then a boundary-stress stage exists)
        self.has_surface_constraints = bool(shear.any() or free.any())
        self.shear_free_mask = wp.array(shear, dtype=wp.int32, device=device)
        self.free_surface = wp.array(free, dtype=wp.int32, device=device)
        self.surface_prev = wp.array(prev, dtype=wp.int32, device=device)
        self.surface_next = wp.array(nxt, dtype=wp.int32, device=device)
        self.normal = wp.zeros(n, dtype=wp.vec3d, device=device)
        self.has_strength = any(getattr(b.material, "strength", None) is not None for b in bodies)
        if self.has_strength:
            self.deviatoric_stress = wp.zeros(n, dtype=wp.mat33d, device=device)
            self.plastic_strain = wp.zeros(n, dtype=wp.float64, device=device)
            self.plastic_work = wp.zeros(n, dtype=wp.float64, device=device)
            self.deviatoric_work = wp.zeros(n, dtype=wp.float64, device=device)
            self.state_fields = self.state_fields + StressParticles.solid_fields
        else:
            self.solid_fields = ()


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
