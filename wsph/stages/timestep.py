"""Launcher of :mod:`wsph.kernels.timestep`: the stable time step, reduced on the device into the clock."""

from __future__ import annotations

import warp as wp

from ..kernels.views import MlsFit, MotionSet, StressSet, run_view, view
from .base import Stage


class TimeStep(Stage):
    """Stable dt from the stress particles' signal speeds and the motion particles'
    accelerations (``Scene.acceleration_cfl``), reduced on the device into the clock (or the
    scene's ``fixed_dt`` when it is set)."""

    name = "timestep"

    #: at most this many partial minima: enough threads to stream the particles, few enough
    #: for the single thread that reduces them
    max_partials = 2048

    def __init__(self, ctx, fit, chunk: int = 256):
        from ..kernels import timestep as k

        self.k = k
        self.kernels = (k.stable_step_partial, k.acceleration_step_partial, k.choose_step)
        self.ctx = ctx
        #: the :class:`~wsph.stages.deformation.FitGeometry` whose smallest spacing sets the step
        self.fit = fit
        n = ctx.stress.count
        # one partial per `chunk` particles, capped
        self.partial = wp.zeros(max(1, min(self.max_partials, (n + chunk - 1) // chunk)), dtype=wp.float64,
                                device=ctx.device)
        nm = ctx.motion.count
        self.partial_motion = wp.full(max(1, min(self.max_partials, (nm + chunk - 1) // chunk)), 1.0e300,
                                      dtype=wp.float64, device=ctx.device)
        c_a = ctx.scene.acceleration_cfl
        self.acceleration_cfl = float(ctx.scene.cfl if c_a is None else c_a)
        visc = ctx.scene.viscosity
        self.c1 = float(visc.c_linear) if visc is not None else 0.0
        self.c2 = float(visc.c_quadratic) if visc is not None else 0.0
        self.reads = ("fit.min_spacing", "stress.sound_speed", "stress.velocity", "stress.velocity_gradient")
        if self.acceleration_cfl > 0.0:
            self.reads += ("motion.spacing", "motion.acceleration", "motion.fixed_mask")
        self.reads += ("run.clock", "run.fault", "run.overflow", "run.steps")
        self.writes = ("run.clock", "run.fault", "run.fault_time")

    def launch(self):
        ctx, s = self.ctx, self.ctx.stress
        # the smallest principal spacing of each neighbourhood (from the last fit): under
        # anisotropic compression it is far below the isotropic spacing
        wp.launch(self.k.stable_step_partial, dim=self.partial.shape[0], device=ctx.device,
                  inputs=[view(self.fit, MlsFit), view(s, StressSet), ctx.scene.dim, float(ctx.scene.cfl), self.c1,
                          self.c2, float(ctx.scene.max_volume_change), self.partial])
        if self.acceleration_cfl > 0.0:
            # the acceleration of the last force evaluation (on the first step, the initial state's)
            m = ctx.motion
            wp.launch(self.k.acceleration_step_partial, dim=self.partial_motion.shape[0], device=ctx.device,
                      inputs=[view(m, MotionSet), ctx.scene.dim, self.acceleration_cfl, self.partial_motion])
        # fixed_dt <= 0 means "adaptive" inside the kernel
        fixed = float(ctx.scene.fixed_dt) if ctx.scene.fixed_dt is not None else 0.0
        wp.launch(self.k.choose_step, dim=1, device=ctx.device,
                  inputs=[self.partial, self.partial_motion, fixed, float(ctx.scene.dt_growth),
                          float(ctx.scene.dt_max), float(ctx.scene.dt_collapse), run_view(self, ctx)])
