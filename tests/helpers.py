"""Small scene builders shared by the tests."""

import numpy as np

from wsph.runner import make_parser


def scene_args(module, *argv):
    return make_parser(module).parse_args(list(argv))


def assert_captured_equals_eager(build, steps: int, device: str = "cpu"):
    """Runs ``steps`` steps of the scene ``build()`` returns captured and eager, and asserts that
    the clocks and every field are equal bit for bit (the clock has advanced)."""
    from wsph.simulation import Simulation

    out = []
    for capture in (True, False):
        sim = Simulation(build(), device=device, capture=capture)
        sim.advance(steps)
        out.append((sim.fields(), sim.clock.numpy()))
    (a, clock_a), (b, clock_b) = out
    assert clock_a[0] > 0 and np.array_equal(clock_a, clock_b)
    for group in a:
        for name in a[group]:
            assert np.array_equal(a[group][name], b[group][name]), f"{group}.{name} differs"
