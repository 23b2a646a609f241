"""`wsph device-check`: stage-by-stage comparison of two runs (here CPU against CPU)."""

import numpy as np

from wsph.cli import main
from wsph.device_check import check, differences
from wsph.scenes import noh_rz, taylor_impact_rz


def test_identical_runs_agree_everywhere():
    lines = []
    result = check(noh_rz, noh_rz.Params(resolution=8), devices=("cpu", "cpu"), steps=2, agree_steps=5, log=lines.append)
    assert result["first_difference"] is None
    assert result["agreement"] == 0.0
    assert any("every array equal" in line for line in lines)


def test_a_difference_is_traced_to_the_stage_that_makes_it(tmp_path):
    ref = str(tmp_path / "ref.npz")
    params = taylor_impact_rz.Params(spacing=0.19)
    check(taylor_impact_rz, params, devices=("cpu",), steps=1, agree_steps=3, write_reference=ref, log=lambda s: None)
    # same run: nothing differs
    same = check(taylor_impact_rz, params, devices=("cpu",), steps=1, agree_steps=3, reference=ref,
                 log=lambda s: None)
    assert same["first_difference"] is None and same["agreement"] == 0.0
    # another impact speed: the velocities differ from the set-up on; the time step from its stage
    lines = []
    other = check(taylor_impact_rz, params.replace(speed=0.03), devices=("cpu",), steps=1, agree_steps=3,
                  reference=ref, log=lines.append)
    assert other["first_difference"] == "set-up"
    first_label, first_found = other["findings"][0]
    assert "motion.velocity" in {name for _, name, _ in first_found}
    later = {label: {name for _, name, _ in found} for label, found in other["findings"][1:]}
    assert any("timestep" in label and "run.clock" in names for label, names in later.items())
    assert other["agreement"] > 1e-6


def test_integer_arrays_must_match_exactly():
    a = {"lists": np.array([[1, 2], [3, 4]], dtype=np.int32), "x": np.array([1.0, 2.0])}
    b = {"lists": np.array([[1, 2], [3, 5]], dtype=np.int32), "x": np.array([1.0, 2.0 + 1e-14])}
    found = differences(a, b, 1e-9)
    assert [name for _, name, _ in found] == ["lists"]
    assert "first 1" in found[0][2]


def test_cli_exit_codes(tmp_path):
    assert main(["device-check", "noh_rz", "--devices", "cpu", "cpu", "--steps", "1", "--agree-steps", "0",
                 "--resolution", "6"]) == 0
    assert main(["device-check", "noh_rz", "--devices", "cpu", "cuda:7", "--steps", "1", "--resolution", "6"]) == 2
