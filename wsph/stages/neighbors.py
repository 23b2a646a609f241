"""Launchers of :mod:`wsph.kernels.neighbors`: neighbour lists (hash grid or refresh) and their transpose."""

from __future__ import annotations

import warp as wp

from ..kernels.views import Csr, Points, Rows, csr_view, group, rows_view, view
from .base import Stage
from .cell_grid import CellGridBuilder

class NeighborSearch(Stage):
    """Cell-grid candidates -> sorted fixed-capacity lists of ``source`` neighbours of ``query``."""

    def __init__(self, ctx, name: str, query, source, capacity: int, overflow_slot: int):
        from ..kernels import neighbors as k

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
        self.writes = (self.relation, "run.overflow")

    @property
    def sets(self) -> tuple[str, str]:
        """(query set, source set) of the relation: ("stress", "motion") for stress->motion."""
        query, _, source = self.name.partition("[")[2].rstrip("]").partition("->")
        return query, source

    @property
    def reads(self) -> tuple:
        q, s = self.sets
        # the motion->motion query has a radius scale of its own (PairQuery, a constant of its own)
        scale = () if getattr(self.query, "own_radius_scale", False) else (f"{q}.radius_scale",)
        return (f"{q}.positions", f"{q}.spacing") + scale + (f"{q}.body", f"{s}.positions", f"{s}.spacing",
                                                             f"{s}.body", "run.planes", "run.fault")

    @property
    def relation(self) -> str:
        """The field name of these lists: ``"lists.stress_motion"`` for "neighbors[stress->motion]"."""
        return "lists." + self.name.partition("[")[2].rstrip("]").replace("->", "_")

    def fields(self) -> dict:
        """The arrays this stage publishes, by field name (:mod:`wsph.fields`)."""
        return {self.relation: (self.neighbors, self.count)}

    def allocate(self, capacity: int):
        self.capacity = int(capacity)
        self.neighbors = wp.zeros((self.query.count, self.capacity), dtype=wp.int32, device=self.ctx.device)

    def launch(self):
        self.build_exact()

    def build_exact(self):
        """Lists from a fresh cell-grid query at the current positions (every step, here)."""
        self.grid.build(self.source.positions, self.source.body)
        wp.launch(self.k.build_neighbor_lists, dim=self.query.count, device=self.ctx.device,
                  inputs=[self.grid.grid, view(self.query, Points), view(self.source, Points), self.ctx.planes,
                          rows_view(self), self.ctx.overflow, self.overflow_slot])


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
    #: full three hops; see :func:`wsph.kernels.neighbors.refresh_lists`)
    hop_reach = 1.5

    def __init__(self, ctx, name: str, query, source, capacity: int, overflow_slot: int, partner=None,
                 bridge=None):
        self.partner = partner
        #: (transpose of the stress->motion lists, the stress->motion lists) for motion->motion
        #: pairs: candidates through a shared stress particle are added to the three hops
        self.bridge = bridge
        super().__init__(ctx, name, query, source, capacity, overflow_slot)
        from ..methods import get_method

        reach = get_method(ctx.scene.method).hop_reach
        if reach is not None:  # the method preset's hop reach (the seed's: all three hops)
            self.hop_reach = float(reach)
        self.kernels = (self.k.build_neighbor_lists, self.k.refresh_lists, self.k.refresh_add_bridged) \
            + self.grid.kernels

    @property
    def reads(self) -> tuple:
        # the previous step's lists (this relation's own, its partner's, the bridge's), not the grid
        q, s = self.sets
        hops = [self.relation]
        for other in (self.partner, *(self.bridge or ())):
            if other is not None and other.fields():
                hops += [name for name in other.fields() if name not in hops]
        scale = () if getattr(self.query, "own_radius_scale", False) else (f"{q}.radius_scale",)
        return tuple(hops) + (f"{q}.positions", f"{q}.spacing") + scale + (f"{s}.positions", f"{s}.spacing",
                                                                          "run.planes", "run.fault")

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
        query, source = view(self.query, Points), view(self.source, Points)
        old = group(self, Rows, neighbors=previous, count=previous_count)
        out = group(self, Rows, neighbors=neighbors, count=count)
        # the middle hop: the transpose of the previous lists (CSR), the partner's rows, or the
        # previous lists themselves (the other form is passed empty: the kernel does not read it)
        transposed = isinstance(self.partner, TransposeLists)
        rows = old if self.partner is None else (Rows() if transposed else rows_view(self.partner))
        csr = csr_view(self.partner) if transposed else Csr()
        wp.launch(self.k.refresh_lists, dim=self.query.count, device=self.ctx.device,
                  inputs=[old, rows, csr, int(transposed), query, source, self.ctx.planes, float(self.hop_reach), out,
                          self.ctx.overflow, self.overflow_slot, self.ctx.fault])
        if self.bridge is not None:
            transpose, stress_lists = self.bridge
            wp.launch(self.k.refresh_add_bridged, dim=self.query.count, device=self.ctx.device,
                      inputs=[csr_view(transpose), rows_view(stress_lists), query, source, self.ctx.planes, out,
                              self.ctx.overflow, self.overflow_slot, self.ctx.fault])


