"""Symbolic (sympy) counterparts of crlb's formulas, used as independent checks.

Each submodule derives one part of the theory with sympy and offers lambdified
numeric versions; :mod:`crlb.symbolic.noise` holds the noise densities and the
integrands of the Fisher information scalar :math:`g(p)` of Theorem 1.
"""

from .noise import (
    alpha,
    alpha_derivative_limit,
    exgaussian_density,
    fisher_information_limit,
    fisher_integrand,
    fisher_integrand_alpha_derivative,
    gaussian_density,
    gaussian_fisher_information,
    mixture_density,
    n,
    numeric_integrands,
    sigma,
    tau,
)

__all__ = [
    "alpha",
    "alpha_derivative_limit",
    "exgaussian_density",
    "fisher_information_limit",
    "fisher_integrand",
    "fisher_integrand_alpha_derivative",
    "gaussian_density",
    "gaussian_fisher_information",
    "mixture_density",
    "n",
    "numeric_integrands",
    "sigma",
    "tau",
]

# The symbolic geometry matrix, the derivations of the paper's results, and the
# registry behind ``crlb derive`` (``derive`` the function shadows the module of
# the same name; import from ``crlb.symbolic.derive`` for its other names).
from .derive import THEOREMS, Derivation, derive
from .geometry import (
    angle_symbols,
    geometry_matrix,
    lambdify_geometry,
    paper_geometry_matrix,
    position_symbols,
)
from .ins import derive_ins, ins_information, paper_ins_information
from .laws import (
    angle_expectation,
    angle_moment,
    derive_agent_law,
    derive_anchor_law,
    exact_agent_increment,
    paper_agent_increment,
)
from .separation import derive_separation, independent_expectation, mixture_information_limit

__all__ += [
    "THEOREMS",
    "Derivation",
    "angle_expectation",
    "angle_moment",
    "angle_symbols",
    "derive",
    "derive_agent_law",
    "derive_anchor_law",
    "derive_ins",
    "derive_separation",
    "exact_agent_increment",
    "geometry_matrix",
    "independent_expectation",
    "ins_information",
    "lambdify_geometry",
    "mixture_information_limit",
    "paper_agent_increment",
    "paper_geometry_matrix",
    "paper_ins_information",
    "position_symbols",
]
