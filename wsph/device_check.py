"""``wsph device-check``: where do two devices part? A scene run stage by stage on both.

A captured step that gives different answers on the CPU and on a GPU is hard to debug from
the final state alone. This tool runs the first ``steps`` steps of a scene eagerly, one
stage at a time, on two devices (or on one device against a reference file written by
another machine), and after every stage compares every array the simulation holds: the
particle sets, each stage's work arrays, the neighbour lists, the clock. It reports the
first stages whose arrays differ, with the particle and both values, so a difference is
traced to the stage that made it rather than to the stages it spread through.

Floats are compared relative to the array's largest magnitude (``tolerance``, default 1e-9:
well above the round-off of fused multiply-adds, far below a missed neighbour); integer
arrays (lists, counts, flags) must be equal. Then ``agree_steps`` captured steps are run on
both and the largest relative density difference is printed (the CPU/GPU agreement figure).
"""

from __future__ import annotations

import time

import numpy as np
import warp as wp


def _arrays(sim) -> dict:
    """Every array the run holds, the registered fields under their registry names
    (:func:`wsph.memory.named_device_arrays`)."""
    from .memory import named_device_arrays

    return named_device_arrays(sim)


def snapshots(sim, steps: int):
    """Yield ``(label, {name: numpy array})`` after set-up and after every stage of ``steps``
    eager steps (each stage synchronised)."""
    yield "set-up", {k: v.numpy().copy() for k, v in _arrays(sim).items()}
    names = sim.graph.names()
    for step in range(steps):
        for index, stage in enumerate(sim.graph.stages):
            stage.launch()
            wp.synchronize_device(sim.device)
            yield f"step {step} stage {index} ({names[index]})", {k: v.numpy().copy() for k, v in _arrays(sim).items()}


def differences(reference: dict, other: dict, tolerance: float) -> list[tuple[float, str, str]]:
    """``(size, array, description)`` for every array of ``other`` that differs from
    ``reference``, largest first (size: relative difference; 1 for integer arrays)."""
    found = []
    for name, y in other.items():
        if name not in reference:
            continue
        x = reference[name]
        if x.shape != y.shape:
            found.append((np.inf, name, f"shape {x.shape} vs {y.shape}"))
            continue
        if x.size == 0:
            continue
        rows_x = x.reshape(len(x), -1) if x.ndim else x.reshape(1, 1)
        rows_y = y.reshape(len(y), -1) if y.ndim else y.reshape(1, 1)
        if x.dtype.kind in "iub":
            bad = np.flatnonzero((rows_x != rows_y).any(axis=1))
            if len(bad):
                i = int(bad[0])
                found.append((1.0, name, f"{len(bad)} rows differ, first {i}: {rows_x[i].tolist()} vs "
                                         f"{rows_y[i].tolist()}"))
            continue
        d = np.abs(rows_x.astype(np.float64) - rows_y.astype(np.float64))
        scale = max(float(np.abs(rows_x).max()), float(np.nan_to_num(np.abs(rows_y), nan=0.0).max()))
        worst = float(d.max())
        if not np.isfinite(worst):
            rel = np.inf
        else:
            rel = worst / scale if scale > 0 else (np.inf if worst > 0 else 0.0)
        if rel > tolerance:
            i = int(np.argmax(np.nan_to_num(d, nan=np.inf).max(axis=1)))
            found.append((rel, name, f"relative {rel:.2e}, largest at {i}: {np.array2string(rows_x[i], precision=8, max_line_width=100000)}"
                                     f" vs {np.array2string(rows_y[i], precision=8, max_line_width=100000)}"))
    found.sort(key=lambda f: -f[0])
    return found


def build_simulation(module, params, device, capture):
    """The scene of ``params`` (a ``module.Params``; a copy is built) on ``device``, cadence 1."""
    import copy

    from .simulation import Simulation

    return Simulation(module.build(copy.copy(params)), device=device, capture=capture, cadence=1)


def check(module, params=None, devices=("cpu", "cuda:0"), steps: int = 3, agree_steps: int = 100,
          tolerance: float = 1e-9, reference: str | None = None, write_reference: str | None = None,
          report: int = 4, log=print) -> dict:
    """Compare ``devices[1]`` with ``devices[0]`` (or with the ``reference`` file) stage by stage.

    ``write_reference``: run on ``devices[0]`` only and save its snapshots and agreement
    densities (compressed ``.npz``) for a later ``reference=`` comparison on another machine.
    Returns ``{"first_difference": label or None, "findings": [...], "agreement": rel or None}``.
    ``params``: the scene's parameters (a ``module.Params``; default: its defaults).
    """
    params = module.Params() if params is None else params
    start = time.perf_counter()
    if write_reference is not None:
        store = {}
        for label, data in snapshots(build_simulation(module, params, devices[0], False), steps):
            for name, value in data.items():
                store[f"{label}|{name}"] = value
        if agree_steps > 0:
            sim = build_simulation(module, params, devices[0], True)
            sim.advance(agree_steps)
            store["agreement|density"] = sim.stress.density.numpy()
        np.savez_compressed(write_reference, **store)
        log(f"wrote {write_reference}: {steps} steps stage by stage on {devices[0]} "
            f"({time.perf_counter() - start:.1f} s)")
        return {"first_difference": None, "findings": [], "agreement": None}

    if reference is not None:
        stored = dict(np.load(reference))
        label_of = lambda key: key.split("|", 1)  # noqa: E731
        ref_snaps = {}
        for key, value in stored.items():
            label, name = label_of(key)
            ref_snaps.setdefault(label, {})[name] = value
        other = snapshots(build_simulation(module, params, devices[-1], False), steps)
        pairs = ((label, ref_snaps.get(label, {}), data) for label, data in other)
        ref_density = stored.get("agreement|density")
        names = (reference, devices[-1])
    else:
        first = snapshots(build_simulation(module, params, devices[0], False), steps)
        second = snapshots(build_simulation(module, params, devices[1], False), steps)
        pairs = ((la, a, b) for (la, a), (_, b) in zip(first, second))
        ref_density = None
        names = devices

    result = {"first_difference": None, "findings": [], "agreement": None}
    differing = set()
    for label, a, b in pairs:
        found = differences(a, b, tolerance)
        # report what this stage made differ (an array that already differed is not news)
        new = [f for f in found if f[1] not in differing]
        differing = {f[1] for f in found}
        if found and result["first_difference"] is None:
            result["first_difference"] = label
        if new and len(result["findings"]) < report:
            result["findings"].append((label, new))
            log(f"{label}: {len(new)} arrays start to differ ({len(found)} differ in all)")
            for _, name, text in new[:6]:
                log(f"    {name}: {text}")
    if result["first_difference"] is None:
        log(f"{names[0]} and {names[1]}: every array equal within {tolerance:g} after every stage of {steps} steps")

    if agree_steps > 0:
        densities = []
        for device in ([names[1]] if reference is not None else devices):
            sim = build_simulation(module, params, device, True)
            sim.advance(agree_steps)
            densities.append(sim.stress.density.numpy())
        if reference is not None:
            densities.insert(0, ref_density)
        if densities[0] is not None:
            rel = float(np.max(np.abs(densities[0] - densities[1]) / np.abs(densities[0])))
            result["agreement"] = rel
            log(f"after {agree_steps} captured steps: largest relative density difference {rel:.3e}")
    log(f"device-check done in {time.perf_counter() - start:.1f} s")
    return result
