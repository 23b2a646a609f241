"""``wsph ablate SCENE``: what each of this project's replacements of the seed's choices buys.

Starting from the seed preset (:data:`wsph.methods.METHODS` ``"seed"``), each row switches on
one replacement that this project's default method uses, the rest staying the seed's; the last
row is the full default method. A replacement that the scene's default does not use (the
plane-stress surface in a gas, the lattice density in 1D) has no row. Every row reports the
scene's error measures (:data:`COLUMNS`), the total energy change, the steps and the run time;
a run that stops on a guard reports where.

Rows (when they apply):

* ``seed``: the preset itself;
* ``eq. (1) momentum``: the paper's literal momentum form instead of the preset's compatible
  one (the one choice where the preset departs from the paper; docs/seed_method.md);
* ``+ hoop factor`` (1D) / ``+ transverse factor`` (multi-D): the viscosity's hoop tension;
* ``+ lattice density``: density from the stress particles' own motion (multi-D gases);
* ``+ switched viscosity``, ``+ plane-stress surface``, ``+ Johnson-Cook``: solids;
* ``+ two-shell support``: the default neighbour radius (2 spacings, 3 on boundaries);
* ``+ cell-grid search``: the cell-grid neighbour search instead of the refresh;
* ``default``: the full default method.

Flags after the scene name go to the scene (``--resolution 100``, ``--t-end 0.3``, ...); from
Python, :func:`ablate` takes the scene's parameters as a dict (``{"resolution": 100}``).
Writes ``OUT/ablation_SCENE.json`` and ``OUT/ablation_SCENE.md``; ``--markdown PATH`` also
writes the table there (``--append`` adds it to an existing file).
"""

from __future__ import annotations

import copy
import math
import os
import time

from .runner import arguments, parse_flags, scene_module

#: per scene: (metric key, column title, format) of the error measures tabulated
COLUMNS = {
    "noh_1d": [("post_shock_density_mean", "plateau (64)", "{:.2f}"),
               ("shock_offset_spacings", "shock offset [spacings]", "{:+.2f}"),
               ("l1_density", "L1 density", "{:.3f}")],
    "sedov_1d": [("shock_radius", "shock [cm] (108.99)", "{:.2f}"),
                 ("shock_radius_relative_error", "shock error", "{:+.2%}"),
                 ("peak_pressure", "peak p [Mbar]", "{:.4f}")],
    "noh_rz": [("density_mean_x", "rho z=0 (64)", "{:.2f}"),
               ("density_mean_y", "rho axis", "{:.2f}"),
               ("density_mean_diagonal", "rho diagonal", "{:.2f}"),
               ("shock_offset_x", "shock z=0 [cm]", "{:+.3f}")],
    "taylor_impact_rz": [("final_length", "length [cm] (1.98)", "{:.4f}"),
                         ("contact_radius", "face radius [cm] (0.685)", "{:.4f}"),
                         ("max_plastic_strain", "max plastic strain", "{:.2f}")],
}


