r"""The separation principle F = g(p) F_G (Theorem 1), derived with sympy.

:func:`derive_separation` starts from the log-likelihood of ``L`` measurements
:math:`\theta_l = f_l(\eta) + n_l` with a generic differentiable noise density
``p`` (a sympy ``Function``) and generic measurement functions ``f_l`` (sympy
``Function``\ s of the parameters, or a small network's own range, bearing and
RSS functions), differentiates it, forms the outer product of the score, and
takes the expectation with explicit rules rather than a blind ``simplify``:

* linearity: :math:`E[\sum_t c_t X_t] = \sum_t c_t E[X_t]` for deterministic
  :math:`c_t` (functions of :math:`\eta` only);
* independence: :math:`E[\prod_l h_l(n_l)] = \prod_l E[h_l(n_l)]`;
* :math:`E[s(n)] = \int_{LL}^{UL} \frac{p'}{p}\, p\, dn = p(UL) - p(LL) = 0`
  (derived by integration, with :math:`s = p'/p` the score of the density);
* :math:`E[s(n)^2] = \int p'^2/p\, dn =: g(p)`.

What is left is :math:`F = g \sum_l \nabla f_l \nabla f_l^T = g F_G`, and with
two link classes of densities :math:`p_1, p_2`,
:math:`F = g_1 F_G^1 + g_2 F_G^2`:

>>> d = derive_separation(n_links=2, n_params=1)
>>> d.result
g*F_G
>>> dict(d.steps)["E[s] = 0 and E[s^2] = g"]    # f_l,1 = df_l/d(eta_1)
Matrix([[f_1,1**2*g + f_2,1**2*g]])
>>> dict(d.checks)
{'score = -sum_l s(n_l) grad f_l': True, 'E[s] = p(UL) - p(LL)': True, 'F - g F_G = 0': True}

:func:`independent_expectation` is the rule engine (used for the angles of
the scaling laws too), and :func:`mixture_information_limit` gives
:math:`g` of the paper's LOS/NLOS mixtures at :math:`\alpha \in \{0, 1\}`
(closed forms where they exist).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass

import networkx as nx
import sympy as sp

from crlb._lib.validate import integer
from crlb.errors import InvalidParameterError
from crlb.symbolic import noise as symnoise

from .derive import Derivation, DerivationDraft, eq
from .geometry import geometry_matrix, link_functions, position_symbols

__all__ = [
    "E",
    "boundary_terms",
    "derive_separation",
    "expectation_steps",
    "independent_expectation",
    "mixture_information_limit",
    "nlos_gaussian_density",
    "regularity_steps",
    "score_mean_derivation",
]

E = sp.Function("E")
"""Unevaluated expectation, for display: ``E(s(n_1)*s(n_2))``."""

_N = sp.Symbol("n", real=True)
_LL, _UL = sp.symbols("LL UL", real=True)


def _split(term: sp.Expr, variables: Sequence[sp.Symbol]) -> tuple[sp.Expr, dict]:
    """A product term as (deterministic coefficient, {variable: its factors})."""
    coeff, groups = sp.Integer(1), {}
    for factor in sp.Mul.make_args(term):
        deps = [v for v in variables if factor.has(v)]
        if not deps:
            coeff *= factor
        elif len(deps) == 1:
            groups[deps[0]] = groups.get(deps[0], sp.Integer(1)) * factor
        else:
            raise InvalidParameterError(
                f"the factor {factor} depends on several independent variables "
                f"{deps}: expand it into products of one-variable factors first"
            )
    return coeff, groups


def independent_expectation(
    expr: sp.Expr,
    variables: Sequence[sp.Symbol],
    moment: Callable[[sp.Symbol, sp.Expr], sp.Expr],
) -> sp.Expr:
    """Expectation of ``expr`` over independent random ``variables``, by explicit rules.

    Parameters
    ----------
    expr : sympy expression
        A polynomial-like expression: after ``expand`` every term is a product
        of deterministic factors and factors of one variable each.
    variables : sequence of sympy.Symbol
        The independent random variables.
    moment : callable
        ``moment(v, h)`` returns :math:`E[h(v)]` for a product ``h`` of
        factors of the single variable ``v``.

    Returns
    -------
    sympy expression
        :math:`\\sum_t c_t \\prod_v E[h_{t,v}(v)]`: linearity, then independence,
        then ``moment``.

    Raises
    ------
    InvalidParameterError
        A factor depends on two of the variables (the rules do not apply).

    Examples
    --------
    >>> a, b, c = sp.symbols("a b c")
    >>> x, y = sp.symbols("x y")
    >>> table = {x: 0, x**2: 1, y: 0, y**2: 1}
    >>> independent_expectation((a * x + b * y) ** 2 + c, [x, y], lambda v, h: table[h])
    a**2 + b**2 + c
    """
    total = sp.Integer(0)
    for term in sp.Add.make_args(sp.expand(expr)):
        coeff, groups = _split(term, variables)
        value = coeff
        for v, h in groups.items():
            value *= moment(v, h)
        total += value
    return total


def expectation_steps(expr: sp.Expr, variables: Sequence[sp.Symbol]) -> tuple[sp.Expr, sp.Expr]:
    """The two intermediate forms of :func:`independent_expectation`, for display.

    Returns
    -------
    (linear, factored)
        ``sum_t c_t E(prod_v h_tv)`` (linearity) and
        ``sum_t c_t prod_v E(h_tv)`` (independence), with ``E`` unevaluated.

    Examples
    --------
    >>> x, y, a = sp.symbols("x y a")
    >>> expectation_steps(a * x * y, [x, y])
    (a*E(x*y), a*E(x)*E(y))
    """
    linear, factored = sp.Integer(0), sp.Integer(0)
    for term in sp.Add.make_args(sp.expand(expr)):
        coeff, groups = _split(term, variables)
        if not groups:
            linear += coeff
            factored += coeff
            continue
        linear += coeff * E(sp.Mul(*groups.values()))
        factored += coeff * sp.Mul(*(E(h) for h in groups.values()))
    return linear, factored


@functools.cache
def score_mean_derivation(p: sp.FunctionClass | None = None) -> list[tuple[str, sp.Expr]]:
    """Steps showing :math:`E[p'/p] = p(UL) - p(LL)`, which is 0 under Theorem 1's assumption.

    Examples
    --------
    >>> score_mean_derivation()[-2][1]
    Eq(Integral(Derivative(p(n), n), (n, LL, UL)), -p(LL) + p(UL))
    """
    p = sp.Function("p") if p is None else p
    dp = sp.Derivative(p(_N), _N)
    weighted = sp.Integral(sp.Mul(dp / p(_N), p(_N), evaluate=False), (_N, _LL, _UL))
    simplified = sp.Integral(dp, (_N, _LL, _UL))
    value = sp.integrate(dp, (_N, _LL, _UL))
    return [
        ("E[s(n)] with s = p'/p, over the support [LL, UL]", eq(E(dp / p(_N)), weighted)),
        ("the density cancels", eq(weighted, simplified)),
        ("fundamental theorem of calculus", eq(simplified, value)),
        (
            "assumption of Theorem 1: p(UL) = p(LL), so E[s(n)] = 0",
            eq(value, value.subs(p(_UL), p(_LL))),
        ),
    ]


def boundary_terms(h: sp.FunctionClass | None = None) -> sp.Expr:
    r"""Boundary terms of :math:`\partial_\eta E_\eta[h(\theta)]`, :math:`\theta = f(\eta) + n`.

    Leibniz's rule on :math:`\int_{LL+f}^{UL+f} h(\theta) p(\theta - f(\eta))\,d\theta`
    gives :math:`E[h\, \partial_\eta \ln p]` plus
    :math:`f'(\eta)\,(h(UL+f) p(UL) - h(LL+f) p(LL))`. The Cramer-Rao argument
    needs them to vanish for ``h`` = any unbiased estimator, i.e.
    :math:`p(LL) = p(UL) = 0`; Theorem 1's :math:`p(UL) = p(LL)` only makes
    them vanish for ``h = 1`` (:math:`E[s] = 0`).

    Examples
    --------
    >>> boundary_terms()
    (-h(LL + f(eta))*p(LL) + h(UL + f(eta))*p(UL))*Derivative(f(eta), eta)
    """
    eta, theta = sp.symbols("eta theta", real=True)
    f = sp.Function("f")(eta)
    h = sp.Function("h") if h is None else h
    p = sp.Function("p")
    total = sp.diff(sp.Integral(h(theta) * p(theta - f), (theta, _LL + f, _UL + f)), eta)
    interior = sp.Integral(h(theta) * sp.diff(p(theta - f), eta), (theta, _LL + f, _UL + f))
    return sp.factor_terms(sp.simplify(total - interior))


@functools.cache
def regularity_steps() -> list[tuple[str, sp.Expr]]:
    """Why Theorem 1 needs :math:`p(LL) = p(UL) = 0`; the uniform density as counterexample."""
    b = boundary_terms()
    a = sp.Symbol("a", positive=True)
    h = sp.Function("h")
    p = sp.Function("p")
    x = sp.Symbol("x", real=True)
    uniform = b.subs({p(_UL): 1 / (2 * a), p(_LL): 1 / (2 * a), _UL: a, _LL: -a})
    return [
        (
            "regularity: d/d(eta) E[h(theta)] - E[h(theta) d(ell)/d(eta)] (Leibniz's rule); the "
            "Cramer-Rao inequality needs 0 for h = any unbiased estimator, hence "
            "p(LL) = p(UL) = 0, not only p(UL) = p(LL)",
            eq(sp.Symbol("boundary"), b),
        ),
        (
            "uniform noise on [-a, a] meets the paper's p(UL) = p(LL) but not the above: with "
            "h(theta) = theta the boundary term is f'(eta), so Cov(theta, score) = 0, not f'",
            eq(
                sp.Symbol("boundary"),
                sp.simplify(uniform.replace(h, sp.Lambda(x, x))),
            ),
        ),
    ]


def _class_symbols(label: Hashable) -> tuple[sp.FunctionClass, sp.FunctionClass, sp.Symbol]:
    suffix = "" if label is None else f"_{label}"
    return (
        sp.Function(f"p{suffix}"),
        sp.Function(f"s{suffix}"),
        sp.Symbol(f"g{suffix}", positive=True),
    )


def derive_separation(
    n_links: int = 2,
    n_params: int = 2,
    *,
    classes: Sequence[Hashable] | None = None,
    graph: nx.Graph | None = None,
) -> Derivation:
    r"""Derive :math:`F = g(p) F_G` (Theorem 1) from the log-likelihood.

    Parameters
    ----------
    n_links, n_params : int
        Sizes of the generic model: ``L`` measurements
        :math:`\theta_l = f_l(\eta_1..\eta_P) + n_l` with undefined sympy
        functions ``f_l``. Ignored when ``graph`` is given.
    classes : sequence, optional
        A link-class label per link (heterogeneous noise: one density per
        class, :math:`F = \sum_c g_c F_G^c`). With ``graph``, taken from the
        edges' ``link_class`` unless given.
    graph : networkx.Graph, optional
        A small network: the parameters are its agents' coordinates and the
        ``f_l`` its links' measurement functions; the derived ``F_G`` is then
        also compared with :func:`crlb.symbolic.geometry_matrix`.

    Returns
    -------
    Derivation
        Steps from the model to :math:`F = g F_G`; ``checks`` records
        :math:`E[s] = p(UL) - p(LL)` and :math:`F - \sum_c g_c F_G^c = 0`
        (and the agreement with the geometry matrix for a graph).

    Raises
    ------
    InvalidParameterError
        Sizes below 1, or ``classes`` of the wrong length.

    Notes
    -----
    The score of link ``l`` is :math:`-s(n_l) \nabla f_l` with
    :math:`s = p'/p`; in :math:`E[S S^T]` the cross terms of two links have
    expectation :math:`E[s(n_l)] E[s(n_m)] = 0` and the squares
    :math:`g\, \nabla f_l \nabla f_l^T`.

    Examples
    --------
    >>> import networkx as nx
    >>> G = nx.Graph()
    >>> G.add_node(1, pos=(1.0, 0.0))
    >>> G.add_node("a", pos=(0.0, 0.0), anchor=True)
    >>> G.add_edge(1, "a")
    >>> d = derive_separation(graph=G)
    >>> d.checks["F_G = crlb.symbolic.geometry_matrix(G)"]
    True
    """
    d = DerivationDraft("separation", "Separation principle (Theorem 1): F = g(p) F_G")
    m = _model(n_links, n_params, classes, graph)
    outer, gsym, explicit = _score_steps(d, m, show_explicit=graph is None)
    score_mean = _score_moment_steps(d, m)
    F = _fisher_steps(d, m, outer)
    FG = _geometry_checks(d, m, F, gsym, explicit, graph)
    d.values.update(
        {
            "F": F,
            "F_G": FG,
            "g": {c: m.symbols[c][2] for c in m.distinct},
            "E[s]": score_mean,
            "gradients": explicit,
        }
    )
    return d.finish(_separation_result_steps(d, m, FG))


@dataclass(frozen=True, eq=False)
class _Model:
    """The measurement model of a separation derivation: parameters, links, noise classes."""

    eta: list[sp.Symbol]  # the parameters
    fs: list[sp.Expr]  # f_l(eta), one per link
    labels: list[Hashable]  # each link's class (None: one class)
    heterogeneous: bool  # classes given: one density per class
    theta: tuple[sp.Symbol, ...]  # the measurements
    noise: tuple[sp.Symbol, ...]  # n_l = theta_l - f_l
    symbols: dict[Hashable, tuple[sp.FunctionClass, sp.FunctionClass, sp.Symbol]]  # p, s, g

    @property
    def distinct(self) -> list[Hashable]:
        return list(self.symbols)


def _model(
    n_links: int, n_params: int, classes: Sequence[Hashable] | None, graph: nx.Graph | None
) -> _Model:
    """The generic model of ``n_links`` functions of ``n_params`` parameters, or a graph's."""
    if graph is not None:
        edges_classes_f = link_functions(graph)
        pos = position_symbols(graph)
        from crlb.network import agents

        ag = agents(graph)
        dim = len(pos[ag[0]])
        eta = [pos[a][p] for p in range(dim) for a in ag]
        fs = [f for _, _, f in edges_classes_f]
        if classes is None:
            labels = [c for _, c, _ in edges_classes_f]
            classes = None if len(set(labels)) == 1 else labels
    else:
        n_links = integer("n_links", n_links, minimum=1)
        n_params = integer("n_params", n_params, minimum=1)
        eta = list(sp.symbols(f"eta_1:{n_params + 1}", real=True))
        fs = [sp.Function(f"f_{l}")(*eta) for l in range(1, n_links + 1)]
    L = len(fs)
    if classes is not None and len(classes) != L:
        raise InvalidParameterError(
            f"classes must give one label per link ({L} links), got {len(classes)}"
        )
    labels = [None] * L if classes is None else list(classes)
    return _Model(
        eta,
        fs,
        labels,
        classes is not None,
        sp.symbols(f"theta_1:{L + 1}", real=True),
        sp.symbols(f"n_1:{L + 1}", real=True),
        {c: _class_symbols(c) for c in dict.fromkeys(labels)},
    )


