import math

import numpy as np
import pytest
from airfoil_delay import AirfoilParameters


def test_defaults_are_table1_with_derived_values():
    p = AirfoilParameters()
    assert (p.m, p.a_bar, p.b, p.k_h, p.k_alpha) == (2.049, -0.6847, 0.135, 2844.4, 6.833)
    # Table 1: x_alpha = 0.0873 - (1 + a) b, I_alpha = m x_alpha^2 + 0.0517
    assert p.x_alpha == pytest.approx(0.0873 - (1 - 0.6847) * 0.135, rel=1e-15)
    assert p.I_alpha == pytest.approx(2.049 * p.x_alpha ** 2 + 0.0517, rel=1e-15)
    assert p.is_paper()
    assert not p.replace(m=2.0).is_paper()


@pytest.mark.parametrize("field", ["s_p", "m", "b", "k_alpha", "k_h", "rho_a", "I_cg"])
@pytest.mark.parametrize("value", [0.0, -1.0])
def test_positive_fields_reject_non_positive(field, value):
    with pytest.raises(ValueError, match=field):
        AirfoilParameters(**{field: value})


@pytest.mark.parametrize("field", ["c_alpha", "c_h"])
def test_damping_may_be_zero_but_not_negative(field):
    assert getattr(AirfoilParameters(**{field: 0.0}), field) == 0.0
    with pytest.raises(ValueError, match=f"{field} must be >= 0"):
        AirfoilParameters(**{field: -0.1})


@pytest.mark.parametrize("value", [math.nan, math.inf, "heavy", None])
def test_non_finite_or_non_numeric_rejected(value):
    with pytest.raises(ValueError, match="m must be"):
        AirfoilParameters(m=value)


def test_a_bar_range():
    with pytest.raises(ValueError, match=r"a_bar must be <= 1"):
        AirfoilParameters(a_bar=1.5)
    with pytest.raises(ValueError, match=r"a_bar must be >= -1"):
        AirfoilParameters(a_bar=-1.5)


def test_structural_mass_is_positive_definite_for_any_valid_airfoil():
    for x_cg, I_cg in ((0.5, 1e-6), (-0.3, 0.2), (0.0873, 0.0517)):
        p = AirfoilParameters(x_cg=x_cg, I_cg=I_cg)
        assert np.linalg.det(p.structural_mass()) == pytest.approx(p.m * I_cg)
        assert np.linalg.eigvalsh(p.structural_mass())[0] > 0


def test_replace_validates():
    with pytest.raises(ValueError, match="k_h"):
        AirfoilParameters().replace(k_h=-5)
