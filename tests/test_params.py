"""Typed scene parameters: one dataclass declaration per scene gives the command-line flags, their
checks and the Python API, and both ways build the same scene."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wsph import scenes_available
from wsph.params import UsageError
from wsph.runner import RunOptions, arguments, make_parser, parse_flags, scene_module

SCENES = list(scenes_available())


def _outside(flag) -> list:
    """Values just outside each declared bound of ``flag`` (an int or float field)."""
    m = flag.meta
    out = []
    if flag.kind is int:
        out += [m["min"] - 1] if m["min"] is not None else []
        out += [m["max"] + 1] if m["max"] is not None else []
    else:
        out += [m["gt"]] if m["gt"] is not None else []
        out += [m["ge"] - 1.0] if m["ge"] is not None else []
        out += [m["lt"]] if m["lt"] is not None else []
        out += [m["le"] + 1.0] if m["le"] is not None else []
        out += [math.nan]
    return out


@pytest.mark.parametrize("name", SCENES)
def test_the_command_line_and_the_python_api_share_defaults_and_ranges(name):
    module = scene_module(name)
    from_flags = make_parser(module).parse_args([])
    assert from_flags == arguments(module)
    assert module.Params().values() == {k: v for k, v in from_flags.values().items()
                                        if k in {f.name for f in module.Params.declared()}}
    checked = 0
    for flag in type(from_flags).declared():
        if flag.kind not in (int, float) or flag.meta["parse"] is not None:
            continue
        for bad in _outside(flag):
            with pytest.raises(UsageError, match=rf"^{flag.flag}: expected"):
                arguments(module, **{flag.name: bad})
            with pytest.raises(SystemExit) as stop:
                make_parser(module).parse_args([flag.flag, repr(bad)])
            assert stop.value.code == 2
            checked += 1
    assert checked >= 5, name  # every scene has ranged numbers (cfl, c1, ...) and the common ones


@pytest.mark.parametrize("name", SCENES)
def test_a_value_given_from_python_gives_the_flags_that_give_it_back(name):
    """``command_words`` (the printed command of ``wsph verify``) parses back to the same params."""
    module = scene_module(name)
    values = {}
    for flag in module.Params.declared():
        if flag.kind is bool and not flag.meta["exclusive"]:
            values[flag.name] = True
        elif flag.meta["choices"] is not None:
            values[flag.name] = sorted(flag.meta["choices"])[-1]
    params = arguments(module, **values)
    assert parse_flags(module, type(params).command_words(values)) == params
    assert params.changed().keys() <= values.keys()


def _scene_summary(scene) -> dict:
    body = scene.bodies[0]
    return {"name": scene.name, "t_end": scene.t_end, "cfl": scene.cfl, "geometry": scene.geometry,
            "conditions": [type(c).__name__ for c in scene.boundary_conditions],
            "viscosity": repr(scene.viscosity), "stress": body.lattice.stress_positions.copy(),
            "motion": body.lattice.motion_positions.copy(), "material": repr(body.material)}


@pytest.mark.parametrize("name,values", [
    ("noh_1d", {"resolution": 50, "geometry": "cylindrical", "gamma": 1.4, "hoop_factor": 0.5}),
    ("sedov_1d", {"spacing": 2.0, "geometry": "planar"}),
    ("taylor_impact_rz", {"resolution": 3, "rigid_wall": True, "strength": "perfect", "yield_stress": 0.01}),
    ("noh_rz", {"resolution": 6, "transverse_factor": None, "jitter": 0.1, "seed": 4}),
])
def test_the_params_object_builds_the_scene_the_flags_build(name, values):
    module = scene_module(name)
    typed = _scene_summary(module.build(module.Params(**values)))
    flags = _scene_summary(module.build(parse_flags(module, module.Params.command_words(values))))
    assert typed.keys() == flags.keys()
    for key in typed:
        if isinstance(typed[key], np.ndarray):
            assert np.array_equal(typed[key], flags[key]), key
        else:
            assert typed[key] == flags[key], key
    assert module.Params(**values) != module.Params()  # the values took effect


def test_conditions_between_fields_are_a_method_of_the_params():
    from wsph.scenes import sedov_1d, taylor_copper_rz, taylor_impact_rz

    with pytest.raises(UsageError, match=r"^--gap: a gap needs two rods"):
        taylor_impact_rz.Params(gap=0.1, wall=True)
    with pytest.raises(UsageError, match=r"^--hot-radius: 200 cm is not inside"):
        sedov_1d.Params(hot_radius=200.0)
    with pytest.raises(UsageError, match=r"^--spacing: the radius 0.32 cm is not a whole number"):
        taylor_copper_rz.Params(spacing=0.07)
    with pytest.raises(UsageError, match=r"^--rods: not allowed together with --wall"):
        taylor_copper_rz.Params(wall=True, rods=True)
    params = taylor_impact_rz.Params(gap=0.1)
    with pytest.raises(UsageError, match=r"^--gap"):
        params.replace(rigid_wall=True)  # a changed copy is checked too


def test_values_are_typed_and_coerced_as_the_command_line_gives_them():
    from wsph.scenes import noh_1d, taylor_impact_rz

    params = noh_1d.Params(resolution=100.0, radius=2)
    assert type(params.resolution) is int and type(params.radius) is float
    with pytest.raises(UsageError, match=r"^--resolution: expected an integer >= 3, got 100.5"):
        noh_1d.Params(resolution=100.5)
    with pytest.raises(UsageError, match=r"^--geometry: invalid choice 3"):
        noh_1d.Params(geometry=3)
    with pytest.raises(UsageError, match=r"^--wall: expected True or False"):
        taylor_impact_rz.Params(wall="yes")
    with pytest.raises(UsageError, match=r"^--snapshots: expected a list"):
        RunOptions(snapshots=0.5)
    assert RunOptions(checkpoint_every="200steps").checkpoint_every == ("steps", 200)
    with pytest.raises(UsageError, match=r"^--checkpoint-every"):
        RunOptions(checkpoint_every="soon")


def test_the_end_time_is_the_scenes_unless_the_run_options_give_one():
    from wsph.scenes import elastic_bars, noh_1d, shock_tube

    assert noh_1d.build(noh_1d.Params()).t_end == noh_1d.Params.T_END == 0.6
    assert noh_1d.build(arguments(noh_1d, t_end=0.2)).t_end == 0.2
    assert shock_tube.build(shock_tube.Params(problem="leblanc")).t_end == 6.0
    bars = elastic_bars.Params(periods=2.0)
    assert elastic_bars.build(bars).t_end == pytest.approx(2.0 / 1.5 * elastic_bars.build(elastic_bars.Params()).t_end)
