"""Pictures of results next to the exact solution (matplotlib, headless Agg backend)."""

from __future__ import annotations

import os


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(plt, fig, path: str) -> str:
    """Lay out ``fig``, write it to ``path`` (creating its folder), close it; returns ``path``."""
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def radial_profiles_plot(path: str, title: str, r, density, pressure, r_exact, exact: dict, exact_label: str,
                         shock_label: str, xmax: float, pressure_first: bool = False) -> str:
    """Density [g/cc] and pressure [Mbar] of a 1D run against an exact solution ``exact``
    (a dict with ``rho``, ``p`` at ``r_exact`` [cm] and ``shock_radius`` [cm], marked with
    ``shock_label``), plotted on ``[0, xmax]`` [cm]; ``pressure_first`` puts the pressure panel left."""
    panels = [("density [g/cc]", r, density, r_exact, exact["rho"]), ("pressure [Mbar]", r, pressure, r_exact,
                                                                        exact["p"])]
    if pressure_first:
        panels.reverse()
    rs = exact["shock_radius"]
    return profile_plot(path, title, panels, xlabel="r [cm]", exact_label=exact_label,
                        markers=[(rs, shock_label)], xlim=(0.0, xmax))


def profile_plot(path: str, title: str, panels, xlabel: str = "r [cm]", exact_label: str = "exact",
                 markers=(), xlim=None) -> str:
    """One row of panels; each panel is ``(ylabel, r, values, r_exact, exact)`` (exact may be None).

    ``markers``: ``(x, label)`` vertical reference lines drawn on every panel (e.g. the exact
    shock radius); ``xlim``: the region of interest ``(lo, hi)`` [cm].
    """
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(panels), figsize=(5.6 * len(panels), 4.2), squeeze=False)
    for ax, (ylabel, r, values, r_exact, exact) in zip(axes[0], panels):
        if exact is not None:
            ax.plot(r_exact, exact, "k-", lw=1.3, label=exact_label, zorder=1)
        ax.plot(r, values, "o", ms=2.5, mfc="none", mew=0.7, color="tab:red", label="wsph (stress particles)",
                zorder=2)
        for x, label in markers:
            ax.axvline(x, color="0.45", lw=0.8, ls="--", zorder=0)
            ax.annotate(label, (x, 0.97), xycoords=("data", "axes fraction"), xytext=(4, 0),
                        textcoords="offset points", fontsize=8, color="0.3", va="top")
        if xlim is not None:
            ax.set_xlim(*xlim)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8, framealpha=0.9)
    fig.suptitle(title, fontsize=10)
    return _save(plt, fig, path)


