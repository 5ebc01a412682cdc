r"""The road's mirror ambiguity, measured over replicates: with and without the lane prior.

V2V ranges on a nearly one-dimensional road do not tell a lane from its
mirror image across the road axis. :func:`mirror_study` runs replicates of
one Section VI configuration (spawned seeds: replicate ``r`` uses the same
scenario and filter seeds with and without the lane prior, common random
numbers) and reports, per replicate, the filter's error, the vehicles
mirror-locked at the last step (:func:`crlb.vehicular.mirror_locked`, from
the truth) and how often the filter's own detector
(``mirror`` of :class:`crlb.vehicular.FilterResult`, no truth) fires on the
mirror-locked vehicle-steps and on the others.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from crlb._lib.frozen import freeze_arrays
from crlb._lib.validate import integer

from ._config import config_from_mapping
from ._experiment import experiment, mirror_locked

__all__ = ["MirrorStudy", "mirror_study"]


@dataclass(frozen=True, eq=False)
class MirrorStudy:
    """Replicate-level results of :func:`mirror_study` (read-only arrays of shape (R,)).

    Attributes
    ----------
    lane_sigma : float or None
        The lane prior used (``None`` = none).
    mean_error, rmse : ndarray
        Filter error over vehicles and the steps after the burn-in [m].
    locked : ndarray of int
        Vehicles mirror-locked at the last step (truth-based).
    flag_locked, flag_good : ndarray
        Fraction of the mirror-locked / other vehicle-steps after the burn-in
        that the detector flags (NaN when there are none).
    """

    lane_sigma: float | None
    mean_error: NDArray[np.float64]
    rmse: NDArray[np.float64]
    locked: NDArray[np.int64]
    flag_locked: NDArray[np.float64]
    flag_good: NDArray[np.float64]

    def __post_init__(self) -> None:
        freeze_arrays(self)

    def summary(self) -> dict[str, float]:
        """Medians, 90th percentiles, lock and detector rates over the replicates."""
        locked = self.locked > 0
        return {
            "replicates": int(self.locked.size),
            "median_error": float(np.median(self.mean_error)),
            "p90_error": float(np.percentile(self.mean_error, 90)),
            "max_error": float(self.mean_error.max()),
            "locked_replicates": int(locked.sum()),
            "locked_vehicles": int(self.locked.sum()),
            "flag_on_locked": float(np.nanmean(self.flag_locked)) if locked.any() else np.nan,
            "flag_on_good": float(np.nanmean(self.flag_good)),
        }


def mirror_study(
    config: Mapping[str, Any], n_replicates: int, *, lane_sigma: float | None = None, seed=0
) -> MirrorStudy:
    """Replicates of one configuration: errors, mirror locks and the detector's firing.

    Parameters
    ----------
    config : mapping
        A configuration of :func:`crlb.vehicular.config_from_mapping` (its
        ``seed`` is replaced by the replicates' seeds).
    n_replicates : int
        Number of replicates ``R``.
    lane_sigma : float or None
        The lane prior (:class:`crlb.vehicular.Scenario`), applied on top of
        ``config``.
    seed : int or SeedSequence
        Spawned into one seed per replicate.

    Returns
    -------
    MirrorStudy

    Raises
    ------
    InvalidParameterError
        An invalid configuration or ``n_replicates < 1``.

    Examples
    --------
    >>> cfg = {"burn_in": 1, "bounds": False, "baseline": False, "filter": {"n_particles": 50},
    ...        "scenario": {"n_steps": 3, "vehicles_per_lane": 1, "radius": 20.0}}
    >>> s = mirror_study(cfg, 2, seed=0)
    >>> s.mean_error.shape, s.summary()["replicates"]
    ((2,), 2)
    """
    R = integer("n_replicates", n_replicates, minimum=1)
    seq = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    base = dict(config)
    scenario = {**dict(base.get("scenario", {})), "lane_sigma": lane_sigma}
    out = {k: np.empty(R) for k in ("mean_error", "rmse", "flag_locked", "flag_good")}
    locked = np.zeros(R, dtype=np.int64)
    for r, child in enumerate(seq.spawn(R)):
        cfg = config_from_mapping({**base, "scenario": scenario,
                                   "seed": int(child.generate_state(1)[0])})  # fmt: skip
        ex = experiment(cfg)
        b = cfg.burn_in
        err = ex.errors[b:]
        lock_all = mirror_locked(ex.filter.mean, ex.sim)
        lock = lock_all[b:]
        flag = ex.filter.mirror[b:]
        out["mean_error"][r] = err.mean()
        out["rmse"][r] = np.sqrt(np.mean(err * err))
        out["flag_locked"][r] = flag[lock].mean() if lock.any() else np.nan
        out["flag_good"][r] = flag[~lock].mean() if (~lock).any() else np.nan
        locked[r] = int(lock_all[-1].sum())
    return MirrorStudy(lane_sigma, locked=locked, **out)
