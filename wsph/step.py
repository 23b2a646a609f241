"""The step, declared: which stages run, in which order, for which scenes; and its check.

:data:`STEP` is the ordered list of :class:`Entry` (a key, the factory that builds the
entry's stage or stages, and the predicate that includes it). :class:`StepBuilder` builds the
included entries in that order; a factory that needs another entry's stage asks the builder
for it by key (``b["fit"]``), which builds that entry first (once), so every link between
stages is written in the factory that makes it. Building then checks the step against the
field registry (:func:`check_step`: every field a stage reads is registered and allocated, and
has an earlier writer in the step unless it may be carried or is constant) and derives the
*carried* fields: those read before they are written within the step, so their value crosses
from one step to the next. The carried fields are what the last good state keeps, what a
checkpoint writes and what a restart restores (:class:`StepPlan`).

``wsph graph SCENE`` prints the built step (:func:`describe`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

from . import stages as st
from .context import conditions_of, staggered_energy
from .fields import REGISTRY


class StepError(ValueError):
    """A step that does not hold together; the message names the stage and the field."""


def _always(b) -> bool:
    return True


@dataclass(frozen=True)
class Entry:
    """One place in the step: ``build(b)`` returns a stage, a list of stages or None;
    ``when(b)`` says whether the scene has it (``b.scene``, ``b.ctx``: see StepBuilder)."""

    key: str
    build: Callable
    when: Callable = _always
    doc: str = ""


# ------------------------------------------------------------------------------- factories
def _search(b, name, query, source, slot):
    return st.NEIGHBOR_SEARCHES[b.neighbor_search](b.ctx, name, query, source, b.capacity, slot)


def _stress_lists(b):
    scene = b.scene
    if scene.support not in ("stretch", "metric"):
        return _search(b, "neighbors[stress->motion]", b.ctx.stress, b.ctx.motion, 1)
    # the support follows the deformation (wsph/stages/support.py)
    if b.neighbor_search != "hash_grid":
        raise ValueError(f"support: {scene.support!r} needs the hash_grid neighbour search")
    if scene.support == "metric" and scene.integration_correction:
        raise ValueError("support: 'metric' (deformed-metric weights) is not implemented with "
                         "integration_correction (its fits keep the isotropic weight)")
    return st.StretchedNeighborSearch(b.ctx, "neighbors[stress->motion]", b.ctx.stress, b.ctx.motion, b.capacity, 1)


def _contact(b):
    pairs, walls = conditions_of(b.scene, "contact"), conditions_of(b.scene, "rigid_wall")
    return st.ContactStage(b.ctx, b["fit"], pairs, walls)


def _correction(b):
    return st.IntegrationCorrection(b.ctx, b["stress_lists"], b["transpose"], b["fit"],
                                    b.scene.integration_correction, b.get("contact"))


def _momentum(b):
    if b.scene.momentum != "compatible":
        return st.DirectMomentum(b.ctx, b["transpose"])
    contact = b.get("contact")
    return st.CompatibleMomentum(b.ctx, b["transpose"], b["fit"], contact.normal if contact else None,
                                 contact.face_e if contact else None, b.get("correction"))


def _pair_lists(b):
    query = st.PairQuery(b.ctx.motion, b.scene.hourglass.support_scale, b.ctx.device)
    return _search(b, "neighbors[motion->motion]", query, b.ctx.motion, 2)


def _viscosity(b):
    from .scene import ScalarViscosity, SwitchedTensorViscosity, TensorViscosity

    visc = b.scene.viscosity
    if isinstance(visc, ScalarViscosity):
        return st.ScalarViscosityStage(b.ctx)
    if isinstance(visc, TensorViscosity):
        return st.TensorViscosityStage(b.ctx)
    if isinstance(visc, SwitchedTensorViscosity):
        return st.SwitchedTensorViscosityStage(b.ctx, b.get("contact"))
    raise TypeError(f"viscosity: unsupported {type(visc).__name__}")  # pragma: no cover - validated earlier


def material_stages(ctx, body: int) -> list:
    """The EOS / strength stages of body ``body``: its material's ``stages(ctx, body)`` hook
    (:mod:`wsph.materials`)."""
    material = ctx.scene.bodies[body].material
    hook = getattr(material, "stages", None)
    if not callable(hook):
        raise TypeError(f"bodies[{body}].material: {type(material).__name__} declares no stages(ctx, body); "
                        f"a material must (wsph.materials)")
    return list(hook(ctx, body))


def condition_stages(ctx, condition, builder=None) -> list:
    """The stages a boundary condition adds at the boundary-stress point of the step (after
    the surface stress, before the drift): its ``stages(ctx)`` hook, none without one. The
    step's stages that the condition names in ``stage_links`` (entry keys, e.g. ``"fit"``) are
    passed to it as keywords, from ``builder``."""
    hook = getattr(condition, "stages", None)
    if not callable(hook):
        return []
    return list(hook(ctx, **{key: builder[key] for key in getattr(condition, "stage_links", ())}))


def _surface(b):
    surface = st.SurfaceStress(b.ctx, b["fit"], b.get("contact"))
    if b.get("contact") is not None:  # the contact search reads the surface stage's unprojected stresses
        b["contact"].surface_stage = surface
    return surface


def _has_contact(b) -> bool:
    return bool(conditions_of(b.scene, "contact") or conditions_of(b.scene, "rigid_wall"))


def _staggered(b) -> bool:
    return staggered_energy(b.scene)


STEP = (
    Entry("timestep", lambda b: st.TimeStep(b.ctx, b["fit"]), doc="stable dt into the clock"),
    Entry("stress_lists", _stress_lists, doc="stress->motion neighbour lists"),
    Entry("transpose", lambda b: st.TransposeLists(b.ctx, "transpose[stress->motion]", b["stress_lists"],
                                                   b.ctx.motion.count), doc="both momentum forms gather over it"),
    Entry("fit", lambda b: st.FitGeometry(b.ctx, b["stress_lists"]), doc="MLS fit geometry"),
    Entry("correction", _correction,
          lambda b: b.scene.momentum == "compatible" and bool(b.scene.integration_correction)),
    Entry("momentum", _momentum, doc="acceleration of the motion particles"),
    Entry("pair_lists", _pair_lists, lambda b: b.scene.hourglass is not None),
    Entry("hourglass", lambda b: st.Hourglass(b.ctx, b["transpose"], b["pair_lists"], b["stress_lists"]),
          lambda b: b.scene.hourglass is not None),
    Entry("stress_stress_lists", lambda b: _search(b, "neighbors[stress->stress]", b.ctx.stress, b.ctx.stress, 3),
          lambda b: b.scene.density_update == "stress_lattice"),
    Entry("stress_work_old", lambda b: st.StressPowerHeating(b.ctx, b["stress_lists"], b["fit"], b.get("correction"),
                                                             old=True), _staggered),
    Entry("kick", lambda b: st.Kick(b.ctx)),
    Entry("hourglass_heat", lambda b: st.HourglassHeating(b.ctx, b["hourglass"]),
          lambda b: _staggered(b) and b.scene.hourglass is not None),
    Entry("deformation", lambda b: st.Deformation(b.ctx, b["stress_lists"], b["fit"], b.get("correction"))),
    Entry("contact", _contact, _has_contact),
    Entry("stress_work", lambda b: st.StressPowerHeating(b.ctx, b["stress_lists"], b["fit"], b.get("correction")),
          _staggered),
    Entry("viscosity", _viscosity, lambda b: b.scene.viscosity is not None),
    Entry("continuity", lambda b: st.Continuity(b.ctx, b.get("stress_stress_lists"))),
    Entry("support", lambda b: b["stress_lists"].tracker, lambda b: b.scene.support in ("stretch", "metric")),
    Entry("materials", lambda b: [s for i in range(len(b.scene.bodies)) for s in material_stages(b.ctx, i)],
          doc="EOS and strength of each body (material hooks)"),
    Entry("surface", _surface, lambda b: b.ctx.stress.has_surface_constraints),
    Entry("conditions", lambda b: [s for bc in b.scene.boundary_conditions for s in condition_stages(b.ctx, bc, b)],
          doc="the boundary conditions' own stages (condition hooks)"),
    Entry("drift", lambda b: st.Drift(b.ctx)),
    Entry("body_keep_out", lambda b: st.BodyKeepOut(b.ctx, b["contact"]),
          lambda b: bool(conditions_of(b.scene, "contact"))),
    Entry("wall_keep_out", lambda b: st.WallKeepOut(b.ctx, conditions_of(b.scene, "rigid_wall")),
          lambda b: bool(conditions_of(b.scene, "rigid_wall"))),
    Entry("guards", lambda b: st.Guards(b.ctx)),
)


class StepBuilder:
    """Builds the entries of ``step`` that the scene includes; ``b[key]`` / ``b.get(key)``
    give an entry's built stage(s) (``get``: None when the scene does not include it)."""

    def __init__(self, ctx, neighbor_search: str, capacity: int, step=STEP):
        self.ctx, self.scene = ctx, ctx.scene
        self.neighbor_search, self.capacity = neighbor_search, int(capacity)
        self.entries = {e.key: e for e in step}
        self.order = list(step)
        self.built = {}
        self._building = []

    def get(self, key: str):
        entry = self.entries[key]
        if not entry.when(self):
            return None
        if key not in self.built:
            if key in self._building:
                raise StepError(f"step: entries {' -> '.join(self._building + [key])} need each other to be built")
            self._building.append(key)
            self.built[key] = entry.build(self)
            self._building.pop()
        return self.built[key]

    def __getitem__(self, key: str):
        out = self.get(key)
        if out is None:
            raise StepError(f"step: entry {key!r} is needed but not part of this scene's step")
        return out

    def stages(self) -> list:
        """The step's stages in order (entries building lists contribute each stage)."""
        out = []
        for entry in self.order:
            built = self.get(entry.key)
            if built is None:
                continue
            out += list(built) if isinstance(built, (list, tuple)) else [built]
        return out


