r"""Noise models fitted to measured ranging errors by maximum likelihood.

:func:`fit_los_nlos` fits the paper's mixture (LOS Gaussian, NLOS
ex-Gaussian, LOS fraction :math:`\alpha`) to measured errors
:math:`x_i` = measured range minus true range [m]; :func:`fit_noise` fits any
family of :data:`FAMILIES` (a plain Gaussian, an ex-Gaussian, the paper's
mixture with a shared or a separate NLOS sigma, a two-Gaussian mixture). The
result, a :class:`NoiseFit`, holds the fitted :class:`~crlb.noise.NoiseModel`
(usable in :func:`crlb.network_bounds`), the estimates with standard errors and
intervals, :math:`g` = :func:`crlb.fisher_information` of the fitted model with
its interval, the log-likelihood, AIC and BIC.

>>> from crlb.noise import ExGaussian, Gaussian, los_nlos
>>> truth = los_nlos(0.6, Gaussian(1.0), ExGaussian(1.0, tau=5.0))
>>> fit = fit_los_nlos(truth.sample(4000, rng=1))
>>> fit.names
('alpha', 'loc', 'sigma', 'tau')
>>> bool(abs(fit.params["tau"] - 5.0) < 3 * fit.stderr[3])
True

Model choices
-------------
* The NLOS reading is the LOS reading plus an exponential excess delay, so its
  Gaussian part has the LOS ``loc`` and, in the paper's model (the default),
  the LOS ``sigma`` (``shared_sigma=False`` frees it).
* ``loc`` (a common bias of the ranging, e.g. an uncalibrated antenna delay)
  is fitted by default: :math:`g` does not depend on it, but fixing it at 0
  when the radios have a bias would push the bias into ``sigma`` and ``tau``.
  ``loc=0.0`` fixes it, as in the paper's :math:`\mathcal N(0, \sigma^2)`.

Method
------
Unlabelled errors: EM (:mod:`crlb.noise._families`) from three starting LOS
fractions, the best continued, then damped Newton steps on the exact
log-likelihood (analytic gradient; Hessian by central differences of it) to
the maximum, where the Newton decrement is below 1e-10. Labelled errors
(``labels``: True for LOS): the same on the likelihood of the pairs (error,
label), whose :math:`\hat\alpha` is the LOS fraction and whose classes
couple only through the shared ``loc`` and ``sigma``.

Intervals (``intervals=``): ``"observed"`` (default) inverts the observed
information :math:`-\nabla^2 \ell` in the unconstrained coordinates (logit
:math:`\alpha`, log of the scales), gives Wald intervals there (mapped back,
so they stay in the parameter's domain) and delta-method standard errors;
:math:`g` gets a Wald interval on :math:`\ln g` with the gradient of
:math:`g` by central differences. ``"bootstrap"`` resamples the errors (with
their labels) ``n_bootstrap`` times with spawned generators of ``rng`` and
refits: percentile intervals.

Identifiability
---------------
:class:`~crlb.errors.NotIdentifiableError` (``reason`` says which) when

* ``too_few_samples``: fewer than 10 errors per free parameter (40 for the
  paper's mixture with ``loc`` fitted), fewer than 3 distinct values, or, with
  labels, fewer than 10 errors in a class;
* ``no_nlos`` / ``no_los``: a mixture weight collapses, i.e. the fitted NLOS
  (LOS) component carries fewer than 5 of the errors: the data show no NLOS
  tail (no LOS core); ``suggestion`` names the one-component model;
* ``tau_collapse``: ``tau`` falls below 1% of the NLOS sigma, where the
  NLOS density is the LOS Gaussian shifted by ``tau``;
* ``sigma_collapse``: a sigma falls below 1e-6 of the spread of the errors
  (a component collapsing onto a few equal values);
* ``flat_likelihood``: the observed information is not positive definite at
  the fit (or its condition number exceeds 1e12), the standard error of
  logit :math:`\alpha` or of the log of a scale exceeds
  :math:`\ln(100)/1.96 = 2.35` (a 95% interval spanning a factor
  :math:`10^4` in the odds or the scale), or Newton's method climbs a flat
  ridge toward an edge for 50 steps.
"""

from __future__ import annotations

import math
import types
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ndtri

from crlb._lib.frozen import freeze_arrays
from crlb._lib.typing import SeedLike
from crlb._lib.validate import fraction, integer, real
from crlb.errors import InvalidParameterError, NotIdentifiableError

from ._base import NoiseModel
from ._data import as_errors, as_labels
from ._families import FAMILIES, Family, family

__all__ = ["FAMILIES", "NoiseFit", "fit_los_nlos", "fit_noise"]

