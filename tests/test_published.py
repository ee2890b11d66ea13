"""The transcription in data/published/: complete, consistent with its printed precision."""
import json
import math

import pytest
from airfoil_delay.paper.paths import published_dir
from airfoil_delay.paper.published import flatten, load_table, published_numbers, table_ids

ROWS = {"table1": 1, "table2": 1, "table3": 4, "table4": 36, "table5": 36, "table6": 36,
        "table7": 4, "table8": 2, "table9": 8, "table10": 22, "table11": 22}
NUMBER_KINDS = {"scalar", "int", "pair", "vector", "matrix"}


def test_every_table_is_transcribed():
    assert table_ids() == [f"table{k}" for k in range(1, 12)] + ["text"]
    for t, n in ROWS.items():
        assert len(load_table(t)["rows"]) == n, t


@pytest.mark.parametrize("table", sorted(ROWS) + ["text"])
def test_table_metadata(table):
    meta = load_table(table)
    assert meta["source"].startswith("J.-J. Sinou") and "104465" in meta["source"]
    for col, spec in meta["columns"].items():
        assert spec["kind"] in NUMBER_KINDS | {"index", "text"}, col
        if spec["kind"] in NUMBER_KINDS - {"int"}:
            assert "decimals" in spec, f"{table}.{col} has no printed precision"
    labels = [", ".join(str(r[k]) for k in meta["row_key"]) for r in meta["rows"]]
    assert len(set(labels)) == len(labels), "row keys must be unique"
    for c in meta["corrections"]:
        assert {"row", "column", "extracted", "transcribed", "reason"} <= set(c)


@pytest.mark.parametrize("table", sorted(ROWS) + ["text"])
def test_values_carry_no_more_digits_than_printed(table):
    for key, num in published_numbers(table).items():
        if not math.isinf(num.value):
            assert round(num.value, num.decimals) == pytest.approx(num.value, abs=1e-12), key


def test_corrected_cells():
    t5 = {r["V"]: r for r in load_table("table5")["rows"]}
    assert t5[60]["lambda12_uncontrolled"] == [15.92, 33.51]  # '15 92 + 33 51i'
    assert t5[52]["lambda12_controlled"] == [-13.57, 32.27]  # en dash for minus
    t4 = {r["V"]: r for r in load_table("table4")["rows"]}
    assert t4[60]["g"] == [[1086.73, 1093.52], [463.90, 1134.47]]  # ':' for ';'
    t11 = [r["case"] for r in load_table("table11")["rows"]]
    assert t11.count("34+") == 1 and t11.count("34-") == 1  # '34_' twice
    t8 = {r["case"]: r for r in load_table("table8")["rows"]}
    assert t8["30+"]["g"][0] == [-689.93, 2058.48]


def test_flatten_keys():
    nums = published_numbers("table2")
    assert nums["V=30 | f[1,1]"].value == 4.92 and nums["V=30 | f[1,1]"].decimals == 2
    assert nums["V=30 | lambda12_uncontrolled.im"].value == 27.14
    text = published_numbers("text")
    assert text["re_I0 | value"].decimals == 3
    q = published_numbers("table7")
    assert q["case=1 | y_max[2]"].value == math.inf  # null: not weighted
    # 36 speeds x (2 matrices x 4 entries)
    assert len(published_numbers("table4")) == 288


def test_files_are_plain_json():
    for path in published_dir().glob("*.json"):
        json.loads(path.read_text(encoding="utf-8"))


def test_flatten_rejects_unknown_kind():
    meta = {"row_key": [], "columns": {"x": {"kind": "tensor", "decimals": 1}}}
    with pytest.raises(ValueError, match="unknown column kind"):
        flatten(meta, [{"x": 1.0}])