@dataclass
class StepPlan:
    """What the check of a step found: ``carried`` (field names, step order of first read)
    and ``constant`` (read, never written)."""

    carried: list = field(default_factory=list)
    constant: list = field(default_factory=list)

    def kept(self) -> list:
        """Carried fields the host keeps itself (backup, checkpoint): not the rebuilt lists."""
        return [n for n in self.carried if not REGISTRY[n].rebuilt]


def check_step(stages, allocated: Callable[[str], bool] = lambda name: True) -> StepPlan:
    """Check ``stages`` (in step order) against the registry; raise :class:`StepError` naming
    the stage and the field, else return the :class:`StepPlan`.

    ``allocated(name)`` says whether the run holds field ``name`` (a particle-set field the
    scene does not allocate, such as strength fields of a gas, is an error to read or write)."""
    written = set(n for s in stages for n in s.writes)
    for stage in stages:
        for name in tuple(stage.reads) + tuple(stage.writes):
            if name not in REGISTRY:
                raise StepError(f"stage {stage.name!r}: field {name!r} is not in the registry (wsph/fields.py)")
            if not allocated(name):
                raise StepError(f"stage {stage.name!r}: field {name!r} is not allocated for this scene")
        for name in stage.writes:
            if REGISTRY[name].kind == "constant":
                raise StepError(f"stage {stage.name!r} writes {name!r}, a constant of the run")
    before, plan = set(), StepPlan()
    for stage in stages:
        for name in stage.reads:
            if name in before or name in plan.carried or name in plan.constant:
                continue
            kind = REGISTRY[name].kind
            if kind == "scratch":
                raise StepError(f"stage {stage.name!r} reads {name!r}, which no earlier stage of the step writes "
                                f"(a value of this step only)")
            if name not in written:
                plan.constant.append(name)
            elif kind == "state":
                plan.carried.append(name)
        before |= set(stage.writes)
    return plan


