"""The declared step: its check, the fields it carries, the registry, `wsph graph`, subsets.

The audit here (:mod:`step_access`) reads the kernels' source to see which arguments each
launch reads and writes, records the launches of one eager step, and names the arrays by the
field registry: a stage whose launches touch a field it does not declare fails the test.
"""

from __future__ import annotations

import numpy as np
import pytest
import warp as wp

from step_access import audit
from wsph import stages as st
from wsph.context import StepContext
from wsph.fields import FIELDS, REGISTRY
from wsph.step import StepBuilder, StepError, check_step, describe

wp.config.quiet = True


def _scene(name, **flags):
    from wsph.runner import arguments, scene_module

    module = scene_module(name)
    return module.build(arguments(module, **flags))


def _step(scene):
    ctx = StepContext.build(scene, "cpu")
    builder = StepBuilder(ctx, "hash_grid", 32)
    return ctx, builder, builder.stages()


class _Reader(st.Stage):
    name = "made-up reader"

    def __init__(self, reads=(), writes=()):
        self.reads, self.writes = tuple(reads), tuple(writes)

    def launch(self):
        pass


def test_a_stage_reading_an_unwritten_field_fails_to_build_naming_both():
    _, _, stages = _step(_scene("noh_1d"))
    check_step(stages)  # the real step holds together
    # the fit's moment matrix is a value of the current step: nothing before the fit writes it
    with pytest.raises(StepError, match=r"'made-up reader'.*'fit\.b'"):
        check_step([_Reader(reads=["fit.b"])] + stages)
    # after the fit it is fine
    at = next(i for i, s in enumerate(stages) if isinstance(s, st.FitGeometry)) + 1
    check_step(stages[:at] + [_Reader(reads=["fit.b"])] + stages[at:])
    with pytest.raises(StepError, match=r"'made-up reader'.*'stress\.colour'.*not in the registry"):
        check_step(stages + [_Reader(reads=["stress.colour"])])
    with pytest.raises(StepError, match=r"'made-up reader' writes 'stress\.mass', a constant"):
        check_step(stages + [_Reader(writes=["stress.mass"])])


def test_strength_fields_of_a_gas_are_not_allocated():
    scene = _scene("noh_1d")
    ctx, _, stages = _step(scene)
    held = {f"stress.{a}" for a in ctx.stress.allocated} | {f"motion.{a}" for a in ctx.motion.allocated}
    with pytest.raises(StepError, match=r"'made-up reader'.*'stress\.plastic_strain'.*not allocated"):
        check_step(stages + [_Reader(reads=["stress.plastic_strain"])],
                   lambda name: name in held or not name.startswith(("stress.", "motion.")))


@pytest.mark.parametrize("name, flags, expected", [
    ("noh_1d", {}, {"motion.positions", "motion.velocity", "stress.positions", "stress.density", "stress.energy",
                    "stress.pressure", "stress.stress", "stress.viscous_stress", "stress.sound_speed",
                    "stress.velocity_gradient", "fit.min_spacing", "run.clock", "run.steps", "budget.force_work"}),
    ("taylor_impact_rz", {}, {"stress.deviatoric_stress", "stress.plastic_strain", "stress.plastic_work",
                              "contact.normal", "contact.face_e", "surface.raw_stress", "surface.stress_change",
                              "body_keep_out.absorbed"}),
])
def test_the_carried_fields_include_the_state_a_restart_needs(name, flags, expected):
    """What a restart must restore (tests/test_restart.py runs it bit for bit) is derived, not listed."""
    _, _, stages = _step(_scene(name, **flags))
    plan = check_step(stages)
    assert expected <= set(plan.kept())
    # constants and records are never kept, the rebuilt lists are carried but not kept
    assert not [n for n in plan.kept() if REGISTRY[n].kind != "state" or REGISTRY[n].rebuilt]


def test_declared_reads_and_writes_cover_every_access_of_a_step():
    from wsph.simulation import Simulation

    for scene in (_scene("noh_1d"), _scene("taylor_impact_rz", resolution=4)):
        sim = Simulation(scene, device="cpu", capture=False)
        found = audit(sim)
        for stage in sim.graph.stages:
            reads, writes, _ = found[stage.name]
            assert set(reads) <= set(stage.reads) | set(stage.writes), (stage.name, set(reads) - set(stage.reads))
            assert set(writes) <= set(stage.writes), (stage.name, set(writes) - set(stage.writes))


def test_the_registry_names_every_particle_set_array_once():
    names = [f.name for f in FIELDS]
    assert len(names) == len(set(names))
    scene = _scene("taylor_impact_rz", resolution=4)
    ctx = StepContext.build(scene, "cpu")
    for set_name, particles in (("motion", ctx.motion), ("stress", ctx.stress)):
        arrays = {k for k, v in vars(particles).items() if isinstance(v, wp.array)}
        assert arrays == set(particles.allocated)
        assert {f"{set_name}.{a}" for a in arrays} <= set(REGISTRY)


def test_graph_prints_the_step_of_noh_1d(capsys):
    from wsph.cli import main

    assert main(["graph", "noh_1d"]) == 0
    out = capsys.readouterr().out
    names = [line.split("  ")[1] for line in out.splitlines() if line[:2].strip().isdigit()]
    assert names[:3] == ["timestep", "neighbors[stress->motion]", "transpose[stress->motion]"]
    assert names[-2:] == ["drift", "guards"] and "kick" in names and "eos[gas]" in names
    assert "kernels: kick" in out and "writes:  motion.velocity" in out
    assert "carried from step to step:" in out and "stress.energy" in out


def test_subset_keeps_the_fields_and_renumbers_the_surface_links():
    scene = _scene("taylor_impact_rz", resolution=4)
    ctx = StepContext.build(scene, "cpu")
    s = ctx.stress
    nxt = s.surface_next.numpy()
    keep = np.sort(np.random.default_rng(1).choice(s.count, size=s.count // 2, replace=False))
    sub = s.subset(keep, "cpu")
    assert sub.count == len(keep) and sub.allocated == s.allocated and sub.has_strength == s.has_strength
    np.testing.assert_array_equal(sub.density.numpy(), s.density.numpy()[keep])
    position = {int(g): i for i, g in enumerate(keep)}
    want = [position.get(int(nxt[g]), -1) if nxt[g] >= 0 else -1 for g in keep]
    np.testing.assert_array_equal(sub.surface_next.numpy(), want)
    assert sub.ranges[0][0] == 0 and sub.ranges[-1][1] == sub.count
