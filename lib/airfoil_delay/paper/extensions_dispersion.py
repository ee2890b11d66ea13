"""Beyond the paper (its outlook): the critical delay under manufacturing dispersion.

Extensions 33 and 34: the controllers of Sec. 4, designed on the nominal airfoil of
Table 1, on airfoils whose inputs scatter around it (:mod:`airfoil_delay.dispersion`).
A run may go to a dask cluster: ``scheduler="local:2"`` (a LocalCluster of two processes
on this machine), a scheduler address (``"tcp://host:8786"``), or ``"env"`` (the address in
``DASK_SCHEDULER_ADDRESS``); the numbers are the same as in process.
"""
import contextlib
import dataclasses
import os

import numpy as np

from .. import _lazy
from ..delay import delay_margin_exact
from ..dispersion import sample_delay_margins, sobol_indices
from ..families import placement_families
from ..lqr import LQRWeighting, design_lqr
from ..model import state_space
from ..placement import paper_poles
from ..system import DelaySystem
from . import figures
from .items import Item
from .results import params_of

# Loaded when a run goes to a cluster.
distributed = _lazy.load("distributed")

__all__ = ["ITEMS", "DispersionStudy", "FamiliesUnderDispersion", "cluster"]

#: Table 1's seven inputs of a manufactured airfoil, each uniform within +-5 %.
SEVEN = {f: ["uniform", 0.05] for f in ("k_h", "k_alpha", "m", "I_cg", "x_cg", "c_h", "c_alpha")}


#: Seconds to wait for a scheduler at an address before saying it cannot be reached.
CONNECT_TIMEOUT = 10.0


@contextlib.contextmanager
def cluster(scheduler):
    """A dask Client for ``scheduler`` ("" for none: in process), closed afterwards."""
    if not scheduler:
        yield None
        return
    if scheduler == "env":
        scheduler = os.environ.get("DASK_SCHEDULER_ADDRESS", "")
        if not scheduler:
            raise ValueError("scheduler='env' needs the environment variable DASK_SCHEDULER_ADDRESS")
    if scheduler.startswith("local:"):
        workers = int(scheduler.split(":", 1)[1])
        with distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                      dashboard_address=":0") as local, distributed.Client(local) as client:
            yield client
        return
    try:
        client = distributed.Client(scheduler, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError) as err:
        raise ValueError(f"scheduler {scheduler!r} cannot be reached within {CONNECT_TIMEOUT:g} s ({err}); "
                         "give a running scheduler's address, 'local:N' or ''") from None
    with client:
        yield client


def _spread(spread):
    return {k: tuple(v) for k, v in dict(spread).items()}


def _describe(spread):
    """'k_h, m uniform +-5 %' for a spread (fields grouped by distribution)."""
    groups = {}
    for name, (kind, value) in _spread(spread).items():
        key = f"uniform +-{value:.0%}" if kind == "uniform" else (
            f"normal, CoV {value:.0%}" if kind == "normal" else "given samples")
        groups.setdefault(key, []).append(name)
    return "; ".join(f"{', '.join(names)} {key}" for key, names in groups.items())


def _stats(s, nominal):
    q = s.quantiles([0.01, 0.05, 0.5, 0.95, 0.99])
    return {"n": s.n, "nominal": nominal, "mean": float(s.tau_c.mean()),
            "se": float(s.tau_c.std(ddof=1) / np.sqrt(s.n)), "std": float(s.tau_c.std(ddof=1)),
            "q01": float(q[0]), "q05": float(q[1]), "q50": float(q[2]), "q95": float(q[3]), "q99": float(q[4]),
            "unstable": int(np.sum(s.unstable))}


# --- 33: the LQR controller under dispersion --------------------------------------------------


