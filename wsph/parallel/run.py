"""The distributed run: one local Simulation per rank, ghost refreshes before every stage,
the time step reduced over ranks, host checks reached by every rank, migration by regather.

Each rank holds
  * the *template*: a Simulation of the whole scene on the CPU, never stepped, which holds the
    global state as of the last host check (all ranks gather it there). Output, checkpoints,
    restarts and the energy budget use it, so a state file written on N ranks is the file one
    rank writes, and any number of ranks restarts from it;
  * the *local* run: a Simulation (eager, no capture) of its owned particles plus ghosts
    (:mod:`wsph.parallel.plan`), on its own Warp device.

Between host checks a step is the local run's stages in order; before each stage the ghosts
get their owners' current values of every per-particle array that stages write
(:class:`~wsph.parallel.exchange.Exchanger`). The time-step stage's partial minima are
reduced over ranks (``MPI.MIN``) before the clock is advanced, so every rank takes the same
dt. At a host check every rank reaches the same collectives: fault records, list overflow and
any error raised on a rank are all-gathered, so a rank that fails stops every other one with
its message. Then the owned particles are all-gathered into the template, owners are
recomputed from the decomposition's cuts, and the local runs are rebuilt when a particle
changed owner (migration) or the halo became too thin.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np
import warp as wp

from .decompose import Decomposition
from .access import stage_access
from .exchange import Exchanger
from .local import INDEX_VALUED, STATIC, build_local, catalogue, resolve, template_catalogue
from .plan import SETS, Plan, nearest_foreign_distance, search_reach


def world():
    """The MPI world communicator, or None when mpi4py is absent or only one rank runs."""
    if os.environ.get("WSPH_NO_MPI"):
        return None
    if not any(k in os.environ for k in ("PMI_RANK", "PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "PMIX_RANK",
                                         "MPI_LOCALNRANKS", "HYDRA_CONTROL_FD")):
        return None  # not launched by mpiexec: do not even initialise MPI
    try:
        from mpi4py import MPI
    except ImportError:
        return None
    comm = MPI.COMM_WORLD
    return comm if comm.Get_size() > 1 else None


def rank_device(comm, device):
    """``cuda:{local rank}`` when CUDA is there and no device was named, else ``device`` (CPU default)."""
    if device not in (None, "cuda"):
        return device
    if wp.is_cuda_available():
        local = comm.Split_type(split_type=__import__("mpi4py").MPI.COMM_TYPE_SHARED).Get_rank()
        return f"cuda:{local % wp.get_cuda_device_count()}"
    return "cpu" if device is None else device


class RankError(RuntimeError):
    """A rank raised; every rank raises this with the failing rank's message."""


