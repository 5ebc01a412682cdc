"""The mirror detector's second criterion: the filter's own spread against the causal CRLB.

The particle filter computes no bounds, so this check is a separate step: it takes a
:class:`~crlb.vehicular.FilterResult` and the causal bound of the same simulation
(:func:`~crlb.vehicular.scenario_bounds`) and flags the vehicle-steps whose particle
spread is far above what the bound allows. No truth enters.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from crlb._lib.validate import real
from crlb.errors import InvalidParameterError

from ._filter import FilterResult, FilterSettings

__all__ = ["consistency_flags"]


def consistency_flags(
    result: FilterResult, bounds: Any, factor: float | None = None
) -> NDArray[np.bool_]:
    """Vehicle-steps whose particle spread exceeds ``factor`` times the causal CRLB.

    Parameters
    ----------
    result : FilterResult
        From :func:`~crlb.vehicular.run_filter`; its ``spread`` (the weighted
        particle cloud's ``sqrt(trace(cov))``, shape (T, N)) is compared.
    bounds : MobileBounds or array_like, shape (T, N)
        The reference RMSE [m]: a :class:`~crlb.mobile.MobileBounds` of the same
        simulation (its ``causal_rmse``, the filtering bound: the filter is
        causal) or the array itself. ``inf`` (not identifiable) never flags.
    factor : float, optional
        The factor, > 0; default :attr:`FilterSettings.spread_factor` (3).

    Returns
    -------
    ndarray of bool, shape (T, N)
        ``result.spread > factor * reference``.

    Raises
    ------
    InvalidParameterError
        ``factor`` not a finite number > 0; ``bounds`` without a causal bound,
        not finite-or-inf non-negative numbers, or not of the result's shape.

    Notes
    -----
    A cloud that straddles the road axis (a bimodal posterior) has a spread of
    the order of the road's width, far above the bound; a cloud locked tight
    on the mirror image does not, and is caught by the ``mirror`` flag's mass
    criteria instead. The two criteria are complementary.

    Examples
    --------
    >>> from crlb.vehicular import (FilterSettings, Scenario, run_filter,
    ...                             scenario_bounds, simulate)
    >>> sim = simulate(Scenario(n_steps=3, vehicles_per_lane=1, radius=20.0), rng=0)
    >>> res = run_filter(sim, FilterSettings(n_particles=200), rng=1)
    >>> flags = consistency_flags(res, scenario_bounds(sim, smoothing=False))
    >>> flags.shape, flags.dtype
    ((3, 4), dtype('bool'))
    """
    k = FilterSettings().spread_factor if factor is None else real("factor", factor, minimum=0.0)
    reference = _reference(bounds)
    spread = result.spread
    if reference.shape != spread.shape:
        raise InvalidParameterError(
            f"bounds must have the filter result's shape (T, N) = {spread.shape}, got "
            f"{reference.shape}",
            param="bounds",
        )
    return spread > k * reference


def _reference(bounds: Any) -> NDArray[np.float64]:
    """The causal RMSE of a MobileBounds, or the array given, checked (>= 0, inf allowed)."""
    if hasattr(bounds, "causal_rmse"):
        if bounds.causal_rmse is None:
            raise InvalidParameterError(
                "bounds has no causal bound: use scenario_bounds(sim, causal=True)",
                param="bounds",
            )
        ref = np.asarray(bounds.causal_rmse, dtype=float)
    else:
        raw = np.asarray(bounds)
        if raw.dtype.kind not in "iuf":
            raise InvalidParameterError(
                f"bounds must be a MobileBounds or an array of RMSE values, got {raw.dtype} "
                "entries",
                param="bounds",
            )
        ref = raw.astype(float)
    if np.any(ref < 0) or np.any(np.isnan(ref)):
        raise InvalidParameterError(
            "bounds must be RMSE values >= 0 (inf where not identifiable)", param="bounds"
        )
    return ref