@dataclasses.dataclass(frozen=True, eq=False)
class DispersionStudy:
    """tau_c of the nominal LQR controller over sampled airfoils: at one speed (``at``,
    with Sobol indices) and over speeds (``over``); ``nominal`` and ``nominal_over`` the
    nominal airfoil's tau_c."""

    at: object
    nominal: float
    over: object
    nominal_over: np.ndarray
    sobol: object

    def rows(self):
        rows = [{"V": float(self.at.V), **_stats(self.at, self.nominal)}]
        for i, V in enumerate(self.over.V):
            rows.append({"V": float(V), **_stats(self.over.at_speed(i), float(self.nominal_over[i]))})
        return {"speeds": rows, "sobol": self.sobol.rows()}


def _nominal_margin(V, weighting, params):
    return delay_margin_exact(*design_lqr(V, weighting, params).system).tau_c


def _lqr_data(V, V_min, V_max, V_step, weighting, spread, n, n_speeds, n_sobol, seed, scheduler, airfoil):
    p = params_of(airfoil)
    w = LQRWeighting.of(weighting)
    spread = _spread(spread)
    speeds = np.arange(V_min, V_max + V_step / 2, V_step, dtype=float)
    with cluster(scheduler) as client:
        at = sample_delay_margins(float(V), w, spread, n, seed, client, p)
        over = sample_delay_margins(speeds, w, spread, n_speeds, seed, client, p)
    return DispersionStudy(at, _nominal_margin(float(V), w, p), over,
                           np.array([_nominal_margin(v, w, p) for v in speeds]),
                           sobol_indices(float(V), w, spread, n_sobol, seed, p))


def _lqr_summary(run):
    d = run.data
    s, r = d.at, d.rows()["speeds"][0]
    lines = [f"V = {s.V:g} m/s, {s.n} airfoils ({_describe(run.values['spread'])}):",
             f"  nominal tau_c = {d.nominal:.4f} s; mean {r['mean']:.4f} s (standard error {r['se']:.1e}), "
             f"std {r['std']:.4f} s",
             f"  quantiles 1 / 5 / 50 / 95 / 99 %: {r['q01']:.4f} / {r['q05']:.4f} / {r['q50']:.4f} / "
             f"{r['q95']:.4f} / {r['q99']:.4f} s; unstable without delay: {r['unstable']}"]
    taus = d.nominal * np.array([0.8, 0.9, 1.0])
    p, low, high = s.probability_of_flutter(taus)
    for t, a, lo, hi in zip(taus, p, low, high):
        lines.append(f"  P(flutter) at tau = {t:.4f} s ({t / d.nominal:.0%} of nominal): {a:.3f} "
                     f"(95 % band {lo:.3f}-{hi:.3f})")
    return "\n".join(lines)


def _lqr_speeds(run):
    lines = ["  V (m/s)  nominal (s)  5 % (s)  median (s)  95 % (s)  P(tau_c <= 0.9 nominal)"]
    d = run.data
    for i, r in enumerate(d.rows()["speeds"][1:]):
        p = d.over.at_speed(i).probability_of_flutter(0.9 * r["nominal"])[0]
        lines.append(f"{r['V']:9.0f}  {r['nominal']:11.4f}  {r['q05']:7.4f}  {r['q50']:10.4f}  {r['q95']:8.4f}  "
                     f"{float(p):23.3f}")
    return "\n".join(lines)


def _lqr_sobol(run):
    si = run.data.sobol
    lines = [f"  Sobol indices of tau_c at V = {run.data.at.V:g} m/s ({si.n} margins; 95 % intervals)",
             "  field     first order        total"]
    for r in sorted(si.rows(), key=lambda r: -r["ST"]):
        s1, st = round(r["S1"], 3) + 0.0, round(r["ST"], 3) + 0.0  # no "-0.000"
        lines.append(f"  {r['field']:7s}  {s1:6.3f} +- {r['S1_conf']:.3f}  {st:6.3f} +- {r['ST_conf']:.3f}")
    return "\n".join(lines)