class DistributedRun:
    """A :class:`wsph.simulation.Simulation` spread over the ranks of ``comm``.

    Args:
        scene: the validated scene (the same on every rank).
        comm: an mpi4py communicator (every rank of it calls this constructor).
        device: the local run's Warp device (None: ``cuda:{local rank}`` or the CPU).
        depth: ghost halo in units of the largest search radius of the scene.
        cadence: steps between host checks (faults, overflow, gather, migration).
        imbalance: re-cut the decomposition at a host check where the largest rank owns more
            than ``1 + imbalance`` times the mean (between re-cuts particles migrate across
            the fixed cuts). The answer does not depend on the cuts.
        capture: accepted for the runner's sake and ignored: the local steps launch eagerly
            (a ghost refresh sits between stages).

    It answers the Simulation's interface the runner uses (``run``, ``restore``,
    ``fields``, ``energy_budget``, ``write_checkpoint``, ``motion``, ``stress``, ``clock``, ...)
    from the template, which holds the global state as of the last host check.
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
        self.rebalances = 0
        t0 = time.perf_counter()
        self.template = self._collective(lambda: Simulation(
            scene, device="cpu", capture=False, cadence=cadence, failure_path=failure_path,
            neighbor_search=neighbor_search, on_compile=on_compile if self.rank == 0 else None))
        self.template._keep_good_state()
        self.entries = template_catalogue(self.template)
        self.dynamic = [(p, s) for p, s in self.entries if _name(p) not in STATIC and _name(p) not in INDEX_VALUED]
        self.reach = search_reach(self.template)
        self.halo = self.depth * self.reach
        self.seconds = {"exchange": 0.0, "reduce": 0.0, "gather": 0.0, "rebuild": 0.0, "compute": 0.0}
        self.rebuilds = 0
        self.migrated = 0
        self.capacity = None
        self.checks = 0
        # counters of the exchangers of earlier builds (Exchanger attribute names)
        self._done = {"bytes_sent": 0, "staged_bytes": 0, "messages": 0, "refreshes": 0, "pack_seconds": 0.0}
        self._collective(lambda: self._decompose(rebalance=True))
        self._build(reason="start")
        self.wall_compile = self.template.wall_compile
        self.wall_setup = time.perf_counter() - t0 - self.wall_compile

    # ------------------------------------------------------------------ the Simulation face
    def __getattr__(self, name):
        # everything else (fields, energy_budget, motion, stress, clock, scene, graph, ...) is
        # the template's: the global state as of the last host check
        if name == "template":
            raise AttributeError(name)
        return getattr(self.template, name)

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

    # ------------------------------------------------------------------ decomposition
    def _positions(self):
        return {s: getattr(self.template, s).positions.numpy() for s in SETS}

    def _decompose(self, rebalance: bool):
        """Owners of every particle: under new cuts (``rebalance``) or the present ones. Under
        the present cuts a rank may be left without particles (they moved away): then the cuts
        are redone. ValueError (naming the ranks) when even new cuts leave a rank empty."""
        positions = self._positions()
        if rebalance:
            stacked = np.concatenate([positions[s] for s in SETS])
            self.decomposition = Decomposition(stacked, self.size, self.template.scene.dim)
        self.owner = {s: self.decomposition.owner_of(positions[s]) for s in SETS}
        counts = sum(np.bincount(self.owner[s], minlength=self.size) for s in SETS)
        empty = [r for r in range(self.size) if counts[r] == 0]
        if empty and not rebalance:
            self.rebalances += 1
            return self._decompose(rebalance=True)
        if empty:
            raise ValueError(f"ranks: {self.size} ranks leave rank(s) {empty} without particles "
                             f"({sum(len(positions[s]) for s in SETS)} particles); use fewer ranks")

    def _build(self, reason: str):
        start = time.perf_counter()
        body = {s: getattr(self.template, s).body.numpy() for s in SETS}
        self.plan = Plan(self._positions(), self.owner, self.size, self.rank, self.halo, body)
        local = {s: self.plan.ranks[self.rank].local[s] for s in SETS}
        self.local_index = local
        self.local = self._collective(lambda: build_local(self.template, local, self.local_device, self.capacity))
        self.capacity = max([self.capacity or 0] + [l.capacity for l in self.local._all_lists()])
        arrays = [(resolve(self.local, p), s) for p, s in self.dynamic]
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
        reads, writes, self.access_fallbacks = stage_access(self.local, set(position))
        mine = ([sorted(position[i] for i in r) for r in reads], [sorted(position[i] for i in w) for w in writes])
        # the union over ranks: a rank whose local set skips a launch (no particles of a kind)
        # must still take part in the same refreshes as its neighbours
        everyone = self.comm.allgather(mine)
        self.stage_reads = [sorted(set().union(*(e[0][k] for e in everyone))) for k in range(len(reads))]
        self.stage_writes = [sorted(set().union(*(e[1][k] for e in everyone))) for k in range(len(writes))]
        self.dirty = set()
        self.owned_local = {s: np.flatnonzero(self.plan.ranks[self.rank].owned[s]) for s in SETS}
        self.owned_global = {s: local[s][self.owned_local[s]] for s in SETS}
        self.rebuilds += 1
        self.seconds["rebuild"] += time.perf_counter() - start

    # ------------------------------------------------------------------ one step
    def _step(self):
        from .. import stages as st

        for stage, reads, writes in zip(self.local.graph.stages, self.stage_reads, self.stage_writes):
            stale = [k for k in reads if k in self.dirty]
            if stale:
                self.exchanger.refresh(stale)
                self.dirty.difference_update(stale)
            self.dirty.update(writes)
            if isinstance(stage, st.TimeStep):
                self._timestep(stage)
            else:
                stage.launch()

    def _timestep(self, stage):
        """The time-step stage, with its partial minima reduced over all ranks just before its
        ``choose_step`` launch (the stage's own launch code runs unchanged; only that one
        launch is preceded by the reduction)."""
        choose, launch = stage.k.choose_step, wp.launch

        def reducing_launch(kernel, *args, **kwargs):
            if kernel is choose:
                self._reduce_partials(stage)
            return launch(kernel, *args, **kwargs)

        wp.launch = reducing_launch
        try:
            stage.launch()
        finally:
            wp.launch = launch

    def _reduce_partials(self, stage):
        from mpi4py import MPI

        start = time.perf_counter()
        mins = np.array([stage.partial.numpy().min(), stage.partial_motion.numpy().min()])
        self.comm.Allreduce(MPI.IN_PLACE, mins, op=MPI.MIN)
        # choose_step takes the minimum over the partials: every entry the global minimum
        stage.partial.fill_(float(mins[0]))
        stage.partial_motion.fill_(float(mins[1]))
        self.seconds["reduce"] += time.perf_counter() - start

    def advance(self, steps: int):
        """``steps`` steps without host checks (tests, benchmarks); the template is not updated."""
        for _ in range(int(steps)):
            self._step()

    # ------------------------------------------------------------------ gather
    def gather(self):
        """All-gather the owned particles' arrays into every rank's template (global order)."""
        start = time.perf_counter()
        mine = {s: self.owned_global[s] for s in SETS}
        values = [resolve(self.local, p).numpy()[self.owned_local[s]] for p, s in self.dynamic]
        pieces = self.comm.allgather((mine, values))
        for k, (path, s) in enumerate(self.dynamic):
            target = resolve(self.template, path)
            host = target.numpy().copy()
            for owned, vals in pieces:
                host[owned[s]] = vals[k]
            target.assign(host)
        wp.copy(self.template.clock, self.local.clock)
        wp.copy(self.template.steps, self.local.steps)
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
            # a list filled up somewhere: every rank restarts the interval from the last
            # check's state (the template) with larger lists
            self.capacity = int(np.ceil(1.5 * self.capacity)) + 4
            self.template.regrows += 1
            self._build(reason="regrow")
            return False
        self.gather()
        self.template._keep_good_state()
        self.checks += 1
        self._stop = next((r[3] for r in records if r[3]), None)
        return True

    def run_steps(self, steps: int):
        """Exactly ``steps`` steps (host checks every ``cadence``), then gathered into the template."""
        done = 0
        while done < steps:
            n = min(self.template.cadence, steps - done)
            if self._interval(n):
                done += n
                if done < steps:
                    self._migrate()

    def run(self, until: float | None = None, on_stop=None):
        """Advance to ``until`` [us] (default: the scene's end time); every rank calls it."""
        from ..kernels import timestep as clock_slots
        from ..simulation import RunInterrupted

        target = self.template.scene.t_end if until is None else float(until)
        for sim in (self.template, self.local):
            clock = sim.clock.numpy()
            clock[clock_slots.T_END] = target
            sim.clock.assign(clock)
        self.template._target = target
        if self.checkpoints is not None and self.rank == 0:
            self.checkpoints.start(self.time_now(), self.step_count())
        start = time.perf_counter()
        last_print = start
        while True:
            if not self._interval(self.template.cadence):
                continue
            t = self.time_now()
            if self.checkpoints is not None and t < target and self.rank == 0:
                self.checkpoints.after_check(self.template, float(t), self.step_count())
            if self._stop and t < target:
                self.wall_run = getattr(self, "wall_run", 0.0) + time.perf_counter() - start
                raise RunInterrupted(str(self._stop), float(t), self.step_count())
            now = time.perf_counter()
            dt = float(self.template.clock.numpy()[clock_slots.DT])
            if self.progress and self.on_progress is not None and self.rank == 0:
                self.on_progress(float(t), target, self.step_count(), dt, now - start)
            elif self.progress and self.rank == 0 and now - last_print > self.progress_seconds:
                last_print = now
                print(f"  [{self.template.scene.name}] t = {t:.6g} / {target:.6g} us, step {self.step_count()}, "
                      f"dt = {dt:.3e} us, wall {now - start:.1f} s ({self.size} ranks)", file=sys.stderr, flush=True)
            if t >= target:
                break
            self._migrate()
        self.wall_run = getattr(self, "wall_run", 0.0) + time.perf_counter() - start
        return self.result()

    def _migrate(self):
        """Owners from the current positions under the decomposition's cuts; the cuts are redone
        when they leave a rank without particles or the largest rank owns more than
        ``1 + imbalance`` times the mean. The local runs
        are rebuilt when a particle changed owner or the halo left less than 2 search radii
        between an owned particle and a particle not held here."""
        previous = self.owner
        self._collective(lambda: self._decompose(False))
        counts = sum(np.bincount(self.owner[s], minlength=self.size) for s in SETS)
        if counts.max() > (1.0 + self.imbalance) * counts.mean():
            self._collective(lambda: self._decompose(True))
            self.rebalances += 1
        moved = int(sum(int(np.count_nonzero(previous[s] != self.owner[s])) for s in SETS))
        margin = self._halo_margin(self._positions())
        margins = self.comm.allgather(margin)
        if moved or min(margins) < 2.0 * self.reach:
            self.migrated += moved
            self._build(reason="migrate")

    def _halo_margin(self, positions) -> float:
        owned = np.concatenate([positions[s][self.owned_global[s]] for s in SETS])
        foreign = []
        for s in SETS:
            held = np.zeros(len(positions[s]), dtype=bool)
            held[self.local_index[s]] = True
            foreign.append(positions[s][~held])
        return nearest_foreign_distance(owned, np.concatenate(foreign))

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
        # the failing state itself (positions of the particle named in the message)
        self.gather()
        self.template.fault_time.assign(np.array([min(times)]))
        message, info = None, None
        if self.rank == 0:
            try:
                self.template._fail(fault)
            except SimulationFault as exc:
                message, info = str(exc), exc.info
        message, info = self.comm.bcast((message, info), root=0)
        raise SimulationFault(message, info)

    # ------------------------------------------------------------------ restart / output
    def restore(self, path: str) -> list[str]:
        """Continue from a state file written on any number of ranks (or one)."""
        changed = self._collective(lambda: self.template.restore(path))
        self._collective(lambda: self._decompose(rebalance=True))
        self._build(reason="restore")
        return changed

    def write_checkpoint(self, path: str, extra: dict | None = None) -> str:
        if self.rank == 0:
            self.template.write_checkpoint(path, extra=extra)
        self.comm.Barrier()
        return path

    def time_now(self) -> float:
        return self.template.time_now()

    def step_count(self) -> int:
        return self.template.step_count()

    def result(self):
        result = self.template.result()
        result.device = f"{self.local_device} x {self.size} ranks"
        result.wall_run = getattr(self, "wall_run", 0.0)
        result.wall_setup = self.wall_setup
        result.parallel = self.report()
        return result

    def exchange_totals(self) -> dict:
        """This rank's ghost refreshes since the start (every exchanger of every rebuild):
        ``seconds`` in refreshes (``pack_seconds`` of them packing and unpacking), ``bytes``
        and ``messages`` sent through MPI, ``staged``
        bytes copied between device and host (0 on the CPU), ``refreshes`` done."""
        ex = self.exchanger
        return {"seconds": self.seconds["exchange"] + ex.seconds,
                "bytes": self._done["bytes_sent"] + ex.bytes_sent,
                "staged": self._done["staged_bytes"] + ex.staged_bytes,
                "pack_seconds": self._done["pack_seconds"] + getattr(ex, "pack_seconds", 0.0),
                "messages": self._done["messages"] + ex.messages,
                "refreshes": self._done["refreshes"] + ex.refreshes}

    def memory(self) -> dict:
        """This rank's memory [bytes]: ``local_run`` (every array of the local Simulation, on
        its device), ``template`` (the global state every rank holds on the host),
        ``exchange_buffers`` (packed send and receive buffers, device and pinned host) and
        ``peak_rss`` (the process's peak resident set, all of it)."""
        import resource

        from ..memory import device_array_bytes

        ex = self.exchanger
        buffers = sum(b.capacity for b in ex.buffer.values()) + sum(b.capacity for b in ex._pinned.values())
        return {"local_run": device_array_bytes(self.local), "template": device_array_bytes(self.template),
                "exchange_buffers": int(buffers),
                "peak_rss": int(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss) * 1024}

    def report(self) -> dict:
        """Per-rank particle counts, ghost fractions and times (every rank gets all ranks')."""
        totals = self.exchange_totals()
        mine = {"rank": self.rank, "device": self.local_device,
                "seconds": dict(self.seconds, exchange=totals["seconds"]),
                "bytes_sent": totals["bytes"], "staged_bytes": totals["staged"],
                "refreshes": totals["refreshes"], "messages": totals["messages"],
                "neighbour_ranks": len(self.plan.neighbours), "memory": self.memory()}
        everyone = self.comm.allgather(mine)
        for entry, counts in zip(everyone, self.plan.summary()):
            entry.update(counts)
        return {"ranks": self.size, "depth": self.depth, "halo_cm": self.halo, "rebuilds": self.rebuilds, "rebalances": self.rebalances,
                "migrated": self.migrated, "per_rank": everyone}


def _name(path):
    for key in reversed(path):
        if isinstance(key, str):
            return key
    return ""
