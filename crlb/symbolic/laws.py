r"""The scaling laws' limits (Theorems 2 and 3, Appendices A and B), derived with sympy.

The laws average the geometry matrix over random link angles
:math:`\phi \sim U(0, 2\pi)`. The moments come from sympy integration
(:func:`angle_moment`):

>>> [angle_moment(2, 0), angle_moment(1, 1), angle_moment(4, 0), angle_moment(2, 2)]
[1/2, 0, 3/8, 1/8]

and expectations of polynomials in the sines and cosines of independent
angles follow by linearity and independence (:func:`angle_expectation`).

:func:`derive_anchor_law` builds the increment of ``F_G`` from ``M~`` new
anchors (Appendix A) and its limit ``(rho M~/2) I``; :func:`derive_agent_law`
builds ``Delta11``, ``Delta12``, ``Delta22`` of Appendix B for small ``N``,
``M``, ``N~``, takes the expectations line by line and compares them with the
paper's, then derives the exact expectation of the Schur complement, which the
paper's substitution ``Delta22 -> (N+M)/2 I`` only approximates:

.. math::

    E[F + \Delta_{11} - \Delta_{12}\Delta_{22}^{-1}\Delta_{21}]
    = F + \tilde N \frac{K-2}{2(K-1)}\left(I_{2N} - \frac1K
      \operatorname{blockdiag}(\mathbf 1\mathbf 1^T, \mathbf 1\mathbf 1^T)\right),
    \qquad K = N + M,

for new agents linked to all ``K`` existing nodes with i.i.d. uniform angles;
the paper's eqn (H) has :math:`\frac{K-1}{2K}(I - \frac{1}{K-1}\mathbf 1 \mathbf 1^T)`
instead (equal diagonal, off-diagonal entries :math:`-1/(2K)` instead of
:math:`-(K-2)/(2K(K-1))`).

>>> exact_agent_increment()
(K - 2)/(2*(K - 1))
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import networkx as nx
import sympy as sp

from crlb._lib.validate import integer
from crlb.errors import InvalidParameterError

from .derive import Derivation, DerivationDraft, eq
from .geometry import angle_symbols, geometry_matrix
from .separation import E, independent_expectation

__all__ = [
    "A",
    "K",
    "M",
    "Mtilde",
    "N",
    "Ntilde",
    "R",
    "agent_law_blocks",
    "agent_law_lines",
    "angle_expectation",
    "angle_moment",
    "derive_agent_law",
    "derive_anchor_law",
    "exact_agent_increment",
    "finite_radius_increment",
    "neighbour_fraction",
    "paper_agent_increment",
    "translation_eigenvalues",
    "uniform_moments",
]

PHI = sp.Symbol("phi", real=True)
N, M, Ntilde, Mtilde = sp.symbols("N M Ntilde Mtilde", positive=True, integer=True)
"""Existing agents and anchors, new agents and new anchors."""
K = sp.Symbol("K", positive=True, integer=True)
"""Number of existing nodes a new agent links to (``N + M`` at full connectivity)."""
R, A = sp.symbols("R A", positive=True)
"""Communication radius [m] and field area [m^2]."""
g = sp.Symbol("g", positive=True)
rho = sp.Symbol("rho", positive=True)


@functools.cache
def _uniform_mean(h: sp.Expr) -> sp.Expr:
    return sp.simplify(sp.integrate(h, (PHI, 0, 2 * sp.pi)) / (2 * sp.pi))


def angle_moment(a: int, b: int) -> sp.Expr:
    r""":math:`E[\cos^a\phi \sin^b\phi]` for :math:`\phi \sim U(0, 2\pi)`, by sympy integration."""
    a, b = integer("a", a, minimum=0), integer("b", b, minimum=0)
    return _uniform_mean(sp.cos(PHI) ** a * sp.sin(PHI) ** b)


def uniform_moments() -> dict[str, sp.Expr]:
    """The moments the laws use, named as in the paper's appendices."""
    return {name: angle_moment(a, b) for name, (a, b) in _MOMENTS.items()}


_MOMENTS = {
    "E[cos^2]": (2, 0),
    "E[sin^2]": (0, 2),
    "E[cos sin]": (1, 1),
    "E[cos^4]": (4, 0),
    "E[cos^2 sin^2]": (2, 2),
    "E[cos^3 sin]": (3, 1),
    "E[cos sin^3]": (1, 3),
}


def _moment_steps(d: DerivationDraft, names: Sequence[str]) -> None:
    for name in names:
        a, b = _MOMENTS[name]
        h = sp.cos(PHI) ** a * sp.sin(PHI) ** b
        d.add(
            f"phi ~ U(0, 2 pi): {name}",
            eq(sp.Integral(h, (PHI, 0, 2 * sp.pi)) / (2 * sp.pi), angle_moment(a, b)),
        )


def angle_expectation(expr: sp.Expr, angles: Sequence[sp.Symbol]) -> sp.Expr:
    r"""Expectation over independent angles :math:`\phi_i \sim U(0, 2\pi)`.

    Linearity and independence (:func:`crlb.symbolic.separation.independent_expectation`),
    then one integral per single-angle factor.

    Examples
    --------
    >>> a, b = sp.symbols("a b", real=True)
    >>> angle_expectation((sp.cos(a) * sp.cos(b) + sp.sin(a)) ** 2, [a, b])
    3/4
    """
    return independent_expectation(expr, list(angles), lambda v, h: _uniform_mean(h.subs(v, PHI)))