MIN_PER_PARAMETER = 10
MIN_PER_CLASS = 10
MIN_COMPONENT = 5.0
TAU_COLLAPSE = 1e-2
SIGMA_COLLAPSE = 1e-6
MAX_CONDITION = 1e12
#: Largest magnitude of an error (or of a fixed ``loc``) relative to the errors' spread.
MAX_SPAN = 1e100
# Largest standard error of logit(alpha) or of the log of a scale: 2.35 = ln(100) / 1.96,
# a 95% interval spanning a factor 10^4 in the odds alpha / (1 - alpha) or in the scale.
MAX_LOG_STDERR = math.log(100.0) / 1.96

# EM finds the basin of the maximum, Newton the maximum itself: EM stops at a relative
# log-likelihood change of _EM_START_TOL from each start, of _EM_TOL from the best.
_EM_START_TOL = 1e-6
_EM_TOL = 1e-8
_EM_MAX = 300
_NEWTON_MAX = 50
_NEWTON_PATIENCE = 8  # Newton from an EM point converges in fewer steps when identified
_NEWTON_TOL = 1e-10  # Newton decrement g' (-H)^-1 g, in log-likelihood units
_HESS_STEP = 1e-5  # relative step of the central differences of the gradient
_G_STEP = 1e-4  # relative step of the central differences of g


def _fisher_information(model: NoiseModel) -> float:
    from crlb.information import fisher_information  # crlb.information imports crlb.noise

    return fisher_information(model)


# ---------------------------------------------------------------------------
# Identifiability
# ---------------------------------------------------------------------------


def _not_identifiable(fam: Family, reason: str, msg: str, suggestion: str | None = None):
    hint = f"; fit {suggestion!r} instead (crlb.noise.fit_noise(errors, {suggestion!r}))"
    return NotIdentifiableError(
        f"{fam.name}: {msg}{hint if suggestion else ''}",
        family=fam.name,
        reason=reason,
        suggestion=suggestion,
    )


def _check_counts(fam: Family, x: NDArray, labels: NDArray | None) -> None:
    n, k = len(x), len(fam.names)
    need = MIN_PER_PARAMETER * k
    if n < need:
        raise _not_identifiable(
            fam,
            "too_few_samples",
            f"{n} errors for {k} free parameters ({', '.join(fam.names)}): at least "
            f"{need} are needed ({MIN_PER_PARAMETER} per parameter)",
        )
    if np.unique(x).size < 3:
        raise _not_identifiable(
            fam, "too_few_samples", f"the {n} errors take fewer than 3 distinct values"
        )
    if labels is None:
        return
    n_los = int(labels.sum())
    no_los = "exgaussian" if fam.nlos_kind == "exgaussian" else "gaussian"
    for what, count, code, other in (
        ("LOS", n_los, "no_los", no_los),
        ("NLOS", n - n_los, "no_nlos", "gaussian"),
    ):
        if count < MIN_PER_CLASS:
            raise _not_identifiable(
                fam,
                code if count == 0 else "too_few_samples",
                f"{count} errors are labelled {what}: at least {MIN_PER_CLASS} per class "
                "are needed",
                other,
            )


def _check_collapse(fam: Family, p: Mapping[str, float], n: int, spread: float) -> None:
    """Raise when the parameters ``p`` sit at an edge where the model loses a component."""
    if fam.mixture:
        a = p["alpha"]
        if (1.0 - a) * n < MIN_COMPONENT:
            raise _not_identifiable(
                fam,
                "no_nlos",
                f"no NLOS tail: the fitted NLOS weight 1 - alpha = {1.0 - a:.3g} carries "
                f"{(1.0 - a) * n:.3g} of the {n} errors (fewer than {MIN_COMPONENT:g})",
                "gaussian",
            )
        if a * n < MIN_COMPONENT:
            other = "exgaussian" if fam.nlos_kind == "exgaussian" else "gaussian"
            raise _not_identifiable(
                fam,
                "no_los",
                f"no LOS core: the fitted LOS weight alpha = {a:.3g} carries {a * n:.3g} of "
                f"the {n} errors (fewer than {MIN_COMPONENT:g})",
                other,
            )
    m = fam.in_meters  # messages in m (the fit runs in units of a power of two)
    for name in ("sigma", "nlos_sigma"):
        if name in fam.names and p[name] < SIGMA_COLLAPSE * spread:
            raise _not_identifiable(
                fam,
                "sigma_collapse",
                f"{name} collapses to {m(name, p[name]):.3g} m (below {SIGMA_COLLAPSE:g} of "
                f"the errors' spread {m('sigma', spread):.3g} m): a component sits on a few "
                "equal values",
            )
    if "tau" in fam.names and p["tau"] < TAU_COLLAPSE * p["nlos_sigma"]:
        raise _not_identifiable(
            fam,
            "tau_collapse",
            f"no NLOS tail: the excess delay collapses, tau = {m('tau', p['tau']):.3g} m is "
            f"below {TAU_COLLAPSE:g} of sigma = {m('sigma', p['nlos_sigma']):.3g} m, so the "
            "NLOS density is the LOS Gaussian shifted by tau",
            "gaussian",
        )


