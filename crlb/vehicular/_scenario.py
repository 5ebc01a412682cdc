r"""The paper's vehicular scenario (Section VI): a ring road, V2V ranging and satellite anchors.

:class:`Scenario` holds every setting as a frozen dataclass field, with the
paper's value as default; :func:`simulate` draws one realisation of it and
returns a :class:`Simulation`: true trajectories, the INS readings, the link
graph of every step (in the conventions of :mod:`crlb.network`, ready for
:func:`crlb.mobile.mobile_bounds`) and every range reading with its true
LOS/NLOS state, as arrays.

The road
    ``n_lanes = 4`` lanes of width 4 m along the x (east) axis, lane ``i``
    centred at ``y = (i + 1/2) * lane_width``; the first two lanes drive
    towards +x, the other two towards -x, 8 vehicles per lane at 30 mph
    (13.41 m/s) on average, each with its own constant speed (spread
    ``speed_spread``), no lane changes. Vehicles start evenly spaced along
    their lane (random phase per lane, jitter per vehicle).

The ring
    To keep the paper's density (32 vehicles on 100 m) without boundary
    effects, the traffic repeats every ``road_length`` = 100 m along the road:
    a vehicle ranges to the *nearest copy* of every other vehicle (the
    minimum image), which is a ring road of circumference 100 m. Each graph
    carries ``torus = (road_length, inf)`` so that :mod:`crlb.network` takes
    the same minimum image. Positions are stored *unwrapped* (x keeps
    growing as the vehicle drives): V2V distances do not depend on it, and a
    satellite range is then a smooth function of the position (the
    satellite geometry changes by less than 1e-5 rad over the few hundred
    metres driven). 3-D satellite anchors never wrap. On a ring of 100 m the
    minimum-image distance along the road is at most 50 m, so a
    communication radius beyond about 51.4 m (50 m along, 12 m across) links
    every pair and larger radii change nothing.

V2V ranging
    Every pair within ``radius`` [m] gets one range reading per step (one
    edge of the step's graph, link_class ``"veh"``), shared by both vehicles:
    ``theta = |u_k - u_m| + n`` with ``n ~ N(0, sigma_r^2)`` when the link is
    LOS and ``n ~ ExGaussian(sigma_r, tau)`` (Gaussian plus an exponential
    excess delay of mean ``tau``) when NLOS. The paper's "standard deviation in
    the NLOS noise is taken to be 5 m" is read as ``tau = 5`` m, the standard
    deviation of the exponential excess delay (the total NLOS standard
    deviation is then ``sqrt(sigma^2 + tau^2)``).

LOS/NLOS states
    Per link a two-state Markov chain with stationary distribution
    ``(alpha, 1 - alpha)`` and transition matrix

    .. math:: P = \rho I + (1 - \rho)\, \mathbf 1 \pi^T, \qquad \pi = (\alpha, 1 - \alpha),

    i.e. with probability ``rho`` (``los_persistence``) the state is kept and
    otherwise redrawn from ``pi``; ``pi`` is stationary for any ``rho`` and
    ``rho`` is the lag-one autocorrelation of the LOS indicator. A link that
    appears (or reappears) starts from ``pi``. The default ``rho = 0`` makes
    the states independent over time, the case in which the mixture CRLB of
    :mod:`crlb.mobile` is the exact bound; with ``rho > 0`` the readings of a
    link are a hidden Markov process, the i.i.d. bound is no longer a bound,
    and :func:`crlb.vehicular.persistent_bounds` gives the valid one (more or
    less information than the i.i.d. mixture, depending on ``rho`` and the
    geometry: :mod:`crlb.persistence`); the paper gives no value.

Satellites
    The nominal GPS constellation (:func:`crlb.gnss.gps_nominal`) by
    default, or Galileo, both, or any YUMA almanac, seen from 0 deg latitude,
    0 deg longitude at GPS time of week 568800 s, recomputed at every step
    (``tow + t dt``) as 3-D anchors in the east-north-up frame of the road
    origin (:func:`crlb.gnss.enu_positions`). The paper does not give the
    week. In the nominal constellation's own week (703) the two highest
    satellites are at 55.0 and 55.8 deg and a vehicle sees on average 0.027
    satellites per step under the [55, 85] deg mask, not the paper's "one
    satellite over every two time instants"; the default week
    ``PAPER_WEEK = 1654`` (September 2011, when the paper was written) gives
    0.48, matching the paper. Each vehicle at each step draws a mask angle
    uniform in ``mask_deg`` and sees the healthy satellites above it (elevation
    computed from the vehicle's own position). Satellite ranges are exact
    3-D distances plus LOS noise ``N(0, sigma_sat^2)`` or NLOS
    ``ExGaussian(sigma_sat, tau_sat)``; there is no ionospheric/tropospheric
    delay, and by default no clock bias (as in the paper). Vehicles are
    estimated in 2-D at height 0; a satellite contributes its horizontal
    gradient.

Receiver clocks
    With ``satellite_links="pseudorange"`` every satellite reading also holds
    the vehicle's receiver clock bias ``b_t`` [m], a random walk
    ``b_t = b_{t-1} + N(0, clock_drift_sigma^2)`` from ``b_0 = 0`` (its own
    stream; the start value does not matter to the bounds, which have no
    prior on the clock). The satellite edges then have
    ``modality="pseudorange"`` and the bounds estimate the clock with the
    position (:func:`crlb.mobile_bounds`); the particle filter does not
    (:func:`crlb.vehicular.run_filter` refuses such a scenario).

INS
    Between steps every vehicle reads its displacement,
    ``s_t = u_t - u_{t-1} + w_t``, ``w_t ~ N(0, (sigma_ins dt)^2 I)``.

Initial fix
    Every vehicle starts with a coarse fix ``u0 = u_1 + N(0, prior_sigma^2 I)``
    (the paper is silent on initialisation). The filter starts from it, and
    the first step's graph carries the same information as the node attribute
    ``prior_sigma`` of every vehicle (:mod:`crlb.network`), which
    :func:`crlb.mobile_bounds` adds to that step; ``prior_sigma = inf`` means
    no prior.

Random streams
    ``np.random.SeedSequence(seed).spawn`` gives independent streams for the
    motion, the link states, the range noise, the INS noise, the masks and
    the initial fix; every stream draws arrays of a fixed shape, so changing
    one parameter (the radius, alpha, a noise level) does not reshuffle the
    others: sweeps use common random numbers.

Examples
--------
>>> sim = simulate(Scenario(n_steps=3), rng=1)
>>> sim.truth.shape, sim.n_vehicles
((3, 32, 2), 32)
>>> G = sim.graph(0)
>>> G.graph["torus"]
(100.0, inf)
>>> sorted({c for _, _, c in G.edges(data="link_class")})
['sat', 'veh']
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import networkx as nx
import numpy as np
from numpy.typing import NDArray

from crlb._lib.frozen import freeze_arrays
from crlb._lib.quote import quote
from crlb._lib.torus import min_image
from crlb._lib.validate import degrees, fraction, integer, is_real, mask_range, real
from crlb.errors import InvalidParameterError
from crlb.gnss import (
    PAPER_TOW,
    PAPER_WEEK,
    Almanac,
    enu_positions,
    galileo_nominal,
    gps_nominal,
    read_yuma,
)
from crlb.noise import ExGaussian, Gaussian, Mixture, paper_mixture

__all__ = [
    "MPH",
    "Scenario",
    "Simulation",
    "scenario_from_mapping",
    "simulate",
]

#: 30 mph in m/s.
MPH = 0.44704

#: The spawned random streams; a new stream goes last (the others keep their seeds).
_STREAMS = ("motion", "links", "noise", "ins", "masks", "prior", "clock")
_NOMINAL = {"gps": gps_nominal, "galileo": galileo_nominal}


@dataclass(frozen=True)
class Scenario:
    """Settings of the vehicular scenario; defaults are the paper's (Section VI).

    Attributes
    ----------
    n_lanes : int
        Number of lanes (4).
    lane_width : float
        Lane width [m] (4).
    road_length : float
        Length of the road section [m] (100); the traffic repeats with this
        period (a ring road, see the module notes).
    vehicles_per_lane : int
        Vehicles per lane (8).
    lane_directions : tuple of int
        Direction (+1 towards +x, -1 towards -x) of each lane; by default the
        first half of the lanes drive one way, the rest the other way.
    speed : float
        Mean speed [m/s] (30 mph = 13.41 m/s).
    speed_spread : float
        Standard deviation of the per-vehicle constant speed [m/s].
    position_jitter : float
        Each vehicle starts up to this far [m] from its evenly spaced slot
        (uniform), so that no two vehicles are exactly aligned.
    dt : float
        Broadcast interval = time step [s] (100 ms, DSRC).
    n_steps : int
        Number of time steps ``T``.
    radius : float
        Communication radius of V2V ranging [m] (50).
    sigma_r : float
        Standard deviation of the LOS V2V ranging noise [m].
    tau : float
        Exponential excess-delay scale (mean = standard deviation) of NLOS
        V2V readings [m] (the paper's "5 m").
    alpha : float
        Fraction of LOS readings (stationary LOS probability), in [0, 1].
    los_persistence : float
        ``rho`` in [0, 1): probability of keeping the LOS/NLOS state from one
        step to the next, the rest of the time it is redrawn from
        ``(alpha, 1 - alpha)``. 0 = independent states.
    sigma_sat : float
        LOS satellite ranging noise [m] (10).
    tau_sat : float
        NLOS excess-delay scale of satellite readings [m] (5).
    alpha_sat : float or None
        LOS fraction of satellite readings; ``None`` = ``alpha``.
    sigma_ins : float
        INS velocity noise per coordinate [m/s] (1).
    constellation : str, Almanac or tuple
        ``"gps"`` (nominal 24 slots), ``"galileo"`` (nominal Walker 24/3/1),
        ``"gps+galileo"``, a path to a YUMA almanac, an :class:`Almanac`, or a
        tuple of these.
    week : int or None
        GPS week; ``None`` = :data:`PAPER_WEEK` for nominal constellations
        and each almanac's own first week for almanac files or objects.
    tow : float
        GPS time of week of the first step [s] (568800 = Saturday 14:00).
    lat, lon : float
        Geodetic latitude and longitude of the road origin [deg] (0, 0).
    mask_deg : (float, float)
        Range of the per-vehicle, per-step elevation mask [deg], drawn
        uniformly ((55, 85)); ``(m, m)`` fixes the mask at ``m``.
    prior_sigma : float
        Standard deviation of the initial coarse fix per coordinate [m];
        ``inf`` = no prior (the filter then starts uniform over the road).
    lane_sigma : float or None
        Lane-level prior [m]: the filter knows the road geometry and the lane
        each vehicle drives in, and at every step weights its particles by
        ``N(y; y_lane, lane_sigma^2)`` on the cross-road coordinate (the
        bounds add the same ``1 / lane_sigma^2`` per step). ``None`` (the
        default, or ``inf``) = off; a small value approximates a hard lane
        constraint.
    satellite_links : {"range", "pseudorange"}
        ``"range"`` (the paper): satellite readings are ranges. ``"pseudorange"``:
        they also hold the vehicle's receiver clock bias, a random walk
        estimated by the bounds (see the module notes).
    clock_drift_sigma : float or None
        Standard deviation of the clock bias's change per step [m per step]
        (finite, > 0); required with ``"pseudorange"``, ignored otherwise.

    Raises
    ------
    InvalidParameterError
        A field outside its domain (the message names it).

    Examples
    --------
    >>> sc = Scenario(vehicles_per_lane=2, sigma_r=2.0)
    >>> sc.n_vehicles, sc.replace(alpha=1.0).alpha, sc == Scenario(vehicles_per_lane=2, sigma_r=2.0)
    (8, 1.0, True)
    """

    n_lanes: int = 4
    lane_width: float = 4.0
    road_length: float = 100.0
    vehicles_per_lane: int = 8
    lane_directions: tuple[int, ...] | None = None
    speed: float = 30.0 * MPH
    speed_spread: float = 0.5
    position_jitter: float = 2.0
    dt: float = 0.1
    n_steps: int = 100
    radius: float = 50.0
    sigma_r: float = 1.0
    tau: float = 5.0
    alpha: float = 0.5
    los_persistence: float = 0.0
    sigma_sat: float = 10.0
    tau_sat: float = 5.0
    alpha_sat: float | None = None
    sigma_ins: float = 1.0
    constellation: str | Almanac | tuple = "gps"
    week: int | None = None
    tow: float = PAPER_TOW
    lat: float = 0.0
    lon: float = 0.0
    mask_deg: tuple[float, float] = (55.0, 85.0)
    prior_sigma: float = 10.0
    lane_sigma: float | None = None
    satellite_links: str = "range"
    clock_drift_sigma: float | None = None
    _almanacs: tuple = field(default=(), init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        s = object.__setattr__
        for name in ("n_lanes", "vehicles_per_lane"):
            s(self, name, integer(name, getattr(self, name), minimum=1))
        if self.n_lanes * self.vehicles_per_lane < 2:
            raise InvalidParameterError(
                "the scenario needs at least 2 vehicles, got n_lanes * vehicles_per_lane = "
                f"{self.n_lanes} * {self.vehicles_per_lane}"
            )
        s(self, "n_steps", integer("n_steps", self.n_steps, minimum=1))
        for name, unit in (("lane_width", "m"), ("road_length", "m"), ("dt", "s"),
                           ("radius", "m"), ("sigma_r", "m"), ("tau", "m"),
                           ("sigma_sat", "m"), ("tau_sat", "m"), ("sigma_ins", "m/s")):  # fmt: skip
            s(self, name, real(name, getattr(self, name), unit=unit, minimum=0.0))
        for name, unit in (("speed", "m/s"), ("speed_spread", "m/s"), ("position_jitter", "m")):
            s(self, name, real(name, getattr(self, name), unit=unit, minimum=0.0, strict=False))
        prior = real("prior_sigma", self.prior_sigma, unit="m", minimum=0.0, allow_inf=True)
        s(self, "prior_sigma", prior)
        if self.lane_sigma is not None:
            lane = real("lane_sigma", self.lane_sigma, unit="m", minimum=0.0, allow_inf=True)
            s(self, "lane_sigma", lane if math.isfinite(lane) else None)
        self._check_clock()
        for name in ("alpha", "alpha_sat"):
            v = getattr(self, name)
            if v is None and name == "alpha_sat":
                continue
            s(self, name, fraction(name, v))
        rho = real("los_persistence", self.los_persistence, minimum=0.0, strict=False)
        if rho >= 1.0:
            raise InvalidParameterError(
                f"los_persistence must be in [0, 1) (1 would freeze the states), got {rho!r}",
                param="los_persistence",
            )
        s(self, "los_persistence", rho)
        dirs = self.lane_directions
        if dirs is None:
            half = (self.n_lanes + 1) // 2
            dirs = tuple([1] * half + [-1] * (self.n_lanes - half))
        dirs = tuple(dirs) if isinstance(dirs, (tuple, list, np.ndarray)) else (dirs,)
        if len(dirs) != self.n_lanes or any(not is_real(d) or d not in (1, -1) for d in dirs):
            raise InvalidParameterError(
                f"lane_directions must be {self.n_lanes} values of +1 or -1, got {quote(dirs)}",
                param="lane_directions",
            )
        s(self, "lane_directions", tuple(int(d) for d in dirs))
        s(self, "mask_deg", mask_range("mask_deg", self.mask_deg))
        s(self, "tow", real("tow", self.tow, unit="s"))
        s(self, "lat", float(degrees("lat", self.lat, -90.0, 90.0)))
        s(self, "lon", float(degrees("lon", self.lon, -180.0, 360.0, high_open=True)))
        if self.week is not None:
            s(self, "week", integer("week", self.week, minimum=0))
        try:
            s(self, "_almanacs", _resolve_constellation(self.constellation, self.week))
        except InvalidParameterError as exc:  # a malformed almanac: file and line in the message
            if exc.param == "constellation":
                raise
            raise InvalidParameterError(
                f"constellation: {exc}", **{**exc.fields, "param": "constellation"}
            ) from None
        self.noise_models()  # sigma and tau within the noise models' ranges, checked now

    def _check_clock(self) -> None:
        links = self.satellite_links
        if links not in ("range", "pseudorange"):
            raise InvalidParameterError(
                f"satellite_links must be 'range' or 'pseudorange', got {quote(links)}",
                param="satellite_links",
            )
        drift = self.clock_drift_sigma
        if drift is None:
            if links == "pseudorange":
                raise InvalidParameterError(
                    "satellite_links='pseudorange' needs clock_drift_sigma, the standard "
                    "deviation of the receiver clock's change per step [m]",
                    param="clock_drift_sigma",
                )
            return
        drift = real("clock_drift_sigma", drift, unit="m per step", minimum=0.0)
        object.__setattr__(self, "clock_drift_sigma", drift)

    # ---- derived quantities ------------------------------------------------------------------

    @property
    def pseudorange(self) -> bool:
        """Whether the satellite readings hold a receiver clock bias."""
        return self.satellite_links == "pseudorange"

    @property
    def bound_clock_drift(self) -> float | None:
        """``clock_drift_sigma`` for the bounds: None without pseudoranges [m per step]."""
        return self.clock_drift_sigma if self.pseudorange else None

    @property
    def n_vehicles(self) -> int:
        """Number of vehicles ``N``."""
        return self.n_lanes * self.vehicles_per_lane

    @property
    def sigma_displacement(self) -> float:
        """INS displacement noise per step and coordinate, ``sigma_ins * dt`` [m]."""
        return self.sigma_ins * self.dt

    @property
    def satellite_alpha(self) -> float:
        """LOS fraction of the satellite readings."""
        return self.alpha if self.alpha_sat is None else self.alpha_sat

    def lane_centres(self) -> NDArray[np.float64]:
        """Cross-road coordinate ``y`` of each lane's centre [m], shape (n_lanes,)."""
        return (np.arange(self.n_lanes) + 0.5) * self.lane_width

    @property
    def almanacs(self) -> tuple[tuple[Almanac, int], ...]:
        """The constellations as ``(almanac, week)`` pairs."""
        return self._almanacs

    def noise_models(self) -> dict[str, Mixture | Gaussian | ExGaussian]:
        """Noise model of each link class, ``{"veh": ..., "sat": ...}`` (for the bounds).

        Examples
        --------
        >>> Scenario(alpha=1.0).noise_models()["veh"]
        Gaussian(sigma=1.0, loc=0.0)
        """
        return {
            "veh": paper_mixture(self.alpha, self.sigma_r, tau=self.tau),
            "sat": paper_mixture(self.satellite_alpha, self.sigma_sat, tau=self.tau_sat),
        }

    def replace(self, **changes) -> Scenario:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)


