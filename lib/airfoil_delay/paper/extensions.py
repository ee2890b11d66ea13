"""Beyond the paper: questions its results lead to, numbered from 30.

An extension is an :class:`~airfoil_delay.paper.items.Item` of kind ``"extension"``:
declared here once, with its notebook; the tests run and check it as they do the
paper's items, and it is not counted among the paper's results.
"""
import dataclasses

import numpy as np
from matplotlib.lines import Line2D

from ..delay import delay_margin_exact, frequency_sweep
from ..families import placement_families
from ..hybrid import critical_delay_hybrid
from ..lqr import design_lqr
from ..model import AERO_NAMES, flutter_speed, mode_branches, state_space
from ..placement import paper_poles
from ..simulation import simulate
from ..tracking import track_eigenvalues
from ..unsteady import controlled_delay_margin, delayed_loop, unsteady_roots
from . import figures, literature
from .items import Item
from .results import params_of

__all__ = ["ITEMS", "MarginMethods", "margin_methods", "UnsteadyFlutter", "unsteady_flutter",
           "UnsteadyMargins", "unsteady_margins"]

#: The delay-margin methods compared by :func:`margin_methods`, in the order drawn.
METHODS = ("pencil", "sweep", "hybrid")


@dataclasses.dataclass(frozen=True)
class MarginMethods:
    """One delay margin by three methods over the speeds.

    ``margins[method]`` is a list of :class:`~airfoil_delay.system.DelayMargin`, one per
    speed of ``speeds``: the exact matrix pencil, the frequency sweep (Eqs. 22-25) and
    the hybrid predictor (Sec. 3.2.3, the lowest order of 3-6 meeting eps).
    """

    speeds: np.ndarray
    margins: dict

    def tau_c(self, method):
        return np.array([m.tau_c for m in self.margins[method]])

    def relative_gap(self, method):
        """``(tau_c(method) - tau_c(pencil)) / tau_c(pencil)`` per speed."""
        exact = self.tau_c("pencil")
        return (self.tau_c(method) - exact) / exact

    def rows(self):
        return [{"V": float(V), **{f"tau_c_{k}": self.margins[k][i].tau_c for k in METHODS},
                 **{f"omega_c_{k}": self.margins[k][i].omega_c for k in METHODS}}
                for i, V in enumerate(self.speeds)]


def margin_methods(speeds, weighting=1, params=None):
    """:class:`MarginMethods` of the LQR controllers of ``weighting`` at ``speeds``."""
    speeds = np.asarray(speeds, dtype=float)
    margins = {k: [] for k in METHODS}
    for V in speeds:
        system = design_lqr(V, weighting, params).system
        margins["pencil"].append(delay_margin_exact(*system))
        margins["sweep"].append(frequency_sweep(*system).margin())
        margins["hybrid"].append(critical_delay_hybrid(*system).margin())
    return MarginMethods(speeds, margins)


def _methods_data(V_min, V_max, V_step, weighting, airfoil):
    return margin_methods(np.arange(V_min, V_max + V_step / 2, V_step), weighting, params_of(airfoil))


#: Relative gaps below this are rounding, not a side of the exact margin.
ROUNDING = 1e-12


def _methods_summary(run):
    data = run.data
    lines = []
    for k in ("sweep", "hybrid"):
        gap = data.relative_gap(k)
        worst = int(np.argmax(np.abs(gap)))
        if abs(gap[worst]) < ROUNDING:
            lines.append(f"{k}: agrees with the exact margin to rounding (< {ROUNDING:.0e}) at every speed")
            continue
        above = int(np.sum(gap > ROUNDING))
        lines.append(f"{k}: largest |tau_c - exact| / exact = {abs(gap[worst]):.1e} at V = "
                     f"{data.speeds[worst]:g} m/s; above the exact margin (unsafe side) at {above} "
                     f"of {gap.size} speeds")
    return "\n".join(lines)


def _methods_table(run):
    data = run.data
    lines = ["  V (m/s)  tau_c pencil (s)  sweep (s)  hybrid (s)  omega_c pencil (rad/s)"]
    for r in data.rows():
        lines.append(f"{r['V']:9.0f}  {r['tau_c_pencil']:16.4f}  {r['tau_c_sweep']:9.4f}  "
                     f"{r['tau_c_hybrid']:10.4f}  {r['omega_c_pencil']:22.2f}")
    return "\n".join(lines)


