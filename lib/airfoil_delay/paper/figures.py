"""Paper-like figures, drawn headlessly and saved reproducibly.

Figures are built on :class:`matplotlib.figure.Figure` with the Agg canvas, never
through pyplot, so they need no display and leave no global state. PNGs are
written without a software/date stamp, so that rerunning gives identical files.
"""
import hashlib

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

from .paths import absolute, output_dir, relative, replacing

__all__ = ["style", "new_figure", "save", "SavedFigure", "fingerprint", "absolute", "STABLE",
           "UNSTABLE", "PUBLISHED", "response", "response_panel", "fig2"]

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


class SavedFigure(str):
    """The path a figure was written to (relative to the project root), with the
    fingerprint of what it plots (:func:`fingerprint`)."""

    def __new__(cls, path, fingerprint):
        self = super().__new__(cls, path)
        self.fingerprint = fingerprint
        return self


def fingerprint(fig, digits=4):
    """A short hash of the data a figure draws, rounded to ``digits`` significant digits.

    Every line, marker, collection, image and text of every axes enters, in drawing
    order; the style does not. Notebooks print it beside the path, so that nbval fails
    when what a figure shows changes, although it never compares images.
    """
    h = hashlib.sha256()

    def feed(values):
        a = np.asarray(values, dtype=float).ravel()
        h.update(",".join(f"{x:.{digits}g}" for x in a).encode())
        h.update(b";")

    for ax in fig.axes:
        for line in ax.get_lines():
            feed(line.get_xydata())
        for col in ax.collections:
            feed(col.get_offsets())
            if col.get_array() is not None:
                feed(col.get_array())
        for image in ax.get_images():
            feed(image.get_array())
        for text in [ax.title, ax.xaxis.label, ax.yaxis.label, *ax.texts]:
            h.update(text.get_text().encode())
    return h.hexdigest()[:12]


#: No software or date stamp, so that a rerun writes the same bytes.
PNG_METADATA = {"Software": None}
PDF_METADATA = {"Creator": None, "Producer": None, "CreationDate": None}


def save(fig, name, paper_setting=True, setting=None, folder=None):
    """Save ``fig`` as ``<name>.png`` (150 dpi) and ``<name>.pdf`` (vector) in figures/
    (or the run's folder in build/custom/ for other settings).

    Each file is written to a temporary name and renamed, so that an interrupted run
    leaves the previous figure or the new one, never half of one.

    Returns
    -------
    SavedFigure
        The path written, relative to the project root (a str), with ``.fingerprint``.
    """
    path = output_dir("figures", paper_setting, {"figure": name, **(setting or {})}, folder) / f"{name}.png"
    with matplotlib.rc_context(_STYLE):
        for target, metadata in ((path, PNG_METADATA), (path.with_suffix(".pdf"), PDF_METADATA)):
            with replacing(target) as tmp:
                fig.savefig(tmp, metadata=metadata, format=target.suffix[1:])
    return SavedFigure(relative(path), fingerprint(fig))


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


ORDER_COLOURS = {3: "tab:blue", 4: "tab:orange", 5: "tab:purple", 6: "tab:red", 7: "tab:brown"}


