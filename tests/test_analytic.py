"""Tests of the exact solutions (Noh, Sedov) and error norms in wsph.analytic."""

import math
import time

import numpy as np
import pytest

from wsph.analytic import (
    l1_error,
    mean_in_window,
    noh_post_shock_density,
    noh_solution,
    peak_position,
    sedov_alpha,
    sedov_solution,
    shock_position,
)

GEOMETRIES = ["planar", "cylindrical", "spherical"]
DIMENSION = {"planar": 1, "cylindrical": 2, "spherical": 3}
# Measure of the unit "sphere" in each geometry: planar counts both sides.
SIGMA = {"planar": 2.0, "cylindrical": 2.0 * math.pi, "spherical": 4.0 * math.pi}


def raises_naming(name, function, **args):
    """``function(**args)`` raises a ValueError whose message names the parameter ``name``."""
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        function(**args)


def _fluxes(rho, w, p, e):
    """Mass, momentum and energy fluxes through a surface moving with the shock.

    ``w`` is the gas velocity relative to the shock.
    """
    return np.array([
        rho * w,
        rho * w * w + p,
        rho * w * (e + p / rho + 0.5 * w * w),
    ])


# ----------------------------------------------------------------------------
# Noh
# ----------------------------------------------------------------------------

@pytest.mark.parametrize("geometry, expected", [("spherical", 64.0),
                                                ("cylindrical", 16.0),
                                                ("planar", 4.0)])
def test_noh_post_shock_density_gamma_5_3(geometry, expected):
    assert noh_post_shock_density(5.0 / 3.0, geometry) == pytest.approx(expected, rel=1e-12)
    sol = noh_solution([0.0, 0.05, 0.1], t=0.6, gamma=5.0 / 3.0, geometry=geometry)
    np.testing.assert_allclose(sol["rho"], expected, rtol=1e-12)
    # Integer geometry codes and rho0 scaling.
    n = DIMENSION[geometry]
    assert noh_post_shock_density(5.0 / 3.0, n, rho0=2.5) == pytest.approx(2.5 * expected)


@pytest.mark.parametrize("gamma", [5.0 / 3.0, 1.4])
@pytest.mark.parametrize("geometry", GEOMETRIES)
def test_noh_jump_conditions(gamma, geometry):
    t, rho0, u0 = 0.7, 1.3, 2.0
    r_s = 0.5 * (gamma - 1.0) * u0 * t
    eps = 1e-13
    sol = noh_solution([r_s * (1 - eps), r_s * (1 + eps)], t, gamma, geometry, rho0, u0)
    assert sol["shock_radius"] == pytest.approx(r_s, rel=1e-14)
    shock_speed = sol["shock_speed"]
    assert shock_speed == pytest.approx(r_s / t, rel=1e-14)
    post = _fluxes(sol["rho"][0], sol["u"][0] - shock_speed, sol["p"][0], sol["e"][0])
    pre = _fluxes(sol["rho"][1], sol["u"][1] - shock_speed, sol["p"][1], sol["e"][1])
    np.testing.assert_allclose(post, pre, rtol=1e-10)
    # The shocked gas is at rest, the unshocked gas cold and falling in.
    assert sol["u"][0] == 0.0 and sol["u"][1] == -u0
    assert sol["p"][1] == 0.0 and sol["e"][1] == 0.0
    assert sol["e"][0] == pytest.approx(0.5 * u0 ** 2)
    assert sol["p"][0] == pytest.approx((gamma - 1.0) * sol["rho"][0] * sol["e"][0])


