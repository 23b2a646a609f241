"""Host-side launchers, one per physics stage, each feeding one kernel module.

A stage only enqueues work (``launch``): no allocation, no reads back to the host, so the
whole ordered list can be captured once as a graph and replayed. Kernel modules are
imported inside the stage constructors, so a scene that has no viscosity never even
imports ``wsph.kernels.viscosity``, let alone compiles it.
"""

from __future__ import annotations

import numpy as np
import warp as wp


class Stage:
    """One step of the step graph. ``kernels`` lists what it launches (for compilation)."""

    name = "stage"
    kernels: tuple = ()

    def launch(self) -> None:  # pragma: no cover - interface
        raise NotImplementedError


class TimeStep(Stage):
    """Stable dt from the stress particles' signal speeds and the motion particles'
    accelerations (``Scene.acceleration_cfl``), reduced on the device into the clock (or the
    scene's ``fixed_dt`` when it is set)."""

    name = "timestep"

    #: at most this many partial minima: enough threads to stream the particles, few enough
    #: for the single thread that reduces them
    max_partials = 2048

    def __init__(self, ctx, chunk: int = 256):
        from .kernels import timestep as k

        self.k = k
        self.kernels = (k.stable_step_partial, k.acceleration_step_partial, k.choose_step)
        self.ctx = ctx
        n = ctx.stress.count
        # one partial per `chunk` particles, capped
        self.partial = wp.zeros(max(1, min(self.max_partials, (n + chunk - 1) // chunk)), dtype=wp.float64,
                                device=ctx.device)
        nm = ctx.motion.count
        self.partial_motion = wp.full(max(1, min(self.max_partials, (nm + chunk - 1) // chunk)), 1.0e300,
                                      dtype=wp.float64, device=ctx.device)
        c_a = ctx.scene.acceleration_cfl
        self.acceleration_cfl = float(ctx.scene.cfl if c_a is None else c_a)
        visc = ctx.scene.viscosity
        self.c1 = float(visc.c_linear) if visc is not None else 0.0
        self.c2 = float(visc.c_quadratic) if visc is not None else 0.0

    def launch(self):
        ctx, s = self.ctx, self.ctx.stress
        # the smallest principal spacing of each neighbourhood (from the last fit): under
        # anisotropic compression it is far below the isotropic spacing
        wp.launch(self.k.stable_step_partial, dim=self.partial.shape[0], device=ctx.device,
                  inputs=[ctx.fit.min_spacing, s.sound_speed, s.velocity, s.velocity_gradient, ctx.scene.dim,
                          float(ctx.scene.cfl), self.c1, self.c2, float(ctx.scene.max_volume_change), self.partial])
        if self.acceleration_cfl > 0.0:
            # the acceleration of the last force evaluation (on the first step, the initial state's)
            m = ctx.motion
            wp.launch(self.k.acceleration_step_partial, dim=self.partial_motion.shape[0], device=ctx.device,
                      inputs=[m.spacing, m.acceleration, m.fixed_mask, ctx.scene.dim, self.acceleration_cfl,
                              self.partial_motion])
        # fixed_dt <= 0 means "adaptive" inside the kernel
        fixed = float(ctx.scene.fixed_dt) if ctx.scene.fixed_dt is not None else 0.0
        wp.launch(self.k.choose_step, dim=1, device=ctx.device,
                  inputs=[self.partial, self.partial_motion, fixed, float(ctx.scene.dt_growth),
                          float(ctx.scene.dt_max), float(ctx.scene.dt_collapse), ctx.clock, ctx.fault, ctx.overflow,
                          ctx.steps, ctx.fault_time])


class CellGridBuilder:
    """Host side of a :mod:`wsph.kernels.cell_grid` grid: its arrays and the launches of a build.

    ``dims`` (3 ints) cells of ``cell_width`` [cm] per axis (wrapped beyond), ``n_points``
    points of ``n_groups`` groups (bodies). A build is four launches and a radix sort with
    no host synchronisation, so it is captured and replayed like any other stage; ``grid``
    is the :class:`~wsph.kernels.cell_grid.CellGrid` the query kernels take.
    """

    def __init__(self, dims, cell_width: float, n_points: int, n_groups: int, device, fault=None):
        from .kernels import cell_grid as k

        self.k = k
        self.kernels = (k.cell_grid_clear_keys, k.cell_grid_keys, k.cell_grid_ranges)
        self.device = device
        self.count = int(n_points)
        groups = max(int(n_groups), 1)
        entries = int(np.prod(dims)) * groups
        if entries >= 2**31:
            raise ValueError(f"cell grid of {dims} cells x {groups} groups does not fit int32 keys")
        # twice the points: the radix sort's double buffer
        self.keys = wp.zeros(2 * max(self.count, 1), dtype=wp.int32, device=device)
        self.ids = wp.zeros(2 * max(self.count, 1), dtype=wp.int32, device=device)
        self.end_bit = max(int(entries - 1).bit_length(), 1)
        grid = k.CellGrid()
        grid.inv_width = 1.0 / float(cell_width)
        grid.dims = wp.vec3i(*[int(x) for x in dims])
        grid.groups = groups
        grid.cell_start = wp.zeros(entries, dtype=wp.int32, device=device)
        grid.cell_end = wp.zeros(entries, dtype=wp.int32, device=device)
        grid.sorted_ids = self.ids
        # the simulation's fault record (builds and queries stop once a guard trips); a grid
        # of its own (tests) gets a record that never trips
        grid.fault = fault if fault is not None else wp.zeros(8, dtype=wp.int32, device=device)
        self.grid = grid

    #: most cells per used axis, by dimension (the table wraps beyond: bounded memory)
    MAX_CELLS = {1: 1 << 22, 2: 4096, 3: 256}

    @classmethod
    def over_domain(cls, domain, dim: int, cell_width: float, n_points: int, n_groups: int, device, fault=None):
        """A grid whose cells of ``cell_width`` [cm] cover ``domain`` (lo, hi) [cm] along the
        ``dim`` used axes (at most ``MAX_CELLS[dim]`` per axis), one cell along the others."""
        lo, hi = domain
        dims = [int(min(max(np.ceil((hi[k] - lo[k]) / cell_width), 1), cls.MAX_CELLS[dim])) if k < dim else 1
                for k in range(3)]
        return cls(dims, cell_width, n_points, n_groups, device, fault)

    def build(self, positions, groups):
        """Sort ``positions`` (vec3d [cm]) with their ``groups`` (int32) into the grid."""
        k, n, g = self.k, self.count, self.grid
        if n == 0:
            return
        # empty the entries the previous build filled (O(n), not O(cells); several threads may
        # clear one entry, all writing the same zero)
        wp.launch(k.cell_grid_clear_keys, dim=n, device=self.device,
                  inputs=[self.keys, g.cell_start, g.cell_end, g.fault])
        wp.launch(k.cell_grid_keys, dim=n, device=self.device, inputs=[positions, groups, g, self.keys, self.ids])
        wp.utils.radix_sort_pairs(self.keys, self.ids, n, 0, self.end_bit)
        wp.launch(k.cell_grid_ranges, dim=n, device=self.device,
                  inputs=[self.keys, n, g.cell_start, g.cell_end, g.fault])


class NeighborSearch(Stage):
    """Cell-grid candidates -> sorted fixed-capacity lists of ``source`` neighbours of ``query``."""

    def __init__(self, ctx, name: str, query, source, capacity: int, overflow_slot: int):
        from .kernels import neighbors as k

        self.k = k
        self.kernels = (k.build_neighbor_lists,)
        self.name = name
        self.ctx = ctx
        self.query = query
        self.source = source
        # cells as wide as the largest initial search radius; the grid wraps beyond its dims,
        # which only adds candidates (the distance test is exact), never loses them
        scale = max(float(query.radius_scale.numpy().max()), 1.0)
        self.cell = float(scale * max(query.spacing.numpy().max(), source.spacing.numpy().max()))
        self.grid = CellGridBuilder.over_domain(ctx.domain, ctx.scene.dim, self.cell, source.count,
                                                len(ctx.scene.bodies), ctx.device, ctx.fault)
        self.kernels = self.kernels + self.grid.kernels
        self.overflow_slot = overflow_slot
        self.count = wp.zeros(query.count, dtype=wp.int32, device=ctx.device)
        self.allocate(capacity)

    def allocate(self, capacity: int):
        self.capacity = int(capacity)
        self.neighbors = wp.zeros((self.query.count, self.capacity), dtype=wp.int32, device=self.ctx.device)

    def launch(self):
        self.build_exact()

    def build_exact(self):
        """Lists from a fresh cell-grid query at the current positions (every step, here)."""
        self.grid.build(self.source.positions, self.source.body)
        wp.launch(self.k.build_neighbor_lists, dim=self.query.count, device=self.ctx.device,
                  inputs=[self.grid.grid, self.query.positions, self.query.spacing, self.query.radius_scale,
                          self.query.body, self.source.positions, self.source.spacing, self.ctx.planes,
                          self.neighbors, self.count, self.ctx.overflow, self.overflow_slot])


class NeighborRefresh(NeighborSearch):
    """The seed's candidate refresh: the same lists as :class:`NeighborSearch`, with the
    candidates of a particle taken from the previous step's lists (the neighbours of the
    neighbours of its neighbours) instead of a hash-grid query.

    The middle hop maps the source set back to the query set: ``partner`` is the exact
    transpose of these lists (:class:`TransposeLists`), the lists of the opposite relation
    (a :class:`NeighborSearch`), or None for a relation of a set with itself (motion->motion).
    The previous lists are copied aside first, because each thread reads other rows.

    A refresh is only as good as the lists it starts from: whenever the host changes the
    state or reallocates the lists (start, regrowth, restore), :meth:`build_exact` rebuilds
    them from the hash grid, and the partner must then be rebuilt too
    (:meth:`wsph.simulation.Simulation` does both). Within a run the lists equal the hash
    grid's while no particle gains a neighbour that was more than three hops away in the
    previous lists (tested over moving 2D and 3D scenes).
    """

    #: first two hops limited to this many spacings of the query particle (<= 0: the seed's
    #: full three hops; see :func:`wsph.kernels.neighbors.refresh_lists_rows`)
    hop_reach = 1.5

    def __init__(self, ctx, name: str, query, source, capacity: int, overflow_slot: int, partner=None,
                 bridge=None):
        self.partner = partner
        #: (transpose of the stress->motion lists, the stress->motion lists) for motion->motion
        #: pairs: candidates through a shared stress particle are added to the three hops
        self.bridge = bridge
        super().__init__(ctx, name, query, source, capacity, overflow_slot)
        from .methods import get_method

        reach = get_method(ctx.scene.method).hop_reach
        if reach is not None:  # the method preset's hop reach (the seed's: all three hops)
            self.hop_reach = float(reach)
        self.kernels = (self.k.build_neighbor_lists, self.k.refresh_lists_rows, self.k.refresh_lists_transposed,
                        self.k.refresh_add_bridged) + self.grid.kernels

    def allocate(self, capacity: int):
        super().allocate(capacity)
        self.previous = wp.zeros_like(self.neighbors)
        self.previous_count = wp.zeros_like(self.count)

    def launch(self):
        wp.copy(self.previous, self.neighbors)
        wp.copy(self.previous_count, self.count)
        self.refresh(self.previous, self.previous_count, self.neighbors, self.count)

    def refresh(self, previous, previous_count, neighbors, count):
        """Enqueue the refresh of ``previous``/``previous_count`` into ``neighbors``/``count``
        (distinct arrays of this relation's shapes), through this stage's partner."""
        common = [self.query.positions, self.query.spacing, self.query.radius_scale, self.source.positions,
                  self.source.spacing, self.ctx.planes, float(self.hop_reach), neighbors, count,
                  self.ctx.overflow, self.overflow_slot, self.ctx.fault]
        if isinstance(self.partner, TransposeLists):
            wp.launch(self.k.refresh_lists_transposed, dim=self.query.count, device=self.ctx.device,
                      inputs=[previous, previous_count, self.partner.offsets, self.partner.values] + common)
        else:
            rows, rows_count = (previous, previous_count) if self.partner is None else \
                (self.partner.neighbors, self.partner.count)
            wp.launch(self.k.refresh_lists_rows, dim=self.query.count, device=self.ctx.device,
                      inputs=[previous, previous_count, rows, rows_count] + common)
        if self.bridge is not None:
            transpose, stress_lists = self.bridge
            wp.launch(self.k.refresh_add_bridged, dim=self.query.count, device=self.ctx.device,
                      inputs=[transpose.offsets, transpose.values, stress_lists.neighbors, stress_lists.count,
                              self.query.positions, self.query.spacing, self.query.radius_scale,
                              self.source.positions, self.source.spacing, self.ctx.planes, neighbors, count,
                              self.ctx.overflow, self.overflow_slot, self.ctx.fault])


NEIGHBOR_SEARCHES = {"hash_grid": NeighborSearch, "refresh": NeighborRefresh}


def refresh_partner(ctx, lists):
    """The middle hop of a refresh of ``lists`` (one of ``ctx``'s relations): the transpose of
    the stress->motion lists when the simulation builds one, else the opposite relation's
    lists; None (the lists themselves) for motion->motion pairs."""
    if lists is ctx.stress_lists:
        return ctx.transpose if ctx.transpose is not None else ctx.motion_lists
    if lists is ctx.motion_lists:
        return ctx.stress_lists
    return None


def refresh_bridge(ctx, lists):
    """For the motion->motion pairs: (transpose, stress->motion lists), the stress particles
    that connect motion particles (see :func:`wsph.kernels.neighbors.refresh_add_bridged`)."""
    if lists is ctx.pair_lists and ctx.transpose is not None:
        return (ctx.transpose, ctx.stress_lists)
    return None


def link_refresh_partners(ctx):
    """Give every :class:`NeighborRefresh` of ``ctx`` its middle hop (:func:`refresh_partner`)."""
    for lists in (ctx.stress_lists, ctx.motion_lists, ctx.pair_lists):
        if isinstance(lists, NeighborRefresh):
            lists.partner = refresh_partner(ctx, lists)
            lists.bridge = refresh_bridge(ctx, lists)


class TransposeLists(Stage):
    """Exact transpose of a neighbour relation: for each source particle, who lists it.

    Used by the compatible momentum sweep: motion particle ``a`` gathers from every stress
    particle whose list contains ``a``. Built by a stable radix sort of (neighbour, owner)
    pairs and a binary search for the row offsets: no atomics, deterministic.
    """

    def __init__(self, ctx, name: str, lists: NeighborSearch, n_targets: int):
        from .kernels import neighbors as k

        self.k = k
        self.kernels = (k.transpose_keys, k.transpose_offsets)
        self.name = name
        self.ctx = ctx
        self.lists = lists
        self.n_targets = int(n_targets)
        self.offsets = wp.zeros(self.n_targets + 1, dtype=wp.int32, device=ctx.device)
        self.end_bit = max(int(self.n_targets).bit_length(), 1)
        self.resize()

    def resize(self):
        """(Re)allocate for the lists' current capacity (call before capturing)."""
        self.n_pairs = self.lists.query.count * self.lists.capacity
        self.keys = wp.zeros(2 * self.n_pairs, dtype=wp.int32, device=self.ctx.device)
        self.values = wp.zeros(2 * self.n_pairs, dtype=wp.int32, device=self.ctx.device)

    def launch(self):
        lists = self.lists
        wp.launch(self.k.transpose_keys, dim=(lists.query.count, lists.capacity), device=self.ctx.device,
                  inputs=[lists.neighbors, lists.count, self.n_targets, self.keys, self.values])
        wp.utils.radix_sort_pairs(self.keys, self.values, self.n_pairs, 0, self.end_bit)
        wp.launch(self.k.transpose_offsets, dim=self.n_targets + 1, device=self.ctx.device,
                  inputs=[self.keys, self.n_pairs, self.offsets])


class FitGeometry(Stage):
    """Position-only MLS coefficients of every stress particle (shared by two sweeps)."""

    name = "fit geometry"

    def __init__(self, ctx, lists: NeighborSearch):
        from .kernels import deformation as k

        self.k = k
        self.kernels = (k.stress_fit_geometry,)
        self.ctx = ctx
        self.lists = lists
        n, d = ctx.stress.count, ctx.device
        self.b = wp.zeros(n, dtype=wp.mat33d, device=d)
        self.minv = wp.zeros(n, dtype=wp.mat33d, device=d)
        self.dbar = wp.zeros(n, dtype=wp.vec3d, device=d)
        self.wsum = wp.zeros(n, dtype=wp.float64, device=d)
        self.e = wp.zeros(n, dtype=wp.vec3d, device=d)
        #: smallest principal spacing of the neighbourhood [cm] (the time step's length)
        self.min_spacing = wp.array(ctx.stress.spacing.numpy(), dtype=wp.float64, device=d)
        #: per stress particle, the map applied to an offset before its MLS weight: the lists'
        #: own (the support that follows the stretch, wsph/support.py) or the identity
        self.weight_map = getattr(lists, "weight_map", None)
        if self.weight_map is None:
            self.weight_map = wp.array(np.tile(np.eye(3), (n, 1, 1)), dtype=wp.mat33d, device=d)

    def arrays(self):
        return [self.b, self.minv, self.dbar, self.wsum, self.e]

    def checkpoint_arrays(self) -> dict:
        # the next step's time step reads the smallest spacing of this step's fit
        return {"min_spacing": self.min_spacing}

    def launch(self):
        ctx, s, m = self.ctx, self.ctx.stress, self.ctx.motion
        wp.launch(self.k.stress_fit_geometry, dim=s.count, device=ctx.device,
                  inputs=[s.positions, s.spacing, self.weight_map, self.lists.neighbors, self.lists.count,
                          m.positions, ctx.planes, ctx.scene.dim] + self.arrays() + [self.min_spacing])


class IntegrationCorrection(Stage):
    """Correction ``(xi, Xi)`` of the compatible gradient that makes the discrete divergence
    theorem hold (:mod:`wsph.kernels.quadrature`): ``iterations`` preconditioned CG
    iterations per step from the previous step's solution, then ``sweeps`` damped Jacobi
    sweeps on ``xi``; :meth:`solve` converges it fully (at the start)."""

    name = "integration correction"
    #: > 0: the first moments (effective volumes of the motion particles) are held too, and may
    #: change at this cost relative to the Jacobi diagonal; 0: only the integration constraint
    #: (measured in docs/exactness.md: holding the first moments did not help the Sod rarefaction
    #: and slowed the solve)
    moment_penalty = 0.0
    #: damped Jacobi sweeps on ``xi`` after the CG iterations of each step, and their weight
    #: (below 2 / the largest eigenvalue of D^-1 K, about 2.7 in 1D: 0.5 leaves room): the CG
    #: takes out the smooth error, the sweeps each particle's own residual
    sweeps = 4
    relaxation = 0.5
    chunk = 256
    max_partials = 1024

    def __init__(self, ctx, lists: NeighborSearch, transpose: TransposeLists, fit: FitGeometry, iterations: int):
        from .kernels import deformation as kd
        from .kernels import quadrature as k

        self.k, self.kd = k, kd
        self.kernels = (k.interior_set, k.jacobi_diagonal, k.correction_moments, k.start_residual, k.partial_dot,
                        k.finish_dot, k.step_solution, k.step_direction, k.shift_scalars, kd.correction_fit)
        self.ctx, self.lists, self.transpose, self.fit = ctx, lists, transpose, fit
        self.iterations = int(iterations)
        d, nm, ns = ctx.device, ctx.motion.count, ctx.stress.count

        def pair(n):
            return wp.zeros(n, dtype=wp.vec3d, device=d), wp.zeros(n, dtype=wp.mat33d, device=d)

        self.xi, self.xi_m = pair(nm)
        self.residual, self.residual_m = pair(nm)
        self.preconditioned, self.preconditioned_m = pair(nm)
        self.direction, self.direction_m = pair(nm)
        self.applied, self.applied_m = pair(nm)
        self.mean, self.slope = pair(ns)
        self.direction_mean, self.direction_slope = pair(ns)
        self.inverse_diagonal = wp.zeros(nm, dtype=wp.vec3d, device=d)
        self.inverse_diagonal_m = wp.zeros(nm, dtype=wp.vec3d, device=d)
        self.interior = wp.zeros(nm, dtype=wp.int32, device=d)
        self.cg = wp.zeros(k.CG_SIZE, dtype=wp.float64, device=d)
        self.partial = wp.zeros(max(1, min(self.max_partials, (nm + self.chunk - 1) // self.chunk)),
                                dtype=wp.float64, device=d)
        self.stress_open = wp.array(open_stress_particles(ctx.scene, ctx.stress.fixed_mask.numpy()),
                                    dtype=wp.int32, device=d)
        # contact faces (the contact stage's normal and corner tangent; zero without contact)
        self.no_contact = wp.zeros(ns, dtype=wp.vec3d, device=d)

    def _contact_arrays(self):
        """(normal, tangent, face vector) of the contact faces, read by the constraint."""
        contact = self.ctx.contact
        if contact is None:
            return self.no_contact, self.no_contact, self.no_contact
        return contact.normal, contact.tangent, contact.face_e

    def arrays(self):
        """What the momentum and deformation sweeps take: xi, Xi, their fit (mean, slope), on."""
        return [self.xi, self.xi_m, self.mean, self.slope, 1]

    def checkpoint_arrays(self) -> dict:
        return {"xi": self.xi, "xi_moment": self.xi_m}

    def state_arrays(self) -> list:
        return [self.xi, self.xi_m]

    def _dot(self, x, xm, y, ym, slot):
        wp.launch(self.k.partial_dot, dim=self.partial.shape[0], device=self.ctx.device,
                  inputs=[x, xm, y, ym, self.partial])
        wp.launch(self.k.finish_dot, dim=1, device=self.ctx.device, inputs=[self.partial, slot, self.cg])

    def _fit(self, field, field_m, mean, slope):
        ctx, s, m = self.ctx, self.ctx.stress, self.ctx.motion
        wp.launch(self.kd.correction_fit, dim=s.count, device=ctx.device,
                  inputs=[s.positions, s.spacing, self.lists.neighbors, self.lists.count, m.positions, field, field_m,
                          ctx.planes, self.fit.minv, self.fit.dbar, self.fit.wsum, mean, slope])

    def _moments(self, field, field_m, mean, slope, base):
        """The conditions (base 1) or their linear part (base 0) into applied/applied_m."""
        ctx, m, s = self.ctx, self.ctx.motion, self.ctx.stress
        wp.launch(self.k.correction_moments, dim=m.count, device=ctx.device,
                  inputs=[m.positions, self.transpose.offsets, self.transpose.values, s.positions, s.spacing,
                          s.density, s.mass] + self.fit.arrays()
                  + [s.fixed_mask, self._contact_arrays()[0], self._contact_arrays()[2], field, field_m, mean, slope,
                     float(base), self.interior, self.inverse_diagonal_m,
                     float(self.moment_penalty), ctx.planes, ctx.scene.dim, ctx.scene.n_hoop, self.applied,
                     self.applied_m])

    def _start(self):
        ctx, m, s, k = self.ctx, self.ctx.motion, self.ctx.stress, self.k
        wp.launch(k.interior_set, dim=m.count, device=ctx.device,
                  inputs=[self.transpose.offsets, self.transpose.values, self.stress_open,
                          self._contact_arrays()[0], self._contact_arrays()[1], m.fixed_mask, self.interior])
        wp.launch(k.jacobi_diagonal, dim=m.count, device=ctx.device,
                  inputs=[m.positions, self.transpose.offsets, self.transpose.values, s.positions, s.spacing,
                          s.density, s.mass, self.fit.minv, self.fit.dbar, self.fit.wsum, self.interior,
                          int(self.moment_penalty > 0.0), ctx.planes, ctx.scene.n_hoop, self.inverse_diagonal,
                          self.inverse_diagonal_m])
        self._fit(self.xi, self.xi_m, self.mean, self.slope)
        self._moments(self.xi, self.xi_m, self.mean, self.slope, 1.0)
        wp.launch(k.start_residual, dim=m.count, device=ctx.device,
                  inputs=[self.applied, self.applied_m, self.inverse_diagonal, self.inverse_diagonal_m, self.residual,
                          self.residual_m, self.preconditioned, self.preconditioned_m, self.direction,
                          self.direction_m])
        self._dot(self.residual, self.residual_m, self.preconditioned, self.preconditioned_m, k.RZ)

    def _iterate(self):
        ctx, m, k = self.ctx, self.ctx.motion, self.k
        self._fit(self.direction, self.direction_m, self.direction_mean, self.direction_slope)
        self._moments(self.direction, self.direction_m, self.direction_mean, self.direction_slope, 0.0)
        self._dot(self.direction, self.direction_m, self.applied, self.applied_m, k.PKP)
        wp.launch(k.step_solution, dim=m.count, device=ctx.device,
                  inputs=[self.cg, self.direction, self.direction_m, self.applied, self.applied_m,
                          self.inverse_diagonal, self.inverse_diagonal_m, self.xi, self.xi_m, self.residual,
                          self.residual_m, self.preconditioned, self.preconditioned_m])
        self._dot(self.residual, self.residual_m, self.preconditioned, self.preconditioned_m, k.RZ_NEW)
        wp.launch(k.step_direction, dim=m.count, device=ctx.device,
                  inputs=[self.cg, self.preconditioned, self.preconditioned_m, self.direction, self.direction_m])
        wp.launch(k.shift_scalars, dim=1, device=ctx.device, inputs=[self.cg])

    def launch(self):
        self._start()
        for _ in range(self.iterations):
            self._iterate()
        for _ in range(self.sweeps):
            self._start()
            wp.launch(self.k.relax_solution, dim=self.ctx.motion.count, device=self.ctx.device,
                      inputs=[self.xi, self.preconditioned, float(self.relaxation)])
        self._fit(self.xi, self.xi_m, self.mean, self.slope)

    def residual_norm(self) -> float:
        """Largest |r_a| of the integration constraint on the interior set (host read)."""
        return float(np.abs(self.residual.numpy()).max()) if self.ctx.motion.count else 0.0

    def solve(self, tolerance: float = 1.0e-14, max_iterations: int = 50000, check: int = 50) -> dict:
        """Converge the correction at the current positions (host loop; outside the captured step).

        Runs CG until the largest interior residual of the integration constraint is below
        ``tolerance`` times the area scale ``max_s V_s / h_s`` (or ``max_iterations``),
        restarting twice from the solution so the residual it reports is computed afresh.
        Returns {"iterations", "residual", "scale"}."""
        s = self.ctx.stress
        scale = float(np.max(s.mass.numpy() / s.density.numpy() / s.spacing.numpy())) if s.count else 1.0
        done = 0
        for _ in range(3):
            self._start()
            now = self.residual_norm()
            while done < max_iterations and now > tolerance * scale:
                for _ in range(check):
                    self._iterate()
                done += check
                now = self.residual_norm()
            self._start()
            if self.residual_norm() <= tolerance * scale:
                break
        self._fit(self.xi, self.xi_m, self.mean, self.slope)
        return {"iterations": done, "residual": self.residual_norm(), "scale": scale}


def open_stress_particles(scene, fixed_mask: np.ndarray) -> np.ndarray:
    """1 for stress particles whose neighbourhood is open: surface particles that stay one-sided
    once the mirror images in reflecting planes are counted, and particles with a velocity
    prescribed by a :class:`~wsph.scene.FixedVelocity` (not by a reflecting plane)."""
    from .scene import FixedVelocity
    from .state import _needs_extra_layer

    boundary = np.concatenate([b.lattice.stress_boundary for b in scene.bodies]).astype(np.int32)
    out = _needs_extra_layer(scene, boundary).astype(np.int32)
    starts = np.concatenate([[0], np.cumsum([b.lattice.n_stress for b in scene.bodies])]).astype(int)
    for bc in scene.boundary_conditions:
        if isinstance(bc, FixedVelocity) and bc.particles == "stress":
            local = np.arange(scene.bodies[bc.body].lattice.n_stress)[np.asarray(bc.indices, dtype=np.int64).ravel()]
            out[starts[bc.body] + local] = 1
    return out


class CompatibleMomentum(Stage):
    """Acceleration of motion particles as the adjoint of the stress-particle velocity gradient."""

    name = "momentum (compatible)"

    def __init__(self, ctx, transpose: TransposeLists, fit: FitGeometry, constraint_normal=None, constraint_e=None,
                 correction=None):
        from .kernels import momentum as k

        self.k = k
        self.kernels = (k.compatible_acceleration,)
        self.ctx = ctx
        self.transpose = transpose
        self.fit = fit
        # velocities prescribed along a normal (contact); zero when the scene has no contact
        self.constraint_normal = constraint_normal if constraint_normal is not None else \
            wp.zeros(ctx.stress.count, dtype=wp.vec3d, device=ctx.device)
        self.correction = correction_arrays(ctx, correction)
        # and the face vector that replaces the fit's e there (kernels.contact.face_gradient_vector)
        self.constraint_e = constraint_e if constraint_e is not None else \
            wp.zeros(ctx.stress.count, dtype=wp.vec3d, device=ctx.device)

    def launch(self):
        ctx, m, s = self.ctx, self.ctx.motion, self.ctx.stress
        wp.launch(self.k.compatible_acceleration, dim=m.count, device=ctx.device,
                  inputs=[m.positions, m.mass, self.transpose.offsets, self.transpose.values, s.positions,
                          s.spacing, self.fit.weight_map, s.stress, s.viscous_stress, s.density, s.mass]
                  + self.fit.arrays()
                  + [s.fixed_mask, self.constraint_normal, self.constraint_e] + self.correction + [1.0, ctx.planes, ctx.scene.dim,
                                                                                ctx.scene.n_hoop, m.acceleration])


def correction_arrays(ctx, correction) -> list:
    """The (xi, Xi, mean, slope, on) arguments of the corrected sweeps; placeholders when off."""
    if correction is not None:
        return correction.arrays()
    d = ctx.device
    return [wp.zeros(1, dtype=wp.vec3d, device=d), wp.zeros(1, dtype=wp.mat33d, device=d),
            wp.zeros(1, dtype=wp.vec3d, device=d), wp.zeros(1, dtype=wp.mat33d, device=d), 0]


class DirectMomentum(Stage):
    """The seed paper's eq. (1): MLS stress divergence at motion particles, plus hoop terms.

    Motion particle ``a`` fits over the stress particles that list it (the exact transpose of
    the stress->motion lists), so both MLS fits of the method use one symmetric neighbour
    relation (:func:`wsph.kernels.momentum.direct_acceleration`; docs/seed_method.md says why).
    """

    name = "momentum (direct MLS divergence)"

    def __init__(self, ctx, transpose: "TransposeLists"):
        from .kernels import momentum as k

        self.k = k
        self.kernels = (k.direct_acceleration,)
        self.ctx = ctx
        self.transpose = transpose

    def launch(self):
        ctx, m, s = self.ctx, self.ctx.motion, self.ctx.stress
        wp.launch(self.k.direct_acceleration, dim=m.count, device=ctx.device,
                  inputs=[m.positions, m.spacing, self.transpose.offsets, self.transpose.values, s.positions,
                          s.stress, s.viscous_stress, s.density, s.spacing, ctx.planes, ctx.scene.dim,
                          ctx.scene.n_hoop, m.acceleration, m.density, m.spacing])


class Kick(Stage):
    """Half-step velocities of motion particles, with prescribed components imposed."""

    name = "kick"

    def __init__(self, ctx):
        from .kernels import integrate as k

        self.k = k
        self.kernels = (k.kick,)
        self.ctx = ctx

    def launch(self):
        ctx, m = self.ctx, self.ctx.motion
        wp.launch(self.k.kick, dim=m.count, device=ctx.device,
                  inputs=[ctx.clock, m.acceleration, m.fixed_mask, m.fixed_velocity, m.mass, ctx.scene.dim, m.velocity,
                          ctx.budget.force_work, ctx.budget.constraint_work])


class Deformation(Stage):
    """Interpolated velocity and velocity gradient at stress particles."""

    name = "deformation"

    def __init__(self, ctx, lists: NeighborSearch, fit: FitGeometry, correction=None):
        from .kernels import deformation as k

        self.k = k
        self.kernels = (k.stress_velocity_gradient,)
        self.ctx = ctx
        self.lists = lists
        self.fit = fit
        self.correction = correction_arrays(ctx, correction)

    def launch(self):
        ctx, m, s = self.ctx, self.ctx.motion, self.ctx.stress
        wp.launch(self.k.stress_velocity_gradient, dim=s.count, device=ctx.device,
                  inputs=[s.positions, s.spacing, self.fit.weight_map, self.lists.neighbors, self.lists.count,
                          m.positions, m.velocity, ctx.planes] + self.fit.arrays()
                  + [s.fixed_mask, s.fixed_velocity] + self.correction + [ctx.scene.dim, ctx.scene.n_hoop,
                                                                          s.velocity, s.velocity_gradient])


class HourglassHeating(Stage):
    """Compatible energy scheme: the hourglass heat with the kick's time-centred velocity, after
    the kick (:func:`wsph.kernels.integrate.centred_dissipation`, then the hourglass module's
    hand-over to the stress particles), so it equals the kinetic energy the force removed."""

    name = "hourglass heat"

    def __init__(self, ctx, hourglass):
        from .kernels import integrate as k

        self.k = k
        self.kernels = (k.centred_dissipation, hourglass.k.hourglass_heating)
        self.ctx, self.hourglass = ctx, hourglass

    def launch(self):
        ctx, m, s, hg = self.ctx, self.ctx.motion, self.ctx.stress, self.hourglass
        wp.launch(self.k.centred_dissipation, dim=m.count, device=ctx.device,
                  inputs=[hg.acceleration_before, m.acceleration, m.mass, m.velocity, hg.dissipation])
        wp.launch(hg.k.hourglass_heating, dim=s.count, device=ctx.device,
                  inputs=[ctx.clock, s.positions, s.spacing, s.mass, hg.stress_lists.neighbors,
                          hg.stress_lists.count, m.positions, ctx.planes, hg.dissipation, hg.owner_weight,
                          s.energy])


class StressPowerHeating(Stage):
    """Half of the kick's stress work into the internal energy (compatible energy scheme,
    :func:`wsph.kernels.deformation.stress_power_heating`). ``old=True``: before the kick, with
    the gradient of ``v^{n-1/2}`` at the current positions (computed here into scratch arrays);
    otherwise after the deformation (and contact) stage, with the gradient of ``v^{n+1/2}``."""

    def __init__(self, ctx, lists: NeighborSearch, fit: FitGeometry, correction=None, old: bool = False):
        from .kernels import deformation as k

        self.k = k
        self.old = old
        self.name = "stress work (v^{n-1/2})" if old else "stress work (v^{n+1/2})"
        self.kernels = (k.stress_power_heating,) + ((k.stress_velocity_gradient,) if old else ())
        self.ctx, self.lists, self.fit = ctx, lists, fit
        from .kernels import continuity
        from .state import carries_volume

        #: the carried half-step volume takes the same two halves as the energy (gradient density)
        self.continuity = continuity if carries_volume(ctx.scene) else None
        if self.continuity is not None:
            self.kernels += (continuity.carried_volume_increment,)
        self.correction = correction_arrays(ctx, correction)
        if old:
            self.velocity = wp.zeros(ctx.stress.count, dtype=wp.vec3d, device=ctx.device)
            self.velocity_gradient = wp.zeros(ctx.stress.count, dtype=wp.mat33d, device=ctx.device)

    def launch(self):
        ctx, m, s = self.ctx, self.ctx.motion, self.ctx.stress
        lg = s.velocity_gradient
        if self.old:
            lg = self.velocity_gradient
            wp.launch(self.k.stress_velocity_gradient, dim=s.count, device=ctx.device,
                      inputs=[s.positions, s.spacing, self.fit.weight_map, self.lists.neighbors,
                              self.lists.count, m.positions, m.velocity, ctx.planes] + self.fit.arrays()
                      + [s.fixed_mask, s.fixed_velocity] + self.correction + [ctx.scene.dim, ctx.scene.n_hoop,
                                                                              self.velocity, lg])
        wp.launch(self.k.stress_power_heating, dim=s.count, device=ctx.device,
                  inputs=[ctx.clock, lg, s.stress, s.viscous_stress, s.density, s.mass, s.energy,
                          ctx.budget.stress_heat])
        if self.continuity is not None:
            wp.launch(self.continuity.carried_volume_increment, dim=s.count, device=ctx.device,
                      inputs=[ctx.clock, lg, s.density, s.carried_volume])


class ScalarViscosityStage(Stage):
    """1D scalar von Neumann-Richtmyer viscous stress from the velocity gradient."""

    name = "viscosity"

    def __init__(self, ctx):
        from .kernels import viscosity as k

        self.k = k
        self.kernels = (k.scalar_viscosity,)
        self.ctx = ctx

    def launch(self):
        ctx, s, v = self.ctx, self.ctx.stress, self.ctx.scene.viscosity
        wp.launch(self.k.scalar_viscosity, dim=s.count, device=ctx.device,
                  inputs=[s.velocity_gradient, s.density, s.sound_speed, s.spacing, float(v.c_linear),
                          float(v.c_quadratic), float(v.hoop_factor), s.viscous_stress])


class Continuity(Stage):
    """Density, spacing and position of stress particles."""

    name = "continuity"

    def __init__(self, ctx):
        from .kernels import continuity as k

        self.k = k
        self.kernels = (k.continuity_and_drift,)
        self.ctx = ctx
        #: stress->stress lists when the density follows the stress particles' own motion
        self.lattice = getattr(ctx, "stress_stress_lists", None)
        if self.lattice is not None:
            self.kernels = (k.stress_lattice_gradient, k.continuity_lattice_and_drift)
            self.lattice_gradient = wp.zeros(ctx.stress.count, dtype=wp.mat33d, device=ctx.device)
        from .state import carries_volume

        #: compatible energy scheme: the density is predicted from the carried half-step volume
        self.carried = carries_volume(ctx.scene)
        if self.carried:
            self.kernels = (k.continuity_carried_and_drift,)

    def launch(self):
        ctx, s = self.ctx, self.ctx.stress
        if self.lattice is not None:
            wp.launch(self.k.stress_lattice_gradient, dim=s.count, device=ctx.device,
                      inputs=[s.positions, s.spacing, self.lattice.neighbors, self.lattice.count, s.velocity,
                              ctx.planes, ctx.scene.dim, ctx.scene.n_hoop, self.lattice_gradient])
            wp.launch(self.k.continuity_lattice_and_drift, dim=s.count, device=ctx.device,
                      inputs=[ctx.clock, s.velocity, s.velocity_gradient, self.lattice_gradient, ctx.scene.dim,
                              s.density, s.density_old, s.spacing, s.positions])
            return
        if self.carried:
            wp.launch(self.k.continuity_carried_and_drift, dim=s.count, device=ctx.device,
                      inputs=[ctx.clock, s.velocity, s.velocity_gradient, s.carried_volume, ctx.scene.dim, s.density,
                              s.density_old, s.spacing, s.positions])
            return
        wp.launch(self.k.continuity_and_drift, dim=s.count, device=ctx.device,
                  inputs=[ctx.clock, s.velocity, s.velocity_gradient, ctx.scene.dim, s.density, s.density_old,
                          s.spacing, s.positions])


class IdealGasStage(Stage):
    """Energy update and ideal-gas pressure on one body's stress particles."""

    def __init__(self, ctx, body: int):
        from .kernels import eos_ideal_gas as k

        self.k = k
        # the energy's volume change from the velocity gradient where the density is not L's
        self.gradient_volume = int(ctx.scene.density_update == "stress_lattice")
        self.kernels = (k.ideal_gas_update, k.ideal_gas_state)
        self.ctx = ctx
        self.body = body
        self.name = f"eos[{ctx.scene.bodies[body].name}]"
        a, b = ctx.stress.ranges[body]
        s = ctx.stress
        # views of this body's slice: each body may have its own material
        self.views = {f: getattr(s, f)[a:b] for f in ("velocity_gradient", "viscous_stress", "density",
                                                      "density_old", "energy", "pressure", "sound_speed", "stress")}
        self.n = b - a
        self.gamma = float(ctx.scene.bodies[body].material.gamma)

    def initialise(self):
        v, ctx = self.views, self.ctx
        wp.launch(self.k.ideal_gas_state, dim=self.n, device=ctx.device,
                  inputs=[v["density"], v["energy"], self.gamma, float(ctx.scene.sound_speed_floor),
                          v["pressure"], v["sound_speed"], v["stress"]])

    def launch(self):
        v, ctx = self.views, self.ctx
        wp.launch(self.k.ideal_gas_update, dim=self.n, device=ctx.device,
                  inputs=[ctx.clock, v["velocity_gradient"], v["viscous_stress"], v["density"], v["density_old"],
                          self.gamma, float(ctx.scene.energy_floor), float(ctx.scene.sound_speed_floor),
                          int(ctx.staggered_energy), self.gradient_volume, v["energy"], v["pressure"],
                          v["sound_speed"], v["stress"]])


class Drift(Stage):
    name = "drift"

    def __init__(self, ctx):
        from .kernels import integrate as k

        self.k = k
        self.kernels = (k.drift,)
        self.ctx = ctx

    def launch(self):
        ctx, m = self.ctx, self.ctx.motion
        wp.launch(self.k.drift, dim=m.count, device=ctx.device, inputs=[ctx.clock, ctx.planes, m.velocity, m.positions])


class Guards(Stage):
    """Non-finite values, non-positive density, particles leaving the domain; then t += dt."""

    name = "guards"

    def __init__(self, ctx):
        from .kernels import guards as k
        from .kernels import timestep as t

        self.k = k
        self.t = t
        self.kernels = (k.check_stress_particles, k.check_motion_particles, t.advance_clock)
        self.ctx = ctx
        lo, hi = ctx.domain
        self.lo = wp.vec3d(*lo)
        self.hi = wp.vec3d(*hi)

    def launch(self):
        ctx, m, s = self.ctx, self.ctx.motion, self.ctx.stress
        wp.launch(self.k.check_stress_particles, dim=s.count, device=ctx.device,
                  inputs=[ctx.clock, ctx.steps, s.positions, s.density, s.energy, s.pressure, self.lo, self.hi,
                          ctx.fault, ctx.fault_time])
        wp.launch(self.k.check_motion_particles, dim=m.count, device=ctx.device,
                  inputs=[ctx.clock, ctx.steps, m.positions, m.velocity, self.lo, self.hi, ctx.fault, ctx.fault_time])
        wp.launch(self.t.advance_clock, dim=1, device=ctx.device, inputs=[ctx.clock, ctx.steps])


class TensorViscosityStage(Stage):
    """Tensor von Neumann-Richtmyer viscosity (principal directions of D)."""

    name = "viscosity (tensor)"

    def __init__(self, ctx):
        from .kernels import viscosity_tensor as k

        self.k = k
        self.ctx = ctx
        self.shock_normal = ctx.scene.viscosity.transverse_factor is not None
        self.kernels = (k.shock_normal_viscosity,) if self.shock_normal else (k.tensor_viscosity,)

    def launch(self):
        ctx, s, v = self.ctx, self.ctx.stress, self.ctx.scene.viscosity
        if self.shock_normal:
            wp.launch(self.k.shock_normal_viscosity, dim=s.count, device=ctx.device,
                      inputs=[s.velocity_gradient, s.density, s.sound_speed, s.spacing, float(v.c_linear),
                              float(v.c_quadratic), float(v.transverse_factor), ctx.scene.dim + ctx.scene.n_hoop,
                              s.viscous_stress])
        else:
            wp.launch(self.k.tensor_viscosity, dim=s.count, device=ctx.device,
                      inputs=[s.velocity_gradient, s.density, s.sound_speed, s.spacing, float(v.c_linear),
                              float(v.c_quadratic), s.viscous_stress])


class SurfaceStress(Stage):
    """Outward normals of free surfaces, the plane-stress state of free-surface particles of
    bodies with strength (:attr:`wsph.scene.FreeSurface.plane_stress`), then the free-surface
    and reflecting-plane projections of the stress and viscous stress (after the constitutive
    update of the step)."""

    name = "surface stress"

    def __init__(self, ctx, fit: FitGeometry, contact=None):
        from .kernels import boundary as k
        from .kernels import eos_mie_gruneisen as mg
        from .scene import FreeSurface

        self.k = k
        self.mg = mg
        self.kernels = (k.surface_normals, k.project_surface_stress, k.surface_work_correction)
        self.ctx = ctx
        self.fit = fit
        #: a :class:`ContactStage` whose stress condition replaces the free one where bodies touch
        self.contact = contact
        n, d = ctx.stress.count, ctx.device
        self.raw_stress = wp.zeros(n, dtype=wp.mat33d, device=d)
        self.raw_viscous_stress = wp.zeros(n, dtype=wp.mat33d, device=d)
        #: projected minus unprojected stress of the last step [Mbar] (for the work correction)
        self.stress_change = wp.zeros(n, dtype=wp.mat33d, device=d)
        #: bodies with strength whose free-surface particles are in plane stress: (range, EOS params)
        self.plane_stress = []
        plane = {int(c.body) for c in ctx.scene.boundary_conditions if isinstance(c, FreeSurface) and c.plane_stress}
        for b, body in enumerate(ctx.scene.bodies):
            material = body.material
            if b in plane and getattr(material, "strength", None) is not None:
                self.plane_stress.append((ctx.stress.ranges[b], mie_gruneisen_params(material.eos)
                                          + [float(material.shear_modulus), float(ctx.scene.sound_speed_floor)]))
        self.updated_stress = self.raw_stress  # the same array unless plane stress changes the pressure
        if self.plane_stress:
            self.kernels = self.kernels + (mg.mie_gruneisen_plane_stress_surface,)
            self.no_contact = wp.zeros(n, dtype=wp.vec3d, device=d)
            self.updated_stress = wp.zeros(n, dtype=wp.mat33d, device=d)

    def checkpoint_arrays(self):
        # the unprojected stresses of the last step are read by the next step's contact search
        return {"stress_change": self.stress_change, "raw_stress": self.raw_stress,
                "raw_viscous_stress": self.raw_viscous_stress}

    def launch(self):
        ctx, s = self.ctx, self.ctx.stress
        wp.launch(self.k.surface_normals, dim=s.count, device=ctx.device,
                  inputs=[s.positions, self.fit.dbar, s.free_surface, s.surface_prev, s.surface_next,
                          s.shear_free_mask, ctx.scene.dim, s.normal])
        if self.plane_stress:
            # the stress the constitutive update did its work with, before plane stress changes
            # the pressure (the work correction counts that change too)
            wp.copy(self.updated_stress, s.stress)
            if self.contact is not None:
                contact_normal, contact_tangent = self.contact.normal, self.contact.tangent
            else:
                contact_normal = contact_tangent = self.no_contact
            for (a, b), params in self.plane_stress:
                wp.launch(self.mg.mie_gruneisen_plane_stress_surface, dim=b - a, device=ctx.device,
                          inputs=[s.normal[a:b], s.free_surface[a:b], contact_normal[a:b], contact_tangent[a:b],
                                  s.deviatoric_stress[a:b], s.energy[a:b]] + params
                          + [s.density[a:b], s.pressure[a:b], s.sound_speed[a:b], s.stress[a:b]])
        wp.copy(self.raw_stress, s.stress)
        wp.copy(self.raw_viscous_stress, s.viscous_stress)
        wp.launch(self.k.project_surface_stress, dim=s.count, device=ctx.device,
                  inputs=[s.normal, s.free_surface, s.shear_free_mask, s.stress, s.viscous_stress])
        if self.contact is not None:
            self.contact.launch_stress(self.raw_stress, self.raw_viscous_stress)
        if ctx.staggered_energy:
            return  # the stress work is taken with the projected stress the force used
        wp.launch(self.k.surface_work_correction, dim=s.count, device=ctx.device,
                  inputs=[ctx.clock, s.free_surface, s.shear_free_mask, s.velocity_gradient, s.density,
                          s.density_old, self.updated_stress, self.raw_viscous_stress, s.stress, s.viscous_stress,
                          self.stress_change, s.energy])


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

    def __init__(self, ctx, fit: FitGeometry, conditions):
        from .kernels import contact as k
        from .scene import Contact, RigidWall

        self.k = k
        self.ctx = ctx
        self.fit = fit
        scene, s, d = ctx.scene, ctx.stress, ctx.device
        n = s.count
        pairs = [c for c in conditions if isinstance(c, Contact)]
        walls = [c for c in conditions if isinstance(c, RigidWall)]
        self.kernels = (k.contact_velocity, k.contact_stress)
        surface = np.zeros(n, dtype=np.int32)
        prev = np.arange(n, dtype=np.int32)
        nxt = np.arange(n, dtype=np.int32)
        paired = {int(i) for c in pairs for i in c.bodies}
        rings = {}  # body -> indices of its surface (loop) particles in the packed stress set
        for b in sorted({int(i) for c in conditions for i in c.bodies}):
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

    def checkpoint_arrays(self):
        return {"normal": self.normal, "face_e": self.face_e}

    def launch(self, detect_only: bool = False):
        ctx, s = self.ctx, self.ctx.stress
        surf = self.surface_stage
        outputs = [self.normal, self.speed, self.tangent, self.partner, self.partner_t, self.normal_velocities,
                   self.gap]
        if self.grid is not None and ctx.scene.dim == 3:
            self.grid.build(s.positions, s.body)
            wp.launch(self.k.contact_detect_3d, dim=s.count, device=ctx.device,
                      inputs=[self.grid.grid, ctx.clock, s.positions, s.spacing, s.body, self.contact_surface,
                              s.shear_free_mask, s.velocity, surf.raw_stress, surf.raw_viscous_stress, s.density,
                              s.sound_speed, self.fit.dbar, float(self.search_scale), float(self.tolerance)]
                      + outputs + [self.face_e])
        elif self.grid is not None:
            self.grid.build(s.positions, s.body)
            wp.launch(self.k.contact_detect, dim=s.count, device=ctx.device,
                      inputs=[self.grid.grid, ctx.clock, s.positions, s.spacing, s.body, self.contact_surface,
                              self.loop_prev, self.loop_next, s.surface_prev, s.surface_next, s.shear_free_mask,
                              s.velocity, surf.raw_stress, surf.raw_viscous_stress, s.density, s.sound_speed,
                              s.mass, float(self.search_scale), float(self.tolerance), ctx.scene.dim,
                              ctx.scene.n_hoop] + outputs + [self.face_e])
        for w, (side, axis, position, tolerance) in enumerate(self.walls):
            # the first launch of the step resets the outputs; later ones leave contacts found
            after = 1 if (self.grid is not None or w > 0) else 0
            wp.launch(self.k.rigid_wall_detect, dim=s.count, device=ctx.device,
                      inputs=[ctx.clock, s.positions, s.spacing, side, axis, position, self.loop_prev,
                              self.loop_next, s.surface_prev, s.surface_next, s.shear_free_mask, s.velocity,
                              surf.raw_stress, surf.raw_viscous_stress, s.density, s.sound_speed, s.mass,
                              self.fit.dbar, tolerance, ctx.scene.dim, ctx.scene.n_hoop, after] + outputs
                      + [self.face_e])
        if detect_only:
            return
        wp.launch(self.k.contact_velocity, dim=s.count, device=ctx.device,
                  inputs=[s.positions, s.spacing, self.normal, self.speed, self.fit.e, self.face_e, ctx.scene.dim,
                          ctx.scene.n_hoop, s.velocity, s.velocity_gradient])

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
        self.launch_stress(surf.raw_stress, surf.raw_viscous_stress)

    def launch_stress(self, raw_stress, raw_viscous_stress):
        ctx, s = self.ctx, self.ctx.stress
        wp.launch(self.k.contact_stress, dim=s.count, device=ctx.device,
                  inputs=[self.normal, self.tangent, self.partner, self.partner_t, self.normal_velocities, raw_stress,
                          raw_viscous_stress, s.density, s.sound_speed, s.stress, s.viscous_stress,
                          self.traction])


class WallKeepOut(Stage):
    """After the drift: no particle (motion or stress) of a :class:`wsph.scene.RigidWall`'s
    bodies ends a step behind the wall (:func:`wsph.kernels.contact.wall_keep_out`); the kinetic
    energy taken from motion particles that hit it is kept in ``absorbed`` [Mbar cm^3]."""

    name = "wall keep-out"

    def __init__(self, ctx, walls):
        from .kernels import contact as k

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

    def checkpoint_arrays(self):
        return {"absorbed": self.absorbed}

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
        from .kernels import contact as k
        from .scene import Contact

        self.k = k
        self.ctx = ctx
        self.contact = contact
        scene, m, s, d = ctx.scene, ctx.motion, ctx.stress, ctx.device
        paired = sorted({int(i) for c in scene.boundary_conditions if isinstance(c, Contact) for i in c.bodies})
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

    def checkpoint_arrays(self):
        return {"absorbed": self.absorbed}

    def launch(self):
        ctx, m, s, k = self.ctx, self.ctx.motion, self.ctx.stress, self.k
        dim, c = ctx.scene.dim, self.contact
        self.stress_grid.build(s.positions, s.body)
        self.motion_grid.build(m.positions, m.body)
        sg, mg = self.stress_grid.grid, self.motion_grid.grid
        wp.launch(k.keep_out_surface_closure, dim=s.count, device=ctx.device,
                  inputs=[sg, s.positions, s.body, c.contact_surface, s.surface_prev, s.surface_next,
                          s.shear_free_mask, s.spacing, self.radius, self.MAX_DEPTH, dim, self.closed])
        for sweep in range(self.SWEEPS):
            # a particle put onto the other surface can find itself inside again where that
            # surface moved in the same sweep (two corners caught in each other): the later
            # sweeps move the bodies of one parity at a time against surfaces that hold still
            if sweep > 0:
                wp.copy(self.closed, s.positions)
            movers = -1 if sweep == 0 else (sweep - 1) % 2
            wp.launch(k.keep_out_stress, dim=s.count, device=ctx.device,
                      inputs=[sg, self.closed, s.body, self.stress_flag, c.contact_surface, s.surface_prev,
                              s.surface_next, s.shear_free_mask, s.spacing, self.radius, self.MAX_DEPTH, dim,
                              movers, s.positions])
        wp.launch(k.keep_out_motion_push, dim=m.count, device=ctx.device,
                  inputs=[sg, mg, s.positions, s.body, c.contact_surface, s.surface_prev, s.surface_next,
                          m.positions, m.velocity, m.mass, m.body, self.motion_flag, m.fixed_mask, m.spacing, self.radius,
                          self.MAX_DEPTH, dim,
                          self.push, self.impulse, self.partner])
        wp.launch(k.keep_out_motion_apply, dim=m.count, device=ctx.device,
                  inputs=[mg, self.push, self.impulse, self.partner, m.mass, m.body, self.radius, m.positions,
                          m.velocity, self.absorbed])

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
    from .scene import Contact

    scene = ctx.scene
    if bodies is None:
        bodies = sorted({int(i) for c in scene.boundary_conditions if isinstance(c, Contact) for i in c.bodies})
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


class PairQuery:
    """The motion particles seen as queries of the hourglass pair search (own radius scale)."""

    def __init__(self, motion, radius_scale: float, device):
        self.motion = motion
        self.count = motion.count
        self.radius_scale = wp.full(motion.count, radius_scale, dtype=wp.float64, device=device)

    def __getattr__(self, name):
        return getattr(self.motion, name)


class Hourglass(Stage):
    """Velocity gradient at motion particles and the pairwise hourglass force (adds to a)."""

    name = "hourglass"

    def __init__(self, ctx, transpose: TransposeLists, pairs: NeighborSearch, stress_lists: NeighborSearch):
        from .kernels import hourglass as k

        self.k = k
        self.kernels = (k.motion_velocity_gradient, k.hourglass_acceleration, k.hourglass_heating)
        self.ctx = ctx
        self.transpose = transpose
        self.pairs = pairs
        self.stress_lists = stress_lists
        n = ctx.motion.count
        self.velocity_gradient = wp.zeros(n, dtype=wp.mat33d, device=ctx.device)
        self.sound_speed = wp.zeros(n, dtype=wp.float64, device=ctx.device)
        self.owner_weight = wp.zeros(n, dtype=wp.float64, device=ctx.device)
        self.dissipation = wp.zeros(n, dtype=wp.float64, device=ctx.device)
        # compatible energy scheme: the heat is taken after the kick (HourglassHeating)
        self.acceleration_before = wp.zeros(n, dtype=wp.vec3d, device=ctx.device) if ctx.staggered_energy else None

    def launch(self):
        ctx, m, s = self.ctx, self.ctx.motion, self.ctx.stress
        wp.launch(self.k.motion_velocity_gradient, dim=m.count, device=ctx.device,
                  inputs=[m.positions, self.transpose.offsets, self.transpose.values, s.positions, s.spacing,
                          s.velocity_gradient, s.sound_speed, ctx.planes, self.velocity_gradient, self.sound_speed,
                          m.spacing, self.owner_weight])
        if self.acceleration_before is not None:
            wp.copy(self.acceleration_before, m.acceleration)
        wp.launch(self.k.hourglass_acceleration, dim=m.count, device=ctx.device,
                  inputs=[m.positions, m.velocity, m.mass, m.spacing, self.velocity_gradient, self.sound_speed,
                          self.pairs.neighbors, self.pairs.count, ctx.planes, float(ctx.scene.hourglass.coefficient),
                          1.0 if ctx.scene.hourglass.quadratic else 0.0, ctx.scene.dim, m.acceleration,
                          self.dissipation])
        if self.acceleration_before is not None:
            return
        # the removed kinetic energy becomes heat of the stress particles (before their EOS update)
        wp.launch(self.k.hourglass_heating, dim=s.count, device=ctx.device,
                  inputs=[ctx.clock, s.positions, s.spacing, s.mass, self.stress_lists.neighbors,
                          self.stress_lists.count, m.positions, ctx.planes, self.dissipation, self.owner_weight,
                          s.energy])


# ---------------------------------------------------------------------------------------- solids
def mie_gruneisen_params(eos) -> list:
    """The kernels' Mie-Grueneisen arguments ``rho0 [g/cc], c0 [cm/us], s, Gamma0``."""
    return [float(eos.rho0), float(eos.c0), float(eos.s), float(eos.gamma0)]


def _body_views(ctx, body: int, names) -> dict:
    """Views of one body's slice of stress-particle arrays (each body has its own material)."""
    a, b = ctx.stress.ranges[body]
    return {f: getattr(ctx.stress, f)[a:b] for f in names}


class StrengthStage(Stage):
    """Deviatoric stress of one body: Jaumann-rate elasticity, radial return, flow stress.

    Runs after continuity (it needs rho^{n+1}) and before the body's EOS stage, which adds
    the deviatoric work it leaves in ``deviatoric_work`` and assembles ``-p I + S``.
    """

    def __init__(self, ctx, body: int):
        from .kernels import strength as k
        from .materials import ElasticPerfectlyPlastic, JohnsonCook, LinearHardening, PowerLawHardening

        self.k = k
        self.kernels = (k.strength_update,)
        self.ctx = ctx
        self.body = body
        self.name = f"strength[{ctx.scene.bodies[body].name}]"
        self.views = _body_views(ctx, body, ("velocity_gradient", "density", "density_old", "deviatoric_stress",
                                             "plastic_strain", "plastic_work", "deviatoric_work"))
        a, b = ctx.stress.ranges[body]
        self.n = b - a
        model = ctx.scene.bodies[body].material.strength
        if isinstance(model, JohnsonCook):
            self.params = [model.A, model.B, model.n, model.C, model.m, model.T_room, model.T_melt,
                           model.eps_dot_ref, model.taylor_quinney / model.specific_heat]
        elif isinstance(model, ElasticPerfectlyPlastic):
            # perfect plasticity: Y = A, no hardening, no rate or temperature dependence
            self.params = [model.yield_stress, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0]
        elif isinstance(model, LinearHardening):
            # Y0 + H eps_p: Johnson-Cook with n = 1 and no rate or temperature terms; exact return
            h = model.hardening_modulus
            self.params = [model.yield_stress, h, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, h]
        elif isinstance(model, PowerLawHardening):
            self.params = [model.yield_stress, model.B, model.n, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0]
        else:  # pragma: no cover - validated earlier
            raise TypeError(f"unsupported strength model {type(model).__name__}")
        if len(self.params) == 9:
            self.params.append(0.0)  # hardening modulus: explicit return in the hardening
        self.params = [float(model.shear_modulus)] + [float(p) for p in self.params]

    def initialise(self):
        pass  # S, eps_p and W_p start at zero (allocated so)

    def launch(self):
        v, ctx = self.views, self.ctx
        wp.launch(self.k.strength_update, dim=self.n, device=ctx.device,
                  inputs=[ctx.clock, v["velocity_gradient"], v["density"], v["density_old"]] + self.params
                  + [v["deviatoric_stress"], v["plastic_strain"], v["plastic_work"], v["deviatoric_work"]])


class MieGruneisenStage(Stage):
    """Energy update, Mie-Grueneisen pressure and signal speed of one body (with or without strength)."""

    def __init__(self, ctx, body: int):
        from .kernels import eos_mie_gruneisen as k

        material = ctx.scene.bodies[body].material
        self.k = k
        self.with_strength = material.strength is not None
        self.kernels = (k.mie_gruneisen_update, k.mie_gruneisen_state)
        self.ctx = ctx
        self.body = body
        self.name = f"eos[{ctx.scene.bodies[body].name}]"
        names = ["velocity_gradient", "viscous_stress", "density", "density_old", "energy", "pressure",
                 "sound_speed", "stress"]
        if self.with_strength:
            names += ["deviatoric_stress", "deviatoric_work"]
        self.views = _body_views(ctx, body, names)
        a, b = ctx.stress.ranges[body]
        self.n = b - a
        self.eos_params = mie_gruneisen_params(material.eos)
        self.shear_modulus = float(material.shear_modulus)

    def initialise(self):
        v, ctx = self.views, self.ctx
        dev = v["deviatoric_stress"] if self.with_strength else v["stress"]  # read only if has_deviator
        wp.launch(self.k.mie_gruneisen_state, dim=self.n, device=ctx.device,
                  inputs=[v["density"], v["energy"], dev, int(self.with_strength)] + self.eos_params
                  + [self.shear_modulus, float(ctx.scene.sound_speed_floor), v["pressure"], v["sound_speed"],
                     v["stress"]])

    def launch(self):
        v, ctx = self.views, self.ctx
        head = [ctx.clock, v["velocity_gradient"], v["viscous_stress"], v["density"], v["density_old"]]
        tail = [v["energy"], v["pressure"], v["sound_speed"], v["stress"]]
        # without strength the deviator arrays are not read (stand-ins of the right types) and
        # the signal speed is the bulk one
        dev = [v["deviatoric_stress"], v["deviatoric_work"]] if self.with_strength else [v["stress"], v["energy"]]
        shear = self.shear_modulus if self.with_strength else 0.0
        wp.launch(self.k.mie_gruneisen_update, dim=self.n, device=ctx.device,
                  inputs=head + dev + [int(self.with_strength)] + self.eos_params
                  + [shear, float(ctx.scene.sound_speed_floor), int(ctx.staggered_energy)] + tail)


def solid_stages(ctx, body: int) -> list:
    """The stages of a :class:`wsph.materials.Solid` body, in step order: strength (if any), EOS."""
    material = ctx.scene.bodies[body].material
    out = [StrengthStage(ctx, body)] if material.strength is not None else []
    return out + [MieGruneisenStage(ctx, body)]


# ------------------------------------------------------------------------- switched viscosity
class SwitchedTensorViscosityStage(Stage):
    """Tensor viscosity with a compression switch (:class:`wsph.scene.SwitchedTensorViscosity`)."""

    name = "viscosity (switched tensor)"

    def __init__(self, ctx):
        from .kernels import viscosity_solid as k

        self.k = k
        self.kernels = (k.switched_tensor_viscosity,)
        self.ctx = ctx
        n, d = ctx.stress.count, ctx.device
        # this step's contact state (the contact stage runs before): zero without contact
        contact = ctx.contact
        self.contact_normal = contact.normal if contact is not None else wp.zeros(n, dtype=wp.vec3d, device=d)
        self.contact_tangent = contact.tangent if contact is not None else wp.zeros(n, dtype=wp.vec3d, device=d)

    def launch(self):
        ctx, s, v = self.ctx, self.ctx.stress, self.ctx.scene.viscosity
        wp.launch(self.k.switched_tensor_viscosity, dim=s.count, device=ctx.device,
                  inputs=[s.velocity_gradient, s.density, s.sound_speed, s.spacing, float(v.c_linear),
                          float(v.c_quadratic), int(bool(v.switch_linear)), int(bool(v.switch_quadratic)),
                          float(v.floor), s.free_surface, self.contact_normal, self.contact_tangent,
                          float(v.floor if v.surface_floor is None else v.surface_floor), s.viscous_stress])
