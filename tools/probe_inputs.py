"""An adversarial battery of inputs, each classed by what the library does with it (issue 20).

    .venv/bin/python tools/probe_inputs.py            # one line per input, then the counts

Each probe says what it expects: ``"error"`` (bad input: a ValueError raised by the library,
naming what is wrong) or ``"value"`` (a valid input whose answer is checked against an
independent one, or a certified error). Outcomes:

* clear: the expected error, raised by the library (or, for a valid input, the right answer,
  or an error saying that the answer cannot be certified);
* raw: another exception, or a ValueError raised outside the library (numpy, SALib, ...);
* silent: a wrong answer, or bad input answered as if it were good;
* lenient: questionable input (a weighting too short, a string for a number) accepted;
* hang: no answer within 60 s.

It runs against any checkout (``PYTHONPATH=<checkout>/lib``): the counts in the closing note of
issue 20 compare the commit before the issue with the one that closed it.
"""
import math
import signal
import sys
import traceback
import warnings

import numpy as np

import airfoil_delay as ad
from airfoil_delay import delay, lqr, model, placement, simulation, spectrum

warnings.simplefilter("error")  # a RuntimeWarning on the way to an answer is a raw outcome

D = ad.design_lqr(30.0)
A0, A1 = D.A, -D.B @ D.G
TRUE = 0.027970345394195763  # tau_c of the LQR loop at 30 m/s (the paper's Table 3 case)
SECTION = ad.AirfoilParameters.typical_section(100, -0.5, 0.25, 0.25, 0.2)


def _margin(*args, **kw):
    return delay.delay_margin_exact(*args, **kw)


def _similar(T):
    Ti = np.linalg.inv(T)
    return T @ A0 @ Ti, T @ A1 @ Ti


def _shear(i, j, s):
    T = np.eye(4)
    T[i, j] = s
    return T


def _samples():
    return ad.sample_delay_margins(30.0, 1, {"k_h": ("uniform", 0.05)}, 20)


def _is_true(m, rel=1e-9):
    return abs(float(np.ravel(m[0])[0]) / TRUE - 1) < rel


BIG0 = np.array([[-.6, -.24, -.85, 1.83], [1.01, -1.15, -.25, -.85], [.07, -.15, 1.68, -1.06], [-.59, -.23, -.28, .22]])
BIG1 = 1e6 * np.array([[-.99, .22, -.52, -.04], [-.02, -.38, .1, -.38], [.03, -.27, -.9, -.31], [.2, -.07, -.34, -1.12]])
BIG_TRUE = 1.1690833719324137e-06

