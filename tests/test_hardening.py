"""Linear hardening, engineering elastic constants, the linear bulk EOS.

The strength and EOS kernels are driven on one stress particle through homogeneous
deformations (velocity gradient prescribed, ``rho`` integrated exactly from its trace) and
compared with the closed-form elastic-plastic curves:

* uniaxial strain ``L = diag(r, 0, 0)``: the von Mises stress is ``3 G e`` up to yield and
  ``3 G (Y0 + H e) / (3 G + H)`` beyond, with ``e = 2/3 |eps|`` the equivalent total strain;
  the radial return of linear hardening is exact, so this holds to round-off at any step size;
* uniaxial stress (lateral rate chosen each step so the lateral stress vanishes): ``E eps`` up
  to ``Y0`` and ``Y0 + E_t (eps - Y0/E)`` beyond, the engineer's bilinear curve with the
  tangent modulus ``E_t``.
"""

import numpy as np
import pytest
import warp as wp

from wsph.kernels import eos_mie_gruneisen as mgk
from wsph.kernels import strength as sk
from wsph.kernels.views import MaterialState, view_of_arrays
from wsph.materials import (MATERIALS, LinearEOS, LinearHardening, PowerLawHardening, Solid, elastic_moduli,
                            elastic_solid)
from wsph.scene import SceneError


class Particle:
    """One stress particle driven by a prescribed velocity gradient through the Warp kernels
    that a simulation runs (the stage's parameters, :class:`wsph.stages.StrengthStage`)."""

    def __init__(self, solid: Solid, dt: float, device: str = "cpu"):
        from wsph.stages import StrengthStage

        self.solid, self.dt, self.device = solid, dt, device
        stage = StrengthStage(_FakeSim(solid, device), 0)  # the parameters exactly as a run has them
        self.strength_model = stage.model
        self.eos = mgk.solid_eos(solid.eos, solid.shear_modulus, 1.0e-12, True)
        self.rho = float(solid.eos.rho0)
        self.dev = np.zeros((3, 3))
        self.eps_p = 0.0
        self.w_p = 0.0

    def _a(self, x, dtype):
        return wp.array(np.asarray(x, dtype=np.float64).reshape((1,) + np.shape(x)), dtype=dtype, device=self.device)

    def trial(self, lg):
        """State after one step of velocity gradient ``lg`` [1/us] from the current one (not kept):
        (deviator, eps_p, W_p, rho, pressure)."""
        dt = self.dt
        rho1 = self.rho * np.exp(-np.trace(lg) * dt)  # exact for a constant rate
        clock = wp.array([0.0, dt, dt, 1.0, dt], dtype=wp.float64, device=self.device)
        dev, eps, work = self._a(self.dev, wp.mat33d), self._a(self.eps_p, wp.float64), self._a(self.w_p, wp.float64)
        dwork = wp.zeros(1, dtype=wp.float64, device=self.device)
        rho_new, rho_old = self._a(rho1, wp.float64), self._a(self.rho, wp.float64)
        body = view_of_arrays(MaterialState, velocity_gradient=self._a(lg, wp.mat33d), density=rho_new,
                              density_old=rho_old, deviatoric_stress=dev, plastic_strain=eps, plastic_work=work,
                              deviatoric_work=dwork)
        wp.launch(sk.strength_update, dim=1, device=self.device, inputs=[clock, body, self.strength_model])
        p = wp.zeros(1, dtype=wp.float64, device=self.device)
        c = wp.zeros(1, dtype=wp.float64, device=self.device)
        sigma = wp.zeros(1, dtype=wp.mat33d, device=self.device)
        state = view_of_arrays(MaterialState, density=rho_new, energy=self._a(0.0, wp.float64), deviatoric_stress=dev,
                               pressure=p, sound_speed=c, stress=sigma)
        wp.launch(mgk.mie_gruneisen_state, dim=1, device=self.device, inputs=[state, self.eos])
        return dev.numpy()[0], float(eps.numpy()[0]), float(work.numpy()[0]), rho1, float(p.numpy()[0])

    def step(self, lg):
        self.dev, self.eps_p, self.w_p, self.rho, p = self.trial(lg)
        return p


