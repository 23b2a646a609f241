"""The stress-test cases (``wsph stress-test``, driven by :mod:`wsph.stress_test`): one module per
family, each case a scene builder and a ``run(params, device) -> dict`` measurement.

* :mod:`wsph.cases.stiff`: the stiff elastic bar and the leapfrog limit of the acoustic box;
* :mod:`wsph.cases.gas`: Sedov and Noh at extreme parameters, receding halves (near vacuum);
* :mod:`wsph.cases.solid`: bars in tension, a ring on a wall, impacts at 10x the Taylor speed,
  the fast Taylor rod and the copper bar sampled at a short host cadence.

The helpers here are what every case shares: a simulation with its last-good state in a
scratch folder, and the finiteness check of every field.
"""

from __future__ import annotations

import numpy as np

from ..scene import Scene


def run_scene(scene: Scene, device: str, cadence: int = 50):
    from ..simulation import Simulation

    return Simulation(scene, device=device, cadence=cadence, failure_path=scratch_path(scene.name))


def scratch_path(name: str) -> str:
    import os
    import tempfile

    return os.path.join(tempfile.gettempdir(), f"wsph_stress_{name}_last_good.h5")


def all_finite(sim) -> bool:
    return all(np.isfinite(a).all() for g in sim.fields().values() for a in g.values())

