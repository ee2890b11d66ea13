"""Regression of every published number: computed at printed precision, or in the errata.

Fails on a disagreement not listed in data/errata.json, on a listed one that no
longer holds (stale) or whose computed value has moved (drifted).
"""
import math

import numpy as np
import pytest

from airfoil_delay.published import flatten, load_table, published_numbers, table_ids
from airfoil_delay.regression import FAILING, compare_rows, format_checks, load_errata, tolerance
from airfoil_delay.results import ISSUE_OF, RESULTS, SAME_QUANTITY_REFERENCE, reproduce

ERRATA = load_errata()


@pytest.fixture(scope="module", params=sorted(RESULTS))
def result(request):
    return reproduce(request.param)


def test_published_numbers_match_or_are_errata(result):
    checks = result.checks()
    failing = [c for c in checks if c.status in FAILING]
    assert not failing, "\n" + format_checks(failing, show="all")
    assert any(c.status in ("match", "erratum") for c in checks)


def test_library_agrees_with_the_independent_reference(result):
    """The 'exact' values of the errata come from here: both methods agree to 1e-9."""
    if result.id not in SAME_QUANTITY_REFERENCE:
        pytest.skip("its reference rows hold the true delay margin, not the same quantity")
    meta = load_table(result.table)
    ref = reproduce(result.id, reference=True)
    a, b = flatten(meta, result.rows), flatten(meta, ref.rows)
    assert a.keys() == b.keys()
    for key in a:
        x, y = a[key][0], b[key][0]
        if not (math.isinf(x) and math.isinf(y)):
            assert x == pytest.approx(y, rel=1e-9, abs=1e-9), key


@pytest.mark.parametrize("key", sorted(ERRATA), ids=lambda k: f"{k[0]}:{k[1]}")
def test_each_erratum_is_consistent(key):
    table, number = key
    e = ERRATA[key]
    published = published_numbers(table)
    assert number in published, f"erratum for a number the paper does not print: {key}"
    num = published[number]
    assert e["published"] == num.value
    assert len(e["evidence"]) > 40 and e["exact_method"]
    # The listed computed value differs from the published one beyond rounding (or is
    # null: the quantity does not exist) ...
    assert e["computed"] is None or abs(e["computed"] - num.value) > tolerance(num.decimals)
    result_id = next((r for r, (t, _) in RESULTS.items() if t == table), None)
    if result_id is None:
        pytest.skip(f"{table} is not reproduced yet (issue {ISSUE_OF.get(table)})")
    if e["exact"] is None:
        assert e["exact_method"].startswith("none")
        return
    # ... and the exact value is today's independent reference value.
    ref = flatten(load_table(table), reproduce(result_id, reference=True).rows)
    assert ref[number][0] == pytest.approx(e["exact"], abs=tolerance(num.decimals + 4))
    if result_id in SAME_QUANTITY_REFERENCE:  # an exact value of the same quantity
        assert abs(e["exact"] - num.value) > tolerance(num.decimals)


def test_every_published_table_is_reproduced_or_scheduled():
    compared = {t for t, _ in RESULTS.values()}
    for t in table_ids():
        assert t in compared or t in ISSUE_OF, t


def _synthetic(published, computed, errata):
    """compare_rows on Table 2 with one entry changed, for testing the statuses."""
    rows = [dict(load_table("table2")["rows"][0])]
    rows[0]["f"] = [[16.91, 7.94], [7.94, computed]]
    return {c.key: c for c in compare_rows("table2", rows, errata)}["V=30 | f[1,1]"]


def test_statuses():
    e = {"table": "table2", "key": "V=30 | f[1,1]", "published": 4.92, "computed": 4.9271,
         "exact": 4.927072, "exact_method": "x", "evidence": "y"}
    errata = {("table2", "V=30 | f[1,1]"): e}
    assert _synthetic(4.92, 4.924, {}).status == "match"
    assert _synthetic(4.92, 4.926, {}).status == "mismatch"
    assert _synthetic(4.92, 4.9271, errata).status == "erratum"
    assert _synthetic(4.92, 4.9200, errata).status == "stale erratum"
    assert _synthetic(4.92, 4.9400, errata).status == "drifted erratum"
    assert set(FAILING) == {"mismatch", "stale erratum", "drifted erratum"}


def test_tolerance_is_half_a_unit_of_the_last_digit():
    assert tolerance(2) == pytest.approx(0.005)
    assert 0.0049 < tolerance(2) < 0.0051
    assert tolerance(0) == pytest.approx(0.5)


def test_pending_numbers_are_reported_not_failed():
    checks = compare_rows("table3", [])
    assert checks and all(c.status == "pending" for c in checks)
    assert np.isnan(checks[0].computed)


def test_hybrid_prediction_is_close_to_the_exact_delay_margin():
    """Table 6 reproduced: hybrid - exact within 1 % wherever Eq. (27) is met."""
    hybrid = reproduce("table6").rows
    exact = reproduce("table6", reference=True).rows
    for h, x in zip(hybrid, exact):
        assert h["criterion"] < 1e-2
        assert abs(h["tau_c"] - x["tau_c"]) / x["tau_c"] < 1e-2, h["V"]
        assert abs(h["omega_c"] - x["omega_c"]) / x["omega_c"] < 2e-3, h["V"]


def test_report_counts_every_published_table():
    from airfoil_delay.regression import report
    text = report()
    for t in table_ids():
        assert f"| {load_table(t)['title']} |" in text
    assert "## Disagreements" in text and "failing |" in text