def _score_steps(
    d: DerivationDraft, m: _Model, *, show_explicit: bool
) -> tuple[sp.Matrix, list[list[sp.Symbol]], dict[sp.Symbol, sp.Expr]]:
    """Model, log-likelihood, score and its outer product (returned, with the gradient
    symbols ``f_{l,i}`` and what they stand for)."""
    sym, labels, noise = m.symbols, m.labels, m.noise
    d.add(
        "measurement model: theta_l = f_l(eta) + n_l, independent noise n_l ~ p"
        + ("_c (density of the link's class c)" if m.heterogeneous else ""),
        eq(sp.Matrix(m.theta), sp.Matrix(m.fs) + sp.Matrix(noise)),
    )
    loglik = sum(sp.log(sym[c][0](t - f)) for c, t, f in zip(labels, m.theta, m.fs))
    d.add("log-likelihood", eq(sp.Symbol("ell"), loglik))

    back = {t: n + f for t, n, f in zip(m.theta, noise, m.fs)}
    to_score = {
        sp.Derivative(sym[c][0](n), n): sym[c][1](n) * sym[c][0](n) for c, n in zip(labels, noise)
    }
    score = sp.Matrix([sp.diff(loglik, e).subs(back).doit().subs(to_score) for e in m.eta])
    # Work with one symbol f_{l,i} per gradient entry df_l/d(eta_i): the expectation only
    # needs the noise structure, and the explicit gradients go back in at the end.
    grads = [[sp.diff(f, e) for e in m.eta] for f in m.fs]
    P, L = len(m.eta), len(m.fs)
    gsym = [[sp.Symbol(f"f_{l},{i}", real=True) for i in range(1, P + 1)] for l in range(1, L + 1)]
    explicit = {gsym[l][i]: grads[l][i] for l in range(L) for i in range(P)}
    compact_score = sp.Matrix(
        [
            -sum(sym[c][1](n) * gsym[l][i] for l, (c, n) in enumerate(zip(labels, noise)))
            for i in range(P)
        ]
    )
    d.check(
        "score = -sum_l s(n_l) grad f_l",
        all(sp.expand(a - b.subs(explicit)) == 0 for a, b in zip(score, compact_score)),
    )
    d.add(
        "score d(ell)/d(eta), written in the noise n_l = theta_l - f_l and s = p'/p",
        score if show_explicit else compact_score,
    )
    d.add("notation: the gradients", tuple(eq(k, v) for k, v in explicit.items()))
    outer = (compact_score * compact_score.T).applyfunc(sp.expand)
    d.add("outer product of the score", outer)
    return outer, gsym, explicit


