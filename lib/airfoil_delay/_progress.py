"""Progress of long loops, as deterministic text (so stored notebook outputs stay stable)."""
import sys

__all__ = ["progress"]


def progress(items, label, min_items=100):
    """Iterate over ``items``; loops of ``min_items`` or more print ``label: k/N`` on
    stderr at every tenth."""
    n = len(items)
    marks = {max(1, round(n * i / 10)) for i in range(1, 11)} if n >= min_items else set()
    for k, item in enumerate(items, 1):
        yield item
        if k in marks:
            print(f"{label}: {k}/{n}", file=sys.stderr, flush=True)