# ---------------------------------------------------------------------------
# Units: the fit runs on the errors divided by a power of two near their spread
# ---------------------------------------------------------------------------


def _unit_exponent(x: NDArray, loc: float | None) -> int:
    """k such that ``x / 2**k`` has an interquartile range in [0.5, 1) m: the fit's unit.

    Dividing by a power of two is exact, so the fit of ``2**j x`` is that of
    ``x`` scaled by ``2**j`` bit for bit, and in these units no square over- or
    underflows whatever the errors' magnitude.

    Raises
    ------
    InvalidParameterError
        An error (or the fixed ``loc``) more than :data:`MAX_SPAN` times the spread.
    """
    values = np.abs(x) if loc is None else np.append(np.abs(x), abs(loc))
    i_top = int(np.argmax(values))
    e = math.frexp(float(values[i_top]))[1]
    with np.errstate(under="ignore"):  # errors 2**-1074 below the largest do not count
        x1 = np.ldexp(x, -e)  # |x1| < 1
    q25, q75 = np.quantile(x1, [0.25, 0.75])
    spread = float(q75 - q25) or float(np.std(x1))
    if spread * MAX_SPAN < 1.0:
        what = "loc" if i_top == x.size else f"errors[{i_top}]"
        value = loc if i_top == x.size else float(x[i_top])
        raise InvalidParameterError(
            f"{what} = {value!r} m is more than {MAX_SPAN:g} times the spread of the errors "
            f"(interquartile range {math.ldexp(spread, e):.3g} m): a unit mix-up or a "
            "corrupted reading?",
            param="loc" if i_top == x.size else "errors",
        )
    return e + math.frexp(spread)[1]


def _in_meters(values: NDArray, exponents: NDArray) -> NDArray:
    with np.errstate(over="ignore", under="ignore"):  # checked by the caller
        return np.ldexp(values, exponents)


# ---------------------------------------------------------------------------
# Maximization: EM, then Newton
# ---------------------------------------------------------------------------


def _em(
    fam: Family, x: NDArray, labels: NDArray | None, p: dict[str, float], tol: float, spread: float
) -> tuple[dict[str, float], float, int]:
    ll_old = -math.inf
    for it in range(1, _EM_MAX + 1):
        new, ll = fam.em_step(x, p, labels)
        if ll - ll_old <= tol * abs(ll):
            return p, ll, it
        _check_collapse(fam, new, len(x), spread)
        p, ll_old = new, ll
    return p, ll_old, _EM_MAX


def _hessian(fam: Family, eta: NDArray, x: NDArray, labels: NDArray | None) -> NDArray:
    """Hessian of the log-likelihood in eta: central differences of the analytic gradient."""
    h = fam.steps(fam.from_eta(eta), _HESS_STEP)
    cols = []
    for j, hj in enumerate(h):
        e = np.zeros_like(eta)
        e[j] = hj
        cols.append(
            (fam.gradient(eta + e, x, labels) - fam.gradient(eta - e, x, labels)) / (2 * hj)
        )
    H = np.column_stack(cols)
    return 0.5 * (H + H.T)


def _information_cholesky(fam: Family, H: NDArray) -> NDArray | None:
    """Cholesky factor of the scaled observed information, None if not well posed."""
    d = np.sqrt(np.abs(np.diag(H)))
    if not np.all(d > 0.0) or not np.all(np.isfinite(H)):
        return None
    info = -H / np.outer(d, d)
    try:
        L = np.linalg.cholesky(info)
    except np.linalg.LinAlgError:
        return None
    if (np.max(np.diag(L)) / np.min(np.diag(L))) ** 2 > MAX_CONDITION:
        return None
    return L


def _newton(
    fam: Family, x: NDArray, labels: NDArray | None, eta: NDArray, spread: float
) -> tuple[NDArray, float, NDArray, int]:
    """Damped Newton to the maximum; returns ``(eta, loglik, hessian, steps)``."""
    eta0 = eta
    ll = fam.loglik(eta, x, labels)
    for it in range(1, _NEWTON_MAX + 1):
        g = fam.gradient(eta, x, labels)
        H = _hessian(fam, eta, x, labels)
        try:
            step = np.linalg.solve(-H, g)
        except np.linalg.LinAlgError:
            step = None
        decrement = float(g @ step) if step is not None else -1.0
        if decrement < 0.0 or not math.isfinite(decrement):
            step, decrement = g / (np.abs(np.diag(H)) + 1e-300), math.inf  # ascent fallback
        if decrement < _NEWTON_TOL:
            return eta, ll, H, it
        if it >= _NEWTON_PATIENCE and _on_ridge(fam, eta, H):
            raise _ridge(fam, eta0, eta, it)
        t = 1.0
        for _ in range(40):
            trial = eta + t * step
            ll_trial = fam.loglik(trial, x, labels)
            if ll_trial >= ll - 1e-12 * abs(ll):
                break
            t *= 0.5
        else:
            return eta, ll, H, it  # no ascent along the step: at the maximum to rounding
        eta, ll = trial, ll_trial
        _check_collapse(fam, fam.full(fam.from_eta(eta)), len(x), spread)
    raise _ridge(fam, eta0, eta, _NEWTON_MAX)


