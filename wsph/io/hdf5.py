"""HDF5 states: one group per particle set, every dataset with its unit as an attribute.

Every state file wsph writes (final state, snapshots, checkpoints, the last good state of a
failed run) is also a restart file: it holds everything that evolves, so
``Simulation.restore(path)`` continues the run exactly where it was written.

Layout (``format = "wsph-state-2"``)::

    /            attrs: format, scene, geometry, dim, n_motion, n_stress, motion_counts,
                 stress_counts (per body), time [us], step, device, wsph_version,
                 regrows, energy_initial_{kinetic,internal,total} [Mbar cc],
                 controls (JSON of the scene's scalar controls), (failure)
    /clock       (5,) float64: t, dt, dt_previous, t_end, dt_reference [us]
    /steps       (1,) int32: steps taken
    /motion      positions (N,3) cm, velocity (N,3) cm/us (half step), acceleration, spacing,
                 density, mass (geometry-weighted, constant)
    /stress      positions, velocity, velocity_gradient (N,3,3) 1/us, density, density_old g/cc,
                 energy Mbar*cc/g, pressure Mbar, sound_speed, stress (N,3,3) Mbar,
                 viscous_stress, spacing, mass, boundary, (any further state field: with strength
                 deviatoric_stress (N,3,3) Mbar, plastic_strain, plastic_work Mbar*cm^3/g; with
                 the compatible energy scheme carried_volume cm^3/g)
    /neighbors   attrs: capacity of each neighbour list, by list name
    /stages/NAME arrays a stage keeps from one step to the next (none in the gas stages)

Files are written to ``PATH.tmp`` and renamed, so a crash never leaves a half-written file
under the final name.
"""

from __future__ import annotations

import glob
import json
import math
import os
import re

import h5py
import numpy as np

from ..fields import units

FORMAT = "wsph-state-2"

#: units of the particle-set datasets, ``{"motion": {name: unit}, "stress": {...}}`` (from the registry)
UNITS = units()


class RestartError(ValueError):
    """A restart file that cannot continue this run; the message says what is wrong.

    Messages start with ``restart:`` (the name of the offending input), then the file.
    """

    field = "restart"

    def __init__(self, path: str, message: str):
        self.path = path
        super().__init__(f"restart: {path}: {message}")


def scene_controls(scene) -> dict:
    """The scene's controls, materials and boundary conditions, compared on restart (a change
    there changes the run: :func:`read_checkpoint` lists it in ``controls_changed``)."""
    out = {}
    for key in ("cfl", "dt_growth", "dt_max", "fixed_dt", "dt_collapse", "max_volume_change", "support_scale",
                "boundary_support_scale", "energy_floor", "sound_speed_floor", "momentum", "domain_margin",
                "density_update"):
        value = getattr(scene, key, None)
        out[key] = None if isinstance(value, float) and not math.isfinite(value) else value
    visc = scene.viscosity
    out["viscosity"] = None if visc is None else [type(visc).__name__] + [None if v is None else float(v)
                                                                        for v in vars(visc).values()]
    out["materials"] = [[type(b.material).__name__] + [v for v in vars(b.material).values()] for b in scene.bodies]
    # the boundary conditions with their parameters: a restart under changed conditions is reported
    out["conditions"] = [bc.describe() for bc in scene.boundary_conditions]
    return out


def write_state(path: str, sim, extra: dict | None = None) -> str:
    """Write the current state of ``sim`` (a :class:`wsph.simulation.Simulation`) to ``path``."""
    from .. import __version__

    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fields = sim.fields()
    exact = sim.checkpoint_arrays()
    clock = sim.clock.numpy()
    tmp = path + ".tmp"
    with h5py.File(tmp, "w") as f:
        f.attrs["format"] = FORMAT
        f.attrs["scene"] = sim.scene.name
        f.attrs["geometry"] = sim.scene.geometry
        f.attrs["dim"] = sim.scene.dim
        f.attrs["n_motion"] = sim.motion.count
        f.attrs["n_stress"] = sim.stress.count
        f.attrs["motion_counts"] = [b - a for a, b in sim.motion.ranges]
        f.attrs["stress_counts"] = [b - a for a, b in sim.stress.ranges]
        f.attrs["time"] = float(clock[0])
        f.attrs["time_unit"] = "us"
        f.attrs["step"] = int(sim.steps.numpy()[0])
        f.attrs["device"] = str(sim.device)
        f.attrs["wsph_version"] = __version__
        f.attrs["regrows"] = int(sim.regrows)
        for key, value in sim.initial_energy.items():
            f.attrs[f"energy_initial_{key}"] = float(value)
        f.attrs["controls"] = json.dumps(scene_controls(sim.scene), default=repr)
        for key, value in (extra or {}).items():
            f.attrs[key] = value
        f.create_dataset("clock", data=clock)
        f.create_dataset("steps", data=sim.steps.numpy())
        for group in ("motion", "stress"):
            g = f.create_group(group)
            data = dict(fields[group])
            data.update({name: arr.numpy() for name, arr in exact[group].items()})
            for name, arr in data.items():
                d = g.create_dataset(name, data=np.asarray(arr))
                d.attrs["unit"] = UNITS[group].get(name, "")
        lists = f.create_group("neighbors")
        for name, capacity in sim.neighbor_capacities().items():
            lists.attrs[name] = int(capacity)
        stages = f.create_group("stages")
        for stage_name, arrays in exact["stages"].items():
            g = stages.create_group(stage_name)
            for name, arr in arrays.items():
                g.create_dataset(name, data=arr.numpy())
    os.replace(tmp, path)  # never leave a half-written file under the final name
    return path


