"""Differences on a torus: the minimum image, written once for every module.

On a square (or box) torus of side ``L`` the difference of two positions is
only defined modulo ``L``; the one that matters for a range link is the
shortest, ``d - L round(d / L)`` per axis. An axis of infinite side is not
wrapped (a ring road is a torus ``(road_length, inf)``).

>>> import numpy as np
>>> from crlb._lib.torus import min_image
>>> min_image(np.array([0.9, -0.6]), 1.0)
array([-0.1,  0.4])
>>> min_image(np.array([[9.0, 9.0]]), (10.0, np.inf))
array([[-1.,  9.]])
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.validate import positive

__all__ = ["min_image", "torus_side"]


def torus_side(torus: Any) -> float | None:
    """A torus side [m] from a parameter: None (or False) for no torus, else a positive number.

    Raises
    ------
    InvalidParameterError
        Not a positive finite number.

    Examples
    --------
    >>> torus_side(None), torus_side(10)
    (None, 10.0)
    """
    if torus is None or torus is False:
        return None
    return positive("torus", torus, unit="m")


def min_image(
    diff: NDArray[np.float64],
    box: float | ArrayLike | None,
    *,
    out: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """``diff`` wrapped to its minimum image on a torus of side(s) ``box``.

    Parameters
    ----------
    diff : ndarray, shape (..., d)
        Differences of positions [m] (any shape when ``box`` is a scalar).
    box : float, array_like of shape (d,), or None
        Side of the torus [m], one for every axis or one per axis (the last
        axis of ``diff``); ``inf`` leaves that axis unwrapped, ``None`` every
        axis.
    out : ndarray, optional
        Where to write the result (``out=diff`` wraps in place).

    Returns
    -------
    ndarray
        ``diff - box * round(diff / box)``, each entry in ``[-box/2, box/2]``.

    Examples
    --------
    >>> d = np.array([3.0, -7.0])
    >>> _ = min_image(d, 5.0, out=d)
    >>> d
    array([-2., -2.])
    """
    if box is None:
        if out is None:
            return diff
        out[...] = diff
        return out
    side: Any = box
    if np.ndim(box) or not np.isfinite(box):
        side = np.asarray(box, dtype=float)
        side = np.where(np.isfinite(side), side, 0.0)  # d / inf = 0 rounds to 0: no shift
        shift = side * np.round(diff / np.asarray(box, dtype=float))
    else:
        shift = side * np.round(diff / side)
    return np.subtract(diff, shift, out=out)
