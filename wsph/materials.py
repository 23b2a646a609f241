"""Solid materials as data: an equation of state plus an optional strength model.

Units (as everywhere in wsph): cm, g, us, so stress and moduli are in Mbar
(1 Mbar = 100 GPa = 1e5 MPa), density g/cc, speed cm/us (1 cm/us = 10 km/s), specific
energy Mbar cc/g (1 Mbar cc/g = 1e8 J/kg), specific heat Mbar cc/(g K)
(1 J/(kg K) = 1e-8 Mbar cc/(g K)), strain rate 1/us (1/s = 1e-6 /us).

Every class validates itself on ``validate(where)`` (called by :class:`wsph.scene.Body`),
raising :class:`wsph.scene.SceneError` whose message starts with the dotted field name,
e.g. ``bodies[0].material.strength.shear_modulus: must be > 0 and finite (got -1)``.

The numpy methods here (``pressure``, ``sound_speed``, ``flow_stress``, ...) are the
reference formulas the Warp kernels implement; tests compare the two.

* :class:`MieGruneisen`: linear ``Us = c0 + s up`` Hugoniot as the reference curve,
  ``eta = 1 - rho0/rho``, ``p_H = rho0 c0^2 eta / (1 - s eta)^2`` in compression and
  ``rho0 c0^2 eta`` in tension, ``p = p_H (1 - Gamma0 eta / 2) + Gamma0 rho0 e``
  (so ``Gamma rho = Gamma0 rho0``), docs/method.md section 4.
* :class:`ElasticPerfectlyPlastic`: constant shear modulus, von Mises yield stress ``Y``.
* :class:`JohnsonCook`: ``Y = (A + B eps_p^n)(1 + C ln(max(rate/rate0, 1)))(1 - T*^m)``
  with ``T* = (T - T_room)/(T_melt - T_room)`` clamped to [0, 1]; the temperature rises
  from plastic work only, ``T = T_room + beta W_p / c_v`` with the Taylor-Quinney
  fraction ``beta = 0.9`` (Taylor & Quinney 1934: about 90% of plastic work becomes heat).
  The rate is the equivalent total deviatoric strain rate ``sqrt(2/3 D':D')`` (explicit:
  no iteration on the plastic rate), floored at ``rate0`` so the rate factor is >= 1.
* :class:`LinearHardening`: von Mises plasticity with linear isotropic hardening,
  ``Y = Y0 + H eps_p``; the plastic modulus ``H = E E_t / (E - E_t)`` follows from the
  tangent modulus ``E_t`` (slope of the uniaxial stress-strain curve past yield) and Young's
  modulus ``E``, since past yield ``d(eps) = d(sigma)/E + d(eps_p)``, so
  ``1/E_t = 1/E + 1/H``. No rate or thermal terms.
* :class:`PowerLawHardening`: ``Y = Y0 + B eps_p^n``, no rate or thermal terms.
* :class:`LinearEOS`: the linear bulk response ``p = K eta``, ``eta = 1 - rho0/rho`` (the
  Mie-Grueneisen form with ``s = 0``, ``Gamma0 = 0``, which is how the kernels run it).
* :func:`elastic_moduli`: ``(K, G)`` from ``E`` and ``nu`` (``K = E / (3 (1 - 2 nu))``,
  ``G = E / (2 (1 + nu))``) or from ``K`` and ``G``; :func:`elastic_solid` builds a
  :class:`Solid` from those constants (linear bulk EOS plus a strength model).
* :class:`Solid`: ``eos`` + ``strength`` (``None``: a strengthless, fluid-like solid).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .scene import SceneError, _positive

#: Fraction of plastic work that becomes heat (Taylor & Quinney, Proc. R. Soc. A 143, 1934).
TAYLOR_QUINNEY = 0.9

MPA = 1.0e-5  #: 1 MPa in Mbar
GPA = 1.0e-2  #: 1 GPa in Mbar
J_PER_KG_K = 1.0e-8  #: 1 J/(kg K) in Mbar cc/(g K)
PER_SECOND = 1.0e-6  #: 1/s in 1/us


# ---------------------------------------------------------------------------------------- EOS
@dataclass
class MieGruneisen:
    """Mie-Grueneisen EOS on a linear Us-up Hugoniot, with a linear tension branch.

    Attributes:
        rho0: reference density [g/cc].
        c0: bulk sound speed at the reference state [cm/us] (intercept of Us-up).
        s: slope of the Us-up line (dimensionless), 0 <= s.
        gamma0: Grueneisen coefficient at the reference state (dimensionless).
    """

    rho0: float
    c0: float
    s: float
    gamma0: float
    name: str = "Mie-Grueneisen"

    #: The compression term diverges at eta = 1/s; kernels and formulas clamp eta here (x 1/s).
    ETA_LIMIT = 0.95

    def validate(self, where: str):
        _positive(self.rho0, f"{where}.rho0")
        _positive(self.c0, f"{where}.c0")
        _positive(self.s, f"{where}.s", allow_zero=True)
        _positive(self.gamma0, f"{where}.gamma0", allow_zero=True)

    @property
    def bulk_modulus(self) -> float:
        """``K = rho0 c0^2`` [Mbar] at the reference state."""
        return self.rho0 * self.c0 ** 2

    def eta(self, rho):
        eta = 1.0 - self.rho0 / np.asarray(rho, dtype=np.float64)
        if self.s > 0:
            eta = np.minimum(eta, self.ETA_LIMIT / self.s)
        return eta

    def hugoniot_pressure(self, rho):
        """Reference-curve pressure ``p_H(rho)`` [Mbar] (tension branch linear in eta)."""
        eta = self.eta(rho)
        k = self.bulk_modulus
        return np.where(eta > 0, k * eta / (1.0 - self.s * eta) ** 2, k * eta)

    def hugoniot_energy(self, rho):
        """Specific energy on the Hugoniot from the reference state [Mbar cc/g]:
        ``e_H = p_H (1/rho0 - 1/rho) / 2 = p_H eta / (2 rho0)`` (Rankine-Hugoniot, p0 = e0 = 0)."""
        return self.hugoniot_pressure(rho) * self.eta(rho) / (2.0 * self.rho0)

    def pressure(self, rho, e):
        """``p(rho, e)`` [Mbar]."""
        eta = self.eta(rho)
        return self.hugoniot_pressure(rho) * (1.0 - 0.5 * self.gamma0 * eta) + self.gamma0 * self.rho0 * np.asarray(e)

    def sound_speed_squared(self, rho, e):
        """``c^2 = dp/drho|_e + p/rho^2 dp/de|_rho`` [cm^2/us^2] (not floored)."""
        rho = np.asarray(rho, dtype=np.float64)
        eta = self.eta(rho)
        k, s, g = self.bulk_modulus, self.s, self.gamma0
        ph = self.hugoniot_pressure(rho)
        dph = np.where(eta > 0, k * (1.0 + s * eta) / (1.0 - s * eta) ** 3, k)
        da = dph * (1.0 - 0.5 * g * eta) - 0.5 * g * ph
        p = self.pressure(rho, e)
        return (self.rho0 / rho ** 2) * da + p * g * self.rho0 / rho ** 2


@dataclass
class LinearEOS:
    """Linear bulk response ``p = K eta`` with ``eta = 1 - rho0/rho``, in compression and tension.

    The energy does not enter the pressure (``Gamma0 = 0``). It is the Mie-Grueneisen model
    with ``s = 0`` and ``Gamma0 = 0`` and runs on the Mie-Grueneisen kernels with those
    parameters (``c0 = sqrt(K/rho0)``); this class exists so that a solid given by its elastic
    constants needs no Hugoniot.

    Attributes:
        rho0: reference density [g/cc].
        bulk_modulus: K [Mbar].
    """

    rho0: float
    bulk_modulus: float
    name: str = "linear bulk"

    ETA_LIMIT = MieGruneisen.ETA_LIMIT

    def validate(self, where: str):
        _positive(self.rho0, f"{where}.rho0")
        _positive(self.bulk_modulus, f"{where}.bulk_modulus")

    # the Mie-Grueneisen parameters the kernels take
    @property
    def c0(self) -> float:
        """Bulk sound speed ``sqrt(K/rho0)`` [cm/us]."""
        return math.sqrt(self.bulk_modulus / self.rho0)

    s = 0.0
    gamma0 = 0.0

    def as_mie_gruneisen(self) -> MieGruneisen:
        """The same model as a :class:`MieGruneisen` (``s = 0``, ``Gamma0 = 0``)."""
        return MieGruneisen(rho0=self.rho0, c0=self.c0, s=0.0, gamma0=0.0, name=self.name)

    def eta(self, rho):
        return 1.0 - self.rho0 / np.asarray(rho, dtype=np.float64)

    def hugoniot_pressure(self, rho):
        return self.bulk_modulus * self.eta(rho)

    def hugoniot_energy(self, rho):
        return self.hugoniot_pressure(rho) * self.eta(rho) / (2.0 * self.rho0)

    def pressure(self, rho, e=0.0):
        """``p = K eta`` [Mbar] (independent of e)."""
        return self.hugoniot_pressure(rho) + 0.0 * np.asarray(e, dtype=np.float64)

    def sound_speed_squared(self, rho, e=0.0):
        """``c^2 = dp/drho = K rho0 / rho^2`` [cm^2/us^2]."""
        rho = np.asarray(rho, dtype=np.float64)
        return self.bulk_modulus * self.rho0 / rho ** 2 + 0.0 * np.asarray(e, dtype=np.float64)


def elastic_moduli(E=None, nu=None, K=None, G=None, where: str = "material") -> tuple[float, float]:
    """``(K, G)`` [Mbar] from Young's modulus ``E`` [Mbar] and Poisson's ratio ``nu``, or from ``K``, ``G``.

    Isotropic linear elasticity: ``K = E / (3 (1 - 2 nu))``, ``G = E / (2 (1 + nu))``; ``nu``
    must lie in (-1, 0.5) so both are positive. Give exactly one pair; errors name the field
    (``where.E``, ``where.nu``, ...).
    """
    young = E is not None or nu is not None
    bulk = K is not None or G is not None
    if young and bulk:
        raise SceneError(f"{where}.E", "give either E and nu or K and G, not both")
    if young:
        if E is None:
            raise SceneError(f"{where}.E", "must be given with nu")
        if nu is None:
            raise SceneError(f"{where}.nu", "must be given with E")
        e = _positive(E, f"{where}.E")
        try:
            poisson = float(nu)
        except (TypeError, ValueError):
            raise SceneError(f"{where}.nu", f"must be a number (got {nu!r})") from None
        if not (math.isfinite(poisson) and -1.0 < poisson < 0.5):
            raise SceneError(f"{where}.nu", f"must lie in (-1, 0.5) (got {nu!r})")
        return e / (3.0 * (1.0 - 2.0 * poisson)), e / (2.0 * (1.0 + poisson))
    if K is None:
        raise SceneError(f"{where}.K", "must be given (with G), or give E and nu")
    if G is None:
        raise SceneError(f"{where}.G", "must be given with K")
    return _positive(K, f"{where}.K"), _positive(G, f"{where}.G")


# ---------------------------------------------------------------------------------------- strength
@dataclass
class ElasticPerfectlyPlastic:
    """Hypoelastic deviatoric response (Jaumann rate) with von Mises perfect plasticity.

    Attributes:
        shear_modulus: G [Mbar].
        yield_stress: Y [Mbar], the von Mises limit ``sqrt(3/2 S:S) <= Y``.
    """

    shear_modulus: float
    yield_stress: float
    name: str = "elastic-perfectly plastic"

    def validate(self, where: str):
        _positive(self.shear_modulus, f"{where}.shear_modulus")
        _positive(self.yield_stress, f"{where}.yield_stress")

    def flow_stress(self, plastic_strain=0.0, strain_rate=0.0, temperature=None):
        """Y [Mbar], whatever the state."""
        return np.full(np.broadcast(np.asarray(plastic_strain), np.asarray(strain_rate)).shape, float(self.yield_stress))


@dataclass
class JohnsonCook:
    """Johnson-Cook flow stress with Jaumann-rate elasticity and radial return.

    Attributes:
        shear_modulus: G [Mbar].
        A: yield stress at zero plastic strain [Mbar].
        B: strain-hardening coefficient [Mbar].
        n: strain-hardening exponent.
        C: strain-rate coefficient.
        m: thermal-softening exponent.
        T_room: room (reference) temperature [K].
        T_melt: melting temperature [K], > T_room.
        specific_heat: c_v [Mbar cc/(g K)] (1 J/(kg K) = 1e-8 Mbar cc/(g K)).
        eps_dot_ref: reference strain rate [1/us] (1/s = 1e-6 /us).
        taylor_quinney: fraction of plastic work that heats (0.9).
    """

    shear_modulus: float
    A: float
    B: float
    n: float
    C: float
    m: float
    T_room: float
    T_melt: float
    specific_heat: float
    eps_dot_ref: float = PER_SECOND
    taylor_quinney: float = TAYLOR_QUINNEY
    name: str = "Johnson-Cook"

    def validate(self, where: str):
        _positive(self.shear_modulus, f"{where}.shear_modulus")
        _positive(self.A, f"{where}.A")
        _positive(self.B, f"{where}.B", allow_zero=True)
        _positive(self.n, f"{where}.n")
        _positive(self.C, f"{where}.C", allow_zero=True)
        _positive(self.m, f"{where}.m")
        _positive(self.T_room, f"{where}.T_room")
        if _positive(self.T_melt, f"{where}.T_melt") <= float(self.T_room):
            raise SceneError(f"{where}.T_melt", f"must be > T_room = {self.T_room} K (got {self.T_melt})")
        _positive(self.specific_heat, f"{where}.specific_heat")
        _positive(self.eps_dot_ref, f"{where}.eps_dot_ref")
        if not 0.0 <= _positive(self.taylor_quinney, f"{where}.taylor_quinney", allow_zero=True) <= 1.0:
            raise SceneError(f"{where}.taylor_quinney", f"must be in [0, 1] (got {self.taylor_quinney})")

    def temperature(self, plastic_work):
        """T [K] from the specific plastic work W_p [Mbar cc/g]."""
        return self.T_room + self.taylor_quinney * np.asarray(plastic_work) / self.specific_heat

    def flow_stress(self, plastic_strain, strain_rate, temperature):
        """Y [Mbar] at equivalent plastic strain, equivalent strain rate [1/us], T [K]."""
        eps = np.maximum(np.asarray(plastic_strain, dtype=np.float64), 0.0)
        rate = np.maximum(np.asarray(strain_rate, dtype=np.float64) / self.eps_dot_ref, 1.0)
        t_star = np.clip((np.asarray(temperature) - self.T_room) / (self.T_melt - self.T_room), 0.0, 1.0)
        return (self.A + self.B * eps ** self.n) * (1.0 + self.C * np.log(rate)) * (1.0 - t_star ** self.m)


@dataclass
class LinearHardening:
    """von Mises plasticity with linear isotropic hardening: ``Y = Y0 + H eps_p``.

    ``H`` is the plastic modulus (slope of the flow stress against the equivalent plastic
    strain). Engineers usually quote the tangent modulus ``E_t`` instead, the slope of the
    uniaxial stress-strain curve past yield; since the total strain is elastic plus plastic,
    ``1/E_t = 1/E + 1/H``, i.e. ``H = E E_t / (E - E_t)`` (needs Young's modulus E and
    ``0 <= E_t < E``). Give ``tangent_modulus`` (with ``young_modulus``) or ``plastic_modulus``.
    The uniaxial curve is then ``sigma = E eps`` up to ``Y0`` and ``Y0 + E_t (eps - Y0/E)``
    beyond. The kernel's radial return is the exact (consistent) one for this model:
    ``d eps_p = (q* - Y(eps_p)) / (3 G + H)``.

    Attributes:
        yield_stress: Y0 [Mbar].
        tangent_modulus: E_t [Mbar] (or None when ``plastic_modulus`` is given).
        plastic_modulus: H [Mbar] (or None when ``tangent_modulus`` is given).
        shear_modulus: G [Mbar] (:func:`elastic_solid` fills it in from E and nu).
        young_modulus: E [Mbar], needed with ``tangent_modulus`` (:func:`elastic_solid` fills it in).
    """

    yield_stress: float
    tangent_modulus: float | None = None
    plastic_modulus: float | None = None
    shear_modulus: float | None = None
    young_modulus: float | None = None
    name: str = "linear hardening"

    def validate(self, where: str):
        if self.shear_modulus is None:
            raise SceneError(f"{where}.shear_modulus", "must be set (or build the solid with elastic_solid(E=, nu=))")
        _positive(self.shear_modulus, f"{where}.shear_modulus")
        _positive(self.yield_stress, f"{where}.yield_stress")
        if (self.tangent_modulus is None) == (self.plastic_modulus is None):
            raise SceneError(f"{where}.tangent_modulus", "give exactly one of tangent_modulus and plastic_modulus")
        if self.plastic_modulus is not None:
            _positive(self.plastic_modulus, f"{where}.plastic_modulus", allow_zero=True)
            return
        et = _positive(self.tangent_modulus, f"{where}.tangent_modulus", allow_zero=True)
        if self.young_modulus is None:
            raise SceneError(f"{where}.young_modulus", "must be set to turn tangent_modulus into the plastic modulus "
                                                      "(or build the solid with elastic_solid(E=, nu=))")
        e = _positive(self.young_modulus, f"{where}.young_modulus")
        if et >= e:
            raise SceneError(f"{where}.tangent_modulus", f"must be < young_modulus = {e} Mbar (got {self.tangent_modulus})")

    @property
    def hardening_modulus(self) -> float:
        """The plastic modulus H [Mbar]: ``plastic_modulus``, or ``E E_t / (E - E_t)``."""
        if self.plastic_modulus is not None:
            return float(self.plastic_modulus)
        e, et = float(self.young_modulus), float(self.tangent_modulus)
        return e * et / (e - et)

    def flow_stress(self, plastic_strain=0.0, strain_rate=0.0, temperature=None):
        """``Y0 + H eps_p`` [Mbar]."""
        eps = np.maximum(np.asarray(plastic_strain, dtype=np.float64), 0.0)
        return self.yield_stress + self.hardening_modulus * eps + 0.0 * np.asarray(strain_rate, dtype=np.float64)

    def uniaxial_stress(self, strain, young_modulus=None):
        """The monotonic uniaxial-stress curve ``sigma(eps)`` [Mbar] of this model (tension positive)."""
        e = float(self.young_modulus if young_modulus is None else young_modulus)
        eps = np.asarray(strain, dtype=np.float64)
        eps_yield = self.yield_stress / e
        tangent = e * self.hardening_modulus / (e + self.hardening_modulus)
        mag = np.where(np.abs(eps) <= eps_yield, e * np.abs(eps), self.yield_stress + tangent * (np.abs(eps) - eps_yield))
        return np.sign(eps) * mag


@dataclass
class PowerLawHardening:
    """von Mises plasticity with power-law isotropic hardening: ``Y = Y0 + B eps_p^n``.

    Johnson-Cook without its rate and thermal factors (and without their constants). The
    radial return is explicit in the hardening (flow stress at the start of the step).

    Attributes:
        yield_stress: Y0 [Mbar].
        B: hardening coefficient [Mbar].
        n: hardening exponent, > 0.
        shear_modulus: G [Mbar] (:func:`elastic_solid` fills it in from the elastic constants).
    """

    yield_stress: float
    B: float
    n: float
    shear_modulus: float | None = None
    name: str = "power-law hardening"

    def validate(self, where: str):
        if self.shear_modulus is None:
            raise SceneError(f"{where}.shear_modulus", "must be set (or build the solid with elastic_solid(E=, nu=))")
        _positive(self.shear_modulus, f"{where}.shear_modulus")
        _positive(self.yield_stress, f"{where}.yield_stress")
        _positive(self.B, f"{where}.B", allow_zero=True)
        _positive(self.n, f"{where}.n")

    def flow_stress(self, plastic_strain=0.0, strain_rate=0.0, temperature=None):
        """``Y0 + B eps_p^n`` [Mbar]."""
        eps = np.maximum(np.asarray(plastic_strain, dtype=np.float64), 0.0)
        return self.yield_stress + self.B * eps ** self.n + 0.0 * np.asarray(strain_rate, dtype=np.float64)


#: The strength models a :class:`Solid` takes.
STRENGTH_MODELS = (ElasticPerfectlyPlastic, JohnsonCook, LinearHardening, PowerLawHardening)


# ---------------------------------------------------------------------------------------- solid
@dataclass
class Solid:
    """A solid material: an equation of state and a strength model (or ``None``).

    Attributes:
        eos: :class:`MieGruneisen` or :class:`LinearEOS`.
        strength: :class:`ElasticPerfectlyPlastic`, :class:`JohnsonCook`, :class:`LinearHardening`,
            :class:`PowerLawHardening` or ``None``.
        name: label.
        source: where the numbers come from (free text, for tables and reports).
    """

    eos: MieGruneisen | LinearEOS
    strength: ElasticPerfectlyPlastic | JohnsonCook | LinearHardening | PowerLawHardening | None = None
    name: str = "solid"
    source: str = ""

    def validate(self, where: str):
        if not isinstance(self.eos, (MieGruneisen, LinearEOS)):
            raise SceneError(f"{where}.eos", f"must be a MieGruneisen or LinearEOS (got {type(self.eos).__name__})")
        self.eos.validate(f"{where}.eos")
        if self.strength is not None:
            if not isinstance(self.strength, STRENGTH_MODELS):
                raise SceneError(f"{where}.strength", "must be ElasticPerfectlyPlastic, JohnsonCook, LinearHardening, "
                                                      f"PowerLawHardening or None (got {type(self.strength).__name__})")
            self.strength.validate(f"{where}.strength")

    @property
    def shear_modulus(self) -> float:
        return 0.0 if self.strength is None else float(self.strength.shear_modulus)

    def longitudinal_speed(self, rho=None) -> float:
        """``c_L = sqrt((K + 4G/3)/rho)`` [cm/us] at the reference state (1D-strain wave speed)."""
        rho = self.eos.rho0 if rho is None else rho
        return math.sqrt((self.eos.bulk_modulus + 4.0 * self.shear_modulus / 3.0) / rho)


def elastic_solid(rho0, *, E=None, nu=None, K=None, G=None, strength=None, name: str = "solid",
                  source: str = "", where: str = "material") -> Solid:
    """A :class:`Solid` from engineering constants: density, elastic constants, a strength model.

    The bulk response is linear (:class:`LinearEOS`, ``p = K eta``). Give ``E`` [Mbar] and
    ``nu``, or ``K`` and ``G`` [Mbar] (:func:`elastic_moduli`). ``strength`` (optional) gets
    its ``shear_modulus`` (and for :class:`LinearHardening` its ``young_modulus``) filled in
    from these constants when unset; a value already set must agree (within 1e-12).

    Example, the copper of the Taylor benchmark (1 GPa = 0.01 Mbar)::

        elastic_solid(8.93, E=1.17, nu=0.35, strength=LinearHardening(0.004, tangent_modulus=0.001))
    """
    bulk, shear = elastic_moduli(E=E, nu=nu, K=K, G=G, where=where)
    young = 9.0 * bulk * shear / (3.0 * bulk + shear)
    if strength is not None:
        for field, value in (("shear_modulus", shear), ("young_modulus", young)):
            if not hasattr(strength, field):
                continue
            old = getattr(strength, field)
            if old is None:
                setattr(strength, field, value)
            elif not (isinstance(old, (int, float)) and abs(float(old) - value) <= 1e-12 * value):
                raise SceneError(f"{where}.strength.{field}", f"is {old!r} but the elastic constants give {value!r}")
    solid = Solid(LinearEOS(rho0=rho0, bulk_modulus=bulk, name=name), strength, name=name, source=source)
    solid.validate(where)
    return solid


# ---------------------------------------------------------------------------------------- table
def _johnson_cook_metal(name: str, eos: dict, jc: dict, T_melt: float, specific_heat: float, source: str,
                        eos_name: str | None = None) -> Solid:
    """A Mie-Grueneisen metal with Johnson-Cook strength: ``eos`` the :class:`MieGruneisen`
    constants (named ``eos_name``, default ``name``), ``jc`` the shear modulus G [Mbar], A, B
    [MPa], n, C, m; room temperature 294 K, ``T_melt`` [K], ``specific_heat`` [J/(kg K)],
    reference strain rate 1/s."""
    strength = JohnsonCook(shear_modulus=jc["G"], A=jc["A"] * MPA, B=jc["B"] * MPA, n=jc["n"], C=jc["C"], m=jc["m"],
                           T_room=294.0, T_melt=T_melt, specific_heat=specific_heat * J_PER_KG_K,
                           eps_dot_ref=1.0 * PER_SECOND)
    return Solid(MieGruneisen(**eos, name=eos_name or name), strength, name=name, source=source)


def _armco_iron() -> Solid:
    return _johnson_cook_metal("Armco iron", dict(rho0=7.85, c0=0.4569, s=1.49, gamma0=2.17),
                               dict(G=0.80, A=175.0, B=380.0, n=0.32, C=0.060, m=0.55), T_melt=1811.0,
                               specific_heat=452.0,
                               source="JC: Johnson & Cook 1983 (7th Int. Symp. Ballistics), Table 1; "
                                      "EOS: see MATERIAL_SOURCES")


def _ofhc_copper() -> Solid:
    return _johnson_cook_metal("OFHC copper", dict(rho0=8.93, c0=0.394, s=1.489, gamma0=2.02),
                               dict(G=0.477, A=90.0, B=292.0, n=0.31, C=0.025, m=1.09), T_melt=1356.0,
                               specific_heat=383.0,
                               source="JC: Johnson & Cook 1983, Table 1; EOS and G: Steinberg 1996 "
                                      "(UCRL-MA-106439), Cu")


def _copper_taylor_benchmark() -> Solid:
    return elastic_solid(8.93, E=117.0 * GPA, nu=0.35,
                         strength=LinearHardening(yield_stress=0.4 * GPA, tangent_modulus=0.1 * GPA),
                         name="copper (Taylor benchmark)",
                         source="Kamoulakos 1990 copper-bar impact benchmark: see MATERIAL_SOURCES")


def _aluminium_2024() -> Solid:
    return _johnson_cook_metal("2024-T351 aluminium", dict(rho0=2.785, c0=0.5328, s=1.338, gamma0=2.0),
                               dict(G=0.286, A=265.0, B=426.0, n=0.34, C=0.015, m=1.0), T_melt=775.0,
                               specific_heat=875.0, eos_name="2024 aluminium",
                               source="JC: Johnson & Cook 1983, Table 1 (2024-T351); EOS and G: Steinberg 1996, "
                                      "2024 Al")


#: Ready-made materials (call ``MATERIALS[name]()`` for a fresh, independent copy).
MATERIALS = {"armco_iron": _armco_iron, "ofhc_copper": _ofhc_copper, "aluminium_2024": _aluminium_2024,
             "copper_taylor_benchmark": _copper_taylor_benchmark}

#: Where each number of :data:`MATERIALS` comes from.
MATERIAL_SOURCES = {
    "armco_iron": {
        "johnson_cook": "G. R. Johnson and W. H. Cook (1983), 'A constitutive model and data for metals subjected to "
                        "large strains, high strain rates and high temperatures', Proc. 7th Int. Symp. on Ballistics, "
                        "The Hague, Table 1 (Armco iron): A 175 MPa, B 380 MPa, n 0.32, C 0.060, m 0.55, "
                        "T_melt 1811 K, c_p 452 J/(kg K); reference rate 1/s.",
        "mie_gruneisen": "rho0 7.85 g/cc, c0 4.569 km/s, s 1.49, Gamma0 2.17: the alpha-iron values commonly used "
                         "for Armco iron in Taylor-impact studies (docs/method.md section 9: c0 about 0.46 cm/us, s about 1.49, "
                         "Gamma0 1.7-2.2); not checked here against a primary table (Steinberg 1996 or "
                         "Marsh 1980 LASL Shock Hugoniot Data, whose Armco fits are phase-dependent).",
        "shear_modulus": "0.80 Mbar (docs/method.md section 9; Steinberg 1996 lists about 0.82 Mbar for iron).",
    },
    "ofhc_copper": {
        "johnson_cook": "Johnson & Cook (1983), Table 1 (OFHC copper): A 90 MPa, B 292 MPa, n 0.31, C 0.025, "
                        "m 1.09, T_melt 1356 K, c_p 383 J/(kg K).",
        "mie_gruneisen": "D. J. Steinberg (1996), 'Equation of state and strength properties of selected materials', "
                         "LLNL UCRL-MA-106439, copper: rho0 8.93 g/cc, c0 3.94 km/s, S1 1.489, Gamma0 2.02.",
        "shear_modulus": "Steinberg (1996), copper: G0 0.477 Mbar.",
    },
    "aluminium_2024": {
        "johnson_cook": "Johnson & Cook (1983), Table 1 (2024-T351 aluminium): A 265 MPa, B 426 MPa, n 0.34, "
                        "C 0.015, m 1.00, T_melt 775 K, c_p 875 J/(kg K).",
        "mie_gruneisen": "Steinberg (1996), 2024 aluminium: rho0 2.785 g/cc, c0 5.328 km/s, S1 1.338, Gamma0 2.0.",
        "shear_modulus": "Steinberg (1996), 2024 aluminium: G0 0.286 Mbar.",
    },
    "copper_taylor_benchmark": {
        "elastic": "The copper of the copper-bar impact benchmark (A. Kamoulakos, 'A simple benchmark for impact', "
                   "NAFEMS Benchmark, 1990; widely recomputed with finite elements and meshfree methods): "
                   "rho0 8.93 g/cc, E 117 GPa, nu 0.35 (K 130 GPa, G 43.3 GPa), linear bulk response.",
        "linear_hardening": "Y0 0.4 GPa, tangent modulus E_t 0.1 GPa (plastic modulus H = E E_t/(E - E_t) "
                            "= 0.1001 GPa); no rate or temperature dependence.",
    },
}
