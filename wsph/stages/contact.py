"""Launchers of :mod:`wsph.kernels.contact`: contact between bodies and with rigid walls, and the
keep-outs; :func:`body_overlap`, the host diagnostic of penetration."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import warp as wp

from ..kernels.views import ContactState, KeepOutState, MlsFit, MotionSet, StressSet, UnprojectedStress, view
from .base import Stage
from .cell_grid import CellGridBuilder

if TYPE_CHECKING:  # annotations only (a runtime import would be circular)
    from .deformation import FitGeometry


def lattice_segment_lengths(scene, ranges, bodies, n: int) -> np.ndarray:
    """(n, 2) lengths [cm] of each surface-loop stress particle's two polyline segments (to the
    previous, to the next particle of its loop) in its body's lattice, the undeformed state
    (the same after a restart), for the listed ``bodies`` (those whose contact conditions ask for
    the face bound ``"lattice"``); 0 elsewhere, which keeps the bound ``2 / h``
    (:func:`wsph.kernels.contact_face.face_gradient_vector`). ``ranges[b]``: body ``b``'s
    (start, end) in the packed stress set."""
    rest = np.zeros((n, 2), dtype=np.float64)
    for b in sorted(bodies):
        lattice = scene.bodies[b].lattice
        for loop in lattice.boundary_loops:
            local = np.asarray(loop, dtype=np.int64)
            y0 = lattice.stress_positions[local]
            rest[ranges[b][0] + local, 0] = np.linalg.norm(y0 - np.roll(y0, 1, axis=0), axis=1)
            rest[ranges[b][0] + local, 1] = np.linalg.norm(y0 - np.roll(y0, -1, axis=0), axis=1)
    return rest


class ContactStage(Stage):
    """Contact between bodies (:class:`wsph.scene.Contact`) and with rigid walls
    (:class:`wsph.scene.RigidWall`), :mod:`wsph.kernels.contact`.

    ``launch`` (after the deformation stage): partner search on a hash grid of all stress
    particles (only when bodies may touch each other), then each wall, Riemann state, and the
    contact normal velocity imposed on ``v_s`` and ``L``. ``launch_stress`` (called by
    :class:`SurfaceStress` after the free-surface projection): the contact traction on the
    stress. ``normal`` is read by the next step's compatible momentum sweep (the direction
    whose velocity is prescribed).
    """

    name = "contact"

    def __init__(self, ctx, fit: FitGeometry, pairs, walls):
        from ..kernels import contact as k

        # pairs: the scene's "contact" conditions; walls: its "rigid_wall" conditions
        self.k = k
        self.ctx = ctx
        self.fit = fit
        scene, s, d = ctx.scene, ctx.stress, ctx.device
        n = s.count
        self.kernels = (k.contact_velocity, k.contact_stress)
        surface = np.zeros(n, dtype=np.int32)
        prev = np.arange(n, dtype=np.int32)
        nxt = np.arange(n, dtype=np.int32)
        paired = {int(i) for c in pairs for i in c.bodies}
        rings = {}  # body -> indices of its surface (loop) particles in the packed stress set
        for b in sorted({int(i) for c in list(pairs) + list(walls) for i in c.bodies}):
            start, end = s.ranges[b]
            parts = []
            if scene.dim == 3:  # no polylines: the body's free-surface particles
                parts.append(start + np.flatnonzero(s.free_surface.numpy()[start:end]))
            for loop in scene.bodies[b].lattice.boundary_loops:
                ring = start + np.asarray(loop, dtype=np.int64)
                nxt[ring] = np.roll(ring, -1)
                prev[ring] = np.roll(ring, 1)
                parts.append(ring)
            rings[b] = np.concatenate(parts)
            if b in paired:
                surface[rings[b]] = 1
        self.contact_surface = wp.array(surface, dtype=wp.int32, device=d)
        self.loop_prev = wp.array(prev, dtype=wp.int32, device=d)
        self.loop_next = wp.array(nxt, dtype=wp.int32, device=d)
        lattice_bound = {int(i) for c in list(pairs) + list(walls) for i in c.bodies
                         if getattr(c, "face_bound", "cell") == "lattice"}
        self.rest_lengths = wp.array(lattice_segment_lengths(scene, s.ranges, lattice_bound, n), dtype=wp.vec2d,
                                     device=d)
        #: per wall: (side array: +1/-1 on the surface particles of its bodies, axis, position, tolerance)
        self.walls = []
        for wall in walls:
            side = np.zeros(n, dtype=np.int32)
            for b in [int(i) for i in wall.bodies]:
                side[rings[b]] = wall.side(scene.bodies[b])
            self.walls.append((wp.array(side, dtype=wp.int32, device=d), int(wall.axis), float(wall.position),
                               float(wall.tolerance)))
        if walls:
            self.kernels = (k.rigid_wall_detect,) + self.kernels
        self.normal = wp.zeros(n, dtype=wp.vec3d, device=d)
        self.speed = wp.zeros(n, dtype=wp.float64, device=d)
        #: in-plane direction of a corner's free-surface condition (zero: not a corner)
        self.tangent = wp.zeros(n, dtype=wp.vec3d, device=d)
        self.partner = wp.zeros(n, dtype=wp.vec2i, device=d)
        self.partner_t = wp.zeros(n, dtype=wp.float64, device=d)
        self.normal_velocities = wp.zeros(n, dtype=wp.vec2d, device=d)
        self.gap = wp.zeros(n, dtype=wp.float64, device=d)
        self.traction = wp.zeros(n, dtype=wp.float64, device=d)
        #: e' = -(A/V) n of a particle in contact (zero elsewhere): replaces the fit's e in its
        #: velocity gradient and in the next step's compatible force (kernels.contact)
        self.face_e = wp.zeros(n, dtype=wp.vec3d, device=d)
        self.grid = None
        if pairs:
            self.tolerance = min(float(c.tolerance) for c in pairs)
            self.search_scale = max(float(c.search_scale) for c in pairs)
            self.cell = float(self.search_scale * s.spacing.numpy().max())
            self.grid = CellGridBuilder.over_domain(ctx.domain, scene.dim, self.cell, n, len(scene.bodies), d,
                                                    ctx.fault)
            detect = k.contact_detect_3d if scene.dim == 3 else k.contact_detect
            self.kernels = (detect,) + self.kernels + self.grid.kernels
        self.surface_stage = None  # set by the simulation: its unprojected stresses feed the search
        # the last step's unprojected stresses (SurfaceStress, later in the step) feed the Riemann state
        self.reads = ("run.clock", "stress.positions", "stress.spacing", "stress.body", "contact.contact_surface",
                      "stress.surface_prev", "stress.surface_next", "stress.shear_free_mask", "stress.velocity",
                      "surface.raw_stress", "surface.raw_viscous_stress", "stress.density", "stress.sound_speed",
                      "stress.mass", "fit.dbar", "fit.e", "stress.velocity_gradient", "run.fault")
        self.writes = ("contact.normal", "contact.speed", "contact.tangent", "contact.partner", "contact.partner_t",
                       "contact.normal_velocities", "contact.gap", "contact.face_e", "stress.velocity",
                       "stress.velocity_gradient")

    def fields(self) -> dict:
        return {f"contact.{f}": getattr(self, f) for f in ("normal", "tangent", "face_e", "speed", "partner",
                                                          "partner_t", "normal_velocities", "gap", "traction",
                                                          "contact_surface")}

    def launch(self, detect_only: bool = False):
        ctx, s, k = self.ctx, self.ctx.stress, self.k
        stress, state = view(s, StressSet), view(self, ContactState)
        raw, fit = view(self.surface_stage, UnprojectedStress), view(self.fit, MlsFit)
        if self.grid is not None and ctx.scene.dim == 3:
            self.grid.build(s.positions, s.body)
            wp.launch(k.contact_detect_3d, dim=s.count, device=ctx.device,
                      inputs=[self.grid.grid, ctx.clock, stress, state, raw, fit, float(self.search_scale),
                              float(self.tolerance)])
        elif self.grid is not None:
            self.grid.build(s.positions, s.body)
            wp.launch(k.contact_detect, dim=s.count, device=ctx.device,
                      inputs=[self.grid.grid, ctx.clock, stress, state, raw, self.rest_lengths,
                              float(self.search_scale), float(self.tolerance), ctx.scene.dim, ctx.scene.n_hoop])
        for w, (side, axis, position, tolerance) in enumerate(self.walls):
            # the first launch of the step resets the outputs; later ones leave contacts found
            after = 1 if (self.grid is not None or w > 0) else 0
            wp.launch(k.rigid_wall_detect, dim=s.count, device=ctx.device,
                      inputs=[ctx.clock, stress, side, axis, position, state, raw, fit, self.rest_lengths, tolerance,
                              ctx.scene.dim, ctx.scene.n_hoop, after])
        if detect_only:
            return
        wp.launch(k.contact_velocity, dim=s.count, device=ctx.device,
                  inputs=[stress, state, fit, ctx.scene.dim, ctx.scene.n_hoop])

    def initialise(self):
        """The contact state of t = 0 (after the initial free-surface projection): normals, face
        vectors and the contact stress on the faces that touch at the start, so the first
        momentum sweep sees them. Without it the first sweep took a touching face for a free
        surface (zero normal stress), and two gas blocks at rest in contact reached 16% of
        the sound speed in one step (``tests/test_contact_rest.py``)."""
        surf = self.surface_stage
        if surf is None:
            return
        self.launch(detect_only=True)
        # nothing has moved yet: the traction is the static part of the Riemann stress (the
        # impedance-weighted mean of the two faces' stresses; against a wall, the face's own);
        # the velocity jump acts from the first step on, as before (the seed Taylor rods, which
        # touch at t = 0 unstressed, start as they did)
        self.normal_velocities.zero_()
        self.launch_stress()

    def launch_stress(self):
        """The contact traction on the stress, from the surface stage's unprojected stresses."""
        ctx, s = self.ctx, self.ctx.stress
        wp.launch(self.k.contact_stress, dim=s.count, device=ctx.device,
                  inputs=[view(self, ContactState), view(self.surface_stage, UnprojectedStress), view(s, StressSet)])


