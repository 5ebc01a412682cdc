"""Exceptions raised by crlb.

Every error names what was wrong and where (the node, edge, parameter or
file line), so a user can fix the input without reading the source.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from typing import Any

__all__ = [
    "AlmanacFormatError",
    "CrlbError",
    "InvalidNetworkError",
    "InvalidParameterError",
    "IrregularDensityError",
    "LawNotApplicableError",
    "NoScipyEquivalentError",
    "NotLocalizableError",
    "SweepError",
    "SweepStoreWarning",
]


class CrlbError(Exception):
    """Base class of every error raised by crlb."""


class InvalidParameterError(CrlbError, ValueError):
    """A parameter is outside its domain (for example ``sigma <= 0``)."""


class InvalidNetworkError(CrlbError, ValueError):
    """A network graph breaks the conventions documented in :mod:`crlb.network`."""


class IrregularDensityError(CrlbError, ValueError):
    """A noise density violates the regularity conditions of Theorem 1.

    The Fisher information of a location family is finite only if the density
    is differentiable on its support and takes equal values at both ends of it
    (the assumptions of the paper's separation principle). A pure exponential
    (a jump at 0) or a uniform density (jumps at both ends) violates them.
    """


class NoScipyEquivalentError(CrlbError, NotImplementedError):
    """A noise model has no equivalent distribution in the installed ``scipy.stats``.

    ``Mixture.to_scipy()`` needs ``scipy.stats.Mixture`` and
    ``scipy.stats.make_distribution`` (scipy 1.15 or later).

    Attributes
    ----------
    model : object
        The noise model that could not be converted.
    """

    def __init__(self, model: Any, detail: str) -> None:
        self.model = model
        super().__init__(f"{model!r} has no scipy.stats equivalent here: {detail}")


class NotLocalizableError(CrlbError):
    """Some agents have an infinite position bound (a singular Fisher matrix).

    Attributes
    ----------
    agents : tuple
        Labels of the agents whose position is not identifiable from the
        measurements (their bound is infinite).
    """

    def __init__(self, agents: Sequence[Hashable], detail: str = "") -> None:
        self.agents = tuple(agents)
        shown = ", ".join(repr(a) for a in self.agents[:20])
        more = f" and {len(self.agents) - 20} more" if len(self.agents) > 20 else ""
        msg = f"{len(self.agents)} agent(s) cannot be localized (infinite CRLB): {shown}{more}"
        if detail:
            msg += f"; {detail}"
        super().__init__(msg)


class LawNotApplicableError(CrlbError):
    """An asymptotic law is outside its domain: its expression is not a valid information matrix.

    Attributes
    ----------
    condition : str
        The violated condition, e.g. ``"rho (N + M) >= N + 1"``.
    values : dict
        The numbers that violate it.
    """

    def __init__(self, message: str, *, condition: str, values: dict) -> None:
        self.condition = condition
        self.values = dict(values)
        super().__init__(message)


class SweepError(CrlbError):
    """A sweep task failed (or returned an invalid result), or its backend did.

    Attributes
    ----------
    params : dict or None
        Grid point of the failing unit (None if the backend failed).
    replicate : int or None
        Replicate index of the failing unit.
    seed : numpy.random.SeedSequence or None
        Seed of the failing unit: ``task(params, np.random.default_rng(seed))``
        reproduces the failure in-process.
    """

    def __init__(
        self,
        msg: str,
        *,
        params: Mapping[str, Any] | None = None,
        replicate: int | None = None,
        seed: Any = None,
    ) -> None:
        super().__init__(msg)
        self.params = params
        self.replicate = replicate
        self.seed = seed


class AlmanacFormatError(InvalidParameterError):
    """A YUMA almanac file is malformed.

    Attributes
    ----------
    source : str
        The file name, or ``"<text>"`` when the almanac was given as a string.
    line : int or None
        The 1-based line number of the problem (``None`` for an empty file).
    """

    def __init__(self, source: str, line: int | None, message: str) -> None:
        self.source = source
        self.line = line
        where = f"{source}, line {line}" if line is not None else source
        super().__init__(f"{where}: {message}")


class SweepStoreWarning(UserWarning):
    """A file of a sweep store was unreadable and its units are computed again."""