def _lqr_convergence(run):
    sizes, mean, se = run.data.at.convergence()
    return "\n".join(f"  n = {k:6d}: mean tau_c = {m:.5f} s (standard error {e:.1e})"
                     for k, m, e in zip(sizes, mean, se))


def _lqr_figure(run):
    d = run.data
    s = d.at
    with figures.style():
        fig, ax = figures.new_figure(ncols=2, nrows=2, width=7.5, height=6.0)
        (a, b), (c, e) = ax
        fig.suptitle(f"LQR ({figures.weighting_label(run.values['weighting'])}) designed on the nominal airfoil; "
                     f"{figures.spread_label(run.values['spread'])}", fontsize=8)
        a.set_title(f"(a) {s.n} airfoils at V = {s.V:g} m/s")
        b.set_title(f"(b) probability of flutter at V = {s.V:g} m/s")
        c.set_title(f"(c) {d.over.n} airfoils per speed")
        e.set_title(f"(d) Sobol indices at V = {s.V:g} m/s ({d.sobol.n} margins)")
        a.hist(s.tau_c, bins=40, color="C0", alpha=0.7)
        a.axvline(d.nominal, color="black", lw=1.0, label="nominal airfoil")
        a.set_xlabel(r"$\tau_c$ (s)")
        a.set_ylabel("airfoils")
        a.legend(fontsize=7)
        t = np.linspace(s.tau_c.min(), s.tau_c.max(), 200)
        p, low, high = s.probability_of_flutter(t)
        b.fill_between(t, low, high, color="C0", alpha=0.25, lw=0, label="95 % band (DKW)")
        b.plot(t, p, color="C0", label=r"P($\tau_c \leq \tau$)")
        b.axvline(d.nominal, color="black", lw=1.0)
        b.set_xlabel(r"actual loop delay $\tau$ (s)")
        b.set_ylabel("probability of flutter")
        b.legend(fontsize=7)
        q = d.over.quantiles([0.05, 0.5, 0.95])
        c.fill_between(d.over.V, q[0], q[2], color="C1", alpha=0.3, lw=0, label="5-95 %")
        c.plot(d.over.V, q[1], color="C1", label="median")
        c.plot(d.over.V, d.nominal_over, "k--", lw=1.0, label="nominal airfoil")
        c.set_xlabel("flow speed V (m/s)")
        c.set_ylabel(r"$\tau_c$ (s)")
        c.legend(fontsize=7)
        si = d.sobol
        x = np.arange(len(si.names))
        e.bar(x - 0.2, si.S1, 0.4, yerr=si.S1_conf, label="first order", color="C2")
        e.bar(x + 0.2, si.ST, 0.4, yerr=si.ST_conf, label="total", color="C3")
        e.set_xticks(x, [figures.PARAMETER_LABELS.get(name, name) for name in si.names], fontsize=8)
        e.set_ylabel("Sobol index")
        e.set_xlabel("input")
        e.legend(fontsize=7, loc="upper left")
    return fig


# --- 34: the two placement families under dispersion ----------------------------------------


@dataclasses.dataclass(frozen=True, eq=False)
class FamiliesUnderDispersion:
    """tau_c of the two placement families' gains (Sec. 4.3) over the same sampled airfoils."""

    V: float
    samples: dict
    nominal: dict

    def rows(self):
        return [{"family": f"V{sign}", **_stats(s, self.nominal[sign]),
                 "cov": float(s.tau_c.std(ddof=1) / s.tau_c.mean())} for sign, s in self.samples.items()]


def _families_data(V, gamma, spread, n, seed, scheduler, airfoil):
    p = params_of(airfoil)
    A, B = state_space(float(V), p)
    fam = placement_families(A, B, paper_poles(A, gamma))
    gains = {"+": fam.plus.G, "-": fam.minus.G}
    with cluster(scheduler) as client:
        samples = {sign: sample_delay_margins(float(V), G, _spread(spread), n, seed, client, p)
                   for sign, G in gains.items()}
    nominal = {sign: delay_margin_exact(*DelaySystem.closed_loop(A, B, G)).tau_c for sign, G in gains.items()}
    return FamiliesUnderDispersion(float(V), samples, nominal)