@pytest.mark.parametrize("geometry", GEOMETRIES)
def test_noh_unshocked_profile_and_origin(geometry):
    n = DIMENSION[geometry]
    t = 0.6
    r = np.array([0.0, 0.3, 0.5, 1.0])
    sol = noh_solution(r, t, geometry=geometry, rho0=2.0, u0=1.5)
    outside = r > sol["shock_radius"]
    np.testing.assert_allclose(sol["rho"][outside], 2.0 * (1.0 + 1.5 * t / r[outside]) ** (n - 1))
    np.testing.assert_array_equal(sol["u"][outside], -1.5)
    # r = 0 is shocked for t > 0, and the initial state at t = 0: never NaN.
    assert sol["u"][0] == 0.0
    initial = noh_solution(r, 0.0, geometry=geometry, rho0=2.0, u0=1.5)
    for key in ("rho", "u", "p", "e"):
        assert np.all(np.isfinite(initial[key]))
    np.testing.assert_array_equal(initial["rho"], 2.0)
    np.testing.assert_array_equal(initial["u"], -1.5)
    assert initial["shock_radius"] == 0.0


def test_noh_post_shock_density_validation():
    with pytest.raises(ValueError, match="gamma"):
        noh_post_shock_density(1.0, "planar")
    with pytest.raises(ValueError, match="geometry"):
        noh_post_shock_density(1.4, "conical")
    with pytest.raises(ValueError, match="rho0"):
        noh_post_shock_density(1.4, "planar", rho0=0.0)


# ----------------------------------------------------------------------------
# Sedov
# ----------------------------------------------------------------------------

def test_sedov_alpha_spherical_gamma_1_4():
    # Kamm & Timmes 2007 (LA-UR-07-2849) / LANL ExactPack: 0.851072.
    assert sedov_alpha(1.4, "spherical") == pytest.approx(0.851072, rel=1e-5)


def test_sedov_alpha_cylindrical_gamma_1_4():
    # Kamm & Timmes tabulate 0.9840; the closed-form solution gives 0.984074.
    alpha = sedov_alpha(1.4, "cylindrical")
    assert alpha == pytest.approx(0.9840, rel=1e-4)
    assert alpha == pytest.approx(0.984074, rel=1e-6)


def test_sedov_alpha_planar_gamma_1_4_energy_convention():
    # The package's planar energy counts both halves of the slab; Kamm &
    # Timmes's 0.5385 counts one half (dV = dr on 0 <= r <= r_s).
    alpha = sedov_alpha(1.4, "planar")
    assert alpha / 2.0 == pytest.approx(0.5385, rel=1e-3)
    assert alpha == pytest.approx(1.077486, rel=1e-6)


def test_sedov_alpha_spherical_gamma_5_3():
    # The classic xi_0 = 1.15167 of r_s = xi_0 (E t^2 / rho0)^(1/5).
    assert sedov_alpha(5.0 / 3.0, 3) == pytest.approx(1.15167 ** -5, rel=5e-5)


def _volume_energy(sol, r, gamma, geometry):
    """Trapezoid-rule kinetic + internal energy of a profile sampled at r."""
    n = DIMENSION[geometry]
    density = 0.5 * sol["rho"] * sol["u"] ** 2 + sol["p"] / (gamma - 1.0)
    f = SIGMA[geometry] * density * r ** (n - 1)
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(r)))


@pytest.mark.parametrize("gamma, geometry", [
    (1.4, "spherical"), (1.4, "cylindrical"), (1.4, "planar"),
    (5.0 / 3.0, "spherical"), (1.2, "spherical"), (1.2, "planar"),
])
def test_sedov_energy_integral(gamma, geometry):
    energy, rho0, t = 2.5, 1.7, 3.0
    shock_radius = sedov_solution([0.0], t, energy, rho0, gamma, geometry)["shock_radius"]
    r = np.linspace(0.0, shock_radius, 40001)
    sol = sedov_solution(r, t, energy, rho0, gamma, geometry)
    assert _volume_energy(sol, r, gamma, geometry) == pytest.approx(energy, rel=1e-5)