def _methods_figure(run):
    data = run.data
    with figures.style():
        fig, ax = figures.new_figure(ncols=2, width=7.0, height=3.1)
        a, b = ax[0]
        fig.suptitle(f"LQR ({figures.weighting_label(run.values['weighting'])}) at each speed", fontsize=9)
        for k, marker in zip(METHODS, ("-", "o", "+")):
            a.plot(data.speeds, data.tau_c(k), marker, ms=4, label=k, fillstyle="none")
        a.set_xlabel("V (m/s)")
        a.set_ylabel(r"$\tau_c$ (s)")
        a.legend()
        for k, marker in (("sweep", "o"), ("hybrid", "+")):
            gap = data.relative_gap(k)  # rounding-level gaps drawn as 0: their digits are noise
            b.plot(data.speeds, 100 * np.where(np.abs(gap) < ROUNDING, 0.0, gap), marker, ms=4, label=k,
                   fillstyle="none")
        b.axhline(0.0, color="black", lw=0.8)
        b.set_xlabel("V (m/s)")
        b.set_ylabel(r"$(\tau_c - \tau_c^{\rm exact}) / \tau_c^{\rm exact}$ (%)")
        b.set_title(f"gaps below {ROUNDING:.0e} (rounding) drawn as 0", fontsize=8)
        b.legend()
    return fig


# --- 31: flutter under three aerodynamic models ---------------------------------------------

#: How each model is drawn: line style and label.
AERO_STYLE = {"quasi-steady": ("-", "quasi-steady, C = 1 (the paper)", "C0"),
              "jones": ("--", "R. T. Jones' two-lag C", "C1"),
              "theodorsen": (":", "exact C(k), Theodorsen", "C2")}


@dataclasses.dataclass(frozen=True)
class UnsteadyFlutter:
    """Flutter of the uncontrolled airfoil on each aerodynamic model.

    ``flutter[aero] = (V_f, omega_f)``; ``roots[aero]`` the two oscillatory roots (modes I
    and II, followed by continuity) at each speed of ``speeds``, (N, 2) complex.
    """

    speeds: np.ndarray
    flutter: dict
    roots: dict
    b: float
    literature: tuple = ()

    def rows(self):
        """The airfoil's flutter on each model, then each published case of ``literature``
        (:mod:`airfoil_delay.paper.literature`, reduced units)."""
        own = [{"case": "airfoil", "aero": a, "V_f": V, "omega_f": w, "k_f": w * self.b / V}
               for a, (V, w) in self.flutter.items()]
        return own + [r for c in self.literature for r in c.rows()]


def unsteady_flutter(speeds, params=None):
    """:class:`UnsteadyFlutter` over ``speeds`` (m/s, > 0, increasing)."""
    speeds = np.asarray(speeds, dtype=float)
    flutter = {a: flutter_speed(params, aero=a) for a in AERO_NAMES}
    roots = {}
    for a in ("quasi-steady", "jones"):
        br = mode_branches(speeds, params, a)
        roots[a] = np.column_stack([br.lambda_I, br.lambda_II])
    roots["theodorsen"] = track_eigenvalues(unsteady_roots(speeds, params))
    checks = tuple(literature.check(c) for c in literature.cases())
    return UnsteadyFlutter(speeds, flutter, roots, params_of(params).b, checks)


def _flutter_data(V_max, V_step, airfoil):
    return unsteady_flutter(np.arange(V_step, V_max + V_step / 2, V_step), params_of(airfoil))


def _flutter_summary(run):
    data = run.data
    lines = []
    for a, (V, w) in data.flutter.items():
        lines.append(f"{a:>12}: V_f = {V:.2f} m/s, omega_f = {w:.2f} rad/s, k_f = {w * data.b / V:.3f}"
                     f"{_gap_text(data.flutter, a, 1)}")
    return "\n".join(lines)


def _gap_text(flutter, aero, decimals):
    """``aero``'s gap from the exact model, as printed beside its flutter point."""
    if aero == "theodorsen":
        return ""
    dv, dw = literature.flutter_gap(flutter, aero)
    return f"  ({100 * dv:+.{decimals}f} % in V_f, {100 * dw:+.{decimals}f} % in omega_f against the exact model)"


def _flutter_literature(run):
    """Each published case: the source's model against the printed value, and every model's
    gap from the exact one on that section."""
    blocks = []
    for c in run.data.literature:
        lines = [str(c)]
        for a, (V, w) in c.flutter.items():
            lines.append(f"  {a:>12}: V_f = {V:.4f} b omega_alpha, omega_f = {w:.4f} omega_alpha"
                         f"{_gap_text(c.flutter, a, 2)}")
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)