def _variants(seed, default, base_search: str = "refresh"):
    """(label, scene, neighbour search) rows from the seed-preset scene and the default scene.
    ``base_search``: the search of every seed-based row; with ``"hash_grid"`` (the same lists,
    at a lower cost where the full three-hop refresh is slow) the search row is left out."""
    from .materials import JohnsonCook, Solid
    from .scene import FreeSurface, ScalarViscosity, SwitchedTensorViscosity, TensorViscosity

    rows = [("seed" if base_search == "refresh" else "seed (cell-grid search: the same lists)", seed, base_search)]

    def variant(label, change, search=base_search):
        scene = copy.deepcopy(seed)
        if change(scene) is not False:
            scene.validate()
            rows.append((label, scene, search))

    if default.momentum != "direct":
        variant("eq. (1) momentum (paper's literal form)", lambda s: setattr(s, "momentum", "direct"))
    if seed.dim == 1 and isinstance(default.viscosity, ScalarViscosity):
        def hoop(s):
            if s.viscosity.hoop_factor == default.viscosity.hoop_factor:
                return False
            s.viscosity.hoop_factor = default.viscosity.hoop_factor
        variant(f"+ hoop factor {default.viscosity.hoop_factor:g}", hoop)
    if seed.dim > 1 and isinstance(default.viscosity, TensorViscosity) \
            and default.viscosity.transverse_factor is not None:
        def transverse(s):
            s.viscosity.transverse_factor = default.viscosity.transverse_factor
        variant(f"+ transverse factor {default.viscosity.transverse_factor:g}", transverse)
    if default.density_update != seed.density_update:
        variant(f"+ lattice density ({default.density_update})",
                lambda s: setattr(s, "density_update", default.density_update))
    if isinstance(default.viscosity, SwitchedTensorViscosity):
        variant("+ switched viscosity", lambda s: setattr(s, "viscosity", copy.deepcopy(default.viscosity)))
    plane = [bc for bc in default.boundary_conditions if bc.kind == "free_surface" and bc.plane_stress]
    if plane:
        def plane_stress(s):
            s.boundary_conditions = [FreeSurface(bc.body, plane_stress=True) if bc.kind == "free_surface" else bc
                                     for bc in s.boundary_conditions]
        variant("+ plane-stress surface", plane_stress)
    if any(isinstance(b.material, Solid) and isinstance(b.material.strength, JohnsonCook) for b in default.bodies):
        def johnson_cook(s):
            for body, ref in zip(s.bodies, default.bodies):
                body.material = copy.deepcopy(ref.material)
        variant("+ Johnson-Cook", johnson_cook)
    if (default.support_scale, default.boundary_support_scale) != (seed.support_scale, seed.boundary_support_scale):
        def support(s):
            s.support_scale, s.boundary_support_scale = default.support_scale, default.boundary_support_scale
        variant(f"+ two-shell support ({default.support_scale:g}/{default.boundary_support_scale:g})", support)
    if base_search == "refresh":
        variant("+ cell-grid search", lambda s: None, search="hash_grid")
    rows.append(("default (all of the above)", default, "hash_grid"))
    return rows


def _run_row(module, args, label, scene, search, device, max_wall=None):
    from .simulation import Simulation, SimulationFault

    t0 = time.perf_counter()
    row = {"variant": label, "momentum": scene.momentum, "support": scene.support_scale, "neighbor_search": search}
    try:
        sim = Simulation(scene, device=device, neighbor_search=search,
                         failure_path=os.path.join(args.output or "runs", f"ablation_{scene.name}_failed.h5"))
        t_run = time.perf_counter()
        if max_wall is None:
            result = sim.run()
        else:  # in twentieths of the run, stopping once the row has used its wall-clock allowance
            t_end = scene.t_end
            for k in range(1, 21):
                result = sim.run(until=t_end * k / 20.0)
                if time.perf_counter() - t0 > max_wall and k < 20:
                    row.update(status=f"stopped: wall-clock limit {max_wall:g} s at t = {sim.time_now():.4g} us, "
                                      f"step {sim.step_count()}", wall_s=time.perf_counter() - t0, metrics={})
                    return row
    except SimulationFault as exc:
        row.update(status=f"stopped: {', '.join(exc.info.get('reasons', ['fault']))} at step "
                          f"{exc.info.get('step')}, t = {exc.info.get('time', float('nan')):.4g} us",
                   wall_s=time.perf_counter() - t0, metrics={})
        return row
    metrics = module.analyse(sim, args)
    if "shock_radius_x" in metrics:
        metrics["shock_offset_x"] = metrics["shock_radius_x"] - metrics["shock_radius_exact"]
    e0, e1 = sim.initial_energy["total"], sim.energy_budget()["total"]
    row.update(status="ok", steps=sim.step_count(), time_us=result.time,
               wall_s=result.wall_run if max_wall is None else time.perf_counter() - t_run,
               n_motion=result.n_motion, n_stress=result.n_stress, energy_change=(e1 - e0) / e0 if e0 else math.nan,
               metrics={k: v for k, v in metrics.items() if isinstance(v, (int, float))})
    return row