@pytest.mark.parametrize("gamma", [1.4, 5.0 / 3.0, 1.2])
@pytest.mark.parametrize("geometry", GEOMETRIES)
def test_sedov_rankine_hugoniot_behind_shock(gamma, geometry):
    n = DIMENSION[geometry]
    energy, rho0, t = 0.8, 2.0, 1.5
    alpha = sedov_alpha(gamma, geometry)
    r_s = (energy / (alpha * rho0)) ** (1.0 / (n + 2)) * t ** (2.0 / (n + 2))
    sol = sedov_solution([r_s * (1.0 - 1e-12), r_s, r_s * (1.0 + 1e-9)],
                         t, energy, rho0, gamma, geometry)
    assert sol["shock_radius"] == pytest.approx(r_s, rel=1e-12)
    assert sol["alpha"] == alpha
    D = 2.0 * r_s / ((n + 2) * t)
    assert sol["shock_speed"] == pytest.approx(D, rel=1e-12)
    for i in (0, 1):
        assert sol["rho"][i] == pytest.approx(rho0 * (gamma + 1) / (gamma - 1), rel=1e-9)
        assert sol["u"][i] == pytest.approx(2.0 * D / (gamma + 1), rel=1e-9)
        assert sol["p"][i] == pytest.approx(2.0 * rho0 * D ** 2 / (gamma + 1), rel=1e-9)
        assert sol["e"][i] == pytest.approx(sol["p"][i] / ((gamma - 1) * sol["rho"][i]), rel=1e-9)
    # Just outside: the cold background at rest.
    assert (sol["rho"][2], sol["u"][2], sol["p"][2], sol["e"][2]) == (rho0, 0.0, 0.0, 0.0)


@pytest.mark.parametrize("gamma", [1.4, 5.0 / 3.0, 1.2, 3.0])
@pytest.mark.parametrize("geometry", GEOMETRIES)
def test_sedov_centre_is_finite(gamma, geometry):
    r = np.array([0.0, 1e-300, 1e-12, 1e-6, 1e-3, 0.01])
    sol = sedov_solution(r, 1.0, 1.0, gamma=gamma, geometry=geometry)
    for key in ("rho", "u", "p", "e"):
        assert not np.any(np.isnan(sol[key])), key
    assert sol["rho"][0] == 0.0 and sol["u"][0] == 0.0
    assert np.all(np.isfinite(sol["p"])) and np.all(sol["p"] > 0.0)
    assert np.all(np.isfinite(sol["rho"])) and np.all(np.isfinite(sol["u"]))
    # The central pressure plateau: p is flat to high accuracy near r = 0.
    np.testing.assert_allclose(sol["p"][:4], sol["p"][0], rtol=1e-9)
    # e = p / ((gamma-1) rho) diverges only at the centre itself.
    assert sol["e"][0] == math.inf
    assert np.all(np.isfinite(sol["e"][3:]))


@pytest.mark.parametrize("gamma", [1.4, 1.2])
@pytest.mark.parametrize("geometry", GEOMETRIES)
def test_sedov_profiles_satisfy_energy_first_integral(gamma, geometry):
    # Energy conservation inside each similarity surface r = xi r_s(t):
    # (xi D - u) (rho u^2 / 2 + p / (gamma-1)) = p u.  An independent check
    # of the integrated profile (the integrator does not impose it on P).
    t = 1.0
    sol0 = sedov_solution([0.0], t, 1.0, gamma=gamma, geometry=geometry)
    r_s, D = sol0["shock_radius"], sol0["shock_speed"]
    r = np.linspace(0.0, r_s, 2001)
    sol = sedov_solution(r, t, 1.0, gamma=gamma, geometry=geometry)
    lhs = (r / r_s * D - sol["u"]) * (0.5 * sol["rho"] * sol["u"] ** 2 + sol["p"] / (gamma - 1))
    rhs = sol["p"] * sol["u"]
    scale = sol["p"].max() * D
    assert np.max(np.abs(lhs - rhs)) < 1e-7 * scale


def test_sedov_profile_shape_and_background():
    r = np.linspace(0.0, 2.0, 800).reshape(400, 2)
    sol = sedov_solution(r, 1.0, 1.0)
    assert sol["rho"].shape == r.shape
    flat_r = r.ravel()
    inside = flat_r <= sol["shock_radius"]
    rho = sol["rho"].ravel()
    # Density rises monotonically from the evacuated centre to the shock.
    assert np.all(np.diff(rho[inside]) > 0.0)
    np.testing.assert_array_equal(rho[~inside], 1.0)
    np.testing.assert_array_equal(sol["p"].ravel()[~inside], 0.0)
    # At t = 0 the background state is returned everywhere.
    initial = sedov_solution([0.0, 0.5], 0.0, 1.0, rho0=3.0)
    np.testing.assert_array_equal(initial["rho"], 3.0)
    np.testing.assert_array_equal(initial["p"], 0.0)
    assert initial["shock_radius"] == 0.0