def _flutter_figure(run):
    data = run.data
    with figures.style():
        fig, ax = figures.new_figure(ncols=2, width=7.5, height=3.3)
        a, b = ax[0]
        for aero, (ls, label, _) in AERO_STYLE.items():
            r = data.roots[aero]
            V_f, omega_f = data.flutter[aero][:2]
            for m, color in ((0, "C0"), (1, "C3")):
                a.plot(data.speeds, r[:, m].real, ls, color=color)
                b.plot(data.speeds, r[:, m].imag, ls, color=color)
            a.plot(V_f, 0.0, "k|", ms=8)
            a.plot([], [], ls, color="0.3", label=f"{label}: $V_f$ = {V_f:.2f} m/s, $\\omega_f$ = {omega_f:.2f} rad/s")
        a.axhline(0.0, color="black", lw=0.8)
        a.set_xlabel("flow speed V (m/s)")
        a.set_ylabel(r"Re $\lambda$ (1/s)")
        a.set_title(r"(a) real parts ($|$: $V_f$)")
        b.set_xlabel("flow speed V (m/s)")
        b.set_ylabel(r"Im $\lambda$ (rad/s)")
        b.set_title("(b) angular frequencies")
        handles, labels = a.get_legend_handles_labels()
        handles += [Line2D([], [], color="C0"), Line2D([], [], color="C3")]
        labels += ["mode I", "mode II"]
        fig.legend(handles, labels, loc="outside lower center", ncols=2, fontsize=7)
    return fig


# --- 32: the paper's controllers on the unsteady plant ------------------------------------------


@dataclasses.dataclass(frozen=True)
class UnsteadyMargins:
    """Critical delays of controllers designed on the quasi-steady model, on each plant.

    ``margins[aero]`` lists a :class:`~airfoil_delay.system.DelayMargin` per speed for the
    LQR controllers of ``weighting``; ``families[aero] = {"+": ..., "-": ...}`` those of the
    two placement families (Sec. 4.3) at ``V_families``.
    """

    speeds: np.ndarray
    margins: dict
    V_families: float
    families: dict
    responses: dict

    def tau_c(self, aero):
        return np.array([m.tau_c for m in self.margins[aero]])

    def ratio(self, aero):
        """tau_c on ``aero`` over tau_c on the quasi-steady model (the design model)."""
        return self.tau_c(aero) / self.tau_c("quasi-steady")

    def rows(self):
        return [{"V": float(V), **{f"tau_c_{a}": self.margins[a][i].tau_c for a in AERO_NAMES},
                 **{f"omega_c_{a}": self.margins[a][i].omega_c for a in AERO_NAMES}}
                for i, V in enumerate(self.speeds)]


def unsteady_margins(speeds, weighting=1, V_families=30.0, params=None):
    """:class:`UnsteadyMargins` of the paper's controllers (designed with C = 1) on each model."""
    speeds = np.asarray(speeds, dtype=float)
    margins = {a: [] for a in AERO_NAMES}
    for V in speeds:
        G = design_lqr(V, weighting, params).G
        for a in AERO_NAMES:
            margins[a].append(controlled_delay_margin(V, G, params, a))
    A, B = state_space(V_families, params)
    fam = placement_families(A, B, paper_poles(A, -1.0))
    families = {a: {sign: controlled_delay_margin(V_families, r.G, params, a)
                    for sign, r in (("+", fam.plus), ("-", fam.minus))} for a in AERO_NAMES}
    # time responses on the finite-state plant, the LQR gain at V_families, 5 % below and above its tau_c there
    G = design_lqr(V_families, weighting, params).G
    loop = delayed_loop(V_families, G, params, "jones")
    tau_c = delay_margin_exact(*loop).tau_c
    responses = {f: simulate(*loop, f * tau_c, 2.0) for f in (0.95, 1.05)}
    return UnsteadyMargins(speeds, margins, float(V_families), families, responses)


def _margins_data(V_min, V_max, V_step, weighting, V_families, airfoil):
    return unsteady_margins(np.arange(V_min, V_max + V_step / 2, V_step), weighting, V_families,
                            params_of(airfoil))


def _margins_table(run):
    data = run.data
    lines = ["  V (m/s)  tau_c quasi-steady (s)  Jones (s)  exact (s)  exact / quasi-steady"]
    for r, q in zip(data.rows(), data.ratio("theodorsen")):
        lines.append(f"{r['V']:9.0f}  {r['tau_c_quasi-steady']:22.4f}  {r['tau_c_jones']:9.4f}  "
                     f"{r['tau_c_theodorsen']:9.4f}  {q:20.3f}")
    return "\n".join(lines)


