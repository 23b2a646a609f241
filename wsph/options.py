"""The options every scene run takes (the common flags of ``wsph run SCENE``), as one dataclass.

:class:`RunOptions` says where and how a scene runs and what it writes: device, output folder,
end time, snapshots, graph capture, host-check cadence, checkpoints, restart, the method
preset. A scene's own parameters are its ``Params`` (:mod:`wsph.params`);
:func:`wsph.runner.arguments` gives one object holding both.
"""

from __future__ import annotations

import argparse
import os
from dataclasses import dataclass

from .methods import METHODS
from .params import Params, UsageError, param


def checkpoint_cadence(text: str) -> tuple[str, float]:
    """``"0.5"`` -> ("time", 0.5) [us]; ``"200steps"`` -> ("steps", 200)."""
    value = str(text).strip()
    try:
        if value.endswith("steps"):
            n = int(value[:-5])
            if n < 1:
                raise ValueError
            return ("steps", n)
        t = float(value)
        if not (t > 0 and t < float("inf")):
            raise ValueError
        return ("time", t)
    except ValueError:
        raise argparse.ArgumentTypeError(f"checkpoint-every: expected a time > 0 in us (0.5) or a step count "
                                         f"(200steps), got {text!r}") from None


COMMON = "common flags (every scene)"


@dataclass
class RunOptions(Params):
    """The options every scene run takes (the common flags): where and how to run, what to write."""

    device: str = param("cpu", help="Warp device: cpu (default), cuda, cuda:0, ...", group=COMMON)
    output: str | None = param(None, help="output folder (default: runs/<scene>)", group=COMMON)
    t_end: float | None = param(None, gt=0.0, unit="us", help="end time (default: the scene's)", group=COMMON)
    snapshots: tuple[float, ...] = param((), gt=0.0, unit="us", group=COMMON,
                                         help="extra HDF5 snapshot times, each before the end time")
    no_capture: bool = param(False, help="launch stages eagerly instead of a graph", group=COMMON)
    cadence: int = param(50, min=1, help="steps between host checks", group=COMMON)
    no_plot: bool = param(False, help="skip the PNG", group=COMMON)
    quiet: bool = param(False, help="no progress lines or bar", group=COMMON)
    strict: bool = param(False, help="exit with status 1 when an acceptance check fails", group=COMMON)
    checkpoint_every: tuple | None = param(None, parse=checkpoint_cadence, metavar="T|Nsteps", group=COMMON,
                                           help="write a restart file every T us (e.g. 0.1) or every N steps "
                                                "(e.g. 500steps)")
    checkpoint_keep: int = param(3, min=1, help="checkpoints kept (the last N)", group=COMMON)
    restart: str | None = param(None, metavar="FILE", help="continue from this state file", group=COMMON)
    dry_run: bool = param(False, group=COMMON,
                          help="print particle counts, stages, memory and an estimated run time; run nothing")
    debug: bool = param(False, help="show the traceback of an error", group=COMMON)
    method: str = param("default", choices=sorted(METHODS), group=COMMON,
                        help="method preset (wsph.methods): default (this project's) | seed (the seed paper's "
                             "choices, docs/seed_method.md); overrides the scene flags it sets")
    energy_scheme: str | None = param(None, choices=("centred", "compatible"), group=COMMON,
                                      help="internal-energy update: centred (default) or compatible (kinetic + "
                                           "internal energy conserved to round-off at any CFL; docs/exactness.md)")
    integration_correction: int | None = param(None, min=0, metavar="N", group=COMMON,
                                               help="integration-constraint correction of the gradient, N "
                                                    "conjugate-gradient iterations per step (uniform stress stays "
                                                    "at rest on any arrangement; docs/exactness.md; 0: off)")
    neighbor_search: str | None = param(None, choices=("hash_grid", "refresh"), group=COMMON,
                                        help="neighbour lists: hash_grid (cell grid) | refresh (the seed's "
                                             "neighbours of neighbours of neighbours); both give the same lists; "
                                             "default: the method's (seed: refresh)")

    def check(self):
        """Snapshots before the end time (when it is known); a restart file that exists."""
        t_end = self.end_time()
        for t in self.snapshots:
            if t_end is not None and not t < t_end:
                raise UsageError("--snapshots", f"snapshot time {t:g} us is not before the end time {t_end:g} us")
        if self.restart and not os.path.isfile(self.restart):
            raise UsageError("--restart", f"{self.restart!r} is not a file")


def add_common_arguments(parser: argparse.ArgumentParser):
    """The common flags (:class:`RunOptions`) on ``parser``."""
    RunOptions.add_arguments(parser)