def test_scalar_radius_gives_0d_arrays():
    noh = noh_solution(0.1, 0.3)
    sedov = sedov_solution(0.5, 1.0, 1.0)
    for sol in (noh, sedov):
        for key in ("rho", "u", "p", "e"):
            assert np.shape(sol[key]) == ()
    assert float(noh["rho"]) == pytest.approx(64.0)


def test_sedov_shock_radius_scaling():
    # r_s ~ (E / rho0)^(1/(n+2)) t^(2/(n+2)).
    for geometry, n in DIMENSION.items():
        a = sedov_solution([0.0], 1.0, 1.0, geometry=geometry)["shock_radius"]
        b = sedov_solution([0.0], 4.0, 3.0, rho0=2.0, geometry=geometry)["shock_radius"]
        assert b / a == pytest.approx(1.5 ** (1.0 / (n + 2)) * 4.0 ** (2.0 / (n + 2)), rel=1e-12)


def test_sedov_speed_1000_radii():
    r = np.linspace(0.0, 1.5, 1000)
    start = time.perf_counter()
    # gamma = 1.3 is not used elsewhere, so this includes building the profile.
    sedov_solution(r, 1.0, 1.0, gamma=1.3, geometry="spherical")
    assert time.perf_counter() - start < 0.5


#: per solution: valid arguments, and (one bad argument, the parameter its error must name)
BAD_ARGUMENTS = {
    noh_solution: (dict(r=[0.1, 0.2], t=0.5), [
        (dict(gamma=1.0), "gamma"), (dict(gamma=0.5), "gamma"), (dict(t=-1.0), "t"), (dict(rho0=0.0), "rho0"),
        (dict(rho0=-1.0), "rho0"), (dict(u0=0.0), "u0"), (dict(u0=-1.0), "u0"),
        (dict(geometry="spheical"), "geometry"), (dict(geometry=4), "geometry"), (dict(r=[0.1, -0.2]), "r")]),
    sedov_solution: (dict(r=[0.1, 0.2], t=1.0, energy=1.0), [
        (dict(gamma=1.0), "gamma"), (dict(gamma=7.0), "gamma"), (dict(t=-0.1), "t"), (dict(energy=0.0), "energy"),
        (dict(energy=-1.0), "energy"), (dict(rho0=0.0), "rho0"), (dict(geometry="toroidal"), "geometry"),
        (dict(geometry=0), "geometry"), (dict(r=[-0.5]), "r")]),
}


@pytest.mark.parametrize("solution, args, bad, name",
                         [(f, args, bad, name) for f, (args, cases) in BAD_ARGUMENTS.items() for bad, name in cases])
def test_solution_validation_names_the_parameter(solution, args, bad, name):
    raises_naming(name, solution, **{**args, **bad})


def test_sedov_alpha_validation():
    with pytest.raises(ValueError, match="gamma"):
        sedov_alpha(0.9, "planar")
    with pytest.raises(ValueError, match="geometry"):
        sedov_alpha(1.4, "square")
    # gamma >= 7 is only excluded in spherical geometry.
    assert sedov_alpha(10.0, "planar") > 0.0


# ----------------------------------------------------------------------------
# Norms
# ----------------------------------------------------------------------------

def _uniform(n=100, dx=0.01):
    return (np.arange(n) + 0.5) * dx