def _expect_matrix(Mx: sp.Matrix, angles: Sequence[sp.Symbol]) -> sp.Matrix:
    return Mx.applyfunc(lambda e: angle_expectation(e, angles))


def neighbour_fraction() -> sp.Expr:
    r"""Probability that a uniform node in a field of area ``A`` is within ``R``: :math:`\pi R^2/A`.

    Integrated in polar coordinates around the node (no boundary effects, as the
    paper assumes).

    Examples
    --------
    >>> neighbour_fraction()
    pi*R**2/A
    """
    r, t = sp.symbols("r t", positive=True)
    return sp.integrate(sp.integrate(r, (r, 0, R)), (t, 0, 2 * sp.pi)) / A


def _ones_blocks(n: int) -> sp.Matrix:
    J = sp.ones(n, n)
    return sp.diag(J, J)


def paper_agent_increment(n_agents: int | None = None) -> sp.Expr | sp.Matrix:
    r"""The paper's eqn (H) increment per new agent, :math:`\frac12((1-\frac1K)I - \frac1K J)`.

    With ``n_agents`` the 2N x 2N matrix (``J = blockdiag(11^T, 11^T)``); without,
    the coefficient pair as a sympy ``Tuple`` (diagonal, off-diagonal entry).
    """
    if n_agents is None:
        return sp.Tuple((1 - 1 / K) / 2 - 1 / (2 * K), -1 / (2 * K))
    return ((1 - 1 / K) * sp.eye(2 * n_agents) - _ones_blocks(n_agents) / K) / 2


def exact_agent_increment(n_agents: int | None = None) -> sp.Expr | sp.Matrix:
    r"""Exact expected Schur-complement increment per new agent, linked to ``K`` nodes.

    :math:`E[S] = \frac{K-2}{2(K-1)}(I_{2N} - \frac1K J)`; without ``n_agents``
    the scalar factor :math:`\frac{K-2}{2(K-1)}`.
    """
    c = (K - 2) / (2 * (K - 1))
    if n_agents is None:
        return sp.factor(c)
    return c * (sp.eye(2 * n_agents) - _ones_blocks(n_agents) / K)


def _star_graph(n_agents: int, n_anchors: int, n_new: int, *, new_anchors: bool) -> nx.Graph:
    """Existing agents 1..N (complete graph), anchors a1..aM, new nodes z1.. linked to all.

    Positions are placeholders: every derivation here works in the angle form.
    """
    G = nx.Graph()
    nodes = [(k, {"pos": (float(k), float(k * k))}) for k in range(1, n_agents + 1)]
    nodes += [
        (f"a{i}", {"pos": (-float(i), 2.0 * i), "anchor": True}) for i in range(1, n_anchors + 1)
    ]
    nodes += [
        (f"z{j}", {"pos": (3.0 * j, -float(j)), "anchor": new_anchors}) for j in range(1, n_new + 1)
    ]
    G.add_nodes_from(nodes)
    existing = [n for n, _ in nodes if not str(n).startswith("z")]
    G.add_edges_from((u, v) for i, u in enumerate(existing) for v in existing[i + 1 :])
    G.add_edges_from(
        (f"z{j}", v)
        for j in range(1, n_new + 1)
        for v in existing
        if not (new_anchors and str(v).startswith("a"))
    )
    return G


def _angles_of(G: nx.Graph, pairs) -> list[sp.Symbol]:
    return [angle_symbols(*p)[1] for p in pairs]


def derive_anchor_law(n_agents: int = 2, n_new: int = 2) -> Derivation:
    r"""Theorem 2 / Appendix A: new anchors add :math:`(\rho \tilde M/2) I` to ``F_G``.

    Parameters
    ----------
    n_agents : int
        ``N``, agents of the existing network (shown explicitly).
    n_new : int
        ``M~`` for the explicit matrices; the limit is then stated for symbolic ``M~``.

    Returns
    -------
    Derivation
        ``checks``: the increment equals the paper's ``D_R, D_I`` form, its
        expectation is ``M~/2 I``, the neighbour fraction is ``pi R^2 / A``,
        the trace identity, and the Jensen-gap identity.

    Notes
    -----
    The law is a law of large numbers for the *matrix*: the trace of its
    inverse, which the theorem states, has a Jensen gap
    :math:`E[\operatorname{tr} \tilde F^{-1}] \ge \operatorname{tr}
    (E \tilde F)^{-1}`. For one agent and no other links,
    :math:`\operatorname{tr}(\sum_a u_a u_a^T)^{-1} = 4\tilde M/(\tilde M^2 -
    |Z|^2)` with :math:`Z = \sum_a e^{2 i \phi_a}` and :math:`E|Z|^2 = \tilde M`,
    so the relative gap is :math:`1/\tilde M` to first order, and the
    expectation is infinite for :math:`\tilde M = 2` (and 3).
    """
    N_, Mn = integer("n_agents", n_agents, minimum=1), integer("n_new", n_new, minimum=1)
    d = DerivationDraft("anchor-law", "Scaling law for anchors (Theorem 2, Appendix A)")
    _moment_steps(d, ("E[cos^2]", "E[sin^2]", "E[cos sin]"))
    _anchor_increment_steps(d, N_, Mn)
    _neighbour_steps(d, N_)
    law = _anchor_trace_steps(d, N_)
    _jensen_gap_steps(d)
    return d.finish(law)


