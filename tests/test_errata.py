"""The errata are written only on request, and the request says what changes."""
import json

import airfoil_delay.paper.errata as errata_mod
import airfoil_delay.paper.regression as regression
import pytest
from airfoil_delay.paper import owner
from airfoil_delay.paper.errata import UNREVIEWED, apply, plan


@pytest.fixture
def scratch_errata(tmp_path, monkeypatch):
    path = tmp_path / "errata.json"
    path.write_text(regression.errata_path().read_text(encoding="utf-8"), encoding="utf-8")
    monkeypatch.setattr(regression, "errata_path", lambda: path)
    monkeypatch.setattr(errata_mod, "errata_path", lambda: path)
    return path


def test_plan_reports_added_removed_and_moved(scratch_errata):
    body = json.loads(scratch_errata.read_text(encoding="utf-8"))
    entries = body["errata"]
    real = next(e for e in entries if e["key"] == "V=30 | f[1,1]" and e["table"] == "table2")
    entries.remove(real)
    stale = {**real, "key": "V=30 | f[0,0]", "published": 16.91, "computed": 16.9}
    moved = next(e for e in entries if e["table"] == "table4" and e["key"] == "V=35 | g[1,0]")
    moved["computed"] = 85.1
    entries.append(stale)
    scratch_errata.write_text(json.dumps(body), encoding="utf-8")
    p = plan(["table2", "table4"])
    assert [e["key"] for e in p.added] == ["V=30 | f[1,1]"]
    assert p.added[0]["evidence"] == UNREVIEWED  # a person must write why
    assert [e["key"] for e in p.removed] == ["V=30 | f[0,0]"]
    assert [(o["key"], n["computed"]) for o, n in p.moved] == [("V=35 | g[1,0]", 85.024572)]
    assert "1 added, 1 removed, 1 moved" in p.text()
    apply(p)
    after = plan(["table2", "table4"])
    assert after.empty and after.kept == p.kept + 2
    written = json.loads(scratch_errata.read_text(encoding="utf-8"))["errata"]
    assert len(written) == len(entries) - 1 + 1
    assert not scratch_errata.with_name(".errata.json.tmp").exists()


def test_owner_of_a_quote():
    assert owner("text", "fig7_tau_c_group_minus | value") == "fig7"
    assert owner("text", "tau_c_V60 | value") == "table6_quotes"
    assert owner("table11", "case=25- | tau_c") == "table11"
