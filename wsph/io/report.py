"""JSON reports: everything a run printed, machine-readable."""

from __future__ import annotations

import json
import math
import os

import numpy as np


def _clean(value):
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if isinstance(value, np.ndarray):
        return _clean(value.tolist())
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, (np.integer,)):
        return int(value)
    return value


def write_report(path: str, report: dict) -> str:
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as f:
        json.dump(_clean(report), f, indent=2)
    return path


def say_energy(say, energy_scheme: str, energy0: dict, budget: dict):
    """Print the energy budget's line [Mbar cc]: the totals, each named term and the residual."""
    if "residual" in budget:
        say(f"  energy budget [Mbar cc]: total {energy0['total']:.10g} -> {budget['total']:.10g}; "
            f"prescribed velocities (motion) {budget['work_prescribed_motion']:.4g}, "
            f"stress work - force work (prescribed stress velocities, contact, hourglass) "
            f"{budget['work_prescribed_stress']:.4g}, other internal-energy sources "
            f"{'(with the centred update: + its time-centring error) ' if energy_scheme == 'centred' else ''}"
            f"{budget['other_internal']:.4g}, "
            + "".join(f"{label} {budget[key]:.4g}, " for key, label in
                      (("contact_absorbed", "absorbed by contact impulses"), ("wall_absorbed", "absorbed by rigid walls"))
                      if key in budget)
            + f"residual {budget['residual']:.3g} ({budget['relative_residual']:.2g} of the total)")