def _resolve_constellation(spec, week: int | None) -> tuple[tuple[Almanac, int], ...]:
    items = spec if isinstance(spec, (tuple, list)) else (spec,)
    if isinstance(spec, str):
        items = tuple(p.strip() for p in spec.split("+"))
    out = []
    for item in items:
        if isinstance(item, Almanac):
            if len(item) == 0:
                raise InvalidParameterError(
                    f"constellation: the almanac {quote(item.name)} has no satellite",
                    param="constellation",
                )
            out.append((item, int(item.week[0]) if week is None else week))
        elif isinstance(item, (str, Path)) and str(item).lower() in _NOMINAL:
            w = PAPER_WEEK if week is None else week
            out.append((_NOMINAL[str(item).lower()](week=w), w))
        elif isinstance(item, (str, Path)):
            path = Path(item)
            try:
                is_file = path.is_file()
            except (OSError, ValueError):  # a name too long, a NUL byte in it
                is_file = False
            if not is_file:
                raise InvalidParameterError(
                    f"constellation: {quote(str(item))} is neither 'gps', 'galileo' nor an "
                    "almanac file",
                    param="constellation",
                )
            alm = read_yuma(path)  # AlmanacFormatError names the file and line
            out.append((alm, int(alm.week[0]) if week is None else week))
        else:
            raise InvalidParameterError(
                f"constellation entries must be 'gps', 'galileo', a YUMA file path or an "
                f"Almanac, got {quote(item)}",
                param="constellation",
            )
    if not out:
        raise InvalidParameterError("constellation is empty", param="constellation")
    return tuple(out)


