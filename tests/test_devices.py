"""CPU and CUDA agree (runs only where a CUDA device is present)."""

import numpy as np
import pytest
import warp as wp

from helpers import scene_args
from wsph.scenes import noh_1d, noh_rz, sedov_1d, taylor_impact_rz
from wsph.simulation import Simulation

needs_cuda = pytest.mark.skipif(not wp.is_cuda_available(), reason="no CUDA device here")


@needs_cuda
@pytest.mark.parametrize("module,argv", [(sedov_1d, []), (noh_1d, []), (noh_rz, ["--resolution", "40"]), (noh_rz, []),
                                         (taylor_impact_rz, []), (taylor_impact_rz, ["--rigid-wall"])])
def test_cpu_and_cuda_agree_over_100_steps(module, argv):
    out = {}
    for device in ("cpu", "cuda:0"):
        sim = Simulation(module.build(scene_args(module, *argv)), device=device)
        sim.advance(100)
        out[device] = sim.stress.density.numpy()
    rel = np.max(np.abs(out["cpu"] - out["cuda:0"]) / np.abs(out["cpu"]))
    print(f"{module.__name__}: largest relative density difference CPU/CUDA after 100 steps = {rel:.3e}")
    assert rel <= 1e-8
