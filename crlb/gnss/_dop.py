"""Dilution of precision of a satellite geometry.

The classical DOP of a receiver that solves for its position (and clock bias)
from ranges to satellites at given azimuths and elevations: the square roots
of the diagonal of :math:`(G^T G)^{-1}`, computed from the SVD of the
geometry matrix G, never by inverting a singular one.

Examples
--------
>>> d = dop(np.radians([0.0, 0.0, 120.0, 240.0]), np.radians([90.0, 0.0, 0.0, 0.0]))
>>> round(d.pdop, 6), round(d.tdop, 6)
(1.632993, 0.57735)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.frozen import freeze_arrays
from crlb._lib.validate import positive
from crlb.errors import InvalidParameterError, NotLocalizableError

__all__ = ["DOP", "dop"]


@dataclass(frozen=True, eq=False)
class DOP:
    """Dilution of precision (dimensionless; multiply by the range sigma for metres).

    A result object: equal only to itself, and its arrays are read-only.

    Attributes
    ----------
    gdop, pdop, hdop, vdop, tdop : float or ndarray
        Geometric, position, horizontal, vertical and time DOP: floats for one
        geometry, read-only arrays of the batch shape otherwise. Without a
        clock unknown, ``tdop`` is 0 and ``gdop`` equals ``pdop``.

    Examples
    --------
    >>> d = dop(np.radians([[0.0, 0.0, 120.0, 240.0]]), np.radians([[90.0, 0.0, 0.0, 0.0]]))
    >>> d.gdop.shape, d.gdop.flags.writeable
    ((1,), False)
    """

    gdop: float | NDArray[np.float64]
    pdop: float | NDArray[np.float64]
    hdop: float | NDArray[np.float64]
    vdop: float | NDArray[np.float64]
    tdop: float | NDArray[np.float64]

    def __post_init__(self) -> None:
        freeze_arrays(self)


def _angles(name: str, value: ArrayLike) -> NDArray[np.float64]:
    """Finite angles [rad] as a float array: real numbers only (no strings, bools, complex)."""
    try:
        a = np.asarray(value)
        if a.dtype.kind == "O":
            a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        a = np.asarray([""])  # refused just below
    if a.dtype.kind not in "iuf":
        raise InvalidParameterError(
            f"{name} must be an array of angles [rad], got {value!r:.80}", param=name
        )
    a = a.astype(np.float64)
    if not np.all(np.isfinite(a)):
        raise InvalidParameterError(f"{name} has non-finite angles: {value!r:.80}", param=name)
    return a


def dop(az: ArrayLike, el: ArrayLike, *, clock: bool = True, max_cond: float = 1e6) -> DOP:
    """Dilution of precision of a satellite geometry.

    Parameters
    ----------
    az, el : array_like, shape (..., n_sat)
        Azimuth and elevation [rad] of the satellites used; leading axes are
        independent geometries.
    clock : bool
        Include the receiver clock bias as a fourth unknown (the usual GDOP).
    max_cond : float
        Geometries whose matrix G has condition number above this are treated
        as singular (DOP above about ``max_cond / sqrt(n_sat)``).

    Returns
    -------
    DOP
        Floats for a single geometry, arrays of shape ``(...)`` otherwise.

    Raises
    ------
    NotLocalizableError
        If fewer than 4 satellites (3 without ``clock``) are given, or a
        geometry is singular (e.g. all satellites on one cone about an axis):
        the DOP is then undefined (infinite), and no number is returned.
    InvalidParameterError
        If ``az`` and ``el`` are not arrays of real numbers of the same shape,
        an angle is not finite or an elevation is outside [-pi/2, pi/2],
        ``clock`` is not a bool or ``max_cond`` not a positive number.

    Notes
    -----
    Rows of the geometry matrix (east, north, up, clock):
    :math:`g_s = [-\\cos el_s \\sin az_s, -\\cos el_s \\cos az_s, -\\sin el_s, 1]`.
    With :math:`Q = (G^T G)^{-1}`, obtained from the SVD of G (no explicit
    inverse): HDOP^2 = Q_EE + Q_NN, VDOP^2 = Q_UU, PDOP^2 = HDOP^2 + VDOP^2,
    TDOP^2 = Q_TT and GDOP^2 = PDOP^2 + TDOP^2.

    Examples
    --------
    One satellite at the zenith and three on the horizon 120 deg apart:

    >>> d = dop(np.radians([0.0, 0.0, 120.0, 240.0]), np.radians([90.0, 0.0, 0.0, 0.0]))
    >>> round(d.gdop**2, 12), round(d.hdop**2, 12), round(d.tdop**2, 12)
    (3.0, 1.333333333333, 0.333333333333)
    """
    az, el = _angles("az", az), _angles("el", el)
    if not isinstance(clock, (bool, np.bool_)):
        raise InvalidParameterError(f"clock must be true or false, got {clock!r}", param="clock")
    max_cond = positive("max_cond", max_cond, allow_inf=True)
    if np.any(np.abs(el) > 0.5 * np.pi):
        bad = float(el.ravel()[np.flatnonzero(np.abs(el.ravel()) > 0.5 * np.pi)[0]])
        raise InvalidParameterError(
            f"el must be elevations in [-pi/2, pi/2] rad, got {bad!r}", param="el"
        )
    if az.shape != el.shape or az.ndim == 0:
        raise InvalidParameterError(
            f"az and el must be arrays of the same shape (..., n_sat), got {az.shape} and "
            f"{el.shape}"
        )
    need = 4 if clock else 3
    if az.shape[-1] < need:
        raise NotLocalizableError(
            ["receiver"],
            f"DOP needs at least {need} satellites{' with a clock unknown' if clock else ''}, "
            f"got {az.shape[-1]}",
        )
    cols = [-np.cos(el) * np.sin(az), -np.cos(el) * np.cos(az), -np.sin(el)]
    if clock:
        cols.append(np.ones_like(az))
    g = np.stack(cols, axis=-1)
    _, s, vt = np.linalg.svd(g, full_matrices=False)
    bad = s[..., -1] * max_cond <= s[..., 0]
    if np.any(bad):
        where = (
            ["receiver"]
            if az.ndim == 1
            else [f"geometry {tuple(int(i) for i in k)}" for k in np.argwhere(bad)]
        )
        raise NotLocalizableError(
            where,
            f"singular satellite geometry (condition number of G above {max_cond:g}): "
            "DOP undefined",
        )
    q_diag = np.sum((vt / s[..., :, None]) ** 2, axis=-2)  # diag(V S^-2 V^T)
    hdop2 = q_diag[..., 0] + q_diag[..., 1]
    vdop2 = q_diag[..., 2]
    tdop2 = q_diag[..., 3] if clock else np.zeros_like(vdop2)
    vals = [np.sqrt(hdop2 + vdop2 + tdop2), np.sqrt(hdop2 + vdop2), np.sqrt(hdop2),
            np.sqrt(vdop2), np.sqrt(tdop2)]  # fmt: skip
    if az.ndim == 1:
        vals = [float(v) for v in vals]
    return DOP(*vals)
