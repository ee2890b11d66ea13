"""Executable companion to Sinou (2022), Eur. J. Mech. A/Solids 92, 104465.

Flutter of a two-degree-of-freedom airfoil under quasi-steady aerodynamics, its
active control by LQR or pole placement, and the effect of a feedback delay.
"""
from .parameters import AirfoilParameters
from .model import (
    structural_matrices, aerodynamic_matrices, system_matrices, state_space, eigenvalues,
    ModeBranches, mode_branches, flutter_speed, divergence_speed, frequency_crossing,
)
from .lqr import (
    bryson, LQRWeighting, LQR_CASES, lqr_gain, split_gain, join_gain, LQRDesign, design_lqr,
    closed_loop_poles, associate_poles,
)
from .tracking import track_eigenvalues
from .placement import robust_place, place_knv0, paper_poles, placement_families, correlation
from .delay import delay_margin_exact, frequency_sweep
from .hybrid import critical_delay_hybrid
from .simulation import simulate

__version__ = "0.1.0"

__all__ = [
    "AirfoilParameters", "structural_matrices", "aerodynamic_matrices", "system_matrices",
    "state_space", "eigenvalues", "ModeBranches", "mode_branches", "flutter_speed",
    "divergence_speed", "frequency_crossing", "bryson", "LQRWeighting", "LQR_CASES", "lqr_gain",
    "split_gain", "join_gain", "LQRDesign", "design_lqr", "closed_loop_poles", "associate_poles",
    "track_eigenvalues", "robust_place", "place_knv0", "paper_poles", "placement_families",
    "correlation", "delay_margin_exact", "frequency_sweep", "critical_delay_hybrid", "simulate",
]
