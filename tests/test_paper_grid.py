"""The paper's frequency grid, inferred from its numbers, and the rounding of Table 1."""
import math

import numpy as np
import pytest
from airfoil_delay.paper.grid import PAPER_D_OMEGA, STEP_SPREAD, explain_row, implied_steps
from airfoil_delay.paper.rounding import HALF_UNITS, fit_inputs


def _robust(x):
    x = np.array([v for v in x if math.isfinite(v)])
    med = np.median(x)
    return med, np.median(np.abs(x - med)) / med


@pytest.mark.parametrize("table", ["table6", "table9", "table11"])
def test_a_grid_uniform_in_omega_fits_and_one_uniform_in_tau_does_not(table):
    steps = [s for s in implied_steps(table) if abs(s.span_printed) >= 5e-4]
    w, w_mad = _robust([s.d_omega for s in steps])
    t, t_mad = _robust([s.d_tau for s in steps])
    assert w == pytest.approx(PAPER_D_OMEGA[table], rel=0.01)
    assert w_mad < STEP_SPREAD and t_mad > 5 * w_mad


def test_table6_rows_all_imply_the_adopted_step():
    """Within the step's spread plus the rounding of the two printed real parts."""
    for s in implied_steps("table6"):
        rounding = 1e-5 / abs(s.span_printed)
        assert abs(s.d_omega / PAPER_D_OMEGA["table6"] - 1) < STEP_SPREAD + rounding, s.row


def test_explanations_of_the_grid_errata():
    assert "swapped" in explain_row("table11", "case=27-")
    assert "case=35-" in explain_row("table11", "case=35+")
    assert "another sign change of the same order-4 eigenvalue, at 31.45" in explain_row("table3", "order=4")
    assert "fit no sign change" in explain_row("table3", "order=5")
    assert explain_row("table11", "case=30-").endswith("].")  # fits: no accusation


def test_no_rounding_of_table_1_reproduces_every_printed_digit():
    fit = fit_inputs()
    nominal = np.abs(fit.nominal).max()
    assert fit.worst > 0.5 and fit.worst <= nominal
    assert fit.worst == pytest.approx(fit.worst_linear, abs=0.05)  # the linearisation holds
    for name, d in fit.delta.items():
        assert abs(d) <= HALF_UNITS[name] * (1 + 1e-9), name
    assert "does not exist" in fit.summary()