def _on_ridge(fam: Family, eta: NDArray, H: NDArray) -> bool:
    """Whether a weight or scale is undetermined at eta (a slow Newton is then on a ridge)."""
    try:
        var = np.diag(np.linalg.inv(-H))
    except np.linalg.LinAlgError:
        return False
    if np.any(~(var > 0.0)):
        return False  # not yet where the information is positive definite
    se = np.sqrt(var)
    logs = [i for i, n in enumerate(fam.names) if n not in ("loc", "nlos_loc")]
    return bool(np.any(~(se[logs] <= MAX_LOG_STDERR)))


def _ridge(fam: Family, eta0: NDArray, eta: NDArray, steps: int) -> NotIdentifiableError:
    """The error for a likelihood that keeps rising along a flat ridge (Newton does not stop)."""
    before, after = fam.full(fam.from_eta(eta0)), fam.full(fam.from_eta(eta))
    m = fam.in_meters
    moved = [
        f"{n} {m(n, before[n]):.3g} -> {m(n, after[n]):.3g}"
        for n, e0, e1 in zip(fam.names, eta0, eta)
        if abs(e1 - e0) > 0.1
    ]
    # the edge it heads for: tau -> 0 is the Gaussian, alpha -> 0 the NLOS density alone
    suggestion = "gaussian"
    tau_shrinks = "tau" in fam.names and after["tau"] < 0.9 * before["tau"]
    if not tau_shrinks and "alpha" in fam.names and after["alpha"] < before["alpha"]:
        suggestion = "exgaussian" if fam.nlos_kind == "exgaussian" else "gaussian"
    return _not_identifiable(
        fam,
        "flat_likelihood",
        f"the likelihood keeps rising slowly along a flat ridge ({', '.join(moved) or 'no move'} "
        f"in {steps} Newton steps): its maximum is at the edge of the model",
        suggestion,
    )


@dataclass(frozen=True)
class _Maximum:
    theta: NDArray
    loglik: float
    hessian: NDArray  # in eta
    iterations: int


def _maximize(
    fam: Family, x: NDArray, labels: NDArray | None, starts: list[dict[str, float]] | None = None
) -> _Maximum:
    spread = float(np.std(x))
    if not fam.has_nlos:  # the Gaussian: closed form (no EM, no iteration)
        p, _ = fam.em_step(x, fam.starts(x)[0], labels)
        _check_collapse(fam, p, len(x), spread)
        eta = fam.to_eta(fam.vector(p))
        return _Maximum(fam.vector(p), fam.loglik(eta, x, labels), _hessian(fam, eta, x, labels), 1)
    best, failure, its = None, None, 0
    for p0 in starts or fam.starts(x):
        try:
            p, ll, it = _em(fam, x, labels, p0, _EM_START_TOL, spread)
        except NotIdentifiableError as exc:
            failure = failure or exc
            continue
        its += it
        if best is None or ll > best[1]:
            best = (p, ll)
    if best is None:
        raise failure
    p, _, it = _em(fam, x, labels, best[0], _EM_TOL, spread)
    eta, ll, H, steps = _newton(fam, x, labels, fam.to_eta(fam.vector(p)), spread)
    return _Maximum(fam.from_eta(eta), ll, H, its + it + steps)


# ---------------------------------------------------------------------------
# Intervals
# ---------------------------------------------------------------------------


def _g_of_eta(fam: Family, eta: NDArray) -> float:
    return _fisher_information(fam.model(fam.from_eta(eta)))


def _check_determined(fam: Family, theta: NDArray, se_eta: NDArray) -> None:
    """Raise when a weight or scale is not determined (see :data:`MAX_LOG_STDERR`)."""
    for name, value, se in zip(fam.names, theta, se_eta):
        if name in ("loc", "nlos_loc") or se <= MAX_LOG_STDERR:
            continue
        coord = "logit(alpha)" if name == "alpha" else f"log({name})"
        suggestion = "gaussian"
        if name == "alpha" and value < 0.5 and fam.nlos_kind == "exgaussian":
            suggestion = "exgaussian"
        raise _not_identifiable(
            fam,
            "flat_likelihood",
            f"these errors do not determine {name} = {fam.in_meters(name, value):.3g}: the "
            "standard error of "
            f"{coord} is {se:.3g} (above {MAX_LOG_STDERR:.3g}: its 95% interval spans more "
            "than a factor 10^4), the likelihood is nearly flat along it",
            suggestion if fam.has_nlos else None,
        )