def _score_moment_steps(d: DerivationDraft, m: _Model) -> sp.Expr:
    """E[s] = p(UL) - p(LL) (its value under Theorem 1's assumption returned), the
    regularity Theorem 1 needs, and the definition of g."""
    p0, s0 = m.symbols[m.distinct[0]][:2]
    steps = score_mean_derivation(p0)
    for desc, expr in steps:
        d.add(desc, expr)
    d.check("E[s] = p(UL) - p(LL)", steps[2][1].rhs == p0(_UL) - p0(_LL))
    regularity = regularity_steps()
    for desc, expr in regularity:
        d.add(desc, expr)
    d.values["boundary"] = regularity[0][1].rhs
    d.values["uniform boundary"] = regularity[1][1].rhs
    for c in m.distinct:
        p, _, g = m.symbols[c]
        dp = sp.Derivative(p(_N), _N)
        d.add(
            f"definition: g{'' if c is None else '_' + str(c)} = E[s(n)^2] = integral of p'^2/p",
            eq(g, sp.Integral(dp**2 / p(_N), (_N, _LL, _UL))),
        )
    n_l, n_m = sp.symbols("n_l n_m", real=True)
    d.add(
        "independence: for l != m, E[s(n_l) s(n_m)] = E[s(n_l)] E[s(n_m)] = 0",
        eq(E(s0(n_l) * s0(n_m)), E(s0(n_l)) * E(s0(n_m))),
    )
    return steps[-1][1].rhs