#: (name, expect, call, check): expect "error", "lenient" (an error is due; accepting is lenient) or
#: "value" (check(result) must hold).
PROBES = [
    # --- unsafe answers: a margin too large, or inf
    ("shear 1e3 of the LQR loop", "value", lambda: _margin(*_similar(_shear(0, 2, 1e3))), _is_true),
    ("shear 1e2", "value", lambda: _margin(*_similar(_shear(0, 2, 1e2))), _is_true),
    ("shear 10", "value", lambda: _margin(*_similar(_shear(0, 2, 10.0))), _is_true),
    ("shear 3e3", "value", lambda: _margin(*_similar(_shear(0, 2, 3e3))), _is_true),
    ("shear T[0,3] = 10", "value", lambda: _margin(*_similar(_shear(0, 3, 10.0))), _is_true),
    ("rotation", "value", lambda: _margin(*_similar(np.linalg.qr(np.arange(16.0).reshape(4, 4) ** 0.5 + np.eye(4))[0])),
     _is_true),
    ("huge A1, stacked", "value", lambda: _margin(BIG0[None], BIG1[None]),
     lambda m: abs(m.tau_c[0] / BIG_TRUE - 1) < 1e-9),
    ("huge A1, single", "value", lambda: _margin(BIG0, BIG1), lambda m: abs(m.tau_c / BIG_TRUE - 1) < 1e-9),
    ("sweep default range, shear T[0,3] = 10", "value", lambda: delay.frequency_sweep(*_similar(_shear(0, 3, 10.0))),
     lambda s: abs(s.tau_c / TRUE - 1) < 1e-9),
    ("sweep margin of an interval missing the first crossing", "error",
     lambda: delay.frequency_sweep(A0, A1, 5.0, 30.0).margin(), None),
    ("dde_roots of the 2 x 2 case", "value",
     lambda: spectrum.dde_roots(np.array([[-8.1105, 5.5859], [3.8817, -18.4523]]),
                                np.array([[-5.8343, 8.4043], [9.0606, -9.8538]]), 0.002464, n_roots=6, N=40),
     lambda r: r[0].real < 0 and abs(r[0] + 5.861) < 1e-3),
    ("delay_free_stable n_omega 5", "error", lambda: ad.delay_free_stable(30.0, D.G, n_omega=5), None),
    ("delay_free_stable n_omega 2.7", "error", lambda: ad.delay_free_stable(30.0, D.G, n_omega=2.7), None),
    ("delay_free_stable n_omega 0", "error", lambda: ad.delay_free_stable(30.0, D.G, n_omega=0), None),
    ("delay_free_stable n_omega 1e9", "error", lambda: ad.delay_free_stable(30.0, D.G, n_omega=10**9), None),
    ("Jones, undamped section at V = 1e-3, G = 0", "value",
     lambda: ad.controlled_delay_margin(1e-3, np.zeros((2, 4)), SECTION, aero="jones"),
     lambda m: math.isinf(m[0]) and np.linalg.eigvals(ad.state_space(1e-3, SECTION, "jones")[0]).real.max() < -1e-6),
    ("marginal at tau = 0 (undamped, V = 0)", "error",
     lambda: _margin(ad.state_space(0.0, SECTION, "jones")[0], np.zeros((6, 6))), None),
    ("exact model, no crossing on its grid", "error",
     lambda: ad.controlled_delay_margin(15.0, 1e-3 * D.G, aero="theodorsen"), None),
    # --- silent or raw where a clear error is due
    ("weighting y_max of 1", "lenient", lambda: ad.design_lqr(30.0, {"y_max": [0.01]}), None),
    ("weighting Q 2 x 2", "lenient", lambda: ad.design_lqr(30.0, {"Q": [[1, 0], [0, 1]]}), None),
    ("LQRWeighting of 3", "lenient", lambda: ad.design_lqr(30.0, ad.LQRWeighting("x", (0.01, 0.01, 1.0))), None),
    ("sample_delay_margins, short weighting", "lenient",
     lambda: ad.sample_delay_margins(30.0, {"y_max": [0.01]}, {"k_h": ("uniform", .05)}, 10), None),
    ("state_space(1e200)", "error", lambda: ad.state_space(1e200), None),
    ("aerodynamic_matrices(1e200)", "error", lambda: model.aerodynamic_matrices(1e200), None),
    ("system_matrices(1e200)", "error", lambda: model.system_matrices(1e200), None),
    ("bryson([1e-200])", "error", lambda: lqr.bryson([1e-200]), None),
    ("dynamic_matrix(1e300j)", "error", lambda: model.dynamic_matrix(1e300j, 30.0), None),
    ("DelayMargin(-1)", "lenient", lambda: ad.DelayMargin(-1, 1, "x"), None),
    ("DelayMargin(nan)", "lenient", lambda: ad.DelayMargin(math.nan, 1, "x"), None),
    ("DelayMargin shapes", "lenient", lambda: ad.DelayMargin(np.zeros(3), np.zeros(2), "x"), None),
    ("probability_of_flutter(nan)", "error", lambda: _samples().probability_of_flutter(math.nan), None),
    ("probability_of_flutter(-1)", "lenient", lambda: _samples().probability_of_flutter(-1.0), None),
    ("convergence([100]) of 20", "error", lambda: _samples().convergence([100]), None),
    ("convergence([0])", "error", lambda: _samples().convergence([0]), None),
    ("convergence of n = 1", "error",
     lambda: ad.sample_delay_margins(30.0, 1, {"k_h": ("uniform", .05)}, 1).convergence(), None),
    ("quantiles(1.5)", "error", lambda: _samples().quantiles(1.5), None),
    ("sample V = []", "lenient", lambda: ad.sample_delay_margins([], 1, {"k_h": ("uniform", .05)}, 10), None),
    ("sample V = '30'", "lenient", lambda: ad.sample_delay_margins("30", 1, {"k_h": ("uniform", .05)}, 10), None),
    ("sample width '0.05'", "lenient", lambda: ad.sample_delay_margins(30.0, 1, {"k_h": ("uniform", "0.05")}, 10), None),
    ("sample x_cg +-10000 %", "lenient", lambda: ad.sample_delay_margins(30.0, 1, {"x_cg": ("uniform", 100)}, 10), None),
    ("sample client=5", "error", lambda: ad.sample_delay_margins(30.0, 1, {"k_h": ("uniform", .05)}, 10, client=5), None),
    ("sobol zero width", "error", lambda: ad.sobol_indices(30.0, 1, {"k_h": ("uniform", 0.0)}, n_base=8), None),
    ("robust_place rotate=5", "error", lambda: placement.robust_place(D.A, D.B, placement.paper_poles(D.A), rotate=5), None),
    ("place_knv0 rotate='a'", "error", lambda: placement.place_knv0(D.A, D.B, placement.paper_poles(D.A), rotate="a"),
     None),
    ("frequency_sweep n_omega 0", "error", lambda: delay.frequency_sweep(A0, A1, n_omega=0), None),
    ("exact model at V = 1e-6", "value", lambda: ad.controlled_delay_margin(1e-6, D.G, aero="theodorsen"),
     lambda m: 0 < m[0] < 1),
    ("theodorsen(1e300)", "value", lambda: ad.theodorsen(1e300), lambda c: abs(c - 0.5) < 1e-12),
    ("design_lqr(True)", "lenient", lambda: ad.design_lqr(True), None),
    ("state_space('30')", "lenient", lambda: ad.state_space("30"), None),
    ("simulate tau '0.02'", "lenient", lambda: simulation.simulate(A0, A1, "0.02", 1.0), None),
    ("delay_margin_exact complex", "error", lambda: _margin(A0 + 1j, A1), None),
    ("delay_margin_exact nan", "error", lambda: _margin(A0 * np.nan, A1), None),
    ("delay_margin_exact 4 x 3", "error", lambda: _margin(A0[:, :3], A1[:, :3]), None),
    ("delay_margin_exact shapes differ", "error", lambda: _margin(A0, A1[:3, :3]), None),
    ("delay_margin_exact unstable at tau = 0", "error", lambda: _margin(A0, np.zeros((4, 4))), None),
    ("delay_margin_exact stack, one unstable", "error",
     lambda: _margin(np.stack([A0, A0]), np.stack([A1, np.zeros((4, 4))])), None),
    ("delay_margin_exact scaled by 1e300", "value", lambda: _margin(A0 * 1e300, A1 * 1e300),
     lambda m: abs(m[0] * 1e300 / TRUE - 1) < 1e-9),
    ("delay_margin_exact scaled by 1e-300", "value", lambda: _margin(A0 * 1e-300, A1 * 1e-300),
     lambda m: abs(m[0] * 1e-300 / TRUE - 1) < 1e-9),
    ("dde_roots tau = inf", "error", lambda: spectrum.dde_roots(A0, A1, math.inf), None),
    ("dde_roots N = 0", "error", lambda: spectrum.dde_roots(A0, A1, 0.01, N=0), None),
    ("simulate dt > t_end", "error", lambda: simulation.simulate(A0, A1, 0.028, 0.01, dt=0.1), None),
    ("simulate 1e-6 delay, 0.1 s", "error", lambda: simulation.simulate(A0, A1, 1e-6, 0.1), None),
    ("flutter_speed aero='foo'", "error", lambda: ad.flutter_speed(aero="foo"), None),
    ("design_lqr V = -1", "error", lambda: ad.design_lqr(-1.0), None),
    ("typical_section mu = 0", "error", lambda: ad.AirfoilParameters.typical_section(0, -0.5, 0.25, 0.25, 0.2), None),
    ("AirfoilParameters(mass=3)", "error", lambda: ad.AirfoilParameters(mass=3), None),
    ("theodorsen(-1)", "error", lambda: ad.theodorsen(-1.0), None),
    ("unsteady_roots([0])", "error", lambda: ad.unsteady_roots([0.0]), None),
    ("critical_delay_hybrid eps 0", "error", lambda: ad.critical_delay_hybrid(A0, A1, eps=0), None),
    ("critical_delay_hybrid eps 'a'", "error", lambda: ad.critical_delay_hybrid(A0, A1, eps="a"), None),
]