def named_arrays(ctx, stages) -> dict:
    """Every registered field a run holds, ``{name: array}`` (a neighbour relation: ``(lists,
    counts)``): the particle sets' allocated fields, the run records, the budget, and what
    each stage publishes in its ``fields()``."""
    out = {}
    for set_name, particles in (("motion", ctx.motion), ("stress", ctx.stress)):
        out.update({f"{set_name}.{attr}": getattr(particles, attr) for attr in particles.allocated})
    out.update({f"run.{attr}": getattr(ctx, attr) for attr in ("clock", "steps", "fault", "fault_time", "overflow",
                                                               "planes")})
    out.update({f"budget.{attr}": arr for attr, arr in ctx.budget.checkpoint_arrays().items()})
    for stage in stages:
        owned = getattr(stage, "fields", None)
        if owned is not None:
            for name, arr in owned().items():
                out.setdefault(name, arr)
    return out


def checkpoint_groups(stages, plan: StepPlan, named: dict) -> dict:
    """The kept carried fields of ``plan`` as a state file groups them: particle-set fields by
    attribute under "motion" / "stress", the others under the name of the stage that owns them
    ("energy budget" for the budget); the run's clock and step count are written apart."""
    owner = {"budget": "energy budget"}
    for stage in stages:
        for name in (stage.fields() if hasattr(stage, "fields") else ()):
            owner.setdefault(name.partition(".")[0], stage.name)
    out = {"motion": {}, "stress": {}, "stages": {}}
    for name in plan.kept():
        group, _, attr = name.partition(".")
        if group in ("motion", "stress"):
            out[group][attr] = named[name]
        elif group != "run":
            out["stages"].setdefault(owner[group], {})[attr] = named[name]
    return out