def scenario_from_mapping(spec: Mapping, where: str = "scenario") -> Scenario:
    """Build a :class:`Scenario` from a mapping (a TOML/YAML table), naming bad keys.

    Parameters
    ----------
    spec : mapping
        :class:`Scenario` fields (lists become tuples).
    where : str
        The table's name in the messages.

    Returns
    -------
    Scenario

    Raises
    ------
    InvalidParameterError
        An unknown key (named with ``where``), or an invalid value.

    Examples
    --------
    >>> scenario_from_mapping({"sigma_r": 2.0, "mask_deg": [55, 85]}).sigma_r
    2.0
    >>> scenario_from_mapping({"sigma_R": 2.0})
    Traceback (most recent call last):
    ...
    crlb.errors.InvalidParameterError: scenario.sigma_R: unknown key (known: alpha, ...
    """
    return _dataclass_from_mapping(Scenario, spec, where)


#: How :meth:`crlb.vehicular.RunConfig.to_dict` writes an infinite float (JSON has no inf).
INFINITY_TEXT = {"inf": math.inf, "-inf": -math.inf}


def infinite_from_text(value, f: dataclasses.Field):
    """``value``, or the float it names when it is ``"inf"``/``"-inf"`` and ``f`` holds a float.

    The inverse of the configuration's JSON form of infinity (``prior_sigma =
    inf``, ``lost_error = inf``); any other text stays as it is (and is refused
    by the field's check).
    """
    if isinstance(value, str) and value in INFINITY_TEXT and "float" in str(f.type):
        return INFINITY_TEXT[value]
    return value


