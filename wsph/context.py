"""What a stage receives: :class:`StepContext`, the run's state without the rest of the Simulation.

A stage reads the device, the scene, the two particle sets, the clock and fault records, the
mirror planes, the search domain and the energy-budget arrays from here; the arrays another
stage owns (neighbour lists, the fit, the contact state) come as constructor arguments of the
stage that needs them, so every dependency between stages is written where the step is built.
"""

from __future__ import annotations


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
        budget: :class:`wsph.simulation.EnergyBudgetArrays`, the cumulative energy terms.
    """

    __slots__ = ("device", "scene", "motion", "stress", "clock", "steps", "fault", "fault_time", "overflow",
                 "planes", "domain", "budget")

    def __init__(self, device, scene, motion, stress, clock, steps, fault, fault_time, overflow, planes, domain,
                 budget):
        self.device, self.scene, self.motion, self.stress = device, scene, motion, stress
        self.clock, self.steps, self.fault, self.fault_time, self.overflow = clock, steps, fault, fault_time, overflow
        self.planes, self.domain, self.budget = planes, domain, budget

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