def test_l1_error_displaced_step():
    r = _uniform()
    exact = np.where(r < 0.5, 2.0, 0.0)
    computed = np.where(r < 0.53, 2.0, 0.0)  # step displaced by 3 spacings
    # Window edges fall on cell boundaries, so the weights sum to 0.8.
    assert l1_error(r, computed, exact, 0.1, 0.9) == pytest.approx(2.0 * 0.03 / 0.8, rel=1e-12)
    # Order does not matter.
    perm = np.random.default_rng(1).permutation(r.size)
    assert l1_error(r[perm], computed[perm], exact[perm], 0.1, 0.9) == pytest.approx(0.075)
    # A window missing the displacement sees no error.
    assert l1_error(r, computed, exact, 0.6, 0.9) == 0.0


def test_l1_error_is_a_mean_absolute_error():
    r = np.sort(np.random.default_rng(2).uniform(0.0, 1.0, 300))
    values = np.sin(r)
    assert l1_error(r, values + 0.25, values, 0.2, 0.7) == pytest.approx(0.25, rel=1e-12)
    assert l1_error(r, values - 0.25, values, 0.2, 0.7) == pytest.approx(0.25, rel=1e-12)


def test_l1_error_default_weights_nonuniform():
    r = np.array([0.0, 1.0, 3.0])
    # Cells: [0, 0.5], [0.5, 2], [2, 3] -> weights 0.5, 1.5, 1.0; total 3.
    zero = np.zeros(3)
    assert l1_error(r, [1.0, 0.0, 0.0], zero, 0.0, 3.0) == pytest.approx(0.5 / 3.0)
    assert l1_error(r, [0.0, 1.0, 0.0], zero, 0.0, 3.0) == pytest.approx(1.5 / 3.0)
    assert l1_error(r, [0.0, 0.0, 1.0], zero, 0.0, 3.0) == pytest.approx(1.0 / 3.0)


def test_l1_error_cells_clipped_to_window():
    # Spheral's gridpnorm clips each particle's cell to [r_min, r_max].
    r = np.arange(5.0)
    zero = np.zeros(5)
    err_at_3 = np.array([0.0, 0.0, 0.0, 2.0, 0.0])
    # Cell of r = 3 is [2.5, 3.5] -> [2.5, 3.2]; total window weight 3.2.
    assert l1_error(r, err_at_3, zero, 0.0, 3.2) == pytest.approx(2.0 * 0.7 / 3.2)
    # r = 3 lies outside [0, 2.9] but its cell overlaps it by 0.4.
    assert l1_error(r, err_at_3, zero, 0.0, 2.9) == pytest.approx(2.0 * 0.4 / 2.9)
    # NaNs in particles whose cells miss the window do not leak in.
    bad = err_at_3.copy()
    bad[4] = np.nan
    assert l1_error(r, bad, zero, 0.0, 3.2) == pytest.approx(2.0 * 0.7 / 3.2)


def test_l1_error_explicit_weights():
    r = np.array([0.1, 0.2, 0.3, 0.4])
    values = np.array([1.0, 2.0, 3.0, 100.0])
    exact = np.zeros(4)
    weights = np.array([1.0, 1.0, 2.0, 5.0])
    # r = 0.4 is outside the window and ignored.
    expected = (1.0 + 2.0 + 2.0 * 3.0) / 4.0
    assert l1_error(r, values, exact, 0.0, 0.35, weights=weights) == pytest.approx(expected)


def test_l1_error_validation():
    r = _uniform(10)
    v = np.zeros(10)
    with pytest.raises(ValueError, match="values"):
        l1_error(r, v[:9], v, 0.0, 1.0)
    with pytest.raises(ValueError, match="exact_values"):
        l1_error(r, v, v[:9], 0.0, 1.0)
    with pytest.raises(ValueError, match="r_min"):
        l1_error(r, v, v, 0.5, 0.5)
    with pytest.raises(ValueError, match="r_min"):
        l1_error(r, v, v, 0.6, 0.5)
    with pytest.raises(ValueError, match="window"):
        l1_error(r, v, v, 2.0, 3.0)
    with pytest.raises(ValueError, match="weights"):
        l1_error(r, v, v, 0.0, 1.0, weights=np.ones(3))
    with pytest.raises(ValueError, match="weights"):
        l1_error(r, v, v, 0.0, 1.0, weights=-np.ones(10))
    with pytest.raises(ValueError, match="weights"):
        l1_error([0.5], [1.0], [0.0], 0.0, 1.0)  # one particle: zero-width cell
    with pytest.raises(ValueError, match=r"\br\b"):
        l1_error(np.zeros((2, 5)), v, v, 0.0, 1.0)