class _FakeSim:
    """The attributes :class:`wsph.stages.StrengthStage` reads (one body, one particle)."""

    def __init__(self, solid, device):
        from types import SimpleNamespace

        self.scene = SimpleNamespace(bodies=[SimpleNamespace(material=solid, name="particle")])
        self.device = device
        self.stress = SimpleNamespace(ranges=[(0, 1)])  # no arrays: the stage's view of them stays empty


def von_mises(dev):
    return float(np.sqrt(1.5 * np.sum(dev * dev)))


# A deliberately strongly hardening solid (E_t = E/4, so H = E/3 differs from E_t by a third):
# a model that used E_t as the plastic modulus, or ignored hardening, fails the curves below.
E_TEST, NU_TEST, Y0_TEST, ET_TEST = 1.0, 0.3, 0.001, 0.25


def hardening_solid():
    return elastic_solid(2.0, E=E_TEST, nu=NU_TEST,
                         strength=LinearHardening(yield_stress=Y0_TEST, tangent_modulus=ET_TEST), name="test")


# ---------------------------------------------------------------------------------------- constants
def test_young_and_poisson_give_bulk_and_shear():
    k, g = elastic_moduli(E=1.17, nu=0.35)
    assert k == pytest.approx(1.17 / (3 * 0.3), rel=1e-14) and g == pytest.approx(1.17 / 2.7, rel=1e-14)
    # and back: E = 9 K G / (3 K + G), nu = (3 K - 2 G) / (2 (3 K + G))
    assert 9 * k * g / (3 * k + g) == pytest.approx(1.17, rel=1e-14)
    assert (3 * k - 2 * g) / (2 * (3 * k + g)) == pytest.approx(0.35, rel=1e-14)
    assert elastic_moduli(K=1.3, G=0.43) == (1.3, 0.43)
    cu = MATERIALS["copper_taylor_benchmark"]()
    assert isinstance(cu.eos, LinearEOS)
    assert cu.eos.bulk_modulus == pytest.approx(1.30, rel=1e-12) and cu.shear_modulus == pytest.approx(0.4333333, rel=1e-6)
    assert cu.strength.young_modulus == pytest.approx(1.17, rel=1e-12)
    # H = E E_t / (E - E_t): 0.1 GPa tangent on 117 GPa
    assert cu.strength.hardening_modulus == pytest.approx(1.17 * 0.001 / (1.17 - 0.001), rel=1e-14)


def test_tangent_modulus_is_the_slope_past_yield():
    h = LinearHardening(yield_stress=Y0_TEST, tangent_modulus=ET_TEST, shear_modulus=0.4, young_modulus=E_TEST)
    assert h.hardening_modulus == pytest.approx(E_TEST / 3.0, rel=1e-14)
    eps = np.array([0.002, 0.004, 0.01])
    sig = h.uniaxial_stress(eps)
    assert np.diff(sig) / np.diff(eps) == pytest.approx([ET_TEST, ET_TEST], rel=1e-12)
    assert h.uniaxial_stress(0.5 * Y0_TEST / E_TEST) == pytest.approx(0.5 * Y0_TEST, rel=1e-14)
    assert h.flow_stress(0.3) == pytest.approx(Y0_TEST + 0.3 * E_TEST / 3.0, rel=1e-14)


