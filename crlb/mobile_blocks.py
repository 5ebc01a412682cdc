r"""The per-step information blocks of a moving network: measurements, receiver clocks, priors.

:func:`mobile_step_blocks` validates the graphs of the ``T`` steps of
:func:`crlb.mobile_bounds` (the same agents in the same node order, one
dimension) and assembles each step's Fisher block ``F(t)``: the positions of
the ``N`` agents in the paper's ordering ``[x_1..x_N, y_1..y_N(, z..)]``, then
one clock bias [m] per agent with a pseudorange link at any step (the
``C`` clock rows, in agent order, :mod:`crlb.nuisance`'s model). A node
``prior_sigma`` on an agent adds its information ``Sigma^{-1}`` to that
step's block. The couplings between steps (INS, clock drift) are not in the
blocks: :mod:`crlb.mobile` adds them.

Anchors with ``pos_sigma`` are refused: a surveyed anchor's error is the
same at every step, so it is one parameter shared by all steps (the whole
Fisher matrix is then no longer block tridiagonal), and eliminating it per
step would treat it as a new error at every step, understating the bound.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import networkx as nx
import numpy as np
from numpy.typing import NDArray

from crlb._lib.frozen import freeze_arrays

from .errors import InvalidNetworkError, InvalidParameterError
from .fisher import add_diagonal_blocks, assemble, link_gradients, link_weights
from .network import Links, extract_links
from .nuisance import clock_entries, clock_owners

__all__ = ["MobileBlocks", "mobile_step_blocks"]


def _step_links(graphs: Iterable[nx.Graph], modalities) -> list[Links]:
    """Validated links of every step; all steps must have the same agents in the same order."""
    if isinstance(graphs, nx.Graph):
        raise InvalidParameterError(
            "graphs must be a sequence of networkx graphs (one per step), got a single graph"
        )
    try:
        graphs = list(graphs)
    except TypeError:
        raise InvalidParameterError(
            f"graphs must be a sequence of networkx graphs (one per step), got {graphs!r:.80}"
        ) from None
    if not graphs:
        raise InvalidParameterError("graphs must be a non-empty sequence of networkx graphs")
    out = []
    for i, G in enumerate(graphs):
        try:
            links = extract_links(G, modalities, nuisance=True)
            _refuse_uncertain_anchors(links)
        except InvalidNetworkError as exc:
            raise InvalidNetworkError(f"graphs[{i}] (step t = {i + 1}): {exc}") from None
        if out:
            ref = out[0]
            if links.agents != ref.agents:
                raise InvalidNetworkError(
                    f"graphs[{i}] (step t = {i + 1}) does not have the agents of graphs[0]: "
                    + _agent_difference(ref.agents, links.agents)
                )
            if links.dim != ref.dim:
                raise InvalidNetworkError(
                    f"graphs[{i}] (step t = {i + 1}) is {links.dim}-D but graphs[0] is {ref.dim}-D"
                )
        out.append(links)
    return out


def _refuse_uncertain_anchors(links: Links) -> None:
    """Uncertain anchors (pos_sigma) couple every step: refused (see mobile_bounds' Notes)."""
    if links.n_uncertain:
        raise InvalidNetworkError(
            "uncertain anchors (pos_sigma) are not supported by the mobile bound: a surveyed "
            "anchor's error is the same at every step, so it couples all steps (the Fisher "
            "matrix is no longer block tridiagonal), and treating it as a new error at every "
            "step would understate the bound; use crlb.network_bounds for one step"
        )


def _agent_difference(ref: tuple, got: tuple) -> str:
    missing = [a for a in ref if a not in set(got)]
    extra = [a for a in got if a not in set(ref)]
    if missing or extra:
        parts = []
        if missing:
            parts.append("missing " + ", ".join(map(repr, missing[:10])))
        if extra:
            parts.append("extra " + ", ".join(map(repr, extra[:10])))
        return "; ".join(parts)
    j = next(j for j, (a, b) in enumerate(zip(ref, got, strict=True)) if a != b)
    return (
        f"same agents in a different node order (position {j}: {got[j]!r} instead of {ref[j]!r}); "
        "every step must list the agents in the same order"
    )


@dataclass(frozen=True, eq=False)
class MobileBlocks:
    """The per-step information blocks of a moving network (measurements and priors).

    The array fields are read-only.

    Attributes
    ----------
    agents : tuple
        Agent labels (matrix order).
    dim : int
        Coordinates per agent ``d``.
    blocks : ndarray, shape (T, d N + C, d N + C)
        ``F(t)`` of each step [1/m^2]: the positions in the paper's ordering
        ``[x_1..x_N, y_1..y_N(, z..)]``, then the ``C`` clock biases [m];
        the ``prior_sigma`` information of a step's graph is in its block.
        The INS and clock couplings between steps are *not* included.
    clock_agents : ndarray of int, shape (C,)
        The agent (index into ``agents``) of each clock row: every agent with
        a pseudorange link at any step, in agent order.
    """

    agents: tuple
    dim: int
    blocks: NDArray[np.float64]
    clock_agents: NDArray[np.intp]

    def __post_init__(self) -> None:
        freeze_arrays(self)

    @property
    def n_clocks(self) -> int:
        """Number of clock parameters per step ``C``."""
        return int(self.clock_agents.size)


def mobile_step_blocks(
    graphs: Iterable[nx.Graph], noise, *, modalities: Mapping | None = None
) -> MobileBlocks:
    """The Fisher block of every step: positions, then the receiver clocks, with the priors.

    Parameters
    ----------
    graphs : sequence of networkx.Graph
        One network per time step (see :func:`crlb.mobile_fisher`).
    noise : noise model or dict
        As in :func:`crlb.fisher_matrix`.
    modalities : dict, optional
        Extra measurement models.

    Returns
    -------
    MobileBlocks
        Without pseudorange links and priors, ``blocks[t]`` is exactly
        :func:`crlb.fisher_matrix` of ``graphs[t]``.

    Raises
    ------
    InvalidNetworkError
        As :func:`crlb.mobile_fisher`.

    Examples
    --------
    >>> import networkx as nx
    >>> from crlb import Gaussian
    >>> G = nx.Graph()
    >>> G.add_node("car", pos=(0.0, 0.0), prior_sigma=2.0)
    >>> G.add_node("sat", pos=(0.0, 0.0, 2e7), anchor=True)
    >>> G.add_node("mast", pos=(10.0, 0.0), anchor=True)
    >>> G.add_edge("car", "sat", modality="pseudorange")
    >>> G.add_edge("car", "mast")
    >>> b = mobile_step_blocks([G], Gaussian(1.0))
    >>> b.blocks[0]  # [x, y, clock]: the prior 1/4 on x and y, the mast on x
    array([[1.25, 0.  , 0.  ],
           [0.  , 0.25, 0.  ],
           [0.  , 0.  , 1.  ]])
    >>> b.clock_agents.tolist()
    [0]
    """
    return _step_blocks(_step_links(graphs, modalities), noise, modalities)


def _step_blocks(steps: list[Links], noise, modalities) -> MobileBlocks:
    N, d = steps[0].n_agents, steps[0].dim
    owners = np.zeros(N, dtype=bool)
    for links in steps:
        owners |= clock_owners(links, modalities)
    clock_agents = np.flatnonzero(owners)
    clock_index = np.full(N, -1, dtype=np.intp)
    clock_index[clock_agents] = d * N + np.arange(clock_agents.size)
    n = d * N + clock_agents.size
    out = np.zeros((len(steps), n, n)) if clock_agents.size else np.empty((len(steps), n, n))
    for t, links in enumerate(steps):
        grads = link_gradients(links, modalities)
        w = link_weights(links, noise, modalities)
        F = assemble(links, grads, w)
        if links.prior is not None:  # prior_sigma: a fix at that step
            add_diagonal_blocks(F, links.prior, out=F)
        if not clock_agents.size:
            out[t] = F
            continue
        out[t, : d * N, : d * N] = F
        rows, cols, vals = clock_entries(links, grads, w, clock_index, modalities)
        np.add.at(out[t], (rows, cols), vals)
    return MobileBlocks(agents=steps[0].agents, dim=d, blocks=out, clock_agents=clock_agents)