def build_step(ctx, neighbor_search: str, capacity: int = 32):
    """Build and check the step of ``ctx.scene``: ``(builder, stages, plan)``."""
    builder = StepBuilder(ctx, neighbor_search, capacity)
    stages = builder.stages()
    # the refresh's middle hop (the transpose or the opposite relation) of each list
    from types import SimpleNamespace

    st.link_refresh_partners(SimpleNamespace(stress_lists=builder.get("stress_lists"), motion_lists=None,
                                             pair_lists=builder.get("pair_lists"), transpose=builder.get("transpose")))
    named = named_arrays(ctx, stages)
    return builder, stages, check_step(stages, lambda name: name in named)


def scene_from_flags(name: str, argv):
    """The scene ``name`` with its command-line flags ``argv``, as ``wsph run`` builds it (the
    method preset, energy scheme and integration correction applied after the build);
    returns ``(scene, neighbor_search or None)``."""
    from .runner import make_parser, scene_module, with_method_flags

    module = scene_module(name)
    args = make_parser(module).parse_args(list(argv))
    scene = with_method_flags(module.build(args), args)
    return scene, getattr(args, "neighbor_search", None)


def graph_main(name: str, argv) -> int:
    """``wsph graph SCENE [flags]``: print the scene's step (no kernel is compiled or run)."""
    import sys

    from .context import StepContext
    from .methods import get_method
    from .runner import UsageError
    from .simulation import resolve_device

    try:
        scene, search = scene_from_flags(name, argv)
    except (UsageError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    search = search or get_method(scene.method).neighbor_search
    _, stages, plan = build_step(StepContext.build(scene, resolve_device("cpu")), search)
    print(f"step of {scene.name} ({len(stages)} stages, neighbour search {search}):")
    print(describe(stages, plan))
    return 0


def describe(stages, plan: StepPlan | None = None) -> str:
    """The step in plain text: each stage, its kernels, reads and writes; then the carried fields."""
    lines = []
    for i, stage in enumerate(stages):
        kernels = ", ".join(getattr(k, "key", getattr(k, "__name__", str(k))) for k in stage.kernels)
        lines.append(f"{i:2d}  {stage.name}  [{type(stage).__name__}]")
        lines.append(f"      kernels: {kernels or '-'}")
        lines.append(f"      reads:   {', '.join(stage.reads) or '-'}")
        lines.append(f"      writes:  {', '.join(stage.writes) or '-'}")
    if plan is not None:
        lines.append(f"carried from step to step: {', '.join(plan.carried) or '-'}")
    return "\n".join(lines)
