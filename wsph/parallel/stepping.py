"""One step of a rank's local run: the stages in order, each preceded by the ghost refreshes
it needs, and the time step reduced over ranks."""

from __future__ import annotations

import time

import numpy as np
import warp as wp


class LocalSteps:
    """The stepping half of :class:`~wsph.parallel.run.DistributedRun` (its local run,
    exchanger, per-stage reads and writes, and dirty set)."""

    def _step(self):
        from .. import stages as st

        for stage, reads, writes in zip(self.local.graph.stages, self.stage_reads, self.stage_writes):
            stale = [k for k in reads if k in self.dirty]
            if stale:
                self.exchanger.refresh(stale)
                self.dirty.difference_update(stale)
            self.dirty.update(writes)
            if isinstance(stage, st.TimeStep):
                self._timestep(stage)
            else:
                stage.launch()

    def _timestep(self, stage):
        """The time-step stage, with its partial minima reduced over all ranks just before its
        ``choose_step`` launch (the stage's own launch code runs unchanged; only that one
        launch is preceded by the reduction)."""
        choose, launch = stage.k.choose_step, wp.launch

        def reducing_launch(kernel, *args, **kwargs):
            if kernel is choose:
                self._reduce_partials(stage)
            return launch(kernel, *args, **kwargs)

        wp.launch = reducing_launch
        try:
            stage.launch()
        finally:
            wp.launch = launch

    def _reduce_partials(self, stage):
        from mpi4py import MPI

        start = time.perf_counter()
        mins = np.array([stage.partial.numpy().min(), stage.partial_motion.numpy().min()])
        self.comm.Allreduce(MPI.IN_PLACE, mins, op=MPI.MIN)
        # choose_step takes the minimum over the partials: every entry the global minimum
        stage.partial.fill_(float(mins[0]))
        stage.partial_motion.fill_(float(mins[1]))
        self.seconds["reduce"] += time.perf_counter() - start

    def advance(self, steps: int):
        """``steps`` steps without host checks (tests, benchmarks); the template is not updated."""
        for _ in range(int(steps)):
            self._step()