def ablate(name: str, scene_values: dict | list[str] | None = None, device: str = "cpu", output: str | None = None,
           echo: bool = True, base_search: str = "refresh", max_wall: float | None = None,
           skip=()) -> dict:
    """Run the ablation rows of scene ``name`` with the scene parameters ``scene_values`` (a
    dict of field names, or command-line words as after ``wsph ablate SCENE``); returns the table."""
    from .methods import apply_method

    module = scene_module(name)
    if isinstance(scene_values, (list, tuple)):
        args = parse_flags(module, list(scene_values) + ["--quiet", "--no-plot"])
    else:
        args = arguments(module, **(scene_values or {}), quiet=True, no_plot=True)
    if output is not None:
        args.output = output
    passthrough = type(args).command_words({k: v for k, v in args.changed().items()
                                            if k not in ("quiet", "no_plot", "output")})
    default = module.build(args)
    seed = apply_method(default, "seed")
    rows = []
    columns = COLUMNS.get(default.name.split("_wall")[0].split("_rigid")[0], [("error", "error", "{:.4g}")])
    say = print if echo else (lambda *a, **k: None)
    variants = _variants(seed, default, base_search)
    say(f"ablate {default.name}: {len(variants)} rows, scene flags {' '.join(passthrough) or '(none)'}")
    for label, scene, search in variants:
        if any(text in label for text in skip):
            row = {"variant": label, "status": "not run (--skip)", "wall_s": 0.0, "metrics": {}}
            rows.append(row)
            say("  " + format_row(row, columns), flush=True)
            continue
        row = _run_row(module, args, label, scene, search, device, max_wall)
        rows.append(row)
        say("  " + format_row(row, columns), flush=True)
    table = {"scene": default.name, "passthrough": list(passthrough), "device": device, "base_search": base_search,
             "columns": [c[0] for c in columns], "rows": rows}
    return table


def format_row(row, columns) -> str:
    if row["status"] != "ok":
        return f"{row['variant']}: {row['status']} ({row['wall_s']:.1f} s)"
    vals = ", ".join(f"{title} {fmt.format(row['metrics'][key])}" for key, title, fmt in columns
                     if key in row["metrics"])
    return (f"{row['variant']}: {vals}, energy {100 * row['energy_change']:+.2f}%, {row['steps']} steps, "
            f"{row['wall_s']:.1f} s")