def _anchor_increment_steps(d: DerivationDraft, N_: int, Mn: int) -> None:
    """The increment of F_G from ``Mn`` new anchors, the paper's form, its expectation."""
    G = _star_graph(N_, 0, Mn, new_anchors=True)
    G.remove_edges_from(
        [(u, v) for u, v in G.edges if not (str(u).startswith("z") or str(v).startswith("z"))]
    )
    delta = geometry_matrix(G, form="angles")
    d.add(f"increment of F_G from {Mn} new anchors linked to all {N_} agents (angle form)", delta)
    pairs = [(k, f"z{i}") for i in range(1, Mn + 1) for k in range(1, N_ + 1)]
    angles = _angles_of(G, pairs)
    paper = sp.zeros(2 * N_, 2 * N_)
    for i in range(1, Mn + 1):
        c = [sp.cos(angle_symbols(k, f"z{i}")[1]) for k in range(1, N_ + 1)]
        s = [sp.sin(angle_symbols(k, f"z{i}")[1]) for k in range(1, N_ + 1)]
        DR, DI = sp.diag(*c), sp.diag(*s)
        paper += sp.BlockMatrix([[DR**2, DR * DI], [DR * DI, DI**2]]).as_explicit()
    d.check(
        "increment = sum_i [[D_Ri^2, D_Ri D_Ii], [D_Ri D_Ii, D_Ii^2]] (Appendix A)",
        (delta - paper).is_zero_matrix,
    )
    mean = _expect_matrix(delta, angles)
    d.add("expectation over i.i.d. U(0, 2 pi) angles (linearity, independence)", mean)
    d.check(
        f"E[increment] = ({Mn}/2) I", (mean - sp.Rational(Mn, 2) * sp.eye(2 * N_)).is_zero_matrix
    )
    d.add(
        "so by the strong law, for M~ anchors linked to every agent",
        eq(sp.MatrixSymbol("Delta", 2 * N_, 2 * N_), Mtilde / 2 * sp.Identity(2 * N_)),
    )
    d.values.update({"increment": delta, "paper increment": paper, "E[increment]": mean})


def _neighbour_steps(d: DerivationDraft, N_: int) -> None:
    """rho = pi R^2 / A, and the expected increment with a finite radius."""
    frac = neighbour_fraction()
    d.add(
        "a new anchor is a neighbour of a given agent with probability (no boundary)",
        eq(sp.Function("P")(sp.Le(sp.Symbol("r_ka"), R)), frac),
    )
    d.check("rho = pi R^2 / A", sp.simplify(frac - sp.pi * R**2 / A) == 0)
    d.add(
        "expected increment with radius R: rho M~/2 I, rho = pi R^2/A",
        eq(E(sp.MatrixSymbol("Delta", 2 * N_, 2 * N_)), rho * Mtilde / 2 * sp.Identity(2 * N_)),
    )
    d.values["neighbour fraction"] = frac


def _anchor_trace_steps(d: DerivationDraft, N_: int) -> sp.Expr:
    """The trace of the inverse by eigenvalues, and Theorem 2 (returned)."""
    t = sp.Symbol("t", positive=True)
    a, b, c = sp.symbols("a b c", real=True)
    S = sp.Matrix([[a, b], [b, c]])
    lam = list(S.eigenvals(multiple=True))
    lhs = (S + t * sp.eye(2)).inv().trace()
    rhs = sum(1 / (x + t) for x in lam)
    d.add(
        "trace of the inverse by eigenvalues (generic symmetric 2x2)",
        eq(
            sp.Trace((sp.MatrixSymbol("F_G", 2 * N_, 2 * N_) + t * sp.Identity(2 * N_)).I),
            sp.Sum(1 / (sp.Symbol("lambda_i") + t), (sp.Symbol("i"), 1, 2 * N_)),
        ),
    )
    d.check("tr((S + t I)^-1) = sum 1/(lambda_i + t)", sp.cancel(sp.together(lhs - rhs)) == 0)
    lam_i, i = sp.Symbol("lambda_i"), sp.Symbol("i")
    law = sp.Sum(1 / (lam_i + rho * Mtilde / 2), (i, 1, 2 * N)) / g
    d.add(
        "with F = g F_G (Theorem 1) and F~ = g (F_G + rho M~/2 I): Theorem 2",
        eq(sp.Trace(sp.MatrixSymbol("Ftilde", 2 * N, 2 * N).I), law),
    )
    return law