def read_state(path: str) -> dict:
    """Read a file written by :func:`write_state` into nested dicts of numpy arrays."""
    out = {}
    with h5py.File(path, "r") as f:
        out["attrs"] = dict(f.attrs)
        out["clock"] = f["clock"][...]
        for group in ("motion", "stress"):
            out[group] = {k: f[group][k][...] for k in f[group]}
    return out


def read_checkpoint(path: str, sim) -> dict:
    """Read and check a restart file against ``sim``; raises :class:`RestartError`.

    Returns ``{"attrs", "clock", "steps", "motion", "stress", "stages", "capacities",
    "controls_changed"}`` with every array already checked for presence, shape, dtype and
    finiteness. ``controls_changed`` lists scene controls that differ from the file's
    (allowed, but then the continuation is not the original run).
    """
    if not os.path.exists(path):
        raise RestartError(path, "no such file")
    if not h5py.is_hdf5(path):
        raise RestartError(path, "not an HDF5 file")
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise RestartError(path, f"cannot be opened as HDF5 ({exc})") from None
    with f:
        attrs = dict(f.attrs)
        fmt = attrs.get("format")
        if fmt is None:
            raise RestartError(path, "not a wsph state file (no 'format' attribute)")
        if str(fmt) != FORMAT:
            raise RestartError(path, f"format {fmt!r} is not {FORMAT!r}")
        for key in ("scene", "geometry", "dim", "n_motion", "n_stress", "motion_counts", "stress_counts", "step"):
            if key not in attrs:
                raise RestartError(path, f"missing attribute {key!r}")
        expect = {"scene": sim.scene.name, "geometry": sim.scene.geometry, "dim": sim.scene.dim,
                  "n_motion": sim.motion.count, "n_stress": sim.stress.count}
        for key, want in expect.items():
            have = attrs[key]
            have = have if isinstance(want, str) else int(have)
            if have != want:
                raise RestartError(path, f"{key} is {have!r} in the file but {want!r} in this run "
                                         f"(the file belongs to another scene or set-up)")
        for key, ranges in (("motion_counts", sim.motion.ranges), ("stress_counts", sim.stress.ranges)):
            want = [b - a for a, b in ranges]
            have = [int(v) for v in np.atleast_1d(attrs[key])]
            if have != want:
                raise RestartError(path, f"{key} per body are {have} in the file but {want} in this run")
        out = {"attrs": attrs, "motion": {}, "stress": {}, "stages": {}}
        out["clock"] = _dataset(f, path, "clock", (len(sim.clock.numpy()),), np.float64)
        out["steps"] = _dataset(f, path, "steps", (1,), np.int32)
        exact = sim.checkpoint_arrays()
        for group in ("motion", "stress"):
            for name, arr in exact[group].items():
                ref = arr.numpy()
                out[group][name] = _dataset(f, path, f"{group}/{name}", ref.shape, ref.dtype)
            # constant arrays identify the set-up (resolution, radius, density): compare them
            particles = sim.motion if group == "motion" else sim.stress
            mass = _dataset(f, path, f"{group}/mass", (particles.count,), np.float64)
            if not np.array_equal(mass, particles.mass.numpy()):
                i = int(np.flatnonzero(mass != particles.mass.numpy())[0])
                raise RestartError(path, f"{group}/mass differs from this run's at particle {i} "
                                         f"({mass[i]!r} vs {particles.mass.numpy()[i]!r}): the file was "
                                         f"written with other set-up parameters")
        for stage_name, arrays in exact["stages"].items():
            out["stages"][stage_name] = {
                name: _dataset(f, path, f"stages/{stage_name}/{name}", arr.numpy().shape, arr.numpy().dtype)
                for name, arr in arrays.items()}
        if "neighbors" not in f:
            raise RestartError(path, "missing group 'neighbors' (neighbour-list capacities)")
        caps = {}
        for name in sim.neighbor_capacities():
            if name not in f["neighbors"].attrs:
                raise RestartError(path, f"missing neighbour-list capacity {name!r}")
            caps[name] = int(f["neighbors"].attrs[name])
            if caps[name] < 1:
                raise RestartError(path, f"neighbour-list capacity {name!r} is {caps[name]} (must be >= 1)")
        out["capacities"] = caps
        for key in ("kinetic", "internal", "total"):
            if f"energy_initial_{key}" not in attrs:
                raise RestartError(path, f"missing attribute 'energy_initial_{key}'")
    clock = out["clock"]
    if clock[1] < 0 or clock[0] < 0:
        raise RestartError(path, f"clock holds a negative time or step (t = {clock[0]!r}, dt = {clock[1]!r})")
    out["controls_changed"] = _controls_changed(attrs.get("controls"), scene_controls(sim.scene))
    return out