def _fisher_steps(d: DerivationDraft, m: _Model, outer: sp.Matrix) -> sp.Matrix:
    """E[score score^T] by linearity, independence, E[s] = 0 and E[s^2] = g (returned)."""
    klass = dict(zip(m.noise, m.labels))

    def moment(v: sp.Symbol, h: sp.Expr) -> sp.Expr:
        _, s, g = m.symbols[klass[v]]
        if h == s(v):
            return sp.Integer(0)
        if h == s(v) ** 2:
            return g
        return E(h)  # not needed by Theorem 1: left unevaluated

    forms = [expectation_steps(x, m.noise) for x in outer]
    P = len(m.eta)
    d.add(
        "linearity of E (the gradients are deterministic)", sp.Matrix(P, P, [f[0] for f in forms])
    )
    d.add("independence of the link noises", sp.Matrix(P, P, [f[1] for f in forms]))
    F = outer.applyfunc(lambda x: independent_expectation(x, m.noise, moment))
    d.add("E[s] = 0 and E[s^2] = g", F)
    return F


def _geometry_checks(
    d: DerivationDraft,
    m: _Model,
    F: sp.Matrix,
    gsym: list[list[sp.Symbol]],
    explicit: dict[sp.Symbol, sp.Expr],
    graph: nx.Graph | None,
) -> dict[Hashable, sp.Matrix]:
    """F_G per class from the gradient symbols; F - sum_c g_c F_G^c = 0; a graph's F_G."""
    P = len(m.eta)
    FG = {c: sp.zeros(P, P) for c in m.distinct}
    for c, grad in zip(m.labels, gsym):
        v = sp.Matrix(grad)
        FG[c] += v * v.T
    weighted = sum((m.symbols[c][2] * FG[c] for c in m.distinct), sp.zeros(P, P))
    residual = (F - weighted).applyfunc(sp.expand)
    d.check(
        "F - sum_c g_c F_G^c = 0" if m.heterogeneous else "F - g F_G = 0",
        all(e == 0 for e in residual),
    )
    if graph is not None:
        for c in m.distinct:
            numeric = geometry_matrix(graph, link_class=c if m.heterogeneous else None)
            d.check(
                f"F_G^{c} = crlb.symbolic.geometry_matrix(G, link_class={c!r})"
                if m.heterogeneous
                else "F_G = crlb.symbolic.geometry_matrix(G)",
                all(sp.simplify(e) == 0 for e in (FG[c].subs(explicit) - numeric)),
            )
    return FG


