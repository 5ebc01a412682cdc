r"""Parametric families of ranging noise that :func:`crlb.noise.fit_noise` fits.

A family is the LOS/NLOS mixture
:math:`p(n) = \alpha\, p_L(n) + (1 - \alpha)\, p_N(n)` with a Gaussian LOS
part :math:`p_L = \mathcal N(loc, \sigma^2)` and one of two NLOS parts, or
one of its one-component ends:

===================  ==========================================  =====================
family               model                                       free parameters
===================  ==========================================  =====================
``gaussian``         :math:`\mathcal N(loc, \sigma^2)`            loc, sigma
``exgaussian``       ex-Gaussian(loc, sigma, tau) (all NLOS)      loc, sigma, tau
``los_nlos``         the paper's mixture, NLOS ex-Gaussian        alpha, loc, sigma, tau
                     with the LOS ``loc`` and ``sigma``
``los_nlos_2sigma``  the same, NLOS Gaussian part with its own    alpha, loc, sigma,
                     ``nlos_sigma``                               nlos_sigma, tau
``gaussian_mixture`` NLOS :math:`\mathcal N(nlos\_loc,             alpha, loc, sigma,
                     nlos\_sigma^2)`                              nlos_loc, nlos_sigma
===================  ==========================================  =====================

``loc`` is dropped from the free parameters when it is fixed (the paper's
:math:`\mathcal N(0, \sigma^2)` is ``loc=0.0``). A :class:`Family` evaluates
the per-sample log-likelihood and its analytic gradient in unconstrained
coordinates (logit :math:`\alpha`, log of the scales), does one EM step, and
builds the fitted :class:`~crlb.noise.NoiseModel`; :mod:`crlb.noise._fit` runs
the fit.

EM treats the class of each sample and, for an ex-Gaussian NLOS sample, its
exponential excess delay :math:`d \ge 0` as missing data. Given the sample,
:math:`d` is a normal of mean :math:`x - loc - \sigma_N^2/\tau` and variance
:math:`\sigma_N^2` truncated to :math:`d \ge 0`, whose moments are closed form,
so every M-step is closed form (for ``los_nlos_2sigma`` a conditional
maximization, ECM, updating ``loc`` at the old scales).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from crlb._lib.special import erfcx, expit, log_ndtr, logit
from crlb.errors import InvalidParameterError

from ._base import NoiseModel
from ._models import ExGaussian, Gaussian, los_nlos

__all__ = ["FAMILIES", "Family", "family"]

_LOG_SQRT_2PI = 0.5 * math.log(2.0 * math.pi)
_SQRT2 = math.sqrt(2.0)
_SQRT_2_OVER_PI = math.sqrt(2.0 / math.pi)

#: The families :func:`crlb.noise.fit_noise` fits: name -> description.
FAMILIES: Mapping[str, str] = {
    "gaussian": "Gaussian N(loc, sigma^2)",
    "exgaussian": "ex-Gaussian (every reading NLOS)",
    "los_nlos": "LOS Gaussian + NLOS ex-Gaussian, shared sigma (the paper's model)",
    "los_nlos_2sigma": "LOS Gaussian + NLOS ex-Gaussian with its own sigma",
    "gaussian_mixture": "LOS Gaussian + NLOS Gaussian with its own loc and sigma",
}

# How each natural parameter maps to an unconstrained coordinate.
_LOGIT, _LOG, _IDENTITY = "logit", "log", "identity"
_TRANSFORM = {
    "alpha": _LOGIT,
    "loc": _IDENTITY,
    "sigma": _LOG,
    "nlos_loc": _IDENTITY,
    "nlos_sigma": _LOG,
    "tau": _LOG,
}


def inverse_mills(u: NDArray[np.float64]) -> NDArray[np.float64]:
    """:math:`\\varphi(u)/\\Phi(u)`, stable for every ``u`` (as in ExGaussian.score)."""
    out = np.empty_like(u)
    left = u < 0.0
    with np.errstate(divide="ignore"):  # u = -inf: ratio +inf, the limit
        out[left] = _SQRT_2_OVER_PI / erfcx(-u[left] / _SQRT2)
    ur = u[~left]
    out[~left] = np.exp(-0.5 * ur * ur - _LOG_SQRT_2PI - log_ndtr(ur))
    return out


def _gauss_logpdf(x: NDArray[np.float64], loc: float, sigma: float) -> NDArray[np.float64]:
    z = (x - loc) / sigma
    return -0.5 * z * z - math.log(sigma) - _LOG_SQRT_2PI


def _gauss_grad(x: NDArray[np.float64], loc: float, sigma: float) -> tuple[NDArray, NDArray]:
    """Per-sample d/dloc and d/dsigma of the Gaussian log-density."""
    z = (x - loc) / sigma
    return z / sigma, (z * z - 1.0) / sigma


def _exg_grad(
    x: NDArray[np.float64], loc: float, sigma: float, tau: float
) -> tuple[NDArray, NDArray, NDArray]:
    """Per-sample d/dloc, d/dsigma, d/dtau of the ex-Gaussian log-density.

    With :math:`y = x - loc`, :math:`u = y/\\sigma - \\sigma/\\tau` and
    :math:`\\ln p = -\\ln\\tau + \\sigma^2/(2\\tau^2) - y/\\tau + \\ln\\Phi(u)`.
    """
    y = x - loc
    m = inverse_mills(y / sigma - sigma / tau)
    d_loc = 1.0 / tau - m / sigma
    d_sigma = sigma / tau**2 - m * (y / sigma**2 + 1.0 / tau)
    d_tau = -1.0 / tau - sigma**2 / tau**3 + y / tau**2 + m * sigma / tau**2
    return d_loc, d_sigma, d_tau


def _delay_moments(
    x: NDArray[np.float64], loc: float, sigma: float, tau: float
) -> tuple[NDArray, NDArray]:
    """E[d] and Var[d] of the excess delay of an ex-Gaussian reading ``x``.

    :math:`d \\mid x` is :math:`\\mathcal N(\\sigma b, \\sigma^2)` truncated to
    :math:`d \\ge 0`, with :math:`b = (x - loc)/\\sigma - \\sigma/\\tau`:
    :math:`E d = \\sigma (b + \\lambda)`, :math:`Var\\, d = \\sigma^2
    (1 - \\lambda (\\lambda + b))`, :math:`\\lambda = \\varphi(b)/\\Phi(b)`.
    """
    b = (x - loc) / sigma - sigma / tau
    lam = inverse_mills(b)
    mean = np.maximum(sigma * (b + lam), 0.0)
    var = sigma**2 * np.clip(1.0 - lam * (lam + b), 0.0, 1.0)
    return mean, var


@dataclass(frozen=True)
class Family:
    """One family of :data:`FAMILIES`, with ``loc`` fixed or free.

    Parameters
    ----------
    name : str
        A key of :data:`FAMILIES`.
    loc : float or None
        The fixed LOS location [m], or None to fit it.
    unit_exponent : int, default 0
        The data's unit is ``2**unit_exponent`` m (for messages only).
    """

    name: str
    loc: float | None = None
    #: The data are in units of 2**unit_exponent m (:func:`crlb.noise._fit.fit_noise`
    #: rescales them by a power of two): how values are shown in messages, in m.
    unit_exponent: int = 0

    def in_meters(self, name: str, value: float) -> float:
        """``value`` of the parameter ``name`` in m (alpha as it is)."""
        if name == "alpha" or not self.unit_exponent:
            return value
        with np.errstate(over="ignore", under="ignore"):  # inf or 0 beyond the float range
            return float(np.ldexp(value, self.unit_exponent))

    # -- structure ---------------------------------------------------------

    @property
    def has_los(self) -> bool:
        return self.name != "exgaussian"

    @property
    def has_nlos(self) -> bool:
        return self.name != "gaussian"

    @property
    def mixture(self) -> bool:
        return self.has_los and self.has_nlos

    @property
    def nlos_kind(self) -> str | None:
        if not self.has_nlos:
            return None
        return "gaussian" if self.name == "gaussian_mixture" else "exgaussian"

    @property
    def names(self) -> tuple[str, ...]:
        """The free parameters, in the order of every parameter vector."""
        out = {
            "gaussian": ("loc", "sigma"),
            "exgaussian": ("loc", "sigma", "tau"),
            "los_nlos": ("alpha", "loc", "sigma", "tau"),
            "los_nlos_2sigma": ("alpha", "loc", "sigma", "nlos_sigma", "tau"),
            "gaussian_mixture": ("alpha", "loc", "sigma", "nlos_loc", "nlos_sigma"),
        }[self.name]
        return tuple(n for n in out if not (n == "loc" and self.loc is not None))

    @property
    def fixed(self) -> dict[str, float]:
        """Parameters held fixed: ``loc`` when given, ``alpha`` of a one-component family."""
        out = {} if self.loc is None else {"loc": self.loc}
        if not self.mixture:
            out["alpha"] = 1.0 if self.has_los else 0.0
        return out

    def full(self, theta: NDArray[np.float64]) -> dict[str, float]:
        """Every parameter by name (free from ``theta``, fixed and tied ones filled in)."""
        p = dict(zip(self.names, map(float, theta)))
        p.update(self.fixed)
        if self.name in ("exgaussian", "los_nlos"):
            p["nlos_sigma"] = p["sigma"]
        if self.nlos_kind == "exgaussian":
            p["nlos_loc"] = p["loc"]
        return p

    def vector(self, p: Mapping[str, float]) -> NDArray[np.float64]:
        """The free parameter vector of the named parameters ``p``."""
        return np.array([p[n] for n in self.names], dtype=float)

    # -- coordinates -------------------------------------------------------

    def to_eta(self, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """Unconstrained coordinates: logit alpha, log of the scales, locations as they are."""
        out = np.array(theta, dtype=float)
        for i, n in enumerate(self.names):
            if _TRANSFORM[n] == _LOGIT:
                out[i] = logit(theta[i])
            elif _TRANSFORM[n] == _LOG:
                out[i] = math.log(theta[i])
        return out

    def from_eta(self, eta: NDArray[np.float64]) -> NDArray[np.float64]:
        out = np.array(eta, dtype=float)
        for i, n in enumerate(self.names):
            if _TRANSFORM[n] == _LOGIT:
                out[i] = expit(eta[i])
            elif _TRANSFORM[n] == _LOG:
                out[i] = math.exp(eta[i])
        return out

    def jacobian(self, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """Diagonal of d theta / d eta."""
        out = np.ones(len(theta))
        for i, n in enumerate(self.names):
            if _TRANSFORM[n] == _LOGIT:
                out[i] = theta[i] * (1.0 - theta[i])
            elif _TRANSFORM[n] == _LOG:
                out[i] = theta[i]
        return out

    def steps(self, theta: NDArray[np.float64], rel: float) -> NDArray[np.float64]:
        """Finite-difference steps in eta: ``rel`` for logit/log, ``rel * sigma`` for a location."""
        p = self.full(theta)
        scale = {"loc": p["sigma"], "nlos_loc": p.get("nlos_sigma", p["sigma"])}
        return np.array([rel * scale.get(n, 1.0) for n in self.names])

    # -- likelihood --------------------------------------------------------

    def component_logpdf(
        self, x: NDArray[np.float64], p: Mapping[str, float]
    ) -> tuple[NDArray[np.float64] | None, NDArray[np.float64] | None]:
        """Per-sample ``(ln p_L, ln p_N)`` (None for an absent component)."""
        log_l = _gauss_logpdf(x, p["loc"], p["sigma"]) if self.has_los else None
        log_n = None
        if self.nlos_kind == "gaussian":
            log_n = _gauss_logpdf(x, p["nlos_loc"], p["nlos_sigma"])
        elif self.nlos_kind == "exgaussian":
            nlos = ExGaussian(p["nlos_sigma"], tau=p["tau"], loc=p["loc"])
            log_n = np.atleast_1d(nlos.logpdf(x))
        return log_l, log_n

    def responsibilities(
        self,
        x: NDArray[np.float64],
        p: Mapping[str, float],
        labels: NDArray[np.bool_] | None,
    ) -> tuple[NDArray[np.float64], float]:
        """``(r, loglik)``: r = P(LOS | x) (the labels when given) and the log-likelihood.

        With labels the log-likelihood is that of the pairs (error, label).
        """
        log_l, log_n = self.component_logpdf(x, p)
        if not self.mixture:
            logp = log_l if log_n is None else log_n
            r = np.ones_like(x) if self.has_los else np.zeros_like(x)
            return r, float(np.sum(logp))
        a = p["alpha"]
        term_l, term_n = math.log(a) + log_l, math.log1p(-a) + log_n
        if labels is not None:
            return labels.astype(float), float(np.sum(np.where(labels, term_l, term_n)))
        logp = np.logaddexp(term_l, term_n)
        return np.exp(term_l - logp), float(np.sum(logp))

    def loglik(
        self, eta: NDArray[np.float64], x: NDArray[np.float64], labels: NDArray[np.bool_] | None
    ) -> float:
        """The log-likelihood at eta; -inf where a weight reaches 0 or 1 or a scale 0 or inf."""
        theta = self.from_eta(eta)
        for name, value in zip(self.names, theta):
            edge = (0.0, 1.0) if name == "alpha" else (0.0, math.inf)
            if _TRANSFORM[name] != _IDENTITY and (value in edge or not math.isfinite(value)):
                return -math.inf
        # a trial point far out (a long Newton step) overflows: it is no maximum
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            ll = self.responsibilities(x, self.full(theta), labels)[1]
        return ll if math.isfinite(ll) else -math.inf

    def gradient(
        self, eta: NDArray[np.float64], x: NDArray[np.float64], labels: NDArray[np.bool_] | None
    ) -> NDArray[np.float64]:
        """Analytic gradient of the log-likelihood in eta.

        The derivative of a mixture log-density is the responsibility-weighted
        sum of its components' derivatives (with labels: the labelled
        component's); tied parameters add their contributions.
        """
        theta = self.from_eta(eta)
        p = self.full(theta)
        r, _ = self.responsibilities(x, p, labels)
        w = 1.0 - r
        d: dict[str, float] = dict.fromkeys(self.names, 0.0)
        if self.mixture:
            a = p["alpha"]
            d["alpha"] = float(np.sum(r) / a - np.sum(w) / (1.0 - a))
        if self.has_los:
            g_loc, g_sigma = _gauss_grad(x, p["loc"], p["sigma"])
            d["loc"] = d.get("loc", 0.0) + float(r @ g_loc)
            d["sigma"] = d.get("sigma", 0.0) + float(r @ g_sigma)
        if self.nlos_kind == "gaussian":
            g_loc, g_sigma = _gauss_grad(x, p["nlos_loc"], p["nlos_sigma"])
            d["nlos_loc"] = float(w @ g_loc)
            d["nlos_sigma"] = float(w @ g_sigma)
        elif self.nlos_kind == "exgaussian":
            g_loc, g_sigma, g_tau = _exg_grad(x, p["loc"], p["nlos_sigma"], p["tau"])
            d["loc"] = d.get("loc", 0.0) + float(w @ g_loc)
            key = "nlos_sigma" if "nlos_sigma" in self.names else "sigma"
            d[key] = d.get(key, 0.0) + float(w @ g_sigma)
            d["tau"] = float(w @ g_tau)
        grad = np.array([d[n] for n in self.names])
        return grad * self.jacobian(theta)

    # -- EM ----------------------------------------------------------------

    def em_step(
        self,
        x: NDArray[np.float64],
        p: Mapping[str, float],
        labels: NDArray[np.bool_] | None,
    ) -> tuple[dict[str, float], float]:
        """One EM (ECM) step from ``p``: ``(new parameters, log-likelihood at p)``."""
        r, ll = self.responsibilities(x, p, labels)
        w = 1.0 - r
        new = dict(p)
        if self.mixture:
            new["alpha"] = float(np.mean(r))
        if self.nlos_kind == "gaussian":
            self._gaussian_nlos_m_step(x, r, w, new)
        elif self.nlos_kind == "exgaussian":
            self._exgaussian_nlos_m_step(x, r, w, p, new)
        else:
            self._gaussian_m_step(x, new)
        return new, ll

    def _gaussian_m_step(self, x: NDArray[np.float64], new: dict[str, float]) -> None:
        if self.loc is None:
            new["loc"] = float(np.mean(x))
        new["sigma"] = math.sqrt(float(np.mean((x - new["loc"]) ** 2)))

    def _gaussian_nlos_m_step(
        self, x: NDArray[np.float64], r: NDArray, w: NDArray, new: dict[str, float]
    ) -> None:
        sr, sw = float(np.sum(r)), float(np.sum(w))
        if self.loc is None:
            new["loc"] = float(r @ x) / sr
        new["nlos_loc"] = float(w @ x) / sw
        new["sigma"] = math.sqrt(float(r @ (x - new["loc"]) ** 2) / sr)
        new["nlos_sigma"] = math.sqrt(float(w @ (x - new["nlos_loc"]) ** 2) / sw)

    def _exgaussian_nlos_m_step(
        self,
        x: NDArray[np.float64],
        r: NDArray,
        w: NDArray,
        p: Mapping[str, float],
        new: dict[str, float],
    ) -> None:
        sigma_l, sigma_n = p["sigma"], p["nlos_sigma"]
        ed, vd = _delay_moments(x, p["loc"], sigma_n, p["tau"])
        sw = float(np.sum(w))
        new["tau"] = float(w @ ed) / sw
        shared = "nlos_sigma" not in self.names
        if self.loc is None:
            # loc maximizes the expected complete log-likelihood at the old scales
            # (exact for a shared sigma, a conditional maximization otherwise).
            a_l, a_n = 1.0 / sigma_l**2, 1.0 / sigma_n**2
            num = a_l * float(r @ x) + a_n * float(w @ (x - ed))
            new["loc"] = num / (a_l * float(np.sum(r)) + a_n * sw)
        res_l = float(r @ (x - new["loc"]) ** 2)
        res_n = float(w @ ((x - new["loc"] - ed) ** 2 + vd))
        if shared:
            new["sigma"] = math.sqrt((res_l + res_n) / len(x))
            new["nlos_sigma"] = new["sigma"]
        else:
            if self.has_los:
                new["sigma"] = math.sqrt(res_l / float(np.sum(r)))
            new["nlos_sigma"] = math.sqrt(res_n / sw)

    # -- result ------------------------------------------------------------

    def model(self, theta: NDArray[np.float64]) -> NoiseModel:
        """The fitted model: a Gaussian, an ex-Gaussian or :func:`los_nlos` of the two parts."""
        p = self.full(theta)
        los = Gaussian(p["sigma"], loc=p["loc"]) if self.has_los else None
        nlos: NoiseModel | None = None
        if self.nlos_kind == "gaussian":
            nlos = Gaussian(p["nlos_sigma"], loc=p["nlos_loc"])
        elif self.nlos_kind == "exgaussian":
            nlos = ExGaussian(p["nlos_sigma"], tau=p["tau"], loc=p["loc"])
        if los is None:
            return nlos
        if nlos is None:
            return los
        return los_nlos(p["alpha"], los, nlos)

    def starts(self, x: NDArray[np.float64]) -> list[dict[str, float]]:
        """Starting points for EM: robust LOS scale from the left half, several LOS fractions.

        NLOS excess delays are positive, so the part of the data left of the
        median is mostly LOS-like; its spread gives ``sigma``, the excess of
        the mean over ``loc`` gives ``tau``.
        """
        med = float(np.median(x))
        spread = med - float(np.quantile(x, 0.158655))  # one sigma below the median
        sigma = spread if spread > 0.0 else max(float(np.std(x)), 1e-300)
        loc = med if self.loc is None else self.loc
        alphas = (0.25, 0.5, 0.75) if self.mixture else (1.0 if self.has_los else 0.0,)
        out = []
        for a in alphas:
            loc0 = loc if self.loc is not None or not self.has_nlos else med - 0.5 * sigma
            excess = max(float(np.mean(x)) - loc0, 0.5 * sigma) / max(1.0 - a, 0.25)
            p = {"alpha": a, "loc": loc0, "sigma": sigma, "nlos_sigma": sigma, "tau": excess}
            p["nlos_loc"] = loc0 + excess
            p["nlos_sigma"] = (
                math.sqrt(sigma**2 + excess**2) if self.name == "gaussian_mixture" else sigma
            )
            out.append(p)
        return out


def family(name: str, loc: float | None = None) -> Family:
    """The :class:`Family` called ``name`` (a key of :data:`FAMILIES`).

    Raises
    ------
    InvalidParameterError
        If ``name`` is not a family.
    """
    if name not in FAMILIES:
        raise InvalidParameterError(
            f"model must be one of {', '.join(map(repr, FAMILIES))}, got {name!r}", param="model"
        )
    return Family(name, loc)