def markdown(table, command: str | None = None) -> str:
    """The table as markdown (one section per scene)."""
    name = table["scene"]
    columns = COLUMNS.get(name, [("error", "error", "{:.4g}")])
    columns = [c for c in columns if c[0] in table["columns"]] or columns
    first = next((r for r in table["rows"] if r["status"] == "ok"), None)
    lines = [f"### {name}", ""]
    if command:
        lines += [f"`{command}`", ""]
    if first is not None:
        lines += [f"{first['n_motion']} motion + {first['n_stress']} stress particles, to t = {first['time_us']:g} us, "
                  f"device {table['device']}; run time is the stepping wall clock on that device.", ""]
    head = ["variant"] + [c[1] for c in columns] + ["energy change", "steps", "run time [s]"]
    lines.append("| " + " | ".join(head) + " |")
    lines.append("|" + "---|" * len(head))
    for row in table["rows"]:
        if row["status"] != "ok":
            cells = [row["variant"], row["status"]] + [""] * (len(head) - 3) + [f"{row['wall_s']:.1f}"]
            lines.append("| " + " | ".join(cells) + " |")
            continue
        cells = [row["variant"]] + [fmt.format(row["metrics"][key]) if key in row["metrics"] else "" for key, _, fmt
                                    in columns]
        cells += [f"{100 * row['energy_change']:+.2f}%", str(row["steps"]), f"{row['wall_s']:.1f}"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


#: the top of docs/ablation.md (written when ``--markdown`` starts a new file)
HEADER = """# Ablation: what each of this project's replacements of the seed's choices buys

Generated by (each command writes its section; the first starts the file):

    wsph ablate noh_1d --markdown docs/ablation.md
    wsph ablate sedov_1d --markdown docs/ablation.md --append
    wsph ablate taylor_impact_rz --base-search hash_grid --max-wall 300 --markdown docs/ablation.md --append
    wsph ablate noh_rz --base-search hash_grid --max-wall 400 --resolution 50 --markdown docs/ablation.md --append

Each table starts from the seed preset (`--method seed`, docs/seed_method.md), switches on one
replacement at a time (the rest staying the seed's) and ends with the full default method. The
`eq. (1)` row goes the other way: the paper's literal momentum form in place of the preset's
compatible one. `--base-search hash_grid`: the seed-based rows use the cell-grid search, which
gives the same lists as the seed's refresh at a fraction of its cost in 2D (docs/seed_method.md).
`noh_rz` runs at 50 x 50 cells, half the seed's resolution: one seed-resolution run of the
preset took 592 s on the shared machine (docs/seed_method.md gives its numbers). Run times: CPU
backend on a 2-core machine shared with other jobs, so they compare rows of one table only
roughly. A row that stops on a guard says where. `--max-wall` runs each row in twentieths of its
end time (each piece lands exactly on its end, which adds a few steps and moves the last digits:
`wsph run taylor_impact_rz --method seed --neighbor-search hash_grid` gives the seed row's
figures in one piece, docs/seed_method.md).

Rows that stop: the Taylor row `+ switched viscosity` stops on a guard in the face's plastic
zone (a single run, host checks every 50 steps: at step 737, t = 12.6 us, a motion particle of
the upper rod has crossed the contact plane, z = -0.02 cm, and the free-surface stress
particles at the face's rim, r = 0.6 cm, z = 0.17 cm, carry plastic strains of 3.7-3.9). The
switch takes the viscosity out of isochoric plastic flow; with the seed's perfect plasticity
(no hardening) and the bare stress-free projection nothing else damps the rim's particle
motion there, which is the seed's own finding ("less viscous dissipation, allowing realistic
plastic flow, resulted in late time difficulty in the motion particle arrangement near the
interface", sec. 3.4). The switch is used with Johnson-Cook hardening and the plane-stress
surface in the default method. (An earlier version of this table left the row out: the
process then ended without a message, a blown-up run before the neighbour search clamped its
cell ranges; it now stops on the guard and says where.) The `eq. (1)` rows stop in the
multi-dimensional problems: the paper's momentum form is not the adjoint of its deformation
rate (docs/seed_method.md).

The Noh rows: docs/seed_method.md derives why the seed rows miss (RZ: eq. (4) heats the
converging inflow through its tangential and hoop rates, by `h0^2 F(R, R0)`, and the hot inflow
pushes the shock out; 1D: the isotropic `q` heats the hoop directions inside the shock, first
order in the spacing) and predicts the transverse-factor row from the same formula.
"""


def main(args, rest) -> int:
    """``wsph ablate SCENE [--output DIR] [--markdown PATH [--append]] [scene flags]``."""
    from .io.report import write_report
    from .params import UsageError
    from .scene import SceneError
    from .simulation import DeviceError

    out = args.output or os.path.join("runs", f"ablation_{args.scene}")
    try:
        table = ablate(args.scene, rest, device=args.device, output=out, base_search=args.base_search,
                       max_wall=args.max_wall, skip=args.skip or ())
    except (SceneError, DeviceError, UsageError) as exc:
        import sys

        print(f"error: {exc}", file=sys.stderr)
        return 2
    command = "wsph ablate " + " ".join([args.scene] + (["--base-search", args.base_search]
                                                        if args.base_search != "refresh" else [])
                                        + (["--max-wall", f"{args.max_wall:g}"] if args.max_wall else [])
                                        + (["--skip"] + [f'"{t}"' for t in args.skip] if args.skip else []) + list(rest))
    text = markdown(table, command)
    os.makedirs(out, exist_ok=True)
    write_report(os.path.join(out, f"ablation_{args.scene}.json"), table)
    with open(os.path.join(out, f"ablation_{args.scene}.md"), "w") as fh:
        fh.write(text)
    print(f"wrote {out}/ablation_{args.scene}.json and ablation_{args.scene}.md")
    if args.markdown:
        with open(args.markdown, "a" if args.append else "w") as fh:
            fh.write(("\n" if args.append else HEADER + "\n") + text)
        print(f"wrote {args.markdown}")
    print(text)
    return 0