def _jensen_gap_steps(d: DerivationDraft) -> None:
    """The Jensen gap of the trace for one agent and no other links."""
    m3 = 3
    cs = sp.symbols(f"c_1:{m3 + 1}", real=True)
    ss = sp.symbols(f"s_1:{m3 + 1}", real=True)
    gram = sp.Matrix(
        [
            [sum(x * x for x in cs), sum(x * y for x, y in zip(cs, ss))],
            [sum(x * y for x, y in zip(cs, ss)), sum(y * y for y in ss)],
        ]
    )
    total = sum(x * x + y * y for x, y in zip(cs, ss))
    z2 = (
        sum(x * x - y * y for x, y in zip(cs, ss)) ** 2
        + (2 * sum(x * y for x, y in zip(cs, ss))) ** 2
    )
    d.check(
        "4 det(sum u u^T) = M~^2 - |Z|^2 (|u| = 1)",
        sp.expand(4 * gram.det() - (total**2 - z2)) == 0,
    )
    phis = sp.symbols(f"phi_1:{m3 + 1}", real=True)
    z2_phi = sum(sp.cos(2 * p) for p in phis) ** 2 + sum(sp.sin(2 * p) for p in phis) ** 2
    ez2 = angle_expectation(z2_phi, phis)
    d.check(f"E|Z|^2 = M~ (M~ = {m3})", ez2 == m3)
    d.add(
        "Jensen gap of the trace (one agent, no other links): tr = 4 M~/(M~^2 - |Z|^2), "
        "E|Z|^2 = M~, so to first order",
        eq(E(sp.Trace(sp.MatrixSymbol("Ftilde_G", 2, 2).I)), 4 / Mtilde * (1 + 1 / Mtilde)),
    )
    D = sp.Symbol("Delta", real=True)
    two = sp.integrate(1 / sp.sin(D) ** 2, (D, 0, sp.pi))
    d.add(
        "M~ = 2: tr = 2/sin^2(phi_1 - phi_2), whose mean is infinite",
        eq(sp.Integral(1 / sp.sin(D) ** 2, (D, 0, sp.pi)), two),
    )
    d.check("E tr = oo for M~ = 2", two == sp.oo)
    d.values.update({"E|Z|^2": ez2, "E tr, M~ = 2": two})


def _permutation(n_old: int, n_new: int) -> list[int]:
    """Index map from [x_old, x_new, y_old, y_new] to [x_old, y_old, x_new, y_new]."""
    n = n_old + n_new
    xo, xn = list(range(n_old)), list(range(n_old, n))
    yo, yn = [n + i for i in xo], [n + i for i in xn]
    return xo + yo + xn + yn


def agent_law_blocks(n_agents: int, n_anchors: int, n_new: int) -> dict[str, sp.Matrix]:
    """``F_G``, ``Delta11``, ``Delta12``, ``Delta22`` of Appendix B, from the graph (angle form).

    Ordering ``[u_R; u_I; z_R; z_I]`` (the paper's rearranged parameters).
    """
    G = _star_graph(n_agents, n_anchors, n_new, new_anchors=False)
    Ft = geometry_matrix(G, form="angles")
    perm = _permutation(n_agents, n_new)
    Ft = Ft.extract(perm, perm)
    old = G.subgraph([n for n in G if not str(n).startswith("z")])
    FG = geometry_matrix(old, form="angles")
    n2 = 2 * n_agents
    return {
        "F_G": FG,
        "Delta11": Ft[:n2, :n2] - FG,
        "Delta12": Ft[:n2, n2:],
        "Delta22": Ft[n2:, n2:],
        "F~_G": Ft,
    }


def _new_link_angles(n_agents: int, n_anchors: int, n_new: int):
    """cos/sin of the new links' angles: c[j][k] for agent k, ca[j][i] for anchor i."""
    ang = {}
    for j in range(1, n_new + 1):
        for k in range(1, n_agents + 1):
            ang[(j, k)] = angle_symbols(k, f"z{j}")[1]
        for i in range(1, n_anchors + 1):
            ang[(j, f"a{i}")] = angle_symbols(f"z{j}", f"a{i}")[1]
    return ang


def _paper_blocks(n_agents: int, n_anchors: int, n_new: int, ang) -> dict[str, sp.Matrix]:
    """Delta11, Delta12 (eqn D) and Delta22 (eqn C) as the paper writes them."""
    one = sp.ones(n_agents, 1)
    onem = sp.ones(n_anchors, 1)
    DR1 = [
        sp.diag(*[sp.cos(ang[(j, k)]) for k in range(1, n_agents + 1)]) for j in range(1, n_new + 1)
    ]
    DI1 = [
        sp.diag(*[sp.sin(ang[(j, k)]) for k in range(1, n_agents + 1)]) for j in range(1, n_new + 1)
    ]
    if n_anchors:
        DR2 = [
            sp.diag(*[sp.cos(ang[(j, f"a{i}")]) for i in range(1, n_anchors + 1)])
            for j in range(1, n_new + 1)
        ]
        DI2 = [
            sp.diag(*[sp.sin(ang[(j, f"a{i}")]) for i in range(1, n_anchors + 1)])
            for j in range(1, n_new + 1)
        ]
    else:
        DR2 = DI2 = None
    J = range(n_new)
    d11 = sp.BlockMatrix(
        [
            [
                sum((DR1[j] ** 2 for j in J), sp.zeros(n_agents)),
                sum((DR1[j] * DI1[j] for j in J), sp.zeros(n_agents)),
            ],
            [
                sum((DR1[j] * DI1[j] for j in J), sp.zeros(n_agents)),
                sum((DI1[j] ** 2 for j in J), sp.zeros(n_agents)),
            ],
        ]
    ).as_explicit()
    top = [DR1[j] ** 2 * one for j in J] + [DR1[j] * DI1[j] * one for j in J]
    bottom = [DR1[j] * DI1[j] * one for j in J] + [DI1[j] ** 2 * one for j in J]
    d12 = sp.Matrix.vstack(sp.Matrix.hstack(*top), sp.Matrix.hstack(*bottom))

    def q(DA: sp.Matrix, DB: sp.Matrix, ones: sp.Matrix) -> sp.Expr:
        return (ones.T * DA * DB * ones)[0, 0]

    def entry(j: int, first: str, second: str) -> sp.Expr:
        agents_ = {"R": DR1, "I": DI1}
        value = q(agents_[first][j], agents_[second][j], one)
        if n_anchors:
            anchors_ = {"R": DR2, "I": DI2}
            value += q(anchors_[first][j], anchors_[second][j], onem)
        return value

    def block(first: str, second: str) -> sp.Matrix:
        return sp.diag(*[entry(j, first, second) for j in J])

    d22 = sp.BlockMatrix(
        [[block("R", "R"), block("R", "I")], [block("R", "I"), block("I", "I")]]
    ).as_explicit()
    return {"Delta11": d11, "Delta12": d12, "Delta22": d22, "DR1": DR1, "DI1": DI1}