def _dataclass_from_mapping(cls, spec: Mapping, where: str):
    if not isinstance(spec, Mapping):
        raise InvalidParameterError(
            f"{where}: expected a table of settings, got {quote(spec)}", param=where
        )
    known = {f.name: f for f in dataclasses.fields(cls) if f.init}
    for key in spec:
        if key not in known:
            name = key if isinstance(key, str) and len(key) <= 40 else quote(key)
            raise InvalidParameterError(
                f"{where}.{name}: unknown key (known: {', '.join(sorted(known))})",
                param=f"{where}.{name}",
            )
    kw = {}
    for key, value in spec.items():
        if isinstance(value, list):
            value = tuple(value)
        kw[key] = infinite_from_text(value, known[key])
    try:
        return cls(**kw)
    except InvalidParameterError as exc:  # exc.param names the setting at fault, if one is
        if exc.param in known:
            message, key = f"{where}.{exc}", f"{where}.{exc.param}"
        else:
            message, key = f"{where}: {exc}", where
        raise InvalidParameterError(message, **{**exc.fields, "param": key}) from None


# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Simulation:
    """One realisation of a :class:`Scenario` (all arrays read-only).

    Time steps are ``t = 0..T-1`` here (the paper's ``1..T``). Partners are
    numbered ``0..N-1`` (vehicles) then ``N..N+S-1`` (satellites).

    Attributes
    ----------
    scenario : Scenario
    truth : ndarray, shape (T, N, 2)
        True positions [m], x unwrapped along the road (see the module notes).
    lane : ndarray of int, shape (N,)
    velocity : ndarray, shape (N,)
        Signed constant speed along x [m/s].
    ins : ndarray, shape (T, N, 2)
        INS displacement readings [m]: ``ins[t]`` is the reading from step
        ``t - 1`` to ``t``; ``ins[0]`` is zero (no reading before the first step).
    prior_mean : ndarray, shape (N, 2)
        Initial coarse fix [m] (the centre of the road section when
        ``prior_sigma`` is inf).
    sat_enu : ndarray, shape (T, S, 3)
        Satellite positions in the ENU frame of the road origin [m].
    sat_names : tuple of str
        Satellite labels (graph node names).
    sat_healthy : ndarray of bool, shape (S,)
    mask : ndarray, shape (T, N)
        Elevation mask of each vehicle at each step [deg].
    offsets : ndarray of int, shape (T + 1,)
        Links of step ``t`` are ``offsets[t]:offsets[t+1]`` of the arrays below.
    link_a, link_b : ndarray of int, shape (L,)
        Endpoints: vehicle ``a`` and partner ``b`` (a vehicle ``b > a``, or
        ``N + s`` for satellite ``s``). V2V links come first in each step.
    link_range : ndarray, shape (L,)
        The reading [m].
    link_true : ndarray, shape (L,)
        The true distance [m] (minimum image for V2V, 3-D for satellites).
    link_los : ndarray of bool, shape (L,)
        True LOS/NLOS state of the reading.
    clock : ndarray, shape (T, N), or None
        Receiver clock bias of each vehicle [m], in every satellite reading
        (``satellite_links="pseudorange"``); None without.
    """

    scenario: Scenario
    truth: NDArray[np.float64]
    lane: NDArray[np.int64]
    velocity: NDArray[np.float64]
    ins: NDArray[np.float64]
    prior_mean: NDArray[np.float64]
    sat_enu: NDArray[np.float64]
    sat_names: tuple[str, ...]
    sat_healthy: NDArray[np.bool_]
    mask: NDArray[np.float64]
    offsets: NDArray[np.int64]
    link_a: NDArray[np.int64]
    link_b: NDArray[np.int64]
    link_range: NDArray[np.float64]
    link_true: NDArray[np.float64]
    link_los: NDArray[np.bool_]
    clock: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        freeze_arrays(self)

    @property
    def n_steps(self) -> int:
        return int(self.truth.shape[0])

    @property
    def n_vehicles(self) -> int:
        return int(self.truth.shape[1])

    @property
    def n_satellites(self) -> int:
        return int(self.sat_enu.shape[1])

    def links(self, t: int) -> slice:
        """Slice of the link arrays that belong to step ``t``."""
        return slice(int(self.offsets[t]), int(self.offsets[t + 1]))

    def is_satellite_link(self) -> NDArray[np.bool_]:
        """Per link: the partner is a satellite."""
        return self.link_b >= self.n_vehicles

    def graph(self, t: int, *, prior: bool = True) -> nx.Graph:
        """The network of step ``t`` (conventions of :mod:`crlb.network`).

        Agents ``0..N-1`` with ``pos`` = true position (x unwrapped), the
        satellites seen at that step as 3-D anchors, V2V edges of
        link_class ``"veh"`` and satellite edges of link_class ``"sat"``
        (``modality="pseudorange"`` with ``satellite_links="pseudorange"``);
        edge attributes ``range`` (the reading [m]) and ``los`` (bool); graph
        attribute ``torus = (road_length, inf)``. At ``t = 0`` every vehicle
        has ``prior_sigma`` (the scenario's initial fix) unless ``prior`` is
        false or ``prior_sigma`` is inf.
        """
        N = self.n_vehicles
        sc = self.scenario
        G = nx.Graph(torus=(sc.road_length, math.inf), step=t)
        first = prior and t == 0 and sc.prior_sigma < math.inf
        fix = {"prior_sigma": sc.prior_sigma} if first else {}
        for k in range(N):
            G.add_node(k, pos=(float(self.truth[t, k, 0]), float(self.truth[t, k, 1])), **fix)
        sat = {"link_class": "sat"}
        if sc.pseudorange:
            sat["modality"] = "pseudorange"
        sl = self.links(t)
        a, b = self.link_a[sl], self.link_b[sl]
        for s in np.unique(b[b >= N]) - N:
            G.add_node(self.sat_names[s], pos=tuple(float(v) for v in self.sat_enu[t, s]),
                       anchor=True)  # fmt: skip
        for ai, bi, r, los in zip(a.tolist(), b.tolist(), self.link_range[sl].tolist(),
                                  self.link_los[sl].tolist()):  # fmt: skip
            if bi < N:
                G.add_edge(ai, bi, link_class="veh", range=r, los=los)
            else:
                G.add_edge(ai, self.sat_names[bi - N], range=r, los=los, **sat)
        return G

    def graphs(self, *, prior: bool = True) -> list[nx.Graph]:
        """The networks of all steps, for :func:`crlb.mobile.mobile_bounds` (see :meth:`graph`)."""
        return [self.graph(t, prior=prior) for t in range(self.n_steps)]

    def mean_neighbours(self) -> float:
        """Average number of V2V neighbours per vehicle and step."""
        v2v = int((~self.is_satellite_link()).sum())
        return 2.0 * v2v / (self.n_steps * self.n_vehicles)

    def mean_satellites_seen(self) -> float:
        """Average number of satellites a vehicle sees per step."""
        return int(self.is_satellite_link().sum()) / (self.n_steps * self.n_vehicles)


