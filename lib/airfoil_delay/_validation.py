"""Input checks shared by the public functions.

Every check raises ``ValueError`` naming the parameter and the allowed range, so
that bad input never turns into a silent wrong number.
"""
import math

import numpy as np

__all__ = ["finite_scalar", "finite_array", "finite_result", "square_matrix", "speeds", "integer", "matrix"]


def finite_scalar(name, value, *, low=None, high=None, low_open=False, high_open=False):
    """Return ``value`` as a float after checking it is finite and in range.

    ``low``/``high`` are inclusive bounds unless ``low_open``/``high_open``. Strings and
    booleans are refused (``"30"`` or ``True`` are not speeds).
    """
    if isinstance(value, (str, bytes, bool, np.bool_)) or (isinstance(value, np.ndarray) and value.ndim):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    if isinstance(value, (complex, np.complexfloating)) and value.imag != 0:
        raise ValueError(f"{name} must be a real number, got {value!r}")
    try:
        x = float(np.real(value)) if isinstance(value, (complex, np.complexfloating)) else float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {x!r}")
    if low is not None and (x < low or (low_open and x == low)):
        raise ValueError(f"{name} must be {'>' if low_open else '>='} {low}, got {x!r}")
    if high is not None and (x > high or (high_open and x == high)):
        raise ValueError(f"{name} must be {'<' if high_open else '<='} {high}, got {x!r}")
    return x


def finite_array(name, value, *, dtype=float, ndim=None, allow_inf=False, allow_nan=False):
    """Return ``value`` as an ndarray after checking that every entry is finite.

    With a real ``dtype`` (the default), complex input is refused rather than cast
    (numpy would drop the imaginary part with only a warning); so are strings and booleans.
    """
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of numbers") from None
    if raw.dtype.kind not in "iufc":
        raise ValueError(f"{name} must be an array of numbers, got {raw.dtype.name} values")
    if np.iscomplexobj(raw) and not np.issubdtype(np.dtype(dtype), np.complexfloating):
        if np.any(np.imag(raw) != 0):
            raise ValueError(f"{name} must be real, got complex values")
        raw = np.real(raw)
    try:
        a = np.asarray(raw, dtype=dtype)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of numbers") from None
    if ndim is not None and a.ndim != ndim:
        raise ValueError(f"{name} must have {ndim} dimension(s), got shape {a.shape}")
    bad = (np.isinf(a) & (not allow_inf)) | (np.isnan(a) & (not allow_nan))
    if np.any(bad):
        allowed = " (or inf)" if allow_inf else " (or nan)" if allow_nan else ""
        raise ValueError(f"{name} must contain only finite values{allowed}")
    return a


def finite_result(what, *arrays):
    """Raise a ValueError saying which input overflowed unless every array is finite (``what``: the
    message's start, or a callable giving it, built only then)."""
    for a in arrays:
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{what() if callable(what) else what}: the model's matrices overflow (non-finite entries)")
    return arrays[0] if len(arrays) == 1 else arrays


def square_matrix(name, value, n=None, *, dtype=float):
    """Return a finite square matrix (at least 1 x 1), of size ``n`` when given."""
    a = finite_array(name, value, dtype=dtype, ndim=2)
    if a.shape[0] != a.shape[1]:
        raise ValueError(f"{name} must be square, got shape {a.shape}")
    if a.shape[0] == 0:
        raise ValueError(f"{name} must be at least 1 x 1, got shape {a.shape}")
    if n is not None and a.shape[0] != n:
        raise ValueError(f"{name} must be {n}x{n}, got shape {a.shape}")
    return a


def speeds(value, name="V"):
    """Return flow speeds as a float array, checking they are finite and >= 0."""
    v = finite_array(name, value)
    if np.any(v < 0):
        raise ValueError(f"{name} (flow speed, m/s) must be >= 0, got min {v.min()!r}")
    return v


def matrix(name, value, shape):
    """Return a finite real matrix of the given shape (``None`` for a free dimension)."""
    a = finite_array(name, value, ndim=2)
    if any(want is not None and got != want for got, want in zip(a.shape, shape)):
        want = " x ".join("any" if w is None else str(w) for w in shape)
        raise ValueError(f"{name} must be {want}, got shape {a.shape}")
    return a


def integer(name, value, *, low=None, high=None):
    """Return ``value`` as an int after checking it is an integer in ``[low, high]``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        if isinstance(value, (float, np.floating)) and float(value).is_integer():
            value = int(value)
        else:
            raise ValueError(f"{name} must be an integer, got {value!r}")
    value = int(value)
    if (low is not None and value < low) or (high is not None and value > high):
        bounds = f"[{low if low is not None else '-inf'}, {high if high is not None else 'inf'}]"
        raise ValueError(f"{name} must be an integer in {bounds}, got {value}")
    return value
