r"""Which noise model do measured errors support? A table by AIC and BIC.

:func:`compare_noise_models` fits several families of :data:`FAMILIES` to the
same errors (:func:`fit_noise`, unlabelled) and ranks them by BIC (or AIC).
A family the errors cannot identify is listed with the reason instead of a
score (on Gaussian errors the mixtures have no NLOS tail to fit).

>>> import numpy as np
>>> x = np.random.default_rng(3).normal(0.0, 1.0, 1000)
>>> cmp = compare_noise_models(x, ["gaussian", "los_nlos"])
>>> cmp.best, cmp.failures["los_nlos"].reason in ("tau_collapse", "flat_likelihood", "no_nlos")
('gaussian', True)

The criteria are :math:`AIC = 2k - 2\hat\ell` and :math:`BIC = k \ln n -
2\hat\ell` (lower is better); the weights are :math:`e^{-\Delta_i/2} / \sum_j
e^{-\Delta_j/2}`. The one-component families are edges of the mixtures
(:math:`\alpha = 1` or 0), where likelihood-ratio tests lose their
:math:`\chi^2` law; the criteria remain usable as rankings, BIC being the
consistent one (it picks the true family as :math:`n \to \infty`).
"""

from __future__ import annotations

import math
import types
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.frozen import freeze_arrays
from crlb.errors import InvalidParameterError, NotIdentifiableError

from ._data import as_errors
from ._families import FAMILIES, family
from ._fit import NoiseFit, fit_noise

__all__ = ["DEFAULT_MODELS", "ModelComparison", "compare_noise_models"]

DEFAULT_MODELS = ("gaussian", "exgaussian", "los_nlos", "gaussian_mixture")