def _initial_road(sc: Scenario, rng: np.random.Generator):
    """Lanes, start positions and speeds (motion stream; fixed-shape draws)."""
    N, V = sc.n_vehicles, sc.vehicles_per_lane
    lane = np.repeat(np.arange(sc.n_lanes), V)
    spacing = sc.road_length / V
    phase = rng.uniform(0.0, spacing, sc.n_lanes)
    jitter = rng.uniform(-1.0, 1.0, N) * min(sc.position_jitter, 0.45 * spacing)
    speed_noise = rng.standard_normal(N)
    x0 = np.tile(np.arange(V) * spacing, sc.n_lanes) + phase[lane] + jitter
    y = sc.lane_centres()[lane]
    direction = np.asarray(sc.lane_directions)[lane]
    velocity = direction * np.maximum(sc.speed + sc.speed_spread * speed_noise, 0.0)
    return lane, np.column_stack([x0, y]), velocity


def _satellites(sc: Scenario, times: NDArray[np.float64]):
    enu, names, healthy = [], [], []
    for alm, week in sc.almanacs:
        enu.append(enu_positions(alm, week, sc.tow + times, sc.lat, sc.lon))
        prefix = (alm.name.split() or ["SAT"])[0]
        names.extend(f"{prefix}-{lab}" for lab in alm.labels)
        healthy.append(np.asarray(alm.health) == 0)
    names = _unique_names(names)
    return np.concatenate(enu, axis=1), tuple(names), np.concatenate(healthy)