def _paper_probes():
    from airfoil_delay import paper

    def run(item, **kw):
        """What the item computes: its data, else its figure (written under build/custom), else its rows."""
        def call():
            r = paper.run(item, **kw)
            if r.item.compute is not None:
                return r.data
            return r.figure() if r.item.figures else r.result()
        return call

    bad = [("table2", {"V": "30"}), ("table2", {"V": True}), ("table6", {"V_step": -1}),
           ("table6", {"V_min": 60, "V_max": 25}), ("table3", {"orders": "3456"}), ("fig2", {"dV": 0}),
           ("fig7", {"n": 0}), ("fig7", {"n": -1}), ("fig7", {"seed": "a"}), ("table2", {"weighting": {"y_max": [0.01]}}),
           ("ext_dispersion_lqr", {"scheduler": 5}), ("ext_dispersion_lqr", {"spread": {"x_cg": ["uniform", 100]}}),
           ("table2", {"airfoil": "heavy"}), ("fig7", {"gamma": 0.0}), ("table3", {"reading": "mine"})]
    return [(f"paper.run {item} {kw}", "lenient", run(item, **kw), None) for item, kw in bad] + [
        # accepted or not, without computing: on a checkout that accepts it, the run asks for 4.5 GB
        ("paper.run fig2 dV = 1e-7 (accepted?)", "lenient", lambda: paper.run("fig2", dV=1e-7), None)]


