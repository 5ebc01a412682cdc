r"""F_INS of the mobile theorem (Appendix C), derived from the INS log-likelihood.

Between steps :math:`t-1` and :math:`t` each agent's inertial navigation
system reads :math:`s_t = u_t - u_{t-1} + w_t` (:math:`t = 2..T`), with
:math:`w_t \sim N(0, \sigma^2)` per coordinate, where :math:`\sigma` is the
noise of a *displacement*: :math:`\sigma = \sigma_{INS}\,\Delta t` when the
velocity noise :math:`\sigma_{INS}` is in m/s. :func:`derive_ins` writes the
Gaussian log-likelihood, takes the score, and the expectation of its outer
product with :math:`E[w] = 0`, :math:`E[w^2] = \sigma^2` (integrated by
sympy) and independence; the Hessian route gives the same matrix:

>>> ins_information(3, dim=1)
Matrix([
[sigma**(-2), -1/sigma**2,           0],
[-1/sigma**2,  2/sigma**2, -1/sigma**2],
[          0, -1/sigma**2, sigma**(-2)]])

Block tridiagonal: :math:`1/\sigma^2` on the first and last diagonal blocks
(one reading each), :math:`2/\sigma^2` inside, :math:`-1/\sigma^2` next to the
diagonal, and a null space (a common translation of every step is not seen
by the INS). Appendix C states :math:`2/\sigma^2` on every diagonal block
(:func:`paper_ins_information`) and the mobile theorem then multiplies
:math:`F_{INS}` by :math:`1/\sigma_{INS}^2` once more.
"""

from __future__ import annotations

import functools

import sympy as sp

from crlb._lib.validate import integer
from crlb.errors import InvalidParameterError
from crlb.symbolic import noise as symnoise

from .derive import Derivation, DerivationDraft, eq
from .separation import E, expectation_steps, independent_expectation

__all__ = ["derive_ins", "ins_information", "ins_symbols", "paper_ins_information"]

sigma = symnoise.sigma
"""Displacement noise per reading and coordinate [m] (``sigma_INS * dt``)."""

_AXES = ("x", "y", "z")


def _sizes(n_steps: int, n_agents: int, dim: int) -> tuple[int, int, int]:
    n_steps = integer("n_steps", n_steps, minimum=1)
    n_agents = integer("n_agents", n_agents, minimum=1)
    if dim not in (1, 2, 3) or isinstance(dim, bool):
        raise InvalidParameterError(f"dim must be 1, 2 or 3, got {dim!r}")
    return n_steps, n_agents, dim


def ins_symbols(n_steps: int, *, n_agents: int = 1, dim: int = 2) -> list[sp.Symbol]:
    """Position symbols in the order ``[u_R1; u_I1; ...; u_RT; u_IT]``.

    Examples
    --------
    >>> ins_symbols(2)
    [x_1, y_1, x_2, y_2]
    """
    T, Nn, d = _sizes(n_steps, n_agents, dim)

    def name(axis: str, k: int, t: int) -> str:
        return f"{axis}_{t}" if Nn == 1 else f"{axis}{k}_{t}"

    return [
        sp.Symbol(name(_AXES[p], k, t), real=True)
        for t in range(1, T + 1)
        for p in range(d)
        for k in range(1, Nn + 1)
    ]


@functools.cache
def _gauss_mean(h: sp.Expr) -> sp.Expr:
    """E[h(n)] for n ~ N(0, sigma^2), by sympy integration."""
    return sp.simplify(
        sp.integrate(sp.expand(h * symnoise.gaussian_density()), (symnoise.n, -sp.oo, sp.oo))
    )


def _model(T: int, Nn: int, d: int):
    eta = ins_symbols(T, n_agents=Nn, dim=d)
    per_step = d * Nn
    readings, noises, residuals = [], [], []
    for t in range(2, T + 1):
        for i in range(per_step):
            cur, prev = eta[(t - 1) * per_step + i], eta[(t - 2) * per_step + i]
            s = sp.Symbol("s" + cur.name.replace("_", "", cur.name.count("_") - 1), real=True)
            w = sp.Symbol("w" + s.name[1:], real=True)
            readings.append((s, cur - prev))
            noises.append(w)
            residuals.append((s, cur, prev, w))
    return eta, readings, noises, residuals


def _loglik(readings) -> sp.Expr:
    dens = symnoise.gaussian_density()
    return sum(sp.log(dens.subs(symnoise.n, s - f)) for s, f in readings)


def ins_information(
    n_steps: int, *, n_agents: int = 1, dim: int = 2, route: str = "score"
) -> sp.Matrix:
    r"""F_INS from the Gaussian log-likelihood of the INS readings.

    Parameters
    ----------
    n_steps : int
        ``T`` (``T - 1`` readings per agent and coordinate).
    n_agents : int
        ``N``.
    dim : {1, 2, 3}
        Coordinates per agent.
    route : {"score", "hessian"}
        :math:`E[S S^T]` with the moment rules, or :math:`-E[\partial^2 \ell]`
        (deterministic for a Gaussian).

    Returns
    -------
    sympy.Matrix, shape (T d N, T d N)
        In :math:`1/\sigma^2` units, ordering ``[u_R1; u_I1; ...; u_RT; u_IT]``.

    Raises
    ------
    InvalidParameterError
        Sizes below 1, ``dim`` not 1-3, or an unknown ``route``.
    """
    if route not in ("score", "hessian"):
        raise InvalidParameterError(f"route must be 'score' or 'hessian', got {route!r}")
    T, Nn, d = _sizes(n_steps, n_agents, dim)
    eta, readings, noises, residuals = _model(T, Nn, d)
    if not readings:
        return sp.zeros(len(eta), len(eta))
    ll = _loglik(readings)
    if route == "hessian":
        return (-sp.hessian(ll, eta)).applyfunc(sp.simplify)
    score = _score(ll, eta, residuals)
    outer = score * score.T
    return outer.applyfunc(lambda x: independent_expectation(x, noises, _moment))