def _unique_names(names: list[str]) -> list[str]:
    seen: dict[str, int] = {}
    out = []
    for n in names:
        c = seen.get(n, 0)
        seen[n] = c + 1
        out.append(n if c == 0 else f"{n}#{c}")
    return out


def simulate(scenario: Scenario | None = None, rng=None) -> Simulation:
    """Draw one realisation of the scenario.

    Parameters
    ----------
    scenario : Scenario, optional
        The settings (paper defaults if omitted).
    rng : int, SeedSequence or Generator, optional
        Seed. An int or SeedSequence is spawned into independent streams for
        motion, link states, range noise, INS noise, masks and the initial
        fix; a Generator seeds a SeedSequence from one draw of it.

    Returns
    -------
    Simulation

    Raises
    ------
    InvalidParameterError
        ``scenario`` is not a :class:`Scenario`.

    Notes
    -----
    Per step, every vehicle pair and every (vehicle, satellite) pair gets the
    same fixed-shape draws whether linked or not (two uniforms for the
    Markov chain, a standard normal and a standard exponential for the noise),
    so that the radius, the mask or alpha change which readings exist or
    which state they are in, never the random numbers behind the others.

    Examples
    --------
    >>> sim = simulate(Scenario(n_steps=2, alpha=1.0), rng=0)
    >>> bool(sim.link_los.all())  # alpha = 1: every reading is LOS
    True
    """
    sc = Scenario() if scenario is None else scenario
    if not isinstance(sc, Scenario):
        raise InvalidParameterError(f"scenario must be a Scenario, got {type(sc).__name__}")
    streams = dict(zip(_STREAMS, _spawn(rng, len(_STREAMS))))
    T, N, dt = sc.n_steps, sc.n_vehicles, sc.dt

    lane, start, velocity = _initial_road(sc, streams["motion"])
    times = np.arange(T) * dt
    truth = np.repeat(start[None], T, axis=0)
    truth[:, :, 0] += times[:, None] * velocity[None, :]

    sd = sc.sigma_displacement
    ins = np.zeros((T, N, 2))
    ins[1:] = np.diff(truth, axis=0) + sd * streams["ins"].standard_normal((T - 1, N, 2))
    prior_noise = streams["prior"].standard_normal((N, 2))
    if math.isfinite(sc.prior_sigma):
        prior_mean = truth[0] + sc.prior_sigma * prior_noise
    else:  # no information: the centre of the road section
        prior_mean = np.tile([sc.road_length / 2.0, sc.n_lanes * sc.lane_width / 2.0], (N, 1))

    clock = None
    if sc.pseudorange:  # a random walk from 0 [m]
        steps = sc.clock_drift_sigma * streams["clock"].standard_normal((T - 1, N))
        clock = np.concatenate([np.zeros((1, N)), np.cumsum(steps, axis=0)])

    sat_enu, sat_names, healthy = _satellites(sc, times)
    S = sat_enu.shape[1]
    lo, hi = sc.mask_deg
    mask = streams["masks"].uniform(lo, hi, (T, N)) if hi > lo else np.full((T, N), lo)

    # candidate pairs: vehicle pairs (a < b), then every (vehicle, satellite)
    ia, ib = np.triu_indices(N, 1)
    sa, ss = np.repeat(np.arange(N), S), np.tile(np.arange(S), N)
    pa = np.concatenate([ia, sa])
    pb = np.concatenate([ib, N + ss])
    n_v2v, Q = ia.size, ia.size + sa.size
    alpha_pair = np.where(np.arange(Q) < n_v2v, sc.alpha, sc.satellite_alpha)
    sigma_pair = np.where(np.arange(Q) < n_v2v, sc.sigma_r, sc.sigma_sat)
    tau_pair = np.where(np.arange(Q) < n_v2v, sc.tau, sc.tau_sat)
    L = sc.road_length

    z = np.zeros(Q, dtype=bool)
    active_prev = np.zeros(Q, dtype=bool)
    out_a, out_b, out_r, out_true, out_los, offsets = [], [], [], [], [], [0]
    for t in range(T):
        # true distances of every candidate pair
        d = truth[t, ia] - truth[t, ib]
        min_image(d, (L, math.inf), out=d)
        r_v2v = np.hypot(d[:, 0], d[:, 1])
        rel = sat_enu[t][None, :, :] - np.concatenate([truth[t], np.zeros((N, 1))], 1)[:, None]
        r_sat = np.linalg.norm(rel, axis=2)  # (N, S)
        el = np.degrees(np.arctan2(rel[..., 2], np.hypot(rel[..., 0], rel[..., 1])))
        seen = (el > mask[t][:, None]) & healthy[None, :]
        active = np.concatenate([r_v2v <= sc.radius, seen.ravel()])
        true_range = np.concatenate([r_v2v, r_sat.ravel()])

        u = streams["links"].random((2, Q))
        keep = active_prev & (u[0] < sc.los_persistence)
        z = np.where(keep, z, u[1] < alpha_pair)
        g = streams["noise"].standard_normal(Q)
        e = streams["noise"].standard_exponential(Q)
        reading = true_range + sigma_pair * g + np.where(z, 0.0, tau_pair * e)
        if clock is not None:
            reading[n_v2v:] += clock[t, sa]

        idx = np.flatnonzero(active)
        out_a.append(pa[idx])
        out_b.append(pb[idx])
        out_r.append(reading[idx])
        out_true.append(true_range[idx])
        out_los.append(z[idx])
        offsets.append(offsets[-1] + idx.size)
        active_prev = active

    return Simulation(
        scenario=sc,
        truth=truth,
        lane=lane,
        velocity=velocity,
        ins=ins,
        prior_mean=prior_mean,
        sat_enu=sat_enu,
        sat_names=sat_names,
        sat_healthy=healthy,
        mask=mask,
        offsets=np.asarray(offsets, dtype=np.int64),
        link_a=np.concatenate(out_a).astype(np.int64),
        link_b=np.concatenate(out_b).astype(np.int64),
        link_range=np.concatenate(out_r),
        link_true=np.concatenate(out_true),
        link_los=np.concatenate(out_los),
        clock=clock,
    )


def _spawn(rng, n: int) -> list[np.random.Generator]:
    """``n`` independent generators from an int / SeedSequence / Generator / None."""
    if isinstance(rng, np.random.Generator):
        seq = np.random.SeedSequence(int(rng.integers(2**63)))
    elif isinstance(rng, np.random.SeedSequence):
        seq = rng
    else:
        seq = np.random.SeedSequence(rng)
    return [np.random.default_rng(s) for s in seq.spawn(n)]
