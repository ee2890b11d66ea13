"""Paper-like figures, drawn headlessly and saved reproducibly.

Figures are built on :class:`matplotlib.figure.Figure` with the Agg canvas, never
through pyplot, so they need no display and leave no global state. PNGs are
written without a software/date stamp, so that rerunning gives identical files.
"""
import matplotlib
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
import numpy as np

from .paths import absolute, output_dir, relative

__all__ = ["style", "new_figure", "save", "absolute", "STABLE", "UNSTABLE", "PUBLISHED", "fig2"]

STABLE, UNSTABLE, PUBLISHED = "tab:green", "tab:red", "black"

_STYLE = {"font.size": 9, "axes.grid": True, "grid.alpha": 0.3, "axes.titlesize": 9,
          "legend.fontsize": 8, "legend.frameon": False, "savefig.dpi": 150,
          "svg.hashsalt": "airfoil-delay"}


def style():
    """Context manager of the companion's rcParams; draw every figure inside it."""
    return matplotlib.rc_context(_STYLE)


def new_figure(ncols=1, nrows=1, width=7.0, height=3.0):
    """A Figure with its Agg canvas and a grid of axes (call inside :func:`style`)."""
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.subplots(nrows, ncols, squeeze=False)


def save(fig, name, paper_setting=True, setting=None):
    """Save ``fig`` as ``<name>.png`` in figures/ (or build/custom/ for other settings).

    Returns
    -------
    str
        The path written, relative to the project root.
    """
    path = output_dir("figures", paper_setting, {"figure": name, **(setting or {})}) / f"{name}.png"
    with matplotlib.rc_context(_STYLE):
        fig.savefig(path, metadata={"Software": None})
    return relative(path)


def _stability_dots(ax, V, values, real_parts, label=None):
    stable = real_parts < 0
    ax.plot(V[stable], values[stable], ".", ms=3, color=STABLE, label=label and f"{label}, stable")
    ax.plot(V[~stable], values[~stable], ".", ms=3, color=UNSTABLE,
            label=label and f"{label}, unstable")


def fig2(branches, V_f, omega_f, published=None):
    """Fig. 2: real parts (a) and angular frequencies (b) of modes I and II versus V.

    Parameters
    ----------
    branches : ModeBranches
        From :func:`airfoil_delay.mode_branches`.
    V_f, omega_f : float
        The computed flutter speed and frequency (marked by a dashed line).
    published : dict, optional
        Quoted values (``V_f``, ``omega_f``, ``omega_I0``, ``omega_II0``, ``re_I0``,
        ``re_II0``, ``V_cross``, ``omega_cross``) drawn as open circles.
    """
    with style():
        return _fig2(branches, V_f, omega_f, published)


def _fig2(branches, V_f, omega_f, published):
    fig, ((ax_re, ax_im),) = new_figure(ncols=2, width=7.5, height=3.2)
    for lam, name in ((branches.lambda_I, "mode I"), (branches.lambda_II, "mode II")):
        _stability_dots(ax_re, branches.V, lam.real, lam.real)
        _stability_dots(ax_im, branches.V, lam.imag, lam.real)
        k = int(np.argmin(np.abs(branches.V - branches.V[-1] * 0.92)))
        ax_im.annotate(name, (branches.V[k], lam.imag[k]), textcoords="offset points",
                       xytext=(0, 6), ha="center", fontsize=8)
    for ax in (ax_re, ax_im):
        ax.axvline(V_f, ls="--", lw=0.8, color="0.4")
        ax.set_xlabel("flow speed V (m/s)")
    ax_re.axhline(0.0, lw=0.8, color="0.2")
    ax_re.set_ylabel(r"real part $\Re(\lambda)$ (1/s)")
    ax_im.set_ylabel(r"angular frequency $\Im(\lambda)$ (rad/s)")
    ax_re.set_title("(a) real parts")
    ax_im.set_title("(b) angular frequencies")
    ax_re.annotate(f"$V_f$ = {V_f:.2f} m/s\n$\\omega_f$ = {omega_f:.2f} rad/s", (V_f, 0.0),
                   textcoords="offset points", xytext=(-8, 12), ha="right", fontsize=8)
    ax_re.plot([], [], ".", color=STABLE, label="stable")
    ax_re.plot([], [], ".", color=UNSTABLE, label="unstable")
    if published:
        p = published
        ax_re.plot([0, 0, p["V_f"]], [p["re_I0"], p["re_II0"], 0.0], "o", mfc="none",
                   color=PUBLISHED, label="paper (text, Sec. 2)")
        ax_im.plot([0, 0, p["V_f"], p["V_cross"]],
                   [p["omega_I0"], p["omega_II0"], p["omega_f"], p["omega_cross"]], "o",
                   mfc="none", color=PUBLISHED, label="paper (text, Sec. 2)")
        ax_im.legend(loc="lower right")
    ax_re.legend(loc="lower left")
    return fig