def _score(ll: sp.Expr, eta, residuals) -> sp.Matrix:
    back = {s: cur - prev + w for s, cur, prev, w in residuals}
    return sp.Matrix([sp.expand(sp.diff(ll, e).subs(back)) for e in eta])


def _moment(v: sp.Symbol, h: sp.Expr) -> sp.Expr:
    return _gauss_mean(h.subs(v, symnoise.n))


def paper_ins_information(n_steps: int, *, n_agents: int = 1, dim: int = 2) -> sp.Matrix:
    r"""Appendix C's F_INS as written: :math:`2/\sigma^2` on every diagonal block.

    And :math:`-1/\sigma^2` next to the diagonal.

    Examples
    --------
    >>> paper_ins_information(2, dim=1)
    Matrix([
    [ 2/sigma**2, -1/sigma**2],
    [-1/sigma**2,  2/sigma**2]])
    """
    T, Nn, d = _sizes(n_steps, n_agents, dim)
    n = d * Nn
    F = sp.zeros(T * n, T * n)
    for t in range(T):
        for i in range(n):
            F[t * n + i, t * n + i] = 2 / sigma**2
            if t + 1 < T:
                F[t * n + i, (t + 1) * n + i] = F[(t + 1) * n + i, t * n + i] = -1 / sigma**2
    return F


def derive_ins(n_steps: int = 3, n_agents: int = 1, dim: int = 2) -> Derivation:
    r"""Derive F_INS (mobile theorem, Appendix C) and compare it with the paper's.

    Parameters
    ----------
    n_steps, n_agents, dim
        Sizes of the explicit matrices.

    Returns
    -------
    Derivation
        ``checks``: the score and Hessian routes agree, the end blocks hold
        :math:`1/\sigma^2`, and a common translation is in the null space.
    """
    T, Nn, d = _sizes(n_steps, n_agents, dim)
    der = DerivationDraft("ins", "INS Fisher matrix F_INS (mobile theorem, Appendix C)")
    eta, readings, noises, residuals = _model(T, Nn, d)
    der.add(
        "readings s_t = u_t - u_{t-1} + w_t (t = 2..T), w ~ N(0, sigma^2) per coordinate, "
        "sigma = sigma_INS dt (displacement noise [m])",
        sp.Tuple(*(eq(s, f + w) for (s, f), w in zip(readings, noises))),
    )
    if not readings:
        der.add("T = 1: no reading, F_INS = 0", sp.zeros(len(eta), len(eta)))
        return der.finish(sp.zeros(len(eta), len(eta)))
    ll = _loglik(readings)
    der.add("log-likelihood", eq(sp.Symbol("ell"), sp.expand_log(ll, force=True)))
    score = _score(ll, eta, residuals)
    der.add("score in the noise w (substituting s_t)", score)
    w = noises[0]
    der.add(
        "Gaussian moments (sympy integration)",
        sp.Tuple(eq(E(w), _moment(w, w)), eq(E(w**2), _moment(w, w**2))),
    )
    outer = score * score.T
    der.add(
        "linearity and independence, e.g. entry (1, 1)",
        eq(E(outer[0, 0]), expectation_steps(outer[0, 0], noises)[1]),
    )
    F = outer.applyfunc(lambda x: independent_expectation(x, noises, _moment))
    der.add("F_INS = E[score score^T]", F)
    H = ins_information(T, n_agents=Nn, dim=d, route="hessian")
    der.check("E[S S^T] = -E[Hessian]", (F - H).is_zero_matrix)
    n = d * Nn
    der.check("end blocks 1/sigma^2", F[0, 0] == 1 / sigma**2 and F[-1, -1] == 1 / sigma**2)
    if T > 2:
        der.check("interior blocks 2/sigma^2", F[n, n] == 2 / sigma**2)
    ones = sp.Matrix([1 if i % n == 0 else 0 for i in range(T * n)])
    der.check("common translation in the null space", (F * ones).is_zero_matrix)
    paper = paper_ins_information(T, n_agents=Nn, dim=d)
    der.add("Appendix C's F_INS minus the derived one: the end blocks differ", paper - F)
    lam = sp.Symbol("lambda")
    path = sp.Matrix(T, T, lambda i, j: paper[i * n, j * n])
    der.add(
        "Appendix C's F_INS is positive definite (INS alone would localize): eigenvalues of a "
        "coordinate's T x T block",
        eq(
            lam,
            sp.Tuple(*sorted(path.eigenvals(multiple=True), key=lambda e: float(e.subs(sigma, 1)))),
        ),
    )
    der.add(
        "the mobile theorem F = g F_G + F_INS / sigma_INS^2 with Appendix C's F_INS counts "
        "1/sigma^2 twice: its entry (1, 1) is 2/sigma^4 [1/m^4] instead of 1/sigma^2 [1/m^2]",
        sp.Tuple(
            eq(sp.Symbol("theorem"), paper[0, 0] / sigma**2),
            eq(sp.Symbol("derived"), F[0, 0]),
        ),
    )
    der.add(
        "Appendix C's F_INS, as written: 2/sigma^2 on every diagonal block",
        paper,
    )
    der.values.update({"F_INS": F, "hessian": H, "paper": paper, "paper block": path})
    return der.finish(F)
