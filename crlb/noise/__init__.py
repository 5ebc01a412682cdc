"""Noise models of a ranging link and their construction from plain data.

The paper's LOS Gaussian / NLOS ex-Gaussian mixture and its parts
(:class:`Gaussian`, :class:`ExGaussian`, :class:`Mixture`, :func:`los_nlos`),
plus the densities used to show where Theorem 1's assumptions fail
(:class:`Exponential`, :class:`Uniform`). :func:`noise_from_spec` and
:func:`load_noise_file` build them from mappings and TOML/JSON files.
"""

from ._models import ExGaussian, Exponential, Gaussian, Mixture, NoiseModel, Uniform, los_nlos
from ._spec import load_noise_file, noise_from_spec

__all__ = [
    "ExGaussian",
    "Exponential",
    "Gaussian",
    "Mixture",
    "NoiseModel",
    "Uniform",
    "load_noise_file",
    "los_nlos",
    "noise_from_spec",
]