def _separation_result_steps(
    d: DerivationDraft, m: _Model, FG: dict[Hashable, sp.Matrix]
) -> sp.Expr:
    """F_G written out, and the separation F = g F_G (or sum_c g_c F_G^c), returned."""
    P = len(m.eta)
    if m.heterogeneous:
        result = sp.MatAdd(
            *(m.symbols[c][2] * sp.MatrixSymbol(f"F_G^{c}", P, P) for c in m.distinct)
        )
        for c in m.distinct:
            d.add(
                f"geometry matrix of class {c}: sum over its links of grad f grad f^T",
                eq(sp.MatrixSymbol(f"F_G^{c}", P, P), FG[c]),
            )
    else:
        result = m.symbols[None][2] * sp.MatrixSymbol("F_G", P, P)
        d.add(
            "geometry matrix F_G = sum_l grad f_l grad f_l^T",
            eq(sp.MatrixSymbol("F_G", P, P), FG[None]),
        )
    d.add("separation", eq(sp.MatrixSymbol("F", P, P), result))
    return result


def nlos_gaussian_density() -> sp.Expr:
    """NLOS Gaussian with the ex-Gaussian's mean and variance: :math:`N(\\tau, \\sigma^2+\\tau^2)`.

    The paper's Fig. 5 compares the ex-Gaussian NLOS density with this
    "positive mean Gaussian having the same mean and variance".
    """
    return symnoise.gaussian_density(symnoise.tau, sp.sqrt(symnoise.sigma**2 + symnoise.tau**2))