def derive_agent_law(n_agents: int = 2, n_anchors: int = 1, n_new: int = 2) -> Derivation:
    r"""Theorem 3 / Appendix B: new agents as virtual anchors, derived step by step.

    Parameters
    ----------
    n_agents, n_anchors, n_new : int
        ``N``, ``M`` and ``N~`` of the explicit matrices (each new agent linked
        to all ``N + M`` existing nodes, as in the appendix).

    Returns
    -------
    Derivation
        ``checks`` record each line of Appendix B that holds, and the exact
        results that replace the ones that do not; ``result`` is the exact
        limit per new agent, ``exact_agent_increment(N)``.

    Notes
    -----
    Steps: (1) the blocks from the graph equal the paper's ``D_R, D_I``
    expressions (up to the sign of ``Delta12``); (2) ``E[Delta11] = N~/2 I``,
    ``E[Delta22] = (N+M)/2 I``; (3) eqns (F)-(G) entry by entry; (4) the
    paper's eqn (H) from ``Delta22^-1 -> 2/(N+M) I``; (5) the exact expectation
    of ``Delta12 Delta22^-1 Delta21``: ``Delta22`` is block diagonal over the
    new agents, so the Schur complement is ``F + sum_j S_j`` exactly, with
    ``S_j = A_j - b_j Delta22_j^-1 b_j^T``; the block ``(k, l)`` of
    ``b_j Delta22_j^-1 b_j^T`` is ``h_kl u_k u_l^T`` with the leverages
    ``h_kl = u_k^T Delta22_j^-1 u_l``, which satisfy ``sum_k h_kk = 2`` and
    ``sum_l h_kl u_k.u_l = 1``; exchangeability of the ``K`` links and the
    rotation and reflection invariance of the angles then give
    ``E[h_kk u_k u_k^T] = I/K`` and
    ``E[h_kl u_k u_l^T] = (K-2)/(2K(K-1)) I`` for ``k != l``.
    """
    Nn = integer("n_agents", n_agents, minimum=1)
    Mm = integer("n_anchors", n_anchors, minimum=0)
    Nt = integer("n_new", n_new, minimum=1)
    if Nn + Mm < 2:
        raise InvalidParameterError(
            f"a new agent needs at least 2 links to be localizable: n_agents + n_anchors = "
            f"{Nn + Mm}"
        )
    d = DerivationDraft("agent-law", "Scaling law for agents (Theorem 3, Appendix B)")
    _moment_steps(d, list(_MOMENTS))
    blocks, ang = _agent_block_steps(d, Nn, Mm, Nt)
    angles = list(ang.values())
    _block_expectation_steps(d, blocks, angles, Nn + Mm, Nt)
    _line_steps(d, Nn, Mm, Nt)
    _cscs_steps(d, ang, Nn)
    _paper_substitution_steps(d, blocks, angles, Nn, Nn + Mm, Nt)
    _exact_schur_steps(d, blocks, Nn, Nn + Mm, Nt)
    _translation_steps(d)
    _finite_radius_steps(d)
    _information_scaling_steps(d, Nn)
    return d.finish(exact_agent_increment())


def _agent_block_steps(
    d: DerivationDraft, Nn: int, Mm: int, Nt: int
) -> tuple[dict[str, sp.Matrix], dict]:
    """(1) The blocks from the graph against the paper's D_R, D_I expressions."""
    blocks = agent_law_blocks(Nn, Mm, Nt)
    ang = _new_link_angles(Nn, Mm, Nt)
    paper = _paper_blocks(Nn, Mm, Nt, ang)
    d.add(
        f"F~_G in the order [u_R; u_I; z_R; z_I] = [[F_G + Delta11, Delta12], "
        f"[Delta21, Delta22]]; N = {Nn}, M = {Mm}, N~ = {Nt}: Delta11",
        blocks["Delta11"],
    )
    d.add("Delta12", blocks["Delta12"])
    d.add("Delta22", blocks["Delta22"])
    d.check("Delta11 = paper", (blocks["Delta11"] - paper["Delta11"]).is_zero_matrix)
    d.check("Delta22 = paper's eqn (C)", (blocks["Delta22"] - paper["Delta22"]).is_zero_matrix)
    d.check("Delta12 = -(paper's eqn (D))", (blocks["Delta12"] + paper["Delta12"]).is_zero_matrix)
    d.add(
        "the blocks equal the paper's D_R, D_I expressions (eqns (C), (D)) except the sign of "
        "Delta12: eqn (D) drops the minus of eqn (A)'s -D_R11^2 1_N",
        eq(
            sp.MatrixSymbol("Delta_12", 2 * Nn, 2 * Nt),
            -sp.MatrixSymbol("Delta_12^paper", 2 * Nn, 2 * Nt),
        ),
    )
    d.values.update({"blocks": blocks, "paper blocks": paper})
    return blocks, ang


