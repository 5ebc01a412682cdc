"""Noise models of a ranging link and their construction from plain data.

The paper's LOS Gaussian / NLOS ex-Gaussian mixture and its parts
(:class:`Gaussian`, :class:`ExGaussian`, :class:`Mixture`, :func:`los_nlos`),
plus the densities used to show where Theorem 1's assumptions fail
(:class:`Exponential`, :class:`Uniform`), all behind the interface
:class:`NoiseModel`. Parameters after the first are keyword-only and the
location is ``loc`` in every model; ``to_scipy()`` gives the equal
:mod:`scipy.stats` distribution. :func:`noise_from_spec` and
:func:`load_noise_file` build models from mappings and TOML/JSON files.

From measurements: :func:`fit_los_nlos` fits the paper's mixture to measured
ranging errors by maximum likelihood (:func:`fit_noise` any family of
:data:`FAMILIES`), :func:`compare_noise_models` ranks the families by AIC/BIC,
:func:`empirical` is a kernel density estimate, and :func:`from_scipy` takes
any continuous :mod:`scipy.stats` distribution; :func:`read_errors` reads
measured errors (and LOS/NLOS labels) from a CSV file.

Examples
--------
>>> from crlb.noise import ExGaussian, Gaussian, los_nlos
>>> p = los_nlos(0.5, Gaussian(1.0), ExGaussian(1.0, tau=5.0))
>>> p.weights, p.components[1]
((0.5, 0.5), ExGaussian(sigma=1.0, tau=5.0, loc=0.0))
"""

from typing import TYPE_CHECKING

from crlb._lib.lazy import by_module, lazy_attributes

from ._base import NoiseModel
from ._models import ExGaussian, Exponential, Gaussian, Mixture, Uniform, los_nlos, paper_mixture
from ._spec import load_noise_file, noise_from_spec

if TYPE_CHECKING:
    from ._compare import ModelComparison, compare_noise_models
    from ._data import read_errors
    from ._empirical import EmpiricalFit, EmpiricalNoise, bandwidth_rule, empirical
    from ._families import FAMILIES
    from ._fit import NoiseFit, fit_los_nlos, fit_noise
    from ._scipy import ScipyNoise, from_scipy

__all__ = [
    "FAMILIES",
    "EmpiricalFit",
    "EmpiricalNoise",
    "ExGaussian",
    "Exponential",
    "Gaussian",
    "Mixture",
    "ModelComparison",
    "NoiseFit",
    "NoiseModel",
    "ScipyNoise",
    "Uniform",
    "bandwidth_rule",
    "compare_noise_models",
    "empirical",
    "fit_los_nlos",
    "fit_noise",
    "from_scipy",
    "load_noise_file",
    "los_nlos",
    "noise_from_spec",
    "paper_mixture",
    "read_errors",
]

# fitting to measurements loads on first use, so that `crlb g` and `crlb bound` do not pay for it
__getattr__, __dir__ = lazy_attributes(
    __name__,
    by_module(
        {
            "._compare": ("ModelComparison", "compare_noise_models"),
            "._data": ("read_errors",),
            "._empirical": ("EmpiricalFit", "EmpiricalNoise", "bandwidth_rule", "empirical"),
            "._families": ("FAMILIES",),
            "._fit": ("NoiseFit", "fit_los_nlos", "fit_noise"),
            "._scipy": ("ScipyNoise", "from_scipy"),
        }
    ),
    globals(),
)
