"""Progress for people: simulated time, steps per second and the time left.

On a terminal (stderr is a TTY) a ``rich`` progress bar, redrawn at every host check; when
the output goes to a file or a pipe, one plain line about every ``every_seconds``; nothing
with ``--quiet``. The time left is the simulated time still to go over the simulated time
per wall second of the last checks (dt changes during a run, so a recent rate is better than
the average since the start).
"""

from __future__ import annotations

import sys
import time


def _clock(seconds: float) -> str:
    if not seconds == seconds or seconds == float("inf"):  # nan / inf: no estimate yet
        return "?"
    seconds = int(round(seconds))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


class Progress:
    """Called by :meth:`wsph.simulation.Simulation.run` at every host check.

    ``progress(t, target, step, dt, wall)``: t and target [us], step count, dt [us], wall
    seconds since the run started.
    """

    def __init__(self, name: str, enabled: bool = True, stream=None, every_seconds: float = 5.0):
        self.name = name
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.every = every_seconds
        self.bar = None
        self.history = []  # (wall, t, step) of the recent checks
        self.last_line = None
        if enabled and getattr(self.stream, "isatty", lambda: False)():
            try:
                from rich.console import Console
                from rich.progress import BarColumn, Progress as Bar, TextColumn

                self.bar = Bar(TextColumn("[bold]{task.description}"), BarColumn(bar_width=16),
                               TextColumn("{task.fields[text]}"), console=Console(file=self.stream),
                               transient=True, refresh_per_second=4)
            except ImportError:  # rich missing: plain lines
                self.bar = None
        self.task = None

    def rates(self, wall: float, t: float, step: int):
        """(steps per wall second, simulated us per wall second) over the last ~10 s."""
        self.history.append((wall, t, step))
        while len(self.history) > 2 and wall - self.history[1][0] > 10.0:
            self.history.pop(0)
        w0, t0, s0 = self.history[0]
        span = wall - w0
        if span <= 0:
            return float("nan"), float("nan")
        return (step - s0) / span, (t - t0) / span

    def __call__(self, t: float, target: float, step: int, dt: float, wall: float):
        if not self.enabled:
            return
        steps_per_s, sim_rate = self.rates(wall, t, step)
        left = (target - t) / sim_rate if sim_rate > 0 else float("nan")
        rate = f"{steps_per_s:.0f}" if steps_per_s == steps_per_s else "?"
        # the most useful first: a narrow terminal cuts the end of the line
        text = (f"t = {t:.4g} / {target:.4g} us, about {_clock(left)} left, {rate} steps/s, "
                f"{_clock(wall)} elapsed, step {step}, dt = {dt:.2e} us")
        if self.bar is not None:
            if self.task is None:
                self.bar.start()
                self.task = self.bar.add_task(self.name, total=target, text=text)
            self.bar.update(self.task, completed=min(t, target), text=text)
            return
        if wall - (self.last_line or 0.0) >= self.every:
            print(f"  [{self.name}] {text}", file=self.stream, flush=True)
            self.last_line = wall

    def close(self):
        if self.bar is not None and self.task is not None:
            self.bar.stop()
            self.task = None