def _block_expectation_steps(
    d: DerivationDraft, blocks: dict[str, sp.Matrix], angles: list, Kv: int, Nt: int
) -> None:
    """(2) E[Delta11] = N~/2 I and E[Delta22] = (N+M)/2 I."""
    n2 = blocks["Delta11"].rows
    e11 = _expect_matrix(blocks["Delta11"], angles)
    e22 = _expect_matrix(blocks["Delta22"], angles)
    d.add("E[Delta11] (-> N~/2 I_2N)", e11)
    d.add("E[Delta22] (-> (N+M)/2 I_2N~)", e22)
    d.check("E[Delta11] = N~/2 I", (e11 - sp.Rational(Nt, 2) * sp.eye(n2)).is_zero_matrix)
    d.check("E[Delta22] = (N+M)/2 I", (e22 - sp.Rational(Kv, 2) * sp.eye(2 * Nt)).is_zero_matrix)
    d.values.update({"E[Delta11]": e11, "E[Delta22]": e22})


def _line_steps(d: DerivationDraft, Nn: int, Mm: int, Nt: int) -> None:
    """(3) Eqns (F)-(G) entry by entry, against the paper's limits."""
    lines = agent_law_lines(Nn, Mm, Nt)
    for key, (desc, expr_kk, expr_kl, lim_kk, lim_kl) in lines.items():
        d.add(
            f"eqn {key}: {desc}; (k, l) = (1, 1) and (1, 2) -> limits",
            sp.Tuple(eq(expr_kk, lim_kk), eq(expr_kl, lim_kl)),
        )
    nt = sp.Integer(Nt)
    paper_limits = {
        "(F)": (3 * nt / 8, nt / 4),
        "(G1)": (0, 0),
        "(G2)": (nt / 8, 0),
        "(G3)": (0, 0),
    }
    for key, (_, _, _, lim_kk, lim_kl) in lines.items():
        if Nn > 1 or key != "(F)":
            d.check(
                f"eqn {key} limits = paper's",
                (lim_kk, lim_kl) == paper_limits[key] if Nn > 1 else lim_kk == paper_limits[key][0],
            )
    d.values["lines"] = lines


def _cscs_steps(d: DerivationDraft, ang: dict, Nn: int) -> None:
    """Eqn (G), third line: c s c s = (1/4) sin 2phi sin 2phi, not the paper's sin phi sin phi."""
    c1, s1 = sp.cos(ang[(1, 1)]), sp.sin(ang[(1, 1)])
    c2, s2 = (sp.cos(ang[(1, 2)]), sp.sin(ang[(1, 2)])) if Nn > 1 else (c1, s1)
    wrong = sp.expand(c1 * s1 * c2 * s2 - s1 * s2 / 4)
    right = sp.expand(
        sp.expand_trig(
            c1 * s1 * c2 * s2
            - sp.sin(2 * ang[(1, 1)]) * sp.sin(2 * ang[(1, 2)] if Nn > 1 else 2 * ang[(1, 1)]) / 4
        )
    )
    phi_k, phi_l = ang[(1, 1)], ang[(1, 2)] if Nn > 1 else ang[(1, 1)]
    d.add(
        "eqn (G), third line: c_k s_k c_l s_l = (1/4) sin(2 phi_k) sin(2 phi_l), not the "
        "paper's (1/4) sin(phi_k) sin(phi_l) (their difference, second, is not 0); the limit "
        "is N~/8 if k = l (the paper writes 'j = k') and 0 otherwise",
        sp.Tuple(
            eq(c1 * s1 * c2 * s2, sp.sin(2 * phi_k) * sp.sin(2 * phi_l) / 4),
            eq(c1 * s1 * c2 * s2 - s1 * s2 / 4, sp.factor(wrong)),
        ),
    )
    d.check("c s c s = (1/4) sin 2phi sin 2phi", right == 0)
    d.check("c s c s != (1/4) sin phi sin phi", wrong != 0)
    d.values["cscs"] = (
        c1 * s1 * c2 * s2,
        s1 * s2 / 4,
        sp.sin(2 * phi_k) * sp.sin(2 * phi_l) / 4,
    )


def _paper_substitution_steps(
    d: DerivationDraft, blocks: dict[str, sp.Matrix], angles: list, Nn: int, Kv: int, Nt: int
) -> None:
    """(4) The paper's eqn (H) from Delta22^-1 -> 2/(N+M) I."""
    d12 = blocks["Delta12"]
    e1212 = _expect_matrix(d12 * d12.T, angles)
    target = sp.Rational(Nt, 4) * (sp.eye(2 * Nn) + _ones_blocks(Nn))
    d.add("E[Delta12 Delta12^T] (-> N~/4 (I + blockdiag(11^T, 11^T)))", e1212)
    d.check("E[Delta12 Delta12^T] = N~/4 (I + J)", (e1212 - target).is_zero_matrix)
    per_agent_paper = sp.eye(2 * Nn) / 2 - sp.Rational(2, Kv) * (target / Nt)
    d.add(
        "paper's step Delta22^-1 -> 2/(N+M) I: increment per new agent, "
        "E[Delta11]/N~ - (2/(N+M)) E[Delta12 Delta12^T]/N~",
        per_agent_paper,
    )
    d.check(
        "= eqn (H) at K = N + M",
        (per_agent_paper - paper_agent_increment(Nn).subs(K, Kv)).is_zero_matrix,
    )
    d.values.update({"E[Delta12 Delta12^T]": e1212, "paper step": per_agent_paper})