def fig3(data, zoom=None, title=None, published=None):
    """Fig. 3: frontier tau(omega), Taylor branches and predictions, (a) global, (b) zoom.

    Parameters
    ----------
    data : studies.Fig3Data
    zoom : ((tau_lo, tau_hi), (omega_lo, omega_hi)), optional
        Window of panel (b); by default around the exact crossing.
    title : str, optional
    published : dict, optional
        ``{order: (tau_c, omega_c)}`` printed by the paper, drawn as open squares
        labelled "paper".
    """
    with style():
        fig, ((ax_a, ax_b),) = new_figure(ncols=2, width=8.0, height=4.4)
        tx, wx = data.tau_exact, data.omega_exact
        if zoom is None:
            zoom = ((tx * 0.95, tx * 1.04), (wx * 0.96, wx * 1.04))
        for ax in (ax_a, ax_b):
            for p, (t, w) in data.taylor.items():
                ax.plot(t, w, ".", ms=1.2, color=ORDER_COLOURS.get(p, "0.5"))
            if data.tau_phase is not None:  # drawn under the paper's; visible where they differ
                ax.plot(_break_jumps(data.tau_phase), data.omega, "-", lw=2.0, color="0.8",
                        label=r"$\tau(\omega)$, phase reading")
            ax.plot(data.tau_frontier, data.omega, "-", lw=1.2, color="black",
                    label=r"$\tau(\omega)$, frequency sweep (paper's reading)")
            taus_x = data.taus[::4][: data.exact.shape[0]]
            for k in range(data.exact.shape[1]):
                branch = data.exact[:, k]
                if branch[0].imag > 0:
                    ax.plot(taus_x, branch.imag, "-", lw=0.8, color="tab:green",
                            label="exact primary roots" if k == 0 else None)
            for p, r in data.predictions.items():
                if r is not None:
                    ax.plot(r.tau_c, r.omega_c, "+", ms=9, mew=1.5, color=ORDER_COLOURS.get(p, "0.5"))
            for p, (t, w) in (published or {}).items():
                ax.plot(t, w, "s", ms=6, mfc="none", mew=1.0, color=ORDER_COLOURS.get(p, "0.5"))
            ax.plot(tx, wx, "x", ms=7, color="black", label=r"exact $(\tau_c, \omega_c)$")
            ax.plot(np.zeros_like(data.omega_0), data.omega_0, "o", mfc="none", color="black")
            ax.set_xlabel(r"time delay $\tau$ (s)")
            ax.set_ylabel(r"angular frequency $\omega$ (rad/s)")
        ax_a.set_xlim(0, data.taus[-1])
        ax_a.set_ylim(0, data.omega[-1])
        ax_b.set_xlim(*zoom[0])
        ax_b.set_ylim(*zoom[1])
        ax_b.ticklabel_format(axis="x", style="plain", useOffset=False)
        ax_b.xaxis.set_major_locator(MaxNLocator(4))
        ax_a.set_title("(a) global view" if title is None else f"(a) {title}")
        ax_b.set_title(r"(b) zoom on the detection of $(\tau_c, \omega_c)$")
        for p in data.taylor:  # legend entries at a readable size (the data dots are tiny)
            ax_a.plot([], [], ".", ms=5, color=ORDER_COLOURS.get(p, "0.5"), label=f"Taylor order {p}")
        ax_a.plot([], [], "+", color="0.3", ms=6, label="hybrid prediction (colour: order)")
        if published:
            ax_a.plot([], [], "s", mfc="none", color="0.3", ms=5, label=r"paper (printed $\tau_c, \omega_c$)")
        ax_a.plot([], [], "o", mfc="none", color="black", ms=5, label=r"poles at $\tau = 0$")
        fig.legend(*ax_a.get_legend_handles_labels(), loc="outside lower center", ncols=3, fontsize=7)
    return fig


def _proxy(line, ms=5):
    """A legend handle like ``line`` with a marker of readable size."""
    return Line2D([], [], linestyle=line.get_linestyle(), marker=line.get_marker(), ms=ms,
                  color=line.get_color(), mfc=line.get_markerfacecolor())


def _break_jumps(tau):
    """Insert gaps where the frontier jumps (phase wrap-around), so no line joins them."""
    tau = np.array(tau, dtype=float)
    step = np.abs(np.diff(tau))
    jumps = np.nonzero(step > 20 * np.median(step))[0]
    tau[jumps] = np.nan
    return tau


def fig5(data, labels=("mode I", "mode II"), title=None):
    """Fig. 5: the two primary eigenvalues in the complex plane as tau goes 0 -> tau_max."""
    with style():
        fig, ((ax,),) = new_figure(width=5.0, height=3.8)
        for k, (name, marker) in enumerate(zip(labels, ("s", "o"))):
            lam = data.taylor[:, k]
            stable = lam.real < 0
            ax.plot(lam.real[stable], lam.imag[stable], ".", ms=3, color=STABLE)
            ax.plot(lam.real[~stable], lam.imag[~stable], ".", ms=3, color=UNSTABLE)
            ax.plot(data.exact[:, k].real, data.exact[:, k].imag, "-", lw=0.8, color="black",
                    label="exact roots of Eq. (24)" if k == 0 else None)
            ax.plot(lam.real[0], lam.imag[0], marker, mfc="none", color="black", ms=7)
            ax.plot(lam.real[-1], lam.imag[-1], marker, color="black", ms=5)
            ax.annotate(name, (lam.real[0], lam.imag[0]), textcoords="offset points",
                        xytext=(6, -10), fontsize=8)
        ax.axvline(0.0, lw=0.8, color="0.2")
        ax.plot([], [], ".", color=STABLE, label=f"Taylor order {data.order}, stable")
        ax.plot([], [], ".", color=UNSTABLE, label=f"Taylor order {data.order}, unstable")
        ax.set_xlabel(r"real part $\Re(\lambda)$ (1/s)")
        ax.set_ylabel(r"imaginary part $\Im(\lambda)$ (rad/s)")
        ax.set_title(title or fr"$\tau$ from 0 (open) to {data.taus[-1]:g} s (filled)")
        ax.legend(loc="upper left", fontsize=7)
    return fig