def _observed_intervals(
    fam: Family, m: _Maximum, z: float
) -> tuple[NDArray, NDArray, NDArray, float, float, NDArray]:
    """Delta-method s.e., covariance and Wald intervals (in eta, mapped back); g the same."""
    if _information_cholesky(fam, m.hessian) is None:
        raise _not_identifiable(
            fam,
            "flat_likelihood",
            "the observed information (minus the Hessian of the log-likelihood) is not "
            "positive definite or is ill conditioned at the fit: these errors do not pin "
            f"down {', '.join(fam.names)} jointly",
            "gaussian" if fam.has_nlos else None,
        )
    cov_eta = np.linalg.inv(-m.hessian)
    cov_eta = 0.5 * (cov_eta + cov_eta.T)
    eta = fam.to_eta(m.theta)
    se_eta = np.sqrt(np.diag(cov_eta))
    _check_determined(fam, m.theta, se_eta)
    J = fam.jacobian(m.theta)
    cov = cov_eta * np.outer(J, J)
    lo, hi = fam.from_eta(eta - z * se_eta), fam.from_eta(eta + z * se_eta)
    g = _g_of_eta(fam, eta)
    h = fam.steps(m.theta, _G_STEP)
    grad = np.empty(len(eta))
    for j, hj in enumerate(h):
        e = np.zeros_like(eta)
        e[j] = hj
        grad[j] = (math.log(_g_of_eta(fam, eta + e)) - math.log(_g_of_eta(fam, eta - e))) / (2 * hj)
    se_log_g = math.sqrt(max(float(grad @ cov_eta @ grad), 0.0))
    g_int = np.array([g * math.exp(-z * se_log_g), g * math.exp(z * se_log_g)])
    return np.sqrt(np.diag(cov)), cov, np.column_stack([lo, hi]), g, g * se_log_g, g_int


def _bootstrap(
    fam: Family,
    x: NDArray,
    labels: NDArray | None,
    m: _Maximum,
    n_bootstrap: int,
    rng: SeedLike,
) -> tuple[NDArray, int]:
    """Refits on resampled errors (warm-started at the fit): rows of (parameters..., g)."""
    start = [fam.full(m.theta)]
    rows, failures = [], 0
    for child in np.random.default_rng(rng).spawn(n_bootstrap):
        idx = child.integers(0, len(x), len(x))
        xb, lb = x[idx], None if labels is None else labels[idx]
        try:
            _check_counts(fam, xb, lb)
            mb = _maximize(fam, xb, lb, start)
        except NotIdentifiableError:
            failures += 1
            continue
        rows.append(np.append(mb.theta, _fisher_information(fam.model(mb.theta))))
    return np.array(rows).reshape(-1, len(m.theta) + 1), failures