@dataclass(frozen=True, eq=False)
class ModelComparison:
    """Noise families fitted to the same errors, best first.

    Attributes
    ----------
    models : tuple of str
        The families, ranked by ``criterion`` (lower first); those that could
        not be fitted come last.
    loglik, aic, bic : ndarray
        Per model (aligned with ``models``; nan for a failed fit).
    k : ndarray of int
        Free parameters per model.
    delta : ndarray
        ``criterion`` minus its minimum (0 for the best model).
    weight : ndarray
        :math:`e^{-\\Delta/2}` normalized over the fitted models (0 for a failure).
    criterion : str
        ``"bic"`` or ``"aic"``.
    n : int
        Number of errors.
    fits : mapping of str to NoiseFit
        The fits that succeeded (read-only).
    failures : mapping of str to NotIdentifiableError
        The families that the errors do not identify, with the reason (read-only).
    """

    models: tuple[str, ...]
    loglik: NDArray[np.float64]
    k: NDArray[np.int64]
    aic: NDArray[np.float64]
    bic: NDArray[np.float64]
    delta: NDArray[np.float64]
    weight: NDArray[np.float64]
    criterion: str
    n: int
    fits: Mapping[str, NoiseFit]
    failures: Mapping[str, NotIdentifiableError]

    def __post_init__(self) -> None:
        object.__setattr__(self, "fits", types.MappingProxyType(dict(self.fits)))
        object.__setattr__(self, "failures", types.MappingProxyType(dict(self.failures)))
        freeze_arrays(self)

    @property
    def best(self) -> str:
        """The family with the lowest ``criterion``."""
        return self.models[0]

    @property
    def best_fit(self) -> NoiseFit:
        """The fit of :attr:`best`."""
        return self.fits[self.best]

    def table(self) -> str:
        """The ranking as a text table, with the reason for each family not fitted."""
        crit = self.criterion.upper()
        lines = [
            f"{'model':<17} {'k':>2} {'loglik':>12} {'AIC':>12} {'BIC':>12} "
            f"{'d' + crit:>9} {'weight':>7} {'g [1/m^2]':>11}"
        ]
        for i, name in enumerate(self.models):
            if name in self.failures:
                lines.append(
                    f"{name:<17} {int(self.k[i]):>2}  not identifiable: "
                    f"{self.failures[name].reason}"
                )
                continue
            lines.append(
                f"{name:<17} {int(self.k[i]):>2} {self.loglik[i]:12.6g} {self.aic[i]:12.6g} "
                f"{self.bic[i]:12.6g} {self.delta[i]:9.3f} {self.weight[i]:7.3f} "
                f"{self.fits[name].g:11.5g}"
            )
        lines.append(f"n = {self.n}; best by {crit}: {self.best} ({FAMILIES[self.best]})")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready table: one row per model (with its fit, or the reason it failed)."""
        rows = []
        for i, name in enumerate(self.models):
            row: dict[str, Any] = {"model": name, "k": int(self.k[i])}
            if name in self.failures:
                exc = self.failures[name]
                row.update(identifiable=False, reason=exc.reason, message=str(exc))
            else:
                row.update(
                    identifiable=True,
                    loglik=float(self.loglik[i]),
                    aic=float(self.aic[i]),
                    bic=float(self.bic[i]),
                    delta=float(self.delta[i]),
                    weight=float(self.weight[i]),
                    g=self.fits[name].g,
                    fit=self.fits[name].to_dict(),
                )
            rows.append(row)
        return {"criterion": self.criterion, "n": self.n, "best": self.best, "models": rows}


def compare_noise_models(
    errors: ArrayLike,
    models: Sequence[str] = DEFAULT_MODELS,
    *,
    loc: float | None = None,
    criterion: str = "bic",
    confidence: float = 0.95,
) -> ModelComparison:
    """Fit several noise families to measured errors and rank them by BIC or AIC.

    Parameters
    ----------
    errors : array_like, shape (n,)
        Measured errors (measured minus true range) [m]. Labels are not used:
        the criteria compare likelihoods of the errors alone.
    models : sequence of str
        Families of :data:`FAMILIES` (default: Gaussian, ex-Gaussian, the
        paper's mixture, the two-Gaussian mixture).
    loc : float, optional
        Fix the LOS location [m] in every family; fitted if None.
    criterion : {"bic", "aic"}
        The ranking.
    confidence : float
        Level of the intervals of the fits.

    Returns
    -------
    ModelComparison

    Raises
    ------
    InvalidParameterError
        Bad errors, an unknown or repeated family, an unknown criterion.
    NotIdentifiableError
        If no family can be fitted (the first family's error).

    Examples
    --------
    >>> from crlb.noise import ExGaussian, Gaussian, los_nlos
    >>> x = los_nlos(0.6, Gaussian(1.0), ExGaussian(1.0, tau=5.0)).sample(3000, rng=4)
    >>> cmp = compare_noise_models(x)
    >>> cmp.best, round(float(cmp.weight[0]), 2)
    ('los_nlos', 1.0)
    """
    x = as_errors(errors)
    if criterion not in ("bic", "aic"):
        raise InvalidParameterError(
            f"criterion must be 'bic' or 'aic', got {criterion!r}", param="criterion"
        )
    names = list(models) if not isinstance(models, str) else [models]
    if not names or len(set(names)) != len(names):
        raise InvalidParameterError(
            f"models must be distinct family names, got {models!r}", param="models"
        )
    fits: dict[str, NoiseFit] = {}
    failures: dict[str, NotIdentifiableError] = {}
    for name in names:
        try:
            fits[name] = fit_noise(x, name, loc=loc, confidence=confidence)
        except NotIdentifiableError as exc:
            failures[name] = exc
    if not fits:
        raise failures[names[0]]
    score = {name: getattr(fit, criterion) for name, fit in fits.items()}
    ranked = sorted(fits, key=score.__getitem__) + [n for n in names if n in failures]
    best = score[ranked[0]]
    nan = math.nan

    def column(attr: str) -> NDArray[np.float64]:
        return np.array([getattr(fits[n], attr) if n in fits else nan for n in ranked])

    delta = np.array([score[n] - best if n in fits else nan for n in ranked])
    w = np.where(np.isfinite(delta), np.exp(-0.5 * np.nan_to_num(delta, nan=np.inf)), 0.0)
    return ModelComparison(
        models=tuple(ranked),
        loglik=column("loglik"),
        k=np.array([len(family(n, loc).names) for n in ranked]),
        aic=column("aic"),
        bic=column("bic"),
        delta=delta,
        weight=w / w.sum(),
        criterion=criterion,
        n=len(x),
        fits=fits,
        failures=failures,
    )