def mixture_information_limit(at: int, *, nlos: str = "exgaussian") -> sp.Expr:
    r""":math:`g` of :math:`\alpha N(0,\sigma^2) + (1-\alpha) p_{NLOS}` at ``alpha = at``.

    Parameters
    ----------
    at : {0, 1}
        The end of :math:`\alpha \in [0, 1]`.
    nlos : {"exgaussian", "gaussian"}
        The NLOS density: ex-Gaussian :math:`N(0,\sigma^2) * \mathrm{Exp}(\tau)`,
        or the Gaussian :math:`N(\tau, \sigma^2 + \tau^2)` of the same mean and
        variance (:func:`nlos_gaussian_density`).

    Returns
    -------
    sympy.Expr
        ``at=1``: :math:`1/\sigma^2` for either NLOS model (all LOS).
        ``at=0``: :math:`1/(\sigma^2+\tau^2)` for the Gaussian NLOS; for the
        ex-Gaussian the unevaluated integral of
        :func:`crlb.symbolic.noise.fisher_integrand` (no elementary closed
        form; ``.evalf()`` or mpmath evaluates it).

    Raises
    ------
    InvalidParameterError
        ``at`` not 0 or 1, or an unknown ``nlos``.

    Notes
    -----
    The mixture integrand :math:`p'^2/p` is continuous in :math:`\alpha` and
    dominated on [0, 1], so the limits are the values at the ends: the
    Fisher information of the remaining component.

    Examples
    --------
    >>> mixture_information_limit(1)
    sigma**(-2)
    >>> mixture_information_limit(0, nlos="gaussian")
    1/(sigma**2 + tau**2)
    """
    if nlos not in ("exgaussian", "gaussian"):
        raise InvalidParameterError(f"nlos must be 'exgaussian' or 'gaussian', got {nlos!r}")
    if nlos == "exgaussian":
        return symnoise.fisher_information_limit(at)
    if symnoise._end(at) == 1:  # the same check of ``at`` as the ex-Gaussian limit
        return symnoise.gaussian_fisher_information()
    value = sp.integrate(
        sp.powsimp(symnoise.fisher_integrand(nlos_gaussian_density())),
        (symnoise.n, -sp.oo, sp.oo),
    )
    return 1 / sp.sqrt(sp.factor(sp.simplify(1 / value**2)))
