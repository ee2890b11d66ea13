"""The paper's published numbers, as transcribed in ``data/published/*.json``.

Each file holds one table (or the numbers quoted in the text) with its source,
the printed precision of every column and the OCR corrections made. This module
flattens a table into individual numbers keyed like ``"V=30 | f[1,1]"``: the row,
the column and the entry. The same flattening is applied to computed rows, so
published and computed numbers are compared key by key.
"""
import dataclasses
import json
import math

from .paths import published_dir

__all__ = ["Number", "load_table", "table_ids", "flatten", "published_numbers", "row_label"]


@dataclasses.dataclass(frozen=True)
class Number:
    """One printed number: its table, key, value and printed decimals."""

    table: str
    key: str
    value: float
    decimals: int


def table_ids():
    """Identifiers of the transcribed tables (``table1`` ... ``table11``, ``text``)."""
    ids = [p.stem for p in published_dir().glob("*.json")]
    return sorted(ids, key=lambda s: (s == "text", int(s[5:]) if s[5:].isdigit() else 0, s))


def load_table(table_id):
    """The raw transcription of one table (a dict, as in the JSON file)."""
    path = published_dir() / f"{table_id}.json"
    if not path.is_file():
        raise ValueError(f"no published table {table_id!r}; known: {', '.join(table_ids())}")
    return json.loads(path.read_text(encoding="utf-8"))


def row_label(meta, row):
    """``"V=25"``, ``"case=30+, order=3"`` or ``"V_f"``: the row's identity in keys."""
    def text(x):  # 30.0 and 30 are the same row
        return str(int(x)) if isinstance(x, float) and x.is_integer() else str(x)
    if meta["row_key"] == ["quantity"]:  # quoted numbers are named by themselves
        return text(row["quantity"])
    return ", ".join(f"{k}={text(row[k])}" for k in meta["row_key"])


def entries(kind, value):
    """(suffix, number) pairs of one cell, by the column's kind."""
    if kind in ("scalar", "int"):
        yield "", value
    elif kind == "pair":  # a ± bi, stored as [a, b]
        yield ".re", value[0]
        yield ".im", value[1]
    elif kind == "vector":
        for i, x in enumerate(value):
            yield f"[{i}]", x
    elif kind == "matrix":
        for i, r in enumerate(value):
            for j, x in enumerate(r):
                yield f"[{i},{j}]", x
    else:
        raise ValueError(f"unknown column kind {kind!r}")


def flatten(meta, rows):
    """Flatten rows of a table into ``{key: (value, decimals)}``.

    ``meta`` is the table's transcription (for column kinds and precision);
    ``rows`` are published or computed rows with the same columns. Columns of
    kind ``index`` and ``text`` are not numbers to compare; a JSON ``null`` in a
    vector stands for infinity (an unweighted Bryson maximum), elsewhere for a
    value that does not exist (nan).
    """
    out = {}
    for row in rows:
        label = row_label(meta, row)
        for col, spec in meta["columns"].items():
            if spec["kind"] in ("index", "text") or col not in row:
                continue
            decimals = spec.get("decimals", 0)
            if decimals == "per row":  # computed rows take the published row's precision
                decimals = row.get("decimals", 0)
            for suffix, x in entries(spec["kind"], row[col]):
                key = f"{label} | {col}{suffix}" if label else f"{col}{suffix}"
                if x is None:  # JSON null: an unweighted maximum (vector) or no value
                    x = math.inf if spec["kind"] == "vector" else math.nan
                out[key] = (float(x), int(decimals))
    return out


def published_numbers(table_id):
    """Every published number of a table, as ``{key: Number}``."""
    meta = load_table(table_id)
    return {k: Number(table_id, k, v, d) for k, (v, d) in flatten(meta, meta["rows"]).items()}