class _Timeout(Exception):
    pass


def _alarm(*_):
    raise _Timeout


def classify(expect, call, check):
    signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(60)
    try:
        result = call()
    except _Timeout:
        return "hang", ""
    except ValueError as err:
        frame = traceback.extract_tb(err.__traceback__)[-1]
        ours = "airfoil_delay" in frame.filename
        if expect == "value":
            ok = ours and "cannot be certified" in str(err)
            return ("clear" if ok else "raw"), f"ValueError: {str(err)[:90]}"
        return ("clear" if ours else "raw"), f"ValueError: {str(err)[:90]}"
    except Exception as err:  # noqa: BLE001 - every other kind is what this counts
        return "raw", f"{type(err).__name__}: {str(err)[:90]}"
    finally:
        signal.alarm(0)
    if expect == "value":
        try:
            good = bool(check(result))
        except Exception:  # noqa: BLE001
            good = False
        return ("clear" if good else "silent"), repr(result)[:90]
    return ("lenient" if expect == "lenient" else "silent"), repr(result)[:90]


def main():
    counts = {k: 0 for k in ("clear", "raw", "silent", "lenient", "hang")}
    probes = PROBES + _paper_probes()
    for name, expect, call, check in probes:
        outcome, detail = classify(expect, call, check)
        counts[outcome] += 1
        print(f"{outcome:8s} {name:55s} {detail}")
    print(f"\n{len(probes)} inputs: " + " / ".join(f"{v} {k}" for k, v in counts.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
