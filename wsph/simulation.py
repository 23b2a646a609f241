"""Runs a scene: builds the step graph from what the scene needs, advances it, guards it.

Data flow: :class:`~wsph.scene.Scene` -> :mod:`wsph.state` (device arrays) -> the stages of
:mod:`wsph.stages` in a :class:`~wsph.graph.StepGraph` -> kernels in :mod:`wsph.kernels`.

The host looks at the device only every ``cadence`` steps: it reads the clock, the fault
record and the neighbour-list overflow flags, then either keeps a device-side copy of the
state as the *last good state*, or (on a fault) writes that state to HDF5 and stops with a
message naming the particle, its position, the step and the time, or (on a list overflow)
restores it, grows the lists and redoes the steps.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np
import warp as wp

from . import stages as st
from .context import FAULT_START, DeviceError, StepContext, resolve_device, staggered_energy  # noqa: F401
from .graph import StepGraph
from .kernels import timestep as clock_slots
from .scene import Scene

FAULT_REASONS = {4: "non-finite value", 5: "non-positive density", 6: "time-step collapse",
                 7: "particle left the neighbour-search domain"}


class RunInterrupted(RuntimeError):
    """SIGINT/SIGTERM asked the run to stop (:attr:`Simulation.stop_requested`); raised at the
    next host check, after that check's state was kept as the last good state: the arrays
    hold the state at the end of the last step taken, ready to be written and restarted."""

    def __init__(self, reason: str, time: float, step: int):
        super().__init__(f"{reason} at t = {time:.6g} us, step {step}")
        self.reason, self.time, self.step = reason, time, step


class SimulationFault(RuntimeError):
    """A run stopped on a guard; ``info`` holds particle, position, step, time, and the
    path of the last good state written to HDF5."""

    def __init__(self, message: str, info: dict):
        super().__init__(message)
        self.info = info


@dataclass
class RunResult:
    """What a finished run reports. Times in seconds of wall clock, except ``time`` [us]."""

    scene: str
    device: str
    n_motion: int
    n_stress: int
    steps: int
    time: float
    wall_compile: float
    wall_setup: float
    wall_run: float
    energy: dict = field(default_factory=dict)
    neighbor_capacity: dict = field(default_factory=dict)
    regrows: int = 0

    @property
    def particle_steps_per_second(self) -> float:
        return (self.n_motion + self.n_stress) * self.steps / max(self.wall_run, 1e-12)


class Simulation:
    """One run of a scene on one device.

    Args:
        scene: a validated :class:`Scene`.
        device: Warp device name (``"cpu"``, ``"cuda:0"``) or None for Warp's default.
        capture: record one step as a graph and replay it (CPU and CUDA).
        cadence: steps between host checks (faults, overflow, progress, last good state).
        progress: print a progress line about every ``progress_seconds``.
        failure_path: where the last good state goes when a run fails (HDF5).
        neighbor_search: ``"hash_grid"`` (a hash-grid query every step) or ``"refresh"`` (the
            seed's candidates from the previous lists); both give the same lists. ``None``
            (default): the one the scene's method preset names (``hash_grid`` by default).
        particles: ``(motion, stress)`` particle sets already built (e.g. one rank's owned and
            ghost particles, :meth:`wsph.state.MotionParticles.subset`); None: built from the scene.

    Checkpoints: set ``sim.checkpoints`` to a :class:`wsph.io.hdf5.CheckpointWriter` to write
    restart files during :meth:`run`; :meth:`restore` (or :meth:`from_checkpoint`) continues
    from any state file, reproducing the uninterrupted run bit for bit on the same device.
    """

    #: optional :class:`wsph.io.hdf5.CheckpointWriter`, called at every host check of run()
    checkpoints = None
    #: set (to a reason, e.g. "SIGINT") from a signal handler: run() stops at the next host check
    stop_requested = None
    #: optional ``f(t, target, step, dt, wall)`` called at every host check instead of the lines
    on_progress = None

    def __init__(self, scene: Scene, device=None, capture: bool = True, cadence: int = 50,
                 progress: bool = False, progress_seconds: float = 5.0, failure_path: str | None = None,
                 neighbor_capacity: int | None = None, neighbor_search: str | None = None, on_compile=None,
                 particles=None):
        if isinstance(cadence, bool) or int(cadence) != cadence or int(cadence) < 1:
            raise ValueError(f"cadence: expected an integer >= 1 (steps between host checks), got {cadence!r}")
        if neighbor_search is None:  # the scene's method preset picks it (wsph.methods)
            from .methods import get_method

            neighbor_search = get_method(scene.method).neighbor_search
        if neighbor_search not in st.NEIGHBOR_SEARCHES:
            raise ValueError(f"neighbor_search: expected one of {sorted(st.NEIGHBOR_SEARCHES)}, got {neighbor_search!r}")
        self.neighbor_search = neighbor_search
        self.scene = scene
        self.device = resolve_device(device)
        self.capture = capture
        self.cadence = int(cadence)
        self.progress = progress
        self.progress_seconds = progress_seconds
        self.failure_path = failure_path or f"{scene.name}_failure.h5"
        self.regrows = 0
        t0 = time.perf_counter()
        #: what the stages receive (wsph.context); its parts are this run's attributes too
        self.ctx = StepContext.build(scene, self.device, particles)
        for name in ("motion", "stress", "clock", "steps", "fault", "fault_time", "overflow", "planes", "domain",
                     "budget"):
            setattr(self, name, getattr(self.ctx, name))
        self._build_stages(neighbor_capacity)
        if on_compile is not None:  # tell people before a (possibly long) first compilation
            on_compile(self.graph.modules(), self.device)
        self.wall_compile = self.graph.compile()
        self._initialise()
        self.initial_energy = self.energy_budget()
        self.initial_energy_total = self.initial_energy["total"]
        self._backup_arrays = self._state_arrays()
        self._backup = [wp.clone(a) for a in self._backup_arrays]
        if capture:
            self.graph.capture()
        self.wall_setup = time.perf_counter() - t0 - self.wall_compile

    # ------------------------------------------------------------------ graph assembly
    def _build_stages(self, capacity):
        """The scene's step (wsph/step.py), checked, and the fields it carries from step to step."""
        from .step import build_step

        builder, stages, plan = build_step(self.ctx, self.neighbor_search, capacity or 32)
        self.staggered_energy = staggered_energy(self.scene)
        for key in ("timestep", "stress_lists", "transpose", "fit", "contact", "correction", "pair_lists",
                    "stress_stress_lists", "body_keep_out", "wall_keep_out"):
            setattr(self, key, builder.get(key))
        self.motion_lists = None
        self.support_tracker = builder.get("support")
        self.surface_stage = builder.get("surface")
        self.eos_stages = builder.get("materials")
        self.graph = StepGraph(stages, self.device)
        #: the step's carried and constant fields (wsph.step.check_step)
        self.step_plan = plan

    def named_arrays(self) -> dict:
        """Every registered field this run holds, ``{name: array}`` (:func:`wsph.step.named_arrays`)."""
        from .step import named_arrays

        return named_arrays(self.ctx, self.graph.stages)

    def _all_lists(self):
        return [l for l in (self.motion_lists, self.stress_lists, self.pair_lists, self.stress_stress_lists)
                if l is not None]

    def _fit_capacities(self, capacity_given: bool):
        """Size the lists from the initial counts (a margin for compression and jitter)."""
        for lists in self._all_lists():
            lists.build_exact()
            largest = int(lists.count.numpy().max())
            if not capacity_given or largest > lists.capacity:
                lists.allocate(max(8, int(math.ceil(1.5 * largest)) + 4))
                lists.build_exact()
        if self.transpose is not None:
            self.transpose.resize()
            self.transpose.launch()
        self.overflow.zero_()

    def _initialise(self):
        """Neighbour lists, pressure, interpolated velocities and motion density at t = 0."""
        self._fit_capacities(capacity_given=False)
        for stage in self.eos_stages:
            stage.initialise()
        if self.surface_stage is not None:
            self.fit.launch()
            self.surface_stage.launch()
        for stage in self.graph.stages:
            if isinstance(stage, (st.FitGeometry, st.Deformation, st.DirectMomentum, st.CompatibleMomentum)):
                stage.launch()
            elif isinstance(stage, st.IntegrationCorrection):
                self.correction_solve = stage.solve()
        if self.contact is not None:
            # the faces touching at t = 0 carry the contact stress in the first momentum sweep
            self.contact.initialise()
            if self.correction is not None:  # contact faces close the integration constraint
                self.correction_solve = self.correction.solve()
            for stage in self.graph.stages:
                if isinstance(stage, (st.DirectMomentum, st.CompatibleMomentum)):
                    stage.launch()

    def _state_arrays(self) -> list:
        """The arrays of the last good state: the step's carried fields (but the lists, which
        are rebuilt from the positions)."""
        named = self.named_arrays()
        return [named[name] for name in self.step_plan.kept()]

    # ------------------------------------------------------------------ running
    def _keep_good_state(self):
        for dst, src in zip(self._backup, self._backup_arrays):
            wp.copy(dst, src)

    def _restore_good_state(self):
        for dst, src in zip(self._backup_arrays, self._backup):
            wp.copy(dst, src)
        target = getattr(self, "_target", None)
        if target is not None:  # the restore point may predate this run's end time
            clock = self.clock.numpy()
            clock[clock_slots.T_END] = target
            self.clock.assign(clock)
        self._rebuild_lists()

    def _rebuild_lists(self):
        """Exact lists (and their transpose) at the current positions, after the host changed
        the state: a candidate refresh (``neighbor_search="refresh"``) starts from them."""
        if self.neighbor_search == "hash_grid":
            return  # rebuilt from scratch in every step anyway
        for lists in self._all_lists():
            lists.build_exact()
        if self.transpose is not None:
            self.transpose.launch()

    def _grow_lists(self):
        over = self.overflow.numpy()
        for lists in self._all_lists():
            if over[lists.overflow_slot] > 0:
                lists.allocate(int(math.ceil(1.5 * over[lists.overflow_slot])) + 4)
        if self.transpose is not None:
            self.transpose.resize()
        self.overflow.zero_()
        self._rebuild_lists()
        self.regrows += 1
        if self.capture:
            self.graph.capture()

    def time_now(self) -> float:
        return float(self.clock.numpy()[clock_slots.TIME])

    def step_count(self) -> int:
        return int(self.steps.numpy()[0])

    def advance(self, steps: int):
        """Replay ``steps`` steps without any check (for tests and benchmarks)."""
        self.graph.step(steps)

    def run(self, until: float | None = None, on_stop=None) -> RunResult:
        """Advance to ``until`` [us] (default: the scene's end time) and return a report.

        ``on_stop(sim)`` is called each time the clock lands exactly on ``until``.
        """
        target = self.scene.t_end if until is None else float(until)
        clock = self.clock.numpy()
        clock[clock_slots.T_END] = target
        self.clock.assign(clock)
        self._target = target
        wp.synchronize_device(self.device)
        if self.checkpoints is not None:
            self.checkpoints.start(self.time_now(), self.step_count())
        start = time.perf_counter()
        last_print = start
        while True:
            self.graph.step(self.cadence)
            clock = self.clock.numpy()
            fault = self.fault.numpy()
            if fault[0]:
                self._fail(fault)
            if self.overflow.numpy().any():
                self._restore_good_state()
                self._grow_lists()
                continue
            self._keep_good_state()
            t = clock[clock_slots.TIME]
            if self.stop_requested and t < target:
                self.wall_run = getattr(self, "wall_run", 0.0) + time.perf_counter() - start
                raise RunInterrupted(str(self.stop_requested), float(t), self.step_count())
            if self.checkpoints is not None and t < target:
                self.checkpoints.after_check(self, float(t), self.step_count())
            now = time.perf_counter()
            if self.progress and self.on_progress is not None:
                self.on_progress(float(t), target, self.step_count(), float(clock[clock_slots.DT]), now - start)
            elif self.progress and now - last_print > self.progress_seconds:
                last_print = now
                print(f"  [{self.scene.name}] t = {t:.6g} / {target:.6g} us, step {self.step_count()}, "
                      f"dt = {clock[clock_slots.DT]:.3e} us, wall {now - start:.1f} s", file=sys.stderr, flush=True)
            if t >= target:
                break
        wall = time.perf_counter() - start
        self.wall_run = getattr(self, "wall_run", 0.0) + wall
        return self.result()

    def result(self) -> RunResult:
        return RunResult(
            scene=self.scene.name, device=str(self.device), n_motion=self.motion.count, n_stress=self.stress.count,
            steps=self.step_count(), time=self.time_now(), wall_compile=self.wall_compile,
            wall_setup=self.wall_setup, wall_run=getattr(self, "wall_run", 0.0), energy=self.energy_budget(),
            neighbor_capacity={l.name: l.capacity for l in self._all_lists()},
            regrows=self.regrows,
        )

    def _fail(self, fault):
        from .io.hdf5 import write_state

        reasons = [FAULT_REASONS[k] for k in sorted(FAULT_REASONS) if fault[k]]
        info = {"reasons": reasons, "step": int(fault[3]) if fault[3] < 2**31 - 1 else None,
                "time": float(self.fault_time.numpy()[0])}
        where = ""
        if fault[1] < 2**31 - 1:
            i = int(fault[1])
            info.update(particle_set="stress", particle=i, position=self.stress.positions.numpy()[i].tolist())
            where = f"stress particle {i} at {info['position']}"
        elif fault[2] < 2**31 - 1:
            i = int(fault[2])
            info.update(particle_set="motion", particle=i, position=self.motion.positions.numpy()[i].tolist())
            where = f"motion particle {i} at {info['position']}"
        if 6 in [k for k in FAULT_REASONS if fault[k]] and not where:
            where = f"dt fell below {self.scene.dt_collapse:g} of the first step"
        self._restore_good_state()
        good_t = self.time_now()
        write_state(self.failure_path, self, extra={"failure": "; ".join(reasons)})
        info["last_good_state"] = self.failure_path
        info["last_good_time"] = good_t
        step_txt = f"step {info['step']}" if info["step"] is not None else "a step"
        raise SimulationFault(
            f"{self.scene.name}: {', '.join(reasons)} at {step_txt}, t = {info['time']:.6g} us: {where}. "
            f"Last good state (t = {good_t:.6g} us) written to {self.failure_path}", info)

    # ------------------------------------------------------------------ checkpoint / restart
    def checkpoint_arrays(self) -> dict:
        """Every device array that carries information from one step to the next:
        ``{"motion": {name: array}, "stress": {name: array}, "stages": {group: {name: array}}}``,
        the step's carried fields (:func:`wsph.step.checkpoint_groups`). Clock, step counter
        and neighbour capacities are written beside these (:func:`wsph.io.hdf5.write_state`)."""
        from .step import checkpoint_groups

        return checkpoint_groups(self.graph.stages, self.step_plan, self.named_arrays())

    def neighbor_capacities(self) -> dict:
        return {lists.name: lists.capacity for lists in self._all_lists()}

    def write_checkpoint(self, path: str, extra: dict | None = None) -> str:
        """Write a restart file (the same format as every state file) to ``path``."""
        from .io.hdf5 import write_state

        return write_state(path, self, extra=extra)

    def restore(self, path: str) -> list[str]:
        """Continue from the state file ``path``: every evolving array, the clock (t, dt,
        dt_previous, end time, dt reference), the step count, neighbour capacities, regrow
        count and the initial energy budget.

        Raises :class:`wsph.io.hdf5.RestartError` (a ``ValueError`` whose message starts
        with ``restart:``) for a file that is not HDF5, not a wsph state, belongs to another
        scene or set-up, or lacks or mangles a field. Returns the scene controls that differ
        from the file's (e.g. ``cfl``): allowed, but then the run is no longer the original.
        """
        from .io.hdf5 import read_checkpoint

        data = read_checkpoint(path, self)
        for lists in self._all_lists():
            capacity = data["capacities"][lists.name]
            if capacity != lists.capacity:
                lists.allocate(capacity)
        if self.transpose is not None:
            self.transpose.resize()
        arrays = self.checkpoint_arrays()
        for group in ("motion", "stress"):
            for name, arr in arrays[group].items():
                arr.assign(data[group][name])
        for stage_name, kept in arrays["stages"].items():
            for name, arr in kept.items():
                arr.assign(data["stages"][stage_name][name])
        self.clock.assign(data["clock"])
        self.steps.assign(data["steps"])
        self.fault.assign(np.array(FAULT_START, dtype=np.int32))
        self.fault_time.zero_()
        self.overflow.zero_()
        attrs = data["attrs"]
        self.regrows = int(attrs.get("regrows", 0))
        self.initial_energy = {k: float(attrs[f"energy_initial_{k}"]) for k in ("kinetic", "internal", "total")}
        self.initial_energy_total = self.initial_energy["total"]
        self.restored_from = path
        self._target = None
        self._keep_good_state()
        self._rebuild_lists()
        if self.capture:
            self.graph.capture()
        wp.synchronize_device(self.device)
        return data["controls_changed"]

    @classmethod
    def from_checkpoint(cls, path: str, scene: Scene, **kwargs) -> "Simulation":
        """A new Simulation of ``scene`` continued from the state file ``path``."""
        sim = cls(scene, **kwargs)
        sim.restore(path)
        return sim

    # ------------------------------------------------------------------ diagnostics
    def fields(self) -> dict:
        """Host copies of the state, ``{"motion": {...}, "stress": {...}}`` (numpy arrays): the
        registry's output fields (wsph/fields.py) the run allocates."""
        from .fields import set_fields

        return {name: {f.attribute: getattr(particles, f.attribute).numpy()
                       for f in set_fields(name, self.scene) if f.output}
                for name, particles in (("motion", self.motion), ("stress", self.stress))}

    def energy_budget(self) -> dict:
        """Kinetic, internal and total energy [Mbar cc] (geometry-weighted, see wsph.lattice),
        and the named terms of the budget since the start of the run.

        With strength, ``plastic_work`` is the plastic work done so far: already part of
        ``internal`` (it heats the material), reported separately, not added again.

        Terms (each cumulative, [Mbar cc]):
          ``work_prescribed_motion``: work of the prescribed motion-particle velocities (the
          part of each particle's kinetic-energy change the forces did not do);
          ``work_prescribed_stress``: stress work minus force work, ``sum_s heat_s + sum_a
          W_a`` — the work done through prescribed stress-particle velocities (fixed
          velocities, contact) and by forces that are not the adjoint of the stress work
          (hourglass); 0 to round-off in a closed system (compatible energy scheme only);
          ``other_internal``: the rest of the internal-energy change (hourglass heat, surface
          corrections, energy floor); with ``energy_scheme="centred"``: the internal-energy
          change plus the force work, which includes that scheme's time-centring error;
          ``residual``: total change minus the three terms: 0 to round-off;
          ``contact_absorbed`` (scenes with :class:`Contact`): kinetic energy taken by the
          keep-out impulses between bodies; ``total + contact_absorbed`` is what such a run
          conserves, and the residual counts it;
          ``wall_absorbed`` (scenes with :class:`RigidWall`): kinetic energy given to the wall
          by particles that reached it (the keep-out takes their normal velocity); counted in
          the residual the same way.
        """
        v = self.motion.velocity.numpy()
        kinetic = 0.5 * float(np.sum(self.motion.mass.numpy() * np.sum(v * v, axis=1)))
        internal = float(np.sum(self.stress.mass.numpy() * self.stress.energy.numpy()))
        out = {"kinetic": kinetic, "internal": internal, "total": kinetic + internal}
        if self.stress.has_strength:
            out["plastic_work"] = float(np.sum(self.stress.mass.numpy() * self.stress.plastic_work.numpy()))
        # kinetic energy that left the particles at a rigid wall they hit or in the inelastic
        # keep-out impulses between bodies: not in "total"; total + these is what the run
        # conserves, so the residual counts them
        absorbed = {key: float(np.sum(stage.absorbed.numpy()))
                    for key, stage in (("contact_absorbed", getattr(self, "body_keep_out", None)),
                                       ("wall_absorbed", getattr(self, "wall_keep_out", None)))
                    if stage is not None}
        start = getattr(self, "initial_energy", None)
        if start is not None:
            force = float(np.sum(self.budget.force_work.numpy()))
            heat = float(np.sum(self.budget.stress_heat.numpy()))
            motion = float(np.sum(self.budget.constraint_work.numpy()))
            if self.staggered_energy:
                stress, other = heat + force, internal - start["internal"] - heat
            else:
                stress, other = 0.0, internal - start["internal"] + force
            change = out["total"] - start["total"]
            for value in absorbed.values():
                change += value
            out.update(work_prescribed_motion=motion, work_prescribed_stress=stress, other_internal=other,
                       residual=change - motion - stress - other,
                       relative_residual=(change - motion - stress - other) / max(abs(start["total"]), 1e-300))
        out.update(absorbed)
        return out