def test_linear_eos_is_p_equals_k_eta():
    eos = LinearEOS(rho0=8.93, bulk_modulus=1.3)
    rho = np.array([8.0, 8.93, 9.5, 12.0])
    np.testing.assert_allclose(eos.pressure(rho, 0.7), 1.3 * (1 - 8.93 / rho), rtol=1e-14, atol=1e-16)
    mg = eos.as_mie_gruneisen()
    np.testing.assert_allclose(mg.pressure(rho, 0.7), eos.pressure(rho), rtol=1e-14, atol=1e-16)
    np.testing.assert_allclose(mg.sound_speed_squared(rho, 0.7), eos.sound_speed_squared(rho), rtol=1e-13)


@pytest.mark.parametrize("kwargs, field", [
    (dict(E=1.0, nu=0.5), "material.nu"),
    (dict(E=1.0, nu=-1.0), "material.nu"),
    (dict(E=-1.0, nu=0.3), "material.E"),
    (dict(E=float("nan"), nu=0.3), "material.E"),
    (dict(E=1.0), "material.nu"),
    (dict(nu=0.3), "material.E"),
    (dict(K=1.0), "material.G"),
    (dict(K=0.0, G=0.3), "material.K"),
    (dict(E=1.0, nu=0.3, K=1.0, G=0.3), "material.E"),
    (dict(), "material.K"),
])
def test_bad_elastic_constants_name_the_field(kwargs, field):
    with pytest.raises(SceneError) as err:
        elastic_solid(2.0, **kwargs)
    assert str(err.value).startswith(field + ":"), str(err.value)


@pytest.mark.parametrize("model, field", [
    (LinearHardening(yield_stress=0.001, tangent_modulus=1.5), "m.strength.tangent_modulus"),  # E_t >= E
    (LinearHardening(yield_stress=0.001, tangent_modulus=-0.1), "m.strength.tangent_modulus"),
    (LinearHardening(yield_stress=-0.001, tangent_modulus=0.1), "m.strength.yield_stress"),
    (LinearHardening(yield_stress=0.001), "m.strength.tangent_modulus"),  # neither modulus
    (LinearHardening(yield_stress=0.001, tangent_modulus=0.1, plastic_modulus=0.1), "m.strength.tangent_modulus"),
    (LinearHardening(yield_stress=0.001, plastic_modulus=-1.0), "m.strength.plastic_modulus"),
    (PowerLawHardening(yield_stress=0.001, B=0.01, n=0.0), "m.strength.n"),
])
def test_bad_hardening_names_the_field(model, field):
    with pytest.raises(SceneError) as err:
        elastic_solid(2.0, E=1.0, nu=0.3, strength=model, where="m")
    assert str(err.value).startswith(field + ":"), str(err.value)
    # without elastic_solid the moduli are missing and named
    bare = Solid(LinearEOS(2.0, 1.0), LinearHardening(yield_stress=0.001, tangent_modulus=0.1))
    with pytest.raises(SceneError, match=r"^x\.strength\.shear_modulus:"):
        bare.validate("x")
    bare.strength.shear_modulus = 0.4
    with pytest.raises(SceneError, match=r"^x\.strength\.young_modulus:"):
        bare.validate("x")
    with pytest.raises(SceneError, match=r"^x\.eos\.bulk_modulus:"):
        Solid(LinearEOS(2.0, -1.0)).validate("x")