def _exact_schur_steps(
    d: DerivationDraft, blocks: dict[str, sp.Matrix], Nn: int, Kv: int, Nt: int
) -> None:
    """(5) The exact expectation of the Schur complement, through the leverages h_kl."""
    d22 = blocks["Delta22"]
    offdiag_new = [d22[i, j] for i in range(2 * Nt) for j in range(2 * Nt) if (i % Nt) != (j % Nt)]
    d.check("Delta22 is block diagonal over the new agents", all(e == 0 for e in offdiag_new))
    n2, nt2 = 2 * Nn, 2 * Nt
    D11, D12 = sp.MatrixSymbol("Delta_11", n2, n2), sp.MatrixSymbol("Delta_12", n2, nt2)
    D22, FM = sp.MatrixSymbol("Delta_22", nt2, nt2), sp.MatrixSymbol("F", n2, n2)
    d.add(
        "Delta22 is block diagonal over the new agents, so the Schur complement is exactly "
        "F + sum_j S_j with S_j = A_j - b_j Delta22_j^-1 b_j^T (new agent j's links only)",
        eq(
            FM + D11 - D12 * D22.I * D12.T,
            sp.MatAdd(FM, *(sp.MatrixSymbol(f"S_{j}", n2, n2) for j in range(1, Nt + 1))),
        ),
    )
    trace_rule, row_rule = _leverage_rules(Kv)
    d.add(
        f"leverages h_kl = u_k^T Delta22_j^-1 u_l, u_k = (c_k, s_k), K = {Kv}: "
        "sum_k h_kk = 2 and sum_l h_kl u_k.u_l = |u_k|^2 = 1",
        sp.Tuple(
            eq(sp.Sum(sp.Symbol("h_kk"), (sp.Symbol("k"), 1, K)), 2),
            eq(sp.Sum(sp.Symbol("h_kl") * sp.Symbol("u_k.u_l"), (sp.Symbol("l"), 1, K)), 1),
        ),
    )
    d.check("sum_k h_kk = 2", trace_rule == 0)
    d.check("sum_l h_kl u_k.u_l = |u_k|^2", row_rule == 0)
    a_coef = (K - 2) / (2 * K * (K - 1))
    d.add(
        "exchangeability and rotation/reflection invariance: E[h_kk u_k u_k^T] = I/K, "
        "E[h_kl u_k u_l^T] = a I (k != l) with 2a (K - 1) = 1 - 2/K",
        eq(sp.Symbol("a"), sp.factor(a_coef)),
    )
    exact_coef = sp.factor(sp.Rational(1, 2) - 1 / K + a_coef)
    d.check(
        "1/2 - 1/K + a = (K-2)/(2(K-1))", sp.simplify(exact_coef - exact_agent_increment()) == 0
    )
    exact = exact_agent_increment(Nn).subs(K, Kv)
    d.add(f"exact E[S_j] = (K-2)/(2(K-1)) (I - J/K) at K = {Kv}", exact)
    d.add(
        "difference from the paper's eqn (H) (computed above): zero diagonal, off-diagonal "
        "1/(2K(K-1))",
        exact - paper_agent_increment(Nn).subs(K, Kv),
    )
    d.values["exact"] = exact


def _leverage_rules(Kv: int) -> tuple[sp.Expr, sp.Expr]:
    """``sum_k h_kk - 2`` and ``sum_l h_1l u_1.u_l - |u_1|^2`` for ``Kv`` generic links."""
    cs = sp.symbols(f"c_1:{Kv + 1}", real=True)
    ss = sp.symbols(f"s_1:{Kv + 1}", real=True)
    us = [sp.Matrix([c, s]) for c, s in zip(cs, ss)]
    gram = sum((u * u.T for u in us), sp.zeros(2, 2))
    ginv = gram.adjugate() / gram.det()
    h = [[sp.cancel((us[k].T * ginv * us[l])[0, 0]) for l in range(Kv)] for k in range(Kv)]
    trace_rule = sp.cancel(sum(h[k][k] for k in range(Kv)) - 2)
    row_rule = sp.cancel(
        sum(h[0][l] * (us[0].T * us[l])[0, 0] for l in range(Kv)) - (cs[0] ** 2 + ss[0] ** 2)
    )
    return trace_rule, row_rule


def _translation_steps(d: DerivationDraft) -> None:
    """The eigenvalue along a common translation: negative for the paper's eqn (H) at M = 0."""
    lam_paper, lam_exact = translation_eigenvalues()
    d.add(
        "eigenvalue along the common translation (1; 0): the paper's increment is negative "
        "for M = 0 (impossible for a Schur complement of a PSD matrix); the exact one is 0",
        sp.Tuple(
            eq(sp.Symbol("lambda_paper"), lam_paper), eq(sp.Symbol("lambda_exact"), lam_exact)
        ),
    )
    d.check("paper's translation eigenvalue < 0 at M = 0", sp.simplify(lam_paper.subs(M, 0)) < 0)
    d.check("exact translation eigenvalue = 0 at M = 0", sp.simplify(lam_exact.subs(M, 0)) == 0)
    d.values["translation"] = (lam_paper, lam_exact)


