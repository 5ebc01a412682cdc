r"""Any continuous :mod:`scipy.stats` distribution as a noise model.

:func:`from_scipy` wraps a frozen classic distribution (``norm(0, 2)``,
``t(4, scale=0.5)``) or a distribution of scipy's new infrastructure
(``stats.Normal(mu=0, sigma=2)``, ``stats.Mixture``) in a
:class:`ScipyNoise`, so that :func:`crlb.fisher_information` and
:func:`crlb.network_bounds` take it like a built-in model:

>>> from scipy import stats
>>> from crlb.information import fisher_information
>>> round(fisher_information(from_scipy(stats.logistic(scale=2.0))), 12)   # 1 / (3 s^2)
0.083333333333

The score
---------
scipy has no derivative of ``logpdf``, so the score is a finite difference:
the 5-point central difference of ``logpdf`` with step
:math:`h = 2 \cdot 10^{-3}\, s` (:math:`s` = interquartile range / 1.349, the
sigma of a Gaussian), Richardson-checked against :math:`h/2` and halved (up to
8 times) where the two disagree by more than :math:`10^{-10}` of
:math:`|score| + 1/s`, and never reaching across an end of the support (the
score is reported as 0 where ``logpdf`` underflows below -700, as scipy's
does in the far tails of some distributions: the density is 0 to double
precision there). Where
``logpdf`` is smooth on the scale :math:`h` this is accurate to about
:math:`10^{-11}` relative (truncation :math:`O(h^4)` and rounding
:math:`\epsilon\, |\ln p| / h` balance near this :math:`h`); :math:`g` then
agrees with closed forms to 1e-10 (normal) and 1e-9 (ex-Gaussian, Student t,
logistic) in the tests.

Quadrature and regularity
-------------------------
``quadrature_points`` gives the breakpoints of the same composite
Gauss-Legendre quadrature :mod:`crlb.information` applies to every model: steps
of :math:`s/4` within :math:`8 s` of the median, geometric steps (ratio 1.25)
out to :math:`10^8 s`, quantiles from :math:`10^{-13}` to :math:`1 - 10^{-13}`
(so skewed and multimodal shapes get panels where their mass is), and steps
graded toward a finite end of the support. ``regularity()`` refuses (with the
reason) a density that

* jumps at a finite end of its support (``uniform``, ``expon``: the density
  there does not go to 0), or is unbounded there;
* vanishes at an end like :math:`|n - a|^k` with :math:`k \le 1` (``gamma``
  with shape :math:`\le 2`): its Fisher information is infinite; for
  :math:`1 < k < 2` the integrand is singular at the end, and the density is
  refused when the part the quadrature cannot reach exceeds :math:`10^{-10} g`;
* gives a Fisher-information integral that is not finite or changes by more
  than :math:`10^{-8}` relative when every panel is split in two (a kink or a
  jump inside the support, as ``laplace`` has at its centre).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crlb._lib.typing import SeedLike, ShapeLike
from crlb.errors import InvalidParameterError

from ._base import NoiseModel, as_array, finish

__all__ = ["ScipyNoise", "from_scipy"]

_REL_STEP = 2e-3  # finite-difference step, in units of the scale s
_FD_TOL = 1e-10
_FD_HALVINGS = 8
_CORE = np.arange(-8.0, 8.0 + 1e-9, 0.25)
_FINE = np.arange(-8.0, 8.0 + 1e-9, 0.005)  # where the cdf is tabulated for the quantiles
_TAIL = 8.0 * 1.25 ** np.arange(1, 75)  # out to 1.2e8 s
_QUANTILE_LOGITS = np.arange(-30.0, 30.0 + 1e-9, 0.5)  # p from 1e-13 to 1 - 1e-13
_QUANTILE_EVEN = np.linspace(0.0025, 0.9975, 400)  # a panel per 0.25% of the mass
_END_GRADING = 10.0 ** -np.arange(0.0, 15.0, 0.5)  # distances from a finite end, in s
_END_ULPS = 1e6  # ... but at least this many units in the last place of the end
_UNDERFLOW = -700.0  # below this log-density the score does not matter (p < 1e-304)
_ADAPT_TOL = 1e-12  # a panel is resolved when halving it changes g by less than this, relative
_ADAPT_LEVELS = 12
_REMAINDER_TOL = 1e-8
_GL_X, _GL_W = np.polynomial.legendre.leggauss(20)  # the order crlb.information uses


def _stats() -> Any:
    from scipy import stats

    return stats


def _kind(dist: Any) -> str:
    """``"classic"`` (a frozen rv_continuous) or ``"new"`` (scipy's new infrastructure)."""
    stats = _stats()
    if isinstance(dist, stats.rv_continuous):
        raise InvalidParameterError(
            f"from_scipy needs a frozen distribution, got the family {dist.name!r}: "
            f"call it with its parameters first, e.g. scipy.stats.{dist.name}(loc=0, scale=1)",
            param="dist",
        )
    inner = getattr(dist, "dist", None)
    if isinstance(inner, stats.rv_continuous) and hasattr(dist, "logpdf"):
        return "classic"
    # scipy's new infrastructure exports its distributions, not their base class
    bases = {c.__name__ for c in type(dist).__mro__}
    if "ContinuousDistribution" in bases or isinstance(dist, getattr(stats, "Mixture", ())):
        return "new"
    raise InvalidParameterError(
        f"from_scipy needs a continuous scipy.stats distribution (frozen, e.g. "
        f"scipy.stats.norm(0, 1), or scipy.stats.Normal()), got {dist!r}",
        param="dist",
    )


def _describe(dist: Any) -> str:
    if getattr(dist, "dist", None) is not None and hasattr(dist.dist, "name"):
        args = [repr(a) for a in dist.args] + [f"{k}={v!r}" for k, v in dist.kwds.items()]
        return f"{dist.dist.name}({', '.join(args)})"
    return repr(dist)


@dataclass(frozen=True)
class ScipyNoise(NoiseModel):
    """A continuous :mod:`scipy.stats` distribution as a noise model (see :func:`from_scipy`).

    Parameters
    ----------
    dist : scipy.stats distribution
        Frozen classic (``scipy.stats.t(4)``) or of the new infrastructure
        (``scipy.stats.Normal()``), in measurement units.

    Raises
    ------
    InvalidParameterError
        Not a continuous scipy distribution, or one without a finite positive
        interquartile range.

    Notes
    -----
    Equal (and hashing equal) only to a model of the same distribution object.
    See the module docstring for the score, the quadrature and the regularity
    checks.

    Examples
    --------
    >>> from scipy import stats
    >>> p = ScipyNoise(stats.t(5, scale=2.0))
    >>> p, p.support
    (ScipyNoise(t(5, scale=2.0)), (-inf, inf))
    >>> float(p.score(0.0)), p.regularity() is None
    (0.0, True)
    """

    dist: Any
    _kind: str = field(init=False, repr=False, compare=False)
    _center: float = field(init=False, repr=False, compare=False)
    _scale: float = field(init=False, repr=False, compare=False)
    _lower: float = field(init=False, repr=False, compare=False)
    _upper: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        kind = _kind(self.dist)
        set_ = object.__setattr__
        set_(self, "_kind", kind)
        lower, upper = (float(np.asarray(e)) for e in self.dist.support())
        set_(self, "_lower", lower)
        set_(self, "_upper", upper)
        q25, q50, q75 = (float(v) for v in self._ppf(np.array([0.25, 0.5, 0.75])))
        scale = (q75 - q25) / 1.3489795003921634
        if not (math.isfinite(scale) and scale > 0.0 and math.isfinite(q50)):
            raise InvalidParameterError(
                f"{_describe(self.dist)} has no finite positive interquartile range "
                f"(quartiles {q25!r}, {q75!r})",
                param="dist",
            )
        set_(self, "_center", q50)
        set_(self, "_scale", scale)

    def __repr__(self) -> str:
        return f"ScipyNoise({_describe(self.dist)})"

    def _ppf(self, p: NDArray[np.float64]) -> NDArray[np.float64]:
        f = self.dist.ppf if self._kind == "classic" else self.dist.icdf
        with np.errstate(all="ignore"):  # scipy's internals, e.g. overflow far in a tail
            return np.asarray(f(p), dtype=float)

    def _logpdf(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        with np.errstate(all="ignore"):  # scipy's internals: exp(-x) of gumbel_r overflows, ...
            return np.asarray(self.dist.logpdf(x), dtype=float)

    def logpdf(self, n: ArrayLike) -> NDArray[np.float64]:
        return finish(self._logpdf(as_array(n)))

    def score(self, n: ArrayLike) -> NDArray[np.float64]:
        x = as_array(n)
        flat = x.ravel()
        out = np.full(flat.shape, np.nan)
        inside = (flat > self._lower) & (flat < self._upper)
        if np.any(inside):
            out[inside] = self._score_inside(flat[inside])
        return finish(out.reshape(x.shape))

    def _score_inside(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """5-point central differences of logpdf, halving the step where Richardson disagrees.

        ``D(h) = (8 (f(x+h) - f(x-h)) - (f(x+2h) - f(x-2h))) / 12h``; ``D(h/2)``
        reuses ``f(x +- h)``, so each halving costs two evaluations. The step is
        rounded to what ``x + h`` represents, so the stencil is exact even
        where ``|x|`` is large next to ``h``.
        """
        f = self._logpdf
        room = np.minimum(x - self._lower, self._upper - x)  # distance to the nearer end
        # far out a tail logpdf varies on the scale of the distance to the centre
        local = np.maximum(self._scale, 0.1 * np.abs(x - self._center))
        h = np.minimum(_REL_STEP * local, room / 4.0)
        h = (x + h) - x
        out = np.empty_like(x)
        with np.errstate(all="ignore"):  # -inf - -inf where logpdf underflows; handled below
            fp2, fm2, fp1, fm1 = f(x + 2 * h), f(x - 2 * h), f(x + h), f(x - h)
            coarse = (8.0 * (fp1 - fm1) - (fp2 - fm2)) / (12.0 * h)
            todo = np.arange(x.size)
            for level in range(_FD_HALVINGS + 1):
                h, fp2, fm2 = h / 2, fp1, fm1
                fp1, fm1 = f(x[todo] + h), f(x[todo] - h)
                fine = (8.0 * (fp1 - fm1) - (fp2 - fm2)) / (12.0 * h)
                out[todo] = fine + (fine - coarse) / 15.0
                err = np.abs(fine - coarse) / 15.0
                bad = ~(err <= _FD_TOL * (np.abs(fine) + 1.0 / self._scale))
                if level == _FD_HALVINGS or not np.any(bad):
                    break
                todo, h, fp1, fm1, coarse = todo[bad], h[bad], fp1[bad], fm1[bad], fine[bad]
        lost = ~np.isfinite(out)
        if np.any(lost):  # logpdf underflows to -inf: p = 0 to double precision there
            out[lost] = np.where(f(x[lost]) < _UNDERFLOW, 0.0, np.nan)
        return out

    def sample(self, size: ShapeLike, *, rng: SeedLike = None) -> NDArray[np.float64]:
        gen = np.random.default_rng(rng)
        if self._kind == "classic":
            return np.asarray(self.dist.rvs(size=size, random_state=gen), dtype=float)
        return np.asarray(self.dist.sample(shape=size, rng=gen), dtype=float)

    @property
    def mean(self) -> float:
        return float(self.dist.mean())

    @property
    def var(self) -> float:
        v = self.dist.var() if self._kind == "classic" else self.dist.variance()
        return float(v)

    @property
    def support(self) -> tuple[float, float]:
        return (self._lower, self._upper)

    def _quantiles(self) -> NDArray[np.float64]:
        """Approximate quantiles at :data:`_QUANTILE_LOGITS` and :data:`_QUANTILE_EVEN`.

        Interpolated in the cdf (the sf for the upper half) on a fine grid:
        many scipy distributions invert the cdf numerically in ``ppf``, which
        would cost more than the whole quadrature, and breakpoints need no
        precision.
        """
        grid = self._center + self._scale * np.concatenate([_FINE, _TAIL, -_TAIL])
        grid = np.unique(np.clip(grid, self._lower, self._upper))
        with np.errstate(all="ignore"):
            if self._kind == "classic":
                lower, upper = self.dist.cdf(grid), self.dist.sf(grid)
            else:
                lower, upper = self.dist.cdf(grid), self.dist.ccdf(grid)
        lower = np.maximum.accumulate(np.nan_to_num(np.asarray(lower, dtype=float)))
        upper = np.maximum.accumulate(np.nan_to_num(np.asarray(upper, dtype=float))[::-1])
        probs = np.concatenate([1.0 / (1.0 + np.exp(-_QUANTILE_LOGITS)), _QUANTILE_EVEN])
        left = probs[probs <= 0.5]
        right = 1.0 - probs[probs > 0.5]
        inside = (left > lower[0]) & (left < lower[-1])
        q_left = np.interp(left[inside], lower, grid)
        inside_r = (right > upper[0]) & (right < upper[-1])
        q_right = np.interp(right[inside_r], upper, grid[::-1])
        return np.concatenate([q_left, q_right])

    def _initial_points(self) -> NDArray[np.float64]:
        c, s = self._center, self._scale
        offsets = np.concatenate([_CORE, _TAIL, -_TAIL])
        pts = [c + s * offsets, self._quantiles()]
        for end, side in ((self._lower, 1.0), (self._upper, -1.0)):
            if math.isfinite(end):
                d = s * _END_GRADING
                d = d[d >= _END_ULPS * np.spacing(abs(end))]
                pts.append(end + side * np.concatenate([[0.0], d]))
        p = np.concatenate(pts)
        return np.unique(p[(p >= self._lower) & (p <= self._upper)])

    @functools.cached_property
    def _adapted(self) -> tuple[NDArray[np.float64], bool]:
        """Breakpoints split until each panel's integral of p s^2 is resolved; whether it was."""
        return _adapt(self, self._initial_points())

    def quadrature_points(self) -> NDArray[np.float64]:
        return self._adapted[0]

    def regularity(self) -> str | None:
        return _regularity(self)

    def standardized(self) -> tuple[NoiseModel, int]:
        """The distribution of ``(n - median) / 2**e``, ``2**e`` near its scale (exact).

        A frozen classic distribution gets its ``loc`` and ``scale`` changed, one
        of the new infrastructure is shifted and scaled (``(dist - c) * 2**-e``).
        """
        e = math.frexp(self._scale)[1]
        factor = math.ldexp(1.0, -e)
        if self._kind == "classic":
            family = self.dist.dist
            shapes, loc, scale = family._parse_args(*self.dist.args, **self.dist.kwds)
            unit = family(*shapes, loc=(loc - self._center) * factor, scale=scale * factor)
        else:
            try:
                unit = _shift_scale(self.dist, self._center, factor)
            except (TypeError, AttributeError):  # a distribution without arithmetic: as it is
                return self, 0
        return ScipyNoise(unit), e

    def to_scipy(self) -> Any:
        return self.dist


# ---------------------------------------------------------------------------
# Regularity
# ---------------------------------------------------------------------------


def _end_exponent(model: ScipyNoise, end: float, side: float) -> tuple[float, float]:
    """``(k, log p)`` with p ~ |n - end|^k near a finite end (k = inf if faster than any power)."""
    s = model._scale
    x1, x2 = end + side * 1e-6 * s, end + side * 1e-8 * s
    d1, d2 = abs(x1 - end), abs(x2 - end)
    lp1, lp2 = (float(model.logpdf(v)) for v in (x1, x2))
    if lp1 == -math.inf and lp2 == -math.inf:
        return math.inf, -math.inf
    return (lp1 - lp2) / math.log(d1 / d2), lp2


def _end_reason(model: ScipyNoise, end: float, side: float) -> str | None:
    k, logp = _end_exponent(model, end, side)
    at = f"n={end:g}"
    if not math.isfinite(logp) and k == math.inf:
        return None
    if k < -0.01:
        return (
            f"density is unbounded at the end {at} of its support (p ~ |n - {end:g}|^{k:.3g}), "
            "so its Fisher information is not finite"
        )
    if k < 0.01:
        return (
            f"density is not differentiable at {at}: it jumps from 0 to p={math.exp(logp):.6g} "
            "at that end of its support, so its Fisher information is not finite"
        )
    if k <= 1.01:
        return (
            f"density vanishes like |n - {end:g}|^{k:.3g} at the end {at} of its support; with an "
            "exponent <= 1 the integral of p'^2/p diverges there: infinite Fisher information"
        )
    return None


def _panels(model: ScipyNoise, edges: NDArray[np.float64]) -> NDArray[np.float64]:
    """The 20-point Gauss-Legendre integral of p s^2 on each panel between ``edges``."""
    mid, half = 0.5 * (edges[1:] + edges[:-1]), 0.5 * (edges[1:] - edges[:-1])
    nodes = mid[:, None] + half[:, None] * _GL_X
    logp = np.asarray(model.logpdf(nodes.ravel()))
    s = np.asarray(model.score(nodes.ravel()))
    with np.errstate(divide="ignore"):
        integrand = np.exp(logp + 2.0 * np.log(np.abs(s))).reshape(nodes.shape)
    return half * (integrand @ _GL_W)


def _adapt(model: ScipyNoise, edges: NDArray[np.float64]) -> tuple[NDArray[np.float64], bool]:
    """Split the panels whose integral changes when halved, up to :data:`_ADAPT_LEVELS` times.

    A panel is resolved when its integral and the sum over its two halves
    differ by at most :data:`_ADAPT_TOL` of the total.
    """
    whole = _panels(model, edges)
    for _ in range(_ADAPT_LEVELS):
        mid = 0.5 * (edges[1:] + edges[:-1])
        halves = _panels(model, np.sort(np.concatenate([edges, mid])))
        split = halves[0::2] + halves[1::2]
        total = float(np.sum(split))
        with np.errstate(invalid="ignore"):
            bad = ~(np.abs(split - whole) <= _ADAPT_TOL * abs(total))
        if not np.any(bad) or not math.isfinite(total):
            return edges, math.isfinite(total)
        pairs = halves.reshape(-1, 2)  # a split panel keeps both halves, in order
        keep = np.column_stack([np.ones_like(bad), bad]).ravel()
        whole = np.column_stack([np.where(bad, pairs[:, 0], whole), pairs[:, 1]]).ravel()[keep]
        edges = np.sort(np.concatenate([edges, mid[bad]]))
    return edges, False


def _end_remainder(model: ScipyNoise, end: float, side: float, edges: NDArray) -> float:
    """The part of the integral between a finite end and the nearest breakpoint (power law)."""
    k, _ = _end_exponent(model, end, side)
    if k == math.inf:
        return 0.0
    inner = edges[1] if side > 0 else edges[-2]
    delta = abs(inner - end)
    p = float(np.asarray(model.pdf(inner)))
    return p * k * k / ((k - 1.0) * delta)


def _shift_scale(dist: Any, center: float, factor: float) -> Any:
    """``(dist - center) * factor`` of the new infrastructure (a Mixture part by part)."""
    stats = _stats()
    if isinstance(dist, getattr(stats, "Mixture", ())):
        parts = [_shift_scale(c, center, factor) for c in dist.components]
        return stats.Mixture(parts, weights=dist.weights)
    return (dist - center) * factor


@functools.lru_cache(maxsize=256)
def _regularity(model: ScipyNoise) -> str | None:
    for end, side in ((model._lower, 1.0), (model._upper, -1.0)):
        if math.isfinite(end):
            reason = _end_reason(model, end, side)
            if reason is not None:
                return reason
    # the integral in units of the density's scale (the ends above: where the user put them)
    unit = model.standardized()[0]
    edges, resolved = unit._adapted
    g = float(np.sum(_panels(unit, edges)))
    if not (math.isfinite(g) and g > 0.0):
        return f"the Fisher information integral of p'^2/p is not finite (quadrature: {g!r})"
    for end, unit_end, side in (
        (model._lower, unit._lower, 1.0),
        (model._upper, unit._upper, -1.0),
    ):
        if math.isfinite(end) and _end_remainder(unit, unit_end, side, edges) > _REMAINDER_TOL * g:
            k, _ = _end_exponent(unit, unit_end, side)
            return (
                f"density vanishes like |n - {end:g}|^{k:.3g} at the end n={end:g} of its support: "
                "the integrand p'^2/p is singular there and its integral converges too slowly "
                f"for the quadrature to reach {_REMAINDER_TOL:g}"
            )
    if not resolved:
        return (
            f"the Fisher information integral does not converge when the quadrature panels "
            f"are split {_ADAPT_LEVELS} times: the density is not smooth inside its support "
            "(a kink or a jump), or its Fisher information is infinite"
        )
    return None


def from_scipy(dist: Any) -> ScipyNoise:
    """A continuous :mod:`scipy.stats` distribution as a crlb noise model.

    Parameters
    ----------
    dist : scipy.stats distribution
        A frozen classic continuous distribution (``scipy.stats.t(4, scale=0.5)``)
        or one of scipy's new infrastructure (``scipy.stats.Normal(sigma=2)``,
        ``scipy.stats.Mixture``), in measurement units (m for ranges).

    Returns
    -------
    ScipyNoise
        A :class:`~crlb.noise.NoiseModel`: :func:`crlb.fisher_information`
        integrates its score (a controlled finite difference of ``logpdf``) by
        the same quadrature as the built-in models, after the regularity checks
        of the module docstring.

    Raises
    ------
    InvalidParameterError
        Not a continuous scipy distribution (a discrete one, an unfrozen
        family such as ``scipy.stats.norm`` itself), or no finite positive
        interquartile range.

    Examples
    --------
    >>> from scipy import stats
    >>> from crlb.information import fisher_information
    >>> fisher_information(from_scipy(stats.norm(0.0, 2.0)))  # 1 / sigma^2
    0.25...
    >>> fisher_information(from_scipy(stats.uniform(0.0, 1.0)))
    Traceback (most recent call last):
    ...
    crlb.errors.IrregularDensityError: noise ScipyNoise(uniform(0.0, 1.0)) violates ...
    """
    return ScipyNoise(dist)
