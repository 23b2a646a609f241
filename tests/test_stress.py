"""The stress-test cases at reduced size, the guards one case each, and the fixed step."""

import math

import numpy as np
import pytest

from wsph.scene import SceneError
from wsph.simulation import Simulation, SimulationFault
from wsph.stress_test import (CASES, TENSION_2D, acoustic_box, acoustic_frequency_max, elastic_box,
                              nearest_neighbour_distance, receding_halves, run_case, run_cases, run_tension,
                              stiffness_scaling, symmetric_rarefaction_density)

#: physics runs (simulations of many steps): `pytest -m "not slow"` leaves them out
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def quick_results():
    return {r.case: r for r in run_cases(quick=True, echo=False)}


@pytest.mark.parametrize("name", [c.name for c in CASES])
def test_case_ends_stable_and_finite(quick_results, name):
    """No case ends in NaN or an unexplained exception: stable, with a finite checked value, or
    (cases tagged "error-ok", beyond the method's reach) a guard's clear message."""
    r = quick_results[name]
    if "error-ok" in next(c for c in CASES if c.name == name).tags and r.outcome == "clear error":
        assert "step" in r.detail and "t = " in r.detail and "Last good state" in r.detail, r.detail
        return
    assert r.outcome == "stable", r.detail
    assert r.value is not None and math.isfinite(r.value) and r.steps > 0 and r.particles > 0


@pytest.mark.parametrize("name", [c.name for c in CASES if c.name != "noh_gamma_1.1"])
def test_case_passes_its_check(quick_results, name):
    r = quick_results[name]
    assert r.passed, r.detail


def test_noh_gamma_1_1_stays_positive(quick_results):
    """The 21^3 compression is far from resolved at 100 particles (about -55% at the quick
    size): what must hold is a finite, positive, strongly compressed core."""
    r = quick_results["noh_gamma_1.1"]
    assert -1.0 < r.value < 0.5
    assert r.extra["metrics"]["post_shock_density_mean"] > 1000.0


def test_time_step_scales_as_inverse_root_bulk_modulus(quick_results):
    """The elastic bar is self-similar in t sqrt(K) (all moduli scaled together): dt sqrt(K)
    and the energy error are the same for every K (to round-off), the CFL step is close to
    the Courant number, and the bulk modulus really spans four decades."""
    scaling = stiffness_scaling(list(quick_results.values()))
    assert scaling["cases"] == 4
    assert scaling["spread"] < 1e-10 and scaling["energy_spread"] < 1e-10
    for name in ("stiff_K1", "stiff_K10000"):
        assert abs(quick_results[name].value / 0.5 - 1.0) < 0.1
    k = [quick_results[f"stiff_K{f}"].extra["bulk_modulus_Mbar"] for f in ("1", "10000")]
    assert k[1] / k[0] == pytest.approx(1.0e4, rel=1e-12)
    assert all(quick_results[f"stiff_K{f}"].extra["max_plastic_strain"] == 0.0 for f in ("1", "10", "100", "10000"))


def test_compressed_elastic_bar_between_mirror_walls_stays_at_rest():
    """Uniformly pre-compressed (rho 8.2, p about 0.08 Mbar) between two reflecting planes, the bar is an
    exact discrete equilibrium: 300 steps leave it at rest to round-off and its density unchanged."""
    sim = Simulation(elastic_box(41, 1.0, amplitude=0.0, t_end=100.0, density=8.2), device="cpu", cadence=50)
    assert sim.stress.pressure.numpy().min() > 0.05
    sim.advance(300)
    assert sim.step_count() == 300
    assert np.abs(sim.motion.velocity.numpy()).max() < 1e-15
    assert np.abs(sim.stress.density.numpy() / 8.2 - 1.0).max() < 1e-13