CASE_COLOURS = {1: "tab:blue", 2: "tab:orange", 3: "tab:green", 4: "tab:purple"}


def fig6(data, published=None):
    """Fig. 6: (a) LQR poles over V for each weighting, (b) (tau_c, omega_c) over V.

    ``published``: ``{"poles": complex poles, "tau": ..., "omega": ...}`` that the paper
    tabulates for case 1 (Tables 5 and 6), drawn as black x labelled "paper".
    """
    with style():
        fig, ((ax_a, ax_b),) = new_figure(ncols=2, width=8.5, height=4.4)
        for case in data.cases:
            col = CASE_COLOURS.get(case, "0.5")
            for k in range(2):
                lam = data.poles[case][:, k]
                ax_a.plot(lam.real, lam.imag, "+", ms=4, color=col, label=f"case {case}" if k == 0 else None)
                for z, tag in ((lam[0], "I"), (lam[-1], "F")):
                    ax_a.annotate(tag, (z.real, z.imag), fontsize=6, color=col,
                                  textcoords="offset points", xytext=(2, 2))
            h, x = data.hybrid[case], data.exact[case]
            ax_b.plot(h[:, 0], h[:, 1], "+", ms=5, color=col, label=f"case {case}, hybrid")
            ax_b.plot(x[:, 0], x[:, 1], "-", lw=0.8, color=col)
            for row, tag in ((h[0], "I"), (h[-1], "F")):
                ax_b.annotate(tag, (row[0], row[1]), fontsize=6, color=col,
                              textcoords="offset points", xytext=(2, 2))
        for k in range(2):
            u = data.uncontrolled[:, k]
            ax_a.plot(u.real, u.imag, "o", ms=3, mfc="none", color=UNSTABLE,
                      label="uncontrolled" if k == 0 else None)
        ax_a.axvline(0.0, lw=0.8, color="0.2")
        ax_a.set_xlabel(r"real part (1/s)")
        ax_a.set_ylabel(r"imaginary part (rad/s)")
        ax_a.set_title(f"(a) poles, V = {data.speeds[0]:g}-{data.speeds[-1]:g} m/s")
        if published:
            p = np.asarray(published["poles"])
            ax_a.plot(p.real, p.imag, "x", ms=3, mew=0.6, color=PUBLISHED, label="paper, Table 5 (case 1)")
            ax_b.plot(published["tau"], published["omega"], "x", ms=3, mew=0.6, color=PUBLISHED,
                      label="paper, Table 6 (case 1)")
        ax_b.plot([], [], "-", color="0.3", lw=0.8, label="exact (lines)")
        ax_b.plot([], [], " ", label=f"I, F: first and last speed ({data.speeds[0]:g}, {data.speeds[-1]:g} m/s)")
        ax_b.set_xlabel(r"critical time delay $\tau_c$ (s)")
        ax_b.set_ylabel(r"angular frequency $\omega_c$ (rad/s)")
        ax_b.set_title(r"(b) $(\tau_c, \omega_c)$")
        handles, labels = [], []  # one legend below both panels, off the data
        for ax in (ax_a, ax_b):
            for h, label in zip(*ax.get_legend_handles_labels()):
                handles.append(h)
                labels.append(label)
        fig.legend(handles, labels, loc="outside lower center", ncols=4, fontsize=7)
    return fig


def response_panel(ax, sim, label):
    """Draw one response of the airfoil (h in mm, alpha in mrad) on ``ax``, titled ``label``."""
    ax.plot(sim.t, 1e3 * sim.y[:, 0], lw=0.8, color="tab:blue", label=r"$h$ (mm)")
    ax.plot(sim.t, 1e3 * sim.y[:, 1], lw=0.8, color="tab:orange", label=r"$\alpha$ (mrad)")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel(r"$h$ (mm), $\alpha$ (mrad)")
    ax.set_title(label)