class WallKeepOut(Stage):
    """After the drift: no particle (motion or stress) of a :class:`wsph.scene.RigidWall`'s
    bodies ends a step behind the wall (:func:`wsph.kernels.contact.wall_keep_out`); the kinetic
    energy taken from motion particles that hit it is kept in ``absorbed`` [Mbar cm^3]."""

    name = "wall keep-out"

    def __init__(self, ctx, walls):
        from ..kernels import contact as k

        self.k = k
        self.kernels = (k.wall_keep_out,)
        self.ctx = ctx
        scene, m, s, d = ctx.scene, ctx.motion, ctx.stress, ctx.device
        self.walls = []
        for wall in walls:
            sides = []
            for particles in (m, s):
                side = np.zeros(particles.count, dtype=np.int32)
                for b in [int(i) for i in wall.bodies]:
                    start, end = particles.ranges[b]
                    side[start:end] = wall.side(scene.bodies[b])
                sides.append(wp.array(side, dtype=wp.int32, device=d))
            self.walls.append((sides[0], sides[1], int(wall.axis), float(wall.position)))
        self.absorbed = wp.zeros(m.count, dtype=wp.float64, device=d)
        self.unused = wp.zeros(s.count, dtype=wp.float64, device=d)
        self.reads = ("motion.mass", "motion.positions", "motion.velocity", "stress.mass", "stress.positions",
                      "stress.velocity", "wall_keep_out.absorbed")
        self.writes = ("motion.positions", "motion.velocity", "stress.positions", "stress.velocity",
                       "wall_keep_out.absorbed")

    def fields(self) -> dict:
        return {"wall_keep_out.absorbed": self.absorbed}

    def launch(self):
        ctx, m, s = self.ctx, self.ctx.motion, self.ctx.stress
        for motion_side, stress_side, axis, position in self.walls:
            wp.launch(self.k.wall_keep_out, dim=m.count, device=ctx.device,
                      inputs=[motion_side, axis, position, m.mass, 1, m.positions, m.velocity, self.absorbed])
            wp.launch(self.k.wall_keep_out, dim=s.count, device=ctx.device,
                      inputs=[stress_side, axis, position, s.mass, 0, s.positions, s.velocity, self.unused])