def test_nearest_neighbour_distance_is_exact():
    rng = np.random.default_rng(7)
    x = np.zeros((700, 3))
    x[:, :2] = rng.uniform(0.0, 1.0, (700, 2))
    x[123, :2] = x[456, :2] + [3e-4, -4e-4]  # one planted close pair: 5e-4 apart
    d = np.sqrt(((x[:, None, :2] - x[None, :, :2]) ** 2).sum(-1))
    np.fill_diagonal(d, np.inf)
    assert nearest_neighbour_distance(x, 2, chunk=64) == pytest.approx(d.min(), rel=1e-12)
    assert nearest_neighbour_distance(x, 2) <= 5e-4 * (1 + 1e-9)
    assert nearest_neighbour_distance(x, 1) <= nearest_neighbour_distance(x, 2)  # a projection only shrinks it


def test_ring_bounces_off_the_wall(quick_results):
    """The ring arrives at -v and leaves at +v_rebound: its centre-of-mass velocity changes
    sign once, after about half the contact, and the elastic ring does not yield."""
    r = quick_results["ring_wall"].extra
    vcm = np.array(r["centre_of_mass_velocity"]) / 0.005
    assert vcm[0] < -0.5 and vcm.max() > 0.5
    first_positive = int(np.argmax(vcm > 0))
    assert first_positive > 0 and (vcm[first_positive:] > 0).all()
    assert r["energy_error_relative"] < 0.01 and r["min_distance_motion"] > 0.5


def test_impacts_compress_and_yield(quick_results):
    """10x the Taylor speed: the 1D shock reaches the Hugoniot density, iron yields, the 2D
    block spreads sideways (a lateral jet at the wall)."""
    one, two = quick_results["impact_1d"].extra, quick_results["impact_2d"].extra
    assert one["compression_Mbar"] > 1.0 and one["max_plastic_strain"] > 0.1
    assert two["lateral_extent_cm"] > 0.75 and two["max_plastic_strain"] > 0.5


def test_strip_in_tension_clumps_without_hourglass_control(quick_results):
    """Why the 2D tension case runs with hourglass control: without it, motion particles in
    the plastically flowing strip pair up along the pull (min distance a few % of h0); with
    it, the layout stays regular."""
    bare = run_tension(dict(TENSION_2D, cells=20, samples=20, hourglass=0.0), "cpu")
    assert bare["value"] < 0.1 < 0.3 < quick_results["tension_2d"].value
    assert bare["min_distance_motion"] < bare["min_distance_stress"]


def test_leapfrog_limit_is_where_the_operator_says(tmp_path):
    """Fixed-dt runs at 0.95 of the predicted limit stay bounded; at 1.05 they blow up
    (stopped by a guard) within a few hundred steps."""
    n, p = 41, 0.01
    pred = acoustic_frequency_max(Simulation(acoustic_box(n, p), device="cpu"), iterations=300)
    assert pred["relative_change_last_10"] < 1e-3
    dt_crit = pred["dt_critical"]
    h, c = 1.0 / (n - 1), math.sqrt(1.4 * p)
    assert 0.9 < dt_crit * c / h < 1.2  # the MLS stencil's limit is near h/c, not 2h/c
    below = Simulation(acoustic_box(n, p, noise=1e-6, fixed_dt=0.95 * dt_crit, t_end=400 * 0.95 * dt_crit),
                       device="cpu", cadence=10, failure_path=str(tmp_path / "below.h5"))
    below.run()
    assert below.step_count() == 400
    assert abs(below.energy_budget()["total"] / below.initial_energy["total"] - 1.0) < 0.01
    above = Simulation(acoustic_box(n, p, noise=1e-6, fixed_dt=1.05 * dt_crit, t_end=400 * 1.05 * dt_crit),
                       device="cpu", cadence=10, failure_path=str(tmp_path / "above.h5"))
    with pytest.raises(SimulationFault, match="non-positive density|non-finite value"):
        above.run()


def test_fixed_dt_is_taken_exactly_and_clamped_at_the_end():
    dt = 0.013
    sim = Simulation(acoustic_box(21, 0.01, fixed_dt=dt, t_end=1.0), device="cpu", cadence=7)
    sim.advance(3)
    assert sim.clock.numpy()[1] == dt and sim.time_now() == pytest.approx(3 * dt, rel=1e-14)
    sim.run()
    assert sim.step_count() == math.ceil(1.0 / dt) and sim.time_now() == pytest.approx(1.0, rel=1e-14)


