"""The distributed run: one local Simulation per rank, ghost refreshes before every stage,
the time step reduced over ranks, host checks reached by every rank, migration of the
particles that move (docs/parallel.md).

Each rank holds its *local* run: a Simulation (eager, no capture) of the particles it owns
plus ghosts (:mod:`wsph.parallel.plan`), on its own Warp device. No rank holds the state of
the whole scene between outputs: rank 0 keeps a *template*, a Simulation of the whole scene
on the CPU that is never stepped, which it fills (an MPI gather of the owned particles) only
when a state file, a checkpoint, a fault report or the end-of-run result needs it, and from
which it reads restarts.

Between host checks a step is the local run's stages in order; before each stage the ghosts
get their owners' current values of every per-particle array that stages write
(:class:`~wsph.parallel.exchange.Exchanger`). The time-step stage's partial minima are
reduced over ranks (``MPI.MIN``) before the clock is advanced, so every rank takes the same
dt. At a host check every rank reaches the same collectives: fault records, list overflow and
any error raised on a rank are all-gathered, so a rank that fails stops every other one with
its message. Then each rank classifies its owned particles under the decomposition's cuts;
when one changed owner (or came near a rank that does not hold it), every rank sends each
particle it owns to the ranks that will hold it (:mod:`wsph.parallel.distribute`) and builds
its local run again from what it receives.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

from .access import stage_access
from .comm import RankError, rank_device, world  # noqa: F401 - world: the runner imports it from here
from .decompose import Decomposition
from .distribute import Placement, first_of_bodies, redistribute
from .exchange import Exchanger, packed_rows
from .local import INDEX_VALUED, STATIC, build_from_rows, global_facts, rows_of
from .plan import SETS, LocalPlan, box_distance, rank_boxes
from .report import RunReport
from .stepping import LocalSteps


class DistributedRun(LocalSteps, RunReport):
    """A :class:`wsph.simulation.Simulation` spread over the ranks of ``comm``.

    Args:
        scene: the validated scene (the same on every rank).
        comm: an mpi4py communicator (every rank of it calls this constructor).
        device: the local run's Warp device (None: ``cuda:{local rank}`` or the CPU).
        depth: ghost halo in units of the largest search radius of the scene.
        cadence: steps between host checks (faults, overflow, migration).
        imbalance: re-cut the decomposition at a host check where the largest rank owns more
            than ``1 + imbalance`` times the mean, or a rank owns nothing (between re-cuts
            particles migrate across the fixed cuts). The answer does not depend on the cuts.
        capture: accepted for the runner's sake and ignored: the local steps launch eagerly
            (a ghost refresh sits between stages).

    It answers the Simulation's interface the runner uses (``run``, ``restore``,
    ``fields``, ``energy_budget``, ``write_checkpoint``, ``motion``, ``stress``, ``clock``, ...):
    on rank 0 from the template (the global state as of the last gather: the end of each
    ``run``), on the other ranks from their local run (only rank 0 writes and reports).
    """

    checkpoints = None
    stop_requested = None
    on_progress = None

    def __init__(self, scene, comm, device=None, depth: float = 3.0, cadence: int = 50, progress: bool = False,
                 progress_seconds: float = 5.0, failure_path: str | None = None, neighbor_search=None,
                 imbalance: float = 0.1, on_compile=None, capture=None):
        from ..simulation import Simulation, resolve_device

        self.comm = comm
        self.rank, self.size = comm.Get_rank(), comm.Get_size()
        self.local_device = str(resolve_device(rank_device(comm, device)))
        self.depth = float(depth)
        self.progress, self.progress_seconds = progress, progress_seconds
        self.imbalance = float(imbalance)
        self.scene_global = scene
        self.rebalances = self.rebuilds = self.migrated = self.checks = self.regrows = 0
        self.moved_bytes = 0
        self.capacity = None
        self.seconds = {"exchange": 0.0, "reduce": 0.0, "gather": 0.0, "rebuild": 0.0, "compute": 0.0}
        # counters of the exchangers of earlier builds (Exchanger attribute names)
        self._done = {"bytes_sent": 0, "staged_bytes": 0, "messages": 0, "refreshes": 0, "pack_seconds": 0.0}
        t0 = time.perf_counter()
        self.template = self._collective(lambda: Simulation(
            scene, device="cpu", capture=False, cadence=cadence, failure_path=failure_path,
            neighbor_search=neighbor_search, on_compile=on_compile) if self.rank == 0 else None)
        # collective: a scene the distributed run refuses raises on rank 0 while the others
        # would wait in the broadcast
        self.facts = comm.bcast(self._collective(lambda: global_facts(self.template) if self.rank == 0 else None),
                                root=0)
        self.entries = self.facts["entries"]
        self.dynamic = [(p, s) for p, s in self.entries if _name(p) not in STATIC and _name(p) not in INDEX_VALUED]
        self.counts = {s: self.facts["sets"][s]["count"] for s in SETS}
        self.cadence = self.facts["cadence"]
        self.reach = self.facts["reach"]
        self.halo = self.depth * self.reach
        self.first = first_of_bodies(self.facts)
        self._start_from_template()
        self.initial_energy = comm.bcast(self.template.initial_energy if self.rank == 0 else None, root=0)
        compile_s = self.template.wall_compile if self.rank == 0 else 0.0
        self.wall_compile = comm.bcast(compile_s, root=0)
        self.wall_setup = time.perf_counter() - t0 - self.wall_compile

    # ------------------------------------------------------------------ the Simulation face
    def __getattr__(self, name):
        # everything else (fields, energy_budget, motion, stress, scene, graph, ...): rank 0's
        # template (the global state as of the last gather), the local run elsewhere
        if name in ("template", "local"):
            raise AttributeError(name)
        return getattr(self.template if self.rank == 0 else self.local, name)

    @property
    def device(self):
        return self.local_device

    # ------------------------------------------------------------------ collectives
    def _collective(self, action):
        """Run ``action`` on every rank; if it raises on any, every rank raises
        :class:`RankError` naming the failing ranks and their messages (no rank hangs)."""
        try:
            value, error = action(), None
        except Exception as exc:  # noqa: BLE001 - sent to every rank below
            value, error = None, f"{type(exc).__name__}: {exc}"
            if os.environ.get("WSPH_DEBUG"):
                import traceback

                traceback.print_exc()
        errors = self.comm.allgather(error)
        failed = [(r, e) for r, e in enumerate(errors) if e is not None]
        if failed:
            raise RankError("; ".join(f"rank {r}: {e}" for r, e in failed))
        return value

    # ------------------------------------------------------------------ decomposition and builds
    def _cut(self, owned_points: np.ndarray):
        """New RCB cuts from every rank's owned positions (gathered to rank 0, which cuts and
        broadcasts the tree; the tree does not depend on the order of the points)."""
        pieces = self.comm.gather(owned_points, root=0)

        def cut():
            if self.rank != 0:
                return None
            d = Decomposition(np.concatenate(pieces), self.size, self.scene_global.dim)
            d.owner = None  # the tree alone travels
            return d

        self.decomposition = self.comm.bcast(self._collective(cut), root=0)

    def _start_from_template(self):
        """Cut and distribute the template's state (rank 0 owns everything for the moment)."""
        template = self.template
        if self.rank == 0:
            ids = {s: np.arange(self.counts[s]) for s in SETS}
            rows = rows_of(template, self.entries, ids, ids)
            clock, steps = template.clock.numpy(), template.steps.numpy()
            empty = {path: values[:0] for path, values in rows.items()}
        else:
            ids = rows = clock = steps = empty = None
        self._empty_rows, clock, steps = self.comm.bcast((empty, clock, steps), root=0)
        if self.rank != 0:
            ids = {s: np.zeros(0, dtype=np.int64) for s in SETS}
            rows = dict(self._empty_rows)
        points = np.concatenate([rows[(s, "positions")] for s in SETS])
        self._cut(points)
        counts = self._owned_counts({s: self.decomposition.owner_of(rows[(s, "positions")]) for s in SETS})
        if counts.min() == 0:
            raise RankError(f"ranks: {self.size} ranks leave rank(s) {list(np.flatnonzero(counts == 0))} without "
                            f"particles ({sum(self.counts.values())} particles); use fewer ranks")
        self._rebuild(ids, rows, clock, steps)

    def _owned_counts(self, owner: dict) -> np.ndarray:
        """Particles each rank owns under ``owner`` (this rank's particles' owners), summed over ranks."""
        mine = sum(np.bincount(owner[s], minlength=self.size) for s in SETS).astype(np.int64)
        return self.comm.allreduce(mine)

    def _rebuild(self, ids: dict, rows: dict, clock, steps):
        """Send the particles this rank owns (``ids``, ``rows``) to the ranks that will hold
        them and build the local run from what arrives (collective)."""
        start = time.perf_counter()
        placement = Placement(self.decomposition, rank_boxes(self.decomposition.tree, self.size), self.halo,
                              self.first)
        # collective: a check after the all-to-all may fail on one rank only
        local, values, owner, held, sent = self._collective(
            lambda: redistribute(self.comm, self.entries, ids, rows, placement))
        self.moved_bytes += sent
        self.placement = placement
        self.plan = LocalPlan(local, owner, held, self.rank, self.size)
        self.local_index = local
        self.local = self._collective(lambda: build_from_rows(self.scene_global, self.facts, local, values, clock,
                                                              steps, self.local_device, self.capacity))
        self.capacity = max([self.capacity or 0] + [l.capacity for l in self.local._all_lists()])
        arrays = [(_resolve(self.local, p), s) for p, s in self.dynamic]
        if getattr(self, "exchanger", None) is not None:
            old = self.exchanger
            self.seconds["exchange"] += old.seconds
            for key in self._done:
                self._done[key] += getattr(old, key)
        self.exchanger = Exchanger(self.comm, self.plan, arrays)
        # which of those arrays each stage reads and writes (declared, checked against a dry
        # run of its launches: wsph.parallel.access); all ghost values are exact copies right
        # after a build
        position = {id(a): k for k, (a, _) in enumerate(arrays)}
        reads, writes, self.access_fallbacks = self._collective(lambda: stage_access(self.local, set(position)))
        mine = ([sorted(position[i] for i in r) for r in reads], [sorted(position[i] for i in w) for w in writes])
        # the union over ranks: a rank whose local set skips a launch (no particles of a kind)
        # must still take part in the same refreshes as its neighbours
        everyone = self.comm.allgather(mine)
        self.stage_reads = [sorted(set().union(*(e[0][k] for e in everyone))) for k in range(len(reads))]
        self.stage_writes = [sorted(set().union(*(e[1][k] for e in everyone))) for k in range(len(writes))]
        self.dirty = set()
        self.owned_local = {s: np.flatnonzero(self.plan.owned[s]) for s in SETS}
        self.owned_global = {s: local[s][self.owned_local[s]] for s in SETS}
        self.owned_held = {s: held[s][self.owned_local[s]] for s in SETS}
        self.rebuilds += 1
        self.seconds["rebuild"] += time.perf_counter() - start

    def _owned_rows(self, entries=None) -> dict:
        """Host copies of the owned particles' rows of ``entries`` (default: every catalogue path)."""
        return rows_of(self.local, self.entries if entries is None else entries, self.owned_local, self.local_index)

    def _rebuild_from_owned(self):
        self._rebuild(self.owned_global, self._owned_rows(), self.local.clock.numpy(), self.local.steps.numpy())

    # ------------------------------------------------------------------ gather to rank 0
    def gather(self, values: dict | None = None, clock=None, steps=None):
        """Gather the owned particles' dynamic arrays (or ``values``: their rows, as
        ``_owned_rows`` gives them) into rank 0's template, in global order (MPI gather: no
        other rank receives anything). Collective."""
        start = time.perf_counter()
        if values is None:
            values = self._owned_rows(self.dynamic)
        pieces = self.comm.gather((self.owned_global, values), root=0)
        if self.rank == 0:
            for path, s in self.dynamic:
                target = _resolve(self.template, path)
                host = target.numpy().copy()
                for owned, vals in pieces:
                    host[owned[s]] = vals[path]
                target.assign(host)
            self.template.clock.assign(self.local.clock.numpy() if clock is None else clock)
            self.template.steps.assign(self.local.steps.numpy() if steps is None else steps)
        self.seconds["gather"] += time.perf_counter() - start

    # ------------------------------------------------------------------ running
    def _local_fault(self):
        """This rank's fault record with particle indices made global (owned particles only)."""
        fault = self.local.fault.numpy().copy()
        big = 2**31 - 1
        for slot, s in ((1, "stress"), (2, "motion")):
            if fault[slot] < big:
                i = int(fault[slot])
                fault[slot] = int(self.local_index[s][i])
        return fault, float(self.local.fault_time.numpy()[0])

    def _advance_guarded(self, steps: int):
        """Steps between host checks. An exception inside a step leaves the other ranks waiting
        in an exchange, so the failing rank prints its message and aborts the job."""
        try:
            self.advance(steps)
        except Exception as exc:  # noqa: BLE001
            print(f"wsph: rank {self.rank} of {self.size} failed inside a step: {type(exc).__name__}: {exc}; "
                  f"aborting all ranks", file=sys.stderr, flush=True)
            self.comm.Abort(1)

    def _interval(self, steps: int) -> bool:
        """``steps`` steps and the host check after them (every rank). Returns False when the
        interval must be redone (a neighbour list overflowed somewhere)."""
        t_compute = time.perf_counter()
        exchange_before = self.exchanger.seconds
        self._advance_guarded(steps)
        self.seconds["compute"] += time.perf_counter() - t_compute - (self.exchanger.seconds - exchange_before)
        fault, fault_time = self._local_fault()
        overflow = bool(self.local.overflow.numpy().any())
        error = None
        hook = getattr(self, "check_hook", None)
        if hook is not None:  # tests: a rank that fails at a host check
            try:
                hook(self)
            except Exception as exc:  # noqa: BLE001 - sent to every rank below
                error = f"{type(exc).__name__}: {exc}"
        records = self.comm.allgather((fault, fault_time, overflow, self.stop_requested, error))
        failed = [(r, rec[4]) for r, rec in enumerate(records) if rec[4] is not None]
        if failed:
            raise RankError("; ".join(f"rank {r}: {e}" for r, e in failed))
        if any(r[0][0] for r in records):
            self._fail(records)
        if any(r[2] for r in records):
            # a list filled up somewhere: every rank goes back to the last check's state and
            # redoes the interval with larger lists (the particles stay where they were)
            self.capacity = int(np.ceil(1.5 * self.capacity)) + 4
            self.regrows += 1
            self.local._restore_good_state()
            self._rebuild_from_owned()
            return False
        self.local._keep_good_state()
        self.checks += 1
        self._stop = next((r[3] for r in records if r[3]), None)
        return True

    def run_steps(self, steps: int):
        """Exactly ``steps`` steps (host checks every ``cadence``), then gathered to rank 0."""
        done = 0
        while done < steps:
            n = min(self.cadence, steps - done)
            if self._interval(n):
                done += n
                if done < steps:
                    self._migrate()
        self.gather()

    def _set_end_time(self, target: float):
        from ..kernels import timestep as clock_slots

        for sim in (self.template, self.local):
            if sim is None:
                continue
            clock = sim.clock.numpy()
            clock[clock_slots.T_END] = target
            sim.clock.assign(clock)
            sim._target = target

    def run(self, until: float | None = None, on_stop=None):
        """Advance to ``until`` [us] (default: the scene's end time); every rank calls it. The
        state is gathered to rank 0 at the end (and for each checkpoint written)."""
        from ..kernels import timestep as clock_slots
        from ..simulation import RunInterrupted

        target = self.scene_global.t_end if until is None else float(until)
        self._set_end_time(target)
        if self.checkpoints is not None:  # every rank keeps the same cadence: the gathers match
            self.checkpoints.start(self.time_now(), self.step_count())
        start = time.perf_counter()
        last_print = start
        while True:
            if not self._interval(self.cadence):
                continue
            t = self.time_now()
            if self.checkpoints is not None and t < target and self.checkpoints._due(float(t), self.step_count()):
                self.gather()
                if self.rank == 0:
                    self.checkpoints.write(self.template, self.step_count())
            if self._stop and t < target:
                self.gather()
                self.wall_run = getattr(self, "wall_run", 0.0) + time.perf_counter() - start
                raise RunInterrupted(str(self._stop), float(t), self.step_count())
            now = time.perf_counter()
            dt = float(self.local.clock.numpy()[clock_slots.DT])
            if self.progress and self.on_progress is not None and self.rank == 0:
                self.on_progress(float(t), target, self.step_count(), dt, now - start)
            elif self.progress and self.rank == 0 and now - last_print > self.progress_seconds:
                last_print = now
                print(f"  [{self.scene_global.name}] t = {t:.6g} / {target:.6g} us, step {self.step_count()}, "
                      f"dt = {dt:.3e} us, wall {now - start:.1f} s ({self.size} ranks)", file=sys.stderr, flush=True)
            if t >= target:
                break
            self._migrate()
        self.gather()
        self.wall_run = getattr(self, "wall_run", 0.0) + time.perf_counter() - start
        return self.result()

    def _migrate(self):
        """Owners of this rank's particles under the decomposition's cuts; the cuts are redone
        when they leave a rank without particles or the largest rank owns more than
        ``1 + imbalance`` times the mean. The local runs are rebuilt (every rank sends what it
        owns to the ranks that will hold it) when a particle changed owner or an owned
        particle came within 2 search radii of a rank's region that does not hold it."""
        points = {s: packed_rows(getattr(self.local, s).positions, self.owned_local[s]) for s in SETS}
        owner = {s: self.decomposition.owner_of(points[s]) for s in SETS}
        counts = self._owned_counts(owner)
        recut = counts.min() == 0 or counts.max() > (1.0 + self.imbalance) * counts.mean()
        if recut:
            self._cut(np.concatenate([points[s] for s in SETS]))
            owner = {s: self.decomposition.owner_of(points[s]) for s in SETS}
            counts = self._owned_counts(owner)
            self.rebalances += 1
            if counts.min() == 0:
                raise RankError(f"ranks: {self.size} ranks leave rank(s) {list(np.flatnonzero(counts == 0))} "
                                f"without particles after a re-cut; use fewer ranks")
        moved = int(sum(int(np.count_nonzero(owner[s] != self.rank)) for s in SETS))
        near = False
        lower, upper = self.placement.boxes
        for q in range(self.size):
            if q == self.rank or near:
                continue
            for s in SETS:
                outside = ~self.owned_held[s][:, q]
                if outside.any() and np.any(box_distance(points[s][outside], lower[q], upper[q]) < 2.0 * self.reach):
                    near = True
        moved_all = self.comm.allreduce(moved)
        if recut or moved_all or self.comm.allreduce(int(near)):
            self.migrated += moved_all
            self._rebuild_from_owned()

    def _fail(self, records):
        """Every rank: the fault of the lowest-indexed particle over all ranks, with the
        last good state written by rank 0, as one rank reports it."""
        from ..simulation import SimulationFault

        big = 2**31 - 1
        fault = np.zeros(8, dtype=np.int32)
        fault[1:4] = big
        times = []
        for f, ft, *_ in records:
            if not f[0]:
                continue
            fault[0] = 1
            fault[4:] |= f[4:]
            fault[1:4] = np.minimum(fault[1:4], f[1:4])
            times.append(ft)
        # the failing state (the message names a particle's position) and the last good one
        failing = self._owned_rows(self.dynamic)
        clock, steps = self.local.clock.numpy(), self.local.steps.numpy()
        self.local._restore_good_state()
        self.gather()
        if self.rank == 0:
            self.template._keep_good_state()
        self.gather(failing, clock, steps)
        message, info = None, None
        if self.rank == 0:
            self.template.fault_time.assign(np.array([min(times)]))
            try:
                self.template._fail(fault)
            except SimulationFault as exc:
                message, info = str(exc), exc.info
            except Exception as exc:  # noqa: BLE001 - e.g. the last good state could not be written
                message, info = (f"the run stopped on a guard, and writing its last good state failed: "
                                 f"{type(exc).__name__}: {exc}"), {}
        message, info = self.comm.bcast((message, info), root=0)
        raise SimulationFault(message, info)

    # ------------------------------------------------------------------ restart / output
    def restore(self, path: str) -> list[str]:
        """Continue from a state file written on any number of ranks (or one): rank 0 reads it
        into its template and distributes it by owner."""
        changed = self._collective(lambda: self.template.restore(path) if self.rank == 0 else None)
        self.regrows = self.comm.bcast(self.template.regrows if self.rank == 0 else None, root=0)
        self._start_from_template()
        self.initial_energy = self.comm.bcast(self.template.initial_energy if self.rank == 0 else None, root=0)
        return self.comm.bcast(changed, root=0)

    def reload_from_template(self):
        """Distribute rank 0's template again (after a change made to it there). Collective."""
        self._start_from_template()

    def write_checkpoint(self, path: str, extra: dict | None = None) -> str:
        self.gather()
        if self.rank == 0:
            self.template.write_checkpoint(path, extra=extra)
        self.comm.Barrier()
        return path

    def time_now(self) -> float:
        return self.local.time_now()

    def step_count(self) -> int:
        return self.local.step_count()

    def result(self):
        """The run's result (rank 0's, on every rank) with the per-rank report. Collective."""
        result = None
        if self.rank == 0:
            result = self.template.result()
            result.device = f"{self.local_device} x {self.size} ranks"
            result.wall_run = getattr(self, "wall_run", 0.0)
            result.wall_setup = self.wall_setup
            result.regrows = self.regrows
        result = self.comm.bcast(result, root=0)
        result.parallel = self.report()
        return result

def _resolve(sim, path):
    from .local import resolve

    return resolve(sim, path)


def _name(path):
    for key in reversed(path):
        if isinstance(key, str):
            return key
    return ""