class BodyKeepOut(Stage):
    """After the drift: no particle (motion or stress) of a :class:`wsph.scene.Contact`'s bodies
    ends a step inside another of them (:mod:`wsph.kernels.contact`, keep-out between bodies):
    a symmetric closure of the overlap of the surfaces, a projection of every particle still
    inside onto the other surface, and an inelastic normal impulse between a pushed motion
    particle and its nearest motion particle of the other body (momentum conserved to
    round-off). ``absorbed`` [Mbar cm^3] per motion particle: the kinetic energy that exchange
    took, the energy budget's ``contact_absorbed``."""

    name = "body keep-out"

    #: search radius [largest spacing] for surface segments and partner motion particles
    RADIUS_SCALE = 3.0
    #: deepest penetration [own spacing] taken for one: deeper, the nearest segment's side is
    #: not trusted (a folded surface), see :func:`wsph.kernels.contact.push_out`
    MAX_DEPTH = 0.5
    #: projection sweeps of the stress particles per step
    SWEEPS = 3

    def __init__(self, ctx, contact: "ContactStage"):
        from ..context import conditions_of
        from ..kernels import contact as k

        self.k = k
        self.ctx = ctx
        self.contact = contact
        scene, m, s, d = ctx.scene, ctx.motion, ctx.stress, ctx.device
        paired = sorted({int(i) for c in conditions_of(scene, "contact") for i in c.bodies})
        flags = []
        for particles in (m, s):
            flag = np.zeros(particles.count, dtype=np.int32)
            for b in paired:
                start, end = particles.ranges[b]
                flag[start:end] = 1
            flags.append(wp.array(flag, dtype=wp.int32, device=d))
        self.motion_flag, self.stress_flag = flags
        h_max = max(float(m.spacing.numpy().max()), float(s.spacing.numpy().max()))
        self.radius = self.RADIUS_SCALE * h_max
        groups = len(scene.bodies)
        self.stress_grid = CellGridBuilder.over_domain(ctx.domain, scene.dim, self.radius, s.count, groups, d, ctx.fault)
        self.motion_grid = CellGridBuilder.over_domain(ctx.domain, scene.dim, self.radius, m.count, groups, d, ctx.fault)
        self.closed = wp.zeros(s.count, dtype=wp.vec3d, device=d)
        self.push = wp.zeros(m.count, dtype=wp.vec3d, device=d)
        self.impulse = wp.zeros(m.count, dtype=wp.vec3d, device=d)
        self.partner = wp.zeros(m.count, dtype=wp.int32, device=d)
        self.absorbed = wp.zeros(m.count, dtype=wp.float64, device=d)
        self.kernels = ((k.keep_out_surface_closure, k.keep_out_stress, k.keep_out_motion_push,
                         k.keep_out_motion_apply) + self.stress_grid.kernels)
        self.reads = ("stress.positions", "stress.body", "contact.contact_surface", "stress.surface_prev",
                      "stress.surface_next", "stress.shear_free_mask", "stress.spacing", "motion.positions",
                      "motion.velocity", "motion.mass", "motion.body", "motion.fixed_mask", "motion.spacing",
                      "body_keep_out.absorbed", "run.fault")
        self.writes = ("stress.positions", "motion.positions", "motion.velocity", "body_keep_out.absorbed")

    def fields(self) -> dict:
        return {"body_keep_out.absorbed": self.absorbed}

    def launch(self):
        ctx, m, s, k = self.ctx, self.ctx.motion, self.ctx.stress, self.k
        dim, depth = ctx.scene.dim, self.MAX_DEPTH
        motion, stress = view(m, MotionSet), view(s, StressSet)
        contact, state = view(self.contact, ContactState), view(self, KeepOutState)
        self.stress_grid.build(s.positions, s.body)
        self.motion_grid.build(m.positions, m.body)
        sg, mg = self.stress_grid.grid, self.motion_grid.grid
        wp.launch(k.keep_out_surface_closure, dim=s.count, device=ctx.device,
                  inputs=[sg, stress, contact, self.radius, depth, dim, state])
        for sweep in range(self.SWEEPS):
            # a particle put onto the other surface can find itself inside again where that
            # surface moved in the same sweep (two corners caught in each other): the later
            # sweeps move the bodies of one parity at a time against surfaces that hold still
            if sweep > 0:
                wp.copy(self.closed, s.positions)
            movers = -1 if sweep == 0 else (sweep - 1) % 2
            wp.launch(k.keep_out_stress, dim=s.count, device=ctx.device,
                      inputs=[sg, state, stress, contact, self.radius, depth, dim, movers])
        wp.launch(k.keep_out_motion_push, dim=m.count, device=ctx.device,
                  inputs=[sg, mg, state, stress, contact, motion, self.radius, depth, dim])
        wp.launch(k.keep_out_motion_apply, dim=m.count, device=ctx.device, inputs=[mg, state, motion, self.radius])

    def overlap(self) -> float:
        """Host diagnostic [cm]: the deepest any motion or stress particle of a contact body lies
        inside another contact body's surface polygon (its boundary loops; 0 when none is)."""
        return body_overlap(self.ctx)