@pytest.mark.parametrize("value", [0.0, -1e-3, math.nan, "x"])
def test_bad_fixed_dt(value):
    with pytest.raises(SceneError, match=r"^fixed_dt: "):
        acoustic_box(21, 0.01, fixed_dt=value)


def test_symmetric_rarefaction_matches_toro_test_2():
    """Toro (Riemann Solvers, 3rd ed., sec. 4.3.3), test 2: rho 1, p 0.4, u -+2, gamma 1.4
    gives p* = 0.00189, rho* = 0.02185; at u -+4 a vacuum opens at the centre."""
    rho = symmetric_rarefaction_density(np.array([0.0, 0.05, 10.0]), 0.15, 1.0, 0.4, 2.0, 1.4)
    assert rho[0] == pytest.approx(0.02185, abs=5e-6) and rho[1] == rho[0] and rho[2] == 1.0
    p_star = 0.4 * rho[0] ** 1.4
    assert p_star == pytest.approx(0.00189, abs=5e-6)
    assert symmetric_rarefaction_density(np.array([0.0]), 0.15, 1.0, 0.4, 4.0, 1.4)[0] == 0.0


# ------------------------------------------------------------------------------ guards, one each
def _guard_message_names_everything(exc: SimulationFault, reason: str, particle_set: str):
    text = str(exc)
    info = exc.info
    assert reason in info["reasons"] and reason in text
    assert info["particle_set"] == particle_set and f"{particle_set} particle {info['particle']}" in text
    assert f"step {info['step']}" in text and "t = " in text and str(info["position"]) in text
    return info


def test_guard_non_positive_density(tmp_path):
    sim = Simulation(acoustic_box(41, 0.01), device="cpu", cadence=5, failure_path=str(tmp_path / "f.h5"))
    sim.run(until=0.5)
    rho = sim.stress.density.numpy()
    rho[12] = -0.5
    sim.stress.density.assign(rho)
    with pytest.raises(SimulationFault) as info:
        sim.run()
    got = _guard_message_names_everything(info.value, "non-positive density", "stress")
    assert got["particle"] == 12 and got["last_good_time"] == pytest.approx(0.5)


def test_guard_particle_leaving_the_domain(tmp_path):
    scene = receding_halves(41, 2.0, t_end=0.5)
    scene.domain = ((-1.1, -1.0, -1.0), (1.1, 1.0, 1.0))  # the pistons leave it at t = 0.05
    scene.validate()
    sim = Simulation(scene, device="cpu", cadence=5, failure_path=str(tmp_path / "f.h5"))
    with pytest.raises(SimulationFault) as info:
        sim.run()
    got = _guard_message_names_everything(info.value, "particle left the neighbour-search domain", "stress")
    assert abs(got["position"][0]) > 1.1 and got["time"] == pytest.approx(0.05, abs=0.01)


def test_unknown_case_and_absent_device():
    from wsph.simulation import DeviceError
    from wsph.stress_test import case_named

    with pytest.raises(ValueError, match=r"^cases: unknown case 'bogus'"):
        case_named("bogus")
    import warp as wp

    if not wp.is_cuda_available():
        with pytest.raises(DeviceError, match=r"^device: 'cuda:0' was requested but no CUDA device"):
            run_cases(["stiff_K1"], quick=True, device="cuda:0", echo=False)


def test_a_guarded_failure_is_a_clear_error_row():
    from wsph.stress_test import Case

    def explode(params, device):
        scene = receding_halves(41, 2.0, t_end=0.5)
        scene.domain = ((-1.1, -1.0, -1.0), (1.1, 1.0, 1.0))
        scene.validate()
        Simulation(scene, device=device, failure_path=params["path"]).run()

    import tempfile
    import os

    path = os.path.join(tempfile.mkdtemp(), "f.h5")
    r = run_case(Case("boom", "", explode, {"path": path}, {"path": path}), quick=True)
    assert r.outcome == "clear error" and not r.passed and "left the neighbour-search domain" in r.detail