# ---------------------------------------------------------------------------
# The result
# ---------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class NoiseFit:
    """A noise model fitted to measured errors by maximum likelihood.

    Attributes
    ----------
    family : str
        The fitted family (a key of :data:`FAMILIES`).
    model : NoiseModel
        The fitted density (a :class:`~crlb.noise.Gaussian`,
        :class:`~crlb.noise.ExGaussian` or :func:`~crlb.noise.los_nlos` mixture).
    names : tuple of str
        The free parameters, in the order of ``estimate``: among ``alpha``,
        ``loc`` [m], ``sigma`` [m], ``nlos_loc`` [m], ``nlos_sigma`` [m], ``tau`` [m].
    estimate, stderr : ndarray, shape (k,)
        Maximum-likelihood estimates and their standard errors (observed
        information, delta method), in the parameters' units.
    covariance : ndarray, shape (k, k)
        Asymptotic covariance of ``estimate`` (inverse observed information).
    interval : ndarray, shape (k, 2)
        ``confidence`` intervals (``interval_method``).
    g, g_stderr : float
        :func:`crlb.fisher_information` of ``model`` [1/m^2] and its standard error.
    g_interval : ndarray, shape (2,)
        ``confidence`` interval of ``g`` [1/m^2].
    loglik : float
        Maximized log-likelihood (of the pairs (error, label) when labelled).
    n : int
        Number of errors.
    confidence : float
        Level of the intervals.
    interval_method : str
        ``"observed"`` or ``"bootstrap"``.
    fixed : mapping
        Parameters held fixed (read-only): ``loc`` when given, ``alpha`` of a
        one-component family.
    labelled : bool
        Whether LOS/NLOS labels were given.
    iterations : int
        EM and Newton iterations of the fit.
    bootstrap : ndarray, shape (B, k + 1), or None
        Bootstrap refits (the parameters, then g), when bootstrapped.
    bootstrap_failures : int
        Bootstrap resamples whose fit was not identifiable (left out).
    """

    family: str
    model: NoiseModel
    names: tuple[str, ...]
    estimate: NDArray[np.float64]
    stderr: NDArray[np.float64]
    covariance: NDArray[np.float64]
    interval: NDArray[np.float64]
    g: float
    g_stderr: float
    g_interval: NDArray[np.float64]
    loglik: float
    n: int
    confidence: float
    interval_method: str
    fixed: Mapping[str, float]
    labelled: bool
    iterations: int
    bootstrap: NDArray[np.float64] | None = None
    bootstrap_failures: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "fixed", types.MappingProxyType(dict(self.fixed)))
        freeze_arrays(self)

    @property
    def k(self) -> int:
        """Number of free parameters."""
        return len(self.names)

    @property
    def aic(self) -> float:
        """Akaike's information criterion :math:`2k - 2\\ell`."""
        return 2.0 * self.k - 2.0 * self.loglik

    @property
    def bic(self) -> float:
        """Schwarz's Bayesian information criterion :math:`k \\ln n - 2\\ell`."""
        return self.k * math.log(self.n) - 2.0 * self.loglik

    @property
    def params(self) -> dict[str, float]:
        """The estimates by name (free and fixed)."""
        return {**dict(zip(self.names, self.estimate.tolist())), **self.fixed}

    def interval_of(self, name: str) -> tuple[float, float]:
        """The ``confidence`` interval of parameter ``name`` (a fixed one: its value twice)."""
        if name in self.fixed:
            return (self.fixed[name], self.fixed[name])
        if name not in self.names:
            raise InvalidParameterError(
                f"{self.family} has no parameter {name!r} (it has {', '.join(self.names)})",
                param="name",
            )
        lo, hi = self.interval[self.names.index(name)]
        return (float(lo), float(hi))

    @property
    def alpha(self) -> float:
        """The LOS fraction (1 for a Gaussian fit, 0 for an ex-Gaussian one)."""
        return self.params["alpha"]

    @property
    def los(self) -> NoiseModel:
        """The LOS component (a one-component fit's model: its weight is then 1 or 0)."""
        return self.model.components[0] if hasattr(self.model, "components") else self.model

    @property
    def nlos(self) -> NoiseModel:
        """The NLOS component (a one-component fit's model: its weight is then 0 or 1)."""
        return self.model.components[1] if hasattr(self.model, "components") else self.model

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready summary: parameters with s.e. and intervals, g, loglik, AIC, BIC."""
        params = {
            name: {
                "estimate": float(est),
                "stderr": float(se),
                "interval": [float(lo), float(hi)],
            }
            for name, est, se, (lo, hi) in zip(
                self.names, self.estimate, self.stderr, self.interval
            )
        }
        return {
            "family": self.family,
            "description": FAMILIES[self.family],
            "model": repr(self.model),
            "params": params,
            "fixed": dict(self.fixed),
            "g": self.g,
            "g_stderr": self.g_stderr,
            "g_interval": self.g_interval.tolist(),
            "confidence": self.confidence,
            "interval_method": self.interval_method,
            "loglik": self.loglik,
            "aic": self.aic,
            "bic": self.bic,
            "n": self.n,
            "labelled": self.labelled,
            "bootstrap_failures": self.bootstrap_failures,
        }

    def summary(self) -> str:
        """A short text report: the model, each parameter with its interval, g, AIC/BIC."""
        pct = f"{100 * self.confidence:g}%"
        lines = [
            f"{self.family}: {FAMILIES[self.family]}; n = {self.n}"
            + (" (labelled)" if self.labelled else ""),
            f"  {'parameter':<11} {'estimate':>11} {'s.e.':>10}   "
            f"{pct} interval ({self.interval_method})",
        ]
        for name, est, se, (lo, hi) in zip(self.names, self.estimate, self.stderr, self.interval):
            lines.append(f"  {name:<11} {est:11.5g} {se:10.3g}   [{lo:.5g}, {hi:.5g}]")
        for name, value in self.fixed.items():
            lines.append(f"  {name:<11} {value:11.5g} {'(fixed)':>10}")
        lo, hi = self.g_interval
        lines.append(
            f"  g = {self.g:.6g} 1/m^2 (s.e. {self.g_stderr:.3g}), {pct} interval "
            f"[{lo:.6g}, {hi:.6g}]; 1/g = {1 / self.g:.6g} m^2"
        )
        lines.append(f"  loglik {self.loglik:.6g}, AIC {self.aic:.6g}, BIC {self.bic:.6g}")
        if self.bootstrap_failures:
            lines.append(f"  {self.bootstrap_failures} bootstrap refits were not identifiable")
        return "\n".join(lines)


# ---------------------------------------------------------------------------
# The entry points
# ---------------------------------------------------------------------------


def fit_noise(
    errors: ArrayLike,
    model: str = "los_nlos",
    labels: ArrayLike | None = None,
    *,
    loc: float | None = None,
    intervals: str = "observed",
    n_bootstrap: int = 200,
    confidence: float = 0.95,
    rng: SeedLike = None,
) -> NoiseFit:
    """Fit a noise family to measured ranging errors by maximum likelihood.

    Parameters
    ----------
    errors : array_like, shape (n,)
        Measured errors (measured minus true range) [m], finite.
    model : str, default "los_nlos"
        A key of :data:`FAMILIES`: ``"gaussian"``, ``"exgaussian"``,
        ``"los_nlos"`` (the paper's mixture, shared sigma), ``"los_nlos_2sigma"``
        or ``"gaussian_mixture"``.
    labels : array_like of bool, shape (n,), optional
        True (or 1, ``"los"``) for a LOS reading, False (0, ``"nlos"``) for NLOS;
        only for the mixtures. Without labels the classes are fitted by EM.
    loc : float, optional
        Fix the LOS location [m] (``0.0``: the paper's model); fitted if None.
    intervals : {"observed", "bootstrap"}
        Wald intervals from the observed information, or bootstrap percentiles.
    n_bootstrap : int, default 200
        Bootstrap resamples (only with ``intervals="bootstrap"``).
    confidence : float, default 0.95
        Level of the intervals, in (0, 1).
    rng : SeedLike, optional
        Seeds the bootstrap (one spawned generator per resample).

    Returns
    -------
    NoiseFit

    Raises
    ------
    InvalidParameterError
        Errors that are not finite numbers, labels of the wrong length or
        values, labels for a one-component family, an unknown ``model`` or
        ``intervals``.
    NotIdentifiableError
        The errors cannot identify the model (see the module docstring:
        too few samples, a collapsing component, a flat likelihood).

    Examples
    --------
    >>> import numpy as np
    >>> x = np.random.default_rng(0).normal(0.3, 2.0, 500)
    >>> fit = fit_noise(x, "gaussian")
    >>> bool(np.allclose(fit.estimate, [x.mean(), x.std()])), round(fit.g * float(x.var()), 12)
    (True, 1.0)
    """
    x = as_errors(errors)
    fam = family(model, None if loc is None else real("loc", loc))
    lab = None
    if labels is not None:
        if not fam.mixture:
            raise InvalidParameterError(
                f"labels apply to the LOS/NLOS mixtures, not to {model!r}", param="labels"
            )
        lab = as_labels(labels, len(x))
    if intervals not in ("observed", "bootstrap"):
        raise InvalidParameterError(
            f"intervals must be 'observed' or 'bootstrap', got {intervals!r}", param="intervals"
        )
    conf = fraction("confidence", confidence, interval="(0, 1)")
    z = float(ndtri(0.5 + 0.5 * conf))
    B = integer("n_bootstrap", n_bootstrap, minimum=20) if intervals == "bootstrap" else 0
    _check_counts(fam, x, lab)
    # the fit runs in units of 2**k m (exact), the result is in m
    k = _unit_exponent(x, fam.loc)
    unit = Family(fam.name, None if fam.loc is None else math.ldexp(fam.loc, -k), k)
    xs = np.ldexp(x, -k)
    m = _maximize(unit, xs, lab)
    se, cov, interval, g_unit, g_se, g_int = _observed_intervals(unit, m, z)
    exps = np.array([0 if name == "alpha" else k for name in fam.names])
    theta = _in_meters(m.theta, exps)
    model = fam.model(theta)  # refuses a parameter outside the float range
    g = _fisher_information(model)  # refuses a g outside the float range
    g_se, g_int = g * (g_se / g_unit), g * (g_int / g_unit)
    se = _in_meters(se, exps)
    cov = _in_meters(cov, exps[:, None] + exps[None, :])
    interval = _in_meters(interval, exps[:, None])
    boot, failures = None, 0
    if intervals == "bootstrap":
        boot, failures = _bootstrap(unit, xs, lab, m, B, rng)
        if len(boot) < 2:
            raise _not_identifiable(
                fam, "flat_likelihood", f"{failures} of {B} bootstrap refits were not identifiable"
            )
        boot = _in_meters(boot, np.append(exps, -2 * k))
        q = [0.5 - 0.5 * conf, 0.5 + 0.5 * conf]
        interval = np.quantile(boot[:, :-1], q, axis=0).T
        g_int = np.quantile(boot[:, -1], q)
    if not all(np.all(np.isfinite(a)) for a in (se, cov, interval, g_int)):
        raise InvalidParameterError(
            f"{fam.name}: the standard errors of the fit to these errors exceed the float "
            "range; express the errors in another unit",
            param="errors",
        )
    return NoiseFit(
        family=fam.name,
        model=model,
        names=fam.names,
        estimate=theta,
        stderr=se,
        covariance=cov,
        interval=interval,
        g=g,
        g_stderr=g_se,
        g_interval=g_int,
        loglik=m.loglik - len(x) * k * math.log(2.0),
        n=len(x),
        confidence=conf,
        interval_method=intervals,
        fixed=fam.fixed,
        labelled=lab is not None,
        iterations=m.iterations,
        bootstrap=boot,
        bootstrap_failures=failures,
    )


def fit_los_nlos(
    errors: ArrayLike,
    labels: ArrayLike | None = None,
    *,
    nlos: str = "exgaussian",
    shared_sigma: bool | None = None,
    loc: float | None = None,
    intervals: str = "observed",
    n_bootstrap: int = 200,
    confidence: float = 0.95,
    rng: SeedLike = None,
) -> NoiseFit:
    """Fit the paper's LOS/NLOS mixture to measured ranging errors (maximum likelihood).

    LOS readings are :math:`\\mathcal N(loc, \\sigma^2)`; an NLOS reading is the
    same plus an exponential excess delay of mean ``tau`` (ex-Gaussian), with
    probability :math:`1 - \\alpha`. EM when ``labels`` are missing, direct
    maximum likelihood of the labelled classes when given.

    Parameters
    ----------
    errors : array_like, shape (n,)
        Measured errors (measured minus true range) [m].
    labels : array_like of bool, shape (n,), optional
        True/1/``"los"`` for LOS readings, False/0/``"nlos"`` for NLOS.
    nlos : {"exgaussian", "gaussian"}
        The NLOS density: the paper's ex-Gaussian, or a Gaussian with its own
        location and sigma (the ``"gaussian_mixture"`` family).
    shared_sigma : bool, optional
        Whether the NLOS Gaussian part has the LOS sigma. Default: True for the
        ex-Gaussian (the paper's model), False for a Gaussian NLOS (which has
        its own sigma; True is not offered for it).
    loc : float, optional
        Fix the LOS location [m] (``0.0`` is the paper's model); fitted if None.
    intervals, n_bootstrap, confidence, rng
        As for :func:`fit_noise`.

    Returns
    -------
    NoiseFit
        ``fit.model`` is the fitted :func:`~crlb.noise.los_nlos` mixture;
        ``fit.alpha``, ``fit.los``, ``fit.nlos`` its parts (as
        :class:`~crlb.design.DesignProblem` takes them).

    Raises
    ------
    InvalidParameterError
        Bad ``errors`` or ``labels`` (non-finite values, wrong length), an
        unknown ``nlos``, or ``shared_sigma=True`` with ``nlos="gaussian"``.
    NotIdentifiableError
        Too few errors (10 per free parameter; 10 per class with labels), no NLOS
        tail (``reason="no_nlos"`` or ``"tau_collapse"``, suggestion
        ``"gaussian"``), no LOS core, or a flat likelihood.

    Examples
    --------
    >>> from crlb.noise import ExGaussian, Gaussian, los_nlos
    >>> truth = los_nlos(0.5, Gaussian(0.5), ExGaussian(0.5, tau=3.0))
    >>> x = truth.sample(3000, rng=2)
    >>> fit = fit_los_nlos(x, loc=0.0)
    >>> fit.names, round(fit.alpha, 1)
    (('alpha', 'sigma', 'tau'), 0.5)
    >>> lo, hi = fit.g_interval
    >>> bool(lo < fit.g < hi)
    True
    """
    if nlos == "exgaussian":
        name = "los_nlos" if shared_sigma in (None, True) else "los_nlos_2sigma"
    elif nlos == "gaussian":
        if shared_sigma:
            raise InvalidParameterError(
                "shared_sigma=True is offered for the ex-Gaussian NLOS only: a Gaussian NLOS "
                "has its own sigma",
                param="shared_sigma",
            )
        name = "gaussian_mixture"
    else:
        raise InvalidParameterError(
            f"nlos must be 'exgaussian' or 'gaussian', got {nlos!r}", param="nlos"
        )
    return fit_noise(
        errors,
        name,
        labels,
        loc=loc,
        intervals=intervals,
        n_bootstrap=n_bootstrap,
        confidence=confidence,
        rng=rng,
    )