def response(sim, title=None):
    """A figure of one :class:`~airfoil_delay.simulation.Simulation` of the airfoil: h and
    alpha, and beside them the control effort u(t) when the simulation holds it.

    Examples
    --------
    >>> from airfoil_delay import design_lqr, simulate
    >>> d = design_lqr(30.0)
    >>> fig = response(simulate(*d.system, 0.02, 1.0, G=d.G), "V = 30 m/s, tau = 0.02 s")
    >>> len(fig.axes)
    2
    """
    with style():
        fig, axes = new_figure(ncols=1 if sim.u is None else 2, width=7.0, height=2.8)
        response_panel(axes[0, 0], sim, title or f"tau = {sim.tau:.5f} s")
        axes[0, 0].legend(loc="upper right", fontsize=7)
        if sim.u is not None:
            ax = axes[0, 1]
            for j in range(sim.u.shape[1]):
                ax.plot(sim.t, sim.u[:, j], lw=0.8, label=f"$u_{j + 1}$")
            ax.set_xlabel("time t (s)")
            ax.set_ylabel("control effort u (acceleration units)")
            ax.set_title(r"$u(t) = -G\,y(t - \tau)$")
            ax.legend(loc="upper right", fontsize=7)
    return fig


def fig4(data, names=("(a)", "(b)"), suptitle=None, published=None):
    """Fig. 4 (and each half of Fig. 11): responses at tau_c (1 - chi) and tau_c (1 + chi).

    ``published``: the frequency the paper quotes for the response above tau_c (rad/s).
    """
    with style():
        fig, ((ax_a, ax_b),) = new_figure(ncols=2, width=8.0, height=3.6)
        _fig4_panels(ax_a, ax_b, data, names, published)
        if suptitle:
            fig.suptitle(suptitle, fontsize=9)
        fig.legend(*ax_a.get_legend_handles_labels(), loc="outside lower center", ncols=2, fontsize=7)
    return fig


def _fig4_panels(ax_a, ax_b, data, names, published=None):
    for ax, sim, meas, root, name, sign in (
            (ax_a, data.below, data.measured_below, data.root_below, names[0], "-"),
            (ax_b, data.above, data.measured_above, data.root_above, names[1], "+")):
        # the measurements go in the title, off the traces
        response_panel(ax, sim, fr"{name} $\tau = \tau_c(1 {sign} \chi)$ = {sim.tau:.5f} s" "\n"
                       f"measured {meas.sigma:+.3f} 1/s, {meas.omega:.2f} rad/s"
                       + (f" (paper ≈ {published:g} rad/s)" if published and sign == "+" else "") + "\n"
                       f"rightmost root {root.real:+.3f} 1/s, {root.imag:.2f} rad/s")
        ax.title.set_fontsize(7)


def fig11(plus, minus, published=None):
    """Fig. 11: (a, b) case 30+ and (c, d) case 30-, below and above tau_c.

    ``published``: ``{"+": omega, "-": omega}``, the frequencies the paper quotes (rad/s).
    """
    published = published or {}
    with style():
        fig, ((a, b), (c, d)) = new_figure(ncols=2, nrows=2, width=8.0, height=7.0)
        _fig4_panels(a, b, plus, ("(a) 30+", "(b) 30+"), published.get("+"))
        _fig4_panels(c, d, minus, ("(c) 30-", "(d) 30-"), published.get("-"))
        fig.legend(*a.get_legend_handles_labels(), loc="outside lower center", ncols=2, fontsize=7)
    return fig


GROUP_COLOURS = {1: "tab:red", -1: "tab:blue"}


def fig7(data, published=None):
    """Fig. 7: tau_c and Delta omega_c for the perturbed placements, (a) as computed
    with numpy's SVD bases, (b) with the bases randomly rotated."""
    with style():
        fig, ((ax_a, ax_b),) = new_figure(ncols=2, width=8.0, height=3.4)
        for ax, kind, title in ((ax_a, "deterministic", "(a) SVD bases as returned"),
                                (ax_b, "rotated", "(b) SVD bases randomly rotated")):
            g = data.groups(kind)
            for sign, name in ((1, r"$\Delta\omega_c > 0$ (V+)"), (-1, r"$\Delta\omega_c < 0$ (V-)")):
                sel = g == sign
                ax.plot(data.tau_c[kind][sel], data.delta_omega(kind)[sel], "o", ms=3, mfc="none",
                        color=GROUP_COLOURS[sign], label=f"{name}: {sel.sum()}")
            if published:
                ax.plot(published["tau"], published["domega"], "k+", ms=8, label="paper, Table 9 (order 6)")
            ax.axhline(0.0, lw=0.8, color="0.3")
            ax.set_xlabel(r"critical time delay $\tau_c$ (s)")
            ax.set_ylabel(r"$\Delta\omega_c = (\omega_c - \omega_0)/\omega_0$")
            ax.set_title(title)
            ax.legend(loc="lower right", fontsize=7)
    return fig