def _finite_radius_steps(d: DerivationDraft) -> None:
    """A new agent that does not reach an agent adds nothing to that agent's rows."""
    S, far = finite_radius_increment()
    d.add(
        "finite radius: a new agent z linked to agents 1, 2 and anchor a1 but not to agent 3; "
        "exact S_z entries (x_1, x_3), (x_1, y_3), (x_3, x_3)",
        sp.Tuple(S[0, 2], S[0, 5], S[2, 2]),
    )
    d.check("S_z is 0 on agents the new agent does not reach", far)
    d.values["finite radius"] = S


def _information_scaling_steps(d: DerivationDraft, Nn: int) -> None:
    """With F = g F_G the increment scales with g (Theorem 3 writes 1/g)."""
    aa, bb, cc = sp.symbols("A B C", real=True)
    schur = lambda X, Y, Z: X - Y**2 / Z  # noqa: E731
    d.check(
        "Schur(g F~_G) = g Schur(F~_G)",
        sp.simplify(schur(g * aa, g * bb, g * cc) - g * schur(aa, bb, cc)) == 0,
    )
    n2 = 2 * Nn
    d.add(
        "with F = g F_G, the increment scales with g (Theorem 3 writes 1/g); Sbar = E[S_j]",
        eq(
            sp.MatrixSymbol("Ftilde", n2, n2),
            sp.MatrixSymbol("F", n2, n2) + g * Ntilde * sp.MatrixSymbol("Sbar", n2, n2),
        ),
    )


def translation_eigenvalues() -> tuple[sp.Expr, sp.Expr]:
    r"""Eigenvalue of the per-agent increment on the translation :math:`(\mathbf 1; 0)`.

    Returns
    -------
    (paper, exact)
        In terms of ``N`` and ``M`` (``K = N + M``): the paper's eqn (H) gives
        :math:`(M - 1)/(2(N+M))`, negative when ``M = 0``; the exact
        expectation gives :math:`M (N+M-2) / (2 (N+M)(N+M-1))`, zero when
        ``M = 0`` (links to agents only cannot fix a common translation).

    Examples
    --------
    >>> paper, exact = translation_eigenvalues()
    >>> paper.subs(M, 0), exact.subs(M, 0)
    (-1/(2*N), 0)
    """
    k = N + M
    paper = sp.factor((1 - 1 / K - N / K).subs(K, k) / 2)
    exact = sp.factor((exact_agent_increment() * (1 - N / K)).subs(K, k))
    return paper, exact


def finite_radius_increment() -> tuple[sp.Matrix, bool]:
    """Exact Schur increment of one new agent linked to agents 1, 2 and an anchor, not agent 3.

    Returns
    -------
    (S, zero_outside)
        ``S`` (6 x 6, order ``[x_1..x_3, y_1..y_3]``, angle form) and whether
        every entry in agent 3's rows and columns is exactly 0: a pair of
        agents that never share a new neighbour gets no ``11^T`` coupling,
        whereas the paper's finite-radius substitution gives every pair
        ``-N~/(2(N+M))``.
    """
    G = _star_graph(3, 1, 1, new_anchors=False)
    G.remove_edge("z1", 3)
    Ft = geometry_matrix(G, form="angles")
    perm = _permutation(3, 1)
    Ft = Ft.extract(perm, perm)
    old = G.subgraph([n for n in G if n != "z1"])
    FG = geometry_matrix(old, form="angles")
    B, C = Ft[:6, 6:], Ft[6:, 6:]
    S = Ft[:6, :6] - FG - B * (C.adjugate() / C.det()) * B.T
    rows = [2, 5]
    zero = all(S[i, j] == 0 for i in rows for j in range(6)) and all(
        S[j, i] == 0 for i in rows for j in range(6)
    )
    return S, zero


def agent_law_lines(n_agents: int, n_anchors: int, n_new: int) -> dict[str, tuple]:
    """Eqns (F)-(G) of Appendix B: each sum over new agents at (k, l) = (1, 1), (1, 2), and limits.

    Returns ``{label: (description, sum_kk, sum_kl, E[sum_kk], E[sum_kl])}``.
    """
    ang = _new_link_angles(n_agents, n_anchors, n_new)
    angles = list(ang.values())
    l2 = 2 if n_agents > 1 else 1
    out = {}
    specs = {
        "(F)": ("sum_j c_jk^2 c_jl^2", lambda c, s, k, l: c[k] ** 2 * c[l] ** 2),
        "(G1)": (
            "sum_j c_jk^2 c_jl s_jl + c_jk s_jk s_jl^2",
            lambda c, s, k, l: c[k] ** 2 * c[l] * s[l] + c[k] * s[k] * s[l] ** 2,
        ),
        "(G2)": ("sum_j c_jk s_jk c_jl s_jl", lambda c, s, k, l: c[k] * s[k] * c[l] * s[l]),
        "(G3)": ("sum_j c_jk s_jk s_jl^2", lambda c, s, k, l: c[k] * s[k] * s[l] ** 2),
    }
    for key, (desc, term) in specs.items():
        sums = []
        for k, l in ((1, 1), (1, l2)):
            total = 0
            for j in range(1, n_new + 1):
                c = {i: sp.cos(ang[(j, i)]) for i in range(1, n_agents + 1)}
                s = {i: sp.sin(ang[(j, i)]) for i in range(1, n_agents + 1)}
                total += term(c, s, k, l)
            sums.append(total)
        out[key] = (
            desc,
            sums[0],
            sums[1],
            angle_expectation(sums[0], angles),
            angle_expectation(sums[1], angles),
        )
    return out
