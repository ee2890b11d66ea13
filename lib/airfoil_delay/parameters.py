"""Geometrical and physical parameters of the airfoil (Table 1 of the paper)."""
import dataclasses

import numpy as np

from ._validation import finite_scalar

__all__ = ["AirfoilParameters"]

# name: (lower bound, bound excluded?, meaning and unit): the allowed ranges.
_FIELDS = {
    "s_p": (0.0, True, "span of the airfoil, m"),
    "m": (0.0, True, "airfoil mass, kg"),
    "a_bar": (-1.0, False, "dimensionless distance of the elastic axis from midchord, in [-1, 1]"),
    "b": (0.0, True, "semichord, m"),
    "k_alpha": (0.0, True, "torsional stiffness, N m/rad"),
    "k_h": (0.0, True, "plunging stiffness, N/m"),
    "c_alpha": (0.0, False, "pitch damping, N m s/rad"),
    "c_h": (0.0, False, "plunge damping, N s/m"),
    "rho_a": (0.0, True, "air density, kg/m^3"),
    "I_cg": (0.0, True, "moment of inertia about the centre of mass, kg m^2"),
    "x_cg": (None, False, "distance of the centre of mass from the leading edge, m"),
}


@dataclasses.dataclass(frozen=True, init=False)
class AirfoilParameters:
    """Parameters of the two-degree-of-freedom airfoil, defaulting to Table 1.

    Table 1 gives two derived quantities as formulas, which are kept as such:

    * ``x_alpha = x_cg - (1 + a_bar) b`` (distance of the elastic axis from the
      centre of mass; ``x_cg = 0.0873`` m),
    * ``I_alpha = m x_alpha**2 + I_cg`` (parallel-axis theorem; ``I_cg = 0.0517`` kg m²).

    Parameters
    ----------
    s_p, m, a_bar, b, k_alpha, k_h, c_alpha, c_h, rho_a, I_cg, x_cg : float
        See Table 1. Masses, stiffnesses, lengths and density must be positive,
        damping coefficients non-negative, ``a_bar`` in [-1, 1]; all finite.

    Raises
    ------
    ValueError
        If a field is unknown, not finite or outside its allowed range.

    Examples
    --------
    >>> p = AirfoilParameters()
    >>> round(p.x_alpha, 4), round(p.I_alpha, 4)
    (0.0447, 0.0558)
    >>> p.replace(m=3.0).m
    3.0
    """

    s_p: float = 1.0
    m: float = 2.049
    a_bar: float = -0.6847
    b: float = 0.135
    k_alpha: float = 6.833
    k_h: float = 2844.4
    c_alpha: float = 0.036
    c_h: float = 27.43
    rho_a: float = 1.225
    I_cg: float = 0.0517
    x_cg: float = 0.0873

    def __init__(self, **fields):
        unknown = sorted(set(fields) - set(_FIELDS))
        if unknown:
            raise ValueError(f"AirfoilParameters has no field {', '.join(unknown)}; its fields are "
                             f"{', '.join(_FIELDS)} (Table 1)")
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, fields.get(f.name, f.default))
        self.__post_init__()

    def __post_init__(self):
        for name, (low, low_open, meaning) in _FIELDS.items():
            try:
                value = finite_scalar(name, getattr(self, name), low=low, low_open=low_open,
                                      high=1.0 if name == "a_bar" else None)
            except ValueError as err:
                raise ValueError(f"AirfoilParameters.{err} ({meaning})") from None
            object.__setattr__(self, name, value)
        # M_s is then positive definite: det M_s = m I_cg > 0 (parallel-axis theorem).

    @property
    def x_alpha(self):
        """Distance of the elastic axis from the centre of mass, m (Table 1)."""
        return self.x_cg - (1.0 + self.a_bar) * self.b

    @property
    def I_alpha(self):
        """Moment of inertia about the elastic axis, kg m² (Table 1)."""
        return self.m * self.x_alpha ** 2 + self.I_cg

    def structural_mass(self):
        """Structural mass matrix M_s of Eq. (5)."""
        mx = self.m * self.x_alpha
        return np.array([[self.m, mx], [mx, self.I_alpha]])

    def replace(self, **changes):
        """Return a copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def is_paper(self):
        """True when every field has its Table 1 value."""
        return self == AirfoilParameters()

    def as_dict(self):
        """The fields as a plain dict (for JSON and papermill parameters)."""
        return dataclasses.asdict(self)


def _check_unit_fields():  # pragma: no cover - guards the table above
    names = {f.name for f in dataclasses.fields(AirfoilParameters)}
    assert names == set(_FIELDS), names - set(_FIELDS)


_check_unit_fields()
