"""What a user describes: bodies, materials, geometry, boundary conditions, controls.

Everything is validated on construction; a bad value raises :class:`SceneError`, whose
message starts with the dotted name of the offending field (``bodies[0].density``), so the
user knows what to fix. Units: cm, g, us (velocity cm/us, stress Mbar, energy Mbar cc/g).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from .conditions import Contact, FixedVelocity, FreeSurface, ReflectingPlane, RigidWall, SymmetryAxis  # noqa: F401
from .lattice import Lattice
from .materials import IdealGas  # noqa: F401  (re-exported: `from wsph.scene import IdealGas`)
from .validation import SceneError, _positive

GEOMETRIES = {
    # name: (dimension, number of hoop directions)
    "planar": (None, 0),
    "cylindrical": (1, 1),
    "spherical": (1, 2),
    "rz": (2, 1),
}


# ---------------------------------------------------------------------------------------- bodies
@dataclass
class Body:
    """One body: a lattice of particles with a material and an initial state.

    Attributes:
        name: label used in outputs.
        lattice: particle positions and volumes (:mod:`wsph.lattice`).
        material: equation of state / material model, a registered material of
            :mod:`wsph.materials`: :class:`IdealGas`, :class:`wsph.materials.StiffenedGas`, or a
            :class:`wsph.materials.Solid` (Mie-Grueneisen EOS plus an optional strength model).
        density: initial density [g/cc], scalar or (Ns,) per stress particle. With (Ns,) each
            motion particle gets the mass of its cell from the densities of the stress
            particles at its corners (:meth:`wsph.lattice.Lattice.motion_masses`); the lattice
            must come from a :mod:`wsph.lattice` builder (it records the corners).
        energy: initial specific internal energy [Mbar cc/g], scalar or (Ns,).
        velocity: initial velocity [cm/us] of motion particles: (3,), (Nm, 3), or a callable
            mapping (Nm, 3) positions to (Nm, 3) velocities.
    """

    name: str
    lattice: Lattice
    material: object  # a registered material (wsph.materials): IdealGas, StiffenedGas, Solid, ...
    density: float | np.ndarray = 1.0
    energy: float | np.ndarray = 0.0
    velocity: Sequence[float] | np.ndarray | Callable = (0.0, 0.0, 0.0)

    def stress_field(self, value, name: str, where: str, allow_zero: bool) -> np.ndarray:
        arr = np.broadcast_to(np.asarray(value, dtype=np.float64), (self.lattice.n_stress,)).copy()
        bad = ~np.isfinite(arr) | (arr < 0) | ((arr == 0) & (not allow_zero))
        if bad.any():
            i = int(np.argmax(bad))
            raise SceneError(f"{where}.{name}", f"must be {'>= 0' if allow_zero else '> 0'} and finite "
                                                f"(stress particle {i} has {arr[i]!r})")
        return arr

    def initial_velocity(self, where: str) -> np.ndarray:
        x = self.lattice.motion_positions
        v = self.velocity(x) if callable(self.velocity) else self.velocity
        v = np.asarray(v, dtype=np.float64)
        try:
            v = np.broadcast_to(v, x.shape).copy()
        except ValueError:
            raise SceneError(f"{where}.velocity", f"shape {v.shape} does not fit {x.shape[0]} motion particles") from None
        if not np.isfinite(v).all():
            raise SceneError(f"{where}.velocity", "must be finite")
        return v

    def validate(self, where: str):
        if not isinstance(self.lattice, Lattice):
            raise SceneError(f"{where}.lattice", f"must be a wsph.lattice.Lattice (got {type(self.lattice).__name__})")
        lat = self.lattice
        _positive(lat.spacing, f"{where}.lattice.spacing")
        if lat.n_stress < 2 or lat.n_motion < 1:
            raise SceneError(f"{where}.lattice", "needs at least 2 stress and 1 motion particle")
        for name, arr in (("motion_positions", lat.motion_positions), ("stress_positions", lat.stress_positions)):
            if arr.ndim != 2 or arr.shape[1] != 3 or not np.isfinite(arr).all():
                raise SceneError(f"{where}.lattice.{name}", "must be a finite (N, 3) array")
        for name, arr in (("motion_volume", lat.motion_volume), ("stress_volume", lat.stress_volume)):
            if (np.asarray(arr) <= 0).any():
                raise SceneError(f"{where}.lattice.{name}", "volumes must be > 0")
        if not callable(getattr(self.material, "validate", None)):
            from .materials import registered

            names = " or ".join(c.__name__ for c in registered("material"))
            raise SceneError(f"{where}.material", f"must be a material of wsph.materials: {names} "
                                                  f"(got {type(self.material).__name__})")
        self.material.validate(f"{where}.material")
        rho = self.stress_field(self.density, "density", where, allow_zero=False)
        if not np.all(rho == rho[0]) and (lat.motion_corners is None or lat.motion_corner_volume is None):
            raise SceneError(f"{where}.density", "a per-particle density needs a lattice that says which stress "
                                                 "particles bound each motion cell (Lattice.motion_corners), to give "
                                                 "the motion particles their cells' masses; build the lattice with "
                                                 "wsph.lattice (line_lattice, graded_line_lattice, "
                                                 "equal_mass_line_lattice, line_lattice_from_nodes, grid_lattice) "
                                                 "or give a scalar density")
        if lat.motion_corners is not None:
            corners = np.asarray(lat.motion_corners)
            if (corners.shape[0] != lat.n_motion or corners.min() < 0 or corners.max() >= lat.n_stress
                    or np.shape(lat.motion_corner_volume) != corners.shape
                    or not (np.asarray(lat.motion_corner_volume) >= 0).all()):
                raise SceneError(f"{where}.lattice.motion_corners", "must be (Nm, K) stress indices with (Nm, K) "
                                                                    "volumes >= 0")
        self.stress_field(self.energy, "energy", where, allow_zero=True)
        self.initial_velocity(where)
        _check_overlap(lat.stress_positions, lat.spacing, f"{where}.lattice.stress_positions")
        _check_overlap(lat.motion_positions, lat.spacing, f"{where}.lattice.motion_positions")


def _check_overlap(points: np.ndarray, spacing: float, name: str, fraction: float = 1.0e-3):
    """Reject particles closer than ``fraction * spacing`` (coincident or overlapping)."""
    tol = fraction * spacing
    for shift in (0.0, 0.5):
        keys = np.floor(points / tol + shift).astype(np.int64)
        _, inverse, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
        if (counts > 1).any():
            dup = np.flatnonzero(counts[inverse.ravel()] > 1)[:2]
            raise SceneError(name, f"particles {dup[0]} and {dup[1]} overlap (closer than {fraction:g} spacing "
                                   f"at {points[dup[0]].tolist()})")


@dataclass
class ScalarViscosity:
    """1D von Neumann-Richtmyer viscosity, ``q = rho du (C1 c + C2 du)`` in compression.

    ``du = h |dv_r/dr|`` [cm/us], switched on by the radial compression only. The viscous
    stress is ``Q = -q diag(1, f, f)`` with ``f = hoop_factor`` on the hoop directions
    (see :mod:`wsph.kernels.viscosity`): ``1`` is the seed's isotropic ``Q = -q I``, ``0`` a
    radial-only stress, and the default ``-0.3`` (a small hoop tension) cancels most of the
    excess entropy a finite-width shock produces when it converges (spherical Noh,
    400 particles: post-shock density -7.1% with ``f = 1``, -2.3% with ``0``, -0.6% with
    ``-0.3``). Planar problems are unaffected. Below about ``-0.45`` the centre of a
    converging flow is compressed with almost no viscous heating and the run collapses,
    hence the allowed range ``[-0.4, 1]``.
    """

    c_linear: float = 1.0
    c_quadratic: float = 1.0
    hoop_factor: float = -0.3

    def validate(self, where: str):
        _positive(self.c_linear, f"{where}.c_linear", allow_zero=True)
        _positive(self.c_quadratic, f"{where}.c_quadratic", allow_zero=True)
        try:
            f = float(self.hoop_factor)
        except (TypeError, ValueError):
            raise SceneError(f"{where}.hoop_factor", f"must be a number (got {self.hoop_factor!r})") from None
        if not (-0.4 <= f <= 1.0):
            raise SceneError(f"{where}.hoop_factor", f"must lie in [-0.4, 1] (got {self.hoop_factor!r})")


@dataclass
class TensorViscosity:
    """Von Neumann-Richtmyer viscosity per principal direction of the deformation rate.

    ``D = R diag(eps_k) R^T`` (hoop rate included in RZ); for each ``eps_k < 0``:
    ``Q_kk = rho h eps_k (C1 c - C2 h eps_k)`` [Mbar], ``Q = R diag(Q_kk) R^T``.

    ``transverse_factor = f`` (a number in ``[-0.4, 1]``) selects the shock-normal form
    instead (:mod:`wsph.kernels.viscosity_tensor`): ``q`` from the most compressive principal
    rate acts along that direction ``n`` and ``f q`` along every other used direction,
    ``Q = -q (n n^T + f (P - n n^T))``: the multi-dimensional counterpart of
    :class:`ScalarViscosity` with ``hoop_factor = f``. ``None`` (default): the seed's
    per-direction form.
    """

    c_linear: float = 1.0
    c_quadratic: float = 0.75
    transverse_factor: float | None = None

    def validate(self, where: str):
        _positive(self.c_linear, f"{where}.c_linear", allow_zero=True)
        _positive(self.c_quadratic, f"{where}.c_quadratic", allow_zero=True)
        if self.transverse_factor is not None:
            try:
                f = float(self.transverse_factor)
            except (TypeError, ValueError):
                raise SceneError(f"{where}.transverse_factor",
                                 f"must be a number or None (got {self.transverse_factor!r})") from None
            if not (-0.4 <= f <= 1.0):
                raise SceneError(f"{where}.transverse_factor", f"must lie in [-0.4, 1] (got {self.transverse_factor!r})")


@dataclass
class SwitchedTensorViscosity:
    """Tensor viscosity with a compression switch (:mod:`wsph.kernels.viscosity_solid`).

    The tensor viscosity's principal stresses scaled by ``f = clamp(-tr D / sum_{eps_k<0}
    |eps_k|, 0, 1)``, the fraction of the compression that changes the volume (1 in a shock,
    0 in isochoric plastic flow). ``switch_linear`` / ``switch_quadratic`` choose the terms
    the switch acts on; with neither this is :class:`TensorViscosity`.
    """

    c_linear: float = 1.0
    c_quadratic: float = 0.75
    switch_linear: bool = True
    switch_quadratic: bool = True
    floor: float = 0.0
    surface_floor: float | None = None

    def validate(self, where: str):
        _positive(self.c_linear, f"{where}.c_linear", allow_zero=True)
        _positive(self.c_quadratic, f"{where}.c_quadratic", allow_zero=True)
        if not 0.0 <= _positive(self.floor, f"{where}.floor", allow_zero=True) <= 1.0:
            raise SceneError(f"{where}.floor", f"must be in [0, 1] (got {self.floor})")
        if self.surface_floor is not None and not 0.0 <= _positive(self.surface_floor, f"{where}.surface_floor",
                                                                   allow_zero=True) <= 1.0:
            raise SceneError(f"{where}.surface_floor", f"must be in [0, 1] (got {self.surface_floor})")


@dataclass
class HourglassControl:
    """Pairwise viscous force between neighbouring motion particles on the part of their
    relative velocity that the local linear field does not explain (so rigid motion and
    uniform strain are untouched). ``coefficient`` is the fraction of that velocity damped
    per acoustic crossing of one spacing; ``support_scale`` the pair search radius [spacings].
    The force's velocity scale is the sound speed plus the part of the unexplained velocity
    ``delta`` of a pair that is not the pair closing along its own line (its transverse part and
    its opening part); ``quadratic=True`` counts all of ``|delta|`` (the first form of this
    code). Across a shock ``delta`` is the velocity jump, which closes the pair: counting it
    makes the force a second shock viscosity whose heat raises the entropy of the shocked gas
    (RZ Noh at the seed set-up, mean density on z = 0 / axis / diagonal: 61.0 / 60.5 / 58.7
    with it, 62.2 / 61.8 / 59.7 without); counting only ``c`` leaves cold gas without control and
    lets a planar shock disorder the lattice. In solids ``|delta| << c`` and the forms agree.
    """

    coefficient: float = 0.1
    support_scale: float = 1.5
    quadratic: bool = False

    def validate(self, where: str):
        _positive(self.coefficient, f"{where}.coefficient", allow_zero=True)
        if _positive(self.support_scale, f"{where}.support_scale") < 1.0:
            raise SceneError(f"{where}.support_scale", f"must be >= 1 spacing (got {self.support_scale})")


# ---------------------------------------------------------------------------------------- scene
@dataclass
class Scene:
    """A complete problem description.

    Attributes:
        name: label for outputs.
        geometry: ``"planar"`` (1D, 2D or 3D), ``"cylindrical"`` / ``"spherical"`` (1D radial),
            ``"rz"`` (2D axisymmetric, x = r, y = z).
        bodies: list of :class:`Body`; all share the geometry's dimension. A 1D scene takes one
            body (1D bodies have no contact): a jump in density or energy is built into it.
        boundary_conditions: list of conditions (:class:`FixedVelocity`, ...).
        viscosity: artificial viscosity model or ``None`` (then no viscosity stage exists).
        hourglass: :class:`HourglassControl` or ``None`` (no hourglass stage).
        t_end: end time [us].
        cfl: Courant number of the time step.
        dt_growth: largest factor by which dt may grow from one step to the next.
        dt_max: upper bound on dt [us] (``inf``: none).
        fixed_dt: when set [us], every step takes exactly this dt (the CFL, growth and
            volume-change limits are ignored; the last step is still clamped to land on the
            end time). For stability studies; ``None`` (default): the adaptive step.
        acceleration_cfl: ``C_a`` of the acceleration limit ``dt <= C_a min_a sqrt(h_a / |a_a|)``
            over motion particles (``a_a`` from the last force evaluation, the initial state's on
            the first step); ``None`` (default): the scene's ``cfl``; 0 switches it off. Where
            a large force acts on a light particle before anything moves (a density jump of
            1000) the signal-speed limit alone would let it fly many spacings in one step.
        dt_collapse: a dt below this fraction of the first dt stops the run as a collapse.
        max_volume_change: largest relative volume change of a stress particle in one step.
        support_scale: neighbour search radius in units of the particle spacing.
        boundary_support_scale: the same for boundary stress particles (one more layer).
        support: ``"isotropic"`` (default): a stress particle's neighbours are the motion
            particles within ``support_scale h``; ``"stretch"``: also those within the
            deformed reference circle, the ellipse that follows the principal stretches of
            the particle's neighbourhood (:mod:`wsph.kernels.support`), so the neighbours
            along a stretched direction stay in the fit (large plastic flow); ``"metric"``:
            that support, and the MLS weight of each pair taken in the deformed metric
            (``w = 1/|Bhat^-1/2 d|^3``: the weight the pair had in the reference lattice).
        support_stretch_limit: with ``support="stretch"``, the longest semi-axis of the
            ellipse in units of ``support_scale h`` (>= 1).
        energy_floor: lower bound on specific internal energy [Mbar cc/g].
        sound_speed_floor: lower bound on sound speed [cm/us].
        domain: ``(lo, hi)`` corners [cm] of the neighbour-search box; a particle leaving it
            stops the run. Default: the bodies' bounding box grown by ``domain_margin``.
        domain_margin: fraction of the bounding-box size added on each side.
        density_update: ``"gradient"`` (default): ``rho^{n+1} = rho^n / det(I + dt L)`` with the
            stress particle's MLS velocity gradient (the one the energy equation and the force
            use); ``"stress_lattice"`` (ideal gases, compatible momentum; the default of the
            multi-dimensional gas scenes): the density follows the stress particles' own
            motion, ``det(I + dt L_s)`` with ``L_s`` an MLS gradient of their velocities over
            their stress neighbours. The energy update keeps the volume ratio of ``L`` and the
            pressure the force used, and the viscous stress is rescaled to that volume ratio,
            so the motion is that of ``"gradient"`` to round-off (tested) and only the density
            field (and ``p = (gamma - 1) rho e``; ``p V`` is unchanged) differs: behind
            multi-dimensional shocks it follows the particles' geometric density, where the
            gradient's density falls about 10% short.
        momentum: ``"compatible"`` (default): the force on motion particles is the exact
            adjoint of the stress particles' MLS velocity gradient, which conserves momentum
            and total energy, so shocks move at the right speed; ``"direct"``: the seed
            paper's eq. (1), an independent MLS stress divergence at motion particles
            (linear-exact, but not conservative where the particle spacing varies).
        method: the name of a method preset (:mod:`wsph.methods`: ``"default"``, ``"seed"``)
            or a :class:`wsph.methods.Method`. On construction a preset other than
            ``"default"`` sets every choice it names (overriding the fields above); it also
            picks the neighbour search of :class:`wsph.simulation.Simulation`.
        integration_correction: conjugate-gradient iterations per step of the
            integration-constraint correction of the compatible gradient (docs/exactness.md):
            a uniform stress at rest stays at rest on any particle arrangement (the discrete
            divergence theorem ``sum_s V_s G_sa = 0`` at every motion particle away from open
            surfaces), with the gradient still exact for linear fields, momentum and energy
            still conserved. The first step solves to convergence, later steps refine the
            previous solution. 0: off.
        energy_scheme: ``"centred"`` (default): ``e^{n+1} = e^n - (p^n + p^{n+1})/2 dV + ...`` with
            the half-step velocity's gradient, which loses energy in proportion to dt at shocks;
            ``"compatible"`` (compatible momentum only): the internal energy takes the stress work
            of each kick with the time-centred velocity ``(v^{n-1/2} + v^{n+1/2})/2``, exactly minus
            the work of the compatible force, so kinetic plus internal energy is conserved to
            round-off at any CFL (the energy is then carried at half steps, and with the
            gradient density so is the specific volume, with the same gradients; pressure and
            density use predicted whole-step values). Measurements of both: docs/exactness.md.
    """

    name: str
    geometry: str
    bodies: list[Body]
    t_end: float
    boundary_conditions: list = field(default_factory=list)
    viscosity: ScalarViscosity | TensorViscosity | SwitchedTensorViscosity | None = None
    hourglass: HourglassControl | None = None
    cfl: float = 0.5
    dt_growth: float = 1.05
    dt_max: float = math.inf
    fixed_dt: float | None = None
    acceleration_cfl: float | None = None
    dt_collapse: float = 1.0e-6
    max_volume_change: float = 0.1
    support_scale: float = 2.0
    boundary_support_scale: float = 3.0
    energy_floor: float = 0.0
    sound_speed_floor: float = 1.0e-12
    domain: tuple | None = None
    domain_margin: float = 0.5
    momentum: str = "compatible"
    density_update: str = "gradient"
    method: object = "default"
    support: str = "isotropic"
    support_stretch_limit: float = 4.0
    integration_correction: int = 0
    energy_scheme: str = "centred"

    def __post_init__(self):
        if self.method != "default":  # a preset (wsph.methods) sets its choices on construction
            from .methods import get_method

            get_method(self.method).configure(self)
        self.validate()

    @property
    def dim(self) -> int:
        return self.bodies[0].lattice.dim

    @property
    def n_hoop(self) -> int:
        return GEOMETRIES[self.geometry][1]

    def validate(self):
        if self.geometry not in GEOMETRIES:
            raise SceneError("geometry", f"unknown geometry {self.geometry!r}; expected one of {sorted(GEOMETRIES)}")
        if not self.bodies:
            raise SceneError("bodies", "a scene needs at least one body")
        for i, body in enumerate(self.bodies):
            body.validate(f"bodies[{i}]")
        dims = {b.lattice.dim for b in self.bodies}
        if len(dims) != 1:
            raise SceneError("bodies", f"all bodies must have the same dimension (got {sorted(dims)})")
        if self.dim == 1 and len(self.bodies) > 1:
            # the neighbour lists never mix bodies and contact exists only for 2D surfaces, so
            # two bodies on one line would pass through each other without a sign
            raise SceneError("bodies", f"a 1D scene takes one body (got {len(self.bodies)}): 1D bodies have no "
                                       "contact and would pass through each other. Build one body whose density, "
                                       "energy and velocity jump where the parts meet (per-particle arrays on a "
                                       "lattice from wsph.lattice.graded_line_lattice or equal_mass_line_lattice, "
                                       "as scenes/shock_tube.py does); parts of different materials cannot be "
                                       "joined in 1D yet")
        need = GEOMETRIES[self.geometry][0]
        if need is not None and self.dim != need:
            raise SceneError("geometry", f"{self.geometry!r} needs {need}D lattices (got {self.dim}D)")
        _positive(self.t_end, "t_end")
        _positive(self.cfl, "cfl")
        if self.cfl >= 1.0:
            raise SceneError("cfl", f"must be < 1 (got {self.cfl})")
        if _positive(self.dt_growth, "dt_growth") < 1.0:
            raise SceneError("dt_growth", f"must be >= 1 (got {self.dt_growth})")
        _positive(self.dt_max, "dt_max") if math.isfinite(self.dt_max) else None
        _positive(self.dt_collapse, "dt_collapse")
        if self.fixed_dt is not None:
            _positive(self.fixed_dt, "fixed_dt")
        if self.acceleration_cfl is not None:
            _positive(self.acceleration_cfl, "acceleration_cfl", allow_zero=True)
        if not 0 < _positive(self.max_volume_change, "max_volume_change") < 1:
            raise SceneError("max_volume_change", f"must be in (0, 1) (got {self.max_volume_change})")
        if _positive(self.support_scale, "support_scale") < 1.0:
            raise SceneError("support_scale", f"must be >= 1 spacing (got {self.support_scale})")
        if _positive(self.boundary_support_scale, "boundary_support_scale") < self.support_scale:
            raise SceneError("boundary_support_scale", "must be >= support_scale")
        _positive(self.energy_floor, "energy_floor", allow_zero=True)
        _positive(self.sound_speed_floor, "sound_speed_floor")
        _positive(self.domain_margin, "domain_margin", allow_zero=True)
        from .methods import get_method

        get_method(self.method)
        if self.momentum not in ("compatible", "direct"):
            raise SceneError("momentum", f"must be 'compatible' or 'direct' (got {self.momentum!r})")
        if self.density_update not in ("gradient", "stress_lattice"):
            raise SceneError("density_update", f"must be 'gradient' or 'stress_lattice' (got {self.density_update!r})")
        if self.density_update == "stress_lattice":
            if self.momentum != "compatible" or not all(isinstance(b.material, IdealGas) for b in self.bodies):
                raise SceneError("density_update", "'stress_lattice' needs ideal gases and compatible momentum")
        if self.support not in ("isotropic", "stretch", "metric"):
            raise SceneError("support", f"must be 'isotropic', 'stretch' or 'metric' (got {self.support!r})")
        if _positive(self.support_stretch_limit, "support_stretch_limit") < 1.0:
            raise SceneError("support_stretch_limit", f"must be >= 1 (got {self.support_stretch_limit})")
        if isinstance(self.integration_correction, bool) or not isinstance(self.integration_correction, int) \
                or self.integration_correction < 0:
            raise SceneError("integration_correction", f"must be an int >= 0 (got {self.integration_correction!r})")
        if self.energy_scheme not in ("compatible", "centred"):
            raise SceneError("energy_scheme", f"must be 'compatible' or 'centred' (got {self.energy_scheme!r})")
        if self.integration_correction and self.momentum != "compatible":
            raise SceneError("integration_correction", "needs momentum='compatible'")
        if self.viscosity is not None:
            self.viscosity.validate("viscosity")
        if self.hourglass is not None:
            self.hourglass.validate("hourglass")
        for i, bc in enumerate(self.boundary_conditions):
            if not callable(getattr(bc, "validate", None)) or not isinstance(getattr(bc, "kind", None), str):
                raise SceneError(f"boundary_conditions[{i}]", f"must be a condition of wsph.conditions "
                                                              f"(got {type(bc).__name__})")
            bc.validate(f"boundary_conditions[{i}]", self.bodies, self.boundary_conditions)
        self.mirror_planes()
        if self.domain is not None:
            lo, hi = (np.asarray(c, dtype=np.float64) for c in self.domain)
            if lo.shape != (3,) or hi.shape != (3,) or not (hi > lo).all():
                raise SceneError("domain", "must be two 3-vectors (lo, hi) with hi > lo in every component")

    def conditions(self, kind: str) -> list:
        """The scene's boundary conditions of ``kind`` (``"free_surface"``, ``"contact"``, ...), in order."""
        return [bc for bc in self.boundary_conditions if getattr(bc, "kind", None) == kind]

    def mirror_planes(self) -> tuple[np.ndarray, np.ndarray, int]:
        """Reflecting planes as ``(lo, hi, flags)`` (:func:`wsph.conditions.reflecting_plane.mirror_planes`)."""
        from .conditions.reflecting_plane import mirror_planes

        return mirror_planes(self)

    def search_domain(self) -> tuple[np.ndarray, np.ndarray]:
        """(lo, hi) corners [cm] of the box particles must stay inside."""
        if self.domain is not None:
            return tuple(np.asarray(c, dtype=np.float64) for c in self.domain)
        pts = np.concatenate([np.concatenate([b.lattice.motion_positions, b.lattice.stress_positions])
                              for b in self.bodies])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        size = np.maximum(hi - lo, max(b.lattice.spacing for b in self.bodies))
        lo = lo - self.domain_margin * size
        hi = hi + self.domain_margin * size
        lo[self.dim:] = -1.0
        hi[self.dim:] = 1.0
        return lo, hi