def test_shock_position_noh_like_step():
    r = _uniform(100, 0.01)
    rho = np.where(r < 0.2, 64.0, 16.0)
    # Last shocked particle at 0.195, first unshocked at 0.205.
    expected = 0.195 + (64.0 - 32.0) / (64.0 - 16.0) * 0.01
    assert shock_position(r, rho, 32.0) == pytest.approx(expected, rel=1e-12)
    perm = np.random.default_rng(3).permutation(r.size)
    assert shock_position(r[perm], rho[perm], 32.0) == pytest.approx(expected, rel=1e-12)


def test_shock_position_displaced_ramp_is_exact():
    # A linear ramp resolved by several particles: the interpolated crossing
    # is exact whatever the sampling offset.
    for offset in (0.0, 0.0013, 0.0042):
        r = np.arange(0.0, 1.0, 0.01) + offset
        rho = np.interp(r, [0.3, 0.35], [64.0, 16.0])
        assert shock_position(r, rho, 32.0) == pytest.approx(0.3 + 0.05 * 2.0 / 3.0, rel=1e-12)


def test_shock_position_outermost_and_missing():
    r = np.linspace(0.0, 1.0, 11)
    v = np.array([5, 5, 0, 0, 5, 5, 5, 0, 0, 0, 0], dtype=float)
    assert shock_position(r, v, 2.5) == pytest.approx(0.65)
    # Rising profiles have no high-to-low crossing.
    assert math.isnan(shock_position(r, r, 0.5))
    assert math.isnan(shock_position(r, v, 10.0))
    with pytest.raises(ValueError, match="values"):
        shock_position(r, v[:5], 1.0)
    with pytest.raises(ValueError, match="level"):
        shock_position(r, v, float("nan"))


def test_peak_position():
    r = np.sort(np.random.default_rng(4).uniform(0.0, 1.0, 60))
    values = 5.0 - 3.0 * (r - 0.4137) ** 2
    r_peak, v_peak = peak_position(r, values)
    assert r_peak == pytest.approx(0.4137, abs=1e-10)
    assert v_peak == pytest.approx(5.0, abs=1e-10)
    i = np.argmax(values)
    assert peak_position(r, values, refine=False) == (r[i], values[i])
    # A maximum at the end cannot be refined.
    assert peak_position([0.0, 1.0, 2.0], [1.0, 2.0, 3.0]) == (2.0, 3.0)
    with pytest.raises(ValueError, match="values"):
        peak_position(r, values[:-1])


def test_peak_position_sedov_pressure():
    # The spherical Sedov pressure peaks at the shock.
    sol = sedov_solution([0.0], 1.0, 1.0)
    r = np.linspace(0.0, 1.2, 400) * sol["shock_radius"]
    sol = sedov_solution(r, 1.0, 1.0)
    r_peak, _ = peak_position(r, sol["p"])
    assert abs(r_peak - sol["shock_radius"]) < 1.5 * (r[1] - r[0])


def test_mean_in_window():
    r = np.array([0.0, 0.1, 0.2, 0.3, 0.4])
    v = np.array([10.0, 1.0, 2.0, 3.0, 10.0])
    assert mean_in_window(r, v, 0.05, 0.35) == pytest.approx(2.0)
    assert mean_in_window(r, v, 0.1, 0.3) == pytest.approx(2.0)  # inclusive limits
    with pytest.raises(ValueError, match="values"):
        mean_in_window(r, v[:2], 0.0, 1.0)
    with pytest.raises(ValueError, match="r_min"):
        mean_in_window(r, v, 0.3, 0.1)
    with pytest.raises(ValueError, match="window"):
        mean_in_window(r, v, 0.11, 0.19)