def convergence_plot(path: str, title: str, rows, xkey: str, ykey: str, xlabel: str, ylabel: str) -> str:
    """Log-log plot of ``rows`` (list of dicts) of ``ykey`` against ``xkey``."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.2, 4.0))
    x = [r[xkey] for r in rows]
    y = [r[ykey] for r in rows]
    ax.loglog(x, y, "o-")
    for r in rows:
        ax.annotate(f"{r['n_stress']}", (r[xkey], r[ykey]), fontsize=7, textcoords="offset points", xytext=(4, 4))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3, which="both")
    ax.set_title(title, fontsize=10)
    return _save(plt, fig, path)


def particles_and_rays_plot(path: str, title: str, positions, density, profiles, r_exact, exact,
                            xlabel: str = "x [cm]", ylabel: str = "y [cm]", shock_radius=None,
                            density_post=None, exact_label: str = "exact") -> str:
    """Left: particles coloured by density, framed on the shocked gas. Right: density along
    rays beside the exact profile.

    ``profiles`` is a list of ``(label, r, rho, direction)``: the ray's name, the distance from
    the centre [cm] and density [g/cc] of the particles near it, and its direction (drawn on
    the left panel). ``shock_radius`` [cm] frames both panels (2.2 and 3 shock radii) and is
    drawn as the exact shock; ``density_post`` tops the colour scale.
    """
    import numpy as np

    plt = _pyplot()
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(11.5, 4.8), gridspec_kw={"width_ratios": [1.0, 1.15]})
    vmax = 1.15 * density_post if density_post else None
    sc = ax0.scatter(positions[:, 0], positions[:, 1], c=density, s=4, cmap="viridis", vmin=0.0, vmax=vmax,
                     rasterized=True)
    fig.colorbar(sc, ax=ax0, label="density [g/cc]", extend="max" if vmax else "neither")
    frame = 2.2 * shock_radius if shock_radius else None
    colors = ("tab:red", "tab:orange", "tab:purple")
    if shock_radius:
        phi = np.linspace(0.0, 0.5 * np.pi, 100)
        ax0.plot(shock_radius * np.cos(phi), shock_radius * np.sin(phi), color="k", ls="--", lw=1.4)
        ax0.annotate("exact shock", (shock_radius * np.cos(1.2), shock_radius * np.sin(1.2)), xytext=(8, 4),
                     textcoords="offset points", fontsize=8, color="k",
                     bbox=dict(boxstyle="round,pad=0.2", fc="w", ec="none", alpha=0.85))
    profiles = [tuple(p) + (None,) * (4 - len(p)) for p in profiles]
    for (label, _, _, direction), color in zip(profiles, colors):
        if direction is None:  # not a ray (e.g. all particles against the distance)
            continue
        u = np.asarray(direction[:2], dtype=float)
        u = u / np.linalg.norm(u)
        reach = (frame or 1.0) * 1.5
        # rays along an axis lie on the frame: drawn wide so half of the line shows
        ax0.plot([0.0, reach * u[0]], [0.0, reach * u[1]], color=color, lw=3.0 if min(abs(u)) < 1e-12 else 1.2,
                 alpha=0.9, clip_on=True)
    if frame:
        ax0.set_xlim(0.0, frame)
        ax0.set_ylim(0.0, frame)
    ax0.set_aspect("equal")
    ax0.set_xlabel(xlabel)
    ax0.set_ylabel(ylabel)
    rays = any(p[3] is not None for p in profiles)
    ax0.set_title("stress particles" + (" near the centre (lines: the rays)" if rays else ""), fontsize=9)
    ax1.plot(r_exact, exact, "k-", lw=1.3, label=exact_label, zorder=1)
    for (label, r, rho, _), color, marker in zip(profiles, colors, "osd"):
        ax1.plot(r, rho, marker, ms=3, mfc="none", mew=0.7, color=color, label=label, zorder=2)
    if shock_radius:
        ax1.set_xlim(0.0, 3.0 * shock_radius)
    if density_post:
        ax1.set_ylim(0.0, 1.35 * density_post)
    ax1.set_xlabel("distance from the centre [cm]")
    ax1.set_ylabel("density [g/cc]")
    ax1.set_title("density along the rays" if rays else "density against the distance", fontsize=9)
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=8, loc="upper right", framealpha=0.9)
    fig.suptitle(title, fontsize=10)
    return _save(plt, fig, path)


def study_plot(path: str, name: str, rows, error_label: str, order: float | None) -> str:
    """``wsph study``: the error against the resolution (with first- and second-order slopes)
    and against the wall time, both log-log, ticks at the resolutions run."""
    import numpy as np
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10.5, 4.3))
    n = np.array([r["resolution"] for r in rows], dtype=float)
    err = np.array([r["error"] for r in rows], dtype=float)
    wall = np.array([r["wall_run_s"] for r in rows], dtype=float)
    ax = axes[0]
    ax.loglog(n, err, "o-", color="tab:red", label="wsph")
    if len(n) > 1:
        for p, style in ((1, "--"), (2, ":")):  # reference slopes through the first point
            ax.loglog(n, err[0] * (n / n[0]) ** (-p), style, color="0.4", lw=1.0, label=f"order {p} (error ~ N$^{{-{p}}}$)")
    ax.set_xlabel("resolution N (the scene's --resolution)")
    ax.set_xticks(n)
    ax.set_ylabel(error_label)
    ax.legend(fontsize=8, loc="lower left")
    ax.set_title("error against resolution" + (f" (observed order {order:.2f})" if order is not None else ""),
                 fontsize=10)
    ax = axes[1]
    ax.loglog(wall, err, "o-", color="tab:blue")
    for x, y, r in zip(wall, err, rows):
        ax.annotate(f"N = {r['resolution']}", (x, y), fontsize=8, textcoords="offset points", xytext=(5, 4))
    ax.set_xlabel("wall time of the run [s]")
    ax.set_ylabel(error_label)
    ax.set_title("error against cost", fontsize=10)
    plain = FuncFormatter(lambda v, _: f"{v:g}")
    for i, ax in enumerate(axes):
        ax.grid(alpha=0.3, which="both")
        if i == 1:  # plain numbers at 1, 2, 5 x 10^k: no overlapping minor labels
            ax.xaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
            ax.margins(x=0.15)
        ax.xaxis.set_major_formatter(plain)
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(plain)
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.tick_params(labelsize=8)
    fig.suptitle(f"wsph study {name}", fontsize=11)
    return _save(plt, fig, path)
