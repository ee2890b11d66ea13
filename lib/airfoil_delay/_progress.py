"""Progress of long loops: one line that updates in place, and leaves one clean line.

In a notebook kernel the line is a display updated in place; it ends as it started,
``label (N steps)``, so the stored output is one deterministic line (and nbval, which
sees the first display only, compares the same text). In a terminal it is a line of
stderr rewritten with a carriage return.
"""
import sys

__all__ = ["progress"]


def _kernel_display():
    """IPython's ``display`` when running in a notebook kernel, else None."""
    ipython = sys.modules.get("IPython")
    shell = ipython.get_ipython() if ipython is not None else None
    if getattr(shell, "kernel", None) is None:
        return None
    from IPython.display import display  # noqa: PLC0415 - optional: present in every kernel
    return display


def progress(items, label, min_items=100):
    """Iterate over ``items``, showing ``label (k/N steps)`` at every tenth for loops of
    ``min_items`` or more."""
    n = len(items)
    if n < min_items:
        yield from items
        return
    marks = {max(1, round(n * i / 10)) for i in range(1, 11)}
    final = f"{label} ({n} steps)"
    display = _kernel_display()
    if display is not None:
        handle = display({"text/plain": final}, raw=True, display_id=True)
        show = lambda text: handle.update({"text/plain": text}, raw=True)  # noqa: E731
    else:
        show = lambda text: print(f"\r{text}", end="", file=sys.stderr, flush=True)  # noqa: E731
    for k, item in enumerate(items, 1):
        yield item
        if k in marks and k < n:
            show(f"{label} ({k}/{n} steps)")
    if display is not None:
        show(final)
    else:
        print(f"\r{final}", file=sys.stderr, flush=True)