def fig8(R, groups):
    """Fig. 8: the correlation r_ab (Eq. 28) of the gains, ordered by group."""
    order = np.argsort(-np.asarray(groups), kind="stable")
    with style():
        fig, ((ax,),) = new_figure(width=4.6, height=4.0)
        im = ax.imshow(R[np.ix_(order, order)], cmap="copper", origin="lower")
        ax.grid(False)
        fig.colorbar(im, ax=ax, label=r"$r_{ab}$")
        n_plus = int(np.sum(np.asarray(groups) > 0))
        ax.axhline(n_plus - 0.5, color="white", lw=0.6)
        ax.axvline(n_plus - 0.5, color="white", lw=0.6)
        ax.set_xlabel("simulation b (V+ first, then V-)")
        ax.set_ylabel("simulation a")
    return fig


def fig12(data, published=None):
    """Fig. 12: (a) (tau_c, omega_c) of both families over V, (b) correlation of their gains.

    ``published``: ``{"+": (tau, omega), "-": (tau, omega)}`` drawn as +, if given.
    """
    speeds, own, R, labels = data.speeds, data.families, data.R, data.labels
    with style():
        fig, ((ax_a, ax_b),) = new_figure(ncols=2, width=8.5, height=3.8)
        for sign, marker in (("+", "o"), ("-", "s")):
            t, w = own[sign]
            ax_a.plot(t, w, marker, ms=4, mfc="none", color=GROUP_COLOURS[1 if sign == "+" else -1],
                      label=f"V{sign}, computed")
            if published:
                tp, wp = published[sign]
                ax_a.plot(tp, wp, "k+", ms=6, label="paper, Table 11" if sign == "+" else None)
        ax_a.set_xlabel(r"critical time delay $\tau_c$ (s)")
        ax_a.set_ylabel(r"angular frequency $\omega_c$ (rad/s)")
        ax_a.set_title(f"(a) V = {speeds[0]:g}-{speeds[-1]:g} m/s")
        ax_a.legend(loc="lower right", fontsize=7)
        im = ax_b.imshow(R, cmap="copper", origin="lower")
        ax_b.grid(False)
        fig.colorbar(im, ax=ax_b, label=r"$r_{ab}$")
        every = [k for k, label in enumerate(labels) if int(label[:-1]) % 5 == 0]  # 25, 30, 35 m/s
        ax_b.set_xticks(every, [labels[k] for k in every], rotation=90, fontsize=7)
        ax_b.set_yticks(every, [labels[k] for k in every], fontsize=7)
        ax_b.set_xlabel("gain (speed in m/s, family)")
        ax_b.set_title("(b) correlation of the gains")
    return fig


def fig13(data):
    """Fig. 13: (tau_c, omega_c) of the parametric study, coloured by gamma."""
    colours = {-0.5: "black", -1.0: "tab:red", -2.0: "tab:blue"}
    with style():
        fig, ((ax,),) = new_figure(width=6.0, height=4.2)
        for g in np.unique(data.gamma)[::-1]:
            sel = data.gamma == g
            ax.plot(data.tau_c[sel], data.omega_c[sel], ".", ms=1.5, color=colours.get(g, "0.5"),
                    label=fr"$\gamma$ = {g:g} ({sel.sum()} cases)")
        ax.plot(data.hybrid_tau, data.omega_c[data.sample], "o", ms=4, mfc="none", color="tab:green",
                label="hybrid predictor (checked sample)")
        ax.set_xlabel(r"critical time delay $\tau_c$ (s)")
        ax.set_ylabel(r"angular frequency $\omega_c$ (rad/s)")
        handles, labels = ax.get_legend_handles_labels()  # markers at one readable size, off the data
        fig.legend([_proxy(h) for h in handles], labels, loc="outside lower center", ncols=2, fontsize=7)
    return fig