def _margins_summary(run):
    data = run.data
    lines = []
    for a in ("jones", "theodorsen"):
        q = data.ratio(a)
        unsafe = data.speeds[q < 1.0]
        where = (f"below it (the quasi-steady margin is on the unsafe side) from {unsafe.min():g} to "
                 f"{unsafe.max():g} m/s ({unsafe.size} of {q.size} speeds)") if unsafe.size else "never below it"
        lines.append(f"{a}: tau_c / tau_c(quasi-steady) from {q.min():.3f} to {q.max():.3f}; {where}")
    for sign in ("+", "-"):
        t = {a: data.families[a][sign].tau_c for a in AERO_NAMES}
        lines.append(f"family V{sign} at {data.V_families:g} m/s: tau_c = {t['quasi-steady']:.4f} s (quasi-steady), "
                     f"{t['jones']:.4f} s (Jones), {t['theodorsen']:.4f} s (exact)")
    return "\n".join(lines)


def _response_figure(run):
    data = run.data
    with figures.style():
        fig, ax = figures.new_figure(ncols=2, width=7.5, height=3.1)
        for a, (f, sim), tag in zip(ax[0], data.responses.items(), "ab"):
            figures.response_panel(a, sim, rf"({tag}) $\tau$ = {f:.2f} $\tau_c$ ({sim.tau * 1e3:.2f} ms)")
        fig.suptitle(f"the LQR controller of Table 4 on the Jones plant, V = {data.V_families:g} m/s", fontsize=9)
        fig.legend(*ax[0, 0].get_legend_handles_labels(), loc="outside lower center", ncols=2, fontsize=7)
    return fig


def _margins_figure(run):
    data = run.data
    with figures.style():
        fig, ax = figures.new_figure(ncols=2, width=7.0, height=3.2)
        a, b = ax[0]
        fig.suptitle(f"LQR ({figures.weighting_label(run.values['weighting'])}) designed with C = 1, "
                     "on each aerodynamic model", fontsize=9)
        for aero, (ls, label, color) in AERO_STYLE.items():
            a.plot(data.speeds, data.tau_c(aero), ls, color=color, label=label)
            b.plot(data.speeds, 100 * (data.ratio(aero) - 1.0), ls, color=color)
        b.axhline(0.0, color="black", lw=0.8)
        a.set_xlabel("V (m/s)")
        a.set_ylabel(r"$\tau_c$ (s)")
        a.legend(fontsize=7)
        b.set_xlabel("V (m/s)")
        b.set_ylabel(r"$\tau_c / \tau_c^{\rm quasi-steady} - 1$ (%)")
        b.set_title("below 0: the design model over-estimates it", fontsize=8)
    return fig


ITEMS = [
    Item("ext_margin_methods", 30,
         "Extension — One delay margin, three methods: LQR from V = 25 to 60 m/s", "extension",
         "3.2", "30_extension_margin_methods.ipynb",
         setting={"V_min": 25, "V_max": 60, "V_step": 1, "weighting": 1, "airfoil": {}},
         compute=_methods_data, figures={"ext30_margin_methods": _methods_figure},
         texts={"summary": _methods_summary, "table": _methods_table},
         numbers=lambda run: run.data.rows()),
    Item("ext_unsteady_flutter", 31,
         "Extension — Flutter on unsteady aerodynamics: quasi-steady, Jones and exact Theodorsen", "extension",
         "2", "31_extension_unsteady_flutter.ipynb",
         setting={"V_max": 40, "V_step": 0.25, "airfoil": {}},
         compute=_flutter_data, figures={"ext31_unsteady_flutter": _flutter_figure},
         texts={"summary": _flutter_summary, "literature": _flutter_literature},
         numbers=lambda run: run.data.rows()),
    Item("ext_unsteady_margins", 32,
         "Extension — The paper's controllers on the unsteady plant: critical delays on three aerodynamic models",
         "extension", "4.1", "32_extension_unsteady_delay_margins.ipynb",
         setting={"V_min": 25, "V_max": 60, "V_step": 1, "weighting": 1, "V_families": 30, "airfoil": {}},
         compute=_margins_data, figures={"ext32_unsteady_margins": _margins_figure,
                                         "ext32_jones_responses": _response_figure},
         texts={"summary": _margins_summary, "table": _margins_table},
         numbers=lambda run: run.data.rows()),
]