def _families_summary(run):
    d = run.data
    lines = []
    for r in d.rows():
        lines.append(f"{r['family']}: nominal tau_c = {r['nominal']:.4f} s; mean {r['mean']:.4f} s, std "
                     f"{r['std']:.4f} s (CoV {r['cov']:.1%}); 1 % quantile {r['q01']:.4f} s = "
                     f"{r['q01'] / r['nominal']:.0%} of nominal; unstable without delay: {r['unstable']}")
    plus, minus = d.rows()
    robust = "V+" if plus["q01"] / plus["nominal"] > minus["q01"] / minus["nominal"] else "V-"
    lines.append(f"the 1 % quantile keeps more of its nominal margin for {robust}; in absolute terms V+ keeps "
                 f"{plus['q01'] / minus['q01']:.1f} x the delay of V- at that quantile")
    return "\n".join(lines)


def _families_figure(run):
    d = run.data
    with figures.style():
        fig, ax = figures.new_figure(ncols=2, width=7.5, height=3.3)
        a, b = ax[0]
        n = next(iter(d.samples.values())).n
        fig.suptitle(f"pole-placement families at V = {d.V:g} m/s, $\\gamma$ = {run.values['gamma']:g}: {n} airfoils, "
                     f"{figures.spread_label(run.values['spread'])}", fontsize=8)
        a.set_title("(a) margin relative to the nominal airfoil's")
        b.set_title("(b) probability of flutter (dashed: nominal)")
        for (sign, s), color in zip(d.samples.items(), ("C0", "C3")):
            a.hist(s.tau_c / d.nominal[sign], bins=40, color=color, alpha=0.5, label=f"family V{sign.replace('-', '−')}")
            t = np.sort(s.tau_c)
            b.plot(t, np.arange(1, t.size + 1) / t.size, color=color, label=f"family V{sign.replace('-', '−')}")
            b.axvline(d.nominal[sign], color=color, lw=0.8, ls="--")
        a.set_xlabel(r"$\tau_c / \tau_c^{\rm nominal}$")
        a.set_ylabel("airfoils")
        a.legend(fontsize=7)
        b.set_xlabel(r"actual loop delay $\tau$ (s)")
        b.set_ylabel(r"P($\tau_c \leq \tau$)")
        b.legend(fontsize=7)
    return fig


ITEMS = [
    Item("ext_dispersion_lqr", 33,
         "Extension — The critical delay under manufacturing dispersion: the LQR controller", "extension",
         "4.1", "33_extension_dispersion_lqr.ipynb",
         setting={"V": 30, "V_min": 25, "V_max": 60, "V_step": 5, "weighting": 1, "spread": SEVEN, "n": 4000,
                  "n_speeds": 1000, "n_sobol": 512, "seed": 0, "scheduler": "", "airfoil": {}},
         compute=_lqr_data, figures={"ext33_dispersion_lqr": _lqr_figure},
         texts={"summary": _lqr_summary, "speeds": _lqr_speeds, "sobol": _lqr_sobol,
                "convergence": _lqr_convergence},
         numbers=lambda run: run.data.rows()),
    Item("ext_dispersion_families", 34,
         "Extension — The two pole-placement families under manufacturing dispersion", "extension",
         "4.3", "34_extension_dispersion_families.ipynb",
         setting={"V": 30, "gamma": -1.0, "spread": SEVEN, "n": 4000, "seed": 0, "scheduler": "", "airfoil": {}},
         compute=_families_data, figures={"ext34_dispersion_families": _families_figure},
         texts={"summary": _families_summary},
         numbers=lambda run: run.data.rows()),
]
