"""What a stage receives: :class:`StepContext`, the run's state without the rest of the Simulation.

A stage reads the device, the scene, the two particle sets, the clock and fault records, the
mirror planes, the search domain and the energy-budget arrays from here; the arrays another
stage owns (neighbour lists, the fit, the contact state) come as constructor arguments of the
stage that needs them, so every dependency between stages is written where the step is built.
"""

from __future__ import annotations

import numpy as np
import warp as wp


class DeviceError(RuntimeError):
    """The requested Warp device does not exist here."""


def resolve_device(device: str | None) -> wp.context.Device:
    """The Warp device for ``device`` ("cpu", "cuda", "cuda:0", None = Warp's default).

    An absent CUDA device is a clear :class:`DeviceError`, never a crash inside Warp.
    Warp's own start-up and per-module load messages are silenced (set
    ``WSPH_WARP_VERBOSE=1`` to see them); wsph reports compilation time itself.
    """
    import os

    if not os.environ.get("WSPH_WARP_VERBOSE"):
        wp.config.quiet = True
        wp.config.log_level = max(wp.config.log_level, wp.LOG_WARNING)
    wp.init()
    if device is None:
        return wp.get_device()
    name = str(device)
    if name.startswith("cuda"):
        if not wp.is_cuda_available():
            raise DeviceError(f"device: {name!r} was requested but no CUDA device is available "
                              f"(available: {[d.alias for d in wp.get_devices()]}); use --device cpu")
        if name == "cuda":
            name = "cuda:0"
    if name not in [d.alias for d in wp.get_devices()]:
        raise DeviceError(f"device: unknown device {name!r} (available: {[d.alias for d in wp.get_devices()]})")
    return wp.get_device(name)


#: the fault record of a run that has not faulted (flag, stress/motion particle, step, reasons)
FAULT_START = (0, 2**31 - 1, 2**31 - 1, 2**31 - 1, 0, 0, 0, 0)


class EnergyBudgetArrays:
    """Cumulative per-particle terms of the energy budget [Mbar cc] (device arrays, summed on
    the host by :meth:`wsph.simulation.Simulation.energy_budget`): ``force_work`` (motion: the
    work of all forces with the time-centred velocity of each kick), ``constraint_work``
    (motion: the rest of the kinetic-energy change, done by prescribed velocities),
    ``stress_heat`` (stress: the stress work put into the internal energy by the compatible
    energy scheme)."""

    def __init__(self, n_motion: int, n_stress: int, device):
        self.force_work = wp.zeros(n_motion, dtype=wp.float64, device=device)
        self.constraint_work = wp.zeros(n_motion, dtype=wp.float64, device=device)
        self.stress_heat = wp.zeros(n_stress, dtype=wp.float64, device=device)

    def checkpoint_arrays(self) -> dict:
        """The arrays by attribute (the registry's ``budget.*`` fields)."""
        return {"force_work": self.force_work, "constraint_work": self.constraint_work,
                "stress_heat": self.stress_heat}


class StepContext:
    """The shared state of one run, as the stages see it.

    Attributes:
        device: the Warp device every array lives on.
        scene: the validated :class:`wsph.scene.Scene`.
        motion, stress: the particle sets (:mod:`wsph.state`).
        clock: (CLOCK_SIZE,) float64 [us]: t, dt, dt_previous, t_end, dt_reference
            (slots in :mod:`wsph.kernels.timestep`).
        steps: (1,) int32, steps taken.
        fault: (8,) int32, the guards' fault record (flag, particles, step, reasons).
        fault_time: (1,) float64 [us], the time of the first fault.
        overflow: (4,) int32, per neighbour relation the largest count that did not fit.
        planes: :class:`wsph.kernels.mirror.MirrorPlanes`, the reflecting planes.
        domain: (lo, hi), the neighbour-search domain [cm].
        budget: :class:`EnergyBudgetArrays`, the cumulative energy terms.
    """

    __slots__ = ("device", "scene", "motion", "stress", "clock", "steps", "fault", "fault_time", "overflow",
                 "planes", "domain", "budget")

    def __init__(self, device, scene, motion, stress, clock, steps, fault, fault_time, overflow, planes, domain,
                 budget):
        self.device, self.scene, self.motion, self.stress = device, scene, motion, stress
        self.clock, self.steps, self.fault, self.fault_time, self.overflow = clock, steps, fault, fault_time, overflow
        self.planes, self.domain, self.budget = planes, domain, budget

    @classmethod
    def build(cls, scene, device, particles=None) -> "StepContext":
        """A fresh context for ``scene`` on ``device`` (a Warp device): particle sets (or the
        given ``(motion, stress)``), clock at t = 0 with the scene's end time, empty records."""
        from .kernels import timestep as clock_slots
        from .kernels.mirror import MirrorPlanes
        from .state import MotionParticles, StressParticles

        lo, hi, flags = scene.mirror_planes()
        planes = MirrorPlanes()
        planes.lo, planes.hi, planes.flags = wp.vec3d(*lo), wp.vec3d(*hi), int(flags)
        if particles is None:
            motion, stress = MotionParticles(scene, device), StressParticles(scene, device)
        else:  # particle sets built by the caller (e.g. one rank's owned and ghost particles)
            motion, stress = particles
        clock = np.zeros(clock_slots.CLOCK_SIZE)
        clock[clock_slots.T_END] = scene.t_end
        return cls(device, scene, motion, stress, wp.array(clock, dtype=wp.float64, device=device),
                   wp.zeros(1, dtype=wp.int32, device=device),
                   wp.array(np.array(FAULT_START, dtype=np.int32), dtype=wp.int32, device=device),
                   wp.zeros(1, dtype=wp.float64, device=device), wp.zeros(4, dtype=wp.int32, device=device), planes,
                   scene.search_domain(), EnergyBudgetArrays(motion.count, stress.count, device))

    @property
    def staggered_energy(self) -> bool:
        """The compatible energy scheme is on (the scene asks for it and the force is the
        compatible one: only then is the stress work minus the force's work). Derived from
        the scene, not state."""
        return staggered_energy(self.scene)


def staggered_energy(scene) -> bool:
    """Whether ``scene`` runs the compatible energy scheme (:attr:`StepContext.staggered_energy`)."""
    return scene.energy_scheme == "compatible" and scene.momentum == "compatible"


#: the condition classes of each ``kind`` (used only while the scene has no ``conditions(kind)``)
_KIND_CLASSES = {
    "reflecting_plane": "ReflectingPlane", "free_surface": "FreeSurface", "fixed_velocity": "FixedVelocity",
    "contact": "Contact", "rigid_wall": "RigidWall",
}


def conditions_of(scene, kind: str) -> list:
    """The scene's boundary conditions of ``kind`` ("contact", "rigid_wall", ...), in scene order.

    ``scene.conditions(kind)`` where the scene has it; otherwise the conditions whose class is
    the one of that kind in :mod:`wsph.scene` (the same list, before conditions carry a kind).
    """
    if hasattr(scene, "conditions"):
        return list(scene.conditions(kind))
    from . import scene as scene_module

    name = _KIND_CLASSES.get(kind)
    cls = getattr(scene_module, name) if name is not None else None
    if cls is None:
        return [bc for bc in scene.boundary_conditions if getattr(bc, "kind", None) == kind]
    return [bc for bc in scene.boundary_conditions if isinstance(bc, cls)]
