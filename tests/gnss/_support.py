"""Shared helpers of the crlb.gnss tests: sample almanacs, angles, synthetic orbits."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from crlb.gnss import OMEGA_E, Almanac, gps_time, positions

# The sample almanacs live in the project's shared/ folder, beside the repository
# (a CI clone gets a copy there too); /work/shared is where a developer machine has it.
_CANDIDATES = (Path(__file__).resolve().parents[3] / "shared", Path("/work/shared"))
ALMANACS = next((d / "almanacs" for d in _CANDIDATES if (d / "almanacs").is_dir()), _CANDIDATES[1])
needs_files = pytest.mark.skipif(
    not ALMANACS.is_dir(), reason=f"sample almanacs not available (looked in {_CANDIDATES})"
)


TWO_PI = 2.0 * np.pi


# GPS SPS Performance Standard (2001) Table 3-1, copied from /work/shared/GNSS.md
# independently of the module's copy: plane RAAN and slot arguments of latitude [deg].
TABLE_3_1 = {
    "A": (272.847, (268.126, 161.786, 11.676, 41.806)),
    "B": (332.847, (80.956, 173.336, 309.976, 204.376)),
    "C": (32.847, (111.876, 11.796, 339.666, 241.556)),
    "D": (92.847, (135.226, 265.446, 35.156, 167.356)),
    "E": (152.847, (197.046, 302.596, 66.066, 333.686)),
    "F": (212.847, (238.886, 345.226, 105.206, 135.346)),
}


TABLE_RAAN = np.radians(np.repeat([v[0] for v in TABLE_3_1.values()], 4))


TABLE_U = np.radians(np.concatenate([v[1] for v in TABLE_3_1.values()]))


def wrap(x):
    """Angle(s) reduced to (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(x), TWO_PI)


def rot_z(angle):
    """Rotation matrices about z (one per angle for an array)."""
    angle = np.asarray(angle, dtype=float)
    return Rotation.from_euler("z", angle[..., None] if angle.ndim else angle).as_matrix()


def synthetic(e, *, omega_dot=0.0, n=5, seed=0, toa=86400.0, week=2000) -> Almanac:
    rng = np.random.default_rng(seed)
    return Almanac(
        name="synthetic",
        prn=np.arange(1, n + 1),
        health=np.zeros(n, int),
        e=np.full(n, e),
        toa=np.full(n, toa),
        week=np.full(n, week),
        i=rng.uniform(0.1, 3.0, n),
        omega_dot=np.full(n, omega_dot),
        sqrt_a=rng.uniform(4000.0, 6000.0, n),
        omega0=rng.uniform(-np.pi, np.pi, n),
        omega=rng.uniform(-np.pi, np.pi, n),
        m0=rng.uniform(-np.pi, np.pi, n),
    )


def to_inertial(alm: Almanac, week, tow, t_ref):
    """ECEF positions rotated back by the Earth rotation accumulated since t_ref [s]."""
    p = positions(alm, week, tow)
    angle = OMEGA_E * (gps_time(week, tow) - t_ref)
    return np.einsum("...ij,...sj->...si", rot_z(np.atleast_1d(angle)), p.reshape(-1, len(alm), 3))


def node_longitude_and_u(alm: Almanac):
    """Earth-fixed node longitude and argument of latitude at each satellite's toa."""
    return alm.omega0 - OMEGA_E * alm.toa, alm.m0 + alm.omega