def _inside_polygon(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Even-odd test of 2D ``points`` (N, 2) against the closed polygon ``poly`` (K, 2)."""
    x, y = points[:, 0][:, None], points[:, 1][:, None]
    xa, ya = poly[:, 0][None, :], poly[:, 1][None, :]
    xb, yb = np.roll(poly[:, 0], -1)[None, :], np.roll(poly[:, 1], -1)[None, :]
    crosses = (ya > y) != (yb > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_cross = xa + (y - ya) * (xb - xa) / (yb - ya)
    return (np.sum(crosses & (x < x_cross), axis=1) % 2) == 1


def _distance_to_polygon(points: np.ndarray, poly: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Distance of ``points`` (N, 2) to the edges ``poly[k] -> poly[k+1]`` with ``edges[k]`` True."""
    a, b = poly[edges], np.roll(poly, -1, axis=0)[edges]
    if len(a) == 0:
        return np.full(len(points), np.inf)
    t = b - a
    tt = np.maximum(np.sum(t * t, axis=1), 1e-300)
    u = np.clip(np.einsum("nkd,kd->nk", points[:, None, :] - a[None], t) / tt[None], 0.0, 1.0)
    q = a[None] + u[..., None] * t[None]
    return np.sqrt(np.min(np.sum((points[:, None, :] - q) ** 2, axis=2), axis=1))


def body_overlap(ctx, bodies=None) -> float:
    """Deepest penetration [cm] of any particle (motion or stress) of one of ``bodies`` (default:
    the bodies of the scene's :class:`wsph.scene.Contact` conditions) into another of them:
    inside that body's surface polygon (boundary loops of its stress particles, even-odd),
    measured as the distance to its free surface segments (segments on reflecting planes, such as
    the RZ axis, are not surface). 2D only; 0 when no particle is inside."""
    from ..context import conditions_of

    scene = ctx.scene
    if bodies is None:
        bodies = sorted({int(i) for c in conditions_of(scene, "contact") for i in c.bodies})
    ys = ctx.stress.positions.numpy()[:, :2]
    ym = ctx.motion.positions.numpy()[:, :2]
    nxt = ctx.stress.surface_next.numpy()
    deepest = 0.0
    for b in bodies:
        start, _ = ctx.stress.ranges[b]
        for loop in scene.bodies[b].lattice.boundary_loops:
            ring = start + np.asarray(loop, dtype=np.int64)
            poly = ys[ring]
            edges = nxt[ring] == np.roll(ring, -1)
            for o in bodies:
                if o == b:
                    continue
                pts = np.concatenate([ym[slice(*ctx.motion.ranges[o])], ys[slice(*ctx.stress.ranges[o])]])
                inside = _inside_polygon(pts, poly)
                if inside.any():
                    deepest = max(deepest, float(_distance_to_polygon(pts[inside], poly, edges).max()))
    return deepest