NEIGHBOR_SEARCHES = {"hash_grid": NeighborSearch, "refresh": NeighborRefresh}


def refresh_partner(sim, lists):
    """The middle hop of a refresh of ``lists`` (one of ``sim``'s relations): the transpose of
    the stress->motion lists when the simulation builds one, else the opposite relation's
    lists; None (the lists themselves) for motion->motion pairs."""
    if lists is sim.stress_lists:
        return sim.transpose if sim.transpose is not None else sim.motion_lists
    if lists is sim.motion_lists:
        return sim.stress_lists
    return None


def refresh_bridge(sim, lists):
    """For the motion->motion pairs: (transpose, stress->motion lists), the stress particles
    that connect motion particles (see :func:`wsph.kernels.neighbors.refresh_add_bridged`)."""
    if lists is sim.pair_lists and sim.transpose is not None:
        return (sim.transpose, sim.stress_lists)
    return None


def link_refresh_partners(sim):
    """Give every :class:`NeighborRefresh` of ``sim`` (the Simulation, which holds the lists)
    its middle hop (:func:`refresh_partner`)."""
    for lists in (sim.stress_lists, sim.motion_lists, sim.pair_lists):
        if isinstance(lists, NeighborRefresh):
            lists.partner = refresh_partner(sim, lists)
            lists.bridge = refresh_bridge(sim, lists)


class TransposeLists(Stage):
    """Exact transpose of a neighbour relation: for each source particle, who lists it.

    Used by the compatible momentum sweep: motion particle ``a`` gathers from every stress
    particle whose list contains ``a``. Built by a stable radix sort of (neighbour, owner)
    pairs and a binary search for the row offsets: no atomics, deterministic.
    """

    def __init__(self, ctx, name: str, lists: NeighborSearch, n_targets: int):
        from ..kernels import neighbors as k

        self.k = k
        self.kernels = (k.transpose_keys, k.transpose_offsets)
        self.name = name
        self.ctx = ctx
        self.lists = lists
        self.n_targets = int(n_targets)
        self.offsets = wp.zeros(self.n_targets + 1, dtype=wp.int32, device=ctx.device)
        self.reads, self.writes = (lists.relation,), ("lists.transpose",)
        self.end_bit = max(int(self.n_targets).bit_length(), 1)
        self.resize()

    def fields(self) -> dict:
        return {"lists.transpose": (self.offsets, self.values)}

    def resize(self):
        """(Re)allocate for the lists' current capacity (call before capturing)."""
        self.n_pairs = self.lists.query.count * self.lists.capacity
        self.keys = wp.zeros(2 * self.n_pairs, dtype=wp.int32, device=self.ctx.device)
        self.values = wp.zeros(2 * self.n_pairs, dtype=wp.int32, device=self.ctx.device)

    def launch(self):
        lists = self.lists
        wp.launch(self.k.transpose_keys, dim=(lists.query.count, lists.capacity), device=self.ctx.device,
                  inputs=[rows_view(lists), self.n_targets, self.keys, self.values])
        wp.utils.radix_sort_pairs(self.keys, self.values, self.n_pairs, 0, self.end_bit)
        wp.launch(self.k.transpose_offsets, dim=self.n_targets + 1, device=self.ctx.device,
                  inputs=[self.keys, self.n_pairs, self.offsets])
