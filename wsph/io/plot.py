"""Pictures of results next to the exact solution (matplotlib, headless Agg backend)."""

from __future__ import annotations

import os


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def profile_plot(path: str, title: str, panels, xlabel: str = "r [cm]") -> str:
    """One row of panels; each panel is ``(ylabel, r, values, r_exact, exact)`` (exact may be None)."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 4.0), squeeze=False)
    for ax, (ylabel, r, values, r_exact, exact) in zip(axes[0], panels):
        if exact is not None:
            ax.plot(r_exact, exact, "k-", lw=1.2, label="exact")
        ax.plot(r, values, ".", ms=3, color="tab:red", label="wsph stress particles")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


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
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def particles_and_rays_plot(path: str, title: str, positions, density, profiles, r_exact, exact,
                            xlabel: str = "x [cm]", ylabel: str = "y [cm]") -> str:
    """Left: particles coloured by density. Right: density along rays beside the exact profile.

    ``profiles`` is a list of ``(label, r, rho)``.
    """
    plt = _pyplot()
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(11.0, 4.6))
    sc = ax0.scatter(positions[:, 0], positions[:, 1], c=density, s=2, cmap="viridis")
    fig.colorbar(sc, ax=ax0, label="density [g/cc]")
    ax0.set_aspect("equal")
    ax0.set_xlabel(xlabel)
    ax0.set_ylabel(ylabel)
    ax1.plot(r_exact, exact, "k-", lw=1.2, label="exact")
    for (label, r, rho), marker in zip(profiles, ".x+"):
        ax1.plot(r, rho, marker, ms=3, label=label)
    ax1.set_xlabel("distance from the centre [cm]")
    ax1.set_ylabel("density [g/cc]")
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def study_plot(path: str, name: str, rows, error_label: str, order: float | None) -> str:
    """``wsph study``: the error against the resolution (with first- and second-order slopes)
    and against the wall time, both log-log, ticks at the resolutions run."""
    import numpy as np
    from matplotlib.ticker import NullFormatter, ScalarFormatter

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
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())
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
    for ax in axes:
        ax.grid(alpha=0.3, which="both")
        ax.tick_params(axis="x", labelrotation=0, labelsize=8)
    fig.suptitle(f"wsph study {name}", fontsize=11)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