# ---------------------------------------------------------------------------------------- curves
@pytest.mark.parametrize("dt", [0.05, 1.0])
def test_linear_hardening_follows_the_exact_uniaxial_strain_curve(dt):
    """Compression at a constant rate, 1.5% in 30 (dt 0.05) or 2 (dt 1) steps per 0.1%: the von
    Mises stress is on the closed-form curve to round-off at every step, before and past yield;
    the equivalent plastic strain is ``e - q/(3G)``, the pressure ``K eta``."""
    solid = hardening_solid()
    k, g = elastic_moduli(E=E_TEST, nu=NU_TEST)
    h = solid.strength.hardening_modulus
    rate = -1.0e-3 / (20.0 * dt) if dt < 0.5 else -0.5e-3
    particle = Particle(solid, dt)
    lg = np.diag([rate, 0.0, 0.0])
    n_steps = int(round(0.015 / abs(rate * dt)))
    yielded = 0
    for i in range(1, n_steps + 1):
        p = particle.step(lg)
        strain = rate * dt * i  # log strain along x
        e_eq = 2.0 / 3.0 * abs(strain)
        q_exact = 3.0 * g * e_eq if 3.0 * g * e_eq <= Y0_TEST else 3.0 * g * (Y0_TEST + h * e_eq) / (3.0 * g + h)
        q = von_mises(particle.dev)
        assert q == pytest.approx(q_exact, rel=1e-10), (i, q, q_exact)
        assert particle.eps_p == pytest.approx(max(e_eq - q_exact / (3.0 * g), 0.0), rel=1e-9, abs=1e-15)
        assert p == pytest.approx(k * (1.0 - np.exp(strain)), rel=1e-12)
        yielded += q_exact > Y0_TEST
    assert yielded > n_steps // 2  # most of the path is plastic
    assert q > 2.0 * Y0_TEST  # and the hardening is large there


def test_linear_hardening_follows_the_engineers_uniaxial_stress_curve():
    """Tension with zero lateral stress: the axial stress follows ``E eps`` and then
    ``Y0 + E_t (eps - Y0/E)`` (to 0.3%: the closed form is the small-strain one, and the
    kernels integrate log strains with ``p = K (1 - rho0/rho)``, an O(strain) difference); the
    plastic strain is ``eps - sigma/E`` past yield."""
    solid = hardening_solid()
    dt, rate = 1.0, 5.0e-5
    particle = Particle(solid, dt)
    strains, stresses, plastic = [], [], []
    for i in range(1, 201):  # to 1% strain, three times the yield strain
        def lateral_stress(lat):
            dev, _, _, _, p = particle.trial(np.diag([rate, lat, lat]))
            return dev[1, 1] - p

        a, b = -0.3 * rate, -0.5 * rate  # secant on the lateral rate
        fa, fb = lateral_stress(a), lateral_stress(b)
        for _ in range(30):
            if fb == fa or abs(fb) < 1e-16:
                break
            a, b, fa = b, b - fb * (b - a) / (fb - fa), fb
            fb = lateral_stress(b)
        assert abs(fb) < 1e-12
        p = particle.step(np.diag([rate, b, b]))
        strains.append(rate * dt * i)
        stresses.append(particle.dev[0, 0] - p)
        plastic.append(particle.eps_p)
    strains, stresses = np.array(strains), np.array(stresses)
    exact = solid.strength.uniaxial_stress(strains)
    np.testing.assert_allclose(stresses, exact, rtol=3e-3)
    past = strains > 2.0 * Y0_TEST / E_TEST
    np.testing.assert_allclose(np.array(plastic)[past], (strains - exact / E_TEST)[past], rtol=1e-2)
    # the slope past yield is E_t, not H (= 4/3 E_t here) nor 0
    slope = np.polyfit(strains[past], stresses[past], 1)[0]
    assert slope == pytest.approx(ET_TEST, rel=5e-3)


def test_power_law_hardening_runs_on_the_johnson_cook_kernel():
    """Y0 + B eps^n, no thermal constants: after a large plastic shear the von Mises stress is
    the flow stress at the plastic strain of the step before (explicit return)."""
    strength = PowerLawHardening(shear_modulus=0.4, yield_stress=0.002, B=0.005, n=0.5)
    solid = Solid(LinearEOS(2.0, 1.0), strength)
    solid.validate("m")
    particle = Particle(solid, 1.0)
    lg = np.zeros((3, 3))
    lg[0, 1] = 1.0e-3  # simple shear
    for _ in range(200):
        before = particle.eps_p
        particle.step(lg)
    assert particle.eps_p > 0.05
    assert von_mises(particle.dev) == pytest.approx(strength.flow_stress(before), rel=1e-10)