def _dataset(f, path: str, name: str, shape: tuple, dtype) -> np.ndarray:
    if name not in f:
        raise RestartError(path, f"missing dataset {name!r}")
    d = f[name]
    if not isinstance(d, h5py.Dataset):
        raise RestartError(path, f"{name!r} is not a dataset")
    if tuple(d.shape) != tuple(shape):
        raise RestartError(path, f"dataset {name!r} has shape {tuple(d.shape)}, this run needs {tuple(shape)}")
    if np.dtype(d.dtype) != np.dtype(dtype):
        raise RestartError(path, f"dataset {name!r} has dtype {d.dtype}, this run needs {np.dtype(dtype)}")
    data = d[...]
    if data.dtype.kind == "f" and not np.isfinite(data).all():
        bad = np.argwhere(~np.isfinite(data))[0]
        raise RestartError(path, f"dataset {name!r} holds a non-finite value at index {tuple(int(i) for i in bad)}")
    return data


def _controls_changed(stored, current: dict) -> list[str]:
    if stored is None:
        return ["controls: not recorded in the file"]
    try:
        old = json.loads(stored)
    except (TypeError, ValueError):
        return ["controls: unreadable in the file"]
    current = json.loads(json.dumps(current, default=repr))  # same normalisation as the stored copy
    return [f"{k}: {old.get(k)!r} -> {current.get(k)!r}" for k in sorted(set(old) | set(current))
            if old.get(k) != current.get(k)]


class CheckpointWriter:
    """Writes restart files at a time or step cadence and keeps the last ``keep`` of them.

    A checkpoint is written at the first host check (every ``Simulation.cadence`` steps) at or
    after each multiple of ``every_time`` [us] or ``every_steps``; the clock is never clamped
    to land on a checkpoint time, so writing checkpoints does not change the run.
    Files: ``FOLDER/SCENE_step00001234.h5``; older ones beyond ``keep`` are deleted
    (counting files already in the folder, so a restarted run keeps the same budget).
    """

    def __init__(self, folder: str, scene_name: str, every_time: float | None = None,
                 every_steps: int | None = None, keep: int = 3):
        if (every_time is None) == (every_steps is None):
            raise ValueError("checkpoint_every: give exactly one of a time [us] or a step count")
        if every_time is not None and not (math.isfinite(every_time) and every_time > 0):
            raise ValueError(f"checkpoint_every: must be > 0 us (got {every_time!r})")
        if every_steps is not None and int(every_steps) < 1:
            raise ValueError(f"checkpoint_every: must be >= 1 step (got {every_steps!r})")
        if int(keep) < 1:
            raise ValueError(f"checkpoint_keep: must be >= 1 (got {keep!r})")
        self.folder = folder
        self.scene_name = scene_name
        self.every_time = every_time
        self.every_steps = None if every_steps is None else int(every_steps)
        self.keep = int(keep)
        self.written: list[str] = []
        self._next = None

    def pattern(self) -> str:
        return os.path.join(self.folder, f"{self.scene_name}_step*.h5")

    def existing(self) -> list[str]:
        rx = re.compile(re.escape(self.scene_name) + r"_step(\d+)\.h5$")
        found = [(int(m.group(1)), p) for p in glob.glob(self.pattern())
                 if (m := rx.search(os.path.basename(p)))]
        return [p for _, p in sorted(found)]

    def _due(self, t: float, step: int) -> bool:
        value = t if self.every_time is not None else step
        every = self.every_time if self.every_time is not None else self.every_steps
        if self._next is None:  # first check of this run: the next multiple after the start
            self._next = (math.floor(value / every) + 1) * every
        if value >= self._next:
            self._next = (math.floor(value / every) + 1) * every
            return True
        return False

    def start(self, t: float, step: int):
        """Arm the cadence at the run's current time and step (called before stepping)."""
        self._next = None
        self._due(t, step)

    def after_check(self, sim, t: float, step: int):
        if self._due(t, step):
            self.write(sim, step)

    def write(self, sim, step: int) -> str:
        path = os.path.join(self.folder, f"{self.scene_name}_step{step:08d}.h5")
        write_state(path, sim, extra={"checkpoint": 1})
        self.written.append(path)
        for old in self.existing()[:-self.keep]:
            os.remove(old)
        return path
